//! Helpers shared by the integration tests.
#![allow(dead_code)]

use hyperbeam::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use structure::observer::{FlightObserver, ObserverError, ResponseSample};
use structure::simulation::{AnalysisConfig, RunSummary, Simulation};

/// Repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Write a scenario file into `dir` whose vehicle and tables point into the repository.
pub fn scenario_file(dir: &Path, name: &str, body: &str) -> PathBuf {
    let text = body.replace("@ROOT@", &root().display().to_string());
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write scenario");
    path
}

/// One response sample, copied.
#[derive(Clone, Debug)]
pub struct Sample {
    pub t_s: f64,
    pub index: u64,
    pub log_growth: f64,
    pub q: Vec<f64>,
    pub q_dot: Vec<f64>,
    pub mach: f64,
}

/// Keeps every response sample (tests only: a real observer keeps no history).
#[derive(Default)]
pub struct Collect {
    pub samples: Vec<Sample>,
}

impl FlightObserver for Collect {
    fn response(&mut self, s: &ResponseSample<'_>) -> Result<(), ObserverError> {
        self.samples.push(Sample {
            t_s: s.t_s,
            index: s.index,
            log_growth: s.log_growth,
            q: s.q.to_vec(),
            q_dot: s.q_dot.to_vec(),
            mach: s.flight.mach,
        });
        Ok(())
    }
}

/// Run a scenario (optionally cut) with a config tweak, collecting samples.
pub fn run_collect(
    scenario: &Scenario,
    until_s: Option<f64>,
    tweak: impl Fn(&mut AnalysisConfig),
) -> (RunSummary, Vec<Sample>) {
    let mut config = scenario.file.analysis.clone();
    tweak(&mut config);
    let flight = match until_s {
        Some(t) => scenario.flight.clone().with_end_s(t),
        None => scenario.flight.clone(),
    };
    let model = scenario.model(Some(config.modes));
    let mut collect = Collect::default();
    let summary = Simulation {
        model: &model,
        flight: &flight,
        config: &config,
        scenario_name: &scenario.name,
        scenario_toml: &scenario.text,
        fault: None,
    }
    .run(&mut collect, &AtomicBool::new(false));
    (summary, collect.samples)
}
