//! Edits of a program's text that keep everything else as the user wrote it.

use super::ast::{Item, RobotSpec};
use crate::diag::FileId;

/// The statements that name a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathStatement {
    Library,
    World,
    Robot,
}

/// `text` with the path of every `library`, `world` and `robot "FILE"` statement replaced by
/// what `replace` gives for it (`None` keeps it); `None` when the text does not parse.
pub fn rewrite_paths(text: &str, replace: impl Fn(PathStatement, &str) -> Option<String>) -> Option<String> {
    let program = super::parse(FileId(0), text).ok()?;
    let mut edits: Vec<(std::ops::Range<usize>, String)> = program
        .items
        .iter()
        .filter_map(|item| {
            let (kind, lit) = match item {
                Item::Library { path, .. } => (PathStatement::Library, path),
                Item::World { path, .. } => (PathStatement::World, path),
                Item::Robot { robot: RobotSpec::File(path), .. } => (PathStatement::Robot, path),
                _ => return None,
            };
            let new = replace(kind, &lit.value)?;
            Some((lit.span.range(), format!("\"{}\"", new.replace('\\', "\\\\").replace('"', "\\\""))))
        })
        .collect();
    edits.sort_by_key(|(range, _)| std::cmp::Reverse(range.start));
    let mut out = text.to_string();
    for (range, literal) in edits {
        out.replace_range(range, &literal);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_named_paths_change_and_escapes_are_written_back() {
        let text =
            "// a \"world\" comment\nassembly a {\n  library \"lib\"   // parts\n  world \"w.yaml\"\n  part p : t\n}\n";
        let out = rewrite_paths(text, |kind, old| (kind == PathStatement::World).then(|| format!("../x \"{old}\"")));
        assert_eq!(out.as_deref(), Some(text.replace("\"w.yaml\"", "\"../x \\\"w.yaml\\\"\"").as_str()));
        assert_eq!(rewrite_paths("assembly {", |_, _| None), None);
    }
}
