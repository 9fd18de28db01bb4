//! Heuristics: move deltas against full recomputes, nearest neighbour against a naive
//! reference, the published 6D numbers, determinism across thread counts, and every method
//! against brute force on small instances.

mod common;
use common::{grid, random_matrix};
use phasetsp::cost::{CostKind, Model};
use phasetsp::path::{self, Objective};
use phasetsp::search::tour::{Move, Tour};
use phasetsp::search::{nearest, run, Method, NnStarts, Options, Start};
use phasetsp::space::GridKind;
use phasetsp_kernels::path_cost::{walk_cost, Dense, WithDummy};
use proptest::prelude::*;

/// A random move of `kind` (0 reverse, 1 Or-opt segment, 2 block swap, 3 point exchange, 4
/// three-block reversal) on a walk whose last movable position is `last`, drawn by `next(m)`
/// in `0..m`; `None` where the draw does not give one.
fn random_move(kind: usize, last: usize, next: &mut impl FnMut(usize) -> usize) -> Option<Move> {
    match kind {
        3 => {
            let p = 1 + next(last - 1);
            let q = p + 1 + next(last - p);
            (q <= last).then_some(Move::Exchange { p, q })
        }
        0 => {
            let i = 1 + next(last - 1);
            let j = i + 1 + next(last - i);
            (j <= last).then_some(Move::Reverse { i, j })
        }
        1 => {
            let i = 1 + next(last);
            let j = (i + next(3)).min(last);
            let k = next(last + 1);
            (k + 1 < i || k > j).then(|| Move::Segment { i, j, k, rev: next(2) == 1 })
        }
        2 => {
            let i = next(last - 1);
            let j = i + 1 + next(last - i - 1);
            let k = j + 1 + next(last - j);
            (k <= last).then_some(Move::Swap { i, j, k })
        }
        _ => {
            let i = next(last - 2);
            let j = i + 1 + next(last - i - 2);
            let k = j + 1 + next(last - j - 1);
            let l = k + 1 + next(last - k);
            (l <= last).then_some(Move::Reorder { i, j, k, l })
        }
    }
}

/// A xorshift stream from `seed`: `next(m)` in `0..m`.
fn stream(seed: u64) -> impl FnMut(usize) -> usize {
    let mut s = seed | 1;
    move |m: usize| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % m as u64) as usize
    }
}

fn check_moves<C: phasetsp_kernels::path_cost::ArcCost>(c: &C, order: &[u32], seed: u64) -> Result<(), TestCaseError> {
    let mut t = Tour::new(c, order, 1e-12);
    let len = t.w.len();
    let mut next = stream(seed);
    for _ in 0..60 {
        let last = len - 2;
        let kind = next(4);
        let Some(mv) = random_move(kind, last, &mut next) else { continue };
        let before = walk_cost(c, &t.w);
        let d = t.delta(mv);
        let mut touched = Vec::new();
        t.apply(mv, d, &mut touched);
        let after = walk_cost(c, &t.w);
        prop_assert!((after - before - d).abs() < 1e-9 * before.abs().max(1.0), "{mv:?}: {} vs {d}", after - before);
        let mut sorted = t.w[..len - 1].to_vec();
        sorted.sort();
        prop_assert!(sorted.iter().enumerate().all(|(i, &v)| v as usize == i), "walk is no longer a permutation");
        for (p, &v) in t.w[..len - 1].iter().enumerate() {
            prop_assert_eq!(t.pos[v as usize] as usize, p);
        }
    }
    Ok(())
}

