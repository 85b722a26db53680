//! The IK database of thesis section 3.6: solutions are stored as they are found, and a new
//! query starts from a stored solution instead of from scratch. The thesis seeds from a
//! random stored solution; [`IkDatabase::nearest`] seeds from the solution whose target is
//! closest to the new one, which `examples/bench_ik.rs` measures against both.

use crate::geom::Iso3;
use rand::Rng;
use std::collections::HashMap;

/// Solutions indexed by the position of their target in a grid of cubic cells.
#[derive(Clone, Debug)]
pub struct IkDatabase {
    cell_m: f64,
    cells: HashMap<(i64, i64, i64), Vec<usize>>,
    entries: Vec<(Iso3, Vec<f64>)>,
}

impl IkDatabase {
    /// An empty database with grid cells of `cell_m` metres.
    pub fn new(cell_m: f64) -> Self {
        IkDatabase {
            cell_m: if cell_m.is_finite() && cell_m > 0.0 { cell_m } else { 0.1 },
            cells: HashMap::new(),
            entries: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn cell(&self, pose: &Iso3) -> (i64, i64, i64) {
        let t = pose.translation.vector / self.cell_m;
        (t.x.floor() as i64, t.y.floor() as i64, t.z.floor() as i64)
    }

    /// Stores the solution `q` of `target`.
    pub fn insert(&mut self, target: Iso3, q: Vec<f64>) {
        let cell = self.cell(&target);
        self.cells.entry(cell).or_default().push(self.entries.len());
        self.entries.push((target, q));
    }

    /// The stored solution whose target is closest to `target` (position distance plus
    /// 0.1 m per radian of rotation), looking in the target's cell and its neighbours.
    pub fn nearest(&self, target: &Iso3) -> Option<&[f64]> {
        let (cx, cy, cz) = self.cell(target);
        let mut best: Option<(f64, usize)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(ids) = self.cells.get(&(cx + dx, cy + dy, cz + dz)) else {
                        continue;
                    };
                    for &i in ids {
                        let (pose, _) = &self.entries[i];
                        let d = (pose.translation.vector - target.translation.vector).norm()
                            + 0.1 * pose.rotation.angle_to(&target.rotation);
                        if best.is_none_or(|(b, _)| d < b) {
                            best = Some((d, i));
                        }
                    }
                }
            }
        }
        best.map(|(_, i)| self.entries[i].1.as_slice())
    }

    /// A stored solution picked at random (the thesis's seeding).
    pub fn random(&self, rng: &mut impl Rng) -> Option<&[f64]> {
        (!self.entries.is_empty()).then(|| self.entries[rng.random_range(0..self.entries.len())].1.as_slice())
    }
}
