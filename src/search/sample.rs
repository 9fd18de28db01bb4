//! Uniform random paths (Fisher-Yates on xoshiro, the kernel's division-free shuffle), streamed into a [`Distribution`]: count,
//! mean, sd, min, max, histogram; the best path; optionally the first costs kept for Q-Q plots.
//! Chunk `c` of samples draws from `task_rng(seed, c)`, so results do not depend on threads.
//! Many samples over few distinct costs read a byte copy of the matrix: the same sums.

use super::{stop, task_rng, Options, RunStats, SearchResult};
use crate::error::{Error, Result};
use crate::matrix::CostMatrix;
use crate::path::{self, Objective};
use crate::stats::Distribution;
use phasetsp_kernels::path_cost::{path_cost_of, shuffle, tour_cost_of, ArcCost, Dense};
use rand::seq::SliceRandom;
use rand::RngCore;
use rayon::prelude::*;
use std::time::Instant;

const SALT: u64 = 0x5A_3B1E;
/// One chunk's result: its distribution, best cost and order, and kept costs.
type Chunk = (Distribution, f64, Vec<u32>, Vec<f64>);

/// Samples per parallel chunk.
pub const CHUNK: u64 = 8192;
/// Samples between two looks at the deadline within a chunk (about 1.4 ms on 6D N=3).
const STOP_EVERY: u64 = 1024;
/// Arc reads per matrix entry above which sampling reads a byte copy of the costs (building
/// it reads every entry once).
const BYTE_COPY_READS: u64 = 8;

/// A uniformly random order of `0..n` for run `r`.
pub fn random_order(n: usize, seed: u64, r: u64) -> Vec<u32> {
    let mut v: Vec<u32> = (0..n as u32).collect();
    v.shuffle(&mut task_rng(seed ^ SALT ^ 0xFF, r));
    v
}

/// Samples `opt.samples` random orders (or until the deadline).
pub fn solve(m: &CostMatrix, obj: Objective, opt: &Options) -> Result<SearchResult> {
    let t0 = Instant::now();
    let n = m.n();
    let total = opt.samples;
    if total == 0 {
        return Err(Error::invalid("samples", "must be >= 1"));
    }
    // Histogram range from a fixed pilot sample: mean +- 8 sd (outliers land in the end bins;
    // min and max stay exact).
    let pilot: Vec<f64> = (0..500).map(|r| path::cost(m, obj, &random_order(n, opt.seed, r))).collect();
    let pm = pilot.iter().sum::<f64>() / pilot.len() as f64;
    let ps = (pilot.iter().map(|c| (c - pm).powi(2)).sum::<f64>() / (pilot.len() - 1) as f64).sqrt();
    let (lo, hi) = (pm - 8.0 * ps, pm + 8.0 * ps);
    let chunks = total.div_ceil(CHUNK);
    let pb = stop::progress(opt.progress, chunks, "sample");
    // Where the costs take few values and the paths are many, they are read from a byte copy
    // (`Classed`: the same values, an eighth of the memory, so the random reads stay in cache).
    let dense = Dense { c: m.data(), n };
    let worth = total.saturating_mul(n as u64) >= BYTE_COPY_READS * (n as u64).pow(2);
    let room = crate::error::check_memory("", (n as u128).pow(2), opt.max_memory).is_ok();
    let classed = if worth && room { crate::matrix::classed::build(&dense) } else { None };
    let parts = match &classed {
        Some(k) => sample_chunks(k, obj, opt, (lo, hi), chunks, &pb),
        None => sample_chunks(&dense, obj, opt, (lo, hi), chunks, &pb),
    };
    pb.finish_and_clear();
    let mut dist = Distribution::new(lo, hi, opt.bins);
    let mut best = (f64::INFINITY, Vec::new());
    let mut kept = Vec::new();
    for (d, c, o, k) in parts {
        dist.merge(&d);
        if c < best.0 {
            best = (c, o);
        }
        kept.extend(k);
    }
    let s = dist.summary();
    // Chunks cut short by the deadline are kept: their samples are as uniform as the rest.
    let stopped = s.count < total;
    let mut r = SearchResult::basic("sample", m, obj, best.0, best.1, t0.elapsed().as_secs_f64());
    r.runs = Some(RunStats::from_summary(&s));
    r.evaluations = s.count * n as u64;
    if !kept.is_empty() {
        r.qq = Some(crate::stats::normal::qq_points(&kept, s.mean, s.sd, 200));
    }
    r.distribution = Some(s);
    r.samples = kept;
    r.interrupted = stopped;
    Ok(r)
}

