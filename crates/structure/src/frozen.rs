//! Frozen-time studies: the modes at many flight states, tracked, and the speeds where
//! something first happens (docs/model.md §4, §9). One place for the `sweep` command, the
//! figures and the tests.
//!
//! - [`speed_sweep`]: a load at a list of Mach numbers, analysed in parallel, tracked by MAC in
//!   Mach order; [`along_flight`]: the same along a flight's times.
//! - [`SweepFindings`]: the first K(1,1) ≤ 0, divergence of M⁻¹K, growth and coalescence of a
//!   sweep, each by the predicate of [`FrozenModes`] (one criterion each).
//! - [`stiffness_zero_speed_m_s`]: the exact zero of Kⱼⱼ(v) = a + b·v² (the paper's critical
//!   speed); [`first_divergence_speed`]: bisection for the onset of divergence;
//!   [`boundary_identity`]: C + Cᵀ = 2v[ρφφ]₀ˡ.

use crate::assembly::{LoadState, StructuralModel};
use crate::error::{NumericalKind, StructureError};
use crate::fault::{FaultKind, InjectedFault, frozen_analyses_fault};
use crate::modal::{FrozenModes, analyze};
use crate::tracking::{ModeTracker, TrackedMode};
use rayon::prelude::*;
use trajectory::Flight;

/// One frozen-time analysis of a study, with its modes numbered through the study.
#[derive(Clone, Debug)]
pub struct FrozenPoint {
    /// Time (s); 0 in a speed sweep.
    pub t_s: f64,
    /// Mach.
    pub mach: f64,
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// The analysis.
    pub frozen: FrozenModes,
    /// Its modes, tracked by MAC from the previous point (elastic by number, then rigid).
    pub tracked: Vec<TrackedMode>,
}

/// The frozen-time analysis of `model` at `load`; `t_s` names the time in errors.
pub fn analyze_load(
    model: &StructuralModel,
    load: &LoadState,
    t_s: f64,
) -> Result<FrozenModes, StructureError> {
    model.check_thermal(t_s, &load.thermal_weights)?;
    if InjectedFault::hits(frozen_analyses_fault(), FaultKind::EigenSolve, t_s) {
        return Err(StructureError::numerical(
            t_s,
            NumericalKind::EigenSolve,
            format!(
                "frozen-time analysis: eigen-solve of the {0}x{0} state matrix failed (injected \
                 fault)",
                2 * model.dof()
            ),
        ));
    }
    analyze(&model.assemble(load), model.basis().rigid_count(), t_s)
}

/// A frozen-time speed sweep: the load `base` at each Mach (speed = Mach·`sound_m_s`) with the
/// thermal weights `weights(Mach)`, analysed in parallel and tracked in Mach order.
pub fn speed_sweep(
    model: &StructuralModel,
    base: &LoadState,
    sound_m_s: f64,
    machs: &[f64],
    weights: &(dyn Fn(f64) -> Vec<f64> + Sync),
) -> Result<Vec<FrozenPoint>, StructureError> {
    let loads: Vec<LoadState> = machs
        .iter()
        .map(|&mach| LoadState {
            speed_m_s: mach * sound_m_s,
            mach,
            thermal_weights: weights(mach),
            ..base.clone()
        })
        .collect();
    load_sweep(model, &loads)
}

/// A frozen-time sweep over any loads (in sweep order): analysed in parallel, tracked in order.
pub fn load_sweep(
    model: &StructuralModel,
    loads: &[LoadState],
) -> Result<Vec<FrozenPoint>, StructureError> {
    let frozen = loads
        .par_iter()
        .map(|load| analyze_load(model, load, 0.0))
        .collect::<Result<Vec<_>, _>>()?;
    let mut tracker = ModeTracker::new();
    let rigid = model.basis().rigid_count();
    Ok(loads
        .iter()
        .zip(frozen)
        .map(|(load, frozen)| FrozenPoint {
            t_s: 0.0,
            mach: load.mach,
            speed_m_s: load.speed_m_s,
            tracked: tracker.track(&frozen, rigid),
            frozen,
        })
        .collect())
}

