//! Iterated local search: kick a local optimum by shuffling a short run of consecutive points,
//! repair it with the full local search started only from the touched nodes, and keep the result when it is no
//! worse (equal-cost moves let the walk drift across the large plateaus of tied costs); after a
//! long stall without a new best, the kicked tour is kept even if worse ([`Escape::Kick`]), or,
//! for runs whose start may hold them, every second stall restarts from a random order
//! ([`Escape::Restart`]).
//!
//! Stops on the deadline, on Ctrl-C, or after a fixed number of kicks (`iterations`), which
//! makes runs reproducible exactly.

use super::local::{descend, local_search, MoveSet, Neighbours, Tour};
use super::{task_rng, Options};
use phasetsp_kernels::path_cost::ArcCost;
use rand::seq::SliceRandom;
use rand::Rng;
use std::collections::VecDeque;

/// Separates this method's random streams from other methods' under one seed.
const SALT: u64 = 0x11_5EED;
/// Longest run of points a kick shuffles.
pub const KICK_SEGMENT: usize = 20;
/// Kicks without a new best, per node, after which a worse tour is accepted.
pub const STALL_PER_NODE: u64 = 20;
/// Kicks per run when neither a time limit nor a kick count is given is bounded by 1 s.
pub const DEFAULT_SECONDS: f64 = 1.0;

/// What a run does after `STALL_PER_NODE` x n kicks without a new best.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Escape {
    /// Keep one longer kick even if worse: a step out of the basin.
    Kick,
    /// Alternate: the first stall escapes by a kick, the second starts again from a uniformly
    /// random order (the best so far is kept), and so on. For runs whose start leads into a
    /// basin that kicks do not leave: on 6D N=3 time the nearest-neighbour start (703.46
    /// after local search) leads to 699.574, where the kick escape stays for 10 s and more
    /// (one thread at 10 s, seeds 1-3: 699.466 before, 698.875 with this). Restarting at
    /// every stall did better there (698.68) but missed ftv70's optimum at 1 s on one thread.
    Restart,
}

/// Improves `t` in place; returns (kicks plus local-search moves applied, stopped by the clock
/// or an interrupt rather than by the kick count).
pub fn iterate<C: ArcCost>(t: &mut Tour<'_, C>, nb: &Neighbours, opt: &Options, run: u64, escape: Escape) -> (u64, bool) {
    let mut rng = task_rng(opt.seed ^ SALT, run);
    let n = t.pos.len();
    let last = t.w.len() - 2;
    if last < 4 {
        return (0, false);
    }
    let stop =
        if opt.iterations.is_none() && opt.stop.deadline().is_none() { opt.stop.with_deadline(DEFAULT_SECONDS) } else { opt.stop.clone() };
    let max_iter = opt.iterations.unwrap_or(u64::MAX);
    let mut cur = t.clone();
    let mut best = t.clone();
    let mut queue = VecDeque::new();
    let mut queued = vec![false; n];
    let seg = KICK_SEGMENT.min(last);
    let mut moves = 0;
    let mut it = 0;
    let mut stall = 0u64;
    let mut escapes = 0u64;
    let stall_limit = STALL_PER_NODE * n as u64;
    while it < max_iter {
        if stop.done() {
            break;
        }
        it += 1;
        if escape == Escape::Restart && stall >= stall_limit && escapes % 2 == 1 {
            escapes += 1;
            stall = 0;
            t.w[1..=last].shuffle(&mut rng);
            t.reindex(0, last);
            t.cost = t.pre.fwd[last + 1];
            moves += local_search(t, nb, MoveSet::ALL, &stop);
            cur.clone_from(t);
            if t.cost < best.cost - t.eps() {
                best.clone_from(t);
            }
            continue;
        }
        // Kick: shuffle a short run of consecutive points. A segment exchange (double bridge)
        // would be undone at once by the local search, which contains that very move.
        // After a long stall the run is longer (up to three times), and the result is kept.
        let reach = if stall >= stall_limit { 3 * seg.max(3) } else { seg.max(3) };
        let len = rng.gen_range(3..=reach).min(last);
        let i = rng.gen_range(1..=last + 1 - len);
        let before: f64 = t.pre.arc[i - 1..i + len].iter().sum();
        t.w[i..i + len].shuffle(&mut rng);
        t.reindex(i, i + len - 1);
        t.cost += t.pre.arc[i - 1..i + len].iter().sum::<f64>() - before;
        for p in i - 1..=i + len {
            let x = t.w[p];
            if !queued[x as usize] {
                queued[x as usize] = true;
                queue.push_back(x);
            }
        }
        moves += descend(t, nb, MoveSet::ALL, &mut queue, &mut queued, None);
        stall += 1;
        if t.cost <= cur.cost + t.eps() || stall > stall_limit {
            // After a long stall the kicked tour is accepted anyway: a step out of the basin.
            if stall > stall_limit {
                stall = 0;
                escapes += 1;
            }
            cur.clone_from(t);
            if t.cost < best.cost - t.eps() {
                best.clone_from(t);
                stall = 0;
            }
        } else {
            t.clone_from(&cur);
        }
    }
    t.clone_from(&best);
    (moves + it, stop.done())
}

#[cfg(test)]
mod tests {
    use super::*;
    use phasetsp_kernels::path_cost::{walk_cost, Dense};
    use rand::SeedableRng;

    /// Both escapes return a valid tour, no worse than the start, whose cost is what the tour
    /// says; with a kick count the result depends only on the seed. 40 points and 6 stall
    /// periods of kicks: the restart escape runs several times.
    #[test]
    fn escapes_keep_a_valid_tour_no_worse_than_the_start() {
        let n = 40;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        let m: Vec<f64> = (0..n * n).map(|k| if k / n == k % n { 0.0 } else { rng.gen_range(1..50) as f64 }).collect();
        let c = Dense { c: &m, n };
        let nb = Neighbours::new(&c, 6);
        let order: Vec<u32> = (0..n as u32).collect();
        let opt = Options { iterations: Some(6 * STALL_PER_NODE * n as u64), ..Options::default() };
        for escape in [Escape::Kick, Escape::Restart] {
            let go = || {
                let mut t = Tour::new(&c, &order, 1e-9);
                let start = t.cost;
                iterate(&mut t, &nb, &opt, 3, escape);
                assert!(t.cost <= start + 1e-9, "{escape:?}");
                assert!((walk_cost(&c, &t.w) - t.cost).abs() < 1e-9, "{escape:?}");
                let mut seen = t.order();
                seen.sort_unstable();
                assert_eq!(seen, order, "{escape:?}");
                t.w
            };
            assert_eq!(go(), go(), "{escape:?}");
        }
    }
}
