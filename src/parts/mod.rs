//! Part libraries and world files: the YAML inputs a program names, read into typed values.
//!
//! This is an input edge like `dsl`: it reads files and reports problems with their places.
//! What it produces ([`PartType`], [`Shape`], [`World`]) is plain data the libraries use;
//! only the world's entries remember where they were written, so that the program check can
//! point at them. Which files to read is decided by the pipeline from the program; this
//! module never sees a syntax tree.

pub mod part;
pub mod world;

pub use crate::geom::shape::{Mesh, Shape};
pub use part::{Feature, FeatureId, GraspSource, PartType, Plane, PlaneId};
pub use world::{ObjectTruth, Obstacle, PartPlacement, PlanarPose, Room, Table, World};

use crate::diag::{Code, Diagnostic, SourceMap, Span, did_you_mean, display_name};
use crate::geom::units::Dimension;
use crate::geom::{Iso3, Rot3, Vec3};
use crate::yaml::{self, Accepts, KeyPath, Mapping, Node, Reader};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The Coulomb friction coefficient of a part or object whose file gives no `friction`: dry
/// plastic on wood or plastic is about 0.3 to 0.6.
pub const DEFAULT_FRICTION: f64 = 0.5;

/// The coefficient of restitution of a part or object whose file gives no `restitution`
/// (0 stops dead, 1 bounces back at the speed it came): plastic parts dropped on a table
/// barely bounce.
pub const DEFAULT_RESTITUTION: f64 = 0.1;

/// The density that makes the mass of a part or object whose file gives no `mass`, kg/m³:
/// ABS, the plastic of most injection-moulded parts (about 1040 to 1060).
pub const DEFAULT_DENSITY_KG_M3: f64 = 1050.0;

/// The mass of a body of `shape` made of [`DEFAULT_DENSITY_KG_M3`], kg.
pub fn default_mass_kg(shape: &Shape) -> f64 {
    shape.volume_m3() * DEFAULT_DENSITY_KG_M3
}

/// What a part file or a world object says of the physics: `mass` (`None` when left out,
/// for the shape's volume times the density), and friction and restitution with their
/// defaults applied.
pub(crate) struct Physical {
    mass_kg: Option<f64>,
    friction: f64,
    restitution: f64,
}

/// Reads `mass`, `friction` and `restitution` from the mapping `m` at `path`; `None` when one of them is wrong
/// (reported, all three read first).
pub(crate) fn read_physical(r: &mut Reader, m: &Mapping, path: &KeyPath) -> Option<Physical> {
    let mass_help = format!(
        "write a mass above 0, like `0.05` or `50g`, or leave `mass` out for the shape's volume \
         times {DEFAULT_DENSITY_KG_M3} kg/m³ (ABS plastic)"
    );
    let friction_help = format!(
        "write a Coulomb friction coefficient of at least 0, like `0.4`, or leave `friction` out for \
         {DEFAULT_FRICTION}"
    );
    let restitution_help = format!(
        "write a restitution from 0 (no bounce) to 1 (elastic), like `0.2`, or leave `restitution` out for \
         {DEFAULT_RESTITUTION}"
    );
    let mass_kg = match m.get("mass") {
        None => Some(None),
        Some(n) => r.number_in(n, &path.key("mass"), Dimension::Mass, Accepts::Positive, &mass_help).map(Some),
    };
    let mut read = |key: &str, accepts: Accepts, default: f64, help: &str| {
        r.number_or(m.get(key), &path.key(key), Dimension::Unitless, accepts, default, help)
    };
    let friction = read("friction", Accepts::NonNegative, DEFAULT_FRICTION, &friction_help);
    let restitution = read("restitution", Accepts::Between(0.0, 1.0), DEFAULT_RESTITUTION, &restitution_help);
    Some(Physical { mass_kg: mass_kg?, friction: friction?, restitution: restitution? })
}

/// Below this volume a shape gives no mass: a mesh that encloses nothing (open, or flat).
const MIN_VOLUME_M3: f64 = 1e-9;

/// Whether `physical` gives a mass for `shape`: its own, or the shape's volume times the
/// density. A shape that encloses no volume without a `mass` is reported at the shape (the
/// simulator's physics needs a positive mass for every body).
pub(crate) fn has_mass(r: &mut Reader, shape_node: &crate::yaml::Node, shape: &Shape, physical: &Physical) -> bool {
    if physical.mass_kg.is_some() {
        return true;
    }
    let volume = shape.volume_m3();
    if volume.is_finite() && volume >= MIN_VOLUME_M3 {
        return true;
    }
    r.push(
        Diagnostic::new(
            Code::InvalidValue,
            shape_node.span,
            format!("this shape encloses no volume ({volume:.1e} m³), so its mass cannot come from it"),
        )
        .help("give `mass`, like `mass: 50g`; a mesh that is open or flat has no inside"),
    );
    false
}

