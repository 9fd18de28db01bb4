//! Branch and bound on the assignment bound (Carpaneto-Toth subtour branching).
//!
//! Each node solves the assignment problem with some arcs forced in and some forbidden. If the
//! assignment is one tour it is feasible; else the subtour with the fewest free arcs
//! `e_1..e_k` is broken into k children: child r forbids `e_r` and fixes `e_1..e_{r-1}`. A
//! child's assignment is the parent's re-solved after one forbidden arc: one O(n^2)
//! augmentation. Depth-first, cheapest child first, pruned against the best tour (started from
//! an ILS run), with integer rounding of the bound when every cost is integral. At the time
//! limit it returns the best tour and the smallest bound of the unexplored nodes. Before
//! branching, the Lagrangian 1-arborescence bound is tried: when it meets the best tour the
//! proof needs no tree at all.
//!
//! With [`NodeBound::Both`] (the default) every node that its assignment bound does not prune
//! also gets a few steps of the Lagrangian ascent, warm-started from its parent's multipliers
//! (the root's from its own ascent): on phase-space grids and on TSPLIB instances with a loose
//! assignment bound that bound is far stronger (2D N=12 time: 34.51 against 41.7065, the optimum
//! 41.7077). It runs only where the node's assignment bound is well below the root's
//! Lagrangian bound ([`ASCENT_GATE`]), and its steps are held to [`ASCENT_RATIO`] times the
//! assignment re-solves, so the search stays within a constant factor of the assignment search
//! alone.
//! Open paths are solved as tours through a zero-cost dummy node.

use super::{improve, Method, NodeBound, Options, SearchResult};
use crate::bound::arborescence::{self, ascend, lagrangian_ascent, Schedule};
use crate::bound::assignment::{cycles, Assignment};
use crate::bound::tour_matrix;
use crate::error::{Error, Result};
use crate::matrix::CostMatrix;
use crate::path::{self, Objective};
use std::time::Instant;

/// The Lagrangian ascent at a node: up to 10 steps from its parent's multipliers, long ones
/// (the Polyak target is the best tour, which is nearly always the optimum). Over ry48p,
/// ftv70, kro124p and the 2D N=8 and N=10 time grids, 10 steps beat 5, 15 and 30, and a first
/// factor of 2 beat 0.1, 0.5, 1 and 3 (2 threads, `bnb --time-limit 20`, 2026-12-17).
pub const NODE_SCHEDULE: Schedule = Schedule { lambda: 2.0, stale: 5, max_steps: 10 };

/// Ascent steps allowed per assignment re-solve (plus `ASCENT_BURST`): a node's ascent runs
/// only while the steps so far stay within this, so that the ascents cost at most a constant
/// factor of the assignment search. On ry48p, kro124p and the 2D grids 3 is as fast as no
/// cap (0.3 and 1 slower there).
pub const ASCENT_RATIO: f64 = 3.0;
/// Ascent steps allowed before any re-solve (the first nodes' ascents).
pub const ASCENT_BURST: f64 = 1000.0;

/// A node's ascent runs only where its assignment bound lies below the root's Lagrangian bound
/// by at least this many times the root's gap (best tour minus that bound). Where the
/// assignment bound is nearly as strong the ascent seldom prunes enough to pay for its steps:
/// on ftv170 (assignment bound 2631, Lagrangian 2713.7, optimum 2755) the search did not finish
/// in 60 s without this rule, with the ratio cap alone; with 1 it takes 25.7 s, as the
/// assignment bound alone does (with 0: 33.6 s), while kro124p, ry48p, ftv70 and the 2D grids
/// keep their times (with 3: kro124p 1.7 s and ry48p 0.67 s, against 1.1 s and 0.46 s).
pub const ASCENT_GATE: f64 = 1.0;

/// Largest instance accepted (the working matrix is N x N).
pub const MAX_N: usize = 5000;

