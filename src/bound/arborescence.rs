//! The Lagrangian 1-arborescence bound (Held-Karp for asymmetric costs).
//!
//! A tour is a spanning arborescence rooted at `r` plus one arc into `r`, in which every node
//! also has out-degree one. Relaxing the out-degree constraints with multipliers `pi`
//! (arc `i -> j` costs `c_ij + pi_i`) gives `L(pi) = min 1-arborescence - sum pi`, a lower
//! bound for every `pi`; subgradient ascent (`pi_i += t (outdeg_i - 1)`, Polyak steps) raises
//! it. The minimum arborescence is Chu-Liu/Edmonds on the dense matrix, contracting cycles.

use super::assignment::Assignment;
use std::time::{Duration, Instant};

/// Subgradient iterations at most.
pub const MAX_ITER: usize = 400;
/// Default time budget of the ascent.
pub const BUDGET: Duration = Duration::from_secs(10);

/// Minimum spanning arborescence rooted at `root` of the dense `n x n` matrix `c`
/// (`+inf` = no arc): `(cost, parent)` with `parent[root] = root`. `None` if none exists.
pub fn min_arborescence(n: usize, root: usize, c: &[f64]) -> Option<(f64, Vec<usize>)> {
    let mut budget = WORK_BYTES;
    contract(n, root, c, &mut budget)
}

/// Memory the nested contractions may hold at once; past it the arborescence is abandoned
/// (`None`) rather than exhausting memory (each level keeps an m x m matrix while it recurses).
pub const WORK_BYTES: u128 = 2 << 30;

fn contract(n: usize, root: usize, c: &[f64], budget: &mut u128) -> Option<(f64, Vec<usize>)> {
    if n == 1 {
        return Some((0.0, vec![root]));
    }
    // Cheapest arc into every node.
    let mut inn = vec![usize::MAX; n];
    for v in 0..n {
        if v == root {
            continue;
        }
        let mut best = f64::INFINITY;
        for u in 0..n {
            if u != v && c[u * n + v] < best {
                best = c[u * n + v];
                inn[v] = u;
            }
        }
        if inn[v] == usize::MAX {
            return None;
        }
    }
    // Cycles of the in-arc graph.
    let mut comp = vec![usize::MAX; n];
    let mut mark = vec![usize::MAX; n];
    let mut ncomp = 0;
    let mut in_cycle = vec![false; n];
    for s in 0..n {
        let mut v = s;
        while v != root && mark[v] == usize::MAX && comp[v] == usize::MAX {
            mark[v] = s;
            v = inn[v];
        }
        if v != root && mark[v] == s && comp[v] == usize::MAX {
            // v is on a new cycle.
            let mut x = v;
            loop {
                comp[x] = ncomp;
                in_cycle[x] = true;
                x = inn[x];
                if x == v {
                    break;
                }
            }
            ncomp += 1;
        }
    }
    if ncomp == 0 {
        let mut parent = inn;
        parent[root] = root;
        let cost = (0..n).filter(|&v| v != root).map(|v| c[parent[v] * n + v]).sum();
        return Some((cost, parent));
    }
    for v in 0..n {
        if comp[v] == usize::MAX {
            comp[v] = ncomp;
            ncomp += 1;
        }
    }
    // Contracted matrix; remember which original arc realises each contracted arc.
    let m = ncomp;
    let need = (m as u128) * (m as u128) * 24;
    if need > *budget {
        return None;
    }
    *budget -= need;
    let mut cc = vec![f64::INFINITY; m * m];
    let mut arg = vec![(0usize, 0usize); m * m];
    for u in 0..n {
        for v in 0..n {
            let (a, b) = (comp[u], comp[v]);
            if a == b || v == root || !c[u * n + v].is_finite() {
                continue;
            }
            let w = if in_cycle[v] { c[u * n + v] - c[inn[v] * n + v] } else { c[u * n + v] };
            if w < cc[a * m + b] {
                cc[a * m + b] = w;
                arg[a * m + b] = (u, v);
            }
        }
    }
    let (_, sub) = contract(m, comp[root], &cc, budget)?;
    let mut parent = inn;
    parent[root] = root;
    for b in 0..m {
        if b == comp[root] {
            continue;
        }
        let (u, v) = arg[sub[b] * m + b];
        parent[v] = u;
    }
    let cost = (0..n).filter(|&v| v != root).map(|v| c[parent[v] * n + v]).sum();
    Some((cost, parent))
}

