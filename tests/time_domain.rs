//! Time-domain validation: the fast (eigenframe) and Magnus integrators against closed forms and the Dop853
//! reference. Guards against a wrong step control, a wrong order, a wrong normalisation of g
//! and an integrator that drifts from the reference.

mod common;

use common::{root, run_collect, scenario_file};
use hyperbeam::scenario::Scenario;
use structure::LoadState;
use structure::simulation::{IntegratorKind, RunStatus};

const CONSTANT: &str = r#"
[vehicle]
file = "@ROOT@/assets/vehicles/x51a.toml"
[flight]
end = { duration_s = 10.0 }
accel_m_s2 = 0.0
[analysis]
modes = 6
"#;

/// A constant system (v = v̇ = 0, no burn, no heating) is conservative: M, K symmetric, C = 0.
/// The Magnus step is then the exact exponential, so energy ½q̇ᵀMq̇ + ½qᵀKq is kept to round-off
/// (1e-10 relative over 10 000 steps), and q(t) equals the modal solution
/// q(t) = Σⱼ uⱼ(ηⱼ(0) cos ωⱼt + η̇ⱼ(0)/ωⱼ sin ωⱼt) with (K − ωⱼ²M)uⱼ = 0.
#[test]
fn constant_system_keeps_energy_and_matches_modal_solution() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenario =
        Scenario::load(&scenario_file(dir.path(), "constant", CONSTANT)).expect("scenario");
    let (summary, samples) = run_collect(&scenario, None, |_| {});
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.error);
    let model = scenario.model(None);
    let m = model.assemble(&LoadState {
        fuel_kg_m: vec![250.8],
        ..Default::default()
    });
    let energy = |s: &common::Sample| {
        let q = nalgebra::DVector::from_column_slice(&s.q);
        let qd = nalgebra::DVector::from_column_slice(&s.q_dot);
        let e = 0.5 * qd.dot(&(&m.mass * &qd)) + 0.5 * q.dot(&(&m.stiffness * &q));
        e * (2.0 * s.log_growth).exp()
    };
    let e0 = energy(&samples[0]);
    let worst = samples
        .iter()
        .map(|s| ((energy(s) - e0) / e0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-10, "energy drift {worst:e}");

    // Modal solution via M = LLᵀ, L⁻¹KL⁻ᵀ = VΛVᵀ, η = VᵀLᵀq.
    let l = m.mass.clone().cholesky().expect("SPD").l();
    let l_inv = l.clone().try_inverse().expect("invertible");
    let s = &l_inv * &m.stiffness * l_inv.transpose();
    let eig = nalgebra::SymmetricEigen::new(0.5 * (&s + s.transpose()));
    let to_modal = eig.eigenvectors.transpose() * l.transpose();
    let from_modal = to_modal.clone().try_inverse().expect("invertible");
    let q0 = nalgebra::DVector::from_column_slice(&samples[0].q);
    let qd0 = nalgebra::DVector::from_column_slice(&samples[0].q_dot);
    let (eta0, etad0) = (&to_modal * q0, &to_modal * qd0);
    let scale = samples[0].q.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for s in samples.iter().step_by(997) {
        let eta = nalgebra::DVector::from_fn(eta0.len(), |j, _| {
            let w = eig.eigenvalues[j].sqrt();
            eta0[j] * (w * s.t_s).cos() + etad0[j] / w * (w * s.t_s).sin()
        });
        let exact = &from_modal * eta;
        let got = nalgebra::DVector::from_column_slice(&s.q) * s.log_growth.exp();
        worst = worst.max((got - exact).amax() / scale);
    }
    // Phase error of ~1e-16·ωh per step over 10⁴ steps at ω = 2π·2.8 kHz: ~1e-10 of the amplitude.
    assert!(worst < 1e-8, "deviation from the modal solution {worst:e}");
}

fn boost() -> Scenario {
    Scenario::load(&root().join("scenarios/x51a-boost-ma6.toml")).expect("boost scenario")
}

