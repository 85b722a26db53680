//! The whole of `skillasm grasp-unknown`: an object nobody described stands upright on a
//! table, the simulated head and hand cameras look at it from several views, the views are
//! fused into a p-SDF, the table is removed, a pinch is synthesized (section 4.6.3) and judged
//! on the object's true shape by the oracle.

use super::oracle::{self, Evaluation, Fingers};
use super::{PreTouch, SearchOptions, Synthesis, synthesize};
use crate::geom::shape::{Mesh, Shape};
use crate::geom::{Iso3, Pt3, Vec3};
use crate::perception::ransac::largest_cluster;
use crate::perception::{DepthCamera, DepthNoise, ObjectBox, Psdf, fit_plane, looking_at, remove_plane_and_box};
use crate::planning::RayCaster;
use rand::SeedableRng;
use rand::rngs::StdRng;

/// The table top's height in the scene (the built-in world's table).
pub const TABLE_TOP_M: f64 = 0.75;

/// What the run is asked to do.
#[derive(Clone, Debug, PartialEq)]
pub struct UnknownOptions {
    /// Views, taken in turn by the sensors.
    pub views: usize,
    /// The sensors and their cameras, by name (from the robot model).
    pub sensors: Vec<(String, DepthCamera)>,
    /// A depth noise for every sensor instead of its own.
    pub noise_m: Option<f64>,
    pub voxel_m: f64,
    pub truncation_m: f64,
    pub search: SearchOptions,
    pub fingers: Fingers,
    pub seed: u64,
}

impl UnknownOptions {
    /// The defaults of `grasp-unknown` with `sensors`: 8 views, each camera's own noise, 2 mm
    /// voxels, an 8 mm truncation band, the default search and fingers, seed 1.
    pub fn with_sensors(sensors: Vec<(String, DepthCamera)>) -> UnknownOptions {
        UnknownOptions {
            views: 8,
            sensors,
            noise_m: None,
            voxel_m: 0.002,
            truncation_m: 0.008,
            search: SearchOptions::default(),
            fingers: Fingers::default(),
            seed: 1,
        }
    }
}

/// Everything the run found.
#[derive(Clone, Debug)]
pub struct UnknownReport {
    /// Where the object stands: its mesh frame in the world.
    pub world_from_object: Iso3,
    pub model: Psdf,
    pub object_box: ObjectBox,
    pub synthesis: Synthesis,
    pub evaluation: Evaluation,
    /// Which sensor took each view, and from where.
    pub views: Vec<(String, Iso3)>,
}

/// Why no grasp came out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnknownError {
    #[error("no camera saw the object ({0} views)")]
    NotSeen(usize),
    #[error("the fused model has no surface")]
    NoSurface,
    #[error("no table plane was found in the fused points")]
    NoTable,
    #[error("nothing stands on the table in the fused model")]
    NothingOnTable,
    #[error("no grasp found: {0}")]
    NoGrasp(#[from] super::NoGrasp),
    #[error("cannot make the grid: {0}")]
    Grid(#[from] crate::perception::PsdfError),
}

/// Runs the pipeline on `mesh` (already checked closed and scaled, standing on z = 0 of its
/// own frame), placed at the table's centre.
pub fn grasp_unknown(mesh: &Mesh, options: &UnknownOptions) -> Result<UnknownReport, UnknownError> {
    let object = Shape::Mesh(mesh.clone());
    let world_from_object = Iso3::translation(0.0, 0.0, TABLE_TOP_M);
    let (table_pose, table) = table();
    let scene = RayCaster::new(&[(world_from_object, &object), (table_pose, &table)]);
    let (lo, hi) =
        mesh.vertices.iter().fold((Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)), |(lo, hi), v| {
            (lo.inf(&v.coords), hi.sup(&v.coords))
        });
    let size = (hi - lo).max();
    let centre = world_from_object * Pt3::from(0.5 * (lo + hi));
    let margin = 0.25 * size + 2.0 * options.truncation_m;
    let min =
        Pt3::new(centre.x - 0.5 * (hi.x - lo.x) - margin, centre.y - 0.5 * (hi.y - lo.y) - margin, TABLE_TOP_M - 0.02);
    let max = Pt3::new(
        centre.x + 0.5 * (hi.x - lo.x) + margin,
        centre.y + 0.5 * (hi.y - lo.y) + margin,
        TABLE_TOP_M + hi.z + margin,
    );
    let mut model = Psdf::new(min, max, options.voxel_m, options.truncation_m)?;
    let mut views = Vec::new();
    let mut seen = 0;
    for k in 0..options.views {
        let (name, camera) = &options.sensors[k % options.sensors.len().max(1)];
        let mut camera = camera.clone();
        if let Some(sigma_m) = options.noise_m {
            camera.noise = DepthNoise::Constant { sigma_m };
        }
        // A ring around the object, looking down at 40 degrees, at a distance the camera's
        // range and field of view suit: twice the object's size plus the near limit.
        let distance = (camera.range_m.0 + 2.5 * size).max(0.25);
        let a = k as f64 * std::f64::consts::TAU / options.views.max(1) as f64;
        let elevation = 40f64.to_radians();
        let eye = centre + Vec3::new(a.cos() * elevation.cos(), a.sin() * elevation.cos(), elevation.sin()) * distance;
        let pose = looking_at(eye, centre);
        let image = camera.render(&pose, &scene, options.seed ^ (k as u64 + 1));
        if image.returns() > 0 {
            seen += 1;
        }
        model.integrate(&image, &camera, &pose);
        views.push((name.clone(), pose));
    }
    if seen == 0 {
        return Err(UnknownError::NotSeen(options.views));
    }
    let search = SearchOptions { seed: options.seed, ..options.search.clone() };
    let (object_box, synthesis) = grasp_on_table(&model, &(centre + Vec3::z()), &search)?;
    let evaluation = oracle::evaluate(
        &RayCaster::new(&[(world_from_object, &object)]),
        &synthesis.best.world_from_tool,
        synthesis.best.width_m,
        &options.fingers,
    );
    Ok(UnknownReport { world_from_object, model, object_box, synthesis, evaluation, views })
}

