//! The robot the skills command, as a trait: follow a trajectory, open and close the gripper,
//! detect a part, read the configuration and the clock. Two implementations ship: the
//! simulated robot ([`sim::SimRobot`], with noise and faults) and the dry-run robot
//! ([`sim::SimRobot::dry`]: every motion exact, every detection true, no faults), which `plan`
//! uses to check feasibility. A real robot is a third implementation of the same trait.
//!
//! **Invariant:** skills see only this trait; nothing above it knows whether the robot is
//! simulated. Ground truth ([`Robot::truth`]) is for traces and tests, never for decisions.

pub mod physics;
pub mod sim;
pub mod stage;
pub mod trial;

use crate::assembly::{ObjectId, PartId};
use crate::geom::{Iso3, Pt3};
use crate::perception::DepthImage;
use crate::planning::Trajectory;

/// Why a command did not do what was asked.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Fault {
    /// The insert stopped short of its depth, the part pushed back harder than the insert
    /// pushes: the arm backed off to where the insert began. `force_n` is the mean push back
    /// the wrist felt while the insert got no deeper.
    #[error("the insert jammed {short_mm:.1} mm short of its depth, the part pushed back with {force_n:.0} N")]
    Jammed { short_mm: f64, force_n: f64 },
    /// The camera saw no such part or object.
    #[error("the camera did not detect `{part}`{}", if *.in_view { "" } else { " (not in its view)" })]
    NotDetected { part: String, in_view: bool },
    /// The robot has no camera of that index.
    #[error("the robot has no camera {0}")]
    NoCamera(usize),
    #[error("the trajectory is for {found} coordinates; the robot has {expected}")]
    BadTrajectory { expected: usize, found: usize },
    /// A command out of what the robot takes (a speed that is not a number).
    #[error("the robot cannot take {0}")]
    BadCommand(String),
    /// The robot ran into something and stopped: which of it (`the base`, whose bumpers
    /// stopped it, a link, or the part it holds), into what, how deep, how hard (0 where
    /// the depth alone counted) and when.
    #[error("{link} ran into {into}, {}, at {t_s:.1} s", contact(*depth_mm, *force_n))]
    Collision { link: String, into: String, depth_mm: f64, force_n: f64, t_s: f64 },
    /// The physics under the simulation failed (a body exploded): the run cannot go on.
    #[error("the simulation failed: {0}")]
    Simulation(String),
    /// The laser scanners gave no scan (switched off, or the robot has none).
    #[error("the laser scanners gave no scan ({why})")]
    NoScan { why: String },
}

/// How a collision is said: the force where one pushed, else the depth.
fn contact(depth_mm: f64, force_n: f64) -> String {
    if force_n > 0.0 { format!("pushing it with {force_n:.0} N") } else { format!("{depth_mm:.1} mm deep") }
}

/// One scan of one laser scanner ([`crate::robot::Lidar`], by index in the robot model): a
/// range per beam in the scanner's beam order, `None` where the beam returned nothing within
/// the scanner's range.
#[derive(Clone, Debug, PartialEq)]
pub struct LaserScan {
    pub lidar: usize,
    pub ranges: Vec<Option<f64>>,
}

/// A gripper command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Grip {
    /// Open to the gripper's open posture.
    Open,
    /// Open (or close) the fingers to this distance apart: the pre-touch posture.
    Preshape { width_m: f64 },
    /// Close on whatever is between the fingers.
    Close,
}

/// What the gripper measures after a command or a [`Robot::squeeze`] cycle: how far apart
/// its fingers stand and what their pads feel. Not what they hold: a real gripper knows no
/// more, and the skills infer a hold from these (the fingers stopped short of closing, both
/// pads pressed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tactile {
    /// How far apart the fingers stand.
    pub width_m: f64,
    /// Contact pressure on each finger's pad (finger 0 at the tool's +y).
    pub pressure_kpa: [f64; 2],
}

/// What an insert must achieve: the held part (`held`, its frame) mated to `base` at
/// `base_from_held`, the motion running along `axis_in_base` (the base feature's outward
/// normal, in `base`'s frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mate {
    pub held: PartId,
    pub base: PartId,
    pub base_from_held: Iso3,
    pub axis_in_base: crate::geom::Dir3,
}

