//! Fourth-order Magnus with exact exponentials (docs/model.md §5): the `magnus` integrator,
//! and the fast integrator's fallback where the eigenframe is ill-conditioned.
//!
//! Two Gauss points c₁,₂ = ½ ∓ √3/6, Ω = (h/2)(A₁ + A₂) + (√3/12)h²[A₂, A₁], z ← exp(Ω)z. The
//! exponential is exact for a frozen A, but the neglected terms of the expansion carry powers
//! of h‖A‖ (pre-asymptotic beyond ω_max·h ≈ 3), so the step shrinks as the highest modal
//! frequency grows (docs/convergence.md). Local error estimate: the commutator term is the difference to
//! the second-order Magnus method on the same points, e ≈ ‖(√3/12)h²[A₂, A₁]z‖; each output
//! interval is cut into k equal steps with k doubled while e > tolerance (k halves again when
//! e < tolerance/64).

use super::dynamics::{Dynamics, state_component_label};
use super::response::{Response, StepCounts};
use super::worst_case::{Propagator, normalise};
use crate::dense::gemm;
use crate::error::{NumericalKind, StructureError};
use crate::expm::Expm;
use nalgebra::{DMatrix, DVector};

/// The fast integrator's state between output intervals: steps per interval, tolerance, and the
/// buffers of the Magnus steps (2n×2n), reused from step to step.
pub(super) struct Magnus {
    substeps: u64,
    tolerance: f64,
    a1: DMatrix<f64>,
    a2: DMatrix<f64>,
    commutator: DMatrix<f64>,
    omega: DMatrix<f64>,
    expm: Expm,
    error: DVector<f64>,
    z: DVector<f64>,
    z_next: DVector<f64>,
    /// exp(Ω) of the step, and Φ over the interval being tried (when Φ is propagated).
    step_propagator: DMatrix<f64>,
    phi: DMatrix<f64>,
    phi_next: DMatrix<f64>,
}

impl Magnus {
    /// A fast integrator for a state of `size`, one step per output interval to begin with.
    pub(super) fn new(size: usize, tolerance: f64) -> Self {
        let matrix = || DMatrix::zeros(size, size);
        Self {
            substeps: 1,
            tolerance,
            a1: matrix(),
            a2: matrix(),
            commutator: matrix(),
            omega: matrix(),
            expm: Expm::new(size),
            error: DVector::zeros(size),
            z: DVector::zeros(size),
            z_next: DVector::zeros(size),
            step_propagator: matrix(),
            phi: matrix(),
            phi_next: matrix(),
        }
    }
}

/// The local error estimate of one Magnus step and the z component where it is largest.
struct StepError {
    error: f64,
    worst_component: usize,
}

/// Fourth-order Magnus step over [t, t + h] from `work.z`; when the error estimate is within
/// `tolerance` the new state is left in `work.z_next` (and with `propagate`, exp(Ω) in
/// `work.step_propagator`) and `accepted` is true. The exponential is skipped otherwise (the
/// interval is redone with smaller steps anyway). The step size is set by z alone, so g is the
/// same with and without Φ.
fn magnus_step(
    dynamics: &mut Dynamics<'_>,
    work: &mut Magnus,
    t: f64,
    h: f64,
    propagate: bool,
) -> Result<(StepError, bool), StructureError> {
    let c = 3f64.sqrt() / 6.0;
    dynamics.state_matrix(t + (0.5 - c) * h, &mut work.a1)?;
    dynamics.state_matrix(t + (0.5 + c) * h, &mut work.a2)?;
    let scale = 3f64.sqrt() / 12.0 * h * h;
    gemm(&mut work.commutator, scale, &work.a2, &work.a1, 0.0);
    gemm(&mut work.commutator, -scale, &work.a1, &work.a2, 1.0);
    work.error.gemv(1.0, &work.commutator, &work.z, 0.0);
    let step = StepError {
        error: work.error.norm(),
        worst_component: work.error.iamax(),
    };
    if !step.error.is_finite() {
        return Err(StructureError::numerical(
            t,
            NumericalKind::NonFinite,
            format!(
                "fast integrator: error estimate is {} (largest in the {})",
                step.error,
                state_component_label(step.worst_component, dynamics.omega0.len(), dynamics.rigid)
            ),
        ));
    }
    if step.error > work.tolerance {
        return Ok((step, false));
    }
    work.omega.copy_from(&work.commutator);
    work.omega
        .zip_zip_apply(&work.a1, &work.a2, |o, a1, a2| *o += 0.5 * h * (a1 + a2));
    let exponentiated = if propagate {
        work.expm.apply_and_exp(
            &work.omega,
            &work.z,
            &mut work.z_next,
            &mut work.step_propagator,
        )
    } else {
        work.expm.apply(&work.omega, &work.z, &mut work.z_next)
    };
    exponentiated.ok_or_else(|| {
        StructureError::numerical(
            t,
            NumericalKind::Integrator,
            "fast integrator: the Padé denominator of exp(Ω) is singular",
        )
    })?;
    Ok((step, true))
}

