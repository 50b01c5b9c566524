//! JSON Schemas of the MCAP channels (`jsonschema` encoding), so Foxglove decodes every field.
//!
//! The two well-known Foxglove schemas (`foxglove.SceneUpdate`, `foxglove.Log`) describe the
//! fields we write, following <https://docs.foxglove.dev/docs/visualization/message-schemas>;
//! Foxglove recognises them by name and draws `/beam` in its 3D panel and `/events` in its Log
//! panel.

use crate::flight_state::{FLIGHT_STATE, FlightValue};
use serde_json::{Map, Value, json};

fn number(description: &str) -> Value {
    json!({ "type": "number", "description": description })
}

fn nullable_number(description: &str) -> Value {
    json!({ "type": ["number", "null"], "description": description })
}

fn integer(description: &str) -> Value {
    json!({ "type": "integer", "minimum": 0, "description": description })
}

fn numbers(description: &str) -> Value {
    json!({ "type": "array", "items": { "type": "number" }, "description": description })
}

fn object(title: &str, description: &str, properties: Vec<(&str, Value)>) -> Value {
    let required: Vec<Value> = properties.iter().map(|(k, _)| json!(k)).collect();
    let properties: Map<String, Value> = properties
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v))
        .collect();
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}

fn time(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "time",
        "description": description,
        "properties": {
            "sec": { "type": "integer", "minimum": 0 },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "required": ["sec", "nsec"]
    })
}

fn vector3(title: &str, description: &str) -> Value {
    object(
        title,
        description,
        vec![
            ("x", number("x coordinate")),
            ("y", number("y coordinate")),
            ("z", number("z coordinate")),
        ],
    )
}

fn color(description: &str) -> Value {
    object(
        "foxglove.Color",
        description,
        vec![
            ("r", number("Red value between 0 and 1")),
            ("g", number("Green value between 0 and 1")),
            ("b", number("Blue value between 0 and 1")),
            ("a", number("Alpha value between 0 and 1")),
        ],
    )
}

fn pose(description: &str) -> Value {
    object(
        "foxglove.Pose",
        description,
        vec![
            (
                "position",
                vector3("foxglove.Vector3", "Point denoting position in 3D space"),
            ),
            (
                "orientation",
                object(
                    "foxglove.Quaternion",
                    "Quaternion denoting orientation in 3D space",
                    vec![
                        ("x", number("x value")),
                        ("y", number("y value")),
                        ("z", number("z value")),
                        ("w", number("w value")),
                    ],
                ),
            ),
        ],
    )
}

/// `hyperbeam.FlightState` on `/flight/state`: `t_s`, `index` and the fields of
/// [`FLIGHT_STATE`], the fuel as an object of the regions' names.
pub(crate) fn flight_state(fuel_regions: &[String]) -> Value {
    let mut properties = vec![
        ("t_s", number("Simulation time (s)")),
        (
            "index",
            integer("Output sample index: t = index / response rate"),
        ),
    ];
    properties.extend(FLIGHT_STATE.iter().map(|field| {
        let description = field.description;
        let schema = match field.value {
            FlightValue::Number(_) => number(description),
            FlightValue::NumberOrNull(_) => nullable_number(description),
            FlightValue::FuelByRegion => {
                let regions = fuel_regions
                    .iter()
                    .map(|name| {
                        (
                            name.as_str(),
                            number("Fuel per length of this region (kg/m)"),
                        )
                    })
                    .collect();
                object(field.key, description, regions)
            }
            FlightValue::ThermalWeights => numbers(description),
        };
        (field.key, schema)
    }));
    object(
        "hyperbeam.FlightState",
        "Flight state at one output sample (trajectory::FlightState plus temperature statistics)",
        properties,
    )
}

/// `hyperbeam.TemperatureField` on `/flight/temperature`.
pub(crate) fn temperature_field() -> Value {
    object(
        "hyperbeam.TemperatureField",
        "Temperature along the vehicle T(x) at one sample",
        vec![
            ("t_s", number("Simulation time (s)")),
            ("index", integer("Output sample index")),
            ("x_m", numbers("Stations x (m) from the aft end")),
            ("temperature_k", numbers("T at each station (K)")),
        ],
    )
}

