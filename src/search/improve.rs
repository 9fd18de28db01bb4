//! The improvement methods' driver: `solve --method 2opt|oropt|ils`. It solves the assignment
//! problem for candidate lists and a patched start, picks each run's start and moves by what
//! the instance is (a tight or loose bound, few distinct costs), and runs the searches in
//! parallel, one run per task.

use super::local::{local_search, MoveSet};
use super::neighbours::Neighbours;
use super::run_log::RunLog;
use super::tour::Tour;
use super::{ils, nearest, sample, Method, Options, SearchResult, Start, Stop};
use crate::bound::assignment::{Assignment, NoLoops};
use crate::error::Result;
use crate::matrix::classed::Transposable;
use crate::matrix::CostMatrix;
use crate::path::{self, Objective};
use phasetsp_kernels::path_cost::{Dense, WithDummy};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Largest instance on which the assignment problem is solved for candidate lists and the
/// patching start. Above `AP_SPARSE_MIN` nodes it reads the costs in place (no copy), and it
/// pays there too: 6D N=5 time (15,626 nodes), 2 threads, seeds 1 and 2, 9804.1 and 9803.8 at
/// 10 s against 9844.3 and 9850.1 from nearest neighbour with plain lists (30 s: 9794.1 and
/// 9793.7 against 9801.0 and 9807.4), though the solve takes 1.3 s there and patching with the
/// lists 2.2 s more.
pub const AP_MAX: usize = 1 << 16;

/// Largest instance whose ILS runs start from branch-and-bound dives (tuned on 730 points; the
/// candidate graph is built in O(n^2)).
pub const DIVE_MAX: usize = 2000;
/// Share of the time left that the dives may take. Dives are worth more than kicks where the
/// bound is tight: 6D N=3 energy at 1 s, 8 seeds, mean 2173.753 with 30%, 2173.716 with 50%,
/// 2173.704 (every seed optimal) with 70%.
pub const DIVE_SHARE: f64 = 0.7;
/// Node limit of one dive.
pub const DIVE_NODES: u64 = 1000;
/// Candidate arcs per node, out and in, of a dive.
pub const DIVE_K: usize = 10;
/// Dives per run at most (what bounds them without a deadline).
pub const DIVES: usize = 32;
/// Separates the dives' random streams from other methods' under one seed.
const DIVE_SALT: u64 = 0xD1FE;

/// Kicks per node with which an ILS run from the NN/patching start on a loose-bound instance
/// probes it: if none of them improves it, the run starts again from a random order (keeping
/// the start if that stays better). On TSPLIB instances the start improves at once, and a
/// random start there can miss the optimum at 1 s on one thread (kro124p 37053, ftv170 2780).
/// On 6D N=3 time it improves too (703.46 to about 700.3), so the probe passes, but ILS then
/// settles at 699.574 and stays: what gets such runs out is the stall restart
/// ([`ils::Escape::Restart`]). Random orders rather than randomised NN paths: on 6D time
/// those reached 698.82 at 10 s (2 seeds) against 698.40.
pub const PROBE_PER_NODE: u64 = 2;

/// Plain cheapest arcs added to the reduced-cost lists where the assignment bound is loose.
pub const LOOSE_EXTRA: usize = 3;
/// On plateau instances the plain lists also take every arc tied with their `LOOSE_EXTRA`-th,
/// up to this many: cut by index, the ties left a biased part of each node's equally cheap
/// arcs out (6D N=3 time has nodes with 2 to 26 arcs tied at their cheapest). There, one
/// thread, 36,000 kicks, seeds 1-40: 698.694 against 698.892 (cap 30: 698.717, 64: 698.696;
/// ties with the 2nd: 698.683, the 1st: 698.863, the 4th or 5th: 698.84, 698.74 and slower);
/// 2 threads, seeds 1-40 at 1 s: 698.518 against 698.625; seeds 1-8 at 10 s: 697.946 against
/// 698.174, better on every seed. Completing the reduced-cost lists' ties as well: 698.746,
/// and slower.
pub const TIED_MAX: usize = 20;

/// Neighbour-list length for `n` nodes.
pub fn neighbour_k(n: usize) -> usize {
    if n <= 1000 {
        8
    } else {
        6
    }
}

/// Improvement threshold for a matrix: 1e-9 of its largest entry.
pub fn eps_for(m: &CostMatrix) -> f64 {
    // In parallel: one pass over 4,097^2 entries took 35-70 ms of a 1 s budget.
    let big = m.data().par_chunks(1 << 16).map(|c| c.iter().fold(0.0f64, |a, &b| a.max(b.abs()))).reduce(|| 0.0, f64::max);
    1e-9 * big.max(1e-300)
}

