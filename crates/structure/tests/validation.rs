//! Validation of the structural model against closed forms and the paper: wrong terms of M, C,
//! K, a wrong basis, wrong tracking and wrong metrics show here.

use nalgebra::DMatrix;
use structure::reference::{PAPER_FUEL_KG_M, formula_profiles, uniform_beam, x51a_load};
use structure::tracking::ModeTracker;
use structure::*;

fn paper_model(n: usize, profiles: Vec<TemperatureProfile>) -> StructuralModel {
    StructuralModel::new(&Vehicle::x51a(), ModelSwitches::default(), n, profiles)
}

fn rel_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / a.norm().max(b.norm()).max(f64::MIN_POSITIVE)
}

/// ∫φᵢφⱼ dx = (l/4)δᵢⱼ for the paper's normalisation φ(0) = 1 (the textbook modes with φ(0) = 2
/// have ∫φ² = l; Blevins 1979, Table 8-1). 1e-10 relative: quadrature and round-off are ~1e-13.
#[test]
fn basis_is_orthogonal_to_40_modes() {
    let mut beam = uniform_beam();
    // Stretch to 8 m so the test is not special to l = 1.
    beam.segments[0].x_end_m = 8.0;
    let model = StructuralModel::new(&beam, ModelSwitches::default(), 40, vec![]);
    let m = model.assemble(&LoadState::default()).mass;
    for i in 0..40 {
        assert!(
            (m[(i, i)] - 2.0).abs() < 1e-10 * 2.0,
            "M[{i},{i}] = {}",
            m[(i, i)]
        );
        for j in 0..40 {
            if i != j {
                assert!(
                    m[(i, j)].abs() < 1e-10 * 2.0,
                    "M[{i},{j}] = {:e}",
                    m[(i, j)]
                );
            }
        }
    }
}

/// Uniform beam, EI = ρA = l = 1, at rest: ωⱼ = (λⱼl)² exactly (the basis is its eigenbasis).
#[test]
fn uniform_beam_frequencies_are_lambda_l_squared() {
    let model = StructuralModel::new(&uniform_beam(), ModelSwitches::default(), 6, vec![]);
    let modes = analyze(&model.assemble(&LoadState::default()), 0, 0.0).expect("analysis");
    for (j, mode) in modes.undamped.iter().enumerate() {
        let expected = model.basis().eigenvalue_lengths()[j].powi(2);
        let omega = mode.eigenvalue.re.sqrt();
        assert!(
            (omega - expected).abs() < 1e-9 * expected,
            "mode {}: {omega} vs {expected}",
            j + 1
        );
    }
}

/// docs/model.md §8: with γ = v·l·√(ρA/EI), the paper's projection of the v² term makes the
/// undamped first mode diverge at γ = 2π (the Galerkin value converges from above; with 10
/// modes it is within 2e-5, so 1e-3 leaves room without hiding an error of the term).
#[test]
fn uniform_beam_diverges_at_gamma_two_pi() {
    let model = StructuralModel::new(&uniform_beam(), ModelSwitches::default(), 10, vec![]);
    let divergent = |gamma: f64| {
        let load = LoadState {
            speed_m_s: gamma,
            ..Default::default()
        };
        analyze(&model.assemble(&load), 0, 0.0)
            .expect("analysis")
            .is_divergent()
    };
    let (mut lo, mut hi) = (5.0, 7.0);
    assert!(!divergent(lo) && divergent(hi));
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if divergent(mid) { hi = mid } else { lo = mid }
    }
    let tau = std::f64::consts::TAU;
    assert!((hi - tau).abs() < 1e-3 * tau, "gamma_div = {hi}");
}

/// C + Cᵀ = 2v[ρφᵢφⱼ]₀ˡ (docs/model.md §3): holds only if the point terms of ρ_x at the section
/// jump (x = 6 m) and the fuel edge (x = 3.5 m) are right. 1e-9 relative: both sides are sums
/// of O(1) terms computed to ~1e-13.
#[test]
fn damping_symmetric_part_is_the_boundary_term() {
    let model = paper_model(10, vec![]);
    for fuel in [PAPER_FUEL_KG_M, 100.0, 0.0] {
        let load = x51a_load(3.0, 0.0, fuel, vec![]);
        let c = model.assemble(&load).damping;
        let lhs = &c + c.transpose();
        let rhs = 2.0 * load.speed_m_s * model.boundary_matrix(&load);
        assert!(
            rel_diff(&lhs, &rhs) < 1e-9,
            "fuel {fuel}: {}",
            rel_diff(&lhs, &rhs)
        );
    }
    // Without the point terms the identity would fail by O(1): the fuel edge alone carries
    // Δρ = 250.8 kg/m against ρ(0) = 359 kg/m.
}

