//! The cases of a study: the grid's combinations or the sampled points, each a pure function
//! of (study, case index), so any shard, any number of jobs and any resume expand them alike.

use super::spec::{Distribution, Method, StudyFile};

impl Distribution {
    /// The value at probability `u` ∈ (0, 1) (the inverse CDF).
    pub fn quantile(self, u: f64) -> f64 {
        match self {
            Distribution::Uniform([lo, hi]) => lo + u * (hi - lo),
            Distribution::LogUniform([lo, hi]) => (lo.ln() + u * (hi.ln() - lo.ln())).exp(),
            Distribution::Normal { mean, std } => mean + std * normal_quantile(u),
        }
    }
}

/// The parameter values of case `index` (in the study's parameter order).
pub fn case_values(study: &StudyFile, index: u64) -> Vec<f64> {
    let seed = study.seed();
    let samples = study.case_count();
    match study.sampling.method {
        Method::Grid => grid_point(study, index),
        method => study
            .parameters
            .iter()
            .enumerate()
            .map(|(j, p)| {
                let u = match method {
                    Method::Random => uniform(seed, index, j as u64),
                    Method::LatinHypercube => latin_hypercube(seed, index, j as u64, samples),
                    _ => sobol(seed, index, j as u64),
                };
                p.distribution
                    .expect("sampled parameters have a distribution (checked on parsing)")
                    .quantile(u)
            })
            .collect(),
    }
}

/// The grid combination of `index`: mixed radix, the last parameter fastest.
fn grid_point(study: &StudyFile, mut index: u64) -> Vec<f64> {
    let mut point = vec![0.0; study.parameters.len()];
    for (slot, p) in point.iter_mut().zip(&study.parameters).rev() {
        let n = p.grid_len();
        *slot = p.grid_value(index % n);
        index /= n;
    }
    point
}

/// SplitMix64's output function (Steele, Lea & Flood 2014): a well-mixed 64-bit hash.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A 64-bit hash of (seed, a, b, stream).
fn hash(seed: u64, a: u64, b: u64, stream: u64) -> u64 {
    mix(mix(mix(mix(seed) ^ a) ^ b) ^ stream)
}

