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
//! The eigenbasis V, Λ of A₀ is the last step's, refined to c by one Newton step
//! ([`crate::eigenbasis`]), with the coupling R = V⁻¹A₀V − Λ it leaves kept in Ω̃ through
//! W₀(d) = ∫ e^{τd} dτ; a full eigen-solve where there is no basis or the refinement's
//! correction is too large. The basis is held in its real form V = V_r T: every O(n³) product
//! (the similarities, exp(Ω̃), S) is real, and only the O(n²) work — the Filon weights and
//! e^{hΛ/2} — is done in the complex frame.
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
use crate::eigenbasis::{Eigenbasis, one_norm};
use crate::error::StructureError;
use crate::fault::FaultKind;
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
    /// The eigenbasis of the last step's midpoint, refined to the next one.
    basis: Option<Eigenbasis>,
    /// That midpoint, while X̃₁ and X̃₂ in the frame are still the last step's.
    last_midpoint: Option<f64>,
    frame: Frame,
    magnus: Magnus,
}

/// The buffers of one step's frame: real (the basis's real form) and complex (the
/// eigenframe proper, where the Filon weights apply).
struct Frame {
    change: DMatrix<f64>,
    product: DMatrix<f64>,
    /// X̃₁ and X̃₂ in the real form, and in the complex frame.
    b1: DMatrix<f64>,
    b2: DMatrix<f64>,
    b1_complex: DMatrix<C64>,
    b2_complex: DMatrix<C64>,
    /// Ω̃ in the complex frame (X(c) there first), then in the real form.
    omega: DMatrix<C64>,
    omega_real: DMatrix<f64>,
    /// e^{hΛ/2} exp(Ω̃) e^{hΛ/2} in the complex frame.
    middle: DMatrix<C64>,
    square: DMatrix<f64>,
    exp: DMatrix<f64>,
    work: DMatrix<f64>,
    /// e^{λh/2} and e^{−λh/2} of each eigenvalue.
    half: Vec<C64>,
    half_inverse: Vec<C64>,
    /// The lower half of a change of A_z (n×2n), it times V_r, and V_r⁻¹'s right half (2n×n).
    lower_change: DMatrix<f64>,
    lower_product: DMatrix<f64>,
    inverse_right: DMatrix<f64>,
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
            basis: None,
            last_midpoint: None,
            frame: Frame {
                change: real(),
                product: real(),
                b1: real(),
                b2: real(),
                b1_complex: complex(),
                b2_complex: complex(),
                omega: complex(),
                omega_real: real(),
                middle: complex(),
                square: real(),
                exp: real(),
                work: real(),
                half: Vec::with_capacity(size),
                half_inverse: Vec::with_capacity(size),
                lower_change: DMatrix::zeros(size / 2, size),
                lower_product: DMatrix::zeros(size / 2, size),
                inverse_right: DMatrix::zeros(size, size / 2),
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
        if dynamics.fault_hits(FaultKind::IllConditionedFrame, c) || !self.renew_basis(c, h) {
            return Ok(FrameStep::IllConditioned);
        }
        let (f, basis) = (
            &mut self.frame,
            self.basis
                .as_ref()
                .expect("renew_basis returned true: the basis is set"),
        );
        let size = basis.values.len();
        // X̃₁ = V⁻¹D₁V, D₁ = (A(s₁) − A(s₀))/h; X̃₂ = V⁻¹D₂V, D₂ = 2(A(s₁) + A(s₀) − 2A(c))/h².
        let (a0, am, a1) = (&self.a_start, &self.a_mid, &self.a_end);
        elementwise(&mut f.change, a0, a1, |o, s, e| *o = (e - s) / h);
        f.similar(Target::First, basis);
        let curvature = 2.0 / (h * h);
        let ends = a0.as_slice().iter().zip(a1.as_slice());
        for ((o, (s, e)), m) in f
            .change
            .as_mut_slice()
            .iter_mut()
            .zip(ends)
            .zip(am.as_slice())
        {
            *o = (e + s - 2.0 * m) * curvature;
        }
        f.similar(Target::Second, basis);
        self.last_midpoint = Some(c);
        // Into the complex frame: X̃₁, X̃₂ and X(c) (O(n²) each).
        basis.to_complex(&f.b1, &mut f.b1_complex);
        basis.to_complex(&f.b2, &mut f.b2_complex);
        basis.to_complex(&basis.x, &mut f.omega);
        // Ω̃ᵢⱼ with e^{±xλ} (x = h/2) taken once per eigenvalue; R = X(c) − diag X(c), the
        // refined basis's residual coupling, enters through W₀.
        let lambda = &basis.values;
        let x = 0.5 * h;
        let partners = basis.partners();
        half_exponentials(lambda, partners, x, &mut f.half, &mut f.half_inverse);
        // Ω̃ comes from a real generator, Ω̃ₖ̄ᵢ̄ = conj Ω̃ₖᵢ: the rows i ≤ ī are computed and
        // the partners' rows are their conjugates.
        for (i, i_bar) in basis.leading() {
            for j in 0..size {
                let (w0, w1, w2) = filon(
                    lambda[j] - lambda[i],
                    x,
                    f.half[j] * f.half_inverse[i],
                    f.half_inverse[j] * f.half[i],
                );
                let coupling = if i == j {
                    C64::new(0.0, 0.0)
                } else {
                    f.omega[(i, j)] * w0
                };
                let entry = coupling + f.b1_complex[(i, j)] * w1 + f.b2_complex[(i, j)] * w2;
                f.omega[(i, j)] = entry;
                if i_bar != i {
                    f.omega[(i_bar, partners[j])] = entry.conj();
                }
            }
        }
        let generator = one_norm(&f.omega);
        if !generator.is_finite() || generator >= 0.5 {
            // Far outside the estimate's range: let the step control cut h.
            return Ok(FrameStep::Ready(f64::INFINITY));
        }
        // exp(Ω̃) in the real form (T⁻¹ exp(Ω̃_r) T = exp(T⁻¹Ω̃_rT)), e^{hΛ/2} either side in
        // the complex frame, and back: the middle of S, real, then S = V_r·it·V_r⁻¹.
        basis.to_real(&mut f.omega, &mut f.omega_real);
        taylor_exp(f, generator);
        basis.to_complex(&f.exp, &mut f.middle);
        for (column, &half_j) in f.middle.as_mut_slice().chunks_exact_mut(size).zip(&f.half) {
            for (z, half_i) in column.iter_mut().zip(&f.half) {
                *z *= half_i * half_j;
            }
        }
        basis.to_real(&mut f.middle, &mut f.exp);
        gemm(&mut f.work, 1.0, &basis.v, &f.exp, 0.0);
        gemm(&mut self.steps[slot], 1.0, &f.work, &basis.v_inverse, 0.0);
        if self.steps[slot].iter().any(|x| !x.is_finite()) {
            // e^{hΛ/2} overflowed: growth far beyond what one step can hold.
            return Ok(FrameStep::IllConditioned);
        }
        Ok(FrameStep::Ready(0.5 * generator * generator))
    }

