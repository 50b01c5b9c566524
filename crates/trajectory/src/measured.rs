//! Measured trajectories: a flight's speed (or Mach) and altitude over time as measured, read
//! from a CSV table `t_s,mach,altitude_m` or `t_s,speed_m_s,altitude_m`.
//!
//! # Interpretation
//!
//! Rows i = 0 … n−1 (n ≥ 2) at times 0 = t₀ < t₁ < … < t_{n−1}, speeds vᵢ, altitudes hᵢ:
//!
//! - v is linear in time between rows: v(t) = vᵢ + aᵢ·(t − tᵢ) on [tᵢ, tᵢ₊₁), so the
//!   acceleration is piecewise constant, the slope of each interval,
//!   aᵢ = (vᵢ₊₁ − vᵢ)/(tᵢ₊₁ − tᵢ), and v̇ = a(t) integrated from v₀ gives vᵢ back at every row;
//! - h is linear in time between rows;
//! - a Mach column gives vᵢ = Maᵢ·a_US76(hᵢ), the speed of sound of the US Standard
//!   Atmosphere 1976 ([`crate::us76`]) at the row's altitude; a speed column gives
//!   Maᵢ = vᵢ / a_US76(hᵢ). Between rows Ma(t) = v(t)/a_US76(h(t)) (not linear);
//! - after the last row a = 0, v and h are held; before t₀ = 0 there is no flight.
//!
//! # Table format
//!
//! As the thermal tables: `#` comment lines and blank lines anywhere, a header row
//! ([`TRAJECTORY_MACH_HEADER`] or [`TRAJECTORY_SPEED_HEADER`]), then one row per time. The
//! first row is at t_s = 0 (times count from launch: a recording that starts later must be
//! shifted, so that the times shown by every output are the file's), times increase strictly
//! and stay within [`MAX_FLIGHT_S`]; altitudes within the US76 range; speeds within
//! [0, [`MAX_INITIAL_SPEED_M_S`]] and the slope of every interval within ±[`MAX_ACCEL_M_S2`],
//! the limits of the scenario's own keys (`initial_speed_m_s`, `accel_m_s2`).

use std::path::{Path, PathBuf};

use crate::config::{MAX_ACCEL_M_S2, MAX_FLIGHT_S, MAX_INITIAL_SPEED_M_S};
use crate::csv::{read_regular_file, read_rows, row_error};
use crate::error::compact;
use crate::integrator::{MERGE_REL, merge_tol};
use crate::thermal::interval;
use crate::{TrajectoryError, us76};

/// Header row of a trajectory given in Mach numbers.
pub const TRAJECTORY_MACH_HEADER: &str = "t_s,mach,altitude_m";
/// Header row of a trajectory given in speeds (m/s).
pub const TRAJECTORY_SPEED_HEADER: &str = "t_s,speed_m_s,altitude_m";

/// Which column of the table gave the speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpeedColumn {
    /// `mach`: the speeds are Ma·a_US76(h).
    Mach,
    /// `speed_m_s`: the speeds as written.
    Speed,
}

impl SpeedColumn {
    /// The column's name in the header.
    pub fn name(self) -> &'static str {
        match self {
            SpeedColumn::Mach => "mach",
            SpeedColumn::Speed => "speed_m_s",
        }
    }
}

/// A measured trajectory, validated (see the [module](self) for the interpretation).
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredTrajectory {
    source: PathBuf,
    speed_column: SpeedColumn,
    t_s: Vec<f64>,
    speed_m_s: Vec<f64>,
    mach: Vec<f64>,
    altitude_m: Vec<f64>,
    /// aᵢ, one per interval.
    accel_m_s2: Vec<f64>,
}

