//! The planning scene: the robot's links at their forward-kinematics poses, the world's
//! objects (table, obstacles, parts), objects held by the robot, and the allowed-collision
//! matrix; collision tests with a BVH broad phase (parry `Bvh`) and exact narrow-phase tests,
//! and distance queries: clearance to the world, and the distances between the robot's own
//! links that self-collision avoidance (thesis eq. 5.8) lowers ([`SceneSelfDistances`]).

use super::shapes::{grown_to_parry, placed_to_parry, to_parry};
use crate::control::redundancy::LinkDistances;
use crate::geom::Iso3;
use crate::geom::shape::Shape;
use crate::robot::{JointId, JointValues, LinkId, Robot};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query::{self, ClosestPoints};
use parry3d_f64::shape::SharedShape;
use rand::{Rng, SeedableRng, rngs::StdRng};
use std::cell::RefCell;
use std::collections::HashSet;

/// An object of the scene (stable while the object exists).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ObjectId(pub u32);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObjectKind {
    Table,
    Obstacle,
    Part,
}

/// Something that can collide.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Entity {
    Link(LinkId),
    Object(ObjectId),
}

/// Two things that touch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Contact {
    pub a: Entity,
    pub b: Entity,
}

#[derive(Clone)]
struct Object {
    name: String,
    kind: ObjectKind,
    shape: SharedShape,
    /// Our shape, kept for merging.
    source: Shape,
    world_from_object: Iso3,
    /// Set while the robot holds it.
    held: Option<Held>,
}

#[derive(Clone, Copy)]
struct Held {
    link: LinkId,
    link_from_object: Iso3,
}

/// Why an object cannot be added.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneError {
    NoVolume { name: String },
    NotFinite { name: String },
}

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SceneError::NoVolume { name } => write!(f, "`{name}` has no volume to collide with"),
            SceneError::NotFinite { name } => write!(f, "`{name}` has a NaN or infinite pose"),
        }
    }
}

impl std::error::Error for SceneError {}

/// Samples used to find link pairs that collide in every configuration (built into the
/// robot, not avoidable, so not checked).
const ALWAYS_SAMPLES: usize = 200;

#[derive(Clone)]
pub struct Scene {
    link_shapes: Vec<Option<SharedShape>>,
    /// The shapes links are tested against the world with: the links' own, but those of the
    /// base (the root link's rigid group) grown by `base_clearance_m`.
    world_shapes: Vec<Option<SharedShape>>,
    base_clearance_m: f64,
    /// Links that may touch what the robot holds (the hand: the tip's rigid body and what
    /// hangs below it, fingers included).
    hand: Vec<LinkId>,
    objects: Vec<Option<Object>>,
    allowed: HashSet<(Entity, Entity)>,
    /// Robot link pairs that are checked (not allowed).
    self_pairs: Vec<(LinkId, LinkId)>,
    /// The gripper's joints while the robot holds an object (the fingers closed on it), which
    /// every check takes instead of the caller's; empty when nothing is held.
    grip: Vec<(JointId, f64)>,
    /// Broad phase over the free objects (leaf data: object index).
    bvh: Bvh,
    free_aabbs: Vec<(u32, Aabb)>,
}

fn key(a: Entity, b: Entity) -> (Entity, Entity) {
    if a <= b { (a, b) } else { (b, a) }
}

impl Scene {
    /// A scene with the robot alone. Link pairs that are adjacent (joined by a joint, or parts
    /// of one rigid body), siblings below one rigid body (fingers), or in collision in every
    /// sampled configuration are allowed to touch.
    pub fn new(robot: &Robot) -> Scene {
        let link_shapes: Vec<Option<SharedShape>> = robot
            .links
            .iter()
            .map(|l| placed_to_parry(l.collisions.iter().map(|c| (&c.link_from_shape, &c.shape))))
            .collect();
        let tip_body = robot.rigid_group(robot.chain.arm.tip);
        let hand = subtree(robot, tip_body[0]);
        let mut scene = Scene {
            world_shapes: link_shapes.clone(),
            base_clearance_m: 0.0,
            link_shapes,
            hand,
            objects: Vec::new(),
            allowed: HashSet::new(),
            self_pairs: Vec::new(),
            grip: Vec::new(),
            bvh: Bvh::new(),
            free_aabbs: Vec::new(),
        };
        scene.allow_structural_pairs(robot);
        scene.refresh_self_pairs(robot);
        scene.set_base_clearance(robot, robot.base.clearance_m);
        scene
    }

