//! Wall time of the full 0 → Ma 6 boost (`scenarios/x51a-boost-ma6.toml`: 6 modes, output and
//! tracking at 1 kHz) with the fast integrator, two cases of 10 samples each: with no observer
//! (the time loop and the frozen-time tracking alone), and with both recorders at their default
//! rates writing `b.mcap` and `b.rrd` into a temporary directory (the difference is the
//! recording overhead). Then one run each at n = 20 and n = 40 modes (targets: n = 6 ≤ 0.2 s,
//! n = 20 ≤ 2 s, n = 40 ≤ 10 s), no observer, printed with their step counts:
//! at tens of seconds a run, ten samples of them would take too long for a benchmark one
//! reruns (`HYPERBEAM_BENCH_MODES="20 40"` by default; empty to skip). With
//! `HYPERBEAM_BENCH_REFERENCE=1` it also times one run of the reference integrator (Dop853)
//! without observer and prints it, for the ratio of the two.
#![allow(missing_docs)] // criterion_group! generates an undocumented pub fn

use criterion::{Criterion, criterion_group, criterion_main};
use hyperbeam::scenario::Scenario;
use recorder::{McapRecorder, RecordingOptions, RerunRecorder};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use structure::observer::{Fanout, FlightObserver};
use structure::simulation::{IntegratorKind, RunSummary, Simulation};

fn run(scenario: &Scenario, integrator: IntegratorKind, observer: &mut dyn FlightObserver) -> f64 {
    run_with_modes(scenario, integrator, None, observer).final_log_growth
}

fn run_with_modes(
    scenario: &Scenario,
    integrator: IntegratorKind,
    modes: Option<usize>,
    observer: &mut dyn FlightObserver,
) -> RunSummary {
    let mut config = scenario.file.analysis.time_loop.clone();
    config.integrator = integrator;
    if let Some(n) = modes {
        config.modes = n;
    }
    let model = scenario.model(modes);
    Simulation::new(&model, &scenario.flight, &config)
        .scenario(&scenario.name, &scenario.text)
        .run(observer, &AtomicBool::new(false))
}

struct Nothing;
impl FlightObserver for Nothing {}

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/x51a-boost-ma6.toml");
    let scenario = Scenario::load(&path).expect("boost scenario");
    let dir = tempfile::tempdir().expect("tempdir");
    let mut group = c.benchmark_group("boost 0 to Ma 6");
    group.sample_size(10);
    group.bench_function("fast, no recorders", |b| {
        b.iter(|| run(&scenario, IntegratorKind::Fast, &mut Nothing))
    });
    group.bench_function("fast, MCAP + Rerun at default rates", |b| {
        b.iter(|| {
            let options = RecordingOptions::default();
            let mut mcap =
                McapRecorder::create(&dir.path().join("b.mcap"), options.clone()).expect("mcap");
            let mut rrd = RerunRecorder::save(&dir.path().join("b.rrd"), options).expect("rrd");
            let mut fanout = Fanout::new();
            fanout.push(&mut mcap);
            fanout.push(&mut rrd);
            run(&scenario, IntegratorKind::Fast, &mut fanout)
        })
    });
    group.finish();
    let sizes = std::env::var("HYPERBEAM_BENCH_MODES").unwrap_or_else(|_| "20 40".into());
    for n in sizes.split_whitespace().filter_map(|n| n.parse().ok()) {
        let summary = run_with_modes(&scenario, IntegratorKind::Fast, Some(n), &mut Nothing);
        eprintln!(
            "fast, no recorders, n = {n}: {:.2} s wall, {} steps, {} tracking instants{}",
            summary.wall_s,
            summary.steps,
            summary.tracking_instants,
            summary
                .error
                .map_or(String::new(), |e| format!(", failed: {e}"))
        );
    }
    if std::env::var_os("HYPERBEAM_BENCH_REFERENCE").is_some() {
        let clock = std::time::Instant::now();
        run(&scenario, IntegratorKind::Reference, &mut Nothing);
        eprintln!(
            "reference integrator, full boost: {:.1} s",
            clock.elapsed().as_secs_f64()
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
