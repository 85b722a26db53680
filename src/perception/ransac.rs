//! RANSAC plane segmentation, used twice in thesis chapter 4:
//!
//! - Table removal (section 4.8.2): "we first fit a bounding box to a point cloud that is
//!   segmented from the table". The dominant plane of the fused points is the table, the
//!   object is what lies above it, and [`remove_plane_and_box`] fits the box that
//!   initialises the pinch grasp.
//! - Contact patches (section 4.6.2, fig. 4.10): the 25 simulated proximity sensors of a
//!   fingertip hit the surface, "we use these points as inputs for a RANSAC plane
//!   segmentation \[136\]"; the patch is feasible when at least 80% of them are inliers (the
//!   threshold lives with the grasp criteria, `grasp::criteria::MIN_INLIER_FRACTION`), and
//!   the contact normal is the fit's normal, oriented toward the finger with
//!   [`Plane::oriented_toward`].
//!
//! The thesis gives neither the inlier distance nor the number of iterations: the constants
//! below are this crate's choices, each with its reason.
//!
//! The fit is the classic one (Fischler and Bolles): planes through three random points, the
//! one with the most points within the threshold wins, then least-squares refits (normal: the
//! eigenvector of the covariance with the smallest eigenvalue) replace the three-point plane,
//! the last on the final inliers, and the inliers are recomputed for the refitted plane.

use crate::geom::{Dir3, Iso3, Pt3, Rot3, Vec3, perpendicular};
use nalgebra::{Matrix3, SymmetricEigen};
use rand::Rng;
use rayon::prelude::*;

/// Inlier distance for the table plane (m): about three standard deviations of a structured
/// light sensor's depth noise at table-top range (1-2 mm at a metre), so that nearly all of
/// the table is an inlier while an object's bottom centimetre is not.
pub const TABLE_THRESHOLD_M: f64 = 0.005;

/// Height above the table below which points are taken for the table, not the object (m):
/// twice [`TABLE_THRESHOLD_M`], so the noisy fringe of the table stays out of the object's
/// box. The box still reaches down to the plane, so its height does not lose this margin.
pub const TABLE_MIN_HEIGHT_M: f64 = 2.0 * TABLE_THRESHOLD_M;

/// Inlier distance for a fingertip's contact patch (m). A 5 x 5 grid 4 mm apart (a 16 mm
/// fingertip pad) on a cylinder of radius 2 cm bulges 1.6 mm between its middle and its
/// edges, so the best plane is within 0.8 mm of every hit: a 1 mm band keeps such gently
/// curved patches feasible (all 25 inliers), a 1 cm radius is at the limit (80%), and a 5 mm
/// radius (40%) or a right-angled edge (60%), what the 80% criterion of section 4.6.2 is there
/// to reject, fail.
pub const PATCH_THRESHOLD_M: f64 = 0.001;

/// Probability that at least one sample is drawn from inliers only, used with
/// [`ransac_iterations`] for the defaults below.
pub const RANSAC_CONFIDENCE: f64 = 0.999;

/// Iterations for the table: [`ransac_iterations`] for a table that covers 30% of the points
/// (a cluttered or partly seen table) at [`RANSAC_CONFIDENCE`], 253, rounded up.
pub const TABLE_ITERATIONS: usize = 256;

/// Iterations for a contact patch: a feasible patch has at least 80% inliers, which needs 10
/// samples at [`RANSAC_CONFIDENCE`]; 25 points are cheap to score, so a margin costs nothing.
pub const PATCH_ITERATIONS: usize = 50;

/// The bands, in thresholds, of the least-squares refits after the sampling; the last ones at
/// the threshold itself refine the plane on its final inliers.
const REFIT_BAND_SCALES: [f64; 5] = [3.0, 2.0, 1.5, 1.0, 1.0];

/// The smallest sine of a sample's angles: three points closer to collinear than this span
/// no plane and the sample is skipped.
const MIN_SAMPLE_SINE: f64 = 1e-6;

/// Points x with `normal · x = offset`; the normal's side is "above" (positive distance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub normal: Dir3,
    /// Signed distance of the plane from the origin along `normal` (m).
    pub offset: f64,
}

impl Plane {
    /// The plane through `point` with the given normal.
    pub fn through(point: &Pt3, normal: Dir3) -> Plane {
        Plane { normal, offset: normal.dot(&point.coords) }
    }

