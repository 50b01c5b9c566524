//! Assembly at a new flight state and a full frozen-time analysis (target: the n = 6 analysis
//! under 20 µs on the 2-core CI machine).
#![allow(missing_docs)] // criterion_group! generates an undocumented pub fn

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use structure::reference::{formula_profiles, x51a_load};
use structure::{ModelSwitches, StructuralModel, SystemMatrices, Vehicle, analyze};

fn bench(c: &mut Criterion) {
    let vehicle = Vehicle::x51a();
    for n in [6, 20] {
        let model = StructuralModel::new(&vehicle, ModelSwitches::default(), n, formula_profiles());
        let load = x51a_load(3.2, 200.0, 120.0, vec![0.4, 0.6]);
        let mut out = SystemMatrices::zeros(model.dof());
        c.bench_function(&format!("assemble n={n}"), |b| {
            b.iter(|| model.assemble_into(black_box(&load), &mut out))
        });
        c.bench_function(
            &format!("frozen analysis n={n} (assembly + eigenvectors)"),
            |b| {
                b.iter(|| {
                    model.assemble_into(black_box(&load), &mut out);
                    analyze(&out, 0, 0.0).expect("analysis")
                })
            },
        );
    }
    c.bench_function("build model n=6 (coefficient matrices)", |b| {
        b.iter(|| StructuralModel::new(&vehicle, ModelSwitches::default(), 6, formula_profiles()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
