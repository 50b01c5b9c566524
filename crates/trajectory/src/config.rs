//! The `[flight]` table of a scenario file, as written by the user (not yet validated).
//!
//! Defaults live here and only here: `initial_speed_m_s = 0` ([`DEFAULT_INITIAL_SPEED_M_S`]),
//! `altitude_m = 0`,
//! `speed_of_sound = "constant"` with [`DEFAULT_SPEED_OF_SOUND_M_S`], burn `start_s = 0`,
//! `thermal.mode = "off"`, `thermal.time_constant_s = 0` (no lag).
//! [`crate::Flight::new`] checks ranges and consistency.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use crate::{InputError, TrajectoryError};

/// `initial_speed_m_s` when not given (m/s): the flight starts at rest.
pub const DEFAULT_INITIAL_SPEED_M_S: f64 = 0.0;

/// Speed of sound of the constant model: 340 m/s, the value that reproduces the paper's Ma 5.4.
pub const DEFAULT_SPEED_OF_SOUND_M_S: f64 = 340.0;

/// Default `thermal.initial_temperature_k` of the aerothermal walls (K): T_ref, so the
/// structure starts unheated.
pub const DEFAULT_INITIAL_WALL_TEMPERATURE_K: f64 = crate::thermal::T_REF_K;

/// Longest flight (s): the largest `end.duration_s` and measured-trajectory time, and how far
/// the end-Mach pre-pass searches.
pub const MAX_FLIGHT_S: f64 = 100_000.0;

/// Largest `initial_speed_m_s` (m/s): 100 km/s, far beyond any flight of this model.
pub const MAX_INITIAL_SPEED_M_S: f64 = 1e5;

/// Largest |acceleration| of `accel_m_s2`, `schedule` and `accel_table` (m/s²): 10⁴ g. With
/// [`MAX_INITIAL_SPEED_M_S`] and a flight of at most [`MAX_FLIGHT_S`], v and v² stay
/// finite (and so do the structure's matrices, which scale with them).
pub const MAX_ACCEL_M_S2: f64 = 1e5;

/// Range of `speed_of_sound_m_s` of the constant model (m/s); keeps Mach finite.
pub const SPEED_OF_SOUND_RANGE_M_S: [f64; 2] = [1.0, 1e4];

/// Shortest thermal lag `thermal.time_constant_s` other than 0 (s). The lag is integrated
/// explicitly, at about one step per τ/3 of flight, so a shorter τ would stall the flight
/// (τ = 1e-9 s: ~10⁹ steps per second of flight); τ = 0 means no lag.
pub const MIN_TIME_CONSTANT_S: f64 = 1e-3;

/// The `[flight]` table of a scenario file.
///
/// The speed and altitude come either from the keys `initial_speed_m_s`, one of `accel_m_s2`,
/// `schedule`, `accel_table` (exactly one) and at most one of `altitude_m`, `altitude_table`,
/// or from a measured `trajectory` alone (none of those six keys with it).
/// `end` holds exactly one of `mach`, `duration_s`; with a `trajectory` it may be left out
/// (`end = {}` or no `end`), meaning the trajectory's last row.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FlightConfig {
    /// Speed at t = 0 (m/s), default [`DEFAULT_INITIAL_SPEED_M_S`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_speed_m_s: Option<f64>,
    /// Constant acceleration for the whole flight (m/s²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_m_s2: Option<f64>,
    /// Piecewise-constant acceleration; 0 after the last `until_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schedule: Option<Vec<ScheduleSegment>>,
    /// Piecewise-linear acceleration table; 0 after the last point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_table: Option<AccelTable>,
    /// Constant geometric altitude (m), default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_m: Option<f64>,
    /// Altitude over time, linear between points, held outside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_table: Option<AltitudeTable>,
    /// Speed (or Mach) and altitude over time as measured, a CSV table
    /// ([`crate::MeasuredTrajectory`]); excludes the six keys above.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<TrajectoryConfig>,
    /// Which speed of sound defines Mach.
    #[serde(default)]
    pub speed_of_sound: SpeedOfSoundModel,
    /// Speed of sound of the `constant` model (m/s), default [`DEFAULT_SPEED_OF_SOUND_M_S`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_of_sound_m_s: Option<f64>,
    /// Fuel burn per region (`[[flight.burn]]`); regions not listed keep their fuel.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub burn: Vec<BurnConfig>,
    /// Aerothermal heating (`[flight.thermal]`); off when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thermal: Option<ThermalConfig>,
    /// When the flight ends; required unless a `trajectory` is given.
    #[serde(default)]
    pub end: EndConfig,
}

