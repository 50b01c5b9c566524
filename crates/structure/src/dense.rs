//! Dense kernels: faer's product at every size; the SPD solve and LU by plain loops up to
//! [`PLAIN_LOOPS_UP_TO`], where the blocked factorisations' set-up costs more than the
//! arithmetic, and faer's above (the results differ by rounding only).

use nalgebra::DMatrix;

/// Largest matrix size for the plain-loop SPD solve and LU; the blocked kernels' set-up costs
/// more below it (12×12: the default boost's state).
pub const PLAIN_LOOPS_UP_TO: usize = 12;

/// out ← α·a·b + β·out by faer's product: on the 2-core CI machine 1.5× faster than
/// matrixmultiply's at 24×24 to 80×80 (8.2 against 12.3 µs at 40×40) and 2× faster than plain
/// loops at 12×12 (0.52 against 1.10 µs).
pub fn gemm(out: &mut DMatrix<f64>, alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, beta: f64) {
    let (m, k) = a.shape();
    let n = b.ncols();
    assert!(b.nrows() == k && out.shape() == (m, n), "gemm: shapes");
    let accumulate = if beta == 0.0 {
        faer::Accum::Replace
    } else {
        if beta != 1.0 {
            *out *= beta;
        }
        faer::Accum::Add
    };
    faer::linalg::matmul::matmul(
        faer::MatMut::from_column_major_slice_mut(out.as_mut_slice(), m, n),
        accumulate,
        faer::MatRef::from_column_major_slice(a.as_slice(), m, k),
        faer::MatRef::from_column_major_slice(b.as_slice(), k, n),
        alpha,
        faer::Par::Seq,
    );
}

