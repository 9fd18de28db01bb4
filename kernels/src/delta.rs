//! Cost deltas of local-search moves on a closed walk `w` (`w[0] == w[len-1]`) under an
//! asymmetric [`ArcCost`]. Each function returns the change in cost and changes nothing.
//!
//! Segment reversal needs the cost of the segment in both directions; [`Prefix`] keeps
//! forward and backward prefix sums so that costs O(1).

use crate::path_cost::ArcCost;

/// Forward and backward prefix sums of a walk, `fwd[k] = sum_{p<k} c(w_p, w_{p+1})`,
/// `bwd[k] = sum_{p<k} c(w_{p+1}, w_p)`, and the walk's own arc costs `arc[p] = c(w_p, w_{p+1})`.
/// Every delta reads the arcs it removes from `arc` (a few KB, in L1) rather than from the
/// matrix (MBs): only the new arcs cost a matrix access.
#[derive(Clone, Debug, Default)]
pub struct Prefix {
    /// Forward prefix sums.
    pub fwd: Vec<f64>,
    /// Backward prefix sums.
    pub bwd: Vec<f64>,
    /// Forward arc costs by position.
    pub arc: Vec<f64>,
    /// Each arc's reverse cost, `c(w_{p+1}, w_p)` (with the sums only): what a reversed
    /// stretch's arcs cost, so that [`Prefix::update_moved`] reads no arc that was in the walk.
    rarc: Vec<f64>,
    /// The arcs and reverse costs of the range being updated, as they were before the move.
    old_arc: Vec<f64>,
    old_rarc: Vec<f64>,
    /// Range updates since the last recompute (their offsets add rounding).
    updates: u32,
    /// Keep only `arc` (no sums): for searches without reversals, whose repairs then cost
    /// the changed range alone instead of also shifting the sums after it.
    arcs_only: bool,
}

/// A stretch of a walk after a move: the `len` nodes now at `at..at + len` were at
/// `from..from + len` before it, in the opposite order if `rev`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Piece {
    /// First position now.
    pub at: usize,
    /// First position before the move.
    pub from: usize,
    /// Nodes.
    pub len: usize,
    /// Reversed.
    pub rev: bool,
}

impl Piece {
    /// A stretch moved from `from` to `at`, in the same order.
    pub fn kept(at: usize, from: usize, len: usize) -> Piece {
        Piece { at, from, len, rev: false }
    }
    /// Whether `pieces` cover `lo..=hi` one after another.
    fn tile(pieces: &[Piece], lo: usize, hi: usize) -> bool {
        let mut next = lo;
        for q in pieces {
            if q.at != next {
                return false;
            }
            next += q.len;
        }
        next == hi + 1
    }
}

/// The cost of the walk's arc at position `p` and of its reverse.
fn arc_pair<C: ArcCost>(c: &C, w: &[u32], p: usize) -> (f64, f64) {
    let (x, y) = (w[p] as usize, w[p + 1] as usize);
    (c.c(x, y), c.c(y, x))
}

/// Range updates between recomputes of the walk's tail, where the offsets accumulate (each
/// adds at most an ulp of the sums: about 1e-13 here, far below any move's threshold).
const UPDATES_PER_REBUILD: u32 = 256;

