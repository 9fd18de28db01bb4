//! The search state of the improvement methods: a closed walk with its node positions, arc
//! costs and (where moves reverse segments) prefix sums.
//!
//! It is kept apart from the immutable problem (an [`ArcCost`]). An open path is searched as a
//! closed walk through a virtual zero-cost dummy node, so every move works for both objectives.
//! A [`Move`] evaluates to a delta ([`Tour::delta`]) without changing anything; [`Tour::apply`]
//! is separate, and debug builds check every applied delta against a full recompute.
//!
//! ```
//! use phasetsp::search::tour::{Move, Tour};
//! use phasetsp_kernels::path_cost::Dense;
//!
//! // Three nodes; the walk 0 -> 1 -> 2 -> 0 costs 1 + 1 + 1.
//! let c = [0.0, 1.0, 5.0, 5.0, 0.0, 1.0, 1.0, 5.0, 0.0];
//! let dense = Dense { c: &c, n: 3 };
//! let mut t = Tour::new(&dense, &[0, 2, 1], 1e-9);
//! assert_eq!(t.cost, 15.0);
//! // Exchanging the points at positions 1 and 2 gives 0 -> 1 -> 2 -> 0.
//! let m = Move::Exchange { p: 1, q: 2 };
//! let d = t.delta(m);
//! assert_eq!(d, -12.0);
//! t.apply(m, d, &mut Vec::new());
//! assert_eq!((t.order(), t.cost), (vec![0, 1, 2], 3.0));
//! ```

use super::{or_opt, two_opt};
use phasetsp_kernels::delta::{self, Piece, Prefix};
use phasetsp_kernels::path_cost::{walk_cost, ArcCost};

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

/// No changed positions (see [`Tour::changed`]).
const CLEAN: (usize, usize) = (usize::MAX, 0);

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
    /// The positions whose nodes changed since [`Tour::mark_clean`] (`lo > hi`: none): what
    /// [`Tour::copy_changed_from`] copies.
    changed: (usize, usize),
}

impl<C: ArcCost> Clone for Tour<'_, C> {
    fn clone(&self) -> Self {
        Tour {
            c: self.c,
            w: self.w.clone(),
            pos: self.pos.clone(),
            pre: self.pre.clone(),
            cost: self.cost,
            eps: self.eps,
            changed: self.changed,
        }
    }
    /// Reuses the buffers (ILS copies tours every kick).
    fn clone_from(&mut self, o: &Self) {
        self.w.clone_from(&o.w);
        self.pos.clone_from(&o.pos);
        self.pre.copy_walk_from(&o.pre);
        self.cost = o.cost;
        self.changed = o.changed;
    }
}