/// Fast vs reference on the boost cut to 1 s; and how the difference shrinks with the step.
#[test]
fn fast_matches_reference_on_the_boost() {
    let scenario = boost();
    let (reference, ref_samples) = run_collect(&scenario, Some(1.0), |c| {
        c.integrator = IntegratorKind::Reference;
        // These tests judge g; Φ (tests/worst_case.rs) would cost the reference 2n times more.
        c.worst_case = false;
        c.reference_rtol = 1e-11;
        c.reference_atol = 1e-13;
    });
    assert_eq!(
        reference.status,
        RunStatus::Completed,
        "{:?}",
        reference.error
    );
    let mut table = String::from("fast_tolerance  steps  max|g_fast - g_ref|  onset diff s\n");
    let mut last = None;
    for tol in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7] {
        let (fast, samples) = run_collect(&scenario, Some(1.0), |c| c.fast_tolerance = tol);
        let diff = samples
            .iter()
            .zip(&ref_samples)
            .map(|(a, b)| {
                assert_eq!(a.index, b.index);
                (a.log_growth - b.log_growth).abs()
            })
            .fold(0.0, f64::max);
        let onset =
            (fast.onset.expect("onset").time_s - reference.onset.expect("onset").time_s).abs();
        table.push_str(&format!(
            "{tol:14.0e} {:6} {diff:20.3e} {onset:13.3e}\n",
            fast.steps
        ));
        last = Some((diff, onset));
    }
    eprintln!("{table}");
    let (diff, onset) = last.expect("ran");
    assert!(diff < 1e-4, "g differs by {diff}\n{table}");
    assert!(onset < 1e-3, "onset differs by {onset} s\n{table}");
}

/// Fast vs reference at 20 modes (ω_max ≈ 2π·37 kHz: a fast step spans 230 of its periods)
/// on the boost's first second: g within 1e-4 at every output sample (the requirement),
/// and the onset within one output interval. The fast integrator refines its eigenbasis from
/// step to step (docs/model.md §5), so this also judges the refinement at a size where the
/// gaps between eigenvalues are small against ‖A_z‖. About a minute (the reference takes
/// 500 000 steps).
#[test]
fn fast_matches_reference_at_20_modes_on_the_first_second() {
    let scenario = boost();
    let twenty = |c: &mut structure::simulation::AnalysisConfig| {
        c.modes = 20;
        c.worst_case = false;
    };
    let (reference, ref_samples) = run_collect(&scenario, Some(1.0), |c| {
        twenty(c);
        c.integrator = IntegratorKind::Reference;
    });
    let (fast, samples) = run_collect(&scenario, Some(1.0), twenty);
    for (name, s) in [("reference", &reference), ("fast", &fast)] {
        assert_eq!(s.status, RunStatus::Completed, "{name}: {:?}", s.error);
    }
    let diff = max_g_difference(&samples, &ref_samples);
    let onset = (fast.onset.expect("onset").time_s - reference.onset.expect("onset").time_s).abs();
    eprintln!(
        "20 modes, 1 s: g fast {:.6}, reference {:.6}, max |g_fast - g_ref| = {diff:.3e}, onset \
         difference {onset:.2e} s; fast steps {}, reference steps {}",
        fast.final_log_growth, reference.final_log_growth, fast.steps, reference.steps
    );
    assert!(diff < 1e-4, "g differs by {diff:e}");
    assert!(onset < 1e-3, "onset differs by {onset} s");
}

/// The fast integrator against Magnus alone (an independent method: fourth order, its own step
/// control, no eigenbasis) over the whole boost at 6 modes, both at their default tolerance:
/// g within 5e-5 at every output sample. The two methods agree to max |Δg| = 1.26e-5 (g_end
/// 3676.3398535 and 3676.3398530), so the bound is 4× their agreement, a regression guard well
/// inside the requirement of 1e-4. It guards the eigenbasis carried from step
/// to step (docs/model.md §5): with the Newton step left out (the old basis kept, its whole
/// drift in R) max |Δg| is 1.19e-4, which the 1 s comparisons with Dop853 above do not see.
#[test]
fn fast_matches_magnus_on_the_whole_boost() {
    let scenario = boost();
    let without_worst_case = |c: &mut structure::simulation::AnalysisConfig| c.worst_case = false;
    let (magnus, magnus_samples) = run_collect(&scenario, None, |c| {
        without_worst_case(c);
        c.integrator = IntegratorKind::Magnus;
    });
    let (fast, samples) = run_collect(&scenario, None, without_worst_case);
    for (name, s) in [("magnus", &magnus), ("fast", &fast)] {
        assert_eq!(s.status, RunStatus::Completed, "{name}: {:?}", s.error);
    }
    let diff = max_g_difference(&samples, &magnus_samples);
    eprintln!(
        "whole boost, 6 modes: g_end fast {:.7}, Magnus {:.7}, max |Δg| = {diff:.2e}",
        fast.final_log_growth, magnus.final_log_growth
    );
    assert!(diff < 5e-5, "g differs by {diff:e}");
}

