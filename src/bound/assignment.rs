//! The assignment-problem bound: the cheapest set of arcs giving every node one successor and
//! one predecessor (a cover by subtours). Shortest augmenting paths with potentials
//! (Hungarian method, O(n^3)); a solution can be re-solved incrementally in O(n^2) after one of
//! its arcs is forbidden, which is what branch and bound does at every child.
//! [`Assignment::solve_sparse_within`] reaches the same optimum from the cheapest arcs of every
//! row and column, checking every arc's reduced cost until none is negative: a few O(n^2)
//! passes where the optimum uses mostly cheap arcs (ILS uses it above 2,000 points).
//!
//! ```
//! use phasetsp::bound::assignment::Assignment;
//! let inf = f64::INFINITY;
//! let c = vec![inf, 1.0, 5.0, 5.0, inf, 1.0, 1.0, 5.0, inf];
//! let a = Assignment::solve(3, &c).unwrap();
//! assert_eq!(a.cost(&c), 3.0);
//! ```

use phasetsp_kernels::nearest::{smallest_k, ColumnsK};
use phasetsp_kernels::path_cost::ArcCost;

/// The solvers' view of a square cost matrix: whole rows and single entries. A row-major slice
/// ([`Flat`]) lends its rows; an arc cost read in place ([`NoLoops`]) writes them into a buffer,
/// which spares the search a copy of the whole matrix (15,626 nodes: 1.95 GB).
pub trait Rows: Sync {
    /// Whether [`Rows::row`] borrows its rows (its buffer may then be empty).
    const BORROWS: bool;
    /// Row `i`: borrowed, or written into `buf` (`n` entries).
    fn row<'a>(&'a self, i: usize, buf: &'a mut [f64]) -> &'a [f64];
    /// Entry `(i, j)`.
    fn at(&self, i: usize, j: usize) -> f64;
}

/// A row-major `n x n` slice.
#[derive(Clone, Copy, Debug)]
pub struct Flat<'a> {
    /// Row-major costs, `n * n` entries.
    pub c: &'a [f64],
    /// Number of rows and columns.
    pub n: usize,
}

impl Rows for Flat<'_> {
    const BORROWS: bool = true;
    #[inline]
    fn row<'a>(&'a self, i: usize, _: &'a mut [f64]) -> &'a [f64] {
        &self.c[i * self.n..(i + 1) * self.n]
    }
    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.c[i * self.n + j]
    }
}

/// The tour matrix of an arc cost, read in place: its costs with the diagonal forbidden
/// (`+inf`), the same entries as [`crate::bound::tour_matrix`]'s copy.
#[derive(Clone, Copy, Debug)]
pub struct NoLoops<'a, C> {
    /// The costs (an open path's dummy node included).
    pub c: &'a C,
}

impl<C: ArcCost> Rows for NoLoops<'_, C> {
    const BORROWS: bool = false;
    #[inline]
    fn row<'a>(&'a self, i: usize, buf: &'a mut [f64]) -> &'a [f64] {
        self.c.row(i, buf);
        buf[i] = f64::INFINITY;
        buf
    }
    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        if i == j {
            f64::INFINITY
        } else {
            self.c.c(i, j)
        }
    }
}

/// A row buffer for `R`: `n` entries, or none where it lends its rows.
fn row_buf<R: Rows>(n: usize) -> Vec<f64> {
    vec![0.0; if R::BORROWS { 0 } else { n }]
}

/// A solved assignment with its dual potentials.
#[derive(Clone, Debug)]
pub struct Assignment {
    n: usize,
    u: Vec<f64>,
    v: Vec<f64>,
    /// `p[j]` = 1-based row assigned to 1-based column `j` (0: none).
    p: Vec<usize>,
    minv: Vec<f64>,
    way: Vec<usize>,
    todo: Vec<usize>,
    reached: Vec<usize>,
    /// Arc-cost reads so far (solve and every re-solve): what the equal-evaluations mode of
    /// `compare` charges the searches that use the bound.
    lookups: u64,
}

