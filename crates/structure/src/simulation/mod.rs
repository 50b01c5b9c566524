//! The flight loop: integrate M(t)q̈ + C(t)q̇ + K(t)q = 0 along a flight (docs/model.md §5).
//!
//! The state is normalised: z = [Ω₀∘q, q̇] with Ω₀ⱼ = √(Kⱼⱼ/Mⱼⱼ) at t = 0, so ż = A_z(t)z with
//!
//! A_z = [[0, diag Ω₀], [−M⁻¹K·diag(1/Ω₀), −M⁻¹C]],
//!
//! whose entries are frequencies, not their squares. After every step z is rescaled to ‖z‖ = 1
//! and the log-amplification g(t) = ln(‖z(t)‖/‖z(0)‖) accumulates the scale, so a flight that
//! grows by e³⁰⁰⁰ stays finite.
//!
//! The loop, at each output time t_k: **track** (the frozen-time instants up to t_k, computed
//! ahead by [`tracking_thread`]), **sample** (the response at t_k to the observers), then
//! **integrate** to t_k+1 with the [`magnus`] (fast, default) or [`dop853`] (reference)
//! integrator, split at the flight's breakpoints (acceleration steps, burnouts) so they land
//! on step ends. The [`events`] detectors watch all three. Frozen-time modes are tracked at
//! `tracking_rate_hz` on their own integer clock.
//!
//! Files: [`observer`] (what the loop tells the outside world), [`config`] (the `[analysis]`
//! settings), [`summary`] (what a run reports),
//! [`start`] (Ω₀, z(0)), [`dynamics`] (t ↦ A_z(t)), [`response`] (z, g, growth rate).

pub(crate) mod config;
mod dop853;
mod dynamics;
mod events;
mod magnus;
pub mod observer;
mod response;
mod start;
pub(crate) mod summary;
mod tracking_thread;

pub use config::{AnalysisConfig, InitialState, IntegratorKind, MAX_MODES};
pub use summary::{FlightInstant, RunStatus, RunSummary};

use crate::assembly::StructuralModel;
use crate::error::StructureError;
use crate::fault::InjectedFault;
use dop853::Dop853;
use dynamics::Dynamics;
use events::EventDetector;
use magnus::Magnus;
use observer::{FlightObserver, ModesSample, ResponseSample, RunContext};
use response::{GrowthWindow, Response, StepCounts};
use std::sync::atomic::{AtomicBool, Ordering};
use tracking_thread::{TrackingClock, TrackingStream};
use trajectory::Flight;

/// Number of x points at which the temperature field is given to observers.
pub const TEMPERATURE_POINTS: usize = 101;

/// A run of one flight: the model, the flight, the settings and what the observers are told.
pub struct Simulation<'a> {
    model: &'a StructuralModel,
    flight: &'a Flight,
    config: &'a AnalysisConfig,
    scenario_name: &'a str,
    scenario_toml: &'a str,
    fault: Option<InjectedFault>,
}

impl<'a> Simulation<'a> {
    /// A run of `model` along `flight` with `config`; unnamed, no forced failure.
    pub fn new(model: &'a StructuralModel, flight: &'a Flight, config: &'a AnalysisConfig) -> Self {
        Self {
            model,
            flight,
            config,
            scenario_name: "",
            scenario_toml: "",
            fault: None,
        }
    }

    /// Name the run after a scenario, whose text the recordings keep.
    pub fn scenario(mut self, name: &'a str, toml: &'a str) -> Self {
        self.scenario_name = name;
        self.scenario_toml = toml;
        self
    }

    /// Force a failure, for testing the failure paths (None in normal runs).
    pub fn fault(mut self, fault: Option<InjectedFault>) -> Self {
        self.fault = fault;
        self
    }

