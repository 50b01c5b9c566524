//! The transport terms of the paper (Eqs 10–12, docs/model.md §3.3–3.4): material carried at
//! speed v through the fixed span.
//!
//! - Coriolis: C += v·∫2ρφᵢφⱼ′;
//! - density gradient: C += v·∫ρ_xφᵢφⱼ;
//! - centripetal: K += v²·∫(ρφᵢφⱼ″ + ρ_xφᵢφⱼ′).
//!
//! ρ_x is distributional: at an interior jump x_k of ρ it adds Δρ_k·δ(x − x_k), i.e. the point
//! terms Δρ_k φᵢ(x_k)φⱼ(x_k) (density gradient) and Δρ_k φᵢ(x_k)φⱼ′(x_k) (centripetal).

use super::{Coefficients, DensityField, Factor, Target, TermContext};
use crate::model::ModelSwitches;

/// The transport terms of density component `component` that `switches` turn on.
pub(crate) fn add(
    switches: &ModelSwitches,
    ctx: &TermContext,
    field: &DensityField,
    component: usize,
    out: &mut Coefficients,
) {
    let b = ctx.sampled;
    let damping = |out: &mut Coefficients, m| out.add(Target::Damping, Factor::Speed, component, m);
    let centripetal =
        |out: &mut Coefficients, m| out.add(Target::Stiffness, Factor::SpeedSquared, component, m);
    if switches.coriolis {
        let twice: Vec<f64> = field.value.iter().map(|r| 2.0 * r).collect();
        damping(out, ctx.integral(&b.value, &twice, &b.slope));
    }
    if switches.density_gradient {
        damping(out, ctx.integral(&b.value, &field.slope, &b.value));
    }
    if switches.centripetal {
        let mut k = ctx.integral(&b.value, &field.value, &b.curvature);
        k += ctx.integral(&b.value, &field.slope, &b.slope);
        centripetal(out, k);
    }
    for &(x, jump) in &field.jumps {
        let (phi, dphi) = ctx.row(x);
        if switches.density_gradient {
            damping(out, jump * &phi * phi.transpose());
        }
        if switches.centripetal {
            centripetal(out, jump * &phi * dphi.transpose());
        }
    }
}
