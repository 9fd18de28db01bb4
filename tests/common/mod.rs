//! Helpers shared by the integration tests.
#![allow(dead_code)]

use phasetsp::cost::{CostKind, CostSpec, Model};
use phasetsp::matrix::{build::build, CostMatrix, MatrixMeta};
use phasetsp::space::{GridKind, Points};

/// A grid's matrix.
pub fn grid(dim: usize, n: usize, kind: GridKind, model: Model, cost: CostKind) -> CostMatrix {
    let p = Points::grid(dim, n, kind, 1, None).unwrap();
    build(&p, &CostSpec::new(model, cost, 2.0).unwrap(), None).unwrap()
}

/// A random matrix with integer costs in `0..range` (small ranges give many ties).
pub fn random_matrix(n: usize, range: u32, seed: u64) -> CostMatrix {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let data = (0..n * n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % u64::from(range)) as f64
        })
        .collect();
    CostMatrix::from_vec(n, data, MatrixMeta::external("test")).unwrap()
}
