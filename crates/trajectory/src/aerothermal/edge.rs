//! The inviscid state at the boundary-layer edge over a flat surface inclined by δ to the free
//! stream (δ > 0 windward/compression, δ < 0 leeward/expansion). Calorically perfect air,
//! γ = 1.4; all relations from NACA Report 1135 (Ames Research Staff, 1953). The report's
//! equation numbers are given for the θ–β–M set (138–150) and ν(M) (171); the individual ratios
//! below are the standard forms of that set.
//!
//! **Oblique shock** (δ > 0, attached). The wave angle β solves the θ–β–M relation
//! tan δ = 2 cot β (M² sin²β − 1)/(M²(γ + cos 2β) + 2) (eqs. 138–150), on the weak branch
//! μ < β ≤ β_m between the Mach angle μ = asin(1/M) and the wave angle of maximum deflection
//! sin²β_m = [(γ+1)M² − 4 + √((γ+1)((γ+1)M⁴ + 8(γ−1)M² + 16))]/(4γM²) (the report's
//! maximum-deflection relation, same set). With M₁ₙ = M sin β (the normal-shock relations applied
//! to the normal component): p₂/p₁ = (2γM₁ₙ² − (γ−1))/(γ+1),
//! ρ₂/ρ₁ = (γ+1)M₁ₙ²/((γ−1)M₁ₙ² + 2), T₂/T₁ = (p₂/p₁)/(ρ₂/ρ₁),
//! M₂ₙ² = ((γ−1)M₁ₙ² + 2)/(2γM₁ₙ² − (γ−1)) and M₂ = M₂ₙ/sin(β − δ). The root is found
//! by Newton's method on g(β) = 2 cot β (M² sin²β − 1) − tan δ (M²(γ + cos 2β) + 2), kept inside
//! the bracket [μ, β_m] (bisection when a step would leave it); g(μ) < 0 < g(β_m) for
//! 0 < δ < δ_max, and g has a single root there. A warm start (the previous β) is accepted.
//!
//! **Detached shock** (δ > δ_max(M) = θ(β_m)): an error, or with
//! [`DetachedShockPolicy::NormalShock`] the state behind a normal shock (total pressure
//! p₀₂ = p₀∞·(p₀₂/p₀₁), the report's normal-shock total-pressure ratio) expanded isentropically to the modified-Newtonian surface
//! pressure p_e = p∞ + (p₀₂ − p∞) sin²δ (Lees' modified Newtonian; Anderson, *Hypersonic and
//! High-Temperature Gas Dynamics*, 2nd ed., §3.3): p₀₂ at δ = 90°, close to p∞ for shallow
//! surfaces. That is the "normal-shock entropy layer" assumption of engineering heating codes
//! for surfaces behind a blunt, detached shock. It is *not* continuous with the attached branch
//! at δ_max.
//!
//! **Prandtl–Meyer expansion** (δ < 0): ν(M) = √((γ+1)/(γ−1)) atan √((γ−1)(M²−1)/(γ+1)) −
//! atan √(M² − 1) (eq. 171), ν(M_e) = ν(M∞) + |δ|, inverted by bracketed Newton in M;
//! isentropic: T_e = T₀/(1 + (γ−1)/2·M_e²), p_e = p∞(T_e/T∞)^(γ/(γ−1)) (isentropic relations). Beyond
//! ν_max = (π/2)(√6 − 1) = 130.454° the flow would expand to vacuum: an error.
//!
//! **Subsonic free stream** (M∞ ≤ 1): these are supersonic methods; the edge is taken as the free
//! stream and the inclination is ignored (regime [`EdgeRegime::Subsonic`]); heating there is
//! small (T₀ − T∞ ≤ 0.2 T∞).
//!
//! Total temperature is conserved across the shock and the expansion (adiabatic flow).

use crate::TrajectoryError;
use crate::us76::GAMMA;

use super::freestream::{FreeStream, GAS_CONSTANT_J_KG_K};

/// ν_max = (π/2)(√((γ+1)/(γ−1)) − 1) for γ = 1.4 (rad), ≈ 130.454°.
pub const PRANDTL_MEYER_MAX_RAD: f64 = 0.5 * std::f64::consts::PI * (2.449_489_742_783_178 - 1.0);

/// What to do when the inclination exceeds the attached-shock limit. Always explicit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DetachedShockPolicy {
    /// Return [`TrajectoryError::DetachedShock`] (the default).
    #[default]
    Error,
    /// Use the normal-shock state expanded to the modified-Newtonian pressure (module doc).
    NormalShock,
}

