//! The three-block reversal `A X Y Z B -> A Z Y X B` ([`Move::Reorder`], the asymmetric double
//! bridge): two head swaps, neither of which alone leaves a path, so no sequence of improving
//! exchanges reaches it. It is searched with one of its head swaps short ([`REORDER_SPAN`]
//! positions, or across a run of cheaper arcs), from either end ([`evaluate`]).

use super::neighbours::Neighbours;
use super::tour::{Move, Tour};
use phasetsp_kernels::delta;
use phasetsp_kernels::path_cost::ArcCost;

/// Longest short head swap of a three-block reversal ([`evaluate`]), in positions. On 6D
/// N=3 time at 1 s (2 threads, seeds 1-32) the mean best is 698.004 with 6, against 698.166
/// without the move, 698.249 with 4, 698.014 with 8 and 698.051 with 10; at 4 every kick
/// pays for the move while it finds too few of the reversals that pay.
pub const REORDER_SPAN: usize = 6;

/// Farthest the run swap of [`evaluate`] looks for the end of a run: on 6D time the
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
/// [`MoveSet::reorder_last`](super::local::MoveSet::reorder_last).
pub fn evaluate<C: ArcCost>(t: &Tour<'_, C>, a: u32, nb: &Neighbours, span: usize, slack: f64, short_first: bool) -> Option<(f64, Move)> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::testing::{int_matrix, pruned_lists};
    use phasetsp_kernels::path_cost::{walk_cost, Dense};
    use rand::seq::SliceRandom;
    use rand::SeedableRng;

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
                if let Some((g, mv)) = evaluate(&t, a, &nb, 6, slack, false) {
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
                    let got = evaluate(&t, a, &nb, span, slack, false).map(|b| b.0);
                    assert_eq!(got, want, "node {a}");
                    found += got.is_some() as u32;
                    // Short first: part (1)'s best where it has one, else the whole rule's.
                    let got = evaluate(&t, a, &nb, span, slack, true).map(|b| b.0);
                    assert_eq!(got, want1.or(want), "node {a}, short first");
                    second += (want1.is_some() && want1 != want) as u32;
                }
            }
        }
        assert!(found > 100 && second > 10, "{found} improving reversals, {second} where part (1)'s best is not the best");
    }
}
