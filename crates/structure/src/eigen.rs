//! Eigenvalues and right eigenvectors of a real square matrix: [`eigen_general`], the solver
//! of the frozen-time analysis and the eigenbasis, and the small unblocked one it calls.
//!
//! Householder reduction to upper Hessenberg form, the Francis double-shift QR iteration on it,
//! and back-substitution of the quasi-triangular Schur form: the EISPACK `orthes` + `hqr2`
//! algorithm (Wilkinson & Reinsch, Handbook for Automatic Computation II, 1971) in the form of
//! the public-domain JAMA library (NIST, `EigenvalueDecomposition`), with an iteration limit.
//!
//! For the 2n×2n state matrices of the frozen-time analysis (n ≈ 6) this is several times
//! faster than a blocked LAPACK-style solver, whose set-up dominates at that size. The tests
//! compare it with faer's solver; [`eigen_general`] takes faer's above [`SMALL_EIGEN_SIZE`]
//! and when the iteration does not converge.

use crate::error::{NumericalKind, StructureError};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

/// QR sweeps allowed per eigenvalue before giving up (LAPACK's `dlahqr` allows 30).
const SWEEPS_PER_EIGENVALUE: usize = 30;

/// The shifted QR iteration did not converge within [`SWEEPS_PER_EIGENVALUE`] sweeps per
/// eigenvalue (the caller falls back to another solver).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the QR iteration did not converge")]
pub struct NoConvergence;

/// Largest matrix given to [`eigen_small`]; faer's blocked solver above (measured on random
/// matrices: 2.5× faster at 12×12, 1.3× at 24×24, even at 32×32).
const SMALL_EIGEN_SIZE: usize = 24;

/// Eigenvalues and unit eigenvectors of a real square matrix: [`eigen_small`] up to
/// [`SMALL_EIGEN_SIZE`] (unblocked, fast at that size), faer's solver above it or if the small
/// solver's QR iteration does not converge.
pub fn eigen_general(
    a: &DMatrix<f64>,
    t_s: f64,
) -> Result<(Vec<C64>, Vec<DVector<C64>>), StructureError> {
    let n = a.nrows();
    if a.iter().any(|x| !x.is_finite()) {
        return Err(StructureError::numerical(
            t_s,
            NumericalKind::NonFinite,
            "non-finite entry in the matrix of the eigenproblem",
        ));
    }
    if n <= SMALL_EIGEN_SIZE
        && let Ok(result) = eigen_small(a)
    {
        return Ok(result);
    }
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let evd = faer::linalg::solvers::Eigen::new_from_real(m.as_ref()).map_err(|e| {
        StructureError::numerical(
            t_s,
            NumericalKind::EigenSolve,
            format!("eigen-solve of a {n}x{n} matrix failed: {e:?}"),
        )
    })?;
    let (s, u) = (evd.S(), evd.U());
    let values: Vec<C64> = (0..n).map(|k| s[k]).collect();
    let vectors = (0..n)
        .map(|k| {
            let v = DVector::from_iterator(n, (0..n).map(|i| u[(i, k)]));
            let norm = v.norm();
            v / Complex::new(norm, 0.0)
        })
        .collect();
    Ok((values, vectors))
}