    /// The plane through three points, its normal (b - a) x (c - a); `None` when they are
    /// (nearly) collinear or not finite.
    pub fn from_points(a: &Pt3, b: &Pt3, c: &Pt3) -> Option<Plane> {
        let (ab, ac) = (b - a, c - a);
        let cross = ab.cross(&ac);
        let norm = cross.norm();
        if !(norm.is_finite() && norm > MIN_SAMPLE_SINE * ab.norm() * ac.norm() && norm > 0.0) {
            return None;
        }
        Some(Plane::through(a, Dir3::new_unchecked(cross / norm)))
    }

    /// Signed distance of `p` from the plane (m), positive on the side the normal points to.
    pub fn signed_distance(&self, p: &Pt3) -> f64 {
        self.normal.dot(&p.coords) - self.offset
    }

    /// The foot of the perpendicular from `p` onto the plane.
    pub fn project(&self, p: &Pt3) -> Pt3 {
        p - self.normal.into_inner() * self.signed_distance(p)
    }

    /// The point of the plane nearest the origin.
    pub fn origin(&self) -> Pt3 {
        Pt3::from(self.normal.into_inner() * self.offset)
    }

    /// The same plane with its normal flipped, if needed, so that `p` lies on the normal's
    /// side (a point on the plane leaves it as it is): toward the camera for a table, toward
    /// the finger for a contact patch.
    pub fn oriented_toward(&self, p: &Pt3) -> Plane {
        if self.signed_distance(p) < 0.0 { self.flipped() } else { *self }
    }

    /// The same plane with its normal flipped, if needed, so that it makes an acute angle
    /// with `direction` (world up for a table; a perpendicular direction leaves it as it is).
    pub fn oriented_along(&self, direction: &Vec3) -> Plane {
        if self.normal.dot(direction) < 0.0 { self.flipped() } else { *self }
    }

    /// The same plane with the opposite normal.
    pub fn flipped(&self) -> Plane {
        Plane { normal: -self.normal, offset: -self.offset }
    }
}

/// The result of [`fit_plane`].
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneFit {
    /// The least-squares plane of the inliers. Its normal's sign is that of the winning
    /// sample, which is arbitrary: orient it with [`Plane::oriented_toward`] or
    /// [`Plane::oriented_along`], or [`PlaneFit::oriented_toward`].
    pub plane: Plane,
    /// Indices into the input of the points within the threshold of `plane`, ascending.
    pub inliers: Vec<usize>,
    /// `inliers.len()` over the number of input points, non-finite ones included: a ray
    /// that returned no hit (NaN) counts against a contact patch's feasibility.
    pub inlier_fraction: f64,
}

impl PlaneFit {
    /// The fit with its plane oriented toward `p` (see [`Plane::oriented_toward`]).
    pub fn oriented_toward(self, p: &Pt3) -> PlaneFit {
        PlaneFit { plane: self.plane.oriented_toward(p), ..self }
    }
}

/// Samples needed so that, with probability `confidence`, at least one three-point sample is
/// all inliers when a fraction `inlier_fraction` of the points are: log(1 - p) /
/// log(1 - w^3) (Fischler and Bolles). At least 1; inputs are clamped to (0, 1).
pub fn ransac_iterations(inlier_fraction: f64, confidence: f64) -> usize {
    let w = inlier_fraction.clamp(1e-3, 1.0);
    let p = confidence.clamp(0.0, 1.0 - 1e-12);
    let all_inliers = w.powi(3);
    if all_inliers >= 1.0 {
        return 1;
    }
    let n = (1.0 - p).ln() / (1.0 - all_inliers).ln();
    (n.ceil() as usize).max(1)
}

