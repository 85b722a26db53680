//! Loading a robot: the sidecar YAML (DESIGN.md "Robot description"), the URDF it names, and
//! the collision meshes. Every problem is a diagnostic: in the sidecar at its key, in the
//! URDF at the element it is about.

use super::chain::{SerialChain, WholeBodyChain};
use super::urdf::{self, Element, ElementError, MeshPaths};
use super::{
    BaseLimits, Camera, DEFAULT_FINGER_MASS_KG, DEFAULT_MAX_FORCE_N, GraspType, Gripper, JointId, Lidar, LinkId, Robot,
    tree,
};
use crate::diag::{At, Code, Diagnostic, FileId, SourceMap, Span, did_you_mean, display_name};
use crate::geom::Iso3;
use crate::geom::units::Dimension;
use crate::yaml::{self, Accepts, KeyPath, Mapping, Node, Reader};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The built-in robot's sidecar, as shipped in `robots/default/robot.yaml`.
pub const BUILTIN_SIDECAR: &str = include_str!("../../robots/default/robot.yaml");
const BUILTIN_URDF: &str = include_str!("../../robots/default/robot.urdf");
/// How the built-in robot's files are named in messages.
const BUILTIN_DIR: &str = "robots/default (built in)";

#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// Folders in which `package://NAME/...` mesh paths are looked for (as NAME/...).
    pub package_paths: Vec<PathBuf>,
}

/// Loads the robot described by the sidecar file at `path`.
pub fn load(path: &Path, options: &LoadOptions, sources: &mut SourceMap) -> (Option<Robot>, Vec<Diagnostic>) {
    load_named(path, None, options, sources)
}

/// Loads the robot described by the sidecar file at `path`, which a program names at
/// `named_at` (where a missing file is reported).
pub fn load_named(
    path: &Path,
    named_at: Option<Span>,
    options: &LoadOptions,
    sources: &mut SourceMap,
) -> (Option<Robot>, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("urdf") || e.eq_ignore_ascii_case("xml")) {
        let message = format!("`{}` is a URDF; a robot is named by its YAML description", display_name(path));
        let help = "name the `.yaml` file whose `urdf:` points at this URDF (see docs/robots.md)";
        let d = match named_at {
            Some(span) => Diagnostic::new(Code::ProgramStructure, span, message),
            None => Diagnostic::unplaced(Code::ProgramStructure, message),
        };
        return (None, vec![d.help(help)]);
    }
    let Some(root) = yaml::read_file(path, named_at, "robot description", sources, &mut diagnostics) else {
        return (None, diagnostics);
    };
    let dir = path.parent().unwrap_or(Path::new(""));
    let robot = Loader { sources, diagnostics: &mut diagnostics, options }.robot(&root, Some(dir));
    (robot, diagnostics)
}

/// Loads the robot compiled into the binary (`robot default`).
pub fn load_builtin(sources: &mut SourceMap) -> (Option<Robot>, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    let file = sources.add(&Path::new(BUILTIN_DIR).join("robot.yaml"), BUILTIN_SIDECAR.to_string());
    let (root, parse_diagnostics) = yaml::parse(file, sources.get(file));
    diagnostics.extend(parse_diagnostics);
    let Some(root) = root else {
        return (None, diagnostics);
    };
    let options = LoadOptions::default();
    let robot = Loader { sources, diagnostics: &mut diagnostics, options: &options }.robot(&root, None);
    (robot, diagnostics)
}

struct Loader<'a> {
    sources: &'a mut SourceMap,
    diagnostics: &'a mut Vec<Diagnostic>,
    options: &'a LoadOptions,
}

const SIDECAR_KEYS: &[&str] = &["urdf", "base", "arm", "gripper", "cameras", "lidars"];

