//! The loads on the command line: sweeps over v̇ and fuel (their findings and rows against the
//! library and Beal's number), the thrust and aerodynamics options, and the input they refuse.

mod common;

use serde_json::Value;
use std::path::{Path, PathBuf};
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

/// A uniform free-free beam with EI = m = l = 1 (E = 12, a solid 1 × 1 square), so v̇ = T l²/EI.
fn uniform_vehicle(dir: &Path) -> PathBuf {
    let path = dir.join("uniform.toml");
    std::fs::write(
        &path,
        "name = \"uniform\"\n[material]\nyoungs_modulus_pa = 12.0\ndensity_kg_m3 = 1.0\n\
         [[segment]]\nname = \"beam\"\nlength_m = 1.0\n\
         section = { shape = \"square_tube\", side_m = 1.0, wall_m = 0.5 }\n",
    )
    .expect("write vehicle");
    path
}

/// Defect guarded: the accel sweep reporting in the wrong unit, at the wrong point, or with the
/// thrust of another mass. Beal's follower flutter (T l²/EI = 109.69) must come out of
/// `sweep --accel-m-s2 … --thrust follower` as the first grid point past it; the rows carry
/// the swept v̇ and T = v̇·m.
#[test]
fn accel_sweep_finds_beals_follower_flutter() {
    let dir = tempfile::tempdir().expect("tempdir");
    let vehicle = uniform_vehicle(dir.path());
    let v = json(&[
        "sweep",
        "--vehicle",
        vehicle.to_str().expect("path"),
        "--accel-m-s2",
        "100:120:0.01",
        "--thrust",
        "follower",
        "--modes",
        "10",
        "--json",
    ]);
    let summary = &v["summary"];
    assert_eq!(summary["swept"], "accel_m_s2");
    let tau = summary["undamped_coalescence_accel_m_s2"]
        .as_f64()
        .expect("a coalescence in range");
    assert!((tau / 109.69 - 1.0).abs() < 3e-3, "T l²/EI = {tau}");
    // The 10-mode Galerkin value is 109.7026 (crates/structure/tests/loads.rs): the grid's first
    // point at or after it.
    assert!(
        (tau - 109.71).abs() < 1e-9,
        "first grid point after 109.7026: {tau}"
    );
    assert_eq!(
        summary["first_growth_accel_m_s2"],
        summary["undamped_coalescence_accel_m_s2"]
    );
    assert_eq!(summary["divergence_accel_m_s2"], Value::Null);
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 2001);
    for (k, row) in rows.iter().enumerate().step_by(250) {
        let a = 100.0 + k as f64 * 0.01;
        assert_eq!(row["accel_m_s2"].as_f64(), Some(a));
        let thrust = row["thrust_n"].as_f64().expect("thrust");
        assert!((thrust - a).abs() < 1e-9 * a, "T = v̇·m = {a}: {thrust}");
        assert_eq!(row["mach"].as_f64(), Some(0.0));
    }
}

/// Defect guarded: rigid-body divergence lost (rigid modes left out of the finding) or found at
/// zero thrust (the rigid zeros counted). Under a dead thrust the rigid pitch diverges at the
/// first thrust > 0.
#[test]
fn accel_sweep_finds_the_dead_thrusts_rigid_pitch_divergence() {
    let dir = tempfile::tempdir().expect("tempdir");
    let vehicle = uniform_vehicle(dir.path());
    let v = json(&[
        "sweep",
        "--vehicle",
        vehicle.to_str().expect("path"),
        "--accel-m-s2",
        "0:2:0.5",
        "--thrust",
        "dead",
        "--basis",
        "with-rigid-modes",
        "--json",
    ]);
    assert_eq!(v["summary"]["divergence_accel_m_s2"].as_f64(), Some(0.5));
    // The elastic modes alone have not diverged (the Mach findings count only them).
    assert!(
        v["rows"]
            .as_array()
            .expect("rows")
            .iter()
            .all(|r| r["divergent"] == false)
    );
}