/// A measured trajectory (`flight.trajectory`), from a file or written inline: exactly one of
/// the two.
///
/// Its speed is linear between rows (so the acceleration the structure's axial load sees is
/// piecewise constant, the slope of each interval), its altitude linear between rows; after the
/// last row the acceleration is 0 and the altitude held, but the flight does not go there:
/// `end.duration_s` may not exceed the last row's time (add a row to fly on at constant speed).
/// A Mach column needs `speed_of_sound = "us76"` (its speeds are Ma·a_US76(h), and the flight's
/// Mach then reproduces the column); a speed column works with either model.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryConfig {
    /// CSV file; a relative path is resolved against the `base_dir` of [`crate::Flight::new`],
    /// as the thermal tables' are.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// The CSV table itself, instead of `file` (a scenario that carries its own data).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<String>,
}

/// One segment of a piecewise-constant schedule: `accel_m_s2` from the previous `until_s`
/// (or 0) up to this `until_s`.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScheduleSegment {
    /// End of the segment (s), strictly increasing along the list.
    pub until_s: f64,
    /// Acceleration on the segment (m/s²).
    pub accel_m_s2: f64,
}

/// Acceleration table, linear interpolation; `t_s` starts at 0 and increases strictly.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AccelTable {
    /// Times (s).
    pub t_s: Vec<f64>,
    /// Acceleration at those times (m/s²).
    pub accel_m_s2: Vec<f64>,
}

/// Altitude table, linear interpolation, held before the first and after the last point.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AltitudeTable {
    /// Times (s), strictly increasing.
    pub t_s: Vec<f64>,
    /// Geometric altitude at those times (m).
    pub altitude_m: Vec<f64>,
}

/// End condition: exactly one of the two.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct EndConfig {
    /// End when Mach first reaches this value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mach: Option<f64>,
    /// End after this time (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
}

/// Speed-of-sound model used for Mach = v / a.
#[derive(Deserialize, Serialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum SpeedOfSoundModel {
    /// `speed_of_sound_m_s` (default 340 m/s) everywhere.
    #[default]
    Constant,
    /// US Standard Atmosphere 1976 at the flight's altitude.
    Us76,
}

/// Fuel burn of one region: f(t) = f₀ − rate·(t − start)⁺, never below 0.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BurnConfig {
    /// Name of a fuel region of the vehicle.
    pub region: String,
    /// Burn rate (kg/(m·s)), ≥ 0.
    pub rate_kg_m_s: f64,
    /// Burn start (s), default 0.
    #[serde(default)]
    pub start_s: f64,
}

/// `[flight.thermal]`.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ThermalConfig {
    /// `off` (default), `tables` or `aerothermal`.
    #[serde(default)]
    pub mode: ThermalMode,
    /// Mach stations, Mach strictly increasing; `tables` mode only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stations: Vec<StationConfig>,
    /// First-order lag τ (s) of the station weights; 0 = none; `tables` mode only.
    #[serde(default)]
    pub time_constant_s: f64,
    /// Surface stations along the vehicle (`[[flight.thermal.surface]]`, x strictly
    /// increasing); `aerothermal` mode only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub surface: Vec<SurfaceConfig>,
    /// The skin of each vehicle segment (`[[flight.thermal.wall]]`); `aerothermal` mode only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub wall: Vec<WallConfig>,
    /// `transition` (default: Quinn & Gong's criterion, or `transition_reynolds`), `laminar`
    /// or `turbulent`; `aerothermal` mode only.
    #[serde(default)]
    pub boundary_layer: BoundaryLayerChoice,
    /// A fixed transition Reynolds number Re∞,x instead of the default criterion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transition_reynolds: Option<f64>,
    /// What a detached shock means: `error` (default) or `normal_shock`.
    #[serde(default)]
    pub detached_shock: DetachedShockChoice,
    /// Wall temperature at t = 0 (K), uniform; default [`DEFAULT_INITIAL_WALL_TEMPERATURE_K`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_temperature_k: Option<f64>,
    /// Radiation sink temperature (K); default
    /// [`crate::aerothermal::wall::DEFAULT_SINK_TEMPERATURE_K`] (0 K, deep space).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sink_temperature_k: Option<f64>,
    /// Running length of the boundary layer at the nose tip (m): the running length at x is
    /// l − x + `nose_offset_m`; default 0.
    #[serde(default)]
    pub nose_offset_m: f64,
}

