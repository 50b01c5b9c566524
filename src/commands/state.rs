//! The flight state of the frozen-time commands (`modes`, `sweep`): vehicle or scenario,
//! acceleration, fuel, heating, altitude, basis, thrust operator, aerodynamics — checked as a
//! [`FrozenState`] (the one Python's `modes()` and `matrices()` check too), and turned into a
//! model and a load. `--accel-m-s2` and `--fuel-kg-m` take one value, or (in `sweep`) a range
//! START:STOP:STEP.

use anyhow::{Result, bail};
use clap::Args;
use scenario::{FrozenKey, FrozenState, FrozenStateInput, Scenario, Spelling};
use std::path::PathBuf;
use structure::simulation::MAX_MODES;
use structure::{
    Aerodynamics, BasisKind, LoadState, ModelConfig, Preset, StructuralModel, ThrustModel, Vehicle,
};
use trajectory::DEFAULT_SPEED_OF_SOUND_M_S;

/// The flight state and model of a frozen-time analysis.
#[derive(Args, Clone, Debug)]
pub struct StateArgs {
    /// Vehicle file (default: the built-in X-51A-like vehicle, assets/vehicles/x51a.toml).
    #[arg(long, conflicts_with = "scenario")]
    vehicle: Option<PathBuf>,
    /// Take vehicle, model switches and thermal tables from a scenario file.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Acceleration v̇ (m/s²); in `sweep` also a range START:STOP:STEP.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    accel_m_s2: String,
    /// Fuel per length in every fuel region (kg/m), default full; in `sweep` also a range.
    #[arg(long, allow_hyphen_values = true)]
    fuel_kg_m: Option<String>,
    /// Geometric altitude (m): the free stream's density (US76) for `--aerodynamics`.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    altitude_m: f64,
    /// The term switches' starting point (overrides the scenario's): `body-frame` switches the
    /// transport terms off.
    #[arg(long, value_enum)]
    preset: Option<PresetArg>,
    /// The thrust's operator (overrides the scenario's).
    #[arg(long, value_enum)]
    thrust: Option<ThrustArg>,
    /// The aerodynamic load (overrides the scenario's).
    #[arg(long, value_enum)]
    aerodynamics: Option<AerodynamicsArg>,
    /// Elastic modes (1..=60).
    #[arg(long)]
    modes: Option<usize>,
    /// Temperature field of the scenario's tables at this Mach (default: no heating).
    #[arg(long, allow_hyphen_values = true)]
    thermal_mach: Option<f64>,
    /// Galerkin basis (overrides the scenario's).
    #[arg(long, value_enum)]
    basis: Option<BasisArg>,
    /// Speed of sound that defines Mach (m/s).
    #[arg(long, default_value_t = DEFAULT_SPEED_OF_SOUND_M_S, allow_hyphen_values = true)]
    speed_of_sound_m_s: f64,
}

/// CLI names of the bases.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum BasisArg {
    Paper,
    WithRigidModes,
}

/// CLI names of the presets.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum PresetArg {
    Paper,
    BodyFrame,
}

/// CLI names of the thrust operators.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum ThrustArg {
    Paper,
    Follower,
    Dead,
}

/// CLI names of the aerodynamic loads.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum AerodynamicsArg {
    None,
    PistonTheory,
}

/// A load a frozen-time sweep can run over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoadKey {
    /// Mach (the speed at the speed of sound).
    Mach,
    /// v̇ (m/s²).
    AccelMS2,
    /// Fuel per length in every region (kg/m).
    FuelKgM,
}

impl LoadKey {
    /// The frozen state's key it is.
    fn key(self) -> FrozenKey {
        match self {
            LoadKey::Mach => FrozenKey::Mach,
            LoadKey::AccelMS2 => FrozenKey::AccelMS2,
            LoadKey::FuelKgM => FrozenKey::FuelKgM,
        }
    }

    /// The name in JSON keys and CSV headers: `mach`, `accel_m_s2`, `fuel_kg_m`.
    pub fn name(self) -> &'static str {
        self.key().name()
    }

    /// The option that sets it.
    pub fn option(self) -> &'static str {
        self.key().option()
    }
}

