//! The 1-D grasping example of thesis section 4.4.2: a parallel gripper (opening u1 up to
//! 0.4) grasps an object of width 0.2 whose position is known only through a Gaussian
//! posterior. The success model of eq. 4.4 is marginalized over the posterior (eq. 4.1) and
//! maximized over the pre-touch configuration (u1, u2) (eq. 4.2), for a wide posterior
//! N(0, 0.3²) and a narrow one N(0, 0.03²); the thesis's figure 4.6 reports optima of 0.13
//! and 0.76 (its 0.3 and 0.03 are standard deviations).
//!
//! Run: `cargo run --release --example grasp_1d`. Prints the contour of P(S) over (u1, u2)
//! for both posteriors as a coarse table, then both optima.

use skillasm::bayes::Gaussian1;
use skillasm::grasp::success::ParallelGripper1d;

fn main() {
    let gripper = ParallelGripper1d { object_width_m: 0.2, max_opening_m: 0.4 };
    let u2_range = (-0.3, 0.3);
    let mut optima = Vec::new();
    for (label, std) in [("wide", 0.3), ("narrow", 0.03)] {
        let posterior = Gaussian1 { mean: 0.0, std };
        println!("P(S) for the {label} posterior N(0, {std}^2): rows u1 (opening), columns u2 (position)");
        print!("{:>8}", "u1 \\ u2");
        let columns: Vec<f64> = (0..=12).map(|j| u2_range.0 + 0.05 * j as f64).collect();
        for u2 in &columns {
            print!("{u2:>6.2}");
        }
        println!();
        for i in (0..=8).rev() {
            let u1 = 0.05 * i as f64;
            print!("{u1:>8.2}");
            for &u2 in &columns {
                print!("{:>6.2}", gripper.marginal_success(&posterior, u1, u2));
            }
            println!();
        }
        let (u1, u2, p) = gripper.best_pre_touch(&posterior, u2_range, 120);
        println!("optimum: u1 = {u1:.3}, u2 = {u2:+.3}, P(S) = {p:.4}\n");
        optima.push((label, std, p));
    }
    for (label, std, p) in &optima {
        println!("{label} posterior (std {std}): optimal P(S) = {p:.2}");
    }
    println!("(thesis fig. 4.6: 0.13 and 0.76)");
}
