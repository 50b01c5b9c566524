//! The drawn beam: the deflected centre line and mode shapes on a fixed grid along x.
//!
//! y(x, t) = Σⱼ qⱼ(t) φⱼ(x) with the q of the normalised state, then scaled so that
//! max |y| over the grid is 1 (the physical amplitude is e^g times larger; g is shown beside it).
//! A mode shape is Re(e^(−iθ) Σⱼ ψⱼ φⱼ(x)) with θ the phase of its largest coefficient ψⱼ,
//! scaled the same way. Lines are drawn in a frame with x along the beam and z up; a unit
//! deflection is drawn as [`DRAWN_AMPLITUDE_PER_LENGTH`]·l, and mode k sits below the
//! deflection at z = −k·[`SHAPE_SPACING_PER_LENGTH`]·l.

use structure::basis::Basis;
use structure::modal::C64;

/// Height of a unit (normalised) deflection in the drawing, as a fraction of the length.
pub const DRAWN_AMPLITUDE_PER_LENGTH: f64 = 0.05;
/// Vertical spacing of the drawn mode shapes, as a fraction of the length.
pub const SHAPE_SPACING_PER_LENGTH: f64 = 0.15;

/// Basis values on a grid, computed once at `start`: drawing is then a matrix–vector product.
#[derive(Clone, Debug)]
pub(crate) struct BeamGrid {
    /// Grid positions (m), 0 (aft) to l (nose).
    pub(crate) x_m: Vec<f64>,
    /// φⱼ(xᵢ), row-major: `phi[i * n_basis + j]`.
    phi: Vec<f64>,
    n_basis: usize,
    pub(crate) length_m: f64,
}

impl BeamGrid {
    pub(crate) fn new(basis: &Basis, points: usize) -> Self {
        let length_m = basis.length_m();
        let n_basis = basis.len();
        let last = (points - 1) as f64;
        let x_m: Vec<f64> = (0..points).map(|i| length_m * i as f64 / last).collect();
        let mut phi = Vec::with_capacity(points * n_basis);
        for &x in &x_m {
            phi.extend((0..n_basis).map(|j| basis.evaluate(j, x).value));
        }
        Self {
            x_m,
            phi,
            n_basis,
            length_m,
        }
    }

    /// Normalised y on the grid into `out` (max |y| = 1, or all zeros).
    pub(crate) fn deflection(&self, q: &[f64], out: &mut Vec<f64>) {
        out.clear();
        let n = self.n_basis.min(q.len());
        out.extend(self.phi.chunks_exact(self.n_basis).map(|row| {
            row[..n]
                .iter()
                .zip(&q[..n])
                .map(|(p, q)| p * q)
                .sum::<f64>()
        }));
        normalise(out);
    }

    /// Normalised real mode shape on the grid into `out`.
    pub(crate) fn mode_shape(&self, shape: &[C64], out: &mut Vec<f64>) {
        out.clear();
        let n = self.n_basis.min(shape.len());
        let dominant = shape[..n]
            .iter()
            .copied()
            .max_by(|a, b| a.norm_sqr().total_cmp(&b.norm_sqr()))
            .unwrap_or_default();
        let rotation = if dominant.norm() > 0.0 {
            dominant.conj() / dominant.norm()
        } else {
            C64::new(1.0, 0.0)
        };
        out.extend(self.phi.chunks_exact(self.n_basis).map(|row| {
            row[..n]
                .iter()
                .zip(&shape[..n])
                .map(|(p, psi)| p * (psi * rotation).re)
                .sum::<f64>()
        }));
        normalise(out);
    }

    /// Drawn points (x, 0, z) of a normalised line at vertical offset `slot` (0 = deflection,
    /// k = mode k).
    pub(crate) fn drawn_points(&self, y: &[f64], slot: usize) -> impl Iterator<Item = [f32; 3]> {
        self.x_m
            .iter()
            .zip(self.drawn_z(y, slot))
            .map(|(&x, z)| [x as f32, 0.0, z])
    }

    /// The z of [`Self::drawn_points`] alone (x and y are fixed by the grid).
    pub(crate) fn drawn_z(&self, y: &[f64], slot: usize) -> impl Iterator<Item = f32> {
        let scale = DRAWN_AMPLITUDE_PER_LENGTH * self.length_m;
        let offset = -(slot as f64) * SHAPE_SPACING_PER_LENGTH * self.length_m;
        y.iter()
            .take(self.x_m.len())
            .map(move |&y| (offset + scale * y) as f32)
    }
}

fn normalise(values: &mut [f64]) {
    let peak = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if peak > 0.0 && peak.is_finite() {
        values.iter_mut().for_each(|v| *v /= peak);
    } else {
        values.iter_mut().for_each(|v| *v = 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use structure::basis::BasisKind;

    #[test]
    fn first_mode_deflection_is_the_first_basis_function_normalised() {
        let basis = Basis::new(BasisKind::Paper, 4, 8.0);
        let grid = BeamGrid::new(&basis, 21);
        let mut y = Vec::new();
        grid.deflection(&[2.0, 0.0, 0.0, 0.0], &mut y);
        // φ₁(0) = 1 is the free-end maximum of the first free-free mode.
        assert!((y[0] - 1.0).abs() < 1e-12, "{y:?}");
        assert!(y.iter().all(|v| v.abs() <= 1.0 + 1e-12));
        let mut s = Vec::new();
        let i = C64::new(0.0, 3.0);
        grid.mode_shape(&[i, C64::default(), C64::default(), C64::default()], &mut s);
        for (a, b) in y.iter().zip(&s) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn zero_state_draws_a_straight_line() {
        let basis = Basis::new(BasisKind::Paper, 2, 8.0);
        let grid = BeamGrid::new(&basis, 5);
        let mut y = vec![1.0];
        grid.deflection(&[0.0, 0.0], &mut y);
        assert_eq!(y, vec![0.0; 5]);
    }
}
