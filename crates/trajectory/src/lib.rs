//! Flight state over time: speed, acceleration, Mach, fuel per region and the aerothermal
//! temperature field of a slender vehicle (docs/model.md §6). Knows nothing of the structure.
//!
//! # Model
//!
//! The ODE state is y = [v, d, f₁ … f_R, w₁ … w_S, walls…] (speed, distance, fuel per length of
//! each region, lagged thermal weights, the aerothermal model's wall temperatures):
//!
//! - v̇ = a(t) from a constant, a piecewise-constant schedule or a piecewise-linear table
//!   (a = 0 after the last segment or table point), or the slopes of a measured trajectory
//!   ([`MeasuredTrajectory`]: v linear between its rows, so a is piecewise constant and v̇ = a
//!   gives the rows' speeds back); ḋ = v;
//! - ḟ_r = −rate_r on [start_r, t_burnout,r), t_burnout,r = start_r + f_r(0)/rate_r, else 0,
//!   so f_r(t) = f_r(0) − rate_r·(t − start_r)⁺ clamped at 0;
//! - Mach = v / a_sound(t), a_sound constant (default 340 m/s) or [`us76`] at the altitude h(t);
//! - the temperature field, T(x, t) = T_ref + Σ_k w_k(t)·ψ_k(x) on fixed shapes ψ_k
//!   ([`ThermalShape`], [`Flight::thermal_shapes`]), from one of two producers:
//!   - the paper's tables (`mode = "tables"`): ψ_s is the mean of the windward and leeward
//!     tables of Mach station s minus [`T_REF_K`]; ΔT is linear in Mach between stations, 0 at
//!     Ma 0 and held beyond the last, so the unlagged weights ŵ_s(Ma) are hat functions
//!     ([`hat_weights`]); with a lag τ > 0, ẇ_s = (ŵ_s(Ma(t)) − w_s)/τ, w_s(0) = ŵ_s(Ma(0));
//!   - the aerothermal model (`mode = "aerothermal"`): ψ_k is the hat function of surface
//!     station k and w_k = ½(T̄_windward + T̄_leeward) − T_ref, T̄ the through-thickness mean of
//!     each side's wall, whose dT/dt ([`aerothermal`]) is part of this ODE
//!     ([`FlightState::walls`]).
//!
//! The ODE is integrated with ode_solvers' Dopri5 (rtol = atol = 1e-12) *between breakpoints*
//! (schedule steps, table knots, altitude knots, burn starts, burnouts), so every discontinuity
//! of the right-hand side is a segment end and is hit exactly. [`FlightIntegrator`] steps along
//! with the caller's time loop in chunks of [`CHUNK_STEPS`] steps and interpolates between
//! accepted steps by cubic Hermite interpolation (state and derivative at both ends), which is
//! exact for v and d under piecewise-constant or piecewise-linear acceleration.
//!
//! # Aerothermal heating
//!
//! [`aerothermal`] computes, for one surface point, the edge state (oblique shock or
//! Prandtl–Meyer expansion), the flat-plate convective heating at Eckert's reference temperature
//! and the wall temperature history (thin skin or 1-D conduction, radiating); see its module doc.
//! The flight integrates it at every surface station and side (`wall_field`); `hyperbeam
//! heating` runs it alone for one point ([`aerothermal::simulate`]).
//!
//! # Input
//!
//! [`FlightConfig`] is the `[flight]` table of a scenario (see its fields for the TOML keys);
//! [`Flight::new`] validates it against the vehicle's fuel regions and reads the thermal tables
//! and the measured trajectory (`flight.trajectory`, a CSV table of `t_s,mach,altitude_m` or
//! `t_s,speed_m_s,altitude_m`; see [`measured`]).
//!
//! # What this model does not capture
//!
//! - No dynamics of flight: the acceleration is prescribed, not computed from thrust, drag,
//!   gravity or the burning mass; the altitude is prescribed, not integrated.
//! - The temperature tables are prescribed input (heat soak along a trajectory), scaled by
//!   Mach through the station weights, not a heat-transfer solution; the default tables are
//!   reconstructions from two published maxima ([`reconstructed_profile`]).
//! - The kinks of ŵ(Ma) where Mach crosses a station are not breakpoints (their times are not
//!   known in advance); the lagged weights are C¹ there and the step control resolves them.
//! - US76 is implemented below 86 km only, with the molecular-scale temperature.

#![forbid(unsafe_code)]

pub mod aerothermal;
mod build;
mod build_walls;
pub mod config;
mod csv;
mod error;
mod flight;
mod flight_event;
mod integrator;
pub mod measured;
mod model;
pub mod thermal;
pub mod us76;
mod wall_field;

pub use config::{
    AccelTable, AltitudeTable, BoundaryLayerChoice, BurnConfig, DEFAULT_SPEED_OF_SOUND_M_S,
    DetachedShockChoice, EndConfig, FlightConfig, MAX_FLIGHT_S, MaterialChoice, MaterialConfig,
    ScheduleSegment, SpeedOfSoundModel, StationConfig, SurfaceConfig, ThermalConfig, ThermalMode,
    TrajectoryConfig, WallConfig,
};
pub use error::{InputError, TrajectoryError, compact};
pub use flight::{Flight, SegmentOutline, VehicleOutline};
pub use flight_event::{FlightEvent, FlightEventKind};
pub use integrator::{ATOL, CHUNK_STEPS, FlightIntegrator, RTOL};
pub use measured::{
    MeasuredTrajectory, SpeedColumn, TRAJECTORY_MACH_HEADER, TRAJECTORY_SPEED_HEADER,
};
pub use thermal::{
    T_REF_K, TemperatureGrid, ThermalShape, ThermalStation, hat_weights, interval,
    reconstructed_profile, reconstructed_table_csv, temperature_from,
};

pub use wall_field::{SIDES, SideHeating, SideWall, StationHeating, StationWall};

use serde::Serialize;

/// The flight state at one time: the input the structure needs at t.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlightState {
    /// Time (s).
    pub t_s: f64,
    /// Speed v (m/s).
    pub speed_m_s: f64,
    /// Acceleration v̇ (m/s²), right-continuous at schedule steps.
    pub accel_m_s2: f64,
    /// Mach number v / a_sound.
    pub mach: f64,
    /// Geometric altitude (m).
    pub altitude_m: f64,
    /// Distance flown (m).
    pub distance_m: f64,
    /// Speed of sound (m/s).
    pub speed_of_sound_m_s: f64,
    /// Fuel per length (kg/m), one per region in vehicle order.
    pub fuel_kg_m: Vec<f64>,
    /// Weights w_k of the temperature field's shapes ([`Flight::thermal_shapes`]):
    /// ΔT(x, t) = Σ_k w_k(t)·ψ_k(x). With tables, the Mach stations' weights (after the lag);
    /// with the aerothermal model, each surface station's mean rise of both sides (K); empty
    /// when thermal = off.
    pub thermal_weights: Vec<f64>,
    /// The walls of the aerothermal model's surface stations, in x order; empty otherwise.
    pub walls: Vec<StationWall>,
}
