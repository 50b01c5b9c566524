//! The scenario crate's error: what is wrong with a scenario file, naming the file.

use std::path::PathBuf;
use structure::StructureError;
use trajectory::{InputError, TrajectoryError};

/// A scenario that cannot be read, parsed or validated (every such message starts with the
/// file), or a frozen state out of its ranges (named by the option or keyword).
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{}: cannot read scenario: {cause}", file.display())]
    Read {
        /// The scenario file.
        file: PathBuf,
        /// The cause, in the message and as `source()` (the CLI says it once).
        #[source]
        cause: std::io::Error,
    },
    /// The path is a directory or a device, not a file.
    #[error(
        "{}: cannot read scenario: not a regular file; expected a scenario TOML file",
        file.display()
    )]
    NotAFile {
        /// The path.
        file: PathBuf,
    },
    /// The scenario does not parse (TOML syntax, unknown key, wrong type; the message carries
    /// line and column), or an `[analysis.recording]` option or `model.aerodynamics` is out of
    /// its range.
    #[error(transparent)]
    Input(#[from] InputError),
    /// `[vehicle]` names neither a file nor an inline vehicle, or both.
    #[error(
        "{}: `vehicle`: expected exactly one of `file = \"...\"` or a `[vehicle.inline]` table",
        file.display()
    )]
    VehicleChoice {
        /// The scenario file.
        file: PathBuf,
    },
    /// The vehicle file the scenario names is bad.
    #[error("{}: `vehicle.file` = {vehicle:?}: {cause}", file.display())]
    VehicleFile {
        /// The scenario file.
        file: PathBuf,
        /// The vehicle file as written.
        vehicle: String,
        /// What is wrong with it (it names the vehicle file).
        cause: Box<StructureError>,
    },
    /// A bad value of the structure's sections (`[vehicle.inline]`, `[analysis]`).
    #[error(transparent)]
    Structure(#[from] StructureError),
    /// A bad `[flight]` section or thermal table.
    #[error(transparent)]
    Flight(#[from] TrajectoryError),
    /// A frozen state (`hyperbeam modes` and `sweep`, Python's `modes()` and `matrices()`) with a
    /// value out of its range, or a thermal Mach its scenario cannot give weights at; the message
    /// spells the keys as `spelling` says.
    #[error("{}", problem.message(*spelling))]
    FrozenState {
        /// What is wrong.
        problem: crate::FrozenProblem,
        /// How the message spells the keys: the command line's options or Python's keywords.
        spelling: crate::Spelling,
    },
}
