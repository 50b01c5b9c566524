//! The names in an MCAP recording: its channels' topics, its attachments and its metadata
//! records.

/// Topic of the flight state (t, v, v̇, Mach, altitude, fuel per region, T min/mean/max).
pub const TOPIC_FLIGHT_STATE: &str = "/flight/state";
/// Topic of the temperature field T(x).
pub const TOPIC_TEMPERATURE: &str = "/flight/temperature";
/// Topic of the aerothermal model's walls (only with `mode = "aerothermal"`), at the
/// temperature field's rate.
pub const TOPIC_WALLS: &str = "/flight/walls";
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

/// All MCAP topics, in the order their channels are registered.
pub const TOPICS: [&str; 6] = [
    TOPIC_FLIGHT_STATE,
    TOPIC_TEMPERATURE,
    TOPIC_RESPONSE,
    TOPIC_MODES,
    TOPIC_BEAM,
    TOPIC_EVENTS,
];
