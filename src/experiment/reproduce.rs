//! `phasetsp reproduce`: the paper's experiments, tables and figures in one folder, beside the
//! exact model and better methods.
//!
//! Four spaces (2D rectangular, 2D random, 6D rectangular, 6D random; random grids seeded,
//! ids printed). For each: nearest-neighbour searches against random sampling (the paper's
//! counts, or a tenth with `quick`), cost distributions with fitted normals, Q-Q plots, tie
//! statistics, paths in phase space with the proven optimum where one can be had, and Table 1
//! with the Z statistics: the `paper` model beside the published values, then the `exact`
//! model, then ILS and the lower bounds.

use super::compare::{score, Row};
use crate::bound;
use crate::cost::{CostKind, CostSpec, Model};
use crate::error::Result;
use crate::matrix::{build::build, CostMatrix};
use crate::path::Objective;
use crate::report::plot::{self, Figure, Format};
use crate::search::{self, Method, NnStarts, Options, SearchResult};
use crate::space::{GridKind, Points};
use crate::stats::{distribution::summarize, normal};
use std::path::PathBuf;
use std::time::Instant;

/// What to run.
#[derive(Clone, Debug)]
pub struct Config {
    /// Output folder.
    pub out: PathBuf,
    /// About a tenth of the published sample sizes.
    pub quick: bool,
    /// Seed of grids and searches.
    pub seed: u64,
    /// Progress bars.
    pub progress: bool,
    /// Figure files: SVG, PNG or both.
    pub format: Format,
}

/// One experiment's record.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Experiment {
    /// Name.
    pub name: String,
    /// Equivalent command line.
    pub command: String,
    /// Seconds taken.
    pub seconds: f64,
    /// Numbers (method -> statistics).
    pub results: serde_json::Value,
}

/// A Table 1 row.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TableRow {
    /// Space, e.g. `6D N=3 rect`.
    pub space: String,
    /// Instance id.
    pub instance_id: String,
    /// `paper` or `exact`.
    pub model: String,
    /// `time` or `energy`.
    pub cost: String,
    /// The measured row.
    pub row: Row,
    /// Published (mean, min, sd, Z, Z') where the paper has this row.
    pub published: Option<[f64; 5]>,
}

/// Everything `report.json` holds.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    /// The git commit the binary was built from ("unknown" outside a checkout).
    pub commit: String,
    /// Machine description.
    pub machine: String,
    /// Seed.
    pub seed: u64,
    /// Quick mode.
    pub quick: bool,
    /// Threads used.
    pub threads: usize,
    /// Instance ids by space.
    pub spaces: Vec<(String, String)>,
    /// Experiments in order.
    pub experiments: Vec<Experiment>,
    /// Table 1.
    pub table1: Vec<TableRow>,
    /// Figure file names.
    pub figures: Vec<String>,
    /// Total seconds.
    pub seconds: f64,
}

struct Space {
    name: String,
    slug: String,
    points: Points,
}

impl Space {
    fn new(dim: usize, n: usize, kind: GridKind, seed: u64) -> Result<Space> {
        let k = match kind {
            GridKind::Rect => "rect",
            GridKind::Random => "random",
        };
        Ok(Space { name: format!("{dim}D N={n} {k}"), slug: format!("{dim}d_n{n}_{k}"), points: Points::grid(dim, n, kind, seed, None)? })
    }
    fn matrix(&self, model: Model, cost: CostKind) -> Result<CostMatrix> {
        build(&self.points, &CostSpec::new(model, cost, 2.0)?, None)
    }
    fn cli(&self) -> String {
        let d = self.points.dim();
        let n = (self.points.len() as f64).powf(1.0 / d as f64).round() as usize;
        let g = if self.slug.ends_with("random") { " --grid random" } else { "" };
        format!("--dim {d} --n {n}{g}")
    }
}