/// Runs 2-opt, Or-opt or ILS on `m` (for open paths through the dummy node).
///
/// Where the costs take at most 256 distinct values (time on rectangular grids) the search
/// reads them as byte indices ([`Classed`](phasetsp_kernels::classed::Classed)): the same values bit for bit, and the same results,
/// from a matrix an eighth the size (one thread, the same kicks, alternating runs: 6D N=3 time
/// 200,000 kicks in 3.2-4.1 s against 3.7-4.4 s; 6D N=4 time 30,000 in 4.6-4.8 s against
/// 6.2-6.6 s).
pub fn solve(m: &CostMatrix, obj: Objective, method: Method, opt: &Options) -> Result<SearchResult> {
    // The clock starts here: the byte matrix's build is part of the search's time.
    let t0 = Instant::now();
    let (dummy, dense) = (WithDummy { c: m.data(), n: m.n() }, Dense { c: m.data(), n: m.n() });
    // An optimisation only: where its n^2 bytes do not fit, the search reads the f64s.
    let room = crate::error::check_memory("", (m.n() as u128 + 1).pow(2), opt.max_memory).is_ok();
    let classed = match obj {
        _ if !room => None,
        Objective::Path => crate::matrix::classed::build(&dummy),
        Objective::Tour => crate::matrix::classed::build(&dense),
    };
    match (obj, classed) {
        (_, Some(k)) => solve_with(m, &k, obj, method, opt, t0),
        (Objective::Path, None) => solve_with(m, &dummy, obj, method, opt, t0),
        (Objective::Tour, None) => solve_with(m, &dense, obj, method, opt, t0),
    }
}

/// The assignment problem's solution, patched into a tour, and whether the bound is tight.
struct Ap {
    /// The tour matrix (the dummy node added for open paths), copied where the dense solver
    /// runs (up to `AP_SPARSE_MIN` nodes): the dives read it. Above, the sparse solver reads
    /// the costs in place (at 15,626 nodes the copy took 1.4-2.8 s and 1.95 GB).
    w: Option<Vec<f64>>,
    /// Its solved assignment.
    sol: Assignment,
    /// The patched tour.
    patched: Vec<u32>,
    /// Patched cost within `TIGHT` of the bound: the assignment's arcs are nearly a tour.
    tight: bool,
    /// Arc-cost reads of the solve, the patching and the candidate lists.
    lookups: u64,
}

/// Arcs per row of the assignment problem's sparse start (plus every column's 4 cheapest).
const AP_SPARSE_K: usize = 16;
/// Above this many nodes the assignment problem starts sparse: at 4,097 points it then takes
/// 0.25-0.4 s rather than 1-2 s, which fits into a 1 s budget (6D N=4 time at 1 s: 2948.2
/// against 3022.2; the random 4,096 grid: 2896.58 against 3230.56). Below it the dense solver
/// takes at most a few tenths, and its optimal duals (among several) are the ones every
/// recorded run used.
const AP_SPARSE_MIN: usize = 2000;

/// The sparse assignment start gives up once its augmentations over all arcs have read this
/// many passes over the matrix: the search then starts from nearest neighbour rather than
/// waiting out the assignment's share of the time. None was needed on the 6D grids up to
/// N=5 or the random 4,096 grid; on 6D N=6 time (46,656 points) they took the whole share
/// (150 s of a 200 s run, unfinished), so 30 and 60 s runs made no kick at all.
const AP_FALLBACK_PASSES: u64 = 2;

/// A patched tour within this factor of the assignment bound counts as tight (6D N=3 energy:
/// 1.005, random 4,096 points: 1.00001; 6D N=3 time: 1.032).
const TIGHT: f64 = 1.01;

