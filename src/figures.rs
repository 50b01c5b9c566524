//! `hyperbeam figures`: the paper's figures, recomputed, and the validation page.
//!
//! Every figure of the paper's §2 is recomputed from the scenario files in `scenarios/`
//! (`paper-speed-sweep`, `paper-mass-loss-case1`, `paper-mass-loss`, `paper-heating-ma2`,
//! `paper-heating-ma4`, `x51a-boost-ma6`) and drawn as PNG and SVG with plotters; beside them a
//! Campbell diagram and the time-domain log-amplification g(t) of the boost. `validation.md` puts
//! each claim of the paper and each closed-form check next to the number this library computes
//! at generation time (nothing on the page is copied text).
//!
//! Each frequency plot shows the three frequencies of DESIGN.md §4: the paper's diagonal metric
//! √(Kⱼⱼ/Mⱼⱼ)/2π, the undamped eigenfrequency of M⁻¹K and the full state-space frequency ω/2π,
//! the last two tracked by MAC ([`ModeTracker`]).
//!
//! The module has three layers: the computations ([`compute`], returning [`Results`]), the
//! declarative figures ([`Figure`], drawn by one generic function on any plotters backend) and
//! the page ([`validation_markdown`]).

use crate::scenario::Scenario;
use anyhow::{Context, Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressStyle};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::OnceLock;
use std::sync::atomic::AtomicBool;
use structure::basis::free_free_root;
use structure::observer::{
    FlightObserver, ModesSample, ObserverError, ResponseSample, TrackedMode,
};
use structure::reference::uniform_beam;
use structure::simulation::{Instant, RunStatus, RunSummary, Simulation};
use structure::tracking::ModeTracker;
use structure::{FrozenModes, LoadState, ModeKind, ModelSwitches, StructuralModel, analyze};

/// `hyperbeam figures`.
#[derive(clap::Args, Debug)]
pub struct FiguresArgs {
    /// Output directory: DIR/*.png, DIR/*.svg and DIR/validation.md. Without it the committed
    /// page is regenerated: docs/validation.md with its images in docs/figures/.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Directory holding the paper's scenario files.
    #[arg(long, default_value = "scenarios")]
    pub scenarios: PathBuf,
}

// ---------------------------------------------------------------------------------------------
// Sources of the published numbers.

/// The paper, §2.1 and conclusion (1): "the critical velocity is about Ma 5.4".
pub const PAPER_CRITICAL_MACH: f64 = 5.4;
/// The paper, conclusion (2): mass loss raises the first frequency by "about 65 Hz".
pub const PAPER_MASS_LOSS_RISE_HZ: f64 = 65.0;
/// Free-free beam roots λⱼl of cosh·cos = 1 as published by Blevins, *Formulas for Natural
/// Frequency and Mode Shape* (1979), Table 8-1 (nine significant digits).
pub const BLEVINS_LAMBDA_L: [f64; 5] = [4.73004074, 7.85320462, 10.9956078, 14.1371655, 17.2787597];

/// Mach step of the speed sweeps (an integer clock: Mach = k·step).
pub const SWEEP_STEP_MACH: f64 = 0.01;
/// Last Mach of the speed sweeps.
pub const SWEEP_END_MACH: f64 = 6.5;
/// Time step of the mass-loss evaluation (s).
pub const MASS_LOSS_STEP_S: f64 = 0.05;

// ---------------------------------------------------------------------------------------------
// Computations.

/// The three frequencies and the growth rate of one tracked elastic mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModePoint {
    /// √(Kⱼⱼ/Mⱼⱼ)/2π (Hz), 0 where Kⱼⱼ ≤ 0.
    pub diagonal_hz: f64,
    /// Undamped frequency of M⁻¹K (Hz).
    pub undamped_hz: f64,
    /// ω/2π of the full model (Hz); 0 for a real pair.
    pub frequency_hz: f64,
    /// σ of the full model (1/s).
    pub growth_rate_1_s: f64,
}

/// One frozen-time analysis of a sweep or a flight.
#[derive(Clone, Debug, PartialEq)]
pub struct FrozenPoint {
    /// Time (s); 0 in a speed sweep.
    pub t_s: f64,
    /// Mach.
    pub mach: f64,
    /// K(1,1) of the first elastic basis function.
    pub k11: f64,
    /// K(2,2).
    pub k22: f64,
    /// Tracked elastic modes, by mode number.
    pub modes: Vec<ModePoint>,
    /// Largest σ of the elastic modes (1/s).
    pub max_growth_rate_1_s: f64,
    /// M⁻¹K has a real eigenvalue ≤ 0.
    pub divergent: bool,
    /// M⁻¹K has a complex pair of elastic eigenvalues (two modes coalesced).
    pub undamped_complex: bool,
}

/// (divergent, complex pair) of the undamped model M⁻¹K.
fn undamped_flags(f: &FrozenModes) -> (bool, bool) {
    let complex = f
        .undamped
        .iter()
        .any(|u| u.kind == ModeKind::Elastic && u.eigenvalue.im.abs() > 1e-9 * u.eigenvalue.norm());
    (f.is_divergent(), complex)
}

impl FrozenPoint {
    fn from_tracked(
        t_s: f64,
        mach: f64,
        k_diagonal: &[f64],
        rigid: usize,
        tracked: &[TrackedMode],
        (divergent, undamped_complex): (bool, bool),
    ) -> Self {
        let modes: Vec<ModePoint> = tracked
            .iter()
            .filter(|m| m.kind == ModeKind::Elastic)
            .map(|m| ModePoint {
                diagonal_hz: m.diagonal_hz,
                undamped_hz: m.undamped_hz,
                frequency_hz: m.frequency_hz,
                growth_rate_1_s: m.growth_rate_1_s,
            })
            .collect();
        let max_growth_rate_1_s = modes
            .iter()
            .map(|m| m.growth_rate_1_s)
            .fold(f64::NEG_INFINITY, f64::max);
        Self {
            t_s,
            mach,
            k11: k_diagonal[rigid],
            k22: k_diagonal.get(rigid + 1).copied().unwrap_or(f64::NAN),
            modes,
            max_growth_rate_1_s,
            divergent,
            undamped_complex,
        }
    }

    /// Elastic mode 1.
    pub fn first(&self) -> &ModePoint {
        &self.modes[0]
    }
}

/// The Mach grid of the speed sweeps: k·[`SWEEP_STEP_MACH`] up to [`SWEEP_END_MACH`].
pub fn sweep_machs() -> Vec<f64> {
    let count = (SWEEP_END_MACH / SWEEP_STEP_MACH).round() as usize;
    (0..=count).map(|k| k as f64 * SWEEP_STEP_MACH).collect()
}

/// A frozen-time speed sweep: the load `base` at each Mach (speed = Mach·`sound_m_s`) with the
/// thermal weights `weights(Mach)`, analysed in parallel and tracked in Mach order.
pub fn speed_sweep(
    model: &StructuralModel,
    base: &LoadState,
    sound_m_s: f64,
    machs: &[f64],
    weights: &(dyn Fn(f64) -> Vec<f64> + Sync),
) -> Result<Vec<FrozenPoint>> {
    let rigid = model.basis().rigid_count();
    let frozen = machs
        .par_iter()
        .map(|&mach| {
            let load = LoadState {
                speed_m_s: mach * sound_m_s,
                thermal_weights: weights(mach),
                ..base.clone()
            };
            model.check_thermal(0.0, &load.thermal_weights)?;
            Ok(analyze(&model.assemble(&load), rigid, 0.0)?)
        })
        .collect::<Result<Vec<_>>>()?;
    let mut tracker = ModeTracker::new();
    Ok(machs
        .iter()
        .zip(&frozen)
        .map(|(&mach, f)| {
            let tracked = tracker.track(f, rigid);
            FrozenPoint::from_tracked(0.0, mach, &f.k_diagonal, rigid, &tracked, undamped_flags(f))
        })
        .collect())
}

/// Frozen-time analyses along a scenario's flight at `times` (tracked in time order). With
/// `hold_speed_m_s` the speed is held at that value while acceleration, fuel and heating follow
/// the flight (the paper's §2.2 parameter study: v = 0 with v̇ = 45 m/s²).
pub fn along_flight(
    scenario: &Scenario,
    model: &StructuralModel,
    times: &[f64],
    hold_speed_m_s: Option<f64>,
) -> Result<Vec<FrozenPoint>> {
    let rigid = model.basis().rigid_count();
    let mut integrator = scenario.flight.integrator();
    let mut tracker = ModeTracker::new();
    let mut out = Vec::with_capacity(times.len());
    for &t in times {
        let f = integrator.state_at(t)?;
        let load = LoadState {
            speed_m_s: hold_speed_m_s.unwrap_or(f.speed_m_s),
            ..LoadState::from_flight(&f)
        };
        let mach = if f.speed_m_s > 0.0 {
            f.mach * load.speed_m_s / f.speed_m_s
        } else {
            load.speed_m_s / f.speed_of_sound_m_s
        };
        model.check_thermal(t, &load.thermal_weights)?;
        let frozen = analyze(&model.assemble(&load), rigid, t)?;
        let tracked = tracker.track(&frozen, rigid);
        out.push(FrozenPoint::from_tracked(
            t,
            mach,
            &frozen.k_diagonal,
            rigid,
            &tracked,
            undamped_flags(&frozen),
        ));
    }
    Ok(out)
}

/// The load of a scenario's flight at t = 0 (its constant state for the constant-speed cases).
pub fn initial_load(scenario: &Scenario) -> Result<(LoadState, f64, f64)> {
    let f = scenario.flight.integrator().state_at(0.0)?;
    Ok((LoadState::from_flight(&f), f.mach, f.speed_of_sound_m_s))
}

/// The speed at which K(1,1) (basis function `j`, 0-based elastic) is zero at acceleration 0.
/// Kⱼⱼ(v) = a + b·v² is affine in v², so v = √(−a/b) exactly from two assemblies; None when
/// Kⱼⱼ does not fall with speed.
pub fn stiffness_zero_speed_m_s(
    model: &StructuralModel,
    base: &LoadState,
    j: usize,
) -> Option<f64> {
    let index = model.basis().rigid_count() + j;
    let k_at = |v: f64| {
        model
            .assemble(&LoadState {
                speed_m_s: v,
                accel_m_s2: 0.0,
                ..base.clone()
            })
            .stiffness[(index, index)]
    };
    let probe = 1000.0;
    let a = k_at(0.0);
    let b = (k_at(probe) - a) / (probe * probe);
    (a > 0.0 && b < 0.0).then(|| (-a / b).sqrt())
}

