//! The canonical text of a program: one statement per line, single spaces. Parsing the
//! printed text gives the same tree (up to spans); tests hold the printer to that.

use super::ast::*;
use std::fmt::Write;

pub fn print(program: &Program) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "assembly {} {{", program.name.text);
    for item in &program.items {
        out.push_str("    ");
        match item {
            Item::Library { path, .. } => {
                let _ = write!(out, "library {}", quote(&path.value));
            }
            Item::World { path, .. } => {
                let _ = write!(out, "world {}", quote(&path.value));
            }
            Item::Robot { robot: RobotSpec::Default, .. } => out.push_str("robot default"),
            Item::Robot { robot: RobotSpec::File(path), .. } => {
                let _ = write!(out, "robot {}", quote(&path.value));
            }
            Item::Part { name, type_name, .. } => {
                let _ = write!(out, "part {} : {}", name.text, type_name.text);
            }
            Item::Object { name, kind, .. } => {
                let _ = write!(out, "object {} : {}", name.text, kind.keyword());
            }
            Item::Step(step) => print_step(&mut out, step),
        }
        out.push('\n');
    }
    out.push_str("}\n");
    out
}

fn print_step(out: &mut String, step: &Step) {
    if let Some(label) = &step.label {
        let _ = write!(out, "{}. ", label.digits);
    }
    out.push_str(step.op.keyword());
    match &step.op {
        StepOp::Reconfigure { node, plane, keep } => {
            let _ = write!(out, " {} rest {}", node.text, plane.text);
            print_keep(out, keep);
        }
        StepOp::Insert { inserted, base, result, keep } => {
            let _ = write!(out, " {} into {} -> {}", reference(inserted), reference(base), result.text);
            print_keep(out, keep);
        }
        StepOp::PickUnknown { object, lift } | StepOp::PickTracked { object, lift } => {
            let _ = write!(out, " {}", object.text);
            if let Some(q) = lift {
                let _ = write!(out, " lift {}{}", q.number, q.unit.as_deref().unwrap_or(""));
            }
        }
    }
}

fn print_keep(out: &mut String, keep: &[Ref]) {
    if !keep.is_empty() {
        let refs: Vec<String> = keep.iter().map(reference).collect();
        let _ = write!(out, " keep {}", refs.join(", "));
    }
}

fn reference(r: &Ref) -> String {
    match &r.part {
        Some(part) => format!("{}.{}.{}", r.node.text, part.text, r.name.text),
        None => format!("{}.{}", r.node.text, r.name.text),
    }
}

fn quote(value: &str) -> String {
    format!("\"{}\"", value.replace('\\', "\\\\").replace('"', "\\\""))
}
