//! The rules that need geometry, checked by walking the steps in program order while
//! tracking the plane every node rests on (LANGUAGE.md rules 5, 6 and 7, and the world file
//! against the program).

use super::tasks::{PlaneRole, TaskPlane, push_keeps, push_plane};
use super::*;
use crate::diag::{Code, Diagnostic, did_you_mean};
use crate::geom::shape::Shape;
use crate::geom::{Iso3, angle_between, resting_rotation, up};
use crate::grasp::task::{self, TaskWeights};
use crate::parts::world::resting_pose;
use crate::parts::{PartPlacement, World};
use std::collections::{HashMap, HashSet};

/// How far from straight up a base feature may point for an insert from above.
pub const UPWARD_TOLERANCE_DEG: f64 = 10.0;

/// How far from straight up, in degrees, a direction `normal` of a node's frame points while
/// the node rests on its plane of outward normal `rest` (rule 6 wants at most
/// [`UPWARD_TOLERANCE_DEG`]).
pub fn tilt_deg(rest: &crate::geom::Dir3, normal: &crate::geom::Dir3) -> f64 {
    angle_between(&(resting_rotation(rest) * normal), &up()).to_degrees()
}

/// How deep two things in the world file may interpenetrate before they overlap: parts laid
/// side by side by hand touch, or miss by a rounding of their positions.
pub const OVERLAP_TOLERANCE_M: f64 = 1e-3;

pub fn check(asm: &Assembly) -> Vec<Diagnostic> {
    let mut c = Checker { asm, rest: vec![None; asm.tree.node_count()], diagnostics: Vec::new() };
    c.world();
    for step in &asm.steps {
        match &step.op {
            StepOp::Reconfigure { node, plane, keep } => c.reconfigure(*node, plane, keep),
            StepOp::Insert { inserted, inserted_feature, base, base_feature, result, keep } => {
                c.insert(*inserted, inserted_feature, *base, base_feature, *result, keep)
            }
            StepOp::Unresolved { picked: Some(node) } => c.rest[node.0.index()] = None,
            StepOp::PickUnknown { .. } | StepOp::PickTracked { .. } | StepOp::Unresolved { picked: None } => {}
        }
    }
    c.diagnostics
}

/// Adds a plane of the node `node` (one of its frame-owning part's) to the task planes.
fn push_plane_of(planes: &mut Vec<TaskPlane>, ty: &PartType, node: &str, plane: PlaneId, role: PlaneRole) {
    let p = ty.plane(plane);
    push_plane(planes, p.normal, format!("{node}.{}", p.name), role);
}

struct Checker<'a> {
    asm: &'a Assembly,
    /// The plane (of the node's frame-owning part) each node rests on; `None` when unknown
    /// because an earlier mistake was reported.
    rest: Vec<Option<PlaneId>>,
    diagnostics: Vec<Diagnostic>,
}