impl Prefix {
    /// Arc costs only, no prefix sums: [`Prefix::reversal_gain`] (and so the deltas of
    /// reversals) must not be asked of it.
    pub fn arcs_only() -> Prefix {
        Prefix { arcs_only: true, ..Prefix::default() }
    }
    /// Takes `o`'s walk data into this one's buffers (no allocation once they are large
    /// enough); the count of range updates since the last recompute stays this one's.
    pub fn copy_walk_from(&mut self, o: &Prefix) {
        self.fwd.clone_from(&o.fwd);
        self.bwd.clone_from(&o.bwd);
        self.arc.clone_from(&o.arc);
        self.rarc.clone_from(&o.rarc);
    }
    /// Takes `o`'s arcs at `lo - 1..=hi` and its sums from `lo` on, where the two differ only
    /// there: after the walk's nodes at `lo..=hi` changed, a range update rewrites those arcs
    /// and the sums after them. The count of range updates stays this one's.
    pub fn copy_changed_from(&mut self, o: &Prefix, lo: usize, hi: usize) {
        let (a, b) = (lo.saturating_sub(1), hi.min(self.arc.len() - 1));
        self.arc[a..=b].copy_from_slice(&o.arc[a..=b]);
        if !self.arcs_only {
            self.rarc[a..=b].copy_from_slice(&o.rarc[a..=b]);
            self.fwd[lo..].copy_from_slice(&o.fwd[lo..]);
            self.bwd[lo..].copy_from_slice(&o.bwd[lo..]);
        }
    }
    /// Whether this keeps the prefix sums.
    pub fn has_sums(&self) -> bool {
        !self.arcs_only
    }
    /// Recomputes everything for `w`.
    pub fn build<C: ArcCost>(&mut self, c: &C, w: &[u32]) {
        self.fwd.clear();
        self.bwd.clear();
        self.arc.clear();
        self.rarc.clear();
        if !self.arcs_only {
            self.fwd.push(0.0);
            self.bwd.push(0.0);
        }
        self.extend(c, w, 0);
    }
    /// Recomputes from position `p` on, where `w[..=p]` is unchanged since the last build.
    pub fn rebuild_from<C: ArcCost>(&mut self, c: &C, w: &[u32], p: usize) {
        if p > self.arc.len() || self.arc.len() + 1 != w.len() {
            return self.build(c, w);
        }
        self.fwd.truncate(p + 1);
        self.bwd.truncate(p + 1);
        self.arc.truncate(p);
        self.rarc.truncate(p);
        self.extend(c, w, p);
    }
    /// Updates after `w[lo..=hi]` changed and nothing else did (`1 <= lo <= hi <= len-2`):
    /// the arcs and sums in the range from the matrix; the sums after it, whose arcs are the
    /// same, by the change at its end. A move's repair thus costs its own length in matrix
    /// reads, not the rest of the walk (ILS on 6D N=3 spent a quarter of its time re-reading
    /// unchanged arcs). Every `UPDATES_PER_REBUILD`-th call sums the tail again from its
    /// stored arcs instead (clearing the offsets accumulated there), and a call it cannot
    /// serve (a range from 0, a walk of another length) recomputes everything.
    pub fn update_range<C: ArcCost>(&mut self, c: &C, w: &[u32], lo: usize, hi: usize) {
        if !self.serves(w, lo, hi) {
            self.updates = 0;
            return self.rebuild_from(c, w, lo.saturating_sub(1));
        }
        if self.arcs_only {
            for p in lo - 1..=hi {
                self.arc[p] = c.c(w[p] as usize, w[p + 1] as usize);
            }
            return;
        }
        self.refresh(lo, hi, |p| arc_pair(c, w, p));
    }
    /// Whether a range update of `w[lo..=hi]` can keep what is stored (`1 <= lo`, `hi <=
    /// len-2`, a walk of the stored length); otherwise it recomputes.
    fn serves(&self, w: &[u32], lo: usize, hi: usize) -> bool {
        lo != 0 && hi + 2 <= w.len() && self.arc.len() + 1 == w.len()
    }
    /// [`Prefix::update_range`] after a move that permuted `w[lo..=hi]` (`old_pos`: the node
    /// positions before it): an arc that was in the walk before, in either direction, takes
    /// its costs from there, so only the new joins are read from the matrix. The same values
    /// and sums as `update_range`, but a move's repair reads a few arcs rather than its whole
    /// range: an Or-opt move or reversal between far positions shifts or turns a long stretch
    /// of unchanged arcs, and on large instances each read of the matrix is a cache miss (6D
    /// N=5, 15,625 points: ILS spent most of its time re-reading such stretches).
    pub fn update_moved<C: ArcCost>(&mut self, c: &C, w: &[u32], old_pos: &[u32], lo: usize, hi: usize) {
        // Without sums a range costs its own arcs only, and the ranges that reach here are
        // kicks' shuffled runs, whose arcs are mostly new: read them.
        if self.arcs_only || !self.serves(w, lo, hi) {
            return self.update_range(c, w, lo, hi);
        }
        let first = lo - 1;
        let (old_arc, old_rarc) = self.snapshot(first, hi);
        // The old arc at position `q` of the range, if there is one.
        let at = |q: u32| (q as usize).checked_sub(first).filter(|&k| k <= hi - first);
        self.refresh(lo, hi, |p| {
            let (ox, oy) = (old_pos[w[p] as usize], old_pos[w[p + 1] as usize]);
            if let Some(k) = at(ox).filter(|_| oy == ox + 1) {
                (old_arc[k], old_rarc[k])
            } else if let Some(k) = at(oy).filter(|_| ox == oy + 1) {
                // The arc turned: its costs swap.
                (old_rarc[k], old_arc[k])
            } else {
                arc_pair(c, w, p)
            }
        });
        (self.old_arc, self.old_rarc) = (old_arc, old_rarc);
    }
    /// [`Prefix::update_moved`] after a move whose shape the caller knows: `pieces` tile
    /// `w[lo..=hi]` in order, each a stretch of the walk before the move (see [`Piece`]). A
    /// piece's inner arcs are copied from its old place as a block, so only the joins are
    /// looked at one by one (and read from the matrix); then the sums are taken in one tight
    /// pass. The same values and sums as `update_range`.
    pub fn update_pieces<C: ArcCost>(&mut self, c: &C, w: &[u32], lo: usize, hi: usize, pieces: &[Piece]) {
        debug_assert!(Piece::tile(pieces, lo, hi), "pieces {pieces:?} do not tile {lo}..={hi}");
        if self.arcs_only || !self.serves(w, lo, hi) {
            return self.update_range(c, w, lo, hi);
        }
        let first = lo - 1;
        let (old_arc, old_rarc) = self.snapshot(first, hi);
        (self.arc[first], self.rarc[first]) = arc_pair(c, w, first);
        for q in pieces.iter().filter(|q| q.len > 0) {
            let (to, from, inner) = (q.at, q.from - first, q.len - 1);
            if q.rev {
                // Reversed, the arc at `to + o` is the old one at `from + inner - 1 - o`, turned.
                for o in 0..inner {
                    self.arc[to + o] = old_rarc[from + inner - 1 - o];
                    self.rarc[to + o] = old_arc[from + inner - 1 - o];
                }
            } else {
                self.arc[to..to + inner].copy_from_slice(&old_arc[from..from + inner]);
                self.rarc[to..to + inner].copy_from_slice(&old_rarc[from..from + inner]);
            }
            (self.arc[to + inner], self.rarc[to + inner]) = arc_pair(c, w, to + inner);
        }
        debug_assert!((first..=hi).all(|p| (self.arc[p], self.rarc[p]) == arc_pair(c, w, p)), "a piece's arcs are not the walk's");
        self.resum(lo, hi);
        (self.old_arc, self.old_rarc) = (old_arc, old_rarc);
    }
    /// The arcs and reverse costs at `first..=hi`, copied into the scratch buffers (taken
    /// out of `self` while the range is rewritten; put them back after).
    fn snapshot(&mut self, first: usize, hi: usize) -> (Vec<f64>, Vec<f64>) {
        let (mut a, mut r) = (std::mem::take(&mut self.old_arc), std::mem::take(&mut self.old_rarc));
        a.clear();
        r.clear();
        a.extend_from_slice(&self.arc[first..=hi]);
        r.extend_from_slice(&self.rarc[first..=hi]);
        (a, r)
    }
    /// The range update with sums: the arcs at `lo-1..=hi` from `cost(p)` (cost and reverse
    /// cost), then [`Prefix::resum`].
    fn refresh(&mut self, lo: usize, hi: usize, mut cost: impl FnMut(usize) -> (f64, f64)) {
        for p in lo - 1..=hi {
            (self.arc[p], self.rarc[p]) = cost(p);
        }
        self.resum(lo, hi);
    }
    /// The sums over the new arcs at `lo-1..=hi`, then the sums after them, shifted by the
    /// change at the range's end or, every `UPDATES_PER_REBUILD`-th call, summed again from
    /// their arcs (the values and order a rebuild from the matrix would sum).
    fn resum(&mut self, lo: usize, hi: usize) {
        let (old_f, old_b) = (self.fwd[hi + 1], self.bwd[hi + 1]);
        let (mut f, mut b) = (self.fwd[lo - 1], self.bwd[lo - 1]);
        for p in lo - 1..=hi {
            f += self.arc[p];
            b += self.rarc[p];
            self.fwd[p + 1] = f;
            self.bwd[p + 1] = b;
        }
        if self.updates >= UPDATES_PER_REBUILD {
            self.updates = 0;
            for p in hi + 1..self.arc.len() {
                f += self.arc[p];
                b += self.rarc[p];
                self.fwd[p + 1] = f;
                self.bwd[p + 1] = b;
            }
            return;
        }
        self.updates += 1;
        let (df, db) = (f - old_f, b - old_b);
        for s in &mut self.fwd[hi + 2..] {
            *s += df;
        }
        for s in &mut self.bwd[hi + 2..] {
            *s += db;
        }
    }
    fn extend<C: ArcCost>(&mut self, c: &C, w: &[u32], p: usize) {
        if self.arcs_only {
            self.arc.extend(w[p..].windows(2).map(|q| c.c(q[0] as usize, q[1] as usize)));
            return;
        }
        let (mut f, mut b) = (self.fwd[p], self.bwd[p]);
        for q in p..w.len() - 1 {
            let (a, r) = arc_pair(c, w, q);
            f += a;
            b += r;
            self.arc.push(a);
            self.rarc.push(r);
            self.fwd.push(f);
            self.bwd.push(b);
        }
    }
    /// Arcs-only update after the blocks `w[i+1..=j]` and `w[j+1..=k]` were exchanged (`w`
    /// already changed): the arcs inside the blocks move with them, so only the three joins
    /// are read from the matrix.
    pub fn exchange_blocks<C: ArcCost>(&mut self, c: &C, w: &[u32], i: usize, j: usize, k: usize) {
        debug_assert!(self.arcs_only, "block exchange update asked of a prefix with sums");
        self.arc[i + 1..=k].rotate_left(j - i);
        for p in [i, i + k - j, k] {
            self.arc[p] = c.c(w[p] as usize, w[p + 1] as usize);
        }
    }
    /// Arcs-only update after the blocks `w[i+1..=j]`, `w[j+1..=k]` and `w[k+1..=l]` were put
    /// in reverse order ([`reverse_block_order`]; `i < j < k < l <= len-2`): the arcs inside
    /// the blocks move with them, the four cut arcs are read from the matrix.
    pub fn reorder_blocks<C: ArcCost>(&mut self, c: &C, w: &[u32], i: usize, j: usize, k: usize, l: usize) {
        debug_assert!(self.arcs_only, "block reorder update asked of a prefix with sums");
        // arc[i..l] is each block's arc in (a cut) followed by its inner arcs: put in reverse
        // block order like the walk, the inner arcs land where Z Y X has them, and the slots
        // of the cuts are the new cuts, read below with the last one.
        reverse_block_order(&mut self.arc[i..l], j - i, k - j);
        for p in [i, i + l - k, i + l - j, l] {
            self.arc[p] = c.c(w[p] as usize, w[p + 1] as usize);
        }
    }
    /// Arcs-only update after `w[p]` and `w[q]` were exchanged (`1 <= p < q <= len-2`).
    pub fn exchange_points<C: ArcCost>(&mut self, c: &C, w: &[u32], p: usize, q: usize) {
        debug_assert!(self.arcs_only, "point exchange update asked of a prefix with sums");
        for r in [p - 1, p, q - 1, q] {
            self.arc[r] = c.c(w[r] as usize, w[r + 1] as usize);
        }
    }
    /// The walk's cost.
    pub fn total(&self) -> f64 {
        match self.fwd.last() {
            Some(&f) => f,
            None => self.arc.iter().sum(),
        }
    }
    /// Cost of `w[i..=j]` walked backwards minus walked forwards.
    #[inline(always)]
    pub fn reversal_gain(&self, i: usize, j: usize) -> f64 {
        debug_assert!(!self.arcs_only, "reversal asked of an arcs-only prefix");
        (self.bwd[j] - self.bwd[i]) - (self.fwd[j] - self.fwd[i])
    }
}

