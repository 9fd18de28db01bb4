//! Parallel construction of the cost matrix from points (rayon over rows, kernels per arc).
//! On rectangular grids (few states per axis, at most 3 axes) both models read each axis's
//! part of an arc from tables built once per pair of axis states: the same bits, faster.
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
use phasetsp_kernels::trajectory::{self as tj, AxisWindows, PaperAxisSteps, PaperLadder, FINE_STEPS, LADDER};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

/// Refuses an `n x n` matrix (`copies` of it) that would not fit, before allocating.
pub fn check_fits(n: usize, copies: u128, limit: Option<u128>) -> Result<()> {
    check_copies(&format!("the {n} x {n} cost matrix"), n, copies, limit)
}

/// Refuses `copies` dense `n x n` arrays of 8-byte entries, needed for `what`, that would not
/// fit in `limit` (or in the memory available), before allocating.
pub fn check_copies(what: &str, n: usize, copies: u128, limit: Option<u128>) -> Result<()> {
    let need = CostMatrix::bytes_for(n)
        .and_then(|b| b.checked_mul(copies))
        .ok_or_else(|| Error::invalid("n", format!("{n} points: matrix size overflows")))?;
    check_memory(what, need, limit)
}

fn meta(points: &Points, spec: &CostSpec) -> MatrixMeta {
    MatrixMeta { model: Some(spec.model), cost: Some(spec.cost), amax: spec.amax, instance_id: points.id() }
}

/// Most entries of the per-axis energy tables (32 MiB): 6D N = 4 needs 34,000 (44 distinct
/// edges), 2D N = 8 1.2 M; beyond it energy is computed per arc at the tabulated duration.
/// The paper model's blocks, filled as arcs need them, stop at it too.
const ENERGY_TABLE_MAX: usize = 1 << 22;

/// Exact-model arcs read from per-axis tables, where every axis of the point set takes few
/// states (rectangular grids) and there are at most 3 axes: the end-acceleration windows per
/// pair of axis states, and each axis's energy per pair and per window edge that can set the
/// duration. The same bits as [`CostSpec::arc_both`], and on 6D N = 4 about twice as fast
/// (time 434 -> 222 ms, energy 586 -> 265 ms; `perf/runs/2026-12-16-vm-bench-4`).
struct ExactTabulated {
    states: AxisStates,
    tables: Vec<Vec<AxisWindows>>,
    /// `durations[a][pair]`: the duration of the pair's [`AxisWindows::interval`], infinite
    /// where it has none: an arc whose every axis has one skips the gap search
    /// ([`tj::longest_axis`]).
    durations: Vec<Vec<f64>>,
    /// `top_ids[a][pair]`: the id of the interval's edge among the distinct edge values (0
    /// where the pair has none), for the energy tables ([`tj::interval_row_energy`]).
    top_ids: Vec<Vec<u32>>,
    /// `edge_id[a][pair][e]`: the id of edge `e` of axis `a`'s windows for `pair` among the
    /// distinct edge values of all axes.
    edge_id: Vec<Vec<[u32; 4]>>,
    /// Number of distinct edge values.
    edges: usize,
    /// `energy[a][pair * edges + id]`: axis `a`'s energy for `pair` at the duration `1 / u_id`
    /// (empty when not asked for or larger than [`ENERGY_TABLE_MAX`]).
    energy: Vec<Vec<f64>>,
}

