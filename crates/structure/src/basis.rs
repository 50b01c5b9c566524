//! Free-free Euler–Bernoulli beam modes (paper Eq. 8), evaluated in a numerically stable form,
//! plus the optional rigid-body functions `1` and `x − l/2` (docs/model.md §9).
//!
//! The elastic functions on [0, l], with z = λⱼx and L = λⱼl a root of cosh L·cos L = 1, are
//!
//! φⱼ(x) = ½[cosh z + cos z] − ½σⱼ[sinh z + sin z],  σⱼ = (sinh L + sin L)/(cosh L − cos L),
//!
//! so φⱼ(0) = 1. For high modes cosh z − σ sinh z cancels catastrophically; we write it as
//! ½(1 − σ)e^z + ½(1 + σ)e^(−z) with (1 − σ)e^z = (e^(−L) − cos L − sin L)·e^(z−L)/D̂,
//! D̂ = ½(1 + e^(−2L) − 2 cos L·e^(−L)), in which nothing overflows or cancels.

use serde::{Deserialize, Serialize};

/// Which functions span the Galerkin subspace.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BasisKind {
    /// The paper's basis: elastic free-free modes only.
    #[default]
    Paper,
    /// The two rigid-body functions (1, x − l/2) first, then the elastic modes.
    WithRigidModes,
}

impl BasisKind {
    /// Number of rigid-body functions this basis puts first (0 or 2).
    pub fn rigid_count(self) -> usize {
        match self {
            Self::Paper => 0,
            Self::WithRigidModes => 2,
        }
    }
}

/// Value and first two x-derivatives of one basis function at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeValue {
    /// φ(x)
    pub value: f64,
    /// φ′(x) (1/m)
    pub slope: f64,
    /// φ″(x) (1/m²)
    pub curvature: f64,
}

/// The basis: `rigid_count` rigid functions followed by `elastic_count` elastic modes.
#[derive(Clone, Debug)]
pub struct Basis {
    kind: BasisKind,
    length_m: f64,
    /// λⱼl of each elastic mode.
    eigenvalue_lengths: Vec<f64>,
    /// σⱼ of each elastic mode.
    sigmas: Vec<f64>,
    /// (e^(−L) − cos L − sin L)/D̂ for each mode: the stable coefficient of e^(z−L).
    growing_coefficients: Vec<f64>,
}

/// The j-th root (j ≥ 1) of cosh L·cos L = 1 with L > 0, by Newton's method on
/// f(L) = cos L − 1/cosh L, started at (j + ½)π (the asymptote of the roots).
pub fn free_free_root(j: usize) -> f64 {
    assert!(j >= 1, "free-free roots are numbered from 1");
    let mut root = (j as f64 + 0.5) * std::f64::consts::PI;
    for _ in 0..50 {
        let sech = 1.0 / root.cosh();
        let f = root.cos() - sech;
        let df = -root.sin() + sech * root.tanh();
        let step = f / df;
        root -= step;
        if step.abs() <= 1e-15 * root {
            break;
        }
    }
    root
}

impl Basis {
    /// A basis of `elastic_count` elastic modes on a beam of length `length_m`.
    pub fn new(kind: BasisKind, elastic_count: usize, length_m: f64) -> Self {
        assert!(length_m > 0.0 && elastic_count >= 1);
        let eigenvalue_lengths: Vec<f64> = (1..=elastic_count).map(free_free_root).collect();
        let mut sigmas = Vec::with_capacity(elastic_count);
        let mut growing_coefficients = Vec::with_capacity(elastic_count);
        for &big_l in &eigenvalue_lengths {
            let e = (-big_l).exp();
            let (s, c) = big_l.sin_cos();
            // cosh L − cos L = e^L·D̂,  sinh L + sin L = e^L·½(1 − e^(−2L) + 2 sin L·e^(−L)).
            let d_hat = 0.5 * (1.0 + e * e - 2.0 * c * e);
            sigmas.push(0.5 * (1.0 - e * e + 2.0 * s * e) / d_hat);
            // 1 − σ = (cosh L − cos L − sinh L − sin L)/(cosh L − cos L) = (e^(−L) − cos L − sin L)/(e^L·D̂)
            growing_coefficients.push((e - c - s) / d_hat);
        }
        Self {
            kind,
            length_m,
            eigenvalue_lengths,
            sigmas,
            growing_coefficients,
        }
    }

    /// Basis kind.
    pub fn kind(&self) -> BasisKind {
        self.kind
    }

