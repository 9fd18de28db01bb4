//! Open paths (the paper's problem: every point once, free start, no return) and closed tours
//! (TSPLIB's), validated, with cost evaluation.
//!
//! ```
//! use phasetsp::path::{Objective, validate};
//! assert!(validate(&[2, 0, 1], 3).is_ok());
//! assert!(validate(&[2, 2, 1], 3).is_err());
//! assert_eq!(Objective::Tour.name(), "tour");
//! ```

use crate::error::{Error, Result};
use crate::matrix::CostMatrix;
use phasetsp_kernels::path_cost;

/// What is minimised.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// Open path: visit every point once, start anywhere, no return.
    Path,
    /// Closed tour: return to the start.
    Tour,
}

impl Objective {
    /// `path` or `tour`.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Path => "path",
            Objective::Tour => "tour",
        }
    }
}

/// Checks that `order` is a permutation of `0..n`.
pub fn validate(order: &[u32], n: usize) -> Result<()> {
    if order.len() != n {
        return Err(Error::Path(format!("{} points given, the instance has {n}", order.len())));
    }
    let mut seen = vec![false; n];
    for &p in order {
        let p = p as usize;
        if p >= n {
            return Err(Error::Path(format!("point {p} does not exist (n = {n})")));
        }
        if std::mem::replace(&mut seen[p], true) {
            return Err(Error::Path(format!("point {p} is visited twice")));
        }
    }
    Ok(())
}

/// Parses `0,5,3,...` into indices.
pub fn parse_list(s: &str) -> Result<Vec<u32>> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse::<u32>().map_err(|_| Error::Path(format!("{t:?} is not a point index"))))
        .collect()
}

/// Cost of `order` under the objective (no validation).
pub fn cost(m: &CostMatrix, obj: Objective, order: &[u32]) -> f64 {
    match obj {
        Objective::Path => path_cost::path_cost(m.data(), m.n(), order),
        Objective::Tour => path_cost::tour_cost(m.data(), m.n(), order),
    }
}

/// The order of the `n` real nodes along the closed walk `succ` of a tour matrix (from
/// `bound::tour_matrix`): from the dummy node `n` (path, which it leaves out) or from node 0
/// (tour).
pub fn from_successors(succ: &[usize], n: usize, obj: Objective) -> Vec<u32> {
    let start = if obj == Objective::Path { n } else { 0 };
    let mut order = Vec::with_capacity(succ.len());
    if obj == Objective::Tour {
        order.push(0);
    }
    let mut x = succ[start];
    while x != start {
        order.push(x as u32);
        x = succ[x];
    }
    order
}

/// The inverse of [`from_successors`]: the successor array, over the tour matrix's nodes, of
/// the closed walk through `order` (the dummy `n` closes an open path).
pub fn to_successors(order: &[u32], n: usize, obj: Objective) -> Vec<usize> {
    let walk: Vec<usize> = match obj {
        Objective::Path => std::iter::once(n).chain(order.iter().map(|&x| x as usize)).collect(),
        Objective::Tour => order.iter().map(|&x| x as usize).collect(),
    };
    let mut succ = vec![0; walk.len()];
    for (p, &x) in walk.iter().enumerate() {
        succ[x] = walk[(p + 1) % walk.len()];
    }
    succ
}

/// Validates, then returns the cost.
pub fn checked_cost(m: &CostMatrix, obj: Objective, order: &[u32]) -> Result<f64> {
    validate(order, m.n())?;
    Ok(cost(m, obj, order))
}
