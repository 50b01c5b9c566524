//! Wall time of the full 0 → Ma 6 boost (`scenarios/x51a-boost-ma6.toml`: 6 modes, output and
//! tracking at 1 kHz) with the fast integrator, two cases of 10 samples each: with no observer
//! (the time loop and the frozen-time tracking alone), and with both recorders at their default
//! rates writing `b.mcap` and `b.rrd` into a temporary directory (the difference is the
//! recording overhead). With `HYPERBEAM_BENCH_REFERENCE=1` it also times one run of the
//! reference integrator (Dop853) without observer and prints it, for the ratio of the two.
#![allow(missing_docs)] // criterion_group! generates an undocumented pub fn

use criterion::{Criterion, criterion_group, criterion_main};
use hyperbeam::scenario::Scenario;
use recorder::{McapRecorder, RecordingOptions, RerunRecorder};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use structure::observer::{Fanout, FlightObserver};
use structure::simulation::{IntegratorKind, Simulation};

fn run(scenario: &Scenario, integrator: IntegratorKind, observer: &mut dyn FlightObserver) -> f64 {
    let mut config = scenario.file.analysis.clone();
    config.integrator = integrator;
    let model = scenario.model(None);
    let summary = Simulation::new(&model, &scenario.flight, &config)
        .scenario(&scenario.name, &scenario.text)
        .run(observer, &AtomicBool::new(false));
    summary.final_log_growth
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
