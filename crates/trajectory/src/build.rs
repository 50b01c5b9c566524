//! Building a [`Flight`]'s model from its configuration: every value checked against its range
//! (the message names the scenario file, the key and the range); the acceleration, atmosphere,
//! fuel burns and thermal stations set up; the end time found and the events listed.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::config::{
    DEFAULT_INITIAL_SPEED_M_S, DEFAULT_SPEED_OF_SOUND_M_S, FlightConfig, MAX_ACCEL_M_S2,
    MAX_FLIGHT_S, MAX_INITIAL_SPEED_M_S, MIN_TIME_CONSTANT_S, SPEED_OF_SOUND_RANGE_M_S,
    SpeedOfSoundModel, ThermalMode, TrajectoryConfig,
};
use crate::csv::read_regular_file;
use crate::flight_event::{FlightEvent, FlightEventKind};
use crate::integrator::{FlightIntegrator, hermite};
use crate::measured::{MeasuredTrajectory, SpeedColumn};
use crate::model::{AccelProfile, AltitudeProfile, Model, RegionBurn, SoundModel};
use crate::thermal::ThermalStation;
use crate::{InputError, TrajectoryError, us76};

#[cfg(test)]
thread_local! {
    /// Accepted steps of this thread's latest end-Mach pre-pass (set by `find_end_mach`).
    pub(crate) static END_SEARCH_STEPS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Validation context: the scenario file for error messages.
pub(crate) struct Check<'a> {
    pub(crate) source: &'a Path,
}