/// The affine decomposition equals direct quadrature of the total fields (1e-10 relative: the
/// two differ only in the order of summation).
#[test]
fn affine_assembly_equals_direct_assembly() {
    let mut seed = 12345u64;
    let mut uniform = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for basis in [BasisKind::Paper, BasisKind::WithRigidModes] {
        let switches = ModelConfig {
            basis,
            ..Default::default()
        }
        .switches();
        let model = StructuralModel::new(&Vehicle::x51a(), switches, 8, formula_profiles());
        for _ in 0..5 {
            let load = LoadState {
                speed_m_s: 2500.0 * uniform(),
                accel_m_s2: 400.0 * uniform() - 100.0,
                fuel_kg_m: vec![PAPER_FUEL_KG_M * uniform()],
                thermal_weights: vec![uniform(), uniform()],
                ..Default::default()
            };
            let (a, d) = (model.assemble(&load), model.assemble_direct(&load));
            for (x, y, name) in [
                (&a.mass, &d.mass, "M"),
                (&a.damping, &d.damping, "C"),
                (&a.stiffness, &d.stiffness, "K"),
            ] {
                assert!(
                    rel_diff(x, y) < 1e-10,
                    "{basis:?} {name}: {:e}",
                    rel_diff(x, y)
                );
            }
        }
    }
}

/// Doubling the Gauss points per piece moves no matrix by more than 1e-12 relative.
#[test]
fn quadrature_is_converged() {
    let vehicle = Vehicle::x51a();
    let load = x51a_load(4.0, 200.0, 120.0, vec![0.0, 1.0]);
    for n in [6, 40] {
        let coarse =
            StructuralModel::new(&vehicle, ModelSwitches::default(), n, formula_profiles())
                .assemble(&load);
        let fine = StructuralModel::with_refinement(
            &vehicle,
            ModelSwitches::default(),
            n,
            formula_profiles(),
            2,
        )
        .assemble(&load);
        for (x, y) in [
            (&coarse.mass, &fine.mass),
            (&coarse.damping, &fine.damping),
            (&coarse.stiffness, &fine.stiffness),
        ] {
            assert!(rel_diff(x, y) < 1e-12, "n = {n}: {:e}", rel_diff(x, y));
        }
    }
}

/// Paper §2.1: K(1,1) = 0 at "about Ma 5.4". We require the zero crossing between Ma 5.2 and
/// 5.6 (the paper reads it off a plot; ±0.2 is its resolution).
#[test]
fn paper_critical_mach_of_k11() {
    let model = paper_model(6, vec![]);
    let k11 = |mach: f64| {
        model
            .assemble(&x51a_load(mach, 0.0, PAPER_FUEL_KG_M, vec![]))
            .stiffness[(0, 0)]
    };
    assert!(k11(5.2) > 0.0, "K11(5.2) = {}", k11(5.2));
    assert!(k11(5.6) < 0.0, "K11(5.6) = {}", k11(5.6));
    // K(1,1) and K(2,2) fall with speed (Fig. 2).
    let k22 = |mach: f64| {
        model
            .assemble(&x51a_load(mach, 0.0, PAPER_FUEL_KG_M, vec![]))
            .stiffness[(1, 1)]
    };
    assert!(k11(1.0) < k11(0.0) && k11(3.0) < k11(1.0));
    assert!(k22(1.0) < k22(0.0) && k22(3.0) < k22(1.0));
}

/// Paper §2.2 and conclusion (2): at v = 0, v̇ = 45 m/s², the diagonal f₁ rises by "about 65 Hz"
/// from full to empty fuel. We require 60–70 Hz.
#[test]
fn paper_mass_loss_raises_f1_by_about_65_hz() {
    let model = paper_model(6, vec![]);
    let f1 = |fuel: f64| {
        analyze(&model.assemble(&x51a_load(0.0, 45.0, fuel, vec![])), 0, 0.0)
            .expect("analysis")
            .diagonal_hz[0]
    };
    let rise = f1(0.0) - f1(PAPER_FUEL_KG_M);
    assert!((60.0..=70.0).contains(&rise), "rise = {rise} Hz");
}

