//! The shared state of improvement methods and their driver.
//!
//! Search state ([`Tour`]) is kept apart from the immutable problem (an [`ArcCost`]). An open
//! path is searched as a closed walk through a virtual zero-cost dummy node, so every move
//! works for both objectives. Moves evaluate to a delta without changing anything; `apply`
//! is separate, and debug builds check every applied delta against a full recompute.

use super::{ils, nearest, or_opt, sample, two_opt, Method, Options, RunStats, SearchResult, Start, Stop};
use crate::bound::assignment::Assignment;
use crate::error::Result;
use crate::matrix::CostMatrix;
use crate::path::{self, Objective};
use phasetsp_kernels::classed::Classed;
use phasetsp_kernels::delta::{self, Prefix};
use phasetsp_kernels::path_cost::{walk_cost, ArcCost, Dense, WithDummy};
use rayon::prelude::*;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// A move found by an evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Move {
    /// Reverse `w[i..=j]`.
    Reverse {
        /// First position.
        i: usize,
        /// Last position.
        j: usize,
    },
    /// Move `w[i..=j]` to after position `k`, reversed if `rev`.
    Segment {
        /// First position.
        i: usize,
        /// Last position.
        j: usize,
        /// Insert after this position.
        k: usize,
        /// Reverse the segment.
        rev: bool,
    },
    /// Exchange the points at positions `p < q`.
    Exchange {
        /// First position.
        p: usize,
        /// Second position.
        q: usize,
    },
    /// Reverse the order of the blocks `w[i+1..=j]`, `w[j+1..=k]`, `w[k+1..=l]`.
    Reorder {
        /// Cut after i.
        i: usize,
        /// Cut after j.
        j: usize,
        /// Cut after k.
        k: usize,
        /// Cut after l.
        l: usize,
    },
    /// Exchange `w[i+1..=j]` and `w[j+1..=k]`.
    Swap {
        /// Cut after i.
        i: usize,
        /// Cut after j.
        j: usize,
        /// Cut after k.
        k: usize,
    },
}

/// A closed walk `w` (`w[0] == w[len-1]` is the anchor: the dummy for open paths) with node
/// positions and prefix sums.
pub struct Tour<'a, C: ArcCost> {
    /// The costs.
    pub c: &'a C,
    /// The walk, length N + 1.
    pub w: Vec<u32>,
    /// `pos[v]` = index of `v` in `w` (the anchor: 0).
    pub pos: Vec<u32>,
    /// Forward/backward prefix sums.
    pub pre: Prefix,
    /// Current cost.
    pub cost: f64,
    eps: f64,
}

impl<C: ArcCost> Clone for Tour<'_, C> {
    fn clone(&self) -> Self {
        Tour { c: self.c, w: self.w.clone(), pos: self.pos.clone(), pre: self.pre.clone(), cost: self.cost, eps: self.eps }
    }
    /// Reuses the buffers (ILS copies tours every kick).
    fn clone_from(&mut self, o: &Self) {
        self.w.clone_from(&o.w);
        self.pos.clone_from(&o.pos);
        self.pre.fwd.clone_from(&o.pre.fwd);
        self.pre.bwd.clone_from(&o.pre.bwd);
        self.pre.arc.clone_from(&o.pre.arc);
        self.cost = o.cost;
    }
}

impl<'a, C: ArcCost> Tour<'a, C> {
    /// A walk through `order` (a permutation of `0..N`), closed back to `order[0]`.
    pub fn new(c: &'a C, order: &[u32], eps: f64) -> Self {
        Self::with_prefix(c, order, eps, Prefix::default())
    }
    /// The same walk keeping only its arc costs (no prefix sums): for move sets without
    /// reversals ([`MoveSet::reverses`]), where each repair then costs its own range only.
    pub fn arcs_only(c: &'a C, order: &[u32], eps: f64) -> Self {
        Self::with_prefix(c, order, eps, Prefix::arcs_only())
    }
    fn with_prefix(c: &'a C, order: &[u32], eps: f64, pre: Prefix) -> Self {
        let mut w = order.to_vec();
        w.push(order[0]);
        let mut t = Tour { c, pos: vec![0; order.len()], w, pre, cost: 0.0, eps };
        t.reindex(0, order.len() - 1);
        t.cost = walk_cost(c, &t.w);
        t
    }
    /// Improvement threshold (relative to the matrix scale).
    #[inline(always)]
    pub fn eps(&self) -> f64 {
        self.eps
    }
    /// Refreshes positions of `w[lo..=hi]` and the prefix sums (from `lo` on: nothing before it changed).
    pub fn reindex(&mut self, lo: usize, hi: usize) {
        let hi = hi.min(self.w.len() - 2);
        self.reposition(lo, hi);
        self.pre.update_range(self.c, &self.w, lo, hi);
    }
    /// Refreshes the positions of `w[lo..=hi]` only.
    fn reposition(&mut self, lo: usize, hi: usize) {
        for p in lo..=hi {
            self.pos[self.w[p] as usize] = p as u32;
        }
    }
    /// Exchanges the blocks `w[i+1..=j]` and `w[j+1..=k]` (`A B C D -> A C B D`), refreshing
    /// positions and prefix sums; the cost is the caller's (it knows the delta).
    pub fn exchange_blocks(&mut self, i: usize, j: usize, k: usize) {
        self.w[i + 1..=k].rotate_left(j - i);
        if self.pre.has_sums() {
            return self.reindex(i + 1, k);
        }
        self.reposition(i + 1, k);
        self.pre.exchange_blocks(self.c, &self.w, i, j, k);
    }
    /// Puts the blocks `w[i+1..=j]`, `w[j+1..=k]` and `w[k+1..=l]` in reverse order (`A X Y Z B
    /// -> A Z Y X B`), refreshing positions and prefix sums, in one pass rather than as two
    /// block exchanges; the cost is the caller's.
    pub fn reorder_blocks(&mut self, i: usize, j: usize, k: usize, l: usize) {
        delta::reverse_block_order(&mut self.w[i + 1..=l], j - i, k - j);
        if self.pre.has_sums() {
            return self.reindex(i + 1, l);
        }
        self.reposition(i + 1, l);
        self.pre.reorder_blocks(self.c, &self.w, i, j, k, l);
    }
    /// Exchanges the points at positions `p < q`, refreshing positions and prefix sums.
    pub fn exchange_points(&mut self, p: usize, q: usize) {
        self.w.swap(p, q);
        if self.pre.has_sums() {
            return self.reindex(p, q);
        }
        self.reposition(p, p);
        self.reposition(q, q);
        self.pre.exchange_points(self.c, &self.w, p, q);
    }
    /// Delta of a move.
    pub fn delta(&self, m: Move) -> f64 {
        match m {
            Move::Reverse { i, j } => delta::two_opt(self.c, &self.w, &self.pre, i, j),
            Move::Segment { i, j, k, rev } => delta::or_opt(self.c, &self.w, &self.pre, i, j, k, rev),
            Move::Swap { i, j, k } => delta::swap_segments(self.c, &self.w, &self.pre, i, j, k),
            Move::Exchange { p, q } => delta::exchange(self.c, &self.w, &self.pre, p, q),
            Move::Reorder { i, j, k, l } => delta::three_blocks(self.c, &self.w, &self.pre, i, j, k, l),
        }
    }
    /// Applies a move whose delta is `d`; pushes the nodes it touched onto `touched`.
    pub fn apply(&mut self, m: Move, d: f64, touched: &mut Vec<u32>) {
        // The cut ends, read before the move changes the walk.
        let ends = |w: &[u32], ps: &[usize], touched: &mut Vec<u32>| touched.extend(ps.iter().map(|&p| w[p]));
        match m {
            Move::Reverse { i, j } => ends(&self.w, &[i - 1, i, j, j + 1], touched),
            Move::Segment { i, j, k, .. } => ends(&self.w, &[i - 1, i, j, j + 1, k, k + 1], touched),
            Move::Swap { i, j, k } => ends(&self.w, &[i, i + 1, j, j + 1, k, k + 1], touched),
            Move::Exchange { p, q } => ends(&self.w, &[p - 1, p, p + 1, q - 1, q, q + 1], touched),
            Move::Reorder { i, j, k, l } => ends(&self.w, &[i, i + 1, j, j + 1, k, k + 1, l, l + 1], touched),
        }
        match m {
            Move::Reverse { i, j } => two_opt::apply(self, i, j),
            Move::Segment { i, j, k, rev } => or_opt::apply(self, i, j, k, rev),
            Move::Swap { i, j, k } => self.exchange_blocks(i, j, k),
            Move::Exchange { p, q } => self.exchange_points(p, q),
            Move::Reorder { i, j, k, l } => self.reorder_blocks(i, j, k, l),
        }
        self.cost += d;
        debug_assert!(
            (walk_cost(self.c, &self.w) - self.cost).abs() <= 1e-6 * self.cost.abs().max(1.0),
            "applied delta disagrees with recompute"
        );
    }
    /// The order with the anchor removed (open path) or rotated to start at the anchor (tour).
    pub fn order(&self) -> Vec<u32> {
        self.w[..self.w.len() - 1].to_vec()
    }
}

/// Out- and in-neighbour lists (K cheapest successors / predecessors of every node).
pub struct Neighbours {
    /// `out[a]`: cheapest `a -> x`. Private, like `ins`: the cost arrays beside them must stay
    /// aligned, which only the constructors do.
    out: Vec<Vec<u32>>,
    /// `ins[b]`: cheapest `x -> b`.
    ins: Vec<Vec<u32>>,
    /// Evaluate only candidates whose first new arc is cheaper than the arc it replaces (the
    /// positive-gain rule of Lin-Kernighan): about 1.5x more kicks per second. It pays where the
    /// assignment bound is loose (6D N=3 time: 699.06 against 699.37 at 1 s, mean of 8 seeds) and
    /// costs where it is tight and the reduced-cost lists are to be trusted whole (energy:
    /// 2176.18 against 2175.83), so it is set only with the loose-bound lists.
    pub prune: bool,
    /// `out_c[a][x]` is the cost of `a -> out[a][x]`, `ins_c[b][x]` that of `ins[b][x] -> b`:
    /// read beside the lists, the segment exchange's two candidate arcs cost no matrix lookup
    /// (6D N=3 time, 2 threads, 60,000 kicks, seeds 1-6: 0.95-0.97 s against 1.12-1.15 s, the
    /// same paths). Every constructor fills them, so they cannot drift from the lists.
    out_c: Vec<Vec<f64>>,
    ins_c: Vec<Vec<f64>>,
    /// Every list is ordered by cost ([`Neighbours::by_cost`]): with `prune`, the segment
    /// exchange stops at the first out-candidate that costs no less than the arc it replaces.
    sorted: bool,
}