/// Index of a loaded part type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PartTypeId(pub u32);

/// Everything a program's statements name, as far as it could be loaded.
#[derive(Debug, Default)]
pub struct Inputs {
    /// Loaded part types; a type whose file is missing or broken maps to `None` (its problems
    /// are already reported, so later passes stay quiet about it).
    pub type_ids: HashMap<String, Option<PartTypeId>>,
    pub types: Vec<PartType>,
    pub world: Option<World>,
    /// The world file's name as users see it.
    pub world_name: Option<String>,
}

impl Inputs {
    pub fn type_id(&self, name: &str) -> Option<PartTypeId> {
        self.type_ids.get(name).copied().flatten()
    }
}

/// Why a library folder cannot be used (the caller names the folder).
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    #[error("it is not a folder")]
    NotAFolder,
    #[error("{}", crate::diag::io_reason(.0))]
    Unreadable(#[source] std::io::Error),
}

/// A part library: a folder with one `TYPE.yaml` file per part type.
pub struct Library {
    dir: PathBuf,
    /// The folder's part types, listed once when a suggestion needs them.
    listing: Option<Vec<String>>,
}

impl Library {
    /// Opens a library folder.
    pub fn open(dir: PathBuf) -> Result<Library, LibraryError> {
        if dir.is_dir() {
            return Ok(Library { dir, listing: None });
        }
        Err(match std::fs::metadata(&dir) {
            Ok(_) => LibraryError::NotAFolder,
            Err(e) => LibraryError::Unreadable(e),
        })
    }

    /// Loads the part type `name` into `inputs` (once per name). Problems finding the file
    /// are reported at `named_at`; problems inside it, in the file.
    pub fn load_type(
        &mut self,
        name: &str,
        named_at: Span,
        inputs: &mut Inputs,
        sources: &mut SourceMap,
        diagnostics: &mut Vec<Diagnostic>,
    ) {
        if inputs.type_ids.contains_key(name) {
            return;
        }
        let id = self.read_type(name, named_at, &mut inputs.types, sources, diagnostics);
        inputs.type_ids.insert(name.to_string(), id);
    }

    fn read_type(
        &mut self,
        name: &str,
        named_at: Span,
        types: &mut Vec<PartType>,
        sources: &mut SourceMap,
        diagnostics: &mut Vec<Diagnostic>,
    ) -> Option<PartTypeId> {
        let path = self.dir.join(format!("{name}.yaml"));
        if !path.is_file() {
            let names = self.listing.get_or_insert_with(|| library_types(&self.dir));
            let mut d = Diagnostic::new(
                Code::UnknownName,
                named_at,
                format!("unknown part type `{name}`: there is no `{name}.yaml` in the library"),
            );
            d = match did_you_mean(name, names.iter().map(String::as_str)) {
                Some(hint) => d.help(hint),
                None if names.is_empty() => d.help("the library has no part files; add one YAML file per part type"),
                None => d.help(format!(
                    "the library has {}",
                    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
                )),
            };
            diagnostics.push(d);
            return None;
        }
        let root = yaml::read_file(&path, Some(named_at), "part file", sources, diagnostics)?;
        let errors_before = diagnostics.iter().filter(|d| d.is_error()).count();
        let mut r = Reader { diagnostics };
        let mut part = part::read_part(&mut r, &root, name, &self.dir)?;
        part.file = crate::diag::display_name(&path);
        if diagnostics.iter().filter(|d| d.is_error()).count() > errors_before {
            return None;
        }
        types.push(part);
        Some(PartTypeId(types.len() as u32 - 1))
    }
}

/// Reads a world file named at `named_at`; mesh paths inside resolve against its folder.
pub fn read_world_file(
    path: &Path,
    named_at: Span,
    sources: &mut SourceMap,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<World> {
    // A program named where a world belongs reads as a YAML error at its first line; say what
    // it is instead.
    if path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("asm")) {
        diagnostics.push(
            Diagnostic::new(
                Code::ProgramStructure,
                named_at,
                format!("`{}` is a `.asm` program, not a world file", display_name(path)),
            )
            .help("a world file is YAML with `table:`, `robot:`, `parts:` and `obstacles:` (docs/language.md)"),
        );
        return None;
    }
    let root = yaml::read_file(path, Some(named_at), "world file", sources, diagnostics)?;
    let mut r = Reader { diagnostics };
    world::read_world(&mut r, &root, path.parent().unwrap_or(Path::new("")))
}

/// The part types a library folder offers: its `*.yaml` file stems, sorted.
fn library_types(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            (p.extension().and_then(|x| x.to_str()) == Some("yaml"))
                .then(|| p.file_stem()?.to_str().map(String::from))
                .flatten()
        })
        .collect();
    names.sort();
    names
}