/// Bisection for the speed γ at which the undamped model of the uniform beam (EI = ρA = l = 1)
/// first diverges, between γ = 5 and 7 (40 halvings; DESIGN.md §8: γ = 2π).
pub fn uniform_divergence_gamma(modes: usize) -> Result<f64> {
    let model = StructuralModel::new(&uniform_beam(), ModelSwitches::default(), modes, vec![]);
    let divergent = |gamma: f64| -> Result<bool> {
        let load = LoadState {
            speed_m_s: gamma,
            ..Default::default()
        };
        Ok(analyze(&model.assemble(&load), 0, 0.0)?.is_divergent())
    };
    let (mut lo, mut hi) = (5.0, 7.0);
    if divergent(lo)? || !divergent(hi)? {
        bail!("uniform beam with {modes} modes: divergence not bracketed by gamma in [5, 7]");
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if divergent(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(hi)
}

/// Relative residual ‖(C + Cᵀ) − 2v[ρφφ]₀ˡ‖ / ‖C + Cᵀ‖ at `load`, and ‖C + Cᵀ‖/‖C‖ (the
/// non-skew share of C: zero for a purely gyroscopic C).
pub fn boundary_identity(model: &StructuralModel, load: &LoadState) -> (f64, f64) {
    let c = model.assemble(load).damping;
    let sym = &c + c.transpose();
    let rhs = 2.0 * load.speed_m_s * model.boundary_matrix(load);
    (
        (&sym - rhs).norm() / sym.norm().max(f64::MIN_POSITIVE),
        sym.norm() / c.norm().max(f64::MIN_POSITIVE),
    )
}

/// The heating comparison at one scenario's constant state.
#[derive(Clone, Debug)]
pub struct HeatingCase {
    /// Scenario file name.
    pub scenario: String,
    /// Mach of the state.
    pub mach: f64,
    /// Maximum windward temperature of the station table at this Mach (K).
    pub t_max_k: f64,
    /// Unheated point.
    pub cold: FrozenPoint,
    /// Heated point.
    pub hot: FrozenPoint,
}

/// What a boost run produced: the tracked modes, g(t) and the frozen-time integral.
#[derive(Clone, Debug)]
pub struct BoostRun {
    /// Scenario file name.
    pub scenario: String,
    /// The frozen-time modes at every tracking instant.
    pub points: Vec<FrozenPoint>,
    /// (t, Mach, g) at every output sample.
    pub growth: Vec<(f64, f64, f64)>,
    /// (t, ∫₀ᵗ max σ dt) at every tracking instant (trapezoidal, as the flight loop does).
    pub frozen_integral: Vec<(f64, f64)>,
    /// The run's summary.
    pub summary: RunSummary,
}

/// Observer of the boost: keeps every sample (a few thousand; the figure needs them all).
struct BoostRecorder {
    rigid: usize,
    points: Vec<FrozenPoint>,
    growth: Vec<(f64, f64, f64)>,
    bar: ProgressBar,
    t_end_s: f64,
}

impl FlightObserver for BoostRecorder {
    fn response(&mut self, s: &ResponseSample<'_>) -> Result<(), ObserverError> {
        self.growth.push((s.t_s, s.flight.mach, s.log_growth));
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
        self.points.push(FrozenPoint::from_tracked(
            s.t_s,
            s.flight.mach,
            s.k_diagonal,
            self.rigid,
            s.modes,
            (false, false),
        ));
        Ok(())
    }
}

/// Run a scenario in the time domain, keeping the samples the figures need.
pub fn run_boost(scenario: &Scenario, bar: &ProgressBar) -> Result<BoostRun> {
    let config = scenario.file.analysis.clone();
    let model = scenario.model(Some(config.modes));
    let mut recorder = BoostRecorder {
        rigid: model.basis().rigid_count(),
        points: Vec::new(),
        growth: Vec::new(),
        bar: bar.clone(),
        t_end_s: scenario.flight.t_end_s(),
    };
    let summary = Simulation {
        model: &model,
        flight: &scenario.flight,
        config: &config,
        scenario_name: &scenario.name,
        scenario_toml: &scenario.text,
        fault: None,
    }
    .run(&mut recorder, &AtomicBool::new(false));
    if summary.status != RunStatus::Completed {
        bail!(
            "{}: time-domain run {:?}: {}",
            scenario.path.display(),
            summary.status,
            summary.error.clone().unwrap_or_default()
        );
    }
    let mut frozen_integral = Vec::with_capacity(recorder.points.len());
    let mut integral = 0.0;
    for (k, p) in recorder.points.iter().enumerate() {
        if k > 0 {
            let q = &recorder.points[k - 1];
            integral += 0.5 * (p.max_growth_rate_1_s + q.max_growth_rate_1_s) * (p.t_s - q.t_s);
        }
        frozen_integral.push((p.t_s, integral));
    }
    Ok(BoostRun {
        scenario: file_name(&scenario.path),
        points: recorder.points,
        growth: recorder.growth,
        frozen_integral,
        summary,
    })
}

/// A temperature table as drawn in Figs 5–6.
#[derive(Clone, Debug)]
pub struct TemperatureTable {
    /// Station Mach.
    pub mach: f64,
    /// CSV file (repository-relative path as written in the scenario).
    pub source: String,
    /// x/l.
    pub x_over_l: Vec<f64>,
    /// Windward T (K).
    pub windward_k: Vec<f64>,
    /// Leeward T (K).
    pub leeward_k: Vec<f64>,
}

/// Everything the figures and the page show.
#[derive(Clone, Debug)]
pub struct Results {
    /// Elastic modes of the paper cases.
    pub modes: usize,
    /// Speed of sound of the paper cases (m/s).
    pub sound_m_s: f64,
    /// Constant-speed sweep, full fuel, unheated (Figs 2–3, Campbell).
    pub sweep: Vec<FrozenPoint>,
    /// The same sweep unheated, from the heating scenarios' model (Figs 7–8).
    pub sweep_cold: Vec<FrozenPoint>,
    /// The same sweep with the temperature field following Mach (Figs 7–8).
    pub sweep_hot: Vec<FrozenPoint>,
    /// Mach where K(1,1) = 0 (exact, from the affine dependence on v²).
    pub critical_mach_k11: Option<f64>,
    /// Mach where K(2,2) = 0.
    pub critical_mach_k22: Option<f64>,
    /// Mass loss, case 1 (fuel constant), along time.
    pub mass_case1: Vec<FrozenPoint>,
    /// Mass loss, case 2 (8.4 kg/(m·s)), along time.
    pub mass_case2: Vec<FrozenPoint>,
    /// Case 2 as the scenario flies it: v = v̇·t (not the paper's v = 0).
    pub mass_case2_flown: Vec<FrozenPoint>,
    /// Burnout time of case 2 (s).
    pub burnout_s: Option<f64>,
    /// Heating at the Ma 2 and Ma 4 states.
    pub heating: Vec<HeatingCase>,
    /// Temperature tables (Figs 5–6).
    pub tables: Vec<TemperatureTable>,
    /// The combined boost (Fig 9, g(t)).
    pub boost: BoostRun,
    /// λⱼl of the basis, j = 1…5.
    pub lambda_l: Vec<f64>,
    /// Uniform beam: (λⱼl)² and the computed undamped ωⱼ (rad/s), j = 1…5.
    pub uniform_omegas: Vec<(f64, f64)>,
    /// Uniform beam divergence γ with 6, 10 and 20 modes.
    pub divergence_gamma: Vec<(usize, f64)>,
    /// (fuel kg/m, residual of C + Cᵀ = 2v[ρφφ]₀ˡ, ‖C + Cᵀ‖/‖C‖) at Ma 3.
    pub boundary: Vec<(f64, f64, f64)>,
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
}

fn load_scenario(dir: &Path, name: &str) -> Result<Scenario> {
    let path = dir.join(name);
    if !path.is_file() {
        bail!(
            "{}: scenario not found (run from the repository root or pass --scenarios DIR)",
            path.display()
        );
    }
    Scenario::load(&path)
}

/// Compute everything from the scenarios in `dir`, advancing `bar` once per stage.
pub fn compute(dir: &Path, bar: &ProgressBar) -> Result<Results> {
    let machs = sweep_machs();

    bar.set_message("speed sweep (Figs 2-3)");
    let sweep_scenario = load_scenario(dir, "paper-speed-sweep.toml")?;
    let model = sweep_scenario.model(None);
    let (base, _, sound_m_s) = initial_load(&sweep_scenario)?;
    let sweep = speed_sweep(&model, &base, sound_m_s, &machs, &|_| {
        base.thermal_weights.clone()
    })?;
    let critical_mach_k11 = stiffness_zero_speed_m_s(&model, &base, 0).map(|v| v / sound_m_s);
    let critical_mach_k22 = stiffness_zero_speed_m_s(&model, &base, 1).map(|v| v / sound_m_s);
    bar.inc(1);

    bar.set_message("mass loss (Fig 4)");
    let case1 = load_scenario(dir, "paper-mass-loss-case1.toml")?;
    let case2 = load_scenario(dir, "paper-mass-loss.toml")?;
    let times = |s: &Scenario| -> Vec<f64> {
        let count = (s.flight.t_end_s() / MASS_LOSS_STEP_S + 1e-9).floor() as usize;
        (0..=count).map(|k| k as f64 * MASS_LOSS_STEP_S).collect()
    };
    let hold = |s: &Scenario| -> Result<f64> { Ok(initial_load(s)?.0.speed_m_s) };
    let mass_case1 = along_flight(
        &case1,
        &case1.model(None),
        &times(&case1),
        Some(hold(&case1)?),
    )?;
    let mass_case2 = along_flight(
        &case2,
        &case2.model(None),
        &times(&case2),
        Some(hold(&case2)?),
    )?;
    let mass_case2_flown = along_flight(&case2, &case2.model(None), &times(&case2), None)?;
    let burnout_s = case2
        .flight
        .events()
        .iter()
        .find(|e| matches!(e.kind, trajectory::FlightEventKind::Burnout { .. }))
        .map(|e| e.t_s);
    bar.inc(1);

    bar.set_message("heating (Figs 5-8)");
    let mut heating = Vec::new();
    let mut tables = Vec::new();
    let mut hot_model = None;
    for name in ["paper-heating-ma2.toml", "paper-heating-ma4.toml"] {
        let s = load_scenario(dir, name)?;
        let m = s.model(None);
        let (load, mach, sound) = initial_load(&s)?;
        let rigid = m.basis().rigid_count();
        let point = |weights: Vec<f64>| -> Result<FrozenPoint> {
            let l = LoadState {
                thermal_weights: weights,
                ..load.clone()
            };
            m.check_thermal(0.0, &l.thermal_weights)?;
            let f = analyze(&m.assemble(&l), rigid, 0.0)?;
            let tracked = ModeTracker::new().track(&f, rigid);
            Ok(FrozenPoint::from_tracked(
                0.0,
                mach,
                &f.k_diagonal,
                rigid,
                &tracked,
                undamped_flags(&f),
            ))
        };
        let cold = point(vec![0.0; load.thermal_weights.len()])?;
        let hot = point(load.thermal_weights.clone())?;
        let station = s
            .flight
            .stations()
            .iter()
            .find(|st| (st.mach - mach).abs() < 1e-9)
            .with_context(|| format!("{name}: no thermal station at its own Mach {mach}"))?;
        let t_max_k = station
            .windward_k
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        heating.push(HeatingCase {
            scenario: name.to_string(),
            mach,
            t_max_k,
            cold,
            hot,
        });
        let source = s
            .file
            .flight
            .thermal
            .as_ref()
            .and_then(|t| t.stations.iter().find(|st| (st.mach - mach).abs() < 1e-9))
            .map(|st| {
                st.file
                    .display()
                    .to_string()
                    .trim_start_matches("../")
                    .to_string()
            })
            .unwrap_or_default();
        tables.push(TemperatureTable {
            mach,
            source,
            x_over_l: station.x_over_l.clone(),
            windward_k: station.windward_k.clone(),
            leeward_k: station.leeward_k.clone(),
        });
        if hot_model.is_none() {
            hot_model = Some((s, m, load, sound));
        }
    }
    let (hot_scenario, hot_m, hot_load, hot_sound) = hot_model.context("no heating scenario")?;
    let base_cold = LoadState {
        speed_m_s: 0.0,
        ..hot_load.clone()
    };
    let zeros = vec![0.0; hot_load.thermal_weights.len()];
    let sweep_cold = speed_sweep(&hot_m, &base_cold, hot_sound, &machs, &|_| zeros.clone())?;
    let sweep_hot = speed_sweep(&hot_m, &base_cold, hot_sound, &machs, &|mach| {
        hot_scenario.flight.thermal_weights_at_mach(mach)
    })?;
    bar.inc(1);

    bar.set_message("boost in the time domain (Fig 9)");
    let boost = run_boost(&load_scenario(dir, "x51a-boost-ma6.toml")?, bar)?;
    bar.inc(1);

    bar.set_message("closed-form checks");
    let lambda_l: Vec<f64> = (1..=BLEVINS_LAMBDA_L.len()).map(free_free_root).collect();
    let uniform = StructuralModel::new(&uniform_beam(), ModelSwitches::default(), 6, vec![]);
    let at_rest = analyze(&uniform.assemble(&LoadState::default()), 0, 0.0)?;
    let uniform_omegas = at_rest
        .undamped
        .iter()
        .take(BLEVINS_LAMBDA_L.len())
        .enumerate()
        .map(|(j, m)| {
            (
                uniform.basis().eigenvalue_lengths()[j].powi(2),
                m.eigenvalue.re.sqrt(),
            )
        })
        .collect();
    let divergence_gamma = [6, 10, 20]
        .into_iter()
        .map(|n| Ok((n, uniform_divergence_gamma(n)?)))
        .collect::<Result<Vec<_>>>()?;
    let check_model = sweep_scenario.model(Some(10));
    let boundary = [base.fuel_kg_m[0], 100.0, 0.0]
        .into_iter()
        .map(|fuel| {
            let load = LoadState {
                speed_m_s: 3.0 * sound_m_s,
                fuel_kg_m: vec![fuel; base.fuel_kg_m.len()],
                ..base.clone()
            };
            let (residual, share) = boundary_identity(&check_model, &load);
            (fuel, residual, share)
        })
        .collect();
    bar.inc(1);

    Ok(Results {
        modes: model.basis().elastic_count(),
        sound_m_s,
        sweep,
        sweep_cold,
        sweep_hot,
        critical_mach_k11,
        critical_mach_k22,
        mass_case1,
        mass_case2,
        mass_case2_flown,
        burnout_s,
        heating,
        tables,
        boost,
        lambda_l,
        uniform_omegas,
        divergence_gamma,
        boundary,
    })
}

// ---------------------------------------------------------------------------------------------
// Numbers the page reports, derived from the results (each in one place, for page and tests).

impl Results {
    /// Diagonal f₁ rise from t = 0 to the end of mass-loss case 2 (Hz).
    pub fn mass_loss_rise_hz(&self) -> (f64, f64, f64) {
        let (a, b) = (
            self.mass_case2[0].first(),
            self.mass_case2[self.mass_case2.len() - 1].first(),
        );
        (
            b.diagonal_hz - a.diagonal_hz,
            b.undamped_hz - a.undamped_hz,
            b.frequency_hz - a.frequency_hz,
        )
    }

    /// First sweep Mach > 0 at which some elastic mode grows (σ > 0 beyond round-off).
    pub fn first_growth_mach(&self) -> Option<f64> {
        self.sweep
            .iter()
            .find(|p| p.mach > 0.0 && p.max_growth_rate_1_s > 1e-6)
            .map(|p| p.mach)
    }

    /// First sweep Mach at which full-model mode 1 is a real pair (no oscillation).
    pub fn first_real_pair_mach(&self) -> Option<f64> {
        self.sweep
            .iter()
            .find(|p| p.first().frequency_hz == 0.0)
            .map(|p| p.mach)
    }

    /// First sweep Mach at which M⁻¹K has a real eigenvalue ≤ 0.
    pub fn undamped_divergence_mach(&self) -> Option<f64> {
        self.sweep.iter().find(|p| p.divergent).map(|p| p.mach)
    }

    /// The sweep point nearest a Mach number.
    pub fn sweep_at(&self, mach: f64) -> &FrozenPoint {
        let k = ((mach / SWEEP_STEP_MACH).round() as usize).min(self.sweep.len() - 1);
        &self.sweep[k]
    }

    /// The boost's tracking point nearest a Mach number.
    pub fn boost_at(&self, mach: f64) -> &FrozenPoint {
        let points = &self.boost.points;
        let k = points
            .partition_point(|p| p.mach < mach)
            .min(points.len() - 1);
        &points[k]
    }
}

// ---------------------------------------------------------------------------------------------
// Declarative figures.

/// Line style.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// Continuous.
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dashes (dots at line width).
    Dotted,
}

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// Data points.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Style.
    pub stroke: Stroke,
    /// Width (px).
    pub width: u32,
}

