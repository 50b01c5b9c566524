//! Dense kernels chosen by size (product, SPD solve, LU): plain loops up to
//! [`PLAIN_LOOPS_UP_TO`], where the packed and blocked kernels' set-up costs more than the
//! arithmetic; matrixmultiply's packed product and faer's blocked factorisations above. The boost's exponential (`examples/cost_breakdown.rs`,
//! this 2-core machine): 40×40 65 µs against 249 µs with loops only, 80×80 370 µs against
//! 1786 µs. Above the threshold results differ from the loops' by rounding only.

use nalgebra::DMatrix;

/// Largest matrix size for the plain-loop product and LU; the packed and blocked kernels'
/// set-up costs more below it (12×12: the default boost's state). Above, the results differ
/// from the loops' by rounding only.
pub const PLAIN_LOOPS_UP_TO: usize = 12;

/// out ← α·a·b + β·out. Up to [`PLAIN_LOOPS_UP_TO`] rows plain loops, contiguous in the inner
/// one, no packing buffers (matrixmultiply's set-up costs more than a 12×12 product); above
/// it nalgebra's `gemm` (matrixmultiply).
pub fn gemm(out: &mut DMatrix<f64>, alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, beta: f64) {
    let (m, k) = a.shape();
    let n = b.ncols();
    assert!(b.nrows() == k && out.shape() == (m, n), "gemm: shapes");
    if m > PLAIN_LOOPS_UP_TO {
        out.gemm(alpha, a, b, beta);
        return;
    }
    let (a, b) = (a.as_slice(), b.as_slice());
    for (j, column) in out.as_mut_slice().chunks_exact_mut(m).enumerate() {
        if beta == 0.0 {
            column.fill(0.0);
        } else if beta != 1.0 {
            column.iter_mut().for_each(|x| *x *= beta);
        }
        for p in 0..k {
            let scale = alpha * b[j * k + p];
            for (o, x) in column.iter_mut().zip(&a[p * m..(p + 1) * m]) {
                *o += scale * x;
            }
        }
    }
}

/// `rhs` ← M⁻¹·`rhs` for a symmetric positive definite `m` (Cholesky; only its lower triangle
/// is read above [`PLAIN_LOOPS_UP_TO`]). False when `m` is not positive definite.
pub fn solve_spd_in_place(m: &DMatrix<f64>, rhs: &mut DMatrix<f64>) -> bool {
    let n = m.nrows();
    if n <= PLAIN_LOOPS_UP_TO {
        return match m.clone().cholesky() {
            Some(chol) => {
                chol.solve_mut(rhs);
                true
            }
            None => false,
        };
    }
    use faer::linalg::solvers::SolveCore;
    let matrix = faer::MatRef::from_column_major_slice(m.as_slice(), n, n);
    let Ok(llt) = faer::linalg::solvers::Llt::new(matrix, faer::Side::Lower) else {
        return false;
    };
    let columns = rhs.ncols();
    llt.solve_in_place_with_conj(
        faer::Conj::No,
        faer::MatMut::from_column_major_slice_mut(rhs.as_mut_slice(), n, columns),
    );
    true
}

/// The LU factors of a square matrix with partial pivoting, for repeated solves: plain loops
/// in reused buffers up to [`PLAIN_LOOPS_UP_TO`], faer's blocked factorisation above.
pub struct Lu {
    factors: DMatrix<f64>,
    pivots: Vec<usize>,
    blocked: Option<faer::linalg::solvers::PartialPivLu<f64>>,
}

impl Lu {
    /// Buffers for `size`×`size` matrices.
    pub fn new(size: usize) -> Self {
        Self {
            factors: DMatrix::zeros(size, size),
            pivots: vec![0; size],
            blocked: None,
        }
    }

    /// Factor `a`; false when a pivot is zero or not finite (singular or non-finite `a`).
    pub fn factor(&mut self, a: &DMatrix<f64>) -> bool {
        let n = a.nrows();
        if n <= PLAIN_LOOPS_UP_TO {
            self.blocked = None;
            self.factors.copy_from(a);
            return lu_in_place(&mut self.factors, &mut self.pivots);
        }
        let lu = faer::linalg::solvers::PartialPivLu::new(faer::MatRef::from_column_major_slice(
            a.as_slice(),
            n,
            n,
        ));
        let u = lu.U();
        let regular = (0..n).all(|i| u[(i, i)] != 0.0 && u[(i, i)].is_finite());
        self.blocked = Some(lu);
        regular
    }

