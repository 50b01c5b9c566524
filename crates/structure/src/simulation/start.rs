//! The start of a run: the scaling Ω₀ of the state and the initial state z(0)
//! (docs/model.md §5).

use super::config::InitialState;
use crate::assembly::{LoadState, StructuralModel};
use crate::error::StructureError;
use nalgebra::DVector;
use trajectory::FlightState;

/// Ω₀ and the period that sets the growth-rate window.
pub(super) struct Scaling {
    /// Ω₀ⱼ = √(Kⱼⱼ/Mⱼⱼ) at t = 0 (rad/s).
    pub(super) omega0: DVector<f64>,
    /// The lowest positive Ω₀ⱼ (rad/s); 1 when none is positive.
    pub(super) lowest_rad_s: f64,
}

/// Ω₀ⱼ = √(Kⱼⱼ/Mⱼⱼ) of the flight state `f0` at t = 0; where Kⱼⱼ ≤ 0 there, the rest state's
/// (v = v̇ = 0) Kⱼⱼ; functions still without a positive value (rigid functions) take the
/// lowest positive Ω₀.
pub(super) fn scaling(model: &StructuralModel, f0: &FlightState) -> Scaling {
    let n = model.dof();
    let mut load = LoadState::from_flight(f0);
    let at_start = model.assemble(&load);
    load.speed_m_s = 0.0;
    load.accel_m_s2 = 0.0;
    let at_rest = model.assemble(&load);
    let mut omega0 = DVector::from_fn(n, |j, _| {
        let k = at_start.stiffness[(j, j)];
        let k = if k > 0.0 {
            k
        } else {
            at_rest.stiffness[(j, j)]
        };
        if k > 0.0 {
            (k / at_start.mass[(j, j)]).sqrt()
        } else {
            0.0
        }
    });
    let lowest = omega0
        .iter()
        .copied()
        .filter(|&w| w > 0.0)
        .fold(f64::INFINITY, f64::min);
    let lowest = if lowest.is_finite() { lowest } else { 1.0 };
    omega0
        .iter_mut()
        .filter(|w| **w <= 0.0)
        .for_each(|w| *w = lowest);
    Scaling {
        omega0,
        lowest_rad_s: lowest,
    }
}

/// z(0) as the settings give it (not yet normalised), for `n` basis functions.
pub(super) fn initial_state(
    initial: &InitialState,
    n: usize,
) -> Result<DVector<f64>, StructureError> {
    if let Some(problem) = initial.problem(n) {
        return Err(StructureError::State {
            t_s: 0.0,
            message: problem.to_string(),
        });
    }
    Ok(match initial {
        InitialState::Uniform => {
            let mut z = DVector::zeros(2 * n);
            z.rows_mut(0, n).fill(1.0);
            z
        }
        InitialState::Mode { mode } => {
            let mut z = DVector::zeros(2 * n);
            z[mode - 1] = 1.0;
            z
        }
        InitialState::Vector { z_q, q_dot } => {
            DVector::from_iterator(2 * n, z_q.iter().chain(q_dot).copied())
        }
    })
}
