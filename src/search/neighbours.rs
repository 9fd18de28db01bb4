//! Candidate lists: the out- and in-neighbours of every node that the moves of a local search
//! try, each with its arc's cost beside it.
//!
//! Built in one pass over the rows of the matrix (parallel over row blocks, the same lists on
//! any thread count), by plain cost ([`Neighbours::new`]), by the assignment problem's reduced
//! costs ([`Neighbours::reduced`]), or completed by ties ([`Neighbours::tied`]); lists combine
//! by [`Neighbours::union`].
//!
//! ```
//! use phasetsp::search::neighbours::Neighbours;
//! use phasetsp_kernels::path_cost::Dense;
//!
//! let c = [0.0, 3.0, 1.0, 2.0, 0.0, 4.0, 1.0, 5.0, 0.0];
//! let nb = Neighbours::new(&Dense { c: &c, n: 3 }, 1);
//! assert_eq!(nb.out(0), &[2]); // 0 -> 2 is the cheapest arc out of 0
//! assert_eq!(nb.ins(0), &[2]); // 2 -> 0 the cheapest into it
//! assert_eq!(nb.out_c(1), &[2.0]);
//! ```

use phasetsp_kernels::path_cost::ArcCost;

/// Out- and in-neighbour lists (K cheapest successors / predecessors of every node).
pub struct Neighbours {
    /// `out[a]`: cheapest `a -> x`. Private, like `ins`: the cost arrays beside them must stay
    /// aligned, which only the constructors do.
    out: Vec<Vec<u32>>,
    /// `ins[b]`: cheapest `x -> b`.
    ins: Vec<Vec<u32>>,
    /// Evaluate only candidates whose first new arc is cheaper than the arc it replaces (the
    /// positive-gain rule of Lin-Kernighan): about 1.5x more kicks per second. It pays where the
    /// assignment bound is loose (6D N=3 time: 699.06 against 699.37 at 1 s, mean of 8 seeds) and
    /// costs where it is tight and the reduced-cost lists are to be trusted whole (energy:
    /// 2176.18 against 2175.83), so it is set only with the loose-bound lists.
    pub prune: bool,
    /// `out_c[a][x]` is the cost of `a -> out[a][x]`, `ins_c[b][x]` that of `ins[b][x] -> b`:
    /// read beside the lists, the segment exchange's two candidate arcs cost no matrix lookup
    /// (6D N=3 time, 2 threads, 60,000 kicks, seeds 1-6: 0.95-0.97 s against 1.12-1.15 s, the
    /// same paths). Every constructor fills them, so they cannot drift from the lists.
    out_c: Vec<Vec<f64>>,
    ins_c: Vec<Vec<f64>>,
    /// Every list is ordered by cost ([`Neighbours::by_cost`]): with `prune`, the segment
    /// exchange stops at the first out-candidate that costs no less than the arc it replaces.
    sorted: bool,
}

impl Neighbours {
    /// The out-candidates of `a` (successors `a -> x`).
    #[inline(always)]
    pub fn out(&self, a: u32) -> &[u32] {
        &self.out[a as usize]
    }
    /// The in-candidates of `b` (predecessors `x -> b`).
    #[inline(always)]
    pub fn ins(&self, b: u32) -> &[u32] {
        &self.ins[b as usize]
    }
    /// The costs of `a`'s out-candidates' arcs, entry for entry.
    #[inline(always)]
    pub fn out_c(&self, a: u32) -> &[f64] {
        &self.out_c[a as usize]
    }
    /// The costs of `b`'s in-candidates' arcs, entry for entry.
    #[inline(always)]
    pub fn ins_c(&self, b: u32) -> &[f64] {
        &self.ins_c[b as usize]
    }
    /// Whether every list is ordered by cost ([`Neighbours::by_cost`]).
    pub fn sorted(&self) -> bool {
        self.sorted
    }
    /// The same lists with gain pruning on or off ([`Neighbours::prune`]).
    pub fn with_prune(self, prune: bool) -> Neighbours {
        Neighbours { prune, ..self }
    }
    /// Stores every listed arc's cost beside it.
    fn priced<C: ArcCost>(mut self, c: &C) -> Neighbours {
        self.out_c = self.out.iter().enumerate().map(|(a, l)| l.iter().map(|&x| c.c(a, x as usize)).collect()).collect();
        self.ins_c = self.ins.iter().enumerate().map(|(b, l)| l.iter().map(|&x| c.c(x as usize, b)).collect()).collect();
        self
    }
    /// Builds K-lists by cost (parallel over nodes).
    pub fn new<C: ArcCost>(c: &C, k: usize) -> Neighbours {
        Self::by_key(c.len(), k, |i, row| c.row(i, row)).priced(c)
    }