fn cost_name(c: CostKind) -> &'static str {
    match c {
        CostKind::Time => "time",
        CostKind::Energy => "energy",
    }
}

fn model_name(m: Model) -> &'static str {
    match m {
        Model::Exact => "exact",
        Model::Paper => "paper",
    }
}

struct Ctx<'a> {
    cfg: &'a Config,
    figures: Vec<String>,
    experiments: Vec<Experiment>,
}

impl Ctx<'_> {
    /// The figure `stem` (no extension), its files listed in the report.
    fn fig(&mut self, stem: &str) -> Figure {
        let fig = Figure::new(self.cfg.out.join(stem), self.cfg.format);
        self.figures.extend(fig.files().iter().filter_map(|f| f.file_name()).map(|f| f.to_string_lossy().into_owned()));
        fig
    }
    fn opts(&self) -> Options {
        Options { seed: self.cfg.seed, progress: self.cfg.progress, bins: 80, ..Options::default() }
    }
    fn scale(&self, full: u64) -> u64 {
        if self.cfg.quick {
            (full / 10).max(10)
        } else {
            full
        }
    }
}

fn nn_runs(m: &CostMatrix, opt: &Options, runs: u64) -> Result<SearchResult> {
    let o = Options { runs: Some(runs as usize), nn_starts: NnStarts::Paper, ..opt.clone() };
    search::run(m, Objective::Path, Method::Nn, &o)
}

fn samples(m: &CostMatrix, opt: &Options, count: u64, keep: usize) -> Result<SearchResult> {
    let o = Options { samples: count, keep_samples: keep, ..opt.clone() };
    search::run(m, Objective::Path, Method::Sample, &o)
}

/// Runs everything and writes `report.md`, `report.json` and the figures into `cfg.out`.
pub fn reproduce(cfg: &Config) -> Result<Report> {
    let t0 = Instant::now();
    std::fs::create_dir_all(&cfg.out).map_err(|e| crate::Error::io(&cfg.out, e))?;
    let mut cx = Ctx { cfg, figures: Vec::new(), experiments: Vec::new() };
    let s = cfg.seed;
    let spaces = [
        Space::new(2, 3, GridKind::Rect, s)?,
        Space::new(2, 4, GridKind::Rect, s)?,
        Space::new(2, 4, GridKind::Random, s)?,
        Space::new(6, 3, GridKind::Rect, s)?,
        Space::new(6, 3, GridKind::Random, s)?,
    ];
    let ids: Vec<(String, String)> = spaces.iter().map(|sp| (sp.name.clone(), sp.points.id())).collect();
    two_d_small(&mut cx, &spaces[0])?;
    for sp in &spaces[1..3] {
        two_d_sixteen(&mut cx, sp)?;
    }
    let mut table = Vec::new();
    for sp in &spaces[3..5] {
        table.extend(six_d(&mut cx, sp)?);
    }
    let report = Report {
        commit: env!("PHASETSP_COMMIT").into(),
        machine: machine(),
        seed: cfg.seed,
        quick: cfg.quick,
        threads: rayon::current_num_threads(),
        spaces: ids,
        experiments: cx.experiments,
        table1: table,
        figures: cx.figures,
        seconds: t0.elapsed().as_secs_f64(),
    };
    let json = serde_json::to_string_pretty(&report).map_err(|e| crate::Error::io(&cfg.out, std::io::Error::other(e)))?;
    crate::error::write_atomic(&cfg.out.join("report.json"), |w| w.write_all(json.as_bytes()))?;
    let md = markdown(&report);
    crate::error::write_atomic(&cfg.out.join("report.md"), |w| w.write_all(md.as_bytes()))?;
    Ok(report)
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string()))
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    format!("{cpu}, {} threads, {}", rayon::current_num_threads(), std::env::consts::OS)
}

