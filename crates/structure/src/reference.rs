//! Reference problems shared by tests, benches and examples.

use crate::assembly::{LoadState, StructuralModel, TemperatureProfile};
use crate::basis::BasisKind;
use crate::model::{Aerodynamics, ModelConfig, Preset, ThrustModel};
use crate::vehicle::Vehicle;
use std::path::Path;
use std::sync::Arc;
use trajectory::thermal::{RECONSTRUCTED_TABLES, T_REF_K, reconstructed_profile};

/// The paper's speed of sound: Mach = v / 340 m/s reproduces its Ma 5.4 (docs/model.md §6).
/// The same number as `trajectory::config::DEFAULT_SPEED_OF_SOUND_M_S` but a different fact
/// (what the paper used, not what a scenario defaults to): the tests hold the code's default to
/// the paper through it, so it is written here and not taken from the code under test.
pub const PAPER_SPEED_OF_SOUND_M_S: f64 = 340.0;

/// The paper's fuel load on segments a and b (kg/m), §2.
pub const PAPER_FUEL_KG_M: f64 = 250.8;

/// A uniform beam with EI = ρA = l = 1 (a solid 1 × 1 square, E = 12, ρ* = 1), no fuel.
pub fn uniform_beam() -> Vehicle {
    let text = r#"name = "uniform beam EI = rhoA = l = 1"
[material]
youngs_modulus_pa = 12.0
density_kg_m3 = 1.0
[[segment]]
name = "beam"
length_m = 1.0
section = { shape = "square_tube", side_m = 1.0, wall_m = 0.5 }
"#;
    Vehicle::from_toml_str(text, Path::new("reference::uniform_beam"))
        .expect("the constant text above is a valid vehicle (tested)")
}

/// [`uniform_beam`] (width 1) with `modes` elastic modes, the transport terms off
/// (`body_frame`), and the given basis, thrust operator and aerodynamic load: the loads'
/// reference problems (Beal's flexible missile, the piston-theory strip; docs/model.md §3.8–3.9).
pub fn uniform_loaded_model(
    basis: BasisKind,
    thrust: ThrustModel,
    aerodynamics: Aerodynamics,
    modes: usize,
) -> StructuralModel {
    let config = ModelConfig {
        basis,
        preset: Preset::BodyFrame,
        thrust,
        aerodynamics,
        ..Default::default()
    };
    StructuralModel::new(&uniform_beam(), config.switches(), modes, Vec::new())
}

/// The reconstructed Ma 2 and Ma 4 temperature rises from the docs/model.md §6 formula itself
/// (not the tables): ΔT = mean of windward and leeward − T_ref.
pub fn formula_profiles() -> Vec<TemperatureProfile> {
    RECONSTRUCTED_TABLES
        .iter()
        .map(|&(_, t_max_k, _)| {
            TemperatureProfile::Function(Arc::new(move |x_over_l| {
                let (windward, leeward) = reconstructed_profile(t_max_k, x_over_l);
                0.5 * (windward + leeward) - T_REF_K
            }))
        })
        .collect()
}

/// Load state of the default vehicle at a Mach number (340 m/s), acceleration and fuel.
pub fn x51a_load(
    mach: f64,
    accel_m_s2: f64,
    fuel_kg_m: f64,
    thermal_weights: Vec<f64>,
) -> LoadState {
    LoadState {
        speed_m_s: mach * PAPER_SPEED_OF_SOUND_M_S,
        accel_m_s2,
        fuel_kg_m: vec![fuel_kg_m],
        thermal_weights,
        mach,
        altitude_m: 0.0,
    }
}
