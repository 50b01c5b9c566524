//! [`RrdFileSink`]: the `.rrd` file sink, with every write error reported.
//!
//! Rerun's own `FileSink` logs a failed write and stops, and a failed footer is only logged:
//! the stream cannot tell. This sink encodes the same bytes the same way (`Encoder::new_eager`,
//! protobuf, compressed, with footer) on a thread of its own, into an [`OutputFile`]
//! (`NAME.partial`). The first error stops the thread and is kept: [`RrdFileStatus::failed`]
//! turns true at once (the recorder checks it at every sample), a flush returns it, and
//! [`RrdFileStatus::take`] hands it over once the stream is dropped. On a clean end the thread
//! writes the footer and leaves the file to be committed.

use crate::output_file::OutputFile;
use rerun::external::re_build_info::CrateVersion;
use rerun::external::re_log_encoding::{EncodeError, Encoder, EncodingOptions};
use rerun::external::re_log_types::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

/// Messages waiting for the writer thread (as Rerun's file sink).
const QUEUE: usize = 1024;

enum Command {
    Send(LogMsg),
    Flush(SyncSender<Result<(), String>>),
}

/// How the file ended, shared between the sink's thread and the recorder.
#[derive(Default)]
pub(crate) struct RrdFileStatus {
    failed: AtomicBool,
    /// Set when the thread ends: the finished file, or the first error.
    end: Mutex<Option<Result<OutputFile, EncodeError>>>,
}

impl RrdFileStatus {
    /// A write has failed (the file is incomplete).
    pub(crate) fn failed(&self) -> bool {
        self.failed.load(Ordering::Acquire)
    }

    /// The file with its footer, or the first error; None while the thread runs (or after
    /// the first call).
    pub(crate) fn take(&self) -> Option<Result<OutputFile, EncodeError>> {
        self.end
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
    }

    fn end_with(&self, end: Result<OutputFile, EncodeError>) {
        if end.is_err() {
            self.failed.store(true, Ordering::Release);
        }
        *self.end.lock().unwrap_or_else(PoisonError::into_inner) = Some(end);
    }
}

/// A Rerun log sink writing an `.rrd` file through [`OutputFile`].
pub(crate) struct RrdFileSink {
    commands: Mutex<Option<SyncSender<Command>>>,
    thread: Mutex<Option<JoinHandle<()>>>,
    status: Arc<RrdFileStatus>,
}

impl RrdFileSink {
    /// Writes the stream header to `file` and starts the writer thread.
    pub(crate) fn new(file: OutputFile) -> Result<(Self, Arc<RrdFileStatus>), EncodeError> {
        let encoder = Encoder::new_eager(
            CrateVersion::LOCAL,
            EncodingOptions::PROTOBUF_COMPRESSED,
            file,
        )?;
        let status = Arc::new(RrdFileStatus::default());
        let (commands, queue) = std::sync::mpsc::sync_channel(QUEUE);
        let thread = std::thread::Builder::new()
            .name("rrd_writer".into())
            .spawn({
                let status = status.clone();
                move || status.end_with(write(encoder, &queue))
            })
            .map_err(EncodeError::Write)?;
        let sink = Self {
            commands: Mutex::new(Some(commands)),
            thread: Mutex::new(Some(thread)),
            status: status.clone(),
        };
        Ok((sink, status))
    }

    fn send_command(&self, command: Command) -> bool {
        let commands = self.commands.lock().unwrap_or_else(PoisonError::into_inner);
        commands
            .as_ref()
            .is_some_and(|commands| commands.send(command).is_ok())
    }
}

/// The thread: append every message, flush when asked; at the end of the stream the footer.
/// Stops at the first error (the encoder's own drop then tries the footer, into the partial
/// file).
fn write(
    mut encoder: Encoder<OutputFile>,
    queue: &Receiver<Command>,
) -> Result<OutputFile, EncodeError> {
    for command in queue {
        match command {
            Command::Send(message) => {
                encoder.append(&message)?;
            }
            Command::Flush(done) => {
                let flushed = encoder.flush_blocking();
                done.send(flushed.as_ref().map(|_| ()).map_err(|e| e.to_string()))
                    .ok();
                flushed?;
            }
        }
    }
    encoder.finish()?;
    encoder.into_inner()
}

impl LogSink for RrdFileSink {
    fn send(&self, message: LogMsg) {
        // A refused send means the thread stopped on an error, which the status holds.
        self.send_command(Command::Send(message));
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        let stopped = || SinkFlushError::failed("the .rrd writer stopped after a write error");
        let (done, result) = std::sync::mpsc::sync_channel(1);
        if !self.send_command(Command::Flush(done)) {
            return Err(stopped());
        }
        match result.recv_timeout(timeout) {
            Ok(flushed) => flushed.map_err(SinkFlushError::failed),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Err(SinkFlushError::Timeout),
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => Err(stopped()),
        }
    }

    /// As Rerun's file sink: the footer is written when the sink is dropped.
    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}

impl Drop for RrdFileSink {
    /// Ends the stream (the thread writes the footer) and waits for the thread.
    fn drop(&mut self) {
        drop(
            self.commands
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .take(),
        );
        let thread = self
            .thread
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        if let Some(thread) = thread
            && thread.join().is_err()
        {
            self.status
                .end_with(Err(EncodeError::Write(std::io::Error::other(
                    "the .rrd writer thread panicked",
                ))));
        }
    }
}
