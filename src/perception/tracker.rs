//! The EKF circle tracker of thesis section 5.5.1: the hand camera's depth image cut to a
//! planar scan, the object's two tangent points as the measurement (eq. 5.12-5.13), and an
//! extended Kalman filter on the circle's centre and radius with the measurement model of
//! eq. 5.14, moved by the sensor's own motion between scans.
//!
//! Frames. The *world* is any frame whose z points up (the world, or the odometry frame the
//! base and arm report in). The *planar sensor frame* of a scan at height `h` has its origin at
//! the camera's position projected onto the plane z = h, its z up, its x the camera's optical
//! axis projected onto that plane, and its y = z × x to the left. A bearing is measured from x,
//! counter-clockwise seen from above; a range is the distance in the plane. The filter's state
//! `(x_c, y_c, r_c)` is the circle in the planar sensor frame of the latest scan (as the thesis
//! has it), and [`CircleTracker::predict`] carries it into the next scan's frame by the known
//! motion of the sensor (odometry and arm), so the system model is exactly linear.
//!
//! Tangent points. `p1` is the tangent point with the larger bearing (the left edge of the
//! object seen from the sensor) and takes `+asin(r / rho)` in eq. 5.14; `p2` has the smaller
//! bearing (the right edge) and takes `-asin(r / rho)`. The thesis leaves the order open.
//!
//! The scan's extreme returns are not the exact tangent points: the last beam that meets the
//! object lies inside the tangent by up to one beam step `delta`, where the surface runs almost
//! along the beam, so its bearing is biased inward by up to `delta` and its range short by up to
//! about `sqrt(2 r d delta)` (a few millimetres at grasping distances). The range noise model
//! should cover that; its constant term is there for it.

use super::camera::{DepthCamera, DepthImage};
use crate::geom::{Iso3, Pt3, Vec3, wrap_angle};
use nalgebra::{Isometry2, Matrix3, Matrix4, Matrix4x3, SMatrix, Vector2, Vector3, Vector4};
use std::collections::BTreeMap;

/// Why the tracker could not measure or update.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrackerError {
    #[error("the scan has no segment: the object is not in view")]
    NoSegment,
    #[error("the object's segment has {points} points; at least {min} are needed")]
    TooFewPoints { points: usize, min: usize },
    #[error(
        "the measurement model is undefined: the sensor is {distance_m} m from the centre, inside the radius {radius_m} m"
    )]
    SensorInsideCircle { distance_m: f64, radius_m: f64 },
    #[error("the measurement model is undefined for the radius {radius_m} m, which is not positive")]
    NonPositiveRadius { radius_m: f64 },
    #[error("the {0} covariance is not positive definite")]
    NotPositiveDefinite(Covariance),
    #[error("the {0} is not finite")]
    NonFinite(&'static str),
    #[error("the {what} must be positive, not {value}")]
    NotPositive { what: &'static str, value: f64 },
    #[error("the camera looks straight up or down, so its axis has no direction in the scan plane")]
    VerticalView,
    #[error(
        "the depth image has {pixels} pixels in {width} x {height}; the camera has {camera_width} x {camera_height}"
    )]
    ImageSize { width: usize, height: usize, pixels: usize, camera_width: usize, camera_height: usize },
}

/// Which covariance failed its Cholesky test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Covariance {
    /// The prior the tracker was made with.
    Prior,
    /// `S = H P H^T + R`, the predicted measurement's.
    Innovation,
    /// The state's after an update.
    Posterior,
}

impl std::fmt::Display for Covariance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Covariance::Prior => "prior",
            Covariance::Innovation => "innovation",
            Covariance::Posterior => "posterior",
        })
    }
}

/// The plane a scan is cut at: world z within `height_m ± tolerance_m`, with returns binned
/// by bearing every `bin_rad`, one return kept per bin (a laser scanner's beams): the median
/// of the bin's returns that lie within [`NEAR_WINDOW_SIGMAS`] of the camera's depth noise
/// behind its nearest one (the surface the beam meets first, not what shows behind it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanPlane {
    pub height_m: f64,
    pub tolerance_m: f64,
    pub bin_rad: f64,
}

impl ScanPlane {
    /// Beams one pixel apart at the image centre (`1 / fx`).
    pub fn for_camera(camera: &DepthCamera, height_m: f64, tolerance_m: f64) -> ScanPlane {
        ScanPlane { height_m, tolerance_m, bin_rad: 1.0 / camera.fx }
    }
}

/// One return of a scan, in the planar sensor frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanPoint {
    pub range_m: f64,
    pub bearing_rad: f64,
}

impl ScanPoint {
    pub fn xy(&self) -> Vector2<f64> {
        Vector2::new(self.range_m * self.bearing_rad.cos(), self.range_m * self.bearing_rad.sin())
    }
}

/// A planar scan: its points ordered by increasing bearing, at most one per bin.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// The planar sensor frame (see the module's doc) in the world.
    pub world_from_sensor: Iso3,
    pub bin_rad: f64,
    pub points: Vec<ScanPoint>,
}

/// The planar sensor frame at `height_m` of a camera at `world_from_camera`.
pub fn planar_sensor_frame(world_from_camera: &Iso3, height_m: f64) -> Result<Iso3, TrackerError> {
    if !finite_pose(world_from_camera) {
        return Err(TrackerError::NonFinite("camera pose"));
    }
    if !height_m.is_finite() {
        return Err(TrackerError::NonFinite("scan height"));
    }
    let axis = world_from_camera.rotation * Vec3::z();
    let forward = Vec3::new(axis.x, axis.y, 0.0);
    // Below about 0.06 degrees from the vertical the bearing's zero is noise.
    if forward.norm() < 1e-3 {
        return Err(TrackerError::VerticalView);
    }
    let yaw = forward.y.atan2(forward.x);
    let eye = world_from_camera.translation.vector;
    Ok(Iso3::from_parts(
        Vec3::new(eye.x, eye.y, height_m).into(),
        crate::geom::Rot3::from_axis_angle(&Vec3::z_axis(), yaw),
    ))
}

