//! The `[analysis]` settings of the time loop: integrator, rates, onset threshold, initial state.

use crate::error::StructureError;
use serde::{Deserialize, Serialize};
use trajectory::InputError;

/// Which time integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// The interaction picture in the frozen eigenframe, Magnus where the frame is
    /// ill-conditioned: steps set by how fast A_z changes, not by the highest frequency.
    #[default]
    Fast,
    /// Fourth-order Magnus with Padé exponentials alone (the fast integrator's fallback): its
    /// step shrinks with the highest modal frequency.
    Magnus,
    /// Dop853 at tight tolerances.
    Reference,
}

/// The initial state z(0) (normalised coordinates).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", untagged)]
pub enum InitialState {
    /// z(0) = [1, …, 1, 0, …, 0]/√n.
    #[default]
    #[serde(skip)]
    Uniform,
    /// Only mode `mode` (1-based basis function) displaced.
    Mode {
        /// Basis function number (1 = first function of the basis).
        mode: usize,
    },
    /// Explicit z_q (= Ω₀∘q) and q̇ (normalised afterwards).
    Vector {
        /// Ω₀∘q(0).
        z_q: Vec<f64>,
        /// q̇(0) (1/s).
        q_dot: Vec<f64>,
    },
}

/// The `[analysis]` settings of the time loop: every key of the table but `recording`, the
/// recorders' sampling options, which this crate does not know (the scenario crate reads both
/// from the one table, `scenario::Analysis`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AnalysisConfig {
    /// Elastic modes in the basis (1 to 60).
    pub modes: usize,
    /// Integrator.
    pub integrator: IntegratorKind,
    /// Frozen-time tracking rate (Hz).
    pub tracking_rate_hz: f64,
    /// Output sample rate of the response (Hz); also the longest step of the fast integrator.
    pub response_rate_hz: f64,
    /// Instability onset when the amplitude grows by this factor (> 1).
    pub onset_threshold: f64,
    /// Initial state: omitted = uniform, `{ mode = k }`, or `{ z_q = [...], q_dot = [...] }`.
    #[serde(skip_serializing_if = "is_uniform")]
    pub initial_state: InitialState,
    /// Physical scale of z(0) (recordings show e^g times it); does not change g.
    pub initial_amplitude: f64,
    /// Local error tolerance of the fast integrator (on the unit-norm state).
    pub fast_tolerance: f64,
    /// Relative tolerance of the reference integrator.
    pub reference_rtol: f64,
    /// Absolute tolerance of the reference integrator.
    pub reference_atol: f64,
    /// Window of the finite-time growth rate, in periods of mode 1 at t = 0.
    pub growth_window_periods: f64,
    /// Propagate the transition matrix Φ(t, 0) and report the worst-case growth G(t)
    /// (docs/model.md §5; about doubles the cost of a step).
    pub worst_case: bool,
}

/// What is wrong with an initial state for `n` basis functions: its key, its value and what
/// it should be.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InitialStateProblem {
    /// The key path (`analysis.initial_state.mode`).
    pub key: &'static str,
    /// The value found.
    pub value: String,
    /// What it should be, said after "expected".
    pub expected: String,
}

impl std::fmt::Display for InitialStateProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "`{}` = {}: expected {}",
            self.key, self.value, self.expected
        )
    }
}

impl InitialState {
    /// Why this state does not fit `n` basis functions (rigid first, then elastic), if it
    /// does not.
    pub fn problem(&self, n: usize) -> Option<InitialStateProblem> {
        match self {
            Self::Uniform => None,
            Self::Mode { mode } if !(1..=n).contains(mode) => Some(InitialStateProblem {
                key: "analysis.initial_state.mode",
                value: mode.to_string(),
                expected: format!("a basis function in 1..={n}"),
            }),
            Self::Mode { .. } => None,
            Self::Vector { z_q, q_dot } => [
                ("analysis.initial_state.z_q", z_q),
                ("analysis.initial_state.q_dot", q_dot),
            ]
            .into_iter()
            .find(|(_, values)| values.len() != n)
            .map(|(key, values)| InitialStateProblem {
                key,
                value: format!("{} entries", values.len()),
                expected: format!("{n} entries, one per basis function"),
            }),
        }
    }
}

fn is_uniform(s: &InitialState) -> bool {
    *s == InitialState::Uniform
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        Self {
            modes: 6,
            integrator: IntegratorKind::Fast,
            tracking_rate_hz: 1000.0,
            response_rate_hz: 1000.0,
            onset_threshold: 1e3,
            initial_state: InitialState::Uniform,
            initial_amplitude: 1.0,
            fast_tolerance: 1e-5,
            reference_rtol: 1e-10,
            reference_atol: 1e-12,
            growth_window_periods: 3.0,
            worst_case: true,
        }
    }
}

/// Largest number of elastic modes.
pub const MAX_MODES: usize = 60;

impl AnalysisConfig {
    /// Range checks; `file` names the scenario in messages.
    pub fn validate(&self, file: &std::path::Path) -> Result<(), StructureError> {
        let bad = |key: &str, value: String, expected: &str| {
            Err(InputError::invalid(file, format!("analysis.{key}"), value, expected).into())
        };
        if !(1..=MAX_MODES).contains(&self.modes) {
            return bad("modes", self.modes.to_string(), "an integer in 1..=60");
        }
        for (key, value) in [
            ("tracking_rate_hz", self.tracking_rate_hz),
            ("response_rate_hz", self.response_rate_hz),
        ] {
            if !(value.is_finite() && (1.0..=1e6).contains(&value)) {
                return bad(key, value.to_string(), "a finite rate in [1, 1e6] Hz");
            }
        }
        if !(self.onset_threshold.is_finite() && self.onset_threshold > 1.0) {
            return bad(
                "onset_threshold",
                self.onset_threshold.to_string(),
                "a finite number > 1",
            );
        }
        if !(self.initial_amplitude.is_finite() && self.initial_amplitude > 0.0) {
            return bad(
                "initial_amplitude",
                self.initial_amplitude.to_string(),
                "a finite number > 0",
            );
        }
        for (key, value) in [
            ("fast_tolerance", self.fast_tolerance),
            ("reference_rtol", self.reference_rtol),
            ("reference_atol", self.reference_atol),
        ] {
            if !(value.is_finite() && value > 0.0 && value < 1.0) {
                return bad(key, value.to_string(), "a number in (0, 1)");
            }
        }
        if !(self.growth_window_periods.is_finite() && self.growth_window_periods > 0.0) {
            return bad(
                "growth_window_periods",
                self.growth_window_periods.to_string(),
                "a finite number > 0",
            );
        }
        Ok(())
    }
}
