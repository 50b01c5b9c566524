//! Errors of the structure crate.

use std::path::PathBuf;
use trajectory::InputError;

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
        /// The cause, in the message and as `source()` (the CLI says it once).
        #[source]
        cause: std::io::Error,
    },
    /// The vehicle file does not parse (TOML syntax, unknown key, wrong type), or a value of it
    /// or of `[analysis]` is outside its range.
    #[error(transparent)]
    Input(#[from] InputError),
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
        /// What the trajectory said, in the message and as `source()` (the CLI says it once).
        #[source]
        cause: trajectory::TrajectoryError,
    },
    /// Numerical failure in the frozen-time analysis or the time integration.
    #[error("numerical failure at t = {} s ({kind}): {message}", trajectory::compact(*t_s))]
    Numerical {
        /// Simulation time (s).
        t_s: f64,
        /// Which check failed.
        kind: NumericalKind,
        /// What failed (which mode, which value).
        message: String,
    },
}

/// Which numerical check failed: the `kind` of a summary's `error`, a study row's
/// `error_kind` and Python's `NumericalError.kind` (their names, `snake_case`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NumericalKind {
    /// A non-finite entry of M, C, K, of an eigenproblem's matrix or of an error estimate.
    NonFinite,
    /// M is not positive definite (the Cholesky factorisation failed).
    MassNotPositiveDefinite,
    /// The frozen-time eigen-solve failed or gave no real-matrix eigenbasis.
    EigenSolve,
    /// The integrator's step fell below what it can take (or took too many in an interval).
    StepSizeUnderflow,
    /// The norm of the state z or of the transition matrix Φ became non-finite or zero.
    StateNorm,
    /// Another failure inside an integrator (a singular Padé denominator, Dop853's stiffness
    /// detection, no state produced).
    Integrator,
    /// The frozen-time tracking ended before the run did.
    TrackingStopped,
}

impl NumericalKind {
    /// The name in the summary, the study table and Python.
    pub const fn name(self) -> &'static str {
        match self {
            Self::NonFinite => "non_finite",
            Self::MassNotPositiveDefinite => "mass_not_positive_definite",
            Self::EigenSolve => "eigen_solve",
            Self::StepSizeUnderflow => "step_size_underflow",
            Self::StateNorm => "state_norm",
            Self::Integrator => "integrator",
            Self::TrackingStopped => "tracking_stopped",
        }
    }

    /// Every kind, for documentation and tests.
    pub const ALL: [Self; 7] = [
        Self::NonFinite,
        Self::MassNotPositiveDefinite,
        Self::EigenSolve,
        Self::StepSizeUnderflow,
        Self::StateNorm,
        Self::Integrator,
        Self::TrackingStopped,
    ];
}

impl std::fmt::Display for NumericalKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl StructureError {
    /// The kind of failure, as a summary's `error.kind` names it: a [`NumericalKind`]'s name,
    /// `model_state` (a state the model cannot represent), `flight` (the trajectory failed),
    /// `observer` (a recorder failed) or `input` (a file or value).
    pub fn kind_name(&self) -> &'static str {
        match self {
            Self::Numerical { kind, .. } => kind.name(),
            Self::State { .. } => "model_state",
            Self::Flight { .. } => "flight",
            Self::Observer { .. } => "observer",
            Self::Io { .. } | Self::Input(_) => "input",
        }
    }

    /// The simulation time the failure names, if it names one.
    pub fn t_s(&self) -> Option<f64> {
        match self {
            Self::Numerical { t_s, .. }
            | Self::State { t_s, .. }
            | Self::Flight { t_s, .. }
            | Self::Observer { t_s, .. } => Some(*t_s),
            Self::Io { .. } | Self::Input(_) => None,
        }
    }

    /// A numerical failure of `kind` at `t_s`.
    pub(crate) fn numerical(t_s: f64, kind: NumericalKind, message: impl Into<String>) -> Self {
        Self::Numerical {
            t_s,
            kind,
            message: message.into(),
        }
    }
}
