//! The simulator's true world on rigid-body physics (`physics`): the table, obstacles, walls
//! and floor as static bodies, every body of parts as a dynamic one (its parts' shapes as one
//! compound, their masses summed), and the robot's links above its base as kinematic bodies
//! following the true configuration. Parts rest, settle, fall and are pushed by what runs
//! into them; a released part lands where physics puts it.
//!
//! What the gripper holds is a kinematic body riding with the tool (`hold.rs` decided at the
//! closing, on physics, whether friction lifts it; the transport's own accelerations are not
//! simulated). Pressed down onto a support deeper than [`DEPTH_LIMIT_M`] (a place a little
//! low, an edge that dips as the part turns; the contact's normal within 60 degrees of up),
//! it slides up in the fingers, as a part held by friction does under a
//! position-controlled arm, by up to [`SLIDE_LIMIT_M`]; past that, or pressed any other way,
//! it has run into what it touches. During an insert the held part passes through the part it
//! goes into (their contacts are measured and not solved: the insert's contacts are the
//! chamfer rule's until inserts are physical), and a seated part joins the product's body.
//! The fingers pass through the body they closed on until they no longer touch it (a part
//! that slipped from between them, a product they let go of), as force-limited fingers would
//! stop on it instead of driving through it.
//!
//! A contact is a fault ([`Hit`]) when a link or the held part stands in the static world
//! deeper than [`DEPTH_LIMIT_M`], or pushes a part with more than [`FORCE_LIMIT_N`]; a part
//! pushed more gently moves, and a later detection sees where it went. The
//! base is not here: its bumpers (`sim.rs`) stop it at the static world, and it never reaches
//! the parts on the table. Objects nobody described keep their own model (`fingers.rs`,
//! `synthesis::oracle`) and are not bodies here yet.

use super::physics::{BodyId, Material, Motion, PhysicsError, STEP_S, Touching, World};
use crate::geom::shape::Shape;
use crate::geom::{Iso3, Vec3};
use crate::robot::{LinkId, Robot};
use std::collections::HashMap;

/// How deep a link or the held part may stand in the table, an obstacle or a wall before it
/// counts as a collision: the bumpers' 1 mm.
pub const DEPTH_LIMIT_M: f64 = 1e-3;
/// How hard a link or the held part may push a part before it counts as a collision, N: a
/// collaborative arm's collision detection trips at tens of newtons (ISO/TS 15066 permits
/// 140 N of quasi-static contact on a hand); a nudge that moves a part stays under it.
pub const FORCE_LIMIT_N: f64 = 50.0;
/// How much deeper than where it stopped the robot a contact must go to stop it again.
pub const DEEPER_M: f64 = 0.5e-3;
/// How far a held part pressed down onto a support may slide up in the fingers.
pub const SLIDE_LIMIT_M: f64 = 0.01;
/// The floor's slab: its top at z = 0, wide enough for any room.
const FLOOR_HALF_M: f64 = 50.0;

/// A link or the held part ran into something.
#[derive(Clone, Debug, PartialEq)]
pub struct Hit {
    /// The link's name, or the held part's.
    pub link: String,
    /// What it ran into: `the table`, `obstacle N`, `wall N` or a part's name.
    pub with: String,
    pub depth_m: f64,
    pub force_n: f64,
}

/// A body of parts as the stage takes it: its pieces in its frame, pose, mass and surface.
pub struct PartBody {
    pub pieces: Vec<(Iso3, Shape)>,
    pub world_from_body: Iso3,
    pub mass_kg: f64,
    pub material: Material,
    pub name: String,
}

impl PartBody {
    /// The body as a dynamic one of `world`: its pieces one compound.
    fn add_to(&self, world: &mut World) -> Result<BodyId, PhysicsError> {
        let shape = Shape::Compound(self.pieces.clone());
        world.add(&self.world_from_body, &shape, Motion::Dynamic { mass_kg: self.mass_kg }, self.material)
    }
}

struct StageLink {
    body: BodyId,
    link: LinkId,
    finger: bool,
    /// Where the link stood at the end of the last advance.
    pose: Iso3,
}

