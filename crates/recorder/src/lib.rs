//! # recorder — the flight as MCAP and Rerun recordings
//!
//! Two observers of the flight loop ([`structure::observer::FlightObserver`]) that stream while
//! the simulation runs, keeping no history (memory stays flat with flight length):
//!
//! - [`McapRecorder`]: an `.mcap` file for Foxglove and MCAP tools. JSON messages with a JSON
//!   Schema per channel; zstd-compressed chunks (compressed and written on a thread of its own
//!   while the flight runs); summary section and indexes on finish; the scenario as an
//!   attachment. Byte-identical for identical samples.
//! - [`RerunRecorder`]: an `.rrd` file and/or a live Rerun viewer (rerun 0.36.3), with a
//!   blueprint.
//!
//! ## Files are complete or absent
//!
//! Both recorders write `NAME.partial` through [`OutputFile`] and rename it to `NAME` on a
//! complete `finish` (flushed, fsynced); after any write error the file keeps its `.partial`
//! name, and the error (file and OS error) reaches the run at the next sample. The `.rrd` goes
//! through a log sink of this crate that reports its write errors (Rerun's own file sink only
//! logs them). `committed()` tells whether the file reached its final name. A live viewer that
//! does not accept the connection within 5 s, or drops it, is reported the same way
//! (`viewer_sink.rs`; Rerun's gRPC client would retry and wait forever).
//!
//! ## One time axis
//!
//! Every record is stamped with *simulation* time. For samples it comes from the integer index,
//! t = index / rate, as integer nanoseconds (exact for rates dividing 10⁹ Hz, otherwise one
//! rounding, never a running sum); events carry their own time t_s. MCAP log time = publish
//! time = that; Rerun uses the duration timeline `flight_time` (the wall-clock `log_time`
//! timeline is off). Tools that show absolute times therefore show dates in January 1970.
//!
//! ## Sampling
//!
//! [`RecordingOptions`]: the recorders keep every k-th sample by index (k = round(source rate /
//! wanted rate), at least 1). Defaults: response, flight state and beam at 1 kHz, temperature field
//! at 100 Hz, modes at every tracking instant.
//!
//! ## MCAP channels (`json` messages, `jsonschema` schemas)
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/flight/state` | `hyperbeam.FlightState` | t, v, v̇, Mach, altitude, distance, a, fuel per region (object by name), T min/mean/max, thermal weights |
//! | `/flight/temperature` | `hyperbeam.TemperatureField` | stations x (m) and T(x) (K) |
//! | `/response` | `hyperbeam.Response` | g(t), dg/dt, G(t) (worst case; null when off), q, q̇ of the normalised state |
//! | `/modes` | `hyperbeam.Modes` | per tracked mode: diagonal, undamped and full frequency, σ, ζ, MAC; K(j,j), M(j,j) |
//! | `/beam` | `foxglove.SceneUpdate` | entities `axis`, `deflection` (normalised y(x), label with g), `mode_1` … |
//! | `/events` | `foxglove.Log` | onset, frozen-time prediction, divergence, K(1,1) ≤ 0, burnout, Mach milestones |
//!
//! Attachments `scenario.toml` (on start) and `summary.json` (on finish); metadata records
//! `hyperbeam.run` and `hyperbeam.summary`.
//!
//! ## Rerun entities (timeline `flight_time`)
//!
//! - `/flight/{speed_m_s, accel_m_s2, mach, altitude_m, distance_m, thrust_n, dynamic_pressure_pa}`, `/flight/fuel_kg_m/<region>`,
//!   `/flight/temperature_k/{min, mean, max}` (Scalars), `/flight/temperature_profile_k` (BarChart over x);
//! - `/response/{log_growth, growth_rate_1_s, worst_case_log_growth}`, `/response/q`, `/response/q_dot` (one series per coordinate);
//! - `/modes/<m>/{frequency_hz, undamped_hz, diagonal_hz, growth_rate_1_s, damping_ratio, match_quality}`;
//! - `/basis/<j>/{k_jj, m_jj}` (diagonal of K and M per basis function);
//! - `/beam/axis` (static), `/beam/deflection`, `/beam/mode_<k>` (LineStrips3D, x along the beam, z up);
//! - `/events` (TextLog), `/scenario` and `/summary` (static TextDocument).
//!
//! See `RECORDINGS.md` beside this crate's `Cargo.toml` for the field lists, the blueprint and
//! how to replay a recording.
//!
//! ## What the recordings do not hold
//!
//! - The physical deflection amplitude is not drawn: lines are normalised to unit peak; the
//!   amplitude is e^g times that of the normalised state (g is on `/response`).
//! - `.rrd` files are not byte-reproducible (Rerun assigns random recording and chunk ids); their
//!   content is. MCAP files are byte-reproducible.

mod beam;
mod error;
mod flight_state;
mod json;
mod mcap_header;
mod mcap_recorder;
mod mcap_topics;
mod messages;
mod options;
pub mod output_file;
mod rerun_batches;
mod rerun_blueprint;
mod rerun_entities;
mod rerun_recorder;
mod rrd_file;
mod schemas;
mod viewer_sink;
mod writer_thread;

pub use beam::{DRAWN_AMPLITUDE_PER_LENGTH, SHAPE_SPACING_PER_LENGTH};
pub use error::RecorderError;
pub use flight_state::{FlightScalar, flight_scalars};
pub use json::recorded_summary;
pub use mcap_recorder::McapRecorder;
pub use mcap_topics::{
    ATTACHMENT_SCENARIO, ATTACHMENT_SUMMARY, METADATA_RUN, METADATA_SUMMARY, TOPIC_BEAM,
    TOPIC_EVENTS, TOPIC_FLIGHT_STATE, TOPIC_MODES, TOPIC_RESPONSE, TOPIC_TEMPERATURE, TOPICS,
};
pub use output_file::{OutputError, OutputFault, OutputFile, partial_path};
pub use rerun_entities::{
    APPLICATION_ID, ENTITY_AXIS, ENTITY_DEFLECTION, ENTITY_EVENTS, ENTITY_GROWTH_RATE,
    ENTITY_LOG_GROWTH, ENTITY_Q, ENTITY_Q_DOT, ENTITY_SCENARIO, ENTITY_SUMMARY,
    ENTITY_TEMPERATURE_PROFILE, ENTITY_WORST_CASE_LOG_GROWTH, MODE_SCALARS, TIMELINE, fuel_entity,
    mode_entity, shape_entity,
};
pub use rerun_recorder::RerunRecorder;
pub use scenario::RecordingOptions;
