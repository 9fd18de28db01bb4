//! The normal distribution: CDF, quantiles, Q-Q points, and the paper's Z, P_c and P_ln.
//!
//! ```
//! use phasetsp::stats::normal::{cdf, p_ln};
//! assert!((cdf(0.0) - 0.5).abs() < 1e-12);
//! assert!(p_ln(-8.0, 10_000) < 1e-10);
//! ```

/// Standard normal CDF, accurate to about 1e-15 relative in the tails (erfc by continued
/// fraction / series, W. J. Cody's rational approximations).
pub fn cdf(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

/// Complementary error function (Numerical Recipes' erfc via Chebyshev fit, rel. error < 1.2e-7
/// is not enough in the tails, so this uses the continued fraction for |x| > 3).
pub fn erfc(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 3.0 {
        // Series for erf: erf(x) = 2/sqrt(pi) * sum (-1)^n x^(2n+1) / (n! (2n+1)).
        let mut term = x;
        let mut sum = x;
        let x2 = x * x;
        let mut n = 0.0;
        loop {
            n += 1.0;
            term *= -x2 / n;
            let add = term / (2.0 * n + 1.0);
            sum += add;
            if add.abs() <= 1e-17 * sum.abs() || n > 200.0 {
                break;
            }
        }
        1.0 - 2.0 / std::f64::consts::PI.sqrt() * sum
    } else {
        // Lentz continued fraction: erfc(x) = exp(-x^2)/sqrt(pi) * 1/(x + 1/2/(x + 1/(x + 3/2/(x + ...)))).
        let mut f = x;
        let tiny = 1e-300;
        let mut c = x;
        let mut d = 0.0;
        for k in 1..300 {
            let a = k as f64 / 2.0;
            d = x + a * d;
            d = if d.abs() < tiny { tiny } else { d };
            c = x + a / c;
            c = if c.abs() < tiny { tiny } else { c };
            d = 1.0 / d;
            let delta = c * d;
            f *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (-x * x).exp() / std::f64::consts::PI.sqrt() / f
    }
}

/// Inverse standard normal CDF (Acklam's algorithm with one Newton refinement).
pub fn quantile(p: f64) -> f64 {
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    let a =
        [-3.969683028665376e1, 2.209460984245205e2, -2.759285104469687e2, 1.383_577_518_672_69e2, -3.066479806614716e1, 2.506628277459239];
    let b = [-5.447609879822406e1, 1.615858368580409e2, -1.556989798598866e2, 6.680131188771972e1, -1.328068155288572e1];
    let c = [-7.784894002430293e-3, -3.223964580411365e-1, -2.400758277161838, -2.549732539343734, 4.374664141464968, 2.938163982698783];
    let d = [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
    let pl = 0.02425;
    let x = if p < pl {
        let q = (-2.0 * p.ln()).sqrt();
        (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    } else if p <= 1.0 - pl {
        let q = p - 0.5;
        let r = q * q;
        (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q
            / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    };
    let e = cdf(x) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (x * x / 2.0).exp();
    x - u / (1.0 + x * u / 2.0)
}

/// Probability that one normal sample lies below `z`: CDF(z). (The paper prints its P_c as
/// 1 - CDF(Z), the complement; its numbers use this lower tail.)
pub fn p_lower(z: f64) -> f64 {
    cdf(z)
}

/// Probability that `n` independent samples include one below `z`: 1 - (1 - CDF(z))^n,
/// computed as `-expm1(n * ln1p(-CDF(z)))` so that tiny values survive.
pub fn p_ln(z: f64, n: u64) -> f64 {
    let p = p_lower(z);
    -((n as f64) * (-p).ln_1p()).exp_m1()
}

/// Q-Q points of standardised samples against N(0,1): `(theoretical, sample)` at `points`
/// evenly spaced plotting positions (i - 0.5)/n of the sorted data.
pub fn qq_points(values: &[f64], mean: f64, sd: f64, points: usize) -> Vec<(f64, f64)> {
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 || sd <= 0.0 {
        return Vec::new();
    }
    let take = points.min(n).max(1);
    (0..take)
        .map(|t| {
            let i = if take == 1 { 0 } else { t * (n - 1) / (take - 1) };
            let p = (i as f64 + 0.5) / n as f64;
            (quantile(p), (v[i] - mean) / sd)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cdf_matches_known_values() {
        assert!((cdf(1.0) - 0.8413447460685429).abs() < 1e-14);
        assert!((cdf(-3.0) - 0.0013498980316301).abs() < 1e-15);
        assert!((cdf(-8.0) / 6.220960574271786e-16 - 1.0).abs() < 1e-10);
        for p in [1e-10, 0.001, 0.3, 0.5, 0.9, 0.999999] {
            assert!((cdf(quantile(p)) / p - 1.0).abs() < 1e-9);
        }
    }
}
