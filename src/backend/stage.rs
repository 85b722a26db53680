//! The simulator's true world on rigid-body physics (`physics`): the table, obstacles, walls
//! and floor as static bodies; every body of parts and every object as a dynamic one (a body
//! of parts is its parts' shapes as one compound, their masses summed); the robot's links
//! above its base as kinematic bodies following the true configuration; and the gripper's
//! fingers as dynamic bodies on force-limited sliders. Parts and objects rest, slide, tip,
//! fall and are pushed by what runs into them.
//!
//! **Fingers.** Each finger link slides along the line from its open pose to its closed one
//! (the gripper's `open` and `close` postures), hung on a shapeless anchor that follows its
//! open pose, its motor pushing with the sidecar's `gripper.max_force` ([`Stage::finger_drives`]
//! says how the fingers move together). That is exact
//! for a parallel gripper; a hand whose fingers turn is read as fingers that slide along the
//! chord of their turn, the sound reading until the stage takes revolute fingers. What the
//! gripper holds, it holds by friction alone: the transport's accelerations, the wrist's turns
//! and a place pressed a little low all load it, and it slides in the fingers or falls out of
//! them when friction gives. The pads read the normal force on them over [`PAD_AREA_M2`];
//! the width is the fingers' travel.
//!
//! **Faults** ([`Hit`]): a kinematic link standing in the static world deeper than
//! [`DEPTH_LIMIT_M`]; a finger, a link or the held thing pushing the static world or a part or
//! object with more than [`FORCE_LIMIT_N`] (for a finger, the push across its slider, or along
//! it past one and a half times its motor's force: the squeeze itself is no collision). A push
//! under the limit moves what it pushes, and a later detection sees where it went. The base is
//! not here: its bumpers (`sim.rs`) stop it at the static world, and it never reaches the parts
//! on the table.
//!
//! **Inserts** are by contact: the held part meets the part it goes into as any two bodies
//! do, and [`Stage::wrist_force`] is what a wrist force sensor reads, which the simulated
//! robot's compliant insertion (`sim.rs`) follows. A seated part joins the product's body
//! where physics put it ([`Stage::merge`]).

use super::physics::{BodyId, Material, Motion, PhysicsError, STEP_S, Slider, Touching, World};
use crate::geom::shape::Shape;
use crate::geom::{Iso3, Vec3};
use crate::robot::{LinkId, Robot};
use std::collections::HashMap;

/// How deep a kinematic link may stand in the table, an obstacle or a wall before it counts as
/// a collision: the bumpers' 1 mm.
pub const DEPTH_LIMIT_M: f64 = 1e-3;
/// How hard the robot may push something before it counts as a collision, N: a collaborative
/// arm's collision detection trips at tens of newtons (ISO/TS 15066 permits 140 N of
/// quasi-static contact on a hand); a nudge that moves a part stays under it.
pub const FORCE_LIMIT_N: f64 = 50.0;
/// How much deeper than where it stopped the robot a contact must go to stop it again, or
/// how much harder it must push.
pub const DEEPER_M: f64 = 0.5e-3;
pub const HARDER_N: f64 = 10.0;
/// How fast each finger closes on `Grip::Close` and opens, m/s (the built-in fingers' URDF
/// limit; a Schunk WSG 50 reaches 0.4).
pub const FINGER_SPEED_M_S: f64 = 0.1;
/// Coulomb friction of the fingers' pads (rubber-like on plastic is 0.5 to 1; the lower end).
pub const PAD_FRICTION: f64 = 0.5;
/// The radius of the patch a pad touches what it squeezes over, m: a rubber pad pressed with
/// tens of newtons on a curved part (the patch grows as the cube root of the force, Xydas and
/// Kao 1999; a few millimetres at these forces).
pub const PATCH_RADIUS_M: f64 = 0.004;
/// How near its open stop a finger must stand to ride on its palm ([`Stage::ride`]), m.
const RIDING_TRAVEL_M: f64 = 1e-4;
/// How far from anything it may touch a riding finger's bounding box stays, m: a finger
/// comes off riding 10 control steps before the arm can bring it to a touch at 0.5 m/s.
const RIDING_MARGIN_M: f64 = 0.01;
/// The tactile pad on each finger, m²: 2 cm square (a Weiss DSA 9205 pad is 2.4 by 1.7 cm).
pub const PAD_AREA_M2: f64 = 4e-4;
/// How many of an advance's last steps a pad reading averages (the solver's impulses jitter
/// from step to step).
const READ_STEPS: usize = 5;
/// The force on each side above which the fingers hold what they press between them, N (the
/// truth's notion of held, for traces; the skills read the pads).
const HOLD_N: f64 = 0.4;
/// How fast the fingers servoed to a width close the distance: speed per share of travel
/// still to go, 1/s; and how fast a finger that has left the others' share of travel comes
/// back to it.
const SERVO_PER_S: f64 = 50.0;
const COUPLING_PER_S: f64 = 200.0;
/// How much harder than the others a stalled finger pushes per metre it lags their share of
/// travel, N/m: stiff enough that a 1 kg part under 2 m/s^2 sideways shifts 0.1 mm, soft
/// enough for the solver's 2 ms step with a 60 g finger on a 60 g part (omega dt under 1).
const COUPLING_N_PER_M: f64 = 2.0e4;
/// A finger's push is capped at this many times the gripper's force (plus twice
/// [`FORCE_LIMIT_N`]) however far it lags: the mechanism gives way past it.
const STRUCTURAL_FORCE_SHARE: f64 = 5.0;
/// Told to stop while it presses (a squeeze at rate 0), a finger keeps closing at this share
/// of its top speed: stalled, it squeezes with the gripper's force.
const PRESS_SHARE: f64 = 0.1;
/// The floor's slab: its top at z = 0, wide enough for any room.
const FLOOR_HALF_M: f64 = 50.0;