/// Most Magnus steps per output interval before the fast integrator gives up (step underflow).
const MAX_SUBSTEPS: u64 = 1 << 20;

impl Magnus {
    /// Integrate `response` (and Φ, when given) over [a, b] in `substeps` equal Magnus steps,
    /// refined while the error estimate exceeds the tolerance.
    pub(super) fn advance(
        &mut self,
        dynamics: &mut Dynamics<'_>,
        a: f64,
        b: f64,
        response: &mut Response,
        mut propagator: Option<&mut Propagator>,
        counts: &mut StepCounts,
    ) -> Result<(), StructureError> {
        let work = self;
        let propagate = propagator.is_some();
        loop {
            let (k, tolerance) = (work.substeps, work.tolerance);
            let h = (b - a) / k as f64;
            work.z.copy_from(&response.z);
            let mut phi_log_scale = 0.0;
            if let Some(p) = propagator.as_deref() {
                work.phi.copy_from(&p.phi);
            }
            let mut log_growth = 0.0;
            let mut worst: f64 = 0.0;
            let mut rejected = None;
            for i in 0..k {
                let t = a + i as f64 * h;
                let (step, accepted) = magnus_step(dynamics, work, t, h, propagate)?;
                worst = worst.max(step.error);
                if !accepted {
                    rejected = Some((t, step.error, step.worst_component));
                    break;
                }
                let norm = dynamics.checked_norm(&work.z_next, t)?;
                work.z.copy_from(&work.z_next);
                work.z.unscale_mut(norm);
                log_growth += norm.ln();
                if propagate {
                    gemm(
                        &mut work.phi_next,
                        1.0,
                        &work.step_propagator,
                        &work.phi,
                        0.0,
                    );
                    phi_log_scale += normalise(&mut work.phi_next, t)?;
                    std::mem::swap(&mut work.phi, &mut work.phi_next);
                }
            }
            if let Some((t, error, component)) = rejected {
                if k < MAX_SUBSTEPS {
                    work.substeps = k * 2;
                    counts.redone += k;
                    continue;
                }
                return Err(StructureError::numerical(
                    t,
                    NumericalKind::StepSizeUnderflow,
                    format!(
                        "fast integrator step-size underflow: error estimate {error:e} > tolerance \
                     {tolerance:e} with h = {h:e} s ({MAX_SUBSTEPS} steps per interval); largest \
                     in the {}",
                        state_component_label(component, dynamics.omega0.len(), dynamics.rigid)
                    ),
                ));
            }
            counts.taken += k;
            response.z.copy_from(&work.z);
            response.log_growth += log_growth;
            if let Some(p) = propagator.as_deref_mut() {
                p.phi.copy_from(&work.phi);
                p.log_scale += phi_log_scale;
            }
            if worst < tolerance / 64.0 && k > 1 {
                work.substeps = k / 2;
            }
            return Ok(());
        }
    }
}
