//! Worst-case transient growth (docs/model.md §5): the transition matrix Φ(t, 0) of the
//! normalised state, z(t) = Φ(t, 0) z(0), and G(t) = ln σ_max(P_e Φ(t, 0)), the largest
//! amplification of the elastic coordinates any unit initial state reaches by t. P_e keeps the
//! rows of z that belong to elastic functions: with the paper's basis it is the identity (so
//! g(t) ≤ G(t) for every z(0)); with the rigid-body functions it leaves out their rows, so a
//! rigid-body drift is not counted as growth, and G_r(t) = ln σ_max(P_r Φ(t, 0)) of the rigid
//! rows is reported apart (then ‖z(t)‖² ≤ e^{2G} + e^{2G_r} for a unit z(0)).
//!
//! Φ is kept with Frobenius norm 1 and its scale accumulated as a log, as g is, so nothing
//! overflows over a flight that grows by e³⁰⁰⁰. σ_max at each output sample comes from a
//! subspace iteration with two vectors on ΦᵀΦ started from the previous sample's pair (Φ
//! changes little in one output interval, so a few steps suffice); the optimal initial state
//! and the finite-time growth exponents come from a full SVD, at the onset and at the end only.

use super::summary::WorstCaseSummary;
use crate::error::{NumericalKind, StructureError};
use nalgebra::{DMatrix, DVector};

/// Most subspace-iteration steps per sample.
const MAX_SUBSPACE_STEPS: usize = 64;
/// The subspace iteration stops when the Ritz value σ² changes by less than this, relatively.
const SUBSPACE_TOLERANCE: f64 = 1e-14;
/// Singular values below this fraction of σ_max are lost to rounding in the normalised Φ; their
/// growth exponents are not reported.
const RESOLVABLE: f64 = 1e-10;

/// Φ(t, 0) = e^`log_scale` · `phi`, with ‖phi‖_F = 1.
pub(super) struct Propagator {
    pub(super) phi: DMatrix<f64>,
    pub(super) log_scale: f64,
    /// The rows of z of the rigid-body functions (their Ω₀∘q and q̇), left out of G; empty with
    /// the paper's basis.
    rigid_rows: Vec<usize>,
    /// P_e `phi`: `phi` with the rigid rows zeroed (unused without rigid rows).
    elastic: DMatrix<f64>,
    /// The leading right singular vector of the last sample and a second orthonormal to it
    /// (the subspace iteration's start).
    leading: DVector<f64>,
    second: DVector<f64>,
    scratch: DVector<f64>,
    scratch_second: DVector<f64>,
}

/// The optimal initial state at one time: the unit z(0) that reaches G there.
#[derive(Clone, Debug)]
pub(super) struct Leading {
    /// Its components (largest positive).
    pub(super) initial_state: Vec<f64>,
}

impl Propagator {
    /// Φ(0, 0) = I for a state z = [Ω₀∘q, q̇] of `size` whose first `rigid` functions are
    /// rigid-body functions.
    pub(super) fn identity(size: usize, rigid: usize) -> Self {
        let root = (size as f64).sqrt();
        let n = size / 2;
        let rigid_rows: Vec<usize> = (0..rigid).chain(n..n + rigid).collect();
        Self {
            phi: DMatrix::identity(size, size) / root,
            log_scale: root.ln(),
            elastic: if rigid_rows.is_empty() {
                DMatrix::zeros(0, 0)
            } else {
                DMatrix::zeros(size, size)
            },
            rigid_rows,
            leading: DVector::from_element(size, 1.0 / root),
            second: DVector::from_fn(size, |i, _| if i % 2 == 0 { 1.0 } else { -1.0 } / root),
            scratch: DVector::zeros(size),
            scratch_second: DVector::zeros(size),
        }
    }

    /// Divide `phi` by its Frobenius norm and add the log of the norm to the scale; `t` names
    /// the time in the error.
    pub(super) fn renormalise(&mut self, t: f64) -> Result<(), StructureError> {
        self.log_scale += normalise(&mut self.phi, t)?;
        Ok(())
    }

