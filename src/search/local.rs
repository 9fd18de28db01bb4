//! Local search: the moves' evaluations and the descent that applies them, with don't-look
//! bits (a node is looked at again only after a move touched it).
//!
//! Each move's evaluation (one file per move: [`two_opt`], [`or_opt`], [`segment_exchange`],
//! [`point_exchange`], [`three_blocks`]) returns the best improving move through one node and
//! its delta, and changes nothing ([`Tour::apply`] applies it). [`MoveSet`] says which moves a
//! search uses.

use super::neighbours::Neighbours;
use super::tour::{Move, Tour};
use super::{or_opt, point_exchange, segment_exchange, three_blocks, two_opt, Stop};
use phasetsp_kernels::path_cost::ArcCost;
use std::collections::VecDeque;

/// Which moves a local search uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoveSet {
    /// Segment reversal.
    pub two_opt: bool,
    /// Segment insertion (1-3 points, either orientation).
    pub or_opt: bool,
    /// Orientation-preserving segment exchange (3-opt "or3opt").
    pub swap: bool,
    /// Point exchange: two points change places.
    pub exchange: bool,
    /// Three-block reversal (`A X Y Z B -> A Z Y X B`, the asymmetric double bridge) with one
    /// of its two head swaps short: at most [`three_blocks::REORDER_SPAN`] positions long, or
    /// across a run of cheaper arcs next to a node's arc ([`three_blocks::evaluate`]).
    pub reorder: bool,
    /// How much the long head swap of a three-block reversal found from one of its own cuts
    /// may lose (and its arc out of the node cost more than the arc it replaces), for a short
    /// partner beside its far cut to make up: part (2) of [`three_blocks::evaluate`]. 0 in the
    /// constants; ILS sets it to the largest short swap gain in its walk ([`crate::search::ils`]).
    pub reorder_slack: f64,
    /// Evaluate the reversal at a node only where the exchanges (segment, and point where on)
    /// find no improving move there. The node is looked at again after the move it gets, so a
    /// local optimum still admits no reversal; the repair takes the cheaper moves first and skips
    /// the reversal's search for them (the costliest: 56% of ILS's time on 6D N=3 time). Set
    /// on plateau instances ([`MoveSet::PLATEAU`]): there kicks are 15% faster and, at 1 s (2
    /// threads, interleaved seed by seed with the build before), 222 of 256 seeds (1665-1920)
    /// reach 697.957 against 183, and 212 against 176 (seeds 1409-1664).
    ///
    /// Within the reversal's search the same rule puts its short head swaps first: the long
    /// swaps through the node (part (2) of [`three_blocks::evaluate`]) are searched only where
    /// the short swaps through it (part (1)) find no improving reversal. Kicks are about 5% faster, and
    /// at 1 s (6D N=3 time, 2 threads, interleaved seed by seed with the build before) 756 of
    /// 896 seeds (2329-2968 and 3225-3480) reach 697.957 against 714.
    pub reorder_last: bool,
}

impl MoveSet {
    /// Whether some move reverses a segment (and so needs the prefix sums).
    pub fn reverses(&self) -> bool {
        self.two_opt || self.or_opt
    }
    /// No move: the base of the others, each naming the moves it turns on.
    pub const NONE: MoveSet =
        MoveSet { two_opt: false, or_opt: false, swap: false, exchange: false, reorder: false, reorder_slack: 0.0, reorder_last: false };
    /// Every move.
    pub const ALL: MoveSet = MoveSet { two_opt: true, or_opt: true, swap: true, exchange: true, reorder: true, ..MoveSet::NONE };
    /// ILS's moves on plateau instances: segment exchange and the three-block reversal, no point
    /// exchange, Or-opt or 2-opt. Without the point exchange kicks are about 20% faster, and on
    /// 6D N=3 time the time to 697.957 (3 s limit, 2 threads, the two taking turns seed by
    /// seed) fell by 0.071 s (standard error 0.020, seeds 9001-9256) and 0.060 s (0.015, seeds
    /// 9301-9684), about 14%; at 10 s (seeds 1-8) 697.584 against 697.562, within the noise;
    /// `perf/runs/2026-12-24-vm-ttt-5`. Or-opt's unreversed
    /// insertions are segment exchanges (found from the exchange's cuts) and took 43% of the
    /// evaluation time: without it ILS makes about twice the kicks per second (6D N=3 time, 2
    /// threads, seeds 1-48: 698.67 at 1 s against 698.83). Reversals rarely pay where the
    /// reversed arcs cost differently (phase space: a reversed trajectory runs with negated
    /// velocities), and without them the tour keeps no prefix sums ([`Tour::arcs_only`]):
    /// seeds 1-40 at 1 s, 698.51 against 698.74 with 2-opt; seeds 1-8 at 10 s, 697.97 against
    /// 698.03. Not everywhere: on 6D N=4 time at 10 s Or-opt's reversed insertions count
    /// (seeds 1-4: 2946.54, 2946.05, 2946.40, 2946.54 without it, against 2946.05, 2946.05,
    /// 2946.10, 2946.05), while TSPLIB instances and 6D N=3 energy stay optimal at 1 s either way.
    /// The reversal comes last at each node ([`MoveSet::reorder_last`]); on 6D N=4 time (no
    /// plateau instance: all moves) that was worse at 1 s (seeds 1-4: 2946.68 against 2946.19).
    pub const PLATEAU: MoveSet = MoveSet { swap: true, reorder: true, reorder_last: true, ..MoveSet::NONE };
}

