//! Worst-case transient growth G(t) = ln σ_max(Φ(t, 0)) (docs/model.md §5), against a closed
//! form, the reference integrator, and its own definition: no initial state grows more than G,
//! and the reported optimal initial state grows exactly that much.

mod common;

use common::{Collect, root, run_collect, scenario_file};
use hyperbeam::scenario::Scenario;
use nalgebra::{DMatrix, DVector};
use std::sync::atomic::AtomicBool;
use structure::observer::EventKind;
use structure::simulation::{InitialState, IntegratorKind, RunStatus, RunSummary, Simulation};
use structure::{FaultKind, InjectedFault, LoadState};

/// Constant speed Ma 1 (v = 340 m/s, v̇ = 0, no burn, no heating): A is constant, non-normal
/// and has growing modes.
const STEADY: &str = r#"
[vehicle]
file = "@ROOT@/assets/vehicles/x51a.toml"
[flight]
initial_speed_m_s = 340.0
accel_m_s2 = 0.0
end = { duration_s = 0.3 }
[analysis]
modes = 6
"#;

fn boost() -> Scenario {
    Scenario::load(&root().join("scenarios/x51a-boost-ma6.toml")).expect("boost scenario")
}

/// The boost cut at `until_s`, with an injected fault, keeping samples and events.
fn run_faulted(
    scenario: &Scenario,
    until_s: f64,
    fault: Option<InjectedFault>,
    tweak: impl Fn(&mut structure::simulation::AnalysisConfig),
) -> (RunSummary, Collect) {
    let mut config = scenario.file.analysis.time_loop.clone();
    tweak(&mut config);
    let flight = scenario.flight.clone().with_end_s(until_s);
    let model = scenario.model(Some(config.modes));
    let mut collect = Collect::default();
    let summary = Simulation::new(&model, &flight, &config)
        .fault(fault)
        .run(&mut collect, &AtomicBool::new(false));
    (summary, collect)
}

/// For constant A, Φ(t, 0) = exp(A_z t) exactly, so G(t) = ln ‖exp(A_z t)‖₂. A_z is built here
/// from the assembled M, C, K as docs/model.md §5 defines it (x = [q, q̇], ẋ = A_x x with
/// A_x = [0 I; −M⁻¹K −M⁻¹C]; z = D x, D = diag(Ω₀, 1), Ω₀ⱼ = √(Kⱼⱼ/Mⱼⱼ) at t = 0, all
/// positive at Ma 1), exponentiated by nalgebra's own Padé code and its SVD: nothing shared
/// with the run but the assembly. The fast integrator's exponential is exact for constant A
/// and Φ is renormalised only by scalars, so the two agree to round-off: 1e-9 (g and G are
/// about 20 here; the run takes 300 steps).
#[test]
fn constant_system_worst_case_is_the_norm_of_the_exponential() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenario = Scenario::load(&scenario_file(dir.path(), "steady", STEADY)).expect("load");
    let (summary, samples) = run_collect(&scenario, None, |_| {});
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.error);
    let model = scenario.model(None);
    let m = model.assemble(&LoadState {
        speed_m_s: 340.0,
        fuel_kg_m: vec![250.8],
        ..Default::default()
    });
    let n = m.mass.nrows();
    let m_inv = m.mass.clone().try_inverse().expect("M invertible");
    let mut a_x = DMatrix::zeros(2 * n, 2 * n);
    a_x.view_mut((0, n), (n, n)).fill_with_identity();
    a_x.view_mut((n, 0), (n, n))
        .copy_from(&(-&m_inv * &m.stiffness));
    a_x.view_mut((n, n), (n, n))
        .copy_from(&(-&m_inv * &m.damping));
    let omega0 = DVector::from_fn(n, |j, _| {
        let k = m.stiffness[(j, j)];
        assert!(k > 0.0, "K({j},{j}) > 0 at Ma 1");
        (k / m.mass[(j, j)]).sqrt()
    });
    let d = DMatrix::from_diagonal(&DVector::from_fn(2 * n, |i, _| {
        if i < n { omega0[i] } else { 1.0 }
    }));
    let d_inv = d.clone().try_inverse().expect("D invertible");
    let a_z = &d * a_x * d_inv;
    let mut worst = 0.0_f64;
    for s in samples.iter().step_by(50) {
        let exact = (&a_z * s.t_s).exp().singular_values().max().ln();
        let got = s.worst_case_log_growth.expect("G is on by default");
        worst = worst.max((got - exact).abs());
        assert!(
            s.log_growth <= got + 1e-12,
            "g ≤ G at {}: {} vs {got}",
            s.t_s,
            s.log_growth
        );
    }
    assert!(worst < 1e-9, "G vs ln‖exp(A t)‖₂: {worst:e}");
    // The summary's final G is the closed form at the end, not only the last sample's G.
    let found = summary.worst_case.as_ref().expect("worst case");
    let t_end = samples.last().expect("samples").t_s;
    assert_eq!(t_end, summary.t_end_s);
    let exact_end = (&a_z * t_end).exp().singular_values().max().ln();
    assert!(
        (found.final_log_growth - exact_end).abs() < 1e-9,
        "final G {} vs ln‖exp(A t_end)‖₂ = {exact_end}",
        found.final_log_growth
    );
    assert!(found.final_log_growth > summary.final_log_growth);
}

