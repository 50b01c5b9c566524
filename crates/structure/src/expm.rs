//! exp(A) by scaling and squaring with diagonal Padé approximants, in reused buffers.
//!
//! Higham, "The scaling and squaring method for the matrix exponential revisited", SIAM J.
//! Matrix Anal. Appl. 26(4), 2005, Algorithm 2.3: with θₘ from its Table 2.3, the smallest
//! m ∈ {3, 5, 7, 9} with ‖A‖₁ ≤ θₘ gives rₘ(A) with backward error below the unit roundoff;
//! otherwise A is scaled by 2⁻ˢ so that ‖A‖₁/2ˢ ≤ θ₁₃, r₁₃ is formed and squared s times.
//! rₘ = (Vₘ − Uₘ)⁻¹(Vₘ + Uₘ), Uₘ the odd and Vₘ the even part of the Padé numerator.
//!
//! The Magnus step calls this at every step on a 2n×2n matrix; nalgebra's `exp` does the same
//! algorithm (with Higham's 2009 refinements) but allocates every intermediate, which at n = 6
//! cost about as much as the arithmetic. The products and the LU are [`crate::dense`]'s.

use crate::dense::{Lu, gemm};
use nalgebra::{DMatrix, DVector};

/// θₘ of Higham (2005), Table 2.3 (double precision), for m = 3, 5, 7, 9, 13.
const THETA: [(usize, f64); 5] = [
    (3, 1.495_585_217_958_292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504_178_996_162_932e-1),
    (9, 2.097_847_961_257_068e0),
    (13, 5.371_920_351_148_152e0),
];

/// Coefficients b₀…bₘ of the degree-m Padé numerator, bⱼ = (2m−j)! m! / ((2m)! j! (m−j)!)
/// scaled to integers (Higham 2005, §2; checked against the formula in the tests).
fn pade_coefficients(m: usize) -> &'static [f64] {
    match m {
        3 => &[120.0, 60.0, 12.0, 1.0],
        5 => &[30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0],
        7 => &[
            17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
        ],
        9 => &[
            17643225600.0,
            8821612800.0,
            2075673600.0,
            302702400.0,
            30270240.0,
            2162160.0,
            110880.0,
            3960.0,
            90.0,
            1.0,
        ],
        _ => &[
            64764752532480000.0,
            32382376266240000.0,
            7771770303897600.0,
            1187353796428800.0,
            129060195264000.0,
            10559470521600.0,
            670442572800.0,
            33522128640.0,
            1323241920.0,
            40840800.0,
            960960.0,
            16380.0,
            182.0,
            1.0,
        ],
    }
}

/// Buffers for exp of one matrix size.
pub struct Expm {
    a: DMatrix<f64>,
    a2: DMatrix<f64>,
    a4: DMatrix<f64>,
    a6: DMatrix<f64>,
    u: DMatrix<f64>,
    v: DMatrix<f64>,
    work: DMatrix<f64>,
    /// The LU factors of V − U.
    denominator: Lu,
    vector: DVector<f64>,
    propagator: DMatrix<f64>,
}

impl Expm {
    /// Buffers for `size`×`size` matrices.
    pub fn new(size: usize) -> Self {
        let zero = || DMatrix::zeros(size, size);
        Self {
            a: zero(),
            a2: zero(),
            a4: zero(),
            a6: zero(),
            u: zero(),
            v: zero(),
            work: zero(),
            denominator: Lu::new(size),
            vector: DVector::zeros(size),
            propagator: zero(),
        }
    }

    /// exp(`a`) into `out` (same size as the buffers). None for non-finite input or a
    /// singular Padé denominator (which for ‖A/2ˢ‖₁ ≤ θ₁₃ needs non-finite input).
    pub fn exp_into(&mut self, a: &DMatrix<f64>, out: &mut DMatrix<f64>) -> Option<()> {
        let squarings = self.pade(a)?;
        self.exp_after_pade(squarings, out);
        Some(())
    }