/// `hyperbeam.Walls` on `/flight/walls`: the aerothermal model's surface stations.
pub(crate) fn walls() -> Value {
    let side = |name: &str| {
        object(
            "hyperbeam.WallSide",
            &format!("The {name} face of a surface station"),
            vec![
                (
                    "wall",
                    object(
                        "hyperbeam.SideWall",
                        "The wall's temperatures",
                        vec![
                            ("surface_temperature_k", number("Heated face (K)")),
                            (
                                "mean_temperature_k",
                                number("Through-thickness mean (K), what E(T) reads"),
                            ),
                        ],
                    ),
                ),
                (
                    "heat_flux_w_m2",
                    number("Convective heat flux into the wall (W/m^2)"),
                ),
                (
                    "heat_transfer_coefficient_w_m2_k",
                    number("Heat-transfer coefficient (W/(m^2 K))"),
                ),
                ("recovery_temperature_k", number("Recovery temperature (K)")),
                (
                    "total_temperature_k",
                    number("Free-stream total temperature (K)"),
                ),
                (
                    "boundary_layer",
                    json!({ "type": "string", "enum": ["laminar", "turbulent"] }),
                ),
                (
                    "edge",
                    json!({
                        "type": "string",
                        "enum": ["subsonic", "free_stream", "oblique_shock", "normal_shock", "expansion"],
                        "description": "Which relation gave the boundary-layer edge state"
                    }),
                ),
            ],
        )
    };
    object(
        "hyperbeam.Walls",
        "The aerothermal model's surface stations at one sample: both faces' wall temperatures and heating",
        vec![
            ("t_s", number("Simulation time (s)")),
            ("index", integer("Output sample index")),
            (
                "stations",
                json!({
                    "type": "array",
                    "description": "Surface stations in x order",
                    "items": object(
                        "hyperbeam.StationHeating",
                        "One surface station",
                        vec![
                            ("x_m", number("Position x from the aft end (m)")),
                            ("windward", side("windward")),
                            ("leeward", side("leeward")),
                        ],
                    ),
                }),
            ),
        ],
    )
}

/// `hyperbeam.Response` on `/response`.
pub(crate) fn response() -> Value {
    object(
        "hyperbeam.Response",
        "Structural response at one output sample (normalised state, |z| = 1)",
        vec![
            ("t_s", number("Simulation time (s)")),
            ("index", integer("Output sample index")),
            (
                "log_growth",
                number("Log-amplification g(t) = ln(|z(t)|/|z(0)|)"),
            ),
            (
                "growth_rate_1_s",
                number("Finite-time growth rate dg/dt (1/s)"),
            ),
            (
                "worst_case_log_growth",
                json!({
                    "type": ["number", "null"],
                    "description": "Worst-case growth G(t) = ln sigma_max(Phi(t, 0)) >= g(t), \
                                    over all unit initial states (null when analysis.worst_case \
                                    is off)"
                }),
            ),
            (
                "q",
                numbers("Generalised coordinates of the normalised state"),
            ),
            ("q_dot", numbers("Their rates (1/s)")),
        ],
    )
}

/// `hyperbeam.Modes` on `/modes`.
pub(crate) fn modes() -> Value {
    let mode = object(
        "hyperbeam.TrackedMode",
        "One tracked mode at one tracking instant",
        vec![
            (
                "mode",
                integer("Mode number (1 = lowest elastic mode at the start)"),
            ),
            (
                "kind",
                json!({ "type": "string", "enum": ["elastic", "rigid"], "description": "Elastic or rigid-body mode" }),
            ),
            (
                "diagonal_hz",
                number("Paper's metric sqrt(Kjj/Mjj)/2pi (Hz); 0 where Kjj <= 0"),
            ),
            (
                "undamped_hz",
                number("Frequency from the eigenvalues of M^-1 K (Hz)"),
            ),
            ("frequency_hz", number("omega/2pi of the full model (Hz)")),
            (
                "growth_rate_1_s",
                number("Growth rate sigma of the full model (1/s)"),
            ),
            ("damping_ratio", number("zeta = -sigma/|lambda|")),
            (
                "match_quality",
                number("MAC with this mode's previous shape (1 = identical)"),
            ),
        ],
    );
    object(
        "hyperbeam.Modes",
        "Frozen-time modes at one tracking instant",
        vec![
            ("t_s", number("Simulation time (s)")),
            (
                "index",
                integer("Tracking instant index: t = index / tracking rate"),
            ),
            ("mach", number("Mach number")),
            ("speed_m_s", number("Speed (m/s)")),
            (
                "modes",
                json!({ "type": "array", "items": mode, "description": "Tracked modes, by mode number" }),
            ),
            ("k_diagonal", numbers("K(j,j) per basis function")),
            ("m_diagonal", numbers("M(j,j) per basis function")),
        ],
    )
}

