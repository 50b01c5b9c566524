//! Mode tracking across time or a sweep by the modal assurance criterion (MAC).
//!
//! At the first analysis, modes are numbered: elastic modes 1…n by increasing natural frequency,
//! then the rigid-body modes n+1, n+2. Afterwards each numbered mode is matched to one new mode
//! by maximising the total MAC between the previous and the new shapes (an optimal assignment,
//! Hungarian algorithm), so a mode keeps its number through frequency crossings and veering and
//! through a complex pair turning into two real roots (whose shape is continuous there). The MAC
//! of the match is reported as its quality. The full model and M⁻¹K are tracked separately; the
//! diagonal metric belongs to basis function j by definition.

use crate::modal::{C64, FrozenModes, ModeKind, mac_from};
use nalgebra::DVector;
use serde::Serialize;

/// One tracked mode at one tracking instant: the three frequencies of docs/model.md §4.
#[derive(Clone, Debug, Serialize)]
pub struct TrackedMode {
    /// Mode number (1 = lowest elastic mode at the start), kept through crossings.
    pub mode: usize,
    /// Rigid or elastic.
    pub kind: ModeKind,
    /// Paper's metric √(Kⱼⱼ/Mⱼⱼ)/2π of basis function j (Hz); NaN-free, 0 where Kⱼⱼ ≤ 0.
    pub diagonal_hz: f64,
    /// From the eigenvalue of M⁻¹K matched to this mode (Hz).
    pub undamped_hz: f64,
    /// ω/2π of the full model (Hz).
    pub frequency_hz: f64,
    /// σ of the full model (1/s).
    pub growth_rate_1_s: f64,
    /// ζ = −σ/|λ|.
    pub damping_ratio: f64,
    /// MAC with this mode's previous shape (1 = identical, 1 at the first instant).
    pub match_quality: f64,
    /// q-part of the eigenvector (unit norm).
    #[serde(skip)]
    pub shape: DVector<C64>,
}

/// Tracks the modes of one sequence of frozen-time analyses.
#[derive(Clone, Debug, Default)]
pub struct ModeTracker {
    /// The full model's modes and M⁻¹K's, tracked separately.
    full: ShapeTrack,
    undamped: ShapeTrack,
    kinds: Vec<ModeKind>,
    assignment: Assignment,
}

/// One eigenproblem's modes by number: the last instant's shapes (empty before the first
/// instant) and the matches that led to them, the buffers reused from instant to instant.
#[derive(Clone, Debug, Default)]
struct ShapeTrack {
    shapes: Vec<DVector<C64>>,
    /// For each mode number, the index of its new mode and the MAC of the match.
    matches: Vec<(usize, f64)>,
}

impl ShapeTrack {
    /// The first instant: mode numbers in `order`, each matched to itself.
    fn start<'a>(&mut self, order: Vec<usize>, shape: impl Fn(usize) -> &'a DVector<C64>) {
        self.matches = order.into_iter().map(|i| (i, 1.0)).collect();
        self.shapes = self
            .matches
            .iter()
            .map(|&(i, _)| shape(i).clone())
            .collect();
    }

    /// The next instant's `count` shapes matched to the numbered ones, which they replace.
    fn follow<'a>(
        &mut self,
        assignment: &mut Assignment,
        count: usize,
        shape: impl Fn(usize) -> &'a DVector<C64>,
    ) {
        assignment.assign(&self.shapes, (0..count).map(&shape), &mut self.matches);
        for (numbered, &(i, _)) in self.shapes.iter_mut().zip(&self.matches) {
            numbered.copy_from(shape(i));
        }
    }
}

/// Index order that numbers modes: elastic first (as given, already by frequency), then rigid.
fn initial_order(kinds: &[ModeKind]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..kinds.len())
        .filter(|&i| kinds[i] == ModeKind::Elastic)
        .collect();
    order.extend((0..kinds.len()).filter(|&i| kinds[i] == ModeKind::Rigid));
    order
}

/// The buffers of one MAC assignment, reused (the tracker runs once per tracking instant).
#[derive(Clone, Debug, Default)]
struct Assignment {
    /// The previous and the new shapes as the columns of P and S (column-major).
    previous: Vec<C64>,
    new: Vec<C64>,
    /// PᴴS, column-major.
    dots: Vec<C64>,
    previous_norms: Vec<f64>,
    new_norms: Vec<f64>,
    /// MAC(pᵢ, sⱼ) and 1 − MAC, row-major.
    score: Vec<f64>,
    cost: Vec<f64>,
    hungarian: Hungarian,
}

