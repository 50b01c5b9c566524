//! An eigenbasis carried along a slowly changing real matrix A(t) (docs/model.md §4 and §5):
//! refined from the basis of a nearby time by Newton's method instead of solved afresh, and
//! held in real arithmetic.
//!
//! **The real form.** A is real, so its eigenvalues are real or come in conjugate pairs
//! λ = σ + iω, λ̄ with eigenvectors w, w̄. The basis keeps the real matrix V_r whose columns are
//! v for a real λ and Re w, Im w for a pair; the complex eigenvector matrix is V = V_r T with T
//! block diagonal, T = [1] for a real λ and [[1, 1], [i, −i]] for a pair. Every similarity
//! V⁻¹MV = T⁻¹(V_r⁻¹MV_r)T of a real M is then real products plus an O(n²) change of frame
//! ([`Eigenbasis::to_complex`], and back by [`Eigenbasis::to_real`]): a quarter of the
//! arithmetic of complex products, and λ, λ̄ stay exactly conjugate.
//!
//! **The refinement.** With V from a nearby time, X = V⁻¹AV is nearly diagonal. To first
//! order the eigenvectors of X are the columns of I + E, Eₖᵢ = Xₖᵢ/(Xᵢᵢ − Xₖₖ) (k ≠ i,
//! Eᵢᵢ = 0), and V ← V(I + E) is one Newton step for the eigenproblem: the off-diagonal part of
//! V⁻¹AV goes from O(‖E‖) to O(‖E‖²) relative to the gaps (quadratic convergence; the
//! Jacobi-like iteration of Davies & Modi 1986 and of Ogita & Aishima 2018 for the symmetric
//! case). E of a real A has Eₖ̄ᵢ̄ = conj Eₖᵢ (k̄: the partner of k), so V_r ← V_r(I + TET⁻¹) is
//! real. Each step costs a few real products and one LU, against a full Hessenberg–QR solve.
//! Where two eigenvalues are close (a coalescence, a divergence's real pair) E is not small and
//! the caller solves afresh.

use crate::dense::{Lu, gemm};
use crate::eigen::eigen_general;
use crate::error::{NumericalKind, StructureError};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

/// Largest correction max|Eₖᵢ| a refinement starts from; beyond it Newton's method is not
/// reliably in its quadratic range and the basis is solved afresh.
pub const MAX_CORRECTION: f64 = 1e-2;

/// One diagonal block of the real form, by its first column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Block {
    /// A real eigenvalue: one real column.
    Real(usize),
    /// λ (Im λ > 0) and λ̄: the columns Re w, Im w.
    Pair(usize),
}

impl Block {
    /// Its first column and its width.
    fn columns(self) -> (usize, usize) {
        match self {
            Self::Real(j) => (j, 1),
            Self::Pair(j) => (j, 2),
        }
    }
}

/// An eigenbasis A ≈ V diag(λ) V⁻¹, V = V_r T, with eigenvectors of unit 2-norm, and the
/// buffers of its refinement.
#[derive(Clone)]
pub struct Eigenbasis {
    /// The eigenvalues λᵢ (diag of V⁻¹AV at the last transform): a pair as λ, λ̄ in its two
    /// columns.
    pub values: Vec<C64>,
    /// V_r (real; ‖v‖ = 1 for a real column, ‖Re w‖² + ‖Im w‖² = 1 for a pair).
    pub v: DMatrix<f64>,
    /// V_r⁻¹ (from the LU factors of V_r).
    pub v_inverse: DMatrix<f64>,
    /// X_r = V_r⁻¹AV_r of the last transform (X = T⁻¹X_rT).
    pub x: DMatrix<f64>,
    blocks: Vec<Block>,
    /// k̄ of each column k: λₖ̄ = conj λₖ (k itself for a real λ).
    partners: Vec<usize>,
    work: DMatrix<f64>,
    next: DMatrix<f64>,
    next_inverse: DMatrix<f64>,
    complex: DMatrix<C64>,
    /// The diagonal of X in the complex frame (the Newton step's gaps).
    diagonal: Vec<C64>,
    lu: Lu,
}