    /// The matrix G measures: `phi`, or P_e `phi` with rigid rows (refreshed from `phi`).
    fn measured(&mut self) -> &DMatrix<f64> {
        if self.rigid_rows.is_empty() {
            return &self.phi;
        }
        self.elastic.copy_from(&self.phi);
        for &row in &self.rigid_rows {
            self.elastic.row_mut(row).fill(0.0);
        }
        &self.elastic
    }

    /// G(t) = ln σ_max(P_e Φ), by subspace iteration with two vectors on (P_e Φ)ᵀ P_e Φ from
    /// the last sample's pair ([`Self::subspace_iteration`]); by the SVD when that has not
    /// converged in [`MAX_SUBSPACE_STEPS`] (σ₁, σ₂ and σ₃ close together).
    pub(super) fn log_growth(&mut self) -> f64 {
        self.measured();
        let (mut sigma2, converged) = self.subspace_iteration();
        if converged.is_none()
            && let Some((sigma, v)) = self.largest_singular()
        {
            self.leading = v;
            sigma2 = sigma * sigma;
        }
        self.log_scale + 0.5 * sigma2.ln()
    }

    /// σ_max² of the measured Φ (as [`Self::measured`] left it) by subspace iteration with two
    /// vectors on ΦᵀΦ from the last sample's pair, with Rayleigh–Ritz on the pair, and the
    /// steps it took when the Ritz value converged (None after [`MAX_SUBSPACE_STEPS`]). Two
    /// vectors, because a growing oscillatory mode has two nearly equal singular values: one
    /// vector converges at the rate (σ₂/σ₁)², which is then slow, the pair at (σ₃/σ₁)². The
    /// pair is left as the next sample's start.
    fn subspace_iteration(&mut self) -> (f64, Option<usize>) {
        let (mut q1, mut q2) = (
            std::mem::take(&mut self.leading),
            std::mem::take(&mut self.second),
        );
        let (w1, w2) = (&mut self.scratch, &mut self.scratch_second);
        let phi = if self.rigid_rows.is_empty() {
            &self.phi
        } else {
            &self.elastic
        };
        let mut sigma2 = 0.0_f64;
        let mut converged = None;
        for step in 1..=MAX_SUBSPACE_STEPS {
            w1.gemv(1.0, phi, &q1, 0.0);
            w2.gemv(1.0, phi, &q2, 0.0);
            // The Ritz pair of ΦᵀΦ on span{q₁, q₂}: the larger eigenvalue θ of the 2×2
            // H = [wᵢ·wⱼ] and its eigenvector (c, s).
            let (a, b, d) = (w1.norm_squared(), w1.dot(w2), w2.norm_squared());
            let theta = 0.5 * (a + d) + (0.25 * (a - d).powi(2) + b * b).sqrt();
            let (c, s) = {
                let (x, y) = if (theta - d).abs() >= (theta - a).abs() {
                    (theta - d, b)
                } else {
                    (b, theta - a)
                };
                let r = x.hypot(y);
                if r > 0.0 { (x / r, y / r) } else { (1.0, 0.0) }
            };
            // ΦᵀΦ on the Ritz vectors, orthonormalised: the next pair.
            q1.gemv_tr(1.0, phi, w1, 0.0);
            q2.gemv_tr(1.0, phi, w2, 0.0);
            w1.copy_from(&q1);
            q1.axpy(s, &q2, c);
            q2.axpy(-s, w1, c);
            let norm = q1.norm();
            if !(norm.is_finite() && norm > 0.0 && theta.is_finite()) {
                break;
            }
            q1.unscale_mut(norm);
            let overlap = q1.dot(&q2);
            q2.axpy(-overlap, &q1, 1.0);
            let norm2 = q2.norm();
            if norm2 > 0.0 {
                q2.unscale_mut(norm2);
            }
            let settled = (theta - sigma2).abs() <= SUBSPACE_TOLERANCE * theta;
            sigma2 = theta;
            if settled {
                converged = Some(step);
                break;
            }
        }
        self.leading = q1;
        self.second = q2;
        (sigma2, converged)
    }

