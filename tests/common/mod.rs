//! Helpers shared by the integration tests.
#![allow(dead_code)]

use hyperbeam::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use structure::observer::{FlightObserver, ObserverError, ResponseSample, RunEvent};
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
    pub worst_case_log_growth: Option<f64>,
    pub q: Vec<f64>,
    pub q_dot: Vec<f64>,
    pub mach: f64,
}

/// Keeps every response sample (tests only: a real observer keeps no history).
#[derive(Default)]
pub struct Collect {
    pub samples: Vec<Sample>,
    pub events: Vec<RunEvent>,
}

impl FlightObserver for Collect {
    fn response(&mut self, s: &ResponseSample<'_>) -> Result<(), ObserverError> {
        self.samples.push(Sample {
            t_s: s.t_s,
            index: s.index,
            log_growth: s.log_growth,
            worst_case_log_growth: s.worst_case_log_growth,
            q: s.q.to_vec(),
            q_dot: s.q_dot.to_vec(),
            mach: s.flight.mach,
        });
        Ok(())
    }

    fn event(&mut self, event: &RunEvent) -> Result<(), ObserverError> {
        self.events.push(event.clone());
        Ok(())
    }
}

/// Run a scenario (optionally cut) with a config tweak, collecting samples.
pub fn run_collect(
    scenario: &Scenario,
    until_s: Option<f64>,
    tweak: impl Fn(&mut AnalysisConfig),
) -> (RunSummary, Vec<Sample>) {
    let mut config = scenario.file.analysis.time_loop.clone();
    tweak(&mut config);
    let flight = match until_s {
        Some(t) => scenario.flight.clone().with_end_s(t),
        None => scenario.flight.clone(),
    };
    let model = scenario.model(Some(config.modes));
    let mut collect = Collect::default();
    let summary = Simulation::new(&model, &flight, &config)
        .scenario(&scenario.name, &scenario.text)
        .run(&mut collect, &AtomicBool::new(false));
    (summary, collect.samples)
}

/// The venv with the independent readers (`.ci/python-requirements.txt`), from
/// `HYPERBEAM_VENV`. None, with a note, when unset locally; a panic when unset under `CI`, so CI
/// cannot skip these checks silently.
pub fn venv() -> Option<PathBuf> {
    match std::env::var_os("HYPERBEAM_VENV") {
        Some(dir) => Some(PathBuf::from(dir)),
        None => {
            assert!(
                std::env::var_os("CI").is_none(),
                "HYPERBEAM_VENV must be set in CI (see .ci/run)"
            );
            eprintln!("note: HYPERBEAM_VENV not set; skipping the checks with the venv's tools");
            None
        }
    }
}

/// The venv's `rerun` CLI (rerun-sdk 0.36.3) with its state kept in `scratch`; `CI` set turns
/// Rerun's analytics off, so tests send nothing anywhere.
pub fn rerun_cli(venv: &Path, scratch: &Path) -> std::process::Command {
    let mut command = std::process::Command::new(venv.join("bin/rerun"));
    command
        .env("XDG_CONFIG_HOME", scratch.join("config"))
        .env("XDG_DATA_HOME", scratch.join("data"))
        .env("XDG_CACHE_HOME", scratch.join("cache"))
        .env("CI", "1");
    command
}

/// `rerun rrd verify FILE` of rerun-sdk 0.36.3 succeeds (a reader that shares no code path with
/// our writer's file sink): the file has its footer and every chunk decodes.
pub fn rerun_rrd_verify(venv: &Path, path: &Path) {
    let scratch = tempfile::tempdir().expect("tempdir");
    let out = rerun_cli(venv, scratch.path())
        .args(["rrd", "verify"])
        .arg(path)
        .output()
        .expect("run rerun");
    assert!(
        out.status.success(),
        "rerun rrd verify {}: {}\n{}",
        path.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Poll `condition` every 20 ms until it holds; panic with `what` after `limit`. The limit is
/// a bound on a hang, not a measurement: nothing is asserted about how long it took.
pub fn wait_for(what: &str, limit: std::time::Duration, mut condition: impl FnMut() -> bool) {
    let start = std::time::Instant::now();
    while !condition() {
        assert!(start.elapsed() < limit, "gave up waiting for {what}");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Polls `condition` every 20 ms while `child` runs; panics if the child exits first (the
/// state waited for can no longer come) or after `limit` (a hang).
pub fn wait_while_running(
    child: &mut std::process::Child,
    what: &str,
    limit: std::time::Duration,
    mut condition: impl FnMut() -> bool,
) {
    let start = std::time::Instant::now();
    while !condition() {
        if let Some(status) = child.try_wait().expect("try_wait") {
            assert!(condition(), "the process ended ({status}) before {what}");
            return;
        }
        assert!(start.elapsed() < limit, "gave up waiting for {what}");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Complete Chunk records at the front of a (possibly unfinished) MCAP file. MCAP spec,
/// "Records": after the 8-byte magic, each record is an opcode (u8), a length (u64 LE) and that
/// many bytes; Chunk is opcode 0x06. A record cut off by the end of the file is not counted.
pub fn mcap_complete_chunks(path: &Path) -> usize {
    let Ok(bytes) = std::fs::read(path) else {
        return 0;
    };
    let mut at = 8;
    let mut chunks = 0;
    while at + 9 <= bytes.len() {
        let opcode = bytes[at];
        let length = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().expect("8 bytes"));
        let end = (at as u64 + 9).saturating_add(length);
        if end > bytes.len() as u64 {
            break;
        }
        if opcode == 0x06 {
            chunks += 1;
        }
        at = end as usize;
    }
    chunks
}

/// The boost scenario written into `dir` with the MCAP flushed every 10 ms of flight time
/// (`[analysis.recording] flush_interval_s`): with the reference integrator a chunk reaches the
/// disk about every 0.1 s of wall time, an observable sign that the time loop is running.
pub fn boost_flushing_often(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenarios/x51a-boost-ma6.toml"))
        .expect("boost scenario");
    let assets = root().join("assets");
    let body = format!(
        "{}\n[analysis.recording]\nflush_interval_s = 0.01\n",
        text.replace("\"../assets", &format!("\"{}", assets.display()))
    );
    let path = dir.join("x51a-boost-ma6.toml");
    std::fs::write(&path, body).expect("write scenario");
    path
}

/// Start `command` (a `hyperbeam run` writing `out_dir/flight.mcap.partial`) and return once
/// a complete chunk of messages is on disk: the signal handler is installed and the time loop
/// has produced samples (the recorder's `start` flushes the header only after both).
pub fn spawn_until_recording(
    command: &mut std::process::Command,
    out_dir: &Path,
) -> std::process::Child {
    let mut child = command.spawn().expect("spawn hyperbeam");
    let partial = out_dir.join("flight.mcap.partial");
    wait_for(
        "a complete MCAP chunk in flight.mcap.partial",
        std::time::Duration::from_secs(120),
        || {
            if let Ok(Some(status)) = child.try_wait() {
                panic!("hyperbeam exited early: {status}");
            }
            mcap_complete_chunks(&partial) > 0
        },
    );
    child
}