/// Eigenvalues λₖ and unit-norm eigenvectors vₖ (A vₖ = λₖ vₖ) of the real square `a`; complex
/// ones come in conjugate pairs. Err when the QR iteration does not converge.
pub fn eigen_small(a: &DMatrix<f64>) -> Result<(Vec<C64>, Vec<DVector<C64>>), NoConvergence> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "square matrix");
    if n == 0 {
        return Ok((Vec::new(), Vec::new()));
    }
    let mut h = a.clone();
    let mut v = DMatrix::<f64>::identity(n, n);
    hessenberg(&mut h, &mut v);
    let mut d = vec![0.0; n];
    let mut e = vec![0.0; n];
    schur(&mut h, &mut v, &mut d, &mut e)?;
    back_substitute(&mut h, &mut v, &d, &e);

    let mut values = Vec::with_capacity(n);
    let mut vectors = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        if e[k] == 0.0 {
            let x = DVector::from_fn(n, |i, _| C64::new(v[(i, k)], 0.0));
            values.push(C64::new(d[k], 0.0));
            vectors.push(normalised(x));
            k += 1;
        } else {
            // Columns k, k+1 hold Re and Im of the eigenvector of d[k] + i e[k] (e[k] > 0).
            let x = DVector::from_fn(n, |i, _| C64::new(v[(i, k)], v[(i, k + 1)]));
            let x = normalised(x);
            values.push(C64::new(d[k], e[k]));
            values.push(C64::new(d[k + 1], e[k + 1]));
            let conjugate = x.map(|c| c.conj());
            vectors.push(x);
            vectors.push(conjugate);
            k += 2;
        }
    }
    Ok((values, vectors))
}

fn normalised(x: DVector<C64>) -> DVector<C64> {
    let norm = x.norm();
    if norm > 0.0 {
        x / C64::new(norm, 0.0)
    } else {
        x
    }
}

/// `orthes`: H ← QᵀAQ upper Hessenberg by Householder reflections, V ← Q.
fn hessenberg(h: &mut DMatrix<f64>, v: &mut DMatrix<f64>) {
    let n = h.nrows();
    if n < 3 {
        return;
    }
    let high = n - 1;
    let mut ort = vec![0.0; n];
    for m in 1..high {
        let scale: f64 = (m..=high).map(|i| h[(i, m - 1)].abs()).sum();
        if scale == 0.0 {
            continue;
        }
        let mut hh = 0.0;
        for i in (m..=high).rev() {
            ort[i] = h[(i, m - 1)] / scale;
            hh += ort[i] * ort[i];
        }
        let g = if ort[m] > 0.0 { -hh.sqrt() } else { hh.sqrt() };
        hh -= ort[m] * g;
        ort[m] -= g;
        // H ← (I − u uᵀ/hh) H (I − u uᵀ/hh)
        for j in m..n {
            let f = (m..=high).rev().map(|i| ort[i] * h[(i, j)]).sum::<f64>() / hh;
            for i in m..=high {
                h[(i, j)] -= f * ort[i];
            }
        }
        for i in 0..=high {
            let f = (m..=high).rev().map(|j| ort[j] * h[(i, j)]).sum::<f64>() / hh;
            for j in m..=high {
                h[(i, j)] -= f * ort[j];
            }
        }
        ort[m] *= scale;
        h[(m, m - 1)] = scale * g;
    }
    // Accumulate the transformations.
    for m in (1..high).rev() {
        if h[(m, m - 1)] == 0.0 {
            continue;
        }
        for i in m + 1..=high {
            ort[i] = h[(i, m - 1)];
        }
        for j in m..=high {
            let g = (m..=high).map(|i| ort[i] * v[(i, j)]).sum::<f64>();
            // Double division avoids possible underflow.
            let g = (g / ort[m]) / h[(m, m - 1)];
            for i in m..=high {
                v[(i, j)] += g * ort[i];
            }
        }
    }
}

