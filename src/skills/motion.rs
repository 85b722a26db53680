//! Move joint goal, Move cartesian goal and Plan IK: the low-level motion skills every other
//! skill uses. Joint motions are planned with RRT-Connect on the belief's scene, for the arm
//! alone when the base stays, else for base and arm together (coordinated) or base first and
//! then arm (sequential); a motion whose planning runs out of budget is planned once more
//! with a longer budget and another seed. Cartesian motions run the tool along a straight
//! line through the IK.

use super::hsm::{Failure, FailureKind, Outcome};
use super::localize::{LOCALIZE_EVERY_M, localize};
use super::{Coordination, Env, StepContext, infeasible};
use crate::geom::Iso3;
use crate::kinematics::{Budget, IkOptions, Mode};
use crate::placement::open_hand_values;
use crate::planning::{
    self, CartesianOptions, Entity, Group, PlanError, PlanOptions, RrtOptions, Scene, Space, Trajectory,
};
use rand::Rng;
use std::time::Duration;

/// Base coordinates closer than this count as the same place.
const SAME_BASE: f64 = 1e-3;

/// How many configurations a joint motion's planning may explore, and three times as many on
/// its second try: a count, not a time, so that the same seed plans the same paths on any
/// machine under any load (RRT-Connect explores about 2,700 a second on the radio here, so
/// the first try is about a second's worth).
const PLAN_NODES: usize = 3000;
/// The planning's wall time, a bound for a machine so slow that the count is not reached.
const PLAN_TIME_LIMIT: Duration = Duration::from_secs(60);

/// Move joint goal: from where the robot is to the context's goal.
pub fn move_joint_goal(env: &mut Env, cx: &mut StepContext) -> Outcome {
    let goal = cx.goal.clone().ok_or_else(|| infeasible("no joint goal was planned"))?;
    move_to(env, &goal)
}

/// Plans and executes a joint motion to `goal`.
pub fn move_to(env: &mut Env, goal: &[f64]) -> Outcome {
    let start = env.robot.configuration();
    let base_moves = (0..3).any(|i| (goal[i] - start[i]).abs() > SAME_BASE);
    // A goal within a hair of where the base stands (planned before a localization moved the
    // belief by that much) is an arm motion from where the base is.
    let mut goal = goal.to_vec();
    if !base_moves {
        goal[..3].copy_from_slice(&start[..3]);
    }
    let goal = goal.as_slice();
    let template = open_hand_values(env.model);
    let mut failure = None;
    for (attempt, nodes) in [(0u64, PLAN_NODES), (1, 3 * PLAN_NODES)] {
        let options = PlanOptions {
            rrt: RrtOptions {
                budget: PLAN_TIME_LIMIT,
                nodes,
                seed: env.rng.random::<u64>() ^ attempt,
                ..RrtOptions::default()
            },
            ..PlanOptions::default()
        };
        let planned = if !base_moves {
            planning::plan(env.model, &env.belief.scene, &template, &start, goal, arm_group(env), &options)
                .map(|p| vec![(arm_group(env), p)])
        } else {
            match env.coordination {
                Coordination::Coordinated => planning::plan(
                    env.model,
                    &env.belief.scene,
                    &template,
                    &start,
                    goal,
                    Group::of_mode(&env.model.chain, Mode::WholeBody),
                    &options,
                )
                .map(|p| vec![(Group::of_mode(&env.model.chain, Mode::WholeBody), p)]),
                Coordination::Sequential => {
                    planning::plan_sequential(env.model, &env.belief.scene, &template, &start, goal, &options)
                }
            }
        };
        match planned {
            Ok(paths) => {
                for (group, path) in paths {
                    for trajectory in timed(env, group, &path, &template) {
                        follow(env, &trajectory)?;
                        env.planned_s += trajectory.duration_s();
                    }
                }
                return Ok(());
            }
            // Out of budget: once more with a longer one.
            Err(e @ PlanError::Exhausted { .. }) => failure = Some(e.into()),
            Err(e) => return Err(e.into()),
        }
    }
    Err(failure.unwrap_or_else(|| Failure::new(FailureKind::NoPath, "no path")))
}

