//! The run's event detectors: onset, frozen-time prediction, K(1,1) ≤ 0, divergence, burnouts
//! and Mach milestones (docs/model.md §5). Each is found once and recorded in the summary; the
//! loop hands the events to the observers in the order they are detected.

use super::observer::{EventKind, RunEvent};
use super::summary::{FlightInstant, RunSummary};
use super::tracking_thread::TrackingInstant;
use crate::error::StructureError;
use std::collections::VecDeque;
use trajectory::{Flight, FlightEventKind, FlightState};

/// σ_max at one tracking instant, with the flight's Mach and speed there.
#[derive(Clone, Copy)]
struct GrowthRateAt {
    t_s: f64,
    sigma_1_s: f64,
    mach: f64,
    speed_m_s: f64,
}

/// A burnout of the flight, to be reported at the first output sample at or after it.
struct PendingBurnout {
    t_s: f64,
    region: String,
}

/// The state of every event detector.
pub(super) struct EventDetector {
    onset_threshold: f64,
    log_threshold: f64,
    rigid: usize,
    /// ∫₀ᵗ σ_max dt by the trapezoid rule between tracking instants.
    pub(super) frozen_integral: f64,
    previous: Option<GrowthRateAt>,
    last_mach_floor: f64,
    burnouts: VecDeque<PendingBurnout>,
}

impl EventDetector {
    /// Detectors for a run with onset at growth by `onset_threshold`, starting at Mach
    /// `mach0`; `rigid` rigid functions precede elastic mode 1 in the basis.
    pub(super) fn new(flight: &Flight, onset_threshold: f64, rigid: usize, mach0: f64) -> Self {
        let t_end = flight.t_end_s();
        let burnouts = flight
            .events()
            .iter()
            .filter_map(|e| match &e.kind {
                FlightEventKind::Burnout { region } if e.t_s <= t_end => Some(PendingBurnout {
                    t_s: e.t_s,
                    region: region.clone(),
                }),
                _ => None,
            })
            .collect();
        Self {
            onset_threshold,
            log_threshold: onset_threshold.ln(),
            rigid,
            frozen_integral: 0.0,
            previous: None,
            last_mach_floor: mach0.floor(),
            burnouts,
        }
    }

    /// At a tracking instant: the frozen-time prediction (∫σ_max dt ≥ ln threshold, the
    /// crossing interpolated linearly between instants), K(1,1) ≤ 0 and divergence of M⁻¹K.
    pub(super) fn tracking_instant(
        &mut self,
        instant: &TrackingInstant,
        summary: &mut RunSummary,
    ) -> Vec<RunEvent> {
        let (t, f, frozen) = (instant.t_s, &instant.flight, &instant.frozen);
        let mut events = Vec::new();
        let sigma = frozen.max_growth_rate_1_s();
        if let Some(p) = self.previous {
            let before = self.frozen_integral;
            self.frozen_integral += 0.5 * (sigma + p.sigma_1_s) * (t - p.t_s);
            if summary.frozen_prediction.is_none() && self.frozen_integral >= self.log_threshold {
                // Trapezoid rule between instants; Mach and speed interpolated linearly.
                let frac = (self.log_threshold - before) / (self.frozen_integral - before);
                let hit = FlightInstant {
                    time_s: p.t_s + frac * (t - p.t_s),
                    mach: p.mach + frac * (f.mach - p.mach),
                    speed_m_s: p.speed_m_s + frac * (f.speed_m_s - p.speed_m_s),
                };
                summary.frozen_prediction = Some(hit);
                events.push(event(
                    EventKind::FrozenPrediction,
                    hit,
                    format!(
                        "frozen-time prediction: integral of max sigma reached ln({}) = {:.3}",
                        self.onset_threshold, self.log_threshold
                    ),
                ));
            }
        }
        self.previous = Some(GrowthRateAt {
            t_s: t,
            sigma_1_s: sigma,
            mach: f.mach,
            speed_m_s: f.speed_m_s,
        });
        let k11 = frozen.k_diagonal[self.rigid];
        if summary.stiffness_critical.is_none() && k11 <= 0.0 {
            let at = FlightInstant::of(t, f);
            summary.stiffness_critical = Some(at);
            events.push(event(
                EventKind::StiffnessCritical,
                at,
                format!(
                    "K(1,1) = {k11:.4e} <= 0: the paper's critical speed (Mach {:.3})",
                    f.mach
                ),
            ));
        }
        if summary.divergence.is_none() && frozen.is_divergent() {
            let at = FlightInstant::of(t, f);
            summary.divergence = Some(at);
            events.push(event(
                EventKind::Divergence,
                at,
                format!(
                    "M^-1 K has a real eigenvalue <= 0: static divergence (Mach {:.3})",
                    f.mach
                ),
            ));
        }
        events
    }

