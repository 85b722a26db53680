//! The front half of the pipeline, from a program file to a checked assembly:
//! `parse -> load -> build -> check`. [`super::run`] starts from its result.

use super::Program;
use crate::assembly::{self, Assembly};
use crate::diag::{self, Code, Diagnostic, SourceMap, Span, display_name};
use crate::dsl;
use crate::dsl::ast::{self, Item, RobotSpec};
use crate::geom::shape::Shape;
use crate::parts::{self, Inputs, Library};
use crate::robot::{self, Robot};
use std::path::Path;

/// Everything a check found, with the files it read (for rendering) and the assembly when it
/// could be built.
pub struct Checked {
    pub sources: SourceMap,
    pub diagnostics: Vec<Diagnostic>,
    pub assembly: Option<Assembly>,
    /// The robot the program's `robot "FILE"` names, loaded while checking; `None` for
    /// `robot default` (or no `robot` statement), which [`Checked::robot`] loads on demand.
    pub robot_file: Option<Robot>,
}

impl Checked {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }

    /// The assembly, if the program has no errors.
    pub fn checked(&self) -> Option<&Assembly> {
        if self.has_errors() { None } else { self.assembly.as_ref() }
    }

    /// The program's robot: the file it names, or the built-in robot.
    pub fn robot(&mut self) -> Option<Robot> {
        match &self.robot_file {
            Some(robot) => Some(robot.clone()),
            None => {
                let (robot, diagnostics) = robot::load_builtin(&mut self.sources);
                self.diagnostics.extend(diagnostics);
                robot
            }
        }
    }

    /// The checked program with its robot, ready to [`run`](super::run), and the files the
    /// check read; or the check itself when it found errors or the built-in robot does not
    /// load (its diagnostics then say why).
    pub fn into_program(mut self) -> Result<(Program, SourceMap), Box<Checked>> {
        if self.has_errors() {
            return Err(Box::new(self));
        }
        let Some(robot) = self.robot() else { return Err(Box::new(self)) };
        let texts = self.step_texts();
        match self.assembly.take() {
            Some(asm) => Ok((Program { asm, robot, texts }, self.sources)),
            None => Err(Box::new(self)),
        }
    }

    /// The text of every step of the checked program, as written but on one line and without
    /// its comment (`P.R case rest Back`): how traces and reports name steps.
    pub fn step_texts(&self) -> Vec<String> {
        let Some(asm) = &self.assembly else { return Vec::new() };
        asm.steps
            .iter()
            .map(|step| {
                let text = &self.sources.get(step.span.file).text[step.span.range()];
                text.split("//").next().unwrap_or(text).split_whitespace().collect::<Vec<_>>().join(" ")
            })
            .collect()
    }
}

/// Reads and checks a program file.
pub fn check_file(path: &Path) -> Checked {
    match diag::read_input(path) {
        Ok(bytes) => check_source(path, bytes),
        Err(e) => Checked {
            sources: SourceMap::new(),
            diagnostics: vec![
                Diagnostic::unplaced(
                    Code::ProgramStructure,
                    format!("cannot read `{}`: {}", diag::display_name(path), diag::io_reason(&e)),
                )
                .help("give the path of a `.asm` program"),
            ],
            assembly: None,
            robot_file: None,
        },
    }
}

/// Checks a program given as bytes; `path` names it and anchors its relative paths.
pub fn check_source(path: &Path, bytes: Vec<u8>) -> Checked {
    let mut sources = SourceMap::new();
    let mut diagnostics = Vec::new();
    let text = match String::from_utf8(diag::without_bom(bytes)) {
        Ok(text) => text,
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let file = sources.add(path, String::from_utf8_lossy(e.as_bytes()).into_owned());
            diagnostics.push(
                Diagnostic::new(Code::Syntax, Span::new(file, at, at + 1), "the program is not valid UTF-8 text")
                    .help("save the file as UTF-8; programs are plain text"),
            );
            return Checked { sources, diagnostics, assembly: None, robot_file: None };
        }
    };
    let file = sources.add(path, text);
    let program = match dsl::parse(file, &sources.get(file).text) {
        Ok(program) => program,
        Err(errors) => {
            return Checked { sources, diagnostics: errors, assembly: None, robot_file: None };
        }
    };
    let (inputs, robot_file, load_diagnostics) = load_inputs(&program, path, &mut sources);
    diagnostics.extend(load_diagnostics);
    let (assembly, build_diagnostics) = assembly::build(&program, inputs);
    diagnostics.extend(build_diagnostics);
    diagnostics.extend(assembly::check(&assembly));
    if let Some(order) = crate::sequence::proposed_order(&assembly, &diagnostics)
        && let Some(first) = diagnostics.iter_mut().find(|d| crate::sequence::is_order_error(&assembly, d))
    {
        first.help.push(format!(
            "an order of these steps that passes every rule, as `skillasm sequence` searches it: {} \
             (`skillasm sequence {} --write NEW.asm` plans the best and saves it)",
            order.join("; "),
            diag::display_name(path)
        ));
    }
    diag::sort(&mut diagnostics);
    Checked { sources, diagnostics, assembly: Some(assembly), robot_file }
}