struct Bb<'a> {
    n: usize,
    w: Vec<f64>,
    /// `w` by columns, as the arborescence reads it (kept beside `w` by `set` and `rollback`).
    wt: Vec<f64>,
    /// The arborescence's workspace.
    ws: arborescence::Dense,
    /// Ascent steps and assignment re-solves so far (the ascents' budget).
    steps: u64,
    resolves: u64,
    /// The root's Lagrangian bound (where a node's ascent is worth trying: `ASCENT_GATE`).
    root_lagr: f64,
    undo: Vec<(usize, f64)>,
    fixed: Vec<bool>,
    best: f64,
    best_succ: Option<Vec<usize>>,
    integral: bool,
    nodes: u64,
    opt: &'a Options,
    stopped: bool,
}

impl Bb<'_> {
    /// The smallest bound that closes a subtree: no tour in it can beat `best` (with integral
    /// costs a better tour costs at most `best - 1`). The one rule of `prunes` and of where a
    /// node's ascent may stop.
    fn enough(&self) -> f64 {
        if self.integral {
            self.best - 1.0 + 2e-6
        } else {
            self.best - 1e-9 * self.best.abs().max(1.0)
        }
    }

    /// Whether a subtree with bound `lb` can hold no tour better than `best`.
    fn prunes(&self, lb: f64) -> bool {
        lb >= self.enough()
    }

    fn set(&mut self, idx: usize, v: f64) {
        self.undo.push((idx, self.w[idx]));
        self.w[idx] = v;
        self.wt[(idx % self.n) * self.n + idx / self.n] = v;
    }

    /// Fixes `a -> b`: every other arc out of `a` or into `b` is forbidden.
    fn fix(&mut self, a: usize, b: usize) {
        let n = self.n;
        for x in 0..n {
            if x != b && self.w[a * n + x].is_finite() {
                self.set(a * n + x, f64::INFINITY);
            }
            if x != a && self.w[x * n + b].is_finite() {
                self.set(x * n + b, f64::INFINITY);
            }
        }
        self.fixed[a] = true;
    }

    fn rollback(&mut self, mark: usize) {
        while self.undo.len() > mark {
            let (i, v) = self.undo.pop().unwrap();
            self.w[i] = v;
            self.wt[(i % self.n) * self.n + i / self.n] = v;
        }
    }

    /// Explores the subtree of `ap` (bound `lb`; Lagrangian multipliers `pi` to start its
    /// ascent from, if any); returns the smallest bound left unexplored (infinity when the
    /// subtree is closed).
    fn explore(&mut self, ap: Assignment, lb: f64, mut pi: Option<Vec<f64>>) -> f64 {
        self.nodes += 1;
        if self.prunes(lb) {
            return f64::INFINITY;
        }
        if self.stopped || self.opt.stop.done() {
            self.stopped = true;
            return lb;
        }
        let succ = ap.successors();
        let cyc = cycles(&succ);
        if cyc.len() == 1 {
            self.best = lb;
            self.best_succ = Some(succ);
            return f64::INFINITY;
        }
        // The Lagrangian bound, within the ascents' budget.
        let mut lb = lb;
        let afford = self.steps as f64 <= ASCENT_RATIO * self.resolves as f64 + ASCENT_BURST;
        let weak = |bb: &Self| ap.cost(&bb.w) < bb.root_lagr - ASCENT_GATE * (bb.best - bb.root_lagr);
        if let Some(pi) = pi.as_mut().filter(|_| afford && weak(self)) {
            let a = ascend(self.n, &self.wt, pi, self.best, &NODE_SCHEDULE, self.enough(), None, &mut self.ws);
            self.steps += a.steps as u64;
            if self.prunes(a.bound) {
                return f64::INFINITY;
            }
            lb = lb.max(a.bound);
        }
        // The subtour with the fewest free (unfixed) arcs.
        let sub = cyc.iter().min_by_key(|c| c.iter().filter(|&&a| !self.fixed[a]).count()).unwrap();
        let free: Vec<usize> = sub.iter().copied().filter(|&a| !self.fixed[a]).collect();
        let mark = self.undo.len();
        let mut children: Vec<(f64, usize, Assignment)> = Vec::new();
        for (r, &a) in free.iter().enumerate() {
            // Child r: forbid free[r], fix free[..r] (already in this assignment).
            let m = self.undo.len();
            for &f in &free[..r] {
                self.fix(f, succ[f]);
            }
            let b = succ[a];
            self.set(a * self.n + b, f64::INFINITY);
            let mut child = ap.clone();
            self.resolves += 1;
            if child.forbid(a, b, &self.w) {
                let l = child.cost(&self.w);
                if !self.prunes(l) {
                    children.push((l, r, child));
                }
            }
            self.rollback(m);
            for &f in &free[..r] {
                self.fixed[f] = false;
            }
        }
        debug_assert_eq!(self.undo.len(), mark);
        children.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let mut pending = f64::INFINITY;
        for (l, r, child) in children {
            // A child's bound is at least its parent's.
            let l = l.max(lb);
            if self.stopped {
                pending = pending.min(l);
                continue;
            }
            let m = self.undo.len();
            for &f in &free[..r] {
                self.fix(f, succ[f]);
            }
            let a = free[r];
            self.set(a * self.n + succ[a], f64::INFINITY);
            let left = self.explore(child, l, pi.clone());
            pending = pending.min(left);
            self.rollback(m);
            for &f in &free[..r] {
                self.fixed[f] = false;
            }
        }
        pending
    }
}

