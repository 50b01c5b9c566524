//! [`McapRecorder`]: the flight as an MCAP file with JSON messages and JSON Schemas.

use crate::RecorderError;
use crate::RecordingOptions;
use crate::beam::BeamGrid;
use crate::json::{self, BeamJson, LineEntity};
use crate::mcap_header::{
    Channel, Channels, Keeps, LIBRARY, Topic, add_channels, axis_scene, write_run_header,
};
use crate::mcap_topics::{ATTACHMENT_SUMMARY, METADATA_SUMMARY};
use crate::messages::{
    DEFLECTION_RGB, LOG_INFO, LOG_WARNING, LogMsg, MODE_RGB, ModesMsg, ResponseMsg, TemperatureMsg,
    TemperatureStats, Time, WallsMsg, event_is_warning, event_kind_name, write_mode_label,
};
use crate::options::{Decimator, index_to_ns, seconds_to_ns};
use crate::output_file::OutputFile;
use crate::writer_thread::{McapWriter, Stopped, WriterThread};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, McapError, WriteOptions};
use serde::Serialize;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use structure::observer::{
    FlightObserver, ModesSample, ObserverError, ResponseSample, RunContext, RunEvent,
};
use structure::simulation::RunSummary;

/// zstd level 1: on these JSON chunks both faster than the default level 3 (1.2 to 1.7 times
/// the throughput) and smaller (the 10.2 s boost: 19.5 MB instead of 19.9 MB).
const ZSTD_LEVEL: u32 = 1;

/// One recording between `start` and `finish`: its channels, clocks and reused buffers.
struct McapSession {
    channels: Channels,
    response_rate_hz: f64,
    tracking_rate_hz: f64,
    response_keep: Decimator,
    temperature_keep: Decimator,
    beam_keep: Decimator,
    modes_keep: Decimator,
    grid: BeamGrid,
    fuel_regions: Vec<String>,
    temperature_x_m: Vec<f64>,
    /// `temperature_x_m` as a JSON array, formatted once.
    temperature_x_json: String,
    /// The flight, for the walls' heating (with the aerothermal model).
    flight: Option<trajectory::Flight>,
    /// The constant JSON of the drawn lines.
    beam: BeamJson,
    /// Reused: one line on the grid.
    line: Vec<f64>,
    /// Reused: an entity id, a metadata value and a label of `/beam`.
    id: String,
    value: String,
    label: String,
    /// Reused: one encoded message.
    buffer: Vec<u8>,
    next_flush_ns: u64,
    flush_interval_ns: u64,
    last_log_ns: u64,
}

/// Streams a flight to an MCAP file as it runs (bounded memory: nothing but the current chunk is
/// kept).
///
/// JSON messages with a JSON Schema per channel, zstd-compressed chunks, and on finish the
/// summary section with message and chunk indexes. Every [`RecordingOptions::flush_interval_s`]
/// of simulation time the current chunk is closed and the file flushed, so a killed run leaves a
/// readable file up to that point. Log time = publish time = simulation time (integer ns, from
/// the sample index); no wall-clock value enters the file, so two recordings of the same samples
/// are byte-identical.
///
/// Between `start` and `finish` the writer (and so the zstd compression) runs on a thread of
/// its own, fed with batches of encoded messages through a bounded channel; the file is the same
/// as if it were written on the calling thread, a periodic flush waits for the writer, and a
/// write error comes back from the next flush, at the latest from `finish`.
pub struct McapRecorder {
    /// The file being written (`NAME.partial`); renamed to `NAME` on a complete finish.
    path: PathBuf,
    options: RecordingOptions,
    /// The writer when it is on this thread: before the first sample and after the last (or
    /// when no thread could be started, or after the thread stopped on an error).
    writer: Option<McapWriter>,
    /// The writer thread, between `start` and `finish`.
    thread: Option<WriterThread<BufWriter<OutputFile>>>,
    run: Option<McapSession>,
    /// A write failed: the file is not complete and is never committed.
    failed: bool,
    /// The final name, once the file is complete and renamed there.
    committed: Option<PathBuf>,
}