/// Ground truth of a simulated robot: the true base pose and every part's true pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Truth {
    pub base: [f64; 3],
    /// (part, world pose, held by the gripper).
    pub parts: Vec<(PartId, Iso3, bool)>,
    /// Which parts are rigidly joined: one entry per group, the parts in it.
    pub bodies: Vec<Vec<PartId>>,
    /// (object, world pose, held by the gripper).
    pub objects: Vec<(ObjectId, Iso3, bool)>,
    /// Every time the true base ran into the table, an obstacle or a wall (where it believed
    /// itself clear: its belief drifted from the truth), the deepest point of each; each also
    /// stopped the motion with [`Fault::Collision`].
    pub base_bumps: Vec<Bump>,
    /// Why the last closing of the gripper held nothing, as the simulator knows it (a finger
    /// hit the object on its way in, say): for reports and tests, never for the skills.
    pub last_miss: Option<String>,
    /// How many closings held nothing so far (each with its `last_miss` at the time).
    pub misses: usize,
    /// Every insert that went to its depth but, released, did not seat: why, in order.
    pub unseated: Vec<String>,
}

/// The true base inside the table or an obstacle, once: when it began and how deep it went.
#[derive(Clone, Debug, PartialEq)]
pub struct Bump {
    pub t_s: f64,
    /// `the table`, `obstacle N` or `wall N` (from 1, in the world file's order).
    pub into: String,
    pub depth_m: f64,
}

pub trait Robot {
    /// Seconds since the robot started (simulated time for the simulated robot).
    fn now_s(&self) -> f64;

    /// Seconds spent following trajectories so far: the measure thesis section 3.9.1 totals
    /// to compare coordinated with sequential motion (gripping and looking not counted).
    fn moving_s(&self) -> f64;

    /// The whole-body configuration [x, y, theta, arm joints...] as the robot measures it:
    /// the base from odometry, the arm from its encoders.
    fn configuration(&self) -> Vec<f64>;

    /// Follows a timed whole-body trajectory to its end.
    fn follow(&mut self, trajectory: &Trajectory) -> Result<(), Fault>;

    /// Follows an insertion motion compliantly, force-limited: the part goes in only as far as
    /// the hole lets it; stopped short of the motion's end, the insert jams and the arm backs
    /// out to where it began. Whether the part is seated shows once the fingers open.
    fn insert(&mut self, trajectory: &Trajectory, mate: &Mate) -> Result<(), Fault>;

    /// One control cycle of arm and gripper together (the force-closure phase, thesis section
    /// 5.4.3): base and arm follow `motion` while the fingers' distance apart changes at
    /// `width_rate_m_s` (negative closes; the fingers stop at their limits and where they meet
    /// something). Returns what the tactile sensors read at the end.
    fn squeeze(&mut self, motion: &Trajectory, width_rate_m_s: f64) -> Result<Tactile, Fault>;

    /// What the gripper measures now (its fingers' distance apart and pad pressures).
    fn gripper(&self) -> Tactile;

    /// Opens or closes the gripper; returns what it measures then. Closing on nothing is no
    /// fault: the fingers close all the way and the pads feel nothing.
    fn grip(&mut self, command: Grip) -> Result<Tactile, Fault>;

    /// A part's pose in the frame of camera `camera` (by index in the robot model), as the
    /// camera measures it.
    fn detect(&mut self, part: PartId, camera: usize) -> Result<Iso3, Fault>;

    /// Where an object stands, as a detector that segments it from the scene reports it: the
    /// centre of its footprint on the supporting surface, in the frame of camera `camera`. No
    /// shape and no orientation: the object is unknown.
    fn detect_object(&mut self, object: ObjectId, camera: usize) -> Result<Pt3, Fault>;

    /// A depth image from camera `camera`, with the sensor's noise.
    fn depth_image(&mut self, camera: usize) -> Result<DepthImage, Fault>;

    /// The latest scan of every laser scanner of the robot model, in its order, with the
    /// sensors' noise. The scanners stream as the robot moves: reading them takes no time.
    fn scans(&mut self) -> Result<Vec<LaserScan>, Fault>;

    /// Re-anchors odometry: from now on [`Robot::configuration`] reports the base from
    /// `base` (what localization found), as a real base's odometry is reset to the localized
    /// pose. The robot itself does not move.
    fn set_odometry(&mut self, base: [f64; 3]);

    /// Poses of the base since the last call, with their times: the true poses for a
    /// simulated robot, odometry for a real one. For traces.
    fn base_samples(&mut self) -> Vec<(f64, [f64; 3])>;

    /// Ground truth, for traces and tests; `None` on a real robot.
    fn truth(&self) -> Option<Truth>;
}
