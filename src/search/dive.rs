//! A branch-and-bound dive over candidate arcs: the start that ILS takes where the assignment
//! bound is tight.
//!
//! The tree is [`branch_bound`](super::branch_bound)'s (Carpaneto-Toth subtour branching,
//! depth-first, cheapest child first), but every assignment is solved over a sparse graph:
//! each node's cheapest arcs by reduced cost out and in, plus the root assignment and a start
//! tour (so that one tour always exists). A child's re-solve is then a Dijkstra over a few
//! thousand arcs that stops at the one free column, instead of an O(n^2) scan of the dense
//! matrix: on 6D N=3 energy about 100 times more nodes per second, so the dive's first tours
//! (better starts than patching: the assignment's subtours are broken where it costs least)
//! come within the first tenth of a second. The restricted bounds prove nothing; the dive
//! only looks for tours.
//!
//! ```
//! use phasetsp::bound::assignment::Assignment;
//! use phasetsp::path::Objective;
//! use phasetsp::search::{dive, Stop};
//! let lim = dive::Limits { max_nodes: 100, short: false, max_work: u64::MAX, goal: f64::NEG_INFINITY };
//! // Two 2-cycles (0 1) and (2 3) are the assignment; the cheapest tour joins them.
//! let inf = f64::INFINITY;
//! #[rustfmt::skip]
//! let w = vec![inf, 1.0, 3.0, 9.0,
//!              1.0, inf, 9.0, 3.0,
//!              3.0, 9.0, inf, 1.0,
//!              9.0, 3.0, 1.0, inf];
//! let root = Assignment::solve(4, &w).unwrap();
//! // Start from the worst tour, 0 2 1 3 (cost 24); the dive finds 0 1 3 2 (cost 8).
//! let mut rng = phasetsp::search::task_rng(1, 0);
//! let start = [0, 2, 1, 3];
//! let cand = dive::Candidates::new(4, Objective::Tour, &w, &root, &start, 4);
//! let tour = cand.dives(&start, &lim, 1, &Stop::new(), &mut rng).unwrap();
//! let succ = phasetsp::path::to_successors(&tour, 4, Objective::Tour);
//! let cost: f64 = succ.iter().enumerate().map(|(i, &j)| w[i * 4 + j]).sum();
//! assert_eq!(cost, 8.0);
//! ```

use super::Stop;
use crate::bound::assignment::{cycles, Assignment};
use crate::path::{self, Objective};
use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

const NONE: u32 = u32::MAX;

/// An assignment over the candidate arcs, with duals: `c_ij - u_i - v_j >= 0` on every
/// allowed arc, 0 on assigned ones, so `cost = sum u + sum v`.
#[derive(Clone)]
struct SparseAp {
    col_of: Vec<u32>,
    row_of: Vec<u32>,
    u: Vec<f64>,
    v: Vec<f64>,
    cost: f64,
}

/// The candidate arcs (row lists of `(column, cost)`) and the branching rules in force.
struct Graph<'a> {
    adj: &'a [Vec<(u32, f64)>],
    fix_out: Vec<u32>,
    fix_in: Vec<u32>,
    ban: Vec<Vec<u32>>,
}

impl Graph<'_> {
    #[inline]
    fn allowed(&self, i: usize, j: u32) -> bool {
        (self.fix_out[i] == NONE || self.fix_out[i] == j)
            && (self.fix_in[j as usize] == NONE || self.fix_in[j as usize] == i as u32)
            && !self.ban[i].contains(&j)
    }
}

/// Dijkstra's scratch space, reused by every re-solve.
struct Scratch {
    dist: Vec<f64>,
    pred: Vec<u32>,
    done: Vec<bool>,
    touched: Vec<u32>,
    scanned: Vec<u32>,
    heap: BinaryHeap<Reverse<(u64, u32)>>,
    /// Arcs looked at so far (candidate arcs scanned, plus `n` per node for its copy of the
    /// assignment and its subtour scan): the dives' work in arc lookups.
    work: u64,
}

