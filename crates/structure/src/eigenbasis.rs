//! An eigenbasis carried along a slowly changing real matrix A(t) (docs/model.md §4 and §5):
//! refined from the basis of a nearby time by Newton's method instead of solved afresh.
//!
//! With V, V⁻¹ from a nearby time, X = V⁻¹AV is nearly diagonal. To first order the
//! eigenvectors of X are the columns of I + E, Eₖᵢ = Xₖᵢ/(Xᵢᵢ − Xₖₖ) (k ≠ i, Eᵢᵢ = 0), and
//! V ← V(I + E) is one Newton step for the eigenproblem: the off-diagonal part of V⁻¹AV goes
//! from O(‖E‖) to O(‖E‖²) relative to the gaps (quadratic convergence; the Jacobi-like
//! iteration of Davies & Modi 1986 and of Ogita & Aishima 2018 for the symmetric case). Each
//! step costs a few products and one LU, against a full Hessenberg–QR solve: at 2n = 40
//! about a fifth of it. Where two eigenvalues are close (a coalescence, a divergence's real
//! pair) E is not small and the caller solves afresh.

use crate::dense::gemm;
use crate::error::StructureError;
use crate::modal::eigen_general;
use faer::linalg::solvers::{PartialPivLu, SolveCore};
use faer::{Accum, Conj, MatMut, MatRef, Par};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

/// Largest correction max|Eₖᵢ| a refinement starts from; beyond it Newton's method is not
/// reliably in its quadratic range and the basis is solved afresh.
pub const MAX_CORRECTION: f64 = 1e-2;

/// An eigenbasis A ≈ V diag(λ) V⁻¹ with unit-norm columns, and the buffers of its refinement.
#[derive(Clone)]
pub struct Eigenbasis {
    /// The eigenvalues λᵢ (diag of V⁻¹AV at the last transform).
    pub values: Vec<C64>,
    /// V, columns of unit 2-norm.
    pub v: DMatrix<C64>,
    /// V⁻¹ (from the LU factors of V).
    pub v_inverse: DMatrix<C64>,
    /// X = V⁻¹AV of the last transform.
    pub x: DMatrix<C64>,
    work: DMatrix<C64>,
    real: DMatrix<C64>,
    /// Re V, Im V and A·Re V, A·Im V.
    v_parts: (DMatrix<f64>, DMatrix<f64>),
    av_parts: (DMatrix<f64>, DMatrix<f64>),
}

impl Eigenbasis {
    /// The eigenbasis of `a` by a full eigen-solve; `t_s` names the time in errors.
    pub fn solve(a: &DMatrix<f64>, t_s: f64) -> Result<Self, StructureError> {
        let (values, vectors) = eigen_general(a, t_s)?;
        Self::from_pairs(&values, &vectors, t_s)
    }

    /// The eigenbasis of the eigenpairs (λᵢ, vᵢ), unit vectors; Err when V is singular.
    pub fn from_pairs(
        values: &[C64],
        vectors: &[DVector<C64>],
        t_s: f64,
    ) -> Result<Self, StructureError> {
        let size = values.len();
        let zero = || DMatrix::from_element(size, size, C64::new(0.0, 0.0));
        let mut basis = Self {
            values: values.to_vec(),
            v: zero(),
            v_inverse: zero(),
            x: zero(),
            work: zero(),
            real: zero(),
            v_parts: (DMatrix::zeros(size, size), DMatrix::zeros(size, size)),
            av_parts: (DMatrix::zeros(size, size), DMatrix::zeros(size, size)),
        };
        for (j, vector) in vectors.iter().enumerate() {
            basis.v.column_mut(j).copy_from(vector);
        }
        basis.invert(t_s)?;
        Ok(basis)
    }

    /// κ₁(V) = ‖V‖₁‖V⁻¹‖₁ (with |Re| + |Im| for the modulus: within √2 of it).
    pub fn condition(&self) -> f64 {
        one_norm(&self.v) * one_norm(&self.v_inverse)
    }

    /// X = V⁻¹AV into `x`, and its diagonal into `values` (AV as two real products).
    pub fn transform(&mut self, a: &DMatrix<f64>) {
        self.v_parts.0.zip_apply(&self.v, |o, z| *o = z.re);
        self.v_parts.1.zip_apply(&self.v, |o, z| *o = z.im);
        gemm(&mut self.av_parts.0, 1.0, a, &self.v_parts.0, 0.0);
        gemm(&mut self.av_parts.1, 1.0, a, &self.v_parts.1, 0.0);
        self.work
            .zip_zip_apply(&self.av_parts.0, &self.av_parts.1, |o, re, im| {
                *o = C64::new(re, im)
            });
        product(&mut self.x, &self.v_inverse, &self.work);
        let size = self.values.len();
        for i in 0..size {
            self.values[i] = self.x[(i, i)];
        }
    }

    /// One Newton step from the last [`Self::transform`]: V ← V(I + E), columns renormalised,
    /// and V⁻¹ anew. Returns max|Eₖᵢ|, or None (the basis unchanged) when it exceeds
    /// [`MAX_CORRECTION`], two diagonal entries of X are equal (a repeated eigenvalue) or V
    /// became singular.
    pub fn newton_step(&mut self) -> Option<f64> {
        let size = self.values.len();
        let mut largest: f64 = 0.0;
        // E into `work` (the gaps from the diagonal of X).
        for i in 0..size {
            for k in 0..size {
                let e = if k == i {
                    C64::new(0.0, 0.0)
                } else {
                    self.x[(k, i)] / (self.x[(i, i)] - self.x[(k, k)])
                };
                if !(e.re.is_finite() && e.im.is_finite()) {
                    // A repeated eigenvalue (0/0 or x/0): no Newton step from here.
                    return None;
                }
                largest = largest.max(e.l1_norm());
                self.work[(k, i)] = e;
            }
        }
        if !(largest.is_finite() && largest <= MAX_CORRECTION) {
            return None;
        }
        // V + V·E into `real`, its inverse into `work` (E is used up), kept only if regular.
        product(&mut self.real, &self.v, &self.work);
        self.real += &self.v;
        for mut column in self.real.column_iter_mut() {
            let norm = column.norm();
            column.unscale_mut(norm);
        }
        if !inverse_into(&self.real, &mut self.work) {
            return None;
        }
        std::mem::swap(&mut self.v, &mut self.real);
        std::mem::swap(&mut self.v_inverse, &mut self.work);
        Some(largest)
    }

