//! Localization against scans cast in known worlds: a seeded ray caster over the map's own
//! segments (or another world's), with optional Gaussian range noise.

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

use super::*;
use crate::geom::wrap_angle;

/// A 6 m x 5 m room with a 1.2 x 0.8 table footprint and a 0.3 x 0.3 obstacle.
fn room() -> Vec<Segment> {
    let boxed = |cx: f64, cy: f64, w: f64, h: f64| {
        FloorMap::polygon(&[
            [cx - w / 2.0, cy - h / 2.0],
            [cx + w / 2.0, cy - h / 2.0],
            [cx + w / 2.0, cy + h / 2.0],
            [cx - w / 2.0, cy + h / 2.0],
        ])
    };
    [boxed(3.0, 2.5, 6.0, 5.0), boxed(4.6, 3.9, 1.2, 0.8), boxed(1.2, 3.8, 0.3, 0.3)].concat()
}

/// Two scanners at opposite corners of a 0.6 x 0.5 base, facing out of their corners.
const SCANNERS: [[f64; 3]; 2] =
    [[0.3, 0.25, std::f64::consts::FRAC_PI_4], [-0.3, -0.25, -3.0 * std::f64::consts::FRAC_PI_4]];
const MAX_RANGE_M: f64 = 30.0;

/// Distance along the ray from `origin` in direction `angle` to the first segment it meets.
fn cast(world: &[Segment], origin: [f64; 2], angle: f64) -> Option<f64> {
    let (dy, dx) = angle.sin_cos();
    let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    world
        .iter()
        .filter_map(|[a, b]| {
            let e = [b[0] - a[0], b[1] - a[1]];
            let denominator = cross([dx, dy], e);
            if denominator.abs() < 1e-15 {
                return None;
            }
            let w = [a[0] - origin[0], a[1] - origin[1]];
            let (t, s) = (cross(w, e) / denominator, cross(w, [dx, dy]) / denominator);
            (t > 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
        })
        .min_by(f64::total_cmp)
        .filter(|&t| t <= MAX_RANGE_M)
}

/// Scans of `world` from the base at `world_from_base`: 270 deg, 541 beams per scanner, with
/// seeded range noise of `noise_m`.
fn scans(world: &[Segment], world_from_base: Pose, noise_m: f64, seed: u64) -> Vec<Scan> {
    let mut rng = StdRng::seed_from_u64(seed);
    let noise = Normal::new(0.0, noise_m.max(1e-300)).expect("a valid deviation");
    let [x, y, theta] = world_from_base;
    SCANNERS
        .iter()
        .map(|&base_from_scanner| {
            let [sx, sy, yaw] = base_from_scanner;
            let (sin, cos) = theta.sin_cos();
            let origin = [x + cos * sx - sin * sy, y + sin * sx + cos * sy];
            let beams = (0..541)
                .filter_map(|i| {
                    let angle = (-135.0 + 0.5 * i as f64).to_radians();
                    let range = cast(world, origin, theta + yaw + angle)?;
                    let reading = if noise_m > 0.0 { range + noise.sample(&mut rng) } else { range };
                    Some((angle, reading))
                })
                .collect();
            Scan { base_from_scanner, beams, noise_m }
        })
        .collect()
}

const TRUTH: Pose = [2.6, 2.1, 0.35];

/// The truth moved 20 cm and 10 deg.
fn prior() -> Pose {
    [TRUTH[0] + 0.12, TRUTH[1] - 0.16, TRUTH[2] - 10f64.to_radians()]
}

fn error(estimate: Pose, truth: Pose) -> (f64, f64) {
    ((estimate[0] - truth[0]).hypot(estimate[1] - truth[1]), wrap_angle(estimate[2] - truth[2]).abs())
}

#[test]
fn a_noise_free_scan_localizes_within_a_millimetre() {
    let map = FloorMap::from_segments(room());
    let scans = scans(&room(), TRUTH, 0.0, 1);
    let estimate = localize(&map, &scans, prior(), &Options::default()).expect("a full estimate");
    let (position_m, theta_rad) = error(estimate.pose, TRUTH);
    assert!(position_m < 1e-3 && theta_rad < 0.1f64.to_radians(), "{estimate:?}");
    assert!(position_m < 1e-6, "exact geometry converges far below a millimetre: {position_m}");
    assert_eq!((estimate.matched, estimate.beams), (1082, 1082));
    assert!(estimate.rms_m < 1e-6, "{estimate:?}");
}

#[test]
fn a_noisy_scan_localizes_within_a_centimetre_and_its_covariance_holds_the_error() {
    let map = FloorMap::from_segments(room());
    for seed in 0..5 {
        let scans = scans(&room(), TRUTH, 0.01, seed);
        let estimate = localize(&map, &scans, prior(), &Options::default()).expect("a full estimate");
        let (position_m, theta_rad) = error(estimate.pose, TRUTH);
        assert!(position_m < 0.01 && theta_rad < 1f64.to_radians(), "seed {seed}: {estimate:?}");
        let e = [estimate.pose[0] - TRUTH[0], estimate.pose[1] - TRUTH[1], wrap_angle(estimate.pose[2] - TRUTH[2])];
        for (i, e) in e.iter().enumerate() {
            let sigma = estimate.covariance[i][i].sqrt();
            assert!(e.abs() <= 3.0 * sigma, "seed {seed}, coordinate {i}: error {e} against sigma {sigma}");
        }
        // The residual is across the wall, the noise along the beam: oblique beams see less of it.
        assert!(estimate.rms_m > 0.005 && estimate.rms_m < 0.011, "seed {seed}: {estimate:?}");
    }
}

#[test]
fn one_straight_wall_is_degenerate_along_it() {
    let (cos, sin) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let wall = vec![[[-10.0 * cos, -10.0 * sin], [10.0 * cos, 10.0 * sin]]];
    let map = FloorMap::from_segments(wall.clone());
    // 1.5 m off the wall, on its left; the prior 12 cm along it, 8 cm across and 5 deg off.
    let (along, across) = ([cos, sin], [-sin, cos]);
    let truth = [1.0 * along[0] + 1.5 * across[0], 1.0 * along[1] + 1.5 * across[1], 0.4];
    let prior = [
        truth[0] + 0.12 * along[0] - 0.08 * across[0],
        truth[1] + 0.12 * along[1] - 0.08 * across[1],
        truth[2] + 5f64.to_radians(),
    ];
    let scans = scans(&wall, truth, 0.0, 1);
    let result = localize(&map, &scans, prior, &Options::default());
    let Err(LocalizeError::Degenerate { partial, along: words }) = result else {
        panic!("expected a degenerate estimate, got {result:?}")
    };
    assert_eq!(words, "along the line at 30 deg to x");
    let component = |p: Pose, axis: [f64; 2]| p[0] * axis[0] + p[1] * axis[1];
    assert!((component(partial.pose, across) - component(truth, across)).abs() < 1e-3, "{partial:?}");
    assert!((component(partial.pose, along) - component(prior, along)).abs() < 1e-3, "{partial:?}");
    assert!(wrap_angle(partial.pose[2] - truth[2]).abs() < 0.1f64.to_radians(), "{partial:?}");
    let along_variance: f64 = (0..2)
        .flat_map(|i| (0..2).map(move |j| (i, j)))
        .map(|(i, j)| along[i] * partial.covariance[i][j] * along[j])
        .sum();
    assert!(along_variance.abs() < 1e-12, "the covariance says nothing along the wall: {partial:?}");
}

#[test]
fn a_scan_of_another_world_matches_too_little() {
    let map = FloorMap::from_segments(room());
    let elsewhere = [TRUTH[0], TRUTH[1]];
    let closet = FloorMap::polygon(&[
        [elsewhere[0] - 0.6, elsewhere[1] - 0.6],
        [elsewhere[0] + 0.6, elsewhere[1] - 0.6],
        [elsewhere[0] + 0.6, elsewhere[1] + 0.6],
        [elsewhere[0] - 0.6, elsewhere[1] + 0.6],
    ]);
    let scans = scans(&closet, TRUTH, 0.0, 1);
    let result = localize(&map, &scans, TRUTH, &Options::default());
    assert_eq!(result, Err(LocalizeError::TooFewMatches { matched: 0, beams: 1082 }));
}

#[test]
fn no_returns_are_reported() {
    let map = FloorMap::from_segments(room());
    assert_eq!(localize(&map, &[], TRUTH, &Options::default()), Err(LocalizeError::NoReturns));
    let silent: Vec<Scan> = SCANNERS
        .iter()
        .map(|&base_from_scanner| Scan { base_from_scanner, beams: Vec::new(), noise_m: 0.01 })
        .collect();
    assert_eq!(localize(&map, &silent, TRUTH, &Options::default()), Err(LocalizeError::NoReturns));
}

#[test]
fn beams_that_are_not_numbers_are_skipped() {
    let map = FloorMap::from_segments(room());
    let mut scans = scans(&room(), TRUTH, 0.0, 1);
    scans[0].beams[10].1 = f64::NAN;
    scans[0].beams[20].0 = f64::NAN;
    scans[1].beams[30] = (f64::INFINITY, 1.0);
    scans[1].beams[40].1 = -1.0;
    let estimate = localize(&map, &scans, prior(), &Options::default()).expect("a full estimate");
    assert_eq!(estimate.beams, 1078);
    assert!(error(estimate.pose, TRUTH).0 < 1e-3, "{estimate:?}");
    let all_nan: Vec<Scan> = scans.iter().map(|s| Scan { beams: vec![(f64::NAN, f64::NAN); 3], ..s.clone() }).collect();
    assert_eq!(localize(&map, &all_nan, prior(), &Options::default()), Err(LocalizeError::NoReturns));
}

#[test]
fn a_prior_scan_or_option_that_is_not_a_number_is_an_error() {
    let map = FloorMap::from_segments(room());
    let good = scans(&room(), TRUTH, 0.0, 1);
    let prior = [TRUTH[0], f64::NAN, TRUTH[2]];
    let result = localize(&map, &good, prior, &Options::default());
    assert!(matches!(result, Err(LocalizeError::BadPrior { .. })), "{result:?}");
    let mut bad = good.clone();
    bad[1].base_from_scanner[2] = f64::NAN;
    assert_eq!(localize(&map, &bad, TRUTH, &Options::default()), Err(LocalizeError::BadScan { scan: 1 }));
    let mut bad = good.clone();
    bad[0].noise_m = f64::NAN;
    assert_eq!(localize(&map, &bad, TRUTH, &Options::default()), Err(LocalizeError::BadScan { scan: 0 }));
    let options = Options { coarse_step_rad: f64::NAN, ..Options::default() };
    assert!(matches!(
        localize(&map, &good, TRUTH, &options),
        Err(LocalizeError::BadOption { option: "coarse_step_rad", .. })
    ));
    let options = Options { window_m: 1e9, ..Options::default() };
    assert!(matches!(localize(&map, &good, TRUTH, &options), Err(LocalizeError::BadOption { option: "window_m", .. })));
}

#[test]
fn segments_that_are_not_numbers_are_left_out_of_the_map() {
    let mut segments = room();
    segments.push([[f64::NAN, 0.0], [1.0, 1.0]]);
    segments.push([[0.0, 0.0], [f64::INFINITY, 1.0]]);
    let map = FloorMap::from_segments(segments);
    assert_eq!(map.segments(), room().as_slice());
    assert!(map.distance([f64::NAN, 1.0]).is_nan());
    let empty = FloorMap::from_segments(Vec::new());
    assert_eq!(empty.distance([1.0, 2.0]), f64::INFINITY);
    let scans = scans(&room(), TRUTH, 0.0, 1);
    assert!(matches!(localize(&empty, &scans, TRUTH, &Options::default()), Err(LocalizeError::TooFewMatches { .. })));
}

#[test]
fn the_field_finds_the_exact_nearest_segment() {
    let map = FloorMap::from_segments(room());
    let mut rng = StdRng::seed_from_u64(7);
    let uniform = rand_distr::Uniform::new(-2.0, 8.0).expect("a valid range");
    for _ in 0..20_000 {
        let p = [uniform.sample(&mut rng), uniform.sample(&mut rng)];
        let exact = room().iter().map(|s| map::closest(p, s).1.sqrt()).fold(f64::INFINITY, f64::min);
        assert!((map.distance(p) - exact).abs() < 1e-12, "{p:?}: {} against {exact}", map.distance(p));
    }
}

#[test]
fn polygons_close_and_huge_maps_are_coarsened() {
    let square = FloorMap::polygon(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
    assert_eq!(square, vec![[[0.0, 0.0], [1.0, 0.0]], [[1.0, 0.0], [1.0, 1.0]], [[1.0, 1.0], [0.0, 0.0]]]);
    assert_eq!(FloorMap::polygon(&[[0.0, 0.0], [1.0, 0.0]]), vec![[[0.0, 0.0], [1.0, 0.0]]]);
    assert!(FloorMap::polygon(&[[0.0, 0.0]]).is_empty());
    let huge = FloorMap::from_segments(vec![[[0.0, 0.0], [1000.0, 1000.0]]]);
    let cells = (1003.0 / huge.resolution_m()).ceil().powi(2);
    assert!(cells <= MAX_CELLS as f64 && huge.resolution_m() > 0.4, "{huge:?}");
    assert!((huge.distance([0.0, 1.0]) - 0.5f64.sqrt()).abs() < 1e-12);
}
