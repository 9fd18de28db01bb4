//! The assignment-problem bound: the cheapest set of arcs giving every node one successor and
//! one predecessor (a cover by subtours). Shortest augmenting paths with potentials
//! (Hungarian method, O(n^3)); a solution can be re-solved incrementally in O(n^2) after one of
//! its arcs is forbidden, which is what branch and bound does at every child.
//!
//! ```
//! use phasetsp::bound::assignment::Assignment;
//! let inf = f64::INFINITY;
//! let c = vec![inf, 1.0, 5.0, 5.0, inf, 1.0, 1.0, 5.0, inf];
//! let a = Assignment::solve(3, &c).unwrap();
//! assert_eq!(a.cost(&c), 3.0);
//! ```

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
}

impl Assignment {
    /// Solves from scratch on the row-major `n x n` matrix `c` (`+inf` = forbidden).
    /// `None` when no assignment exists.
    pub fn solve(n: usize, c: &[f64]) -> Option<Assignment> {
        Self::solve_within(n, c, &crate::search::Stop::new())
    }

    /// [`Assignment::solve`], giving up (`None`) once `stop` fires.
    pub fn solve_within(n: usize, c: &[f64], stop: &crate::search::Stop) -> Option<Assignment> {
        let mut a = Assignment {
            n,
            u: vec![0.0; n + 1],
            v: vec![0.0; n + 1],
            p: vec![0; n + 1],
            minv: vec![0.0; n + 1],
            way: vec![0; n + 1],
            todo: Vec::with_capacity(n),
            reached: Vec::with_capacity(n),
        };
        // Column then row reduction, and a greedy matching on the arcs they make tight (the
        // Jonker-Volgenant start): most rows are matched before any augmenting path is searched.
        // A constant row or column (the dummy node of an open path: zeros) would make every
        // reduction zero, so it is left out of them and gets the largest feasible dual last.
        let constant = |it: &mut dyn Iterator<Item = f64>| {
            let mut fin = it.filter(|x| x.is_finite());
            fin.next().is_none_or(|first| fin.all(|x| x == first))
        };
        let flat_row: Vec<bool> = (0..n).map(|i| constant(&mut c[i * n..(i + 1) * n].iter().copied())).collect();
        let flat_col: Vec<bool> = (0..n).map(|j| constant(&mut (0..n).map(|i| c[i * n + j]))).collect();
        for j in (0..n).filter(|&j| !flat_col[j]) {
            let v = (0..n).filter(|&i| !flat_row[i]).map(|i| c[i * n + j]).fold(f64::INFINITY, f64::min);
            a.v[j + 1] = if v.is_finite() { v } else { 0.0 };
        }
        let mut free = Vec::new();
        for i in 1..=n {
            let row = &c[(i - 1) * n..i * n];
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
            a.v[j + 1] = (0..n).map(|i| c[i * n + j] - a.u[i + 1]).fold(f64::INFINITY, f64::min);
            if !a.v[j + 1].is_finite() {
                return None;
            }
        }
        for (k, i) in free.into_iter().enumerate() {
            if (k % 16 == 15 && stop.done()) || !a.augment(i, c) {
                return None;
            }
        }
        Some(a)
    }

    /// Shortest augmenting path from free row `i` (1-based) under the current potentials:
    /// Dijkstra over the columns not yet reached (a shrinking list), the potentials updated once
    /// at the end from the final distances rather than at every step.
    fn augment(&mut self, i: usize, c: &[f64]) -> bool {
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
            let row = &c[(i0 - 1) * n..i0 * n];
            // The arc into j0 is tight, so a column's distance through row i0 is dist + its
            // reduced cost from i0.
            let base = dist - self.u[i0];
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
        if found {
            // Every reached column and its row move by the distance still to go after it.
            self.u[i] += dist;
            for &j in &reached {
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
        self.todo = todo;
        self.reached = reached;
        found
    }

    /// Re-solves after the arc `r -> s` (0-based, currently assigned) became forbidden in `c`:
    /// one augmentation. Costs may only have risen since the last solve.
    pub fn forbid(&mut self, r: usize, s: usize, c: &[f64]) -> bool {
        debug_assert_eq!(self.p[s + 1], r + 1);
        self.p[s + 1] = 0;
        self.augment(r + 1, c)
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
        (1..=self.n).map(|j| c[(self.p[j] - 1) * self.n + j - 1]).sum()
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