/// An option's text: one value, or a range START:STOP:STEP.
pub enum Setting {
    /// One value.
    Value(f64),
    /// start + k·step up to stop (an integer clock).
    Range(Vec<f64>),
}

impl Setting {
    /// `text` for option `key`; a range within the key's range (one value is checked with the
    /// rest of the state, by [`FrozenState::new`]).
    pub fn parse(key: LoadKey, text: &str) -> Result<Setting> {
        let [lo, hi] = key.key().range();
        let name = key.option();
        if !text.contains(':') {
            let value = text.trim().parse::<f64>().map_err(|_| {
                anyhow::anyhow!("--{name} {text}: not a number (nor a range START:STOP:STEP)")
            })?;
            return Ok(Setting::Value(value));
        }
        let parts: Vec<&str> = text.split(':').collect();
        let [start, stop, step] = parts.as_slice() else {
            bail!("--{name} {text}: expected START:STOP:STEP, e.g. 0:7:0.01");
        };
        let number = |s: &str, what: &str| -> Result<f64> {
            s.trim()
                .parse::<f64>()
                .map_err(|_| anyhow::anyhow!("--{name} {text}: {what} `{s}` is not a number"))
        };
        let (start, stop, step) = (
            number(start, "START")?,
            number(stop, "STOP")?,
            number(step, "STEP")?,
        );
        if !(start.is_finite() && stop.is_finite() && start >= lo && stop >= start && stop <= hi) {
            bail!(
                "--{name} {text}: need {} <= START <= STOP <= {}",
                compact(lo),
                compact(hi)
            );
        }
        if !(step.is_finite() && step > 0.0) {
            bail!("--{name} {text}: STEP must be > 0");
        }
        let count = ((stop - start) / step + 1e-9).floor() as u64 + 1;
        if count > 10_000_000 {
            bail!("--{name} {text}: {count} points; at most 10^7");
        }
        Ok(Setting::Range(
            (0..count).map(|k| start + k as f64 * step).collect(),
        ))
    }

    /// The one value, or the range's first.
    pub fn first(&self) -> f64 {
        match self {
            Setting::Value(v) => *v,
            Setting::Range(values) => values[0],
        }
    }
}

/// What a frozen-time command analyses: a model and a load.
pub struct FrozenCase {
    /// The structural model.
    pub model: StructuralModel,
    /// The load of the state (at the speed given to [`StateArgs::case`], 0 without one).
    pub base: LoadState,
    /// The speed of sound that defines Mach (m/s).
    pub sound_m_s: f64,
    /// The options given as a range (`sweep` takes exactly one).
    pub ranges: Vec<(LoadKey, Vec<f64>)>,
    /// One line saying what the case is, for text output.
    pub label: String,
}

/// `value` finite and in [lo, hi], or an error naming the option `--name` and the range.
pub fn check_finite(name: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if !(value.is_finite() && value >= lo && value <= hi) {
        bail!(
            "--{name} = {}: must be a number in [{}, {}]",
            compact(value),
            compact(lo),
            compact(hi)
        );
    }
    Ok(())
}

pub use trajectory::compact;