/// RANSAC plane fit: `iterations` planes through three distinct random points (degenerate
/// samples are drawn but skipped), the one with the most points within `threshold_m` wins
/// (the first drawn on ties), then least-squares refits (normal: the eigenvector of the
/// smallest eigenvalue of the covariance) on the points within 3, 2, 1.5 and 1 thresholds of
/// the current plane, the last at the threshold repeated, with the inliers recomputed after
/// each; the refit with the most inliers is kept (the latest on ties, the sampled plane if
/// none reaches its count). The wider bands first let the refit leave the chord of a curved
/// patch: on a 5 x 5 grid over a cylinder, refitting on the sample's own inliers stays tilted
/// by half the angle between grid columns.
///
/// Non-finite points are ignored: never sampled, never inliers. `None` for fewer than three
/// finite points, a threshold that is negative or not finite, or no non-degenerate sample
/// (all points collinear or coincident, or `iterations == 0`). The same `rng` state gives the
/// same fit.
pub fn fit_plane(points: &[Pt3], threshold_m: f64, iterations: usize, rng: &mut impl Rng) -> Option<PlaneFit> {
    if !(threshold_m.is_finite() && threshold_m >= 0.0) {
        return None;
    }
    let finite: Vec<usize> = (0..points.len()).filter(|&i| is_finite(&points[i])).collect();
    if finite.len() < 3 {
        return None;
    }
    // Draw every sample first, in order, so the rng is consumed the same way however the
    // scoring below is scheduled.
    let samples: Vec<Plane> = (0..iterations)
        .filter_map(|_| {
            let s = rand::seq::index::sample(rng, finite.len(), 3);
            Plane::from_points(&points[finite[s.index(0)]], &points[finite[s.index(1)]], &points[finite[s.index(2)]])
        })
        .collect();
    let counts: Vec<usize> =
        samples.par_iter().map(|plane| count_inliers(points, &finite, plane, threshold_m)).collect();
    // max_by_key keeps the last maximum; reversing makes it the first drawn.
    let (best, _) = counts.iter().enumerate().rev().max_by_key(|&(_, &c)| c)?;
    let sampled = samples[best];
    let sampled_inliers = inliers_of(points, &finite, &sampled, threshold_m);

    // Local optimisation (Chum, Matas and Kittler's LO-RANSAC): least-squares refits on the
    // points within a band that shrinks to the threshold. A curved patch's best plane passes
    // through none of its points, so no three-point sample finds it, and a refit on the
    // sample's own inliers alone stays on the chord it started from.
    let mut best = (sampled, sampled_inliers);
    let mut plane = sampled;
    for scale in REFIT_BAND_SCALES {
        let support = inliers_of(points, &finite, &plane, scale * threshold_m);
        let Some(refit) = least_squares_plane(points, &support) else { break };
        plane = refit.oriented_along(&plane.normal);
        let inliers = inliers_of(points, &finite, &plane, threshold_m);
        if inliers.len() >= best.1.len() {
            best = (plane, inliers);
        }
    }
    let (plane, inliers) = best;
    let inlier_fraction = inliers.len() as f64 / points.len() as f64;
    Some(PlaneFit { plane, inliers, inlier_fraction })
}

/// The object standing on a fitted plane, as a box: the points more than `min_height_m`
/// above `fit.plane` (on the side its normal points to; orient the plane toward the camera
/// or up first), boxed in a frame whose z is the plane normal, whose x and y are the principal
/// axes of the points' projection on the plane (2-D PCA, x the major axis) so that a long
/// object turned on the table gets a tight box, and whose z runs from the plane up to the
/// highest point. `None` when no point lies above.
///
/// Assumes one object on the table (section 4.8: "every time we place one object on the
/// table"): everything above the plane is boxed together, clutter included, and a second
/// object would widen the box. Segmenting several objects needs clustering first.
pub fn remove_plane_and_box(points: &[Pt3], fit: &PlaneFit, min_height_m: f64) -> Option<ObjectBox> {
    let plane = &fit.plane;
    let above: Vec<&Pt3> = points.iter().filter(|p| is_finite(p) && plane.signed_distance(p) > min_height_m).collect();
    if above.is_empty() {
        return None;
    }
    let z = plane.normal;
    let u = perpendicular(&z).into_inner();
    let v = z.cross(&u);
    let origin = plane.origin();
    let in_plane: Vec<(f64, f64)> = above.iter().map(|p| ((*p - origin).dot(&u), (*p - origin).dot(&v))).collect();

    let n = in_plane.len() as f64;
    let (mean_u, mean_v) = in_plane.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (mut cuu, mut cuv, mut cvv) = (0.0, 0.0, 0.0);
    for (x, y) in &in_plane {
        let (du, dv) = (x - mean_u, y - mean_v);
        cuu += du * du;
        cuv += du * dv;
        cvv += dv * dv;
    }
    // The major axis of the 2x2 covariance, in (-pi/2, pi/2] from u. A symmetric footprint
    // (cuv = 0, cuu = cvv) gives 0: any axes fit it equally well.
    let angle = 0.5 * (2.0 * cuv).atan2(cuu - cvv);
    let x_axis = u * angle.cos() + v * angle.sin();
    let y_axis = z.cross(&x_axis);

    let (mut lo, mut hi) = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
    lo.z = 0.0;
    for p in &above {
        let d = *p - origin;
        let local = Vec3::new(d.dot(&x_axis), d.dot(&y_axis), d.dot(&z));
        lo = lo.inf(&local);
        hi = hi.sup(&local);
    }
    let center_local = (lo + hi) / 2.0;
    let center = origin + x_axis * center_local.x + y_axis * center_local.y + z.into_inner() * center_local.z;
    let rotation = Rot3::from_basis_unchecked(&[x_axis, y_axis, z.into_inner()]);
    Some(ObjectBox {
        world_from_box: Iso3::from_parts(center.coords.into(), rotation),
        half_extents: (hi - lo) / 2.0,
        points: above.len(),
    })
}