    /// How far the base's shapes must stay from the world's objects (0: touching is all that
    /// counts). A new scene keeps the robot's `base.clearance`.
    pub fn base_clearance(&self) -> f64 {
        self.base_clearance_m
    }

    /// Keeps the base's shapes `clearance_m` from the world's objects from now on: every test
    /// of a base link against the world ([`Checker::first_contact`],
    /// [`Checker::base_contact`]) is of its shapes grown by that much. The arm, the hand and
    /// what it holds keep their own shapes.
    pub fn set_base_clearance(&mut self, robot: &Robot, clearance_m: f64) {
        let clearance_m = if clearance_m.is_finite() { clearance_m.max(0.0) } else { 0.0 };
        self.base_clearance_m = clearance_m;
        for link in robot.rigid_group(robot.root) {
            let l = robot.link(link);
            self.world_shapes[link.0 as usize] =
                grown_to_parry(l.collisions.iter().map(|c| (&c.link_from_shape, &c.shape)), clearance_m);
        }
    }

    fn allow_structural_pairs(&mut self, robot: &Robot) {
        let n = robot.links.len();
        let group_of: Vec<LinkId> = (0..n).map(|i| robot.rigid_group(LinkId(i as u32))[0]).collect();
        for a in 0..n {
            for b in a + 1..n {
                let (ga, gb) = (group_of[a], group_of[b]);
                let parent_group =
                    |g: LinkId| robot.link(g).parent_joint.map(|j| group_of[robot.joint(j).parent.0 as usize]);
                let adjacent = ga == gb || parent_group(ga) == Some(gb) || parent_group(gb) == Some(ga);
                let siblings = parent_group(ga).is_some() && parent_group(ga) == parent_group(gb);
                if adjacent || siblings {
                    self.allowed.insert(key(Entity::Link(LinkId(a as u32)), Entity::Link(LinkId(b as u32))));
                }
            }
        }
        // Pairs in collision in every sampled configuration are built that way.
        let mut rng = StdRng::seed_from_u64(0x5eed);
        let candidates: Vec<(usize, usize)> = (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .filter(|&(a, b)| {
                self.link_shapes[a].is_some()
                    && self.link_shapes[b].is_some()
                    && !self.allowed.contains(&key(Entity::Link(LinkId(a as u32)), Entity::Link(LinkId(b as u32))))
            })
            .collect();
        let mut always = vec![true; candidates.len()];
        let mut values = robot.zero_values();
        let mut poses = Vec::new();
        for _ in 0..ALWAYS_SAMPLES {
            for (j, joint) in robot.joints.iter().enumerate() {
                if joint.kind.is_movable() {
                    let l = joint.limits;
                    values.joints[j] = if l.lower.is_finite() && l.upper.is_finite() {
                        rng.random_range(l.lower..=l.upper)
                    } else {
                        rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
                    };
                }
            }
            robot.link_poses_into(&values, &mut poses);
            for (k, &(a, b)) in candidates.iter().enumerate() {
                if always[k] {
                    always[k] = self.shapes_touch(&poses[a], a, &poses[b], b);
                }
            }
        }
        for (k, &(a, b)) in candidates.iter().enumerate() {
            if always[k] {
                self.allowed.insert(key(Entity::Link(LinkId(a as u32)), Entity::Link(LinkId(b as u32))));
            }
        }
    }

    fn shapes_touch(&self, pa: &Iso3, a: usize, pb: &Iso3, b: usize) -> bool {
        match (&self.link_shapes[a], &self.link_shapes[b]) {
            (Some(sa), Some(sb)) => query::intersection_test(pa, sa.as_ref(), pb, sb.as_ref()).unwrap_or(true),
            _ => false,
        }
    }

    fn refresh_self_pairs(&mut self, robot: &Robot) {
        let n = robot.links.len();
        self.self_pairs = (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (LinkId(a as u32), LinkId(b as u32))))
            .filter(|&(a, b)| {
                self.link_shapes[a.0 as usize].is_some()
                    && self.link_shapes[b.0 as usize].is_some()
                    && !self.allowed.contains(&key(Entity::Link(a), Entity::Link(b)))
            })
            .collect();
    }