impl Eigenbasis {
    /// The eigenbasis of `a` by a full eigen-solve; `t_s` names the time in errors.
    pub fn solve(a: &DMatrix<f64>, t_s: f64) -> Result<Self, StructureError> {
        let (values, vectors) = eigen_general(a, t_s)?;
        Self::from_pairs(&values, &vectors, t_s)
    }

    /// The eigenbasis of the eigenpairs (λᵢ, vᵢ) of a real matrix, unit vectors: a real λ
    /// (Im λ = 0) with a real vector up to a phase, each λ with Im λ > 0 with its conjugate
    /// (whose own pair is not used). Err when they are not of that form or V is singular.
    pub fn from_pairs(
        values: &[C64],
        vectors: &[DVector<C64>],
        t_s: f64,
    ) -> Result<Self, StructureError> {
        let size = values.len();
        let failed =
            |message: &str| StructureError::numerical(t_s, NumericalKind::EigenSolve, message);
        let mut v = DMatrix::zeros(size, size);
        let (mut blocks, mut ordered) = (Vec::new(), Vec::with_capacity(size));
        let unpaired = "eigenpairs are not the real and conjugate pairs of a real matrix";
        for (value, vector) in values.iter().zip(vectors) {
            let column = ordered.len();
            let block = if value.im > 0.0 {
                Block::Pair(column)
            } else if value.im == 0.0 {
                Block::Real(column)
            } else {
                continue; // a conjugate: its pair's block holds it
            };
            if column + block.columns().1 > size {
                return Err(failed(unpaired));
            }
            match block {
                Block::Pair(_) => {
                    let norm = vector.norm();
                    for (i, z) in vector.iter().enumerate() {
                        v[(i, column)] = z.re / norm;
                        v[(i, column + 1)] = z.im / norm;
                    }
                    ordered.extend([*value, value.conj()]);
                }
                Block::Real(_) => {
                    // The phase of the largest component, taken out.
                    let largest = vector.iter().copied().fold(C64::new(0.0, 0.0), |m, z| {
                        if z.norm() > m.norm() { z } else { m }
                    });
                    let phase = largest.conj() / largest.norm();
                    let real = vector.map(|z| (z * phase).re);
                    v.column_mut(column).copy_from(&(&real / real.norm()));
                    ordered.push(*value);
                }
            }
            blocks.push(block);
        }
        // Each pair takes two columns for one value, skipping its conjugate: the columns are
        // filled exactly only if every pair had one.
        if ordered.len() != size {
            return Err(failed(unpaired));
        }
        let mut partners: Vec<usize> = (0..size).collect();
        for &block in &blocks {
            if let Block::Pair(j) = block {
                partners.swap(j, j + 1);
            }
        }
        let mut basis = Self {
            values: ordered,
            partners,
            v_inverse: DMatrix::zeros(size, size),
            x: DMatrix::zeros(size, size),
            blocks,
            work: DMatrix::zeros(size, size),
            next: DMatrix::zeros(size, size),
            next_inverse: DMatrix::zeros(size, size),
            complex: DMatrix::from_element(size, size, C64::new(0.0, 0.0)),
            diagonal: Vec::with_capacity(size),
            lu: Lu::new(size),
            v,
        };
        if !basis.lu.inverse(&basis.v, &mut basis.v_inverse) {
            return Err(failed("eigenvector matrix is singular"));
        }
        Ok(basis)
    }

    /// κ₁(V) = ‖V‖₁‖V⁻¹‖₁ of the complex V (with |Re| + |Im| for the modulus: within √2 of
    /// it). A pair's column of V has the entries of both its real columns, and the rows of V⁻¹
    /// for a pair are ½(r ∓ i r′), so ‖V⁻¹‖₁ = ‖V_r⁻¹‖₁.
    pub fn condition(&self) -> f64 {
        let size = self.values.len();
        let column_sum = |c: &[f64]| c.iter().map(|x| x.abs()).sum::<f64>();
        let v = self.v.as_slice();
        let v_norm = self
            .blocks
            .iter()
            .map(|&block| {
                let (j, width) = block.columns();
                column_sum(&v[j * size..(j + width) * size])
            })
            .fold(0.0, f64::max);
        let inverse_norm = self
            .v_inverse
            .as_slice()
            .chunks_exact(size)
            .map(column_sum)
            .fold(0.0, f64::max);
        v_norm * inverse_norm
    }