impl MeasuredTrajectory {
    /// Reads and checks a table (format in the [module](self) documentation). `source` names
    /// the table in error messages: each names it, the line (comment lines count), the column
    /// and value found, and the range allowed.
    pub fn from_csv_text(source: &Path, text: &str) -> Result<MeasuredTrajectory, TrajectoryError> {
        let columns = [SpeedColumn::Mach, SpeedColumn::Speed];
        let (mut t_s, mut speed_m_s, mut mach, mut altitude_m) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut accel_m_s2 = Vec::new();
        let mut previous_line = 0;
        let headers = [TRAJECTORY_MACH_HEADER, TRAJECTORY_SPEED_HEADER];
        let shape = read_rows(source, text, &headers, |header, line, [t, given, h]| {
            let speed_column = columns[header];
            let error = |found: String, expected: String| row_error(source, line, found, expected);
            match t_s.last() {
                None if t != 0.0 => {
                    return Err(error(
                        format!("t_s = {t} in the first row"),
                        "the first row at t_s = 0 (times count from launch: subtract the first \
                         row's time from every row)"
                            .into(),
                    ));
                }
                Some(&previous) if t - previous <= merge_tol(t) => {
                    return Err(error(
                        format!("t_s = {t} after {previous}"),
                        format!(
                            "t_s strictly increasing, each row more than {MERGE_REL:e}·max(1 s, t_s) \
                             after the previous one"
                        ),
                    ));
                }
                _ if t > MAX_FLIGHT_S => {
                    return Err(error(
                        format!("t_s = {t}"),
                        format!("t_s in [0, {MAX_FLIGHT_S}] s (the longest flight)"),
                    ));
                }
                _ => {}
            }
            if !(us76::MIN_ALTITUDE_M..=us76::MAX_ALTITUDE_M).contains(&h) {
                return Err(error(
                    format!("altitude_m = {h}"),
                    format!(
                        "a geometric altitude in [{}, {}] m (the range of the US Standard \
                         Atmosphere 1976 model)",
                        us76::MIN_ALTITUDE_M,
                        us76::MAX_ALTITUDE_M
                    ),
                ));
            }
            let sound_m_s = us76::at_geometric_altitude_clamped(h).speed_of_sound_m_s;
            let (v, ma) = match speed_column {
                SpeedColumn::Mach => {
                    let max_mach = MAX_INITIAL_SPEED_M_S / sound_m_s;
                    if !(0.0..=max_mach).contains(&given) {
                        return Err(error(
                            format!("mach = {given}"),
                            format!(
                                "a Mach number in [0, {}] (speeds up to {MAX_INITIAL_SPEED_M_S} \
                                 m/s at the US76 speed of sound {} m/s of altitude_m = {h})",
                                compact(max_mach),
                                compact(sound_m_s)
                            ),
                        ));
                    }
                    (given * sound_m_s, given)
                }
                SpeedColumn::Speed => {
                    if !(0.0..=MAX_INITIAL_SPEED_M_S).contains(&given) {
                        return Err(error(
                            format!("speed_m_s = {given}"),
                            format!("a speed in [0, {MAX_INITIAL_SPEED_M_S}] m/s"),
                        ));
                    }
                    (given, given / sound_m_s)
                }
            };
            if let (Some(&t0), Some(&v0)) = (t_s.last(), speed_m_s.last()) {
                let a = (v - v0) / (t - t0);
                if !(-MAX_ACCEL_M_S2..=MAX_ACCEL_M_S2).contains(&a) {
                    return Err(error(
                        format!(
                            "an acceleration of {} m/s² (the slope of column {}) from line \
                             {previous_line} (t_s = {t0}, {} m/s) to line {line} (t_s = {t}, {} m/s)",
                            compact(a),
                            speed_column.name(),
                            compact(v0),
                            compact(v)
                        ),
                        format!(
                            "an acceleration in [-{MAX_ACCEL_M_S2}, {MAX_ACCEL_M_S2}] m/s² between \
                             consecutive rows"
                        ),
                    ));
                }
                accel_m_s2.push(a);
            }
            previous_line = line;
            t_s.push(t);
            speed_m_s.push(v);
            mach.push(ma);
            altitude_m.push(h);
            Ok(())
        })?;
        let speed_column = columns[shape.header];
        if t_s.len() < 2 {
            return Err(row_error(
                source,
                shape.last_line,
                format!("{} data rows", t_s.len()),
                "at least 2 rows (a trajectory spans an interval of time)",
            ));
        }
        Ok(MeasuredTrajectory {
            source: source.to_path_buf(),
            speed_column,
            t_s,
            speed_m_s,
            mach,
            altitude_m,
            accel_m_s2,
        })
    }

    /// Reads the table at `path` (a regular file only: see [`MeasuredTrajectory::from_csv_text`]
    /// for the checks), for a trajectory that is not part of a scenario.
    pub fn read(path: &Path) -> Result<MeasuredTrajectory, TrajectoryError> {
        let text = read_regular_file(path).map_err(|cause| TrajectoryError::FileRead {
            file: path.to_path_buf(),
            cause,
        })?;
        MeasuredTrajectory::from_csv_text(path, &text)
    }

    /// The table's name in messages (its file, or the scenario key of an inline table).
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// Which column gave the speed.
    pub fn speed_column(&self) -> SpeedColumn {
        self.speed_column
    }

    /// Row times tᵢ (s), t₀ = 0.
    pub fn t_s(&self) -> &[f64] {
        &self.t_s
    }

    /// Row speeds vᵢ (m/s): as written, or Maᵢ·a_US76(hᵢ).
    pub fn speed_m_s(&self) -> &[f64] {
        &self.speed_m_s
    }

    /// Row Mach numbers Maᵢ: as written, or vᵢ/a_US76(hᵢ).
    pub fn mach(&self) -> &[f64] {
        &self.mach
    }

    /// Row altitudes hᵢ (m, geometric).
    pub fn altitude_m(&self) -> &[f64] {
        &self.altitude_m
    }

    /// The acceleration of each interval, aᵢ = (vᵢ₊₁ − vᵢ)/(tᵢ₊₁ − tᵢ) (m/s²), one fewer than
    /// the rows.
    pub fn accel_m_s2(&self) -> &[f64] {
        &self.accel_m_s2
    }