/// A link, a finger or the held thing ran into something.
#[derive(Clone, Debug, PartialEq)]
pub struct Hit {
    /// The link's name, or the held thing's.
    pub link: String,
    /// What it ran into: `the table`, `obstacle N`, `wall N` or a part's or object's name.
    pub with: String,
    pub depth_m: f64,
    pub force_n: f64,
}

/// A dynamic body as the stage takes it: its pieces in its frame, pose, mass and surface.
pub struct PartBody {
    pub pieces: Vec<(Iso3, Shape)>,
    pub world_from_body: Iso3,
    pub mass_kg: f64,
    pub material: Material,
    pub name: String,
}

impl PartBody {
    /// The body as a dynamic one of `world`: its pieces one compound.
    fn add_to(&self, stage: &mut Stage) -> Result<BodyId, PhysicsError> {
        let shape = Shape::Compound(self.pieces.clone());
        let body =
            stage.world.add(&self.world_from_body, &shape, Motion::Dynamic { mass_kg: self.mass_kg }, self.material)?;
        stage.masses_kg.insert(body, self.mass_kg);
        Ok(body)
    }
}

/// What the fingers are told.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive {
    /// To this distance apart, at [`FINGER_SPEED_M_S`] at most (open, preshape).
    To { width_m: f64 },
    /// Changing their distance apart at this rate, m/s. Closing (a negative rate) or told to
    /// stop (zero), a finger that meets something presses it with the gripper's whole force,
    /// as a stalled force-limited gripper does; a positive rate opens.
    Rate { width_m_s: f64 },
}

impl Drive {
    /// Whether it closes the fingers, or keeps them squeezing.
    pub fn closes(&self) -> bool {
        matches!(self, Drive::Rate { width_m_s } if *width_m_s <= 0.0)
    }
}

/// The most torque the pads' contact patches resist a held thing's turn about the closing
/// axis with, squeezing it with `squeeze_n` (both sides' forces summed), N m: (2/3) mu N a per
/// pad for a uniformly pressed disc of radius a ([`PATCH_RADIUS_M`]) pressed with N.
pub fn patch_torque_nm(squeeze_n: f64) -> f64 {
    2.0 / 3.0 * PAD_FRICTION * squeeze_n * PATCH_RADIUS_M
}

/// What the gripper's sensors read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    pub width_m: f64,
    /// Finger 0's side is the tool's +y.
    pub pressure_kpa: [f64; 2],
}

/// What the stage moves by physics: a body of parts or an object, by index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Thing {
    Part(usize),
    Object(usize),
}

#[derive(Clone)]
struct StageLink {
    body: BodyId,
    link: LinkId,
    /// Where the link stood at the end of the last advance.
    pose: Iso3,
}

#[derive(Clone)]
struct StageFinger {
    body: BodyId,
    anchor: BodyId,
    slider: Slider,
    link: LinkId,
    /// Its pad's side: 0 at the tool's +y.
    side: usize,
    /// Its closing direction in its open pose's frame, and how far it slides.
    axis: Vec3,
    travel_m: f64,
    /// Where its open pose (the anchor) stood at the end of the last advance.
    open_pose: Iso3,
    /// While it rides on its palm as one rigid body ([`Stage::ride`]): where it stands in
    /// its anchor's frame.
    riding: Option<Iso3>,
}