impl Loader<'_> {
    fn push(&mut self, d: Diagnostic) {
        self.diagnostics.push(d);
    }

    /// `dir` is the sidecar's folder, `None` for the built-in robot.
    fn robot(&mut self, root: &Node, dir: Option<&Path>) -> Option<Robot> {
        let file = KeyPath::File("robot description");
        let mut r = Reader { diagnostics: self.diagnostics };
        let top = r.mapping(root, &file, SIDECAR_KEYS, &["urdf", "arm"])?;
        let urdf_node = top.get("urdf")?;
        let urdf_name = r.string(urdf_node, &file.key("urdf"))?;
        // Every section is read before giving up, so that one run reports all its problems.
        let base = match top.get("base") {
            Some(n) => read_base(&mut r, n, &file.key("base")),
            None => Some((["x".into(), "y".into(), "theta".into()], BaseLimits::default())),
        };
        let arm_path = file.key("arm");
        let arm =
            top.get("arm").and_then(|n| r.mapping(n, &arm_path, &["root", "tip", "acceleration"], &["root", "tip"]));
        let acceleration = match arm.as_ref().and_then(|a| a.get("acceleration")) {
            Some(n) => r.positive(n, &arm_path.key("acceleration"), Dimension::Unitless).map(Some),
            None => Some(None),
        };

        let (urdf_file, urdf_text, urdf_dir) = self.urdf_text(dir, &urdf_name, urdf_node.span)?;
        let description = match urdf::parse(&urdf_text) {
            Ok(d) => d,
            Err(e) => {
                let bytes = e.value_bytes();
                self.push(e.at(Span::new(urdf_file, bytes.start, bytes.end)));
                return None;
            }
        };
        let paths = MeshPaths { urdf_dir: urdf_dir.as_deref(), package_paths: &self.options.package_paths };
        let mut converted = urdf::convert(&description, &paths);
        let mut failed = false;
        // A name defined again is reported at each repetition, the first definition labelled.
        let mut repeated: HashMap<(&'static str, String), usize> = HashMap::new();
        for problem in std::mem::take(&mut converted.problems) {
            let element = problem.element();
            let mut place = (element_span(&urdf_text, urdf_file, element), None);
            if matches!(problem, ElementError::LinkTwice { .. } | ElementError::JointTwice { .. }) {
                let seen = repeated.entry((element.tag(), element.name().to_string())).or_default();
                *seen += 1;
                let spans = element_spans(&urdf_text, urdf_file, element);
                if let (Some(&first), Some(&again)) = (spans.first(), spans.get(*seen)) {
                    place = (again, Some(first));
                }
            }
            let d = match place {
                (span, Some(first)) => problem.at(span).label(first, "first defined here"),
                (span, None) => problem.at(span),
            };
            failed |= d.is_error();
            self.push(d);
        }
        let tree = if failed { None } else { self.tree(&mut converted, &urdf_text, urdf_file) };
        let names = Names { links: &converted.links, joints: &converted.joints };

        // Gripper, cameras and lidars name links and joints: checked whenever the URDF converted.
        let mut r = Reader { diagnostics: self.diagnostics };
        let gripper = match top.get("gripper") {
            Some(n) => read_gripper(&mut r, n, &file.key("gripper"), &names).map(Some),
            None => Some(None),
        };
        let cameras = top
            .get("cameras")
            .map_or_else(|| Some(Vec::new()), |n| read_cameras(&mut r, n, &file.key("cameras"), &names));
        let lidars =
            top.get("lidars").map_or_else(|| Some(Vec::new()), |n| read_lidars(&mut r, n, &file.key("lidars"), &names));

        // The arm chain.
        let arm = arm?;
        let find_link =
            |r: &mut Reader, key: &str| -> Option<LinkId> { link_named(r, &names, arm.get(key)?, &arm_path.key(key)) };
        let arm_root = find_link(&mut r, "root");
        let arm_tip = find_link(&mut r, "tip");
        let (root_link, topological) = tree?;
        let (arm_root, arm_tip) = (arm_root?, arm_tip?);
        let chain_problem = |e: String| {
            Diagnostic::new(Code::Chain, arm.get("tip").map_or(arm.span, |n| n.span), e)
                .help("`arm.root` and `arm.tip` name the ends of the serial chain used for IK; the tip must be a descendant of the root")
        };
        let serial = match SerialChain::try_new(&converted.links, &converted.joints, arm_root, arm_tip) {
            Ok(c) if c.joints.is_empty() => {
                self.push(chain_problem("the arm chain has no movable joint".into()));
                return None;
            }
            Ok(c) => c,
            Err(e) => {
                self.push(chain_problem(e.to_string()));
                return None;
            }
        };
        let base_from_arm_root = self.base_to_arm_root(&converted, root_link, arm_root, &urdf_text, urdf_file)?;
        let mut joints = converted.joints;
        let acceleration = acceleration?;
        let mut unlimited = Vec::new();
        for cj in &serial.joints {
            let joint = &mut joints[cj.joint.0 as usize];
            match acceleration {
                Some(a) if !joint.limits.acceleration.is_finite() => joint.limits.acceleration = a,
                _ if !joint.limits.acceleration.is_finite() => unlimited.push(format!("`{}`", joint.name)),
                _ => {}
            }
        }
        if !unlimited.is_empty() {
            self.push(
                Diagnostic::new(Code::Assumed, arm.span, format!("arm joints {} have no acceleration limit", unlimited.join(", ")))
                    .help("set `arm.acceleration` in the robot description, or `acceleration` in the joints' `<limit>` (URDF 1.2)"),
            );
        }
        // The chain copies joint limits: make it again with the accelerations filled in.
        let serial = SerialChain::try_new(&converted.links, &joints, arm_root, arm_tip).ok()?;
        let (virtual_names, base) = base?;
        let robot = Robot {
            name: converted.name,
            links: converted.links,
            joints,
            root: root_link,
            topological,
            chain: WholeBodyChain { virtual_names, base_from_arm_root, arm: serial },
            base,
            gripper: gripper?,
            cameras: cameras?,
            lidars: lidars?,
        };
        let errors = self.diagnostics.iter().any(|d| d.is_error());
        (!errors).then_some(robot)
    }

    /// The URDF's file id, text and folder (`None` folder for the built-in robot).
    fn urdf_text(
        &mut self,
        dir: Option<&Path>,
        urdf_name: &str,
        named_at: Span,
    ) -> Option<(FileId, String, Option<PathBuf>)> {
        match dir {
            Some(dir) => {
                let path = dir.join(urdf_name);
                match crate::diag::read_input_text(&path) {
                    Ok(text) => {
                        let file = self.sources.add(&path, text.clone());
                        Some((file, text, Some(path.parent().unwrap_or(Path::new("")).to_path_buf())))
                    }
                    Err(e) => {
                        self.push(
                            Diagnostic::new(
                                Code::ProgramStructure,
                                named_at,
                                format!(
                                    "cannot read the URDF `{}`: {}",
                                    display_name(&path),
                                    crate::diag::io_reason(&e)
                                ),
                            )
                            .help("the URDF path is relative to the robot description's folder"),
                        );
                        None
                    }
                }
            }
            None if urdf_name == "robot.urdf" => {
                let file = self.sources.add(&Path::new(BUILTIN_DIR).join("robot.urdf"), BUILTIN_URDF.to_string());
                Some((file, BUILTIN_URDF.to_string(), None))
            }
            None => {
                self.push(
                    Diagnostic::new(
                        Code::ProgramStructure,
                        named_at,
                        format!("the built-in robot has no URDF `{urdf_name}`"),
                    )
                    .help("the built-in robot's URDF is `robot.urdf`"),
                );
                None
            }
        }
    }

    /// The kinematic tree, or its problems reported at the URDF elements.
    fn tree(&mut self, converted: &mut urdf::Converted, text: &str, file: FileId) -> Option<(LinkId, Vec<JointId>)> {
        match tree::build(&mut converted.links, &converted.joints) {
            Ok(t) => Some(t),
            Err(errors) => {
                for e in errors {
                    let element = match &e {
                        tree::TreeError::TwoParents { second, .. } => Element::Joint(second),
                        tree::TreeError::Cycle { joints } => Element::Joint(&joints[0]),
                        // The last root listed is usually the stray one.
                        tree::TreeError::Roots { links } => Element::Link(links.last().map_or("", String::as_str)),
                    };
                    self.push(
                        Diagnostic::new(Code::KinematicTree, element_span(text, file, element), e.to_string())
                            .help("a robot's links form one tree: one root link, every other link the child of exactly one joint"),
                    );
                }
                None
            }
        }
    }

    /// The arm root's pose in the base frame. Movable joints between the base and the arm root
    /// are held at 0 (with a warning).
    fn base_to_arm_root(
        &mut self,
        c: &urdf::Converted,
        root: LinkId,
        arm_root: LinkId,
        text: &str,
        file: FileId,
    ) -> Option<Iso3> {
        let mut pose = Iso3::identity();
        let mut link = arm_root;
        while link != root {
            let j = &c.joints[c.links[link.0 as usize].parent_joint?.0 as usize];
            if j.kind.is_movable() {
                self.push(
                    Diagnostic::new(
                        Code::Assumed,
                        element_span(text, file, Element::Joint(&j.name)),
                        format!(
                            "joint `{}` lies between the base and the arm root; the whole-body chain holds it at 0",
                            j.name
                        ),
                    )
                    .help("make `arm.root` a link below it to let IK use it"),
                );
            }
            pose = j.parent_from_origin * j.motion(0.0) * pose;
            link = j.parent;
        }
        Some(pose)
    }
}