/// Which relation produced the edge state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EdgeRegime {
    /// M∞ ≤ 1: the free stream, inclination ignored.
    Subsonic,
    /// δ = 0 at supersonic speed: the free stream.
    FreeStream,
    /// Attached weak oblique shock.
    ObliqueShock,
    /// Detached shock, normal-shock entropy layer ([`DetachedShockPolicy::NormalShock`]).
    NormalShock,
    /// Prandtl–Meyer expansion.
    Expansion,
}

/// The inviscid state at the boundary-layer edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeState {
    /// Edge Mach number M_e.
    pub mach: f64,
    /// Edge static temperature T_e (K).
    pub temperature_k: f64,
    /// Edge static pressure p_e (Pa).
    pub pressure_pa: f64,
    /// Edge density ρ_e = p_e/(R T_e) (kg/m³).
    pub density_kg_m3: f64,
    /// Edge speed u_e = M_e √(γ R T_e) (m/s).
    pub speed_m_s: f64,
    /// Which relation produced it.
    pub regime: EdgeRegime,
    /// Oblique-shock wave angle β (rad) when `regime` is `ObliqueShock`, else NaN; pass it back
    /// as a warm start.
    pub wave_angle_rad: f64,
}

impl EdgeState {
    fn from_static(mach: f64, temperature_k: f64, pressure_pa: f64, regime: EdgeRegime) -> Self {
        EdgeState {
            mach,
            temperature_k,
            pressure_pa,
            density_kg_m3: pressure_pa / (GAS_CONSTANT_J_KG_K * temperature_k),
            speed_m_s: mach * (GAMMA * GAS_CONSTANT_J_KG_K * temperature_k).sqrt(),
            regime,
            wave_angle_rad: f64::NAN,
        }
    }

    /// Total temperature T_e(1 + (γ−1)/2·M_e²) (K); equals the free stream's.
    pub fn total_temperature_k(&self) -> f64 {
        super::freestream::total_temperature_k(self.temperature_k, self.mach)
    }
}

/// The edge state over a surface inclined by `inclination_deg` (module doc for the rules).
pub fn edge_state(
    free: &FreeStream,
    inclination_deg: f64,
    policy: DetachedShockPolicy,
) -> Result<EdgeState, TrajectoryError> {
    edge_state_warm(free, inclination_deg, policy, None)
}

/// [`edge_state`] with an optional warm start for the oblique-shock wave angle (rad), e.g. the
/// `wave_angle_rad` of the previous call; ignored when outside the bracket.
pub fn edge_state_warm(
    free: &FreeStream,
    inclination_deg: f64,
    policy: DetachedShockPolicy,
    wave_angle_guess_rad: Option<f64>,
) -> Result<EdgeState, TrajectoryError> {
    if !(inclination_deg.is_finite() && inclination_deg.abs() < 90.0) {
        return Err(TrajectoryError::InvalidAerothermal {
            quantity: "inclination_deg",
            value: inclination_deg,
            expected: "a finite inclination with |δ| < 90°",
        });
    }
    let (m, t, p) = (free.mach, free.temperature_k, free.pressure_pa);
    if m <= 1.0 {
        return Ok(EdgeState::from_static(m, t, p, EdgeRegime::Subsonic));
    }
    let delta = inclination_deg.to_radians();
    if delta == 0.0 {
        return Ok(EdgeState::from_static(m, t, p, EdgeRegime::FreeStream));
    }
    if delta < 0.0 {
        return expansion(free, inclination_deg);
    }
    let beta_max = max_deflection_wave_angle_rad(m);
    let delta_max = deflection_rad(m, beta_max);
    if delta > delta_max {
        return match policy {
            DetachedShockPolicy::Error => Err(TrajectoryError::DetachedShock {
                mach: m,
                inclination_deg,
                max_deflection_deg: delta_max.to_degrees(),
            }),
            DetachedShockPolicy::NormalShock => Ok(normal_shock_layer(free, delta)),
        };
    }
    let beta = weak_wave_angle_rad(m, delta, beta_max, wave_angle_guess_rad);
    let mut edge = behind_oblique_shock(free, delta, beta);
    edge.wave_angle_rad = beta;
    Ok(edge)
}

/// Flow deflection θ(β) of an oblique shock of wave angle β at Mach M (rad), NACA 1135 θ–β–M.
pub fn deflection_rad(mach: f64, beta_rad: f64) -> f64 {
    let m2 = mach * mach;
    let s = beta_rad.sin();
    (2.0 / beta_rad.tan() * (m2 * s * s - 1.0) / (m2 * (GAMMA + (2.0 * beta_rad).cos()) + 2.0))
        .atan()
}

