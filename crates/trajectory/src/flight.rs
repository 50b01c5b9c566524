//! [`Flight`]: a validated flight, its end time and events.

use std::fmt;
use std::path::Path;
use std::sync::Arc;

use serde::Serialize;

use crate::config::{
    DEFAULT_SPEED_OF_SOUND_M_S, FlightConfig, MAX_ACCEL_M_S2, MAX_INITIAL_SPEED_M_S,
    MIN_TIME_CONSTANT_S, SPEED_OF_SOUND_RANGE_M_S, SpeedOfSoundModel, ThermalMode,
};
use crate::integrator::{FlightIntegrator, hermite};
use crate::model::{AccelProfile, AltitudeProfile, Model, RegionBurn, SoundModel};
use crate::thermal::{TemperatureGrid, ThermalStation, temperature_from};
use crate::{TrajectoryError, us76};

/// Longest flight the end-Mach pre-pass searches (s).
pub const MAX_FLIGHT_S: f64 = 100_000.0;

/// Something that happens at a known time of the flight.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlightEvent {
    /// Time (s).
    pub t_s: f64,
    /// What happens.
    pub kind: FlightEventKind,
}

/// Kinds of [`FlightEvent`].
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightEventKind {
    /// The acceleration schedule steps or kinks; `accel_m_s2` holds from this time on.
    AccelBreakpoint {
        /// Acceleration just after the breakpoint (m/s²).
        accel_m_s2: f64,
    },
    /// A region starts burning (only for start_s > 0).
    BurnStart {
        /// Fuel region name.
        region: String,
    },
    /// A region's fuel reaches 0: t = start_s + f₀/rate.
    Burnout {
        /// Fuel region name.
        region: String,
    },
    /// Mach reaches `end.mach`; the flight ends.
    EndMachReached {
        /// The end Mach number.
        mach: f64,
    },
}

impl fmt::Display for FlightEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            FlightEventKind::AccelBreakpoint { accel_m_s2 } => {
                write!(
                    f,
                    "t = {} s: acceleration becomes {accel_m_s2} m/s²",
                    self.t_s
                )
            }
            FlightEventKind::BurnStart { region } => {
                write!(f, "t = {} s: region `{region}` starts burning", self.t_s)
            }
            FlightEventKind::Burnout { region } => {
                write!(f, "t = {} s: region `{region}` burns out", self.t_s)
            }
            FlightEventKind::EndMachReached { mach } => {
                write!(f, "t = {} s: Mach {mach} reached", self.t_s)
            }
        }
    }
}

/// A validated flight, ready to integrate.
#[derive(Debug, Clone)]
pub struct Flight {
    model: Arc<Model>,
    t_end_s: f64,
    events: Vec<FlightEvent>,
}

/// Validation context: the scenario file for error messages.
struct Check<'a> {
    source: &'a Path,
}

