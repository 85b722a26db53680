//! RRT-Connect (Kuffner and LaValle): two trees grown from the start and the goal toward
//! random samples and toward each other, every edge checked at the validator's resolution,
//! then the path shortcut. The planner the thesis uses for its integrated motion planning
//! (section 3.8) and the one of its comparison (tables 3.1 and 3.2).

use super::space::Validator;
use rand::{Rng, SeedableRng, rngs::StdRng};
use std::time::{Duration, Instant};

/// A joint-space path: waypoints of the whole-body chain, joined by straight edges.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub waypoints: Vec<Vec<f64>>,
}

/// Planner settings.
#[derive(Clone, Copy, Debug)]
pub struct RrtOptions {
    /// Longest edge a tree grows in one extension, in the space's metric.
    pub step: f64,
    /// How long the search may take, and how many configurations its two trees may hold:
    /// it ends at whichever comes first. Only the count is deterministic (the same query
    /// explores the same configurations on any machine under any load), so a caller that
    /// must give the same answer every time bounds the count and leaves the time generous.
    pub budget: Duration,
    pub nodes: usize,
    pub seed: u64,
    /// Where the base may go: [x_min, y_min, x_max, y_max]. `None`: a box around the start
    /// and the goal, a metre wider on each side.
    pub base_bounds: Option<[f64; 4]>,
    /// Shortcut attempts after a path is found (they may run past the budget, which bounds
    /// the search).
    pub shortcuts: usize,
}

impl Default for RrtOptions {
    fn default() -> Self {
        RrtOptions {
            step: 0.3,
            budget: Duration::from_secs(1),
            nodes: usize::MAX,
            seed: 1,
            base_bounds: None,
            shortcuts: 100,
        }
    }
}

/// How a search ended without a path.
#[derive(Clone, Debug, PartialEq)]
pub struct Exhausted {
    pub nodes: usize,
    pub elapsed: Duration,
}

struct Tree {
    nodes: Vec<Vec<f64>>,
    parents: Vec<usize>,
}

impl Tree {
    fn new(root: Vec<f64>) -> Tree {
        Tree { nodes: vec![root], parents: vec![usize::MAX] }
    }

    fn branch(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = Vec::new();
        while i != usize::MAX {
            out.push(self.nodes[i].clone());
            i = self.parents[i];
        }
        out
    }
}

enum Extend {
    Trapped,
    Advanced(usize),
    Reached(usize),
}