/// The largest cluster of `points`: points are linked when they fall in the same or in
/// neighbouring cells of a grid of side `link_m` (26-neighbourhood), and the cluster with the
/// most points is returned. Separates an object from the specks a noisy view leaves on the
/// table, and from things standing apart from it.
pub fn largest_cluster(points: &[Pt3], link_m: f64) -> Vec<Pt3> {
    use std::collections::HashMap;
    let cell = |p: &Pt3| -> [i64; 3] { [0, 1, 2].map(|k| (p[k] / link_m).floor() as i64) };
    let finite: Vec<&Pt3> = points.iter().filter(|p| is_finite(p)).collect();
    let mut cells: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, p) in finite.iter().enumerate() {
        cells.entry(cell(p)).or_default().push(i);
    }
    let mut label: HashMap<[i64; 3], usize> = HashMap::new();
    let mut sizes: Vec<usize> = Vec::new();
    for start in cells.keys() {
        if label.contains_key(start) {
            continue;
        }
        let id = sizes.len();
        sizes.push(0);
        let mut stack = vec![*start];
        label.insert(*start, id);
        while let Some(c) = stack.pop() {
            sizes[id] += cells[&c].len();
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let n = [c[0] + dx, c[1] + dy, c[2] + dz];
                        if cells.contains_key(&n) && !label.contains_key(&n) {
                            label.insert(n, id);
                            stack.push(n);
                        }
                    }
                }
            }
        }
    }
    let Some(best) = (0..sizes.len()).max_by_key(|&i| sizes[i]) else { return Vec::new() };
    finite.into_iter().filter(|p| label[&cell(p)] == best).copied().collect()
}

/// A box around the points above a plane, from [`remove_plane_and_box`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectBox {
    /// The box's center and axes: z along the plane normal, x along the footprint's major
    /// axis, y = z x x.
    pub world_from_box: Iso3,
    /// Half the box's sides along its x, y, z (m); x >= y for an elongated footprint.
    pub half_extents: Vec3,
    /// How many points lie in the box (those above the height cut).
    pub points: usize,
}

impl ObjectBox {
    /// The box's center.
    pub fn center(&self) -> Pt3 {
        Pt3::from(self.world_from_box.translation.vector)
    }

    /// The box's largest side (m): l_bb of eq. 4.7.
    pub fn largest_side_m(&self) -> f64 {
        2.0 * self.half_extents.max()
    }
}

fn is_finite(p: &Pt3) -> bool {
    p.coords.iter().all(|c| c.is_finite())
}

fn count_inliers(points: &[Pt3], finite: &[usize], plane: &Plane, threshold_m: f64) -> usize {
    finite.iter().filter(|&&i| plane.signed_distance(&points[i]).abs() <= threshold_m).count()
}

fn inliers_of(points: &[Pt3], finite: &[usize], plane: &Plane, threshold_m: f64) -> Vec<usize> {
    finite.iter().copied().filter(|&i| plane.signed_distance(&points[i]).abs() <= threshold_m).collect()
}

