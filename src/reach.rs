//! Capability maps (thesis section 3.9.2, after Zacharias et al.): how well the arm reaches
//! each part of the space around the robot, the base frozen.
//!
//! The working space is cut into cubic voxels and a sphere is inscribed in each. Tool poses
//! are spread evenly over every sphere's surface, the approach axis pointing at the centre
//! ([`sphere_poses`]). A pose counts as reachable when arm-only IK converges to it and the
//! configuration is free of self-collisions and of collisions with the scene (table,
//! obstacles). A voxel's reachability index is reachable / total (eq. 3.13).
//!
//! The thesis maps a 2 m x 2 m x 2.6 m space in 10 cm voxels with 200 poses per sphere; this
//! module computes such a map and writes it as CSV or as an SVG slice. It reads and writes
//! no files: callers hand it values and writers.

use crate::geom::{Iso3, Pt3, Rot3, Vec3};
use crate::kinematics::bench::random_config;
use crate::kinematics::{Budget, IkOptions, Mode, Solver};
use crate::planning::{Checker, Scene};
use crate::robot::{JointKind, JointValues, Robot, WholeBodyChain, base_pose};
use rand::{SeedableRng, rngs::StdRng};
use rayon::prelude::*;
use std::io::{self, Write};

/// An axis-aligned box of the world, by its corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    pub min_m: Pt3,
    pub max_m: Pt3,
}

impl Region {
    /// The working space of thesis fig. 3.29, 2 m x 2 m x 2.6 m: x and y within 1 m of the
    /// base (x, y, theta), z from the floor up to 2.6 m.
    pub fn around_base(base: [f64; 3]) -> Region {
        Region {
            min_m: Pt3::new(base[0] - 1.0, base[1] - 1.0, 0.0),
            max_m: Pt3::new(base[0] + 1.0, base[1] + 1.0, 2.6),
        }
    }
}

/// Which poses get IK at all.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pruning {
    /// What [`ReachBounds`] rules out is unreachable without running IK (the bounds are
    /// sound, so no reachable pose is lost): a voxel whose sphere lies wholly beyond the arm's
    /// reach counts as index 0, and a pose whose wrist lies beyond the shoulder's reach as
    /// not reachable.
    Bounds,
    /// Every pose of every voxel gets IK (to check the bounds).
    Nothing,
}

/// How a capability map is computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReachOptions {
    /// Edge of a voxel; each sphere is inscribed in its voxel (radius half of this).
    pub voxel_m: f64,
    pub poses_per_sphere: usize,
    pub region: Region,
    /// The frozen base pose: the virtual joints x, y, theta.
    pub base: [f64; 3],
    /// Seeds the IK restarts. Each voxel draws from its own generator, seeded from this and
    /// the voxel's number, so a map does not depend on the number of threads.
    pub seed: u64,
    /// IK attempts per pose: the first from the voxel's latest solution, then random
    /// restarts. A solution in collision uses up its attempts and IK goes on from a random
    /// configuration with the rest.
    pub ik_attempts: usize,
    pub pruning: Pruning,
}

impl Default for ReachOptions {
    /// The thesis's map: fig. 3.29's space around a base at the origin, 10 cm voxels, 200
    /// poses per sphere.
    fn default() -> Self {
        ReachOptions {
            voxel_m: 0.1,
            poses_per_sphere: 200,
            region: Region::around_base([0.0; 3]),
            base: [0.0; 3],
            seed: 1,
            ik_attempts: DEFAULT_IK_ATTEMPTS,
            pruning: Pruning::Bounds,
        }
    }
}

/// IK attempts per pose by default. On the built-in robot's default map, 4, 8, 16, 32 and
/// 64 attempts found 236,755, 255,167, 263,897, 267,372 and 268,664 reachable poses, and the
/// max index was 60.0 % from 16 attempts on: 32 misses about one pose in 200 that 64 find,
/// for about half the time.
pub const DEFAULT_IK_ATTEMPTS: usize = 32;

/// The most voxels a map may have (each takes about 40 bytes, and IK time).
pub const MAX_VOXELS: usize = 10_000_000;
/// The most poses per sphere.
pub const MAX_POSES: usize = 1_000_000;

/// Why a map cannot be made as asked.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReachError {
    #[error("the voxel size must be a positive length, not {voxel_m} m")]
    BadVoxel { voxel_m: f64 },
    #[error("a sphere needs at least 1 pose and at most {max}, not {poses}")]
    BadPoses { poses: usize, max: usize },
    #[error("each pose needs at least one IK attempt")]
    NoAttempts,
    #[error("the region needs finite corners with min below max on every axis")]
    BadRegion,
    #[error("the base pose has a NaN or infinite value")]
    BadBase,
    #[error("the map would have more than {max} voxels")]
    TooManyVoxels { max: usize },
    #[error("the height {height_m} m is outside the map, which spans z = {min_m:.2} to {max_m:.2} m")]
    HeightOutside { height_m: f64, min_m: f64, max_m: f64 },
}

/// The voxel grid over a region, made only by [`Grid::new`]: a positive voxel size and at
/// least one voxel along every axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    min_m: Pt3,
    voxel_m: f64,
    counts: [usize; 3],
}

/// A horizontal layer of a grid (0 at the bottom), made only by [`Grid::layer_at`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layer(usize);

impl Grid {
    /// Voxels tile the region from its min corner. Where an extent is not a whole number of
    /// voxels, the last voxel sticks out past the max corner, so the whole region is covered.
    pub fn new(region: &Region, voxel_m: f64) -> Result<Grid, ReachError> {
        if !(voxel_m.is_finite() && voxel_m > 0.0) {
            return Err(ReachError::BadVoxel { voxel_m });
        }
        let (lo, hi) = (region.min_m, region.max_m);
        if !(lo.iter().chain(hi.iter()).all(|c| c.is_finite()) && (0..3).all(|a| lo[a] < hi[a])) {
            return Err(ReachError::BadRegion);
        }
        let mut counts = [0; 3];
        let mut total = 1.0;
        for (a, count) in counts.iter_mut().enumerate() {
            // The tolerance keeps 2 m / 0.1 m (20.000000000000004 in floating point) at 20.
            let n = ((hi[a] - lo[a]) / voxel_m - 1e-9).ceil().max(1.0);
            total *= n;
            if total > MAX_VOXELS as f64 {
                return Err(ReachError::TooManyVoxels { max: MAX_VOXELS });
            }
            *count = n as usize;
        }
        Ok(Grid { min_m: lo, voxel_m, counts })
    }