impl ExactTabulated {
    fn new(points: &Points, spec: &CostSpec) -> Option<ExactTabulated> {
        Self::with_cap(points, spec, ENERGY_TABLE_MAX)
    }
    /// As `new`, tabulating energy only if its tables take at most `cap` entries.
    fn with_cap(points: &Points, spec: &CostSpec, cap: usize) -> Option<ExactTabulated> {
        if spec.model != Model::Exact || points.dim() / 2 > 3 {
            return None;
        }
        let states = AxisStates::of(points)?;
        let tables = states.windows(spec.amax);
        let mut ids: HashMap<u64, u32> = HashMap::new();
        let mut values = Vec::new();
        let edge_id: Vec<Vec<[u32; 4]>> = tables
            .iter()
            .map(|t| {
                t.iter()
                    .map(|w| {
                        w.edges().map(|u| {
                            *ids.entry(u.to_bits()).or_insert_with(|| {
                                values.push(u);
                                values.len() as u32 - 1
                            })
                        })
                    })
                    .collect()
            })
            .collect();
        let edges = values.len();
        let entries: usize = tables.iter().map(|t| t.len() * edges).sum();
        let energy = if spec.cost == CostKind::Energy && entries <= cap {
            (0..tables.len())
                .map(|a| {
                    states
                        .pairs(a)
                        .flat_map(|(x0, vi, x1, vj)| {
                            values
                                .iter()
                                .map(move |&u| if u.is_finite() && u > 0.0 { tj::axis_energy(x1 - x0, vi, vj, 1.0 / u) } else { 0.0 })
                        })
                        .collect()
                })
                .collect()
        } else {
            Vec::new()
        };
        let intervals: Vec<Vec<_>> = tables.iter().map(|t| t.iter().map(AxisWindows::interval).collect()).collect();
        let durations = intervals.iter().map(|t| t.iter().map(|i| i.map_or(f64::INFINITY, |(t, _)| t)).collect()).collect();
        let top_ids = intervals
            .iter()
            .zip(&edge_id)
            .map(|(t, ids)| t.iter().zip(ids).map(|(i, ids)| i.map_or(0, |(_, e)| ids[e])).collect())
            .collect();
        Some(ExactTabulated { states, tables, durations, top_ids, edge_id, edges, energy })
    }
    /// `(time, energy)` of the arc from the point with states `si` to point `j`; the energy
    /// is `None` where it is not tabulated.
    #[inline]
    fn arc(&self, si: &[u8], j: usize) -> (f64, Option<f64>) {
        let sj = self.states.of_point(j);
        let k = si.len();
        let mut pair = [0usize; 3];
        for a in 0..k {
            pair[a] = si[a] as usize * self.states.count(a) + sj[a] as usize;
        }
        // The id of the edge value that sets the duration (`None`: the duration is 0).
        let (t, b) = tj::longest_axis((0..k).map(|a| self.durations[a][pair[a]]));
        let (t, id) = if t < f64::INFINITY {
            (t, (b != usize::MAX).then(|| self.top_ids[b][pair[b]]))
        } else {
            let mut axes = [self.tables[0][0]; 3];
            for a in 0..k {
                axes[a] = self.tables[a][pair[a]];
            }
            let (t, at) = tj::min_time_origin_of(&axes[..k]);
            (t, (at != usize::MAX).then(|| self.edge_id[at / 4][pair[at / 4]][at % 4]))
        };
        if self.energy.is_empty() {
            return (t, None);
        }
        let Some(id) = id.map(|id| id as usize) else {
            return (t, Some(0.0));
        };
        // Summed in exact_energy's order, from 0.0: the same bits.
        let mut e = 0.0;
        for a in 0..k {
            e += self.energy[a][pair[a] * self.edges + id];
        }
        (t, Some(e))
    }
    /// Row `i` of the duration matrix: every arc whose axes are all intervals in one pass
    /// over the points' states ([`tj::interval_row`]), the others by [`ExactTabulated::arc`]'s
    /// gap search; the diagonal 0. The same bits as `arc`, and on 6D N = 4 time the build
    /// takes about half the time (the criterion `matrix_build` group).
    fn time_row(&self, i: usize, tr: &mut [f64]) {
        let si = self.states.of_point(i);
        tj::interval_row(&self.duration_rows(si)[..si.len()], self.states.ids(), tr);
        for (j, t) in tr.iter_mut().enumerate() {
            if *t == f64::INFINITY && j != i {
                *t = self.arc(si, j).0;
            }
        }
        tr[i] = 0.0;
    }
    /// Row `i` of the duration (`tr`) and energy (`er`) matrices, as `time_row` with the
    /// energy tables ([`tj::interval_row_energy`]); needs them (`energy` not empty).
    fn energy_row(&self, i: usize, tr: &mut [f64], er: &mut [f64]) {
        let si = self.states.of_point(i);
        let k = si.len();
        let mut ids = [[0u32; 256]; 3];
        let mut energy: [&[f64]; 3] = [&[]; 3];
        for a in 0..k {
            let (c, at) = (self.states.count(a), si[a] as usize);
            ids[a][..c].copy_from_slice(&self.top_ids[a][at * c..][..c]);
            energy[a] = &self.energy[a][at * c * self.edges..][..c * self.edges];
        }
        let en = tj::EnergyTables { edge_ids: &ids[..k], terms: &energy[..k], edges: self.edges };
        tj::interval_row_energy(&self.duration_rows(si)[..k], &en, self.states.ids(), tr, er);
        for (j, (t, e)) in tr.iter_mut().zip(er.iter_mut()).enumerate() {
            if *t == f64::INFINITY && j != i {
                let (tj, ej) = self.arc(si, j);
                (*t, *e) = (tj, ej.expect("energy tables"));
            }
        }
        (tr[i], er[i]) = (0.0, 0.0);
    }
    /// Each axis's durations from state `si[a]` to every state, in 256-entry tables (a
    /// state indexes them without a bounds check).
    fn duration_rows(&self, si: &[u8]) -> [[f64; 256]; 3] {
        let mut rows = [[f64::INFINITY; 256]; 3];
        for (a, row) in rows.iter_mut().enumerate().take(si.len()) {
            let c = self.states.count(a);
            row[..c].copy_from_slice(&self.durations[a][si[a] as usize * c..][..c]);
        }
        rows
    }
}

