//! The crate's one error type.

use std::path::PathBuf;

/// What went wrong while recording, with the file (or viewer address) it concerns.
#[derive(Debug, thiserror::Error)]
pub enum RecorderError {
    /// A sampling option is not a positive finite number (or a count is zero).
    #[error("recorder option `{name}` = {}: expected {expected}", trajectory::compact(*value))]
    InvalidOption {
        /// Option name, as in [`crate::RecordingOptions`].
        name: &'static str,
        /// The value given.
        value: f64,
        /// What the option allows, said after "expected".
        expected: &'static str,
    },
    /// Creating, writing or closing a file failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// Creating, flushing, syncing or renaming an output file failed ([`crate::OutputFile`]).
    #[error(transparent)]
    Output(#[from] crate::output_file::OutputError),
    /// The aerothermal heating to record could not be computed.
    #[error("the walls' heating at t = {} s: {source}", trajectory::compact(*t_s))]
    Heating {
        /// Simulation time (s).
        t_s: f64,
        /// The cause.
        #[source]
        source: trajectory::TrajectoryError,
    },
    /// The MCAP writer failed.
    #[error("MCAP error on {path}: {}", mcap_message(source))]
    Mcap {
        /// The `.mcap` file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: mcap::McapError,
    },
    /// A message could not be serialised to JSON.
    #[error("JSON encoding for {path} (topic {topic}) failed: {source}")]
    Json {
        /// The `.mcap` file.
        path: PathBuf,
        /// The channel.
        topic: &'static str,
        /// The cause.
        #[source]
        source: serde_json::Error,
    },
    /// The Rerun SDK failed (creating the stream, serialising or sending data).
    #[error("Rerun error on {destination}: {source}")]
    Rerun {
        /// `file <path>` or `viewer <url>`.
        destination: String,
        /// The cause.
        #[source]
        source: Box<rerun::RecordingStreamError>,
    },
    /// Rerun data could not be serialised to Arrow.
    #[error("Rerun serialisation for {destination} failed: {source}")]
    RerunSerialization {
        /// `file <path>` or `viewer <url>`.
        destination: String,
        /// The cause.
        #[source]
        source: Box<rerun::SerializationError>,
    },
    /// Flushing the Rerun stream at the end failed (the `.rrd` may lack its footer).
    #[error("flushing Rerun stream to {destination} failed: {source}")]
    RerunFlush {
        /// `file <path>` or `viewer <url>`.
        destination: String,
        /// The cause.
        #[source]
        source: rerun::sink::SinkFlushError,
    },
    /// The live viewer could not be reached, or dropped the connection.
    #[error("viewer {url}: {reason}")]
    Viewer {
        /// The viewer's address.
        url: String,
        /// What happened.
        reason: String,
    },
    /// A sample arrived before [`structure::observer::FlightObserver::start`] or after
    /// [`structure::observer::FlightObserver::finish`].
    #[error("recorder for {destination} used outside start()..finish(): {call}")]
    NotRecording {
        /// The file or viewer.
        destination: String,
        /// The method called.
        call: &'static str,
    },
}

/// The MCAP error's text, with the operating system's error when it is one (the writer's own
/// text for it does not say which).
fn mcap_message(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::Io(io) => io.to_string(),
        other => other.to_string(),
    }
}

impl RecorderError {
    /// Writing the file (or the stream to the viewer) failed: what was written is incomplete.
    /// The other errors (an invalid option, a call out of order, data that did not serialise)
    /// leave the file as valid as it was.
    pub fn is_output_failure(&self) -> bool {
        matches!(
            self,
            Self::Io { .. }
                | Self::Output(_)
                | Self::Mcap { .. }
                | Self::Rerun { .. }
                | Self::RerunFlush { .. }
                | Self::Viewer { .. }
        )
    }
}

impl From<scenario::InvalidRecordingOption> for RecorderError {
    fn from(e: scenario::InvalidRecordingOption) -> Self {
        Self::InvalidOption {
            name: e.name,
            value: e.value,
            expected: e.expected,
        }
    }
}
