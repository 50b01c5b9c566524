//! `hyperbeam run` and `hyperbeam flight` of an aerothermal scenario as a user gets them: the
//! walls in `flight.mcap` (`/flight/walls`) are the flight's walls, the summary names the
//! hottest face, the `.rrd` verifies, and the flight table carries every station and side.

mod common;

use common::root;
use hyperbeam::scenario::Scenario;
use serde_json::Value;
use std::process::Command;

const SCENARIO: &str = "scenarios/x51a-boost-aerothermal.toml";

fn hyperbeam(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args(args)
        .output()
        .expect("run hyperbeam")
}

/// The recorded walls equal the flight's own walls at the same times (exact: the same code on
/// the same inputs, JSON keeps f64 exactly), every recorded face obeys T_r ≤ T₀, and
/// `peak_wall_temperature` is the hottest recorded face.
#[test]
fn the_recorded_walls_are_the_flights_walls() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenario = root().join(SCENARIO);
    let out = hyperbeam(&[
        "run",
        scenario.to_str().expect("path"),
        "--out",
        dir.path().to_str().expect("dir"),
        "--until-s",
        "4",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let loaded = Scenario::load(&scenario).expect("scenario");
    // `--until-s 4` ends the flight's integration there too (its last segment, so its steps).
    let flight = loaded.flight.clone().with_end_s(4.0);
    let mut integrator = flight.integrator();
    let bytes = std::fs::read(dir.path().join("flight.mcap")).expect("mcap");
    let mut hottest = 0.0_f64;
    let mut count = 0;
    for message in mcap::MessageStream::new(&bytes).expect("mcap stream") {
        let message = message.expect("message");
        if message.channel.topic != "/flight/walls" {
            continue;
        }
        count += 1;
        let value: Value = serde_json::from_slice(&message.data).expect("JSON");
        let t_s = value["t_s"].as_f64().expect("t_s");
        let state = integrator.state_at(t_s).expect("state");
        let stations = value["stations"].as_array().expect("stations");
        assert_eq!(stations.len(), state.walls.len());
        for (recorded, wall) in stations.iter().zip(&state.walls) {
            assert_eq!(recorded["x_m"].as_f64(), Some(wall.x_m));
            for (side, ours) in [("windward", wall.windward), ("leeward", wall.leeward)] {
                let face = &recorded[side];
                let surface = face["wall"]["surface_temperature_k"].as_f64().expect("T");
                assert_eq!(surface, ours.surface_temperature_k, "t = {t_s}, {side}");
                let (t_r, t_0) = (
                    face["recovery_temperature_k"].as_f64().expect("T_r"),
                    face["total_temperature_k"].as_f64().expect("T0"),
                );
                assert!(t_r <= t_0, "T_r = {t_r} > T0 = {t_0}");
                assert!(
                    ["laminar", "turbulent"]
                        .contains(&face["boundary_layer"].as_str().expect("bl"))
                );
                hottest = hottest.max(surface);
            }
        }
    }
    // 4 s at the 100 Hz temperature rate, and t = 0.
    assert_eq!(count, 401);
    let summary: Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).expect("summary"))
            .expect("JSON");
    let peak = &summary["peak_wall_temperature"];
    // The summary looks at every 1 kHz sample, the recording at every tenth.
    let peak_k = peak["temperature_k"].as_f64().expect("peak");
    assert!(
        peak_k >= hottest && peak_k - hottest < 1.0,
        "{peak_k} vs {hottest}"
    );
    assert_eq!(peak["side"], "windward");
    assert_eq!(
        peak["x_m"].as_f64(),
        Some(7.5),
        "the nose's windward face, shortest run"
    );
    if let Some(venv) = common::venv() {
        common::rerun_rrd_verify(&venv, &dir.path().join("flight.rrd"));
        python_reads_the_walls(&venv, &dir.path().join("flight.mcap"), count);
    }
}

/// The Python `mcap` reader (an implementation independent of ours) finds `/flight/walls`
/// with its JSON Schema, and every message validates against it (`jsonschema`).
fn python_reads_the_walls(venv: &std::path::Path, mcap: &std::path::Path, count: usize) {
    const CHECK: &str = r#"
import json, sys
import jsonschema
from mcap.reader import make_reader
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    channel = next(c for c in summary.channels.values() if c.topic == "/flight/walls")
    schema = summary.schemas[channel.schema_id]
    assert schema.name == "hyperbeam.Walls" and schema.encoding == "jsonschema", schema
    validator = jsonschema.Draft7Validator(json.loads(schema.data))
    n = 0
    for _, _, message in reader.iter_messages(topics=["/flight/walls"]):
        value = json.loads(message.data)
        validator.validate(value)
        assert message.log_time == round(value["t_s"] * 1e9), message.log_time
        n += 1
print(n)
"#;
    let out = Command::new(venv.join("bin/python"))
        .args(["-c", CHECK])
        .arg(mcap)
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        count.to_string()
    );
}

#[test]
fn the_flight_table_carries_every_station_and_side() {
    let scenario = root().join(SCENARIO);
    let out = hyperbeam(&[
        "flight",
        scenario.to_str().expect("path"),
        "--csv",
        "--every-s",
        "1",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    for column in [
        "x0.5m_windward_wall_temperature_k",
        "x7.5m_leeward_heat_flux_w_m2",
        "x7.5m_windward_boundary_layer",
    ] {
        assert!(header.contains(&column), "{column} in {header:?}");
    }
    // 8 stations × 2 sides × 3 quantities after t, v, Mach, v̇, h, one fuel region, the
    // three temperatures and the three load scalars.
    assert_eq!(header.len(), 5 + 1 + 3 + 3 + 48);
    let last: Vec<&str> = lines.last().expect("a row").split(',').collect();
    assert_eq!(last.len(), header.len());
    let nose = header
        .iter()
        .position(|c| *c == "x7.5m_windward_wall_temperature_k")
        .expect("column");
    let tail = header
        .iter()
        .position(|c| *c == "x0.5m_windward_wall_temperature_k")
        .expect("column");
    let value = |i: usize| last[i].parse::<f64>().expect("number");
    assert!(
        value(nose) > value(tail),
        "the nose runs hotter than the tail"
    );
}

/// A frozen state has no flight history: `--thermal-mach` on an aerothermal scenario is bad
/// input, said so.
#[test]
fn thermal_mach_of_an_aerothermal_scenario_is_refused() {
    let scenario = root().join(SCENARIO);
    let out = hyperbeam(&[
        "modes",
        "--scenario",
        scenario.to_str().expect("path"),
        "--thermal-mach",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--thermal-mach") && err.contains("aerothermal"),
        "{err}"
    );
}