impl Neighbours {
    /// The out-candidates of `a` (successors `a -> x`).
    #[inline(always)]
    pub fn out(&self, a: u32) -> &[u32] {
        &self.out[a as usize]
    }
    /// The in-candidates of `b` (predecessors `x -> b`).
    #[inline(always)]
    pub fn ins(&self, b: u32) -> &[u32] {
        &self.ins[b as usize]
    }
    /// Stores every listed arc's cost beside it.
    fn priced<C: ArcCost>(mut self, c: &C) -> Neighbours {
        self.out_c = self.out.iter().enumerate().map(|(a, l)| l.iter().map(|&x| c.c(a, x as usize)).collect()).collect();
        self.ins_c = self.ins.iter().enumerate().map(|(b, l)| l.iter().map(|&x| c.c(x as usize, b)).collect()).collect();
        self
    }
    /// Builds K-lists by cost (parallel over nodes).
    pub fn new<C: ArcCost>(c: &C, k: usize) -> Neighbours {
        Self::by_key(c.len(), k, |i, row| c.row(i, row)).priced(c)
    }

    /// Builds K-lists by the assignment problem's reduced costs `c_ij - u_i - v_j`: arcs that
    /// the assignment bound finds cheap relative to their endpoints come first (the asymmetric
    /// analogue of LKH's alpha-nearness).
    pub fn reduced<C: ArcCost>(c: &C, k: usize, u: &[f64], v: &[f64]) -> Neighbours {
        Self::by_key(c.len(), k, |i, row| {
            c.row(i, row);
            row.iter_mut().zip(v).for_each(|(r, vj)| *r = *r - u[i] - vj);
        })
        .priced(c)
    }

    /// Plain-cost K-lists completed by ties: every arc that costs no more than the list's `k`-th
    /// cheapest, up to `cap` per list (by cost, then index).
    pub fn tied<C: ArcCost>(c: &C, k: usize, cap: usize) -> Neighbours {
        let mut nb = Self::new(c, cap.max(k));
        for (v, list) in nb.out.iter_mut().enumerate() {
            if let Some(&kth) = list.get(k.max(1) - 1) {
                let lim = c.c(v, kth as usize);
                list.retain(|&x| c.c(v, x as usize) <= lim);
            }
        }
        for (v, list) in nb.ins.iter_mut().enumerate() {
            if let Some(&kth) = list.get(k.max(1) - 1) {
                let lim = c.c(kth as usize, v);
                list.retain(|&x| c.c(x as usize, v) <= lim);
            }
        }
        nb.priced(c)
    }

    /// The out-candidates of `v` with their arc costs; with `prune` only those cheaper than
    /// `cut`, and on lists ordered by cost the loop stops at the first that is not.
    fn out_below(&self, v: u32, cut: f64) -> impl Iterator<Item = (u32, f64)> + '_ {
        Self::below(&self.out[v as usize], &self.out_c[v as usize], cut, self.prune, self.sorted)
    }
    /// The same for the in-candidates of `v`.
    fn ins_below(&self, v: u32, cut: f64) -> impl Iterator<Item = (u32, f64)> + '_ {
        Self::below(&self.ins[v as usize], &self.ins_c[v as usize], cut, self.prune, self.sorted)
    }
    fn below<'a>(list: &'a [u32], costs: &'a [f64], cut: f64, prune: bool, sorted: bool) -> impl Iterator<Item = (u32, f64)> + 'a {
        let gains = move |&(_, c): &(u32, f64)| !prune || c < cut;
        list.iter().copied().zip(costs.iter().copied()).take_while(move |e| !sorted || gains(e)).filter(gains)
    }

    /// Orders every list by cost, equal costs in their order here. Gain-pruned searches then
    /// cut each candidate loop short ([`Neighbours::prune`]); the moves they evaluate are the
    /// same, only in another order, so equal gains may pick another move.
    pub fn by_cost(mut self) -> Neighbours {
        let lists = self.out.iter_mut().zip(&mut self.out_c).chain(self.ins.iter_mut().zip(&mut self.ins_c));
        for (list, costs) in lists {
            let mut both: Vec<(f64, u32)> = costs.iter().copied().zip(list.iter().copied()).collect();
            both.sort_by(|a, b| a.0.total_cmp(&b.0));
            (*costs, *list) = both.into_iter().unzip();
        }
        self.sorted = true;
        self
    }

    /// Appends `o`'s entries missing from each list (with their costs).
    pub fn union(mut self, o: Neighbours) -> Neighbours {
        self.sorted = false;
        let mine = self.out.iter_mut().zip(&mut self.out_c).chain(self.ins.iter_mut().zip(&mut self.ins_c));
        let theirs = o.out.into_iter().zip(o.out_c).chain(o.ins.into_iter().zip(o.ins_c));
        for ((list, costs), (xs, xc)) in mine.zip(theirs) {
            for (x, cx) in xs.into_iter().zip(xc) {
                if !list.contains(&x) {
                    list.push(x);
                    costs.push(cx);
                }
            }
        }
        self
    }

    /// The k smallest keys of every row (out) and every column (in), by key then index, from
    /// one pass over the rows that `fill(i, row)` writes: each row is read once and in order
    /// (6D N=4 time on one thread, reduced and plain lists: about 0.14 s, against 0.48 s with
    /// the in-lists read down the columns). Parallel over blocks of rows whose column lists
    /// merge into exactly the sequential ones, so the lists do not depend on the thread count.
    fn by_key<F: Fn(usize, &mut [f64]) + Sync>(n: usize, k: usize, fill: F) -> Neighbours {
        use phasetsp_kernels::nearest::{smallest_k, ColumnsK};
        let k = k.min(n.saturating_sub(1));
        // Per block: its rows' out-lists, its column lists, and a row and a top-k buffer.
        struct Block {
            out: Vec<Vec<u32>>,
            cols: ColumnsK,
            row: Vec<f64>,
            top: Vec<(f64, u32)>,
        }
        let Block { out, cols, .. } = crate::matrix::row_blocks::fold_row_blocks(
            n,
            || Block { out: Vec::new(), cols: ColumnsK::new(n, k), row: vec![0.0; n], top: Vec::with_capacity(k + 1) },
            |b: &mut Block, i| {
                fill(i, &mut b.row);
                smallest_k(&b.row, k, i, &mut b.top);
                b.cols.push_row(i as u32, &b.row, i);
                b.out.push(b.top.iter().map(|&(_, x)| x).collect());
            },
            |a, b| {
                a.out.extend(b.out);
                a.cols.merge(&b.cols);
            },
        );
        let ins = (0..n).map(|j| cols.column(j).iter().map(|&(_, x)| x).collect()).collect();
        Neighbours { out, ins, prune: false, out_c: Vec::new(), ins_c: Vec::new(), sorted: false }
    }
}

/// Which moves a local search uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoveSet {
    /// Segment reversal.
    pub two_opt: bool,
    /// Segment insertion (1-3 points, either orientation).
    pub or_opt: bool,
    /// Orientation-preserving segment exchange (3-opt "or3opt") and point exchange.
    pub swap: bool,
    /// Three-block reversal (`A X Y Z B -> A Z Y X B`, the asymmetric double bridge) with one
    /// of its two head swaps short: at most [`REORDER_SPAN`] positions long, or across a run of
    /// cheaper arcs next to a node's arc ([`eval_reorder`]).
    pub reorder: bool,
    /// How much the long head swap of a three-block reversal found from one of its own cuts
    /// may lose (and its arc out of the node cost more than the arc it replaces), for a short
    /// partner beside its far cut to make up: part (2) of [`eval_reorder`]. 0 in the constants;
    /// ILS sets it to the largest short swap gain in its walk ([`crate::search::ils`]).
    pub reorder_slack: f64,
    /// Evaluate the reversal at a node only where the segment and point exchanges find no
    /// improving move there. The node is looked at again after the move it gets, so a local
    /// optimum still admits no reversal; the repair takes the cheaper moves first and skips
    /// the reversal's search for them (the costliest: 56% of ILS's time on 6D N=3 time). Set
    /// on plateau instances ([`MoveSet::PLATEAU`]): there kicks are 15% faster and, at 1 s (2
    /// threads, interleaved seed by seed with the build before), 222 of 256 seeds (1665-1920)
    /// reach 697.957 against 183, and 212 against 176 (seeds 1409-1664).
    ///
    /// Within the reversal's search the same rule puts its short head swaps first: the long
    /// swaps through the node (part (2) of [`eval_reorder`]) are searched only where the short
    /// swaps through it (part (1)) find no improving reversal. Kicks are about 5% faster, and
    /// at 1 s (6D N=3 time, 2 threads, interleaved seed by seed with the build before) 756 of
    /// 896 seeds (2329-2968 and 3225-3480) reach 697.957 against 714.
    pub reorder_last: bool,
}

impl MoveSet {
    /// Whether some move reverses a segment (and so needs the prefix sums).
    pub fn reverses(&self) -> bool {
        self.two_opt || self.or_opt
    }
    /// No move: the base of the others, each naming the moves it turns on.
    pub const NONE: MoveSet =
        MoveSet { two_opt: false, or_opt: false, swap: false, reorder: false, reorder_slack: 0.0, reorder_last: false };
    /// Every move.
    pub const ALL: MoveSet = MoveSet { two_opt: true, or_opt: true, swap: true, reorder: true, ..MoveSet::NONE };
    /// ILS's moves on plateau instances: segment and point exchange and the three-block reversal,
    /// no Or-opt or 2-opt. Or-opt's unreversed
    /// insertions are segment exchanges (found from the exchange's cuts) and took 43% of the
    /// evaluation time: without it ILS makes about twice the kicks per second (6D N=3 time, 2
    /// threads, seeds 1-48: 698.67 at 1 s against 698.83). Reversals rarely pay where the
    /// reversed arcs cost differently (phase space: a reversed trajectory runs with negated
    /// velocities), and without them the tour keeps no prefix sums ([`Tour::arcs_only`]):
    /// seeds 1-40 at 1 s, 698.51 against 698.74 with 2-opt; seeds 1-8 at 10 s, 697.97 against
    /// 698.03. Not everywhere: on 6D N=4 time at 10 s Or-opt's reversed insertions count
    /// (seeds 1-4: 2946.54, 2946.05, 2946.40, 2946.54 without it, against 2946.05, 2946.05,
    /// 2946.10, 2946.05), while TSPLIB instances and 6D N=3 energy stay optimal at 1 s either way.
    /// The reversal comes last at each node ([`MoveSet::reorder_last`]); on 6D N=4 time (no
    /// plateau instance: all moves) that was worse at 1 s (seeds 1-4: 2946.68 against 2946.19).
    pub const PLATEAU: MoveSet = MoveSet { swap: true, reorder: true, reorder_last: true, ..MoveSet::NONE };
}

