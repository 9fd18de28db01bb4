//! # phasetsp
//!
//! Finds the cheapest way for a robot to visit every point of a phase space (positions x
//! velocities) once: an open-path asymmetric TSP over a dense matrix of cubic-trajectory costs.
//!
//! Data flows one way: [`space`] (points) -> [`cost`] (arc physics) -> [`matrix`] (flat costs)
//! -> [`path`] / [`bound`] / [`search`] -> [`experiment`] -> [`report`]. Search code sees only a
//! [`matrix::CostMatrix`] and an [`path::Objective`], so TSPLIB files and phase-space grids are
//! searched by the same code. Hot loops live in the `phasetsp-kernels` crate.
//!
//! ```
//! use phasetsp::{cost::*, matrix::build::build, space::*, search::{self, Method}, path::Objective};
//! let pts = Points::grid(2, 3, GridKind::Rect, 0, None).unwrap();
//! let m = build(&pts, &CostSpec::new(Model::Exact, CostKind::Time, 2.0).unwrap(), None).unwrap();
//! let r = search::run(&m, Objective::Path, Method::Dp, &search::Options::default()).unwrap();
//! assert!((r.cost - 8.711466).abs() < 1e-5);
//! assert!(r.optimal);
//! ```
#![deny(missing_docs)]
// Index loops over several parallel arrays read better than zipped iterators in numeric code.
#![allow(clippy::needless_range_loop)]

pub mod bound;
pub mod cli;
pub mod cost;
pub mod error;
pub mod experiment;
pub mod io;
pub mod matrix;
pub mod path;
pub mod report;
pub mod search;
pub mod space;
pub mod stats;

pub use error::{Error, Result};
