//! Localization of the mobile base in the plane: planar laser scans matched against a 2D map
//! of the static world ([`FloorMap`]). So far the map: segments and the exact distance field
//! over them.
//!
//! **Invariant:** `localize` knows no robot, scene or file; the caller turns its world into a
//! [`FloorMap`].

mod map;
#[cfg(test)]
mod tests;

pub use map::{DEFAULT_RESOLUTION_M, FloorMap, MARGIN_M, MAX_CELLS, Segment};
