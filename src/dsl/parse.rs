//! From text to [`Program`]: the pest grammar driven one statement at a time, so that a file
//! with several mistakes reports all of them. pest types never leave this file.

use super::ast::*;
use crate::diag::{Code, Diagnostic, FileId, Span, did_you_mean};
use pest::Parser as _;
use pest::iterators::Pair;

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/asm.pest"]
struct AsmParser;

/// Words that start a statement, in the order users read them in help lines.
const STATEMENT_KEYWORDS: &[&str] = &["library", "world", "robot", "part", "object", "P.R", "P.I", "P.U", "P.T"];

/// All reserved words.
pub const KEYWORDS: &[&str] = &[
    "assembly", "library", "world", "robot", "default", "part", "object", "P.R", "P.I", "P.U", "P.T", "rest", "into",
    "keep", "lift", "unknown", "cylinder",
];

/// Whether `text` can stand as a name in a program (a part, plane or feature name):
/// `[A-Za-z_][A-Za-z0-9_]*` and not a keyword.
pub fn is_name(text: &str) -> bool {
    let mut chars = text.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !KEYWORDS.contains(&text)
}

/// Parses a whole program, returning every syntax error when there is any.
pub fn parse(file: FileId, text: &str) -> Result<Program, Vec<Diagnostic>> {
    Driver { file, text, diagnostics: Vec::new() }.run()
}

/// Whether the grammar's `program` rule alone accepts the text. The statement-wise driver
/// must agree with it; tests hold both to that.
pub fn grammar_accepts(text: &str) -> bool {
    AsmParser::parse(Rule::program, text).is_ok()
}

struct Driver<'t> {
    file: FileId,
    text: &'t str,
    diagnostics: Vec<Diagnostic>,
}

/// What the parser was reading when it failed, for the help line.
#[derive(Clone, Copy)]
enum Context {
    Header,
    Statement,
}

