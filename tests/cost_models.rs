//! The exact model against dense sampling and numerical integration; both models against the
//! reference values of paper-model.md.

use phasetsp::cost::{CostKind, CostSpec, Model};
use phasetsp::matrix::build::{build, build_both};
use phasetsp::matrix::stats::stats;
use phasetsp::space::{GridKind, Points};
use phasetsp_kernels::trajectory::{exact_energy, exact_min_time, max_end_accel, paper_time, PaperSchedule};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn spec(model: Model, cost: CostKind) -> CostSpec {
    CostSpec::new(model, cost, 2.0).unwrap()
}

fn mean_offdiag(dim: usize, n: usize, model: Model, cost: CostKind) -> f64 {
    let p = Points::grid(dim, n, GridKind::Rect, 0, None).unwrap();
    stats(&build(&p, &spec(model, cost), None).unwrap(), 0).mean
}

/// Independent reference: the smallest feasible T found by scanning T on a fine log grid from
/// below, then bisecting the first infeasible->feasible transition.
fn scan_min_time(p: &[f64], q: &[f64], k: usize, amax: f64) -> f64 {
    let ok = |t: f64| max_end_accel(p, q, k, t) <= amax * (1.0 + 1e-13);
    let mut t = 1e-4;
    let mut prev = t;
    while !ok(t) {
        prev = t;
        t *= 1.0005;
        assert!(t < 1e4);
    }
    let (mut lo, mut hi) = (prev, t);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            hi = mid
        } else {
            lo = mid
        }
    }
    hi
}

#[test]
fn exact_time_matches_dense_scan_on_random_pairs() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let mut non_interval = 0;
    for case in 0..3000 {
        let k = [1, 2, 3][case % 3];
        let p: Vec<f64> = (0..2 * k).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let mut q: Vec<f64> = (0..2 * k).map(|_| rng.gen_range(-1.0..1.0)).collect();
        if case % 5 == 0 {
            // Short hops at speed make gaps in the feasible set.
            for a in 0..k {
                q[a] = p[a] + rng.gen_range(-0.15..0.15);
                q[k + a] = p[k + a] + rng.gen_range(-0.1..0.1);
            }
        }
        let t = exact_min_time(&p, &q, k, 2.0);
        let s = scan_min_time(&p, &q, k, 2.0);
        // The scan's step may jump over a window narrower than 0.05%; accept only when the
        // closed form is feasible and not larger than the scan's answer.
        assert!(max_end_accel(&p, &q, k, t) <= 2.0 * (1.0 + 1e-9), "case {case}: infeasible");
        assert!(t <= s * (1.0 + 1e-9), "case {case}: closed form {t} > scan {s}");
        assert!((t - s).abs() <= 1e-7 * s || t < s, "case {case}");
        if t < s * (1.0 - 1e-6) {
            non_interval += 1;
        }
        // Nothing feasible below t: sample densely below.
        for i in 1..200 {
            let tt = t * i as f64 / 200.0;
            assert!(max_end_accel(&p, &q, k, tt) > 2.0 * (1.0 - 1e-12), "case {case}: {tt} < {t} feasible");
        }
    }
    assert!(non_interval < 30, "{non_interval}");
}

#[test]
fn non_interval_example_from_the_model_notes() {
    let (p, q) = ([0.0, 1.0], [0.1, 1.0]);
    let t = exact_min_time(&p, &q, 1, 2.0);
    assert!((t - 0.0969).abs() < 1e-4);
    // Infeasible inside the gap (0.1036, 2.896), feasible again above it.
    assert!(max_end_accel(&p, &q, 1, 0.5) > 2.0);
    assert!(max_end_accel(&p, &q, 1, 0.1) <= 2.0);
    assert!(max_end_accel(&p, &q, 1, 2.9) <= 2.0);
    // The published schedule steps over the narrow window (2.912 in 2D).
    let pt = paper_time(&p, &q, 1, 2.0, PaperSchedule::TWO_D);
    assert!((pt - 2.912).abs() < 1e-3, "{pt}");
}

#[test]
fn exact_energy_matches_numerical_integration() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    for _ in 0..500 {
        let k = rng.gen_range(1..=3);
        let p: Vec<f64> = (0..2 * k).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let q: Vec<f64> = (0..2 * k).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let t = exact_min_time(&p, &q, k, 2.0);
        let e = exact_energy(&p, &q, k, t);
        // Simpson's rule on a(t) = 2 a2 + 6 a3 t, from the boundary conditions directly.
        let steps = 2000;
        let h = t / steps as f64;
        let mut num = 0.0;
        for a in 0..k {
            let (dx, vi, vj) = (q[a] - p[a], p[k + a], q[k + a]);
            let a2 = (3.0 * dx - (2.0 * vi + vj) * t) / (t * t);
            let a3 = ((vi + vj) * t - 2.0 * dx) / (t * t * t);
            let f = |s: f64| (2.0 * a2 + 6.0 * a3 * s).powi(2);
            let mut acc = f(0.0) + f(t);
            for i in 1..steps {
                acc += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            num += acc * h / 3.0;
        }
        assert!((e - num).abs() <= 1e-9 * num.max(1.0), "{e} vs {num}");
    }
}

#[test]
fn exact_reference_values() {
    assert!((mean_offdiag(2, 3, Model::Exact, CostKind::Time) - 2.2093615).abs() < 5e-7);
    assert!((mean_offdiag(2, 3, Model::Exact, CostKind::Energy) - 2.7445963).abs() < 5e-7);
    let p = Points::grid(6, 3, GridKind::Rect, 0, None).unwrap();
    let (t, e) = build_both(&p, &spec(Model::Exact, CostKind::Time), None).unwrap();
    assert!((stats(&t, 0).mean - 3.0260957).abs() < 5e-7);
    assert!((stats(&e, 0).mean - 6.3465602).abs() < 5e-7);
}

#[test]
fn paper_reference_values() {
    assert!((mean_offdiag(6, 3, Model::Paper, CostKind::Time) - 3.0843241).abs() < 5e-7);
    assert!((mean_offdiag(6, 3, Model::Paper, CostKind::Energy) - 12.9279840).abs() < 5e-7);
}

#[test]
fn paper_durations_never_go_below_the_floor() {
    let p = Points::grid(6, 3, GridKind::Rect, 0, None).unwrap();
    let m = build(&p, &spec(Model::Paper, CostKind::Time), None).unwrap();
    let s = stats(&m, 0);
    assert!(s.min >= 1.35 - 1e-12);
}
