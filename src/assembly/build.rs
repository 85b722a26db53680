//! Name resolution and tree construction: syntax tree + loaded inputs -> [`Assembly`].
//!
//! Rules checked here (LANGUAGE.md "What `check` must reject"): 2 unknown names, 3 duplicate
//! and consumed names and features mated twice, 4 statements and labels, 8 roots and
//! leftovers, plus the kinds of names each statement takes. A step whose names do not resolve
//! makes a "poisoned" node: later references to it stay silent, so one mistake is reported
//! once.
//!
//! Every statement costs a constant number of hash lookups: names are keyed by the syntax
//! tree's own strings, and part poses live in a union-find ([`Frames`]).

use super::frames::Frames;
use super::*;
use crate::diag::{Code, Diagnostic, did_you_mean};
use crate::dsl::ast::{self, Ident, Item, ObjectKind, Ref};
use crate::geom::rotation_between;
use crate::geom::units::{Dimension, QuantityError, parse_quantity};
use crate::parts::{FeatureId, Inputs};
use std::collections::HashMap;

/// The highest `lift` a P.U or P.T step takes, in metres: a straight move of the tool up, which
/// no arm stretches much further.
pub const MAX_LIFT_M: f64 = 1.0;

/// What a name stands for at a point of the program.
#[derive(Clone, Copy, Debug)]
enum Binding {
    /// A node that exists on its own: a part not yet inserted, or a subproduct.
    Node(NodeId),
    /// A node joined into another by a step (whose result name says into what).
    Consumed(StepId),
    /// A node whose step had errors; references to it are not reported again.
    Poisoned,
    Object(ObjectId),
}

/// A name of the program: where it was introduced, what it stands for now, and the part
/// instance it names, if it is one (a part stays a part after its node is consumed).
#[derive(Clone, Copy, Debug)]
struct Name {
    declared_at: Span,
    binding: Binding,
    part: Option<PartId>,
}

/// A failed lookup: reported now, or already reported before.
enum Miss {
    Reported(Diagnostic),
    Silent,
}

type Resolved<T> = Result<T, Miss>;

pub fn build(program: &ast::Program, inputs: Inputs) -> (Assembly, Vec<Diagnostic>) {
    let parts = program.items.iter().filter(|i| matches!(i, Item::Part { .. })).count();
    let steps = program.steps().count();
    let mut b = Builder {
        inputs: &inputs,
        names: HashMap::with_capacity(parts + steps + 8),
        results: Vec::with_capacity(steps),
        parts: Vec::with_capacity(parts),
        objects: Vec::new(),
        objects_used: Vec::new(),
        tree: DiGraph::with_capacity(parts + steps, 2 * steps),
        node_owner: Vec::with_capacity(parts + steps),
        node_span: Vec::with_capacity(parts + steps),
        frames: Frames::with_capacity(parts),
        mated: HashMap::with_capacity(2 * steps),
        steps: Vec::with_capacity(steps),
        diagnostics: Vec::new(),
        poisoned: false,
    };
    b.declarations(program);
    for (index, step) in program.steps().enumerate() {
        b.step(StepId(index as u32), step);
    }
    b.unused_objects();
    let roots = b.roots();
    let (product_of, root_from_part) = b.frames.flatten();
    let Builder { parts, objects, tree, node_owner, steps, diagnostics, .. } = b;
    let assembly = Assembly {
        name: program.name.text.clone(),
        types: inputs.types,
        world: inputs.world,
        world_name: inputs.world_name,
        parts,
        objects,
        tree,
        steps,
        roots,
        root_from_part,
        product_of,
        node_owner,
    };
    (assembly, diagnostics)
}

struct Builder<'a, 'p> {
    inputs: &'a Inputs,
    /// Every name, keyed by the syntax tree's text.
    names: HashMap<&'p str, Name>,
    /// The `->` name of each step (empty for steps that make no node).
    results: Vec<&'p str>,
    parts: Vec<PartInstance>,
    objects: Vec<ObjectInstance>,
    objects_used: Vec<bool>,
    tree: DiGraph<TreeNode, Role>,
    node_owner: Vec<PartId>,
    /// Where each node was made: its `part` line or its `P.I` step.
    node_span: Vec<Span>,
    frames: Frames,
    /// The step that mated each feature, and where that step names it.
    mated: HashMap<(PartId, FeatureId), (StepId, Span)>,
    steps: Vec<Step>,
    diagnostics: Vec<Diagnostic>,
    poisoned: bool,
}