impl SparseAp {
    /// Re-solves after row `a` lost its column (its arc was banned): the shortest augmenting
    /// path in reduced costs from `a` to the one free column. False when none exists or when
    /// it would raise the cost by `limit` or more (the child could not beat the best tour).
    fn augment(&mut self, a: usize, g: &Graph<'_>, s: &mut Scratch, limit: f64) -> bool {
        // Distances are >= 0, so the bits of an f64 order like the number.
        let key = |d: f64| d.max(0.0).to_bits();
        let relax = |s: &mut Scratch, j: u32, d: f64, from: u32| {
            let ju = j as usize;
            if !s.done[ju] && d < s.dist[ju] {
                if s.dist[ju] == f64::INFINITY {
                    s.touched.push(j);
                }
                s.dist[ju] = d;
                s.pred[ju] = from;
                s.heap.push(Reverse((key(d), j)));
            }
        };
        s.work += g.adj[a].len() as u64;
        for &(j, c) in &g.adj[a] {
            if g.allowed(a, j) {
                relax(s, j, c - self.u[a] - self.v[j as usize], a as u32);
            }
        }
        let mut end = None;
        while let Some(Reverse((_, j))) = s.heap.pop() {
            let ju = j as usize;
            if s.done[ju] {
                continue;
            }
            if s.dist[ju] >= limit {
                break;
            }
            s.done[ju] = true;
            s.scanned.push(j);
            let i = self.row_of[ju];
            if i == NONE {
                end = Some(j);
                break;
            }
            let (i, d) = (i as usize, s.dist[ju]);
            s.work += g.adj[i].len() as u64;
            for &(k, c) in &g.adj[i] {
                if g.allowed(i, k) {
                    relax(s, k, d + c - self.u[i] - self.v[k as usize], i as u32);
                }
            }
        }
        let found = end.is_some();
        if let Some(t) = end {
            let big = s.dist[t as usize];
            // Potentials: every scanned column and the row it reached move by their slack to
            // `big` (keeps reduced costs >= 0 and the path tight), the start row by `big`.
            self.u[a] += big;
            for &j in &s.scanned {
                let (ju, d) = (j as usize, s.dist[j as usize]);
                self.v[ju] += d - big;
                if self.row_of[ju] != NONE {
                    self.u[self.row_of[ju] as usize] += big - d;
                }
            }
            self.cost += big;
            let mut j = t;
            loop {
                let i = s.pred[j as usize];
                let prev = self.col_of[i as usize];
                self.col_of[i as usize] = j;
                self.row_of[j as usize] = i;
                if i as usize == a {
                    break;
                }
                j = prev;
            }
        }
        for &j in &s.touched {
            s.dist[j as usize] = f64::INFINITY;
            s.done[j as usize] = false;
        }
        s.touched.clear();
        s.scanned.clear();
        s.heap.clear();
        found
    }
}

struct Dive<'a> {
    g: Graph<'a>,
    s: Scratch,
    /// Tour matrix, for the exact cost of a tour found.
    w: &'a [f64],
    n: usize,
    best: f64,
    best_succ: Option<Vec<usize>>,
    nodes: u64,
    lim: Limits,
    stop: &'a Stop,
    /// Node count at the first tour found (0: none yet).
    first: u64,
    /// Node limit of this dive: twice what the first successful dive took to its first tour.
    cap: u64,
    /// Random tie-breaks: subtour choice, order of children of equal bound.
    rng: &'a mut Xoshiro256PlusPlus,
}