/// The total least-squares plane of `points[indices]`: through their centroid, normal along
/// the covariance's eigenvector of smallest eigenvalue. `None` for fewer than three points or
/// a degenerate eigen-decomposition.
fn least_squares_plane(points: &[Pt3], indices: &[usize]) -> Option<Plane> {
    if indices.len() < 3 {
        return None;
    }
    let n = indices.len() as f64;
    let centroid = indices.iter().fold(Vec3::zeros(), |acc, &i| acc + points[i].coords / n);
    // Centring first keeps the covariance accurate far from the origin.
    let covariance = indices.iter().fold(Matrix3::zeros(), |acc, &i| {
        let d = points[i].coords - centroid;
        acc + d * d.transpose()
    }) / n;
    let eigen = SymmetricEigen::new(covariance);
    let smallest = eigen.eigenvalues.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).map(|(k, _)| k)?;
    let normal = eigen.eigenvectors.column(smallest).into_owned();
    let norm = normal.norm();
    if !(norm.is_finite() && norm > 0.5) {
        return None;
    }
    Some(Plane::through(&Pt3::from(centroid), Dir3::new_unchecked(normal / norm)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{angle_between, up};
    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use rand_distr::{Distribution, Normal};

    fn gauss(rng: &mut StdRng, sigma: f64) -> f64 {
        Normal::new(0.0, sigma).map(|n| n.sample(rng)).unwrap_or(0.0)
    }

    /// `n` points on `plane` within a square of side `size_m` around its origin, with normal
    /// noise of `sigma_m`.
    fn noisy_plane(rng: &mut StdRng, plane: &Plane, n: usize, size_m: f64, sigma_m: f64) -> Vec<Pt3> {
        let u = perpendicular(&plane.normal).into_inner();
        let v = plane.normal.cross(&u);
        (0..n)
            .map(|_| {
                let a = rng.random_range(-0.5..0.5) * size_m;
                let b = rng.random_range(-0.5..0.5) * size_m;
                plane.origin() + u * a + v * b + plane.normal.into_inner() * gauss(rng, sigma_m)
            })
            .collect()
    }

    /// Points on the five visible faces of a box (top and sides) standing on z = 0 in its own
    /// frame, about one every `spacing_m`, with noise `sigma_m`, mapped by `world_from_block`.
    fn block_points(rng: &mut StdRng, size: Vec3, world_from_block: &Iso3, spacing_m: f64, sigma_m: f64) -> Vec<Pt3> {
        let mut local = Vec::new();
        let steps = |len: f64| ((len / spacing_m).ceil() as usize).max(1);
        let (hx, hy) = (size.x / 2.0, size.y / 2.0);
        for i in 0..=steps(size.x) {
            let x = -hx + size.x * i as f64 / steps(size.x) as f64;
            for j in 0..=steps(size.y) {
                local.push(Pt3::new(x, -hy + size.y * j as f64 / steps(size.y) as f64, size.z));
            }
            for k in 0..=steps(size.z) {
                let z = size.z * k as f64 / steps(size.z) as f64;
                local.push(Pt3::new(x, -hy, z));
                local.push(Pt3::new(x, hy, z));
            }
        }
        for j in 0..=steps(size.y) {
            let y = -hy + size.y * j as f64 / steps(size.y) as f64;
            for k in 0..=steps(size.z) {
                let z = size.z * k as f64 / steps(size.z) as f64;
                local.push(Pt3::new(-hx, y, z));
                local.push(Pt3::new(hx, y, z));
            }
        }
        local
            .into_iter()
            .map(|p| {
                let noise = Vec3::new(gauss(rng, sigma_m), gauss(rng, sigma_m), gauss(rng, sigma_m));
                world_from_block * p + noise
            })
            .collect()
    }

    /// A fingertip's 5 x 5 proximity-sensor hits (fig. 4.10), `spacing_m` apart along the
    /// surface, on a cylinder of radius `radius_m` whose axis is y, centred on the top line.
    fn cylinder_patch(radius_m: f64, spacing_m: f64) -> Vec<Pt3> {
        let mut hits = Vec::new();
        for i in -2..=2 {
            let phi = i as f64 * spacing_m / radius_m;
            for j in -2..=2 {
                hits.push(Pt3::new(radius_m * phi.sin(), j as f64 * spacing_m, radius_m * phi.cos()));
            }
        }
        hits
    }

    #[test]
    fn the_largest_cluster_leaves_specks_and_a_far_object_out() {
        let mut points = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                points.push(Pt3::new(i as f64 * 0.004, j as f64 * 0.004, 0.02));
            }
        }
        points.push(Pt3::new(0.2, 0.0, 0.02));
        points.extend((0..20).map(|i| Pt3::new(0.5 + i as f64 * 0.004, 0.0, 0.02)));
        points.push(Pt3::new(f64::NAN, 0.0, 0.0));
        let cluster = largest_cluster(&points, 0.006);
        assert_eq!(cluster.len(), 100);
        assert!(cluster.iter().all(|p| p.x < 0.1));
        assert!(largest_cluster(&[], 0.006).is_empty());
    }

    #[test]
    fn noisy_plane_with_thirty_percent_outliers_is_recovered() {
        let mut rng = StdRng::seed_from_u64(11);
        let truth = Plane { normal: Dir3::new_normalize(Vec3::new(0.1, -0.2, 1.0)), offset: 0.75 };
        let mut points = noisy_plane(&mut rng, &truth, 700, 1.0, 0.001);
        for _ in 0..300 {
            let o = truth.origin();
            points.push(Pt3::new(
                o.x + rng.random_range(-0.5..0.5),
                o.y + rng.random_range(-0.5..0.5),
                o.z + rng.random_range(-0.5..0.5),
            ));
        }
        let fit = fit_plane(&points, TABLE_THRESHOLD_M, TABLE_ITERATIONS, &mut rng).expect("a plane");
        let plane = fit.plane.oriented_along(&truth.normal);
        assert!(angle_between(&plane.normal, &truth.normal).to_degrees() < 1.0, "{plane:?}");
        assert!((plane.offset - truth.offset).abs() < 0.002, "{plane:?}");
        // The 700 plane points plus the few outliers that fall into the 1 cm band.
        assert!((fit.inlier_fraction - 0.7).abs() < 0.03, "{}", fit.inlier_fraction);
        assert_eq!(fit.inlier_fraction, fit.inliers.len() as f64 / points.len() as f64);
        assert!(fit.inliers.iter().all(|&i| plane.signed_distance(&points[i]).abs() <= TABLE_THRESHOLD_M));
    }

    /// The scene of a block of `size` turned by `yaw_rad` on the table z = 0 at (0.1, -0.05),
    /// seen through `world_from_table`; returns the box found and the block's pose.
    fn box_on_table(seed: u64, size: Vec3, yaw_rad: f64, world_from_table: Iso3) -> (ObjectBox, Iso3) {
        let mut rng = StdRng::seed_from_u64(seed);
        let table = Plane { normal: up(), offset: 0.0 };
        let sigma = 0.0005;
        let mut local = noisy_plane(&mut rng, &table, 3000, 0.8, sigma);
        let table_from_block = Iso3::new(Vec3::new(0.1, -0.05, 0.0), Vec3::z() * yaw_rad);
        local.extend(block_points(&mut rng, size, &table_from_block, 0.004, sigma));
        let points: Vec<Pt3> = local.iter().map(|p| world_from_table * p).collect();
        let camera = world_from_table * Pt3::new(0.0, 0.0, 1.0);
        let fit = fit_plane(&points, TABLE_THRESHOLD_M, TABLE_ITERATIONS, &mut rng)
            .expect("the table")
            .oriented_toward(&camera);
        let found = remove_plane_and_box(&points, &fit, TABLE_MIN_HEIGHT_M).expect("the block");
        (found, world_from_table * table_from_block)
    }

    fn assert_box_matches(found: &ObjectBox, size: Vec3, world_from_block: &Iso3) {
        let tolerance = 0.003;
        assert!(
            (found.half_extents - size / 2.0).abs().max() < tolerance,
            "{:?} vs {:?}",
            found.half_extents,
            size / 2.0
        );
        // The block frame has its origin on the bottom face; the box's center is half up.
        let center = world_from_block * Pt3::new(0.0, 0.0, size.z / 2.0);
        assert!((found.center() - center).norm() < tolerance, "{:?} vs {center:?}", found.center());
        let box_z = Dir3::new_unchecked(found.world_from_box * Vec3::z());
        let block_z = Dir3::new_unchecked(world_from_block * Vec3::z());
        assert!(angle_between(&box_z, &block_z).to_degrees() < 1.0);
        // The long side is the box's x, up to its sign.
        let box_x = Dir3::new_unchecked(found.world_from_box * Vec3::x());
        let block_x = Dir3::new_unchecked(world_from_block * Vec3::x());
        let yaw_error = box_x.dot(&block_x).abs().min(1.0).acos();
        assert!(yaw_error.to_degrees() < 1.0, "yaw off by {} deg", yaw_error.to_degrees());
    }

    #[test]
    fn block_on_table_gives_its_size_and_yaw() {
        let size = Vec3::new(0.10, 0.04, 0.06);
        let yaw = 30f64.to_radians();
        let (found, world_from_block) = box_on_table(3, size, yaw, Iso3::translation(0.0, 0.0, 0.72));
        assert_box_matches(&found, size, &world_from_block);
        assert!((found.largest_side_m() - 0.10).abs() < 0.006);
    }

    #[test]
    fn block_on_tilted_table_gets_a_box_along_the_table_normal() {
        let size = Vec3::new(0.10, 0.04, 0.06);
        for (seed, yaw_deg) in [(4, -65.0), (5, 90.0), (6, 10.0)] {
            let world_from_table = Iso3::new(Vec3::new(0.3, -0.2, 0.8), Vec3::new(0.2, -0.1, 1.0));
            let (found, world_from_block) = box_on_table(seed, size, f64::to_radians(yaw_deg), world_from_table);
            assert_box_matches(&found, size, &world_from_block);
        }
    }

    #[test]
    fn nothing_above_the_plane_gives_no_box() {
        let mut rng = StdRng::seed_from_u64(8);
        let table = Plane { normal: up(), offset: 0.7 };
        let points = noisy_plane(&mut rng, &table, 500, 0.5, 0.0005);
        let fit = fit_plane(&points, TABLE_THRESHOLD_M, TABLE_ITERATIONS, &mut rng).expect("the table");
        let fit = fit.oriented_toward(&Pt3::new(0.0, 0.0, 2.0));
        assert_eq!(remove_plane_and_box(&points, &fit, TABLE_MIN_HEIGHT_M), None);
        // Below the table counts as nothing either.
        let below = [Pt3::new(0.0, 0.0, 0.5)];
        assert_eq!(remove_plane_and_box(&below, &fit, TABLE_MIN_HEIGHT_M), None);
    }

    #[test]
    fn patch_inlier_fraction_falls_as_curvature_rises() {
        let spacing = 0.004;
        let radii = [10.0, 0.05, 0.02, 0.01, 0.005, 0.003];
        let fractions: Vec<f64> = radii
            .iter()
            .map(|&r| {
                let hits = cylinder_patch(r, spacing);
                let mut rng = StdRng::seed_from_u64(21);
                let fit = fit_plane(&hits, PATCH_THRESHOLD_M, PATCH_ITERATIONS, &mut rng).expect("a patch plane");
                // With every hit an inlier the fit is symmetric and its normal the surface normal at
                // the patch's centre; with fewer, it is the normal at the inliers' centre.
                let normal = fit.plane.oriented_toward(&Pt3::new(0.0, 0.0, 2.0 * r)).normal;
                if fit.inlier_fraction == 1.0 {
                    assert!(angle_between(&normal, &up()).to_degrees() < 1.0, "r = {r}: {normal:?}");
                }
                fit.inlier_fraction
            })
            .collect();
        assert!(fractions.windows(2).all(|w| w[1] <= w[0]), "{fractions:?}");
        assert_eq!(fractions[0], 1.0);
        assert_eq!(fractions[2], 1.0, "a 2 cm cylinder is a feasible patch: {fractions:?}");
        assert!(fractions[3] >= 0.8, "a 1 cm one is at the limit: {fractions:?}");
        assert!(fractions[4] < 0.8, "a 5 mm cylinder is not: {fractions:?}");
        assert!(fractions[5] < fractions[1], "{fractions:?}");
    }

    #[test]
    fn patch_across_a_right_angled_edge_is_rejected() {
        // Two faces meeting at the grid's middle column: 15 hits on one face, 10 on the other.
        let spacing = 0.004;
        let mut hits = Vec::new();
        for i in -2..=2 {
            for j in -2..=2 {
                let s = i as f64 * spacing;
                let y = j as f64 * spacing;
                hits.push(if i <= 0 { Pt3::new(s, y, 0.0) } else { Pt3::new(0.0, y, -s) });
            }
        }
        let mut rng = StdRng::seed_from_u64(2);
        let fit = fit_plane(&hits, PATCH_THRESHOLD_M, PATCH_ITERATIONS, &mut rng).expect("a face");
        assert!((fit.inlier_fraction - 0.6).abs() < 1e-12, "{}", fit.inlier_fraction);
    }

    #[test]
    fn degenerate_inputs_give_none() {
        let mut rng = StdRng::seed_from_u64(1);
        let p = |x: f64, y: f64, z: f64| Pt3::new(x, y, z);
        let nan = Pt3::new(f64::NAN, 0.0, 0.0);
        let collinear: Vec<Pt3> = (0..10).map(|i| p(i as f64 * 0.1, 2.0 * i as f64 * 0.1, 0.3)).collect();
        let cases: Vec<(&str, Vec<Pt3>)> = vec![
            ("no points", vec![]),
            ("one point", vec![p(0.0, 0.0, 0.0)]),
            ("two points", vec![p(0.0, 0.0, 0.0), p(1.0, 0.0, 0.0)]),
            ("collinear", collinear),
            ("coincident", vec![p(0.1, 0.2, 0.3); 5]),
            ("all NaN", vec![nan; 6]),
            (
                "two finite and NaN",
                vec![p(0.0, 0.0, 0.0), nan, p(1.0, 0.0, 0.0), nan, Pt3::new(0.0, f64::INFINITY, 0.0)],
            ),
        ];
        for (name, points) in &cases {
            assert_eq!(fit_plane(points, 0.01, 100, &mut rng), None, "{name}");
        }
        let square = vec![p(0.0, 0.0, 0.0), p(1.0, 0.0, 0.0), p(0.0, 1.0, 0.0), p(1.0, 1.0, 0.0)];
        for threshold in [f64::NAN, -0.01, f64::INFINITY] {
            assert_eq!(fit_plane(&square, threshold, 100, &mut rng), None, "threshold {threshold}");
        }
        assert_eq!(fit_plane(&square, 0.01, 0, &mut rng), None, "no iterations");
        assert_eq!(Plane::from_points(&p(0.0, 0.0, 0.0), &p(1.0, 1.0, 1.0), &p(2.0, 2.0, 2.0)), None);
    }

    #[test]
    fn nan_points_are_ignored_and_count_as_outliers() {
        let mut rng = StdRng::seed_from_u64(5);
        let mut points = cylinder_patch(10.0, 0.004);
        points[3] = Pt3::new(f64::NAN, 0.0, 0.0);
        points[17] = Pt3::new(0.0, f64::NAN, f64::NAN);
        let fit = fit_plane(&points, PATCH_THRESHOLD_M, PATCH_ITERATIONS, &mut rng).expect("a plane");
        assert_eq!(fit.inliers.len(), 23);
        assert!(!fit.inliers.contains(&3) && !fit.inliers.contains(&17));
        assert!((fit.inlier_fraction - 23.0 / 25.0).abs() < 1e-12);
        let fit = fit.oriented_toward(&Pt3::new(0.0, 0.0, 100.0));
        assert!(angle_between(&fit.plane.normal, &up()).to_degrees() < 0.1);
        assert_eq!(remove_plane_and_box(&points, &fit, 1e-3), None);
    }

    #[test]
    fn same_seed_gives_the_same_fit() {
        let mut scene_rng = StdRng::seed_from_u64(9);
        let truth = Plane { normal: Dir3::new_normalize(Vec3::new(0.3, 0.1, 1.0)), offset: 0.4 };
        let mut points = noisy_plane(&mut scene_rng, &truth, 400, 0.6, 0.002);
        points.extend(noisy_plane(&mut scene_rng, &truth.flipped(), 300, 0.6, 0.05));
        let fit = |seed| fit_plane(&points, TABLE_THRESHOLD_M, 40, &mut StdRng::seed_from_u64(seed));
        assert_eq!(fit(77), fit(77));
        assert!(fit(77).is_some());
    }

    #[test]
    fn orienting_flips_the_normal_and_keeps_the_plane() {
        let plane = Plane::through(&Pt3::new(0.0, 0.0, 0.7), -up());
        let camera = Pt3::new(0.2, 0.1, 1.5);
        assert!(plane.signed_distance(&camera) < 0.0);
        let toward = plane.oriented_toward(&camera);
        assert!((toward.signed_distance(&camera) - 0.8).abs() < 1e-12);
        assert_eq!(toward, plane.oriented_along(&Vec3::z()));
        assert_eq!(toward.oriented_toward(&camera), toward);
        let on_plane = Pt3::new(3.0, -1.0, 0.7);
        assert!(toward.signed_distance(&on_plane).abs() < 1e-12 && plane.signed_distance(&on_plane).abs() < 1e-12);
        assert!((toward.project(&camera) - Pt3::new(0.2, 0.1, 0.7)).norm() < 1e-12);
        // (b - a) x (c - a) = y x x = -z.
        let turned = Plane::from_points(&Pt3::origin(), &Pt3::new(0.0, 1.0, 0.0), &Pt3::new(1.0, 0.0, 0.0));
        assert_eq!(turned.map(|p| (p.normal.into_inner(), p.offset)), Some((-Vec3::z(), 0.0)));
    }

    #[test]
    fn iteration_counts_follow_the_formula() {
        assert_eq!(ransac_iterations(0.5, 0.99), 35);
        assert_eq!(ransac_iterations(0.3, RANSAC_CONFIDENCE), 253);
        assert!(TABLE_ITERATIONS >= ransac_iterations(0.3, RANSAC_CONFIDENCE));
        assert!(PATCH_ITERATIONS >= ransac_iterations(0.8, RANSAC_CONFIDENCE));
        assert_eq!(ransac_iterations(1.0, 0.999), 1);
        assert!(ransac_iterations(0.0, 0.999) > 1_000_000);
    }
}