    /// Number of rigid-body functions (0 or 2); they come first.
    pub fn rigid_count(&self) -> usize {
        self.kind.rigid_count()
    }

    /// Number of elastic modes.
    pub fn elastic_count(&self) -> usize {
        self.eigenvalue_lengths.len()
    }

    /// Total number of functions (generalised coordinates).
    pub fn len(&self) -> usize {
        self.rigid_count() + self.elastic_count()
    }

    /// Always false: a basis has at least one elastic mode.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Beam length (m).
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// λⱼl of the elastic modes, lowest first.
    pub fn eigenvalue_lengths(&self) -> &[f64] {
        &self.eigenvalue_lengths
    }

    /// Function `index` (rigid first) at x (m).
    pub fn evaluate(&self, index: usize, x_m: f64) -> ShapeValue {
        let rigid = self.rigid_count();
        if index < rigid {
            return if index == 0 {
                ShapeValue {
                    value: 1.0,
                    slope: 0.0,
                    curvature: 0.0,
                }
            } else {
                ShapeValue {
                    value: x_m - 0.5 * self.length_m,
                    slope: 1.0,
                    curvature: 0.0,
                }
            };
        }
        let j = index - rigid;
        let big_l = self.eigenvalue_lengths[j];
        let lambda = big_l / self.length_m;
        let z = lambda * x_m;
        let sigma = self.sigmas[j];
        // ½(1 − σ)e^z and ½(1 + σ)e^(−z), both bounded by O(1) on [0, l].
        let grow = 0.5 * self.growing_coefficients[j] * (z - big_l).exp();
        let decay = 0.5 * (1.0 + sigma) * (-z).exp();
        let (s, c) = z.sin_cos();
        let hyper_even = grow + decay; // cosh z − σ sinh z
        let hyper_odd = grow - decay; // sinh z − σ cosh z
        let trig_even = c - sigma * s; // cos z − σ sin z
        let trig_odd = -s - sigma * c; // d/dz (cos z − σ sin z)
        ShapeValue {
            value: 0.5 * (hyper_even + trig_even),
            slope: 0.5 * lambda * (hyper_odd + trig_odd),
            curvature: 0.5 * lambda * lambda * (hyper_even - trig_even),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// λⱼl: Blevins, "Formulas for natural frequency and mode shape" (1979), Table 8-1, free-free
    /// beam; also docs/model.md §3. Newton converges to machine precision, so 1e-9 is a loose bound.
    #[test]
    fn roots_match_published_values() {
        let published = [4.7300407449, 7.8532046241, 10.9956078380, 14.1371654913];
        for (j, &expected) in published.iter().enumerate() {
            let root = free_free_root(j + 1);
            assert!((root - expected).abs() < 1e-9, "mode {}: {root}", j + 1);
            assert!((root.cosh() * root.cos() - 1.0).abs() < 1e-9 * root.cosh());
        }
    }

    #[test]
    fn stable_form_matches_textbook_form_for_low_modes() {
        // For mode 1 the direct formula loses nothing; compare at a few points to 1e-12.
        let basis = Basis::new(BasisKind::Paper, 3, 2.0);
        for j in 0..3 {
            let big_l = basis.eigenvalue_lengths[j];
            let lambda = big_l / 2.0;
            let sigma = (big_l.sinh() + big_l.sin()) / (big_l.cosh() - big_l.cos());
            for k in 0..=10 {
                let x = 0.2 * k as f64;
                let z = lambda * x;
                let direct = 0.5 * (z.cosh() + z.cos()) - 0.5 * sigma * (z.sinh() + z.sin());
                let v = basis.evaluate(j, x);
                assert!((v.value - direct).abs() < 1e-11, "mode {j} x {x}");
            }
        }
    }

    #[test]
    fn free_end_conditions_hold() {
        // φ″ = φ‴ = 0 at both ends (paper Eq. 7); φ″ checked here, scaled by λ².
        let basis = Basis::new(BasisKind::Paper, 40, 8.0);
        for j in 0..40 {
            let lambda = basis.eigenvalue_lengths[j] / 8.0;
            for x in [0.0, 8.0] {
                let v = basis.evaluate(j, x);
                assert!(
                    v.curvature.abs() < 1e-10 * lambda * lambda,
                    "mode {j} x {x}"
                );
                assert!((v.value.abs() - 1.0).abs() < 1e-10, "|φ(end)| = 1");
            }
        }
    }
}