fn paths_figures(cx: &mut Ctx<'_>, sp: &Space, model: Model, cost: CostKind, tag: &str, items: &[(&str, &[u32], f64)]) -> Result<()> {
    let spec = CostSpec::new(model, cost, 2.0)?;
    for (what, order, c) in items {
        let f = cx.fig(&format!("{tag}_{}_{}_{}_path_{what}", sp.slug, model_name(model), cost_name(cost)));
        plot::phase_path(
            &f,
            &sp.points,
            order,
            &spec,
            &format!("{} {} {}: {what} path, cost {c:.4} (grid {})", sp.name, model_name(model), cost_name(cost), sp.points.id()),
        )?;
    }
    Ok(())
}

/// 2D N=3: every path, the optimum, 10% NN vs 10% sampling (Figures 1 and 2).
fn two_d_small(cx: &mut Ctx<'_>, sp: &Space) -> Result<()> {
    let t0 = Instant::now();
    let opt = cx.opts();
    let tenth = cx.scale(36_288);
    let mut res = serde_json::Map::new();
    for model in [Model::Paper, Model::Exact] {
        for cost in [CostKind::Time, CostKind::Energy] {
            let m = sp.matrix(model, cost)?;
            let b = search::run(&m, Objective::Path, Method::Brute, &opt)?;
            let nn = nn_runs(&m, &opt, tenth)?;
            let sa = samples(&m, &opt, tenth, 0)?;
            let d = b.distribution.clone().unwrap();
            res.insert(
                format!("{}_{}", model_name(model), cost_name(cost)),
                serde_json::json!({
                    "optimum": b.cost, "optimal_count": b.optimal_count, "optimal_path": b.path,
                    "all_paths": {"count": d.count, "mean": d.mean, "sd": d.sd, "min": d.min, "max": d.max},
                    "nn": nn.runs, "sample": sa.runs,
                }),
            );
            let tag = format!("{} {}", model_name(model), cost_name(cost));
            let f = cx.fig(&format!("fig02_{}_{}_{}_nn_vs_sample", sp.slug, model_name(model), cost_name(cost)));
            plot::histograms(
                &f,
                &[("random paths", sa.distribution.as_ref().unwrap()), ("NN paths", nn.distribution.as_ref().unwrap())],
                &format!("{} {tag}: NN vs random ({} each)", sp.name, tenth),
                cost_name(cost),
            )?;
            let f = cx.fig(&format!("fig02b_{}_{}_{}_all_paths", sp.slug, model_name(model), cost_name(cost)));
            plot::histograms(&f, &[("all 9! paths", &d)], &format!("{} {tag}: all 362,880 paths", sp.name), cost_name(cost))?;
            if model == Model::Exact {
                paths_figures(
                    cx,
                    sp,
                    model,
                    cost,
                    "fig01",
                    &[("nn_best", &nn.path, nn.cost), ("sample_best", &sa.path, sa.cost), ("optimal", &b.path, b.cost)],
                )?;
            }
        }
    }
    cx.experiments.push(Experiment {
        name: format!("{}: exhaustive search, NN vs sampling", sp.name),
        command: format!("phasetsp solve {} --method brute --model paper|exact --cost time|energy; --method nn --runs {tenth}; --method sample --samples {tenth}", sp.cli()),
        seconds: t0.elapsed().as_secs_f64(),
        results: serde_json::Value::Object(res),
    });
    Ok(())
}

