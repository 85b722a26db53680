//! The simulated robot: on a simulated clock, seeded, its parts, objects, arm and fingers on
//! physics (`stage`).
//!
//! - The arm follows trajectories exactly; the base drifts: every motion's displacement is
//!   scaled by a per-run error and its heading disturbed in proportion to the distance, while
//!   odometry reports the commanded motion. So what the robot believes and where it is part
//!   ways as it drives, as on a real mobile base.
//! - Cameras detect a part only when its origin projects into the image within range, with
//!   Gaussian pose noise.
//! - The parts and the objects nobody described are rigid bodies on physics, the links above
//!   the base kinematic ones following the true configuration, and the fingers bodies on
//!   force-limited sliders: things rest, are pushed, tip and fall; a link, a finger or the held
//!   thing that runs into the static world or shoves something stops the robot with
//!   [`Fault::Collision`] (`stage` says when).
//! - The gripper closes until its fingers meet something and squeezes it with the sidecar's
//!   force; what they press between them they hold by friction alone, and it slides or falls
//!   out when friction gives (in a closing, a lift, a transport, a place). The pads read their
//!   normal force, and the width is the fingers' travel: [`Robot::gripper`](super::Robot::gripper)
//!   says what a real gripper would, never what it holds.
//! - An insert is a compliant, force-limited motion into the part it goes into, their shapes
//!   meeting on physics ([`SimRobot::insert_compliantly`]): the hand gives way sideways to
//!   what pushes it across the insertion, and stops advancing while the part is pushed back
//!   harder than [`INSERT_PUSH_N`]. Stopped there short of the commanded depth, it jams and
//!   the arm backs off. Released, the part settles; it joins the product, where physics put
//!   it, only if it is seated ([`SEAT_AXIAL_M`], [`SEAT_LATERAL_M`], [`SEAT_ANGLE_RAD`]).
//! - Objects nobody described (`object NAME : unknown`) stand upright on the table in their
//!   true shapes (a mesh as its convex pieces). Depth images are rendered by ray casting
//!   against the table, the obstacles, the parts and the objects, with each camera's noise.
//! - [`Robot::squeeze`](super::Robot::squeeze) runs arm and fingers together in control
//!   cycles, the fingers at the commanded rate until they stall on what they meet.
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
//! - Faults: `grasp_slip` (what the fingers hold halfway through a closing slips from between
//!   them: they pass through it until they leave it), `detect_fail` (a part in
//!   view is not detected), `base_drift` (extra heading drift per square root of a metre driven)
//!   and `lidar_off` (every scan fails).
//!
//! The dry-run robot ([`SimRobot::dry`]) is the same machine with no noise and no faults.

use super::physics::Material;
use super::stage::{Drive, FINGER_SPEED_M_S, PartBody, Stage, Thing};
use super::{Bump, Fault, Grip, Mate, Robot as RobotTrait, Tactile, Truth};
use crate::assembly::{Assembly, ObjectId, PartId};
use crate::geom::shape::Shape;
use crate::geom::{Dir3, Iso3, Pt3, Rot3, Vec3, wrap_angle};
use crate::perception::{DepthCamera, DepthImage};
use crate::planning::{RayCaster, Trajectory};
use crate::robot::Robot;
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
    /// Time to open or close the gripper, and to take a detection.
    pub grip_s: f64,
    pub detect_s: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions { seed: 1, noise: Noise::default(), faults: Faults::default(), grip_s: 0.8, detect_s: 0.5 }
    }
}

/// Rigidly joined parts: one part at first, more after inserts.
#[derive(Clone, Debug)]
struct Body {
    parts: Vec<(PartId, Iso3)>,
    world_from_body: Iso3,
}

/// An object nobody described: its true shape, where it stands, its mass and surface.
#[derive(Clone, Debug)]
struct Object {
    id: ObjectId,
    name: String,
    shape: Shape,
    world_from_object: Iso3,
    mass_kg: f64,
    material: Material,
}

