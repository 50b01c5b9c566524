//! The computations behind the figures and the page: frozen-time sweeps and flights, the boost
//! in the time domain and the closed-form checks, gathered in [`Results`] by [`compute`].

use super::paper::{
    BLEVINS_LAMBDA_L, FLIGHT_CASES, MASS_LOSS_STEP_S, SWEEP_END_MACH, SWEEP_STEP_MACH,
};
use crate::scenario::Scenario;
use anyhow::{Context, Result, bail};
use indicatif::ProgressBar;
use std::path::Path;
use structure::basis::free_free_root;
use structure::frozen::{self, BoundaryIdentity, SweepFindings};
use structure::reference::uniform_beam;
use structure::tracking::{ModeTracker, TrackedMode};
use structure::{LoadState, ModeKind, ModelSwitches, StructuralModel, analyze};

mod boost;
mod flight_heating;
mod loads;
pub use boost::{BoostRun, FrozenIntegralSample, GrowthSample, run_boost};
pub use flight_heating::{FlightHeating, HeatingRun, flight_heating, read_measured};
pub use loads::{LoadChecks, load_checks};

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

/// One frozen-time analysis of a sweep or a flight, as the figures draw it.
#[derive(Clone, Debug, PartialEq)]
pub struct FigurePoint {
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

impl FigurePoint {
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