/// Cuts `image`, taken by `camera` at `world_from_camera`, to a planar scan in `plane`.
pub fn scan(
    image: &DepthImage,
    camera: &DepthCamera,
    world_from_camera: &Iso3,
    plane: &ScanPlane,
) -> Result<Scan, TrackerError> {
    if !(plane.tolerance_m.is_finite() && plane.bin_rad.is_finite()) {
        return Err(TrackerError::NonFinite("scan plane"));
    }
    if image.depth_m.len() != image.width * image.height || (image.width, image.height) != (camera.width, camera.height)
    {
        return Err(TrackerError::ImageSize {
            width: image.width,
            height: image.height,
            pixels: image.depth_m.len(),
            camera_width: camera.width,
            camera_height: camera.height,
        });
    }
    positive("scan tolerance", plane.tolerance_m)?;
    positive("scan bin", plane.bin_rad)?;
    let world_from_sensor = planar_sensor_frame(world_from_camera, plane.height_m)?;
    let sensor_from_camera = world_from_sensor.inverse() * world_from_camera;
    let mut bins: BTreeMap<i64, Vec<ScanPoint>> = BTreeMap::new();
    for j in 0..image.height {
        for i in 0..image.width {
            let depth = f64::from(image.depth_m[j * image.width + i]);
            if !depth.is_finite() {
                return Err(TrackerError::NonFinite("depth pixel"));
            }
            if depth <= 0.0 {
                continue;
            }
            // The sensor frame sits at the scan height, so the band is |z| <= tolerance there.
            let p = sensor_from_camera * Pt3::from(camera.pixel_ray(i, j) * depth);
            if p.z.abs() > plane.tolerance_m {
                continue;
            }
            let point = ScanPoint { range_m: p.x.hypot(p.y), bearing_rad: p.y.atan2(p.x) };
            let bin = (point.bearing_rad / plane.bin_rad).floor() as i64;
            bins.entry(bin).or_default().push(point);
        }
    }
    let points = bins.into_values().map(|returns| bin_return(returns, &camera.noise)).collect();
    Ok(Scan { world_from_sensor, bin_rad: plane.bin_rad, points })
}

/// How far behind a bin's nearest return, in standard deviations of the camera's depth noise
/// there, its returns still count as the nearest surface's. The rows of the scan band see
/// the same surface in one bin (16 rows for a 4 mm band at 15 cm and 300 px/rad): the
/// nearest of them lies about 1.6 sigma in front of it (8 mm at the hand camera's 5 mm,
/// measured), which put fig. 5.15's 2 cm rolls 8 to 12 mm nearer than they stood. From there
/// the surface's returns reach some 5 sigma behind.
pub const NEAR_WINDOW_SIGMAS: f64 = 6.0;

/// The return a bin keeps: the median, by range, of those within the window behind the
/// nearest (`returns` is not empty).
fn bin_return(mut returns: Vec<ScanPoint>, noise: &super::camera::DepthNoise) -> ScanPoint {
    returns.sort_by(|a, b| a.range_m.total_cmp(&b.range_m));
    let nearest = returns[0].range_m;
    let window = NEAR_WINDOW_SIGMAS * noise.sigma_at(nearest);
    let near = returns.iter().take_while(|p| p.range_m <= nearest + window).count();
    returns[(near - 1) / 2]
}

/// The planar motion of the sensor between two scans: the pose of the current planar sensor
/// frame in the previous one (both level, so the 3-D pose is a turn about z and a shift).
pub fn ego_motion(world_from_previous: &Iso3, world_from_current: &Iso3) -> Isometry2<f64> {
    let previous_from_current = world_from_previous.inverse() * world_from_current;
    let x = previous_from_current.rotation * Vec3::x();
    let t = previous_from_current.translation.vector;
    Isometry2::new(Vector2::new(t.x, t.y), x.y.atan2(x.x))
}

/// How a scan is split into segments and how small the object's may be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentRules {
    /// Neighbouring returns whose ranges differ by more than this belong to different
    /// segments. Near a tangent the surface runs along the beams, so consecutive ranges on one
    /// object differ by up to `sqrt(2 r d bin)`: keep this above that.
    pub jump_m: f64,
    /// Neighbouring returns more than this many bins apart belong to different segments.
    pub max_gap_bins: usize,
    /// The fewest returns the object's segment may have.
    pub min_points: usize,
}

impl Default for SegmentRules {
    /// 5 cm jumps, a gap of more than 3 bins, at least 3 returns.
    fn default() -> Self {
        SegmentRules { jump_m: 0.05, max_gap_bins: 3, min_points: 3 }
    }
}

/// The scan's segments as index ranges into `scan.points`, in bearing order.
pub fn segments(scan: &Scan, rules: &SegmentRules) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    let max_gap_rad = (rules.max_gap_bins as f64 + 0.5) * scan.bin_rad;
    for k in 1..=scan.points.len() {
        let split = k == scan.points.len() || {
            let (a, b) = (scan.points[k - 1], scan.points[k]);
            (b.range_m - a.range_m).abs() > rules.jump_m || b.bearing_rad - a.bearing_rad > max_gap_rad
        };
        if split {
            out.push(start..k);
            start = k;
        }
    }
    out
}

/// A circle in the planar sensor frame: the filter's state `(x_c, y_c, r_c)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    pub x_m: f64,
    pub y_m: f64,
    pub r_m: f64,
}

impl Circle {
    pub fn to_vector(&self) -> Vector3<f64> {
        Vector3::new(self.x_m, self.y_m, self.r_m)
    }

