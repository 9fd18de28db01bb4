//! Fair comparison of methods: each gets the same wall-clock budget (or the same number of
//! arc-cost lookups) on the same instance and seed, and is scored against random sampling with
//! the paper's statistics.
//!
//! With `mu_s`, `sd_s`, `min_s` from sampling: `Z = (mean_m - mu_s) / sd_s`,
//! `Z' = (min_m - min_s) / sd_s`, `Z'' = (max_m - min_s) / sd_s`. `P_c = CDF(Z)` is the chance
//! that one random path is cheaper than the method's mean (the paper prints `1 - CDF(Z)`, which
//! is the complement; its numbers use the lower tail), and `P_ln = 1 - (1 - P_c)^n` the chance
//! that the `n` samples drawn contain one.

use crate::error::{Error, Result};
use crate::matrix::CostMatrix;
use crate::path::Objective;
use crate::search::{self, Method, Options, RunStats};
use crate::stats::normal;

/// ILS runs under an evaluation budget, whatever the thread count (2-opt and Or-opt run
/// batches until the budget is spent).
pub const EVALUATION_RUNS: usize = 2;

/// How effort is equalised. In JSON `{"seconds": x}` or `{"evaluations": k}`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Budget {
    /// Seconds of wall-clock time per method.
    Seconds(f64),
    /// Arc-cost lookups per method (machine-independent).
    Evaluations(u64),
}

/// One method's row.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    /// Method.
    pub method: String,
    /// Runs, samples or restarts counted.
    pub count: u64,
    /// Mean cost.
    pub mean: f64,
    /// Best cost.
    pub min: f64,
    /// Worst cost.
    pub max: f64,
    /// Standard deviation.
    pub sd: f64,
    /// Z against sampling (mean).
    pub z: Option<f64>,
    /// Z' (min vs sampling min).
    pub z_min: Option<f64>,
    /// Z'' (max vs sampling min).
    pub z_max: Option<f64>,
    /// CDF(Z): chance that one random path beats the method's mean.
    pub p_c: Option<f64>,
    /// Chance that the sampled paths contain one cheaper than the method's mean.
    pub p_ln: Option<f64>,
    /// Wall-clock seconds used.
    pub seconds: f64,
    /// Arc-cost lookups (approximate for local search).
    pub evaluations: u64,
    /// Best order.
    #[serde(skip)]
    pub path: Vec<u32>,
}

impl Row {
    /// The unscored row of a search result (Z statistics filled by [`score`]).
    pub fn of(method: &str, r: &search::SearchResult) -> Row {
        let stats = r
            .runs
            .clone()
            .unwrap_or_else(|| RunStats::of(if r.run_costs.is_empty() { std::slice::from_ref(&r.cost) } else { &r.run_costs }));
        Row {
            method: method.to_string(),
            count: stats.count,
            mean: stats.mean,
            min: stats.min.min(r.cost),
            max: stats.max,
            sd: stats.sd,
            z: None,
            z_min: None,
            z_max: None,
            p_c: None,
            p_ln: None,
            seconds: r.seconds,
            evaluations: r.evaluations,
            path: r.path.clone(),
        }
    }
}

/// The comparison table.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Comparison {
    /// The effort each method got.
    pub budget: Budget,
    /// Seed.
    pub seed: u64,
    /// Rows in the order asked.
    pub rows: Vec<Row>,
    /// Stopped by Ctrl-C: the last row's method was cut short and the methods after it
    /// were not run.
    pub interrupted: bool,
}

