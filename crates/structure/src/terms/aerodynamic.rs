//! First-order piston theory on the two faces of each section (docs/model.md §3.9).
//!
//! The vehicle flies toward +x; the air meets a face at the local inclination w′ − ẇ/V
//! (surface slope, and the lateral velocity against the wind). The lower face carries
//! p = p∞ + (2q/β)(w′ − ẇ/V), the upper p∞ − (2q/β)(w′ − ẇ/V) (q = ½ρ∞V², β = √(M² − 1)), so the
//! two faces of width b(x) give the lateral load f = (4qb/β)(w′ − ẇ/V). Its virtual work ∫φᵢ f puts on the left-hand side
//!
//! K += (q/β) · (−4∫bφᵢφⱼ′) (non-symmetric: flutter by coalescence),
//! C += (q/(βV)) · 4∫bφᵢφⱼ (symmetric, positive: aerodynamic damping).
//!
//! The term is off below [`PISTON_THEORY_MIN_MACH`]: β → 0 at Mach 1 makes q/β unbounded
//! where linearised supersonic flow has no validity.

use super::{Coefficients, Factor, LoadState, Target, TermContext};
use crate::vehicle::Vehicle;

/// Below this Mach the piston-theory load is zero: √2, where β = 1.
pub const PISTON_THEORY_MIN_MACH: f64 = std::f64::consts::SQRT_2;

/// The two scalars of piston theory at one load.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PistonFactors {
    /// q/β (Pa).
    pub q_over_beta_pa: f64,
    /// q/(βV) (Pa·s/m).
    pub q_over_beta_v_pa_s_m: f64,
}

impl PistonFactors {
    /// The factors at `load`: q from the US76 density at its altitude, β from its Mach; zero
    /// below [`PISTON_THEORY_MIN_MACH`]. The altitude must lie in the US76 range
    /// ([`crate::StructuralModel::check_load`]); outside it the factors are NaN.
    pub fn at(load: &LoadState) -> Self {
        if !(load.mach >= PISTON_THEORY_MIN_MACH && load.speed_m_s > 0.0) {
            return Self::default();
        }
        let density = trajectory::us76::at_geometric_altitude(load.altitude_m)
            .map_or(f64::NAN, |a| a.density_kg_m3);
        let q = dynamic_pressure_pa(density, load.speed_m_s);
        let beta = (load.mach * load.mach - 1.0).sqrt();
        Self {
            q_over_beta_pa: q / beta,
            q_over_beta_v_pa_s_m: q / (beta * load.speed_m_s),
        }
    }
}

/// q = ½ρV² (Pa).
pub fn dynamic_pressure_pa(density_kg_m3: f64, speed_m_s: f64) -> f64 {
    0.5 * density_kg_m3 * speed_m_s * speed_m_s
}

/// b(x) at each quadrature point: the section's width (docs/model.md §3.9).
pub(crate) fn widths(vehicle: &Vehicle, points: &[f64]) -> Vec<f64> {
    points
        .iter()
        .map(|&x| {
            vehicle.segments[vehicle.segment_index_at(x)]
                .section_at(x)
                .width_m
        })
        .collect()
}

/// The piston-theory stiffness and damping of faces of width `width` (at the points).
pub(crate) fn add(ctx: &TermContext, width: &[f64], out: &mut Coefficients) {
    let b = ctx.sampled;
    let minus_four_b: Vec<f64> = width.iter().map(|w| -4.0 * w).collect();
    let four_b: Vec<f64> = width.iter().map(|w| 4.0 * w).collect();
    out.add(
        Target::Stiffness,
        Factor::PistonStiffness,
        0,
        ctx.integral(&b.value, &minus_four_b, &b.slope),
    );
    out.add(
        Target::Damping,
        Factor::PistonDamping,
        0,
        ctx.integral(&b.value, &four_b, &b.value),
    );
}