/// A vertical (x = const) or horizontal (y = const) reference line with a label.
#[derive(Clone, Debug)]
pub struct Mark {
    /// Position along the axis.
    pub at: f64,
    /// Label (drawn beside the line).
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Where along the line the label sits, as a fraction of the plot (0 = bottom / left).
    pub height: f64,
    /// Which side of a vertical line the label goes.
    pub side: Side,
}

/// Side of a vertical mark's label.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Right when it fits, else left.
    Auto,
    /// Left of the line.
    Left,
}

/// A highlighted data point.
#[derive(Clone, Debug)]
pub struct Dot {
    /// Position.
    pub at: (f64, f64),
    /// Label drawn beside it.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Label offset (px) from the point; a negative x right-aligns the label that far left of it.
    pub offset: (i32, i32),
}

/// A line coloured segment by segment (the Campbell diagram).
#[derive(Clone, Debug)]
pub struct ColouredLine {
    /// Points with the colour value of each.
    pub points: Vec<(f64, f64, f64)>,
}

/// Colour scale of [`ColouredLine`]s: two-slope diverging map, blue below 0, red above.
#[derive(Clone, Debug)]
pub struct ColourScale {
    /// Lowest value (< 0) mapped to full blue.
    pub min: f64,
    /// Highest value (> 0) mapped to full red.
    pub max: f64,
    /// Title of the colour bar.
    pub title: String,
    /// Tick values.
    pub ticks: Vec<f64>,
}

impl ColourScale {
    /// u in [−1, 1]: value/|min| below 0, value/max above.
    fn normalise(&self, value: f64) -> f64 {
        if value < 0.0 {
            (value / -self.min).max(-1.0)
        } else {
            (value / self.max).min(1.0)
        }
    }

    /// The colour of a value.
    pub fn colour(&self, value: f64) -> RGBColor {
        let u = self.normalise(value);
        let mid = (150.0, 150.0, 150.0);
        let end = if u < 0.0 {
            (20.0, 70.0, 210.0)
        } else {
            (215.0, 25.0, 25.0)
        };
        let t = u.abs();
        let mix = |a: f64, b: f64| (a + t * (b - a)).round() as u8;
        RGBColor(mix(mid.0, end.0), mix(mid.1, end.1), mix(mid.2, end.2))
    }
}

/// A linear secondary axis: value = primary·scale + offset.
#[derive(Clone, Debug)]
pub struct Secondary {
    /// Axis description.
    pub desc: String,
    /// Scale.
    pub scale: f64,
    /// Offset.
    pub offset: f64,
}

/// One chart.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// x-axis description (with unit).
    pub x_desc: String,
    /// y-axis description (with unit).
    pub y_desc: String,
    /// x range.
    pub x: Range<f64>,
    /// y range.
    pub y: Range<f64>,
    /// Lines.
    pub lines: Vec<Line>,
    /// Vertical marks.
    pub vmarks: Vec<Mark>,
    /// Horizontal marks.
    pub hmarks: Vec<Mark>,
    /// Highlighted points.
    pub dots: Vec<Dot>,
    /// Coloured lines and their scale.
    pub coloured: Option<(Vec<ColouredLine>, ColourScale)>,
    /// Legend position.
    pub legend: SeriesLabelPosition,
    /// Scientific tick labels on y.
    pub y_scientific: bool,
    /// Secondary x axis (top).
    pub top_axis: Option<Secondary>,
    /// Secondary y axis (right).
    pub right_axis: Option<Secondary>,
}

impl Panel {
    fn new(title: &str, x_desc: &str, y_desc: &str, x: Range<f64>, y: Range<f64>) -> Self {
        Self {
            title: title.into(),
            x_desc: x_desc.into(),
            y_desc: y_desc.into(),
            x,
            y,
            lines: Vec::new(),
            vmarks: Vec::new(),
            hmarks: Vec::new(),
            dots: Vec::new(),
            coloured: None,
            legend: SeriesLabelPosition::UpperRight,
            y_scientific: false,
            top_axis: None,
            right_axis: None,
        }
    }
}

/// One figure: a title, panels side by side and notes below.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem.
    pub name: String,
    /// Figure title.
    pub title: String,
    /// Panels, left to right.
    pub panels: Vec<Panel>,
    /// Lines of text under the panels.
    pub notes: Vec<String>,
    /// Size (px).
    pub size: (u32, u32),
}

// Okabe–Ito colour-blind-safe palette.
const BLUE: RGBColor = RGBColor(0, 114, 178);
const ORANGE: RGBColor = RGBColor(230, 159, 0);
const GREEN: RGBColor = RGBColor(0, 158, 115);
const VERMILION: RGBColor = RGBColor(213, 94, 0);
const PURPLE: RGBColor = RGBColor(204, 121, 167);
const GREY: RGBColor = RGBColor(120, 120, 120);
const DARK: RGBColor = RGBColor(30, 30, 30);

const FONT: &str = "sans-serif";
const TITLE_PX: u32 = 30;
const CAPTION_PX: u32 = 24;
const DESC_PX: u32 = 22;
const TICK_PX: u32 = 19;
const LEGEND_PX: u32 = 18;
const NOTE_PX: u32 = 18;

const DIAGONAL: &str = "diagonal √(K₁₁/M₁₁)/2π (paper's metric)";
const UNDAMPED: &str = "undamped: eigenvalue of M⁻¹K";
const FULL: &str = "full model ω/2π (tracked; 0 = real pair)";

/// The three frequency lines of mode 1 along `points`, x from `x`.
fn frequency_lines(
    points: &[FrozenPoint],
    x: impl Fn(&FrozenPoint) -> f64,
    colors: [RGBColor; 3],
    prefix: &str,
) -> Vec<Line> {
    let series = |f: &dyn Fn(&ModePoint) -> f64| {
        points
            .iter()
            .map(|p| (x(p), f(p.first())))
            .collect::<Vec<_>>()
    };
    vec![
        Line {
            label: format!("{prefix}{DIAGONAL}"),
            points: series(&|m| m.diagonal_hz),
            color: colors[0],
            stroke: Stroke::Solid,
            width: 3,
        },
        Line {
            label: format!("{prefix}{UNDAMPED}"),
            points: series(&|m| m.undamped_hz),
            color: colors[1],
            stroke: Stroke::Dashed,
            width: 3,
        },
        Line {
            label: format!("{prefix}{FULL}"),
            points: series(&|m| m.frequency_hz),
            color: colors[2],
            stroke: Stroke::Dotted,
            width: 3,
        },
    ]
}

