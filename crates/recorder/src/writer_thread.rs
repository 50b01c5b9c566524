//! The MCAP writer on a thread of its own while samples arrive.
//!
//! zstd compression is most of what recording MCAP costs; on its own thread it runs beside the
//! simulation (whose frozen-time tracking thread leaves part of the second core free) instead of
//! after every sample. The flight loop's thread still encodes every message (the JSON borrows
//! from the samples), straight into a batch buffer; full batches go through a bounded channel,
//! so memory stays bounded (at most [`QUEUE`] batches of about [`BATCH_BYTES`] in flight) and a
//! fast producer waits for the writer rather than queueing the flight.
//!
//! Deterministic: the writer thread makes exactly the calls the recorder would have made itself
//! (`write_to_known_channel` per message, `flush` at the same points), in the same order, so the
//! file is byte for byte the same. A flush is synchronous (the caller waits until the chunk is
//! closed and the file flushed), so "a killed run is readable up to the last flush" still holds.
//! The first error stops the thread; the caller sees it at its next batch, flush or at
//! [`WriterThread::join`], and the writer comes back with it (so `finish` or `Drop` can still
//! try to finalise the file).

use crate::output_file::OutputFile;
use mcap::records::MessageHeader;
use mcap::{McapError, Writer};
use std::io::{BufWriter, Seek, Write};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;

/// The MCAP writer of a recording.
pub(crate) type McapWriter = Writer<BufWriter<OutputFile>>;

/// A batch is sent once its messages hold this many bytes.
pub(crate) const BATCH_BYTES: usize = 256 * 1024;
/// Batches in flight at most (sent, not yet written).
pub(crate) const QUEUE: usize = 8;

/// Messages encoded one after the other into `data`; message i ends at `ends[i]`.
#[derive(Default)]
struct Batch {
    headers: Vec<MessageHeader>,
    ends: Vec<usize>,
    data: Vec<u8>,
}

impl Batch {
    fn with_capacity() -> Self {
        Self {
            headers: Vec::with_capacity(64),
            ends: Vec::with_capacity(64),
            data: Vec::with_capacity(BATCH_BYTES + 16 * 1024),
        }
    }

    fn clear(&mut self) {
        self.headers.clear();
        self.ends.clear();
        self.data.clear();
    }
}

enum Op {
    Messages(Batch),
    /// Close the chunk and flush the file, then acknowledge.
    Flush,
}

/// What the writer thread ends with: the writer, and its first error if any.
type Outcome<W> = (Writer<W>, Result<(), McapError>);

/// The writer thread stopped (after an error, or a panic): [`WriterThread::join`] tells why.
#[derive(Debug)]
pub(crate) struct Stopped;

/// Handle of the writer thread, with the batch being filled.
pub(crate) struct WriterThread<W: Write + Seek + Send + 'static = BufWriter<OutputFile>> {
    ops: Option<SyncSender<Op>>,
    acks: Receiver<()>,
    recycled: Receiver<Batch>,
    handle: Option<JoinHandle<Outcome<W>>>,
    batch: Batch,
}

impl<W: Write + Seek + Send + 'static> WriterThread<W> {
    /// Moves the writer out of `slot` to a new thread; leaves it there if no thread could be
    /// started (or `slot` is empty).
    pub(crate) fn spawn(slot: &mut Option<Writer<W>>) -> Option<Self> {
        let writer = slot.take()?;
        let (ops, op_rx) = sync_channel::<Op>(QUEUE);
        let (ack_tx, acks) = sync_channel::<()>(1);
        let (recycle_tx, recycled) = sync_channel::<Batch>(QUEUE + 2);
        // The writer goes to the thread through a channel so that it can come back if the
        // thread cannot be started.
        let (writer_tx, writer_rx) = sync_channel::<Writer<W>>(1);
        let spawned = std::thread::Builder::new()
            .name("mcap-writer".to_owned())
            .spawn(move || {
                let Ok(writer) = writer_rx.recv() else {
                    unreachable!("the writer is sent right after the thread starts")
                };
                run(writer, &op_rx, &ack_tx, &recycle_tx)
            });
        match spawned {
            Ok(handle) => {
                if let Err(returned) = writer_tx.send(writer) {
                    // The thread is gone already: keep writing here.
                    *slot = Some(returned.0);
                    return None;
                }
                Some(Self {
                    ops: Some(ops),
                    acks,
                    recycled,
                    handle: Some(handle),
                    batch: Batch::with_capacity(),
                })
            }
            Err(_) => {
                *slot = Some(writer);
                None
            }
        }
    }

    /// The buffer to append the next message's bytes to (then [`Self::push`] it).
    pub(crate) fn buffer(&mut self) -> &mut Vec<u8> {
        &mut self.batch.data
    }

    /// The bytes appended to [`Self::buffer`] since `start` are one message with `header`.
    pub(crate) fn push(&mut self, header: MessageHeader, start: usize) -> Result<(), Stopped> {
        debug_assert_eq!(start, self.batch.ends.last().copied().unwrap_or(0));
        self.batch.headers.push(header);
        self.batch.ends.push(self.batch.data.len());
        if self.batch.data.len() >= BATCH_BYTES {
            self.send_batch()?;
        }
        Ok(())
    }

    fn send_batch(&mut self) -> Result<(), Stopped> {
        if self.batch.headers.is_empty() {
            return Ok(());
        }
        let next = self
            .recycled
            .try_recv()
            .unwrap_or_else(|_| Batch::with_capacity());
        let full = std::mem::replace(&mut self.batch, next);
        self.send(Op::Messages(full))
    }

    fn send(&mut self, op: Op) -> Result<(), Stopped> {
        let ops = self.ops.as_ref().ok_or(Stopped)?;
        ops.send(op).map_err(|_| Stopped)
    }

    /// Everything pushed so far is written, the chunk closed and the file flushed, on return.
    pub(crate) fn flush(&mut self) -> Result<(), Stopped> {
        self.send_batch()?;
        self.send(Op::Flush)?;
        self.acks.recv().map_err(|_| Stopped)
    }

    /// Writes what is pushed, stops the thread and gives the writer back, with the first error
    /// the thread met. None if the thread panicked (the writer is lost with it).
    pub(crate) fn join(mut self) -> (Option<Writer<W>>, Result<(), McapError>) {
        let sent = self.send_batch();
        // Closing the channel ends the thread's loop.
        self.ops = None;
        let Some(handle) = self.handle.take() else {
            return (None, Err(stopped_error()));
        };
        match handle.join() {
            Ok((writer, result)) => {
                let result = result.and_then(|()| sent.map_err(|Stopped| stopped_error()));
                (Some(writer), result)
            }
            Err(_) => (None, Err(stopped_error())),
        }
    }
}

