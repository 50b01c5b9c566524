//! The frozen flight state of the frozen-time analyses (`hyperbeam modes` and `sweep`, Python's
//! `modes()` and `matrices()`): Mach or speed, v̇, fuel, the Mach of the temperature field, the
//! speed of sound and the altitude, each checked once against its range ([`FrozenKey::range`]),
//! and the [`LoadState`] it gives on a model.
//!
//! The load of a state on a model (of a scenario or not):
//!
//! - v = Ma·a when Mach is given, else the speed as given (0 when neither); Ma = v/a;
//! - v̇ and the altitude as given;
//! - the fuel per length f in every fuel region, or each region's initial fuel when not given;
//! - the thermal weights at the Mach of the temperature field, Ma_T: the scenario's tables'
//!   unlagged weights ŵ_s(Ma_T) (`Flight::frozen_thermal_weights`, hat functions of Mach);
//!   without Ma_T, 0 for every temperature shape. A frozen state has no flight history, so an
//!   aerothermal scenario (whose temperatures are integrated along the flight) has no weights
//!   at a Mach alone.
//!
//! A bad state is a [`ScenarioError::FrozenState`]: the key, spelt as the caller's users write
//! it ([`Spelling`]: `--speed-m-s` or `speed_m_s`), the value and the allowed range.

use crate::{Scenario, ScenarioError};
use std::path::PathBuf;
use structure::vehicle::MAX_FUEL_KG_M;
use structure::{LoadState, StructuralModel};
use trajectory::compact;
use trajectory::config::{
    DEFAULT_SPEED_OF_SOUND_M_S, MAX_ACCEL_M_S2, MAX_INITIAL_SPEED_M_S, SPEED_OF_SOUND_RANGE_M_S,
};
use trajectory::us76::{MAX_ALTITUDE_M, MIN_ALTITUDE_M};

/// Largest Mach of a frozen state, and of the Mach of its temperature field. No flight of this
/// model comes near Ma 100 (the paper's flies to Ma 6, its thermal tables stop at Ma 4, held
/// beyond); the bound keeps v = Ma·a and the matrices, which scale with v², finite. The
/// trajectory has no Mach bound of its own: a flight's Mach follows from its speed.
pub const MAX_FROZEN_MACH: f64 = 100.0;

/// A value of a frozen state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrozenKey {
    /// Mach number.
    Mach,
    /// v (m/s).
    SpeedMS,
    /// v̇ (m/s²).
    AccelMS2,
    /// Fuel per length in every fuel region (kg/m).
    FuelKgM,
    /// The Mach of the temperature field.
    ThermalMach,
    /// The speed of sound that defines Mach (m/s).
    SpeedOfSoundMS,
    /// Geometric altitude (m).
    AltitudeM,
}

impl FrozenKey {
    /// The name in Python keywords, JSON keys and CSV headers: `speed_m_s`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Mach => "mach",
            Self::SpeedMS => "speed_m_s",
            Self::AccelMS2 => "accel_m_s2",
            Self::FuelKgM => "fuel_kg_m",
            Self::ThermalMach => "thermal_mach",
            Self::SpeedOfSoundMS => "speed_of_sound_m_s",
            Self::AltitudeM => "altitude_m",
        }
    }

    /// The command-line option, without its `--`: `speed-m-s`.
    pub const fn option(self) -> &'static str {
        match self {
            Self::Mach => "mach",
            Self::SpeedMS => "speed-m-s",
            Self::AccelMS2 => "accel-m-s2",
            Self::FuelKgM => "fuel-kg-m",
            Self::ThermalMach => "thermal-mach",
            Self::SpeedOfSoundMS => "speed-of-sound-m-s",
            Self::AltitudeM => "altitude-m",
        }
    }

    /// The key as `spelling` writes it: `--speed-m-s` or `speed_m_s`.
    pub fn spelt(self, spelling: Spelling) -> String {
        match spelling {
            Spelling::CliOption => format!("--{}", self.option()),
            Spelling::Keyword => self.name().to_string(),
        }
    }

    /// The values the key may take, [lo, hi]: the flight's own ranges where the trajectory or
    /// the vehicle has one (speed, acceleration, speed of sound, fuel, altitude), and
    /// [0, [`MAX_FROZEN_MACH`]] for both Mach numbers.
    pub const fn range(self) -> [f64; 2] {
        match self {
            Self::Mach | Self::ThermalMach => [0.0, MAX_FROZEN_MACH],
            Self::SpeedMS => [0.0, MAX_INITIAL_SPEED_M_S],
            Self::AccelMS2 => [-MAX_ACCEL_M_S2, MAX_ACCEL_M_S2],
            Self::FuelKgM => [0.0, MAX_FUEL_KG_M],
            Self::SpeedOfSoundMS => SPEED_OF_SOUND_RANGE_M_S,
            Self::AltitudeM => [MIN_ALTITUDE_M, MAX_ALTITUDE_M],
        }
    }

    /// `value` when it is finite and in [`range`](Self::range), else the error naming the key
    /// (spelt by `spelling`) and the range.
    pub fn check(self, value: f64, spelling: Spelling) -> Result<f64, ScenarioError> {
        let [lo, hi] = self.range();
        if value.is_finite() && value >= lo && value <= hi {
            Ok(value)
        } else {
            Err(FrozenProblem::OutOfRange { key: self, value }.spelt(spelling))
        }
    }
}

