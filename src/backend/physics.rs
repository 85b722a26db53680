//! Rigid-body physics for the simulator's truth, on rapier (rapier3d-f64 0.31, the last
//! release on the parry and nalgebra we use).
//!
//! A [`World`] holds bodies of our shapes: static ones (floor, table, obstacles), dynamic ones
//! with a mass, a friction coefficient and a restitution (parts and objects), and kinematic
//! ones that follow the poses they are given (the robot's links, as a position-controlled arm
//! and base follow their commands). Two bodies may be joined by a [`Slider`], a prismatic joint
//! driven at a speed by a motor of limited force: a finger on its palm, which squeezes with at
//! most that force once it meets something, as a real gripper does.
//!
//! The step is fixed, [`STEP_S`] (2 ms), with [`SOLVER_ITERATIONS`] velocity iterations. Both
//! were measured before this module was written: a kinematic palm with two 60 g fingers lifts
//! a 1 kg box at 20 N and mu 0.5 and drops 3 kg, as 2 mu F > m g says, at 12 iterations and
//! 2 ms, and dropped the 1 kg box at rapier's default of 4 iterations or with 6 g fingers
//! (mass ratios and iterations matter). Friction coefficients of two bodies in contact
//! combine by their mean unless one asks for less ([`Material::frictionless`] takes the lower).
//!
//! Rapier runs single-threaded here (no `parallel` feature), so the same bodies added in the
//! same order give the same motion, bit for bit, on any number of threads.

use crate::geom::shape::Shape;
use crate::geom::{Iso3, Pt3, Vec3};
use rapier3d_f64::prelude::{
    ActiveCollisionTypes, ActiveHooks, CCDSolver, CoefficientCombineRule, ColliderBuilder, ColliderSet,
    DefaultBroadPhase, Group, ImpulseJointHandle, ImpulseJointSet, IntegrationParameters, InteractionGroups,
    InteractionTestMode, IslandManager, MultibodyJointSet, NarrowPhase, PairFilterContext, PhysicsHooks,
    PhysicsPipeline, PrismaticJointBuilder, RigidBodyBuilder, RigidBodyHandle, RigidBodySet, RigidBodyType,
    SolverFlags, SpringCoefficients,
};
use std::collections::HashSet;

/// The physics step.
pub const STEP_S: f64 = 0.002;
/// Velocity iterations of the contact and joint solver per step.
pub const SOLVER_ITERATIONS: usize = 12;
/// Standard gravity, m/s^2 (down the world's z).
pub const GRAVITY_M_S2: f64 = 9.80665;
/// Contacts are springs that the solver makes stiff (acceleration-based: the stiffness scales
/// with the lighter body's mass): rapier's default of 30 Hz lets a 60 g finger pressing with
/// 20 N sink 9 mm into what it squeezes (k = m (2 pi f)^2 = 2.1 kN/m). At 300 Hz it sinks
/// a tenth of a millimetre; the solver stays stable, the springs being solved implicitly.
const CONTACT_HZ: f64 = 300.0;
/// Critically damped. Rapier's default of 5 (over-damped) lets a 5 g roll standing on its
/// 2 cm foot creep over, 0.1 degree a second upright and on to the table from 2 degrees, far
/// inside its critical angle (`tests/physics.rs`, a roll let go tilted).
const CONTACT_DAMPING_RATIO: f64 = 1.0;
/// How deep contacts may sink before the solver pushes them apart: rapier's default of 1 mm
/// would rest every part a millimetre in the table, as deep as a collision counts from
/// (`stage::DEPTH_LIMIT_M`); a tenth of that keeps resting contacts well inside it.
const ALLOWED_PENETRATION_M: f64 = 1e-4;
/// How hard a slider's motor tracks its speed: acceleration per unit of speed error, 1/s
/// (rapier's acceleration-based motor damping). At 10^4 a finger reaches its speed within a
/// few steps; the force limit, not the gain, decides how hard it squeezes.
pub const MOTOR_GAIN: f64 = 1.0e4;
/// The collision group of the robot's bodies ([`World::set_robot`]); every other body is in
/// rapier's default, group 1.
const ROBOT_GROUP: Group = Group::GROUP_2;
/// A body faster than this has exploded (a solver blow-up, not a motion of the world).
pub const MAX_SPEED_M_S: f64 = 50.0;

/// How a body's surface meets another's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Coulomb friction coefficient, 0 or more.
    pub friction: f64,
    /// Coefficient of restitution in [0, 1].
    pub restitution: f64,
    /// Whether the lower of two coefficients counts in a contact (else their mean).
    pub take_lower: bool,
}