/// Puts the three blocks of `s` (the first `a` items, the next `b`, the rest) in reverse
/// order, each block's own order kept (`X Y Z -> Z Y X`): one reversal of the whole, then one
/// of each block, so every item moves twice (two block exchanges rotate the stretch twice and
/// re-index it twice).
pub fn reverse_block_order<T>(s: &mut [T], a: usize, b: usize) {
    let z = s.len() - a - b;
    s.reverse();
    s[..z].reverse();
    s[z..z + b].reverse();
    s[z + b..].reverse();
}

/// Reversing `w[i..=j]` (`1 <= i < j <= len-2`).
#[inline(always)]
pub fn two_opt<C: ArcCost>(c: &C, w: &[u32], pre: &Prefix, i: usize, j: usize) -> f64 {
    let (a, b, d, e) = (w[i - 1] as usize, w[i] as usize, w[j] as usize, w[j + 1] as usize);
    c.c(a, d) + c.c(b, e) - pre.arc[i - 1] - pre.arc[j] + pre.reversal_gain(i, j)
}

/// Moving `w[i..=j]` (`1 <= i <= j <= len-2`) to sit between `w[k]` and `w[k+1]`, where
/// `k < i-1` or `k > j`; `rev` inserts it reversed.
#[inline(always)]
pub fn or_opt<C: ArcCost>(c: &C, w: &[u32], pre: &Prefix, i: usize, j: usize, k: usize, rev: bool) -> f64 {
    let (p, s0, s1, q) = (w[i - 1] as usize, w[i] as usize, w[j] as usize, w[j + 1] as usize);
    let (x, y) = (w[k] as usize, w[k + 1] as usize);
    let removed = pre.arc[i - 1] + pre.arc[j] + pre.arc[k];
    let (head, tail, inner) = if rev { (s1, s0, pre.reversal_gain(i, j)) } else { (s0, s1, 0.0) };
    c.c(p, q) + c.c(x, head) + c.c(tail, y) + inner - removed
}