impl<'p> Builder<'_, 'p> {
    fn binding(&self, name: &str) -> Option<Binding> {
        self.names.get(name).map(|n| n.binding)
    }

    fn bind(&mut self, name: &'p str, binding: Binding) {
        if let Some(n) = self.names.get_mut(name) {
            n.binding = binding;
        }
    }

    /// Introduces a name, or reports that it is taken.
    fn declare(&mut self, name: &'p Ident, what: &str, binding: Binding, part: Option<PartId>) -> bool {
        if let Some(first) = self.names.get(name.text.as_str()) {
            self.diagnostics.push(
                Diagnostic::new(Code::NameConflict, name.span, format!("the name `{}` is already used", name.text))
                    .label(first.declared_at, format!("`{}` is first introduced here", name.text))
                    .help(format!("give this {what} a name of its own")),
            );
            return false;
        }
        self.names.insert(&name.text, Name { declared_at: name.span, binding, part });
        true
    }

    fn declarations(&mut self, program: &'p ast::Program) {
        let mut first_of: HashMap<&'static str, Span> = HashMap::new();
        for item in &program.items {
            let keyword = match item {
                Item::Library { .. } => "library",
                Item::World { .. } => "world",
                Item::Robot { .. } => "robot",
                _ => "",
            };
            if !keyword.is_empty() {
                if let Some(first) = first_of.get(keyword) {
                    self.diagnostics.push(
                        Diagnostic::new(Code::ProgramStructure, item.span(), format!("`{keyword}` is given twice"))
                            .label(*first, "first given here")
                            .help(format!("keep one `{keyword}` statement"))
                            .note("the first is the one used"),
                    );
                } else {
                    first_of.insert(keyword, item.span());
                }
            }
            match item {
                Item::Part { name, type_name, span } => {
                    let id = PartId(self.parts.len() as u32);
                    let leaf = NodeId(petgraph::graph::NodeIndex::new(self.tree.node_count()));
                    if !self.declare(name, "part", Binding::Node(leaf), Some(id)) {
                        continue;
                    }
                    self.frames.add_part();
                    self.tree.add_node(TreeNode::Part(id));
                    self.node_owner.push(id);
                    self.node_span.push(*span);
                    self.parts.push(PartInstance {
                        name: name.text.clone(),
                        type_name: type_name.text.clone(),
                        type_id: self.inputs.type_id(&type_name.text),
                        leaf,
                        decl_span: *span,
                    });
                }
                Item::Object { name, kind, span, .. } => {
                    let id = ObjectId(self.objects.len() as u32);
                    if !self.declare(name, "object", Binding::Object(id), None) {
                        continue;
                    }
                    self.objects.push(ObjectInstance { name: name.text.clone(), kind: *kind, decl_span: *span });
                    self.objects_used.push(false);
                }
                _ => {}
            }
        }
        for (keyword, example) in [("library", "library \"../parts/NAME\""), ("world", "world \"NAME.world.yaml\"")] {
            if !first_of.contains_key(keyword) {
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::ProgramStructure,
                        program.name.span,
                        format!("the assembly has no `{keyword}` statement"),
                    )
                    .help(format!("add `{example}` inside the assembly block")),
                );
            }
        }
    }

    fn step(&mut self, id: StepId, step: &'p ast::Step) {
        if let Some(label) = &step.label
            && label.digits.parse::<usize>().ok() != Some(id.number())
        {
            self.diagnostics.push(
                Diagnostic::new(
                    Code::ProgramStructure,
                    label.span,
                    format!("step label `{}.` is out of order: this is step {}", label.digits, id.number()),
                )
                .help(format!(
                    "write `{}.` or drop the label; labels count 1, 2, 3, ... in program order",
                    id.number()
                )),
            );
        }
        let result = match &step.op {
            ast::StepOp::Insert { result, .. } => result.text.as_str(),
            _ => "",
        };
        self.results.push(result);
        let unresolved = StepOp::Unresolved { picked: None };
        let op = match &step.op {
            ast::StepOp::Reconfigure { node, plane, keep } => self.reconfigure(node, plane, keep),
            ast::StepOp::Insert { inserted, base, result, keep } => {
                self.insert(id, step, inserted, base, result, keep).unwrap_or(unresolved)
            }
            ast::StepOp::PickUnknown { object, lift } => self.pick(object, lift.as_ref(), false).unwrap_or(unresolved),
            ast::StepOp::PickTracked { object, lift } => self.pick(object, lift.as_ref(), true).unwrap_or(unresolved),
        };
        self.steps.push(Step { id, keyword: step.op.keyword(), span: step.span, op });
    }

    fn report<T>(&mut self, result: Resolved<T>) -> Option<T> {
        match result {
            Ok(v) => Some(v),
            Err(Miss::Reported(d)) => {
                self.diagnostics.push(d);
                None
            }
            Err(Miss::Silent) => None,
        }
    }

    fn reconfigure(&mut self, node: &Ident, plane: &Ident, keep: &[Ref]) -> StepOp {
        let r = self.resolve_node(node);
        let Some(node_ref) = self.report(r) else {
            return StepOp::Unresolved { picked: self.likely_node(&node.text) };
        };
        let owner = self.node_owner[node_ref.node.0.index()];
        let r = self.resolve_name_in_part(owner, node, None, plane, Kind::Plane);
        let Some(Found::Plane(plane_id)) = self.report(r) else {
            return StepOp::Unresolved { picked: Some(node_ref.node) };
        };
        let plane_ref = PlaneRef {
            part: owner,
            plane: plane_id,
            written: format!("{}.{}", node.text, plane.text),
            span: plane.span,
        };
        let keep = self.keep(keep, node_ref.node);
        StepOp::Reconfigure { node: node_ref, plane: plane_ref, keep }
    }

    /// Names of the nodes that exist on their own, sorted (for suggestions).
    fn live_names(&self) -> Vec<&'p str> {
        let mut live: Vec<&'p str> =
            self.names.iter().filter(|(_, n)| matches!(n.binding, Binding::Node(_))).map(|(k, _)| *k).collect();
        live.sort_unstable();
        live
    }

    /// The live node a misspelt name most likely means.
    fn likely_node(&self, name: &str) -> Option<NodeId> {
        match self.binding(crate::diag::closest(name, self.live_names())?) {
            Some(Binding::Node(n)) => Some(n),
            _ => None,
        }
    }

    fn insert(
        &mut self,
        id: StepId,
        step: &ast::Step,
        inserted: &Ref,
        base: &Ref,
        result: &'p Ident,
        keep: &[Ref],
    ) -> Option<StepOp> {
        let r = self.resolve_feature(inserted);
        let a = self.report(r);
        let r = self.resolve_feature(base);
        let b = self.report(r);
        let node = NodeId(petgraph::graph::NodeIndex::new(self.tree.node_count()));
        let fresh = self.declare(result, "new node", Binding::Poisoned, None);
        let ((a_node, a_feature), (b_node, b_feature)) = match (a, b) {
            (Some(a), Some(b)) => (a, b),
            (a, b) => {
                self.poisoned = true;
                let inputs = [a.map(|x| x.0.node), b.map(|x| x.0.node)];
                self.consume(id, inputs.into_iter().flatten());
                return None;
            }
        };

        if a_node.node == b_node.node {
            self.diagnostics.push(
                Diagnostic::new(
                    Code::NameConflict,
                    base.node.span,
                    format!("`{}` cannot be inserted into itself", base.node.text),
                )
                .help("insert one node into another node"),
            );
            self.poisoned = true;
            self.consume(id, [a_node.node]);
            return None;
        }
        for feature in [&a_feature, &b_feature] {
            match self.mated.get(&(feature.part, feature.feature)) {
                Some(&(earlier, earlier_span)) => {
                    self.diagnostics.push(
                        Diagnostic::new(
                            Code::NameConflict,
                            feature.span,
                            format!("`{}` is already mated by step {}", feature.written, earlier.number()),
                        )
                        .label(earlier_span, "first mated here")
                        .help("a feature takes part in one mate only; use another feature"),
                    );
                }
                None => {
                    self.mated.insert((feature.part, feature.feature), (id, feature.span));
                }
            }
        }
        let keep = self.keep(keep, a_node.node);

        // The mate: the inserted feature's point onto the base feature's point, normals
        // opposite; the inserted node turns by the shortest arc that does it (LANGUAGE.md
        // leaves the roll about the mating axis open; docs/language.md records this choice).
        let a_owner = self.node_owner[a_node.node.0.index()];
        let b_owner = self.node_owner[b_node.node.0.index()];
        let (na, pa) = self.feature_pose(a_owner, &a_feature);
        let (nb, pb) = self.feature_pose(b_owner, &b_feature);
        let rotation = rotation_between(&na, &-nb);
        let translation = pb.coords - rotation * pa.coords;
        let base_from_inserted = Iso3::from_parts(translation.into(), rotation);
        self.frames.merge(b_owner, a_owner, base_from_inserted);

        let mate = Mate {
            operation: Operation::Insert,
            inserted: a_feature.clone(),
            base: b_feature.clone(),
            base_from_inserted,
        };
        self.tree.add_node(TreeNode::Subproduct { name: result.text.clone(), step: id, mate: Box::new(mate) });
        self.tree.add_edge(node.0, a_node.node.0, Role::Inserted);
        self.tree.add_edge(node.0, b_node.node.0, Role::Base);
        self.node_owner.push(b_owner);
        self.node_span.push(step.span);
        self.consume(id, [a_node.node, b_node.node]);
        if fresh {
            self.bind(&result.text, Binding::Node(node));
        }
        Some(StepOp::Insert {
            inserted: a_node,
            inserted_feature: a_feature,
            base: b_node,
            base_feature: b_feature,
            result: node,
            keep,
        })
    }

    /// Marks the input nodes of a step as consumed by it. A step that could not be built
    /// consumes them too (its result is then poisoned), so that later steps are checked
    /// against what the user meant.
    fn consume(&mut self, step: StepId, inputs: impl IntoIterator<Item = NodeId>) {
        for input in inputs {
            let name: &'p str = match &self.tree[input.0] {
                TreeNode::Part(p) => self.name_of_part(*p),
                TreeNode::Subproduct { step, .. } => self.results[step.0 as usize],
            };
            self.bind(name, Binding::Consumed(step));
        }
    }

    /// A part's name as a key of the name table (the table's own borrowed string).
    fn name_of_part(&self, part: PartId) -> &'p str {
        let name = self.parts[part.0 as usize].name.as_str();
        self.names.get_key_value(name).map(|(k, _)| *k).expect("parts are declared")
    }

    fn feature_pose(&mut self, owner: PartId, feature: &FeatureRef) -> (crate::geom::Dir3, crate::geom::Pt3) {
        let pose = self.frames.owner_from_part(owner, feature.part);
        let ty = self.parts[feature.part.0 as usize].type_id.expect("resolved features have types");
        let f = self.inputs.types[ty.0 as usize].feature(feature.feature);
        (pose.rotation * f.normal, pose * f.point)
    }

    fn node_name(&self, node: NodeId) -> &str {
        match &self.tree[node.0] {
            TreeNode::Part(p) => &self.parts[p.0 as usize].name,
            TreeNode::Subproduct { name, .. } => name,
        }
    }

    fn keep(&mut self, refs: &[Ref], picked: NodeId) -> Vec<PlaneRef> {
        let mut out = Vec::new();
        for r in refs {
            let resolved = self.resolve_plane_ref(r);
            let Some((node, plane)) = self.report(resolved) else {
                continue;
            };
            if node.node != picked {
                let picked_name = self.node_name(picked).to_string();
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::WrongKind,
                        r.node.span,
                        format!("`keep` names a plane of `{}`, which this step does not pick", r.node.text),
                    )
                    .help(format!(
                        "keep planes belong to the picked node `{picked_name}`; reach inner parts as `{picked_name}.PART.PLANE`"
                    )),
                );
                continue;
            }
            out.push(plane);
        }
        out
    }

    fn unused_objects(&mut self) {
        for (o, used) in self.objects.iter().zip(&self.objects_used) {
            if !used {
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::UnusedObject,
                        o.decl_span,
                        format!("object `{}` is declared but never picked", o.name),
                    )
                    .help(format!("pick it with `P.U {}` or `P.T {}`, or remove the declaration", o.name, o.name)),
                );
            }
        }
    }

    fn pick(&mut self, object: &Ident, lift: Option<&ast::Quantity>, tracked: bool) -> Option<StepOp> {
        let keyword = if tracked { "P.T" } else { "P.U" };
        let id = match self.binding(&object.text) {
            Some(Binding::Object(id)) => id,
            Some(Binding::Node(_) | Binding::Consumed(_) | Binding::Poisoned) => {
                self.diagnostics.push(
                    Diagnostic::new(Code::WrongKind, object.span, format!("`{}` is a part or node; {keyword} picks an `object`", object.text))
                        .help(format!(
                            "declare `object {} : unknown` for an object with no model, or use `P.R` to pick and place a part",
                            object.text
                        )),
                );
                return None;
            }
            None => {
                let help = did_you_mean(&object.text, self.objects.iter().map(|o| o.name.as_str()))
                    .unwrap_or_else(|| format!("declare it first: `object {} : unknown`", object.text));
                self.diagnostics.push(
                    Diagnostic::new(Code::UnknownName, object.span, format!("unknown object `{}`", object.text))
                        .help(help),
                );
                return None;
            }
        };
        self.objects_used[id.0 as usize] = true;
        let o = &self.objects[id.0 as usize];
        if tracked && o.kind != ObjectKind::Cylinder {
            self.diagnostics.push(
                Diagnostic::new(
                    Code::WrongKind,
                    object.span,
                    format!("P.T grasps cylinder-like objects, but `{}` is declared `{}`", o.name, o.kind.keyword()),
                )
                .help(format!("declare `object {} : cylinder`, or pick it with `P.U {}`", o.name, o.name)),
            );
            return None;
        }
        let lift_m = match lift {
            None => DEFAULT_LIFT_M,
            Some(q) => self.lift(q)?,
        };
        Some(if tracked {
            StepOp::PickTracked { object: id, lift_m }
        } else {
            StepOp::PickUnknown { object: id, lift_m }
        })
    }

    /// `lift LENGTH` of P.U and P.T: a positive length of at most [`MAX_LIFT_M`].
    fn lift(&mut self, q: &ast::Quantity) -> Option<f64> {
        let text = format!("{}{}", q.number, q.unit.as_deref().unwrap_or(""));
        match parse_quantity(&text, Dimension::Length) {
            Ok(v) if v > MAX_LIFT_M => {
                self.diagnostics.push(
                    Diagnostic::new(Code::WrongKind, q.span, format!("`lift {text}` is higher than a lift goes"))
                        .help(format!("a lift is a short straight move up, at most {MAX_LIFT_M} m; like `lift 10cm`")),
                );
                None
            }
            Ok(v) if v > 0.0 => Some(v),
            Ok(_) => {
                self.diagnostics.push(
                    Diagnostic::new(Code::WrongKind, q.span, format!("`lift {text}` is not a height above the table"))
                        .help("lift by a positive length, like `lift 10cm`"),
                );
                None
            }
            Err(e) => {
                let code = if e == QuantityError::NotFinite { Code::NotFinite } else { Code::BadUnit };
                self.diagnostics
                    .push(Diagnostic::new(code, q.span, format!("`lift {text}`: {e}")).help(e.help(Dimension::Length)));
                None
            }
        }
    }

    fn resolve_node(&self, name: &Ident) -> Resolved<NodeRef> {
        match self.binding(&name.text) {
            Some(Binding::Node(node)) => Ok(NodeRef { node, span: name.span }),
            Some(Binding::Poisoned) => Err(Miss::Silent),
            Some(Binding::Consumed(step)) => {
                let into = self.results[step.0 as usize];
                let d = Diagnostic::new(
                    Code::NameConflict,
                    name.span,
                    format!(
                        "`{}` no longer exists on its own: step {} made it part of `{into}`",
                        name.text,
                        step.number()
                    ),
                );
                // The step is built by the time a later one names the node it consumed.
                let d = match self.steps.get(step.0 as usize) {
                    Some(consumer) => d.label(consumer.span, format!("`{}` becomes part of `{into}` here", name.text)),
                    None => d,
                };
                let d = match self.current_name(into) {
                    Some(now) => d.help(format!("refer to the node it is in now, `{now}`")),
                    None => d.help("refer to the node it became part of"),
                };
                Err(Miss::Reported(d))
            }
            Some(Binding::Object(_)) => Err(Miss::Reported(
                Diagnostic::new(
                    Code::WrongKind,
                    name.span,
                    format!("`{}` is an object, and objects are not part of the assembly", name.text),
                )
                .help(format!("objects are picked with `P.U {}` or `P.T {}`", name.text, name.text)),
            )),
            None => {
                let help = did_you_mean(&name.text, self.live_names()).unwrap_or_else(|| {
                    format!("declare it with `part {} : TYPE`, or name a node made by an earlier `P.I`", name.text)
                });
                Err(Miss::Reported(
                    Diagnostic::new(Code::UnknownName, name.span, format!("unknown node `{}`", name.text)).help(help),
                ))
            }
        }
    }

    /// The live node a consumed name ended up in, following later steps.
    fn current_name(&self, mut name: &'p str) -> Option<&'p str> {
        for _ in 0..=self.steps.len() + 1 {
            match self.binding(name)? {
                Binding::Node(_) => return Some(name),
                Binding::Consumed(step) => name = self.results[step.0 as usize],
                _ => return None,
            }
        }
        None
    }

    /// The part a reference reaches: `NODE.NAME` the node's frame-owning part, `NODE.PART.NAME`
    /// the named part, which must be inside the node.
    fn resolve_part(&mut self, r: &Ref) -> Resolved<(NodeRef, PartId)> {
        let node = self.resolve_node(&r.node)?;
        let owner = self.node_owner[node.node.0.index()];
        let Some(part) = &r.part else {
            return Ok((node, owner));
        };
        let named = self.names.get(part.text.as_str()).copied();
        let Some(id) = named.and_then(|n| n.part) else {
            let d = Diagnostic::new(Code::UnknownName, part.span, format!("`{}` is not a part", part.text));
            let d = match named.map(|n| n.binding) {
                Some(Binding::Node(_) | Binding::Consumed(_) | Binding::Poisoned) => d.help(format!(
                    "`{}` is a node; inner planes and features are reached through a part's instance name",
                    part.text
                )),
                _ => d.help(
                    did_you_mean(&part.text, self.parts.iter().map(|p| p.name.as_str()))
                        .unwrap_or_else(|| "name a part instance declared with `part`".into()),
                ),
            };
            return Err(Miss::Reported(d));
        };
        if !self.frames.same_node(owner, id) {
            let name = self.name_of_part(id);
            let now = self.current_name(name).unwrap_or("another node");
            return Err(Miss::Reported(
                Diagnostic::new(
                    Code::UnknownName,
                    part.span,
                    format!("`{}` is not part of `{}`", part.text, r.node.text),
                )
                .help(format!("`{}` is in `{now}`", part.text)),
            ));
        }
        Ok((node, id))
    }

    fn resolve_feature(&mut self, r: &Ref) -> Resolved<(NodeRef, FeatureRef)> {
        let (node, part) = self.resolve_part(r)?;
        match self.resolve_name_in_part(part, &r.node, r.part.as_ref(), &r.name, Kind::Feature)? {
            Found::Feature(feature) => Ok((node, FeatureRef { part, feature, written: written(r), span: r.name.span })),
            Found::Plane(_) => unreachable!("feature lookups find features"),
        }
    }

    fn resolve_plane_ref(&mut self, r: &Ref) -> Resolved<(NodeRef, PlaneRef)> {
        let (node, part) = self.resolve_part(r)?;
        match self.resolve_name_in_part(part, &r.node, r.part.as_ref(), &r.name, Kind::Plane)? {
            Found::Plane(plane) => Ok((node, PlaneRef { part, plane, written: written(r), span: r.name.span })),
            Found::Feature(_) => unreachable!("plane lookups find planes"),
        }
    }

    /// A plane or feature of a part by name, with a suggestion when it is misspelt or of the
    /// other kind.
    fn resolve_name_in_part(
        &self,
        part: PartId,
        node: &Ident,
        via: Option<&Ident>,
        name: &Ident,
        kind: Kind,
    ) -> Resolved<Found> {
        let instance = &self.parts[part.0 as usize];
        let Some(ty) = instance.type_id.map(|t| &self.inputs.types[t.0 as usize]) else {
            return Err(Miss::Silent);
        };
        let found = match kind {
            Kind::Plane => ty.plane_id(&name.text).map(Found::Plane),
            Kind::Feature => ty.feature_id(&name.text).map(Found::Feature),
        };
        if let Some(found) = found {
            return Ok(found);
        }
        let holder = match via {
            Some(p) => format!("{}.{}", node.text, p.text),
            None => node.text.clone(),
        };
        let planes = || ty.planes.iter().map(|p| p.name.as_str()).collect::<Vec<_>>();
        let features = || ty.features.iter().map(|f| f.name.as_str()).collect::<Vec<_>>();
        let (what, names, other, other_names) = match kind {
            Kind::Plane => ("plane", planes(), "feature", features()),
            Kind::Feature => ("feature", features(), "plane", planes()),
        };
        let mut d = Diagnostic::new(Code::UnknownName, name.span, format!("`{holder}` has no {what} `{}`", name.text));
        d = if other_names.contains(&name.text.as_str()) {
            d.help(format!("`{}` is a {other} of `{}`; this place takes a {what}", name.text, instance.type_name))
        } else if let Some(hint) = did_you_mean(&name.text, names.iter().copied()) {
            d.help(hint)
        } else if names.is_empty() {
            d.help(format!("part type `{}` defines no {what}s", instance.type_name))
        } else {
            let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
            d.help(format!("the {what}s of `{holder}` are {}", list.join(", ")))
        };
        let subproduct = matches!(
            self.binding(&node.text),
            Some(Binding::Node(n)) if matches!(self.tree[n.0], TreeNode::Subproduct { .. })
        );
        if via.is_none() && subproduct {
            d = d.note(format!(
                "a subproduct has the planes and features of its base node; reach other parts as `{}.PART.{}`",
                node.text, name.text
            ));
        }
        Err(Miss::Reported(d))
    }

    /// Nodes that exist on their own at the end. More than one is rule 8.
    fn roots(&mut self) -> Vec<NodeId> {
        let mut roots: Vec<NodeId> = self
            .names
            .values()
            .filter_map(|n| if let Binding::Node(id) = n.binding { Some(id) } else { None })
            .collect();
        roots.sort();
        if roots.len() > 1 && !self.poisoned {
            let main =
                *roots.iter().max_by_key(|n| (self.part_count_in_tree(**n), n.0.index())).expect("several roots");
            let main_name = self.node_name(main).to_string();
            for &r in &roots {
                if r == main {
                    continue;
                }
                let name = self.node_name(r).to_string();
                let what = if matches!(self.tree[r.0], TreeNode::Part(_)) { "part" } else { "subproduct" };
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::Roots,
                        self.node_span[r.0.index()],
                        format!("{what} `{name}` is left over: it never becomes part of `{main_name}`"),
                    )
                    .help(format!("insert it with `P.I {name}.FEATURE into {main_name}.FEATURE -> NEW`, or remove it"))
                    .note(format!("an assembly ends with exactly one node; this program ends with {}", roots.len())),
                );
            }
        }
        roots
    }

    fn part_count_in_tree(&self, node: NodeId) -> usize {
        let mut stack = vec![node.0];
        let mut count = 0;
        while let Some(n) = stack.pop() {
            let before = stack.len();
            stack.extend(self.tree.neighbors(n));
            if stack.len() == before {
                count += 1;
            }
        }
        count
    }
}

#[derive(Clone, Copy)]
enum Kind {
    Plane,
    Feature,
}

enum Found {
    Plane(crate::parts::PlaneId),
    Feature(FeatureId),
}

fn written(r: &Ref) -> String {
    match &r.part {
        Some(p) => format!("{}.{}.{}", r.node.text, p.text, r.name.text),
        None => format!("{}.{}", r.node.text, r.name.text),
    }
}
