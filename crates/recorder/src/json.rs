//! Hand-written JSON for the MCAP messages written at every sample (`/beam`, `/modes`,
//! `/flight/state`, `/response`, `/flight/temperature`).
//!
//! The text is byte for byte what `serde_json::to_vec` writes for the message structs of
//! [`crate::messages`], and for `/flight/state` for a struct of the fields of
//! [`crate::flight_state::FLIGHT_STATE`] (compact, fields in declaration order; numbers,
//! strings and non-finite floats (`null`) through serde_json's own serialiser, so floats keep
//! its shortest round-trip form), which the tests below check. What is saved: the `Vec`s and `String`s each message
//! would otherwise build, the key-by-key escaping and small writes of the derived serialisers,
//! and the constant parts, which are formatted once (the x and y of every drawn point, poses,
//! colours, the temperature stations).

use crate::flight_state::{FLIGHT_STATE, FlightValue};
use crate::messages::{
    BEAM_FRAME, Color, ModesMsg, Pose, ResponseMsg, TemperatureMsg, TemperatureStats,
};
use serde::Serialize;
use structure::observer::ResponseSample;

/// Appends text that is already JSON.
#[inline]
pub(crate) fn raw(out: &mut Vec<u8>, json: &str) {
    out.extend_from_slice(json.as_bytes());
}

/// The summary as recordings store it: every field of `summary` but `wall_s`, so that
/// identical runs write identical files; keys in alphabetical order (a serde_json object).
pub fn recorded_summary(
    summary: &structure::simulation::RunSummary,
) -> Result<serde_json::Map<String, serde_json::Value>, serde_json::Error> {
    match serde_json::to_value(summary)? {
        serde_json::Value::Object(mut map) => {
            map.remove("wall_s");
            Ok(map)
        }
        other => Err(serde::ser::Error::custom(format!(
            "the run summary serialised as {other}, not as an object"
        ))),
    }
}

/// Appends any value as serde_json writes it.
///
/// Used for the leaves (numbers, strings, enums): writing to a `Vec` cannot fail, and neither
/// can these values (serde_json errors only on I/O, on non-string map keys and on custom
/// `Serialize` errors, none of which a leaf has).
#[inline]
pub(crate) fn value<T: Serialize + ?Sized>(out: &mut Vec<u8>, value: &T) {
    let written = serde_json::to_writer(&mut *out, value);
    debug_assert!(written.is_ok(), "{written:?}");
}

/// `[a,b,...]`
pub(crate) fn f64s(out: &mut Vec<u8>, values: &[f64]) {
    out.push(b'[');
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        value(out, v);
    }
    out.push(b']');
}

/// Foxglove `time` `{"sec":s,"nsec":n}` of integer nanoseconds.
fn time(out: &mut Vec<u8>, ns: u64) {
    raw(out, "{\"sec\":");
    value(out, &(ns / 1_000_000_000));
    raw(out, ",\"nsec\":");
    value(out, &((ns % 1_000_000_000) as u32));
    out.push(b'}');
}

fn to_string<T: Serialize>(v: &T) -> String {
    let mut out = Vec::new();
    value(&mut out, v);
    String::from_utf8(out).unwrap_or_default()
}

/// The constant parts of the drawn lines on `/beam`, formatted once at `start`.
pub(crate) struct BeamJson {
    /// `{"x":<x>,"y":0.0,"z":` of every grid point, concatenated; `point_ends[i]` ends point i.
    point_prefixes: String,
    point_ends: Vec<usize>,
    /// `{"position":{"x":<label x>,"y":0.0,"z":` of the labels beside the lines.
    label_prefix: String,
    /// Pose at the origin, unrotated (every line strip's).
    origin_pose: String,
    /// `Color` of the deflection, then of the mode colours in order.
    deflection_color: String,
    mode_colors: Vec<String>,
}

