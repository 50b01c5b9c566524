//! Errors of the structure crate.

use std::path::PathBuf;

/// Error an observer of the flight loop returns; the loop stops and reports it.
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// Everything that can go wrong building or running the structural model.
#[derive(Debug, thiserror::Error)]
pub enum StructureError {
    /// The file could not be read.
    #[error("{}: cannot read: {cause}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause (in the message, not chained, so it is said once).
        cause: std::io::Error,
    },
    /// TOML syntax error, unknown key or wrong type (the message carries line:column).
    #[error("{}: {message}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// What the parser said, with line and column.
        message: String,
    },
    /// A value outside its physical range.
    #[error("{}: `{key}` = {value}: {expected}", file.display())]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Key path, e.g. `segment[1].section.wall_m`.
        key: String,
        /// The offending value as written.
        value: String,
        /// The allowed range.
        expected: String,
    },
    /// A flight state the model cannot represent (e.g. a temperature that makes E ≤ 0).
    #[error("at t = {} s: {message}", trajectory::compact(*t_s))]
    State {
        /// Simulation time (s).
        t_s: f64,
        /// What is wrong.
        message: String,
    },
    /// An observer (a recorder, a progress display) failed; the run stops there.
    #[error("observer failed at t = {} s: {source}", trajectory::compact(*t_s))]
    Observer {
        /// Simulation time (s).
        t_s: f64,
        /// What the observer said.
        source: ObserverError,
    },
    /// The flight state at a time cannot be computed (the trajectory's error).
    #[error("at t = {} s: {cause}", trajectory::compact(*t_s))]
    Flight {
        /// Simulation time (s).
        t_s: f64,
        /// What the trajectory said (in the message, not chained, so it is said once).
        cause: trajectory::TrajectoryError,
    },
    /// Numerical failure in the frozen-time analysis or the time integration.
    #[error("numerical failure at t = {} s: {message}", trajectory::compact(*t_s))]
    Numerical {
        /// Simulation time (s).
        t_s: f64,
        /// What failed (which mode, which value).
        message: String,
    },
}

impl StructureError {
    pub(crate) fn invalid(
        file: &std::path::Path,
        key: impl Into<String>,
        value: impl std::fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            file: file.to_path_buf(),
            key: key.into(),
            value: {
                let text = value.to_string();
                text.parse::<f64>().map_or(text, trajectory::compact)
            },
            expected: expected.into(),
        }
    }
}
