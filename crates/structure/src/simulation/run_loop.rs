//! One run of the loop between start and end: its state, and the three things it does at each
//! output time — **track** (hand over the frozen-time instants up to t_k), **sample** (the
//! response at t_k to the observers) and **integrate** (to t_k+1, split at breakpoints).

use super::dop853::Dop853;
use super::dynamics::Dynamics;
use super::eigen_frame::EigenFrame;
use super::events::EventDetector;
use super::magnus::Magnus;
use super::observer::{FlightObserver, ModesSample, ResponseSample};
use super::response::{GrowthWindow, Response, StepCounts};
use super::summary::{PeakWallTemperature, RunSummary};
use super::tracking_thread::TrackingStream;
use super::worst_case::{Propagator, WorstCase};
use super::{AnalysisConfig, IntegratorKind};
use crate::error::{ObserverError, StructureError};
use trajectory::{Flight, TemperatureGrid};

/// An observer's error at `t_s`, as the loop reports it.
pub(super) fn observer_error(t_s: f64) -> impl FnOnce(ObserverError) -> StructureError {
    move |source| StructureError::Observer { t_s, source }
}

/// Whether a sample was the flight's last.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Sampled {
    /// More output times follow.
    More,
    /// t_k is the end of the flight.
    Last,
}

/// The state of a running loop.
pub(super) struct RunLoop<'a> {
    pub(super) config: &'a AnalysisConfig,
    pub(super) dynamics: Dynamics<'a>,
    pub(super) integrator: Integrator,
    pub(super) events: EventDetector,
    pub(super) growth_window: GrowthWindow,
    pub(super) response: Response,
    /// Φ(t, 0) and G(t), when `analysis.worst_case` is on.
    pub(super) worst_case: Option<WorstCase>,
    pub(super) temperature_grid: TemperatureGrid,
    pub(super) outputs: OutputClock,
}

impl RunLoop<'_> {
    /// Track: the frozen-time instants up to t_k, with their events, to the observers.
    pub(super) fn track(
        &mut self,
        t_k: f64,
        tracking: &mut TrackingStream,
        observer: &mut dyn FlightObserver,
        summary: &mut RunSummary,
    ) -> Result<(), StructureError> {
        while let Some(instant) = tracking.next_until(t_k)? {
            summary.tracking_instants += 1;
            for event in self.events.tracking_instant(&instant, summary) {
                observer.event(&event).map_err(observer_error(event.t_s))?;
            }
            observer
                .modes(&ModesSample {
                    t_s: instant.t_s,
                    index: instant.index,
                    flight: &instant.flight,
                    modes: &instant.tracked,
                    k_diagonal: &instant.frozen.k_diagonal,
                    m_diagonal: &instant.frozen.m_diagonal,
                    frozen_log_growth: self.events.frozen_integral,
                })
                .map_err(observer_error(instant.t_s))?;
            tracking.done_with(instant);
        }
        Ok(())
    }

    /// Sample: the burnouts and milestones up to t_k, then the response at t_k, to the
    /// observers; the summary follows the response.
    pub(super) fn sample(
        &mut self,
        k: u64,
        t_k: f64,
        observer: &mut dyn FlightObserver,
        summary: &mut RunSummary,
    ) -> Result<Sampled, StructureError> {
        let f = self.dynamics.flight_state(t_k)?;
        let dynamics = &mut self.dynamics;
        for event in self
            .events
            .output_sample(t_k, &f, |t| dynamics.flight_state(t))?
        {
            observer.event(&event).map_err(observer_error(event.t_s))?;
        }
        let worst_case_log_growth = match self.worst_case.as_mut() {
            Some(worst) => {
                let (g_max, onset) = worst.sample(t_k);
                if let Some(t_hit) = onset {
                    let at = self.dynamics.flight_state(t_hit)?;
                    let event = self.events.worst_case_onset(t_hit, &at, summary);
                    observer.event(&event).map_err(observer_error(t_hit))?;
                }
                if let Some(found) = summary.worst_case.as_mut() {
                    found.final_log_growth = g_max;
                }
                Some(g_max)
            }
            None => None,
        };
        let response = &self.response;
        let growth_rate = self.growth_window.push(t_k, response.log_growth);
        summary.max_finite_time_growth_rate_1_s = self.growth_window.max_rate_1_s;
        let (q, q_dot) = response.coordinates(&self.dynamics.omega0, self.config.initial_amplitude);
        let temperature = self.temperature_grid.temperature_k(&f.thermal_weights);
        observer
            .response(&ResponseSample {
                t_s: t_k,
                index: k,
                flight: &f,
                q: &q,
                q_dot: &q_dot,
                log_growth: response.log_growth,
                growth_rate_1_s: growth_rate,
                worst_case_log_growth,
                temperature_k: &temperature,
                loads: self
                    .dynamics
                    .model
                    .load_scalars(&crate::LoadState::from_flight(&f)),
            })
            .map_err(observer_error(t_k))?;
        PeakWallTemperature::update(&mut summary.peak_wall_temperature, &f);
        summary.t_end_s = t_k;
        summary.mach_end = f.mach;
        summary.final_log_growth = response.log_growth;
        Ok(if k == self.outputs.count {
            Sampled::Last
        } else {
            Sampled::More
        })
    }

    /// Integrate from t_k to t_k+1, split at the flight's breakpoints, watching for the onset.
    pub(super) fn integrate(
        &mut self,
        k: u64,
        observer: &mut dyn FlightObserver,
        summary: &mut RunSummary,
        steps: &mut StepCounts,
    ) -> Result<(), StructureError> {
        for (a, b) in self.outputs.pieces(k) {
            let g_before = self.response.log_growth;
            let propagator = self.worst_case.as_mut().map(|w| &mut w.propagator);
            self.integrator
                .advance(
                    &mut self.dynamics,
                    a,
                    b,
                    &mut self.response,
                    propagator,
                    steps,
                )
                .map_err(|e| self.dynamics.with_flight_state(e))?;
            let g_after = self.response.log_growth;
            if let Some(t_hit) = self.events.onset_in(a, b, g_before, g_after, summary) {
                let at = self.dynamics.flight_state(t_hit)?;
                let event = self.events.onset(t_hit, &at, summary);
                observer.event(&event).map_err(observer_error(t_hit))?;
            }
        }
        self.dynamics.trajectory.forget_before(self.outputs.time(k));
        Ok(())
    }
}

