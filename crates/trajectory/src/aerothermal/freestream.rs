//! The free stream at a flight condition and the transport properties of air.
//!
//! Thermodynamic state from the US Standard Atmosphere 1976 ([`crate::us76`], geometric altitude
//! 0–86 km). Calorically perfect air, γ = 1.4 ([`us76::GAMMA`]), with the gas constant of the
//! standard itself, R = R*/M₀ = 8314.32/28.9644 = 287.0531 J/(kg K) ([`GAS_CONSTANT_J_KG_K`]),
//! so that ρ = p/(RT) and a = √(γRT) agree with [`us76`] to round-off (the rounded 287.05 differs
//! by 1.1e-5 relative).
//!
//! - Mach M = V/a; total temperature T₀ = T(1 + (γ−1)/2·M²) (NACA Report 1135, isentropic relations).
//! - Viscosity by Sutherland's law, μ = β_S T^1.5/(T + S), β_S = 1.458e-6 kg/(m s K^½),
//!   S = 110.4 K (US76, eq. 51 and Table 2; [`viscosity_pa_s`]).
//! - Conductivity k = 2.64638e-3 T^1.5/(T + 245.4·10^(−12/T)) W/(m K) (US76, eq. 53;
//!   [`conductivity_w_m_k`]).
//! - Prandtl number Pr = μ c_p/k with c_p = γR/(γ−1) = 1004.69 J/(kg K) ([`prandtl`]): 0.710 at
//!   288.15 K, 0.738 at 200 K, 0.664 at 500 K, 0.617 at 1000 K. The fall at high temperature is
//!   the constant c_p of calorically perfect air (real air's c_p is 1141 J/(kg K) at 1000 K, and
//!   its Pr stays near 0.7, Incropera Table A.4); μ and k themselves agree with Table A.4 to
//!   ~2 % at 1000 K. Consistent with the γ = 1.4 of the edge relations, kept as is.

use crate::TrajectoryError;
use crate::us76::{self, GAMMA, M0_KG_KMOL, R_STAR_J_KMOL_K};

/// Specific gas constant of air R = R*/M₀ (J/(kg K)), US76's own constants (≈ 287.0531).
pub const GAS_CONSTANT_J_KG_K: f64 = R_STAR_J_KMOL_K / M0_KG_KMOL;
/// Specific heat at constant pressure c_p = γR/(γ−1) (J/(kg K)) (≈ 1004.69).
pub const SPECIFIC_HEAT_CP_J_KG_K: f64 = GAMMA * GAS_CONSTANT_J_KG_K / (GAMMA - 1.0);
/// Sutherland's constant β_S (kg/(m s K^½)), US76 Table 2.
pub const SUTHERLAND_BETA: f64 = 1.458e-6;
/// Sutherland's temperature S (K), US76 Table 2.
pub const SUTHERLAND_S_K: f64 = 110.4;

/// Dynamic viscosity μ(T) = 1.458e-6 T^1.5/(T + 110.4) (Pa s), US76 eq. 51.
pub fn viscosity_pa_s(temperature_k: f64) -> f64 {
    SUTHERLAND_BETA * temperature_k.powf(1.5) / (temperature_k + SUTHERLAND_S_K)
}

/// Thermal conductivity k(T) = 2.64638e-3 T^1.5/(T + 245.4·10^(−12/T)) (W/(m K)), US76 eq. 53.
pub fn conductivity_w_m_k(temperature_k: f64) -> f64 {
    2.64638e-3 * temperature_k.powf(1.5)
        / (temperature_k + 245.4 * 10f64.powf(-12.0 / temperature_k))
}

/// Prandtl number Pr(T) = μ(T) c_p / k(T) (≈ 0.71–0.72 for air).
pub fn prandtl(temperature_k: f64) -> f64 {
    viscosity_pa_s(temperature_k) * SPECIFIC_HEAT_CP_J_KG_K / conductivity_w_m_k(temperature_k)
}

/// Total (stagnation) temperature T₀ = T(1 + (γ−1)/2·M²) (K).
pub fn total_temperature_k(temperature_k: f64, mach: f64) -> f64 {
    temperature_k * (1.0 + 0.5 * (GAMMA - 1.0) * mach * mach)
}