/// Thermal model switch.
#[derive(Deserialize, Serialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum ThermalMode {
    /// No heating: T = T_ref everywhere.
    #[default]
    Off,
    /// Temperatures from the station tables.
    Tables,
    /// Wall temperatures computed from the flight (`crate::aerothermal`).
    Aerothermal,
}

/// One surface station of the aerothermal model: where, and the inclination of each side.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceConfig {
    /// Position x from the aft end (m), in [0, l].
    pub x_m: f64,
    /// Inclination of the windward face to the free stream (°; > 0 compression).
    pub windward_inclination_deg: f64,
    /// Inclination of the leeward face to the free stream (°; < 0 expansion).
    pub leeward_inclination_deg: f64,
}

/// The skin of one or more vehicle segments.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WallConfig {
    /// Names of the vehicle segments this skin covers.
    pub segments: Vec<String>,
    /// A built-in material by name (`aluminium-6061`, `ti-6al-4v`, `inconel-718`,
    /// `steel-304`) or a table of its properties.
    pub material: MaterialChoice,
    /// Skin thickness δ (m), > 0.
    pub thickness_m: f64,
    /// `thin-skin` (default) or `conduction:N` (N nodes through the thickness, N ≥ 2).
    #[serde(default = "default_wall_model")]
    pub model: String,
    /// Conduction only: the back face held at this temperature (K); adiabatic when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub back_face_temperature_k: Option<f64>,
    /// Emissivity of the heated face (0–1); the material's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emissivity: Option<f64>,
}

fn default_wall_model() -> String {
    "thin-skin".into()
}

/// A material by name, or its properties.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(untagged)]
pub enum MaterialChoice {
    /// One of the built-in library's names.
    Name(String),
    /// The properties themselves.
    Table(MaterialConfig),
}

/// A user's skin material.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialConfig {
    /// A name for messages and outputs.
    pub name: String,
    /// Density ρ (kg/m³).
    pub density_kg_m3: f64,
    /// Specific heat c(T) as [[T_K, c_J_kg_K], …], T strictly increasing.
    pub specific_heat_j_kg_k: Vec<[f64; 2]>,
    /// Conductivity k(T) as [[T_K, k_W_m_K], …], T strictly increasing.
    pub conductivity_w_m_k: Vec<[f64; 2]>,
    /// Emissivity ε (0–1).
    pub emissivity: f64,
    /// Young's modulus at T_ref (Pa).
    pub youngs_modulus_pa: f64,
    /// α_E (1/K): E(T) = E₀(1 + α_E (T − T_ref)).
    pub thermoelastic_coefficient_1_k: f64,
    /// Maximum service temperature (K).
    pub max_service_temperature_k: f64,
}

/// `boundary_layer` of `[flight.thermal]`.
#[derive(Deserialize, Serialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum BoundaryLayerChoice {
    /// By the transition criterion.
    #[default]
    Transition,
    /// Always laminar.
    Laminar,
    /// Always turbulent.
    Turbulent,
}

/// `detached_shock` of `[flight.thermal]`.
#[derive(Deserialize, Serialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum DetachedShockChoice {
    /// A detached shock stops the flight with an error naming the time and station.
    #[default]
    Error,
    /// The state behind a normal shock (see `aerothermal::edge`).
    NormalShock,
}

/// One Mach station: a temperature table valid at `mach`, from a file or written inline.
#[derive(Deserialize, Serialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StationConfig {
    /// Mach number of the table (> 0).
    pub mach: f64,
    /// CSV file; relative paths are resolved against the `base_dir` of [`crate::Flight::new`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// The CSV table itself, instead of `file` (a scenario that carries its own data).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<String>,
}

