//! Bending stiffness and thermal softening, and the temperature field's shapes ψₛ
//! ([`TemperatureProfile`]) they read (docs/model.md §3.5):
//! E(x, t) = E₀(1 + α_E ΔT(x, t)), ΔT = Σₛ wₛ(t)ψₛ(x/l), so
//! K += ∫E₀Iφᵢ″φⱼ″ + Σₛ wₛ ∫α_E ψₛ E₀I φᵢ″φⱼ″ (one coefficient per temperature shape).

use super::{Coefficients, Factor, Target, TermContext};
use crate::vehicle::Vehicle;
use std::sync::Arc;

/// One shape ψ(x/l) of the temperature field, ΔT(x, t) = Σ_k w_k(t)·ψ_k(x/l) (the flight's
/// [`trajectory::Flight::thermal_shapes`]); K gets one coefficient matrix per shape.
#[derive(Clone)]
pub enum TemperatureProfile {
    /// Piecewise linear in x/l between knots (held beyond the ends).
    Shape(trajectory::ThermalShape),
    /// A smooth function of x/l.
    Function(Arc<dyn Fn(f64) -> f64 + Send + Sync>),
}

impl std::fmt::Debug for TemperatureProfile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Shape(shape) => write!(f, "Shape({} knots)", shape.x_over_l.len()),
            Self::Function(_) => write!(f, "Function"),
        }
    }
}

impl TemperatureProfile {
    /// ψ at x/l.
    pub fn delta_t_k(&self, x_over_l: f64) -> f64 {
        match self {
            Self::Function(f) => f(x_over_l),
            Self::Shape(shape) => shape.at(x_over_l),
        }
    }

    /// The knots of a piecewise-linear shape (breakpoints of the quadrature); none for a
    /// function.
    pub(crate) fn knots(&self) -> &[f64] {
        match self {
            Self::Shape(shape) => &shape.x_over_l,
            Self::Function(_) => &[],
        }
    }
}

/// E₀I at each quadrature point.
pub(crate) fn bending_rigidity(vehicle: &Vehicle, points: &[f64]) -> Vec<f64> {
    points
        .iter()
        .map(|&x| {
            let seg = &vehicle.segments[vehicle.segment_index_at(x)];
            seg.material.youngs_modulus_pa * seg.section_at(x).second_moment_m4
        })
        .collect()
}

/// ∫E₀Iφᵢ″φⱼ″ into K.
pub(crate) fn add_elastic(ctx: &TermContext, ei0: &[f64], out: &mut Coefficients) {
    let b = ctx.sampled;
    out.add(
        Target::Stiffness,
        Factor::One,
        0,
        ctx.integral(&b.curvature, ei0, &b.curvature),
    );
}

/// α_E ψₛ(x_p) at each quadrature point p, per shape, with its bounds: what the E > 0 check
/// reads.
#[derive(Clone, Debug, Default)]
pub(crate) struct Softening {
    pub per_shape: Vec<Vec<f64>>,
    /// minₚ of each shape's values and 0 (≤ 0).
    pub min: Vec<f64>,
    /// maxₚ of each shape's values and 0 (≥ 0).
    pub max: Vec<f64>,
}

/// One coefficient per temperature shape (when `thermal` is on), and the softening of each.
pub(crate) fn add_shapes(
    thermal: bool,
    vehicle: &Vehicle,
    profiles: &[TemperatureProfile],
    points: &[f64],
    ei0: &[f64],
    ctx: &TermContext,
    out: &mut Coefficients,
) -> Softening {
    let l = vehicle.length_m();
    let b = ctx.sampled;
    let mut softening = Softening::default();
    for (s, profile) in profiles.iter().enumerate() {
        let alpha_dt: Vec<f64> = points
            .iter()
            .map(|&x| {
                let seg = &vehicle.segments[vehicle.segment_index_at(x)];
                seg.material.thermoelastic_coefficient_1_k * profile.delta_t_k(x / l)
            })
            .collect();
        if thermal {
            let f: Vec<f64> = alpha_dt.iter().zip(ei0).map(|(a, e)| a * e).collect();
            out.add(
                Target::Stiffness,
                Factor::ThermalWeight(s),
                0,
                ctx.integral(&b.curvature, &f, &b.curvature),
            );
        }
        softening
            .min
            .push(alpha_dt.iter().copied().fold(0.0, f64::min));
        softening
            .max
            .push(alpha_dt.iter().copied().fold(0.0, f64::max));
        softening.per_shape.push(alpha_dt);
    }
    softening
}