    /// Refine to full precision: Newton steps until max|Eₖᵢ| ≤ `tolerance` (at most
    /// `steps`), then the final transform. False when a step is refused or the steps run out
    /// (the caller solves afresh).
    pub fn refine(&mut self, a: &DMatrix<f64>, tolerance: f64, steps: usize) -> bool {
        for _ in 0..steps {
            self.transform(a);
            match self.newton_step() {
                None => return false,
                Some(correction) if correction <= tolerance => {
                    self.transform(a);
                    return true;
                }
                Some(_) => {}
            }
        }
        false
    }

    /// V⁻¹ from the LU factors of V.
    fn invert(&mut self, t_s: f64) -> Result<(), StructureError> {
        if inverse_into(&self.v, &mut self.v_inverse) {
            Ok(())
        } else {
            Err(StructureError::Numerical {
                t_s,
                message: "eigenvector matrix is singular".into(),
            })
        }
    }
}

/// `v`⁻¹ into `out` from the LU factors of `v`; false when it is not finite (`v` singular).
fn inverse_into(v: &DMatrix<C64>, out: &mut DMatrix<C64>) -> bool {
    out.fill_with_identity();
    let lu = PartialPivLu::new(view(v));
    lu.solve_in_place_with_conj(Conj::No, view_mut(out));
    out.iter().all(|z| z.re.is_finite() && z.im.is_finite())
}

/// out ← a·b (complex, faer's kernel).
pub fn product(out: &mut DMatrix<C64>, a: &DMatrix<C64>, b: &DMatrix<C64>) {
    faer::linalg::matmul::matmul(
        view_mut(out),
        Accum::Replace,
        view(a),
        view(b),
        C64::new(1.0, 0.0),
        Par::Seq,
    );
}

/// Largest column sum of |Re aᵢⱼ| + |Im aᵢⱼ| (≥ ‖a‖₁, within √2 of it; no hypot).
pub fn one_norm(a: &DMatrix<C64>) -> f64 {
    a.column_iter()
        .map(|column| column.iter().map(|z| z.l1_norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

fn view(m: &DMatrix<C64>) -> MatRef<'_, C64> {
    MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

fn view_mut(m: &mut DMatrix<C64>) -> MatMut<'_, C64> {
    let (rows, columns) = m.shape();
    MatMut::from_column_major_slice_mut(m.as_mut_slice(), rows, columns)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A(t) = A₀ + tA₁ with random A₀, A₁ (real, 16×16).
    fn drifting(seed: u64) -> impl Fn(f64) -> DMatrix<f64> {
        let mut uniform = crate::test_support::uniform(seed);
        let a0 = DMatrix::from_fn(16, 16, |_, _| uniform() - 0.5);
        let a1 = DMatrix::from_fn(16, 16, |_, _| uniform() - 0.5);
        move |t| &a0 + &a1 * t
    }

    /// The refined basis of A(t + δ) from that of A(t) (δ = 1e-4: a first correction of about
    /// 4e-3, the random matrix's eigenvalues being close) has the direct solve's eigenvalues to
    /// rounding, residuals ‖AV − VΛ‖ at rounding, and the error of each Newton step is about
    /// the square of the one before.
    #[test]
    fn refinement_converges_quadratically_to_the_direct_solve() {
        let a = drifting(0x3e);
        let mut basis = Eigenbasis::solve(&a(0.0), 0.0).expect("solve");
        let target = a(1e-4);
        let mut corrections = Vec::new();
        for _ in 0..4 {
            basis.transform(&target);
            let correction = basis.newton_step();
            corrections.push(correction.unwrap_or_else(|| panic!("{corrections:?}")));
        }
        assert!(corrections[0] > 1e-4, "{corrections:?}");
        for pair in corrections.windows(2) {
            assert!(pair[1] < 10.0 * pair[0].powi(2) + 1e-14, "{corrections:?}");
        }
        assert!(corrections[3] < 1e-13, "{corrections:?}");
        basis.transform(&target);
        let (direct, _) = eigen_general(&target, 0.0).expect("solve");
        for value in &basis.values {
            let nearest = direct
                .iter()
                .map(|d| (d - value).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-12, "{value}: {nearest}");
        }
        let complex = target.map(|x| C64::new(x, 0.0));
        let residual =
            &complex * &basis.v - &basis.v * DMatrix::from_diagonal(&basis.values.clone().into());
        assert!(residual.norm() < 1e-12, "{}", residual.norm());
    }

    /// A correction beyond [`MAX_CORRECTION`] (a far-away basis) is refused and leaves the
    /// basis as it was.
    #[test]
    fn a_far_basis_is_refused() {
        let a = drifting(0x3f);
        let mut basis = Eigenbasis::solve(&a(0.0), 0.0).expect("solve");
        let before = basis.v.clone();
        basis.transform(&a(1.0));
        assert!(basis.newton_step().is_none());
        assert_eq!(basis.v, before);
        assert!(!basis.refine(&a(1.0), 1e-13, 4));
    }
}
