//! What the flight loop tells the outside world: the observer trait and its records.
//!
//! The loop calls an observer at each output sample, at each tracking instant and at each event;
//! recorders (MCAP, Rerun) and summaries implement it. Records borrow from the loop: an
//! observer that keeps data must copy it (and should keep no history: memory stays flat).

use super::summary::RunSummary;
use crate::basis::Basis;
use crate::tracking::TrackedMode;
use crate::vehicle::Vehicle;
use serde::Serialize;
use trajectory::FlightState;

pub use crate::error::ObserverError;

/// Constant facts of a run, given once before the first sample.
pub struct RunContext<'a> {
    /// Scenario name (file stem).
    pub scenario_name: &'a str,
    /// The scenario file's text, so a recording says what produced it.
    pub scenario_toml: &'a str,
    /// The vehicle.
    pub vehicle: &'a Vehicle,
    /// The Galerkin basis: y(x, t) = Σⱼ qⱼ(t) φⱼ(x).
    pub basis: &'a Basis,
    /// Fuel region names, in the order of [`FlightState::fuel_kg_m`].
    pub fuel_regions: &'a [String],
    /// x positions (m) at which [`ResponseSample::temperature_k`] is given.
    pub temperature_x_m: &'a [f64],
    /// Planned end of the run (s).
    pub t_end_s: f64,
    /// Output sample rate of the response (Hz).
    pub response_rate_hz: f64,
    /// Tracking rate of the frozen-time modes (Hz).
    pub tracking_rate_hz: f64,
    /// Whether the response samples carry the worst-case growth G (`analysis.worst_case`).
    pub worst_case: bool,
    /// The flight, for what an observer computes on demand at its own rate (the aerothermal
    /// heating, [`trajectory::Flight::heating`]); None where there is no flight (tests of an
    /// observer alone).
    pub flight: Option<&'a trajectory::Flight>,
}

/// The structural response at one output sample.
pub struct ResponseSample<'a> {
    /// Simulation time (s).
    pub t_s: f64,
    /// Output sample index: t = index / response_rate (exact integer clock).
    pub index: u64,
    /// Flight state at t.
    pub flight: &'a FlightState,
    /// Generalised coordinates of the normalised state (‖z‖ = 1, z = [Ω₀∘q, q̇]).
    pub q: &'a [f64],
    /// Their rates (1/s).
    pub q_dot: &'a [f64],
    /// Log-amplification g(t) = ln(‖z(t)‖/‖z(0)‖); the physical state is e^g times q.
    pub log_growth: f64,
    /// Finite-time growth rate dg/dt over a window of a few mode-1 periods (1/s).
    pub growth_rate_1_s: f64,
    /// Worst-case growth G(t) = ln σ_max(Φ(t, 0)) ≥ g(t), when `analysis.worst_case` is on.
    pub worst_case_log_growth: Option<f64>,
    /// Temperature T(x) (K) at [`RunContext::temperature_x_m`].
    pub temperature_k: &'a [f64],
    /// Thrust, dynamic pressure and q/β at t.
    pub loads: crate::terms::LoadScalars,
}

/// The frozen-time modes at one tracking instant.
pub struct ModesSample<'a> {
    /// Simulation time (s).
    pub t_s: f64,
    /// Tracking instant index: t = index / tracking_rate.
    pub index: u64,
    /// Flight state at t.
    pub flight: &'a FlightState,
    /// Tracked modes, by mode number.
    pub modes: &'a [TrackedMode],
    /// Kⱼⱼ per basis function.
    pub k_diagonal: &'a [f64],
    /// Mⱼⱼ per basis function.
    pub m_diagonal: &'a [f64],
    /// ∫₀ᵗ σ_max dt so far (trapezoid rule between tracking instants): the integral of the
    /// frozen-time prediction.
    pub frozen_log_growth: f64,
}

/// What happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// g(t) reached ln(threshold).
    Onset,
    /// G(t), the worst case over initial states, reached ln(threshold).
    WorstCaseOnset,
    /// ∫ max σ dt reached ln(threshold).
    FrozenPrediction,
    /// M⁻¹K has a real eigenvalue ≤ 0.
    Divergence,
    /// K(1,1) ≤ 0 (the paper's critical speed).
    StiffnessCritical,
    /// A fuel region burnt out.
    Burnout,
    /// A whole Mach number passed.
    MachMilestone,
}

/// An event of the run at its time (the flight's own breakpoints are
/// [`trajectory::FlightEvent`]s; burnouts appear in both).
#[derive(Clone, Debug, Serialize)]
pub struct RunEvent {
    /// When (s).
    pub t_s: f64,
    /// Mach then.
    pub mach: f64,
    /// Speed then (m/s).
    pub speed_m_s: f64,
    /// What.
    pub kind: EventKind,
    /// A sentence for logs.
    pub message: String,
}

/// The observer of a flight. Every method has a no-op default.
pub trait FlightObserver {
    /// Once, before the first sample.
    fn start(&mut self, _context: &RunContext<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    /// At each output sample.
    fn response(&mut self, _sample: &ResponseSample<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    /// At each tracking instant.
    fn modes(&mut self, _sample: &ModesSample<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    /// At each event, in time order.
    fn event(&mut self, _event: &RunEvent) -> Result<(), ObserverError> {
        Ok(())
    }
    /// Once at the end (complete, interrupted or failed): finalise files here. Recordings
    /// store `recorder::recorded_summary` (no wall-clock time, so identical runs write
    /// identical files).
    fn finish(&mut self, _summary: &RunSummary) -> Result<(), ObserverError> {
        Ok(())
    }
}

/// Several observers called in order; the first error stops the call.
#[derive(Default)]
pub struct Fanout<'a> {
    observers: Vec<&'a mut dyn FlightObserver>,
}

impl<'a> Fanout<'a> {
    /// An empty fan-out.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add an observer.
    pub fn push(&mut self, observer: &'a mut dyn FlightObserver) {
        self.observers.push(observer);
    }
}

impl FlightObserver for Fanout<'_> {
    fn start(&mut self, context: &RunContext<'_>) -> Result<(), ObserverError> {
        self.observers.iter_mut().try_for_each(|o| o.start(context))
    }
    fn response(&mut self, sample: &ResponseSample<'_>) -> Result<(), ObserverError> {
        self.observers
            .iter_mut()
            .try_for_each(|o| o.response(sample))
    }
    fn modes(&mut self, sample: &ModesSample<'_>) -> Result<(), ObserverError> {
        self.observers.iter_mut().try_for_each(|o| o.modes(sample))
    }
    fn event(&mut self, event: &RunEvent) -> Result<(), ObserverError> {
        self.observers.iter_mut().try_for_each(|o| o.event(event))
    }
    /// Every observer is finished even if one fails; the first error is returned.
    fn finish(&mut self, summary: &RunSummary) -> Result<(), ObserverError> {
        let mut first = Ok(());
        for o in &mut self.observers {
            let result = o.finish(summary);
            if first.is_ok() {
                first = result;
            }
        }
        first
    }
}