/// Queues the nodes of `xs` not queued yet (don't-look bits off).
pub fn enqueue(queue: &mut VecDeque<u32>, queued: &mut [bool], xs: &[u32]) {
    for &x in xs {
        if !queued[x as usize] {
            queued[x as usize] = true;
            queue.push_back(x);
        }
    }
}

/// Local search from the nodes in `queue` (don't-look bits: a node is re-examined only after
/// a move touched it). Returns the number of improving moves applied.
pub fn descend<C: ArcCost>(
    t: &mut Tour<'_, C>,
    nb: &Neighbours,
    moves: MoveSet,
    queue: &mut VecDeque<u32>,
    queued: &mut [bool],
    stop: Option<&Stop>,
) -> u64 {
    let mut applied = 0;
    let mut touched = Vec::with_capacity(8);
    let mut popped = 0u64;
    while let Some(a) = queue.pop_front() {
        popped += 1;
        if popped.is_multiple_of(1024) && stop.is_some_and(Stop::done) {
            // Stopped mid-descent: the tour is valid, only not yet a local optimum.
            for x in queue.drain(..) {
                queued[x as usize] = false;
            }
            queued[a as usize] = false;
            break;
        }
        queued[a as usize] = false;
        let mut best: Option<(f64, Move)> = None;
        let mut consider = |cand: Option<(f64, Move)>| {
            if let Some((g, m)) = cand {
                if best.is_none_or(|(b, _)| g < b) {
                    best = Some((g, m));
                }
            }
        };
        if moves.or_opt {
            consider(or_opt::evaluate(t, a, nb));
        }
        if moves.two_opt {
            consider(two_opt::evaluate(t, a, nb.out(a)));
        }
        let swap = if moves.swap { segment_exchange::evaluate(t, a, nb) } else { None };
        let exchange = if moves.exchange { point_exchange::evaluate(t, a, nb) } else { None };
        let exchanged = swap.is_some() || exchange.is_some();
        consider(swap);
        consider(exchange);
        if moves.reorder && !(moves.reorder_last && exchanged) {
            consider(three_blocks::evaluate(t, a, nb, three_blocks::REORDER_SPAN, moves.reorder_slack, moves.reorder_last));
        }
        if let Some((g, m)) = best {
            touched.clear();
            t.apply(m, g, &mut touched);
            touched.push(a);
            enqueue(queue, queued, &touched);
            applied += 1;
        }
    }
    applied
}