/// The gripper as the stage drives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hand {
    pub max_width_m: f64,
    pub max_force_n: f64,
    pub finger_mass_kg: f64,
}

/// The static world, the parts, the objects and the robot in one physics world.
#[derive(Clone)]
pub struct Stage {
    world: World,
    /// Static bodies and what a fault calls them (the floor is not among them: a link on it
    /// is no fault).
    statics: Vec<(BodyId, String)>,
    links: Vec<StageLink>,
    fingers: Vec<StageFinger>,
    link_names: Vec<String>,
    hand: Hand,
    drive: Drive,
    /// The bodies of parts, in the simulator's order, and the objects, with their names.
    parts: Vec<(BodyId, String)>,
    objects: Vec<(BodyId, String)>,
    reading: Reading,
    /// What the fingers press between them (after the last advance).
    held: Option<Thing>,
    /// The force the world pushes the robot's hand (its fingers, its links and what it holds)
    /// with, N, averaged over the last advance's last steps: a wrist force sensor's reading.
    wrist_n: Vec3,
    /// The fingers pass through this body until they no longer touch it.
    fingers_through: Option<BodyId>,
    /// Everything a finger touched since the fingers were last told to close.
    touched: Vec<Thing>,
    /// The dynamic bodies' masses.
    masses_kg: HashMap<BodyId, f64>,
    /// Contacts with the static world that stopped the robot, and how deep they were: one
    /// counts again only past that depth by [`DEEPER_M`] (a robot stopped in the table may
    /// back out of it); it is forgotten once it is shallower than [`DEPTH_LIMIT_M`].
    stopped: HashMap<(BodyId, BodyId), f64>,
    /// Contacts that stopped the robot by their force, and the force: one counts again only
    /// [`HARDER_N`] harder; it is forgotten once it pushes less than [`FORCE_LIMIT_N`].
    pushed: HashMap<(BodyId, BodyId), f64>,
}

impl Stage {
    /// A stage with nothing on it, not even the floor.
    pub fn empty() -> Stage {
        Stage {
            world: World::new(),
            statics: Vec::new(),
            links: Vec::new(),
            fingers: Vec::new(),
            link_names: Vec::new(),
            hand: Hand { max_width_m: 0.0, max_force_n: 1.0, finger_mass_kg: 1.0 },
            drive: Drive::To { width_m: 0.0 },
            parts: Vec::new(),
            objects: Vec::new(),
            reading: Reading { width_m: 0.0, pressure_kpa: [0.0; 2] },
            held: None,
            wrist_n: Vec3::zeros(),
            fingers_through: None,
            touched: Vec::new(),
            masses_kg: HashMap::new(),
            stopped: HashMap::new(),
            pushed: HashMap::new(),
        }
    }

    /// The stage: `statics` with their names, `parts` and `objects`, and the robot's links
    /// that are not `base` (its rigid group) at `open_poses` (every link's, from forward
    /// kinematics, the hand open). The fingers stand open.
    pub fn new(
        statics: &[(Iso3, &Shape, String)],
        parts: &[PartBody],
        objects: &[PartBody],
        robot: &Robot,
        base: &[LinkId],
        open_poses: &[Iso3],
    ) -> Result<Stage, PhysicsError> {
        let mut stage = Stage::empty();
        let rigid = Material::new(crate::parts::DEFAULT_FRICTION, 0.0);
        let floor = Shape::Box { half_extents_m: Vec3::new(FLOOR_HALF_M, FLOOR_HALF_M, 0.5) };
        stage.world.add(&Iso3::translation(0.0, 0.0, -0.5), &floor, Motion::Static, rigid)?;
        for (pose, shape, name) in statics {
            let body = stage.world.add(pose, shape, Motion::Static, rigid)?;
            stage.statics.push((body, name.clone()));
        }
        for part in parts {
            let body = part.add_to(&mut stage)?;
            stage.parts.push((body, part.name.clone()));
        }
        for object in objects {
            let body = object.add_to(&mut stage)?;
            stage.objects.push((body, object.name.clone()));
        }
        if let Some(gripper) = &robot.gripper {
            stage.hand = Hand {
                max_width_m: gripper.max_width_m,
                max_force_n: gripper.max_force_n,
                finger_mass_kg: gripper.finger_mass_kg,
            };
        }
        stage.drive = Drive::To { width_m: stage.hand.max_width_m };
        let slides = finger_slides(robot);
        for (i, link) in robot.links.iter().enumerate() {
            let id = LinkId(i as u32);
            if base.contains(&id) || link.collisions.is_empty() {
                continue;
            }
            let pieces = link.collisions.iter().map(|c| (c.link_from_shape, c.shape.clone())).collect();
            let shape = Shape::Compound(pieces);
            let pose = open_poses[i];
            let slide = slides.iter().find(|s| s.0 == id);
            let added = match slide {
                Some(&(_, side, axis, travel_m)) => stage.add_finger(id, &shape, pose, side, axis, travel_m),
                None => stage.world.add(&pose, &shape, Motion::Kinematic, rigid).inspect(|&body| {
                    stage.links.push(StageLink { body, link: id, pose });
                }),
            };
            // A link whose shapes enclose no volume has nothing to collide with.
            if let Ok(body) = added {
                stage.world.set_robot(body);
            }
        }
        stage.link_names = robot.links.iter().map(|l| l.name.clone()).collect();
        stage.reading.width_m = stage.hand.max_width_m;
        Ok(stage)
    }