impl Assignment {
    /// Solves from scratch on the row-major `n x n` matrix `c` (`+inf` = forbidden).
    /// `None` when no assignment exists.
    pub fn solve(n: usize, c: &[f64]) -> Option<Assignment> {
        Self::solve_within(n, c, &crate::search::Stop::new())
    }

    /// [`Assignment::solve`], giving up (`None`) once `stop` fires.
    pub fn solve_within(n: usize, c: &[f64], stop: &crate::search::Stop) -> Option<Assignment> {
        Self::solve_rows_within(n, &Flat { c, n }, stop)
    }

    /// [`Assignment::solve_within`] on any [`Rows`].
    pub fn solve_rows_within<R: Rows>(n: usize, c: &R, stop: &crate::search::Stop) -> Option<Assignment> {
        let mut buf = row_buf::<R>(n);
        let mut a = Assignment {
            n,
            u: vec![0.0; n + 1],
            v: vec![0.0; n + 1],
            p: vec![0; n + 1],
            minv: vec![0.0; n + 1],
            way: vec![0; n + 1],
            todo: Vec::with_capacity(n),
            reached: Vec::with_capacity(n),
            // The reductions: constant rows and columns, column minima, row minima.
            lookups: 4 * (n as u64).pow(2),
        };
        // Column then row reduction, and a greedy matching on the arcs they make tight (the
        // Jonker-Volgenant start): most rows are matched before any augmenting path is searched.
        // A constant row or column (the dummy node of an open path: zeros) would make every
        // reduction zero, so it is left out of them and gets the largest feasible dual last.
        let flat_row: Vec<bool> = (0..n).map(|i| constant(c.row(i, &mut buf).iter().copied())).collect();
        let flat_col: Vec<bool> = (0..n).map(|j| constant((0..n).map(|i| c.at(i, j)))).collect();
        for j in (0..n).filter(|&j| !flat_col[j]) {
            let v = (0..n).filter(|&i| !flat_row[i]).map(|i| c.at(i, j)).fold(f64::INFINITY, f64::min);
            a.v[j + 1] = if v.is_finite() { v } else { 0.0 };
        }
        let mut free = Vec::new();
        for i in 1..=n {
            let row = c.row(i - 1, &mut buf);
            let (mut best, mut at) = (f64::INFINITY, 0);
            for j in (1..=n).filter(|&j| !flat_col[j - 1]) {
                let r = row[j - 1] - a.v[j];
                if r < best {
                    best = r;
                    at = j;
                }
            }
            a.u[i] = if best.is_finite() { best } else { 0.0 };
            // The row's cheapest reduced arc is tight: take it if its column is still free.
            if at != 0 && a.p[at] == 0 && best.is_finite() {
                a.p[at] = i;
            } else {
                free.push(i);
            }
        }
        for j in (0..n).filter(|&j| flat_col[j]) {
            a.lookups += n as u64;
            a.v[j + 1] = (0..n).map(|i| c.at(i, j) - a.u[i + 1]).fold(f64::INFINITY, f64::min);
            if !a.v[j + 1].is_finite() {
                return None;
            }
        }
        for (k, i) in free.into_iter().enumerate() {
            if (k % 16 == 15 && stop.done()) || !a.augment(i, c, &mut buf) {
                return None;
            }
        }
        Some(a)
    }

    /// The same optimum from a sparse start: solves on the `k` cheapest arcs of every row (and
    /// the `IN_K` cheapest into every column), then checks the reduced cost of every arc, adds the arcs
    /// below zero, frees the rows whose assigned arc is no longer their cheapest reduced one, and
    /// solves again, until no arc is below zero (within 1e-12 of the largest cost). Where the
    /// optimum uses mostly cheap arcs this takes a few O(n^2) passes instead of O(n^3): 4,097
    /// points of a 6D grid in 0.25-0.4 s rather than 1-2 s. `None` when `stop` fires first
    /// or no assignment exists.
    pub fn solve_sparse_within(n: usize, c: &[f64], k: usize, stop: &crate::search::Stop) -> Option<Assignment> {
        Self::solve_sparse_rows_within(n, &Flat { c, n }, k, stop)
    }