const SHAPE_KINDS: &[&str] = &["box", "cylinder", "mesh", "compound"];

/// A shape (LANGUAGE.md): `{ box: [x, y, z] }`, `{ cylinder: { radius, height } }`,
/// `{ mesh: FILE }` (relative to `dir`) or `{ compound: [ { shape, at, rpy } ] }`.
pub(crate) fn read_shape(r: &mut Reader, node: &Node, path: &KeyPath, dir: &Path) -> Option<Shape> {
    let m = r.mapping(node, path, SHAPE_KINDS, &[])?;
    let kinds: Vec<(&str, Span, &Node)> = m.entries().filter(|(k, _, _)| SHAPE_KINDS.contains(k)).collect();
    let [(kind, _, value)] = kinds[..] else {
        if kinds.is_empty() && !m.is_empty() {
            return None; // only unknown keys: reported by `mapping`, with the list of kinds
        }
        let found = if kinds.is_empty() {
            "none".to_string()
        } else {
            kinds.iter().map(|k| format!("`{}`", k.0)).collect::<Vec<_>>().join(" and ")
        };
        r.push(
            Diagnostic::new(
                Code::Schema,
                node.span,
                format!("`{path}` must have exactly one of `box`, `cylinder`, `mesh` or `compound`, found {found}"),
            )
            .help("write for example `{ box: [0.06, 0.06, 0.03] }`"),
        );
        return None;
    };
    let inner = path.key(kind);
    match kind {
        "box" => {
            let [x, y, z] = r.numbers::<3>(value, &inner, Dimension::Length)?;
            if x > 0.0 && y > 0.0 && z > 0.0 {
                Some(Shape::Box { half_extents_m: Vec3::new(x, y, z) * 0.5 })
            } else {
                r.push(
                    Diagnostic::new(
                        Code::InvalidValue,
                        value.span,
                        format!("`{inner}` must have three positive sizes"),
                    )
                    .help("sizes are the box's full extents along x, y and z"),
                );
                None
            }
        }
        "cylinder" => {
            let c = r.mapping(value, &inner, &["radius", "height"], &["radius", "height"])?;
            let radius = c.get("radius").and_then(|n| r.positive(n, &inner.key("radius"), Dimension::Length));
            let height = c.get("height").and_then(|n| r.positive(n, &inner.key("height"), Dimension::Length));
            Some(Shape::Cylinder { radius_m: radius?, half_height_m: height? * 0.5 })
        }
        "mesh" => {
            let file = r.string(value, &inner)?;
            let mesh_path = dir.join(&file);
            match crate::mesh::read_mesh(&mesh_path) {
                Ok(mesh) => Some(Shape::Mesh(mesh)),
                Err(why) => {
                    r.push(
                        Diagnostic::new(
                            Code::Mesh,
                            value.span,
                            format!("the mesh `{}` does not load: {why}", display_name(&mesh_path)),
                        )
                        .help("mesh paths are relative to the file that names them; STL and OBJ files in metres load"),
                    );
                    None
                }
            }
        }
        _ => {
            let items = r.list(value, &inner, "placed shapes")?;
            if items.is_empty() {
                r.push(
                    Diagnostic::new(Code::InvalidValue, value.span, format!("`{inner}` is empty"))
                        .help("a compound lists at least one `{ shape, at, rpy }`"),
                );
                return None;
            }
            let mut children = Vec::new();
            let mut ok = true;
            for (i, item) in items.iter().enumerate() {
                let p = inner.index(i);
                let Some(e) = r.mapping(item, &p, &["shape", "at", "rpy"], &["shape"]) else {
                    ok = false;
                    continue;
                };
                let shape = e.get("shape").and_then(|n| read_shape(r, n, &p.key("shape"), dir));
                let at = match e.get("at") {
                    Some(n) => r.numbers::<3>(n, &p.key("at"), Dimension::Length),
                    None => Some([0.0; 3]),
                };
                let rpy = match e.get("rpy") {
                    Some(n) => r.numbers::<3>(n, &p.key("rpy"), Dimension::Angle),
                    None => Some([0.0; 3]),
                };
                match (shape, at, rpy) {
                    (Some(shape), Some([x, y, z]), Some([roll, pitch, yaw])) => children.push((
                        Iso3::from_parts(Vec3::new(x, y, z).into(), Rot3::from_euler_angles(roll, pitch, yaw)),
                        shape,
                    )),
                    _ => ok = false,
                }
            }
            ok.then_some(Shape::Compound(children))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_library_must_be_a_folder_that_exists() {
        let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        assert!(Library::open(here.join("parts/radio")).is_ok());
        let file = Library::open(here.join("Cargo.toml")).err().expect("a file is no library");
        assert!(matches!(file, LibraryError::NotAFolder));
        assert_eq!(file.to_string(), "it is not a folder");
        let missing = Library::open(here.join("parts/no such library")).err().expect("missing");
        assert!(matches!(&missing, LibraryError::Unreadable(e) if e.kind() == std::io::ErrorKind::NotFound));
        assert_eq!(missing.to_string(), "it does not exist");
    }

    /// Reads `text` as the part file `name.yaml`, with the diagnostics it gave.
    fn part_from(name: &str, text: &str) -> (Option<PartType>, Vec<Diagnostic>) {
        let mut sources = SourceMap::new();
        let file = sources.add(Path::new(&format!("{name}.yaml")), text.to_string());
        let (root, mut diagnostics) = yaml::parse(file, sources.get(file));
        let part =
            part::read_part(&mut Reader { diagnostics: &mut diagnostics }, &root.expect("YAML"), name, Path::new(""));
        (part, diagnostics)
    }

    #[test]
    fn a_part_without_physical_keys_gets_the_defaults() {
        let (part, diagnostics) = part_from("cube", "name: cube\nshape: { box: [0.1, 0.2, 0.05] }\n");
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        let part = part.expect("a part");
        assert_eq!((part.mass_kg, part.friction, part.restitution), (None, 0.5, 0.1));
        assert_eq!((DEFAULT_FRICTION, DEFAULT_RESTITUTION, DEFAULT_DENSITY_KG_M3), (0.5, 0.1, 1050.0));
        // 1 litre of ABS.
        assert!((part.mass_or_default() - 0.001 * 1050.0).abs() < 1e-12, "{}", part.mass_or_default());
        let text = "name: roll\nshape: { cylinder: { radius: 3cm, height: 10cm } }\n";
        let roll = part_from("roll", text).0.expect("a part");
        let volume = std::f64::consts::PI * 0.03 * 0.03 * 0.1;
        assert!((roll.mass_or_default() - volume * DEFAULT_DENSITY_KG_M3).abs() < 1e-12);
    }

    #[test]
    fn a_part_with_physical_keys_gets_the_given_values() {
        let text = "name: cube\nshape: { box: [0.1, 0.2, 0.05] }\nmass: 30g\nfriction: 0.8\nrestitution: 0\n";
        let (part, diagnostics) = part_from("cube", text);
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        let part = part.expect("a part");
        assert_eq!((part.mass_kg, part.friction, part.restitution), (Some(0.03), 0.8, 0.0));
        assert_eq!(part.mass_or_default(), 0.03);
        // The ends of the ranges are allowed.
        let text = "name: cube\nshape: { box: [0.1, 0.2, 0.05] }\nfriction: 0\nrestitution: 1\n";
        let part = part_from("cube", text).0.expect("a part");
        assert_eq!((part.friction, part.restitution), (0.0, 1.0));
    }

    #[test]
    fn a_part_with_a_bad_physical_key_is_refused_with_every_problem() {
        let text = "name: cube\nshape: { box: [0.1, 0.2, 0.05] }\nmass: 0\nfriction: -0.1\nrestitution: 1.5\n";
        let (part, diagnostics) = part_from("cube", text);
        assert!(part.is_none());
        let codes: Vec<Code> = diagnostics.iter().map(|d| d.code).collect();
        assert_eq!(codes, [Code::InvalidValue; 3], "{diagnostics:?}");
    }

    #[test]
    fn world_objects_get_the_defaults_or_the_given_values() {
        let text = "table: { size: [1, 1, 0.7], at: [0, 0] }\nobjects:\n  \
            plain: { shape: { box: [0.1, 0.1, 0.1] }, at: [0, 0] }\n  \
            given: { shape: { box: [0.1, 0.1, 0.1] }, at: [0.3, 0], mass: 0.2kg, friction: 0.3, restitution: 0.5 }\n";
        let mut sources = SourceMap::new();
        let file = sources.add(Path::new("w.world.yaml"), text.to_string());
        let (root, mut diagnostics) = yaml::parse(file, sources.get(file));
        let world =
            world::read_world(&mut Reader { diagnostics: &mut diagnostics }, &root.expect("YAML"), Path::new(""));
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        let objects = world.expect("a world").objects;
        let (plain, given) = (&objects[0], &objects[1]);
        assert_eq!((plain.mass_kg, plain.friction, plain.restitution), (None, 0.5, 0.1));
        assert!((plain.mass_or_default() - 1.05).abs() < 1e-12, "{}", plain.mass_or_default());
        assert_eq!((given.mass_kg, given.friction, given.restitution), (Some(0.2), 0.3, 0.5));
        assert_eq!(given.mass_or_default(), 0.2);
    }
}
