//! YAML with places: a small tree built from saphyr-parser's events in which every node keeps
//! its span, and a [`Reader`] that turns nodes into typed values while collecting every
//! problem as a [`Diagnostic`] naming the key and its line. Part, world and robot files are
//! read through it, so that a bad value deep inside a file is reported right where it stands.

use crate::diag::{Code, Diagnostic, FileId, SourceFile, SourceMap, Span, did_you_mean, display_name};
use crate::geom::units::{Dimension, QuantityError, parse_quantity};
use crate::geom::{Dir3, Pt3, Vec3};
use saphyr_parser::{Event, Marker, Parser, ScalarStyle, Span as Marks};
use std::collections::HashMap;
use std::path::Path;

/// Upper bound on nodes made by alias expansion, against "billion laughs" files.
const MAX_ALIAS_NODES: usize = 1_000_000;

/// Deepest nesting of lists and mappings accepted. Part and world files nest a few levels;
/// the bound keeps recursive passes over the tree (and dropping it) far from the stack limit.
const MAX_DEPTH: usize = 200;

#[derive(Clone, Debug)]
pub struct Node {
    pub value: Value,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum Value {
    /// A scalar as written; `quoted` scalars are always strings.
    Scalar {
        text: String,
        quoted: bool,
    },
    Seq(Vec<Node>),
    /// Entries in file order. Duplicate keys are reported while parsing and only the first
    /// entry of a key is kept.
    Map(Vec<(Node, Node)>),
}

impl Node {
    fn kind_name(&self) -> &'static str {
        match &self.value {
            Value::Scalar { text, quoted: false } if is_null(text) => "nothing",
            Value::Scalar { .. } => "a scalar",
            Value::Seq(_) => "a list",
            Value::Map(_) => "a mapping",
        }
    }

    pub fn is_null(&self) -> bool {
        matches!(&self.value, Value::Scalar { text, quoted: false } if is_null(text))
    }

    /// The value of `key` if this node is a mapping that has it (to find where a value
    /// already read was written).
    pub fn get(&self, key: &str) -> Option<&Node> {
        match &self.value {
            Value::Map(entries) => entries.iter().find(|(k, _)| key_text(k) == Some(key)).map(|(_, v)| v),
            _ => None,
        }
    }
}

fn is_null(text: &str) -> bool {
    matches!(text, "" | "~" | "null" | "Null" | "NULL")
}

/// Parses one YAML document. Syntax errors end parsing; duplicate keys are reported and
/// parsing goes on.
pub fn parse(file: FileId, source: &SourceFile) -> (Option<Node>, Vec<Diagnostic>) {
    let mut builder = Builder {
        file,
        source,
        stack: Vec::new(),
        anchors: HashMap::new(),
        alias_nodes: 0,
        diagnostics: Vec::new(),
        root: None,
        documents: 0,
        empty_pending: false,
    };
    for item in Parser::new_from_str(&source.text) {
        match item {
            Ok((Event::StreamEnd, _)) => break,
            Ok((event, span)) => {
                if let Err(d) = builder.event(event, span) {
                    builder.diagnostics.push(d);
                    return (None, builder.diagnostics);
                }
            }
            Err(error) => {
                let at = builder.offset(error.marker());
                let span = Span::new(file, at, at + 1);
                builder.diagnostics.push(
                    Diagnostic::new(Code::YamlSyntax, span, format!("this is not valid YAML: {}", error.info()))
                        .help("check the indentation and the brackets around this place"),
                );
                return (None, builder.diagnostics);
            }
        }
    }
    if builder.root.is_none() {
        let span = Span::new(file, 0, 0);
        builder.diagnostics.push(
            Diagnostic::new(Code::YamlSyntax, span, "the file holds no YAML document")
                .help("the file is empty; write its keys"),
        );
    }
    (builder.root, builder.diagnostics)
}

/// Reads and parses a YAML file, adding it to the sources. Problems opening it are reported at
/// `named_at` (where a program names the file; `None` for a path given on the command line);
/// problems inside it, in the file.
pub fn read_file(
    path: &Path,
    named_at: Option<Span>,
    what: &str,
    sources: &mut SourceMap,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Node> {
    let shown = display_name(path);
    let bytes = match crate::diag::read_input(path) {
        Ok(b) => b,
        Err(e) => {
            let message = format!("cannot read the {what} `{shown}`: {}", crate::diag::io_reason(&e));
            let d = match named_at {
                Some(span) => Diagnostic::new(Code::ProgramStructure, span, message),
                None => Diagnostic::unplaced(Code::ProgramStructure, message),
            };
            diagnostics.push(d.help("paths are relative to the folder of the file that names them"));
            return None;
        }
    };
    let (text, bad_utf8) = match String::from_utf8(crate::diag::without_bom(bytes)) {
        Ok(t) => (t, None),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            (String::from_utf8_lossy(e.as_bytes()).into_owned(), Some(at))
        }
    };
    let file = sources.add(path, text);
    if let Some(at) = bad_utf8 {
        diagnostics.push(
            Diagnostic::new(Code::YamlSyntax, Span::new(file, at, at + 1), format!("the {what} is not valid UTF-8"))
                .help("save the file as UTF-8 text"),
        );
        return None;
    }
    let (root, parse_diagnostics) = parse(file, sources.get(file));
    diagnostics.extend(parse_diagnostics);
    root
}