/// After any moves (with and without prefix sums) the changed stretch copied either way gives
/// the walk that a whole copy gives, bit for bit: nodes, positions, arcs, sums and cost; and
/// so do later moves on the copies (the reverse costs came across too).
#[test]
fn the_changed_stretch_copies_like_the_whole_walk() {
    let n = 30;
    let m = random_matrix(n, 20, 41);
    let c = Dense { c: m.data(), n };
    let same = |a: &Tour<'_, Dense<'_>>, b: &Tour<'_, Dense<'_>>, what: &str| {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!((&a.w, &a.pos, a.cost.to_bits()), (&b.w, &b.pos, b.cost.to_bits()), "{what}");
        assert_eq!(
            (bits(&a.pre.arc), bits(&a.pre.fwd), bits(&a.pre.bwd)),
            (bits(&b.pre.arc), bits(&b.pre.fwd), bits(&b.pre.bwd)),
            "{what}"
        );
    };
    let mut next = stream(41);
    for sums in [true, false] {
        // Reversals need the sums: without them, block swaps, point exchanges and three-block
        // reversals only.
        let draw = |last: usize, next: &mut dyn FnMut(usize) -> usize| loop {
            let kind = if sums { next(5) } else { 2 + next(3) };
            if let Some(mv) = random_move(kind, last, &mut |m| next(m)) {
                return mv;
            }
        };
        for round in 0..200 {
            let mut order: Vec<u32> = (0..n as u32).collect();
            for i in (1..n).rev() {
                order.swap(i, next(i + 1));
            }
            let start = if sums { Tour::new(&c, &order, 1e-9) } else { Tour::arcs_only(&c, &order, 1e-9) };
            let last = start.w.len() - 2;
            let mut t = start.clone();
            t.mark_clean();
            assert_eq!(t.changed(), None);
            for _ in 0..1 + round % 4 {
                let mv = draw(last, &mut next);
                let d = t.delta(mv);
                t.apply(mv, d, &mut Vec::new());
            }
            let (lo, hi) = t.changed().expect("moves change the walk");
            let (mut ahead, mut back) = (start.clone(), t.clone());
            ahead.copy_changed_from(&t, lo, hi);
            back.copy_changed_from(&start, lo, hi);
            same(&ahead, &t, "copied ahead");
            same(&back, &start, "copied back");
            let mv = draw(last, &mut next);
            let (mut x, mut y) = (ahead, t.clone());
            for u in [&mut x, &mut y] {
                let d = u.delta(mv);
                u.apply(mv, d, &mut Vec::new());
            }
            same(&x, &y, "a move after the copy");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn every_move_delta_equals_a_full_recompute(n in 6usize..40, seed in any::<u64>()) {
        let m = random_matrix(n, 1000, seed);
        let order: Vec<u32> = (0..n as u32).collect();
        check_moves(&Dense { c: m.data(), n }, &order, seed)?;
        let with_dummy: Vec<u32> = std::iter::once(n as u32).chain(0..n as u32).collect();
        check_moves(&WithDummy { c: m.data(), n }, &with_dummy, seed ^ 1)?;
    }
}

/// Naive nearest neighbour: scan all j, collect the tie set in index order.
fn naive_nn(m: &phasetsp::matrix::CostMatrix, start: u32, tol: f64) -> (Vec<u32>, Vec<usize>) {
    let n = m.n();
    let mut seen = vec![false; n];
    seen[start as usize] = true;
    let mut order = vec![start];
    let mut sizes = Vec::new();
    let mut cur = start as usize;
    for _ in 1..n {
        let cmin = (0..n).filter(|&j| !seen[j]).map(|j| m.get(cur, j)).fold(f64::INFINITY, f64::min);
        let tie: Vec<usize> =
            (0..n).filter(|&j| !seen[j] && (m.get(cur, j) == cmin || (m.get(cur, j) - cmin).abs() < tol * cmin)).collect();
        sizes.push(tie.len());
        cur = tie[0];
        seen[cur] = true;
        order.push(cur as u32);
    }
    (order, sizes)
}

#[test]
fn nearest_neighbour_matches_a_naive_reference() {
    for seed in 0..30 {
        let m = random_matrix(25, 40, seed);
        // Without ties the kernel and the naive scan must give the same path.
        let distinct = random_matrix(25, 1_000_000_007, seed);
        let mut hist = Vec::new();
        let (want, _) = naive_nn(&distinct, 3, 0.0);
        let got = nearest::run_from(&distinct, 3, 0.0, &mut phasetsp::search::task_rng(1, 0), &mut hist);
        assert_eq!(got, want);
        // With ties: every step picks a member of the naive tie set, and sizes add up.
        let mut hist = Vec::new();
        let got = nearest::run_from(&m, 0, 0.1, &mut phasetsp::search::task_rng(seed, 0), &mut hist);
        path::validate(&got, 25).unwrap();
        let mut seen = [false; 25];
        seen[0] = true;
        let mut expect_hist = vec![0u64; 26];
        for w in got.windows(2) {
            let (cur, nxt) = (w[0] as usize, w[1] as usize);
            let cmin = (0..25).filter(|&j| !seen[j]).map(|j| m.get(cur, j)).fold(f64::INFINITY, f64::min);
            let tie: Vec<usize> =
                (0..25).filter(|&j| !seen[j] && (m.get(cur, j) == cmin || (m.get(cur, j) - cmin).abs() < 0.1 * cmin)).collect();
            assert!(tie.contains(&nxt));
            expect_hist[tie.len()] += 1;
            seen[nxt] = true;
        }
        hist.resize(26, 0);
        assert_eq!(hist, expect_hist);
    }
}

#[test]
fn published_6d_nearest_neighbour_and_sampling_numbers() {
    let opt = Options { runs: Some(10), ..Options::default() };
    let t = grid(6, 3, GridKind::Rect, Model::Paper, CostKind::Time);
    let r = run(&t, Objective::Path, Method::Nn, &opt).unwrap();
    let rs = r.runs.unwrap();
    assert!((1005.0..=1016.0).contains(&rs.min), "time best {}", rs.min);
    assert!((1012.0..=1023.0).contains(&rs.mean), "time mean {}", rs.mean);
    let e = grid(6, 3, GridKind::Rect, Model::Paper, CostKind::Energy);
    let r = run(&e, Objective::Path, Method::Nn, &opt).unwrap();
    let rs = r.runs.unwrap();
    assert!((3390.0..=3425.0).contains(&rs.mean), "energy mean {}", rs.mean);
    // Sampling: mean of a random path = (n - 1) x mean arc; 20,000 samples, 5 standard errors.
    let sopt = Options { samples: 20_000, ..Options::default() };
    for (m, mean, sd) in [(&t, 2245.4, 16.6), (&e, 9411.6, 121.0)] {
        let s = run(m, Objective::Path, Method::Sample, &sopt).unwrap().distribution.unwrap();
        assert!((s.mean - mean).abs() < 5.0 * sd / (20_000f64).sqrt() + 0.1, "{} vs {mean}", s.mean);
        assert!((s.sd / sd - 1.0).abs() < 0.1, "sd {} vs {sd}", s.sd);
    }
}

#[test]
fn same_seed_same_result_on_one_and_two_threads() {
    // Energy: a tight assignment bound (every run from patching); time: a loose one (half the
    // runs from random orders, pruned candidate lists).
    for cost in [CostKind::Energy, CostKind::Time] {
        same_result_on_one_and_two_threads(&grid(6, 3, GridKind::Rect, Model::Exact, cost));
    }
}

fn same_result_on_one_and_two_threads(m: &phasetsp::matrix::CostMatrix) {
    let go = |threads: usize, method: Method| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let opt = Options {
                runs: Some(if method == Method::Nn { 40 } else { 3 }),
                samples: 30_000,
                iterations: Some(300),
                seed: 9,
                ..Options::default()
            };
            let r = run(m, Objective::Path, method, &opt).unwrap();
            (r.cost, r.path, r.run_costs, r.distribution.map(|d| (d.mean, d.histogram.counts)))
        })
    };
    for method in [Method::Nn, Method::Sample, Method::Ils, Method::OrOpt, Method::TwoOpt] {
        assert_eq!(go(1, method), go(2, method), "{method:?}");
    }
}

