//! A dense `n x n` cost matrix, owned or memory-mapped, immutable once built.
//!
//! The diagonal is stored as 0 and never used: self-loops do not exist.
//!
//! ```
//! use phasetsp::matrix::{CostMatrix, MatrixMeta};
//! let m = CostMatrix::from_vec(2, vec![0.0, 1.5, 2.5, 0.0], MatrixMeta::external("demo")).unwrap();
//! assert_eq!(m.get(1, 0), 2.5);
//! ```

use crate::cost::{CostKind, Model};
use crate::error::{Error, Result};

/// Where a matrix came from.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MatrixMeta {
    /// Cost model, when built from points.
    pub model: Option<Model>,
    /// Cost kind, when built from points.
    pub cost: Option<CostKind>,
    /// Acceleration limit, when built from points (else 0).
    pub amax: f64,
    /// Content id of the instance (points or matrix).
    pub instance_id: String,
}

impl MatrixMeta {
    /// Metadata for a matrix that did not come from points (TSPLIB, user data).
    pub fn external(id: &str) -> MatrixMeta {
        MatrixMeta { model: None, cost: None, amax: 0.0, instance_id: id.to_string() }
    }
}

enum Storage {
    Owned(Vec<f64>),
    Mapped { map: memmap2::Mmap, offset: usize },
}

/// Immutable `n x n` row-major costs.
pub struct CostMatrix {
    n: usize,
    storage: Storage,
    /// Where the matrix came from.
    pub meta: MatrixMeta,
}

impl std::fmt::Debug for CostMatrix {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CostMatrix").field("n", &self.n).field("meta", &self.meta).finish()
    }
}

impl CostMatrix {
    /// Wraps `n * n` values; rejects NaN and infinite entries off the diagonal.
    pub fn from_vec(n: usize, mut data: Vec<f64>, meta: MatrixMeta) -> Result<CostMatrix> {
        if data.len() != n * n {
            return Err(Error::invalid("matrix", format!("{} values for n = {n}", data.len())));
        }
        for i in 0..n {
            data[i * n + i] = 0.0;
        }
        check_finite(&data, n)?;
        Ok(CostMatrix { n, storage: Storage::Owned(data), meta })
    }

    pub(crate) fn from_map(n: usize, map: memmap2::Mmap, offset: usize, meta: MatrixMeta) -> Result<CostMatrix> {
        let m = CostMatrix { n, storage: Storage::Mapped { map, offset }, meta };
        check_finite(m.data(), n)?;
        Ok(m)
    }

    /// Number of nodes.
    pub fn n(&self) -> usize {
        self.n
    }
    /// All entries, row-major.
    pub fn data(&self) -> &[f64] {
        match &self.storage {
            Storage::Owned(v) => v,
            Storage::Mapped { map, offset } => bytemuck::cast_slice(&map[*offset..]),
        }
    }
    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data()[i * self.n..(i + 1) * self.n]
    }
    /// Cost of `i -> j`.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data()[i * self.n + j]
    }
    /// True when memory-mapped from a file.
    pub fn is_mapped(&self) -> bool {
        matches!(self.storage, Storage::Mapped { .. })
    }
    /// Bytes an `n x n` f64 matrix needs, or `None` on overflow.
    pub fn bytes_for(n: usize) -> Option<u128> {
        (n as u128).checked_mul(n as u128)?.checked_mul(8)
    }
}

fn check_finite(d: &[f64], n: usize) -> Result<()> {
    use rayon::prelude::*;
    if n == 0 {
        return Ok(());
    }
    // One pass for the largest magnitude off the diagonal (infinite where an entry is not
    // finite); the offending entry is looked for only when there is one.
    let max = d
        .par_chunks(n)
        .enumerate()
        .map(|(i, row)| {
            let off = row.iter().enumerate().filter(|&(j, _)| j != i);
            off.fold(0.0f64, |a, (_, v)| if v.is_finite() { a.max(v.abs()) } else { f64::INFINITY })
        })
        .reduce(|| 0.0, f64::max);
    if max.is_finite() && (max * n as f64).is_finite() {
        return Ok(());
    }
    let bad = d
        .par_chunks(n)
        .enumerate()
        .find_map_first(|(i, row)| row.iter().enumerate().find(|&(j, v)| j != i && !v.is_finite()).map(|(j, v)| (i, j, *v)));
    Err(Error::invalid(
        "matrix",
        match bad {
            Some((i, j, v)) => format!("entry ({i}, {j}) is {v}: costs must be finite"),
            // A walk's cost (and every sum the searches take) must stay finite: n arcs of the
            // largest magnitude at most.
            None => format!("costs up to {max:e} overflow when {n} of them are summed: scale them down"),
        },
    ))
}
