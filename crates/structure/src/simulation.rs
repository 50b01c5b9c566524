//! The flight loop: integrate M(t)q̈ + C(t)q̇ + K(t)q = 0 along a flight (DESIGN.md §5).
//!
//! The state is normalised: z = [Ω₀∘q, q̇] with Ω₀ⱼ = √(Kⱼⱼ/Mⱼⱼ) at t = 0, so ż = A_z(t)z with
//!
//! A_z = [[0, diag Ω₀], [−M⁻¹K·diag(1/Ω₀), −M⁻¹C]],
//!
//! whose entries are frequencies, not their squares. After every step z is rescaled to ‖z‖ = 1
//! and the log-amplification g(t) = ln(‖z(t)‖/‖z(0)‖) accumulates the scale, so a flight that
//! grows by e³⁰⁰⁰ stays finite.
//!
//! Two integrators:
//! - **fast** (default): fourth-order Magnus with two Gauss points c₁,₂ = ½ ∓ √3/6,
//!   Ω = (h/2)(A₁ + A₂) + (√3/12)h²[A₂, A₁], z ← exp(Ω)z. The exponential is exact for a frozen
//!   A, so the step is limited by how fast A changes, not by the highest modal frequency. Local
//!   error estimate: the commutator term is the difference to the second-order Magnus method on
//!   the same points, e ≈ ‖(√3/12)h²[A₂, A₁]z‖; each output interval is cut into k equal steps
//!   with k doubled while e > `fast_tolerance` (k halves again when e < tol/64).
//! - **reference**: ode_solvers' Dop853 with rtol/atol, integrated output interval by output
//!   interval (ode_solvers stores every step, so memory stays bounded only this way); `solout`
//!   stops the solver on a non-finite state.
//!
//! Both integrate between flight breakpoints (acceleration steps, burnouts), which land exactly
//! on step ends. Frozen-time modes are tracked at `tracking_rate_hz` on their own integer clock.

use crate::assembly::{LoadState, StructuralModel, SystemMatrices};
use crate::error::StructureError;
use crate::expm::{Expm, gemm_small};
use crate::fault::{FaultKind, InjectedFault};
use crate::modal::analyze;
use crate::observer::{
    EventKind, FlightEvent, FlightObserver, ModesSample, ResponseSample, RunContext,
};
use crate::tracking::ModeTracker;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use trajectory::{Flight, FlightIntegrator, FlightState};

/// Which time integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// Fourth-order Magnus with exact exponentials.
    #[default]
    Fast,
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

/// The `[analysis]` settings of the time loop.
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
    /// `[analysis.recording]`: sampling options of the recorders, passed through untouched
    /// (the structure knows no file format; the `recorder` crate validates them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recording: Option<toml::Table>,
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
            recording: None,
        }
    }
}

/// Largest number of elastic modes.
pub const MAX_MODES: usize = 60;

impl AnalysisConfig {
    /// Range checks; `file` names the scenario in messages.
    pub fn validate(&self, file: &std::path::Path) -> Result<(), StructureError> {
        let bad = |key: &str, value: String, expected: &str| {
            Err(StructureError::invalid(
                file,
                format!("analysis.{key}"),
                value,
                expected,
            ))
        };
        if !(1..=MAX_MODES).contains(&self.modes) {
            return bad(
                "modes",
                self.modes.to_string(),
                "must be an integer in 1..=60",
            );
        }
        for (key, value) in [
            ("tracking_rate_hz", self.tracking_rate_hz),
            ("response_rate_hz", self.response_rate_hz),
        ] {
            if !(value.is_finite() && (1.0..=1e6).contains(&value)) {
                return bad(key, value.to_string(), "must be in [1, 1e6] Hz");
            }
        }
        if !(self.onset_threshold.is_finite() && self.onset_threshold > 1.0) {
            return bad(
                "onset_threshold",
                self.onset_threshold.to_string(),
                "must be a finite number > 1",
            );
        }
        if !(self.initial_amplitude.is_finite() && self.initial_amplitude > 0.0) {
            return bad(
                "initial_amplitude",
                self.initial_amplitude.to_string(),
                "must be a finite number > 0",
            );
        }
        for (key, value) in [
            ("fast_tolerance", self.fast_tolerance),
            ("reference_rtol", self.reference_rtol),
            ("reference_atol", self.reference_atol),
        ] {
            if !(value.is_finite() && value > 0.0 && value < 1.0) {
                return bad(key, value.to_string(), "must be in (0, 1)");
            }
        }
        if !(self.growth_window_periods.is_finite() && self.growth_window_periods > 0.0) {
            return bad(
                "growth_window_periods",
                self.growth_window_periods.to_string(),
                "must be > 0",
            );
        }
        Ok(())
    }
}

/// A time with the flight's speed and Mach then.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Instant {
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

