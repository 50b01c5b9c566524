//! A synthetic flight that drives the observers without the simulator: a 0 → Ma 1.2 ramp at
//! 200 m/s², six paper-basis modes with made-up frequencies, a decaying oscillation for q and a
//! linear g(t). Every number is a closed form of the sample index, so tests can recompute what
//! a recorder should have written.

#![allow(dead_code)] // each test binary uses a different part

use nalgebra::DVector;
use structure::basis::{Basis, BasisKind};
use structure::modal::{C64, ModeKind};
use structure::observer::{
    EventKind, FlightObserver, ModesSample, ObserverError, ResponseSample, RunContext, RunEvent,
};
use structure::simulation::{AnalysisConfig, FlightInstant, RunSummary};
use structure::tracking::TrackedMode;
use structure::vehicle::Vehicle;
use trajectory::FlightState;

/// Loop output rate (Hz): twice the recorders' default, so decimation is exercised.
pub const RESPONSE_RATE_HZ: f64 = 2000.0;
/// Tracking rate (Hz).
pub const TRACKING_RATE_HZ: f64 = 100.0;
/// Basis functions.
pub const MODES: usize = 6;
/// Temperature stations.
pub const STATIONS: usize = 11;
/// Speed of sound (m/s).
pub const SOUND_M_S: f64 = 340.0;
/// Acceleration (m/s²).
pub const ACCEL_M_S2: f64 = 200.0;
/// Growth rate of g (1/s).
pub const GROWTH_1_S: f64 = 0.75;

/// The loads' scalars at t: thrust and dynamic pressure varying with t (so a sample written
/// with another's values shows), q absent after 1 s (null in the MCAP file).
pub fn loads(t_s: f64) -> structure::terms::LoadScalars {
    structure::terms::LoadScalars {
        thrust_n: 2.0e5 + 1.0e3 * t_s,
        dynamic_pressure_pa: (t_s < 1.0).then_some(5.0e4 * (1.0 + t_s)),
        q_over_beta_pa: None,
    }
}

pub const SCENARIO_TOML: &str = "# synthetic test flight\nname = \"synthetic\"\n\n[flight]\naccel_m_s2 = 200.0\nt_end_s = 2.0\n";

/// The flight's fixed parts.
pub struct Synthetic {
    pub t_end_s: f64,
    pub basis: Basis,
    pub vehicle: Vehicle,
    pub fuel_regions: Vec<String>,
    pub temperature_x_m: Vec<f64>,
}

impl Synthetic {
    pub fn new(t_end_s: f64) -> Self {
        let vehicle = Vehicle::x51a();
        let fuel_regions = vehicle
            .fuel_regions
            .iter()
            .map(|r| r.name.clone())
            .collect();
        let temperature_x_m = (0..STATIONS)
            .map(|i| 8.0 * i as f64 / (STATIONS - 1) as f64)
            .collect();
        Self {
            t_end_s,
            basis: Basis::new(BasisKind::Paper, MODES, 8.0),
            vehicle,
            fuel_regions,
            temperature_x_m,
        }
    }

    pub fn response_samples(&self) -> u64 {
        (self.t_end_s * RESPONSE_RATE_HZ).round() as u64 + 1
    }

    pub fn tracking_samples(&self) -> u64 {
        (self.t_end_s * TRACKING_RATE_HZ).round() as u64 + 1
    }

    pub fn context(&self) -> RunContext<'_> {
        RunContext {
            scenario_name: "synthetic",
            scenario_toml: SCENARIO_TOML,
            vehicle: &self.vehicle,
            basis: &self.basis,
            fuel_regions: &self.fuel_regions,
            temperature_x_m: &self.temperature_x_m,
            t_end_s: self.t_end_s,
            response_rate_hz: RESPONSE_RATE_HZ,
            tracking_rate_hz: TRACKING_RATE_HZ,
            worst_case: true,
            flight: None,
        }
    }
}

pub fn flight_state(t_s: f64, regions: usize) -> FlightState {
    let speed = ACCEL_M_S2 * t_s;
    FlightState {
        t_s,
        speed_m_s: speed,
        accel_m_s2: ACCEL_M_S2,
        mach: speed / SOUND_M_S,
        altitude_m: 1000.0 + 10.0 * t_s,
        distance_m: 0.5 * ACCEL_M_S2 * t_s * t_s,
        speed_of_sound_m_s: SOUND_M_S,
        fuel_kg_m: (0..regions)
            .map(|r| (250.8 - 8.4 * t_s * (r + 1) as f64).max(0.0))
            .collect(),
        thermal_weights: vec![(speed / SOUND_M_S / 2.0).min(1.0)],
        walls: Vec::new(),
    }
}

/// g(t).
pub fn log_growth(t_s: f64) -> f64 {
    GROWTH_1_S * t_s
}

/// G(t) of the synthetic flight: above g, as the worst case is.
pub fn worst_case_log_growth(t_s: f64) -> f64 {
    1.5 * GROWTH_1_S * t_s + 0.25
}

/// f of mode m (1-based) at t (Hz).
pub fn frequency_hz(mode: usize, t_s: f64) -> f64 {
    40.0 * (mode * mode) as f64 * (1.0 - 0.05 * t_s)
}

pub fn q(t_s: f64) -> Vec<f64> {
    (1..=MODES)
        .map(|j| (2.0 * std::f64::consts::PI * frequency_hz(j, 0.0) * t_s).cos() / j as f64)
        .collect()
}

pub fn q_dot(t_s: f64) -> Vec<f64> {
    (1..=MODES)
        .map(|j| {
            let w = 2.0 * std::f64::consts::PI * frequency_hz(j, 0.0);
            -w * (w * t_s).sin() / j as f64
        })
        .collect()
}

