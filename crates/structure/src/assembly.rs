//! Galerkin matrices of the paper (Eqs 10–12) and their affine decomposition; each term's
//! coefficients are computed in its own file under [`crate::terms`], this file samples the
//! basis and the fields for them and assembles.
//!
//! With P = −v̇R, R(x) = ∫ₓˡρ and P_x = v̇ρ, the v̇ρφᵢφⱼ′ term of Eq. 12 cancels −P_xφᵢφⱼ′ and
//!
//! mᵢⱼ = ∫ρφᵢφⱼ
//! cᵢⱼ = v·∫(2ρφᵢφⱼ′ + ρ_xφᵢφⱼ)
//! kᵢⱼ = ∫EIφᵢ″φⱼ″ + v²∫(ρφᵢφⱼ″ + ρ_xφᵢφⱼ′) + v̇∫Rφᵢφⱼ″
//!
//! ρ_x is distributional: inside a segment it is ρ*A′(x); at an interior jump x_k of ρ
//! it adds Δρ_k·δ(x − x_k), i.e. point terms Δρ_k φᵢ(x_k)φⱼ(x_k) and Δρ_k φᵢ(x_k)φⱼ′(x_k).
//!
//! ρ = ρ_s(x) + Σᵣ fᵣχᵣ(x) and E = E₀(1 + α_E Σₛ wₛψₛ(x)) are affine in the fuel fᵣ and the
//! weights wₛ of the temperature field's shapes ψₛ, so every matrix is a fixed combination of
//! coefficient matrices:
//!
//! M = Σ_d p_d M_d,  C = v Σ_d p_d C_d,  K = K_E + Σₛ wₛK_s + v² Σ_d p_d K_d^v + v̇ Σ_d p_d K_d^a
//!
//! with p = (1, f₁, f₂, …) over the density components d = (structure, fuel regions…).

use crate::basis::Basis;
use crate::error::StructureError;
use crate::model::{Aerodynamics, ModelSwitches};
use crate::quadrature::{Quadrature, gauss_legendre};
use crate::terms::aerodynamic::{self, PistonFactors};
use crate::terms::thermal::{self, Softening};
use crate::terms::{
    self, Coefficients, DensityField, FactorValues, LoadScalars, Matrices, SampledBasis,
    TermContext, basis_row, thrust, transport,
};
use crate::vehicle::Vehicle;
use nalgebra::DMatrix;

pub use crate::terms::LoadState;
pub use crate::terms::thermal::TemperatureProfile;

/// M, C, K at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemMatrices {
    /// M (kg between elastic functions, which are dimensionless; docs/model.md §1).
    pub mass: DMatrix<f64>,
    /// C.
    pub damping: DMatrix<f64>,
    /// K.
    pub stiffness: DMatrix<f64>,
}

impl SystemMatrices {
    /// All-zero n×n matrices.
    pub fn zeros(n: usize) -> Self {
        Self {
            mass: DMatrix::zeros(n, n),
            damping: DMatrix::zeros(n, n),
            stiffness: DMatrix::zeros(n, n),
        }
    }

    /// M⁻¹[K | C] into `out` (n×2n) in one SPD solve; false when M is not positive definite.
    pub fn solve_mass_into(&self, out: &mut DMatrix<f64>) -> bool {
        let n = self.mass.nrows();
        out.columns_mut(0, n).copy_from(&self.stiffness);
        out.columns_mut(n, n).copy_from(&self.damping);
        crate::dense::solve_spd_in_place(&self.mass, out)
    }
}