impl McapRecorder {
    /// Creates (truncates) `PATH.partial` and writes the MCAP header; a complete `finish`
    /// renames it to `path` ([`OutputFile`]).
    pub fn create(path: &Path, options: RecordingOptions) -> Result<Self, RecorderError> {
        options.validate()?;
        let file = OutputFile::create(path)?;
        let path = file.partial_path().to_owned();
        let path = path.as_path();
        let writer = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_level(ZSTD_LEVEL)
            // Single-threaded zstd: the output does not depend on the machine's core count.
            .compression_threads(0)
            .profile("")
            .library(LIBRARY)
            .create(BufWriter::new(file))
            .map_err(|source| RecorderError::Mcap {
                path: path.to_owned(),
                source,
            })?;
        Ok(Self {
            path: path.to_owned(),
            options,
            writer: Some(writer),
            thread: None,
            run: None,
            failed: false,
            committed: None,
        })
    }

    /// The file being written (`NAME.partial`).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The final name, once `finish` has completed the file and renamed it there; None
    /// before, or when a write failed (what was written is at [`Self::path`]).
    pub fn committed(&self) -> Option<&Path> {
        self.committed.as_deref()
    }

    /// Notes a failed write: from then on the file is not committed.
    fn watch<T>(&mut self, result: Result<T, RecorderError>) -> Result<T, RecorderError> {
        if let Err(e) = &result {
            self.failed |= e.is_output_failure();
        }
        result
    }

    fn mcap_error(&self, source: mcap::McapError) -> RecorderError {
        RecorderError::Mcap {
            path: self.path.clone(),
            source,
        }
    }

    fn not_recording(&self, call: &'static str) -> RecorderError {
        RecorderError::NotRecording {
            destination: self.path.display().to_string(),
            call,
        }
    }

    fn begin(&mut self, context: &RunContext<'_>) -> Result<(), RecorderError> {
        for (name, value) in [
            ("RunContext::response_rate_hz", context.response_rate_hz),
            ("RunContext::tracking_rate_hz", context.tracking_rate_hz),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(RecorderError::InvalidOption {
                    name,
                    value,
                    expected: "a positive finite number",
                });
            }
        }
        let path = self.path.clone();
        if self.run.is_some() {
            return Err(self.not_recording("start (called twice)"));
        }
        let Some(writer) = self.writer.as_mut() else {
            return Err(self.not_recording("start (after finish)"));
        };

        let response_keep = Decimator::new(
            context.response_rate_hz,
            Some(self.options.response_rate_hz),
        );
        let temperature_keep = Decimator::new(
            context.response_rate_hz,
            Some(self.options.temperature_rate_hz),
        );
        let beam_keep = Decimator::new(context.response_rate_hz, Some(self.options.beam_rate_hz));
        let modes_keep = Decimator::new(context.tracking_rate_hz, self.options.modes_rate_hz);

        let keeps = Keeps {
            response: response_keep,
            temperature: temperature_keep,
            beam: beam_keep,
            modes: modes_keep,
        };
        let channels = add_channels(writer, &path, context, &keeps)?;

        let flush_interval_ns = seconds_to_ns(self.options.flush_interval_s).max(1);
        let grid = BeamGrid::new(context.basis, self.options.beam_points);
        let beam = BeamJson::new(&grid.x_m, label_x(&grid), DEFLECTION_RGB, &MODE_RGB);
        self.run = Some(McapSession {
            channels,
            response_rate_hz: context.response_rate_hz,
            tracking_rate_hz: context.tracking_rate_hz,
            response_keep,
            temperature_keep,
            beam_keep,
            modes_keep,
            grid,
            fuel_regions: context.fuel_regions.to_vec(),
            temperature_x_m: context.temperature_x_m.to_vec(),
            temperature_x_json: json::stations(context.temperature_x_m),
            flight: context.flight.filter(|f| f.is_aerothermal()).cloned(),
            beam,
            line: Vec::new(),
            id: String::new(),
            value: String::new(),
            label: String::new(),
            buffer: Vec::with_capacity(16 * 1024),
            next_flush_ns: flush_interval_ns,
            flush_interval_ns,
            last_log_ns: 0,
        });