    /// exp(`a`)·`z` into `out`, exactly as [`Self::apply`] computes it, and exp(`a`) itself
    /// into `propagator` (as [`Self::exp_into`]), from one Padé approximant.
    pub fn apply_and_exp(
        &mut self,
        a: &DMatrix<f64>,
        z: &DVector<f64>,
        out: &mut DVector<f64>,
        propagator: &mut DMatrix<f64>,
    ) -> Option<()> {
        let squarings = self.pade(a)?;
        self.exp_after_pade(squarings, propagator);
        if squarings > 4 {
            out.gemv(1.0, propagator, z, 0.0);
        } else {
            self.apply_after_pade(squarings, z, out);
        }
        Some(())
    }

    /// r(A/2ˢ)^(2ˢ) into `out` from the Padé terms of [`Self::pade`] (which it leaves as they
    /// are).
    fn exp_after_pade(&mut self, squarings: i32, out: &mut DMatrix<f64>) {
        // (V − U) X = V + U
        out.copy_from(&self.v);
        add_scaled(out, 1.0, &self.u);
        let columns = out.ncols();
        self.denominator.solve(out.as_mut_slice(), columns);
        for _ in 0..squarings {
            gemm(&mut self.a2, 1.0, out, out, 0.0);
            std::mem::swap(out, &mut self.a2);
        }
    }

    /// exp(`a`)·`z` into `out` = r(A/2ˢ)^(2ˢ) z, applied to the vector: 2ˢ matrix-vector
    /// products and triangular solves instead of s matrix squarings and an n-column solve
    /// (for s ≤ 4; the matrix is squared beyond that).
    pub fn apply(
        &mut self,
        a: &DMatrix<f64>,
        z: &DVector<f64>,
        out: &mut DVector<f64>,
    ) -> Option<()> {
        let squarings = self.pade(a)?;
        if squarings > 4 {
            let mut propagator = std::mem::take(&mut self.propagator);
            let result = self.exp_into(a, &mut propagator);
            out.gemv(1.0, &propagator, z, 0.0);
            self.propagator = propagator;
            return result;
        }
        self.apply_after_pade(squarings, z, out);
        Some(())
    }

    /// r(A/2ˢ)^(2ˢ)·z into `out` by 2ˢ products and solves (overwrites `u` with V + U).
    fn apply_after_pade(&mut self, squarings: i32, z: &DVector<f64>, out: &mut DVector<f64>) {
        // u ← V + U (the numerator); `denominator` holds the LU factors of V − U.
        add_scaled(&mut self.u, 1.0, &self.v);
        out.copy_from(z);
        for _ in 0..(1 << squarings) {
            self.vector.gemv(1.0, &self.u, out, 0.0);
            self.denominator.solve(self.vector.as_mut_slice(), 1);
            out.copy_from(&self.vector);
        }
    }

