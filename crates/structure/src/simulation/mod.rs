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
//! The loop ([`run_loop`]), at each output time t_k: **track** (the frozen-time instants up to
//! t_k, computed ahead by [`tracking_thread`]), **sample** (the response at t_k to the
//! observers), then **integrate** to t_k+1 with the fast integrator ([`eigen_frame`], the
//! default, which hands an ill-conditioned interval to [`magnus`]), Magnus alone, or the
//! [`dop853`] reference, split at the flight's breakpoints (acceleration steps, burnouts) so
//! they land on step ends. The [`events`] detectors watch all three. Frozen-time modes are tracked at
//! `tracking_rate_hz` on their own integer clock.
//!
//! Files: [`observer`] (what the loop tells the outside world), [`config`] (the `[analysis]`
//! settings), [`summary`] (what a run reports),
//! [`start`] (Ω₀, z(0)), [`dynamics`] (t ↦ A_z(t)), [`response`] (z, g, growth rate).

pub(crate) mod config;
mod dop853;
mod dynamics;
mod eigen_frame;
mod events;
mod magnus;
pub mod observer;
mod response;
mod run_loop;
mod start;
pub(crate) mod summary;
mod tracking_thread;
mod worst_case;

pub use config::{AnalysisConfig, InitialState, IntegratorKind, MAX_MODES};
pub use summary::{
    FlightInstant, PeakWallTemperature, RunError, RunStatus, RunSummary, WorstCaseSummary,
};

use crate::assembly::StructuralModel;
use crate::error::StructureError;
use crate::fault::InjectedFault;
use dynamics::Dynamics;
use events::EventDetector;
use observer::{FlightObserver, RunContext};
use response::{GrowthWindow, Response, StepCounts};
use run_loop::{Integrator, OutputClock, RunLoop, Sampled, observer_error};
use std::sync::atomic::{AtomicBool, Ordering};
use tracking_thread::{Producer, TrackingClock, TrackingStream};
use trajectory::Flight;
use worst_case::WorstCase;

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
    tracking: Tracking,
}