    /// A finger of `shape` at its open pose, sliding `travel_m` along `axis` (in that pose's
    /// frame) from there.
    fn add_finger(
        &mut self,
        link: LinkId,
        shape: &Shape,
        open_pose: Iso3,
        side: usize,
        axis: Vec3,
        travel_m: f64,
    ) -> Result<BodyId, PhysicsError> {
        let pad = Material::new(PAD_FRICTION, 0.0);
        let mass_kg = self.hand.finger_mass_kg;
        let body = self.world.add(&open_pose, shape, Motion::Dynamic { mass_kg }, pad)?;
        let anchor = self.world.add_anchor(&open_pose);
        let slider = self.world.add_slider(anchor, body, axis, [0.0, travel_m], self.hand.max_force_n)?;
        self.fingers.push(StageFinger { body, anchor, slider, link, side, axis, travel_m, open_pose, riding: None });
        Ok(body)
    }

    /// Tells the fingers what to do from now on.
    pub fn set_drive(&mut self, drive: Drive) {
        if drive.closes() && !self.closing() {
            self.touched.clear();
        }
        self.drive = drive;
    }

    /// Whether the fingers are told to close (or to keep squeezing).
    pub fn closing(&self) -> bool {
        self.drive.closes()
    }

    /// What the gripper's sensors read after the last advance.
    pub fn reading(&self) -> Reading {
        self.reading
    }

    /// What the fingers press between them.
    pub fn held(&self) -> Option<Thing> {
        self.held
    }

    /// Everything a finger touched since the fingers were last told to close.
    pub fn touched(&self) -> &[Thing] {
        &self.touched
    }

    /// Steps physics for `duration_s` while the links move from where they stood to
    /// `open_poses` (every link's pose, the hand open; linearly, rotations on the shortest
    /// arc), the fingers as they are driven. Returns the first contact that is a fault, if one
    /// happened.
    pub fn advance(&mut self, duration_s: f64, open_poses: &[Iso3]) -> Result<Option<Hit>, PhysicsError> {
        let steps = (duration_s / STEP_S).round().max(1.0) as usize;
        let mut hit: Option<(Hit, (BodyId, BodyId))> = None;
        let mut contacts: Vec<Touching> = Vec::new();
        let mut sides_n = Vec::new();
        let mut squeeze_n = [0.0; 2];
        let mut wrist_n = Vec3::zeros();
        let mut fingers_touch = false;
        for k in 1..=steps {
            let s = k as f64 / steps as f64;
            for link in &self.links {
                let to = open_poses[link.link.0 as usize];
                self.world.set_target(link.body, &link.pose.lerp_slerp(&to, s));
            }
            let drives = self.finger_drives();
            for (f, (speed, force)) in drives.into_iter().enumerate() {
                let finger = &self.fingers[f];
                let anchor = finger.open_pose.lerp_slerp(&open_poses[finger.link.0 as usize], s);
                self.world.set_target(finger.anchor, &anchor);
                self.world.set_slider_force(finger.slider, force);
                self.world.drive(finger.slider, speed);
                self.ride(f, speed, &anchor);
            }
            self.twist_friction(squeeze_n);
            self.world.step()?;
            contacts = self.world.contacts().collect();
            squeeze_n = self.squeeze_forces(&contacts);
            fingers_touch = self.fingers_through.is_some_and(|b| contacts.iter().any(|t| self.finger_in(t, b)));
            for t in &contacts {
                if let Some(thing) = self.finger_touches(t)
                    && !self.touched.contains(&thing)
                {
                    self.touched.push(thing);
                }
                if let Some(fault) = self.fault(t) {
                    // Every contact the robot stopped in, as deep as it went before stopping, or
                    // as hard as it pushed.
                    let (map, value) = if fault.force_n == 0.0 {
                        (&mut self.stopped, t.depth_m)
                    } else {
                        (&mut self.pushed, fault.force_n)
                    };
                    let most = map.entry((t.a, t.b)).or_insert(0.0);
                    *most = most.max(value);
                    if hit.is_none() {
                        hit = Some((fault, (t.a, t.b)));
                    }
                }
            }
            if k + READ_STEPS > steps {
                sides_n.push(squeeze_n);
                wrist_n += self.external_force(&contacts);
            }
            let deep =
                |pair: &(BodyId, BodyId)| contacts.iter().any(|t| (t.a, t.b) == *pair && t.depth_m > DEPTH_LIMIT_M);
            self.stopped.retain(|pair, _| deep(pair));
            let forces: HashMap<(BodyId, BodyId), f64> = self
                .pushed
                .keys()
                .map(|pair| {
                    let t = contacts.iter().find(|t| (t.a, t.b) == *pair);
                    (*pair, t.and_then(|t| self.pushing(t)).unwrap_or(0.0))
                })
                .collect();
            self.pushed.retain(|pair, _| forces.get(pair).is_some_and(|f| *f > FORCE_LIMIT_N));
        }
        for link in &mut self.links {
            link.pose = open_poses[link.link.0 as usize];
        }
        for finger in &mut self.fingers {
            finger.open_pose = open_poses[finger.link.0 as usize];
        }
        if !fingers_touch {
            self.fingers_leave();
        }
        self.read(&sides_n, &contacts);
        self.wrist_n = wrist_n / sides_n.len().max(1) as f64;
        // The robot stops at the end of the cycle: the depth it stopped at.
        let hit = hit.map(|(mut hit, pair)| {
            if let Some(t) = contacts.iter().find(|t| (t.a, t.b) == pair) {
                hit.depth_m = hit.depth_m.max(t.depth_m);
            }
            hit
        });
        Ok(hit)
    }