/// Defect guarded: the fuel sweep's findings taken from another point than the first that shows
/// them. The default vehicle at Ma 5.5 (past the unheated K(1,1) = 0 at Ma 5.35 full): K(1,1)
/// rises as fuel burns (less mass, less centripetal softening), so K(1,1) ≤ 0 holds from some
/// fuel upward; the summary's value must be the first row whose K(1,1) ≤ 0.
#[test]
fn fuel_sweep_reports_the_first_row_of_each_finding() {
    let v = json(&[
        "sweep",
        "--mach",
        "5.5",
        "--fuel-kg-m",
        "0:250:10",
        "--json",
    ]);
    let rows = v["rows"].as_array().expect("rows");
    let first = |event: &dyn Fn(&Value) -> bool| {
        rows.iter()
            .find(|r| event(r))
            .map(|r| r["fuel_kg_m"].as_f64().expect("fuel"))
    };
    let critical = first(&|r| r["k_diagonal"][0].as_f64().expect("k11") <= 0.0);
    assert!(critical.is_some(), "the range crosses K(1,1) = 0");
    assert_eq!(
        v["summary"]["critical_fuel_kg_m_diagonal"].as_f64(),
        critical
    );
    let growth = first(&|r| r["max_growth_rate_1_s"].as_f64().expect("σ") > 1e-6);
    assert_eq!(v["summary"]["first_growth_fuel_kg_m"].as_f64(), growth);
    for row in rows {
        assert_eq!(row["mach"].as_f64(), Some(5.5));
    }
}

#[test]
fn load_options_refuse_bad_input_with_exit_2() {
    for (args, needle) in [
        (
            vec!["sweep", "--mach", "0:1:0.5", "--accel-m-s2", "0:10:1"],
            "only one range",
        ),
        (vec!["sweep", "--accel-m-s2", "10"], "give one range"),
        (vec!["sweep", "--accel-m-s2", "5:1:1"], "--accel-m-s2 5:1:1"),
        (vec!["sweep", "--fuel-kg-m", "-1:10:1"], "--fuel-kg-m"),
        (vec!["modes", "--accel-m-s2", "0:10:1"], "one value"),
        (vec!["modes", "--altitude-m", "90000"], "[0, 86000]"),
        (vec!["modes", "--accel-m-s2", "fast"], "not a number"),
        (vec!["modes", "--thrust", "sideways"], "sideways"),
    ] {
        let out = hyperbeam(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: message lacks `{needle}`: {err}"
        );
    }
}