/// The state matrix [[0, diag Ω₀], [−M⁻¹K·diag(1/Ω₀), −M⁻¹C]] (2n×2n) into `a` from
/// `solved` = M⁻¹[K C] ([`SystemMatrices::solve_mass_into`]), column by column of contiguous
/// slices; `omega0` None for Ω₀ = 1, the plain A = [[0, I], [−M⁻¹K, −M⁻¹C]].
pub fn state_matrix_into(solved: &DMatrix<f64>, omega0: Option<&[f64]>, a: &mut DMatrix<f64>) {
    let n = solved.nrows();
    let solved = solved.as_slice();
    for (j, column) in a.as_mut_slice().chunks_exact_mut(2 * n).enumerate() {
        let (upper, lower) = column.split_at_mut(n);
        upper.fill(0.0);
        let source = &solved[j * n..(j + 1) * n];
        match omega0 {
            Some(omega0) if j < n => {
                let scale = -1.0 / omega0[j];
                for (o, &x) in lower.iter_mut().zip(source) {
                    *o = x * scale;
                }
            }
            _ => {
                if j >= n {
                    upper[j - n] = omega0.map_or(1.0, |omega0| omega0[j - n]);
                }
                for (o, &x) in lower.iter_mut().zip(source) {
                    *o = -x;
                }
            }
        }
    }
}

/// Quadrature resolution: pieces no longer than l/(n + 2) (≤ l/16), `ORDER` points each.
const ORDER: usize = 12;

/// The structural model of one vehicle: coefficient matrices computed once.
#[derive(Clone, Debug)]
pub struct StructuralModel {
    basis: Basis,
    vehicle: Vehicle,
    switches: ModelSwitches,
    profiles: Vec<TemperatureProfile>,
    rule_refinement: usize,
    /// Every term's coefficients in assembly order.
    coefficients: Coefficients,
    /// α_E ψₛ at the quadrature points (for the E > 0 check).
    softening: Softening,
    /// ∫₀ˡρ of each density component (kg, per kg/m of fuel for a region).
    component_mass_kg: Vec<f64>,
    /// Boundary matrices [φᵢφⱼ] at x = l and at x = 0.
    ends: [DMatrix<f64>; 2],
}

impl StructuralModel {
    /// Build the model of `vehicle` with `elastic_modes` elastic modes.
    pub fn new(
        vehicle: &Vehicle,
        switches: ModelSwitches,
        elastic_modes: usize,
        profiles: Vec<TemperatureProfile>,
    ) -> Self {
        Self::with_refinement(vehicle, switches, elastic_modes, profiles, 1)
    }

