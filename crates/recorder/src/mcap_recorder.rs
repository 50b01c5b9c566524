//! [`McapRecorder`]: the flight as an MCAP file with JSON messages and JSON Schemas.

use crate::RecorderError;
use crate::beam::BeamGrid;
use crate::messages::{
    AXIS_RGB, Color, DEFLECTION_RGB, FlightStateMsg, KeyValuePair, LOG_INFO, LOG_WARNING,
    LineStrip, LogMsg, ModesMsg, NamedValues, Point3, Pose, ResponseMsg, SceneEntity, SceneUpdate,
    TemperatureMsg, TemperatureStats, TextPrimitive, Time, event_is_warning, event_kind_name,
    mode_rgb,
};
use crate::options::{Decimator, RecorderOptions, index_to_ns, seconds_to_ns};
use crate::schemas;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions, Writer};
use serde::Serialize;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use structure::observer::{
    FlightEvent, FlightObserver, ModesSample, ObserverError, ResponseSample, RunContext,
};

/// Topic of the flight state (t, v, v̇, Mach, altitude, fuel per region, T min/mean/max).
pub const TOPIC_FLIGHT_STATE: &str = "/flight/state";
/// Topic of the temperature field T(x).
pub const TOPIC_TEMPERATURE: &str = "/flight/temperature";
/// Topic of the response (q, q̇, g, dg/dt).
pub const TOPIC_RESPONSE: &str = "/response";
/// Topic of the tracked modes and the diagonals of K and M.
pub const TOPIC_MODES: &str = "/modes";
/// Topic of the drawn beam (`foxglove.SceneUpdate`).
pub const TOPIC_BEAM: &str = "/beam";
/// Topic of the events (`foxglove.Log`).
pub const TOPIC_EVENTS: &str = "/events";

/// Attachment holding the scenario file.
pub const ATTACHMENT_SCENARIO: &str = "scenario.toml";
/// Attachment holding the run summary, written on finish.
pub const ATTACHMENT_SUMMARY: &str = "summary.json";
/// Metadata record describing the run, written on start.
pub const METADATA_RUN: &str = "hyperbeam.run";
/// Metadata record with the summary's top-level values, written on finish.
pub const METADATA_SUMMARY: &str = "hyperbeam.summary";

const LIBRARY: &str = concat!(
    "hyperbeam-recorder ",
    env!("CARGO_PKG_VERSION"),
    " (mcap-rs)"
);
const ZSTD_LEVEL: u32 = 3;

#[derive(Clone, Copy)]
struct Channel {
    id: u16,
    topic: &'static str,
    sequence: u32,
}

struct Channels {
    flight_state: Channel,
    temperature: Channel,
    response: Channel,
    modes: Channel,
    beam: Channel,
    events: Channel,
}

