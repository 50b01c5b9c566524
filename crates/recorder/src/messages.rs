//! The JSON messages of the MCAP channels (borrowing from the samples: no copies kept);
//! `/flight/state`'s fields are the table of `flight_state.rs`.

use serde::Serialize;
use std::fmt::Write as _;
use structure::observer::EventKind;
use structure::tracking::TrackedMode;

/// Temperature statistics over the stations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TemperatureStats {
    pub(crate) min_k: f64,
    pub(crate) mean_k: f64,
    pub(crate) max_k: f64,
}

impl TemperatureStats {
    /// None when there are no stations.
    pub(crate) fn of(temperature_k: &[f64]) -> Option<Self> {
        if temperature_k.is_empty() {
            return None;
        }
        let (mut min_k, mut max_k, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
        for &t in temperature_k {
            min_k = min_k.min(t);
            max_k = max_k.max(t);
            sum += t;
        }
        Some(Self {
            min_k,
            mean_k: sum / temperature_k.len() as f64,
            max_k,
        })
    }
}

#[derive(Serialize)]
pub(crate) struct TemperatureMsg<'a> {
    pub(crate) t_s: f64,
    pub(crate) index: u64,
    pub(crate) x_m: &'a [f64],
    pub(crate) temperature_k: &'a [f64],
}

#[derive(Serialize)]
pub(crate) struct WallsMsg<'a> {
    pub(crate) t_s: f64,
    pub(crate) index: u64,
    pub(crate) stations: &'a [trajectory::StationHeating],
}

#[derive(Serialize)]
pub(crate) struct ResponseMsg<'a> {
    pub(crate) t_s: f64,
    pub(crate) index: u64,
    pub(crate) log_growth: f64,
    pub(crate) growth_rate_1_s: f64,
    pub(crate) worst_case_log_growth: Option<f64>,
    pub(crate) q: &'a [f64],
    pub(crate) q_dot: &'a [f64],
}

#[derive(Serialize)]
pub(crate) struct ModesMsg<'a> {
    pub(crate) t_s: f64,
    pub(crate) index: u64,
    pub(crate) mach: f64,
    pub(crate) speed_m_s: f64,
    pub(crate) modes: &'a [TrackedMode],
    pub(crate) k_diagonal: &'a [f64],
    pub(crate) m_diagonal: &'a [f64],
}

/// Foxglove `time` / `duration`.
#[derive(Clone, Copy, Serialize)]
pub(crate) struct Time {
    pub(crate) sec: u64,
    pub(crate) nsec: u32,
}

