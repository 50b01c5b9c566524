//! The command line as a user runs it: the values and types of what it prints and writes, checked
//! against the library or against numbers found independently, not only the keys' presence.

mod common;

use serde_json::Value;
use std::path::Path;
use std::process::Command;
use structure::reference::PAPER_SPEED_OF_SOUND_M_S;
use structure::{FrozenModes, LoadState, ModeKind, ModelConfig, StructuralModel, Vehicle, analyze};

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

fn stdout(args: &[&str]) -> String {
    let out = hyperbeam(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf8")
}

/// A JSON number (not null, not a string), with the key named when it is not.
fn num(v: &Value, what: &str) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{what}: expected a number, got {v}"))
}

/// A CSV table read by its header: cells are looked up by column name, so a renamed, moved or
/// missing column fails instead of silently reading the neighbouring numbers.
struct Csv {
    columns: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn parse(text: &str) -> Self {
        let mut lines = text.lines();
        let columns: Vec<String> = lines
            .next()
            .expect("a header line")
            .split(',')
            .map(str::to_owned)
            .collect();
        let unique: std::collections::BTreeSet<&String> = columns.iter().collect();
        assert_eq!(
            unique.len(),
            columns.len(),
            "duplicate columns: {columns:?}"
        );
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect();
        for (i, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), columns.len(), "row {i} has {} cells", row.len());
        }
        Self { columns, rows }
    }

    fn text(&self, row: usize, column: &str) -> &str {
        let j = self
            .columns
            .iter()
            .position(|c| c == column)
            .unwrap_or_else(|| panic!("no column `{column}` in {:?}", self.columns));
        &self.rows[row][j]
    }

    fn f64(&self, row: usize, column: &str) -> f64 {
        let cell = self.text(row, column);
        cell.parse()
            .unwrap_or_else(|_| panic!("row {row}, {column}: `{cell}` is not a number"))
    }
}

/// The frozen-time analysis the CLI's defaults describe (built-in vehicle, paper basis and
/// terms, full fuel, no heating, v̇ = 0) with `modes` modes, computed here through the structure
/// library rather than through the CLI.
struct Frozen {
    model: StructuralModel,
    fuel_kg_m: Vec<f64>,
}

impl Frozen {
    fn default_cli(modes: usize) -> Self {
        let vehicle = Vehicle::x51a();
        let fuel_kg_m = vehicle.initial_fuel_kg_m();
        let model = StructuralModel::new(
            &vehicle,
            ModelConfig::default().switches(),
            modes,
            Vec::new(),
        );
        Self { model, fuel_kg_m }
    }

    fn at_mach(&self, mach: f64) -> FrozenModes {
        let load = LoadState {
            speed_m_s: mach * PAPER_SPEED_OF_SOUND_M_S,
            accel_m_s2: 0.0,
            fuel_kg_m: self.fuel_kg_m.clone(),
            thermal_weights: Vec::new(),
            ..Default::default()
        };
        analyze(
            &self.model.assemble(&load),
            self.model.basis().rigid_count(),
            0.0,
        )
        .expect("frozen analysis")
    }
}

/// The Mach in [lo, hi] (≤ 7 wide) where `event` starts (false at lo, true at hi), to 1e-12:
/// 43 halvings of the library's bisection.
fn bisect(lo: f64, hi: f64, event: impl Fn(f64) -> bool) -> f64 {
    structure::frozen::bisect(lo, hi, 43, |m| Ok::<_, std::convert::Infallible>(event(m)))
        .unwrap_or_else(|never| match never {})
        .unwrap_or_else(|| panic!("no change of {lo}..{hi}"))
}

/// The sweep's grid point START + k·STEP that first reaches `root` (the first point where an
/// event that starts at `root` shows).
fn first_grid_point(start: f64, step: f64, root: f64) -> f64 {
    (0..)
        .map(|k| start + k as f64 * step)
        .find(|&m| m >= root)
        .expect("a grid point")
}

