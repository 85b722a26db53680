//! The motion layer every skill calls: a planning scene with collision checking, RRT-Connect
//! in joint space for the arm, the base or both (thesis section 3.8, integrated motion
//! planning), straight-line tool motion, and time parameterization under the robot's limits.
//!
//! **Invariant:** every path this module returns is collision-free at its validator's
//! resolution, starts exactly at the start and ends exactly at the goal; every trajectory
//! respects the velocity and acceleration limits it was timed with.

pub mod cartesian;
mod rays;
pub mod rrt;
pub mod scene;
pub(crate) mod shapes;
pub mod space;
pub mod time;

pub use cartesian::{CartesianError, CartesianOptions, straight_line};
pub use rays::RayCaster;
pub use rrt::{Path, RrtOptions, rrt_connect};
pub use scene::{Checker, Contact, Entity, ObjectId, ObjectKind, Scene, SceneError, SceneSelfDistances};
pub use shapes::{Overlap, overlapping_pairs};
pub use space::{Group, Metric, Resolution, Space, Validator};
pub use time::{BadLimit, MotionLimits, State, Trajectory};

use crate::kinematics::Mode;
use crate::robot::{JointValues, Robot};

/// Why a joint-space motion was not planned. Everything but `Exhausted` is found before any
/// planning time is spent.
#[derive(Clone, Debug, PartialEq)]
pub enum PlanError {
    EmptyGroup,
    BadResolution,
    BadBudget,
    WrongLength {
        which: &'static str,
        expected: usize,
        found: usize,
    },
    NotFinite {
        which: &'static str,
    },
    OutsideLimits {
        which: &'static str,
        coordinate: String,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// The goal differs from the start in a coordinate the group does not move.
    OutsideGroup {
        coordinate: String,
    },
    InCollision {
        which: &'static str,
        a: String,
        b: String,
    },
    Exhausted {
        nodes: usize,
    },
}

impl std::fmt::Display for PlanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanError::EmptyGroup => write!(f, "the joint group is empty: there is nothing to move"),
            PlanError::BadResolution => write!(f, "the edge-checking resolution must be positive"),
            PlanError::BadBudget => write!(f, "the planning budget must be positive"),
            PlanError::WrongLength { which, expected, found } => {
                write!(f, "the {which} has {found} coordinates; the chain has {expected}")
            }
            PlanError::NotFinite { which } => write!(f, "the {which} has a NaN or infinite coordinate"),
            PlanError::OutsideLimits { which, coordinate, value, lower, upper } => {
                write!(f, "the {which} puts `{coordinate}` at {value:.4}, outside its limits [{lower:.4}, {upper:.4}]")
            }
            PlanError::OutsideGroup { coordinate } => {
                write!(f, "the goal moves `{coordinate}`, which the joint group keeps still")
            }
            PlanError::InCollision { which, a, b } => write!(f, "the {which} is in collision: {a} touches {b}"),
            PlanError::Exhausted { nodes } => {
                write!(f, "no collision-free path found ({nodes} configurations explored)")
            }
        }
    }
}

impl std::error::Error for PlanError {}

/// How joint-space motions are planned.
#[derive(Clone, Copy, Debug, Default)]
pub struct PlanOptions {
    pub resolution: Resolution,
    pub metric: Metric,
    pub rrt: RrtOptions,
}

/// A collision-free joint-space path from `start` to `goal` moving only `group`. Joints
/// outside the chain (the gripper's) stay as in `template`.
pub fn plan(
    robot: &Robot,
    scene: &Scene,
    template: &JointValues,
    start: &[f64],
    goal: &[f64],
    group: Group,
    options: &PlanOptions,
) -> Result<Path, PlanError> {
    let mut v = validator(robot, scene, template, group, options)?;
    check_endpoints(&mut v, start, goal)?;
    rrt_connect(&mut v, start, goal, &options.rrt).map_err(|e| PlanError::Exhausted { nodes: e.nodes })
}

/// The traditional approach of thesis section 3.9.1: the base moves first (the arm held at
/// its start), then the arm (the base at its goal), each planned on its own, one after the
/// other. When the arm as it is would hit something at the goal's base, the arm moves first
/// (at the start's base) and then the base: still one after the other. Returns the groups
/// and their paths in the order they run.
pub fn plan_sequential(
    robot: &Robot,
    scene: &Scene,
    template: &JointValues,
    start: &[f64],
    goal: &[f64],
    options: &PlanOptions,
) -> Result<Vec<(Group, Path)>, PlanError> {
    let chain = &robot.chain;
    let (base, arm) = (Group::of_mode(chain, Mode::BaseOnly), Group::of_mode(chain, Mode::ArmOnly));
    let mut via = start.to_vec();
    via[..3].copy_from_slice(goal.get(..3).ok_or(PlanError::WrongLength {
        which: "goal",
        expected: chain.dof(),
        found: goal.len(),
    })?);
    let base_first = match plan(robot, scene, template, start, &via, base.clone(), options) {
        Ok(path) => path,
        Err(PlanError::InCollision { which: "goal", .. }) => {
            let mut via = goal.to_vec();
            via[..3].copy_from_slice(&start[..3]);
            let arm_path = plan(robot, scene, template, start, &via, arm.clone(), options)?;
            let base_path = plan(robot, scene, template, &via, goal, base.clone(), options)?;
            return Ok(vec![(arm, arm_path), (base, base_path)]);
        }
        Err(e) => return Err(e),
    };
    let arm_path = plan(robot, scene, template, &via, goal, arm.clone(), options)?;
    Ok(vec![(base, base_first), (arm, arm_path)])
}

