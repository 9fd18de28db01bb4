//! Depth-first enumeration of every ordering of the free points, with running prefix sums so
//! that each complete path costs O(1). The last three levels are unrolled: six leaves share
//! their partial sums.

/// Visits every ordering of `perm[depth..]` after the fixed prefix `perm[..depth]`
/// (`depth >= 1`), whose cost so far is `cost`. `close` adds the arc back to `perm[0]`
/// (closed tours). `leaf(cost, perm)` sees each complete ordering; `perm` is restored on return.
pub fn enumerate<F: FnMut(f64, &[u32])>(c: &[f64], n: usize, perm: &mut [u32], depth: usize, cost: f64, close: bool, leaf: &mut F) {
    assert!(depth >= 1 && depth <= perm.len(), "depth must be in 1..=perm.len()");
    assert!(c.len() >= n * n && perm.iter().all(|&p| (p as usize) < n), "perm must index the n x n matrix");
    walk(c, n, perm, depth, cost, close, leaf);
}

/// The recursion of [`enumerate`], after its checks.
#[inline]
fn walk<F: FnMut(f64, &[u32])>(c: &[f64], n: usize, perm: &mut [u32], depth: usize, cost: f64, close: bool, leaf: &mut F) {
    let len = perm.len();
    // SAFETY: every index is `i * n + j` with `i, j` taken from `perm`, whose entries
    // `enumerate` checked to be < n (the recursion only permutes them), and `c` holds at least
    // n * n entries. This removes a bounds check from each arc lookup of every path.
    let at = |i: u32, j: u32| unsafe { *c.get_unchecked(i as usize * n + j as usize) };
    let first = perm[0];
    let last = perm[depth - 1];
    let end = |x: u32| if close { at(x, first) } else { 0.0 };
    match len - depth {
        0 => leaf(cost + end(last), perm),
        1 => {
            let a = perm[depth];
            leaf(cost + at(last, a) + end(a), perm);
        }
        2 => {
            let (a, b) = (perm[depth], perm[depth + 1]);
            leaf(cost + at(last, a) + at(a, b) + end(b), perm);
            perm.swap(depth, depth + 1);
            leaf(cost + at(last, b) + at(b, a) + end(a), perm);
            perm.swap(depth, depth + 1);
        }
        3 => {
            let (a, b, d) = (perm[depth], perm[depth + 1], perm[depth + 2]);
            let (la, lb, ld) = (cost + at(last, a), cost + at(last, b), cost + at(last, d));
            let tails = [
                (la + at(a, b) + at(b, d) + end(d), [a, b, d]),
                (la + at(a, d) + at(d, b) + end(b), [a, d, b]),
                (lb + at(b, a) + at(a, d) + end(d), [b, a, d]),
                (lb + at(b, d) + at(d, a) + end(a), [b, d, a]),
                (ld + at(d, a) + at(a, b) + end(b), [d, a, b]),
                (ld + at(d, b) + at(b, a) + end(a), [d, b, a]),
            ];
            for (s, order) in tails {
                perm[depth..].copy_from_slice(&order);
                leaf(s, perm);
            }
            perm[depth..].copy_from_slice(&[a, b, d]);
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
            enumerate(&c, n, &mut perm, 1, 0.0, close, &mut |s, p| {
                let want = if close { tour_cost(&c, n, p) } else { path_cost(&c, n, p) };
                assert!((s - want).abs() < 1e-9);
                assert!(seen.insert(p.to_vec()));
            });
            assert_eq!(seen.len(), 120);
        }
    }
}