    /// X_r = V_r⁻¹AV_r into `x`, and the eigenvalues (diag of X = T⁻¹X_rT) into `values`.
    pub fn transform(&mut self, a: &DMatrix<f64>) {
        gemm(&mut self.work, 1.0, a, &self.v, 0.0);
        gemm(&mut self.x, 1.0, &self.v_inverse, &self.work, 0.0);
        for &block in &self.blocks {
            match block {
                Block::Real(j) => self.values[j] = C64::new(self.x[(j, j)], 0.0),
                Block::Pair(j) => {
                    // ½[1, −i] X [1; i] for the block [[p, q], [r, s]].
                    let (p, q) = (self.x[(j, j)], self.x[(j, j + 1)]);
                    let (r, s) = (self.x[(j + 1, j)], self.x[(j + 1, j + 1)]);
                    let value = C64::new(0.5 * (p + s), 0.5 * (q - r));
                    self.values[j] = value;
                    self.values[j + 1] = value.conj();
                }
            }
        }
    }

    /// One Newton step from the last [`Self::transform`]: V ← V(I + E), eigenvectors
    /// renormalised, and V⁻¹ anew. Returns max|Eₖᵢ| (|Re| + |Im|), or None (the basis
    /// unchanged) when it exceeds [`MAX_CORRECTION`], two diagonal entries of X are equal (a
    /// repeated eigenvalue) or V became singular.
    pub fn newton_step(&mut self) -> Option<f64> {
        self.newton_step_within(MAX_CORRECTION)
    }

    /// [`Self::newton_step`], refused beyond max|Eₖᵢ| = `max_correction`.
    pub(crate) fn newton_step_within(&mut self, max_correction: f64) -> Option<f64> {
        let size = self.values.len();
        let mut x = std::mem::take(&mut self.complex);
        self.to_complex(&self.x, &mut x);
        let mut largest: f64 = 0.0;
        // E in place of X (the gaps from the diagonal of X, taken first), the columns i ≤ ī
        // computed and their partners' as conjugates (Eₖ̄ᵢ̄ = conj Eₖᵢ).
        let mut diagonal = std::mem::take(&mut self.diagonal);
        diagonal.clear();
        diagonal.extend((0..size).map(|i| x[(i, i)]));
        for (i, i_bar) in self.leading() {
            for k in 0..size {
                let e = if k == i {
                    C64::new(0.0, 0.0)
                } else {
                    x[(k, i)] / (diagonal[i] - diagonal[k])
                };
                largest = largest.max(e.l1_norm());
                x[(k, i)] = e;
                if i_bar != i {
                    x[(self.partners[k], i_bar)] = e.conj();
                }
            }
        }
        self.diagonal = diagonal;
        // A NaN (a repeated eigenvalue: 0/0) fails this too.
        let accepted = largest.is_finite() && largest <= max_correction;
        if accepted {
            // V_r + V_r·E_r into `next`, its inverse into `next_inverse`.
            let mut e = std::mem::take(&mut self.work);
            self.to_real(&mut x, &mut e);
            gemm(&mut self.next, 1.0, &self.v, &e, 0.0);
            self.work = e;
            self.next += &self.v;
        }
        self.complex = x;
        if !accepted {
            return None;
        }
        for &block in &self.blocks {
            let (j, width) = block.columns();
            let mut columns = self.next.columns_mut(j, width);
            let norm = columns.norm();
            columns.unscale_mut(norm);
        }
        if !self.lu.inverse(&self.next, &mut self.next_inverse) {
            return None;
        }
        std::mem::swap(&mut self.v, &mut self.next);
        std::mem::swap(&mut self.v_inverse, &mut self.next_inverse);
        Some(largest)
    }