/// Double bridge / segment exchange: the walk `A B C D` with cuts after `i`, `j`, `k`
/// (`0 <= i < j < k < len-1`) becomes `A C B D` (orientation kept, so exact for ATSP).
#[inline(always)]
pub fn swap_segments<C: ArcCost>(c: &C, w: &[u32], pre: &Prefix, i: usize, j: usize, k: usize) -> f64 {
    let (a, b) = (w[i] as usize, w[i + 1] as usize);
    let (d, e) = (w[j] as usize, w[j + 1] as usize);
    let (f, g) = (w[k] as usize, w[k + 1] as usize);
    c.c(a, e) + c.c(f, b) + c.c(d, g) - pre.arc[i] - pre.arc[j] - pre.arc[k]
}

/// Reversing the order of the blocks `X = w[i+1..=j]`, `Y = w[j+1..=k]`, `Z = w[k+1..=l]`
/// (`A X Y Z B -> A Z Y X B`, each block keeping its orientation; `i < j < k < l`). The four
/// new arcs pair up as two head swaps, of the arcs at `i` and `k` and of those at `j` and `l`,
/// neither of which alone leaves a path: the asymmetric double bridge.
#[inline(always)]
pub fn three_blocks<C: ArcCost>(c: &C, w: &[u32], pre: &Prefix, i: usize, j: usize, k: usize, l: usize) -> f64 {
    -(head_swap_gain(c, w, pre, i, k) + head_swap_gain(c, w, pre, j, l))
}