/// Full local search from scratch (every node queued); `stop` interrupts it.
pub fn local_search<C: ArcCost>(t: &mut Tour<'_, C>, nb: &Neighbours, moves: MoveSet, stop: &Stop) -> u64 {
    let n = t.pos.len();
    let mut queue: VecDeque<u32> = t.w[..n].iter().copied().collect();
    let mut queued = vec![true; n];
    descend(t, nb, moves, &mut queue, &mut queued, Some(stop))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::testing::{int_matrix, pruned_lists};
    use phasetsp_kernels::path_cost::{walk_cost, Dense};
    use rand::seq::SliceRandom;
    use rand::SeedableRng;

    /// A tour without prefix sums takes the same moves to the same local optimum as one with
    /// them (the exchanges read only the arcs), and its tracked cost and arcs stay exact.
    #[test]
    fn tours_without_sums_search_alike() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(6);
        let n = 40;
        for _ in 0..10 {
            let m = int_matrix(n, 10, &mut rng);
            let c = Dense { c: &m, n };
            let nb = Neighbours::new(&c, 8);
            let mut order: Vec<u32> = (0..n as u32).collect();
            order.shuffle(&mut rng);
            let mut full = Tour::new(&c, &order, 1e-9);
            let mut lean = Tour::arcs_only(&c, &order, 1e-9);
            assert!(!MoveSet::PLATEAU.reverses() && !lean.pre.has_sums());
            let a = local_search(&mut full, &nb, MoveSet::PLATEAU, &Stop::new());
            let b = local_search(&mut lean, &nb, MoveSet::PLATEAU, &Stop::new());
            assert!(a > 0);
            assert_eq!((a, &full.w, full.cost), (b, &lean.w, lean.cost));
            assert_eq!(lean.pre.arc, full.pre.arc);
            assert!((lean.cost - walk_cost(&c, &lean.w)).abs() < 1e-9);
            for (p, &v) in lean.w[..n].iter().enumerate() {
                assert_eq!(lean.pos[v as usize] as usize, p);
            }
        }
    }

    /// Taking the reversal last at each node still ends at a local optimum of every move: once
    /// a pass applies nothing, no node admits an improving exchange or reversal. Without the
    /// reversal's look after a fruitless exchange search this would fail (the walks below keep
    /// improving reversals at the exchanges' optima).
    #[test]
    fn reversals_taken_last_still_end_at_a_local_optimum() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(37);
        let n = 30;
        let (mut reversals, mut kept) = (0, 0);
        for round in 0..30 {
            let m = int_matrix(n, 20, &mut rng);
            let c = Dense { c: &m, n };
            let nb = pruned_lists(&c).by_cost();
            let mut order: Vec<u32> = (0..n as u32).collect();
            order.shuffle(&mut rng);
            let mut t = Tour::arcs_only(&c, &order, 1e-9);
            // With and without the point exchange (ILS's plateau moves leave it out).
            let base = MoveSet { exchange: round % 4 < 2, ..MoveSet::PLATEAU };
            let exchanges = MoveSet { reorder: false, ..base };
            while local_search(&mut t, &nb, exchanges, &Stop::new()) > 0 {}
            let mut u = t.clone();
            // Reversals left at the exchanges' optimum: the moves the rule must still find.
            reversals +=
                (0..n as u32).filter(|&a| three_blocks::evaluate(&u, a, &nb, three_blocks::REORDER_SPAN, 0.0, false).is_some()).count();
            let moves = MoveSet { reorder_slack: [0.0, 2.0][round % 2], ..base };
            assert!(moves.reorder_last);
            while local_search(&mut u, &nb, moves, &Stop::new()) > 0 {}
            for a in 0..n as u32 {
                assert!(
                    segment_exchange::evaluate(&u, a, &nb).is_none() && !(moves.exchange && point_exchange::evaluate(&u, a, &nb).is_some()),
                    "round {round}, node {a}"
                );
                assert!(
                    three_blocks::evaluate(&u, a, &nb, three_blocks::REORDER_SPAN, moves.reorder_slack, false).is_none(),
                    "round {round}, node {a}"
                );
            }
            kept += (u.cost < t.cost - 1e-9) as u32;
        }
        assert!(reversals > 8 && kept > 3, "{reversals} reversals left, {kept} walks improved");
    }

    /// With complete candidate lists, the gain-pruned segment exchange leaves no improving
    /// exchange anywhere: the pruning loses no move (one of its three cases finds each one).
    /// Integer costs 1-9 make ties, where a partial gain of exactly 0 is pruned.
    #[test]
    fn pruned_exchanges_miss_no_improving_exchange() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let n = 24;
        for _ in 0..20 {
            let m = int_matrix(n, 10, &mut rng);
            let c = Dense { c: &m, n };
            let nb = Neighbours::new(&c, n - 1).with_prune(true);
            let mut order: Vec<u32> = (0..n as u32).collect();
            order.shuffle(&mut rng);
            let mut t = Tour::new(&c, &order, 1e-9);
            // Don't-look bits can leave a move that a later move made improving at a node not
            // re-examined, so search again from every node until a pass finds nothing.
            while local_search(&mut t, &nb, MoveSet { swap: true, exchange: true, ..MoveSet::NONE }, &Stop::new()) > 0 {}
            let last = t.w.len() - 2;
            for i in 0..last {
                for j in i + 1..last {
                    for k in j + 1..=last {
                        let d = t.delta(Move::Swap { i, j, k });
                        assert!(d >= -1e-9, "improving exchange ({i}, {j}, {k}) left: {d}");
                    }
                }
            }
        }
    }
}
