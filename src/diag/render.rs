//! Compiler-style text (by annotate-snippets, the renderer rustc uses) and machine-readable
//! JSON for diagnostics.

use super::{Colors, Diagnostic, SourceFile, SourceMap, Span};
use annotate_snippets::{AnnotationKind, Element, Group, Level, Renderer, Snippet, normalize_untrusted_str};

/// Renders diagnostics the way rustc does, without colour: header, location, the source line
/// with a caret under the span and labelled carets under the other places, then `= help:` and
/// `= note:` lines. Diagnostics are separated by blank lines.
pub fn render_text(diagnostics: &[Diagnostic], sources: &SourceMap) -> String {
    render_text_with(diagnostics, sources, Colors::Plain)
}

/// [`render_text`] with the colours the caller resolved ([`super::ColorChoice::resolve`]).
pub fn render_text_with(diagnostics: &[Diagnostic], sources: &SourceMap, colors: Colors) -> String {
    let renderer = match colors {
        Colors::Plain => Renderer::plain(),
        // No hyperlinks: they are escape codes some terminals and pagers print raw.
        Colors::Ansi => Renderer::styled().hyperlink(false),
    };
    let mut out = String::new();
    for (i, d) in diagnostics.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(&render_one(&renderer, d, sources));
        out.push('\n');
    }
    out
}

fn render_one(renderer: &Renderer, d: &Diagnostic, sources: &SourceMap) -> String {
    let level = match d.severity() {
        super::Severity::Error => Level::ERROR,
        super::Severity::Warning => Level::WARNING,
    };
    // annotate-snippets cleans the title and the source lines of control characters, but
    // (in 0.12.18, whatever its documentation says) not labels, paths or messages. These quote
    // names from users' files, which could drive the terminal, so they are cleaned here.
    let marks: Vec<(Span, Option<String>)> = d
        .span
        .map(|s| (s, None))
        .into_iter()
        .chain(d.labels.iter().map(|l| (l.span, Some(normalize_untrusted_str(&l.message)))))
        .collect();
    let mut files: Vec<super::FileId> = Vec::new();
    for (span, _) in &marks {
        if !files.contains(&span.file) {
            files.push(span.file);
        }
    }
    let names: Vec<String> = files.iter().map(|f| normalize_untrusted_str(&sources.get(*f).name)).collect();
    let mut elements: Vec<Element> = Vec::new();
    for (file, name) in files.iter().zip(&names) {
        let source = sources.get(*file);
        let places: Vec<(Place, Option<&str>, bool)> = marks
            .iter()
            .enumerate()
            .filter(|(_, (span, _))| span.file == *file)
            .map(|(i, (span, label))| (Place::of(source, *span), label.as_deref(), i == 0 && d.span.is_some()))
            .collect();
        let first_line = places.iter().map(|(p, ..)| p.start_line).min().unwrap_or(1);
        let last_line = places.iter().map(|(p, ..)| p.end_line).max().unwrap_or(1);
        let window_start = source.offset_of(first_line, 1);
        let window = source.text[window_start..source.offset_of(last_line, usize::MAX)].trim_end_matches('\r');
        let annotations = places.iter().map(|(place, label, primary)| {
            let kind = if *primary { AnnotationKind::Primary } else { AnnotationKind::Context };
            let clip = |offset: usize| (offset - window_start).min(window.len());
            let range = clip(place.start)..clip(place.end);
            let annotation = kind.span(range);
            match label {
                Some(text) => annotation.label(*text),
                None => annotation,
            }
        });
        elements
            .push(Snippet::source(window).line_start(first_line).path(name.as_str()).annotations(annotations).into());
    }
    let help: Vec<String> = d.help.iter().map(|h| normalize_untrusted_str(h)).collect();
    let notes: Vec<String> = d.notes.iter().map(|n| normalize_untrusted_str(n)).collect();
    elements.extend(help.iter().map(|h| Level::HELP.message(h.as_str()).into()));
    elements.extend(notes.iter().map(|n| Level::NOTE.message(n.as_str()).into()));
    let group = Group::with_title(level.primary_title(d.message.as_str()).id(d.code.as_str())).elements(elements);
    renderer.render(&[group])
}