    /// [`Assignment::solve_sparse_within`] on any [`Rows`].
    pub fn solve_sparse_rows_within<R: Rows>(n: usize, c: &R, k: usize, stop: &crate::search::Stop) -> Option<Assignment> {
        Self::solve_sparse_rows_capped(n, c, k, stop, u64::MAX)
    }

    /// [`Assignment::solve_sparse_rows_within`] that gives up (`None`) once the augmentations
    /// over all arcs, taken where the listed arcs reach no free column, have read more than
    /// `fallback` arc costs. Where ties fill every row's list with the same few columns the
    /// sparse start degenerates into those O(n^2) augmentations: on 6D N=6 time (46,657
    /// nodes) 1,025 of the first 6,575 free rows needed one (about 30 ms each), and the solve
    /// was still unfinished after 150 s.
    pub fn solve_sparse_rows_capped<R: Rows>(n: usize, c: &R, k: usize, stop: &crate::search::Stop, fallback: u64) -> Option<Assignment> {
        use rayon::prelude::*;
        let k = k.clamp(1, n);
        // One pass over the rows, parallel over blocks of them, each row read from memory once
        // (at 4,097 nodes on one thread: 0.12-0.16 s, against 0.2 s for a pass per quantity): its k
        // cheapest finite arcs (the lists), whether it is constant, its largest finite |c|, and
        // for every column the IN_K cheapest arcs from non-constant rows and the range of its
        // finite values. As in `solve_within`, constant rows and columns (an open path's dummy:
        // zeros) are left out of the reductions, which they would make all zero.
        let all = crate::matrix::row_blocks::fold_row_blocks(
            n,
            || (RowPass::new(n, k), row_buf::<R>(n)),
            // Past the stop the rest of the rows are skipped (at 15,626 nodes the pass takes
            // 0.5-0.8 s).
            |(pass, buf), i| {
                if !stop.done() {
                    pass.add(i, c.row(i, buf));
                }
            },
            |a, b| a.0.merge(b.0),
        );
        if stop.done() {
            return None;
        }
        let RowPass { mut rows, scale, cols, lo, hi, .. } = all.0;
        let mut buf = row_buf::<R>(n);
        let tol = 1e-12 * scale.max(1e-300);
        let mut col_red = vec![f64::INFINITY; n];
        let mut flat_col = vec![true; n];
        for j in 0..n {
            if lo[j] == f64::INFINITY {
                // No arc into column j.
                return None;
            }
            flat_col[j] = lo[j] == hi[j];
            // Every column's IN_K cheapest arcs from non-constant rows join the lists: an
            // augmenting path must be able to reach the columns few rows list.
            let into = cols.column(j);
            if let Some(&(x, _)) = into.first().filter(|(x, _)| x.is_finite()) {
                col_red[j] = x;
            }
            for &(x, r) in into.iter().filter(|&&(x, _)| x.is_finite()) {
                let row = &mut rows[r as usize];
                if !row.iter().any(|&(y, _)| y as usize == j) {
                    row.push((j as u32, x));
                }
            }
        }
        let mut a = Assignment {
            n,
            u: vec![0.0; n + 1],
            v: vec![0.0; n + 1],
            p: vec![0; n + 1],
            minv: vec![f64::INFINITY; n + 1],
            way: vec![0; n + 1],
            todo: Vec::new(),
            reached: Vec::new(),
            // The pass over the rows.
            lookups: (n as u64).pow(2),
        };
        // Column reduction, row reduction and a greedy matching on the tight arcs.
        for j in (0..n).filter(|&j| !flat_col[j]) {
            a.v[j + 1] = if col_red[j].is_finite() { col_red[j] } else { 0.0 };
        }
        let mut free = Vec::new();
        for (i, r) in rows.iter().enumerate() {
            let (mut best, mut at) = (f64::INFINITY, 0);
            for &(j, x) in r.iter().filter(|&&(j, _)| !flat_col[j as usize]) {
                let h = x - a.v[j as usize + 1];
                if h < best {
                    best = h;
                    at = j as usize + 1;
                }
            }
            a.u[i + 1] = if best.is_finite() { best } else { 0.0 };
            if at != 0 && a.p[at] == 0 {
                a.p[at] = i + 1;
            } else {
                free.push(i + 1);
            }
        }
        for j in (0..n).filter(|&j| flat_col[j]) {
            a.lookups += n as u64;
            a.v[j + 1] = (0..n).map(|i| c.at(i, j) - a.u[i + 1]).fold(f64::INFINITY, f64::min);
        }
        // Every arc of the lists has a reduced cost >= 0 now except, possibly, those of rows
        // whose only arcs go to constant columns; lowering u fixes that.
        for (i, r) in rows.iter().enumerate() {
            let low = lowest_reduced(r, &a.v);
            if low < a.u[i + 1] {
                a.u[i + 1] = low;
                if let Some(j) = (1..=n).find(|&j| a.p[j] == i + 1) {
                    a.p[j] = 0;
                    free.push(i + 1);
                }
            }
        }
        let mut sp = Sparse { done: vec![false; n + 1], heap: std::collections::BinaryHeap::new(), touched: Vec::new() };
        let mut fallen = 0u64;
        for _ in 0..SPARSE_ROUNDS {
            for (t, &i) in free.iter().enumerate() {
                if t % 16 == 15 && stop.done() {
                    return None;
                }
                if a.augment_sparse(i, &rows, &mut sp) {
                    continue;
                }
                // No augmenting path over the listed arcs: one over all arcs (the check below
                // repairs what arcs outside the lists do to the potentials).
                let before = a.lookups;
                if !a.augment(i, c, &mut buf) {
                    return None;
                }
                fallen += a.lookups - before;
                if fallen > fallback {
                    return None;
                }
            }
            free.clear();
            if stop.done() {
                return None;
            }
            // Arcs with a negative reduced cost, by row, and rows whose assigned arc is not tight.
            a.lookups += (n as u64).pow(2);
            let (u, v) = (&a.u, &a.v);
            let succ = a.successors();
            let below: Vec<(Vec<(u32, f64)>, bool)> = (0..n)
                .into_par_iter()
                .map_init(
                    || row_buf::<R>(n),
                    |buf, i| {
                        let ui = u[i + 1];
                        let row = c.row(i, buf);
                        let neg = row.iter().enumerate().filter(|&(j, &x)| x - ui - v[j + 1] < -tol).map(|(j, &x)| (j as u32, x)).collect();
                        (neg, row[succ[i]] - ui - v[succ[i] + 1] > tol)
                    },
                )
                .collect();
            if below.iter().all(|(neg, slack)| neg.is_empty() && !slack) {
                return Some(a);
            }
            for (i, (extra, slack)) in below.into_iter().enumerate() {
                if extra.is_empty() && !slack {
                    continue;
                }
                for (j, x) in extra {
                    if !rows[i].iter().any(|&(y, _)| y == j) {
                        rows[i].push((j, x));
                    }
                }
                // Lower u_i to the row's cheapest reduced arc (every reduced cost >= 0 again);
                // the row is freed and augmented again.
                a.u[i + 1] = lowest_reduced(&rows[i], &a.v).min(a.u[i + 1]);
                a.p[succ[i] + 1] = 0;
                free.push(i + 1);
            }
        }
        // Rounding keeps some reduced cost below zero: the dense solver decides.
        let spent = a.lookups;
        Self::solve_rows_within(n, c, stop).map(|mut d| {
            d.lookups += spent;
            d
        })
    }