/// The outcome of a run (`summary.json`).
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// How it ended.
    pub status: RunStatus,
    /// Why it failed, if it did.
    pub error: Option<String>,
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
    pub onset: Option<Instant>,
    /// First t with ∫₀ᵗ maxⱼ σⱼ dt ≥ ln(threshold) (frozen-time prediction).
    pub frozen_prediction: Option<Instant>,
    /// First tracking instant where M⁻¹K has a real eigenvalue ≤ 0.
    pub divergence: Option<Instant>,
    /// First tracking instant where K(1,1) ≤ 0 (the paper's critical speed).
    pub stiffness_critical: Option<Instant>,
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
    /// Wall-clock time of the run (s): the one field that differs between identical runs.
    pub wall_s: f64,
}

/// Inputs of a run.
pub struct Simulation<'a> {
    /// The structure.
    pub model: &'a StructuralModel,
    /// The flight.
    pub flight: &'a Flight,
    /// Settings.
    pub config: &'a AnalysisConfig,
    /// Scenario name and text, for the observers.
    pub scenario_name: &'a str,
    /// Scenario text.
    pub scenario_toml: &'a str,
    /// A forced failure, for testing the failure paths (None in normal runs).
    pub fault: Option<InjectedFault>,
}

/// Number of x points at which the temperature field is given to observers.
pub const TEMPERATURE_POINTS: usize = 101;

/// The evolving state of the loop: normalised z, log-amplification, clocks.
struct Response {
    z: DVector<f64>,
    log_growth: f64,
}

/// Everything that turns a time into a state matrix.
struct Plant<'a> {
    model: &'a StructuralModel,
    trajectory: FlightIntegrator,
    omega0: DVector<f64>,
    matrices: SystemMatrices,
    load: LoadState,
    rigid: usize,
    fault: Option<InjectedFault>,
    /// M⁻¹[K C] (n×2n), reused.
    solved: DMatrix<f64>,
}

impl Plant<'_> {
    fn flight_state(&mut self, t: f64) -> Result<FlightState, StructureError> {
        self.trajectory
            .state_at(t)
            .map_err(|e| StructureError::State {
                t_s: t,
                message: e.to_string(),
            })
    }

    fn load_from(&mut self, f: &FlightState) {
        self.load.speed_m_s = f.speed_m_s;
        self.load.accel_m_s2 = f.accel_m_s2;
        self.load.fuel_kg_m.clone_from(&f.fuel_kg_m);
        self.load.thermal_weights.clone_from(&f.thermal_weights);
    }

    /// A_z(t) (see the module docs) into `a` (2n×2n).
    fn state_matrix(&mut self, t: f64, a: &mut DMatrix<f64>) -> Result<(), StructureError> {
        let f = self.flight_state(t)?;
        self.load_from(&f);
        self.model.assemble_into(&self.load, &mut self.matrices);
        let n = self.omega0.len();
        if InjectedFault::hits(self.fault.as_ref(), FaultKind::NonFinite, t) {
            self.matrices.stiffness[(n - 1, n - 1)] = f64::NAN;
        }
        self.check_finite(t)?;
        let chol =
            self.matrices
                .mass
                .clone()
                .cholesky()
                .ok_or_else(|| StructureError::Numerical {
                    t_s: t,
                    message: format!(
                        "mass matrix not positive definite (Mach {:.3}, fuel {:?} kg/m)",
                        f.mach, f.fuel_kg_m
                    ),
                })?;
        // M⁻¹[K C] in one solve, in place.
        self.solved
            .view_mut((0, 0), (n, n))
            .copy_from(&self.matrices.stiffness);
        self.solved
            .view_mut((0, n), (n, n))
            .copy_from(&self.matrices.damping);
        chol.solve_mut(&mut self.solved);
        a.fill(0.0);
        for j in 0..n {
            a[(j, n + j)] = self.omega0[j];
            let scale = -1.0 / self.omega0[j];
            for i in 0..n {
                a[(n + i, j)] = self.solved[(i, j)] * scale;
                a[(n + i, n + j)] = -self.solved[(i, n + j)];
            }
        }
        if InjectedFault::hits(self.fault.as_ref(), FaultKind::Stiff, t) {
            *a *= 1e15;
        }
        Ok(())
    }

    /// Every entry of M, C, K finite, or an error naming the entry and its basis functions.
    fn check_finite(&self, t: f64) -> Result<(), StructureError> {
        let m = &self.matrices;
        for (name, matrix) in [("M", &m.mass), ("C", &m.damping), ("K", &m.stiffness)] {
            if let Some(index) = matrix.iter().position(|x| !x.is_finite()) {
                let (i, j) = (index % matrix.nrows(), index / matrix.nrows());
                let functions = if i == j {
                    basis_function_label(i, self.rigid)
                } else {
                    format!(
                        "{} and {}",
                        basis_function_label(i, self.rigid),
                        basis_function_label(j, self.rigid)
                    )
                };
                return Err(StructureError::Numerical {
                    t_s: t,
                    message: format!(
                        "{name}({},{}) = {} ({functions}) in the time integration",
                        i + 1,
                        j + 1,
                        matrix[(i, j)]
                    ),
                });
            }
        }
        Ok(())
    }

    /// `e` with the flight state at its time attached (when that state can be computed).
    fn with_flight_state(&mut self, e: StructureError) -> StructureError {
        let StructureError::Numerical { t_s, .. } = e else {
            return e;
        };
        match self.flight_state(t_s) {
            Ok(f) => with_state(e, &f),
            Err(_) => e,
        }
    }
}

