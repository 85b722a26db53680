//! The simulated robot: on a simulated clock, seeded, its parts and arm on physics
//! (`stage`).
//!
//! - The arm follows trajectories exactly; the base drifts: every motion's displacement is
//!   scaled by a per-run error and its heading disturbed in proportion to the distance, while
//!   odometry reports the commanded motion. So what the robot believes and where it is part
//!   ways as it drives, as on a real mobile base.
//! - Cameras detect a part only when its origin projects into the image within range, with
//!   Gaussian pose noise.
//! - The parts are rigid bodies on physics, and so are the links above the base (kinematic,
//!   following the true configuration): parts rest, are pushed and fall; a link or the held
//!   part that runs into the static world or shoves a part stops the robot with
//!   [`Fault::Collision`] (`stage` says when).
//! - The gripper closes on a part only if the part is really between the fingers (it fits the
//!   opening and the tool centre lies within it); closing centres it between the fingers. A
//!   held part moves with the gripper; released, physics lets it fall and settle.
//! - An insert goes home only when the held part arrives within the chamfer of its mated pose
//!   (across the insertion axis, and in angle), before the motion and again at its end against
//!   where the base part then stands; otherwise it jams and the arm backs off.
//! - Objects nobody described (`object NAME : unknown`) stand upright on the table in their
//!   true shapes. Depth images are rendered by ray casting against the table, the obstacles,
//!   the parts and the objects, with each camera's noise. Closing the fingers on an object is
//!   judged by the kinematic oracle of `synthesis::oracle` on its true shape: a finger that
//!   hits it on the way in, or contacts out of force closure, and the object is not held; held,
//!   it is centred between the contacts (its turn is not modelled).
//! - Objects declared `cylinder` are very light upright rolls (thesis section 5.5.3), pushed
//!   by the fingers as `backend::fingers` describes: a push from higher than r / mu over the
//!   table tilts one and, carried far enough, tips it over (it then lies on its side); a
//!   lower one slides it. The two fingers close together, so off-centre the near one pushes
//!   the roll until the far one touches.
//! - [`Robot::squeeze`](super::Robot::squeeze) runs arm and fingers together in control
//!   cycles and reads the pads' tactile pressure: next to nothing while a finger pushes a
//!   light roll, growing with the squeeze once both hold it in force closure (then it rides
//!   with the tool); out of force closure the squeeze drives it out of the hand.
//!   Squeezing models objects only: the fingers pass through parts, which `Grip::Close`
//!   closes on in one go (as on objects).
//! - Where the base's true shapes enter the table, an obstacle or a wall deeper than 1 mm (its
//!   odometry drifted; plans keep the believed base clear), its bumpers stop it: the motion
//!   ends there with [`Fault::Collision`] and the bump is recorded (`Truth::base_bumps`).
//! - The laser scanners are ray cast at their true poses against the true solids (table,
//!   obstacles, the room's walls, parts and objects), each range with Gaussian noise; a beam
//!   that meets nothing within range returns nothing.
//! - The world file is the robot's map, and the true world may stand off it
//!   ([`Noise::survey_m`]): the table with everything on it, each obstacle and the room each
//!   moved by their own draw, as a world measured by hand is. Scans, bumpers and grasps meet
//!   the true world; the skills know only the file.
//! - Faults: `grasp_slip` (the part slips out as the fingers close), `detect_fail` (a part in
//!   view is not detected), `base_drift` (extra heading drift per square root of a metre driven)
//!   and `lidar_off` (every scan fails).
//!
//! The dry-run robot ([`SimRobot::dry`]) is the same machine with no noise and no faults.

use super::fingers::{self, MAX_SQUEEZE_M, PUSH_KPA, SQUEEZE_KPA_PER_M};
use super::physics::Material;
use super::stage::{PartBody, Stage};
use super::{Bump, Fault, Grip, Mate, Robot as RobotTrait, Tactile, Truth};
use crate::assembly::{Assembly, ObjectId, PartId};
use crate::geom::shape::Shape;
use crate::geom::{Dir3, Iso3, Pt3, Rot3, Vec3, wrap_angle};
use crate::parts::Table;
use crate::perception::{DepthCamera, DepthImage};
use crate::planning::{RayCaster, Trajectory};
use crate::robot::Robot;
use crate::synthesis::oracle::{self, Fingers, Verdict};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

/// Probabilities and rates of injected faults.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Faults {
    /// Chance that a part slips out as the gripper closes on it.
    pub grasp_slip: f64,
    /// Chance that a detection of a part in view fails.
    pub detect_fail: f64,
    /// Extra heading drift of the base, radians per square root of a metre driven (a
    /// random walk's standard deviation).
    pub base_drift: f64,
    /// The laser scanners are switched off: every scan fails.
    pub lidar_off: bool,
}

/// Why a `--faults` specification does not parse; each names the entry.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FaultsError {
    #[error("`{entry}` is not KEY=VALUE")]
    NotKeyValue { entry: String },
    #[error("`{key}` is given twice")]
    GivenTwice { key: String },
    #[error("`{value}` in `{entry}` is not a number")]
    NotANumber { value: String, entry: String },
    #[error("unknown fault `{key}`; the faults are grasp_slip, detect_fail, base_drift and lidar_off")]
    Unknown { key: String },
    #[error("`{entry}`: {key} must be a probability from 0 to 1")]
    NotAProbability { entry: String, key: String },
    #[error("`{entry}`: base_drift must be 0 or more (radians per square root of a metre)")]
    BadDrift { entry: String },
    #[error("`{entry}`: lidar_off is a switch; write `lidar_off` alone")]
    SwitchWithValue { entry: String },
}

impl Faults {
    /// Parses `grasp_slip=0.1,detect_fail=0.1,base_drift=0.01,lidar_off` (the last a switch).
    pub fn parse(spec: &str) -> Result<Faults, FaultsError> {
        let mut faults = Faults::default();
        let mut given: Vec<&str> = Vec::new();
        for entry in spec.split(',').map(str::trim).filter(|e| !e.is_empty()) {
            if entry.split('=').next().map(str::trim) == Some("lidar_off") {
                if given.contains(&"lidar_off") {
                    return Err(FaultsError::GivenTwice { key: "lidar_off".into() });
                }
                if entry != "lidar_off" {
                    return Err(FaultsError::SwitchWithValue { entry: entry.into() });
                }
                given.push("lidar_off");
                faults.lidar_off = true;
                continue;
            }
            let (key, value) = entry.split_once('=').ok_or_else(|| FaultsError::NotKeyValue { entry: entry.into() })?;
            let key = key.trim();
            if given.contains(&key) {
                return Err(FaultsError::GivenTwice { key: key.into() });
            }
            given.push(key);
            let v: f64 = value
                .trim()
                .parse()
                .map_err(|_| FaultsError::NotANumber { value: value.into(), entry: entry.into() })?;
            let slot = match key {
                "grasp_slip" => &mut faults.grasp_slip,
                "detect_fail" => &mut faults.detect_fail,
                "base_drift" => &mut faults.base_drift,
                other => return Err(FaultsError::Unknown { key: other.into() }),
            };
            let probability = key != "base_drift";
            if !v.is_finite() || v < 0.0 || (probability && v > 1.0) {
                return Err(if probability {
                    FaultsError::NotAProbability { entry: entry.into(), key: key.into() }
                } else {
                    FaultsError::BadDrift { entry: entry.into() }
                });
            }
            *slot = v;
        }
        Ok(faults)
    }
}

/// Sensor and actuator noise (standard deviations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// Scale error of base displacements (drawn once per run).
    pub base_scale: f64,
    /// Heading random walk of the base, radians per square root of a metre driven.
    pub base_heading_per_m: f64,
    /// Detection error of a part's position (each axis) and orientation.
    pub detect_m: f64,
    pub detect_rad: f64,
    /// How far the true world stands from where its file says (each axis of the floor plan,
    /// drawn once per run on a stream of its own): the table with everything on it, every
    /// obstacle and the room's walls each moved by their own error. The world file is the
    /// robot's map, so this is the map's error, what keeps a real base's localization a
    /// centimetre or so off (0 reads the file as the exact truth).
    pub survey_m: f64,
}

