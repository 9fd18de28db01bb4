//! Segment exchange (orientation-preserving 3-opt, "or-3opt"): `A B C D -> A C B D`, two
//! adjacent blocks of the walk change places ([`Move::Swap`]). The only 3-opt move that keeps
//! every arc's direction, which matters where reversed arcs cost differently. Each evaluation
//! reads its two new candidate arcs' costs beside the lists; with gain pruning it follows
//! Lin-Kernighan's positive-gain rule, losing no improving exchange.

use super::neighbours::Neighbours;
use super::tour::{Move, Tour};
use phasetsp_kernels::delta;
use phasetsp_kernels::path_cost::ArcCost;

/// Best improving segment exchange `A B C D -> A C B D` (cuts after positions `i < j < k`)
/// in which node `a` ends one of the three cut arcs. The other cuts come from neighbour lists:
/// each new arc (`w_i -> w_{j+1}`, `w_k -> w_{i+1}`, `w_j -> w_{k+1}`) must join near nodes.
pub fn evaluate<C: ArcCost>(t: &Tour<'_, C>, a: u32, nb: &Neighbours) -> Option<(f64, Move)> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::testing::{int_matrix, pruned_lists};
    use phasetsp_kernels::path_cost::Dense;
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
                let (p, q) = (evaluate(&t, a, &plain).map(|b| b.0), evaluate(&t, a, &sorted).map(|b| b.0));
                assert_eq!(p, q, "node {a}");
                found += p.is_some() as u32;
            }
        }
        assert!(found > 100, "{found} improving exchanges");
    }
}
