//! Perception for unknown objects: simulated depth cameras and p-SDF fusion (thesis section
//! 4.5), checked against closed forms and analytic shapes.

use rand::{Rng, SeedableRng, rngs::StdRng};
use skillasm::geom::shape::Shape;
use skillasm::geom::{Iso3, Pt3, Vec3};
use skillasm::perception::{DepthCamera, DepthNoise, Psdf, fuse, looking_at};
use skillasm::planning::RayCaster;

#[test]
fn fusing_two_gaussians_gives_their_normalized_product() {
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..1000 {
        let (m1, s1) = (rng.random_range(-1.0..1.0), rng.random_range(0.001..0.5));
        let (m2, s2) = (rng.random_range(-1.0..1.0), rng.random_range(0.001..0.5));
        let (mu, var) = fuse((m1, s1 * s1), m2, s2 * s2);
        // The product N(m1, s1^2) N(m2, s2^2) is proportional to N(mu, var) with:
        let want_var = 1.0 / (1.0 / (s1 * s1) + 1.0 / (s2 * s2));
        let want_mu = want_var * (m1 / (s1 * s1) + m2 / (s2 * s2));
        assert!((mu - want_mu).abs() < 1e-12 && (var - want_var).abs() < 1e-15, "{mu} {var}");
        // Order does not matter, and three fuse the same whichever way round.
        let (m3, s3) = (rng.random_range(-1.0..1.0), rng.random_range(0.001..0.5));
        let a = fuse(fuse((m1, s1 * s1), m2, s2 * s2), m3, s3 * s3);
        let b = fuse(fuse((m3, s3 * s3), m1, s1 * s1), m2, s2 * s2);
        assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-15);
        assert!(a.1 < s1 * s1 && a.1 < s2 * s2 && a.1 < s3 * s3, "fusion only shrinks the variance");
    }
    // No belief yet: the first measurement is taken as it is.
    assert_eq!(fuse((0.0, f64::INFINITY), 0.25, 0.01), (0.25, 0.01));
}