/// The static world, the parts and the links in one physics world.
pub struct Stage {
    world: World,
    /// Static bodies and what a fault calls them (the floor is not among them: a link on it
    /// is no fault).
    statics: Vec<(BodyId, String)>,
    links: Vec<StageLink>,
    link_names: Vec<String>,
    /// The bodies of parts, in the simulator's order, and their names.
    parts: Vec<(BodyId, String)>,
    /// The part body the gripper holds (kinematic), where it stood after the last advance, the
    /// fingers' closing axis in its frame, and the part body it passes through (an insert).
    held: Option<(usize, Iso3, Vec3)>,
    through: Option<usize>,
    /// How far the held part slid up in the fingers since it was taken.
    slid_m: f64,
    /// The part body the fingers closed on and pass through until they leave it.
    closed_on: Option<usize>,
    /// Contacts with the static world that stopped the robot, and how deep they were: one
    /// counts again only past that depth by [`DEEPER_M`] (a robot stopped in the table may
    /// back out of it); it is forgotten once it is shallower than [`DEPTH_LIMIT_M`].
    stopped: HashMap<(BodyId, BodyId), f64>,
}

impl Stage {
    /// A stage with nothing on it, not even the floor.
    pub fn empty() -> Stage {
        Stage {
            world: World::new(),
            statics: Vec::new(),
            links: Vec::new(),
            link_names: Vec::new(),
            parts: Vec::new(),
            held: None,
            through: None,
            slid_m: 0.0,
            closed_on: None,
            stopped: HashMap::new(),
        }
    }

    /// The stage: `statics` with their names, `parts`, and the robot's links that are not
    /// `base` (its rigid group) at `link_poses` (every link's, from forward kinematics).
    pub fn new(
        statics: &[(Iso3, &Shape, String)],
        parts: &[PartBody],
        robot: &Robot,
        base: &[LinkId],
        fingers: &[LinkId],
        link_poses: &[Iso3],
    ) -> Result<Stage, PhysicsError> {
        let mut world = World::new();
        let rigid = Material::new(crate::parts::DEFAULT_FRICTION, 0.0);
        let floor = Shape::Box { half_extents_m: crate::geom::Vec3::new(FLOOR_HALF_M, FLOOR_HALF_M, 0.5) };
        world.add(&Iso3::translation(0.0, 0.0, -0.5), &floor, Motion::Static, rigid)?;
        let mut stage_statics = Vec::new();
        for (pose, shape, name) in statics {
            stage_statics.push((world.add(pose, shape, Motion::Static, rigid)?, name.clone()));
        }
        let mut stage_parts = Vec::new();
        for part in parts {
            stage_parts.push((part.add_to(&mut world)?, part.name.clone()));
        }
        let mut links = Vec::new();
        for (i, link) in robot.links.iter().enumerate() {
            let id = LinkId(i as u32);
            if base.contains(&id) || link.collisions.is_empty() {
                continue;
            }
            let pieces = link.collisions.iter().map(|c| (c.link_from_shape, c.shape.clone())).collect();
            let pose = link_poses[i];
            // A link whose shapes enclose no volume has nothing to collide with.
            let Ok(body) = world.add(&pose, &Shape::Compound(pieces), Motion::Kinematic, rigid) else {
                continue;
            };
            links.push(StageLink { body, link: id, finger: fingers.contains(&id), pose });
        }
        Ok(Stage {
            world,
            statics: stage_statics,
            links,
            link_names: robot.links.iter().map(|l| l.name.clone()).collect(),
            parts: stage_parts,
            held: None,
            through: None,
            slid_m: 0.0,
            closed_on: None,
            stopped: HashMap::new(),
        })
    }