    /// Lets finger `f` ride on its palm as one rigid body (a kinematic body that follows its
    /// anchor, going to `anchor` in the next step, its slider off) while its drive does not
    /// move it closed (`speed_m_s`, along its closing direction, is not positive), it stands
    /// at its open stop and nothing it may touch is within [`RIDING_MARGIN_M`] of its bounding
    /// box; makes it a dynamic body on its slider again as soon as one of these ends.
    ///
    /// This is what the dynamic finger does there, without solving for it: its motor holds it
    /// against the stop with the gripper's force (20 N on a 60 g finger stands for 330 m/s^2,
    /// far past anything the arm does), and nothing touches it. An idle gripper's two sliders
    /// were most of the solver's work while the robot drives between parts.
    fn ride(&mut self, f: usize, speed_m_s: f64, anchor: &Iso3) {
        let finger = &self.fingers[f];
        let idle = speed_m_s <= 0.0
            && self.world.slider_travel(finger.slider) < RIDING_TRAVEL_M
            && !self.world.near_anything(finger.body, RIDING_MARGIN_M);
        match (finger.riding, idle) {
            (None, true) => {
                let anchor_from_finger = self.world.pose(finger.anchor).inverse() * self.world.pose(finger.body);
                self.world.set_riding(finger.slider, true);
                self.world.set_target(finger.body, &(anchor * anchor_from_finger));
                self.fingers[f].riding = Some(anchor_from_finger);
            }
            (Some(anchor_from_finger), true) => self.world.set_target(finger.body, &(anchor * anchor_from_finger)),
            (Some(_), false) => {
                self.world.set_riding(finger.slider, false);
                self.fingers[f].riding = None;
            }
            (None, false) => {}
        }
    }

