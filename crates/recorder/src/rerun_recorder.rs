//! [`RerunRecorder`]: the flight as a Rerun recording (`.rrd` file and/or a live viewer).

use crate::RecorderError;
use crate::RecordingOptions;
use crate::beam::BeamGrid;
use crate::flight_state::flight_scalars;
use crate::messages::{
    AXIS_RGB, DEFLECTION_RGB, TemperatureStats, event_is_warning, event_kind_name, mode_rgb,
    write_mode_label,
};
use crate::options::{Decimator, index_to_ns, seconds_to_ns};
use crate::output_file::{OutputFile, partial_path};
use crate::rerun_batches::{BarBatch, SeriesBatch, StripBatch, padded, stream_error};
use crate::rerun_blueprint::blueprint;
use crate::rerun_entities::{
    APPLICATION_ID, ENTITY_AXIS, ENTITY_DEFLECTION, ENTITY_EVENTS, ENTITY_GROWTH_RATE,
    ENTITY_LOG_GROWTH, ENTITY_Q, ENTITY_Q_DOT, ENTITY_SCENARIO, ENTITY_SUMMARY,
    ENTITY_TEMPERATURE_PROFILE, ENTITY_WALL_PROFILES, ENTITY_WORST_CASE_LOG_GROWTH, MODE_SCALARS,
    TIMELINE, fuel_entity, mode_entity, shape_entity, wall_entity,
};
use crate::rrd_file::{RrdFileSink, RrdFileStatus};
use crate::viewer_sink::{ViewerSink, ViewerStatus};
use rerun::blueprint::BlueprintActivation;
use rerun::sink::LogSink;
use rerun::{RecordingStream, RecordingStreamBuilder, TimeCell};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;
use structure::observer::{
    FlightObserver, ModesSample, ObserverError, ResponseSample, RunContext, RunEvent,
};
use structure::simulation::RunSummary;

/// How long `finish` waits for a live viewer to take the data.
const VIEWER_FLUSH_TIMEOUT: Duration = Duration::from_secs(60);

/// One recording between `start` and `finish`: its clocks and the column batches.
struct RerunSession {
    response_rate_hz: f64,
    tracking_rate_hz: f64,
    response_keep: Decimator,
    temperature_keep: Decimator,
    beam_keep: Decimator,
    modes_keep: Decimator,
    grid: BeamGrid,
    temperature: BarBatch,
    /// With the aerothermal model: the heated faces over x (windward, leeward) and in time.
    walls: Option<WallBatches>,
    flight: SeriesBatch,
    fuel_count: usize,
    basis_len: usize,
    response: SeriesBatch,
    basis: SeriesBatch,
    modes: BTreeMap<usize, SeriesBatch>,
    deflection: StripBatch,
    shapes: Vec<StripBatch>,
    line: Vec<f64>,
}

/// The aerothermal walls' batches: both sides' profiles over x and every face's series.
struct WallBatches {
    profiles: [BarBatch; 2],
    series: SeriesBatch,
}

impl WallBatches {
    fn new(flight: &trajectory::Flight, batch: usize) -> Option<Self> {
        if !flight.is_aerothermal() {
            return None;
        }
        let stations = flight.surface_stations_x_m();
        let columns = stations
            .iter()
            .flat_map(|&x| trajectory::SIDES.map(|side| (wall_entity(x, side), 1)))
            .collect();
        Some(Self {
            profiles: ENTITY_WALL_PROFILES.map(|entity| BarBatch::new(entity, stations.clone())),
            series: SeriesBatch::new(columns, batch),
        })
    }

    fn push(&mut self, ns: i64, walls: &[trajectory::StationWall]) {
        let [windward, leeward] = &mut self.profiles;
        let surface = |side: fn(&trajectory::StationWall) -> f64| -> Vec<f64> {
            walls.iter().map(side).collect()
        };
        windward.push(ns, &surface(|w| w.windward.surface_temperature_k));
        leeward.push(ns, &surface(|w| w.leeward.surface_temperature_k));
        self.series.push(
            ns,
            walls.iter().flat_map(|w| {
                [
                    w.windward.surface_temperature_k,
                    w.leeward.surface_temperature_k,
                ]
            }),
        );
    }

    fn rows(&self) -> usize {
        self.series.rows()
    }