/// One line entity of a `/beam` `SceneUpdate`: what `SceneEntity::new` is given for the
/// deflection or a mode shape (one line strip, one label, one metadata pair), borrowed.
pub(crate) struct LineEntity<'a> {
    pub(crate) log_ns: u64,
    pub(crate) id: &'a str,
    pub(crate) metadata_key: &'a str,
    pub(crate) metadata_value: &'a str,
    pub(crate) thickness_px: f64,
    /// Colour of the line and its label: [`BeamJson::deflection_color`] or a mode colour.
    pub(crate) color: &'a str,
    /// z of the label (its x is fixed, beside the nose).
    pub(crate) label_z: f64,
    pub(crate) text: &'a str,
}

impl BeamJson {
    /// `x_m` are the grid positions, `label_x` the x of every label.
    pub(crate) fn new(
        x_m: &[f64],
        label_x: f64,
        deflection_rgb: [u8; 3],
        mode_rgb: &[[u8; 3]],
    ) -> Self {
        let mut prefixes = Vec::new();
        let mut point_ends = Vec::with_capacity(x_m.len());
        for &x in x_m {
            raw(&mut prefixes, "{\"x\":");
            value(&mut prefixes, &(x as f32));
            raw(&mut prefixes, ",\"y\":");
            value(&mut prefixes, &0.0_f32);
            raw(&mut prefixes, ",\"z\":");
            point_ends.push(prefixes.len());
        }
        let mut label_prefix = Vec::new();
        raw(&mut label_prefix, "{\"position\":{\"x\":");
        value(&mut label_prefix, &label_x);
        raw(&mut label_prefix, ",\"y\":");
        value(&mut label_prefix, &0.0_f64);
        raw(&mut label_prefix, ",\"z\":");
        let color = |rgb: [u8; 3]| to_string(&Color::rgb(rgb));
        Self {
            point_prefixes: String::from_utf8(prefixes).unwrap_or_default(),
            point_ends,
            label_prefix: String::from_utf8(label_prefix).unwrap_or_default(),
            origin_pose: to_string(&Pose::at(0.0, 0.0, 0.0)),
            deflection_color: color(deflection_rgb),
            mode_colors: mode_rgb.iter().map(|&rgb| color(rgb)).collect(),
        }
    }

    pub(crate) fn deflection_color(&self) -> &str {
        &self.deflection_color
    }

    /// Colour of mode `mode` (1-based, cycled), as [`crate::messages::mode_rgb`].
    pub(crate) fn mode_color(&self, mode: usize) -> &str {
        match self.mode_colors.len() {
            0 => "",
            n => &self.mode_colors[mode.saturating_sub(1) % n],
        }
    }

    /// `{"deletions":[],"entities":[`: then entities separated by `,`, then [`Self::end_update`].
    pub(crate) fn begin_update(out: &mut Vec<u8>) {
        raw(out, "{\"deletions\":[],\"entities\":[");
    }

    pub(crate) fn end_update(out: &mut Vec<u8>) {
        raw(out, "]}");
    }