/// A simulated mobile manipulator in a world of parts on a table. A clone goes on as a second
/// robot in a world of its own, from the same state.
#[derive(Clone)]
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
    /// What the fingers press between them (the stage's, after the last advance).
    held: Option<Thing>,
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
    /// The part or object a `grasp_slip` fault let slip from between the fingers (its name).
    slipped: Option<String>,
    /// Closings that held nothing, and slips.
    misses: usize,
    /// The insert that went to its depth and awaits the fingers' opening to be judged seated.
    inserted: Option<Mate>,
    /// Every insert that did not seat, said (ground truth, for reports).
    unseated: Vec<String>,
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

/// How hard a compliant insert pushes the part along the insertion before it stops
/// advancing, N: a push that a part held with 2 mu F = 20 N carries without slipping in the
/// fingers, and a tenth of the force a snap fit takes (press-in forces of small plastic
/// parts are tens of newtons).
pub const INSERT_PUSH_N: f64 = 8.0;
/// How long a compliant insert may go without getting deeper before it takes the deepest it
/// got as where it ends, s.
pub const INSERT_STALL_S: f64 = 0.5;
/// How much longer than its motion a compliant insert may take in all, s: one that keeps
/// creeping deeper (pushed back just under [`INSERT_PUSH_N`], its hand sliding along a rim)
/// ends there too.
pub const INSERT_LONGEST_S: f64 = 10.0;
/// The wrist force that tells a compliant insert it touched, N, and how fast the tool goes in
/// from then on, m/s (guarded moves go in at millimetres to a centimetre a second).
const INSERT_TOUCH_N: f64 = 1.0;
const INSERT_SPEED_M_S: f64 = 0.01;
/// How far short of its commanded depth an insert may stop and still count as there, m: the
/// localization's error along the axis (a base part detected 1 mm high stops the part 1 mm
/// early), and what it takes beyond that is a jam.
pub const INSERT_SHORT_M: f64 = 2e-3;
/// The compliance across the insertion: how fast the hand gives way per newton pushing it
/// sideways, m/s per N (a damper of 100 N s/m: 3 N on a chamfer moves it 3 cm/s), and how far
/// it gives way at most, m (a remote-centre compliance's lateral travel).
const INSERT_GIVE_M_S_PER_N: f64 = 0.01;
const INSERT_GIVE_MAX_M: f64 = 0.005;
/// A released insert is seated, and joins the product, when its feature stands within these
/// of its mate on the base's: along the axis, across it and in angle. Along the axis it is
/// down on its seat (a contact's depth); across and in angle, as far as a 1 mm clearance each
/// side lets a part of a few centimetres stand off.
pub const SEAT_AXIAL_M: f64 = 1e-3;
pub const SEAT_LATERAL_M: f64 = 2e-3;
pub const SEAT_ANGLE_RAD: f64 = 0.05;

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
                    mass_kg: truth.mass_or_default(),
                    material: Material::new(truth.friction, truth.restitution),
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
            table_solid,
            samples: vec![(0.0, start)],
            base_reach_m: base.iter().map(|(pose, shape)| reach_xy(pose, shape)).fold(0.0, f64::max),
            base_shapes: base,
            static_circles,
            bumps: Vec::new(),
            bumping: false,
            last_miss: None,
            slipped: None,
            misses: 0,
            inserted: None,
            unseated: Vec::new(),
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
        let objects: Vec<PartBody> = self
            .objects
            .iter()
            .map(|o| PartBody {
                pieces: vec![(Iso3::identity(), o.shape.clone())],
                world_from_body: o.world_from_object,
                mass_kg: o.mass_kg,
                material: o.material,
                name: o.name.clone(),
            })
            .collect();
        let base = self.model.rigid_group(self.model.root);
        Stage::new(&statics, &parts, &objects, &self.model, &base, &self.true_link_poses())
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

    /// Every link's true pose: the base where it is, the arm as commanded, the hand open
    /// (`Robot::hand_posture`: where the stage's fingers slide from).
    fn true_link_poses(&self) -> Vec<Iso3> {
        let mut values = self.model.zero_values();
        self.model.set_chain_config(&mut values, &self.true_config());
        for (j, v) in self.model.hand_posture(self.max_width_m()) {
            values.joints[j.0 as usize] = v;
        }
        self.model.link_poses(&values)
    }

    /// Steps the true world through `dt_s` while the robot moves to where it now is; the parts
    /// and objects go where physics puts them, and what the fingers press between them is
    /// held. A link, a finger or the held thing that ran into something is the fault that
    /// stops the robot.
    fn advance(&mut self, dt_s: f64, t_s: f64) -> Result<(), Fault> {
        if dt_s <= 0.0 {
            return Ok(());
        }
        let poses = self.true_link_poses();
        let hit = self
            .stage
            .advance(dt_s, &poses)
            .map_err(|e| Fault::Simulation(format!("{e} (in the step ending at {t_s:.2} s of the run)")))?;
        for b in 0..self.bodies.len() {
            self.bodies[b].world_from_body = self.stage.pose(b);
        }
        for o in 0..self.objects.len() {
            self.objects[o].world_from_object = self.stage.object_pose(o);
        }
        let was = self.held;
        self.held = self.stage.held();
        if let Some(thing) = was
            && self.held.is_none()
            && self.stage.closing()
            && self.slipped.is_none()
        {
            // Lost while the fingers still close: it slipped out (the truth of it).
            let (name, mass_kg) = (self.stage.name(thing), self.stage.mass_kg(thing));
            self.last_miss = Some(format!("`{name}` ({mass_kg:.2} kg) slipped out of the fingers at {t_s:.1} s"));
            self.misses += 1;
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

    /// Follows `trajectory` from its start to `until_s`, the fingers as they are driven.
    fn run(&mut self, trajectory: &Trajectory, until_s: f64) -> Result<(), Fault> {
        let n = self.model.chain.dof();
        let first = trajectory.sample(0.0);
        if first.q.len() != n {
            return Err(Fault::BadTrajectory { expected: n, found: first.q.len() });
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
            let dt = t.min(until_s) - before;
            before = t.min(until_s);
            if let Err(fault) = self.advance(dt, self.clock_s + before) {
                // The arm stops where it touched.
                self.samples.push((self.clock_s + before, self.true_base));
                self.clock_s += before;
                self.moving_s += before;
                return Err(fault);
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

    fn max_width_m(&self) -> f64 {
        self.model.gripper.as_ref().map_or(0.0, |g| g.max_width_m)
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

    /// Opens or closes the gripper through the command's time, the world going on meanwhile.
    /// Closing, the fingers press what they meet with the gripper's force; with the
    /// `grasp_slip` fault, what they hold halfway through slips from between them.
    fn grip_through(&mut self, command: Grip) -> Result<(), Fault> {
        let max_m = self.max_width_m();
        let drive = match command {
            Grip::Open => Drive::To { width_m: max_m },
            Grip::Preshape { width_m } if width_m.is_finite() => Drive::To { width_m: width_m.clamp(0.0, max_m) },
            Grip::Preshape { .. } => Drive::To { width_m: max_m },
            Grip::Close => Drive::Rate { width_m_s: -2.0 * FINGER_SPEED_M_S },
        };
        self.stage.set_drive(drive);
        if command != Grip::Close {
            self.slipped = None;
        }
        let half_s = 0.5 * self.options.grip_s;
        self.advance(half_s, self.clock_s + half_s)?;
        if command == Grip::Close
            && let Some(thing) = self.held
            && self.rng.random::<f64>() < self.options.faults.grasp_slip
        {
            self.stage.fingers_pass_through(thing);
            self.slipped = Some(self.stage.name(thing));
        }
        self.advance(half_s, self.clock_s + 2.0 * half_s)?;
        match command {
            Grip::Close => self.judge_closing(),
            Grip::Open => self.seat().map_err(|e| Fault::Simulation(e.to_string()))?,
            Grip::Preshape { .. } => {}
        }
        Ok(())
    }

    /// Follows an insertion motion as a compliant, force-limited controller does, the wrist's
    /// force sensor ([`Stage::wrist_force`]) in the loop every control cycle:
    /// - across the motion's own direction (the insertion as the robot commands it), the hand
    ///   gives way to what pushes it, at [`INSERT_GIVE_M_S_PER_N`] up to [`INSERT_GIVE_MAX_M`]
    ///   (an admittance: the arm's joints move the tool through the damped pseudo-inverse of
    ///   its Jacobian, its orientation held);
    /// - along it, the motion goes on at its own pace until the part touches, then at
    ///   [`INSERT_SPEED_M_S`], and eases back whenever the push back is over [`INSERT_PUSH_N`].
    ///
    /// Getting no deeper for [`INSERT_STALL_S`], or past its motion's time by
    /// [`INSERT_LONGEST_S`], the insert ends at the deepest it got when that is within
    /// [`INSERT_SHORT_M`] of the motion's end (it met its seat a little early), and jams
    /// otherwise: the arm backs out to where it began. A chamfer or a rounded edge turns the
    /// push of a part arriving off the hole into the sideways push that moves it over.
    fn insert_compliantly(&mut self, trajectory: &Trajectory) -> Result<(), Fault> {
        let duration_s = trajectory.duration_s();
        let tip = |robot: &SimRobot, s: f64| robot.model.chain.tip(&trajectory.sample(s).q).translation.vector;
        let (begin, end) = (tip(self, 0.0), tip(self, duration_s));
        let along = (end - begin).try_normalize(1e-9).unwrap_or_else(Vec3::zeros);
        let start = self.configuration();
        let (mut s, mut deepest_s, mut stuck_s, mut elapsed) = (0.0, 0.0, 0.0, 0.0);
        // The push back summed over the cycles since the insert last got deeper: their mean is
        // what the wrist felt while stuck (a peak would be one cycle's transient).
        let mut stuck_n_sum: f64 = 0.0;
        let mut touched = false;
        let mut give = Vec3::zeros();
        let outcome = loop {
            let q = trajectory.sample(s).q;
            let commanded = [q[0], q[1], q[2]];
            if commanded != self.odometry {
                self.drive(self.odometry, commanded);
            }
            self.arm = self.arm_shifted(&q, &give);
            elapsed += STEP_S;
            if let Err(fault) = self.advance(STEP_S, self.clock_s + elapsed) {
                break Err(fault);
            }
            if s >= duration_s {
                break Ok(());
            }
            let push = self.stage.wrist_force();
            let back = -push.dot(&along);
            give += (push + along * back) * INSERT_GIVE_M_S_PER_N * STEP_S;
            give = give.cap_magnitude(INSERT_GIVE_MAX_M);
            touched |= push.norm() > INSERT_TOUCH_N;
            // In contact, the tool slows to the insert's speed, and slower the harder the part
            // is pushed back, easing back once that is over the insert's push.
            let step_s = if touched {
                let moved = (tip(self, (s + STEP_S).min(duration_s)) - tip(self, s)).norm();
                STEP_S * (INSERT_SPEED_M_S * STEP_S / moved.max(1e-12)).min(1.0)
            } else {
                STEP_S
            };
            s = (s + step_s * ((INSERT_PUSH_N - back) / INSERT_PUSH_N).clamp(-1.0, 1.0)).clamp(0.0, duration_s);
            if s > deepest_s {
                (deepest_s, stuck_s, stuck_n_sum) = (s, 0.0, 0.0);
            } else {
                stuck_s += STEP_S;
                stuck_n_sum += back;
            }
            if stuck_s >= INSERT_STALL_S || elapsed > duration_s + INSERT_LONGEST_S {
                let short_m = (end - tip(self, deepest_s)).norm();
                break if short_m <= INSERT_SHORT_M {
                    Ok(())
                } else {
                    Err(Fault::Jammed { short_mm: short_m * 1e3, force_n: stuck_n_sum * STEP_S / stuck_s.max(STEP_S) })
                };
            }
        };
        self.clock_s += elapsed;
        self.moving_s += elapsed;
        self.samples.push((self.clock_s, self.true_base));
        if let Err(Fault::Jammed { .. }) = outcome {
            // Back out the way it went in.
            let back = Trajectory::sampled(vec![self.configuration(), start], duration_s.max(STEP_S));
            self.run(&back, back.duration_s())?;
        }
        outcome
    }

    /// The arm's joints for `q` with the tool moved by `shift` (world frame), its orientation
    /// kept: one damped least-squares step on the arm's columns of the Jacobian at the true
    /// base, exact to first order for the millimetres a compliance gives.
    fn arm_shifted(&self, q: &[f64], shift: &Vec3) -> Vec<f64> {
        let mut arm = q[3..].to_vec();
        if shift.norm() < 1e-9 {
            return arm;
        }
        let mut whole = self.true_base.to_vec();
        whole.extend_from_slice(&arm);
        let n = whole.len();
        let jacobian = self.model.chain.jacobian(&whole);
        let j = jacobian.columns(3, n - 3);
        let mut twist = nalgebra::DVector::zeros(6);
        twist.rows_mut(0, 3).copy_from(shift);
        let damped = j * j.transpose() + nalgebra::DMatrix::identity(6, 6) * 1e-6;
        let Some(solved) = damped.lu().solve(&twist) else { return arm };
        let dq = j.transpose() * solved;
        for (i, value) in arm.iter_mut().enumerate() {
            *value = self.model.chain.limits(i + 3).clamp(*value + dq[i]);
        }
        arm
    }

    /// After the fingers open on an insert that went to its depth: the part has settled where
    /// physics put it, and it joins the product, where it stands, only if it is seated there:
    /// within [`SEAT_AXIAL_M`] of its mated pose along the base feature's axis and
    /// [`SEAT_LATERAL_M`] across it, its feature's normal tilted from the mate's by at most
    /// [`SEAT_ANGLE_RAD`]. A feature is a point and a normal, with no roll about it
    /// (LANGUAGE.md leaves the roll of a mate open), so a knob turned on its round spindle is
    /// seated. One that is not seated stays a body of its own, and the truth says why
    /// ([`Truth::unseated`]).
    fn seat(&mut self) -> Result<(), super::physics::PhysicsError> {
        let Some(mate) = self.inserted.take() else { return Ok(()) };
        let (Some(hb), Some(bb)) = (self.body_of(mate.held), self.body_of(mate.base)) else { return Ok(()) };
        let (Some(world_from_base), Some(world_from_held)) =
            (self.world_from_part(mate.base), self.world_from_part(mate.held))
        else {
            return Ok(());
        };
        if hb == bb {
            return Ok(());
        }
        let target = world_from_base * mate.base_from_held;
        let axis = world_from_base.rotation * mate.axis_in_base;
        let error = world_from_held.translation.vector - target.translation.vector;
        let axial = error.dot(&axis);
        let lateral = (error - axis.into_inner() * axial).norm();
        // A feature is a point and a normal, with no roll about it: how far the held part's
        // feature normal tilts from the base's (opposite) one.
        let normal = target.rotation.inverse() * -axis.into_inner();
        let angle = (world_from_held.rotation * normal).angle(&-axis.into_inner());
        if axial.abs() > SEAT_AXIAL_M || lateral > SEAT_LATERAL_M || angle > SEAT_ANGLE_RAD {
            let (held, base) = (&self.names[mate.held.0 as usize], &self.names[mate.base.0 as usize]);
            self.unseated.push(format!(
                "`{held}` did not seat in `{base}`: {:.1} mm along the axis and {:.1} mm across it off its mate, tilted {:.1} deg",
                axial * 1e3,
                lateral * 1e3,
                angle.to_degrees()
            ));
            return Ok(());
        }
        // The held body joins the base's where it stands.
        let held_body = self.bodies[hb].clone();
        let base_body_from_world = self.bodies[bb].world_from_body.inverse();
        for (p, body_from_part) in held_body.parts {
            self.bodies[bb].parts.push((p, base_body_from_world * held_body.world_from_body * body_from_part));
        }
        self.bodies.remove(hb);
        let product = if hb < bb { bb - 1 } else { bb };
        let body = self.part_body(product);
        self.stage.merge(hb, bb, &body)?;
        self.held = None;
        Ok(())
    }

    /// After a closing: the truth of why it holds nothing, if it does not.
    fn judge_closing(&mut self) {
        if self.held.is_some() {
            self.last_miss = None;
            return;
        }
        let touched: Vec<String> = self.stage.touched().iter().map(|t| self.stage.name(*t)).collect();
        let why = match (&self.slipped, touched.first()) {
            (Some(name), _) => format!("`{name}` slipped out"),
            (None, Some(_)) => {
                let fell = self.stage.touched().iter().find_map(|t| match t {
                    Thing::Object(o) if self.fallen(*o) => Some(self.objects[*o].name.clone()),
                    _ => None,
                });
                match fell {
                    Some(name) => format!("closing, a finger pushed `{name}` over"),
                    None => format!("the fingers met `{}` but closed past it", touched.join("`, `")),
                }
            }
            (None, None) => "nothing was between the fingers".to_string(),
        };
        self.last_miss = Some(why);
        self.misses += 1;
    }

    /// Whether object `o` has fallen over (tilted more than 45 degrees from how it stood).
    fn fallen(&self, o: usize) -> bool {
        (self.objects[o].world_from_object.rotation * Vec3::z()).z < std::f64::consts::FRAC_1_SQRT_2
    }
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
        self.run(trajectory, trajectory.duration_s())
    }

    fn insert(&mut self, trajectory: &Trajectory, mate: &Mate) -> Result<(), Fault> {
        let (n, found) = (self.model.chain.dof(), trajectory.sample(0.0).q.len());
        if found != n {
            return Err(Fault::BadTrajectory { expected: n, found });
        }
        let (Some(held), Some(base)) = (self.body_of(mate.held), self.body_of(mate.base)) else {
            return Err(Fault::BadCommand("an insert of a part that is not in the world".into()));
        };
        if held == base {
            return Err(Fault::BadCommand("an insert of a part into its own product".into()));
        }
        self.inserted = None;
        self.insert_compliantly(trajectory)?;
        self.inserted = Some(*mate);
        Ok(())
    }

    fn squeeze(&mut self, motion: &Trajectory, width_rate_m_s: f64) -> Result<Tactile, Fault> {
        if !width_rate_m_s.is_finite() {
            return Err(Fault::BadCommand(format!("a finger speed of {width_rate_m_s} m/s")));
        }
        self.stage.set_drive(Drive::Rate { width_m_s: width_rate_m_s });
        self.run(motion, motion.duration_s())?;
        Ok(self.gripper())
    }

    fn gripper(&self) -> Tactile {
        let reading = self.stage.reading();
        Tactile { width_m: reading.width_m, pressure_kpa: reading.pressure_kpa }
    }

    fn grip(&mut self, command: Grip) -> Result<Tactile, Fault> {
        // The command takes its time whether or not a finger runs into something meanwhile.
        let moved = self.grip_through(command);
        self.clock_s += self.options.grip_s;
        self.samples.push((self.clock_s, self.true_base));
        moved.map(|()| self.gripper())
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
        let held = self.held;
        let mut parts = Vec::new();
        for (b, body) in self.bodies.iter().enumerate() {
            for (p, body_from_part) in &body.parts {
                parts.push((*p, body.world_from_body * body_from_part, held == Some(Thing::Part(b))));
            }
        }
        parts.sort_by_key(|(p, _, _)| *p);
        let bodies = self.bodies.iter().map(|b| b.parts.iter().map(|(p, _)| *p).collect()).collect();
        let objects = self
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| (o.id, o.world_from_object, held == Some(Thing::Object(i))))
            .collect();
        Some(Truth {
            base: self.true_base,
            parts,
            bodies,
            objects,
            base_bumps: self.bumps.clone(),
            last_miss: self.last_miss.clone(),
            misses: self.misses,
            unseated: self.unseated.clone(),
        })
    }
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
