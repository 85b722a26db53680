//! The floor map: line segments, and the distance field over them that the searches score
//! candidates with and the refinement finds each endpoint's nearest segment in.
//!
//! Every cell of the field keeps the distance from its centre to the nearest segment and the
//! list of segments that can be nearest to some point of the cell: those within the cell's
//! nearest distance plus its diagonal (if s is nearest to p and c is p's cell centre, h half
//! the diagonal, then d(c, s) <= d(p, s) + h <= d(p, s_c) + h <= d(c, s_c) + 2h). So the
//! nearest segment read from the field is exact, not a cell's approximation. The lists are
//! found block by block: a block of cells keeps the segments within its own nearest distance
//! plus twice its reach and the cell bound, and only those are measured per cell.

use std::f64::consts::SQRT_2;
use std::fmt;

/// A segment: its two endpoints, world x-y metres.
pub type Segment = [[f64; 2]; 2];

/// The resolution of the field `FloorMap::from_segments` builds, metres.
pub const DEFAULT_RESOLUTION_M: f64 = 0.02;
/// How far the field reaches past the segments' bounding box, metres. A point outside the
/// field is farther than this from every segment.
pub const MARGIN_M: f64 = 1.5;
/// The field has at most this many cells; a finer resolution would be coarsened to fit.
pub const MAX_CELLS: usize = 4_000_000;
/// A cell lists at most this many candidate segments (the nearest ones); only segments that
/// lie on top of one another make a cell need more.
const MAX_CANDIDATES: usize = 8;
/// Cells per side of the blocks the build measures segments for at once.
const BLOCK: usize = 8;
/// Segments with a coordinate beyond this (or not a number) are left out of the map.
const MAX_COORDINATE_M: f64 = 1e7;

/// A 2D map of the static world at the scanners' height: line segments (walls, the edges of
/// footprints), with a distance field over them.
#[derive(Clone)]
pub struct FloorMap {
    segments: Vec<Segment>,
    field: Field,
}

/// The distance field: a row-major grid of cells, `resolution_m` wide, from `origin`.
#[derive(Clone)]
pub(super) struct Field {
    origin: [f64; 2],
    resolution_m: f64,
    nx: usize,
    ny: usize,
    /// Distance from each cell's centre to the nearest segment, metres.
    distance_m: Vec<f32>,
    /// Cell i's candidate segments are `candidates[start[i]..start[i + 1]]`, nearest first.
    start: Vec<u32>,
    candidates: Vec<u32>,
}

impl FloorMap {
    /// The map of `segments` (world x-y metres) with a field of [`DEFAULT_RESOLUTION_M`].
    pub fn from_segments(segments: Vec<Segment>) -> FloorMap {
        FloorMap::new(segments, DEFAULT_RESOLUTION_M)
    }

    /// The map of `segments` with a field of `resolution_m`. Segments with a coordinate that
    /// is not a number (or beyond 10,000 km) are left out; a resolution that is not a positive
    /// number is taken as [`DEFAULT_RESOLUTION_M`], and one so fine that the field would
    /// exceed [`MAX_CELLS`] is coarsened until it fits.
    pub fn new(segments: Vec<Segment>, resolution_m: f64) -> FloorMap {
        let segments: Vec<Segment> =
            segments.into_iter().filter(|s| s.iter().flatten().all(|c| c.abs() <= MAX_COORDINATE_M)).collect();
        let resolution_m =
            if resolution_m.is_finite() && resolution_m > 0.0 { resolution_m } else { DEFAULT_RESOLUTION_M };
        let field = Field::build(&segments, resolution_m);
        FloorMap { segments, field }
    }

    /// The edges of the closed polygon through `corners` (a footprint or a room), the last
    /// corner joined to the first. Two corners give their one segment; fewer give none.
    pub fn polygon(corners: &[[f64; 2]]) -> Vec<Segment> {
        match corners.len() {
            0 | 1 => Vec::new(),
            2 => vec![[corners[0], corners[1]]],
            n => (0..n).map(|i| [corners[i], corners[(i + 1) % n]]).collect(),
        }
    }

