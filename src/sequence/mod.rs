//! Assembly sequence planning: the orders of `P.I` and `P.R` steps that build a program's
//! product ([`Product`]) under the checker's rules, best first.
//!
//! The thesis hand-writes its sequences and shows that the order matters (section 3.9, fig.
//! 3.26: sequence 2 of the radio needs five steps where the others need six, and is the
//! fastest). Classic assembly sequence planning (assembly by disassembly, AND/OR graphs)
//! orders mates by geometry alone; here a step is valid only as the skills will run it:
//!
//! - a `P.I` joins the node holding its inserted feature to the node holding its base feature,
//!   and needs the base feature to face up (within [`UPWARD_TOLERANCE_DEG`]) in the base
//!   node's resting orientation (LANGUAGE.md rule 6), and a grasp of the inserted node whose
//!   P(C=1|u,t) clears the threshold for its resting plane, its mating face and the mate's
//!   `keep` planes (rule 7, eq. 3.7);
//! - a `P.R` turns a node onto another stable plane of its frame-owning part (rule 5), with
//!   a grasp that keeps both planes free (rule 7). The search only offers one that makes some
//!   pending mate of the node possible that was not before, and never two in a row of the
//!   same node, so that it does not wander through orientations;
//! - a subproduct takes its base node's frame, rest and place on the table, as `check` and
//!   the simulator have it.
//!
//! The search is A* over partial assemblies (which nodes exist, how each rests, which mates
//! are made, where the robot stands). A step costs the time of [`TimeModel`], an estimate
//! from the robot's motion limits; the heuristic, the pending mates times the least a `P.I`
//! costs, never exceeds what is left (each pending mate needs a `P.I` of its own), so the
//! sequences come out cheapest first under that estimate. Each partial assembly may be
//! expanded once per sequence wanted, which gives the best few sequences rather than the best
//! one (the k-shortest-paths reading of A*). The estimate is crude by design: the finalists are
//! ranked by the motion planner's own prediction (`skillasm sequence` runs each on the
//! dry-run robot); the search itself never calls the planner.

pub mod text;

use crate::assembly::product::{PartSet, Product};
use crate::assembly::tasks::{PlaneRole, TaskPlane, push_plane};
use crate::assembly::{Assembly, PartId, UPWARD_TOLERANCE_DEG, tilt_deg};
use crate::geom::Dir3;
use crate::grasp::task::{self, TaskWeights};
use crate::parts::{PartType, PlaneId};
use crate::robot::{JointKind, Robot};
use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// The errors of a program's order alone (LANGUAGE.md rules 5 to 7: a `P.R` onto a plane that
/// is not stable, an insert into a feature that does not face up, a step with no grasp for its
/// task planes): what a new order can mend.
pub const ORDER_ERRORS: [crate::diag::Code; 3] =
    [crate::diag::Code::NotStable, crate::diag::Code::NotFacingUp, crate::diag::Code::NoTaskGrasp];

/// Whether `d` is one of [`ORDER_ERRORS`] in the program's own steps (the same codes in the
/// world file, a part put down on a plane it cannot rest on, are no matter of order).
pub fn is_order_error(asm: &Assembly, d: &crate::diag::Diagnostic) -> bool {
    let program = asm.steps.first().map(|s| s.span.file);
    ORDER_ERRORS.contains(&d.code) && d.span.is_some_and(|s| Some(s.file) == program)
}

/// The order `check` proposes when the program's own breaks only [`ORDER_ERRORS`]: the search's
/// best under [`TimeModel::default`], as program lines; `None` when the errors are of another
/// kind, the program has no product, or no order passes the rules.
pub fn proposed_order(asm: &Assembly, diagnostics: &[crate::diag::Diagnostic]) -> Option<Vec<String>> {
    let errors: Vec<_> = diagnostics.iter().filter(|d| d.is_error()).collect();
    if errors.is_empty() || !errors.iter().all(|d| is_order_error(asm, d)) {
        return None;
    }
    let product = Product::of(asm).ok()?;
    let options = SearchOptions { sequences: 1, max_expansions: 20_000 };
    let found = search(asm, &product, &TimeModel::default(), options);
    found.sequences.first().map(|s| text::step_lines(asm, &product, s))
}

