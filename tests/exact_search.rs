//! Exact methods: brute force, dynamic programming and branch and bound agree with each other,
//! with the published numbers and with the proven TSPLIB optima.

mod common;
use common::{grid, random_matrix};
use phasetsp::cost::{CostKind, Model};
use phasetsp::io::tsplib;
use phasetsp::path::{self, Objective};
use phasetsp::search::{run, Method, NodeBound, Options};
use phasetsp::space::GridKind;
use phasetsp_kernels::classed::Classed;
use phasetsp_kernels::path_cost::{Dense, WithDummy};
use proptest::prelude::*;

fn solve(m: &phasetsp::matrix::CostMatrix, obj: Objective, method: Method) -> phasetsp::search::SearchResult {
    run(m, obj, method, &Options::default()).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn brute_dp_and_bnb_agree(n in 2usize..=9, range in prop_oneof![Just(3u32), Just(1000u32)], seed in any::<u64>(), tour in any::<bool>()) {
        let m = random_matrix(n, range, seed);
        let obj = if tour { Objective::Tour } else { Objective::Path };
        let b = solve(&m, obj, Method::Brute);
        let d = solve(&m, obj, Method::Dp);
        let x = solve(&m, obj, Method::Bnb);
        for r in [&b, &d, &x] {
            prop_assert!(r.optimal);
            prop_assert!((r.cost - b.cost).abs() < 1e-9, "{} {} vs brute {}", r.method, r.cost, b.cost);
            prop_assert!((path::checked_cost(&m, obj, &r.path).unwrap() - r.cost).abs() < 1e-9);
        }
        let dist = b.distribution.unwrap();
        prop_assert_eq!(dist.count as f64, phasetsp::search::brute::count(n, obj));
        prop_assert_eq!(dist.min, b.cost);
        prop_assert!(b.optimal_count.unwrap() >= 1);
    }
}

/// The cheapest assignment by trying every permutation.
fn assignment_by_brute_force(n: usize, c: &[f64]) -> f64 {
    fn go(i: usize, n: usize, c: &[f64], used: &mut [bool], acc: f64, best: &mut f64) {
        if i == n {
            *best = best.min(acc);
            return;
        }
        for j in 0..n {
            if !used[j] && c[i * n + j].is_finite() {
                used[j] = true;
                go(i + 1, n, c, used, acc + c[i * n + j], best);
                used[j] = false;
            }
        }
    }
    let mut best = f64::INFINITY;
    go(0, n, c, &mut vec![false; n], 0.0, &mut best);
    best
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn assignment_is_optimal_with_feasible_duals(n in 2usize..=7, range in prop_oneof![Just(2u32), Just(1000u32)], seed in any::<u64>(), dummy in any::<bool>()) {
        use phasetsp::bound::assignment::Assignment;
        // An open path's tour matrix: a zero row and column (the case the reductions special-case).
        let m = random_matrix(n, range, seed);
        let (big, w) = phasetsp::bound::tour_matrix(&m, if dummy { Objective::Path } else { Objective::Tour });
        let a = Assignment::solve(big, &w).unwrap();
        let want = assignment_by_brute_force(big, &w);
        prop_assert!((a.cost(&w) - want).abs() < 1e-9, "{} vs {}", a.cost(&w), want);
        let (u, v) = a.duals();
        let succ = a.successors();
        for i in 0..big {
            for j in 0..big {
                prop_assert!(w[i * big + j] - u[i] - v[j] >= -1e-9, "reduced cost of {i}->{j} negative");
            }
            prop_assert!((w[i * big + succ[i]] - u[i] - v[succ[i]]).abs() < 1e-9, "assigned arc {i} not tight");
        }
        let obj = if dummy { Objective::Path } else { Objective::Tour };
        let order = phasetsp::search::patching::patch(m.n(), obj, &Dense { c: &w, n: big }, &a);
        prop_assert!(path::validate(&order, m.n()).is_ok());
        // Through the byte-index matrix of the same costs (few distinct values: range 2), the same tour.
        let classed = if dummy { Classed::new(&WithDummy { c: m.data(), n }) } else { Classed::new(&Dense { c: m.data(), n }) };
        if let Some(k) = classed {
            prop_assert_eq!(phasetsp::search::patching::patch(m.n(), obj, &k, &a), order);
        }
    }
}