#[test]
fn heuristics_against_brute_force_on_small_instances() {
    for seed in 0..12 {
        for obj in [Objective::Path, Objective::Tour] {
            let m = random_matrix(8, if seed % 2 == 0 { 5 } else { 1000 }, seed);
            let best = run(&m, obj, Method::Brute, &Options::default()).unwrap().cost;
            for method in [Method::Nn, Method::Sample, Method::TwoOpt, Method::OrOpt, Method::Ils] {
                for start in [Start::Auto, Start::Nn, Start::Mixed, Start::Random] {
                    let opt = Options {
                        seed,
                        iterations: Some(500),
                        samples: 2000,
                        start: start.clone(),
                        nn_starts: NnStarts::All,
                        ..Options::default()
                    };
                    let r = run(&m, obj, method, &opt).unwrap();
                    path::validate(&r.path, 8).unwrap();
                    assert!((path::cost(&m, obj, &r.path) - r.cost).abs() < 1e-9);
                    assert!(r.cost >= best - 1e-9, "{method:?} beat the optimum");
                    if method == Method::Ils {
                        assert!((r.cost - best).abs() < 1e-9, "ILS missed the optimum on n = 8 ({obj:?}, seed {seed})");
                    }
                }
            }
        }
    }
}

/// 2-opt and Or-opt runs after the first start from randomised nearest-neighbour paths (or
/// random orders): K runs give local optima that differ, the first is the single run's, and
/// none beats the optimum. Under an evaluation budget runs come in batches of 8 until it is
/// spent: the same runs on one thread as on two, and more of them for a larger budget.
#[test]
fn local_search_multi_start_varies_its_runs() {
    use phasetsp::search::improve::MULTI_BATCH;
    for seed in 0..4 {
        let m = random_matrix(12, 1000, seed);
        let best = run(&m, Objective::Path, Method::Dp, &Options::default()).unwrap().cost;
        for method in [Method::TwoOpt, Method::OrOpt] {
            for start in [Start::Auto, Start::Random] {
                let base = Options { seed, start: start.clone(), ..Options::default() };
                let single = run(&m, Objective::Path, method, &base).unwrap();
                assert_eq!(single.run_costs.len(), 1);
                let r = run(&m, Objective::Path, method, &Options { runs: Some(6), ..base.clone() }).unwrap();
                assert_eq!(r.run_costs.len(), 6);
                assert_eq!(r.run_costs[0].to_bits(), single.cost.to_bits(), "{method:?} {start:?}");
                assert!(r.run_costs.iter().any(|&c| c != r.run_costs[0]), "{method:?} {start:?}: every run alike");
                assert!(r.run_costs.iter().all(|&c| c >= best - 1e-9));
                assert_eq!(r.cost, r.run_costs.iter().copied().fold(f64::INFINITY, f64::min));
                assert!((path::cost(&m, Objective::Path, &r.path) - r.cost).abs() < 1e-9);
                let budget = |e: u64, threads: usize| {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                    pool.install(|| run(&m, Objective::Path, method, &Options { evaluations: Some(e), ..base.clone() }).unwrap())
                };
                // The set-up (assignment problem, candidate lists, NN starts) and the first
                // run are spent whatever the budget; the batches come out of the rest.
                let floor = budget(1, 1);
                assert_eq!(floor.run_costs.len(), 1);
                // At least the assignment problem's reductions (four passes over the 13-node
                // tour matrix) and a candidate list's pass.
                assert!(floor.evaluations > 5 * 13 * 13, "{}", floor.evaluations);
                let (small, large) = (budget(floor.evaluations + 2_000, 1).run_costs, budget(floor.evaluations + 20_000, 1).run_costs);
                assert_eq!(small, budget(floor.evaluations + 2_000, 2).run_costs, "{method:?} {start:?}");
                assert!(small.len() > 1 && (small.len() - 1) % MULTI_BATCH == 0, "{}", small.len());
                assert!(large.len() > small.len() && large.starts_with(&small));
            }
        }
    }
}

