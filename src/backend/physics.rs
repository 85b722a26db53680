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
    CCDSolver, CoefficientCombineRule, ColliderBuilder, ColliderSet, DefaultBroadPhase, ImpulseJointHandle,
    ImpulseJointSet, IntegrationParameters, IslandManager, MultibodyJointSet, NarrowPhase, PhysicsPipeline,
    PrismaticJointBuilder, RigidBodyBuilder, RigidBodyHandle, RigidBodySet, SpringCoefficients,
};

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
const CONTACT_DAMPING_RATIO: f64 = 5.0;
/// How hard a slider's motor tracks its speed: acceleration per unit of speed error, 1/s
/// (rapier's acceleration-based motor damping). At 10^4 a finger reaches its speed within a
/// few steps; the force limit, not the gain, decides how hard it squeezes.
const MOTOR_GAIN: f64 = 1.0e4;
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
    steps: u64,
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
            steps: 0,
        }
    }

    /// Adds a body of `shape` at `pose`. Meshes collide as their convex hulls.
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
        let collision = crate::planning::shapes::to_parry(shape).ok_or(PhysicsError::NoVolume)?;
        let body = match motion {
            Motion::Static => RigidBodyBuilder::fixed(),
            Motion::Dynamic { .. } => RigidBodyBuilder::dynamic(),
            Motion::Kinematic => RigidBodyBuilder::kinematic_position_based(),
        }
        .pose(*pose)
        .build();
        let mut collider = ColliderBuilder::new(collision).friction(friction).restitution(restitution);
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
        // Anchored at the child's origin, as it stands in the parent's frame now.
        let anchor = self.pose(parent).inverse() * Pt3::from(self.pose(child).translation.vector);
        let child_from_parent = self.pose(child).inverse() * self.pose(parent);
        let axis = nalgebra::Unit::new_normalize(axis);
        let joint = PrismaticJointBuilder::new(axis)
            .local_anchor1(anchor)
            .local_anchor2(Pt3::origin())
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
            &(),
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

    /// Where a body stands.
    pub fn pose(&self, body: BodyId) -> Iso3 {
        self.bodies.get(body.0).map_or_else(Iso3::identity, |b| *b.position())
    }
}
