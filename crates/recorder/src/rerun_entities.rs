//! The names in a Rerun recording: the application id, the timeline and the entity paths (the
//! flight state's scalars are named in `flight_state.rs`, with their record).

/// Application id of every hyperbeam recording.
pub const APPLICATION_ID: &str = "hyperbeam";
/// The timeline: simulation time (a duration from the start of the flight).
pub const TIMELINE: &str = "flight_time";

/// Entity of the scenario file (static `TextDocument`).
pub const ENTITY_SCENARIO: &str = "/scenario";
/// Entity of the run summary (static `TextDocument`, logged on finish).
pub const ENTITY_SUMMARY: &str = "/summary";
/// Entity of the events (`TextLog`).
pub const ENTITY_EVENTS: &str = "/events";
/// Entity of the deflected centre line (`LineStrips3D`, labelled with g).
pub const ENTITY_DEFLECTION: &str = "/beam/deflection";
/// Entity of the undeformed axis (static `LineStrips3D`).
pub const ENTITY_AXIS: &str = "/beam/axis";
/// Entity of the temperature field T(x) (`BarChart` over x).
pub const ENTITY_TEMPERATURE_PROFILE: &str = "/flight/temperature_profile_k";
/// Entities of the aerothermal model's heated-face temperatures over the surface stations'
/// x (`BarChart`), windward and leeward.
pub const ENTITY_WALL_PROFILES: [&str; 2] = [
    "/flight/wall_temperature_profile_k/windward",
    "/flight/wall_temperature_profile_k/leeward",
];

/// Entity path of the heated-face temperature of surface station x, side `side`.
pub fn wall_entity(x_m: f64, side: &str) -> String {
    format!("/flight/wall_temperature_k/x{x_m}m/{side}")
}

/// Entity of g(t).
pub const ENTITY_LOG_GROWTH: &str = "/response/log_growth";
/// Entity of the worst-case growth G(t) (when the run computes it).
pub const ENTITY_WORST_CASE_LOG_GROWTH: &str = "/response/worst_case_log_growth";
/// Entity of dg/dt.
pub const ENTITY_GROWTH_RATE: &str = "/response/growth_rate_1_s";
/// Entity of q (one series per coordinate).
pub const ENTITY_Q: &str = "/response/q";
/// Entity of q̇ (one series per coordinate).
pub const ENTITY_Q_DOT: &str = "/response/q_dot";

/// Per-mode scalar names: entity `/modes/<mode>/<name>`.
pub const MODE_SCALARS: [&str; 6] = [
    "frequency_hz",
    "undamped_hz",
    "diagonal_hz",
    "growth_rate_1_s",
    "damping_ratio",
    "match_quality",
];

/// Entity path of metric `name` of mode `mode` (1-based).
pub fn mode_entity(mode: usize, name: &str) -> String {
    format!("/modes/{mode}/{name}")
}

/// Entity path of drawn mode shape `slot` (1-based).
pub fn shape_entity(slot: usize) -> String {
    format!("/beam/mode_{slot}")
}

/// Entity path of fuel region `name`.
pub fn fuel_entity(name: &str) -> String {
    format!("/flight/fuel_kg_m/{name}")
}