/// Samples of two runs paired by index, asserting equal counts and indices (a bare `zip`
/// would stop silently at the shorter run), and the largest |g₁ − g₂| over all of them.
fn max_g_difference(a: &[common::Sample], b: &[common::Sample]) -> f64 {
    assert_eq!(a.len(), b.len(), "sample counts differ");
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            assert_eq!(x.index, y.index, "sample indices differ");
            assert_eq!(x.t_s, y.t_s, "sample times differ");
            (x.log_growth - y.log_growth).abs()
        })
        .fold(0.0, f64::max)
}

/// Guards against a fast integrator that drifts from the reference over the whole flight (the
/// CI tests cover ≤ 1 s of 10.2): the full boost, both integrators at their default
/// tolerances (fast 1e-5, Dop853 rtol 1e-10/atol 1e-12), both Completed with every output
/// sample (t = k/1000 s, k = 0 … 10 200), g within 1e-4 at each (g reaches 3676; 1e-4 is the
/// requirement, i.e. the amplitude within 0.01 %). The Dop853 run is slow (its step is
/// bound by the highest mode, ~2.8 kHz): opt-in with `HYPERBEAM_FULL_REFERENCE=1`.
///
/// With Magnus as the integrator it fails: max |g_fast − g_ref| = 2.96e-4 at the default fast
/// tolerance (g_end 3676.339853 vs 3676.339785; 42 000 Magnus steps, 10 977 211 Dop853 steps,
/// 5 min 20 s). The eigenframe integrator ends at 3676.339854 (10 202 steps), 6e-7 from Magnus:
/// two independent fast methods agree where Dop853 at rtol 1e-10 differs by 7e-5, so the
/// reference is the likelier culprit (docs/convergence.md). The requirement stays.
#[test]
fn fast_matches_reference_on_the_whole_boost() {
    if std::env::var("HYPERBEAM_FULL_REFERENCE").as_deref() != Ok("1") {
        eprintln!(
            "skipped: set HYPERBEAM_FULL_REFERENCE=1 to run the full boost with the Dop853 reference"
        );
        return;
    }
    let scenario = boost();
    let (reference, ref_samples) = run_collect(&scenario, None, |c| {
        c.integrator = IntegratorKind::Reference;
        c.worst_case = false;
    });
    let (fast, samples) = run_collect(&scenario, None, |_| {});
    for (name, s) in [("reference", &reference), ("fast", &fast)] {
        assert_eq!(s.status, RunStatus::Completed, "{name}: {:?}", s.error);
    }
    let expected = (scenario.flight.t_end_s() * 1000.0).ceil() as usize + 1;
    assert_eq!(samples.len(), expected, "fast run: samples");
    let diff = max_g_difference(&samples, &ref_samples);
    eprintln!(
        "full boost: g_end fast {:.6}, reference {:.6}; max |g_fast - g_ref| = {diff:.3e}; \
         fast steps {} (redone {}), reference steps {} (rejected {})",
        fast.final_log_growth,
        reference.final_log_growth,
        fast.steps,
        fast.rejected_steps,
        reference.steps,
        reference.rejected_steps
    );
    assert!(diff < 1e-4, "g differs by {diff:e}");
}

/// Boost cut for the step-control tests (s).
const REFINING_SPAN_S: f64 = 1.0;

/// Guards against a broken error estimate or step control in the fast integrator. At the
/// 1 kHz output rate one eigenframe step per interval meets the tolerance, and so it does at
/// 100 Hz; at 10 Hz output (100 ms intervals, the longest step) it must cut the intervals.
/// Checked as in [`magnus_step_control_acts_at_100_hz_output`].
#[test]
fn step_control_acts_at_10_hz_output_and_keeps_the_reference() {
    step_control_acts(IntegratorKind::Fast, 10.0);
}

/// The same for the Magnus integrator alone, at 100 Hz output (10 ms intervals): at 1 kHz one
/// Magnus step per interval always meets the tolerance.
#[test]
fn magnus_step_control_acts_at_100_hz_output() {
    step_control_acts(IntegratorKind::Magnus, 100.0);
}

