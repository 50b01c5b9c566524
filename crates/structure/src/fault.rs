//! Forced numerical failures, to test the failure paths of a run end to end.
//!
//! `hyperbeam run` reads `HYPERBEAM_INJECT_FAULT=<kind>@<t_s>` (e.g. `nonfinite@0.25`): from
//! flight time `t_s` on, the run meets the failure named by `kind`, through the same checks and
//! error paths a real one takes. Nothing else changes, so the recordings up to `t_s` are those of
//! the normal run.

use std::fmt;
use std::str::FromStr;
use std::sync::OnceLock;

/// The fault every frozen-time analysis of this process meets ([`inject_into_frozen_analyses`]).
static FROZEN_ANALYSES: OnceLock<InjectedFault> = OnceLock::new();

/// The testing hook for the commands that run no flight loop (`modes`, `sweep`, `figures`):
/// from now on every frozen-time analysis of [`crate::frozen`] at a time ≥ `fault.from_s`
/// (t = 0 in a speed or load sweep) meets `fault` (of kind `eigen`: the eigen-solve fails). Set
/// once per process; a second call is ignored. A run's loop takes its fault explicitly.
pub fn inject_into_frozen_analyses(fault: InjectedFault) {
    let _ = FROZEN_ANALYSES.set(fault);
}

/// The fault the frozen-time analyses meet, if one was injected.
pub(crate) fn frozen_analyses_fault() -> Option<&'static InjectedFault> {
    FROZEN_ANALYSES.get()
}

/// What goes wrong.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultKind {
    /// K(n, n), the stiffness of the last basis function, becomes NaN in the time integration;
    /// the state-matrix check reports it.
    NonFinite,
    /// The frozen-time eigen-solve on the tracking thread reports failure.
    EigenSolve,
    /// A_z(t) is multiplied by 10¹⁵ (a suddenly stiff system): both integrators shrink the step
    /// until it underflows.
    Stiff,
    /// The fast integrator's eigenframe is taken as ill-conditioned, so every interval from then
    /// on goes to its Magnus fallback (the run itself is meant to succeed).
    IllConditionedFrame,
}

/// A fault and the flight time it starts at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InjectedFault {
    /// What goes wrong.
    pub kind: FaultKind,
    /// From this flight time on (s).
    pub from_s: f64,
}

impl InjectedFault {
    /// The environment variable `hyperbeam run` reads.
    pub const VARIABLE: &'static str = "HYPERBEAM_INJECT_FAULT";

    /// The fault is active at flight time `t_s` with this kind.
    pub fn hits(fault: Option<&Self>, kind: FaultKind, t_s: f64) -> bool {
        fault.is_some_and(|f| f.kind == kind && t_s >= f.from_s)
    }
}

impl FromStr for InjectedFault {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let expected = "expected `<kind>@<t_s>` with kind nonfinite, eigen, stiff or frame and t_s ≥ 0, \
                        e.g. `nonfinite@0.25`";
        let (kind, t) = text
            .split_once('@')
            .ok_or_else(|| format!("`{text}`: {expected}"))?;
        let kind = match kind.trim() {
            "nonfinite" => FaultKind::NonFinite,
            "eigen" => FaultKind::EigenSolve,
            "stiff" => FaultKind::Stiff,
            "frame" => FaultKind::IllConditionedFrame,
            _ => return Err(format!("`{text}`: unknown kind `{kind}`; {expected}")),
        };
        match t.trim().parse::<f64>() {
            Ok(from_s) if from_s.is_finite() && from_s >= 0.0 => Ok(Self { kind, from_s }),
            _ => Err(format!("`{text}`: bad time `{t}`; {expected}")),
        }
    }
}

impl fmt::Display for InjectedFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.kind {
            FaultKind::NonFinite => "nonfinite",
            FaultKind::EigenSolve => "eigen",
            FaultKind::Stiff => "stiff",
            FaultKind::IllConditionedFrame => "frame",
        };
        write!(f, "{kind}@{}", self.from_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints() {
        for text in ["nonfinite@0.25", "eigen@0", "stiff@3.5", "frame@0.1"] {
            let fault: InjectedFault = text.parse().expect("valid");
            assert_eq!(fault.to_string(), text);
        }
        for bad in ["", "nonfinite", "nan@1", "stiff@-1", "stiff@inf", "eigen@x"] {
            assert!(bad.parse::<InjectedFault>().is_err(), "{bad}");
        }
    }
}