impl<'t> Driver<'t> {
    fn run(mut self) -> Result<Program, Vec<Diagnostic>> {
        let text = self.text;
        let mut pos = skip_trivia(text, 0);
        let header_start = pos;
        let name = match AsmParser::parse(Rule::header, &text[pos..]) {
            Ok(mut pairs) => {
                let header = pairs.next().expect("header pair");
                let end = pos + header.as_span().end();
                let name =
                    header.into_inner().find(|p| p.as_rule() == Rule::assembly_name).map(|p| self.ident(&p, pos));
                pos = end;
                name
            }
            Err(error) => {
                let at = self.report(&error, pos, Context::Header);
                pos = resync(text, at, pos);
                None
            }
        };

        let mut items = Vec::new();
        let mut closed = false;
        loop {
            pos = skip_trivia(text, pos);
            if pos >= text.len() {
                break;
            }
            if text[pos..].starts_with('}') {
                closed = true;
                pos += 1;
                break;
            }
            match AsmParser::parse(Rule::statement, &text[pos..]) {
                Ok(mut pairs) => {
                    let pair = pairs.next().expect("statement pair");
                    let end = pos + pair.as_span().end();
                    items.push(self.statement(pair, pos));
                    pos = end;
                }
                Err(error) => {
                    let at = self.report(&error, pos, Context::Statement);
                    pos = resync(text, at, pos);
                }
            }
        }

        let last_token_end = text.trim_end().len();
        let end_of_file = Span::new(self.file, last_token_end, last_token_end);
        if !closed && name.is_some() {
            self.diagnostics.push(
                Diagnostic::new(
                    Code::Syntax,
                    end_of_file,
                    "expected `}` to close the assembly block, found end of file",
                )
                .help("add `}` after the last statement"),
            );
        } else {
            let rest = skip_trivia(text, pos);
            if rest < text.len() {
                let found = token_at(text, rest);
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::Syntax,
                        Span::new(self.file, rest, rest + found.len),
                        format!("unexpected {} after the closing `}}` of the assembly", found.describe(text, rest)),
                    )
                    .help("a file holds exactly one `assembly NAME { ... }` block; move this inside it or delete it"),
                );
            }
        }

        match name {
            Some(name) if self.diagnostics.is_empty() => {
                Ok(Program { name, items, span: Span::new(self.file, header_start, text.len()) })
            }
            _ => Err(self.diagnostics),
        }
    }

    /// Records a syntax error and returns the byte offset in the file where it is.
    fn report(&mut self, error: &pest::error::Error<Rule>, offset: usize, context: Context) -> usize {
        let at = offset
            + match error.location {
                pest::error::InputLocation::Pos(p) => p,
                pest::error::InputLocation::Span((s, _)) => s,
            };
        let found = token_at(self.text, at);
        let span = Span::new(self.file, at, at + found.len);
        let mut expected: Vec<&'static str> = match &error.variant {
            pest::error::ErrorVariant::ParsingError { positives, .. } => {
                positives.iter().filter_map(|r| expected_phrase(*r)).collect()
            }
            pest::error::ErrorVariant::CustomError { .. } => Vec::new(),
        };
        expected.dedup();
        let statement_start = at == offset && matches!(context, Context::Statement);
        let unterminated =
            found.kind == TokenKind::Str && (found.len == 1 || !found.text(self.text, at).ends_with('"'));
        let message = if unterminated {
            "this string is never closed: a string ends with `\"` on the same line".to_string()
        } else if let pest::error::ErrorVariant::CustomError { message } = &error.variant {
            format!("the parser gave up here: {message}")
        } else if statement_start {
            format!("expected a statement or `}}`, found {}", found.describe(self.text, at))
        } else if expected.is_empty() {
            format!("unexpected {}", found.describe(self.text, at))
        } else {
            format!("expected {}, found {}", join_alternatives(&expected), found.describe(self.text, at))
        };
        let mut diagnostic = Diagnostic::new(Code::Syntax, span, message);
        let word = found.text(self.text, at);
        let mut suggested = false;
        if statement_start || matches!(context, Context::Header) && at == offset {
            let candidates = STATEMENT_KEYWORDS.iter().copied().chain(["assembly"]);
            if let Some(hint) = did_you_mean(word, candidates) {
                diagnostic = diagnostic.help(hint);
                suggested = true;
            }
        }
        let usage = match context {
            Context::Header => "a program starts with `assembly NAME {` and ends with `}`".to_string(),
            Context::Statement if statement_start && word == "keep" => {
                "`keep` is followed by one or more planes like `panel.Front`, separated by commas".to_string()
            }
            Context::Statement if statement_start && word == "lift" => {
                "`lift` is followed by a length like `10cm`".to_string()
            }
            Context::Statement
                if statement_start && !suggested && found.kind == TokenKind::Word && word.contains('.') =>
            {
                "separate the planes of a `keep` list with commas: `keep a.Top, b.Front`".to_string()
            }
            Context::Statement if statement_start && found.kind == TokenKind::Number => {
                format!("a step label is a number and a dot: `{}. P.R ...`", word.trim_end_matches('.'))
            }
            Context::Statement if statement_start => format!(
                "statements start with one of {}",
                STATEMENT_KEYWORDS.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ")
            ),
            Context::Statement => usage_of(statement_keyword(self.text, offset)),
        };
        diagnostic = diagnostic.help(usage);
        if found.is_keyword && !statement_start && !STATEMENT_KEYWORDS.contains(&word) {
            diagnostic = diagnostic.note(format!("`{word}` is a reserved word and cannot be used as a name"));
        }
        self.diagnostics.push(diagnostic);
        at
    }

    fn span(&self, pair: &Pair<Rule>, offset: usize) -> Span {
        let s = pair.as_span();
        Span::new(self.file, offset + s.start(), offset + s.end())
    }

    fn ident(&self, pair: &Pair<Rule>, offset: usize) -> Ident {
        Ident { text: pair.as_str().to_string(), span: self.span(pair, offset) }
    }

    fn string(&self, pair: Pair<Rule>, offset: usize) -> StrLit {
        let span = self.span(&pair, offset);
        let raw = pair.into_inner().next().map_or("", |p| p.as_str());
        StrLit { value: raw.replace("\\\"", "\"").replace("\\\\", "\\"), span }
    }

    fn statement(&self, pair: Pair<Rule>, offset: usize) -> Item {
        let span = self.span(&pair, offset);
        let inner = pair.into_inner().next().expect("statement has one alternative");
        let rule = inner.as_rule();
        let mut parts = named(inner);
        match rule {
            Rule::library_stmt => Item::Library { path: self.string(parts.remove(0), offset), span },
            Rule::world_stmt => Item::World { path: self.string(parts.remove(0), offset), span },
            Rule::robot_stmt => {
                let arg = parts.remove(0);
                let robot = match arg.as_rule() {
                    Rule::string => RobotSpec::File(self.string(arg, offset)),
                    _ => RobotSpec::Default,
                };
                Item::Robot { robot, span }
            }
            Rule::part_stmt => {
                Item::Part { name: self.ident(&parts[0], offset), type_name: self.ident(&parts[1], offset), span }
            }
            Rule::object_stmt => {
                let kind_pair = &parts[1];
                let kind = match kind_pair.as_str() {
                    "cylinder" => ObjectKind::Cylinder,
                    _ => ObjectKind::Unknown,
                };
                Item::Object {
                    name: self.ident(&parts[0], offset),
                    kind,
                    kind_span: self.span(kind_pair, offset),
                    span,
                }
            }
            Rule::step => Item::Step(self.step(parts, span, offset)),
            other => unreachable!("statement alternative {other:?}"),
        }
    }

    fn step(&self, parts: Vec<Pair<Rule>>, span: Span, offset: usize) -> Step {
        let mut parts = parts.into_iter().peekable();
        let label = parts.next_if(|p| p.as_rule() == Rule::label).map(|p| {
            let digits = p.clone().into_inner().next().map_or("", |d| d.as_str()).to_string();
            Label { digits, span: self.span(&p, offset) }
        });
        let body = parts.next().expect("step has a skill");
        let rule = body.as_rule();
        let keyword_span = body.clone().into_inner().next().map_or(span, |k| self.span(&k, offset));
        let args = named(body);
        let keep = |args: &[Pair<Rule>]| -> Vec<Ref> {
            args.iter()
                .filter(|p| p.as_rule() == Rule::keep)
                .flat_map(|k| named(k.clone()))
                .map(|r| self.reference(r, offset))
                .collect()
        };
        let lift = |args: &[Pair<Rule>]| -> Option<Quantity> {
            args.iter().find(|p| p.as_rule() == Rule::lift).map(|l| {
                let q = named(l.clone()).remove(0);
                let qspan = self.span(&q, offset);
                let mut inner = q.into_inner();
                let number = inner.next().map_or("", |n| n.as_str()).to_string();
                let unit = inner.next().map(|u| u.as_str().to_string());
                Quantity { number, unit, span: qspan }
            })
        };
        let op = match rule {
            Rule::reconfigure => StepOp::Reconfigure {
                node: self.ident(&args[0], offset),
                plane: self.ident(&args[1], offset),
                keep: keep(&args),
            },
            Rule::insert => StepOp::Insert {
                inserted: self.reference(args[0].clone(), offset),
                base: self.reference(args[1].clone(), offset),
                result: self.ident(&args[2], offset),
                keep: keep(&args),
            },
            Rule::pick_unknown => StepOp::PickUnknown { object: self.ident(&args[0], offset), lift: lift(&args) },
            Rule::pick_tracked => StepOp::PickTracked { object: self.ident(&args[0], offset), lift: lift(&args) },
            other => unreachable!("step alternative {other:?}"),
        };
        Step { label, op, keyword_span, span }
    }

    fn reference(&self, pair: Pair<Rule>, offset: usize) -> Ref {
        let span = self.span(&pair, offset);
        let segments: Vec<Ident> = pair.into_inner().map(|p| self.ident(&p, offset)).collect();
        let mut it = segments.into_iter();
        let node = it.next().expect("a reference has a node");
        let second = it.next().expect("a reference has a name");
        match it.next() {
            Some(name) => Ref { node, part: Some(second), name, span },
            None => Ref { node, part: None, name: second, span },
        }
    }
}