/// `modes --json` at the defaults (v = 0): every field has its type and value. K and M
/// diagonals are the library's; diagonal_hz is recomputed here as √(Kⱼⱼ/Mⱼⱼ)/2π from the
/// printed diagonals; at v = 0 there is no C, so σ = 0 and the full frequency equals the
/// undamped one; f₁ is the converged paper-basis value. Guards against fields printed as null
/// or strings, a unit slip (rad/s for Hz), modes out of order, a wrong state in the analysis.
#[test]
fn modes_json_values_and_types() {
    let v = json(&["modes", "--json"]);
    assert_eq!(v["vehicle"].as_str(), Some(Vehicle::x51a().name.as_str()));
    for key in ["speed_m_s", "mach", "accel_m_s2"] {
        assert_eq!(num(&v[key], key), 0.0, "{key}");
    }
    assert_eq!(
        v["fuel_kg_m"],
        serde_json::json!([250.8]),
        "full fuel (x51a.toml)"
    );
    assert_eq!(v["thermal_weights"], serde_json::json!([]));
    assert_eq!(v["basis"], "paper");
    assert_eq!(v["divergent"], false);

    let frozen = Frozen::default_cli(6).at_mach(0.0);
    let k: Vec<f64> = v["k_diagonal"]
        .as_array()
        .expect("k_diagonal")
        .iter()
        .map(|x| num(x, "k_diagonal"))
        .collect();
    let m: Vec<f64> = v["m_diagonal"]
        .as_array()
        .expect("m_diagonal")
        .iter()
        .map(|x| num(x, "m_diagonal"))
        .collect();
    // Exact: the same code on the same inputs, and JSON keeps f64 exactly (float_roundtrip).
    assert_eq!(k, frozen.k_diagonal);
    assert_eq!(m, frozen.m_diagonal);

    let modes = v["modes"].as_array().expect("modes");
    assert_eq!(modes.len(), 6);
    let mut full: Vec<f64> = frozen
        .full
        .iter()
        .filter(|f| f.kind == ModeKind::Elastic)
        .map(|f| f.frequency_hz)
        .collect();
    full.sort_by(f64::total_cmp);
    for (i, mode) in modes.iter().enumerate() {
        let what = format!("mode {}", i + 1);
        assert_eq!(mode["mode"].as_u64(), Some(i as u64 + 1), "{what}");
        assert_eq!(mode["kind"], "elastic", "{what}");
        let diagonal = num(&mode["diagonal_hz"], &what);
        let expected = (k[i] / m[i]).sqrt() / std::f64::consts::TAU;
        // Rounding of one sqrt and one division.
        assert!(
            (diagonal - expected).abs() <= 1e-14 * expected,
            "{what}: {diagonal} vs √(K/M)/2π = {expected}"
        );
        let f = num(&mode["frequency_hz"], &what);
        assert_eq!(
            f, full[i],
            "{what}: the full model's frequency, lowest first"
        );
        let undamped = num(&mode["undamped_hz"], &what);
        // Two different eigen-solves (2n×2n state matrix, n×n M⁻¹K) of the same undamped system:
        // they agree to solver rounding, which for the 12×12 state matrix with eigenvalues from
        // 900 to 2e4 1/s is 1.5e-9 relative at mode 3 (measured); 1e-8 bounds it.
        assert!(
            (undamped - f).abs() <= 1e-8 * f,
            "{what}: {undamped} vs {f}"
        );
        let sigma = num(&mode["growth_rate_1_s"], &what);
        assert!(
            sigma.abs() <= 1e-9 * std::f64::consts::TAU * f,
            "{what}: σ = {sigma}"
        );
        let zeta = num(&mode["damping_ratio"], &what);
        assert!(zeta.abs() <= 1e-9, "{what}: ζ = {zeta}");
        let quality = num(&mode["match_quality"], &what);
        assert!((0.0..=1.0).contains(&quality), "{what}: MAC {quality}");
    }
    // docs/convergence.md, paper basis, n = 6: f₁ undamped 142.024 Hz, f₁ diagonal 146.052 Hz
    // (printed to 3 decimals: half a unit of the last digit).
    let f1 = num(&modes[0]["undamped_hz"], "f1");
    assert!((f1 - 142.024).abs() <= 5e-4, "f1 = {f1}");
    let d1 = num(&modes[0]["diagonal_hz"], "f1 diagonal");
    assert!((d1 - 146.052).abs() <= 5e-4, "f1 diagonal = {d1}");
}

/// The sweep's summary Machs against bisection of the frozen analysis, done here through the
/// library: each must be the first grid point at or after the root (the sweep reports grid
/// points). Over 0..7 with the paper's 6 modes, M⁻¹K never diverges, so `divergence_mach` must
/// be JSON null, and the library agrees at every grid point; with 2 modes it diverges (Ma 5.58)
/// and the coalescence moves out of range (null). The roots are also held to
/// docs/convergence.md. Guards against an event reported as null when it happens (or a number
/// when it does not), a wrong predicate or grid point, and the CLI analysing a different state.
#[test]
fn sweep_summary_matches_bisection_of_the_frozen_analysis() {
    let (start, step, count) = (0.0, 0.05, 141);
    let k11 = |f: &FrozenModes| f.k_diagonal[0] <= 0.0;
    let coalesced = FrozenModes::undamped_coalesced;
    for modes in [6usize, 2] {
        let v = json(&[
            "sweep",
            "--mach",
            "0:7:0.05",
            "--json",
            "--modes",
            &modes.to_string(),
        ]);
        let what = format!("{modes} modes");
        let summary = &v["summary"];
        assert_eq!(summary["points"].as_u64(), Some(count), "{what}");
        assert_eq!(
            num(&summary["speed_of_sound_m_s"], "speed_of_sound_m_s"),
            PAPER_SPEED_OF_SOUND_M_S
        );
        let frozen = Frozen::default_cli(modes);
        let grid: Vec<f64> = (0..count).map(|k| start + k as f64 * step).collect();
        let at_grid: Vec<FrozenModes> = grid.iter().map(|&m| frozen.at_mach(m)).collect();

        // Every row is the library's analysis at its grid point.
        let rows = v["rows"].as_array().expect("rows");
        assert_eq!(rows.len(), count as usize, "{what}");
        for ((row, &mach), f) in rows.iter().zip(&grid).zip(&at_grid) {
            assert_eq!(num(&row["mach"], "mach"), mach);
            assert_eq!(
                num(&row["speed_m_s"], "speed_m_s"),
                mach * PAPER_SPEED_OF_SOUND_M_S
            );
            let k: Vec<f64> = row["k_diagonal"]
                .as_array()
                .expect("k_diagonal")
                .iter()
                .map(|x| num(x, "k"))
                .collect();
            assert_eq!(k, f.k_diagonal, "{what}: Ma {mach}");
            assert_eq!(
                row["divergent"].as_bool(),
                Some(f.is_divergent()),
                "Ma {mach}"
            );
            assert_eq!(
                num(&row["max_growth_rate_1_s"], "σ"),
                f.max_growth_rate_1_s(),
                "Ma {mach}"
            );
            assert_eq!(row["modes"].as_array().map(Vec::len), Some(modes));
        }

        // K(1,1) = 0: one basis function's entry, the same for any n.
        let root = bisect(0.0, 7.0, |m| k11(&frozen.at_mach(m)));
        assert!(
            (root - 5.346).abs() <= 5e-4,
            "{what}: K(1,1) = 0 at Ma {root}"
        );
        assert_eq!(
            num(&summary["critical_mach_diagonal"], "critical_mach_diagonal"),
            first_grid_point(start, step, root),
            "{what}: root {root}"
        );
        // Growth: σ > 0 from the first v > 0 (docs/model.md §9), so the first point after Ma 0.
        let root = bisect(0.0, step, |m| frozen.at_mach(m).grows());
        assert_eq!(
            num(&summary["first_growth_mach"], "first_growth_mach"),
            first_grid_point(start, step, root),
            "{what}: root {root}"
        );
        assert_eq!(num(&summary["first_growth_mach"], "first growth"), step);

        match modes {
            6 => {
                assert!(
                    summary["divergence_mach"].is_null(),
                    "{what}: {}",
                    summary["divergence_mach"]
                );
                assert!(at_grid.iter().all(|f| !f.is_divergent()), "{what}");
                let root = bisect(6.0, 7.0, |m| coalesced(&frozen.at_mach(m)));
                assert!(
                    (root - 6.563).abs() <= 5e-4,
                    "{what}: coalescence at Ma {root}"
                );
                assert_eq!(
                    num(
                        &summary["undamped_coalescence_mach"],
                        "undamped_coalescence_mach"
                    ),
                    first_grid_point(start, step, root),
                    "{what}: root {root}"
                );
            }
            _ => {
                let root = bisect(5.0, 6.0, |m| frozen.at_mach(m).is_divergent());
                assert!(
                    (root - 5.579).abs() <= 5e-4,
                    "{what}: divergence at Ma {root}"
                );
                assert_eq!(
                    num(&summary["divergence_mach"], "divergence_mach"),
                    first_grid_point(start, step, root),
                    "{what}: root {root}"
                );
                assert!(
                    summary["undamped_coalescence_mach"].is_null(),
                    "{what}: {}",
                    summary["undamped_coalescence_mach"]
                );
                assert!(at_grid.iter().all(|f| !coalesced(f)), "{what}");
            }
        }
    }
}

