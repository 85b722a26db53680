//! The simulated proximity sensors of thesis section 4.6.2 and fig. 4.10: a grid of rays on
//! each fingertip of a pinch, cast into the p-SDF along the closing direction; a RANSAC plane
//! fit of the hits gives the desired contact point and normal, and the patch counts only when
//! at least 80% of its points are inliers (a contact on a plane of two surfaces, not a point).
//! The thesis gives no inlier band; ours is the largest of 1 mm, one voxel (the model cannot
//! be flatter than its grid) and twice the p-SDF's sigma at the hits.
//!
//! The gripper's tool frame is that of `grasp::Grasp::object_from_tcp`: z the approach, y the
//! closing direction, the origin between the fingertips. Finger 0 stands at +y w/2 and closes
//! along -y, finger 1 at -y w/2 and closes along +y.

use super::psdf::Psdf;
use super::ransac::{PATCH_ITERATIONS, PATCH_THRESHOLD_M, fit_plane};
use crate::geom::{Dir3, Iso3, Pt3, Vec3};
use crate::grasp::criteria::Contact;
use rand::Rng;

/// A fingertip's sensor grid: `rays` x `rays` origins over a pad of `pad_m` x `pad_m`, in the
/// plane of the tool's x and z axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fingertips {
    pub pad_m: f64,
    pub rays: usize,
}

impl Default for Fingertips {
    /// Fig. 4.10's 25 frames: 5 x 5 rays, 4 mm apart.
    fn default() -> Self {
        Fingertips { pad_m: 0.016, rays: 5 }
    }
}

/// What one fingertip's sensors found.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    /// Where each ray met the surface, NaN for a ray that met nothing.
    pub hits: Vec<Pt3>,
    /// The contact for the success model; `None` when no plane could be fitted.
    pub contact: Option<Contact>,
}

/// Casts both fingertips' sensors for a pinch with its tool frame at `world_from_tool`,
/// opened to `width_m`.
pub fn sense_pinch(
    model: &Psdf,
    world_from_tool: &Iso3,
    width_m: f64,
    tips: &Fingertips,
    rng: &mut impl Rng,
) -> [Patch; 2] {
    let y = world_from_tool.rotation * Vec3::y();
    [1.0, -1.0].map(|side| {
        let closing = Dir3::new_normalize(-y * side);
        let centre = world_from_tool * Pt3::new(0.0, side * 0.5 * width_m, 0.0);
        sense_fingertip(model, world_from_tool, &centre, &closing, width_m, tips, rng)
    })
}

