//! The frozen-time tracking thread: the modes at t = m/rate, computed ahead of the time loop
//! on the other core, tracked by MAC, and handed over in order through a bounded channel, in
//! batches (one wake-up of the loop per batch, not per instant). The loop hands the instants
//! it has used back, and the tracking thread frees them: an allocation freed by the thread
//! that made it goes back to that thread's cache, where a free from the other thread takes
//! the allocator's arena lock against the tracking thread's own allocations.

use super::dynamics::with_state;
use crate::assembly::{LoadState, StructuralModel, SystemMatrices};
use crate::error::StructureError;
use crate::fault::{FaultKind, InjectedFault};
use crate::modal::{FrozenModes, WarmStart, analyze_from};
use crate::tracking::{ModeTracker, TrackedMode};
use std::collections::VecDeque;
use std::sync::mpsc::{Receiver, Sender, SyncSender};
use trajectory::{Flight, FlightState};

/// How far (in batches) the tracking thread may run ahead of the loop.
pub(super) const LOOKAHEAD: usize = 16;

/// Instants per batch.
const BATCH: usize = 16;

/// What the channel carries: instants in order, the last one possibly the failure that ended
/// the thread.
pub(super) type Batch = Vec<Result<TrackingInstant, StructureError>>;

/// One frozen-time analysis, computed ahead by the tracking thread.
pub(super) struct TrackingInstant {
    /// m: t = m/rate.
    pub(super) index: u64,
    /// t (s).
    pub(super) t_s: f64,
    /// The flight state at t.
    pub(super) flight: FlightState,
    /// The frozen-time modes at t.
    pub(super) frozen: FrozenModes,
    /// The modes numbered through the run so far.
    pub(super) tracked: Vec<TrackedMode>,
}

/// The tracking instants of a run, t = m·`dt` for m = 0…`count` (the last clamped to the end).
#[derive(Clone, Copy)]
pub(super) struct TrackingClock {
    /// Last index.
    pub(super) count: u64,
    /// 1/rate (s).
    pub(super) dt: f64,
}

/// The tracking thread: frozen-time analyses in order into `sender` (it stops after a
/// failure or when the receiver is gone); the instants the loop has used come back on
/// `used`, to be freed here.
pub(super) fn produce(
    model: &StructuralModel,
    flight: &Flight,
    clock: TrackingClock,
    fault: Option<InjectedFault>,
    sender: SyncSender<Batch>,
    used: Receiver<Vec<TrackingInstant>>,
) {
    let mut batch = Vec::with_capacity(BATCH);
    let (rigid, t_end) = (model.basis().rigid_count(), flight.t_end_s());
    let mut trajectory = flight.integrator();
    let mut tracker = ModeTracker::new();
    let mut warm = WarmStart::default();
    let mut matrices = SystemMatrices::zeros(model.dof());
    for index in 0..=clock.count {
        let t_s = ((index as f64) * clock.dt).min(t_end);
        let result = (|| {
            let f = trajectory
                .state_at(t_s)
                .map_err(|cause| StructureError::Flight { t_s, cause })?;
            trajectory.forget_before(t_s);
            model.check_thermal(t_s, &f.thermal_weights)?;
            model.assemble_into(&LoadState::from_flight(&f), &mut matrices);
            let frozen = if InjectedFault::hits(fault.as_ref(), FaultKind::EigenSolve, t_s) {
                Err(StructureError::Numerical {
                    t_s,
                    message: format!(
                        "frozen-time analysis: eigen-solve of the {0}x{0} state matrix (all {1} \
                         basis functions) failed (injected fault)",
                        2 * model.dof(),
                        model.dof()
                    ),
                })
            } else {
                analyze_from(&matrices, rigid, t_s, &mut warm)
            }
            .map_err(|e| with_state(e, &f))?;
            let tracked = tracker.track(&frozen, rigid);
            Ok(TrackingInstant {
                index,
                t_s,
                flight: f,
                frozen,
                tracked,
            })
        })();
        let failed = result.is_err();
        batch.push(result);
        if failed || batch.len() == BATCH || index == clock.count {
            used.try_iter().for_each(drop);
            let full = std::mem::replace(&mut batch, Vec::with_capacity(BATCH));
            if sender.send(full).is_err() || failed {
                return;
            }
        }
    }
}

/// The loop's end of the channel: the instants up to a time, in order.
pub(super) struct TrackingStream {
    receiver: Receiver<Batch>,
    /// The rest of the last batch.
    pending: VecDeque<Result<TrackingInstant, StructureError>>,
    clock: TrackingClock,
    next: u64,
    /// Used instants, sent back to the tracking thread a batch at a time.
    used: Vec<TrackingInstant>,
    give_back: Sender<Vec<TrackingInstant>>,
}

impl TrackingStream {
    /// The stream of `clock`'s instants arriving on `receiver`, the used ones going back on
    /// `give_back`.
    pub(super) fn new(
        receiver: Receiver<Batch>,
        give_back: Sender<Vec<TrackingInstant>>,
        clock: TrackingClock,
    ) -> Self {
        Self {
            receiver,
            pending: VecDeque::new(),
            clock,
            next: 0,
            used: Vec::with_capacity(BATCH),
            give_back,
        }
    }

    /// An instant the loop is done with, to be freed by the tracking thread.
    pub(super) fn done_with(&mut self, instant: TrackingInstant) {
        self.used.push(instant);
        if self.used.len() == BATCH {
            let used = std::mem::replace(&mut self.used, Vec::with_capacity(BATCH));
            // A tracking thread that has stopped frees nothing: the batch is dropped here.
            let _ = self.give_back.send(used);
        }
    }

    /// The next instant at or before `t_s` (1e-12 s of slack for the two clocks), or None.
    pub(super) fn next_until(
        &mut self,
        t_s: f64,
    ) -> Result<Option<TrackingInstant>, StructureError> {
        if self.next > self.clock.count || (self.next as f64) * self.clock.dt > t_s + 1e-12 {
            return Ok(None);
        }
        if self.pending.is_empty() {
            let batch = self
                .receiver
                .recv()
                .map_err(|_| StructureError::Numerical {
                    t_s,
                    message: "frozen-time tracking thread stopped".into(),
                })?;
            self.pending.extend(batch);
        }
        let instant = self.pending.pop_front().expect("a batch is never empty")?;
        debug_assert_eq!(instant.index, self.next);
        self.next += 1;
        Ok(Some(instant))
    }
}