/// "elastic mode 3" or "rigid function 1": basis function `j` (0-based) in words.
fn basis_function_label(j: usize, rigid: usize) -> String {
    if j < rigid {
        format!("rigid function {}", j + 1)
    } else {
        format!("elastic mode {}", j - rigid + 1)
    }
}

/// Component `i` (0-based) of z = [Ω₀∘q, q̇] in words.
fn state_component_label(i: usize, n: usize, rigid: usize) -> String {
    if i < n {
        format!("displacement of {}", basis_function_label(i, rigid))
    } else {
        format!("velocity of {}", basis_function_label(i - n, rigid))
    }
}

/// The fast integrator's state between output intervals: steps per interval, tolerance, and the
/// buffers of the Magnus steps (2n×2n), reused from step to step.
struct MagnusWork {
    substeps: u64,
    tolerance: f64,
    a1: DMatrix<f64>,
    a2: DMatrix<f64>,
    commutator: DMatrix<f64>,
    omega: DMatrix<f64>,
    expm: Expm,
    error: DVector<f64>,
    z: DVector<f64>,
    z_next: DVector<f64>,
}

impl MagnusWork {
    fn new(size: usize, tolerance: f64) -> Self {
        let matrix = || DMatrix::zeros(size, size);
        Self {
            substeps: 1,
            tolerance,
            a1: matrix(),
            a2: matrix(),
            commutator: matrix(),
            omega: matrix(),
            expm: Expm::new(size),
            error: DVector::zeros(size),
            z: DVector::zeros(size),
            z_next: DVector::zeros(size),
        }
    }
}

/// The local error estimate of one Magnus step and the z component where it is largest.
struct StepError {
    error: f64,
    worst_component: usize,
}

/// Fourth-order Magnus step over [t, t + h] from `work.z`; when the error estimate is within
/// `tolerance` the new state is left in `work.z_next` and `accepted` is true. The exponential
/// is skipped otherwise (the interval is redone with smaller steps anyway).
fn magnus_step(
    plant: &mut Plant<'_>,
    work: &mut MagnusWork,
    t: f64,
    h: f64,
) -> Result<(StepError, bool), StructureError> {
    let c = 3f64.sqrt() / 6.0;
    plant.state_matrix(t + (0.5 - c) * h, &mut work.a1)?;
    plant.state_matrix(t + (0.5 + c) * h, &mut work.a2)?;
    let scale = 3f64.sqrt() / 12.0 * h * h;
    gemm_small(&mut work.commutator, scale, &work.a2, &work.a1, 0.0);
    gemm_small(&mut work.commutator, -scale, &work.a1, &work.a2, 1.0);
    work.error.gemv(1.0, &work.commutator, &work.z, 0.0);
    let step = StepError {
        error: work.error.norm(),
        worst_component: work.error.iamax(),
    };
    if !step.error.is_finite() {
        return Err(StructureError::Numerical {
            t_s: t,
            message: format!(
                "fast integrator: error estimate is {} (largest in the {})",
                step.error,
                state_component_label(step.worst_component, plant.omega0.len(), plant.rigid)
            ),
        });
    }
    if step.error > work.tolerance {
        return Ok((step, false));
    }
    work.omega.copy_from(&work.commutator);
    work.omega
        .zip_zip_apply(&work.a1, &work.a2, |o, a1, a2| *o += 0.5 * h * (a1 + a2));
    work.expm
        .apply(&work.omega, &work.z, &mut work.z_next)
        .ok_or_else(|| StructureError::Numerical {
            t_s: t,
            message: "fast integrator: the Padé denominator of exp(Ω) is singular".into(),
        })?;
    Ok((step, true))
}

/// The ode_solvers system of the reference integrator.
struct ReferenceSystem<'p, 'q, 'a> {
    plant: &'p std::cell::RefCell<&'q mut Plant<'a>>,
    failure: &'p std::cell::RefCell<Option<StructureError>>,
    /// A_z buffer.
    a: std::cell::RefCell<DMatrix<f64>>,
}

impl ode_solvers::System<f64, DVector<f64>> for ReferenceSystem<'_, '_, '_> {
    fn system(&self, t: f64, z: &DVector<f64>, dz: &mut DVector<f64>) {
        let mut a = self.a.borrow_mut();
        match self.plant.borrow_mut().state_matrix(t, &mut a) {
            Ok(()) => dz.gemv(1.0, &a, z, 0.0),
            Err(e) => {
                dz.fill(f64::NAN);
                self.failure.borrow_mut().get_or_insert(e);
            }
        }
    }

    fn solout(&mut self, _t: f64, z: &DVector<f64>, _dz: &DVector<f64>) -> bool {
        z.iter().any(|x| !x.is_finite()) || self.failure.borrow().is_some()
    }
}