/// Coarse steps past the largest first feasible one of any axis move for which
/// [`PaperTabulated`] tabulates the fine search (an arc's first common step is at least its
/// axes' largest first one, and equal unless some axis steps out of its limit again).
const PAPER_HI_MARGIN: usize = 4;

/// Largest block of paper-model energy terms (all axes' pairs at one step) worth tabulating.
const PAPER_BLOCK_MAX: usize = 1 << 16;

/// Paper-model arcs read from per-axis tables on the same grids: for every pair of axis
/// states, the steps of the published duration search at which that axis keeps to the limit
/// ([`PaperAxisSteps`]), and with more than one axis each axis's terms of the published energy
/// at the steps arcs end on. The same bits as [`CostSpec::arc_both`] (arcs whose search leaves
/// the table run it per arc).
struct PaperTabulated {
    states: AxisStates,
    ladder: PaperLadder,
    /// The last coarse step with fine steps tabulated.
    hi: usize,
    /// `steps[a][s * count(a) + t]`: axis `a`'s move from state `s` to state `t`.
    steps: Vec<Vec<PaperAxisSteps>>,
    /// `energy[i * FINE_STEPS + j][(offset[a] + pair) * 3 + r]`: term `r` of axis `a`'s energy
    /// for `pair` at `ladder.fine[i][j]`, filled on first use (arcs end on a few of the steps:
    /// 10 of 272 on 6D N=3). Empty when not asked for, in 2D (one pair is one arc there), or
    /// when a block would be larger than `PAPER_BLOCK_MAX`.
    energy: Vec<OnceLock<Vec<f64>>>,
    offset: [usize; 3],
    /// Entries of one block.
    block_len: usize,
    /// Entries of the blocks filled so far, at most about [`ENERGY_TABLE_MAX`]: past it arcs
    /// at steps without a block are summed per arc (the same bits), so memory stays bounded.
    filled: AtomicUsize,
}