/// A one-point sweep at Ma 0: nothing has happened yet, so every summary Mach is JSON null
/// (not 0, not absent). Guards against `Option` defaults leaking out as numbers.
#[test]
fn sweep_summary_is_null_where_nothing_happens() {
    let v = json(&["sweep", "--mach", "0:0:1", "--json"]);
    let summary = v["summary"].as_object().expect("summary object");
    for key in [
        "critical_mach_diagonal",
        "divergence_mach",
        "first_growth_mach",
        "undamped_coalescence_mach",
    ] {
        assert!(
            summary.get(key).is_some_and(Value::is_null),
            "{key}: {:?}",
            summary.get(key)
        );
    }
    assert_eq!(summary["points"].as_u64(), Some(1));
    assert_eq!(v["rows"].as_array().map(Vec::len), Some(1));
}

/// `sweep --csv` read by its header, cell by cell against `sweep --json` of the same range: the
/// same numbers (exact: both print f64 in shortest round-trip form) under the documented names,
/// over a range that holds K(1,1) > 0 and < 0. Guards against columns swapped, shifted or
/// renamed, a mode's columns out of order, a wrong diagonal entry in k11/k22.
#[test]
fn sweep_csv_columns_are_the_json_values() {
    let args = ["sweep", "--mach", "5:6:0.25", "--modes", "3"];
    let csv = Csv::parse(&stdout(&[&args[..], &["--csv"][..]].concat()));
    let v = json(&[&args[..], &["--json"][..]].concat());
    let mut expected: Vec<String> = [
        "mach",
        "speed_m_s",
        "k11",
        "k22",
        "max_growth_rate_1_s",
        "divergent",
    ]
    .map(String::from)
    .to_vec();
    for j in 1..=3 {
        expected.extend([
            format!("f{j}_diagonal_hz"),
            format!("f{j}_undamped_hz"),
            format!("f{j}_hz"),
            format!("sigma{j}_1_s"),
        ]);
    }
    assert_eq!(csv.columns, expected);
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(csv.rows.len(), 5);
    assert_eq!(rows.len(), 5);
    let mut signs = (false, false);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(csv.f64(i, "mach"), num(&row["mach"], "mach"));
        assert_eq!(csv.f64(i, "speed_m_s"), num(&row["speed_m_s"], "v"));
        assert_eq!(csv.f64(i, "k11"), num(&row["k_diagonal"][0], "K11"));
        assert_eq!(csv.f64(i, "k22"), num(&row["k_diagonal"][1], "K22"));
        assert_eq!(
            csv.f64(i, "max_growth_rate_1_s"),
            num(&row["max_growth_rate_1_s"], "σ")
        );
        assert_eq!(
            csv.text(i, "divergent"),
            row["divergent"].as_bool().expect("bool").to_string()
        );
        for j in 1..=3 {
            let mode = &row["modes"][j - 1];
            for (column, key) in [
                (format!("f{j}_diagonal_hz"), "diagonal_hz"),
                (format!("f{j}_undamped_hz"), "undamped_hz"),
                (format!("f{j}_hz"), "frequency_hz"),
                (format!("sigma{j}_1_s"), "growth_rate_1_s"),
            ] {
                assert_eq!(
                    csv.f64(i, &column),
                    num(&mode[key], key),
                    "row {i} {column}"
                );
            }
        }
        if csv.f64(i, "k11") > 0.0 {
            signs.0 = true;
        } else {
            signs.1 = true;
        }
    }
    assert_eq!(
        signs,
        (true, true),
        "the range crosses K(1,1) = 0 (Ma 5.346)"
    );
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

/// Guards against a value of the frozen state that reaches the analysis out of its range, or
/// is refused naming another option or range: each of `modes`' and `sweep`'s values (in
/// `sweep` one value beside a swept range) just past its range exits 2 naming the option and
/// the range, the ranges written here from the flight's own limits (speed ≤ 100 km/s,
/// |v̇| ≤ 1e5 m/s², fuel ≤ 1e6 kg/m, the speed of sound in [1, 1e4] m/s, US76's 0–86 km) and
/// Ma ≤ 100.
#[test]
fn every_frozen_state_value_past_its_range_is_refused_naming_option_and_range() {
    let boost = boost();
    let scenario = boost.to_str().expect("utf8 path");
    for (option, bad, range) in [
        ("--mach", "100.5", "[0, 100]"),
        ("--speed-m-s", "100001", "[0, 100000]"),
        ("--accel-m-s2", "-100001", "[-100000, 100000]"),
        ("--fuel-kg-m", "2e6", "[0, 1e6]"),
        ("--thermal-mach", "101", "[0, 100]"),
        ("--speed-of-sound-m-s", "0.5", "[1, 10000]"),
        ("--altitude-m", "-1", "[0, 86000]"),
    ] {
        let mut commands = vec![vec!["modes", "--scenario", scenario, option, bad]];
        if option != "--speed-m-s" {
            let range_of_another = match option {
                "--mach" => ["--accel-m-s2", "0:10:5"],
                _ => ["--mach", "0:1:0.5"],
            };
            let mut sweep = vec!["sweep", "--scenario", scenario, option, bad];
            sweep.extend(range_of_another);
            commands.push(sweep);
        }
        for args in commands {
            let out = hyperbeam(&args);
            assert_eq!(out.status.code(), Some(2), "{args:?}");
            assert_eq!(
                String::from_utf8_lossy(&out.stderr).trim_end(),
                format!("error: {option} = {bad}: must be a number in {range}"),
                "{args:?}"
            );
        }
    }
}