impl Assignment {
    /// For each previous shape (by number), the index of its new shape and the MAC of the
    /// match, into `matches`.
    fn assign<'a>(
        &mut self,
        previous: &[DVector<C64>],
        new: impl ExactSizeIterator<Item = &'a DVector<C64>> + Clone,
        matches: &mut Vec<(usize, f64)>,
    ) {
        let n = previous.len();
        self.mac_matrix(previous, new);
        self.cost.clear();
        self.cost.extend(self.score.iter().map(|s| 1.0 - s));
        let columns = self.hungarian.solve(&self.cost, n);
        matches.clear();
        matches.extend((0..n).map(|i| (columns[i], self.score[i * n + columns[i]])));
    }

    /// MAC of every pair, |pᵢᴴsⱼ|²/(‖pᵢ‖²‖sⱼ‖²), into `score`: the dot products as one
    /// complex product PᴴS (faer's kernel) and each shape's norm once.
    fn mac_matrix<'a>(
        &mut self,
        previous: &[DVector<C64>],
        new: impl ExactSizeIterator<Item = &'a DVector<C64>> + Clone,
    ) {
        let rows = previous.first().map_or(0, |s| s.len());
        let (count, new_count) = (previous.len(), new.len());
        let fill = |buffer: &mut Vec<C64>,
                    norms: &mut Vec<f64>,
                    shapes: &mut dyn Iterator<Item = &DVector<C64>>| {
            buffer.clear();
            norms.clear();
            for s in shapes {
                buffer.extend(s.iter().copied());
                norms.push(s.iter().map(|z| z.norm_sqr()).sum());
            }
        };
        fill(
            &mut self.previous,
            &mut self.previous_norms,
            &mut previous.iter(),
        );
        fill(&mut self.new, &mut self.new_norms, &mut new.clone());
        self.dots.clear();
        self.dots.resize(count * new_count, C64::new(0.0, 0.0));
        faer::linalg::matmul::matmul(
            faer::MatMut::from_column_major_slice_mut(&mut self.dots, count, new_count),
            faer::Accum::Replace,
            faer::MatRef::from_column_major_slice(&self.previous, rows, count).adjoint(),
            faer::MatRef::from_column_major_slice(&self.new, rows, new_count),
            C64::new(1.0, 0.0),
            faer::Par::Seq,
        );
        self.score.clear();
        for i in 0..count {
            for j in 0..new_count {
                let dot = self.dots[j * count + i];
                self.score
                    .push(mac_from(dot, self.previous_norms[i] * self.new_norms[j]));
            }
        }
    }
}

impl ModeTracker {
    /// A tracker with no history.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number, match and report the modes of `frozen`.
    pub fn track(&mut self, frozen: &FrozenModes, rigid_count: usize) -> Vec<TrackedMode> {
        let full_shape = |i: usize| &frozen.full[i].shape;
        let undamped_shape = |i: usize| &frozen.undamped[i].shape;
        if self.full.shapes.is_empty() {
            let kinds: Vec<ModeKind> = frozen.full.iter().map(|m| m.kind).collect();
            let order = initial_order(&kinds);
            self.kinds = order.iter().map(|&i| kinds[i]).collect();
            self.full.start(order, full_shape);
            let undamped_kinds: Vec<ModeKind> = frozen.undamped.iter().map(|m| m.kind).collect();
            self.undamped
                .start(initial_order(&undamped_kinds), undamped_shape);
        } else {
            let assignment = &mut self.assignment;
            self.full.follow(assignment, frozen.full.len(), full_shape);
            self.undamped
                .follow(assignment, frozen.undamped.len(), undamped_shape);
        }
        let elastic_count = self
            .kinds
            .iter()
            .filter(|&&k| k == ModeKind::Elastic)
            .count();
        self.full
            .matches
            .iter()
            .zip(&self.undamped.matches)
            .enumerate()
            .map(|(number, (&(fi, quality), &(ui, _)))| {
                let kind = self.kinds[number];
                // Elastic mode j ↔ elastic basis function j; rigid modes ↔ rigid functions.
                let basis_index = match kind {
                    ModeKind::Elastic => rigid_count + number,
                    ModeKind::Rigid => number - elastic_count,
                };
                let m = &frozen.full[fi];
                TrackedMode {
                    mode: number + 1,
                    kind,
                    diagonal_hz: frozen.diagonal_hz.get(basis_index).copied().unwrap_or(0.0),
                    undamped_hz: frozen.undamped[ui].frequency_hz,
                    frequency_hz: m.frequency_hz,
                    growth_rate_1_s: m.growth_rate_1_s,
                    damping_ratio: m.damping_ratio,
                    match_quality: quality,
                    shape: m.shape.clone(),
                }
            })
            .collect()
    }
}