impl Material {
    pub fn new(friction: f64, restitution: f64) -> Material {
        Material { friction, restitution, take_lower: false }
    }

    /// A surface without friction, whatever it touches (a pusher in tests, say).
    pub fn frictionless() -> Material {
        Material { friction: 0.0, restitution: 0.0, take_lower: true }
    }
}

/// How a body moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Never moves.
    Static,
    /// Moved by gravity and contacts: its mass, the inertia its shape gives at uniform density.
    Dynamic { mass_kg: f64 },
    /// Follows the poses it is given ([`World::set_target`]), pushing what is in its way.
    Kinematic,
}

/// A body of a [`World`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BodyId(RigidBodyHandle);

/// A prismatic joint with a motor between two bodies of a [`World`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Slider(ImpulseJointHandle);

/// Why a body cannot be added, or why the simulation cannot go on.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PhysicsError {
    #[error("a shape with no volume cannot be a body")]
    NoVolume,
    #[error("a body's mass must be a positive number (it is {0})")]
    BadMass(f64),
    #[error("friction must be 0 or more and restitution in [0, 1] (they are {friction} and {restitution})")]
    BadMaterial { friction: f64, restitution: f64 },
    #[error("a slider's force must be a positive number (it is {0})")]
    BadForce(f64),
    #[error("the simulation exploded at {t_s:.3} s: a body {why}")]
    Exploded { t_s: f64, why: String },
}

/// Rigid bodies, their contacts and joints, stepped at [`STEP_S`].
pub struct World {
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    ccd: CCDSolver,
    hooks: PassThrough,
    steps: u64,
}

impl Clone for World {
    /// The same world, stepping on as this one would: the pipeline holds only buffers of a
    /// step (rapier says so), so a new one takes its place.
    fn clone(&self) -> World {
        World {
            params: self.params,
            pipeline: PhysicsPipeline::new(),
            islands: self.islands.clone(),
            broad_phase: self.broad_phase.clone(),
            narrow_phase: self.narrow_phase.clone(),
            bodies: self.bodies.clone(),
            colliders: self.colliders.clone(),
            joints: self.joints.clone(),
            multibody_joints: self.multibody_joints.clone(),
            ccd: self.ccd.clone(),
            hooks: self.hooks.clone(),
            steps: self.steps,
        }
    }
}

/// Pairs of bodies whose contacts are measured but not solved: each passes through the other.
#[derive(Clone, Default)]
struct PassThrough(HashSet<(RigidBodyHandle, RigidBodyHandle)>);

impl PassThrough {
    fn key(a: RigidBodyHandle, b: RigidBodyHandle) -> (RigidBodyHandle, RigidBodyHandle) {
        if a.into_raw_parts() <= b.into_raw_parts() { (a, b) } else { (b, a) }
    }
}

impl PhysicsHooks for PassThrough {
    fn filter_contact_pair(&self, context: &PairFilterContext) -> Option<SolverFlags> {
        let through = match (context.rigid_body1, context.rigid_body2) {
            (Some(a), Some(b)) => self.0.contains(&PassThrough::key(a, b)),
            _ => false,
        };
        Some(if through { SolverFlags::empty() } else { SolverFlags::default() })
    }
}

/// Two bodies in contact in a step (as it began): how deep they interpenetrate and the impulse the
/// solver pushed them apart with in it (0 for a pair it does not solve: a kinematic body in a
/// static one, or a pair that passes through).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touching {
    pub a: BodyId,
    pub b: BodyId,
    pub depth_m: f64,
    pub impulse_n_s: f64,
    /// The deepest contact's normal, world frame, pointing from `a` towards `b`.
    pub normal: Vec3,
    /// The impulse on `b`, as a vector: every contact point's along its manifold's normal.
    pub push_n_s: Vec3,
}

impl Default for World {
    fn default() -> Self {
        World::new()
    }
}

impl World {
    /// An empty world under gravity.
    pub fn new() -> World {
        let params = IntegrationParameters {
            dt: STEP_S,
            num_solver_iterations: SOLVER_ITERATIONS,
            contact_softness: SpringCoefficients::new(CONTACT_HZ, CONTACT_DAMPING_RATIO),
            normalized_allowed_linear_error: ALLOWED_PENETRATION_M,
            ..IntegrationParameters::default()
        };
        World {
            params,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            ccd: CCDSolver::new(),
            hooks: PassThrough::default(),
            steps: 0,
        }
    }

