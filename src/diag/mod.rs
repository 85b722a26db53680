//! The one diagnostic type and its renderers.
//!
//! Every problem skillasm finds in what a user wrote (programs, part files, world files) is a
//! [`Diagnostic`]: a stable [`Code`], a message stating one fact, the [`Span`] it is about,
//! help lines proposing the fix, and labelled secondary spans where a problem involves a
//! second place. Passes collect all their diagnostics instead of stopping at the first;
//! [`render_text`] prints them compiler style (annotate-snippets, the renderer rustc uses),
//! [`render_text_with`] in colour when [`ColorChoice::resolve`] says so, and [`render_json`]
//! for editors. Library errors that know what went wrong but not where implement [`Explain`],
//! and the caller, who knows the place, makes them diagnostics with [`At::at`].

mod color;
mod render;
mod source;
mod suggest;

pub use color::{ColorChoice, Colors, UnknownColorChoice};
pub use render::{render_json, render_text, render_text_with};
pub use source::{FileId, LineCol, SourceFile, SourceMap, Span, display_name};
pub use suggest::{closest, did_you_mean};

/// Error or warning. Warnings are legal but suspicious and do not change the exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Error,
    Warning,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

macro_rules! codes {
    ($($variant:ident = $code:literal, $severity:ident, $title:literal;)*) => {
        /// Stable diagnostic codes. `docs/diagnostics.md` explains each one; codes are never
        /// renumbered or reused.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Code {
            $(#[doc = $title] $variant,)*
        }

        impl Code {
            pub const ALL: &'static [Code] = &[$(Code::$variant,)*];

            pub fn as_str(self) -> &'static str {
                match self { $(Code::$variant => $code,)* }
            }

            pub fn severity(self) -> Severity {
                match self { $(Code::$variant => Severity::$severity,)* }
            }

            /// One line saying what the code is about.
            pub fn title(self) -> &'static str {
                match self { $(Code::$variant => $title,)* }
            }
        }
    };
}

codes! {
    Syntax = "E0001", Error, "syntax error in a program";
    UnknownName = "E0002", Error, "unknown part type, plane, feature, node or object";
    NameConflict = "E0003", Error, "duplicate name, node used after it was consumed, feature mated twice";
    ProgramStructure = "E0004", Error, "labels out of order, missing or repeated statement, unreadable file, missing world entry";
    NotStable = "E0005", Error, "resting on a plane that is not a stable resting plane";
    NotFacingUp = "E0006", Error, "insert into a feature that does not face upward";
    NoTaskGrasp = "E0007", Error, "no grasp satisfies the step's task constraints";
    Roots = "E0008", Error, "more than one root or leftover parts at the end";
    WrongKind = "E0009", Error, "a name of the wrong kind for this statement, or a bad statement argument";
    YamlSyntax = "E0101", Error, "YAML that does not parse";
    DuplicateKey = "E0102", Error, "duplicate key in a YAML mapping";
    Schema = "E0103", Error, "missing, unknown or wrongly typed key in a part or world file";
    NotFinite = "E0104", Error, "NaN or infinity in a number";
    BadUnit = "E0105", Error, "a unit that does not exist or does not fit";
    Degenerate = "E0106", Error, "zero-length or degenerate direction";
    NameMismatch = "E0107", Error, "part type name disagrees with its file name";
    Mesh = "E0108", Error, "a mesh file that does not load";
    InvalidValue = "E0109", Error, "a value out of its allowed range";
    UrdfSyntax = "E0201", Error, "a URDF that does not parse";
    KinematicTree = "E0202", Error, "links and joints that do not form one tree";
    Chain = "E0203", Error, "an arm chain that cannot be made";
    JointDefinition = "E0204", Error, "a joint that cannot be modelled as written";
    CommandLine = "E0301", Error, "a command-line flag with a value that cannot be used";
    AlreadyResting = "W0001", Warning, "P.R to the plane the node already rests on";
    RedundantKeep = "W0002", Warning, "keep plane that is already a task-constraint plane of the step";
    UnusedObject = "W0003", Warning, "object declared but never picked";
    UnusedWorldEntry = "W0004", Warning, "world entry for a name the program does not declare";
    Normalized = "W0005", Warning, "direction that is not unit length, normalized";
    Orthogonalized = "W0006", Warning, "grasp closing direction not perpendicular to its approach, corrected";
    Assumed = "W0007", Warning, "robot modelled with an assumption (a joint held fixed, a default limit)";
    NoDecomposition = "W0008", Warning, "mesh with no convex decomposition: the simulator's physics takes its hull";
}

/// One problem in a user's input.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub code: Code,
    pub message: String,
    /// Where the problem is; `None` only for problems with no place in any file.
    pub span: Option<Span>,
    /// Other places the problem involves, each with what it is (where a name was first
    /// declared, the step that first mated a feature).
    pub labels: Vec<Label>,
    /// Fixes to propose, one per line.
    pub help: Vec<String>,
    /// Related facts that have no place of their own in a file.
    pub notes: Vec<String>,
}

/// A secondary place of a [`Diagnostic`] and what it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

