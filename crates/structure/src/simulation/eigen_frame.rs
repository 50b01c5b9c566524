//! The fast integrator: the interaction picture in the frozen eigenframe, with the oscillatory
//! integrals done exactly, and Magnus where the frame is ill-conditioned (docs/model.md §5).
//!
//! Over a step [s₀, s₁] (h = s₁ − s₀, midpoint c), A_z(c + τ) ≈ A₀ + τD₁ + τ²D₂ from A_z at s₀,
//! c and s₁, and A₀ = VΛV⁻¹. In the frame u(τ) = e^{−τΛ}V⁻¹z(c + τ) the generator is only the
//! change of A_z, B(τ) = e^{−τΛ}V⁻¹(τD₁ + τ²D₂)Ve^{τΛ}, whose first Magnus term has entries
//!
//! Ω̃ᵢⱼ = (V⁻¹D₁V)ᵢⱼ W₁(λⱼ − λᵢ) + (V⁻¹D₂V)ᵢⱼ W₂(λⱼ − λᵢ),  W_k(d) = ∫_{−h/2}^{h/2} τᵏe^{τd} dτ,
//!
//! in closed form (Filon quadrature: exact at any frequency; Iserles 2002, Hochbruck & Ostermann
//! 2010 §5). The step is z(s₁) = S z(s₀), S = V e^{hΛ/2} exp(Ω̃) e^{hΛ/2} V⁻¹ (real up to
//! rounding): the frozen part is exact whatever h·ω_max, and Ω̃ is of size h²‖Ȧ_z‖, not h‖A_z‖.
//! The frame's next Magnus term, ½∬[B(τ₁), B(τ₂)], is bounded by ½(∫‖B‖)², of the order of
//! ½‖Ω̃‖₁²; that is the local error estimate held to the tolerance. Each interval is cut into
//! k equal steps, k doubled while some step's estimate exceeds the tolerance and halved when
//! all are below 1/16 of it (the estimate scales as h⁴).
//!
//! Where the frozen eigenvectors are close to dependent (κ₁(V) > 10¹⁰: near a coalescence or
//! a divergence, where A₀ is close to defective), the eigen-solve fails, or 2¹⁰ steps per
//! interval do not meet the tolerance, the interval is integrated by fourth-order Magnus with
//! Padé exponentials instead ([`super::magnus`]).

use super::dynamics::Dynamics;
use super::magnus::Magnus;
use super::response::{Response, StepCounts};
use super::worst_case::{Propagator, normalise};
use crate::dense::gemm;
use crate::error::StructureError;
use crate::modal::eigen_general;
use faer::linalg::solvers::{PartialPivLu, SolveCore};
use faer::{Accum, Conj, MatMut, MatRef, Par};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

/// Largest κ₁(V) = ‖V‖₁‖V⁻¹‖₁ at which the eigenframe is used (rounding in S grows with κ).
const MAX_CONDITION: f64 = 1e10;

/// Most eigenframe steps per output interval; beyond, the interval goes to Magnus.
const MAX_SUBSTEPS: u64 = 1 << 10;

/// The fast integrator's buffers (2n×2n), reused from step to step, and its Magnus fallback.
pub(super) struct EigenFrame {
    tolerance: f64,
    substeps: u64,
    a_start: DMatrix<f64>,
    a_mid: DMatrix<f64>,
    a_end: DMatrix<f64>,
    /// The time A_z(t) in `a_end` belongs to, reused as the next step's start.
    a_end_time: Option<f64>,
    /// The real step matrices S of the interval being tried.
    steps: Vec<DMatrix<f64>>,
    phi_next: DMatrix<f64>,
    z_next: DVector<f64>,
    frame: Frame,
    magnus: Magnus,
}

/// The complex buffers of one step's frame.
struct Frame {
    v: DMatrix<C64>,
    v_inverse: DMatrix<C64>,
    change: DMatrix<C64>,
    product: DMatrix<C64>,
    b1: DMatrix<C64>,
    b2: DMatrix<C64>,
    omega: DMatrix<C64>,
    exp: DMatrix<C64>,
    work: DMatrix<C64>,
    /// e^{λh/2} of each eigenvalue.
    half: Vec<C64>,
}

/// What an attempt at an output interval gave.
enum Interval {
    /// Every step met the tolerance; the largest estimate.
    Ready { worst: f64 },
    /// Some step's estimate exceeded the tolerance: cut the steps.
    Rejected,
    /// Some step's frame does not serve: use Magnus.
    IllConditioned,
}