    /// As [`new`](Self::new) with `refinement`× the quadrature points per piece (for
    /// convergence checks).
    pub fn with_refinement(
        vehicle: &Vehicle,
        switches: ModelSwitches,
        elastic_modes: usize,
        profiles: Vec<TemperatureProfile>,
        refinement: usize,
    ) -> Self {
        let basis = Basis::new(switches.basis, elastic_modes, vehicle.length_m());
        let mut model = Self {
            basis,
            vehicle: vehicle.clone(),
            switches,
            profiles,
            rule_refinement: refinement.max(1),
            coefficients: Coefficients::default(),
            softening: Softening::default(),
            component_mass_kg: Vec::new(),
            ends: [DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)],
        };
        let rule = model.rule();
        let sampled = model.sample_basis(&rule);
        let ctx = TermContext {
            weights: &rule.weights,
            sampled: &sampled,
            basis: &model.basis,
        };
        let mut coefficients = Coefficients::default();
        let ei0 = thermal::bending_rigidity(vehicle, &rule.points);
        thermal::add_elastic(&ctx, &ei0, &mut coefficients);
        let mut component_mass_kg = Vec::new();
        for d in 0..=vehicle.fuel_regions.len() {
            let field = model.component_field(&rule, d);
            model.density_terms(&ctx, &field, d, &mut coefficients);
            component_mass_kg.push(field.total);
        }
        let softening = thermal::add_shapes(
            switches.thermal,
            vehicle,
            &model.profiles,
            &rule.points,
            &ei0,
            &ctx,
            &mut coefficients,
        );
        if model.has_aerodynamics() {
            aerodynamic::add(
                &ctx,
                &aerodynamic::widths(vehicle, &rule.points),
                &mut coefficients,
            );
        }
        let l = vehicle.length_m();
        let at = |x: f64| basis_row(&model.basis, x).0;
        let (tip, aft) = (at(l), at(0.0));
        model.ends = [&tip * tip.transpose(), &aft * aft.transpose()];
        model.coefficients = coefficients;
        model.softening = softening;
        model.component_mass_kg = component_mass_kg;
        model
    }

    /// The basis.
    pub fn basis(&self) -> &Basis {
        &self.basis
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The switches.
    pub fn switches(&self) -> ModelSwitches {
        self.switches
    }

    /// Number of generalised coordinates.
    pub fn dof(&self) -> usize {
        self.basis.len()
    }

    /// Number of temperature shapes.
    pub fn shape_count(&self) -> usize {
        self.profiles.len()
    }

    /// The composite quadrature rule: breakpoints at segment ends and table knots.
    fn rule(&self) -> Quadrature {
        let l = self.vehicle.length_m();
        let mut breakpoints = self.vehicle.breakpoints_m();
        for profile in &self.profiles {
            breakpoints.extend(profile.knots().iter().map(|k| (k * l).clamp(0.0, l)));
        }
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * l);
        let pieces = (self.basis.elastic_count() + 2).max(16) as f64;
        Quadrature::composite(&breakpoints, l / pieces, ORDER * self.rule_refinement)
    }

    fn sample_basis(&self, rule: &Quadrature) -> SampledBasis {
        let (p, n) = (rule.points.len(), self.basis.len());
        let mut s = SampledBasis {
            value: DMatrix::zeros(p, n),
            slope: DMatrix::zeros(p, n),
            curvature: DMatrix::zeros(p, n),
        };
        for (row, &x) in rule.points.iter().enumerate() {
            for j in 0..n {
                let v = self.basis.evaluate(j, x);
                s.value[(row, j)] = v.value;
                s.slope[(row, j)] = v.slope;
                s.curvature[(row, j)] = v.curvature;
            }
        }
        s
    }

    /// Density component d: 0 = structure ρ*A, r + 1 = fuel region r (per kg/m of fuel).
    fn component_field(&self, rule: &Quadrature, d: usize) -> DensityField {
        let v = &self.vehicle;
        let in_region = |seg: usize| -> f64 {
            if d == 0 {
                0.0
            } else if v.fuel_regions[d - 1].segments.contains(&seg) {
                1.0
            } else {
                0.0
            }
        };
        let density = |seg: usize, x: f64| -> (f64, f64) {
            if d == 0 {
                let s = &v.segments[seg];
                let rho = s.material.density_kg_m3;
                let p = s.section_at(x);
                (rho * p.area_m2, rho * p.area_slope_m)
            } else {
                (in_region(seg), 0.0)
            }
        };
        self.field_from(rule, &density)
    }

    /// Samples any piecewise-smooth density given per segment as (value, smooth slope).
    fn field_from(
        &self,
        rule: &Quadrature,
        density: &dyn Fn(usize, f64) -> (f64, f64),
    ) -> DensityField {
        let v = &self.vehicle;
        let (nodes, weights) = gauss_legendre(6); // exact for ρ of degree ≤ 11 in a segment
        let integral = |seg: usize, a: f64, b: f64| -> f64 {
            let (half, mid) = (0.5 * (b - a), 0.5 * (a + b));
            nodes
                .iter()
                .zip(&weights)
                .map(|(t, w)| half * w * density(seg, mid + half * t).0)
                .sum()
        };
        let n_seg = v.segments.len();
        // Mass forward of each segment's end.
        let mut forward = vec![0.0; n_seg];
        for k in (0..n_seg.saturating_sub(1)).rev() {
            let s = &v.segments[k + 1];
            forward[k] = forward[k + 1] + integral(k + 1, s.x_start_m, s.x_end_m);
        }
        let mut field = DensityField {
            value: Vec::with_capacity(rule.points.len()),
            slope: Vec::with_capacity(rule.points.len()),
            remaining: Vec::with_capacity(rule.points.len()),
            total: forward[0] + integral(0, 0.0, v.segments[0].x_end_m),
            jumps: Vec::new(),
        };
        for &x in &rule.points {
            let k = v.segment_index_at(x);
            let (value, slope) = density(k, x);
            field.value.push(value);
            field.slope.push(slope);
            field
                .remaining
                .push(forward[k] + integral(k, x, v.segments[k].x_end_m));
        }
        for k in 1..n_seg {
            let x = v.segments[k].x_start_m;
            let jump = density(k, x).0 - density(k - 1, x).0;
            if jump != 0.0 {
                field.jumps.push((x, jump));
            }
        }
        field
    }

    /// The terms proportional to density component `component`'s amount: inertia, transport,
    /// thrust (in this order, the order of the sums).
    fn density_terms(
        &self,
        ctx: &TermContext,
        field: &DensityField,
        component: usize,
        out: &mut Coefficients,
    ) {
        terms::inertia(ctx, field, component, out);
        transport::add(&self.switches, ctx, field, component, out);
        if self.switches.axial_force {
            thrust::add(self.switches.thrust, ctx, field, component, out);
        }
    }

    fn check_load(&self, load: &LoadState) {
        assert_eq!(
            load.fuel_kg_m.len(),
            self.vehicle.fuel_regions.len(),
            "one fuel value per region"
        );
        assert_eq!(
            load.thermal_weights.len(),
            self.profiles.len(),
            "one weight per temperature shape"
        );
    }

    /// The factors of the terms at `load`.
    fn factor_values<'l>(&self, load: &'l LoadState) -> FactorValues<'l> {
        let v = load.speed_m_s;
        FactorValues {
            speed_m_s: v,
            speed_squared: v * v,
            accel_m_s2: load.accel_m_s2,
            thermal_weights: &load.thermal_weights,
            piston: if self.has_aerodynamics() {
                PistonFactors::at(load)
            } else {
                PistonFactors::default()
            },
        }
    }

    /// Whether the model carries the piston-theory load (and so reads the load's altitude).
    pub fn has_aerodynamics(&self) -> bool {
        self.switches.aerodynamics == Aerodynamics::PistonTheory
    }

    /// The thrust, the dynamic pressure and q/β at `load`.
    pub fn load_scalars(&self, load: &LoadState) -> LoadScalars {
        let density = trajectory::us76::at_geometric_altitude(load.altitude_m)
            .ok()
            .map(|a| a.density_kg_m3);
        LoadScalars {
            thrust_n: self.thrust_n(load),
            dynamic_pressure_pa: density
                .map(|rho| aerodynamic::dynamic_pressure_pa(rho, load.speed_m_s)),
            q_over_beta_pa: density.map(|_| PistonFactors::at(load).q_over_beta_pa),
        }
    }

    /// The thrust T = v̇·∫₀ˡρ (N) at `load`: what accelerates the whole vehicle.
    pub fn thrust_n(&self, load: &LoadState) -> f64 {
        let mut mass = self.component_mass_kg[0];
        for (m, f) in self.component_mass_kg[1..].iter().zip(&load.fuel_kg_m) {
            mass += m * f;
        }
        load.accel_m_s2 * mass
    }

    /// M, C, K at `load` by the affine decomposition: a few n×n multiply-adds.
    pub fn assemble(&self, load: &LoadState) -> SystemMatrices {
        let mut out = SystemMatrices::zeros(self.dof());
        self.assemble_into(load, &mut out);
        out
    }

    /// As [`assemble`](Self::assemble), into existing storage (no allocation).
    pub fn assemble_into(&self, load: &LoadState, out: &mut SystemMatrices) {
        self.check_load(load);
        let values = self.factor_values(load);
        self.coefficients.assemble_into(
            &values,
            &load.fuel_kg_m,
            &mut Matrices {
                mass: &mut out.mass,
                damping: &mut out.damping,
                stiffness: &mut out.stiffness,
            },
        );
    }

    /// Smallest E/E₀ along the beam at these thermal weights; the model needs it > 0.
    pub fn min_modulus_ratio(&self, thermal_weights: &[f64]) -> f64 {
        if !self.switches.thermal || thermal_weights.iter().all(|&w| w == 0.0) {
            return 1.0;
        }
        let points = self.softening.per_shape.first().map_or(0, Vec::len);
        (0..points)
            .map(|p| {
                1.0 + self
                    .softening
                    .per_shape
                    .iter()
                    .zip(thermal_weights)
                    .map(|(s, w)| w * s[p])
                    .sum::<f64>()
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Checks that E stays positive; the error names the margin.
    pub fn check_thermal(&self, t_s: f64, thermal_weights: &[f64]) -> Result<(), StructureError> {
        // Cheap sufficient test first: α_E ψₛ(x) lies in [minₛ, maxₛ], so
        // E/E₀ ≥ 1 + Σₛ min(wₛ minₛ, wₛ maxₛ) (= 1 + Σₛ wₛ minₛ for weights ≥ 0, the tables';
        // the aerothermal model's weights are negative while a skin is below T_ref).
        if self.switches.thermal {
            let bound = 1.0
                + self
                    .softening
                    .min
                    .iter()
                    .zip(&self.softening.max)
                    .zip(thermal_weights)
                    .map(|((lo, hi), w)| (w * lo).min(w * hi))
                    .sum::<f64>();
            if bound > 0.0 {
                return Ok(());
            }
        }
        let ratio = self.min_modulus_ratio(thermal_weights);
        if ratio > 0.0 {
            Ok(())
        } else {
            Err(StructureError::State {
                t_s,
                message: format!(
                    "thermal softening makes E/E0 = {ratio:.3} <= 0 somewhere on the beam \
                     (weights {thermal_weights:?}); check thermoelastic_coefficient_1_k and the tables"
                ),
            })
        }
    }

    /// M, C, K at `load` by direct quadrature of the total fields (no decomposition): the
    /// reference the affine assembly is tested against. The terms' coefficients of the total
    /// density (one component) and of the total E, evaluated at the same factors.
    pub fn assemble_direct(&self, load: &LoadState) -> SystemMatrices {
        self.check_load(load);
        let rule = self.rule();
        let sampled = self.sample_basis(&rule);
        let ctx = TermContext {
            weights: &rule.weights,
            sampled: &sampled,
            basis: &self.basis,
        };
        let v = &self.vehicle;
        let l = v.length_m();
        let ei: Vec<f64> = rule
            .points
            .iter()
            .map(|&x| {
                let s = &v.segments[v.segment_index_at(x)];
                let mut dt = 0.0;
                if self.switches.thermal {
                    for (profile, &w) in self.profiles.iter().zip(&load.thermal_weights) {
                        dt += w * profile.delta_t_k(x / l);
                    }
                }
                let e = s.material.youngs_modulus_pa
                    * (1.0 + s.material.thermoelastic_coefficient_1_k * dt);
                e * s.section_at(x).second_moment_m4
            })
            .collect();
        let total = |seg: usize, x: f64| -> (f64, f64) {
            let s = &v.segments[seg];
            (
                v.mass_per_length_kg_m(seg, x, &load.fuel_kg_m),
                s.material.density_kg_m3 * s.section_at(x).area_slope_m,
            )
        };
        let field = self.field_from(&rule, &total);
        let mut coefficients = Coefficients::default();
        thermal::add_elastic(&ctx, &ei, &mut coefficients);
        self.density_terms(&ctx, &field, 0, &mut coefficients);
        if self.has_aerodynamics() {
            aerodynamic::add(
                &ctx,
                &aerodynamic::widths(v, &rule.points),
                &mut coefficients,
            );
        }
        let n = self.dof();
        let mut out = SystemMatrices::zeros(n);
        coefficients.assemble_into(
            &self.factor_values(load),
            &[],
            &mut Matrices {
                mass: &mut out.mass,
                damping: &mut out.damping,
                stiffness: &mut out.stiffness,
            },
        );
        out
    }

    /// The boundary matrix [ρφᵢφⱼ]₀ˡ = ρ(l)φ(l)φ(l)ᵀ − ρ(0)φ(0)φ(0)ᵀ at `load`'s fuel.
    pub fn boundary_matrix(&self, load: &LoadState) -> DMatrix<f64> {
        let (v, fuel) = (&self.vehicle, &load.fuel_kg_m);
        let last = v.segments.len() - 1;
        v.mass_per_length_kg_m(last, v.length_m(), fuel) * &self.ends[0]
            - v.mass_per_length_kg_m(0, 0.0, fuel) * &self.ends[1]
    }
}
