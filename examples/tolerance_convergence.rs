//! The fast integrators' error against their tolerance: the boost's first `T` seconds
//! (default 0.5) with `fast_tolerance` from 1e-3 to 1e-12 for the eigenframe integrator and
//! to 1e-7 for Magnus alone, each against the Dop853 reference at
//! rtol `R` (default 1e-11; atol R/100) with Φ, for G, printed as the markdown table of
//! docs/convergence.md (`cargo run --release --example tolerance_convergence [-- T [R [N]]]`,
//! N the number of modes, default the scenario's 6).

use hyperbeam::scenario::Scenario;
use std::sync::atomic::AtomicBool;
use structure::observer::{FlightObserver, ObserverError, ResponseSample};
use structure::simulation::{AnalysisConfig, IntegratorKind, RunSummary, Simulation};

/// g and G at every output sample.
#[derive(Default)]
struct Growth {
    g: Vec<f64>,
    worst: Vec<f64>,
}

impl FlightObserver for Growth {
    fn response(&mut self, s: &ResponseSample<'_>) -> Result<(), ObserverError> {
        self.g.push(s.log_growth);
        self.worst.push(s.worst_case_log_growth.unwrap_or(f64::NAN));
        Ok(())
    }
}

fn run(
    scenario: &Scenario,
    until_s: f64,
    tweak: impl Fn(&mut AnalysisConfig),
) -> (RunSummary, Growth) {
    let mut config = scenario.file.analysis.time_loop.clone();
    tweak(&mut config);
    let flight = scenario.flight.clone().with_end_s(until_s);
    let model = scenario.model(Some(config.modes));
    let mut growth = Growth::default();
    let summary =
        Simulation::new(&model, &flight, &config).run(&mut growth, &AtomicBool::new(false));
    (summary, growth)
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn main() -> anyhow::Result<()> {
    let until_s: f64 = match std::env::args().nth(1) {
        Some(t) => t.parse()?,
        None => 0.5,
    };
    let rtol: f64 = match std::env::args().nth(2) {
        Some(r) => r.parse()?,
        None => 1e-11,
    };
    let modes: Option<usize> = std::env::args().nth(3).map(|n| n.parse()).transpose()?;
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/x51a-boost-ma6.toml");
    let mut scenario = Scenario::load(&path)?;
    if let Some(n) = modes {
        scenario.file.analysis.time_loop.modes = n;
    }
    let (reference, exact) = run(&scenario, until_s, |c| {
        c.integrator = IntegratorKind::Reference;
        c.reference_rtol = rtol;
        c.reference_atol = rtol / 100.0;
    });
    anyhow::ensure!(
        reference.error.is_none(),
        "reference: {:?}",
        reference.error
    );
    println!("| integrator | fast_tolerance | max abs(Δg) | max abs(ΔG) | steps | wall (s) |");
    println!("|---|---|---|---|---|---|");
    let tolerances = [1e-3, 1e-5, 1e-7, 1e-9, 1e-10, 1e-11, 1e-12];
    for (name, integrator) in [
        ("fast", IntegratorKind::Fast),
        ("magnus", IntegratorKind::Magnus),
    ] {
        for tolerance in tolerances {
            if integrator == IntegratorKind::Magnus && tolerance < 1e-8 {
                continue; // below its error floor: only more steps
            }
            let (summary, fast) = run(&scenario, until_s, |c| {
                c.integrator = integrator;
                c.fast_tolerance = tolerance;
            });
            anyhow::ensure!(summary.error.is_none(), "{name}: {:?}", summary.error);
            println!(
                "| {name} | {tolerance:e} | {:.2e} | {:.2e} | {} | {:.2} |",
                max_difference(&fast.g, &exact.g),
                max_difference(&fast.worst, &exact.worst),
                summary.steps,
                summary.wall_s
            );
        }
    }
    println!(
        "\nReference (rtol {rtol:e}): {} steps, {:.1} s over {until_s} s of flight.",
        reference.steps, reference.wall_s
    );
    Ok(())
}
