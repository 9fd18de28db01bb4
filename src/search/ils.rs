//! Iterated local search: kick a local optimum with a random local segment exchange (a double
//! bridge that keeps orientation, so it is exact for asymmetric costs), repair it with the
//! full local search started only from the touched nodes, and keep the result when it is no
//! worse (equal-cost moves let the walk drift across the large plateaus of tied costs).
//!
//! Stops on the deadline, on Ctrl-C, or after a fixed number of kicks (`iterations`), which
//! makes runs reproducible exactly.

use super::local::{descend, MoveSet, Move, Neighbours, Tour};
use super::{task_rng, Options};
use phasetsp_kernels::path_cost::ArcCost;
use rand::Rng;
use std::collections::VecDeque;

/// Separates this method's random streams from other methods' under one seed.
const SALT: u64 = 0x11_5EED;
/// Longest segment a kick moves.
pub const KICK_SEGMENT: usize = 10;
/// Kicks per run when neither a time limit nor a kick count is given is bounded by 1 s.
pub const DEFAULT_SECONDS: f64 = 1.0;

/// Improves `t` in place; returns (local-search moves applied, stopped by the clock/interrupt).
pub fn iterate<C: ArcCost>(t: &mut Tour<'_, C>, nb: &Neighbours, opt: &Options, run: u64) -> (u64, bool) {
    let mut rng = task_rng(opt.seed ^ SALT, run);
    let n = t.pos.len();
    let last = t.w.len() - 2;
    if last < 4 {
        return (0, false);
    }
    let stop = if opt.iterations.is_none() && opt.stop.deadline().is_none() {
        opt.stop.with_deadline(DEFAULT_SECONDS)
    } else {
        opt.stop.clone()
    };
    let max_iter = opt.iterations.unwrap_or(u64::MAX);
    let mut cur = t.clone();
    let mut best = t.clone();
    let mut queue = VecDeque::new();
    let mut queued = vec![false; n];
    let mut touched = Vec::with_capacity(16);
    let seg = std::env::var("KSEG").ok().and_then(|v| v.parse().ok()).unwrap_or(KICK_SEGMENT).min(last / 3).max(1);
    let mut moves = 0;
    let mut it = 0;
    while it < max_iter {
        if stop.done() {
            break;
        }
        it += 1;
        let l1 = rng.gen_range(1..=seg);
        let l2 = rng.gen_range(1..=seg);
        if l1 + l2 > last {
            continue;
        }
        let i = rng.gen_range(0..=last - l1 - l2);
        let (j, k) = (i + l1, i + l1 + l2);
        let kick = Move::Swap { i, j, k };
        let d = t.delta(kick);
        touched.clear();
        t.apply(kick, d, &mut touched);
        for &x in &touched {
            if !queued[x as usize] {
                queued[x as usize] = true;
                queue.push_back(x);
            }
        }
        moves += descend(t, nb, MoveSet::ALL, &mut queue, &mut queued);
        if t.cost <= cur.cost + t.eps() {
            cur.clone_from(t);
            if t.cost < best.cost - t.eps() {
                best.clone_from(t);
            }
        } else {
            t.clone_from(&cur);
        }
    }
    t.clone_from(&best);
    (moves + it, it < max_iter && opt.iterations.is_some() || stop.done())
}