    /// Time of the last row (s).
    pub fn end_s(&self) -> f64 {
        self.t_s[self.t_s.len() - 1]
    }

    /// The times where the acceleration jumps and the altitude's slope changes: every row after
    /// the first, t₁ … t_{n−1} (at the last one a becomes 0).
    pub fn breakpoints(&self) -> &[f64] {
        &self.t_s[1..]
    }

    /// Linear interpolation of `values` (one per row) at t, held outside the rows; exact at the
    /// rows.
    fn linear_at(&self, values: &[f64], t_s: f64) -> f64 {
        let last = self.t_s.len() - 1;
        if t_s >= self.t_s[last] {
            return values[last];
        }
        let (i, f) = interval(&self.t_s, t_s.max(0.0));
        values[i] + f * (values[i + 1] - values[i])
    }

    /// v(t) (m/s): linear between rows, v₀ before 0, held after the last row.
    pub fn speed_at(&self, t_s: f64) -> f64 {
        self.linear_at(&self.speed_m_s, t_s)
    }

    /// h(t) (m): linear between rows, h₀ before 0, held after the last row.
    pub fn altitude_at(&self, t_s: f64) -> f64 {
        self.linear_at(&self.altitude_m, t_s)
    }

    /// Ma(t) = v(t)/a_US76(h(t)).
    pub fn mach_at(&self, t_s: f64) -> f64 {
        self.speed_at(t_s)
            / us76::at_geometric_altitude_clamped(self.altitude_at(t_s)).speed_of_sound_m_s
    }

    /// a(t) (m/s²): aᵢ on [tᵢ, tᵢ₊₁) (right-continuous at the rows), 0 before 0 and from the
    /// last row on.
    pub fn accel_at(&self, t_s: f64) -> f64 {
        if !(t_s >= 0.0 && t_s < self.end_s()) {
            return 0.0;
        }
        self.accel_m_s2[self.t_s.partition_point(|&k| k <= t_s) - 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<MeasuredTrajectory, TrajectoryError> {
        MeasuredTrajectory::from_csv_text(Path::new("x.csv"), text)
    }

    #[test]
    fn speeds_and_altitudes_are_linear_between_rows_and_held_after() {
        // Binary fractions throughout, so every value below is exact.
        let m = parse("# c\nt_s,speed_m_s,altitude_m\n0,100,1000\n2,300,1000\n\n4,200,3000\n")
            .expect("valid");
        assert_eq!(m.speed_column(), SpeedColumn::Speed);
        assert_eq!(m.accel_m_s2(), [100.0, -50.0]);
        assert_eq!(m.breakpoints(), [2.0, 4.0]);
        for (t, v, h, a) in [
            (-1.0, 100.0, 1000.0, 0.0),
            (0.0, 100.0, 1000.0, 100.0),
            (1.0, 200.0, 1000.0, 100.0),
            (2.0, 300.0, 1000.0, -50.0),
            (3.0, 250.0, 2000.0, -50.0),
            (4.0, 200.0, 3000.0, 0.0),
            (9.0, 200.0, 3000.0, 0.0),
        ] {
            assert_eq!(
                (m.speed_at(t), m.altitude_at(t), m.accel_at(t)),
                (v, h, a),
                "t = {t}"
            );
        }
    }

    /// Defect guarded: the last row interpolated on the last interval, v_{n−2} + 1·(v_{n−1} −
    /// v_{n−2}), which misses v_{n−1} by an ulp for some values (0.7 → 0.1 gives
    /// 0.09999999999999998).
    #[test]
    fn the_last_row_is_reproduced_exactly() {
        let m = parse("t_s,speed_m_s,altitude_m\n0,0.7,0.7\n1,0.1,0.1\n").expect("valid");
        assert_eq!((m.speed_at(1.0), m.altitude_at(1.0)), (0.1, 0.1));
    }

    #[test]
    fn a_mach_column_is_converted_with_the_us76_speed_of_sound_of_each_row() {
        let m = parse("t_s,mach,altitude_m\n0,0.5,0\n10,2,11000\n20,4,20000\n").expect("valid");
        assert_eq!(m.speed_column(), SpeedColumn::Mach);
        for i in 0..3 {
            let a = us76::at_geometric_altitude(m.altitude_m()[i])
                .expect("in range")
                .speed_of_sound_m_s;
            assert_eq!(m.speed_m_s()[i], m.mach()[i] * a, "row {i}");
            // Ma·a/a: one rounding of each operation, 1e-15 relative on Ma ≤ 4.
            assert!(
                (m.mach_at(m.t_s()[i]) - m.mach()[i]).abs() < 1e-14,
                "row {i}"
            );
        }
        // US76 at sea level: a = 340.294 m/s (NOAA-S/T 76-1562, Table I).
        assert!((m.speed_m_s()[0] - 0.5 * 340.294).abs() < 1e-3);
    }
}