impl Ap {
    /// Solves the assignment problem on `c`'s tour matrix and patches it; beside patching
    /// (sequential, 0.17-0.29 s at 4,097 nodes) another thread builds the candidate lists, `k`
    /// per node by reduced cost, and where the bound is loose `LOOSE_EXTRA` by plain cost too
    /// (on one thread those only when needed).
    fn solve<C: Transposable>(
        m: &CostMatrix,
        obj: Objective,
        stop: &Stop,
        c: &C,
        k: usize,
        max_memory: Option<u128>,
    ) -> Option<(Ap, Neighbours)> {
        // The sparse solver reads the costs in place; the dense one, and the dives, a copy.
        let big = c.len();
        let (sol, w) = if big > AP_SPARSE_MIN {
            let cap = AP_FALLBACK_PASSES * (big as u64).pow(2);
            (Assignment::solve_sparse_rows_capped(big, &NoLoops { c }, AP_SPARSE_K, stop, cap), None)
        } else {
            let (_, w) = crate::bound::tour_matrix(m, obj);
            (Assignment::solve_within(big, &w, stop), Some(w))
        };
        let sol = sol?;
        let spare = rayon::current_num_threads() > 1;
        let ((patched, patch_reads), (reduced, plain)) = rayon::join(
            // Patching reads the byte-index matrix where there is one (6D N=4 time, one
            // thread: 0.17-0.29 s against 0.34-0.41 s on the 8-byte tour matrix).
            || match &w {
                Some(w) if C::ENTRY_BYTES == 8 => super::patching::patch_counted(m.n(), obj, &Dense { c: w, n: big }, &sol),
                // Patching reads columns: from a transposed byte copy where one fits (6D N=5
                // time, 2 threads: 1.9-2.0 s with the copy's 0.55 s, against 3.0-3.2 s in
                // place; the same tour; the copy in 8 x 8 blocks since b3474c1, 0.2-0.25 s).
                None if crate::error::check_memory("", (big as u128).pow(2) * C::ENTRY_BYTES as u128, max_memory).is_ok() => {
                    match c.transposed() {
                        Some(ct) => super::patching::patch_counted_transposed(m.n(), obj, c, &ct, &sol),
                        None => super::patching::patch_counted(m.n(), obj, c, &sol),
                    }
                }
                _ => super::patching::patch_counted(m.n(), obj, c, &sol),
            },
            || {
                let (u, v) = sol.duals();
                (Neighbours::reduced(c, k, &u, &v), spare.then(|| Neighbours::new(c, LOOSE_EXTRA)))
            },
        );
        let tight = path::cost(m, obj, &patched) <= TIGHT * sol.cost_in(&NoLoops { c }).max(0.0);
        // Every candidate list reads the whole matrix once.
        let lists = if tight { 1 } else { 2 };
        let lookups = sol.lookups() + patch_reads + lists * (c.len() as u64).pow(2);
        let nb = if tight {
            reduced
        } else {
            // A loose bound's reduced costs mislead on plateaus of tied costs: the plain
            // cheapest arcs join the lists (6D N=3 time: 699.17 against 699.48 at 1 s, mean
            // of 4 seeds), and candidates are gain-pruned.
            let plain = plain.unwrap_or_else(|| Neighbours::new(c, LOOSE_EXTRA));
            reduced.union(plain).with_prune(true)
        };
        Some((Ap { w, sol, patched, tight, lookups }, nb))
    }
}

/// Plateau instances: at most this many distinct arc costs (6D N=3 time: 12; the TSPLIB
/// instances with a loose bound: 116 and more).
pub const PLATEAU_VALUES: usize = 32;
/// Largest plateau instance whose ILS runs all start at random (6D N=4 time, 4,097 nodes:
/// 2950.25 at 10 s from random starts against 2946.98 with the NN start in the mix).
pub const PLATEAU_MAX: usize = 2000;

/// Candidates per node by reduced cost for ILS where the costs take at most `PLATEAU_VALUES`
/// distinct values on at most `PLATEAU_MAX` points (the lists are built before the bound is
/// known to be loose). Shorter lists make kicks cheaper there, and the tied plain arcs stay:
/// 6D N=3 time at 1 s, 2 threads, against 8: seeds 1-24 698.195 / 698.282, 25-72 698.259 /
/// 698.357, 101-148 698.251 / 698.307 (7: 698.209, 5: 698.234 on 101-148; 4, 10 and 12 on
/// 1-24: 698.302, 698.305, 698.336); at 10 s, seeds 1-8, 697.885 against 697.914.
pub const PLATEAU_K: usize = 6;

/// The distinct arc costs of `m`, ascending, where ILS may treat it as a plateau instance:
/// costs that take at most `PLATEAU_VALUES` distinct values on at most `PLATEAU_MAX` points
/// (6D time grids). It is one when the assignment bound is loose as well.
fn few_values(m: &CostMatrix, method: Method) -> Option<Vec<f64>> {
    if method == Method::Ils && m.n() <= PLATEAU_MAX {
        crate::matrix::stats::distinct_values(m, PLATEAU_VALUES)
    } else {
        None
    }
}

/// Largest loose-bound instance whose odd ILS runs start at random; above it every run starts
/// from the better of NN and patching. At 4,097 nodes a random start needs seconds of local
/// search to catch up (6D N=4 time, 2 threads, seeds 1-3: 2948.13, 2947.94, 2947.15 at 1 s
/// against 2948.38, 2947.94, 2948.13 mixed; 2945.993 on all three at 10 s against 2946.43,
/// 2945.99, 2945.99).
pub const MIXED_MAX: usize = 2000;

