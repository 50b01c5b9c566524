//! How the validation page formats its numbers (one place, so the tests can format as the page
//! does).

use super::paper::SWEEP_END_MACH;
use structure::simulation::FlightInstant;

/// Format of a Mach number on the page.
pub fn fmt_mach(m: f64) -> String {
    format!("{m:.3}")
}

/// Format of a frequency on the page.
pub fn fmt_hz(f: f64) -> String {
    format!("{f:.2}")
}

/// Format of λⱼl on the page.
pub fn fmt_lambda(l: f64) -> String {
    format!("{l:.10}")
}

/// Format of the divergence speed γ on the page.
pub fn fmt_gamma(g: f64) -> String {
    format!("{g:.6}")
}

/// Format of a relative difference or residual on the page.
pub fn fmt_rel(r: f64) -> String {
    format!("{r:.1e}")
}

/// "Ma …", or that there is none in the sweep.
pub(super) fn fmt_opt_mach(m: Option<f64>) -> String {
    m.map_or_else(
        || format!("none up to Ma {SWEEP_END_MACH}"),
        |m| format!("Ma {}", fmt_mach(m)),
    )
}

/// "t = … s, Ma …" of an instant of a run, or "none".
pub(super) fn fmt_instant(i: &Option<FlightInstant>) -> String {
    i.as_ref().map_or_else(
        || "none".into(),
        |i| format!("t = {:.3} s, Ma {}", i.time_s, fmt_mach(i.mach)),
    )
}

/// Relative change hot/cold − 1 in percent, signed.
pub(super) fn pct(hot: f64, cold: f64) -> String {
    format!("{:+.2} %", 100.0 * (hot / cold - 1.0))
}