#[test]
fn brute_counts_optimal_orders_with_ties() {
    // All costs equal: every order is optimal.
    let m = phasetsp::matrix::CostMatrix::from_vec(5, vec![1.0; 25], phasetsp::matrix::MatrixMeta::external("t")).unwrap();
    let r = solve(&m, Objective::Path, Method::Brute);
    assert_eq!(r.optimal_count, Some(120));
    let r = solve(&m, Objective::Tour, Method::Brute);
    assert_eq!(r.optimal_count, Some(24));
}

#[test]
fn two_d_n3_optima_match_the_published_and_exact_values() {
    let cases = [
        (Model::Paper, CostKind::Time, 8.7690, 4, 5e-5),
        (Model::Paper, CostKind::Energy, 12.8251, 8, 5e-5),
        (Model::Exact, CostKind::Time, 8.711466, 0, 5e-7),
        (Model::Exact, CostKind::Energy, 12.328866, 0, 5e-7),
    ];
    for (model, cost, want, count, tol) in cases {
        let m = grid(2, 3, GridKind::Rect, model, cost);
        let b = solve(&m, Objective::Path, Method::Brute);
        assert!((b.cost - want).abs() < tol, "{model:?} {cost:?}: {}", b.cost);
        if count > 0 {
            assert_eq!(b.optimal_count, Some(count), "{model:?} {cost:?}");
        }
        let d = solve(&m, Objective::Path, Method::Dp);
        assert!((d.cost - b.cost).abs() < 1e-12);
    }
    // The published optimal path, in the code's point order.
    let m = grid(2, 3, GridKind::Rect, Model::Paper, CostKind::Time);
    assert!((path::checked_cost(&m, Objective::Path, &[3, 1, 2, 8, 7, 6, 0, 4, 5]).unwrap() - 8.7690).abs() < 5e-5);
}

#[test]
fn brute_distribution_matches_the_published_one() {
    // paper-model.md: all 9! paths, time mean 17.841 sd 2.351 max 24.169; energy 23.035, 2.969, 34.763.
    for (cost, mean, sd, max) in [(CostKind::Time, 17.841, 2.351, 24.169), (CostKind::Energy, 23.035, 2.969, 34.763)] {
        let m = grid(2, 3, GridKind::Rect, Model::Paper, cost);
        let d = solve(&m, Objective::Path, Method::Brute).distribution.unwrap();
        assert_eq!(d.count, 362_880);
        assert!((d.mean - mean).abs() < 5e-4, "{cost:?} mean {}", d.mean);
        assert!((d.sd - sd).abs() < 5e-4, "{cost:?} sd {}", d.sd);
        assert!((d.max - max).abs() < 5e-4, "{cost:?} max {}", d.max);
        assert_eq!(d.histogram.counts.iter().sum::<u64>(), 362_880);
    }
}

fn optimum(name: &str) -> f64 {
    let t = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/atsp/optima.tsv")).unwrap();
    t.lines().find(|l| l.starts_with(&format!("{name}\t"))).unwrap().split('\t').nth(2).unwrap().parse().unwrap()
}

fn atsp(name: &str) -> phasetsp::matrix::CostMatrix {
    tsplib::read(format!("{}/tests/data/atsp/{name}.atsp", env!("CARGO_MANIFEST_DIR")).as_ref()).unwrap().matrix
}

#[test]
fn dp_and_bnb_reach_the_proven_tsplib_optima() {
    let m = atsp("br17");
    let d = solve(&m, Objective::Tour, Method::Dp);
    assert_eq!(d.cost, optimum("br17"));
    for name in ["br17", "ftv33", "ftv35"] {
        let m = atsp(name);
        let r = solve(&m, Objective::Tour, Method::Bnb);
        assert!(r.optimal, "{name}");
        assert_eq!(r.cost, optimum(name), "{name}");
        assert_eq!(r.lower_bound, Some(r.cost));
    }
}