fn read_base(r: &mut Reader, node: &Node, path: &KeyPath) -> Option<([String; 3], BaseLimits)> {
    let m = r.mapping(node, path, &["type", "virtual_joints", "limits", "clearance"], &[])?;
    let mut ok = true;
    if let Some(t) = m.get("type") {
        let kind = r.string(t, &path.key("type"));
        if kind.as_deref().is_some_and(|k| k != "omni") {
            r.push(
                Diagnostic::new(
                    Code::InvalidValue,
                    t.span,
                    format!("base type `{}` is not supported", kind.as_deref().unwrap_or_default()),
                )
                .help("skillasm models omnidirectional bases (`type: omni`)"),
            );
        }
        ok &= kind.as_deref() == Some("omni");
    }
    let mut names = ["x".to_string(), "y".to_string(), "theta".to_string()];
    if let Some(n) = m.get("virtual_joints") {
        let p = path.key("virtual_joints");
        match r.list(n, &p, "three names") {
            Some(items) if items.len() == 3 => {
                for (i, item) in items.iter().enumerate() {
                    match r.string(item, &p.index(i)) {
                        Some(name) if names[..i].contains(&name) => {
                            r.push(
                                Diagnostic::new(Code::Schema, item.span, format!("`{p}` names `{name}` twice"))
                                    .help("the base's three virtual joints need three different names"),
                            );
                            ok = false;
                        }
                        Some(name) => names[i] = name,
                        None => ok = false,
                    }
                }
            }
            Some(items) => {
                r.push(
                    Diagnostic::new(Code::Schema, n.span, format!("`{p}` must name 3 joints, found {}", items.len()))
                        .help("write `[x, y, theta]`"),
                );
                ok = false;
            }
            None => ok = false,
        }
    }
    let mut limits = BaseLimits::default();
    if let Some(n) = m.get("limits") {
        let p = path.key("limits");
        match r.mapping(n, &p, &["v", "w", "a", "alpha"], &[]) {
            Some(l) => {
                for (key, slot) in [
                    ("v", &mut limits.v_m_s),
                    ("w", &mut limits.w_rad_s),
                    ("a", &mut limits.a_m_s2),
                    ("alpha", &mut limits.alpha_rad_s2),
                ] {
                    if let Some(v) = l.get(key) {
                        match r.positive(v, &p.key(key), Dimension::Unitless) {
                            Some(value) => *slot = value,
                            None => ok = false,
                        }
                    }
                }
            }
            None => ok = false,
        }
    }
    if let Some(n) = m.get("clearance") {
        let p = path.key("clearance");
        match r.number(n, &p, Dimension::Length) {
            Some(v) if v >= 0.0 => limits.clearance_m = v,
            Some(v) => {
                r.push(
                    Diagnostic::new(Code::InvalidValue, n.span, format!("`{p}` must not be negative, found {v}"))
                        .help("the gap base motions keep from the table, obstacles and walls, in metres, like `0.03`"),
                );
                ok = false;
            }
            None => ok = false,
        }
    }
    ok.then_some((names, limits))
}

