//! `[analysis.recording]`: how densely the recorders sample the flight loop.
//!
//! The scenario crate reads this table beside the time loop's `[analysis]` keys
//! ([`crate::Analysis`]; the time loop in `structure` does not need it); the recorders take it
//! typed.

use serde::{Deserialize, Serialize};

/// A recording option out of its range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvalidRecordingOption {
    /// Option name, as in [`RecordingOptions`].
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// What the option allows, said after "expected".
    pub expected: &'static str,
}

/// How densely the recorders sample the flight loop.
///
/// The loop hands every output sample (at `RunContext::response_rate_hz`)
/// and every tracking instant (at `RunContext::tracking_rate_hz`) to the
/// observers; a recorder keeps the samples whose integer index is a multiple of the stride
/// `max(1, round(source_rate / rate))`, so the recorded rate is `source_rate / stride` (never
/// above the source rate). Read from a scenario's `[analysis.recording]` table as
/// [`crate::Analysis::recording`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordingOptions {
    /// Rate of `/flight/state` and `/response` (Hz). Default 1000.
    pub response_rate_hz: f64,
    /// Rate of the deflected centre line `/beam` (Hz). Default 1000.
    pub beam_rate_hz: f64,
    /// Rate of `/modes` and of the drawn mode shapes (Hz); `None` = every tracking instant.
    pub modes_rate_hz: Option<f64>,
    /// Rate of the temperature field T(x) `/flight/temperature` (Hz). Default 100.
    pub temperature_rate_hz: f64,
    /// Points along x of every drawn line (deflection, mode shapes). Default 41.
    pub beam_points: usize,
    /// Number of tracked mode shapes drawn beside the deflection. Default 3.
    pub shapes: usize,
    /// MCAP only: close the current chunk and flush the file every this many seconds of
    /// simulation time, so that a killed run leaves a readable file. Default 1.
    pub flush_interval_s: f64,
    /// Rerun only: rows buffered per entity before one `send_columns` call. Default 1000.
    pub batch_rows: usize,
}

impl Default for RecordingOptions {
    fn default() -> Self {
        Self {
            response_rate_hz: 1000.0,
            beam_rate_hz: 1000.0,
            modes_rate_hz: None,
            temperature_rate_hz: 100.0,
            beam_points: 41,
            shapes: 3,
            flush_interval_s: 1.0,
            batch_rows: 1000,
        }
    }
}

impl RecordingOptions {
    /// Checks every rate and count.
    pub fn validate(&self) -> Result<(), InvalidRecordingOption> {
        let rates = [
            ("response_rate_hz", self.response_rate_hz),
            ("beam_rate_hz", self.beam_rate_hz),
            ("temperature_rate_hz", self.temperature_rate_hz),
            ("flush_interval_s", self.flush_interval_s),
        ];
        for (name, value) in rates
            .into_iter()
            .chain(self.modes_rate_hz.map(|r| ("modes_rate_hz", r)))
        {
            if !(value.is_finite() && value > 0.0) {
                return Err(InvalidRecordingOption {
                    name,
                    value,
                    expected: "a positive finite number",
                });
            }
        }
        if self.beam_points < 2 {
            return Err(InvalidRecordingOption {
                name: "beam_points",
                value: self.beam_points as f64,
                expected: "at least 2 (the points of a line)",
            });
        }
        if self.batch_rows == 0 {
            return Err(InvalidRecordingOption {
                name: "batch_rows",
                value: 0.0,
                expected: "at least 1",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_rates_rejected() {
        assert!(RecordingOptions::default().validate().is_ok());
        let bad = RecordingOptions {
            beam_rate_hz: 0.0,
            ..RecordingOptions::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(InvalidRecordingOption {
                name: "beam_rate_hz",
                ..
            })
        ));
    }
}