/// How the messages spell the keys: as the command line's options or as Python's keywords.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spelling {
    /// `--speed-m-s`: `hyperbeam modes` and `sweep`.
    CliOption,
    /// `speed_m_s`: Python's `modes()` and `matrices()`.
    Keyword,
}

/// What is wrong with a frozen state.
#[derive(Clone, Debug, PartialEq)]
pub enum FrozenProblem {
    /// A value not finite or out of its key's range.
    OutOfRange {
        /// The key.
        key: FrozenKey,
        /// The value as given.
        value: f64,
    },
    /// Both a Mach and a speed.
    MachAndSpeed,
    /// A Mach of the temperature field without a scenario to take the tables from.
    ThermalMachWithoutScenario,
    /// A Mach of the temperature field, and a scenario without thermal tables.
    ThermalMachWithoutTables {
        /// The scenario file.
        file: PathBuf,
    },
    /// A Mach of the temperature field, and a scenario that integrates its temperatures along
    /// the flight.
    ThermalMachAerothermal {
        /// The scenario file.
        file: PathBuf,
    },
}

impl FrozenProblem {
    /// The error, its keys spelt by `spelling`.
    fn spelt(self, spelling: Spelling) -> ScenarioError {
        ScenarioError::FrozenState {
            problem: self,
            spelling,
        }
    }

    /// The message, its keys spelt by `spelling` (the command line also names the scenario
    /// file and the commands that do show an aerothermal flight's temperatures).
    pub fn message(&self, spelling: Spelling) -> String {
        let thermal = FrozenKey::ThermalMach.spelt(spelling);
        let cli = spelling == Spelling::CliOption;
        match self {
            Self::OutOfRange { key, value } => {
                let [lo, hi] = key.range();
                format!(
                    "{} = {}: must be a number in [{}, {}]",
                    key.spelt(spelling),
                    compact(*value),
                    compact(lo),
                    compact(hi)
                )
            }
            Self::MachAndSpeed => format!(
                "give {} or {}, not both",
                FrozenKey::Mach.spelt(spelling),
                FrozenKey::SpeedMS.spelt(spelling)
            ),
            Self::ThermalMachWithoutScenario if cli => {
                format!("{thermal} needs --scenario FILE with thermal tables")
            }
            Self::ThermalMachWithoutTables { file } if cli => format!(
                "{thermal}: scenario {} has no thermal tables ([flight.thermal] mode = \"tables\")",
                file.display()
            ),
            Self::ThermalMachWithoutScenario | Self::ThermalMachWithoutTables { .. } => format!(
                "{thermal} needs a scenario with thermal tables ([flight.thermal] mode = \"tables\")"
            ),
            Self::ThermalMachAerothermal { file } => {
                let (scenario, see) = if cli {
                    (
                        format!("scenario {}", file.display()),
                        "; see them with `hyperbeam flight` or `hyperbeam run`",
                    )
                } else {
                    ("this scenario".to_string(), "")
                };
                format!(
                    "{thermal}: {scenario} computes its temperatures along the flight ([flight.thermal] mode = \"aerothermal\"), which a frozen state at one Mach does not have{see}"
                )
            }
        }
    }
}

