//! The nearest-neighbour step: the cheapest unvisited successor of a row and its tie set.

/// Cheapest entry among `cand` of a row whose costs `cost(j)` gives: `(cost, position in
/// cand)`. `cand` must be non-empty. The row is read through a closure so that one loop serves
/// an `f64` row and a byte-index row with its table of values (at 15,625 points and more the
/// byte row keeps a step's scattered reads to an eighth of the memory; the same values, so
/// the same results).
///
/// ```
/// use phasetsp_kernels::nearest::{argmin, ties};
/// let row = [5.0, 1.0, 3.0, 1.01, 0.0];
/// let cand = [0, 1, 2, 3];
/// assert_eq!(argmin(&cand, |j| row[j as usize]), (1.0, 1));
/// let mut tie = Vec::new();
/// ties(&cand, |j| row[j as usize], 1.0, 0.02, &mut tie);
/// assert_eq!(tie, vec![1, 3]);
/// ```
#[inline]
pub fn argmin(cand: &[u32], cost: impl Fn(u32) -> f64) -> (f64, usize) {
    let mut best = f64::INFINITY;
    let mut at = 0;
    for (p, &j) in cand.iter().enumerate() {
        let v = cost(j);
        if v < best {
            best = v;
            at = p;
        }
    }
    (best, at)
}

/// Positions in `cand` of the tie set: every `j` with `cost(j) == cmin` or
/// `|cost(j) - cmin| < tol * cmin` (the published strict rule). Written into `out`.
#[inline]
pub fn ties(cand: &[u32], cost: impl Fn(u32) -> f64, cmin: f64, tol: f64, out: &mut Vec<u32>) {
    out.clear();
    let lim = tol * cmin;
    for (p, &j) in cand.iter().enumerate() {
        let v = cost(j);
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
    use std::cmp::Ordering::Greater;
    out.clear();
    if k == 0 {
        return;
    }
    // The k-th kept key in `total_cmp` order, as an integer (i64::MAX while fewer are kept).
    let mut limit = i64::MAX;
    for (x, &key) in row.iter().enumerate() {
        if order_key(key) >= limit || x == skip {
            continue;
        }
        // After every entry of equal key: ties keep the lower position first.
        let at = out.partition_point(|&(t, _)| t.total_cmp(&key) != Greater);
        out.insert(at, (key, x as u32));
        out.truncate(k);
        if out.len() == k {
            limit = order_key(out[k - 1].0);
        }
    }
}

/// `x` as an integer that orders as [`f64::total_cmp`] does (the same bit trick), so a hot
/// filter compares one integer against a cached one.
#[inline(always)]
fn order_key(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    b ^ (((b >> 63) as u64) >> 1) as i64
}

/// The `k` smallest entries of every column of an `n`-column matrix whose rows are offered
/// one at a time ([`ColumnsK::push_row`]): one pass over the rows serves both the out-lists
/// (rows, by [`smallest_k`]) and the in-lists (columns), where reading columns would stride
/// through memory. Order by value, then row; rows offered in ascending order within one
/// instance, and instances over disjoint row ranges combined by [`ColumnsK::merge`], give the
/// same lists as one instance fed every row.
///
/// ```
/// use phasetsp_kernels::nearest::ColumnsK;
/// let mut cols = ColumnsK::new(2, 1);
/// cols.push_row(0, &[9.0, 4.0], 0);
/// let mut more = ColumnsK::new(2, 1);
/// more.push_row(1, &[3.0, 9.0], 1);
/// cols.merge(&more);
/// assert_eq!(cols.column(0), &[(3.0, 1)]);
/// assert_eq!(cols.column(1), &[(4.0, 0)]);
/// ```
#[derive(Clone, Debug)]
pub struct ColumnsK {
    k: usize,
    /// Per column: the k-th value so far as [`order_key`], or i64::MAX while fewer than k
    /// are held.
    limit: Vec<i64>,
    len: Vec<u32>,
    /// Column `j`'s entries at `j * k ..`, ascending.
    top: Vec<(f64, u32)>,
}

impl ColumnsK {
    /// Empty lists for `n` columns, `k` entries each.
    pub fn new(n: usize, k: usize) -> ColumnsK {
        ColumnsK { k, limit: vec![i64::MAX; n], len: vec![0; n], top: vec![(0.0, 0); n * k] }
    }

    /// Offers row `i` (`row[j]` is column `j`'s entry), leaving out column `skip`.
    #[inline]
    pub fn push_row(&mut self, i: u32, row: &[f64], skip: usize) {
        let k = self.k;
        if k == 0 {
            return;
        }
        for (j, &key) in row.iter().enumerate() {
            // Most entries stop here: one comparison with the column's k-th.
            if order_key(key) >= self.limit[j] || j == skip {
                continue;
            }
            self.insert(j, key, i);
        }
    }

    fn insert(&mut self, j: usize, key: f64, i: u32) {
        use std::cmp::Ordering::Greater;
        if order_key(key) >= self.limit[j] {
            return;
        }
        let k = self.k;
        let len = self.len[j] as usize;
        let col = &mut self.top[j * k..(j + 1) * k];
        // After every entry of equal value: ties keep the lower row first.
        let at = col[..len].partition_point(|&(t, _)| t.total_cmp(&key) != Greater);
        let end = if len == k { k - 1 } else { len };
        col.copy_within(at..end, at + 1);
        col[at] = (key, i);
        if len < k {
            self.len[j] += 1;
        }
        if self.len[j] as usize == k {
            self.limit[j] = order_key(col[k - 1].0);
        }
    }

    /// Adds the entries of `o`, whose rows all come after this instance's rows.
    pub fn merge(&mut self, o: &ColumnsK) {
        for j in 0..self.len.len() {
            for &(key, i) in o.column(j) {
                self.insert(j, key, i);
            }
        }
    }

    /// Column `j`'s entries as `(value, row)`, ascending.
    pub fn column(&self, j: usize) -> &[(f64, u32)] {
        &self.top[j * self.k..j * self.k + self.len[j] as usize]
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

    /// `ColumnsK` agrees with `smallest_k` over each column, fed whole or in row ranges merged
    /// afterwards: rows with many ties, every k up to past the row count.
    #[test]
    fn columns_k_matches_smallest_k_of_each_column() {
        let mut state = 777u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) % 5
        };
        for n in 1..12 {
            let m: Vec<f64> = (0..n * n).map(|_| next() as f64).collect();
            for k in 0..n + 2 {
                for split in [0, 1, n / 2, n] {
                    let mut a = ColumnsK::new(n, k);
                    let mut b = ColumnsK::new(n, k);
                    for i in 0..n {
                        let part = if i < split { &mut a } else { &mut b };
                        part.push_row(i as u32, &m[i * n..(i + 1) * n], i);
                    }
                    a.merge(&b);
                    let mut want = Vec::new();
                    for j in 0..n {
                        let col: Vec<f64> = (0..n).map(|i| m[i * n + j]).collect();
                        smallest_k(&col, k, j, &mut want);
                        assert_eq!(a.column(j), &want[..], "n {n} k {k} split {split} column {j}");
                    }
                }
            }
        }
    }
}
