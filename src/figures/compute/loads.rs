//! The loads on a uniform free-free beam (EI = ρA = l = 1, width 1): Beal's follower flutter,
//! the piston-theory strip's flutter boundary and the dead thrust's rigid pitch, each converging
//! in the number of modes (docs/model.md §3.8–3.9).

use anyhow::Result;
use structure::frozen::analyze_load;
use structure::reference::uniform_loaded_model;
use structure::terms::aerodynamic::PistonFactors;
use structure::{Aerodynamics, BasisKind, LoadState, ThrustModel};

/// The mode counts of the convergence tables.
pub const LOAD_MODES: [usize; 5] = [4, 6, 8, 10, 14];

/// One converged quantity at one truncation.
#[derive(Clone, Copy, Debug)]
pub struct AtModes {
    /// Elastic modes.
    pub modes: usize,
    /// The value.
    pub value: f64,
}

/// What the page reports of the loads.
#[derive(Clone, Debug)]
pub struct LoadChecks {
    /// Follower thrust: T l²/EI where modes 1 and 2 coalesce.
    pub beal: Vec<AtModes>,
    /// Piston theory, stiffness only: λ = 4qbl³/(βEI) where modes 1 and 2 coalesce.
    pub strip: Vec<AtModes>,
    /// Dead thrust at T l²/EI = 1e-3, rigid-body functions and 10 modes: the lowest eigenvalue
    /// of M⁻¹K (the rigid pitch's; its Rayleigh quotient is −6·T l²/EI).
    pub dead_pitch_eigenvalue: f64,
    /// The same thrust: some eigenvalue of M⁻¹K real and ≤ 0, rigid modes counted.
    pub dead_diverges: bool,
}

/// The first point of [lo, hi] where `event` holds, to 1e-10 of hi.
fn bisect(mut lo: f64, mut hi: f64, event: impl Fn(f64) -> Result<bool>) -> Result<f64> {
    while hi - lo > 1e-10 * hi {
        let mid = 0.5 * (lo + hi);
        if event(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(hi)
}

/// The loads' checks.
pub fn load_checks() -> Result<LoadChecks> {
    let mut beal = Vec::new();
    let mut strip = Vec::new();
    for modes in LOAD_MODES {
        let model = uniform_loaded_model(
            BasisKind::Paper,
            ThrustModel::Follower,
            Aerodynamics::None,
            modes,
        );
        let value = bisect(50.0, 200.0, |a| {
            let load = LoadState {
                accel_m_s2: a,
                ..Default::default()
            };
            Ok(analyze_load(&model, &load, 0.0)?.undamped_coalesced())
        })?;
        beal.push(AtModes { modes, value });
        let model = uniform_loaded_model(
            BasisKind::Paper,
            ThrustModel::Paper,
            Aerodynamics::PistonTheory,
            modes,
        );
        let at = |v: f64| LoadState {
            speed_m_s: v,
            mach: 3.0,
            ..Default::default()
        };
        let v = bisect(1.0, 100.0, |v| {
            Ok(analyze_load(&model, &at(v), 0.0)?.undamped_coalesced())
        })?;
        strip.push(AtModes {
            modes,
            value: 4.0 * PistonFactors::at(&at(v)).q_over_beta_pa,
        });
    }
    let model = uniform_loaded_model(
        BasisKind::WithRigidModes,
        ThrustModel::Dead,
        Aerodynamics::None,
        10,
    );
    let load = LoadState {
        accel_m_s2: 1e-3,
        ..Default::default()
    };
    let frozen = analyze_load(&model, &load, 0.0)?;
    Ok(LoadChecks {
        beal,
        strip,
        dead_pitch_eigenvalue: frozen
            .undamped
            .iter()
            .map(|u| u.eigenvalue.re)
            .fold(f64::INFINITY, f64::min),
        dead_diverges: frozen.diverges_counting_rigid(),
    })
}
