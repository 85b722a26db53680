//! Grasp decisions: the thesis's own numbers (fig. 4.6), grasp ranking and selection for the
//! steps of the example programs, and platform placement against eq. 3.1.

use skillasm::bayes::Gaussian1;
use skillasm::grasp::success::ParallelGripper1d;

/// Fig. 4.6: the best pre-touch configuration of the 1-D example reaches P(S) = 0.13 under
/// N(0, 0.3²) and 0.76 under N(0, 0.03²), wide open and centred on the posterior's mean.
#[test]
fn figure_4_6_optima() {
    let gripper = ParallelGripper1d { object_width_m: 0.2, max_opening_m: 0.4 };
    for (std, expected) in [(0.3, 0.13), (0.03, 0.76)] {
        let (u1, u2, p) = gripper.best_pre_touch(&Gaussian1 { mean: 0.0, std }, (-0.3, 0.3), 60);
        assert_eq!(format!("{p:.2}"), format!("{expected:.2}"), "std {std}: P(S) = {p}");
        assert!((u1 - 0.4).abs() < 1e-12 && u2.abs() < 1e-12, "std {std}: optimum at ({u1}, {u2})");
    }
    // A posterior off-centre moves the optimum with it.
    let (_, u2, _) = gripper.best_pre_touch(&Gaussian1 { mean: 0.05, std: 0.03 }, (-0.3, 0.3), 60);
    assert!((u2 - 0.05).abs() < 1e-12, "{u2}");
}