/// Link and joint lookup by name, before the robot is assembled.
struct Names<'a> {
    links: &'a [super::Link],
    joints: &'a [super::Joint],
}

impl Names<'_> {
    fn link_id(&self, name: &str) -> Option<LinkId> {
        self.links.iter().position(|l| l.name == name).map(|i| LinkId(i as u32))
    }

    fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name).map(|i| JointId(i as u32))
    }

    fn joint(&self, id: JointId) -> &super::Joint {
        &self.joints[id.0 as usize]
    }
}

/// The link a name in the sidecar stands for; an unknown name is reported with a suggestion.
fn link_named(r: &mut Reader, robot: &Names, node: &Node, path: &KeyPath) -> Option<LinkId> {
    let name = r.string(node, path)?;
    let link = robot.link_id(&name);
    if link.is_none() {
        let help = did_you_mean(&name, robot.links.iter().map(|l| l.name.as_str()))
            .unwrap_or_else(|| "name a link of the URDF".into());
        r.push(Diagnostic::new(Code::UnknownName, node.span, format!("the URDF has no link `{name}`")).help(help));
    }
    link
}

fn joint_named(r: &mut Reader, robot: &Names, node: &Node, path: &KeyPath) -> Option<JointId> {
    let name = r.string(node, path)?;
    match robot.joint_id(&name) {
        Some(j) if robot.joint(j).kind.is_movable() => Some(j),
        Some(_) => {
            r.push(
                Diagnostic::new(Code::InvalidValue, node.span, format!("`{name}` is a fixed joint"))
                    .help("gripper joints move"),
            );
            None
        }
        None => {
            let help = did_you_mean(&name, robot.joints.iter().map(|j| j.name.as_str()))
                .unwrap_or_else(|| "name a joint of the URDF".into());
            r.push(Diagnostic::new(Code::UnknownName, node.span, format!("the URDF has no joint `{name}`")).help(help));
            None
        }
    }
}