/// The program's own order of its `P.R` and `P.I` steps, as the search writes sequences.
pub fn own_order(asm: &Assembly) -> Vec<SeqStep> {
    let holds = crate::assembly::product::node_parts(asm);
    let mut steps = Vec::new();
    let mut mates = 0;
    for step in &asm.steps {
        match &step.op {
            crate::assembly::StepOp::Reconfigure { node, plane, .. } => steps.push(SeqStep::Reconfigure {
                parts: holds[node.node.0.index()],
                owner: asm.owner(node.node),
                plane: plane.plane,
            }),
            crate::assembly::StepOp::Insert { .. } => {
                steps.push(SeqStep::Insert { mate: mates });
                mates += 1;
            }
            _ => {}
        }
    }
    steps
}

/// What the search estimates a step to take, from the robot's motion limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeModel {
    /// The arm's share of any pick-and-place: [`ARM_MOTIONS`] rest-to-rest motions of the
    /// slowest arm joint over [`ARM_SWEEP_RAD`] each.
    pub manipulation_s: f64,
    /// The base's top speed and acceleration, for the travel between where it picks and
    /// where it places.
    pub base_m_s: f64,
    pub base_m_s2: f64,
}

/// Arm motions of one pick-and-place: to the grasp, away lifting, to the place, away.
pub const ARM_MOTIONS: f64 = 4.0;
/// How far a revolute arm joint turns in one of those motions, in the estimate.
pub const ARM_SWEEP_RAD: f64 = 1.0;

/// The least time a motion over `distance` takes from rest to rest at top speed `v` and
/// acceleration `a` (a trapezoidal profile, triangular when too short to reach `v`).
pub fn rest_to_rest_s(distance: f64, v: f64, a: f64) -> f64 {
    if distance <= 0.0 || !(v > 0.0 && a > 0.0) || !v.is_finite() {
        return 0.0;
    }
    if !a.is_finite() {
        return distance / v;
    }
    if distance >= v * v / a { distance / v + v / a } else { 2.0 * (distance / a).sqrt() }
}

impl Default for TimeModel {
    /// Without a robot: the base limits of [`crate::robot::BaseLimits::default`] and a second
    /// for each arm motion, so that the step count and the travel decide.
    fn default() -> Self {
        let base = crate::robot::BaseLimits::default();
        TimeModel { manipulation_s: ARM_MOTIONS, base_m_s: base.v_m_s, base_m_s2: base.a_m_s2 }
    }
}

impl TimeModel {
    pub fn of(robot: &Robot) -> TimeModel {
        let chain = &robot.chain;
        let slowest = (3..chain.dof())
            .filter(|&i| chain.arm.joints[i - 3].kind != JointKind::Prismatic)
            .map(|i| {
                let l = chain.limits(i);
                let sweep =
                    if (l.upper - l.lower).is_finite() { ARM_SWEEP_RAD.min(l.upper - l.lower) } else { ARM_SWEEP_RAD };
                rest_to_rest_s(sweep, l.velocity, l.acceleration)
            })
            .fold(0.0, f64::max);
        TimeModel { manipulation_s: ARM_MOTIONS * slowest, base_m_s: robot.base.v_m_s, base_m_s2: robot.base.a_m_s2 }
    }

    /// A step that drives `to_pick` to its node and carries it `carried` (metres).
    fn step_s(&self, to_pick: f64, carried: f64) -> f64 {
        self.manipulation_s
            + rest_to_rest_s(to_pick, self.base_m_s, self.base_m_s2)
            + rest_to_rest_s(carried, self.base_m_s, self.base_m_s2)
    }
}

/// One step of a sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SeqStep {
    /// `P.R`: the node holding `parts`, whose frame is `owner`'s, onto `plane` of `owner`.
    Reconfigure { parts: PartSet, owner: PartId, plane: PlaneId },
    /// `P.I` of the product's mate `mate` (an index into [`Product::mates`]).
    Insert { mate: usize },
}

/// A complete sequence and what the search estimates it takes.
#[derive(Clone, Debug, PartialEq)]
pub struct Sequence {
    pub steps: Vec<SeqStep>,
    pub estimate_s: f64,
}

impl Sequence {
    pub fn inserts(&self) -> usize {
        self.steps.iter().filter(|s| matches!(s, SeqStep::Insert { .. })).count()
    }
}

/// How far the search goes.
#[derive(Clone, Copy, Debug)]
pub struct SearchOptions {
    /// Sequences wanted.
    pub sequences: usize,
    /// Partial assemblies expanded at most, before it stops with what it found.
    pub max_expansions: usize,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions { sequences: 8, max_expansions: 200_000 }
    }
}

