//! Frozen-time modal analysis (docs/model.md §4): three "frequencies", always named.
//!
//! 1. **diagonal**: fⱼ = √(Kⱼⱼ/Mⱼⱼ)/2π per basis function, 0 where Kⱼⱼ ≤ 0 (the paper's metric);
//! 2. **undamped**: eigenvalues μ of M⁻¹K, f = Re√μ/2π (μ ≤ 0 real: divergence);
//! 3. **full**: eigenvalues λ = σ ± iω of A = [[0, I], [−M⁻¹K, −M⁻¹C]]: f = ω/2π, growth rate σ,
//!    damping ratio ζ = −σ/|λ|. A real λ > 0 is divergence, complex λ with σ > 0 flutter.
//!
//! Each full mode is one complex-conjugate pair (the ω > 0 member is kept) or two real roots
//! (paired by the similarity of their shapes: a pair that has split at a divergence).
//! Rigid-body modes (basis `with_rigid_modes`) are the `rigid_count` modes with the largest
//! kinetic-energy share in the rigid coordinates; they never count as growth or divergence.

use crate::assembly::{SystemMatrices, state_matrix_into};
use crate::eigenbasis::Eigenbasis;
use crate::error::{NumericalKind, StructureError};
use nalgebra::{Complex, DMatrix, DVector};

pub use crate::eigen::eigen_general;

/// Complex number type used for eigenvalues and shapes.
pub type C64 = Complex<f64>;

/// Whether a mode is elastic or a rigid-body mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeKind {
    /// Bending mode.
    Elastic,
    /// Rigid-body translation or pitch (basis `with_rigid_modes` only).
    Rigid,
}

/// One eigenpair of M⁻¹K.
#[derive(Clone, Debug)]
pub struct UndampedMode {
    /// μ = ω² (1/s²); complex when K is non-symmetric enough.
    pub eigenvalue: C64,
    /// Re√μ/2π (Hz); 0 for μ ≤ 0.
    pub frequency_hz: f64,
    /// Eigenvector (unit norm).
    pub shape: DVector<C64>,
    /// Rigid or elastic.
    pub kind: ModeKind,
}

impl UndampedMode {
    /// A real eigenvalue ≤ 0: static divergence of the undamped model.
    pub fn is_divergent(&self) -> bool {
        self.kind == ModeKind::Elastic
            && self.eigenvalue.re <= 0.0
            && self.eigenvalue.im.abs() <= 1e-9 * self.eigenvalue.norm().max(1.0)
    }
}

/// One mode of the full state-space model.
#[derive(Clone, Debug)]
pub struct StateMode {
    /// The dominant root: σ + iω with ω ≥ 0, or the larger real root of a real pair.
    pub eigenvalue: C64,
    /// The other real root of a real pair (None for a complex pair).
    pub partner_root: Option<f64>,
    /// ω/2π (Hz); 0 for a real pair.
    pub frequency_hz: f64,
    /// σ (1/s); the larger root of a real pair.
    pub growth_rate_1_s: f64,
    /// ζ = −σ/|λ| (−1 for a divergent real root).
    pub damping_ratio: f64,
    /// q-part of the eigenvector (unit norm).
    pub shape: DVector<C64>,
    /// Rigid or elastic.
    pub kind: ModeKind,
}

/// The frozen-time analysis at one instant.
#[derive(Clone, Debug)]
pub struct FrozenModes {
    /// Kⱼⱼ per basis function.
    pub k_diagonal: Vec<f64>,
    /// Mⱼⱼ per basis function.
    pub m_diagonal: Vec<f64>,
    /// √(Kⱼⱼ/Mⱼⱼ)/2π per basis function (Hz), 0 where Kⱼⱼ ≤ 0.
    pub diagonal_hz: Vec<f64>,
    /// Eigenpairs of M⁻¹K, lowest |μ| first.
    pub undamped: Vec<UndampedMode>,
    /// Modes of the state matrix, lowest |λ| first.
    pub full: Vec<StateMode>,
}