impl Time {
    pub(crate) fn from_ns(ns: u64) -> Self {
        Self {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[derive(Clone, Copy, Serialize)]
pub(crate) struct Vector3 {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
}

#[derive(Clone, Copy, Serialize)]
pub(crate) struct Quaternion {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
    pub(crate) w: f64,
}

#[derive(Clone, Copy, Serialize)]
pub(crate) struct Pose {
    pub(crate) position: Vector3,
    pub(crate) orientation: Quaternion,
}

impl Pose {
    pub(crate) fn at(x: f64, y: f64, z: f64) -> Self {
        Self {
            position: Vector3 { x, y, z },
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            },
        }
    }
}

/// Drawn points are f32: shorter JSON, and a drawing needs no more.
#[derive(Clone, Copy, Serialize)]
pub(crate) struct Point3 {
    pub(crate) x: f32,
    pub(crate) y: f32,
    pub(crate) z: f32,
}

#[derive(Clone, Copy, Serialize)]
pub(crate) struct Color {
    pub(crate) r: f64,
    pub(crate) g: f64,
    pub(crate) b: f64,
    pub(crate) a: f64,
}

impl Color {
    pub(crate) fn rgb(rgb: [u8; 3]) -> Self {
        Self {
            r: f64::from(rgb[0]) / 255.0,
            g: f64::from(rgb[1]) / 255.0,
            b: f64::from(rgb[2]) / 255.0,
            a: 1.0,
        }
    }
}

/// Empty primitive list.
const NONE: [u8; 0] = [];

#[derive(Serialize)]
pub(crate) struct LineStrip {
    #[serde(rename = "type")]
    pub(crate) line_type: u8,
    pub(crate) pose: Pose,
    pub(crate) thickness: f64,
    pub(crate) scale_invariant: bool,
    pub(crate) points: Vec<Point3>,
    pub(crate) color: Color,
    pub(crate) colors: [u8; 0],
    pub(crate) indices: [u8; 0],
}

impl LineStrip {
    /// A line strip with a thickness in pixels.
    pub(crate) fn new(points: Vec<Point3>, color: Color, thickness_px: f64) -> Self {
        Self {
            line_type: 0,
            pose: Pose::at(0.0, 0.0, 0.0),
            thickness: thickness_px,
            scale_invariant: true,
            points,
            color,
            colors: NONE,
            indices: NONE,
        }
    }
}

#[derive(Serialize)]
pub(crate) struct TextPrimitive {
    pub(crate) pose: Pose,
    pub(crate) billboard: bool,
    pub(crate) font_size: f64,
    pub(crate) scale_invariant: bool,
    pub(crate) color: Color,
    pub(crate) text: String,
}

#[derive(Serialize)]
pub(crate) struct KeyValuePair {
    pub(crate) key: &'static str,
    pub(crate) value: String,
}

#[derive(Serialize)]
pub(crate) struct Duration {
    pub(crate) sec: i64,
    pub(crate) nsec: u32,
}

#[derive(Serialize)]
pub(crate) struct SceneEntity {
    pub(crate) timestamp: Time,
    pub(crate) frame_id: &'static str,
    pub(crate) id: String,
    pub(crate) lifetime: Duration,
    pub(crate) frame_locked: bool,
    pub(crate) metadata: Vec<KeyValuePair>,
    pub(crate) arrows: [u8; 0],
    pub(crate) cubes: [u8; 0],
    pub(crate) spheres: [u8; 0],
    pub(crate) cylinders: [u8; 0],
    pub(crate) lines: Vec<LineStrip>,
    pub(crate) triangles: [u8; 0],
    pub(crate) texts: Vec<TextPrimitive>,
    pub(crate) models: [u8; 0],
}

/// Frame of every drawn entity: x along the beam, z up.
pub(crate) const BEAM_FRAME: &str = "beam";

impl SceneEntity {
    /// An entity that stays until replaced.
    pub(crate) fn new(
        log_ns: u64,
        id: String,
        lines: Vec<LineStrip>,
        texts: Vec<TextPrimitive>,
        metadata: Vec<KeyValuePair>,
    ) -> Self {
        Self {
            timestamp: Time::from_ns(log_ns),
            frame_id: BEAM_FRAME,
            id,
            lifetime: Duration { sec: 0, nsec: 0 },
            frame_locked: false,
            metadata,
            arrows: NONE,
            cubes: NONE,
            spheres: NONE,
            cylinders: NONE,
            lines,
            triangles: NONE,
            texts,
            models: NONE,
        }
    }
}

#[derive(Serialize)]
pub(crate) struct SceneUpdate {
    pub(crate) deletions: [u8; 0],
    pub(crate) entities: Vec<SceneEntity>,
}

impl SceneUpdate {
    pub(crate) fn new(entities: Vec<SceneEntity>) -> Self {
        Self {
            deletions: NONE,
            entities,
        }
    }
}

/// Foxglove log levels.
pub(crate) const LOG_INFO: u8 = 2;
/// Foxglove log levels.
pub(crate) const LOG_WARNING: u8 = 3;

#[derive(Serialize)]
pub(crate) struct LogMsg<'a> {
    pub(crate) timestamp: Time,
    pub(crate) level: u8,
    pub(crate) message: &'a str,
    pub(crate) name: String,
    pub(crate) file: &'static str,
    pub(crate) line: u32,
}

/// The event kind's snake_case name (its serde name).
pub(crate) fn event_kind_name(kind: EventKind) -> String {
    match serde_json::to_value(kind) {
        Ok(serde_json::Value::String(name)) => name,
        _ => format!("{kind:?}"),
    }
}

/// Whether an event deserves a warning (instability) rather than information.
pub(crate) fn event_is_warning(kind: EventKind) -> bool {
    matches!(
        kind,
        EventKind::Onset | EventKind::Divergence | EventKind::StiffnessCritical
    )
}

/// Line colours: deflection, then mode 1, 2, ... (cycled), and the undeformed axis.
pub(crate) const DEFLECTION_RGB: [u8; 3] = [255, 140, 0];
/// Undeformed axis.
pub(crate) const AXIS_RGB: [u8; 3] = [128, 128, 128];
/// Mode shapes, cycled.
pub(crate) const MODE_RGB: [[u8; 3]; 6] = [
    [31, 119, 180],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [23, 190, 207],
    [188, 189, 34],
];

/// Colour of drawn mode `mode` (1-based).
pub(crate) fn mode_rgb(mode: usize) -> [u8; 3] {
    MODE_RGB[mode.saturating_sub(1) % MODE_RGB.len()]
}

/// The label of a drawn mode shape.
pub(crate) fn write_mode_label(out: &mut String, mode: &TrackedMode) {
    let _ = write!(
        out,
        "mode {}: {:.2} Hz, σ = {:.3} 1/s",
        mode.mode, mode.frequency_hz, mode.growth_rate_1_s
    );
}
