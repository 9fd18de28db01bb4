//! Search methods, one per file, all over a [`CostMatrix`] and an [`Objective`].
//!
//! * exact: [`brute`] (every path, with the full cost distribution), [`held_karp`] (dynamic
//!   programming), [`branch_bound`] (assignment-bound branch and bound);
//! * heuristics: [`nearest`] (multi-start nearest neighbour with tie sets), [`sample`] (random
//!   permutations), [`two_opt`], [`or_opt`], [`ils`] (iterated local search);
//! * the further moves of the local search: [`segment_exchange`], [`point_exchange`],
//!   [`three_blocks`] (the three-block reversal);
//! * what the improvement methods share: [`tour`] (the search state), [`neighbours`]
//!   (candidate lists), [`local`] (the move set and the descent), [`improve`] (their driver:
//!   starts, lists and parallel runs); and [`dive`], [`patching`] (starts), [`stop`],
//!   [`run_log`] (the runs' costs and statistics).
//!
//! [`run`] dispatches on [`Method`] and returns a [`SearchResult`] whose JSON form is what the
//! CLI prints. Every parallel task derives its RNG from `(seed, task index)`, so the same seed
//! gives the same result whatever the number of threads (time-limited runs excepted: they stop
//! on the clock).

pub mod branch_bound;
pub mod brute;
pub mod dive;
pub mod held_karp;
pub mod ils;
pub mod improve;
pub mod local;
pub mod nearest;
pub mod neighbours;
pub mod or_opt;
pub mod patching;
pub mod point_exchange;
pub mod run_log;
pub mod sample;
pub mod segment_exchange;
pub mod stop;
pub mod three_blocks;
pub mod tour;
pub mod two_opt;

#[cfg(test)]
mod testing;

use crate::error::{Error, Result};
use crate::matrix::CostMatrix;
use crate::path::Objective;
use crate::stats::Summary;
pub use stop::Stop;

/// The search methods (CLI spelling in brackets).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
pub enum Method {
    /// Every path (`brute`).
    Brute,
    /// Held-Karp dynamic programming (`dp`).
    Dp,
    /// Branch and bound on the assignment bound (`bnb`).
    Bnb,
    /// brute, dp or bnb by size (`exact`).
    Exact,
    /// Multi-start nearest neighbour with 2% tie sets (`nn`).
    Nn,
    /// Uniform random paths (`sample`).
    Sample,
    /// 2-opt local search (`2opt`).
    #[value(name = "2opt")]
    #[serde(rename = "2opt")]
    TwoOpt,
    /// Or-opt local search (`oropt`).
    #[value(name = "oropt")]
    #[serde(rename = "oropt")]
    OrOpt,
    /// Iterated local search (`ils`).
    Ils,
}

impl Method {
    /// The CLI spelling.
    pub fn name(self) -> &'static str {
        match self {
            Method::Brute => "brute",
            Method::Dp => "dp",
            Method::Bnb => "bnb",
            Method::Exact => "exact",
            Method::Nn => "nn",
            Method::Sample => "sample",
            Method::TwoOpt => "2opt",
            Method::OrOpt => "oropt",
            Method::Ils => "ils",
        }
    }
}

/// Where improvement methods start.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    /// For `ils`, by what the assignment bound says: where it is tight (patched tour within
    /// 1% of it) the best of randomised branch-and-bound dives (up to 2,000 points, else
    /// `Nn`); where it is loose `Mixed`, the even runs probing their start and restarting at
    /// random if ILS cannot improve it, and at every second stall; `Random` where it is loose
    /// and the costs take at most 32 distinct values (up to 2,000 points: plateau instances
    /// such as 6D time grids, where the NN start leads ILS into a trap). `Nn` for the other methods.
    /// The default.
    Auto,
    /// The better of the best nearest-neighbour path and assignment patching.
    Nn,
    /// Even runs from `Nn`, odd runs from random orders: one basin deepened, others explored
    /// (on 6D time costs, whose 12 distinct arc values make huge plateaus, the NN/patching start
    /// leads ILS into a deep trap that random starts avoid; on energy costs it is nearly optimal).
    Mixed,
    /// A uniformly random permutation per run.
    Random,
    /// A given order.
    Given(Vec<u32>),
}

