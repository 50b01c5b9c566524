//! `hyperbeam run` recordings as a user gets them: the numbers in the files are the numbers the
//! simulation computed; files are deterministic, finalised on interrupt, never half-named.

mod common;

use common::{Collect, root};
use hyperbeam::scenario::Scenario;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;
use structure::observer::{FlightObserver, ModesSample, ObserverError, ResponseSample, RunContext};
use structure::simulation::Simulation;

fn run_boost(out: &Path, extra: &[&str]) -> std::process::Output {
    let scenario = root().join("scenarios/x51a-boost-ma6.toml");
    let mut args = vec![
        "run",
        scenario.to_str().expect("path"),
        "--out",
        out.to_str().expect("dir"),
    ];
    args.extend_from_slice(extra);
    Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args(&args)
        .output()
        .expect("run hyperbeam")
}

/// JSON messages of one topic, by their sample index.
fn messages(path: &Path, topic: &str) -> BTreeMap<u64, Value> {
    let bytes = std::fs::read(path).expect("read mcap");
    let mut out = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).expect("mcap stream") {
        let message = message.expect("message");
        if message.channel.topic == topic {
            let value: Value = serde_json::from_slice(&message.data).expect("JSON message");
            let index = value["index"].as_u64().expect("index");
            assert_eq!(
                message.log_time,
                (index as f64 * 1e6).round() as u64,
                "log time = simulation time (1 kHz)"
            );
            out.insert(index, value);
        }
    }
    out
}

/// Collects f₁ of the full model and the response, like the recorders see them.
#[derive(Default)]
struct Both {
    response: Collect,
    f1_hz: BTreeMap<u64, f64>,
}

impl FlightObserver for Both {
    fn start(&mut self, c: &RunContext<'_>) -> Result<(), ObserverError> {
        self.response.start(c)
    }
    fn response(&mut self, s: &ResponseSample<'_>) -> Result<(), ObserverError> {
        self.response.response(s)
    }
    fn modes(&mut self, s: &ModesSample<'_>) -> Result<(), ObserverError> {
        self.f1_hz.insert(s.index, s.modes[0].frequency_hz);
        Ok(())
    }
}

/// g(t), Mach and f₁ in flight.mcap equal the library's own run of the same scenario, and the
/// last g equals summary.json. Exact equality: the binary and this test run the same code on
/// the same inputs (deterministic), and JSON keeps f64 exactly (shortest round-trip form).
#[test]
fn recorded_numbers_are_the_simulated_numbers() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = run_boost(dir.path(), &["--until-s", "1", "--no-rrd"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mcap_path = dir.path().join("flight.mcap");
    let response = messages(&mcap_path, "/response");
    let state = messages(&mcap_path, "/flight/state");
    let modes = messages(&mcap_path, "/modes");
    assert_eq!(response.len(), 1001);

    let scenario = Scenario::load(&root().join("scenarios/x51a-boost-ma6.toml")).expect("scenario");
    let flight = scenario.flight.clone().with_end_s(1.0);
    let model = scenario.model(None);
    let mut both = Both::default();
    let summary = Simulation::new(&model, &flight, &scenario.file.analysis.time_loop)
        .scenario(&scenario.name, &scenario.text)
        .run(&mut both, &AtomicBool::new(false));
    for index in [0u64, 137, 500, 1000] {
        let sample = &both.response.samples[index as usize];
        assert_eq!(
            response[&index]["log_growth"].as_f64(),
            Some(sample.log_growth),
            "g at {index}"
        );
        assert_eq!(
            state[&index]["mach"].as_f64(),
            Some(sample.mach),
            "Mach at {index}"
        );
        let f1 = modes[&index]["modes"][0]["frequency_hz"].as_f64();
        assert_eq!(f1, Some(both.f1_hz[&index]), "f1 at {index}");
    }
    let written: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("summary.json")).expect("summary"),
    )
    .expect("JSON");
    assert_eq!(
        written["final_log_growth"].as_f64(),
        Some(summary.final_log_growth)
    );
    assert_eq!(
        response[&1000]["log_growth"].as_f64(),
        Some(summary.final_log_growth)
    );
}

