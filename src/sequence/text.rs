//! A sequence as `.asm` text: its steps as lines, and the whole program with the user's own
//! lines kept.
//!
//! A subproduct the program already names (the same parts) keeps that name; the finished
//! product keeps the program's root name; any other gets its frame-owning part's name and its
//! part count (`case_3`), made unique. Features and planes are written through the node that
//! holds them: `NODE.FEATURE` for the node's own part, `NODE.PART.FEATURE` for another
//! (LANGUAGE.md, "Names and the tree").

use super::{SeqStep, Sequence};
use crate::assembly::product::{PartSet, Product};
use crate::assembly::{Assembly, PartId, StepOp};
use crate::diag::SourceFile;
use std::collections::HashSet;
use std::path::{Component, Path, PathBuf};

/// The steps of `sequence` as program lines, without indentation or labels.
pub fn step_lines(asm: &Assembly, product: &Product, sequence: &Sequence) -> Vec<String> {
    let all = product.all();
    let root = product.names.iter().find(|(parts, _)| *parts == all).map(|(_, n)| n.clone());
    let mut used: HashSet<String> = asm.parts.iter().map(|p| p.name.clone()).collect();
    used.extend(asm.objects.iter().map(|o| o.name.clone()));
    used.extend(product.names.iter().map(|(_, n)| n.clone()));
    // The nodes on the table: parts held, frame-owning part, name.
    let mut nodes: Vec<(PartSet, PartId, String)> = asm
        .parts
        .iter()
        .enumerate()
        .map(|(i, p)| (PartSet::one(PartId(i as u32)), PartId(i as u32), p.name.clone()))
        .collect();
    let holding = |nodes: &[(PartSet, PartId, String)], part: PartId| {
        nodes.iter().position(|(parts, _, _)| parts.contains(part)).expect("every part is in some node")
    };
    let mut lines = Vec::with_capacity(sequence.steps.len());
    for step in &sequence.steps {
        match *step {
            SeqStep::Reconfigure { parts, owner, plane } => {
                let (_, _, name) = nodes.iter().find(|(p, _, _)| *p == parts).expect("the turned node exists");
                let ty = asm.part_type(owner).expect("typed");
                lines.push(format!("P.R {name} rest {}", ty.plane(plane).name));
            }
            SeqStep::Insert { mate } => {
                let m = &product.mates[mate];
                let (i, b) = (holding(&nodes, m.inserted.part), holding(&nodes, m.base.part));
                let reference = |node: &(PartSet, PartId, String), part: PartId, item: &str| {
                    if node.1 == part {
                        format!("{}.{item}", node.2)
                    } else {
                        format!("{}.{}.{item}", node.2, asm.part(part).name)
                    }
                };
                let feature = |r: &crate::assembly::FeatureRef| {
                    asm.part_type(r.part).expect("typed").feature(r.feature).name.clone()
                };
                let inserted = reference(&nodes[i], m.inserted.part, &feature(&m.inserted));
                let base = reference(&nodes[b], m.base.part, &feature(&m.base));
                let keep: Vec<String> = m
                    .keep
                    .iter()
                    .map(|k| {
                        let plane = asm.part_type(k.part).expect("typed").plane(k.plane).name.clone();
                        reference(&nodes[holding(&nodes, k.part)], k.part, &plane)
                    })
                    .collect();
                let parts = nodes[i].0.union(nodes[b].0);
                let owner = nodes[b].1;
                let name = if parts == all
                    && let Some(root) = &root
                {
                    root.clone()
                } else if let Some((_, n)) = product.names.iter().find(|(p, _)| *p == parts) {
                    n.clone()
                } else {
                    fresh(&format!("{}_{}", asm.part(owner).name, parts.len()), &mut used)
                };
                let mut line = format!("P.I {inserted} into {base} -> {name}");
                if !keep.is_empty() {
                    line.push_str(&format!(" keep {}", keep.join(", ")));
                }
                lines.push(line);
                let (hi, lo) = (i.max(b), i.min(b));
                nodes.remove(hi);
                nodes.remove(lo);
                nodes.push((parts, owner, name));
            }
        }
    }
    lines
}

