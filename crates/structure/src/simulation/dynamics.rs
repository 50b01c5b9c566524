//! The dynamics of the normalised state: from a time to the state matrix A_z(t)
//! (docs/model.md §5), through the flight state, the load and the assembly of M, C, K.

use crate::assembly::{LoadState, StructuralModel, SystemMatrices, state_matrix_into};
use crate::error::{NumericalKind, StructureError};
use crate::fault::{FaultKind, InjectedFault};
use nalgebra::{DMatrix, DVector};
use trajectory::{FlightIntegrator, FlightState};

/// Everything that turns a time into a state matrix: the flight, the model, the scaling Ω₀ and
/// the buffers of the assembly.
pub(super) struct Dynamics<'a> {
    pub(super) model: &'a StructuralModel,
    /// The flight state over time (dense output, forgotten behind the loop).
    pub(super) trajectory: FlightIntegrator,
    /// Ω₀ (rad/s), the scale of the displacement half of z.
    pub(super) omega0: DVector<f64>,
    matrices: SystemMatrices,
    load: LoadState,
    /// Rigid functions at the start of the basis.
    pub(super) rigid: usize,
    fault: Option<InjectedFault>,
    /// M⁻¹[K C] (n×2n), reused.
    solved: DMatrix<f64>,
}

impl<'a> Dynamics<'a> {
    /// The dynamics of `model` along `trajectory`, with z scaled by `omega0`.
    pub(super) fn new(
        model: &'a StructuralModel,
        trajectory: FlightIntegrator,
        omega0: DVector<f64>,
        fault: Option<InjectedFault>,
    ) -> Self {
        let n = model.dof();
        Self {
            model,
            trajectory,
            omega0,
            matrices: SystemMatrices::zeros(n),
            load: LoadState::default(),
            rigid: model.basis().rigid_count(),
            fault,
            solved: DMatrix::zeros(n, 2 * n),
        }
    }

    /// The injected fault `kind` is active at `t`.
    pub(super) fn fault_hits(&self, kind: FaultKind, t: f64) -> bool {
        InjectedFault::hits(self.fault.as_ref(), kind, t)
    }

    /// Size of z (2n).
    pub(super) fn state_size(&self) -> usize {
        2 * self.omega0.len()
    }

    /// The flight state at `t`.
    pub(super) fn flight_state(&mut self, t: f64) -> Result<FlightState, StructureError> {
        self.trajectory
            .state_at(t)
            .map_err(|cause| StructureError::Flight { t_s: t, cause })
    }

    /// A_z(t) = [[0, diag Ω₀], [−M⁻¹K·diag(1/Ω₀), −M⁻¹C]] into `a` (2n×2n).
    pub(super) fn state_matrix(
        &mut self,
        t: f64,
        a: &mut DMatrix<f64>,
    ) -> Result<(), StructureError> {
        let f = self.flight_state(t)?;
        self.load.set_from_flight(&f);
        self.model.assemble_into(&self.load, &mut self.matrices);
        let n = self.omega0.len();
        if self.fault_hits(FaultKind::NonFinite, t) {
            self.matrices.stiffness[(n - 1, n - 1)] = f64::NAN;
        }
        self.check_finite(t)?;
        if !self.matrices.solve_mass_into(&mut self.solved) {
            return Err(StructureError::numerical(
                t,
                NumericalKind::MassNotPositiveDefinite,
                format!(
                    "mass matrix not positive definite (Mach {:.3}, fuel {:?} kg/m)",
                    f.mach, f.fuel_kg_m
                ),
            ));
        }
        state_matrix_into(&self.solved, Some(self.omega0.as_slice()), a);
        if self.fault_hits(FaultKind::Stiff, t) {
            *a *= 1e15;
        }
        Ok(())
    }

    /// Every entry of M, C, K finite, or an error naming the entry and its basis functions.
    fn check_finite(&self, t: f64) -> Result<(), StructureError> {
        let m = &self.matrices;
        for (name, matrix) in [("M", &m.mass), ("C", &m.damping), ("K", &m.stiffness)] {
            if let Some(index) = matrix.iter().position(|x| !x.is_finite()) {
                let (i, j) = (index % matrix.nrows(), index / matrix.nrows());
                let functions = if i == j {
                    basis_function_label(i, self.rigid)
                } else {
                    format!(
                        "{} and {}",
                        basis_function_label(i, self.rigid),
                        basis_function_label(j, self.rigid)
                    )
                };
                return Err(StructureError::numerical(
                    t,
                    NumericalKind::NonFinite,
                    format!(
                        "{name}({},{}) = {} ({functions}) in the time integration",
                        i + 1,
                        j + 1,
                        matrix[(i, j)]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// ‖`z`‖ of a fast step's new state at `t` when it is finite and positive; otherwise the
    /// error, naming the first non-finite component of z.
    pub(super) fn checked_norm(&self, z: &DVector<f64>, t: f64) -> Result<f64, StructureError> {
        let norm = z.norm();
        if norm.is_finite() && norm > 0.0 {
            return Ok(norm);
        }
        let component = z.iter().position(|x| !x.is_finite()).unwrap_or(0);
        Err(StructureError::numerical(
            t,
            NumericalKind::StateNorm,
            format!(
                "fast integrator: state norm became {norm} (first bad entry: {})",
                state_component_label(component, self.omega0.len(), self.rigid)
            ),
        ))
    }

    /// `e` with the flight state at its time attached (when that state can be computed).
    pub(super) fn with_flight_state(&mut self, e: StructureError) -> StructureError {
        let StructureError::Numerical { t_s, .. } = e else {
            return e;
        };
        match self.flight_state(t_s) {
            Ok(f) => with_state(e, &f),
            Err(_) => e,
        }
    }
}

/// "elastic mode 3" or "rigid function 1": basis function `j` (0-based) in words.
fn basis_function_label(j: usize, rigid: usize) -> String {
    if j < rigid {
        format!("rigid function {}", j + 1)
    } else {
        format!("elastic mode {}", j - rigid + 1)
    }
}

/// Component `i` (0-based) of z = [Ω₀∘q, q̇] in words.
pub(super) fn state_component_label(i: usize, n: usize, rigid: usize) -> String {
    if i < n {
        format!("displacement of {}", basis_function_label(i, rigid))
    } else {
        format!("velocity of {}", basis_function_label(i - n, rigid))
    }
}

/// Attach the flight state to a numerical error.
pub(super) fn with_state(e: StructureError, f: &FlightState) -> StructureError {
    match e {
        StructureError::Numerical { t_s, kind, message } => StructureError::Numerical {
            t_s,
            kind,
            message: format!(
                "{message} (v = {:.3} m/s, Mach {:.4}, accel {:.3} m/s2, fuel {:?} kg/m)",
                f.speed_m_s, f.mach, f.accel_m_s2, f.fuel_kg_m
            ),
        },
        other => other,
    }
}
