//! Multi-start nearest neighbour with random tie breaking, as in the published study.
//!
//! From the current point, `c_min` is the cheapest unvisited successor; the tie set is every
//! unvisited `j` with `c_ij == c_min` or `|c_ij - c_min| < tol * c_min` (strict, tol = 2% by
//! default), and the next point is drawn uniformly from it. Runs are parallel (rayon); run `r`
//! draws from `task_rng(seed, r)`, so results do not depend on the thread count.

use super::run_log::RunLog;
use super::{task_rng, NnStarts, Options, SearchResult, TieStats};
use crate::error::{Error, Result};
use crate::matrix::CostMatrix;
use crate::path::{self, Objective};
use crate::stats::distribution::summarize;
use phasetsp_kernels::nearest::{argmin, ties};
use phasetsp_kernels::path_cost::{ArcCost, Dense};
use rand::Rng;
use rayon::prelude::*;
use std::time::Instant;

const SALT: u64 = 0x4E_4E00;

/// One nearest-neighbour run from `start`. Adds each step's tie-set size to `hist`.
pub fn run_from(m: &CostMatrix, start: u32, tol: f64, rng: &mut impl Rng, hist: &mut Vec<u64>) -> Vec<u32> {
    run_by(m.n(), start, tol, rng, hist, |i| {
        let row = m.row(i as usize);
        move |j: u32| row[j as usize]
    })
}

/// [`run_from`] over the first `n` nodes of `c`, whose costs are `m`'s (a dummy node after
/// them is never visited): the byte-index matrix gives the same path from an eighth of the
/// reads' memory.
pub fn run_on<C: ArcCost>(c: &C, n: usize, start: u32, tol: f64, rng: &mut impl Rng, hist: &mut Vec<u64>) -> Vec<u32> {
    run_by(n, start, tol, rng, hist, |i| move |j: u32| c.c(i as usize, j as usize))
}

/// The run itself, with row `i`'s costs read through `row_of(i)`.
fn run_by<R: Fn(u32) -> f64 + Copy>(
    n: usize,
    start: u32,
    tol: f64,
    rng: &mut impl Rng,
    hist: &mut Vec<u64>,
    row_of: impl Fn(u32) -> R,
) -> Vec<u32> {
    let mut cand: Vec<u32> = (0..n as u32).filter(|&j| j != start).collect();
    let mut order = Vec::with_capacity(n);
    order.push(start);
    let mut cur = start;
    let mut tie = Vec::new();
    while !cand.is_empty() {
        let row = row_of(cur);
        let (cmin, at) = argmin(&cand, row);
        let pick = if tol > 0.0 || cand.len() > 1 {
            ties(&cand, row, cmin, tol, &mut tie);
            let s = tie.len();
            if hist.len() <= s {
                hist.resize(s + 1, 0);
            }
            hist[s] += 1;
            if s > 1 {
                tie[rng.gen_range(0..s)] as usize
            } else {
                at
            }
        } else {
            at
        };
        cur = cand.swap_remove(pick);
        order.push(cur);
    }
    order
}

/// The start point of every run under the rule.
pub fn start_points(n: usize, runs: usize, rule: NnStarts, seed: u64) -> Vec<u32> {
    let random = |k: usize| {
        let mut rng = task_rng(seed ^ SALT, u64::MAX);
        (0..k).map(|_| rng.gen_range(0..n as u32)).collect::<Vec<_>>()
    };
    match rule {
        NnStarts::All => (0..n as u32).collect(),
        NnStarts::Random => random(runs),
        NnStarts::Paper if runs > 2 * n => (0..n as u32).flat_map(|s| std::iter::repeat_n(s, runs / n)).collect(),
        NnStarts::Paper => random(runs),
    }
}

/// Runs of nearest neighbour: `(costs, best order, tie histogram)`.
pub fn runs(m: &CostMatrix, obj: Objective, starts: &[u32], tol: f64, seed: u64) -> (Vec<f64>, Vec<u32>, Vec<u64>) {
    runs_numbered(m, None::<&Dense>, obj, starts, 0, tol, seed)
}