/// Paper §2.3: heating (Ma 2 and Ma 4 fields) lowers K(1,1), K(2,2) and f₁.
#[test]
fn paper_heating_lowers_stiffness_and_f1() {
    let model = paper_model(6, formula_profiles());
    for (mach, weights) in [(2.0, vec![1.0, 0.0]), (4.0, vec![0.0, 1.0])] {
        let cold = model.assemble(&x51a_load(mach, 0.0, PAPER_FUEL_KG_M, vec![0.0, 0.0]));
        let hot = model.assemble(&x51a_load(mach, 0.0, PAPER_FUEL_KG_M, weights));
        for j in 0..2 {
            assert!(
                hot.stiffness[(j, j)] < cold.stiffness[(j, j)],
                "Ma {mach} K({j},{j})"
            );
        }
        let f = |m: &SystemMatrices| analyze(m, 0, 0.0).expect("analysis").diagonal_hz[0];
        assert!(
            f(&hot) < f(&cold),
            "Ma {mach}: f1 hot {} cold {}",
            f(&hot),
            f(&cold)
        );
    }
}

/// M is symmetric positive definite for every valid vehicle (random segments, sections, fuel).
#[test]
fn mass_matrix_is_spd_for_random_vehicles() {
    use proptest::prelude::*;
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 64,
        ..ProptestConfig::default()
    });
    let segment = (
        0.2f64..3.0,
        0u8..4,
        0.05f64..1.2,
        0.05f64..1.2,
        0.05f64..0.5,
    );
    runner
        .run(&(prop::collection::vec(segment, 1..5), 0.0f64..500.0), |(segments, fuel)| {
            let mut text = String::from("name = \"random\"\n[material]\nyoungs_modulus_pa = 70e9\ndensity_kg_m3 = 2700.0\n");
            for (k, &(len, shape, w, h, wall_frac)) in segments.iter().enumerate() {
                let wall = wall_frac * w.min(h);
                let section = match shape {
                    0 => format!("{{ shape = \"circular_tube\", outer_diameter_m = {w}, wall_m = {wall} }}"),
                    1 => format!("{{ shape = \"rectangular_tube\", width_m = {w}, height_m = {h}, wall_m = {wall} }}"),
                    2 => format!("{{ shape = \"square_tube\", side_m = {w}, wall_m = {} }}", wall_frac * w),
                    _ => format!("{{ shape = \"tapered_box\", width_m = {w}, height_start_m = {h}, height_end_m = {}, wall_m = {wall} }}", h.max(w)),
                };
                text.push_str(&format!("[[segment]]\nname = \"s{k}\"\nlength_m = {len}\nsection = {section}\n"));
            }
            text.push_str(&format!("[[fuel]]\nname = \"f\"\nsegments = [\"s0\"]\ninitial_kg_m = {fuel}\n"));
            let vehicle = Vehicle::from_toml_str(&text, std::path::Path::new("random.toml")).expect("valid by construction");
            for basis in [BasisKind::Paper, BasisKind::WithRigidModes] {
                let switches = ModelConfig { basis, ..Default::default() }.switches();
                let model = StructuralModel::new(&vehicle, switches, 6, vec![]);
                let m = model.assemble(&LoadState { fuel_kg_m: vec![fuel], ..Default::default() }).mass;
                prop_assert!(rel_diff(&m, &m.transpose()) < 1e-14);
                let eig = m.symmetric_eigenvalues();
                let (lo, hi) = (eig.min(), eig.max());
                prop_assert!(lo > 1e-12 * hi, "min eigenvalue {lo} of {hi}");
            }
            Ok(())
        })
        .expect("M is SPD");
}

