//! The frozen-time tracking: the modes at t = m/rate, computed ahead of the time loop on the
//! other core (or by the loop itself, inline, when a study runs one case per core), tracked by MAC, and handed over in order through a bounded channel, in
//! batches (one wake-up of the loop per batch, not per instant). The loop hands the instants
//! it has used back, and the tracking thread frees them: an allocation freed by the thread
//! that made it goes back to that thread's cache, where a free from the other thread takes
//! the allocator's arena lock against the tracking thread's own allocations.

use super::dynamics::with_state;
use crate::assembly::{LoadState, StructuralModel, SystemMatrices};
use crate::error::{NumericalKind, StructureError};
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

/// The frozen-time analyses of a run in order, a batch at a time: what the tracking thread
/// computes ahead, or what the loop computes itself when tracking inline.
pub(super) struct Producer<'a> {
    model: &'a StructuralModel,
    clock: TrackingClock,
    fault: Option<InjectedFault>,
    rigid: usize,
    t_end: f64,
    trajectory: trajectory::FlightIntegrator,
    tracker: ModeTracker,
    warm: WarmStart,
    matrices: SystemMatrices,
    /// The next instant's index.
    index: u64,
    /// After a failure nothing more is produced.
    failed: bool,
}

impl<'a> Producer<'a> {
    /// The analyses of `model` along `flight` at `clock`'s instants.
    pub(super) fn new(
        model: &'a StructuralModel,
        flight: &Flight,
        clock: TrackingClock,
        fault: Option<InjectedFault>,
    ) -> Self {
        Self {
            model,
            clock,
            fault,
            rigid: model.basis().rigid_count(),
            t_end: flight.t_end_s(),
            trajectory: flight.integrator(),
            tracker: ModeTracker::new(),
            warm: WarmStart::default(),
            matrices: SystemMatrices::zeros(model.dof()),
            index: 0,
            failed: false,
        }
    }

    /// The next batch (up to [`BATCH`] instants, the last one possibly the failure that ends
    /// the run's tracking); None after the last instant or a failure.
    pub(super) fn next_batch(&mut self) -> Option<Batch> {
        if self.failed || self.index > self.clock.count {
            return None;
        }
        let mut batch = Vec::with_capacity(BATCH);
        while batch.len() < BATCH && self.index <= self.clock.count {
            let result = self.instant(self.index);
            self.index += 1;
            self.failed = result.is_err();
            batch.push(result);
            if self.failed {
                break;
            }
        }
        Some(batch)
    }

    fn instant(&mut self, index: u64) -> Result<TrackingInstant, StructureError> {
        let (model, rigid) = (self.model, self.rigid);
        let t_s = ((index as f64) * self.clock.dt).min(self.t_end);
        let f = self
            .trajectory
            .state_at(t_s)
            .map_err(|cause| StructureError::Flight { t_s, cause })?;
        self.trajectory.forget_before(t_s);
        model.check_thermal(t_s, &f.thermal_weights)?;
        model.assemble_into(&LoadState::from_flight(&f), &mut self.matrices);
        let frozen = if InjectedFault::hits(self.fault.as_ref(), FaultKind::EigenSolve, t_s) {
            Err(StructureError::numerical(
                t_s,
                NumericalKind::EigenSolve,
                format!(
                    "frozen-time analysis: eigen-solve of the {0}x{0} state matrix (all {1} \
                     basis functions) failed (injected fault)",
                    2 * model.dof(),
                    model.dof()
                ),
            ))
        } else {
            analyze_from(&self.matrices, rigid, t_s, &mut self.warm)
        }
        .map_err(|e| with_state(e, &f))?;
        let tracked = self.tracker.track(&frozen, rigid);
        Ok(TrackingInstant {
            index,
            t_s,
            flight: f,
            frozen,
            tracked,
        })
    }
}

/// The tracking thread: `producer`'s batches in order into `sender` (it stops after a
/// failure or when the receiver is gone); the instants the loop has used come back on
/// `used`, to be freed here.
pub(super) fn produce(
    mut producer: Producer<'_>,
    sender: SyncSender<Batch>,
    used: Receiver<Vec<TrackingInstant>>,
) {
    while let Some(batch) = producer.next_batch() {
        used.try_iter().for_each(drop);
        if sender.send(batch).is_err() {
            return;
        }
    }
}

/// Where the loop's instants come from.
enum Source<'a> {
    /// The tracking thread, computing ahead; the used instants go back to it to be freed.
    Thread {
        receiver: Receiver<Batch>,
        give_back: Sender<Vec<TrackingInstant>>,
        used: Vec<TrackingInstant>,
    },
    /// The loop itself, a batch when it needs one (a study that runs one case per core).
    Inline(Box<Producer<'a>>),
}

/// The loop's end of the tracking: the instants up to a time, in order.
pub(super) struct TrackingStream<'a> {
    source: Source<'a>,
    /// The rest of the last batch.
    pending: VecDeque<Result<TrackingInstant, StructureError>>,
    clock: TrackingClock,
    next: u64,
}

impl<'a> TrackingStream<'a> {
    /// The stream of `clock`'s instants arriving on `receiver`, the used ones going back on
    /// `give_back`.
    pub(super) fn from_thread(
        receiver: Receiver<Batch>,
        give_back: Sender<Vec<TrackingInstant>>,
        clock: TrackingClock,
    ) -> Self {
        Self {
            source: Source::Thread {
                receiver,
                give_back,
                used: Vec::with_capacity(BATCH),
            },
            pending: VecDeque::new(),
            clock,
            next: 0,
        }
    }

    /// The stream of `producer`'s instants, computed by the loop as it needs them.
    pub(super) fn inline(producer: Producer<'a>, clock: TrackingClock) -> Self {
        Self {
            source: Source::Inline(Box::new(producer)),
            pending: VecDeque::new(),
            clock,
            next: 0,
        }
    }

    /// An instant the loop is done with, to be freed by the tracking thread (inline: here).
    pub(super) fn done_with(&mut self, instant: TrackingInstant) {
        let Source::Thread {
            give_back, used, ..
        } = &mut self.source
        else {
            return;
        };
        used.push(instant);
        if used.len() == BATCH {
            let batch = std::mem::replace(used, Vec::with_capacity(BATCH));
            // A tracking thread that has stopped frees nothing: the batch is dropped here.
            let _ = give_back.send(batch);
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
            let batch = match &mut self.source {
                Source::Thread { receiver, .. } => receiver.recv().ok(),
                Source::Inline(producer) => producer.next_batch(),
            }
            .ok_or_else(|| {
                StructureError::numerical(
                    t_s,
                    NumericalKind::TrackingStopped,
                    "frozen-time tracking stopped",
                )
            })?;
            self.pending.extend(batch);
        }
        let instant = self.pending.pop_front().expect("a batch is never empty")?;
        debug_assert_eq!(instant.index, self.next);
        self.next += 1;
        Ok(Some(instant))
    }
}