fn max_of(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(f64::NEG_INFINITY, f64::max)
}

fn min_of(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(f64::INFINITY, f64::min)
}

/// A y range with 8 % headroom above (and below, for negative data).
fn padded(lo: f64, hi: f64) -> Range<f64> {
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let lo = if lo < 0.0 { lo - 0.08 * span } else { 0.0 };
    lo..hi + 0.12 * span
}

/// Every `step`-th element plus the last (thinner lines for the SVG; the data keep full rate).
fn thin<T: Clone>(v: &[T], step: usize) -> Vec<T> {
    let mut out: Vec<T> = v.iter().step_by(step.max(1)).cloned().collect();
    if let Some(last) = v.last()
        && !(v.len() - 1).is_multiple_of(step.max(1))
    {
        out.push(last.clone());
    }
    out
}

/// All figures, in page order.
pub fn figures(r: &Results) -> Vec<Figure> {
    let sound = r.sound_m_s;
    let mach_desc = format!("Mach number (v / {sound:.0} m/s)");
    let x_mach = 0.0..SWEEP_END_MACH;
    let critical = r.critical_mach_k11;
    let critical_mark = |label: &str| -> Vec<Mark> {
        let mut v = vec![Mark {
            at: PAPER_CRITICAL_MACH,
            label: format!("paper: ≈ Ma {PAPER_CRITICAL_MACH}"),
            color: GREY,
            height: 0.05,
            side: Side::Auto,
        }];
        if let Some(m) = critical {
            v.push(Mark {
                at: m,
                label: format!("{label}Ma {m:.3}"),
                color: VERMILION,
                height: 0.86,
                side: Side::Left,
            });
        }
        v
    };
    let mut out = Vec::new();

    // Fig 2: K(1,1), K(2,2) vs speed.
    {
        let mut panels = Vec::new();
        for (j, name, zero) in [
            (0usize, "K(1,1)", r.critical_mach_k11),
            (1, "K(2,2)", r.critical_mach_k22),
        ] {
            let pts: Vec<(f64, f64)> = r
                .sweep
                .iter()
                .map(|p| (p.mach, if j == 0 { p.k11 } else { p.k22 }))
                .collect();
            let (lo, hi) = (
                min_of(pts.iter().map(|p| p.1)),
                max_of(pts.iter().map(|p| p.1)),
            );
            let mut panel = Panel::new(
                &format!("({}) {name}", if j == 0 { "a" } else { "b" }),
                &mach_desc,
                &format!("{name} (N/m, per φ(0) = 1 modal coordinate)"),
                x_mach.clone(),
                padded(lo.min(0.0), hi),
            );
            panel.y_scientific = true;
            panel.lines.push(Line {
                label: format!("{name} (dv/dt = 0, full fuel, no heating)"),
                points: pts,
                color: BLUE,
                stroke: Stroke::Solid,
                width: 3,
            });
            panel.hmarks.push(Mark {
                at: 0.0,
                label: String::new(),
                color: DARK,
                height: 0.05,
                side: Side::Auto,
            });
            if j == 0 {
                panel.vmarks = critical_mark("K(1,1) = 0 at ");
            } else if let Some(m) = zero {
                if m <= SWEEP_END_MACH {
                    panel.vmarks.push(Mark {
                        at: m,
                        label: format!("K(2,2) = 0 at Ma {m:.3}"),
                        color: VERMILION,
                        height: 0.93,
                        side: Side::Auto,
                    });
                } else {
                    panel.title = format!("(b) K(2,2) — zero at Ma {m:.3}, beyond the plot");
                }
            }
            panel.legend = SeriesLabelPosition::LowerLeft;
            panels.push(panel);
        }
        out.push(Figure {
            name: "fig2-stiffness-vs-speed".into(),
            title: "Fig. 2 — diagonal stiffness vs axial speed (constant speed)".into(),
            panels,
            notes: vec![
                format!("Scenario scenarios/paper-speed-sweep.toml swept over Mach 0–{SWEEP_END_MACH} in steps of {SWEEP_STEP_MACH}; {} elastic modes, paper basis.", r.modes),
                "Kⱼⱼ = ∫EIφⱼ″² + v²∫(ρφⱼφⱼ″ + ρₓφⱼφⱼ′): affine in v², so the zero crossing is exact.".into(),
            ],
            size: (1600, 820),
        });
    }

    // Fig 3: f1 vs speed.
    {
        let hi = max_of(r.sweep.iter().flat_map(|p| {
            [
                p.first().diagonal_hz,
                p.first().undamped_hz,
                p.first().frequency_hz,
            ]
        }));
        let mut panel = Panel::new(
            "",
            &mach_desc,
            "first-mode frequency f₁ (Hz)",
            x_mach.clone(),
            padded(0.0, hi),
        );
        panel.lines = frequency_lines(&r.sweep, |p| p.mach, [BLUE, ORANGE, GREEN], "");
        panel.vmarks = critical_mark("K(1,1) = 0: ");
        if let Some(m) = r.first_real_pair_mach() {
            panel.vmarks.push(Mark {
                at: m,
                label: format!("full mode 1 real pair: Ma {m:.2}"),
                color: GREEN,
                height: 0.93,
                side: Side::Left,
            });
        }
        panel.legend = SeriesLabelPosition::LowerLeft;
        out.push(Figure {
            name: "fig3-f1-vs-speed".into(),
            title: "Fig. 3 — first-mode frequency vs axial speed (constant speed, full fuel)".into(),
            panels: vec![panel],
            notes: vec![
                "Scenario scenarios/paper-speed-sweep.toml. The paper plots the diagonal metric; the undamped and full-model".into(),
                "frequencies are the eigenvalues of the same Galerkin model (the full model includes C, the transport terms).".into(),
            ],
            size: (1400, 860),
        });
    }

    // Fig 4: f1 vs time, mass loss (v held at the scenarios' initial 0, as in the paper).
    {
        let all = r
            .mass_case1
            .iter()
            .chain(&r.mass_case2)
            .chain(&r.mass_case2_flown);
        let values: Vec<f64> = all
            .flat_map(|p| {
                [
                    p.first().diagonal_hz,
                    p.first().undamped_hz,
                    p.first().frequency_hz,
                ]
            })
            .collect();
        let (lo, hi) = (
            min_of(values.iter().copied()),
            max_of(values.iter().copied()),
        );
        let t_end = r.mass_case2.last().map_or(30.0, |p| p.t_s);
        let mut panel = Panel::new(
            "",
            "time t (s)",
            "first-mode frequency f₁ (Hz)",
            0.0..t_end,
            (lo - 10.0).max(0.0)..hi + 0.35 * (hi - lo),
        );
        panel.lines = frequency_lines(
            &r.mass_case2,
            |p| p.t_s,
            [BLUE, BLUE, BLUE],
            "case 2 (8.4 kg/(m·s)): ",
        );
        panel.lines.extend(frequency_lines(
            &r.mass_case1,
            |p| p.t_s,
            [GREY, GREY, GREY],
            "case 1 (fuel constant): ",
        ));
        let flown_mach = r.mass_case2_flown.last().map_or(0.0, |p| p.mach);
        panel.lines.push(Line {
            label: format!(
                "case 2 as a flight, v = 45 m/s²·t (Ma {flown_mach:.2} at the end): diagonal"
            ),
            points: r
                .mass_case2_flown
                .iter()
                .map(|p| (p.t_s, p.first().diagonal_hz))
                .collect(),
            color: PURPLE,
            stroke: Stroke::Solid,
            width: 2,
        });
        if let Some(t) = r.burnout_s {
            panel.vmarks.push(Mark {
                at: t,
                label: format!("a, b empty at t = {t:.2} s"),
                color: DARK,
                height: 0.05,
                side: Side::Auto,
            });
        }
        panel.legend = SeriesLabelPosition::UpperLeft;
        out.push(Figure {
            name: "fig4-f1-mass-loss".into(),
            title: "Fig. 4 — first-mode frequency during mass loss (v = 0, dv/dt = 45 m/s²)".into(),
            panels: vec![panel],
            notes: vec![
                "Scenarios scenarios/paper-mass-loss-case1.toml (fuel on a, b constant, 250.8 kg/m) and scenarios/paper-mass-loss.toml".into(),
                "(a, b burn at 8.4 kg/(m·s)), speed held at v = 0 as in the paper (the scenarios fly v = 45 m/s²·t: purple line).".into(),
                "At v = 0 C = 0, so the full-model and undamped frequencies coincide (dotted over dashed).".into(),
            ],
            size: (1400, 880),
        });
    }

    // Figs 5–6: temperature tables.
    for (k, table) in r.tables.iter().enumerate() {
        let t_max = max_of(table.windward_k.iter().copied());
        let mean: Vec<(f64, f64)> = table
            .x_over_l
            .iter()
            .zip(table.windward_k.iter().zip(&table.leeward_k))
            .map(|(&x, (&w, &l))| (x, 0.5 * (w + l)))
            .collect();
        let lo = min_of(table.leeward_k.iter().copied());
        let mut panel = Panel::new(
            "",
            "x / l (0 = aft end, 1 = nose tip)",
            "wall temperature T (K)",
            0.0..1.0,
            (lo - 60.0).max(0.0)..t_max + 60.0,
        );
        panel.lines = vec![
            Line {
                label: "windward".into(),
                points: table
                    .x_over_l
                    .iter()
                    .copied()
                    .zip(table.windward_k.iter().copied())
                    .collect(),
                color: VERMILION,
                stroke: Stroke::Solid,
                width: 3,
            },
            Line {
                label: "leeward".into(),
                points: table
                    .x_over_l
                    .iter()
                    .copied()
                    .zip(table.leeward_k.iter().copied())
                    .collect(),
                color: BLUE,
                stroke: Stroke::Dashed,
                width: 3,
            },
            Line {
                label: "mean of both sides (applied to E)".into(),
                points: mean,
                color: DARK,
                stroke: Stroke::Dotted,
                width: 3,
            },
        ];
        panel.right_axis = Some(Secondary {
            desc: format!("T / T_max (T_max = {t_max:.0} K)"),
            scale: 1.0 / t_max,
            offset: 0.0,
        });
        panel.legend = SeriesLabelPosition::UpperLeft;
        out.push(Figure {
            name: format!("fig{}-temperature-ma{:.0}", 5 + k, table.mach),
            title: format!("Fig. {} — wall temperature at Ma {:.0}: a RECONSTRUCTION, not the paper's data", 5 + k, table.mach),
            panels: vec![panel],
            notes: vec![
                format!("The paper's Fig. {} is not available; only its maximum ({t_max:.0} K) is known. Table {}:", 5 + k, table.source),
                "windward T = T_max·((s + s₀)/s₀)^(−1/8), s = l − x, s₀ = 0.1 m (laminar flat plate, radiation-equilibrium wall);".into(),
                "leeward rise = 0.75 × windward rise. Prescribed input, not derived from the Mach number.".into(),
            ],
            size: (1400, 860),
        });
    }

    // Fig 7: stiffness with and without heating.
    {
        let mut panels = Vec::new();
        for j in 0..2 {
            let name = if j == 0 { "K(1,1)" } else { "K(2,2)" };
            let k = |p: &FrozenPoint| if j == 0 { p.k11 } else { p.k22 };
            let cold: Vec<(f64, f64)> = r.sweep_cold.iter().map(|p| (p.mach, k(p))).collect();
            let hot: Vec<(f64, f64)> = r.sweep_hot.iter().map(|p| (p.mach, k(p))).collect();
            let (lo, hi) = (
                min_of(cold.iter().chain(&hot).map(|p| p.1)),
                max_of(cold.iter().chain(&hot).map(|p| p.1)),
            );
            let mut panel = Panel::new(
                &format!("({}) {name}", if j == 0 { "a" } else { "b" }),
                &mach_desc,
                &format!("{name} (N/m)"),
                x_mach.clone(),
                padded(lo.min(0.0), hi),
            );
            panel.y_scientific = true;
            panel.lines.push(Line {
                label: "without heating".into(),
                points: cold,
                color: BLUE,
                stroke: Stroke::Solid,
                width: 3,
            });
            panel.lines.push(Line {
                label: "with heating (field of the flight Mach)".into(),
                points: hot,
                color: VERMILION,
                stroke: Stroke::Dashed,
                width: 3,
            });
            for h in &r.heating {
                panel.dots.push(Dot {
                    at: (h.mach, k(&h.cold)),
                    label: String::new(),
                    color: BLUE,
                    offset: (0, 0),
                });
                panel.dots.push(Dot {
                    at: (h.mach, k(&h.hot)),
                    label: format!(
                        "Ma {:.0} table: {:+.1} %",
                        h.mach,
                        100.0 * (k(&h.hot) / k(&h.cold) - 1.0)
                    ),
                    color: VERMILION,
                    offset: (-12, 6),
                });
            }
            panel.hmarks.push(Mark {
                at: 0.0,
                label: String::new(),
                color: DARK,
                height: 0.05,
                side: Side::Auto,
            });
            panel.legend = SeriesLabelPosition::LowerLeft;
            panels.push(panel);
        }
        out.push(Figure {
            name: "fig7-stiffness-heating".into(),
            title: "Fig. 7 — diagonal stiffness with and without aerodynamic heating (constant speed, full fuel)".into(),
            panels,
            notes: vec![
                "Scenarios scenarios/paper-heating-ma2.toml and -ma4.toml (dots: their states). Heated: ΔT of the reconstructed tables, linear in".into(),
                "Mach between the stations (0 at Ma 0, held beyond Ma 4); E = E₀(1 + α_E ΔT), α_E = −4×10⁻⁴ 1/K.".into(),
            ],
            size: (1600, 820),
        });
    }

    // Fig 8: f1 with and without heating.
    {
        let hi = max_of(r.sweep_cold.iter().flat_map(|p| {
            [
                p.first().diagonal_hz,
                p.first().undamped_hz,
                p.first().frequency_hz,
            ]
        }));
        let mut panel = Panel::new(
            "",
            &mach_desc,
            "first-mode frequency f₁ (Hz)",
            x_mach.clone(),
            padded(0.0, hi),
        );
        panel.lines = frequency_lines(
            &r.sweep_cold,
            |p| p.mach,
            [BLUE, BLUE, BLUE],
            "without heating: ",
        );
        panel.lines.extend(frequency_lines(
            &r.sweep_hot,
            |p| p.mach,
            [VERMILION, VERMILION, VERMILION],
            "with heating: ",
        ));
        for h in &r.heating {
            panel.dots.push(Dot {
                at: (h.mach, h.hot.first().diagonal_hz),
                label: format!(
                    "Ma {:.0}: {:+.1} Hz",
                    h.mach,
                    h.hot.first().diagonal_hz - h.cold.first().diagonal_hz
                ),
                color: VERMILION,
                offset: (-12, 6),
            });
            panel.dots.push(Dot {
                at: (h.mach, h.cold.first().diagonal_hz),
                label: String::new(),
                color: BLUE,
                offset: (0, 0),
            });
        }
        panel.legend = SeriesLabelPosition::LowerLeft;
        out.push(Figure {
            name: "fig8-f1-heating".into(),
            title: "Fig. 8 — first-mode frequency with and without aerodynamic heating (constant speed, full fuel)".into(),
            panels: vec![panel],
            notes: vec![
                "Solid: the paper's diagonal metric; dashed: undamped M⁻¹K; dotted: full model. Dots: the states of".into(),
                "scenarios/paper-heating-ma2.toml and -ma4.toml (temperature tables are reconstructions, Figs 5–6).".into(),
            ],
            size: (1400, 900),
        });
    }

    // Fig 9: f1 in the combined boost.
    {
        let pts = thin(&r.boost.points, 10);
        let hi = max_of(pts.iter().flat_map(|p| {
            [
                p.first().diagonal_hz,
                p.first().undamped_hz,
                p.first().frequency_hz,
            ]
        }));
        let mut panel = Panel::new(
            "",
            "Mach number in the boost (v(0) = 0, dv/dt = 200 m/s², 340 m/s)",
            "first-mode frequency f₁ (Hz)",
            0.0..6.0,
            padded(0.0, hi),
        );
        panel.lines.push(Line {
            label: "reference: diagonal, constant speed, full fuel, no heating (Fig. 3)".into(),
            points: r
                .sweep
                .iter()
                .filter(|p| p.mach <= 6.0)
                .map(|p| (p.mach, p.first().diagonal_hz))
                .collect(),
            color: GREY,
            stroke: Stroke::Solid,
            width: 2,
        });
        panel.lines.extend(frequency_lines(
            &pts,
            |p| p.mach,
            [BLUE, ORANGE, GREEN],
            "boost: ",
        ));
        panel.vmarks.push(Mark {
            at: PAPER_CRITICAL_MACH,
            label: format!("paper (constant speed): Ma {PAPER_CRITICAL_MACH}"),
            color: GREY,
            height: 0.05,
            side: Side::Auto,
        });
        if let Some(i) = &r.boost.summary.stiffness_critical {
            panel.vmarks.push(Mark {
                at: i.mach,
                label: format!("boost K(1,1) ≤ 0: Ma {:.3}", i.mach),
                color: VERMILION,
                height: 0.93,
                side: Side::Auto,
            });
        }
        panel.legend = SeriesLabelPosition::LowerLeft;
        out.push(Figure {
            name: "fig9-f1-boost".into(),
            title: "Fig. 9 — first-mode frequency in the combined boost (speed, mass loss, heating)".into(),
            panels: vec![panel],
            notes: vec![
                "Scenario scenarios/x51a-boost-ma6.toml: 0 → Ma 6 at 200 m/s² in 10.2 s, fuel on a, b burning at 8.4 kg/(m·s),".into(),
                "heating from the Ma 2 / Ma 4 tables. Frozen-time analyses every 1 ms of the flight, modes tracked by MAC.".into(),
            ],
            size: (1400, 900),
        });
    }

    // Campbell diagram.
    {
        let pts = thin(&r.sweep, 2);
        let n = pts[0].modes.len();
        let sigma_min = min_of(
            pts.iter()
                .flat_map(|p| p.modes.iter().map(|m| m.growth_rate_1_s)),
        )
        .min(-1.0);
        let sigma_max = max_of(
            pts.iter()
                .flat_map(|p| p.modes.iter().map(|m| m.growth_rate_1_s)),
        )
        .max(1.0);
        let lines: Vec<ColouredLine> = (0..n)
            .map(|j| ColouredLine {
                points: pts
                    .iter()
                    .map(|p| (p.mach, p.modes[j].frequency_hz, p.modes[j].growth_rate_1_s))
                    .collect(),
            })
            .collect();
        let hi = max_of(
            pts.iter()
                .flat_map(|p| p.modes.iter().map(|m| m.frequency_hz)),
        );
        let mut panel = Panel::new(
            "",
            &mach_desc,
            "full-model frequency ω/2π (Hz)",
            x_mach.clone(),
            0.0..hi * 1.06,
        );
        let mut ticks = nice_ticks(sigma_min, 0.0, 3);
        ticks.extend(
            nice_ticks(0.0, sigma_max, 5)
                .into_iter()
                .filter(|&t| t > 0.0),
        );
        // The ends of the scale, unless a round tick is already close.
        for end in [sigma_min.round(), sigma_max.round()] {
            let room = 0.1 * if end < 0.0 { -sigma_min } else { sigma_max };
            if ticks.iter().all(|t| (t - end).abs() > room) {
                ticks.push(end);
            }
        }
        panel.coloured = Some((
            lines,
            ColourScale {
                min: sigma_min,
                max: sigma_max,
                title: "growth rate\nσ (1/s)".into(),
                ticks,
            },
        ));
        for j in 0..n {
            let first = &pts[0];
            panel.dots.push(Dot {
                at: (first.mach, first.modes[j].frequency_hz),
                label: format!("mode {}", j + 1),
                color: DARK,
                offset: (10, -30),
            });
        }
        if let Some(m) = critical {
            panel.vmarks.push(Mark {
                at: m,
                label: format!("K(1,1) = 0: Ma {m:.3}"),
                color: DARK,
                height: 0.05,
                side: Side::Auto,
            });
        }
        out.push(Figure {
            name: "campbell-speed-sweep".into(),
            title: "Campbell diagram — all tracked modes of the full model vs speed, coloured by growth rate".into(),
            panels: vec![panel],
            notes: vec![
                "Scenario scenarios/paper-speed-sweep.toml (dv/dt = 0, full fuel, no heating). Red: σ > 0 (growing), blue: σ < 0 (decaying);".into(),
                "the colour scale has separate slopes below and above 0. A mode at 0 Hz is a real pair (non-oscillatory).".into(),
                "σ > 0 from the first step above v = 0: the paper's transport terms feed energy in at the free ends (DESIGN.md §9).".into(),
            ],
            size: (1500, 950),
        });
    }

    // g(t) of the boost.
    {
        let s = &r.boost.summary;
        let growth: Vec<(f64, f64)> = thin(&r.boost.growth, 5)
            .iter()
            .map(|&(t, _, g)| (t, g))
            .collect();
        let frozen: Vec<(f64, f64)> = thin(&r.boost.frozen_integral, 5);
        let t_end = growth.last().map_or(1.0, |p| p.0);
        let hi = max_of(growth.iter().chain(&frozen).map(|p| p.1));
        let threshold = s.onset_log_threshold;
        let mach_per_s = r
            .boost
            .growth
            .last()
            .map_or(0.0, |&(t, m, _)| if t > 0.0 { m / t } else { 0.0 });
        let mark =
            |i: &Option<Instant>, label: &str, color: RGBColor, height: f64| -> Option<Mark> {
                i.as_ref().map(|i| Mark {
                    at: i.time_s,
                    label: format!("{label}: t = {:.3} s, Ma {:.3}", i.time_s, i.mach),
                    color,
                    height,
                    side: Side::Auto,
                })
            };
        let mut full = Panel::new(
            "(a) whole flight",
            "time t (s)",
            "log-amplification g = ln(‖z(t)‖/‖z(0)‖)",
            0.0..t_end,
            0.0..hi * 1.1,
        );
        let mut zoom_end = s
            .onset
            .as_ref()
            .map_or(1.0, |i| i.time_s)
            .max(s.frozen_prediction.as_ref().map_or(0.0, |i| i.time_s))
            * 2.0;
        zoom_end = zoom_end.min(t_end);
        let lines = |points_g: Vec<(f64, f64)>, points_f: Vec<(f64, f64)>| {
            vec![
                Line {
                    label: "g(t), time domain (Magnus)".into(),
                    points: points_g,
                    color: BLUE,
                    stroke: Stroke::Solid,
                    width: 3,
                },
                Line {
                    label: "frozen-time prediction ∫₀ᵗ max σⱼ dt".into(),
                    points: points_f,
                    color: VERMILION,
                    stroke: Stroke::Dashed,
                    width: 3,
                },
            ]
        };
        full.lines = lines(growth.clone(), frozen.clone());
        full.legend = SeriesLabelPosition::UpperLeft;
        full.top_axis = Some(Secondary {
            desc: "Mach".into(),
            scale: mach_per_s,
            offset: 0.0,
        });
        let zoom_g: Vec<(f64, f64)> = r
            .boost
            .growth
            .iter()
            .filter(|p| p.0 <= zoom_end)
            .map(|&(t, _, g)| (t, g))
            .collect();
        let zoom_f: Vec<(f64, f64)> = r
            .boost
            .frozen_integral
            .iter()
            .filter(|p| p.0 <= zoom_end)
            .copied()
            .collect();
        let zoom_hi = max_of(zoom_g.iter().chain(&zoom_f).map(|p| p.1)).max(threshold);
        let mut zoom = Panel::new(
            "(b) near the onset",
            "time t (s)",
            "g",
            0.0..zoom_end,
            0.0..zoom_hi * 1.15,
        );
        zoom.lines = lines(zoom_g, zoom_f);
        zoom.hmarks.push(Mark {
            at: threshold,
            label: format!("ln(threshold) = ln 1000 = {threshold:.3}"),
            color: DARK,
            height: 0.05,
            side: Side::Auto,
        });
        zoom.vmarks.extend(mark(&s.onset, "onset", BLUE, 0.55));
        zoom.vmarks
            .extend(mark(&s.frozen_prediction, "frozen", VERMILION, 0.05));
        zoom.legend = SeriesLabelPosition::UpperLeft;
        zoom.top_axis = Some(Secondary {
            desc: "Mach".into(),
            scale: mach_per_s,
            offset: 0.0,
        });
        out.push(Figure {
            name: "boost-log-growth".into(),
            title: "Boost 0 → Ma 6 in the time domain: transient growth and instability onset".into(),
            panels: vec![full, zoom],
            notes: vec![
                format!(
                    "Scenario scenarios/x51a-boost-ma6.toml, {} elastic modes, z(0) = [1,…,1, 0,…,0]/√n. Onset: first t with g ≥ ln 1000; final g = {:.1}.",
                    s.modes, s.final_log_growth
                ),
                "The frozen-time prediction integrates the largest growth rate of the frozen-time eigenvalues along the flight.".into(),
            ],
            size: (1700, 860),
        });
    }
    out
}

