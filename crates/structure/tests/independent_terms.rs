//! Each term of M, C, K against integrals written here from the equations alone.
//!
//! The assembly's own "direct" path shares the density and field helpers, the quadrature and the
//! sampled basis with the affine path, so it tests only the affine sum. The reference in this
//! file shares nothing with the crate but the public `assemble`:
//!
//! - mode shapes in the *symmetric/antisymmetric* form about the mid-span u = x − l/2 (not the
//!   crate's end-based stable form), with their own roots;
//! - the default vehicle's ρ(x), EI(x) and R(x) = ∫ₓˡρ written from docs/model.md §7 (R in closed
//!   form: ρ is piecewise linear);
//! - composite Simpson quadrature, with its error estimated by Richardson (h → h/2) so each
//!   tolerance is justified by a number the test itself computes;
//! - the transport parts through their integrated-by-parts forms, which need no ρₓ and so no point
//!   terms: a dropped or wrong point term at the fuel edge or the section jump shows up here.
//!
//! Identities used (φ's are free-free, ρ piecewise smooth, integration by parts distributional):
//!
//! - C/v  = ∫(2ρφᵢφⱼ′ + ρₓφᵢφⱼ) = [ρφᵢφⱼ]₀ˡ + ∫ρ(φᵢφⱼ′ − φᵢ′φⱼ)
//! - K^v  = ∫(ρφᵢφⱼ″ + ρₓφᵢφⱼ′) = [ρφᵢφⱼ′]₀ˡ − ∫ρφᵢ′φⱼ′          (the v² part of K)
//! - K^a  = ∫Rφᵢφⱼ″                                                (the v̇ part of K)

use nalgebra::DMatrix;
use std::path::Path;
use structure::*;

/// The paper's speed of sound (m/s): Mach = v/340 gives its Ma 5.4 (docs/model.md §6).
const SPEED_OF_SOUND_M_S: f64 = 340.0;
/// Fuel on segments a and b at the start (kg/m), docs/model.md §7.
const FULL_FUEL_KG_M: f64 = 250.8;
/// T_ref (K), docs/model.md §3.
const T_REF_K: f64 = 293.15;

// ---------------------------------------------------------------------------------------------
// Mode shapes, from the mid-span form.
// ---------------------------------------------------------------------------------------------

/// The j-th (1-based) root L of cosh L·cos L = 1 by bisection on the mid-span form: odd j are
/// symmetric about the middle (tan(L/2) + tanh(L/2) = 0), even j antisymmetric
/// (tan(L/2) − tanh(L/2) = 0); each root lies within 0.5 of (j + ½)π.
fn root(j: usize) -> f64 {
    let f = |big_l: f64| {
        let (s, c) = (0.5 * big_l).sin_cos();
        let t = (0.5 * big_l).tanh();
        if j % 2 == 1 { s + t * c } else { s - t * c }
    };
    let centre = (j as f64 + 0.5) * std::f64::consts::PI;
    let (mut lo, mut hi) = (centre - 0.5, centre + 0.5);
    assert!(f(lo) * f(hi) < 0.0, "no sign change around root {j}");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    0.5 * (lo + hi)
}

/// φⱼ, φⱼ′, φⱼ″ on [0, l] with φⱼ(0) = 1. With λ = L/l, u = x − l/2 and h = l/2:
/// symmetric  S = cos(λh)·cosh(λu)/cosh(λh) + cos(λu),                 S(−h) = 2cos(λh);
/// antisym.   A = sin(λh)·sinh(λu)/cosh(λh) + tanh(λh)·sin(λu),        A(−h) = −2 sin(λh)tanh(λh).
/// Both satisfy φ″ = φ‴ = 0 at u = ±h when L is the root; |cosh(λu)/cosh(λh)| ≤ 1, so nothing
/// overflows or cancels.
#[derive(Clone, Copy)]
struct Mode {
    lambda: f64,
    half: f64,
    symmetric: bool,
    norm: f64,
}

impl Mode {
    fn new(j: usize, l: f64) -> Self {
        let lambda = root(j) / l;
        let half = 0.5 * l;
        let symmetric = j % 2 == 1;
        let norm = if symmetric {
            2.0 * (lambda * half).cos()
        } else {
            -2.0 * (lambda * half).sin() * (lambda * half).tanh()
        };
        Self {
            lambda,
            half,
            symmetric,
            norm,
        }
    }

