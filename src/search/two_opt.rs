//! Asymmetric 2-opt: reverse a segment `w[i..=j]`. The reversed segment's cost comes from the
//! forward and backward prefix sums, so each evaluation is O(1); candidates come from the
//! out-neighbour list of the node before the segment.

use super::tour::{Move, Tour};
use phasetsp_kernels::delta::{self, Piece};
use phasetsp_kernels::path_cost::ArcCost;

/// Best improving reversal that makes `a -> d` an arc, `d` from `a`'s out-neighbours.
pub fn evaluate<C: ArcCost>(t: &Tour<'_, C>, a: u32, out: &[u32]) -> Option<(f64, Move)> {
    let i = t.pos[a as usize] as usize + 1;
    let last = t.w.len() - 2;
    let mut best: Option<(f64, Move)> = None;
    for &d in out {
        let j = t.pos[d as usize] as usize;
        if j <= i || j > last || i > last {
            continue;
        }
        let g = delta::two_opt(t.c, &t.w, &t.pre, i, j);
        if g < -t.eps() && best.is_none_or(|(b, _)| g < b) {
            best = Some((g, Move::Reverse { i, j }));
        }
    }
    best
}

/// Applies a reversal in place.
pub fn apply<C: ArcCost>(t: &mut Tour<'_, C>, i: usize, j: usize) {
    t.w[i..=j].reverse();
    t.reindex_pieces(i, j, &[Piece { at: i, from: i, len: j + 1 - i, rev: true }]);
}