impl StateArgs {
    /// The case the arguments describe at `--mach` or `--speed-m-s` (the command's own
    /// options; neither: at rest), every value checked.
    pub fn case(&self, mach: Option<f64>, speed_m_s: Option<f64>) -> Result<FrozenCase> {
        let accel = Setting::parse(LoadKey::AccelMS2, &self.accel_m_s2)?;
        let fuel = self
            .fuel_kg_m
            .as_deref()
            .map(|text| Setting::parse(LoadKey::FuelKgM, text))
            .transpose()?;
        let state = FrozenState::new(
            &FrozenStateInput {
                mach,
                speed_m_s,
                accel_m_s2: accel.first(),
                fuel_kg_m: fuel.as_ref().map(Setting::first),
                thermal_mach: self.thermal_mach,
                speed_of_sound_m_s: self.speed_of_sound_m_s,
                altitude_m: self.altitude_m,
            },
            Spelling::CliOption,
        )?;
        let mut ranges = Vec::new();
        if let Setting::Range(values) = &accel {
            ranges.push((LoadKey::AccelMS2, values.clone()));
        }
        if let Some(Setting::Range(values)) = &fuel {
            ranges.push((LoadKey::FuelKgM, values.clone()));
        }
        let scenario = self.scenario.as_deref().map(Scenario::load).transpose()?;
        let (vehicle, mut config) = match (&scenario, &self.vehicle) {
            (Some(s), _) => (s.vehicle.clone(), s.file.model.clone()),
            (None, Some(path)) => (Vehicle::from_file(path)?, ModelConfig::default()),
            (None, None) => (Vehicle::x51a(), ModelConfig::default()),
        };
        if let Some(basis) = self.basis {
            config.basis = match basis {
                BasisArg::Paper => BasisKind::Paper,
                BasisArg::WithRigidModes => BasisKind::WithRigidModes,
            };
        }
        if let Some(preset) = self.preset {
            config.preset = match preset {
                PresetArg::Paper => Preset::Paper,
                PresetArg::BodyFrame => Preset::BodyFrame,
            };
        }
        if let Some(thrust) = self.thrust {
            config.thrust = match thrust {
                ThrustArg::Paper => ThrustModel::Paper,
                ThrustArg::Follower => ThrustModel::Follower,
                ThrustArg::Dead => ThrustModel::Dead,
            };
        }
        if let Some(aerodynamics) = self.aerodynamics {
            config.aerodynamics = match aerodynamics {
                AerodynamicsArg::None => Aerodynamics::None,
                AerodynamicsArg::PistonTheory => Aerodynamics::PistonTheory,
            };
        }
        let modes = self
            .modes
            .or(scenario.as_ref().map(|s| s.file.analysis.time_loop.modes))
            .unwrap_or(6);
        if !(1..=MAX_MODES).contains(&modes) {
            bail!("--modes = {modes}: must be an integer in 1..={MAX_MODES}");
        }
        let profiles = scenario
            .as_ref()
            .map_or_else(Vec::new, Scenario::temperature_profiles);
        let heating = match self.thermal_mach {
            Some(m) => format!("heating of the Ma {m} field"),
            None => "no heating".into(),
        };
        let label = format!(
            "{} | fuel {} kg/m | accel {} m/s2 | {heating}{}{}",
            vehicle.name,
            self.fuel_kg_m
                .clone()
                .unwrap_or_else(|| format!("{:?}", vehicle.initial_fuel_kg_m())),
            self.accel_m_s2,
            match config.thrust {
                ThrustModel::Paper => String::new(),
                other => format!(" | {other:?} thrust").to_lowercase(),
            },
            match config.aerodynamics {
                Aerodynamics::None => String::new(),
                Aerodynamics::PistonTheory => {
                    format!(" | piston theory at {} m", compact(self.altitude_m))
                }
            },
        );
        let model = StructuralModel::new(&vehicle, config.switches(), modes, profiles);
        Ok(FrozenCase {
            base: state.load(&model, scenario.as_ref())?,
            model,
            sound_m_s: state.speed_of_sound_m_s(),
            ranges,
            label,
        })
    }
}

impl FrozenCase {
    /// The load at speed `speed_m_s` (Mach at the case's speed of sound).
    pub fn at_speed(&self, speed_m_s: f64) -> LoadState {
        LoadState {
            speed_m_s,
            mach: speed_m_s / self.sound_m_s,
            ..self.base.clone()
        }
    }

    /// The load at `mach` with `key` set to `value` (`key` Mach: the Mach itself).
    pub fn at(&self, mach: f64, key: LoadKey, value: f64) -> LoadState {
        let mut load = self.at_speed(mach * self.sound_m_s);
        load.mach = mach;
        match key {
            LoadKey::Mach => {
                load.speed_m_s = value * self.sound_m_s;
                load.mach = value;
            }
            LoadKey::AccelMS2 => load.accel_m_s2 = value,
            LoadKey::FuelKgM => load.fuel_kg_m.fill(value),
        }
        load
    }
}