    /// The eigenbasis of A_z(c) (in `a_mid`): the last step's refined by one Newton step,
    /// or a full solve when there is none or its correction is too large; false when the
    /// solve fails or κ₁(V) exceeds [`MAX_CONDITION`]. X(c) = V⁻¹A_z(c)V is left in it.
    fn renew_basis(&mut self, c: f64, h: f64) -> bool {
        let previous = self.last_midpoint.take();
        let f = &self.frame;
        let refined = self.basis.take().and_then(|mut basis| {
            match previous {
                // X(c) in the old basis from the last step's expansion about its midpoint c′,
                // X(c′) + δX̃₁ + δ²X̃₂ (δ = c − c′): only E is taken from it, to first order,
                // and the transform after the Newton step is exact.
                Some(c_previous) if (c - c_previous).abs() <= 2.0 * h => {
                    let delta = c - c_previous;
                    elementwise(&mut basis.x, &f.b1, &f.b2, |x, b1, b2| {
                        *x += b1 * delta + b2 * (delta * delta);
                    });
                }
                _ => basis.transform(&self.a_mid),
            }
            basis.newton_step().map(|_| basis)
        });
        let mut basis = match refined {
            Some(basis) => basis,
            None => match Eigenbasis::solve(&self.a_mid, c) {
                Ok(basis) => basis,
                Err(_) => return false,
            },
        };
        let condition = basis.condition();
        if !(condition.is_finite() && condition <= MAX_CONDITION) {
            return false;
        }
        basis.transform(&self.a_mid);
        self.basis = Some(basis);
        true
    }
}

/// Which of X̃₁, X̃₂ a similarity transform fills.
#[derive(Clone, Copy)]
enum Target {
    First,
    Second,
}