        // The undeformed axis, once, so the 3D panel has a reference line.
        let axis = axis_scene(self.run_mut("start")?.grid.length_m);
        self.write(Topic::Beam, 0, &axis)?;
        // Attachment and metadata close the first chunk (which holds schemas, channels, axis).
        let writer = self.writer.as_mut().ok_or(RecorderError::NotRecording {
            destination: path.display().to_string(),
            call: "start",
        })?;
        write_run_header(writer, &path, context)?;

        // Schemas, channels, attachment and metadata are on disk before the first sample.
        self.flush()?;
        // The samples' messages go to the writer on its own thread.
        self.thread = WriterThread::spawn(&mut self.writer);
        Ok(())
    }

    fn run_mut(&mut self, call: &'static str) -> Result<&mut McapSession, RecorderError> {
        let Self { run, path, .. } = self;
        run.as_mut().ok_or_else(|| RecorderError::NotRecording {
            destination: path.display().to_string(),
            call,
        })
    }

    /// Closes the current chunk and flushes the file (everything recorded so far is on disk
    /// when this returns).
    pub fn flush(&mut self) -> Result<(), RecorderError> {
        if let Some(thread) = self.thread.as_mut() {
            return match thread.flush() {
                Ok(()) => Ok(()),
                Err(Stopped) => Err(self.writer_stopped()),
            };
        }
        match self.writer.as_mut() {
            Some(writer) => writer.flush().map_err(|e| RecorderError::Mcap {
                path: self.path.clone(),
                source: e,
            }),
            None => Ok(()),
        }
    }

    /// The writer thread stopped: joins it, takes the writer back, and returns its error.
    fn writer_stopped(&mut self) -> RecorderError {
        let Some(thread) = self.thread.take() else {
            return self.not_recording("write (writer thread gone)");
        };
        let (writer, result) = thread.join();
        self.writer = writer;
        RecorderError::Mcap {
            path: self.path.clone(),
            source: result
                .err()
                .unwrap_or_else(|| McapError::Io(std::io::Error::other("writer thread stopped"))),
        }
    }

    /// A message encoded with serde_json (the rare ones: the axis, events).
    fn write<T: Serialize>(
        &mut self,
        which: Topic,
        log_ns: u64,
        message: &T,
    ) -> Result<(), RecorderError> {
        self.write_with(which, log_ns, |out, _| serde_json::to_writer(out, message))
    }

    /// A message that `encode` writes into the (cleared, reused) buffer; `encode` may use the
    /// run's scratch space.
    fn write_with(
        &mut self,
        which: Topic,
        log_ns: u64,
        encode: impl FnOnce(&mut Vec<u8>, &mut McapSession) -> Result<(), serde_json::Error>,
    ) -> Result<(), RecorderError> {
        let path = &self.path;
        let not_recording = || RecorderError::NotRecording {
            destination: path.display().to_string(),
            call: "write",
        };
        let Some(run) = self.run.as_mut() else {
            return Err(not_recording());
        };
        if let Some(thread) = self.thread.as_mut() {
            // Encoded straight into the batch going to the writer thread.
            let start = thread.buffer().len();
            if let Err(source) = encode(thread.buffer(), run) {
                thread.buffer().truncate(start);
                return Err(RecorderError::Json {
                    path: path.clone(),
                    topic: which.channel(&mut run.channels).topic,
                    source,
                });
            }
            let header = next_header(which.channel(&mut run.channels), log_ns);
            let sent = thread.push(header, start).and_then(|()| {
                if flush_due(run, log_ns) {
                    thread.flush()
                } else {
                    Ok(())
                }
            });
            return match sent {
                Ok(()) => Ok(()),
                Err(Stopped) => Err(self.writer_stopped()),
            };
        }
        let Some(writer) = self.writer.as_mut() else {
            return Err(not_recording());
        };
        let mut buffer = std::mem::take(&mut run.buffer);
        buffer.clear();
        let encoded = encode(&mut buffer, run);
        let written = match encoded {
            Ok(()) => write_message(path, writer, run, which, log_ns, &buffer),
            Err(source) => Err(RecorderError::Json {
                path: path.clone(),
                topic: which.channel(&mut run.channels).topic,
                source,
            }),
        };
        run.buffer = buffer;
        written
    }

    fn record_response(&mut self, sample: &ResponseSample<'_>) -> Result<(), RecorderError> {
        let run = self.run_mut("response")?;
        let log_ns = index_to_ns(sample.index, run.response_rate_hz);
        let (keep_response, keep_temperature, keep_beam) = (
            run.response_keep.keeps(sample.index),
            run.temperature_keep.keeps(sample.index),
            run.beam_keep.keeps(sample.index),
        );
        if keep_response {
            let stats = TemperatureStats::of(sample.temperature_k).unwrap_or(TemperatureStats {
                min_k: 0.0,
                mean_k: 0.0,
                max_k: 0.0,
            });
            self.write_with(Topic::FlightState, log_ns, |out, run| {
                json::flight_state(out, sample, &stats, &run.fuel_regions);
                Ok(())
            })?;
            let response = ResponseMsg {
                t_s: sample.t_s,
                index: sample.index,
                log_growth: sample.log_growth,
                growth_rate_1_s: sample.growth_rate_1_s,
                worst_case_log_growth: sample.worst_case_log_growth,
                q: sample.q,
                q_dot: sample.q_dot,
            };
            self.write_with(Topic::Response, log_ns, |out, _| {
                json::response(out, &response);
                Ok(())
            })?;
        }
        if keep_temperature && !sample.temperature_k.is_empty() {
            self.write_with(Topic::Temperature, log_ns, |out, run| {
                let message = TemperatureMsg {
                    t_s: sample.t_s,
                    index: sample.index,
                    x_m: &run.temperature_x_m,
                    temperature_k: sample.temperature_k,
                };
                json::temperature(out, &message, &run.temperature_x_json);
                Ok(())
            })?;
        }
        if keep_temperature && run_has_walls(self.run.as_ref()) {
            let heating = self.run_mut("response")?.heating(sample)?;
            let message = WallsMsg {
                t_s: sample.t_s,
                index: sample.index,
                stations: &heating,
            };
            self.write_with(Topic::Walls, log_ns, |out, _| {
                serde_json::to_writer(out, &message)
            })?;
        }
        if keep_beam {
            self.write_with(Topic::Beam, log_ns, |out, run| {
                run.grid.deflection(sample.q, &mut run.line);
                run.value.clear();
                let _ = write!(run.value, "{}", sample.log_growth);
                run.label.clear();
                let _ = write!(
                    run.label,
                    "deflection (normalised), g = {:.3}",
                    sample.log_growth
                );
                BeamJson::begin_update(out);
                let entity = LineEntity {
                    log_ns,
                    id: "deflection",
                    metadata_key: "log_growth",
                    metadata_value: &run.value,
                    thickness_px: 3.0,
                    color: run.beam.deflection_color(),
                    label_z: 0.0,
                    text: &run.label,
                };
                run.beam
                    .entity(out, &entity, run.grid.drawn_z(&run.line, 0));
                BeamJson::end_update(out);
                Ok(())
            })?;
        }
        Ok(())
    }

    fn record_modes(&mut self, sample: &ModesSample<'_>) -> Result<(), RecorderError> {
        let shapes = self.options.shapes;
        let run = self.run_mut("modes")?;
        if !run.modes_keep.keeps(sample.index) {
            return Ok(());
        }
        let log_ns = index_to_ns(sample.index, run.tracking_rate_hz);
        let message = ModesMsg {
            t_s: sample.t_s,
            index: sample.index,
            mach: sample.flight.mach,
            speed_m_s: sample.flight.speed_m_s,
            modes: sample.modes,
            k_diagonal: sample.k_diagonal,
            m_diagonal: sample.m_diagonal,
        };
        self.write_with(Topic::Modes, log_ns, |out, _| {
            json::modes(out, &message);
            Ok(())
        })?;
        if shapes == 0 || sample.modes.is_empty() {
            return Ok(());
        }
        self.write_with(Topic::Beam, log_ns, |out, run| {
            BeamJson::begin_update(out);
            for (slot, mode) in sample.modes.iter().take(shapes).enumerate() {
                run.grid.mode_shape(mode.shape.as_slice(), &mut run.line);
                let z_label = run
                    .grid
                    .drawn_z(&run.line, slot + 1)
                    .last()
                    .map_or(0.0, f64::from);
                run.id.clear();
                let _ = write!(run.id, "mode_{}", slot + 1);
                run.value.clear();
                let _ = write!(run.value, "{}", mode.mode);
                run.label.clear();
                write_mode_label(&mut run.label, mode);
                let entity = LineEntity {
                    log_ns,
                    id: &run.id,
                    metadata_key: "mode",
                    metadata_value: &run.value,
                    thickness_px: 2.0,
                    color: run.beam.mode_color(mode.mode),
                    label_z: z_label,
                    text: &run.label,
                };
                if slot > 0 {
                    out.push(b',');
                }
                run.beam
                    .entity(out, &entity, run.grid.drawn_z(&run.line, slot + 1));
            }
            BeamJson::end_update(out);
            Ok(())
        })
    }

    fn record_event(&mut self, event: &RunEvent) -> Result<(), RecorderError> {
        self.run_mut("event")?;
        let log_ns = seconds_to_ns(event.t_s);
        let message = LogMsg {
            timestamp: Time::from_ns(log_ns),
            level: if event_is_warning(event.kind) {
                LOG_WARNING
            } else {
                LOG_INFO
            },
            message: &event.message,
            name: event_kind_name(event.kind),
            file: "",
            line: 0,
        };
        self.write(Topic::Events, log_ns, &message)
    }

    fn end(
        &mut self,
        summary: &serde_json::Map<String, serde_json::Value>,
    ) -> Result<(), RecorderError> {
        if self.failed {
            // Reported already; the writer's drop closes what it can of the partial file.
            if let Some(thread) = self.thread.take() {
                drop(thread.join());
            }
            self.writer = None;
            self.run = None;
            return Ok(());
        }
        if let Some(thread) = self.thread.take() {
            let (writer, result) = thread.join();
            self.writer = writer;
            result.map_err(|e| self.mcap_error(e))?;
        }
        let Some(mut writer) = self.writer.take() else {
            return Ok(()); // finished already
        };
        let last_log_ns = self.run.as_ref().map_or(0, |run| run.last_log_ns);
        let summary_json =
            serde_json::to_vec_pretty(summary).map_err(|source| RecorderError::Json {
                path: self.path.clone(),
                topic: ATTACHMENT_SUMMARY,
                source,
            })?;
        writer
            .attach(&Attachment {
                log_time: last_log_ns,
                create_time: last_log_ns,
                name: ATTACHMENT_SUMMARY.to_owned(),
                media_type: "application/json".to_owned(),
                data: Cow::Owned(summary_json),
            })
            .map_err(|e| self.mcap_error(e))?;
        writer
            .write_metadata(&Metadata {
                name: METADATA_SUMMARY.to_owned(),
                metadata: flatten_summary(summary),
            })
            .map_err(|e| self.mcap_error(e))?;
        writer.finish().map_err(|e| self.mcap_error(e))?;
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| RecorderError::Io {
                path: self.path.clone(),
                source: e.into_error(),
            })?;
        self.run = None;
        self.committed = Some(file.commit()?);
        Ok(())
    }
}