/// Defect guarded: a bad `[model]` thrust or aerodynamics accepted, or piston theory run where
/// US76 has no density. Exit 2, the file and key named, nothing written.
#[test]
fn bad_load_models_in_a_scenario_exit_2_naming_the_key() {
    let dir = tempfile::tempdir().expect("tempdir");
    let good = "[vehicle]\nfile = \"@ROOT@/assets/vehicles/x51a.toml\"\n[flight]\naccel_m_s2 = 200.0\nend = { mach = 2.0 }\n[model]\n";
    for (name, body, needles) in [
        (
            "thrust",
            format!("{good}thrust = \"sideways\"\n"),
            vec!["sideways", "paper", "follower", "dead"],
        ),
        (
            "aerodynamics",
            format!("{good}aerodynamics = \"newtonian\"\n"),
            vec!["newtonian", "piston_theory"],
        ),
        (
            "piston-altitude",
            format!("{good}aerodynamics = \"piston_theory\"\n").replace(
                "accel_m_s2 = 200.0",
                "accel_m_s2 = 200.0\naltitude_m = 90000.0",
            ),
            vec!["model.aerodynamics", "86000", "90000"],
        ),
    ] {
        let path = common::scenario_file(dir.path(), name, &body);
        let out_dir = dir.path().join(format!("out-{name}"));
        let out = hyperbeam(&[
            "run",
            path.to_str().expect("path"),
            "--out",
            out_dir.to_str().expect("dir"),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(&format!("{name}.toml")), "{name}: {err}");
        for needle in needles {
            assert!(err.contains(needle), "{name}: lacks `{needle}`: {err}");
        }
        assert!(!out_dir.exists() || std::fs::read_dir(&out_dir).expect("dir").next().is_none());
    }
}

/// Defect guarded: the new terms lost between the scenario and the time loop. A boost at 20 km
/// under follower thrust and piston theory: the run's frozen modes at t = 5 s (its MCAP `/modes`)
/// must be those `modes` finds for the same model at that state (v = 1000 m/s, full fuel), f₁
/// and σ₁ (σ carries piston theory's damping, f its stiffness and the thrust's); `modes` without
/// piston theory, or with the paper's thrust, differs there, so the check can fail. The
/// recorded thrust is v̇ times the whole mass.
#[test]
fn a_run_carries_the_thrust_operator_and_piston_theory() {
    let dir = tempfile::tempdir().expect("tempdir");
    let body = "[vehicle]\nfile = \"@ROOT@/assets/vehicles/x51a.toml\"\n[flight]\naccel_m_s2 = 200.0\naltitude_m = 20000.0\nspeed_of_sound = \"us76\"\nend = { duration_s = 5.0 }\n[model]\nthrust = \"follower\"\naerodynamics = \"piston_theory\"\n[analysis]\nmodes = 4\n";
    let path = common::scenario_file(dir.path(), "loaded", body);
    let out_dir = dir.path().join("out");
    let out = hyperbeam(&[
        "run",
        path.to_str().expect("path"),
        "--out",
        out_dir.to_str().expect("dir"),
        "--no-rrd",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(out_dir.join("flight.mcap")).expect("mcap");
    let (mut modes, mut state) = (None, None);
    for message in mcap::MessageStream::new(&bytes).expect("mcap") {
        let message = message.expect("message");
        let value: Value = serde_json::from_slice(&message.data).expect("JSON");
        if value["t_s"].as_f64() != Some(5.0) {
            continue;
        }
        match message.channel.topic.as_str() {
            "/modes" => modes = Some(value),
            "/flight/state" => state = Some(value),
            _ => {}
        }
    }
    let (modes, state) = (
        modes.expect("/modes at 5 s"),
        state.expect("/flight/state at 5 s"),
    );
    let speed = state["speed_m_s"].as_f64().expect("v");
    let sound = state["speed_of_sound_m_s"].as_f64().expect("a");
    let thrust = state["thrust_n"].as_f64().expect("thrust");
    let q = state["dynamic_pressure_pa"].as_f64().expect("q");
    let scenario = path.to_str().expect("path");
    let at = |extra: &[&str]| {
        let (v, a) = (speed.to_string(), sound.to_string());
        let mut args = vec![
            "modes",
            "--scenario",
            scenario,
            "--speed-m-s",
            &v,
            "--speed-of-sound-m-s",
            &a,
            "--accel-m-s2",
            "200",
            "--altitude-m",
            "20000",
            "--json",
        ];
        args.extend_from_slice(extra);
        let v = json(&args);
        let mode = &v["modes"][0];
        (
            mode["frequency_hz"].as_f64().expect("f"),
            mode["growth_rate_1_s"].as_f64().expect("σ"),
        )
    };
    let recorded = (
        modes["modes"][0]["frequency_hz"].as_f64().expect("f"),
        modes["modes"][0]["growth_rate_1_s"].as_f64().expect("σ"),
    );
    // The run's modes come from its refined eigenbasis, a fresh solve from `modes`: they agree
    // to about 1e-9 (seen: 1.3e-10 in f, 1.1e-9 in σ); 1e-7 leaves room for round-off.
    let close = |a: (f64, f64), b: (f64, f64)| {
        (a.0 - b.0).abs() <= 1e-7 * a.0.abs() && (a.1 - b.1).abs() <= 1e-7 * a.1.abs().max(1e-3)
    };
    assert!(
        close(recorded, at(&[])),
        "run {recorded:?} vs modes {:?}",
        at(&[])
    );
    assert!(
        !close(recorded, at(&["--aerodynamics", "none"])),
        "piston theory changes mode 1"
    );
    assert!(
        !close(recorded, at(&["--thrust", "paper"])),
        "the thrust operator changes mode 1"
    );
    // T = v̇·(structure + fuel). The structure, 600 kg/m³ × A over the segments of
    // docs/model.md §7: a 2 m × 0.180956 m² (tube 0.8/0.64), b 1.5 m × 0.165478 (the mean of
    // a's and c's, A linear), c 2.5 m × 0.15 (square 0.8/0.7), d 2 m × 0.1792 (the mean of the
    // box's 0.2304 and 0.128, A linear in h): 806.12 kg; the fuel 250.8 kg/m × 3.5 m.
    // q = ½ρV² with US76's 0.088910 kg/m³ at 20 km (Table I).
    let structure = 600.0 * (2.0 * 0.180956 + 1.5 * 0.165478 + 2.5 * 0.15 + 2.0 * 0.1792);
    let expected = 200.0 * (structure + 250.8 * 3.5);
    assert!(
        (thrust / expected - 1.0).abs() < 1e-5,
        "T = {thrust}, {expected}"
    );
    assert!(
        (q / (0.5 * 0.088910 * speed * speed) - 1.0).abs() < 1e-4,
        "q = {q}"
    );
}