impl Dive<'_> {
    /// Out of nodes or time, or at the goal; or past twice the nodes its first tour took: the
    /// dive's first tours are what it is for, and backtracking at the bottom of the tree rarely
    /// beats them.
    fn stopped(&self) -> bool {
        self.nodes >= self.lim.max_nodes.min(self.cap)
            || (self.lim.short && self.first > 0 && self.nodes >= 2 * self.first)
            || self.best <= self.lim.goal
            || self.stop.done()
    }

    fn explore(&mut self, ap: SparseAp) {
        self.nodes += 1;
        if ap.cost >= self.best || self.stopped() {
            return;
        }
        // The successor list and its subtours: n lookups' worth of work.
        self.s.work += self.n as u64;
        let succ: Vec<usize> = ap.col_of.iter().map(|&j| j as usize).collect();
        let cyc = cycles(&succ);
        if cyc.len() == 1 {
            let exact = walk_cost(self.w, self.n, &succ);
            if exact < self.best {
                if self.first == 0 {
                    self.first = self.nodes;
                }
                self.best = exact;
                self.best_succ = Some(succ);
            }
            return;
        }
        // The subtour with the fewest free (unfixed) arcs; child r bans its arc r and fixes
        // arcs 0..r (already in this assignment, so only the ban needs a re-solve).
        let count = |c: &Vec<usize>| c.iter().filter(|&&a| self.g.fix_out[a] == NONE).count();
        let fewest = cyc.iter().map(count).min().unwrap();
        let ties: Vec<&Vec<usize>> = cyc.iter().filter(|c| count(c) == fewest).collect();
        let sub = ties[self.rng.gen_range(0..ties.len())];
        let free: Vec<usize> = sub.iter().copied().filter(|&a| self.g.fix_out[a] == NONE).collect();
        let mut children = Vec::with_capacity(free.len());
        for (r, &a) in free.iter().enumerate() {
            self.enter(&free[..r], &succ, a);
            let mut child = ap.clone();
            child.row_of[succ[a]] = NONE;
            child.col_of[a] = NONE;
            if child.augment(a, &self.g, &mut self.s, self.best - ap.cost) && child.cost < self.best {
                children.push((child.cost, self.rng.gen::<u64>(), r, child));
            }
            self.leave(&free[..r], &succ, a);
        }
        children.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        for (_, _, r, child) in children {
            if self.stopped() {
                return;
            }
            let a = free[r];
            self.enter(&free[..r], &succ, a);
            self.explore(child);
            self.leave(&free[..r], &succ, a);
        }
    }

    fn enter(&mut self, fix: &[usize], succ: &[usize], ban: usize) {
        for &f in fix {
            self.g.fix_out[f] = succ[f] as u32;
            self.g.fix_in[succ[f]] = f as u32;
        }
        self.g.ban[ban].push(succ[ban] as u32);
    }

    fn leave(&mut self, fix: &[usize], succ: &[usize], ban: usize) {
        for &f in fix {
            self.g.fix_out[f] = NONE;
            self.g.fix_in[succ[f]] = NONE;
        }
        self.g.ban[ban].pop();
    }
}

/// Cost of the closed walk `succ` in the `big x big` matrix `w`.
fn walk_cost(w: &[f64], big: usize, succ: &[usize]) -> f64 {
    succ.iter().enumerate().map(|(i, &j)| w[i * big + j]).sum()
}

/// The sparse graph the dives run on, built once (O(n^2)) for every dive of every run: each
/// row's `k` cheapest arcs by reduced cost, each column's `k` cheapest, the root assignment's
/// arcs and the arcs of a start tour (so that one tour always exists).
pub struct Candidates<'a> {
    n: usize,
    obj: Objective,
    w: &'a [f64],
    root: &'a Assignment,
    adj: Vec<Vec<(u32, f64)>>,
}

impl<'a> Candidates<'a> {
    /// The candidates of the solved `root` of the tour matrix `w` (size `root.size()`: `n` real
    /// nodes and, for open paths, the dummy), with the arcs of `start` (an order of the real
    /// nodes).
    pub fn new(n: usize, obj: Objective, w: &'a [f64], root: &'a Assignment, start: &[u32], k: usize) -> Self {
        let big = root.size();
        let start = path::to_successors(start, n, obj);
        let (u, v) = root.duals();
        let rc = |i: usize, j: usize| w[i * big + j] - u[i] - v[j];
        let pick = |mut idx: Vec<u32>, key: &dyn Fn(usize) -> f64| {
            let cmp = |a: &u32, b: &u32| key(*a as usize).total_cmp(&key(*b as usize)).then(a.cmp(b));
            if k < idx.len() {
                idx.select_nth_unstable_by(k, cmp);
                idx.truncate(k);
            }
            idx
        };
        let mut rows: Vec<Vec<u32>> =
            (0..big).map(|i| pick((0..big as u32).filter(|&j| w[i * big + j as usize].is_finite()).collect(), &|j| rc(i, j))).collect();
        for j in 0..big {
            for i in pick((0..big as u32).filter(|&i| w[i as usize * big + j].is_finite()).collect(), &|i| rc(i, j)) {
                rows[i as usize].push(j as u32);
            }
        }
        for (i, &j) in root.successors().iter().enumerate().chain(start.iter().enumerate()) {
            rows[i].push(j as u32);
        }
        let adj = rows
            .into_iter()
            .enumerate()
            .map(|(i, mut r)| {
                r.sort_unstable();
                r.dedup();
                r.into_iter().map(|j| (j, w[i * big + j as usize])).collect()
            })
            .collect();
        Candidates { n, obj, w, root, adj }
    }