/// Searches a path from `start` to `goal` (both already checked free); coordinates outside
/// the validator's group stay at the start's values.
pub fn rrt_connect(v: &mut Validator, start: &[f64], goal: &[f64], options: &RrtOptions) -> Result<Path, Exhausted> {
    let began = Instant::now();
    let deadline = began + options.budget;
    let mut rng = StdRng::seed_from_u64(options.seed);
    let bounds = options.base_bounds.unwrap_or([
        start[0].min(goal[0]) - 1.0,
        start[1].min(goal[1]) - 1.0,
        start[0].max(goal[0]) + 1.0,
        start[1].max(goal[1]) + 1.0,
    ]);
    if v.edge_free(start, goal) {
        return Ok(Path { waypoints: vec![start.to_vec(), goal.to_vec()] });
    }
    let mut a = Tree::new(start.to_vec());
    let mut b = Tree::new(goal.to_vec());
    let mut a_is_start = true;
    let mut sample = start.to_vec();
    let within = |a: &Tree, b: &Tree| a.nodes.len() + b.nodes.len() < options.nodes && Instant::now() < deadline;
    while within(&a, &b) {
        random_config(v, start, &bounds, &mut rng, &mut sample);
        if let Extend::Advanced(new) | Extend::Reached(new) = extend(v, &mut a, &sample, options.step) {
            let target = a.nodes[new].clone();
            let mut reached = None;
            loop {
                match extend(v, &mut b, &target, options.step) {
                    Extend::Advanced(_) if within(&a, &b) => continue,
                    Extend::Reached(n) => reached = Some(n),
                    _ => {}
                }
                break;
            }
            if let Some(joint) = reached {
                let (start_tree, start_node, goal_tree, goal_node) =
                    if a_is_start { (&a, new, &b, joint) } else { (&b, joint, &a, new) };
                let mut waypoints = start_tree.branch(start_node);
                waypoints.reverse();
                let mut tail = goal_tree.branch(goal_node);
                tail.remove(0);
                waypoints.extend(tail);
                *waypoints.last_mut().expect("goal") = goal.to_vec();
                waypoints[0] = start.to_vec();
                let mut path = Path { waypoints };
                shortcut(v, &mut path, options.shortcuts, &mut rng);
                return Ok(path);
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    Err(Exhausted { nodes: a.nodes.len() + b.nodes.len(), elapsed: began.elapsed() })
}

fn random_config(v: &Validator, start: &[f64], bounds: &[f64; 4], rng: &mut impl Rng, out: &mut [f64]) {
    out.copy_from_slice(start);
    let chain = v.space.chain;
    for &i in v.space.group.coordinates() {
        out[i] = match i {
            0 => rng.random_range(bounds[0]..=bounds[2]),
            1 => rng.random_range(bounds[1]..=bounds[3]),
            _ => {
                let l = chain.limits(i);
                if l.lower.is_finite() && l.upper.is_finite() {
                    rng.random_range(l.lower..=l.upper)
                } else {
                    rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
                }
            }
        };
    }
}

fn extend(v: &mut Validator, tree: &mut Tree, target: &[f64], step: f64) -> Extend {
    let (near, squared) = tree
        .nodes
        .iter()
        .enumerate()
        .map(|(i, q)| (i, v.space.squared_distance(q, target)))
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .expect("trees are never empty");
    let distance = squared.sqrt();
    let reaches = distance <= step;
    let from = tree.nodes[near].clone();
    let mut new = target.to_vec();
    if !reaches {
        v.space.interpolate(&from, target, step / distance, &mut new);
    }
    if !v.edge_free(&from, &new) {
        return Extend::Trapped;
    }
    tree.nodes.push(new);
    tree.parents.push(near);
    let id = tree.nodes.len() - 1;
    if reaches { Extend::Reached(id) } else { Extend::Advanced(id) }
}

/// Shortens a path with partial shortcuts (Geraerts and Overmars, "Creating high-quality
/// paths for motion planning", 2007). Each attempt takes two points anywhere on the path (not
/// only waypoints, so that the detours RRT leaves inside long edges are cut too) and a set of
/// coordinates: all of the group's, the base's, the arm's, or a single one. Between the two
/// points those coordinates move straight, spread over the section in proportion to the
/// distance the others travel there, while the others keep their course; with all of them
/// the section becomes one edge. The change stays when the section is free and shorter. In a
/// whole-body path this can straighten the arm's wandering along a base detour round an
/// obstacle where every full shortcut would cut the detour and hit it. Then every waypoint its
/// neighbours can do without is dropped.
///
/// The work is bounded by `attempts` and the path's length, not by the clock: a path found
/// in time is shortened the same way however busy the machine is, so the same seed gives
/// the same trajectory (before, shortcutting stopped at the search's deadline, and a loaded
/// machine got longer paths from the same seed).
pub fn shortcut(v: &mut Validator, path: &mut Path, attempts: usize, rng: &mut impl Rng) {
    let n = path.waypoints.first().map_or(0, Vec::len);
    let group = v.space.group.coordinates().to_vec();
    let subsets = coordinate_subsets(&group);
    let (mut a, mut b, mut delta) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for _ in 0..attempts {
        let edges = path.waypoints.len().saturating_sub(1);
        if edges < 2 {
            break;
        }
        // Two points on different edges i < j, at fractions s and t along them.
        let i = rng.random_range(0..edges - 1);
        let j = rng.random_range(i + 1..edges);
        let (s, t) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
        v.space.interpolate(&path.waypoints[i], &path.waypoints[i + 1], s, &mut a);
        v.space.interpolate(&path.waypoints[j], &path.waypoints[j + 1], t, &mut b);
        let moved = match rng.random_range(0..subsets.len() + 1) {
            k if k < subsets.len() => &subsets[k],
            _ => &vec![group[rng.random_range(0..group.len())]],
        };
        let mut old = vec![a.clone()];
        old.extend(path.waypoints[i + 1..=j].iter().cloned());
        old.push(b.clone());
        let before = length(v, &old);
        let mut section = if moved.len() < group.len() { old } else { vec![a.clone(), b.clone()] };
        if section.len() > 2 {
            // The others' progress along the section decides how far the moved ones have come.
            let others: Vec<usize> = group.iter().copied().filter(|c| !moved.contains(c)).collect();
            let mut progress = vec![0.0];
            for w in section.windows(2) {
                progress.push(progress.last().copied().unwrap_or(0.0) + v.space.distance_over(&w[0], &w[1], &others));
            }
            let total = progress.last().copied().unwrap_or(0.0);
            v.space.difference(&a, &b, &mut delta);
            let last = section.len() - 1;
            for (k, q) in section.iter_mut().enumerate().take(last).skip(1) {
                let lambda = if total > 1e-12 { progress[k] / total } else { k as f64 / last as f64 };
                for &c in moved {
                    q[c] = a[c] + lambda * delta[c];
                }
                v.space.wrap(q);
            }
        }
        if length(v, &section) < before - 1e-9 && section.windows(2).all(|w| v.edge_free(&w[0], &w[1])) {
            // waypoints 0..=i, the new section, j+1..
            path.waypoints.splice(i + 1..=j, section);
        }
    }
    let mut k = 1;
    while k + 1 < path.waypoints.len() {
        let (a, b) = (path.waypoints[k - 1].clone(), path.waypoints[k + 1].clone());
        if v.edge_free(&a, &b) {
            path.waypoints.remove(k);
        } else {
            k += 1;
        }
    }
}

/// The sets of coordinates a partial shortcut may move together: the whole group, and its
/// base and arm parts where the group has both.
fn coordinate_subsets(group: &[usize]) -> Vec<Vec<usize>> {
    let (base, arm): (Vec<usize>, Vec<usize>) = group.iter().partition(|&&c| c < 3);
    let mut subsets = vec![group.to_vec()];
    if !base.is_empty() && !arm.is_empty() {
        subsets.push(base);
        subsets.push(arm);
    }
    subsets
}

/// The length of a path through `waypoints` in the space's metric.
fn length(v: &Validator, waypoints: &[Vec<f64>]) -> f64 {
    waypoints.windows(2).map(|w| v.space.distance(&w[0], &w[1])).sum()
}