/// Under an evaluation budget ILS's runs split what the set-up leaves of it and stop at their
/// share, dives included (6D N=3 energy: a tight bound, so the runs dive first, up to 70% of
/// their share; 6D N=2 time: a loose one, no dives): what they report is the budget, give or
/// take the last kick's repair, on one thread as on two.
#[test]
fn ils_spends_its_evaluation_budget() {
    for (n, cost) in [(3, CostKind::Energy), (2, CostKind::Time)] {
        let m = grid(6, n, GridKind::Rect, Model::Exact, cost);
        let big = m.n() as u64 + 1;
        let go = |e: u64, threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let opt = Options { runs: Some(2), evaluations: Some(e), seed: 3, ..Options::default() };
            pool.install(|| run(&m, Objective::Path, Method::Ils, &opt).unwrap())
        };
        // A budget the set-up spends (assignment problem, candidate lists, starts) leaves the
        // runs their descent alone: 1 lookup or 10,000, the same runs, and more lookups
        // reported than either.
        let (tiny, small) = (go(1, 1), go(10_000, 1));
        assert_eq!((tiny.cost, &tiny.path, tiny.evaluations), (small.cost, &small.path, small.evaluations), "{cost:?}");
        assert!(tiny.evaluations > 10_000, "{cost:?}: {}", tiny.evaluations);
        // Above the set-up's reads (6D N=3 energy: about 17 M).
        for e in [30_000_000, 70_000_000] {
            let r = go(e, 1);
            assert!(r.evaluations + 2 * big >= e && r.evaluations <= e + 2 * 200 * big, "{cost:?}: {} for {e}", r.evaluations);
            let again = go(e, 2);
            assert_eq!((r.cost, &r.path, r.evaluations), (again.cost, &again.path, again.evaluations), "{cost:?}");
        }
    }
}

