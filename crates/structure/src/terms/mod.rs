//! The structural terms as units (docs/model.md §3): each term is a set of coefficient matrices,
//! each multiplied by one scalar of the flight state, so that
//!
//! M, C, K = Σ_c factor_c(load) · p_{d(c)} · A_c
//!
//! where p = (1, f₁, f₂, …) is the amount of the density component d a coefficient belongs to
//! (the structure, or one fuel region per kg/m of its fuel). A term's file computes its
//! matrices once per model; assembling at an instant is then a handful of n×n multiply-adds.
//!
//! | term | file | factor | target |
//! |---|---|---|---|
//! | inertia ∫ρφᵢφⱼ | here | 1 | M |
//! | bending stiffness ∫EIφᵢ″φⱼ″, thermal softening | [`thermal`] | 1, wₛ | K |
//! | Coriolis, density gradient, centripetal | [`transport`] | v, v² | C, K |
//! | thrust: paper, follower, dead | [`thrust`] | v̇ | K |
//! | piston theory | [`aerodynamic`] | q/β, q/(βV) | K, C |
//!
//! Adding a term: its own file (coefficients from the sampled basis and fields), a factor if
//! it needs a new scalar of the flight state ([`Factor`], [`LoadState`]), and its switch.
//! The order of the coefficients is the order of the sums, which fixes every result's last
//! bits: the elastic K first, then per density component its inertia, transport and thrust
//! terms, then the thermal shapes, then the loads that act on the surface.

pub mod aerodynamic;
pub(crate) mod thermal;
pub(crate) mod thrust;
pub(crate) mod transport;

use crate::basis::Basis;
use nalgebra::{DMatrix, DVector};

/// The instantaneous inputs of the structure: what the flight state means to M, C, K. Built
/// from a flight state in one place, [`LoadState::set_from_flight`].
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LoadState {
    /// v (m/s).
    pub speed_m_s: f64,
    /// v̇ (m/s²).
    pub accel_m_s2: f64,
    /// Fuel per length in each region (kg/m).
    pub fuel_kg_m: Vec<f64>,
    /// Weight of each temperature shape (see [`crate::TemperatureProfile`]).
    pub thermal_weights: Vec<f64>,
    /// Mach number (for β = √(M² − 1) of the aerodynamic load).
    pub mach: f64,
    /// Geometric altitude (m), for the free stream's density (US76) of the aerodynamic load.
    pub altitude_m: f64,
}

impl LoadState {
    /// What the flight state at t means to the structure.
    pub fn from_flight(f: &trajectory::FlightState) -> Self {
        let mut load = Self::default();
        load.set_from_flight(f);
        load
    }

    /// As [`from_flight`](Self::from_flight), into existing storage (no allocation once the
    /// vectors have their length): the one place a flight state becomes a load.
    pub fn set_from_flight(&mut self, f: &trajectory::FlightState) {
        self.speed_m_s = f.speed_m_s;
        self.accel_m_s2 = f.accel_m_s2;
        self.fuel_kg_m.clone_from(&f.fuel_kg_m);
        self.thermal_weights.clone_from(&f.thermal_weights);
        self.mach = f.mach;
        self.altitude_m = f.altitude_m;
    }
}

/// The loads at one instant in the units users read them (recordings, the flight table).
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize)]
pub struct LoadScalars {
    /// T = v̇·∫₀ˡρ (N): what accelerates the whole vehicle.
    pub thrust_n: f64,
    /// q = ½ρ∞V² (Pa), ρ∞ from US76 at the altitude; None outside its range (0–86 km).
    pub dynamic_pressure_pa: Option<f64>,
    /// q/β (Pa), piston theory's stiffness factor; 0 below its Mach (whether the model carries
    /// the term or not).
    pub q_over_beta_pa: Option<f64>,
}

/// Which matrix a coefficient adds to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Target {
    Mass,
    Damping,
    Stiffness,
}

/// The scalar of the flight state a coefficient matrix is multiplied by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Factor {
    One,
    /// v.
    Speed,
    /// v².
    SpeedSquared,
    /// v̇.
    Accel,
    /// The weight wₛ of temperature shape s.
    ThermalWeight(usize),
    /// q/β (Pa) of piston theory.
    PistonStiffness,
    /// q/(βV) (Pa·s/m) of piston theory.
    PistonDamping,
}

impl Factor {
    /// A zero factor skips its coefficient (a cold shape, piston theory below its Mach).
    fn skips_zero(self) -> bool {
        matches!(
            self,
            Factor::ThermalWeight(_) | Factor::PistonStiffness | Factor::PistonDamping
        )
    }
}

/// One coefficient: `target` += factor · p_component · `matrix`.
#[derive(Clone, Debug)]
pub(crate) struct Coefficient {
    pub target: Target,
    pub factor: Factor,
    /// 0: not scaled by a density amount (the structure, or a term of no density); r + 1:
    /// per kg/m of fuel region r.
    pub component: usize,
    pub matrix: DMatrix<f64>,
}

/// The coefficients of a model in assembly order; a coefficient of the same target, factor
/// and component as an earlier one is added into it (one multiply per distinct scalar).
#[derive(Clone, Debug, Default)]
pub(crate) struct Coefficients(pub Vec<Coefficient>);

impl Coefficients {
    /// Add `matrix` to the coefficient of (`target`, `factor`, `component`).
    pub fn add(&mut self, target: Target, factor: Factor, component: usize, matrix: DMatrix<f64>) {
        match self
            .0
            .iter_mut()
            .find(|c| c.target == target && c.factor == factor && c.component == component)
        {
            Some(c) => c.matrix += matrix,
            None => self.0.push(Coefficient {
                target,
                factor,
                component,
                matrix,
            }),
        }
    }

