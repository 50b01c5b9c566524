//! `[analysis]` as written: the time loop's settings (the structure's [`AnalysisConfig`]) and,
//! in `[analysis.recording]`, the recorders' sampling options ([`RecordingOptions`]), both read
//! in the one parse of the scenario file.
//!
//! The structure's type knows only the time loop's keys. While its derived `Deserialize` walks
//! the `[analysis]` map, [`Split`] hands it every key but `recording`, whose value it reads as
//! the recorders' options from the same map. So each table is parsed once, by its own type, and
//! the parser's messages keep their line and column: an unknown key, a wrong type, in either
//! table. An unknown `[analysis]` key lists `recording` among the keys allowed.

use crate::{RecordingOptions, ScenarioError};
use serde::de::value::{MapAccessDeserializer, StrDeserializer};
use serde::de::{self, DeserializeSeed, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::path::Path;
use std::sync::OnceLock;
use structure::simulation::AnalysisConfig;
use trajectory::InputError;

/// The key of the recorders' table inside `[analysis]`.
const RECORDING: &str = "recording";

/// `[analysis]`: the time loop's settings and the recorders' sampling options.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Analysis {
    /// Every key of `[analysis]` but `recording`: what `structure::simulation::Simulation` runs
    /// with.
    pub time_loop: AnalysisConfig,
    /// `[analysis.recording]`: what the recorders take.
    pub recording: RecordingOptions,
}

impl Analysis {
    /// Range checks of both tables, the time loop's first; `file` names the scenario in
    /// messages.
    pub fn validate(&self, file: &Path) -> Result<(), ScenarioError> {
        self.time_loop.validate(file)?;
        self.recording.validate().map_err(|e| {
            InputError::invalid(
                file,
                format!("analysis.{RECORDING}.{}", e.name),
                e.value,
                e.expected,
            )
        })?;
        Ok(())
    }
}

/// Written as the time loop's settings alone: the document of defaults that key paths resolve
/// against (`keys::BaseScenario`) holds what a run computes with, not how it is recorded.
impl Serialize for Analysis {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.time_loop.serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Analysis {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_map(AnalysisVisitor)
    }
}

/// Reads the `[analysis]` map: the time loop's settings through [`Split`], the recorders' table
/// (default when absent) on the side.
struct AnalysisVisitor;

impl<'de> Visitor<'de> for AnalysisVisitor {
    type Value = Analysis;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("struct AnalysisConfig")
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Analysis, A::Error> {
        let mut recording = None;
        let time_loop = AnalysisConfig::deserialize(MapAccessDeserializer::new(Split {
            map,
            recording: &mut recording,
        }))?;
        Ok(Analysis {
            time_loop,
            recording: recording.unwrap_or_default(),
        })
    }
}

/// The `[analysis]` map less its `recording` entry, whose value goes to `recording`.
struct Split<'a, A> {
    map: A,
    recording: &'a mut Option<RecordingOptions>,
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for Split<'_, A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        let mut seed = seed;
        loop {
            match self.map.next_key_seed(KeySeed(seed))? {
                None => return Ok(None),
                Some(Key::Other(key)) => return Ok(Some(key)),
                Some(Key::Recording(unused)) => {
                    *self.recording = Some(self.map.next_value()?);
                    seed = unused;
                }
            }
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, A::Error> {
        self.map.next_value_seed(seed)
    }
}

/// A key of `[analysis]`: the time loop's (as its seed read it), or `recording` (the seed given
/// back, unused).
enum Key<V, S> {
    Other(V),
    Recording(S),
}

/// Reads one key: `recording` is kept apart, any other goes to the time loop's seed `S`, inside
/// the parser's own key read, so its errors carry the key's line and column.
struct KeySeed<S>(S);

impl<'de, S: DeserializeSeed<'de>> DeserializeSeed<'de> for KeySeed<S> {
    type Value = Key<S::Value, S>;

    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<Self::Value, D::Error> {
        deserializer.deserialize_str(self)
    }
}