impl FrozenModes {
    /// Largest growth rate σ over the elastic modes (1/s).
    pub fn max_growth_rate_1_s(&self) -> f64 {
        self.full
            .iter()
            .filter(|m| m.kind == ModeKind::Elastic)
            .map(|m| m.growth_rate_1_s)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Some elastic eigenvalue of M⁻¹K is real and ≤ 0.
    pub fn is_divergent(&self) -> bool {
        self.undamped.iter().any(UndampedMode::is_divergent)
    }

    /// Some eigenvalue of M⁻¹K, of an elastic or a rigid mode, is real and ≤ 0 without being a
    /// rigid-body zero: a rigid pitch a dead thrust or the air turns unstable counts;
    /// [`is_divergent`](Self::is_divergent) counts elastic modes only.
    ///
    /// The rigid-body zeros: a rigid eigenvalue with |μ| ≤ 1e-12·maxⱼ|μⱼ| (the translation no
    /// load acts on comes out of the eigen-solve at round-off), and a rigid pair with
    /// |μ₁ + μ₂| ≤ 1e-12·maxⱼ|μⱼ|: a follower thrust couples pitch to translation in a Jordan
    /// block of the double zero, which round-off splits into ±δ, δ ≈ √(ε·max|μ|·T/I).
    pub fn diverges_counting_rigid(&self) -> bool {
        let scale = self
            .undamped
            .iter()
            .map(|u| u.eigenvalue.norm())
            .fold(0.0, f64::max);
        let zero = RIGID_ZERO * scale;
        let rigid: Vec<C64> = self
            .undamped
            .iter()
            .filter(|u| u.kind == ModeKind::Rigid)
            .map(|u| u.eigenvalue)
            .collect();
        let jordan_pair = rigid.len() == 2 && (rigid[0] + rigid[1]).norm() <= zero;
        self.undamped.iter().any(|u| {
            let real = u.eigenvalue.im.abs() <= 1e-9 * u.eigenvalue.norm().max(1.0);
            let rigid_zero =
                u.kind == ModeKind::Rigid && (jordan_pair || u.eigenvalue.norm() <= zero);
            real && u.eigenvalue.re <= 0.0 && !rigid_zero
        })
    }

    /// Some elastic mode grows: σ_max > 1e-9·max(1, maxⱼ|λⱼ|) (1/s). σ of a neutral mode is
    /// round-off of the eigen-solve, which scales with the largest |λ|, hence the relative
    /// bound.
    pub fn grows(&self) -> bool {
        let scale = self
            .full
            .iter()
            .map(|m| m.eigenvalue.norm())
            .fold(1.0, f64::max);
        self.max_growth_rate_1_s() > GROWTH_ROUND_OFF * scale
    }

    /// Two elastic eigenvalues μ of M⁻¹K have coalesced into a complex pair:
    /// |Im μ| > 1e-9·|μ| (real up to round-off otherwise).
    pub fn undamped_coalesced(&self) -> bool {
        self.undamped.iter().any(|u| {
            u.kind == ModeKind::Elastic
                && u.eigenvalue.im.abs() > GROWTH_ROUND_OFF * u.eigenvalue.norm()
        })
    }
}

/// Largest |μ| of a rigid-body zero of M⁻¹K (or |μ₁ + μ₂| of a split Jordan pair), relative to
/// the largest |μ|: 10⁴ times the eigen-solve's round-off ε·max|μ|.
const RIGID_ZERO: f64 = 1e-12;

/// Relative size of the eigen-solve's round-off in σ and Im μ.
const GROWTH_ROUND_OFF: f64 = 1e-9;

/// Modal assurance criterion |aᴴb|²/(‖a‖²‖b‖²) in [0, 1].
pub fn mac(a: &DVector<C64>, b: &DVector<C64>) -> f64 {
    mac_from(a.dotc(b), a.norm_squared() * b.norm_squared())
}

/// [`mac`] from aᴴb and ‖a‖²‖b‖² (0 for a zero vector).
pub fn mac_from(dot: C64, norms: f64) -> f64 {
    if norms > 0.0 {
        dot.norm_sqr() / norms
    } else {
        0.0
    }
}

/// Frozen-time analysis of M q̈ + C q̇ + K q = 0 with `rigid_count` rigid functions first.
pub fn analyze(
    m: &SystemMatrices,
    rigid_count: usize,
    t_s: f64,
) -> Result<FrozenModes, StructureError> {
    analyze_from(m, rigid_count, t_s, &mut WarmStart::default())
}

/// The eigenbases of the last analysis along a flight, from which the next one's are refined
/// ([`crate::eigenbasis`]) instead of solved afresh, and the buffers of the analysis.
#[derive(Clone, Default)]
pub struct WarmStart {
    undamped: CarriedBasis,
    state: CarriedBasis,
    /// M⁻¹[K C] (n×2n), M⁻¹K and the state matrix A (2n×2n).
    solved: DMatrix<f64>,
    minv_k: DMatrix<f64>,
    state_matrix: DMatrix<f64>,
}

/// One eigenproblem's basis, carried from analysis to analysis.
#[derive(Clone, Default)]
struct CarriedBasis(Option<Eigenbasis>);

/// Newton steps of a refinement until one with max|Eₖᵢ| ≤ this. The residual coupling after
/// it is of order max|E|² relative to the gaps, so the eigenvectors are within 10⁻⁶ and the
/// eigenvalues (second order in the coupling) within 10⁻¹² of the gaps. At the boost's 1 kHz
/// tracking the first correction is about 10⁻⁴ (2n = 12 to 80): one step, eigenvalues at
/// rounding.
const REFINED_TO: f64 = 1e-3;

/// Largest first correction max|Eₖᵢ| a refinement starts from. Near a divergence the gap of
/// the splitting real pair shrinks and the first correction at 1 kHz tracking grows past
/// 10⁻² (the boost: 0.01–0.08 for 0.5 s); Newton's steps still converge from there, and
/// [`REFINED_TO`] is checked, so a start outside the quadratic range only costs the fresh
/// solve it would have had anyway.
const REFINE_FROM: f64 = 0.1;

/// Most Newton steps of a refinement (from a correction of 10⁻¹, quadratic convergence
/// reaches 10⁻⁴ in two steps and 10⁻⁸ in three).
const REFINE_STEPS: usize = 4;

/// The eigenpairs of one eigenproblem: held by the refined basis, or a fresh solve's.
enum Eigenpairs<'a> {
    Refined(&'a Eigenbasis),
    Solved(Vec<C64>, Vec<DVector<C64>>),
}

impl Eigenpairs<'_> {
    fn values(&self) -> &[C64] {
        match self {
            Self::Refined(basis) => &basis.values,
            Self::Solved(values, _) => values,
        }
    }