/// A list or mapping whose end has not been seen yet. `block` ones are written by indentation,
/// the others in brackets (or as a single `key: value` pair inside a bracketed list).
enum Open {
    Seq { items: Vec<Node>, start: usize, anchor: usize, block: bool },
    Map { entries: Vec<(Node, Node)>, pending_key: Option<Node>, start: Option<usize>, anchor: usize, block: bool },
}

impl Open {
    fn is_block(&self) -> bool {
        match self {
            Open::Seq { block, .. } | Open::Map { block, .. } => *block,
        }
    }
}

struct Builder<'s> {
    file: FileId,
    source: &'s SourceFile,
    stack: Vec<Open>,
    anchors: HashMap<usize, Node>,
    alias_nodes: usize,
    diagnostics: Vec<Diagnostic>,
    root: Option<Node>,
    documents: usize,
    /// An empty value of a block mapping or item of a block list waits for the next event:
    /// it is shown where what follows begins, where a reader looks for the missing value.
    empty_pending: bool,
}

impl Builder<'_> {
    /// The byte offset of a parser mark: marks count lines from 1 and columns from 0 in
    /// characters, not bytes.
    fn offset(&self, mark: &Marker) -> usize {
        self.source.offset_of(mark.line(), mark.col() + 1)
    }

    fn event(&mut self, event: Event, marks: Marks) -> Result<(), Diagnostic> {
        let mut at = self.offset(&marks.start);
        if std::mem::take(&mut self.empty_pending) {
            self.push_scalar(String::new(), ScalarStyle::Plain, 0, at);
        }
        // A node's marks begin at its anchor or tag; its span begins at the node itself.
        if let Event::Scalar(_, _, anchor, tag) | Event::SequenceStart(anchor, tag) | Event::MappingStart(anchor, tag) =
            &event
            && (*anchor != 0 || tag.is_some())
        {
            at = self.past_properties(at);
        }
        match event {
            Event::DocumentStart(_) => {
                self.documents += 1;
                if self.documents > 1 {
                    let span = Span::new(self.file, at, at + 3);
                    return Err(Diagnostic::new(Code::YamlSyntax, span, "a second YAML document in one file").help(
                        "a part or world file holds one document; remove this `---` and what follows or merge it",
                    ));
                }
            }
            Event::Scalar(text, ScalarStyle::Plain, 0, None) if text.is_empty() && self.in_block_value() => {
                self.empty_pending = true;
            }
            Event::Scalar(text, style, anchor, _) => {
                let at = match style {
                    ScalarStyle::Literal | ScalarStyle::Folded if !text.is_empty() => self.block_scalar_content(at),
                    _ => at,
                };
                self.push_scalar(text.into_owned(), style, anchor, at);
            }
            Event::SequenceStart(..) | Event::MappingStart(..) if self.stack.len() >= MAX_DEPTH => {
                let span = Span::new(self.file, at, at + 1);
                return Err(Diagnostic::new(
                    Code::YamlSyntax,
                    span,
                    format!("lists and mappings nest more than {MAX_DEPTH} levels deep here"),
                )
                .help("part and world files nest a few levels; check the brackets"));
            }
            Event::SequenceStart(anchor, _) => {
                let block = self.in_block() && !self.source.text[at..].starts_with('[');
                self.stack.push(Open::Seq { items: Vec::new(), start: at, anchor, block });
            }
            Event::MappingStart(anchor, _) => {
                let flow = self.source.text[at..].starts_with('{');
                let start = flow.then_some(at);
                let block = self.in_block() && !flow;
                self.stack.push(Open::Map { entries: Vec::new(), pending_key: None, start, anchor, block });
            }
            Event::SequenceEnd | Event::MappingEnd => {
                let end = self.source.text[..at.min(self.source.text.len())].trim_end().len();
                let node = match self.stack.pop() {
                    Some(Open::Seq { items, start, anchor, .. }) => {
                        let end = if self.source.text[start..].starts_with('[') { at + 1 } else { end };
                        let node = Node { value: Value::Seq(items), span: Span::new(self.file, start, end.max(start)) };
                        self.remember(anchor, &node);
                        node
                    }
                    Some(Open::Map { mut entries, start, anchor, .. }) => {
                        self.drop_duplicate_keys(&mut entries);
                        let start = start.or_else(|| entries.first().map(|(k, _)| k.span.start as usize)).unwrap_or(at);
                        let end = if self.source.text[start..].starts_with('{') { at + 1 } else { end };
                        let node =
                            Node { value: Value::Map(entries), span: Span::new(self.file, start, end.max(start)) };
                        self.remember(anchor, &node);
                        node
                    }
                    None => return Ok(()),
                };
                self.push(node);
            }
            Event::Alias(id) => {
                let Some(node) = self.anchors.get(&id).cloned() else {
                    let span = Span::new(self.file, at, at + 1);
                    return Err(Diagnostic::new(Code::YamlSyntax, span, "alias of an unknown anchor")
                        .help("define the anchor with `&name` before using `*name`"));
                };
                self.alias_nodes += count_nodes(&node);
                if self.alias_nodes > MAX_ALIAS_NODES {
                    let span = Span::new(self.file, at, at + 1);
                    return Err(Diagnostic::new(Code::YamlSyntax, span, "aliases expand to more than a million nodes")
                        .help("write the repeated values out instead of nesting aliases"));
                }
                let node = Node { span: Span::new(self.file, at, at + 1), ..node };
                self.push(node);
            }
            Event::StreamStart | Event::StreamEnd | Event::DocumentEnd | Event::Nothing => {}
        }
        Ok(())
    }

    fn push_scalar(&mut self, text: String, style: ScalarStyle, anchor: usize, at: usize) {
        let end = self.scalar_end(at, &text, style);
        let quoted = style != ScalarStyle::Plain;
        let node = Node { value: Value::Scalar { text, quoted }, span: Span::new(self.file, at, end) };
        self.remember(anchor, &node);
        self.push(node);
    }

    /// Whether a node here would be written by indentation (not inside brackets).
    fn in_block(&self) -> bool {
        self.stack.last().is_none_or(Open::is_block)
    }

    /// Whether a node here is a value of a block mapping or an item of a block list.
    fn in_block_value(&self) -> bool {
        match self.stack.last() {
            Some(Open::Map { block: true, pending_key, .. }) => pending_key.is_some(),
            Some(Open::Seq { block, .. }) => *block,
            _ => false,
        }
    }

    /// Where the text of a `|` or `>` scalar begins: past its header line and indentation.
    fn block_scalar_content(&self, at: usize) -> usize {
        let text = &self.source.text;
        let Some(line_end) = text[at..].find('\n') else {
            return at;
        };
        let rest = &text[at + line_end..];
        at + line_end + (rest.len() - rest.trim_start().len())
    }

    /// Where the node after the anchors and tags at `at` begins: past each `&name` and `!tag`
    /// and the blanks, line breaks and comments that follow them.
    fn past_properties(&self, mut at: usize) -> usize {
        let text = &self.source.text;
        let ends_token = |c: char| c.is_whitespace() || matches!(c, ',' | '[' | ']' | '{' | '}');
        loop {
            let rest = &text[at.min(text.len())..];
            let skipped = if rest.starts_with("!<") {
                rest.find('>').map_or(rest.len(), |i| i + 1)
            } else if rest.starts_with(['&', '!']) {
                rest.find(ends_token).unwrap_or(rest.len())
            } else if rest.starts_with('#') {
                rest.find('\n').unwrap_or(rest.len())
            } else {
                rest.len() - rest.trim_start().len()
            };
            if skipped == 0 {
                return at;
            }
            at += skipped;
        }
    }

    fn remember(&mut self, anchor: usize, node: &Node) {
        if anchor != 0 {
            self.anchors.insert(anchor, node.clone());
        }
    }

    fn push(&mut self, node: Node) {
        match self.stack.last_mut() {
            None => self.root = Some(node),
            Some(Open::Seq { items, .. }) => items.push(node),
            Some(Open::Map { entries, pending_key, .. }) => match pending_key.take() {
                None => *pending_key = Some(node),
                Some(key) => entries.push((key, node)),
            },
        }
    }

    /// Reports every repeated scalar key of a finished mapping and keeps only its first entry.
    /// Small mappings are scanned; large ones (a world with thousands of parts) are indexed by
    /// key, borrowing the keys, so that this stays linear.
    fn drop_duplicate_keys(&mut self, entries: &mut Vec<(Node, Node)>) {
        fn key(e: &(Node, Node)) -> Option<&str> {
            match &e.0.value {
                Value::Scalar { text, .. } => Some(text.as_str()),
                _ => None,
            }
        }
        let mut duplicates: Vec<(usize, usize)> = Vec::new();
        if entries.len() <= 16 {
            for (i, e) in entries.iter().enumerate() {
                if let Some(k) = key(e)
                    && let Some(first) = entries[..i].iter().position(|f| key(f) == Some(k))
                {
                    duplicates.push((i, first));
                }
            }
        } else {
            let mut first_of: HashMap<&str, usize> = HashMap::with_capacity(entries.len());
            for (i, e) in entries.iter().enumerate() {
                if let Some(k) = key(e) {
                    let first = *first_of.entry(k).or_insert(i);
                    if first != i {
                        duplicates.push((i, first));
                    }
                }
            }
        }
        for &(i, first) in &duplicates {
            let text = key(&entries[i]).unwrap_or_default();
            self.diagnostics.push(
                Diagnostic::new(Code::DuplicateKey, entries[i].0.span, format!("duplicate key `{text}`"))
                    .label(entries[first].0.span, format!("`{text}` is first set here"))
                    .help("keep one of them")
                    .note("only the first value is used"),
            );
        }
        for &(i, _) in duplicates.iter().rev() {
            entries.remove(i);
        }
    }

    /// Where a scalar ends in the source, for the caret: a quoted one at its closing quote, a
    /// `|` or `>` one at the end of its first line, both within their first line.
    fn scalar_end(&self, start: usize, text: &str, style: ScalarStyle) -> usize {
        let rest = &self.source.text[start.min(self.source.text.len())..];
        let line = rest.split('\n').next().unwrap_or("");
        match style {
            ScalarStyle::SingleQuoted | ScalarStyle::DoubleQuoted => {
                let quote = line.chars().next().unwrap_or('"');
                return start + line[quote.len_utf8().min(line.len())..].find(quote).map_or(line.len(), |i| i + 2);
            }
            ScalarStyle::Literal | ScalarStyle::Folded => return start + line.trim_end().len().max(1),
            ScalarStyle::Plain => {}
        }
        if !text.is_empty() && rest.starts_with(text) {
            return start + text.len();
        }
        start + line.find([',', ']', '}', '#']).unwrap_or(line.len()).max(usize::from(!line.is_empty()))
    }
}

