//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong while reading, validating or integrating a flight.
///
/// Each variant names the file, the key path (`flight.schedule[2].until_s`) or the table line,
/// the offending value and what was expected, so the message alone locates the problem.
#[derive(thiserror::Error, Debug)]
pub enum TrajectoryError {
    /// The `[flight]` table does not deserialize (unknown key, wrong type, missing key).
    #[error("{}: cannot read the [flight] table: {message}", file.display())]
    Parse {
        /// The scenario file.
        file: PathBuf,
        /// The deserializer's message (names the key and the line).
        message: String,
    },
    /// A scenario value is out of range or inconsistent with another one.
    #[error("{}: `{key}` = {value}: expected {expected}", file.display())]
    InvalidValue {
        /// The scenario file.
        file: PathBuf,
        /// The key path, e.g. `flight.schedule[2].until_s`.
        key: String,
        /// The value found, as written.
        value: String,
        /// What the key allows.
        expected: String,
    },
    /// A thermal table named by the scenario cannot be read.
    #[error("{}: cannot read the thermal table `{}` named by `{key}`: {cause}", scenario.display(), file.display())]
    TableRead {
        /// The scenario file naming the table.
        scenario: PathBuf,
        /// The key path naming the table, e.g. `flight.thermal.stations[0].file`.
        key: String,
        /// The table file (resolved path).
        file: PathBuf,
        /// The I/O error (in the message, not chained, so it is said once).
        cause: std::io::Error,
    },
    /// A line of a thermal table is malformed.
    #[error("{}, line {line}: found {found}; expected {expected}", file.display())]
    TableRow {
        /// The table file.
        file: PathBuf,
        /// 1-based line number in the file (comment lines count).
        line: usize,
        /// What was found (the cell value and its column).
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
    #[error("{}: `flight.end.mach` = {mach}: the flight never reaches it ({reason})", file.display())]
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
        "flight state asked for at t = {t_s} s: expected a time in [{from_s}, {to_s}] s (the flight's end, or history already dropped by forget_before)"
    )]
    TimeOutOfRange {
        /// The time asked for.
        t_s: f64,
        /// Earliest time still available.
        from_s: f64,
        /// End of the flight.
        to_s: f64,
    },
    /// The ODE solver gave up.
    #[error("trajectory integration failed in the step starting at t = {t_s} s: {message}")]
    Integration {
        /// Start of the chunk that failed.
        t_s: f64,
        /// The solver's message.
        message: String,
    },
}