/// Best improving segment exchange `A B C D -> A C B D` (cuts after positions `i < j < k`)
/// in which node `a` ends one of the three cut arcs. The other cuts come from neighbour lists:
/// each new arc (`w_i -> w_{j+1}`, `w_k -> w_{i+1}`, `w_j -> w_{k+1}`) must join near nodes.
fn eval_swap<C: ArcCost>(t: &Tour<'_, C>, a: u32, nb: &Neighbours) -> Option<(f64, Move)> {
    let p = t.pos[a as usize] as usize;
    let last = t.w.len() - 2;
    if p > last {
        return None;
    }
    let mut best: Option<(f64, Move)> = None;
    // g = c(w_i, w_j+1) + c(w_k, w_i+1) + c(w_j, w_k+1) - cuts, summed in swap_segments' order.
    let mut try_move = |i: usize, j: usize, k: usize, c1: f64, c2: f64, c3: f64| {
        if j < k && k <= last {
            let g = c1 + c2 + c3 - t.pre.arc[i] - t.pre.arc[j] - t.pre.arc[k];
            debug_assert_eq!(g, delta::swap_segments(t.c, &t.w, &t.pre, i, j, k));
            if g < -t.eps() && best.is_none_or(|(x, _)| g < x) {
                best = Some((g, Move::Swap { i, j, k }));
            }
        }
    };
    let pos = |v: u32| t.pos[v as usize] as usize;
    // a = w_i: new arcs a -> w_{j+1} (out-list of a) and w_k -> w_{i+1} (in-list of w_{i+1}).
    let i = p;
    // With `nb.prune` each case keeps only first arcs that gain (c(new) < c(removed)) and
    // second arcs that keep the partial gain positive (Lin-Kernighan's rule). The three cases
    // visit the cuts' gains in the same cyclic order, each starting at another cut, and a
    // cyclic sequence with a positive sum has a rotation whose partial sums are all positive:
    // one of the cases finds every improving exchange.
    let cost = |x: u32, y: u32| t.c.c(x as usize, y as usize);
    if i < last {
        let b = t.w[i + 1];
        let cut = t.pre.arc[i];
        for (e, cae) in nb.out_below(a, cut) {
            let pe = pos(e);
            if pe < i + 2 {
                continue;
            }
            let g1 = cut - cae;
            for (&f, &cfb) in nb.ins[b as usize].iter().zip(&nb.ins_c[b as usize]) {
                let pf = pos(f);
                // Three in four candidates lie on the wrong side: checked before any cost.
                if pf < pe || pf > last {
                    continue;
                }
                if nb.prune && g1 + t.pre.arc[pf] - cfb <= 0.0 {
                    continue;
                }
                let j = pe - 1;
                try_move(i, j, pf, cae, cfb, cost(t.w[j], t.w[pf + 1]));
            }
        }
    }
    // a = w_j: new arcs a -> w_{k+1} (out-list of a) and w_i -> w_{j+1} (in-list of w_{j+1}).
    let j = p;
    if j >= 1 && j < last {
        let e = t.w[j + 1];
        let cut = t.pre.arc[j];
        for (g, cag) in nb.out_below(a, cut) {
            let pg = pos(g);
            if pg < j + 2 {
                continue;
            }
            let g1 = cut - cag;
            for (&x, &cxe) in nb.ins[e as usize].iter().zip(&nb.ins_c[e as usize]) {
                let px = pos(x);
                if px >= j {
                    continue;
                }
                if nb.prune && g1 + t.pre.arc[px] - cxe <= 0.0 {
                    continue;
                }
                let k = pg - 1;
                try_move(px, j, k, cxe, cost(t.w[k], t.w[px + 1]), cag);
            }
        }
    }
    // a = w_k: new arcs a -> w_{i+1} (out-list of a) and w_j -> w_{k+1} (in-list of w_{k+1}).
    let k = p;
    if k >= 2 {
        let g = t.w[k + 1];
        let cut = t.pre.arc[k];
        for (b, cab) in nb.out_below(a, cut) {
            let pb = pos(b);
            if pb == 0 || pb > k {
                continue;
            }
            let g1 = cut - cab;
            for (&d, &cdg) in nb.ins[g as usize].iter().zip(&nb.ins_c[g as usize]) {
                let pd = pos(d);
                if pd < pb || pd >= k {
                    continue;
                }
                if nb.prune && g1 + t.pre.arc[pd] - cdg <= 0.0 {
                    continue;
                }
                let i = pb - 1;
                try_move(i, pd, k, cost(t.w[i], t.w[pd + 1]), cab, cdg);
            }
        }
    }
    best
}

/// Best improving exchange of `a` with a point `y` that should follow `a`'s predecessor
/// (from its out-list) or precede `a`'s successor (from its in-list).
///
/// On gain-pruned lists ordered by cost ([`Neighbours::by_cost`]) the candidates come from a
/// gain rule instead. Exchanging `a` and a non-adjacent `y` replaces two pairs of arcs: into
/// `a` and `y` (`p(a) -> a`, `p(y) -> y` by `p(a) -> y`, `p(y) -> a`) and out of them (`a -> s(a)`,
/// `y -> s(y)` by `y -> s(a)`, `a -> s(y)`). An improving exchange gains on one pair, so one
/// of its new arcs costs less than the arc it replaces in that pair. The candidates are those
/// `y`: cheaper successors of `p(a)` and predecessors of `s(a)` (each list read only up to its
/// first arc no cheaper than `a`'s), and the neighbours of the listed `x -> a` and `a -> z` that
/// cost less than `x -> s(x)` and `p(z) -> z` (`y = s(x)`, `y = p(z)`). So every improving
/// exchange with its four new arcs listed is found, and fewer than half the lists are read: on
/// 6D N=3 time (2 threads) kicks are about 13% faster (60,000 kicks, seeds 1-6: 0.74-0.87 s
/// against 0.86-1.11 s), and the mean is lower, 698.164 against 698.189 at 1 s (seeds 1-48,
/// 101-148, 201-248) and 697.705 against 697.821 at 10 s (seeds 1-8, every one at or below
/// 697.957 against 7 of 8).
fn eval_exchange<C: ArcCost>(t: &Tour<'_, C>, a: u32, nb: &Neighbours) -> Option<(f64, Move)> {
    let pa = t.pos[a as usize] as usize;
    let last = t.w.len() - 2;
    if pa == 0 || pa > last {
        return None;
    }
    let mut best: Option<(f64, Move)> = None;
    let (pred, succ) = (t.w[pa - 1], t.w[pa + 1]);
    let mut consider = |py: usize| {
        if py == 0 || py > last || py == pa {
            return;
        }
        let (p, q) = (pa.min(py), pa.max(py));
        let g = delta::exchange(t.c, &t.w, &t.pre, p, q);
        if g < -t.eps() && best.is_none_or(|(x, _)| g < x) {
            best = Some((g, Move::Exchange { p, q }));
        }
    };
    let pos = |v: u32| t.pos[v as usize] as usize;
    if !(nb.sorted && nb.prune) {
        for &y in nb.out[pred as usize].iter().chain(&nb.ins[succ as usize]) {
            consider(pos(y));
        }
        return best;
    }
    for (y, _) in nb.out_below(pred, t.pre.arc[pa - 1]).chain(nb.ins_below(succ, t.pre.arc[pa])) {
        consider(pos(y));
    }
    for (&x, &cx) in nb.ins[a as usize].iter().zip(&nb.ins_c[a as usize]) {
        let px = pos(x);
        if px <= last && cx < t.pre.arc[px] {
            consider(px + 1);
        }
    }
    for (&z, &cz) in nb.out[a as usize].iter().zip(&nb.out_c[a as usize]) {
        // The anchor (position 0) also closes the walk, after position `last`.
        let pz = match pos(z) {
            0 => last + 1,
            p => p,
        };
        if cz < t.pre.arc[pz - 1] {
            consider(pz - 1);
        }
    }
    best
}

/// Longest short head swap of a three-block reversal ([`eval_reorder`]), in positions. On 6D
/// N=3 time at 1 s (2 threads, seeds 1-32) the mean best is 698.004 with 6, against 698.166
/// without the move, 698.249 with 4, 698.014 with 8 and 698.051 with 10; at 4 every kick
/// pays for the move while it finds too few of the reversals that pay.
pub const REORDER_SPAN: usize = 6;

/// Farthest the run swap of [`eval_reorder`] looks for the end of a run: on 6D time the
/// stretches of cheap arcs cover up to 54 points. With it (and `REORDER_SPAN` 6), 6D N=3 time at
/// 1 s (2 threads): mean 697.927 over seeds 1-32, 19 runs at or below 697.957, against 697.990
/// and 12 without; with 20: 697.947 (seeds 1-32) and 697.945 (seeds 33-64, against 697.991).
pub const REORDER_RUN: usize = 60;