    /// Run the flight to its end (or until `cancel` is set), calling `observer` along the way.
    /// Failures end the run with status `failed`; the observer's `finish` is always called.
    pub fn run(&self, observer: &mut dyn FlightObserver, cancel: &AtomicBool) -> RunSummary {
        let clock = std::time::Instant::now();
        let mut summary = RunSummary::new(self.config, self.flight.t_end_s());
        let mut steps = StepCounts::default();
        if let Err(e) = self.run_inner(observer, cancel, &mut summary, &mut steps) {
            summary.status = RunStatus::Failed;
            summary.error = Some(e.to_string());
        }
        summary.steps = steps.taken;
        summary.rejected_steps = steps.redone;
        summary.wall_s = clock.elapsed().as_secs_f64();
        if let Err(e) = observer.finish(&summary) {
            if summary.status == RunStatus::Completed {
                summary.status = RunStatus::Failed;
            }
            summary.error.get_or_insert(
                StructureError::Observer {
                    t_s: summary.t_end_s,
                    source: e,
                }
                .to_string(),
            );
        }
        summary
    }

    fn run_inner(
        &self,
        observer: &mut dyn FlightObserver,
        cancel: &AtomicBool,
        summary: &mut RunSummary,
        steps: &mut StepCounts,
    ) -> Result<(), StructureError> {
        let (model, config, flight) = (self.model, self.config, self.flight);
        let n = model.dof();
        let t_end = flight.t_end_s();
        let observer_error = |t_s: f64| move |source| StructureError::Observer { t_s, source };

        let mut trajectory = flight.integrator();
        let f0 = trajectory
            .state_at(0.0)
            .map_err(|cause| StructureError::Flight { t_s: 0.0, cause })?;
        let scaling = start::scaling(model, &f0);
        let mut growth_window = GrowthWindow::new(
            config.growth_window_periods * std::f64::consts::TAU / scaling.lowest_rad_s,
        );
        let mut response = Response::start(start::initial_state(&config.initial_state, n)?)?;
        let l = model.vehicle().length_m();
        let temperature_x: Vec<f64> = (0..TEMPERATURE_POINTS)
            .map(|i| l * i as f64 / (TEMPERATURE_POINTS - 1) as f64)
            .collect();
        let temperature_grid = flight.temperature_grid(temperature_x.iter().map(|x| x / l));
        observer
            .start(&RunContext {
                scenario_name: self.scenario_name,
                scenario_toml: self.scenario_toml,
                vehicle: model.vehicle(),
                basis: model.basis(),
                fuel_regions: flight.region_names(),
                temperature_x_m: &temperature_x,
                t_end_s: t_end,
                response_rate_hz: config.response_rate_hz,
                tracking_rate_hz: config.tracking_rate_hz,
            })
            .map_err(observer_error(0.0))?;

        let mut dynamics = Dynamics::new(model, trajectory, scaling.omega0, self.fault);
        let mut integrator = Integrator::new(config, dynamics.state_size());
        let mut events = EventDetector::new(
            flight,
            config.onset_threshold,
            model.basis().rigid_count(),
            f0.mach,
        );
        let outputs = OutputClock::new(flight, config.response_rate_hz);
        let tracking_clock = TrackingClock {
            count: (t_end * config.tracking_rate_hz).floor() as u64,
            dt: 1.0 / config.tracking_rate_hz,
        };
        let (sender, receiver) = std::sync::mpsc::sync_channel(tracking_thread::LOOKAHEAD);
        let fault = self.fault;

        std::thread::scope(|scope| {
            // Owned by this closure: dropped on every exit path before the scope joins the
            // tracking thread, which then stops at its next send.
            let mut tracking = TrackingStream::new(receiver, tracking_clock);
            scope.spawn(move || {
                tracking_thread::produce(model, flight, tracking_clock, fault, sender)
            });
            for k in 0..=outputs.count {
                let t_k = outputs.time(k);
                // 1. Track: the frozen-time instants up to t_k.
                while let Some(instant) = tracking.next_until(t_k)? {
                    summary.tracking_instants += 1;
                    for event in events.tracking_instant(&instant, summary) {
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
                            frozen_log_growth: events.frozen_integral,
                        })
                        .map_err(observer_error(instant.t_s))?;
                }

                // 2. Sample: the response at t_k.
                let f = dynamics.flight_state(t_k)?;
                for event in events.output_sample(t_k, &f, |t| dynamics.flight_state(t))? {
                    observer.event(&event).map_err(observer_error(event.t_s))?;
                }
                let growth_rate = growth_window.push(t_k, response.log_growth);
                summary.max_finite_time_growth_rate_1_s = growth_window.max_rate_1_s;
                let (q, q_dot) = response.coordinates(&dynamics.omega0, config.initial_amplitude);
                let temperature = temperature_grid.temperature_k(&f.thermal_weights);
                observer
                    .response(&ResponseSample {
                        t_s: t_k,
                        index: k,
                        flight: &f,
                        q: &q,
                        q_dot: &q_dot,
                        log_growth: response.log_growth,
                        growth_rate_1_s: growth_rate,
                        temperature_k: &temperature,
                    })
                    .map_err(observer_error(t_k))?;
                summary.t_end_s = t_k;
                summary.mach_end = f.mach;
                summary.final_log_growth = response.log_growth;
                if k == outputs.count || cancel.load(Ordering::Relaxed) {
                    if k < outputs.count {
                        summary.status = RunStatus::Interrupted;
                    }
                    break;
                }

                // 3. Integrate to the next output time, split at the flight's breakpoints.
                for (a, b) in outputs.pieces(k) {
                    let g_before = response.log_growth;
                    integrator
                        .advance(&mut dynamics, a, b, &mut response, steps)
                        .map_err(|e| dynamics.with_flight_state(e))?;
                    if let Some(t_hit) =
                        events.onset_in(a, b, g_before, response.log_growth, summary)
                    {
                        let at = dynamics.flight_state(t_hit)?;
                        let event = events.onset(t_hit, &at, summary);
                        observer.event(&event).map_err(observer_error(t_hit))?;
                    }
                }
                dynamics.trajectory.forget_before(t_k);
            }
            summary.frozen_log_growth = events.frozen_integral;
            Ok(())
        })
    }
}