#[test]
fn a_camera_sees_a_wall_at_its_true_depth_and_its_noise_has_the_sensor_sigma() {
    let wall = Shape::Box { half_extents_m: Vec3::new(5.0, 5.0, 0.01) };
    // The wall's near face at z = 1 in front of a camera at the origin looking along +z.
    let scene = RayCaster::new(&[(Iso3::translation(0.0, 0.0, 1.01), &wall)]);
    let exact = DepthCamera::vga(DepthNoise::Constant { sigma_m: 0.0 }).render(&Iso3::identity(), &scene, 1);
    assert_eq!(exact.returns(), 640 * 480);
    assert!(exact.depth_m.iter().all(|d| (f64::from(*d) - 1.0).abs() < 1e-6), "depth is along the axis, not the ray");
    let noisy_camera = DepthCamera::vga(DepthNoise::Constant { sigma_m: 0.01 });
    let noisy = noisy_camera.render(&Iso3::identity(), &scene, 7);
    let n = noisy.depth_m.len() as f64;
    let mean = noisy.depth_m.iter().map(|d| f64::from(*d)).sum::<f64>() / n;
    let std = (noisy.depth_m.iter().map(|d| (f64::from(*d) - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!((mean - 1.0).abs() < 1e-3 && (std - 0.01).abs() < 5e-4, "mean {mean}, std {std}");
    assert_eq!(noisy, noisy_camera.render(&Iso3::identity(), &scene, 7), "same seed, same image");
    // Out of range: nothing.
    let far = RayCaster::new(&[(Iso3::translation(0.0, 0.0, 5.0), &wall)]);
    assert_eq!(DepthCamera::vga(DepthNoise::Constant { sigma_m: 0.0 }).render(&Iso3::identity(), &far, 1).returns(), 0);
    // Distance-dependent noise grows with the square of the depth.
    let q = DepthNoise::Quadratic { sigma_m: 0.002, at_m: 1.0 };
    assert!((q.sigma_at(2.0) - 0.008).abs() < 1e-12);
}

#[test]
fn a_noise_free_sphere_fused_from_views_around_it_gives_its_distance_and_normal() {
    let r = 0.05;
    let centre = Pt3::new(0.0, 0.0, 0.0);
    let sphere = Shape::Sphere { radius_m: r };
    let scene = RayCaster::new(&[(Iso3::translation(centre.x, centre.y, centre.z), &sphere)]);
    let cam = DepthCamera::vga(DepthNoise::Constant { sigma_m: 0.0 });
    let voxel = 0.002;
    let truncation = 0.006;
    let mut grid = Psdf::new(Pt3::new(-0.08, -0.08, -0.08), Pt3::new(0.08, 0.08, 0.08), voxel, truncation).unwrap();
    // Two rings of eight views, above and below, and one from either pole's side.
    let mut eyes: Vec<Pt3> = (0..16)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 8.0 + if k >= 8 { 0.4 } else { 0.0 };
            Pt3::new(0.45 * a.cos(), 0.45 * a.sin(), if k >= 8 { -0.25 } else { 0.25 })
        })
        .collect();
    eyes.push(Pt3::new(0.05, 0.0, 0.5));
    eyes.push(Pt3::new(-0.05, 0.0, -0.5));
    for (k, eye) in eyes.iter().enumerate() {
        let pose = looking_at(*eye, centre);
        let image = cam.render(&pose, &scene, k as u64);
        grid.integrate(&image, &cam, &pose);
    }
    assert!(grid.observed() > 100_000, "{} voxels observed", grid.observed());
    let mut rng = StdRng::seed_from_u64(5);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    let mut angles = Vec::new();
    for _ in 0..500 {
        let dir = loop {
            let v = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            if v.norm() > 0.2 && v.norm() < 1.0 {
                break v.normalize();
            }
        };
        // Near the surface the mean is the signed distance to the sphere. (The distance is
        // projective, eq. 4.12: measured along camera rays, so farther from the surface the
        // oblique views make it larger than the true distance; the surface stays where it is.)
        let offset = rng.random_range(-voxel..voxel);
        let p = centre + dir * (r + offset);
        let Some((mean, sigma)) = grid.sample(&p) else { panic!("unseen: dir {dir:?} offset {offset}") };
        worst.0 = worst.0.max((mean - offset).abs());
        assert!(sigma < 1e-3, "noise-free views leave almost no uncertainty: {sigma}");
        // Ray casting from outside toward the centre meets the surface at radius r.
        let from = centre + dir * (r + 0.03);
        let t = grid.raycast(&from, &-dir, 0.06).expect("a surface on the way in");
        worst.1 = worst.1.max((t - 0.03).abs());
        // The normal there points out along the radius.
        let hit = from - dir * t;
        let normal = grid.normal(&hit).expect("a normal at the surface");
        let a = normal.dot(&dir).clamp(-1.0, 1.0).acos().to_degrees();
        angles.push(a);
        worst.2 = worst.2.max(a);
    }
    angles.sort_by(f64::total_cmp);
    let (p50, p90) = (angles[angles.len() / 2], angles[angles.len() * 9 / 10]);
    let (distance, surface, angle) = worst;
    assert!(distance < 0.6 * voxel, "signed distance off by {distance} m");
    assert!(surface < 0.4 * voxel, "surface found {surface} m off");
    // Normals from a 2 mm grid of a 5 cm sphere seen from 18 views: a few degrees.
    assert!(p50 < 5.0 && p90 < 10.0 && angle < 25.0, "normals off by {p50} (median), {p90} (p90), {angle} deg (worst)");
}

#[test]
fn bad_grids_are_errors() {
    let (a, b) = (Pt3::origin(), Pt3::new(0.1, 0.1, 0.1));
    assert!(Psdf::new(a, b, 0.0, 0.01).is_err());
    assert!(Psdf::new(a, b, f64::NAN, 0.01).is_err());
    assert!(Psdf::new(a, b, 0.002, -1.0).is_err());
    assert!(Psdf::new(b, a, 0.002, 0.01).is_err());
    assert!(Psdf::new(a, Pt3::new(100.0, 100.0, 100.0), 0.001, 0.01).is_err(), "too many voxels");
    let grid = Psdf::new(a, b, 0.002, 0.01).unwrap();
    assert_eq!(grid.dims, [50, 50, 50]);
    assert_eq!(grid.sample(&Pt3::new(0.05, 0.05, 0.05)), None, "nothing observed yet");
    assert_eq!(grid.sample(&Pt3::new(f64::NAN, 0.0, 0.0)), None);
}

#[test]
fn an_unknown_block_on_a_table_is_segmented_boxed_and_grasped() {
    use skillasm::perception::{fit_plane, remove_plane_and_box};
    use skillasm::synthesis::{SearchOptions, synthesize};
    // A 4 x 6 x 8 cm block turned 20 degrees on a table top at z = 0.
    let block = Shape::Box { half_extents_m: Vec3::new(0.03, 0.02, 0.04) };
    let table = Shape::Box { half_extents_m: Vec3::new(0.5, 0.5, 0.02) };
    let turned = Iso3::from_parts(
        Vec3::new(0.0, 0.0, 0.04).into(),
        skillasm::geom::Rot3::from_axis_angle(&Vec3::z_axis(), 0.35),
    );
    let scene = RayCaster::new(&[(turned, &block), (Iso3::translation(0.0, 0.0, -0.02), &table)]);
    let cam = DepthCamera::vga(DepthNoise::Constant { sigma_m: 0.002 });
    let mut grid = Psdf::new(Pt3::new(-0.1, -0.1, -0.02), Pt3::new(0.1, 0.1, 0.14), 0.002, 0.008).unwrap();
    for k in 0..10 {
        let a = k as f64 * std::f64::consts::TAU / 10.0;
        let eye = Pt3::new(0.4 * a.cos(), 0.4 * a.sin(), if k % 2 == 0 { 0.35 } else { 0.2 });
        let pose = looking_at(eye, Pt3::new(0.0, 0.0, 0.04));
        grid.integrate(&cam.render(&pose, &scene, k as u64), &cam, &pose);
    }
    let points = grid.surface_points();
    let mut rng = StdRng::seed_from_u64(9);
    let table_fit =
        fit_plane(&points, 0.005, 256, &mut rng).expect("the table").oriented_toward(&Pt3::new(0.0, 0.0, 1.0));
    assert!(table_fit.plane.normal.z > 0.99 && table_fit.plane.offset.abs() < 0.003, "{:?}", table_fit.plane);
    let object = remove_plane_and_box(&points, &table_fit, 0.01).expect("something stands on the table");
    let mut sides = [object.half_extents.x, object.half_extents.y].map(|h| 2.0 * h);
    sides.sort_by(f64::total_cmp);
    assert!((sides[0] - 0.04).abs() < 0.006 && (sides[1] - 0.06).abs() < 0.006, "footprint {sides:?}");
    assert!((2.0 * object.half_extents.z - 0.08).abs() < 0.006, "height {}", 2.0 * object.half_extents.z);
    let synthesis = synthesize(&grid, &object, &SearchOptions::default()).expect("a grasp");
    let best = &synthesis.best;
    assert!(best.probability > 0.8, "P(S) = {} ({:?})", best.probability, synthesis.stages);
    assert!(
        synthesis.stages.windows(2).take(2).all(|w| w[1] >= w[0]),
        "the search never loses its best: {:?}",
        synthesis.stages
    );
    // The fingers close square across the block (either side fits the 10 cm opening), each
    // at the pre-touch offset.
    let closing = turned.inverse_transform_vector(&skillasm::synthesis::closing(best).into_inner());
    assert!(closing.x.abs().max(closing.y.abs()) > 0.99, "closing square to a face: {closing:?}");
    for c in &best.contacts {
        assert!((c.distance_m - SearchOptions::default().model.offset_m).abs() < 0.002, "{}", c.distance_m);
    }
    // On the true block (not the p-SDF), closing from there holds it without pushing it far.
    use skillasm::synthesis::oracle::{Fingers, Verdict, evaluate};
    let truth = RayCaster::new(&[(turned, &block)]);
    let e = evaluate(&truth, &best.world_from_tool, best.width_m, &Fingers::default());
    assert_eq!(e.verdict, Verdict::SuccessWithPrecision, "{e:?}");

    // P(S) times the arm's reach: over every approach, an arm that reaches only pinches from
    // the +x side (the approach pointing to -x or down) gets the best of those, every one asked
    // of the reach being one the search would have taken as its best so far.
    use skillasm::synthesis::{NoGrasp, synthesize_reaching};
    let any = SearchOptions { max_tilt_rad: std::f64::consts::FRAC_PI_2, ..SearchOptions::default() };
    let free = synthesize(&grid, &object, &any).expect("a grasp");
    let same = synthesize_reaching(&grid, &object, &any, &mut |_| true).expect("a grasp");
    assert_eq!(same, free, "a reach that takes everything changes nothing");
    let from_plus_x = |pre: &skillasm::synthesis::PreTouch| (pre.world_from_tool.rotation * Vec3::z()).x < 0.05;
    let mut asked = 0;
    let reached = synthesize_reaching(&grid, &object, &any, &mut |pre| {
        asked += 1;
        from_plus_x(pre)
    })
    .expect("a grasp from +x");
    assert!(from_plus_x(&reached.best), "{:?}", reached.best.world_from_tool);
    assert!(reached.best.probability <= free.best.probability + 1e-12);
    assert!(asked < 200, "the reach is asked of candidates for the best only, {asked} times");
    let none = synthesize_reaching(&grid, &object, &any, &mut |_| false);
    assert!(matches!(none, Err(NoGrasp::NoneReached { unreached, .. }) if unreached > 0), "{none:?}");
}

// --- The EKF circle tracker (thesis section 5.5.1) ---

mod circle_tracker {
    use super::*;
    use nalgebra::{Matrix3, Vector2, Vector3};
    use skillasm::perception::tracker::{ego_motion, measure, scan};
    use skillasm::perception::{Circle, CircleTracker, ProcessNoise, ScanPlane, SegmentRules, TofNoise, TrackerError};

    /// A strip of a hand camera along the horizon (the rows around the scan plane), its depth
    /// noise growing with the square of the distance: 2 mm at 1 m.
    fn hand_camera() -> DepthCamera {
        DepthCamera {
            fx: 300.0,
            fy: 300.0,
            cx: 160.0,
            cy: 20.0,
            width: 320,
            height: 40,
            range_m: (0.05, 2.0),
            noise: DepthNoise::Quadratic { sigma_m: 0.002, at_m: 1.0 },
        }
    }

    const PROCESS: ProcessNoise =
        ProcessNoise { position_sigma_m: 0.0005, position_sigma_per_m: 0.02, radius_sigma_m: 0.0002 };

    fn prior_covariance() -> Matrix3<f64> {
        Matrix3::from_diagonal(&Vector3::new(0.03f64.powi(2), 0.03f64.powi(2), 0.015f64.powi(2)))
    }

    #[test]
    fn a_hand_camera_approaching_a_cylinder_tracks_it_past_a_nearer_one() {
        let (r, centre) = (0.03, Pt3::new(0.7, 0.05, 0.1));
        let target = Shape::Cylinder { radius_m: r, half_height_m: 0.1 };
        let other = Shape::Cylinder { radius_m: 0.04, half_height_m: 0.1 };
        let table = Shape::Box { half_extents_m: Vec3::new(1.0, 1.0, 0.02) };
        let scene = RayCaster::new(&[
            (Iso3::translation(centre.x, centre.y, centre.z), &target),
            (Iso3::translation(0.35, -0.12, 0.1), &other),
            (Iso3::translation(0.6, 0.0, -0.02), &table),
        ]);
        let camera = hand_camera();
        let plane = ScanPlane::for_camera(&camera, 0.1, 0.004);
        let rules = SegmentRules::default();
        // From 0.7 m to 0.25 m before the target, level at the scan height, the nearer
        // cylinder in view on the right for the first half.
        let pose = |k: usize| {
            let s = k as f64 / 11.0;
            looking_at(Pt3::new(0.45 * s, 0.03 * s - 0.02, 0.1), Pt3::new(0.7, 0.0, 0.1))
        };
        let first = scan(&camera.render(&pose(0), &scene, 0), &camera, &pose(0), &plane).unwrap();
        let other_in_first = first.world_from_sensor.inverse() * Pt3::new(0.35, -0.12, 0.1);
        let other_tangent_m = (other_in_first.coords.xy().norm_squared() - 0.04f64.powi(2)).sqrt();
        let nearest = measure(&first, &rules, None).unwrap();
        assert!((nearest.d1_m - other_tangent_m).abs() < 0.02, "without a prediction the nearer one is taken");
        // The head camera's guess: 3 cm and 2 cm off, the radius 1.5 cm too large.
        let guess = first.world_from_sensor.inverse() * Pt3::new(0.73, 0.03, 0.1);
        let prior = Circle { x_m: guess.x, y_m: guess.y, r_m: 0.045 };
        let noise = TofNoise { range_sigma_m: 0.004, range_sigma_per_m2: 0.01, bearing_sigma_rad: plane.bin_rad };
        let mut tracker = CircleTracker::new(&prior, &prior_covariance(), PROCESS, noise).unwrap();
        let mut previous = first.world_from_sensor;
        let mut traces = Vec::new();
        for k in 0..12 {
            let now = scan(&camera.render(&pose(k), &scene, k as u64 + 1), &camera, &pose(k), &plane).unwrap();
            tracker.predict(&ego_motion(&previous, &now.world_from_sensor)).unwrap();
            previous = now.world_from_sensor;
            let z = tracker.track(&now, &rules).unwrap();
            for (d, theta) in [(z.d1_m, z.theta1_rad), (z.d2_m, z.theta2_rad)] {
                let p = now.world_from_sensor * Pt3::new(d * theta.cos(), d * theta.sin(), 0.0);
                let off_rim_m = ((p - centre).xy().norm() - r).abs();
                assert!(off_rim_m < 0.005, "step {k}: a tangent point {} mm off the target's rim", off_rim_m * 1e3);
            }
            traces.push(tracker.covariance().trace());
        }
        // The error along the line of sight is the tangent points' shortfall (see the module's
        // doc): at most sqrt(2 r d delta) at the farthest range seen; across it, small.
        let truth = previous.inverse() * centre;
        let got = tracker.circle();
        let sight = truth.coords.xy().normalize();
        let error = Vector2::new(got.x_m - truth.x, got.y_m - truth.y);
        let along_m = error.dot(&sight);
        let across_m = error.perp(&sight);
        let shortfall_m = (2.0 * r * nearest.d1_m.max(0.7) * plane.bin_rad).sqrt();
        assert!(
            along_m.abs() < shortfall_m,
            "{} mm along the line of sight (bound {} mm)",
            along_m * 1e3,
            shortfall_m * 1e3
        );
        assert!(across_m.abs() < 0.002, "{} mm across the line of sight", across_m * 1e3);
        assert!((got.r_m - r).abs() < 0.002, "radius {} mm off", (got.r_m - r) * 1e3);
        assert!(traces[11] < 0.25 * traces[0], "the estimate tightens as the hand closes in: {traces:?}");
    }

    #[test]
    fn an_object_out_of_view_leaves_the_estimate_as_it_was() {
        let cylinder = Shape::Cylinder { radius_m: 0.03, half_height_m: 0.1 };
        let scene = RayCaster::new(&[(Iso3::translation(0.6, 0.0, 0.1), &cylinder)]);
        let camera = hand_camera();
        let plane = ScanPlane::for_camera(&camera, 0.1, 0.004);
        let seeing = looking_at(Pt3::new(0.0, 0.0, 0.1), Pt3::new(1.0, 0.0, 0.1));
        let seen = scan(&camera.render(&seeing, &scene, 3), &camera, &seeing, &plane).unwrap();
        let prior = Circle { x_m: 0.6, y_m: 0.0, r_m: 0.03 };
        let noise = TofNoise { range_sigma_m: 0.004, range_sigma_per_m2: 0.01, bearing_sigma_rad: plane.bin_rad };
        let mut tracker = CircleTracker::new(&prior, &prior_covariance(), PROCESS, noise).unwrap();
        tracker.track(&seen, &SegmentRules::default()).unwrap();
        // The hand turns away: nothing in the plane.
        let away = looking_at(Pt3::new(0.0, 0.0, 0.1), Pt3::new(0.0, 1.0, 0.1));
        let empty = scan(&camera.render(&away, &scene, 4), &camera, &away, &plane).unwrap();
        tracker.predict(&ego_motion(&seen.world_from_sensor, &empty.world_from_sensor)).unwrap();
        let before = tracker.clone();
        assert_eq!(tracker.track(&empty, &SegmentRules::default()), Err(TrackerError::NoSegment));
        assert_eq!(tracker, before);
        // Turned 90 degrees left, the object lies to the right: -y in the new frame.
        let c = tracker.circle();
        assert!((c.x_m).abs() < 0.01 && (c.y_m + 0.6).abs() < 0.01, "{c:?}");
    }
}
