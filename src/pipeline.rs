//! The pipeline from a program file to a checked assembly:
//! `parse -> load -> build -> check`. Later stages (compile, execute) start from its result.

use crate::assembly::{self, Assembly};
use crate::diag::{self, Code, Diagnostic, SourceMap, Span};
use crate::{dsl, parts};
use std::path::Path;

/// Everything a check found, with the files it read (for rendering) and the assembly when it
/// could be built.
pub struct Checked {
    pub sources: SourceMap,
    pub diagnostics: Vec<Diagnostic>,
    pub assembly: Option<Assembly>,
}

impl Checked {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }

    /// The assembly, if the program has no errors.
    pub fn checked(&self) -> Option<&Assembly> {
        if self.has_errors() {
            None
        } else {
            self.assembly.as_ref()
        }
    }
}

/// Reads and checks a program file.
pub fn check_file(path: &Path) -> Checked {
    match std::fs::read(path) {
        Ok(bytes) => check_source(path, bytes),
        Err(e) => Checked {
            sources: SourceMap::new(),
            diagnostics: vec![
                Diagnostic::unplaced(
                    Code::ProgramStructure,
                    format!(
                        "cannot read `{}`: {}",
                        diag::display_name(path),
                        diag::io_reason(&e)
                    ),
                )
                .help("give the path of a `.asm` program"),
            ],
            assembly: None,
        },
    }
}

/// Checks a program given as bytes; `path` names it and anchors its relative paths.
pub fn check_source(path: &Path, bytes: Vec<u8>) -> Checked {
    let mut sources = SourceMap::new();
    let mut diagnostics = Vec::new();
    let text = match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let file = sources.add(path, String::from_utf8_lossy(e.as_bytes()).into_owned());
            diagnostics.push(
                Diagnostic::new(
                    Code::Syntax,
                    Span::new(file, at, at + 1),
                    "the program is not valid UTF-8 text",
                )
                .help("save the file as UTF-8; programs are plain text"),
            );
            return Checked {
                sources,
                diagnostics,
                assembly: None,
            };
        }
    };
    let file = sources.add(path, text);
    let program = match dsl::parse(file, &sources.get(file).text) {
        Ok(program) => program,
        Err(errors) => {
            return Checked {
                sources,
                diagnostics: errors,
                assembly: None,
            };
        }
    };
    let (inputs, load_diagnostics) = parts::load(&program, path, &mut sources);
    diagnostics.extend(load_diagnostics);
    let (assembly, build_diagnostics) = assembly::build(&program, inputs, &sources);
    diagnostics.extend(build_diagnostics);
    diagnostics.extend(assembly::check(&assembly));
    diag::sort(&mut diagnostics);
    Checked {
        sources,
        diagnostics,
        assembly: Some(assembly),
    }
}