/// Wave angle β_m of maximum deflection at Mach M > 1 (rad) (module doc).
pub fn max_deflection_wave_angle_rad(mach: f64) -> f64 {
    let g = GAMMA;
    let m2 = mach * mach;
    let root = ((g + 1.0) * ((g + 1.0) * m2 * m2 + 8.0 * (g - 1.0) * m2 + 16.0)).sqrt();
    let sin2 = ((g + 1.0) * m2 - 4.0 + root) / (4.0 * g * m2);
    sin2.min(1.0).sqrt().asin()
}

/// The weak-shock wave angle for 0 < δ ≤ θ(β_max): safeguarded Newton on
/// g(β) = 2 cot β (M² sin²β − 1) − tan δ (M²(γ + cos 2β) + 2) in [μ, β_max].
pub fn weak_wave_angle_rad(
    mach: f64,
    delta_rad: f64,
    beta_max_rad: f64,
    guess: Option<f64>,
) -> f64 {
    let m2 = mach * mach;
    let tan_delta = delta_rad.tan();
    let g = |b: f64| {
        let s = b.sin();
        2.0 / b.tan() * (m2 * s * s - 1.0) - tan_delta * (m2 * (GAMMA + (2.0 * b).cos()) + 2.0)
    };
    let dg = |b: f64| {
        let s = b.sin();
        2.0 * (1.0 / (s * s) - m2 + 2.0 * m2 * b.cos().powi(2))
            + 2.0 * tan_delta * m2 * (2.0 * b).sin()
    };
    let (mut lo, mut hi) = ((1.0 / mach).asin(), beta_max_rad);
    let mut beta = match guess {
        Some(b) if b > lo && b < hi => b,
        // Linear theory, β − μ ≈ δ·(γ+1)M²/(4(M²−1)) to first order, clamped into the bracket.
        _ => (lo + delta_rad * (GAMMA + 1.0) * m2 / (4.0 * (m2 - 1.0))).min(0.5 * (lo + hi)),
    };
    for _ in 0..100 {
        let value = g(beta);
        if value < 0.0 {
            lo = beta;
        } else {
            hi = beta;
        }
        let step = value / dg(beta);
        let mut next = beta - step;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - beta).abs() <= 1e-15 * beta || hi - lo <= 1e-15 * hi {
            return next;
        }
        beta = next;
    }
    beta
}

/// The state behind an oblique shock of wave angle β turning the flow by δ (module doc).
fn behind_oblique_shock(free: &FreeStream, delta_rad: f64, beta_rad: f64) -> EdgeState {
    let g = GAMMA;
    let mn2 = (free.mach * beta_rad.sin()).powi(2);
    let pressure_ratio = (2.0 * g * mn2 - (g - 1.0)) / (g + 1.0);
    let density_ratio = (g + 1.0) * mn2 / ((g - 1.0) * mn2 + 2.0);
    let temperature_k = free.temperature_k * pressure_ratio / density_ratio;
    let m2n = (((g - 1.0) * mn2 + 2.0) / (2.0 * g * mn2 - (g - 1.0))).sqrt();
    let mach = m2n / (beta_rad - delta_rad).sin();
    EdgeState::from_static(
        mach,
        temperature_k,
        free.pressure_pa * pressure_ratio,
        EdgeRegime::ObliqueShock,
    )
}

/// Normal shock, then isentropic expansion from (p₀₂, T₀) to p_e = p∞ + (p₀₂ − p∞) sin²δ.
fn normal_shock_layer(free: &FreeStream, delta_rad: f64) -> EdgeState {
    let g = GAMMA;
    let m2 = free.mach * free.mach;
    let exponent = g / (g - 1.0);
    let p01 = free.pressure_pa * (1.0 + 0.5 * (g - 1.0) * m2).powf(exponent);
    // Normal-shock total-pressure ratio (NACA 1135): p₀₂/p₀₁ = [(γ+1)M²/((γ−1)M² + 2)]^(γ/(γ−1)) [(γ+1)/(2γM² − (γ−1))]^(1/(γ−1))
    let p02 = p01
        * ((g + 1.0) * m2 / ((g - 1.0) * m2 + 2.0)).powf(exponent)
        * ((g + 1.0) / (2.0 * g * m2 - (g - 1.0))).powf(1.0 / (g - 1.0));
    let pressure_pa = free.pressure_pa + (p02 - free.pressure_pa) * delta_rad.sin().powi(2);
    let t0 = free.total_temperature_k;
    let ratio = (p02 / pressure_pa).max(1.0).powf(1.0 / exponent); // T₀/T_e
    let mach = (2.0 / (g - 1.0) * (ratio - 1.0)).sqrt();
    EdgeState::from_static(mach, t0 / ratio, pressure_pa, EdgeRegime::NormalShock)
}