    /// Builds K-lists by the assignment problem's reduced costs `c_ij - u_i - v_j`: arcs that
    /// the assignment bound finds cheap relative to their endpoints come first (the asymmetric
    /// analogue of LKH's alpha-nearness).
    pub fn reduced<C: ArcCost>(c: &C, k: usize, u: &[f64], v: &[f64]) -> Neighbours {
        Self::by_key(c.len(), k, |i, row| {
            c.row(i, row);
            row.iter_mut().zip(v).for_each(|(r, vj)| *r = *r - u[i] - vj);
        })
        .priced(c)
    }

    /// Plain-cost K-lists completed by ties: every arc that costs no more than the list's `k`-th
    /// cheapest, up to `cap` per list (by cost, then index).
    pub fn tied<C: ArcCost>(c: &C, k: usize, cap: usize) -> Neighbours {
        let mut nb = Self::new(c, cap.max(k));
        for (v, list) in nb.out.iter_mut().enumerate() {
            if let Some(&kth) = list.get(k.max(1) - 1) {
                let lim = c.c(v, kth as usize);
                list.retain(|&x| c.c(v, x as usize) <= lim);
            }
        }
        for (v, list) in nb.ins.iter_mut().enumerate() {
            if let Some(&kth) = list.get(k.max(1) - 1) {
                let lim = c.c(kth as usize, v);
                list.retain(|&x| c.c(x as usize, v) <= lim);
            }
        }
        nb.priced(c)
    }