/// Why a mate could not be made in some partial assembly the search reached.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Blocked {
    /// Its base feature did not face up while the base node (frame of `owner`) rested on
    /// `rest`.
    NotFacingUp { owner: PartId, rest: PlaneId },
    /// No grasp of the inserted node (frame of `owner`), resting on `rest`, kept its task
    /// planes free.
    NoGrasp { owner: PartId, rest: PlaneId },
}

/// What the search found.
#[derive(Clone, Debug)]
pub struct Found {
    /// Cheapest first (under [`TimeModel`]).
    pub sequences: Vec<Sequence>,
    pub expansions: usize,
    /// Whether it stopped at [`SearchOptions::max_expansions`].
    pub cut_short: bool,
    /// Per mate: every reason it was refused somewhere, and whether any partial assembly made it.
    pub blocked: Vec<(bool, Vec<Blocked>)>,
}

/// A node of a partial assembly: the parts it holds, its frame-owning part, the plane of that
/// part it rests on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct Node {
    parts: PartSet,
    owner: PartId,
    rest: PlaneId,
}

/// A partial assembly: the nodes on the table (sorted), the mates made, the node the robot
/// last put down (where it stands), and the node the last step turned over.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct State {
    nodes: Vec<Node>,
    made: u64,
    at: Option<PartSet>,
    turned: Option<PartSet>,
}

/// A reached partial assembly and the step that reached it.
struct Reached {
    state: State,
    parent: Option<usize>,
    step: Option<SeqStep>,
    cost_s: f64,
}

/// An entry of the open list, cheapest first, then first made.
struct Open {
    f: f64,
    id: usize,
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    // BinaryHeap pops the greatest: the smallest f, then the smallest id.
    fn cmp(&self, other: &Self) -> Ordering {
        other.f.total_cmp(&self.f).then(other.id.cmp(&self.id))
    }
}

/// The rules a step must pass, over a product and its parts' types.
struct Rules<'a> {
    asm: &'a Assembly,
    product: &'a Product,
    /// Rule 7's answers so far, which depend on a node's owner and rest only (and the mate,
    /// or the plane turned onto), where the search asks the same question of many states.
    inserts: RefCell<HashMap<(usize, PartId, PlaneId), bool>>,
    turns: RefCell<HashMap<(PartId, PlaneId, PlaneId), bool>>,
}

impl<'a> Rules<'a> {
    fn new(asm: &'a Assembly, product: &'a Product) -> Self {
        Rules { asm, product, inserts: RefCell::default(), turns: RefCell::default() }
    }

    fn ty(&self, part: PartId) -> &'a PartType {
        self.asm.part_type(part).expect("a checked program's parts have types")
    }

    /// A direction of `part`'s frame in the frame of `owner` (both in the product).
    fn in_owner(&self, owner: PartId, part: PartId, d: &Dir3) -> Dir3 {
        self.asm.owner_from_part(owner, part).rotation * d
    }

    /// Rule 6: the base feature of `mate` faces up in node `base`.
    fn faces_up(&self, mate: usize, base: &Node) -> bool {
        let f = &self.product.mates[mate].base;
        let normal = self.in_owner(base.owner, f.part, &self.ty(f.part).feature(f.feature).normal);
        tilt_deg(&self.ty(base.owner).plane(base.rest).normal, &normal) <= UPWARD_TOLERANCE_DEG
    }

    /// Rule 7 for the `P.I` of `mate` picking node `inserted`.
    fn insert_grasp(&self, mate: usize, inserted: &Node) -> bool {
        let key = (mate, inserted.owner, inserted.rest);
        if let Some(&known) = self.inserts.borrow().get(&key) {
            return known;
        }
        let answer = self.insert_grasp_anew(mate, inserted);
        self.inserts.borrow_mut().insert(key, answer);
        answer
    }

    fn insert_grasp_anew(&self, mate: usize, inserted: &Node) -> bool {
        let m = &self.product.mates[mate];
        let ty = self.ty(inserted.owner);
        let mut planes = Vec::new();
        push_plane(&mut planes, ty.plane(inserted.rest).normal, String::new(), PlaneRole::RestsOnNow);
        let face = self.in_owner(
            inserted.owner,
            m.inserted.part,
            &self.ty(m.inserted.part).feature(m.inserted.feature).normal,
        );
        push_plane(&mut planes, face, String::new(), PlaneRole::MatingFace);
        for k in &m.keep {
            let normal = self.in_owner(inserted.owner, k.part, &self.ty(k.part).plane(k.plane).normal);
            push_plane(&mut planes, normal, String::new(), PlaneRole::Keep);
        }
        self.graspable(ty, &planes)
    }

    /// Rule 7 for a `P.R` of `node` onto `plane`.
    fn reconfigure_grasp(&self, node: &Node, plane: PlaneId) -> bool {
        let key = (node.owner, node.rest, plane);
        if let Some(&known) = self.turns.borrow().get(&key) {
            return known;
        }
        let ty = self.ty(node.owner);
        let mut planes = Vec::new();
        push_plane(&mut planes, ty.plane(node.rest).normal, String::new(), PlaneRole::RestsOnNow);
        push_plane(&mut planes, ty.plane(plane).normal, String::new(), PlaneRole::WillRestOn);
        let answer = self.graspable(ty, &planes);
        self.turns.borrow_mut().insert(key, answer);
        answer
    }

    fn graspable(&self, ty: &PartType, planes: &[TaskPlane]) -> bool {
        let normals: Vec<Dir3> = planes.iter().map(|p| p.normal).collect();
        let threshold = task::threshold(normals.len(), TaskWeights::default());
        task::best(&ty.grasps, &normals, TaskWeights::default()).is_some_and(|(_, s)| s.p > threshold)
    }

    /// Whether `mate` can be made now, or why not.
    fn insert(&self, mate: usize, inserted: &Node, base: &Node) -> Result<(), Blocked> {
        if !self.faces_up(mate, base) {
            return Err(Blocked::NotFacingUp { owner: base.owner, rest: base.rest });
        }
        if !self.insert_grasp(mate, inserted) {
            return Err(Blocked::NoGrasp { owner: inserted.owner, rest: inserted.rest });
        }
        Ok(())
    }
}

