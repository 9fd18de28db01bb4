//! Local search: the moves' evaluations and the descent that applies them, with don't-look
//! bits (a node is looked at again only after a move touched it).
//!
//! Each evaluation returns the best improving move through one node and its delta, and
//! changes nothing ([`Tour::apply`] applies it). [`MoveSet`] says which moves a search uses:
//! 2-opt, Or-opt, the segment and point exchanges, and the three-block reversal.

use super::neighbours::Neighbours;
use super::tour::{Move, Tour};
use super::{or_opt, two_opt, Stop};
use phasetsp_kernels::delta;
use phasetsp_kernels::path_cost::ArcCost;
use std::collections::VecDeque;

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
    /// cheaper arcs next to a node's arc (`eval_reorder`).
    pub reorder: bool,
    /// How much the long head swap of a three-block reversal found from one of its own cuts
    /// may lose (and its arc out of the node cost more than the arc it replaces), for a short
    /// partner beside its far cut to make up: part (2) of `eval_reorder`. 0 in the constants;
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
    /// swaps through the node (part (2) of `eval_reorder`) are searched only where the short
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
            for (&f, &cfb) in nb.ins(b).iter().zip(nb.ins_c(b)) {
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
            for (&x, &cxe) in nb.ins(e).iter().zip(nb.ins_c(e)) {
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
            for (&d, &cdg) in nb.ins(g).iter().zip(nb.ins_c(g)) {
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
    if !(nb.sorted() && nb.prune) {
        for &y in nb.out(pred).iter().chain(nb.ins(succ)) {
            consider(pos(y));
        }
        return best;
    }
    for (y, _) in nb.out_below(pred, t.pre.arc[pa - 1]).chain(nb.ins_below(succ, t.pre.arc[pa])) {
        consider(pos(y));
    }
    for (&x, &cx) in nb.ins(a).iter().zip(nb.ins_c(a)) {
        let px = pos(x);
        if px <= last && cx < t.pre.arc[px] {
            consider(px + 1);
        }
    }
    for (&z, &cz) in nb.out(a).iter().zip(nb.out_c(a)) {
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

/// Longest short head swap of a three-block reversal (`eval_reorder`), in positions. On 6D
/// N=3 time at 1 s (2 threads, seeds 1-32) the mean best is 698.004 with 6, against 698.166
/// without the move, 698.249 with 4, 698.014 with 8 and 698.051 with 10; at 4 every kick
/// pays for the move while it finds too few of the reversals that pay.
pub const REORDER_SPAN: usize = 6;

/// Farthest the run swap of `eval_reorder` looks for the end of a run: on 6D time the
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
            consider(two_opt::evaluate(t, a, nb.out(a)));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::testing::{int_matrix, pruned_lists};
    use phasetsp_kernels::path_cost::{walk_cost, Dense};
    use rand::seq::SliceRandom;
    use rand::SeedableRng;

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
            let mut a = plain.out(x as u32).to_vec();
            let mut b = sorted.out(x as u32).to_vec();
            a.sort_unstable();
            b.sort_unstable();
            assert_eq!(a, b, "out {x}");
            assert!(sorted.out_c(x as u32).windows(2).all(|p| p[0] <= p[1]) && sorted.ins_c(x as u32).windows(2).all(|p| p[0] <= p[1]));
            assert!(sorted.out(x as u32).iter().zip(sorted.out_c(x as u32)).all(|(&y, &cy)| cy == m[x * n + y as usize]));
            assert!(sorted.ins(x as u32).iter().zip(sorted.ins_c(x as u32)).all(|(&y, &cy)| cy == m[y as usize * n + x]));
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
        let out = |x: u32, y: u32| nb.out(x).contains(&y);
        let ins = |x: u32, y: u32| nb.ins(y).contains(&x);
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
        let unpruned = |nb: Neighbours| nb.with_prune(false);
        for nb in [pruned_lists(&c), pruned_lists(&c).by_cost(), unpruned(pruned_lists(&c))] {
            for round in 0..60 {
                order.shuffle(&mut rng);
                let t = Tour::arcs_only(&c, &order, 1e-9);
                let slack = [0.0, 1.5, 3.0][round % 3];
                let last = t.w.len() - 2;
                let (w, arc) = (&t.w, &t.pre.arc);
                let hs = |x: usize, y: usize| arc[x] + arc[y] - cost(w[x], w[y + 1]) - cost(w[y], w[x + 1]);
                let listed = |x: u32, y: u32, below: f64| nb.out(x).contains(&y) && (!nb.prune || cost(x, y) < below);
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
            let nb = Neighbours::new(&c, n - 1).with_prune(true);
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