    pub fn from_vector(v: &Vector3<f64>) -> Circle {
        Circle { x_m: v.x, y_m: v.y, r_m: v.z }
    }
}

/// The measurement of eq. 5.13: the tangent points `p1` (larger bearing, the object's left
/// edge) and `p2` (smaller bearing, its right edge), in the planar sensor frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentPoints {
    pub d1_m: f64,
    pub theta1_rad: f64,
    pub d2_m: f64,
    pub theta2_rad: f64,
}

impl TangentPoints {
    /// `z = (d1, theta1, d2, theta2)`.
    pub fn to_vector(&self) -> Vector4<f64> {
        Vector4::new(self.d1_m, self.theta1_rad, self.d2_m, self.theta2_rad)
    }

    pub fn from_vector(z: &Vector4<f64>) -> TangentPoints {
        TangentPoints { d1_m: z[0], theta1_rad: z[1], d2_m: z[2], theta2_rad: z[3] }
    }
}

/// The tangent points of the segment the tracker follows: the one whose returns lie nearest
/// the `predicted` circle on average (distance to its rim), or without a prediction the one
/// with the nearest return.
pub fn measure(scan: &Scan, rules: &SegmentRules, predicted: Option<&Circle>) -> Result<TangentPoints, TrackerError> {
    let pieces = segments(scan, rules);
    let score = |range: &std::ops::Range<usize>| -> f64 {
        let points = &scan.points[range.clone()];
        match predicted {
            Some(c) => {
                let centre = Vector2::new(c.x_m, c.y_m);
                points.iter().map(|p| ((p.xy() - centre).norm() - c.r_m).abs()).sum::<f64>() / points.len() as f64
            }
            None => points.iter().map(|p| p.range_m).fold(f64::INFINITY, f64::min),
        }
    };
    let chosen = pieces.iter().min_by(|a, b| score(a).total_cmp(&score(b))).ok_or(TrackerError::NoSegment)?;
    let points = &scan.points[chosen.clone()];
    if points.len() < rules.min_points.max(2) {
        return Err(TrackerError::TooFewPoints { points: points.len(), min: rules.min_points.max(2) });
    }
    let (right, left) = (points[0], points[points.len() - 1]);
    Ok(TangentPoints {
        d1_m: left.range_m,
        theta1_rad: left.bearing_rad,
        d2_m: right.range_m,
        theta2_rad: right.bearing_rad,
    })
}

/// The distances the model needs, once the state is known to be inside its domain.
struct Geometry {
    rho2: f64,
    rho: f64,
    d: f64,
}

fn geometry(state: &Vector3<f64>) -> Result<Geometry, TrackerError> {
    let (x, y, r) = (state.x, state.y, state.z);
    if !(x.is_finite() && y.is_finite() && r.is_finite()) {
        return Err(TrackerError::NonFinite("state"));
    }
    if r <= 0.0 {
        return Err(TrackerError::NonPositiveRadius { radius_m: r });
    }
    let rho2 = x * x + y * y;
    if rho2 <= r * r {
        return Err(TrackerError::SensorInsideCircle { distance_m: rho2.sqrt(), radius_m: r });
    }
    Ok(Geometry { rho2, rho: rho2.sqrt(), d: (rho2 - r * r).sqrt() })
}

/// Eq. 5.14: the tangent points a circle `(x_c, y_c, r_c)` would give, `+asin` for `p1`.
pub fn expected_tangents(state: &Vector3<f64>) -> Result<Vector4<f64>, TrackerError> {
    let g = geometry(state)?;
    let centre = state.y.atan2(state.x);
    let half_width = (state.z / g.rho).asin();
    Ok(Vector4::new(g.d, centre + half_width, g.d, centre - half_width))
}

/// The Jacobian of eq. 5.14 with respect to `(x_c, y_c, r_c)`. With `rho^2 = x^2 + y^2` and
/// `d = sqrt(rho^2 - r^2)`: `dd = (x, y, -r) / d`, `d atan2 = (-y, x, 0) / rho^2` and
/// `d asin(r / rho) = (-r x / (rho^2 d), -r y / (rho^2 d), 1 / d)`.
pub fn tangent_jacobian(state: &Vector3<f64>) -> Result<Matrix4x3<f64>, TrackerError> {
    let Geometry { rho2, d, .. } = geometry(state)?;
    let (x, y, r) = (state.x, state.y, state.z);
    let (bx, by) = (-y / rho2, x / rho2);
    let (ax, ay, ar) = (-r * x / (rho2 * d), -r * y / (rho2 * d), 1.0 / d);
    #[rustfmt::skip]
    let h = Matrix4x3::new(
        x / d,   y / d,   -r / d,
        bx + ax, by + ay, ar,
        x / d,   y / d,   -r / d,
        bx - ax, by - ay, -ar,
    );
    Ok(h)
}

/// Measurement noise of a time-of-flight camera: range sigma `a + b d^2` at the range `d` the
/// sensor reported, bearing sigma constant; `p1` and `p2` independent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TofNoise {
    /// `a`: the floor, which also covers the tangent points' bias (see the module's doc).
    pub range_sigma_m: f64,
    /// `b`, in 1/m.
    pub range_sigma_per_m2: f64,
    pub bearing_sigma_rad: f64,
}

impl TofNoise {
    pub fn range_sigma_m(&self, range_m: f64) -> f64 {
        self.range_sigma_m + self.range_sigma_per_m2 * range_m * range_m
    }

    /// `R = diag(sigma_d(d1)^2, sigma_theta^2, sigma_d(d2)^2, sigma_theta^2)`.
    pub fn covariance(&self, z: &TangentPoints) -> Matrix4<f64> {
        let b = self.bearing_sigma_rad.powi(2);
        Matrix4::from_diagonal(&Vector4::new(
            self.range_sigma_m(z.d1_m).powi(2),
            b,
            self.range_sigma_m(z.d2_m).powi(2),
            b,
        ))
    }
}

