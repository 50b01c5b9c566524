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
    full: Option<Vec<DVector<C64>>>,
    undamped: Option<Vec<DVector<C64>>>,
    kinds: Vec<ModeKind>,
}

/// Index order that numbers modes: elastic first (as given, already by frequency), then rigid.
fn initial_order(kinds: &[ModeKind]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..kinds.len())
        .filter(|&i| kinds[i] == ModeKind::Elastic)
        .collect();
    order.extend((0..kinds.len()).filter(|&i| kinds[i] == ModeKind::Rigid));
    order
}

/// For each previous shape (by number), the index of its new mode, and the MAC of the match.
fn assign(previous: &[DVector<C64>], new: &[DVector<C64>]) -> Vec<(usize, f64)> {
    let n = previous.len();
    let score = mac_matrix(previous, new);
    let cost: Vec<Vec<f64>> = score
        .iter()
        .map(|row| row.iter().map(|s| 1.0 - s).collect())
        .collect();
    let columns = hungarian(&cost);
    (0..n).map(|i| (columns[i], score[i][columns[i]])).collect()
}

/// MAC of every pair, |pᵢᴴsⱼ|²/(‖pᵢ‖²‖sⱼ‖²), the dot products as one complex product PᴴS
/// (faer's kernel) and each shape's norm once.
fn mac_matrix(previous: &[DVector<C64>], new: &[DVector<C64>]) -> Vec<Vec<f64>> {
    let columns = |shapes: &[DVector<C64>]| {
        let rows = shapes.first().map_or(0, |s| s.len());
        faer::Mat::<C64>::from_fn(rows, shapes.len(), |i, j| shapes[j][i])
    };
    let (p, s) = (columns(previous), columns(new));
    let mut dots = faer::Mat::<C64>::zeros(previous.len(), new.len());
    faer::linalg::matmul::matmul(
        dots.as_mut(),
        faer::Accum::Replace,
        p.as_ref().adjoint(),
        s.as_ref(),
        C64::new(1.0, 0.0),
        faer::Par::Seq,
    );
    let squared = |shapes: &[DVector<C64>]| -> Vec<f64> {
        shapes
            .iter()
            .map(|s| s.iter().map(|z| z.norm_sqr()).sum())
            .collect()
    };
    let (previous_norms, new_norms) = (squared(previous), squared(new));
    (0..previous.len())
        .map(|i| {
            (0..new.len())
                .map(|j| mac_from(dots[(i, j)], previous_norms[i] * new_norms[j]))
                .collect()
        })
        .collect()
}

impl ModeTracker {
    /// A tracker with no history.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number, match and report the modes of `frozen`.
    pub fn track(&mut self, frozen: &FrozenModes, rigid_count: usize) -> Vec<TrackedMode> {
        let full_shapes: Vec<DVector<C64>> = frozen.full.iter().map(|m| m.shape.clone()).collect();
        let undamped_shapes: Vec<DVector<C64>> =
            frozen.undamped.iter().map(|m| m.shape.clone()).collect();
        let (full_match, undamped_match) = match (&self.full, &self.undamped) {
            (Some(full), Some(undamped)) => (
                assign(full, &full_shapes),
                assign(undamped, &undamped_shapes),
            ),
            _ => {
                let kinds: Vec<ModeKind> = frozen.full.iter().map(|m| m.kind).collect();
                self.kinds = initial_order(&kinds).iter().map(|&i| kinds[i]).collect();
                let full = initial_order(&kinds)
                    .into_iter()
                    .map(|i| (i, 1.0))
                    .collect();
                let undamped_kinds: Vec<ModeKind> =
                    frozen.undamped.iter().map(|m| m.kind).collect();
                let undamped = initial_order(&undamped_kinds)
                    .into_iter()
                    .map(|i| (i, 1.0))
                    .collect();
                (full, undamped)
            }
        };
        self.full = Some(
            full_match
                .iter()
                .map(|&(i, _)| full_shapes[i].clone())
                .collect(),
        );
        self.undamped = Some(
            undamped_match
                .iter()
                .map(|&(i, _)| undamped_shapes[i].clone())
                .collect(),
        );
        let elastic_count = self
            .kinds
            .iter()
            .filter(|&&k| k == ModeKind::Elastic)
            .count();
        full_match
            .iter()
            .zip(&undamped_match)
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

/// Minimum-cost perfect assignment of a square cost matrix (Hungarian algorithm with
/// potentials, O(n³); Kuhn 1955, Munkres 1957). Returns the column of each row.
pub fn hungarian(cost: &[Vec<f64>]) -> Vec<usize> {
    let n = cost.len();
    let inf = f64::INFINITY;
    // 1-based arrays as in the classical formulation; column 0 is a sentinel.
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; n + 1];
    let mut row_of = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    let (mut minv, mut used) = (vec![inf; n + 1], vec![false; n + 1]);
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
                    let cur = cost[i0 - 1][j - 1] - u[i0] - v[j];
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
    let mut column_of = vec![0; n];
    for j in 1..=n {
        if row_of[j] > 0 {
            column_of[row_of[j] - 1] = j - 1;
        }
    }
    column_of
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hungarian_finds_the_optimum() {
        // Brute force over all 4! permutations as the reference.
        let cost = vec![
            vec![4.0, 1.0, 3.0, 2.0],
            vec![2.0, 0.0, 5.0, 3.0],
            vec![3.0, 2.0, 2.0, 1.0],
            vec![1.0, 4.0, 4.0, 0.5],
        ];
        let got = hungarian(&cost);
        let total = |p: &[usize]| p.iter().enumerate().map(|(i, &j)| cost[i][j]).sum::<f64>();
        let mut best = f64::INFINITY;
        let mut perm = [0, 1, 2, 3];
        permute(&mut perm, 0, &mut |p| best = best.min(total(p)));
        assert!((total(&got) - best).abs() < 1e-12);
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