/// `integrator` at output and tracking rate `rate_hz` over the first [`REFINING_SPAN_S`]:
/// (1) steps were redone (`rejected_steps` counts the steps of each discarded attempt) and
/// more steps than intervals were taken; (2) g stays within 1e-4 of the Dop853 reference at
/// every sample; (3) the counter-check: the same run with refinement disabled (tolerance ∞:
/// one step per interval) errs 10× more, so this case needs the control and a zero error
/// estimate fails (2).
fn step_control_acts(integrator: IntegratorKind, rate_hz: f64) {
    let scenario = boost();
    let at_rate = |c: &mut structure::simulation::AnalysisConfig| {
        c.response_rate_hz = rate_hz;
        c.tracking_rate_hz = rate_hz;
        c.integrator = integrator;
    };
    let (reference, ref_samples) = run_collect(&scenario, Some(REFINING_SPAN_S), |c| {
        at_rate(c);
        c.integrator = IntegratorKind::Reference;
        c.worst_case = false;
    });
    let (fast, samples) = run_collect(&scenario, Some(REFINING_SPAN_S), at_rate);
    let (coarse, coarse_samples) = run_collect(&scenario, Some(REFINING_SPAN_S), |c| {
        at_rate(c);
        c.fast_tolerance = f64::INFINITY;
    });
    for (name, s) in [
        ("reference", &reference),
        ("refined", &fast),
        ("coarse", &coarse),
    ] {
        assert_eq!(s.status, RunStatus::Completed, "{name}: {:?}", s.error);
    }
    let intervals = (REFINING_SPAN_S * rate_hz).round() as u64;
    assert_eq!(samples.len() as u64, intervals + 1, "refined run: samples");
    let diff = max_g_difference(&samples, &ref_samples);
    let coarse_diff = max_g_difference(&coarse_samples, &ref_samples);
    eprintln!(
        "{integrator:?} at {rate_hz} Hz, {REFINING_SPAN_S} s: {intervals} intervals; refined: {} \
         steps, {} redone, max |dg| = {diff:.3e}; without refinement: {} steps, max |dg| = \
         {coarse_diff:.3e}; g_end = {:.4}",
        fast.steps, fast.rejected_steps, coarse.steps, reference.final_log_growth
    );
    assert!(fast.rejected_steps > 0, "the step control never acted");
    assert!(
        fast.steps >= 2 * intervals,
        "{} steps for {intervals} intervals",
        fast.steps
    );
    assert_eq!(
        coarse.steps, intervals,
        "tolerance ∞ must take one step per interval"
    );
    assert!(diff < 1e-4, "g differs from the reference by {diff:e}");
    assert!(
        coarse_diff > 10.0 * diff && coarse_diff > 1e-4,
        "without refinement the error {coarse_diff:e} is not much larger than {diff:e}: the \
         case does not exercise the step control"
    );
}

const STEADY: &str = r#"
[vehicle]
file = "@ROOT@/assets/vehicles/x51a.toml"
[flight]
initial_speed_m_s = 340.0
accel_m_s2 = @ACCEL@
end = { duration_s = @DURATION@ }
[analysis]
modes = 6
onset_threshold = 1e30
"#;

fn steady(dir: &std::path::Path, accel: f64, duration: f64) -> Scenario {
    let body = STEADY
        .replace("@ACCEL@", &accel.to_string())
        .replace("@DURATION@", &duration.to_string());
    Scenario::load(&scenario_file(dir, &format!("steady-{accel}"), &body)).expect("scenario")
}

/// At constant speed (Ma 1) the system is constant: once the fastest-growing mode dominates,
/// g(t) = σ_max·t + ln|c| exactly, so the time-domain slope must equal the frozen-time growth
/// rate. The other modes' contributions decay like e^(−(σ_max − σ₂)t) (σ_max − σ₂ ≈ 90 1/s: below
/// 1e-8 after 0.3 s) and the integrator is exact for constant A; but the z-norm of one complex
/// mode oscillates at twice its frequency, so we fit a least-squares slope over 0.3 s
/// (~80 periods), which averages that ripple to well below 1e-3 relative.
#[test]
fn constant_speed_growth_equals_frozen_growth_rate() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenario = steady(dir.path(), 0.0, 0.6);
    let (summary, samples) = run_collect(&scenario, None, |_| {});
    let model = scenario.model(None);
    let frozen = structure::analyze(
        &model.assemble(&LoadState {
            speed_m_s: 340.0,
            fuel_kg_m: vec![250.8],
            ..Default::default()
        }),
        0,
        0.0,
    )
    .expect("analysis");
    let sigma = frozen.max_growth_rate_1_s();
    // Least-squares slope of g over [0.3, 0.6] s.
    let tail = &samples[300..];
    let n = tail.len() as f64;
    let (mt, mg) = (
        tail.iter().map(|s| s.t_s).sum::<f64>() / n,
        tail.iter().map(|s| s.log_growth).sum::<f64>() / n,
    );
    let cov: f64 = tail
        .iter()
        .map(|s| (s.t_s - mt) * (s.log_growth - mg))
        .sum();
    let var: f64 = tail.iter().map(|s| (s.t_s - mt).powi(2)).sum();
    let slope = cov / var;
    assert!(
        (slope - sigma).abs() < 1e-3 * sigma,
        "slope {slope} vs sigma {sigma}"
    );
    assert!(summary.frozen_log_growth > 0.0);
}

