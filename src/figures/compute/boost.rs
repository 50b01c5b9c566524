//! The boost in the time domain (Fig. 9, g(t)): a full [`Simulation`] run of a scenario,
//! keeping its tracked frozen-time modes and its log-amplification.

use super::{FigurePoint, file_name};
use crate::scenario::Scenario;
use anyhow::{Result, bail};
use indicatif::ProgressBar;
use std::sync::atomic::AtomicBool;
use structure::observer::{FlightObserver, ModesSample, ObserverError, ResponseSample};
use structure::simulation::{RunStatus, RunSummary, Simulation};

/// One output sample of the boost's time-domain run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrowthSample {
    /// Time (s).
    pub t_s: f64,
    /// Mach of the flight at `t_s`.
    pub mach: f64,
    /// Log-amplification g = ln(‖z(t)‖/‖z(0)‖).
    pub log_growth: f64,
    /// Worst case over unit initial states, G = ln σ_max(Φ(t, 0)) (when the run has it).
    pub worst_case_log_growth: Option<f64>,
}

/// The frozen-time prediction of g at one tracking instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrozenIntegralSample {
    /// Time (s).
    pub t_s: f64,
    /// ∫₀ᵗ max σ dt, the flight loop's frozen-time prediction integral.
    pub integral: f64,
}

/// What a boost run produced: the tracked modes, g(t) and the frozen-time integral.
#[derive(Clone, Debug)]
pub struct BoostRun {
    /// Scenario file name.
    pub scenario: String,
    /// The frozen-time modes at every tracking instant.
    pub points: Vec<FigurePoint>,
    /// g at every output sample.
    pub growth: Vec<GrowthSample>,
    /// ∫₀ᵗ max σ dt at every tracking instant, as the flight loop integrates it.
    pub frozen_integral: Vec<FrozenIntegralSample>,
    /// The run's summary.
    pub summary: RunSummary,
}

/// Observer of the boost: keeps every sample (a few thousand; the figure needs them all).
struct BoostRecorder {
    rigid: usize,
    points: Vec<FigurePoint>,
    growth: Vec<GrowthSample>,
    frozen_integral: Vec<FrozenIntegralSample>,
    bar: ProgressBar,
    t_end_s: f64,
}

impl FlightObserver for BoostRecorder {
    fn response(&mut self, s: &ResponseSample<'_>) -> Result<(), ObserverError> {
        self.growth.push(GrowthSample {
            t_s: s.t_s,
            mach: s.flight.mach,
            log_growth: s.log_growth,
            worst_case_log_growth: s.worst_case_log_growth,
        });
        if s.index.is_multiple_of(200) {
            self.bar.set_message(format!(
                "boost in the time domain: t = {:.1}/{:.1} s, Ma {:.2}",
                s.t_s, self.t_end_s, s.flight.mach
            ));
        }
        Ok(())
    }
    fn modes(&mut self, s: &ModesSample<'_>) -> Result<(), ObserverError> {
        // Divergence of M⁻¹K is reported by the loop as an event; per point it is not needed.
        self.points.push(FigurePoint::from_tracked(
            s.t_s,
            s.flight.mach,
            s.k_diagonal,
            self.rigid,
            s.modes,
            (false, false),
        ));
        self.frozen_integral.push(FrozenIntegralSample {
            t_s: s.t_s,
            integral: s.frozen_log_growth,
        });
        Ok(())
    }
}

/// Run a scenario in the time domain, keeping the samples the figures need.
pub fn run_boost(scenario: &Scenario, bar: &ProgressBar) -> Result<BoostRun> {
    let config = scenario.file.analysis.time_loop.clone();
    let model = scenario.model(Some(config.modes));
    let mut recorder = BoostRecorder {
        rigid: model.basis().rigid_count(),
        points: Vec::new(),
        growth: Vec::new(),
        frozen_integral: Vec::new(),
        bar: bar.clone(),
        t_end_s: scenario.flight.t_end_s(),
    };
    let summary = Simulation::new(&model, &scenario.flight, &config)
        .scenario(&scenario.name, &scenario.text)
        .run(&mut recorder, &AtomicBool::new(false));
    if summary.status != RunStatus::Completed {
        bail!(
            "{}: time-domain run {:?}: {}",
            scenario.path.display(),
            summary.status,
            summary.error.as_ref().map_or("", |e| e.message.as_str())
        );
    }
    Ok(BoostRun {
        scenario: file_name(&scenario.path),
        points: recorder.points,
        growth: recorder.growth,
        frozen_integral: recorder.frozen_integral,
        summary,
    })
}