    fn rebuild_bvh(&mut self) {
        self.free_aabbs = self
            .objects
            .iter()
            .enumerate()
            .filter_map(|(i, o)| {
                let o = o.as_ref()?;
                o.held.is_none().then(|| (i as u32, o.shape.compute_aabb(&o.world_from_object)))
            })
            .collect();
        let leaves: Vec<Aabb> = self.free_aabbs.iter().map(|(_, a)| *a).collect();
        self.bvh = Bvh::from_leaves(BvhBuildStrategy::default(), &leaves);
    }

    fn object(&self, id: ObjectId) -> Option<&Object> {
        self.objects.get(id.0 as usize).and_then(Option::as_ref)
    }

    fn object_mut(&mut self, id: ObjectId) -> Option<&mut Object> {
        self.objects.get_mut(id.0 as usize).and_then(Option::as_mut)
    }

    /// Adds an object at `world_from_object`.
    pub fn add(
        &mut self,
        name: &str,
        kind: ObjectKind,
        shape: &Shape,
        world_from_object: Iso3,
    ) -> Result<ObjectId, SceneError> {
        if !(world_from_object
            .translation
            .vector
            .iter()
            .chain(world_from_object.rotation.coords.iter())
            .all(|c| c.is_finite()))
        {
            return Err(SceneError::NotFinite { name: name.to_string() });
        }
        let parry = to_parry(shape).ok_or_else(|| SceneError::NoVolume { name: name.to_string() })?;
        self.objects.push(Some(Object {
            name: name.to_string(),
            kind,
            shape: parry,
            source: shape.clone(),
            world_from_object,
            held: None,
        }));
        self.rebuild_bvh();
        Ok(ObjectId(self.objects.len() as u32 - 1))
    }

    /// Removes an object (thesis "Remove parts").
    pub fn remove(&mut self, id: ObjectId) {
        if let Some(slot) = self.objects.get_mut(id.0 as usize) {
            *slot = None;
        }
        self.allowed.retain(|(a, b)| *a != Entity::Object(id) && *b != Entity::Object(id));
        self.rebuild_bvh();
    }

    /// Moves a free object (thesis "Update object").
    pub fn set_pose(&mut self, id: ObjectId, world_from_object: Iso3) {
        if let Some(o) = self.object_mut(id)
            && o.held.is_none()
        {
            o.world_from_object = world_from_object;
        }
        self.rebuild_bvh();
    }

    /// The object's world pose (for a held object, where it was when last updated).
    pub fn pose(&self, id: ObjectId) -> Option<Iso3> {
        self.object(id).map(|o| o.world_from_object)
    }

    pub fn name(&self, entity: Entity, robot: &Robot) -> String {
        match entity {
            Entity::Link(l) => format!("link `{}`", robot.link(l).name),
            Entity::Object(o) => self.object(o).map_or_else(|| "a removed object".into(), |o| format!("`{}`", o.name)),
        }
    }

    pub fn kind(&self, id: ObjectId) -> Option<ObjectKind> {
        self.object(id).map(|o| o.kind)
    }

    /// Lets two things touch (for example an inserted part and its base during the insert).
    pub fn allow(&mut self, a: Entity, b: Entity, robot: &Robot) {
        self.allowed.insert(key(a, b));
        self.refresh_self_pairs(robot);
    }

    /// Takes back an [`Scene::allow`].
    pub fn forbid(&mut self, a: Entity, b: Entity, robot: &Robot) {
        self.allowed.remove(&key(a, b));
        self.refresh_self_pairs(robot);
    }

    pub fn is_allowed(&self, a: Entity, b: Entity) -> bool {
        self.allowed.contains(&key(a, b))
    }

    /// The robot takes hold of an object with `link` (usually the tip) at the configuration
    /// `values`: from now on it moves with the link, may touch the hand, and counts against
    /// everything else.
    pub fn attach(&mut self, id: ObjectId, link: LinkId, robot: &Robot, values: &JointValues) {
        let world_from_link = robot.link_poses(values)[link.0 as usize];
        if let Some(world_from_object) = self.pose(id) {
            self.attach_at(id, link, world_from_link.inverse() * world_from_object);
        }
    }