#[test]
fn improvement_never_worsens_the_given_start() {
    let m = grid(2, 4, GridKind::Random, Model::Exact, CostKind::Time);
    let start: Vec<u32> = (0..16).rev().collect();
    let c0 = path::cost(&m, Objective::Path, &start);
    for method in [Method::TwoOpt, Method::OrOpt, Method::Ils] {
        let opt = Options { start: Start::Given(start.clone()), iterations: Some(200), ..Options::default() };
        let r = run(&m, Objective::Path, method, &opt).unwrap();
        assert!(r.cost <= c0 + 1e-12, "{method:?}");
    }
}

/// Up to `ILS_PROVE_MAX` free nodes ILS knows the optimum (dynamic programming) and stops
/// every run there: its result is proven optimal, and a kick count far beyond what the
/// instance needs is not spent (a run that kicked on would report millions of evaluations).
/// Above it nothing is claimed.
#[test]
fn ils_stops_at_the_optimum_on_small_instances() {
    use phasetsp::search::improve::ILS_PROVE_MAX;
    for (n, obj) in [(9, Objective::Path), (ILS_PROVE_MAX, Objective::Path), (ILS_PROVE_MAX + 1, Objective::Tour)] {
        let m = random_matrix(n, 1000, 3);
        let best = run(&m, obj, Method::Dp, &Options::default()).unwrap().cost;
        let opt = Options { iterations: Some(1_000_000), runs: Some(2), ..Options::default() };
        let r = run(&m, obj, Method::Ils, &opt).unwrap();
        assert!((r.cost - best).abs() < 1e-9, "n = {n}");
        assert!(r.optimal && r.lower_bound == Some(best), "n = {n}");
        // What the proof read is counted, beside the kicks.
        let proof = run(&m, obj, Method::Dp, &Options::default()).unwrap().evaluations;
        assert!(r.evaluations > proof && r.evaluations < proof + 1_000_000, "n = {n}: {} evaluations", r.evaluations);
    }
    let m = random_matrix(ILS_PROVE_MAX + 1, 1000, 3);
    let r = run(&m, Objective::Path, Method::Ils, &Options { iterations: Some(50), ..Options::default() }).unwrap();
    assert!(!r.optimal && r.lower_bound.is_none());
}

/// `target`: every run stops once one reaches it (`target_reached`); a target below every
/// path leaves the kick count to end the runs.
#[test]
fn ils_stops_at_a_reachable_target() {
    let m = random_matrix(40, 1000, 8);
    let obj = Objective::Path;
    let first = run(&m, obj, Method::Ils, &Options { iterations: Some(1), runs: Some(1), ..Options::default() }).unwrap();
    let opt = Options { iterations: Some(1_000_000), runs: Some(2), target: Some(first.cost), ..Options::default() };
    let r = run(&m, obj, Method::Ils, &opt).unwrap();
    assert_eq!(r.target_reached, Some(true));
    assert!(r.cost <= first.cost + 1e-9);
    assert!(r.evaluations < 40 * 1_000_000, "{} evaluations: the runs went on", r.evaluations);
    // Runs not yet started when the target is reached are left out of the statistics: on one
    // thread run 0 reaches it (at its first kick, as above) before runs 1-7 start.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let opt = Options { iterations: Some(1_000_000), runs: Some(8), target: Some(first.cost), ..Options::default() };
    let r = pool.install(|| run(&m, obj, Method::Ils, &opt)).unwrap();
    assert_eq!(r.target_reached, Some(true));
    assert_eq!(r.runs.map(|s| s.count), Some(1));
    let opt = Options { iterations: Some(30), runs: Some(2), target: Some(0.0), ..Options::default() };
    let r = run(&m, obj, Method::Ils, &opt).unwrap();
    assert_eq!(r.target_reached, Some(false));
    assert!(!r.optimal);
    assert!(run(&m, obj, Method::Ils, &Options { target: Some(f64::NAN), ..Options::default() }).is_err());
}
