//! `hyperbeam sweep`: the frozen-time modes over a Mach range, tracked, and where K(1,1) ≤ 0,
//! divergence, growth and coalescence first show ([`SweepFindings`]).

use super::modes_table::mode_json;
use super::output;
use super::state::StateArgs;
use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;
use serde_json::json;
use std::io::Write;
use std::process::ExitCode;
use structure::frozen::{FrozenPoint, SweepFindings, speed_sweep};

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

/// One row of `--json`.
#[derive(Serialize)]
struct SweepRow {
    mach: f64,
    speed_m_s: f64,
    divergent: bool,
    max_growth_rate_1_s: f64,
    k_diagonal: Vec<f64>,
    modes: Vec<serde_json::Value>,
}

impl SweepArgs {
    /// Sweep and print (text, CSV or JSON).
    pub fn run(&self) -> Result<ExitCode> {
        let case = self.state.case()?;
        let machs = parse_range(&self.mach)?;
        let sound = self.state.speed_of_sound_m_s;
        let rigid = case.model.basis().rigid_count();
        let weights = case.base.thermal_weights.clone();
        let points = speed_sweep(&case.model, &case.base, sound, &machs, &|_| weights.clone())?;
        let findings = SweepFindings::of(&points, rigid);
        let mut stdout = output::stdout();
        if self.csv {
            write!(stdout, "{}", csv(&points, rigid))?;
        } else if self.json {
            let summary = json!({
                "critical_mach_diagonal": findings.stiffness_critical_mach,
                "divergence_mach": findings.divergence_mach,
                "first_growth_mach": findings.first_growth_mach,
                "undamped_coalescence_mach": findings.undamped_coalescence_mach,
                "points": machs.len(),
                "speed_of_sound_m_s": sound,
            });
            let rows: Vec<SweepRow> = points
                .iter()
                .map(|p| SweepRow {
                    mach: p.mach,
                    speed_m_s: p.speed_m_s,
                    divergent: p.frozen.is_divergent(),
                    max_growth_rate_1_s: p.frozen.max_growth_rate_1_s(),
                    k_diagonal: p.frozen.k_diagonal.clone(),
                    modes: p.tracked.iter().map(mode_json).collect(),
                })
                .collect();
            writeln!(
                stdout,
                "{}",
                serde_json::to_string(&json!({ "rows": rows, "summary": summary }))?
            )?;
        } else {
            print_text(&mut stdout, &case.label, &points, rigid, &findings)?;
        }
        stdout.flush()?;
        Ok(ExitCode::SUCCESS)
    }
}

/// The sweep as CSV: K(1,1), K(2,2), σ_max, divergence and the three frequencies and σ of
/// every tracked mode.
fn csv(points: &[FrozenPoint], rigid: usize) -> String {
    let n = points.first().map_or(0, |p| p.tracked.len());
    let mut header = String::from("mach,speed_m_s,k11,k22,max_growth_rate_1_s,divergent");
    for j in 1..=n {
        header.push_str(&format!(
            ",f{j}_diagonal_hz,f{j}_undamped_hz,f{j}_hz,sigma{j}_1_s"
        ));
    }
    let mut out = String::with_capacity(points.len() * 200);
    out.push_str(&header);
    out.push('\n');
    for p in points {
        let f = &p.frozen;
        out.push_str(&format!(
            "{},{},{},{},{},{}",
            p.mach,
            p.speed_m_s,
            f.k_diagonal[rigid],
            f.k_diagonal.get(rigid + 1).copied().unwrap_or(f64::NAN),
            f.max_growth_rate_1_s(),
            f.is_divergent()
        ));
        for m in &p.tracked {
            out.push_str(&format!(
                ",{},{},{},{}",
                m.diagonal_hz, m.undamped_hz, m.frequency_hz, m.growth_rate_1_s
            ));
        }
        out.push('\n');
    }
    out
}

/// About 40 rows of the sweep and the findings, as text.
fn print_text(
    stdout: &mut impl Write,
    label: &str,
    points: &[FrozenPoint],
    rigid: usize,
    findings: &SweepFindings,
) -> std::io::Result<()> {
    writeln!(stdout, "{label}")?;
    writeln!(
        stdout,
        "{:>8} {:>12} {:>12} {:>12} {:>12}",
        "Mach", "K(1,1)", "f1 diag Hz", "f1 full Hz", "max σ 1/s"
    )?;
    let every = (points.len() / 40).max(1);
    for (i, p) in points.iter().enumerate() {
        if i % every == 0 || i + 1 == points.len() {
            writeln!(
                stdout,
                "{:>8.3} {:>12.4e} {:>12.3} {:>12.3} {:>12.4}",
                p.mach,
                p.frozen.k_diagonal[rigid],
                p.tracked[0].diagonal_hz,
                p.tracked[0].frequency_hz,
                p.frozen.max_growth_rate_1_s()
            )?;
        }
    }
    let show = |v: Option<f64>| v.map_or("none in range".to_string(), |m| format!("Ma {m:.4}"));
    writeln!(
        stdout,
        "\nK(1,1) <= 0 first at:           {}",
        show(findings.stiffness_critical_mach)
    )?;
    writeln!(
        stdout,
        "M⁻¹K real eigenvalue <= 0 at:   {}",
        show(findings.divergence_mach)
    )?;
    writeln!(
        stdout,
        "M⁻¹K complex pair first at:     {}",
        show(findings.undamped_coalescence_mach)
    )?;
    writeln!(
        stdout,
        "first growth (σ > 0) at:        {}",
        show(findings.first_growth_mach)
    )?;
    Ok(())
}
