//! Karp-Steele patching: solve the assignment problem (a cover of the nodes by subtours),
//! then repeatedly merge the largest subtour with another by the cheapest exchange of two
//! arcs `a -> a'`, `b -> b'` for `a -> b'`, `b -> a'`. On instances whose assignment bound is
//! tight (phase-space energy costs) this starts local search very close to optimal.

use crate::bound::assignment::{cycles, Assignment};
use crate::bound::tour_matrix;
use crate::matrix::CostMatrix;
use crate::path::Objective;

/// A patched tour as an order of the real nodes (open paths: cut at the dummy), or `None` if
/// the assignment problem has no solution.
pub fn patched_order(m: &CostMatrix, obj: Objective) -> Option<Vec<u32>> {
    let (big, w) = tour_matrix(m, obj);
    let ap = Assignment::solve(big, &w)?;
    Some(patch(m.n(), obj, big, &w, &ap))
}

/// Patches a solved assignment `ap` of the tour matrix `w` (`big x big`, from
/// [`tour_matrix`] for `n` real nodes) into one tour, returned as an order of the real nodes.
pub fn patch(n: usize, obj: Objective, big: usize, w: &[f64], ap: &Assignment) -> Vec<u32> {
    let mut succ = ap.successors();
    let mut comp = vec![0usize; big];
    loop {
        let cyc = cycles(&succ);
        if cyc.len() <= 1 {
            break;
        }
        for (k, c) in cyc.iter().enumerate() {
            for &v in c {
                comp[v] = k;
            }
        }
        let main = (0..cyc.len()).max_by_key(|&k| cyc[k].len()).unwrap();
        let mut best = (f64::INFINITY, 0, 0);
        for &a in &cyc[main] {
            let a2 = succ[a];
            for b in 0..big {
                if comp[b] == main {
                    continue;
                }
                let b2 = succ[b];
                let d = w[a * big + b2] + w[b * big + a2] - w[a * big + a2] - w[b * big + b2];
                if d < best.0 {
                    best = (d, a, b);
                }
            }
        }
        let (_, a, b) = best;
        let (a2, b2) = (succ[a], succ[b]);
        succ[a] = b2;
        succ[b] = a2;
    }
    let start = if obj == Objective::Path { n } else { 0 };
    let mut order = Vec::with_capacity(big);
    if obj == Objective::Tour {
        order.push(0);
    }
    let mut x = succ[start];
    while x != start {
        order.push(x as u32);
        x = succ[x];
    }
    order
}