    /// Adds a body of `shape` at `pose`. Meshes collide as their convex hulls. Contacts of a
    /// kinematic body with static ones are measured (never solved: neither gives way), so that
    /// [`World::contacts`] sees a link that runs into the table.
    pub fn add(
        &mut self,
        pose: &Iso3,
        shape: &Shape,
        motion: Motion,
        material: Material,
    ) -> Result<BodyId, PhysicsError> {
        let Material { friction, restitution, take_lower } = material;
        if !(friction >= 0.0 && friction.is_finite() && (0.0..=1.0).contains(&restitution)) {
            return Err(PhysicsError::BadMaterial { friction, restitution });
        }
        let collision = crate::planning::shapes::to_parry_solid(shape).ok_or(PhysicsError::NoVolume)?;
        let body = match motion {
            Motion::Static => RigidBodyBuilder::fixed(),
            Motion::Dynamic { .. } => RigidBodyBuilder::dynamic(),
            Motion::Kinematic => RigidBodyBuilder::kinematic_position_based(),
        }
        .pose(*pose)
        .build();
        let mut collider = ColliderBuilder::new(collision)
            .friction(friction)
            .restitution(restitution)
            .active_collision_types(ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED)
            .active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS);
        if take_lower {
            collider = collider.friction_combine_rule(CoefficientCombineRule::Min);
        }
        if let Motion::Dynamic { mass_kg } = motion {
            if !(mass_kg > 0.0 && mass_kg.is_finite()) {
                return Err(PhysicsError::BadMass(mass_kg));
            }
            collider = collider.mass(mass_kg);
        }
        let handle = self.bodies.insert(body);
        self.colliders.insert_with_parent(collider.build(), handle, &mut self.bodies);
        Ok(BodyId(handle))
    }

    /// Joins `child` to `parent` so that it slides along `axis` (in `parent`'s frame) from
    /// where it stands now, `travel_m` = [lower, upper] along the axis, the two never touching
    /// each other; a motor at rest pushes along it with at most `max_force_n`.
    pub fn add_slider(
        &mut self,
        parent: BodyId,
        child: BodyId,
        axis: Vec3,
        travel_m: [f64; 2],
        max_force_n: f64,
    ) -> Result<Slider, PhysicsError> {
        if !(max_force_n > 0.0 && max_force_n.is_finite()) {
            return Err(PhysicsError::BadForce(max_force_n));
        }
        // Anchored at the child's centre of mass, as it stands in the parent's frame now: a
        // motor pushing anywhere else levers the finger against the joint's locked turns, and
        // the solver then passes on a fraction of its force (a finger whose pad stands 4 cm
        // from its origin squeezed with 8 N of 20).
        let centre = self.bodies.get(child.0).map_or(Pt3::origin(), |b| *b.center_of_mass());
        let anchor = self.pose(parent).inverse() * centre;
        let child_from_parent = self.pose(child).inverse() * self.pose(parent);
        let axis = nalgebra::Unit::new_normalize(axis);
        let joint = PrismaticJointBuilder::new(axis)
            .local_anchor1(anchor)
            .local_anchor2(self.pose(child).inverse() * centre)
            .local_axis2(child_from_parent * axis)
            .limits(travel_m)
            .motor_velocity(0.0, MOTOR_GAIN)
            .motor_max_force(max_force_n)
            .contacts_enabled(false);
        Ok(Slider(self.joints.insert(parent.0, child.0, joint, true)))
    }

    /// Drives a slider's motor towards `speed_m_s` along its axis (within its force limit).
    pub fn drive(&mut self, slider: Slider, speed_m_s: f64) {
        let Some(joint) = self.joints.get_mut(slider.0, true) else {
            return;
        };
        if let Some(prismatic) = joint.data.as_prismatic_mut() {
            prismatic.set_motor_velocity(speed_m_s, MOTOR_GAIN);
        }
        // A resting finger sleeps; a new command wakes it (and what it hangs on).
        let (a, b) = (joint.body1, joint.body2);
        for body in [a, b] {
            if let Some(body) = self.bodies.get_mut(body) {
                body.wake_up(true);
            }
        }
    }

    /// A kinematic body with no shape at `pose`: something to hang sliders on that touches
    /// nothing (a finger's place on its palm).
    pub fn add_anchor(&mut self, pose: &Iso3) -> BodyId {
        BodyId(self.bodies.insert(RigidBodyBuilder::kinematic_position_based().pose(*pose).build()))
    }

    /// Whether a shape of `body` comes within `margin_m` of a shape it may touch (one not of
    /// the robot's, [`World::set_robot`], when it is the robot's): their bounding boxes,
    /// grown by the margin, overlap. A conservative test, cheap enough for every step.
    pub fn near_anything(&self, body: BodyId, margin_m: f64) -> bool {
        let Some(b) = self.bodies.get(body.0) else { return false };
        b.colliders().iter().filter_map(|&c| self.colliders.get(c)).any(|mine| {
            let reach = mine.compute_aabb();
            let groups = mine.collision_groups();
            self.colliders.iter().any(|(_, other)| {
                if other.parent() == Some(body.0) || !groups.test(other.collision_groups()) {
                    return false;
                }
                let other = other.compute_aabb();
                (0..3).all(|i| other.mins[i] <= reach.maxs[i] + margin_m && other.maxs[i] >= reach.mins[i] - margin_m)
            })
        })
    }

    /// Puts a body among the robot's: its shapes meet no other robot body's (a finger slides
    /// along its palm without touching it), and everything else as before.
    pub fn set_robot(&mut self, body: BodyId) {
        let groups = InteractionGroups::new(ROBOT_GROUP, Group::ALL.difference(ROBOT_GROUP), InteractionTestMode::And);
        let Some(b) = self.bodies.get(body.0) else { return };
        for collider in b.colliders().to_vec() {
            if let Some(c) = self.colliders.get_mut(collider) {
                c.set_collision_groups(groups);
            }
        }
    }

    /// How far a slider's child stands along its axis from where it was joined.
    pub fn slider_travel(&self, slider: Slider) -> f64 {
        let Some(joint) = self.joints.get(slider.0) else { return 0.0 };
        let (parent, child) = (self.pose(BodyId(joint.body1)), self.pose(BodyId(joint.body2)));
        let frame = joint.data.local_frame1;
        let anchor = parent * Pt3::from(frame.translation.vector);
        let axis = parent.rotation * (frame.rotation * Vec3::x());
        (child * Pt3::from(joint.data.local_frame2.translation.vector) - anchor).dot(&axis)
    }

    /// Resists `body` turning about `axis` (a unit vector) relative to `reference` with a torque
    /// of at most `max_torque_nm` through the next step, as the torsional friction of a soft
    /// contact patch does: an impulse that stops the relative turn if it can.
    pub fn resist_turn(&mut self, body: BodyId, reference: BodyId, axis: Vec3, max_torque_nm: f64) {
        let reference_spin = self.bodies.get(reference.0).map_or(0.0, |b| b.angvel().dot(&axis));
        let Some(b) = self.bodies.get_mut(body.0) else { return };
        if !b.is_dynamic() {
            return;
        }
        let spin = b.angvel().dot(&axis) - reference_spin;
        let props = &b.mass_properties().local_mprops;
        let in_principal = (b.position().rotation * props.principal_inertia_local_frame).inverse() * axis;
        let inverse = props.inv_principal_inertia.component_mul(&in_principal).dot(&in_principal);
        if inverse.is_nan() || inverse <= 0.0 {
            return;
        }
        let impulse = (spin / inverse).clamp(-max_torque_nm * STEP_S, max_torque_nm * STEP_S);
        b.apply_torque_impulse(-axis * impulse, true);
    }

    /// Sets the most a slider's motor pushes with, N (0 or more).
    pub fn set_slider_force(&mut self, slider: Slider, max_force_n: f64) {
        if let Some(prismatic) = self.joints.get_mut(slider.0, false).and_then(|j| j.data.as_prismatic_mut()) {
            prismatic.set_motor_max_force(max_force_n.max(0.0));
        }
    }

    /// Removes a body (and the joints on it).
    pub fn remove(&mut self, body: BodyId) {
        self.hooks.0.retain(|&(a, b)| a != body.0 && b != body.0);
        self.bodies.remove(
            body.0,
            &mut self.islands,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody_joints,
            true,
        );
    }

    /// Makes a slider's child ride on its parent (`true`): a kinematic body from where it
    /// stands, following [`World::set_target`], its joint switched off, so that the solver
    /// has nothing of it to solve; or (`false`) a dynamic body on its slider again.
    pub fn set_riding(&mut self, slider: Slider, riding: bool) {
        let Some(joint) = self.joints.get_mut(slider.0, false) else { return };
        joint.data.set_enabled(!riding);
        let child = BodyId(joint.body2);
        self.set_kinematic(child, riding);
    }

    /// Makes a body kinematic (it follows [`World::set_target`] from where it stands) or
    /// dynamic again (with the mass it was added with), waking it.
    pub fn set_kinematic(&mut self, body: BodyId, kinematic: bool) {
        if let Some(b) = self.bodies.get_mut(body.0) {
            let kind = if kinematic { RigidBodyType::KinematicPositionBased } else { RigidBodyType::Dynamic };
            b.set_body_type(kind, true);
            if kinematic {
                let here = *b.position();
                b.set_next_kinematic_position(here);
            }
        }
    }

    /// Whether the contacts of `a` and `b` are solved (the default) or only measured, each
    /// passing through the other.
    pub fn set_pass_through(&mut self, a: BodyId, b: BodyId, through: bool) {
        let key = PassThrough::key(a.0, b.0);
        if through {
            self.hooks.0.insert(key);
        } else {
            self.hooks.0.remove(&key);
        }
        // A pair the narrow phase already holds keeps its solver flags until it is filtered
        // again; waking both makes that happen in the next step.
        for body in [a, b] {
            if let Some(body) = self.bodies.get_mut(body.0) {
                body.wake_up(true);
            }
        }
    }

    /// Every pair of bodies whose shapes interpenetrate or pushed each other in the last step:
    /// the contacts it began with (rapier detects them before it moves the bodies), and the
    /// impulses it solved them with.
    pub fn contacts(&self) -> impl Iterator<Item = Touching> + '_ {
        self.narrow_phase.contact_pairs().filter_map(|pair| {
            let a = self.colliders.get(pair.collider1)?.parent()?;
            let b = self.colliders.get(pair.collider2)?.parent()?;
            let mut depth_m: f64 = 0.0;
            let mut impulse_n_s = 0.0;
            let mut normal = Vec3::zeros();
            let mut push_n_s = Vec3::zeros();
            for manifold in &pair.manifolds {
                for point in &manifold.points {
                    if -point.dist > depth_m {
                        depth_m = -point.dist;
                        normal = manifold.data.normal;
                    }
                    impulse_n_s += point.data.impulse;
                    push_n_s += manifold.data.normal * point.data.impulse;
                }
            }
            (depth_m > 0.0 || impulse_n_s > 0.0).then_some(Touching {
                a: BodyId(a),
                b: BodyId(b),
                depth_m,
                impulse_n_s,
                normal,
                push_n_s,
            })
        })
    }

    /// Puts a body at `pose` at rest, at once (no motion in between: nothing it passes is
    /// pushed).
    pub fn place(&mut self, body: BodyId, pose: &Iso3) {
        if let Some(b) = self.bodies.get_mut(body.0) {
            b.set_position(*pose, true);
            b.set_next_kinematic_position(*pose);
            b.set_linvel(Vec3::zeros(), true);
            b.set_angvel(Vec3::zeros(), true);
        }
    }

    /// Where a kinematic body is to be at the end of the next step.
    pub fn set_target(&mut self, body: BodyId, pose: &Iso3) {
        if let Some(b) = self.bodies.get_mut(body.0) {
            b.set_next_kinematic_position(*pose);
        }
    }

    /// One step of [`STEP_S`]; fails when a body's pose is not a number or it moves faster
    /// than [`MAX_SPEED_M_S`].
    pub fn step(&mut self) -> Result<(), PhysicsError> {
        self.pipeline.step(
            &Vec3::new(0.0, 0.0, -GRAVITY_M_S2),
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody_joints,
            &mut self.ccd,
            &self.hooks,
            &(),
        );
        self.steps += 1;
        for (_, body) in self.bodies.iter() {
            let p = body.position();
            let finite = p.translation.vector.iter().chain(p.rotation.coords.iter()).all(|x| x.is_finite());
            let speed = body.linvel().norm();
            if !finite || speed.is_nan() {
                return Err(PhysicsError::Exploded { t_s: self.time_s(), why: "left the numbers".to_string() });
            }
            if speed > MAX_SPEED_M_S {
                return Err(PhysicsError::Exploded { t_s: self.time_s(), why: format!("moved at {speed:.0} m/s") });
            }
        }
        Ok(())
    }

    /// Steps for `duration_s` (rounded to whole steps).
    pub fn run(&mut self, duration_s: f64) -> Result<(), PhysicsError> {
        for _ in 0..(duration_s / STEP_S).round() as u64 {
            self.step()?;
        }
        Ok(())
    }

    /// Simulated time since the world was made.
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * STEP_S
    }

    /// Where a body's centre of mass is, world frame.
    pub fn centre_of_mass(&self, body: BodyId) -> Pt3 {
        self.bodies.get(body.0).map_or(Pt3::origin(), |b| *b.center_of_mass())
    }

    /// Where a body stands.
    pub fn pose(&self, body: BodyId) -> Iso3 {
        self.bodies.get(body.0).map_or_else(Iso3::identity, |b| *b.position())
    }
}