    /// The segments of the map, world x-y metres.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The resolution of the distance field, metres (coarser than asked when the map is large).
    pub fn resolution_m(&self) -> f64 {
        self.field.resolution_m
    }

    /// Distance from `p` to the nearest segment, metres (exact); infinite for a map without
    /// segments, not a number for a point that is not one.
    pub fn distance(&self, p: [f64; 2]) -> f64 {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return f64::NAN;
        }
        match self.nearest(p) {
            Some((_, d)) => d,
            None => self.segments.iter().map(|s| closest(p, s).1.sqrt()).fold(f64::INFINITY, f64::min),
        }
    }

    /// The segment nearest to `p` and its distance, if `p` lies in the field (else every
    /// segment is farther than [`MARGIN_M`]).
    pub(super) fn nearest(&self, p: [f64; 2]) -> Option<(usize, f64)> {
        let cell = self.field.cell(p)?;
        self.field
            .candidates(cell)
            .iter()
            .map(|&s| (s as usize, closest(p, &self.segments[s as usize]).1))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(s, d2)| (s, d2.sqrt()))
    }

    pub(super) fn field(&self) -> &Field {
        &self.field
    }
}

impl fmt::Debug for FloorMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FloorMap")
            .field("segments", &self.segments.len())
            .field("cells", &[self.field.nx, self.field.ny])
            .field("resolution_m", &self.field.resolution_m)
            .finish()
    }
}

impl Field {
    fn build(segments: &[Segment], resolution_m: f64) -> Field {
        let empty = Field {
            origin: [0.0; 2],
            resolution_m,
            nx: 0,
            ny: 0,
            distance_m: Vec::new(),
            start: vec![0],
            candidates: Vec::new(),
        };
        let Some((lo, hi)) = bounds(segments) else { return empty };
        let origin = [lo[0] - MARGIN_M, lo[1] - MARGIN_M];
        let size = [hi[0] - lo[0] + 2.0 * MARGIN_M, hi[1] - lo[1] + 2.0 * MARGIN_M];
        let cells = |r: f64| [(size[0] / r).ceil().max(1.0), (size[1] / r).ceil().max(1.0)];
        let mut resolution_m = resolution_m.max((size[0] * size[1] / MAX_CELLS as f64).sqrt());
        while cells(resolution_m)[0] * cells(resolution_m)[1] > MAX_CELLS as f64 {
            resolution_m *= 1.01;
        }
        let [nx, ny] = cells(resolution_m).map(|n| n as usize);
        let mut field = Field { origin, resolution_m, nx, ny, ..empty };
        field.fill(segments);
        field
    }