/// Same scenario, same binary: byte-identical MCAP, identical summary.json but for wall_s; the
/// completed .rrd passes `rerun rrd verify`. Guards against nondeterminism (thread timing,
/// hash order, wall clock in the files) and an .rrd that Rerun cannot read back.
#[test]
fn runs_are_deterministic() {
    let (a, b) = (
        tempfile::tempdir().expect("tempdir"),
        tempfile::tempdir().expect("tempdir"),
    );
    for dir in [&a, &b] {
        let out = run_boost(dir.path(), &["--until-s", "0.5"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let read = |d: &tempfile::TempDir, f: &str| std::fs::read(d.path().join(f)).expect("file");
    assert!(
        read(&a, "flight.mcap") == read(&b, "flight.mcap"),
        "MCAP files differ"
    );
    let summary = |d: &tempfile::TempDir| {
        let mut v: Value = serde_json::from_slice(&read(d, "summary.json")).expect("JSON");
        v["wall_s"] = Value::Null;
        v["files"] = Value::Null;
        v
    };
    assert_eq!(summary(&a), summary(&b));
    // Finalised names only; no partial files left.
    for dir in [&a, &b] {
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .expect("dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.ends_with(".partial")), "{names:?}");
        assert!(names.contains(&"flight.rrd".to_string()), "{names:?}");
    }
    // A completed run's .rrd read by rerun 0.36.3's own verifier (footer, every chunk decodes).
    if let Some(venv) = common::venv() {
        common::rerun_rrd_verify(&venv, &a.path().join("flight.rrd"));
    }
}

/// SIGINT or SIGTERM during a run: stops at the next output sample, finalises the MCAP (summary
/// section readable, every /response sample up to the stop present) and the .rrd, writes
/// summary.json with status "interrupted" and the time reached, exits 130. The signal is sent
/// once samples are on disk (a complete MCAP chunk of them, which comes after the signal
/// handler is installed), not after a guessed sleep. Guards against a signal that kills instead
/// of stopping, recordings left unfinalised or truncated, and a wrong status or exit code.
#[cfg(unix)]
#[test]
fn interrupt_finalises_the_recordings() {
    for signal in ["-INT", "-TERM"] {
        let (scenario_dir, dir) = (
            tempfile::tempdir().expect("tempdir"),
            tempfile::tempdir().expect("tempdir"),
        );
        let scenario = common::boost_flushing_often(scenario_dir.path());
        // The reference integrator runs the boost for minutes: plenty of time to interrupt it.
        let mut command = Command::new(env!("CARGO_BIN_EXE_hyperbeam"));
        command
            .args(["run", scenario.to_str().expect("path"), "--out"])
            .arg(dir.path())
            .args(["--integrator", "reference"])
            .stdout(std::process::Stdio::null());
        let mut child = common::spawn_until_recording(&mut command, dir.path());
        let status = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .expect("kill");
        assert!(status.success());
        let exit = child.wait().expect("wait");
        assert_eq!(exit.code(), Some(130), "{signal}");
        let summary: Value = serde_json::from_slice(
            &std::fs::read(dir.path().join("summary.json")).expect("summary"),
        )
        .expect("JSON");
        assert_eq!(summary["status"], "interrupted", "{signal}");
        let t = summary["t_end_s"].as_f64().expect("t_end_s");
        // The signal came once a chunk was on disk, which can be before the loop's first check
        // of the flag, at the sample t = 0 (the first chunk holds what `start` wrote).
        assert!((0.0..10.2).contains(&t), "{signal}: {t}");
        let mcap_path = dir.path().join("flight.mcap");
        let bytes = std::fs::read(&mcap_path).expect("mcap");
        let info = mcap::Summary::read(&bytes)
            .expect("readable")
            .expect("summary section written");
        assert!(info.stats.expect("statistics").message_count > 0);
        assert_eq!(
            messages(&mcap_path, "/response").len() as u64,
            (t * 1000.0).round() as u64 + 1,
            "{signal}: one /response per ms up to t_end"
        );
        let mut names: Vec<String> = std::fs::read_dir(dir.path())
            .expect("dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["flight.mcap", "flight.rrd", "summary.json"],
            "{signal}"
        );
        if let Some(venv) = common::venv() {
            common::rerun_rrd_verify(&venv, &dir.path().join("flight.rrd"));
        }
    }
}

/// Reads every `/flight/**` scalar of an `.rrd` back through rerun-sdk's own query engine (its
/// catalog server and datafusion) and prints `{entity: [[flight_time_ns, value], …]}`.
const RRD_FLIGHT_SCALARS: &str = r#"
import json, sys
import pyarrow as pa
import rerun as rr
with rr.server.Server(datasets={"d": [sys.argv[1]]}) as server:
    view = server.client().get_dataset("d").filter_contents(["/flight/**"])
    table = view.reader(index="flight_time").to_arrow_table()
times = table.column("flight_time").cast(pa.int64()).to_pylist()
out = {}
for name in table.column_names:
    if not name.endswith(":Scalars:scalars"):
        continue
    values = table.column(name).to_pylist()
    # JSON has no NaN: a NaN scalar goes out as null.
    out[name.split(":")[0]] = [[t, v[0] if v[0] == v[0] else None] for t, v in zip(times, values) if v]
print(json.dumps(out))
"#;

/// The `.rrd`'s flight scalars carry the values of the MCAP's `/flight/state`, each in its own
/// column: read back by Rerun's query engine (not by our code) and compared exactly with the
/// MCAP's messages at the same flight time. Defect guarded: a value recorded under another
/// scalar's entity (`/flight/mach` holding v̇), which the entity, timeline and verifier checks
/// cannot see.
#[test]
fn the_rrd_flight_scalars_are_the_mcap_flight_state() {
    let Some(venv) = common::venv() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    let out = run_boost(dir.path(), &["--until-s", "0.3"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let states = messages(&dir.path().join("flight.mcap"), "/flight/state");
    let read = Command::new(venv.join("bin/python"))
        .args(["-c", RRD_FLIGHT_SCALARS])
        .arg(dir.path().join("flight.rrd"))
        .output()
        .expect("python");
    assert!(
        read.status.success(),
        "{}",
        String::from_utf8_lossy(&read.stderr)
    );
    let rrd: BTreeMap<String, Vec<(i64, Option<f64>)>> =
        serde_json::from_slice(&read.stdout).expect("JSON from the reader");
    let field = |entity: &str, state: &Value| -> Option<f64> {
        let name = entity.trim_start_matches("/flight/");
        match name {
            "temperature_k/min" => state["temperature_min_k"].as_f64(),
            "temperature_k/mean" => state["temperature_mean_k"].as_f64(),
            "temperature_k/max" => state["temperature_max_k"].as_f64(),
            _ => match name.strip_prefix("fuel_kg_m/") {
                Some(region) => state["fuel_kg_m"][region].as_f64(),
                None => state[name].as_f64(),
            },
        }
    };
    let mut entities: Vec<String> = recorder::flight_scalars()
        .map(|s| s.entity.to_string())
        .collect();
    entities.push(recorder::fuel_entity("ab"));
    for entity in &entities {
        let rows = rrd
            .get(entity)
            .unwrap_or_else(|| panic!("{entity} not read back"));
        assert!(rows.len() > 100, "{entity}: {} rows", rows.len());
        for &(t_ns, value) in rows {
            let index = u64::try_from(t_ns / 1_000_000).expect("t ≥ 0");
            let state = &states[&index];
            // NaN in the .rrd where the MCAP has null (no dynamic pressure outside US76).
            let expected = field(entity, state).unwrap_or(f64::NAN);
            let value = value.unwrap_or(f64::NAN);
            assert!(
                value == expected || (value.is_nan() && expected.is_nan()),
                "{entity} at sample {index}: .rrd {value} vs MCAP {expected}"
            );
        }
    }
}
