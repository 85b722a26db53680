//! Perception for grasping unknown objects (thesis chapter 4): simulated depth cameras
//! (`camera`), the p-SDF that fuses their images into a probabilistic surface (`psdf`), plane
//! fits for the table and for contact patches (`ransac`), and the fingertip proximity sensors
//! of fig. 4.10 (`proximity`).

pub mod camera;
pub mod objects;
pub mod proximity;
pub mod psdf;
pub mod ransac;
pub mod repair;
pub mod tracker;

pub use camera::{DepthCamera, DepthImage, DepthNoise, looking_at};
pub use objects::{MeshProblem, check_closed, outward, test_object, test_objects, upright_scaled, volume_m3, welded};
pub use psdf::{Psdf, PsdfError, fuse};
pub use ransac::{ObjectBox, Plane, PlaneFit, fit_plane, remove_plane_and_box};
pub use tracker::{
    Circle, CircleTracker, Covariance, ProcessNoise, Scan, ScanPlane, ScanPoint, SegmentRules, TangentPoints, TofNoise,
    TrackerError,
};