/// 2D N=4 (rectangular or random): sampling distributions and normality, NN vs sampling, and
/// the proven optimum by dynamic programming (Figures 5-10).
fn two_d_sixteen(cx: &mut Ctx<'_>, sp: &Space) -> Result<()> {
    let t0 = Instant::now();
    let opt = cx.opts();
    let big = cx.scale(1_000_000);
    let nn_count = if sp.slug.ends_with("random") { cx.scale(50_000) } else { cx.scale(1_000_000) };
    let mut res = serde_json::Map::new();
    for model in [Model::Paper, Model::Exact] {
        for cost in [CostKind::Time, CostKind::Energy] {
            let m = sp.matrix(model, cost)?;
            let sa = samples(&m, &opt, big, 20_000)?;
            let nn = nn_runs(&m, &opt, nn_count)?;
            let dp = search::run(&m, Objective::Path, Method::Dp, &opt)?;
            let d = sa.distribution.clone().unwrap();
            let qq = normal::qq_points(&sa.samples, d.mean, d.sd, 400);
            res.insert(
                format!("{}_{}", model_name(model), cost_name(cost)),
                serde_json::json!({
                    "sample": sa.runs, "sample_best_sigma_below_mean": (d.mean - d.min) / d.sd,
                    "nn": nn.runs, "optimum": dp.cost, "optimal_path": dp.path,
                }),
            );
            if model == Model::Paper {
                let tag = format!("{} {}", model_name(model), cost_name(cost));
                let f = cx.fig(&format!("fig05_{}_{}_{}_samples", sp.slug, model_name(model), cost_name(cost)));
                plot::histograms(&f, &[("random paths", &d)], &format!("{} {tag}: {big} random paths", sp.name), cost_name(cost))?;
                let f = cx.fig(&format!("fig06_{}_{}_{}_qq", sp.slug, model_name(model), cost_name(cost)));
                plot::qq(&f, &[("random paths", &qq)], &format!("{} {tag}: Q-Q against N(0,1)", sp.name))?;
                let f = cx.fig(&format!("fig08_{}_{}_{}_nn_vs_sample", sp.slug, model_name(model), cost_name(cost)));
                plot::histograms(
                    &f,
                    &[("random paths", &d), ("NN paths", nn.distribution.as_ref().unwrap())],
                    &format!("{} {tag}: NN vs random", sp.name),
                    cost_name(cost),
                )?;
            } else {
                paths_figures(
                    cx,
                    sp,
                    model,
                    cost,
                    "fig07",
                    &[("nn_best", &nn.path, nn.cost), ("sample_best", &sa.path, sa.cost), ("optimal", &dp.path, dp.cost)],
                )?;
            }
        }
    }
    cx.experiments.push(Experiment {
        name: format!("{} (grid {}): sampling, NN, proven optimum", sp.name, sp.points.id()),
        command: format!(
            "phasetsp solve {} --seed {} --method sample --samples {big}; --method nn --runs {nn_count}; --method dp",
            sp.cli(),
            cx.cfg.seed
        ),
        seconds: t0.elapsed().as_secs_f64(),
        results: serde_json::Value::Object(res),
    });
    Ok(())
}

/// Published Table 1 values (mean, min, sd, Z, Z') for the 6D rectangular grid.
fn published(space: &str, model: Model, cost: CostKind, method: &str) -> Option<[f64; 5]> {
    if model != Model::Paper || !space.contains("rect") {
        return None;
    }
    match (cost, method) {
        (CostKind::Time, "sample") => Some([2245.0, 2186.0, 16.5, f64::NAN, f64::NAN]),
        (CostKind::Energy, "sample") => Some([9412.0, 8952.0, 123.0, f64::NAN, f64::NAN]),
        (CostKind::Time, "nn") => Some([1019.0, 1013.0, f64::NAN, -74.3, -71.1]),
        (CostKind::Energy, "nn") => Some([3404.0, 3372.0, f64::NAN, -48.8, -45.4]),
        _ => None,
    }
}

