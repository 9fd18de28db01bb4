//! The Lagrangian 1-arborescence bound (Held-Karp for asymmetric costs).
//!
//! A tour is a spanning arborescence rooted at `r` plus one arc into `r`, in which every node
//! also has out-degree one. Relaxing the out-degree constraints with multipliers `pi`
//! (arc `i -> j` costs `c_ij + pi_i`) gives `L(pi) = min 1-arborescence - sum pi`, a lower
//! bound for every `pi`; subgradient ascent (`pi_i += t (outdeg_i - 1)`, Polyak steps) raises
//! it. The minimum arborescence is Chu-Liu/Edmonds on the dense matrix in O(n^2) ([`Dense`]),
//! so the ascent takes its 400 steps at 730 nodes within two seconds, and about 30 at 4,097
//! nodes within its 10 s budget (0.17 s a step here: there the bound depends on the machine).
//!
//! ```
//! use phasetsp::bound::arborescence::min_arborescence;
//! let inf = f64::INFINITY;
//! // 0 -> 1 costs 5, 0 -> 2 costs 1, 2 -> 1 costs 1: the cheapest arborescence from 0 is 0 -> 2 -> 1.
//! let c = [inf, 5.0, 1.0, inf, inf, 9.0, inf, 1.0, inf];
//! let (cost, parent) = min_arborescence(3, 0, &c).unwrap();
//! assert_eq!((cost, parent), (2.0, vec![0, 2, 0]));
//! ```

use super::assignment::Assignment;
use std::time::{Duration, Instant};

/// Subgradient steps at most, by default.
pub const MAX_ITER: usize = 400;
/// Default time budget of the ascent.
pub const BUDGET: Duration = Duration::from_secs(10);

/// Minimum spanning arborescence rooted at `root` of the dense `n x n` matrix `c`
/// (`+inf` = no arc): `(cost, parent)` with `parent[root] = root`. `None` if none exists.
pub fn min_arborescence(n: usize, root: usize, c: &[f64]) -> Option<(f64, Vec<usize>)> {
    Dense::default().solve(n, root, c)
}

/// Chu-Liu/Edmonds in O(n^2) time on a dense matrix, by path growing (Tarjan): follow cheapest
/// in-arcs from a node until the path reaches the root or the finished part, or closes a
/// cycle; a cycle is contracted in place by merging its members' rows and columns into one
/// (O(n) per member), so no level copies the matrix. The buffers are kept between calls (the
/// Lagrangian ascent solves one arborescence per step; at 4,097 nodes they take 200 MB).
#[derive(Default)]
pub struct Dense {
    /// Working costs between current supernodes, by representative slot: `m[head * n + tail]`.
    m: Vec<f64>,
    /// The original arc (tail, head) that realises each entry of `m`, written only for the
    /// rows and columns of contracted slots (elsewhere the entry's own arc: no per-call fill).
    arc: Vec<(u32, u32)>,
}

impl Dense {
    /// As [`min_arborescence`], reusing this workspace.
    pub fn solve(&mut self, n: usize, root: usize, c: &[f64]) -> Option<(f64, Vec<usize>)> {
        for (k, x) in self.costs(n).iter_mut().enumerate() {
            *x = c[(k % n) * n + k / n];
        }
        let parent = self.solve_filled(n, root)?;
        let cost = (0..n).filter(|&v| v != root).map(|v| c[parent[v] * n + v]).sum();
        Some((cost, parent))
    }

    /// The `n x n` cost buffer by columns (`[v * n + u]` is the cost of `u -> v`), for the
    /// caller to fill before [`Dense::solve_filled`]. Every step of the search scans one
    /// node's in-arcs, so they are kept contiguous (by rows, each scan would touch n cache
    /// lines: at 4,097 nodes most of a step).
    pub fn costs(&mut self, n: usize) -> &mut [f64] {
        self.m.resize(n * n, 0.0);
        &mut self.m[..]
    }