/// Runs every method with the same budget; `sample` is added if missing (it is the reference).
pub fn compare(m: &CostMatrix, obj: Objective, methods: &[Method], budget: Budget, base: &Options) -> Result<Comparison> {
    if methods.is_empty() {
        return Err(Error::invalid("methods", "name at least one method"));
    }
    match budget {
        Budget::Seconds(s) if !(s.is_finite() && s > 0.0) => {
            return Err(Error::invalid("budget", format!("{s} (must be a positive number of seconds)")));
        }
        Budget::Evaluations(0) => return Err(Error::invalid("evaluations", "0 (must be at least 1)")),
        _ => {}
    }
    let n = m.n() as u64;
    let mut list: Vec<Method> = methods.to_vec();
    if !list.contains(&Method::Sample) {
        list.insert(0, Method::Sample);
    }
    let mut rows = Vec::new();
    // One bar over the methods (each method's own progress off), the current one named.
    let pb = crate::search::stop::progress(base.progress, list.len() as u64, "compare");
    if base.progress {
        pb.enable_steady_tick(std::time::Duration::from_millis(200));
    }
    for &method in &list {
        pb.set_message(format!("compare: {}", method.name()));
        let mut opt = base.clone();
        opt.progress = false;
        opt.stop = base.stop.fresh();
        match budget {
            Budget::Seconds(s) => {
                opt.time_limit = Some(s);
                opt.runs = None;
                opt.samples = u64::MAX / 4;
                opt.iterations = None;
            }
            Budget::Evaluations(e) => {
                opt.time_limit = None;
                opt.samples = (e / n.max(1)).max(1);
                opt.runs = Some(((e / (n * n / 2).max(1)).max(1)) as usize);
                if matches!(method, Method::TwoOpt | Method::OrOpt) {
                    // Multi-start runs in fixed batches until the budget: the same table on any
                    // machine.
                    opt.runs = None;
                    opt.evaluations = Some(e);
                } else if method == Method::Ils {
                    // A fixed number of runs (not one per thread): the same table on any machine.
                    // They split the budget; each run's dives and kicks stop at its share.
                    opt.runs = Some(EVALUATION_RUNS);
                    opt.evaluations = Some(e);
                }
            }
        }
        let r = search::run(m, obj, method, &opt)?;
        rows.push(Row::of(method.name(), &r));
        pb.inc(1);
        if base.stop.interrupted() {
            break;
        }
    }
    pb.finish_and_clear();
    let interrupted = base.stop.interrupted();
    let s = rows.iter().find(|r| r.method == "sample").cloned().expect("sample row");
    for r in rows.iter_mut().filter(|r| r.method != "sample") {
        score(r, &s);
    }
    Ok(Comparison { budget, seed: base.seed, rows, interrupted })
}

/// Fills the Z statistics of `r` against the sampling row `s`.
pub fn score(r: &mut Row, s: &Row) {
    if s.sd > 0.0 {
        let z = (r.mean - s.mean) / s.sd;
        r.z = Some(z);
        r.z_min = Some((r.min - s.min) / s.sd);
        r.z_max = Some((r.max - s.min) / s.sd);
        r.p_c = Some(normal::p_lower(z));
        r.p_ln = Some(normal::p_ln(z, s.count));
    }
}

fn f(v: Option<f64>, d: usize) -> String {
    v.map_or("".into(), |x| format!("{x:.d$}"))
}

/// Markdown table.
pub fn markdown(c: &Comparison) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "Budget: {} per method, seed {}.\n\n",
        match c.budget {
            Budget::Seconds(x) => format!("{x} s wall clock"),
            Budget::Evaluations(e) => format!("{e} arc-cost lookups"),
        },
        c.seed
    ));
    if c.interrupted {
        s.push_str("Interrupted: the last method was cut short, and the methods after it were not run.\n\n");
    }
    s.push_str("| method | count | mean | min | max | sd | Z | Z' | Z'' | P_c | P_ln | seconds |\n");
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for r in &c.rows {
        s.push_str(&format!(
            "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} | {} | {} | {} | {:.2} |\n",
            r.method,
            r.count,
            r.mean,
            r.min,
            r.max,
            r.sd,
            f(r.z, 1),
            f(r.z_min, 1),
            f(r.z_max, 1),
            r.p_c.map_or("".into(), |x| format!("{x:.2e}")),
            r.p_ln.map_or("".into(), |x| format!("{x:.2e}")),
            r.seconds
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matrix::MatrixMeta;

    /// Interrupted (Ctrl-C) before it starts, a comparison runs sampling's first batch, then
    /// stops: the table holds that row alone, says it was interrupted, and the methods after
    /// it are not run. Without the interrupt every method gets its row.
    #[test]
    fn an_interrupt_ends_the_comparison_after_the_method_it_cut() {
        let n = 12;
        let data = (0..n * n).map(|k| if k / n == k % n { 0.0 } else { ((k * 7919) % 97) as f64 + 1.0 }).collect();
        let m = CostMatrix::from_vec(n, data, MatrixMeta::external("t")).unwrap();
        let methods = [Method::Nn, Method::Ils];
        let base = Options::default();
        let whole = compare(&m, Objective::Path, &methods, Budget::Evaluations(200_000), &base).unwrap();
        assert!(!whole.interrupted);
        assert_eq!(whole.rows.iter().map(|r| r.method.as_str()).collect::<Vec<_>>(), ["sample", "nn", "ils"]);
        base.stop.interrupt();
        let cut = compare(&m, Objective::Path, &methods, Budget::Evaluations(200_000), &base).unwrap();
        assert!(cut.interrupted);
        assert_eq!(cut.rows.len(), 1);
        assert!(cut.rows[0].method == "sample" && cut.rows[0].count > 0 && cut.rows[0].min.is_finite());
        assert!(markdown(&cut).contains("Interrupted"));
        assert!(!markdown(&whole).contains("Interrupted"));
    }
}