    /// M, C, K at `values` into `out`: each target starts from its first coefficient scaled,
    /// the others are multiply-added in order.
    pub fn assemble_into(&self, values: &FactorValues, fuel_kg_m: &[f64], out: &mut Matrices) {
        let mut started = [false; 3];
        for c in &self.0 {
            let mut s = values.of(c.factor);
            if c.component > 0 {
                s *= fuel_kg_m[c.component - 1];
            }
            let slot = c.target as usize;
            let m = out.target(c.target);
            if !started[slot] {
                m.copy_from(&c.matrix);
                if s != 1.0 {
                    *m *= s;
                }
                started[slot] = true;
            } else if !(s == 0.0 && c.factor.skips_zero()) {
                add_scaled(m, s, &c.matrix);
            }
        }
        for (slot, target) in [Target::Mass, Target::Damping, Target::Stiffness]
            .into_iter()
            .enumerate()
        {
            if !started[slot] {
                out.target(target).fill(0.0);
            }
        }
    }
}

/// The three matrices being assembled.
pub(crate) struct Matrices<'a> {
    pub mass: &'a mut DMatrix<f64>,
    pub damping: &'a mut DMatrix<f64>,
    pub stiffness: &'a mut DMatrix<f64>,
}

impl Matrices<'_> {
    fn target(&mut self, target: Target) -> &mut DMatrix<f64> {
        match target {
            Target::Mass => self.mass,
            Target::Damping => self.damping,
            Target::Stiffness => self.stiffness,
        }
    }
}

/// The factors' values at one load.
pub(crate) struct FactorValues<'a> {
    pub speed_m_s: f64,
    pub speed_squared: f64,
    pub accel_m_s2: f64,
    pub thermal_weights: &'a [f64],
    pub piston: aerodynamic::PistonFactors,
}

impl FactorValues<'_> {
    fn of(&self, factor: Factor) -> f64 {
        match factor {
            Factor::One => 1.0,
            Factor::Speed => self.speed_m_s,
            Factor::SpeedSquared => self.speed_squared,
            Factor::Accel => self.accel_m_s2,
            Factor::ThermalWeight(s) => self.thermal_weights[s],
            Factor::PistonStiffness => self.piston.q_over_beta_pa,
            Factor::PistonDamping => self.piston.q_over_beta_v_pa_s_m,
        }
    }
}

/// A mass-per-length field sampled for quadrature: values, smooth slope, R(x) = ∫ₓˡ, jumps.
pub(crate) struct DensityField {
    pub value: Vec<f64>,
    pub slope: Vec<f64>,
    pub remaining: Vec<f64>,
    /// R(0) = ∫₀ˡρ: the whole mass of the field (per unit of its amount).
    pub total: f64,
    /// (x_k, ρ(x_k⁺) − ρ(x_k⁻)) at interior points.
    pub jumps: Vec<(f64, f64)>,
}

/// Basis functions sampled at the quadrature points: rows = points, columns = functions.
pub(crate) struct SampledBasis {
    pub value: DMatrix<f64>,
    pub slope: DMatrix<f64>,
    pub curvature: DMatrix<f64>,
}

/// What a term computes its coefficients from: the quadrature weights, the sampled basis and
/// the basis itself (for point terms).
pub(crate) struct TermContext<'a> {
    pub weights: &'a [f64],
    pub sampled: &'a SampledBasis,
    pub basis: &'a Basis,
}

impl TermContext<'_> {
    /// ∫ a_i(x) f(x) b_j(x) dx by the rule.
    pub fn integral(&self, a: &DMatrix<f64>, f: &[f64], b: &DMatrix<f64>) -> DMatrix<f64> {
        weighted(a, self.weights, f, b)
    }

    /// φ(x) and φ′(x) of every basis function.
    pub fn row(&self, x: f64) -> (DVector<f64>, DVector<f64>) {
        basis_row(self.basis, x)
    }
}

/// φ(x) and φ′(x) of every function of `basis`.
pub(crate) fn basis_row(basis: &Basis, x: f64) -> (DVector<f64>, DVector<f64>) {
    let n = basis.len();
    let values: Vec<_> = (0..n).map(|i| basis.evaluate(i, x)).collect();
    (
        DVector::from_iterator(n, values.iter().map(|v| v.value)),
        DVector::from_iterator(n, values.iter().map(|v| v.slope)),
    )
}

/// The inertia of density component `component`: ∫ρφᵢφⱼ into M.
pub(crate) fn inertia(
    ctx: &TermContext,
    field: &DensityField,
    component: usize,
    out: &mut Coefficients,
) {
    let b = ctx.sampled;
    out.add(
        Target::Mass,
        Factor::One,
        component,
        ctx.integral(&b.value, &field.value, &b.value),
    );
}

/// out += s·m, element-wise.
pub(crate) fn add_scaled(out: &mut DMatrix<f64>, s: f64, m: &DMatrix<f64>) {
    for (o, x) in out.as_mut_slice().iter_mut().zip(m.as_slice()) {
        *o += s * x;
    }
}

/// ∫ a_i(x) f(x) b_j(x) dx ≈ Σ_p w_p f_p a[p, i] b[p, j], as aᵀ·diag(w f)·b.
pub(crate) fn weighted(a: &DMatrix<f64>, w: &[f64], f: &[f64], b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut scaled = b.clone();
    for (p, mut row) in scaled.row_iter_mut().enumerate() {
        row *= w[p] * f[p];
    }
    a.transpose() * scaled
}