    /// The parents of the minimum arborescence of the costs in [`Dense::costs`] (which it
    /// overwrites), or `None` if none exists.
    pub fn solve_filled(&mut self, n: usize, root: usize) -> Option<Vec<usize>> {
        if n == 1 {
            return Some(vec![root]);
        }
        if self.arc.len() != n * n {
            self.arc = vec![(0, 0); n * n];
        }
        let (m, arc) = (&mut self.m, &mut self.arc);
        // A slot whose row and column `arc` holds (it was a contraction target).
        let mut merged = vec![false; n];
        let arc_of = |arc: &[(u32, u32)], merged: &[bool], h: usize, t: usize| {
            if merged[h] || merged[t] {
                arc[h * n + t]
            } else {
                (t as u32, h as u32)
            }
        };
        // Ids: 0..n the nodes, n.. the contracted cycles in creation order.
        let mut sid: Vec<usize> = (0..n).collect(); // slot -> id of the supernode it stands for
        let mut slot_of: Vec<usize> = (0..n).collect(); // node -> slot of its supernode (lazy)
        let mut up: Vec<usize> = vec![usize::MAX; n]; // id -> id of the cycle it joined
        let mut cyc_in: Vec<(u32, u32)> = vec![(0, 0); n]; // id -> its in-arc inside that cycle
        let mut members: Vec<Vec<usize>> = Vec::new(); // cycle id - n -> member ids
        let mut alive: Vec<usize> = (0..n).collect(); // live slots
        let mut inw = vec![0.0; n]; // slot -> adjusted cost of its chosen in-arc
        let mut in_arc = vec![(0u32, 0u32); n]; // slot -> that arc (original)
        let mut state = vec![0u8; n]; // slot: 0 new, 1 on the path, 2 finished
        state[root] = 2;
        fn find(slot_of: &mut [usize], x: usize) -> usize {
            let mut r = x;
            while slot_of[r] != r {
                r = slot_of[r];
            }
            let mut y = x;
            while slot_of[y] != r {
                let nx = slot_of[y];
                slot_of[y] = r;
                y = nx;
            }
            r
        }
        let mut path: Vec<usize> = Vec::new();
        for start in 0..n {
            let mut x = find(&mut slot_of, start);
            loop {
                if state[x] == 2 {
                    for &p in &path {
                        state[p] = 2;
                    }
                    path.clear();
                    break;
                }
                if state[x] == 1 {
                    // The path from x to its top is a cycle: contract it into slot x.
                    let k = path.iter().rposition(|&p| p == x).expect("x is on the path");
                    let cycle: Vec<usize> = path.drain(k..).collect();
                    let id = n + members.len();
                    members.push(cycle.iter().map(|&p| sid[p]).collect());
                    up.push(usize::MAX);
                    cyc_in.push((0, 0));
                    for &p in &cycle {
                        up[sid[p]] = id;
                        cyc_in[sid[p]] = in_arc[p];
                    }
                    alive.retain(|&a| a == x || !cycle.contains(&a));
                    for &a in &alive {
                        if a == x {
                            continue;
                        }
                        let (mut bin, mut bin_arc) = (m[x * n + a] - inw[x], arc_of(arc, &merged, x, a));
                        let (mut bout, mut bout_arc) = (m[a * n + x], arc_of(arc, &merged, a, x));
                        for &p in &cycle[1..] {
                            let w = m[p * n + a] - inw[p];
                            if w < bin {
                                (bin, bin_arc) = (w, arc_of(arc, &merged, p, a));
                            }
                            if m[a * n + p] < bout {
                                (bout, bout_arc) = (m[a * n + p], arc_of(arc, &merged, a, p));
                            }
                        }
                        (m[x * n + a], arc[x * n + a]) = (bin, bin_arc);
                        (m[a * n + x], arc[a * n + x]) = (bout, bout_arc);
                    }
                    merged[x] = true;
                    for &p in &cycle[1..] {
                        slot_of[p] = x;
                    }
                    sid[x] = id;
                    state[x] = 0;
                }
                // x is new: push it and follow its cheapest in-arc.
                state[x] = 1;
                path.push(x);
                let (mut best, mut from) = (f64::INFINITY, usize::MAX);
                for &a in &alive {
                    if a != x && m[x * n + a] < best {
                        (best, from) = (m[x * n + a], a);
                    }
                }
                if from == usize::MAX {
                    return None;
                }
                inw[x] = best;
                in_arc[x] = arc_of(arc, &merged, x, from);
                x = from;
            }
        }
        // Expand: every live supernode keeps its chosen in-arc; a cycle's arc enters the member
        // holding its head, and the other members keep their in-arcs inside the cycle.
        let mut fin: Vec<(u32, u32)> = vec![(u32::MAX, u32::MAX); n + members.len()];
        for &a in &alive {
            if a != root {
                fin[sid[a]] = in_arc[a];
            }
        }
        for cid in (n..n + members.len()).rev() {
            let (u, v) = fin[cid];
            // The member containing v: climb from v to the child of cid.
            let mut y = v as usize;
            while up[y] != cid {
                y = up[y];
            }
            for &mb in &members[cid - n] {
                fin[mb] = if mb == y { (u, v) } else { cyc_in[mb] };
            }
        }
        let mut parent = vec![root; n];
        for v in (0..n).filter(|&v| v != root) {
            let (u, h) = fin[v];
            debug_assert_eq!(h as usize, v);
            parent[v] = u as usize;
        }
        Some(parent)
    }
}