/// What `Start::Auto` means for ILS: where the assignment bound is loose, even runs start from
/// the better of NN and patching (and probe it: see `PROBE_PER_NODE`), odd runs at random
/// (up to `MIXED_MAX` points); on plateau instances every run at random. There the NN start
/// leads ILS into a trap (6D N=3 time, 1 s, seeds 1-8: 698.961 with every run at random
/// against 699.137 mixed; one thread: about 699.3 against 699.574). Elsewhere `Nn`.
fn auto_start(method: Method, ap: Option<&Ap>, plateau: bool, n: usize) -> Start {
    if method != Method::Ils || ap.is_none_or(|a| a.tight) || n > MIXED_MAX {
        Start::Nn
    } else if plateau {
        Start::Random
    } else {
        Start::Mixed
    }
}

/// The start of every run, and the arc-cost reads that made them (a nearest-neighbour path
/// reads half the matrix); `start` is resolved (`Auto` means `Nn` here).
fn starts<C: phasetsp_kernels::path_cost::ArcCost>(
    m: &CostMatrix,
    c: &C,
    obj: Objective,
    start: &Start,
    opt: &Options,
    runs: usize,
    ap: Option<&Ap>,
) -> Result<(Vec<Vec<u32>>, u64)> {
    Ok(match start {
        Start::Mixed => {
            let (mut v, reads) = starts(m, c, obj, &Start::Nn, opt, 1, ap)?;
            let nn = v.pop().expect("one start");
            ((0..runs).map(|r| if r % 2 == 0 { nn.clone() } else { sample::random_order(m.n(), opt.seed, r as u64) }).collect(), reads)
        }
        Start::Given(p) => {
            path::validate(p, m.n())?;
            (vec![p.clone(); runs], 0)
        }
        Start::Random => ((0..runs).map(|r| sample::random_order(m.n(), opt.seed, r as u64)).collect(), 0),
        Start::Nn | Start::Auto => {
            // Out of time with the assignment solved (at 4,097 points it and patching can take
            // the whole of a 1 s budget): the patched tour, without the NN paths (0.1 s and more
            // there; 6D N=4 time at 1 s, seeds 1-16: runs ended at up to 1.55 s, now 1.06 s).
            if let Some(a) = ap.filter(|_| opt.stop.done()) {
                return Ok((vec![a.patched.clone(); runs], 0));
            }
            // The better of nearest neighbour and assignment patching. With the assignment
            // problem solved, patching is the start that matters (on phase-space grids it is
            // 2-15% below the best NN path) and NN only guards against the rare case where it is
            // not: a few starts do. Without it, NN from every start up to 2,000 points.
            // Past 2,000 points with the assignment solved, 2 starts: patching is far better
            // there (6D N=4 time: 2948.6 against 3038.6 for the best of 16 NN paths, which took
            // 0.3 s).
            let k = match ap {
                Some(_) if m.n() > 2000 => 2,
                Some(_) => 16,
                None if m.n() > 2000 => 16,
                None => m.n(),
            }
            .clamp(1, m.n());
            // Under a deadline the paths stop at `NN_SHARE` of the time left (one wave at least).
            // The paths read the byte matrix where there is one: each step's scattered reads
            // then touch an eighth of the memory (the same paths).
            let bytes = (C::ENTRY_BYTES == 1).then_some(c);
            let (nn, made) = nearest::best_start_within(m, bytes, obj, opt, k, &opt.stop.share(NN_SHARE));
            let best = match ap {
                Some(a) if path::cost(m, obj, &a.patched) < path::cost(m, obj, &nn) => a.patched.clone(),
                _ => nn,
            };
            (vec![best; runs], made as u64 * (m.n() as u64).pow(2) / 2)
        }
    })
}

/// Share of the time left that the improvement methods' nearest-neighbour starts may take
/// (their first wave, one path per thread, always runs).
pub const NN_SHARE: f64 = 0.3;

/// Runs per batch of multi-start 2-opt and Or-opt (`multi_start`, private).
pub const MULTI_BATCH: usize = 8;
/// Separates the multi-start runs' random streams from other methods' under one seed.
const MULTI_SALT: u64 = 0x3A17;

/// The start of run `r >= 1` of multi-start 2-opt or Or-opt: a uniformly random order for
/// `--start random` (and odd runs of `--start mixed`); otherwise a nearest-neighbour path with
/// random ties (the `nn` method's tie rule and tolerance) from a random point, so that runs
/// differ (from one start every run would reach the same local optimum).
fn multi_start(m: &CostMatrix, start: &Start, opt: &Options, r: usize) -> Vec<u32> {
    use rand::Rng;
    if matches!(start, Start::Random) || (matches!(start, Start::Mixed) && r % 2 == 1) {
        return sample::random_order(m.n(), opt.seed, r as u64);
    }
    let mut rng = super::task_rng(opt.seed ^ MULTI_SALT, r as u64);
    let s = rng.gen_range(0..m.n() as u32);
    nearest::run_from(m, s, opt.tie_tol, &mut rng, &mut Vec::new())
}

