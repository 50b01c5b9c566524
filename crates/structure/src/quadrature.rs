//! Composite Gauss–Legendre quadrature on [0, l] with prescribed breakpoints.
//!
//! Every integrand here is smooth between breakpoints (segment ends, fuel edges, temperature
//! table knots), so each piece gets its own Gauss rule and the rule never straddles a kink.
//! Nodes of the p-point rule are the roots of the Legendre polynomial Pₚ, found by Newton's
//! method from Tricomi's initial guess; weights wᵢ = 2/((1 − xᵢ²)Pₚ′(xᵢ)²)
//! (Abramowitz & Stegun 25.4.29).

/// Points and weights of a composite rule.
#[derive(Clone, Debug, Default)]
pub struct Quadrature {
    /// Abscissae (m), increasing.
    pub points: Vec<f64>,
    /// Weights (m).
    pub weights: Vec<f64>,
}

/// Nodes and weights of the `order`-point Gauss–Legendre rule on [−1, 1].
pub fn gauss_legendre(order: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(order >= 1);
    let n = order;
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        // Tricomi: xᵢ ≈ cos(π(i + 3/4)/(n + 1/2)).
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut derivative = 1.0;
        for _ in 0..100 {
            let (p, dp) = legendre_with_derivative(n, x);
            derivative = dp;
            let step = p / dp;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        let (_, dp) = legendre_with_derivative(n, x);
        if dp.is_finite() {
            derivative = dp;
        }
        let w = 2.0 / ((1.0 - x * x) * derivative * derivative);
        nodes[i] = -x;
        nodes[n - 1 - i] = x;
        weights[i] = w;
        weights[n - 1 - i] = w;
    }
    (nodes, weights)
}

/// Pₙ(x) and Pₙ′(x) by the three-term recurrence.
fn legendre_with_derivative(n: usize, x: f64) -> (f64, f64) {
    let (mut p_prev, mut p) = (1.0, x);
    for k in 2..=n {
        let k = k as f64;
        let p_next = ((2.0 * k - 1.0) * x * p - (k - 1.0) * p_prev) / k;
        p_prev = p;
        p = p_next;
    }
    if n == 0 {
        return (1.0, 0.0);
    }
    let dp = n as f64 * (x * p - p_prev) / (x * x - 1.0);
    (p, dp)
}

impl Quadrature {
    /// A composite rule: each interval between consecutive `breakpoints` is cut into pieces no
    /// longer than `max_piece_m`, and each piece gets the `order`-point Gauss rule.
    pub fn composite(breakpoints: &[f64], max_piece_m: f64, order: usize) -> Self {
        let (nodes, weights) = gauss_legendre(order);
        let mut rule = Quadrature::default();
        for pair in breakpoints.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if b <= a {
                continue;
            }
            let pieces = ((b - a) / max_piece_m).ceil().max(1.0) as usize;
            let h = (b - a) / pieces as f64;
            for piece in 0..pieces {
                let lo = a + piece as f64 * h;
                let hi = if piece + 1 == pieces { b } else { lo + h };
                let half = 0.5 * (hi - lo);
                let mid = 0.5 * (hi + lo);
                for (node, weight) in nodes.iter().zip(&weights) {
                    rule.points.push(mid + half * node);
                    rule.weights.push(half * weight);
                }
            }
        }
        rule
    }

    /// ∫ f over the rule.
    pub fn integrate(&self, f: impl Fn(f64) -> f64) -> f64 {
        self.points
            .iter()
            .zip(&self.weights)
            .map(|(&x, &w)| w * f(x))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_is_exact_for_polynomials_up_to_degree_2p_minus_1() {
        for order in [1, 2, 5, 12, 24] {
            let rule = Quadrature::composite(&[0.0, 2.0], 10.0, order);
            for degree in 0..(2 * order) {
                let exact = 2f64.powi(degree as i32 + 1) / (degree as f64 + 1.0);
                let got = rule.integrate(|x| x.powi(degree as i32));
                // Round-off of a sum of O(2^degree) terms: relative 1e-13 is ample.
                assert!(
                    (got - exact).abs() <= 1e-13 * exact,
                    "order {order} degree {degree}: {got} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn five_point_nodes_match_tables() {
        // Abramowitz & Stegun Table 25.4, n = 5.
        let (nodes, weights) = gauss_legendre(5);
        assert!((nodes[4] - 0.906179845938664).abs() < 1e-14);
        assert!((nodes[3] - 0.538469310105683).abs() < 1e-14);
        assert!(nodes[2].abs() < 1e-15);
        assert!((weights[4] - 0.236926885056189).abs() < 1e-14);
        assert!((weights[2] - 0.568888888888889).abs() < 1e-14);
    }
}