    /// Fills the cells row by row, measuring per cell only the segments its block kept.
    fn fill(&mut self, segments: &[Segment]) {
        let (nx, ny, r) = (self.nx, self.ny, self.resolution_m);
        let cell_bound = 2.0 * r * SQRT_2 / 2.0 + 1e-9;
        let block_reach = BLOCK as f64 * r * SQRT_2 / 2.0;
        let blocks_x = nx.div_ceil(BLOCK);
        self.distance_m = Vec::with_capacity(nx * ny);
        self.start = Vec::with_capacity(nx * ny + 1);
        self.start.push(0);
        let mut measured: Vec<(f64, u32)> = Vec::new();
        for by in 0..ny.div_ceil(BLOCK) {
            let kept: Vec<Vec<u32>> = (0..blocks_x)
                .map(|bx| {
                    let centre = self
                        .point_at((bx * BLOCK) as f64 + BLOCK as f64 / 2.0, (by * BLOCK) as f64 + BLOCK as f64 / 2.0);
                    let d: Vec<f64> = segments.iter().map(|s| closest(centre, s).1.sqrt()).collect();
                    let nearest = d.iter().copied().fold(f64::INFINITY, f64::min);
                    let reach = nearest + 2.0 * block_reach + cell_bound;
                    (0..segments.len()).filter(|&i| d[i] <= reach).map(|i| i as u32).collect()
                })
                .collect();
            for iy in by * BLOCK..((by + 1) * BLOCK).min(ny) {
                for ix in 0..nx {
                    let centre = self.point_at(ix as f64 + 0.5, iy as f64 + 0.5);
                    measured.clear();
                    measured
                        .extend(kept[ix / BLOCK].iter().map(|&s| (closest(centre, &segments[s as usize]).1.sqrt(), s)));
                    measured.sort_by(|a, b| a.0.total_cmp(&b.0));
                    let nearest = measured.first().map_or(f64::INFINITY, |m| m.0);
                    self.distance_m.push(nearest as f32);
                    self.candidates.extend(
                        measured.iter().take(MAX_CANDIDATES).take_while(|m| m.0 <= nearest + cell_bound).map(|m| m.1),
                    );
                    self.start.push(self.candidates.len() as u32);
                }
            }
        }
    }

    /// The world point at cell coordinates (`fx`, `fy`); cell (i, j) spans [i, i + 1) x [j, j + 1).
    fn point_at(&self, fx: f64, fy: f64) -> [f64; 2] {
        [self.origin[0] + fx * self.resolution_m, self.origin[1] + fy * self.resolution_m]
    }

    /// Cell coordinates of `p`, fractional.
    pub(super) fn cell_coordinates(&self, p: [f64; 2]) -> [f64; 2] {
        [(p[0] - self.origin[0]) / self.resolution_m, (p[1] - self.origin[1]) / self.resolution_m]
    }

    /// The index of the cell holding `p`, if `p` lies in the field.
    fn cell(&self, p: [f64; 2]) -> Option<usize> {
        let [fx, fy] = self.cell_coordinates(p);
        let inside = fx >= 0.0 && fx < self.nx as f64 && fy >= 0.0 && fy < self.ny as f64;
        inside.then(|| fy as usize * self.nx + fx as usize)
    }

    fn candidates(&self, cell: usize) -> &[u32] {
        &self.candidates[self.start[cell] as usize..self.start[cell + 1] as usize]
    }

    pub(super) fn resolution_m(&self) -> f64 {
        self.resolution_m
    }

    /// Cells along x and along y.
    pub(super) fn size(&self) -> [usize; 2] {
        [self.nx, self.ny]
    }

    /// Distance from the centre of cell (`ix`, `iy`) to the nearest segment; the caller keeps
    /// the indices inside the field.
    pub(super) fn distance_at(&self, ix: usize, iy: usize) -> f32 {
        self.distance_m[iy * self.nx + ix]
    }
}

/// The bounding box of the segments' endpoints, if there are any.
fn bounds(segments: &[Segment]) -> Option<([f64; 2], [f64; 2])> {
    let mut points = segments.iter().flatten();
    let first = *points.next()?;
    Some(
        points.fold((first, first), |(lo, hi), p| {
            ([lo[0].min(p[0]), lo[1].min(p[1])], [hi[0].max(p[0]), hi[1].max(p[1])])
        }),
    )
}

/// The parameter t in [0, 1] of the point of `segment` nearest to `p`, and its squared
/// distance.
pub(super) fn closest(p: [f64; 2], segment: &Segment) -> (f64, f64) {
    let [a, b] = *segment;
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let (px, py) = (p[0] - a[0], p[1] - a[1]);
    let length2 = ex * ex + ey * ey;
    let t = if length2 > 0.0 { ((px * ex + py * ey) / length2).clamp(0.0, 1.0) } else { 0.0 };
    let (dx, dy) = (px - t * ex, py - t * ey);
    (t, dx * dx + dy * dy)
}