/// About `count` round tick values in [lo, hi].
fn nice_ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let span = hi - lo;
    let raw = span / count as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

// ---------------------------------------------------------------------------------------------
// Drawing (any plotters backend).

static FONT_BYTES: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Register the bundled DejaVu Sans as "sans-serif" (once).
fn register_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(anyhow!("assets/fonts/DejaVuSans.ttf: not a usable font"))
    }
}

fn plot_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> anyhow::Error {
    anyhow!("drawing failed: {e}")
}

fn sci(v: &f64) -> String {
    if *v == 0.0 {
        return "0".into();
    }
    let e = v.abs().log10().floor() as i32;
    let m = v / 10f64.powi(e);
    format!("{m:.1}e{e}")
}

fn plain(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}").trim_end_matches(".0").to_string()
    } else {
        let s = format!("{v:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Draw a figure onto a drawing area.
pub fn draw_figure<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> Result<()> {
    root.fill(&WHITE).map_err(plot_error)?;
    let (_, height) = root.dim_in_pixel();
    let notes_px = (fig.notes.len() as u32) * (NOTE_PX + 8) + 16;
    let (top, notes) = root.split_vertically(height - notes_px);
    let body = top
        .titled(&fig.title, (FONT, TITLE_PX).into_font().color(&DARK))
        .map_err(plot_error)?;
    for (k, line) in fig.notes.iter().enumerate() {
        notes
            .draw(&Text::new(
                line.as_str(),
                (24, 4 + k as i32 * (NOTE_PX as i32 + 8)),
                (FONT, NOTE_PX).into_font().color(&DARK),
            ))
            .map_err(plot_error)?;
    }
    let areas = body.split_evenly((1, fig.panels.len()));
    for (area, panel) in areas.iter().zip(&fig.panels) {
        draw_panel(area, panel)?;
    }
    Ok(())
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> Result<()> {
    let (chart_area, bar_area) = if panel.coloured.is_some() {
        let (w, _) = area.dim_in_pixel();
        let (a, b) = area.split_horizontally(w - 190);
        (a, Some(b))
    } else {
        (area.clone(), None)
    };
    let mut builder = ChartBuilder::on(&chart_area);
    builder
        .margin(14)
        .margin_right(30)
        .x_label_area_size(64)
        .y_label_area_size(if panel.y_scientific { 120 } else { 96 });
    if !panel.title.is_empty() {
        builder.caption(&panel.title, (FONT, CAPTION_PX).into_font().color(&DARK));
    }
    if panel.top_axis.is_some() {
        builder.top_x_label_area_size(64);
    }
    if panel.right_axis.is_some() {
        builder.right_y_label_area_size(110);
    }
    let chart = builder
        .build_cartesian_2d(panel.x.clone(), panel.y.clone())
        .map_err(plot_error)?;
    if panel.top_axis.is_some() || panel.right_axis.is_some() {
        // The secondary coordinates take over the top and right label areas; set them before the
        // primary mesh is drawn, or the primary labels are drawn there too.
        let map = |s: &Option<Secondary>, r: &Range<f64>| match s {
            Some(s) => (r.start * s.scale + s.offset)..(r.end * s.scale + s.offset),
            None => r.clone(),
        };
        let mut dual = chart.set_secondary_coord(
            map(&panel.top_axis, &panel.x),
            map(&panel.right_axis, &panel.y),
        );
        draw_primary(&mut dual, panel)?;
        let mut axes = dual.configure_secondary_axes();
        axes.label_style((FONT, TICK_PX).into_font().color(&DARK))
            .axis_desc_style((FONT, DESC_PX).into_font().color(&DARK))
            .x_label_formatter(&plain)
            .y_label_formatter(&plain);
        if let Some(s) = &panel.top_axis {
            axes.x_desc(s.desc.as_str());
        }
        if let Some(s) = &panel.right_axis {
            axes.y_desc(s.desc.as_str());
        }
        axes.draw().map_err(plot_error)?;
    } else {
        let mut chart = chart;
        draw_primary(&mut chart, panel)?;
    }
    if let (Some(bar), Some((_, scale))) = (bar_area, &panel.coloured) {
        draw_colour_bar(&bar, scale)?;
    }
    Ok(())
}

/// Width of a text in pixels (the layout estimate of the font).
fn text_width(font: &FontDesc<'_>, text: &str) -> i32 {
    font.box_size(text)
        .map_or(text.chars().count() as i32 * 10, |(w, _)| w as i32)
}

fn draw_primary<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
) -> Result<()> {
    let y_fmt: &dyn Fn(&f64) -> String = if panel.y_scientific { &sci } else { &plain };
    chart
        .configure_mesh()
        .x_desc(panel.x_desc.as_str())
        .y_desc(panel.y_desc.as_str())
        .axis_desc_style((FONT, DESC_PX).into_font().color(&DARK))
        .label_style((FONT, TICK_PX).into_font().color(&DARK))
        .x_label_formatter(&plain)
        .y_label_formatter(y_fmt)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .x_labels(10)
        .y_labels(9)
        .draw()
        .map_err(plot_error)?;

    let (x0, x1) = (panel.x.start, panel.x.end);
    let (y0, y1) = (panel.y.start, panel.y.end);
    let plot_w = chart.plotting_area().dim_in_pixel().0 as f64;
    let px_per_x = plot_w / (x1 - x0);
    let label_font = (FONT, LEGEND_PX).into_font();
    // Reference lines first, so the data draw over them.
    for m in &panel.hmarks {
        let style = ShapeStyle::from(&m.color).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, m.at), (x1, m.at)],
                10,
                6,
                style,
            ))
            .map_err(plot_error)?;
        if !m.label.is_empty() {
            let x = x0 + m.height * (x1 - x0);
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((x, m.at))
                        + Text::new(
                            m.label.clone(),
                            (4, -26),
                            label_font.clone().color(&m.color),
                        ),
                ))
                .map_err(plot_error)?;
        }
    }
    for m in panel.vmarks.iter().filter(|m| m.at >= x0 && m.at <= x1) {
        let style = ShapeStyle::from(&m.color).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(m.at, y0), (m.at, y1)],
                10,
                6,
                style,
            ))
            .map_err(plot_error)?;
        let y = y0 + m.height * (y1 - y0);
        // Right of the line when the label fits there, else left of it.
        let width = text_width(&label_font, &m.label);
        let room = ((x1 - m.at) * px_per_x) as i32;
        let dx = if m.side == Side::Auto && width + 12 < room {
            6
        } else {
            -6 - width
        };
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((m.at, y))
                    + Text::new(
                        m.label.clone(),
                        (dx, -10),
                        label_font.clone().color(&m.color),
                    ),
            ))
            .map_err(plot_error)?;
    }

    if let Some((lines, scale)) = &panel.coloured {
        for line in lines {
            for w in line.points.windows(2) {
                let color = scale.colour(0.5 * (w[0].2 + w[1].2));
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(w[0].0, w[0].1), (w[1].0, w[1].1)],
                        color.stroke_width(5),
                    )))
                    .map_err(plot_error)?;
            }
        }
    }

    for line in &panel.lines {
        let style = ShapeStyle::from(&line.color).stroke_width(line.width);
        let pts = line.points.clone();
        let anno = match line.stroke {
            Stroke::Solid => chart.draw_series(LineSeries::new(pts, style)),
            Stroke::Dashed => chart.draw_series(DashedLineSeries::new(pts, 14, 8, style)),
            Stroke::Dotted => chart.draw_series(DashedLineSeries::new(pts, 3, 6, style)),
        }
        .map_err(plot_error)?;
        let stroke = line.stroke;
        anno.label(line.label.clone()).legend(move |(x, y)| {
            let (size, gap) = match stroke {
                Stroke::Solid => (60, 1),
                Stroke::Dashed => (14, 8),
                Stroke::Dotted => (3, 6),
            };
            DashedPathElement::new(vec![(x, y), (x + 44, y)], size, gap, style)
        });
    }

    for d in &panel.dots {
        chart
            .draw_series(std::iter::once(Circle::new(
                d.at,
                7,
                ShapeStyle::from(&d.color).filled(),
            )))
            .map_err(plot_error)?;
        if !d.label.is_empty() {
            let (dx, dy) = d.offset;
            let dx = if dx < 0 {
                dx - text_width(&label_font, &d.label)
            } else {
                dx
            };
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(d.at)
                        + Text::new(
                            d.label.clone(),
                            (dx, dy),
                            label_font.clone().color(&d.color),
                        ),
                ))
                .map_err(plot_error)?;
        }
    }

    if !panel.lines.is_empty() {
        chart
            .configure_series_labels()
            .position(panel.legend.clone())
            .margin(12)
            .legend_area_size(52)
            .label_font((FONT, LEGEND_PX).into_font().color(&DARK))
            .background_style(WHITE.mix(0.92))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(plot_error)?;
    }
    Ok(())
}

fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: &ColourScale,
) -> Result<()> {
    let h = area.dim_in_pixel().1 as i32;
    let (top, bottom) = (90, h - 100);
    let (left, right) = (24, 54);
    let font = (FONT, TICK_PX).into_font().color(&DARK);
    for (k, line) in scale.title.split('\n').enumerate() {
        area.draw(&Text::new(
            line.to_string(),
            (8, 20 + 24 * k as i32),
            (FONT, LEGEND_PX).into_font().color(&DARK),
        ))
        .map_err(plot_error)?;
    }
    let y_of = |u: f64| bottom - ((u + 1.0) / 2.0 * (bottom - top) as f64).round() as i32;
    let steps = 200;
    for k in 0..steps {
        let u0 = -1.0 + 2.0 * k as f64 / steps as f64;
        let u1 = -1.0 + 2.0 * (k + 1) as f64 / steps as f64;
        let mid = 0.5 * (u0 + u1);
        let value = if mid < 0.0 {
            -mid * scale.min
        } else {
            mid * scale.max
        };
        area.draw(&Rectangle::new(
            [(left, y_of(u1)), (right, y_of(u0))],
            scale.colour(value).filled(),
        ))
        .map_err(plot_error)?;
    }
    area.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        DARK.stroke_width(1),
    ))
    .map_err(plot_error)?;
    for &t in &scale.ticks {
        let y = y_of(scale.normalise(t));
        area.draw(&PathElement::new(
            vec![(right, y), (right + 8, y)],
            DARK.stroke_width(2),
        ))
        .map_err(plot_error)?;
        area.draw(&Text::new(
            plain(&t),
            (right + 14, y - (TICK_PX as i32) / 2),
            font.clone(),
        ))
        .map_err(plot_error)?;
    }
    Ok(())
}

