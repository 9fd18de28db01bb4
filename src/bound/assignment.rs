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
    used: Vec<bool>,
    way: Vec<usize>,
}

impl Assignment {
    /// Solves from scratch on the row-major `n x n` matrix `c` (`+inf` = forbidden).
    /// `None` when no assignment exists.
    pub fn solve(n: usize, c: &[f64]) -> Option<Assignment> {
        let mut a = Assignment {
            n,
            u: vec![0.0; n + 1],
            v: vec![0.0; n + 1],
            p: vec![0; n + 1],
            minv: vec![0.0; n + 1],
            used: vec![false; n + 1],
            way: vec![0; n + 1],
        };
        for i in 1..=n {
            if !a.augment(i, c) {
                return None;
            }
        }
        Some(a)
    }

    /// Shortest augmenting path from free row `i` (1-based) under the current potentials.
    fn augment(&mut self, i: usize, c: &[f64]) -> bool {
        let n = self.n;
        self.p[0] = i;
        let mut j0 = 0;
        self.minv.iter_mut().for_each(|x| *x = f64::INFINITY);
        self.used.iter_mut().for_each(|x| *x = false);
        loop {
            self.used[j0] = true;
            let i0 = self.p[j0];
            let row = &c[(i0 - 1) * n..i0 * n];
            let ui = self.u[i0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=n {
                if !self.used[j] {
                    let cur = row[j - 1] - ui - self.v[j];
                    if cur < self.minv[j] {
                        self.minv[j] = cur;
                        self.way[j] = j0;
                    }
                    if self.minv[j] < delta {
                        delta = self.minv[j];
                        j1 = j;
                    }
                }
            }
            if !delta.is_finite() {
                return false;
            }
            for j in 0..=n {
                if self.used[j] {
                    self.u[self.p[j]] += delta;
                    self.v[j] -= delta;
                } else {
                    self.minv[j] -= delta;
                }
            }
            j0 = j1;
            if self.p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = self.way[j0];
            self.p[j0] = self.p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
        true
    }

    /// Re-solves after the arc `r -> s` (0-based, currently assigned) became forbidden in `c`:
    /// one augmentation. Costs may only have risen since the last solve.
    pub fn forbid(&mut self, r: usize, s: usize, c: &[f64]) -> bool {
        debug_assert_eq!(self.p[s + 1], r + 1);
        self.p[s + 1] = 0;
        self.augment(r + 1, c)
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
