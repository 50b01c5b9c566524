//! The evolving response: the normalised state z, its log-amplification g, the finite-time
//! growth rate, and the sample the observers receive (docs/model.md §5).

use crate::error::{NumericalKind, StructureError};
use nalgebra::DVector;
use std::collections::VecDeque;

/// z with ‖z‖ = 1 and g(t) = ln(‖z(t)‖/‖z(0)‖), the scale taken out after every step.
pub(super) struct Response {
    /// The unit-norm state [Ω₀∘q, q̇].
    pub(super) z: DVector<f64>,
    /// g(t).
    pub(super) log_growth: f64,
}

impl Response {
    /// The response starting from `z0`; an error names the zero or non-finite state.
    pub(super) fn start(mut z0: DVector<f64>) -> Result<Self, StructureError> {
        let norm0 = z0.norm();
        if !(norm0.is_finite() && norm0 > 0.0) {
            return Err(StructureError::State {
                t_s: 0.0,
                message: "analysis.initial_state is zero".into(),
            });
        }
        z0 /= norm0;
        Ok(Self {
            z: z0,
            log_growth: 0.0,
        })
    }

    /// Rescale z to unit norm and add ln‖z‖ to g; `t` names the time in the error.
    pub(super) fn renormalise(&mut self, t: f64) -> Result<(), StructureError> {
        let norm = self.z.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(StructureError::numerical(
                t,
                NumericalKind::StateNorm,
                format!("state norm became {norm} (non-finite or zero)"),
            ));
        }
        self.z /= norm;
        self.log_growth += norm.ln();
        Ok(())
    }

    /// q = z_q/Ω₀ and q̇ of the unit-norm state, times the physical scale `amplitude`.
    pub(super) fn coordinates(
        &self,
        omega0: &DVector<f64>,
        amplitude: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let n = omega0.len();
        (
            (0..n).map(|j| self.z[j] / omega0[j] * amplitude).collect(),
            (0..n).map(|j| self.z[n + j] * amplitude).collect(),
        )
    }
}

/// Integration steps taken and redone (fast: steps of a refined interval; reference: rejected).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct StepCounts {
    /// Accepted steps.
    pub(super) taken: u64,
    /// Redone or rejected steps.
    pub(super) redone: u64,
}

/// One output sample of g.
#[derive(Clone, Copy)]
struct GrowthPoint {
    t_s: f64,
    log_growth: f64,
}

/// The finite-time growth rate dg/dt over the last `window_s` seconds of output samples, and
/// the largest value once a whole window has been seen.
pub(super) struct GrowthWindow {
    window_s: f64,
    history: VecDeque<GrowthPoint>,
    /// Largest rate over full windows (1/s).
    pub(super) max_rate_1_s: f64,
}

impl GrowthWindow {
    /// An empty window of `window_s` seconds.
    pub(super) fn new(window_s: f64) -> Self {
        Self {
            window_s,
            history: VecDeque::new(),
            max_rate_1_s: 0.0,
        }
    }

    /// Add the sample g(t) and return the rate over the window ending at t.
    pub(super) fn push(&mut self, t_s: f64, log_growth: f64) -> f64 {
        self.history.push_back(GrowthPoint { t_s, log_growth });
        while self.history.len() > 2 && t_s - self.history[1].t_s >= self.window_s {
            self.history.pop_front();
        }
        let rate = match (self.history.front(), self.history.back()) {
            (Some(first), Some(last)) if last.t_s > first.t_s => {
                (last.log_growth - first.log_growth) / (last.t_s - first.t_s)
            }
            _ => 0.0,
        };
        if t_s - self.history[0].t_s >= 0.999 * self.window_s {
            self.max_rate_1_s = self.max_rate_1_s.max(rate);
        }
        rate
    }
}