    /// σ_max of the measured Φ and its right singular vector, from the SVD.
    fn largest_singular(&mut self) -> Option<(f64, DVector<f64>)> {
        let svd = self.measured().clone().svd(false, true);
        let (best, &sigma) = svd
            .singular_values
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))?;
        Some((sigma, svd.v_t?.row(best).transpose()))
    }

    /// The optimal initial state: the leading right singular vector, from the SVD of P_e Φ.
    pub(super) fn leading(&mut self) -> Leading {
        let mut initial_state: Vec<f64> = self
            .largest_singular()
            .map(|(_, v)| v.iter().copied().collect())
            .unwrap_or_default();
        let largest = initial_state
            .iter()
            .copied()
            .fold(0.0_f64, |m, x| if x.abs() > m.abs() { x } else { m });
        if largest < 0.0 {
            initial_state.iter_mut().for_each(|x| *x = -*x);
        }
        Leading { initial_state }
    }

    /// G_r(t) = ln σ_max(P_r Φ), the most a unit z(0) has moved the rigid-body coordinates by
    /// t: the largest eigenvalue of the Gram matrix of Φ's rigid rows (4×4). None without
    /// rigid rows.
    pub(super) fn rigid_log_growth(&self) -> Option<f64> {
        if self.rigid_rows.is_empty() {
            return None;
        }
        let rows = &self.rigid_rows;
        let gram = DMatrix::from_fn(rows.len(), rows.len(), |a, b| {
            self.phi.row(rows[a]).dot(&self.phi.row(rows[b]))
        });
        let largest = gram
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .fold(0.0_f64, f64::max);
        Some(self.log_scale + 0.5 * largest.ln())
    }

    /// The finite-time growth exponents ln σᵢ(Φ(t, 0))/t (1/s) of the whole Φ, rigid rows
    /// included, largest first, as many as the normalised Φ resolves (σᵢ ≥ 1e-10 σ_max).
    pub(super) fn growth_exponents_1_s(&self, t: f64) -> Vec<f64> {
        if t <= 0.0 {
            return Vec::new();
        }
        let mut sigma: Vec<f64> = self.phi.singular_values().iter().copied().collect();
        sigma.sort_by(|a, b| b.total_cmp(a));
        let largest = sigma.first().copied().unwrap_or(0.0);
        sigma
            .into_iter()
            .take_while(|&s| s > 0.0 && s >= RESOLVABLE * largest)
            .map(|s| (self.log_scale + s.ln()) / t)
            .collect()
    }
}

/// Divide `phi` by its Frobenius norm and return the norm's log; `t` names the time in the
/// error.
pub(super) fn normalise(phi: &mut DMatrix<f64>, t: f64) -> Result<f64, StructureError> {
    let norm = phi.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(StructureError::numerical(
            t,
            NumericalKind::StateNorm,
            format!("transition matrix norm became {norm} (non-finite or zero)"),
        ));
    }
    phi.unscale_mut(norm);
    Ok(norm.ln())
}

/// The worst case during a run: Φ, the onset of G, the optimal initial state found there.
pub(super) struct WorstCase {
    pub(super) propagator: Propagator,
    log_threshold: f64,
    /// (t, G) of the previous output sample.
    previous: Option<(f64, f64)>,
    /// The sample the optimal initial state is for, and it (taken at the onset).
    at_onset: Option<(f64, Leading)>,
}

impl WorstCase {
    /// Φ(0, 0) = I for a state of `size` whose first `rigid` functions are rigid-body
    /// functions; the onset at G ≥ `log_threshold`.
    pub(super) fn new(size: usize, rigid: usize, log_threshold: f64) -> Self {
        Self {
            propagator: Propagator::identity(size, rigid),
            log_threshold,
            previous: None,
            at_onset: None,
        }
    }

