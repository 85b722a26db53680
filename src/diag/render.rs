//! Compiler-style text and machine-readable JSON for diagnostics.

use super::{Diagnostic, SourceMap};
use std::fmt::Write;

const TAB_WIDTH: usize = 4;

/// Renders diagnostics the way rustc does: header, location, the source line with a caret
/// under the span, then `= help:` and `= note:` lines. Diagnostics are separated by blank lines.
pub fn render_text(diagnostics: &[Diagnostic], sources: &SourceMap) -> String {
    let mut out = String::new();
    for (i, d) in diagnostics.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        render_one(&mut out, d, sources);
    }
    out
}

fn render_one(out: &mut String, d: &Diagnostic, sources: &SourceMap) {
    let _ = writeln!(out, "{}[{}]: {}", d.severity().as_str(), d.code.as_str(), d.message);
    let mut pad = String::new();
    if let Some(span) = d.span {
        let file = sources.get(span.file);
        let start = file.line_col(span.start as usize);
        let end = file.line_col(span.end as usize);
        pad = " ".repeat(start.line.to_string().len());
        let _ = writeln!(out, "{pad}--> {}:{}:{}", file.name, start.line, start.column);
        let _ = writeln!(out, "{pad} |");
        let line = file.line_text(start.line);
        let (shown, caret_from, caret_len) = caret_columns(line, start.column, end, start.line);
        let _ = writeln!(out, "{} | {}", start.line, shown.trim_end());
        let _ = writeln!(out, "{pad} | {}{}", " ".repeat(caret_from), "^".repeat(caret_len));
    }
    for help in &d.help {
        let _ = writeln!(out, "{pad} = help: {help}");
    }
    for note in &d.notes {
        let _ = writeln!(out, "{pad} = note: {note}");
    }
}

/// The line with tabs expanded, and the display column and width of the caret. A span that
/// runs past its first line is underlined to the end of that line; an empty one gets one caret.
fn caret_columns(line: &str, start_column: usize, end: super::LineCol, start_line: usize) -> (String, usize, usize) {
    let mut shown = String::new();
    let mut display_col = Vec::with_capacity(line.len() + 1);
    for c in line.chars() {
        display_col.push(shown.chars().count());
        if c == '\t' {
            shown.push_str(&" ".repeat(TAB_WIDTH));
        } else if c.is_control() {
            shown.push('\u{fffd}');
        } else {
            shown.push(c);
        }
    }
    let line_end = shown.chars().count();
    display_col.push(line_end);
    let at = |column: usize| display_col.get(column - 1).copied().unwrap_or(line_end);
    let from = at(start_column);
    let to = if end.line == start_line { at(end.column) } else { line_end };
    (shown, from, to.saturating_sub(from).max(1))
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
}

/// Renders diagnostics as a JSON array, one object per diagnostic with code, severity,
/// message, file, 1-based line and column of the start, end line and column (exclusive), help
/// (lines joined by newlines) and notes. Positions are `null` for a diagnostic with no place.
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

    #[test]
    fn renders_like_the_issue_example() {
        let mut sources = SourceMap::new();
        let mut text = "\n".repeat(16);
        text.push_str("    P.I panel.back into body.top_slot -> radio\n");
        let file = sources.add(Path::new("programs/radio.asm"), text.clone());
        let start = text.find("top_slot").unwrap();
        let d = Diagnostic::new(
            Code::NotFacingUp,
            Span::new(file, start, start + "top_slot".len()),
            "`body.top_slot` faces sideways while `body` rests on `Back`; inserts come from above",
        )
        .help("insert `P.R body rest Bottom` before this step");
        let expected = "\
error[E0006]: `body.top_slot` faces sideways while `body` rests on `Back`; inserts come from above
  --> programs/radio.asm:17:30
   |
17 |     P.I panel.back into body.top_slot -> radio
   |                              ^^^^^^^^
   = help: insert `P.R body rest Bottom` before this step
";
        assert_eq!(render_text(&[d], &sources), expected);
    }

    #[test]
    fn tabs_and_multiline_spans() {
        let mut sources = SourceMap::new();
        let file = sources.add(Path::new("t.asm"), "\tab cd\nef\n".into());
        let d = Diagnostic::new(Code::Syntax, Span::new(file, 4, 9), "m").help("h");
        let text = render_text(&[d], &sources);
        assert!(text.contains("1 |     ab cd\n  |        ^^\n"), "{text}");
    }
}
