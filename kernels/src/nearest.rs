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