    /// The `columns` columns of `x` (column-major) ← A⁻¹x, with the factors of [`Self::factor`].
    pub fn solve(&self, x: &mut [f64], columns: usize) {
        let rows = self.pivots.len();
        match &self.blocked {
            Some(lu) => {
                use faer::linalg::solvers::SolveCore;
                lu.solve_in_place_with_conj(
                    faer::Conj::No,
                    faer::MatMut::from_column_major_slice_mut(x, rows, columns),
                );
            }
            None => {
                for column in x.chunks_exact_mut(rows) {
                    lu_solve(&self.factors, &self.pivots, column);
                }
            }
        }
    }
}

/// LU factorisation with partial pivoting in place (L unit lower, U upper); false if singular.
fn lu_in_place(a: &mut DMatrix<f64>, pivots: &mut [usize]) -> bool {
    let n = a.nrows();
    for k in 0..n {
        let (p, largest) = (k..n)
            .map(|i| (i, a[(i, k)].abs()))
            .fold((k, -1.0), |best, x| if x.1 > best.1 { x } else { best });
        if largest == 0.0 || !largest.is_finite() {
            return false;
        }
        pivots[k] = p;
        if p != k {
            a.swap_rows(p, k);
        }
        let pivot = a[(k, k)];
        for i in k + 1..n {
            a[(i, k)] /= pivot;
        }
        for j in k + 1..n {
            let factor = a[(k, j)];
            if factor != 0.0 {
                for i in k + 1..n {
                    a[(i, j)] -= a[(i, k)] * factor;
                }
            }
        }
    }
    true
}

/// x ← (LU)⁻¹ P x with the factors of [`lu_in_place`].
fn lu_solve(lu: &DMatrix<f64>, pivots: &[usize], x: &mut [f64]) {
    let n = lu.nrows();
    for (k, &p) in pivots.iter().enumerate() {
        x.swap(k, p);
    }
    for j in 0..n {
        let xj = x[j];
        for i in j + 1..n {
            x[i] -= lu[(i, j)] * xj;
        }
    }
    for j in (0..n).rev() {
        x[j] /= lu[(j, j)];
        let xj = x[j];
        for i in 0..j {
            x[i] -= lu[(i, j)] * xj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both paths against nalgebra's product: a 5×3 by 3×4 (loops) and a 30×20 by 20×7
    /// (matrixmultiply), with α and β.
    #[test]
    fn gemm_equals_nalgebra() {
        for (m, k, n) in [(5, 3, 4), (30, 20, 7)] {
            let a = DMatrix::from_fn(m, k, |i, j| (i * 3 + j) as f64 - 4.0);
            let b = DMatrix::from_fn(k, n, |i, j| 1.0 / (1.0 + i as f64 + j as f64));
            let mut out = DMatrix::from_element(m, n, 2.0);
            gemm(&mut out, 1.5, &a, &b, 0.5);
            let expected = &a * &b * 1.5 + DMatrix::from_element(m, n, 1.0);
            assert!(
                (&out - &expected).amax() < 1e-12 * expected.amax(),
                "{m}×{k}·{k}×{n}"
            );
        }
    }

    /// Both paths: M·(M⁻¹B) = B for a positive definite M, and false for an indefinite one.
    #[test]
    fn spd_solve_inverts_and_refuses_indefinite() {
        for n in [6, 20] {
            let g = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
            let m = &g * g.transpose() + DMatrix::identity(n, n) * n as f64;
            let b = DMatrix::from_fn(n, 2 * n, |i, j| (i + 2 * j) as f64);
            let mut x = b.clone();
            assert!(solve_spd_in_place(&m, &mut x));
            assert!((&m * &x - &b).amax() < 1e-10 * b.amax(), "n = {n}");
            let mut indefinite = m.clone();
            indefinite[(n - 1, n - 1)] = -1e3;
            assert!(!solve_spd_in_place(&indefinite, &mut x.clone()), "n = {n}");
        }
    }
}