/// How nearest-neighbour runs pick their start points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum NnStarts {
    /// The published rule: more than 2n runs spread evenly over all starts, else random starts.
    Paper,
    /// Every point once (runs = n).
    All,
    /// Uniform random starts with replacement.
    Random,
}

/// What bounds branch and bound's nodes (`bnb`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum NodeBound {
    /// The assignment problem alone, re-solved after each forbidden arc.
    Assignment,
    /// The assignment problem, then (where it does not prune) a few steps of the Lagrangian
    /// 1-arborescence ascent from the parent's multipliers.
    Both,
}

/// Search options; every field has a documented default.
#[derive(Clone, Debug)]
pub struct Options {
    /// Wall-clock limit in seconds (default none; improvement methods default to 1 s).
    pub time_limit: Option<f64>,
    /// Seed of every random choice (default 1).
    pub seed: u64,
    /// Independent runs (nn: searches, default 10; local search: restarts, default 1 per thread).
    pub runs: Option<usize>,
    /// Random paths for `sample` (default 100,000).
    pub samples: u64,
    /// Start of improvement methods (default nearest neighbour).
    pub start: Start,
    /// Start rule of nearest neighbour (default the published one).
    pub nn_starts: NnStarts,
    /// Relative tie tolerance of nearest neighbour (default 0.02).
    pub tie_tol: f64,
    /// Histogram bins (default 50).
    pub bins: usize,
    /// Memory cap in bytes (default: what the system reports available): dp's table and bnb's
    /// matrices are refused above it; ILS and sample leave their optional copies out.
    pub max_memory: Option<u128>,
    /// Let brute run above its safe size.
    pub force: bool,
    /// Kicks per ILS run (0: the local search from the start alone); with neither it nor a
    /// time limit a run kicks for [`ils::DEFAULT_SECONDS`].
    pub iterations: Option<u64>,
    /// An effort budget in arc lookups (default none; `compare --evaluations`). The set-up's
    /// reads (assignment problem, patching, candidate lists, NN starts) come out of it first;
    /// then 2opt and oropt without `runs` start runs, in batches of a fixed size, until they
    /// have spent it, and ILS's runs split the rest, each run's dives and kicks stopping at its
    /// share.
    pub evaluations: Option<u64>,
    /// ILS: every run stops once one has a path at or below this cost (default none).
    pub target: Option<f64>,
    /// Keep this many sampled costs for Q-Q plots (default 0).
    pub keep_samples: usize,
    /// Show progress bars (set by the CLI on a terminal without --json).
    pub progress: bool,
    /// What bounds bnb's nodes (default both).
    pub node_bound: NodeBound,
    /// Interruption and deadline.
    pub stop: Stop,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            time_limit: None,
            seed: 1,
            runs: None,
            samples: 100_000,
            start: Start::Auto,
            nn_starts: NnStarts::Paper,
            tie_tol: 0.02,
            bins: 50,
            max_memory: None,
            force: false,
            iterations: None,
            target: None,
            evaluations: None,
            keep_samples: 0,
            progress: false,
            node_bound: NodeBound::Both,
            stop: Stop::default(),
        }
    }
}

/// Statistics over independent runs (JSON key `runs`).
#[derive(Clone, Debug, serde::Serialize, PartialEq)]
pub struct RunStats {
    /// Number of runs.
    pub count: u64,
    /// Mean cost.
    pub mean: f64,
    /// Sample standard deviation.
    pub sd: f64,
    /// Best cost.
    pub min: f64,
    /// Worst cost.
    pub max: f64,
}