/// Where a run's frozen-time tracking is computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tracking {
    /// On a thread of its own, ahead of the loop: about 1.4 cores busy per run, the fastest
    /// single run.
    #[default]
    Thread,
    /// By the loop itself, when it needs an instant: one core per run, for a study that runs
    /// as many cases at once as there are cores. The same numbers, bit for bit.
    Inline,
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
            tracking: Tracking::Thread,
        }
    }

    /// Where the frozen-time tracking runs ([`Tracking::Thread`] unless told).
    pub fn tracking(mut self, tracking: Tracking) -> Self {
        self.tracking = tracking;
        self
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
            summary.error = Some(RunError::of(&e, summary.t_end_s));
        }
        summary.steps = steps.taken;
        summary.rejected_steps = steps.redone;
        summary.wall_s = clock.elapsed().as_secs_f64();
        if let Err(e) = observer.finish(&summary) {
            if summary.status == RunStatus::Completed {
                summary.status = RunStatus::Failed;
            }
            let observer = StructureError::Observer {
                t_s: summary.t_end_s,
                source: e,
            };
            // The first failure first (and its kind); an observer's failure to finish is kept
            // after it.
            summary.error = Some(match summary.error.take() {
                Some(mut first) => {
                    first.message = format!("{}; then {observer}", first.message);
                    first
                }
                None => RunError::of(&observer, summary.t_end_s),
            });
        }
        summary
    }

    /// Start the loop (Ω₀, z(0), the observers' `start`), then track → sample → integrate at
    /// every output time, the tracking thread computing ahead.
    fn run_inner(
        &self,
        observer: &mut dyn FlightObserver,
        cancel: &AtomicBool,
        summary: &mut RunSummary,
        steps: &mut StepCounts,
    ) -> Result<(), StructureError> {
        let mut run = self.start(observer)?;
        let tracking_clock = TrackingClock {
            count: (self.flight.t_end_s() * self.config.tracking_rate_hz).floor() as u64,
            dt: 1.0 / self.config.tracking_rate_hz,
        };
        let (model, flight, fault) = (self.model, self.flight, self.fault);
        let producer = Producer::new(model, flight, tracking_clock, fault);
        std::thread::scope(|scope| {
            // Owned by this closure: dropped on every exit path before the scope joins the
            // tracking thread, which then stops at its next send.
            let mut tracking = match self.tracking {
                Tracking::Inline => TrackingStream::inline(producer, tracking_clock),
                Tracking::Thread => {
                    let (sender, receiver) =
                        std::sync::mpsc::sync_channel(tracking_thread::LOOKAHEAD);
                    let (give_back, used) = std::sync::mpsc::channel();
                    scope.spawn(move || tracking_thread::produce(producer, sender, used));
                    TrackingStream::from_thread(receiver, give_back, tracking_clock)
                }
            };
            let mut run_to_end = || {
                for k in 0..=run.outputs.count {
                    let t_k = run.outputs.time(k);
                    run.track(t_k, &mut tracking, observer, summary)?;
                    if run.sample(k, t_k, observer, summary)? == Sampled::Last
                        || cancel.load(Ordering::Relaxed)
                    {
                        if k < run.outputs.count {
                            summary.status = RunStatus::Interrupted;
                        }
                        break;
                    }
                    run.integrate(k, observer, summary, steps)?;
                }
                summary.frozen_log_growth = run.events.frozen_integral;
                Ok(())
            };
            let result = run_to_end();
            // Up to the time reached, also after a failure.
            if let (Some(worst), Some(found)) = (&mut run.worst_case, summary.worst_case.as_mut()) {
                worst.finish(summary.t_end_s, found);
            }
            result
        })
    }

    /// Ω₀, z(0) and the temperature points; the observers' `start`; the loop's state at t = 0.
    fn start(&self, observer: &mut dyn FlightObserver) -> Result<RunLoop<'a>, StructureError> {
        let (model, config, flight) = (self.model, self.config, self.flight);
        let mut trajectory = flight.integrator();
        let f0 = trajectory
            .state_at(0.0)
            .map_err(|cause| StructureError::Flight { t_s: 0.0, cause })?;
        let scaling = start::scaling(model, &f0);
        let growth_window = GrowthWindow::new(
            config.growth_window_periods * std::f64::consts::TAU / scaling.lowest_rad_s,
        );
        let response = Response::start(start::initial_state(&config.initial_state, model.dof())?)?;
        let l = model.vehicle().length_m();
        let temperature_x: Vec<f64> = (0..TEMPERATURE_POINTS)
            .map(|i| l * i as f64 / (TEMPERATURE_POINTS - 1) as f64)
            .collect();
        observer
            .start(&RunContext {
                scenario_name: self.scenario_name,
                scenario_toml: self.scenario_toml,
                vehicle: model.vehicle(),
                basis: model.basis(),
                fuel_regions: flight.region_names(),
                temperature_x_m: &temperature_x,
                t_end_s: flight.t_end_s(),
                response_rate_hz: config.response_rate_hz,
                tracking_rate_hz: config.tracking_rate_hz,
                worst_case: config.worst_case,
                flight: Some(flight),
            })
            .map_err(observer_error(0.0))?;
        let dynamics = Dynamics::new(model, trajectory, scaling.omega0, self.fault);
        let dynamics_size = dynamics.state_size();
        Ok(RunLoop {
            config,
            integrator: Integrator::new(config, dynamics.state_size()),
            dynamics,
            events: EventDetector::new(
                flight,
                config.onset_threshold,
                model.basis().rigid_count(),
                f0.mach,
            ),
            growth_window,
            response,
            worst_case: config.worst_case.then(|| {
                WorstCase::new(
                    dynamics_size,
                    model.basis().rigid_count(),
                    config.onset_threshold.ln(),
                )
            }),
            temperature_grid: flight.temperature_grid(temperature_x.iter().map(|x| x / l)),
            outputs: OutputClock::new(flight, config.response_rate_hz),
        })
    }
}
