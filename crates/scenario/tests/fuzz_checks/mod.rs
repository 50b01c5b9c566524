//! The per-input properties of the fuzz targets, in one copy.
//!
//! Included by the replay test `crates/scenario/tests/fuzz_seeds.rs` (`mod fuzz_checks;`) and
//! by the cargo-fuzz targets `fuzz/fuzz_targets/*.rs` (`#[path = …] mod fuzz_checks;`), so a
//! seed replayed by `cargo test` is checked exactly as the fuzzer checked it.
//!
//! The property of every loader: it returns `Ok` or an `Err` whose message names the file,
//! and never panics, hangs or allocates absurdly. When the input loads, one cheap step
//! deeper: a small structural model is built and M, C, K are assembled at t = 0 (and at a
//! later flight time), and every number must be finite. Each check panics on a violation
//! (that is what the fuzzer reports); it returns whether the input loaded (`true`: the deeper
//! checks ran) or was rejected with a clean `Err` (`false`).

use std::path::{Path, PathBuf};

use scenario::Scenario;
use structure::{
    BasisKind, LoadState, ModelSwitches, StructuralModel, SystemMatrices, TemperatureProfile,
    Vehicle, analyze,
};
use trajectory::{FlightState, ThermalStation};

/// Elastic modes of the models built from inputs that load (the scenario's own if fewer).
pub const MODES: usize = 4;

/// Latest flight time at which a loaded scenario's state is evaluated (s).
pub const LATER_T_S: f64 = 1.0;

/// The file name a fuzzed scenario is loaded as (in `<root>/scenarios/`, so the relative
/// paths of the real scenarios, `../assets/…`, resolve).
pub const SCENARIO_FILE: &str = "fuzz-input.toml";

/// The file name a fuzzed vehicle is loaded as (in `<root>/assets/vehicles/`).
pub const VEHICLE_FILE: &str = "fuzz-input-vehicle.toml";

/// The file name a fuzzed thermal table is loaded as (in `<root>/assets/thermal/`).
pub const CSV_FILE: &str = "fuzz-input.csv";

/// Where a fuzzed scenario is loaded from.
pub fn scenario_path(root: &Path) -> PathBuf {
    root.join("scenarios").join(SCENARIO_FILE)
}

fn assert_names_file(message: &str, file: &str) {
    assert!(
        message.contains(file),
        "the error does not name the file `{file}`: {message}"
    );
}

fn assert_finite_matrices(m: &SystemMatrices, what: &str) {
    for (name, matrix) in [("M", &m.mass), ("C", &m.damping), ("K", &m.stiffness)] {
        assert!(
            matrix.iter().all(|x| x.is_finite()),
            "{what}: non-finite entry in {name}: {matrix}"
        );
    }
}

fn assert_finite_state(f: &FlightState) {
    let scalars = [
        f.t_s,
        f.speed_m_s,
        f.accel_m_s2,
        f.mach,
        f.altitude_m,
        f.distance_m,
        f.speed_of_sound_m_s,
    ];
    assert!(
        scalars
            .iter()
            .chain(&f.fuel_kg_m)
            .chain(&f.thermal_weights)
            .all(|x| x.is_finite()),
        "non-finite flight state: {f:?}"
    );
}

/// M, C, K of `model` at `load` are finite, and the frozen-time analysis returns (Ok or Err).
fn assemble_and_analyze(model: &StructuralModel, load: &LoadState, what: &str) {
    let matrices = model.assemble(load);
    assert_finite_matrices(&matrices, what);
    // Ok, or a clean numerical error (e.g. a mass matrix that is not positive definite).
    let _ = analyze(&matrices, model.basis().rigid_count(), 0.0);
}

/// A scenario (`[vehicle]`, `[flight]`, `[model]`, `[analysis]`) loaded as
/// `<root>/scenarios/fuzz-input.toml`.
pub fn check_scenario(root: &Path, text: &str) -> bool {
    let path = scenario_path(root);
    let scenario = match Scenario::from_text(text.to_owned(), &path) {
        Ok(scenario) => scenario,
        Err(e) => {
            assert_names_file(&format!("{e:#}"), SCENARIO_FILE);
            return false;
        }
    };
    let modes = scenario.file.analysis.time_loop.modes.min(MODES);
    let model = scenario.model(Some(modes));
    let mut integrator = scenario.flight.integrator();
    let t_end = scenario.flight.t_end_s();
    assert!(
        t_end.is_finite() && t_end >= 0.0,
        "flight end t = {t_end} s"
    );
    for t in [0.0, t_end.min(LATER_T_S)] {
        let state = integrator
            .state_at(t)
            .unwrap_or_else(|e| panic!("flight state at t = {t} s of a loaded scenario: {e}"));
        assert_finite_state(&state);
        let load = LoadState::from_flight(&state);
        let ratio = model.min_modulus_ratio(&load.thermal_weights);
        assert!(!ratio.is_nan(), "E/E0 is NaN at t = {t} s");
        if model.check_thermal(t, &load.thermal_weights).is_err() {
            // The time loop stops here with a clear error; nothing to assemble.
            continue;
        }
        assemble_and_analyze(&model, &load, &format!("scenario at t = {t} s"));
    }
    for profile in scenario.temperature_profiles() {
        for x in [0.0, 0.5, 1.0] {
            assert!(profile.delta_t_k(x).is_finite(), "ΔT({x}) of {profile:?}");
        }
    }
    true
}