    /// G at the output sample `t_k`, and the onset time when G first reaches the threshold in
    /// (t_k−1, t_k] (interpolated linearly between the samples).
    pub(super) fn sample(&mut self, t_k: f64) -> (f64, Option<f64>) {
        let g = self.propagator.log_growth();
        let mut onset = None;
        if self.at_onset.is_none() && g >= self.log_threshold {
            let (t_before, g_before) = self.previous.unwrap_or((t_k, g));
            let frac = if g > g_before {
                ((self.log_threshold - g_before) / (g - g_before)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            onset = Some(t_before + frac * (t_k - t_before));
            self.at_onset = Some((t_k, self.propagator.leading()));
        }
        self.previous = Some((t_k, g));
        (g, onset)
    }

    /// The optimal initial state (at the onset, or at the end `t_end` without one) and the
    /// growth exponents at the end, into `summary`.
    pub(super) fn finish(&mut self, t_end: f64, summary: &mut WorstCaseSummary) {
        let (time, leading) = match &self.at_onset {
            Some((t, leading)) => (*t, leading.clone()),
            None => (t_end, self.propagator.leading()),
        };
        summary.initial_state = leading.initial_state;
        summary.initial_state_time_s = time;
        summary.growth_exponents_1_s = self.propagator.growth_exponents_1_s(t_end);
        summary.rigid_body_final_log_growth = self.propagator.rigid_log_growth();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Φ with known singular values: U diag(σ) Vᵀ with random orthogonal U, V.
    fn known(sigma: &[f64], seed: u64) -> (Propagator, DMatrix<f64>) {
        let n = sigma.len();
        let mut uniform = crate::test_support::uniform(seed);
        let random = |u: &mut dyn FnMut() -> f64| DMatrix::from_fn(n, n, |_, _| u());
        let u = random(&mut uniform).qr().q();
        let v = random(&mut uniform).qr().q();
        let phi = &u * DMatrix::from_diagonal(&DVector::from_column_slice(sigma)) * v.transpose();
        let mut p = Propagator::identity(n, 0);
        p.phi = phi;
        p.log_scale = 0.0;
        p.renormalise(0.0).expect("finite");
        (p, v)
    }

    /// The subspace iteration itself (not its SVD fallback) finds σ_max: from the start vectors
    /// (σ₂/σ₁ = 0.93, σ₃/σ₁ = 0.29: the pair converges at (σ₃/σ₁)², one vector would not in
    /// the allowed steps), then warm from its own pair in two steps (one to form θ, one to see
    /// it unchanged); the SVD gives the same vector and the exponents.
    #[test]
    fn subspace_iteration_and_svd_find_sigma_max_and_its_vector() {
        let (mut p, v) = known(&[7.0, 6.5, 2.0, 1.0, 0.5, 1e-3], 0x51);
        let (sigma2, steps) = p.subspace_iteration();
        assert!(steps.is_some(), "not converged: {sigma2}");
        assert!((0.5 * sigma2.ln() + p.log_scale - 7f64.ln()).abs() < 1e-12);
        for _ in 0..3 {
            let (sigma2, steps) = p.subspace_iteration();
            assert!(steps.is_some_and(|s| s <= 2), "{steps:?}");
            assert!((0.5 * sigma2.ln() + p.log_scale - 7f64.ln()).abs() < 1e-12);
            let g = p.log_growth();
            assert!((g - 7f64.ln()).abs() < 1e-12, "{g}");
        }
        let ritz: f64 = p.leading.dot(&v.column(0));
        assert!((ritz.abs() - 1.0).abs() < 1e-6, "{ritz}");
        let leading = p.leading();
        let dot: f64 = leading
            .initial_state
            .iter()
            .zip(v.column(0).iter())
            .map(|(a, b)| a * b)
            .sum();
        assert!((dot.abs() - 1.0).abs() < 1e-10, "{dot}");
        let exponents = p.growth_exponents_1_s(2.0);
        let expected: Vec<f64> = [7.0f64, 6.5, 2.0, 1.0, 0.5, 1e-3]
            .iter()
            .map(|s| s.ln() / 2.0)
            .collect();
        assert_eq!(exponents.len(), 6);
        for (a, b) in exponents.iter().zip(&expected) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn unresolvable_singular_values_are_not_reported() {
        // 1e-9 is 1e-15 of σ_max: rounding; 1.0 (1e-6 of it) is kept.
        let (p, _) = known(&[1e6, 1.0, 1e-9], 0x52);
        assert_eq!(p.growth_exponents_1_s(1.0).len(), 2);
    }

    #[test]
    fn the_identity_has_no_growth() {
        let mut p = Propagator::identity(8, 0);
        assert!(p.log_growth().abs() < 1e-15);
        assert!(p.growth_exponents_1_s(1.0).iter().all(|e| e.abs() < 1e-15));
    }

    /// The subspace iteration's start pair lies almost in the third and fourth singular
    /// directions (1e-3 of the first mixed in) and σ₁..σ₄ are within 4e-4 of each other, so 64
    /// steps do not reach σ₁ (the Ritz value creeps at (σ₁/σ₃)² per step); `log_growth` then
    /// takes σ_max from the SVD. Guards the fallback: without it G is about ln σ₃, 2e-4 low.
    #[test]
    fn log_growth_falls_back_to_the_svd_when_the_subspace_iteration_stalls() {
        let sigma = [1.0, 0.9999, 0.9998, 0.9997, 0.5, 0.1];
        let stalled = || {
            let (mut p, v) = known(&sigma, 0x53);
            let tilt = |j: usize| (v.column(j) + v.column(0) * 1e-3).normalize();
            p.leading = tilt(2);
            p.second = tilt(3);
            p.second
                .axpy(-p.leading.dot(&p.second), &p.leading.clone(), 1.0);
            p.second.normalize_mut();
            p
        };
        let (sigma2, steps) = stalled().subspace_iteration();
        assert!(
            steps.is_none(),
            "the iteration must stall for this test: {steps:?}"
        );
        assert!(0.5 * sigma2.ln() < -1e-4, "and be short of σ₁: {sigma2}");
        let g = stalled().log_growth();
        assert!(g.abs() < 1e-12, "G = ln σ₁ = 0, got {g:e}");
    }

    /// The optimal initial state is a unit vector whose largest component is positive (the
    /// SVD's sign is arbitrary): over eight random Φ, some of whose singular vectors the SVD
    /// returns with the other sign.
    #[test]
    fn the_optimal_initial_state_has_its_largest_component_positive() {
        for seed in 0..8 {
            let (mut p, _) = known(&[3.0, 2.0, 1.0, 0.5], 0x60 + seed);
            let state = p.leading().initial_state;
            let norm: f64 = state.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-12, "seed {seed}: |z(0)| = {norm}");
            let largest = state
                .iter()
                .copied()
                .fold(0.0_f64, |m, x| if x.abs() > m.abs() { x } else { m });
            assert!(largest > 0.0, "seed {seed}: largest component {largest}");
        }
    }

    /// With rigid functions, G is σ_max of Φ's elastic rows and G_r of its rigid rows, each
    /// against nalgebra's SVD of those rows alone (an 8×8 Φ, n = 4 functions of which the first
    /// 2 rigid: rows 0, 1, 4, 5). The rigid rows are made 10³ larger, as a rigid-body drift
    /// makes them: guards the projection (without it G is the rigid rows' σ_max, 7 higher),
    /// its rows (the q̇ rows of the rigid functions too), and the optimal state (the elastic
    /// rows' leading right singular vector).
    #[test]
    fn with_rigid_functions_g_leaves_their_rows_out_and_g_r_measures_them() {
        let (mut p, _) = known(&[4.0, 3.0, 2.5, 2.0, 1.5, 1.0, 0.7, 0.2], 0x70);
        let rigid_rows = [0, 1, 4, 5];
        for &r in &rigid_rows {
            p.phi.row_mut(r).scale_mut(1e3);
        }
        p.renormalise(0.0).expect("finite");
        let mut with_rigid = Propagator::identity(8, 2);
        with_rigid.phi.copy_from(&p.phi);
        with_rigid.log_scale = p.log_scale;
        let rows = |keep: &dyn Fn(usize) -> bool| {
            let picked: Vec<usize> = (0..8).filter(|&r| keep(r)).collect();
            DMatrix::from_fn(picked.len(), 8, |i, j| p.phi[(picked[i], j)])
        };
        let elastic = rows(&|r| !rigid_rows.contains(&r)).svd(false, true);
        let rigid = rows(&|r| rigid_rows.contains(&r));
        let expected_g = p.log_scale + elastic.singular_values.max().ln();
        let expected_g_r = p.log_scale + rigid.singular_values().max().ln();
        let g = with_rigid.log_growth();
        assert!((g - expected_g).abs() < 1e-12, "G {g} vs {expected_g}");
        let g_r = with_rigid.rigid_log_growth().expect("rigid rows");
        assert!(
            (g_r - expected_g_r).abs() < 1e-12,
            "G_r {g_r} vs {expected_g_r}"
        );
        assert!(
            g_r > g + 5.0,
            "the rigid rows dominate this Φ: {g_r} vs {g}"
        );
        let v = elastic.v_t.expect("V").row(0).transpose();
        let state = with_rigid.leading().initial_state;
        let dot: f64 = state.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
        assert!((dot.abs() - 1.0).abs() < 1e-10, "{dot}");
        // Without rigid functions nothing is left out and there is no G_r.
        assert!(
            (p.log_growth() - (p.log_scale + p.phi.singular_values().max().ln())).abs() < 1e-12
        );
        assert_eq!(p.rigid_log_growth(), None);
    }

    /// G = ln √n + ln(1/√n) + shift for the identity Φ with its log scale moved by `shift`.
    fn worst_case_at(worst: &mut WorstCase, t: f64, g: f64) -> Option<f64> {
        let n = worst.propagator.phi.nrows() as f64;
        worst.propagator.log_scale = n.sqrt().ln() + g;
        let (found, onset) = worst.sample(t);
        assert!((found - g).abs() < 1e-12, "G at {t}: {found} vs {g}");
        onset
    }

    /// G crosses the threshold (ln 1000) between two samples: the onset is interpolated
    /// linearly, once; the optimal state is for the sample at or after it, and the growth
    /// exponents are ln σᵢ/t at the end. Guards the interpolation (the crossing is a quarter of
    /// the way, not at the later sample), the single onset, and the time the state is for.
    #[test]
    fn the_onset_is_interpolated_between_samples_and_the_state_is_for_the_next() {
        let threshold = 1000_f64.ln();
        let mut worst = WorstCase::new(4, 0, threshold);
        assert_eq!(worst_case_at(&mut worst, 0.0, 0.0), None);
        assert_eq!(worst_case_at(&mut worst, 1.0, threshold - 1.0), None);
        let onset = worst_case_at(&mut worst, 2.0, threshold + 3.0).expect("crossed");
        assert!((onset - 1.25).abs() < 1e-12, "onset {onset}");
        assert_eq!(worst_case_at(&mut worst, 3.0, threshold + 4.0), None);
        let mut summary = WorstCaseSummary::default();
        worst.finish(4.0, &mut summary);
        assert_eq!(summary.initial_state_time_s, 2.0);
        assert_eq!(summary.initial_state.len(), 4);
        // Φ = e^{threshold + 4} I at the end: every exponent is (threshold + 4)/4.
        assert_eq!(summary.growth_exponents_1_s.len(), 4);
        for e in &summary.growth_exponents_1_s {
            assert!((e - (threshold + 4.0) / 4.0).abs() < 1e-12, "{e}");
        }
    }

    /// Without an onset the optimal state is for the end; an onset at the first sample is that
    /// sample's time.
    #[test]
    fn without_an_onset_the_state_is_for_the_end() {
        let mut never = WorstCase::new(2, 0, 10.0);
        assert_eq!(worst_case_at(&mut never, 0.5, 1.0), None);
        let mut summary = WorstCaseSummary::default();
        never.finish(7.5, &mut summary);
        assert_eq!(summary.initial_state_time_s, 7.5);
        let mut at_once = WorstCase::new(2, 0, 1.0);
        assert_eq!(worst_case_at(&mut at_once, 0.5, 2.0), Some(0.5));
    }
}