/// Best Lagrangian bound found by subgradient ascent on the tour matrix `w` (`n x n`,
/// diagonal `+inf`), started from the assignment problem's row duals (`pi = -u`).
pub fn lagrangian_bound(n: usize, w: &[f64], ap: &Assignment, t0: Instant, budget: Duration) -> f64 {
    if n < 2 {
        return 0.0;
    }
    // Polyak target: a tour obtained by patching the assignment greedily is an upper bound;
    // a cheap stand-in is nearest neighbour on w.
    let ub = nn_tour(n, w).max(ap.cost(w));
    let root = 0;
    // Warm start from the assignment duals: with pi = -u the arc i -> j costs c_ij - u_i >= v_j,
    // so L(pi) starts near the assignment bound instead of far below it.
    let (u, _) = ap.duals();
    let mut pi: Vec<f64> = u.iter().map(|x| -x).collect();
    let mut c = w.to_vec();
    let mut best = f64::NEG_INFINITY;
    // Small first steps: large ones drive pi where the arborescences need many contractions.
    let mut lambda: f64 = 0.5;
    let mut stale = 0;
    for _ in 0..MAX_ITER {
        if t0.elapsed() > budget {
            break;
        }
        for i in 0..n {
            for j in 0..n {
                c[i * n + j] = w[i * n + j] + pi[i];
            }
        }
        let Some((arb, parent)) = min_arborescence(n, root, &c) else {
            break;
        };
        // Cheapest arc into the root.
        let (mut into, mut from) = (f64::INFINITY, 0);
        for u in 1..n {
            if c[u * n + root] < into {
                into = c[u * n + root];
                from = u;
            }
        }
        let value = arb + into - pi.iter().sum::<f64>();
        if best == f64::NEG_INFINITY || value > best + 1e-12 * best.abs() {
            best = value;
            stale = 0;
        } else {
            stale += 1;
            if stale >= 15 {
                lambda /= 2.0;
                stale = 0;
            }
        }
        let mut deg = vec![0i64; n];
        for v in 0..n {
            if v != root {
                deg[parent[v]] += 1;
            }
        }
        deg[from] += 1;
        let g: Vec<f64> = deg.iter().map(|&d| (d - 1) as f64).collect();
        let norm: f64 = g.iter().map(|x| x * x).sum();
        if norm == 0.0 {
            break; // The 1-arborescence is a tour: the bound is optimal.
        }
        let step = lambda * (ub - value).max(1e-9 * ub.abs()) / norm;
        for i in 0..n {
            pi[i] += step * g[i];
        }
        if lambda < 1e-6 {
            break;
        }
    }
    best
}

fn nn_tour(n: usize, w: &[f64]) -> f64 {
    let mut seen = vec![false; n];
    let mut cur = 0;
    seen[0] = true;
    let mut total = 0.0;
    for _ in 1..n {
        let (mut b, mut at) = (f64::INFINITY, 0);
        for j in 0..n {
            if !seen[j] && w[cur * n + j] < b {
                b = w[cur * n + j];
                at = j;
            }
        }
        seen[at] = true;
        total += b;
        cur = at;
    }
    total + w[cur * n]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: every parent assignment that forms an arborescence.
    fn brute(n: usize, root: usize, c: &[f64]) -> f64 {
        let others: Vec<usize> = (0..n).filter(|&v| v != root).collect();
        let mut best = f64::INFINITY;
        let total = (n as u64).pow(others.len() as u32);
        for code in 0..total {
            let mut parent = vec![root; n];
            let mut x = code;
            for &v in &others {
                parent[v] = (x % n as u64) as usize;
                x /= n as u64;
            }
            if others.iter().any(|&v| parent[v] == v) {
                continue;
            }
            let ok = others.iter().all(|&v| {
                let mut y = v;
                for _ in 0..n {
                    if y == root {
                        return true;
                    }
                    y = parent[y];
                }
                false
            });
            if ok {
                best = best.min(others.iter().map(|&v| c[parent[v] * n + v]).sum());
            }
        }
        best
    }

    #[test]
    fn edmonds_matches_brute_force() {
        let mut s = 12345u64;
        for n in 2..=6 {
            for _ in 0..40 {
                let c: Vec<f64> = (0..n * n)
                    .map(|k| {
                        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                        if k % (n + 1) == 0 {
                            f64::INFINITY
                        } else {
                            ((s >> 33) % 20) as f64
                        }
                    })
                    .collect();
                let (v, parent) = min_arborescence(n, 0, &c).unwrap();
                assert!((v - brute(n, 0, &c)).abs() < 1e-9, "n={n}");
                let sum: f64 = (1..n).map(|x| c[parent[x] * n + x]).sum();
                assert!((sum - v).abs() < 1e-9);
            }
        }
    }
}
