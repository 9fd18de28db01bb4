//! Rectangular and seeded random grids of phase-space points, with a content id.
//!
//! A point of an m = 2k dimensional space is stored as `[x_1..x_k, v_1..v_k]`.
//! Rectangular grids use the published code's point order (velocities negated: grid index 0
//! means v = +hi): in 2D `index = i*N + j` with `x = x(j)`, `v = v(i)`; for m >= 4 the index
//! digits base N, most significant first, are `[i_x1..i_xk, i_v1..i_vk]`.
//!
//! ```
//! use phasetsp::space::{GridKind, Points};
//! let g = Points::grid(2, 3, GridKind::Rect, 0, None).unwrap();
//! assert_eq!(g.len(), 9);
//! assert_eq!(g.point(0), &[-1.0, 1.0]); // x = -1, v = +1
//! ```

use crate::error::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use sha2::{Digest, Sha256};

/// How grid points are placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum GridKind {
    /// N equally spaced values per axis, N^m points.
    Rect,
    /// N^m points, each coordinate uniform in its range (seeded).
    Random,
}

/// An immutable set of phase-space points.
#[derive(Clone, Debug, PartialEq)]
pub struct Points {
    m: usize,
    coords: Vec<f64>,
}

/// Largest number of points a grid may have (the cost matrix would be 32 GiB at this size).
pub const MAX_GRID_POINTS: u64 = 1 << 16;

impl Points {
    /// Points from flat coordinates (`m` per point). `m` must be even and >= 2.
    pub fn new(m: usize, coords: Vec<f64>) -> Result<Points> {
        if m < 2 || !m.is_multiple_of(2) {
            return Err(Error::invalid("dim", format!("{m}: the dimension must be even and >= 2")));
        }
        if m / 2 > phasetsp_kernels::trajectory::MAX_AXES {
            return Err(Error::invalid("dim", format!("{m}: at most 32 dimensions")));
        }
        if !coords.len().is_multiple_of(m) {
            return Err(Error::invalid("points", "coordinate count is not a multiple of m"));
        }
        if let Some(p) = coords.iter().position(|c| !c.is_finite()) {
            return Err(Error::invalid("points", format!("point {} has a non-finite coordinate", p / m)));
        }
        Ok(Points { m, coords })
    }

    /// A grid of `n^m` points. `ranges` gives `(lo, hi)` per axis (`m` entries, positions then
    /// velocities) or one for all; default `[-1, 1]`.
    pub fn grid(m: usize, n: usize, kind: GridKind, seed: u64, ranges: Option<&[(f64, f64)]>) -> Result<Points> {
        if m < 2 || !m.is_multiple_of(2) {
            return Err(Error::invalid("dim", format!("{m}: the dimension must be even and >= 2")));
        }
        if n < 2 {
            return Err(Error::invalid("n", format!("{n}: need at least 2 points per axis")));
        }
        let count = (n as u64).checked_pow(m as u32).filter(|&c| c <= MAX_GRID_POINTS);
        let Some(count) = count else {
            return Err(Error::invalid("n", format!("{n}^{m} points is more than the {MAX_GRID_POINTS} a grid may have")));
        };
        let count = count as usize;
        let rs: Vec<(f64, f64)> = match ranges {
            None => vec![(-1.0, 1.0); m],
            Some([r]) => vec![*r; m],
            Some(r) if r.len() == m => r.to_vec(),
            Some(r) => return Err(Error::invalid("range", format!("{} ranges given, need 1 or {m}", r.len()))),
        };
        for (a, &(lo, hi)) in rs.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Error::invalid("range", format!("axis {a}: need finite lo < hi")));
            }
        }
        let k = m / 2;
        let mut coords = Vec::with_capacity(count * m);
        match kind {
            GridKind::Rect => {
                let step = (n - 1) as f64;
                // Same arithmetic as the published code: x = 2j/(N-1) - 1, v = -(2i/(N-1) - 1).
                let pos = |a: usize, j: usize| rs[a].0 + (rs[a].1 - rs[a].0) * j as f64 / step;
                let vel = |a: usize, i: usize| rs[a].1 - (rs[a].1 - rs[a].0) * i as f64 / step;
                let mut digits = vec![0usize; m];
                for idx in 0..count {
                    let mut r = idx;
                    for d in (0..m).rev() {
                        digits[d] = r % n;
                        r /= n;
                    }
                    if m == 2 {
                        coords.push(pos(0, digits[1]));
                        coords.push(vel(1, digits[0]));
                    } else {
                        for a in 0..k {
                            coords.push(pos(a, digits[a]));
                        }
                        for a in 0..k {
                            coords.push(vel(k + a, digits[k + a]));
                        }
                    }
                }
            }
            GridKind::Random => {
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
                for _ in 0..count {
                    for &(lo, hi) in &rs {
                        coords.push(rng.gen_range(lo..=hi));
                    }
                }
            }
        }
        Points::new(m, coords)
    }

    /// Dimension m of the phase space.
    pub fn dim(&self) -> usize {
        self.m
    }
    /// Number of position axes k = m/2.
    pub fn axes(&self) -> usize {
        self.m / 2
    }
    /// Number of points.
    pub fn len(&self) -> usize {
        self.coords.len() / self.m
    }
    /// True when there are no points.
    pub fn is_empty(&self) -> bool {
        self.coords.is_empty()
    }
    /// Point `i` as `[x_1..x_k, v_1..v_k]`.
    pub fn point(&self, i: usize) -> &[f64] {
        &self.coords[i * self.m..(i + 1) * self.m]
    }
    /// All coordinates, flat.
    pub fn coords(&self) -> &[f64] {
        &self.coords
    }
    /// Short content hash (8 hex digits) of the dimension and coordinates.
    pub fn id(&self) -> String {
        let mut h = Sha256::new();
        h.update((self.m as u64).to_le_bytes());
        for c in &self.coords {
            h.update(c.to_le_bytes());
        }
        short_hash(&h.finalize())
    }
}

/// First 8 hex digits of a digest.
pub fn short_hash(d: &[u8]) -> String {
    d.iter().take(4).map(|b| format!("{b:02x}")).collect()
}

/// Content id of a cost matrix (used when there are no points: TSPLIB and matrix files).
pub fn matrix_id(c: &[f64]) -> String {
    let mut h = Sha256::new();
    h.update((c.len() as u64).to_le_bytes());
    for v in c {
        h.update(v.to_le_bytes());
    }
    short_hash(&h.finalize())
}