/// Write `DIR/NAME.png` and `DIR/NAME.svg`.
pub fn render(fig: &Figure, dir: &Path) -> Result<[PathBuf; 2]> {
    register_font()?;
    let png = dir.join(format!("{}.png", fig.name));
    let svg = dir.join(format!("{}.svg", fig.name));
    {
        let root = BitMapBackend::new(&png, fig.size).into_drawing_area();
        draw_figure(&root, fig).with_context(|| format!("{}", png.display()))?;
        root.present()
            .map_err(plot_error)
            .with_context(|| format!("{}: cannot write", png.display()))?;
    }
    {
        let root = SVGBackend::new(&svg, fig.size).into_drawing_area();
        draw_figure(&root, fig).with_context(|| format!("{}", svg.display()))?;
        root.present()
            .map_err(plot_error)
            .with_context(|| format!("{}: cannot write", svg.display()))?;
    }
    Ok([png, svg])
}

// ---------------------------------------------------------------------------------------------
// The validation page.

/// Format of a Mach number on the page.
pub fn fmt_mach(m: f64) -> String {
    format!("{m:.3}")
}

/// Format of a frequency on the page.
pub fn fmt_hz(f: f64) -> String {
    format!("{f:.2}")
}

/// Format of λⱼl on the page.
pub fn fmt_lambda(l: f64) -> String {
    format!("{l:.10}")
}

/// Format of the divergence speed γ on the page.
pub fn fmt_gamma(g: f64) -> String {
    format!("{g:.6}")
}

/// Format of a relative difference or residual on the page.
pub fn fmt_rel(r: f64) -> String {
    format!("{r:.1e}")
}

fn fmt_opt_mach(m: Option<f64>) -> String {
    m.map_or_else(
        || format!("none up to Ma {SWEEP_END_MACH}"),
        |m| format!("Ma {}", fmt_mach(m)),
    )
}

fn fmt_instant(i: &Option<Instant>) -> String {
    i.as_ref().map_or_else(
        || "none".into(),
        |i| format!("t = {:.3} s, Ma {}", i.time_s, fmt_mach(i.mach)),
    )
}

fn pct(hot: f64, cold: f64) -> String {
    format!("{:+.2} %", 100.0 * (hot / cold - 1.0))
}