    /// Every finger's speed along its closing direction for the drive, and the force its
    /// motor may push with.
    ///
    /// The gripper's fingers move together, as a parallel gripper's mechanism couples them:
    /// a finger that has left the others' share of travel is sped back to it, and once they
    /// stall on what they hold, it pushes harder than the others by [`COUPLING_N_PER_M`] per
    /// metre it lags (a held part pushed sideways moves the palm, not one finger). Otherwise
    /// each pushes with the gripper's force: moving, what it meets stops it, and stalled on
    /// it, it squeezes with that force.
    fn finger_drives(&self) -> Vec<(f64, f64)> {
        let shares: Vec<f64> = self.fingers.iter().map(|f| self.world.slider_travel(f.slider) / f.travel_m).collect();
        let mean = shares.iter().sum::<f64>() / shares.len().max(1) as f64;
        let max_width = self.hand.max_width_m.max(1e-9);
        // Shares of travel per second.
        let top = FINGER_SPEED_M_S / (0.5 * max_width);
        let rate = match self.drive {
            Drive::To { width_m } => {
                let target = 1.0 - (width_m / max_width).clamp(0.0, 1.0);
                (SERVO_PER_S * (target - mean)).clamp(-top, top)
            }
            Drive::Rate { width_m_s: 0.0 } => PRESS_SHARE * top,
            Drive::Rate { width_m_s } => (-width_m_s / max_width).clamp(-top, top),
        };
        let structural_n = STRUCTURAL_FORCE_SHARE * self.hand.max_force_n + 2.0 * FORCE_LIMIT_N;
        self.fingers
            .iter()
            .zip(&shares)
            .map(|(f, share)| {
                let lag_m = f.travel_m * (mean - share);
                let speed = f.travel_m * rate + COUPLING_PER_S * lag_m;
                let force = (self.hand.max_force_n + COUPLING_N_PER_M * lag_m).clamp(0.0, structural_n);
                (speed, force)
            })
            .collect()
    }

    /// The torsional friction of the pads on what they hold ([`patch_torque_nm`]): rigid bodies
    /// touch a curved surface at a point, which lets a held thing swing about the closing axis
    /// freely, where real pads touch it over a patch.
    fn twist_friction(&mut self, squeeze_n: [f64; 2]) {
        let (Some(held), Some(finger)) = (self.held, self.fingers.first()) else { return };
        let axis = self.world.pose(finger.anchor).rotation * finger.axis;
        let anchor = finger.anchor;
        self.world.resist_turn(self.body(held), anchor, axis, patch_torque_nm(squeeze_n[0] + squeeze_n[1]));
    }

    /// The force everything else pushes the robot's side with in the step just taken, N: on
    /// its links, its fingers and what they hold (the grasp's own forces cancel out).
    fn external_force(&self, contacts: &[Touching]) -> Vec3 {
        contacts
            .iter()
            .filter_map(|t| {
                let (_, body, _) = self.robot_side(t)?;
                // The push is on `b`.
                Some(if t.b == body { t.push_n_s } else { -t.push_n_s } / STEP_S)
            })
            .sum()
    }

    /// What a force sensor at the wrist reads after the last advance: the force the world
    /// pushes the hand and what it holds with, N, in the world frame (weights and inertia
    /// not counted, as a sensor tared with what it carries reads them).
    pub fn wrist_force(&self) -> Vec3 {
        self.wrist_n
    }

    /// Each side's squeeze in the step just taken: the force against its fingers' closing, N
    /// (the larger of a side's fingers).
    fn squeeze_forces(&self, contacts: &[Touching]) -> [f64; 2] {
        let mut sides = [0.0f64; 2];
        for finger in &self.fingers {
            let closing = self.world.pose(finger.anchor).rotation * finger.axis;
            let force: f64 = contacts
                .iter()
                .filter_map(|t| match (t.a == finger.body, t.b == finger.body) {
                    // The push is on `b`.
                    (true, false) => Some(-t.push_n_s),
                    (false, true) => Some(t.push_n_s),
                    _ => None,
                })
                .map(|push| (-push.dot(&closing) / STEP_S).max(0.0))
                .sum();
            sides[finger.side] = sides[finger.side].max(force);
        }
        sides
    }

    /// The gripper's reading and what it holds, from the last steps' pad forces and the last
    /// step's contacts.
    fn read(&mut self, sides_n: &[[f64; 2]], contacts: &[Touching]) {
        let n = sides_n.len().max(1) as f64;
        let pressure = |side: usize| sides_n.iter().map(|s| s[side]).sum::<f64>() / n / PAD_AREA_M2 * 1e-3;
        let closed: f64 = if self.fingers.is_empty() {
            0.0
        } else {
            self.fingers.iter().map(|f| self.world.slider_travel(f.slider) / f.travel_m).sum::<f64>()
                / self.fingers.len() as f64
        };
        self.reading = Reading {
            width_m: self.hand.max_width_m * (1.0 - closed.clamp(0.0, 1.0)),
            pressure_kpa: [pressure(0), pressure(1)],
        };
        // Held: pressed on by a finger of each side.
        let mut pressed: HashMap<Thing, [bool; 2]> = HashMap::new();
        for finger in &self.fingers {
            for t in contacts {
                let other = if t.a == finger.body {
                    t.b
                } else if t.b == finger.body {
                    t.a
                } else {
                    continue;
                };
                if let Some(thing) = self.thing(other)
                    && t.push_n_s.norm() / STEP_S > HOLD_N
                {
                    pressed.entry(thing).or_default()[finger.side] = true;
                }
            }
        }
        // Once held, held while a finger still touches it (a pad lifting off for a step as
        // the part settles does not let it go).
        let still = self.held.filter(|_| self.closing()).filter(|h| {
            let body = self.body(*h);
            contacts.iter().any(|t| self.finger_in(t, body) && Some(body) != self.fingers_through)
        });
        self.held = still.or_else(|| {
            pressed.into_iter().filter(|(_, s)| s[0] && s[1]).map(|(t, _)| t).min_by_key(|t| match t {
                Thing::Part(b) => (0, *b),
                Thing::Object(o) => (1, *o),
            })
        });
    }