/// A warning for every object of `world` whose mesh has no convex decomposition: the
/// simulator's physics takes a mesh as its convex pieces (`planning::shapes::decompose`), and
/// one that gives none (flat, or too thin for the decomposition's voxels) collides as its hull.
fn undecomposable(world: &parts::World) -> Vec<Diagnostic> {
    world
        .objects
        .iter()
        .filter(|o| matches!(&o.shape, Shape::Mesh(mesh) if crate::planning::shapes::decompose(mesh).is_none()))
        .map(|o| {
            Diagnostic::new(
                Code::NoDecomposition,
                o.name_span,
                format!("the mesh of `{}` has no convex decomposition; the simulator takes its convex hull", o.name),
            )
            .help("the physics of `run` takes a mesh as convex pieces; this one gives none (is it flat, or thinner than a few millimetres?), so a hollow or a neck in it is filled in")
        })
        .collect()
}

/// Whether `shape` is, or has among its pieces, a mesh with no convex decomposition.
fn has_undecomposable_mesh(shape: &Shape) -> bool {
    match shape {
        Shape::Mesh(mesh) => crate::planning::shapes::decompose(mesh).is_none(),
        Shape::Compound(pieces) => pieces.iter().any(|(_, piece)| has_undecomposable_mesh(piece)),
        _ => false,
    }
}

/// Loads what the program's statements name: the part types of its `part` statements from
/// its library, and its world file. Paths are relative to the program's folder. The first
/// `library` and `world` statements count; repeated or missing ones are the checker's to
/// report.
fn load_inputs(
    program: &ast::Program,
    program_path: &Path,
    sources: &mut SourceMap,
) -> (Inputs, Option<Robot>, Vec<Diagnostic>) {
    let base = program_path.parent().unwrap_or(Path::new(""));
    let mut inputs = Inputs::default();
    let mut diagnostics = Vec::new();

    let library = program.items.iter().find_map(|i| match i {
        Item::Library { path, .. } => Some(path),
        _ => None,
    });
    if let Some(lit) = library {
        let dir = base.join(&lit.value);
        match Library::open(dir.clone()) {
            Ok(mut library) => {
                for item in &program.items {
                    if let Item::Part { type_name, .. } = item {
                        library.load_type(&type_name.text, type_name.span, &mut inputs, sources, &mut diagnostics);
                    }
                }
            }
            Err(why) => diagnostics.push(
                Diagnostic::new(
                    Code::ProgramStructure,
                    lit.span,
                    format!("cannot open the part library `{}`: {why}", display_name(&dir)),
                )
                .help("the library path is relative to this program's folder"),
            ),
        }
    }

    let world = program.items.iter().find_map(|i| match i {
        Item::World { path, .. } => Some(path),
        _ => None,
    });
    if let Some(lit) = world {
        let path = base.join(&lit.value);
        inputs.world_name = Some(display_name(&path));
        inputs.world = parts::read_world_file(&path, lit.span, sources, &mut diagnostics);
        if let Some(world) = &inputs.world {
            diagnostics.extend(undecomposable(world));
        }
    }
    for ty in &inputs.types {
        if has_undecomposable_mesh(&ty.shape) {
            diagnostics.push(
                Diagnostic::new(
                    Code::NoDecomposition,
                    ty.shape_span,
                    format!("a mesh of part type `{}` has no convex decomposition; the simulator takes its convex hull", ty.name),
                )
                .help("the physics of `run` takes a mesh as convex pieces; this one gives none (is it flat, or thinner than a few millimetres?), so a hole or a slot in it is filled in and nothing goes into it"),
            );
        }
    }

    // A robot file is loaded and checked in full; the built-in robot is known to load.
    let robot_file = program.items.iter().find_map(|i| match i {
        Item::Robot { robot: RobotSpec::File(lit), .. } => Some(lit),
        _ => None,
    });
    let mut robot = None;
    if let Some(lit) = robot_file {
        let path = base.join(&lit.value);
        let (loaded, robot_diagnostics) =
            robot::load_named(&path, Some(lit.span), &robot::LoadOptions::default(), sources);
        diagnostics.extend(robot_diagnostics);
        robot = loaded;
    }
    (inputs, robot, diagnostics)
}