    /// Up to `count` dives, each within `lim` and all until `stop`: the cheapest tour met below
    /// the cost of `start` (a valid order of the real nodes), or `None`. Ties between subtours
    /// and between children of equal bound (many, on symmetric grids) are broken by `rng`, so
    /// each dive is different; each looks only for tours below the best so far.
    pub fn dives(&self, start: &[u32], lim: &Limits, count: usize, stop: &Stop, rng: &mut Xoshiro256PlusPlus) -> Option<Vec<u32>> {
        self.dives_counted(start, lim, count, stop, rng).0
    }

    /// [`Candidates::dives`], with the arc lookups the dives took; they stop (between dives)
    /// once those reach `lim.max_work`.
    pub fn dives_counted(
        &self,
        start: &[u32],
        lim: &Limits,
        count: usize,
        stop: &Stop,
        rng: &mut Xoshiro256PlusPlus,
    ) -> (Option<Vec<u32>>, u64) {
        let (n, obj, w, root) = (self.n, self.obj, self.w, self.root);
        let big = root.size();
        let upper = walk_cost(w, big, &path::to_successors(start, n, obj));
        let g = Graph { adj: &self.adj, fix_out: vec![NONE; big], fix_in: vec![NONE; big], ban: vec![Vec::new(); big] };
        let (u, v) = root.duals();
        let col_of: Vec<u32> = root.successors().iter().map(|&j| j as u32).collect();
        let mut row_of = vec![NONE; big];
        for (i, &j) in col_of.iter().enumerate() {
            row_of[j as usize] = i as u32;
        }
        let ap = SparseAp { cost: root.cost(w), col_of, row_of, u, v };
        let s = Scratch {
            dist: vec![f64::INFINITY; big],
            pred: vec![NONE; big],
            done: vec![false; big],
            touched: Vec::new(),
            scanned: Vec::new(),
            heap: BinaryHeap::new(),
            work: 0,
        };
        let mut d = Dive {
            g,
            s,
            w,
            n: big,
            best: upper - 1e-9 * upper.abs().max(1.0),
            best_succ: None,
            nodes: 0,
            lim: *lim,
            stop,
            first: 0,
            cap: u64::MAX,
            rng,
        };
        let mut hint = 0;
        for _ in 0..count {
            d.cap = if lim.short && hint > 0 { 2 * hint } else { u64::MAX };
            if stop.done() || d.s.work >= lim.max_work || d.best <= lim.goal {
                break;
            }
            d.nodes = 0;
            d.first = 0;
            // The root's copy of the assignment.
            d.s.work += big as u64;
            d.explore(ap.clone());
            if d.first > 0 && hint == 0 {
                hint = d.first;
            }
        }
        (d.best_succ.map(|s| path::from_successors(&s, n, obj)), d.s.work)
    }
}

