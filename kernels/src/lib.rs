//! Hot loops of `phasetsp` over plain slices.
//!
//! Everything here takes flat slices and returns numbers: no files, no CLI, no allocation in
//! the inner loops. The engine (`phasetsp`) calls these; the kernels know nothing of it.
//!
//! * [`trajectory`]: minimum-time cubic trajectories between phase-space points, their energy,
//!   and the published code's approximate rules.
//! * [`path_cost`]: the cost of an open path or closed tour in a flat row-major matrix.
//! * [`enumerate`]: depth-first enumeration of every path with running prefix sums.
//! * [`nearest`]: the nearest-neighbour row scan with its tie set, and the k smallest entries of
//!   a row (candidate lists).
//! * [`delta`]: O(1) cost deltas of local-search moves on an asymmetric tour.
//! * [`classed`]: costs of few distinct values as one byte per arc (the same values, in an
//!   eighth of the memory).
//!
//! ```
//! use phasetsp_kernels::trajectory::exact_arc;
//! // One axis: x 0 -> 0.1, v 1 -> 1. The feasible set of T is not an interval.
//! let (t, _e) = exact_arc(&[0.0, 1.0], &[0.1, 1.0], 1, 2.0);
//! assert!((t - 0.0969).abs() < 1e-4);
//! ```
#![deny(missing_docs)]
// Index loops over several parallel arrays read better than zipped iterators in numeric code.
#![allow(clippy::needless_range_loop)]

pub mod classed;
pub mod delta;
pub mod enumerate;
pub mod nearest;
pub mod path_cost;
pub mod trajectory;
