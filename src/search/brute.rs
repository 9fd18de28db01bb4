//! Exhaustive enumeration: every open path (n!) or closed tour ((n-1)!, node 0 first), with the
//! exact minimum, every optimal order (count and the first few) and the full cost distribution.
//!
//! Parallel over two-node prefixes (rayon); each task runs the kernel's depth-first enumeration
//! with running prefix sums, in one pass: the histogram's range, the exact `[min, max]`, comes
//! from dynamic programming beforehand.

use super::{stop, Options, SearchResult};
use crate::error::{Error, Result};
use crate::matrix::CostMatrix;
use crate::path::Objective;
use crate::stats::Distribution;
use phasetsp_kernels::enumerate::{enumerate, one_by_one, Leaves};
use rayon::prelude::*;
use std::time::Instant;

/// Largest n enumerated without `force` (13! = 6.2e9 paths, tens of seconds on 2 cores).
pub const SAFE_MAX: usize = 13;
/// Optimal orders kept.
pub const KEEP_OPTIMAL: usize = 16;
/// Leaves per second per core assumed for the time estimate (with the histogram, measured here).
pub const LEAVES_PER_SEC_PER_CORE: f64 = 1.4e8;

/// Relative tolerance under which two costs count as the same optimum.
const TIE: f64 = 1e-9;

#[derive(Clone)]
struct Acc {
    best: f64,
    cut: f64,
    count: u64,
    paths: Vec<Vec<u32>>,
    dist: Distribution,
}

impl Acc {
    fn new(lo: f64, hi: f64, bins: usize) -> Acc {
        Acc { best: f64::INFINITY, cut: f64::INFINITY, count: 0, paths: Vec::new(), dist: Distribution::new(lo, hi, bins) }
    }
    #[inline(always)]
    fn leaf(&mut self, s: f64, p: &[u32]) {
        self.dist.push(s);
        if s <= self.cut {
            let tol = if self.best.is_finite() { TIE * self.best.abs() } else { 0.0 };
            if s < self.best - tol {
                self.best = s;
                self.cut = s + TIE * s.abs();
                self.count = 0;
                self.paths.clear();
            }
            self.count += 1;
            if self.paths.len() < KEEP_OPTIMAL {
                self.paths.push(p.to_vec());
            }
        }
    }
}

impl Leaves for Acc {
    #[inline(always)]
    fn leaf(&mut self, s: f64, p: &[u32]) {
        Acc::leaf(self, s, p)
    }
    #[inline(always)]
    fn six(&mut self, s: &[f64; 6], perm: &mut [u32], depth: usize) {
        let low = s[0].min(s[1]).min(s[2].min(s[3])).min(s[4].min(s[5]));
        if low <= self.cut {
            // A new or equal best among them: one at a time, with the orders.
            one_by_one(self, s, perm, depth);
        } else {
            self.dist.push6(s);
        }
    }
}

impl Acc {
    fn merge(&mut self, o: Acc) {
        self.dist.merge(&o.dist);
        let tol = if self.best.is_finite() && o.best.is_finite() { TIE * self.best.abs().min(o.best.abs()) } else { 0.0 };
        if o.best < self.best - tol {
            self.best = o.best;
            self.cut = o.cut;
            self.count = o.count;
            self.paths = o.paths;
        } else if (o.best - self.best).abs() <= tol {
            self.count += o.count;
            self.paths.extend(o.paths);
            self.paths.truncate(KEEP_OPTIMAL);
        }
    }
}

/// Number of orders enumerated for `n` nodes, as f64.
pub fn count(n: usize, obj: Objective) -> f64 {
    let k = if obj == Objective::Tour { n.saturating_sub(1) } else { n };
    (1..=k).map(|i| i as f64).product()
}

fn prefixes(n: usize, obj: Objective) -> Vec<Vec<u32>> {
    let n32 = n as u32;
    match obj {
        Objective::Path => (0..n32).flat_map(|a| (0..n32).filter(move |&b| b != a).map(move |b| vec![a, b])).collect(),
        Objective::Tour => (1..n32).flat_map(|b| (1..n32).filter(move |&c| c != b).map(move |c| vec![0, b, c])).collect(),
    }
}