fn read_gripper(r: &mut Reader, node: &Node, path: &KeyPath, robot: &Names) -> Option<Gripper> {
    let m = r.mapping(node, path, GRIPPER_KEYS, &["joints", "max_width"])?;
    // The physical keys are read first, so that a problem elsewhere does not hide theirs.
    let max_force_n = r.number_or(
        m.get("max_force"),
        &path.key("max_force"),
        Dimension::Force,
        Accepts::Positive,
        DEFAULT_MAX_FORCE_N,
        &format!(
            "write the force each finger squeezes with, above 0, like `20N`, or leave `max_force` out for \
             {DEFAULT_MAX_FORCE_N} N"
        ),
    );
    let finger_mass_kg = r.number_or(
        m.get("finger_mass"),
        &path.key("finger_mass"),
        Dimension::Mass,
        Accepts::Positive,
        DEFAULT_FINGER_MASS_KG,
        &format!(
            "write each finger's mass, above 0, like `60g`, or leave `finger_mass` out for \
             {DEFAULT_FINGER_MASS_KG} kg"
        ),
    );
    let jp = path.key("joints");
    let items = r.list(m.get("joints")?, &jp, "joint names")?;
    let mut joints = Vec::new();
    for (i, item) in items.iter().enumerate() {
        joints.push(joint_named(r, robot, item, &jp.index(i))?);
    }
    let max_width_m = r.positive(m.get("max_width")?, &path.key("max_width"), Dimension::Length)?;
    let mut groups = Vec::new();
    if let Some(n) = m.get("groups") {
        let gp = path.key("groups");
        for (i, group) in r.list(n, &gp, "lists of joint names")?.iter().enumerate() {
            let ip = gp.index(i);
            let mut ids = Vec::new();
            for (k, item) in r.list(group, &ip, "joint names")?.iter().enumerate() {
                let id = joint_named(r, robot, item, &ip.index(k))?;
                if !joints.contains(&id) {
                    r.push(
                        Diagnostic::new(
                            Code::InvalidValue,
                            item.span,
                            format!("`{}` is in a group but not in `gripper.joints`", robot.joint(id).name),
                        )
                        .help("groups partition the gripper's actuated joints"),
                    );
                    return None;
                }
                ids.push(id);
            }
            groups.push(ids);
        }
    }
    let mut types = Vec::new();
    if let Some(n) = m.get("types") {
        let tp = path.key("types");
        let t = r.mapping(n, &tp, &[], &[])?;
        for (name, _, value) in t.entries() {
            let p = tp.key(name);
            let e = r.mapping(value, &p, &["open", "close"], &["open", "close"])?;
            let posture = |r: &mut Reader, key: &str| -> Option<Vec<f64>> {
                let kp = p.key(key);
                let node = e.get(key)?;
                let values: Vec<f64> = r
                    .list(node, &kp, "joint positions")?
                    .iter()
                    .enumerate()
                    .map(|(i, v)| r.number(v, &kp.index(i), Dimension::Unitless))
                    .collect::<Option<_>>()?;
                if values.len() != joints.len() {
                    r.push(
                        Diagnostic::new(
                            Code::Schema,
                            node.span,
                            format!("`{kp}` has {} positions for {} gripper joints", values.len(), joints.len()),
                        )
                        .help("give one position per joint of `gripper.joints`, in that order"),
                    );
                    return None;
                }
                for (v, &j) in values.iter().zip(&joints) {
                    if !robot.joint(j).limits.contains(*v) {
                        r.push(
                            Diagnostic::new(
                                Code::InvalidValue,
                                node.span,
                                format!("`{kp}` puts `{}` at {v}, outside its limits", robot.joint(j).name),
                            )
                            .help("postures stay within the joints' URDF limits"),
                        );
                        return None;
                    }
                }
                Some(values)
            };
            let open = posture(r, "open");
            let close = posture(r, "close");
            types.push(GraspType { name: name.to_string(), open: open?, close: close? });
        }
    }
    Some(Gripper { joints, groups, types, max_width_m, max_force_n: max_force_n?, finger_mass_kg: finger_mass_kg? })
}