/// Frozen-time analyses along `flight` at `times` (tracked in time order). With
/// `hold_speed_m_s` the speed is held at that value while acceleration, fuel and heating follow
/// the flight (the paper's §2.2 parameter study: v = 0 with v̇ = 45 m/s²); Mach is then the held
/// speed's.
pub fn along_flight(
    flight: &Flight,
    model: &StructuralModel,
    times: &[f64],
    hold_speed_m_s: Option<f64>,
) -> Result<Vec<FrozenPoint>, StructureError> {
    let rigid = model.basis().rigid_count();
    let mut integrator = flight.integrator();
    let mut tracker = ModeTracker::new();
    let mut out = Vec::with_capacity(times.len());
    for &t in times {
        let f = integrator
            .state_at(t)
            .map_err(|cause| StructureError::Flight { t_s: t, cause })?;
        let mut load = LoadState {
            speed_m_s: hold_speed_m_s.unwrap_or(f.speed_m_s),
            ..LoadState::from_flight(&f)
        };
        let mach = if f.speed_m_s > 0.0 {
            f.mach * load.speed_m_s / f.speed_m_s
        } else {
            load.speed_m_s / f.speed_of_sound_m_s
        };
        load.mach = mach;
        let frozen = analyze_load(model, &load, t)?;
        out.push(FrozenPoint {
            t_s: t,
            mach,
            speed_m_s: load.speed_m_s,
            tracked: tracker.track(&frozen, rigid),
            frozen,
        });
    }
    Ok(out)
}

/// Where a sweep first shows each event (the Mach of the first point with it), None when no
/// point does.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SweepFindings {
    /// K(1,1) ≤ 0 (the paper's critical speed, diagonal metric).
    pub stiffness_critical_mach: Option<f64>,
    /// M⁻¹K has a real eigenvalue ≤ 0 ([`FrozenModes::is_divergent`]).
    pub divergence_mach: Option<f64>,
    /// An elastic mode grows ([`FrozenModes::grows`]).
    pub first_growth_mach: Option<f64>,
    /// Two elastic eigenvalues of M⁻¹K coalesced into a complex pair
    /// ([`FrozenModes::undamped_coalesced`]).
    pub undamped_coalescence_mach: Option<f64>,
}

impl SweepFindings {
    /// The findings of `points` (in sweep order); `rigid` rigid functions precede elastic
    /// function 1.
    pub fn of(points: &[FrozenPoint], rigid: usize) -> Self {
        let first = |event: &dyn Fn(&FrozenModes) -> bool| {
            points.iter().find(|p| event(&p.frozen)).map(|p| p.mach)
        };
        Self {
            stiffness_critical_mach: first(&|f| f.k_diagonal[rigid] <= 0.0),
            divergence_mach: first(&FrozenModes::is_divergent),
            first_growth_mach: first(&FrozenModes::grows),
            undamped_coalescence_mach: first(&FrozenModes::undamped_coalesced),
        }
    }
}

/// Where a sweep over any one load first shows each event: the swept value of the first point
/// with it, None when no point does.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadFindings {
    /// K(1,1) ≤ 0 (elastic function 1).
    pub stiffness_critical: Option<f64>,
    /// M⁻¹K has a real eigenvalue ≤ 0, rigid modes counted, rigid-body zeros excluded
    /// ([`FrozenModes::diverges_counting_rigid`]).
    pub divergence: Option<f64>,
    /// An elastic mode grows ([`FrozenModes::grows`]).
    pub first_growth: Option<f64>,
    /// Two elastic eigenvalues of M⁻¹K coalesced into a complex pair.
    pub undamped_coalescence: Option<f64>,
}

