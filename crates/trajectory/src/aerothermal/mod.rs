//! Engineering aerothermal heating of one surface point of a vehicle in flight, and its wall
//! temperature over time (docs/aerothermal.md). Pure functions, no I/O.
//!
//! The chain, each step its own module with its equations and sources:
//!
//! 1. [`freestream`]: US76 at the altitude → T∞, p∞, ρ∞, a∞, M∞, μ∞, k∞, T₀.
//! 2. [`edge`]: the inviscid edge state over a flat surface inclined by δ — attached weak
//!    oblique shock (δ > 0), Prandtl–Meyer expansion (δ < 0), the free stream (δ = 0 or
//!    M∞ ≤ 1); a detached shock is an error unless [`DetachedShockPolicy::NormalShock`].
//! 3. [`boundary_layer`]: recovery temperature T_r = T_e(1 + r(γ−1)/2·M_e²), Eckert's T*,
//!    flat-plate laminar/turbulent h at T* over the running length x, q = h(T_r − T_w);
//!    transition by Quinn & Gong (NASA TM-4222) or a fixed Reynolds number.
//! 4. [`material`]: ρ, c(T), k(T), ε, E₀, α_E and the service limit of four skin materials.
//! 5. [`wall`]: thin skin ρcδ dT/dt = q − εσ(T⁴ − T_sink⁴), or a 1-D conduction wall.
//! 6. [`history`]: the wall ODE integrated along a flight ([`simulate`]).
//!
//! [`station_rates`] is the per-point call for a flight ODE that integrates many points inside
//! its own state: free stream (shared) + point + wall state → dT/dt and the [`Convection`],
//! without allocation.
//!
//! # What this model does not capture
//!
//! Calorically perfect air (γ = 1.4; no dissociation, so T_e and T_r are overestimated above
//! about Mach 7), flat-plate correlations (no pressure gradients, no cones' Mangler factor, no
//! stagnation-point or leading-edge heating, no nose entropy layer except through the
//! [`DetachedShockPolicy::NormalShock`] choice), an abrupt transition, no shock interactions,
//! no conduction along the surface, radiation from the heated face only.

pub mod boundary_layer;
pub mod edge;
pub mod freestream;
pub mod history;
pub mod material;
pub mod wall;

pub use boundary_layer::{BoundaryLayerModel, Convection, TransitionCriterion, convection};
pub use edge::{DetachedShockPolicy, EdgeRegime, EdgeState, edge_state, edge_state_warm};
pub use freestream::FreeStream;
pub use history::{BoundaryLayerState, FlightCondition, HeatingRow, integrate, simulate};
pub use material::{MATERIAL_NAMES, Material, PropertyTable};
pub use wall::{BackFace, MAX_WALL_NODES, Wall, WallModel};

use crate::TrajectoryError;

/// One surface point: where it is, how its boundary layer is modelled, and its wall.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatingPoint {
    /// Running length x from the nose or leading edge (m, > 0).
    pub running_length_m: f64,
    /// Surface inclination δ to the free stream (°; > 0 windward, < 0 leeward, |δ| < 90°).
    pub inclination_deg: f64,
    /// Laminar, turbulent or by transition criterion.
    pub boundary_layer: BoundaryLayerModel,
    /// What to do beyond the attached-shock limit.
    pub detached_shock: DetachedShockPolicy,
    /// The skin.
    pub wall: Wall,
}

/// The heating of one point at one instant: writes dT/dt of the wall state `wall_state` into
/// `rates_out` (both of length `point.wall.state_len()`) and returns the convection at the
/// current surface temperature. `wave_angle_guess_rad` is an optional warm start for the
/// oblique shock (the previous call's `edge.wave_angle_rad`). Allocates nothing.
pub fn station_rates(
    free: &FreeStream,
    point: &HeatingPoint,
    wall_state: &[f64],
    wave_angle_guess_rad: Option<f64>,
    rates_out: &mut [f64],
) -> Result<Convection, TrajectoryError> {
    let edge = edge_state_warm(
        free,
        point.inclination_deg,
        point.detached_shock,
        wave_angle_guess_rad,
    )?;
    let surface_k = point.wall.surface_temperature_k(wall_state);
    let c = convection(
        free,
        &edge,
        point.boundary_layer,
        point.running_length_m,
        surface_k,
    )?;
    point
        .wall
        .rates_with_flux(wall_state, c.heat_flux_w_m2, rates_out);
    Ok(c)
}