    /// (φ, φ′, φ″) at x.
    fn at(&self, x: f64) -> [f64; 3] {
        let (lam, h) = (self.lambda, self.half);
        let u = x - h;
        let ch = (lam * u).cosh() / (lam * h).cosh();
        let sh = (lam * u).sinh() / (lam * h).cosh();
        let (s, c) = (lam * u).sin_cos();
        let v = if self.symmetric {
            let k = (lam * h).cos();
            [k * ch + c, lam * (k * sh - s), lam * lam * (k * ch - c)]
        } else {
            let (k, t) = ((lam * h).sin(), (lam * h).tanh());
            [
                k * sh + t * s,
                lam * (k * ch + t * c),
                lam * lam * (k * sh - t * s),
            ]
        };
        v.map(|w| w / self.norm)
    }
}

// ---------------------------------------------------------------------------------------------
// The default vehicle, from docs/model.md §7.
// ---------------------------------------------------------------------------------------------

/// Segment ends of the default vehicle (m): a [0, 2], b [2, 3.5], c [3.5, 6], d [6, 8].
const BREAKS_M: [f64; 5] = [0.0, 2.0, 3.5, 6.0, 8.0];
const E0_PA: f64 = 100e9;
const RHO_STAR_KG_M3: f64 = 600.0;
const ALPHA_E_1_K: f64 = -4e-4;

/// (A, I) of segment k (0 = a … 3 = d) at x (m², m⁴), its formulas valid on the closed segment.
fn segment_section(k: usize, x: f64) -> (f64, f64) {
    let pi = std::f64::consts::PI;
    let tube = |d: f64, t: f64| {
        let di = d - 2.0 * t;
        (
            pi / 4.0 * (d * d - di * di),
            pi / 64.0 * (d.powi(4) - di.powi(4)),
        )
    };
    let boxed = |w: f64, h: f64, t: f64| {
        let (wi, hi) = (w - 2.0 * t, h - 2.0 * t);
        (w * h - wi * hi, (w * h.powi(3) - wi * hi.powi(3)) / 12.0)
    };
    let a = tube(0.8, 0.08);
    let c = boxed(0.8, 0.8, 0.05);
    match k {
        0 => a,
        1 => {
            let s = (x - 2.0) / 1.5;
            (a.0 + s * (c.0 - a.0), a.1 + s * (c.1 - a.1))
        }
        2 => c,
        _ => boxed(0.8, 0.8 - 0.32 * (x - 6.0), 0.08),
    }
}

/// The segment holding x (at an interior end, the one that starts there).
fn segment_index(x: f64) -> usize {
    BREAKS_M[1..4].iter().filter(|&&b| x >= b).count()
}

/// (A, I) of the default vehicle at x.
fn x51a_section(x: f64) -> (f64, f64) {
    segment_section(segment_index(x), x)
}

/// ρ on segment k at x: ρ*A + fuel on a and b (kg/m).
fn segment_rho(k: usize, x: f64, fuel_kg_m: f64) -> f64 {
    RHO_STAR_KG_M3 * segment_section(k, x).0 + if k <= 1 { fuel_kg_m } else { 0.0 }
}

/// ρ(x) of the default vehicle.
fn x51a_rho(x: f64, fuel_kg_m: f64) -> f64 {
    segment_rho(segment_index(x), x, fuel_kg_m)
}

/// R(x) = ∫ₓˡρ. ρ is linear inside each segment (A is: the blend by construction, the wedge
/// because A = 2t·h + 2t(w − 2t) with h linear), so the trapezoid is exact segment by segment.
fn x51a_remaining(x: f64, fuel_kg_m: f64) -> f64 {
    (0..4)
        .map(|k| {
            let (a, b) = (BREAKS_M[k].max(x), BREAKS_M[k + 1]);
            if a < b {
                0.5 * (b - a) * (segment_rho(k, a, fuel_kg_m) + segment_rho(k, b, fuel_kg_m))
            } else {
                0.0
            }
        })
        .sum()
}

/// ρ at the nose tip (x = l): the wedge's section at h = 0.16 m (inner height 0).
fn rho_tip() -> f64 {
    segment_rho(3, 8.0, 0.0)
}