    /// [`Assignment::augment`] over sparse rows (0-based columns), Dijkstra with a binary heap.
    fn augment_sparse(&mut self, i: usize, rows: &[Vec<(u32, f64)>], sp: &mut Sparse) -> bool {
        use std::cmp::Reverse;
        self.p[0] = i;
        sp.heap.clear();
        self.reached.clear();
        let (mut j0, mut dist) = (0usize, 0.0);
        let found = loop {
            let i0 = self.p[j0];
            let base = dist - self.u[i0];
            self.lookups += rows[i0 - 1].len() as u64;
            for &(j, x) in &rows[i0 - 1] {
                let j = j as usize + 1;
                if sp.done[j] {
                    continue;
                }
                let h = base + x - self.v[j];
                if h < self.minv[j] {
                    if self.minv[j] == f64::INFINITY {
                        sp.touched.push(j);
                    }
                    self.minv[j] = h;
                    self.way[j] = j0;
                    sp.heap.push((Reverse(Key(h)), j));
                }
            }
            // The nearest column not yet reached (stale heap entries skipped).
            let next = loop {
                match sp.heap.pop() {
                    None => break None,
                    Some((Reverse(Key(h)), j)) if !sp.done[j] && h == self.minv[j] => break Some((h, j)),
                    Some(_) => {}
                }
            };
            let Some((h, j)) = next else { break false };
            sp.done[j] = true;
            j0 = j;
            dist = h;
            if self.p[j0] == 0 {
                break true;
            }
            self.reached.push(j0);
        };
        if found {
            self.settle(i, j0, dist);
        }
        for &j in &sp.touched {
            self.minv[j] = f64::INFINITY;
            sp.done[j] = false;
        }
        sp.touched.clear();
        found
    }