/// A vehicle file loaded as `<root>/assets/vehicles/fuzz-input-vehicle.toml`.
pub fn check_vehicle(root: &Path, text: &str) -> bool {
    let path = root.join("assets/vehicles").join(VEHICLE_FILE);
    let vehicle = match Vehicle::from_toml_str(text, &path) {
        Ok(vehicle) => vehicle,
        Err(e) => {
            assert_names_file(&e.to_string(), VEHICLE_FILE);
            return false;
        }
    };
    let l = vehicle.length_m();
    assert!(l.is_finite() && l > 0.0, "vehicle length {l} m");
    for k in 0..=8 {
        let x = l * f64::from(k) / 8.0;
        let segment = &vehicle.segments[vehicle.segment_index_at(x)];
        let section = segment.section_at(x);
        assert!(
            section.area_m2.is_finite()
                && section.area_m2 > 0.0
                && section.second_moment_m4.is_finite()
                && section.second_moment_m4 > 0.0
                && section.area_slope_m.is_finite()
                && segment.structural_kg_m(x).is_finite(),
            "section at x = {x} m: {section:?}"
        );
    }
    let fuel = vehicle.initial_fuel_kg_m();
    for basis in [BasisKind::Paper, BasisKind::WithRigidModes] {
        let switches = ModelSwitches {
            basis,
            ..ModelSwitches::default()
        };
        let model = StructuralModel::new(&vehicle, switches, MODES, Vec::new());
        for (speed_m_s, accel_m_s2) in [(0.0, 0.0), (2000.0, 200.0)] {
            let load = LoadState {
                speed_m_s,
                accel_m_s2,
                fuel_kg_m: fuel.clone(),
                thermal_weights: Vec::new(),
                ..Default::default()
            };
            assemble_and_analyze(
                &model,
                &load,
                &format!("vehicle, {basis:?} basis, v = {speed_m_s} m/s"),
            );
        }
    }
    true
}

/// A thermal table (`x_over_l,t_windward_k,t_leeward_k`) loaded as
/// `<root>/assets/thermal/fuzz-input.csv` for a Mach 2 station.
pub fn check_thermal_csv(root: &Path, text: &str) -> bool {
    let path = root.join("assets/thermal").join(CSV_FILE);
    let station = match ThermalStation::from_csv_text(2.0, &path, text) {
        Ok(station) => station,
        Err(e) => {
            assert_names_file(&e.to_string(), CSV_FILE);
            return false;
        }
    };
    let rows = station.x_over_l.len();
    assert!(rows >= 2 && station.windward_k.len() == rows && station.leeward_k.len() == rows);
    for x in [-1.0, 0.0, 0.125, 0.5, 0.999, 1.0, 2.0]
        .into_iter()
        .chain(station.x_over_l.iter().copied())
    {
        let dt = station.delta_t_k(x);
        assert!(dt.is_finite(), "ΔT({x}) = {dt}");
    }
    let profile = TemperatureProfile::Shape(trajectory::ThermalShape::from_station(&station));
    let vehicle = Vehicle::x51a();
    let model = StructuralModel::new(&vehicle, ModelSwitches::default(), MODES, vec![profile]);
    let weights = [1.0];
    let ratio = model.min_modulus_ratio(&weights);
    assert!(!ratio.is_nan(), "E/E0 is NaN");
    if model.check_thermal(0.0, &weights).is_ok() {
        let load = LoadState {
            speed_m_s: 680.0,
            accel_m_s2: 0.0,
            fuel_kg_m: vehicle.initial_fuel_kg_m(),
            thermal_weights: weights.to_vec(),
            ..Default::default()
        };
        assemble_and_analyze(&model, &load, "x51a heated by the table");
    }
    true
}