/// Prandtl–Meyer function ν(M) (rad), eq. 171; 0 at M ≤ 1.
pub fn prandtl_meyer_rad(mach: f64) -> f64 {
    if mach <= 1.0 {
        return 0.0;
    }
    let g = GAMMA;
    let lambda = ((g + 1.0) / (g - 1.0)).sqrt();
    let root = (mach * mach - 1.0).sqrt();
    lambda * (root / lambda).atan() - root.atan()
}

/// The Mach number with ν(M) = `nu_rad` (0 ≤ ν < ν_max), bracketed Newton in M with
/// dν/dM = √(M²−1)/(M(1 + (γ−1)/2·M²)). `None` if M would exceed 1e12.
pub fn inverse_prandtl_meyer(nu_rad: f64) -> Option<f64> {
    if nu_rad <= 0.0 {
        return Some(1.0);
    }
    let (mut lo, mut hi) = (1.0_f64, 2.0_f64);
    while prandtl_meyer_rad(hi) < nu_rad {
        lo = hi;
        hi *= 2.0;
        if hi > 1e12 {
            return None;
        }
    }
    let mut m = 0.5 * (lo + hi);
    for _ in 0..200 {
        let value = prandtl_meyer_rad(m) - nu_rad;
        if value < 0.0 {
            lo = m;
        } else {
            hi = m;
        }
        let slope = (m * m - 1.0).sqrt() / (m * (1.0 + 0.5 * (GAMMA - 1.0) * m * m));
        let mut next = m - value / slope;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - m).abs() <= 1e-15 * m || hi - lo <= 1e-15 * hi {
            return Some(next);
        }
        m = next;
    }
    Some(m)
}