    /// [`Scene::attach`] with the object's pose on the link given: for a grasp planned before
    /// the robot gets there.
    pub fn attach_at(&mut self, id: ObjectId, link: LinkId, link_from_object: Iso3) {
        let hand = self.hand.clone();
        if let Some(o) = self.object_mut(id) {
            o.held = Some(Held { link, link_from_object });
            for l in hand {
                self.allowed.insert(key(Entity::Object(id), Entity::Link(l)));
            }
        }
        self.rebuild_bvh();
    }

    /// The fingers stand `width_m` apart ([`Robot::hand_posture`]) while the robot holds what
    /// it holds: closed on it, not open as callers' templates have them. Letting go opens them.
    pub fn grip_with(&mut self, robot: &Robot, width_m: f64) {
        self.grip = robot.hand_posture(width_m);
    }

    /// The robot lets go of an object (thesis "Detach object"): it stays where the hand left
    /// it, as a free object that the hand may no longer touch.
    pub fn detach(&mut self, id: ObjectId, robot: &Robot, values: &JointValues) {
        self.grip.clear();
        let poses = robot.link_poses(values);
        let hand = self.hand.clone();
        if let Some(o) = self.object_mut(id)
            && let Some(h) = o.held.take()
        {
            o.world_from_object = poses[h.link.0 as usize] * h.link_from_object;
            for l in hand {
                self.allowed.remove(&key(Entity::Object(id), Entity::Link(l)));
            }
        }
        self.rebuild_bvh();
    }

    /// [`Scene::detach`] with the object's pose given: where the hand is believed to have
    /// left it.
    pub fn release_at(&mut self, id: ObjectId, world_from_object: Iso3) {
        self.grip.clear();
        let hand = self.hand.clone();
        if let Some(o) = self.object_mut(id) {
            o.held = None;
            o.world_from_object = world_from_object;
            for l in hand {
                self.allowed.remove(&key(Entity::Object(id), Entity::Link(l)));
            }
        }
        self.rebuild_bvh();
    }

    pub fn is_held(&self, id: ObjectId) -> bool {
        self.object(id).is_some_and(|o| o.held.is_some())
    }

    /// Joins `inserted` to `base` (thesis "Merge assembly parts"): one object with the base's
    /// name, kind and frame whose shape is both. Returns the merged object's id (the base's).
    pub fn merge(&mut self, base: ObjectId, inserted: ObjectId) -> Option<ObjectId> {
        let b = self.object(base)?;
        let i = self.object(inserted)?;
        if b.held.is_some() || i.held.is_some() || base == inserted {
            return None;
        }
        let base_from_inserted = b.world_from_object.inverse() * i.world_from_object;
        let merged =
            Shape::Compound(vec![(Iso3::identity(), b.source.clone()), (base_from_inserted, i.source.clone())]);
        let parry = to_parry(&merged)?;
        let o = self.object_mut(base)?;
        o.source = merged;
        o.shape = parry;
        self.remove(inserted);
        Some(base)
    }

    /// The robot link pairs the scene checks for self-collision: every pair of links with
    /// shapes that is not allowed to touch, each as (lower id, higher id), in increasing
    /// order. This is the set CP of thesis eq. 5.8, in the order of
    /// [`Checker::self_distances`]; it changes only when [`Scene::allow`] or
    /// [`Scene::forbid`] changes the allowed-collision matrix.
    pub fn self_pairs(&self) -> &[(LinkId, LinkId)] {
        &self.self_pairs
    }

    /// A checker that reuses buffers across many collision tests.
    pub fn checker<'a>(&'a self, robot: &'a Robot) -> Checker<'a> {
        Checker {
            scene: self,
            robot,
            poses: Vec::with_capacity(robot.links.len()),
            link_aabbs: Vec::with_capacity(robot.links.len()),
            values: robot.zero_values(),
        }
    }

    /// The ids of all objects.
    pub fn objects(&self) -> impl Iterator<Item = ObjectId> + '_ {
        self.objects.iter().enumerate().filter(|(_, o)| o.is_some()).map(|(i, _)| ObjectId(i as u32))
    }
}