impl<'de, S: DeserializeSeed<'de>> Visitor<'de> for KeySeed<S> {
    type Value = Key<S::Value, S>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a key of [analysis]")
    }

    fn visit_str<E: de::Error>(self, key: &str) -> Result<Self::Value, E> {
        if key == RECORDING {
            return Ok(Key::Recording(self.0));
        }
        self.0
            .deserialize(StrDeserializer::<KeyError>::new(key))
            .map(Key::Other)
            .map_err(|e| match e {
                KeyError::Unknown(keys) => E::unknown_field(key, with_recording(keys)),
                KeyError::Other(message) => E::custom(message),
            })
    }
}

/// What the time loop's seed said of a key: unknown (with the keys it knows), or else.
#[derive(Debug)]
enum KeyError {
    Unknown(&'static [&'static str]),
    Other(String),
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unknown(keys) => write!(f, "unknown key, expected one of {keys:?}"),
            Self::Other(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for KeyError {}

impl de::Error for KeyError {
    fn custom<T: fmt::Display>(message: T) -> Self {
        Self::Other(message.to_string())
    }

    fn unknown_field(_key: &str, expected: &'static [&'static str]) -> Self {
        Self::Unknown(expected)
    }
}

/// `keys` (the time loop's, the only list this is given) and `recording` after them: the keys
/// `[analysis]` allows.
fn with_recording(keys: &'static [&'static str]) -> &'static [&'static str] {
    static ALLOWED: OnceLock<Vec<&'static str>> = OnceLock::new();
    ALLOWED.get_or_init(|| keys.iter().copied().chain([RECORDING]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `[analysis]` table of `text`, or the parser's message.
    fn parse(text: &str) -> Result<Analysis, String> {
        #[derive(Deserialize)]
        struct Document {
            analysis: Analysis,
        }
        toml::from_str::<Document>(text)
            .map(|d| d.analysis)
            .map_err(|e| e.to_string())
    }

    /// Guards against the recorders' table dropped or defaulted while the time loop's keys are
    /// read, or a time-loop key lost beside it, in either way of writing the table.
    #[test]
    fn both_tables_arrive_from_one_parse() {
        for text in [
            "[analysis]\nmodes = 9\n[analysis.recording]\nbeam_points = 7\n",
            "[analysis]\nrecording = { beam_points = 7 }\nmodes = 9\n",
            "analysis = { recording = { beam_points = 7 }, modes = 9 }\n",
        ] {
            let analysis = parse(text).expect(text);
            assert_eq!(analysis.time_loop.modes, 9, "{text}");
            assert_eq!(analysis.recording.beam_points, 7, "{text}");
            assert_eq!(
                analysis.recording,
                RecordingOptions {
                    beam_points: 7,
                    ..RecordingOptions::default()
                },
                "{text}"
            );
        }
        let defaults = parse("[analysis]\nmodes = 9\n").expect("no recording table");
        assert_eq!(defaults.recording, RecordingOptions::default());
    }

    /// Guards against an unknown key of `[analysis]` reported without its line, or without
    /// `recording` among the keys allowed; and a bad key of `[analysis.recording]` reported
    /// without its line.
    #[test]
    fn unknown_keys_are_named_with_their_line_and_the_keys_allowed() {
        let err = parse("[analysis]\nmodes = 6\nmodez = 6\n").expect_err("modez");
        assert!(err.contains("line 3, column 1"), "{err}");
        assert!(
            err.contains("unknown field `modez`, expected one of `modes`, `integrator`"),
            "{err}"
        );
        assert!(err.contains("`worst_case`, `recording`\n"), "{err}");
        let err =
            parse("[analysis]\nmodes = 6\n[analysis.recording]\n\nfoo = 1\n").expect_err("foo");
        assert!(err.contains("line 5, column 1"), "{err}");
        assert!(
            err.contains("unknown field `foo`, expected one of `response_rate_hz`"),
            "{err}"
        );
        let err = parse("[analysis]\nrecording = 5\n").expect_err("not a table");
        assert!(err.contains("line 2, column 13"), "{err}");
        assert!(err.contains("expected struct RecordingOptions"), "{err}");
    }
}