/// [`runs`] for runs numbered from `first` (run `first + r` starts at `starts[r]`), reading
/// `m`'s costs from `c` where given (as [`run_on`]), else from `m`'s rows.
fn runs_numbered<C: ArcCost>(
    m: &CostMatrix,
    c: Option<&C>,
    obj: Objective,
    starts: &[u32],
    first: usize,
    tol: f64,
    seed: u64,
) -> (Vec<f64>, Vec<u32>, Vec<u64>) {
    let out: Vec<(f64, Vec<u32>, Vec<u64>)> = starts
        .par_iter()
        .enumerate()
        .map(|(r, &s)| {
            let mut rng = task_rng(seed ^ SALT, (first + r) as u64);
            let mut hist = Vec::new();
            let order = match c {
                Some(c) => run_on(c, m.n(), s, tol, &mut rng, &mut hist),
                None => run_from(m, s, tol, &mut rng, &mut hist),
            };
            (path::cost(m, obj, &order), order, hist)
        })
        .collect();
    let mut hist: Vec<u64> = Vec::new();
    let mut best = 0;
    for (r, (c, _, h)) in out.iter().enumerate() {
        if *c < out[best].0 {
            best = r;
        }
        if hist.len() < h.len() {
            hist.resize(h.len(), 0);
        }
        for (a, b) in hist.iter_mut().zip(h) {
            *a += b;
        }
    }
    let costs = out.iter().map(|o| o.0).collect();
    let order = out.into_iter().nth(best).map(|o| o.1).unwrap_or_default();
    (costs, order, hist)
}

/// Runs in batches until the deadline (equal-time comparisons): random starts, run `r` still
/// drawing from `task_rng(seed, r)`; at least one batch completes.
fn until_deadline(m: &CostMatrix, obj: Objective, opt: &Options) -> (RunLog, Vec<u32>, Vec<u64>) {
    let n = m.n();
    let batch = 4 * rayon::current_num_threads();
    let mut rng = task_rng(opt.seed ^ SALT, u64::MAX);
    let (mut costs, mut best, mut hist) = (RunLog::default(), Vec::new(), Vec::new());
    let mut best_cost = f64::INFINITY;
    loop {
        let starts: Vec<u32> = (0..batch).map(|_| rng.gen_range(0..n as u32)).collect();
        let first = costs.count();
        let out: Vec<(f64, Vec<u32>, Vec<u64>)> = starts
            .par_iter()
            .enumerate()
            .map(|(r, &s)| {
                let mut rr = task_rng(opt.seed ^ SALT, first + r as u64);
                let mut h = Vec::new();
                let o = run_from(m, s, opt.tie_tol, &mut rr, &mut h);
                (path::cost(m, obj, &o), o, h)
            })
            .collect();
        for (c, o, h) in out {
            if c < best_cost {
                best_cost = c;
                best = o;
            }
            if hist.len() < h.len() {
                hist.resize(h.len(), 0);
            }
            for (a, b) in hist.iter_mut().zip(&h) {
                *a += b;
            }
            costs.push(c);
        }
        if opt.stop.done() {
            return (costs, best, hist);
        }
    }
}

/// The best pure nearest-neighbour order (no tie randomisation) over `k` starts spread evenly
/// over the points (all of them when `k >= n`): a start of the improvement methods.
pub fn best_start(m: &CostMatrix, obj: Objective, opt: &Options, k: usize) -> Vec<u32> {
    let (order, _) = best_start_within(m, None::<&Dense>, obj, opt, k, &super::Stop::new());
    order
}

/// [`best_start`], with the number of paths made: under a deadline the starts run in waves
/// of the thread count, and none starts once `stop` has fired (the first always runs). The
/// paths made are those of [`best_start`]'s first starts. At 15,625 points one path reads
/// 1 GB of costs, 0.25 s: 16 of them took 4 s of a 2 s budget. The costs are read from `c`
/// where given, the byte-index matrix (as [`run_on`]: the same paths), else from `m`.
pub fn best_start_within<C: ArcCost>(
    m: &CostMatrix,
    c: Option<&C>,
    obj: Objective,
    opt: &Options,
    k: usize,
    stop: &super::Stop,
) -> (Vec<u32>, usize) {
    let n = m.n();
    let k = k.clamp(1, n);
    let starts: Vec<u32> = (0..k).map(|i| (i * n / k) as u32).collect();
    // Without a deadline, one wave of every start.
    let wave = if stop.deadline().is_none() { k } else { rayon::current_num_threads().max(1) };
    let mut best: Option<(f64, Vec<u32>)> = None;
    let mut made = 0;
    for chunk in starts.chunks(wave) {
        if made > 0 && stop.done() {
            break;
        }
        let (costs, order, _) = runs_numbered(m, c, obj, chunk, made, 0.0, opt.seed);
        let cost = costs.iter().copied().fold(f64::INFINITY, f64::min);
        // Strictly lower only: among equal costs the first start's path, as in one wave.
        if best.as_ref().is_none_or(|(b, _)| cost < *b) {
            best = Some((cost, order));
        }
        made += chunk.len();
    }
    (best.map(|b| b.1).unwrap_or_default(), made)
}