impl Simulation<'_> {
    /// Run the flight to its end (or until `cancel` is set), calling `observer` along the way.
    /// Failures end the run with status `failed`; the observer's `finish` is always called.
    pub fn run(&self, observer: &mut dyn FlightObserver, cancel: &AtomicBool) -> RunSummary {
        let clock = std::time::Instant::now();
        let mut summary = RunSummary {
            status: RunStatus::Completed,
            error: None,
            integrator: self.config.integrator,
            modes: self.config.modes,
            t_planned_s: self.flight.t_end_s(),
            t_end_s: 0.0,
            mach_end: 0.0,
            final_log_growth: 0.0,
            onset_log_threshold: self.config.onset_threshold.ln(),
            onset: None,
            frozen_prediction: None,
            divergence: None,
            stiffness_critical: None,
            frozen_log_growth: 0.0,
            max_finite_time_growth_rate_1_s: 0.0,
            steps: 0,
            rejected_steps: 0,
            tracking_instants: 0,
            wall_s: 0.0,
        };
        if let Err(e) = self.run_inner(observer, cancel, &mut summary) {
            summary.status = RunStatus::Failed;
            summary.error = Some(e.to_string());
        }
        summary.wall_s = clock.elapsed().as_secs_f64();
        // Recordings hold no wall-clock data (determinism): the observers get the summary
        // without `wall_s`.
        let mut value = serde_json::to_value(&summary).unwrap_or(serde_json::Value::Null);
        if let Some(map) = value.as_object_mut() {
            map.remove("wall_s");
        }
        if let Err(e) = observer.finish(&value) {
            if summary.status == RunStatus::Completed {
                summary.status = RunStatus::Failed;
            }
            summary
                .error
                .get_or_insert(format!("recorder failed to finish: {e}"));
        }
        summary
    }

    fn run_inner(
        &self,
        observer: &mut dyn FlightObserver,
        cancel: &AtomicBool,
        summary: &mut RunSummary,
    ) -> Result<(), StructureError> {
        let model = self.model;
        let config = self.config;
        let n = model.dof();
        let rigid = model.basis().rigid_count();
        let t_end = self.flight.t_end_s();
        let observer_error =
            |t_s: f64, e: crate::observer::ObserverError| StructureError::Numerical {
                t_s,
                message: format!("observer failed: {e}"),
            };

        // Ω₀ from the rest state at t = 0 where Kⱼⱼ ≤ 0; rigid functions take the lowest positive.
        let mut trajectory = self.flight.integrator();
        let f0 = trajectory
            .state_at(0.0)
            .map_err(|e| StructureError::State {
                t_s: 0.0,
                message: e.to_string(),
            })?;
        let mut load = LoadState::from_flight(&f0);
        let at_start = model.assemble(&load);
        load.speed_m_s = 0.0;
        load.accel_m_s2 = 0.0;
        let at_rest = model.assemble(&load);
        let mut omega0 = DVector::from_fn(n, |j, _| {
            let k = at_start.stiffness[(j, j)];
            let k = if k > 0.0 {
                k
            } else {
                at_rest.stiffness[(j, j)]
            };
            if k > 0.0 {
                (k / at_start.mass[(j, j)]).sqrt()
            } else {
                0.0
            }
        });
        let lowest = omega0
            .iter()
            .copied()
            .filter(|&w| w > 0.0)
            .fold(f64::INFINITY, f64::min);
        let lowest = if lowest.is_finite() { lowest } else { 1.0 };
        omega0
            .iter_mut()
            .filter(|w| **w <= 0.0)
            .for_each(|w| *w = lowest);
        let growth_window_s = config.growth_window_periods * std::f64::consts::TAU / lowest;

        let mut z = match &config.initial_state {
            InitialState::Uniform => {
                let mut z = DVector::zeros(2 * n);
                z.rows_mut(0, n).fill(1.0);
                z
            }
            InitialState::Mode { mode } => {
                if !(1..=n).contains(mode) {
                    return Err(StructureError::State {
                        t_s: 0.0,
                        message: format!(
                            "analysis.initial_state.mode = {mode}: must be in 1..={n}"
                        ),
                    });
                }
                let mut z = DVector::zeros(2 * n);
                z[mode - 1] = 1.0;
                z
            }
            InitialState::Vector { z_q, q_dot } => {
                if z_q.len() != n || q_dot.len() != n {
                    return Err(StructureError::State {
                        t_s: 0.0,
                        message: format!(
                            "analysis.initial_state: z_q and q_dot need {n} entries each"
                        ),
                    });
                }
                DVector::from_iterator(2 * n, z_q.iter().chain(q_dot).copied())
            }
        };
        let norm0 = z.norm();
        if !(norm0.is_finite() && norm0 > 0.0) {
            return Err(StructureError::State {
                t_s: 0.0,
                message: "analysis.initial_state is zero".into(),
            });
        }
        z /= norm0;
        let mut response = Response { z, log_growth: 0.0 };

        let l = model.vehicle().length_m();
        let temperature_x: Vec<f64> = (0..TEMPERATURE_POINTS)
            .map(|i| l * i as f64 / (TEMPERATURE_POINTS - 1) as f64)
            .collect();
        // ΔTₛ at the observers' points, per station: the tables are read once, not per sample.
        let station_delta_t: Vec<Vec<f64>> = self
            .flight
            .stations()
            .iter()
            .map(|s| temperature_x.iter().map(|x| s.delta_t_k(x / l)).collect())
            .collect();
        let region_names: Vec<String> = self.flight.region_names().to_vec();
        observer
            .start(&RunContext {
                scenario_name: self.scenario_name,
                scenario_toml: self.scenario_toml,
                vehicle: model.vehicle(),
                basis: model.basis(),
                fuel_regions: &region_names,
                temperature_x_m: &temperature_x,
                t_end_s: t_end,
                response_rate_hz: config.response_rate_hz,
                tracking_rate_hz: config.tracking_rate_hz,
            })
            .map_err(|e| observer_error(0.0, e))?;

        let mut plant = Plant {
            model,
            trajectory,
            omega0,
            matrices: SystemMatrices::zeros(n),
            load: LoadState::default(),
            rigid,
            fault: self.fault,
            solved: DMatrix::zeros(n, 2 * n),
        };
        let mut magnus = MagnusWork::new(2 * n, config.fast_tolerance);
        let (tracking_sender, tracking) = std::sync::mpsc::sync_channel(256);
        let log_threshold = config.onset_threshold.ln();

        // Breakpoints of the flight, strictly inside (0, t_end).
        let mut breakpoints: Vec<f64> = self
            .flight
            .events()
            .iter()
            .map(|e| e.t_s)
            .filter(|&t| t > 0.0 && t < t_end)
            .collect();
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        let mut pending_events: VecDeque<FlightEvent> = VecDeque::new();
        for e in self.flight.events() {
            if let trajectory::FlightEventKind::Burnout { region } = &e.kind
                && e.t_s <= t_end
            {
                pending_events.push_back(FlightEvent {
                    t_s: e.t_s,
                    mach: f64::NAN,
                    speed_m_s: f64::NAN,
                    kind: EventKind::Burnout,
                    message: format!("fuel region `{region}` burnt out"),
                });
            }
        }

        let output_dt = 1.0 / config.response_rate_hz;
        let tracking_dt = 1.0 / config.tracking_rate_hz;
        let output_count = (t_end * config.response_rate_hz).ceil() as u64;
        let tracking_count = (t_end * config.tracking_rate_hz).floor() as u64;
        let output_time = |k: u64| ((k as f64) * output_dt).min(t_end);
        let mut next_tracking: u64 = 0;
        let mut frozen_integral = 0.0;
        let mut previous_sigma: Option<(f64, f64, f64, f64)> = None;
        let mut last_mach_floor = f0.mach.floor();
        let mut growth_history: VecDeque<(f64, f64)> = VecDeque::new();
        let mut h_reference = output_dt / 16.0;

        let emit = |observer: &mut dyn FlightObserver, event: FlightEvent| {
            observer
                .event(&event)
                .map_err(|e| observer_error(event.t_s, e))
        };

        let flight = self.flight;
        std::thread::scope(|scope| {
            // Owned by this closure: dropped on every exit path before the scope joins the
            // tracking thread, which then stops at its next send.
            let tracking = tracking;
            scope.spawn(move || {
                produce_tracking(
                    model,
                    flight,
                    tracking_count,
                    tracking_dt,
                    self.fault,
                    tracking_sender,
                )
            });
            for k in 0..=output_count {
                let t_k = output_time(k);
                // 1. Frozen-time tracking instants up to t_k (computed ahead on the other core).
                while next_tracking <= tracking_count
                    && (next_tracking as f64) * tracking_dt <= t_k + 1e-12
                {
                    let instant_m = match tracking.recv() {
                        Ok(result) => result?,
                        Err(_) => {
                            return Err(StructureError::Numerical {
                                t_s: t_k,
                                message: "frozen-time tracking thread stopped".into(),
                            });
                        }
                    };
                    let TrackingInstant {
                        index,
                        t_s: t_m,
                        flight: f,
                        frozen,
                        tracked,
                    } = instant_m;
                    debug_assert_eq!(index, next_tracking);
                    summary.tracking_instants += 1;
                    let sigma = frozen.max_growth_rate_1_s();
                    if let Some((t_prev, s_prev, mach_prev, speed_prev)) = previous_sigma {
                        let before = frozen_integral;
                        frozen_integral += 0.5 * (sigma + s_prev) * (t_m - t_prev);
                        if summary.frozen_prediction.is_none() && frozen_integral >= log_threshold {
                            // Trapezoid rule between instants; Mach and speed interpolated linearly.
                            let frac = (log_threshold - before) / (frozen_integral - before);
                            let t_hit = t_prev + frac * (t_m - t_prev);
                            let hit = Instant {
                                time_s: t_hit,
                                mach: mach_prev + frac * (f.mach - mach_prev),
                                speed_m_s: speed_prev + frac * (f.speed_m_s - speed_prev),
                            };
                            summary.frozen_prediction = Some(hit);
                            emit(
                                observer,
                                FlightEvent {
                                    t_s: t_hit,
                                    mach: hit.mach,
                                    speed_m_s: hit.speed_m_s,
                                    kind: EventKind::FrozenPrediction,
                                    message: format!(
                                        "frozen-time prediction: integral of max sigma reached ln({}) = {log_threshold:.3}",
                                        config.onset_threshold
                                    ),
                                },
                            )?;
                        }
                    }
                    previous_sigma = Some((t_m, sigma, f.mach, f.speed_m_s));
                    let k11 = frozen.k_diagonal[rigid];
                    if summary.stiffness_critical.is_none() && k11 <= 0.0 {
                        summary.stiffness_critical = Some(Instant {
                            time_s: t_m,
                            mach: f.mach,
                            speed_m_s: f.speed_m_s,
                        });
                        emit(
                            observer,
                            event_at(
                                EventKind::StiffnessCritical,
                                &f,
                                t_m,
                                format!(
                                    "K(1,1) = {k11:.4e} <= 0: the paper's critical speed (Mach {:.3})",
                                    f.mach
                                ),
                            ),
                        )?;
                    }
                    if summary.divergence.is_none() && frozen.is_divergent() {
                        summary.divergence = Some(Instant {
                            time_s: t_m,
                            mach: f.mach,
                            speed_m_s: f.speed_m_s,
                        });
                        emit(
                            observer,
                            event_at(
                                EventKind::Divergence,
                                &f,
                                t_m,
                                format!(
                                    "M^-1 K has a real eigenvalue <= 0: static divergence (Mach {:.3})",
                                    f.mach
                                ),
                            ),
                        )?;
                    }
                    observer
                        .modes(&ModesSample {
                            t_s: t_m,
                            index: next_tracking,
                            flight: &f,
                            modes: &tracked,
                            k_diagonal: &frozen.k_diagonal,
                            m_diagonal: &frozen.m_diagonal,
                        })
                        .map_err(|e| observer_error(t_m, e))?;
                    next_tracking += 1;
                }

                // 2. The response sample at t_k.
                let f = plant.flight_state(t_k)?;
                while pending_events.front().is_some_and(|e| e.t_s <= t_k) {
                    if let Some(mut e) = pending_events.pop_front() {
                        let at = plant.flight_state(e.t_s)?;
                        e.mach = at.mach;
                        e.speed_m_s = at.speed_m_s;
                        emit(observer, e)?;
                    }
                }
                if f.mach.floor() > last_mach_floor {
                    last_mach_floor = f.mach.floor();
                    emit(
                        observer,
                        event_at(
                            EventKind::MachMilestone,
                            &f,
                            t_k,
                            format!("Mach {last_mach_floor:.0} passed"),
                        ),
                    )?;
                }
                growth_history.push_back((t_k, response.log_growth));
                while growth_history.len() > 2 && t_k - growth_history[1].0 >= growth_window_s {
                    growth_history.pop_front();
                }
                let growth_rate = match (growth_history.front(), growth_history.back()) {
                    (Some(&(t0, g0)), Some(&(t1, g1))) if t1 > t0 => (g1 - g0) / (t1 - t0),
                    _ => 0.0,
                };
                if t_k - growth_history[0].0 >= 0.999 * growth_window_s {
                    summary.max_finite_time_growth_rate_1_s =
                        summary.max_finite_time_growth_rate_1_s.max(growth_rate);
                }
                let (q, q_dot): (Vec<f64>, Vec<f64>) = (
                    (0..n)
                        .map(|j| response.z[j] / plant.omega0[j] * config.initial_amplitude)
                        .collect(),
                    (0..n)
                        .map(|j| response.z[n + j] * config.initial_amplitude)
                        .collect(),
                );
                // T(x) = T_ref + Σₛ wₛ ΔTₛ(x), as Flight::temperature_k sums it.
                let temperature: Vec<f64> = (0..TEMPERATURE_POINTS)
                    .map(|i| {
                        trajectory::T_REF_K
                            + f.thermal_weights
                                .iter()
                                .zip(&station_delta_t)
                                .map(|(w, d)| w * d[i])
                                .sum::<f64>()
                    })
                    .collect();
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
                    .map_err(|e| observer_error(t_k, e))?;
                summary.t_end_s = t_k;
                summary.mach_end = f.mach;
                summary.final_log_growth = response.log_growth;
                if k == output_count || cancel.load(Ordering::Relaxed) {
                    if k < output_count {
                        summary.status = RunStatus::Interrupted;
                    }
                    break;
                }

                // 3. Integrate to the next output time, split at flight breakpoints.
                let t_next = output_time(k + 1);
                let mut pieces = vec![t_k];
                pieces.extend(
                    breakpoints
                        .iter()
                        .copied()
                        .filter(|&b| b > t_k && b < t_next),
                );
                pieces.push(t_next);
                for piece in pieces.windows(2) {
                    let (a, b) = (piece[0], piece[1]);
                    let g_before = response.log_growth;
                    let integrated = match config.integrator {
                        IntegratorKind::Fast => {
                            fast_interval(&mut plant, &mut magnus, a, b, &mut response, summary)
                        }
                        IntegratorKind::Reference => reference_interval(
                            &mut plant,
                            a,
                            b,
                            &mut response,
                            &mut h_reference,
                            config,
                            summary,
                        ),
                    };
                    integrated.map_err(|e| plant.with_flight_state(e))?;
                    if summary.onset.is_none() && response.log_growth >= log_threshold {
                        // g is smooth on the scale of a step: interpolate linearly in the piece.
                        let frac = (log_threshold - g_before) / (response.log_growth - g_before);
                        let t_hit = a + frac.clamp(0.0, 1.0) * (b - a);
                        let at = plant.flight_state(t_hit)?;
                        summary.onset = Some(Instant {
                            time_s: t_hit,
                            mach: at.mach,
                            speed_m_s: at.speed_m_s,
                        });
                        emit(
                            observer,
                            event_at(
                                EventKind::Onset,
                                &at,
                                t_hit,
                                format!(
                                    "instability onset: amplitude grew by {} (g = {log_threshold:.3})",
                                    config.onset_threshold
                                ),
                            ),
                        )?;
                    }
                }
                plant.trajectory.forget_before(t_k);
            }
            summary.frozen_log_growth = frozen_integral;
            Ok(())
        })
    }
}