const GRIPPER_KEYS: &[&str] = &["joints", "groups", "types", "max_width", "max_force", "finger_mass"];

fn read_cameras(r: &mut Reader, node: &Node, path: &KeyPath, robot: &Names) -> Option<Vec<Camera>> {
    let m = r.mapping(node, path, &[], &[])?;
    let cameras: Vec<Option<Camera>> =
        m.entries().map(|(name, _, value)| read_camera(r, name, value, &path.key(name), robot)).collect();
    cameras.into_iter().collect()
}

/// The most pixels a camera may have (16 megapixels): depth images are rendered and
/// fused pixel by pixel.
const MAX_CAMERA_PIXELS: u64 = 1 << 24;

const CAMERA_KEYS: &[&str] = &["link", "fx", "fy", "cx", "cy", "width", "height", "range", "noise"];

fn read_camera(r: &mut Reader, name: &str, node: &Node, path: &KeyPath, robot: &Names) -> Option<Camera> {
    let m: Mapping = r.mapping(node, path, CAMERA_KEYS, &["link", "fx", "fy", "width", "height", "range", "noise"])?;
    let link = link_named(r, robot, m.get("link")?, &path.key("link"))?;
    let fx = r.positive(m.get("fx")?, &path.key("fx"), Dimension::Unitless);
    let fy = r.positive(m.get("fy")?, &path.key("fy"), Dimension::Unitless);
    let pixels = |r: &mut Reader, key: &str| -> Option<u32> {
        let v = r.positive(m.get(key)?, &path.key(key), Dimension::Unitless)?;
        if v.fract() != 0.0 || v > 100_000.0 {
            r.push(
                Diagnostic::new(
                    Code::InvalidValue,
                    m.get(key)?.span,
                    format!("`{}` must be a whole number of pixels", path.key(key)),
                )
                .help("write it like `640`"),
            );
            return None;
        }
        Some(v as u32)
    };
    let width = pixels(r, "width");
    let height = pixels(r, "height");
    let range_node = m.get("range")?;
    let range = r.numbers::<2>(range_node, &path.key("range"), Dimension::Length);
    if let Some([near, far]) = range
        && !(near >= 0.0 && far > near)
    {
        r.push(
            Diagnostic::new(
                Code::InvalidValue,
                range_node.span,
                format!("`{}` must be [near, far] with 0 <= near < far", path.key("range")),
            )
            .help("write it like `[0.3, 4.0]` (metres)"),
        );
        return None;
    }
    let noise_node = m.get("noise")?;
    let noise = r.number(noise_node, &path.key("noise"), Dimension::Length);
    if noise.is_some_and(|n| n < 0.0) {
        r.push(
            Diagnostic::new(Code::InvalidValue, noise_node.span, "`noise` must not be negative")
                .help("the standard deviation of depth noise, in metres"),
        );
        return None;
    }
    let (width, height) = (width?, height?);
    if u64::from(width) * u64::from(height) > MAX_CAMERA_PIXELS {
        r.push(
            Diagnostic::new(
                Code::InvalidValue,
                m.get("width")?.span,
                format!("camera `{name}` has {width} x {height} pixels, more than {MAX_CAMERA_PIXELS} in all"),
            )
            .help(
                "the simulator renders every pixel of every image; describe the camera at the resolution it is used at",
            ),
        );
        return None;
    }
    let centre = |r: &mut Reader, key: &str, default: f64| match m.get(key) {
        Some(n) => r.number(n, &path.key(key), Dimension::Unitless),
        None => Some(default),
    };
    let cx = centre(r, "cx", f64::from(width) / 2.0)?;
    let cy = centre(r, "cy", f64::from(height) / 2.0)?;
    let [near, far] = range?;
    Some(Camera {
        name: name.to_string(),
        link,
        fx: fx?,
        fy: fy?,
        cx,
        cy,
        width_px: width,
        height_px: height,
        range_m: (near, far),
        noise_m: noise?,
    })
}

