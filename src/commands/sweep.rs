//! `hyperbeam sweep`: the frozen-time modes over a range of one load — Mach, v̇ or fuel —
//! tracked, and where K(1,1) ≤ 0, divergence, growth and coalescence first show
//! ([`SweepFindings`] in Mach, [`LoadFindings`] in the swept load).

use super::modes_table::mode_json;
use super::output;
use super::state::{LoadKey, Setting, StateArgs};
use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;
use serde_json::json;
use std::io::Write;
use std::process::ExitCode;
use structure::frozen::{FrozenPoint, LoadFindings, SweepFindings, load_sweep, speed_sweep};

/// `hyperbeam sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    state: StateArgs,
    /// Mach: a range START:STOP:STEP, or one value when `--accel-m-s2` or `--fuel-kg-m` is
    /// the range (default 0).
    #[arg(long)]
    mach: Option<String>,
    /// Print JSON `{"rows": [...], "summary": {...}}`.
    #[arg(long, conflicts_with = "csv")]
    json: bool,
    /// Print CSV.
    #[arg(long)]
    csv: bool,
}

/// One row of `--json`.
#[derive(Serialize)]
struct SweepRow {
    /// T = v̇·∫ρ at the point (N; absent in a Mach sweep).
    #[serde(skip_serializing_if = "Option::is_none")]
    thrust_n: Option<f64>,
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
        let mach = self
            .mach
            .as_deref()
            .map(|text| Setting::parse(LoadKey::Mach, text))
            .transpose()?;
        let one_mach = match &mach {
            Some(Setting::Value(m)) => Some(*m),
            _ => None,
        };
        let mut case = self.state.case(one_mach, None)?;
        if let Some(Setting::Range(values)) = &mach {
            case.ranges.insert(0, (LoadKey::Mach, values.clone()));
        }
        let (key, values) = match case.ranges.as_slice() {
            [one] => one.clone(),
            [] => bail!(
                "give one range START:STOP:STEP: --mach, --accel-m-s2 or --fuel-kg-m (e.g. --mach 0:7:0.01)"
            ),
            many => bail!(
                "only one range at a time: {} are ranges",
                many.iter()
                    .map(|(k, _)| format!("--{}", k.option()))
                    .collect::<Vec<_>>()
                    .join(" and ")
            ),
        };
        let fixed_mach = mach.as_ref().map_or(0.0, Setting::first);
        let sound = case.sound_m_s;
        let rigid = case.model.basis().rigid_count();
        let points = if key == LoadKey::Mach {
            let weights = case.base.thermal_weights.clone();
            speed_sweep(&case.model, &case.base, sound, &values, &|_| {
                weights.clone()
            })?
        } else {
            let loads: Vec<_> = values
                .iter()
                .map(|&v| case.at(fixed_mach, key, v))
                .collect();
            load_sweep(&case.model, &loads)?
        };
        let findings = SweepFindings::of(&points, rigid);
        let load_findings =
            (key != LoadKey::Mach).then(|| (key, LoadFindings::of(&points, &values, rigid)));
        let mut stdout = output::stdout();
        if self.csv {
            write!(stdout, "{}", csv(&points, rigid, key, &values))?;
        } else if self.json {
            let mut summary = json!({
                "critical_mach_diagonal": findings.stiffness_critical_mach,
                "divergence_mach": findings.divergence_mach,
                "first_growth_mach": findings.first_growth_mach,
                "undamped_coalescence_mach": findings.undamped_coalescence_mach,
                "points": values.len(),
                "speed_of_sound_m_s": sound,
            });
            if let Some((key, f)) = &load_findings {
                let k = key.name();
                summary["swept"] = json!(k);
                summary[format!("critical_{k}_diagonal")] = json!(f.stiffness_critical);
                summary[format!("divergence_{k}")] = json!(f.divergence);
                summary[format!("first_growth_{k}")] = json!(f.first_growth);
                summary[format!("undamped_coalescence_{k}")] = json!(f.undamped_coalescence);
            }
            let rows = points
                .iter()
                .zip(&values)
                .map(|(p, &value)| {
                    let row = SweepRow {
                        thrust_n: (key != LoadKey::Mach)
                            .then(|| case.model.thrust_n(&case.at(fixed_mach, key, value))),
                        mach: p.mach,
                        speed_m_s: p.speed_m_s,
                        divergent: p.frozen.is_divergent(),
                        max_growth_rate_1_s: p.frozen.max_growth_rate_1_s(),
                        k_diagonal: p.frozen.k_diagonal.clone(),
                        modes: p.tracked.iter().map(mode_json).collect(),
                    };
                    let mut row = serde_json::to_value(row)?;
                    if key != LoadKey::Mach {
                        row[key.name()] = json!(value);
                    }
                    Ok(row)
                })
                .collect::<Result<Vec<_>>>()?;
            writeln!(
                stdout,
                "{}",
                serde_json::to_string(&json!({ "rows": rows, "summary": summary }))?
            )?;
        } else {
            print_text(
                &mut stdout,
                &case.label,
                &points,
                rigid,
                &findings,
                load_findings.as_ref(),
                &values,
            )?;
        }
        stdout.flush()?;
        Ok(ExitCode::SUCCESS)
    }
}