/// The page, with images at `image_prefix` + name + ".png".
pub fn validation_markdown(r: &Results, image_prefix: &str) -> String {
    let img = |name: &str, alt: &str| format!("![{alt}]({image_prefix}{name}.png)");
    let mut page = String::new();
    let w = &mut page;
    let _ = writeln!(
        w,
        "# Validation: hyperbeam against the paper and closed forms\n"
    );
    let _ = writeln!(
        w,
        "Generated by `hyperbeam figures` — do not edit by hand. Every number on this page is computed by the library \
         when the page is generated; the paper's values are the only numbers typed in (in `src/figures.rs`, with their \
         source). Figures: PNG (embedded) and SVG beside them.\n"
    );
    let _ = writeln!(
        w,
        "Model: the paper's Galerkin beam (DESIGN.md §3) of the X-51A-like vehicle (`assets/vehicles/x51a.toml`), paper \
         basis (elastic free-free modes only), {} elastic modes, Mach = v / {:.0} m/s. Three frequencies are shown \
         (DESIGN.md §4): **diagonal** √(Kⱼⱼ/Mⱼⱼ)/2π — the paper's metric; **undamped** — eigenvalues of M⁻¹K; \
         **full** — the state-space eigenvalues σ ± iω including C, tracked across the sweep by MAC.\n",
        r.modes, r.sound_m_s
    );

    // --- Paper claims.
    let _ = writeln!(w, "## The paper's claims\n");
    let _ = writeln!(
        w,
        "| Claim (paper §2) | Paper | hyperbeam | Difference | Figure |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|");
    if let Some(m) = r.critical_mach_k11 {
        let _ = writeln!(
            w,
            "| Critical speed: K(1,1) = 0 (v̇ = 0, full fuel, no heating) | about Ma {PAPER_CRITICAL_MACH} | Ma {} | {:+.3} Ma ({:+.1} %) | [Figs 2–3](#figs-23-constant-speed) |",
            fmt_mach(m),
            m - PAPER_CRITICAL_MACH,
            100.0 * (m / PAPER_CRITICAL_MACH - 1.0)
        );
    }
    let (d_rise, u_rise, f_rise) = r.mass_loss_rise_hz();
    let first2 = r.mass_case2[0].first();
    let last2 = r.mass_case2[r.mass_case2.len() - 1].first();
    let t_last = r.mass_case2[r.mass_case2.len() - 1].t_s;
    let _ = writeln!(
        w,
        "| Mass loss raises f₁ (diagonal, full → empty fuel, v = 0, v̇ = 45 m/s²) | about {PAPER_MASS_LOSS_RISE_HZ:.0} Hz | {} Hz ({} → {} Hz) | {:+.2} Hz ({:+.1} %) | [Fig. 4](#fig-4-mass-loss) |",
        fmt_hz(d_rise),
        fmt_hz(first2.diagonal_hz),
        fmt_hz(last2.diagonal_hz),
        d_rise - PAPER_MASS_LOSS_RISE_HZ,
        100.0 * (d_rise / PAPER_MASS_LOSS_RISE_HZ - 1.0)
    );
    for h in &r.heating {
        let _ = writeln!(
            w,
            "| Heating lowers K(1,1), K(2,2), f₁ at Ma {:.0} (table max {:.0} K) | lower (no value given) | K(1,1) {}, K(2,2) {}, f₁ {} → {} Hz | {}: {} | [Figs 7–8](#figs-58-heating) |",
            h.mach,
            h.t_max_k,
            pct(h.hot.k11, h.cold.k11),
            pct(h.hot.k22, h.cold.k22),
            fmt_hz(h.cold.first().diagonal_hz),
            fmt_hz(h.hot.first().diagonal_hz),
            if h.hot.k11 < h.cold.k11
                && h.hot.k22 < h.cold.k22
                && h.hot.first().diagonal_hz < h.cold.first().diagonal_hz
            {
                "agrees"
            } else {
                "DISAGREES"
            },
            format_args!(
                "f₁ {:+.2} Hz",
                h.hot.first().diagonal_hz - h.cold.first().diagonal_hz
            )
        );
    }
    let boost = &r.boost;
    let b0 = boost.points[0].first();
    let crit = boost.summary.stiffness_critical.as_ref();
    let _ = writeln!(
        w,
        "| Combined boost: f₁ falls significantly towards hypersonic speed; a critical speed exists | qualitative (Fig. 9) | f₁ {} Hz at Ma 0 → {} Hz at Ma 4 → 0 (K(1,1) ≤ 0) at {} | {} | [Fig. 9](#fig-9-combined-boost) |",
        fmt_hz(b0.diagonal_hz),
        fmt_hz(r.boost_at(4.0).first().diagonal_hz),
        crit.map_or_else(|| "never".into(), |i| format!("Ma {}", fmt_mach(i.mach))),
        crit.map_or_else(
            || "no critical speed reached".into(),
            |i| format!(
                "agrees; {:+.3} Ma from the constant-speed, full-fuel, unheated value",
                i.mach - r.critical_mach_k11.unwrap_or(f64::NAN)
            )
        )
    );
    let (c2, b2) = (
        r.sweep_at(2.0).first().diagonal_hz,
        r.boost_at(2.0).first().diagonal_hz,
    );
    let (c4, b4) = (
        r.sweep_at(4.0).first().diagonal_hz,
        r.boost_at(4.0).first().diagonal_hz,
    );
    let _ = writeln!(
        w,
        "| Conclusion (4): in the boost mass loss (raises f₁) and heating (lowers f₁) act against each other; both set the net | qualitative | diagonal f₁ in the boost vs constant speed, full fuel, unheated: {} vs {} Hz at Ma 2, {} vs {} Hz at Ma 4 | net {:+.2} Hz, {:+.2} Hz: {} | [Fig. 9](#fig-9-combined-boost) |\n",
        fmt_hz(b2),
        fmt_hz(c2),
        fmt_hz(b4),
        fmt_hz(c4),
        b2 - c2,
        b4 - c4,
        if b2 < c2 && b4 < c4 {
            "heating (and the 200 m/s² axial load) outweigh the mass loss here"
        } else if b2 > c2 && b4 > c4 {
            "the mass loss outweighs the heating here"
        } else {
            "the balance changes along the boost"
        }
    );

    // --- Figures.
    let _ = writeln!(w, "### Figs 2–3: constant speed\n");
    let _ = writeln!(
        w,
        "K(1,1) = 0 at Ma {} and K(2,2) = 0 at {} (exact: Kⱼⱼ is affine in v²). The full model tells a different story \
         from the diagonal metric: some mode grows (σ > 0) from {} on; full-model mode 1 stops oscillating (a real \
         pair) at {}. M⁻¹K (not symmetric: the v² terms) — first real eigenvalue ≤ 0: {}; first complex pair (two \
         modes coalesced): {} unheated, {} heated (first sweep points, step {SWEEP_STEP_MACH}).\n",
        r.critical_mach_k11.map_or_else(|| "never".into(), fmt_mach),
        fmt_opt_mach(r.critical_mach_k22),
        fmt_opt_mach(r.first_growth_mach()),
        fmt_opt_mach(r.first_real_pair_mach()),
        fmt_opt_mach(r.undamped_divergence_mach()),
        fmt_opt_mach(r.sweep.iter().find(|p| p.undamped_complex).map(|p| p.mach)),
        fmt_opt_mach(
            r.sweep_hot
                .iter()
                .find(|p| p.undamped_complex)
                .map(|p| p.mach)
        )
    );
    let _ = writeln!(
        w,
        "{}\n",
        img("fig2-stiffness-vs-speed", "Fig. 2: K(1,1), K(2,2) vs Mach")
    );
    let _ = writeln!(w, "{}\n", img("fig3-f1-vs-speed", "Fig. 3: f1 vs Mach"));
    let _ = writeln!(
        w,
        "| Mach | K(1,1) (N/m) | f₁ diagonal (Hz) | f₁ undamped (Hz) | f₁ full (Hz) | max σ (1/s) |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|---|");
    for mach in [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0] {
        let p = r.sweep_at(mach);
        let _ = writeln!(
            w,
            "| {:.1} | {:.4e} | {} | {} | {} | {:.2} |",
            p.mach,
            p.k11,
            fmt_hz(p.first().diagonal_hz),
            fmt_hz(p.first().undamped_hz),
            fmt_hz(p.first().frequency_hz),
            p.max_growth_rate_1_s
        );
    }
    let _ = writeln!(w);

    let _ = writeln!(w, "### Fig. 4: mass loss\n");
    let c1 = (
        r.mass_case1[0].first().diagonal_hz,
        r.mass_case1[r.mass_case1.len() - 1].first().diagonal_hz,
    );
    let _ = writeln!(
        w,
        "Case 2 (8.4 kg/(m·s) on a and b): fuel runs out at t = {} s; from t = 0 to t = {t_last:.1} s the diagonal f₁ rises \
         by {} Hz, the undamped by {} Hz and the full-model by {} Hz. Case 1 (fuel constant): f₁ stays at {} Hz \
         (change {:+.3} Hz).\n",
        r.burnout_s
            .map_or_else(|| "never".into(), |t| format!("{t:.3}")),
        fmt_hz(d_rise),
        fmt_hz(u_rise),
        fmt_hz(f_rise),
        fmt_hz(c1.0),
        c1.1 - c1.0
    );
    let _ = writeln!(
        w,
        "{}\n",
        img("fig4-f1-mass-loss", "Fig. 4: f1 vs time, mass loss")
    );

    let _ = writeln!(w, "### Figs 5–8: heating\n");
    let _ = writeln!(
        w,
        "**The temperature tables are reconstructions**, not the paper's data (its Figs 5–6 are not available; only their \
         maxima, 880 K and 1031 K, are). They are prescribed input, not derived from the Mach number (DESIGN.md §6, §9).\n"
    );
    let _ = writeln!(
        w,
        "| State | K(1,1) cold → hot (N/m) | K(2,2) cold → hot (N/m) | f₁ diagonal cold → hot (Hz) | f₁ full cold → hot (Hz) |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|");
    for h in &r.heating {
        let _ = writeln!(
            w,
            "| `{}` (Ma {:.0}) | {:.4e} → {:.4e} ({}) | {:.4e} → {:.4e} ({}) | {} → {} | {} → {} |",
            h.scenario,
            h.mach,
            h.cold.k11,
            h.hot.k11,
            pct(h.hot.k11, h.cold.k11),
            h.cold.k22,
            h.hot.k22,
            pct(h.hot.k22, h.cold.k22),
            fmt_hz(h.cold.first().diagonal_hz),
            fmt_hz(h.hot.first().diagonal_hz),
            fmt_hz(h.cold.first().frequency_hz),
            fmt_hz(h.hot.first().frequency_hz)
        );
    }
    let _ = writeln!(w);
    let _ = writeln!(
        w,
        "{}\n",
        img(
            "fig5-temperature-ma2",
            "Fig. 5: temperature table at Ma 2 (reconstruction)"
        )
    );
    let _ = writeln!(
        w,
        "{}\n",
        img(
            "fig6-temperature-ma4",
            "Fig. 6: temperature table at Ma 4 (reconstruction)"
        )
    );
    let _ = writeln!(
        w,
        "{}\n",
        img(
            "fig7-stiffness-heating",
            "Fig. 7: K(1,1), K(2,2) with and without heating"
        )
    );
    let _ = writeln!(
        w,
        "{}\n",
        img("fig8-f1-heating", "Fig. 8: f1 with and without heating")
    );

    let _ = writeln!(w, "### Fig. 9: combined boost\n");
    let s = &boost.summary;
    let _ = writeln!(
        w,
        "`{}`: {} frozen-time analyses along the flight and a time-domain run ({:?} integrator, {} steps). K(1,1) ≤ 0 at \
         {}; M⁻¹K divergence at {}; instability onset (g ≥ ln {}) at {}; frozen-time prediction at {}; final g = {:.1}.\n",
        boost.scenario,
        s.tracking_instants,
        s.integrator,
        s.steps,
        fmt_instant(&s.stiffness_critical),
        fmt_instant(&s.divergence),
        (s.onset_log_threshold.exp()).round(),
        fmt_instant(&s.onset),
        fmt_instant(&s.frozen_prediction),
        s.final_log_growth
    );
    let _ = writeln!(
        w,
        "{}\n",
        img("fig9-f1-boost", "Fig. 9: f1 vs Mach in the boost")
    );

    // --- Closed-form checks.
    let _ = writeln!(w, "## Closed-form checks\n");
    let _ = writeln!(w, "| Check | Published / exact | hyperbeam | Difference |");
    let _ = writeln!(w, "|---|---|---|---|");
    for (j, (&ours, &published)) in r.lambda_l.iter().zip(&BLEVINS_LAMBDA_L).enumerate() {
        let _ = writeln!(
            w,
            "| λ{}l, root of cosh·cos = 1 (Blevins 1979, Table 8-1) | {published} | {} | {} |",
            j + 1,
            fmt_lambda(ours),
            fmt_rel(ours - published)
        );
    }
    for (j, &(exact, omega)) in r.uniform_omegas.iter().enumerate() {
        let _ = writeln!(
            w,
            "| Uniform beam (EI = ρA = l = 1) at rest: ω{} = (λ{}l)² (rad/s) | {exact:.8} | {omega:.8} | {} relative |",
            j + 1,
            j + 1,
            fmt_rel((omega - exact) / exact)
        );
    }
    let tau = std::f64::consts::TAU;
    for &(n, gamma) in &r.divergence_gamma {
        let _ = writeln!(
            w,
            "| Uniform beam: undamped mode 1 diverges at γ = v·l·√(ρA/EI) = 2π ({n} modes) | {} | {} | {} relative |",
            fmt_gamma(tau),
            fmt_gamma(gamma),
            fmt_rel((gamma - tau) / tau)
        );
    }
    for &(fuel, residual, _) in &r.boundary {
        let _ = writeln!(
            w,
            "| C + Cᵀ = 2v[ρφᵢφⱼ]₀ˡ, X-51A-like vehicle at Ma 3, fuel {fuel:.1} kg/m, 10 modes | 0 | {} relative residual | {} |",
            fmt_rel(residual),
            fmt_rel(residual)
        );
    }
    let _ = writeln!(w);
    let _ = writeln!(
        w,
        "The differences to Blevins are the rounding of his nine published digits. The uniform-beam divergence converges \
         from above as modes are added. The boundary identity holds only with the point terms of ρₓ at the fuel edge \
         (x = 3.5 m) and at the section jump (x = 6 m).\n"
    );

    // --- §9.
    let _ = writeln!(w, "## Properties to keep in mind (DESIGN.md §9)\n");
    let share = r.boundary.first().map_or(f64::NAN, |b| b.2);
    let p05 = r.sweep_at(0.5);
    let _ = writeln!(
        w,
        "- **The paper's model grows at any v > 0.** C + Cᵀ = 2v[ρφφ]₀ˡ is not zero (‖C + Cᵀ‖/‖C‖ = {share:.3} at Ma 3, full \
         fuel): energy enters or leaves at the free ends, and the heavier aft end makes the full model grow from the first \
         sweep step on ({}), long before K(1,1) = 0: the largest σ is {:.1} 1/s at Ma 0.5 (amplitude ×e every {:.1} ms). \
         This is the paper's model, reported as it is, not \"fixed\".",
        fmt_opt_mach(r.first_growth_mach()),
        p05.max_growth_rate_1_s,
        1000.0 / p05.max_growth_rate_1_s
    );
    let _ = writeln!(
        w,
        "- **The three frequencies differ.** The paper's diagonal metric ignores coupling and C; at Ma 4 it gives {} Hz where \
         the undamped model gives {} Hz and the full model {} Hz.",
        fmt_hz(r.sweep_at(4.0).first().diagonal_hz),
        fmt_hz(r.sweep_at(4.0).first().undamped_hz),
        fmt_hz(r.sweep_at(4.0).first().frequency_hz)
    );
    let _ = writeln!(
        w,
        "- **The thermal tables are reconstructions** (Figs 5–6): the heating numbers above depend on that choice; only the \
         tables' maxima come from the paper."
    );
    let _ = writeln!(
        w,
        "- **The transport terms are questionable for a free-flying body**; the `body_frame` preset switches them off. \
         **The paper's basis** holds only elastic modes of a uniform beam (a constrained problem for this non-uniform \
         vehicle); `basis = \"with_rigid_modes\"` adds the rigid-body modes. Both are off here, to reproduce the paper.\n"
    );

    // --- Beyond the paper.
    let _ = writeln!(w, "## Beyond the paper\n");
    let _ = writeln!(
        w,
        "{}\n",
        img(
            "campbell-speed-sweep",
            "Campbell diagram of the full model, coloured by growth rate"
        )
    );
    let _ = writeln!(
        w,
        "{}\n",
        img(
            "boost-log-growth",
            "Boost: log-amplification g(t), onset and frozen-time prediction"
        )
    );
    let _ = writeln!(
        w,
        "Regenerate with `cargo run --release -- figures` (this page and `docs/figures/`) or `hyperbeam figures --out DIR`."
    );
    page
}

// ---------------------------------------------------------------------------------------------
// The command.

/// `hyperbeam figures`.
pub fn figures_command(args: &FiguresArgs) -> Result<ExitCode> {
    let clock = std::time::Instant::now();
    let (page_dir, image_dir, prefix) = match &args.out {
        Some(dir) => (dir.clone(), dir.clone(), String::new()),
        None => (
            PathBuf::from("docs"),
            PathBuf::from("docs/figures"),
            "figures/".to_string(),
        ),
    };
    for dir in [&page_dir, &image_dir] {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create directory", dir.display()))?;
    }
    register_font()?;
    const STAGES: u64 = 5;
    let bar = if std::io::stdout().is_terminal() {
        let bar = ProgressBar::new(STAGES);
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar
    } else {
        ProgressBar::hidden()
    };
    let results = compute(&args.scenarios, &bar)?;
    let figs = figures(&results);
    bar.set_length(STAGES + figs.len() as u64 + 1);
    let mut written = Vec::new();
    for fig in &figs {
        bar.set_message(format!("drawing {}", fig.name));
        written.extend(render(fig, &image_dir)?);
        bar.inc(1);
    }
    let page = page_dir.join("validation.md");
    std::fs::write(&page, validation_markdown(&results, &prefix))
        .with_context(|| format!("{}: cannot write", page.display()))?;
    bar.inc(1);
    bar.finish_and_clear();
    println!(
        "{} figures ({} files) in {}, page {}",
        figs.len(),
        written.len(),
        image_dir.display(),
        page.display()
    );
    println!("wall time {:.2} s", clock.elapsed().as_secs_f64());
    Ok(ExitCode::SUCCESS)
}