fn count_nodes(node: &Node) -> usize {
    1 + match &node.value {
        Value::Scalar { .. } => 0,
        Value::Seq(items) => items.iter().map(count_nodes).sum(),
        Value::Map(entries) => entries.iter().map(|(k, v)| count_nodes(k) + count_nodes(v)).sum(),
    }
}

/// Where a value sits in its file, for messages: `planes.Top.normal`, `grasps[2].width`.
/// Built for free as readers descend and turned into text only when a message needs it.
#[derive(Clone, Copy, Debug)]
pub enum KeyPath<'a> {
    /// The whole file, named in words ("part file").
    File(&'a str),
    Key(&'a KeyPath<'a>, &'a str),
    Index(&'a KeyPath<'a>, usize),
}

impl<'a> KeyPath<'a> {
    pub fn key(&'a self, key: &'a str) -> KeyPath<'a> {
        KeyPath::Key(self, key)
    }

    pub fn index(&'a self, index: usize) -> KeyPath<'a> {
        KeyPath::Index(self, index)
    }

    /// How a message names it: "the part file", or the key path in backticks.
    fn subject(&self) -> String {
        match self {
            KeyPath::File(what) => format!("the {what}"),
            _ => format!("`{self}`"),
        }
    }
}

impl std::fmt::Display for KeyPath<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            KeyPath::File(what) => write!(f, "{what}"),
            KeyPath::Key(KeyPath::File(_), key) => write!(f, "{key}"),
            KeyPath::Key(parent, key) => write!(f, "{parent}.{key}"),
            KeyPath::Index(parent, index) => write!(f, "{parent}[{index}]"),
        }
    }
}

