//! The byte-class copy of a cost matrix ([`Classed`]: each arc as an index into its few
//! distinct values), built over blocks of rows in parallel. The blocks' tables join in row
//! order, so the copy is the one a single pass makes, byte for byte, on any number of threads.
//! At 15,626 nodes (6D N=5 time with an open path's dummy) one pass took 0.9-1.6 s.
//!
//! ```
//! use phasetsp::matrix::classed::build;
//! use phasetsp_kernels::classed::Classed;
//! use phasetsp_kernels::path_cost::Dense;
//! let m = [0.0, 1.5, 2.0, 1.5, 0.0, 1.5, 2.0, 1.5, 0.0];
//! let d = Dense { c: &m, n: 3 };
//! assert_eq!(build(&d).unwrap().values(), Classed::new(&d).unwrap().values());
//! ```

use phasetsp_kernels::classed::Classed;
use phasetsp_kernels::path_cost::ArcCost;
use rayon::prelude::*;

/// [`Classed::new`] over blocks of rows, in parallel: the same matrix, or `None` past the
/// value limit.
pub fn build<C: ArcCost>(c: &C) -> Option<Classed> {
    let n = c.len();
    // Four blocks per thread, so that a slow one does not hold the rest up.
    let rows = n.div_ceil(4 * rayon::current_num_threads().max(1)).max(1);
    let mut idx = vec![0u8; n * n];
    let tables: Vec<Vec<f64>> =
        idx.par_chunks_mut(rows * n.max(1)).enumerate().map(|(b, out)| Classed::classify_rows(c, b * rows, out)).collect::<Option<_>>()?;
    let (values, maps) = Classed::join(&tables)?;
    idx.par_chunks_mut(rows * n.max(1)).zip(&maps).for_each(|(out, map)| Classed::remap(out, map));
    Some(Classed::from_parts(idx, values, n))
}

/// The transpose of `k` (`c(i, j)` of the copy is `c(j, i)` of `k`), built over blocks of its
/// rows in parallel: patching scans columns, which read in place cost a cache miss per entry
/// (6D N=5: 3.0-3.2 s of patching on 2 threads).
pub fn transposed(k: &Classed) -> Classed {
    let n = k.len();
    let rows = n.div_ceil(4 * rayon::current_num_threads().max(1)).max(1);
    let mut idx = vec![0u8; n * n];
    idx.par_chunks_mut(rows * n.max(1)).enumerate().for_each(|(b, out)| k.transpose_rows(b * rows, out));
    k.transposed_parts(idx)
}

/// Costs that can give a transposed copy of themselves for column scans: the byte matrix
/// ([`transposed`]); the `f64` views give none (the copy would take 8 bytes an entry).
pub trait Transposable: ArcCost + Sized {
    /// The transposed copy, if this kind of matrix makes one.
    fn transposed(&self) -> Option<Self> {
        None
    }
}

impl Transposable for Classed {
    fn transposed(&self) -> Option<Classed> {
        Some(transposed(self))
    }
}
impl Transposable for phasetsp_kernels::path_cost::Dense<'_> {}
impl Transposable for phasetsp_kernels::path_cost::WithDummy<'_> {}

#[cfg(test)]
mod tests {
    use super::*;
    use phasetsp_kernels::path_cost::WithDummy;

    /// The parallel build equals the one-pass build on any thread count, entry for entry.
    #[test]
    fn the_same_matrix_on_any_thread_count() {
        let n = 41;
        let m: Vec<f64> = (0..n * n).map(|k| ((k * 7919) % 89) as f64 * 0.5).collect();
        let d = WithDummy { c: &m, n };
        let one = Classed::new(&d).unwrap();
        for threads in [1, 2, 3, 8] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let k = pool.install(|| build(&d)).unwrap();
            assert_eq!(k.values(), one.values(), "{threads} threads");
            for i in 0..=n {
                for j in 0..=n {
                    assert_eq!(k.c(i, j).to_bits(), one.c(i, j).to_bits(), "{threads} threads: ({i}, {j})");
                }
            }
        }
        let many: Vec<f64> = (0..n * n).map(|k| k as f64).collect();
        assert!(build(&phasetsp_kernels::path_cost::Dense { c: &many, n }).is_none());
    }

    /// The transpose, on any thread count and across tile edges (151 nodes: tiles of 64, 64
    /// and 23), is entry for entry the matrix read the other way, with the same values.
    #[test]
    fn the_transpose_reads_the_matrix_the_other_way() {
        let n = 150;
        let m: Vec<f64> = (0..n * n).map(|k| ((k * 7919) % 89) as f64 * 0.5).collect();
        let k = Classed::new(&WithDummy { c: &m, n }).unwrap();
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let t = pool.install(|| transposed(&k));
            assert_eq!(t.values(), k.values());
            for i in 0..=n {
                for j in 0..=n {
                    assert_eq!(t.c(i, j).to_bits(), k.c(j, i).to_bits(), "{threads} threads: ({i}, {j})");
                }
            }
        }
    }
}