impl PaperTabulated {
    fn new(points: &Points, spec: &CostSpec) -> Option<PaperTabulated> {
        Self::with(points, spec, None, PAPER_BLOCK_MAX)
    }
    /// As `new`, with the fine steps tabulated up to coarse step `hi` where given, and energy
    /// only if a block takes at most `cap` entries.
    fn with(points: &Points, spec: &CostSpec, hi: Option<usize>, cap: usize) -> Option<PaperTabulated> {
        let k = points.dim() / 2;
        if spec.model != Model::Paper || k > 3 {
            return None;
        }
        let states = AxisStates::of(points)?;
        let ladder = PaperLadder::new(CostSpec::paper_schedule(k));
        let moves = |a: usize, hi: usize| -> Vec<PaperAxisSteps> {
            states.pairs(a).map(|(x0, v0, x1, v1)| PaperAxisSteps::new(x0, v0, x1, v1, spec.amax, &ladder, hi)).collect()
        };
        // First the coarse steps alone, to know how far the fine ones are needed.
        let first = (0..k).flat_map(|a| moves(a, 0)).map(|s| s.first_coarse()).filter(|&f| f < LADDER).max()?;
        let hi = hi.unwrap_or(first + PAPER_HI_MARGIN).min(LADDER - 1);
        let steps = (0..k).map(|a| moves(a, hi)).collect();
        let mut offset = [0; 3];
        for a in 1..k {
            offset[a] = offset[a - 1] + states.count(a - 1).pow(2);
        }
        let block = (offset[k - 1] + states.count(k - 1).pow(2)) * 3;
        let tabulate = spec.cost == CostKind::Energy && k > 1 && block <= cap;
        let energy = if tabulate { (0..(hi + 1) * FINE_STEPS).map(|_| OnceLock::new()).collect() } else { Vec::new() };
        Some(PaperTabulated { states, ladder, hi, steps, energy, offset, block_len: block, filled: AtomicUsize::new(0) })
    }
    /// Every axis's energy terms for every pair of its states at the duration `dt`.
    fn block(&self, dt: f64) -> Vec<f64> {
        (0..self.steps.len())
            .flat_map(|a| self.states.pairs(a))
            .flat_map(|(x0, v0, x1, v1)| tj::paper_axis_energy_terms(x0, v0, x1, v1, dt))
            .collect()
    }
    /// `(time, energy)` of the arc from the point with states `si` to point `j`, if the table
    /// holds its duration; the energy is `None` where it is not tabulated.
    #[inline]
    fn arc(&self, si: &[u8], j: usize) -> Option<(f64, Option<f64>)> {
        let sj = self.states.of_point(j);
        let k = si.len();
        let mut pair = [0usize; 3];
        let mut axes = [&self.steps[0][0]; 3];
        for a in 0..k {
            pair[a] = si[a] as usize * self.states.count(a) + sj[a] as usize;
            axes[a] = &self.steps[a][pair[a]];
        }
        let (i, f) = tj::paper_step_of(&axes[..k], self.hi)?;
        let t = self.ladder.fine[i][f];
        let Some(cell) = self.energy.get(i * FINE_STEPS + f) else {
            return Some((t, None));
        };
        let block = match cell.get() {
            Some(b) => b,
            None if self.filled.load(Ordering::Relaxed) < ENERGY_TABLE_MAX
                && self.filled.fetch_add(self.block_len, Ordering::Relaxed) + self.block_len <= ENERGY_TABLE_MAX =>
            {
                cell.get_or_init(|| self.block(t))
            }
            None => return Some((t, None)),
        };
        // Summed in paper_energy_nd's order, from 0.0: the same bits.
        let mut e = 0.0;
        for a in 0..k {
            let at = (self.offset[a] + pair[a]) * 3;
            for term in &block[at..at + 3] {
                e += term;
            }
        }
        Some((t, Some(e)))
    }
}

/// The per-axis tables of a point set, where it has them.
enum Tables {
    Exact(ExactTabulated),
    Paper(PaperTabulated),
}

impl Tables {
    fn new(points: &Points, spec: &CostSpec) -> Option<Tables> {
        match spec.model {
            Model::Exact => ExactTabulated::new(points, spec).map(Tables::Exact),
            Model::Paper => PaperTabulated::new(points, spec).map(Tables::Paper),
        }
    }
}