/// Best improving three-block reversal (`A X Y Z B -> A Z Y X B`, cuts after `i < j < k < l`,
/// [`delta::three_blocks`]) in which node `a` ends a cut arc and one of the two head swaps (of
/// the arcs at `i` and `k`, and at `j` and `l`) is short: at most `span` positions, or across a
/// run of cheaper arcs next to `a`'s.
///
/// An improving reversal gains on one of its two head swaps. (1) Every short swap through `a`
/// that gains is tried (and the swaps of `a`'s arc with the nearest arcs at least as dear
/// before and after it, across the runs of cheaper arcs between: on 6D time those runs are
/// the stretches of 0.79 and 1.0 inside a component, up to 54 points long), with each long
/// partner whose new arc out of the inside cut `w_r`
/// (from `w_r`'s out-list) keeps the partial gain positive. (2) Every long swap through `a`
/// that loses less than `slack` as a whole, and whose first arc (out-list of `a`) costs less
/// than the arc it replaces plus `slack`, is tried with every short partner across one of its
/// cuts. These are the non-sequential moves that the segment exchange cannot reach by
/// improving steps, and that ILS otherwise finds only when a kick happens to make one: on 6D
/// N=3 time most late improvements were such reversals.
///
/// With `slack` 0, (2) finds only reversals whose long swap gains. A reversal whose short swap
/// gains and whose long swap loses less is then found only from the short swap's nodes; but
/// such short swaps wait in the walk for a partner, which appears where the walk drifts, far
/// from them, so that a kick must happen to touch them within the few kicks before the partner
/// drifts away again. With `slack` the largest short swap gain in the walk, the repair finds
/// them from the partner's end as soon as it appears: on 6D N=3 time at 1 s (2 threads, run
/// interleaved seed by seed with the build before) 88 of 128 seeds at or below 697.957 against
/// 62 (seeds 321-448), mean 697.887 against 697.947, though kicks are 10-30% slower.
///
/// With `short_first` (2) is searched only where (1) finds no improving reversal: see
/// [`MoveSet::reorder_last`].
fn eval_reorder<C: ArcCost>(t: &Tour<'_, C>, a: u32, nb: &Neighbours, span: usize, slack: f64, short_first: bool) -> Option<(f64, Move)> {
    let pa = t.pos[a as usize] as usize;
    let last = t.w.len() - 2;
    if pa > last || span < 2 {
        return None;
    }
    let hs = |x: usize, y: usize| delta::head_swap_gain(t.c, &t.w, &t.pre, x, y);
    let arc = &t.pre.arc;
    let mut best: Option<(f64, Move)> = None;
    // Keeps gain g of the swaps (x, y) and (p, q) (interleaved) if it is the best so far.
    let offer = |best: &mut Option<(f64, Move)>, g: f64, x: usize, y: usize, p: usize, q: usize| {
        if g > t.eps() && best.is_none_or(|(b, _)| -g < b) {
            let mut c = [x, y, p, q];
            c.sort_unstable();
            let [i, j, k, l] = c;
            debug_assert!(i < j && j < k && k < l && l <= last);
            debug_assert!((g + delta::three_blocks(t.c, &t.w, &t.pre, i, j, k, l)).abs() <= 1e-9 * g.abs().max(1.0));
            *best = Some((-g, Move::Reorder { i, j, k, l }));
        }
    };
    // The cut before `v`: its arc in (the anchor's is the walk's last arc).
    let before = |v: u32| match t.pos[v as usize] as usize {
        0 => last,
        p => p - 1,
    };
    // (1) Short swaps (p, q) through a: a = w_q, then a = w_p; then the swaps across the runs of
    // cheaper arcs before and after a's arc (to the nearest arc at least as dear, up to
    // `REORDER_RUN` positions away), where those are longer than `span`.
    let dear = |p: &usize| arc[*p] >= arc[pa];
    let after = (pa + 1..=(pa + REORDER_RUN).min(last)).find(dear).filter(|&q| q > pa + span).map(|q| (pa, q));
    let before_a = (pa.saturating_sub(REORDER_RUN)..pa).rev().find(dear).filter(|&p| p + span < pa).map(|p| (p, pa));
    let shorts = (pa.saturating_sub(span)..pa.saturating_sub(1))
        .map(|p| (p, pa))
        .chain((pa + 2..=(pa + span).min(last)).map(|q| (pa, q)))
        .chain(before_a)
        .chain(after);
    for (p, q) in shorts {
        let gs = hs(p, q);
        if gs <= 0.0 {
            continue;
        }
        for r in p + 1..q {
            // w_r -> w_s+1: the long swap of the arcs at r and s, s outside [p, q].
            for (e, ce) in nb.out_below(t.w[r], gs + arc[r]) {
                let s = before(e);
                if s > q || s < p {
                    offer(&mut best, gs + arc[r] - ce + arc[s] - t.c.c(t.w[s] as usize, t.w[r + 1] as usize), p, q, r, s);
                }
            }
        }
    }
    if short_first && best.is_some() {
        return best;
    }
    // (2) Long swaps (x, y) through a, and their short partners: p < x < q < y, x < p < y < q.
    for (e, _) in nb.out_below(a, arc[pa] + slack) {
        let (x, y) = match before(e) {
            s if s >= pa + 2 => (pa, s),
            s if s + 2 <= pa => (s, pa),
            _ => continue,
        };
        let gl = hs(x, y);
        if gl <= -slack {
            continue;
        }
        for p in x.saturating_sub(span - 1)..x {
            for q in x + 1..=(p + span).min(y - 1) {
                offer(&mut best, gl + hs(p, q), x, y, p, q);
            }
        }
        for p in (x + 1).max(y.saturating_sub(span - 1))..y {
            for q in y + 1..=(p + span).min(last) {
                offer(&mut best, gl + hs(p, q), x, y, p, q);
            }
        }
    }
    best
}

/// Queues the nodes of `xs` not queued yet (don't-look bits off).
pub fn enqueue(queue: &mut VecDeque<u32>, queued: &mut [bool], xs: &[u32]) {
    for &x in xs {
        if !queued[x as usize] {
            queued[x as usize] = true;
            queue.push_back(x);
        }
    }
}

/// Local search from the nodes in `queue` (don't-look bits: a node is re-examined only after
/// a move touched it). Returns the number of improving moves applied.
pub fn descend<C: ArcCost>(
    t: &mut Tour<'_, C>,
    nb: &Neighbours,
    moves: MoveSet,
    queue: &mut VecDeque<u32>,
    queued: &mut [bool],
    stop: Option<&Stop>,
) -> u64 {
    let mut applied = 0;
    let mut touched = Vec::with_capacity(8);
    let mut popped = 0u64;
    while let Some(a) = queue.pop_front() {
        popped += 1;
        if popped.is_multiple_of(1024) && stop.is_some_and(Stop::done) {
            // Stopped mid-descent: the tour is valid, only not yet a local optimum.
            for x in queue.drain(..) {
                queued[x as usize] = false;
            }
            queued[a as usize] = false;
            break;
        }
        queued[a as usize] = false;
        let mut best: Option<(f64, Move)> = None;
        let mut consider = |cand: Option<(f64, Move)>| {
            if let Some((g, m)) = cand {
                if best.is_none_or(|(b, _)| g < b) {
                    best = Some((g, m));
                }
            }
        };
        if moves.or_opt {
            consider(or_opt::evaluate(t, a, nb));
        }
        if moves.two_opt {
            consider(two_opt::evaluate(t, a, &nb.out[a as usize]));
        }
        let mut exchanged = false;
        if moves.swap {
            let (swap, exchange) = (eval_swap(t, a, nb), eval_exchange(t, a, nb));
            exchanged = swap.is_some() || exchange.is_some();
            consider(swap);
            consider(exchange);
        }
        if moves.reorder && !(moves.reorder_last && exchanged) {
            consider(eval_reorder(t, a, nb, REORDER_SPAN, moves.reorder_slack, moves.reorder_last));
        }
        if let Some((g, m)) = best {
            touched.clear();
            t.apply(m, g, &mut touched);
            touched.push(a);
            enqueue(queue, queued, &touched);
            applied += 1;
        }
    }
    applied
}

/// Full local search from scratch (every node queued); `stop` interrupts it.
pub fn local_search<C: ArcCost>(t: &mut Tour<'_, C>, nb: &Neighbours, moves: MoveSet, stop: &Stop) -> u64 {
    let n = t.pos.len();
    let mut queue: VecDeque<u32> = t.w[..n].iter().copied().collect();
    let mut queued = vec![true; n];
    descend(t, nb, moves, &mut queue, &mut queued, Some(stop))
}

/// Largest instance on which the assignment problem is solved for candidate lists and the
/// patching start (its matrix copy takes 8 n^2 bytes: 134 MB at 4,096 points).
pub const AP_MAX: usize = 8192;

/// Largest instance whose ILS runs start from branch-and-bound dives (tuned on 730 points; the
/// candidate graph is built in O(n^2)).
pub const DIVE_MAX: usize = 2000;
/// Share of the time left that the dives may take. Dives are worth more than kicks where the
/// bound is tight: 6D N=3 energy at 1 s, 8 seeds, mean 2173.753 with 30%, 2173.716 with 50%,
/// 2173.704 (every seed optimal) with 70%.
pub const DIVE_SHARE: f64 = 0.7;
/// Node limit of one dive.
pub const DIVE_NODES: u64 = 1000;
/// Candidate arcs per node, out and in, of a dive.
pub const DIVE_K: usize = 10;
/// Dives per run at most (what bounds them without a deadline).
pub const DIVES: usize = 32;
/// Separates the dives' random streams from other methods' under one seed.
const DIVE_SALT: u64 = 0xD1FE;

/// Kicks per node with which an ILS run from the NN/patching start on a loose-bound instance
/// probes it: if none of them improves it, the run starts again from a random order (keeping
/// the start if that stays better). On TSPLIB instances the start improves at once, and a
/// random start there can miss the optimum at 1 s on one thread (kro124p 37053, ftv170 2780).
/// On 6D N=3 time it improves too (703.46 to about 700.3), so the probe passes, but ILS then
/// settles at 699.574 and stays: what gets such runs out is the stall restart
/// ([`ils::Escape::Restart`]). Random orders rather than randomised NN paths: on 6D time
/// those reached 698.82 at 10 s (2 seeds) against 698.40.
pub const PROBE_PER_NODE: u64 = 2;

/// Plain cheapest arcs added to the reduced-cost lists where the assignment bound is loose.
pub const LOOSE_EXTRA: usize = 3;
/// On plateau instances the plain lists also take every arc tied with their `LOOSE_EXTRA`-th,
/// up to this many: cut by index, the ties left a biased part of each node's equally cheap
/// arcs out (6D N=3 time has nodes with 2 to 26 arcs tied at their cheapest). There, one
/// thread, 36,000 kicks, seeds 1-40: 698.694 against 698.892 (cap 30: 698.717, 64: 698.696;
/// ties with the 2nd: 698.683, the 1st: 698.863, the 4th or 5th: 698.84, 698.74 and slower);
/// 2 threads, seeds 1-40 at 1 s: 698.518 against 698.625; seeds 1-8 at 10 s: 697.946 against
/// 698.174, better on every seed. Completing the reduced-cost lists' ties as well: 698.746,
/// and slower.
pub const TIED_MAX: usize = 20;

/// Neighbour-list length for `n` nodes.
pub fn neighbour_k(n: usize) -> usize {
    if n <= 1000 {
        8
    } else {
        6
    }
}

/// Improvement threshold for a matrix: 1e-9 of its largest entry.
pub fn eps_for(m: &CostMatrix) -> f64 {
    // In parallel: one pass over 4,097^2 entries took 35-70 ms of a 1 s budget.
    let big = m.data().par_chunks(1 << 16).map(|c| c.iter().fold(0.0f64, |a, &b| a.max(b.abs()))).reduce(|| 0.0, f64::max);
    1e-9 * big.max(1e-300)
}

