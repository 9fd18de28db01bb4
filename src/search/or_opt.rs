//! Or-opt: move a segment of 1 to 3 points elsewhere, optionally reversed. Insertion points
//! come from the in-neighbour list of the segment's new head; deltas are O(1).

use super::neighbours::Neighbours;
use super::tour::{Move, Tour};
use phasetsp_kernels::delta::{self, Piece};
use phasetsp_kernels::path_cost::ArcCost;

/// Longest segment moved.
pub const MAX_SEGMENT: usize = 3;

/// Best improving move of a segment that starts or ends at `a`: insertion points `x -> y`
/// where `x` is an in-neighbour of the segment's new head or `y` an out-neighbour of its new
/// tail.
pub fn evaluate<C: ArcCost>(t: &Tour<'_, C>, a: u32, nb: &Neighbours) -> Option<(f64, Move)> {
    let pa = t.pos[a as usize] as usize;
    let last = t.w.len() - 2;
    if pa == 0 || pa > last {
        return None;
    }
    let mut best: Option<(f64, Move)> = None;
    for len in 1..=MAX_SEGMENT {
        for (i, j) in [(pa, pa + len - 1), (pa.saturating_sub(len - 1), pa)] {
            if i < 1 || j > last || (len == 1 && i != pa) {
                continue;
            }
            for rev in [false, true] {
                if rev && len == 1 {
                    continue;
                }
                let (head, tail) = if rev { (t.w[j], t.w[i]) } else { (t.w[i], t.w[j]) };
                // Pruned: only insertion arcs x -> y that the new arc next to them undercuts
                // (x -> head or tail -> y cheaper than x -> y).
                let c = |x: u32, y: u32| t.c.c(x as usize, y as usize);
                let before = nb
                    .ins(head)
                    .iter()
                    .map(|&x| t.pos[x as usize] as usize)
                    .filter(|&k| k <= last && (!nb.prune || c(t.w[k], head) < t.pre.arc[k]));
                let after = nb
                    .out(tail)
                    .iter()
                    .map(|&y| (t.pos[y as usize] as usize).wrapping_sub(1))
                    .filter(|&k| k <= last && (!nb.prune || c(tail, t.w[k + 1]) < t.pre.arc[k]));
                for k in before.chain(after) {
                    if k + 1 >= i && k <= j || k > last {
                        continue;
                    }
                    let g = delta::or_opt(t.c, &t.w, &t.pre, i, j, k, rev);
                    if g < -t.eps() && best.is_none_or(|(b, _)| g < b) {
                        best = Some((g, Move::Segment { i, j, k, rev }));
                    }
                }
            }
        }
    }
    best
}

/// Applies a segment move in place.
pub fn apply<C: ArcCost>(t: &mut Tour<'_, C>, i: usize, j: usize, k: usize, rev: bool) {
    let len = j - i + 1;
    // The segment and the stretch it crosses, each a piece of the walk before the move.
    let (lo, hi, s0, pieces) = if k > j {
        t.w[i..=k].rotate_left(len);
        let s0 = k + 1 - len;
        (i, k, s0, [Piece::kept(i, j + 1, k - j), Piece { at: s0, from: i, len, rev }])
    } else {
        t.w[k + 1..=j].rotate_right(len);
        (k + 1, j, k + 1, [Piece { at: k + 1, from: i, len, rev }, Piece::kept(k + 1 + len, k + 1, i - k - 1)])
    };
    if rev {
        t.w[s0..s0 + len].reverse();
    }
    t.reindex_pieces(lo, hi, &pieces);
}