/// What `start` learnt about the run.
struct Run {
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
    /// Reused: one line on the grid.
    line: Vec<f64>,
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
/// summary section with message and chunk indexes. Every [`RecorderOptions::flush_interval_s`]
/// of simulation time the current chunk is closed and the file flushed, so a killed run leaves a
/// readable file up to that point. Log time = publish time = simulation time (integer ns, from
/// the sample index); no wall-clock value enters the file, so two recordings of the same samples
/// are byte-identical.
pub struct McapRecorder {
    path: PathBuf,
    options: RecorderOptions,
    writer: Option<Writer<BufWriter<File>>>,
    run: Option<Run>,
}

impl McapRecorder {
    /// Creates (truncates) the file and writes the MCAP header.
    pub fn create(path: &Path, options: RecorderOptions) -> Result<Self, RecorderError> {
        options.validate()?;
        let file = File::create(path).map_err(|source| RecorderError::Io {
            path: path.to_owned(),
            source,
        })?;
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
            run: None,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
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
                    reason: "must be positive and finite",
                });
            }
        }
        let path = self.path.clone();
        let mcap_err = |source| RecorderError::Mcap {
            path: path.clone(),
            source,
        };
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

        let mut add = |topic: &'static str,
                       schema: serde_json::Value,
                       rate_hz: f64|
         -> Result<Channel, RecorderError> {
            let name = schema
                .get("title")
                .and_then(serde_json::Value::as_str)
                .unwrap_or(topic)
                .to_owned();
            let data = serde_json::to_vec(&schema).map_err(|source| RecorderError::Json {
                path: path.clone(),
                topic,
                source,
            })?;
            let schema_id = writer
                .add_schema(&name, "jsonschema", &data)
                .map_err(mcap_err)?;
            let mut metadata = BTreeMap::new();
            if rate_hz > 0.0 {
                metadata.insert("rate_hz".to_owned(), format!("{rate_hz}"));
            }
            let id = writer
                .add_channel(schema_id, topic, "json", &metadata)
                .map_err(mcap_err)?;
            Ok(Channel {
                id,
                topic,
                sequence: 0,
            })
        };
        let rate = |source: f64, keep: Decimator| source / keep.stride() as f64;
        let channels = Channels {
            flight_state: add(
                TOPIC_FLIGHT_STATE,
                schemas::flight_state(context.fuel_regions),
                rate(context.response_rate_hz, response_keep),
            )?,
            temperature: add(
                TOPIC_TEMPERATURE,
                schemas::temperature_field(),
                rate(context.response_rate_hz, temperature_keep),
            )?,
            response: add(
                TOPIC_RESPONSE,
                schemas::response(),
                rate(context.response_rate_hz, response_keep),
            )?,
            modes: add(
                TOPIC_MODES,
                schemas::modes(),
                rate(context.tracking_rate_hz, modes_keep),
            )?,
            beam: add(
                TOPIC_BEAM,
                schemas::scene_update(),
                rate(context.response_rate_hz, beam_keep),
            )?,
            events: add(TOPIC_EVENTS, schemas::log(), 0.0)?,
        };

        let flush_interval_ns = seconds_to_ns(self.options.flush_interval_s).max(1);
        self.run = Some(Run {
            channels,
            response_rate_hz: context.response_rate_hz,
            tracking_rate_hz: context.tracking_rate_hz,
            response_keep,
            temperature_keep,
            beam_keep,
            modes_keep,
            grid: BeamGrid::new(context.basis, self.options.beam_points),
            fuel_regions: context.fuel_regions.to_vec(),
            temperature_x_m: context.temperature_x_m.to_vec(),
            line: Vec::new(),
            buffer: Vec::with_capacity(4096),
            next_flush_ns: flush_interval_ns,
            flush_interval_ns,
            last_log_ns: 0,
        });

        // The undeformed axis, once, so the 3D panel has a reference line.
        let axis = {
            let run = self.run_mut("start")?;
            let length = run.grid.length_m as f32;
            SceneUpdate::new(vec![SceneEntity::new(
                0,
                "axis".to_owned(),
                vec![LineStrip::new(
                    vec![
                        Point3 {
                            x: 0.0,
                            y: 0.0,
                            z: 0.0,
                        },
                        Point3 {
                            x: length,
                            y: 0.0,
                            z: 0.0,
                        },
                    ],
                    Color::rgb(AXIS_RGB),
                    1.0,
                )],
                vec![],
                vec![],
            )])
        };
        self.write(Which::Beam, 0, &axis)?;
        // Attachment and metadata close the first chunk (which holds schemas, channels, axis).
        let writer = self.writer.as_mut().ok_or(RecorderError::NotRecording {
            destination: path.display().to_string(),
            call: "start",
        })?;
        writer
            .attach(&Attachment {
                log_time: 0,
                create_time: 0,
                name: ATTACHMENT_SCENARIO.to_owned(),
                media_type: "application/toml".to_owned(),
                data: Cow::Borrowed(context.scenario_toml.as_bytes()),
            })
            .map_err(mcap_err)?;
        let run_metadata: BTreeMap<String, String> = [
            ("scenario_name", context.scenario_name.to_owned()),
            ("vehicle", context.vehicle.name.clone()),
            ("basis_kind", format!("{:?}", context.basis.kind())),
            ("basis_functions", context.basis.len().to_string()),
            ("length_m", context.basis.length_m().to_string()),
            ("fuel_regions", context.fuel_regions.join(",")),
            ("t_end_s", context.t_end_s.to_string()),
            (
                "loop_response_rate_hz",
                context.response_rate_hz.to_string(),
            ),
            (
                "loop_tracking_rate_hz",
                context.tracking_rate_hz.to_string(),
            ),
            (
                "time_base",
                "log_time = publish_time = simulation time (ns)".to_owned(),
            ),
            ("recorder", LIBRARY.to_owned()),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v))
        .collect();
        writer
            .write_metadata(&Metadata {
                name: METADATA_RUN.to_owned(),
                metadata: run_metadata,
            })
            .map_err(mcap_err)?;

        // Schemas, channels, attachment and metadata are on disk before the first sample.
        self.flush()
    }

    fn run_mut(&mut self, call: &'static str) -> Result<&mut Run, RecorderError> {
        let Self { run, path, .. } = self;
        run.as_mut().ok_or_else(|| RecorderError::NotRecording {
            destination: path.display().to_string(),
            call,
        })
    }

    /// Closes the current chunk and flushes the file.
    pub fn flush(&mut self) -> Result<(), RecorderError> {
        match self.writer.as_mut() {
            Some(writer) => writer.flush().map_err(|e| RecorderError::Mcap {
                path: self.path.clone(),
                source: e,
            }),
            None => Ok(()),
        }
    }

    fn write<T: Serialize>(
        &mut self,
        which: Which,
        log_ns: u64,
        message: &T,
    ) -> Result<(), RecorderError> {
        let path = &self.path;
        let (Some(writer), Some(run)) = (self.writer.as_mut(), self.run.as_mut()) else {
            return Err(RecorderError::NotRecording {
                destination: path.display().to_string(),
                call: "write",
            });
        };
        let channel = which.channel(&mut run.channels);
        run.buffer.clear();
        serde_json::to_writer(&mut run.buffer, message).map_err(|source| RecorderError::Json {
            path: path.clone(),
            topic: channel.topic,
            source,
        })?;
        let header = MessageHeader {
            channel_id: channel.id,
            sequence: channel.sequence,
            log_time: log_ns,
            publish_time: log_ns,
        };
        channel.sequence = channel.sequence.wrapping_add(1);
        writer
            .write_to_known_channel(&header, &run.buffer)
            .map_err(|source| RecorderError::Mcap {
                path: path.clone(),
                source,
            })?;
        run.last_log_ns = run.last_log_ns.max(log_ns);
        if log_ns >= run.next_flush_ns {
            run.next_flush_ns = (log_ns / run.flush_interval_ns + 1) * run.flush_interval_ns;
            writer.flush().map_err(|source| RecorderError::Mcap {
                path: path.clone(),
                source,
            })?;
        }
        Ok(())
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
            let flight = sample.flight;
            let stats = TemperatureStats::of(sample.temperature_k).unwrap_or(TemperatureStats {
                min_k: 0.0,
                mean_k: 0.0,
                max_k: 0.0,
            });
            let fuel_regions = std::mem::take(&mut run.fuel_regions);
            let state = FlightStateMsg {
                t_s: sample.t_s,
                index: sample.index,
                speed_m_s: flight.speed_m_s,
                accel_m_s2: flight.accel_m_s2,
                mach: flight.mach,
                altitude_m: flight.altitude_m,
                distance_m: flight.distance_m,
                speed_of_sound_m_s: flight.speed_of_sound_m_s,
                fuel_kg_m: NamedValues {
                    names: &fuel_regions,
                    values: &flight.fuel_kg_m,
                },
                temperature_min_k: stats.min_k,
                temperature_mean_k: stats.mean_k,
                temperature_max_k: stats.max_k,
                thermal_weights: &flight.thermal_weights,
            };
            let written = self.write(Which::FlightState, log_ns, &state);
            self.run_mut("response")?.fuel_regions = fuel_regions;
            written?;
            let response = ResponseMsg {
                t_s: sample.t_s,
                index: sample.index,
                log_growth: sample.log_growth,
                growth_rate_1_s: sample.growth_rate_1_s,
                q: sample.q,
                q_dot: sample.q_dot,
            };
            self.write(Which::Response, log_ns, &response)?;
        }
        if keep_temperature && !sample.temperature_k.is_empty() {
            let x_m = std::mem::take(&mut self.run_mut("response")?.temperature_x_m);
            let message = TemperatureMsg {
                t_s: sample.t_s,
                index: sample.index,
                x_m: &x_m,
                temperature_k: sample.temperature_k,
            };
            let written = self.write(Which::Temperature, log_ns, &message);
            self.run_mut("response")?.temperature_x_m = x_m;
            written?;
        }
        if keep_beam {
            let run = self.run_mut("response")?;
            let mut line = std::mem::take(&mut run.line);
            run.grid.deflection(sample.q, &mut line);
            let points: Vec<Point3> = run
                .grid
                .drawn_points(&line, 0)
                .map(|[x, y, z]| Point3 { x, y, z })
                .collect();
            run.line = line;
            let length = run.grid.length_m;
            let update = SceneUpdate::new(vec![SceneEntity::new(
                log_ns,
                "deflection".to_owned(),
                vec![LineStrip::new(points, Color::rgb(DEFLECTION_RGB), 3.0)],
                vec![label(
                    length * 1.02,
                    0.0,
                    format!("deflection (normalised), g = {:.3}", sample.log_growth),
                    DEFLECTION_RGB,
                )],
                vec![KeyValuePair {
                    key: "log_growth",
                    value: format!("{}", sample.log_growth),
                }],
            )]);
            self.write(Which::Beam, log_ns, &update)?;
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
        self.write(Which::Modes, log_ns, &message)?;
        if shapes == 0 || sample.modes.is_empty() {
            return Ok(());
        }
        let run = self.run_mut("modes")?;
        let mut line = std::mem::take(&mut run.line);
        let length = run.grid.length_m;
        let mut entities = Vec::with_capacity(shapes);
        for (slot, mode) in sample.modes.iter().take(shapes).enumerate() {
            run.grid.mode_shape(mode.shape.as_slice(), &mut line);
            let points: Vec<Point3> = run
                .grid
                .drawn_points(&line, slot + 1)
                .map(|[x, y, z]| Point3 { x, y, z })
                .collect();
            let rgb = mode_rgb(mode.mode);
            let z_label = f64::from(points.last().map_or(0.0, |p| p.z));
            entities.push(SceneEntity::new(
                log_ns,
                format!("mode_{}", slot + 1),
                vec![LineStrip::new(points, Color::rgb(rgb), 2.0)],
                vec![label(length * 1.02, z_label, mode_label(mode), rgb)],
                vec![KeyValuePair {
                    key: "mode",
                    value: mode.mode.to_string(),
                }],
            ));
        }
        run.line = line;
        self.write(Which::Beam, log_ns, &SceneUpdate::new(entities))
    }

    fn record_event(&mut self, event: &FlightEvent) -> Result<(), RecorderError> {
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
        self.write(Which::Events, log_ns, &message)
    }

    fn end(&mut self, summary: &serde_json::Value) -> Result<(), RecorderError> {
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
        let mut file = writer.into_inner();
        file.flush().map_err(|source| RecorderError::Io {
            path: self.path.clone(),
            source,
        })?;
        self.run = None;
        Ok(())
    }
}

