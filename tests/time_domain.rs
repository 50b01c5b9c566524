//! Time-domain validation (issue 4): the fast Magnus integrator against closed forms and the
//! Dop853 reference.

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
    let scenario = Scenario::load(&scenario_file(dir.path(), "constant", CONSTANT)).expect("scenario");
    let (summary, samples) = run_collect(&scenario, None, |_| {});
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.error);
    let model = scenario.model(None);
    let m = model.assemble(&LoadState { fuel_kg_m: vec![250.8], ..Default::default() });
    let energy = |s: &common::Sample| {
        let q = nalgebra::DVector::from_column_slice(&s.q);
        let qd = nalgebra::DVector::from_column_slice(&s.q_dot);
        let e = 0.5 * qd.dot(&(&m.mass * &qd)) + 0.5 * q.dot(&(&m.stiffness * &q));
        e * (2.0 * s.log_growth).exp()
    };
    let e0 = energy(&samples[0]);
    let worst = samples.iter().map(|s| ((energy(s) - e0) / e0).abs()).fold(0.0, f64::max);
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
        c.reference_rtol = 1e-11;
        c.reference_atol = 1e-13;
    });
    assert_eq!(reference.status, RunStatus::Completed, "{:?}", reference.error);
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
        let onset = (fast.onset.expect("onset").time_s - reference.onset.expect("onset").time_s).abs();
        table.push_str(&format!("{tol:14.0e} {:6} {diff:20.3e} {onset:13.3e}\n", fast.steps));
        last = Some((diff, onset));
    }
    eprintln!("{table}");
    let (diff, onset) = last.expect("ran");
    assert!(diff < 1e-4, "g differs by {diff}\n{table}");
    assert!(onset < 1e-3, "onset differs by {onset} s\n{table}");
}