/// Process noise added at each prediction, in the sensor frame: the centre's variance grows by
/// `position_sigma_m^2 + (position_sigma_per_m * travelled)^2` along x and y (odometry and arm
/// errors grow with the motion), the radius's by `radius_sigma_m^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProcessNoise {
    pub position_sigma_m: f64,
    pub position_sigma_per_m: f64,
    pub radius_sigma_m: f64,
}

impl ProcessNoise {
    pub fn covariance(&self, travelled_m: f64) -> Matrix3<f64> {
        let p = self.position_sigma_m.powi(2) + (self.position_sigma_per_m * travelled_m).powi(2);
        Matrix3::from_diagonal(&Vector3::new(p, p, self.radius_sigma_m.powi(2)))
    }
}

/// The system model for a sensor that moved by `previous_from_current`: the state in the new
/// frame is `F x + u` with `F = [R^T 0; 0 1]` and `u = (-R^T t, 0)`, `(R, t)` the motion.
pub fn transition(previous_from_current: &Isometry2<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let back = previous_from_current.rotation.inverse();
    let r = back.to_rotation_matrix().into_inner();
    let shift = -(back * previous_from_current.translation.vector);
    let mut f = Matrix3::identity();
    f.fixed_view_mut::<2, 2>(0, 0).copy_from(&r);
    (f, Vector3::new(shift.x, shift.y, 0.0))
}

/// A matrix counts as positive definite when its Cholesky factor exists and no pivot squared
/// falls below this fraction of its largest diagonal entry: a covariance that rounding alone
/// keeps positive is already lost.
pub const PD_RELATIVE: f64 = 1e-12;

fn cholesky_checked<const N: usize>(m: &SMatrix<f64, N, N>) -> Option<nalgebra::Cholesky<f64, nalgebra::Const<N>>> {
    let scale = m.diagonal().max();
    let ch = m.cholesky()?;
    ch.l_dirty().diagonal().iter().all(|l| l * l > PD_RELATIVE * scale).then_some(ch)
}

/// The EKF on a circle `(x_c, y_c, r_c)` in the planar sensor frame of the latest scan.
#[derive(Clone, Debug, PartialEq)]
pub struct CircleTracker {
    state: Vector3<f64>,
    covariance: Matrix3<f64>,
    pub process: ProcessNoise,
    pub noise: TofNoise,
}

impl CircleTracker {
    /// A tracker from a prior (the head camera's estimate, moved into the hand's frame).
    pub fn new(
        prior: &Circle,
        covariance: &Matrix3<f64>,
        process: ProcessNoise,
        noise: TofNoise,
    ) -> Result<CircleTracker, TrackerError> {
        let state = prior.to_vector();
        geometry(&state)?;
        if !covariance.iter().all(|v| v.is_finite()) {
            return Err(TrackerError::NonFinite("prior covariance"));
        }
        if cholesky_checked(covariance).is_none() {
            return Err(TrackerError::NotPositiveDefinite(Covariance::Prior));
        }
        let sigmas = [
            process.position_sigma_m,
            process.position_sigma_per_m,
            process.radius_sigma_m,
            noise.range_sigma_m,
            noise.range_sigma_per_m2,
            noise.bearing_sigma_rad,
        ];
        if !sigmas.iter().all(|s| s.is_finite() && *s >= 0.0) {
            return Err(TrackerError::NonFinite("noise sigma (or it is negative)"));
        }
        Ok(CircleTracker { state, covariance: *covariance, process, noise })
    }

    pub fn circle(&self) -> Circle {
        Circle::from_vector(&self.state)
    }

    pub fn state(&self) -> &Vector3<f64> {
        &self.state
    }

    pub fn covariance(&self) -> &Matrix3<f64> {
        &self.covariance
    }

    /// Carries the estimate into the frame of a sensor that moved by `previous_from_current`
    /// (see [`ego_motion`]): `x <- F x + u`, `P <- F P F^T + Q`.
    pub fn predict(&mut self, previous_from_current: &Isometry2<f64>) -> Result<(), TrackerError> {
        let t = previous_from_current.translation.vector;
        let c = previous_from_current.rotation.complex();
        if !(t.x.is_finite() && t.y.is_finite() && c.re.is_finite() && c.im.is_finite()) {
            return Err(TrackerError::NonFinite("ego-motion"));
        }
        let (f, u) = transition(previous_from_current);
        self.state = f * self.state + u;
        self.covariance = f * self.covariance * f.transpose() + self.process.covariance(t.norm());
        Ok(())
    }

    /// The EKF update with the tangent points `z` and the noise model's `R` at their ranges.
    pub fn update(&mut self, z: &TangentPoints) -> Result<(), TrackerError> {
        self.update_with_noise(z, &self.noise.covariance(z))
    }

    /// The EKF update with a given measurement covariance. `P` is updated in Joseph form,
    /// `(I - K H) P (I - K H)^T + K R K^T`, as filterpy does; the bearing residuals are wrapped
    /// to [-pi, pi). Nothing changes when it fails.
    pub fn update_with_noise(&mut self, z: &TangentPoints, r: &Matrix4<f64>) -> Result<(), TrackerError> {
        let zv = z.to_vector();
        if !zv.iter().all(|v| v.is_finite()) {
            return Err(TrackerError::NonFinite("measurement"));
        }
        if !r.iter().all(|v| v.is_finite()) {
            return Err(TrackerError::NonFinite("measurement covariance"));
        }
        let h = tangent_jacobian(&self.state)?;
        let mut residual = zv - expected_tangents(&self.state)?;
        residual[1] = wrap_angle(residual[1]);
        residual[3] = wrap_angle(residual[3]);
        let pht = self.covariance * h.transpose();
        let s = h * pht + r;
        let s_inverse =
            cholesky_checked(&s).ok_or(TrackerError::NotPositiveDefinite(Covariance::Innovation))?.inverse();
        let k = pht * s_inverse;
        let state = self.state + k * residual;
        let i_kh = Matrix3::identity() - k * h;
        let covariance = i_kh * self.covariance * i_kh.transpose() + k * r * k.transpose();
        if !(state.iter().all(|v| v.is_finite()) && covariance.iter().all(|v| v.is_finite())) {
            return Err(TrackerError::NonFinite("updated estimate"));
        }
        if cholesky_checked(&covariance).is_none() {
            return Err(TrackerError::NotPositiveDefinite(Covariance::Posterior));
        }
        self.state = state;
        self.covariance = covariance;
        Ok(())
    }