impl Frame {
    /// V⁻¹·`change`·V into X̃₁ or X̃₂. The upper half of a change of A_z is zero (it is
    /// [0, diag Ω₀] at every t), so V⁻¹[:, n:]·(change[n:, :]·V) does the same with half the
    /// work of each product; a change with a nonzero upper half (an injected fault's scaled
    /// A_z) takes the whole products.
    fn similar(&mut self, target: Target, basis: &Eigenbasis) {
        let out = match target {
            Target::First => &mut self.b1,
            Target::Second => &mut self.b2,
        };
        let size = self.change.nrows();
        let n = size / 2;
        let columns = self.change.as_slice().chunks_exact(size);
        let upper_zero = columns.clone().all(|c| c[..n].iter().all(|&x| x == 0.0));
        if !upper_zero {
            gemm(&mut self.product, 1.0, &self.change, &basis.v, 0.0);
            gemm(out, 1.0, &basis.v_inverse, &self.product, 0.0);
            return;
        }
        let lower = self.lower_change.as_mut_slice().chunks_exact_mut(size - n);
        for (target, column) in lower.zip(columns) {
            target.copy_from_slice(&column[n..]);
        }
        gemm(
            &mut self.lower_product,
            1.0,
            &self.lower_change,
            &basis.v,
            0.0,
        );
        self.inverse_right
            .as_mut_slice()
            .copy_from_slice(&basis.v_inverse.as_slice()[n * size..]);
        gemm(out, 1.0, &self.inverse_right, &self.lower_product, 0.0);
    }
}

/// exp(Ω̃_r) (`f.omega_real`, Ω̃ in the real form) into `f.exp` by its Taylor series to the
/// smallest degree p with ‖Ω̃‖₁^{p+1}/(p+1)! ≤ 10⁻¹⁷ (‖Ω̃‖₁ < 0.5 in the complex frame, so
/// p ≤ 13; in the real form the remainder is at most κ₁(T) = 2 times that), in powers of Ω̃²
/// (Paterson & Stockmeyer 1973): Σ cₖΩ̃ᵏ = B₀ + Ω̃²(B₁ + Ω̃²(… + Ω̃²B_m)) with
/// Bⱼ = c₂ⱼI + c₂ⱼ₊₁Ω̃ and the last block up to c_pΩ̃², so 1 + ⌈p/2⌉ − 1 products instead of p
/// (2 at the boost's usual p = 4).
fn taylor_exp(f: &mut Frame, norm: f64) {
    let (mut degree, mut remainder) = (1usize, norm * norm / 2.0);
    while remainder > 1e-17 && degree < 13 {
        degree += 1;
        remainder *= norm / (degree as f64 + 1.0);
    }
    let coefficient = |k: usize| 1.0 / (1..=k).map(|i| i as f64).product::<f64>();
    // Ω̃² into `square` (unused at p = 1, where ‖Ω̃‖₁ < 5e-9).
    gemm(&mut f.square, 1.0, &f.omega_real, &f.omega_real, 0.0);
    let blocks = degree.div_ceil(2).saturating_sub(1);
    // R = the last block: degrees 2m … p as c I + c' Ω̃ + c'' Ω̃².
    let last = 2 * blocks;
    let weights = [0, 1, 2].map(|k| {
        if last + k <= degree {
            coefficient(last + k)
        } else {
            0.0
        }
    });
    elementwise(&mut f.exp, &f.omega_real, &f.square, |o, w, s| {
        *o = w * weights[1] + s * weights[2];
    });
    add_identity(&mut f.exp, weights[0]);
    for j in (0..blocks).rev() {
        gemm(&mut f.work, 1.0, &f.square, &f.exp, 0.0);
        let (c0, c1) = (coefficient(2 * j), coefficient(2 * j + 1));
        elementwise(&mut f.exp, &f.work, &f.omega_real, |o, r, w| {
            *o = r + w * c1
        });
        add_identity(&mut f.exp, c0);
    }
}

/// e^{xλₖ} into `half` and e^{−xλₖ} into `inverse`, each the polar form e^{±x Re λ}(cos, ±sin)
/// of one sine and cosine of x Im λ (the two exponentials of `Complex::exp` share them), and a
/// pair's second member the conjugates of its first's (λₖ̄ = conj λₖ).
fn half_exponentials(
    lambda: &[C64],
    partners: &[usize],
    x: f64,
    half: &mut Vec<C64>,
    inverse: &mut Vec<C64>,
) {
    half.clear();
    inverse.clear();
    for (k, l) in lambda.iter().enumerate() {
        let k_bar = partners[k];
        if k_bar < k {
            let (h, i) = (half[k_bar].conj(), inverse[k_bar].conj());
            half.push(h);
            inverse.push(i);
            continue;
        }
        let z = l * x;
        if !z.re.is_finite() {
            // Complex::exp's own corner cases.
            half.push(z.exp());
            inverse.push((-z).exp());
            continue;
        }
        let (sin, cos) = z.im.sin_cos();
        let (grow, decay) = (z.re.exp(), (-z.re).exp());
        half.push(C64::new(grow * cos, grow * sin));
        inverse.push(C64::new(decay * cos, decay * -sin));
    }
}