/// Two uncoupled modes whose frequencies cross: sorted by frequency they swap; the tracker
/// keeps each one's number (its shape is the same basis vector before and after).
#[test]
fn tracking_keeps_identity_through_a_crossing() {
    let mut tracker = ModeTracker::new();
    for step in 0..=20 {
        let s = step as f64 / 20.0;
        let n = 3;
        let mut m = SystemMatrices::zeros(n);
        m.mass.fill_with_identity();
        // k₁ rises from 1 to 9 through k₂ = 4; k₃ = 16 stays. A light gyroscopic C couples.
        m.stiffness[(0, 0)] = 1.0 + 8.0 * s;
        m.stiffness[(1, 1)] = 4.0;
        m.stiffness[(2, 2)] = 16.0;
        m.damping[(0, 2)] = 0.01;
        m.damping[(2, 0)] = -0.01;
        let frozen = analyze(&m, 0, s).expect("analysis");
        let tracked = tracker.track(&frozen, 0);
        let omega1 = (1.0 + 8.0 * s).sqrt();
        assert!(
            (tracked[0].frequency_hz * std::f64::consts::TAU - omega1).abs() < 1e-3,
            "step {step}: mode 1 at {} rad/s, expected {omega1}",
            tracked[0].frequency_hz * std::f64::consts::TAU
        );
        assert!(
            (tracked[1].frequency_hz * std::f64::consts::TAU - 2.0).abs() < 1e-3,
            "step {step}: mode 2"
        );
        assert!(tracked[0].match_quality > 0.99 && tracked[1].match_quality > 0.99);
        assert!((tracked[0].undamped_hz * std::f64::consts::TAU - omega1).abs() < 1e-9);
    }
}

/// Along a speed sweep of the default vehicle, mode 1 turns from a complex pair into two real
/// roots (Ma ≈ 4.7, paper model) and back; the tracker must keep modes 1 and 2 apart throughout.
#[test]
fn tracking_survives_complex_pair_turning_real() {
    let model = paper_model(6, vec![]);
    let mut tracker = ModeTracker::new();
    let mut saw_real_pair = false;
    for step in 0..=160 {
        let mach = step as f64 * 0.05;
        let frozen = analyze(
            &model.assemble(&x51a_load(mach, 0.0, PAPER_FUEL_KG_M, vec![])),
            0,
            mach,
        )
        .expect("analysis");
        let tracked = tracker.track(&frozen, 0);
        saw_real_pair |= tracked[0].frequency_hz == 0.0;
        // Mode 2 stays the ~400 Hz bending mode, never the diverged mode 1.
        assert!(
            tracked[1].frequency_hz > 250.0,
            "Ma {mach}: mode 2 at {} Hz",
            tracked[1].frequency_hz
        );
        assert!(
            tracked.iter().all(|t| t.match_quality > 0.5),
            "Ma {mach}: {:?}",
            tracked.iter().map(|t| t.match_quality).collect::<Vec<_>>()
        );
    }
    assert!(
        saw_real_pair,
        "the sweep should pass the divergence of mode 1"
    );
}

/// Defect guarded: a tracker that numbers only modes 1–2 correctly, or loses the undamped
/// numbering (the full and undamped models are tracked separately).
///
/// Six uncoupled modes (M = I, C = 0, K diagonal) whose stiffnesses run along straight lines
/// that cross one another many times: mode j's frequency must follow √kⱼ(s) — for the full
/// model and for M⁻¹K — through every crossing, with a perfect match. No sample falls on a
/// crossing (kᵢ = kⱼ exactly), where the eigenvectors would be arbitrary.
#[test]
fn tracking_keeps_six_modes_through_many_crossings() {
    // kⱼ(s) = start + s·(end − start), s ∈ [0, 1]: 15 pairwise crossings inside (0, 1).
    let lines = [
        (1.0, 40.3),
        (4.0, 30.7),
        (9.0, 2.1),
        (16.0, 20.9),
        (25.0, 10.3),
        (36.0, 0.55),
    ];
    let k = |j: usize, s: f64| lines[j].0 + s * (lines[j].1 - lines[j].0);
    let mut tracker = ModeTracker::new();
    let steps = 997;
    for step in 0..=steps {
        let s = step as f64 / steps as f64;
        let mut m = SystemMatrices::zeros(6);
        m.mass.fill_with_identity();
        for j in 0..6 {
            m.stiffness[(j, j)] = k(j, s);
        }
        let tracked = tracker.track(&analyze(&m, 0, s).expect("analysis"), 0);
        for (j, mode) in tracked.iter().enumerate() {
            let omega = k(j, s).sqrt();
            let tau = std::f64::consts::TAU;
            assert!(
                (mode.frequency_hz * tau - omega).abs() < 1e-9 * omega,
                "s = {s}: full mode {} at {} rad/s, expected {omega}",
                j + 1,
                mode.frequency_hz * tau
            );
            assert!(
                (mode.undamped_hz * tau - omega).abs() < 1e-9 * omega,
                "s = {s}: undamped mode {} at {} rad/s, expected {omega}",
                j + 1,
                mode.undamped_hz * tau
            );
            assert!(mode.match_quality > 1.0 - 1e-9, "s = {s}: mode {}", j + 1);
        }
    }
}

