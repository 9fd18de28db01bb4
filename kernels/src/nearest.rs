//! The nearest-neighbour step: the cheapest unvisited successor of a row and its tie set.

/// Cheapest entry of `row` among `cand`: `(cost, position in cand)`. `cand` must be non-empty.
#[inline]
pub fn argmin(row: &[f64], cand: &[u32]) -> (f64, usize) {
    let mut best = f64::INFINITY;
    let mut at = 0;
    for (p, &j) in cand.iter().enumerate() {
        let v = row[j as usize];
        if v < best {
            best = v;
            at = p;
        }
    }
    (best, at)
}

/// Positions in `cand` of the tie set: every `j` with `row[j] == cmin` or
/// `|row[j] - cmin| < tol * cmin` (the published strict rule). Written into `out`.
#[inline]
pub fn ties(row: &[f64], cand: &[u32], cmin: f64, tol: f64, out: &mut Vec<u32>) {
    out.clear();
    let lim = tol * cmin;
    for (p, &j) in cand.iter().enumerate() {
        let v = row[j as usize];
        if v == cmin || (v - cmin).abs() < lim {
            out.push(p as u32);
        }
    }
}

/// The `k` smallest entries of `row` other than position `skip`, by value then position (as
/// `(value, position)`, ascending), written into `out`: one pass that keeps the `k` best in
/// order, so most entries cost one comparison with the `k`-th. For candidate lists, k << n.
///
/// ```
/// use phasetsp_kernels::nearest::smallest_k;
/// let mut out = Vec::new();
/// smallest_k(&[5.0, 1.0, 3.0, 1.0, 0.0], 3, 4, &mut out);
/// assert_eq!(out, vec![(1.0, 1), (1.0, 3), (3.0, 2)]);
/// ```
#[inline]
pub fn smallest_k(row: &[f64], k: usize, skip: usize, out: &mut Vec<(f64, u32)>) {
    use std::cmp::Ordering::{Greater, Less};
    out.clear();
    if k == 0 {
        return;
    }
    for (x, &key) in row.iter().enumerate() {
        if x == skip || (out.len() == k && key.total_cmp(&out[k - 1].0) != Less) {
            continue;
        }
        // After every entry of equal key: ties keep the lower position first.
        let at = out.partition_point(|&(t, _)| t.total_cmp(&key) != Greater);
        out.insert(at, (key, x as u32));
        out.truncate(k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `smallest_k` agrees with sorting every entry by (value, position): rows with many ties,
    /// every k from 0 past the row's length, with and without a skipped position.
    #[test]
    fn smallest_k_matches_a_full_sort() {
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) % 7
        };
        let mut out = Vec::new();
        for n in 0..30 {
            let row: Vec<f64> = (0..n).map(|_| next() as f64).collect();
            for skip in [usize::MAX, 0, n / 2] {
                let mut all: Vec<(f64, u32)> = row.iter().enumerate().filter(|&(x, _)| x != skip).map(|(x, &v)| (v, x as u32)).collect();
                all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                for k in 0..n + 2 {
                    smallest_k(&row, k, skip, &mut out);
                    assert_eq!(out, all[..k.min(all.len())], "n {n} k {k} skip {skip}");
                }
            }
        }
    }
}
