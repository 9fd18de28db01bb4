//! The `phasetsp` command line. Arguments are parsed and validated first (clap), then turned
//! into an instance by [`phasetsp::cli::instance_args`], then handed to the library.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use phasetsp::cli::instance_args::{Instance, InstanceArgs};
use phasetsp::experiment::compare::{self, Budget};
use phasetsp::experiment::reproduce;
use phasetsp::io::{points_csv, tsplib};
use phasetsp::matrix::{file, stats};
use phasetsp::path::{self, Objective};
use phasetsp::report::plot::Format;
use phasetsp::search::{self, Method, NnStarts, NodeBound, Options, Start, Stop};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "phasetsp", version = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("PHASETSP_COMMIT"), ")"), about = "Cheapest open paths through robot phase spaces: exact and heuristic ATSP search")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Write the instance's points as CSV.
    Grid {
        #[command(flatten)]
        inst: InstanceArgs,
        /// Output CSV.
        #[arg(long)]
        out: PathBuf,
    },
    /// Build the cost matrix; save it (binary, memory-mappable) or as TSPLIB; print statistics.
    Matrix {
        #[command(flatten)]
        inst: InstanceArgs,
        /// Save the matrix in the binary format.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Save the matrix as a TSPLIB ATSP file.
        #[arg(long)]
        tsplib_out: Option<PathBuf>,
        /// Multiply costs by this and round, for integer-only solvers (TSPLIB output).
        #[arg(long, allow_negative_numbers = true)]
        scale: Option<f64>,
        /// Print statistics.
        #[arg(long)]
        stats: bool,
        /// One JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Cost of a given path.
    Eval {
        #[command(flatten)]
        inst: InstanceArgs,
        /// Comma-separated 0-based point indices, or a file holding them (or a JSON array, or
        /// the output of `solve --json`).
        #[arg(long, allow_hyphen_values = true)]
        path: String,
        /// Objective (default: path for phase spaces, tour for TSPLIB).
        #[arg(long, value_enum)]
        objective: Option<Objective>,
        /// One JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Search for a cheap (or provably optimal) path.
    Solve {
        #[command(flatten)]
        inst: InstanceArgs,
        #[command(flatten)]
        search: SearchArgs,
        /// Search method.
        #[arg(long, value_enum, default_value_t = Method::Ils)]
        method: Method,
    },
    /// Equal-time (or equal-effort) comparison of methods against random sampling.
    Compare {
        #[command(flatten)]
        inst: InstanceArgs,
        /// Seconds of wall-clock time per method.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        budget: f64,
        /// Arc-cost lookups per method instead of seconds (machine-independent).
        #[arg(long)]
        evaluations: Option<u64>,
        /// Methods, comma-separated (sample is always included as the reference).
        #[arg(long, value_delimiter = ',', default_value = "nn,sample,ils")]
        methods: Vec<Method>,
        /// Objective (default: path for phase spaces, tour for TSPLIB).
        #[arg(long, value_enum)]
        objective: Option<Objective>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Also write the markdown table here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// One JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// The paper's experiments, tables and figures in one folder.
    Reproduce {
        /// Output folder.
        #[arg(long, default_value = "reproduce-out")]
        out: PathBuf,
        /// About a tenth of the published sample sizes (about a minute on 2 cores).
        #[arg(long)]
        quick: bool,
        /// Seed of random grids and searches.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Figure files: svg, png (rasterised, 1600 x 1120) or both.
        #[arg(long, value_enum, default_value = "svg")]
        format: Format,
        /// Print report.json on stdout instead of a summary.
        #[arg(long)]
        json: bool,
    },
    /// Lower bounds (assignment problem, Lagrangian 1-arborescence) for a certified gap.
    Bound {
        #[command(flatten)]
        inst: InstanceArgs,
        /// Objective (default: path for phase spaces, tour for TSPLIB).
        #[arg(long, value_enum)]
        objective: Option<Objective>,
        /// Wall-clock budget in seconds for both bounds; the Lagrangian ascent stops when it is spent.
        #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
        time_limit: f64,
        /// Subgradient steps of the Lagrangian ascent at most (a cap that binds before the time
        /// limit makes the bound the same on every machine).
        #[arg(long, default_value_t = 400)]
        steps: usize,
        /// One JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Clone, Debug, clap::Args)]
struct SearchArgs {
    /// Objective (default: path for phase spaces, tour for TSPLIB).
    #[arg(long, value_enum)]
    objective: Option<Objective>,
    /// Wall-clock limit in seconds.
    #[arg(long, allow_negative_numbers = true)]
    time_limit: Option<f64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Independent runs (nn searches; local-search restarts, default one per thread: more runs
    /// than threads share a time limit in waves, each wave an equal part of the time left).
    #[arg(long)]
    runs: Option<usize>,
    /// Random paths drawn by `sample`.
    #[arg(long, default_value_t = 100_000)]
    samples: u64,
    /// Start of improvement methods: auto (for ils: branch-and-bound dives where the assignment
    /// bound is tight, mixed where it is loose, random where it is loose and the costs take at
    /// most 32 distinct values; else nn), nn (the better of nearest
    /// neighbour and assignment patching), mixed (even runs nn, odd runs random), random, or a
    /// file with an order: comma- or space-separated indices, a JSON array, or the output of
    /// `solve --json` (its path; refused if it names another instance).
    #[arg(long, default_value = "auto")]
    start: String,
    /// Start rule of nearest neighbour.
    #[arg(long, value_enum, default_value_t = NnStarts::Paper)]
    nn_starts: NnStarts,
    /// Relative tie tolerance of nearest neighbour.
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    tie_tol: f64,
    /// Histogram bins.
    #[arg(long, default_value_t = 50)]
    bins: usize,
    /// Kicks per ILS run (reproducible stopping rule instead of the clock; 0: the local search
    /// from the start alone, no kicks).
    #[arg(long)]
    iterations: Option<u64>,
    /// ils: stop every run as soon as one finds a path at or below this cost (time-to-target
    /// runs; the JSON then has `target_reached`).
    #[arg(long, allow_negative_numbers = true)]
    target: Option<f64>,
    /// bnb: what bounds a node: the assignment problem alone, or both it and a few steps of
    /// the Lagrangian 1-arborescence ascent where it does not prune.
    #[arg(long, value_enum, default_value_t = NodeBound::Both)]
    node_bound: NodeBound,
    /// Let brute force run above its safe size.
    #[arg(long)]
    force: bool,
    /// One JSON object on stdout.
    #[arg(long)]
    json: bool,
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn print_json(v: &serde_json::Value) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(v)?);
    Ok(())
}

fn with_instance(mut v: serde_json::Value, inst: &Instance) -> serde_json::Value {
    if let Some(o) = v.as_object_mut() {
        o.insert("instance".into(), inst.name.clone().into());
        o.insert("instance_id".into(), inst.id.clone().into());
    }
    v
}

fn run(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Grid { inst, out } => {
            let (name, pts) = inst.points()?.context("grid needs --dim/--n or --points, not a matrix source")?;
            points_csv::write(&pts, &out)?;
            eprintln!("{name}: {} points, instance {} -> {}", pts.len(), pts.id(), out.display());
        }
        Cmd::Matrix { inst, out, tsplib_out, scale, stats: want, json } => {
            let i = inst.resolve()?;
            if let Some(o) = &out {
                file::save(&i.matrix, o)?;
            }
            if let Some(o) = &tsplib_out {
                tsplib::write(&i.matrix, &i.name.replace(' ', "_"), scale, o)?;
            }
            if want || json {
                let s = stats::stats(&i.matrix, inst.seed);
                if json {
                    print_json(&with_instance(serde_json::to_value(&s)?, &i))?;
                } else {
                    println!("{} (instance {}): n = {}", i.name, i.id, s.n);
                    println!("  mean {:.7}  min {:.7}  max {:.7}", s.mean, s.min, s.max);
                    println!("  asymmetric pairs {} (mean |c_ij - c_ji| {:.6})", s.asymmetric_pairs, s.mean_asymmetry);
                    println!(
                        "  triangle violations {} of {} triples ({})",
                        s.triangle_violations,
                        s.triangle_checked,
                        if s.triangle_exhaustive { "all" } else { "sampled" }
                    );
                    println!("  distinct values {}", s.distinct_values);
                }
            } else if out.is_none() && tsplib_out.is_none() {
                println!("{}: n = {} (instance {}); use --stats, --out or --tsplib-out", i.name, i.matrix.n(), i.id);
            }
        }
        Cmd::Eval { inst, path: p, objective, json } => {
            let i = inst.resolve()?;
            // A list, or a file holding one (a list, a JSON array or `solve --json` output).
            let order = match std::fs::read_to_string(&p) {
                Ok(text) => given_order(&text, &p, &i)?,
                Err(_) => path::parse_list(&p)?,
            };
            let obj = objective.unwrap_or(i.default_objective);
            let c = path::checked_cost(&i.matrix, obj, &order)?;
            let arcs = path::arc_counts(&i.matrix, obj, &order);
            if json {
                let mut v = serde_json::json!({ "cost": c, "objective": obj, "n": i.matrix.n() });
                if let Some(a) = &arcs {
                    v["arc_counts"] = arc_counts_json(a);
                }
                print_json(&with_instance(v, &i))?;
            } else {
                println!("{c}");
                eprintln!("{} (instance {}), {} objective", i.name, i.id, obj.name());
                if let Some(a) = &arcs {
                    let parts: Vec<String> = a.iter().map(|(cost, count)| format!("{count} x {cost:.6}")).collect();
                    eprintln!("arcs: {}", parts.join(", "));
                }
            }
        }
        Cmd::Solve { inst, search: s, method } => {
            set_threads(s.threads)?;
            let i = inst.resolve()?;
            let obj = s.objective.unwrap_or(i.default_objective);
            let opt = options(&s, inst.seed, inst.limit(), &i)?;
            let r = search::run(&i.matrix, obj, method, &opt)?;
            if s.json {
                let mut v = with_instance(serde_json::to_value(&r)?, &i);
                if let Some(a) = path::arc_counts(&i.matrix, obj, &r.path) {
                    v["arc_counts"] = arc_counts_json(&a);
                }
                v["seed"] = inst.seed.into();
                v["threads"] = rayon::current_num_threads().into();
                print_json(&v)?;
            } else {
                println!("{} on {} (instance {}), {} objective", r.method, i.name, i.id, obj.name());
                println!("  cost {}{}", r.cost, if r.optimal { " (optimal)" } else { "" });
                if let Some(lb) = r.lower_bound {
                    println!("  lower bound {lb}  gap {:.4}%", 100.0 * (r.cost - lb) / lb.abs().max(1e-300));
                }
                if let Some(rs) = &r.runs {
                    println!("  runs {}: mean {:.4} sd {:.4} min {:.4} max {:.4}", rs.count, rs.mean, rs.sd, rs.min, rs.max);
                }
                if let Some(t) = &r.ties {
                    println!("  ties: largest {} ({} of {} steps tied)", t.max, t.tied_steps, t.steps);
                }
                if let Some(c) = r.optimal_count {
                    println!("  optimal orders: {c}");
                }
                println!("  path {}", r.path.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(","));
                println!("  {:.3} s{}", r.seconds, if r.interrupted { " (stopped early)" } else { "" });
            }
        }
        Cmd::Compare { inst, budget, evaluations, methods, objective, threads, out, json } => {
            set_threads(threads)?;
            let i = inst.resolve()?;
            let obj = objective.unwrap_or(i.default_objective);
            let b = match evaluations {
                Some(e) => Budget::Evaluations(e),
                None => Budget::Seconds(budget),
            };
            // Ctrl-C ends the method running (its row keeps what it found) and skips the rest.
            let base = Options {
                seed: inst.seed,
                progress: !json && std::io::stderr().is_terminal(),
                stop: interruptible(),
                ..Options::default()
            };
            let c = compare::compare(&i.matrix, obj, &methods, b, &base)?;
            let md = compare::markdown(&c);
            if let Some(o) = &out {
                phasetsp::error::write_atomic(o, |w| w.write_all(md.as_bytes()))?;
            }
            if json {
                print_json(&with_instance(serde_json::to_value(&c)?, &i))?;
            } else {
                println!("{} (instance {}), {} objective\n\n{md}", i.name, i.id, obj.name());
            }
        }
        Cmd::Reproduce { out, quick, seed, threads, format, json } => {
            set_threads(threads)?;
            let cfg = reproduce::Config { out: out.clone(), quick, seed, progress: !json && std::io::stderr().is_terminal(), format };
            let r = reproduce::reproduce(&cfg)?;
            if json {
                print_json(&serde_json::to_value(&r)?)?;
            } else {
                println!("wrote {}/report.md, report.json and {} figures in {:.1} s", out.display(), r.figures.len(), r.seconds);
            }
        }
        Cmd::Bound { inst, objective, time_limit, steps, json } => {
            if !(time_limit.is_finite() && time_limit > 0.0) {
                bail!("invalid time-limit: {time_limit} (must be a positive number of seconds)");
            }
            if steps == 0 {
                bail!("invalid steps: 0 (the ascent needs at least 1)");
            }
            let i = inst.resolve()?;
            let obj = objective.unwrap_or(i.default_objective);
            let ascent = phasetsp::bound::Ascent {
                budget: std::time::Duration::from_secs_f64(time_limit),
                max_steps: steps,
                max_memory: inst.limit(),
            };
            let b = phasetsp::bound::bounds_with(&i.matrix, obj, ascent)?;
            if json {
                print_json(&with_instance(serde_json::to_value(&b)?, &i))?;
            } else {
                println!("{} (instance {}), {} objective", i.name, i.id, obj.name());
                println!("  assignment bound {}", b.assignment);
                if b.lagrangian.is_finite() {
                    println!("  lagrangian bound {} ({} steps)", b.lagrangian, b.lagrangian_steps);
                } else {
                    println!("  lagrangian bound: none (no ascent step fitted the time limit of {time_limit} s)");
                }
                println!("  {:.3} s", b.seconds);
            }
        }
    }
    Ok(())
}

fn set_threads(threads: Option<usize>) -> Result<()> {
    if let Some(t) = threads {
        if t == 0 {
            bail!("invalid threads: must be >= 1");
        }
        rayon::ThreadPoolBuilder::new().num_threads(t).build_global().context("setting up threads")?;
    }
    Ok(())
}

/// The order in `text` (from the file `name`), refused when it names another instance.
fn given_order(text: &str, name: &str, i: &Instance) -> Result<Vec<u32>> {
    let (order, id) = path::parse_order(text).with_context(|| name.to_string())?;
    if let Some(id) = id.filter(|id| *id != i.id) {
        bail!("{name}: the path is from instance {id}, not from this one ({}, instance {})", i.name, i.id);
    }
    Ok(order)
}

/// A stop that Ctrl-C interrupts: the search then reports its best so far (optimal: false).
fn interruptible() -> Stop {
    let stop = Stop::new();
    let flag = stop.flag();
    let _ = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::Relaxed));
    stop
}

fn options(s: &SearchArgs, seed: u64, max_memory: Option<u128>, i: &Instance) -> Result<Options> {
    let start = match s.start.as_str() {
        "auto" => Start::Auto,
        "nn" => Start::Nn,
        "mixed" => Start::Mixed,
        "random" => Start::Random,
        f => {
            let text =
                std::fs::read_to_string(f).with_context(|| format!("--start {f}: not auto, nn, mixed, random or a readable file"))?;
            Start::Given(given_order(&text, f, i)?)
        }
    };
    let stop = interruptible();
    Ok(Options {
        time_limit: s.time_limit,
        seed,
        runs: s.runs,
        samples: s.samples,
        start,
        nn_starts: s.nn_starts,
        tie_tol: s.tie_tol,
        bins: s.bins,
        max_memory,
        force: s.force,
        iterations: s.iterations,
        target: s.target,
        evaluations: None,
        keep_samples: 10_000,
        progress: !s.json && std::io::stderr().is_terminal(),
        node_bound: s.node_bound,
        stop,
    })
}

/// `[{cost, count}, ...]` of a path's arcs by cost.
fn arc_counts_json(a: &[(f64, usize)]) -> serde_json::Value {
    a.iter().map(|&(cost, count)| serde_json::json!({ "cost": cost, "count": count })).collect()
}