/// On the first 0.6 s of the boost (through the worst-case onset at 0.40 s): g ≤ G at every
/// sample; the fast G agrees with the reference (Dop853 on Φ, rtol 1e-10) to 1e-4, the bound
/// g is held to (tests/time_domain.rs); the optimal initial state, run on its own, grows by
/// G(t*) at the time t* it is optimal for (within the same 1e-4); random initial states grow
/// less than G.
#[test]
fn no_initial_state_grows_more_than_g_and_the_optimal_one_reaches_it() {
    let scenario = boost();
    let until = Some(0.6);
    let (fast, fast_samples) = run_collect(&scenario, until, |_| {});
    assert_eq!(fast.status, RunStatus::Completed, "{:?}", fast.error);
    let found = fast.worst_case.clone().expect("worst case");
    let onset = found.onset.expect("G reaches ln 1000 before 0.6 s");
    let g_onset = fast.onset.map_or(f64::INFINITY, |o| o.time_s);
    assert!(
        onset.time_s < g_onset,
        "the worst case grows first: {} vs {g_onset}",
        onset.time_s
    );
    for s in &fast_samples {
        let g_max = s.worst_case_log_growth.expect("G");
        assert!(s.log_growth <= g_max + 1e-9, "g ≤ G at {}", s.t_s);
    }

    let (reference, reference_samples) = run_collect(&scenario, until, |c| {
        c.integrator = IntegratorKind::Reference;
    });
    assert_eq!(reference.status, RunStatus::Completed);
    assert_eq!(fast_samples.len(), reference_samples.len());
    let worst = fast_samples
        .iter()
        .zip(&reference_samples)
        .map(|(a, b)| {
            assert_eq!(a.t_s, b.t_s);
            (a.worst_case_log_growth.expect("G") - b.worst_case_log_growth.expect("G")).abs()
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "fast vs reference G: {worst:e}");

    // The optimal initial state for t* = initial_state_time_s.
    let t_star = found.initial_state_time_s;
    let v = &found.initial_state;
    let norm: f64 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-12, "unit initial state: {norm}");
    let n = v.len() / 2;
    let (optimal, optimal_samples) = run_collect(&scenario, Some(t_star), |c| {
        c.initial_state = InitialState::Vector {
            z_q: v[..n].to_vec(),
            q_dot: v[n..].to_vec(),
        };
    });
    assert_eq!(optimal.status, RunStatus::Completed);
    let g_star = fast_samples
        .iter()
        .find(|s| s.t_s == t_star)
        .and_then(|s| s.worst_case_log_growth)
        .expect("G at t*");
    let reached = optimal_samples.last().expect("samples").log_growth;
    assert!(
        (reached - g_star).abs() < 1e-4,
        "the optimal state grows by {reached}, G(t*) = {g_star}"
    );

    // Random unit initial states grow less (a fixed-seed LCG: reproducible).
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for _ in 0..3 {
        let z: Vec<f64> = (0..2 * n).map(|_| uniform()).collect();
        let (_, samples) = run_collect(&scenario, Some(t_star), |c| {
            c.worst_case = false;
            c.initial_state = InitialState::Vector {
                z_q: z[..n].to_vec(),
                q_dot: z[n..].to_vec(),
            };
        });
        for (s, bound) in samples.iter().zip(&fast_samples) {
            let g_max = bound.worst_case_log_growth.expect("G");
            assert!(
                s.log_growth <= g_max + 1e-4,
                "at {}: {} > G = {g_max}",
                s.t_s,
                s.log_growth
            );
        }
    }
}

