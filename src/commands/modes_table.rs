//! The tracked modes as the frozen-time commands print them (JSON object, text table).

use serde_json::json;
use std::io::Write;
use structure::ModeKind;
use structure::tracking::TrackedMode;

/// One tracked mode as a JSON object (the shape is not printed).
pub fn mode_json(m: &TrackedMode) -> serde_json::Value {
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

/// The modes as a text table: the three frequencies, σ and ζ.
pub fn print_modes_table(stdout: &mut impl Write, modes: &[TrackedMode]) -> std::io::Result<()> {
    writeln!(
        stdout,
        "{:>5}  {:<8} {:>12} {:>12} {:>12} {:>12} {:>10}",
        "mode", "kind", "diagonal Hz", "undamped Hz", "full Hz", "growth 1/s", "damping"
    )?;
    for m in modes {
        let kind = match m.kind {
            ModeKind::Elastic => "elastic",
            ModeKind::Rigid => "rigid",
        };
        writeln!(
            stdout,
            "{:>5}  {:<8} {:>12.3} {:>12.3} {:>12.3} {:>12.4} {:>10.4}",
            m.mode,
            kind,
            m.diagonal_hz,
            m.undamped_hz,
            m.frequency_hz,
            m.growth_rate_1_s,
            m.damping_ratio
        )?;
    }
    Ok(())
}