impl LoadFindings {
    /// The findings of `points` at the swept `values` (one per point, in sweep order).
    pub fn of(points: &[FrozenPoint], values: &[f64], rigid: usize) -> Self {
        assert_eq!(points.len(), values.len(), "one swept value per point");
        let first = |event: &dyn Fn(&FrozenModes) -> bool| {
            points
                .iter()
                .zip(values)
                .find(|(p, _)| event(&p.frozen))
                .map(|(_, &v)| v)
        };
        Self {
            stiffness_critical: first(&|f| f.k_diagonal[rigid] <= 0.0),
            divergence: first(&FrozenModes::diverges_counting_rigid),
            first_growth: first(&FrozenModes::grows),
            undamped_coalescence: first(&FrozenModes::undamped_coalesced),
        }
    }
}

/// The speed at which Kⱼⱼ (elastic basis function `j`, 0-based) is zero at acceleration 0.
/// Kⱼⱼ(v) = a + b·v² is affine in v², so v = √(−a/b) exactly from two assemblies; None when
/// Kⱼⱼ does not fall with speed.
pub fn stiffness_zero_speed_m_s(
    model: &StructuralModel,
    base: &LoadState,
    j: usize,
) -> Option<f64> {
    let index = model.basis().rigid_count() + j;
    let k_at = |v: f64| {
        model
            .assemble(&LoadState {
                speed_m_s: v,
                accel_m_s2: 0.0,
                ..base.clone()
            })
            .stiffness[(index, index)]
    };
    let probe = 1000.0;
    let a = k_at(0.0);
    let b = (k_at(probe) - a) / (probe * probe);
    (a > 0.0 && b < 0.0).then(|| (-a / b).sqrt())
}

/// The first point of [lo, hi] where `event` holds, by bisection (false at lo, true at hi),
/// `halvings` times: the upper end of the last bracket. None when [lo, hi] does not bracket.
pub fn bisect<E>(
    lo: f64,
    hi: f64,
    halvings: u32,
    event: impl Fn(f64) -> Result<bool, E>,
) -> Result<Option<f64>, E> {
    let (mut lo, mut hi) = (lo, hi);
    if event(lo)? || !event(hi)? {
        return Ok(None);
    }
    for _ in 0..halvings {
        let mid = 0.5 * (lo + hi);
        if event(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(hi))
}

/// The speed in [lo, hi] (m/s) where M⁻¹K of `model` at `base` first diverges, by
/// [`bisect`] with `halvings` halvings; None when [lo, hi] does not bracket it.
pub fn first_divergence_speed(
    model: &StructuralModel,
    base: &LoadState,
    (lo, hi): (f64, f64),
    halvings: u32,
) -> Result<Option<f64>, StructureError> {
    bisect(lo, hi, halvings, |v| {
        let load = LoadState {
            speed_m_s: v,
            ..base.clone()
        };
        Ok(analyze_load(model, &load, 0.0)?.is_divergent())
    })
}

/// The boundary identity of the transport terms at `load` (docs/model.md §9).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryIdentity {
    /// ‖(C + Cᵀ) − 2v[ρφφ]₀ˡ‖ / ‖C + Cᵀ‖.
    pub residual: f64,
    /// ‖C + Cᵀ‖/‖C‖: the non-skew share of C (zero for a purely gyroscopic C).
    pub symmetric_share: f64,
}

/// C + Cᵀ = 2v[ρφφ]₀ˡ checked at `load`.
pub fn boundary_identity(model: &StructuralModel, load: &LoadState) -> BoundaryIdentity {
    let c = model.assemble(load).damping;
    let sym = &c + c.transpose();
    let rhs = 2.0 * load.speed_m_s * model.boundary_matrix(load);
    BoundaryIdentity {
        residual: (&sym - rhs).norm() / sym.norm().max(f64::MIN_POSITIVE),
        symmetric_share: sym.norm() / c.norm().max(f64::MIN_POSITIVE),
    }
}