/// One frozen-time analysis, computed ahead by the tracking thread.
struct TrackingInstant {
    index: u64,
    t_s: f64,
    flight: FlightState,
    frozen: crate::modal::FrozenModes,
    tracked: Vec<crate::observer::TrackedMode>,
}

/// The tracking thread: frozen-time analyses at t = m/rate, in order, into a bounded channel
/// (so it runs at most 256 instants ahead; it stops when the receiver is gone).
fn produce_tracking(
    model: &StructuralModel,
    flight: &Flight,
    count: u64,
    dt: f64,
    fault: Option<InjectedFault>,
    sender: std::sync::mpsc::SyncSender<Result<TrackingInstant, StructureError>>,
) {
    let (rigid, t_end) = (model.basis().rigid_count(), flight.t_end_s());
    let mut trajectory = flight.integrator();
    let mut tracker = ModeTracker::new();
    let mut matrices = SystemMatrices::zeros(model.dof());
    for index in 0..=count {
        let t_s = ((index as f64) * dt).min(t_end);
        let result = (|| {
            let f = trajectory
                .state_at(t_s)
                .map_err(|e| StructureError::State {
                    t_s,
                    message: e.to_string(),
                })?;
            trajectory.forget_before(t_s);
            model.check_thermal(t_s, &f.thermal_weights)?;
            model.assemble_into(&LoadState::from_flight(&f), &mut matrices);
            let frozen = if InjectedFault::hits(fault.as_ref(), FaultKind::EigenSolve, t_s) {
                Err(StructureError::Numerical {
                    t_s,
                    message: format!(
                        "frozen-time analysis: eigen-solve of the {0}x{0} state matrix (all {1} \
                         basis functions) failed (injected fault)",
                        2 * model.dof(),
                        model.dof()
                    ),
                })
            } else {
                analyze(&matrices, rigid, t_s)
            }
            .map_err(|e| with_state(e, &f))?;
            let tracked = tracker.track(&frozen, rigid);
            Ok(TrackingInstant {
                index,
                t_s,
                flight: f,
                frozen,
                tracked,
            })
        })();
        let failed = result.is_err();
        if sender.send(result).is_err() || failed {
            return;
        }
    }
}