// ---------------------------------------------------------------------------------------------
// Composite Simpson with a Richardson error estimate.
// ---------------------------------------------------------------------------------------------

/// An n×n integrand: f(x, i, j, φ) with φ[k] = (φₖ, φₖ′, φₖ″) at x.
type Integrand<'a> = &'a dyn Fn(f64, usize, usize, &[[f64; 3]]) -> f64;

/// ∫ f over each piece [bₖ, bₖ₊₁] with `per_piece` (even) Simpson intervals; f(x, i, j) gives
/// the n×n integrand at x, evaluated strictly inside the piece at its ends (one-sided limits).
fn simpson(
    breaks: &[f64],
    per_piece: usize,
    n: usize,
    f: Integrand<'_>,
    modes: &[Mode],
) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(n, n);
    for w in breaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let h = (b - a) / per_piece as f64;
        for p in 0..=per_piece {
            let weight = if p == 0 || p == per_piece {
                1.0
            } else if p % 2 == 1 {
                4.0
            } else {
                2.0
            };
            // One-sided: nudge the ends into the piece so jumps are taken from inside.
            let x = if p == 0 {
                a + 1e-12 * (b - a)
            } else if p == per_piece {
                b - 1e-12 * (b - a)
            } else {
                a + p as f64 * h
            };
            let phi: Vec<[f64; 3]> = modes.iter().map(|m| m.at(x)).collect();
            for i in 0..n {
                for j in 0..n {
                    out[(i, j)] += weight * h / 3.0 * f(x, i, j, &phi);
                }
            }
        }
    }
    out
}

/// The integral at 2·`per_piece` and its Richardson error estimate |I_h/2 − I_h|/15 (Simpson
/// is fourth order), as a fraction of the largest entry.
fn integral(
    breaks: &[f64],
    per_piece: usize,
    modes: &[Mode],
    f: Integrand<'_>,
) -> (DMatrix<f64>, f64) {
    let n = modes.len();
    let coarse = simpson(breaks, per_piece, n, f, modes);
    let fine = simpson(breaks, 2 * per_piece, n, f, modes);
    let error = (&fine - &coarse).amax() / 15.0 / fine.amax();
    (fine, error)
}