    /// One entity whose line has the z values `z` at the grid points (as many as the grid has;
    /// extra values are ignored).
    pub(crate) fn entity(
        &self,
        out: &mut Vec<u8>,
        entity: &LineEntity<'_>,
        z: impl IntoIterator<Item = f32>,
    ) {
        raw(out, "{\"timestamp\":");
        time(out, entity.log_ns);
        raw(out, ",\"frame_id\":");
        value(out, BEAM_FRAME);
        raw(out, ",\"id\":");
        value(out, entity.id);
        raw(
            out,
            ",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,\"metadata\":[{\"key\":",
        );
        value(out, entity.metadata_key);
        raw(out, ",\"value\":");
        value(out, entity.metadata_value);
        raw(
            out,
            "}],\"arrows\":[],\"cubes\":[],\"spheres\":[],\"cylinders\":[],\"lines\":[{\"type\":0,\"pose\":",
        );
        raw(out, &self.origin_pose);
        raw(out, ",\"thickness\":");
        value(out, &entity.thickness_px);
        raw(out, ",\"scale_invariant\":true,\"points\":[");
        let mut start = 0;
        for (i, (z, &end)) in z.into_iter().zip(&self.point_ends).enumerate() {
            if i > 0 {
                out.push(b',');
            }
            raw(out, &self.point_prefixes[start..end]);
            value(out, &z);
            out.push(b'}');
            start = end;
        }
        raw(out, "],\"color\":");
        raw(out, entity.color);
        raw(
            out,
            ",\"colors\":[],\"indices\":[]}],\"triangles\":[],\"texts\":[{\"pose\":",
        );
        raw(out, &self.label_prefix);
        value(out, &entity.label_z);
        raw(
            out,
            "},\"orientation\":{\"x\":0.0,\"y\":0.0,\"z\":0.0,\"w\":1.0}},\"billboard\":true,\"font_size\":12.0,\"scale_invariant\":true,\"color\":",
        );
        raw(out, entity.color);
        raw(out, ",\"text\":");
        value(out, entity.text);
        raw(out, "}],\"models\":[]}");
    }
}

/// `/modes`: what `serde_json` writes for [`ModesMsg`].
pub(crate) fn modes(out: &mut Vec<u8>, m: &ModesMsg<'_>) {
    raw(out, "{\"t_s\":");
    value(out, &m.t_s);
    raw(out, ",\"index\":");
    value(out, &m.index);
    raw(out, ",\"mach\":");
    value(out, &m.mach);
    raw(out, ",\"speed_m_s\":");
    value(out, &m.speed_m_s);
    raw(out, ",\"modes\":[");
    for (i, mode) in m.modes.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        raw(out, "{\"mode\":");
        value(out, &mode.mode);
        raw(out, ",\"kind\":");
        value(out, &mode.kind);
        raw(out, ",\"diagonal_hz\":");
        value(out, &mode.diagonal_hz);
        raw(out, ",\"undamped_hz\":");
        value(out, &mode.undamped_hz);
        raw(out, ",\"frequency_hz\":");
        value(out, &mode.frequency_hz);
        raw(out, ",\"growth_rate_1_s\":");
        value(out, &mode.growth_rate_1_s);
        raw(out, ",\"damping_ratio\":");
        value(out, &mode.damping_ratio);
        raw(out, ",\"match_quality\":");
        value(out, &mode.match_quality);
        out.push(b'}');
    }
    raw(out, "],\"k_diagonal\":");
    f64s(out, m.k_diagonal);
    raw(out, ",\"m_diagonal\":");
    f64s(out, m.m_diagonal);
    out.push(b'}');
}

/// `/flight/state`: `t_s`, `index`, then the fields of [`FLIGHT_STATE`] in its order, as
/// serde_json writes them. `temperature` is the statistics of the sample's T(x); the fuel
/// values are keyed by `fuel_regions` (`region_<i>` past them).
pub(crate) fn flight_state(
    out: &mut Vec<u8>,
    sample: &ResponseSample<'_>,
    temperature: &TemperatureStats,
    fuel_regions: &[String],
) {
    raw(out, "{\"t_s\":");
    value(out, &sample.t_s);
    raw(out, ",\"index\":");
    value(out, &sample.index);
    for field in &FLIGHT_STATE {
        raw(out, ",\"");
        raw(out, field.key);
        raw(out, "\":");
        match field.value {
            FlightValue::Number(read) | FlightValue::NumberOrNull(read) => {
                value(out, &read(sample, temperature));
            }
            FlightValue::FuelByRegion => {
                out.push(b'{');
                for (i, v) in sample.flight.fuel_kg_m.iter().enumerate() {
                    if i > 0 {
                        out.push(b',');
                    }
                    match fuel_regions.get(i) {
                        Some(name) => value(out, name),
                        None => value(out, &format!("region_{i}")),
                    }
                    out.push(b':');
                    value(out, v);
                }
                out.push(b'}');
            }
            FlightValue::ThermalWeights => f64s(out, &sample.flight.thermal_weights),
        }
    }
    out.push(b'}');
}