    /// The figures' view of one point of a frozen-time study.
    fn from_study(p: &frozen::FrozenPoint, rigid: usize) -> Self {
        let flags = (p.frozen.is_divergent(), p.frozen.undamped_coalesced());
        Self::from_tracked(
            p.t_s,
            p.mach,
            &p.frozen.k_diagonal,
            rigid,
            &p.tracked,
            flags,
        )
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

/// The figures' points of a frozen-time study of `model`.
fn figure_points(study: &[frozen::FrozenPoint], model: &StructuralModel) -> Vec<FigurePoint> {
    let rigid = model.basis().rigid_count();
    study
        .iter()
        .map(|p| FigurePoint::from_study(p, rigid))
        .collect()
}

/// [`frozen::speed_sweep`] as figure points.
fn speed_sweep(
    model: &StructuralModel,
    base: &LoadState,
    sound_m_s: f64,
    machs: &[f64],
    weights: &(dyn Fn(f64) -> Vec<f64> + Sync),
) -> Result<Vec<FigurePoint>> {
    let study = frozen::speed_sweep(model, base, sound_m_s, machs, weights)?;
    Ok(figure_points(&study, model))
}

/// [`frozen::along_flight`] of a scenario's flight as figure points.
fn along_flight(
    scenario: &Scenario,
    model: &StructuralModel,
    times: &[f64],
    hold_speed_m_s: Option<f64>,
) -> Result<Vec<FigurePoint>> {
    let study = frozen::along_flight(&scenario.flight, model, times, hold_speed_m_s)?;
    Ok(figure_points(&study, model))
}

/// The load of a scenario's flight at t = 0 (its constant state for the constant-speed cases).
pub fn initial_load(scenario: &Scenario) -> Result<(LoadState, f64, f64)> {
    let f = scenario.flight.integrator().state_at(0.0)?;
    Ok((LoadState::from_flight(&f), f.mach, f.speed_of_sound_m_s))
}

/// The uniform beam's (EI = ρA = l = 1) first divergence of the undamped model, by bisection
/// between γ = 5 and 7 (40 halvings; docs/model.md §8: γ = 2π).
fn uniform_divergence_gamma(modes: usize) -> Result<f64> {
    let model = StructuralModel::new(&uniform_beam(), ModelSwitches::default(), modes, vec![]);
    frozen::first_divergence_speed(&model, &LoadState::default(), (5.0, 7.0), 40)?.with_context(
        || format!("uniform beam with {modes} modes: divergence not bracketed by gamma in [5, 7]"),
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
    pub cold: FigurePoint,
    /// Heated point.
    pub hot: FigurePoint,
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

/// The uniform beam at rest: one exact and computed undamped angular frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformOmega {
    /// Exact ωⱼ = (λⱼl)² (rad/s, EI = ρA = l = 1), from the basis's eigenvalue lengths.
    pub exact_rad_s: f64,
    /// √ of the computed undamped eigenvalue of M⁻¹K (rad/s).
    pub computed_rad_s: f64,
}

/// The uniform beam's divergence speed with one number of modes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergenceGamma {
    /// Elastic modes of the model.
    pub modes: usize,
    /// Speed γ = v·l·√(ρA/EI) of the first divergence of the undamped model (exact: 2π).
    pub gamma: f64,
}

/// The boundary identity C + Cᵀ = 2v\[ρφφ\]₀ˡ checked at one fuel load (Ma 3, 10 modes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryCheck {
    /// Fuel on the tank sections (kg/m).
    pub fuel_kg_m: f64,
    /// Residual and non-skew share of C at that load.
    pub identity: BoundaryIdentity,
}

/// The change of the three first-mode frequencies between two states (Hz).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrequencyRise {
    /// Change of the diagonal √(K₁₁/M₁₁)/2π (the paper's metric).
    pub diagonal_hz: f64,
    /// Change of the undamped frequency of M⁻¹K.
    pub undamped_hz: f64,
    /// Change of the full-model ω/2π.
    pub full_hz: f64,
}

/// Everything the figures and the page show.
#[derive(Clone, Debug)]
pub struct Results {
    /// Elastic modes of the paper cases.
    pub modes: usize,
    /// Speed of sound of the paper cases (m/s).
    pub sound_m_s: f64,
    /// Constant-speed sweep, full fuel, unheated (Figs 2–3, Campbell).
    pub sweep: Vec<FigurePoint>,
    /// Where that sweep first shows each event.
    pub sweep_findings: SweepFindings,
    /// The same sweep unheated, from the heating scenarios' model (Figs 7–8).
    pub sweep_cold: Vec<FigurePoint>,
    /// The same sweep with the temperature field following Mach (Figs 7–8).
    pub sweep_hot: Vec<FigurePoint>,
    /// Mach where K(1,1) = 0 (exact, from the affine dependence on v²).
    pub critical_mach_k11: Option<f64>,
    /// Mach where K(2,2) = 0.
    pub critical_mach_k22: Option<f64>,
    /// Mass loss, case 1 (fuel constant), along time.
    pub mass_case1: Vec<FigurePoint>,
    /// Mass loss, case 2 (8.4 kg/(m·s)), along time.
    pub mass_case2: Vec<FigurePoint>,
    /// Case 2 as the scenario flies it: v = v̇·t (not the paper's v = 0).
    pub mass_case2_flown: Vec<FigurePoint>,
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
    pub uniform_omegas: Vec<UniformOmega>,
    /// Uniform beam divergence γ with 6, 10 and 20 modes.
    pub divergence_gamma: Vec<DivergenceGamma>,
    /// Residual of C + Cᵀ = 2v\[ρφφ\]₀ˡ and ‖C + Cᵀ‖/‖C‖ at Ma 3, by fuel load.
    pub boundary: Vec<BoundaryCheck>,
    /// The aerothermal model against measured flights (HIFiRE-5 first).
    pub flight_heating: Vec<FlightHeating>,
    /// The thrust operators and piston theory on a uniform beam.
    pub loads: LoadChecks,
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
    Ok(Scenario::load(&path)?)
}

/// The constant-speed sweep of `paper-speed-sweep` (Figs 2–3) and what the checks reuse of it.
struct SpeedSweep {
    scenario: Scenario,
    model: StructuralModel,
    base: LoadState,
    sound_m_s: f64,
    sweep: Vec<FigurePoint>,
    findings: SweepFindings,
    critical_mach_k11: Option<f64>,
    critical_mach_k22: Option<f64>,
}

fn speed_sweep_stage(dir: &Path, machs: &[f64]) -> Result<SpeedSweep> {
    let scenario = load_scenario(dir, "paper-speed-sweep.toml")?;
    let model = scenario.model(None);
    let (base, _, sound_m_s) = initial_load(&scenario)?;
    let study = frozen::speed_sweep(&model, &base, sound_m_s, machs, &|_| {
        base.thermal_weights.clone()
    })?;
    let findings = SweepFindings::of(&study, model.basis().rigid_count());
    let sweep = figure_points(&study, &model);
    let critical_mach_k11 =
        frozen::stiffness_zero_speed_m_s(&model, &base, 0).map(|v| v / sound_m_s);
    let critical_mach_k22 =
        frozen::stiffness_zero_speed_m_s(&model, &base, 1).map(|v| v / sound_m_s);
    Ok(SpeedSweep {
        scenario,
        model,
        base,
        sound_m_s,
        sweep,
        findings,
        critical_mach_k11,
        critical_mach_k22,
    })
}

/// The mass-loss cases (Fig 4).
struct MassLoss {
    case1: Vec<FigurePoint>,
    case2: Vec<FigurePoint>,
    case2_flown: Vec<FigurePoint>,
    burnout_s: Option<f64>,
}

fn mass_loss_stage(dir: &Path) -> Result<MassLoss> {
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
    Ok(MassLoss {
        case1: mass_case1,
        case2: mass_case2,
        case2_flown: mass_case2_flown,
        burnout_s,
    })
}

/// The heating cases and tables (Figs 5–8) and the heated and unheated sweeps.
struct Heating {
    cases: Vec<HeatingCase>,
    tables: Vec<TemperatureTable>,
    sweep_cold: Vec<FigurePoint>,
    sweep_hot: Vec<FigurePoint>,
}

/// Cold and hot frozen points at a heating scenario's constant state, and its station table.
fn heating_case(
    name: &str,
    s: &Scenario,
    m: &StructuralModel,
    load: &LoadState,
    mach: f64,
) -> Result<(HeatingCase, TemperatureTable)> {
    let rigid = m.basis().rigid_count();
    let point = |weights: Vec<f64>| -> Result<FigurePoint> {
        let l = LoadState {
            thermal_weights: weights,
            ..load.clone()
        };
        let frozen = frozen::analyze_load(m, &l, 0.0)?;
        let tracked = ModeTracker::new().track(&frozen, rigid);
        let study = frozen::FrozenPoint {
            t_s: 0.0,
            mach,
            speed_m_s: l.speed_m_s,
            frozen,
            tracked,
        };
        Ok(FigurePoint::from_study(&study, rigid))
    };
    let cold = point(vec![0.0; load.thermal_weights.len()])?;
    let hot = point(load.thermal_weights.clone())?;
    let station = s
        .flight
        .thermal_tables()
        .iter()
        .find(|st| (st.mach - mach).abs() < 1e-9)
        .with_context(|| format!("{name}: no thermal station at its own Mach {mach}"))?;
    let t_max_k = station
        .windward_k
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let case = HeatingCase {
        scenario: name.to_string(),
        mach,
        t_max_k,
        cold,
        hot,
    };
    let source = s
        .file
        .flight
        .thermal
        .as_ref()
        .and_then(|t| t.stations.iter().find(|st| (st.mach - mach).abs() < 1e-9))
        .and_then(|st| st.file.as_ref())
        .map(|file| {
            file.display()
                .to_string()
                .trim_start_matches("../")
                .to_string()
        })
        .unwrap_or_default();
    let table = TemperatureTable {
        mach,
        source,
        x_over_l: station.x_over_l.clone(),
        windward_k: station.windward_k.clone(),
        leeward_k: station.leeward_k.clone(),
    };
    Ok((case, table))
}

fn heating_stage(dir: &Path, machs: &[f64]) -> Result<Heating> {
    let mut cases = Vec::new();
    let mut tables = Vec::new();
    let mut hot_model = None;
    for name in ["paper-heating-ma2.toml", "paper-heating-ma4.toml"] {
        let s = load_scenario(dir, name)?;
        let m = s.model(None);
        let (load, mach, sound) = initial_load(&s)?;
        let (case, table) = heating_case(name, &s, &m, &load, mach)?;
        cases.push(case);
        tables.push(table);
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
    let sweep_cold = speed_sweep(&hot_m, &base_cold, hot_sound, machs, &|_| zeros.clone())?;
    let sweep_hot = speed_sweep(&hot_m, &base_cold, hot_sound, machs, &|mach| {
        hot_scenario.flight.frozen_thermal_weights(mach)
    })?;
    Ok(Heating {
        cases,
        tables,
        sweep_cold,
        sweep_hot,
    })
}

/// The closed-form checks of the page.
struct ClosedForms {
    lambda_l: Vec<f64>,
    uniform_omegas: Vec<UniformOmega>,
    divergence_gamma: Vec<DivergenceGamma>,
    boundary: Vec<BoundaryCheck>,
}

/// λⱼl, the uniform beam at rest and diverging, and the boundary identity on the speed-sweep
/// vehicle (`base` at Ma 3, full, 100 kg/m and no fuel).
fn closed_form_stage(
    sweep_scenario: &Scenario,
    base: &LoadState,
    sound_m_s: f64,
) -> Result<ClosedForms> {
    let lambda_l: Vec<f64> = (1..=BLEVINS_LAMBDA_L.len()).map(free_free_root).collect();
    let uniform = StructuralModel::new(&uniform_beam(), ModelSwitches::default(), 6, vec![]);
    let at_rest = analyze(&uniform.assemble(&LoadState::default()), 0, 0.0)?;
    let uniform_omegas = at_rest
        .undamped
        .iter()
        .take(BLEVINS_LAMBDA_L.len())
        .enumerate()
        .map(|(j, m)| UniformOmega {
            exact_rad_s: uniform.basis().eigenvalue_lengths()[j].powi(2),
            computed_rad_s: m.eigenvalue.re.sqrt(),
        })
        .collect();
    let divergence_gamma = [6, 10, 20]
        .into_iter()
        .map(|n| {
            Ok(DivergenceGamma {
                modes: n,
                gamma: uniform_divergence_gamma(n)?,
            })
        })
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
            BoundaryCheck {
                fuel_kg_m: fuel,
                identity: frozen::boundary_identity(&check_model, &load),
            }
        })
        .collect();
    Ok(ClosedForms {
        lambda_l,
        uniform_omegas,
        divergence_gamma,
        boundary,
    })
}

