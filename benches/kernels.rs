//! Micro-benchmarks of every kernel, each reporting a throughput (arcs/s, paths/s, moves/s).
//! Run with `cargo bench`; recorded figures live under perf/.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use phasetsp::bound::{assignment::Assignment, tour_matrix};
use phasetsp::cost::{CostKind, CostSpec, Model};
use phasetsp::matrix::build::{build, build_both};
use phasetsp::path::Objective;
use phasetsp::search::{nearest, run, Method, Options};
use phasetsp::space::{GridKind, Points};
use phasetsp_kernels::classed::Classed;
use phasetsp_kernels::delta::{self, Piece, Prefix};
use phasetsp_kernels::enumerate::enumerate;
use phasetsp_kernels::path_cost::{path_cost, ArcCost, Dense, WithDummy};
use std::hint::black_box;

fn spec(model: Model, cost: CostKind) -> CostSpec {
    CostSpec::new(model, cost, 2.0).unwrap()
}

fn matrix_build(c: &mut Criterion) {
    let mut g = c.benchmark_group("matrix_build");
    g.sample_size(10);
    for n in [3usize, 4] {
        let p = Points::grid(6, n, GridKind::Rect, 0, None).unwrap();
        let arcs = (p.len() * (p.len() - 1)) as u64;
        g.throughput(Throughput::Elements(arcs));
        for model in [Model::Exact, Model::Paper] {
            for cost in [CostKind::Time, CostKind::Energy] {
                g.bench_function(BenchmarkId::new(format!("6D_N{n}"), format!("{model:?}_{cost:?}")), |b| {
                    b.iter(|| build(&p, &spec(model, cost), None).unwrap())
                });
            }
        }
        g.bench_function(BenchmarkId::new(format!("6D_N{n}"), "Exact_both"), |b| {
            b.iter(|| build_both(&p, &spec(Model::Exact, CostKind::Time), None).unwrap())
        });
    }
}

/// Durations of the first 64 rows of 6D N=4 (262,080 arcs), per arc from the points against
/// from per-axis tables (what `build` uses on rectangular grids): the exact model's windows,
/// and the paper model's steps of its duration search.
fn arc_time(c: &mut Criterion) {
    use phasetsp::matrix::axis_states::AxisStates;
    use phasetsp_kernels::trajectory::{
        exact_min_time, min_time_of, paper_time, paper_time_of, PaperAxisSteps, PaperLadder, PaperSchedule, LADDER,
    };
    let p = Points::grid(6, 4, GridKind::Rect, 0, None).unwrap();
    let (n, rows) = (p.len(), 64);
    let states = AxisStates::of(&p).unwrap();
    let tables = states.windows(2.0);
    // Axis `a`'s table index of the move from point `i` to point `j`.
    let pair = |a: usize, i: usize, j: usize| states.of_point(i)[a] as usize * states.count(a) + states.of_point(j)[a] as usize;
    let ladder = PaperLadder::new(PaperSchedule::SIX_D);
    let steps: Vec<Vec<PaperAxisSteps>> = (0..3)
        .map(|a| states.pairs(a).map(|(x0, v0, x1, v1)| PaperAxisSteps::new(x0, v0, x1, v1, 2.0, &ladder, LADDER - 1)).collect())
        .collect();
    let mut g = c.benchmark_group("arc_time_6D_N4");
    g.throughput(Throughput::Elements((rows * (n - 1)) as u64));
    g.bench_function("per_arc", |b| b.iter(|| sum_first_rows(n, rows, |i, j| exact_min_time(p.point(i), p.point(j), 3, 2.0))));
    g.bench_function("tabulated", |b| {
        b.iter(|| sum_first_rows(n, rows, |i, j| min_time_of(&std::array::from_fn::<_, 3, _>(|a| tables[a][pair(a, i, j)]))))
    });
    let paper = |i: usize, j: usize| paper_time(p.point(i), p.point(j), 3, 2.0, PaperSchedule::SIX_D);
    g.bench_function("paper_per_arc", |b| b.iter(|| sum_first_rows(n, rows, paper)));
    g.bench_function("paper_tabulated", |b| {
        b.iter(|| {
            sum_first_rows(n, rows, |i, j| {
                let axes: [_; 3] = std::array::from_fn(|a| &steps[a][pair(a, i, j)]);
                paper_time_of(&axes, &ladder, LADDER - 1).unwrap_or_else(|| paper(i, j))
            })
        })
    });
}

