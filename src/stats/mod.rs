//! Streaming statistics of cost samples and the normal-distribution tools of the paper.

pub mod distribution;
pub mod normal;

pub use distribution::{Distribution, Summary};