/// Multi-start nearest neighbour with tie statistics.
pub fn solve(m: &CostMatrix, obj: Objective, opt: &Options) -> Result<SearchResult> {
    let t0 = Instant::now();
    let n = m.n();
    let (costs, order, hist) = match (opt.runs, opt.stop.deadline()) {
        (Some(0), _) => return Err(Error::invalid("runs", "must be >= 1")),
        (None, Some(_)) => until_deadline(m, obj, opt),
        (k, _) => {
            let starts = start_points(n, k.unwrap_or(10), opt.nn_starts, opt.seed);
            let (costs, order, hist) = runs(m, obj, &starts, opt.tie_tol, opt.seed);
            (RunLog::of(&costs), order, hist)
        }
    };
    let best = path::cost(m, obj, &order);
    let mut r = SearchResult::basic("nn", m, obj, best, order, t0.elapsed().as_secs_f64());
    let steps: u64 = hist.iter().sum();
    r.ties = Some(TieStats {
        max: hist.iter().rposition(|&c| c > 0).unwrap_or(1) as u32,
        tied_steps: hist.iter().skip(2).sum(),
        steps,
        histogram: hist,
    });
    r.runs = Some(costs.stats());
    // Of the kept runs: the first `KEPT_RUNS`, a sample of the rest.
    r.distribution = Some(summarize(costs.kept(), opt.bins));
    r.evaluations = costs.count() * (n as u64) * (n as u64) / 2;
    r.run_costs = costs.into_kept();
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matrix::MatrixMeta;
    use crate::search::testing::int_matrix;
    use rand::SeedableRng;

    /// Without a deadline every start runs, as in `best_start`; under one the starts run in
    /// waves of the thread count, a fired stop leaves the first wave only (with the path the
    /// same starts make in one batch), and a distant deadline all of them.
    #[test]
    fn starts_under_a_deadline_run_in_waves() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(4);
        let n = 30;
        // Costs 1-3: many exact ties, so the runs' random tie breaks count.
        let m = CostMatrix::from_vec(n, int_matrix(n, 4, &mut rng), MatrixMeta::external("t")).unwrap();
        let opt = Options::default();
        let k = 12;
        let all = best_start(&m, Objective::Path, &opt, k);
        let starts: Vec<u32> = (0..k).map(|i| (i * n / k) as u32).collect();
        assert_eq!(all, runs(&m, Objective::Path, &starts, 0.0, opt.seed).1);
        for threads in [1, 2, 5] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let far = crate::search::Stop::new().with_deadline(3600.0);
                assert_eq!(best_start_within(&m, None::<&Dense>, Objective::Path, &opt, k, &far), (all.clone(), k), "{threads} threads");
                let gone = crate::search::Stop::new().with_deadline(0.0);
                let (first, made) = best_start_within(&m, None::<&Dense>, Objective::Path, &opt, k, &gone);
                assert_eq!(made, threads, "{threads} threads");
                assert_eq!(first, runs(&m, Objective::Path, &starts[..threads], 0.0, opt.seed).1, "{threads} threads");
            });
        }
    }

    /// The runs read through the byte-index matrix (the open path's dummy node beside the real
    /// ones) make the very paths of the `f64` rows, tie draws and tie counts included, with
    /// and without the tolerance; and so do the improvement methods' starts.
    #[test]
    fn byte_rows_give_the_same_runs() {
        use phasetsp_kernels::classed::Classed;
        use phasetsp_kernels::path_cost::WithDummy;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
        let n = 40;
        let m = CostMatrix::from_vec(n, int_matrix(n, 5, &mut rng), MatrixMeta::external("t")).unwrap();
        let k = Classed::new(&WithDummy { c: m.data(), n }).unwrap();
        for tol in [0.0, 0.02, 0.3] {
            for start in [0, 17, 39] {
                let (mut ha, mut hb) = (Vec::new(), Vec::new());
                let a = run_from(&m, start, tol, &mut task_rng(3, u64::from(start)), &mut ha);
                let b = run_on(&k, n, start, tol, &mut task_rng(3, u64::from(start)), &mut hb);
                assert_eq!((a, ha), (b, hb), "tol {tol}, start {start}");
            }
        }
        let opt = Options::default();
        let gone = crate::search::Stop::new().with_deadline(0.0);
        for stop in [crate::search::Stop::new(), gone] {
            assert_eq!(
                best_start_within(&m, None::<&Dense>, Objective::Path, &opt, 10, &stop),
                best_start_within(&m, Some(&k), Objective::Path, &opt, 10, &stop)
            );
        }
    }
}