/// The recursive Chu-Liu/Edmonds this module used before [`Dense`] (a new matrix per level):
/// kept as the tests' reference.
#[cfg(test)]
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
/// diagonal `+inf`), started from the assignment problem's row duals (`pi = -u`), within
/// `max_steps` steps and until `budget` after `t0`; returns (bound, steps taken).
pub fn lagrangian_bound(n: usize, w: &[f64], ap: &Assignment, t0: Instant, budget: Duration, max_steps: usize) -> (f64, usize) {
    if n < 2 {
        return (0.0, 0);
    }
    let (a, _) = lagrangian_ascent(n, w, ap, t0, budget, max_steps);
    (a.bound, a.steps)
}

/// As [`lagrangian_bound`] (for `n >= 2`), with the whole ascent's result and its best
/// multipliers.
pub fn lagrangian_ascent(n: usize, w: &[f64], ap: &Assignment, t0: Instant, budget: Duration, max_steps: usize) -> (Ascended, Vec<f64>) {
    // Polyak target: a tour obtained by patching the assignment greedily is an upper bound;
    // a cheap stand-in is nearest neighbour on w.
    let ub = nn_tour(n, w).max(ap.cost(w));
    // Warm start from the assignment duals: with pi = -u the arc i -> j costs c_ij - u_i >= v_j,
    // so L(pi) starts near the assignment bound instead of far below it.
    let (u, _) = ap.duals();
    let mut pi: Vec<f64> = u.iter().map(|x| -x).collect();
    let wt = transposed(n, w);
    // Small first steps: large ones drive pi where the arborescences need many contractions.
    let schedule = Schedule { lambda: 0.5, stale: 15, max_steps };
    let a = ascend(n, &wt, &mut pi, ub, &schedule, f64::INFINITY, Some((t0, budget)), &mut Dense::default());
    (a, pi)
}

/// `w` (`n x n`, by rows) by columns: `[j * n + i]` is the cost of `i -> j`, as the
/// arborescence reads it.
pub fn transposed(n: usize, w: &[f64]) -> Vec<f64> {
    (0..n * n).map(|k| w[(k % n) * n + k / n]).collect()
}

/// How a subgradient ascent moves: first step factor `lambda` (halved after `stale` steps
/// without a better bound, the ascent ending below 1e-6), at most `max_steps` steps.
#[derive(Clone, Copy, Debug)]
pub struct Schedule {
    /// First step factor (Polyak: `lambda (target - L) / |g|^2`).
    pub lambda: f64,
    /// Steps without a better bound before `lambda` is halved.
    pub stale: usize,
    /// Steps at most.
    pub max_steps: usize,
}