/// The double-shift QR iteration (`hqr2`, first part): H → real Schur form T with V ← V·Z;
/// eigenvalues d + i e (e > 0 first in each complex pair).
fn schur(
    h: &mut DMatrix<f64>,
    v: &mut DMatrix<f64>,
    d: &mut [f64],
    e: &mut [f64],
) -> Result<(), NoConvergence> {
    let nn = h.nrows();
    let eps = f64::EPSILON;
    let mut exshift = 0.0;
    let (mut p, mut q, mut r, mut s, mut z): (f64, f64, f64, f64, f64);
    let mut norm = 0.0;
    for i in 0..nn {
        for j in i.saturating_sub(1)..nn {
            norm += h[(i, j)].abs();
        }
    }
    let mut iter = 0;
    let mut total = 0;
    // `n` is the index of the eigenvalue being sought (signed: the loop ends below 0).
    let mut n = nn as isize - 1;
    while n >= 0 {
        let nu = n as usize;
        // Look for a single small subdiagonal element.
        let mut l = nu;
        while l > 0 {
            s = h[(l - 1, l - 1)].abs() + h[(l, l)].abs();
            if s == 0.0 {
                s = norm;
            }
            // (`== 0` too: for a zero matrix s = norm = 0.)
            if h[(l, l - 1)].abs() < eps * s || h[(l, l - 1)] == 0.0 {
                break;
            }
            l -= 1;
        }
        if l == nu {
            // One root.
            h[(nu, nu)] += exshift;
            d[nu] = h[(nu, nu)];
            e[nu] = 0.0;
            n -= 1;
            iter = 0;
        } else if l + 1 == nu {
            // Two roots.
            let w = h[(nu, nu - 1)] * h[(nu - 1, nu)];
            p = (h[(nu - 1, nu - 1)] - h[(nu, nu)]) / 2.0;
            q = p * p + w;
            z = q.abs().sqrt();
            h[(nu, nu)] += exshift;
            h[(nu - 1, nu - 1)] += exshift;
            let x = h[(nu, nu)];
            if q >= 0.0 {
                // Real pair.
                z = if p >= 0.0 { p + z } else { p - z };
                d[nu - 1] = x + z;
                d[nu] = d[nu - 1];
                if z != 0.0 {
                    d[nu] = x - w / z;
                }
                e[nu - 1] = 0.0;
                e[nu] = 0.0;
                let x = h[(nu, nu - 1)];
                s = x.abs() + z.abs();
                p = x / s;
                q = z / s;
                r = (p * p + q * q).sqrt();
                p /= r;
                q /= r;
                for j in nu - 1..nn {
                    z = h[(nu - 1, j)];
                    h[(nu - 1, j)] = q * z + p * h[(nu, j)];
                    h[(nu, j)] = q * h[(nu, j)] - p * z;
                }
                for i in 0..=nu {
                    z = h[(i, nu - 1)];
                    h[(i, nu - 1)] = q * z + p * h[(i, nu)];
                    h[(i, nu)] = q * h[(i, nu)] - p * z;
                }
                for i in 0..nn {
                    z = v[(i, nu - 1)];
                    v[(i, nu - 1)] = q * z + p * v[(i, nu)];
                    v[(i, nu)] = q * v[(i, nu)] - p * z;
                }
            } else {
                // Complex pair.
                d[nu - 1] = x + p;
                d[nu] = x + p;
                e[nu - 1] = z;
                e[nu] = -z;
            }
            n -= 2;
            iter = 0;
        } else {
            // No convergence yet: form the shift.
            let mut x = h[(nu, nu)];
            let mut y = h[(nu - 1, nu - 1)];
            let mut w = h[(nu, nu - 1)] * h[(nu - 1, nu)];
            // Wilkinson's original ad hoc shift.
            if iter == 10 {
                exshift += x;
                for i in 0..=nu {
                    h[(i, i)] -= x;
                }
                s = h[(nu, nu - 1)].abs() + h[(nu - 1, nu - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            // MATLAB's ad hoc shift.
            if iter == 30 {
                s = (y - x) / 2.0;
                s = s * s + w;
                if s > 0.0 {
                    s = s.sqrt();
                    if y < x {
                        s = -s;
                    }
                    s = x - w / ((y - x) / 2.0 + s);
                    for i in 0..=nu {
                        h[(i, i)] -= s;
                    }
                    exshift += s;
                    x = 0.964;
                    y = x;
                    w = x;
                }
            }
            iter += 1;
            total += 1;
            if total > SWEEPS_PER_EIGENVALUE * nn {
                return Err(NoConvergence);
            }
            // Look for two consecutive small subdiagonal elements.
            let mut m = nu - 2;
            loop {
                z = h[(m, m)];
                r = x - z;
                s = y - z;
                p = (r * s - w) / h[(m + 1, m)] + h[(m, m + 1)];
                q = h[(m + 1, m + 1)] - z - r - s;
                r = h[(m + 2, m + 1)];
                s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                if h[(m, m - 1)].abs() * (q.abs() + r.abs())
                    < eps
                        * (p.abs() * (h[(m - 1, m - 1)].abs() + z.abs() + h[(m + 1, m + 1)].abs()))
                {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=nu {
                h[(i, i - 2)] = 0.0;
                if i > m + 2 {
                    h[(i, i - 3)] = 0.0;
                }
            }
            // Double QR step on rows l..=n and columns m..=n.
            for k in m..nu {
                let notlast = k != nu - 1;
                if k != m {
                    p = h[(k, k - 1)];
                    q = h[(k + 1, k - 1)];
                    r = if notlast { h[(k + 2, k - 1)] } else { 0.0 };
                    x = p.abs() + q.abs() + r.abs();
                    if x == 0.0 {
                        continue;
                    }
                    p /= x;
                    q /= x;
                    r /= x;
                }
                s = (p * p + q * q + r * r).sqrt();
                if p < 0.0 {
                    s = -s;
                }
                if s == 0.0 {
                    continue;
                }
                if k != m {
                    h[(k, k - 1)] = -s * x;
                } else if l != m {
                    h[(k, k - 1)] = -h[(k, k - 1)];
                }
                p += s;
                x = p / s;
                y = q / s;
                z = r / s;
                q /= p;
                r /= p;
                for j in k..nn {
                    p = h[(k, j)] + q * h[(k + 1, j)];
                    if notlast {
                        p += r * h[(k + 2, j)];
                        h[(k + 2, j)] -= p * z;
                    }
                    h[(k, j)] -= p * x;
                    h[(k + 1, j)] -= p * y;
                }
                for i in 0..=nu.min(k + 3) {
                    p = x * h[(i, k)] + y * h[(i, k + 1)];
                    if notlast {
                        p += z * h[(i, k + 2)];
                        h[(i, k + 2)] -= p * r;
                    }
                    h[(i, k)] -= p;
                    h[(i, k + 1)] -= p * q;
                }
                for i in 0..nn {
                    p = x * v[(i, k)] + y * v[(i, k + 1)];
                    if notlast {
                        p += z * v[(i, k + 2)];
                        v[(i, k + 2)] -= p * r;
                    }
                    v[(i, k)] -= p;
                    v[(i, k + 1)] -= p * q;
                }
            }
        }
    }
    Ok(())
}

/// Complex division (xr + i xi)/(yr + i yi), scaled against overflow.
fn cdiv(xr: f64, xi: f64, yr: f64, yi: f64) -> (f64, f64) {
    if yr.abs() > yi.abs() {
        let r = yi / yr;
        let d = yr + r * yi;
        ((xr + r * xi) / d, (xi - r * xr) / d)
    } else {
        let r = yr / yi;
        let d = yi + r * yr;
        ((r * xr + xi) / d, (r * xi - xr) / d)
    }
}

/// `hqr2`, second part: eigenvectors of the quasi-triangular T by back-substitution, then
/// V ← V·X (eigenvectors of the original matrix; complex ones as Re, Im column pairs).
fn back_substitute(h: &mut DMatrix<f64>, v: &mut DMatrix<f64>, d: &[f64], e: &[f64]) {
    let nn = h.nrows();
    let eps = f64::EPSILON;
    let mut norm = 0.0;
    for i in 0..nn {
        for j in i.saturating_sub(1)..nn {
            norm += h[(i, j)].abs();
        }
    }
    if norm == 0.0 {
        return;
    }
    let (mut r, mut s, mut z) = (0.0, 0.0, 0.0);
    for n in (0..nn).rev() {
        let p = d[n];
        let q = e[n];
        if q == 0.0 {
            // Real vector.
            let mut l = n;
            h[(n, n)] = 1.0;
            for i in (0..n).rev() {
                let w = h[(i, i)] - p;
                r = (l..=n).map(|j| h[(i, j)] * h[(j, n)]).sum();
                if e[i] < 0.0 {
                    z = w;
                    s = r;
                } else {
                    l = i;
                    if e[i] == 0.0 {
                        h[(i, n)] = if w != 0.0 { -r / w } else { -r / (eps * norm) };
                    } else {
                        // Solve the real 2×2 equations.
                        let x = h[(i, i + 1)];
                        let y = h[(i + 1, i)];
                        let qq = (d[i] - p) * (d[i] - p) + e[i] * e[i];
                        let t = (x * s - z * r) / qq;
                        h[(i, n)] = t;
                        h[(i + 1, n)] = if x.abs() > z.abs() {
                            (-r - w * t) / x
                        } else {
                            (-s - y * t) / z
                        };
                    }
                    // Overflow control.
                    let t = h[(i, n)].abs();
                    if (eps * t) * t > 1.0 {
                        for j in i..=n {
                            h[(j, n)] /= t;
                        }
                    }
                }
            }
        } else if q < 0.0 {
            // Complex vector (the second index of the pair).
            let mut l = n - 1;
            if h[(n, n - 1)].abs() > h[(n - 1, n)].abs() {
                h[(n - 1, n - 1)] = q / h[(n, n - 1)];
                h[(n - 1, n)] = -(h[(n, n)] - p) / h[(n, n - 1)];
            } else {
                let (cr, ci) = cdiv(0.0, -h[(n - 1, n)], h[(n - 1, n - 1)] - p, q);
                h[(n - 1, n - 1)] = cr;
                h[(n - 1, n)] = ci;
            }
            h[(n, n - 1)] = 0.0;
            h[(n, n)] = 1.0;
            for i in (0..n.saturating_sub(1)).rev() {
                let mut ra = 0.0;
                let mut sa = 0.0;
                for j in l..=n {
                    ra += h[(i, j)] * h[(j, n - 1)];
                    sa += h[(i, j)] * h[(j, n)];
                }
                let w = h[(i, i)] - p;
                if e[i] < 0.0 {
                    z = w;
                    r = ra;
                    s = sa;
                } else {
                    l = i;
                    if e[i] == 0.0 {
                        let (cr, ci) = cdiv(-ra, -sa, w, q);
                        h[(i, n - 1)] = cr;
                        h[(i, n)] = ci;
                    } else {
                        // Solve the complex 2×2 equations.
                        let x = h[(i, i + 1)];
                        let y = h[(i + 1, i)];
                        let mut vr = (d[i] - p) * (d[i] - p) + e[i] * e[i] - q * q;
                        let vi = (d[i] - p) * 2.0 * q;
                        if vr == 0.0 && vi == 0.0 {
                            vr = eps * norm * (w.abs() + q.abs() + x.abs() + y.abs() + z.abs());
                        }
                        let (cr, ci) =
                            cdiv(x * r - z * ra + q * sa, x * s - z * sa - q * ra, vr, vi);
                        h[(i, n - 1)] = cr;
                        h[(i, n)] = ci;
                        if x.abs() > z.abs() + q.abs() {
                            h[(i + 1, n - 1)] = (-ra - w * h[(i, n - 1)] + q * h[(i, n)]) / x;
                            h[(i + 1, n)] = (-sa - w * h[(i, n)] - q * h[(i, n - 1)]) / x;
                        } else {
                            let (cr, ci) = cdiv(-r - y * h[(i, n - 1)], -s - y * h[(i, n)], z, q);
                            h[(i + 1, n - 1)] = cr;
                            h[(i + 1, n)] = ci;
                        }
                    }
                    // Overflow control.
                    let t = h[(i, n - 1)].abs().max(h[(i, n)].abs());
                    if (eps * t) * t > 1.0 {
                        for j in i..=n {
                            h[(j, n - 1)] /= t;
                            h[(j, n)] /= t;
                        }
                    }
                }
            }
        }
    }
    // Back transformation: V ← V·X, X upper (quasi-)triangular, column by column from the right.
    for j in (0..nn).rev() {
        for i in 0..nn {
            z = (0..=j).map(|k| v[(i, k)] * h[(k, j)]).sum();
            v[(i, j)] = z;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn residual(a: &DMatrix<f64>, values: &[C64], vectors: &[DVector<C64>]) -> f64 {
        let ac = a.map(|x| C64::new(x, 0.0));
        values
            .iter()
            .zip(vectors)
            .map(|(l, v)| (&ac * v - v * *l).norm())
            .fold(0.0, f64::max)
    }

    /// A with known eigenvalues: S·diag-blocks·S⁻¹ (real 1, 2, −3 and the pair 0.5 ± 4i).
    #[test]
    fn known_spectrum() {
        let blocks = DMatrix::from_row_slice(
            5,
            5,
            &[
                1.0, 0.0, 0.0, 0.0, 0.0, //
                0.0, 2.0, 0.0, 0.0, 0.0, //
                0.0, 0.0, -3.0, 0.0, 0.0, //
                0.0, 0.0, 0.0, 0.5, 4.0, //
                0.0, 0.0, 0.0, -4.0, 0.5,
            ],
        );
        let s = DMatrix::from_fn(5, 5, |i, j| {
            1.0 / (1.0 + i as f64 + 2.0 * j as f64) + (i == j) as u8 as f64
        });
        let a = &s * blocks * s.clone().try_inverse().expect("invertible");
        let (values, vectors) = eigen_small(&a).expect("converges");
        let mut re: Vec<(f64, f64)> = values.iter().map(|l| (l.re, l.im)).collect();
        re.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
        let expected = [(-3.0, 0.0), (0.5, -4.0), (0.5, 4.0), (1.0, 0.0), (2.0, 0.0)];
        for (got, want) in re.iter().zip(expected) {
            assert!(
                (got.0 - want.0).abs() < 1e-12 && (got.1 - want.1).abs() < 1e-12,
                "{got:?} vs {want:?}"
            );
        }
        assert!(residual(&a, &values, &vectors) < 1e-12);
    }

    /// Random matrices 1×1 … 14×14 against faer (an independent blocked implementation): the
    /// same eigenvalues to 1e-11‖A‖, and residuals ‖Av − λv‖ ≤ 1e-12‖A‖.
    #[test]
    fn agrees_with_faer_on_random_matrices() {
        let mut uniform = crate::test_support::uniform(0x9e37_79b9_7f4a_7c15u64);
        for n in 1..=14 {
            for _ in 0..20 {
                let a = DMatrix::from_fn(n, n, |_, _| uniform());
                let scale = a.norm();
                let (values, vectors) = eigen_small(&a).expect("converges");
                assert!(residual(&a, &values, &vectors) <= 1e-12 * scale);
                let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
                let reference = m.as_ref().eigenvalues().expect("faer");
                let key = |c: &C64| (c.re, c.im);
                let mut ours: Vec<(f64, f64)> = values.iter().map(key).collect();
                let mut theirs: Vec<(f64, f64)> = reference.iter().map(|c| (c.re, c.im)).collect();
                for list in [&mut ours, &mut theirs] {
                    list.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
                }
                for (x, y) in ours.iter().zip(&theirs) {
                    assert!(
                        (x.0 - y.0).abs() + (x.1 - y.1).abs() <= 1e-11 * scale,
                        "n {n}: {x:?} vs {y:?}"
                    );
                }
            }
        }
    }

    /// Defective and degenerate cases: a Jordan block, a zero matrix, the identity.
    #[test]
    fn degenerate_matrices() {
        let jordan = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 0.0, 2.0, 1.0, 0.0, 0.0, 2.0]);
        let (values, _) = eigen_small(&jordan).expect("converges");
        assert!(
            values
                .iter()
                .all(|l| (l - C64::new(2.0, 0.0)).norm() < 1e-12)
        );
        for a in [DMatrix::zeros(4, 4), DMatrix::identity(4, 4)] {
            let (values, vectors) = eigen_small(&a).expect("converges");
            assert_eq!(values.len(), 4);
            assert!(residual(&a, &values, &vectors) < 1e-14);
            assert!(vectors.iter().all(|v| (v.norm() - 1.0).abs() < 1e-14));
        }
    }
}