fn boost() -> std::path::PathBuf {
    common::root().join("scenarios/x51a-boost-ma6.toml")
}

/// T_ref + the mean of windward and leeward at the nose tip (x/l = 1, the hottest point) of a
/// station table: the last row of assets/thermal/ma*.csv, read here.
fn nose_temperature_k(table: &str) -> f64 {
    let text = std::fs::read_to_string(common::root().join("assets/thermal").join(table))
        .expect("thermal table");
    let last = text
        .lines()
        .rfind(|l| !l.starts_with('#') && !l.trim().is_empty())
        .expect("rows");
    let cells: Vec<f64> = last
        .split(',')
        .map(|c| c.trim().parse().expect("number"))
        .collect();
    assert_eq!(cells[0], 1.0, "{table}: last row at x/l = 1");
    0.5 * (cells[1] + cells[2])
}

/// `flight --csv` read by its header against `flight --json` of the same scenario (exact, both
/// shortest round-trip), against the trajectory library's states, and against closed forms of
/// the boost: v = 200 t, Mach = v/340, v̇ = 200, fuel ab = 250.8 − 8.4 t; no heating at Ma 0, and
/// at Ma 2 and Ma 4 (t = 3.4, 6.8 s) the hottest point is the station table's nose-tip value.
/// Guards against columns in the wrong place or under the wrong name, a missing last row
/// (t_end = 10.2 s), the wrong region's fuel, temperature columns mixed up or off by a station.
#[test]
fn flight_csv_and_json_are_the_flight_states() {
    let scenario = boost();
    let path = scenario.to_str().expect("path");
    let csv = Csv::parse(&stdout(&["flight", path, "--csv", "--every-s", "0.2"]));
    let v = json(&["flight", path, "--json", "--every-s", "0.2"]);
    assert_eq!(
        csv.columns,
        [
            "t_s",
            "speed_m_s",
            "mach",
            "accel_m_s2",
            "altitude_m",
            "fuel_ab_kg_m",
            "temperature_min_k",
            "temperature_mean_k",
            "temperature_max_k",
            "thrust_n",
            "dynamic_pressure_pa",
            "q_over_beta_pa"
        ]
    );
    assert_eq!(v["regions"], serde_json::json!(["ab"]));
    let rows = v["rows"].as_array().expect("rows");
    // t = 0, 0.2, …, 10.0 and the end 10.2 (0.2·51 rounds above 10.2, so the end is its own row).
    assert_eq!(csv.rows.len(), rows.len());
    assert!((51..=52).contains(&rows.len()), "{} rows", rows.len());

    let loaded = hyperbeam::scenario::Scenario::load(&scenario).expect("scenario");
    let mut states = loaded.flight.integrator();
    for (i, row) in rows.iter().enumerate() {
        let s = &row["state"];
        let t = csv.f64(i, "t_s");
        let lib = states.state_at(t).expect("state");
        for (column, key, value) in [
            ("t_s", "t_s", lib.t_s),
            ("speed_m_s", "speed_m_s", lib.speed_m_s),
            ("mach", "mach", lib.mach),
            ("accel_m_s2", "accel_m_s2", lib.accel_m_s2),
            ("altitude_m", "altitude_m", lib.altitude_m),
            ("fuel_ab_kg_m", "fuel_kg_m", lib.fuel_kg_m[0]),
        ] {
            let json_value = if key == "fuel_kg_m" {
                num(&s[key][0], key)
            } else {
                num(&s[key], key)
            };
            assert_eq!(csv.f64(i, column), json_value, "row {i} {column}");
            assert_eq!(json_value, value, "row {i} {column}: library");
        }
        for column in [
            "temperature_min_k",
            "temperature_mean_k",
            "temperature_max_k",
        ] {
            assert_eq!(csv.f64(i, column), num(&row[column], column), "row {i}");
        }
        // Closed forms. The trajectory integrates v̇ = const and a constant burn rate, which any
        // Runge–Kutta scheme does exactly: only rounding (≲ 1e-12 relative) remains.
        let v_m_s = csv.f64(i, "speed_m_s");
        assert!(
            (v_m_s - 200.0 * t).abs() <= 1e-12 * 2040.0,
            "row {i}: v {v_m_s}"
        );
        let mach = csv.f64(i, "mach");
        assert!((mach - v_m_s / 340.0).abs() <= 1e-15 * 6.0, "row {i}");
        assert_eq!(csv.f64(i, "accel_m_s2"), 200.0, "row {i}");
        let fuel = csv.f64(i, "fuel_ab_kg_m");
        assert!(
            (fuel - (250.8 - 8.4 * t)).abs() <= 1e-12 * 250.8,
            "row {i}: {fuel}"
        );
        // The load scalars: T = v̇·(structure + fuel × 3.5 m), the structure 600 kg/m³ × A of
        // docs/model.md §7 (806.12 kg: a 2 m × 0.180956 m², b 1.5 m × 0.165478, c 2.5 m × 0.15,
        // d 2 m × 0.1792); q = ½ρ₀v² with US76's ρ₀ = P₀M₀/(R*T₀); q/β from Mach √2 on.
        let structure = 600.0 * (2.0 * 0.180956 + 1.5 * 0.165478 + 2.5 * 0.15 + 2.0 * 0.1792);
        let thrust = csv.f64(i, "thrust_n");
        assert!(
            (thrust / (200.0 * (structure + 3.5 * fuel)) - 1.0).abs() < 1e-5,
            "row {i}: T {thrust}"
        );
        let q = csv.f64(i, "dynamic_pressure_pa");
        let rho0 = 101_325.0 * 28.9644 / (8314.32 * 288.15);
        assert!(
            (q - 0.5 * rho0 * v_m_s * v_m_s).abs() <= 1e-12 * q.max(1.0),
            "row {i}: q {q}"
        );
        let q_beta = csv.f64(i, "q_over_beta_pa");
        let expected = if mach >= 2f64.sqrt() {
            q / (mach * mach - 1.0).sqrt()
        } else {
            0.0
        };
        assert!(
            (q_beta - expected).abs() <= 1e-12 * q.max(1.0),
            "row {i}: q/β {q_beta}"
        );
        for (column, key) in [
            ("thrust_n", "thrust_n"),
            ("dynamic_pressure_pa", "dynamic_pressure_pa"),
            ("q_over_beta_pa", "q_over_beta_pa"),
        ] {
            assert_eq!(
                csv.f64(i, column),
                num(&row["loads"][key], key),
                "row {i} {column}"
            );
        }
        let (lo, mean, hi) = (
            csv.f64(i, "temperature_min_k"),
            csv.f64(i, "temperature_mean_k"),
            csv.f64(i, "temperature_max_k"),
        );
        // The mean of 101 samples carries the rounding of 101 additions (≲ 1e-12 K here).
        assert!(
            lo <= mean + 1e-9 && mean <= hi + 1e-9,
            "row {i}: {lo} {mean} {hi}"
        );
        if i == 0 {
            assert_eq!((lo, hi), (293.15, 293.15), "no heating at Ma 0");
            assert!((mean - 293.15).abs() <= 1e-9, "no heating at Ma 0: {mean}");
        }
        // At the stations: the station's own table, weight 1 (Mach is 2 or 4 to ~1e-15, so the
        // other weight is ~1e-15 and moves T by ~1e-12 K).
        for (station_mach, table) in [(2.0, "ma2.csv"), (4.0, "ma4.csv")] {
            if (mach - station_mach).abs() < 1e-12 {
                let expected = nose_temperature_k(table);
                assert!(
                    (hi - expected).abs() <= 1e-9,
                    "Ma {station_mach}: {hi} vs {expected}"
                );
            }
        }
    }
    let last = csv.rows.len() - 1;
    assert_eq!(csv.f64(last, "t_s"), 10.2);
    // The end time is 10.2 s exactly (the end-Mach search); v there is the integrated
    // 2039.9999999999995 m/s, so Mach is 6 to round-off (1e-15 relative; the same at HEAD).
    assert!(
        (csv.f64(last, "mach") - 6.0).abs() < 1e-14,
        "{}",
        csv.f64(last, "mach")
    );
    // Both stations were passed on the grid.
    for t in [3.4, 6.8] {
        assert!(
            (0..csv.rows.len()).any(|i| (csv.f64(i, "t_s") - t).abs() < 1e-12),
            "no row at t = {t}"
        );
    }
    // The flight's events, typed: the end at Ma 6 reached at 10.2 s.
    let events = v["events"].as_array().expect("events");
    let end = events
        .iter()
        .find(|e| e["kind"].get("end_mach_reached").is_some())
        .unwrap_or_else(|| panic!("no end event in {events:?}"));
    assert_eq!(
        num(&end["kind"]["end_mach_reached"]["mach"], "end mach"),
        6.0
    );
    assert!((num(&end["t_s"], "end t") - 10.2).abs() <= 1e-12);
}