    fn send(&mut self, rec: &RecordingStream, destination: &str) -> Result<(), RecorderError> {
        for profile in &mut self.profiles {
            profile.send(rec, destination)?;
        }
        self.series.send(rec, destination)
    }
}

/// Streams a flight to Rerun as it runs: to an `.rrd` file, to a live viewer, or both.
///
/// Everything is on the [`TIMELINE`] (`flight_time`, simulation time); the wall-clock
/// `log_time` timeline is disabled and the stream is built with `.enabled(true)`, so the
/// `RERUN=off` environment variable cannot silently turn it off. Scalars, line strips and the
/// T(x) bar charts are buffered up to [`RecordingOptions::batch_rows`] rows per entity and sent
/// with `send_columns` (the bar charts together with the flight state); memory stays bounded. A blueprint (frequencies, growth rates, g(t), beam, flight
/// state, event log, scenario) is sent on `start`. On `finish` the buffers are sent, the stream is
/// flushed (blocking) and dropped, so the `.rrd` has its footer.
pub struct RerunRecorder {
    destination: String,
    live_viewer: bool,
    options: RecordingOptions,
    stream: Option<RecordingStream>,
    run: Option<RerunSession>,
    /// The `.rrd` file being written (`NAME.partial`) and how its writer is doing.
    file: Option<(PathBuf, Arc<RrdFileStatus>)>,
    /// The live viewer's URL and whether it has been given up.
    viewer: Option<(String, Arc<ViewerStatus>)>,
    /// The viewer's failure has been returned once (it is not repeated).
    viewer_reported: bool,
    /// A write failed: the file is not complete and is never committed.
    failed: bool,
    /// The final name, once the file is complete and renamed there.
    committed: Option<PathBuf>,
}

fn builder() -> RecordingStreamBuilder {
    RecordingStreamBuilder::new(APPLICATION_ID)
        // Ignore RERUN=off: a recording asked for is a recording made.
        .enabled(true)
        // No wall clock in the recording's properties either.
        .recording_started(rerun::components::Timestamp::from(0_i64))
}

impl RerunRecorder {
    /// Records to `PATH.partial`; a complete `finish` renames it to `path` ([`OutputFile`]).
    pub fn save(path: &Path, options: RecordingOptions) -> Result<Self, RecorderError> {
        Self::with_sinks(Some(path), None, options)
    }

    /// Streams to a running viewer over gRPC, e.g. `rerun+http://127.0.0.1:9876/proxy`
    /// (what `rerun` listens on by default).
    pub fn connect(url: &str, options: RecordingOptions) -> Result<Self, RecorderError> {
        Self::with_sinks(None, Some(url), options)
    }

    /// Records to `path` (as [`Self::save`]) and streams to the viewer at `url` at the same
    /// time.
    pub fn save_and_connect(
        path: &Path,
        url: &str,
        options: RecordingOptions,
    ) -> Result<Self, RecorderError> {
        Self::with_sinks(Some(path), Some(url), options)
    }

    fn with_sinks(
        path: Option<&Path>,
        url: Option<&str>,
        options: RecordingOptions,
    ) -> Result<Self, RecorderError> {
        options.validate()?;
        let destination = match (path, url) {
            (Some(path), None) => format!("file {}", partial_path(path).display()),
            (None, Some(url)) => format!("viewer {url}"),
            (Some(path), Some(url)) => {
                format!("file {} and viewer {url}", partial_path(path).display())
            }
            (None, None) => unreachable!("a recorder has a file or a viewer"),
        };
        let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
        let mut file = None;
        let mut viewer = None;
        if let Some(path) = path {
            let output = OutputFile::create(path)?;
            let partial = output.partial_path().to_owned();
            let (sink, status) = RrdFileSink::new(output).map_err(|e| RecorderError::Io {
                path: partial.clone(),
                source: io_error(e),
            })?;
            sinks.push(Box::new(sink));
            file = Some((partial, status));
        }
        if let Some(url) = url {
            let uri: rerun::external::re_uri::ProxyUri = url.parse().map_err(|e| {
                stream_error(&destination, rerun::RecordingStreamError::UriError(e))
            })?;
            let (sink, status) = ViewerSink::new(rerun::sink::GrpcSink::new(uri));
            sinks.push(Box::new(sink));
            viewer = Some((url.to_owned(), status));
        }
        let stream = builder()
            .set_sinks(sinks)
            .map_err(|e| stream_error(&destination, e))?;
        stream.set_log_time_enabled(false);
        stream.set_log_tick_enabled(false);
        Ok(Self {
            destination,
            live_viewer: url.is_some(),
            options,
            stream: Some(stream),
            run: None,
            file,
            viewer,
            viewer_reported: false,
            failed: false,
            committed: None,
        })
    }

