//! U.S. Standard Atmosphere 1976 from 0 to 86 km geometric altitude
//! (NOAA-S/T 76-1562, Part 1: constants §1.2, layer table Table 4, equations 18, 23, 33a/b, 42, 50).
//!
//! Geopotential altitude H = r₀·h/(r₀ + h). In layer b (base H_b, base temperature T_b,
//! lapse rate L_b): T = T_b + L_b·(H − H_b);
//! p = p_b·(T_b/T)^(g₀M₀/(R*L_b)) for L_b ≠ 0, p = p_b·exp(−g₀M₀(H − H_b)/(R*T_b)) for L_b = 0,
//! base pressures chained from p₀ = 101 325 Pa; ρ = pM₀/(R*T); a = √(γR*T/M₀).
//!
//! Not captured: the molecular-weight correction between 80 and 86 km (the kinetic temperature
//! there is up to 0.042 % below the molecular-scale temperature used here; the standard's speed
//! of sound is defined with the molecular-scale temperature anyway).

use crate::TrajectoryError;

/// Universal gas constant R* (J/(kmol·K)), the standard's value.
pub const R_STAR_J_KMOL_K: f64 = 8314.32;
/// Sea-level mean molecular weight M₀ (kg/kmol).
pub const M0_KG_KMOL: f64 = 28.9644;
/// Standard gravity g₀ (m/s²).
pub const G0_M_S2: f64 = 9.80665;
/// Effective Earth radius r₀ for geopotential altitude (m).
pub const R0_M: f64 = 6_356_766.0;
/// Ratio of specific heats γ.
pub const GAMMA: f64 = 1.4;
/// Sea-level pressure p₀ (Pa).
pub const P0_PA: f64 = 101_325.0;
/// Lowest geometric altitude supported (m).
pub const MIN_ALTITUDE_M: f64 = 0.0;
/// Highest geometric altitude supported (m): 86 km, the top of the standard's lower model.
pub const MAX_ALTITUDE_M: f64 = 86_000.0;

/// (base geopotential altitude H_b in m', base temperature T_b in K, lapse rate L_b in K/m'),
/// Table 4 of the standard.
const LAYERS: [(f64, f64, f64); 7] = [
    (0.0, 288.15, -0.0065),
    (11_000.0, 216.65, 0.0),
    (20_000.0, 216.65, 0.001),
    (32_000.0, 228.65, 0.0028),
    (47_000.0, 270.65, 0.0),
    (51_000.0, 270.65, -0.0028),
    (71_000.0, 214.65, -0.002),
];

/// Atmospheric state at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atmosphere {
    /// Temperature (K) (molecular-scale temperature; equals the kinetic one below 80 km).
    pub temperature_k: f64,
    /// Pressure (Pa).
    pub pressure_pa: f64,
    /// Density (kg/m³).
    pub density_kg_m3: f64,
    /// Speed of sound (m/s).
    pub speed_of_sound_m_s: f64,
}

/// Geopotential altitude H (m') of a geometric altitude h (m): H = r₀h/(r₀ + h).
pub fn geopotential_altitude_m(h_m: f64) -> f64 {
    R0_M * h_m / (R0_M + h_m)
}

/// The atmosphere at geometric altitude `h_m` (0 ..= 86 000 m).
pub fn at_geometric_altitude(h_m: f64) -> Result<Atmosphere, TrajectoryError> {
    if !(MIN_ALTITUDE_M..=MAX_ALTITUDE_M).contains(&h_m) {
        return Err(TrajectoryError::AltitudeOutOfRange {
            altitude_m: h_m,
            min_m: MIN_ALTITUDE_M,
            max_m: MAX_ALTITUDE_M,
        });
    }
    Ok(evaluate(geopotential_altitude_m(h_m)))
}

/// Same as [`at_geometric_altitude`] with the altitude clamped into range (for altitudes that
/// were validated already).
pub(crate) fn at_geometric_altitude_clamped(h_m: f64) -> Atmosphere {
    evaluate(geopotential_altitude_m(
        h_m.clamp(MIN_ALTITUDE_M, MAX_ALTITUDE_M),
    ))
}

fn evaluate(h_geopotential_m: f64) -> Atmosphere {
    let gmr = G0_M_S2 * M0_KG_KMOL / R_STAR_J_KMOL_K; // K/m'
    let mut p_base = P0_PA;
    let mut layer = 0;
    // Walk up the layers, chaining the base pressure, until the one containing H.
    while layer + 1 < LAYERS.len() && h_geopotential_m >= LAYERS[layer + 1].0 {
        let (h_b, t_b, l_b) = LAYERS[layer];
        p_base = layer_pressure(p_base, t_b, l_b, LAYERS[layer + 1].0 - h_b, gmr);
        layer += 1;
    }
    let (h_b, t_b, l_b) = LAYERS[layer];
    let dh = h_geopotential_m - h_b;
    let temperature_k = t_b + l_b * dh;
    let pressure_pa = layer_pressure(p_base, t_b, l_b, dh, gmr);
    Atmosphere {
        temperature_k,
        pressure_pa,
        density_kg_m3: pressure_pa * M0_KG_KMOL / (R_STAR_J_KMOL_K * temperature_k),
        speed_of_sound_m_s: (GAMMA * R_STAR_J_KMOL_K * temperature_k / M0_KG_KMOL).sqrt(),
    }
}

/// Pressure `dh` m' above the base of a layer (hydrostatic equation, ideal gas).
fn layer_pressure(p_b: f64, t_b: f64, l_b: f64, dh: f64, gmr: f64) -> f64 {
    if l_b == 0.0 {
        p_b * (-gmr * dh / t_b).exp()
    } else {
        p_b * (t_b / (t_b + l_b * dh)).powf(gmr / l_b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_pressures_match_the_standard() {
        // Table 4 of NOAA-S/T 76-1562 lists P_b = 22 632.06 Pa at H = 11 km', 5 474.889 Pa at
        // 20 km', 868.0187 Pa at 32 km', 3.956420 Pa at 71 km'. The chained formula must agree
        // to 1e-5 relative: the listed values carry 7 significant digits.
        for (h, p_ref) in [
            (11_000.0, 22_632.06),
            (20_000.0, 5_474.889),
            (32_000.0, 868.0187),
            (71_000.0, 3.956420),
        ] {
            let p = evaluate(h).pressure_pa;
            assert!((p / p_ref - 1.0).abs() < 1e-5, "H = {h}: {p} vs {p_ref}");
        }
    }

    #[test]
    fn out_of_range_altitude_is_an_error() {
        let err = at_geometric_altitude(90_000.0)
            .expect_err("90 km is above the model")
            .to_string();
        assert!(err.contains("90000") && err.contains("86000"), "{err}");
        assert!(at_geometric_altitude(-1.0).is_err());
    }
}