/// `wanted`, or `wanted_2`, `wanted_3`... whichever is not used yet; it is used afterwards.
fn fresh(wanted: &str, used: &mut HashSet<String>) -> String {
    let mut name = wanted.to_string();
    let mut k = 2;
    while used.contains(&name) {
        name = format!("{wanted}_{k}");
        k += 1;
    }
    used.insert(name.clone());
    name
}

/// The program `source` (the checked program `asm` came from) with its steps replaced by
/// `sequence`'s: everything before the first step and after the last stays as the user wrote
/// it (the header, the part lines and their comments); `P.U` and `P.T` steps, which the
/// product does not order, come first in their order; labels are written when the program
/// had them. Comments between the old steps went with them.
pub fn program_text(asm: &Assembly, product: &Product, source: &SourceFile, sequence: &Sequence) -> String {
    let text = &source.text;
    let (Some(first), Some(last)) = (asm.steps.first(), asm.steps.last()) else {
        return text.clone();
    };
    let start = text[..first.span.start as usize].rfind('\n').map_or(0, |i| i + 1);
    // A step's span runs on over the blanks and comments after it, to the next token: its
    // line ends at the first newline after its own text.
    let written_end = last.span.start as usize + text[last.span.range()].trim_end().len();
    let end = text[written_end..].find('\n').map_or(text.len(), |i| written_end + i);
    let indent: String = text[start..].chars().take_while(|c| *c == ' ' || *c == '\t').collect();
    let labelled = text[first.span.range()].starts_with(|c: char| c.is_ascii_digit());
    let mut lines: Vec<String> = asm
        .steps
        .iter()
        .filter(|s| matches!(s.op, StepOp::PickUnknown { .. } | StepOp::PickTracked { .. }))
        .map(|s| {
            let written = text[s.span.range()].split("//").next().unwrap_or_default();
            let written =
                if labelled { written.split_once('.').map_or(written, |(_, rest)| rest.trim_start()) } else { written };
            written.split_whitespace().collect::<Vec<_>>().join(" ")
        })
        .collect();
    lines.extend(step_lines(asm, product, sequence));
    let body: Vec<String> = lines
        .iter()
        .enumerate()
        .map(|(k, line)| if labelled { format!("{indent}{}. {line}", k + 1) } else { format!("{indent}{line}") })
        .collect();
    // The file's own line ending between the new steps (a file written on Windows keeps CRLF).
    let newline = if text.contains("\r\n") { "\r\n" } else { "\n" };
    let end = if newline == "\r\n" && text[..end].ends_with('\r') { end - 1 } else { end };
    format!("{}{}{}", &text[..start], body.join(newline), &text[end..])
}

/// The program `text`, written in folder `from`, as it must read in folder `to`: every
/// relative path it names (`library`, `world`, `robot "FILE"`) rewritten to name the same
/// file from there. Text that does not parse is returned as it is.
pub fn moved(text: &str, from: &Path, to: &Path) -> String {
    let (Ok(from), Ok(to)) = (from.canonicalize(), to.canonicalize()) else { return text.to_string() };
    if from == to {
        return text.to_string();
    }
    let rewritten = crate::dsl::rewrite_paths(text, |_, old| {
        let old = Path::new(old);
        old.is_relative().then(|| relative_to(&lexical(&from.join(old)), &to).to_string_lossy().into_owned())
    });
    rewritten.unwrap_or_else(|| text.to_string())
}

/// `path` with `.` and `..` resolved by its components alone.
fn lexical(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// The path from folder `base` to `target`, both absolute.
fn relative_to(target: &Path, base: &Path) -> PathBuf {
    let t: Vec<Component> = target.components().collect();
    let b: Vec<Component> = base.components().collect();
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c);
    }
    if out.as_os_str().is_empty() { PathBuf::from(".") } else { out }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_is_rewritten_relative_to_the_folder_it_is_read_from() {
        let target = lexical(Path::new("/work/main/programs/../parts/radio"));
        assert_eq!(target, PathBuf::from("/work/main/parts/radio"));
        assert_eq!(relative_to(&target, Path::new("/tmp/out")), PathBuf::from("../../work/main/parts/radio"));
        assert_eq!(relative_to(&target, Path::new("/work/main/programs")), PathBuf::from("../parts/radio"));
        assert_eq!(relative_to(Path::new("/a/b"), Path::new("/a/b")), PathBuf::from("."));
    }
}