/// With the rigid-body functions, G leaves out their coordinates (docs/model.md §5). Counted,
/// an initial pitch and heave rate of the whole vehicle carried the rigid coordinates away and
/// put G's onset at 0.241 s for every n (docs/convergence.md), long before any elastic growth;
/// left out, the onset is an elastic one: 0.611–0.624 s over n = 2..10, so the four here agree
/// within 3 % and come after 0.5 s, more than half way to g's own onset (0.65–0.67 s). (At
/// n = 20 and 40 it moves to 0.52 and 0.48 s with g's own onset: this basis's model is not
/// converged there; docs/convergence.md.) The rigid-body motion is reported apart as G_r, and a
/// unit z(0) splits between the two: ‖z‖² ≤ e^{2G} + e^{2G_r}, checked on g at the end.
/// Guards the projection in the run (red with G measured on the whole Φ: onsets 0.241 s) and
/// G_r's presence.
#[test]
fn with_rigid_functions_the_worst_case_onset_is_elastic_and_agrees_over_n_2_to_10() {
    let mut scenario = boost();
    scenario.file.model.basis = structure::BasisKind::WithRigidModes;
    let mut onsets = Vec::new();
    for n in [2, 4, 6, 10] {
        let (summary, samples) = run_collect(&scenario, Some(0.8), |c| c.modes = n);
        assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.error);
        let found = summary.worst_case.expect("worst case");
        let onset = found.onset.expect("G reaches ln 1000 by 0.8 s").time_s;
        assert!(
            onset > 0.5,
            "n = {n}: worst-case onset {onset} s, a rigid-body one"
        );
        onsets.push(onset);
        let g_r = found
            .rigid_body_final_log_growth
            .expect("G_r with rigid functions");
        let g = samples.last().expect("samples").log_growth;
        // ½ ln(e^{2G} + e^{2G_r}) without overflow (both are in the thousands).
        let (a, b) = (2.0 * found.final_log_growth, 2.0 * g_r);
        let top = a.max(b);
        let bound = 0.5 * (top + ((a - top).exp() + (b - top).exp()).ln());
        assert!(
            g <= bound + 1e-9,
            "n = {n}: g {g} > ½ ln(e^2G + e^2G_r) = {bound}"
        );
    }
    let (low, high) = onsets
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &t| (a.min(t), b.max(t)));
    assert!(high / low < 1.03, "onsets over n = 2, 4, 6, 10: {onsets:?}");
    let (paper, _) = run_collect(&boost(), Some(0.3), |_| {});
    let paper = paper.worst_case.expect("worst case");
    assert_eq!(
        paper.rigid_body_final_log_growth, None,
        "no G_r without rigid functions"
    );
}

/// `analysis.worst_case = false` leaves g and every other number as they are and reports no
/// worst case (the summary's `worst_case` is null, the samples carry none).
#[test]
fn without_the_worst_case_g_is_unchanged() {
    let scenario = boost();
    let (with, with_samples) = run_collect(&scenario, Some(0.3), |_| {});
    let (without, without_samples) = run_collect(&scenario, Some(0.3), |c| c.worst_case = false);
    assert!(without.worst_case.is_none());
    assert!(
        without_samples
            .iter()
            .all(|s| s.worst_case_log_growth.is_none())
    );
    assert_eq!(with.steps, without.steps);
    for (a, b) in with_samples.iter().zip(&without_samples) {
        assert_eq!(a.log_growth, b.log_growth, "g at {}", a.t_s);
        assert_eq!(a.q, b.q);
    }
}

