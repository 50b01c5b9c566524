//! The thrust operators and the piston-theory load (docs/model.md §3.8, §3.9) against numbers
//! from outside the code: Beal's flexible missile (AIAA J. 3(3), 1965), the piston-theory strip's
//! flutter boundary of docs/derivations/piston_strip.py (two discretisations that share nothing
//! with this crate), the rigid pitch's Rayleigh quotient, and the pressure's virtual work by a
//! quadrature written here.

use nalgebra::{DMatrix, DVector};
use structure::frozen::{LoadFindings, analyze_load, load_sweep};
use structure::reference::{uniform_beam, uniform_loaded_model};
use structure::terms::aerodynamic::PISTON_THEORY_MIN_MACH;
use structure::*;

/// v̇ alone (v = 0): the thrust's load on the uniform beam, T l²/EI = v̇ (m = 1).
fn accel(a: f64) -> LoadState {
    LoadState {
        accel_m_s2: a,
        ..Default::default()
    }
}

/// The first point of (lo, hi] where `event` holds, to 1e-9 of the bracket.
fn bisect(mut lo: f64, mut hi: f64, event: impl Fn(f64) -> bool) -> f64 {
    assert!(
        !event(lo) && event(hi),
        "[{lo}, {hi}] does not bracket the event"
    );
    while hi - lo > 1e-9 * hi {
        let mid = 0.5 * (lo + hi);
        if event(mid) { hi = mid } else { lo = mid }
    }
    hi
}

/// Defect guarded: a wrong follower operator (the boundary term's sign flipped or dropped, N(x)
/// dropped or with the wrong sign). Beal (1965): a uniform free-free beam under a follower thrust
/// flutters at T l²/EI = 109.69, modes 1 and 2 coalescing; docs/derivations/beal_follower.py
/// reproduces it (109.68919, Hermite FE and Chebyshev collocation agreeing to 8 digits). The
/// Galerkin solution on 10 free-free modes must be within 0.3 % (the bound asked of it); it is within
/// 0.03 % (109.703 at 10 modes, 1.2e-4 above).
#[test]
fn follower_thrust_flutters_at_beals_load_by_coalescence_of_modes_one_and_two() {
    let model = uniform_loaded_model(
        BasisKind::Paper,
        ThrustModel::Follower,
        Aerodynamics::None,
        10,
    );
    let coalesced = |a: f64| {
        analyze_load(&model, &accel(a), 0.0)
            .expect("frozen-time analysis")
            .undamped_coalesced()
    };
    let tau = bisect(50.0, 150.0, coalesced);
    let beal = 109.68919;
    assert!(
        (tau / beal - 1.0).abs() < 3e-3,
        "T l²/EI = {tau} at coalescence, Beal 109.69"
    );
    assert!(
        (tau / beal - 1.0).abs() < 3e-4,
        "T l²/EI = {tau}: not converged"
    );
    // Just past it, the complex pair is the lowest two (|μ| between the unloaded modes 1 and 2:
    // 500.56 and 3803.5; at coalescence Ω² = 532.38 in the derivation).
    let past = analyze_load(&model, &accel(tau * 1.001), 0.0).expect("frozen-time analysis");
    let complex: Vec<_> = past
        .undamped
        .iter()
        .filter(|u| u.eigenvalue.im.abs() > 1e-6 * u.eigenvalue.norm())
        .collect();
    assert_eq!(complex.len(), 2, "one pair coalesced");
    for u in complex {
        assert!(
            (u.eigenvalue.re - 532.38).abs() < 0.01 * 532.38,
            "coalescing at Ω² = {}, the derivation's 532.38",
            u.eigenvalue
        );
    }
    let lowest = past.undamped[..2]
        .iter()
        .all(|u| u.eigenvalue.im.abs() > 0.0);
    assert!(lowest, "the two lowest eigenvalues are the complex pair");
}

