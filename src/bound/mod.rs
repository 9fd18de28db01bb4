//! Lower bounds on the optimal tour or path. Open paths are bounded as tours through a zero-cost dummy node.

pub mod arborescence;
pub mod assignment;

use crate::matrix::CostMatrix;
use crate::path::Objective;

/// The dense `N x N` cost matrix of the tour problem: the matrix itself (tour) or the matrix
/// plus a dummy node joined at cost 0 (path); self-loops are `+inf`, except for a tour of one
/// node, whose only tour has no arc: its self-loop costs 0, so that it has an assignment.
pub fn tour_matrix(m: &CostMatrix, obj: Objective) -> (usize, Vec<f64>) {
    use rayon::prelude::*;
    let n = m.n();
    let big_n = if obj == Objective::Path { n + 1 } else { n };
    let mut w = vec![0.0; big_n * big_n];
    // Row copies, in parallel (at 4,097 nodes the copy and the first touch of its pages took
    // 0.08-0.27 s element by element on one thread); the dummy's row and column stay 0.
    w.par_chunks_mut(big_n).enumerate().for_each(|(i, row)| {
        if i < n {
            row[..n].copy_from_slice(&m.data()[i * n..(i + 1) * n]);
        }
        row[i] = if big_n == 1 { 0.0 } else { f64::INFINITY };
    });
    (big_n, w)
}

/// Dense `N x N` arrays of 8-byte entries that the Lagrangian bound holds at once (in `bound`
/// and in branch and bound): the tour matrix, its transpose, and the arborescence's workspace
/// (costs and arcs). The assignment problem works in place.
pub const WORK_COPIES: u128 = 4;

/// Refuses, before anything is allocated, a bound computation on `m` whose [`WORK_COPIES`]
/// dense copies of the tour matrix would not fit in `limit` (or in the memory available).
pub fn check_room(what: &str, m: &CostMatrix, obj: Objective, limit: Option<u128>) -> crate::Result<()> {
    let big = m.n() + usize::from(obj == Objective::Path);
    let what = format!("{what} ({WORK_COPIES} copies of the {big} x {big} tour matrix)");
    crate::matrix::build::check_copies(&what, big, WORK_COPIES, limit)
}

/// The bounds printed by `phasetsp bound` (JSON keys `assignment`, `lagrangian`,
/// `lagrangian_steps`, `seconds`).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Bounds {
    /// Assignment-problem bound.
    pub assignment: f64,
    /// Lagrangian 1-arborescence bound (null when no ascent step fitted the time budget).
    pub lagrangian: f64,
    /// Subgradient steps the ascent took (it stops at its step cap, its time budget, or when
    /// the step size has shrunk to nothing).
    pub lagrangian_steps: usize,
    /// Wall-clock seconds for both.
    pub seconds: f64,
}

/// Limits of the Lagrangian ascent.
#[derive(Clone, Copy, Debug)]
pub struct Ascent {
    /// Wall-clock budget from the start of [`bounds_with`] (assignment included).
    pub budget: std::time::Duration,
    /// Subgradient steps at most: a cap that binds before the budget makes the bound
    /// independent of the machine's speed.
    pub max_steps: usize,
    /// Memory cap in bytes (`--max-memory`); `None`: the memory available.
    pub max_memory: Option<u128>,
}

impl Default for Ascent {
    fn default() -> Self {
        Ascent { budget: arborescence::BUDGET, max_steps: arborescence::MAX_ITER, max_memory: None }
    }
}

/// Computes both bounds with the default ascent limits (10 s, 400 steps).
pub fn bounds(m: &CostMatrix, obj: Objective) -> crate::Result<Bounds> {
    bounds_with(m, obj, Ascent::default())
}

/// Computes both bounds.
pub fn bounds_with(m: &CostMatrix, obj: Objective, ascent: Ascent) -> crate::Result<Bounds> {
    let t0 = std::time::Instant::now();
    check_room("the bound computation", m, obj, ascent.max_memory)?;
    let (n, w) = tour_matrix(m, obj);
    let ap = assignment::Assignment::solve(n, &w).ok_or_else(|| crate::Error::Refused("no assignment exists".into()))?;
    let assignment = ap.cost(&w);
    let (lagrangian, lagrangian_steps) = arborescence::lagrangian_bound(n, &w, &ap, t0, ascent.budget, ascent.max_steps);
    Ok(Bounds { assignment, lagrangian, lagrangian_steps, seconds: t0.elapsed().as_secs_f64() })
}
