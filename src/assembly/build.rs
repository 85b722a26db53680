//! Name resolution and tree construction: syntax tree + loaded inputs -> [`Assembly`].
//!
//! Rules checked here (LANGUAGE.md "What `check` must reject"): 2 unknown names, 3 duplicate
//! and consumed names and features mated twice, 4 statements and labels, 8 roots and
//! leftovers, plus the kinds of names each statement takes. A step whose names do not resolve
//! makes a "poisoned" node: later references to it stay silent, so one mistake is reported
//! once.

use super::frames::Frames;
use super::*;
use crate::diag::{Code, Diagnostic, SourceMap, did_you_mean};
use crate::dsl::ast::{self, Ident, Item, ObjectKind, Ref};
use crate::geom::rotation_between;
use crate::geom::units::{Dimension, QuantityError, parse_quantity};
use crate::parts::Inputs;
use std::collections::HashMap;

/// What a name stands for at a point of the program.
#[derive(Clone, Debug)]
enum Binding {
    /// A node that exists on its own: a part not yet inserted, or a subproduct.
    Node(NodeId),
    /// A node joined into another by a step.
    Consumed {
        step: StepId,
        into: String,
    },
    /// A node whose step had errors; references to it are not reported again.
    Poisoned,
    Object(ObjectId),
}

/// A failed lookup: reported now, or already reported before.
enum Miss {
    Reported(Diagnostic),
    Silent,
}

type Resolved<T> = Result<T, Miss>;

pub fn build(
    program: &ast::Program,
    inputs: Inputs,
    sources: &SourceMap,
) -> (Assembly, Vec<Diagnostic>) {
    let mut b = Builder {
        sources,
        inputs: &inputs,
        bindings: HashMap::new(),
        declared_at: HashMap::new(),
        part_by_name: HashMap::new(),
        parts: Vec::new(),
        objects: Vec::new(),
        objects_used: Vec::new(),
        tree: DiGraph::new(),
        node_owner: Vec::new(),
        node_span: Vec::new(),
        frames: Frames::default(),
        mated: HashMap::new(),
        steps: Vec::new(),
        diagnostics: Vec::new(),
        poisoned: false,
    };
    b.declarations(program);
    for (index, step) in program.steps().enumerate() {
        b.step(StepId(index as u32), step);
    }
    for (i, used) in b.objects_used.iter().enumerate() {
        if !used {
            let o = &b.objects[i];
            b.diagnostics.push(
                Diagnostic::new(
                    Code::UnusedObject,
                    o.decl_span,
                    format!("object `{}` is declared but never picked", o.name),
                )
                .help(format!(
                    "pick it with `P.U {}` or `P.T {}`, or remove the declaration",
                    o.name, o.name
                )),
            );
        }
    }
    let roots = b.roots();
    let (product_of, root_from_part) = b.frames.flatten();
    let Builder {
        parts,
        objects,
        tree,
        node_owner,
        steps,
        diagnostics,
        ..
    } = b;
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

struct Builder<'a> {
    sources: &'a SourceMap,
    inputs: &'a Inputs,
    bindings: HashMap<String, Binding>,
    /// Where every name was first introduced.
    declared_at: HashMap<String, Span>,
    part_by_name: HashMap<String, PartId>,
    parts: Vec<PartInstance>,
    objects: Vec<ObjectInstance>,
    objects_used: Vec<bool>,
    tree: DiGraph<TreeNode, Role>,
    node_owner: Vec<PartId>,
    /// Where each node was made: its `part` line or its `P.I` step.
    node_span: Vec<Span>,
    frames: Frames,
    mated: HashMap<(PartId, crate::parts::FeatureId), StepId>,
    steps: Vec<Step>,
    diagnostics: Vec<Diagnostic>,
    poisoned: bool,
}

