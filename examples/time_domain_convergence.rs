//! The time domain's convergence with the number of modes, for both bases: the boost
//! (`scenarios/x51a-boost-ma6.toml`) run at each n with the fast integrator, printed as the
//! markdown table of docs/convergence.md
//! (`cargo run --release --example time_domain_convergence [-- [paper | with-rigid-modes] N ...]`;
//! default both bases and n = 2 4 6 10 20). Wall times are of this process on this machine,
//! one run each, tracking thread included. G leaves out the rigid-body coordinates; with the
//! rigid-body functions G_r, their own worst case, is printed beside it (docs/model.md §5).

use hyperbeam::scenario::Scenario;
use std::sync::atomic::AtomicBool;
use structure::BasisKind;
use structure::observer::Fanout;
use structure::simulation::{FlightInstant, Simulation};

fn main() -> anyhow::Result<()> {
    let (mut bases, mut sizes) = (Vec::new(), Vec::new());
    for argument in std::env::args().skip(1) {
        match argument.as_str() {
            "paper" => bases.push(BasisKind::Paper),
            "with-rigid-modes" => bases.push(BasisKind::WithRigidModes),
            number => match number.parse::<usize>() {
                Ok(n) => sizes.push(n),
                Err(e) => anyhow::bail!(
                    "argument {number:?}: a basis (paper, with-rigid-modes) or a number of modes ({e})"
                ),
            },
        }
    }
    if bases.is_empty() {
        bases = vec![BasisKind::Paper, BasisKind::WithRigidModes];
    }
    if sizes.is_empty() {
        sizes = vec![2, 4, 6, 10, 20];
    }
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/x51a-boost-ma6.toml");
    let show = |i: &Option<FlightInstant>| {
        i.as_ref().map_or("none".to_string(), |i| {
            format!("{:.4} (Ma {:.3})", i.time_s, i.mach)
        })
    };
    println!(
        "| basis | n | final g | onset t (s) | final G | worst-case onset t (s) | final G_r | steps | wall (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for &basis in &bases {
        for &n in &sizes {
            let mut scenario = Scenario::load(&path)?;
            scenario.file.model.basis = basis;
            let mut config = scenario.file.analysis.time_loop.clone();
            config.modes = n;
            let model = scenario.model(Some(n));
            let summary = Simulation::new(&model, &scenario.flight, &config)
                .run(&mut Fanout::new(), &AtomicBool::new(false));
            if let Some(e) = &summary.error {
                println!("| {basis:?} | {n} | failed: {e} | | | | | | |");
                continue;
            }
            let worst = summary.worst_case.as_ref();
            println!(
                "| {basis:?} | {n} | {:.2} | {} | {} | {} | {} | {} | {:.1} |",
                summary.final_log_growth,
                show(&summary.onset),
                worst.map_or("off".to_string(), |w| format!("{:.2}", w.final_log_growth)),
                worst.map_or("off".to_string(), |w| show(&w.onset)),
                worst
                    .and_then(|w| w.rigid_body_final_log_growth)
                    .map_or("—".to_string(), |g| format!("{g:.2}")),
                summary.steps,
                summary.wall_s
            );
        }
    }
    Ok(())
}