    /// The min corner of the first voxel (the region's min corner).
    pub fn min_m(&self) -> Pt3 {
        self.min_m
    }

    pub fn voxel_m(&self) -> f64 {
        self.voxel_m
    }

    /// Voxels along x, y and z.
    pub fn counts(&self) -> [usize; 3] {
        self.counts
    }

    pub fn len(&self) -> usize {
        self.counts.iter().product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell [i, j, k] of voxel number `index`: x varies fastest, z slowest.
    pub fn cell(&self, index: usize) -> [usize; 3] {
        let [nx, ny, _] = self.counts;
        [index % nx, (index / nx) % ny, index / (nx * ny)]
    }

    /// The centre of voxel number `index`.
    pub fn centre(&self, index: usize) -> Pt3 {
        let c = self.cell(index);
        Pt3::from(self.min_m.coords + Vec3::from_fn(|a, _| (c[a] as f64 + 0.5) * self.voxel_m))
    }

    /// The top of the highest layer.
    pub fn top_m(&self) -> f64 {
        self.min_m.z + self.counts[2] as f64 * self.voxel_m
    }

    /// The layer whose voxels span `height_m` (the lower one where two meet).
    pub fn layer_at(&self, height_m: f64) -> Result<Layer, ReachError> {
        let (bottom, top) = (self.min_m.z, self.top_m());
        if !(height_m.is_finite() && height_m >= bottom && height_m <= top) {
            return Err(ReachError::HeightOutside { height_m, min_m: bottom, max_m: top });
        }
        let k = ((height_m - bottom) / self.voxel_m).floor() as usize;
        Ok(Layer(k.min(self.counts[2] - 1)))
    }

    /// The bottom and top of a layer.
    pub fn layer_span_m(&self, layer: Layer) -> (f64, f64) {
        let bottom = self.min_m.z + layer.0 as f64 * self.voxel_m;
        (bottom, bottom + self.voxel_m)
    }
}

/// One voxel of a map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Voxel {
    pub centre_m: Pt3,
    /// Poses with a collision-free IK solution.
    pub reachable: usize,
    /// Poses on the sphere.
    pub total: usize,
    /// Poses that got IK (the others were out of reach by [`ReachBounds`]).
    pub tried: usize,
    /// The sphere lies beyond the arm's reach ([`ReachBounds::sphere_beyond`]): counted as
    /// index 0 without IK.
    pub beyond_reach: bool,
}

impl Voxel {
    /// The reachability index of eq. 3.13: poses that pass IK over all poses, in [0, 1].
    pub fn index(&self) -> f64 {
        if self.total == 0 { 0.0 } else { self.reachable as f64 / self.total as f64 }
    }
}

/// A capability map: every voxel of a grid with its reachability index.
#[derive(Clone, Debug, PartialEq)]
pub struct CapabilityMap {
    pub grid: Grid,
    /// In the grid's order ([`Grid::cell`]).
    pub voxels: Vec<Voxel>,
    pub poses_per_sphere: usize,
    /// The frozen base pose (x, y, theta).
    pub base: [f64; 3],
    /// The base's footprint in its own frame, [[x_min, y_min], [x_max, y_max]], from the root
    /// link's collision shapes; `None` when it has none.
    pub footprint_m: Option<[[f64; 2]; 2]>,
}

impl CapabilityMap {
    /// The voxel with the largest index (the first in grid order among equals).
    pub fn best(&self) -> Option<&Voxel> {
        self.voxels.iter().reduce(|best, v| if v.index() > best.index() { v } else { best })
    }

    /// How many voxels have an index above `fraction`.
    pub fn count_above(&self, fraction: f64) -> usize {
        self.voxels.iter().filter(|v| v.index() > fraction).count()
    }

    /// Voxels that got IK (not beyond the reach bound).
    pub fn voxels_tried(&self) -> usize {
        self.voxels.iter().filter(|v| !v.beyond_reach).count()
    }

    /// Poses that got IK.
    pub fn poses_tried(&self) -> usize {
        self.voxels.iter().map(|v| v.tried).sum()
    }

    /// The voxels of one layer, x fastest (none for a layer of another, taller grid).
    pub fn layer(&self, layer: Layer) -> &[Voxel] {
        let per_layer = self.grid.counts[0] * self.grid.counts[1];
        self.voxels.get(layer.0 * per_layer..(layer.0 + 1) * per_layer).unwrap_or(&[])
    }

    /// One line per voxel after a header: centre, reachable and total poses, the index of
    /// eq. 3.13, and 1 where the voxel was beyond the reach bound (0 otherwise).
    pub fn write_csv(&self, out: &mut impl Write) -> io::Result<()> {
        writeln!(out, "x_m,y_m,z_m,reachable,total,index,beyond_reach")?;
        for v in &self.voxels {
            let c = v.centre_m;
            writeln!(
                out,
                "{:.3},{:.3},{:.3},{},{},{:.4},{}",
                tidy(c.x),
                tidy(c.y),
                tidy(c.z),
                v.reachable,
                v.total,
                v.index(),
                u8::from(v.beyond_reach)
            )?;
        }
        Ok(())
    }

