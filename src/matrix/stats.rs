//! Summary statistics of a cost matrix: range, asymmetry, triangle inequality, distinct values.

use super::CostMatrix;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;

/// Triangle checks are exhaustive up to this many nodes, sampled above.
pub const EXACT_TRIANGLE_LIMIT: usize = 800;
/// Triples drawn when sampling the triangle inequality.
pub const TRIANGLE_SAMPLES: u64 = 2_000_000;

/// Matrix statistics (JSON keys as named).
#[derive(Clone, Debug, serde::Serialize)]
pub struct MatrixStats {
    /// Nodes.
    pub n: usize,
    /// Mean off-diagonal entry.
    pub mean: f64,
    /// Smallest off-diagonal entry.
    pub min: f64,
    /// Largest off-diagonal entry.
    pub max: f64,
    /// Unordered pairs {i, j} with c_ij != c_ji.
    pub asymmetric_pairs: u64,
    /// Mean |c_ij - c_ji| over unordered pairs.
    pub mean_asymmetry: f64,
    /// Triples (i, j, k), all distinct, with c_ik > c_ij + c_jk (relative slack 1e-12).
    pub triangle_violations: u64,
    /// Triples examined (n(n-1)(n-2) when exhaustive).
    pub triangle_checked: u64,
    /// Whether the triangle check was exhaustive or a seeded sample.
    pub triangle_exhaustive: bool,
    /// Distinct off-diagonal values (exact f64 equality).
    pub distinct_values: u64,
    /// Content id of the instance.
    pub instance_id: String,
}

/// Computes [`MatrixStats`]; the triangle sample (large n) is drawn with `seed`.
pub fn stats(m: &CostMatrix, seed: u64) -> MatrixStats {
    let n = m.n();
    let d = m.data();
    let (sum, min, max) = (0..n)
        .into_par_iter()
        .map(|i| {
            let mut s = (0.0, f64::INFINITY, f64::NEG_INFINITY);
            for (j, &v) in m.row(i).iter().enumerate() {
                if i != j {
                    s.0 += v;
                    s.1 = s.1.min(v);
                    s.2 = s.2.max(v);
                }
            }
            s
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold((0.0, f64::INFINITY, f64::NEG_INFINITY), |a, b| (a.0 + b.0, a.1.min(b.1), a.2.max(b.2)));
    let arcs = (n * n.saturating_sub(1)) as f64;
    let (asym, asum) = (0..n)
        .into_par_iter()
        .map(|i| {
            let mut c = (0u64, 0.0);
            for j in i + 1..n {
                let diff = (d[i * n + j] - d[j * n + i]).abs();
                if diff != 0.0 {
                    c.0 += 1;
                }
                c.1 += diff;
            }
            c
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold((0u64, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    let pairs = (n * n.saturating_sub(1) / 2).max(1) as f64;
    let violated = |i: usize, j: usize, k: usize| {
        let direct = d[i * n + k];
        let via = d[i * n + j] + d[j * n + k];
        direct > via + 1e-12 * direct.abs().max(via.abs())
    };
    let (viol, checked, exhaustive) = if n < 3 {
        (0, 0, true)
    } else if n <= EXACT_TRIANGLE_LIMIT {
        let v: u64 = (0..n)
            .into_par_iter()
            .map(|i| {
                let mut c = 0;
                for j in 0..n {
                    for k in 0..n {
                        if i != j && j != k && i != k && violated(i, j, k) {
                            c += 1;
                        }
                    }
                }
                c
            })
            .sum();
        (v, (n * (n - 1) * (n - 2)) as u64, true)
    } else {
        let chunks = 64u64;
        let per = TRIANGLE_SAMPLES / chunks;
        let v: u64 = (0..chunks)
            .into_par_iter()
            .map(|t| {
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ t.wrapping_mul(0x9E37_79B9_7F4A_7C15));
                let mut c = 0;
                for _ in 0..per {
                    let i = rng.gen_range(0..n);
                    let mut j = rng.gen_range(0..n - 1);
                    if j >= i {
                        j += 1;
                    }
                    let k = loop {
                        let k = rng.gen_range(0..n);
                        if k != i && k != j {
                            break k;
                        }
                    };
                    if violated(i, j, k) {
                        c += 1;
                    }
                }
                c
            })
            .sum();
        (v, per * chunks, false)
    };
    let mut vals: Vec<u64> = (0..n)
        .into_par_iter()
        .flat_map_iter(|i| m.row(i).iter().enumerate().filter(move |(j, _)| *j != i).map(|(_, v)| v.to_bits()))
        .collect();
    vals.par_sort_unstable();
    vals.dedup();
    MatrixStats {
        n,
        mean: if arcs > 0.0 { sum / arcs } else { 0.0 },
        min: if n > 1 { min } else { 0.0 },
        max: if n > 1 { max } else { 0.0 },
        asymmetric_pairs: asym,
        mean_asymmetry: asum / pairs,
        triangle_violations: viol,
        triangle_checked: checked,
        triangle_exhaustive: exhaustive,
        distinct_values: vals.len() as u64,
        instance_id: m.meta.instance_id.clone(),
    }
}

/// The distinct off-diagonal entries of `m`, ascending, when there are at most `limit` of
/// them: a plateau instance, where greedy starts break huge ties blindly. Stops at the first
/// value past the limit, so it costs a few entries on most matrices and one pass (no
/// allocation beyond `limit` values) on plateau ones.
pub fn distinct_values(m: &CostMatrix, limit: usize) -> Option<Vec<f64>> {
    let mut seen: Vec<u64> = Vec::with_capacity(limit + 1);
    let mut last = None;
    for i in 0..m.n() {
        for (j, v) in m.row(i).iter().enumerate() {
            let b = v.to_bits();
            if j == i || last == Some(b) {
                continue;
            }
            last = Some(b);
            if !seen.contains(&b) {
                if seen.len() == limit {
                    return None;
                }
                seen.push(b);
            }
        }
    }
    let mut vals: Vec<f64> = seen.into_iter().map(f64::from_bits).collect();
    vals.sort_by(f64::total_cmp);
    Some(vals)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matrix::MatrixMeta;

    /// `distinct_values` agrees with the full count of `stats` at, below and above the limit,
    /// ignores the diagonal, and lists the values in order.
    #[test]
    fn distinct_values_agree_with_the_full_count() {
        for (n, modulus) in [(6, 3), (9, 7), (12, 50), (20, 400)] {
            let data: Vec<f64> = (0..n * n).map(|k| if k / n == k % n { -1.0 } else { ((k * 7919) % modulus) as f64 }).collect();
            let m = CostMatrix::from_vec(n, data, MatrixMeta::external("t")).unwrap();
            let d = stats(&m, 1).distinct_values as usize;
            for limit in [d.saturating_sub(1), d, d + 1] {
                assert_eq!(distinct_values(&m, limit).is_some(), d <= limit, "n {n}, {d} values, limit {limit}");
            }
            // The values themselves, ascending: those of the matrix off its diagonal.
            let mut want: Vec<f64> = (0..n * n).filter(|k| k / n != k % n).map(|k| m.row(k / n)[k % n]).collect();
            want.sort_by(f64::total_cmp);
            want.dedup();
            assert_eq!(distinct_values(&m, d), Some(want), "n {n}");
        }
    }
}