/// Samples chunk after chunk (in parallel batches) with the costs `c`; returns the chunks
/// done, in order (fewer than `chunks`, the last ones cut short, when stopped).
fn sample_chunks<C: ArcCost>(
    c: &C,
    obj: Objective,
    opt: &Options,
    (lo, hi): (f64, f64),
    chunks: u64,
    pb: &indicatif::ProgressBar,
) -> Vec<Chunk> {
    let n = c.len();
    let total = opt.samples;
    let keep = opt.keep_samples as u64;
    let batch = 4 * rayon::current_num_threads() as u64;
    let cost = |perm: &[u32]| match obj {
        Objective::Path => path_cost_of(c, perm),
        Objective::Tour => tour_cost_of(c, perm),
    };
    let mut parts: Vec<Chunk> = Vec::new();
    // The first batch runs whatever the clock says (each of its chunks to at least
    // `STOP_EVERY` samples), so that even a budget spent before sampling starts (the pilot,
    // the byte copy) returns a path and a distribution rather than none.
    while (parts.len() as u64) < chunks && (parts.is_empty() || !opt.stop.done()) {
        let next = parts.len() as u64;
        let end = (next + batch).min(chunks);
        let done: Vec<_> = (next..end)
            .into_par_iter()
            .map(|ch| {
                let mut rng = task_rng(opt.seed ^ SALT, ch);
                let mut d = Distribution::new(lo, hi, opt.bins);
                let mut perm: Vec<u32> = (0..n as u32).collect();
                let mut best = (f64::INFINITY, Vec::new());
                let mut kept = Vec::new();
                let count = CHUNK.min(total - ch * CHUNK);
                for s in 0..count {
                    // The deadline is looked at within chunks too: between batches only, a 1 s
                    // budget on 6D N=3 ran to 1.07-1.09 s (a batch is 8 chunks, 0.1 s), more
                    // time than the other methods of an equal-time comparison got.
                    if s % STOP_EVERY == 0 && s > 0 && opt.stop.done() {
                        break;
                    }
                    shuffle(&mut perm, || rng.next_u64());
                    let v = cost(&perm);
                    d.push(v);
                    if v < best.0 {
                        best = (v, perm.clone());
                    }
                    if ch * CHUNK + s < keep {
                        kept.push(v);
                    }
                }
                pb.inc(1);
                (d, best.0, best.1, kept)
            })
            .collect();
        parts.extend(done);
    }
    parts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::{CostKind, CostSpec, Model};
    use crate::matrix::build::build;
    use crate::space::{GridKind, Points};
    use phasetsp_kernels::classed::Classed;

    /// Stopped before it starts (a budget the pilot used up), sampling still returns a path
    /// and a distribution: its first batch, each chunk cut at the first look at the clock.
    #[test]
    fn a_spent_budget_still_samples_one_batch() {
        let pts = Points::grid(4, 3, GridKind::Rect, 0, None).unwrap();
        let m = build(&pts, &CostSpec::new(Model::Exact, CostKind::Time, 2.0).unwrap(), None).unwrap();
        let stop = crate::search::Stop::new();
        stop.interrupt();
        let r = solve(&m, Objective::Path, &Options { samples: 1000 * CHUNK, stop, ..Options::default() }).unwrap();
        let count = r.distribution.as_ref().unwrap().count;
        assert!(r.interrupted);
        assert_eq!(count % STOP_EVERY, 0, "every chunk stops at a look at the clock");
        assert!(count > 0 && count <= 4 * rayon::current_num_threads() as u64 * STOP_EVERY, "{count}");
        assert_eq!(crate::path::cost(&m, Objective::Path, &r.path), r.cost);
        assert_eq!(r.runs.unwrap().count, count);
    }

    /// The byte copy gives every sample the same cost, bit for bit, as the matrix itself: the
    /// same distribution, best path and kept costs, for paths and tours.
    #[test]
    fn byte_copy_samples_the_same_costs() {
        let pts = Points::grid(4, 3, GridKind::Rect, 0, None).unwrap();
        let m = build(&pts, &CostSpec::new(Model::Exact, CostKind::Time, 2.0).unwrap(), None).unwrap();
        let dense = Dense { c: m.data(), n: m.n() };
        let k = Classed::new(&dense).unwrap();
        let opt = Options { samples: 3 * CHUNK + 5, keep_samples: 100, ..Options::default() };
        let pb = indicatif::ProgressBar::hidden();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for obj in [Objective::Path, Objective::Tour] {
            let a = sample_chunks(&k, obj, &opt, (50.0, 150.0), 4, &pb);
            let b = sample_chunks(&dense, obj, &opt, (50.0, 150.0), 4, &pb);
            assert_eq!((a.len(), b.len()), (4, 4));
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.0.summary(), y.0.summary(), "{obj:?}");
                assert_eq!((x.1.to_bits(), &x.2), (y.1.to_bits(), &y.2), "{obj:?}");
                assert_eq!(bits(&x.3), bits(&y.3), "{obj:?}");
            }
            assert_eq!(a[0].3.len(), 100);
        }
    }
}
