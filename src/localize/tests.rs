//! The floor map's distance field against brute force.

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::Distribution;

use super::*;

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