/// Runs 2-opt, Or-opt or ILS on `m` (for open paths through the dummy node).
///
/// Where the costs take at most 256 distinct values (time on rectangular grids) the search
/// reads them as byte indices ([`Classed`]): the same values bit for bit, and the same results,
/// from a matrix an eighth the size (one thread, the same kicks, alternating runs: 6D N=3 time
/// 200,000 kicks in 3.2-4.1 s against 3.7-4.4 s; 6D N=4 time 30,000 in 4.6-4.8 s against
/// 6.2-6.6 s).
pub fn solve(m: &CostMatrix, obj: Objective, method: Method, opt: &Options) -> Result<SearchResult> {
    // The clock starts here: the byte matrix's build is part of the search's time.
    let t0 = Instant::now();
    let (dummy, dense) = (WithDummy { c: m.data(), n: m.n() }, Dense { c: m.data(), n: m.n() });
    // An optimisation only: where its n^2 bytes do not fit, the search reads the f64s.
    let room = crate::error::check_memory("", (m.n() as u128 + 1).pow(2), opt.max_memory).is_ok();
    let classed = match obj {
        _ if !room => None,
        Objective::Path => Classed::new(&dummy),
        Objective::Tour => Classed::new(&dense),
    };
    match (obj, classed) {
        (_, Some(k)) => solve_with(m, &k, obj, method, opt, t0),
        (Objective::Path, None) => solve_with(m, &dummy, obj, method, opt, t0),
        (Objective::Tour, None) => solve_with(m, &dense, obj, method, opt, t0),
    }
}

/// The assignment problem's solution, patched into a tour, and whether the bound is tight.
struct Ap {
    /// The tour matrix (the dummy node added for open paths).
    w: Vec<f64>,
    /// Its solved assignment.
    sol: Assignment,
    /// The patched tour.
    patched: Vec<u32>,
    /// Patched cost within `TIGHT` of the bound: the assignment's arcs are nearly a tour.
    tight: bool,
}

/// Arcs per row of the assignment problem's sparse start (plus every column's 4 cheapest).
const AP_SPARSE_K: usize = 16;
/// Above this many nodes the assignment problem starts sparse: at 4,097 points it then takes
/// 0.25-0.4 s rather than 1-2 s, which fits into a 1 s budget (6D N=4 time at 1 s: 2948.2
/// against 3022.2; the random 4,096 grid: 2896.58 against 3230.56). Below it the dense solver
/// takes at most a few tenths, and its optimal duals (among several) are the ones every
/// recorded run used.
const AP_SPARSE_MIN: usize = 2000;

/// A patched tour within this factor of the assignment bound counts as tight (6D N=3 energy:
/// 1.005, random 4,096 points: 1.00001; 6D N=3 time: 1.032).
const TIGHT: f64 = 1.01;

impl Ap {
    /// Solves the assignment problem on `c`'s tour matrix and patches it; beside patching
    /// (sequential, 0.17-0.29 s at 4,097 nodes) another thread builds the candidate lists, `k`
    /// per node by reduced cost, and where the bound is loose `LOOSE_EXTRA` by plain cost too
    /// (on one thread those only when needed).
    fn solve<C: ArcCost>(m: &CostMatrix, obj: Objective, stop: &Stop, c: &C, k: usize) -> Option<(Ap, Neighbours)> {
        let (big, w) = crate::bound::tour_matrix(m, obj);
        let sol = if big > AP_SPARSE_MIN {
            Assignment::solve_sparse_within(big, &w, AP_SPARSE_K, stop)?
        } else {
            Assignment::solve_within(big, &w, stop)?
        };
        let spare = rayon::current_num_threads() > 1;
        let (patched, (reduced, plain)) = rayon::join(
            // Patching reads the byte-index matrix where there is one (6D N=4 time, one
            // thread: 0.17-0.29 s against 0.34-0.41 s on the 8-byte tour matrix).
            || {
                if C::ENTRY_BYTES < 8 {
                    super::patching::patch(m.n(), obj, c, &sol)
                } else {
                    super::patching::patch(m.n(), obj, &Dense { c: &w, n: big }, &sol)
                }
            },
            || {
                let (u, v) = sol.duals();
                (Neighbours::reduced(c, k, &u, &v), spare.then(|| Neighbours::new(c, LOOSE_EXTRA)))
            },
        );
        let tight = path::cost(m, obj, &patched) <= TIGHT * sol.cost(&w).max(0.0);
        let nb = if tight {
            reduced
        } else {
            // A loose bound's reduced costs mislead on plateaus of tied costs: the plain
            // cheapest arcs join the lists (6D N=3 time: 699.17 against 699.48 at 1 s, mean
            // of 4 seeds), and candidates are gain-pruned.
            let plain = plain.unwrap_or_else(|| Neighbours::new(c, LOOSE_EXTRA));
            Neighbours { prune: true, ..reduced.union(plain) }
        };
        Some((Ap { w, sol, patched, tight }, nb))
    }
}

/// Plateau instances: at most this many distinct arc costs (6D N=3 time: 12; the TSPLIB
/// instances with a loose bound: 116 and more).
pub const PLATEAU_VALUES: usize = 32;
/// Largest plateau instance whose ILS runs all start at random (6D N=4 time, 4,097 nodes:
/// 2950.25 at 10 s from random starts against 2946.98 with the NN start in the mix).
pub const PLATEAU_MAX: usize = 2000;

/// Candidates per node by reduced cost for ILS where the costs take at most `PLATEAU_VALUES`
/// distinct values on at most `PLATEAU_MAX` points (the lists are built before the bound is
/// known to be loose). Shorter lists make kicks cheaper there, and the tied plain arcs stay:
/// 6D N=3 time at 1 s, 2 threads, against 8: seeds 1-24 698.195 / 698.282, 25-72 698.259 /
/// 698.357, 101-148 698.251 / 698.307 (7: 698.209, 5: 698.234 on 101-148; 4, 10 and 12 on
/// 1-24: 698.302, 698.305, 698.336); at 10 s, seeds 1-8, 697.885 against 697.914.
pub const PLATEAU_K: usize = 6;

/// Whether ILS may treat `m` as a plateau instance: costs that take at most `PLATEAU_VALUES`
/// distinct values on at most `PLATEAU_MAX` points (6D time grids). It is one when the
/// assignment bound is loose as well.
fn few_values(m: &CostMatrix, method: Method) -> bool {
    method == Method::Ils && m.n() <= PLATEAU_MAX && crate::matrix::stats::few_distinct(m, PLATEAU_VALUES)
}

/// Largest loose-bound instance whose odd ILS runs start at random; above it every run starts
/// from the better of NN and patching. At 4,097 nodes a random start needs seconds of local
/// search to catch up (6D N=4 time, 2 threads, seeds 1-3: 2948.13, 2947.94, 2947.15 at 1 s
/// against 2948.38, 2947.94, 2948.13 mixed; 2945.993 on all three at 10 s against 2946.43,
/// 2945.99, 2945.99).
pub const MIXED_MAX: usize = 2000;

/// What `Start::Auto` means for ILS: where the assignment bound is loose, even runs start from
/// the better of NN and patching (and probe it: see `PROBE_PER_NODE`), odd runs at random
/// (up to `MIXED_MAX` points); on plateau instances every run at random. There the NN start
/// leads ILS into a trap (6D N=3 time, 1 s, seeds 1-8: 698.961 with every run at random
/// against 699.137 mixed; one thread: about 699.3 against 699.574). Elsewhere `Nn`.
fn auto_start(method: Method, ap: Option<&Ap>, plateau: bool, n: usize) -> Start {
    if method != Method::Ils || ap.is_none_or(|a| a.tight) || n > MIXED_MAX {
        Start::Nn
    } else if plateau {
        Start::Random
    } else {
        Start::Mixed
    }
}

/// The start of every run; `start` is resolved (`Auto` means `Nn` here).
fn starts(m: &CostMatrix, obj: Objective, start: &Start, opt: &Options, runs: usize, ap: Option<&Ap>) -> Result<Vec<Vec<u32>>> {
    Ok(match start {
        Start::Mixed => {
            let mut v = starts(m, obj, &Start::Nn, opt, 1, ap)?;
            let nn = v.pop().expect("one start");
            (0..runs).map(|r| if r % 2 == 0 { nn.clone() } else { sample::random_order(m.n(), opt.seed, r as u64) }).collect()
        }
        Start::Given(p) => {
            path::validate(p, m.n())?;
            vec![p.clone(); runs]
        }
        Start::Random => (0..runs).map(|r| sample::random_order(m.n(), opt.seed, r as u64)).collect(),
        Start::Nn | Start::Auto => {
            // Out of time with the assignment solved (at 4,097 points it and patching can take
            // the whole of a 1 s budget): the patched tour, without the NN paths (0.1 s and more
            // there; 6D N=4 time at 1 s, seeds 1-16: runs ended at up to 1.55 s, now 1.06 s).
            if let Some(a) = ap.filter(|_| opt.stop.done()) {
                return Ok(vec![a.patched.clone(); runs]);
            }
            // The better of nearest neighbour and assignment patching. With the assignment
            // problem solved, patching is the start that matters (on phase-space grids it is
            // 2-15% below the best NN path) and NN only guards against the rare case where it is
            // not: a few starts do. Without it, NN from every start up to 2,000 points.
            // Past 2,000 points with the assignment solved, 2 starts: patching is far better
            // there (6D N=4 time: 2948.6 against 3038.6 for the best of 16 NN paths, which took
            // 0.3 s).
            let k = match ap {
                Some(_) if m.n() > 2000 => 2,
                Some(_) => 16,
                None if m.n() > 2000 => 16,
                None => m.n(),
            };
            let nn = nearest::best_start(m, obj, opt, k);
            let best = match ap {
                Some(a) if path::cost(m, obj, &a.patched) < path::cost(m, obj, &nn) => a.patched.clone(),
                _ => nn,
            };
            vec![best; runs]
        }
    })
}

/// Most free nodes (a path's points, a tour's but one) on which ILS first solves the problem
/// exactly by dynamic programming (16 points: a few milliseconds) and stops its runs at the
/// optimum: without it a run on 4 points kicked for the whole second of its default budget,
/// not knowing it was done. The result stays ILS's own path (the optimum is its `lower_bound`).
pub const ILS_PROVE_MAX: usize = 16;

