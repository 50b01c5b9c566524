//! The reference integrator: ode_solvers' Dop853 at tight tolerances, the judge of the fast one.
//!
//! It integrates output interval by output interval (ode_solvers stores every step, so memory
//! stays bounded only this way), restarted from the last state with the last mean step;
//! `solout` stops the solver on a non-finite state or a failed assembly.

use super::dynamics::Dynamics;
use super::response::{Response, StepCounts};
use super::worst_case::Propagator;
use crate::error::{NumericalKind, StructureError};
use nalgebra::{DMatrix, DVector};
use std::cell::RefCell;

/// Tolerances and the step carried from one output interval to the next.
pub(super) struct Dop853 {
    rtol: f64,
    atol: f64,
    /// First trial step of the next interval (s), for z and for Φ.
    h_start: f64,
    h_start_phi: f64,
}

impl Dop853 {
    /// Dop853 at `rtol`/`atol`, first trial step a sixteenth of the output interval.
    pub(super) fn new(rtol: f64, atol: f64, output_dt: f64) -> Self {
        Self {
            rtol,
            atol,
            h_start: output_dt / 16.0,
            h_start_phi: output_dt / 16.0,
        }
    }
}

/// The ode_solvers system of the reference integrator.
struct ReferenceSystem<'p, 'q, 'a> {
    dynamics: &'p RefCell<&'q mut Dynamics<'a>>,
    failure: &'p RefCell<Option<StructureError>>,
    /// A_z buffer.
    a: RefCell<DMatrix<f64>>,
    /// Columns of the state: 1 for z, the state size for Φ (stored column by column).
    columns: usize,
}

impl ode_solvers::System<f64, DVector<f64>> for ReferenceSystem<'_, '_, '_> {
    fn system(&self, t: f64, z: &DVector<f64>, dz: &mut DVector<f64>) {
        let mut a = self.a.borrow_mut();
        match self.dynamics.borrow_mut().state_matrix(t, &mut a) {
            Ok(()) if self.columns == 1 => dz.gemv(1.0, &a, z, 0.0),
            Ok(()) => {
                let rows = a.nrows();
                let phi = nalgebra::DMatrixView::from_slice(z.as_slice(), rows, self.columns);
                let mut d_phi =
                    nalgebra::DMatrixViewMut::from_slice(dz.as_mut_slice(), rows, self.columns);
                d_phi.gemm(1.0, &a, &phi, 0.0);
            }
            Err(e) => {
                dz.fill(f64::NAN);
                self.failure.borrow_mut().get_or_insert(e);
            }
        }
    }

    fn solout(&mut self, _t: f64, z: &DVector<f64>, _dz: &DVector<f64>) -> bool {
        z.iter().any(|x| !x.is_finite()) || self.failure.borrow().is_some()
    }
}

impl Dop853 {
    /// Integrate `response` over [a, b]: one Dop853 run, restarted from the last state; with a
    /// propagator, Φ too, in a run of its own (so z's steps, and g, are those without Φ).
    pub(super) fn advance(
        &mut self,
        dynamics: &mut Dynamics<'_>,
        a: f64,
        b: f64,
        response: &mut Response,
        propagator: Option<&mut Propagator>,
        counts: &mut StepCounts,
    ) -> Result<(), StructureError> {
        let size = response.z.len();
        let (z, steps) = solve(
            dynamics,
            a,
            b,
            (self.rtol, self.atol, self.h_start),
            response.z.clone(),
            1,
            counts,
        )?;
        self.h_start = (b - a) / steps as f64;
        response.z = z;
        response.renormalise(b)?;
        if let Some(p) = propagator {
            let phi = DVector::from_column_slice(p.phi.as_slice());
            let mut uncounted = StepCounts::default();
            let (phi, steps) = solve(
                dynamics,
                a,
                b,
                (self.rtol, self.atol, self.h_start_phi),
                phi,
                size,
                &mut uncounted,
            )?;
            self.h_start_phi = (b - a) / steps as f64;
            p.phi.copy_from_slice(phi.as_slice());
            p.renormalise(b)?;
        }
        Ok(())
    }
}

/// One Dop853 run of y' = A_z(t)·y over [a, b] from `y0` (`columns` state vectors side by
/// side) at (rtol, atol, first step); returns y(b) and the steps taken.
fn solve(
    dynamics: &mut Dynamics<'_>,
    a: f64,
    b: f64,
    (rtol, atol, h_start): (f64, f64, f64),
    y0: DVector<f64>,
    columns: usize,
    counts: &mut StepCounts,
) -> Result<(DVector<f64>, usize), StructureError> {
    {
        let dynamics = RefCell::new(dynamics);
        let failure = RefCell::new(None);
        let size = y0.len() / columns;
        let system = ReferenceSystem {
            dynamics: &dynamics,
            failure: &failure,
            a: RefCell::new(DMatrix::zeros(size, size)),
            columns,
        };
        let mut solver = ode_solvers::Dop853::from_param(
            system,
            a,
            b,
            b - a,
            y0,
            rtol,
            atol,
            0.9,
            0.0,
            0.333,
            6.0,
            b - a,
            h_start.min(b - a),
            1_000_000,
            u32::MAX, // no stiffness test: the step is bounded by the highest mode by design
            ode_solvers::dop_shared::OutputType::Sparse,
        );
        let stats = solver.integrate();
        let last = solver.y_out().last().cloned();
        let reached = solver.x_out().last().copied().unwrap_or(a);
        let steps_taken = solver.x_out().len().saturating_sub(1).max(1);
        drop(solver);
        if let Some(e) = failure.into_inner() {
            return Err(e);
        }
        let stats = stats.map_err(|e| {
            use ode_solvers::dop_shared::IntegrationError as E;
            let (t_s, kind, what) = match e {
                E::StepSizeUnderflow { x } => (
                    x,
                    NumericalKind::StepSizeUnderflow,
                    "step-size underflow".to_string(),
                ),
                E::MaxNumStepReached { x, n_step } => (
                    x,
                    NumericalKind::StepSizeUnderflow,
                    format!("more than {n_step} steps in one output interval"),
                ),
                E::StiffnessDetected { x } => (
                    x,
                    NumericalKind::Integrator,
                    "stiffness detected".to_string(),
                ),
            };
            StructureError::numerical(t_s, kind, format!("reference integrator (Dop853): {what}"))
        })?;
        counts.taken += stats.accepted_steps as u64;
        counts.redone += stats.rejected_steps as u64;
        let y = last.ok_or_else(|| {
            StructureError::numerical(
                a,
                NumericalKind::Integrator,
                "reference integrator produced no state",
            )
        })?;
        if (reached - b).abs() > 1e-9 * b.abs().max(1.0) {
            return Err(StructureError::numerical(
                reached,
                NumericalKind::Integrator,
                format!("reference integrator stopped at {reached} s before {b} s"),
            ));
        }
        Ok((y, steps_taken))
    }
}