/// The path timed with rounded corners, as pieces to follow one after the other: a corner
/// whose rounded motion would touch something (checked at the planner's resolution) is not
/// rounded; the motion stops there and the next piece starts. A piece of one edge never
/// leaves the path, so the split ends.
fn timed(env: &Env, group: Group, path: &planning::Path, template: &crate::robot::JointValues) -> Vec<Trajectory> {
    let space = Space::new(&env.model.chain, group.clone(), planning::Metric::default());
    let options = PlanOptions::default();
    let Ok(mut v) = planning::validator(env.model, &env.belief.scene, template, group, &options) else {
        return vec![Trajectory::from_path(&space, path, &env.limits)];
    };
    let resolution = options.resolution.translation_m.min(options.resolution.rotation_rad);
    let mut pending = vec![path.waypoints.clone()];
    let mut done = Vec::new();
    while let Some(piece) = pending.pop() {
        let trajectory = Trajectory::blended(&space, &planning::Path { waypoints: piece.clone() }, &env.limits);
        let Some(t) = trajectory
            .check_times(&env.limits, resolution)
            .into_iter()
            .find(|t| v.contact(&trajectory.sample(*t).q).is_some())
        else {
            done.push(trajectory);
            continue;
        };
        let corner = trajectory.corner_at(t).and_then(|c| piece.iter().position(|w| w.as_slice() == c));
        match corner {
            Some(k) if k > 0 && k + 1 < piece.len() => {
                // Follow the first part first: pending is a stack.
                pending.push(piece[k..].to_vec());
                pending.push(piece[..=k].to_vec());
            }
            // A contact off the corners (the path itself was checked, so only at the check
            // resolution's edge): stop at every waypoint, exactly on the planned path.
            _ => done.push(Trajectory::from_path(&space, &planning::Path { waypoints: piece }, &env.limits)),
        }
    }
    done
}

fn arm_group(env: &Env) -> Group {
    Group::of_mode(&env.model.chain, Mode::ArmOnly)
}

/// Follows `trajectory`, localizing the base after every [`LOCALIZE_EVERY_M`] of its travel
/// and at its end: the robot follows the motion in pieces, each ending where the base is
/// found, so that the next piece steers it back onto the planned path (as a base controller
/// tracking its path in the map frame does). A robot that runs into something (its base, a
/// link, what it holds) stops there with [`FailureKind::Collision`], localized (if it can be)
/// for whatever comes next.
pub fn follow(env: &mut Env, trajectory: &Trajectory) -> Outcome {
    for piece in pieces(trajectory) {
        let start = piece.sample(0.0).q;
        let end = piece.sample(piece.duration_s()).q;
        let base_moves = (0..3).any(|i| (end[i] - start[i]).abs() > 1e-9);
        if let Err(fault) = env.robot.follow(&piece) {
            let collided = matches!(fault, crate::backend::Fault::Collision { .. });
            if collided {
                // The step fails on the bump either way; a lost base says so in the trace.
                let _ = localize(env);
            }
            return Err(fault.into());
        }
        if base_moves {
            localize(env)?;
        }
    }
    Ok(())
}

/// The trajectory cut where the base has travelled [`LOCALIZE_EVERY_M`] since the last cut
/// (turns counted at 1 m), as trajectories sampled every [`PIECE_STEP_S`]; one piece when
/// the base travels less (or stays).
fn pieces(trajectory: &Trajectory) -> Vec<Trajectory> {
    let duration = trajectory.duration_s();
    let n = (duration / PIECE_STEP_S).ceil().max(1.0) as usize;
    let dt = duration / n as f64;
    let mut out = Vec::new();
    let mut waypoints = vec![trajectory.sample(0.0).q];
    let mut travelled = 0.0;
    for k in 1..=n {
        let mut q = trajectory.sample(dt * k as f64).q;
        let last = waypoints.last().expect("a piece has its start");
        // The heading unwrapped against the last sample: the pieces interpolate between
        // samples, and a turn through +-pi must not become a turn the other way round.
        let turn = crate::geom::wrap_angle(q[2] - last[2]);
        q[2] = last[2] + turn;
        travelled += (q[0] - last[0]).hypot(q[1] - last[1]) + turn.abs();
        waypoints.push(q);
        if travelled >= LOCALIZE_EVERY_M && k < n {
            let start = waypoints.last().cloned().expect("just pushed");
            out.push(Trajectory::sampled(std::mem::replace(&mut waypoints, vec![start]), dt));
            travelled = 0.0;
        }
    }
    if out.is_empty() {
        return vec![trajectory.clone()];
    }
    out.push(Trajectory::sampled(waypoints, dt));
    out
}

/// How finely a trajectory cut into pieces is sampled: the simulated controller's cycle.
const PIECE_STEP_S: f64 = 0.02;

/// Speed scale of motions in contact or near it (approach, insert, lift).
pub const SLOW: f64 = 0.5;

/// Move cartesian goal: the tool from where it is to `target` on a straight line, the arm
/// alone, with `allow` added to the scene's allowed contacts. Returns the timed trajectory
/// without running it.
pub fn line(env: &mut Env, target: &Iso3, allow: &[(Entity, Entity)]) -> Result<Trajectory, Failure> {
    line_moving(env, target, allow, Mode::ArmOnly)
}

/// [`line`], with the base joining in where the arm alone runs out of reach.
pub fn line_reaching(env: &mut Env, target: &Iso3, allow: &[(Entity, Entity)]) -> Result<Trajectory, Failure> {
    line(env, target, allow).or_else(|_| line_moving(env, target, allow, Mode::WholeBody))
}