impl FlightConfig {
    /// Reads the `[flight]` table out of a TOML document (other top-level tables are ignored,
    /// so a whole scenario file can be passed). `source` is used in error messages.
    pub fn from_toml_document(text: &str, source: &Path) -> Result<FlightConfig, TrajectoryError> {
        #[derive(Deserialize)]
        struct Document {
            flight: FlightConfig,
        }
        toml::from_str::<Document>(text)
            .map(|doc| doc.flight)
            .map_err(|e| {
                InputError::parse(source, format!("cannot read the [flight] table: {e}")).into()
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FULL: &str = r#"
        [vehicle]
        file = "assets/vehicles/x51a.toml"

        [flight]
        initial_speed_m_s = 0.0
        schedule = [ { until_s = 5.0, accel_m_s2 = 200.0 }, { until_s = 8.0, accel_m_s2 = 50.0 } ]
        end = { mach = 6.0 }
        altitude_table = { t_s = [0.0, 10.0], altitude_m = [0.0, 20000.0] }
        speed_of_sound = "us76"

        [[flight.burn]]
        region = "a"
        rate_kg_m_s = 8.4

        [[flight.burn]]
        region = "b"
        rate_kg_m_s = 8.4
        start_s = 1.0

        [flight.thermal]
        mode = "tables"
        stations = [ { mach = 2.0, file = "assets/thermal/ma2.csv" }, { mach = 4.0, file = "assets/thermal/ma4.csv" } ]
        time_constant_s = 0.5
    "#;

    #[test]
    fn the_documented_format_parses_with_defaults_filled_in() {
        let cfg = FlightConfig::from_toml_document(FULL, Path::new("s.toml")).expect("parses");
        assert_eq!(cfg.end.mach, Some(6.0));
        assert_eq!(cfg.speed_of_sound, SpeedOfSoundModel::Us76);
        assert_eq!(cfg.burn[0].start_s, 0.0);
        assert_eq!(cfg.burn[1].start_s, 1.0);
        let thermal = cfg.thermal.as_ref().expect("thermal table");
        assert_eq!(thermal.mode, ThermalMode::Tables);
        assert_eq!(
            thermal.stations[1].file.clone().expect("a file"),
            PathBuf::from("assets/thermal/ma4.csv")
        );
        let minimal = FlightConfig::from_toml_document(
            "[flight]\naccel_m_s2 = 45.0\nend = { duration_s = 30.0 }\n",
            Path::new("s.toml"),
        )
        .expect("parses");
        assert_eq!(minimal.initial_speed_m_s, None);
        assert_eq!(minimal.trajectory, None);
        assert_eq!(minimal.speed_of_sound, SpeedOfSoundModel::Constant);
        assert!(minimal.thermal.is_none() && minimal.burn.is_empty());
    }

    #[test]
    fn a_trajectory_needs_no_end_and_round_trips() {
        #[derive(Serialize, Deserialize)]
        struct Document {
            flight: FlightConfig,
        }
        let text =
            "[flight]\nspeed_of_sound = \"us76\"\ntrajectory = { file = \"flights/x.csv\" }\n";
        let cfg = FlightConfig::from_toml_document(text, Path::new("s.toml")).expect("parses");
        let trajectory = cfg.trajectory.clone().expect("a trajectory");
        assert_eq!(trajectory.file, Some(PathBuf::from("flights/x.csv")));
        assert_eq!(trajectory.csv, None);
        assert_eq!(cfg.end, EndConfig::default());
        let written = toml::to_string(&Document {
            flight: cfg.clone(),
        })
        .expect("serializes");
        let back =
            FlightConfig::from_toml_document(&written, Path::new("s.toml")).expect("re-parses");
        assert_eq!(back, cfg, "{written}");
    }

    #[test]
    fn serialization_round_trips() {
        #[derive(Serialize, Deserialize)]
        struct Document {
            flight: FlightConfig,
        }
        let cfg = FlightConfig::from_toml_document(FULL, Path::new("s.toml")).expect("parses");
        let text = toml::to_string(&Document {
            flight: cfg.clone(),
        })
        .expect("serializes");
        let back = FlightConfig::from_toml_document(&text, Path::new("s.toml")).expect("re-parses");
        assert_eq!(back, cfg, "{text}");
    }
}