/// What exchanging the heads of the arcs at positions `x < y` saves (`w_x -> w_y+1` and
/// `w_y -> w_x+1` for the two): half a [`three_blocks`] move.
#[inline(always)]
pub fn head_swap_gain<C: ArcCost>(c: &C, w: &[u32], pre: &Prefix, x: usize, y: usize) -> f64 {
    let at = |i: usize| w[i] as usize;
    pre.arc[x] + pre.arc[y] - c.c(at(x), at(y + 1)) - c.c(at(y), at(x + 1))
}

/// Exchanging the points at positions `p < q` (`1 <= p`, `q <= len-2`).
#[inline(always)]
pub fn exchange<C: ArcCost>(c: &C, w: &[u32], pre: &Prefix, p: usize, q: usize) -> f64 {
    let at = |i: usize| w[i] as usize;
    let (a, x, b) = (at(p - 1), at(p), at(p + 1));
    let (d, y, e) = (at(q - 1), at(q), at(q + 1));
    let arc = &pre.arc;
    if q == p + 1 {
        // a x y e -> a y x e
        c.c(a, y) + c.c(y, x) + c.c(x, e) - arc[p - 1] - arc[p] - arc[q]
    } else {
        c.c(a, y) + c.c(y, b) + c.c(d, x) + c.c(x, e) - arc[p - 1] - arc[p] - arc[q - 1] - arc[q]
    }
}

