//! The p-SDF of thesis section 4.5: a voxel grid over an object's region in which every voxel
//! holds a Gaussian belief N(mu, sigma^2) of its signed distance to the surface (eq. 4.10),
//! fused measurement by measurement with the product of Gaussians (eq. 4.14-4.17), each
//! sensor with its own sigma_sensor (eq. 4.11, 4.13).
//!
//! Sign: eq. 4.12 writes z_sdf = d(v, c) - z, positive behind the surface. We store its
//! negative, positive in front of the surface (outside), as signed distance functions usually
//! are; the update is the same either way.
//!
//! Eq. 4.12 measures the distance along the camera ray through the voxel, which is the
//! distance to the surface only where the ray meets it head-on (the case fig. 4.8 draws); at
//! an angle it is longer by 1 / cos of the angle, and views from the side pull the fused mean
//! away from the true distance (a noise-free sphere fused from 18 views came out 3 mm off one
//! voxel from its surface, normals 14 degrees off). So the ray distance is projected onto the
//! surface normal, estimated from the depth image itself (the cross product of the
//! neighbouring pixels' points): z_sdf * cos(angle), the cosine held at 0.2 or more; where a
//! pixel has no usable neighbours (an edge of the object) the ray distance is used as it is.
//!
//! Truncation: a voxel more than the truncation distance behind the measured surface is not
//! updated (the camera cannot see it); one more than that in front is updated with the
//! truncation distance (free space), so that fusion carves out what lies before the surface.
//! The band is the grid's truncation distance or [`BAND_SIGMAS`] times the pixel's sigma_sensor,
//! whichever is wider. The thesis gives one truncation for all; but a band narrower than the
//! noise cuts the measurements of a voxel on one side only (those that fall more than the band
//! behind it are dropped, those in front are kept), and the fused surface moves by a good part
//! of sigma: at 1 cm of noise on every camera and an 8 mm band, the grasps of the 15 test
//! objects moved a median 19 mm from the noise-free ones and 61% held on physics.
//!
//! A voxel never observed has no belief (infinite variance): its first measurement becomes its
//! mean, as eq. 4.16 gives in the limit sigma_{k-1} -> infinity.

use super::camera::{DepthCamera, DepthImage};
use crate::geom::{Dir3, Iso3, Pt3, Vec3};
use rayon::prelude::*;

/// Eq. 4.16 and 4.17: the belief N(mean, variance) after fusing a measurement z with variance
/// `measured_variance` into `prior`. An infinite prior variance means no belief yet.
pub fn fuse(prior: (f64, f64), z: f64, measured_variance: f64) -> (f64, f64) {
    let (mu, var) = prior;
    if var.is_infinite() {
        return (z, measured_variance);
    }
    let sum = var + measured_variance;
    ((mu * measured_variance + z * var) / sum, var * measured_variance / sum)
}

/// A box of pixels, `[u0, u1) x [v0, v1)`.
struct Window {
    u0: usize,
    v0: usize,
    u1: usize,
    v1: usize,
}

/// What a frame says at one pixel, for every voxel that falls in it.
#[derive(Clone, Copy, Default)]
struct Pixel {
    /// Depth along the optical axis; 0 for no return.
    depth: f32,
    /// Length of the pixel's ray per metre of depth.
    ray_per_depth: f32,
    /// |cos| of the angle between the ray and the surface normal (at least 0.2; 1 where the
    /// normal is unknown).
    incidence: f32,
    /// sigma_sensor^2 at the pixel's depth (at least `MIN_VARIANCE_M2`).
    variance: f32,
    /// The truncation band along the surface normal (see the module).
    band: f32,
}

/// How many of a pixel's sigma_sensor the truncation band spans at least (see the module).
pub const BAND_SIGMAS: f64 = 2.0;

