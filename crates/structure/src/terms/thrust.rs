//! The axial force of the thrust (docs/model.md §3.8), per unit v̇ and per density component.
//!
//! The section at x accelerates the mass ahead of it: N(x) = −v̇R(x), R(x) = ∫ₓˡρ (compression
//! < 0), and the thrust at the aft end is T = v̇R(0). The operators, all in K:
//!
//! - **dead** (direction fixed in space): the geometric stiffness ∫Nφᵢ′φⱼ′ = −v̇∫Rφᵢ′φⱼ′
//!   (symmetric; a rigid pitch φ′ = 1 gets −v̇∫R < 0, so the rigid vehicle diverges);
//! - **follower** (stays aligned with the aft end's slope, Beal 1965): the dead operator plus
//!   the work of the thrust's lateral component T·w′(0) at x = 0, −Tφᵢ(0)φⱼ′(0);
//! - **paper**: v̇∫Rφᵢφⱼ″. By parts (R(l) = 0, R′ = −ρ) it is the follower operator plus the
//!   transport term v̇∫ρφᵢφⱼ′:
//!   ∫Rφᵢφⱼ″ = −R(0)φᵢ(0)φⱼ′(0) − ∫Rφᵢ′φⱼ′ + ∫ρφᵢφⱼ′.

use super::{Coefficients, DensityField, Factor, Target, TermContext};
use crate::model::ThrustModel;

/// The thrust operator `model` of density component `component`.
pub(crate) fn add(
    model: ThrustModel,
    ctx: &TermContext,
    field: &DensityField,
    component: usize,
    out: &mut Coefficients,
) {
    let b = ctx.sampled;
    let k = match model {
        ThrustModel::Paper => ctx.integral(&b.value, &field.remaining, &b.curvature),
        ThrustModel::Dead => geometric(ctx, field),
        ThrustModel::Follower => {
            let (phi, dphi) = ctx.row(0.0);
            geometric(ctx, field) - field.total * &phi * dphi.transpose()
        }
    };
    out.add(Target::Stiffness, Factor::Accel, component, k);
}

/// −∫Rφᵢ′φⱼ′: the geometric stiffness of N = −v̇R per unit v̇.
fn geometric(ctx: &TermContext, field: &DensityField) -> nalgebra::DMatrix<f64> {
    let b = ctx.sampled;
    let minus_r: Vec<f64> = field.remaining.iter().map(|r| -r).collect();
    ctx.integral(&b.slope, &minus_r, &b.slope)
}