/// The two integrators behind one call (one value a run: the size difference does not matter).
#[allow(clippy::large_enum_variant)]
enum Integrator {
    Fast(Magnus),
    Reference(Dop853),
}

impl Integrator {
    fn new(config: &AnalysisConfig, state_size: usize) -> Self {
        match config.integrator {
            IntegratorKind::Fast => Self::Fast(Magnus::new(state_size, config.fast_tolerance)),
            IntegratorKind::Reference => Self::Reference(Dop853::new(
                config.reference_rtol,
                config.reference_atol,
                1.0 / config.response_rate_hz,
            )),
        }
    }

    /// Integrate `response` over [a, b], counting the steps.
    fn advance(
        &mut self,
        dynamics: &mut Dynamics<'_>,
        a: f64,
        b: f64,
        response: &mut Response,
        steps: &mut StepCounts,
    ) -> Result<(), StructureError> {
        match self {
            Self::Fast(magnus) => magnus.advance(dynamics, a, b, response, steps),
            Self::Reference(dop853) => dop853.advance(dynamics, a, b, response, steps),
        }
    }
}

/// The output times t_k = k/rate (the last clamped to the flight's end) and the flight's
/// breakpoints strictly inside (0, t_end), where the integration is split.
struct OutputClock {
    /// Last index.
    count: u64,
    dt: f64,
    t_end: f64,
    breakpoints: Vec<f64>,
}

impl OutputClock {
    fn new(flight: &Flight, rate_hz: f64) -> Self {
        let t_end = flight.t_end_s();
        let mut breakpoints: Vec<f64> = flight
            .events()
            .iter()
            .map(|e| e.t_s)
            .filter(|&t| t > 0.0 && t < t_end)
            .collect();
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        Self {
            count: (t_end * rate_hz).ceil() as u64,
            dt: 1.0 / rate_hz,
            t_end,
            breakpoints,
        }
    }

    fn time(&self, k: u64) -> f64 {
        ((k as f64) * self.dt).min(self.t_end)
    }

    /// [t_k, t_k+1] cut at the breakpoints inside it.
    fn pieces(&self, k: u64) -> Vec<(f64, f64)> {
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