/// A mapping with its allowed keys checked.
pub struct Mapping<'n> {
    entries: &'n [(Node, Node)],
    pub span: Span,
}

impl<'n> Mapping<'n> {
    pub fn get(&self, key: &str) -> Option<&'n Node> {
        self.entries.iter().find(|(k, _)| key_text(k) == Some(key)).map(|(_, v)| v)
    }

    pub fn key_span(&self, key: &str) -> Option<Span> {
        self.entries.iter().find(|(k, _)| key_text(k) == Some(key)).map(|(k, _)| k.span)
    }

    /// Entries with string keys, in file order.
    pub fn entries(&self) -> impl Iterator<Item = (&'n str, Span, &'n Node)> + '_ {
        self.entries.iter().filter_map(|(k, v)| key_text(k).map(|t| (t, k.span, v)))
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

fn key_text(node: &Node) -> Option<&str> {
    match &node.value {
        Value::Scalar { text, .. } => Some(text),
        _ => None,
    }
}

/// Which finite numbers a key takes, for [`Reader::number_in`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Accepts {
    /// Greater than zero.
    Positive,
    /// Zero or more.
    NonNegative,
    /// From the first to the second, both included.
    Between(f64, f64),
}

impl Accepts {
    pub fn contains(self, v: f64) -> bool {
        match self {
            Accepts::Positive => v > 0.0,
            Accepts::NonNegative => v >= 0.0,
            Accepts::Between(lo, hi) => (lo..=hi).contains(&v),
        }
    }
}

/// Reads typed values out of nodes, collecting diagnostics. `path` arguments name the key in
/// messages, like `planes.Top.normal`.
pub struct Reader<'d> {
    pub diagnostics: &'d mut Vec<Diagnostic>,
}