fn solve_with<C: ArcCost>(m: &CostMatrix, c: &C, obj: Objective, method: Method, opt: &Options, t0: Instant) -> Result<SearchResult> {
    let n = m.n();
    // Held-Karp's table grows with the free nodes: all of them for a path, n - 1 for a tour.
    let free = if obj == Objective::Path { n } else { n - 1 };
    let optimum = if method == Method::Ils && free <= ILS_PROVE_MAX {
        let exact = super::held_karp::solve(m, obj, &Options { progress: false, ..opt.clone() })?;
        exact.optimal.then_some(exact.cost)
    } else {
        None
    };
    // The runs stop at the target or at the optimum, whichever is higher (no run goes below it).
    let asked = opt.target;
    let target = match (asked, optimum) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    };
    let opt = &Options { target, stop: if target.is_some() { opt.stop.with_goal() } else { opt.stop.clone() }, ..opt.clone() };
    let runs = opt.runs.unwrap_or(if method == Method::Ils { rayon::current_num_threads() } else { 1 }).max(1);
    // The assignment problem, where affordable, gives the candidate lists (reduced costs) and,
    // through patching, a start. Under a deadline it may take at most 60% of what is left
    // (dense, O(n^3): 0.02-0.1 s at 730 points), 80% from the sparse start (0.25-0.45 s at
    // 4,097 points with the tour matrix: at 60% one 1 s run in six on one thread fell back to
    // nearest neighbour, 3230.56 against 2896.58 on the random grid); past that the search
    // starts from nearest neighbour instead.
    let few = few_values(m, method);
    let k = if few { PLATEAU_K } else { neighbour_k(c.len()) };
    let share = if c.len() > AP_SPARSE_MIN { 0.8 } else { 0.6 };
    let (ap, nb) = match if c.len() <= AP_MAX { Ap::solve(m, obj, &opt.stop.share(share), c, k) } else { None } {
        Some((a, nb)) => (Some(a), nb),
        None => (None, Neighbours::new(c, k)),
    };
    let plateau = few && ap.as_ref().is_some_and(|a| !a.tight);
    let start = if opt.start == Start::Auto { auto_start(method, ap.as_ref(), plateau, n) } else { opt.start.clone() };
    let stall_per_node = if plateau { ils::PLATEAU_STALL_PER_NODE } else { ils::STALL_PER_NODE };
    let nb = if plateau { nb.union(Neighbours::tied(c, LOOSE_EXTRA, TIED_MAX)) } else { nb };
    // Gain-pruned lists (a loose bound) are ordered by cost, which cuts the candidate loops
    // short. On 6D N=3 time the segment exchange's kicks are about 13% faster (2 threads,
    // 60,000 kicks, seeds 1-6: 0.75-0.79 s against 0.88-0.90 s), the mean at 1 s the same
    // (seeds 1-48, 101-148, 201-248: 698.177 against 698.188) and at 10 s lower (seeds 1-8:
    // 697.795 against 697.847, every seed at or below 697.957 against 6 of 8). With the point
    // exchange's gain rule as well: 6D N=4 time at 1 s, seeds 1-16, 2947.116 against 2947.252
    // (as many seeds better as worse); the TSPLIB instances stay optimal at 1 s on 1 and 2
    // threads.
    let nb = if nb.prune { nb.by_cost() } else { nb };
    let init = starts(m, obj, &start, opt, runs, ap.as_ref())?;
    // Where the bound is tight, every run starts from the best of a series of randomised
    // branch-and-bound dives instead: their first tours beat patching by far (6D N=3 energy:
    // 2173.70-2174.70 against 2181.47).
    // Every run has the same start here, so one candidate graph serves them all.
    let dive = ap
        .as_ref()
        .filter(|a| a.tight && method == Method::Ils && opt.start == Start::Auto && c.len() <= DIVE_MAX)
        .map(|a| super::dive::Candidates::new(n, obj, &a.w, &a.sol, &init[0], DIVE_K));
    let probe = opt.start == Start::Auto && start == Start::Mixed;
    let eps = eps_for(m);
    let moves = match method {
        Method::TwoOpt => MoveSet { two_opt: true, ..MoveSet::NONE },
        Method::OrOpt => MoveSet { or_opt: true, ..MoveSet::NONE },
        _ if plateau => MoveSet::PLATEAU,
        _ => MoveSet::ALL,
    };
    // The walk of an order: the dummy (node n) first for open paths; the tour as given otherwise.
    let walk = |order: Vec<u32>| -> Vec<u32> {
        if obj == Objective::Path {
            std::iter::once(n as u32).chain(order).collect()
        } else {
            order
        }
    };
    let pb = super::stop::progress(opt.progress && method == Method::Ils, runs as u64, "ils runs");
    // Runs beyond the thread count wait for a free thread. Under a deadline each wave of runs
    // gets an equal share of the time left when it starts; without that, the later waves
    // would start at the deadline and return their start's local optimum.
    let threads = rayon::current_num_threads().max(1);
    let waves = runs.div_ceil(threads);
    let started = AtomicUsize::new(0);
    let tour = |w: Vec<u32>| if moves.reverses() { Tour::new(c, &w, eps) } else { Tour::arcs_only(c, &w, eps) };
    let results: Vec<(f64, Vec<u32>, u64, bool)> = init
        .into_par_iter()
        .enumerate()
        .filter_map(|(r, order)| {
            // A run that would start after the target was reached has nothing to add: it is
            // left out rather than counted with its unsearched start.
            if opt.stop.goal_reached() {
                return None;
            }
            let wave = (started.fetch_add(1, Ordering::Relaxed) / threads).min(waves - 1);
            let opt = &Options { stop: opt.stop.share(1.0 / (waves - wave) as f64), ..opt.clone() };
            let dive_stop = opt.stop.share(DIVE_SHARE);
            let order = match &dive {
                Some(cand) => {
                    let lim = super::dive::Limits { max_nodes: DIVE_NODES, short: true };
                    let mut rng = super::task_rng(opt.seed ^ DIVE_SALT, r as u64);
                    cand.dives(&order, &lim, DIVES, &dive_stop, &mut rng).unwrap_or(order)
                }
                None => order,
            };
            let mut t = tour(walk(order));
            let mut evals = local_search(&mut t, &nb, moves, &opt.stop);
            let mut stopped = false;
            let mut fallback = None;
            let mut ils_opt = opt.clone();
            if probe && r % 2 == 0 {
                let kicks = PROBE_PER_NODE * n as u64;
                let first = t.cost;
                let (e, s) = ils::iterate(
                    &mut t,
                    &nb,
                    &Options { iterations: Some(kicks.min(opt.iterations.unwrap_or(u64::MAX))), ..opt.clone() },
                    r as u64,
                    ils::Escape::Kick,
                    stall_per_node,
                    moves,
                );
                evals += e;
                stopped = s;
                ils_opt.iterations = opt.iterations.map(|k| k.saturating_sub(kicks));
                if t.cost >= first - eps && !stopped && ils_opt.iterations != Some(0) {
                    let order = sample::random_order(n, opt.seed, (runs + r) as u64);
                    fallback = Some(std::mem::replace(&mut t, tour(walk(order))));
                    evals += local_search(&mut t, &nb, moves, &opt.stop);
                }
            }
            if method == Method::Ils && !stopped && ils_opt.iterations != Some(0) {
                // A run from the NN/patching start on a loose-bound instance restarts at random
                // when it stalls: the start's basin can hold it for good (6D N=3 time).
                let escape = if probe && r % 2 == 0 { ils::Escape::Restart } else { ils::Escape::Kick };
                let (e, s) = ils::iterate(&mut t, &nb, &ils_opt, r as u64, escape, stall_per_node, moves);
                evals += e;
                stopped = s;
            }
            if let Some(f) = fallback.filter(|f| f.cost < t.cost) {
                t = f;
            }
            pb.inc(1);
            let mut order = t.order();
            if obj == Objective::Path {
                order.remove(0);
            }
            Some((path::cost(m, obj, &order), order, evals, stopped))
        })
        .collect();
    pb.finish_and_clear();
    let costs: Vec<f64> = results.iter().map(|r| r.0).collect();
    let best = results.iter().min_by(|a, b| a.0.total_cmp(&b.0)).expect("at least one run");
    let mut res = SearchResult::basic(method.name(), m, obj, best.0, best.1.clone(), t0.elapsed().as_secs_f64());
    res.runs = Some(RunStats::of(&costs));
    res.run_costs = costs;
    res.evaluations = results.iter().map(|r| r.2).sum::<u64>() * (n as u64);
    res.interrupted = opt.stop.interrupted();
    if let Some(o) = optimum {
        res.optimal = best.0 <= o + eps;
        res.lower_bound = Some(o);
    }
    res.target_reached = asked.map(|t| best.0 <= t + eps);
    Ok(res)
}

#[cfg(test)]
mod tests {
    use super::*;
    use phasetsp_kernels::path_cost::Dense;
    use rand::seq::SliceRandom;
    use rand::{Rng, SeedableRng};

    /// An `n x n` matrix of integer costs `1..hi` (many ties), zero diagonal.
    fn int_matrix(n: usize, hi: u32, rng: &mut impl Rng) -> Vec<f64> {
        (0..n * n).map(|k| if k / n == k % n { 0.0 } else { rng.gen_range(1..hi) as f64 }).collect()
    }