    /// At the output sample `t_s` with flight state `f`: the burnouts up to it (at their own
    /// times, whose flight state `state_at` gives), then a whole Mach number passed.
    pub(super) fn output_sample(
        &mut self,
        t_s: f64,
        f: &FlightState,
        mut state_at: impl FnMut(f64) -> Result<FlightState, StructureError>,
    ) -> Result<Vec<RunEvent>, StructureError> {
        let mut events = Vec::new();
        while self.burnouts.front().is_some_and(|b| b.t_s <= t_s) {
            if let Some(b) = self.burnouts.pop_front() {
                let at = state_at(b.t_s)?;
                events.push(event(
                    EventKind::Burnout,
                    FlightInstant::of(b.t_s, &at),
                    format!("fuel region `{}` burnt out", b.region),
                ));
            }
        }
        if f.mach.floor() > self.last_mach_floor {
            self.last_mach_floor = f.mach.floor();
            events.push(event(
                EventKind::MachMilestone,
                FlightInstant::of(t_s, f),
                format!("Mach {:.0} passed", self.last_mach_floor),
            ));
        }
        Ok(events)
    }

    /// After integrating [a, b] from g(a) = `g_before` to g(b) = `g_after`: the onset
    /// g ≥ ln threshold, interpolated linearly in the piece (g is smooth on a step's scale).
    /// Returns the onset time when it happened in this piece.
    pub(super) fn onset_in(
        &self,
        a: f64,
        b: f64,
        g_before: f64,
        g_after: f64,
        summary: &RunSummary,
    ) -> Option<f64> {
        if summary.onset.is_some() || g_after < self.log_threshold {
            return None;
        }
        let frac = (self.log_threshold - g_before) / (g_after - g_before);
        Some(a + frac.clamp(0.0, 1.0) * (b - a))
    }

    /// The onset event at `t_s` with the flight state there, recorded in the summary.
    pub(super) fn onset(&self, t_s: f64, f: &FlightState, summary: &mut RunSummary) -> RunEvent {
        let at = FlightInstant::of(t_s, f);
        summary.onset = Some(at);
        event(
            EventKind::Onset,
            at,
            format!(
                "instability onset: amplitude grew by {} (g = {:.3})",
                self.onset_threshold, self.log_threshold
            ),
        )
    }
}

impl EventDetector {
    /// The worst-case onset event at `t_s` (G ≥ ln threshold), recorded in the summary.
    pub(super) fn worst_case_onset(
        &self,
        t_s: f64,
        f: &FlightState,
        summary: &mut RunSummary,
    ) -> RunEvent {
        let at = FlightInstant::of(t_s, f);
        if let Some(found) = summary.worst_case.as_mut() {
            found.onset = Some(at);
        }
        event(
            EventKind::WorstCaseOnset,
            at,
            format!(
                "worst-case onset: some initial state has grown by {} (G = {:.3})",
                self.onset_threshold, self.log_threshold
            ),
        )
    }
}

fn event(kind: EventKind, at: FlightInstant, message: String) -> RunEvent {
    RunEvent {
        t_s: at.time_s,
        mach: at.mach,
        speed_m_s: at.speed_m_s,
        kind,
        message,
    }
}
