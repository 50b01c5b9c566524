//! The integer clock shared by both recorders: decimation of the loop's samples by index.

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
}
