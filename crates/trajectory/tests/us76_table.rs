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

/// Every quantity of every row within `tolerance` relative of the table.
fn assert_rows_within(rows: &[(f64, f64, f64, f64, f64)], tolerance: f64) {
    for &(z, t, p, rho, a) in rows {
        let atm = us76::at_geometric_altitude(z).expect("in range");
        for (name, got, want) in [
            ("T", atm.temperature_k, t),
            ("p", atm.pressure_pa, p),
            ("rho", atm.density_kg_m3, rho),
            ("a", atm.speed_of_sound_m_s, a),
        ] {
            let rel = (got / want - 1.0).abs();
            assert!(
                rel < tolerance,
                "Z = {z} m: {name} = {got}, Table I {want} ({rel:.2e})"
            );
        }
    }
}

#[test]
fn us76_matches_table_i_within_0_1_percent() {
    // The table prints 5 significant digits (4e-5 relative rounding at most); 0.1 % is the
    // requirement. The implementation actually agrees to the printed digits, checked
    // with the tighter 1e-4 as well so a drift in a constant does not hide under 0.1 %.
    assert_rows_within(&TABLE_I, 1e-3);
    assert_rows_within(&TABLE_I, 1e-4);
}

#[test]
fn geometric_and_geopotential_altitudes_differ() {
    // Table I: Z = 11 000 m ↔ H = 10 981 m'; Z = 32 000 m ↔ H = 31 840 m'.
    assert!((us76::geopotential_altitude_m(11_000.0) - 10_981.0).abs() < 1.0);
    assert!((us76::geopotential_altitude_m(32_000.0) - 31_840.0).abs() < 1.0);
}

/// Rows of Table I above 32 km, (Z m, T K, p Pa, ρ kg/m³, a m/s): U.S. Standard Atmosphere,
/// 1976, NOAA-S/T 76-1562, Part 4, Table I (geometric altitude, metric units). The table prints
/// T to 3 decimals, p and ρ to 5 significant digits; a is quoted here to 5 significant digits.
/// These altitudes cover the layers 32–47 km' (40 km), 47–51 km' (50 km), 51–71 km' (60, 70 km)
/// and 71–84.852 km' (80 km); the top of the lower model, Z = 86 km (H = 84.852 km'), is
/// checked separately below.
const TABLE_I_HIGH: [(f64, f64, f64, f64, f64); 5] = [
    (40_000.0, 250.350, 2.8714e2, 3.9957e-3, 317.19),
    (50_000.0, 270.650, 7.9779e1, 1.0269e-3, 329.80),
    (60_000.0, 247.021, 2.1958e1, 3.0968e-4, 315.07),
    (70_000.0, 219.585, 5.2209e0, 8.2829e-5, 297.06),
    (80_000.0, 198.639, 1.0524e0, 1.8458e-5, 282.54),
];

/// Guards against a wrong lapse rate, base temperature or chained base pressure in the layers
/// above 32 km (the rows of the first test stop at 32 km, so a wrong upper layer passed).
#[test]
fn us76_matches_table_i_above_32_km() {
    // 1e-4 relative: 5 printed significant digits round by at most 5e-5 of the leading digit
    // (for these mantissas ≥ 1.02: ≤ 4.9e-5), and the standard's own tables were computed with
    // rounded base pressures (Table 4 prints 7 digits, ≤ 1e-6), so an implementation of the
    // defining equations agrees to < 1e-4; a lapse rate off by 1e-4 K/m' moves T at 60 km by
    // 0.8 K (3e-3), far outside.
    assert_rows_within(&TABLE_I_HIGH, 1e-4);
}

/// Guards against a wrong base pressure or layer boundary at 47 and 51 km' (the isothermal
/// stratopause), and against the top layer: NOAA-S/T 76-1562 Table 4 lists the layer bases
/// H_b = 47 km' (T = 270.65 K, P_b = 110.9063 Pa), 51 km' (270.65 K, 66.93887 Pa) and the top of
/// the lower model, 84.852 km' (molecular-scale T_M = 186.946 K, 0.3733836 Pa); Table I at
/// Z = 86 km (= 84.852 km') lists ρ = 6.958e-6 kg/m³ and the kinetic temperature 186.87 K.
#[test]
fn us76_layer_bases_above_32_km_match_table_4() {
    let r0 = us76::R0_M;
    // Geometric altitude of a geopotential one: Z = r₀H/(r₀ − H) (inverse of the standard's
    // H = r₀Z/(r₀ + Z)).
    let z_of = |h: f64| r0 * h / (r0 - h);
    for (h, t, p) in [
        (47_000.0, 270.65, 110.9063),
        (51_000.0, 270.65, 66.93887),
        (84_852.0, 186.946, 0.373_383_6),
    ] {
        let atm = us76::at_geometric_altitude(z_of(h).min(us76::MAX_ALTITUDE_M)).expect("in range");
        // T is linear in H: exact to round-off (1e-9 K covers the r₀ round trip).
        assert!(
            (atm.temperature_k - t).abs() < 1e-6,
            "H = {h}: T = {}",
            atm.temperature_k
        );
        // Table 4 prints 7 significant digits: ≤ 5e-7 relative rounding; 2e-6 adds margin
        // for the chained powers.
        assert!(
            (atm.pressure_pa / p - 1.0).abs() < 2e-6,
            "H = {h}: p = {} vs Table 4 {p}",
            atm.pressure_pa
        );
    }
    let top = us76::at_geometric_altitude(86_000.0).expect("the top is in range");
    // ρ = pM₀/(R*T_M) is the standard's density also above 80 km (M/T = M₀/T_M): 4 printed
    // digits → 1e-4.
    assert!((top.density_kg_m3 / 6.958e-6 - 1.0).abs() < 1e-4, "{top:?}");
    // The implementation returns the molecular-scale temperature (documented in us76.rs); the
    // kinetic 186.87 K of Table I is T_M·M/M₀ with M/M₀ = 0.99958 at 86 km: 4.2e-4 below.
    let rel = top.temperature_k / 186.87 - 1.0;
    assert!(
        (0.0..5e-4).contains(&rel),
        "T = {} ({rel:.2e})",
        top.temperature_k
    );
}
