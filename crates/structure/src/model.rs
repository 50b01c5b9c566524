//! Model switches (scenario `[model]`, docs/model.md §3).

use crate::basis::BasisKind;
use serde::{Deserialize, Serialize};

/// Named starting points for the switches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// Every term of the paper's Eqs (10)–(12).
    #[default]
    Paper,
    /// All transport terms off: a free-flying body carries no material through a fixed span.
    BodyFrame,
}

/// Which operator the axial force of the thrust gives K (docs/model.md §3.8).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustModel {
    /// The paper's v̇∫Rφᵢφⱼ″: the follower load plus the transport term v̇∫ρφᵢφⱼ′.
    #[default]
    Paper,
    /// A thrust that stays aligned with the aft end's slope (Beal 1965): the geometric stiffness
    /// ∫Nφᵢ′φⱼ′ and the boundary term −Tφᵢ(0)φⱼ′(0).
    Follower,
    /// A thrust of fixed direction in space: the geometric stiffness alone.
    Dead,
}

/// Which aerodynamic load acts on the faces (docs/model.md §3.9).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aerodynamics {
    /// No aerodynamic load.
    #[default]
    None,
    /// First-order piston theory on both faces: stiffness ∝ q/β, damping ∝ q/(βV).
    PistonTheory,
}

/// The `[model]` table: a preset plus explicit overrides.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModelConfig {
    /// Galerkin basis.
    #[serde(default)]
    pub basis: BasisKind,
    /// Starting point for the term switches below.
    #[serde(default)]
    pub preset: Preset,
    /// Coriolis term 2ρvφᵢφⱼ′ in C.
    pub coriolis: Option<bool>,
    /// Density-gradient term vρ_xφᵢφⱼ in C.
    pub density_gradient: Option<bool>,
    /// Centripetal terms v²(ρφᵢφⱼ″ + ρ_xφᵢφⱼ′) in K.
    pub centripetal: Option<bool>,
    /// Axial force from acceleration, v̇∫Rφᵢφⱼ″ in K (R(x) = ∫ₓˡρ).
    pub axial_force: Option<bool>,
    /// Thermal softening E = E₀(1 + α_E ΔT).
    pub thermal: Option<bool>,
    /// The thrust's operator (when `axial_force` is on).
    #[serde(default)]
    pub thrust: ThrustModel,
    /// The aerodynamic load.
    #[serde(default)]
    pub aerodynamics: Aerodynamics,
}

/// Resolved switches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct ModelSwitches {
    /// Galerkin basis.
    pub basis: BasisKind,
    /// 2ρvφᵢφⱼ′ in C.
    pub coriolis: bool,
    /// vρ_xφᵢφⱼ in C.
    pub density_gradient: bool,
    /// v²(ρφᵢφⱼ″ + ρ_xφᵢφⱼ′) in K.
    pub centripetal: bool,
    /// v̇∫Rφᵢφⱼ″ in K.
    pub axial_force: bool,
    /// Thermal softening.
    pub thermal: bool,
    /// The thrust's operator.
    pub thrust: ThrustModel,
    /// The aerodynamic load.
    pub aerodynamics: Aerodynamics,
}

impl Default for ModelSwitches {
    fn default() -> Self {
        ModelConfig::default().switches()
    }
}

impl ModelConfig {
    /// The switches: the preset's values, overridden where a key is given.
    pub fn switches(&self) -> ModelSwitches {
        let transport = self.preset == Preset::Paper;
        ModelSwitches {
            basis: self.basis,
            coriolis: self.coriolis.unwrap_or(transport),
            density_gradient: self.density_gradient.unwrap_or(transport),
            centripetal: self.centripetal.unwrap_or(transport),
            axial_force: self.axial_force.unwrap_or(true),
            thermal: self.thermal.unwrap_or(true),
            thrust: self.thrust,
            aerodynamics: self.aerodynamics,
        }
    }
}