fn run_out(dir: &Path, extra: &[&str]) -> std::process::Output {
    let scenario = boost();
    let mut args = vec![
        "run",
        scenario.to_str().expect("path"),
        "--out",
        dir.to_str().expect("dir"),
    ];
    args.extend_from_slice(extra);
    let out = hyperbeam(&args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn summary_json(dir: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).expect("summary.json"))
        .expect("JSON")
}

/// An `Instant` of summary.json ({time_s, mach, speed_m_s}) on the boost, where v = 200 t and
/// Mach = v/340 (rounding only); `within` bounds its time.
fn check_instant(v: &Value, what: &str, within: (f64, f64)) {
    let object = v
        .as_object()
        .unwrap_or_else(|| panic!("{what}: expected an object, got {v}"));
    assert_eq!(object.len(), 3, "{what}: {v}");
    let t = num(&v["time_s"], what);
    let speed = num(&v["speed_m_s"], what);
    let mach = num(&v["mach"], what);
    assert!(within.0 < t && t < within.1, "{what}: t = {t}");
    assert!(
        (speed - 200.0 * t).abs() <= 1e-12 * 2040.0,
        "{what}: v = {speed}"
    );
    assert!(
        (mach - speed / 340.0).abs() <= 1e-15 * 6.0,
        "{what}: Mach {mach}"
    );
}