/// A span as it is shown: clamped to the text and to character boundaries, a place just past
/// a final newline moved to the end of the last line (where [`SourceFile::line_col`] reports
/// it and a reader looks for it), and trailing whitespace left out: a statement's span runs
/// on to the next line's indentation, which is nothing to underline.
struct Place {
    start: usize,
    end: usize,
    start_line: usize,
    end_line: usize,
}

impl Place {
    fn of(source: &SourceFile, span: Span) -> Place {
        let start = source.line_col(span.start as usize);
        let start_offset = source.offset_of(start.line, start.column);
        let end = source.line_col(span.end as usize);
        let end_offset = source.offset_of(end.line, end.column).max(start_offset);
        let end_offset = start_offset + source.text[start_offset..end_offset].trim_end().len();
        Place {
            start: start_offset,
            end: end_offset,
            start_line: start.line,
            end_line: source.line_col(end_offset).line,
        }
    }
}

#[derive(serde::Serialize)]
struct JsonDiagnostic<'a> {
    code: &'a str,
    severity: &'a str,
    message: &'a str,
    file: Option<&'a str>,
    line: Option<usize>,
    column: Option<usize>,
    end_line: Option<usize>,
    end_column: Option<usize>,
    help: String,
    notes: &'a [String],
    labels: Vec<JsonLabel<'a>>,
}

#[derive(serde::Serialize)]
struct JsonLabel<'a> {
    message: &'a str,
    file: &'a str,
    line: usize,
    column: usize,
    end_line: usize,
    end_column: usize,
}