impl<'a, C: ArcCost> Tour<'a, C> {
    /// A walk through `order` (a permutation of `0..N`), closed back to `order[0]`.
    pub fn new(c: &'a C, order: &[u32], eps: f64) -> Self {
        Self::with_prefix(c, order, eps, Prefix::default())
    }
    /// The same walk keeping only its arc costs (no prefix sums): for move sets without
    /// reversals ([`MoveSet::reverses`](super::local::MoveSet::reverses)), where each repair then costs its own range only.
    pub fn arcs_only(c: &'a C, order: &[u32], eps: f64) -> Self {
        Self::with_prefix(c, order, eps, Prefix::arcs_only())
    }
    fn with_prefix(c: &'a C, order: &[u32], eps: f64, pre: Prefix) -> Self {
        let mut w = order.to_vec();
        w.push(order[0]);
        let mut t = Tour { c, pos: vec![0; order.len()], w, pre, cost: 0.0, eps, changed: CLEAN };
        t.reindex(0, order.len() - 1);
        t.cost = walk_cost(c, &t.w);
        t
    }
    /// Improvement threshold (relative to the matrix scale).
    #[inline(always)]
    pub fn eps(&self) -> f64 {
        self.eps
    }
    /// Refreshes positions of `w[lo..=hi]` and the prefix sums (from `lo` on: nothing before
    /// it changed), after a move that permuted `w[lo..=hi]`: the arcs it kept, in either
    /// direction, are found by the positions before it, which are still in `pos`. For a
    /// shuffled run or a new walk; the moves, whose shapes are known, use
    /// [`Tour::reindex_pieces`].
    pub fn reindex(&mut self, lo: usize, hi: usize) {
        let hi = hi.min(self.w.len() - 2);
        self.pre.update_moved(self.c, &self.w, &self.pos, lo, hi);
        self.reposition(lo, hi);
    }
    /// [`Tour::reindex`] after a move whose shape the caller knows: `pieces` tile
    /// `w[lo..=hi]`, each a stretch of the walk before the move (see [`Piece`]), whose inner
    /// arcs the prefix sums then copy as blocks.
    pub fn reindex_pieces(&mut self, lo: usize, hi: usize, pieces: &[Piece]) {
        self.pre.update_pieces(self.c, &self.w, lo, hi, pieces);
        self.reposition(lo, hi);
    }
    /// Refreshes the positions of `w[lo..=hi]` only. Every change of the walk ends here, so
    /// this is where the changed stretch grows.
    fn reposition(&mut self, lo: usize, hi: usize) {
        self.changed = (self.changed.0.min(lo), self.changed.1.max(hi));
        self.set_positions(lo, hi);
    }
    /// `pos` of the nodes at `w[lo..=hi]`.
    fn set_positions(&mut self, lo: usize, hi: usize) {
        for p in lo..=hi {
            self.pos[self.w[p] as usize] = p as u32;
        }
    }
    /// Starts the changed stretch afresh: this walk is now the reference that
    /// [`Tour::copy_changed_from`] assumes.
    pub fn mark_clean(&mut self) {
        self.changed = CLEAN;
    }
    /// The stretch of positions changed since [`Tour::mark_clean`], if any.
    pub fn changed(&self) -> Option<(usize, usize)> {
        (self.changed.0 <= self.changed.1).then_some(self.changed)
    }
    /// Makes this walk `o`'s where the two differ only at positions `lo..=hi` (the changed
    /// stretch of whichever moved since they were equal): the nodes, their positions and arcs
    /// there and the sums from `lo` on. The same walk, bit for bit, as [`Clone::clone_from`],
    /// which copies all of it: at 15,626 nodes that is about 625 KB per kick.
    pub fn copy_changed_from(&mut self, o: &Self, lo: usize, hi: usize) {
        self.w[lo..=hi].copy_from_slice(&o.w[lo..=hi]);
        self.set_positions(lo, hi);
        self.pre.copy_changed_from(&o.pre, lo, hi);
        self.cost = o.cost;
    }
    /// Exchanges the blocks `w[i+1..=j]` and `w[j+1..=k]` (`A B C D -> A C B D`), refreshing
    /// positions and prefix sums; the cost is the caller's (it knows the delta).
    pub fn exchange_blocks(&mut self, i: usize, j: usize, k: usize) {
        self.w[i + 1..=k].rotate_left(j - i);
        if self.pre.has_sums() {
            let pieces = [Piece::kept(i + 1, j + 1, k - j), Piece::kept(i + 1 + k - j, i + 1, j - i)];
            return self.reindex_pieces(i + 1, k, &pieces);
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
            let (z, y) = (l - k, k - j);
            let pieces = [Piece::kept(i + 1, k + 1, z), Piece::kept(i + 1 + z, j + 1, y), Piece::kept(i + 1 + z + y, i + 1, j - i)];
            return self.reindex_pieces(i + 1, l, &pieces);
        }
        self.reposition(i + 1, l);
        self.pre.reorder_blocks(self.c, &self.w, i, j, k, l);
    }
    /// Exchanges the points at positions `p < q`, refreshing positions and prefix sums.
    pub fn exchange_points(&mut self, p: usize, q: usize) {
        self.w.swap(p, q);
        if self.pre.has_sums() {
            let pieces = [Piece::kept(p, q, 1), Piece::kept(p + 1, p + 1, q - p - 1), Piece::kept(q, p, 1)];
            return self.reindex_pieces(p, q, &pieces);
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
