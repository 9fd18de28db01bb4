//! Phase spaces: the points to visit.

pub mod grid;

pub use grid::{GridKind, Points};