    /// The first `rows` entries of eigenvector k (of unit norm over all its entries).
    fn vector_rows(&self, k: usize, rows: usize) -> DVector<C64> {
        match self {
            Self::Refined(basis) => basis.vector_rows(k, rows),
            Self::Solved(_, vectors) => vectors[k].rows(0, rows).into_owned(),
        }
    }
}

impl CarriedBasis {
    /// Eigenpairs of `a` (unit vectors) refined from the carried basis when it converges
    /// there, by [`eigen_general`] otherwise (and the basis then restarts from them).
    fn eigenpairs(&mut self, a: &DMatrix<f64>, t_s: f64) -> Result<Eigenpairs<'_>, StructureError> {
        let refined = match self.0.as_mut() {
            Some(b) => b.refine(a, REFINE_FROM, REFINED_TO, REFINE_STEPS),
            None => false,
        };
        if refined {
            return Ok(Eigenpairs::Refined(
                self.0
                    .as_ref()
                    .expect("refine returned true: the carried basis is there"),
            ));
        }
        let (values, vectors) = eigen_general(a, t_s)?;
        self.0 = Eigenbasis::from_pairs(&values, &vectors, t_s).ok();
        Ok(Eigenpairs::Solved(values, vectors))
    }
}

/// [`analyze`], with the eigenpairs refined from `warm` (the previous analysis of the same
/// flight) where that converges; `warm` is left with this analysis's bases.
pub fn analyze_from(
    m: &SystemMatrices,
    rigid_count: usize,
    t_s: f64,
    warm: &mut WarmStart,
) -> Result<FrozenModes, StructureError> {
    let n = m.mass.nrows();
    let k_diagonal: Vec<f64> = (0..n).map(|j| m.stiffness[(j, j)]).collect();
    let m_diagonal: Vec<f64> = (0..n).map(|j| m.mass[(j, j)]).collect();
    let diagonal_hz = k_diagonal
        .iter()
        .zip(&m_diagonal)
        .map(|(&k, &mm)| {
            if k > 0.0 {
                (k / mm).sqrt() / std::f64::consts::TAU
            } else {
                0.0
            }
        })
        .collect();
    let solved = &mut warm.solved;
    solved.resize_mut(n, 2 * n, 0.0);
    if !m.solve_mass_into(solved) {
        return Err(StructureError::numerical(
            t_s,
            NumericalKind::MassNotPositiveDefinite,
            "mass matrix is not positive definite",
        ));
    }
    warm.minv_k.resize_mut(n, n, 0.0);
    warm.minv_k.copy_from(&solved.columns(0, n));
    let participation = |shape: &DVector<C64>| rigid_participation(&m.mass, shape, rigid_count);

    let pairs = warm.undamped.eigenpairs(&warm.minv_k, t_s)?;
    let mut undamped: Vec<UndampedMode> = pairs
        .values()
        .iter()
        .enumerate()
        .map(|(k, &eigenvalue)| UndampedMode {
            eigenvalue,
            frequency_hz: eigenvalue.sqrt().re.max(0.0) / std::f64::consts::TAU
                * if eigenvalue.re <= 0.0 && eigenvalue.im == 0.0 {
                    0.0
                } else {
                    1.0
                },
            shape: pairs.vector_rows(k, n),
            kind: ModeKind::Elastic,
        })
        .collect();
    undamped.sort_by(|a, b| a.eigenvalue.norm().total_cmp(&b.eigenvalue.norm()));
    mark_rigid(
        &mut undamped,
        rigid_count,
        |u| participation(&u.shape),
        |u, k| u.kind = k,
    );

    warm.state_matrix.resize_mut(2 * n, 2 * n, 0.0);
    state_matrix_into(&warm.solved, None, &mut warm.state_matrix);
    let pairs = warm.state.eigenpairs(&warm.state_matrix, t_s)?;
    let lambda = pairs.values();
    let scale = lambda.iter().map(|l| l.norm()).fold(1.0, f64::max);
    let real_tol = 1e-10 * scale;
    // The q-part of eigenvector k, of unit norm.
    let q_part = |k: usize| {
        let mut q = pairs.vector_rows(k, n);
        let norm = q.norm();
        if norm > 0.0 {
            let norm = Complex::new(norm, 0.0);
            q.iter_mut().for_each(|z| *z /= norm);
        }
        q
    };
    let mut full = Vec::with_capacity(n);
    let mut real_roots: Vec<(f64, DVector<C64>)> = Vec::new();
    for (k, l) in lambda.iter().enumerate() {
        if l.im > real_tol {
            full.push(state_mode(*l, None, q_part(k)));
        } else if l.im.abs() <= real_tol {
            real_roots.push((l.re, q_part(k)));
        }
    }
    // Pair real roots by shape similarity, most similar first.
    while real_roots.len() >= 2 {
        let mut best = (0, 1, -1.0);
        for i in 0..real_roots.len() {
            for j in (i + 1)..real_roots.len() {
                let s = mac(&real_roots[i].1, &real_roots[j].1);
                if s > best.2 {
                    best = (i, j, s);
                }
            }
        }
        let (i, j, _) = best;
        let b = real_roots.remove(j);
        let a = real_roots.remove(i);
        let (hi, lo) = if a.0 >= b.0 { (a, b) } else { (b, a) };
        full.push(state_mode(Complex::new(hi.0, 0.0), Some(lo.0), hi.1));
    }
    if let Some((root, shape)) = real_roots.pop() {
        full.push(state_mode(Complex::new(root, 0.0), None, shape));
    }
    full.sort_by(|a, b| natural_rad_s(a).total_cmp(&natural_rad_s(b)));
    mark_rigid(
        &mut full,
        rigid_count,
        |s| participation(&s.shape),
        |s, k| s.kind = k,
    );
    Ok(FrozenModes {
        k_diagonal,
        m_diagonal,
        diagonal_hz,
        undamped,
        full,
    })
}