/// Defect guarded: modes 3–6 or the undamped tracker renumbered along the paper's speed sweep,
/// and the undamped modes 1 and 2 losing their numbers where they coalesce (Ma ≈ 6.56).
///
/// Cold, full fuel, v̇ = 0, Ma 0 → 7 in steps of 0.01. Along this sweep no two branches cross
/// (mode 1 turns real at Ma ≈ 4.4, far below the others), so an independent numbering exists:
/// full modes 2–6 are the complex pairs in frequency order, the undamped modes the eigenvalues
/// of M⁻¹K in frequency order; past the coalescence undamped modes 1 and 2 are the two
/// members of one conjugate pair (same Re√μ). Modes 3–6 match their predecessors with MAC > 0.99
/// (measured ≥ 0.999 at this step), and the diagonal metric belongs to basis function j.
#[test]
fn tracking_numbers_all_modes_through_the_paper_sweep_and_the_coalescence() {
    let model = paper_model(6, vec![]);
    let mut tracker = ModeTracker::new();
    let mut coalesced_at = None;
    for step in 0..=700 {
        let mach = step as f64 * 0.01;
        let frozen = analyze(
            &model.assemble(&x51a_load(mach, 0.0, PAPER_FUEL_KG_M, vec![])),
            0,
            mach,
        )
        .expect("analysis");
        let tracked = tracker.track(&frozen, 0);
        // Full model: complex pairs by frequency are modes 2–6 (mode 1 may be a real pair).
        let mut pairs: Vec<f64> = frozen
            .full
            .iter()
            .filter(|m| m.partner_root.is_none())
            .map(|m| m.frequency_hz)
            .collect();
        pairs.sort_by(f64::total_cmp);
        let tracked_pairs: Vec<f64> = tracked[1..].iter().map(|t| t.frequency_hz).collect();
        assert_eq!(
            &pairs[pairs.len() - 5..],
            &tracked_pairs[..],
            "Ma {mach}: full modes 2–6"
        );
        // Undamped: a complex μ pair is the coalesced modes 1 and 2.
        let complex = frozen
            .undamped
            .iter()
            .filter(|u| u.eigenvalue.im.abs() > 1e-9 * u.eigenvalue.norm())
            .count();
        let mut undamped: Vec<f64> = frozen.undamped.iter().map(|u| u.frequency_hz).collect();
        undamped.sort_by(f64::total_cmp);
        let tracked_undamped: Vec<f64> = tracked.iter().map(|t| t.undamped_hz).collect();
        assert_eq!(undamped, tracked_undamped, "Ma {mach}: undamped modes");
        if complex > 0 {
            assert_eq!(complex, 2, "Ma {mach}: one conjugate pair");
            coalesced_at.get_or_insert(mach);
            assert_eq!(tracked[0].undamped_hz, tracked[1].undamped_hz, "Ma {mach}");
        } else {
            assert!(tracked[0].undamped_hz < tracked[1].undamped_hz, "Ma {mach}");
        }
        for (j, t) in tracked.iter().enumerate() {
            assert_eq!(t.mode, j + 1);
            assert_eq!(
                t.diagonal_hz,
                frozen.diagonal_hz[j],
                "Ma {mach}: mode {}",
                j + 1
            );
        }
        for t in &tracked[2..] {
            assert!(
                t.match_quality > 0.99,
                "Ma {mach}: mode {} MAC {}",
                t.mode,
                t.match_quality
            );
        }
    }
    let mach = coalesced_at.expect("undamped modes 1 and 2 coalesce below Ma 7");
    assert!((6.5..6.6).contains(&mach), "coalescence at Ma {mach}");
}