impl Noise {
    pub const NONE: Noise =
        Noise { base_scale: 0.0, base_heading_per_m: 0.0, detect_m: 0.0, detect_rad: 0.0, survey_m: 0.0 };
}

impl Default for Noise {
    fn default() -> Self {
        Noise { base_scale: 0.01, base_heading_per_m: 0.005, detect_m: 0.001, detect_rad: 0.005, survey_m: 0.0 }
    }
}

/// Everything that makes one simulated run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    pub seed: u64,
    pub noise: Noise,
    pub faults: Faults,
    /// How far across the insertion axis, and in angle, a part may arrive and still slide in.
    pub chamfer_m: f64,
    pub chamfer_rad: f64,
    /// Time to open or close the gripper, and to take a detection.
    pub grip_s: f64,
    pub detect_s: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            seed: 1,
            noise: Noise::default(),
            faults: Faults::default(),
            chamfer_m: 0.003,
            chamfer_rad: 0.05,
            grip_s: 0.8,
            detect_s: 0.5,
        }
    }
}

/// Rigidly joined parts: one part at first, more after inserts.
#[derive(Clone, Debug)]
struct Body {
    parts: Vec<(PartId, Iso3)>,
    world_from_body: Iso3,
}

/// An object nobody described: its true shape and where it stands.
#[derive(Clone, Debug)]
struct Object {
    id: ObjectId,
    name: String,
    shape: Shape,
    world_from_object: Iso3,
    /// A light roll that a finger's push may tip over (an `object NAME : cylinder`).
    light: bool,
    tipped: bool,
    /// How far fingers have pushed it in the contact going on (a tall roll tilts; see
    /// `fingers`), and whether they pushed it this step.
    pushed_m: f64,
    pushed_now: bool,
}

impl Object {
    /// The height of its lowest point.
    fn foot_z(&self) -> f64 {
        let up = Dir3::new_normalize(self.world_from_object.rotation.inverse() * Vec3::z());
        self.world_from_object.translation.z + self.shape.support_interval(&up).0
    }

    /// Whether a push of `push_m` at `height_m` over its foot knocks it over: a light roll
    /// pushed past its tipping point (`fingers::push_limit_m`).
    fn falls_when_pushed(&self, push_m: f64, height_m: f64) -> bool {
        match (self.light, &self.shape) {
            (true, Shape::Cylinder { radius_m, half_height_m }) => {
                push_m > fingers::push_limit_m(height_m, *radius_m, *half_height_m)
            }
            _ => false,
        }
    }
}

/// What the gripper holds: a body of parts or an object, by index.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Holding {
    Body(usize),
    Object(usize),
}

/// A simulated mobile manipulator in a world of parts on a table.
pub struct SimRobot {
    model: Robot,
    options: SimOptions,
    rng: StdRng,
    /// The laser scanners' noise, a stream of its own: how often the skills scan changes no
    /// other draw of the run.
    scan_rng: StdRng,
    clock_s: f64,
    /// Of `clock_s`, the time spent following trajectories.
    moving_s: f64,
    /// Arm joints as commanded (exact); base as it truly is, and as odometry reports it.
    arm: Vec<f64>,
    true_base: [f64; 3],
    odometry: [f64; 3],
    /// Per-run scale error of base displacements.
    base_scale_error: f64,
    bodies: Vec<Body>,
    shapes: Vec<Shape>,
    names: Vec<String>,
    /// Every part's mass and surface (from its part file), by part.
    masses_kg: Vec<f64>,
    frictions: Vec<f64>,
    restitutions: Vec<f64>,
    /// The true world on physics: the static solids, the bodies of parts (in `bodies`'
    /// order) and the links above the base.
    stage: Stage,
    objects: Vec<Object>,
    obstacles: Vec<(Iso3, Shape)>,
    /// The room's walls as thin boxes standing outside its polygon, in the world file's order.
    walls: Vec<(Iso3, Shape)>,
    /// The table as a solid box.
    table_solid: (Iso3, Shape),
    /// What the gripper holds and its pose in the tool frame.
    held: Option<(Holding, Iso3)>,
    /// How far apart the fingers stand.
    opening_m: f64,
    /// How far apart the fingers stood when both first touched what they hold (what a
    /// squeeze is measured from), and what their pads read.
    grip_width_m: Option<f64>,
    pressure_kpa: [f64; 2],
    table: Table,
    samples: Vec<(f64, [f64; 3])>,
    /// The base's collision shapes (the root link and what is fixed to it) in the base frame,
    /// and how far they reach from its centre in the floor plane.
    base_shapes: Vec<(Iso3, Shape)>,
    base_reach_m: f64,
    /// The table's, every obstacle's and every wall's bounding circle in the floor plane:
    /// centre, radius.
    static_circles: Vec<([f64; 2], f64)>,
    bumps: Vec<Bump>,
    /// Whether the base is inside something now (the last bump goes on).
    bumping: bool,
    /// Why the last closing held nothing (ground truth, for reports).
    last_miss: Option<String>,
    /// A part the fingers closed on that physics says they cannot lift: it slips out at the
    /// next motion (why, for the truth).
    slipping: Option<String>,
    /// Closings that held nothing, and slips.
    misses: usize,
}

/// Why a simulated robot cannot be set up for a program.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("the program has no world")]
    NoWorld,
    #[error("`{part}` has no part type")]
    NoPartType { part: String },
    #[error("`{part}` has no place in the world file")]
    NotInWorld { part: String },
    #[error("`{part}` rests on no plane")]
    NoRestingPlane { part: String },
    #[error("the arm has {joints} joints; {given} were given")]
    ArmJoints { joints: usize, given: usize },
    #[error("the physics cannot take the world: {0}")]
    Physics(#[from] super::physics::PhysicsError),
}

/// Mixed into the seed of the scanners' noise stream.
const SCAN_STREAM: u64 = 0x5ca9_1a5e_0000_0016;
/// Mixed into the seed of the survey error's stream ([`Noise::survey_m`]).
const SURVEY_STREAM: u64 = 0x5a7e_7e40_0000_0016;

/// The time step trajectories are followed at.
const STEP_S: f64 = 0.02;
/// How often the true base pose is recorded for traces.
const SAMPLE_S: f64 = 0.2;