    /// Scales `a` by 2⁻ˢ, forms Uₘ and Vₘ (in `u`, `v`) and the LU factors of V − U (in
    /// `denominator`); returns s. None for non-finite input or a singular V − U.
    fn pade(&mut self, a: &DMatrix<f64>) -> Option<i32> {
        let n = a.nrows();
        if a.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let norm = one_norm(a);
        let (m, squarings) = match THETA.iter().find(|(_, theta)| norm <= *theta) {
            Some(&(m, _)) => (m, 0),
            None => (13, (norm / THETA[4].1).log2().ceil().max(0.0) as i32),
        };
        self.a.copy_from(a);
        if squarings > 0 {
            self.a.scale_mut(0.5f64.powi(squarings));
        }
        let b = pade_coefficients(m);
        gemm(&mut self.a2, 1.0, &self.a, &self.a, 0.0);
        // work = odd polynomial in A² (U = A·work), v = even polynomial.
        self.work.fill(0.0);
        self.v.fill(0.0);
        for i in 0..n {
            self.work[(i, i)] = b[1];
            self.v[(i, i)] = b[0];
        }
        if m == 13 {
            gemm(&mut self.a4, 1.0, &self.a2, &self.a2, 0.0);
            gemm(&mut self.a6, 1.0, &self.a4, &self.a2, 0.0);
            // U = A[A⁶(b₁₃A⁶ + b₁₁A⁴ + b₉A²) + b₇A⁶ + b₅A⁴ + b₃A² + b₁I]
            self.u.copy_from(&self.a6);
            self.u.scale_mut(b[13]);
            add_scaled(&mut self.u, b[11], &self.a4);
            add_scaled(&mut self.u, b[9], &self.a2);
            add_scaled(&mut self.work, b[7], &self.a6);
            add_scaled(&mut self.work, b[5], &self.a4);
            add_scaled(&mut self.work, b[3], &self.a2);
            gemm(&mut self.work, 1.0, &self.a6, &self.u, 1.0);
            // V = A⁶(b₁₂A⁶ + b₁₀A⁴ + b₈A²) + b₆A⁶ + b₄A⁴ + b₂A² + b₀I
            self.u.copy_from(&self.a6);
            self.u.scale_mut(b[12]);
            add_scaled(&mut self.u, b[10], &self.a4);
            add_scaled(&mut self.u, b[8], &self.a2);
            add_scaled(&mut self.v, b[6], &self.a6);
            add_scaled(&mut self.v, b[4], &self.a4);
            add_scaled(&mut self.v, b[2], &self.a2);
            gemm(&mut self.v, 1.0, &self.a6, &self.u, 1.0);
        } else {
            // Powers A², A⁴, … in turn: work = Σ b₂ₖ₊₁A²ᵏ, v = Σ b₂ₖA²ᵏ.
            self.a4.copy_from(&self.a2);
            for k in 1..=m / 2 {
                add_scaled(&mut self.work, b[2 * k + 1], &self.a4);
                add_scaled(&mut self.v, b[2 * k], &self.a4);
                if k < m / 2 {
                    gemm(&mut self.a6, 1.0, &self.a4, &self.a2, 0.0);
                    std::mem::swap(&mut self.a4, &mut self.a6);
                }
            }
        }
        gemm(&mut self.u, 1.0, &self.a, &self.work, 0.0);
        self.work.copy_from(&self.v);
        add_scaled(&mut self.work, -1.0, &self.u);
        self.denominator.factor(&self.work).then_some(squarings)
    }
}

/// y += c·x.
fn add_scaled(y: &mut DMatrix<f64>, c: f64, x: &DMatrix<f64>) {
    y.zip_apply(x, |y, x| *y += c * x);
}