/// What one step's frame gave.
enum FrameStep {
    /// S is in place; the local error estimate.
    Ready(f64),
    /// The frame is ill-conditioned, its eigen-solve failed or S overflowed: use Magnus.
    IllConditioned,
}

impl EigenFrame {
    /// The fast integrator for a state of `size`, one step per output interval to begin with.
    pub(super) fn new(size: usize, tolerance: f64) -> Self {
        let real = || DMatrix::zeros(size, size);
        let complex = || DMatrix::from_element(size, size, C64::new(0.0, 0.0));
        Self {
            tolerance,
            substeps: 1,
            a_start: real(),
            a_mid: real(),
            a_end: real(),
            a_end_time: None,
            steps: vec![real()],
            phi_next: real(),
            z_next: DVector::zeros(size),
            frame: Frame {
                v: complex(),
                v_inverse: complex(),
                change: complex(),
                product: complex(),
                b1: complex(),
                b2: complex(),
                omega: complex(),
                exp: complex(),
                work: complex(),
                half: Vec::with_capacity(size),
            },
            magnus: Magnus::new(size, tolerance),
        }
    }

    /// Integrate `response` (and Φ, when given) over [a, b]: k eigenframe steps, refined while
    /// an estimate exceeds the tolerance, or Magnus where the frame does not serve.
    pub(super) fn advance(
        &mut self,
        dynamics: &mut Dynamics<'_>,
        a: f64,
        b: f64,
        response: &mut Response,
        mut propagator: Option<&mut Propagator>,
        counts: &mut StepCounts,
    ) -> Result<(), StructureError> {
        let worst = loop {
            let k = self.substeps;
            match self.prepare(dynamics, a, b)? {
                Interval::Ready { worst } => break worst,
                Interval::Rejected if k < MAX_SUBSTEPS => {
                    self.substeps = 2 * k;
                    counts.redone += k;
                }
                Interval::Rejected => {
                    // The frame does not converge here: Magnus takes the interval (and names
                    // the state component if it cannot either).
                    self.substeps = 1;
                    counts.redone += k;
                    return self
                        .magnus
                        .advance(dynamics, a, b, response, propagator, counts);
                }
                Interval::IllConditioned => {
                    return self
                        .magnus
                        .advance(dynamics, a, b, response, propagator, counts);
                }
            }
        };
        let k = self.substeps;
        for (i, step) in self.steps.iter().take(k as usize).enumerate() {
            let t = a + i as f64 * (b - a) / k as f64;
            self.z_next.gemv(1.0, step, &response.z, 0.0);
            let norm = dynamics.checked_norm(&self.z_next, t)?;
            response.z.copy_from(&self.z_next);
            response.z.unscale_mut(norm);
            response.log_growth += norm.ln();
            if let Some(p) = propagator.as_deref_mut() {
                gemm(&mut self.phi_next, 1.0, step, &p.phi, 0.0);
                p.log_scale += normalise(&mut self.phi_next, t)?;
                std::mem::swap(&mut p.phi, &mut self.phi_next);
            }
        }
        counts.taken += k;
        if worst < self.tolerance / 16.0 && k > 1 {
            self.substeps = k / 2;
        }
        Ok(())
    }

    /// The step matrices of [a, b] cut into `substeps` equal steps, into `steps`.
    fn prepare(
        &mut self,
        dynamics: &mut Dynamics<'_>,
        a: f64,
        b: f64,
    ) -> Result<Interval, StructureError> {
        let k = self.substeps as usize;
        if self.steps.len() < k {
            let size = self.a_mid.nrows();
            self.steps.resize(k, DMatrix::zeros(size, size));
        }
        let h = (b - a) / k as f64;
        let mut worst: f64 = 0.0;
        for i in 0..k {
            let s0 = a + i as f64 * h;
            let s1 = if i + 1 == k { b } else { s0 + h };
            match self.step_matrix(dynamics, s0, s1, i)? {
                FrameStep::IllConditioned => return Ok(Interval::IllConditioned),
                FrameStep::Ready(error) if error > self.tolerance => {
                    return Ok(Interval::Rejected);
                }
                FrameStep::Ready(error) => worst = worst.max(error),
            }
        }
        Ok(Interval::Ready { worst })
    }