    /// Ends an augmentation from row `i` that reached the free column `j0` at distance `dist`:
    /// every column in `reached` and its row move by the distance still to go after it, then
    /// the path is flipped along `way`.
    fn settle(&mut self, i: usize, mut j0: usize, dist: f64) {
        self.u[i] += dist;
        for &j in &self.reached {
            let d = dist - self.minv[j];
            self.u[self.p[j]] += d;
            self.v[j] -= d;
        }
        loop {
            let j1 = self.way[j0];
            self.p[j0] = self.p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }

    /// Shortest augmenting path from free row `i` (1-based) under the current potentials:
    /// Dijkstra over the columns not yet reached (a shrinking list), the potentials updated once
    /// at the end from the final distances rather than at every step.
    fn augment<R: Rows>(&mut self, i: usize, c: &R, buf: &mut [f64]) -> bool {
        let n = self.n;
        self.p[0] = i;
        let mut todo = std::mem::take(&mut self.todo);
        let mut reached = std::mem::take(&mut self.reached);
        todo.clear();
        todo.extend(1..=n);
        reached.clear();
        self.minv.iter_mut().for_each(|x| *x = f64::INFINITY);
        let (mut j0, mut dist) = (0, 0.0);
        let found = loop {
            let i0 = self.p[j0];
            let row = c.row(i0 - 1, buf);
            // The arc into j0 is tight, so a column's distance through row i0 is dist + its
            // reduced cost from i0.
            let base = dist - self.u[i0];
            self.lookups += todo.len() as u64;
            let (mut best, mut at) = (f64::INFINITY, usize::MAX);
            for (k, &j) in todo.iter().enumerate() {
                let h = base + row[j - 1] - self.v[j];
                if h < self.minv[j] {
                    self.minv[j] = h;
                    self.way[j] = j0;
                }
                if self.minv[j] < best {
                    best = self.minv[j];
                    at = k;
                }
            }
            if !best.is_finite() {
                break false;
            }
            j0 = todo.swap_remove(at);
            dist = best;
            if self.p[j0] == 0 {
                break true;
            }
            reached.push(j0);
        };
        self.reached = reached;
        if found {
            self.settle(i, j0, dist);
        }
        self.todo = todo;
        found
    }

    /// Re-solves after the arc `r -> s` (0-based, currently assigned) became forbidden in `c`:
    /// one augmentation. Costs may only have risen since the last solve.
    pub fn forbid(&mut self, r: usize, s: usize, c: &[f64]) -> bool {
        debug_assert_eq!(self.p[s + 1], r + 1);
        self.p[s + 1] = 0;
        self.augment(r + 1, &Flat { c, n: self.n }, &mut [])
    }

    /// Arc-cost reads of the solve and re-solves so far (the sparse solver's listed arcs
    /// count once per scan).
    pub fn lookups(&self) -> u64 {
        self.lookups
    }

    /// Number of rows (and columns) of the matrix it solved.
    pub fn size(&self) -> usize {
        self.n
    }

    /// Dual potentials `(u, v)`, 0-based: `c_ij - u_i - v_j >= 0`, with equality on assigned arcs.
    pub fn duals(&self) -> (Vec<f64>, Vec<f64>) {
        (self.u[1..].to_vec(), self.v[1..].to_vec())
    }

    /// `succ[i]` = column assigned to row `i` (0-based).
    pub fn successors(&self) -> Vec<usize> {
        let mut s = vec![0; self.n];
        for j in 1..=self.n {
            if self.p[j] > 0 {
                s[self.p[j] - 1] = j - 1;
            }
        }
        s
    }

    /// Total cost of the assignment in `c`.
    pub fn cost(&self, c: &[f64]) -> f64 {
        self.cost_in(&Flat { c, n: self.n })
    }

    /// The same in any [`Rows`].
    pub fn cost_in<R: Rows>(&self, c: &R) -> f64 {
        (1..=self.n).map(|j| c.at(self.p[j] - 1, j - 1)).sum()
    }
}

/// Whether the finite values of `it` are all equal (an open path's dummy row or column).
fn constant(it: impl Iterator<Item = f64>) -> bool {
    let mut fin = it.filter(|x| x.is_finite());
    fin.next().is_none_or(|first| fin.all(|x| x == first))
}

/// What [`Assignment::solve_sparse_within`] reads off the rows of the matrix in one pass: for
/// a block of consecutive rows, then merged in order.
struct RowPass {
    /// Per row: its k cheapest finite arcs `(column, cost)`.
    rows: Vec<Vec<(u32, f64)>>,
    /// Largest finite |c|.
    scale: f64,
    /// Per column: its `IN_K` cheapest arcs from non-constant rows.
    cols: ColumnsK,
    /// Per column: its smallest and largest finite cost (+inf and -inf: none yet).
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Arcs per row, and the buffer of their selection.
    k: usize,
    top: Vec<(f64, u32)>,
}

impl RowPass {
    fn new(n: usize, k: usize) -> RowPass {
        RowPass {
            rows: Vec::new(),
            scale: 0.0,
            cols: ColumnsK::new(n, IN_K),
            lo: vec![f64::INFINITY; n],
            hi: vec![f64::NEG_INFINITY; n],
            k,
            top: Vec::with_capacity(k + 1),
        }
    }

