//! The costs of a multi-run search's runs, in run order, with their statistics. Under a
//! deadline a search on a small instance makes runs without end (nearest neighbour on 4
//! points: 550,000 a second), so only the first [`KEPT_RUNS`] costs are kept; past them the
//! statistics go on streaming (Welford), and memory stays bounded however long the run.
//!
//! ```
//! use phasetsp::search::run_log::RunLog;
//! let mut log = RunLog::with_cap(2);
//! for c in [3.0, 1.0, 2.0] {
//!     log.push(c);
//! }
//! assert_eq!(log.kept(), &[3.0, 1.0]);
//! let s = log.stats();
//! assert_eq!((s.count, s.mean, s.min, s.max), (3, 2.0, 1.0, 3.0));
//! ```

use super::RunStats;

/// Costs kept per search (32 MB): far more than a histogram or a comparison needs, and an
/// unbiased sample of the rest, since the runs are independent draws.
pub const KEPT_RUNS: usize = 1 << 22;

/// Run costs and their streaming statistics.
#[derive(Clone, Debug)]
pub struct RunLog {
    cap: usize,
    kept: Vec<f64>,
    count: u64,
    mean: f64,
    /// Sum of squared deviations from the running mean.
    m2: f64,
    min: f64,
    max: f64,
}

impl Default for RunLog {
    fn default() -> Self {
        Self::with_cap(KEPT_RUNS)
    }
}

impl RunLog {
    /// A log keeping at most `cap` costs.
    pub fn with_cap(cap: usize) -> RunLog {
        RunLog { cap, kept: Vec::new(), count: 0, mean: 0.0, m2: 0.0, min: f64::INFINITY, max: f64::NEG_INFINITY }
    }

    /// A log of `costs` (the usual cap).
    pub fn of(costs: &[f64]) -> RunLog {
        let mut log = RunLog::default();
        costs.iter().for_each(|&c| log.push(c));
        log
    }

    /// Adds the next run's cost.
    pub fn push(&mut self, c: f64) {
        if self.kept.len() < self.cap {
            self.kept.push(c);
        }
        self.count += 1;
        let d = c - self.mean;
        self.mean += d / self.count as f64;
        self.m2 += d * (c - self.mean);
        self.min = self.min.min(c);
        self.max = self.max.max(c);
    }

    /// Runs logged.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The first costs, up to the cap, in run order.
    pub fn kept(&self) -> &[f64] {
        &self.kept
    }

    /// The kept costs, taken.
    pub fn into_kept(self) -> Vec<f64> {
        self.kept
    }

    /// Statistics over every run: computed from the costs where all are kept (the same values
    /// as [`RunStats::of`]), streamed past the cap.
    pub fn stats(&self) -> RunStats {
        if self.kept.len() as u64 == self.count {
            return RunStats::of(&self.kept);
        }
        let sd = if self.count > 1 { (self.m2 / (self.count - 1) as f64).sqrt() } else { 0.0 };
        RunStats { count: self.count, mean: self.mean, sd, min: self.min, max: self.max }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Past the cap the streamed statistics agree with those of every cost, and the kept
    /// costs are the first ones; below it they are exactly `RunStats::of`.
    #[test]
    fn streamed_statistics_match_the_full_list() {
        let mut x = 0.37f64;
        let costs: Vec<f64> = (0..10_000)
            .map(|_| {
                x = (x * 997.0 + 0.123).fract();
                700.0 + 30.0 * x
            })
            .collect();
        let mut log = RunLog::with_cap(1000);
        costs.iter().for_each(|&c| log.push(c));
        let (got, want) = (log.stats(), RunStats::of(&costs));
        assert_eq!((got.count, got.min, got.max), (want.count, want.min, want.max));
        assert!((got.mean - want.mean).abs() < 1e-9 && (got.sd - want.sd).abs() < 1e-9, "{got:?} against {want:?}");
        assert_eq!(log.kept(), &costs[..1000]);
        let whole = RunLog::of(&costs[..500]);
        assert_eq!(whole.stats(), RunStats::of(&costs[..500]));
        assert_eq!(RunLog::default().stats().count, 0);
    }

    /// A million equal costs: their mean is their value and their sd 0, from the list and
    /// streamed (a plain sum put the mean below the minimum).
    #[test]
    fn equal_costs_have_no_spread() {
        let v = 3.3722813232690143;
        let costs = vec![v; 1_000_000];
        let mut streamed = RunLog::with_cap(10);
        costs.iter().for_each(|&c| streamed.push(c));
        for s in [RunStats::of(&costs), streamed.stats()] {
            assert_eq!((s.mean, s.sd, s.min, s.max), (v, 0.0, v, v), "{s:?}");
        }
    }
}
