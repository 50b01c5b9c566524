//! US Standard Atmosphere 1976 against the standard's published table.
//!
//! Reference: U.S. Standard Atmosphere, 1976, NOAA-S/T 76-1562 (NOAA, NASA, USAF), Table I
//! (geometric altitude, metric units). Geometric, not geopotential, altitudes: at Z = 11 km
//! the geopotential altitude is H = 10 981 m', still in the troposphere, so T = 216.774 K and
//! not the tropopause's 216.65 K.

use trajectory::us76;

/// (Z m, T K, p Pa, ρ kg/m³, a m/s), NOAA-S/T 76-1562 Table I.
const TABLE_I: [(f64, f64, f64, f64, f64); 4] = [
    (0.0, 288.150, 1.01325e5, 1.2250, 340.294),
    (11_000.0, 216.774, 2.2699e4, 3.6480e-1, 295.154),
    (20_000.0, 216.650, 5.5293e3, 8.8910e-2, 295.069),
    (32_000.0, 228.490, 8.8906e2, 1.3555e-2, 303.023),
];

#[test]
fn us76_matches_table_i_within_0_1_percent() {
    // The table prints 5 significant digits (4e-5 relative rounding at most); 0.1 % is the
    // issue's requirement. The implementation actually agrees to the printed digits, checked
    // with the tighter 1e-4 as well so a drift in a constant does not hide under 0.1 %.
    for (z, t, p, rho, a) in TABLE_I {
        let atm = us76::at_geometric_altitude(z).expect("in range");
        for (name, got, want) in [
            ("T", atm.temperature_k, t),
            ("p", atm.pressure_pa, p),
            ("rho", atm.density_kg_m3, rho),
            ("a", atm.speed_of_sound_m_s, a),
        ] {
            let rel = (got / want - 1.0).abs();
            assert!(
                rel < 1e-3,
                "Z = {z} m: {name} = {got}, Table I {want} ({rel:.2e})"
            );
            assert!(
                rel < 1e-4,
                "Z = {z} m: {name} = {got}, Table I {want} ({rel:.2e})"
            );
        }
    }
}

#[test]
fn geometric_and_geopotential_altitudes_differ() {
    // Table I: Z = 11 000 m ↔ H = 10 981 m'; Z = 32 000 m ↔ H = 31 840 m'.
    assert!((us76::geopotential_altitude_m(11_000.0) - 10_981.0).abs() < 1.0);
    assert!((us76::geopotential_altitude_m(32_000.0) - 31_840.0).abs() < 1.0);
}