/// The inner pairs that carry meaning: keywords and punctuation dropped.
fn named(pair: Pair<Rule>) -> Vec<Pair<Rule>> {
    pair.into_inner()
        .filter(|p| {
            !matches!(
                p.as_rule(),
                Rule::kw_library
                    | Rule::kw_world
                    | Rule::kw_robot
                    | Rule::kw_part
                    | Rule::kw_object
                    | Rule::kw_rest
                    | Rule::kw_into
                    | Rule::kw_keep
                    | Rule::kw_lift
                    | Rule::kw_pr
                    | Rule::kw_pi
                    | Rule::kw_pu
                    | Rule::kw_pt
                    | Rule::colon
                    | Rule::comma
                    | Rule::arrow
            )
        })
        .collect()
}

/// What a rule means to a user. `None` for rules that never stand alone in an error.
fn expected_phrase(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::kw_assembly => "`assembly`",
        Rule::assembly_name => "a name for the assembly",
        Rule::open => "`{`",
        Rule::close => "`}`",
        Rule::statement => "a statement",
        Rule::step => "a step",
        Rule::label => "a step label like `3.`",
        Rule::library_stmt | Rule::kw_library => "`library`",
        Rule::world_stmt | Rule::kw_world => "`world`",
        Rule::robot_stmt | Rule::kw_robot => "`robot`",
        Rule::part_stmt | Rule::kw_part => "`part`",
        Rule::object_stmt | Rule::kw_object => "`object`",
        Rule::reconfigure | Rule::kw_pr => "`P.R`",
        Rule::insert | Rule::kw_pi => "`P.I`",
        Rule::pick_unknown | Rule::kw_pu => "`P.U`",
        Rule::pick_tracked | Rule::kw_pt => "`P.T`",
        Rule::kw_default => "`default`",
        Rule::string => "a string in double quotes",
        Rule::part_name => "a name for the part",
        Rule::part_type => "a part type (a file name in the library, without `.yaml`)",
        Rule::object_name => "an object name",
        Rule::object_kind | Rule::kw_unknown | Rule::kw_cylinder => "`unknown` or `cylinder`",
        Rule::node_name => "a node name",
        Rule::plane_name => "a plane name like `Bottom`",
        Rule::new_name => "a name for the new node",
        Rule::feature_ref => "a feature like `case.speaker_slot`",
        Rule::plane_ref => "a plane like `panel.Front`",
        Rule::ref_segment => "a name after the `.`",
        Rule::kw_rest => "`rest`",
        Rule::kw_into => "`into`",
        Rule::arrow => "`->`",
        Rule::keep | Rule::kw_keep => "`keep`",
        Rule::lift | Rule::kw_lift => "`lift`",
        Rule::comma => "`,`",
        Rule::colon => "`:`",
        Rule::quantity | Rule::number => "a length like `10cm`",
        Rule::unit => "a unit",
        Rule::EOI => "end of file",
        _ => return None,
    })
}

