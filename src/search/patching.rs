//! Karp-Steele patching: solve the assignment problem (a cover of the nodes by subtours),
//! then repeatedly merge the largest subtour with another by the cheapest exchange of two
//! arcs `a -> a'`, `b -> b'` for `a -> b'`, `b -> a'`. On instances whose assignment bound is
//! tight (phase-space energy costs) this starts local search very close to optimal.

use crate::bound::assignment::{cycles, Assignment};
use crate::bound::tour_matrix;
use crate::matrix::CostMatrix;
use crate::path::Objective;
use phasetsp_kernels::path_cost::{ArcCost, Dense};

/// A patched tour as an order of the real nodes (open paths: cut at the dummy), or `None` if
/// the assignment problem has no solution.
pub fn patched_order(m: &CostMatrix, obj: Objective) -> Option<Vec<u32>> {
    let (big, w) = tour_matrix(m, obj);
    let ap = Assignment::solve(big, &w)?;
    Some(patch(m.n(), obj, &Dense { c: &w, n: big }, &ap))
}

/// Patches a solved assignment `ap` of the tour matrix `w` (`big x big`, as from
/// [`tour_matrix`] for `n` real nodes; its diagonal is never read) into one tour, returned as
/// an order of the real nodes. The costs come through [`ArcCost`] so that patching can read
/// the byte-index matrix where there is one: at 4,097 points its random reads of 8-byte
/// entries (134 MB) took 0.2-0.3 s, enough to carry a 1 s run past its deadline.
pub fn patch<C: ArcCost>(n: usize, obj: Objective, w: &C, ap: &Assignment) -> Vec<u32> {
    patch_counted(n, obj, w, ap).0
}

/// [`patch`], with the arc-cost reads it made.
pub fn patch_counted<C: ArcCost>(n: usize, obj: Objective, w: &C, ap: &Assignment) -> (Vec<u32>, u64) {
    patch_by(n, obj, w, |a, j| w.c(a, j), ap)
}

/// [`patch_counted`] with the transpose of `w` beside it (`wt.c(j, a)` is `w.c(a, j)`): every
/// exchange reads one cost from the row of the node outside the main cycle and one from a
/// column, which the transpose turns into a row. The same tour and reads; at 15,626 nodes
/// (6D N=5 time, the byte matrices) the column reads in place were a cache miss each.
pub fn patch_counted_transposed<C: ArcCost>(n: usize, obj: Objective, w: &C, wt: &C, ap: &Assignment) -> (Vec<u32>, u64) {
    patch_by(n, obj, w, |a, j| wt.c(j, a), ap)
}

/// Patching with `col(a, j)` for `w.c(a, j)` where `j` is fixed and `a` runs over the main
/// cycle.
fn patch_by<C: ArcCost>(n: usize, obj: Objective, w: &C, col: impl Fn(usize, usize) -> f64 + Sync, ap: &Assignment) -> (Vec<u32>, u64) {
    let big = w.len();
    let mut reads = big as u64;
    let mut succ = ap.successors();
    let cyc = cycles(&succ);
    let mut comp = vec![0usize; big];
    for (k, c) in cyc.iter().enumerate() {
        for &v in c {
            comp[v] = k;
        }
    }
    let main = (0..cyc.len()).max_by_key(|&k| cyc[k].len()).unwrap_or(0);
    let mut inmain: Vec<bool> = comp.iter().map(|&k| k == main).collect();
    let mut members: Vec<usize> = cyc.get(main).cloned().unwrap_or_default();
    // Exchanging a -> a' and b -> b' for a -> b' and b -> a' merges b's cycle into a's. The
    // arcs kept, `arc[v]` = c(v, succ[v]), save two of its four random reads.
    let mut arc: Vec<f64> = (0..big).map(|v| w.c(v, succ[v])).collect();
    let gain = |succ: &[usize], arc: &[f64], a: usize, b: usize| col(a, succ[b]) + w.c(b, succ[a]) - arc[a] - arc[b];
    // best[b]: the cheapest exchange of outside node b with a node of the main cycle. Kept up to
    // date as the main cycle grows, so the whole patching costs O(n^2), not O(n^2) per merge.
    let mut best = vec![(f64::INFINITY, usize::MAX); big];
    // Lowers best[b] to the cheapest exchange with any of `partners`; returns the reads.
    let relax = |best: &mut (f64, usize), succ: &[usize], arc: &[f64], b: usize, partners: &mut dyn Iterator<Item = usize>| {
        let mut r = 0;
        for a in partners {
            r += 2;
            let d = gain(succ, arc, a, b);
            if d < best.0 {
                *best = (d, a);
            }
        }
        r
    };
    reads += outside(&mut best, &inmain, |x, bx| relax(bx, &succ, &arc, x, &mut members.iter().copied()));
    let mut left = big - members.len();
    while left > 0 {
        let b = (0..big).filter(|&b| !inmain[b]).min_by(|&x, &y| best[x].0.total_cmp(&best[y].0).then(x.cmp(&y))).expect("outside node");
        // Every exchange infinite (a matrix of forbidden arcs): any partner keeps the walk whole.
        let a = if best[b].1 == usize::MAX { members[0] } else { best[b].1 };
        let (a2, b2) = (succ[a], succ[b]);
        succ[a] = b2;
        succ[b] = a2;
        reads += 2;
        arc[a] = w.c(a, b2);
        arc[b] = w.c(b, a2);
        let joined = cyc[comp[b]].clone();
        for &v in &joined {
            inmain[v] = true;
        }
        left -= joined.len();
        members.extend_from_slice(&joined);
        reads += outside(&mut best, &inmain, |x, bx| {
            if bx.1 == a {
                // Its best partner's successor changed: recompute over the whole main cycle.
                *bx = (f64::INFINITY, usize::MAX);
                relax(bx, &succ, &arc, x, &mut members.iter().copied())
            } else {
                relax(bx, &succ, &arc, x, &mut joined.iter().copied().chain([a]))
            }
        });
    }
    (crate::path::from_successors(&succ, n, obj), reads)
}

