//! Test fixtures shared by the search modules' unit tests.

use super::neighbours::Neighbours;
use phasetsp_kernels::path_cost::Dense;
use rand::Rng;

/// An `n x n` matrix of integer costs `1..hi` (many ties), zero diagonal.
pub fn int_matrix(n: usize, hi: u32, rng: &mut impl Rng) -> Vec<f64> {
    (0..n * n).map(|k| if k / n == k % n { 0.0 } else { rng.gen_range(1..hi) as f64 }).collect()
}

/// Loose-bound lists as ILS builds them on plateau instances: reduced-cost lists (from
/// made-up duals) with tie-completed plain ones, gain-pruned.
pub fn pruned_lists(c: &Dense<'_>) -> Neighbours {
    let (u, v) = (vec![0.5; c.n], vec![0.25; c.n]);
    Neighbours::reduced(c, 4, &u, &v).union(Neighbours::tied(c, 2, 9)).with_prune(true)
}