/// Most free nodes (a path's points, a tour's but one) on which ILS first solves the problem
/// exactly by dynamic programming (16 points: a few milliseconds) and stops its runs at the
/// optimum: without it a run on 4 points kicked for the whole second of its default budget,
/// not knowing it was done. The result stays ILS's own path (the optimum is its `lower_bound`).
pub const ILS_PROVE_MAX: usize = 16;

fn solve_with<C: Transposable>(m: &CostMatrix, c: &C, obj: Objective, method: Method, opt: &Options, t0: Instant) -> Result<SearchResult> {
    let n = m.n();
    // Held-Karp's table grows with the free nodes: all of them for a path, n - 1 for a tour.
    let free = if obj == Objective::Path { n } else { n - 1 };
    let (optimum, proof_reads) = if method == Method::Ils && free <= ILS_PROVE_MAX {
        let exact = super::held_karp::solve(m, obj, &Options { progress: false, ..opt.clone() })?;
        (exact.optimal.then_some(exact.cost), exact.evaluations)
    } else {
        (None, 0)
    };
    // The runs stop at the target or at the optimum, whichever is higher (no run goes below it).
    let asked = opt.target;
    let target = match (asked, optimum) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    };
    let opt = &Options { target, stop: if target.is_some() { opt.stop.with_goal() } else { opt.stop.clone() }, ..opt.clone() };
    let runs = opt.runs.unwrap_or(if method == Method::Ils { rayon::current_num_threads() } else { 1 }).max(1);
    // The assignment problem, where affordable, gives the candidate lists (reduced costs) and,
    // through patching, a start. Under a deadline it may take at most 60% of what is left
    // (dense, O(n^3): 0.02-0.1 s at 730 points), 80% from the sparse start (0.25-0.45 s at
    // 4,097 points with the tour matrix: at 60% one 1 s run in six on one thread fell back to
    // nearest neighbour, 3230.56 against 2896.58 on the random grid); past that the search
    // starts from nearest neighbour instead.
    let values = few_values(m, method);
    let few = values.is_some();
    let k = if few { PLATEAU_K } else { neighbour_k(c.len()) };
    let share = if c.len() > AP_SPARSE_MIN { 0.8 } else { 0.6 };
    // The dense solver's tour matrix is a copy of the whole matrix: an optimisation, left out
    // where it does not fit (the sparse solver reads the costs in place).
    let ap_fits = c.len() > AP_SPARSE_MIN || crate::matrix::build::check_copies("", c.len(), 1, opt.max_memory).is_ok();
    // Plateau instances' tied lists need no bound: another thread builds them beside the
    // assignment solve (6D N=3 time, 2 threads: the set-up 21-24 ms rather than 26-34 ms, the
    // same lists and walks). On one thread they wait until the bound shows them needed.
    let early = few && rayon::current_num_threads() > 1;
    let (solved, tied) = rayon::join(
        || if c.len() <= AP_MAX && ap_fits { Ap::solve(m, obj, &opt.stop.share(share), c, k, opt.max_memory) } else { None },
        || early.then(|| Neighbours::tied(c, LOOSE_EXTRA, TIED_MAX)),
    );
    let (ap, nb) = match solved {
        Some((a, nb)) => (Some(a), nb),
        None => (None, Neighbours::new(c, k)),
    };
    let plateau = few && ap.as_ref().is_some_and(|a| !a.tight);
    // The set-up's arc-cost reads, which the runs share: the proof, the assignment problem
    // with patching, the candidate lists (one pass over the matrix each) and the starts.
    let pass = (c.len() as u64).pow(2);
    let lists = u64::from(ap.is_none()) + u64::from(plateau);
    let mut setup = proof_reads + ap.as_ref().map_or(0, |a| a.lookups) + lists * pass;
    let start = if opt.start == Start::Auto { auto_start(method, ap.as_ref(), plateau, n) } else { opt.start.clone() };
    let stall_per_node = if plateau { ils::PLATEAU_STALL_PER_NODE } else { ils::STALL_PER_NODE };
    // On plateau instances a kicked walk a little worse than the current one is sometimes kept.
    let uphill = match values.as_deref() {
        Some([lo, next, ..]) if plateau => ils::UPHILL_GAP * (next - lo),
        _ => 0.0,
    };
    let nb = if plateau { nb.union(tied.unwrap_or_else(|| Neighbours::tied(c, LOOSE_EXTRA, TIED_MAX))) } else { nb };
    // Gain-pruned lists (a loose bound) are ordered by cost, which cuts the candidate loops
    // short. On 6D N=3 time the segment exchange's kicks are about 13% faster (2 threads,
    // 60,000 kicks, seeds 1-6: 0.75-0.79 s against 0.88-0.90 s), the mean at 1 s the same
    // (seeds 1-48, 101-148, 201-248: 698.177 against 698.188) and at 10 s lower (seeds 1-8:
    // 697.795 against 697.847, every seed at or below 697.957 against 6 of 8). With the point
    // exchange's gain rule as well: 6D N=4 time at 1 s, seeds 1-16, 2947.116 against 2947.252
    // (as many seeds better as worse); the TSPLIB instances stay optimal at 1 s on 1 and 2
    // threads.
    let nb = if nb.prune { nb.by_cost() } else { nb };
    let (mut init, start_reads) = starts(m, c, obj, &start, opt, runs, ap.as_ref())?;
    setup += start_reads;
    // 2-opt and Or-opt runs after the first start from randomised starts: from one start every
    // run would reach the same local optimum.
    let varied = method != Method::Ils && !matches!(start, Start::Given(_));
    if varied {
        for (r, o) in init.iter_mut().enumerate().skip(1) {
            *o = multi_start(m, &start, opt, r);
        }
    }
    // Where the bound is tight, every run starts from the best of a series of randomised
    // branch-and-bound dives instead: their first tours beat patching by far (6D N=3 energy:
    // 2173.70-2174.70 against 2181.47).
    // Every run has the same start here, so one candidate graph serves them all.
    let dive = ap
        .as_ref()
        .filter(|a| a.tight && method == Method::Ils && opt.start == Start::Auto && c.len() <= DIVE_MAX)
        .and_then(|a| Some(super::dive::Candidates::new(n, obj, a.w.as_ref()?, &a.sol, &init[0], DIVE_K)));
    // Its graph reads every row and every column once.
    if dive.is_some() {
        setup += 2 * pass;
    }
    let probe = opt.start == Start::Auto && start == Start::Mixed;
    let eps = eps_for(m);
    let moves = match method {
        Method::TwoOpt => MoveSet { two_opt: true, ..MoveSet::NONE },
        Method::OrOpt => MoveSet { or_opt: true, ..MoveSet::NONE },
        _ if plateau => MoveSet::PLATEAU,
        _ => MoveSet::ALL,
    };
    // The walk of an order: the dummy (node n) first for open paths; the tour as given otherwise.
    let walk = |order: Vec<u32>| -> Vec<u32> {
        if obj == Objective::Path {
            std::iter::once(n as u32).chain(order).collect()
        } else {
            order
        }
    };
    // 2-opt and Or-opt given a budget and no run count: one run from the start, then runs
    // from randomised starts ([`multi_start`]) until the deadline or the evaluation budget
    // (`Some(None)`: the deadline alone).
    let multi = (varied && opt.runs.is_none()).then_some(opt.evaluations).filter(|e| e.is_some() || opt.stop.deadline().is_some());
    // What the randomised starts of `k` runs cost in arc reads (a nearest-neighbour path reads
    // half the matrix, a random order's cost n arcs), beside the moves' evaluations.
    let per_start = if matches!(start, Start::Random) { n as u64 } else { (n as u64).pow(2) / 2 };
    let started_at = |k: usize| if varied { k.saturating_sub(1) as u64 * per_start } else { 0 };
    let pb = super::stop::progress(opt.progress && method == Method::Ils, runs as u64, "ils runs");
    // Runs beyond the thread count wait for a free thread. Under a deadline each wave of runs
    // gets an equal share of the time left when it starts; without that, the later waves
    // would start at the deadline and return their start's local optimum.
    let threads = rayon::current_num_threads().max(1);
    let waves = runs.div_ceil(threads);
    let started = AtomicUsize::new(0);
    let tour = |w: Vec<u32>| if moves.reverses() { Tour::new(c, &w, eps) } else { Tour::arcs_only(c, &w, eps) };
    // Evaluations are counted in moves and kicks, each worth a look at every node of the walk
    // (`big` arc lookups).
    let big = c.len() as u64;
    // Under an evaluation budget ILS's runs split it evenly; the dives may take up to
    // `DIVE_SHARE` of a run's share (as of its time under a deadline), the kicks the rest.
    // What the set-up read is spent first.
    let run_budget = if method == Method::Ils { opt.evaluations.map(|e| e.saturating_sub(setup) / runs as u64) } else { None };
    let one = |r: usize, order: Vec<u32>| -> Option<(f64, Vec<u32>, u64, bool)> {
        // A run that would start after the target was reached has nothing to add: it is
        // left out rather than counted with its unsearched start.
        if opt.stop.goal_reached() {
            return None;
        }
        let wave = (started.fetch_add(1, Ordering::Relaxed) / threads).min(waves - 1);
        let opt = &Options { stop: opt.stop.share(1.0 / (waves - wave) as f64), ..opt.clone() };
        let dive_stop = opt.stop.share(DIVE_SHARE);
        let max_work = run_budget.map_or(u64::MAX, |b| (DIVE_SHARE * b as f64) as u64);
        let (order, dived) = match &dive {
            Some(cand) => {
                let goal = opt.target.map_or(f64::NEG_INFINITY, |g| g + eps);
                let lim = super::dive::Limits { max_nodes: DIVE_NODES, short: true, max_work, goal };
                let mut rng = super::task_rng(opt.seed ^ DIVE_SALT, r as u64);
                let (found, work) = cand.dives_counted(&order, &lim, DIVES, &dive_stop, &mut rng);
                (found.unwrap_or(order), work.div_ceil(big))
            }
            None => (order, 0),
        };
        let mut t = tour(walk(order));
        let mut evals = dived + local_search(&mut t, &nb, moves, &opt.stop);
        let mut stopped = false;
        let mut fallback = None;
        let mut ils_opt = opt.clone();
        if probe && r.is_multiple_of(2) {
            let kicks = PROBE_PER_NODE * n as u64;
            let first = t.cost;
            let (e, s) = ils::iterate(
                &mut t,
                &nb,
                &Options { iterations: Some(kicks.min(opt.iterations.unwrap_or(u64::MAX))), evaluations: None, ..opt.clone() },
                r as u64,
                ils::Acceptance { uphill, ..ils::Acceptance::new(ils::Escape::Kick, stall_per_node) },
                moves,
            );
            evals += e;
            stopped = s;
            ils_opt.iterations = opt.iterations.map(|k| k.saturating_sub(kicks));
            if t.cost >= first - eps && !stopped && ils_opt.iterations != Some(0) {
                let order = sample::random_order(n, opt.seed, (runs + r) as u64);
                fallback = Some(std::mem::replace(&mut t, tour(walk(order))));
                evals += local_search(&mut t, &nb, moves, &opt.stop);
            }
        }
        // What is left of the run's evaluation budget, for the kicks.
        ils_opt.evaluations = run_budget.map(|b| b.saturating_sub(evals * big));
        if method == Method::Ils && !stopped && ils_opt.iterations != Some(0) && ils_opt.evaluations != Some(0) {
            // A run from the NN/patching start on a loose-bound instance restarts at random
            // when it stalls: the start's basin can hold it for good (6D N=3 time).
            let escape = if probe && r.is_multiple_of(2) { ils::Escape::Restart } else { ils::Escape::Kick };
            let acc = ils::Acceptance { uphill, ..ils::Acceptance::new(escape, stall_per_node) };
            let (e, s) = ils::iterate(&mut t, &nb, &ils_opt, r as u64, acc, moves);
            evals += e;
            stopped = s;
        }
        if let Some(f) = fallback.filter(|f| f.cost < t.cost) {
            t = f;
        }
        pb.inc(1);
        let mut order = t.order();
        if obj == Objective::Path {
            order.remove(0);
        }
        Some((path::cost(m, obj, &order), order, evals, stopped))
    };
    let first: Vec<(f64, Vec<u32>, u64, bool)> = init.into_par_iter().enumerate().filter_map(|(r, o)| one(r, o)).collect();
    let mut launched = first.len();
    // Only the best run keeps its path, and the log bounds what the costs take: a long
    // multi-start on a small instance makes millions of runs.
    let mut log = RunLog::default();
    let mut spent = setup;
    let mut best: Option<(f64, Vec<u32>)> = None;
    for (cost, order, evals, _) in first {
        spent += evals * big;
        log.push(cost);
        if best.as_ref().is_none_or(|b| cost < b.0) {
            best = Some((cost, order));
        }
    }
    let (mut best_cost, mut best_path) = best.expect("at least one run");
    if let Some(budget) = multi {
        // More runs, in batches of a fixed size (so that an evaluation budget gives the same
        // runs on any number of threads), until the budget is spent. Runs the deadline cut
        // short are left out (the first run stays), though what they read is counted.
        while !opt.stop.done() && budget.is_none_or(|e| spent + started_at(launched) < e) {
            let more: Vec<_> = (launched..launched + MULTI_BATCH)
                .into_par_iter()
                .filter_map(|r| one(r, multi_start(m, &start, opt, r)).map(|x| (x.0, x.1, x.2, opt.stop.done())))
                .collect();
            launched += MULTI_BATCH;
            for (cost, order, evals, cut) in more {
                spent += evals * big;
                if cut {
                    continue;
                }
                log.push(cost);
                if cost < best_cost {
                    (best_cost, best_path) = (cost, order);
                }
            }
        }
    }
    pb.finish_and_clear();
    let mut res = SearchResult::basic(method.name(), m, obj, best_cost, best_path, t0.elapsed().as_secs_f64());
    res.runs = Some(log.stats());
    res.run_costs = log.into_kept();
    res.evaluations = spent + started_at(launched);
    res.interrupted = opt.stop.interrupted();
    if let Some(o) = optimum {
        res.optimal = best_cost <= o + eps;
        res.lower_bound = Some(o);
    }
    res.target_reached = asked.map(|t| best_cost <= t + eps);
    Ok(res)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::testing::int_matrix;
    use phasetsp_kernels::classed::Classed;
    use rand::SeedableRng;

    /// The byte-index matrix gives the same search as the f64 one, path and cost bit for bit,
    /// for both objectives (and the search takes it: the values are few).
    #[test]
    fn classed_costs_search_alike() {
        use crate::matrix::MatrixMeta;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(8);
        let n = 35;
        let data: Vec<f64> = int_matrix(n, 8, &mut rng).into_iter().map(|x| x * 0.37).collect();
        let m = CostMatrix::from_vec(n, data, MatrixMeta::external("t")).unwrap();
        let opt = Options { iterations: Some(3000), ..Options::default() };
        for obj in [Objective::Path, Objective::Tour] {
            let via_solve = solve(&m, obj, Method::Ils, &opt).unwrap();
            let plain = match obj {
                Objective::Path => solve_with(&m, &WithDummy { c: m.data(), n }, obj, Method::Ils, &opt, Instant::now()),
                Objective::Tour => solve_with(&m, &Dense { c: m.data(), n }, obj, Method::Ils, &opt, Instant::now()),
            }
            .unwrap();
            let k = Classed::new(&Dense { c: m.data(), n }).unwrap();
            assert!(k.values().len() <= 8);
            assert_eq!((via_solve.cost.to_bits(), &via_solve.path), (plain.cost.to_bits(), &plain.path), "{obj:?}");
        }
    }

    /// What the set-up reads is charged to the search: the assignment problem with patching
    /// and lists, and the 16 NN paths of the start, before any move is counted.
    #[test]
    fn the_set_up_is_counted() {
        use crate::matrix::MatrixMeta;
        let n = 40;
        let data = int_matrix(n, 50, &mut rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(6));
        let m = CostMatrix::from_vec(n, data, MatrixMeta::external("t")).unwrap();
        let (ap, _) = Ap::solve(&m, Objective::Path, &Stop::new(), &WithDummy { c: m.data(), n }, 8, None).unwrap();
        let nn = 16 * (n as u64).pow(2) / 2;
        for method in [Method::TwoOpt, Method::OrOpt] {
            let r = solve(&m, Objective::Path, method, &Options { iterations: Some(0), ..Options::default() }).unwrap();
            assert!(
                r.evaluations >= ap.lookups + nn && ap.lookups > 4 * (n as u64 + 1).pow(2),
                "{method:?}: {} against {}",
                r.evaluations,
                ap.lookups
            );
        }
    }

    /// Out of time, the NN start is the patched tour (no NN paths), even a poor one; with
    /// time, the NN paths replace a poor one (here: patching's tour replaced by the identity
    /// order of a random matrix).
    #[test]
    fn late_starts_take_the_patched_tour() {
        use crate::matrix::MatrixMeta;
        let n = 40;
        let data = int_matrix(n, 50, &mut rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5));
        let m = CostMatrix::from_vec(n, data, MatrixMeta::external("t")).unwrap();
        let (mut ap, _) = Ap::solve(&m, Objective::Path, &Stop::new(), &WithDummy { c: m.data(), n }, 8, None).unwrap();
        ap.patched = (0..n as u32).collect();
        let cost = |p: &[u32]| path::cost(&m, Objective::Path, p);
        let w = WithDummy { c: m.data(), n };
        let (timely, reads) = starts(&m, &w, Objective::Path, &Start::Nn, &Options::default(), 2, Some(&ap)).unwrap();
        assert!(cost(&timely[0]) < cost(&ap.patched));
        // 16 NN paths, half the matrix each.
        assert_eq!(reads, 16 * 40 * 40 / 2);
        let late = Stop::new();
        late.interrupt();
        let got = starts(&m, &w, Objective::Path, &Start::Nn, &Options { stop: late, ..Options::default() }, 3, Some(&ap)).unwrap();
        assert_eq!(got, (vec![ap.patched.clone(); 3], 0));
    }

    /// The improvement threshold is 1e-9 of the largest magnitude, negative entries too.
    #[test]
    fn threshold_follows_the_largest_magnitude() {
        use crate::matrix::MatrixMeta;
        let data = vec![0.0, 3.0, -7.5, 0.0];
        let m = CostMatrix::from_vec(2, data, MatrixMeta::external("t")).unwrap();
        assert_eq!(eps_for(&m), 1e-9 * 7.5);
    }
}