fn sense_fingertip(
    model: &Psdf,
    world_from_tool: &Iso3,
    centre: &Pt3,
    closing: &Dir3,
    reach_m: f64,
    tips: &Fingertips,
    rng: &mut impl Rng,
) -> Patch {
    let (x, z) = (world_from_tool.rotation * Vec3::x(), world_from_tool.rotation * Vec3::z());
    let n = tips.rays.max(1);
    let spacing = if n > 1 { tips.pad_m / (n - 1) as f64 } else { 0.0 };
    let mut hits = Vec::with_capacity(n * n);
    let mut distances = Vec::with_capacity(n * n);
    for a in 0..n {
        for b in 0..n {
            let offset =
                x * ((a as f64 - 0.5 * (n - 1) as f64) * spacing) + z * ((b as f64 - 0.5 * (n - 1) as f64) * spacing);
            let origin = centre + offset;
            match model.raycast(&origin, closing, reach_m) {
                Some(t) => {
                    hits.push(origin + closing.into_inner() * t);
                    distances.push(t);
                }
                None => {
                    hits.push(Pt3::new(f64::NAN, f64::NAN, f64::NAN));
                    distances.push(f64::NAN);
                }
            }
        }
    }
    // The inlier band: 1 mm, one voxel, or twice the model's own uncertainty at the hits,
    // whichever is largest (a surface fused from noisy views is rough at that scale, and
    // would otherwise fail the 80% rule everywhere; the uncertainty criterion, eq. 4.8, still
    // counts it).
    let sigmas: Vec<Option<f64>> = hits.iter().map(|h| model.sample(h).map(|s| s.1)).collect();
    let known: Vec<f64> = sigmas.iter().flatten().copied().collect();
    let mean_sigma = if known.is_empty() { 0.0 } else { known.iter().sum::<f64>() / known.len() as f64 };
    let threshold = PATCH_THRESHOLD_M.max(model.voxel_m).max(2.0 * mean_sigma);
    let contact = fit_plane(&hits, threshold, PATCH_ITERATIONS, rng).map(|fit| {
        // The normal out of the object, toward the finger.
        let plane = fit.plane.oriented_along(&-closing.into_inner());
        let inliers = &fit.inliers;
        let count = inliers.len().max(1) as f64;
        let mean = inliers.iter().fold(Vec3::zeros(), |s, &i| s + hits[i].coords) / count;
        let distance_m = inliers.iter().map(|&i| distances[i]).sum::<f64>() / count;
        let sigma_m = inliers.iter().filter_map(|&i| sigmas[i]).sum::<f64>() / count;
        Contact {
            point: plane.project(&Pt3::from(mean)),
            normal: plane.normal,
            inlier_fraction: fit.inlier_fraction,
            sigma_m,
            closing: *closing,
            distance_m,
        }
    });
    Patch { hits, contact }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::shape::Shape;
    use crate::grasp::criteria::{ObjectBox, Success, SuccessModel, evaluate_pinch};
    use crate::perception::{DepthCamera, DepthNoise, looking_at};
    use crate::planning::RayCaster;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    /// A 4 x 6 x 8 cm block (y the short side) fused noise-free from views around it.
    fn block_model() -> Psdf {
        let block = Shape::Box { half_extents_m: Vec3::new(0.03, 0.02, 0.04) };
        let scene = RayCaster::new(&[(Iso3::identity(), &block)]);
        let camera = DepthCamera::vga(DepthNoise::Constant { sigma_m: 0.0 });
        let mut model =
            Psdf::new(Pt3::new(-0.08, -0.08, -0.08), Pt3::new(0.08, 0.08, 0.08), 0.002, 0.006).expect("a grid");
        for k in 0..12 {
            let a = k as f64 * std::f64::consts::TAU / 12.0;
            let eye = Pt3::new(0.4 * a.cos(), 0.4 * a.sin(), if k % 2 == 0 { 0.25 } else { -0.25 });
            let pose = looking_at(eye, Pt3::origin());
            model.integrate(&camera.render(&pose, &scene, k), &camera, &pose);
        }
        model
    }

    #[test]
    fn a_pinch_across_a_block_finds_flat_opposed_patches_and_a_good_grasp() {
        let model = block_model();
        let mut rng = StdRng::seed_from_u64(4);
        // From above (z down), closing along the world's y, 7 cm open around the 4 cm side.
        let tool = Iso3::from_parts(
            Vec3::zeros().into(),
            crate::geom::Rot3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI),
        );
        let patches = sense_pinch(&model, &tool, 0.07, &Fingertips::default(), &mut rng);
        let contacts = patches.map(|p| p.contact.expect("a plane on each side"));
        for c in &contacts {
            assert!(c.inlier_fraction > 0.95, "{}", c.inlier_fraction);
            assert!(c.normal.dot(&c.closing) < -0.99, "the face looks back at its finger");
            assert!((c.distance_m - 0.015).abs() < 0.002, "1.5 cm from each pad: {}", c.distance_m);
            assert!((c.point.y.abs() - 0.02).abs() < 0.002, "on the block's face: {:?}", c.point);
        }
        let object = ObjectBox { center: Pt3::origin(), largest_side_m: 0.08 };
        let model = SuccessModel { offset_m: 0.015, ..SuccessModel::default() };
        let Ok(Success::Feasible(score)) = evaluate_pinch(&contacts, &object, &model) else { panic!("feasible") };
        assert!(score.probability > 0.9, "{score:?}");
    }

    #[test]
    fn a_pinch_above_the_object_senses_nothing() {
        let model = block_model();
        let mut rng = StdRng::seed_from_u64(4);
        // The pads span z 0.057 to 0.073, over the block's top at 0.04, inside the grid.
        let tool = Iso3::translation(0.0, 0.0, 0.065);
        let patches = sense_pinch(&model, &tool, 0.07, &Fingertips::default(), &mut rng);
        for p in &patches {
            assert!(p.hits.iter().all(|h| h.x.is_nan()));
            assert!(p.contact.is_none());
        }
    }
}
