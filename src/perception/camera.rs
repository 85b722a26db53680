//! Simulated depth cameras (thesis section 4.5.3, eq. 4.11): a pinhole model from the robot
//! sidecar, a depth image rendered by casting one ray per pixel against the world's true
//! shapes, and Gaussian depth noise per sensor, constant or growing with distance.
//!
//! Pixel `(i, j)` covers `[i, i + 1) x [j, j + 1)` in the image plane, so its centre is at
//! `u = i + 0.5`, `v = j + 0.5`; the sidecar's `cx`, `cy` are in those coordinates (the
//! default principal point `(width / 2, height / 2)` is the image's centre). Depth is along the
//! optical axis (the camera frame's z), as depth cameras report it.

use crate::geom::{Iso3, Pt3, Vec3};
use crate::planning::RayCaster;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;

/// The pose of a camera at `eye` whose optical axis (z) points at `target`, x to the right
/// and y down as optical frames have it, level where it can be (x horizontal); looking
/// straight up or down, x follows the world's x.
pub fn looking_at(eye: Pt3, target: Pt3) -> Iso3 {
    let z = (target - eye).normalize();
    let helper = if z.z.abs() < 0.9 { Vec3::z() } else { Vec3::x() };
    let x = helper.cross(&z).normalize();
    let y = z.cross(&x);
    let rotation = crate::geom::Rot3::from_rotation_matrix(&nalgebra::Rotation3::from_basis_unchecked(&[x, y, z]));
    Iso3::from_parts(eye.coords.into(), rotation)
}

/// How the depth noise's standard deviation depends on the depth z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DepthNoise {
    /// sigma(z) = sigma_m everywhere.
    Constant { sigma_m: f64 },
    /// sigma(z) = sigma_m * (z / at_m)^2: the quadratic growth of triangulating sensors
    /// (structured light, stereo), sigma_m at the distance at_m.
    Quadratic { sigma_m: f64, at_m: f64 },
}

impl DepthNoise {
    pub fn sigma_at(&self, z_m: f64) -> f64 {
        match *self {
            DepthNoise::Constant { sigma_m } => sigma_m,
            DepthNoise::Quadratic { sigma_m, at_m } => sigma_m * (z_m / at_m).powi(2),
        }
    }
}

/// A pinhole depth camera.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthCamera {
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub width: usize,
    pub height: usize,
    /// Returns outside [near, far] (depth along z) are dropped.
    pub range_m: (f64, f64),
    pub noise: DepthNoise,
}

/// A depth image: metres along the optical axis, row-major from the top-left pixel, 0 where
/// the pixel saw nothing within range.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthImage {
    pub width: usize,
    pub height: usize,
    pub depth_m: Vec<f32>,
}

impl DepthImage {
    pub fn at(&self, i: usize, j: usize) -> f32 {
        self.depth_m[j * self.width + i]
    }

    /// How many pixels saw something.
    pub fn returns(&self) -> usize {
        self.depth_m.iter().filter(|d| **d > 0.0).count()
    }
}

impl DepthCamera {
    /// The camera a robot model describes, with its sidecar noise as a constant sigma.
    pub fn of(camera: &crate::robot::Camera) -> DepthCamera {
        DepthCamera {
            fx: camera.fx,
            fy: camera.fy,
            cx: camera.cx,
            cy: camera.cy,
            width: camera.width_px as usize,
            height: camera.height_px as usize,
            range_m: camera.range_m,
            noise: DepthNoise::Constant { sigma_m: camera.noise_m },
        }
    }

    /// A 640 x 480 camera with fx = fy = 525 and its principal point in the middle (the built-in
    /// robot's head camera), seeing from 0.1 to 4 m.
    pub fn vga(noise: DepthNoise) -> DepthCamera {
        DepthCamera { fx: 525.0, fy: 525.0, cx: 320.0, cy: 240.0, width: 640, height: 480, range_m: (0.1, 4.0), noise }
    }

    /// The direction (optical frame, z = 1) through the centre of pixel `(i, j)`.
    pub fn pixel_ray(&self, i: usize, j: usize) -> Vec3 {
        Vec3::new((i as f64 + 0.5 - self.cx) / self.fx, (j as f64 + 0.5 - self.cy) / self.fy, 1.0)
    }

    /// Renders what the camera at `world_from_camera` sees of `scene`, with noise drawn from
    /// `seed` (each row from its own stream, so the image does not depend on threading).
    pub fn render(&self, world_from_camera: &Iso3, scene: &RayCaster, seed: u64) -> DepthImage {
        let mut depth_m = vec![0.0f32; self.width * self.height];
        let origin = Pt3::from(world_from_camera.translation.vector);
        depth_m.par_chunks_mut(self.width.max(1)).enumerate().for_each(|(j, row)| {
            let mut rng = StdRng::seed_from_u64(seed ^ (j as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
            for (i, out) in row.iter_mut().enumerate() {
                let through = self.pixel_ray(i, j);
                let scale = through.norm();
                let dir = world_from_camera.rotation * (through / scale);
                // Depth z along the axis is the ray length over `scale`.
                let Some(t) = scene.cast(&origin, &dir, self.range_m.1 * scale) else { continue };
                let z = t / scale;
                if z < self.range_m.0 {
                    continue;
                }
                let sigma = self.noise.sigma_at(z);
                let noisy = match Normal::new(0.0, sigma) {
                    Ok(n) if sigma > 0.0 => z + n.sample(&mut rng),
                    _ => z,
                };
                if noisy > 0.0 {
                    *out = noisy as f32;
                }
            }
        });
        DepthImage { width: self.width, height: self.height, depth_m }
    }
}