/// max |a − b| / max |b|.
fn relative_error(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

fn modes_of(n: usize, l: f64) -> Vec<Mode> {
    (1..=n).map(|j| Mode::new(j, l)).collect()
}

fn x51a_model(n: usize) -> StructuralModel {
    StructuralModel::new(&Vehicle::x51a(), ModelSwitches::default(), n, vec![])
}

fn x51a_state(speed_m_s: f64, accel_m_s2: f64, fuel_kg_m: f64) -> LoadState {
    LoadState {
        speed_m_s,
        accel_m_s2,
        fuel_kg_m: vec![fuel_kg_m],
        thermal_weights: vec![],
        ..Default::default()
    }
}

/// Simpson intervals per segment: h ≤ 1 mm on the 2.5 m segment (then h/2 for the answer).
const PER_PIECE: usize = 2500;

/// Agreement required of a matrix with its independent reference, as a fraction of the largest
/// entry. Each test asserts that the Richardson estimate of its Simpson error is below 1e-11
/// (1e-10 for the steep reconstruction profile, which then agrees to 2e-14); the composite
/// 12-point Gauss rule is converged to ~1e-13 (`quadrature_is_converged` in validation.rs);
/// measured differences are 3e-15 to 4e-13. 1e-10 sits well above both and still sees any
/// wrong term: the smallest term guarded here, a point term, is ~0.1 of its matrix.
const TOLERANCE: f64 = 1e-10;

// ---------------------------------------------------------------------------------------------
// Tests.
// ---------------------------------------------------------------------------------------------

/// The reference itself: the mid-span roots are the docs/model.md §3 values (printed to 10
/// decimals, so 1e-10), and the shapes are mass-orthonormal as ∫φᵢφⱼ = (l/4)δᵢⱼ on a uniform
/// beam (Blevins 1979, Table 8-1, with φ(0) = 1 instead of 2).
#[test]
fn the_independent_reference_reproduces_the_free_free_modes() {
    for (j, expected) in [(1, 4.7300407449), (2, 7.8532046241), (3, 10.9956078380)] {
        assert!((root(j) - expected).abs() < 1e-10, "root {j} = {}", root(j));
    }
    let l = 8.0;
    let modes = modes_of(8, l);
    let (mass, error) = integral(&[0.0, l], 8000, &modes, &|_, i, j, p| p[i][0] * p[j][0]);
    assert!(error < 1e-12, "quadrature error {error:e}");
    let expected = DMatrix::identity(8, 8) * (l / 4.0);
    assert!(relative_error(&mass, &expected) < 1e-11, "{mass:.3e}");
    for m in &modes {
        let [v, _, curv] = m.at(0.0);
        assert!((v - 1.0).abs() < 1e-14 && curv.abs() < 1e-9 * m.lambda.powi(2));
    }
}

/// Defect guarded: a sign flip, a wrong factor or the deletion of the acceleration term v̇∫Rφᵢφⱼ″.
/// (Its K(1,1) share on the default vehicle is ~1e-6 of K, so frequency checks cannot see it.)
///
/// Uniform beam (EI = ρA = l = 1): R(x) = ρA(l − x), so K(0, a) − K(0, 0) = a·∫(l − x)φᵢφⱼ″,
/// here by the independent quadrature. A compressive axial force (thrust at the aft end) lowers
/// the bending stiffness: K(1,1) must fall for a > 0.
#[test]
fn acceleration_term_of_a_uniform_beam_is_the_closed_form_integral() {
    let n = 6;
    let model = StructuralModel::new(
        &structure::reference::uniform_beam(),
        ModelSwitches::default(),
        n,
        vec![],
    );
    let modes = modes_of(n, 1.0);
    let (expected, error) = integral(&[0.0, 1.0], 4000, &modes, &|x, i, j, p| {
        (1.0 - x) * p[i][0] * p[j][2]
    });
    assert!(error < 1e-12, "quadrature error {error:e}");
    let at = |a: f64| {
        model
            .assemble(&LoadState {
                accel_m_s2: a,
                ..Default::default()
            })
            .stiffness
    };
    let a = 3.0;
    let per_accel = (at(a) - at(0.0)) / a;
    let err = relative_error(&per_accel, &expected);
    assert!(
        err < TOLERANCE,
        "K^a off by {err:e}\nmodel {per_accel:.6}\nreference {expected:.6}"
    );
    assert!(
        at(a)[(0, 0)] < at(0.0)[(0, 0)],
        "K(1,1) must fall under acceleration"
    );
    assert!(expected[(0, 0)] < 0.0);
}

/// Defect guarded: the acceleration term of a non-uniform vehicle — R(x) = ∫ₓˡρ summed in the
/// wrong direction (from the aft end), the fuel missing from R, a sign or a factor.
///
/// Default vehicle, full and empty fuel: (K(0, a) − K(0, 0))/a against ∫Rφᵢφⱼ″ with R in closed
/// form. (a = 1e4 m/s² keeps the round-off of K(0, a) − K(0, 0), with K_E ≈ 3e8, below 1e-12 of
/// K^a.)
#[test]
fn acceleration_term_of_the_default_vehicle_matches_an_independent_integral() {
    let n = 6;
    let model = x51a_model(n);
    let modes = modes_of(n, 8.0);
    for fuel in [FULL_FUEL_KG_M, 0.0] {
        let (expected, error) = integral(&BREAKS_M, PER_PIECE, &modes, &|x, i, j, p| {
            x51a_remaining(x, fuel) * p[i][0] * p[j][2]
        });
        assert!(error < 1e-11, "quadrature error {error:e}");
        let a = 1e4;
        let k0 = model.assemble(&x51a_state(0.0, 0.0, fuel)).stiffness;
        let ka = model.assemble(&x51a_state(0.0, a, fuel)).stiffness;
        let per_accel = (ka - k0) / a;
        let err = relative_error(&per_accel, &expected);
        assert!(
            err < TOLERANCE,
            "fuel {fuel}: K^a off by {err:e}\nmodel {per_accel:.4}\nreference {expected:.4}"
        );
        assert!(expected[(0, 0)] < 0.0, "K^a(1,1) = {}", expected[(0, 0)]);
    }
}

/// Defect guarded: the centripetal part of K — its ρφᵢφⱼ″ integrand, the ρₓφᵢφⱼ′ term inside
/// segments, and the point terms Δρ·φᵢφⱼ′ at the fuel edge (x = 3.5 m) and at the section jump
/// (x = 6 m: dropping that one moves the critical Mach only to 5.406, inside the paper's window).
///
/// K^v = (K(v, 0) − K(0, 0))/v² against [ρφᵢφⱼ′]₀ˡ − ∫ρφᵢ′φⱼ′, which needs no ρₓ at all.
/// The point terms are O(0.1) of K^v, so each is seen with nine digits to spare.
#[test]
fn centripetal_term_equals_its_integrated_by_parts_form() {
    let n = 6;
    let model = x51a_model(n);
    let modes = modes_of(n, 8.0);
    for fuel in [FULL_FUEL_KG_M, 100.0, 0.0] {
        let (interior, error) = integral(&BREAKS_M, PER_PIECE, &modes, &|x, i, j, p| {
            x51a_rho(x, fuel) * p[i][1] * p[j][1]
        });
        assert!(error < 1e-11, "quadrature error {error:e}");
        let (tip, aft) = (modes_at(&modes, 8.0), modes_at(&modes, 0.0));
        let (tip_rho, aft_rho) = (rho_tip(), x51a_rho(0.0, fuel));
        let expected = DMatrix::from_fn(n, n, |i, j| {
            tip_rho * tip[i][0] * tip[j][1] - aft_rho * aft[i][0] * aft[j][1]
        }) - interior;
        let v = 1000.0;
        let k0 = model.assemble(&x51a_state(0.0, 0.0, fuel)).stiffness;
        let kv = model.assemble(&x51a_state(v, 0.0, fuel)).stiffness;
        let per_v2 = (kv - k0) / (v * v);
        let err = relative_error(&per_v2, &expected);
        assert!(
            err < TOLERANCE,
            "fuel {fuel}: K^v off by {err:e}\nmodel {per_v2:.4}\nreference {expected:.4}"
        );
    }
}

/// Defect guarded: C's Coriolis integrand 2ρφᵢφⱼ′, its density-gradient term and its point
/// terms (the C + Cᵀ identity sees only the symmetric part; this sees all of C).
///
/// C/v against [ρφᵢφⱼ]₀ˡ + ∫ρ(φᵢφⱼ′ − φᵢ′φⱼ).
#[test]
fn damping_equals_its_integrated_by_parts_form() {
    let n = 6;
    let model = x51a_model(n);
    let modes = modes_of(n, 8.0);
    for fuel in [FULL_FUEL_KG_M, 0.0] {
        let (interior, error) = integral(&BREAKS_M, PER_PIECE, &modes, &|x, i, j, p| {
            x51a_rho(x, fuel) * (p[i][0] * p[j][1] - p[i][1] * p[j][0])
        });
        assert!(error < 1e-11, "quadrature error {error:e}");
        let (tip, aft) = (modes_at(&modes, 8.0), modes_at(&modes, 0.0));
        let (tip_rho, aft_rho) = (rho_tip(), x51a_rho(0.0, fuel));
        let expected = DMatrix::from_fn(n, n, |i, j| {
            tip_rho * tip[i][0] * tip[j][0] - aft_rho * aft[i][0] * aft[j][0]
        }) + interior;
        let v = 500.0;
        let per_v = model.assemble(&x51a_state(v, 0.0, fuel)).damping / v;
        let err = relative_error(&per_v, &expected);
        assert!(
            err < TOLERANCE,
            "fuel {fuel}: C/v off by {err:e}\nmodel {per_v:.4}\nreference {expected:.4}"
        );
    }
}

/// Defect guarded: the mass and elastic integrands (ρφᵢφⱼ, EIφᵢ″φⱼ″), the section formulas of
/// the four segments, the blend, the wedge's taper, the fuel region's extent.
#[test]
fn mass_and_elastic_stiffness_match_independent_integrals() {
    let n = 6;
    let model = x51a_model(n);
    let modes = modes_of(n, 8.0);
    for fuel in [FULL_FUEL_KG_M, 0.0] {
        let (mass, e1) = integral(&BREAKS_M, PER_PIECE, &modes, &|x, i, j, p| {
            x51a_rho(x, fuel) * p[i][0] * p[j][0]
        });
        let (elastic, e2) = integral(&BREAKS_M, PER_PIECE, &modes, &|x, i, j, p| {
            E0_PA * x51a_section(x).1 * p[i][2] * p[j][2]
        });
        assert!(e1 < 1e-11 && e2 < 1e-11, "quadrature errors {e1:e} {e2:e}");
        let at_rest = model.assemble(&x51a_state(0.0, 0.0, fuel));
        let em = relative_error(&at_rest.mass, &mass);
        let ek = relative_error(&at_rest.stiffness, &elastic);
        assert!(em < TOLERANCE, "fuel {fuel}: M off by {em:e}");
        assert!(ek < TOLERANCE, "fuel {fuel}: K_E off by {ek:e}");
    }
}

/// Defect guarded: any error in K_E or K^v that moves the paper's critical speed (K(1,1) = 0)
/// by less than the paper's ±0.2 reading resolution.
///
/// Paper case (full fuel, v̇ = 0, cold): K(1,1)(v) = K_E(1,1) + v²K^v(1,1), so the independent
/// critical Mach is √(−K_E/K^v)/340. The review for this test (an independent quadrature)
/// found Ma 5.3464; our reference must give that to its four printed decimals, and
/// the crate's zero of K(1,1) must agree with our reference to 1e-8 (both sides are integrals
/// within [`TOLERANCE`] of each other, which moves v_c by less than 1e-10 relative).
#[test]
fn critical_mach_of_k11_matches_an_independent_computation() {
    let modes = modes_of(6, 8.0);
    let (elastic, _) = integral(&BREAKS_M, PER_PIECE, &modes, &|x, i, j, p| {
        E0_PA * x51a_section(x).1 * p[i][2] * p[j][2]
    });
    let (interior, _) = integral(&BREAKS_M, PER_PIECE, &modes, &|x, i, j, p| {
        x51a_rho(x, FULL_FUEL_KG_M) * p[i][1] * p[j][1]
    });
    let (tip, aft) = (modes[0].at(8.0), modes[0].at(0.0));
    let k_v = rho_tip() * tip[0] * tip[1]
        - x51a_rho(0.0, FULL_FUEL_KG_M) * aft[0] * aft[1]
        - interior[(0, 0)];
    let independent = (-elastic[(0, 0)] / k_v).sqrt() / SPEED_OF_SOUND_M_S;
    assert!(
        (independent - 5.3464).abs() < 5e-5,
        "independent critical Mach {independent}"
    );

    let model = x51a_model(6);
    let k11 = |mach: f64| {
        model
            .assemble(&x51a_state(mach * SPEED_OF_SOUND_M_S, 0.0, FULL_FUEL_KG_M))
            .stiffness[(0, 0)]
    };
    let (mut lo, mut hi) = (4.0, 7.0);
    assert!(k11(lo) > 0.0 && k11(hi) < 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if k11(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    assert!(
        (lo - independent).abs() < 1e-8,
        "crate {lo} vs independent {independent}"
    );
}

/// A uniform beam EI = ρA = l = 1 (as `reference::uniform_beam`) with α_E = −4e-4 1/K.
fn heated_uniform_beam() -> Vehicle {
    let text = r#"name = "uniform beam with thermal softening"
[material]
youngs_modulus_pa = 12.0
density_kg_m3 = 1.0
thermoelastic_coefficient_1_k = -4e-4
[[segment]]
name = "beam"
length_m = 1.0
section = { shape = "square_tube", side_m = 1.0, wall_m = 0.5 }
"#;
    Vehicle::from_toml_str(text, Path::new("independent_terms::heated_uniform_beam"))
        .expect("valid vehicle")
}

/// Defect guarded: a wrong α_E, a wrong ΔT scale or weight in the thermal part of K, or the
/// table interpolation reading the wrong interval.
///
/// Uniform beam, linear ΔT(x) = T₀ + T₁x/l given as a two-row table: φⱼ″² is symmetric about
/// the mid-span for free-free modes and ∫φⱼ″² = λⱼ⁴∫φⱼ² = λⱼ⁴l/4, so in closed form
/// K_th(j,j) = α_E·EI·(T₀ + T₁/2)·(λⱼl)⁴/(4l³). Weight w scales it linearly.
/// 1e-9 relative: the crate's K is converged to ~1e-13 and λⱼ is exact to 1e-15.
#[test]
fn thermal_stiffness_of_a_uniform_beam_with_linear_heating_is_the_closed_form() {
    let (t0, t1) = (150.0, 500.0);
    let profile = TemperatureProfile::Shape(trajectory::ThermalShape {
        x_over_l: vec![0.0, 1.0],
        delta_t_k: vec![t0, t0 + t1],
    });
    let n = 5;
    let model = StructuralModel::new(
        &heated_uniform_beam(),
        ModelSwitches::default(),
        n,
        vec![profile],
    );
    let k = |w: f64| {
        model
            .assemble(&LoadState {
                thermal_weights: vec![w],
                ..Default::default()
            })
            .stiffness
    };
    let (cold, w) = (k(0.0), 0.7);
    let hot = k(w);
    for j in 0..n {
        let big_l = root(j + 1);
        let expected = ALPHA_E_1_K * w * (t0 + 0.5 * t1) * big_l.powi(4) / 4.0;
        let got = hot[(j, j)] - cold[(j, j)];
        assert!(
            (got - expected).abs() < 1e-9 * expected.abs(),
            "mode {}: ΔK = {got}, closed form {expected}",
            j + 1
        );
        // E = E₀(1 + α_E ΔT): the cold diagonal is EI(λl)⁴/4.
        assert!((cold[(j, j)] - big_l.powi(4) / 4.0).abs() < 1e-9 * cold[(j, j)]);
    }
    // The whole matrix against ∫α_E·w·ΔT(x)·φᵢ″φⱼ″ by Simpson over the independent modes. The
    // entries between a symmetric and an antisymmetric mode come from the T₁x/l part alone and
    // change sign if the table is read mirrored, which the diagonal above cannot see.
    let modes = modes_of(n, 1.0);
    let f = |x: f64, i: usize, j: usize, phi: &[[f64; 3]]| {
        ALPHA_E_1_K * w * (t0 + t1 * x) * phi[i][2] * phi[j][2]
    };
    let (expected, error) = integral(&[0.0, 1.0], 400, &modes, &f);
    assert!(error < 1e-10, "Simpson's estimate {error:e}");
    assert!(
        expected[(0, 1)].abs() > 1e-3 * expected.amax(),
        "the test needs a coupling between modes 1 and 2: {expected}"
    );
    let got = &hot - &cold;
    let off = relative_error(&got, &expected);
    assert!(
        off < 1e-8,
        "ΔK off the integral by {off:e}: {got} vs {expected}"
    );
}

/// Defect guarded: ΔT of a station read from the wrong row interval, from one side only, or
/// without subtracting T_ref; and the thermal integrand of the default vehicle.
///
/// A hand-made station with rows that are *not* on one line: the profile between rows must be
/// the hand-computed interpolation of the two-side mean minus T_ref, and the default vehicle's
/// K_th must equal ∫E₀α_E·ΔT(x)·I(x)φᵢ″φⱼ″ with ΔT interpolated here. The table knots are
/// quadrature breakpoints of the crate, so its rule is exact piecewise; ours gets the knots as
/// Simpson breakpoints too.
#[test]
fn thermal_stiffness_from_a_station_table_matches_an_independent_integral() {
    let station = trajectory::ThermalStation {
        mach: 2.0,
        source: "hand-made".into(),
        x_over_l: vec![0.0, 0.25, 0.5, 0.8, 1.0],
        windward_k: vec![400.0, 460.0, 700.0, 720.0, 1000.0],
        leeward_k: vec![350.0, 380.0, 500.0, 640.0, 800.0],
    };
    // Hand values: ΔT at the rows is mean − 293.15 = 81.85, 126.85, 306.85, 386.85, 606.85;
    // at x/l = 0.6 (a third of the way through [0.5, 0.8]): 306.85 + (386.85 − 306.85)/3.
    let profile = TemperatureProfile::Shape(trajectory::ThermalShape::from_station(&station));
    for (x, expected) in [
        (0.0, 81.85),
        (0.125, 104.35),
        (0.25, 126.85),
        (0.6, 306.85 + 80.0 / 3.0),
        (0.9, 496.85),
        (1.0, 606.85),
    ] {
        let got = profile.delta_t_k(x);
        assert!(
            (got - expected).abs() < 1e-9,
            "ΔT({x}) = {got}, expected {expected}"
        );
    }
    let delta_t = |x: f64| {
        let s = x / 8.0;
        let rows = [
            (0.0, 81.85),
            (0.25, 126.85),
            (0.5, 306.85),
            (0.8, 386.85),
            (1.0, 606.85),
        ];
        let k = rows.iter().rposition(|r| r.0 <= s).unwrap_or(0).min(3);
        let ((x0, t0), (x1, t1)) = (rows[k], rows[k + 1]);
        t0 + (s - x0) / (x1 - x0) * (t1 - t0)
    };
    let n = 6;
    let model = StructuralModel::new(&Vehicle::x51a(), ModelSwitches::default(), n, vec![profile]);
    let modes = modes_of(n, 8.0);
    let mut breaks: Vec<f64> = BREAKS_M.into();
    breaks.extend([0.25 * 8.0, 0.5 * 8.0, 0.8 * 8.0]);
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();
    let (expected, error) = integral(&breaks, PER_PIECE, &modes, &|x, i, j, p| {
        E0_PA * ALPHA_E_1_K * delta_t(x) * x51a_section(x).1 * p[i][2] * p[j][2]
    });
    assert!(error < 1e-11, "quadrature error {error:e}");
    let at = |w: f64| {
        model
            .assemble(&LoadState {
                speed_m_s: 0.0,
                accel_m_s2: 0.0,
                fuel_kg_m: vec![FULL_FUEL_KG_M],
                thermal_weights: vec![w],
                ..Default::default()
            })
            .stiffness
    };
    let w = 0.5;
    let per_weight = (at(w) - at(0.0)) / w;
    let err = relative_error(&per_weight, &expected);
    assert!(
        err < TOLERANCE,
        "K_th off by {err:e}\nmodel {per_weight:.4e}\nreference {expected:.4e}"
    );
}

/// Defect guarded: the thermal part built from the docs/model.md §6 formula with a wrong scale —
/// which a comparison of the tables with the same formula (validation.rs) cannot see.
///
/// Ma 2 station: T_w(s) = 880·((s + 0.1)/0.1)^(−1/8) K, s = l − x; leeward rise 0.75 of the
/// windward rise, so ΔT = 0.875·(T_w − T_ref). Against `reference::formula_profiles()[0]`.
/// The crate integrates this smooth profile on its ≤ l/16 pieces with 12 Gauss points; its
/// x-scale near the nose is s₀ = 0.1 m, so we also assert that doubling the crate's points
/// moves K_th by less than the tolerance.
#[test]
fn thermal_stiffness_from_the_reconstruction_formula_matches_an_independent_integral() {
    let delta_t = |x: f64| {
        let s = 8.0 - x;
        0.875 * (880.0 * ((s + 0.1) / 0.1).powf(-0.125) - T_REF_K)
    };
    let n = 6;
    let profile = structure::reference::formula_profiles().swap_remove(0);
    let model = |refinement: usize| {
        StructuralModel::with_refinement(
            &Vehicle::x51a(),
            ModelSwitches::default(),
            n,
            vec![profile.clone()],
            refinement,
        )
    };
    let per_weight = |m: &StructuralModel| {
        let state = |w: f64| LoadState {
            speed_m_s: 0.0,
            accel_m_s2: 0.0,
            fuel_kg_m: vec![FULL_FUEL_KG_M],
            thermal_weights: vec![w],
            ..Default::default()
        };
        m.assemble(&state(1.0)).stiffness - m.assemble(&state(0.0)).stiffness
    };
    let (coarse, fine) = (per_weight(&model(1)), per_weight(&model(2)));
    let modes = modes_of(n, 8.0);
    let (expected, error) = integral(&BREAKS_M, 4 * PER_PIECE, &modes, &|x, i, j, p| {
        E0_PA * ALPHA_E_1_K * delta_t(x) * x51a_section(x).1 * p[i][2] * p[j][2]
    });
    assert!(error < 1e-10, "quadrature error {error:e}");
    let refinement = relative_error(&coarse, &fine);
    let err = relative_error(&coarse, &expected);
    assert!(
        refinement < TOLERANCE,
        "crate's refinement moves K_th by {refinement:e}"
    );
    assert!(err < TOLERANCE, "K_th off by {err:e}");
}

fn modes_at(modes: &[Mode], x: f64) -> Vec<[f64; 3]> {
    modes.iter().map(|m| m.at(x)).collect()
}