/// A validator for `group`, after checking the options.
pub fn validator<'a>(
    robot: &'a Robot,
    scene: &'a Scene,
    template: &JointValues,
    group: Group,
    options: &PlanOptions,
) -> Result<Validator<'a>, PlanError> {
    if group.is_empty() {
        return Err(PlanError::EmptyGroup);
    }
    if !options.resolution.is_valid() {
        return Err(PlanError::BadResolution);
    }
    if options.rrt.budget.is_zero()
        || options.rrt.nodes == 0
        || !(options.rrt.step.is_finite() && options.rrt.step > 0.0)
    {
        return Err(PlanError::BadBudget);
    }
    let space = Space::new(&robot.chain, group, options.metric);
    Ok(Validator::new(space, scene.checker(robot), robot, template.clone(), options.resolution))
}

/// Start and goal must be full, finite, within limits, equal outside the group, and free.
pub fn check_endpoints(v: &mut Validator, start: &[f64], goal: &[f64]) -> Result<(), PlanError> {
    let chain = v.space.chain;
    let n = chain.dof();
    for (which, q) in [("start", start), ("goal", goal)] {
        if q.len() != n {
            return Err(PlanError::WrongLength { which, expected: n, found: q.len() });
        }
        if !q.iter().all(|c| c.is_finite()) {
            return Err(PlanError::NotFinite { which });
        }
        for (i, &value) in q.iter().enumerate() {
            let l = chain.limits(i);
            if !chain.wraps(i) && !l.contains(value) {
                return Err(PlanError::OutsideLimits {
                    which,
                    coordinate: v.coordinate_name(i),
                    value,
                    lower: l.lower,
                    upper: l.upper,
                });
            }
        }
    }
    for i in 0..n {
        if !v.space.group.moves(i) && (goal[i] - start[i]).abs() > 1e-12 {
            return Err(PlanError::OutsideGroup { coordinate: v.coordinate_name(i) });
        }
    }
    for (which, q) in [("start", start), ("goal", goal)] {
        if let Some(contact) = v.contact(q) {
            let (a, b) = v.describe(&contact);
            return Err(PlanError::InCollision { which, a, b });
        }
    }
    Ok(())
}

/// A scene of a world file: the table, the obstacles, and `parts` (name, shape, resting
/// plane's outward normal, placement) resting on the table.
pub fn world_scene<'p>(
    robot: &Robot,
    world: &crate::parts::World,
    parts: impl IntoIterator<Item = (&'p str, &'p crate::geom::shape::Shape, crate::geom::Dir3, crate::parts::PlanarPose)>,
) -> Result<(Scene, Vec<ObjectId>), SceneError> {
    let (mut scene, _) = fixtures_scene(robot, world)?;
    let mut ids = Vec::new();
    for (name, shape, rest, pose) in parts {
        let world_from_part = crate::parts::world::resting_pose(shape, &rest, &pose, &world.table);
        ids.push(scene.add(name, ObjectKind::Part, shape, lifted(world_from_part))?);
    }
    Ok((scene, ids))
}

/// A scene with the world's table, obstacles and walls only; returns the table's id too.
pub fn fixtures_scene(robot: &Robot, world: &crate::parts::World) -> Result<(Scene, ObjectId), SceneError> {
    use crate::geom::{Iso3, shape::Shape};
    let mut scene = Scene::new(robot);
    let t = &world.table;
    let table = Shape::Box { half_extents_m: t.size_m * 0.5 };
    let table = scene.add(
        "table",
        ObjectKind::Table,
        &table,
        Iso3::translation(t.center_xy_m[0], t.center_xy_m[1], 0.5 * t.size_m.z),
    )?;
    for (i, o) in world.obstacles.iter().enumerate() {
        scene.add(&format!("obstacle {}", i + 1), ObjectKind::Obstacle, &o.shape, o.world_from_obstacle)?;
    }
    for (i, (pose, wall)) in world.room.iter().flat_map(crate::parts::Room::wall_solids).enumerate() {
        scene.add(&format!("wall {}", i + 1), ObjectKind::Obstacle, &wall, pose)?;
    }
    Ok((scene, table))
}

/// Resting exactly on the table top touches it: a part on the table goes into the scene a
/// hair (0.1 mm) higher, so that lying there is not a collision with the table.
pub fn lifted(world_from_part: crate::geom::Iso3) -> crate::geom::Iso3 {
    crate::geom::Iso3::translation(0.0, 0.0, 1e-4) * world_from_part
}