/// `/response`: what `serde_json` writes for [`ResponseMsg`].
pub(crate) fn response(out: &mut Vec<u8>, m: &ResponseMsg<'_>) {
    raw(out, "{\"t_s\":");
    value(out, &m.t_s);
    raw(out, ",\"index\":");
    value(out, &m.index);
    raw(out, ",\"log_growth\":");
    value(out, &m.log_growth);
    raw(out, ",\"growth_rate_1_s\":");
    value(out, &m.growth_rate_1_s);
    raw(out, ",\"worst_case_log_growth\":");
    value(out, &m.worst_case_log_growth);
    raw(out, ",\"q\":");
    f64s(out, m.q);
    raw(out, ",\"q_dot\":");
    f64s(out, m.q_dot);
    out.push(b'}');
}

/// `/flight/temperature`: what `serde_json` writes for [`TemperatureMsg`], with the stations'
/// array formatted once (`x_m_json`, from [`stations`]) instead of at every message.
pub(crate) fn temperature(out: &mut Vec<u8>, m: &TemperatureMsg<'_>, x_m_json: &str) {
    raw(out, "{\"t_s\":");
    value(out, &m.t_s);
    raw(out, ",\"index\":");
    value(out, &m.index);
    raw(out, ",\"x_m\":");
    raw(out, x_m_json);
    raw(out, ",\"temperature_k\":");
    f64s(out, m.temperature_k);
    out.push(b'}');
}

