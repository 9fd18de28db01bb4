//! Cost models: what an arc between two phase-space points costs.
//!
//! * `exact` (default): the true minimum duration under `|a| <= a_max` (closed form) and the
//!   exact energy integral.
//! * `paper`: the published code's duration schedule and sampled energies, reproduced bit for
//!   bit so that the paper's numbers can be reproduced. It is an approximation: durations sit on
//!   a floor (1.35 in 6D) and the 6D energy uses only three samples per axis.

pub mod model;

pub use model::{CostKind, CostSpec, Model};