impl Check<'_> {
    fn invalid(
        &self,
        key: impl Into<String>,
        value: impl fmt::Display,
        expected: impl Into<String>,
    ) -> TrajectoryError {
        TrajectoryError::InvalidValue {
            file: self.source.to_path_buf(),
            key: key.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    fn finite(&self, key: &str, v: f64) -> Result<f64, TrajectoryError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.invalid(key, v, "a finite number"))
        }
    }

    fn non_negative(&self, key: &str, v: f64, unit: &str) -> Result<f64, TrajectoryError> {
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

    fn positive(&self, key: &str, v: f64, unit: &str) -> Result<f64, TrajectoryError> {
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
    fn within(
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
    fn accel(&self, key: &str, a: f64) -> Result<f64, TrajectoryError> {
        self.within(key, a, -MAX_ACCEL_M_S2, MAX_ACCEL_M_S2, "m/s²")
    }

    /// A strictly increasing list of finite times.
    fn increasing_times(&self, key: &str, ts: &[f64]) -> Result<(), TrajectoryError> {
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

impl Flight {
    /// Validates `cfg` and builds the flight.
    ///
    /// `regions`: the vehicle's fuel regions as (name, initial fuel kg/m), in vehicle order.
    /// `base_dir`: directory against which relative CSV paths are resolved (the repo root / cwd).
    /// `source`: the scenario file path, used only in error messages.
    pub fn new(
        cfg: &FlightConfig,
        regions: &[(String, f64)],
        base_dir: &Path,
        source: &Path,
    ) -> Result<Flight, TrajectoryError> {
        let check = Check { source };
        let initial_speed_m_s = check.within(
            "flight.initial_speed_m_s",
            cfg.initial_speed_m_s,
            0.0,
            MAX_INITIAL_SPEED_M_S,
            "m/s",
        )?;
        let accel = build_accel(&check, cfg)?;
        let (altitude, sound) = build_atmosphere(&check, cfg)?;

        // Fuel regions and burns.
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

        // Thermal stations.
        let (stations, time_constant_s) = build_thermal(&check, cfg, base_dir)?;
        let station_mach = stations.iter().map(|s| s.mach).collect();

        let model = Arc::new(Model {
            initial_speed_m_s,
            accel,
            altitude,
            sound,
            region_names,
            fuel0_kg_m,
            burns,
            stations,
            station_mach,
            time_constant_s,
        });

        // End time.
        let end = &cfg.end;
        let (t_end_s, end_mach) = match (end.mach, end.duration_s) {
            (Some(mach), None) => {
                let mach = check.positive("flight.end.mach", mach, "")?;
                // Mach depends on v and the altitude only: the pre-pass leaves the thermal
                // stations out, whose lag would set its step (cost ∝ flight time / τ).
                let motion = Arc::new(Model {
                    stations: Vec::new(),
                    station_mach: Vec::new(),
                    ..Model::clone(&model)
                });
                (find_end_mach(&check, &motion, mach)?, Some(mach))
            }
            (None, Some(duration)) => (
                check.within("flight.end.duration_s", duration, 0.0, MAX_FLIGHT_S, "s")?,
                None,
            ),
            (m, d) => {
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
                    "exactly one of `mach` and `duration_s`",
                ));
            }
        };

        let mut events = Vec::new();
        for t in model.accel.breakpoints() {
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
        Ok(Flight {
            model,
            t_end_s,
            events,
        })
    }

    /// End time of the flight (s): `end.duration_s`, or the first time Mach reaches `end.mach`
    /// (found by a pre-pass), or the time given to [`with_end_s`](Self::with_end_s).
    pub fn t_end_s(&self) -> f64 {
        self.t_end_s
    }

    /// Cuts the flight shorter (CLI `--until-s`): the end becomes min(t, t_end), at least 0;
    /// events after it are dropped. A NaN leaves the flight unchanged.
    pub fn with_end_s(mut self, t_s: f64) -> Flight {
        if !t_s.is_nan() {
            self.t_end_s = t_s.clamp(0.0, self.t_end_s);
            let t_end = self.t_end_s;
            self.events.retain(|e| e.t_s <= t_end);
        }
        self
    }

    /// Events in time order: acceleration breakpoints, burn starts, burnouts, end Mach reached.
    pub fn events(&self) -> &[FlightEvent] {
        &self.events
    }

    /// Fuel region names, in vehicle order (the order of [`crate::FlightState::fuel_kg_m`]).
    pub fn region_names(&self) -> &[String] {
        &self.model.region_names
    }

    /// Thermal stations in Mach order; empty when thermal = off.
    pub fn stations(&self) -> &[ThermalStation] {
        &self.model.stations
    }

    /// Thermal lag τ (s); 0 = none.
    pub fn thermal_time_constant_s(&self) -> f64 {
        self.model.time_constant_s
    }

    /// Unlagged station weights at `mach` (hat functions, see [`crate::hat_weights`]).
    pub fn thermal_weights_at_mach(&self, mach: f64) -> Vec<f64> {
        self.model.unlagged_weights(mach)
    }

    /// T(x) = T_ref + Σ_s w_s ΔT_s(x) (K), ΔT_s the mean of windward and leeward minus T_ref.
    /// `weights` has one entry per station (panics otherwise).
    pub fn temperature_k(&self, weights: &[f64], x_over_l: f64) -> f64 {
        assert_eq!(
            weights.len(),
            self.model.stations.len(),
            "one thermal weight per station"
        );
        temperature_from(
            weights,
            self.model.stations.iter().map(|s| s.delta_t_k(x_over_l)),
        )
    }

    /// The stations' rises at the points `x_over_l`, for T(x) at many times
    /// ([`TemperatureGrid::temperature_k`] sums as [`Flight::temperature_k`] does).
    pub fn temperature_grid(&self, x_over_l: impl Iterator<Item = f64>) -> TemperatureGrid {
        TemperatureGrid::new(&self.model.stations, x_over_l)
    }

    /// A fresh integrator over [0, t_end].
    pub fn integrator(&self) -> FlightIntegrator {
        FlightIntegrator::new(Arc::clone(&self.model), self.t_end_s)
    }
}

fn build_accel(check: &Check, cfg: &FlightConfig) -> Result<AccelProfile, TrajectoryError> {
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

fn build_atmosphere(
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
    let sound = match (cfg.speed_of_sound, cfg.speed_of_sound_m_s) {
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
    };
    Ok((altitude, sound))
}

fn build_thermal(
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
    if thermal.mode == ThermalMode::Off {
        return Ok((Vec::new(), tau));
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
        let path = if station.file.is_absolute() {
            station.file.clone()
        } else {
            base_dir.join(&station.file)
        };
        let read_error = |cause| TrajectoryError::TableRead {
            scenario: check.source.to_path_buf(),
            key: format!("{key}.file"),
            file: path.clone(),
            cause,
        };
        // Regular files only: a device (/dev/zero) would be read until memory runs out, a FIFO
        // would block.
        if !std::fs::metadata(&path).map_err(read_error)?.is_file() {
            return Err(read_error(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a regular file; expected a CSV table",
            )));
        }
        let text = std::fs::read_to_string(&path).map_err(read_error)?;
        stations.push(ThermalStation::from_csv_text(mach, &path, &text)?);
    }
    Ok((stations, tau))
}

/// Pre-pass: integrates until Mach first reaches `mach` and returns that time, located by
/// bisection on the Hermite interpolant of v (exact for piecewise-polynomial v).
fn find_end_mach(check: &Check, model: &Arc<Model>, mach: f64) -> Result<f64, TrajectoryError> {
    let not_reached = |reason: String| TrajectoryError::EndMachNotReached {
        file: check.source.to_path_buf(),
        mach,
        reason,
    };
    let mach_of = |t: f64, v: f64| v / model.speed_of_sound_m_s(t);
    let mach0 = mach_of(0.0, model.initial_speed_m_s);
    if mach0 >= mach {
        return Err(not_reached(format!(
            "Mach is already {mach0} at t = 0; expected an end Mach above it"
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
        tests::END_SEARCH_STEPS.with(|c| c.set(integrator.accepted_steps()));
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

#[cfg(test)]
mod tests {
    use super::*;

    thread_local! {
        /// Accepted steps of this thread's latest end-Mach pre-pass (set by `find_end_mach`).
        pub(super) static END_SEARCH_STEPS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
    }

    /// Accepted steps of the end-Mach pre-pass of `flight(text)` on this thread.
    fn end_search_steps(text: &str) -> (Result<Flight, TrajectoryError>, u64) {
        END_SEARCH_STEPS.with(|c| c.set(0));
        let result = flight(text);
        (result, END_SEARCH_STEPS.with(std::cell::Cell::get))
    }

    const SOURCE: &str = "s.toml";

    fn flight(text: &str) -> Result<Flight, TrajectoryError> {
        let source = Path::new(SOURCE);
        let cfg = FlightConfig::from_toml_document(text, source)?;
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        Flight::new(&cfg, &[("ab".into(), 250.8)], &root, source)
    }

    const TABLES: &str = "[flight.thermal]\nmode = \"tables\"\nstations = [ { mach = 2.0, file = \"assets/thermal/ma2.csv\" }, { mach = 4.0, file = \"assets/thermal/ma4.csv\" } ]\n";

    #[test]
    fn values_that_would_overflow_the_flight_are_rejected_with_the_range() {
        // Found with the `scenario_loader` fuzz target's check (fuzz/regressions/scenario_loader/):
        // each loaded, then failed in the integrator or gave non-finite M, C, K at t = 0.
        for (flight_lines, key, range) in [
            (
                "initial_speed_m_s = 1e300\naccel_m_s2 = 0.0\nend = { duration_s = 1.0 }",
                "flight.initial_speed_m_s",
                "[0, 100000] m/s",
            ),
            (
                "accel_m_s2 = 1e300\nend = { duration_s = 1.0 }",
                "flight.accel_m_s2",
                "[-100000, 100000] m/s²",
            ),
            (
                "schedule = [ { until_s = 1.0, accel_m_s2 = -2e5 } ]\nend = { duration_s = 1.0 }",
                "flight.schedule[0].accel_m_s2",
                "[-100000, 100000] m/s²",
            ),
            (
                "accel_table = { t_s = [0.0, 1.0], accel_m_s2 = [0.0, 1e6] }\nend = { duration_s = 1.0 }",
                "flight.accel_table.accel_m_s2[1]",
                "[-100000, 100000] m/s²",
            ),
            (
                "accel_m_s2 = 1.0\nspeed_of_sound_m_s = 1e-300\nend = { duration_s = 1.0 }",
                "flight.speed_of_sound_m_s",
                "[1, 10000] m/s",
            ),
            (
                "accel_m_s2 = 1.0\nend = { duration_s = 1e300 }",
                "flight.end.duration_s",
                "[0, 100000] s",
            ),
        ] {
            let text = format!("[flight]\n{flight_lines}\n");
            let msg = flight(&text).expect_err(&text).to_string();
            assert!(
                msg.contains(SOURCE) && msg.contains(key) && msg.contains(range),
                "{msg}"
            );
        }
    }

    #[test]
    fn a_table_that_is_not_a_regular_file_is_rejected() {
        // Found with the `scenario_loader` fuzz target's check
        // (fuzz/regressions/scenario_loader/thermal-table-dev-zero.toml): a station
        // `file = "/dev/zero"` was read until memory ran out.
        let text = "[flight]\naccel_m_s2 = 1.0\nend = { duration_s = 1.0 }\n[flight.thermal]\nmode = \"tables\"\nstations = [ { mach = 2.0, file = \"/dev/zero\" } ]\n";
        let msg = flight(text).expect_err("a device").to_string();
        assert!(
            msg.contains(SOURCE)
                && msg.contains("flight.thermal.stations[0].file")
                && msg.contains("/dev/zero")
                && msg.contains("not a regular file"),
            "{msg}"
        );
    }

    #[test]
    fn a_lag_too_short_to_integrate_is_rejected() {
        // Found by the `scenario_loader` fuzz target: τ = 1e-9 s made the explicit integrator
        // take ~10⁹ steps per second of flight (a hang).
        for tau in ["1e-9", "-1.0", "inf"] {
            let text = format!(
                "[flight]\naccel_m_s2 = 200.0\nend = {{ duration_s = 1.0 }}\n{TABLES}time_constant_s = {tau}\n"
            );
            let msg = flight(&text).expect_err(tau).to_string();
            assert!(
                msg.contains("flight.thermal.time_constant_s") && msg.contains("≥ 0.001 s"),
                "{msg}"
            );
        }
    }

    /// Guards against the end-Mach pre-pass integrating the thermal lag (its step is then set by
    /// τ: with τ = 1 ms a search over 100 000 s took 47 s and ~10⁸ steps). Measured in accepted
    /// solver steps, a deterministic count, not in wall-clock time: the pre-pass of a heated
    /// flight with the shortest lag must take exactly the steps of the same flight unheated.
    #[test]
    fn the_end_mach_search_does_not_integrate_the_thermal_lag() {
        // Reached: Mach 6 at 10.2 m/s² and 340 m/s after 200 s.
        let (heated, heated_steps) = end_search_steps(&format!(
            "[flight]\naccel_m_s2 = 10.2\nend = {{ mach = 6.0 }}\n{TABLES}time_constant_s = 0.001\n"
        ));
        let f = heated.expect("valid flight");
        let (unheated, unheated_steps) =
            end_search_steps("[flight]\naccel_m_s2 = 10.2\nend = { mach = 6.0 }\n");
        let unheated = unheated.expect("valid flight");
        assert_eq!(f.t_end_s(), unheated.t_end_s());
        assert!((f.t_end_s() - 200.0).abs() < 1e-9, "{}", f.t_end_s());
        // With the lag in the ODE, 200 s at τ = 1 ms would need ≳ 200/τ = 2·10⁵ steps; without
        // it v is linear (zero local error) and the step grows geometrically: a few dozen.
        assert!(unheated_steps > 0, "the pre-pass made no step");
        assert_eq!(heated_steps, unheated_steps);
        assert!(heated_steps < 1_000, "{heated_steps} steps");
        // Not reached within MAX_FLIGHT_S: the same, over the whole 100 000 s.
        let (heated, heated_steps) = end_search_steps(&format!(
            "[flight]\naccel_m_s2 = 0.01\nend = {{ mach = 6.0 }}\n{TABLES}time_constant_s = 0.001\n"
        ));
        let msg = heated.expect_err("Mach 6 needs 204000 s").to_string();
        assert!(msg.contains("not within 100000 s"), "{msg}");
        let (_, unheated_steps) =
            end_search_steps("[flight]\naccel_m_s2 = 0.01\nend = { mach = 6.0 }\n");
        assert!(unheated_steps > 0, "the pre-pass made no step");
        assert_eq!(heated_steps, unheated_steps);
        assert!(heated_steps < 1_000, "{heated_steps} steps");
    }
}