/// Rayleigh–Ritz: undamped f₁, f₂ converge from above as modes are added, for both bases; by
/// n = 10 → 20 they move by less than 0.1 % (docs/convergence.md holds the full table).
#[test]
fn frequencies_converge_from_above_with_the_number_of_modes() {
    for basis in [BasisKind::Paper, BasisKind::WithRigidModes] {
        let switches = ModelConfig {
            basis,
            ..Default::default()
        }
        .switches();
        let mut previous: Option<(f64, f64)> = None;
        for n in [2, 4, 6, 10, 20] {
            let model = StructuralModel::new(&Vehicle::x51a(), switches, n, vec![]);
            let r = model.basis().rigid_count();
            let frozen = analyze(
                &model.assemble(&x51a_load(0.0, 0.0, PAPER_FUEL_KG_M, vec![])),
                r,
                0.0,
            )
            .expect("analysis");
            let f: Vec<f64> = frozen
                .undamped
                .iter()
                .filter(|m| m.kind == ModeKind::Elastic)
                .map(|m| m.frequency_hz)
                .collect();
            if let Some((f1, f2)) = previous {
                assert!(
                    f[0] <= f1 * (1.0 + 1e-12) && f[1] <= f2 * (1.0 + 1e-12),
                    "{basis:?} n = {n}"
                );
                if n == 20 {
                    assert!(
                        (f1 - f[0]) / f[0] < 1e-3 && (f2 - f[1]) / f[1] < 1e-3,
                        "{basis:?}"
                    );
                }
            }
            previous = Some((f[0], f[1]));
        }
    }
}

/// The thermal part of K built from the 101-row tables equals the one built from the
/// docs/model.md §6 formula within the tables' interpolation error. Derivation of the bound: linear
/// interpolation on a row interval of width h misses ΔT by at most e = h²/8·max|ΔT″| there
/// (plus the 5e-7 K print rounding), and ΔT = 0.875·(T_w − T_ref) with
/// T_w″ = T_max·(9/64)·s₀^(1/8)·(s + s₀)^(−17/8) (s = l − x), largest at the interval's nose end.
/// So |K_tab − K_formula|ⱼⱼ ≤ Bⱼⱼ = ∫E₀|α_E|·e(x)·I·φⱼ″² dx, which we integrate and test.
#[test]
fn thermal_stiffness_from_tables_matches_the_formula_within_the_interpolation_bound() {
    use structure::quadrature::Quadrature;
    use trajectory::thermal::{
        RECONSTRUCTED_TABLES, RECONSTRUCTION_LENGTH_M, RECONSTRUCTION_S0_M, ThermalStation,
    };
    let vehicle = Vehicle::x51a();
    let l = vehicle.length_m();
    assert_eq!(l, RECONSTRUCTION_LENGTH_M);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let tables: Vec<TemperatureProfile> = RECONSTRUCTED_TABLES
        .iter()
        .map(|&(mach, _, file)| {
            let path = root.join(file);
            let text = std::fs::read_to_string(&path).expect("table");
            let station = ThermalStation::from_csv_text(mach, &path, &text).expect("valid table");
            TemperatureProfile::Shape(trajectory::ThermalShape::from_station(&station))
        })
        .collect();
    let n = 6;
    let from_tables = StructuralModel::new(&vehicle, ModelSwitches::default(), n, tables);
    let from_formula =
        StructuralModel::new(&vehicle, ModelSwitches::default(), n, formula_profiles());
    let knots: Vec<f64> = (0..=100).map(|k| l * k as f64 / 100.0).collect();
    let rule = Quadrature::composite(&knots, l / 400.0, 8);
    let s0 = RECONSTRUCTION_S0_M;
    for (station, &(_, t_max, _)) in RECONSTRUCTED_TABLES.iter().enumerate() {
        let mut weights = vec![0.0; 2];
        weights[station] = 1.0;
        let cold = x51a_load(0.0, 0.0, PAPER_FUEL_KG_M, vec![0.0, 0.0]);
        let hot = x51a_load(0.0, 0.0, PAPER_FUEL_KG_M, weights);
        let thermal =
            |m: &StructuralModel| &m.assemble(&hot).stiffness - &m.assemble(&cold).stiffness;
        let (k_tab, k_formula) = (thermal(&from_tables), thermal(&from_formula));
        let h = l / 100.0;
        let error_k = |x: f64| {
            let nose_end = ((x / h).floor() + 1.0) * h;
            let s = (l - nose_end).max(0.0);
            let second = 0.875 * t_max * 9.0 / 64.0 * s0.powf(0.125) * (s + s0).powf(-17.0 / 8.0);
            h * h / 8.0 * second + 5e-7
        };
        for j in 0..n {
            let bound = rule.integrate(|x| {
                let seg = &vehicle.segments[vehicle.segment_index_at(x)];
                let m = seg.material;
                let curvature = from_formula.basis().evaluate(j, x).curvature;
                m.youngs_modulus_pa
                    * m.thermoelastic_coefficient_1_k.abs()
                    * error_k(x)
                    * seg.section_at(x).second_moment_m4
                    * curvature
                    * curvature
            });
            let diff = (k_tab[(j, j)] - k_formula[(j, j)]).abs();
            eprintln!(
                "station {station} K({j},{j}): thermal part {:.4e}, table - formula {diff:.3e} ({:.2e} relative), bound {bound:.3e}",
                k_formula[(j, j)],
                diff / k_formula[(j, j)].abs()
            );
            assert!(
                diff <= bound * (1.0 + 1e-9),
                "station {station} K({j},{j}): {diff:e} > bound {bound:e}"
            );
        }
    }
}