impl<'a> Checker<'a> {
    fn owner_type(&self, node: NodeId) -> Option<&'a PartType> {
        self.asm.part_type(self.asm.owner(node))
    }

    /// A part or an object (`what`) placed at `xy` must stand on the table top; the error is at
    /// `span`.
    fn on_table(&mut self, table: &crate::parts::Table, what: &str, name: &str, xy: [f64; 2], span: Span) {
        if table.covers(xy) {
            return;
        }
        let [x, y] = xy;
        self.diagnostics.push(
            Diagnostic::new(Code::InvalidValue, span, format!("{what} `{name}` at [{x}, {y}] is not on the table"))
                .help(format!(
                    "the table top spans x {:.3}..{:.3} and y {:.3}..{:.3}",
                    table.center_xy_m[0] - 0.5 * table.size_m.x,
                    table.center_xy_m[0] + 0.5 * table.size_m.x,
                    table.center_xy_m[1] - 0.5 * table.size_m.y,
                    table.center_xy_m[1] + 0.5 * table.size_m.y
                )),
        );
    }

    /// Rules 4 and 5 for the world file: every part and object has an entry, resting on a
    /// stable plane of its type, on the table.
    fn world(&mut self) {
        let asm = self.asm;
        let Some(world) = &asm.world else { return };
        let world_name = asm.world_name.as_deref().unwrap_or("the world file");
        let placements: HashMap<&str, &PartPlacement> = world.parts.iter().map(|p| (p.name.as_str(), p)).collect();
        for part in &asm.parts {
            let Some(placement) = placements.get(part.name.as_str()) else {
                if world.rejected.contains(&part.name) {
                    continue;
                }
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::ProgramStructure,
                        part.decl_span,
                        format!("part `{}` has no entry under `parts:` in {world_name}", part.name),
                    )
                    .help(format!("add `{}: {{ rest: PLANE, at: [x, y] }}` under `parts:`", part.name)),
                );
                continue;
            };
            self.on_table(&world.table, "part", &part.name, placement.pose.xy_m, placement.at_span);
            let Some(ty) = part.type_id.map(|t| &asm.types[t.0 as usize]) else {
                continue;
            };
            match ty.plane_id(&placement.rest) {
                None => {
                    let help = did_you_mean(&placement.rest, ty.planes.iter().map(|p| p.name.as_str()))
                        .unwrap_or_else(|| stable_list(ty, &part.name));
                    self.diagnostics.push(
                        Diagnostic::new(
                            Code::UnknownName,
                            placement.rest_span,
                            format!(
                                "`{}` rests on `{}`, which is not a plane of `{}`",
                                part.name, placement.rest, part.type_name
                            ),
                        )
                        .help(help),
                    );
                }
                Some(plane) if !ty.is_stable(plane) => {
                    self.diagnostics.push(
                        Diagnostic::new(
                            Code::NotStable,
                            placement.rest_span,
                            format!(
                                "`{}` cannot rest on `{}`: it is not a stable plane of `{}`",
                                part.name, placement.rest, part.type_name
                            ),
                        )
                        .help(stable_list(ty, &part.name)),
                    );
                }
                Some(plane) => self.rest[part.leaf.0.index()] = Some(plane),
            }
        }
        self.overlaps(world, world_name, &placements);
        for truth in &world.objects {
            self.on_table(&world.table, "object", &truth.name, truth.pose.xy_m, truth.name_span);
        }
        let truths: HashSet<&str> = world.objects.iter().map(|o| o.name.as_str()).collect();
        for object in &asm.objects {
            if !truths.contains(object.name.as_str()) && !world.rejected.contains(&object.name) {
                self.diagnostics.push(
                    Diagnostic::new(Code::ProgramStructure, object.decl_span, format!("object `{}` has no entry under `objects:` in {world_name}", object.name))
                        .help(format!("the simulator needs its true shape: add `{}: {{ shape: {{ mesh: FILE }}, at: [x, y] }}` under `objects:`", object.name)),
                );
            }
        }
        let declared: HashSet<&str> = asm.parts.iter().map(|p| p.name.as_str()).collect();
        for placement in &world.parts {
            if !declared.contains(placement.name.as_str()) {
                let help = did_you_mean(&placement.name, asm.parts.iter().map(|p| p.name.as_str()))
                    .unwrap_or_else(|| "remove the entry or declare the part in the program".into());
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::UnusedWorldEntry,
                        placement.name_span,
                        format!("the world places `{}`, which the program does not declare", placement.name),
                    )
                    .help(help),
                );
            }
        }
        let objects: HashSet<&str> = asm.objects.iter().map(|o| o.name.as_str()).collect();
        for truth in &world.objects {
            if !objects.contains(truth.name.as_str()) {
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::UnusedWorldEntry,
                        truth.name_span,
                        format!("the world places object `{}`, which the program does not declare", truth.name),
                    )
                    .help("remove the entry or declare it with `object NAME : unknown`"),
                );
            }
        }
    }

    /// Nothing in the world file may start inside anything else: every pair of parts, and
    /// parts and objects against objects and obstacles, as they rest at the start. Parts whose
    /// resting pose is unknown or off the table (already reported) take no part. An object
    /// stands upright, its frame's z axis up and its lowest point on the table, as
    /// `object NAME : cylinder` reads. Obstacles against each other are the scene's business.
    /// Of two parts, the one written later in the world file is reported: it was put down
    /// where the other already lay.
    fn overlaps(&mut self, world: &World, world_name: &str, placements: &HashMap<&str, &PartPlacement>) {
        let asm = self.asm;
        let mut solids: Vec<(Iso3, &Shape)> = Vec::new();
        let mut who: Vec<Placed> = Vec::new();
        for part in &asm.parts {
            let (Some(placement), Some(plane), Some(ty)) = (
                placements.get(part.name.as_str()),
                self.rest[part.leaf.0.index()],
                part.type_id.map(|t| &asm.types[t.0 as usize]),
            ) else {
                continue;
            };
            if world.table.covers(placement.pose.xy_m) {
                let world_from_part = resting_pose(&ty.shape, &ty.plane(plane).normal, &placement.pose, &world.table);
                solids.push((world_from_part, &ty.shape));
                who.push(Placed::Part(placement));
            }
        }
        let declared: HashSet<&str> = asm.objects.iter().map(|o| o.name.as_str()).collect();
        for truth in world.objects.iter().filter(|o| declared.contains(o.name.as_str())) {
            solids.push((resting_pose(&truth.shape, &-up(), &truth.pose, &world.table), &truth.shape));
            who.push(Placed::Object(truth));
        }
        for (i, obstacle) in world.obstacles.iter().enumerate() {
            solids.push((obstacle.world_from_obstacle, &obstacle.shape));
            who.push(Placed::Obstacle(i + 1, obstacle));
        }
        for overlap in crate::planning::overlapping_pairs(&solids, OVERLAP_TOLERANCE_M) {
            let (a, b) = match (&who[overlap.a], &who[overlap.b]) {
                (Placed::Part(p), Placed::Part(q)) if p.at_span.start < q.at_span.start => {
                    (&who[overlap.b], &who[overlap.a])
                }
                pair => pair,
            };
            let Some(span) = a.span() else { continue };
            let depth = match overlap.depth_m {
                Some(d) => format!("they interpenetrate by {:.1} mm", d * 1e3),
                None => "they intersect, by a depth skillasm cannot measure".to_string(),
            };
            let fix = match b {
                Placed::Obstacle(..) => format!("change `at:` of {} so that it stands clear of {}", a.name(), b.name()),
                _ => format!("change `at:` of {} or {} so that they stand apart", a.name(), b.name()),
            };
            let d = Diagnostic::new(
                Code::InvalidValue,
                span,
                format!("{} {} overlaps {} in {world_name}", a.kind(), a.name(), b.qualified()),
            )
            .help(format!("{depth}; {fix}"));
            // Obstacles keep no place in the world file, so theirs is said in words.
            self.diagnostics.push(match b.span() {
                Some(other) => d.label(other, b.at()),
                None => d.note(b.at()),
            });
        }
    }

    /// Rule 5 (stable planes), the W0001 warning and rule 7 for a `P.R`.
    fn reconfigure(&mut self, node: NodeRef, plane: &PlaneRef, keep: &[PlaneRef]) {
        let Some(ty) = self.owner_type(node.node) else {
            return;
        };
        let name = self.asm.node_name(node.node).to_string();
        let current = self.rest[node.node.0.index()];
        if !ty.is_stable(plane.plane) {
            self.diagnostics.push(
                Diagnostic::new(
                    Code::NotStable,
                    plane.span,
                    format!("`{name}` cannot rest on `{}`: it is not a stable plane", ty.plane(plane.plane).name),
                )
                .help(stable_list(ty, &name)),
            );
            self.rest[node.node.0.index()] = None;
            return;
        }
        if current == Some(plane.plane) {
            self.diagnostics.push(
                Diagnostic::new(
                    Code::AlreadyResting,
                    plane.span,
                    format!(
                        "`{name}` already rests on `{}`; this step picks it up and puts it back the same way",
                        ty.plane(plane.plane).name
                    ),
                )
                .help("remove the step, or rest it on another stable plane"),
            );
        }
        let mut planes = Vec::new();
        if let Some(current) = current {
            push_plane_of(&mut planes, ty, &name, current, PlaneRole::RestsOnNow);
        }
        push_plane_of(&mut planes, ty, &name, plane.plane, PlaneRole::WillRestOn);
        self.add_keep(node.node, keep, &mut planes);
        if current.is_some() {
            self.grasp_rule(node, &planes);
        }
        self.rest[node.node.0.index()] = Some(plane.plane);
    }

    /// Rule 6 (the base feature faces up) and rule 7 for a `P.I`.
    fn insert(
        &mut self,
        inserted: NodeRef,
        inserted_feature: &FeatureRef,
        base: NodeRef,
        base_feature: &FeatureRef,
        result: NodeId,
        keep: &[PlaneRef],
    ) {
        let base_rest = self.rest[base.node.0.index()];
        if let (Some(rest), Some(ty), Some((normal, _))) =
            (base_rest, self.owner_type(base.node), self.asm.feature_in(base.node, base_feature))
        {
            let tilt = tilt_deg(&ty.plane(rest).normal, &normal);
            if tilt > UPWARD_TOLERANCE_DEG {
                let base_name = self.asm.node_name(base.node).to_string();
                let facing = if tilt < 60.0 {
                    format!("tilts {tilt:.0} degrees from vertical")
                } else if tilt <= 120.0 {
                    "faces sideways".to_string()
                } else {
                    "faces down".to_string()
                };
                let best = ty
                    .stable
                    .iter()
                    .map(|&s| (s, tilt_deg(&ty.plane(s).normal, &normal)))
                    .filter(|(_, a)| *a <= UPWARD_TOLERANCE_DEG)
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                let help = match best {
                    Some((s, _)) => format!("insert `P.R {base_name} rest {}` before this step", ty.plane(s).name),
                    None => format!(
                        "no stable plane of `{base_name}` turns `{}` upward; mate another feature or add a stable plane",
                        base_feature.written
                    ),
                };
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::NotFacingUp,
                        base_feature.span,
                        format!(
                            "`{}` {facing} while `{base_name}` rests on `{}`; inserts come from above",
                            base_feature.written,
                            ty.plane(rest).name
                        ),
                    )
                    .help(help),
                );
            }
        }

        let inserted_rest = self.rest[inserted.node.0.index()];
        if let (Some(rest), Some(ty), Some((normal, _))) =
            (inserted_rest, self.owner_type(inserted.node), self.asm.feature_in(inserted.node, inserted_feature))
        {
            let name = self.asm.node_name(inserted.node).to_string();
            let mut planes = Vec::new();
            push_plane_of(&mut planes, ty, &name, rest, PlaneRole::RestsOnNow);
            push_plane(&mut planes, normal, inserted_feature.written.clone(), PlaneRole::MatingFace);
            self.add_keep(inserted.node, keep, &mut planes);
            self.grasp_rule(inserted, &planes);
        }
        self.rest[result.0.index()] = base_rest;
    }

    /// Adds the `keep` planes to a step's task planes. T is a set of normals (eq. 3.6), so a
    /// keep plane facing the same way as one already there adds nothing: W0002.
    fn add_keep(&mut self, node: NodeId, keep: &[PlaneRef], planes: &mut Vec<TaskPlane>) {
        for (k, existing) in push_keeps(self.asm, node, keep, planes) {
            let message = if existing.name != k.written {
                format!("`keep {}` faces the same way as `{}`, which is already a task plane", k.written, existing.name)
            } else if existing.role == PlaneRole::Keep {
                format!("`keep {}` is listed twice", k.written)
            } else {
                format!("`keep {}` is already a task plane of this step: {}", k.written, existing.role.describe())
            };
            self.diagnostics.push(
                Diagnostic::new(Code::RedundantKeep, k.span, message)
                    .help("remove it from the `keep` list; it changes nothing"),
            );
        }
    }

    /// Rule 7: some grasp of the picked node must satisfy the task planes (eq. 3.7) above the
    /// threshold. A subproduct is grasped by its frame-owning part.
    fn grasp_rule(&mut self, picked: NodeRef, planes: &[TaskPlane]) {
        let Some(ty) = self.owner_type(picked.node) else {
            return;
        };
        let name = self.asm.node_name(picked.node).to_string();
        let owner_type = self.asm.part(self.asm.owner(picked.node)).type_name.clone();
        if ty.grasps.is_empty() {
            self.diagnostics.push(
                Diagnostic::new(Code::NoTaskGrasp, picked.span, format!("`{name}` has no grasps to pick it with"))
                    .help(format!(
                        "add `grasps:` to part type `{owner_type}` ({}), listed or as `{{ generate: {{ step: 15deg }} }}`",
                        ty.file
                    )),
            );
            return;
        }
        let normals: Vec<_> = planes.iter().map(|p| p.normal).collect();
        let (best_index, best) =
            task::best(&ty.grasps, &normals, TaskWeights::default()).expect("grasps are not empty");
        let threshold = task::threshold(normals.len(), TaskWeights::default());
        if best.p > threshold {
            return;
        }
        let mut d = Diagnostic::new(
            Code::NoTaskGrasp,
            picked.span,
            format!(
                "no grasp of `{name}` keeps its task planes free: the best, grasp {} of {}, has P(C=1|u,t) = {:.2}, not above {threshold:.2}",
                best_index + 1,
                ty.grasps.len(),
                best.p
            ),
        );
        let (closing, approach, ideal) = task::best_possible(&normals, TaskWeights::default());
        d = if ideal.p > threshold {
            d.help(format!(
                "add a grasp to `{owner_type}` ({}) that approaches along {} and closes along {} in its frame: it would score {:.2}",
                ty.file,
                show(&approach),
                show(&closing),
                ideal.p
            ))
        } else {
            d.help(format!(
                "no grasp at all keeps these {} planes free (the best possible scores {:.2}); drop a `keep` plane",
                planes.len(),
                ideal.p
            ))
        };
        for p in planes {
            d = d.note(format!("task plane `{}`: {}", p.name, p.role.describe()));
        }
        d = d.note(format!(
            "with {} task planes the threshold is {threshold:.2}: a grasp that blocks any one of them scores at most that",
            planes.len()
        ));
        self.diagnostics.push(d);
    }
}

