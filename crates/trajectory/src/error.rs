//! The crate's one error type, [`TrajectoryError`]; [`InputError`], the input errors that every
//! crate's error type wraps; [`compact`], how the messages write numbers.

use std::path::{Path, PathBuf};

/// A number as a message shows it: at most 12 significant digits (`0.206`, not
/// `0.20600000000000002`), and in e-notation outside [1e-4, 1e6) (`1e300`, not 301 digits).
pub fn compact(value: f64) -> String {
    let magnitude = value.abs();
    if !value.is_finite() || magnitude == 0.0 {
        return format!("{value}");
    }
    if !(1e-4..1e6).contains(&magnitude) {
        let shortest = format!("{value:e}");
        let rounded = format!("{value:.11e}");
        let (mantissa, exponent) = rounded.split_once('e').unwrap_or((&rounded, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        let rounded = format!("{mantissa}e{exponent}");
        return if rounded.len() < shortest.len() {
            rounded
        } else {
            shortest
        };
    }
    let decimals = usize::try_from(11 - magnitude.log10().floor() as i32).unwrap_or(0);
    let text = format!("{value:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

/// A file that does not parse, or one of its keys holding a value out of range: the input errors
/// of every file the crates read (a scenario, its `[flight]` table, a vehicle file), written once
/// here, in the lowest crate, and wrapped by each crate's error type
/// (`TrajectoryError::Input`, `structure::StructureError::Input`, `scenario::ScenarioError::Input`)
/// so that the same failure is said in the same words whichever crate finds it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum InputError {
    /// The file does not deserialize: TOML syntax, an unknown key, a wrong type, a missing key
    /// (the parser's message names the key, the line and the column).
    #[error("{}: {message}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// A key's value out of its range or inconsistent with another key.
    #[error("{}: `{key}` = {value}: expected {expected}", file.display())]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The key path, e.g. `flight.schedule[2].until_s`, `segment[1].section.wall_m`.
        key: String,
        /// The value found, as written (a number compactly, [`compact`]).
        value: String,
        /// What the key allows, said after "expected": `a finite value in [1, 10000] m/s`.
        expected: String,
    },
}

impl InputError {
    /// `file` does not parse; `message` is the parser's.
    pub fn parse(file: &Path, message: impl std::fmt::Display) -> Self {
        Self::Parse {
            file: file.to_path_buf(),
            message: message.to_string(),
        }
    }

    /// `key` of `file` holds `value` (written compactly when it is a number), and `expected`
    /// says what it allows.
    pub fn invalid(
        file: &Path,
        key: impl Into<String>,
        value: impl std::fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        let text = value.to_string();
        Self::Invalid {
            file: file.to_path_buf(),
            key: key.into(),
            value: text.parse::<f64>().map_or(text, compact),
            expected: expected.into(),
        }
    }
}

/// Everything that can go wrong while reading, validating or integrating a flight.
///
/// Each variant names the file, the key path (`flight.schedule[2].until_s`) or the table line,
/// the offending value and what was expected, so the message alone locates the problem.
#[derive(thiserror::Error, Debug)]
pub enum TrajectoryError {
    /// The `[flight]` table does not deserialize, or one of its values is out of range or
    /// inconsistent with another one.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A CSV table named by the scenario (a thermal table, a trajectory) cannot be read.
    #[error("{}: cannot read the table `{}` named by `{key}`: {cause}", scenario.display(), file.display())]
    TableRead {
        /// The scenario file naming the table.
        scenario: PathBuf,
        /// The key path naming the table, e.g. `flight.thermal.stations[0].file`,
        /// `flight.trajectory.file`.
        key: String,
        /// The table file (resolved path).
        file: PathBuf,
        /// The I/O error, in the message and as `source()` (the CLI says it once).
        #[source]
        cause: std::io::Error,
    },
    /// A file given directly, not by a scenario (a trajectory of
    /// [`crate::MeasuredTrajectory::read`]), cannot be read.
    #[error("cannot read `{}`: {cause}", file.display())]
    FileRead {
        /// The file.
        file: PathBuf,
        /// The I/O error, in the message and as `source()` (the CLI says it once).
        #[source]
        cause: std::io::Error,
    },
    /// A line of a CSV table (a thermal table, a trajectory) is malformed or out of range.
    #[error("{}, line {line}: found {found}; expected {expected}", file.display())]
    TableRow {
        /// The table file.
        file: PathBuf,
        /// 1-based line number in the file (comment lines count).
        line: usize,
        /// What was found (the column and the value, or the rows an interval joins).
        found: String,
        /// What the format requires.
        expected: String,
    },
    /// An altitude outside the range of [`crate::us76`].
    #[error(
        "altitude {altitude_m} m is outside the range of the US Standard Atmosphere 1976 model: expected {min_m} m to {max_m} m (geometric)"
    )]
    AltitudeOutOfRange {
        /// The geometric altitude asked for.
        altitude_m: f64,
        /// Lowest altitude supported.
        min_m: f64,
        /// Highest altitude supported.
        max_m: f64,
    },
    /// `end = { mach = … }` is never reached by the acceleration schedule.
    #[error("{}: `flight.end.mach` = {}: the flight never reaches it ({reason})", file.display(), compact(*mach))]
    EndMachNotReached {
        /// The scenario file.
        file: PathBuf,
        /// The end Mach number asked for.
        mach: f64,
        /// Why (Mach where the schedule stops accelerating, or the time limit).
        reason: String,
    },
    /// A flight state was asked for outside the time span still available.
    #[error(
        "flight state asked for at t = {} s: expected a time in [{}, {}] s (the flight's end, or history already dropped by forget_before)",
        compact(*t_s),
        compact(*from_s),
        compact(*to_s)
    )]
    TimeOutOfRange {
        /// The time asked for.
        t_s: f64,
        /// Earliest time still available.
        from_s: f64,
        /// End of the flight.
        to_s: f64,
    },
    /// The heating of one surface station failed during the flight.
    #[error("t = {} s, surface station x = {} m ({side}): {source}", compact(*t_s), compact(*x_m))]
    StationHeating {
        /// Time (s).
        t_s: f64,
        /// The station's position (m).
        x_m: f64,
        /// `windward` or `leeward`.
        side: &'static str,
        /// What failed.
        source: Box<TrajectoryError>,
    },
    /// An aerothermal input is out of range (a running length, an inclination, a thickness, a
    /// property table, …).
    #[error("aerothermal input `{quantity}` = {}: expected {expected}", compact(*value))]
    InvalidAerothermal {
        /// What the value is, e.g. `running_length_m`.
        quantity: &'static str,
        /// The value found.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
    /// A compression steeper than the attached oblique shock allows at this Mach number.
    #[error(
        "the oblique shock detaches at Mach {} and inclination {}°: the maximum deflection of an attached shock is {}° (choose DetachedShockPolicy::NormalShock to use the normal-shock state)",
        compact(*mach),
        compact(*inclination_deg),
        compact(*max_deflection_deg)
    )]
    DetachedShock {
        /// Free-stream Mach number.
        mach: f64,
        /// Surface inclination to the free stream (°).
        inclination_deg: f64,
        /// Maximum deflection of an attached shock at this Mach number (°).
        max_deflection_deg: f64,
    },
    /// An expansion turning the flow beyond the Prandtl–Meyer limit (expansion to vacuum).
    #[error(
        "a Prandtl–Meyer expansion by {}° from Mach {} (ν = {}°) exceeds the limit ν_max = {}° (expansion to vacuum)",
        compact(-*inclination_deg),
        compact(*mach),
        compact(*prandtl_meyer_deg),
        compact(*limit_deg)
    )]
    ExpansionBeyondVacuum {
        /// Free-stream Mach number.
        mach: f64,
        /// Surface inclination to the free stream (°, negative).
        inclination_deg: f64,
        /// Prandtl–Meyer angle ν(M∞) of the free stream (°).
        prandtl_meyer_deg: f64,
        /// ν_max = 90°(√6 − 1) for γ = 1.4 (°).
        limit_deg: f64,
    },
    /// A material name that the built-in library does not hold.
    #[error("unknown material `{name}`: expected one of {known}")]
    UnknownMaterial {
        /// The name asked for.
        name: String,
        /// The names the library holds, comma-separated.
        known: String,
    },
    /// The ODE solver gave up.
    #[error("trajectory integration failed in the step starting at t = {} s: {message}", compact(*t_s))]
    Integration {
        /// Start of the chunk that failed.
        t_s: f64,
        /// The solver's message.
        message: String,
    },
}

#[cfg(test)]
mod tests {
    use super::compact;

    #[test]
    fn numbers_in_messages_are_short() {
        for (value, text) in [
            (1e300, "1e300"),
            (-1e300, "-1e300"),
            (0.20600000000000002, "0.206"),
            (100000.0, "100000"),
            (1e6, "1e6"),
            (1.5e-7, "1.5e-7"),
            (0.1 + 0.2, "0.3"),
            (2.0 / 3.0, "0.666666666667"),
            (1.0 / 3.0 * 1e-9, "3.33333333333e-10"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
            (5.346, "5.346"),
        ] {
            assert_eq!(compact(value), text, "{value:?}");
        }
    }
}
