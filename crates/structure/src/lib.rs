//! # structure — the paper's Galerkin beam model
//!
//! A free-free Euler–Bernoulli beam on [0, l] moving axially with speed v(t) and acceleration
//! v̇(t) (paper Eqs 1–7). With y = Σⱼ qⱼφⱼ(x) on free-free modes (Eq. 8), Galerkin projection
//! gives M(t)q̈ + C(t)q̇ + K(t)q = 0 (Eq. 9) with (Eqs 10–12, and P = −v̇∫ₓˡρ)
//!
//! mᵢⱼ = ∫ρφᵢφⱼ,  cᵢⱼ = v∫(2ρφᵢφⱼ′ + ρ_xφᵢφⱼ),
//! kᵢⱼ = ∫EIφᵢ″φⱼ″ + v²∫(ρφᵢφⱼ″ + ρ_xφᵢφⱼ′) + v̇∫Rφᵢφⱼ″,  R(x) = ∫ₓˡρ.
//!
//! Modules: [`basis`] (free-free modes), [`quadrature`], [`vehicle`] (sections, fuel),
//! [`model`] (the scenario's model switches), [`terms`] (the structural terms as coefficient
//! matrices), [`assembly`] (affine M, C, K), [`modal`] (frozen-time modes) with [`eigen`],
//! [`eigenbasis`], [`expm`] and [`dense`] (the small dense kernels), [`tracking`] (MAC),
//! [`frozen`] (frozen-time studies: sweeps, critical speeds), [`simulation`] (the time loop),
//! [`observer`] (what the loop reports), [`reference`] (closed-form test vehicles), [`error`]
//! and [`fault`] (the testing hook).
//!
//! ## What this model does not capture
//! - ρ_t terms (the fuel burn's time derivative of density) are dropped, as in the paper.
//! - Aerodynamic forces beyond first-order piston theory (no unsteady or viscous loads), shear
//!   deformation, rotary inertia.
//! - The transport terms describe material moving through a fixed span; for a free-flying body
//!   they are questionable (see the `body_frame` preset). With them, C + Cᵀ = 2v[ρφφ]₀ˡ ≠ 0: energy
//!   enters or leaves at the free ends, and the default vehicle has growing modes at any v > 0.
//! - The paper's basis holds elastic modes of a uniform beam only; for a non-uniform vehicle the
//!   elastic-only Galerkin is a constrained problem (basis `with_rigid_modes` removes that).

pub mod assembly;
pub mod basis;
pub mod dense;
pub mod eigen;
pub mod eigenbasis;
pub mod error;
pub mod expm;
pub mod fault;
pub mod frozen;
pub mod modal;
pub mod model;
pub mod quadrature;
pub mod reference;
pub mod simulation;
pub mod terms;
/// The observer interface of the flight loop (defined in [`simulation::observer`]).
pub use simulation::observer;
pub mod tracking;
pub mod vehicle;

pub use assembly::{LoadState, StructuralModel, SystemMatrices, TemperatureProfile};
pub use basis::{Basis, BasisKind};
pub use error::{NumericalKind, StructureError};
pub use fault::{FaultKind, InjectedFault, inject_into_frozen_analyses};
pub use modal::{FrozenModes, ModeKind, StateMode, UndampedMode, analyze};
pub use model::{Aerodynamics, ModelConfig, ModelSwitches, Preset, ThrustModel};
pub use vehicle::Vehicle;

#[cfg(test)]
mod test_support {
    /// Reproducible uniform numbers in [−1, 1) (xorshift64) for the unit tests' random matrices.
    pub fn uniform(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    /// A(t) = A₀ + tA₁ with random real `size`×`size` A₀, A₁ (entries in [−1.5, 0.5)): a
    /// slowly changing matrix for the eigenbasis refinement's tests.
    pub fn drifting(seed: u64, size: usize) -> impl Fn(f64) -> nalgebra::DMatrix<f64> {
        let mut uniform = uniform(seed);
        let a0 = nalgebra::DMatrix::from_fn(size, size, |_, _| uniform() - 0.5);
        let a1 = nalgebra::DMatrix::from_fn(size, size, |_, _| uniform() - 0.5);
        move |t| &a0 + &a1 * t
    }
}