/// The largest gain of a short head swap: of the arcs at positions `p < q` with
/// `2 <= q - p <= span` (0 where none gains). A three-block reversal gains only if its two
/// head swaps' gains sum to more than zero, so a long swap that loses more than this cannot be
/// made up for by a short partner anywhere in the walk.
pub fn max_short_head_swap_gain<C: ArcCost>(c: &C, w: &[u32], pre: &Prefix, span: usize) -> f64 {
    let last = w.len().saturating_sub(2);
    let mut best = 0.0f64;
    for p in 0..=last {
        for q in p + 2..=(p + span).min(last) {
            best = best.max(head_swap_gain(c, w, pre, p, q));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path_cost::{walk_cost, Dense};

    fn inst(n: usize) -> Vec<f64> {
        (0..n * n).map(|k| ((k * 2654435761usize) % 1000) as f64 / 10.0).collect()
    }

    /// The three-block reversal's delta is the recomputed change for every cut quadruple of a
    /// closed walk, and it is the two head swaps' gains, negated.
    #[test]
    fn three_block_delta_matches_recompute() {
        let n = 10;
        let m = inst(n);
        let c = Dense { c: &m, n };
        let w: Vec<u32> = (0..n as u32).chain([0]).collect();
        let pre = {
            let mut p = Prefix::arcs_only();
            p.build(&c, &w);
            p
        };
        let base = walk_cost(&c, &w);
        let last = w.len() - 2;
        let mut seen = 0;
        for i in 0..=last {
            for j in i + 1..=last {
                for k in j + 1..=last {
                    for l in k + 1..=last {
                        let mut v = w[..=i].to_vec();
                        v.extend_from_slice(&w[k + 1..=l]);
                        v.extend_from_slice(&w[j + 1..=k]);
                        v.extend_from_slice(&w[i + 1..=j]);
                        v.extend_from_slice(&w[l + 1..]);
                        let d = three_blocks(&c, &w, &pre, i, j, k, l);
                        assert!((walk_cost(&c, &v) - base - d).abs() < 1e-9, "{i} {j} {k} {l}");
                        assert_eq!(d, -(head_swap_gain(&c, &w, &pre, i, k) + head_swap_gain(&c, &w, &pre, j, l)));
                        seen += 1;
                    }
                }
            }
        }
        assert_eq!(seen, 210);
    }

    /// The largest short head swap gain is that of some short swap (or 0), and no short swap
    /// gains more; a longer span can only raise it.
    #[test]
    fn max_short_head_swap_gain_bounds_every_short_swap() {
        let n = 12;
        let m = inst(n);
        let c = Dense { c: &m, n };
        let mut w: Vec<u32> = (0..n as u32).chain([0]).collect();
        let mut pre = Prefix::arcs_only();
        let mut rising = 0;
        for round in 0..40u32 {
            // A fixed permutation of the inner points per round: many walks, no RNG needed.
            w[1..n].rotate_left(round as usize % (n - 1));
            w.swap(1 + round as usize % (n - 2), 2 + (round as usize * 7) % (n - 2));
            pre.build(&c, &w);
            let last = w.len() - 2;
            let mut prev = 0.0;
            for span in 2..=6 {
                let g = max_short_head_swap_gain(&c, &w, &pre, span);
                let gains: Vec<f64> = (0..=last)
                    .flat_map(|p| (p + 2..=(p + span).min(last)).map(move |q| (p, q)))
                    .map(|(p, q)| head_swap_gain(&c, &w, &pre, p, q))
                    .collect();
                assert!(gains.iter().all(|&x| x <= g), "span {span}");
                assert!(g == 0.0 || gains.contains(&g), "span {span}");
                assert!(g >= prev);
                rising += (g > prev) as u32;
                prev = g;
            }
        }
        assert!(rising > 10, "{rising}");
    }

    /// After every kind of range change (reversals, rotations as Or-opt and block moves make
    /// them, point swaps, shuffles), through rebuilds of the tail too, the update from the old
    /// positions holds exactly what the update that reads the whole range holds, bit for bit,
    /// and reads only the arcs that are new in either direction.
    use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

    /// Counts its matrix reads.
    struct Counted<'a>(Dense<'a>, AtomicUsize);
    impl ArcCost for Counted<'_> {
        fn len(&self) -> usize {
            self.0.len()
        }
        fn c(&self, i: usize, j: usize) -> f64 {
            self.1.fetch_add(1, Relaxed);
            self.0.c(i, j)
        }
    }

    /// After reversals, rotations (an Or-opt move or block exchange, its moved part turned or
    /// not), point exchanges and shuffles, `update_moved` (by the old positions) and
    /// `update_pieces` (by the move's pieces) give the arcs and sums of a full read; the first
    /// reads little more than the new arcs, the second exactly the joins between its pieces.
    #[test]
    fn moved_and_piece_updates_are_the_reading_one() {
        let n = 40;
        let m = inst(n);
        let c = Counted(Dense { c: &m, n }, AtomicUsize::new(0));
        let mut w: Vec<u32> = (0..n as u32).chain([0]).collect();
        let (mut read, mut moved, mut pieced) = (Prefix::default(), Prefix::default(), Prefix::default());
        for pre in [&mut read, &mut moved, &mut pieced] {
            pre.build(&c, &w);
        }
        let mut pos: Vec<u32> = (0..n as u32).collect();
        let mut s = 99u64;
        let mut next = |k: usize| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 33) as usize % k
        };
        for step in 0..5000 {
            let lo = 1 + next(n - 1);
            let hi = lo + next(n - lo);
            let len = hi + 1 - lo;
            let before = w.clone();
            let pieces = match step % 5 {
                0 => {
                    w[lo..=hi].reverse();
                    vec![Piece { at: lo, from: lo, len, rev: true }]
                }
                k @ (1 | 4) => {
                    // The first r points move to the end, reversed on every fifth step (the
                    // reversed Or-opt move: a turned piece that does not stay in place).
                    let r = 1 + next(len);
                    w[lo..=hi].rotate_left(r % len);
                    let rev = k == 4;
                    if rev {
                        w[lo + len - r..=hi].reverse();
                    }
                    vec![Piece::kept(lo, lo + r, len - r), Piece { at: lo + len - r, from: lo, len: r, rev }]
                }
                2 if lo < hi => {
                    w.swap(lo, hi);
                    vec![Piece::kept(lo, hi, 1), Piece::kept(lo + 1, lo + 1, len - 2), Piece::kept(hi, lo, 1)]
                }
                _ => {
                    for q in (lo + 1..=hi).rev() {
                        w.swap(q, lo + next(q - lo + 1));
                    }
                    // Every point its own piece.
                    (lo..=hi).map(|p| Piece::kept(p, pos[w[p] as usize] as usize, 1)).collect()
                }
            };
            let new_arcs = (lo - 1..=hi)
                .filter(|&p| {
                    let (x, y) = (w[p], w[p + 1]);
                    !before.windows(2).any(|a| (a[0], a[1]) == (x, y) || (a[0], a[1]) == (y, x))
                })
                .count();
            read.update_range(&c, &w, lo, hi);
            c.1.store(0, Relaxed);
            moved.update_moved(&c, &w, &pos, lo, hi);
            // The anchor's arcs are found by position 0 only from the front.
            let reads = c.1.swap(0, Relaxed);
            assert!(reads <= 2 * (new_arcs + 1), "step {step}: {reads} reads for {new_arcs} new arcs");
            pieced.update_pieces(&c, &w, lo, hi, &pieces);
            let joins = 1 + pieces.iter().filter(|q| q.len > 0).count();
            // Debug builds check every arc against the matrix as well.
            if !cfg!(debug_assertions) {
                assert_eq!(c.1.load(Relaxed), 2 * joins, "step {step}: {pieces:?}");
            }
            for p in lo..=hi {
                pos[w[p] as usize] = p as u32;
            }
            for (pre, how) in [(&moved, "moved"), (&pieced, "pieces")] {
                assert_eq!((&pre.arc, &pre.rarc), (&read.arc, &read.rarc), "step {step}, {how}");
                assert_eq!((&pre.fwd, &pre.bwd), (&read.fwd, &read.bwd), "step {step}, {how}");
            }
        }
    }

    #[test]
    fn deltas_match_recompute() {
        let n = 9;
        let m = inst(n);
        let c = Dense { c: &m, n };
        let w: Vec<u32> = (0..n as u32).chain([0]).collect();
        let mut pre = Prefix::default();
        pre.build(&c, &w);
        let base = walk_cost(&c, &w);
        let len = w.len();
        // A rebuild from a position equals a build from scratch.
        let mut v = w.clone();
        v[4..7].reverse();
        let (mut part, mut full) = (pre.clone(), Prefix::default());
        part.rebuild_from(&c, &v, 3);
        full.build(&c, &v);
        assert_eq!((&part.fwd, &part.bwd, &part.arc), (&full.fwd, &full.bwd, &full.arc));
        // So does a range update, up to rounding, over many changes of random ranges.
        // An arcs-only prefix keeps the same arcs and no sums.
        let mut part = pre.clone();
        let mut lean = Prefix::arcs_only();
        lean.build(&c, &w);
        let mut v = w.clone();
        let mut s = 12345u64;
        for _ in 0..1000 {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let lo = 1 + (s >> 33) as usize % (n - 1);
            let hi = lo + (s >> 17) as usize % (n - lo);
            v[lo..=hi].reverse();
            part.update_range(&c, &v, lo, hi);
            lean.update_range(&c, &v, lo, hi);
            full.build(&c, &v);
            assert_eq!(part.arc, full.arc);
            assert_eq!(lean.arc, full.arc);
            assert!(lean.fwd.is_empty() && lean.bwd.is_empty() && !lean.has_sums());
            for (x, y) in part.fwd.iter().zip(&full.fwd).chain(part.bwd.iter().zip(&full.bwd)) {
                assert!((x - y).abs() < 1e-9, "{x} vs {y}");
            }
        }
        // The moves without reversal need only the arcs, which their updates keep.
        let mut lean = Prefix::arcs_only();
        lean.build(&c, &w);
        for i in 0..len - 3 {
            for j in i + 1..len - 2 {
                for k in j + 1..len - 1 {
                    let mut v = w.clone();
                    v[i + 1..=k].rotate_left(j - i);
                    let mut moved = lean.clone();
                    moved.exchange_blocks(&c, &v, i, j, k);
                    full.build(&c, &v);
                    assert_eq!(moved.arc, full.arc, "block exchange {i} {j} {k}");
                    for l in k + 1..len - 1 {
                        let mut v = w.clone();
                        reverse_block_order(&mut v[i + 1..=l], j - i, k - j);
                        let mut want = w[..=i].to_vec();
                        want.extend_from_slice(&w[k + 1..=l]);
                        want.extend_from_slice(&w[j + 1..=k]);
                        want.extend_from_slice(&w[i + 1..=j]);
                        want.extend_from_slice(&w[l + 1..]);
                        assert_eq!(v, want, "block order {i} {j} {k} {l}");
                        let mut moved = lean.clone();
                        moved.reorder_blocks(&c, &v, i, j, k, l);
                        full.build(&c, &v);
                        assert_eq!(moved.arc, full.arc, "block reorder {i} {j} {k} {l}");
                    }
                    if i >= 1 {
                        let mut v = w.clone();
                        v.swap(i, k);
                        let mut moved = lean.clone();
                        moved.exchange_points(&c, &v, i, k);
                        full.build(&c, &v);
                        assert_eq!(moved.arc, full.arc, "point exchange {i} {k}");
                    }
                }
            }
        }
        for i in 1..len - 1 {
            for j in i + 1..len - 1 {
                assert_eq!(exchange(&c, &w, &lean, i, j), exchange(&c, &w, &pre, i, j));
                for k in j + 1..len - 1 {
                    assert_eq!(swap_segments(&c, &w, &lean, i, j, k), swap_segments(&c, &w, &pre, i, j, k));
                }
                let mut v = w.clone();
                v[i..=j].reverse();
                let d = two_opt(&c, &w, &pre, i, j);
                assert!((walk_cost(&c, &v) - base - d).abs() < 1e-9);
                let mut v = w.clone();
                v.swap(i, j);
                let d = exchange(&c, &w, &pre, i, j);
                assert!((walk_cost(&c, &v) - base - d).abs() < 1e-9);
                for k in j + 1..len - 1 {
                    let mut v = w.clone();
                    v[i + 1..=k].rotate_left(j - i);
                    let d = swap_segments(&c, &w, &pre, i, j, k);
                    assert!((walk_cost(&c, &v) - base - d).abs() < 1e-9);
                }
            }
        }
    }
}
