//! The syntax tree of a `.asm` program: what the user wrote, with byte spans, before any
//! name is resolved.

use crate::diag::Span;

/// A name as written, with its place.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub text: String,
    pub span: Span,
}

/// A string literal with its escapes resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct StrLit {
    pub value: String,
    pub span: Span,
}

/// A number with its optional unit, as written (`10cm`); units are checked when the value is
/// used, so that a wrong unit is reported like any other mistake, with help.
#[derive(Clone, Debug, PartialEq)]
pub struct Quantity {
    pub number: String,
    pub unit: Option<String>,
    pub span: Span,
}

/// `NODE.NAME` or `NODE.PART.NAME`: a plane or feature reached through a node, optionally
/// through the instance name of a part inside it.
#[derive(Clone, Debug, PartialEq)]
pub struct Ref {
    pub node: Ident,
    pub part: Option<Ident>,
    pub name: Ident,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RobotSpec {
    Default,
    File(StrLit),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObjectKind {
    Unknown,
    Cylinder,
}

impl ObjectKind {
    pub fn keyword(self) -> &'static str {
        match self {
            ObjectKind::Unknown => "unknown",
            ObjectKind::Cylinder => "cylinder",
        }
    }
}

/// A statement of the assembly block, in program order.
// Syntax nodes are made once per statement and read a few times; boxing the big variants
// would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Library { path: StrLit, span: Span },
    World { path: StrLit, span: Span },
    Robot { robot: RobotSpec, span: Span },
    Part { name: Ident, type_name: Ident, span: Span },
    Object { name: Ident, kind: ObjectKind, kind_span: Span, span: Span },
    Step(Step),
}

impl Item {
    pub fn span(&self) -> Span {
        match self {
            Item::Library { span, .. }
            | Item::World { span, .. }
            | Item::Robot { span, .. }
            | Item::Part { span, .. }
            | Item::Object { span, .. } => *span,
            Item::Step(step) => step.span,
        }
    }
}

/// An optional `N.` before a step.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// The digits as written (they may overflow any integer type).
    pub digits: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    pub label: Option<Label>,
    pub op: StepOp,
    /// The skill keyword (`P.R`, `P.I`, ...).
    pub keyword_span: Span,
    pub span: Span,
}

#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum StepOp {
    /// `P.R NODE rest PLANE [keep REFS]`
    Reconfigure { node: Ident, plane: Ident, keep: Vec<Ref> },
    /// `P.I NODE.FEATURE into NODE.FEATURE -> NEW [keep REFS]`
    Insert { inserted: Ref, base: Ref, result: Ident, keep: Vec<Ref> },
    /// `P.U NAME [lift LENGTH]`
    PickUnknown { object: Ident, lift: Option<Quantity> },
    /// `P.T NAME [lift LENGTH]`
    PickTracked { object: Ident, lift: Option<Quantity> },
}

impl StepOp {
    /// The skill keyword as users write it.
    pub fn keyword(&self) -> &'static str {
        match self {
            StepOp::Reconfigure { .. } => "P.R",
            StepOp::Insert { .. } => "P.I",
            StepOp::PickUnknown { .. } => "P.U",
            StepOp::PickTracked { .. } => "P.T",
        }
    }
}

/// A whole program: `assembly NAME { ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    pub name: Ident,
    pub items: Vec<Item>,
    pub span: Span,
}

impl Program {
    pub fn steps(&self) -> impl Iterator<Item = &Step> {
        self.items.iter().filter_map(|item| match item {
            Item::Step(step) => Some(step),
            _ => None,
        })
    }
}