impl Builder<'_> {
    fn line_of(&self, span: Span) -> usize {
        self.sources
            .get(span.file)
            .line_col(span.start as usize)
            .line
    }

    /// Introduces a name, or reports that it is taken.
    fn declare(&mut self, name: &Ident, what: &str) -> bool {
        if let Some(first) = self.declared_at.get(&name.text) {
            let line = self.line_of(*first);
            self.diagnostics.push(
                Diagnostic::new(
                    Code::NameConflict,
                    name.span,
                    format!("the name `{}` is already used", name.text),
                )
                .help(format!("give this {what} a name of its own"))
                .note(format!(
                    "`{}` was first introduced on line {line}",
                    name.text
                )),
            );
            return false;
        }
        self.declared_at.insert(name.text.clone(), name.span);
        true
    }

    fn declarations(&mut self, program: &ast::Program) {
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
                    let line = self.line_of(*first);
                    self.diagnostics.push(
                        Diagnostic::new(
                            Code::ProgramStructure,
                            item.span(),
                            format!("`{keyword}` is given twice"),
                        )
                        .help(format!("keep one `{keyword}` statement"))
                        .note(format!("the first is on line {line} and is the one used")),
                    );
                } else {
                    first_of.insert(keyword, item.span());
                }
            }
            match item {
                Item::Part {
                    name,
                    type_name,
                    span,
                } => {
                    if !self.declare(name, "part") {
                        continue;
                    }
                    let id = self.frames.add_part();
                    let leaf = NodeId(self.tree.add_node(TreeNode::Part(id)));
                    self.node_owner.push(id);
                    self.node_span.push(*span);
                    self.parts.push(PartInstance {
                        name: name.text.clone(),
                        type_name: type_name.text.clone(),
                        type_id: self.inputs.type_id(&type_name.text),
                        leaf,
                        decl_span: *span,
                    });
                    self.part_by_name.insert(name.text.clone(), id);
                    self.bindings.insert(name.text.clone(), Binding::Node(leaf));
                }
                Item::Object {
                    name, kind, span, ..
                } => {
                    if !self.declare(name, "object") {
                        continue;
                    }
                    let id = ObjectId(self.objects.len() as u32);
                    self.objects.push(ObjectInstance {
                        name: name.text.clone(),
                        kind: *kind,
                        decl_span: *span,
                    });
                    self.objects_used.push(false);
                    self.bindings.insert(name.text.clone(), Binding::Object(id));
                }
                _ => {}
            }
        }
        for (keyword, example) in [
            ("library", "library \"../parts/NAME\""),
            ("world", "world \"NAME.world.yaml\""),
        ] {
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

    fn step(&mut self, id: StepId, step: &ast::Step) {
        if let Some(label) = &step.label
            && label.digits.parse::<usize>().ok() != Some(id.number())
        {
            self.diagnostics.push(
                Diagnostic::new(
                    Code::ProgramStructure,
                    label.span,
                    format!(
                        "step label `{}.` is out of order: this is step {}",
                        label.digits,
                        id.number()
                    ),
                )
                .help(format!(
                    "write `{}.` or drop the label; labels count 1, 2, 3, ... in program order",
                    id.number()
                )),
            );
        }
        let op = match &step.op {
            ast::StepOp::Reconfigure { node, plane, keep } => self.reconfigure(node, plane, keep),
            ast::StepOp::Insert {
                inserted,
                base,
                result,
                keep,
            } => self
                .insert(id, step, inserted, base, result, keep)
                .unwrap_or(StepOp::Unresolved { picked: None }),
            ast::StepOp::PickUnknown { object, lift } => self
                .pick(object, lift.as_ref(), false)
                .unwrap_or(StepOp::Unresolved { picked: None }),
            ast::StepOp::PickTracked { object, lift } => self
                .pick(object, lift.as_ref(), true)
                .unwrap_or(StepOp::Unresolved { picked: None }),
        };
        self.steps.push(Step {
            id,
            keyword: step.op.keyword(),
            span: step.span,
            op,
        });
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
            return StepOp::Unresolved {
                picked: self.likely_node(&node.text),
            };
        };
        let owner = self.node_owner[node_ref.node.0.index()];
        let r = self.resolve_name_in_part(owner, node, None, plane, Kind::Plane);
        let Some(plane_id) = self.report(r.map(|found| match found {
            Found::Plane(p) => p,
            Found::Feature(_) => unreachable!("plane lookups find planes"),
        })) else {
            return StepOp::Unresolved {
                picked: Some(node_ref.node),
            };
        };
        let plane_ref = PlaneRef {
            part: owner,
            plane: plane_id,
            written: format!("{}.{}", node.text, plane.text),
            span: plane.span,
        };
        let keep = self.keep(keep, node_ref.node);
        StepOp::Reconfigure {
            node: node_ref,
            plane: plane_ref,
            keep,
        }
    }

    /// The live node a misspelt name most likely means.
    fn likely_node(&self, name: &str) -> Option<NodeId> {
        let live = self
            .bindings
            .iter()
            .filter(|(_, b)| matches!(b, Binding::Node(_)))
            .map(|(n, _)| n.as_str());
        let mut live: Vec<&str> = live.collect();
        live.sort_unstable();
        match self.bindings.get(crate::diag::closest(name, live)?) {
            Some(Binding::Node(n)) => Some(*n),
            _ => None,
        }
    }

    fn insert(
        &mut self,
        id: StepId,
        step: &ast::Step,
        inserted: &Ref,
        base: &Ref,
        result: &Ident,
        keep: &[Ref],
    ) -> Option<StepOp> {
        let r = self.resolve_feature(inserted);
        let a = self.report(r);
        let r = self.resolve_feature(base);
        let b = self.report(r);
        let fresh = self.declare(result, "new node");
        let (Some((a_node, a_feature)), Some((b_node, b_feature))) = (a.clone(), b.clone()) else {
            self.poison_step(id, [a.map(|x| x.0), b.map(|x| x.0)], result, fresh);
            return None;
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
            self.poison_step(id, [Some(a_node), None], result, fresh);
            return None;
        }
        for feature in [&a_feature, &b_feature] {
            match self.mated.get(&(feature.part, feature.feature)) {
                Some(earlier) => {
                    let earlier = earlier.number();
                    self.diagnostics.push(
                        Diagnostic::new(
                            Code::NameConflict,
                            feature.span,
                            format!("`{}` is already mated by step {earlier}", feature.written),
                        )
                        .help("a feature takes part in one mate only; use another feature"),
                    );
                }
                None => {
                    self.mated.insert((feature.part, feature.feature), id);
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
        let node = NodeId(self.tree.add_node(TreeNode::Subproduct {
            name: result.text.clone(),
            step: id,
            mate: Box::new(mate),
        }));
        self.tree.add_edge(node.0, a_node.node.0, Role::Inserted);
        self.tree.add_edge(node.0, b_node.node.0, Role::Base);
        self.node_owner.push(b_owner);
        self.node_span.push(step.span);
        for input in [a_node.node, b_node.node] {
            let name = self.node_name(input).to_string();
            self.bindings.insert(
                name,
                Binding::Consumed {
                    step: id,
                    into: result.text.clone(),
                },
            );
        }
        if fresh {
            self.bindings
                .insert(result.text.clone(), Binding::Node(node));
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

    /// A step that could not be built still consumes the nodes it named and introduces its
    /// result, so that later steps are checked against what the user meant.
    fn poison_step(
        &mut self,
        id: StepId,
        inputs: [Option<NodeRef>; 2],
        result: &Ident,
        fresh: bool,
    ) {
        self.poisoned = true;
        for input in inputs.into_iter().flatten() {
            let name = self.node_name(input.node).to_string();
            self.bindings.insert(
                name,
                Binding::Consumed {
                    step: id,
                    into: result.text.clone(),
                },
            );
        }
        if fresh {
            self.bindings.insert(result.text.clone(), Binding::Poisoned);
        }
    }

    fn feature_pose(
        &mut self,
        owner: PartId,
        feature: &FeatureRef,
    ) -> (crate::geom::Dir3, crate::geom::Pt3) {
        let pose = self.frames.owner_from_part(owner, feature.part);
        let ty = self.parts[feature.part.0 as usize]
            .type_id
            .expect("resolved features have types");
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
                    Diagnostic::new(Code::WrongKind, r.node.span, format!("`keep` names a plane of `{}`, which this step does not pick", r.node.text))
                        .help(format!("keep planes belong to the picked node `{picked_name}`; reach inner parts as `{picked_name}.PART.PLANE`")),
                );
                continue;
            }
            out.push(plane);
        }
        out
    }

    fn pick(
        &mut self,
        object: &Ident,
        lift: Option<&ast::Quantity>,
        tracked: bool,
    ) -> Option<StepOp> {
        let keyword = if tracked { "P.T" } else { "P.U" };
        let id = match self.bindings.get(&object.text).cloned() {
            Some(Binding::Object(id)) => id,
            Some(Binding::Node(_) | Binding::Consumed { .. }) | Some(Binding::Poisoned) => {
                self.diagnostics.push(
                    Diagnostic::new(Code::WrongKind, object.span, format!("`{}` is a part or node; {keyword} picks an `object`", object.text))
                        .help(format!("declare `object {} : unknown` for an object with no model, or use `P.R` to pick and place a part", object.text)),
                );
                return None;
            }
            None => {
                let names: Vec<&str> = self.objects.iter().map(|o| o.name.as_str()).collect();
                let help = did_you_mean(&object.text, names.iter().copied()).unwrap_or_else(|| {
                    format!("declare it first: `object {} : unknown`", object.text)
                });
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::UnknownName,
                        object.span,
                        format!("unknown object `{}`", object.text),
                    )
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
                    format!(
                        "P.T grasps cylinder-like objects, but `{}` is declared `{}`",
                        o.name,
                        o.kind.keyword()
                    ),
                )
                .help(format!(
                    "declare `object {} : cylinder`, or pick it with `P.U {}`",
                    o.name, o.name
                )),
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

    fn lift(&mut self, q: &ast::Quantity) -> Option<f64> {
        let text = format!("{}{}", q.number, q.unit.as_deref().unwrap_or(""));
        match parse_quantity(&text, Dimension::Length) {
            Ok(v) if v > 0.0 => Some(v),
            Ok(_) => {
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::WrongKind,
                        q.span,
                        format!("`lift {text}` is not a height above the table"),
                    )
                    .help("lift by a positive length, like `lift 10cm`"),
                );
                None
            }
            Err(e) => {
                let code = if e == QuantityError::NotFinite {
                    Code::NotFinite
                } else {
                    Code::BadUnit
                };
                self.diagnostics.push(
                    Diagnostic::new(code, q.span, format!("`lift {text}`: {e}"))
                        .help(e.help(Dimension::Length)),
                );
                None
            }
        }
    }

    fn resolve_node(&self, name: &Ident) -> Resolved<NodeRef> {
        match self.bindings.get(&name.text) {
            Some(Binding::Node(node)) => Ok(NodeRef {
                node: *node,
                span: name.span,
            }),
            Some(Binding::Poisoned) => Err(Miss::Silent),
            Some(Binding::Consumed { step, into }) => {
                let now = self.current_name(into);
                let d = Diagnostic::new(
                    Code::NameConflict,
                    name.span,
                    format!(
                        "`{}` no longer exists on its own: step {} made it part of `{into}`",
                        name.text,
                        step.number()
                    ),
                );
                let d = match now {
                    Some(now) => d.help(format!("refer to the node it is in now, `{now}`")),
                    None => d.help("refer to the node it became part of"),
                };
                Err(Miss::Reported(d))
            }
            Some(Binding::Object(_)) => Err(Miss::Reported(
                Diagnostic::new(
                    Code::WrongKind,
                    name.span,
                    format!(
                        "`{}` is an object, and objects are not part of the assembly",
                        name.text
                    ),
                )
                .help(format!(
                    "objects are picked with `P.U {}` or `P.T {}`",
                    name.text, name.text
                )),
            )),
            None => {
                let live = self
                    .bindings
                    .iter()
                    .filter(|(_, b)| matches!(b, Binding::Node(_)))
                    .map(|(n, _)| n.as_str());
                let mut live: Vec<&str> = live.collect();
                live.sort_unstable();
                let help = did_you_mean(&name.text, live.iter().copied()).unwrap_or_else(|| {
                    format!(
                        "declare it with `part {} : TYPE`, or name a node made by an earlier `P.I`",
                        name.text
                    )
                });
                Err(Miss::Reported(
                    Diagnostic::new(
                        Code::UnknownName,
                        name.span,
                        format!("unknown node `{}`", name.text),
                    )
                    .help(help),
                ))
            }
        }
    }

    /// The live node a consumed name ended up in, following later steps.
    fn current_name<'s>(&'s self, mut name: &'s str) -> Option<String> {
        for _ in 0..self.bindings.len() + 1 {
            match self.bindings.get(name)? {
                Binding::Node(_) => return Some(name.to_string()),
                Binding::Consumed { into, .. } => name = into,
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
        let Some(&id) = self.part_by_name.get(&part.text) else {
            let d = Diagnostic::new(
                Code::UnknownName,
                part.span,
                format!("`{}` is not a part", part.text),
            );
            let d = match self.bindings.get(&part.text) {
                Some(Binding::Node(_) | Binding::Consumed { .. } | Binding::Poisoned) => {
                    d.help(format!("`{}` is a node; inner planes and features are reached through a part's instance name", part.text))
                }
                _ => d.help(did_you_mean(&part.text, self.part_by_name.keys().map(String::as_str)).unwrap_or_else(|| "name a part instance declared with `part`".into())),
            };
            return Err(Miss::Reported(d));
        };
        if !self.frames.same_node(owner, id) {
            return Err(Miss::Reported(
                Diagnostic::new(
                    Code::UnknownName,
                    part.span,
                    format!("`{}` is not part of `{}`", part.text, r.node.text),
                )
                .help(format!(
                    "`{}` is in `{}`",
                    part.text,
                    self.current_name(&part.text)
                        .unwrap_or_else(|| "another node".into())
                )),
            ));
        }
        Ok((node, id))
    }

    fn resolve_feature(&mut self, r: &Ref) -> Resolved<(NodeRef, FeatureRef)> {
        let (node, part) = self.resolve_part(r)?;
        match self.resolve_name_in_part(part, &r.node, r.part.as_ref(), &r.name, Kind::Feature)? {
            Found::Feature(feature) => Ok((
                node,
                FeatureRef {
                    part,
                    feature,
                    written: written(r),
                    span: r.name.span,
                },
            )),
            Found::Plane(_) => unreachable!("feature lookups find features"),
        }
    }

    fn resolve_plane_ref(&mut self, r: &Ref) -> Resolved<(NodeRef, PlaneRef)> {
        let (node, part) = self.resolve_part(r)?;
        match self.resolve_name_in_part(part, &r.node, r.part.as_ref(), &r.name, Kind::Plane)? {
            Found::Plane(plane) => Ok((
                node,
                PlaneRef {
                    part,
                    plane,
                    written: written(r),
                    span: r.name.span,
                },
            )),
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
        let (what, names, other, other_names): (&str, Vec<&str>, &str, Vec<&str>) = match kind {
            Kind::Plane => (
                "plane",
                ty.planes.iter().map(|p| p.name.as_str()).collect(),
                "feature",
                ty.features.iter().map(|f| f.name.as_str()).collect(),
            ),
            Kind::Feature => (
                "feature",
                ty.features.iter().map(|f| f.name.as_str()).collect(),
                "plane",
                ty.planes.iter().map(|p| p.name.as_str()).collect(),
            ),
        };
        let mut d = Diagnostic::new(
            Code::UnknownName,
            name.span,
            format!("`{holder}` has no {what} `{}`", name.text),
        );
        d = if other_names.contains(&name.text.as_str()) {
            d.help(format!(
                "`{}` is a {other} of `{}`; this place takes a {what}",
                name.text, instance.type_name
            ))
        } else if let Some(hint) = did_you_mean(&name.text, names.iter().copied()) {
            d.help(hint)
        } else if names.is_empty() {
            d.help(format!(
                "part type `{}` defines no {what}s",
                instance.type_name
            ))
        } else {
            let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
            d.help(format!("the {what}s of `{holder}` are {}", list.join(", ")))
        };
        let subproduct = self.bindings.get(&node.text).is_some_and(|b| {
            matches!(b, Binding::Node(n) if matches!(self.tree[n.0], TreeNode::Subproduct { .. }))
        });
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
            .bindings
            .values()
            .filter_map(|b| {
                if let Binding::Node(n) = b {
                    Some(*n)
                } else {
                    None
                }
            })
            .collect();
        roots.sort();
        if roots.len() > 1 && !self.poisoned {
            let size = |b: &Self, n: NodeId| b.part_count_in_tree(n);
            let main = *roots
                .iter()
                .max_by_key(|n| (size(self, **n), n.0.index()))
                .expect("several roots");
            let main_name = self.node_name(main).to_string();
            for &r in &roots {
                if r == main {
                    continue;
                }
                let name = self.node_name(r).to_string();
                let what = if matches!(self.tree[r.0], TreeNode::Part(_)) {
                    "part"
                } else {
                    "subproduct"
                };
                self.diagnostics.push(
                    Diagnostic::new(Code::Roots, self.node_span[r.0.index()], format!("{what} `{name}` is left over: it never becomes part of `{main_name}`"))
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
            let children: Vec<_> = self.tree.neighbors(n).collect();
            if children.is_empty() {
                count += 1;
            }
            stack.extend(children);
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
    Feature(crate::parts::FeatureId),
}

fn written(r: &Ref) -> String {
    match &r.part {
        Some(p) => format!("{}.{}.{}", r.node.text, p.text, r.name.text),
        None => format!("{}.{}", r.node.text, r.name.text),
    }
}
