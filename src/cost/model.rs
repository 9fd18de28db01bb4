//! The cost specification chosen once per run, and arc evaluation through the kernels.
//!
//! ```
//! use phasetsp::cost::{CostKind, CostSpec, Model};
//! let spec = CostSpec::new(Model::Exact, CostKind::Time, 2.0).unwrap();
//! let t = spec.arc(&[0.0, 1.0], &[0.1, 1.0]);
//! assert!((t - 0.0969).abs() < 1e-4);
//! ```

use crate::error::{Error, Result};
use phasetsp_kernels::trajectory as tj;

/// Which physics computes an arc.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// True minimum time (closed form) and exact energy integral.
    Exact,
    /// The published code's rules, bit for bit (an approximation).
    Paper,
}

/// What an arc costs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum CostKind {
    /// Duration T.
    Time,
    /// Integral of a(t)^2 over the trajectory, summed over axes.
    Energy,
}

/// Model, cost and acceleration limit, validated once.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CostSpec {
    /// Physics.
    pub model: Model,
    /// Cost.
    pub cost: CostKind,
    /// Acceleration limit a_max (> 0), default 2.
    pub amax: f64,
}

impl CostSpec {
    /// Validates `amax` (finite and > 0).
    pub fn new(model: Model, cost: CostKind, amax: f64) -> Result<CostSpec> {
        if !(amax.is_finite() && amax > 0.0) {
            return Err(Error::invalid("amax", format!("{amax}: must be finite and > 0")));
        }
        Ok(CostSpec { model, cost, amax })
    }

    /// Cost of the arc `p -> q` (each `[x_1..x_k, v_1..v_k]`).
    #[inline]
    pub fn arc(&self, p: &[f64], q: &[f64]) -> f64 {
        let (t, e) = self.arc_both(p, q);
        match self.cost {
            CostKind::Time => t,
            CostKind::Energy => e,
        }
    }

    /// `(time, energy)` of the arc `p -> q` (energy 0 when the cost is time).
    #[inline]
    pub fn arc_both(&self, p: &[f64], q: &[f64]) -> (f64, f64) {
        let t = self.time(p, q);
        let e = if self.cost == CostKind::Energy { self.energy_at(p, q, t) } else { 0.0 };
        (t, e)
    }

    /// Duration of the arc `p -> q`.
    #[inline]
    pub fn time(&self, p: &[f64], q: &[f64]) -> f64 {
        let k = p.len() / 2;
        match self.model {
            Model::Exact => tj::exact_min_time(p, q, k, self.amax),
            Model::Paper => tj::paper_time(p, q, k, self.amax, Self::paper_schedule(k)),
        }
    }

    /// Energy of the arc `p -> q` run in `t` (its duration).
    #[inline]
    pub fn energy_at(&self, p: &[f64], q: &[f64], t: f64) -> f64 {
        let k = p.len() / 2;
        match (self.model, k) {
            (Model::Exact, _) => tj::exact_energy(p, q, k, t),
            (Model::Paper, 1) => tj::paper_energy_2d(p, q, t),
            (Model::Paper, _) => tj::paper_energy_nd(p, q, k, t),
        }
    }

    /// The published duration search's schedule for `k` axes (2D's for one, 6D's otherwise).
    pub fn paper_schedule(k: usize) -> tj::PaperSchedule {
        if k == 1 {
            tj::PaperSchedule::TWO_D
        } else {
            tj::PaperSchedule::SIX_D
        }
    }

    /// Short label such as `exact/time`.
    pub fn label(&self) -> String {
        format!("{}/{}", self.model_name(), self.cost_name())
    }
    /// `exact` or `paper`.
    pub fn model_name(&self) -> &'static str {
        match self.model {
            Model::Exact => "exact",
            Model::Paper => "paper",
        }
    }
    /// `time` or `energy`.
    pub fn cost_name(&self) -> &'static str {
        match self.cost {
            CostKind::Time => "time",
            CostKind::Energy => "energy",
        }
    }
}