impl RunStats {
    /// From a list of costs. The mean is a compensated (Neumaier) sum: a plain one over
    /// 650,000 equal costs came out below their minimum, with a standard deviation of 4e-11.
    pub fn of(costs: &[f64]) -> RunStats {
        let n = costs.len() as f64;
        let (mut sum, mut lost) = (0.0f64, 0.0f64);
        for &c in costs {
            let t = sum + c;
            lost += if sum.abs() >= c.abs() { (sum - t) + c } else { (c - t) + sum };
            sum = t;
        }
        let mean = (sum + lost) / n.max(1.0);
        let var = if costs.len() > 1 { costs.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
        RunStats {
            count: costs.len() as u64,
            mean,
            sd: var.sqrt(),
            min: costs.iter().copied().fold(f64::INFINITY, f64::min),
            max: costs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
    /// From a distribution summary.
    pub fn from_summary(s: &Summary) -> RunStats {
        RunStats { count: s.count, mean: s.mean, sd: s.sd, min: s.min, max: s.max }
    }
}

/// Tie statistics of nearest neighbour (JSON key `ties`).
#[derive(Clone, Debug, serde::Serialize, PartialEq)]
pub struct TieStats {
    /// Largest tie set met.
    pub max: u32,
    /// `histogram[s]` = number of steps whose tie set had `s` members (index 0 unused).
    pub histogram: Vec<u64>,
    /// Steps with more than one candidate.
    pub tied_steps: u64,
    /// All steps.
    pub steps: u64,
}

/// What a search returns; the CLI prints it as JSON.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SearchResult {
    /// Method that ran (for `exact`, the one it chose).
    pub method: String,
    /// Nodes.
    pub n: usize,
    /// `path` or `tour`.
    pub objective: Objective,
    /// Best cost found.
    pub cost: f64,
    /// Best order, 0-based indices in the instance's point order.
    pub path: Vec<u32>,
    /// True only when the cost is proven optimal.
    pub optimal: bool,
    /// Proven lower bound, when the method has one.
    pub lower_bound: Option<f64>,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Statistics over runs (heuristics).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub runs: Option<RunStats>,
    /// Full cost distribution (brute, sample).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distribution: Option<Summary>,
    /// Tie statistics (nn).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ties: Option<TieStats>,
    /// Number of optimal orders (brute).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimal_count: Option<u64>,
    /// The first few optimal orders (brute).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimal_paths: Option<Vec<Vec<u32>>>,
    /// Costs of every run (heuristics), in run order.
    #[serde(skip)]
    pub run_costs: Vec<f64>,
    /// Kept sampled costs (sample with `keep_samples`).
    #[serde(skip)]
    pub samples: Vec<f64>,
    /// Q-Q points `(normal quantile, standardised cost)` of the kept samples (sample).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub qq: Option<Vec<(f64, f64)>>,
    /// Arc-cost lookups spent (approximate), for equal-effort comparisons; the improvement
    /// methods' include their set-up (assignment problem, patching, candidate lists, starts).
    pub evaluations: u64,
    /// Set when the search stopped early (time limit or interrupt).
    pub interrupted: bool,
    /// Whether the best cost is at or below `Options::target` (ILS with a target).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_reached: Option<bool>,
    /// Nodes of the search tree explored (bnb; 0 when the root's bound proves the tour).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nodes: Option<u64>,
}

impl SearchResult {
    /// A result with only the essentials set.
    pub fn basic(method: &str, m: &CostMatrix, obj: Objective, cost: f64, path: Vec<u32>, seconds: f64) -> Self {
        SearchResult {
            method: method.to_string(),
            n: m.n(),
            objective: obj,
            cost,
            path,
            optimal: false,
            lower_bound: None,
            seconds,
            runs: None,
            distribution: None,
            ties: None,
            optimal_count: None,
            optimal_paths: None,
            run_costs: Vec::new(),
            samples: Vec::new(),
            qq: None,
            evaluations: 0,
            interrupted: false,
            target_reached: None,
            nodes: None,
        }
    }
}

/// The RNG of parallel task `task` under `seed`: independent streams, fixed per task, so
/// results do not depend on how tasks are spread over threads.
pub fn task_rng(seed: u64, task: u64) -> rand_xoshiro::Xoshiro256PlusPlus {
    use rand::SeedableRng;
    // SplitMix-style mixing of (seed, task) into one 64-bit seed; seed_from_u64 expands it.
    let mut z = seed ^ task.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(z ^ (z >> 31))
}

/// Size up to which `exact` enumerates.
pub const EXACT_BRUTE_MAX: usize = 9;
/// Free nodes up to which `exact` uses dynamic programming.
pub const EXACT_DP_MAX: usize = 20;

/// Runs `method` on `m`.
pub fn run(m: &CostMatrix, obj: Objective, method: Method, opt: &Options) -> Result<SearchResult> {
    if m.n() == 0 {
        return Err(Error::invalid("instance", "no points"));
    }
    let mut opt = opt.clone();
    if opt.stop.deadline().is_none() {
        if let Some(t) = opt.time_limit {
            if !(t.is_finite() && t > 0.0) {
                return Err(Error::invalid("time-limit", format!("{t}: must be > 0 seconds")));
            }
            opt.stop = opt.stop.with_deadline(t);
        }
    }
    if let Some(t) = opt.target {
        if !t.is_finite() {
            return Err(Error::invalid("target", format!("{t}: must be a finite cost")));
        }
        if method != Method::Ils {
            return Err(Error::invalid("target", format!("applies to ils only, not {}", method.name())));
        }
    }
    if opt.node_bound != NodeBound::Both && !matches!(method, Method::Bnb | Method::Exact) {
        return Err(Error::invalid("node-bound", format!("applies to bnb and exact only, not {}", method.name())));
    }
    if !(opt.tie_tol >= 0.0 && opt.tie_tol.is_finite()) {
        return Err(Error::invalid("tie-tol", "must be finite and >= 0"));
    }
    if opt.runs == Some(0) {
        return Err(Error::invalid("runs", "must be >= 1"));
    }
    if opt.bins == 0 {
        return Err(Error::invalid("bins", "must be >= 1"));
    }
    // Under a deadline the clock is the progress to show: one spinner for the whole run, and
    // none of the method's own bars (over runs or chunks) beside it.
    let spinner = match opt.stop.deadline() {
        Some(d) if opt.progress => {
            opt.progress = false;
            stop::progress_until(true, d.saturating_duration_since(std::time::Instant::now()).as_secs_f64(), method.name())
        }
        _ => indicatif::ProgressBar::hidden(),
    };
    let opt = &opt;
    let result = dispatch(m, obj, method, opt);
    spinner.finish_and_clear();
    result
}

/// The method's own solver, on validated options.
fn dispatch(m: &CostMatrix, obj: Objective, method: Method, opt: &Options) -> Result<SearchResult> {
    match method {
        Method::Brute => brute::solve(m, obj, opt),
        Method::Dp => held_karp::solve(m, obj, opt),
        Method::Bnb => branch_bound::solve(m, obj, opt),
        Method::Exact => {
            // Held-Karp's table grows with the free nodes: all of them for a path, n - 1 for a tour.
            let free = if obj == Objective::Path { m.n() } else { m.n() - 1 };
            if m.n() <= EXACT_BRUTE_MAX {
                brute::solve(m, obj, opt)
            } else if free <= EXACT_DP_MAX {
                held_karp::solve(m, obj, opt)
            } else {
                branch_bound::solve(m, obj, opt)
            }
        }
        Method::Nn => nearest::solve(m, obj, opt),
        Method::Sample => sample::solve(m, obj, opt),
        Method::TwoOpt | Method::OrOpt | Method::Ils => improve::solve(m, obj, method, opt),
    }
}
