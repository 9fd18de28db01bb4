//! Iterated local search: kick a local optimum, repair it with the full local search started
//! only from the touched nodes, and keep the result when it is no worse (equal-cost moves let
//! the walk drift across the large plateaus of tied costs). Half the kicks shuffle a short run
//! of consecutive points; the other half reverse the order of three blocks of the walk (or
//! exchange two) cut only at *bad* arcs (arcs whose head is not among the tail's `GOOD_ARCS`
//! best candidates), which moves whole stretches of good arcs at once and keeps them intact.
//! On plateau instances a kicked walk a little worse than the current one (by less than half
//! the gap between the two cheapest arc costs) is also kept, three times in five
//! ([`Acceptance::uphill`]): a sideways step between the plateau's levels, which is how walks
//! leave the levels where they wait longest. After a long stall without a new best, the kicked
//! tour is kept even if worse ([`Escape::Kick`]), or, for runs whose start may hold them,
//! every second stall restarts from a random order ([`Escape::Restart`]). Every
//! [`SLACK_EVERY`] kicks the run sets the three-block reversal's slack
//! ([`MoveSet::reorder_slack`]) to the largest short head swap gain in its walk, so that the
//! repair finds such reversals from either end.
//!
//! Stops on the deadline, on Ctrl-C, after a fixed number of kicks (`iterations`), or once
//! its kicks and moves, each counted as a look at every node of the walk, reach an evaluation
//! budget (`evaluations`, in arc lookups); the last two make runs reproducible exactly.

use super::local::{descend, enqueue, local_search, MoveSet};
use super::neighbours::Neighbours;
use super::three_blocks::REORDER_SPAN;
use super::tour::{Move, Tour};
use super::{task_rng, Options};
use phasetsp_kernels::delta::max_short_head_swap_gain;
use phasetsp_kernels::path_cost::ArcCost;
use rand::seq::SliceRandom;
use rand::Rng;
use std::collections::VecDeque;

/// Separates this method's random streams from other methods' under one seed.
const SALT: u64 = 0x11_5EED;
/// Longest run of points a kick shuffles.
pub const KICK_SEGMENT: usize = 20;
/// One kick in this many (outside stalls) is a block exchange at bad arcs. On 6D N=3 time at
/// 1 s (2 threads, seeds 1-32) it lowers the mean best from 699.14 to 698.83 (two kicks in
/// three: 698.85); at 10 s (seeds 1-6) both give 698.31-698.32.
pub const BLOCK_KICK_EVERY: u32 = 2;
/// Runs between bad arcs in each of the two exchanged blocks, at most (chosen uniformly).
pub const BLOCK_RUNS: usize = 8;
/// An arc `a -> b` is bad when `b` is not among the first this many of `a`'s out-candidates.
/// On 6D N=3 time those are the arcs of 1.30 and more, the joins between the stretches of
/// 0.79 and 1.0 (3 and 8 candidates: 698.91 and 698.96 at 1 s, seeds 1-16, against 698.88).
pub const GOOD_ARCS: usize = 5;
/// Kicks without a new best, per node, after which a worse tour is accepted.
pub const STALL_PER_NODE: u64 = 20;
/// The same on plateau instances (few distinct costs), where the walk keeps drifting across
/// tours of equal cost while it finds no new best, so a stall says less. 6D N=3 time at 10 s,
/// 2 threads, seeds 1-12: 698.165 against 698.323 with 20. Raised from 40 once kicks got
/// cheaper (no 2-opt there): time to 697.957 on seeds 1-24, 40 s limit, median 6.1-6.9 s
/// (every seed reached it) against 7.4-9.4 s with 40; 80 and 160 did about as well as 120 but
/// each left one seed short. Not everywhere: with 40 rather than 20, ftv70 missed its optimum
/// at 1 s on one thread (1954); ftv70 is no plateau instance.
pub const PLATEAU_STALL_PER_NODE: u64 = 120;
/// Kicks between two refreshes of the reversal's slack ([`MoveSet::reorder_slack`]): the
/// largest short swap gain in the walk, found by one pass over it (n x `REORDER_SPAN` head
/// swaps), changes slowly as the walk drifts.
pub const SLACK_EVERY: u64 = 256;
/// Kicks per run when neither a time limit nor a kick count is given is bounded by 1 s.
pub const DEFAULT_SECONDS: f64 = 1.0;