/// Attach the flight state to a numerical error.
fn with_state(e: StructureError, f: &FlightState) -> StructureError {
    match e {
        StructureError::Numerical { t_s, message } => StructureError::Numerical {
            t_s,
            message: format!(
                "{message} (v = {:.3} m/s, Mach {:.4}, accel {:.3} m/s2, fuel {:?} kg/m)",
                f.speed_m_s, f.mach, f.accel_m_s2, f.fuel_kg_m
            ),
        },
        other => other,
    }
}

fn event_at(kind: EventKind, f: &FlightState, t_s: f64, message: String) -> FlightEvent {
    FlightEvent {
        t_s,
        mach: f.mach,
        speed_m_s: f.speed_m_s,
        kind,
        message,
    }
}

fn renormalise(response: &mut Response, t: f64) -> Result<(), StructureError> {
    let norm = response.z.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(StructureError::Numerical {
            t_s: t,
            message: format!("state norm became {norm} (non-finite or zero)"),
        });
    }
    response.z /= norm;
    response.log_growth += norm.ln();
    Ok(())
}

/// Most Magnus steps per output interval before the fast integrator gives up (step underflow).
const MAX_SUBSTEPS: u64 = 1 << 20;

/// Fast integrator over [a, b] in `substeps` equal Magnus steps, refined while the error
/// estimate exceeds the tolerance.
fn fast_interval(
    plant: &mut Plant<'_>,
    work: &mut MagnusWork,
    a: f64,
    b: f64,
    response: &mut Response,
    summary: &mut RunSummary,
) -> Result<(), StructureError> {
    loop {
        let (k, tolerance) = (work.substeps, work.tolerance);
        let h = (b - a) / k as f64;
        work.z.copy_from(&response.z);
        let mut log_growth = 0.0;
        let mut worst: f64 = 0.0;
        let mut rejected = None;
        for i in 0..k {
            let t = a + i as f64 * h;
            let (step, accepted) = magnus_step(plant, work, t, h)?;
            worst = worst.max(step.error);
            if !accepted {
                rejected = Some((t, step.error, step.worst_component));
                break;
            }
            let norm = work.z_next.norm();
            if !(norm.is_finite() && norm > 0.0) {
                let component = work.z_next.iter().position(|x| !x.is_finite()).unwrap_or(0);
                return Err(StructureError::Numerical {
                    t_s: t,
                    message: format!(
                        "fast integrator: state norm became {norm} (first bad entry: {})",
                        state_component_label(component, plant.omega0.len(), plant.rigid)
                    ),
                });
            }
            work.z.copy_from(&work.z_next);
            work.z.unscale_mut(norm);
            log_growth += norm.ln();
        }
        if let Some((t, error, component)) = rejected {
            if k < MAX_SUBSTEPS {
                work.substeps = k * 2;
                summary.rejected_steps += k;
                continue;
            }
            return Err(StructureError::Numerical {
                t_s: t,
                message: format!(
                    "fast integrator step-size underflow: error estimate {error:e} > tolerance \
                     {tolerance:e} with h = {h:e} s ({MAX_SUBSTEPS} steps per interval); largest \
                     in the {}",
                    state_component_label(component, plant.omega0.len(), plant.rigid)
                ),
            });
        }
        summary.steps += k;
        response.z.copy_from(&work.z);
        response.log_growth += log_growth;
        if worst < tolerance / 64.0 && k > 1 {
            work.substeps = k / 2;
        }
        return Ok(());
    }
}