/// Defect guarded: the dead load given a boundary term, or N(x) with the wrong sign. A thrust of
/// fixed direction makes the rigid pitch φ = x − l/2 unstable at once: its Rayleigh quotient is
/// ∫N·1·1 / ∫ρ(x − l/2)² = (−v̇·ml/2)/(ml²/12) = −6v̇ (EI = m = l = 1). With the rigid-body
/// functions, any thrust > 0 diverges — through the sweep's own finding.
#[test]
fn dead_thrust_makes_the_rigid_pitch_diverge_for_any_thrust() {
    let model = uniform_loaded_model(
        BasisKind::WithRigidModes,
        ThrustModel::Dead,
        Aerodynamics::None,
        10,
    );
    let values = [0.0, 1e-3, 0.1, 1.0, 10.0];
    let loads: Vec<_> = values.iter().map(|&a| accel(a)).collect();
    let points = load_sweep(&model, &loads).expect("load sweep");
    let findings = LoadFindings::of(&points, &values, model.basis().rigid_count());
    assert_eq!(findings.divergence, Some(1e-3));
    // The elastic modes alone do not diverge until the first bending mode's stiffness is gone
    // (τ = 25.6 in the derivation): the divergence at 1e-3 is the rigid pitch's.
    assert!(!points[1].frozen.is_divergent());
    // At small thrust the pitch eigenvalue is the Rayleigh quotient −6v̇ to first order.
    let pitch = points[1]
        .frozen
        .undamped
        .iter()
        .map(|u| u.eigenvalue.re)
        .fold(f64::INFINITY, f64::min);
    assert!(
        (pitch / -6e-3 - 1.0).abs() < 1e-2,
        "pitch μ = {pitch}, −6v̇ = −6e-3"
    );
    // Without thrust nothing diverges (the rigid zeros are not divergence).
    assert!(!points[0].frozen.diverges_counting_rigid());
}

/// Defect guarded: the operators drifting apart from their derivation. By parts, the paper's
/// v̇∫Rφᵢφⱼ″ is the follower operator plus the transport term v̇∫ρφᵢφⱼ′, and the follower one is
/// the dead one plus −Tφᵢ(0)φⱼ′(0), T = v̇m; checked here on the uniform beam with the rigid
/// functions, the transport term by a Simpson quadrature of the basis written here.
#[test]
fn paper_thrust_is_follower_plus_transport_and_follower_is_dead_plus_the_end_term() {
    let a = 3.0;
    let k = |thrust| {
        let m = uniform_loaded_model(BasisKind::WithRigidModes, thrust, Aerodynamics::None, 8);
        m.assemble(&accel(a)).stiffness - m.assemble(&accel(0.0)).stiffness
    };
    let (paper, follower, dead) = (
        k(ThrustModel::Paper),
        k(ThrustModel::Follower),
        k(ThrustModel::Dead),
    );
    let basis = uniform_loaded_model(
        BasisKind::WithRigidModes,
        ThrustModel::Paper,
        Aerodynamics::None,
        8,
    )
    .basis()
    .clone();
    let n = basis.len();
    let transport = simpson_matrix(n, 1.0, |x| {
        let v = DVector::from_fn(n, |i, _| basis.evaluate(i, x).value);
        let d = DVector::from_fn(n, |i, _| basis.evaluate(i, x).slope);
        a * &v * d.transpose() // ρ = 1
    });
    let scale = paper.norm();
    assert!(
        (&paper - &follower - &transport).norm() < 1e-9 * scale,
        "paper − follower − v̇∫ρφφ′ = {:e} of ‖K‖",
        (&paper - &follower - &transport).norm() / scale
    );
    let phi0 = DVector::from_fn(n, |i, _| basis.evaluate(i, 0.0).value);
    let dphi0 = DVector::from_fn(n, |i, _| basis.evaluate(i, 0.0).slope);
    let end = -a * 1.0 * &phi0 * dphi0.transpose(); // T = v̇·m, m = 1
    assert!((&follower - &dead - end).norm() < 1e-12 * scale);
    // The dead operator is symmetric; the follower one is not.
    assert!((&dead - dead.transpose()).norm() < 1e-12 * scale);
    assert!((&follower - follower.transpose()).norm() > 1e-3 * scale);
}

