//! [`Flight`]: a validated flight, its end time and events.

use std::path::Path;
use std::sync::Arc;

use crate::TrajectoryError;
use crate::build::{
    Check, build_burns, build_end, build_motion, build_regions, build_thermal, flight_events,
};
use crate::build_walls::build_walls;
use crate::config::{FlightConfig, ThermalMode};
use crate::flight_event::FlightEvent;
use crate::integrator::{FlightIntegrator, inner_breakpoints};
use crate::measured::MeasuredTrajectory;
use crate::model::Model;
use crate::thermal::{TemperatureGrid, ThermalShape, ThermalStation, temperature_from};
use crate::wall_field::StationHeating;

/// What a flight needs to know of the vehicle: its length, its segments (for the skins of
/// the aerothermal model) and its fuel regions.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleOutline {
    /// Length l (m).
    pub length_m: f64,
    /// Segments from the aft end (x = 0) to the nose tip (x = l), contiguous.
    pub segments: Vec<SegmentOutline>,
    /// Fuel regions as (name, initial fuel kg/m), in vehicle order.
    pub fuel_regions: Vec<(String, f64)>,
    /// Skin materials defined by the vehicle file, which walls may name besides the built-in
    /// library.
    pub skin_materials: Vec<crate::MaterialConfig>,
}

/// One segment of a [`VehicleOutline`].
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentOutline {
    /// Name.
    pub name: String,
    /// Start x (m).
    pub x_start_m: f64,
    /// End x (m).
    pub x_end_m: f64,
}

impl VehicleOutline {
    /// A vehicle of one segment `body` over [0, `length_m`] with the given fuel regions.
    pub fn single_segment(length_m: f64, fuel_regions: &[(String, f64)]) -> Self {
        Self {
            length_m,
            segments: vec![SegmentOutline {
                name: "body".into(),
                x_start_m: 0.0,
                x_end_m: length_m,
            }],
            fuel_regions: fuel_regions.to_vec(),
            skin_materials: Vec::new(),
        }
    }

    /// Index of the segment containing x (the later one at a joint; the last beyond l).
    pub fn segment_index_at(&self, x_m: f64) -> usize {
        self.segments
            .iter()
            .position(|s| x_m < s.x_end_m)
            .unwrap_or(self.segments.len().saturating_sub(1))
    }
}

/// A validated flight, ready to integrate.
#[derive(Debug, Clone)]
pub struct Flight {
    model: Arc<Model>,
    t_end_s: f64,
    events: Vec<FlightEvent>,
    trajectory: Option<Arc<MeasuredTrajectory>>,
}

impl Flight {
    /// Validates `cfg` and builds the flight.
    ///
    /// `vehicle`: the vehicle's length, segments and fuel regions.
    /// `base_dir`: directory against which relative CSV paths are resolved (the repo root / cwd).
    /// `source`: the scenario file path, used only in error messages.
    pub fn new(
        cfg: &FlightConfig,
        vehicle: &VehicleOutline,
        base_dir: &Path,
        source: &Path,
    ) -> Result<Flight, TrajectoryError> {
        let check = Check { source };
        let motion = build_motion(&check, cfg, base_dir)?;

        let (region_names, fuel0_kg_m) = build_regions(&check, &vehicle.fuel_regions)?;
        let burns = build_burns(&check, cfg, &region_names, &fuel0_kg_m)?;

        let (stations, time_constant_s) = build_thermal(&check, cfg, base_dir)?;
        let station_mach = stations.iter().map(|s| s.mach).collect();
        let walls = match &cfg.thermal {
            Some(thermal) if thermal.mode == ThermalMode::Aerothermal => {
                Some(build_walls(&check, thermal, vehicle, &motion.altitude)?)
            }
            _ => None,
        };

        let model = Arc::new(Model {
            initial_speed_m_s: motion.initial_speed_m_s,
            accel: motion.accel,
            altitude: motion.altitude,
            sound: motion.sound,
            region_names,
            fuel0_kg_m,
            burns,
            stations,
            station_mach,
            time_constant_s,
            walls,
        });

        let trajectory = motion.trajectory.map(Arc::new);
        let trajectory_end_s = trajectory.as_ref().map(|m| m.end_s());
        let (t_end_s, end_mach) = build_end(&check, cfg, &model, trajectory_end_s)?;
        let events = flight_events(&model, t_end_s, end_mach, trajectory.is_none());
        Ok(Flight {
            model,
            t_end_s,
            events,
            trajectory,
        })
    }

    /// The lowest and the highest geometric altitude of the flight (m).
    pub fn altitude_range_m(&self) -> (f64, f64) {
        self.model.altitude.range_m()
    }

    /// End time of the flight (s): `end.duration_s`, or the first time Mach reaches `end.mach`
    /// (found by a pre-pass), or the last row of a measured trajectory without either, or the
    /// time given to [`with_end_s`](Self::with_end_s).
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
    /// A measured trajectory's rows are not events (a recording has hundreds), so that the
    /// list stays one to read; see [`Flight::breakpoints_s`].
    pub fn events(&self) -> &[FlightEvent] {
        &self.events
    }