/// The well-known `foxglove.SceneUpdate` (the fields we write; other primitive lists are empty).
pub(crate) fn scene_update() -> Value {
    let line = object(
        "foxglove.LinePrimitive",
        "A primitive representing a series of points connected by lines",
        vec![
            (
                "type",
                json!({
                    "title": "foxglove.LineType",
                    "description": "Drawing primitive to use for lines",
                    "oneOf": [
                        { "title": "LINE_STRIP", "const": 0, "description": "Connected line segments: 0-1, 1-2, ..., (n-1)-n" },
                        { "title": "LINE_LOOP", "const": 1, "description": "Closed polygon: 0-1, 1-2, ..., (n-1)-n, n-0" },
                        { "title": "LINE_LIST", "const": 2, "description": "Individual line segments: 0-1, 2-3, 4-5, ..." }
                    ]
                }),
            ),
            ("pose", pose("Origin of lines relative to reference frame")),
            (
                "thickness",
                number("Line thickness (m, or pixels if scale_invariant)"),
            ),
            (
                "scale_invariant",
                json!({ "type": "boolean", "description": "Whether thickness is in pixels" }),
            ),
            (
                "points",
                json!({ "type": "array", "items": vector3("foxglove.Point3", "A point in 3D space"), "description": "Points along the line" }),
            ),
            ("color", color("Solid color to use for the whole line")),
            (
                "colors",
                json!({ "type": "array", "items": color("Per-point color"), "description": "Per-point colors (empty: use color)" }),
            ),
            (
                "indices",
                json!({ "type": "array", "items": { "type": "integer", "minimum": 0 }, "description": "Indices into points (empty: all in order)" }),
            ),
        ],
    );
    let text = object(
        "foxglove.TextPrimitive",
        "A primitive representing a text label",
        vec![
            ("pose", pose("Position of the center of the text box")),
            (
                "billboard",
                json!({ "type": "boolean", "description": "Whether the text always faces the camera" }),
            ),
            (
                "font_size",
                number("Font size (height of one line of text)"),
            ),
            (
                "scale_invariant",
                json!({ "type": "boolean", "description": "Whether font_size is in pixels" }),
            ),
            ("color", color("Color of the text")),
            ("text", json!({ "type": "string", "description": "Text" })),
        ],
    );
    let empty_list = |what: &str| json!({ "type": "array", "items": { "type": "object" }, "description": format!("{what} (unused here)") });
    let entity = object(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene",
        vec![
            ("timestamp", time("Timestamp of the entity")),
            (
                "frame_id",
                json!({ "type": "string", "description": "Frame of reference" }),
            ),
            (
                "id",
                json!({ "type": "string", "description": "Identifier; replaces any prior entity with the same id" }),
            ),
            (
                "lifetime",
                json!({
                    "type": "object",
                    "title": "duration",
                    "description": "Zero: visible until replaced or deleted",
                    "properties": {
                        "sec": { "type": "integer" },
                        "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
                    },
                    "required": ["sec", "nsec"]
                }),
            ),
            (
                "frame_locked",
                json!({ "type": "boolean", "description": "Whether the entity follows frame_id" }),
            ),
            (
                "metadata",
                json!({
                    "type": "array",
                    "description": "Additional key-value metadata",
                    "items": object(
                        "foxglove.KeyValuePair",
                        "A key with its associated value",
                        vec![
                            ("key", json!({ "type": "string" })),
                            ("value", json!({ "type": "string" })),
                        ],
                    )
                }),
            ),
            ("arrows", empty_list("Arrow primitives")),
            ("cubes", empty_list("Cube primitives")),
            ("spheres", empty_list("Sphere primitives")),
            ("cylinders", empty_list("Cylinder primitives")),
            (
                "lines",
                json!({ "type": "array", "items": line, "description": "Line primitives" }),
            ),
            ("triangles", empty_list("Triangle list primitives")),
            (
                "texts",
                json!({ "type": "array", "items": text, "description": "Text primitives" }),
            ),
            ("models", empty_list("Model primitives")),
        ],
    );
    object(
        "foxglove.SceneUpdate",
        "An update to the entities displayed in a 3D scene",
        vec![
            (
                "deletions",
                json!({ "type": "array", "items": { "type": "object" }, "description": "Scene entities to delete (none here)" }),
            ),
            (
                "entities",
                json!({ "type": "array", "items": entity, "description": "Scene entities to add or replace" }),
            ),
        ],
    )
}

/// The well-known `foxglove.Log`.
pub(crate) fn log() -> Value {
    object(
        "foxglove.Log",
        "A log message",
        vec![
            ("timestamp", time("Timestamp of log message")),
            (
                "level",
                json!({
                    "title": "foxglove.LogLevel",
                    "description": "Log level",
                    "oneOf": [
                        { "title": "UNKNOWN", "const": 0 },
                        { "title": "DEBUG", "const": 1 },
                        { "title": "INFO", "const": 2 },
                        { "title": "WARNING", "const": 3 },
                        { "title": "ERROR", "const": 4 },
                        { "title": "FATAL", "const": 5 }
                    ]
                }),
            ),
            (
                "message",
                json!({ "type": "string", "description": "Log message" }),
            ),
            (
                "name",
                json!({ "type": "string", "description": "Process or node name (here: the event kind)" }),
            ),
            (
                "file",
                json!({ "type": "string", "description": "Filename" }),
            ),
            ("line", integer("Line number in the file")),
        ],
    )
}
