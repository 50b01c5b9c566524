//! The command line as a user runs it.

mod common;

use serde_json::Value;
use std::process::Command;

fn hyperbeam(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args(args)
        .output()
        .expect("run hyperbeam")
}

fn json(args: &[&str]) -> Value {
    let out = hyperbeam(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

#[test]
fn modes_json_has_the_documented_keys() {
    let v = json(&["modes", "--json"]);
    let modes = v["modes"].as_array().expect("modes");
    assert_eq!(modes.len(), 6);
    for key in [
        "mode",
        "diagonal_hz",
        "undamped_hz",
        "frequency_hz",
        "growth_rate_1_s",
    ] {
        assert!(modes[0].get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["k_diagonal"].as_array().expect("k").len(), 6);
    assert_eq!(v["m_diagonal"].as_array().expect("m").len(), 6);
    // Lowest first.
    let f: Vec<f64> = modes
        .iter()
        .map(|m| m["frequency_hz"].as_f64().expect("f"))
        .collect();
    assert!(f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
}

#[test]
fn sweep_summary_finds_the_paper_critical_mach() {
    let v = json(&["sweep", "--mach", "0:7:0.05", "--json"]);
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 141);
    let critical = v["summary"]["critical_mach_diagonal"]
        .as_f64()
        .expect("critical Mach");
    // Paper §2.1: about Ma 5.4 (see crates/structure/tests/validation.rs).
    assert!((5.2..=5.6).contains(&critical), "{critical}");
    // The paper's model grows at any v > 0 (DESIGN.md §9): first growth at the first Mach > 0.
    assert_eq!(v["summary"]["first_growth_mach"].as_f64(), Some(0.05));
    assert!(v["summary"].get("divergence_mach").is_some());
}

#[test]
fn sweep_csv_has_one_row_per_mach() {
    let out = hyperbeam(&["sweep", "--mach", "0:1:0.25", "--csv", "--modes", "3"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("utf8");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 6, "{text}");
    assert!(lines[0].starts_with("mach,speed_m_s,k11"));
}

#[test]
fn bad_arguments_exit_2_with_a_message() {
    for args in [
        vec!["modes", "--modes", "0"],
        vec!["modes", "--modes", "61"],
        vec!["sweep", "--mach", "5:1:0.1"],
        vec!["modes", "--vehicle", "/nonexistent/vehicle.toml"],
        vec!["flight", "/nonexistent/scenario.toml"],
    ] {
        let out = hyperbeam(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: "), "{args:?}: {err}");
    }
}

#[test]
fn flight_table_of_the_boost() {
    let root = common::root();
    let scenario = root.join("scenarios/x51a-boost-ma6.toml");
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
    let text = String::from_utf8(out.stdout).expect("utf8");
    let last = text.lines().last().expect("rows");
    let cols: Vec<f64> = last
        .split(',')
        .map(|c| c.parse().expect("number"))
        .collect();
    assert!(
        (cols[0] - 10.2).abs() < 1e-12 && (cols[2] - 6.0).abs() < 1e-9,
        "{last}"
    );
}

#[test]
fn run_writes_a_summary() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenario = common::root().join("scenarios/x51a-boost-ma6.toml");
    let out = hyperbeam(&[
        "run",
        scenario.to_str().expect("path"),
        "--out",
        dir.path().to_str().expect("dir"),
        "--until-s",
        "0.6",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("summary.json")).expect("summary.json");
    let v: Value = serde_json::from_str(&text).expect("JSON");
    for key in [
        "t_end_s",
        "final_log_growth",
        "onset",
        "frozen_prediction",
        "divergence",
        "steps",
        "wall_s",
    ] {
        assert!(v.get(key).is_some(), "summary.json lacks {key}");
    }
    assert!((v["t_end_s"].as_f64().expect("t") - 0.6).abs() < 1e-12);
    assert!(
        v["onset"]["time_s"].as_f64().is_some(),
        "the paper model grows by 10^3 before 0.6 s"
    );
}

/// Bad scenario input (issue 7): exit code 2, one message naming the file, the line:column
/// where the parser knows it, the key and what was expected; nothing written to --out.
#[test]
fn bad_scenarios_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let good = "[vehicle]\nfile = \"@ROOT@/assets/vehicles/x51a.toml\"\n[flight]\naccel_m_s2 = 200.0\nend = { mach = 6.0 }\n[analysis]\nmodes = 6\n";
    let cases = [
        (
            "syntax",
            good.replace("accel_m_s2 = 200.0", "accel_m_s2 = = 200.0"),
            vec!["line 4"],
        ),
        (
            "unknown-key",
            good.replace("modes = 6", "modez = 6"),
            vec!["modez", "line 7", "expected one of"],
        ),
        (
            "wrong-type",
            good.replace("accel_m_s2 = 200.0", "accel_m_s2 = \"fast\""),
            vec!["line 4", "expected f64"],
        ),
        (
            "zero-modes",
            good.replace("modes = 6", "modes = 0"),
            vec!["analysis.modes", "1..=60"],
        ),
        (
            "too-many-modes",
            good.replace("modes = 6", "modes = 61"),
            vec!["analysis.modes", "1..=60"],
        ),
        (
            "threshold",
            good.replace("modes = 6", "onset_threshold = 1.0"),
            vec!["analysis.onset_threshold", "> 1"],
        ),
        (
            "missing-vehicle",
            good.replace("x51a.toml", "nope.toml"),
            vec!["vehicle.file", "nope.toml", "cannot read"],
        ),
        (
            "negative-rate",
            format!("{good}[[flight.burn]]\nregion = \"ab\"\nrate_kg_m_s = -1.0\n"),
            vec!["rate_kg_m_s", "-1"],
        ),
    ];
    for (name, body, needles) in cases {
        check_rejected(
            dir.path(),
            name,
            &common::scenario_file(dir.path(), name, &body),
            &needles,
        );
    }
}

/// Bad vehicle files (issue 7): the same contract, with the vehicle file named in the message.
#[test]
fn bad_vehicles_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let good =
        std::fs::read_to_string(common::root().join("assets/vehicles/x51a.toml")).expect("vehicle");
    let circular = "outer_diameter_m = 0.8, wall_m = 0.08";
    let cases = [
        (
            "vehicle-syntax",
            good.replace("length_m = 2.5", "length_m 2.5"),
            vec!["line 22", "expected"],
        ),
        (
            "vehicle-unknown-key",
            good.replace("density_kg_m3", "densty_kg_m3"),
            vec!["densty_kg_m3", "line 7"],
        ),
        (
            "vehicle-wrong-type",
            good.replace("length_m = 1.5", "length_m = \"long\""),
            vec!["line 17", "expected"],
        ),
        (
            "vehicle-negative-length",
            good.replace("length_m = 1.5", "length_m = -1.5"),
            vec!["segment[1].length_m", "-1.5", "> 0"],
        ),
        (
            "vehicle-e0-zero",
            good.replace("youngs_modulus_pa = 100e9", "youngs_modulus_pa = 0.0"),
            vec!["material.youngs_modulus_pa", "> 0"],
        ),
        (
            "vehicle-e0-negative",
            good.replace("youngs_modulus_pa = 100e9", "youngs_modulus_pa = -1e9"),
            vec!["material.youngs_modulus_pa", "> 0"],
        ),
        (
            "vehicle-wall-too-thick",
            good.replace(circular, "outer_diameter_m = 0.8, wall_m = 0.5"),
            vec!["segment[0].section.wall_m", "0.5"],
        ),
    ];
    for (name, vehicle, needles) in cases {
        let vehicle_path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&vehicle_path, vehicle).expect("write vehicle");
        let body = format!(
            "[vehicle]\nfile = \"{}\"\n[flight]\naccel_m_s2 = 200.0\nend = {{ mach = 6.0 }}\n",
            vehicle_path.display()
        );
        let scenario = common::scenario_file(dir.path(), &format!("scenario-{name}"), &body);
        check_rejected(dir.path(), name, &scenario, &needles);
    }
}

/// `hyperbeam run <scenario>` exits 2 with one message naming `{name}.toml` and every needle,
/// without a panic and without writing into its --out.
fn check_rejected(dir: &std::path::Path, name: &str, path: &std::path::Path, needles: &[&str]) {
    let out_dir = dir.join(format!("out-{name}"));
    let out = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args([
            "run",
            path.to_str().expect("path"),
            "--out",
            out_dir.to_str().expect("dir"),
        ])
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{name}: {err}");
    assert!(
        err.contains(&format!("{name}.toml")),
        "{name}: message must name the file: {err}"
    );
    for needle in needles {
        assert!(
            err.contains(*needle),
            "{name}: message lacks `{needle}`: {err}"
        );
    }
    assert!(!err.contains("panicked"), "{name}: {err}");
    assert!(
        !out_dir.exists() || std::fs::read_dir(&out_dir).expect("dir").next().is_none(),
        "{name}: left files in --out"
    );
}
