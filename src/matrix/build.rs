//! Parallel construction of the cost matrix from points (rayon over rows, kernels per arc).
//!
//! ```
//! use phasetsp::{cost::*, matrix::build::build, space::*};
//! let pts = Points::grid(2, 3, GridKind::Rect, 0, None).unwrap();
//! let spec = CostSpec::new(Model::Exact, CostKind::Time, 2.0).unwrap();
//! let m = build(&pts, &spec, None).unwrap();
//! assert_eq!(m.n(), 9);
//! ```

use super::axis_states::AxisStates;
use super::{CostMatrix, MatrixMeta};
use crate::cost::{CostKind, CostSpec, Model};
use crate::error::{check_memory, Error, Result};
use crate::space::Points;
use phasetsp_kernels::trajectory::{self as tj, AxisWindows};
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

/// Exact-model durations read from per-axis window tables, where every axis of the point set
/// takes few states (rectangular grids) and there are at most 3 axes: the same bits as
/// [`CostSpec::arc_both`], about three times faster on 6D N = 4.
struct Tabulated {
    states: AxisStates,
    tables: Vec<Vec<AxisWindows>>,
}

impl Tabulated {
    fn new(points: &Points, spec: &CostSpec) -> Option<Tabulated> {
        if spec.model != Model::Exact || points.dim() / 2 > 3 {
            return None;
        }
        let states = AxisStates::of(points)?;
        let tables = states.windows(spec.amax);
        Some(Tabulated { states, tables })
    }
    #[inline]
    fn time(&self, si: &[u8], j: usize) -> f64 {
        let sj = self.states.of_point(j);
        let mut axes = [self.tables[0][0]; 3];
        for a in 0..si.len() {
            axes[a] = self.tables[a][si[a] as usize * self.states.count(a) + sj[a] as usize];
        }
        tj::min_time_of(&axes[..si.len()])
    }
}

/// Fills row `i` of the time (`tr`) and, when given, energy (`er`) matrices.
fn fill_row(points: &Points, spec: &CostSpec, tab: Option<&Tabulated>, i: usize, tr: &mut [f64], mut er: Option<&mut [f64]>) {
    let p = points.point(i);
    let k = points.dim() / 2;
    match tab {
        Some(tab) => {
            let si = tab.states.of_point(i);
            for j in 0..tr.len() {
                if i != j {
                    let t = tab.time(si, j);
                    tr[j] = t;
                    if let Some(er) = er.as_deref_mut() {
                        er[j] = tj::exact_energy(p, points.point(j), k, t);
                    }
                }
            }
        }
        None => {
            for j in 0..tr.len() {
                if i != j {
                    let (t, e) = spec.arc_both(p, points.point(j));
                    tr[j] = t;
                    if let Some(er) = er.as_deref_mut() {
                        er[j] = e;
                    }
                }
            }
        }
    }
}

/// Builds the matrix of `spec.cost` under `spec.model`. `limit` caps memory (bytes).
pub fn build(points: &Points, spec: &CostSpec, limit: Option<u128>) -> Result<CostMatrix> {
    let n = points.len();
    check_fits(n, 1, limit)?;
    let mut data = vec![0.0f64; n * n];
    let tab = Tabulated::new(points, spec);
    match spec.cost {
        CostKind::Time => data.par_chunks_mut(n.max(1)).enumerate().for_each(|(i, row)| fill_row(points, spec, tab.as_ref(), i, row, None)),
        CostKind::Energy => data
            .par_chunks_mut(n.max(1))
            .enumerate()
            .for_each_init(|| vec![0.0; n], |t, (i, row)| fill_row(points, spec, tab.as_ref(), i, t, Some(row))),
    }
    CostMatrix::from_vec(n, data, meta(points, spec))
}

/// Builds the time and energy matrices in one pass (energy is evaluated at the time found).
pub fn build_both(points: &Points, spec: &CostSpec, limit: Option<u128>) -> Result<(CostMatrix, CostMatrix)> {
    let n = points.len();
    check_fits(n, 2, limit)?;
    let mut t = vec![0.0f64; n * n];
    let mut e = vec![0.0f64; n * n];
    let both = CostSpec { cost: CostKind::Energy, ..*spec };
    let tab = Tabulated::new(points, spec);
    t.par_chunks_mut(n.max(1))
        .zip(e.par_chunks_mut(n.max(1)))
        .enumerate()
        .for_each(|(i, (tr, er))| fill_row(points, &both, tab.as_ref(), i, tr, Some(er)));
    let tm = CostMatrix::from_vec(n, t, meta(points, &CostSpec { cost: CostKind::Time, ..*spec }))?;
    let em = CostMatrix::from_vec(n, e, meta(points, &both))?;
    Ok((tm, em))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::GridKind;

    /// Rectangular grids take the tabulated path; every entry, time and energy, alone and
    /// both at once, has the bits of the per-arc evaluation.
    #[test]
    fn tabulated_build_matches_every_arc() {
        for (m, n) in [(2, 5), (4, 3), (6, 3)] {
            let pts = Points::grid(m, n, GridKind::Rect, 0, None).unwrap();
            let time = CostSpec::new(Model::Exact, CostKind::Time, 2.0).unwrap();
            let energy = CostSpec { cost: CostKind::Energy, ..time };
            assert!(Tabulated::new(&pts, &time).is_some(), "{m}D N={n}");
            let (t, e) = (build(&pts, &time, None).unwrap(), build(&pts, &energy, None).unwrap());
            let (bt, be) = build_both(&pts, &time, None).unwrap();
            let np = pts.len();
            for i in 0..np {
                for j in (0..np).filter(|&j| j != i) {
                    let (p, q) = (pts.point(i), pts.point(j));
                    let (want_t, want_e) = (time.arc(p, q).to_bits(), energy.arc(p, q).to_bits());
                    assert_eq!(t.data()[i * np + j].to_bits(), want_t, "{m}D N={n} time {i}->{j}");
                    assert_eq!(bt.data()[i * np + j].to_bits(), want_t);
                    assert_eq!(e.data()[i * np + j].to_bits(), want_e, "{m}D N={n} energy {i}->{j}");
                    assert_eq!(be.data()[i * np + j].to_bits(), want_e);
                }
            }
        }
        // Random grids and the paper model are evaluated per arc.
        let random = Points::grid(6, 3, GridKind::Random, 1, None).unwrap();
        assert!(Tabulated::new(&random, &CostSpec::new(Model::Exact, CostKind::Time, 2.0).unwrap()).is_none());
        let rect = Points::grid(6, 3, GridKind::Rect, 0, None).unwrap();
        assert!(Tabulated::new(&rect, &CostSpec::new(Model::Paper, CostKind::Time, 2.0).unwrap()).is_none());
    }
}