fn subtree(robot: &Robot, top: LinkId) -> Vec<LinkId> {
    let mut out = vec![top];
    let mut i = 0;
    while i < out.len() {
        let l = out[i];
        out.extend(robot.joints.iter().filter(|j| j.parent == l).map(|j| j.child));
        i += 1;
    }
    out
}

/// Collision tests against one scene for one robot.
pub struct Checker<'a> {
    scene: &'a Scene,
    robot: &'a Robot,
    poses: Vec<Iso3>,
    /// The world bounding box of each link's own shape at `poses` (empty for a link with
    /// none), so that a test of many pairs computes each box once.
    link_aabbs: Vec<Aabb>,
    /// The caller's joint values with the scene's grip applied.
    values: JointValues,
}

impl<'a> Checker<'a> {
    /// Every link's pose at `values`, the fingers where the scene's grip holds them.
    fn pose_links(&mut self, values: &JointValues) {
        if self.scene.grip.is_empty() {
            self.robot.link_poses_into(values, &mut self.poses);
            return;
        }
        self.values.clone_from(values);
        for &(j, v) in &self.scene.grip {
            self.values.joints[j.0 as usize] = v;
        }
        self.robot.link_poses_into(&self.values, &mut self.poses);
    }

    /// The first pair found touching at `values`, if any.
    pub fn first_contact(&mut self, values: &JointValues) -> Option<Contact> {
        let scene = self.scene;
        self.pose_links(values);
        let poses = &self.poses;
        self.link_aabbs.clear();
        self.link_aabbs.extend(
            scene
                .link_shapes
                .iter()
                .zip(poses)
                .map(|(s, pose)| s.as_ref().map_or(Aabb::new_invalid(), |s| s.compute_aabb(pose))),
        );
        // Robot links against free objects.
        for (i, shape) in scene.world_shapes.iter().enumerate() {
            let Some(shape) = shape else { continue };
            let link = Entity::Link(LinkId(i as u32));
            let pose = &poses[i];
            // A link's world shape is its own but for the base's, grown by the clearance.
            let own = scene.link_shapes[i].as_ref().is_some_and(|own| std::ptr::addr_eq(own.as_ref(), shape.as_ref()));
            let aabb = if own { self.link_aabbs[i] } else { shape.compute_aabb(pose) };
            if let Some(hit) = self.against_world(link, shape, pose, &aabb) {
                return Some(Contact { a: link, b: hit });
            }
        }
        // Robot links against each other.
        for &(a, b) in &scene.self_pairs {
            let (Some(sa), Some(sb)) = (&scene.link_shapes[a.0 as usize], &scene.link_shapes[b.0 as usize]) else {
                continue;
            };
            let (pa, pb) = (&poses[a.0 as usize], &poses[b.0 as usize]);
            if self.link_aabbs[a.0 as usize].intersects(&self.link_aabbs[b.0 as usize])
                && query::intersection_test(pa, sa.as_ref(), pb, sb.as_ref()).unwrap_or(true)
            {
                return Some(Contact { a: Entity::Link(a), b: Entity::Link(b) });
            }
        }
        // Held objects against the world, the robot and each other.
        let held: Vec<(usize, Iso3)> = scene
            .objects
            .iter()
            .enumerate()
            .filter_map(|(i, o)| {
                let o = o.as_ref()?;
                let h = o.held?;
                Some((i, poses[h.link.0 as usize] * h.link_from_object))
            })
            .collect();
        for (k, (i, pose)) in held.iter().enumerate() {
            let Some(o) = &scene.objects[*i] else { continue };
            let me = Entity::Object(ObjectId(*i as u32));
            let aabb = o.shape.compute_aabb(pose);
            if let Some(hit) = self.against_world(me, &o.shape, pose, &aabb) {
                return Some(Contact { a: me, b: hit });
            }
            for (l, shape) in scene.link_shapes.iter().enumerate() {
                let Some(shape) = shape else { continue };
                let link = Entity::Link(LinkId(l as u32));
                if !scene.is_allowed(me, link)
                    && aabb.intersects(&self.link_aabbs[l])
                    && query::intersection_test(pose, o.shape.as_ref(), &poses[l], shape.as_ref()).unwrap_or(true)
                {
                    return Some(Contact { a: me, b: link });
                }
            }
            for (j, other) in held.iter().skip(k + 1) {
                let other_entity = Entity::Object(ObjectId(*j as u32));
                let Some(other_object) = &scene.objects[*j] else { continue };
                let other_shape = &other_object.shape;
                if !scene.is_allowed(me, other_entity)
                    && query::intersection_test(pose, o.shape.as_ref(), other, other_shape.as_ref()).unwrap_or(true)
                {
                    return Some(Contact { a: me, b: other_entity });
                }
            }
        }
        None
    }