/// `check_thermal` (a cheap sufficient bound first, the exact scan only when it fails) accepts a
/// thermal state exactly when the smallest E/E₀ over the quadrature points is > 0. Weights run
/// to 6 so that E/E₀ crosses zero (α_E = −4e-4/K, ΔT up to ≈ 740 K: E/E₀ ≥ 0.70 at w = 1), and
/// from −3: the aerothermal model's weights are a skin's rise in K, negative while it is below
/// T_ref, and a negative weight with a positive one must not let the bound accept E ≤ 0.
#[test]
fn thermal_check_agrees_with_the_exact_minimum() {
    let model = paper_model(4, formula_profiles());
    let (mut accepted, mut refused) = (0, 0);
    for i in -30..=60 {
        for j in -30..=60 {
            let weights = [0.1 * i as f64, 0.1 * j as f64];
            let exact = model.min_modulus_ratio(&weights) > 0.0;
            assert_eq!(
                model.check_thermal(0.0, &weights).is_ok(),
                exact,
                "weights {weights:?}: ratio {}",
                model.min_modulus_ratio(&weights)
            );
            if exact { accepted += 1 } else { refused += 1 }
        }
    }
    assert!(accepted > 100 && refused > 100, "{accepted} / {refused}");
}

/// Defect guarded: the exact E > 0 scan being wrong where the cheap bound does not decide. With
/// both reconstructed stations hottest at the nose the bound is exact, so the scan is never
/// the deciding path above; here one station is hot at the nose and one at the aft end
/// (ΔT = 700·(x/l)⁸ and 700·(1 − x/l)⁸ K), so Σ wₛ minₓ α_EΔTₛ undercounts and the scan must
/// accept states the bound cannot (and refuse the others). And with thermal softening switched
/// off, no weight can make E ≤ 0.
#[test]
fn thermal_check_scans_exactly_where_the_bound_cannot_decide() {
    let nose = TemperatureProfile::Function(std::sync::Arc::new(|s: f64| 700.0 * s.powi(8)));
    let aft = TemperatureProfile::Function(std::sync::Arc::new(|s: f64| 700.0 * (1.0 - s).powi(8)));
    let model = paper_model(4, vec![nose.clone(), aft.clone()]);
    // α_E = −4e-4/K: one station alone reaches E/E₀ = 1 − 0.28·w at its hot end.
    // Weights from −3: a cold (negative) station at one end does not stiffen the other end,
    // so the bound must take a negative weight at its shape's least softening (0), not its
    // most.
    let mut scanned_and_accepted = 0;
    for i in -30..=50 {
        for j in -30..=50 {
            let w = [0.1 * i as f64, 0.1 * j as f64];
            let exact = model.min_modulus_ratio(&w);
            let bound = 1.0 - 0.28 * (w[0] + w[1]);
            if bound <= 0.0 && exact > 0.0 {
                scanned_and_accepted += 1;
            }
            assert_eq!(
                model.check_thermal(0.0, &w).is_ok(),
                exact > 0.0,
                "w {w:?}: {exact}"
            );
        }
    }
    assert!(scanned_and_accepted > 100, "{scanned_and_accepted}");
    // One station that alone takes E/E₀ through zero at w < 1 (ΔT = 3000 K: 1 − 1.2w).
    let scorching = TemperatureProfile::Function(std::sync::Arc::new(|_| 3000.0));
    let model = paper_model(4, vec![scorching]);
    for (w, ok) in [
        (0.5, true),
        (0.8, true),
        (0.85, false),
        (1.0, false),
        (2.0, false),
    ] {
        assert_eq!(model.check_thermal(0.0, &[w]).is_ok(), ok, "w = {w}");
    }
    let switches = ModelSwitches {
        thermal: false,
        ..ModelSwitches::default()
    };
    let cold = StructuralModel::new(&Vehicle::x51a(), switches, 4, vec![nose, aft]);
    assert_eq!((cold.switches(), cold.shape_count()), (switches, 2));
    assert_eq!(cold.min_modulus_ratio(&[10.0, 10.0]), 1.0);
    assert!(cold.check_thermal(0.0, &[10.0, 10.0]).is_ok());
}