/// |λ| of a complex pair, √|r₁r₂| of a real pair (rad/s): the ordering key.
fn natural_rad_s(m: &StateMode) -> f64 {
    match m.partner_root {
        Some(other) => (m.eigenvalue.re * other).abs().sqrt(),
        None => m.eigenvalue.norm(),
    }
}

fn state_mode(eigenvalue: C64, partner_root: Option<f64>, shape: DVector<C64>) -> StateMode {
    let norm = eigenvalue.norm();
    StateMode {
        eigenvalue,
        partner_root,
        frequency_hz: eigenvalue.im.abs() / std::f64::consts::TAU,
        growth_rate_1_s: eigenvalue.re,
        damping_ratio: if norm > 0.0 {
            -eigenvalue.re / norm
        } else {
            0.0
        },
        shape,
        kind: ModeKind::Elastic,
    }
}

/// Share of the kinetic energy qᴴMq that sits in the first `rigid_count` coordinates.
fn rigid_participation(mass: &DMatrix<f64>, shape: &DVector<C64>, rigid_count: usize) -> f64 {
    if rigid_count == 0 {
        return 0.0;
    }
    let mc = mass.map(|x| Complex::new(x, 0.0));
    let total = shape.dotc(&(&mc * shape)).re;
    let r = shape.rows(0, rigid_count).into_owned();
    let rr = mc.view((0, 0), (rigid_count, rigid_count)).into_owned();
    let rigid = r.dotc(&(&rr * &r)).re;
    if total > 0.0 { rigid / total } else { 0.0 }
}