/// Solves exactly (or to the time limit) by branch and bound.
pub fn solve(m: &CostMatrix, obj: Objective, opt: &Options) -> Result<SearchResult> {
    let t0 = Instant::now();
    let n = m.n();
    if n > MAX_N {
        return Err(Error::Refused(format!("bnb handles at most {MAX_N} nodes, the instance has {n}")));
    }
    if n <= 3 {
        return super::brute::solve(m, obj, opt);
    }
    // The tour matrix, its transpose and the arborescence's workspace live for the whole
    // search: refused up front rather than failing halfway.
    crate::bound::check_room("branch and bound", m, obj, opt.max_memory)?;
    // Upper bound from a short ILS run (bounded by kicks and by a tenth of the time limit).
    let mut hopt = opt.clone();
    hopt.iterations = Some(200 * n as u64);
    hopt.runs = Some(1);
    hopt.progress = false;
    let share = opt.time_limit.map_or(2.0, |t| (0.1 * t).min(2.0));
    hopt.stop = opt.stop.with_deadline(share);
    let heur = improve::solve(m, obj, Method::Ils, &hopt)?;
    let (big_n, w) = tour_matrix(m, obj);
    let integral = m.data().iter().all(|v| v.fract() == 0.0);
    let root = Assignment::solve(big_n, &w).ok_or_else(|| Error::Refused("no assignment exists".into()))?;
    let root_lb = root.cost(&w);
    // The Lagrangian bound often closes the gap on its own (it is within 0.01% on ftv33).
    let budget = std::time::Duration::from_secs_f64(opt.time_limit.map_or(5.0, |t| (0.2 * t).min(5.0)));
    let (ascent, pi) = lagrangian_ascent(big_n, &w, &root, Instant::now(), budget, arborescence::MAX_ITER);
    let lagr = ascent.bound;
    let mut bb = Bb {
        n: big_n,
        wt: arborescence::transposed(big_n, &w),
        ws: arborescence::Dense::default(),
        steps: 0,
        resolves: 0,
        root_lagr: lagr,
        w,
        undo: Vec::new(),
        fixed: vec![false; big_n],
        best: heur.cost,
        best_succ: None,
        integral,
        nodes: 0,
        opt,
        stopped: false,
    };
    let proven_by_bound = bb.prunes(lagr);
    let pi = (opt.node_bound == NodeBound::Both).then_some(pi);
    let left = if proven_by_bound { f64::INFINITY } else { bb.explore(root, root_lb.max(lagr), pi) };
    let order = match &bb.best_succ {
        Some(succ) => path::from_successors(succ, n, obj),
        None => heur.path.clone(),
    };
    let cost = path::cost(m, obj, &order);
    let lower = if left.is_finite() { left.min(cost) } else { cost };
    let mut r = SearchResult::basic("bnb", m, obj, cost, order, t0.elapsed().as_secs_f64());
    r.optimal = !bb.stopped;
    r.lower_bound = Some(if bb.stopped { lower.max(root_lb).max(lagr) } else { cost });
    r.interrupted = bb.stopped;
    r.evaluations = bb.nodes * (big_n as u64) * (big_n as u64);
    r.nodes = Some(bb.nodes);
    Ok(r)
}