fn join_alternatives(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} or {}", init.join(", "), last),
    }
}

/// The first word of the statement at `offset` (after an optional label), to pick its usage.
fn statement_keyword(text: &str, offset: usize) -> &str {
    let mut rest = &text[offset..];
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    if digits > 0 && rest[digits..].starts_with('.') {
        rest = rest[digits + 1..].trim_start();
    }
    let len = token_at(rest, 0).len;
    &rest[..len]
}

fn usage_of(keyword: &str) -> String {
    let usage = match keyword {
        "library" => "library \"DIR\"",
        "world" => "world \"FILE\"",
        "robot" => "robot default` or `robot \"FILE\"",
        "part" => "part NAME : TYPE",
        "object" => "object NAME : unknown` or `object NAME : cylinder",
        "P.R" => "P.R NODE rest PLANE [keep NODE.PLANE, ...]",
        "P.I" => "P.I NODE.FEATURE into NODE.FEATURE -> NEW [keep NODE.PLANE, ...]",
        "P.U" => "P.U NAME [lift LENGTH]",
        "P.T" => "P.T NAME [lift LENGTH]",
        _ => {
            return "steps are `P.R`, `P.I`, `P.U` or `P.T`, optionally after a label like `3.`".to_string();
        }
    };
    format!("write it as `{usage}`")
}

/// A rough token, for "found ..." and for resynchronizing after an error.
struct Token {
    len: usize,
    kind: TokenKind,
    is_keyword: bool,
}