    /// A top view of one layer (as thesis fig. 3.31 shows the layer at 0.75 m): a square per
    /// voxel coloured by its index, a legend, axes in metres, and the base's footprint.
    pub fn write_svg(&self, out: &mut impl Write, layer: Layer) -> io::Result<()> {
        let g = &self.grid;
        let (width_m, depth_m) = (g.counts[0] as f64 * g.voxel_m, g.counts[1] as f64 * g.voxel_m);
        let scale = 560.0 / width_m.max(depth_m);
        let (left, top) = (70.0, 50.0);
        let (plot_w, plot_h) = (width_m * scale, depth_m * scale);
        let legend_x = left + plot_w + 30.0;
        let (svg_w, svg_h) = (legend_x + 120.0, top + plot_h + 60.0);
        let px = |x: f64| left + (x - g.min_m.x) * scale;
        let py = |y: f64| top + (g.min_m.y + depth_m - y) * scale;
        let (bottom_m, top_m) = g.layer_span_m(layer);
        writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{svg_w:.0}" height="{svg_h:.0}" viewBox="0 0 {svg_w:.0} {svg_h:.0}" font-family="sans-serif" font-size="12">"#
        )?;
        writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#)?;
        writeln!(
            out,
            r#"<text x="{left}" y="24" font-size="15">Capability map at z = {:.2} to {:.2} m</text>"#,
            tidy(bottom_m),
            tidy(top_m),
        )?;
        let cell = g.voxel_m * scale;
        for v in self.layer(layer) {
            let c = v.centre_m;
            writeln!(
                out,
                r#"<rect x="{:.2}" y="{:.2}" width="{cell:.2}" height="{cell:.2}" fill="{}"><title>({:.2}, {:.2}) m: {:.1} %</title></rect>"#,
                px(c.x - 0.5 * g.voxel_m),
                py(c.y + 0.5 * g.voxel_m),
                colour(v.index()),
                tidy(c.x),
                tidy(c.y),
                100.0 * v.index()
            )?;
        }
        writeln!(
            out,
            r##"<rect x="{left}" y="{top}" width="{plot_w:.2}" height="{plot_h:.2}" fill="none" stroke="#444"/>"##
        )?;
        // Axes: ticks at round metres along the bottom (x) and the left side (y).
        let step = tick_step(width_m.max(depth_m));
        for (lo, hi, horizontal) in [(g.min_m.x, g.min_m.x + width_m, true), (g.min_m.y, g.min_m.y + depth_m, false)] {
            let mut t = (lo / step - 1e-9).ceil() * step;
            while t <= hi + 1e-9 {
                if horizontal {
                    let x = px(t);
                    let y = top + plot_h;
                    writeln!(
                        out,
                        r##"<line x1="{x:.2}" y1="{y:.2}" x2="{x:.2}" y2="{:.2}" stroke="#444"/>"##,
                        y + 5.0
                    )?;
                    writeln!(
                        out,
                        r#"<text x="{x:.2}" y="{:.2}" text-anchor="middle">{:.1}</text>"#,
                        y + 18.0,
                        tidy(t)
                    )?;
                } else {
                    let y = py(t);
                    writeln!(
                        out,
                        r##"<line x1="{:.2}" y1="{y:.2}" x2="{left}" y2="{y:.2}" stroke="#444"/>"##,
                        left - 5.0
                    )?;
                    writeln!(
                        out,
                        r#"<text x="{:.2}" y="{:.2}" text-anchor="end">{:.1}</text>"#,
                        left - 8.0,
                        y + 4.0,
                        tidy(t)
                    )?;
                }
                t += step;
            }
        }
        writeln!(
            out,
            r#"<text x="{:.2}" y="{:.2}" text-anchor="middle">x (m)</text>"#,
            left + 0.5 * plot_w,
            top + plot_h + 40.0
        )?;
        writeln!(
            out,
            r#"<text transform="translate({:.2} {:.2}) rotate(-90)" text-anchor="middle">y (m)</text>"#,
            left - 45.0,
            top + 0.5 * plot_h
        )?;
        // The base: its footprint, its origin and its heading (base x).
        let world_from_base = base_pose(self.base);
        if let Some([[x0, y0], [x1, y1]]) = self.footprint_m {
            let corners: Vec<String> = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
                .iter()
                .map(|&[x, y]| {
                    let p = world_from_base * Pt3::new(x, y, 0.0);
                    format!("{:.2},{:.2}", px(p.x), py(p.y))
                })
                .collect();
            writeln!(
                out,
                r#"<polygon points="{}" fill="none" stroke="black" stroke-width="2"><title>robot base</title></polygon>"#,
                corners.join(" ")
            )?;
        }
        let origin = world_from_base * Pt3::origin();
        let ahead = world_from_base * Pt3::new(0.15, 0.0, 0.0);
        writeln!(out, r#"<circle cx="{:.2}" cy="{:.2}" r="3" fill="black"/>"#, px(origin.x), py(origin.y))?;
        writeln!(
            out,
            r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="black" stroke-width="2"/>"#,
            px(origin.x),
            py(origin.y),
            px(ahead.x),
            py(ahead.y)
        )?;
        // Legend: the colour ramp from 0 % (bottom) to 100 % (top), and the colour of voxels
        // that no pose reaches.
        let (bar_w, bar_h, steps) = (18.0, 0.7 * plot_h, 50);
        writeln!(out, r#"<text x="{legend_x:.2}" y="{:.2}">index</text>"#, top - 8.0)?;
        for s in 0..steps {
            let f = (s as f64 + 0.5) / steps as f64;
            let y = top + bar_h * (1.0 - (s + 1) as f64 / steps as f64);
            writeln!(
                out,
                r#"<rect x="{legend_x:.2}" y="{y:.2}" width="{bar_w}" height="{:.2}" fill="{}"/>"#,
                bar_h / steps as f64 + 0.5,
                colour(f)
            )?;
        }
        for percent in [0, 25, 50, 75, 100] {
            let y = top + bar_h * (1.0 - f64::from(percent) / 100.0);
            writeln!(out, r#"<text x="{:.2}" y="{:.2}">{percent} %</text>"#, legend_x + bar_w + 6.0, y + 4.0)?;
        }
        let y = top + bar_h + 20.0;
        writeln!(
            out,
            r##"<rect x="{legend_x:.2}" y="{y:.2}" width="{bar_w}" height="{bar_w}" fill="{}" stroke="#444"/>"##,
            colour(0.0)
        )?;
        writeln!(out, r#"<text x="{:.2}" y="{:.2}">none</text>"#, legend_x + bar_w + 6.0, y + 13.0)?;
        // What the index is, under the legend.
        let lines = ["reachable /".to_string(), format!("{} poses", self.poses_per_sphere), "(eq. 3.13)".to_string()];
        for (i, line) in lines.iter().enumerate() {
            writeln!(out, r#"<text x="{legend_x:.2}" y="{:.2}">{line}</text>"#, y + 45.0 + 16.0 * i as f64)?;
        }
        writeln!(out, "</svg>")
    }
}

/// Prints -0.000 as 0.000.
fn tidy(v: f64) -> f64 {
    if v.abs() < 5e-7 { 0.0 } else { v }
}

/// Round tick spacing for an axis of `extent_m`.
fn tick_step(extent_m: f64) -> f64 {
    [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0].into_iter().find(|s| extent_m / s <= 10.0).unwrap_or(extent_m / 5.0)
}

/// The colour of an index: light grey where nothing is reached, then blue through green and
/// yellow to red and, for the best voxels, magenta (as the thesis's figures mark them).
fn colour(index: f64) -> String {
    if index <= 0.0 {
        return "#e6e6e6".to_string();
    }
    const STOPS: [(f64, [f64; 3]); 6] = [
        (0.0, [44.0, 123.0, 182.0]),
        (0.25, [0.0, 166.0, 202.0]),
        (0.5, [144.0, 235.0, 157.0]),
        (0.75, [249.0, 208.0, 87.0]),
        (0.9, [215.0, 25.0, 28.0]),
        (1.0, [197.0, 27.0, 138.0]),
    ];
    let t = index.min(1.0);
    let k = STOPS.iter().rposition(|(s, _)| *s <= t).unwrap_or(0).min(STOPS.len() - 2);
    let ((s0, c0), (s1, c1)) = (STOPS[k], STOPS[k + 1]);
    let f = ((t - s0) / (s1 - s0)).clamp(0.0, 1.0);
    let c: Vec<u8> = (0..3).map(|i| (c0[i] + f * (c1[i] - c0[i])).round() as u8).collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// `count` tool poses spread evenly over a sphere of `radius_m` about the origin (the
/// sphere's centre frame, `centre_from_tcp`): positions on a Fibonacci lattice (equal-area
/// bands, each point turned from the last by the golden angle), the approach axis (tool z)
/// pointing at the centre, the closing axis (tool y) horizontal.
pub fn sphere_poses(radius_m: f64, count: usize) -> Vec<Iso3> {
    let golden_angle = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..count)
        .map(|i| {
            let z = 1.0 - (2 * i + 1) as f64 / count as f64;
            let rho = (1.0 - z * z).max(0.0).sqrt();
            let (sin, cos) = (golden_angle * i as f64).sin_cos();
            let outward = Vec3::new(rho * cos, rho * sin, z);
            let approach = -outward;
            // |z| <= 1 - 1/count: no point sits on a pole, so approach x up does not vanish.
            let closing = approach.cross(&Vec3::z()).normalize();
            let basis = [closing.cross(&approach), closing, approach];
            let rotation = Rot3::from_rotation_matrix(&nalgebra::Rotation3::from_basis_unchecked(&basis));
            Iso3::from_parts((outward * radius_m).into(), rotation)
        })
        .collect()
}

/// Sound necessary conditions for reaching a tool pose, from the chain's structure alone.
///
/// Write o_k for the origin of arm joint k and a_k for the origin of the frame after its
/// motion (a_k = o_k for a revolute joint). Revolute motions are rotations, which keep
/// lengths, so the distance between two points of the chain never exceeds the lengths of the
/// fixed offsets between them plus the travel of the prismatic joints between them. Two such
/// distances are bounded:
/// - from the first joint's origin o_0 (it never moves with the arm) to the tip;
/// - from the shoulder, the last a_k that no arm motion moves (each offset up to it lies on
///   the axes of all joints before it), to the wrist, the first a_k that stays put relative
///   to the tip (each offset after it lies on the axes of all joints after it). For the
///   built-in robot these are the second joint's origin and the wrist centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReachBounds {
    /// o_0 in the world.
    pub first_axis_m: Pt3,
    /// The largest distance from o_0 to the tip.
    pub tip_m: f64,
    /// The shoulder in the world.
    pub shoulder_m: Pt3,
    /// The wrist in the tip frame.
    pub wrist_in_tip_m: Pt3,
    /// The largest distance from the shoulder to the wrist (infinite when the chain has no
    /// wrist beyond its shoulder).
    pub wrist_m: f64,
}

/// How far beyond a bound a pose must lie to be ruled out: more than IK's tolerance moves the
/// tip and wrist, so that IK could not have reached a pose the bounds rule out.
const SLACK_M: f64 = 1e-4;

/// Offsets shorter than this count as none; directions closer than this (sine of the angle)
/// count as parallel.
const PARALLEL: f64 = 1e-9;

fn along(v: &Vec3, axis: &Vec3) -> bool {
    v.cross(axis).norm() <= PARALLEL * v.norm().max(PARALLEL)
}

impl ReachBounds {
    /// The bounds of `chain` with the base at `base`.
    pub fn new(chain: &WholeBodyChain, base: [f64; 3]) -> ReachBounds {
        let joints = &chain.arm.joints;
        let n = joints.len();
        let frames = chain.frames(&start_config(chain, base));
        let tip = frames.world_from_tip;
        if n == 0 {
            let at: Pt3 = tip.translation.vector.into();
            return ReachBounds {
                first_axis_m: at,
                tip_m: 0.0,
                shoulder_m: at,
                wrist_in_tip_m: Pt3::origin(),
                wrist_m: f64::INFINITY,
            };
        }
        let revolute = |k: usize| joints[k].kind != JointKind::Prismatic;
        let offset = |k: usize| joints[k].prev_from_origin.translation.vector;
        let rotation = |k: usize| joints[k].prev_from_origin.rotation;
        let travel = |k: usize| {
            let l = joints[k].limits;
            if joints[k].kind == JointKind::Prismatic { l.lower.abs().max(l.upper.abs()) } else { 0.0 }
        };
        // The shoulder: a_0 is fixed when joint 0 turns; a_k then when the offset to o_k lies
        // on the axes of all joints before it and joint k turns.
        let mut shoulder = None;
        for k in 0..n {
            let mut v = offset(k);
            let fixed_origin = (0..k).rev().all(|i| {
                let ok = along(&v, &joints[i].axis);
                v = rotation(i) * v;
                ok
            });
            if fixed_origin && revolute(k) {
                shoulder = Some(k);
            } else {
                break;
            }
        }
        // The wrist: a_{n-1} is fixed relative to the tip; a_{k-1} then when joint k turns and
        // the offset back from o_k lies on the axes of joint k and all joints after it.
        let mut wrist = n - 1;
        while wrist > 0 {
            let k = wrist;
            let mut v = -(rotation(k).inverse() * offset(k));
            let fixed = (k..n).all(|i| {
                let ok = revolute(i) && along(&v, &joints[i].axis);
                if i + 1 < n {
                    v = rotation(i + 1).inverse() * v;
                }
                ok
            });
            if !fixed {
                break;
            }
            wrist -= 1;
        }
        let tip_m = (1..n).map(|k| offset(k).norm()).sum::<f64>()
            + chain.arm.last_to_tip.translation.vector.norm()
            + (0..n).map(travel).sum::<f64>();
        let (shoulder_m, wrist_m) = match shoulder {
            Some(s) if s < wrist => (
                Pt3::from(frames.after[3 + s].translation.vector),
                (s + 1..=wrist).map(|k| offset(k).norm() + travel(k)).sum(),
            ),
            Some(s) => (Pt3::from(frames.after[3 + s].translation.vector), f64::INFINITY),
            None => (
                frames.origins[3],
                (1..=wrist).map(|k| offset(k).norm()).sum::<f64>() + (0..=wrist).map(travel).sum::<f64>(),
            ),
        };
        ReachBounds {
            first_axis_m: frames.origins[3],
            tip_m,
            shoulder_m,
            wrist_in_tip_m: tip.inverse() * Pt3::from(frames.after[3 + wrist].translation.vector),
            wrist_m,
        }
    }

    /// Whether no pose on the sphere of `radius_m` about `centre_m` can be reached: the
    /// sphere lies wholly beyond the tip's reach of o_0 (the voxel test of thesis section
    /// 3.9.2's map), or the wrist of every pose on it lies beyond the shoulder's reach.
    pub fn sphere_beyond(&self, centre_m: &Pt3, radius_m: f64) -> bool {
        (centre_m - self.first_axis_m).norm() - radius_m > self.tip_m + SLACK_M
            || (centre_m - self.shoulder_m).norm() - radius_m - self.wrist_in_tip_m.coords.norm()
                > self.wrist_m + SLACK_M
    }

    /// Whether the tip cannot be at `world_from_tip`: its wrist lies beyond the shoulder's
    /// reach, or the tip beyond o_0's.
    pub fn pose_beyond(&self, world_from_tip: &Iso3) -> bool {
        let wrist = world_from_tip * self.wrist_in_tip_m;
        (wrist - self.shoulder_m).norm() > self.wrist_m + SLACK_M
            || (world_from_tip.translation.vector - self.first_axis_m.coords).norm() > self.tip_m + SLACK_M
    }
}

/// The base at `base` and the arm at the middle of its joint ranges (as the IK benchmark
/// starts), where every voxel's first IK attempt starts.
fn start_config(chain: &WholeBodyChain, base: [f64; 3]) -> Vec<f64> {
    (0..chain.dof())
        .map(|i| {
            let l = chain.limits(i);
            if i < 3 {
                base[i]
            } else if l.lower.is_finite() && l.upper.is_finite() {
                0.5 * (l.lower + l.upper)
            } else {
                0.0
            }
        })
        .collect()
}

/// The base footprint [[x_min, y_min], [x_max, y_max]] in the base frame: the extent of the
/// root link's collision shapes along base x and y.
fn footprint(robot: &Robot) -> Option<[[f64; 2]; 2]> {
    let collisions = &robot.link(robot.root).collisions;
    if collisions.is_empty() {
        return None;
    }
    let mut out = [[f64::INFINITY; 2], [f64::NEG_INFINITY; 2]];
    for c in collisions {
        for (a, axis) in [Vec3::x_axis(), Vec3::y_axis()].iter().enumerate() {
            let in_shape = crate::geom::Dir3::new_normalize(c.link_from_shape.rotation.inverse() * axis.into_inner());
            let (lo, hi) = c.shape.support_interval(&in_shape);
            let offset = c.link_from_shape.translation.vector[a];
            out[0][a] = out[0][a].min(lo + offset);
            out[1][a] = out[1][a].max(hi + offset);
        }
    }
    out.iter().flatten().all(|v| v.is_finite()).then_some(out)
}

/// The generator of voxel `index`'s IK restarts: a splitmix64 mix of the map's seed and the
/// index, so that neighbouring voxels do not draw related streams.
fn voxel_seed(seed: u64, index: usize) -> u64 {
    let mut z = seed ^ (index as u64).wrapping_add(1).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// What one thread needs: its own solver, collision checker and joint values.
struct Worker<'a> {
    robot: &'a Robot,
    solver: Solver<'a>,
    checker: Checker<'a>,
    values: JointValues,
}

impl<'a> Worker<'a> {
    fn new(robot: &'a Robot, scene: &'a Scene) -> Self {
        Worker { robot, solver: Solver::new(&robot.chain), checker: scene.checker(robot), values: robot.zero_values() }
    }

    /// How many of the poses around `world_from_centre` have a collision-free IK solution,
    /// and how many got IK.
    fn count_reachable(
        &mut self,
        world_from_centre: &Iso3,
        centre_from_tcp: &[Iso3],
        start: &[f64],
        options: &ReachOptions,
        bounds: &ReachBounds,
        rng: &mut StdRng,
    ) -> (usize, usize) {
        let chain = &self.robot.chain;
        let ik = IkOptions { mode: Mode::ArmOnly, ..IkOptions::default() };
        let mut latest = start.to_vec();
        let (mut reachable, mut tried) = (0, 0);
        for pose in centre_from_tcp {
            let target = world_from_centre * pose;
            if options.pruning == Pruning::Bounds && bounds.pose_beyond(&target) {
                continue;
            }
            tried += 1;
            let mut left = options.ik_attempts;
            let mut from = latest.clone();
            while left > 0 {
                let options = IkOptions { budget: Budget::Attempts(left), ..ik };
                let Ok(solution) = self.solver.solve(&target, &from, &options, &[], rng) else { break };
                self.robot.set_chain_config(&mut self.values, &solution.q);
                if !self.checker.collides(&self.values) {
                    reachable += 1;
                    latest = solution.q;
                    break;
                }
                left = left.saturating_sub(solution.attempts);
                from = random_config(chain, Mode::ArmOnly, start, rng);
            }
        }
        (reachable, tried)
    }
}

/// Computes the capability map of `robot` in `scene` (thesis section 3.9.2): for every
/// voxel, arm-only IK for each pose of [`sphere_poses`] on its inscribed sphere, the base
/// frozen at `options.base`, and the reachability index of eq. 3.13. Joints outside the
/// chain (the gripper's) stay at [`Robot::zero_values`]. Voxels run in parallel (rayon);
/// `progress` is called once per finished voxel, from any thread.
pub fn compute(
    robot: &Robot,
    scene: &Scene,
    options: &ReachOptions,
    progress: impl Fn() + Sync,
) -> Result<CapabilityMap, ReachError> {
    if !(1..=MAX_POSES).contains(&options.poses_per_sphere) {
        return Err(ReachError::BadPoses { poses: options.poses_per_sphere, max: MAX_POSES });
    }
    if options.ik_attempts == 0 {
        return Err(ReachError::NoAttempts);
    }
    if !options.base.iter().all(|c| c.is_finite()) {
        return Err(ReachError::BadBase);
    }
    let grid = Grid::new(&options.region, options.voxel_m)?;
    let chain = &robot.chain;
    let radius_m = 0.5 * options.voxel_m;
    let centre_from_tcp = sphere_poses(radius_m, options.poses_per_sphere);
    let start = start_config(chain, options.base);
    let bounds = ReachBounds::new(chain, options.base);
    let voxels = (0..grid.len())
        .into_par_iter()
        .map_init(
            || Worker::new(robot, scene),
            |worker, index| {
                let centre_m = grid.centre(index);
                let beyond_reach = options.pruning == Pruning::Bounds && bounds.sphere_beyond(&centre_m, radius_m);
                let (reachable, tried) = if beyond_reach {
                    (0, 0)
                } else {
                    let mut rng = StdRng::seed_from_u64(voxel_seed(options.seed, index));
                    let world_from_centre = Iso3::translation(centre_m.x, centre_m.y, centre_m.z);
                    worker.count_reachable(&world_from_centre, &centre_from_tcp, &start, options, &bounds, &mut rng)
                };
                progress();
                Voxel { centre_m, reachable, total: options.poses_per_sphere, tried, beyond_reach }
            },
        )
        .collect();
    Ok(CapabilityMap {
        grid,
        voxels,
        poses_per_sphere: options.poses_per_sphere,
        base: options.base,
        footprint_m: footprint(robot),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::ObjectKind;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn builtin() -> Robot {
        let mut sources = crate::diag::SourceMap::new();
        crate::robot::load_builtin(&mut sources).0.expect("built-in robot")
    }

    fn test_robot(path: &str) -> Robot {
        let mut sources = crate::diag::SourceMap::new();
        let options = crate::robot::LoadOptions::default();
        crate::robot::load(std::path::Path::new(path), &options, &mut sources).0.expect(path)
    }

    /// A map of `region` with few poses and attempts, as unit tests can afford.
    fn small(region: Region, voxel_m: f64, poses: usize, pruning: Pruning) -> ReachOptions {
        ReachOptions {
            voxel_m,
            poses_per_sphere: poses,
            region,
            seed: 5,
            ik_attempts: 4,
            pruning,
            ..Default::default()
        }
    }

    #[test]
    fn sphere_poses_lie_on_the_sphere_and_face_its_centre() {
        for count in [1, 2, 7, 200] {
            let radius = 0.05;
            let poses = sphere_poses(radius, count);
            assert_eq!(poses.len(), count);
            for pose in &poses {
                let p = pose.translation.vector;
                assert!((p.norm() - radius).abs() < 1e-12, "{p:?} is off the sphere");
                let approach = pose.rotation * Vec3::z();
                assert!((approach + p / radius).norm() < 1e-9, "the approach {approach:?} misses the centre");
                let closing = pose.rotation * Vec3::y();
                assert!(closing.z.abs() < 1e-9 && (closing.norm() - 1.0).abs() < 1e-12);
            }
        }
        // Evenly spread: every point's nearest neighbour at about the spacing of N equal
        // areas (random points would come much closer), and the points centred.
        let count = 200;
        let points: Vec<Vec3> = sphere_poses(1.0, count).iter().map(|p| p.translation.vector).collect();
        let spacing = (4.0 * std::f64::consts::PI / count as f64).sqrt();
        for (i, p) in points.iter().enumerate() {
            let nearest = points
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, q)| (p - q).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest > 0.8 * spacing && nearest < 1.1 * spacing, "point {i}: nearest {nearest}");
        }
        let mean: Vec3 = points.iter().sum::<Vec3>() / count as f64;
        assert!(mean.norm() < 1e-3, "{mean:?}");
    }

    #[test]
    fn the_default_grid_is_the_thesis_space() {
        let grid = Grid::new(&Region::around_base([0.0; 3]), 0.1).unwrap();
        assert_eq!(grid.counts, [20, 20, 26]);
        assert_eq!(grid.len(), 10_400);
        assert!((grid.centre(0) - Pt3::new(-0.95, -0.95, 0.05)).norm() < 1e-12);
        assert!((grid.centre(grid.len() - 1) - Pt3::new(0.95, 0.95, 2.55)).norm() < 1e-12);
        assert_eq!(grid.cell(20 * 20 * 7 + 20 * 3 + 2), [2, 3, 7]);
        let (bottom, top) = grid.layer_span_m(grid.layer_at(0.75).unwrap());
        assert!((bottom - 0.7).abs() < 1e-12 && (top - 0.8).abs() < 1e-12);
        let coarse = Grid::new(&Region::around_base([0.0; 3]), 0.4).unwrap();
        assert_eq!(coarse.counts, [5, 5, 7], "2.6 m in 0.4 m voxels: the last layer sticks out");
        assert!(matches!(grid.layer_at(2.7), Err(ReachError::HeightOutside { .. })));
        assert!(matches!(grid.layer_at(f64::NAN), Err(ReachError::HeightOutside { .. })));
        for voxel in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(matches!(Grid::new(&Region::around_base([0.0; 3]), voxel), Err(ReachError::BadVoxel { .. })));
        }
        assert_eq!(Grid::new(&Region::around_base([0.0; 3]), 1e-4), Err(ReachError::TooManyVoxels { max: MAX_VOXELS }));
        let flat = Region { min_m: Pt3::new(0.0, 0.0, 1.0), max_m: Pt3::new(1.0, 1.0, 1.0) };
        assert_eq!(Grid::new(&flat, 0.1), Err(ReachError::BadRegion));
    }

    #[test]
    fn bad_options_are_refused_before_any_ik() {
        let robot = builtin();
        let scene = Scene::new(&robot);
        let ok = small(Region::around_base([0.0; 3]), 0.5, 4, Pruning::Bounds);
        let cases = [
            (ReachOptions { poses_per_sphere: 0, ..ok }, ReachError::BadPoses { poses: 0, max: MAX_POSES }),
            (ReachOptions { ik_attempts: 0, ..ok }, ReachError::NoAttempts),
            (ReachOptions { base: [f64::NAN, 0.0, 0.0], ..ok }, ReachError::BadBase),
            (ReachOptions { voxel_m: f64::NAN, ..ok }, ReachError::BadVoxel { voxel_m: f64::NAN }),
        ];
        for (options, want) in cases {
            let calls = AtomicUsize::new(0);
            let got = compute(&robot, &scene, &options, || {
                calls.fetch_add(1, Ordering::Relaxed);
            });
            // NaN != NaN: compare the messages.
            assert_eq!(got.map(|_| ()).map_err(|e| e.to_string()), Err(want.to_string()));
            assert_eq!(calls.load(Ordering::Relaxed), 0);
        }
    }

    #[test]
    fn bounds_hold_in_every_configuration() {
        for robot in
            [builtin(), test_robot("tests/data/robot/ok/six_axis.yaml"), test_robot("tests/data/robot/ok/skewed.yaml")]
        {
            let chain = &robot.chain;
            let base = [0.3, -0.2, 0.7];
            let bounds = ReachBounds::new(chain, base);
            let start = start_config(chain, base);
            let mut rng = StdRng::seed_from_u64(11);
            for _ in 0..2000 {
                let q = random_config(chain, Mode::ArmOnly, &start, &mut rng);
                let frames = chain.frames(&q);
                let tip = frames.world_from_tip;
                let wrist = tip * bounds.wrist_in_tip_m;
                assert!((tip.translation.vector - bounds.first_axis_m.coords).norm() <= bounds.tip_m + 1e-9);
                assert!((wrist - bounds.shoulder_m).norm() <= bounds.wrist_m + 1e-9, "{}", robot.name);
                assert!(!bounds.pose_beyond(&tip));
                // Both points are points of the chain: the shoulder never moves, the wrist
                // moves with the tip.
                let on_chain = |p: &Pt3| {
                    let after = frames.after[3..].iter().map(|f| Pt3::from(f.translation.vector));
                    frames.origins[3..].iter().copied().chain(after).any(|a| (a - p).norm() < 1e-9)
                };
                assert!(on_chain(&bounds.shoulder_m) && on_chain(&wrist), "{}", robot.name);
            }
        }
        // The built-in arm's numbers (docs/robots.md): the shoulder 0.86 m up, upper arm and
        // forearm 0.79 m together, the wrist 0.078 m flange plus 0.16 m tool behind the tip.
        let bounds = ReachBounds::new(&builtin().chain, [0.0; 3]);
        assert!((bounds.shoulder_m.z - 0.8605).abs() < 1e-9, "{bounds:?}");
        assert!((bounds.wrist_m - 0.79).abs() < 1e-9, "{bounds:?}");
        assert!((bounds.wrist_in_tip_m - Pt3::new(0.0, 0.0, -0.238)).norm() < 1e-9, "{bounds:?}");
    }

    #[test]
    fn pruning_never_drops_a_reachable_pose() {
        let robot = builtin();
        let scene = Scene::new(&robot);
        let region = Region::around_base([0.0; 3]);
        let everything = compute(&robot, &scene, &small(region, 0.4, 16, Pruning::Nothing), || {}).unwrap();
        let pruned = compute(&robot, &scene, &small(region, 0.4, 16, Pruning::Bounds), || {}).unwrap();
        let bounds = ReachBounds::new(&robot.chain, [0.0; 3]);
        assert!(pruned.voxels.iter().any(|v| v.beyond_reach) && pruned.voxels.iter().any(|v| v.reachable > 0));
        for (all, some) in everything.voxels.iter().zip(&pruned.voxels) {
            assert_eq!(all.tried, all.total);
            if some.beyond_reach {
                assert_eq!(all.reachable, 0, "a voxel at {:?} beyond reach has a reachable pose", all.centre_m);
            }
            // Where the bounds rule out no pose, both maps ran the same IK.
            if some.tried == some.total {
                assert_eq!(all.reachable, some.reachable);
            }
        }
        // Poses ruled out by the wrist alone, near the edge of reach, have no IK solution
        // even with many restarts (collisions aside).
        let mut solver = Solver::new(&robot.chain);
        let mut rng = StdRng::seed_from_u64(2);
        let start = start_config(&robot.chain, [0.0; 3]);
        let options = IkOptions { mode: Mode::ArmOnly, budget: Budget::Attempts(20), ..IkOptions::default() };
        let mut ruled_out = 0;
        for v in &pruned.voxels {
            let world_from_centre = Iso3::translation(v.centre_m.x, v.centre_m.y, v.centre_m.z);
            for pose in sphere_poses(0.2, 16) {
                let target = world_from_centre * pose;
                let near = (target.translation.vector - bounds.first_axis_m.coords).norm() < bounds.tip_m;
                if near && bounds.pose_beyond(&target) && ruled_out < 60 {
                    ruled_out += 1;
                    assert!(solver.solve(&target, &start, &options, &[], &mut rng).is_err(), "{target:?}");
                }
            }
        }
        assert_eq!(ruled_out, 60, "the wrist bound rules out poses within the tip's reach");
    }

    #[test]
    fn the_index_is_eq_3_13_and_maps_do_not_depend_on_threads() {
        let robot = builtin();
        let scene = Scene::new(&robot);
        let region = Region { min_m: Pt3::new(-0.2, -0.6, 0.4), max_m: Pt3::new(1.9, 0.6, 1.6) };
        let options = small(region, 0.3, 12, Pruning::Bounds);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let calls = AtomicUsize::new(0);
            let map = pool
                .install(|| {
                    compute(&robot, &scene, &options, || {
                        calls.fetch_add(1, Ordering::Relaxed);
                    })
                })
                .unwrap();
            assert_eq!(calls.load(Ordering::Relaxed), map.voxels.len());
            map
        };
        let one = run(1);
        assert_eq!(one, run(2));
        assert_eq!(one.voxels.len(), 7 * 4 * 4);
        assert!(one.voxels.iter().any(|v| v.index() > 0.0) && one.voxels.iter().any(|v| v.index() == 0.0));
        for v in &one.voxels {
            assert_eq!(v.total, 12);
            assert!(v.reachable <= v.tried && v.tried <= v.total);
            assert!((v.index() - v.reachable as f64 / 12.0).abs() < 1e-15);
            assert!((0.0..=1.0).contains(&v.index()));
        }
        let best = one.best().unwrap();
        assert!(one.voxels.iter().all(|v| v.index() <= best.index()));
        assert_eq!(
            Voxel { centre_m: Pt3::origin(), reachable: 150, total: 200, tried: 180, beyond_reach: false }.index(),
            0.75
        );
    }

    #[test]
    fn an_obstacle_empties_the_voxel_it_fills() {
        let robot = builtin();
        // One voxel, in front of the robot at table height, that the arm reaches well.
        let region = Region { min_m: Pt3::new(0.5, 0.3, 0.7), max_m: Pt3::new(0.8, 0.6, 1.0) };
        let options = small(region, 0.3, 20, Pruning::Bounds);
        let free = compute(&robot, &Scene::new(&robot), &options, || {}).unwrap();
        assert_eq!(free.voxels.len(), 1);
        assert!(free.voxels[0].reachable >= 5, "{:?}", free.voxels[0]);
        let mut blocked = Scene::new(&robot);
        let cube = crate::geom::shape::Shape::Box { half_extents_m: Vec3::repeat(0.2) };
        blocked.add("cube", ObjectKind::Obstacle, &cube, Iso3::translation(0.65, 0.45, 0.85)).unwrap();
        let map = compute(&robot, &blocked, &options, || {}).unwrap();
        assert_eq!(map.voxels[0].reachable, 0);
    }

    #[test]
    fn csv_and_svg_show_every_voxel() {
        let robot = builtin();
        let region = Region::around_base([0.0; 3]);
        let map = compute(&robot, &Scene::new(&robot), &small(region, 0.5, 6, Pruning::Bounds), || {}).unwrap();
        let mut csv = Vec::new();
        map.write_csv(&mut csv).unwrap();
        let csv = String::from_utf8(csv).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "x_m,y_m,z_m,reachable,total,index,beyond_reach");
        assert_eq!(lines.len(), 1 + 4 * 4 * 6);
        assert_eq!(lines[1], format!("-0.750,-0.750,0.250,{},6,{:.4},1", 0, 0.0));
        assert!(!csv.contains("-0.000"));
        let mut svg = Vec::new();
        let layer = map.grid.layer_at(0.75).unwrap();
        map.write_svg(&mut svg, layer).unwrap();
        let svg = String::from_utf8(svg).unwrap();
        assert!(svg.starts_with("<svg ") && svg.ends_with("</svg>\n"));
        assert_eq!(svg.matches("</title></rect>").count(), 16, "one square per voxel of the layer");
        assert!(svg.contains("robot base") && svg.contains("100 %") && svg.contains("x (m)"));
        let best = map.layer(layer).iter().map(|v| v.index()).fold(0.0, f64::max);
        assert!(svg.contains(&format!("{:.1} %</title>", 100.0 * best)));
        assert_eq!(colour(0.0), "#e6e6e6");
        assert_eq!(colour(1.0), "#c51b8a");
        assert_eq!(colour(0.5), "#90eb9d");
    }
}