/// Top-level summary values as strings (strings as they are, the rest as JSON).
fn flatten_summary(
    summary: &serde_json::Map<String, serde_json::Value>,
) -> BTreeMap<String, String> {
    summary
        .iter()
        .map(|(k, v)| {
            let text = match v {
                serde_json::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            (k.clone(), text)
        })
        .collect()
}

fn run_has_walls(run: Option<&McapSession>) -> bool {
    run.is_some_and(|run| run.channels.has_walls())
}

impl McapSession {
    /// The walls' heating at `sample` (the aerothermal model).
    fn heating(
        &self,
        sample: &ResponseSample<'_>,
    ) -> Result<Vec<trajectory::StationHeating>, RecorderError> {
        match &self.flight {
            Some(flight) => {
                flight
                    .heating(sample.flight)
                    .map_err(|source| RecorderError::Heating {
                        t_s: sample.t_s,
                        source,
                    })
            }
            None => Ok(Vec::new()),
        }
    }
}

/// The header of the channel's next message (log time = publish time).
fn next_header(channel: &mut Channel, log_ns: u64) -> MessageHeader {
    let header = MessageHeader {
        channel_id: channel.id,
        sequence: channel.sequence,
        log_time: log_ns,
        publish_time: log_ns,
    };
    channel.sequence = channel.sequence.wrapping_add(1);
    header
}

/// After a message at `log_ns`: whether the chunk is to be closed and the file flushed now
/// (the flush interval has passed), advancing the flush clock if so.
fn flush_due(run: &mut McapSession, log_ns: u64) -> bool {
    run.last_log_ns = run.last_log_ns.max(log_ns);
    if log_ns >= run.next_flush_ns {
        run.next_flush_ns = (log_ns / run.flush_interval_ns + 1) * run.flush_interval_ns;
        true
    } else {
        false
    }
}

/// One message to its channel, on this thread; closes the chunk and flushes when the flush
/// interval has passed.
fn write_message(
    path: &Path,
    writer: &mut McapWriter,
    run: &mut McapSession,
    which: Topic,
    log_ns: u64,
    data: &[u8],
) -> Result<(), RecorderError> {
    let header = next_header(which.channel(&mut run.channels), log_ns);
    writer
        .write_to_known_channel(&header, data)
        .map_err(|source| RecorderError::Mcap {
            path: path.to_owned(),
            source,
        })?;
    if flush_due(run, log_ns) {
        writer.flush().map_err(|source| RecorderError::Mcap {
            path: path.to_owned(),
            source,
        })?;
    }
    Ok(())
}

/// x of the labels beside the drawn lines: just past the nose.
fn label_x(grid: &BeamGrid) -> f64 {
    grid.length_m * 1.02
}

impl Drop for McapRecorder {
    /// Without `finish`: the writer comes back from its thread with everything sent, and the
    /// mcap writer's own `Drop` writes the summary section (errors cannot be reported here).
    fn drop(&mut self) {
        if let Some(thread) = self.thread.take() {
            self.writer = thread.join().0;
        }
    }
}

impl FlightObserver for McapRecorder {
    fn start(&mut self, context: &RunContext<'_>) -> Result<(), ObserverError> {
        let result = self.begin(context);
        Ok(self.watch(result)?)
    }

    fn response(&mut self, sample: &ResponseSample<'_>) -> Result<(), ObserverError> {
        let result = self.record_response(sample);
        Ok(self.watch(result)?)
    }

    fn modes(&mut self, sample: &ModesSample<'_>) -> Result<(), ObserverError> {
        let result = self.record_modes(sample);
        Ok(self.watch(result)?)
    }

    fn event(&mut self, event: &RunEvent) -> Result<(), ObserverError> {
        let result = self.record_event(event);
        Ok(self.watch(result)?)
    }

    fn finish(&mut self, summary: &RunSummary) -> Result<(), ObserverError> {
        let result = crate::json::recorded_summary(summary)
            .map_err(|source| RecorderError::Json {
                path: self.path.clone(),
                topic: ATTACHMENT_SUMMARY,
                source,
            })
            .and_then(|summary| self.end(&summary));
        Ok(self.watch(result)?)
    }
}