/// Every field of summary.json against the library's own run of the same scenario (exact: same
/// code, same inputs, f64 kept exactly), plus checks that need no simulation: the documented
/// types, t_end = --until-s, Mach and speed of each instant on the boost's kinematics, and the
/// events that cannot happen in 0.6 s (K(1,1) ≤ 0 and divergence, at Ma 5.4 and 5.8) as JSON
/// null. Guards against a field written as null or a string where a number is due, a summary
/// from another run or config, and null checks that pass on a missing key.
#[test]
fn run_summary_values_and_types() {
    let dir = tempfile::tempdir().expect("tempdir");
    run_out(dir.path(), &["--until-s", "0.6"]);
    let v = summary_json(dir.path());
    let object = v.as_object().expect("summary object");

    let scenario = hyperbeam::scenario::Scenario::load(&boost()).expect("scenario");
    let (library, _) = common::run_collect(&scenario, Some(0.6), |_| {});
    let Value::Object(expected) = serde_json::to_value(&library).expect("summary") else {
        panic!("RunSummary serialises to an object");
    };
    let mut keys: Vec<String> = expected
        .keys()
        .cloned()
        .chain(["scenario".to_owned(), "files".to_owned()])
        .collect();
    keys.sort();
    keys.dedup();
    let mut written: Vec<String> = object.keys().cloned().collect();
    written.sort();
    assert_eq!(written, keys, "the key set");
    for (key, value) in &expected {
        if key != "wall_s" {
            assert_eq!(&v[key.as_str()], value, "{key}");
        }
    }

    assert_eq!(v["status"], "completed");
    assert!(v["error"].is_null(), "{}", v["error"]);
    assert_eq!(v["integrator"], "fast");
    assert_eq!(v["modes"].as_u64(), Some(6));
    assert_eq!(num(&v["t_planned_s"], "t_planned_s"), 0.6);
    assert_eq!(num(&v["t_end_s"], "t_end_s"), 0.6);
    let mach_end = num(&v["mach_end"], "mach_end");
    assert!(
        (mach_end - 200.0 * 0.6 / 340.0).abs() <= 1e-15,
        "{mach_end}"
    );
    assert_eq!(
        num(&v["onset_log_threshold"], "onset_log_threshold"),
        1000f64.ln()
    );
    // README: onset at 0.427 s, frozen-time prediction at 0.406 s; both before 0.6 s.
    check_instant(&v["onset"], "onset", (0.0, 0.6));
    check_instant(&v["frozen_prediction"], "frozen_prediction", (0.0, 0.6));
    let g = num(&v["final_log_growth"], "final_log_growth");
    assert!(g > 1000f64.ln(), "the onset threshold was crossed: g = {g}");
    for key in ["divergence", "stiffness_critical"] {
        assert!(
            object.get(key).is_some_and(Value::is_null),
            "{key}: {:?}",
            object.get(key)
        );
    }
    for key in [
        "frozen_log_growth",
        "max_finite_time_growth_rate_1_s",
        "wall_s",
    ] {
        let x = num(&v[key], key);
        assert!(x.is_finite() && x > 0.0, "{key}: {x}");
    }
    assert!(
        v["steps"].as_u64().is_some_and(|s| s >= 600),
        "1 kHz output: {}",
        v["steps"]
    );
    assert!(
        v["rejected_steps"].as_u64().is_some(),
        "{}",
        v["rejected_steps"]
    );
    // Tracking at 1 kHz over [0, 0.6] s, both ends included.
    assert_eq!(v["tracking_instants"].as_u64(), Some(601));
    assert_eq!(
        v["scenario"].as_str(),
        Some(boost().to_str().expect("path"))
    );
    let files: Vec<String> = ["flight.mcap", "flight.rrd"]
        .iter()
        .map(|f| dir.path().join(f).display().to_string())
        .collect();
    assert_eq!(v["files"], serde_json::json!(files));
    assert_eq!(
        names(dir.path()),
        ["flight.mcap", "flight.rrd", "summary.json"]
    );
}

/// The whole boost without recordings (`--no-mcap --no-rrd`): no file but summary.json,
/// `files` empty, and the events of the late boost are numbers where the short run has nulls:
/// K(1,1) ≤ 0 in the paper's window (Ma 5.2–5.6, §2.1), before divergence, both equal to the
/// library's run. Guards against the flags writing a file anyway, and against an instant that
/// stays null when it happens.
#[test]
fn run_without_recordings_reports_the_late_events() {
    let dir = tempfile::tempdir().expect("tempdir");
    run_out(dir.path(), &["--no-mcap", "--no-rrd"]);
    assert_eq!(names(dir.path()), ["summary.json"]);
    let v = summary_json(dir.path());
    assert_eq!(v["files"], serde_json::json!([]));
    assert_eq!(v["status"], "completed");
    assert_eq!(num(&v["t_end_s"], "t_end_s"), 10.2);
    check_instant(&v["stiffness_critical"], "stiffness_critical", (0.0, 10.2));
    check_instant(&v["divergence"], "divergence", (0.0, 10.2));
    let critical = num(&v["stiffness_critical"]["mach"], "critical Mach");
    assert!((5.2..=5.6).contains(&critical), "{critical}");
    assert!(
        num(&v["divergence"]["time_s"], "divergence") > num(&v["stiffness_critical"]["time_s"], "")
    );
    let scenario = hyperbeam::scenario::Scenario::load(&boost()).expect("scenario");
    let (library, _) = common::run_collect(&scenario, None, |_| {});
    let expected = serde_json::to_value(&library).expect("summary");
    for key in [
        "stiffness_critical",
        "divergence",
        "onset",
        "final_log_growth",
    ] {
        assert_eq!(v[key], expected[key], "{key}");
    }
}

/// `--no-mcap` writes the .rrd and no MCAP (nor a .partial); `--no-rrd` the reverse; `files`
/// lists exactly what was written, and the written file is finalised (the MCAP ends with its
/// magic, the .rrd passes `rerun rrd verify` when the venv is there). Guards against a flag
/// ignored, the wrong one honoured, or a leftover .partial.
#[test]
fn no_mcap_and_no_rrd_write_only_the_other_file() {
    for (flag, kept) in [("--no-mcap", "flight.rrd"), ("--no-rrd", "flight.mcap")] {
        let dir = tempfile::tempdir().expect("tempdir");
        run_out(dir.path(), &[flag, "--until-s", "0.2"]);
        assert_eq!(names(dir.path()), [kept, "summary.json"], "{flag}");
        let v = summary_json(dir.path());
        assert_eq!(
            v["files"],
            serde_json::json!([dir.path().join(kept).display().to_string()]),
            "{flag}"
        );
        assert_eq!(v["status"], "completed", "{flag}");
        let path = dir.path().join(kept);
        if kept == "flight.mcap" {
            let bytes = std::fs::read(&path).expect("mcap");
            assert!(
                bytes.ends_with(b"\x89MCAP0\r\n"),
                "{flag}: MCAP not finalised"
            );
        } else if let Some(venv) = common::venv() {
            common::rerun_rrd_verify(&venv, &path);
        }
    }
}

/// Bad scenario input: exit code 2, one message naming the file, the line:column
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

