//! The subcommands.

use crate::scenario::Scenario;
use anyhow::{Context, Result, bail};
use clap::Args;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use structure::observer::TrackedMode;
use structure::reference::PAPER_SPEED_OF_SOUND_M_S;
use structure::simulation::MAX_MODES;
use structure::tracking::ModeTracker;
use structure::{
    BasisKind, FrozenModes, LoadState, ModeKind, ModelConfig, StructuralModel, Vehicle, analyze,
};

/// The flight state and model of a frozen-time analysis.
#[derive(Args, Clone, Debug)]
pub struct StateArgs {
    /// Vehicle file (default: the built-in X-51A-like vehicle, assets/vehicles/x51a.toml).
    #[arg(long, conflicts_with = "scenario")]
    vehicle: Option<PathBuf>,
    /// Take vehicle, model switches and thermal tables from a scenario file.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Acceleration v̇ (m/s²).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    accel_m_s2: f64,
    /// Fuel per length in every fuel region (kg/m); default: full.
    #[arg(long)]
    fuel_kg_m: Option<f64>,
    /// Elastic modes (1..=60).
    #[arg(long)]
    modes: Option<usize>,
    /// Temperature field of the scenario's tables at this Mach (default: no heating).
    #[arg(long)]
    thermal_mach: Option<f64>,
    /// Galerkin basis (overrides the scenario's).
    #[arg(long, value_enum)]
    basis: Option<BasisArg>,
    /// Speed of sound that defines Mach (m/s).
    #[arg(long, default_value_t = PAPER_SPEED_OF_SOUND_M_S)]
    speed_of_sound_m_s: f64,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum BasisArg {
    Paper,
    WithRigidModes,
}

/// `hyperbeam modes`.
#[derive(Args, Debug)]
pub struct ModesArgs {
    #[command(flatten)]
    state: StateArgs,
    /// Mach number.
    #[arg(long, conflicts_with = "speed_m_s")]
    mach: Option<f64>,
    /// Speed (m/s).
    #[arg(long)]
    speed_m_s: Option<f64>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// `hyperbeam sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    state: StateArgs,
    /// Mach range START:STOP:STEP.
    #[arg(long)]
    mach: String,
    /// Print JSON `{"rows": [...], "summary": {...}}`.
    #[arg(long, conflicts_with = "csv")]
    json: bool,
    /// Print CSV.
    #[arg(long)]
    csv: bool,
}

/// What a frozen-time command analyses.
struct Setup {
    model: StructuralModel,
    fuel_kg_m: Vec<f64>,
    thermal_weights: Vec<f64>,
    label: String,
}

fn check_finite(name: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if !(value.is_finite() && value >= lo && value <= hi) {
        bail!("--{name} = {value}: must be a number in [{lo}, {hi}]");
    }
    Ok(())
}

impl StateArgs {
    fn setup(&self) -> Result<Setup> {
        check_finite("accel-m-s2", self.accel_m_s2, -1e5, 1e5)?;
        check_finite("speed-of-sound-m-s", self.speed_of_sound_m_s, 1.0, 1e4)?;
        let scenario = self.scenario.as_deref().map(Scenario::load).transpose()?;
        let (vehicle, mut config) = match (&scenario, &self.vehicle) {
            (Some(s), _) => (s.vehicle.clone(), s.file.model.clone()),
            (None, Some(path)) => (Vehicle::from_file(path)?, ModelConfig::default()),
            (None, None) => (Vehicle::x51a(), ModelConfig::default()),
        };
        if let Some(basis) = self.basis {
            config.basis = match basis {
                BasisArg::Paper => BasisKind::Paper,
                BasisArg::WithRigidModes => BasisKind::WithRigidModes,
            };
        }
        let modes = self
            .modes
            .or(scenario.as_ref().map(|s| s.file.analysis.modes))
            .unwrap_or(6);
        if !(1..=MAX_MODES).contains(&modes) {
            bail!("--modes = {modes}: must be an integer in 1..={MAX_MODES}");
        }
        let (profiles, thermal_weights) = match (&scenario, self.thermal_mach) {
            (Some(s), Some(mach)) => {
                check_finite("thermal-mach", mach, 0.0, 100.0)?;
                if s.flight.stations().is_empty() {
                    bail!(
                        "--thermal-mach: scenario {} has no thermal tables ([flight.thermal] mode = \"tables\")",
                        s.path.display()
                    );
                }
                (
                    s.temperature_profiles(),
                    s.flight.thermal_weights_at_mach(mach),
                )
            }
            (Some(s), None) => {
                let profiles = s.temperature_profiles();
                let zeros = vec![0.0; profiles.len()];
                (profiles, zeros)
            }
            (None, Some(_)) => bail!("--thermal-mach needs --scenario FILE with thermal tables"),
            (None, None) => (Vec::new(), Vec::new()),
        };
        let fuel_kg_m = match self.fuel_kg_m {
            Some(f) => {
                check_finite("fuel-kg-m", f, 0.0, 1e6)?;
                vec![f; vehicle.fuel_regions.len()]
            }
            None => vehicle.initial_fuel_kg_m(),
        };
        let heating = match self.thermal_mach {
            Some(m) => format!("heating of the Ma {m} field"),
            None => "no heating".into(),
        };
        let label = format!(
            "{} | fuel {:?} kg/m | accel {} m/s2 | {heating}",
            vehicle.name, fuel_kg_m, self.accel_m_s2
        );
        let model = StructuralModel::new(&vehicle, config.switches(), modes, profiles);
        Ok(Setup {
            model,
            fuel_kg_m,
            thermal_weights,
            label,
        })
    }
}

impl Setup {
    fn load(&self, speed_m_s: f64, accel_m_s2: f64) -> LoadState {
        LoadState {
            speed_m_s,
            accel_m_s2,
            fuel_kg_m: self.fuel_kg_m.clone(),
            thermal_weights: self.thermal_weights.clone(),
        }
    }