/// Renders diagnostics as a JSON array, one object per diagnostic with code, severity,
/// message, file, 1-based line and column of the start, end line and column (exclusive), help
/// (lines joined by newlines), notes, and labels (the other places: message, file, line,
/// column, end line and end column). Positions are `null` for a diagnostic with no place.
pub fn render_json(diagnostics: &[Diagnostic], sources: &SourceMap) -> String {
    let items: Vec<JsonDiagnostic> = diagnostics
        .iter()
        .map(|d| {
            let place = d.span.map(|s| {
                let file = sources.get(s.file);
                (file.name.as_str(), file.line_col(s.start as usize), file.line_col(s.end as usize))
            });
            JsonDiagnostic {
                code: d.code.as_str(),
                severity: d.severity().as_str(),
                message: &d.message,
                file: place.map(|p| p.0),
                line: place.map(|p| p.1.line),
                column: place.map(|p| p.1.column),
                end_line: place.map(|p| p.2.line),
                end_column: place.map(|p| p.2.column),
                help: d.help.join("\n"),
                notes: &d.notes,
                labels: d
                    .labels
                    .iter()
                    .map(|l| {
                        let file = sources.get(l.span.file);
                        let (start, end) = (file.line_col(l.span.start as usize), file.line_col(l.span.end as usize));
                        JsonLabel {
                            message: &l.message,
                            file: &file.name,
                            line: start.line,
                            column: start.column,
                            end_line: end.line,
                            end_column: end.column,
                        }
                    })
                    .collect(),
            }
        })
        .collect();
    let lines: Vec<String> =
        items.iter().map(|item| serde_json::to_string(item).expect("diagnostics serialize")).collect();
    if lines.is_empty() { "[]\n".to_string() } else { format!("[\n  {}\n]\n", lines.join(",\n  ")) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::{Code, Diagnostic, Span};
    use std::path::Path;

    /// The span of the `n`-th occurrence of `word` in file `file` of `sources`.
    fn find(sources: &SourceMap, file: crate::diag::FileId, word: &str, n: usize) -> Span {
        let start = sources.get(file).text.match_indices(word).nth(n).expect("word in text").0;
        Span::new(file, start, start + word.len())
    }

    #[test]
    fn renders_like_the_issue_example() {
        let mut sources = SourceMap::new();
        let mut text = "\n".repeat(16);
        text.push_str("    P.I panel.back into body.top_slot -> radio\n");
        let file = sources.add(Path::new("programs/radio.asm"), text);
        let d = Diagnostic::new(
            Code::NotFacingUp,
            find(&sources, file, "top_slot", 0),
            "`body.top_slot` faces sideways while `body` rests on `Back`; inserts come from above",
        )
        .help("insert `P.R body rest Bottom` before this step");
        let expected = "\
error[E0006]: `body.top_slot` faces sideways while `body` rests on `Back`; inserts come from above
  --> programs/radio.asm:17:30
   |
17 |     P.I panel.back into body.top_slot -> radio
   |                              ^^^^^^^^
   |
   = help: insert `P.R body rest Bottom` before this step
";
        assert_eq!(render_text(&[d], &sources), expected);
    }

    #[test]
    fn tabs_multiline_spans_and_trailing_whitespace() {
        let mut sources = SourceMap::new();
        let file = sources.add(Path::new("t.asm"), "\tab cd\nef\n".into());
        let multiline = Diagnostic::new(Code::Syntax, Span::new(file, 4, 9), "m").help("h");
        let text = render_text(&[multiline], &sources);
        assert!(text.contains("1 |       ab cd\n  |  ________^\n2 | | ef\n  | |__^\n"), "{text}");
        // A span that runs on over the newline and the next line's indentation ends where
        // its text does.
        let indented = sources.add(Path::new("s.asm"), "\tab cd\n    gh\n".into());
        let statement = Diagnostic::new(Code::Syntax, Span::new(indented, 1, 10), "m").help("h");
        let text = render_text(&[statement], &sources);
        assert!(text.contains("1 |     ab cd\n  |     ^^^^^\n  |\n"), "{text}");
    }

    #[test]
    fn labels_point_at_the_other_places_in_any_file() {
        let mut sources = SourceMap::new();
        let program = sources.add(
            Path::new("p.asm"),
            "assembly a {\n    part knob_l : knob\n    part x : y\n    part knob_l : knob\n}\n".into(),
        );
        let world = sources.add(Path::new("w.yaml"), "parts:\n  x: { at: [1, 2] }\n".into());
        let twice = Diagnostic::new(Code::NameConflict, find(&sources, program, "knob_l", 1), "the name is used")
            .label(find(&sources, program, "knob_l", 0), "first introduced here")
            .help("rename it");
        let elsewhere = Diagnostic::new(Code::UnusedObject, find(&sources, program, "x", 0), "two files")
            .label(find(&sources, world, "[1, 2]", 0), "placed here")
            .help("h")
            .note("n");
        let expected = "\
error[E0003]: the name is used
 --> p.asm:4:10
  |
2 |     part knob_l : knob
  |          ------ first introduced here
3 |     part x : y
4 |     part knob_l : knob
  |          ^^^^^^
  |
  = help: rename it

warning[W0003]: two files
 --> p.asm:3:10
  |
3 |     part x : y
  |          ^
  |
 ::: w.yaml:2:12
  |
2 |   x: { at: [1, 2] }
  |            ------ placed here
  |
  = help: h
  = note: n
";
        assert_eq!(render_text(&[twice, elsewhere], &sources), expected);
    }

    #[test]
    fn unplaced_diagnostics_have_no_snippet() {
        let d = Diagnostic::unplaced(Code::ProgramStructure, "cannot read `x.asm`: it does not exist")
            .help("check the path")
            .note("n");
        let expected = "\
error[E0004]: cannot read `x.asm`: it does not exist
 |
 = help: check the path
 = note: n
";
        assert_eq!(render_text(&[d], &SourceMap::new()), expected);
    }

    /// Control characters from a user's files (in the source line, a name quoted in a
    /// message, a label, a help line, a file name) never reach the terminal as themselves.
    #[test]
    fn control_characters_are_shown_not_sent() {
        let mut sources = SourceMap::new();
        let file = sources.add(Path::new("bell\x07.asm"), "part \x1b[2Jx : y\r\n".into());
        let at = find(&sources, file, "x", 0);
        let d = Diagnostic::new(Code::UnknownName, at, "unknown `\x1b[2Jx`")
            .label(Span::new(file, 0, 4), "label \x1b]8;;")
            .help("help \x08")
            .note("note \x00");
        let text = render_text(&[d], &sources);
        assert!(!text.chars().any(|c| c.is_control() && c != '\n'), "{text:?}");
        assert!(text.contains("part ␛[2Jx : y\n"), "{text}");
        assert!(text.contains("unknown `␛[2Jx`") && text.contains("bell␇.asm"), "{text}");
    }

    #[test]
    fn places_past_the_text_or_inside_a_character_are_clamped() {
        let mut sources = SourceMap::new();
        let file = sources.add(Path::new("u.asm"), "é€x\n".into());
        let empty = sources.add(Path::new("e.asm"), String::new());
        let inside = Diagnostic::new(Code::Syntax, Span::new(file, 1, 4), "inside").help("h");
        let past = Diagnostic::new(Code::Syntax, Span::new(file, 100, 200), "past").help("h");
        let nothing = Diagnostic::new(Code::Syntax, Span::new(empty, 0, 0), "empty").help("h");
        let text = render_text(&[inside, past, nothing], &sources);
        assert!(text.contains("--> u.asm:1:1\n  |\n1 | é€x\n  | ^\n"), "{text}");
        assert!(text.contains("--> u.asm:1:4\n  |\n1 | é€x\n  |    ^\n"), "{text}");
        assert!(text.contains("--> e.asm:1:1\n  |\n1 |\n  | ^\n"), "{text}");
    }

    /// Colour only adds escape codes: without them the text is the plain rendering.
    #[test]
    fn colour_is_plain_text_plus_escape_codes() {
        let mut sources = SourceMap::new();
        let file = sources.add(Path::new("p.asm"), "part a : b\npart a : b\n".into());
        let d = Diagnostic::new(Code::NameConflict, find(&sources, file, "a", 1), "twice")
            .label(find(&sources, file, "a", 0), "first")
            .help("h");
        let warning = Diagnostic::new(Code::UnusedObject, find(&sources, file, "b", 0), "unused").help("h");
        let diagnostics = [d, warning];
        let plain = render_text(&diagnostics, &sources);
        let ansi = render_text_with(&diagnostics, &sources, Colors::Ansi);
        assert!(ansi.contains("\x1b["), "{ansi:?}");
        let mut stripped = String::new();
        let mut rest = ansi.as_str();
        while let Some(at) = rest.find("\x1b[") {
            stripped.push_str(&rest[..at]);
            let end = rest[at..].find('m').expect("an SGR sequence ends with m");
            rest = &rest[at + end + 1..];
        }
        stripped.push_str(rest);
        assert_eq!(stripped, plain);
        assert_eq!(render_text_with(&diagnostics, &sources, Colors::Plain), plain);
    }

    #[test]
    fn json_lists_labels_with_their_places() {
        let mut sources = SourceMap::new();
        let file = sources.add(Path::new("p.asm"), "part a : b\npart a : b\n".into());
        let d = Diagnostic::new(Code::NameConflict, find(&sources, file, "a :", 1), "twice")
            .label(find(&sources, file, "a :", 0), "first")
            .help("h");
        let json: serde_json::Value = serde_json::from_str(&render_json(&[d], &sources)).expect("JSON");
        let expected = serde_json::json!([{"message": "first", "file": "p.asm", "line": 1, "column": 6, "end_line": 1, "end_column": 9}]);
        assert_eq!(json[0]["labels"], expected);
        assert_eq!(json[0]["line"], 2);
    }
}
