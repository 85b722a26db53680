//! Grasp selection under task constraints, thesis section 3.7: rank the grasp set by
//! P(C=1|u,t) (eq. 2.11 through eq. 3.7-3.10), then check the grasps in ranked order and take
//! the first with a valid configuration at both the pick and the place or insert pose; for it,
//! plan the platform locations (Alg. 2).
//!
//! Only grasps above the step's threshold are candidates: one below it blocks a task plane.
//! A two-finger grasp can be taken either way round about its approach; both are tried.

use super::platform::{NoPlatform, PlatformPlan, plan_platform_locations};
use super::sample::{Constraints, Rejections, Sampler};
use super::{LIFT_M, PRE_GRASP_M, PRE_INSERT_M, PlacementError, StepScene};
use crate::assembly::Assembly;
use crate::assembly::tasks::Placing;
use crate::assembly::tasks::StepTask;
use crate::geom::{Iso3, Pt3};
use crate::grasp::Grasp;
use crate::grasp::rank::{Ranked, rank};
use crate::grasp::task::TaskWeights;
use crate::planning::Scene;
use rand::SeedableRng;
use rand::rngs::StdRng;

/// How one candidate grasp fared.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Valid configurations at both poses, with the tool `flipped` or not (see
    /// [`Grasp::object_from_tcp`]).
    Feasible { flipped: bool, pick: Vec<f64>, place: Vec<f64> },
    /// Wider than the gripper opens.
    TooWide { width_m: f64, max_m: f64 },
    /// No valid configuration at one of the poses, either way round.
    Infeasible(NoPlatform),
}

/// A ranked grasp and what selection found for it.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub ranked: Ranked,
    pub verdict: Verdict,
}

/// The outcome of selection for one step.
#[derive(Clone, Debug)]
pub struct Selection {
    /// Every grasp of the set, ranked.
    pub ranked: Vec<Ranked>,
    /// The candidates evaluated, in ranked order.
    pub evaluated: Vec<Candidate>,
    /// The chosen grasp (index into the set), its tool flip and the platform locations.
    pub chosen: Option<(usize, bool, PlatformPlan)>,
}

/// The pick and place constraints of a grasp at a step.
pub struct Poses {
    pub world_from_tcp_pick: Iso3,
    pub world_from_tcp_place: Iso3,
    /// Where the tool approaches them from: the pre-grasp and the pre-place or pre-insert
    /// pose.
    pub pre_pick: Iso3,
    pub pre_place: Iso3,
    /// p3 and p4 of eq. 3.1: where the part is at the pick and at the place or insert.
    pub p3: Pt3,
    pub p4: Pt3,
}

impl Poses {
    pub fn of(task: &StepTask, grasp: &Grasp, flipped: bool) -> Poses {
        let object_from_tcp = grasp.object_from_tcp(flipped);
        let pick = task.world_from_picked * object_from_tcp;
        let place = task.world_from_placed * object_from_tcp;
        let pre_place = match &task.placing {
            Placing::Reconfigure { .. } => Iso3::translation(0.0, 0.0, LIFT_M) * place,
            Placing::Insert { direction, .. } => {
                let out = direction.into_inner() * PRE_INSERT_M;
                Iso3::translation(out.x, out.y, out.z) * place
            }
        };
        Poses {
            world_from_tcp_pick: pick,
            world_from_tcp_place: place,
            pre_pick: pick * Iso3::translation(0.0, 0.0, -PRE_GRASP_M),
            pre_place,
            p3: task.world_from_picked.translation.vector.into(),
            p4: task.world_from_placed.translation.vector.into(),
        }
    }
}

impl Poses {
    /// The constraints of eq. 3.1 at the pick and at the place or insert pose.
    pub fn constraints<'s>(&self, pick_scene: &'s Scene, place_scene: &'s Scene) -> (Constraints<'s>, Constraints<'s>) {
        (
            Constraints {
                world_from_tcp: self.world_from_tcp_pick,
                look_at: self.p3,
                scene: pick_scene,
                approach: Some(self.pre_pick),
                clearance_m: 0.0,
            },
            Constraints {
                world_from_tcp: self.world_from_tcp_place,
                look_at: self.p4,
                scene: place_scene,
                approach: Some(self.pre_place),
                clearance_m: super::HAND_CLEARANCE_M,
            },
        )
    }
}

