//! Sampling options and the integer clock shared by both recorders.

use crate::RecorderError;
use serde::{Deserialize, Serialize};

/// How densely the recorders sample the flight loop.
///
/// The loop hands every output sample (at [`structure::observer::RunContext::response_rate_hz`])
/// and every tracking instant (at [`structure::observer::RunContext::tracking_rate_hz`]) to the
/// observers; a recorder keeps the samples whose integer index is a multiple of the stride
/// `max(1, round(source_rate / rate))`, so the recorded rate is `source_rate / stride` (never
/// above the source rate). Deserialisable so that a scenario's `[analysis]` table can embed it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecorderOptions {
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

impl Default for RecorderOptions {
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

impl RecorderOptions {
    /// Checks every rate and count.
    pub fn validate(&self) -> Result<(), RecorderError> {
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
                return Err(RecorderError::InvalidOption {
                    name,
                    value,
                    reason: "must be positive and finite",
                });
            }
        }
        if self.beam_points < 2 {
            return Err(RecorderError::InvalidOption {
                name: "beam_points",
                value: self.beam_points as f64,
                reason: "a line needs at least 2 points",
            });
        }
        if self.batch_rows == 0 {
            return Err(RecorderError::InvalidOption {
                name: "batch_rows",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}

/// Keeps every `stride`-th sample of a stream with an integer index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Decimator {
    stride: u64,
}

impl Decimator {
    /// From the rate the samples arrive at to the rate wanted.
    pub(crate) fn new(source_rate_hz: f64, wanted_rate_hz: Option<f64>) -> Self {
        let stride = match wanted_rate_hz {
            Some(wanted) if source_rate_hz.is_finite() && source_rate_hz > 0.0 => {
                (source_rate_hz / wanted).round().max(1.0) as u64
            }
            _ => 1,
        };
        Self { stride }
    }

    /// Every how many samples one is kept.
    pub(crate) fn stride(self) -> u64 {
        self.stride
    }

    /// Whether sample `index` is kept.
    pub(crate) fn keeps(self, index: u64) -> bool {
        index.is_multiple_of(self.stride)
    }
}

/// Simulation time of sample `index` of a stream at `rate_hz`, in integer nanoseconds.
///
/// Exact integer arithmetic when 10⁹/rate is an integer (1 kHz, 200 Hz, ...); otherwise one
/// rounding of index·10⁹/rate (never an accumulated sum).
pub(crate) fn index_to_ns(index: u64, rate_hz: f64) -> u64 {
    const NS: f64 = 1e9;
    let period_ns = NS / rate_hz;
    if rate_hz.fract() == 0.0 && period_ns.fract() == 0.0 && period_ns >= 1.0 {
        index.saturating_mul(period_ns as u64)
    } else {
        ((index as f64) * NS / rate_hz).round() as u64
    }
}

/// A time in seconds (an event time) as integer nanoseconds, clamped at 0.
pub(crate) fn seconds_to_ns(t_s: f64) -> u64 {
    if t_s.is_finite() && t_s > 0.0 {
        (t_s * 1e9).round() as u64
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_clock_is_exact() {
        assert_eq!(index_to_ns(0, 1000.0), 0);
        assert_eq!(index_to_ns(1, 1000.0), 1_000_000);
        assert_eq!(index_to_ns(123_456_789, 1000.0), 123_456_789_000_000);
        // 3 Hz: 10⁹/3 is not an integer; one rounding.
        assert_eq!(index_to_ns(1, 3.0), 333_333_333);
        assert_eq!(index_to_ns(3, 3.0), 1_000_000_000);
    }

    #[test]
    fn decimation_by_index() {
        let keep_every_ten = Decimator::new(10_000.0, Some(1000.0));
        assert!(keep_every_ten.keeps(0) && keep_every_ten.keeps(10) && !keep_every_ten.keeps(5));
        // Asking for more than the source gives every sample.
        let every = Decimator::new(100.0, Some(1000.0));
        assert!((0..5).all(|i| every.keeps(i)));
        assert!(Decimator::new(100.0, None).keeps(7));
    }

    #[test]
    fn defaults_are_valid_and_bad_rates_rejected() {
        assert!(RecorderOptions::default().validate().is_ok());
        let bad = RecorderOptions {
            beam_rate_hz: 0.0,
            ..RecorderOptions::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(RecorderError::InvalidOption {
                name: "beam_rate_hz",
                ..
            })
        ));
    }
}