/// The per-pixel table of a frame. The normal at a pixel comes from the points of the pixels
/// beside it; where a neighbour saw nothing, or lies across a depth jump (more than `jump_m`
/// plus ten pixel spacings), the incidence is taken as 1.
fn pixel_table(
    image: &DepthImage,
    camera: &DepthCamera,
    (jump_m, truncation_m): (f64, f64),
    window: &Window,
) -> Vec<Pixel> {
    let (w, h) = (image.width, image.height);
    let stride = window.u1.saturating_sub(window.u0);
    let rows = window.v1.saturating_sub(window.v0);
    // The pixel rays' x and y per metre of depth, by column and by row.
    let ray_x: Vec<f32> = (0..w).map(|i| ((i as f64 + 0.5 - camera.cx) / camera.fx) as f32).collect();
    let ray_y: Vec<f32> = (0..h).map(|j| ((j as f64 + 0.5 - camera.cy) / camera.fy) as f32).collect();
    let point = |i: usize, j: usize| -> nalgebra::Vector3<f32> {
        let d = image.depth_m[j * w + i];
        nalgebra::Vector3::new(ray_x[i] * d, ray_y[j] * d, d)
    };
    let spacing_per_depth = (2.0 / camera.fx.min(camera.fy)) as f32;
    let jump = jump_m as f32;
    let mut out = vec![Pixel::default(); stride * rows];
    out.par_chunks_mut(stride.max(1)).enumerate().for_each(|(row_index, row)| {
        let j = window.v0 + row_index;
        for (column, pixel) in row.iter_mut().enumerate() {
            let i = window.u0 + column;
            let depth = image.depth_m[j * w + i];
            if depth <= 0.0 {
                continue;
            }
            let mut incidence = 1.0f32;
            if i > 0 && j > 0 && i + 1 < w && j + 1 < h {
                let (l, r, u, d) = (point(i - 1, j), point(i + 1, j), point(i, j - 1), point(i, j + 1));
                let limit = 10.0 * spacing_per_depth * depth + jump;
                if l.z > 0.0 && r.z > 0.0 && u.z > 0.0 && d.z > 0.0 {
                    let (dx, dy) = (r - l, d - u);
                    if dx.z.abs() <= limit && dy.z.abs() <= limit {
                        let n = dx.cross(&dy);
                        let c = point(i, j);
                        let scale = n.norm() * c.norm();
                        if scale > 1e-20 {
                            incidence = (n.dot(&c) / scale).abs().max(0.2);
                        }
                    }
                }
            }
            let sigma = camera.noise.sigma_at(f64::from(depth));
            *pixel = Pixel {
                depth,
                ray_per_depth: (1.0 + ray_x[i] * ray_x[i] + ray_y[j] * ray_y[j]).sqrt(),
                incidence,
                variance: (sigma * sigma).max(MIN_VARIANCE_M2) as f32,
                band: (BAND_SIGMAS * sigma).max(truncation_m) as f32,
            };
        }
    });
    out
}

/// The smallest measurement variance fused: a noise-free sensor still gets (0.1 mm)^2, so that
/// two exact measurements average instead of dividing zero by zero.
pub const MIN_VARIANCE_M2: f64 = 1e-8;

/// Why a grid cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PsdfError {
    #[error("the voxel size {0} m must be positive")]
    BadVoxel(f64),
    #[error("the truncation distance {0} m must be positive")]
    BadTruncation(f64),
    #[error("the region from {min:?} to {max:?} is empty or not finite")]
    BadRegion { min: [f64; 3], max: [f64; 3] },
    #[error("the region needs {0} voxels; at most {MAX_VOXELS} fit")]
    TooLarge(usize),
}

/// The most voxels a grid may have (two f32 each: 1.6 GB at the limit).
pub const MAX_VOXELS: usize = 200_000_000;

/// A p-SDF over an axis-aligned box of the world.
#[derive(Clone, Debug)]
pub struct Psdf {
    /// The corner of voxel (0, 0, 0); voxel (i, j, k) is centred at
    /// `origin + voxel_m * (i + 0.5, j + 0.5, k + 0.5)`.
    pub origin: Pt3,
    pub voxel_m: f64,
    pub dims: [usize; 3],
    pub truncation_m: f64,
    mean: Vec<f32>,
    variance: Vec<f32>,
}