    /// The first object the mobile base touches (the root link and everything fixed to it,
    /// the arm left out) with the base at `values.base`: a cheap test of where the base can
    /// stand before any arm is solved for.
    pub fn base_contact(&mut self, values: &JointValues) -> Option<Contact> {
        let scene = self.scene;
        self.pose_links(values);
        for link in self.robot.rigid_group(self.robot.root) {
            let Some(shape) = &scene.world_shapes[link.0 as usize] else { continue };
            let me = Entity::Link(link);
            let pose = &self.poses[link.0 as usize];
            if let Some(hit) = self.against_world(me, shape, pose, &shape.compute_aabb(pose)) {
                return Some(Contact { a: me, b: hit });
            }
        }
        None
    }

    /// How far the base's own shapes (not grown) stand from the nearest free object of the
    /// world with the base at `values.base`; 0 when they touch.
    pub fn base_distance(&mut self, values: &JointValues) -> f64 {
        let scene = self.scene;
        self.pose_links(values);
        let mut best = f64::INFINITY;
        for link in self.robot.rigid_group(self.robot.root) {
            let Some(shape) = &scene.link_shapes[link.0 as usize] else { continue };
            let me = Entity::Link(link);
            for (index, _) in &scene.free_aabbs {
                let other = Entity::Object(ObjectId(*index));
                if scene.is_allowed(me, other) {
                    continue;
                }
                let o = scene.objects[*index as usize].as_ref().expect("free objects exist");
                best = best.min(shape_distance(&self.poses[link.0 as usize], shape, &o.world_from_object, &o.shape));
            }
        }
        best
    }

    /// The two things of a contact, as a message names them.
    pub fn describe(&self, contact: &Contact) -> (String, String) {
        (self.scene.name(contact.a, self.robot), self.scene.name(contact.b, self.robot))
    }

    pub fn collides(&mut self, values: &JointValues) -> bool {
        self.first_contact(values).is_some()
    }

    /// The first free object that `shape` at `pose` (its world box `aabb`) touches.
    fn against_world(&self, me: Entity, shape: &SharedShape, pose: &Iso3, aabb: &Aabb) -> Option<Entity> {
        let scene = self.scene;
        for leaf in scene.bvh.intersect_aabb(aabb) {
            let index = scene.free_aabbs[leaf as usize].0 as usize;
            let other = Entity::Object(ObjectId(index as u32));
            if other == me || scene.is_allowed(me, other) {
                continue;
            }
            let Some(o) = &scene.objects[index] else { continue };
            if query::intersection_test(pose, shape.as_ref(), &o.world_from_object, o.shape.as_ref()).unwrap_or(true) {
                return Some(other);
            }
        }
        None
    }

