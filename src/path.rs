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

/// An order as written by hand or by this program: a list of indices (`0,5,3` or one per
/// line), a JSON array, or the JSON object that `solve --json` prints (its `path`). Returns
/// the order and, for such an object, the `instance_id` it names, so that a caller can refuse
/// a path found on another instance.
///
/// ```
/// use phasetsp::path::parse_order;
/// assert_eq!(parse_order("2, 0 1").unwrap(), (vec![2, 0, 1], None));
/// assert_eq!(parse_order("[2, 0, 1]").unwrap().0, vec![2, 0, 1]);
/// let (o, id) = parse_order(r#"{"cost": 3.5, "path": [1, 0], "instance_id": "af2581e9"}"#).unwrap();
/// assert_eq!((o, id.as_deref()), (vec![1, 0], Some("af2581e9")));
/// assert!(parse_order(r#"{"cost": 3.5}"#).is_err());
/// ```
pub fn parse_order(text: &str) -> Result<(Vec<u32>, Option<String>)> {
    let t = text.trim_start();
    if !(t.starts_with('[') || t.starts_with('{')) {
        return Ok((parse_list(text)?, None));
    }
    let v: serde_json::Value = serde_json::from_str(t).map_err(|e| Error::Path(format!("not valid JSON: {e}")))?;
    let id = v.get("instance_id").and_then(|x| x.as_str()).map(str::to_string);
    let list = if v.is_array() { &v } else { v.get("path").ok_or_else(|| Error::Path("the JSON object has no \"path\"".into()))? };
    let items = list.as_array().ok_or_else(|| Error::Path("\"path\" is not an array".into()))?;
    let order = items
        .iter()
        .map(|x| x.as_u64().and_then(|x| u32::try_from(x).ok()).ok_or_else(|| Error::Path(format!("{x} is not a point index"))))
        .collect::<Result<_>>()?;
    Ok((order, id))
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

/// Most distinct arc costs that [`arc_counts`] lists.
pub const ARC_COUNTS_MAX: usize = 32;

/// The arcs of `order` (its closing arc too for a tour), grouped by cost: `(cost, count)`
/// ascending, or `None` when they take more than `ARC_COUNTS_MAX` distinct costs. On plateau
/// instances this is the path's make-up: a 6D N=3 time path of 698.30 is 254 arcs of 0.79,
/// 397 of 1.0 and 77 of 1.30.
///
/// ```
/// use phasetsp::matrix::{CostMatrix, MatrixMeta};
/// use phasetsp::path::{arc_counts, Objective};
/// let m = CostMatrix::from_vec(3, vec![0., 1., 2., 1., 0., 1., 2., 2., 0.], MatrixMeta::external("t")).unwrap();
/// assert_eq!(arc_counts(&m, Objective::Path, &[0, 1, 2]), Some(vec![(1.0, 2)]));
/// assert_eq!(arc_counts(&m, Objective::Tour, &[0, 1, 2]), Some(vec![(1.0, 2), (2.0, 1)]));
/// ```
pub fn arc_counts(m: &CostMatrix, obj: Objective, order: &[u32]) -> Option<Vec<(f64, usize)>> {
    let closing = (obj == Objective::Tour && order.len() > 1).then(|| (order[order.len() - 1], order[0]));
    let mut counts: Vec<(f64, usize)> = Vec::new();
    for (a, b) in order.windows(2).map(|w| (w[0], w[1])).chain(closing) {
        let c = m.get(a as usize, b as usize);
        if let Some(slot) = counts.iter_mut().find(|(x, _)| *x == c) {
            slot.1 += 1;
        } else if counts.len() == ARC_COUNTS_MAX {
            return None;
        } else {
            counts.push((c, 1));
        }
    }
    counts.sort_by(|a, b| a.0.total_cmp(&b.0));
    Some(counts)
}

/// Validates, then returns the cost.
pub fn checked_cost(m: &CostMatrix, obj: Objective, order: &[u32]) -> Result<f64> {
    validate(order, m.n())?;
    Ok(cost(m, obj, order))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matrix::MatrixMeta;

    /// Counts cover every arc of the walk once; past `ARC_COUNTS_MAX` distinct costs there
    /// are none.
    #[test]
    fn arc_counts_cover_the_walk_and_stop_past_the_limit() {
        let n = 40;
        // Cost i -> j = 1 + (i + j) % k: k distinct costs.
        for k in [3, ARC_COUNTS_MAX, ARC_COUNTS_MAX + 1] {
            let data = (0..n * n).map(|x| if x / n == x % n { 0.0 } else { 1.0 + ((x / n + x % n) % k) as f64 }).collect();
            let m = CostMatrix::from_vec(n, data, MatrixMeta::external("t")).unwrap();
            let order: Vec<u32> = (0..n as u32).collect();
            for obj in [Objective::Path, Objective::Tour] {
                let arcs = if obj == Objective::Path { n - 1 } else { n };
                let used: std::collections::HashSet<u64> = order
                    .windows(2)
                    .map(|w| m.get(w[0] as usize, w[1] as usize).to_bits())
                    .chain((obj == Objective::Tour).then(|| m.get(n - 1, 0).to_bits()))
                    .collect();
                match arc_counts(&m, obj, &order) {
                    Some(c) => {
                        assert!(used.len() <= ARC_COUNTS_MAX);
                        assert_eq!(c.len(), used.len());
                        assert_eq!(c.iter().map(|x| x.1).sum::<usize>(), arcs);
                        assert!((c.iter().map(|x| x.0 * x.1 as f64).sum::<f64>() - cost(&m, obj, &order)).abs() < 1e-9);
                    }
                    None => assert!(used.len() > ARC_COUNTS_MAX, "k {k}"),
                }
            }
        }
    }
}