/// A frozen state as given (the command line's options, Python's keywords), not yet checked:
/// [`FrozenState::new`] checks it. The defaults are the command line's and Python's.
#[derive(Clone, Debug, PartialEq)]
pub struct FrozenStateInput {
    /// Mach number (none: the speed, or rest).
    pub mach: Option<f64>,
    /// v (m/s) (none: from Mach, or rest).
    pub speed_m_s: Option<f64>,
    /// v̇ (m/s²).
    pub accel_m_s2: f64,
    /// Fuel per length in every fuel region (kg/m) (none: each region's initial fuel).
    pub fuel_kg_m: Option<f64>,
    /// The Mach of the temperature field (none: no heating).
    pub thermal_mach: Option<f64>,
    /// The speed of sound that defines Mach (m/s).
    pub speed_of_sound_m_s: f64,
    /// Geometric altitude (m), the free stream's for the aerodynamic load.
    pub altitude_m: f64,
}

impl Default for FrozenStateInput {
    /// At rest, no acceleration, full fuel, no heating, at sea level, Mach at
    /// [`DEFAULT_SPEED_OF_SOUND_M_S`].
    fn default() -> Self {
        Self {
            mach: None,
            speed_m_s: None,
            accel_m_s2: 0.0,
            fuel_kg_m: None,
            thermal_mach: None,
            speed_of_sound_m_s: DEFAULT_SPEED_OF_SOUND_M_S,
            altitude_m: 0.0,
        }
    }
}

/// A frozen flight state, every value in its range; made only by [`FrozenState::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct FrozenState {
    speed_m_s: f64,
    accel_m_s2: f64,
    fuel_kg_m: Option<f64>,
    thermal_mach: Option<f64>,
    speed_of_sound_m_s: f64,
    altitude_m: f64,
    /// How the errors of [`load`](Self::load) spell the keys.
    spelling: Spelling,
}

impl FrozenState {
    /// `input` checked, value by value (the speed of sound, Mach or speed, fuel, the thermal
    /// Mach, v̇, the altitude); the first bad one is the error, its key spelt by `spelling`.
    pub fn new(input: &FrozenStateInput, spelling: Spelling) -> Result<Self, ScenarioError> {
        let check = |key: FrozenKey, value: f64| key.check(value, spelling);
        let check_given =
            |key: FrozenKey, value: Option<f64>| value.map(|v| check(key, v)).transpose();
        let sound = check(FrozenKey::SpeedOfSoundMS, input.speed_of_sound_m_s)?;
        let speed_m_s = match (input.mach, input.speed_m_s) {
            (Some(_), Some(_)) => return Err(FrozenProblem::MachAndSpeed.spelt(spelling)),
            (Some(mach), None) => check(FrozenKey::Mach, mach)? * sound,
            (None, Some(speed)) => check(FrozenKey::SpeedMS, speed)?,
            (None, None) => 0.0,
        };
        Ok(Self {
            speed_m_s,
            fuel_kg_m: check_given(FrozenKey::FuelKgM, input.fuel_kg_m)?,
            thermal_mach: check_given(FrozenKey::ThermalMach, input.thermal_mach)?,
            accel_m_s2: check(FrozenKey::AccelMS2, input.accel_m_s2)?,
            altitude_m: check(FrozenKey::AltitudeM, input.altitude_m)?,
            speed_of_sound_m_s: sound,
            spelling,
        })
    }

    /// v (m/s).
    pub fn speed_m_s(&self) -> f64 {
        self.speed_m_s
    }

    /// The speed of sound that defines Mach (m/s).
    pub fn speed_of_sound_m_s(&self) -> f64 {
        self.speed_of_sound_m_s
    }

    /// The load of this state on `model`, which is built from `scenario` when there is one
    /// (its vehicle's fuel regions; the scenario's thermal tables give the weights at the
    /// thermal Mach): see the module doc.
    pub fn load(
        &self,
        model: &StructuralModel,
        scenario: Option<&Scenario>,
    ) -> Result<LoadState, ScenarioError> {
        let vehicle = model.vehicle();
        Ok(LoadState {
            speed_m_s: self.speed_m_s,
            accel_m_s2: self.accel_m_s2,
            fuel_kg_m: match self.fuel_kg_m {
                Some(f) => vec![f; vehicle.fuel_regions.len()],
                None => vehicle.initial_fuel_kg_m(),
            },
            thermal_weights: self.thermal_weights(scenario)?,
            mach: self.speed_m_s / self.speed_of_sound_m_s,
            altitude_m: self.altitude_m,
        })
    }