/// The undisturbed air ahead of the vehicle at one flight condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeStream {
    /// Static temperature T∞ (K).
    pub temperature_k: f64,
    /// Static pressure p∞ (Pa).
    pub pressure_pa: f64,
    /// Density ρ∞ (kg/m³).
    pub density_kg_m3: f64,
    /// Speed of sound a∞ (m/s).
    pub speed_of_sound_m_s: f64,
    /// Flight speed V∞ (m/s).
    pub speed_m_s: f64,
    /// Mach number M∞ = V∞/a∞.
    pub mach: f64,
    /// Viscosity μ(T∞) (Pa s).
    pub viscosity_pa_s: f64,
    /// Conductivity k(T∞) (W/(m K)).
    pub conductivity_w_m_k: f64,
    /// Total temperature T₀ = T∞(1 + (γ−1)/2·M∞²) (K).
    pub total_temperature_k: f64,
}

impl FreeStream {
    /// The free stream at geometric altitude `altitude_m` (0–86 km) and speed `speed_m_s` (≥ 0).
    pub fn at(altitude_m: f64, speed_m_s: f64) -> Result<FreeStream, TrajectoryError> {
        let atmosphere = us76::at_geometric_altitude(altitude_m)?;
        FreeStream::from_atmosphere(&atmosphere, speed_m_s)
    }

    /// The free stream from an atmosphere already evaluated (shared by many surface points).
    pub fn from_atmosphere(
        atmosphere: &us76::Atmosphere,
        speed_m_s: f64,
    ) -> Result<FreeStream, TrajectoryError> {
        if !(speed_m_s.is_finite() && speed_m_s >= 0.0) {
            return Err(TrajectoryError::InvalidAerothermal {
                quantity: "speed_m_s",
                value: speed_m_s,
                expected: "a finite speed ≥ 0 m/s",
            });
        }
        let t = atmosphere.temperature_k;
        let mach = speed_m_s / atmosphere.speed_of_sound_m_s;
        Ok(FreeStream {
            temperature_k: t,
            pressure_pa: atmosphere.pressure_pa,
            density_kg_m3: atmosphere.density_kg_m3,
            speed_of_sound_m_s: atmosphere.speed_of_sound_m_s,
            speed_m_s,
            mach,
            viscosity_pa_s: viscosity_pa_s(t),
            conductivity_w_m_k: conductivity_w_m_k(t),
            total_temperature_k: total_temperature_k(t, mach),
        })
    }

    /// Free-stream Reynolds number over a running length, Re∞,x = ρ∞V∞x/μ∞.
    pub fn reynolds(&self, running_length_m: f64) -> f64 {
        self.density_kg_m3 * self.speed_m_s * running_length_m / self.viscosity_pa_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sea_level_properties_match_the_standard() {
        // US76 Table I at 0 m: μ = 1.7894e-5 Pa s, k = 2.5326e-2 W/(m K), a = 340.29 m/s
        // (5 significant digits printed, so 1e-4 relative).
        let fs = FreeStream::at(0.0, 680.58).expect("sea level is in range");
        assert!((fs.viscosity_pa_s / 1.7894e-5 - 1.0).abs() < 1e-4, "{fs:?}");
        assert!(
            (fs.conductivity_w_m_k / 2.5326e-2 - 1.0).abs() < 1e-4,
            "{fs:?}"
        );
        assert!((fs.mach - 2.0).abs() < 1e-4, "{fs:?}");
        // ρ = p/(RT) with R = R*/M₀ is the standard's density to round-off.
        let rho = fs.pressure_pa / (GAS_CONSTANT_J_KG_K * fs.temperature_k);
        assert!((rho / fs.density_kg_m3 - 1.0).abs() < 1e-14);
    }

    #[test]
    fn prandtl_number_of_air() {
        // Hand computation from μ (eq. 51), k (eq. 53) and c_p = 3.5·287.0531 = 1004.686:
        // 288.15 K: μ = 1.789380e-5, k = 2.532588e-2, Pr = 0.709853; 1000 K: Pr = 0.617485.
        for (t, pr_ref) in [(288.15, 0.709853), (1000.0, 0.617485)] {
            let pr = prandtl(t);
            assert!((pr / pr_ref - 1.0).abs() < 1e-5, "Pr({t}) = {pr}");
        }
    }

    #[test]
    fn negative_speed_is_an_error() {
        assert!(FreeStream::at(0.0, -1.0).is_err());
        assert!(FreeStream::at(0.0, f64::NAN).is_err());
    }
}