impl Check<'_> {
    pub(crate) fn invalid(
        &self,
        key: impl Into<String>,
        value: impl fmt::Display,
        expected: impl Into<String>,
    ) -> TrajectoryError {
        InputError::invalid(self.source, key, value, expected).into()
    }

    pub(crate) fn finite(&self, key: &str, v: f64) -> Result<f64, TrajectoryError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.invalid(key, v, "a finite number"))
        }
    }

    pub(crate) fn non_negative(
        &self,
        key: &str,
        v: f64,
        unit: &str,
    ) -> Result<f64, TrajectoryError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(
                key,
                v,
                format!("a finite value ≥ 0 {unit}").trim_end().to_string(),
            ))
        }
    }

    pub(crate) fn positive(&self, key: &str, v: f64, unit: &str) -> Result<f64, TrajectoryError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(
                key,
                v,
                format!("a finite value > 0 {unit}").trim_end().to_string(),
            ))
        }
    }

    /// A finite value in [lo, hi] (the range in the message).
    pub(crate) fn within(
        &self,
        key: &str,
        v: f64,
        lo: f64,
        hi: f64,
        unit: &str,
    ) -> Result<f64, TrajectoryError> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self.invalid(
                key,
                v,
                format!("a finite value in [{lo}, {hi}] {unit}")
                    .trim_end()
                    .to_string(),
            ))
        }
    }

    /// An acceleration: finite, |a| ≤ [`MAX_ACCEL_M_S2`].
    pub(crate) fn accel(&self, key: &str, a: f64) -> Result<f64, TrajectoryError> {
        self.within(key, a, -MAX_ACCEL_M_S2, MAX_ACCEL_M_S2, "m/s²")
    }

    /// A strictly increasing list of finite times.
    pub(crate) fn increasing_times(&self, key: &str, ts: &[f64]) -> Result<(), TrajectoryError> {
        for (i, &t) in ts.iter().enumerate() {
            let k = format!("{key}[{i}]");
            self.finite(&k, t)?;
            if i > 0 && t <= ts[i - 1] {
                return Err(self.invalid(
                    k,
                    t,
                    format!(
                        "a time greater than the previous one, {} s (times must increase strictly)",
                        ts[i - 1]
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The vehicle's fuel regions as (names, initial fuel kg/m), names unique, fuel ≥ 0.
pub(crate) fn build_regions(
    check: &Check,
    regions: &[(String, f64)],
) -> Result<(Vec<String>, Vec<f64>), TrajectoryError> {
    let mut region_names = Vec::with_capacity(regions.len());
    let mut fuel0_kg_m = Vec::with_capacity(regions.len());
    for (i, (name, f0)) in regions.iter().enumerate() {
        if region_names.contains(name) {
            return Err(check.invalid(
                format!("vehicle fuel region {i} name"),
                format!("`{name}`"),
                "a name not used by another fuel region",
            ));
        }
        fuel0_kg_m.push(check.non_negative(
            &format!("vehicle fuel region `{name}` initial fuel"),
            *f0,
            "kg/m",
        )?);
        region_names.push(name.clone());
    }
    Ok((region_names, fuel0_kg_m))
}

/// The burn of each region (`[[flight.burn]]`, at most one a region); no burn where none is given.
pub(crate) fn build_burns(
    check: &Check,
    cfg: &FlightConfig,
    region_names: &[String],
    fuel0_kg_m: &[f64],
) -> Result<Vec<RegionBurn>, TrajectoryError> {
    let mut burns: Vec<RegionBurn> = region_names
        .iter()
        .map(|_| RegionBurn {
            rate_kg_m_s: 0.0,
            start_s: 0.0,
            burnout_s: f64::INFINITY,
        })
        .collect();
    let mut burn_key: Vec<Option<String>> = vec![None; region_names.len()];
    for (i, burn) in cfg.burn.iter().enumerate() {
        let key = format!("flight.burn[{i}]");
        let Some(r) = region_names.iter().position(|n| *n == burn.region) else {
            let known = region_names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(check.invalid(
                format!("{key}.region"),
                format!("`{}`", burn.region),
                format!(
                    "a fuel region of the vehicle: {}",
                    if known.is_empty() {
                        "(the vehicle has none)".into()
                    } else {
                        known
                    }
                ),
            ));
        };
        if let Some(previous) = &burn_key[r] {
            return Err(check.invalid(
                format!("{key}.region"),
                format!("`{}`", burn.region),
                format!("a region not already burnt by {previous}"),
            ));
        }
        burn_key[r] = Some(key.clone());
        let rate =
            check.non_negative(&format!("{key}.rate_kg_m_s"), burn.rate_kg_m_s, "kg/(m·s)")?;
        let start = check.non_negative(&format!("{key}.start_s"), burn.start_s, "s")?;
        let burnout = if rate > 0.0 {
            start + fuel0_kg_m[r] / rate
        } else {
            f64::INFINITY
        };
        burns[r] = RegionBurn {
            rate_kg_m_s: rate,
            start_s: start,
            burnout_s: burnout,
        };
    }
    Ok(burns)
}

/// The end time and, for `end = { mach }`, the Mach (found by a pre-pass that leaves the thermal
/// stations out). `trajectory_end_s`: the last row's time of a measured trajectory, the end when
/// `end` gives none and the latest `end.duration_s` allowed.
pub(crate) fn build_end(
    check: &Check,
    cfg: &FlightConfig,
    model: &Arc<Model>,
    trajectory_end_s: Option<f64>,
) -> Result<(f64, Option<f64>), TrajectoryError> {
    let end = &cfg.end;
    let (t_end_s, end_mach) = match (end.mach, end.duration_s, trajectory_end_s) {
        (None, None, Some(last_row_s)) => (last_row_s, None),
        (None, Some(duration), Some(last_row_s)) => {
            if !(duration.is_finite() && (0.0..=last_row_s).contains(&duration)) {
                return Err(check.invalid(
                    "flight.end.duration_s",
                    duration,
                    format!(
                        "a finite value in [0, {last_row_s}] s: the flight.trajectory ends at \
                         its last row, t_s = {last_row_s} s (add a row to fly on)"
                    ),
                ));
            }
            (duration, None)
        }
        (Some(mach), None, _) => {
            let mach = check.positive("flight.end.mach", mach, "")?;
            // Mach depends on v and the altitude only: the pre-pass leaves the thermal
            // stations out, whose lag would set its step (cost ∝ flight time / τ).
            let motion = Arc::new(Model {
                stations: Vec::new(),
                station_mach: Vec::new(),
                walls: None,
                ..Model::clone(model)
            });
            (find_end_mach(check, &motion, mach)?, Some(mach))
        }
        (None, Some(duration), None) => (
            check.within("flight.end.duration_s", duration, 0.0, MAX_FLIGHT_S, "s")?,
            None,
        ),
        (m, d, last_row) => {
            let given: Vec<String> = [
                m.map(|v| format!("mach = {v}")),
                d.map(|v| format!("duration_s = {v}")),
            ]
            .into_iter()
            .flatten()
            .collect();
            return Err(check.invalid(
                "flight.end",
                format!("{{ {} }}", given.join(", ")),
                if last_row.is_some() {
                    "at most one of `mach` and `duration_s` (neither: the trajectory's last row)"
                } else {
                    "exactly one of `mach` and `duration_s`"
                },
            ));
        }
    };
    Ok((t_end_s, end_mach))
}

/// The flight's breakpoints and milestones up to `t_end_s`, in time order. `accel_events`:
/// whether the acceleration's breakpoints are listed (not those of a measured trajectory, one a
/// row).
pub(crate) fn flight_events(
    model: &Model,
    t_end_s: f64,
    end_mach: Option<f64>,
    accel_events: bool,
) -> Vec<FlightEvent> {
    let mut events = Vec::new();
    let accel_breakpoints = if accel_events {
        model.accel.breakpoints()
    } else {
        Vec::new()
    };
    for t in accel_breakpoints {
        events.push(FlightEvent {
            t_s: t,
            kind: FlightEventKind::AccelBreakpoint {
                accel_m_s2: model.accel.at(t),
            },
        });
    }
    for (name, burn) in model.region_names.iter().zip(&model.burns) {
        if burn.rate_kg_m_s > 0.0 {
            if burn.start_s > 0.0 {
                events.push(FlightEvent {
                    t_s: burn.start_s,
                    kind: FlightEventKind::BurnStart {
                        region: name.clone(),
                    },
                });
            }
            events.push(FlightEvent {
                t_s: burn.burnout_s,
                kind: FlightEventKind::Burnout {
                    region: name.clone(),
                },
            });
        }
    }
    if let Some(mach) = end_mach {
        events.push(FlightEvent {
            t_s: t_end_s,
            kind: FlightEventKind::EndMachReached { mach },
        });
    }
    events.retain(|e| e.t_s <= t_end_s);
    events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    events
}

/// The path of a table named in the scenario: absolute, or relative to `base_dir`.
fn resolve(base_dir: &Path, file: &Path) -> PathBuf {
    if file.is_absolute() {
        file.to_path_buf()
    } else {
        base_dir.join(file)
    }
}

/// The text of the table `path` named by the scenario key `key` (a regular file only: a device
/// such as `/dev/zero` would be read until memory runs out, a FIFO would block).
fn read_table(check: &Check, key: &str, path: &Path) -> Result<String, TrajectoryError> {
    read_regular_file(path).map_err(|cause| TrajectoryError::TableRead {
        scenario: check.source.to_path_buf(),
        key: key.to_string(),
        file: path.to_path_buf(),
        cause,
    })
}

/// How the flight moves: its speed at 0, acceleration, altitude and speed of sound, and the
/// measured trajectory they come from, if any.
pub(crate) struct Motion {
    pub(crate) initial_speed_m_s: f64,
    pub(crate) accel: AccelProfile,
    pub(crate) altitude: AltitudeProfile,
    pub(crate) sound: SoundModel,
    pub(crate) trajectory: Option<MeasuredTrajectory>,
}

/// The motion from `flight.trajectory`, or else from `initial_speed_m_s`, the acceleration keys
/// and the altitude keys.
pub(crate) fn build_motion(
    check: &Check,
    cfg: &FlightConfig,
    base_dir: &Path,
) -> Result<Motion, TrajectoryError> {
    let Some(trajectory) = &cfg.trajectory else {
        let initial_speed_m_s = check.within(
            "flight.initial_speed_m_s",
            cfg.initial_speed_m_s.unwrap_or(DEFAULT_INITIAL_SPEED_M_S),
            0.0,
            MAX_INITIAL_SPEED_M_S,
            "m/s",
        )?;
        let accel = build_accel(check, cfg)?;
        let (altitude, sound) = build_atmosphere(check, cfg)?;
        return Ok(Motion {
            initial_speed_m_s,
            accel,
            altitude,
            sound,
            trajectory: None,
        });
    };
    build_measured(check, cfg, trajectory, base_dir)
}

/// The motion of a measured trajectory: v₀ its first row's speed; a(t) piecewise constant, the
/// slope of each interval, 0 after the last row (an [`AccelProfile::Steps`], which integrates
/// back to the rows' speeds); h(t) linear between the rows, held after the last.
fn build_measured(
    check: &Check,
    cfg: &FlightConfig,
    trajectory: &TrajectoryConfig,
    base_dir: &Path,
) -> Result<Motion, TrajectoryError> {
    for (given, key) in [
        (cfg.initial_speed_m_s.is_some(), "initial_speed_m_s"),
        (cfg.accel_m_s2.is_some(), "accel_m_s2"),
        (cfg.schedule.is_some(), "schedule"),
        (cfg.accel_table.is_some(), "accel_table"),
        (cfg.altitude_m.is_some(), "altitude_m"),
        (cfg.altitude_table.is_some(), "altitude_table"),
    ] {
        if given {
            return Err(check.invalid(
                format!("flight.{key}"),
                "given with flight.trajectory",
                format!(
                    "either `{key}` or `trajectory`, not both (the trajectory gives the speed, \
                     the acceleration and the altitude)"
                ),
            ));
        }
    }
    let key = "flight.trajectory";
    let measured = match (&trajectory.file, &trajectory.csv) {
        (Some(file), None) => {
            let path = resolve(base_dir, file);
            let text = read_table(check, &format!("{key}.file"), &path)?;
            MeasuredTrajectory::from_csv_text(&path, &text)?
        }
        (None, Some(text)) => {
            // Inline: messages name the key, as a file's would name the file.
            let source = PathBuf::from(format!("{}: {key}.csv", check.source.display()));
            MeasuredTrajectory::from_csv_text(&source, text)?
        }
        _ => {
            return Err(check.invalid(
                key,
                "a trajectory",
                "exactly one of file = \"TRAJECTORY.csv\" and csv = \"\"\"...\"\"\" (the table inline)",
            ));
        }
    };
    if measured.speed_column() == SpeedColumn::Mach && cfg.speed_of_sound != SpeedOfSoundModel::Us76
    {
        return Err(check.invalid(
            "flight.speed_of_sound",
            "\"constant\"",
            format!(
                "\"us76\" with a trajectory in Mach numbers ({}: its speeds are Ma·a(h) of the \
                 US Standard Atmosphere 1976); or a trajectory of speeds, `{}`",
                measured.source().display(),
                crate::measured::TRAJECTORY_SPEED_HEADER
            ),
        ));
    }
    Ok(Motion {
        initial_speed_m_s: measured.speed_m_s()[0],
        accel: AccelProfile::Steps {
            until_s: measured.breakpoints().to_vec(),
            accel_m_s2: measured.accel_m_s2().to_vec(),
        },
        altitude: AltitudeProfile::Table {
            t_s: measured.t_s().to_vec(),
            altitude_m: measured.altitude_m().to_vec(),
        },
        sound: build_sound(check, cfg)?,
        trajectory: Some(measured),
    })
}

pub(crate) fn build_accel(
    check: &Check,
    cfg: &FlightConfig,
) -> Result<AccelProfile, TrajectoryError> {
    match (cfg.accel_m_s2, &cfg.schedule, &cfg.accel_table) {
        (Some(a), None, None) => Ok(AccelProfile::Constant(check.accel("flight.accel_m_s2", a)?)),
        (None, Some(segments), None) => {
            if segments.is_empty() {
                return Err(check.invalid(
                    "flight.schedule",
                    "[]",
                    "at least one segment { until_s, accel_m_s2 }",
                ));
            }
            let until_s: Vec<f64> = segments.iter().map(|s| s.until_s).collect();
            for (i, seg) in segments.iter().enumerate() {
                let key = format!("flight.schedule[{i}]");
                check.accel(&format!("{key}.accel_m_s2"), seg.accel_m_s2)?;
                let previous = if i == 0 { 0.0 } else { until_s[i - 1] };
                if !(seg.until_s.is_finite() && seg.until_s > previous) {
                    return Err(check.invalid(
                        format!("{key}.until_s"),
                        seg.until_s,
                        format!("a finite time > {previous} s (the previous segment's end; times must increase strictly)"),
                    ));
                }
            }
            Ok(AccelProfile::Steps {
                until_s,
                accel_m_s2: segments.iter().map(|s| s.accel_m_s2).collect(),
            })
        }
        (None, None, Some(table)) => {
            let key = "flight.accel_table";
            if table.t_s.len() != table.accel_m_s2.len() || table.t_s.len() < 2 {
                return Err(check.invalid(
                    key,
                    format!(
                        "{} times and {} accelerations",
                        table.t_s.len(),
                        table.accel_m_s2.len()
                    ),
                    "`t_s` and `accel_m_s2` of equal length ≥ 2",
                ));
            }
            if table.t_s[0] != 0.0 {
                return Err(check.invalid(
                    format!("{key}.t_s[0]"),
                    table.t_s[0],
                    "0 (the table starts at launch)",
                ));
            }
            check.increasing_times(&format!("{key}.t_s"), &table.t_s)?;
            for (i, &a) in table.accel_m_s2.iter().enumerate() {
                check.accel(&format!("{key}.accel_m_s2[{i}]"), a)?;
            }
            Ok(AccelProfile::Table {
                t_s: table.t_s.clone(),
                accel_m_s2: table.accel_m_s2.clone(),
            })
        }
        (a, s, t) => {
            let given: Vec<&str> = [
                a.is_some().then_some("accel_m_s2"),
                s.is_some().then_some("schedule"),
                t.is_some().then_some("accel_table"),
            ]
            .into_iter()
            .flatten()
            .collect();
            Err(check.invalid(
                "flight",
                format!("acceleration keys [{}]", given.join(", ")),
                "exactly one of `accel_m_s2`, `schedule`, `accel_table`",
            ))
        }
    }
}

pub(crate) fn build_atmosphere(
    check: &Check,
    cfg: &FlightConfig,
) -> Result<(AltitudeProfile, SoundModel), TrajectoryError> {
    let us76 = cfg.speed_of_sound == SpeedOfSoundModel::Us76;
    let altitude_ok = |key: &str, h: f64| -> Result<f64, TrajectoryError> {
        check.finite(key, h)?;
        if us76 && !(us76::MIN_ALTITUDE_M..=us76::MAX_ALTITUDE_M).contains(&h) {
            return Err(check.invalid(
                key,
                h,
                format!(
                    "a geometric altitude in [{}, {}] m (the range of speed_of_sound = \"us76\")",
                    us76::MIN_ALTITUDE_M,
                    us76::MAX_ALTITUDE_M
                ),
            ));
        }
        Ok(h)
    };
    let altitude = match (cfg.altitude_m, &cfg.altitude_table) {
        (None, None) => AltitudeProfile::Constant(0.0),
        (Some(h), None) => AltitudeProfile::Constant(altitude_ok("flight.altitude_m", h)?),
        (None, Some(table)) => {
            let key = "flight.altitude_table";
            if table.t_s.len() != table.altitude_m.len() || table.t_s.is_empty() {
                return Err(check.invalid(
                    key,
                    format!(
                        "{} times and {} altitudes",
                        table.t_s.len(),
                        table.altitude_m.len()
                    ),
                    "`t_s` and `altitude_m` of equal length ≥ 1",
                ));
            }
            check.increasing_times(&format!("{key}.t_s"), &table.t_s)?;
            for (i, &h) in table.altitude_m.iter().enumerate() {
                altitude_ok(&format!("{key}.altitude_m[{i}]"), h)?;
            }
            AltitudeProfile::Table {
                t_s: table.t_s.clone(),
                altitude_m: table.altitude_m.clone(),
            }
        }
        (Some(_), Some(_)) => {
            return Err(check.invalid(
                "flight.altitude_table",
                "given with flight.altitude_m",
                "at most one of `altitude_m` and `altitude_table`",
            ));
        }
    };
    Ok((altitude, build_sound(check, cfg)?))
}

/// The speed-of-sound model: `speed_of_sound` and, for the constant one, `speed_of_sound_m_s`.
pub(crate) fn build_sound(
    check: &Check,
    cfg: &FlightConfig,
) -> Result<SoundModel, TrajectoryError> {
    Ok(match (cfg.speed_of_sound, cfg.speed_of_sound_m_s) {
        (SpeedOfSoundModel::Constant, a) => SoundModel::Constant(check.within(
            "flight.speed_of_sound_m_s",
            a.unwrap_or(DEFAULT_SPEED_OF_SOUND_M_S),
            SPEED_OF_SOUND_RANGE_M_S[0],
            SPEED_OF_SOUND_RANGE_M_S[1],
            "m/s",
        )?),
        (SpeedOfSoundModel::Us76, None) => SoundModel::Us76,
        (SpeedOfSoundModel::Us76, Some(a)) => {
            return Err(check.invalid(
                "flight.speed_of_sound_m_s",
                a,
                "no value with speed_of_sound = \"us76\" (the atmosphere gives it); use speed_of_sound = \"constant\"",
            ));
        }
    })
}

pub(crate) fn build_thermal(
    check: &Check,
    cfg: &FlightConfig,
    base_dir: &Path,
) -> Result<(Vec<ThermalStation>, f64), TrajectoryError> {
    let Some(thermal) = &cfg.thermal else {
        return Ok((Vec::new(), 0.0));
    };
    let tau = thermal.time_constant_s;
    if !(tau == 0.0 || (tau.is_finite() && tau >= MIN_TIME_CONSTANT_S)) {
        return Err(check.invalid(
            "flight.thermal.time_constant_s",
            tau,
            format!(
                "0 (no lag) or a finite lag ≥ {MIN_TIME_CONSTANT_S} s (a shorter one is too stiff \
                 for the flight integrator; use 0)"
            ),
        ));
    }
    if thermal.mode != ThermalMode::Tables {
        return Ok((Vec::new(), tau));
    }
    for (key, given) in [
        ("flight.thermal.surface", !thermal.surface.is_empty()),
        ("flight.thermal.wall", !thermal.wall.is_empty()),
    ] {
        if given {
            return Err(check.invalid(
                key,
                "given",
                "surface stations and walls with mode = \"aerothermal\" only",
            ));
        }
    }
    if thermal.stations.is_empty() {
        return Err(check.invalid(
            "flight.thermal.stations",
            "[]",
            "at least one station { mach, file } with mode = \"tables\"",
        ));
    }
    let mut stations = Vec::with_capacity(thermal.stations.len());
    for (i, station) in thermal.stations.iter().enumerate() {
        let key = format!("flight.thermal.stations[{i}]");
        let mach = check.positive(&format!("{key}.mach"), station.mach, "")?;
        if let Some(previous) = stations.last().map(|s: &ThermalStation| s.mach)
            && mach <= previous
        {
            return Err(check.invalid(
                format!("{key}.mach"),
                mach,
                format!("a Mach number > {previous} (stations in increasing Mach)"),
            ));
        }
        let file = match (&station.file, &station.csv) {
            (Some(file), None) => file,
            (None, Some(text)) => {
                // Inline: messages name the key, as a file's would name the file.
                let source = PathBuf::from(format!("{}: {key}.csv", check.source.display()));
                stations.push(ThermalStation::from_csv_text(mach, &source, text)?);
                continue;
            }
            _ => {
                return Err(check.invalid(
                    key.clone(),
                    "a station",
                    "exactly one of file = \"TABLE.csv\" and csv = \"\"\"...\"\"\" (the table inline)",
                ));
            }
        };
        let path = resolve(base_dir, file);
        let text = read_table(check, &format!("{key}.file"), &path)?;
        stations.push(ThermalStation::from_csv_text(mach, &path, &text)?);
    }
    Ok((stations, tau))
}

/// Pre-pass: integrates until Mach first reaches `mach` and returns that time, located by
/// bisection on the Hermite interpolant of v (exact for piecewise-polynomial v).
pub(crate) fn find_end_mach(
    check: &Check,
    model: &Arc<Model>,
    mach: f64,
) -> Result<f64, TrajectoryError> {
    let not_reached = |reason: String| TrajectoryError::EndMachNotReached {
        file: check.source.to_path_buf(),
        mach,
        reason,
    };
    let mach_of = |t: f64, v: f64| v / model.speed_of_sound_m_s(t);
    let mach0 = mach_of(0.0, model.initial_speed_m_s);
    if mach0 >= mach {
        return Err(not_reached(format!(
            "Mach is already {} at t = 0; expected an end Mach above it",
            crate::compact(mach0)
        )));
    }
    let last_breakpoint = model.breakpoints().into_iter().fold(0.0, f64::max);
    let mut integrator = FlightIntegrator::new(Arc::clone(model), MAX_FLIGHT_S);
    loop {
        if integrator.finished() {
            return Err(not_reached(format!("not within {MAX_FLIGHT_S} s")));
        }
        let scanned = integrator.knots().len() - 1;
        integrator.advance()?;
        #[cfg(test)]
        END_SEARCH_STEPS.with(|c| c.set(integrator.accepted_steps()));
        let knots = integrator.knots();
        for i in scanned..knots.len() - 1 {
            let (k0, k1) = (&knots[i], &knots[i + 1]);
            if k1.t > k0.t && mach_of(k1.t, k1.y[0]) >= mach {
                let f = |t: f64| mach_of(t, hermite(k0, k1, t)[0]) - mach;
                let (mut lo, mut hi) = (k0.t, k1.t);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if f(mid) >= 0.0 { hi = mid } else { lo = mid }
                }
                return Ok(hi);
            }
        }
        let last = &knots[knots.len() - 1];
        // After the last breakpoint a(t) and the speed of sound are constant.
        if last.t >= last_breakpoint && integrator.model().accel.final_accel_m_s2() <= 0.0 {
            return Err(not_reached(format!(
                "the acceleration schedule ends at t = {last_breakpoint} s with Mach {}",
                mach_of(last.t, last.y[0])
            )));
        }
        let t_last = last.t;
        integrator.forget_before(t_last);
    }
}
