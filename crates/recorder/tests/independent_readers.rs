//! The recordings read by tools that share no code with us: the Python `mcap` package (with
//! `jsonschema`), `pymcap-cli doctor`, and the `rerun` CLI of rerun-sdk 0.36.3, all from the
//! venv at `$HYPERBEAM_VENV` (see `.ci/python-requirements.txt`). Unset locally: a note and a
//! pass; unset with `CI` set: a failure.

mod common;

use anyhow::{Context, Result, bail};
use common::Synthetic;
use recorder::{McapRecorder, RecorderOptions, RerunRecorder};
use std::path::Path;
use std::process::{Command, Output};

const CHECK_MCAP_PY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/readers/check_mcap.py");

fn run(command: &mut Command) -> Result<Output> {
    let output = command
        .output()
        .with_context(|| format!("could not run {command:?}"))?;
    Ok(output)
}

fn text(output: &Output) -> String {
    format!(
        "status {}\n--- stdout\n{}\n--- stderr\n{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// The `rerun` CLI with its state kept out of the home directory; `CI` set turns Rerun's
/// analytics off (re_analytics' documented behaviour), so tests send nothing anywhere.
fn rerun_cli(venv: &Path, scratch: &Path) -> Command {
    let mut command = Command::new(venv.join("bin/rerun"));
    command
        .env("XDG_CONFIG_HOME", scratch.join("config"))
        .env("XDG_DATA_HOME", scratch.join("data"))
        .env("XDG_CACHE_HOME", scratch.join("cache"))
        .env("CI", "1");
    command
}

#[test]
fn python_mcap_reader_and_pymcap_cli_doctor() -> Result<()> {
    let Some(venv) = common::venv() else {
        return Ok(());
    };
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("flight.mcap");
    let flight = Synthetic::new(2.0);
    let mut mcap = McapRecorder::create(&path, RecorderOptions::default())?;
    common::drive(&mut mcap, &flight).map_err(|e| anyhow::anyhow!("{e}"))?;

    let response = flight.response_samples().div_ceil(2);
    let expected = serde_json::json!({
        "counts": {
            "/flight/state": response,
            "/response": response,
            "/flight/temperature": flight.response_samples().div_ceil(20),
            "/modes": flight.tracking_samples(),
            "/beam": 1 + response + flight.tracking_samples(),
            "/events": 3,
        },
        "event_times_ns": common::events(flight.t_end_s)
            .iter()
            .map(|e| (e.t_s * 1e9).round() as u64)
            .collect::<Vec<_>>(),
        "scenario_toml": common::SCENARIO_TOML,
    });
    let output = run(Command::new(venv.join("bin/python"))
        .arg(CHECK_MCAP_PY)
        .arg(&path)
        .arg(expected.to_string()))?;
    if !output.status.success() {
        bail!("check_mcap.py failed:\n{}", text(&output));
    }
    let report: serde_json::Value = serde_json::from_slice(&output.stdout)
        .with_context(|| format!("check_mcap.py report:\n{}", text(&output)))?;
    assert_eq!(report["ok"], true);
    assert_eq!(report["compression"], serde_json::json!(["zstd"]));

    // pymcap-cli installs the `pymcap-cli` command; `doctor` exits 0 on a valid file.
    let doctor = run(Command::new(venv.join("bin/pymcap-cli"))
        .arg("doctor")
        .arg("--strict-message-order")
        .arg(&path))?;
    if !doctor.status.success() {
        // Strict order is a nicety (events arrive between samples); the spec check is not.
        let lenient = run(Command::new(venv.join("bin/pymcap-cli"))
            .arg("doctor")
            .arg(&path))?;
        if !lenient.status.success() {
            bail!("pymcap-cli doctor failed:\n{}", text(&lenient));
        }
        eprintln!(
            "note: doctor --strict-message-order complained:\n{}",
            text(&doctor)
        );
    }
    Ok(())
}

#[test]
fn rerun_cli_verifies_and_lists_the_entities() -> Result<()> {
    let Some(venv) = common::venv() else {
        return Ok(());
    };
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("flight.rrd");
    let flight = Synthetic::new(1.5);
    // Small batches: several send_columns chunks per entity.
    let options = RecorderOptions {
        batch_rows: 400,
        ..RecorderOptions::default()
    };
    let mut rrd = RerunRecorder::save(&path, options)?;
    common::drive(&mut rrd, &flight).map_err(|e| anyhow::anyhow!("{e}"))?;
    drop(rrd);

    let verify = run(rerun_cli(&venv, dir.path())
        .args(["rrd", "verify"])
        .arg(&path))?;
    if !verify.status.success() {
        bail!("rerun rrd verify failed:\n{}", text(&verify));
    }
    let print = run(rerun_cli(&venv, dir.path())
        .args(["rrd", "print"])
        .arg(&path))?;
    if !print.status.success() {
        bail!("rerun rrd print failed:\n{}", text(&print));
    }
    let listing = String::from_utf8_lossy(&print.stdout);
    let mut expected: Vec<String> = [
        "/scenario",
        "/summary",
        "/events",
        "/beam/axis",
        "/beam/deflection",
        "/beam/mode_1",
        "/beam/mode_3",
        "/response/log_growth",
        "/response/growth_rate_1_s",
        "/response/q",
        "/response/q_dot",
        "/flight/temperature_profile_k",
        "/basis/1/k_jj",
        "/basis/6/m_jj",
    ]
    .map(String::from)
    .to_vec();
    expected.extend(recorder::FLIGHT_SCALARS.map(String::from));
    expected.extend(flight.fuel_regions.iter().map(|r| recorder::fuel_entity(r)));
    for mode in 1..=common::MODES {
        expected.extend(recorder::MODE_SCALARS.map(|name| recorder::mode_entity(mode, name)));
    }
    let listed: std::collections::BTreeSet<&str> = listing
        .lines()
        .filter_map(|line| line.split(" - ").nth(1))
        .filter_map(|rest| rest.split_whitespace().next())
        .collect();
    for entity in &expected {
        assert!(
            listed.contains(entity.as_str()),
            "{entity} not in rrd print:\n{listing}"
        );
    }
    // The blueprint travels with the recording, and no wall-clock timeline does.
    assert!(
        listing.contains("Blueprint"),
        "no blueprint store:\n{listing}"
    );
    let verbose = run(rerun_cli(&venv, dir.path())
        .args(["rrd", "print", "-vv"])
        .arg(&path))?;
    let headers = String::from_utf8_lossy(&verbose.stdout);
    // Per chunk of our entities (the blueprint store, built by the SDK, keeps its own log_time).
    let ours = [
        "/flight",
        "/response",
        "/modes",
        "/basis",
        "/beam",
        "/events",
        "/scenario",
        "/summary",
    ];
    let mut checked = 0;
    for chunk in headers.split("Chunk(").skip(1) {
        let entity = chunk.split(" - ").nth(1).unwrap_or("").trim();
        if ours.iter().any(|prefix| entity.starts_with(prefix)) {
            checked += 1;
            assert!(
                !chunk.contains("log_time"),
                "wall-clock log_time in {entity}"
            );
            let is_static = chunk.lines().next().is_some_and(|l| l.contains("static"))
                || !chunk.contains("index_name");
            assert!(
                is_static || chunk.contains("flight_time"),
                "{entity} not on flight_time"
            );
        }
    }
    assert!(
        checked > 50,
        "only {checked} chunks of ours found:\n{headers}"
    );
    Ok(())
}