/// The stable planes of part `owner` on which a node with `owner`'s frame turns the base
/// feature of `mate` up (rule 6), whatever else it holds.
pub fn turning_up(asm: &Assembly, product: &Product, mate: usize, owner: PartId) -> Vec<PlaneId> {
    let rules = Rules::new(asm, product);
    let parts = PartSet::one(owner);
    let ty = rules.ty(owner);
    ty.stable.iter().copied().filter(|&rest| rules.faces_up(mate, &Node { parts, owner, rest })).collect()
}

/// The node of `state` that holds `part`.
fn holding(state: &State, part: PartId) -> usize {
    state.nodes.iter().position(|n| n.parts.contains(part)).expect("every part is in some node")
}

/// The best sequences that build `product` (of the checked program `asm`), cheapest first
/// under `time`.
pub fn search(asm: &Assembly, product: &Product, time: &TimeModel, options: SearchOptions) -> Found {
    let rules = Rules::new(asm, product);
    let all_made = if product.mates.len() == 64 { u64::MAX } else { (1u64 << product.mates.len()) - 1 };
    let xy = |node: &Node| product.initial_xy[node.owner.0 as usize];
    let distance = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    let least_insert_s = time.manipulation_s;
    let h = |made: u64| (product.mates.len() - made.count_ones() as usize) as f64 * least_insert_s;

    let mut nodes: Vec<Node> = (0..asm.parts.len())
        .map(|i| Node { parts: PartSet::one(PartId(i as u32)), owner: PartId(i as u32), rest: product.initial_rest[i] })
        .collect();
    nodes.sort();
    let start = State { nodes, made: 0, at: None, turned: None };
    let mut reached = vec![Reached { state: start, parent: None, step: None, cost_s: 0.0 }];
    let mut open = BinaryHeap::from([Open { f: h(0), id: 0 }]);
    let mut expanded: HashMap<State, usize> = HashMap::new();
    let mut blocked: Vec<(bool, Vec<Blocked>)> = vec![(false, Vec::new()); product.mates.len()];
    let mut sequences = Vec::new();
    let mut expansions = 0;
    let mut cut_short = false;

    while let Some(Open { id, .. }) = open.pop() {
        if sequences.len() >= options.sequences {
            break;
        }
        if expansions >= options.max_expansions {
            cut_short = true;
            break;
        }
        let state = reached[id].state.clone();
        if state.made == all_made {
            sequences.push(Sequence { steps: path(&reached, id), estimate_s: reached[id].cost_s });
            continue;
        }
        let times = expanded.entry(state.clone()).or_insert(0);
        if *times >= options.sequences {
            continue;
        }
        *times += 1;
        expansions += 1;
        let robot_at = state.at.and_then(|p| state.nodes.iter().find(|n| n.parts == p)).map(xy);
        let to = |node: &Node| robot_at.map_or(0.0, |at| distance(at, xy(node)));
        let mut next: Vec<(State, SeqStep, f64)> = Vec::new();

        for (mate, m) in product.mates.iter().enumerate() {
            if state.made & (1 << mate) != 0 {
                continue;
            }
            let (i, b) = (holding(&state, m.inserted.part), holding(&state, m.base.part));
            if i == b {
                continue;
            }
            let (inserted, base) = (state.nodes[i], state.nodes[b]);
            match rules.insert(mate, &inserted, &base) {
                Ok(()) => {
                    blocked[mate].0 = true;
                    let joined = Node { parts: inserted.parts.union(base.parts), owner: base.owner, rest: base.rest };
                    let mut nodes: Vec<Node> =
                        state.nodes.iter().copied().filter(|n| *n != inserted && *n != base).collect();
                    nodes.push(joined);
                    nodes.sort();
                    let cost = time.step_s(to(&inserted), distance(xy(&inserted), xy(&base)));
                    let after = State { nodes, made: state.made | (1 << mate), at: Some(joined.parts), turned: None };
                    next.push((after, SeqStep::Insert { mate }, cost));
                }
                Err(why) => {
                    if !blocked[mate].1.contains(&why) {
                        blocked[mate].1.push(why);
                    }
                }
            }
        }

        for (k, node) in state.nodes.iter().enumerate() {
            if state.turned == Some(node.parts) {
                continue;
            }
            let ty = rules.ty(node.owner);
            for &plane in &ty.stable {
                if plane == node.rest || !rules.reconfigure_grasp(node, plane) {
                    continue;
                }
                let turned = Node { rest: plane, ..*node };
                if !enables(&rules, &state, k, &turned) {
                    continue;
                }
                let mut nodes = state.nodes.clone();
                nodes[k] = turned;
                let cost = time.step_s(to(node), 0.0);
                let after = State { nodes, made: state.made, at: Some(node.parts), turned: Some(node.parts) };
                next.push((after, SeqStep::Reconfigure { parts: node.parts, owner: node.owner, plane }, cost));
            }
        }

        for (after, step, cost) in next {
            let g = reached[id].cost_s + cost;
            let f = g + h(after.made);
            reached.push(Reached { state: after, parent: Some(id), step: Some(step), cost_s: g });
            open.push(Open { f, id: reached.len() - 1 });
        }
    }
    Found { sequences, expansions, cut_short, blocked }
}

