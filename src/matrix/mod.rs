//! The flat, row-major cost matrix: built in parallel, saved and memory-mapped, summarised.

pub mod axis_states;
pub mod build;
pub mod classed;
pub mod cost_matrix;
pub mod file;
pub mod row_blocks;
pub mod stats;

pub use cost_matrix::{CostMatrix, MatrixMeta};