impl Reader<'_> {
    pub fn push(&mut self, diagnostic: Diagnostic) {
        self.diagnostics.push(diagnostic);
    }

    fn schema(&mut self, span: Span, message: String, help: String) {
        self.push(Diagnostic::new(Code::Schema, span, message).help(help));
    }

    /// A mapping whose keys are all among `allowed` (unknown keys are reported with a
    /// suggestion) and which has every key of `required` (missing keys are reported at `at`).
    pub fn mapping<'n>(
        &mut self,
        node: &'n Node,
        path: &KeyPath,
        allowed: &[&str],
        required: &[&str],
    ) -> Option<Mapping<'n>> {
        let subject = path.subject();

        let Value::Map(entries) = &node.value else {
            let keys: Vec<String> = required.iter().map(|k| format!("`{k}`")).collect();
            self.schema(
                node.span,
                format!("{subject} must be a mapping, found {}", node.kind_name()),
                if keys.is_empty() {
                    "write it as `{ key: value, ... }`".into()
                } else {
                    format!("give it the keys {}", keys.join(", "))
                },
            );
            return None;
        };
        let mapping = Mapping { entries, span: node.span };
        for (key, key_span, _) in mapping.entries() {
            if !allowed.is_empty() && !allowed.contains(&key) {
                let help = did_you_mean(key, allowed.iter().copied()).unwrap_or_else(|| {
                    format!(
                        "the keys of {subject} are {}",
                        allowed.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ")
                    )
                });
                self.schema(key_span, format!("unknown key `{key}` in {subject}"), help);
            }
        }
        for (key, _) in entries {
            if key_text(key).is_none() {
                self.schema(
                    key.span,
                    format!("keys of {subject} must be names"),
                    "write a plain name before the `:`".into(),
                );
            }
        }
        for key in required {
            if mapping.get(key).is_none() {
                let span = Span::new(node.span.file, node.span.start as usize, node.span.start as usize);
                self.schema(
                    span,
                    format!("{subject} is missing the key `{key}`"),
                    format!("add `{key}:` to {subject}"),
                );
            }
        }
        Some(mapping)
    }

    /// A list.
    pub fn list<'n>(&mut self, node: &'n Node, path: &KeyPath, what: &str) -> Option<&'n [Node]> {
        match &node.value {
            Value::Seq(items) => Some(items),
            _ => {
                self.schema(
                    node.span,
                    format!("`{path}` must be a list of {what}, found {}", node.kind_name()),
                    "write it as `[...]` or as lines starting with `- `".to_string(),
                );
                None
            }
        }
    }

    pub fn string(&mut self, node: &Node, path: &KeyPath) -> Option<String> {
        match &node.value {
            Value::Scalar { text, .. } if !node.is_null() => Some(text.clone()),
            _ => {
                self.schema(
                    node.span,
                    format!("`{path}` must be a name or a string, found {}", node.kind_name()),
                    "write a plain name or a string in quotes".into(),
                );
                None
            }
        }
    }

    /// A number in the base unit of `dim`.
    pub fn number(&mut self, node: &Node, path: &KeyPath, dim: Dimension) -> Option<f64> {
        self.quantity(node, path, dim).map_err(|d| self.push(d)).ok()
    }

    /// A number in the base unit of `dim`, or the diagnostic saying why the node is none.
    fn quantity(&self, node: &Node, path: &KeyPath, dim: Dimension) -> Result<f64, Diagnostic> {
        let Value::Scalar { text, .. } = &node.value else {
            return Err(Diagnostic::new(
                Code::Schema,
                node.span,
                format!("`{path}` must be a number, found {}", node.kind_name()),
            )
            .help(QuantityError::NotANumber.help(dim)));
        };
        parse_quantity(text, dim).map_err(|e| {
            let code = match e {
                QuantityError::NotANumber => Code::Schema,
                QuantityError::NotFinite => Code::NotFinite,
                QuantityError::UnknownUnit { .. } | QuantityError::WrongDimension { .. } => Code::BadUnit,
            };
            let message = match &e {
                QuantityError::NotANumber if node.is_null() => format!("`{path}` has no value"),
                QuantityError::NotANumber => format!("`{path}` must be a number, found `{text}`"),
                QuantityError::NotFinite => format!("`{path}` is not a finite number: `{text}`"),
                other => format!("`{path}`: {other}"),
            };
            Diagnostic::new(code, node.span, message).help(e.help(dim))
        })
    }

    /// A positive number in the base unit of `dim`.
    pub fn positive(&mut self, node: &Node, path: &KeyPath, dim: Dimension) -> Option<f64> {
        let v = self.number(node, path, dim)?;
        self.within(node, path, v, Accepts::Positive, "sizes, widths and masses are greater than zero")
    }

    /// A number in the base unit of `dim` that `accepts` allows. `help` says what the key
    /// means, the values it takes and its default; it is the help line of a value out of
    /// range, and a second one under a value that is no finite number.
    pub fn number_in(
        &mut self,
        node: &Node,
        path: &KeyPath,
        dim: Dimension,
        accepts: Accepts,
        help: &str,
    ) -> Option<f64> {
        match self.quantity(node, path, dim) {
            Ok(v) => self.within(node, path, v, accepts, help),
            Err(d) => {
                self.push(d.help(help));
                None
            }
        }
    }

    /// [`Reader::number_in`] of an optional key: `default` where the file leaves it out.
    pub fn number_or(
        &mut self,
        node: Option<&Node>,
        path: &KeyPath,
        dim: Dimension,
        accepts: Accepts,
        default: f64,
        help: &str,
    ) -> Option<f64> {
        match node {
            None => Some(default),
            Some(n) => self.number_in(n, path, dim, accepts, help),
        }
    }

    fn within(&mut self, node: &Node, path: &KeyPath, v: f64, accepts: Accepts, help: &str) -> Option<f64> {
        if accepts.contains(v) {
            return Some(v);
        }
        let must = match accepts {
            Accepts::Positive => "must be positive".to_string(),
            Accepts::NonNegative => "must not be negative".to_string(),
            Accepts::Between(lo, hi) => format!("must be between {lo} and {hi}"),
        };
        self.push(Diagnostic::new(Code::InvalidValue, node.span, format!("`{path}` {must}, found {v}")).help(help));
        None
    }

    /// A list of exactly `N` numbers.
    pub fn numbers<const N: usize>(&mut self, node: &Node, path: &KeyPath, dim: Dimension) -> Option<[f64; N]> {
        let example = match N {
            2 => "[x, y]",
            _ => "[x, y, z]",
        };
        let Value::Seq(items) = &node.value else {
            self.schema(
                node.span,
                format!("`{path}` must be a list of {N} numbers, found {}", node.kind_name()),
                format!("write it as `{example}`"),
            );
            return None;
        };
        if items.len() != N {
            self.schema(
                node.span,
                format!("`{path}` must have {N} numbers, found {}", items.len()),
                format!("write it as `{example}`"),
            );
            return None;
        }
        let mut out = [0.0; N];
        let mut ok = true;
        for (i, item) in items.iter().enumerate() {
            match self.number(item, &path.index(i), dim) {
                Some(v) => out[i] = v,
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    pub fn point(&mut self, node: &Node, path: &KeyPath) -> Option<Pt3> {
        self.numbers::<3>(node, path, Dimension::Length).map(|[x, y, z]| Pt3::new(x, y, z))
    }

    /// A direction: zero length is an error, a length other than one is normalized with a
    /// warning.
    pub fn direction(&mut self, node: &Node, path: &KeyPath) -> Option<Dir3> {
        let [x, y, z] = self.numbers::<3>(node, path, Dimension::Unitless)?;
        let v = Vec3::new(x, y, z);
        let norm = v.norm();
        if norm < 1e-9 {
            self.push(
                Diagnostic::new(Code::Degenerate, node.span, format!("`{path}` has zero length"))
                    .help("a direction needs at least one non-zero component, like `[0, 0, 1]`"),
            );
            return None;
        }
        if (norm - 1.0).abs() > 1e-6 {
            self.push(
                Diagnostic::new(
                    Code::Normalized,
                    node.span,
                    format!("`{path}` has length {norm:.4}, not 1; it was normalized"),
                )
                .help("write unit-length directions to silence this warning"),
            );
        }
        Some(Dir3::new_normalize(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::SourceMap;
    use std::path::Path;

    fn parse_text(text: &str) -> (SourceMap, Option<Node>, Vec<Diagnostic>) {
        let mut sources = SourceMap::new();
        let file = sources.add(Path::new("t.yaml"), text.to_string());
        let (node, diags) = parse(file, sources.get(file));
        (sources, node, diags)
    }

    #[test]
    fn spans_point_at_values() {
        let text = "name: knob\nplanes:\n  Top: { normal: [0, 0, 1], point: [0, 0, 0.01] }\n";
        let (sources, node, diags) = parse_text(text);
        assert!(diags.is_empty());
        let node = node.unwrap();
        let mut diagnostics = Vec::new();
        let mut r = Reader { diagnostics: &mut diagnostics };
        let file = KeyPath::File("part file");
        let top = r.mapping(&node, &file, &[], &[]).unwrap();
        let planes_path = file.key("planes");
        let planes = r.mapping(top.get("planes").unwrap(), &planes_path, &[], &[]).unwrap();
        let top_path = planes_path.key("Top");
        assert_eq!(top_path.key("normal").to_string(), "planes.Top.normal");
        assert_eq!(planes_path.index(2).to_string(), "planes[2]");
        let plane = r.mapping(planes.get("Top").unwrap(), &top_path, &["normal", "point"], &[]).unwrap();
        let normal = plane.get("normal").unwrap();
        assert_eq!(&text[normal.span.range()], "[0, 0, 1]");
        let file = sources.get(normal.span.file);
        assert_eq!(file.line_col(normal.span.start as usize).line, 3);
        let z = match &normal.value {
            Value::Seq(items) => items[2].span,
            _ => unreachable!(),
        };
        assert_eq!(&text[z.range()], "1");
    }

    #[test]
    fn duplicate_keys_are_reported_with_both_lines() {
        let (_, node, diags) = parse_text("a: 1\nb: 2\na: 3\n");
        assert!(node.is_some());
        assert_eq!(diags.len(), 1);
        assert_eq!(diags[0].code, Code::DuplicateKey);
        // The repeat is the diagnostic's place, the first setting its label.
        assert_eq!(diags[0].span.map(|s| s.start), Some(10));
        assert_eq!(diags[0].labels.len(), 1);
        assert_eq!(diags[0].labels[0].span.start, 0);
        assert!(diags[0].labels[0].message.contains("first set here"), "{:?}", diags[0].labels);
    }

    #[test]
    fn syntax_errors_and_empty_files() {
        let (_, node, diags) = parse_text("a: [1, 2\nb: 3\n");
        assert!(node.is_none());
        assert_eq!(diags[0].code, Code::YamlSyntax);
        let (_, node, diags) = parse_text("");
        assert!(node.is_none());
        assert_eq!(diags[0].code, Code::YamlSyntax);
    }

    #[test]
    fn aliases_expand_and_are_bounded() {
        let (_, node, diags) = parse_text("a: &v [1, 2, 3]\nb: *v\n");
        assert!(diags.is_empty());
        assert!(
            matches!(node.unwrap().value, Value::Map(ref e) if matches!(e[1].1.value, Value::Seq(ref s) if s.len() == 3))
        );
        let mut bomb = String::from("a: &a [x, x, x, x, x, x, x, x, x, x]\n");
        for i in 0..8 {
            let prev = if i == 0 { "a".to_string() } else { format!("l{}", i - 1) };
            bomb.push_str(&format!("l{i}: &l{i} [*{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}]\n"));
        }
        let (_, node, diags) = parse_text(&bomb);
        assert!(node.is_none());
        assert!(diags[0].message.contains("million"));
    }

    /// The entry of `key` in a parsed mapping.
    fn value<'n>(node: &'n Node, key: &str) -> &'n Node {
        match &node.value {
            Value::Map(entries) => entries.iter().find(|(k, _)| key_text(k) == Some(key)).map(|(_, v)| v).unwrap(),
            _ => panic!("not a mapping"),
        }
    }

    #[test]
    fn spans_are_bytes_in_non_ascii_text() {
        // The parser counts columns in characters; spans are byte offsets.
        let text = "näme: \"knöb\"\n# ünïcode\nplänes: { Töp: [0, 0, 1], Bäck: 'x' }\n";
        let (_, node, diags) = parse_text(text);
        assert!(diags.is_empty());
        let node = node.unwrap();
        assert_eq!(&text[value(&node, "näme").span.range()], "\"knöb\"");
        let planes = value(&node, "plänes");
        assert_eq!(&text[planes.span.range()], "{ Töp: [0, 0, 1], Bäck: 'x' }");
        assert_eq!(&text[value(planes, "Töp").span.range()], "[0, 0, 1]");
        assert_eq!(&text[value(planes, "Bäck").span.range()], "'x'");
    }

    #[test]
    fn anchored_and_tagged_nodes_span_the_node_itself() {
        let text = "a: &v [1, 2]\nb: !!str 12\nc: &m\n  d: 1\nl: !!seq\n  - x\n";
        let (_, node, diags) = parse_text(text);
        assert!(diags.is_empty());
        let node = node.unwrap();
        assert_eq!(&text[value(&node, "a").span.range()], "[1, 2]");
        let b = value(&node, "b");
        assert_eq!(&text[b.span.range()], "12");
        assert!(matches!(&b.value, Value::Scalar { quoted: false, .. }), "a tag does not make a string");
        assert_eq!(&text[value(&node, "c").span.range()], "d: 1");
        assert_eq!(&text[value(&node, "l").span.range()], "- x");
    }

    #[test]
    fn an_empty_value_is_placed_where_what_follows_begins() {
        let text = "a:\nb: 1\nl:\n  -\n  - x\nz:";
        let (_, node, diags) = parse_text(text);
        assert!(diags.is_empty());
        let node = node.unwrap();
        let a = value(&node, "a");
        assert!(a.is_null());
        assert_eq!(a.span.start as usize, text.find("b:").unwrap());
        let Value::Seq(items) = &value(&node, "l").value else { panic!("a list") };
        assert!(items[0].is_null());
        assert_eq!(items[0].span.start as usize, text.find('x').unwrap());
        assert_eq!(value(&node, "z").span.start as usize, text.len());
        // In brackets it stays at its `:`.
        let (_, node, _) = parse_text("m: { k: , j: 1 }\n");
        assert_eq!(value(value(&node.unwrap(), "m"), "k").span.start, 6);
    }

    #[test]
    fn block_scalars_begin_at_their_text() {
        let text = "a: |\n  line one\n  line two\nb: >-\n  folded\n";
        let (_, node, diags) = parse_text(text);
        assert!(diags.is_empty());
        let node = node.unwrap();
        let a = value(&node, "a");
        assert_eq!(a.span.start as usize, text.find("line one").unwrap());
        assert!(matches!(&a.value, Value::Scalar { text, quoted: true } if text == "line one\nline two\n"));
        assert_eq!(&text[a.span.range()], "line one");
        assert_eq!(value(&node, "b").span.start as usize, text.find("folded").unwrap());
        // Text that begins with a character of several bytes.
        let (_, node, _) = parse_text("a: |\n  über\n");
        assert_eq!(value(&node.unwrap(), "a").span.range(), 7..12);
    }

    #[test]
    fn a_second_document_and_deep_nesting_are_errors_at_their_place() {
        let text = "a: 1\n---\nb: 2\n";
        let (_, node, diags) = parse_text(text);
        assert!(node.is_none());
        assert_eq!(diags[0].message, "a second YAML document in one file");
        assert_eq!(&text[diags[0].span.unwrap().range()], "---");
        let deep = format!("x: {}{}\n", "[".repeat(MAX_DEPTH + 5), "]".repeat(MAX_DEPTH + 5));
        let (_, node, diags) = parse_text(&deep);
        assert!(node.is_none());
        assert!(diags[0].message.contains("nest more than 200 levels"), "{}", diags[0].message);
        // The top mapping is the first level.
        assert_eq!(diags[0].span.unwrap().start as usize, 3 + MAX_DEPTH - 1);
    }

    #[test]
    fn syntax_errors_point_at_their_line() {
        let text = "name: x\nplanes: { a: [1, 2 }\nmass: 1\n";
        let (sources, node, diags) = parse_text(text);
        assert!(node.is_none());
        assert_eq!(diags.len(), 1);
        assert!(diags[0].message.starts_with("this is not valid YAML: "), "{}", diags[0].message);
        let span = diags[0].span.unwrap();
        assert_eq!(sources.get(span.file).line_col(span.start as usize).line, 2);
    }

    #[test]
    fn directions_are_checked_and_normalized() {
        let (_, node, _) = parse_text("z: [0, 0, 0]\nn: [0, 0, 2]\nq: [0, .nan, 1]\n");
        let node = node.unwrap();
        let mut diagnostics = Vec::new();
        let mut r = Reader { diagnostics: &mut diagnostics };
        let m = r.mapping(&node, &KeyPath::File("t"), &[], &[]).unwrap();
        assert!(r.direction(m.get("z").unwrap(), &KeyPath::File("z")).is_none());
        let n = r.direction(m.get("n").unwrap(), &KeyPath::File("n")).unwrap();
        assert!((n.z - 1.0).abs() < 1e-12);
        assert!(r.direction(m.get("q").unwrap(), &KeyPath::File("q")).is_none());
        let codes: Vec<Code> = diagnostics.iter().map(|d| d.code).collect();
        assert_eq!(codes, vec![Code::Degenerate, Code::Normalized, Code::NotFinite]);
    }

    #[test]
    fn numbers_in_a_range_say_the_range_also_when_they_are_no_numbers() {
        let (_, node, _) = parse_text("a: 0.4\nb: -0.2\nc: 1.5\nd: .nan\ne: high\nf: 0\ng: 1\n");
        let node = node.unwrap();
        let mut diagnostics = Vec::new();
        let mut r = Reader { diagnostics: &mut diagnostics };
        let m = r.mapping(&node, &KeyPath::File("t"), &[], &[]).unwrap();
        let mut read = |key: &str, accepts| {
            r.number_in(m.get(key).unwrap(), &KeyPath::File("t").key(key), Dimension::Unitless, accepts, "from 0 to 1")
        };
        assert_eq!(read("a", Accepts::Between(0.0, 1.0)), Some(0.4));
        assert_eq!(read("b", Accepts::NonNegative), None);
        assert_eq!(read("c", Accepts::Between(0.0, 1.0)), None);
        assert_eq!(read("d", Accepts::NonNegative), None);
        assert_eq!(read("e", Accepts::NonNegative), None);
        assert_eq!(read("f", Accepts::Positive), None);
        assert_eq!(read("f", Accepts::NonNegative), Some(0.0));
        assert_eq!(read("g", Accepts::Between(0.0, 1.0)), Some(1.0));
        let codes: Vec<Code> = diagnostics.iter().map(|d| d.code).collect();
        assert_eq!(codes, [Code::InvalidValue, Code::InvalidValue, Code::NotFinite, Code::Schema, Code::InvalidValue]);
        assert_eq!(diagnostics[0].message, "`b` must not be negative, found -0.2");
        assert_eq!(diagnostics[1].message, "`c` must be between 0 and 1, found 1.5");
        assert_eq!(diagnostics[4].message, "`f` must be positive, found 0");
        assert!(diagnostics.iter().all(|d| d.help.last().is_some_and(|h| h == "from 0 to 1")), "{diagnostics:?}");
        assert_eq!(diagnostics[2].help.len(), 2, "the finite-number help, then the range");
    }
}