/// What an ascent found.
#[derive(Clone, Debug)]
pub struct Ascended {
    /// The best bound (`-inf` if no step ran or no arborescence exists).
    pub bound: f64,
    /// Steps taken.
    pub steps: usize,
}

/// Subgradient ascent on the 1-arborescence bound of the costs `wt` (by columns, `+inf` = no
/// arc), rooted at node 0, from the multipliers `pi`, which it leaves at the best found (a
/// warm start for a subproblem: branch and bound passes them down its tree). Polyak steps
/// towards `target`; it stops once the bound reaches `enough` (what the caller needs, say to
/// prune), when the 1-arborescence is a tour, when no arborescence exists, at the schedule's
/// end, or at the deadline `(t0, budget)`.
#[allow(clippy::too_many_arguments)]
pub fn ascend(
    n: usize,
    wt: &[f64],
    pi: &mut [f64],
    target: f64,
    schedule: &Schedule,
    enough: f64,
    deadline: Option<(Instant, Duration)>,
    ws: &mut Dense,
) -> Ascended {
    let root = 0;
    let mut best = f64::NEG_INFINITY;
    let mut best_pi = pi.to_vec();
    let mut lambda = schedule.lambda;
    let mut stale = 0;
    let mut steps = 0;
    let mut deg = vec![0i64; n];
    for _ in 0..schedule.max_steps {
        if deadline.is_some_and(|(t0, budget)| t0.elapsed() > budget) {
            break;
        }
        steps += 1;
        let c = ws.costs(n);
        for (col, wcol) in c.chunks_exact_mut(n).zip(wt.chunks_exact(n)) {
            for ((x, &wx), &p) in col.iter_mut().zip(wcol).zip(pi.iter()) {
                *x = wx + p;
            }
        }
        // Cheapest arc into the root (read before the arborescence overwrites the costs).
        let (mut into, mut from) = (f64::INFINITY, root);
        for u in (0..n).filter(|&u| u != root) {
            if c[root * n + u] < into {
                into = c[root * n + u];
                from = u;
            }
        }
        let Some(parent) = ws.solve_filled(n, root) else {
            break;
        };
        let arb: f64 = (0..n).filter(|&v| v != root).map(|v| wt[v * n + parent[v]] + pi[parent[v]]).sum();
        let value = arb + into - pi.iter().sum::<f64>();
        deg.fill(0);
        for v in 0..n {
            if v != root {
                deg[parent[v]] += 1;
            }
        }
        deg[from] += 1;
        let norm: f64 = deg.iter().map(|&d| ((d - 1) * (d - 1)) as f64).sum();
        if best == f64::NEG_INFINITY || value > best + 1e-12 * best.abs() {
            best = value;
            best_pi.copy_from_slice(pi);
            stale = 0;
            if best >= enough {
                break;
            }
        } else {
            stale += 1;
            if stale >= schedule.stale {
                lambda /= 2.0;
                stale = 0;
            }
        }
        if norm == 0.0 {
            break; // The 1-arborescence is a tour: the bound is optimal.
        }
        let step = lambda * (target - value).max(1e-9 * target.abs()) / norm;
        for (p, &d) in pi.iter_mut().zip(&deg) {
            *p += step * (d - 1) as f64;
        }
        if lambda < 1e-6 {
            break;
        }
    }
    pi.copy_from_slice(&best_pi);
    Ascended { bound: best, steps }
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

    /// The dense path-growing version agrees with the recursive one on larger instances with
    /// ties and missing arcs (one workspace across calls of different sizes).
    #[test]
    fn dense_edmonds_matches_the_recursive_one() {
        let mut s = 987654321u64;
        let mut ws = Dense::default();
        for n in [7usize, 12, 30, 60, 120] {
            for round in 0..10 {
                let c: Vec<f64> = (0..n * n)
                    .map(|k| {
                        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                        let r = s >> 33;
                        if k % (n + 1) == 0 || (round % 2 == 1 && r.is_multiple_of(7)) {
                            f64::INFINITY
                        } else {
                            (r % 25) as f64
                        }
                    })
                    .collect();
                let root = round % n;
                let want = contract(n, root, &c, &mut u128::MAX.clone());
                let got = ws.solve(n, root, &c);
                match (want, got) {
                    (None, None) => {}
                    (Some((w, _)), Some((g, parent))) => {
                        assert!((w - g).abs() < 1e-9, "n={n} round={round}: {g} vs {w}");
                        assert_eq!(parent[root], root);
                        // An arborescence: every node reaches the root.
                        for v in 0..n {
                            let mut y = v;
                            for _ in 0..n {
                                y = parent[y];
                            }
                            assert_eq!(y, root, "n={n} round={round}: node {v} does not reach the root");
                        }
                        let sum: f64 = (0..n).filter(|&v| v != root).map(|v| c[parent[v] * n + v]).sum();
                        assert!((sum - g).abs() < 1e-9);
                    }
                    (w, g) => panic!("n={n} round={round}: existence differs: {:?} vs {:?}", w.map(|x| x.0), g.map(|x| x.0)),
                }
            }
        }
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

    /// The cheapest tour over the finite arcs of `c` (node 0 first, every order of the rest).
    fn brute_tour(n: usize, c: &[f64]) -> f64 {
        fn go(at: usize, left: &mut Vec<usize>, c: &[f64], n: usize, acc: f64, best: &mut f64) {
            if left.is_empty() {
                *best = best.min(acc + c[at * n]);
                return;
            }
            for k in 0..left.len() {
                let v = left.swap_remove(k);
                go(v, left, c, n, acc + c[at * n + v], best);
                left.push(v);
                let last = left.len() - 1;
                left.swap(k, last);
            }
        }
        let mut best = f64::INFINITY;
        go(0, &mut (1..n).collect(), c, n, 0.0, &mut best);
        best
    }

    /// From any multipliers, on matrices with forbidden arcs, the ascent's bound never exceeds
    /// the cheapest tour, and it stops at once when its first bound is already `enough`,
    /// leaving the multipliers where they were.
    #[test]
    fn ascent_bounds_the_cheapest_tour_from_any_start() {
        let mut s = 777u64;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            s >> 33
        };
        let mut rose = 0;
        for n in 3..=7 {
            for _ in 0..30 {
                let c: Vec<f64> =
                    (0..n * n).map(|k| if k % (n + 1) == 0 || next() % 5 == 0 { f64::INFINITY } else { (next() % 30) as f64 }).collect();
                let opt = brute_tour(n, &c);
                let wt = transposed(n, &c);
                let start: Vec<f64> = (0..n).map(|_| (next() % 11) as f64 - 5.0).collect();
                let mut pi = start.clone();
                let schedule = Schedule { lambda: 2.0, stale: 5, max_steps: 30 };
                let target = if opt.is_finite() { opt + 1.0 } else { 1e3 };
                let a = ascend(n, &wt, &mut pi, target, &schedule, f64::INFINITY, None, &mut Dense::default());
                assert!(a.bound <= opt + 1e-9, "n={n}: bound {} above the cheapest tour {opt}", a.bound);
                let mut again = start.clone();
                let first =
                    ascend(n, &wt, &mut again, target, &Schedule { max_steps: 1, ..schedule }, f64::INFINITY, None, &mut Dense::default());
                rose += (a.bound > first.bound + 1e-9) as u32;
                let mut still = start.clone();
                let b = ascend(n, &wt, &mut still, target, &schedule, f64::NEG_INFINITY, None, &mut Dense::default());
                assert_eq!((b.steps, &still), (1, &start));
                assert_eq!(b.bound.to_bits(), first.bound.to_bits());
            }
        }
        assert!(rose > 20, "the ascent raised its first bound in {rose} cases");
    }
}