impl Diagnostic {
    /// A diagnostic at a place. Severity follows from the code.
    pub fn new(code: Code, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            message: message.into(),
            span: Some(span),
            labels: Vec::new(),
            help: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// A diagnostic with no place in any file.
    pub fn unplaced(code: Code, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            message: message.into(),
            span: None,
            labels: Vec::new(),
            help: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Points at a second place the problem involves.
    pub fn label(mut self, span: Span, message: impl Into<String>) -> Self {
        self.labels.push(Label { span, message: message.into() });
        self
    }

    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.help.push(help.into());
        self
    }

    pub fn note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn severity(&self) -> Severity {
        self.code.severity()
    }

    pub fn is_error(&self) -> bool {
        self.severity() == Severity::Error
    }
}

/// An error of a library that knows what went wrong and how to fix it, but not where: its
/// `Display` is the message (lowercase, one fact), and [`At::at`] places it.
pub trait Explain: std::fmt::Display {
    fn code(&self) -> Code;
    /// The fix to propose.
    fn help(&self) -> String;
}

/// Turning what a library reports into diagnostics at a place the caller chooses, as typst's
/// `.at(span)` does: the library stays free of spans and files, the caller knows both.
pub trait At {
    type Placed;
    fn at(self, span: Span) -> Self::Placed;
}

impl<E: Explain> At for E {
    type Placed = Diagnostic;
    fn at(self, span: Span) -> Diagnostic {
        Diagnostic::new(self.code(), span, self.to_string()).help(self.help())
    }
}

impl<T, E: Explain> At for Result<T, E> {
    type Placed = Result<T, Diagnostic>;
    fn at(self, span: Span) -> Result<T, Diagnostic> {
        self.map_err(|e| e.at(span))
    }
}

/// The largest input file read, in bytes: programs, YAML, URDF and meshes are far smaller.
pub const MAX_INPUT_BYTES: u64 = 1 << 30;

/// Reads an input file whole: only a regular file (not a device, a pipe or a folder) of at
/// most [`MAX_INPUT_BYTES`]; the error says which it is not (see [`io_reason`]).
pub fn read_input(path: &std::path::Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let metadata = std::fs::metadata(path)?;
    if metadata.is_dir() {
        return Err(std::io::Error::from(std::io::ErrorKind::IsADirectory));
    }
    if !metadata.is_file() {
        return Err(std::io::Error::other("it is not a regular file (a device or a pipe)"));
    }
    let too_big = || std::io::Error::other(format!("it is larger than {} MiB", MAX_INPUT_BYTES >> 20));
    if metadata.len() > MAX_INPUT_BYTES {
        return Err(too_big());
    }
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    std::fs::File::open(path)?.take(MAX_INPUT_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_big());
    }
    Ok(bytes)
}

/// [`read_input`] as UTF-8 text, a leading byte-order mark dropped.
pub fn read_input_text(path: &std::path::Path) -> std::io::Result<String> {
    String::from_utf8(without_bom(read_input(path)?)).map_err(|_| std::io::Error::from(std::io::ErrorKind::InvalidData))
}

/// Text bytes without the UTF-8 byte-order mark some editors put first.
pub fn without_bom(mut bytes: Vec<u8>) -> Vec<u8> {
    if bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
        bytes.drain(..3);
    }
    bytes
}

/// Why a file could not be opened, in words for a message.
pub fn io_reason(error: &std::io::Error) -> String {
    match error.kind() {
        std::io::ErrorKind::NotFound => "it does not exist".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        std::io::ErrorKind::IsADirectory => "it is a folder".into(),
        std::io::ErrorKind::InvalidData => "it is not valid text".into(),
        _ => error.to_string(),
    }
}

/// Orders diagnostics by file and position, errors before warnings at the same place, so that
/// output is stable whatever order the passes ran in.
pub fn sort(diagnostics: &mut [Diagnostic]) {
    diagnostics.sort_by_key(|d| (d.span.map(|s| (s.file, s.start, s.end)), d.severity()));
}

/// Counts of errors and warnings.
pub fn count(diagnostics: &[Diagnostic]) -> (usize, usize) {
    let errors = diagnostics.iter().filter(|d| d.is_error()).count();
    (errors, diagnostics.len() - errors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    struct Jammed {
        depth_mm: u32,
    }

    impl std::fmt::Display for Jammed {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "the peg jams {} mm short", self.depth_mm)
        }
    }

    impl Explain for Jammed {
        fn code(&self) -> Code {
            Code::InvalidValue
        }

        fn help(&self) -> String {
            "widen the hole".into()
        }
    }

    #[test]
    fn at_places_an_error_where_the_caller_says() {
        let span = Span::new(FileId(3), 10, 14);
        let d = Jammed { depth_mm: 4 }.at(span);
        assert_eq!(d, Diagnostic::new(Code::InvalidValue, span, "the peg jams 4 mm short").help("widen the hole"));
        let failed: Result<u8, Jammed> = Err(Jammed { depth_mm: 2 });
        assert_eq!(failed.at(span).unwrap_err().message, "the peg jams 2 mm short");
        let fine: Result<u8, Jammed> = Ok(7);
        assert_eq!(fine.at(span), Ok(7));
    }
}