    /// Steps physics for `duration_s` while the links move from where they stood to
    /// `link_poses` and the held part to `held_pose` (both linearly, rotations on the
    /// shortest arc). Returns the first contact that is a fault, if one happened, and how far
    /// the held part slid up in the fingers meanwhile.
    pub fn advance(
        &mut self,
        duration_s: f64,
        link_poses: &[Iso3],
        held_pose: Option<Iso3>,
    ) -> Result<(Option<Hit>, f64), PhysicsError> {
        let steps = (duration_s / STEP_S).round().max(1.0) as usize;
        let mut hit: Option<(Hit, (BodyId, BodyId))> = None;
        let mut slide_m = 0.0;
        // Contacts are those the last step began with (rapier detects them before it moves
        // the bodies): the slide of the step before is not in them yet.
        let mut last_slide_m = 0.0;
        let mut fingers_touch = false;
        let mut contacts: Vec<Touching> = Vec::new();
        for k in 1..=steps {
            let s = k as f64 / steps as f64;
            for link in &self.links {
                let to = link_poses[link.link.0 as usize];
                self.world.set_target(link.body, &link.pose.lerp_slerp(&to, s));
            }
            if let (Some((b, from, _)), Some(to)) = (self.held, held_pose) {
                let up = Iso3::translation(0.0, 0.0, slide_m);
                self.world.set_target(self.parts[b].0, &(up * from.lerp_slerp(&to, s)));
            }
            self.world.step()?;
            contacts = self.world.contacts().collect();
            fingers_touch = self.closed_on.is_some_and(|b| contacts.iter().any(|t| self.finger_in(t, b)));
            let mut slid_now_m = 0.0;
            for t in &contacts {
                if let Some(depth_m) = self.pressed_down(t, held_pose) {
                    // Pressed onto its support, the part slides up in the fingers.
                    slid_now_m = f64::max(slid_now_m, depth_m - DEPTH_LIMIT_M - last_slide_m);
                } else if let Some(fault) = self.fault(t) {
                    // Every contact the robot stopped in, as deep as it went before stopping.
                    if fault.force_n == 0.0 {
                        let depth = self.stopped.entry((t.a, t.b)).or_insert(0.0);
                        *depth = depth.max(t.depth_m);
                    }
                    if hit.is_none() {
                        hit = Some((fault, (t.a, t.b)));
                    }
                }
            }
            slide_m += slid_now_m;
            self.slid_m += slid_now_m;
            last_slide_m = slid_now_m;
            let deep =
                |pair: &(BodyId, BodyId)| contacts.iter().any(|t| (t.a, t.b) == *pair && t.depth_m > DEPTH_LIMIT_M);
            self.stopped.retain(|pair, _| deep(pair));
        }
        for link in &mut self.links {
            link.pose = link_poses[link.link.0 as usize];
        }
        if let (Some((_, pose, _)), Some(to)) = (&mut self.held, held_pose) {
            *pose = Iso3::translation(0.0, 0.0, slide_m) * to;
        }
        // Held (kinematic like the fingers), it has no contacts with them to tell.
        let held = self.held.map(|(b, _, _)| b);
        if !fingers_touch && self.closed_on != held {
            self.fingers_leave();
        }
        // The robot stops at the end of the cycle: the depth it stopped at.
        let hit = hit.map(|(mut hit, pair)| {
            if let Some(t) = contacts.iter().find(|t| (t.a, t.b) == pair) {
                hit.depth_m = hit.depth_m.max(t.depth_m);
            }
            hit
        });
        Ok((hit, slide_m))
    }

    /// How deep the held part is pressed down onto a static support, when it is deeper than
    /// [`DEPTH_LIMIT_M`] and may still slide up in the fingers: their closing axis lies within
    /// 30 degrees of level (fingers that close vertically cannot let it rise between them).
    fn pressed_down(&self, t: &Touching, held_pose: Option<Iso3>) -> Option<f64> {
        let (b, _, closing) = self.held?;
        let held = self.parts[b].0;
        let level = held_pose.is_some_and(|pose| (pose.rotation * closing).z.abs() < 0.5);
        // The normal pointing from the support up into the held part.
        let up = if t.a == held {
            -t.normal
        } else if t.b == held {
            t.normal
        } else {
            return None;
        };
        let support = if t.a == held { t.b } else { t.a };
        let pressed = level
            && t.depth_m > DEPTH_LIMIT_M
            && up.z > 0.5
            && self.statics.iter().any(|(b, _)| *b == support)
            && self.slid_m + t.depth_m - DEPTH_LIMIT_M <= SLIDE_LIMIT_M;
        pressed.then_some(t.depth_m)
    }

    /// Whether a contact is between a finger and part body `b`.
    fn finger_in(&self, t: &Touching, b: usize) -> bool {
        let body = self.parts[b].0;
        let finger = |x: BodyId| self.links.iter().any(|l| l.finger && l.body == x);
        (t.a == body && finger(t.b)) || (t.b == body && finger(t.a))
    }