/// Whether turning node `k` of `state` into `turned` makes a pending mate of it possible that
/// was not.
fn enables(rules: &Rules, state: &State, k: usize, turned: &Node) -> bool {
    let before = state.nodes[k];
    rules.product.mates.iter().enumerate().any(|(mate, m)| {
        if state.made & (1 << mate) != 0 {
            return false;
        }
        let (i, b) = (holding(state, m.inserted.part), holding(state, m.base.part));
        if i == b || (i != k && b != k) {
            return false;
        }
        let pick = |n: usize, now: &Node| if n == k { *now } else { state.nodes[n] };
        rules.insert(mate, &pick(i, &before), &pick(b, &before)).is_err()
            && rules.insert(mate, &pick(i, turned), &pick(b, turned)).is_ok()
    })
}

/// The steps from the start to reached assembly `id`.
fn path(reached: &[Reached], mut id: usize) -> Vec<SeqStep> {
    let mut steps = Vec::new();
    while let (Some(step), Some(parent)) = (reached[id].step, reached[id].parent) {
        steps.push(step);
        id = parent;
    }
    steps.reverse();
    steps
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rest_to_rest_motion_is_triangular_when_short_and_trapezoidal_when_long() {
        // v = 0.5 m/s, a = 0.5 m/s^2: top speed needs v^2 / a = 0.5 m.
        assert!((rest_to_rest_s(0.125, 0.5, 0.5) - 1.0).abs() < 1e-12);
        assert!((rest_to_rest_s(0.5, 0.5, 0.5) - 2.0).abs() < 1e-12);
        assert!((rest_to_rest_s(2.0, 0.5, 0.5) - 5.0).abs() < 1e-12);
        assert_eq!(rest_to_rest_s(0.0, 0.5, 0.5), 0.0);
        assert!((rest_to_rest_s(1.0, 2.0, f64::INFINITY) - 0.5).abs() < 1e-12);
    }
}
