//! What `robot check` prints: the whole-body chain with its limits, the base's clearance, the
//! tip, the gripper, the cameras and the lidars.

use super::super::plural;
use skillasm::robot::{JointKind, Robot};
use std::fmt::Write;

pub fn describe(robot: &Robot) -> String {
    let chain = &robot.chain;
    let mut out = String::new();
    let _ = writeln!(out, "robot `{}`: {} links, {} joints", robot.name, robot.links.len(), robot.joints.len());
    let _ = writeln!(
        out,
        "whole-body chain: {} joints, from {} (the base) to {}",
        chain.dof(),
        robot.link(robot.root).name,
        robot.link(chain.arm.tip).name
    );
    let _ = writeln!(
        out,
        "  {:>2}  {:<16} {:<10} {:>11} {:>11} {:>13} {:>14}",
        "#", "joint", "type", "lower", "upper", "velocity", "acceleration"
    );
    for i in 0..chain.dof() {
        let [kind, lower, upper, velocity, acceleration] = coordinate_row(robot, i);
        let name = chain.coordinate_name(robot, i);
        let _ = writeln!(
            out,
            "  {:>2}  {name:<16} {kind:<10} {lower:>11} {upper:>11} {velocity:>13} {acceleration:>14}",
            i + 1
        );
    }
    let tip_parent = robot
        .link(chain.arm.tip)
        .parent_joint
        .map(|j| robot.link(robot.joint(j).parent).name.clone())
        .unwrap_or_default();
    let _ = writeln!(out, "base clearance: {:.3} m", robot.base.clearance_m);
    let _ = writeln!(out, "tip: {} (on {tip_parent})", robot.link(chain.arm.tip).name);
    out.push_str(&gripper(robot));
    out.push_str(&cameras(robot));
    out.push_str(&lidars(robot));
    out
}

/// Type, lower and upper limit, velocity and acceleration of whole-body coordinate `i`: the
/// base's virtual joints first (eq. 3.11), then the arm's.
fn coordinate_row(robot: &Robot, i: usize) -> [String; 5] {
    let b = robot.base;
    if i < 3 {
        let (v, a) = if i < 2 {
            (format!("{:.2} m/s", b.v_m_s), format!("{:.2} m/s2", b.a_m_s2))
        } else {
            (format!("{:.2} rad/s", b.w_rad_s), format!("{:.2} rad/s2", b.alpha_rad_s2))
        };
        return ["virtual".to_string(), "-".to_string(), "-".to_string(), v, a];
    }
    let cj = &robot.chain.arm.joints[i - 3];
    let l = cj.limits;
    let (unit, scale) =
        if cj.kind == JointKind::Prismatic { ("m", 1.0) } else { ("deg", 180.0 / std::f64::consts::PI) };
    let bound = |v: f64| if v.is_finite() { format!("{:.1} {unit}", v * scale) } else { "-".to_string() };
    let accel =
        if l.acceleration.is_finite() { format!("{:.1} {unit}/s2", l.acceleration * scale) } else { "-".to_string() };
    [cj.kind.name().to_string(), bound(l.lower), bound(l.upper), format!("{:.1} {unit}/s", l.velocity * scale), accel]
}

fn gripper(robot: &Robot) -> String {
    let Some(g) = &robot.gripper else { return "gripper: none described\n".to_string() };
    let names: Vec<&str> = g.joints.iter().map(|j| robot.joint(*j).name.as_str()).collect();
    let followers: Vec<&str> = robot
        .joints
        .iter()
        .filter(|j| j.mimic.is_some_and(|m| g.joints.contains(&m.joint)))
        .map(|j| j.name.as_str())
        .collect();
    let types: Vec<&str> = g.types.iter().map(|t| t.name.as_str()).collect();
    format!(
        "gripper: {} ({}), {}{}, max width {:.3} m, max force {:.1} N, finger mass {:.3} kg, grasp types: {}\n",
        plural(g.joints.len(), "actuated joint"),
        names.join(", "),
        plural(g.groups.len(), "group"),
        if followers.is_empty() { String::new() } else { format!(", followed by {}", followers.join(", ")) },
        g.max_width_m,
        g.max_force_n,
        g.finger_mass_kg,
        if types.is_empty() { "none".to_string() } else { types.join(", ") }
    )
}

fn cameras(robot: &Robot) -> String {
    if robot.cameras.is_empty() {
        return "cameras: none described\n".to_string();
    }
    let mut out = String::from("cameras:\n");
    for c in &robot.cameras {
        let _ = writeln!(
            out,
            "  {}: on {}, {} x {} px, fx {} fy {}, range {:.2} to {:.2} m, noise {:.3} m",
            c.name,
            robot.link(c.link).name,
            c.width_px,
            c.height_px,
            c.fx,
            c.fy,
            c.range_m.0,
            c.range_m.1,
            c.noise_m
        );
    }
    out
}

fn lidars(robot: &Robot) -> String {
    if robot.lidars.is_empty() {
        return "lidars: none described\n".to_string();
    }
    let mut out = String::from("lidars:\n");
    for l in &robot.lidars {
        let [first, last] = l.angles_rad;
        let [near, far] = l.range_m;
        let _ = writeln!(
            out,
            "  {}: on {}, {:.1} to {:.1} deg, {}, range {near:.2} to {far:.2} m, noise {:.3} m",
            l.name,
            robot.link(l.link).name,
            first.to_degrees(),
            last.to_degrees(),
            plural(l.beams, "beam"),
            l.noise_m
        );
    }
    out
}