    /// The final name of the `.rrd`, once `finish` has completed it and renamed it there;
    /// None before, without a file, or when a write failed (what was written stays under
    /// `NAME.partial`).
    pub fn committed(&self) -> Option<&Path> {
        self.committed.as_deref()
    }

    /// The live viewer could not be reached or dropped the connection (the stream to it is
    /// incomplete; a file beside it is not affected).
    pub fn viewer_lost(&self) -> bool {
        self.viewer
            .as_ref()
            .is_some_and(|(_, status)| status.failure().is_some())
    }

    /// Why the live viewer was given up, the first time it is asked after that.
    fn viewer_error(&mut self) -> Result<(), RecorderError> {
        let Some((url, status)) = &self.viewer else {
            return Ok(());
        };
        match status.failure() {
            Some(reason) if !self.viewer_reported => {
                self.viewer_reported = true;
                Err(RecorderError::Viewer {
                    url: url.clone(),
                    reason,
                })
            }
            _ => Ok(()),
        }
    }

    /// The file's first write error, as soon as its writer thread has met it.
    fn file_error(&self) -> Result<(), RecorderError> {
        match &self.file {
            Some((path, status)) if status.failed() => Err(RecorderError::Io {
                path: path.clone(),
                source: match status.take() {
                    Some(Err(e)) => io_error(e),
                    _ => std::io::Error::other("the .rrd writer stopped after a write error"),
                },
            }),
            _ => Ok(()),
        }
    }

    /// Checks the file before a call and notes a failed write after it: from then on the file
    /// is not committed.
    fn watch(
        &mut self,
        call: impl FnOnce(&mut Self) -> Result<(), RecorderError>,
    ) -> Result<(), RecorderError> {
        if self.failed {
            // Reported already: the file stays partial; nothing more is recorded.
            return Ok(());
        }
        let result = self
            .file_error()
            .and_then(|()| self.viewer_error())
            .and_then(|()| call(self));
        if let Err(e) = &result {
            self.failed |= leaves_file_incomplete(e);
        }
        result
    }

    /// Where the data goes (`file <path>`, `viewer <url>`).
    pub fn destination(&self) -> &str {
        &self.destination
    }