    /// S of the step [s0, s1] into `steps[slot]`, with its error estimate.
    fn step_matrix(
        &mut self,
        dynamics: &mut Dynamics<'_>,
        s0: f64,
        s1: f64,
        slot: usize,
    ) -> Result<FrameStep, StructureError> {
        let (h, c) = (s1 - s0, 0.5 * (s0 + s1));
        if self.a_end_time.take() == Some(s0) {
            std::mem::swap(&mut self.a_start, &mut self.a_end);
        } else {
            dynamics.state_matrix(s0, &mut self.a_start)?;
        }
        dynamics.state_matrix(c, &mut self.a_mid)?;
        dynamics.state_matrix(s1, &mut self.a_end)?;
        self.a_end_time = Some(s1);
        let Ok((lambda, vectors)) = eigen_general(&self.a_mid, c) else {
            return Ok(FrameStep::IllConditioned);
        };
        let f = &mut self.frame;
        let size = lambda.len();
        for (j, vector) in vectors.iter().enumerate() {
            f.v.column_mut(j).copy_from(vector);
        }
        // V⁻¹ from the LU factors of V (columns of unit norm, so ‖V‖₁ ≤ √size).
        f.v_inverse.fill_with_identity();
        let lu = PartialPivLu::new(view(&f.v));
        lu.solve_in_place_with_conj(Conj::No, view_mut(&mut f.v_inverse));
        let condition = one_norm(&f.v) * one_norm(&f.v_inverse);
        if !(condition.is_finite() && condition <= MAX_CONDITION) {
            return Ok(FrameStep::IllConditioned);
        }
        // B̃₁ = V⁻¹D₁V, D₁ = (A(s₁) − A(s₀))/h; B̃₂ = V⁻¹D₂V, D₂ = 2(A(s₁) + A(s₀) − 2A(c))/h².
        let (a0, am, a1) = (&self.a_start, &self.a_mid, &self.a_end);
        f.change
            .zip_zip_apply(a0, a1, |o, s, e| *o = C64::new((e - s) / h, 0.0));
        product(&mut f.product, &f.change, &f.v);
        product(&mut f.b1, &f.v_inverse, &f.product);
        let curvature = 2.0 / (h * h);
        for ((o, (s, e)), m) in f.change.iter_mut().zip(a0.iter().zip(a1)).zip(am.iter()) {
            *o = C64::new((e + s - 2.0 * m) * curvature, 0.0);
        }
        product(&mut f.product, &f.change, &f.v);
        product(&mut f.b2, &f.v_inverse, &f.product);
        // Ω̃ᵢⱼ with e^{xλ} (x = h/2) taken once per eigenvalue.
        let x = 0.5 * h;
        f.half.clear();
        f.half.extend(lambda.iter().map(|l| (l * x).exp()));
        for j in 0..size {
            for i in 0..size {
                let (w1, w2) = filon(lambda[j] - lambda[i], x, f.half[j] / f.half[i]);
                f.omega[(i, j)] = f.b1[(i, j)] * w1 + f.b2[(i, j)] * w2;
            }
        }
        let generator = one_norm(&f.omega);
        if !generator.is_finite() || generator >= 0.5 {
            // Far outside the estimate's range: let the step control cut h.
            return Ok(FrameStep::Ready(f64::INFINITY));
        }
        taylor_exp(f, generator);
        for j in 0..size {
            for i in 0..size {
                f.exp[(i, j)] *= f.half[i] * f.half[j];
            }
        }
        product(&mut f.work, &f.v, &f.exp);
        product(&mut f.exp, &f.work, &f.v_inverse);
        self.steps[slot].zip_apply(&f.exp, |o, s| *o = s.re);
        if self.steps[slot].iter().any(|x| !x.is_finite()) {
            // e^{hΛ/2} overflowed: growth far beyond what one step can hold.
            return Ok(FrameStep::IllConditioned);
        }
        Ok(FrameStep::Ready(0.5 * generator * generator))
    }
}

/// exp(Ω̃) into `f.exp` by its Taylor series (Horner) to the smallest degree p with
/// ‖Ω̃‖₁^{p+1}/(p+1)! ≤ 10⁻¹⁷ (‖Ω̃‖₁ < 0.5, so p ≤ 13).
fn taylor_exp(f: &mut Frame, norm: f64) {
    let (mut degree, mut remainder) = (1usize, norm * norm / 2.0);
    while remainder > 1e-17 && degree < 13 {
        degree += 1;
        remainder *= norm / (degree as f64 + 1.0);
    }
    // R ← I + Ω̃R/k for k = p … 1, from R = I.
    f.exp.fill_with_identity();
    for k in (1..=degree).rev() {
        product(&mut f.work, &f.omega, &f.exp);
        f.exp.copy_from(&f.work);
        f.exp.unscale_mut(k as f64);
        for i in 0..f.exp.nrows() {
            f.exp[(i, i)] += 1.0;
        }
    }
}