    /// The part body or object a physics body is.
    fn thing(&self, body: BodyId) -> Option<Thing> {
        if let Some(b) = self.parts.iter().position(|(p, _)| *p == body) {
            return Some(Thing::Part(b));
        }
        self.objects.iter().position(|(o, _)| *o == body).map(Thing::Object)
    }

    fn body(&self, thing: Thing) -> BodyId {
        match thing {
            Thing::Part(b) => self.parts[b].0,
            Thing::Object(o) => self.objects[o].0,
        }
    }

    /// What a part body (its first part's name) or an object is called.
    pub fn name(&self, thing: Thing) -> String {
        match thing {
            Thing::Part(b) => self.parts[b].1.clone(),
            Thing::Object(o) => self.objects[o].1.clone(),
        }
    }

    /// The mass of a part body (its parts' summed) or an object, kg.
    pub fn mass_kg(&self, thing: Thing) -> f64 {
        self.masses_kg.get(&self.body(thing)).copied().unwrap_or(0.0)
    }

    /// The part or object a finger touches in a contact.
    fn finger_touches(&self, t: &Touching) -> Option<Thing> {
        let finger = |x: BodyId| self.fingers.iter().any(|f| f.body == x);
        if finger(t.a) {
            self.thing(t.b)
        } else if finger(t.b) {
            self.thing(t.a)
        } else {
            None
        }
    }

    /// Whether a contact is between a finger and `body`.
    fn finger_in(&self, t: &Touching, body: BodyId) -> bool {
        let finger = |x: BodyId| self.fingers.iter().any(|f| f.body == x);
        (t.a == body && finger(t.b)) || (t.b == body && finger(t.a))
    }

    /// The fingers pass through `thing` until they no longer touch it (it slipped from
    /// between them; they closed on a part the product now puts elsewhere).
    pub fn fingers_pass_through(&mut self, thing: Thing) {
        self.fingers_leave();
        let body = self.body(thing);
        for f in 0..self.fingers.len() {
            self.world.set_pass_through(self.fingers[f].body, body, true);
        }
        self.fingers_through = Some(body);
    }

    /// The fingers no longer pass through the body they passed through.
    fn fingers_leave(&mut self) {
        let Some(body) = self.fingers_through.take() else { return };
        for f in 0..self.fingers.len() {
            self.world.set_pass_through(self.fingers[f].body, body, false);
        }
    }

    /// Whether a contact is a fault, and which.
    fn fault(&self, t: &Touching) -> Option<Hit> {
        let (moving, body, other) = self.robot_side(t)?;
        let into = self.statics.iter().find(|(b, _)| *b == other).map(|(_, name)| name.clone());
        if let Some(name) = &into
            && self.links.iter().any(|l| l.body == body)
        {
            let limit = self.stopped.get(&(t.a, t.b)).map_or(DEPTH_LIMIT_M, |d| d + DEEPER_M);
            return (t.depth_m > limit).then(|| Hit {
                link: moving,
                with: name.clone(),
                depth_m: t.depth_m,
                force_n: 0.0,
            });
        }
        let force_n = self.pushing(t)?;
        let limit = self.pushed.get(&(t.a, t.b)).map_or(FORCE_LIMIT_N, |f| f + HARDER_N);
        let with = into.or_else(|| self.thing(other).map(|thing| self.name(thing)))?;
        (force_n > limit).then_some(Hit { link: moving, with, depth_m: t.depth_m, force_n })
    }