/// Largest column sum of |aᵢⱼ|.
fn one_norm(a: &DMatrix<f64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// bⱼ = (2m−j)! m! / ((2m)! j! (m−j)!), scaled so that bₘ = 1 (Higham 2005, eq. 2.2).
    #[test]
    fn pade_coefficients_match_the_formula() {
        let factorial = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
        for (m, _) in THETA {
            let c = |j: usize| {
                factorial(2 * m - j) * factorial(m)
                    / (factorial(2 * m) * factorial(j) * factorial(m - j))
            };
            let b = pade_coefficients(m);
            assert_eq!(b.len(), m + 1);
            for (j, &bj) in b.iter().enumerate() {
                let expected = c(j) / c(m);
                assert!((bj - expected).abs() <= 1e-15 * expected, "m {m} j {j}");
            }
        }
    }

    /// A rotation generator: exp([[0, w], [−w, 0]]) = [[cos w, sin w], [−sin w, cos w]] for
    /// w across every Padé branch and several squarings.
    #[test]
    fn rotation_closed_form() {
        let mut expm = Expm::new(2);
        let mut out = DMatrix::zeros(2, 2);
        for w in [1e-3, 0.1, 0.5, 1.5, 3.0, 10.0, 100.0] {
            let a = DMatrix::from_row_slice(2, 2, &[0.0, w, -w, 0.0]);
            expm.exp_into(&a, &mut out).expect("finite");
            let exact = DMatrix::from_row_slice(2, 2, &[w.cos(), w.sin(), -w.sin(), w.cos()]);
            // Each squaring can double the rounding error: 1e-15 per unit of w.
            let tol = 4e-16 * (1.0 + w) * 8.0;
            assert!(
                (&out - &exact).amax() < tol,
                "w {w}: {}",
                (&out - &exact).amax()
            );
        }
    }

    /// Random non-normal 12×12 (plain loops) and 40×40 (blocked kernels, [`crate::dense`])
    /// matrices of 1-norm 1e-3 … 40 against nalgebra's `exp` (Higham 2009, an independent
    /// implementation): agreement to 1e-12 relative.
    #[test]
    fn agrees_with_nalgebra() {
        let mut uniform = crate::test_support::uniform(0x2545_f491_4f6c_dd1du64);
        for size in [12, 40] {
            let mut expm = Expm::new(size);
            let mut out = DMatrix::zeros(size, size);
            for target in [1e-3, 1e-2, 0.2, 0.9, 2.0, 5.0, 12.0, 40.0] {
                let mut a = DMatrix::from_fn(size, size, |_, _| uniform());
                a *= target / one_norm(&a);
                expm.exp_into(&a, &mut out).expect("finite");
                let reference = a.clone().exp();
                let scale = reference.amax();
                assert!(
                    (&out - &reference).amax() <= 1e-12 * scale,
                    "{size}×{size}, norm {target}: {:e}",
                    (&out - &reference).amax() / scale
                );
            }
        }
    }

    /// `apply_and_exp` gives `apply`'s vector bit for bit (the response does not change when
    /// the propagator is wanted too) and `exp_into`'s matrix bit for bit, on every branch.
    #[test]
    fn apply_and_exp_is_apply_and_exp_into() {
        let mut uniform = crate::test_support::uniform(0x0fed_cba9_8765_4321u64);
        let (mut one, mut both) = (Expm::new(12), Expm::new(12));
        let (mut matrix, mut propagator) = (DMatrix::zeros(12, 12), DMatrix::zeros(12, 12));
        let (mut applied, mut applied_too) = (DVector::zeros(12), DVector::zeros(12));
        for target in [1e-3, 0.2, 2.0, 5.0, 12.0, 40.0, 200.0] {
            let mut a = DMatrix::from_fn(12, 12, |_, _| uniform());
            a *= target / one_norm(&a);
            let z = DVector::from_fn(12, |_, _| uniform());
            one.exp_into(&a, &mut matrix).expect("finite");
            one.apply(&a, &z, &mut applied).expect("finite");
            both.apply_and_exp(&a, &z, &mut applied_too, &mut propagator)
                .expect("finite");
            assert_eq!(applied, applied_too, "norm {target}");
            assert_eq!(matrix, propagator, "norm {target}");
        }
    }

    /// exp(A)·z applied to the vector equals the matrix exponential times z, over every Padé
    /// branch, 1–3 squarings and the squared-matrix path beyond 4 (norm 200: s = 6).
    #[test]
    fn apply_equals_matrix_times_vector() {
        let mut uniform = crate::test_support::uniform(0x1234_5678_9abc_def1u64);
        let mut expm = Expm::new(12);
        let (mut matrix, mut applied) = (DMatrix::zeros(12, 12), DVector::zeros(12));
        for target in [1e-3, 0.2, 2.0, 5.0, 12.0, 40.0, 200.0] {
            let mut a = DMatrix::from_fn(12, 12, |_, _| uniform());
            a *= target / one_norm(&a);
            let z = DVector::from_fn(12, |_, _| uniform());
            expm.exp_into(&a, &mut matrix).expect("finite");
            expm.apply(&a, &z, &mut applied).expect("finite");
            let expected = &matrix * &z;
            let scale = matrix.amax() * z.amax();
            // Rounding of up to 2⁴ solves against s squarings: 1e-13 of the scale.
            assert!(
                (&applied - &expected).amax() <= 1e-13 * scale,
                "norm {target}: {:e}",
                (&applied - &expected).amax() / scale
            );
        }
    }

    #[test]
    fn non_finite_input_is_refused() {
        let mut expm = Expm::new(2);
        let mut out = DMatrix::zeros(2, 2);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, f64::NAN, 1.0, 0.0]);
        assert!(expm.exp_into(&a, &mut out).is_none());
    }
}