/// On plateau instances, the chance that a kicked walk a little worse than the current one
/// (by less than [`Acceptance::uphill`]) is kept all the same (drawn only for such walks).
/// On 6D N=3 time, by time to 697.957 (3 s limit, 2 threads, settings taking turns seed by
/// seed): with `uphill` at half the gap the time falls as this rises to about 60% (100%:
/// about as good), and 60% took 0.334 s by mean against 0.432 s for the rule before (3/4 of
/// the gap, 5%; seeds 4001-4512); at 1 s 510 of 512 fresh seeds reached the target against
/// 493. perf/ils.md, "Sideways steps, narrower and more often"; `perf/runs/2026-12-24-vm-ttt-4`.
pub const UPHILL_P: f64 = 0.6;
/// [`Acceptance::uphill`] on plateau instances, as a share of the gap between the two
/// cheapest distinct arc costs: a walk worse by less than that gap has traded arcs among the
/// cost levels without giving up a cheapest arc for the next one outright. On 6D N=3 time
/// the gap is 0.2087 (1.0 - 0.7913) and `uphill` 0.104: it admits the step of 0.094, one
/// more join (1.30) and one more cheap arc (0.79) in place of two of 1.0, and not that of
/// 0.115, one join and two cheap arcs fewer, which 3/4 of the gap (0.157) admitted as well.
/// At 0.4 (0.083, without the 0.094 step) the time to the target was 33% longer than at
/// half the gap (probability 20%, seeds 3001-3384); past the gap (0.22) walks drift away
/// from the trap rather than out of it (0.15 escapes per second at 10%, against 0.62-0.73
/// with no rule; perf/ils.md, "Sideways steps").
pub const UPHILL_GAP: f64 = 0.5;

/// Which kicked walks a run keeps, and what it does when it stalls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Acceptance {
    /// What to do after `stall_per_node` x n kicks without a new best.
    pub escape: Escape,
    /// Kicks without a new best, per node, before the escape.
    pub stall_per_node: u64,
    /// A kicked walk worse than the current one by less than this is kept with probability
    /// [`UPHILL_P`]; 0: only walks no worse are kept (outside the escape).
    pub uphill: f64,
}

impl Acceptance {
    /// Walks no worse than the current one, `escape` after `stall_per_node` x n kicks.
    pub fn new(escape: Escape, stall_per_node: u64) -> Acceptance {
        Acceptance { escape, stall_per_node, uphill: 0.0 }
    }
}

/// What a run does after `stall_per_node` x n kicks without a new best.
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