/// `rhs` ← M⁻¹·`rhs` for a symmetric positive definite `m` (Cholesky; only its lower triangle
/// is read). False when `m` is not positive definite.
pub fn solve_spd_in_place(m: &DMatrix<f64>, rhs: &mut DMatrix<f64>) -> bool {
    let n = m.nrows();
    if n <= PLAIN_LOOPS_UP_TO
        && let Some(solved) = small_spd_solve(m, rhs)
    {
        return solved;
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

/// [`solve_spd_in_place`] for n ≤ [`PLAIN_LOOPS_UP_TO`] and at most 2n right-hand sides:
/// the Cholesky factor L (M = LLᵀ, from M's lower triangle) and the right-hand sides by rows
/// on the stack, so that Ly = B and Lᵀx = y run as row operations over all the right-hand
/// sides at once (contiguous rows of length m instead of n·m short dot products). None when
/// the sizes do not fit.
fn small_spd_solve(m: &DMatrix<f64>, rhs: &mut DMatrix<f64>) -> Option<bool> {
    const SIZE: usize = PLAIN_LOOPS_UP_TO;
    let (n, columns) = rhs.shape();
    if n > SIZE || columns > 2 * SIZE {
        return None;
    }
    let a = m.as_slice();
    // L column by column (l[j·n + i] = Lᵢⱼ, i ≥ j): Lᵢⱼ = (Mᵢⱼ − Σₖ<ⱼ LᵢₖLⱼₖ)/Lⱼⱼ, as
    // right-looking updates of the trailing lower triangle.
    let mut l = [0.0; SIZE * SIZE];
    l[..n * n].copy_from_slice(a);
    for j in 0..n {
        let d = l[j * n + j];
        if !(d > 0.0 && d.is_finite()) {
            return Some(false);
        }
        let diagonal = d.sqrt();
        l[j * n + j] = diagonal;
        l[j * n + j + 1..(j + 1) * n]
            .iter_mut()
            .for_each(|x| *x /= diagonal);
        let (done, rest) = l.split_at_mut((j + 1) * n);
        let column_j = &done[j * n..(j + 1) * n];
        for k in j + 1..n {
            let factor = column_j[k];
            let target = &mut rest[(k - j - 1) * n..(k - j) * n];
            subtract_scaled(&mut target[k..], factor, &column_j[k..]);
        }
    }
    // B by rows: rows[i·columns + c] = B(i, c).
    let mut rows = [0.0; SIZE * 2 * SIZE];
    let x = rhs.as_mut_slice();
    for c in 0..columns {
        for i in 0..n {
            rows[i * columns + c] = x[c * n + i];
        }
    }
    // Forward: row i ← (row i − Σₖ<ᵢ Lᵢₖ row k)/Lᵢᵢ, done as row i / Lᵢᵢ, then row k ← row k −
    // Lₖᵢ row i for k > i.
    for i in 0..n {
        let (done, rest) = rows.split_at_mut((i + 1) * columns);
        let row_i = &mut done[i * columns..];
        let diagonal = l[i * n + i];
        row_i.iter_mut().for_each(|x| *x /= diagonal);
        for k in i + 1..n {
            let factor = l[i * n + k];
            let target = &mut rest[(k - i - 1) * columns..(k - i) * columns];
            subtract_scaled(target, factor, row_i);
        }
    }
    // Backward with Lᵀ: row i ← row i / Lᵢᵢ, then row k ← row k − Lᵢₖ row i for k < i.
    for i in (0..n).rev() {
        let (before, from) = rows.split_at_mut(i * columns);
        let row_i = &mut from[..columns];
        let diagonal = l[i * n + i];
        row_i.iter_mut().for_each(|x| *x /= diagonal);
        for k in 0..i {
            let factor = l[k * n + i];
            let target = &mut before[k * columns..(k + 1) * columns];
            subtract_scaled(target, factor, row_i);
        }
    }
    for c in 0..columns {
        for i in 0..n {
            x[c * n + i] = rows[i * columns + c];
        }
    }
    Some(true)
}

/// The LU factors of a square matrix with partial pivoting, for repeated solves: plain loops
/// in reused buffers up to [`PLAIN_LOOPS_UP_TO`], faer's blocked factorisation above.
#[derive(Clone)]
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

    /// `out` ← `a`⁻¹: by Gauss–Jordan elimination up to [`PLAIN_LOOPS_UP_TO`], from the LU
    /// factors above; false when `a` is singular or the inverse is not finite.
    pub fn inverse(&mut self, a: &DMatrix<f64>, out: &mut DMatrix<f64>) -> bool {
        let n = a.nrows();
        if n <= PLAIN_LOOPS_UP_TO {
            return gauss_jordan_inverse(a, &mut self.pivots, out);
        }
        if !self.factor(a) {
            return false;
        }
        out.fill_with_identity();
        self.solve(out.as_mut_slice(), a.ncols());
        out.iter().all(|x| x.is_finite())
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

/// `out` ← `a`⁻¹ by Gauss–Jordan elimination with partial pivoting, in place (n³
/// multiply-adds; the pivot rows in `pivots`). A's column-major entries are the rows of B = Aᵀ,
/// so B is eliminated by contiguous row operations, and B⁻¹'s rows are A⁻¹'s columns: each
/// step scales the pivot row by 1/pivot (its own entry becoming 1/pivot) and clears column k
/// of the other rows (their entries becoming −factor/pivot), which leaves (PB)⁻¹ for the row
/// interchanges P; swapping the columns back in reverse order gives B⁻¹ = (PB)⁻¹P (Press
/// et al., *Numerical Recipes* §2.1). False when a pivot is zero or the inverse is not finite.
fn gauss_jordan_inverse(a: &DMatrix<f64>, pivots: &mut [usize], out: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    out.copy_from(a);
    let b = out.as_mut_slice();
    for k in 0..n {
        let (p, largest) = (k..n)
            .map(|r| (r, b[r * n + k].abs()))
            .fold((k, -1.0), |best, x| if x.1 > best.1 { x } else { best });
        if largest == 0.0 || !largest.is_finite() {
            return false;
        }
        pivots[k] = p;
        if p != k {
            for c in 0..n {
                b.swap(k * n + c, p * n + c);
            }
        }
        let pivot = b[k * n + k];
        b[k * n + k] = 1.0;
        b[k * n..(k + 1) * n].iter_mut().for_each(|x| *x /= pivot);
        // The pivot row on the stack, so the other rows are plain slices (no split borrow).
        let mut pivot_row = [0.0; PLAIN_LOOPS_UP_TO];
        let pivot_row = &mut pivot_row[..n];
        pivot_row.copy_from_slice(&b[k * n..(k + 1) * n]);
        for (r, row) in b.chunks_exact_mut(n).enumerate() {
            let factor = row[k];
            if r != k && factor != 0.0 {
                row[k] = 0.0;
                subtract_scaled(row, factor, pivot_row);
            }
        }
    }
    for k in (0..n).rev() {
        let p = pivots[k];
        if p != k {
            for row in b.chunks_exact_mut(n) {
                row.swap(k, p);
            }
        }
    }
    out.iter().all(|x| x.is_finite())
}

/// `target` ← `target` − `factor`·`source` (the row and column operations of the eliminations).
fn subtract_scaled(target: &mut [f64], factor: f64, source: &[f64]) {
    for (x, y) in target.iter_mut().zip(source) {
        *x -= factor * y;
    }
}

/// LU factorisation with partial pivoting in place (L unit lower, U upper); false if singular.
/// Column-major slices: the updates run down contiguous columns.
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
        let data = a.as_mut_slice();
        let (left, right) = data.split_at_mut((k + 1) * n);
        let pivot = left[k * n + k];
        let multipliers = &mut left[k * n + k + 1..(k + 1) * n];
        multipliers.iter_mut().for_each(|l| *l /= pivot);
        for column in right.chunks_exact_mut(n) {
            let factor = column[k];
            if factor != 0.0 {
                subtract_scaled(&mut column[k + 1..], factor, multipliers);
            }
        }
    }
    true
}

/// x ← (LU)⁻¹ P x with the factors of [`lu_in_place`].
fn lu_solve(lu: &DMatrix<f64>, pivots: &[usize], x: &mut [f64]) {
    let n = lu.nrows();
    let a = lu.as_slice();
    for (k, &p) in pivots.iter().enumerate() {
        x.swap(k, p);
    }
    for j in 0..n {
        let xj = x[j];
        subtract_scaled(&mut x[j + 1..], xj, &a[j * n + j + 1..(j + 1) * n]);
    }
    for j in (0..n).rev() {
        x[j] /= a[j * n + j];
        let xj = x[j];
        subtract_scaled(&mut x[..j], xj, &a[j * n..j * n + j]);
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

    /// Both inverse paths (Gauss–Jordan at 7×7 and 12×12, LU at 20×20) on a matrix that needs
    /// pivoting (a zero leading entry): A·A⁻¹ = I to rounding; a matrix with a zero column is
    /// refused.
    #[test]
    fn inverse_on_both_paths() {
        for n in [7, 12, 20] {
            let mut a = DMatrix::from_fn(n, n, |i, j| ((i * 5 + j * 3) % 7) as f64 - 3.0);
            a += DMatrix::identity(n, n) * 0.5;
            a[(0, 0)] = 0.0;
            let (mut lu, mut inverse) = (Lu::new(n), DMatrix::zeros(n, n));
            assert!(lu.inverse(&a, &mut inverse), "n = {n}");
            let residual = (&a * &inverse - DMatrix::identity(n, n)).amax();
            assert!(residual < 1e-12, "n = {n}: {residual}");
            let mut singular = a.clone();
            singular.column_mut(1).fill(0.0);
            assert!(!lu.inverse(&singular, &mut inverse), "n = {n}");
        }
    }
}
