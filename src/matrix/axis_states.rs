//! The distinct `(x, v)` states each axis of a point set takes, and every point's state per
//! axis. On a rectangular grid an axis has only N^2 states (16 at N = 4) while the matrix has
//! N^(2m) arcs, so the per-axis end-acceleration windows of the exact model can be computed
//! once per pair of states and looked up per arc (no square roots in the arc loop), and each
//! axis's energy once per pair and per duration that can occur; so can, for the paper model,
//! the steps of its duration search at which each axis keeps to the limit.
//!
//! ```
//! use phasetsp::matrix::axis_states::AxisStates;
//! use phasetsp::space::{GridKind, Points};
//! let rect = Points::grid(6, 3, GridKind::Rect, 0, None).unwrap();
//! let s = AxisStates::of(&rect).unwrap();
//! assert_eq!(s.count(0), 9);
//! // Random points have as many states as points: nothing to tabulate.
//! assert!(AxisStates::of(&Points::grid(6, 3, GridKind::Random, 1, None).unwrap()).is_none());
//! ```

use crate::space::Points;
use phasetsp_kernels::trajectory::AxisWindows;
use std::collections::HashMap;

/// Most states per axis that are tabulated (a table of at most 4,096 window pairs per axis).
pub const MAX_STATES: usize = 64;

/// Per-axis state numbering of a point set.
pub struct AxisStates {
    k: usize,
    /// `ids[i * k + a]`: the state of point `i` on axis `a`.
    ids: Vec<u8>,
    /// `vals[a][s]`: the `(x, v)` of state `s` of axis `a`.
    vals: Vec<Vec<(f64, f64)>>,
}

impl AxisStates {
    /// The states, or `None` when some axis takes more than [`MAX_STATES`] of them.
    pub fn of(points: &Points) -> Option<AxisStates> {
        let k = points.dim() / 2;
        let n = points.len();
        let mut ids = vec![0u8; n * k];
        let mut vals = vec![Vec::new(); k];
        for (a, vals) in vals.iter_mut().enumerate() {
            // Keyed by the bits: equal states are equal floats (a grid's values are computed once).
            let mut seen: HashMap<(u64, u64), u8> = HashMap::new();
            for i in 0..n {
                let p = points.point(i);
                let (x, v) = (p[a], p[k + a]);
                let next = seen.len();
                let id = *seen.entry((x.to_bits(), v.to_bits())).or_insert_with(|| {
                    vals.push((x, v));
                    next as u8
                });
                if seen.len() > MAX_STATES {
                    return None;
                }
                ids[i * k + a] = id;
            }
        }
        Some(AxisStates { k, ids, vals })
    }

    /// Number of states of axis `a`.
    pub fn count(&self, a: usize) -> usize {
        self.vals[a].len()
    }

    /// Every point's states: point `i`'s on axis `a` at `i * k + a`, for `k` axes.
    pub fn ids(&self) -> &[u8] {
        &self.ids
    }

    /// Point `i`'s states, one per axis.
    #[inline]
    pub fn of_point(&self, i: usize) -> &[u8] {
        &self.ids[i * self.k..(i + 1) * self.k]
    }

    /// Every move `(x0, v0, x1, v1)` between two states of axis `a`, the one from state `s` to
    /// state `t` at `s * count(a) + t` (the order of every per-pair table).
    pub fn pairs(&self, a: usize) -> impl Iterator<Item = (f64, f64, f64, f64)> + '_ {
        let vals = &self.vals[a];
        vals.iter().flat_map(move |&(x0, v0)| vals.iter().map(move |&(x1, v1)| (x0, v0, x1, v1)))
    }

    /// Per axis, the windows of every move between two of its states:
    /// `tables[a][s * count(a) + t]` for the move from state `s` to state `t`.
    pub fn windows(&self, amax: f64) -> Vec<Vec<AxisWindows>> {
        (0..self.vals.len()).map(|a| self.pairs(a).map(|(x0, v0, x1, v1)| AxisWindows::new(x0, v0, x1, v1, amax)).collect()).collect()
    }
}