    /// Refine to full precision: Newton steps from a first correction of at most
    /// `max_correction` until max|Eₖᵢ| ≤ `tolerance` (at most `steps`), then the final
    /// transform. False when a step is refused or the steps run out (the caller solves
    /// afresh); convergence is checked, so a first correction beyond Newton's quadratic range
    /// costs steps, not accuracy.
    pub fn refine(
        &mut self,
        a: &DMatrix<f64>,
        max_correction: f64,
        tolerance: f64,
        steps: usize,
    ) -> bool {
        for _ in 0..steps {
            self.transform(a);
            match self.newton_step_within(max_correction) {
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

    /// k̄ of each index k, λₖ̄ = conj λₖ: a matrix M of the complex frame that comes from a
    /// real one has Mₖ̄ᵢ̄ = conj Mₖᵢ.
    pub fn partners(&self) -> &[usize] {
        &self.partners
    }

    /// (k, k̄) for each k ≤ k̄: one index of each pair and every real one. A matrix of the
    /// complex frame from a real one is given by these rows (or columns) and their conjugates.
    pub fn leading(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.partners
            .iter()
            .copied()
            .enumerate()
            .filter(|&(k, k_bar)| k <= k_bar)
    }

    /// The first `rows` entries of eigenvector k (column k of V = V_r T): column k of V_r
    /// for a real λ, Re w + i Im w from the pair's two columns, or its conjugate for the
    /// pair's second member.
    pub fn vector_rows(&self, k: usize, rows: usize) -> DVector<C64> {
        let v = &self.v;
        match self.partners[k] {
            k_bar if k_bar == k => DVector::from_fn(rows, |i, _| C64::new(v[(i, k)], 0.0)),
            k_bar if k_bar == k + 1 => {
                DVector::from_fn(rows, |i, _| C64::new(v[(i, k)], v[(i, k + 1)]))
            }
            _ => DVector::from_fn(rows, |i, _| C64::new(v[(i, k - 1)], -v[(i, k)])),
        }
    }

    /// The complex frame of a real-frame matrix: `out` ← T⁻¹·`m`·T (O(n²)).
    pub fn to_complex(&self, m: &DMatrix<f64>, out: &mut DMatrix<C64>) {
        let size = m.nrows();
        // m·T: a pair's columns (a, b) become a + ib, a − ib.
        for &block in &self.blocks {
            match block {
                Block::Real(j) => {
                    for i in 0..size {
                        out[(i, j)] = C64::new(m[(i, j)], 0.0);
                    }
                }
                Block::Pair(j) => {
                    for i in 0..size {
                        let (re, im) = (m[(i, j)], m[(i, j + 1)]);
                        out[(i, j)] = C64::new(re, im);
                        out[(i, j + 1)] = C64::new(re, -im);
                    }
                }
            }
        }
        // T⁻¹·: a pair's rows (p, q) become ½(p − iq), ½(p + iq).
        for &block in &self.blocks {
            if let Block::Pair(i) = block {
                for j in 0..size {
                    let (p, q) = (out[(i, j)], out[(i + 1, j)]);
                    let iq = C64::new(-q.im, q.re);
                    out[(i, j)] = (p - iq) * 0.5;
                    out[(i + 1, j)] = (p + iq) * 0.5;
                }
            }
        }
    }

    /// The real frame of a complex-frame matrix with the conjugate symmetry of a real one
    /// (Cₖ̄ᵢ̄ = conj Cₖᵢ): `out` ← Re(T·`c`·T⁻¹) (O(n²); the imaginary part is rounding).
    /// `c` is overwritten.
    pub fn to_real(&self, c: &mut DMatrix<C64>, out: &mut DMatrix<f64>) {
        let size = c.nrows();
        // ·T⁻¹: a pair's columns (a, b) become ½(a + b), ½i(b − a).
        for &block in &self.blocks {
            if let Block::Pair(j) = block {
                for i in 0..size {
                    let (a, b) = (c[(i, j)], c[(i, j + 1)]);
                    let d = (b - a) * 0.5;
                    c[(i, j)] = (a + b) * 0.5;
                    c[(i, j + 1)] = C64::new(-d.im, d.re);
                }
            }
        }
        // T·: a pair's rows (p, q) become p + q, i(p − q); only the real parts are kept.
        for &block in &self.blocks {
            match block {
                Block::Real(i) => {
                    for j in 0..size {
                        out[(i, j)] = c[(i, j)].re;
                    }
                }
                Block::Pair(i) => {
                    for j in 0..size {
                        let (p, q) = (c[(i, j)], c[(i + 1, j)]);
                        out[(i, j)] = p.re + q.re;
                        out[(i + 1, j)] = q.im - p.im;
                    }
                }
            }
        }
    }
}

/// Largest column sum of |Re aᵢⱼ| + |Im aᵢⱼ| (≥ ‖a‖₁, within √2 of it; no hypot).
pub fn one_norm(a: &DMatrix<C64>) -> f64 {
    a.column_iter()
        .map(|column| column.iter().map(|z| z.l1_norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::drifting;

    /// The complex V of the basis, its columns from [`Eigenbasis::vector_rows`].
    fn complex_v(basis: &Eigenbasis) -> DMatrix<C64> {
        let size = basis.values.len();
        let columns: Vec<DVector<C64>> = (0..size).map(|k| basis.vector_rows(k, size)).collect();
        DMatrix::from_columns(&columns)
    }

    /// The refined basis of A(t + δ) from that of A(t) (δ = 1e-4: a first correction of about
    /// 4e-3, the random matrix's eigenvalues being close) has the direct solve's eigenvalues to
    /// rounding, residuals ‖AV − VΛ‖ at rounding, and the error of each Newton step is about
    /// the square of the one before.
    #[test]
    fn refinement_converges_quadratically_to_the_direct_solve() {
        let a = drifting(0x3e, 16);
        let mut basis = Eigenbasis::solve(&a(0.0), 0.0).expect("solve");
        assert!(basis.blocks.iter().any(|b| matches!(b, Block::Pair(_))));
        assert!(basis.blocks.iter().any(|b| matches!(b, Block::Real(_))));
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
        let v = complex_v(&basis);
        let complex = target.map(|x| C64::new(x, 0.0));
        let residual = &complex * &v - &v * DMatrix::from_diagonal(&basis.values.clone().into());
        assert!(residual.norm() < 1e-12, "{}", residual.norm());
        for column in v.column_iter() {
            assert!((column.norm() - 1.0).abs() < 1e-14);
        }
    }

    /// A correction beyond [`MAX_CORRECTION`] (a far-away basis) is refused and leaves the
    /// basis as it was.
    #[test]
    fn a_far_basis_is_refused() {
        let a = drifting(0x3f, 16);
        let mut basis = Eigenbasis::solve(&a(0.0), 0.0).expect("solve");
        let before = basis.v.clone();
        basis.transform(&a(1.0));
        assert!(basis.newton_step().is_none());
        assert_eq!(basis.v, before);
        assert!(!basis.refine(&a(1.0), MAX_CORRECTION, 1e-13, 4));
    }

    /// The changes of frame are T⁻¹MT and T M T⁻¹ with the complex V = V_r T: V⁻¹MV (complex
    /// products) equals `to_complex` of V_r⁻¹MV_r (real products), and `to_real` takes it back.
    #[test]
    fn the_real_and_complex_frames_agree() {
        let a = drifting(0x40, 16);
        let basis = Eigenbasis::solve(&a(0.0), 0.0).expect("solve");
        let m = a(0.7);
        let real = &basis.v_inverse * &m * &basis.v;
        let mut complex = DMatrix::from_element(16, 16, C64::new(0.0, 0.0));
        basis.to_complex(&real, &mut complex);
        let v = complex_v(&basis);
        let direct = v.clone().try_inverse().expect("regular") * m.map(|x| C64::new(x, 0.0)) * v;
        assert!((&complex - &direct).norm() < 1e-12 * direct.norm());
        let mut back = DMatrix::zeros(16, 16);
        basis.to_real(&mut complex, &mut back);
        assert!((&back - &real).norm() < 1e-13 * real.norm());
    }

    /// Eigenpairs that are not those of a real matrix (a λ with Im λ > 0 without its
    /// conjugate) are refused.
    #[test]
    fn unpaired_eigenvalues_are_refused() {
        let e =
            |i: usize| DVector::from_fn(2, |k, _| C64::new(if k == i { 1.0 } else { 0.0 }, 0.0));
        let values = [C64::new(0.0, 1.0), C64::new(0.0, 2.0)];
        assert!(Eigenbasis::from_pairs(&values, &[e(0), e(1)], 0.0).is_err());
    }
}