/// `apply`(oᵢⱼ, aᵢⱼ, bᵢⱼ) for every entry, over the contiguous storage (nalgebra's matrix
/// iterators step by strides and do not vectorise).
fn elementwise(
    out: &mut DMatrix<f64>,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    apply: impl Fn(&mut f64, f64, f64),
) {
    assert!(
        out.shape() == a.shape() && a.shape() == b.shape(),
        "elementwise: shapes"
    );
    for (o, (&x, &y)) in out
        .as_mut_slice()
        .iter_mut()
        .zip(a.as_slice().iter().zip(b.as_slice()))
    {
        apply(o, x, y);
    }
}

/// m ← m + c·I.
fn add_identity(m: &mut DMatrix<f64>, c: f64) {
    for i in 0..m.nrows() {
        m[(i, i)] += c;
    }
}

/// W₀(d) = ∫_{−x}^{x} e^{τd} dτ, W₁(d) = ∫ τe^{τd} dτ and W₂(d) = ∫ τ²e^{τd} dτ, given e^{±xd}:
/// the closed forms 2sinh(xd)/d, (2x/d)cosh xd − (2/d²)sinh xd and (2x²/d)sinh xd −
/// (4x/d²)cosh xd + (4/d³)sinh xd, by their power series where |xd| < 1 (the closed forms
/// cancel there).
fn filon(d: C64, x: f64, exp_xd: C64, exp_minus_xd: C64) -> (C64, C64, C64) {
    let xd = d * x;
    if xd.norm_sqr() < 1.0 {
        // W₀ = Σ_{k even} dᵏ/k! · 2x^{k+1}/(k+1), W₁ = Σ_{k odd} dᵏ/k! · 2x^{k+2}/(k+2),
        // W₂ = Σ_{k even} dᵏ/k! · 2x^{k+3}/(k+3); the terms (xd)ᵏ/k! fall from k = 1 on
        // (|xd| < 1), so the sum stops at the first below 1e-20 (all of them beyond k = 21).
        let zero = C64::new(0.0, 0.0);
        let (mut w0, mut w1, mut w2) = (zero, zero, zero);
        let mut term = C64::new(1.0, 0.0); // (xd)ᵏ/k!
        for k in 0..22 {
            if k % 2 == 1 {
                w1 += term * (2.0 * x * x / (k as f64 + 2.0));
            } else {
                w0 += term * (2.0 * x / (k as f64 + 1.0));
                w2 += term * (2.0 * x * x * x / (k as f64 + 3.0));
            }
            term *= xd / (k as f64 + 1.0);
            if term.norm_sqr() < 1e-40 {
                break;
            }
        }
        return (w0, w1, w2);
    }
    // The same forms nested in r = 1/d: W₀ = 2r sinh, W₁ = r(2x cosh − W₀), W₂ = x²W₀ − 2rW₁
    // (three complex products and one division).
    let r = C64::new(1.0, 0.0) / d;
    let w0 = (exp_xd - exp_minus_xd) * r;
    let w1 = ((exp_xd + exp_minus_xd) * x - w0) * r;
    let w2 = w0 * (x * x) - w1 * r * 2.0;
    (w0, w1, w2)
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
            let zero = C64::new(0.0, 0.0);
            let (mut s0, mut s1, mut s2) = (zero, zero, zero);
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
                s0 += e * weight;
                s1 += e * (weight * tau);
                s2 += e * (weight * tau * tau);
            }
            s0 *= step / 3.0;
            s1 *= step / 3.0;
            s2 *= step / 3.0;
            let (w0, w1, w2) = filon(d, x, (d * x).exp(), (-d * x).exp());
            assert!((w0 - s0).norm() < 1e-9 * x, "W0({d}): {w0} vs {s0}");
            assert!((w1 - s1).norm() < 1e-9 * x * x, "W1({d}): {w1} vs {s1}");
            assert!((w2 - s2).norm() < 1e-9 * x * x * x, "W2({d}): {w2} vs {s2}");
        }
    }
}