/// Section 3.7 for one step. `start` is the robot's configuration when the step begins.
pub fn select(
    sampler: &mut Sampler,
    asm: &Assembly,
    task: &StepTask,
    start: &[f64],
) -> Result<Selection, PlacementError> {
    let robot = sampler.robot;
    let gripper = robot.gripper.as_ref().ok_or(PlacementError::NoGripper)?;
    let ty = asm
        .part_type(asm.owner(task.picked))
        .ok_or_else(|| PlacementError::NoShape(asm.node_name(task.picked).into()))?;
    let normals: Vec<_> = task.planes.iter().map(|p| p.normal).collect();
    let ranked = rank(&ty.grasps, &normals, TaskWeights::default());
    let step_scene = StepScene::new(robot, asm, task)?;
    let pick_scene = step_scene.at_pick(robot);
    let mut rng = StdRng::seed_from_u64(sampler.options().seed ^ (u64::from(task.step.0) << 32));
    let mut evaluated = Vec::new();
    let mut chosen = None;
    for r in ranked.iter().filter(|r| r.passes) {
        if chosen.is_some() && evaluated.len() >= sampler.options().report_top {
            break;
        }
        let grasp = &ty.grasps[r.index];
        if grasp.width_m > gripper.max_width_m {
            evaluated.push(Candidate {
                ranked: *r,
                verdict: Verdict::TooWide { width_m: grasp.width_m, max_m: gripper.max_width_m },
            });
            continue;
        }
        let mut failure = None;
        let mut found = None;
        for flipped in [false, true] {
            let poses = Poses::of(task, grasp, flipped);
            let place_scene = step_scene.at_place(robot, &grasp.object_from_tcp(flipped), grasp.width_m);
            let (pick, place) = poses.constraints(&pick_scene, &place_scene);
            let c1 = match sampler.sample(&pick, start, &mut rng) {
                Ok(c1) => c1,
                Err(r) => {
                    merge(&mut failure, NoPlatform::Pick(r));
                    continue;
                }
            };
            match sampler.sample(&place, start, &mut rng) {
                Ok(c2) => {
                    found = Some((flipped, c1, c2));
                    break;
                }
                Err(r) => merge(&mut failure, NoPlatform::Place(r)),
            }
        }
        let verdict = match found {
            Some((flipped, pick, place)) => {
                if chosen.is_none() {
                    let poses = Poses::of(task, grasp, flipped);
                    let place_scene = step_scene.at_place(robot, &grasp.object_from_tcp(flipped), grasp.width_m);
                    let (pick_c, place_c) = poses.constraints(&pick_scene, &place_scene);
                    // Alg. 2 line 2 is done: c1 is the pick configuration just found.
                    if let Ok(plan) = plan_platform_locations(
                        sampler,
                        &pick_c,
                        &place_c,
                        start,
                        Some((pick.clone(), place.clone())),
                        &mut rng,
                    ) {
                        chosen = Some((r.index, flipped, plan));
                    }
                }
                Verdict::Feasible { flipped, pick, place }
            }
            None => Verdict::Infeasible(failure.unwrap_or(NoPlatform::Pick(Rejections::default()))),
        };
        evaluated.push(Candidate { ranked: *r, verdict });
    }
    Ok(Selection { ranked, evaluated, chosen })
}

/// Keeps the failure that got furthest (a place failure means the pick worked), summing the
/// rejections of failures of the same kind.
fn merge(slot: &mut Option<NoPlatform>, new: NoPlatform) {
    *slot = Some(match (slot.take(), new) {
        (None, n) => n,
        (Some(NoPlatform::Pick(mut a)), NoPlatform::Pick(b)) => {
            a.absorb(&b);
            NoPlatform::Pick(a)
        }
        (Some(NoPlatform::Place(mut a)), NoPlatform::Place(b)) => {
            a.absorb(&b);
            NoPlatform::Place(a)
        }
        (Some(NoPlatform::Place(a)), NoPlatform::Pick(_)) | (Some(NoPlatform::Pick(_)), NoPlatform::Place(a)) => {
            NoPlatform::Place(a)
        }
    });
}