impl SimRobot {
    /// A simulated robot at the world's start pose, the arm at `arm`, the parts where the world
    /// file puts them.
    pub fn new(model: &Robot, asm: &Assembly, arm: &[f64], options: SimOptions) -> Result<SimRobot, SimError> {
        let world = asm.world.as_ref().ok_or(SimError::NoWorld)?;
        let mut rng = StdRng::seed_from_u64(options.seed);
        let base_scale_error = gaussian(&mut rng, options.noise.base_scale);
        let mut bodies = Vec::new();
        let mut shapes = Vec::new();
        let mut names = Vec::new();
        let (mut masses_kg, mut frictions, mut restitutions) = (Vec::new(), Vec::new(), Vec::new());
        for (i, part) in asm.parts.iter().enumerate() {
            let ty = asm.part_type(PartId(i as u32)).ok_or_else(|| SimError::NoPartType { part: part.name.clone() })?;
            let placement = world
                .parts
                .iter()
                .find(|w| w.name == part.name)
                .ok_or_else(|| SimError::NotInWorld { part: part.name.clone() })?;
            let plane =
                ty.plane_id(&placement.rest).ok_or_else(|| SimError::NoRestingPlane { part: part.name.clone() })?;
            let pose =
                crate::parts::world::resting_pose(&ty.shape, &ty.plane(plane).normal, &placement.pose, &world.table);
            bodies.push(Body { parts: vec![(PartId(i as u32), Iso3::identity())], world_from_body: pose });
            shapes.push(ty.shape.clone());
            masses_kg.push(ty.mass_or_default());
            frictions.push(ty.friction);
            restitutions.push(ty.restitution);
            names.push(part.name.clone());
        }
        let mut objects: Vec<Object> = asm
            .objects
            .iter()
            .enumerate()
            .filter_map(|(i, o)| {
                let truth = world.objects.iter().find(|t| t.name == o.name)?;
                let down = -Vec3::z_axis();
                let pose = crate::parts::world::resting_pose(&truth.shape, &down, &truth.pose, &world.table);
                Some(Object {
                    id: ObjectId(i as u32),
                    name: o.name.clone(),
                    shape: truth.shape.clone(),
                    world_from_object: pose,
                    light: o.kind == crate::assembly::ObjectKind::Cylinder,
                    tipped: false,
                    pushed_m: 0.0,
                    pushed_now: false,
                })
            })
            .collect();
        let mut obstacles: Vec<(Iso3, Shape)> =
            world.obstacles.iter().map(|o| (o.world_from_obstacle, o.shape.clone())).collect();
        let mut walls = world.room.as_ref().map(crate::parts::Room::wall_solids).unwrap_or_default();
        let start = [world.robot_start.xy_m[0], world.robot_start.xy_m[1], world.robot_start.yaw_rad];
        let n_arm = model.chain.dof() - 3;
        if arm.len() != n_arm {
            return Err(SimError::ArmJoints { joints: n_arm, given: arm.len() });
        }
        let base = base_shapes(model);
        let mut table = world.table.clone();
        // The map's error: the table (and what stands on it), each obstacle and the room
        // where the file puts them, each moved by its own draw.
        let mut survey = StdRng::seed_from_u64(options.seed ^ SURVEY_STREAM);
        let mut survey_shift = || {
            let sigma = options.noise.survey_m;
            Iso3::translation(gaussian(&mut survey, sigma), gaussian(&mut survey, sigma), 0.0)
        };
        let on_table = survey_shift();
        table.center_xy_m[0] += on_table.translation.vector.x;
        table.center_xy_m[1] += on_table.translation.vector.y;
        for body in &mut bodies {
            body.world_from_body = on_table * body.world_from_body;
        }
        for object in &mut objects {
            object.world_from_object = on_table * object.world_from_object;
        }
        for (pose, _) in &mut obstacles {
            *pose = survey_shift() * *pose;
        }
        let room = survey_shift();
        for (pose, _) in &mut walls {
            *pose = room * *pose;
        }
        let table_solid = (
            Iso3::translation(table.center_xy_m[0], table.center_xy_m[1], 0.5 * table.size_m.z),
            Shape::Box { half_extents_m: table.size_m * 0.5 },
        );
        let static_circles = std::iter::once(&table_solid)
            .chain(&obstacles)
            .chain(&walls)
            .map(|(pose, shape)| {
                let centre = pose.translation.vector;
                ([centre.x, centre.y], reach_xy(&Iso3::identity(), shape))
            })
            .collect();
        let mut robot = SimRobot {
            stage: Stage::empty(),
            model: model.clone(),
            options,
            rng,
            scan_rng: StdRng::seed_from_u64(options.seed ^ SCAN_STREAM),
            clock_s: 0.0,
            moving_s: 0.0,
            arm: arm.to_vec(),
            true_base: start,
            odometry: start,
            base_scale_error,
            bodies,
            shapes,
            names,
            masses_kg,
            frictions,
            restitutions,
            objects,
            obstacles,
            walls,
            held: None,
            opening_m: model.gripper.as_ref().map_or(0.0, |g| g.max_width_m),
            grip_width_m: None,
            pressure_kpa: [0.0; 2],
            table_solid,
            table,
            samples: vec![(0.0, start)],
            base_reach_m: base.iter().map(|(pose, shape)| reach_xy(pose, shape)).fold(0.0, f64::max),
            base_shapes: base,
            static_circles,
            bumps: Vec::new(),
            bumping: false,
            last_miss: None,
            slipping: None,
            misses: 0,
        };
        robot.stage = robot.make_stage()?;
        Ok(robot)
    }

    /// The true world as physics takes it.
    fn make_stage(&self) -> Result<Stage, super::physics::PhysicsError> {
        let mut statics = vec![(self.table_solid.0, &self.table_solid.1, "the table".to_string())];
        for (k, (pose, shape)) in self.obstacles.iter().enumerate() {
            statics.push((*pose, shape, format!("obstacle {}", k + 1)));
        }
        for (k, (pose, shape)) in self.walls.iter().enumerate() {
            statics.push((*pose, shape, format!("wall {}", k + 1)));
        }
        let parts: Vec<PartBody> = (0..self.bodies.len()).map(|b| self.part_body(b)).collect();
        let base = self.model.rigid_group(self.model.root);
        let fingers = self.model.finger_links();
        Stage::new(&statics, &parts, &self.model, &base, &fingers, &self.true_link_poses())
    }

    /// Body `b` as the stage takes it: its parts' shapes, their masses summed, the surface of
    /// its first part (the one the product is named by).
    fn part_body(&self, b: usize) -> PartBody {
        let body = &self.bodies[b];
        let first = body.parts.first().map_or(0, |(p, _)| p.0 as usize);
        PartBody {
            pieces: body.parts.iter().map(|(p, f)| (*f, self.shapes[p.0 as usize].clone())).collect(),
            world_from_body: body.world_from_body,
            mass_kg: body.parts.iter().map(|(p, _)| self.masses_kg[p.0 as usize]).sum(),
            material: Material::new(self.frictions[first], self.restitutions[first]),
            name: self.names[first].clone(),
        }
    }

    /// Every link's true pose: the base where it is, the arm as commanded, the fingers
    /// `opening_m` apart (`Robot::hand_posture`).
    fn true_link_poses(&self) -> Vec<Iso3> {
        let mut values = self.model.zero_values();
        self.model.set_chain_config(&mut values, &self.true_config());
        for (j, v) in self.model.hand_posture(self.opening_m) {
            values.joints[j.0 as usize] = v;
        }
        self.model.link_poses(&values)
    }

    /// Steps the true world through `dt_s` while the robot moves to where it now is; the parts
    /// not held go where physics puts them. A link or the held part that ran into something
    /// is the fault that stops the robot.
    fn advance(&mut self, dt_s: f64, t_s: f64) -> Result<(), Fault> {
        if dt_s <= 0.0 {
            return Ok(());
        }
        let held = match self.held {
            Some((Holding::Body(b), _)) => Some((b, self.bodies[b].world_from_body)),
            _ => None,
        };
        let poses = self.true_link_poses();
        let (hit, slid_m) = self
            .stage
            .advance(dt_s, &poses, held.map(|(_, pose)| pose))
            .map_err(|e| Fault::Simulation(format!("{e} (in the step ending at {t_s:.2} s of the run)")))?;
        if slid_m > 0.0
            && let Some((Holding::Body(b), tcp_from_held)) = self.held
        {
            // Pressed onto the table, the part slid up in the fingers.
            let world_from_tcp = self.world_from_tcp();
            let world_from_held = Iso3::translation(0.0, 0.0, slid_m) * world_from_tcp * tcp_from_held;
            self.held = Some((Holding::Body(b), world_from_tcp.inverse() * world_from_held));
            self.bodies[b].world_from_body = world_from_held;
        }
        for b in 0..self.bodies.len() {
            if held.map(|(h, _)| h) != Some(b) {
                self.bodies[b].world_from_body = self.stage.pose(b);
            }
        }
        match hit {
            Some(hit) => Err(Fault::Collision {
                link: hit.link,
                into: hit.with,
                depth_mm: hit.depth_m * 1e3,
                force_n: hit.force_n,
                t_s,
            }),
            None => Ok(()),
        }
    }

    /// The jam of a held part arriving at `arrives` off its mate with a base part at
    /// `world_from_base` by more than the chamfer (across the insertion axis, or in angle).
    fn off_the_chamfer(&self, arrives: &Iso3, world_from_base: &Iso3, mate: &Mate) -> Option<Fault> {
        let target = world_from_base * mate.base_from_held;
        let axis = world_from_base.rotation * mate.axis_in_base;
        let error = arrives.translation.vector - target.translation.vector;
        let lateral = (error - axis.into_inner() * error.dot(&axis)).norm();
        let angle = arrives.rotation.angle_to(&target.rotation);
        (lateral > self.options.chamfer_m || angle > self.options.chamfer_rad)
            .then(|| Fault::Jammed { lateral_mm: lateral * 1e3, angle_deg: angle.to_degrees() })
    }

    /// The gripper lets go of what it held, where it is.
    fn let_go(&mut self) {
        self.held = None;
        self.grip_width_m = None;
        self.stage.release();
    }