/// Sum of `f(i, j)` over the arcs leaving the first `rows` of `n` points.
fn sum_first_rows(n: usize, rows: usize, f: impl Fn(usize, usize) -> f64) -> f64 {
    (0..rows).flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j))).map(|(i, j)| f(i, j)).sum()
}

fn kernels(c: &mut Criterion) {
    let p = Points::grid(6, 3, GridKind::Rect, 0, None).unwrap();
    let m = build(&p, &spec(Model::Exact, CostKind::Time), None).unwrap();
    let n = m.n();
    let order: Vec<u32> = (0..n as u32).rev().collect();
    let mut g = c.benchmark_group("path_cost");
    g.throughput(Throughput::Elements(n as u64 - 1));
    g.bench_function("6D_N3", |b| b.iter(|| path_cost(black_box(m.data()), n, black_box(&order))));
    g.finish();

    let small = build(&Points::grid(2, 3, GridKind::Rect, 0, None).unwrap(), &spec(Model::Exact, CostKind::Time), None).unwrap();
    let mut g = c.benchmark_group("enumerate");
    g.throughput(Throughput::Elements(362_880));
    g.bench_function("9_points_single_thread", |b| {
        b.iter(|| {
            let mut best = f64::INFINITY;
            for s in 0..9u32 {
                let mut perm: Vec<u32> = std::iter::once(s).chain((0..9).filter(|&x| x != s)).collect();
                enumerate(small.data(), 9, &mut perm, 1, 0.0, false, &mut |v: f64, _: &[u32]| best = best.min(v));
            }
            best
        })
    });
    g.sample_size(10);
    g.bench_function("9_points_brute_with_histogram", |b| {
        b.iter(|| run(&small, Objective::Path, Method::Brute, &Options::default()).unwrap())
    });
    g.finish();

    let mut g = c.benchmark_group("nearest");
    g.throughput(Throughput::Elements(10));
    g.bench_function("10_runs_6D_N3", |b| {
        b.iter(|| nearest::runs(&m, Objective::Path, &[0, 50, 100, 150, 200, 250, 300, 350, 400, 450], 0.02, 1))
    });
    g.finish();

    let dense = Dense { c: m.data(), n };
    let mut w: Vec<u32> = (0..n as u32).collect();
    w.push(0);
    let mut pre = Prefix::default();
    pre.build(&dense, &w);
    let mut g = c.benchmark_group("move_eval");
    g.throughput(Throughput::Elements(1000));
    g.bench_function("two_opt", |b| {
        b.iter(|| (1..1001).map(|k| delta::two_opt(&dense, &w, &pre, 1 + k % 300, 400 + k % 300)).sum::<f64>())
    });
    g.bench_function("or_opt", |b| {
        b.iter(|| (1..1001).map(|k| delta::or_opt(&dense, &w, &pre, 10 + k % 300, 12 + k % 300, 400 + k % 300, k % 2 == 0)).sum::<f64>())
    });
    g.bench_function("exchange", |b| {
        b.iter(|| (1..1001).map(|k| delta::exchange(&dense, &w, &pre, 1 + k % 300, 400 + k % 300)).sum::<f64>())
    });
    g.bench_function("swap_segments", |b| {
        b.iter(|| (1..1001).map(|k| delta::swap_segments(&dense, &w, &pre, k % 300, 300 + k % 100, 500 + k % 200)).sum::<f64>())
    });
    g.finish();

    // Random arc reads, each index depending on the last value read (local search's reads
    // wait on each other): f64 matrix against byte indices.
    let classed = Classed::new(&dense).unwrap();
    let reads = |c: &dyn Fn(usize, usize) -> f64| {
        let (mut s, mut sum) = (0x2545_F491_4F6C_DD1Du64, 0.0);
        for _ in 0..4096 {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let v = c((s >> 33) as usize % n, (s >> 13) as usize % n);
            s ^= v.to_bits();
            sum += v;
        }
        sum
    };
    let mut g = c.benchmark_group("arc_lookup");
    g.throughput(Throughput::Elements(4096));
    g.bench_function("dense_f64", |b| b.iter(|| reads(&|i, j| dense.c(i, j))));
    g.bench_function("classed_u8", |b| b.iter(|| reads(&|i, j| classed.c(i, j))));
    g.finish();

    let sixteen = build(&Points::grid(2, 4, GridKind::Rect, 0, None).unwrap(), &spec(Model::Exact, CostKind::Time), None).unwrap();
    let mut g = c.benchmark_group("dp");
    g.throughput(Throughput::Elements(16 << 15));
    g.bench_function("16_points", |b| b.iter(|| run(&sixteen, Objective::Path, Method::Dp, &Options::default()).unwrap()));
    g.finish();

    let (big, tw) = tour_matrix(&m, Objective::Path);
    let mut g = c.benchmark_group("bound");
    g.sample_size(10);
    g.throughput(Throughput::Elements((big * big) as u64));
    g.bench_function("assignment_6D_N3", |b| b.iter(|| Assignment::solve(big, &tw).unwrap()));
    g.finish();

    let mut g = c.benchmark_group("sample");
    g.sample_size(10);
    g.throughput(Throughput::Elements(100_000));
    g.bench_function("100k_paths_6D_N3", |b| b.iter(|| run(&m, Objective::Path, Method::Sample, &Options::default()).unwrap()));
    g.finish();
}