/// The table the object stands on, as a solid: its pose and shape (1.2 by 0.8 m, its top at
/// [`TABLE_TOP_M`]).
pub fn table() -> (Iso3, Shape) {
    (
        Iso3::translation(0.0, 0.0, 0.5 * TABLE_TOP_M),
        Shape::Box { half_extents_m: Vec3::new(0.6, 0.4, 0.5 * TABLE_TOP_M) },
    )
}

/// Surface points closer than this belong to one cluster (at least two voxels).
const CLUSTER_LINK_M: f64 = 0.005;

/// From a fused model of an object on a table to a pinch: the table plane fitted by RANSAC
/// (its normal toward `above`), everything standing on it boxed, and the search of section
/// 4.6.3 run in that box. Everything above the table inside the model's grid counts as the
/// object.
pub fn grasp_on_table(
    model: &Psdf,
    above: &Pt3,
    search: &SearchOptions,
) -> Result<(ObjectBox, Synthesis), UnknownError> {
    let object_box = object_on_table(model, above, search.seed)?;
    let synthesis = synthesize(model, &object_box, search)?;
    Ok((object_box, synthesis))
}

/// The box of what stands on the table in a fused model: [`grasp_on_table`]'s first half,
/// its RANSAC seeded with `seed`.
pub fn object_on_table(model: &Psdf, above: &Pt3, seed: u64) -> Result<ObjectBox, UnknownError> {
    let points = model.surface_points();
    if points.is_empty() {
        return Err(UnknownError::NoSurface);
    }
    let mut rng = StdRng::seed_from_u64(seed);
    let table_fit = fit_plane(&points, crate::perception::ransac::TABLE_THRESHOLD_M, 256, &mut rng)
        .ok_or(UnknownError::NoTable)?
        .oriented_toward(above);
    // The object is the largest cluster standing on the table: specks of noise and anything
    // standing apart are left out of its box.
    let min_height_m = crate::perception::ransac::TABLE_MIN_HEIGHT_M;
    let above: Vec<Pt3> =
        points.iter().filter(|p| table_fit.plane.signed_distance(p) > min_height_m).copied().collect();
    let object = largest_cluster(&above, CLUSTER_LINK_M.max(2.0 * model.voxel_m));
    remove_plane_and_box(&object, &table_fit, min_height_m).ok_or(UnknownError::NothingOnTable)
}

/// The chosen grasp in the object's mesh frame, for `--json`.
pub fn grasp_json(report: &UnknownReport) -> serde_json::Value {
    let object_from_world = report.world_from_object.inverse();
    let best: &PreTouch = &report.synthesis.best;
    let tool = object_from_world * best.world_from_tool;
    let point = |p: &Pt3| {
        let q = object_from_world * p;
        [q.x, q.y, q.z]
    };
    let dir = |v: Vec3| {
        let w = object_from_world.rotation * v;
        [w.x, w.y, w.z]
    };
    let verdict = match &report.evaluation.verdict {
        oracle::Verdict::SuccessWithPrecision => "success with precision".to_string(),
        oracle::Verdict::Success => "success".to_string(),
        oracle::Verdict::Failure(f) => format!("failure: {f:?}"),
    };
    let q = tool.rotation.coords;
    serde_json::json!({
        "frame": "the object's mesh frame, after scaling (metres)",
        "contacts": best.contacts.iter().map(|c| point(&c.point)).collect::<Vec<_>>(),
        "approach": dir(best.world_from_tool.rotation * Vec3::z()),
        "closing": dir(best.world_from_tool.rotation * Vec3::y()),
        "width_m": best.width_m,
        "gripper": { "position": [tool.translation.x, tool.translation.y, tool.translation.z], "quaternion_xyzw": [q.x, q.y, q.z, q.w] },
        "p_success": best.probability,
        "samples_evaluated": report.synthesis.evaluated,
        "oracle": {
            "verdict": verdict,
            "displacement_m": report.evaluation.displacement_m,
            "rotation_deg": report.evaluation.rotation_rad.to_degrees(),
        },
    })
}
