//! What a run reports: its status, its events as instants, its counters (`summary.json`).

use super::config::{AnalysisConfig, IntegratorKind};
use serde::Serialize;
use trajectory::FlightState;

/// A time with the flight's speed and Mach then.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FlightInstant {
    /// Time (s).
    pub time_s: f64,
    /// Mach.
    pub mach: f64,
    /// Speed (m/s).
    pub speed_m_s: f64,
}

/// How the run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// Reached the end of the flight.
    Completed,
    /// Stopped on request (signal).
    Interrupted,
    /// Stopped by a numerical failure or an observer error.
    Failed,
}

/// Why a run failed: `{"kind", "t_s", "message"}` in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunError {
    /// [`crate::StructureError::kind_name`]: a numerical kind (`eigen_solve`, `non_finite`, …),
    /// `model_state`, `flight` or `observer`.
    pub kind: &'static str,
    /// The simulation time of the failure (s).
    pub t_s: f64,
    /// The whole message, the kind and the time in it.
    pub message: String,
}

impl RunError {
    /// The summary's account of `e`; `t_end_s` when `e` names no time.
    pub fn of(e: &crate::StructureError, t_end_s: f64) -> Self {
        Self {
            kind: e.kind_name(),
            t_s: e.t_s().unwrap_or(t_end_s),
            message: e.to_string(),
        }
    }
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// The outcome of a run (`summary.json`).
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// How it ended.
    pub status: RunStatus,
    /// Why it failed, if it did.
    pub error: Option<RunError>,
    /// Integrator used.
    pub integrator: IntegratorKind,
    /// Elastic modes.
    pub modes: usize,
    /// Planned end (s).
    pub t_planned_s: f64,
    /// Time reached (s).
    pub t_end_s: f64,
    /// Mach at the time reached.
    pub mach_end: f64,
    /// g at the time reached.
    pub final_log_growth: f64,
    /// ln(onset_threshold).
    pub onset_log_threshold: f64,
    /// First t with g(t) ≥ ln(threshold).
    pub onset: Option<FlightInstant>,
    /// First t with ∫₀ᵗ maxⱼ σⱼ dt ≥ ln(threshold) (frozen-time prediction).
    pub frozen_prediction: Option<FlightInstant>,
    /// First tracking instant where M⁻¹K has a real eigenvalue ≤ 0.
    pub divergence: Option<FlightInstant>,
    /// First tracking instant where K(1,1) ≤ 0 (the paper's critical speed).
    pub stiffness_critical: Option<FlightInstant>,
    /// ∫ max σ dt at the end.
    pub frozen_log_growth: f64,
    /// Largest finite-time growth rate dg/dt seen (1/s).
    pub max_finite_time_growth_rate_1_s: f64,
    /// Integration steps taken.
    pub steps: u64,
    /// Steps redone with a smaller step (fast) or rejected (reference).
    pub rejected_steps: u64,
    /// Frozen-time analyses.
    pub tracking_instants: u64,
    /// Worst-case growth over all initial states (null when `analysis.worst_case` is off).
    pub worst_case: Option<WorstCaseSummary>,
    /// The hottest heated face of the aerothermal model over the output samples (absent
    /// without it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_wall_temperature: Option<PeakWallTemperature>,
    /// Wall-clock time of the run (s): the one field that differs between identical runs.
    pub wall_s: f64,
}

/// The worst case over unit initial states: G(t) = ln σ_max(P_e Φ(t, 0)), the elastic
/// coordinates' largest amplification (docs/model.md §5).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct WorstCaseSummary {
    /// G at the time reached.
    pub final_log_growth: f64,
    /// First t with G(t) ≥ ln(threshold).
    pub onset: Option<FlightInstant>,
    /// The unit z(0) = [Ω₀∘q, q̇] that grows most by `initial_state_time_s` (the leading right
    /// singular vector of Φ there; largest component positive).
    pub initial_state: Vec<f64>,
    /// The output sample it is optimal for: the first at or after the onset, or the end when
    /// there is no onset.
    pub initial_state_time_s: f64,
    /// ln σᵢ(Φ)/t at the end, largest first, as many as the normalised Φ resolves (1/s).
    pub growth_exponents_1_s: Vec<f64>,
    /// With the rigid-body functions: G_r = ln σ_max(P_r Φ) at the end, the most a unit z(0)
    /// has moved the rigid-body coordinates (left out of G; absent without them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rigid_body_final_log_growth: Option<f64>,
}

/// The hottest heated face seen: its temperature, where and when.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PeakWallTemperature {
    /// Surface temperature (K).
    pub temperature_k: f64,
    /// The station's position x from the aft end (m).
    pub x_m: f64,
    /// `windward` or `leeward`.
    pub side: &'static str,
    /// When, with the Mach and speed then.
    pub at: FlightInstant,
}

impl PeakWallTemperature {
    /// The hotter of `peak` and the hottest face of `f` (at time `f.t_s`).
    pub fn update(peak: &mut Option<Self>, f: &FlightState) {
        for station in &f.walls {
            for (side, wall) in trajectory::SIDES
                .iter()
                .zip([station.windward, station.leeward])
            {
                let t = wall.surface_temperature_k;
                if peak.as_ref().is_none_or(|p| t > p.temperature_k) {
                    *peak = Some(Self {
                        temperature_k: t,
                        x_m: station.x_m,
                        side,
                        at: FlightInstant::of(f.t_s, f),
                    });
                }
            }
        }
    }
}

impl FlightInstant {
    /// The instant `t_s` of the flight state `f` (which may be the state at another time, for
    /// tracking instants whose state was computed there).
    pub fn of(t_s: f64, f: &FlightState) -> Self {
        Self {
            time_s: t_s,
            mach: f.mach,
            speed_m_s: f.speed_m_s,
        }
    }
}

impl RunSummary {
    /// The summary of a run that has not started: status completed, nothing found yet.
    pub fn new(config: &AnalysisConfig, t_planned_s: f64) -> Self {
        Self {
            status: RunStatus::Completed,
            error: None,
            integrator: config.integrator,
            modes: config.modes,
            t_planned_s,
            t_end_s: 0.0,
            mach_end: 0.0,
            final_log_growth: 0.0,
            onset_log_threshold: config.onset_threshold.ln(),
            onset: None,
            frozen_prediction: None,
            divergence: None,
            stiffness_critical: None,
            frozen_log_growth: 0.0,
            max_finite_time_growth_rate_1_s: 0.0,
            steps: 0,
            rejected_steps: 0,
            tracking_instants: 0,
            worst_case: config.worst_case.then(WorstCaseSummary::default),
            peak_wall_temperature: None,
            wall_s: 0.0,
        }
    }
}
