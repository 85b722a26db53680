//! Perception for grasping unknown objects (thesis chapter 4): simulated depth cameras
//! (`camera`) and the p-SDF that fuses their images into a probabilistic surface (`psdf`).

pub mod camera;
pub mod psdf;

pub use camera::{DepthCamera, DepthImage, DepthNoise, looking_at};
pub use psdf::{Psdf, PsdfError, fuse};