/// 6D N=3: Table 1 (10 NN vs 10,000 samples), then ILS and bounds; distributions, Q-Q and
/// ties (Figures 11-15).
fn six_d(cx: &mut Ctx<'_>, sp: &Space) -> Result<Vec<TableRow>> {
    let t0 = Instant::now();
    let opt = cx.opts();
    let tie_runs = cx.scale(10_000);
    let ils_secs = if cx.cfg.quick { 1.0 } else { 10.0 };
    let mut rows = Vec::new();
    let mut res = serde_json::Map::new();
    let mut tie_series: Vec<(String, Vec<u64>)> = Vec::new();
    for model in [Model::Paper, Model::Exact] {
        for cost in [CostKind::Time, CostKind::Energy] {
            let m = sp.matrix(model, cost)?;
            let sa = samples(&m, &opt, 10_000, 10_000)?;
            let nn = nn_runs(&m, &opt, 10)?;
            let mut srow = Row::of("sample", &sa);
            let mut nrow = Row::of("nn", &nn);
            score(&mut nrow, &srow);
            srow.sd = sa.distribution.as_ref().unwrap().sd;
            let mut list = vec![srow.clone(), nrow];
            if model == Model::Exact {
                let iopt = Options { time_limit: Some(ils_secs), ..opt.clone() };
                let ils = search::run(&m, Objective::Path, Method::Ils, &iopt)?;
                let mut irow = Row::of("ils", &ils);
                score(&mut irow, &srow);
                list.push(irow);
                let b = if cx.cfg.quick {
                    let (n, w) = bound::tour_matrix(&m, Objective::Path);
                    let ap = bound::assignment::Assignment::solve(n, &w).map(|a| a.cost(&w)).unwrap_or(f64::NAN);
                    serde_json::json!({ "assignment": ap })
                } else {
                    serde_json::to_value(bound::bounds(&m, Objective::Path)?).unwrap_or_default()
                };
                res.insert(format!("{}_{}_bounds", model_name(model), cost_name(cost)), b);
            }
            for r in list {
                let p = published(&sp.name, model, cost, &r.method);
                rows.push(TableRow {
                    space: sp.name.clone(),
                    instance_id: sp.points.id(),
                    model: model_name(model).into(),
                    cost: cost_name(cost).into(),
                    row: r,
                    published: p,
                });
            }
            let tag = format!("{} {}", model_name(model), cost_name(cost));
            let d = sa.distribution.clone().unwrap();
            let nn_many = nn_runs(&m, &opt, tie_runs)?;
            tie_series.push((tag.clone(), nn_many.ties.as_ref().unwrap().histogram.clone()));
            res.insert(format!("{}_{}_ties", model_name(model), cost_name(cost)), serde_json::to_value(&nn_many.ties).unwrap_or_default());
            if model == Model::Paper {
                let f = cx.fig(&format!("fig11_{}_{}_{}_nn_vs_sample", sp.slug, model_name(model), cost_name(cost)));
                let nd = summarize(&nn_many.run_costs, 40);
                plot::histograms(
                    &f,
                    &[("random paths", &d), (&format!("NN paths ({tie_runs})"), &nd)],
                    &format!("{} {tag}: NN vs random", sp.name),
                    cost_name(cost),
                )?;
                let f = cx.fig(&format!("fig13_{}_{}_{}_qq", sp.slug, model_name(model), cost_name(cost)));
                let qq = normal::qq_points(&sa.samples, d.mean, d.sd, 400);
                plot::qq(&f, &[("random paths", &qq)], &format!("{} {tag}: Q-Q of 10,000 random paths", sp.name))?;
            }
        }
    }
    let f = cx.fig(&format!("fig15_{}_ties", sp.slug));
    let series: Vec<(&str, &[u64])> = tie_series.iter().map(|(n, h)| (n.as_str(), h.as_slice())).collect();
    plot::ties(&f, &series, &format!("{}: tie-set sizes over {tie_runs} NN searches (2%)", sp.name))?;
    cx.experiments.push(Experiment {
        name: format!("{} (grid {}): Table 1, ILS, bounds, ties", sp.name, sp.points.id()),
        command: format!("phasetsp solve {} --seed {} --method sample --samples 10000; --method nn --runs 10; --method ils --time-limit {ils_secs}; phasetsp bound", sp.cli(), cx.cfg.seed),
        seconds: t0.elapsed().as_secs_f64(),
        results: serde_json::Value::Object(res),
    });
    Ok(rows)
}

