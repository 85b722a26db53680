//! The pipeline as two library functions, `parse -> load -> build -> check` and
//! `compile -> execute -> summarize`: [`check_file`] (or [`check_source`]) from a program file
//! to a [`Checked`] program with every diagnostic, and [`run`] from a checked [`Program`] on a
//! robot to its events, report and summary. The CLI, the benchmarks, the experiments and the
//! tests all go through these two.

mod check;
mod run;
mod shared;

pub use check::{Checked, check_file, check_source};
pub use run::{On, Program, Run, RunError, Verdict, plan_source, run};
pub use shared::{SharedPlans, plan_sources};