    /// Adds row `i`, the next after those added so far.
    fn add(&mut self, i: usize, row: &[f64]) {
        self.scale = row.iter().filter(|x| x.is_finite()).fold(self.scale, |a, &b| a.max(b.abs()));
        smallest_k(row, self.k, usize::MAX, &mut self.top);
        self.rows.push(self.top.iter().filter(|(x, _)| x.is_finite()).map(|&(x, j)| (j, x)).collect());
        if !constant(row.iter().copied()) {
            self.cols.push_row(i as u32, row, usize::MAX);
        }
        for ((lo, hi), &x) in self.lo.iter_mut().zip(self.hi.iter_mut()).zip(row) {
            if x.is_finite() {
                *lo = lo.min(x);
                *hi = hi.max(x);
            }
        }
    }

    /// Appends the rows of `o`, which follow this pass's rows.
    fn merge(&mut self, o: RowPass) {
        self.rows.extend(o.rows);
        self.scale = self.scale.max(o.scale);
        self.cols.merge(&o.cols);
        for (a, b) in self.lo.iter_mut().zip(o.lo) {
            *a = a.min(b);
        }
        for (a, b) in self.hi.iter_mut().zip(o.hi) {
            *a = a.max(b);
        }
    }
}

/// The smallest `c_ij - v_j` over a sparse row (0-based columns, `v` 1-based).
fn lowest_reduced(row: &[(u32, f64)], v: &[f64]) -> f64 {
    row.iter().map(|&(j, x)| x - v[j as usize + 1]).fold(f64::INFINITY, f64::min)
}

/// Rounds of [`Assignment::solve_sparse_within`] (solve, check every arc) before it hands over
/// to the dense solver; 2-3 suffice on phase-space grids.
const SPARSE_ROUNDS: usize = 30;

/// Cheapest arcs into every column that the sparse lists hold.
const IN_K: usize = 4;

/// Buffers of the sparse augmentations.
struct Sparse {
    done: Vec<bool>,
    heap: std::collections::BinaryHeap<(std::cmp::Reverse<Key>, usize)>,
    touched: Vec<usize>,
}

/// A distance ordered by `total_cmp` (distances are finite).
#[derive(Clone, Copy, PartialEq)]
struct Key(f64);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// The cycles of a successor array.
pub fn cycles(succ: &[usize]) -> Vec<Vec<usize>> {
    let mut seen = vec![false; succ.len()];
    let mut out = Vec::new();
    for s in 0..succ.len() {
        if seen[s] {
            continue;
        }
        let mut cyc = Vec::new();
        let mut x = s;
        while !seen[x] {
            seen[x] = true;
            cyc.push(x);
            x = succ[x];
        }
        out.push(cyc);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The sparse start reaches the dense optimum, with reduced costs >= 0 on every arc and 0
    /// on the assigned ones: random integer costs (ties), forbidden arcs, and a zero row and
    /// column like an open path's dummy node; k = 1-3 forces several check rounds.
    #[test]
    fn sparse_start_reaches_the_dense_optimum() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let stop = crate::search::Stop::new();
        for round in 0..60 {
            let n = rng.gen_range(2..60);
            let mut c: Vec<f64> = (0..n * n)
                .map(|x| if x / n == x % n || rng.gen_bool(0.05) { f64::INFINITY } else { rng.gen_range(1..30) as f64 })
                .collect();
            if round % 2 == 0 {
                // A dummy node: zero arcs in and out.
                for x in 0..n - 1 {
                    c[(n - 1) * n + x] = 0.0;
                    c[x * n + n - 1] = 0.0;
                }
            }
            let dense = Assignment::solve(n, &c);
            for k in [1, 2, 3, 8] {
                let sparse = Assignment::solve_sparse_within(n, &c, k, &stop);
                match (&dense, &sparse) {
                    (None, None) => {}
                    (Some(d), Some(s)) => {
                        assert!((d.cost(&c) - s.cost(&c)).abs() < 1e-9, "n {n} k {k}: {} vs {}", d.cost(&c), s.cost(&c));
                        let (u, v) = s.duals();
                        let succ = s.successors();
                        for i in 0..n {
                            for j in 0..n {
                                let r = c[i * n + j] - u[i] - v[j];
                                assert!(r >= -1e-9, "n {n} k {k}: reduced cost {r} at ({i}, {j})");
                                if succ[i] == j {
                                    assert!(r.abs() < 1e-9, "assigned arc not tight");
                                }
                            }
                        }
                    }
                    _ => panic!("n {n} k {k}: one solver found an assignment, the other not"),
                }
            }
        }
    }

    /// Rows whose cheapest arcs all go to the same few columns (ties in index order) leave
    /// the listed arcs without an augmenting path for most rows: the cap on the augmentations
    /// over all arcs gives up, and without it the optimum is the dense solver's.
    #[test]
    fn the_fallback_cap_gives_up_where_lists_degenerate() {
        let n = 40;
        let c: Vec<f64> = (0..n * n)
            .map(|x| {
                if x / n == x % n {
                    f64::INFINITY
                } else if x % n < 5 {
                    1.0
                } else {
                    2.0
                }
            })
            .collect();
        let stop = crate::search::Stop::new();
        let flat = Flat { c: &c, n };
        let dense = Assignment::solve(n, &c).unwrap();
        let open = Assignment::solve_sparse_rows_capped(n, &flat, 1, &stop, u64::MAX).unwrap();
        assert!((dense.cost(&c) - open.cost(&c)).abs() < 1e-9);
        assert!(Assignment::solve_sparse_rows_capped(n, &flat, 1, &stop, 4 * n as u64).is_none());
        // A cap above what the fallbacks read changes nothing.
        let capped = Assignment::solve_sparse_rows_capped(n, &flat, 1, &stop, open.lookups()).unwrap();
        assert_eq!((capped.successors(), capped.lookups()), (open.successors(), open.lookups()));
    }

    /// Read in place through [`NoLoops`] (an open path's costs with the dummy, as f64s or as
    /// byte indices), both solvers give what they give on the tour matrix's copy: the same
    /// assignment, duals and reads.
    #[test]
    fn in_place_reads_solve_as_the_copy() {
        use phasetsp_kernels::classed::Classed;
        use phasetsp_kernels::path_cost::WithDummy;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let stop = crate::search::Stop::new();
        for n in [3, 17, 40] {
            let m: Vec<f64> = (0..n * n).map(|x| if x / n == x % n { 0.0 } else { rng.gen_range(1..9) as f64 * 0.5 }).collect();
            let cm = crate::matrix::CostMatrix::from_vec(n, m.clone(), crate::matrix::MatrixMeta::external("t")).unwrap();
            let (big, w) = crate::bound::tour_matrix(&cm, crate::path::Objective::Path);
            let d = WithDummy { c: &m, n };
            let k = Classed::new(&d).unwrap();
            let same = |a: &Assignment, b: &Assignment| {
                assert_eq!(a.successors(), b.successors(), "n {n}");
                assert_eq!(a.duals(), b.duals(), "n {n}");
                assert_eq!(a.lookups(), b.lookups(), "n {n}");
            };
            let dense = Assignment::solve(big, &w).unwrap();
            same(&dense, &Assignment::solve_rows_within(big, &NoLoops { c: &d }, &stop).unwrap());
            same(&dense, &Assignment::solve_rows_within(big, &NoLoops { c: &k }, &stop).unwrap());
            let sparse = Assignment::solve_sparse_within(big, &w, 3, &stop).unwrap();
            same(&sparse, &Assignment::solve_sparse_rows_within(big, &NoLoops { c: &d }, 3, &stop).unwrap());
            same(&sparse, &Assignment::solve_sparse_rows_within(big, &NoLoops { c: &k }, 3, &stop).unwrap());
            assert_eq!(sparse.cost(&w), sparse.cost_in(&NoLoops { c: &k }));
        }
    }

    /// The reads counted: every solve reads the whole matrix at least once, a dense
    /// augmentation at most a row per column still to reach; the sparse start reads less than
    /// the dense solver where the optimum uses cheap arcs (uniform random costs).
    #[test]
    fn lookups_count_the_arcs_read() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
        let n = 300;
        let c: Vec<f64> = (0..n * n).map(|x| if x / n == x % n { f64::INFINITY } else { rng.gen_range(1..1000) as f64 }).collect();
        let dense = Assignment::solve(n, &c).unwrap();
        let sparse = Assignment::solve_sparse_within(n, &c, 16, &crate::search::Stop::new()).unwrap();
        assert!((dense.cost(&c) - sparse.cost(&c)).abs() < 1e-9);
        let sq = (n as u64).pow(2);
        assert!(dense.lookups() > 4 * sq && dense.lookups() <= (4 + n as u64) * sq, "{}", dense.lookups());
        assert!(sparse.lookups() >= 2 * sq && sparse.lookups() < dense.lookups(), "{} against {}", sparse.lookups(), dense.lookups());
        // A re-solve adds its augmentation's reads.
        let mut again = dense.clone();
        let mut c2 = c.clone();
        let s0 = again.successors()[0];
        c2[s0] = f64::INFINITY;
        assert!(again.forbid(0, s0, &c2));
        assert!(again.lookups() > dense.lookups());
    }
}