    /// The weights of the temperature shapes of `scenario` at the thermal Mach (0 for each
    /// without one; none without a scenario).
    fn thermal_weights(&self, scenario: Option<&Scenario>) -> Result<Vec<f64>, ScenarioError> {
        let problem = match (self.thermal_mach, scenario) {
            (None, None) => return Ok(Vec::new()),
            (None, Some(s)) => return Ok(vec![0.0; s.flight.thermal_shapes().len()]),
            (Some(mach), Some(s)) if s.flight.has_frozen_thermal_weights() => {
                return Ok(s.flight.frozen_thermal_weights(mach));
            }
            (Some(_), None) => FrozenProblem::ThermalMachWithoutScenario,
            (Some(_), Some(s)) if s.flight.is_aerothermal() => {
                FrozenProblem::ThermalMachAerothermal {
                    file: s.path.clone(),
                }
            }
            (Some(_), Some(s)) => FrozenProblem::ThermalMachWithoutTables {
                file: s.path.clone(),
            },
        };
        Err(problem.spelt(self.spelling))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Guards against a range check that lets a bound, a value past it or a non-finite value
    /// through, or names the key in the other spelling.
    #[test]
    fn every_value_is_checked_against_its_range_and_named_in_its_spelling() {
        let keys = [
            FrozenKey::Mach,
            FrozenKey::SpeedMS,
            FrozenKey::AccelMS2,
            FrozenKey::FuelKgM,
            FrozenKey::ThermalMach,
            FrozenKey::SpeedOfSoundMS,
            FrozenKey::AltitudeM,
        ];
        // The default state with `key` at `value`.
        let with = |key: FrozenKey, value: f64| {
            let mut s = FrozenStateInput::default();
            match key {
                FrozenKey::Mach => s.mach = Some(value),
                FrozenKey::SpeedMS => s.speed_m_s = Some(value),
                FrozenKey::AccelMS2 => s.accel_m_s2 = value,
                FrozenKey::FuelKgM => s.fuel_kg_m = Some(value),
                FrozenKey::ThermalMach => s.thermal_mach = Some(value),
                FrozenKey::SpeedOfSoundMS => s.speed_of_sound_m_s = value,
                FrozenKey::AltitudeM => s.altitude_m = value,
            }
            s
        };
        for key in keys {
            let [lo, hi] = key.range();
            for good in [lo, hi] {
                let input = with(key, good);
                assert!(
                    FrozenState::new(&input, Spelling::Keyword).is_ok(),
                    "{key:?} {good}"
                );
            }
            let past = hi + hi.abs().max(1.0);
            let below = lo - lo.abs().max(1.0);
            for bad in [below, past, f64::NAN, f64::INFINITY] {
                let input = with(key, bad);
                let keyword = FrozenState::new(&input, Spelling::Keyword).expect_err("bad");
                let option = FrozenState::new(&input, Spelling::CliOption).expect_err("bad");
                let range = format!(": must be a number in [{}, {}]", compact(lo), compact(hi));
                assert_eq!(
                    keyword.to_string(),
                    format!("{} = {}{range}", key.name(), compact(bad))
                );
                assert_eq!(
                    option.to_string(),
                    format!("--{} = {}{range}", key.option(), compact(bad))
                );
            }
        }
    }

    /// Guards against a frozen Mach turned into a speed at another speed of sound than the
    /// state's, and against a Mach and a speed both taken.
    #[test]
    fn mach_is_a_speed_at_the_states_speed_of_sound() {
        let input = FrozenStateInput {
            mach: Some(3.0),
            speed_of_sound_m_s: 300.0,
            ..FrozenStateInput::default()
        };
        let state = FrozenState::new(&input, Spelling::Keyword).expect("valid");
        assert_eq!(state.speed_m_s(), 900.0);
        let both = FrozenStateInput {
            speed_m_s: Some(1.0),
            ..input
        };
        assert_eq!(
            FrozenState::new(&both, Spelling::Keyword)
                .expect_err("both")
                .to_string(),
            "give mach or speed_m_s, not both"
        );
    }
}