/// Σ over a composite Simpson rule on [0, l] (2000 intervals) of `f(x)`·w.
fn simpson_matrix(n: usize, l: f64, f: impl Fn(f64) -> DMatrix<f64>) -> DMatrix<f64> {
    let intervals = 2000;
    let h = l / intervals as f64;
    let mut sum = DMatrix::zeros(n, n);
    for k in 0..=intervals {
        let w = if k == 0 || k == intervals {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += w * f(k as f64 * h);
    }
    sum * (h / 3.0)
}

/// ρ₀ = P₀M₀/(R*T₀) of US76 (NOAA-S/T 76-1562 §1.2: 101 325 Pa, 28.9644 kg/kmol,
/// 8314.32 J/(kmol K), 288.15 K); the standard's Table I rounds it to 1.2250 kg/m³.
const SEA_LEVEL_DENSITY_KG_M3: f64 = 101_325.0 * 28.9644 / (8314.32 * 288.15);

/// A load at speed `v` and Mach `mach` at sea level.
fn flying(v: f64, mach: f64) -> LoadState {
    LoadState {
        speed_m_s: v,
        mach,
        altitude_m: 0.0,
        ..Default::default()
    }
}

/// Defect guarded: piston theory's matrices wrong in sign, factor, width or in the part the
/// lateral velocity gives (q/β swapped for q, V dropped from the damping). The pressure on each
/// face, p = p∞ ± (2q/β)(w′ − ẇ/V), integrated here for a random deflection and velocity of the
/// basis — its virtual work ∫φᵢ b (p_lower − p_upper) dx — must be −(K_a q + C_a q̇), where
/// K_a, C_a are what the model adds for piston theory.
#[test]
fn piston_theory_matrices_are_the_virtual_work_of_the_face_pressures() {
    let (v, mach) = (1500.0, 4.5);
    let on = uniform_loaded_model(
        BasisKind::WithRigidModes,
        ThrustModel::Paper,
        Aerodynamics::PistonTheory,
        6,
    );
    let off = uniform_loaded_model(
        BasisKind::WithRigidModes,
        ThrustModel::Paper,
        Aerodynamics::None,
        6,
    );
    let (a, b) = (
        on.assemble(&flying(v, mach)),
        off.assemble(&flying(v, mach)),
    );
    let (k_a, c_a) = (&a.stiffness - &b.stiffness, &a.damping - &b.damping);
    let n = on.dof();
    let q = DVector::from_fn(n, |i, _| ((i as f64 + 1.3) * 2.1).sin() * 1e-3);
    let qdot = DVector::from_fn(n, |i, _| ((i as f64 + 0.7) * 1.7).cos() * 1e-2);
    let rho = SEA_LEVEL_DENSITY_KG_M3;
    let q_dyn = 0.5 * rho * v * v;
    let beta = (mach * mach - 1.0_f64).sqrt();
    let basis = on.basis().clone();
    let width = 1.0;
    let work = simpson_matrix(n, 1.0, |x| {
        let phi = DVector::from_fn(n, |i, _| basis.evaluate(i, x).value);
        let dphi = DVector::from_fn(n, |i, _| basis.evaluate(i, x).slope);
        let (slope, velocity) = (dphi.dot(&q), phi.dot(&qdot));
        let inclination = slope - velocity / v;
        // The lower face meets the air at +inclination (compression), the upper at −.
        let lower = 2.0 * q_dyn / beta * inclination; // p − p∞ on the lower face
        let upper = -lower;
        let f = width * (lower - upper); // upward load per length
        // A column: the generalised force on each function.
        let mut m = DMatrix::zeros(n, n);
        m.column_mut(0).copy_from(&(&phi * f));
        m
    })
    .column(0)
    .into_owned();
    let affine = -(&k_a * &q + &c_a * &qdot);
    // f = (4qb/β)(w′ − ẇ/V): positive slope lifts (the generalised force on translation > 0).
    assert!(
        (&work - &affine).norm() < 1e-9 * work.norm(), // Simpson's error here: ~1e-10
        "virtual work {work:?} vs −(K q + C q̇) {affine:?}"
    );
    // The aerodynamic damping is symmetric and positive semi-definite.
    assert!((&c_a - c_a.transpose()).norm() < 1e-12 * c_a.norm());
    assert!(c_a.symmetric_eigenvalues().min() > -1e-9 * c_a.norm());
}

/// Defect guarded: q/β replaced by q (or β by M), or the load's sign reversed. A uniform free-free
/// strip with the quasi-steady stiffness alone flutters by coalescence of modes 1 and 2 at
/// λ = 4qbl³/(βEI) = 636.5691, from docs/derivations/piston_strip.py (Hermite FE and Chebyshev
/// collocation of w'''' − λw′ = Ω²w, agreeing to 7 digits). 10 free-free modes must give it to
/// 1e-3 (the Galerkin error: 636.556 at 10 modes, 2e-5 below). λ is computed from ρ∞, V and M by the test itself.
#[test]
fn piston_theory_strip_flutters_at_the_derived_coalescence_boundary() {
    let config = ModelConfig {
        preset: Preset::BodyFrame,
        aerodynamics: Aerodynamics::PistonTheory,
        ..Default::default()
    };
    let model = StructuralModel::new(&uniform_beam(), config.switches(), 10, Vec::new());
    let mach = 3.0;
    // No damping in this check: the quasi-steady stiffness alone (M⁻¹K's eigenvalues).
    let coalesced = |v: f64| {
        analyze_load(&model, &flying(v, mach), 0.0)
            .expect("frozen-time analysis")
            .undamped_coalesced()
    };
    let v = bisect(1.0, 100.0, coalesced);
    let lambda = 4.0 * (0.5 * SEA_LEVEL_DENSITY_KG_M3 * v * v) / (mach * mach - 1.0_f64).sqrt();
    assert!(
        (lambda / 636.5691 - 1.0).abs() < 1e-3,
        "λ = {lambda} at coalescence, derived 636.5691"
    );
    // Below Mach √2 the term is off: no flutter at any speed.
    let below = flying(100.0, PISTON_THEORY_MIN_MACH * 0.999);
    assert!(
        !analyze_load(&model, &below, 0.0)
            .expect("frozen-time analysis")
            .undamped_coalesced()
    );
    assert_eq!(model.assemble(&below), {
        let off = ModelConfig {
            preset: Preset::BodyFrame,
            ..Default::default()
        };
        StructuralModel::new(&uniform_beam(), off.switches(), 10, Vec::new()).assemble(&below)
    });
}

/// Defect guarded: the thrust reported from the wrong mass. T = v̇·∫ρ: the structure's mass plus
/// each fuel region's fuel times its length.
#[test]
fn thrust_is_the_acceleration_times_the_whole_mass() {
    let model = StructuralModel::new(&Vehicle::x51a(), ModelSwitches::default(), 6, Vec::new());
    let v = Vehicle::x51a();
    // Structural mass by a Simpson quadrature of ρ*A over each segment; fuel on segments a, b
    // (3.5 m, docs/model.md §7).
    let mut structure = 0.0;
    for seg in &v.segments {
        let (a, b) = (seg.x_start_m, seg.x_end_m);
        let k = 1000;
        let h = (b - a) / k as f64;
        for i in 0..=k {
            let w = if i == 0 || i == k {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            structure += w * h / 3.0 * seg.structural_kg_m(a + i as f64 * h);
        }
    }
    let fuel = 100.0;
    let load = LoadState {
        accel_m_s2: 200.0,
        fuel_kg_m: vec![fuel],
        ..Default::default()
    };
    let expected = 200.0 * (structure + fuel * 3.5);
    assert!(
        (model.thrust_n(&load) / expected - 1.0).abs() < 1e-10,
        "{} vs {expected}",
        model.thrust_n(&load)
    );
}