/// Defect guarded: a load state with the wrong number of fuel values or thermal weights being
/// assembled silently (the extra or missing values would be zipped away).
#[test]
#[should_panic(expected = "one fuel value per region")]
fn assembly_refuses_a_load_state_of_the_wrong_shape() {
    let model = paper_model(4, vec![]);
    model.assemble(&LoadState {
        fuel_kg_m: vec![1.0, 2.0],
        ..Default::default()
    });
}

/// The small unblocked eigen-solver against faer on the boost's own 12×12 state matrices, from
/// rest through divergence (Ma 5.8) and the coalescence of modes 1 and 2 (Ma 6.56): the same
/// spectrum to √ε·max|λ| (a double, defective root moves by O(√ε‖A‖) under rounding, so
/// nothing tighter holds near the coalescence), and residuals ‖Av − λv‖ ≤ 1e-11·max|λ|.
#[test]
fn small_eigen_solver_agrees_with_faer_along_the_flight() {
    type C = nalgebra::Complex<f64>;
    let model = paper_model(6, formula_profiles());
    for step in 0..=28 {
        let mach = 0.25 * step as f64;
        let m = model.assemble(&x51a_load(mach, 200.0, PAPER_FUEL_KG_M, vec![0.0, 0.0]));
        let chol = m.mass.clone().cholesky().expect("SPD");
        let n = m.mass.nrows();
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n))
            .copy_from(&(-chol.solve(&m.stiffness)));
        a.view_mut((n, n), (n, n))
            .copy_from(&(-chol.solve(&m.damping)));
        let (values, vectors) = structure::eigen::eigen_small(&a).expect("converges");
        let scale = values.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let ac = a.map(|x| C::new(x, 0.0));
        for (l, v) in values.iter().zip(&vectors) {
            let residual = (&ac * v - v * *l).norm();
            assert!(
                residual <= 1e-11 * scale,
                "Ma {mach}: residual {residual:e}"
            );
        }
        let fm = faer::Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| a[(i, j)]);
        let reference = fm.as_ref().eigenvalues().expect("faer");
        // Match each of ours to the nearest remaining reference eigenvalue.
        let mut theirs: Vec<C> = reference.to_vec();
        for x in &values {
            let (index, d) = theirs
                .iter()
                .enumerate()
                .map(|(i, y)| (i, (x - y).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("same count");
            let y = theirs.remove(index);
            assert!(d <= f64::EPSILON.sqrt() * scale, "Ma {mach}: {x} vs {y}");
        }
    }
}

/// Defect guarded: the seam where the flight reaches the structure — v, v̇, the fuel, the
/// thermal weights, Mach and altitude of a flight state must all arrive in the load state (a dropped field would
/// freeze that input at zero for the whole run).
#[test]
fn load_state_carries_every_input_of_the_flight_state() {
    let flight = trajectory::FlightState {
        t_s: 1.5,
        speed_m_s: 812.0,
        accel_m_s2: 37.5,
        mach: 2.4,
        altitude_m: 1200.0,
        distance_m: 600.0,
        speed_of_sound_m_s: 338.3,
        fuel_kg_m: vec![180.25, 7.0],
        thermal_weights: vec![0.25, 0.75],
        walls: Vec::new(),
    };
    let load = LoadState::from_flight(&flight);
    assert_eq!(
        load,
        LoadState {
            speed_m_s: 812.0,
            accel_m_s2: 37.5,
            fuel_kg_m: vec![180.25, 7.0],
            thermal_weights: vec![0.25, 0.75],
            mach: 2.4,
            altitude_m: 1200.0,
        }
    );
}