/// Compute everything from the scenarios in `dir`, advancing `bar` once per stage.
pub fn compute(dir: &Path, bar: &ProgressBar) -> Result<Results> {
    let machs = sweep_machs();

    bar.set_message("speed sweep (Figs 2-3)");
    let speed = speed_sweep_stage(dir, &machs)?;
    bar.inc(1);

    bar.set_message("mass loss (Fig 4)");
    let mass = mass_loss_stage(dir)?;
    bar.inc(1);

    bar.set_message("heating (Figs 5-8)");
    let heating = heating_stage(dir, &machs)?;
    bar.inc(1);

    bar.set_message("boost in the time domain (Fig 9)");
    let boost = run_boost(&load_scenario(dir, "x51a-boost-ma6.toml")?, bar)?;
    bar.inc(1);

    bar.set_message("closed-form checks");
    let checks = closed_form_stage(&speed.scenario, &speed.base, speed.sound_m_s)?;
    bar.inc(1);

    bar.set_message("aerothermal heating against measured flights");
    // The flight data live beside the scenarios' directory, in the repository's assets/.
    let root = dir.parent().unwrap_or(Path::new(""));
    let flight_heating = FLIGHT_CASES
        .iter()
        .map(|&case| flight_heating(root, case))
        .collect::<Result<Vec<_>>>()?;
    bar.inc(1);

    bar.set_message("loads: follower and dead thrust, piston theory");
    let loads = load_checks()?;

    Ok(Results {
        modes: speed.model.basis().elastic_count(),
        sound_m_s: speed.sound_m_s,
        sweep: speed.sweep,
        sweep_findings: speed.findings,
        sweep_cold: heating.sweep_cold,
        sweep_hot: heating.sweep_hot,
        critical_mach_k11: speed.critical_mach_k11,
        critical_mach_k22: speed.critical_mach_k22,
        mass_case1: mass.case1,
        mass_case2: mass.case2,
        mass_case2_flown: mass.case2_flown,
        burnout_s: mass.burnout_s,
        heating: heating.cases,
        tables: heating.tables,
        boost,
        lambda_l: checks.lambda_l,
        uniform_omegas: checks.uniform_omegas,
        divergence_gamma: checks.divergence_gamma,
        boundary: checks.boundary,
        flight_heating,
        loads,
    })
}