#[derive(PartialEq)]
enum TokenKind {
    End,
    Word,
    Number,
    Str,
    Punct,
    Invalid,
}

impl Token {
    fn text<'a>(&self, text: &'a str, at: usize) -> &'a str {
        &text[at..at + self.len]
    }

    /// The token as a message shows it: "`rest`", "keyword `keep`", "end of file".
    fn describe(&self, text: &str, at: usize) -> String {
        let shown: String = self.text(text, at).chars().take(24).collect();
        match self.kind {
            TokenKind::End => "end of file".to_string(),
            TokenKind::Word if self.is_keyword => format!("keyword `{shown}`"),
            TokenKind::Str => "a string".to_string(),
            TokenKind::Invalid => match text[at..].chars().next().unwrap_or(' ') {
                '\n' | '\r' => "end of line".to_string(),
                c if c.is_whitespace() => "a space".to_string(),
                c => format!("character {c:?}"),
            },
            _ => format!("`{shown}`"),
        }
    }
}

fn token_at(text: &str, at: usize) -> Token {
    let rest = &text[at..];
    let Some(first) = rest.chars().next() else {
        return Token { len: 0, kind: TokenKind::End, is_keyword: false };
    };
    let word_char = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '.';
    let (len, kind) = if first.is_ascii_alphabetic() || first == '_' {
        (rest.find(|c: char| !word_char(c)).unwrap_or(rest.len()), TokenKind::Word)
    } else if first.is_ascii_digit() || (first == '-' && rest[1..].starts_with(|c: char| c.is_ascii_digit())) {
        let body = rest[1..].find(|c: char| !(c.is_ascii_alphanumeric() || c == '.')).map_or(rest.len(), |i| i + 1);
        (body, TokenKind::Number)
    } else if first == '"' {
        let close = rest[1..]
            .find(['"', '\n'])
            .map_or(rest.len(), |i| if rest[1 + i..].starts_with('"') { i + 2 } else { i + 1 });
        (close, TokenKind::Str)
    } else if rest.starts_with("->") {
        (2, TokenKind::Punct)
    } else if first.is_ascii_punctuation() {
        (1, TokenKind::Punct)
    } else {
        (first.len_utf8(), TokenKind::Invalid)
    };
    let word = rest[..len].trim_end_matches('.');
    let len = if kind == TokenKind::Word { word.len() } else { len };
    let is_keyword = kind == TokenKind::Word && KEYWORDS.contains(&word);
    Token { len, kind, is_keyword }
}

/// Skips whitespace and `//` comments.
fn skip_trivia(text: &str, mut pos: usize) -> usize {
    loop {
        let rest = &text[pos..];
        let trimmed = rest.trim_start_matches([' ', '\t', '\r', '\n']);
        pos += rest.len() - trimmed.len();
        if trimmed.starts_with("//") {
            pos += trimmed.find('\n').unwrap_or(trimmed.len());
        } else {
            return pos;
        }
    }
}

/// Where to resume after an error at `at` in the statement that began at `start`: the next
/// line that starts with a statement keyword or with a plain word (a misspelt keyword is
/// then reported too), or a `}`. Lines that start with `into`, `keep` or `->` continue the
/// broken statement and are skipped.
fn resync(text: &str, at: usize, start: usize) -> usize {
    let mut pos = at.max(start);
    let mut first_iteration = true;
    loop {
        pos = skip_trivia(text, pos);
        if pos >= text.len() {
            return text.len();
        }
        let rest = &text[pos..];
        if rest.starts_with('}') {
            return pos;
        }
        let token = token_at(text, pos);
        let line_start = text[..pos].rfind('\n').map_or(0, |i| i + 1);
        let first_on_line = text[line_start..pos].trim().is_empty();
        let at_statement = starts_statement(text, pos) || (token.kind == TokenKind::Word && !token.is_keyword);
        if at_statement && first_on_line && !(first_iteration && pos == start) {
            return pos;
        }
        first_iteration = false;
        pos += token.len.max(text[pos..].chars().next().map_or(1, char::len_utf8));
    }
}

fn starts_statement(text: &str, pos: usize) -> bool {
    let keyword = statement_keyword(text, pos);
    STATEMENT_KEYWORDS.contains(&keyword)
}