fn expansion(free: &FreeStream, inclination_deg: f64) -> Result<EdgeState, TrajectoryError> {
    let nu_free = prandtl_meyer_rad(free.mach);
    let nu_edge = nu_free - inclination_deg.to_radians();
    let beyond = || TrajectoryError::ExpansionBeyondVacuum {
        mach: free.mach,
        inclination_deg,
        prandtl_meyer_deg: nu_free.to_degrees(),
        limit_deg: PRANDTL_MEYER_MAX_RAD.to_degrees(),
    };
    if nu_edge >= PRANDTL_MEYER_MAX_RAD {
        return Err(beyond());
    }
    let mach = inverse_prandtl_meyer(nu_edge).ok_or_else(beyond)?;
    let temperature_k = free.total_temperature_k / (1.0 + 0.5 * (GAMMA - 1.0) * mach * mach);
    let pressure_pa =
        free.pressure_pa * (temperature_k / free.temperature_k).powf(GAMMA / (GAMMA - 1.0));
    Ok(EdgeState::from_static(
        mach,
        temperature_k,
        pressure_pa,
        EdgeRegime::Expansion,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn free_at_mach(mach: f64) -> FreeStream {
        let a = FreeStream::at(10_000.0, 0.0).expect("10 km is in range");
        FreeStream::at(10_000.0, mach * a.speed_of_sound_m_s).expect("10 km is in range")
    }

    #[test]
    fn oblique_shock_at_mach_2_and_10_degrees_matches_naca_1135() {
        // NACA 1135 chart 2 / eqs. 138–150 at M = 2, δ = 10°: β = 39.31°, M₂ = 1.64,
        // p₂/p₁ = 1.707, T₂/T₁ = 1.170. Recomputed by bisection on θ(β) to 1e-15 (a separate
        // Python check): β = 39.313932°, M₂ = 1.640522, p₂/p₁ = 1.706579, T₂/T₁ = 1.170151;
        // 1e-6 relative is the printed precision of the recomputation.
        let free = free_at_mach(2.0);
        let e = edge_state(&free, 10.0, DetachedShockPolicy::Error).expect("attached");
        assert_eq!(e.regime, EdgeRegime::ObliqueShock);
        let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-6;
        assert!(close(e.wave_angle_rad.to_degrees(), 39.313932), "{e:?}");
        assert!(close(e.mach, 1.640522), "{e:?}");
        assert!(close(e.pressure_pa / free.pressure_pa, 1.706579), "{e:?}");
        assert!(
            close(e.temperature_k / free.temperature_k, 1.170151),
            "{e:?}"
        );
        // The root reproduces the deflection.
        assert!((deflection_rad(2.0, e.wave_angle_rad) - 10f64.to_radians()).abs() < 1e-13);
    }

    #[test]
    fn prandtl_meyer_at_mach_2_matches_naca_1135() {
        // NACA 1135 table II / eq. 171: ν(2) = 26.38°; a further 10° gives ν = 36.38° and
        // M = 2.3849 (bisection on eq. 171, Python check: 2.384887).
        assert!((prandtl_meyer_rad(2.0).to_degrees() - 26.379761).abs() < 1e-6);
        let free = free_at_mach(2.0);
        let e = edge_state(&free, -10.0, DetachedShockPolicy::Error).expect("expansion");
        assert_eq!(e.regime, EdgeRegime::Expansion);
        assert!((e.mach - 2.384887).abs() < 1e-6, "{e:?}");
        assert!((PRANDTL_MEYER_MAX_RAD.to_degrees() - 130.454077).abs() < 1e-6);
    }

    #[test]
    fn total_temperature_is_conserved() {
        // Adiabatic flow: T₀ is the same behind the shock, the expansion and the normal shock.
        for mach in [1.2, 2.0, 5.0, 10.0] {
            let free = free_at_mach(mach);
            for delta in [-25.0, -5.0, 0.0, 3.0, 15.0, 40.0, 80.0] {
                let e =
                    edge_state(&free, delta, DetachedShockPolicy::NormalShock).expect("in range");
                let t0 = e.total_temperature_k();
                assert!(
                    (t0 / free.total_temperature_k - 1.0).abs() < 1e-12,
                    "M {mach} δ {delta}: {e:?}"
                );
            }
        }
    }

    #[test]
    fn detached_shock_is_an_error_unless_asked_for() {
        // θ_max(M = 2) = 22.97° (NACA 1135 chart 2).
        let free = free_at_mach(2.0);
        let err = edge_state(&free, 25.0, DetachedShockPolicy::Error).expect_err("detached");
        match err {
            TrajectoryError::DetachedShock {
                max_deflection_deg, ..
            } => assert!(
                (max_deflection_deg - 22.97).abs() < 0.01,
                "{max_deflection_deg}"
            ),
            other => panic!("{other}"),
        }
        let e = edge_state(&free, 25.0, DetachedShockPolicy::NormalShock).expect("policy");
        assert_eq!(e.regime, EdgeRegime::NormalShock);
        assert!(e.pressure_pa > free.pressure_pa);
    }

    #[test]
    fn expansion_beyond_vacuum_is_an_error() {
        // ν(10) = 102.32°, so a 30° expansion passes ν_max = 130.45°.
        let free = free_at_mach(10.0);
        let err = edge_state(&free, -30.0, DetachedShockPolicy::Error).expect_err("vacuum");
        assert!(
            matches!(err, TrajectoryError::ExpansionBeyondVacuum { .. }),
            "{err}"
        );
        assert!(edge_state(&free, -20.0, DetachedShockPolicy::Error).is_ok());
    }

    #[test]
    fn bad_inclinations_are_errors() {
        let free = free_at_mach(3.0);
        for delta in [90.0, -90.0, f64::NAN, f64::INFINITY] {
            assert!(edge_state(&free, delta, DetachedShockPolicy::NormalShock).is_err());
        }
    }

    #[test]
    fn subsonic_free_stream_ignores_the_inclination() {
        let free = free_at_mach(0.8);
        let e = edge_state(&free, 15.0, DetachedShockPolicy::Error).expect("subsonic");
        assert_eq!(e.regime, EdgeRegime::Subsonic);
        assert_eq!(e.temperature_k, free.temperature_k);
    }

    #[test]
    fn a_warm_start_gives_the_same_wave_angle() {
        let m = 6.0;
        let beta_max = max_deflection_wave_angle_rad(m);
        let cold = weak_wave_angle_rad(m, 0.2, beta_max, None);
        for guess in [cold * 1.01, cold * 0.99, 0.0, 3.0] {
            let warm = weak_wave_angle_rad(m, 0.2, beta_max, Some(guess));
            assert!((warm - cold).abs() < 1e-13, "{guess}: {warm} vs {cold}");
        }
    }
}