/// Something placed by the world file, for the overlap messages.
enum Placed<'w> {
    Part(&'w PartPlacement),
    Object(&'w crate::parts::ObjectTruth),
    /// The n-th entry under `obstacles:`, from 1 (as the planning scene names it).
    Obstacle(usize, &'w crate::parts::Obstacle),
}

impl Placed<'_> {
    fn kind(&self) -> &'static str {
        match self {
            Placed::Part(_) => "part",
            Placed::Object(_) => "object",
            Placed::Obstacle(..) => "obstacle",
        }
    }

    fn name(&self) -> String {
        match self {
            Placed::Part(p) => format!("`{}`", p.name),
            Placed::Object(o) => format!("`{}`", o.name),
            Placed::Obstacle(n, _) => format!("obstacle {n}"),
        }
    }

    /// The name, with its kind unless it is a part: "`speaker`", "object `duck`".
    fn qualified(&self) -> String {
        match self {
            Placed::Part(_) | Placed::Obstacle(..) => self.name(),
            Placed::Object(_) => format!("object {}", self.name()),
        }
    }

    /// Where it is written in the world file: a part's `at:`, an object's name.
    fn span(&self) -> Option<Span> {
        match self {
            Placed::Part(p) => Some(p.at_span),
            Placed::Object(o) => Some(o.name_span),
            Placed::Obstacle(..) => None,
        }
    }

    /// Where it stands, as written, for a label or a note: the diagnostic points at the other one.
    fn at(&self) -> String {
        match self {
            Placed::Part(p) => format!("{} is at [{}, {}]", self.name(), p.pose.xy_m[0], p.pose.xy_m[1]),
            Placed::Object(o) => format!("{} is at [{}, {}]", self.qualified(), o.pose.xy_m[0], o.pose.xy_m[1]),
            Placed::Obstacle(n, o) => {
                let t = o.world_from_obstacle.translation.vector;
                format!("obstacle {n}, entry {n} under `obstacles:`, is at [{}, {}, {}]", t.x, t.y, t.z)
            }
        }
    }
}

/// A direction for a message, rounded to two decimals.
fn show(d: &crate::geom::Dir3) -> String {
    let c = |v: f64| {
        let r = (v * 100.0).round() / 100.0;
        if r == 0.0 { "0".to_string() } else { format!("{r}") }
    };
    format!("[{}, {}, {}]", c(d.x), c(d.y), c(d.z))
}

fn stable_list(ty: &PartType, name: &str) -> String {
    if ty.stable.is_empty() {
        return format!("`{name}` has no stable planes; list some under `stable:` in part type `{}`", ty.name);
    }
    let names: Vec<String> = ty.stable.iter().map(|s| format!("`{}`", ty.plane(*s).name)).collect();
    format!("`{name}` can rest on {}", names.join(", "))
}
