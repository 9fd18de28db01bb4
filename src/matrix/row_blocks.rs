//! Ordered parallel folds over the rows of a matrix: each block of consecutive rows is read
//! once, in parallel, and the blocks' results are merged in row order, so that a fold whose
//! merge of consecutive blocks equals feeding their rows to one state gives the same result on
//! any number of threads (candidate lists, the sparse assignment start's row pass).
//!
//! ```
//! use phasetsp::matrix::row_blocks::fold_row_blocks;
//! let rows: Vec<usize> = fold_row_blocks(10, Vec::new, |v: &mut Vec<usize>, i| v.push(i), |a, b| a.extend(b));
//! assert_eq!(rows, (0..10).collect::<Vec<_>>());
//! ```

use rayon::prelude::*;

/// Folds rows `0..n` into one state: every block of consecutive rows starts from `start()`,
/// takes `add(state, i)` for its rows in ascending order, and the blocks' states are merged in
/// row order by `merge(earlier, later)`. Blocks: four per thread, so that uneven rows balance.
pub fn fold_row_blocks<T: Send>(
    n: usize,
    start: impl Fn() -> T + Sync,
    add: impl Fn(&mut T, usize) + Sync,
    merge: impl Fn(&mut T, T),
) -> T {
    let block = n.div_ceil(4 * rayon::current_num_threads().max(1)).max(1);
    let parts: Vec<T> = (0..n.div_ceil(block))
        .into_par_iter()
        .map(|b| {
            let mut state = start();
            for i in b * block..((b + 1) * block).min(n) {
                add(&mut state, i);
            }
            state
        })
        .collect();
    let mut parts = parts.into_iter();
    let mut all = parts.next().unwrap_or_else(&start);
    for part in parts {
        merge(&mut all, part);
    }
    all
}