/// The JSON array of the temperature stations, for [`temperature`].
pub(crate) fn stations(x_m: &[f64]) -> String {
    let mut out = Vec::new();
    f64s(&mut out, x_m);
    String::from_utf8(out).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::{
        KeyValuePair, LineStrip, Point3, SceneEntity, SceneUpdate, TextPrimitive,
    };
    use serde::ser::SerializeMap;
    use structure::modal::{C64, ModeKind};
    use structure::tracking::TrackedMode;

    /// Region name → value, as a JSON object (so Foxglove paths read `fuel_kg_m.a`).
    struct NamedValues<'a> {
        names: &'a [String],
        values: &'a [f64],
    }

    impl Serialize for NamedValues<'_> {
        fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            let mut map = serializer.serialize_map(Some(self.values.len()))?;
            for (i, value) in self.values.iter().enumerate() {
                match self.names.get(i) {
                    Some(name) => map.serialize_entry(name, value)?,
                    None => map.serialize_entry(&format!("region_{i}"), value)?,
                }
            }
            map.end()
        }
    }

    /// `/flight/state` spelt out as a serde struct, apart from [`FLIGHT_STATE`]: what
    /// [`flight_state`] must write.
    #[derive(Serialize)]
    struct FlightStateMsg<'a> {
        t_s: f64,
        index: u64,
        speed_m_s: f64,
        accel_m_s2: f64,
        mach: f64,
        altitude_m: f64,
        distance_m: f64,
        speed_of_sound_m_s: f64,
        fuel_kg_m: NamedValues<'a>,
        temperature_min_k: f64,
        temperature_mean_k: f64,
        temperature_max_k: f64,
        thermal_weights: &'a [f64],
        thrust_n: f64,
        dynamic_pressure_pa: Option<f64>,
    }

    /// Awkward floats: signed zeros, subnormals, extremes, non-finite (→ null), long digits.
    const F64S: [f64; 14] = [
        0.0,
        -0.0,
        1.0,
        -2.5,
        0.1,
        1.0 / 3.0,
        1e-300,
        5e-324,
        f64::MAX,
        -1.234_567_890_123_456_7e21,
        1e16,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];

    fn text(bytes: Vec<u8>) -> String {
        String::from_utf8(bytes).expect("utf-8")
    }

    fn serde<T: Serialize>(message: &T) -> String {
        text(serde_json::to_vec(message).expect("serde_json"))
    }

    #[test]
    fn beam_entities_are_what_serde_writes() {
        let x_m: Vec<f64> = (0..41).map(|i| 8.0 * i as f64 / 40.0).collect();
        let mode_rgb = [[31, 119, 180], [44, 160, 44], [214, 39, 40]];
        let beam = BeamJson::new(&x_m, 8.0 * 1.02, [255, 140, 0], &mode_rgb);
        let zs: Vec<Vec<f32>> = vec![
            (0..41).map(|i| (i as f32 * 0.37).sin() * 0.4).collect(),
            (0..41).map(|i| -1.2 + 1e-7 * i as f32).collect(),
            (0..41)
                .map(|i| match i % 5 {
                    0 => f32::NAN,
                    1 => -0.0,
                    2 => f32::MAX,
                    3 => 1e-40,
                    _ => f32::NEG_INFINITY,
                })
                .collect(),
        ];
        for (log_ns, texts) in [
            (0_u64, ["g = 0.000", "0"]),
            (
                1_234_567_891_011,
                ["mode 2: 411.58 Hz, σ = -0.000 1/s", "2"],
            ),
            (
                u64::MAX,
                ["quote \" backslash \\ tab \t nl \n ctl \u{1}", "x"],
            ),
        ] {
            let mut ours = Vec::new();
            BeamJson::begin_update(&mut ours);
            let mut entities = Vec::new();
            for (slot, z) in zs.iter().enumerate() {
                let rgb = mode_rgb[slot];
                let label_z = f64::from(z[40]);
                let entity = LineEntity {
                    log_ns,
                    id: &format!("mode_{slot}"),
                    metadata_key: "mode",
                    metadata_value: texts[1],
                    thickness_px: 2.0 + slot as f64 * 0.7,
                    color: beam.mode_color(slot + 1),
                    label_z,
                    text: texts[0],
                };
                if slot > 0 {
                    ours.push(b',');
                }
                beam.entity(&mut ours, &entity, z.iter().copied());
                let points = x_m
                    .iter()
                    .zip(z)
                    .map(|(&x, &z)| Point3 {
                        x: x as f32,
                        y: 0.0,
                        z,
                    })
                    .collect();
                entities.push(SceneEntity::new(
                    log_ns,
                    entity.id.to_owned(),
                    vec![LineStrip::new(points, Color::rgb(rgb), entity.thickness_px)],
                    vec![TextPrimitive {
                        pose: Pose::at(8.0 * 1.02, 0.0, label_z),
                        billboard: true,
                        font_size: 12.0,
                        scale_invariant: true,
                        color: Color::rgb(rgb),
                        text: texts[0].to_owned(),
                    }],
                    vec![KeyValuePair {
                        key: "mode",
                        value: texts[1].to_owned(),
                    }],
                ));
            }
            BeamJson::end_update(&mut ours);
            assert_eq!(text(ours), serde(&SceneUpdate::new(entities)));
        }
        assert_eq!(beam.deflection_color(), serde(&Color::rgb([255, 140, 0])));
        assert_eq!(beam.mode_color(4), beam.mode_color(1));
    }

    fn mode(m: usize, values: &[f64]) -> TrackedMode {
        let at = |i: usize| values[(m + i) % values.len()];
        TrackedMode {
            mode: m,
            kind: if m == 0 {
                ModeKind::Rigid
            } else {
                ModeKind::Elastic
            },
            diagonal_hz: at(0),
            undamped_hz: at(1),
            frequency_hz: at(2),
            growth_rate_1_s: at(3),
            damping_ratio: at(4),
            match_quality: at(5),
            shape: nalgebra::DVector::from_element(2, C64::new(1.0, 0.0)),
        }
    }

    #[test]
    fn modes_message_is_what_serde_writes() {
        for n in [0, 1, 6] {
            let modes: Vec<TrackedMode> = (0..n).map(|m| mode(m, &F64S)).collect();
            let message = ModesMsg {
                t_s: F64S[n % F64S.len()],
                index: u64::MAX - n as u64,
                mach: F64S[(n + 3) % F64S.len()],
                speed_m_s: F64S[(n + 11) % F64S.len()],
                modes: &modes,
                k_diagonal: &F64S[..n.min(F64S.len())],
                m_diagonal: &F64S,
            };
            let mut ours = Vec::new();
            super::modes(&mut ours, &message);
            assert_eq!(text(ours), serde(&message));
        }
    }

    #[test]
    fn flight_state_response_temperature_are_what_serde_writes() {
        let names: Vec<String> = vec!["ab".into(), "é \"q\"".into()];
        for (n, values) in [
            (0, &F64S[..0]),
            (1, &F64S[..1]),
            (2, &F64S[3..5]),
            (3, &F64S[5..8]),
        ] {
            let flight = trajectory::FlightState {
                t_s: F64S[(n + 12) % F64S.len()],
                speed_m_s: F64S[n + 1],
                accel_m_s2: F64S[n + 2],
                mach: F64S[n + 3],
                altitude_m: F64S[n + 4],
                distance_m: F64S[n + 5],
                speed_of_sound_m_s: F64S[n + 6],
                fuel_kg_m: values.to_vec(),
                thermal_weights: F64S[n..].to_vec(),
                walls: Vec::new(),
            };
            let stats = TemperatureStats {
                min_k: F64S[n + 7],
                mean_k: F64S[n + 8],
                max_k: F64S[n + 9],
            };
            let sample = ResponseSample {
                t_s: F64S[n],
                index: n as u64 * 1000,
                flight: &flight,
                q: &[],
                q_dot: &[],
                log_growth: 0.0,
                growth_rate_1_s: 0.0,
                worst_case_log_growth: None,
                temperature_k: &[],
                loads: structure::terms::LoadScalars {
                    thrust_n: F64S[n + 10],
                    dynamic_pressure_pa: (n % 2 == 1).then_some(F64S[n + 1]),
                    q_over_beta_pa: None,
                },
            };
            let state = FlightStateMsg {
                t_s: F64S[n],
                index: n as u64 * 1000,
                speed_m_s: F64S[n + 1],
                accel_m_s2: F64S[n + 2],
                mach: F64S[n + 3],
                altitude_m: F64S[n + 4],
                distance_m: F64S[n + 5],
                speed_of_sound_m_s: F64S[n + 6],
                // Three values but two names: the third is `region_2`.
                fuel_kg_m: NamedValues {
                    names: &names,
                    values,
                },
                temperature_min_k: F64S[n + 7],
                temperature_mean_k: F64S[n + 8],
                temperature_max_k: F64S[n + 9],
                thermal_weights: &F64S[n..],
                thrust_n: F64S[n + 10],
                dynamic_pressure_pa: (n % 2 == 1).then_some(F64S[n + 1]),
            };
            let mut ours = Vec::new();
            flight_state(&mut ours, &sample, &stats, &names);
            assert_eq!(text(ours), serde(&state));

            let message = ResponseMsg {
                t_s: F64S[n + 2],
                index: n as u64,
                log_growth: F64S[n + 10],
                growth_rate_1_s: F64S[n + 9],
                worst_case_log_growth: (n % 2 == 0).then_some(F64S[n + 8]),
                q: values,
                q_dot: &F64S[n..],
            };
            let mut ours = Vec::new();
            response(&mut ours, &message);
            assert_eq!(text(ours), serde(&message));

            let message = TemperatureMsg {
                t_s: F64S[n + 4],
                index: n as u64 + 7,
                x_m: &F64S[n..],
                temperature_k: values,
            };
            let mut ours = Vec::new();
            temperature(&mut ours, &message, &stations(message.x_m));
            assert_eq!(text(ours), serde(&message));
        }
    }
}