    /// Which side of a contact is the robot's (a link, a finger, or what the closing fingers
    /// hold), by name, and the other body; none when neither or both are (a finger and what it
    /// holds: the grasp's own forces).
    fn robot_side(&self, t: &Touching) -> Option<(String, BodyId, BodyId)> {
        let held = self.held.filter(|_| self.closing()).map(|h| self.body(h));
        let mover = |body: BodyId| -> Option<String> {
            if Some(body) == held {
                return self.held.map(|h| self.name(h));
            }
            if let Some(f) = self.fingers.iter().find(|f| f.body == body) {
                return Some(self.link_names[f.link.0 as usize].clone());
            }
            let link = self.links.iter().find(|l| l.body == body)?;
            Some(self.link_names[link.link.0 as usize].clone())
        };
        match (mover(t.a), mover(t.b)) {
            (Some(name), None) => Some((name, t.a, t.b)),
            (None, Some(name)) => Some((name, t.b, t.a)),
            _ => None,
        }
    }

    /// How hard the robot pushes in contact `t`, N: what the held thing pushes beyond its
    /// weight on a support (its support carries that), else [`Stage::push_force`].
    fn pushing(&self, t: &Touching) -> Option<f64> {
        let (_, body, other) = self.robot_side(t)?;
        let force_n = self.push_force(body, t);
        let held = self.held.map(|h| self.body(h));
        if Some(body) == held && self.statics.iter().any(|(b, _)| *b == other) {
            let weight_n = self.masses_kg.get(&body).copied().unwrap_or(0.0) * super::physics::GRAVITY_M_S2;
            return Some((force_n - weight_n).max(0.0));
        }
        Some(force_n)
    }

    /// How hard `body` (of the robot, or held) pushes in contact `t`, N. For a finger, its pad's
    /// squeeze (a push against its closing) is no collision: only the push across its slider,
    /// or on its back.
    fn push_force(&self, body: BodyId, t: &Touching) -> f64 {
        let push = t.push_n_s / STEP_S;
        let Some(finger) = self.fingers.iter().find(|f| f.body == body) else { return push.norm() };
        // The force on the finger, and its closing direction.
        let on_finger = if t.b == body { push } else { -push };
        let closing = self.world.pose(finger.anchor).rotation * finger.axis;
        let along = on_finger.dot(&closing);
        let across = (on_finger - closing * along).norm();
        across.max(along)
    }

    /// Where part body `b` stands.
    pub fn pose(&self, b: usize) -> Iso3 {
        self.world.pose(self.parts[b].0)
    }

    /// Where object `o` stands.
    pub fn object_pose(&self, o: usize) -> Iso3 {
        self.world.pose(self.objects[o].0)
    }

    /// Part body `held` joined part body `base` (a seated insert): both are replaced by one
    /// body, `product`, at the index of `base` once `held` is removed (the simulator's own
    /// order). The fingers pass through the product until they leave it.
    pub fn merge(&mut self, held: usize, base: usize, product: &PartBody) -> Result<(), PhysicsError> {
        self.fingers_leave();
        let (h, b) = (self.parts[held].0, self.parts[base].0);
        self.world.remove(h);
        self.world.remove(b);
        self.masses_kg.remove(&h);
        self.masses_kg.remove(&b);
        let body = product.add_to(self)?;
        self.parts[base] = (body, product.name.clone());
        self.parts.remove(held);
        let b = if held < base { base - 1 } else { base };
        self.held = None;
        self.touched.retain(|t| !matches!(t, Thing::Part(_)));
        self.fingers_pass_through(Thing::Part(b));
        Ok(())
    }
}

/// Every finger link that slides: the link, its pad's side (0 at the tool's +y), its closing
/// direction in its open pose's frame and how far it slides from the gripper's open posture
/// to its closed one. A finger link that does not move between them (a knuckle) is none.
fn finger_slides(robot: &Robot) -> Vec<(LinkId, usize, Vec3, f64)> {
    let Some(gripper) = &robot.gripper else { return Vec::new() };
    let q = vec![0.0; robot.chain.dof()];
    let at = |width_m: f64| {
        let mut values = robot.zero_values();
        robot.set_chain_config(&mut values, &q);
        for (j, v) in robot.hand_posture(width_m) {
            values.joints[j.0 as usize] = v;
        }
        robot.link_poses(&values)
    };
    let (open, closed) = (at(gripper.max_width_m), at(0.0));
    let tool_y = robot.chain.tip(&q).rotation * Vec3::y();
    robot
        .finger_links()
        .into_iter()
        .filter_map(|link| {
            let (o, c) = (open[link.0 as usize], closed[link.0 as usize]);
            let delta = o.inverse() * crate::geom::Pt3::from(c.translation.vector);
            let travel_m = delta.coords.norm();
            if travel_m < 1e-4 {
                return None;
            }
            // A finger closing towards -y stands on the +y side.
            let side = if (o.rotation * delta.coords).dot(&tool_y) < 0.0 { 0 } else { 1 };
            Some((link, side, delta.coords / travel_m, travel_m))
        })
        .collect()
}
