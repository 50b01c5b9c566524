//! Cost of one time-loop ingredient at each number of modes n (the boost's flight state at
//! t = 5 s): the assembly of M, C, K, the frozen-time analysis (two eigen-solves), one Padé
//! exponential of a Magnus step's generator and one 2n×2n product (Φ's update).
//! `cargo run --release --example cost_breakdown [-- N ...]`; default n = 6 20 40.

use hyperbeam::scenario::Scenario;
use nalgebra::DMatrix;
use std::time::Instant;
use structure::LoadState;
use structure::expm::Expm;

fn per_call(repeats: u32, mut f: impl FnMut()) -> f64 {
    let clock = Instant::now();
    for _ in 0..repeats {
        f();
    }
    clock.elapsed().as_secs_f64() / f64::from(repeats) * 1e6
}

fn main() -> anyhow::Result<()> {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let sizes = if sizes.is_empty() {
        vec![6, 20, 40]
    } else {
        sizes
    };
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/x51a-boost-ma6.toml");
    println!("| n | assemble (µs) | analyze (µs) | expm (µs) | gemm (µs) | gemm (µs) |");
    println!("|---|---|---|---|---|---|");
    for n in sizes {
        let scenario = Scenario::load(&path)?;
        let model = scenario.model(Some(n));
        let f = scenario.flight.integrator().state_at(5.0)?;
        let load = LoadState::from_flight(&f);
        let mut m = model.assemble(&load);
        let assemble = per_call(200, || model.assemble_into(&load, &mut m));
        let analyze = per_call(20, || {
            structure::analyze(&m, model.basis().rigid_count(), 5.0).expect("analysis");
        });
        let size = 2 * n;
        let a = DMatrix::from_fn(size, size, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        let omega = &a * (1e-3 * 2e4 / a.norm() * (size as f64).sqrt());
        let z = nalgebra::DVector::from_element(size, 1.0);
        let mut out = z.clone();
        let mut e = Expm::new(size);
        let mut p = a.clone();
        let expm = per_call(200, || {
            e.apply_and_exp(&omega, &z, &mut out, &mut p);
        });
        let mut c = a.clone();
        let gemm = per_call(200, || c.gemm(1.0, &a, &omega, 0.0));
        let small = per_call(200, || structure::dense::gemm(&mut c, 1.0, &a, &omega, 0.0));
        println!("| {n} | {assemble:.1} | {analyze:.1} | {expm:.1} | {gemm:.1} | {small:.1} |");
    }
    Ok(())
}