fn read_lidars(r: &mut Reader, node: &Node, path: &KeyPath, robot: &Names) -> Option<Vec<Lidar>> {
    let m = r.mapping(node, path, &[], &[])?;
    let lidars: Vec<Option<Lidar>> =
        m.entries().map(|(name, _, value)| read_lidar(r, name, value, &path.key(name), robot)).collect();
    lidars.into_iter().collect()
}

/// The most beams a scanner may have: the simulator casts every beam of every scan.
const MAX_LIDAR_BEAMS: f64 = 100_000.0;

/// The standard deviation of a scanner's range readings when `noise` is not given, metres.
const DEFAULT_LIDAR_NOISE_M: f64 = 0.01;

const LIDAR_KEYS: &[&str] = &["link", "angles", "beams", "range", "noise"];

/// One scanner. Every key is read before giving up, so that one run reports all its problems.
fn read_lidar(r: &mut Reader, name: &str, node: &Node, path: &KeyPath, robot: &Names) -> Option<Lidar> {
    let m: Mapping = r.mapping(node, path, LIDAR_KEYS, &["link", "angles", "beams", "range"])?;
    let link = m.get("link").and_then(|n| link_named(r, robot, n, &path.key("link")));
    let angles =
        m.get("angles").and_then(|n| {
            let angles_path = path.key("angles");
            let [first, last] = r.numbers::<2>(n, &angles_path, Dimension::Angle)?;
            // A full turn written in degrees may come out a rounding error above 2 pi.
            let problem = if first >= last {
                Some(format!("`{angles_path}` must be [first, last] with first < last"))
            } else if last - first > std::f64::consts::TAU + 1e-9 {
                Some(format!("`{angles_path}` spans {:.1} degrees, more than a full turn", (last - first).to_degrees()))
            } else {
                None
            };
            if let Some(message) = problem {
                r.push(Diagnostic::new(Code::InvalidValue, n.span, message).help(
                    "write the first and the last beam's angle about the link's z axis, like `[-135deg, 135deg]`",
                ));
                return None;
            }
            Some([first, last])
        });
    let beams = m.get("beams").and_then(|n| {
        let beams_path = path.key("beams");
        let v = r.number(n, &beams_path, Dimension::Unitless)?;
        if v < 1.0 || v.fract() != 0.0 || v > MAX_LIDAR_BEAMS {
            r.push(
                Diagnostic::new(
                    Code::InvalidValue,
                    n.span,
                    format!("`{beams_path}` must be a whole number from 1 to {MAX_LIDAR_BEAMS}, found {v}"),
                )
                .help("write how many beams a scan has, like `541` (270 degrees in 0.5 degree steps)"),
            );
            return None;
        }
        Some(v as usize)
    });
    let range = m.get("range").and_then(|n| {
        let range_path = path.key("range");
        let [near, far] = r.numbers::<2>(n, &range_path, Dimension::Length)?;
        if !(near >= 0.0 && far > near) {
            r.push(
                Diagnostic::new(
                    Code::InvalidValue,
                    n.span,
                    format!("`{range_path}` must be [near, far] with 0 <= near < far"),
                )
                .help("write it like `[0.05, 10.0]` (metres)"),
            );
            return None;
        }
        Some([near, far])
    });
    let noise = match m.get("noise") {
        None => Some(DEFAULT_LIDAR_NOISE_M),
        Some(n) => {
            let noise_path = path.key("noise");
            let v = r.number(n, &noise_path, Dimension::Length)?;
            if v < 0.0 {
                r.push(
                    Diagnostic::new(
                        Code::InvalidValue,
                        n.span,
                        format!("`{noise_path}` must not be negative, found {v}"),
                    )
                    .help("the standard deviation of a range reading, in metres, like `0.01`"),
                );
                None
            } else {
                Some(v)
            }
        }
    };
    Some(Lidar {
        name: name.to_string(),
        link: link?,
        angles_rad: angles?,
        beams: beams?,
        range_m: range?,
        noise_m: noise?,
    })
}

/// Where a `<joint name="...">` or `<link name="...">` stands in the URDF text (its name), or
/// the start of the file if it cannot be found.
fn element_span(text: &str, file: FileId, element: Element) -> Span {
    element_spans(text, file, element).first().copied().unwrap_or(Span::new(file, 0, 0))
}

/// Every place an element of that tag and name is written, in text order.
fn element_spans(text: &str, file: FileId, element: Element) -> Vec<Span> {
    let (tag, name) = (element.tag(), element.name());
    let mut spans = Vec::new();
    for quote in ['"', '\''] {
        let needle = format!("name={quote}{name}{quote}");
        for (at, _) in text.match_indices(&needle) {
            let open = text[..at].rfind('<');
            if let Some(open) = open
                && text[open + 1..].starts_with(tag)
                && !text[open..at].contains('>')
            {
                let start = at + 6;
                spans.push(Span::new(file, start, start + name.len()));
            }
        }
    }
    spans.sort_by_key(|s| s.start);
    spans
}
