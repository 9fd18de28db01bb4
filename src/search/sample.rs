//! Uniform random paths (Fisher-Yates on xoshiro, the kernel's division-free shuffle), streamed into a [`Distribution`]: count,
//! mean, sd, min, max, histogram; the best path; optionally the first costs kept for Q-Q plots.
//! Chunk `c` of samples draws from `task_rng(seed, c)`, so results do not depend on threads.

use super::{stop, task_rng, Options, RunStats, SearchResult};
use crate::error::{Error, Result};
use crate::matrix::CostMatrix;
use crate::path::{self, Objective};
use crate::stats::Distribution;
use phasetsp_kernels::path_cost::shuffle;
use rand::seq::SliceRandom;
use rand::RngCore;
use rayon::prelude::*;
use std::time::Instant;

const SALT: u64 = 0x5A_3B1E;
/// One chunk's result: its distribution, best cost and order, and kept costs.
type Chunk = (Distribution, f64, Vec<u32>, Vec<f64>);

/// Samples per parallel chunk.
pub const CHUNK: u64 = 8192;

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
    let keep = opt.keep_samples as u64;
    // Batches of chunks, so that a deadline (equal-time comparisons) is noticed promptly.
    let batch = 4 * rayon::current_num_threads() as u64;
    let mut parts: Vec<Option<Chunk>> = Vec::new();
    let mut next = 0;
    while next < chunks && !opt.stop.done() {
        let end = (next + batch).min(chunks);
        let done: Vec<_> = (next..end)
            .into_par_iter()
            .map(|c| {
                let mut rng = task_rng(opt.seed ^ SALT, c);
                let mut d = Distribution::new(lo, hi, opt.bins);
                let mut perm: Vec<u32> = (0..n as u32).collect();
                let mut best = (f64::INFINITY, Vec::new());
                let mut kept = Vec::new();
                let count = CHUNK.min(total - c * CHUNK);
                for s in 0..count {
                    shuffle(&mut perm, || rng.next_u64());
                    let v = path::cost(m, obj, &perm);
                    d.push(v);
                    if v < best.0 {
                        best = (v, perm.clone());
                    }
                    if c * CHUNK + s < keep {
                        kept.push(v);
                    }
                }
                pb.inc(1);
                Some((d, best.0, best.1, kept))
            })
            .collect();
        parts.extend(done);
        next = end;
    }
    if next < chunks {
        parts.push(None);
    }
    pb.finish_and_clear();
    let mut dist = Distribution::new(lo, hi, opt.bins);
    let mut best = (f64::INFINITY, Vec::new());
    let mut kept = Vec::new();
    let mut stopped = false;
    for p in parts {
        match p {
            Some((d, c, o, k)) => {
                dist.merge(&d);
                if c < best.0 {
                    best = (c, o);
                }
                kept.extend(k);
            }
            None => stopped = true,
        }
    }
    let s = dist.summary();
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
