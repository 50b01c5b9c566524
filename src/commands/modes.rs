//! `hyperbeam modes`: the frozen-time modes at one flight state.

use super::modes_table::{mode_json, print_modes_table};
use super::output;
use super::state::StateArgs;
use anyhow::Result;
use clap::Args;
use serde_json::json;
use std::io::Write;
use std::process::ExitCode;
use structure::frozen::analyze_load;
use structure::tracking::ModeTracker;

/// `hyperbeam modes`.
#[derive(Args, Debug)]
pub struct ModesArgs {
    #[command(flatten)]
    state: StateArgs,
    /// Mach number.
    #[arg(long, conflicts_with = "speed_m_s", allow_hyphen_values = true)]
    mach: Option<f64>,
    /// Speed (m/s).
    #[arg(long, allow_hyphen_values = true)]
    speed_m_s: Option<f64>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

impl ModesArgs {
    /// Analyse and print (text table or JSON).
    pub fn run(&self) -> Result<ExitCode> {
        let case = self.state.case(self.mach, self.speed_m_s)?;
        if let Some((key, _)) = case.ranges.first() {
            anyhow::bail!(
                "--{}: `modes` analyses one state; give one value (ranges are for `hyperbeam sweep`)",
                key.option()
            );
        }
        let sound = case.sound_m_s;
        let speed = case.base.speed_m_s;
        let frozen = analyze_load(&case.model, &case.base, 0.0)?;
        let rigid = case.model.basis().rigid_count();
        let tracked = ModeTracker::new().track(&frozen, rigid);
        let mut stdout = output::stdout();
        if self.json {
            let out = json!({
                "vehicle": case.model.vehicle().name,
                "speed_m_s": speed,
                "mach": speed / sound,
                "accel_m_s2": case.base.accel_m_s2,
                "fuel_kg_m": case.base.fuel_kg_m,
                "thermal_weights": case.base.thermal_weights,
                "basis": case.model.basis().kind(),
                "modes": tracked.iter().map(mode_json).collect::<Vec<_>>(),
                "k_diagonal": frozen.k_diagonal,
                "m_diagonal": frozen.m_diagonal,
                "divergent": frozen.is_divergent(),
            });
            writeln!(stdout, "{}", serde_json::to_string_pretty(&out)?)?;
        } else {
            writeln!(stdout, "{}", case.label)?;
            writeln!(
                stdout,
                "v = {speed:.3} m/s (Ma {:.4} at {sound} m/s), basis {:?}\n",
                speed / sound,
                case.model.basis().kind()
            )?;
            print_modes_table(&mut stdout, &tracked)?;
            writeln!(
                stdout,
                "\nK(1,1) = {:.6e}, M(1,1) = {:.6e}{}",
                frozen.k_diagonal[rigid],
                frozen.m_diagonal[rigid],
                if frozen.is_divergent() {
                    "  — M⁻¹K has a real eigenvalue ≤ 0 (divergence)"
                } else {
                    ""
                }
            )?;
        }
        stdout.flush()?;
        Ok(ExitCode::SUCCESS)
    }
}