/// The sweep as CSV: K(1,1), K(2,2), σ_max, divergence and the three frequencies and σ of
/// every tracked mode.
fn csv(points: &[FrozenPoint], rigid: usize, key: LoadKey, values: &[f64]) -> String {
    let n = points.first().map_or(0, |p| p.tracked.len());
    let swept = key != LoadKey::Mach;
    let mut header = String::new();
    if swept {
        header.push_str(key.name());
        header.push(',');
    }
    header.push_str("mach,speed_m_s,k11,k22,max_growth_rate_1_s,divergent");
    for j in 1..=n {
        header.push_str(&format!(
            ",f{j}_diagonal_hz,f{j}_undamped_hz,f{j}_hz,sigma{j}_1_s"
        ));
    }
    let mut out = String::with_capacity(points.len() * 200);
    out.push_str(&header);
    out.push('\n');
    for (p, value) in points.iter().zip(values) {
        let f = &p.frozen;
        if swept {
            out.push_str(&format!("{value},"));
        }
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
    load_findings: Option<&(LoadKey, LoadFindings)>,
    values: &[f64],
) -> std::io::Result<()> {
    writeln!(stdout, "{label}")?;
    let column = match load_findings {
        Some((key, _)) => key.name(),
        None => "Mach",
    };
    writeln!(
        stdout,
        "{:>10} {:>12} {:>12} {:>12} {:>12}",
        column, "K(1,1)", "f1 diag Hz", "f1 full Hz", "max σ 1/s"
    )?;
    let every = (points.len() / 40).max(1);
    for (i, (p, value)) in points.iter().zip(values).enumerate() {
        if i % every == 0 || i + 1 == points.len() {
            writeln!(
                stdout,
                "{:>10.3} {:>12.4e} {:>12.3} {:>12.3} {:>12.4}",
                value,
                p.frozen.k_diagonal[rigid],
                p.tracked[0].diagonal_hz,
                p.tracked[0].frequency_hz,
                p.frozen.max_growth_rate_1_s()
            )?;
        }
    }
    if let Some((key, f)) = load_findings {
        let show = |v: Option<f64>| {
            v.map_or("none in range".to_string(), |m| {
                format!("{} = {m:.6}", key.name())
            })
        };
        writeln!(
            stdout,
            "\nK(1,1) <= 0 first at:           {}",
            show(f.stiffness_critical)
        )?;
        writeln!(
            stdout,
            "M⁻¹K real eigenvalue <= 0 at:   {} (rigid modes counted)",
            show(f.divergence)
        )?;
        writeln!(
            stdout,
            "M⁻¹K complex pair first at:     {}",
            show(f.undamped_coalescence)
        )?;
        writeln!(
            stdout,
            "first growth (σ > 0) at:        {}",
            show(f.first_growth)
        )?;
        return Ok(());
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