/// Nodes past which [`outside`] runs in parallel (below, rayon's overhead outweighs the work).
const PARALLEL_MIN: usize = 4096;

/// Applies `f(x, &mut best[x])` to every node outside the main cycle, in parallel on large
/// instances (each node's entry is its own, so the result does not depend on the threads: at
/// 15,626 nodes patching took 0.9-2.3 s on one thread); returns the sum of what `f` returns.
fn outside(best: &mut [(f64, usize)], inmain: &[bool], f: impl Fn(usize, &mut (f64, usize)) -> u64 + Sync) -> u64 {
    use rayon::prelude::*;
    if best.len() < PARALLEL_MIN {
        return best.iter_mut().enumerate().filter(|(x, _)| !inmain[*x]).map(|(x, bx)| f(x, bx)).sum();
    }
    best.par_iter_mut().enumerate().filter(|(x, _)| !inmain[*x]).map(|(x, bx)| f(x, bx)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Patching with the transposed copy beside the costs reads the same exchanges: the same
    /// tour and the same count of reads, on byte matrices with many subtours to merge.
    #[test]
    fn the_transposed_copy_patches_alike() {
        use phasetsp_kernels::classed::Classed;
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(12);
        for n in [30, 150] {
            let w: Vec<f64> = (0..n * n).map(|k| if k / n == k % n { 0.0 } else { rng.gen_range(1..12) as f64 * 0.25 }).collect();
            let ap = Assignment::solve(n, &w).unwrap();
            assert!(cycles(&ap.successors()).len() > 3, "n = {n}: too few subtours to patch");
            let k = Classed::new(&Dense { c: &w, n }).unwrap();
            let kt = crate::matrix::classed::transposed(&k);
            for obj in [Objective::Tour, Objective::Path] {
                let real = if obj == Objective::Path { n - 1 } else { n };
                assert_eq!(patch_counted(real, obj, &k, &ap), patch_counted_transposed(real, obj, &k, &kt, &ap), "n = {n}, {obj:?}");
            }
        }
    }

    /// Past `PARALLEL_MIN` nodes the scan touches exactly the nodes outside the main cycle,
    /// each once, and sums what they return, as the sequential scan does, on any thread count.
    #[test]
    fn the_parallel_scan_is_the_sequential_one() {
        let n = PARALLEL_MIN + 37;
        let inmain: Vec<bool> = (0..n).map(|x| x % 3 == 0).collect();
        let f = |x: usize, b: &mut (f64, usize)| {
            *b = (b.0.min(x as f64 * 0.5), x);
            (x % 7) as u64
        };
        let mut want = vec![(f64::INFINITY, usize::MAX); n];
        let mut sum = 0;
        for x in (0..n).filter(|&x| !inmain[x]) {
            sum += f(x, &mut want[x]);
        }
        for threads in [1, 2, 5] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mut best = vec![(f64::INFINITY, usize::MAX); n];
            assert_eq!(pool.install(|| outside(&mut best, &inmain, f)), sum, "{threads} threads");
            assert_eq!(best, want, "{threads} threads");
        }
    }
}
