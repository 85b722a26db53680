//! Pictures of the assembly tree: Graphviz DOT and an indented text outline.

use super::*;
use std::fmt::Write;

/// The tree as a Graphviz digraph: parts are boxes, subproducts ellipses; each subproduct
/// points at its inserted child (labelled with the step, the operation and the inserted
/// feature) and at its base child (labelled with the base feature).
pub fn to_dot(asm: &Assembly) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph {} {{", quote(&asm.name));
    let _ = writeln!(out, "    rankdir=TB;");
    let _ = writeln!(out, "    node [fontname=\"Helvetica\"];");
    let _ = writeln!(out, "    edge [fontname=\"Helvetica\", fontsize=10];");
    for index in asm.tree.node_indices() {
        let node = NodeId(index);
        match &asm.tree[index] {
            TreeNode::Part(p) => {
                let part = asm.part(*p);
                let label = format!("{}\n: {}", part.name, part.type_name);
                let _ = writeln!(out, "    n{} [label={}, shape=box];", index.index(), quote(&label));
            }
            TreeNode::Subproduct { name, .. } => {
                let peripheries = if asm.roots.contains(&node) { 2 } else { 1 };
                let _ = writeln!(
                    out,
                    "    n{} [label={}, shape=ellipse, peripheries={peripheries}];",
                    index.index(),
                    quote(name)
                );
            }
        }
    }
    for index in asm.tree.node_indices() {
        let TreeNode::Subproduct { step, mate, .. } = &asm.tree[index] else {
            continue;
        };
        let Some((inserted, base)) = asm.children(NodeId(index)) else {
            continue;
        };
        let op = match mate.operation {
            Operation::Insert => "P.I",
        };
        let inserted_label = format!("{}. {op} {}", step.number(), mate.inserted.written);
        let base_label = format!("into {}", mate.base.written);
        let _ = writeln!(out, "    n{} -> n{} [label={}];", index.index(), inserted.0.index(), quote(&inserted_label));
        let _ = writeln!(
            out,
            "    n{} -> n{} [label={}, style=dashed];",
            index.index(),
            base.0.index(),
            quote(&base_label)
        );
    }
    out.push_str("}\n");
    out
}

/// The tree as an indented outline, one node per line, roots first.
pub fn to_text(asm: &Assembly) -> String {
    let mut out = String::new();
    for &root in &asm.roots {
        let mut stack = vec![(root, 0usize, String::new())];
        while let Some((node, depth, how)) = stack.pop() {
            let indent = "    ".repeat(depth);
            match &asm.tree[node.0] {
                TreeNode::Part(p) => {
                    let part = asm.part(*p);
                    let _ = writeln!(out, "{indent}{how}{} : {}", part.name, part.type_name);
                }
                TreeNode::Subproduct { name, step, mate } => {
                    let _ = writeln!(
                        out,
                        "{indent}{how}{name} (step {}: P.I {} into {})",
                        step.number(),
                        mate.inserted.written,
                        mate.base.written
                    );
                }
            }
            if let Some((inserted, base)) = asm.children(node) {
                stack.push((base, depth + 1, "base: ".into()));
                stack.push((inserted, depth + 1, "inserted: ".into()));
            }
        }
    }
    out
}

fn quote(text: &str) -> String {
    let mut q = String::with_capacity(text.len() + 2);
    q.push('"');
    for c in text.chars() {
        match c {
            '"' => q.push_str("\\\""),
            '\\' => q.push_str("\\\\"),
            '\n' => q.push_str("\\n"),
            c => q.push(c),
        }
    }
    q.push('"');
    q
}