/// Slowly varying speed (v̇ = 2 m/s² from Ma 1): the onset from g(t) and the frozen-time
/// prediction ∫σ_max dt differ only by the initial-state offset ln|c| (projection of z(0) on the
/// dominant mode) divided by σ, plus the adiabatic drift. We measure the offset at constant
/// speed and require the two onsets to agree within |ln c|/σ + 2 ms.
#[test]
fn slowly_varying_onset_agrees_with_frozen_prediction() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (constant, constant_samples) = run_collect(&steady(dir.path(), 0.0, 0.6), None, |_| {});
    let sigma = constant.frozen_log_growth / constant.t_end_s;
    let last = constant_samples.last().expect("samples");
    let offset = (last.log_growth - sigma * last.t_s).abs();
    let (varying, _) = run_collect(&steady(dir.path(), 2.0, 1.0), None, |_| {});
    let onset = varying.onset.expect("onset").time_s;
    let frozen = varying.frozen_prediction.expect("frozen prediction").time_s;
    let tolerance = offset / sigma + 2e-3;
    eprintln!(
        "onset {onset:.5} s, frozen {frozen:.5} s, offset ln|c| = {offset:.4}, sigma = {sigma:.3}, tolerance {tolerance:.5} s"
    );
    assert!(
        (onset - frozen).abs() < tolerance,
        "onset {onset} vs frozen {frozen}"
    );
}

/// z(0.2 s) of the boost's first 0.2 s (smooth: v = 200t) with `modes` modes and fixed steps
/// h = 1/`rate` (tolerance 0.999 never refines), the physical state (scaled by e^g).
fn end_state(integrator: IntegratorKind, modes: usize, rate: f64) -> Vec<f64> {
    let (summary, samples) = run_collect(&boost(), Some(0.2), |c| {
        c.integrator = integrator;
        c.modes = modes;
        c.fast_tolerance = 0.999;
        c.response_rate_hz = rate;
        c.tracking_rate_hz = 100.0;
        c.worst_case = false;
    });
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.error);
    let s = samples.last().expect("sample").clone();
    let scale = s.log_growth.exp();
    s.q.iter().chain(&s.q_dot).map(|x| x * scale).collect()
}

/// ‖z − z_exact‖/‖z_exact‖.
fn relative_error(z: &[f64], exact: &[f64]) -> f64 {
    let norm = exact.iter().map(|x| x * x).sum::<f64>().sqrt();
    z.iter()
        .zip(exact)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt()
        / norm
}

/// Errors of z(0.2 s) at h = 1/1600, 1/3200, 1/6400 s against h = 1/51 200 s, as a table.
fn fixed_step_errors(integrator: IntegratorKind, modes: usize) -> (Vec<f64>, String) {
    let exact = end_state(integrator, modes, 51200.0);
    let mut table = format!("{integrator:?}, {modes} modes\n     h (s)        error     ratio\n");
    let mut errors = Vec::new();
    for rate in [1600.0, 3200.0, 6400.0] {
        let err = relative_error(&end_state(integrator, modes, rate), &exact);
        let ratio = errors.last().map_or(f64::NAN, |&e: &f64| e / err);
        table.push_str(&format!("{:10.2e} {err:12.3e} {ratio:9.2}\n", 1.0 / rate));
        errors.push(err);
    }
    eprintln!("{table}");
    (errors, table)
}