/// out ← a·b (complex, faer's kernel).
fn product(out: &mut DMatrix<C64>, a: &DMatrix<C64>, b: &DMatrix<C64>) {
    faer::linalg::matmul::matmul(
        view_mut(out),
        Accum::Replace,
        view(a),
        view(b),
        C64::new(1.0, 0.0),
        Par::Seq,
    );
}

fn view(m: &DMatrix<C64>) -> MatRef<'_, C64> {
    MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

fn view_mut(m: &mut DMatrix<C64>) -> MatMut<'_, C64> {
    let (rows, columns) = m.shape();
    MatMut::from_column_major_slice_mut(m.as_mut_slice(), rows, columns)
}

/// Largest column sum of |Re aᵢⱼ| + |Im aᵢⱼ| (≥ ‖a‖₁, within √2 of it; no hypot).
fn one_norm(a: &DMatrix<C64>) -> f64 {
    a.column_iter()
        .map(|column| column.iter().map(|z| z.l1_norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// W₁(d) = ∫_{−x}^{x} τe^{τd} dτ and W₂(d) = ∫_{−x}^{x} τ²e^{τd} dτ, given e^{xd}: the closed
/// forms (2x/d)cosh xd − (2/d²)sinh xd and (2x²/d)sinh xd − (4x/d²)cosh xd + (4/d³)sinh xd,
/// by their power series where |xd| < 1 (the closed forms cancel there).
fn filon(d: C64, x: f64, exp_xd: C64) -> (C64, C64) {
    let xd = d * x;
    if xd.norm() < 1.0 {
        // W₁ = Σ_{k odd} dᵏ/k! · 2x^{k+2}/(k+2), W₂ = Σ_{k even} dᵏ/k! · 2x^{k+3}/(k+3);
        // (xd)ᵏ/k! < 1/k! ≤ 1e-19 beyond k = 21.
        let (mut w1, mut w2) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
        let mut term = C64::new(1.0, 0.0); // (xd)ᵏ/k!
        for k in 0..22 {
            if k % 2 == 1 {
                w1 += term * (2.0 * x * x / (k as f64 + 2.0));
            } else {
                w2 += term * (2.0 * x * x * x / (k as f64 + 3.0));
            }
            term *= xd / (k as f64 + 1.0);
        }
        return (w1, w2);
    }
    let inverse = C64::new(1.0, 0.0) / exp_xd;
    let (ch, sh) = ((exp_xd + inverse) * 0.5, (exp_xd - inverse) * 0.5);
    let w1 = ch * (2.0 * x) / d - sh * 2.0 / (d * d);
    let w2 = sh * (2.0 * x * x) / d - ch * (4.0 * x) / (d * d) + sh * 4.0 / (d * d * d);
    (w1, w2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Filon weights against a composite Simpson rule with 20 000 panels, on both branches
    /// (|xd| below and above 1) and for oscillating, growing and mixed exponents.
    #[test]
    fn filon_weights_are_the_integrals() {
        let x = 5e-4;
        for d in [
            C64::new(0.0, 0.0),
            C64::new(0.0, 1.5e3),
            C64::new(3.0, -1.9e3),
            C64::new(0.0, 4e4),
            C64::new(-50.0, 2.5e5),
        ] {
            let panels = 20_000;
            let step = 2.0 * x / panels as f64;
            let (mut s1, mut s2) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
            for i in 0..=panels {
                let tau = -x + i as f64 * step;
                let weight = if i == 0 || i == panels {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                let e = (d * tau).exp();
                s1 += e * (weight * tau);
                s2 += e * (weight * tau * tau);
            }
            s1 *= step / 3.0;
            s2 *= step / 3.0;
            let (w1, w2) = filon(d, x, (d * x).exp());
            assert!((w1 - s1).norm() < 1e-9 * x * x, "W1({d}): {w1} vs {s1}");
            assert!((w2 - s2).norm() < 1e-9 * x * x * x, "W2({d}): {w2} vs {s2}");
        }
    }
}
