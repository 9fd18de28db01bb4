//! Held-Karp dynamic programming for open paths and closed tours.
//!
//! `f(S, j)` = cheapest path through exactly the set `S` ending at `j`. Layers of equal `|S|`
//! are stored one array each, subsets ranked by the combinatorial number system, so a layer's
//! rows are written in parallel (rayon, disjoint chunks) and the table holds exactly
//! `b * 2^(b-1)` values for `b` free nodes. The size is computed and checked against the
//! memory limit before anything is allocated. The path is recovered by re-deriving each
//! step's argmin (bitwise-equal recomputation), so no parent table is stored.

use super::{stop, Options, SearchResult};
use crate::error::{check_memory, Error, Result};
use crate::matrix::CostMatrix;
use crate::path::Objective;
use rayon::prelude::*;
use std::time::Instant;

/// Most free nodes supported (bit masks are u64 and ranks must fit).
pub const MAX_FREE: usize = 40;

struct Binom(Vec<Vec<u64>>);

impl Binom {
    fn new(n: usize) -> Binom {
        let mut t = vec![vec![0u64; n + 2]; n + 2];
        for i in 0..=n + 1 {
            t[i][0] = 1;
            for k in 1..=i {
                t[i][k] = t[i - 1][k - 1] + if k < i { t[i - 1][k] } else { 0 };
            }
        }
        Binom(t)
    }
    #[inline(always)]
    fn c(&self, n: usize, k: usize) -> u64 {
        if k > n {
            0
        } else {
            self.0[n][k]
        }
    }
    /// Rank of a subset among subsets of the same size (colex order).
    fn rank(&self, s: u64) -> u64 {
        let mut r = 0;
        let mut t = 0;
        let mut x = s;
        while x != 0 {
            let p = x.trailing_zeros() as usize;
            t += 1;
            r += self.c(p, t);
            x &= x - 1;
        }
        r
    }
    /// Subset of size `k` with colex rank `r`.
    fn unrank(&self, mut r: u64, k: usize, b: usize) -> u64 {
        let mut s = 0u64;
        let mut top = b;
        for t in (1..=k).rev() {
            let mut p = t - 1;
            while p + 1 < top && self.c(p + 1, t) <= r {
                p += 1;
            }
            r -= self.c(p, t);
            s |= 1 << p;
            top = p;
        }
        s
    }
}

/// Next subset with the same popcount (Gosper's hack).
#[inline(always)]
fn next_same_size(s: u64) -> u64 {
    let c = s & s.wrapping_neg();
    let r = s + c;
    (((r ^ s) >> 2) / c) | r
}

/// Bytes of the table for `b` free nodes.
pub fn table_bytes(b: usize) -> u128 {
    if b == 0 {
        0
    } else {
        (b as u128) << (b - 1) << 3
    }
}

/// What an interrupted run reports: the table holds no path before its last layer, so the
/// best nearest-neighbour path (every start) stands in, with `optimal: false`.
fn interrupted(m: &CostMatrix, obj: Objective, opt: &Options, t0: Instant) -> SearchResult {
    let order = super::nearest::best_start(m, obj, opt, m.n());
    let cost = crate::path::cost(m, obj, &order);
    let mut r = SearchResult::basic("dp", m, obj, cost, order, t0.elapsed().as_secs_f64());
    r.interrupted = true;
    r
}

