//! Cost of a sequence of points in a flat row-major matrix, and the [`ArcCost`] view that
//! lets the same loops run on a plain matrix or on one with a virtual zero-cost dummy node.

/// Cost of the arc `i -> j`. Implemented by [`Dense`] and [`WithDummy`]; search loops are
/// generic over it so the choice is made once, outside the loop.
pub trait ArcCost: Sync {
    /// Number of nodes, including a dummy if there is one.
    fn len(&self) -> usize;
    /// Cost of `i -> j`.
    fn c(&self, i: usize, j: usize) -> f64;
    /// Bytes one entry takes in memory: scans with random access prefer the smaller matrix
    /// where a search holds two of the same costs.
    const ENTRY_BYTES: usize = 8;
    /// True when there are no nodes.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Row `i` into `out` (`len()` entries): `out[j] = c(i, j)`, for whole-row scans.
    fn row(&self, i: usize, out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.c(i, j);
        }
    }
}

/// A dense `n x n` row-major matrix.
#[derive(Clone, Copy, Debug)]
pub struct Dense<'a> {
    /// Row-major costs, `n * n` entries.
    pub c: &'a [f64],
    /// Number of nodes.
    pub n: usize,
}

impl ArcCost for Dense<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.n
    }
    #[inline(always)]
    fn c(&self, i: usize, j: usize) -> f64 {
        self.c[i * self.n + j]
    }
    fn row(&self, i: usize, out: &mut [f64]) {
        out.copy_from_slice(&self.c[i * self.n..(i + 1) * self.n]);
    }
}

/// A dense matrix plus one dummy node (index `n`) joined to every node at cost 0.
/// A closed tour through it is an open path through the real nodes.
#[derive(Clone, Copy, Debug)]
pub struct WithDummy<'a> {
    /// Row-major costs of the real nodes, `n * n` entries.
    pub c: &'a [f64],
    /// Number of real nodes; the dummy is node `n`.
    pub n: usize,
}

impl ArcCost for WithDummy<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.n + 1
    }
    #[inline(always)]
    fn c(&self, i: usize, j: usize) -> f64 {
        if i == self.n || j == self.n {
            0.0
        } else {
            self.c[i * self.n + j]
        }
    }
    fn row(&self, i: usize, out: &mut [f64]) {
        let n = self.n;
        if i == n {
            out.fill(0.0);
        } else {
            out[..n].copy_from_slice(&self.c[i * n..(i + 1) * n]);
            out[n] = 0.0;
        }
    }
}

/// Sum of `c[p_k, p_{k+1}]` along `order` (an open path), in a flat `n x n` matrix.
#[inline]
pub fn path_cost(c: &[f64], n: usize, order: &[u32]) -> f64 {
    path_cost_of(&Dense { c, n }, order)
}

/// Cost of the closed tour through `order` (returns to the first point).
#[inline]
pub fn tour_cost(c: &[f64], n: usize, order: &[u32]) -> f64 {
    tour_cost_of(&Dense { c, n }, order)
}

/// [`path_cost`] under any [`ArcCost`]: the arcs summed in path order, so the same costs give
/// the same bits (sampling reads a [`crate::classed::Classed`] copy this way).
///
/// Kept out of line: inlined into the sampling loop, the compiler kept the running sum on the
/// stack, a store and a reload on every arc's serial add. Out of line it stays in a register,
/// and 1,000,000 random paths on 6D N=3 (2 threads) take 1.03-1.50 s rather than 2.09-2.49 s
/// (AMD EPYC, `perf/runs/2026-12-24-vm-sample`; the same sums).
#[inline(never)]
pub fn path_cost_of<C: ArcCost>(c: &C, order: &[u32]) -> f64 {
    let mut s = 0.0;
    for w in order.windows(2) {
        s += c.c(w[0] as usize, w[1] as usize);
    }
    s
}

/// [`tour_cost`] under any [`ArcCost`], the same way (out of line too).
#[inline(never)]
pub fn tour_cost_of<C: ArcCost>(c: &C, order: &[u32]) -> f64 {
    match (order.first(), order.last()) {
        (Some(&f), Some(&l)) if order.len() > 1 => path_cost_of(c, order) + c.c(l as usize, f as usize),
        _ => 0.0,
    }
}

/// Cost of a closed walk `w` (with `w[0] == w[len-1]`, or any sequence) under an [`ArcCost`].
#[inline]
pub fn walk_cost<C: ArcCost>(c: &C, w: &[u32]) -> f64 {
    w.windows(2).map(|p| c.c(p[0] as usize, p[1] as usize)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tour_adds_the_closing_arc() {
        let c = [0.0, 1.0, 2.0, 3.0, 0.0, 4.0, 5.0, 6.0, 0.0];
        assert_eq!(path_cost(&c, 3, &[0, 1, 2]), 5.0);
        assert_eq!(tour_cost(&c, 3, &[0, 1, 2]), 10.0);
        let d = WithDummy { c: &c, n: 3 };
        assert_eq!(walk_cost(&d, &[3, 0, 1, 2, 3]), 5.0);
    }
}

/// Fisher-Yates shuffle of `perm` drawing 64-bit words from `next`. Each index comes from
/// Lemire's multiply-shift (`(x * (i + 1)) >> 64`), one word per element and no division; its
/// bias is below `len / 2^64` (4e-17 for 729 points), far under any sampling error.
#[inline]
pub fn shuffle<F: FnMut() -> u64>(perm: &mut [u32], mut next: F) {
    for i in (1..perm.len()).rev() {
        let j = ((u128::from(next()) * (i as u128 + 1)) >> 64) as usize;
        perm.swap(i, j);
    }
}

#[cfg(test)]
mod shuffle_tests {
    use super::shuffle;

    #[test]
    fn shuffle_is_a_permutation_and_spreads_evenly() {
        let mut s = 88172645463325252u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let mut first = [0u32; 5];
        for _ in 0..50_000 {
            let mut p = [0u32, 1, 2, 3, 4];
            shuffle(&mut p, &mut next);
            let mut q = p;
            q.sort();
            assert_eq!(q, [0, 1, 2, 3, 4]);
            first[p[0] as usize] += 1;
        }
        for c in first {
            assert!((c as f64 - 10_000.0).abs() < 400.0, "{first:?}");
        }
    }
}