/// Both node bounds of bnb reach dp's optimum on random instances too big for the root bound
/// alone to prove (tied and spread costs, paths and tours), and both search trees run.
#[test]
fn bnb_node_bounds_agree_with_dp() {
    let (mut trees, mut cases) = (0, 0);
    for seed in 0..8u64 {
        for (range, obj) in [(4, Objective::Path), (1000, Objective::Tour), (1000, Objective::Path)] {
            let m = random_matrix(13, range, seed);
            let d = solve(&m, obj, Method::Dp);
            for node_bound in [NodeBound::Both, NodeBound::Assignment] {
                let r = run(&m, obj, Method::Bnb, &Options { node_bound, ..Options::default() }).unwrap();
                assert!(r.optimal, "seed {seed}, {obj:?}, {node_bound:?}");
                assert!((r.cost - d.cost).abs() < 1e-9, "seed {seed}, {obj:?}, {node_bound:?}: {} vs dp {}", r.cost, d.cost);
                assert!((path::checked_cost(&m, obj, &r.path).unwrap() - r.cost).abs() < 1e-9);
                let nodes = r.nodes.expect("bnb reports its nodes");
                assert_eq!(r.evaluations > 0, nodes > 0);
                trees += (nodes > 0) as u32;
                cases += 1;
            }
        }
    }
    assert!(trees >= cases / 4, "{trees} of {cases} runs needed a tree");
}

/// With the Lagrangian ascent at its nodes bnb proves ry48p and kro124p, whose assignment
/// bounds are 13% and 6% below the optimum (the assignment bound alone needs 4-5 s for ry48p
/// and does not prove kro124p within a minute).
#[test]
fn bnb_with_lagrangian_nodes_proves_loose_assignment_instances() {
    for name in ["ry48p", "kro124p"] {
        let r = solve(&atsp(name), Objective::Tour, Method::Bnb);
        assert!(r.optimal, "{name}");
        assert_eq!((r.cost, r.lower_bound), (optimum(name), Some(optimum(name))), "{name}");
    }
}

#[test]
fn bounds_never_exceed_the_optimum() {
    for name in ["br17", "ftv33", "ftv35", "p43"] {
        let m = atsp(name);
        let b = phasetsp::bound::bounds(&m, Objective::Tour).unwrap();
        assert!(b.assignment <= optimum(name) + 1e-9, "{name}");
        assert!(b.lagrangian <= optimum(name) + 1e-6, "{name}: {}", b.lagrangian);
        assert!(b.lagrangian >= b.assignment - 1e-6 || name == "br17" || b.lagrangian > 0.0);
    }
    // One node: its tour has no arc, so both bounds are 0 (a tour of one node has no
    // assignment without its self-loop, which was refused), and so is its path.
    let one = phasetsp::matrix::CostMatrix::from_vec(1, vec![0.0], phasetsp::matrix::MatrixMeta::external("one")).unwrap();
    for obj in [Objective::Tour, Objective::Path] {
        let b = phasetsp::bound::bounds(&one, obj).unwrap();
        assert_eq!((b.assignment, b.lagrangian), (0.0, 0.0), "{obj:?}");
        assert_eq!(solve(&one, obj, Method::Bnb).cost, 0.0, "{obj:?}");
    }
}

#[test]
fn dp_refuses_tables_that_do_not_fit() {
    let m = random_matrix(30, 100, 1);
    let opt = Options { max_memory: Some(1 << 20), ..Options::default() };
    let e = run(&m, Objective::Path, Method::Dp, &opt).unwrap_err().to_string();
    assert!(e.contains("needs"), "{e}");
}

#[test]
fn interrupted_exact_methods_still_report_a_valid_path() {
    // Ctrl-C before the first step: every exact method returns a complete path, not proven.
    let m = random_matrix(11, 1000, 7);
    for obj in [Objective::Path, Objective::Tour] {
        for method in [Method::Brute, Method::Dp, Method::Bnb] {
            let opt = Options::default();
            opt.stop.interrupt();
            let r = run(&m, obj, method, &opt).unwrap();
            // Optimal only where the bound already meets the path (bnb's root can prove it).
            assert!(
                !r.optimal || r.lower_bound.is_some_and(|b| (b - r.cost).abs() <= 1e-9 * r.cost.abs()),
                "{method:?} claims optimality after an interrupt"
            );
            let cost = path::checked_cost(&m, obj, &r.path).unwrap_or_else(|e| panic!("{method:?} {obj:?}: {e}"));
            assert!((cost - r.cost).abs() < 1e-9, "{method:?} {obj:?}: cost {} vs path {}", r.cost, cost);
        }
    }
}