/// The prefix sums' refresh after an Or-opt move across 2,000 positions of a 4,097-node walk
/// (6D N=4: the f64 matrix, 134 MB, is far out of cache): reading the whole range from the
/// matrix (`read`), finding its unchanged arcs by their old positions (`moved`), and copying
/// them as the blocks the move names (`pieces`). Each keeps the positions.
fn prefix_update(c: &mut Criterion) {
    let m = build(&Points::grid(6, 4, GridKind::Rect, 0, None).unwrap(), &spec(Model::Exact, CostKind::Time), None).unwrap();
    let n = m.n();
    let dense = Dense { c: m.data(), n };
    // A walk in scrambled order, as a search's walks are (in index order the reads would
    // stride through the matrix, which the prefetcher follows).
    let mut w: Vec<u32> = (0..n as u32).map(|k| ((k as u64 * 2_654_435_761) % n as u64) as u32).collect();
    w.push(w[0]);
    let (lo, hi) = (1000, 3000);
    let mut g = c.benchmark_group("prefix_update");
    g.throughput(Throughput::Elements((hi - lo + 1) as u64));
    for how in ["read", "moved", "pieces"] {
        let (mut w, mut pre) = (w.clone(), Prefix::default());
        pre.build(&dense, &w);
        let mut pos = vec![0u32; n];
        for (p, &v) in w[..n].iter().enumerate() {
            pos[v as usize] = p as u32;
        }
        g.bench_function(format!("or_opt_2000_{how}"), |b| {
            b.iter(|| {
                w[lo..=hi].rotate_left(3);
                match how {
                    "read" => pre.update_range(&dense, &w, lo, hi),
                    "moved" => pre.update_moved(&dense, &w, &pos, lo, hi),
                    _ => pre.update_pieces(&dense, &w, lo, hi, &[Piece::kept(lo, lo + 3, hi - lo - 2), Piece::kept(hi - 2, lo, 3)]),
                }
                for p in lo..=hi {
                    pos[w[p] as usize] = p as u32;
                }
                black_box(pre.total())
            })
        });
    }
    g.finish();
}

/// The byte matrix's transpose (patching's column copy) on one thread: 6D N=4 time, 4,097
/// nodes, 16.8 MB each way.
fn transpose(c: &mut Criterion) {
    let m = build(&Points::grid(6, 4, GridKind::Rect, 0, None).unwrap(), &spec(Model::Exact, CostKind::Time), None).unwrap();
    let k = Classed::new(&WithDummy { c: m.data(), n: m.n() }).unwrap();
    let big = k.len();
    let mut out = vec![0u8; big * big];
    let mut g = c.benchmark_group("transpose");
    g.sample_size(20);
    g.throughput(Throughput::Elements((big * big) as u64));
    g.bench_function("classed_6D_N4", |b| {
        b.iter(|| {
            k.transpose_rows(0, &mut out);
            black_box(out[big + 1])
        })
    });
    g.finish();
}

criterion_group!(benches, matrix_build, arc_time, kernels, prefix_update, transpose);
criterion_main!(benches);