/// Improves `t` in place with local search by `moves` after every kick, keeping kicked walks
/// and escaping stalls as `acc` says; returns (kicks plus local-search moves applied, stopped
/// by the clock or an interrupt rather than by the kick count).
pub fn iterate<C: ArcCost>(
    t: &mut Tour<'_, C>,
    nb: &Neighbours,
    opt: &Options,
    run: u64,
    acc: Acceptance,
    mut moves: MoveSet,
) -> (u64, bool) {
    let Acceptance { escape, stall_per_node, uphill } = acc;
    let mut rng = task_rng(opt.seed ^ SALT, run);
    let n = t.pos.len();
    let last = t.w.len() - 2;
    if last < 4 {
        return (0, false);
    }
    let bounded = opt.iterations.is_some() || opt.evaluations.is_some() || opt.stop.deadline().is_some();
    let stop = if bounded { opt.stop.clone() } else { opt.stop.with_deadline(DEFAULT_SECONDS) };
    let max_iter = opt.iterations.unwrap_or(u64::MAX);
    // An evaluation budget in arc lookups: a kick or a move looks at every node of the walk.
    let max_evals = opt.evaluations.map_or(u64::MAX, |e| e / n as u64);
    let target = opt.target.unwrap_or(f64::NEG_INFINITY);
    let mut cur = t.clone();
    let mut best = t.clone();
    let mut queue = VecDeque::new();
    let mut queued = vec![false; n];
    let mut touched = Vec::with_capacity(3 * KICK_SEGMENT + 2);
    let seg = KICK_SEGMENT.min(last);
    let mut applied = 0;
    let mut it = 0;
    let mut stall = 0u64;
    let mut escapes = 0u64;
    let stall_limit = stall_per_node * n as u64;
    loop {
        // At the target every run of this search stops (the stop's goal flag is theirs).
        if best.cost <= target + t.eps() {
            stop.reach_goal();
        }
        if it >= max_iter || applied + it >= max_evals || stop.done() {
            break;
        }
        it += 1;
        if escape == Escape::Restart && stall >= stall_limit && escapes % 2 == 1 {
            escapes += 1;
            stall = 0;
            t.w[1..=last].shuffle(&mut rng);
            t.reindex(0, last);
            t.cost = t.pre.total();
            applied += local_search(t, nb, moves, &stop);
            cur.clone_from(t);
            if t.cost < best.cost - t.eps() {
                best.clone_from(t);
            }
            continue;
        }
        if moves.reorder && it % SLACK_EVERY == 1 {
            moves.reorder_slack = max_short_head_swap_gain(t.c, &t.w, &t.pre, REORDER_SPAN) + t.eps();
        }
        touched.clear();
        // `t` equals `cur` here; what the kick and its repair change is copied one way or the
        // other afterwards.
        t.mark_clean();
        if stall >= stall_limit || rng.gen_range(0..BLOCK_KICK_EVERY) != 0 || !exchange_blocks(t, nb, &mut rng, &mut touched) {
            shuffle_run(t, seg, stall >= stall_limit, &mut rng, &mut touched);
        }
        enqueue(&mut queue, &mut queued, &touched);
        applied += descend(t, nb, moves, &mut queue, &mut queued, None);
        stall += 1;
        // A walk a little worse is drawn for only when it is one, so that with `uphill` 0 the
        // random stream is what it was without the rule.
        if t.cost <= cur.cost + t.eps() || stall > stall_limit || (t.cost < cur.cost + uphill && rng.gen_bool(UPHILL_P)) {
            // After a long stall the kicked tour is accepted anyway: a step out of the basin.
            if stall > stall_limit {
                stall = 0;
                escapes += 1;
            }
            if let Some((lo, hi)) = t.changed() {
                cur.copy_changed_from(t, lo, hi);
            }
            if t.cost < best.cost - t.eps() {
                best.clone_from(t);
                stall = 0;
            }
        } else if let Some((lo, hi)) = t.changed() {
            t.copy_changed_from(&cur, lo, hi);
        }
    }
    t.clone_from(&best);
    (applied + it, stop.done())
}

/// Kick: shuffles a run of 3 to `seg` consecutive points (three times as long after a stall);
/// pushes the run and its two neighbours onto `touched`. A segment exchange anywhere (double
/// bridge) would be undone at once by the local search, which contains that very move.
fn shuffle_run<C: ArcCost>(t: &mut Tour<'_, C>, seg: usize, stalled: bool, rng: &mut impl Rng, touched: &mut Vec<u32>) {
    let last = t.w.len() - 2;
    let reach = if stalled { 3 * seg.max(3) } else { seg.max(3) };
    let len = rng.gen_range(3..=reach).min(last);
    let i = rng.gen_range(1..=last + 1 - len);
    let before: f64 = t.pre.arc[i - 1..i + len].iter().sum();
    t.w[i..i + len].shuffle(rng);
    t.reindex(i, i + len - 1);
    t.cost += t.pre.arc[i - 1..i + len].iter().sum::<f64>() - before;
    touched.extend_from_slice(&t.w[i - 1..=i + len]);
}