/// Top-level summary values as strings (strings as they are, the rest as JSON).
fn flatten_summary(summary: &serde_json::Value) -> BTreeMap<String, String> {
    match summary {
        serde_json::Value::Object(map) => map
            .iter()
            .map(|(k, v)| {
                let text = match v {
                    serde_json::Value::String(s) => s.clone(),
                    other => other.to_string(),
                };
                (k.clone(), text)
            })
            .collect(),
        serde_json::Value::Null => BTreeMap::new(),
        other => BTreeMap::from([("summary".to_owned(), other.to_string())]),
    }
}

fn label(x: f64, z: f64, text: String, rgb: [u8; 3]) -> TextPrimitive {
    TextPrimitive {
        pose: Pose::at(x, 0.0, z),
        billboard: true,
        font_size: 12.0,
        scale_invariant: true,
        color: Color::rgb(rgb),
        text,
    }
}

pub(crate) fn mode_label(mode: &structure::observer::TrackedMode) -> String {
    format!(
        "mode {}: {:.2} Hz, σ = {:.3} 1/s",
        mode.mode, mode.frequency_hz, mode.growth_rate_1_s
    )
}

#[derive(Clone, Copy)]
enum Which {
    FlightState,
    Temperature,
    Response,
    Modes,
    Beam,
    Events,
}

impl Which {
    fn channel(self, channels: &mut Channels) -> &mut Channel {
        match self {
            Which::FlightState => &mut channels.flight_state,
            Which::Temperature => &mut channels.temperature,
            Which::Response => &mut channels.response,
            Which::Modes => &mut channels.modes,
            Which::Beam => &mut channels.beam,
            Which::Events => &mut channels.events,
        }
    }
}

impl FlightObserver for McapRecorder {
    fn start(&mut self, context: &RunContext<'_>) -> Result<(), ObserverError> {
        Ok(self.begin(context)?)
    }

    fn response(&mut self, sample: &ResponseSample<'_>) -> Result<(), ObserverError> {
        Ok(self.record_response(sample)?)
    }

    fn modes(&mut self, sample: &ModesSample<'_>) -> Result<(), ObserverError> {
        Ok(self.record_modes(sample)?)
    }

    fn event(&mut self, event: &FlightEvent) -> Result<(), ObserverError> {
        Ok(self.record_event(event)?)
    }

    fn finish(&mut self, summary: &serde_json::Value) -> Result<(), ObserverError> {
        Ok(self.end(summary)?)
    }
}