/// Reference integrator over [a, b]: one Dop853 run, restarted from the last state.
fn reference_interval(
    plant: &mut Plant<'_>,
    a: f64,
    b: f64,
    response: &mut Response,
    h_start: &mut f64,
    config: &AnalysisConfig,
    summary: &mut RunSummary,
) -> Result<(), StructureError> {
    let plant = std::cell::RefCell::new(plant);
    let failure = std::cell::RefCell::new(None);
    let size = response.z.len();
    let system = ReferenceSystem {
        plant: &plant,
        failure: &failure,
        a: std::cell::RefCell::new(DMatrix::zeros(size, size)),
    };
    let mut solver = ode_solvers::Dop853::from_param(
        system,
        a,
        b,
        b - a,
        response.z.clone(),
        config.reference_rtol,
        config.reference_atol,
        0.9,
        0.0,
        0.333,
        6.0,
        b - a,
        h_start.min(b - a),
        1_000_000,
        u32::MAX, // no stiffness test: the step is bounded by the highest mode by design
        ode_solvers::dop_shared::OutputType::Sparse,
    );
    let stats = solver.integrate();
    let last = solver.y_out().last().cloned();
    let reached = solver.x_out().last().copied().unwrap_or(a);
    let steps_taken = solver.x_out().len().saturating_sub(1).max(1);
    drop(solver);
    if let Some(e) = failure.into_inner() {
        return Err(e);
    }
    let stats = stats.map_err(|e| {
        use ode_solvers::dop_shared::IntegrationError as E;
        let (t_s, what) = match e {
            E::StepSizeUnderflow { x } => (x, "step-size underflow".to_string()),
            E::MaxNumStepReached { x, n_step } => (
                x,
                format!("more than {n_step} steps in one output interval"),
            ),
            E::StiffnessDetected { x } => (x, "stiffness detected".to_string()),
        };
        StructureError::Numerical {
            t_s,
            message: format!("reference integrator (Dop853): {what}"),
        }
    })?;
    summary.steps += stats.accepted_steps as u64;
    summary.rejected_steps += stats.rejected_steps as u64;
    *h_start = (b - a) / steps_taken as f64;
    let z = last.ok_or_else(|| StructureError::Numerical {
        t_s: a,
        message: "reference integrator produced no state".into(),
    })?;
    if (reached - b).abs() > 1e-9 * b.abs().max(1.0) {
        return Err(StructureError::Numerical {
            t_s: reached,
            message: format!("reference integrator stopped at {reached} s before {b} s"),
        });
    }
    response.z = z;
    renormalise(response, b)
}
