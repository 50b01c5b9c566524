//! The time domain's convergence with the number of modes, for both bases: the boost
//! (`scenarios/x51a-boost-ma6.toml`) run at each n with the fast integrator, printed as the
//! markdown table of docs/convergence.md
//! (`cargo run --release --example time_domain_convergence [-- N ...]`; default n = 2 4 6 10 20).
//! Wall times are of this process on this machine, one run each, tracking thread included.

use hyperbeam::scenario::Scenario;
use std::sync::atomic::AtomicBool;
use structure::BasisKind;
use structure::observer::Fanout;
use structure::simulation::{FlightInstant, Simulation};

fn main() -> anyhow::Result<()> {
    let sizes: Vec<usize> = match std::env::args().skip(1).map(|a| a.parse()).collect() {
        Ok(sizes) if !Vec::<usize>::is_empty(&sizes) => sizes,
        Ok(_) => vec![2, 4, 6, 10, 20],
        Err(e) => anyhow::bail!("arguments: numbers of modes ({e})"),
    };
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/x51a-boost-ma6.toml");
    let show = |i: &Option<FlightInstant>| {
        i.as_ref().map_or("none".to_string(), |i| {
            format!("{:.4} (Ma {:.3})", i.time_s, i.mach)
        })
    };
    println!(
        "| basis | n | final g | onset t (s) | final G | worst-case onset t (s) | steps | wall (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for basis in [BasisKind::Paper, BasisKind::WithRigidModes] {
        for &n in &sizes {
            let mut scenario = Scenario::load(&path)?;
            scenario.file.model.basis = basis;
            let mut config = scenario.file.analysis.clone();
            config.modes = n;
            let model = scenario.model(Some(n));
            let summary = Simulation::new(&model, &scenario.flight, &config)
                .run(&mut Fanout::new(), &AtomicBool::new(false));
            if let Some(e) = &summary.error {
                println!("| {basis:?} | {n} | failed: {e} | | | | | |");
                continue;
            }
            let worst = summary.worst_case.as_ref();
            println!(
                "| {basis:?} | {n} | {:.2} | {} | {} | {} | {} | {:.1} |",
                summary.final_log_growth,
                show(&summary.onset),
                worst.map_or("off".to_string(), |w| format!("{:.2}", w.final_log_growth)),
                worst.map_or("off".to_string(), |w| show(&w.onset)),
                summary.steps,
                summary.wall_s
            );
        }
    }
    Ok(())
}