impl Psdf {
    /// A grid covering the box from `min` to `max` (rounded up to whole voxels), with no
    /// belief anywhere yet.
    pub fn new(min: Pt3, max: Pt3, voxel_m: f64, truncation_m: f64) -> Result<Psdf, PsdfError> {
        if !(voxel_m.is_finite() && voxel_m > 0.0) {
            return Err(PsdfError::BadVoxel(voxel_m));
        }
        if !(truncation_m.is_finite() && truncation_m > 0.0) {
            return Err(PsdfError::BadTruncation(truncation_m));
        }
        let extent = max - min;
        if !extent.iter().all(|e| e.is_finite() && *e > 0.0) || !min.coords.iter().all(|c| c.is_finite()) {
            return Err(PsdfError::BadRegion { min: min.coords.into(), max: max.coords.into() });
        }
        let dims = [0, 1, 2].map(|a| (extent[a] / voxel_m).ceil().max(1.0) as usize);
        let count = dims.iter().try_fold(1usize, |n, d| n.checked_mul(*d)).unwrap_or(usize::MAX);
        if count > MAX_VOXELS {
            return Err(PsdfError::TooLarge(count));
        }
        Ok(Psdf {
            origin: min,
            voxel_m,
            dims,
            truncation_m,
            mean: vec![0.0; count],
            variance: vec![f32::INFINITY; count],
        })
    }

    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.dims[1] + j) * self.dims[0] + i
    }

    /// The centre of voxel (i, j, k).
    pub fn centre(&self, i: usize, j: usize, k: usize) -> Pt3 {
        self.origin + Vec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * self.voxel_m
    }

    /// The belief of voxel (i, j, k) as (mean, sigma), if it was ever observed.
    pub fn voxel(&self, i: usize, j: usize, k: usize) -> Option<(f64, f64)> {
        if i >= self.dims[0] || j >= self.dims[1] || k >= self.dims[2] {
            return None;
        }
        let n = self.index(i, j, k);
        let var = self.variance[n];
        var.is_finite().then(|| (f64::from(self.mean[n]), f64::from(var).sqrt()))
    }

    /// How many voxels hold a belief.
    pub fn observed(&self) -> usize {
        self.variance.iter().filter(|v| v.is_finite()).count()
    }

    /// Fuses one depth image taken by `camera` at `world_from_camera` into every voxel it
    /// sees (eq. 4.12-4.17), with sigma_sensor from the camera's noise model at the measured
    /// depth. A voxel takes the depth of the pixel it falls in. Parallel over slices of the
    /// grid; what depends only on the pixel (its depth, the ray's length per unit of depth,
    /// the incidence, the sensor's variance) is worked out once per frame.
    pub fn integrate(&mut self, image: &DepthImage, camera: &DepthCamera, world_from_camera: &Iso3) {
        let camera_from_world = world_from_camera.inverse();
        let window = self.window(image, camera, &camera_from_world);
        let pixels = pixel_table(image, camera, (self.voxel_m, self.truncation_m), &window);
        let step = (camera_from_world.rotation * Vec3::new(self.voxel_m, 0.0, 0.0)).cast::<f32>();
        let (nx, ny) = (self.dims[0], self.dims[1]);
        let (fx, fy, cx, cy) = (camera.fx as f32, camera.fy as f32, camera.cx as f32, camera.cy as f32);
        let (u0, v0, u1, v1) = (window.u0 as f32, window.v0 as f32, window.u1 as f32, window.v1 as f32);
        let stride = window.u1 - window.u0;
        let this = &*self;
        let first_centres: Vec<Pt3> =
            (0..self.dims[2]).flat_map(|k| (0..ny).map(move |j| camera_from_world * this.centre(0, j, k))).collect();
        let slice = nx * ny;
        let (pu0, pv0) = (window.u0 as i32, window.v0 as i32);
        self.mean.par_chunks_mut(slice).zip(self.variance.par_chunks_mut(slice)).enumerate().for_each(
            |(k, (means, variances))| {
                // Per row, first where every voxel falls (straight-line arithmetic the compiler
                // can vectorize), then the updates.
                let mut pixel_of = vec![-1i32; nx];
                let mut depth_of = vec![0.0f32; nx];
                for j in 0..ny {
                    // In f32 from here: a hundred 2 mm steps drift by well under a micrometre.
                    let p0 = first_centres[k * ny + j].coords.cast::<f32>();
                    for (i, (slot, depth)) in pixel_of.iter_mut().zip(depth_of.iter_mut()).enumerate() {
                        let t = i as f32;
                        let (x, y, z) = (p0.x + t * step.x, p0.y + t * step.y, p0.z + t * step.z);
                        let inverse_z = 1.0 / z;
                        let u = fx * x * inverse_z + cx;
                        let v = fy * y * inverse_z + cy;
                        let inside = z > 0.0 && u >= u0 && v >= v0 && u < u1 && v < v1;
                        *slot = if inside { (v as i32 - pv0) * stride as i32 + (u as i32 - pu0) } else { -1 };
                        *depth = z;
                    }
                    let row = j * nx;
                    for i in 0..nx {
                        let Ok(at) = usize::try_from(pixel_of[i]) else { continue };
                        let pixel = pixels[at];
                        if pixel.depth <= 0.0 {
                            continue;
                        }
                        // Eq. 4.12 along the ray (negated: positive outside); the band is cut
                        // along the ray, so that a grazing ray does not reach past the object.
                        let along_ray = (pixel.depth - depth_of[i]) * pixel.ray_per_depth;
                        if along_ray < -pixel.band {
                            continue;
                        }
                        let z = (along_ray * pixel.incidence).min(pixel.band);
                        let n = row + i;
                        // Eq. 4.16-4.17 (see `fuse`), in f32.
                        let (mu, var) = (means[n], variances[n]);
                        if var.is_infinite() {
                            means[n] = z;
                            variances[n] = pixel.variance;
                        } else {
                            let inverse_sum = 1.0 / (var + pixel.variance);
                            means[n] = (mu * pixel.variance + z * var) * inverse_sum;
                            variances[n] = var * pixel.variance * inverse_sum;
                        }
                    }
                }
            },
        );
    }

    /// The pixels the grid can fall in: the image box around the projections of its corners
    /// (the whole image when a corner is behind the camera).
    fn window(&self, image: &DepthImage, camera: &DepthCamera, camera_from_world: &Iso3) -> Window {
        let whole = Window { u0: 0, v0: 0, u1: image.width, v1: image.height };
        let size = Vec3::new(self.dims[0] as f64, self.dims[1] as f64, self.dims[2] as f64) * self.voxel_m;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for corner in 0..8 {
            let offset = Vec3::new(
                if corner & 1 == 1 { size.x } else { 0.0 },
                if corner & 2 == 2 { size.y } else { 0.0 },
                if corner & 4 == 4 { size.z } else { 0.0 },
            );
            let p = camera_from_world * (self.origin + offset);
            if p.z <= 1e-9 {
                return whole;
            }
            let (u, v) = (camera.fx * p.x / p.z + camera.cx, camera.fy * p.y / p.z + camera.cy);
            lo = [lo[0].min(u), lo[1].min(v)];
            hi = [hi[0].max(u), hi[1].max(v)];
        }
        let clamp = |x: f64, n: usize| x.clamp(0.0, n as f64) as usize;
        Window {
            u0: clamp(lo[0].floor(), image.width),
            v0: clamp(lo[1].floor(), image.height),
            u1: clamp(hi[0].ceil() + 1.0, image.width),
            v1: clamp(hi[1].ceil() + 1.0, image.height),
        }
    }

    /// Points on the fused surface: where the mean changes sign between a voxel and its
    /// neighbour along x, y or z, placed by linear interpolation (for the table's plane fit
    /// and the object's box).
    pub fn surface_points(&self) -> Vec<Pt3> {
        let [nx, ny, nz] = self.dims;
        let mut out = Vec::new();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let Some((a, _)) = self.voxel(i, j, k) else { continue };
                    for (di, dj, dk) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                        let Some((b, _)) = self.voxel(i + di, j + dj, k + dk) else { continue };
                        if (a > 0.0) != (b > 0.0) && a.abs() < self.truncation_m && b.abs() < self.truncation_m {
                            let s = a / (a - b);
                            let from = self.centre(i, j, k);
                            let to = self.centre(i + di, j + dj, k + dk);
                            out.push(from + (to - from) * s);
                        }
                    }
                }
            }
        }
        out
    }

    /// The belief at a point by trilinear interpolation of the eight voxels around it, as
    /// (mean, sigma); `None` outside the grid's centres or where one of them was never seen.
    pub fn sample(&self, p: &Pt3) -> Option<(f64, f64)> {
        let (mut mean, mut variance) = (0.0, 0.0);
        for ([i, j, k], w) in self.corners(p, 0)? {
            let n = self.index(i, j, k);
            let var = f64::from(self.variance[n]);
            if !var.is_finite() {
                return None;
            }
            mean += w * f64::from(self.mean[n]);
            variance += w * var;
        }
        Some((mean, variance.sqrt()))
    }

    /// The outward surface normal at `p`: the gradient of the mean, by central differences
    /// at the eight voxels around `p`, interpolated trilinearly and normalized. (The gradient
    /// of the trilinear field itself jumps from cell to cell; interpolating voxel gradients
    /// keeps the normal continuous.)
    pub fn normal(&self, p: &Pt3) -> Option<Dir3> {
        let mean = |i: usize, j: usize, k: usize| -> Option<f64> {
            let n = self.index(i, j, k);
            self.variance[n].is_finite().then(|| f64::from(self.mean[n]))
        };
        let mut gradient = Vec3::zeros();
        for ([a, b, c], w) in self.corners(p, 1)? {
            let voxel_gradient = Vec3::new(
                mean(a + 1, b, c)? - mean(a - 1, b, c)?,
                mean(a, b + 1, c)? - mean(a, b - 1, c)?,
                mean(a, b, c + 1)? - mean(a, b, c - 1)?,
            );
            gradient += voxel_gradient * w;
        }
        Dir3::try_new(gradient, 1e-15)
    }

    /// The eight voxels whose centres surround `p`, with their trilinear weights; `None`
    /// unless all eight, and `margin` more voxels beyond them on every side, lie in the grid.
    fn corners(&self, p: &Pt3, margin: usize) -> Option<[([usize; 3], f64); 8]> {
        let g = (p - self.origin) / self.voxel_m - Vec3::repeat(0.5);
        let base = [g.x.floor(), g.y.floor(), g.z.floor()];
        let m = margin as f64;
        if base.iter().zip(&self.dims).any(|(b, d)| !b.is_finite() || *b < m || *b + 1.0 + m >= *d as f64) {
            return None;
        }
        let [i, j, k] = base.map(|b| b as usize);
        let f = [g.x - base[0], g.y - base[1], g.z - base[2]];
        Some(std::array::from_fn(|corner| {
            let d = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let w = (0..3).map(|a| if d[a] == 1 { f[a] } else { 1.0 - f[a] }).product::<f64>();
            ([i + d[0], j + d[1], k + d[2]], w)
        }))
    }

    /// Casts a ray from `origin` along `dir` (unit) up to `max_m`: the first crossing from
    /// outside (positive mean) to inside, refined linearly between the two samples around it.
    /// Returns the distance along the ray.
    pub fn raycast(&self, origin: &Pt3, dir: &Vec3, max_m: f64) -> Option<f64> {
        let step = 0.5 * self.voxel_m;
        let mut t = 0.0;
        let mut previous: Option<(f64, f64)> = None;
        while t <= max_m {
            let value = self.sample(&(origin + dir * t)).map(|s| s.0);
            match (previous, value) {
                (Some((t0, a)), Some(b)) if a > 0.0 && b <= 0.0 => return Some(t0 + (t - t0) * a / (a - b)),
                _ => {}
            }
            previous = value.map(|v| (t, v));
            // Far from the surface the mean says how far one may jump (it never exceeds the
            // truncation distance, and overestimates only at grazing angles).
            t += match value {
                Some(v) if v > 2.0 * self.voxel_m => step.max(0.5 * v),
                _ => step,
            };
        }
        None
    }
}