    /// The pairs [`Checker::self_distances`] measures, in its order: [`Scene::self_pairs`].
    pub fn self_pairs(&self) -> &'a [(LinkId, LinkId)] {
        self.scene.self_pairs()
    }

    /// The distances D_(i,j) of thesis eq. 5.8 between the robot's own links at `values`,
    /// one per pair of [`Checker::self_pairs`] and in its order, into `out` (cleared first;
    /// no allocation once `out` and the checker have grown). In metres, between the closest
    /// points parry finds on the links' collision shapes (exact for boxes and hulls, within
    /// about 1e-9 m for cylinders and other curved shapes); 0 for a pair that touches or
    /// interpenetrates, and for a pair of shapes parry cannot measure (as touching, never as
    /// free). Held objects are not links and are left out.
    pub fn self_distances(&mut self, values: &JointValues, out: &mut Vec<f64>) {
        let scene = self.scene;
        self.pose_links(values);
        out.clear();
        out.extend(scene.self_pairs.iter().map(|&(a, b)| {
            let (a, b) = (a.0 as usize, b.0 as usize);
            match (&scene.link_shapes[a], &scene.link_shapes[b]) {
                (Some(sa), Some(sb)) => shape_distance(&self.poses[a], sa, &self.poses[b], sb),
                // Self pairs hold links with shapes only.
                _ => f64::INFINITY,
            }
        }));
    }

    /// The smallest distance between the robot (and what it holds) and the free objects,
    /// over pairs that are not allowed to touch; 0 when something touches.
    pub fn clearance(&mut self, values: &JointValues) -> f64 {
        let scene = self.scene;
        self.pose_links(values);
        let mut best = f64::INFINITY;
        let mut movers: Vec<(Entity, &SharedShape, Iso3)> = scene
            .link_shapes
            .iter()
            .enumerate()
            .filter_map(|(i, s)| Some((Entity::Link(LinkId(i as u32)), s.as_ref()?, self.poses[i])))
            .collect();
        for (i, o) in scene.objects.iter().enumerate() {
            if let Some(o) = o
                && let Some(h) = o.held
            {
                movers.push((
                    Entity::Object(ObjectId(i as u32)),
                    &o.shape,
                    self.poses[h.link.0 as usize] * h.link_from_object,
                ));
            }
        }
        for (me, shape, pose) in &movers {
            for (index, _) in &scene.free_aabbs {
                let other = Entity::Object(ObjectId(*index));
                if scene.is_allowed(*me, other) {
                    continue;
                }
                let o = scene.objects[*index as usize].as_ref().expect("free objects exist");
                best = best.min(shape_distance(pose, shape, &o.world_from_object, &o.shape));
            }
        }
        best
    }
}

/// The distance between two placed shapes: 0 when they touch, and for shapes parry cannot
/// measure. Through `closest_points` rather than `query::distance`, whose cuboid-cuboid special
/// case in parry 0.25 overestimates some gaps by centimetres (dimforge/parry#431; here the head
/// beside a tilted finger, 3.6 cm apart, measured 5.4 cm once the base turned); the general
/// closest-points path has no such case.
fn shape_distance(pa: &Iso3, a: &SharedShape, pb: &Iso3, b: &SharedShape) -> f64 {
    match query::closest_points(pa, a.as_ref(), pb, b.as_ref(), f64::MAX) {
        Ok(ClosestPoints::WithinMargin(pa, pb)) => (pa - pb).norm(),
        // Not reached with an unbounded margin.
        Ok(ClosestPoints::Disjoint) => f64::INFINITY,
        Ok(ClosestPoints::Intersecting) | Err(_) => 0.0,
    }
}

/// The link distances of thesis eq. 5.8 from the planning scene, for
/// [`crate::control::redundancy::SelfCollision`]: [`Checker::self_distances`] at whole-body
/// chain configurations (x, y, theta, then the arm), the joints outside the chain (the
/// gripper's) held as in a template. CP is [`Scene::self_pairs`], fixed while the scene is
/// borrowed here.
pub struct SceneSelfDistances<'a> {
    robot: &'a Robot,
    /// [`LinkDistances`] takes `&self`; the checker's buffers and the joint values are
    /// reused across the 2n + 1 calls of one eq. 5.8 gradient.
    scratch: RefCell<(Checker<'a>, JointValues)>,
}

impl<'a> SceneSelfDistances<'a> {
    /// `template` gives every joint of the robot (`robot.zero_values()` or the hand as it
    /// is); the chain's coordinates are overwritten at each query.
    pub fn new(robot: &'a Robot, scene: &'a Scene, template: JointValues) -> SceneSelfDistances<'a> {
        SceneSelfDistances { robot, scratch: RefCell::new((scene.checker(robot), template)) }
    }

    /// The link pairs, in the order of the distances.
    pub fn pairs(&self) -> &'a [(LinkId, LinkId)] {
        self.scratch.borrow().0.self_pairs()
    }
}

impl LinkDistances for SceneSelfDistances<'_> {
    /// `q` has one value per coordinate of the robot's `WholeBodyChain`.
    fn distances(&self, q: &[f64], out: &mut Vec<f64>) {
        assert_eq!(q.len(), self.robot.chain.dof(), "a whole-body configuration of the scene's robot");
        let (checker, values) = &mut *self.scratch.borrow_mut();
        self.robot.set_chain_config(values, q);
        checker.self_distances(values, out);
    }
}