/// Minimum-cost perfect assignment (Hungarian algorithm with potentials, O(n³); Kuhn 1955,
/// Munkres 1957), with its buffers.
#[derive(Clone, Debug, Default)]
pub struct Hungarian {
    u: Vec<f64>,
    v: Vec<f64>,
    row_of: Vec<usize>,
    way: Vec<usize>,
    minv: Vec<f64>,
    used: Vec<bool>,
    column_of: Vec<usize>,
}

impl Hungarian {
    /// The column of each row in a minimum-cost assignment of the n×n `cost` (row-major).
    pub fn solve(&mut self, cost: &[f64], n: usize) -> &[usize] {
        assert_eq!(cost.len(), n * n, "hungarian: an n×n cost");
        let inf = f64::INFINITY;
        // 1-based arrays as in the classical formulation; column 0 is a sentinel.
        let reset = |x: &mut Vec<f64>| {
            x.clear();
            x.resize(n + 1, 0.0);
        };
        reset(&mut self.u);
        reset(&mut self.v);
        reset(&mut self.minv);
        let (u, v, minv) = (&mut self.u, &mut self.v, &mut self.minv);
        let (row_of, way, used) = (&mut self.row_of, &mut self.way, &mut self.used);
        row_of.clear();
        row_of.resize(n + 1, 0);
        way.clear();
        way.resize(n + 1, 0);
        used.clear();
        used.resize(n + 1, false);
        for i in 1..=n {
            row_of[0] = i;
            let mut j0 = 0;
            minv.fill(inf);
            used.fill(false);
            loop {
                used[j0] = true;
                let i0 = row_of[j0];
                let mut delta = inf;
                let mut j1 = 0;
                for j in 1..=n {
                    if !used[j] {
                        let cur = cost[(i0 - 1) * n + j - 1] - u[i0] - v[j];
                        if cur < minv[j] {
                            minv[j] = cur;
                            way[j] = j0;
                        }
                        if minv[j] < delta {
                            delta = minv[j];
                            j1 = j;
                        }
                    }
                }
                for j in 0..=n {
                    if used[j] {
                        u[row_of[j]] += delta;
                        v[j] -= delta;
                    } else {
                        minv[j] -= delta;
                    }
                }
                j0 = j1;
                if row_of[j0] == 0 {
                    break;
                }
            }
            loop {
                let j1 = way[j0];
                row_of[j0] = row_of[j1];
                j0 = j1;
                if j0 == 0 {
                    break;
                }
            }
        }
        self.column_of.clear();
        self.column_of.resize(n, 0);
        for (j, &row) in row_of.iter().enumerate().skip(1) {
            if row > 0 {
                self.column_of[row - 1] = j - 1;
            }
        }
        &self.column_of
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hungarian_finds_the_optimum() {
        // Brute force over all 4! permutations as the reference.
        let cost = [
            4.0, 1.0, 3.0, 2.0, //
            2.0, 0.0, 5.0, 3.0, //
            3.0, 2.0, 2.0, 1.0, //
            1.0, 4.0, 4.0, 0.5,
        ];
        let mut hungarian = Hungarian::default();
        let got = hungarian.solve(&cost, 4).to_vec();
        let total = |p: &[usize]| {
            p.iter()
                .enumerate()
                .map(|(i, &j)| cost[4 * i + j])
                .sum::<f64>()
        };
        let mut best = f64::INFINITY;
        let mut perm = [0, 1, 2, 3];
        permute(&mut perm, 0, &mut |p| best = best.min(total(p)));
        assert!((total(&got) - best).abs() < 1e-12);
        // The buffers reused for a second, smaller problem.
        assert_eq!(hungarian.solve(&[1.0, 0.0, 0.0, 1.0], 2), &[1, 0]);
    }

    fn permute(p: &mut [usize; 4], k: usize, f: &mut impl FnMut(&[usize])) {
        if k == p.len() {
            f(p);
            return;
        }
        for i in k..p.len() {
            p.swap(k, i);
            permute(p, k + 1, f);
            p.swap(k, i);
        }
    }
}
