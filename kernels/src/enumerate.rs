//! Depth-first enumeration of every ordering of the free points, with running prefix sums so
//! that each complete path costs O(1). The last four levels are unrolled: six leaves share
//! their partial sums and reach the visitor together ([`Leaves::six`]), so that a visitor
//! which only accumulates statistics can reduce them as a tree instead of six dependent steps.

/// The orders of the last three free points `[a, b, d]` in the order [`Leaves::six`] gets
/// their costs.
pub const SIX: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];

/// What [`enumerate`] calls for the complete orderings.
pub trait Leaves {
    /// One complete ordering `perm` of cost `cost`.
    fn leaf(&mut self, cost: f64, perm: &[u32]);
    /// Six complete orderings at once: `perm[depth..]` holds `[a, b, d]` and `s[k]` is the cost
    /// of `perm[..depth]` followed by the order `SIX[k]` of them. `perm` must be left as given.
    #[inline(always)]
    fn six(&mut self, s: &[f64; 6], perm: &mut [u32], depth: usize) {
        one_by_one(self, s, perm, depth);
    }
}

/// [`Leaves::six`] as six calls of [`Leaves::leaf`], each with its ordering written into
/// `perm` (restored afterwards): the default, and the fallback of visitors that override it.
#[inline(always)]
pub fn one_by_one<L: Leaves + ?Sized>(leaf: &mut L, s: &[f64; 6], perm: &mut [u32], depth: usize) {
    let abd = [perm[depth], perm[depth + 1], perm[depth + 2]];
    for (k, o) in SIX.iter().enumerate() {
        perm[depth..].copy_from_slice(&[abd[o[0]], abd[o[1]], abd[o[2]]]);
        leaf.leaf(s[k], perm);
    }
    perm[depth..].copy_from_slice(&abd);
}

impl<F: FnMut(f64, &[u32])> Leaves for F {
    #[inline(always)]
    fn leaf(&mut self, cost: f64, perm: &[u32]) {
        self(cost, perm)
    }
}

/// Visits every ordering of `perm[depth..]` after the fixed prefix `perm[..depth]`
/// (`depth >= 1`), whose cost so far is `cost`. `close` adds the arc back to `perm[0]`
/// (closed tours). `leaf` sees each complete ordering (a closure `|cost, perm|` will do);
/// `perm` is restored on return.
pub fn enumerate<L: Leaves>(c: &[f64], n: usize, perm: &mut [u32], depth: usize, cost: f64, close: bool, leaf: &mut L) {
    assert!(depth >= 1 && depth <= perm.len(), "depth must be in 1..=perm.len()");
    assert!(c.len() >= n * n && perm.iter().all(|&p| (p as usize) < n), "perm must index the n x n matrix");
    walk(c, n, perm, depth, cost, close, leaf);
}

/// The recursion of [`enumerate`], after its checks.
#[inline]
fn walk<L: Leaves>(c: &[f64], n: usize, perm: &mut [u32], depth: usize, cost: f64, close: bool, leaf: &mut L) {
    let len = perm.len();
    // SAFETY: every index is `i * n + j` with `i, j` taken from `perm`, whose entries
    // `enumerate` checked to be < n (the recursion only permutes them), and `c` holds at least
    // n * n entries. This removes a bounds check from each arc lookup of every path.
    let at = |i: u32, j: u32| unsafe { *c.get_unchecked(i as usize * n + j as usize) };
    let first = perm[0];
    let last = perm[depth - 1];
    let end = |x: u32| if close { at(x, first) } else { 0.0 };
    match len - depth {
        0 => leaf.leaf(cost + end(last), perm),
        1 => {
            let a = perm[depth];
            leaf.leaf(cost + at(last, a) + end(a), perm);
        }
        2 => {
            let (a, b) = (perm[depth], perm[depth + 1]);
            leaf.leaf(cost + at(last, a) + at(a, b) + end(b), perm);
            perm.swap(depth, depth + 1);
            leaf.leaf(cost + at(last, b) + at(b, a) + end(a), perm);
            perm.swap(depth, depth + 1);
        }
        3 => tail3(&at, &end, perm, depth, last, cost, leaf),
        // Four levels left: the loop over the fourth-to-last point is unrolled here too, so one
        // call serves 24 leaves.
        4 => {
            for i in depth..len {
                perm.swap(depth, i);
                let x = perm[depth];
                tail3(&at, &end, perm, depth + 1, x, cost + at(last, x), leaf);
                perm.swap(depth, i);
            }
        }
        _ => {
            for i in depth..len {
                perm.swap(depth, i);
                let step = at(last, perm[depth]);
                walk(c, n, perm, depth + 1, cost + step, close, leaf);
                perm.swap(depth, i);
            }
        }
    }
}

/// The six orders of the last three points `perm[depth..]` after `last`.
#[inline(always)]
fn tail3<L: Leaves>(
    at: &impl Fn(u32, u32) -> f64,
    end: &impl Fn(u32) -> f64,
    perm: &mut [u32],
    depth: usize,
    last: u32,
    cost: f64,
    leaf: &mut L,
) {
    let (a, b, d) = (perm[depth], perm[depth + 1], perm[depth + 2]);
    let (la, lb, ld) = (cost + at(last, a), cost + at(last, b), cost + at(last, d));
    let s = [
        la + at(a, b) + at(b, d) + end(d),
        la + at(a, d) + at(d, b) + end(b),
        lb + at(b, a) + at(a, d) + end(d),
        lb + at(b, d) + at(d, a) + end(a),
        ld + at(d, a) + at(a, b) + end(b),
        ld + at(d, b) + at(b, a) + end(a),
    ];
    leaf.six(&s, perm, depth);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path_cost::{path_cost, tour_cost};

    #[test]
    fn visits_every_permutation_once_with_its_cost() {
        let n = 6;
        let c: Vec<f64> = (0..n * n).map(|k| ((k * 7919) % 97) as f64).collect();
        let mut seen = std::collections::HashSet::new();
        for close in [false, true] {
            seen.clear();
            let mut perm: Vec<u32> = (0..n as u32).collect();
            enumerate(&c, n, &mut perm, 1, 0.0, close, &mut |s: f64, p: &[u32]| {
                let want = if close { tour_cost(&c, n, p) } else { path_cost(&c, n, p) };
                assert!((s - want).abs() < 1e-9);
                assert!(seen.insert(p.to_vec()));
            });
            assert_eq!(seen.len(), 120);
        }
    }
}