pub fn temperature_k(x_m: &[f64], mach: f64) -> Vec<f64> {
    x_m.iter()
        .map(|x| 293.15 + 100.0 * mach * (0.2 + x / 8.0))
        .collect()
}

pub fn tracked_modes(t_s: f64) -> Vec<TrackedMode> {
    (1..=MODES)
        .map(|m| {
            let mut shape = DVector::from_element(MODES, C64::new(0.0, 0.0));
            shape[m - 1] = C64::new(0.0, 1.0); // a phase the recorder must rotate away
            if m < MODES {
                shape[m] = C64::new(0.0, 0.1);
            }
            let f = frequency_hz(m, t_s);
            TrackedMode {
                mode: m,
                kind: ModeKind::Elastic,
                diagonal_hz: 1.01 * f,
                undamped_hz: 0.99 * f,
                frequency_hz: f,
                growth_rate_1_s: 0.01 * m as f64 * t_s,
                damping_ratio: -0.001 * m as f64 * t_s,
                match_quality: 1.0 - 1e-4 * t_s,
                shape,
            }
        })
        .collect()
}

pub fn k_diagonal(t_s: f64) -> Vec<f64> {
    (1..=MODES)
        .map(|j| 1e8 * (j * j) as f64 * (1.0 - 0.1 * t_s))
        .collect()
}

pub fn m_diagonal() -> Vec<f64> {
    (1..=MODES).map(|j| 3000.0 + j as f64).collect()
}

/// The events of the flight, in time order.
pub fn events(t_end_s: f64) -> Vec<RunEvent> {
    let mut events = Vec::new();
    let mut push = |t_s: f64, kind: EventKind, message: &str| {
        if t_s <= t_end_s {
            events.push(RunEvent {
                t_s,
                mach: ACCEL_M_S2 * t_s / SOUND_M_S,
                speed_m_s: ACCEL_M_S2 * t_s,
                kind,
                message: message.to_owned(),
            });
        }
    };
    push(0.9, EventKind::FrozenPrediction, "∫σ dt reached ln 1000");
    push(1.0, EventKind::Onset, "g reached ln 1000");
    push(SOUND_M_S / ACCEL_M_S2, EventKind::MachMilestone, "Mach 1");
    events
}

/// What the loop would call, in time order: response samples, tracking instants between them,
/// events at their times, then finish with a small summary.
pub fn drive(observer: &mut dyn FlightObserver, flight: &Synthetic) -> Result<(), ObserverError> {
    observer.start(&flight.context())?;
    let regions = flight.fuel_regions.len();
    let events = events(flight.t_end_s);
    let mut next_event = 0;
    let per_tracking = (RESPONSE_RATE_HZ / TRACKING_RATE_HZ).round() as u64;
    let m_diagonal = m_diagonal();
    for index in 0..flight.response_samples() {
        let t_s = index as f64 / RESPONSE_RATE_HZ;
        while next_event < events.len() && events[next_event].t_s <= t_s {
            observer.event(&events[next_event])?;
            next_event += 1;
        }
        let state = flight_state(t_s, regions);
        let temperature = temperature_k(&flight.temperature_x_m, state.mach);
        let (q, q_dot) = (q(t_s), q_dot(t_s));
        observer.response(&ResponseSample {
            t_s,
            index,
            flight: &state,
            q: &q,
            q_dot: &q_dot,
            log_growth: log_growth(t_s),
            growth_rate_1_s: GROWTH_1_S,
            worst_case_log_growth: Some(worst_case_log_growth(t_s)),
            temperature_k: &temperature,
            loads: loads(t_s),
        })?;
        if index % per_tracking == 0 {
            let tracking_index = index / per_tracking;
            let modes = tracked_modes(t_s);
            let k = k_diagonal(t_s);
            observer.modes(&ModesSample {
                t_s: tracking_index as f64 / TRACKING_RATE_HZ,
                index: tracking_index,
                flight: &state,
                modes: &modes,
                k_diagonal: &k,
                m_diagonal: &m_diagonal,
                frozen_log_growth: 0.0,
            })?;
        }
    }
    observer.finish(&summary(flight.t_end_s))
}

/// The venv with the Python readers, from `HYPERBEAM_VENV`. None (with a note) when unset
/// locally; a panic when unset under CI, so CI cannot skip these checks silently.
pub fn venv() -> Option<std::path::PathBuf> {
    match std::env::var_os("HYPERBEAM_VENV") {
        Some(dir) => Some(std::path::PathBuf::from(dir)),
        None if std::env::var_os("CI").is_some() => panic!(
            "HYPERBEAM_VENV is not set but CI is: point it at a venv made with \
             `python3 -m venv VENV && VENV/bin/pip install -r .ci/python-requirements.txt`"
        ),
        None => {
            eprintln!(
                "note: HYPERBEAM_VENV not set; skipping the independent-reader checks \
                 (python3 -m venv VENV && VENV/bin/pip install -r .ci/python-requirements.txt)"
            );
            None
        }
    }
}

/// The synthetic run's summary: completed at `t_end_s`, onset at 1 s.
pub fn summary(t_end_s: f64) -> RunSummary {
    let mut summary = RunSummary::new(&AnalysisConfig::default(), t_end_s);
    summary.t_end_s = t_end_s;
    summary.onset = Some(FlightInstant {
        time_s: 1.0,
        mach: ACCEL_M_S2 / SOUND_M_S,
        speed_m_s: ACCEL_M_S2,
    });
    summary
}