fn mark_rigid<T>(
    modes: &mut [T],
    rigid_count: usize,
    score: impl Fn(&T) -> f64,
    set: impl Fn(&mut T, ModeKind),
) {
    if rigid_count == 0 {
        return;
    }
    let mut order: Vec<(usize, f64)> = modes.iter().map(&score).enumerate().collect();
    order.sort_by(|a, b| b.1.total_cmp(&a.1));
    for &(index, _) in order.iter().take(rigid_count) {
        set(&mut modes[index], ModeKind::Rigid);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::drifting;

    /// A carried basis whose first Newton correction is between 10⁻² and [`REFINE_FROM`] (as
    /// near the boost's divergence, where the gaps close) is refined, not solved afresh, and
    /// gives the direct solve's eigenvalues to rounding.
    #[test]
    fn a_first_correction_up_to_refine_from_is_refined() {
        let a = drifting(0x51, 10);
        let start = Eigenbasis::solve(&a(0.0), 0.0).expect("solve");
        let first_correction = |t: f64| {
            let mut basis = start.clone();
            basis.transform(&a(t));
            basis.newton_step_within(f64::INFINITY).expect("a step")
        };
        let t = (1..200)
            .map(|k| k as f64 * 1e-3)
            .find(|&t| first_correction(t) > 2e-2)
            .expect("a correction past 1e-2");
        let correction = first_correction(t);
        assert!(correction < REFINE_FROM, "{correction}");
        let mut carried = CarriedBasis(Some(start));
        let target = a(t);
        let pairs = carried.eigenpairs(&target, t).expect("eigenpairs");
        let Eigenpairs::Refined(basis) = pairs else {
            panic!("solved afresh from a first correction of {correction}");
        };
        let (direct, _) = eigen_general(&target, t).expect("solve");
        let scale = direct.iter().map(|d| d.norm()).fold(1.0, f64::max);
        for value in &basis.values {
            let nearest = direct
                .iter()
                .map(|d| (d - value).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-12 * scale, "{value}: {nearest}");
        }
    }
}
