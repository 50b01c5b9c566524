//! The recordings read by tools that share no code with us: the Python `mcap` package (with
//! `jsonschema`), `pymcap-cli doctor`, and the `rerun` CLI of rerun-sdk 0.36.3, all from the
//! venv at `$HYPERBEAM_VENV` (see `.ci/python-requirements.txt`). Unset locally: a note and a
//! pass; unset with `CI` set: a failure.

mod common;

use anyhow::{Context, Result, bail};
use common::Synthetic;
use recorder::{McapRecorder, RecordingOptions, RerunRecorder};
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
    let mut mcap = McapRecorder::create(&path, RecordingOptions::default())?;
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
    let options = RecordingOptions {
        batch_rows: 400,
        ..RecordingOptions::default()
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
    expected.extend(recorder::flight_scalars().map(|s| s.entity.to_string()));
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
    if !verbose.status.success() {
        bail!("rerun rrd print -vv failed:\n{}", text(&verbose));
    }
    let headers = String::from_utf8_lossy(&verbose.stdout);
    let chunks = chunk_headers(&headers);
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
    let mut timelines = std::collections::BTreeMap::<&str, std::collections::BTreeSet<&str>>::new();
    let (mut on_flight_time, mut fixed) = (0, 0);
    for chunk in chunks
        .iter()
        .filter(|c| ours.iter().any(|p| c.entity.starts_with(p)))
    {
        assert!(
            chunk.indexes.iter().all(|i| i == "flight_time"),
            "{}: timelines {:?}, only flight_time allowed (no wall-clock log_time)",
            chunk.entity,
            chunk.indexes
        );
        if chunk.indexes.is_empty() {
            fixed += 1;
        } else {
            on_flight_time += 1;
        }
        timelines
            .entry(chunk.entity.as_str())
            .or_default()
            .extend(chunk.indexes.iter().map(String::as_str));
    }
    // Time series are on flight_time (if the listing's format changed so that no index column
    // is recognised, these fail instead of counting every chunk as static).
    let mut series: Vec<String> = [
        "/response/log_growth",
        "/response/growth_rate_1_s",
        "/response/q",
        "/beam/deflection",
    ]
    .map(String::from)
    .to_vec();
    series.extend(recorder::flight_scalars().map(|s| s.entity.to_string()));
    series.extend((1..=common::MODES).map(|m| recorder::mode_entity(m, recorder::MODE_SCALARS[0])));
    for entity in &series {
        assert!(
            timelines
                .get(entity.as_str())
                .is_some_and(|t| t.contains("flight_time")),
            "{entity}: no chunk on flight_time ({:?})",
            timelines.get(entity.as_str())
        );
    }
    // The scenario, the summary and the undeformed axis are static: no timeline at all.
    for entity in ["/scenario", "/summary", "/beam/axis"] {
        assert!(
            timelines.get(entity).is_some_and(|t| t.is_empty()),
            "{entity}: expected static only, got {:?}",
            timelines.get(entity)
        );
    }
    assert!(
        on_flight_time > 50 && fixed > 5,
        "{on_flight_time} chunks on flight_time, {fixed} static:\n{headers}"
    );
    Ok(())
}

/// One chunk's header in `rerun rrd print -vv` (rerun 0.36.3): its entity and the timelines of
/// its index columns.
struct ChunkHeader {
    entity: String,
    indexes: Vec<String>,
}

/// Parse every chunk header of `rerun rrd print -vv`, strictly: each chunk must name its entity
/// in the title and in its metadata, have one `kind: control` column (RowId), at least one
/// `kind: data` column, and one `index_name` per `kind: index` column. A listing in another
/// format fails here rather than passing as "no index columns, so static".
fn chunk_headers(listing: &str) -> Vec<ChunkHeader> {
    let chunks: Vec<ChunkHeader> = listing
        .split("\nChunk(")
        .skip(1)
        .map(|chunk| {
            let title = chunk.lines().next().unwrap_or("");
            let entity = title
                .split(" - ")
                .nth(1)
                .unwrap_or_else(|| panic!("no entity in chunk title `{title}`"))
                .trim()
                .to_owned();
            // Table cells: between the box-drawing separators, one property per line.
            let cells: Vec<&str> = chunk
                .lines()
                .skip(1)
                .take_while(|l| !l.trim().is_empty())
                .flat_map(|l| l.split(['│', '┆']))
                .map(str::trim)
                .filter(|c| !c.is_empty())
                .collect();
            assert!(
                cells.contains(&format!("* entity_path: {entity}").as_str()),
                "chunk `{title}`: no entity_path metadata in {cells:?}"
            );
            let kinds: Vec<&str> = cells
                .iter()
                .filter_map(|c| c.strip_prefix("kind: "))
                .collect();
            let indexes: Vec<String> = cells
                .iter()
                .filter_map(|c| c.strip_prefix("index_name: "))
                .map(str::to_owned)
                .collect();
            let count = |kind: &str| kinds.iter().filter(|k| **k == kind).count();
            assert_eq!(count("control"), 1, "chunk `{title}`: kinds {kinds:?}");
            assert!(count("data") >= 1, "chunk `{title}`: kinds {kinds:?}");
            assert_eq!(
                count("index"),
                indexes.len(),
                "chunk `{title}`: kinds {kinds:?}, index names {indexes:?}"
            );
            assert_eq!(
                kinds.len(),
                count("control") + count("data") + count("index"),
                "chunk `{title}`: unknown column kind in {kinds:?}"
            );
            ChunkHeader { entity, indexes }
        })
        .collect();
    assert!(!chunks.is_empty(), "no chunk headers in:\n{listing}");
    chunks
}