/// Enumerates everything.
pub fn solve(m: &CostMatrix, obj: Objective, opt: &Options) -> Result<SearchResult> {
    let n = m.n();
    let t0 = Instant::now();
    let total = count(n, obj);
    if n > SAFE_MAX && !opt.force {
        let secs = total / (LEAVES_PER_SEC_PER_CORE * rayon::current_num_threads() as f64);
        return Err(Error::Refused(format!(
            "brute force on n = {n} enumerates {total:.3e} orders, estimated {} on {} threads; \
             the safe limit is n = {SAFE_MAX} (pass --force to run anyway, or use --method dp/bnb)",
            human_secs(secs),
            rayon::current_num_threads()
        )));
    }
    let small = matches!((obj, n), (Objective::Path, 0..=2) | (Objective::Tour, 0..=3));
    let c = m.data();
    let pre = if small { Vec::new() } else { prefixes(n, obj) };
    let run = |lo: f64, hi: f64, bins: usize, pb: &indicatif::ProgressBar| -> (Acc, bool) {
        if small {
            let mut acc = Acc::new(lo, hi, bins);
            let mut perm: Vec<u32> = (0..n as u32).collect();
            enumerate(c, n, &mut perm, 1, 0.0, obj == Objective::Tour, &mut acc);
            if obj == Objective::Path && n == 2 {
                perm.swap(0, 1);
                enumerate(c, n, &mut perm, 1, 0.0, false, &mut acc);
            }
            return (acc, false);
        }
        let parts: Vec<Option<Acc>> = pre
            .par_iter()
            .map(|p| {
                if opt.stop.done() {
                    return None;
                }
                let mut acc = Acc::new(lo, hi, bins);
                let mut perm = p.clone();
                perm.extend((0..n as u32).filter(|x| !p.contains(x)));
                let cost: f64 = p.windows(2).map(|w| c[w[0] as usize * n + w[1] as usize]).sum();
                enumerate(c, n, &mut perm, p.len(), cost, obj == Objective::Tour, &mut acc);
                pb.inc(1);
                Some(acc)
            })
            .collect();
        let stopped = parts.iter().any(Option::is_none);
        let mut acc = Acc::new(lo, hi, bins);
        for a in parts.into_iter().flatten() {
            acc.merge(a);
        }
        (acc, stopped)
    };
    let tasks = if small { 1 } else { pre.len() as u64 };
    let pb = stop::progress(opt.progress, tasks, "brute");
    // The histogram spans the exact [min, max], known beforehand from dynamic programming on
    // the costs and on their negation, so one pass suffices.
    let (lo, hi) = if opt.bins > 1 { exact_range(m, obj, opt)? } else { (0.0, 1.0) };
    let (acc, stopped) = run(lo, hi, opt.bins.max(1), &pb);
    pb.finish_and_clear();
    let summary = acc.dist.summary();
    // Interrupted before any prefix finished: the best nearest-neighbour path stands in.
    let (best, order) = match acc.paths.first() {
        Some(p) => (acc.best, p.clone()),
        None => {
            let p = super::nearest::best_start(m, obj, opt, n);
            (crate::path::cost(m, obj, &p), p)
        }
    };
    let mut r = SearchResult::basic("brute", m, obj, best, order, t0.elapsed().as_secs_f64());
    r.optimal = !stopped;
    r.lower_bound = (!stopped).then_some(acc.best);
    r.interrupted = stopped;
    r.distribution = Some(summary);
    r.optimal_count = Some(acc.count);
    r.optimal_paths = Some(acc.paths);
    r.evaluations = total as u64;
    Ok(r)
}

/// Cheapest and dearest order, by Held-Karp on the costs and on their negation.
fn exact_range(m: &CostMatrix, obj: Objective, opt: &Options) -> Result<(f64, f64)> {
    let plain = Options { progress: false, bins: 0, ..opt.clone() };
    let lo = super::held_karp::solve(m, obj, &plain)?.cost;
    let neg: Vec<f64> = m.data().iter().map(|v| -v).collect();
    let nm = CostMatrix::from_vec(m.n(), neg, m.meta.clone())?;
    let hi = -super::held_karp::solve(&nm, obj, &plain)?.cost;
    Ok((lo, hi))
}

/// "3.2 s", "4.1 min", "2.3 h", "5.0 years".
pub fn human_secs(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 86400.0 * 365.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.1} years", s / (86400.0 * 365.25))
    }
}