    /// The lists built in one pass over the rows equal a sort of every row and every column by
    /// (key, index), whatever the thread count (the row blocks' column lists merge exactly).
    #[test]
    fn neighbour_lists_match_a_sort_on_any_thread_count() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
        let n = 37;
        let m = int_matrix(n, 6, &mut rng);
        let c = Dense { c: &m, n };
        let sorted = |key: &dyn Fn(usize) -> f64, me: usize, k: usize| {
            let mut all: Vec<u32> = (0..n as u32).filter(|&x| x as usize != me).collect();
            all.sort_by(|&a, &b| key(a as usize).total_cmp(&key(b as usize)).then(a.cmp(&b)));
            all.truncate(k);
            all
        };
        for k in [1, 5, n] {
            for threads in [1, 3] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let nb = pool.install(|| Neighbours::new(&c, k));
                for v in 0..n {
                    assert_eq!(nb.out[v], sorted(&|x| m[v * n + x], v, k), "out {v}, k {k}, {threads} threads");
                    assert_eq!(nb.ins[v], sorted(&|x| m[x * n + v], v, k), "in {v}, k {k}, {threads} threads");
                }
            }
        }
    }

    /// Loose-bound lists as ILS builds them on plateau instances: reduced-cost lists (from
    /// made-up duals) with tie-completed plain ones, gain-pruned.
    fn pruned_lists(c: &Dense<'_>) -> Neighbours {
        let (u, v) = (vec![0.5; c.n], vec![0.25; c.n]);
        Neighbours { prune: true, ..Neighbours::reduced(c, 4, &u, &v).union(Neighbours::tied(c, 2, 9)) }
    }

    /// Lists ordered by cost hold the same entries with the same costs, each list in cost
    /// order; with gain pruning the cut-short segment exchange finds the same best gain from
    /// every node of every walk (the move may differ only where gains tie).
    #[test]
    fn lists_by_cost_find_the_same_best_exchange() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(21);
        let n = 40;
        let m = int_matrix(n, 5, &mut rng);
        let c = Dense { c: &m, n };
        let (plain, sorted) = (pruned_lists(&c), pruned_lists(&c).by_cost());
        for x in 0..n {
            let mut a = plain.out[x].clone();
            let mut b = sorted.out[x].clone();
            a.sort_unstable();
            b.sort_unstable();
            assert_eq!(a, b, "out {x}");
            assert!(sorted.out_c[x].windows(2).all(|p| p[0] <= p[1]) && sorted.ins_c[x].windows(2).all(|p| p[0] <= p[1]));
            assert!(sorted.out[x].iter().zip(&sorted.out_c[x]).all(|(&y, &cy)| cy == m[x * n + y as usize]));
            assert!(sorted.ins[x].iter().zip(&sorted.ins_c[x]).all(|(&y, &cy)| cy == m[y as usize * n + x]));
        }
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut found = 0;
        for _ in 0..100 {
            order.shuffle(&mut rng);
            let t = Tour::arcs_only(&c, &order, 1e-9);
            for a in 0..n as u32 {
                let (p, q) = (eval_swap(&t, a, &plain).map(|b| b.0), eval_swap(&t, a, &sorted).map(|b| b.0));
                assert_eq!(p, q, "node {a}");
                found += p.is_some() as u32;
            }
        }
        assert!(found > 100, "{found} improving exchanges");
    }

    /// On gain-pruned lists ordered by cost the point exchange evaluates exactly the partners
    /// of its gain rule (a brute force over every position finds the same best gain), and every
    /// improving exchange whose four new arcs are all listed satisfies that rule.
    #[test]
    fn exchange_gain_rule_reads_what_it_promises() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(23);
        let n = 40;
        let m = int_matrix(n, 5, &mut rng);
        let c = Dense { c: &m, n };
        let nb = pruned_lists(&c).by_cost();
        let cost = |x: u32, y: u32| m[x as usize * n + y as usize];
        // Arc x -> y in x's out-list, in y's in-list.
        let out = |x: u32, y: u32| nb.out[x as usize].contains(&y);
        let ins = |x: u32, y: u32| nb.ins[y as usize].contains(&x);
        let mut order: Vec<u32> = (0..n as u32).collect();
        let (mut found, mut full) = (0, 0);
        for _ in 0..100 {
            order.shuffle(&mut rng);
            let t = Tour::arcs_only(&c, &order, 1e-9);
            let last = t.w.len() - 2;
            for a in 0..n as u32 {
                let pa = t.pos[a as usize] as usize;
                let got = eval_exchange(&t, a, &nb).map(|b| b.0);
                if pa == 0 {
                    assert_eq!(got, None);
                    continue;
                }
                let (pred, succ) = (t.w[pa - 1], t.w[pa + 1]);
                let mut want: Option<f64> = None;
                for py in (1..=last).filter(|&q| q != pa) {
                    let (yp, y, ys) = (t.w[py - 1], t.w[py], t.w[py + 1]);
                    let rule = (out(pred, y) && cost(pred, y) < t.pre.arc[pa - 1])
                        || (ins(y, succ) && cost(y, succ) < t.pre.arc[pa])
                        || (ins(yp, a) && cost(yp, a) < t.pre.arc[py - 1])
                        || (out(a, ys) && cost(a, ys) < t.pre.arc[py]);
                    let g = delta::exchange(&c, &t.w, &t.pre, pa.min(py), pa.max(py));
                    if rule && g < -1e-9 && want.is_none_or(|w| g < w) {
                        want = Some(g);
                    }
                    if g < -1e-9 && py.abs_diff(pa) > 1 && out(pred, y) && ins(y, succ) && ins(yp, a) && out(a, ys) {
                        assert!(rule, "improving exchange of {a} and {y} outside the rule");
                        full += 1;
                    }
                }
                assert_eq!(got, want, "node {a}");
                found += got.is_some() as u32;
            }
        }
        assert!(found > 100 && full > 10, "{found} improving exchanges, {full} with every new arc listed");
    }

    /// Every three-block reversal the evaluation offers improves by what it says (against a
    /// full recompute after applying it) and, applied, leaves the blocks in reversed order.
    #[test]
    fn reorder_moves_gain_what_they_say() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(31);
        let n = 30;
        let m = int_matrix(n, 20, &mut rng);
        let c = Dense { c: &m, n };
        let nb = pruned_lists(&c).by_cost();
        let mut order: Vec<u32> = (0..n as u32).collect();
        let (mut found, mut touched) = (0, Vec::new());
        for round in 0..200 {
            order.shuffle(&mut rng);
            let t = Tour::arcs_only(&c, &order, 1e-9);
            let slack = if round % 2 == 0 { 0.0 } else { 4.0 };
            for a in 0..n as u32 {
                if let Some((g, mv)) = eval_reorder(&t, a, &nb, 6, slack, false) {
                    let Move::Reorder { i, j, k, l } = mv else { panic!("{mv:?}") };
                    assert!(i < j && j < k && k < l && l < t.w.len() - 1, "{mv:?}");
                    let mut u = t.clone();
                    u.apply(mv, g, &mut touched);
                    assert!((walk_cost(&c, &u.w) - (t.cost + g)).abs() < 1e-9, "{mv:?}");
                    let mut want = t.w[..=i].to_vec();
                    for r in [(k + 1, l), (j + 1, k), (i + 1, j)] {
                        want.extend_from_slice(&t.w[r.0..=r.1]);
                    }
                    want.extend_from_slice(&t.w[l + 1..]);
                    assert_eq!(u.w, want);
                    assert!(g < -1e-9);
                    found += 1;
                }
            }
        }
        assert!(found > 100, "{found} improving reversals");
    }

    /// The three-block reversal evaluates exactly the moves of its rule: a brute force over
    /// every cut quadruple, keeping those that (1) have a gaining short swap through the node
    /// (or a swap across the run of cheaper arcs next to the node's arc)
    /// whose long partner's arc out of the inside cut is listed and keeps the partial gain
    /// positive, or (2) have a long swap through the node that loses less than the slack, whose
    /// arc out of it is listed and costs less than the arc it replaces plus the slack, with a
    /// short partner, finds the same best gain from every node of every walk, on lists in cost
    /// order and in list order, with and without gain pruning, with and without slack; with
    /// `short_first`, the best of (1) where (1) has one (and some nodes have a better (2)).
    #[test]
    fn reorder_rule_reads_what_it_promises() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(33);
        let n = 24;
        let span = 4;
        let m = int_matrix(n, 12, &mut rng);
        let c = Dense { c: &m, n };
        let cost = |x: u32, y: u32| m[x as usize * n + y as usize];
        let mut order: Vec<u32> = (0..n as u32).collect();
        let (mut found, mut second) = (0, 0);
        let unpruned = |nb: Neighbours| Neighbours { prune: false, ..nb };
        for nb in [pruned_lists(&c), pruned_lists(&c).by_cost(), unpruned(pruned_lists(&c))] {
            for round in 0..60 {
                order.shuffle(&mut rng);
                let t = Tour::arcs_only(&c, &order, 1e-9);
                let slack = [0.0, 1.5, 3.0][round % 3];
                let last = t.w.len() - 2;
                let (w, arc) = (&t.w, &t.pre.arc);
                let hs = |x: usize, y: usize| arc[x] + arc[y] - cost(w[x], w[y + 1]) - cost(w[y], w[x + 1]);
                let listed = |x: u32, y: u32, below: f64| nb.out[x as usize].contains(&y) && (!nb.prune || cost(x, y) < below);
                for a in 0..n as u32 {
                    let pa = t.pos[a as usize] as usize;
                    // The best under the whole rule, and under its part (1) alone.
                    let (mut want, mut want1): (Option<f64>, Option<f64>) = (None, None);
                    for i in 0..=last {
                        for j in i + 1..=last {
                            for k in j + 1..=last {
                                for l in k + 1..=last {
                                    let g = hs(i, k) + hs(j, l);
                                    let (mut rule, mut rule1) = (false, false);
                                    for ((p, q), (x, y)) in [((i, k), (j, l)), ((j, l), (i, k))] {
                                        // (p, q) short and gaining through a; r inside, s outside.
                                        let (r, s) = if x > p && x < q { (x, y) } else { (y, x) };
                                        // Or the swap across the run of cheaper arcs after (before) a's.
                                        let run = |from: usize, to: usize| {
                                            (from + 1..to).all(|r| arc[r] < arc[pa]) && arc[if pa == p { q } else { p }] >= arc[pa]
                                        };
                                        let near = q - p <= span || q - p <= REORDER_RUN && run(p, q);
                                        let short = near && (pa == p || pa == q) && hs(p, q) > 0.0;
                                        rule1 |= short && listed(w[r], w[s + 1], hs(p, q) + arc[r]);
                                        // (x, y) long through a, its arc out of a gaining.
                                        let out_of_a = if pa == x {
                                            Some(w[y + 1])
                                        } else if pa == y {
                                            Some(w[x + 1])
                                        } else {
                                            None
                                        };
                                        rule |=
                                            q - p <= span && hs(x, y) > -slack && out_of_a.is_some_and(|e| listed(a, e, arc[pa] + slack));
                                    }
                                    rule |= rule1;
                                    if rule && g > 1e-9 && want.is_none_or(|b| -g < b) {
                                        want = Some(-g);
                                    }
                                    if rule1 && g > 1e-9 && want1.is_none_or(|b| -g < b) {
                                        want1 = Some(-g);
                                    }
                                }
                            }
                        }
                    }
                    let got = eval_reorder(&t, a, &nb, span, slack, false).map(|b| b.0);
                    assert_eq!(got, want, "node {a}");
                    found += got.is_some() as u32;
                    // Short first: part (1)'s best where it has one, else the whole rule's.
                    let got = eval_reorder(&t, a, &nb, span, slack, true).map(|b| b.0);
                    assert_eq!(got, want1.or(want), "node {a}, short first");
                    second += (want1.is_some() && want1 != want) as u32;
                }
            }
        }
        assert!(found > 100 && second > 10, "{found} improving reversals, {second} where part (1)'s best is not the best");
    }

    /// Every list carries its arcs' costs, aligned entry for entry, whichever constructor
    /// built it and after a union (whose appended entries keep theirs).
    #[test]
    fn listed_costs_are_the_arcs_costs() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
        let n = 25;
        let m = int_matrix(n, 6, &mut rng);
        let c = Dense { c: &m, n };
        let u: Vec<f64> = (0..n).map(|i| (i % 3) as f64).collect();
        let v: Vec<f64> = (0..n).map(|j| (j % 4) as f64 * 0.5).collect();
        let reduced = Neighbours::reduced(&c, 4, &u, &v);
        let union = Neighbours::reduced(&c, 4, &u, &v).union(Neighbours::tied(&c, 2, 7));
        assert!(union.out.iter().zip(&reduced.out).any(|(a, b)| a.len() > b.len()), "the union adds entries");
        for nb in [Neighbours::new(&c, 5), Neighbours::tied(&c, 2, 7), reduced, union] {
            for x in 0..n {
                assert_eq!(nb.out[x].len(), nb.out_c[x].len());
                assert_eq!(nb.ins[x].len(), nb.ins_c[x].len());
                assert!(nb.out[x].iter().zip(&nb.out_c[x]).all(|(&y, &cy)| cy == m[x * n + y as usize]), "out {x}");
                assert!(nb.ins[x].iter().zip(&nb.ins_c[x]).all(|(&y, &cy)| cy == m[y as usize * n + x]), "in {x}");
            }
        }
    }

    /// Tie-completed lists hold exactly the arcs no dearer than the k-th cheapest, capped
    /// (lowest index first among ties), and always the plain k-lists themselves.
    #[test]
    fn tied_lists_hold_every_arc_tied_with_the_kth() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(4);
        let n = 30;
        let m = int_matrix(n, 4, &mut rng);
        let c = Dense { c: &m, n };
        for (k, cap) in [(1, 5), (3, 8), (3, n)] {
            let nb = Neighbours::tied(&c, k, cap);
            let plain = Neighbours::new(&c, k);
            for v in 0..n {
                let mut row: Vec<(f64, u32)> = (0..n).filter(|&x| x != v).map(|x| (m[v * n + x], x as u32)).collect();
                row.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                let lim = row[k - 1].0;
                let want: Vec<u32> = row.iter().filter(|r| r.0 <= lim).take(cap).map(|r| r.1).collect();
                assert_eq!(nb.out[v], want, "out {v}, k {k}, cap {cap}");
                assert!(plain.out[v].iter().all(|x| nb.out[v].contains(x)));
                assert!(plain.ins[v].iter().all(|x| nb.ins[v].contains(x)));
                let lim_in = plain.ins[v].last().map(|&x| m[x as usize * n + v]).unwrap();
                assert!(nb.ins[v].iter().all(|&x| m[x as usize * n + v] <= lim_in));
                let tied = (0..n).filter(|&x| x != v && m[x * n + v] <= lim_in).count();
                assert_eq!(nb.ins[v].len(), tied.min(cap), "in {v}, k {k}, cap {cap}");
            }
        }
    }

    /// The byte-index matrix gives the same search as the f64 one, path and cost bit for bit,
    /// for both objectives (and the search takes it: the values are few).
    #[test]
    fn classed_costs_search_alike() {
        use crate::matrix::MatrixMeta;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(8);
        let n = 35;
        let data: Vec<f64> = int_matrix(n, 8, &mut rng).into_iter().map(|x| x * 0.37).collect();
        let m = CostMatrix::from_vec(n, data, MatrixMeta::external("t")).unwrap();
        let opt = Options { iterations: Some(3000), ..Options::default() };
        for obj in [Objective::Path, Objective::Tour] {
            let via_solve = solve(&m, obj, Method::Ils, &opt).unwrap();
            let plain = match obj {
                Objective::Path => solve_with(&m, &WithDummy { c: m.data(), n }, obj, Method::Ils, &opt, Instant::now()),
                Objective::Tour => solve_with(&m, &Dense { c: m.data(), n }, obj, Method::Ils, &opt, Instant::now()),
            }
            .unwrap();
            let k = Classed::new(&Dense { c: m.data(), n }).unwrap();
            assert!(k.values().len() <= 8);
            assert_eq!((via_solve.cost.to_bits(), &via_solve.path), (plain.cost.to_bits(), &plain.path), "{obj:?}");
        }
    }

    /// Out of time, the NN start is the patched tour (no NN paths), even a poor one; with
    /// time, the NN paths replace a poor one (here: patching's tour replaced by the identity
    /// order of a random matrix).
    #[test]
    fn late_starts_take_the_patched_tour() {
        use crate::matrix::MatrixMeta;
        let n = 40;
        let data = int_matrix(n, 50, &mut rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5));
        let m = CostMatrix::from_vec(n, data, MatrixMeta::external("t")).unwrap();
        let (mut ap, _) = Ap::solve(&m, Objective::Path, &Stop::new(), &WithDummy { c: m.data(), n }, 8).unwrap();
        ap.patched = (0..n as u32).collect();
        let cost = |p: &[u32]| path::cost(&m, Objective::Path, p);
        let timely = starts(&m, Objective::Path, &Start::Nn, &Options::default(), 2, Some(&ap)).unwrap();
        assert!(cost(&timely[0]) < cost(&ap.patched));
        let late = Stop::new();
        late.interrupt();
        let got = starts(&m, Objective::Path, &Start::Nn, &Options { stop: late, ..Options::default() }, 3, Some(&ap)).unwrap();
        assert_eq!(got, vec![ap.patched.clone(); 3]);
    }

    /// The improvement threshold is 1e-9 of the largest magnitude, negative entries too.
    #[test]
    fn threshold_follows_the_largest_magnitude() {
        use crate::matrix::MatrixMeta;
        let data = vec![0.0, 3.0, -7.5, 0.0];
        let m = CostMatrix::from_vec(2, data, MatrixMeta::external("t")).unwrap();
        assert_eq!(eps_for(&m), 1e-9 * 7.5);
    }

    /// A tour without prefix sums takes the same moves to the same local optimum as one with
    /// them (the exchanges read only the arcs), and its tracked cost and arcs stay exact.
    #[test]
    fn tours_without_sums_search_alike() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(6);
        let n = 40;
        for _ in 0..10 {
            let m = int_matrix(n, 10, &mut rng);
            let c = Dense { c: &m, n };
            let nb = Neighbours::new(&c, 8);
            let mut order: Vec<u32> = (0..n as u32).collect();
            order.shuffle(&mut rng);
            let mut full = Tour::new(&c, &order, 1e-9);
            let mut lean = Tour::arcs_only(&c, &order, 1e-9);
            assert!(!MoveSet::PLATEAU.reverses() && !lean.pre.has_sums());
            let a = local_search(&mut full, &nb, MoveSet::PLATEAU, &Stop::new());
            let b = local_search(&mut lean, &nb, MoveSet::PLATEAU, &Stop::new());
            assert!(a > 0);
            assert_eq!((a, &full.w, full.cost), (b, &lean.w, lean.cost));
            assert_eq!(lean.pre.arc, full.pre.arc);
            assert!((lean.cost - walk_cost(&c, &lean.w)).abs() < 1e-9);
            for (p, &v) in lean.w[..n].iter().enumerate() {
                assert_eq!(lean.pos[v as usize] as usize, p);
            }
        }
    }

    /// Taking the reversal last at each node still ends at a local optimum of every move: once
    /// a pass applies nothing, no node admits an improving exchange or reversal. Without the
    /// reversal's look after a fruitless exchange search this would fail (the walks below keep
    /// improving reversals at the exchanges' optima).
    #[test]
    fn reversals_taken_last_still_end_at_a_local_optimum() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(37);
        let n = 30;
        let (mut reversals, mut kept) = (0, 0);
        for round in 0..30 {
            let m = int_matrix(n, 20, &mut rng);
            let c = Dense { c: &m, n };
            let nb = pruned_lists(&c).by_cost();
            let mut order: Vec<u32> = (0..n as u32).collect();
            order.shuffle(&mut rng);
            let mut t = Tour::arcs_only(&c, &order, 1e-9);
            let exchanges = MoveSet { reorder: false, ..MoveSet::PLATEAU };
            while local_search(&mut t, &nb, exchanges, &Stop::new()) > 0 {}
            let mut u = t.clone();
            // Reversals left at the exchanges' optimum: the moves the rule must still find.
            reversals += (0..n as u32).filter(|&a| eval_reorder(&u, a, &nb, REORDER_SPAN, 0.0, false).is_some()).count();
            let moves = MoveSet { reorder_slack: [0.0, 2.0][round % 2], ..MoveSet::PLATEAU };
            assert!(moves.reorder_last);
            while local_search(&mut u, &nb, moves, &Stop::new()) > 0 {}
            for a in 0..n as u32 {
                assert!(eval_swap(&u, a, &nb).is_none() && eval_exchange(&u, a, &nb).is_none(), "round {round}, node {a}");
                assert!(eval_reorder(&u, a, &nb, REORDER_SPAN, moves.reorder_slack, false).is_none(), "round {round}, node {a}");
            }
            kept += (u.cost < t.cost - 1e-9) as u32;
        }
        assert!(reversals > 8 && kept > 3, "{reversals} reversals left, {kept} walks improved");
    }

    /// With complete candidate lists, the gain-pruned segment exchange leaves no improving
    /// exchange anywhere: the pruning loses no move (one of its three cases finds each one).
    /// Integer costs 1-9 make ties, where a partial gain of exactly 0 is pruned.
    #[test]
    fn pruned_exchanges_miss_no_improving_exchange() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let n = 24;
        for _ in 0..20 {
            let m = int_matrix(n, 10, &mut rng);
            let c = Dense { c: &m, n };
            let nb = Neighbours { prune: true, ..Neighbours::new(&c, n - 1) };
            let mut order: Vec<u32> = (0..n as u32).collect();
            order.shuffle(&mut rng);
            let mut t = Tour::new(&c, &order, 1e-9);
            // Don't-look bits can leave a move that a later move made improving at a node not
            // re-examined, so search again from every node until a pass finds nothing.
            while local_search(&mut t, &nb, MoveSet { swap: true, ..MoveSet::NONE }, &Stop::new()) > 0 {}
            let last = t.w.len() - 2;
            for i in 0..last {
                for j in i + 1..last {
                    for k in j + 1..=last {
                        let d = t.delta(Move::Swap { i, j, k });
                        assert!(d >= -1e-9, "improving exchange ({i}, {j}, {k}) left: {d}");
                    }
                }
            }
        }
    }
}