/// u ∈ (0, 1) from 53 hashed bits: (k + ½)/2⁵³.
fn unit(bits: u64) -> f64 {
    ((bits >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

/// Draw of case `i`, dimension `j`: independent uniform on (0, 1).
fn uniform(seed: u64, i: u64, j: u64) -> f64 {
    unit(hash(seed, i, j, 0))
}

/// Latin hypercube: stratum π_j(i) of `n` for dimension j (a random permutation, computed
/// per case without materialising it: a keyed bijection of [0, n) by cycle-walking a
/// 4-round Feistel network), and a uniform draw inside the stratum.
fn latin_hypercube(seed: u64, i: u64, j: u64, n: u64) -> f64 {
    let stratum = permute(seed, j, i, n);
    (stratum as f64 + uniform(seed ^ 0x5bd1_e995, i, j)) / n as f64
}

/// A keyed permutation of [0, n) evaluated at `x` (Black & Rogaway 2002 cycle walking).
fn permute(seed: u64, key: u64, x: u64, n: u64) -> u64 {
    if n <= 1 {
        return 0;
    }
    let bits = 64 - (n - 1).leading_zeros();
    let half = bits.div_ceil(2);
    let mask = (1u64 << half) - 1;
    let mut y = x;
    loop {
        let (mut left, mut right) = (y >> half, y & mask);
        for round in 0..4 {
            let f = hash(seed, key, right, round + 1) & mask;
            (left, right) = (right, (left ^ f) & mask);
        }
        y = (left << half) | right;
        if y < n {
            return y;
        }
    }
}

/// Owen-scrambled Sobol point (Burley 2020), dimension j ≤ 255, as u ∈ (0, 1).
fn sobol(seed: u64, i: u64, j: u64) -> f64 {
    let u = f64::from(sobol_burley::sample(
        i as u32,
        j as u32,
        (mix(seed) & 0xffff_ffff) as u32,
    ));
    u.clamp(1e-9, 1.0 - 1e-9)
}

/// Φ⁻¹(u), the standard normal quantile: Acklam's rational approximation (relative error
/// 1.2e-9) refined by one Halley step on Φ(x) − u with libm's erfc, to full precision.
pub fn normal_quantile(u: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if u < 0.02425 {
        tail((-2.0 * u.ln()).sqrt())
    } else if u > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - u).ln()).sqrt())
    } else {
        let q = u - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    // Halley: e = Φ(x) − u, x ← x − e/(φ(x) + x e/2)·… (Acklam's refinement).
    let e = 0.5 * libm::erfc(-x / std::f64::consts::SQRT_2) - u;
    let step = e * (2.0 * std::f64::consts::PI).sqrt() * (x * x / 2.0).exp();
    x - step / (1.0 + x * step / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_quantile_inverts_the_cdf() {
        for u in [
            1e-12, 1e-6, 0.01, 0.02425, 0.1, 0.3, 0.5, 0.7, 0.975, 0.999_999,
        ] {
            let x = normal_quantile(u);
            let back = 0.5 * libm::erfc(-x / std::f64::consts::SQRT_2);
            assert!(
                (back - u).abs() <= 1e-14 * u.max(1e-3),
                "u = {u}: x = {x}, Φ(x) = {back}"
            );
        }
        assert_eq!(normal_quantile(0.5), 0.0);
        // Φ⁻¹(0.975) = 1.959963984540054 (Abramowitz & Stegun Table 26.5 to 10 digits).
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-14);
    }

    /// Defect guarded: a distribution's shape wrong while its range checks pass (the normal's
    /// std or mean misplaced, the log-uniform's geometric midpoint taken arithmetically). Their
    /// quantiles at closed-form points: the normal's at Φ(±1) and Φ(2) (Abramowitz & Stegun
    /// Table 26.1: 0.841344746068543, 0.977249868051821), the log-uniform's median √(lo·hi) and
    /// quartiles lo^¾hi^¼, lo^¼hi^¾.
    #[test]
    fn normal_and_log_uniform_quantiles_have_their_shapes() {
        let normal = Distribution::Normal {
            mean: 200.0,
            std: 15.0,
        };
        for (u, z) in [
            (0.5, 0.0),
            (0.841344746068543, 1.0),
            (1.0 - 0.841344746068543, -1.0),
            (0.977249868051821, 2.0),
        ] {
            let x = normal.quantile(u);
            assert!((x - (200.0 + 15.0 * z)).abs() < 1e-9, "u = {u}: {x}");
        }
        let log = Distribution::LogUniform([1e-3, 10.0]);
        let (lo, hi) = (1e-3_f64, 10.0_f64);
        for (u, x) in [
            (0.5, (lo * hi).sqrt()),
            (0.25, lo.powf(0.75) * hi.powf(0.25)),
            (0.75, lo.powf(0.25) * hi.powf(0.75)),
        ] {
            assert!((log.quantile(u) / x - 1.0).abs() < 1e-12, "u = {u}");
        }
    }

    /// Defect guarded: one stratum order for all parameters (the parameters then move
    /// together: a sample on the diagonal), or the seed ignored. For each sampled method, two
    /// parameters of one seed must not draw the same sequence, nor one parameter under two
    /// seeds; and (Latin hypercube) the pairs of strata must not all lie on one diagonal.
    #[test]
    fn each_parameter_and_each_seed_draws_its_own_sequence() {
        let n = 64;
        type Draw = fn(u64, u64, u64) -> f64;
        let lhs: Draw = |seed, i, j| latin_hypercube(seed, i, j, 64);
        for (name, draw) in [
            ("random", uniform as Draw),
            ("latin_hypercube", lhs),
            ("sobol", sobol),
        ] {
            let column =
                |seed: u64, j: u64| -> Vec<f64> { (0..n).map(|i| draw(seed, i, j)).collect() };
            assert_ne!(
                column(1, 0),
                column(1, 1),
                "{name}: parameters 0 and 1 draw alike"
            );
            assert_ne!(column(1, 0), column(2, 0), "{name}: the seed is ignored");
        }
        let stratum = |i, j| (latin_hypercube(1, i, j, n) * n as f64).floor() as i64;
        let offsets: std::collections::BTreeSet<i64> =
            (0..n).map(|i| stratum(i, 1) - stratum(i, 0)).collect();
        assert!(
            offsets.len() > 8,
            "the strata of 0 and 1 move together: {offsets:?}"
        );
    }

    #[test]
    fn permutation_is_a_bijection() {
        for n in [1u64, 2, 3, 7, 64, 100, 1000] {
            let mut seen: Vec<u64> = (0..n).map(|x| permute(9, 2, x, n)).collect();
            seen.sort_unstable();
            assert_eq!(seen, (0..n).collect::<Vec<_>>(), "n = {n}");
        }
    }

    #[test]
    fn latin_hypercube_fills_every_stratum_once() {
        let n = 50;
        for j in 0..3 {
            let mut strata: Vec<u64> = (0..n)
                .map(|i| (latin_hypercube(4, i, j, n) * n as f64).floor() as u64)
                .collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..n).collect::<Vec<_>>());
        }
    }

    #[test]
    fn draws_are_uniform_enough() {
        // Mean of 10⁵ independent U(0,1): 0.5 ± 1/√(12·10⁵) = ±9.1e-4; 5σ = 4.6e-3.
        let n = 100_000;
        let mean = (0..n).map(|i| uniform(3, i, 1)).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 4.6e-3, "{mean}");
        // A scrambled Sobol mean converges far faster (O(1/n)): within 1e-3 at n = 4096.
        let sobol_mean = (0..4096).map(|i| sobol(3, i, 2)).sum::<f64>() / 4096.0;
        assert!((sobol_mean - 0.5).abs() < 1e-3, "{sobol_mean}");
    }

    /// Defect guarded: a grid's interior values off (a range's step from the wrong count, or
    /// a value list read out of order) or its combinations in another order. Every case of a
    /// 6 × 3 grid: the range 150..400 in steps of 50 exactly (the last value `stop` itself),
    /// the list in its order, the last parameter fastest.
    #[test]
    fn a_grid_takes_every_interior_value_in_order() {
        let study: StudyFile = toml::from_str(
            "scenario = \"base.toml\"\n\
             [[parameter]]\nkey = \"flight.accel_m_s2\"\nrange = { start = 150.0, stop = 400.0, count = 6 }\n\
             [[parameter]]\nkey = \"flight.burn[0].rate_kg_m_s\"\nvalues = [8.4, 4.2, 12.6]\n",
        )
        .expect("study");
        let cases: Vec<Vec<f64>> = (0..18).map(|i| case_values(&study, i)).collect();
        let mut expected = Vec::new();
        for a in [150.0, 200.0, 250.0, 300.0, 350.0, 400.0] {
            for b in [8.4, 4.2, 12.6] {
                expected.push(vec![a, b]);
            }
        }
        assert_eq!(cases, expected);
    }
}