/// The two integrators behind one call (one value a run: the size difference does not matter).
#[allow(clippy::large_enum_variant)]
pub(super) enum Integrator {
    Fast(EigenFrame),
    Magnus(Magnus),
    Reference(Dop853),
}

impl Integrator {
    pub(super) fn new(config: &AnalysisConfig, state_size: usize) -> Self {
        match config.integrator {
            IntegratorKind::Fast => Self::Fast(EigenFrame::new(state_size, config.fast_tolerance)),
            IntegratorKind::Magnus => Self::Magnus(Magnus::new(state_size, config.fast_tolerance)),
            IntegratorKind::Reference => Self::Reference(Dop853::new(
                config.reference_rtol,
                config.reference_atol,
                1.0 / config.response_rate_hz,
            )),
        }
    }

    /// Integrate `response` (and Φ, when given) over [a, b], counting the steps.
    pub(super) fn advance(
        &mut self,
        dynamics: &mut Dynamics<'_>,
        a: f64,
        b: f64,
        response: &mut Response,
        propagator: Option<&mut Propagator>,
        steps: &mut StepCounts,
    ) -> Result<(), StructureError> {
        match self {
            Self::Fast(frame) => frame.advance(dynamics, a, b, response, propagator, steps),
            Self::Magnus(magnus) => magnus.advance(dynamics, a, b, response, propagator, steps),
            Self::Reference(dop853) => dop853.advance(dynamics, a, b, response, propagator, steps),
        }
    }
}

/// The output times t_k = k/rate (the last clamped to the flight's end) and the flight's
/// events (and a measured trajectory's rows) strictly inside (0, t_end), where the integration
/// is split.
pub(super) struct OutputClock {
    /// Last index.
    pub(super) count: u64,
    dt: f64,
    t_end: f64,
    breakpoints: Vec<f64>,
}

impl OutputClock {
    pub(super) fn new(flight: &Flight, rate_hz: f64) -> Self {
        let t_end = flight.t_end_s();
        let mut breakpoints: Vec<f64> = flight.events().iter().map(|e| e.t_s).collect();
        // A measured trajectory's rows are breakpoints (its acceleration steps there) but not
        // events.
        if flight.measured_trajectory().is_some() {
            breakpoints.extend(flight.breakpoints_s());
        }
        breakpoints.retain(|&t| t > 0.0 && t < t_end);
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        Self {
            count: (t_end * rate_hz).ceil() as u64,
            dt: 1.0 / rate_hz,
            t_end,
            breakpoints,
        }
    }

    pub(super) fn time(&self, k: u64) -> f64 {
        ((k as f64) * self.dt).min(self.t_end)
    }

    /// [t_k, t_k+1] cut at the breakpoints inside it.
    pub(super) fn pieces(&self, k: u64) -> Vec<(f64, f64)> {
        let (t_k, t_next) = (self.time(k), self.time(k + 1));
        let mut cuts = vec![t_k];
        cuts.extend(
            self.breakpoints
                .iter()
                .copied()
                .filter(|&b| b > t_k && b < t_next),
        );
        cuts.push(t_next);
        cuts.windows(2).map(|w| (w[0], w[1])).collect()
    }
}