/// How far a dive goes.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Nodes at most.
    pub max_nodes: u64,
    /// Stop at twice the nodes the first tour took: the dive's first tours are what it is for,
    /// and backtracking at the bottom of the tree rarely beats them.
    pub short: bool,
    /// Arc lookups after which no further dive starts (`u64::MAX`: no limit).
    pub max_work: u64,
    /// A tour at or below this cost ends the dives (`f64::NEG_INFINITY`: none), so that a
    /// search with a target spends no more of its time on them once they have reached it.
    pub goal: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bound::tour_matrix;
    use crate::matrix::CostMatrix;
    use rand::{Rng, SeedableRng};

    fn random(n: usize, seed: u64) -> CostMatrix {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        let data = (0..n * n).map(|k| if k / n == k % n { 0.0 } else { rng.gen_range(1..100) as f64 }).collect();
        CostMatrix::from_vec(n, data, crate::matrix::MatrixMeta::external("t")).unwrap()
    }

    /// With every arc a candidate and no node limit the dive is a complete branch and bound:
    /// it finds the brute-force optimum whenever the start is not already optimal.
    #[test]
    fn unrestricted_dive_is_exact() {
        for seed in 0..40 {
            let mut rng = crate::search::task_rng(seed, 1);
            let n = 7;
            let m = random(n, seed);
            for obj in [Objective::Path, Objective::Tour] {
                let (big, w) = tour_matrix(&m, obj);
                let root = Assignment::solve(big, &w).unwrap();
                let start: Vec<u32> = (0..n as u32).collect();
                let brute = crate::search::brute::solve(&m, obj, &Default::default()).unwrap();
                let cand = Candidates::new(n, obj, &w, &root, &start, big);
                let found = cand.dives(
                    &start,
                    &Limits { max_nodes: u64::MAX, short: false, max_work: u64::MAX, goal: f64::NEG_INFINITY },
                    1,
                    &Stop::new(),
                    &mut rng,
                );
                let best = found.as_ref().map_or(path::cost(&m, obj, &start), |p| path::cost(&m, obj, p));
                assert!((best - brute.cost).abs() < 1e-9, "seed {seed} {obj:?}: dive {best}, brute {}", brute.cost);
                if let Some(p) = found {
                    path::validate(&p, n).unwrap();
                }
            }
        }
    }

    /// A random 30-point path instance with its tour matrix and root assignment, and the
    /// reversed identity order as the start: what the restricted dives below search from.
    struct Case {
        m: CostMatrix,
        w: Vec<f64>,
        root: Assignment,
        start: Vec<u32>,
    }

    impl Case {
        const N: usize = 30;
        fn new(seed: u64) -> Case {
            let m = random(Case::N, seed);
            let (big, w) = tour_matrix(&m, Objective::Path);
            let root = Assignment::solve(big, &w).unwrap();
            Case { m, w, root, start: (0..Case::N as u32).rev().collect() }
        }
        /// Three candidates out and in per node.
        fn candidates(&self) -> Candidates<'_> {
            Candidates::new(Case::N, Objective::Path, &self.w, &self.root, &self.start, 3)
        }
    }

    /// Restricted to few candidates and few nodes, what it returns is still a valid order,
    /// cheaper than the start.
    #[test]
    fn restricted_dive_returns_valid_cheaper_orders() {
        for seed in 0..20 {
            let case = Case::new(seed);
            let (m, start, cand) = (&case.m, &case.start, case.candidates());
            let lim = Limits { max_nodes: 200, short: true, max_work: u64::MAX, goal: f64::NEG_INFINITY };
            if let Some(p) = cand.dives(start, &lim, 4, &Stop::new(), &mut crate::search::task_rng(seed, 0)) {
                path::validate(&p, Case::N).unwrap();
                assert!(path::cost(m, Objective::Path, &p) < path::cost(m, Objective::Path, start));
            }
        }
    }

    /// The dives count their work (at least `n` lookups a node), more dives more work, and a
    /// work cap stops them between dives: with a cap of one lookup only the first dive runs.
    #[test]
    fn dives_count_their_work_and_stop_at_the_cap() {
        let case = Case::new(4);
        let (start, cand) = (&case.start, case.candidates());
        let work = |count: usize, max_work: u64| {
            let lim = Limits { max_nodes: 200, short: false, max_work, goal: f64::NEG_INFINITY };
            cand.dives_counted(start, &lim, count, &Stop::new(), &mut crate::search::task_rng(4, 0)).1
        };
        let one = work(1, u64::MAX);
        assert!(one > Case::N as u64, "{one}");
        assert!(work(4, u64::MAX) > one);
        assert_eq!(work(4, 1), one);
    }

    /// A goal ends the dives at the first tour that reaches it: with the goal at what one dive
    /// finds, eight dives take no more work than that one and return a tour at the goal
    /// (without the goal, on some seeds, they go on to cheaper tours with more work); a goal
    /// the start already meets leaves the start, with no dive.
    #[test]
    fn dives_stop_at_the_goal() {
        let mut later_better = 0;
        for seed in 0..10 {
            let case = Case::new(seed);
            let (m, start, cand) = (&case.m, &case.start, case.candidates());
            let cost = |p: &[u32]| path::cost(m, Objective::Path, p);
            let dives = |count: usize, goal: f64| {
                let lim = Limits { max_nodes: 200, short: true, max_work: u64::MAX, goal };
                let (p, work) = cand.dives_counted(start, &lim, count, &Stop::new(), &mut crate::search::task_rng(seed, 0));
                (p.map(|p| cost(&p)), work)
            };
            let (Some(first), one) = dives(1, f64::NEG_INFINITY) else { continue };
            let (eight, more) = dives(8, f64::NEG_INFINITY);
            let (at_goal, work) = dives(8, first);
            assert!(at_goal.unwrap() <= first && work <= one, "seed {seed}: {work} against {one}");
            if eight.unwrap() < first {
                later_better += 1;
                assert!(more > one);
            }
            assert_eq!(dives(8, cost(start)), (None, 0), "seed {seed}");
        }
        assert!(later_better >= 3, "{later_better} seeds where the later dives find cheaper tours");
    }
}
