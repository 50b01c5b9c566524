//! Convergence with the number of modes, for both bases: prints the markdown table of
//! docs/convergence.md (`cargo run --release -p structure --example convergence`).

use structure::reference::{PAPER_FUEL_KG_M, x51a_load};
use structure::{BasisKind, ModeKind, ModelConfig, StructuralModel, Vehicle, analyze};

fn main() {
    let vehicle = Vehicle::x51a();
    println!(
        "| basis | n | f₁ diagonal Hz | f₁ undamped Hz | f₂ undamped Hz | Ma where K(1,1) = 0 | Ma where M⁻¹K first has a real eigenvalue ≤ 0 | Ma where M⁻¹K first has a complex pair |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for basis in [BasisKind::Paper, BasisKind::WithRigidModes] {
        let switches = ModelConfig {
            basis,
            ..Default::default()
        }
        .switches();
        for n in [2, 4, 6, 10, 20] {
            let model = StructuralModel::new(&vehicle, switches, n, vec![]);
            let r = model.basis().rigid_count();
            let frozen = |mach: f64| {
                analyze(
                    &model.assemble(&x51a_load(mach, 0.0, PAPER_FUEL_KG_M, vec![])),
                    r,
                    mach,
                )
                .expect("analysis")
            };
            let rest = frozen(0.0);
            let elastic: Vec<f64> = rest
                .undamped
                .iter()
                .filter(|m| m.kind == ModeKind::Elastic)
                .map(|m| m.frequency_hz)
                .collect();
            let k11 = |mach: f64| {
                model
                    .assemble(&x51a_load(mach, 0.0, PAPER_FUEL_KG_M, vec![]))
                    .stiffness[(r, r)]
            };
            let bisect = |pred: &dyn Fn(f64) -> bool| -> Option<f64> {
                // First Mach in [0, 10] on a 0.01 grid where pred holds, refined by bisection.
                let k = (0..=1000).find(|&k| pred(k as f64 * 0.01))?;
                let (mut lo, mut hi) = ((k.max(1) - 1) as f64 * 0.01, k as f64 * 0.01);
                for _ in 0..30 {
                    let mid = 0.5 * (lo + hi);
                    if pred(mid) { hi = mid } else { lo = mid }
                }
                Some(hi)
            };
            let show = |m: Option<f64>| m.map_or("none ≤ Ma 10".into(), |m| format!("{m:.3}"));
            let critical = bisect(&|m| k11(m) <= 0.0);
            let divergence = bisect(&|m| frozen(m).is_divergent());
            let complex = bisect(&|m| frozen(m).undamped_coalesced());
            println!(
                "| {basis:?} | {n} | {:.3} | {:.3} | {:.3} | {} | {} | {} |",
                rest.diagonal_hz[r],
                elastic[0],
                elastic[1],
                show(critical),
                show(divergence),
                show(complex)
            );
        }
    }
}
