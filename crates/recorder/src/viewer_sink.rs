//! [`ViewerSink`]: Rerun's gRPC sink to a live viewer, with a viewer that cannot be reached
//! reported instead of waited for.
//!
//! Rerun 0.36's gRPC client retries a refused connection forever, queues 100 messages before it
//! blocks the sender, and on drop flushes without a time limit: a run streaming to a closed port
//! hung. This sink keeps the messages itself until the client is connected (in order, then hands
//! them over), and gives up once the viewer has not accepted the connection within
//! [`CONNECT_GRACE`] or has dropped it: the status then holds the reason, the recorder turns it
//! into an error at its next sample, and the client is never asked to flush into nothing.

use rerun::external::re_log_types::LogMsg;
use rerun::sink::{GrpcSink, GrpcSinkConnectionState, LogSink, SinkFlushError};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// How long a viewer may take to accept the connection.
pub(crate) const CONNECT_GRACE: Duration = Duration::from_secs(5);

/// Why the viewer is given up, shared with the recorder.
#[derive(Default)]
pub(crate) struct ViewerStatus {
    failed: AtomicBool,
    reason: Mutex<Option<String>>,
}

impl ViewerStatus {
    /// The reason the viewer was given up, once it has been.
    pub(crate) fn failure(&self) -> Option<String> {
        if !self.failed.load(Ordering::Acquire) {
            return None;
        }
        self.reason
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    fn fail(&self, reason: String) {
        let mut slot = self.reason.lock().unwrap_or_else(PoisonError::into_inner);
        slot.get_or_insert(reason);
        self.failed.store(true, Ordering::Release);
    }
}

/// A gRPC sink that holds messages until connected and gives up on an unreachable viewer.
pub(crate) struct ViewerSink {
    grpc: Mutex<Option<GrpcSink>>,
    /// Messages waiting for the connection.
    waiting: Mutex<Vec<LogMsg>>,
    started: Instant,
    status: Arc<ViewerStatus>,
}

impl ViewerSink {
    pub(crate) fn new(grpc: GrpcSink) -> (Self, Arc<ViewerStatus>) {
        let status = Arc::new(ViewerStatus::default());
        let sink = Self {
            grpc: Mutex::new(Some(grpc)),
            waiting: Mutex::new(Vec::new()),
            started: Instant::now(),
            status: status.clone(),
        };
        (sink, status)
    }

    /// Connected (the waiting messages handed over), still connecting, or given up.
    fn poll(&self, grpc: &GrpcSink) -> Poll {
        if self.status.failure().is_some() {
            return Poll::GivenUp;
        }
        match grpc.status() {
            GrpcSinkConnectionState::Connected => {
                let waiting = std::mem::take(
                    &mut *self.waiting.lock().unwrap_or_else(PoisonError::into_inner),
                );
                for message in waiting {
                    grpc.send(message);
                }
                Poll::Connected
            }
            GrpcSinkConnectionState::Connecting { .. }
                if self.started.elapsed() < CONNECT_GRACE =>
            {
                Poll::Connecting
            }
            GrpcSinkConnectionState::Connecting { .. } => {
                self.give_up(format!(
                    "the viewer did not accept the connection within {} s",
                    CONNECT_GRACE.as_secs()
                ));
                Poll::GivenUp
            }
            GrpcSinkConnectionState::Disconnected(Ok(())) => {
                self.give_up("the viewer closed the connection".into());
                Poll::GivenUp
            }
            GrpcSinkConnectionState::Disconnected(Err(e)) => {
                self.give_up(format!("the connection to the viewer failed: {e}"));
                Poll::GivenUp
            }
        }
    }

    fn give_up(&self, reason: String) {
        self.status.fail(reason);
        self.waiting
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clear();
    }
}

enum Poll {
    Connected,
    Connecting,
    GivenUp,
}

impl LogSink for ViewerSink {
    fn send(&self, message: LogMsg) {
        let grpc = self.grpc.lock().unwrap_or_else(PoisonError::into_inner);
        let Some(grpc) = grpc.as_ref() else { return };
        match self.poll(grpc) {
            Poll::Connected => grpc.send(message),
            Poll::Connecting => self
                .waiting
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .push(message),
            Poll::GivenUp => {}
        }
    }

    /// Waits (up to `timeout`, and within the connection grace) for the connection, then
    /// flushes the client.
    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        let deadline = Instant::now().checked_add(timeout);
        let grpc = self.grpc.lock().unwrap_or_else(PoisonError::into_inner);
        let Some(grpc) = grpc.as_ref() else {
            return Ok(());
        };
        loop {
            match self.poll(grpc) {
                Poll::Connected => return grpc.flush_blocking(timeout),
                Poll::GivenUp => {
                    return Err(SinkFlushError::failed(
                        self.status.failure().unwrap_or_default(),
                    ));
                }
                Poll::Connecting if deadline.is_some_and(|d| Instant::now() >= d) => {
                    return Err(SinkFlushError::Timeout);
                }
                Poll::Connecting => std::thread::sleep(Duration::from_millis(20)),
            }
        }
    }

    fn default_batcher_config(&self) -> rerun::log::ChunkBatcherConfig {
        rerun::log::ChunkBatcherConfig::LOW_LATENCY
    }
}

impl Drop for ViewerSink {
    /// A viewer given up is never connected: its client would flush into nothing without a time
    /// limit, so it is left to the end of the process instead of dropped.
    fn drop(&mut self) {
        let grpc = self
            .grpc
            .get_mut()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        if let Some(grpc) = grpc {
            match grpc.status() {
                GrpcSinkConnectionState::Connected => drop(grpc),
                _ => std::mem::forget(grpc),
            }
        }
    }
}