fn stopped_error() -> McapError {
    McapError::Io(std::io::Error::other("the MCAP writer thread stopped"))
}

/// The thread: every batch's messages in order, flushes when asked; stops at the first error.
fn run<W: Write + Seek>(
    mut writer: Writer<W>,
    ops: &Receiver<Op>,
    acks: &SyncSender<()>,
    recycle: &SyncSender<Batch>,
) -> Outcome<W> {
    for op in ops {
        match op {
            Op::Messages(mut batch) => {
                let mut start = 0;
                for (header, &end) in batch.headers.iter().zip(&batch.ends) {
                    if let Err(e) = writer.write_to_known_channel(header, &batch.data[start..end]) {
                        return (writer, Err(e));
                    }
                    start = end;
                }
                batch.clear();
                // A full pool just drops the batch.
                if let Err(TrySendError::Disconnected(_)) = recycle.try_send(batch) {
                    // The recorder is gone; keep writing what was sent.
                }
            }
            Op::Flush => {
                if let Err(e) = writer.flush() {
                    return (writer, Err(e));
                }
                if acks.send(()).is_err() {
                    // Nobody waits any more (the recorder was dropped mid-flush).
                    break;
                }
            }
        }
    }
    (writer, Ok(()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mcap::{Compression, WriteOptions};
    use std::collections::BTreeMap;
    use std::io::Cursor;

    /// A file that fails every write once it would grow past `limit` bytes.
    struct Full {
        inner: Cursor<Vec<u8>>,
        limit: u64,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.inner.position() + buf.len() as u64 > self.limit {
                return Err(std::io::Error::other("disk full"));
            }
            self.inner.write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for Full {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            self.inner.seek(pos)
        }
    }

    fn writer<W: Write + Seek>(w: W) -> (Writer<W>, u16) {
        let mut writer = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_level(1)
            .compression_threads(0)
            .chunk_size(Some(64 * 1024))
            .create(w)
            .expect("writer");
        let schema = writer.add_schema("s", "jsonschema", b"{}").expect("schema");
        let channel = writer
            .add_channel(schema, "/t", "json", &BTreeMap::new())
            .expect("channel");
        (writer, channel)
    }

    fn message(i: u32) -> Vec<u8> {
        format!("{{\"i\":{i},\"x\":{}}}", f64::from(i).sqrt()).into_bytes()
    }

    fn header(channel: u16, i: u32) -> MessageHeader {
        MessageHeader {
            channel_id: channel,
            sequence: i,
            log_time: u64::from(i) * 1000,
            publish_time: u64::from(i) * 1000,
        }
    }

    #[test]
    fn the_thread_writes_the_same_bytes() {
        let (mut direct, channel) = writer(Cursor::new(Vec::new()));
        let (threaded, _) = writer(Cursor::new(Vec::new()));
        let mut slot = Some(threaded);
        let mut thread = WriterThread::spawn(&mut slot).expect("thread");
        assert!(slot.is_none());
        for i in 0..50_000 {
            direct
                .write_to_known_channel(&header(channel, i), &message(i))
                .expect("write");
            let start = thread.buffer().len();
            thread.buffer().extend_from_slice(&message(i));
            thread.push(header(channel, i), start).expect("push");
            if i % 7919 == 0 {
                direct.flush().expect("flush");
                thread.flush().expect("flush");
            }
        }
        let (threaded, result) = thread.join();
        result.expect("no error");
        let mut threaded = threaded.expect("writer back");
        direct.finish().expect("finish");
        threaded.finish().expect("finish");
        assert!(direct.into_inner().into_inner() == threaded.into_inner().into_inner());
    }

    #[test]
    fn a_write_error_stops_the_thread_and_comes_back() {
        let (full, channel) = writer(Full {
            inner: Cursor::new(Vec::new()),
            limit: 200_000,
        });
        let mut slot = Some(full);
        let mut thread = WriterThread::spawn(&mut slot).expect("thread");
        let mut stopped_at = None;
        for i in 0..200_000 {
            let start = thread.buffer().len();
            thread.buffer().extend_from_slice(&message(i));
            let sent = thread.push(header(channel, i), start);
            // A flush every 1000 messages, as the recorder does every simulated second.
            let sent = sent.and_then(|()| {
                if i % 1000 == 999 {
                    thread.flush()
                } else {
                    Ok(())
                }
            });
            if sent.is_err() {
                stopped_at = Some(i);
                break;
            }
        }
        // About 200 kB of compressed chunks hold well under 200 000 messages.
        assert!(stopped_at.is_some(), "the error never came back");
        let (writer, result) = thread.join();
        let error = result.expect_err("the write error");
        assert!(format!("{error:?}").contains("disk full"), "{error:?}");
        assert!(writer.is_some(), "the writer comes back with the error");
    }
}