    /// The out-candidates of `v` with their arc costs; with `prune` only those cheaper than
    /// `cut`, and on lists ordered by cost the loop stops at the first that is not.
    pub(super) fn out_below(&self, v: u32, cut: f64) -> impl Iterator<Item = (u32, f64)> + '_ {
        Self::below(&self.out[v as usize], &self.out_c[v as usize], cut, self.prune, self.sorted)
    }
    /// The same for the in-candidates of `v`.
    pub(super) fn ins_below(&self, v: u32, cut: f64) -> impl Iterator<Item = (u32, f64)> + '_ {
        Self::below(&self.ins[v as usize], &self.ins_c[v as usize], cut, self.prune, self.sorted)
    }
    fn below<'a>(list: &'a [u32], costs: &'a [f64], cut: f64, prune: bool, sorted: bool) -> impl Iterator<Item = (u32, f64)> + 'a {
        let gains = move |&(_, c): &(u32, f64)| !prune || c < cut;
        list.iter().copied().zip(costs.iter().copied()).take_while(move |e| !sorted || gains(e)).filter(gains)
    }

    /// Orders every list by cost, equal costs in their order here. Gain-pruned searches then
    /// cut each candidate loop short ([`Neighbours::prune`]); the moves they evaluate are the
    /// same, only in another order, so equal gains may pick another move.
    pub fn by_cost(mut self) -> Neighbours {
        let lists = self.out.iter_mut().zip(&mut self.out_c).chain(self.ins.iter_mut().zip(&mut self.ins_c));
        for (list, costs) in lists {
            let mut both: Vec<(f64, u32)> = costs.iter().copied().zip(list.iter().copied()).collect();
            both.sort_by(|a, b| a.0.total_cmp(&b.0));
            (*costs, *list) = both.into_iter().unzip();
        }
        self.sorted = true;
        self
    }

    /// Appends `o`'s entries missing from each list (with their costs).
    pub fn union(mut self, o: Neighbours) -> Neighbours {
        self.sorted = false;
        let mine = self.out.iter_mut().zip(&mut self.out_c).chain(self.ins.iter_mut().zip(&mut self.ins_c));
        let theirs = o.out.into_iter().zip(o.out_c).chain(o.ins.into_iter().zip(o.ins_c));
        for ((list, costs), (xs, xc)) in mine.zip(theirs) {
            for (x, cx) in xs.into_iter().zip(xc) {
                if !list.contains(&x) {
                    list.push(x);
                    costs.push(cx);
                }
            }
        }
        self
    }

    /// The k smallest keys of every row (out) and every column (in), by key then index, from
    /// one pass over the rows that `fill(i, row)` writes: each row is read once and in order
    /// (6D N=4 time on one thread, reduced and plain lists: about 0.14 s, against 0.48 s with
    /// the in-lists read down the columns). Parallel over blocks of rows whose column lists
    /// merge into exactly the sequential ones, so the lists do not depend on the thread count.
    fn by_key<F: Fn(usize, &mut [f64]) + Sync>(n: usize, k: usize, fill: F) -> Neighbours {
        use phasetsp_kernels::nearest::{smallest_k, ColumnsK};
        let k = k.min(n.saturating_sub(1));
        // Per block: its rows' out-lists, its column lists, and a row and a top-k buffer.
        struct Block {
            out: Vec<Vec<u32>>,
            cols: ColumnsK,
            row: Vec<f64>,
            top: Vec<(f64, u32)>,
        }
        let Block { out, cols, .. } = crate::matrix::row_blocks::fold_row_blocks(
            n,
            || Block { out: Vec::new(), cols: ColumnsK::new(n, k), row: vec![0.0; n], top: Vec::with_capacity(k + 1) },
            |b: &mut Block, i| {
                fill(i, &mut b.row);
                smallest_k(&b.row, k, i, &mut b.top);
                b.cols.push_row(i as u32, &b.row, i);
                b.out.push(b.top.iter().map(|&(_, x)| x).collect());
            },
            |a, b| {
                a.out.extend(b.out);
                a.cols.merge(&b.cols);
            },
        );
        let ins = (0..n).map(|j| cols.column(j).iter().map(|&(_, x)| x).collect()).collect();
        Neighbours { out, ins, prune: false, out_c: Vec::new(), ins_c: Vec::new(), sorted: false }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::testing::int_matrix;
    use phasetsp_kernels::path_cost::Dense;
    use rand::SeedableRng;

    /// The lists built in one pass over the rows equal a sort of every row and every column by
    /// (key, index), whatever the thread count (the row blocks' column lists merge exactly).
    #[test]
    fn neighbour_lists_match_a_sort_on_any_thread_count() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
        let n = 37;
        let m = int_matrix(n, 6, &mut rng);
        let c = Dense { c: &m, n };
        let sorted = |key: &dyn Fn(usize) -> f64, me: usize, k: usize| {
            let mut all: Vec<u32> = (0..n as u32).filter(|&x| x as usize != me).collect();
            all.sort_by(|&a, &b| key(a as usize).total_cmp(&key(b as usize)).then(a.cmp(&b)));
            all.truncate(k);
            all
        };
        for k in [1, 5, n] {
            for threads in [1, 3] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let nb = pool.install(|| Neighbours::new(&c, k));
                for v in 0..n {
                    assert_eq!(nb.out[v], sorted(&|x| m[v * n + x], v, k), "out {v}, k {k}, {threads} threads");
                    assert_eq!(nb.ins[v], sorted(&|x| m[x * n + v], v, k), "in {v}, k {k}, {threads} threads");
                }
            }
        }
    }

    /// Every list carries its arcs' costs, aligned entry for entry, whichever constructor
    /// built it and after a union (whose appended entries keep theirs).
    #[test]
    fn listed_costs_are_the_arcs_costs() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
        let n = 25;
        let m = int_matrix(n, 6, &mut rng);
        let c = Dense { c: &m, n };
        let u: Vec<f64> = (0..n).map(|i| (i % 3) as f64).collect();
        let v: Vec<f64> = (0..n).map(|j| (j % 4) as f64 * 0.5).collect();
        let reduced = Neighbours::reduced(&c, 4, &u, &v);
        let union = Neighbours::reduced(&c, 4, &u, &v).union(Neighbours::tied(&c, 2, 7));
        assert!(union.out.iter().zip(&reduced.out).any(|(a, b)| a.len() > b.len()), "the union adds entries");
        for nb in [Neighbours::new(&c, 5), Neighbours::tied(&c, 2, 7), reduced, union] {
            for x in 0..n {
                assert_eq!(nb.out[x].len(), nb.out_c[x].len());
                assert_eq!(nb.ins[x].len(), nb.ins_c[x].len());
                assert!(nb.out[x].iter().zip(&nb.out_c[x]).all(|(&y, &cy)| cy == m[x * n + y as usize]), "out {x}");
                assert!(nb.ins[x].iter().zip(&nb.ins_c[x]).all(|(&y, &cy)| cy == m[y as usize * n + x]), "in {x}");
            }
        }
    }

    /// Tie-completed lists hold exactly the arcs no dearer than the k-th cheapest, capped
    /// (lowest index first among ties), and always the plain k-lists themselves.
    #[test]
    fn tied_lists_hold_every_arc_tied_with_the_kth() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(4);
        let n = 30;
        let m = int_matrix(n, 4, &mut rng);
        let c = Dense { c: &m, n };
        for (k, cap) in [(1, 5), (3, 8), (3, n)] {
            let nb = Neighbours::tied(&c, k, cap);
            let plain = Neighbours::new(&c, k);
            for v in 0..n {
                let mut row: Vec<(f64, u32)> = (0..n).filter(|&x| x != v).map(|x| (m[v * n + x], x as u32)).collect();
                row.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                let lim = row[k - 1].0;
                let want: Vec<u32> = row.iter().filter(|r| r.0 <= lim).take(cap).map(|r| r.1).collect();
                assert_eq!(nb.out[v], want, "out {v}, k {k}, cap {cap}");
                assert!(plain.out[v].iter().all(|x| nb.out[v].contains(x)));
                assert!(plain.ins[v].iter().all(|x| nb.ins[v].contains(x)));
                let lim_in = plain.ins[v].last().map(|&x| m[x as usize * n + v]).unwrap();
                assert!(nb.ins[v].iter().all(|&x| m[x as usize * n + v] <= lim_in));
                let tied = (0..n).filter(|&x| x != v && m[x * n + v] <= lim_in).count();
                assert_eq!(nb.ins[v].len(), tied.min(cap), "in {v}, k {k}, cap {cap}");
            }
        }
    }
}