    /// The fingers closed on part body `b`: they pass through it until they leave it.
    pub fn fingers_close_on(&mut self, b: usize) {
        self.fingers_leave();
        let body = self.parts[b].0;
        for link in self.links.iter().filter(|l| l.finger) {
            self.world.set_pass_through(link.body, body, true);
        }
        self.closed_on = Some(b);
    }

    /// The fingers no longer pass through the body they closed on.
    fn fingers_leave(&mut self) {
        let Some(b) = self.closed_on.take() else { return };
        let body = self.parts[b].0;
        for link in self.links.iter().filter(|l| l.finger) {
            self.world.set_pass_through(link.body, body, false);
        }
    }

    /// Whether a contact is a fault, and which.
    fn fault(&self, t: &Touching) -> Option<Hit> {
        let held = self.held.map(|(b, _, _)| self.parts[b].0);
        let mover = |body: BodyId| -> Option<String> {
            if Some(body) == held {
                return Some(self.parts[self.held?.0].1.clone());
            }
            let link = self.links.iter().find(|l| l.body == body)?;
            Some(self.link_names[link.link.0 as usize].clone())
        };
        let (moving, other) = match (mover(t.a), mover(t.b)) {
            (Some(name), None) => (name, t.b),
            (None, Some(name)) => (name, t.a),
            _ => return None,
        };
        if let Some((_, name)) = self.statics.iter().find(|(b, _)| *b == other) {
            let limit = self.stopped.get(&(t.a, t.b)).map_or(DEPTH_LIMIT_M, |d| d + DEEPER_M);
            return (t.depth_m > limit).then(|| Hit {
                link: moving,
                with: name.clone(),
                depth_m: t.depth_m,
                force_n: 0.0,
            });
        }
        // Pairs that pass through each other push with nothing.
        let (_, name) = self.parts.iter().find(|(b, _)| *b == other)?;
        let force_n = t.impulse_n_s / STEP_S;
        (force_n > FORCE_LIMIT_N).then(|| Hit { link: moving, with: name.clone(), depth_m: t.depth_m, force_n })
    }

    /// Where part body `b` stands.
    pub fn pose(&self, b: usize) -> Iso3 {
        self.world.pose(self.parts[b].0)
    }

    /// The gripper takes part body `b` at `pose` (where the simulator holds it), the fingers
    /// closing along `closing` in its frame: it rides with the tool from now on.
    pub fn grab(&mut self, b: usize, pose: Iso3, closing: Vec3) {
        self.release();
        self.world.set_kinematic(self.parts[b].0, true);
        // The closing centres the part between the fingers.
        self.world.place(self.parts[b].0, &pose);
        self.held = Some((b, pose, closing));
        self.slid_m = 0.0;
        self.fingers_close_on(b);
    }

    /// The gripper lets go of what it holds: a dynamic body again, under gravity.
    pub fn release(&mut self) {
        self.pass_through(None);
        if let Some((b, _, _)) = self.held.take() {
            self.world.set_kinematic(self.parts[b].0, false);
        }
    }

    /// The held part passes through part body `b` (an insert into it), or through nothing.
    pub fn pass_through(&mut self, b: Option<usize>) {
        let Some((h, _, _)) = self.held else { return };
        if let Some(old) = self.through.take() {
            self.world.set_pass_through(self.parts[h].0, self.parts[old].0, false);
        }
        if let Some(b) = b {
            self.world.set_pass_through(self.parts[h].0, self.parts[b].0, true);
            self.through = Some(b);
        }
    }

    /// The held body `held` joined body `base` (a seated insert): both are replaced by one
    /// body, `product`, at the index of `base` once `held` is removed (the simulator's own
    /// order); the gripper holds the product where it stands, closing along `closing` in its
    /// frame.
    pub fn merge(&mut self, held: usize, base: usize, product: &PartBody, closing: Vec3) -> Result<(), PhysicsError> {
        self.pass_through(None);
        self.fingers_leave();
        self.held = None;
        let (h, b) = (self.parts[held].0, self.parts[base].0);
        self.world.remove(h);
        self.world.remove(b);
        let body = product.add_to(&mut self.world)?;
        self.parts[base] = (body, product.name.clone());
        self.parts.remove(held);
        let b = if held < base { base - 1 } else { base };
        self.grab(b, product.world_from_body, closing);
        Ok(())
    }
}