/// Order of accuracy of Magnus alone: with fixed steps on the boost's first 0.2 s (3 modes,
/// ω_max = 2π·776 rad/s), halving h cuts the error in z(t_end) by ~2⁴ = 16 once ω_max·h ≲ 3;
/// measured (error vs h = 1/51 200 s): h = 1.25 ms: 1.7e-5, 0.625 ms: 1.7e-6 (ratio 10,
/// pre-asymptotic), 0.3125 ms: 1.0e-7 (17.3), 0.156 ms: 5.7e-9 (17.7). We require an observed
/// order in [3.7, 4.3] on the last two halvings.
#[test]
fn magnus_is_fourth_order() {
    let (errors, table) = fixed_step_errors(IntegratorKind::Magnus, 3);
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (3.7..=4.3).contains(&order),
            "observed order {order:.2}\n{table}"
        );
    }
}

/// The fast (eigenframe) integrator's error does not grow with the highest frequency. Same
/// fixed-step runs at 3 modes (ω_max·h = 0.76 … 3) and 10 (ω_max = 2π·6 170 rad/s:
/// ω_max·h = 6 … 24, where Magnus is pre-asymptotic). Measured at 3 modes: 4.8e-9, 4.6e-10,
/// 4.8e-11 (ratios 10.4, 9.7: third order, the frame's commutator term of size h⁴‖Ȧ‖²
/// left out; Magnus at 0.625 ms: 1.7e-6); at 10 modes 2.0e-8, 4.3e-9, 8.0e-10 (ratios 4.7,
/// 5.4: second order where the frame's generator oscillates within a step, at errors that
/// stay below 1e-7). Without the curvature term D₂ the 3-mode errors are 4.3e-8, 1.2e-8,
/// 3.0e-9 (order 1.8, 2.0). Required: an observed order in [2.8, 4.3] and errors below 1e-8
/// at 3 modes, an order in [1.8, 4.3] and errors below 1e-7 at 10, and at 10 modes and
/// h = 0.625 ms Magnus at least 100× worse.
#[test]
fn fast_integrator_error_does_not_grow_with_frequency() {
    for (modes, lowest_order, largest_error) in [(3, 2.8, 1e-8), (10, 1.8, 1e-7)] {
        let (errors, table) = fixed_step_errors(IntegratorKind::Fast, modes);
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (lowest_order..=4.3).contains(&order),
                "observed order {order:.2}\n{table}"
            );
        }
        assert!(errors.iter().all(|&e| e < largest_error), "{table}");
        if modes == 10 {
            let exact = end_state(IntegratorKind::Magnus, modes, 51200.0);
            let magnus = relative_error(&end_state(IntegratorKind::Magnus, modes, 1600.0), &exact);
            eprintln!("Magnus, 10 modes, h = 6.25e-4 s: {magnus:.3e}");
            assert!(magnus > 100.0 * errors[0], "Magnus {magnus:e}\n{table}");
        }
    }
}

/// Defect guarded: inline tracking (a study that runs one case per core) computing other numbers
/// than the tracking thread, or losing an instant. The boost with both: every sample's g, G, q
/// and q̇ and the summary (its recorded form, no wall clock) equal bit for bit.
#[test]
fn inline_tracking_gives_the_tracking_threads_numbers_bit_for_bit() {
    use std::sync::atomic::AtomicBool;
    use structure::simulation::{Simulation, Tracking};
    let scenario = Scenario::load(&root().join("scenarios/x51a-boost-ma6.toml")).expect("boost");
    let config = &scenario.file.analysis.time_loop;
    let model = scenario.model(Some(config.modes));
    let run = |tracking| {
        let mut collect = common::Collect::default();
        let summary = Simulation::new(&model, &scenario.flight, config)
            .scenario(&scenario.name, &scenario.text)
            .tracking(tracking)
            .run(&mut collect, &AtomicBool::new(false));
        (summary, collect.samples)
    };
    let (thread, thread_samples) = run(Tracking::Thread);
    let (inline, inline_samples) = run(Tracking::Inline);
    assert_eq!(thread.status, RunStatus::Completed);
    assert_eq!(
        recorder::recorded_summary(&thread).expect("JSON"),
        recorder::recorded_summary(&inline).expect("JSON")
    );
    assert_eq!(thread_samples.len(), inline_samples.len());
    for (a, b) in thread_samples.iter().zip(&inline_samples) {
        assert_eq!(
            (
                a.log_growth.to_bits(),
                a.worst_case_log_growth.map(f64::to_bits)
            ),
            (
                b.log_growth.to_bits(),
                b.worst_case_log_growth.map(f64::to_bits)
            ),
            "t = {}",
            a.t_s
        );
        assert_eq!(a.q, b.q, "t = {}", a.t_s);
        assert_eq!(a.q_dot, b.q_dot, "t = {}", a.t_s);
    }
}
