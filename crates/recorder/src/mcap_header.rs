//! The head of an MCAP recording, written on `start`: the channels with their JSON Schemas, the
//! scenario attachment, the run metadata and the undeformed beam axis.

use crate::RecorderError;
use crate::mcap_topics::{
    ATTACHMENT_SCENARIO, METADATA_RUN, TOPIC_BEAM, TOPIC_EVENTS, TOPIC_FLIGHT_STATE, TOPIC_MODES,
    TOPIC_RESPONSE, TOPIC_TEMPERATURE, TOPIC_WALLS,
};
use crate::messages::{AXIS_RGB, Color, LineStrip, Point3, SceneEntity, SceneUpdate};
use crate::options::Decimator;
use crate::schemas;
use crate::writer_thread::McapWriter;
use mcap::Attachment;
use mcap::records::Metadata;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::Path;
use structure::observer::RunContext;

/// The `library` field of the file header.
pub(crate) const LIBRARY: &str = concat!(
    "hyperbeam-recorder ",
    env!("CARGO_PKG_VERSION"),
    " (mcap-rs)"
);

/// One channel of the file and its message counter.
#[derive(Clone, Copy)]
pub(crate) struct Channel {
    /// Channel id in the file.
    pub(crate) id: u16,
    /// Its topic.
    pub(crate) topic: &'static str,
    /// Sequence number of the next message.
    pub(crate) sequence: u32,
}

/// The channels of a recording: six, and `/flight/walls` with the aerothermal model.
pub(crate) struct Channels {
    flight_state: Channel,
    temperature: Channel,
    walls: Option<Channel>,
    response: Channel,
    modes: Channel,
    beam: Channel,
    events: Channel,
}

/// The channel a message goes to.
#[derive(Clone, Copy)]
pub(crate) enum Topic {
    FlightState,
    Temperature,
    /// Only with the aerothermal model ([`Channels::has_walls`]).
    Walls,
    Response,
    Modes,
    Beam,
    Events,
}

impl Topic {
    /// The channel of this topic.
    pub(crate) fn channel(self, channels: &mut Channels) -> &mut Channel {
        match self {
            Topic::FlightState => &mut channels.flight_state,
            Topic::Temperature => &mut channels.temperature,
            // Messages go to `/flight/walls` only when the recording has it (`has_walls`).
            Topic::Walls => channels
                .walls
                .as_mut()
                .expect("a walls message only in a recording with the walls channel"),
            Topic::Response => &mut channels.response,
            Topic::Modes => &mut channels.modes,
            Topic::Beam => &mut channels.beam,
            Topic::Events => &mut channels.events,
        }
    }
}

impl Channels {
    /// Whether the recording has the `/flight/walls` channel (the aerothermal model).
    pub(crate) fn has_walls(&self) -> bool {
        self.walls.is_some()
    }
}

/// Which samples of the loop each stream keeps.
pub(crate) struct Keeps {
    pub(crate) response: Decimator,
    pub(crate) temperature: Decimator,
    pub(crate) beam: Decimator,
    pub(crate) modes: Decimator,
}

/// Register the schemas and channels of a recording of `context` (the rate in each channel's
/// metadata is the recorded one: the loop's rate over the stride).
pub(crate) fn add_channels(
    writer: &mut McapWriter,
    path: &Path,
    context: &RunContext<'_>,
    keeps: &Keeps,
) -> Result<Channels, RecorderError> {
    let mcap_err = |source| RecorderError::Mcap {
        path: path.to_path_buf(),
        source,
    };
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
            path: path.to_path_buf(),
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
    Ok(Channels {
        flight_state: add(
            TOPIC_FLIGHT_STATE,
            schemas::flight_state(context.fuel_regions),
            rate(context.response_rate_hz, keeps.response),
        )?,
        temperature: add(
            TOPIC_TEMPERATURE,
            schemas::temperature_field(),
            rate(context.response_rate_hz, keeps.temperature),
        )?,
        walls: match context.flight {
            Some(flight) if flight.is_aerothermal() => Some(add(
                TOPIC_WALLS,
                schemas::walls(),
                rate(context.response_rate_hz, keeps.temperature),
            )?),
            _ => None,
        },
        response: add(
            TOPIC_RESPONSE,
            schemas::response(),
            rate(context.response_rate_hz, keeps.response),
        )?,
        modes: add(
            TOPIC_MODES,
            schemas::modes(),
            rate(context.tracking_rate_hz, keeps.modes),
        )?,
        beam: add(
            TOPIC_BEAM,
            schemas::scene_update(),
            rate(context.response_rate_hz, keeps.beam),
        )?,
        events: add(TOPIC_EVENTS, schemas::log(), 0.0)?,
    })
}

/// The undeformed beam axis from x = 0 to `length_m`, as one scene entity.
pub(crate) fn axis_scene(length_m: f64) -> SceneUpdate {
    let length = length_m as f32;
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
}

/// The scenario attachment and the run metadata (they close the first chunk).
pub(crate) fn write_run_header(
    writer: &mut McapWriter,
    path: &Path,
    context: &RunContext<'_>,
) -> Result<(), RecorderError> {
    let mcap_err = |source| RecorderError::Mcap {
        path: path.to_path_buf(),
        source,
    };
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
    Ok(())
}