/// Solves exactly by dynamic programming.
pub fn solve(m: &CostMatrix, obj: Objective, opt: &Options) -> Result<SearchResult> {
    let t0 = Instant::now();
    let n = m.n();
    // Free nodes: all of them (path) or all but node 0 (tour, which starts and ends at 0).
    let nodes: Vec<usize> = match obj {
        Objective::Path => (0..n).collect(),
        Objective::Tour => (1..n).collect(),
    };
    let b = nodes.len();
    if b > MAX_FREE {
        return Err(Error::Refused(format!("dp supports at most {MAX_FREE} free nodes, the instance has {b}")));
    }
    check_memory(&format!("the Held-Karp table for {b} free nodes"), table_bytes(b), opt.max_memory)?;
    if b == 0 {
        let mut r = SearchResult::basic("dp", m, obj, 0.0, vec![0], t0.elapsed().as_secs_f64());
        r.optimal = true;
        r.lower_bound = Some(0.0);
        return Ok(r);
    }
    let bin = Binom::new(b);
    // ct[j * b + i] = cost of free node i -> free node j (transposed for contiguous reads).
    let mut ct = vec![0.0; b * b];
    for (i, &ni) in nodes.iter().enumerate() {
        for (j, &nj) in nodes.iter().enumerate() {
            ct[j * b + i] = m.get(ni, nj);
        }
    }
    let init: Vec<f64> = nodes.iter().map(|&j| if obj == Objective::Tour { m.get(0, j) } else { 0.0 }).collect();
    let pb = stop::progress(opt.progress, b as u64, "dp layers");
    let mut layers: Vec<Vec<f64>> = Vec::with_capacity(b);
    layers.push(init.clone()); // |S| = 1: rank of {j} is j.
    for s in 2..=b {
        if opt.stop.done() {
            pb.finish_and_clear();
            return Ok(interrupted(m, obj, opt, t0));
        }
        let prev = &layers[s - 2];
        let rows = bin.c(b, s) as usize;
        let mut cur = vec![0.0f64; rows * s];
        let chunk_rows = (rows / (rayon::current_num_threads() * 8)).clamp(1, 1 << 14);
        cur.par_chunks_mut(chunk_rows * s).enumerate().for_each(|(ci, out)| {
            let first = (ci * chunk_rows) as u64;
            let mut set = bin.unrank(first, s, b);
            let mut pos = [0usize; MAX_FREE];
            let mut pre = [0u64; MAX_FREE + 1];
            let mut suf = [0u64; MAX_FREE + 1];
            for row in out.chunks_mut(s) {
                let mut x = set;
                for p in pos.iter_mut().take(s) {
                    *p = x.trailing_zeros() as usize;
                    x &= x - 1;
                }
                // rank(S \ {p_t}) = sum_{u<t} C(p_u, u+1) + sum_{u>t} C(p_u, u).
                pre[0] = 0;
                for t in 0..s {
                    pre[t + 1] = pre[t] + bin.c(pos[t], t + 1);
                }
                suf[s] = 0;
                for t in (0..s).rev() {
                    suf[t] = suf[t + 1] + if t + 1 < s { bin.c(pos[t + 1], t + 1) } else { 0 };
                }
                for t in 0..s {
                    let j = pos[t];
                    let r = (pre[t] + suf[t]) as usize;
                    let base = &prev[r * (s - 1)..(r + 1) * (s - 1)];
                    let col = &ct[j * b..(j + 1) * b];
                    let mut best = f64::INFINITY;
                    for u in 0..s - 1 {
                        let i = pos[if u < t { u } else { u + 1 }];
                        let v = base[u] + col[i];
                        if v < best {
                            best = v;
                        }
                    }
                    row[t] = best;
                }
                set = next_same_size(set);
            }
        });
        layers.push(cur);
        pb.inc(1);
    }
    pb.finish_and_clear();
    // Close and recover the order backwards.
    let full: u64 = if b == 64 { u64::MAX } else { (1u64 << b) - 1 };
    let last = &layers[b - 1];
    let end = |t: usize| {
        if obj == Objective::Tour {
            m.get(nodes[t], 0)
        } else {
            0.0
        }
    };
    let (mut jt, mut best) = (0, f64::INFINITY);
    for t in 0..b {
        let v = last[t] + end(t);
        if v < best {
            best = v;
            jt = t;
        }
    }
    let mut order = vec![jt];
    let mut set = full;
    let mut j = jt;
    for s in (2..=b).rev() {
        let here = layers[s - 1][bin.rank(set) as usize * s + (set & ((1u64 << j) - 1)).count_ones() as usize];
        let rest = set & !(1u64 << j);
        let r = bin.rank(rest) as usize;
        let mut x = rest;
        let mut u = 0;
        let mut found = None;
        while x != 0 {
            let i = x.trailing_zeros() as usize;
            if layers[s - 2][r * (s - 1) + u] + ct[j * b + i] == here {
                found = Some(i);
                break;
            }
            u += 1;
            x &= x - 1;
        }
        let i = found.expect("Held-Karp backtrack: argmin must reproduce bitwise");
        order.push(i);
        set = rest;
        j = i;
    }
    order.reverse();
    let mut path: Vec<u32> = order.into_iter().map(|t| nodes[t] as u32).collect();
    if obj == Objective::Tour {
        path.insert(0, 0);
    }
    let mut r = SearchResult::basic("dp", m, obj, best, path, t0.elapsed().as_secs_f64());
    r.optimal = true;
    r.lower_bound = Some(best);
    r.evaluations = (b as u64).pow(2) << (b - 1).min(62);
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_unrank_round_trip() {
        let bin = Binom::new(10);
        for k in 1..=10 {
            let mut s = (1u64 << k) - 1;
            for r in 0..bin.c(10, k) {
                assert_eq!(bin.rank(s), r);
                assert_eq!(bin.unrank(r, k, 10), s);
                s = next_same_size(s);
            }
        }
    }
}