fn o(v: Option<f64>) -> String {
    v.map_or("".into(), |x| format!("{x:.1}"))
}

/// The markdown report.
pub fn markdown(r: &Report) -> String {
    let mut s = String::new();
    s.push_str("# phasetsp reproduction of the phase-space TSP study\n\n");
    s.push_str(&format!(
        "Commit `{}`, machine: {}, seed {}, {} mode, {:.1} s in all.\n\n",
        r.commit,
        r.machine,
        r.seed,
        if r.quick { "quick (a tenth of the published sample sizes)" } else { "full" },
        r.seconds
    ));
    s.push_str("Grids (content ids):\n\n");
    for (n, id) in &r.spaces {
        s.push_str(&format!("- {n}: `{id}`\n"));
    }
    s.push_str("\n## Table 1: 10 NN searches against 10,000 random paths (6D, N = 3)\n\n");
    s.push_str("Z, Z' and Z'' are in units of the sampling sd (negative: better than sampling). P_c = CDF(Z) is the chance that one random path beats the method's mean; P_ln the chance that the 10,000 samples contain one. The paper prints |Z|. Published values are given where the paper has the row (its random grids cannot be regenerated: its code set no seed).\n\n");
    s.push_str("| space | model | cost | method | count | mean | min | sd | Z | Z' | Z'' | P_ln | published mean / min / sd / Z / Z' | diff (mean) |\n|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|\n");
    for t in &r.table1 {
        let w = &t.row;
        let (pubs, diff) = match t.published {
            Some(p) => (
                p.iter().map(|x| if x.is_nan() { "-".to_string() } else { format!("{x}") }).collect::<Vec<_>>().join(" / "),
                format!("{:+.1}", w.mean - p[0]),
            ),
            None => (String::new(), String::new()),
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {} | {} | {} | {} | {} | {} |\n",
            t.space,
            t.model,
            t.cost,
            w.method,
            w.count,
            w.mean,
            w.min,
            w.sd,
            o(w.z),
            o(w.z_min),
            o(w.z_max),
            w.p_ln.map_or("".into(), |x| format!("{x:.1e}")),
            pubs,
            diff
        ));
    }
    s.push_str("\n### Lower bounds on the 6D grids (exact model) and the gap of the best ILS path\n\n| space | cost | bound | value | best ILS | gap |\n|---|---|---|---:|---:|---:|\n");
    for e in r.experiments.iter().filter(|e| e.name.starts_with("6D")) {
        for cost in ["time", "energy"] {
            let Some(b) = e.results.get(format!("exact_{cost}_bounds")) else { continue };
            let space = e.name.split(" (").next().unwrap_or("");
            let ils = r
                .table1
                .iter()
                .find(|t| t.space == space && t.model == "exact" && t.cost == cost && t.row.method == "ils")
                .map(|t| t.row.min);
            for key in ["assignment", "lagrangian"] {
                if let (Some(v), Some(best)) = (b.get(key).and_then(|v| v.as_f64()), ils) {
                    s.push_str(&format!("| {space} | {cost} | {key} | {v:.3} | {best:.3} | {:.3}% |\n", 100.0 * (best - v) / v));
                }
            }
        }
    }
    s.push_str("\n## Experiments\n\n");
    for e in &r.experiments {
        s.push_str(&format!(
            "### {}\n\nCommand: `{}`; {:.1} s.\n\n```json\n{}\n```\n\n",
            e.name,
            e.command,
            e.seconds,
            serde_json::to_string_pretty(&e.results).unwrap_or_default()
        ));
    }
    s.push_str("## Figures\n\n");
    for f in &r.figures {
        s.push_str(&format!("- [{f}]({f})\n"));
    }
    s
}
