//! scratch
use structure::*;
fn main() {
    let v = Vehicle::x51a();
    for basis in [BasisKind::Paper, BasisKind::WithRigidModes] {
    let sw = ModelConfig { basis, ..Default::default() }.switches();
    for n in [2, 4, 6, 10, 20] {
        let model = StructuralModel::new(&v, sw, n, vec![]);
        let r = model.basis().rigid_count();
        let load = |mach: f64, fuel: f64| LoadState { speed_m_s: mach * 340.0, accel_m_s2: 0.0, fuel_kg_m: vec![fuel], thermal_weights: vec![] };
        let a0 = analyze(&model.assemble(&load(0.0, 250.8)), r, 0.0).unwrap();
        // critical Mach by bisection on K(r,r)
        let k11 = |m: f64| model.assemble(&load(m, 250.8)).stiffness[(r, r)];
        let (mut lo, mut hi) = (0.0, 10.0);
        for _ in 0..60 { let mid = 0.5*(lo+hi); if k11(mid) > 0.0 { lo = mid } else { hi = mid } }
        let el: Vec<_> = a0.full.iter().filter(|m| m.kind == ModeKind::Elastic).collect();
        let und: Vec<_> = a0.undamped.iter().filter(|m| m.kind == ModeKind::Elastic).collect();
        let empty = analyze(&model.assemble(&LoadState{accel_m_s2: 45.0, ..load(0.0, 0.0)}), r, 0.0).unwrap();
        let full45 = analyze(&model.assemble(&LoadState{accel_m_s2: 45.0, ..load(0.0, 250.8)}), r, 0.0).unwrap();
        let div = {
            let (mut lo, mut hi) = (0.0, 10.0);
            for _ in 0..50 { let mid = 0.5*(lo+hi); if analyze(&model.assemble(&load(mid, 250.8)), r, 0.0).unwrap().is_divergent() { hi = mid } else { lo = mid } }
            hi };
        println!("{basis:?} n={n}: diag f1={:.3} f2={:.3} | undamped f1={:.3} f2={:.3} | full f1={:.3} f2 = {:.3} | Ma_crit(K11)={:.4} | Ma_div={div:.4} | f1diag empty-full@45 = {:.3} undamped {:.3}",
          a0.diagonal_hz[r], a0.diagonal_hz[r+1], und[0].frequency_hz, und[1].frequency_hz, el[0].frequency_hz, el[1].frequency_hz, lo,
          empty.diagonal_hz[r]-full45.diagonal_hz[r], empty.undamped.iter().find(|m| m.kind==ModeKind::Elastic).unwrap().frequency_hz - full45.undamped.iter().find(|m| m.kind==ModeKind::Elastic).unwrap().frequency_hz);
        let a1 = analyze(&model.assemble(&load(1.0, 250.8)), r, 0.0).unwrap();
        println!("   Ma1 growth: {:?}", a1.full.iter().map(|m| (m.kind, m.frequency_hz, m.growth_rate_1_s)).collect::<Vec<_>>());
    }}
}