/// The worst-case onset is interpolated between output samples: at 200 m/s² from rest, the
/// Mach reported with it is the flight's at that time (v̇ t / a, within the rounding of the
/// interpolation), one `WorstCaseOnset` event carries the same time and Mach, and it lies
/// strictly inside the sample interval that crossed the threshold (not at its end).
#[test]
fn the_worst_case_onset_is_an_interpolated_instant_with_its_event() {
    let scenario = boost();
    let (summary, collected) = run_faulted(&scenario, 0.6, None, |_| {});
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.error);
    let onset = summary
        .worst_case
        .as_ref()
        .and_then(|w| w.onset)
        .expect("G reaches ln 1000 before 0.6 s");
    let samples = &collected.samples;
    let after = samples
        .iter()
        .position(|s| s.t_s >= onset.time_s)
        .expect("a sample after the onset");
    let (before, at) = (&samples[after - 1], &samples[after]);
    assert!(
        before.t_s < onset.time_s && onset.time_s < at.t_s,
        "onset {} strictly inside ({}, {}]",
        onset.time_s,
        before.t_s,
        at.t_s
    );
    let threshold = scenario.file.analysis.time_loop.onset_threshold.ln();
    let (g0, g1) = (
        before.worst_case_log_growth.expect("G"),
        at.worst_case_log_growth.expect("G"),
    );
    assert!(
        g0 < threshold && threshold <= g1,
        "{g0} < {threshold} <= {g1}"
    );
    let linear = before.t_s + (threshold - g0) / (g1 - g0) * (at.t_s - before.t_s);
    assert!(
        (onset.time_s - linear).abs() < 1e-12,
        "{} vs {linear}",
        onset.time_s
    );
    let mach =
        before.mach + (onset.time_s - before.t_s) / (at.t_s - before.t_s) * (at.mach - before.mach);
    assert!(
        (onset.mach - mach).abs() < 1e-9,
        "Mach {} vs {mach}",
        onset.mach
    );
    assert!(
        (onset.speed_m_s - 200.0 * onset.time_s).abs() < 1e-6,
        "v {}",
        onset.speed_m_s
    );
    let events: Vec<_> = collected
        .events
        .iter()
        .filter(|e| e.kind == EventKind::WorstCaseOnset)
        .collect();
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0].t_s, onset.time_s);
    assert_eq!(events[0].mach, onset.mach);
    let found = summary.worst_case.as_ref().expect("worst case");
    assert_eq!(
        found.initial_state_time_s, at.t_s,
        "the state is for the sample after the onset"
    );
}

/// Every interval on the fast integrator's Magnus fallback (the eigenframe declared
/// ill-conditioned from t = 0 by an injected fault): g and G still follow the reference
/// integrator to 1e-4 over 0.3 s of the boost, as the eigenframe does. Guards Φ's propagation
/// in Magnus (without it G stays near 0 while g grows to 3).
#[test]
fn the_magnus_fallback_propagates_the_transition_matrix() {
    let scenario = boost();
    let fault = Some(InjectedFault {
        kind: FaultKind::IllConditionedFrame,
        from_s: 0.0,
    });
    let (magnus, on_magnus) = run_faulted(&scenario, 0.3, fault, |_| {});
    assert_eq!(magnus.status, RunStatus::Completed, "{:?}", magnus.error);
    let (_, reference) = run_faulted(&scenario, 0.3, None, |c| {
        c.integrator = IntegratorKind::Reference;
    });
    assert_eq!(on_magnus.samples.len(), reference.samples.len());
    let (mut worst_g, mut worst_big_g) = (0.0_f64, 0.0_f64);
    for (a, b) in on_magnus.samples.iter().zip(&reference.samples) {
        assert_eq!(a.t_s, b.t_s);
        worst_g = worst_g.max((a.log_growth - b.log_growth).abs());
        worst_big_g = worst_big_g
            .max((a.worst_case_log_growth.expect("G") - b.worst_case_log_growth.expect("G")).abs());
    }
    let last = on_magnus.samples.last().expect("samples");
    assert!(
        last.worst_case_log_growth.expect("G") > 1.0,
        "G grows: {last:?}"
    );
    assert!(worst_g < 1e-4, "Magnus vs reference g: {worst_g:e}");
    assert!(worst_big_g < 1e-4, "Magnus vs reference G: {worst_big_g:e}");
}