/// [`line`], moving what `mode` moves: with the base too (whole-body IK at every step, the
/// base's share commanded through eq. 3.12) where the arm alone runs out of reach.
fn line_moving(env: &mut Env, target: &Iso3, allow: &[(Entity, Entity)], mode: Mode) -> Result<Trajectory, Failure> {
    let start = env.robot.configuration();
    let mut scene: Scene = env.belief.scene.clone();
    for &(a, b) in allow {
        scene.allow(a, b, env.model);
    }
    let path = line_path(env, &start, target, &scene, mode)?;
    let limits = planning::MotionLimits::of(env.model, SLOW)?;
    let space = Space::new(&env.model.chain, Group::of_mode(&env.model.chain, mode), planning::Metric::default());
    Ok(Trajectory::along(&space, &path, &limits))
}

/// The straight tool line from `start` to `target` in `scene`, moving what `mode` moves.
fn line_path(
    env: &mut Env,
    start: &[f64],
    target: &Iso3,
    scene: &Scene,
    mode: Mode,
) -> Result<planning::Path, Failure> {
    let template = open_hand_values(env.model);
    let group = Group::of_mode(&env.model.chain, mode);
    let mut v = planning::validator(env.model, scene, &template, group, &PlanOptions::default())?;
    let options = CartesianOptions { mode, ..CartesianOptions::default() };
    planning::straight_line(&mut v, &mut env.solver, start, target, &options)
        .map_err(|e| infeasible(format!("the tool cannot move straight there: {e}")))
}

/// Plan IK: a collision-free configuration with the tool at `target`, from `seed` and then
/// from random restarts, moving what `mode` moves. In whole-body mode the base is drawn
/// toward the seed's base (the platform location) with weight `pull`, and the arm away from
/// singularities, in the IK's null space.
pub fn solve(env: &mut Env, target: &Iso3, seed: &[f64], mode: Mode, scene: &Scene) -> Option<Vec<f64>> {
    solve_pulled(env, target, seed, mode, scene, 2.0)
}

fn solve_pulled(env: &mut Env, target: &Iso3, seed: &[f64], mode: Mode, scene: &Scene, pull: f64) -> Option<Vec<f64>> {
    let model = env.model;
    let mut checker = scene.checker(model);
    let mut values = open_hand_values(model);
    let near = crate::kinematics::BaseNear { base: [seed[0], seed[1], seed[2]], weight: pull };
    let comfort = crate::kinematics::Manipulability { weight: 0.5 };
    let costs: Vec<&dyn crate::kinematics::Cost> =
        if mode == Mode::WholeBody { vec![&near, &comfort] } else { Vec::new() };
    let options = IkOptions { mode, budget: Budget::Attempts(1), ..IkOptions::default() };
    let mut attempt_seed = seed.to_vec();
    for attempt in 0..IK_ATTEMPTS {
        if attempt > 0 {
            env.solver.restart(&mut attempt_seed, seed, target, Mode::ArmOnly, &mut env.rng);
        }
        let Ok(solution) = env.solver.solve(target, &attempt_seed, &options, &costs, &mut env.rng) else { continue };
        model.set_chain_config(&mut values, &solution.q);
        if checker.first_contact(&values).is_none() {
            return Some(solution.q);
        }
    }
    None
}

const IK_ATTEMPTS: usize = 30;

/// A configuration at the pose an approach starts from (`pre`), chosen so that the arm alone
/// also reaches the pose it ends at (`end`): the end pose is solved first (the arm from
/// `seed`'s base, else the base moving near it, less and less tightly held to it), then the
/// start pose from there, and kept only if the straight tool line from it to the end pose is
/// free in `end_scene`: that line then runs with the base still. At the end pose the robot
/// and what it holds stay `clearance_m` from what they may not touch.
pub fn approach_config(
    env: &mut Env,
    end: &Iso3,
    pre: &Iso3,
    seed: &[f64],
    (end_scene, pre_scene): (&Scene, &Scene),
    clearance_m: f64,
) -> Option<Vec<f64>> {
    for attempt in 0..APPROACH_TRIES {
        let at_end = match attempt {
            0 => solve(env, end, seed, Mode::ArmOnly, end_scene),
            k => solve_pulled(env, end, seed, Mode::WholeBody, end_scene, 2.0 / k as f64),
        };
        let clear = |q: &Vec<f64>| {
            let mut values = open_hand_values(env.model);
            env.model.set_chain_config(&mut values, q);
            clearance_m <= 0.0 || end_scene.checker(env.model).clearance(&values) >= clearance_m
        };
        if let Some(at_end) = at_end.filter(clear)
            && let Some(q) = solve(env, pre, &at_end, Mode::ArmOnly, pre_scene)
            && line_path(env, &q, end, end_scene, Mode::ArmOnly).is_ok()
        {
            return Some(q);
        }
    }
    None
}

const APPROACH_TRIES: usize = 4;

/// The tool's pose at the configuration the robot reports.
pub fn tool_pose(env: &Env) -> Iso3 {
    env.model.chain.tip(&env.robot.configuration())
}

/// The tool moved by `dz` along world z.
pub fn raised(pose: &Iso3, dz: f64) -> Iso3 {
    Iso3::translation(0.0, 0.0, dz) * pose
}