/// Bad vehicle files: the same contract, with the vehicle file named in the message.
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
/// Guards against a bad key said in two wordings depending on which crate finds it (the flight's
/// "expected a finite value", the vehicle's "must be"): a value out of range in `[flight]`
/// (trajectory), `[analysis]` and the vehicle file (structure), `[analysis.recording]` and
/// `model.aerodynamics` (scenario) is the one line `FILE: `KEY` = VALUE: expected WHAT`.
#[test]
fn a_bad_key_is_said_in_one_wording_whichever_crate_finds_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    let vehicle = std::fs::read_to_string(common::root().join("assets/vehicles/x51a.toml"))
        .expect("vehicle")
        .replace("length_m = 1.5", "length_m = -1.5");
    let vehicle_path = dir.path().join("short.toml");
    std::fs::write(&vehicle_path, vehicle).expect("write vehicle");
    let good = "[vehicle]\nfile = \"@ROOT@/assets/vehicles/x51a.toml\"\n[flight]\naccel_m_s2 = 200.0\nend = { mach = 6.0 }\n[analysis]\nmodes = 6\n";
    let cases = [
        (
            "flight",
            good.replace("accel_m_s2 = 200.0", "accel_m_s2 = 2e6"),
            "`flight.accel_m_s2` = 2e6: expected a finite value in [-100000, 100000] m/s²",
        ),
        (
            "analysis",
            good.replace("modes = 6", "modes = 61"),
            "`analysis.modes` = 61: expected an integer in 1..=60",
        ),
        (
            "recording",
            format!("{good}[analysis.recording]\nbeam_points = 1\n"),
            "`analysis.recording.beam_points` = 1: expected at least 2 (the points of a line)",
        ),
        (
            "aerodynamics",
            good.replace("accel_m_s2 = 200.0", "accel_m_s2 = 200.0\naltitude_m = 9e4")
                + "[model]\naerodynamics = \"piston_theory\"\n",
            "`model.aerodynamics` = \"piston_theory\": expected a flight whose altitude stays in [0, 86000] m",
        ),
        (
            "vehicle",
            good.replace(
                "@ROOT@/assets/vehicles/x51a.toml",
                &vehicle_path.display().to_string(),
            ),
            "`segment[1].length_m` = -1.5: expected a finite number > 0, from 1e-6 to 10000 m",
        ),
    ];
    for (name, body, said) in cases {
        let path = common::scenario_file(dir.path(), name, &body);
        let out_dir = dir.path().join(format!("out-{name}"));
        let out = hyperbeam(&[
            "run",
            path.to_str().expect("path"),
            "--out",
            out_dir.to_str().expect("path"),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        let line = err.trim_end();
        assert!(line.lines().count() == 1, "{name}: one line: {err}");
        // The vehicle file's error is named after the scenario's `vehicle.file` key, then the
        // vehicle file itself.
        let file = if name == "vehicle" {
            vehicle_path.display().to_string()
        } else {
            path.display().to_string()
        };
        assert!(
            line.contains(&format!("{file}: {said}")),
            "{name}: `{file}: {said}` not in {line}"
        );
    }
}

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

/// A port on 127.0.0.1 that nothing listens on: bound by the OS, then released.
fn closed_port() -> u16 {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    listener.local_addr().expect("addr").port()
}

/// Per chunk of `rerun rrd print` (one line each: `Chunk(…) with N rows (…) - /entity - data
/// columns: [Archetype:component, …]`), the rows of `entity` that carry `component`, summed.
fn rows_of(listing: &str, entity: &str, component: &str) -> u64 {
    listing
        .lines()
        .filter(|l| l.starts_with("Chunk("))
        .filter(|l| l.split(" - ").nth(1) == Some(entity) && l.contains(component))
        .map(|l| {
            l.split(" with ")
                .nth(1)
                .and_then(|rest| rest.split(" rows").next())
                .and_then(|n| n.trim().parse::<u64>().ok())
                .unwrap_or_else(|| panic!("no row count in `{l}`"))
        })
        .sum()
}

fn rrd_print(venv: &Path, scratch: &Path, path: &Path) -> String {
    let out = common::rerun_cli(venv, scratch)
        .args(["rrd", "print"])
        .arg(path)
        .output()
        .expect("rerun rrd print");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `run --connect URL` against a live Rerun 0.36.3 server from the venv (`rerun --port P --save
/// FILE`: it writes what it receives): the run completes, and the server received the whole
/// recording: the summary (logged last) and as many g(t) rows as the .rrd written beside it
/// (201 samples at 1 kHz over 0.2 s). Skipped without `HYPERBEAM_VENV` (failing under `CI`).
/// Guards against --connect sending nothing, dropping data, or breaking the file beside it.
#[test]
fn connect_streams_the_run_to_a_live_server() {
    let Some(venv) = common::venv() else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let received = dir.path().join("received.rrd");
    let port = closed_port();
    let mut server = common::rerun_cli(&venv, dir.path())
        .args(["--port", &port.to_string(), "--bind", "127.0.0.1", "--save"])
        .arg(&received)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("start rerun");
    common::wait_while_running(
        &mut server,
        "the Rerun server to listen",
        std::time::Duration::from_secs(60),
        || std::net::TcpStream::connect(("127.0.0.1", port)).is_ok(),
    );
    let out_dir = dir.path().join("out");
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let out = hyperbeam(&[
        "run",
        boost().to_str().expect("path"),
        "--out",
        out_dir.to_str().expect("dir"),
        "--until-s",
        "0.2",
        "--no-mcap",
        "--connect",
        &url,
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let summary = summary_json(&out_dir);
    // The server writes as it receives; the run has flushed to it before exiting.
    let mut listing = String::new();
    common::wait_while_running(
        &mut server,
        "the summary at the server",
        std::time::Duration::from_secs(60),
        || {
            listing = rrd_print(&venv, dir.path(), &received);
            listing.contains(" - /summary - ")
        },
    );
    server.kill().expect("stop the server");
    server.wait().expect("wait");
    assert!(out.status.success(), "{stderr}");
    assert_eq!(summary["status"], "completed");
    let file = rrd_print(&venv, dir.path(), &out_dir.join("flight.rrd"));
    let in_file = rows_of(&file, "/response/log_growth", "Scalars:scalars");
    assert_eq!(in_file, 201, "{file}");
    assert_eq!(
        rows_of(&listing, "/response/log_growth", "Scalars:scalars"),
        in_file,
        "{listing}"
    );
    common::rerun_rrd_verify(&venv, &out_dir.join("flight.rrd"));
}

/// `run --connect` to a port where nothing listens: a clean failure, not a hang or a panic:
/// exit code 74 (an output failure, README), summary.json saying "failed" with the viewer URL in
/// the reason. Guards against a lost live stream reported as success, a panic in the gRPC sink,
/// and a run that never returns (Rerun's gRPC client retries a refused connection forever and
/// flushes without a limit on drop: this hung until the recorder's ViewerSink gave up after
/// `CONNECT_GRACE`, 5 s). The wait is bounded at 120 s, so a hang fails this test instead of
/// stalling the suite.
#[test]
fn connect_to_a_closed_port_fails_cleanly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let url = format!("rerun+http://127.0.0.1:{}/proxy", closed_port());
    let mut child = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args(["run", boost().to_str().expect("path"), "--out"])
        .arg(dir.path())
        .args([
            "--until-s",
            "0.05",
            "--no-mcap",
            "--no-rrd",
            "--connect",
            &url,
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn hyperbeam");
    let mut exit = None;
    let bound = std::time::Duration::from_secs(120);
    let waited = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        common::wait_for("hyperbeam to give up on the closed port", bound, || {
            exit = child.try_wait().expect("try_wait");
            exit.is_some()
        })
    }));
    if waited.is_err() {
        child.kill().expect("kill the hung run");
        child.wait().expect("wait");
        panic!("`run --connect {url}` still running after {bound:?}: it hangs");
    }
    let out = child.wait_with_output().expect("output");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(exit.and_then(|e| e.code()), Some(74), "{stderr}");
    let summary = summary_json(dir.path());
    assert_eq!(summary["status"], "failed");
    assert_eq!(summary["error"]["kind"], "observer");
    let error = summary["error"]["message"].as_str().expect("error message");
    assert!(error.contains(&url), "{error}");
}

/// The OS error of a missing scenario is said once: it is both in the error's message and its
/// chained `source()`, and the CLI's line must not repeat it.
#[test]
fn a_missing_scenario_names_its_os_error_once() {
    let out = hyperbeam(&["run", "/nonexistent/scenario.toml", "--no-mcap", "--no-rrd"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(
        stderr.matches("No such file or directory").count(),
        1,
        "{stderr}"
    );
}

/// A scenario's `analysis.initial_state` that does not fit its basis is bad input (exit 2, the
/// file and the key named), found when the scenario loads, not a failure of the run at t = 0
/// (exit 1). The count includes the rigid-body functions of `model.basis`. Guards against the
/// check left to the run, and against a count without the rigid functions.
#[test]
fn an_initial_state_that_does_not_fit_the_basis_is_bad_input() {
    let dir = tempfile::tempdir().expect("tempdir");
    let base = "[vehicle]\nfile = \"@ROOT@/assets/vehicles/x51a.toml\"\n[flight]\naccel_m_s2 = 200.0\nend = { mach = 0.5 }\n[analysis]\nmodes = 2\n";
    let cases = [
        (
            "mode",
            format!("{base}initial_state = {{ mode = 3 }}\n"),
            Some(
                "`analysis.initial_state.mode` = 3: expected a basis function in 1..=2 (2 elastic modes after 0 rigid-body functions)",
            ),
        ),
        (
            "vector",
            format!("{base}initial_state = {{ z_q = [1.0, 0.0], q_dot = [0.0] }}\n"),
            Some(
                "`analysis.initial_state.q_dot` = 1 entries: expected 2 entries, one per basis function (2 elastic modes after 0 rigid-body functions)",
            ),
        ),
        (
            "rigid",
            format!(
                "{base}initial_state = {{ mode = 5 }}\n[model]\nbasis = \"with_rigid_modes\"\n"
            ),
            Some(
                "`analysis.initial_state.mode` = 5: expected a basis function in 1..=4 (2 elastic modes after 2 rigid-body functions)",
            ),
        ),
        (
            "rigid-fits",
            format!(
                "{base}initial_state = {{ mode = 4 }}\n[model]\nbasis = \"with_rigid_modes\"\n"
            ),
            None,
        ),
    ];
    for (name, body, said) in cases {
        let path = common::scenario_file(dir.path(), name, &body);
        let out_dir = dir.path().join(format!("out-{name}"));
        let out = hyperbeam(&[
            "run",
            path.to_str().expect("path"),
            "--no-mcap",
            "--no-rrd",
            "--out",
            out_dir.to_str().expect("path"),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        match said {
            Some(said) => {
                assert_eq!(out.status.code(), Some(2), "{name}: {err}");
                let expected = format!("{}: {said}", path.display());
                assert!(err.contains(&expected), "{name}: `{expected}` not in {err}");
            }
            None => assert!(out.status.success(), "{name}: {err}"),
        }
    }
}

/// An end Mach below the initial one names both, the initial Mach written compactly as every
/// number of a message is. Guards against the 17-digit Mach the message once carried.
#[test]
fn an_end_mach_below_the_start_says_the_start_compactly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let body = "[vehicle]\nfile = \"@ROOT@/assets/vehicles/x51a.toml\"\n[flight]\naccel_m_s2 = 200.0\ninitial_speed_m_s = 1000.0\nend = { mach = 2.0 }\n";
    let path = common::scenario_file(dir.path(), "below", body);
    let out_dir = dir.path().join("out");
    let out = hyperbeam(&[
        "run",
        path.to_str().expect("path"),
        "--no-mcap",
        "--no-rrd",
        "--out",
        out_dir.to_str().expect("path"),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    // 1000 / 340 = 2.941176470588235…, to 12 significant digits.
    assert!(
        err.contains("Mach is already 2.94117647059 at t = 0; expected an end Mach above it"),
        "{err}"
    );
}
