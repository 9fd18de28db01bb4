//! Parallel construction of the cost matrix from points (rayon over rows, kernels per arc).
//!
//! ```
//! use phasetsp::{cost::*, matrix::build::build, space::*};
//! let pts = Points::grid(2, 3, GridKind::Rect, 0, None).unwrap();
//! let spec = CostSpec::new(Model::Exact, CostKind::Time, 2.0).unwrap();
//! let m = build(&pts, &spec, None).unwrap();
//! assert_eq!(m.n(), 9);
//! ```

use super::{CostMatrix, MatrixMeta};
use crate::cost::{CostKind, CostSpec};
use crate::error::{check_memory, Error, Result};
use crate::space::Points;
use rayon::prelude::*;

/// Refuses an `n x n` matrix (`copies` of it) that would not fit, before allocating.
pub fn check_fits(n: usize, copies: u128, limit: Option<u128>) -> Result<()> {
    let need = CostMatrix::bytes_for(n)
        .and_then(|b| b.checked_mul(copies))
        .ok_or_else(|| Error::invalid("n", format!("{n} points: matrix size overflows")))?;
    check_memory(&format!("the {n} x {n} cost matrix"), need, limit)
}

fn meta(points: &Points, spec: &CostSpec) -> MatrixMeta {
    MatrixMeta { model: Some(spec.model), cost: Some(spec.cost), amax: spec.amax, instance_id: points.id() }
}

/// Builds the matrix of `spec.cost` under `spec.model`. `limit` caps memory (bytes).
pub fn build(points: &Points, spec: &CostSpec, limit: Option<u128>) -> Result<CostMatrix> {
    let n = points.len();
    check_fits(n, 1, limit)?;
    let mut data = vec![0.0f64; n * n];
    data.par_chunks_mut(n.max(1)).enumerate().for_each(|(i, row)| {
        let p = points.point(i);
        for (j, out) in row.iter_mut().enumerate() {
            if i != j {
                *out = spec.arc(p, points.point(j));
            }
        }
    });
    CostMatrix::from_vec(n, data, meta(points, spec))
}

/// Builds the time and energy matrices in one pass (energy is evaluated at the time found).
pub fn build_both(points: &Points, spec: &CostSpec, limit: Option<u128>) -> Result<(CostMatrix, CostMatrix)> {
    let n = points.len();
    check_fits(n, 2, limit)?;
    let mut t = vec![0.0f64; n * n];
    let mut e = vec![0.0f64; n * n];
    let both = CostSpec { cost: CostKind::Energy, ..*spec };
    t.par_chunks_mut(n.max(1)).zip(e.par_chunks_mut(n.max(1))).enumerate().for_each(|(i, (tr, er))| {
        let p = points.point(i);
        for j in 0..n {
            if i != j {
                let (a, b) = both.arc_both(p, points.point(j));
                tr[j] = a;
                er[j] = b;
            }
        }
    });
    let tm = CostMatrix::from_vec(n, t, meta(points, &CostSpec { cost: CostKind::Time, ..*spec }))?;
    let em = CostMatrix::from_vec(n, e, meta(points, &both))?;
    Ok((tm, em))
}