    /// Measures the segment nearest the current estimate in `scan` (already in this scan's
    /// frame, after [`CircleTracker::predict`]) and updates with it.
    pub fn track(&mut self, scan: &Scan, rules: &SegmentRules) -> Result<TangentPoints, TrackerError> {
        let z = measure(scan, rules, Some(&self.circle()))?;
        self.update(&z)?;
        Ok(z)
    }
}

fn finite_pose(pose: &Iso3) -> bool {
    pose.translation.vector.iter().chain(pose.rotation.coords.iter()).all(|v| v.is_finite())
}

fn positive(what: &'static str, value: f64) -> Result<(), TrackerError> {
    if value > 0.0 { Ok(()) } else { Err(TrackerError::NotPositive { what, value }) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::shape::Shape;
    use crate::perception::{DepthNoise, looking_at};
    use crate::planning::RayCaster;
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use std::f64::consts::PI;

    const PROCESS: ProcessNoise =
        ProcessNoise { position_sigma_m: 0.0005, position_sigma_per_m: 0.01, radius_sigma_m: 0.0 };
    const TOF: TofNoise = TofNoise { range_sigma_m: 0.002, range_sigma_per_m2: 0.01, bearing_sigma_rad: 0.002 };

    fn prior_covariance(sigma_m: f64) -> Matrix3<f64> {
        Matrix3::from_diagonal_element(sigma_m * sigma_m)
    }

    /// A strip camera looking along the horizon: the rows around the scan plane, fast to render.
    fn strip_camera(noise: DepthNoise) -> DepthCamera {
        DepthCamera { fx: 300.0, fy: 300.0, cx: 160.0, cy: 20.0, width: 320, height: 40, range_m: (0.05, 3.0), noise }
    }

    #[test]
    fn the_jacobian_matches_finite_differences() {
        let mut rng = StdRng::seed_from_u64(11);
        for _ in 0..200 {
            let r = rng.random_range(0.01..0.2);
            let rho = rng.random_range(r * 1.05..2.0);
            let a = rng.random_range(-PI..PI);
            let state = Vector3::new(rho * a.cos(), rho * a.sin(), r);
            let h = tangent_jacobian(&state).unwrap();
            for j in 0..3 {
                let step = 1e-6 * rho;
                let (mut plus, mut minus) = (state, state);
                plus[j] += step;
                minus[j] -= step;
                let up = expected_tangents(&plus).unwrap();
                let down = expected_tangents(&minus).unwrap();
                for i in 0..4 {
                    let delta = if i % 2 == 1 { wrap_angle(up[i] - down[i]) } else { up[i] - down[i] };
                    let numeric = delta / (2.0 * step);
                    let scale = 1.0 + h[(i, j)].abs();
                    assert!(
                        (numeric - h[(i, j)]).abs() < 1e-5 * scale,
                        "dh{i}/dx{j} at {state:?}: {numeric} vs {}",
                        h[(i, j)]
                    );
                }
            }
        }
    }

    #[test]
    fn the_model_gives_the_left_tangent_first_at_the_tangent_length() {
        // A circle of radius 0.3 at distance 0.5 straight ahead: tangents at +-asin(0.6), 0.4 m away.
        let z = expected_tangents(&Vector3::new(0.5, 0.0, 0.3)).unwrap();
        assert!((z[0] - 0.4).abs() < 1e-12 && (z[2] - 0.4).abs() < 1e-12);
        assert!((z[1] - 0.6f64.asin()).abs() < 1e-12 && (z[3] + 0.6f64.asin()).abs() < 1e-12);
        // The points themselves lie on the circle, and the beams to them are tangent.
        for (d, theta) in [(z[0], z[1]), (z[2], z[3])] {
            let p = Vector2::new(d * theta.cos(), d * theta.sin());
            let c = Vector2::new(0.5, 0.0);
            assert!(((p - c).norm() - 0.3).abs() < 1e-12);
            assert!(p.dot(&(p - c)).abs() < 1e-12, "the radius is perpendicular to the beam");
        }
    }

    /// Noise-free tangents of `truth` seen from each frame of an approach, fed to a tracker.
    fn approach(tracker: &mut CircleTracker, truth_in_world: &Circle, steps: usize) -> Vec<Matrix3<f64>> {
        let mut covariances = Vec::new();
        let mut world_from_sensor = Isometry2::new(Vector2::new(0.0, 0.0), 0.0);
        for k in 0..steps {
            // From 1.0 m to 0.2 m in front of the object, sweeping sideways and turning a little.
            let s = k as f64 / (steps - 1).max(1) as f64;
            let next = Isometry2::new(Vector2::new(0.8 * s, 0.1 * (3.0 * s).sin()), 0.15 * (2.0 * s).sin());
            if k > 0 {
                tracker.predict(&(world_from_sensor.inverse() * next)).unwrap();
            }
            world_from_sensor = next;
            let c = world_from_sensor.inverse() * nalgebra::Point2::new(truth_in_world.x_m, truth_in_world.y_m);
            let z = expected_tangents(&Vector3::new(c.x, c.y, truth_in_world.r_m)).unwrap();
            tracker.update(&TangentPoints::from_vector(&z)).unwrap();
            covariances.push(*tracker.covariance());
        }
        covariances
    }

    #[test]
    fn the_filter_converges_on_exact_measurements_from_a_wrong_prior() {
        let truth = Circle { x_m: 1.0, y_m: 0.05, r_m: 0.04 };
        // 8 cm and 2 cm off: the head camera's rough estimate.
        let prior = Circle { x_m: 0.93, y_m: 0.1, r_m: 0.06 };
        // Process noise on the radius too, so that no component keeps its prior's pull for ever.
        let process = ProcessNoise { radius_sigma_m: 0.0005, ..PROCESS };
        let mut tracker = CircleTracker::new(&prior, &prior_covariance(0.05), process, TOF).unwrap();
        approach(&mut tracker, &truth, 40);
        // The last frame sits 0.8 m along x, turned by 0.15 sin(2) rad, 0.1 sin(3) m to the side.
        let last = Isometry2::new(Vector2::new(0.8, 0.1 * 3f64.sin()), 0.15 * 2f64.sin());
        let c = last.inverse() * nalgebra::Point2::new(truth.x_m, truth.y_m);
        let want = Vector3::new(c.x, c.y, truth.r_m);
        let after_approach = (tracker.state() - want).norm();
        assert!(after_approach < 1e-4, "{:?} vs {want:?}", tracker.state());
        // Held there, the process noise lets the prior's pull fade geometrically.
        let z = TangentPoints::from_vector(&expected_tangents(&want).unwrap());
        for _ in 0..100 {
            tracker.predict(&Isometry2::identity()).unwrap();
            tracker.update(&z).unwrap();
        }
        let held = (tracker.state() - want).norm();
        assert!(held < 1e-9, "{held} after {after_approach}: {:?} vs {want:?}", tracker.state());
    }

    #[test]
    fn uncertainty_shrinks_as_the_sensor_approaches() {
        let truth = Circle { x_m: 1.0, y_m: 0.0, r_m: 0.04 };
        // No process noise: the covariance is the information gathered so far, and the last
        // measurements, taken close, are the most precise; the position variances must fall.
        let quiet = ProcessNoise { position_sigma_m: 0.0, position_sigma_per_m: 0.0, radius_sigma_m: 0.0 };
        let mut tracker = CircleTracker::new(&truth, &prior_covariance(0.05), quiet, TOF).unwrap();
        let covariances = approach(&mut tracker, &truth, 30);
        let trace = |p: &Matrix3<f64>| p.trace();
        assert!(covariances.windows(2).all(|w| trace(&w[1]) < trace(&w[0])), "the trace falls at every update");
        // With process noise, what one update leaves depends only on the sensor noise at that
        // range: repeated at 1 m and at 0.2 m until steady, the near one is far tighter.
        let steady = |range_m: f64| {
            let c = Circle { x_m: range_m, y_m: 0.0, r_m: 0.04 };
            let z = TangentPoints::from_vector(&expected_tangents(&c.to_vector()).unwrap());
            let mut t = CircleTracker::new(&c, &prior_covariance(0.05), PROCESS, TOF).unwrap();
            for _ in 0..50 {
                t.predict(&Isometry2::identity()).unwrap();
                t.update(&z).unwrap();
            }
            t.covariance().trace()
        };
        let (far, near) = (steady(1.0), steady(0.2));
        assert!(near < 0.5 * far, "steady trace at 0.2 m {near}, at 1 m {far}");
    }

    #[test]
    fn a_rendered_cylinder_gives_tangent_points_on_its_circle() {
        let r = 0.04;
        let cylinder = Shape::Cylinder { radius_m: r, half_height_m: 0.1 };
        let centre = Pt3::new(0.6, 0.08, 0.1);
        let table = Shape::Box { half_extents_m: Vec3::new(1.0, 1.0, 0.02) };
        let scene = RayCaster::new(&[
            (Iso3::translation(centre.x, centre.y, centre.z), &cylinder),
            (Iso3::translation(0.6, 0.0, -0.02), &table),
        ]);
        let camera = strip_camera(DepthNoise::Constant { sigma_m: 0.0 });
        for (eye, target) in [
            (Pt3::new(0.0, 0.0, 0.1), Pt3::new(1.0, 0.0, 0.1)),
            (Pt3::new(0.2, -0.1, 0.1), Pt3::new(0.6, 0.1, 0.1)),
            (Pt3::new(0.3, 0.2, 0.12), Pt3::new(0.6, 0.05, 0.08)),
        ] {
            let world_from_camera = looking_at(eye, target);
            let image = camera.render(&world_from_camera, &scene, 1);
            let plane = ScanPlane::for_camera(&camera, 0.1, 0.004);
            let scan = scan(&image, &camera, &world_from_camera, &plane).unwrap();
            assert_eq!(segments(&scan, &SegmentRules::default()).len(), 1, "the cylinder alone");
            let z = measure(&scan, &SegmentRules::default(), None).unwrap();
            let c = scan.world_from_sensor.inverse() * centre;
            let want = expected_tangents(&Vector3::new(c.x, c.y, r)).unwrap();
            let got = z.to_vector();
            // The extreme returns lie inside the tangents by at most a bin or so (tilted
            // cameras spread a bin over neighbouring columns), and short of them by at most
            // sqrt(2 r d delta).
            let delta = 1.5 * plane.bin_rad;
            let short = (2.0 * r * want[0] * delta).sqrt();
            assert!(got[1] <= want[1] + 1e-9 && got[1] > want[1] - delta, "left bearing {got:?} vs {want:?}");
            assert!(got[3] >= want[3] - 1e-9 && got[3] < want[3] + delta, "right bearing {got:?} vs {want:?}");
            for i in [0, 2] {
                assert!(got[i] <= want[i] + 1e-6 && got[i] > want[i] - short, "range {i}: {got:?} vs {want:?}");
            }
            // And both returns lie on the true circle.
            for (d, theta) in [(z.d1_m, z.theta1_rad), (z.d2_m, z.theta2_rad)] {
                let p = Vector2::new(d * theta.cos(), d * theta.sin());
                assert!(((p - Vector2::new(c.x, c.y)).norm() - r).abs() < 1e-4, "{p:?} off the rim");
            }
        }
    }

    /// A 2 cm roll 15 cm before a camera of 5 mm depth noise (the built-in hand camera's): the
    /// scan's returns lie on its rim, not in front of it. Keeping each bin's nearest return of
    /// the band's rows put them 8 mm in front (measured, about 1.6 sigma).
    #[test]
    fn a_noisy_camera_s_scan_lies_on_the_surface_not_in_front_of_it() {
        let r = 0.01;
        let roll = Shape::Cylinder { radius_m: r, half_height_m: 0.06 };
        let centre = Pt3::new(0.15, 0.0, 0.1);
        let scene = RayCaster::new(&[(Iso3::translation(centre.x, centre.y, centre.z), &roll)]);
        let camera = strip_camera(DepthNoise::Constant { sigma_m: 0.005 });
        let world_from_camera = looking_at(Pt3::new(0.0, 0.0, 0.1), Pt3::new(1.0, 0.0, 0.1));
        let plane = ScanPlane::for_camera(&camera, 0.1, 0.004);
        let mut offsets = Vec::new();
        for seed in 1..=10 {
            let image = camera.render(&world_from_camera, &scene, seed);
            let scan = scan(&image, &camera, &world_from_camera, &plane).unwrap();
            let c = scan.world_from_sensor.inverse() * centre;
            offsets.extend(scan.points.iter().map(|p| (p.xy() - Vector2::new(c.x, c.y)).norm() - r));
        }
        assert!(offsets.len() > 100, "{} returns", offsets.len());
        let mean = offsets.iter().sum::<f64>() / offsets.len() as f64;
        assert!(mean.abs() < 1.5e-3, "the returns lie {} mm off the rim on average", mean * 1e3);
    }

    #[test]
    fn segments_split_at_jumps_and_the_tracker_follows_the_predicted_one() {
        let point = |range_m: f64, k: i32| ScanPoint { range_m, bearing_rad: f64::from(k) * 0.01 };
        // A near object on the right, a farther one on the left, touching in bearing.
        let mut points: Vec<ScanPoint> = (-10..0).map(|k| point(0.5, k)).collect();
        points.extend((0..10).map(|k| point(0.8, k)));
        points.push(point(0.8, 20)); // past a gap of 10 bins: a third segment of one point
        let scan = Scan { world_from_sensor: Iso3::identity(), bin_rad: 0.01, points };
        let rules = SegmentRules::default();
        assert_eq!(segments(&scan, &rules), vec![0..10, 10..20, 20..21]);
        let nearest = measure(&scan, &rules, None).unwrap();
        assert_eq!((nearest.d1_m, nearest.d2_m), (0.5, 0.5));
        assert!((nearest.theta1_rad + 0.01).abs() < 1e-12, "p1 is the largest bearing");
        assert!((nearest.theta2_rad + 0.1).abs() < 1e-12, "p2 the smallest");
        // A prediction around the far object picks it.
        let far = Circle { x_m: 0.85, y_m: 0.04, r_m: 0.05 };
        assert_eq!(measure(&scan, &rules, Some(&far)).unwrap().d1_m, 0.8);
        // A prediction on the lone point picks it, and it is too small.
        let lone = Circle { x_m: 0.8 * 0.2f64.cos(), y_m: 0.8 * 0.2f64.sin(), r_m: 0.0 };
        assert_eq!(measure(&scan, &rules, Some(&lone)), Err(TrackerError::TooFewPoints { points: 1, min: 3 }));
        let empty = Scan { points: Vec::new(), ..scan };
        assert_eq!(measure(&empty, &rules, None), Err(TrackerError::NoSegment));
    }

    #[test]
    fn an_empty_view_has_no_segment() {
        let camera = strip_camera(DepthNoise::Constant { sigma_m: 0.0 });
        let nothing = RayCaster::new(&[]);
        let pose = looking_at(Pt3::new(0.0, 0.0, 0.1), Pt3::new(1.0, 0.0, 0.1));
        let image = camera.render(&pose, &nothing, 1);
        let s = scan(&image, &camera, &pose, &ScanPlane::for_camera(&camera, 0.1, 0.004)).unwrap();
        assert!(s.points.is_empty());
        assert_eq!(measure(&s, &SegmentRules::default(), None), Err(TrackerError::NoSegment));
    }

    #[test]
    fn the_model_is_undefined_inside_the_circle_and_for_no_radius() {
        assert_eq!(
            expected_tangents(&Vector3::new(0.03, 0.04, 0.05)),
            Err(TrackerError::SensorInsideCircle { distance_m: 0.05, radius_m: 0.05 })
        );
        assert!(matches!(
            tangent_jacobian(&Vector3::new(0.01, 0.0, 0.05)),
            Err(TrackerError::SensorInsideCircle { .. })
        ));
        assert_eq!(
            expected_tangents(&Vector3::new(1.0, 0.0, 0.0)),
            Err(TrackerError::NonPositiveRadius { radius_m: 0.0 })
        );
        let inside = Circle { x_m: 0.01, y_m: 0.0, r_m: 0.05 };
        assert!(matches!(
            CircleTracker::new(&inside, &prior_covariance(0.01), PROCESS, TOF),
            Err(TrackerError::SensorInsideCircle { .. })
        ));
        // A tracker whose estimate the motion carries around the sensor refuses the update.
        let mut t =
            CircleTracker::new(&Circle { x_m: 0.3, y_m: 0.0, r_m: 0.05 }, &prior_covariance(0.01), PROCESS, TOF)
                .unwrap();
        t.predict(&Isometry2::new(Vector2::new(0.3, 0.0), 0.0)).unwrap();
        let before = t.clone();
        let z = TangentPoints { d1_m: 0.3, theta1_rad: 0.1, d2_m: 0.3, theta2_rad: -0.1 };
        assert!(matches!(t.update(&z), Err(TrackerError::SensorInsideCircle { .. })));
        assert_eq!(t, before, "a failed update changes nothing");
    }

    #[test]
    fn a_covariance_that_loses_positive_definiteness_is_an_error() {
        let c = Circle { x_m: 0.5, y_m: 0.0, r_m: 0.04 };
        let z = TangentPoints::from_vector(&expected_tangents(&c.to_vector()).unwrap());
        let exact = TofNoise { range_sigma_m: 0.0, range_sigma_per_m2: 0.0, bearing_sigma_rad: 0.0 };
        let mut t = CircleTracker::new(&c, &prior_covariance(0.01), PROCESS, exact).unwrap();
        // Four exact numbers of three unknowns: S = H P H^T has rank 3.
        assert_eq!(t.update(&z), Err(TrackerError::NotPositiveDefinite(Covariance::Innovation)));
        // Exact bearings with noisy ranges: S is fine, but two directions of P collapse to 0.
        t.noise = TofNoise { bearing_sigma_rad: 0.0, ..TOF };
        let before = t.clone();
        assert_eq!(t.update(&z), Err(TrackerError::NotPositiveDefinite(Covariance::Posterior)));
        assert_eq!(t, before);
        let singular = Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-4, 0.0));
        assert_eq!(
            CircleTracker::new(&c, &singular, PROCESS, TOF),
            Err(TrackerError::NotPositiveDefinite(Covariance::Prior))
        );
    }

    #[test]
    fn non_finite_inputs_are_errors() {
        let c = Circle { x_m: 0.5, y_m: 0.0, r_m: 0.04 };
        let mut t = CircleTracker::new(&c, &prior_covariance(0.01), PROCESS, TOF).unwrap();
        let z = TangentPoints { d1_m: f64::NAN, theta1_rad: 0.1, d2_m: 0.5, theta2_rad: -0.1 };
        assert_eq!(t.update(&z), Err(TrackerError::NonFinite("measurement")));
        assert_eq!(
            t.predict(&Isometry2::new(Vector2::new(f64::INFINITY, 0.0), 0.0)),
            Err(TrackerError::NonFinite("ego-motion"))
        );
        assert_eq!(
            CircleTracker::new(&Circle { r_m: f64::NAN, ..c }, &prior_covariance(0.01), PROCESS, TOF),
            Err(TrackerError::NonFinite("state"))
        );
        let bad_noise = TofNoise { bearing_sigma_rad: -1.0, ..TOF };
        assert!(matches!(
            CircleTracker::new(&c, &prior_covariance(0.01), PROCESS, bad_noise),
            Err(TrackerError::NonFinite(_))
        ));
        let camera = strip_camera(DepthNoise::Constant { sigma_m: 0.0 });
        let mut image =
            DepthImage { width: camera.width, height: camera.height, depth_m: vec![0.0; camera.width * camera.height] };
        image.depth_m[5] = f32::NAN;
        let pose = looking_at(Pt3::new(0.0, 0.0, 0.1), Pt3::new(1.0, 0.0, 0.1));
        let plane = ScanPlane::for_camera(&camera, 0.1, 0.004);
        assert_eq!(scan(&image, &camera, &pose, &plane), Err(TrackerError::NonFinite("depth pixel")));
        let short = DepthImage { depth_m: vec![0.0; 10], ..image.clone() };
        assert!(matches!(scan(&short, &camera, &pose, &plane), Err(TrackerError::ImageSize { pixels: 10, .. })));
        let mut lost = pose;
        lost.translation.vector.x = f64::NAN;
        assert_eq!(scan(&image, &camera, &lost, &plane), Err(TrackerError::NonFinite("camera pose")));
        let down = looking_at(Pt3::new(0.0, 0.0, 1.0), Pt3::new(0.0, 0.0, 0.0));
        assert_eq!(planar_sensor_frame(&down, 0.1), Err(TrackerError::VerticalView));
        assert_eq!(
            scan(&image, &camera, &pose, &ScanPlane { tolerance_m: 0.0, ..plane }),
            Err(TrackerError::NotPositive { what: "scan tolerance", value: 0.0 })
        );
    }

    #[test]
    fn the_ego_motion_of_two_sensor_frames_moves_a_fixed_point_into_the_new_frame() {
        let a = planar_sensor_frame(&looking_at(Pt3::new(0.0, 0.0, 0.3), Pt3::new(1.0, 0.2, 0.1)), 0.1).unwrap();
        let b = planar_sensor_frame(&looking_at(Pt3::new(0.2, 0.1, 0.25), Pt3::new(1.0, -0.1, 0.1)), 0.1).unwrap();
        let world = Pt3::new(0.9, 0.05, 0.1);
        let (in_a, in_b) = (a.inverse() * world, b.inverse() * world);
        assert!(in_a.z.abs() < 1e-12 && in_b.z.abs() < 1e-12, "level frames at the scan height");
        let (f, u) = transition(&ego_motion(&a, &b));
        let moved = f * Vector3::new(in_a.x, in_a.y, 0.04) + u;
        assert!((moved - Vector3::new(in_b.x, in_b.y, 0.04)).norm() < 1e-12, "{moved:?} vs {in_b:?}");
    }
}