/// Whether the arc leaving position `p` is bad (see `GOOD_ARCS`).
fn is_bad<C: ArcCost>(t: &Tour<'_, C>, nb: &Neighbours, p: usize) -> bool {
    let cand = nb.out(t.w[p]);
    !cand[..GOOD_ARCS.min(cand.len())].contains(&t.w[p + 1])
}

/// Kick: from a random position, takes the next bad arcs, enough for two blocks of 1 to
/// `BLOCK_RUNS` runs each, cuts that stretch at two more of them (drawn independently) and
/// reverses the order of the three blocks (`A X Y Z B -> A Z Y X B`, orientation kept); where
/// the two draws coincide, it exchanges the two blocks (`A X Y B -> A Y X B`). Every arc inside
/// a block stays. On 6D N=3 time at 1 s (2 threads, seeds 1-72) 698.355 against 698.441 with
/// two blocks only. Pushes the eight (six) cut ends onto `touched`; false (nothing changed)
/// when the walk has too few bad arcs after the position.
fn exchange_blocks<C: ArcCost>(t: &mut Tour<'_, C>, nb: &Neighbours, rng: &mut impl Rng, touched: &mut Vec<u32>) -> bool {
    let last = t.w.len() - 2;
    let want = 1 + rng.gen_range(1..=BLOCK_RUNS) + rng.gen_range(1..=BLOCK_RUNS);
    // On the stack: this runs on every second kick.
    let mut cuts = [0usize; 1 + 2 * BLOCK_RUNS];
    let (mut found, mut p) = (0, rng.gen_range(0..last));
    while p < last && found < want {
        if is_bad(t, nb, p) {
            cuts[found] = p;
            found += 1;
        }
        p += 1;
    }
    if found < want {
        return false;
    }
    let (i, k) = (cuts[0], cuts[want - 1]);
    let (j, j2) = {
        let (a, b) = (cuts[rng.gen_range(1..want - 1)], cuts[rng.gen_range(1..want - 1)]);
        (a.min(b), a.max(b))
    };
    let m = if j < j2 {
        // Three blocks X Y Z -> Z Y X: all four cut arcs change, so no single exchange of the
        // repair undoes it (it undoes 92% of two-block exchanges, restoring the very walk).
        Move::Reorder { i, j, k: j2, l: k }
    } else {
        Move::Swap { i, j, k }
    };
    let d = t.delta(m);
    t.apply(m, d, touched);
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use phasetsp_kernels::path_cost::{walk_cost, Dense};
    use rand::SeedableRng;

    /// An `n x n` matrix of random integer costs 1-49, zero diagonal.
    fn random_matrix(n: usize, rng: &mut impl Rng) -> Vec<f64> {
        (0..n * n).map(|k| if k / n == k % n { 0.0 } else { rng.gen_range(1..50) as f64 }).collect()
    }

    /// Both escapes return a valid tour, no worse than the start, whose cost is what the tour
    /// says; with a kick count the result depends only on the seed. 40 points and 6 stall
    /// periods of kicks: the restart escape runs several times.
    #[test]
    fn escapes_keep_a_valid_tour_no_worse_than_the_start() {
        let n = 40;
        let m = random_matrix(n, &mut rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7));
        let c = Dense { c: &m, n };
        let nb = Neighbours::new(&c, 6);
        let order: Vec<u32> = (0..n as u32).collect();
        let opt = Options { iterations: Some(6 * STALL_PER_NODE * n as u64), ..Options::default() };
        for escape in [Escape::Kick, Escape::Restart] {
            let go = || {
                let mut t = Tour::new(&c, &order, 1e-9);
                let start = t.cost;
                iterate(&mut t, &nb, &opt, 3, Acceptance::new(escape, STALL_PER_NODE), MoveSet::ALL);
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

    /// The uphill rule keeps only walks worse by less than `uphill`: on integer costs, where
    /// walks differ by 1 or more, an `uphill` of 0.5 finds no such walk and leaves the run as
    /// it was (the random stream included), while 1.5 keeps some walks one unit worse, so the
    /// run differs. Either way the result is a valid tour, no worse than the start, the same
    /// for the same seed.
    #[test]
    fn uphill_walks_are_kept_only_below_the_threshold() {
        let n = 50;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(13);
        let m: Vec<f64> = (0..n * n).map(|k| if k / n == k % n { 0.0 } else { rng.gen_range(1..10) as f64 }).collect();
        let c = Dense { c: &m, n };
        let nb = Neighbours::new(&c, 6);
        let order: Vec<u32> = (0..n as u32).collect();
        let opt = Options { iterations: Some(4000), ..Options::default() };
        let go = |uphill: f64| {
            let mut t = Tour::arcs_only(&c, &order, 1e-9);
            let start = t.cost;
            let acc = Acceptance { uphill, ..Acceptance::new(Escape::Kick, PLATEAU_STALL_PER_NODE) };
            let (work, _) = iterate(&mut t, &nb, &opt, 1, acc, MoveSet::PLATEAU);
            assert!(t.cost <= start + 1e-9 && (walk_cost(&c, &t.w) - t.cost).abs() < 1e-9);
            let mut seen = t.order();
            seen.sort_unstable();
            assert_eq!(seen, order);
            (t.w, work)
        };
        let plain = go(0.0);
        assert_eq!(go(0.5), plain, "no walk is less than 1 worse");
        let uphill = go(1.5);
        assert_eq!(go(1.5), uphill, "not repeatable");
        assert_ne!(uphill, plain, "no walk one unit worse was kept");
    }

    /// A block kick cuts only bad arcs, keeps every other arc of the walk, changes the cost by
    /// what it says (on tours with and without prefix sums, whose arcs stay exact too), and
    /// reverses three blocks (four arcs cut, eight ends touched) or exchanges two (three, six).
    #[test]
    fn block_exchange_cuts_only_bad_arcs() {
        let n = 60;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
        let m = random_matrix(n, &mut rng);
        let c = Dense { c: &m, n };
        let nb = Neighbours::new(&c, 8);
        let mut order: Vec<u32> = (0..n as u32).collect();
        let (mut done, mut three) = (0, 0);
        for round in 0..400 {
            order.shuffle(&mut rng);
            let mut t = if round % 2 == 0 { Tour::new(&c, &order, 1e-9) } else { Tour::arcs_only(&c, &order, 1e-9) };
            let arcs = |t: &Tour<'_, Dense<'_>>| -> Vec<(u32, u32)> { t.w.windows(2).map(|a| (a[0], a[1])).collect() };
            let (old, old_w) = (arcs(&t), t.w.clone());
            let mut touched = Vec::new();
            if !exchange_blocks(&mut t, &nb, &mut rng, &mut touched) {
                assert_eq!(t.w, old_w);
                continue;
            }
            done += 1;
            assert!((walk_cost(&c, &t.w) - t.cost).abs() < 1e-9);
            let fresh = if round % 2 == 0 { Tour::new(&c, &t.order(), 1e-9) } else { Tour::arcs_only(&c, &t.order(), 1e-9) };
            assert_eq!(t.pre.arc, fresh.pre.arc, "arc costs after the kick");
            let new = arcs(&t);
            let removed: Vec<_> = old.iter().filter(|a| !new.contains(a)).collect();
            let bad = |&&(a, b): &&(u32, u32)| !nb.out(a)[..GOOD_ARCS].contains(&b);
            assert!(removed.iter().all(bad), "cut a good arc");
            match touched.len() {
                8 => {
                    assert_eq!(removed.len(), 4);
                    three += 1;
                }
                6 => assert_eq!(removed.len(), 3),
                k => panic!("{k} ends touched"),
            }
        }
        assert!(three > 50 && done - three > 20, "{three} of {done} kicks reversed three blocks");
    }
}