/// Fills row `i` of the time (`tr`) and, when given, energy (`er`) matrices.
fn fill_row(points: &Points, spec: &CostSpec, tab: Option<&Tables>, i: usize, tr: &mut [f64], mut er: Option<&mut [f64]>) {
    match tab {
        Some(Tables::Exact(tab)) if er.is_none() => tab.time_row(i, tr),
        Some(Tables::Exact(tab)) if !tab.energy.is_empty() => tab.energy_row(i, tr, er.expect("an energy row")),
        Some(Tables::Exact(tab)) => {
            let si = tab.states.of_point(i);
            fill_row_from(points, spec, i, tr, er, |j| Some(tab.arc(si, j)));
        }
        Some(Tables::Paper(tab)) => {
            let si = tab.states.of_point(i);
            fill_row_from(points, spec, i, tr, er, |j| tab.arc(si, j));
        }
        None => {
            let p = points.point(i);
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

/// [`fill_row`] from a table's `arc(j)`: `(time, energy)`, either left to the per-arc
/// evaluation where it gives `None`.
#[inline]
fn fill_row_from<F: Fn(usize) -> Option<(f64, Option<f64>)>>(
    points: &Points,
    spec: &CostSpec,
    i: usize,
    tr: &mut [f64],
    mut er: Option<&mut [f64]>,
    arc: F,
) {
    let p = points.point(i);
    for j in (0..tr.len()).filter(|&j| j != i) {
        let q = points.point(j);
        let (t, e) = arc(j).unwrap_or_else(|| (spec.time(p, q), None));
        tr[j] = t;
        if let Some(er) = er.as_deref_mut() {
            er[j] = e.unwrap_or_else(|| spec.energy_at(p, q, t));
        }
    }
}

/// Builds the matrix of `spec.cost` under `spec.model`. `limit` caps memory (bytes).
pub fn build(points: &Points, spec: &CostSpec, limit: Option<u128>) -> Result<CostMatrix> {
    let n = points.len();
    check_fits(n, 1, limit)?;
    let mut data = vec![0.0f64; n * n];
    let tab = Tables::new(points, spec);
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
    let tab = Tables::new(points, &both);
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

    /// Every entry of the time and energy matrices of `pts` under `time`'s model, built alone
    /// and both at once, has the bits of the per-arc evaluation.
    fn assert_builds_match_per_arc(pts: &Points, time: CostSpec) {
        let energy = CostSpec { cost: CostKind::Energy, ..time };
        let (t, e) = (build(pts, &time, None).unwrap(), build(pts, &energy, None).unwrap());
        let (bt, be) = build_both(pts, &time, None).unwrap();
        let np = pts.len();
        for i in 0..np {
            for j in (0..np).filter(|&j| j != i) {
                let (p, q) = (pts.point(i), pts.point(j));
                let (want_t, want_e) = (time.arc(p, q).to_bits(), energy.arc(p, q).to_bits());
                let what = format!("{}D N={np} {:?} {i}->{j}", pts.dim(), time.model);
                assert_eq!(t.data()[i * np + j].to_bits(), want_t, "time {what}");
                assert_eq!(bt.data()[i * np + j].to_bits(), want_t, "time, both {what}");
                assert_eq!(e.data()[i * np + j].to_bits(), want_e, "energy {what}");
                assert_eq!(be.data()[i * np + j].to_bits(), want_e, "energy, both {what}");
            }
        }
    }

    /// Rectangular grids take the tabulated path; every entry, time and energy, alone and
    /// both at once, has the bits of the per-arc evaluation, on grids whose state pairs all
    /// have one interval of durations (N <= 3) and on grids where some have gaps.
    #[test]
    fn tabulated_build_matches_every_arc() {
        for (m, n) in [(2, 5), (4, 3), (6, 3), (4, 4)] {
            let pts = Points::grid(m, n, GridKind::Rect, 0, None).unwrap();
            let time = CostSpec::new(Model::Exact, CostKind::Time, 2.0).unwrap();
            let tab = ExactTabulated::new(&pts, &time).unwrap();
            let gaps = tab.durations.iter().flatten().filter(|t| t.is_infinite()).count();
            assert_eq!(gaps > 0, n > 3, "{m}D N={n}: {gaps} state pairs with gaps");
            assert_builds_match_per_arc(&pts, time);
        }
        // Past the energy tables' cap the durations stay tabulated and energy is left to the
        // per-arc integral (what `fill_row` then computes).
        let pts = Points::grid(4, 3, GridKind::Rect, 0, None).unwrap();
        let energy = CostSpec::new(Model::Exact, CostKind::Energy, 2.0).unwrap();
        let (full, none) = (ExactTabulated::new(&pts, &energy).unwrap(), ExactTabulated::with_cap(&pts, &energy, 0).unwrap());
        for i in 0..pts.len() {
            for j in (0..pts.len()).filter(|&j| j != i) {
                let ((t, e), (t0, e0)) = (full.arc(full.states.of_point(i), j), none.arc(none.states.of_point(i), j));
                assert_eq!((t.to_bits(), e0), (t0.to_bits(), None));
                assert_eq!(e.map(f64::to_bits), Some(energy.arc(pts.point(i), pts.point(j)).to_bits()));
            }
        }
        // Random grids are evaluated per arc, under both models.
        let random = Points::grid(6, 3, GridKind::Random, 1, None).unwrap();
        for model in [Model::Exact, Model::Paper] {
            assert!(Tables::new(&random, &CostSpec::new(model, CostKind::Time, 2.0).unwrap()).is_none());
        }
    }

    /// The paper model on rectangular grids: every entry, time and energy, alone and both at
    /// once, has the bits of the published search run per arc (both schedules: 2D, and 4D
    /// and 6D; also at another limit). With the fine steps tabulated only after the first
    /// coarse step, most arcs leave the table and run the search: the same bits again. Past
    /// the energy blocks' cap, or their budget, the durations stay tabulated and energy is left
    /// to the per-arc sum.
    #[test]
    fn paper_tabulated_build_matches_every_arc() {
        for (m, n, amax) in [(2, 5, 2.0), (4, 3, 2.0), (6, 3, 2.0), (6, 3, 0.7)] {
            let pts = Points::grid(m, n, GridKind::Rect, 0, None).unwrap();
            let time = CostSpec::new(Model::Paper, CostKind::Time, amax).unwrap();
            let energy = CostSpec { cost: CostKind::Energy, ..time };
            assert!(matches!(Tables::new(&pts, &time), Some(Tables::Paper(_))), "{m}D N={n}");
            assert_builds_match_per_arc(&pts, time);
            let low = PaperTabulated::with(&pts, &energy, Some(0), PAPER_BLOCK_MAX).unwrap();
            let none = PaperTabulated::with(&pts, &energy, None, 0).unwrap();
            assert_eq!(low.energy.is_empty(), m == 2, "{m}D: energy is tabulated with more than one axis");
            assert!(none.energy.is_empty());
            // With the blocks' budget spent, no new block is filled: energy is left to the arc.
            let spent = PaperTabulated::new(&pts, &energy).unwrap();
            spent.filled.store(ENERGY_TABLE_MAX, Ordering::Relaxed);
            let (np, mut left) = (pts.len(), 0);
            for i in 0..np {
                for j in (0..np).filter(|&j| j != i) {
                    let (p, q) = (pts.point(i), pts.point(j));
                    let what = format!("{m}D N={n} {i}->{j}");
                    match low.arc(low.states.of_point(i), j) {
                        Some((t, e)) => {
                            assert_eq!(t.to_bits(), time.arc(p, q).to_bits(), "{what}");
                            assert_eq!(e.map(f64::to_bits), Some(energy.arc(p, q).to_bits()), "{what}");
                        }
                        None => left += 1,
                    }
                    for tab in [&none, &spent] {
                        let (t, e) = tab.arc(tab.states.of_point(i), j).unwrap();
                        assert_eq!((t.to_bits(), e), (time.arc(p, q).to_bits(), None), "{what}");
                    }
                }
            }
            assert!(left > 0, "{m}D N={n}: no arc left the cut table");
        }
    }
}