    fn analyze(&self, speed_m_s: f64, accel_m_s2: f64) -> Result<FrozenModes> {
        let load = self.load(speed_m_s, accel_m_s2);
        self.model.check_thermal(0.0, &load.thermal_weights)?;
        Ok(analyze(
            &self.model.assemble(&load),
            self.model.basis().rigid_count(),
            0.0,
        )?)
    }
}

fn mode_json(m: &TrackedMode) -> serde_json::Value {
    json!({
        "mode": m.mode,
        "kind": m.kind,
        "diagonal_hz": m.diagonal_hz,
        "undamped_hz": m.undamped_hz,
        "frequency_hz": m.frequency_hz,
        "growth_rate_1_s": m.growth_rate_1_s,
        "damping_ratio": m.damping_ratio,
        "match_quality": m.match_quality,
    })
}

fn print_modes_table(modes: &[TrackedMode]) {
    println!(
        "{:>5}  {:<8} {:>12} {:>12} {:>12} {:>12} {:>10}",
        "mode", "kind", "diagonal Hz", "undamped Hz", "full Hz", "growth 1/s", "damping"
    );
    for m in modes {
        let kind = match m.kind {
            ModeKind::Elastic => "elastic",
            ModeKind::Rigid => "rigid",
        };
        println!(
            "{:>5}  {:<8} {:>12.3} {:>12.3} {:>12.3} {:>12.4} {:>10.4}",
            m.mode,
            kind,
            m.diagonal_hz,
            m.undamped_hz,
            m.frequency_hz,
            m.growth_rate_1_s,
            m.damping_ratio
        );
    }
}

/// `hyperbeam modes`.
pub fn modes(args: &ModesArgs) -> Result<ExitCode> {
    let setup = args.state.setup()?;
    let sound = args.state.speed_of_sound_m_s;
    let speed = match (args.mach, args.speed_m_s) {
        (Some(m), _) => {
            check_finite("mach", m, 0.0, 100.0)?;
            m * sound
        }
        (None, Some(v)) => {
            check_finite("speed-m-s", v, 0.0, 1e5)?;
            v
        }
        (None, None) => 0.0,
    };
    let frozen = setup.analyze(speed, args.state.accel_m_s2)?;
    let tracked = ModeTracker::new().track(&frozen, setup.model.basis().rigid_count());
    if args.json {
        let out = json!({
            "vehicle": setup.model.vehicle().name,
            "speed_m_s": speed,
            "mach": speed / sound,
            "accel_m_s2": args.state.accel_m_s2,
            "fuel_kg_m": setup.fuel_kg_m,
            "thermal_weights": setup.thermal_weights,
            "basis": setup.model.basis().kind(),
            "modes": tracked.iter().map(mode_json).collect::<Vec<_>>(),
            "k_diagonal": frozen.k_diagonal,
            "m_diagonal": frozen.m_diagonal,
            "divergent": frozen.is_divergent(),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("{}", setup.label);
        println!(
            "v = {speed:.3} m/s (Ma {:.4} at {sound} m/s), basis {:?}\n",
            speed / sound,
            setup.model.basis().kind()
        );
        print_modes_table(&tracked);
        println!(
            "\nK(1,1) = {:.6e}, M(1,1) = {:.6e}{}",
            frozen.k_diagonal[setup.model.basis().rigid_count()],
            frozen.m_diagonal[setup.model.basis().rigid_count()],
            if frozen.is_divergent() {
                "  — M⁻¹K has a real eigenvalue ≤ 0 (divergence)"
            } else {
                ""
            }
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Parse START:STOP:STEP into the Mach values start + k·step (an integer clock).
fn parse_range(text: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let [start, stop, step] = parts.as_slice() else {
        bail!("--mach {text}: expected START:STOP:STEP, e.g. 0:7:0.01");
    };
    let number = |s: &str, name: &str| -> Result<f64> {
        s.trim()
            .parse::<f64>()
            .with_context(|| format!("--mach {text}: {name} `{s}` is not a number"))
    };
    let (start, stop, step) = (
        number(start, "START")?,
        number(stop, "STOP")?,
        number(step, "STEP")?,
    );
    if !(start.is_finite() && stop.is_finite() && start >= 0.0 && stop >= start && stop <= 100.0) {
        bail!("--mach {text}: need 0 <= START <= STOP <= 100");
    }
    if !(step.is_finite() && step > 0.0) {
        bail!("--mach {text}: STEP must be > 0");
    }
    let count = ((stop - start) / step + 1e-9).floor() as u64 + 1;
    if count > 10_000_000 {
        bail!("--mach {text}: {count} points; at most 10^7");
    }
    Ok((0..count).map(|k| start + k as f64 * step).collect())
}

#[derive(Serialize)]
struct SweepRow {
    mach: f64,
    speed_m_s: f64,
    divergent: bool,
    max_growth_rate_1_s: f64,
    k_diagonal: Vec<f64>,
    modes: Vec<serde_json::Value>,
}

/// `hyperbeam sweep`.
pub fn sweep(args: &SweepArgs) -> Result<ExitCode> {
    let setup = args.state.setup()?;
    let machs = parse_range(&args.mach)?;
    let sound = args.state.speed_of_sound_m_s;
    let rigid = setup.model.basis().rigid_count();
    // Frozen analyses are independent: in parallel. Tracking is sequential (cheap).
    let frozen: Vec<FrozenModes> = machs
        .par_iter()
        .map(|&m| setup.analyze(m * sound, args.state.accel_m_s2))
        .collect::<Result<_>>()?;
    let mut tracker = ModeTracker::new();
    let (mut critical, mut divergence, mut growth, mut flutter) = (None, None, None, None);
    let mut rows = Vec::with_capacity(machs.len());
    for (&mach, f) in machs.iter().zip(&frozen) {
        let tracked = tracker.track(f, rigid);
        let sigma = f.max_growth_rate_1_s();
        let scale = f
            .full
            .iter()
            .map(|m| m.eigenvalue.norm())
            .fold(1.0, f64::max);
        if critical.is_none() && f.k_diagonal[rigid] <= 0.0 {
            critical = Some(mach);
        }
        if divergence.is_none() && f.is_divergent() {
            divergence = Some(mach);
        }
        if growth.is_none() && sigma > 1e-9 * scale {
            growth = Some(mach);
        }
        let complex_pair = f.undamped.iter().any(|u| {
            u.kind == ModeKind::Elastic && u.eigenvalue.im.abs() > 1e-9 * u.eigenvalue.norm()
        });
        if flutter.is_none() && complex_pair {
            flutter = Some(mach);
        }
        rows.push((mach, tracked, sigma, f));
    }
    let summary = json!({
        "critical_mach_diagonal": critical,
        "divergence_mach": divergence,
        "first_growth_mach": growth,
        "undamped_coalescence_mach": flutter,
        "points": machs.len(),
        "speed_of_sound_m_s": sound,
    });
    if args.csv {
        let n = rows.first().map_or(0, |r| r.1.len());
        let mut header = String::from("mach,speed_m_s,k11,k22,max_growth_rate_1_s,divergent");
        for j in 1..=n {
            header.push_str(&format!(
                ",f{j}_diagonal_hz,f{j}_undamped_hz,f{j}_hz,sigma{j}_1_s"
            ));
        }
        let mut out = String::with_capacity(rows.len() * 200);
        out.push_str(&header);
        out.push('\n');
        for (mach, tracked, sigma, f) in &rows {
            out.push_str(&format!(
                "{mach},{},{},{},{sigma},{}",
                mach * sound,
                f.k_diagonal[rigid],
                f.k_diagonal.get(rigid + 1).copied().unwrap_or(f64::NAN),
                f.is_divergent()
            ));
            for m in tracked {
                out.push_str(&format!(
                    ",{},{},{},{}",
                    m.diagonal_hz, m.undamped_hz, m.frequency_hz, m.growth_rate_1_s
                ));
            }
            out.push('\n');
        }
        print!("{out}");
    } else if args.json {
        let rows: Vec<SweepRow> = rows
            .iter()
            .map(|(mach, tracked, sigma, f)| SweepRow {
                mach: *mach,
                speed_m_s: mach * sound,
                divergent: f.is_divergent(),
                max_growth_rate_1_s: *sigma,
                k_diagonal: f.k_diagonal.clone(),
                modes: tracked.iter().map(mode_json).collect(),
            })
            .collect();
        println!(
            "{}",
            serde_json::to_string(&json!({ "rows": rows, "summary": summary }))?
        );
    } else {
        println!("{}", setup.label);
        println!(
            "{:>8} {:>12} {:>12} {:>12} {:>12}",
            "Mach", "K(1,1)", "f1 diag Hz", "f1 full Hz", "max σ 1/s"
        );
        let every = (rows.len() / 40).max(1);
        for (i, (mach, tracked, sigma, f)) in rows.iter().enumerate() {
            if i % every == 0 || i + 1 == rows.len() {
                println!(
                    "{mach:>8.3} {:>12.4e} {:>12.3} {:>12.3} {sigma:>12.4}",
                    f.k_diagonal[rigid], tracked[0].diagonal_hz, tracked[0].frequency_hz
                );
            }
        }
        let show = |v: Option<f64>| v.map_or("none in range".to_string(), |m| format!("Ma {m:.4}"));
        println!("\nK(1,1) <= 0 first at:           {}", show(critical));
        println!("M⁻¹K real eigenvalue <= 0 at:   {}", show(divergence));
        println!("M⁻¹K complex pair first at:     {}", show(flutter));
        println!("first growth (σ > 0) at:        {}", show(growth));
    }
    Ok(ExitCode::SUCCESS)
}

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
    #[arg(long, default_value_t = 0.5)]
    every_s: f64,
}

/// `hyperbeam flight`.
pub fn flight(args: &FlightArgs) -> Result<ExitCode> {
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
    let regions = flight.region_names().to_vec();
    let mut rows = Vec::with_capacity(times.len());
    for &t in &times {
        let s = integrator.state_at(t)?;
        let temps: Vec<f64> = (0..=100)
            .map(|i| flight.temperature_k(&s.thermal_weights, i as f64 / 100.0))
            .collect();
        let t_min = temps.iter().copied().fold(f64::INFINITY, f64::min);
        let t_max = temps.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let t_mean = temps.iter().sum::<f64>() / temps.len() as f64;
        rows.push((s, t_min, t_mean, t_max));
    }
    if args.json {
        let out: Vec<_> = rows
            .iter()
            .map(|(s, lo, mean, hi)| json!({"state": s, "temperature_min_k": lo, "temperature_mean_k": mean, "temperature_max_k": hi}))
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(
                &json!({"regions": regions, "events": flight.events(), "rows": out})
            )?
        );
    } else if args.csv {
        let fuel: Vec<String> = regions.iter().map(|r| format!("fuel_{r}_kg_m")).collect();
        println!(
            "t_s,speed_m_s,mach,accel_m_s2,altitude_m,{},temperature_min_k,temperature_mean_k,temperature_max_k",
            fuel.join(",")
        );
        for (s, lo, mean, hi) in &rows {
            let fuel: Vec<String> = s.fuel_kg_m.iter().map(|f| f.to_string()).collect();
            println!(
                "{},{},{},{},{},{},{lo},{mean},{hi}",
                s.t_s,
                s.speed_m_s,
                s.mach,
                s.accel_m_s2,
                s.altitude_m,
                fuel.join(",")
            );
        }
    } else {
        println!("{} — {}", scenario.name, scenario.file.description);
        let fuel: Vec<String> = regions.iter().map(|r| format!("fuel {r}")).collect();
        println!(
            "{:>8} {:>10} {:>7} {:>9} {:>28} {:>24}",
            "t s",
            "v m/s",
            "Mach",
            "v̇ m/s²",
            fuel.join(" "),
            "T min/mean/max K"
        );
        for (s, lo, mean, hi) in &rows {
            let fuel: Vec<String> = s.fuel_kg_m.iter().map(|f| format!("{f:.2}")).collect();
            println!(
                "{:>8.3} {:>10.3} {:>7.4} {:>9.3} {:>28} {:>8.2}/{:>7.2}/{:>7.2}",
                s.t_s,
                s.speed_m_s,
                s.mach,
                s.accel_m_s2,
                fuel.join(" "),
                lo,
                mean,
                hi
            );
        }
        println!("\nevents:");
        for e in flight.events() {
            println!("  {e}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `hyperbeam run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scenario file.
    pub scenario: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Stop the flight at this time (s).
    #[arg(long)]
    pub until_s: Option<f64>,
    /// Integrator (overrides the scenario's).
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorArg>,
    /// Do not write DIR/flight.mcap.
    #[arg(long)]
    pub no_mcap: bool,
    /// Do not write DIR/flight.rrd.
    #[arg(long)]
    pub no_rrd: bool,
    /// Stream live to a running Rerun viewer (beside the .rrd file unless --no-rrd).
    #[arg(long, num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy")]
    pub connect: Option<String>,
}

/// CLI names of the integrators.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum IntegratorArg {
    /// Fourth-order Magnus.
    Fast,
    /// Dop853.
    Reference,
}

/// `hyperbeam run`.
pub fn run(args: &RunArgs) -> Result<ExitCode> {
    crate::run::run(args)
}

/// Check that a directory can be written, before a long run starts.
pub fn ensure_writable_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--out {}: cannot create directory", dir.display()))?;
    let probe = dir.join(".hyperbeam-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("--out {}: directory is not writable", dir.display()))?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}
