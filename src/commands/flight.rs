//! `hyperbeam flight`: a scenario's flight-state table (t, v, Mach, fuel, temperatures, and the
//! loads' scalars: thrust, dynamic pressure, q/β).

use super::output;
use super::state::check_finite;
use anyhow::Result;
use clap::Args;
use scenario::Scenario;
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use trajectory::StationHeating;
use trajectory::aerothermal::BoundaryLayerState;

/// `hyperbeam flight`.
#[derive(Args, Debug)]
pub struct FlightArgs {
    /// Scenario file.
    scenario: PathBuf,
    /// Print CSV.
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Row interval (s).
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    every_s: f64,
}

/// The CSV columns of the aerothermal stations: wall temperature, heat flux and boundary
/// layer of each side, named by the station's x (e.g. `x7.5m_windward_wall_temperature_k`).
fn heating_header(heating: &[StationHeating]) -> Vec<String> {
    let mut columns = Vec::new();
    for station in heating {
        for side in trajectory::SIDES {
            for quantity in ["wall_temperature_k", "heat_flux_w_m2", "boundary_layer"] {
                columns.push(format!("x{}m_{side}_{quantity}", station.x_m));
            }
        }
    }
    columns
}

/// One row's cells for [`heating_header`], each with its leading comma.
fn heating_cells(heating: &[StationHeating]) -> String {
    let mut cells = String::new();
    for station in heating {
        for side in [station.windward, station.leeward] {
            let layer = match side.boundary_layer {
                BoundaryLayerState::Laminar => "laminar",
                BoundaryLayerState::Turbulent => "turbulent",
            };
            cells.push_str(&format!(
                ",{},{},{layer}",
                side.wall.surface_temperature_k, side.heat_flux_w_m2
            ));
        }
    }
    cells
}

impl FlightArgs {
    /// Print the table (text, CSV or JSON).
    pub fn run(&self) -> Result<ExitCode> {
        let args = self;
        let scenario = Scenario::load(&args.scenario)?;
        check_finite("every-s", args.every_s, 1e-6, 1e6)?;
        let flight = &scenario.flight;
        let t_end = flight.t_end_s();
        let count = (t_end / args.every_s + 1e-9).floor() as u64;
        let mut times: Vec<f64> = (0..=count).map(|k| k as f64 * args.every_s).collect();
        if times.last().is_some_and(|&t| t < t_end - 1e-12) {
            times.push(t_end);
        }
        let mut integrator = flight.integrator();
        // The thrust needs the vehicle's mass only: one mode is enough.
        let model = scenario.model(Some(1));
        let regions = flight.region_names().to_vec();
        let mut rows = Vec::with_capacity(times.len());
        let mut heating = Vec::with_capacity(times.len());
        for &t in &times {
            let s = integrator.state_at(t)?;
            heating.push(flight.heating(&s)?);
            let temps: Vec<f64> = (0..=100)
                .map(|i| flight.temperature_k(&s.thermal_weights, i as f64 / 100.0))
                .collect();
            let t_min = temps.iter().copied().fold(f64::INFINITY, f64::min);
            let t_max = temps.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let t_mean = temps.iter().sum::<f64>() / temps.len() as f64;
            let loads = model.load_scalars(&structure::LoadState::from_flight(&s));
            rows.push((s, t_min, t_mean, t_max, loads));
        }
        let mut stdout = output::stdout();
        if args.json {
            let out: Vec<_> = rows
            .iter()
            .zip(&heating)
            .map(|((s, lo, mean, hi, loads), heating)| {
                let mut row = json!({"state": s, "temperature_min_k": lo, "temperature_mean_k": mean, "temperature_max_k": hi, "loads": loads});
                if flight.is_aerothermal() {
                    row["heating"] = json!(heating);
                }
                row
            })
            .collect();
            writeln!(
                stdout,
                "{}",
                serde_json::to_string_pretty(
                    &json!({"regions": regions, "events": flight.events(), "rows": out})
                )?
            )?;
        } else if args.csv {
            let fuel: Vec<String> = regions.iter().map(|r| format!("fuel_{r}_kg_m")).collect();
            let stations: Vec<String> = heating
                .first()
                .map(|h| heating_header(h))
                .unwrap_or_default();
            writeln!(
                stdout,
                "t_s,speed_m_s,mach,accel_m_s2,altitude_m,{},temperature_min_k,temperature_mean_k,temperature_max_k,thrust_n,dynamic_pressure_pa,q_over_beta_pa{}",
                fuel.join(","),
                stations.iter().map(|c| format!(",{c}")).collect::<String>()
            )?;
            for ((s, lo, mean, hi, loads), heating) in rows.iter().zip(&heating) {
                let fuel: Vec<String> = s.fuel_kg_m.iter().map(|f| f.to_string()).collect();
                let cell = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
                writeln!(
                    stdout,
                    "{},{},{},{},{},{},{lo},{mean},{hi},{},{},{}{}",
                    s.t_s,
                    s.speed_m_s,
                    s.mach,
                    s.accel_m_s2,
                    s.altitude_m,
                    fuel.join(","),
                    loads.thrust_n,
                    cell(loads.dynamic_pressure_pa),
                    cell(loads.q_over_beta_pa),
                    heating_cells(heating)
                )?;
            }
        } else {
            writeln!(stdout, "{} — {}", scenario.name, scenario.file.description)?;
            let fuel: Vec<String> = regions.iter().map(|r| format!("fuel {r}")).collect();
            writeln!(
                stdout,
                "{:>8} {:>10} {:>7} {:>9} {:>28} {:>24}",
                "t s",
                "v m/s",
                "Mach",
                "v̇ m/s²",
                fuel.join(" "),
                "T min/mean/max K"
            )?;
            for (s, lo, mean, hi, _) in &rows {
                let fuel: Vec<String> = s.fuel_kg_m.iter().map(|f| format!("{f:.2}")).collect();
                writeln!(
                    stdout,
                    "{:>8.3} {:>10.3} {:>7.4} {:>9.3} {:>28} {:>8.2}/{:>7.2}/{:>7.2}",
                    s.t_s,
                    s.speed_m_s,
                    s.mach,
                    s.accel_m_s2,
                    fuel.join(" "),
                    lo,
                    mean,
                    hi
                )?;
            }
            writeln!(stdout, "\nevents:")?;
            for e in flight.events() {
                writeln!(stdout, "  {e}")?;
            }
        }
        stdout.flush()?;
        Ok(ExitCode::SUCCESS)
    }
}
