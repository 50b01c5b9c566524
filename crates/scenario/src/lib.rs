//! Scenario files (`scenarios/*.toml`): `[vehicle]`, `[flight]`, `[model]`, `[analysis]`.
//!
//! Relative paths inside a scenario (vehicle file, thermal tables) are resolved against the
//! scenario file's own directory, so a scenario runs from any working directory.

mod analysis;
mod error;
mod frozen_state;
pub mod keys;
mod recording;

pub use analysis::Analysis;
pub use error::ScenarioError;
pub use frozen_state::{
    FrozenKey, FrozenProblem, FrozenState, FrozenStateInput, MAX_FROZEN_MACH, Spelling,
};
pub use recording::{InvalidRecordingOption, RecordingOptions};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use structure::vehicle::VehicleConfig;
use structure::{ModelConfig, StructuralModel, TemperatureProfile, Vehicle};
use trajectory::{Flight, FlightConfig, InputError};

/// `[vehicle]`: a file, or the vehicle written inline.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSection {
    /// Path of a vehicle file, relative to the scenario.
    pub file: Option<PathBuf>,
    /// The vehicle itself (`[vehicle.inline]`).
    pub inline: Option<VehicleConfig>,
}

/// A scenario file as written.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// One line saying what the scenario is.
    #[serde(default)]
    pub description: String,
    /// The vehicle.
    pub vehicle: VehicleSection,
    /// The flight.
    pub flight: FlightConfig,
    /// Model switches.
    #[serde(default)]
    pub model: ModelConfig,
    /// The time loop's settings and, in `[analysis.recording]`, the recorders'.
    #[serde(default)]
    pub analysis: Analysis,
}

/// A loaded, validated scenario.
pub struct Scenario {
    /// File it came from.
    pub path: PathBuf,
    /// File stem.
    pub name: String,
    /// The text, recorded into outputs.
    pub text: String,
    /// Parsed contents.
    pub file: ScenarioFile,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The flight.
    pub flight: Flight,
}

impl Scenario {
    /// Read, parse and validate a scenario.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let cannot_read = |cause| ScenarioError::Read {
            file: path.to_path_buf(),
            cause,
        };
        // Regular files only: a device (/dev/zero) would be read until memory runs out.
        if !std::fs::metadata(path).map_err(cannot_read)?.is_file() {
            return Err(ScenarioError::NotAFile {
                file: path.to_path_buf(),
            });
        }
        let text = std::fs::read_to_string(path).map_err(cannot_read)?;
        Self::from_text(text, path)
    }

    /// Parse and validate scenario `text` as if read from `path` (relative paths inside it are
    /// resolved against `path`'s directory).
    pub fn from_text(text: String, path: &Path) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(&text).map_err(|e| InputError::parse(path, e))?;
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let vehicle = match (&file.vehicle.file, &file.vehicle.inline) {
            (Some(f), None) => {
                Vehicle::from_file(&base.join(f)).map_err(|cause| ScenarioError::VehicleFile {
                    file: path.to_path_buf(),
                    vehicle: f.display().to_string(),
                    cause: Box::new(cause),
                })?
            }
            (None, Some(inline)) => Vehicle::from_config(inline, path)?,
            _ => {
                return Err(ScenarioError::VehicleChoice {
                    file: path.to_path_buf(),
                });
            }
        };
        file.analysis.validate(path)?;
        check_initial_state(&file, path)?;
        let flight = Flight::new(&file.flight, &vehicle.outline(), &base, path)?;
        check_aerodynamics(&file, &flight, path)?;
        let name = path
            .file_stem()
            .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
        Ok(Self {
            path: path.to_path_buf(),
            name,
            text,
            file,
            vehicle,
            flight,
        })
    }

    /// The shapes of the flight's temperature field (the mean of both sides), in the
    /// structure's form.
    pub fn temperature_profiles(&self) -> Vec<TemperatureProfile> {
        temperature_profiles(&self.flight)
    }

    /// The structural model with `modes` elastic modes (the scenario's own when None).
    pub fn model(&self, modes: Option<usize>) -> StructuralModel {
        StructuralModel::new(
            &self.vehicle,
            self.file.model.switches(),
            modes.unwrap_or(self.file.analysis.time_loop.modes),
            self.temperature_profiles(),
        )
    }
}

/// Piston theory takes the free stream's density from US76: the flight's altitude must stay in
/// its range.
fn check_aerodynamics(
    file: &ScenarioFile,
    flight: &Flight,
    path: &Path,
) -> Result<(), ScenarioError> {
    use trajectory::us76::{MAX_ALTITUDE_M, MIN_ALTITUDE_M};
    if file.model.aerodynamics != structure::model::Aerodynamics::PistonTheory {
        return Ok(());
    }
    let (lo, hi) = flight.altitude_range_m();
    if lo >= MIN_ALTITUDE_M && hi <= MAX_ALTITUDE_M {
        return Ok(());
    }
    Err(InputError::invalid(
        path,
        "model.aerodynamics",
        "\"piston_theory\"",
        format!(
            "a flight whose altitude stays in [{MIN_ALTITUDE_M}, {MAX_ALTITUDE_M}] m, the US76 range piston theory takes its density from (this flight spans [{lo}, {hi}] m)"
        ),
    )
    .into())
}

/// The shapes of a flight's temperature field, in the structure's form.
pub fn temperature_profiles(flight: &Flight) -> Vec<TemperatureProfile> {
    flight
        .thermal_shapes()
        .into_iter()
        .map(TemperatureProfile::Shape)
        .collect()
}

/// `analysis.initial_state` fits the scenario's basis: the `analysis.modes` elastic modes after
/// the rigid-body functions of `model.basis`. A run with other modes checks it again at t = 0.
fn check_initial_state(file: &ScenarioFile, path: &Path) -> Result<(), ScenarioError> {
    let analysis = &file.analysis.time_loop;
    let rigid = file.model.switches().basis.rigid_count();
    match analysis.initial_state.problem(analysis.modes + rigid) {
        None => Ok(()),
        Some(problem) => Err(InputError::invalid(
            path,
            problem.key,
            problem.value,
            format!(
                "{} ({} elastic modes after {rigid} rigid-body functions)",
                problem.expected, analysis.modes
            ),
        )
        .into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scenario_path_that_is_not_a_regular_file_is_rejected() {
        // Reading /dev/zero would never end (the fuzz targets found the same for the vehicle
        // file and the thermal tables a scenario names).
        for path in ["/dev/zero", "."] {
            let err = Scenario::load(Path::new(path))
                .err()
                .expect(path)
                .to_string();
            assert!(
                err.starts_with(&format!("{path}: cannot read scenario: not a regular file")),
                "{err}"
            );
        }
    }

    /// Defect guarded: an I/O cause kept only as text, which `source()` cannot find (a caller
    /// could not tell "not found" from "permission denied" but by parsing the message).
    #[test]
    fn a_missing_scenario_chains_its_io_error() {
        let err = Scenario::load(Path::new("/nonexistent/scenario.toml"))
            .err()
            .expect("no such file");
        let cause = std::error::Error::source(&err)
            .and_then(|c| c.downcast_ref::<std::io::Error>())
            .expect("the io::Error as source()");
        assert_eq!(cause.kind(), std::io::ErrorKind::NotFound);
    }
}
