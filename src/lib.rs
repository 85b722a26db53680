//! skillasm: assembly skill programs for mobile manipulators.
//!
//! The pipeline: `.asm` text is parsed ([`dsl`]) into a syntax tree, built into an assembly
//! tree and checked ([`assembly`]) against the part library and world ([`parts`]). See
//! ARCHITECTURE.md for the map of modules and which way their dependencies run.

pub mod assembly;
pub mod backend;
pub mod bayes;
pub mod control;
pub mod diag;
pub mod dsl;
pub mod exec;
pub mod experiment;
pub mod geom;
pub mod grasp;
pub mod html;
pub mod kinematics;
pub mod localize;
pub mod mesh;
pub mod parts;
pub mod perception;
pub mod pipeline;
pub mod placement;
pub mod planning;
pub mod reach;
pub mod report;
pub mod robot;
pub mod sequence;
pub mod skills;
pub mod synthesis;
pub mod yaml;