    /// Records the true base running into the table, an obstacle or a wall (deeper than
    /// 1 mm); returns the fault that stops the motion when it does.
    fn check_bumps(&mut self, t_s: f64) -> Option<Fault> {
        let [x, y, theta] = self.true_base;
        // Far from the table and every obstacle (by their bounding circles), nothing to test.
        let near = |&([cx, cy], r): &([f64; 2], f64)| (cx - x).hypot(cy - y) <= r + self.base_reach_m;
        if !self.static_circles.iter().any(near) {
            self.bumping = false;
            return None;
        }
        let world_from_base =
            Iso3::from_parts(Vec3::new(x, y, 0.0).into(), Rot3::from_axis_angle(&Vec3::z_axis(), theta));
        let mut solids: Vec<(Iso3, &Shape)> = vec![(self.table_solid.0, &self.table_solid.1)];
        solids.extend(self.obstacles.iter().map(|(pose, shape)| (*pose, shape)));
        solids.extend(self.walls.iter().map(|(pose, shape)| (*pose, shape)));
        let fixed = solids.len();
        solids.extend(self.base_shapes.iter().map(|(pose, shape)| (world_from_base * pose, shape)));
        let deepest = crate::planning::overlapping_pairs(&solids, 1e-3)
            .into_iter()
            .filter(|o| o.a < fixed && o.b >= fixed)
            .map(|o| (o.a, o.depth_m.unwrap_or(0.0)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match deepest {
            Some((k, depth_m)) => {
                let obstacles = self.obstacles.len();
                let into = match k {
                    0 => "the table".to_string(),
                    k if k <= obstacles => format!("obstacle {k}"),
                    k => format!("wall {}", k - obstacles),
                };
                match self.bumps.last_mut() {
                    Some(bump) if self.bumping => bump.depth_m = bump.depth_m.max(depth_m),
                    _ => self.bumps.push(Bump { t_s, into: into.clone(), depth_m }),
                }
                self.bumping = true;
                Some(Fault::Collision { link: "the base".into(), into, depth_mm: depth_m * 1e3, force_n: 0.0, t_s })
            }
            None => {
                self.bumping = false;
                None
            }
        }
    }

    /// The dry-run robot: the same world, no noise, no faults.
    pub fn dry(model: &Robot, asm: &Assembly, arm: &[f64]) -> Result<SimRobot, SimError> {
        let options = SimOptions { noise: Noise::NONE, faults: Faults::default(), ..SimOptions::default() };
        SimRobot::new(model, asm, arm, options)
    }

    fn true_config(&self) -> Vec<f64> {
        let mut q = self.true_base.to_vec();
        q.extend_from_slice(&self.arm);
        q
    }

    fn world_from_tcp(&self) -> Iso3 {
        self.model.chain.tip(&self.true_config())
    }

    fn body_of(&self, part: PartId) -> Option<usize> {
        self.bodies.iter().position(|b| b.parts.iter().any(|(p, _)| *p == part))
    }

    fn world_from_part(&self, part: PartId) -> Option<Iso3> {
        let b = &self.bodies[self.body_of(part)?];
        let (_, body_from_part) = b.parts.iter().find(|(p, _)| *p == part)?;
        Some(b.world_from_body * body_from_part)
    }

    /// Moves the base by the commanded odometry change from `from` to `to`, with the run's
    /// actuation error.
    fn drive(&mut self, from: [f64; 3], to: [f64; 3]) {
        let (s, c) = from[2].sin_cos();
        let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
        // The displacement in the base frame, as the wheels see it.
        let (fx, fy) = (c * dx + s * dy, -s * dx + c * dy);
        let dtheta = wrap_angle(to[2] - from[2]);
        let distance = (dx * dx + dy * dy).sqrt();
        let scale = 1.0 + self.base_scale_error;
        let heading_sigma = self.options.noise.base_heading_per_m + self.options.faults.base_drift;
        // A random walk: over a drive of d metres the heading wanders by sigma * sqrt(d).
        let heading_error = gaussian(&mut self.rng, heading_sigma * distance.sqrt());
        let (ts, tc) = self.true_base[2].sin_cos();
        self.true_base[0] += scale * (tc * fx - ts * fy);
        self.true_base[1] += scale * (ts * fx + tc * fy);
        self.true_base[2] = wrap_angle(self.true_base[2] + scale * dtheta + heading_error);
        self.odometry = to;
    }

    /// Follows `trajectory` from its start to `until_s`, the fingers' distance apart changing
    /// at `width_rate_m_s` meanwhile.
    fn run(&mut self, trajectory: &Trajectory, until_s: f64, width_rate_m_s: f64) -> Result<(), Fault> {
        let n = self.model.chain.dof();
        let first = trajectory.sample(0.0);
        if first.q.len() != n {
            return Err(Fault::BadTrajectory { expected: n, found: first.q.len() });
        }
        // A grip too weak for its part: the part stays, the fingers close on nothing.
        if let Some(why) = self.slipping.take() {
            self.let_go();
            self.closed_empty(why);
        }
        let mut previous = self.odometry;
        let mut t = 0.0;
        let mut since_sample = 0.0;
        let mut before = 0.0;
        loop {
            let last = t >= until_s;
            let state = trajectory.sample(t.min(until_s));
            let commanded = [state.q[0], state.q[1], state.q[2]];
            let base_moves = commanded != previous;
            self.drive(previous, commanded);
            previous = commanded;
            if base_moves && let Some(fault) = self.check_bumps(self.clock_s + t.min(until_s)) {
                // The bumpers stop the robot where it touched.
                let stopped_s = t.min(until_s);
                self.samples.push((self.clock_s + stopped_s, self.true_base));
                self.clock_s += stopped_s;
                self.moving_s += stopped_s;
                return Err(fault);
            }
            self.arm.copy_from_slice(&state.q[3..]);
            self.carry_held();
            for o in &mut self.objects {
                o.pushed_now = false;
            }
            let dt = t.min(until_s) - before;
            before = t.min(until_s);
            if width_rate_m_s != 0.0 {
                self.move_fingers(self.opening_m + width_rate_m_s * dt);
            }
            self.push_light_objects();
            if let Err(fault) = self.advance(dt, self.clock_s + before) {
                // The arm stops where it touched.
                self.samples.push((self.clock_s + before, self.true_base));
                self.clock_s += before;
                self.moving_s += before;
                return Err(fault);
            }
            // A roll no finger pushes in a step stands again.
            if dt > 0.0 {
                for o in self.objects.iter_mut().filter(|o| !o.pushed_now) {
                    o.pushed_m = 0.0;
                }
            }
            if since_sample >= SAMPLE_S || last {
                self.samples.push((self.clock_s + t.min(until_s), self.true_base));
                since_sample = 0.0;
            }
            if last {
                break;
            }
            t += STEP_S;
            since_sample += STEP_S;
        }
        self.clock_s += until_s;
        self.moving_s += until_s;
        Ok(())
    }

    /// Puts what the gripper holds where the tool holds it.
    fn carry_held(&mut self) {
        if let Some((holding, tcp_from_held)) = self.held {
            let pose = self.world_from_tcp() * tcp_from_held;
            match holding {
                Holding::Body(b) => self.bodies[b].world_from_body = pose,
                Holding::Object(o) => self.objects[o].world_from_object = pose,
            }
        }
    }

    /// Fingers that stand in a light roll push it: it tips over, or slides out of their way.
    fn push_light_objects(&mut self) {
        let world_from_tcp = self.world_from_tcp();
        let held = self.held.map(|(h, _)| h);
        for o in 0..self.objects.len() {
            let object = &self.objects[o];
            if !object.light || object.tipped || held == Some(Holding::Object(o)) {
                continue;
            }
            let Shape::Cylinder { radius_m, half_height_m } = object.shape else { continue };
            let Some(push) = fingers::finger_push(
                &world_from_tcp,
                self.opening_m,
                &object.world_from_object,
                radius_m,
                half_height_m,
            ) else {
                continue;
            };
            // The roll gives way as deep as the finger stands in it.
            self.push_object(o, &push.direction, push.depth_m, push.height_m);
        }
    }

    /// A finger pushes object `o` by `amount_m` along `direction` (its horizontal part), at
    /// `height_m` over its foot: a light roll tall enough to tilt falls once the pushes of
    /// this contact add up past its tipping point; otherwise the object slides.
    fn push_object(&mut self, o: usize, direction: &Vec3, amount_m: f64, height_m: f64) {
        let horizontal = Vec3::new(direction.x, direction.y, 0.0);
        let Some(along) = horizontal.try_normalize(1e-9) else { return };
        let object = &mut self.objects[o];
        object.pushed_now = true;
        object.pushed_m += amount_m;
        if object.falls_when_pushed(object.pushed_m, height_m) {
            self.tip(o, &along);
            return;
        }
        let shift = along * amount_m;
        object.world_from_object = Iso3::translation(shift.x, shift.y, 0.0) * object.world_from_object;
    }

    /// The fingers move to `to_m` apart within one step (clamped to the gripper's range):
    /// what they hold they squeeze (or let go, opening past it); closing on a standing object,
    /// the near finger pushes it until the far one touches, and both touching in force
    /// closure hold it. Sets what the pads read.
    fn move_fingers(&mut self, to_m: f64) {
        let to_m = to_m.clamp(0.0, self.max_width_m());
        self.pressure_kpa = [0.0; 2];
        if let Some((holding, _)) = self.held {
            let grip = self.grip_width_m.unwrap_or(self.opening_m);
            if to_m >= grip {
                self.let_go();
                self.settle(holding);
                self.opening_m = to_m;
            } else {
                let squeeze = (grip - to_m).min(MAX_SQUEEZE_M);
                self.opening_m = grip - squeeze;
                self.pressure_kpa = [SQUEEZE_KPA_PER_M * squeeze; 2];
            }
            return;
        }
        let travel = 0.5 * (self.opening_m - to_m);
        if travel > 0.0 {
            let world_from_tcp = self.world_from_tcp();
            let closing = [-(world_from_tcp.rotation * Vec3::y()), world_from_tcp.rotation * Vec3::y()];
            let pad = Fingers::default();
            for o in 0..self.objects.len() {
                let object = &self.objects[o];
                if object.tipped {
                    continue;
                }
                let foot_z = object.foot_z();
                let caster = RayCaster::new(&[(object.world_from_object, &object.shape)]);
                let touches = oracle::touches(&caster, &world_from_tcp, self.opening_m, &pad);
                let reached = touches.map(|t| t.filter(|t| t.distance_m <= travel));
                match reached {
                    [None, None] => continue,
                    [Some(t), None] | [None, Some(t)] => {
                        // One finger touches: it pushes the object the rest of its travel.
                        let finger = if reached[0].is_some() { 0 } else { 1 };
                        self.push_object(o, &closing[finger], travel - t.distance_m, t.point.z - foot_z);
                        self.pressure_kpa[finger] = PUSH_KPA;
                    }
                    [Some(a), Some(b)] => self.close_on(o, [a, b], travel, foot_z, &world_from_tcp),
                }
                break;
            }
        }
        if self.held.is_none() {
            self.opening_m = to_m;
        }
    }

    /// Both fingers reach object `o` within this step's `travel`: the nearer one pushes it
    /// until the other touches; in force closure they hold it and squeeze it for the rest of
    /// their travel; out of force closure the squeeze drives it out of the hand.
    fn close_on(&mut self, o: usize, touches: [oracle::Touch; 2], travel: f64, foot_z: f64, world_from_tcp: &Iso3) {
        let y = world_from_tcp.rotation * Vec3::y();
        let first = if touches[0].distance_m <= touches[1].distance_m { 0 } else { 1 };
        let closing = if first == 0 { -y } else { y };
        let push = 0.5 * (touches[0].distance_m - touches[1].distance_m).abs();
        let before = self.objects[o].world_from_object.translation.vector;
        self.push_object(o, &closing, push, touches[first].point.z - foot_z);
        if self.objects[o].tipped {
            return;
        }
        let moved = self.objects[o].world_from_object.translation.vector - before;
        let met = 0.5 * (touches[0].distance_m + touches[1].distance_m);
        let shifted =
            touches.map(|t| Some(oracle::Touch { distance_m: met, point: t.point + moved, normal: t.normal }));
        let touch_width = self.opening_m - 2.0 * met;
        match oracle::closure(&shifted, world_from_tcp, &Fingers::default()) {
            Ok(_) => {
                let squeeze = (2.0 * (travel - met)).clamp(0.0, MAX_SQUEEZE_M);
                self.held = Some((Holding::Object(o), world_from_tcp.inverse() * self.objects[o].world_from_object));
                self.grip_width_m = Some(touch_width);
                self.opening_m = touch_width - squeeze;
                self.pressure_kpa = [SQUEEZE_KPA_PER_M * squeeze; 2];
            }
            Err(_) => {
                // The contact line misses the friction cones: the pads' squeeze drives the
                // object out along their normals' resultant, clear of the pads.
                let out = -(touches[0].normal + touches[1].normal);
                let out = out - y * out.dot(&y);
                let along = out.try_normalize(1e-9).unwrap_or(world_from_tcp.rotation * Vec3::z());
                let height = touches[first].point.z - foot_z;
                self.push_object(o, &along, Fingers::default().pad_m, height);
            }
        }
    }

    fn max_width_m(&self) -> f64 {
        self.model.gripper.as_ref().map_or(0.0, |g| g.max_width_m)
    }

    /// A light roll falls on its side, away from the push.
    fn tip(&mut self, o: usize, away: &Vec3) {
        let object = &mut self.objects[o];
        let Shape::Cylinder { radius_m, half_height_m } = object.shape else { return };
        let centre = object.world_from_object.translation.vector;
        let foot_z = centre.z - half_height_m;
        let horizontal = Vec3::new(away.x, away.y, 0.0);
        let direction = if horizontal.norm() > 1e-9 { horizontal.normalize() } else { Vec3::x() };
        let about = Dir3::new_normalize(Vec3::z().cross(&direction));
        let turned = Rot3::from_axis_angle(&about, std::f64::consts::FRAC_PI_2) * object.world_from_object.rotation;
        // Lying on its side, its axis along the push, its foot where it stood.
        let lying = Vec3::new(centre.x, centre.y, foot_z + radius_m) + direction * (radius_m + half_height_m);
        object.world_from_object = Iso3::from_parts(lying.into(), turned);
        object.tipped = true;
    }

    /// The world pose of camera `camera` (by index in the robot model), where it truly is.
    fn world_from_camera(&self, camera: usize) -> Result<Iso3, Fault> {
        let cam = self.model.cameras.get(camera).ok_or(Fault::NoCamera(camera))?;
        let mut values = self.model.zero_values();
        self.model.set_chain_config(&mut values, &self.true_config());
        Ok(self.model.link_poses(&values)[cam.link.0 as usize])
    }

    /// Every true shape in the world, where it is now: the table, the parts, the objects, the
    /// obstacles and the walls.
    fn solids(&self) -> Vec<(Iso3, &Shape)> {
        let mut solids = vec![(self.table_solid.0, &self.table_solid.1)];
        for body in &self.bodies {
            for (p, body_from_part) in &body.parts {
                solids.push((body.world_from_body * body_from_part, &self.shapes[p.0 as usize]));
            }
        }
        solids.extend(self.objects.iter().map(|o| (o.world_from_object, &o.shape)));
        solids.extend(self.obstacles.iter().map(|(pose, shape)| (*pose, shape)));
        solids.extend(self.walls.iter().map(|(pose, shape)| (*pose, shape)));
        solids
    }

    /// Whether part `p`'s shape lies between the open fingers at the tool's true pose: it
    /// fits the opening along the closing axis (y), and the tool centre lies within it along
    /// the other two axes (with a small margin). Returns the part's extent along y.
    fn between_fingers(&self, p: PartId, opening_m: f64) -> Option<(f64, f64)> {
        let world_from_tcp = self.world_from_tcp();
        let tcp_from_part = world_from_tcp.inverse() * self.world_from_part(p)?;
        let shape = &self.shapes[p.0 as usize];
        let interval = |axis: Vec3| {
            let in_part = Dir3::new_normalize(tcp_from_part.rotation.inverse() * axis);
            let (lo, hi) = shape.support_interval(&in_part);
            let offset = tcp_from_part.translation.vector.dot(&axis);
            (lo + offset, hi + offset)
        };
        const MARGIN_M: f64 = 0.005;
        let (ylo, yhi) = interval(Vec3::y());
        let (xlo, xhi) = interval(Vec3::x());
        let (zlo, zhi) = interval(Vec3::z());
        let fits = ylo >= -0.5 * opening_m && yhi <= 0.5 * opening_m;
        let overlaps = xlo <= MARGIN_M && xhi >= -MARGIN_M && zlo <= MARGIN_M && zhi >= -MARGIN_M;
        (fits && overlaps).then_some((ylo, yhi))
    }

    /// How far a released thing of these placed shapes drops: onto the table if its centre is
    /// over it, else to the floor; its orientation kept.
    fn drop_m(&self, placed: &[(Iso3, &Shape)]) -> f64 {
        let mut lowest = f64::INFINITY;
        let mut centre = Vec3::zeros();
        for (world_from_shape, shape) in placed {
            let down = Dir3::new_normalize(world_from_shape.rotation.inverse() * Vec3::z());
            let (lo, _) = shape.support_interval(&down);
            lowest = lowest.min(lo + world_from_shape.translation.z);
            centre += world_from_shape.translation.vector;
        }
        centre /= placed.len().max(1) as f64;
        let floor = if self.table.covers([centre.x, centre.y]) { self.table.top_z_m() } else { 0.0 };
        (lowest - floor).max(0.0)
    }

    /// A released object drops onto the table (or the floor beside it); a released body of
    /// parts is the stage's again, which lets it fall and settle.
    fn settle(&mut self, holding: Holding) {
        if let Holding::Object(o) = holding {
            let object = &self.objects[o];
            let dz = self.drop_m(&[(object.world_from_object, &object.shape)]);
            self.objects[o].world_from_object = Iso3::translation(0.0, 0.0, -dz) * object.world_from_object;
        }
    }

    /// Closes the fingers on an object, if one stands between them: the oracle on its true
    /// shape decides whether it is held; held, it shifts so that the contacts sit on the tool's
    /// closing axis, centred (a light roll pushed too far on the way falls over). Returns the
    /// object and how far apart the fingers stand on it.
    fn close_on_object(&mut self) -> Closed {
        let world_from_tcp = self.world_from_tcp();
        let reach = self.opening_m + Fingers::default().approach_m;
        for o in 0..self.objects.len() {
            let object = &self.objects[o];
            let caster = RayCaster::new(&[(object.world_from_object, &object.shape)]);
            let Some((lo, hi)) = caster.bounds() else { continue };
            let nearest = world_from_tcp.translation.vector.sup(&lo.coords).inf(&hi.coords);
            if (nearest - world_from_tcp.translation.vector).norm() > reach {
                continue;
            }
            let evaluation = oracle::evaluate(&caster, &world_from_tcp, self.opening_m, &Fingers::default());
            match evaluation.verdict {
                Verdict::Success | Verdict::SuccessWithPrecision => {
                    let [a, b] = evaluation.contacts.expect("a held object has contacts");
                    let middle = 0.5 * (a.coords + b.coords);
                    let offset = world_from_tcp.inverse() * Pt3::from(middle);
                    // The near finger pushes the object until the far one touches: a light
                    // roll may fall.
                    let height = middle.z - object.foot_z();
                    if object.falls_when_pushed(evaluation.displacement_m, height) {
                        // Off-centre towards +y, the +y finger touches first and pushes to -y.
                        let away = world_from_tcp.rotation * Vec3::y() * -offset.y.signum();
                        self.tip(o, &away);
                        return Closed::Missed(format!(
                            "closing, a finger pushed `{}` over before the other touched it",
                            self.objects[o].name
                        ));
                    }
                    // Closing pulls the contacts' midpoint onto the tool's centre along y.
                    let shift = world_from_tcp.rotation * Vec3::new(0.0, -offset.y, 0.0);
                    self.objects[o].world_from_object =
                        Iso3::translation(shift.x, shift.y, shift.z) * self.objects[o].world_from_object;
                    let y = world_from_tcp.rotation * Vec3::y();
                    return Closed::Held(o, (a - b).dot(&y).abs());
                }
                Verdict::Failure(oracle::Failure::ClosedOnNothing { .. }) => continue,
                Verdict::Failure(oracle::Failure::ApproachCollision { finger }) => {
                    return Closed::Missed(format!("finger {} hit `{}` on its way in", finger + 1, object.name));
                }
                Verdict::Failure(oracle::Failure::NoForceClosure { past_cone_deg }) => {
                    return Closed::Missed(format!(
                        "the contacts on `{}` are not in force closure (the contact line leaves a friction cone by {past_cone_deg:.0} deg)",
                        object.name
                    ));
                }
            }
        }
        Closed::Nothing
    }

    /// Whether the fingers, closed on body `b` with its faces at `faces_y_m` along the tool's
    /// y, would lose it lifting it (`backend::hold` on physics): why, if so.
    fn lift_fails(&self, b: usize, faces_y_m: (f64, f64)) -> Result<Option<String>, super::physics::PhysicsError> {
        let Some(gripper) = self.model.gripper.as_ref() else { return Ok(None) };
        let PartBody { pieces, world_from_body, mass_kg, material, name } = self.part_body(b);
        let solid = Shape::Compound(pieces);
        let grip = super::hold::Grip {
            world_from_tcp: self.world_from_tcp(),
            solid: (&solid, world_from_body),
            mass_kg,
            friction: material.friction,
            faces_y_m,
            table: &self.table_solid,
            max_force_n: gripper.max_force_n,
            finger_mass_kg: gripper.finger_mass_kg,
        };
        let held = super::hold::lift(&grip)?;
        Ok((!held.holds).then(|| {
            format!(
                "`{name}` ({mass_kg:.2} kg) slipped out of the fingers lifting it: {:.0} N of squeeze, it rose {:.0} mm of {:.0}",
                gripper.max_force_n,
                held.rose_m.max(0.0) * 1e3,
                super::hold::LIFT_M * 1e3
            )
        }))
    }

    /// The fingers closed all the way on nothing: what the gripper then measures; `why` is
    /// kept as the truth of the miss.
    fn closed_empty(&mut self, why: String) -> Tactile {
        self.opening_m = 0.0;
        self.pressure_kpa = [0.0; 2];
        self.last_miss = Some(why);
        self.misses += 1;
        self.gripper()
    }

    /// The fingers closed on what they now hold, `width_m` apart, squeezing it to their stall.
    fn closed_on(&mut self, width_m: f64) -> Tactile {
        self.opening_m = width_m;
        self.grip_width_m = Some(width_m);
        self.pressure_kpa = [SQUEEZE_KPA_PER_M * MAX_SQUEEZE_M; 2];
        self.last_miss = None;
        self.gripper()
    }

    /// A gripper command, at once: what the fingers then read.
    fn grip_now(&mut self, command: Grip) -> Result<Tactile, Fault> {
        self.pressure_kpa = [0.0; 2];
        match command {
            Grip::Open | Grip::Preshape { .. } => {
                let max_m = self.max_width_m();
                self.grip_width_m = None;
                self.opening_m = match command {
                    Grip::Preshape { width_m } if width_m.is_finite() => width_m.clamp(0.0, max_m),
                    _ => max_m,
                };
                self.slipping = None;
                if let Some((holding, _)) = self.held {
                    self.let_go();
                    self.settle(holding);
                }
                self.push_light_objects();
                Ok(self.gripper())
            }
            Grip::Close => {
                let opening = self.opening_m;
                let candidate = (0..self.shapes.len() as u32)
                    .map(PartId)
                    .find_map(|p| self.between_fingers(p, opening).map(|y| (p, y)));
                let slipped = |sim: &mut SimRobot| sim.rng.random::<f64>() < sim.options.faults.grasp_slip;
                let Some((part, (ylo, yhi))) = candidate else {
                    return Ok(match self.close_on_object() {
                        Closed::Held(..) if slipped(self) => self.closed_empty("the object slipped out".into()),
                        Closed::Held(o, width_m) => {
                            let tcp_from_object = self.world_from_tcp().inverse() * self.objects[o].world_from_object;
                            self.held = Some((Holding::Object(o), tcp_from_object));
                            self.closed_on(width_m)
                        }
                        Closed::Missed(why) => self.closed_empty(why),
                        Closed::Nothing => self.closed_empty("nothing was between the fingers".into()),
                    });
                };
                let b = self.body_of(part).expect("every part is in a body");
                if slipped(self) {
                    let name = self.names.get(part.0 as usize).cloned().unwrap_or_default();
                    // The fingers closed through it as it slipped away from between them.
                    self.stage.fingers_close_on(b);
                    return Ok(self.closed_empty(format!("`{name}` slipped out")));
                }
                // Closing centres the part between the fingers.
                let world_from_tcp = self.world_from_tcp();
                let shift = world_from_tcp.rotation * Vec3::new(0.0, -0.5 * (ylo + yhi), 0.0);
                self.bodies[b].world_from_body =
                    Iso3::translation(shift.x, shift.y, shift.z) * self.bodies[b].world_from_body;
                self.held = Some((Holding::Body(b), world_from_tcp.inverse() * self.bodies[b].world_from_body));
                let closing = closing_axis(&world_from_tcp, &self.bodies[b].world_from_body);
                self.stage.grab(b, self.bodies[b].world_from_body, closing);
                let half = 0.5 * (yhi - ylo);
                self.slipping = self.lift_fails(b, (-half, half)).map_err(|e| Fault::Simulation(e.to_string()))?;
                Ok(self.closed_on(yhi - ylo))
            }
        }
    }
}

/// What closing the fingers met among the objects.
enum Closed {
    /// This object, the contacts this far apart.
    Held(usize, f64),
    /// One of them, without holding it: why.
    Missed(String),
    Nothing,
}

impl RobotTrait for SimRobot {
    fn now_s(&self) -> f64 {
        self.clock_s
    }

    fn moving_s(&self) -> f64 {
        self.moving_s
    }

    fn configuration(&self) -> Vec<f64> {
        let mut q = self.odometry.to_vec();
        q.extend_from_slice(&self.arm);
        q
    }

    fn follow(&mut self, trajectory: &Trajectory) -> Result<(), Fault> {
        self.run(trajectory, trajectory.duration_s(), 0.0)
    }

    fn insert(&mut self, trajectory: &Trajectory, mate: &Mate) -> Result<(), Fault> {
        let n = self.model.chain.dof();
        let end = trajectory.sample(trajectory.duration_s());
        if end.q.len() != n {
            return Err(Fault::BadTrajectory { expected: n, found: end.q.len() });
        }
        let (Some(world_from_base), Some(world_from_held_now)) =
            (self.world_from_part(mate.base), self.world_from_part(mate.held))
        else {
            return Err(Fault::Jammed { lateral_mm: f64::INFINITY, angle_deg: f64::INFINITY });
        };
        // Where the held part arrives: it rides with the tool from here to the end pose.
        let world_from_tcp_now = self.world_from_tcp();
        let mut q_end = self.true_config();
        q_end[3..].copy_from_slice(&end.q[3..]);
        let world_from_tcp_end = self.model.chain.tip(&q_end);
        let arrives = world_from_tcp_end * world_from_tcp_now.inverse() * world_from_held_now;
        if let Some(jam) = self.off_the_chamfer(&arrives, &world_from_base, mate) {
            // Down to contact and back: the arm ends where the insert began.
            self.clock_s += trajectory.duration_s();
            self.moving_s += trajectory.duration_s();
            self.samples.push((self.clock_s, self.true_base));
            return Err(jam);
        }
        let (hb, bb) = (self.body_of(mate.held), self.body_of(mate.base));
        // No cavities yet: the held part passes through the one it goes into.
        if let Some(bb) = bb {
            self.stage.pass_through(Some(bb));
        }
        let start = self.configuration();
        self.run(trajectory, trajectory.duration_s(), 0.0)?;
        // Where the base part stands now (a finger may have pushed it on the way in).
        let world_from_base = self.world_from_part(mate.base).unwrap_or(world_from_base);
        let target = world_from_base * mate.base_from_held;
        if let Some(arrived) = self.world_from_part(mate.held)
            && let Some(jam) = self.off_the_chamfer(&arrived, &world_from_base, mate)
        {
            // Back out the way it went in, the part still passing through.
            let back = Trajectory::sampled(vec![self.configuration(), start], trajectory.duration_s());
            self.run(&back, back.duration_s(), 0.0)?;
            self.stage.pass_through(None);
            return Err(jam);
        }
        // Home: the held body joins the base's, at the mated pose.
        if let (Some(hb), Some(bb)) = (hb, bb)
            && hb != bb
        {
            let held_body = self.bodies[hb].clone();
            let world_from_held_part = target;
            let (_, body_from_held_part) =
                held_body.parts.iter().find(|(p, _)| *p == mate.held).copied().expect("the held part is in its body");
            let world_from_held_body = world_from_held_part * body_from_held_part.inverse();
            let base_body_from_world = self.bodies[bb].world_from_body.inverse();
            for (p, body_from_part) in held_body.parts {
                self.bodies[bb].parts.push((p, base_body_from_world * world_from_held_body * body_from_part));
            }
            self.bodies.remove(hb);
            // The fingers still close on the part, which now sits in the product: they hold
            // the product where it stands until they open.
            let product = if hb < bb { bb - 1 } else { bb };
            let body = self.part_body(product);
            let world_from_tcp = self.world_from_tcp();
            let closing = closing_axis(&world_from_tcp, &body.world_from_body);
            self.stage.merge(hb, bb, &body, closing).map_err(|e| Fault::Simulation(e.to_string()))?;
            let tcp_from_product = world_from_tcp.inverse() * self.bodies[product].world_from_body;
            self.held = Some((Holding::Body(product), tcp_from_product));
        }
        Ok(())
    }

    fn squeeze(&mut self, motion: &Trajectory, width_rate_m_s: f64) -> Result<Tactile, Fault> {
        if !width_rate_m_s.is_finite() {
            return Err(Fault::BadCommand(format!("a finger speed of {width_rate_m_s} m/s")));
        }
        self.run(motion, motion.duration_s(), width_rate_m_s)?;
        Ok(self.gripper())
    }

    fn gripper(&self) -> Tactile {
        Tactile { width_m: self.opening_m, pressure_kpa: self.pressure_kpa }
    }

    fn grip(&mut self, command: Grip) -> Result<Tactile, Fault> {
        let reading = self.grip_now(command)?;
        // The world goes on while the fingers move: a released part falls and settles. The
        // command takes its time whether or not a finger runs into something meanwhile.
        let moved = self.advance(self.options.grip_s, self.clock_s + self.options.grip_s);
        self.clock_s += self.options.grip_s;
        self.samples.push((self.clock_s, self.true_base));
        moved.map(|()| reading)
    }

    fn detect(&mut self, part: PartId, camera: usize) -> Result<Iso3, Fault> {
        self.clock_s += self.options.detect_s;
        let name = self.names.get(part.0 as usize).cloned().unwrap_or_default();
        let world_from_camera = self.world_from_camera(camera)?;
        let cam = &self.model.cameras[camera];
        let Some(world_from_part) = self.world_from_part(part) else {
            return Err(Fault::NotDetected { part: name, in_view: false });
        };
        let camera_from_part = world_from_camera.inverse() * world_from_part;
        if !cam.sees(&camera_from_part.translation.vector.into()) {
            return Err(Fault::NotDetected { part: name, in_view: false });
        }
        if self.rng.random::<f64>() < self.options.faults.detect_fail {
            return Err(Fault::NotDetected { part: name, in_view: true });
        }
        let noise = self.options.noise;
        let dp = Vec3::new(
            gaussian(&mut self.rng, noise.detect_m),
            gaussian(&mut self.rng, noise.detect_m),
            gaussian(&mut self.rng, noise.detect_m),
        );
        let dr = Vec3::new(
            gaussian(&mut self.rng, noise.detect_rad),
            gaussian(&mut self.rng, noise.detect_rad),
            gaussian(&mut self.rng, noise.detect_rad),
        );
        Ok(Iso3::from_parts(
            (camera_from_part.translation.vector + dp).into(),
            Rot3::from_scaled_axis(dr) * camera_from_part.rotation,
        ))
    }

    fn detect_object(&mut self, object: ObjectId, camera: usize) -> Result<Pt3, Fault> {
        self.clock_s += self.options.detect_s;
        let world_from_camera = self.world_from_camera(camera)?;
        let Some(o) = self.objects.iter().find(|o| o.id == object) else {
            return Err(Fault::NotDetected { part: format!("object {}", object.0 + 1), in_view: false });
        };
        let name = o.name.clone();
        // The footprint's centre: the middle of the object's extent in x and y, at its foot.
        let interval = |axis: Vec3| {
            let in_object = Dir3::new_normalize(o.world_from_object.rotation.inverse() * axis);
            let (lo, hi) = o.shape.support_interval(&in_object);
            let offset = o.world_from_object.translation.vector.dot(&axis);
            (lo + offset, hi + offset)
        };
        let ((xlo, xhi), (ylo, yhi), (zlo, _)) = (interval(Vec3::x()), interval(Vec3::y()), interval(Vec3::z()));
        let foot = world_from_camera.inverse() * Pt3::new(0.5 * (xlo + xhi), 0.5 * (ylo + yhi), zlo);
        if !self.model.cameras[camera].sees(&foot) {
            return Err(Fault::NotDetected { part: name, in_view: false });
        }
        if self.rng.random::<f64>() < self.options.faults.detect_fail {
            return Err(Fault::NotDetected { part: name, in_view: true });
        }
        let sigma = self.options.noise.detect_m;
        let noise =
            Vec3::new(gaussian(&mut self.rng, sigma), gaussian(&mut self.rng, sigma), gaussian(&mut self.rng, sigma));
        Ok(foot + noise)
    }

    fn depth_image(&mut self, camera: usize) -> Result<DepthImage, Fault> {
        self.clock_s += self.options.detect_s;
        let world_from_camera = self.world_from_camera(camera)?;
        let mut sensor = DepthCamera::of(&self.model.cameras[camera]);
        if self.options.noise == Noise::NONE {
            sensor.noise = crate::perception::DepthNoise::Constant { sigma_m: 0.0 };
        }
        let seed = self.rng.random::<u64>();
        Ok(sensor.render(&world_from_camera, &RayCaster::new(&self.solids()), seed))
    }

    fn scans(&mut self) -> Result<Vec<super::LaserScan>, Fault> {
        if self.options.faults.lidar_off {
            return Err(Fault::NoScan { why: "the scanners are switched off".into() });
        }
        if self.model.lidars.is_empty() {
            return Err(Fault::NoScan { why: "the robot has no laser scanner".into() });
        }
        let mut values = self.model.zero_values();
        self.model.set_chain_config(&mut values, &self.true_config());
        let poses = self.model.link_poses(&values);
        let caster = RayCaster::new(&self.solids());
        let noise = self.options.noise != Noise::NONE;
        let mut scans = Vec::with_capacity(self.model.lidars.len());
        for (index, lidar) in self.model.lidars.iter().enumerate() {
            let world_from_lidar = poses[lidar.link.0 as usize];
            let origin = Pt3::from(world_from_lidar.translation.vector);
            let [near, far] = lidar.range_m;
            let sigma = if noise { lidar.noise_m } else { 0.0 };
            let ranges = (0..lidar.beams)
                .map(|i| {
                    let (s, c) = lidar.beam_angle(i).sin_cos();
                    let dir = world_from_lidar.rotation * Vec3::new(c, s, 0.0);
                    let hit = caster.cast(&origin, &dir, far)?;
                    let reading = hit + gaussian(&mut self.scan_rng, sigma);
                    (hit >= near && reading > 0.0).then_some(reading.min(far))
                })
                .collect();
            scans.push(super::LaserScan { lidar: index, ranges });
        }
        Ok(scans)
    }

    fn set_odometry(&mut self, base: [f64; 3]) {
        if base.iter().all(|v| v.is_finite()) {
            self.odometry = base;
        }
    }

    fn base_samples(&mut self) -> Vec<(f64, [f64; 3])> {
        std::mem::take(&mut self.samples)
    }

    fn truth(&self) -> Option<Truth> {
        let held = self.held.map(|(h, _)| h);
        let mut parts = Vec::new();
        for (b, body) in self.bodies.iter().enumerate() {
            for (p, body_from_part) in &body.parts {
                parts.push((*p, body.world_from_body * body_from_part, held == Some(Holding::Body(b))));
            }
        }
        parts.sort_by_key(|(p, _, _)| *p);
        let bodies = self.bodies.iter().map(|b| b.parts.iter().map(|(p, _)| *p).collect()).collect();
        let objects = self
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| (o.id, o.world_from_object, held == Some(Holding::Object(i))))
            .collect();
        Some(Truth {
            base: self.true_base,
            parts,
            bodies,
            objects,
            base_bumps: self.bumps.clone(),
            last_miss: self.last_miss.clone(),
            misses: self.misses,
        })
    }
}

/// The fingers' closing axis (the tool's y) in the frame of a body at `world_from_body`.
fn closing_axis(world_from_tcp: &Iso3, world_from_body: &Iso3) -> Vec3 {
    world_from_body.rotation.inverse() * (world_from_tcp.rotation * Vec3::y())
}

/// How far `shape` placed at `pose` reaches from the origin in the floor plane, at most (the
/// corners of its bounds along x and y).
fn reach_xy(pose: &Iso3, shape: &Shape) -> f64 {
    let along = |axis: Vec3| {
        let (lo, hi) = shape.support_interval(&Dir3::new_normalize(pose.rotation.inverse() * axis));
        lo.abs().max(hi.abs())
    };
    let t = pose.translation.vector;
    (t.x.abs() + along(Vec3::x())).hypot(t.y.abs() + along(Vec3::y()))
}

/// The collision shapes of the robot's root link and everything rigidly fixed to it, in the
/// root's frame (the base frame: the floor under the base centre).
fn base_shapes(model: &Robot) -> Vec<(Iso3, Shape)> {
    let mut values = model.zero_values();
    model.set_chain_config(&mut values, &vec![0.0; model.chain.dof()]);
    let poses = model.link_poses(&values);
    let root_pose = poses[model.root.0 as usize];
    model
        .rigid_group(model.root)
        .into_iter()
        .flat_map(|link| {
            let base_from_link = root_pose.inverse() * poses[link.0 as usize];
            model.link(link).collisions.iter().map(move |c| (base_from_link * c.link_from_shape, c.shape.clone()))
        })
        .collect()
}

fn gaussian(rng: &mut StdRng, sigma: f64) -> f64 {
    if sigma.is_nan() || sigma <= 0.0 {
        return 0.0;
    }
    Normal::new(0.0, sigma).map(|n| n.sample(rng)).unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faults_parse_and_reject_bad_entries() {
        let f = Faults::parse("grasp_slip=0.1, detect_fail=0.2,base_drift=0.01").unwrap();
        assert_eq!(f, Faults { grasp_slip: 0.1, detect_fail: 0.2, base_drift: 0.01, lidar_off: false });
        assert!(Faults::parse("lidar_off, grasp_slip=0.1").unwrap().lidar_off);
        assert_eq!(
            Faults::parse("lidar_off=1").unwrap_err().to_string(),
            "`lidar_off=1`: lidar_off is a switch; write `lidar_off` alone"
        );
        assert_eq!(Faults::parse("lidar_off,lidar_off").unwrap_err().to_string(), "`lidar_off` is given twice");
        assert_eq!(Faults::parse("").unwrap(), Faults::default());
        let error = |spec: &str| Faults::parse(spec).unwrap_err();
        assert_eq!(error("grasp_slip"), FaultsError::NotKeyValue { entry: "grasp_slip".into() });
        assert_eq!(
            error("slip=0.1").to_string(),
            "unknown fault `slip`; the faults are grasp_slip, detect_fail, base_drift and lidar_off"
        );
        assert_eq!(
            error("grasp_slip=1.5").to_string(),
            "`grasp_slip=1.5`: grasp_slip must be a probability from 0 to 1"
        );
        assert_eq!(error("detect_fail= x").to_string(), "` x` in `detect_fail= x` is not a number");
        assert_eq!(
            error("base_drift=NaN").to_string(),
            "`base_drift=NaN`: base_drift must be 0 or more (radians per square root of a metre)"
        );
        assert_eq!(error("base_drift=-1"), FaultsError::BadDrift { entry: "base_drift=-1".into() });
        assert_eq!(error("grasp_slip=0.1, grasp_slip =0.9").to_string(), "`grasp_slip` is given twice");
    }
}