// ---------------------------------------------------------------------------------------------
// Numbers the page reports, derived from the results (each in one place, for page and tests).

impl Results {
    /// Rise of the three first-mode frequencies from t = 0 to the end of mass-loss case 2 (Hz).
    pub fn mass_loss_rise_hz(&self) -> FrequencyRise {
        let (a, b) = (
            self.mass_case2[0].first(),
            self.mass_case2[self.mass_case2.len() - 1].first(),
        );
        FrequencyRise {
            diagonal_hz: b.diagonal_hz - a.diagonal_hz,
            undamped_hz: b.undamped_hz - a.undamped_hz,
            full_hz: b.frequency_hz - a.frequency_hz,
        }
    }

    /// First sweep Mach at which some elastic mode grows ([`structure::FrozenModes::grows`]).
    pub fn first_growth_mach(&self) -> Option<f64> {
        self.sweep_findings.first_growth_mach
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
        self.sweep_findings.divergence_mach
    }

    /// The sweep point nearest a Mach number.
    pub fn sweep_at(&self, mach: f64) -> &FigurePoint {
        let k = ((mach / SWEEP_STEP_MACH).round() as usize).min(self.sweep.len() - 1);
        &self.sweep[k]
    }

    /// The boost's tracking point nearest a Mach number.
    pub fn boost_at(&self, mach: f64) -> &FigurePoint {
        let points = &self.boost.points;
        let k = points
            .partition_point(|p| p.mach < mach)
            .min(points.len() - 1);
        &points[k]
    }
}
