//! Lower bounds on the optimal tour or path. Open paths are bounded as tours through a zero-cost dummy node.

pub mod arborescence;
pub mod assignment;

use crate::matrix::CostMatrix;
use crate::path::Objective;

/// The dense `N x N` cost matrix of the tour problem: the matrix itself (tour) or the matrix
/// plus a dummy node joined at cost 0 (path); self-loops are `+inf`.
pub fn tour_matrix(m: &CostMatrix, obj: Objective) -> (usize, Vec<f64>) {
    let n = m.n();
    let big_n = if obj == Objective::Path { n + 1 } else { n };
    let mut w = vec![0.0; big_n * big_n];
    for i in 0..big_n {
        for j in 0..big_n {
            w[i * big_n + j] = if i == j {
                f64::INFINITY
            } else if i == n || j == n {
                0.0
            } else {
                m.get(i, j)
            };
        }
    }
    (big_n, w)
}

/// The bounds printed by `phasetsp bound` (JSON keys `assignment`, `lagrangian`, `seconds`).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Bounds {
    /// Assignment-problem bound.
    pub assignment: f64,
    /// Lagrangian 1-arborescence bound (null when no ascent step fitted the time and memory budget).
    pub lagrangian: f64,
    /// Wall-clock seconds for both.
    pub seconds: f64,
}

/// Computes both bounds.
pub fn bounds(m: &CostMatrix, obj: Objective) -> crate::Result<Bounds> {
    let t0 = std::time::Instant::now();
    // The tour matrix, the assignment's copy, the ascent's costs and the arborescence's
    // workspace (costs and arcs): five matrices' worth, refused up front if they cannot fit.
    crate::matrix::build::check_fits(m.n() + usize::from(obj == Objective::Path), 5, None)?;
    let (n, w) = tour_matrix(m, obj);
    let ap = assignment::Assignment::solve(n, &w).ok_or_else(|| crate::Error::Refused("no assignment exists".into()))?;
    let assignment = ap.cost(&w);
    let lagrangian = arborescence::lagrangian_bound(n, &w, &ap, t0, arborescence::BUDGET);
    Ok(Bounds { assignment, lagrangian, seconds: t0.elapsed().as_secs_f64() })
}