    /// The times strictly inside (0, t_end) where the flight's state is not smooth, sorted and
    /// merged as the flight integrator merges them: acceleration steps and kinks (including
    /// every row of a measured trajectory), altitude knots, burn starts and burnouts. A caller
    /// integrating its own ODE driven by the flight (the structure) cuts its steps there.
    pub fn breakpoints_s(&self) -> Vec<f64> {
        inner_breakpoints(&self.model, self.t_end_s)
    }

    /// The measured trajectory of `flight.trajectory`, if the flight has one.
    pub fn measured_trajectory(&self) -> Option<&MeasuredTrajectory> {
        self.trajectory.as_deref()
    }

    /// Fuel region names, in vehicle order (the order of [`crate::FlightState::fuel_kg_m`]).
    pub fn region_names(&self) -> &[String] {
        &self.model.region_names
    }

    /// The Mach-station tables of `mode = "tables"`, in Mach order; empty otherwise (the
    /// paper's figures plot them).
    pub fn thermal_tables(&self) -> &[ThermalStation] {
        &self.model.stations
    }

    /// Thermal lag τ (s); 0 = none.
    pub fn thermal_time_constant_s(&self) -> f64 {
        self.model.time_constant_s
    }

    /// The fixed shapes ψ_k of the flight's temperature field, one per entry of
    /// [`crate::FlightState::thermal_weights`]: ΔT(x, t) = Σ_k w_k(t)·ψ_k(x) (the mean of both
    /// sides). Empty when thermal = off.
    pub fn thermal_shapes(&self) -> Vec<ThermalShape> {
        match &self.model.walls {
            Some(walls) => walls.shapes().to_vec(),
            None => self
                .model
                .stations
                .iter()
                .map(ThermalShape::from_station)
                .collect(),
        }
    }

    /// The positions x (m) of the aerothermal model's surface stations (the order of
    /// [`crate::FlightState::walls`]); empty without it.
    pub fn surface_stations_x_m(&self) -> Vec<f64> {
        self.model
            .walls
            .as_ref()
            .map_or_else(Vec::new, |w| w.stations.iter().map(|s| s.x_m).collect())
    }

    /// Whether the temperatures come from the aerothermal model (`mode = "aerothermal"`).
    pub fn is_aerothermal(&self) -> bool {
        self.model.walls.is_some()
    }

    /// The heating of every surface station at `state` (computed from its walls, speed and
    /// altitude); empty unless aerothermal.
    pub fn heating(
        &self,
        state: &crate::FlightState,
    ) -> Result<Vec<StationHeating>, TrajectoryError> {
        let Some(field) = &self.model.walls else {
            return Ok(Vec::new());
        };
        field.heating_from(state.t_s, state.speed_m_s, state.altitude_m, &state.walls)
    }

    /// The weights of a frozen state at `mach` (the `modes` and `sweep` commands, which have no
    /// flight history): the tables' unlagged weights (hat functions of Mach, see
    /// [`crate::hat_weights`]); empty when thermal = off.
    pub fn frozen_thermal_weights(&self, mach: f64) -> Vec<f64> {
        self.model.unlagged_weights(mach)
    }

    /// Whether the field has a frozen state at a Mach number alone (`mode = "tables"`).
    pub fn has_frozen_thermal_weights(&self) -> bool {
        !self.model.stations.is_empty()
    }

    /// T(x) = T_ref + Σ_k w_k ψ_k(x) (K), the mean of both sides. `weights` has one entry per
    /// shape (panics otherwise).
    pub fn temperature_k(&self, weights: &[f64], x_over_l: f64) -> f64 {
        assert_eq!(
            weights.len(),
            self.shape_count(),
            "one thermal weight per shape"
        );
        match &self.model.walls {
            Some(walls) => temperature_from(
                weights,
                walls.shapes().iter().map(|shape| shape.at(x_over_l)),
            ),
            None => temperature_from(
                weights,
                self.model.stations.iter().map(|s| s.delta_t_k(x_over_l)),
            ),
        }
    }

    fn shape_count(&self) -> usize {
        self.model
            .walls
            .as_ref()
            .map_or(self.model.stations.len(), |w| w.stations.len())
    }

    /// The shapes' values at the points `x_over_l`, for T(x) at many times
    /// ([`TemperatureGrid::temperature_k`] sums as [`Flight::temperature_k`] does).
    pub fn temperature_grid(&self, x_over_l: impl Iterator<Item = f64>) -> TemperatureGrid {
        match &self.model.walls {
            Some(walls) => TemperatureGrid::from_shapes(walls.shapes(), x_over_l),
            None => TemperatureGrid::new(&self.model.stations, x_over_l),
        }
    }

    /// A fresh integrator over [0, t_end].
    pub fn integrator(&self) -> FlightIntegrator {
        FlightIntegrator::new(Arc::clone(&self.model), self.t_end_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::build::END_SEARCH_STEPS;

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
        let vehicle = VehicleOutline::single_segment(8.0, &[("ab".into(), 250.8)]);
        Flight::new(&cfg, &vehicle, &root, source)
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