    fn parts(
        &mut self,
        call: &'static str,
    ) -> Result<(&RecordingStream, &mut RerunSession), RecorderError> {
        match (self.stream.as_ref(), self.run.as_mut()) {
            (Some(stream), Some(run)) => Ok((stream, run)),
            _ => Err(RecorderError::NotRecording {
                destination: self.destination.clone(),
                call,
            }),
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
        let destination = self.destination.clone();
        let Some(rec) = self.stream.as_ref() else {
            return Err(RecorderError::NotRecording {
                destination,
                call: "start",
            });
        };
        let err = |e| stream_error(&destination, e);
        let options = &self.options;
        let n = context.basis.len();
        let batch = options.batch_rows;

        rec.send_recording_name(context.scenario_name)
            .map_err(err)?;
        blueprint(
            n,
            options.shapes.min(n),
            context.fuel_regions,
            context.worst_case,
            context
                .flight
                .is_some_and(trajectory::Flight::is_aerothermal),
        )
        .send(
            rec,
            BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )
        .map_err(err)?;

        rec.log_static(
            ENTITY_SCENARIO,
            &rerun::TextDocument::from_markdown(format!(
                "# Scenario `{}`\n\nVehicle: {}, basis: {:?} ({} functions), t_end = {} s.\n\n```toml\n{}\n```\n",
                context.scenario_name,
                context.vehicle.name,
                context.basis.kind(),
                n,
                context.t_end_s,
                context.scenario_toml.trim_end()
            )),
        )
        .map_err(err)?;
        let q_names: Vec<String> = (1..=n).map(|j| format!("q{j}")).collect();
        rec.log_static(
            ENTITY_Q,
            &rerun::SeriesLines::new().with_names(q_names.iter().map(String::as_str)),
        )
        .map_err(err)?;
        let q_dot_names: Vec<String> = (1..=n).map(|j| format!("q̇{j}")).collect();
        rec.log_static(
            ENTITY_Q_DOT,
            &rerun::SeriesLines::new().with_names(q_dot_names.iter().map(String::as_str)),
        )
        .map_err(err)?;

        for (entity, name) in [
            (ENTITY_LOG_GROWTH, "g = ln(|z|/|z0|)"),
            (ENTITY_GROWTH_RATE, "dg/dt (response)"),
        ] {
            rec.log_static(entity, &rerun::SeriesLines::new().with_names([name]))
                .map_err(err)?;
        }

        let grid = BeamGrid::new(context.basis, options.beam_points);
        rec.log_static("/beam", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(err)?;
        rec.log_static(
            ENTITY_AXIS,
            &rerun::LineStrips3D::new([[[0.0_f32, 0.0, 0.0], [grid.length_m as f32, 0.0, 0.0]]])
                .with_colors([rerun::Color::from_rgb(
                    AXIS_RGB[0],
                    AXIS_RGB[1],
                    AXIS_RGB[2],
                )])
                .with_radii([rerun::Radius::new_ui_points(0.5)]),
        )
        .map_err(err)?;
        let line_style = |rgb: [u8; 3], points: f32| {
            rerun::LineStrips3D::update_fields()
                .with_colors([rerun::Color::from_rgb(rgb[0], rgb[1], rgb[2])])
                .with_radii([rerun::Radius::new_ui_points(points)])
        };
        rec.log_static(ENTITY_DEFLECTION, &line_style(DEFLECTION_RGB, 1.5))
            .map_err(err)?;
        let shapes = options.shapes.min(n);
        for slot in 1..=shapes {
            rec.log_static(shape_entity(slot), &line_style(mode_rgb(slot), 1.0))
                .map_err(err)?;
        }

        let mut flight_columns: Vec<(String, usize)> = flight_scalars()
            .map(|scalar| (scalar.entity.to_owned(), 1))
            .collect();
        flight_columns.extend(context.fuel_regions.iter().map(|r| (fuel_entity(r), 1)));
        let mut response_columns = vec![
            (ENTITY_LOG_GROWTH.to_owned(), 1),
            (ENTITY_GROWTH_RATE.to_owned(), 1),
            (ENTITY_Q.to_owned(), n),
            (ENTITY_Q_DOT.to_owned(), n),
        ];
        if context.worst_case {
            response_columns.push((ENTITY_WORST_CASE_LOG_GROWTH.to_owned(), 1));
        }
        let mut basis_columns = Vec::with_capacity(2 * n);
        for j in 1..=n {
            basis_columns.push((format!("/basis/{j}/k_jj"), 1));
            basis_columns.push((format!("/basis/{j}/m_jj"), 1));
        }

        self.run = Some(RerunSession {
            response_rate_hz: context.response_rate_hz,
            tracking_rate_hz: context.tracking_rate_hz,
            response_keep: Decimator::new(context.response_rate_hz, Some(options.response_rate_hz)),
            temperature_keep: Decimator::new(
                context.response_rate_hz,
                Some(options.temperature_rate_hz),
            ),
            beam_keep: Decimator::new(context.response_rate_hz, Some(options.beam_rate_hz)),
            modes_keep: Decimator::new(context.tracking_rate_hz, options.modes_rate_hz),
            grid,
            temperature: BarBatch::new(
                ENTITY_TEMPERATURE_PROFILE,
                context.temperature_x_m.to_vec(),
            ),
            walls: context.flight.and_then(|f| WallBatches::new(f, batch)),
            flight: SeriesBatch::new(flight_columns, batch),
            fuel_count: context.fuel_regions.len(),
            basis_len: n,
            response: SeriesBatch::new(response_columns, batch),
            basis: SeriesBatch::new(basis_columns, batch),
            modes: BTreeMap::new(),
            deflection: StripBatch::new(ENTITY_DEFLECTION.to_owned(), 0),
            shapes: (1..=shapes)
                .map(|s| StripBatch::new(shape_entity(s), s))
                .collect(),
            line: Vec::new(),
        });
        Ok(())
    }

    fn record_response(&mut self, sample: &ResponseSample<'_>) -> Result<(), RecorderError> {
        let batch_rows = self.options.batch_rows;
        let destination = self.destination.clone();
        let (rec, run) = self.parts("response")?;
        let ns = index_to_ns(sample.index, run.response_rate_hz) as i64;
        if run.response_keep.keeps(sample.index) {
            let f = sample.flight;
            // Without stations the temperatures are gaps.
            let stats = TemperatureStats::of(sample.temperature_k).unwrap_or(TemperatureStats {
                min_k: f64::NAN,
                mean_k: f64::NAN,
                max_k: f64::NAN,
            });
            let fuel = (0..run.fuel_count).map(|i| f.fuel_kg_m.get(i).copied().unwrap_or(f64::NAN));
            run.flight.push(
                ns,
                flight_scalars()
                    .map(|scalar| (scalar.read)(sample, &stats))
                    .chain(fuel),
            );
            let n = run.basis_len;
            run.response.push(
                ns,
                [sample.log_growth, sample.growth_rate_1_s]
                    .into_iter()
                    .chain(padded(sample.q, n))
                    .chain(padded(sample.q_dot, n))
                    .chain(sample.worst_case_log_growth),
            );
            if run.flight.rows() >= batch_rows {
                run.flight.send(rec, &destination)?;
                run.response.send(rec, &destination)?;
                // T(x) goes out with the flight state (it is sampled less often).
                run.temperature.send(rec, &destination)?;
            }
        }
        if run.temperature_keep.keeps(sample.index) && !sample.temperature_k.is_empty() {
            run.temperature.push(ns, sample.temperature_k);
            if run.temperature.rows() >= batch_rows {
                run.temperature.send(rec, &destination)?;
            }
            if let Some(walls) = run.walls.as_mut() {
                walls.push(ns, &sample.flight.walls);
                if walls.rows() >= batch_rows {
                    walls.send(rec, &destination)?;
                }
            }
        }
        if run.beam_keep.keeps(sample.index) {
            let mut line = std::mem::take(&mut run.line);
            run.grid.deflection(sample.q, &mut line);
            run.deflection
                .push(ns, run.grid.drawn_points(&line, 0), |label| {
                    let _ = write!(label, "g = {:.3}", sample.log_growth);
                });
            run.line = line;
            if run.deflection.rows() >= batch_rows || run.deflection.full() {
                run.deflection.send(rec, &destination)?;
            }
        }
        Ok(())
    }

    fn record_modes(&mut self, sample: &ModesSample<'_>) -> Result<(), RecorderError> {
        let batch_rows = self.options.batch_rows;
        let destination = self.destination.clone();
        let (rec, run) = self.parts("modes")?;
        if !run.modes_keep.keeps(sample.index) {
            return Ok(());
        }
        let ns = index_to_ns(sample.index, run.tracking_rate_hz) as i64;
        for mode in sample.modes {
            if !run.modes.contains_key(&mode.mode) {
                // First sight of this mode: name its series "mode m" in every plot.
                // Same colour as its drawn shape, so a mode reads alike in every view.
                let label = format!("mode {}", mode.mode);
                let [r, g, b] = mode_rgb(mode.mode);
                for name in MODE_SCALARS {
                    rec.log_static(
                        mode_entity(mode.mode, name),
                        &rerun::SeriesLines::new()
                            .with_names([label.as_str()])
                            .with_colors([rerun::Color::from_rgb(r, g, b)]),
                    )
                    .map_err(|e| stream_error(&destination, e))?;
                }
            }
            let batch = run.modes.entry(mode.mode).or_insert_with(|| {
                SeriesBatch::new(
                    MODE_SCALARS
                        .iter()
                        .map(|name| (mode_entity(mode.mode, name), 1))
                        .collect(),
                    batch_rows,
                )
            });
            batch.push(
                ns,
                [
                    mode.frequency_hz,
                    mode.undamped_hz,
                    mode.diagonal_hz,
                    mode.growth_rate_1_s,
                    mode.damping_ratio,
                    mode.match_quality,
                ],
            );
            if batch.rows() >= batch_rows {
                batch.send(rec, &destination)?;
            }
        }
        run.basis.push(
            ns,
            sample
                .k_diagonal
                .iter()
                .zip(sample.m_diagonal)
                .flat_map(|(&k, &m)| [k, m]),
        );
        if run.basis.rows() >= batch_rows {
            run.basis.send(rec, &destination)?;
        }
        let mut line = std::mem::take(&mut run.line);
        for (shape, mode) in run.shapes.iter_mut().zip(sample.modes) {
            run.grid.mode_shape(mode.shape.as_slice(), &mut line);
            shape.push(ns, run.grid.drawn_points(&line, shape.slot), |label| {
                write_mode_label(label, mode);
            });
            if shape.rows() >= batch_rows || shape.full() {
                shape.send(rec, &destination)?;
            }
        }
        run.line = line;
        Ok(())
    }

    fn record_event(&mut self, event: &RunEvent) -> Result<(), RecorderError> {
        let destination = self.destination.clone();
        let (rec, _) = self.parts("event")?;
        rec.set_time(
            TIMELINE,
            TimeCell::from_duration_nanos(seconds_to_ns(event.t_s) as i64),
        );
        let level = if event_is_warning(event.kind) {
            rerun::TextLogLevel::WARN
        } else {
            rerun::TextLogLevel::INFO
        };
        rec.log(
            ENTITY_EVENTS,
            &rerun::TextLog::new(format!(
                "[{}] {} (t = {:.4} s, Ma {:.3}, v = {:.1} m/s)",
                event_kind_name(event.kind),
                event.message,
                event.t_s,
                event.mach,
                event.speed_m_s
            ))
            .with_level(level),
        )
        .map_err(|e| stream_error(&destination, e))
    }

    /// Sends the buffers and the summary, flushes, drops the stream (the file gets its
    /// footer) and, when `commit` and nothing failed, renames the file into place.
    fn end(&mut self, summary: &serde_json::Value, commit: bool) -> Result<(), RecorderError> {
        let Some(rec) = self.stream.take() else {
            return Ok(()); // finished already
        };
        let destination = &self.destination.clone();
        if let Some(mut run) = self.run.take() {
            run.flight.send(&rec, destination)?;
            run.response.send(&rec, destination)?;
            run.temperature.send(&rec, destination)?;
            if let Some(walls) = run.walls.as_mut() {
                walls.send(&rec, destination)?;
            }
            run.basis.send(&rec, destination)?;
            for batch in run.modes.values_mut() {
                batch.send(&rec, destination)?;
            }
            run.deflection.send(&rec, destination)?;
            for shape in &mut run.shapes {
                shape.send(&rec, destination)?;
            }
        }
        let pretty =
            serde_json::to_string_pretty(summary).map_err(|source| RecorderError::Json {
                path: destination.into(),
                topic: ENTITY_SUMMARY,
                source,
            })?;
        rec.log_static(
            ENTITY_SUMMARY,
            &rerun::TextDocument::from_markdown(format!("# Summary\n\n```json\n{pretty}\n```\n")),
        )
        .map_err(|e| stream_error(destination, e))?;
        let flushed = if self.live_viewer {
            rec.flush_with_timeout(VIEWER_FLUSH_TIMEOUT)
        } else {
            rec.flush_blocking()
        };
        // Dropping the last handle drops the sinks: the file's thread writes the footer.
        drop(rec);
        self.file_error()?;
        let lost = self.viewer_lost();
        let viewer = self.viewer_error();
        if !lost {
            flushed.map_err(|source| RecorderError::RerunFlush {
                destination: destination.clone(),
                source,
            })?;
        }
        if let Some((path, status)) = &self.file {
            let file = match status.take() {
                Some(Ok(file)) => file,
                Some(Err(e)) => {
                    return Err(RecorderError::Io {
                        path: path.clone(),
                        source: io_error(e),
                    });
                }
                None => {
                    return Err(RecorderError::Io {
                        path: path.clone(),
                        source: std::io::Error::other("the .rrd writer did not end"),
                    });
                }
            };
            if commit && !self.failed {
                self.committed = Some(file.commit()?);
            }
        }
        viewer
    }
}

/// The error leaves the `.rrd` incomplete (a lost viewer leaves the file as good as it was).
fn leaves_file_incomplete(e: &RecorderError) -> bool {
    e.is_output_failure() && !matches!(e, RecorderError::Viewer { .. })
}

/// The I/O error inside an encoder's error (or the error as one).
fn io_error(e: rerun::external::re_log_encoding::EncodeError) -> std::io::Error {
    match e {
        rerun::external::re_log_encoding::EncodeError::Write(io) => io,
        other => std::io::Error::other(other.to_string()),
    }
}

impl Drop for RerunRecorder {
    /// Without `finish` (an early return, an unwinding panic): send what is buffered and flush,
    /// so the `.rrd` still ends with its footer; it keeps its `.partial` name. Errors cannot be
    /// reported here.
    fn drop(&mut self) {
        if self.stream.is_some() {
            let _ = self.end(&serde_json::Value::Null, false);
        }
    }
}

impl FlightObserver for RerunRecorder {
    fn start(&mut self, context: &RunContext<'_>) -> Result<(), ObserverError> {
        Ok(self.watch(|r| r.begin(context))?)
    }

    fn response(&mut self, sample: &ResponseSample<'_>) -> Result<(), ObserverError> {
        Ok(self.watch(|r| r.record_response(sample))?)
    }

    fn modes(&mut self, sample: &ModesSample<'_>) -> Result<(), ObserverError> {
        Ok(self.watch(|r| r.record_modes(sample))?)
    }

    fn event(&mut self, event: &RunEvent) -> Result<(), ObserverError> {
        Ok(self.watch(|r| r.record_event(event))?)
    }

    fn finish(&mut self, summary: &RunSummary) -> Result<(), ObserverError> {
        let summary =
            crate::json::recorded_summary(summary).map_err(|source| RecorderError::Json {
                path: self.destination.clone().into(),
                topic: ENTITY_SUMMARY,
                source,
            })?;
        if self.failed {
            return Ok(()); // reported already; the file stays partial
        }
        // Not `watch`: a lost viewer must not keep the file from its end and its commit.
        let summary = serde_json::Value::Object(summary);
        let result = self.file_error().and_then(|()| self.end(&summary, true));
        if let Err(e) = &result {
            self.failed |= leaves_file_incomplete(e);
        }
        Ok(result?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_batch_arrays_are_what_rerun_serialises() -> Result<(), rerun::SerializationError> {
        let strips: Vec<Vec<[f32; 3]>> = vec![
            (0..41)
                .map(|i| [0.2 * i as f32, 0.0, (i as f32).sin()])
                .collect(),
            vec![[f32::NAN, -0.0, f32::MAX], [1.0, 2.0, 3.0]],
            vec![],
            vec![[f32::INFINITY, 1e-40, -7.5]],
        ];
        let labels = [
            "g = 0.000",
            "mode 2: 411.58 Hz, σ = -0.000 1/s",
            "",
            "\u{1} \" \\",
        ];
        let mut batch = StripBatch::new("/beam/test".to_owned(), 0);
        for round in 0..2 {
            for (row, (strip, label)) in strips.iter().zip(labels).enumerate() {
                batch.push(row as i64, strip.iter().copied(), |out| out.push_str(label));
            }
            assert_eq!(batch.rows(), strips.len());
            batch.times_ns.clear();
            let ours = batch.take_archetype()?;
            let theirs = rerun::LineStrips3D::new(strips.iter().cloned()).with_labels(labels);
            for (ours, theirs) in [
                (&ours.strips, &theirs.strips),
                (&ours.labels, &theirs.labels),
            ] {
                let (Some(ours), Some(theirs)) = (ours, theirs) else {
                    panic!("missing component (round {round})");
                };
                assert_eq!(ours.descriptor, theirs.descriptor);
                assert_eq!(ours.array.data_type(), theirs.array.data_type());
                assert!(
                    ours.array.as_ref() == theirs.array.as_ref(),
                    "round {round}"
                );
            }
            let ours: Vec<_> = ours.columns_of_unit_batches()?.collect();
            let theirs: Vec<_> = theirs.columns_of_unit_batches()?.collect();
            assert_eq!(ours.len(), 2);
            assert_eq!(ours.len(), theirs.len());
            for (ours, theirs) in ours.iter().zip(&theirs) {
                assert_eq!(ours.descriptor, theirs.descriptor);
                assert!(ours.list_array == theirs.list_array);
            }
            // Emptied: the next round starts afresh.
            assert!(batch.coords.is_empty() && batch.labels.is_empty());
        }
        Ok(())
    }
}
