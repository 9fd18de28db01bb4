//! The instance selection shared by every subcommand: a grid (`--dim M --n N [--grid rect|random]
//! [--seed S]`), a points file (`--points FILE`), a TSPLIB file (`--tsplib FILE`) or a binary
//! matrix (`--matrix FILE`), plus the cost options (`--cost`, `--model`, `--amax`).

use crate::cost::{CostKind, CostSpec, Model};
use crate::error::{Error, Result};
use crate::io::{points_csv, tsplib};
use crate::matrix::{build, file, CostMatrix};
use crate::path::Objective;
use crate::space::{GridKind, Points};
use std::path::PathBuf;

/// Instance and cost arguments (flattened into every subcommand).
#[derive(Clone, Debug, clap::Args)]
pub struct InstanceArgs {
    /// Phase-space dimension m (even, >= 2): 2 = (x, xdot), 6 = (x, y, z and velocities).
    #[arg(long, default_value_t = 2)]
    pub dim: usize,
    /// Points per axis N (>= 2); the grid has N^m points.
    #[arg(long, default_value_t = 3)]
    pub n: usize,
    /// Grid kind.
    #[arg(long, value_enum, default_value_t = GridKind::Rect)]
    pub grid: GridKind,
    /// Seed of random grids (and of every random choice of the searches).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// Axis range LO:HI, once for all axes or m times (positions, then velocities). Default -1:1.
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub range: Vec<(f64, f64)>,
    /// Points CSV (header, one point per line: x1..xk, v1..vk).
    #[arg(long, conflicts_with_all = ["tsplib", "matrix"])]
    pub points: Option<PathBuf>,
    /// TSPLIB file (EXPLICIT FULL_MATRIX).
    #[arg(long, conflicts_with_all = ["points", "matrix"])]
    pub tsplib: Option<PathBuf>,
    /// Binary matrix file written by `phasetsp matrix --out` (memory-mapped).
    #[arg(long, conflicts_with_all = ["points", "tsplib"])]
    pub matrix: Option<PathBuf>,
    /// Arc cost.
    #[arg(long, value_enum, default_value_t = CostKind::Time)]
    pub cost: CostKind,
    /// Cost model: exact physics, or the published code's approximations.
    #[arg(long, value_enum, default_value_t = Model::Exact)]
    pub model: Model,
    /// Acceleration limit a_max (> 0).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub amax: f64,
    /// Memory cap for matrices and tables, in MiB (default: what the system has available).
    #[arg(long)]
    pub max_memory: Option<u64>,
}

fn parse_range(s: &str) -> std::result::Result<(f64, f64), String> {
    let (a, b) = s.split_once(':').ok_or_else(|| format!("{s:?}: expected LO:HI"))?;
    let lo: f64 = a.trim().parse().map_err(|_| format!("{a:?} is not a number"))?;
    let hi: f64 = b.trim().parse().map_err(|_| format!("{b:?} is not a number"))?;
    Ok((lo, hi))
}

/// A resolved instance: its matrix and, when it came from points, the points.
#[derive(Debug)]
pub struct Instance {
    /// Human-readable description.
    pub name: String,
    /// Content id (printed with every result).
    pub id: String,
    /// Points, when the instance is a phase space.
    pub points: Option<Points>,
    /// The costs.
    pub matrix: CostMatrix,
    /// `path` for phase spaces, `tour` for TSPLIB files.
    pub default_objective: Objective,
    /// Cost specification, when built from points.
    pub spec: Option<CostSpec>,
}

impl InstanceArgs {
    /// Memory cap in bytes.
    pub fn limit(&self) -> Option<u128> {
        self.max_memory.map(|m| u128::from(m) << 20)
    }

    /// The cost specification (validated).
    pub fn spec(&self) -> Result<CostSpec> {
        CostSpec::new(self.model, self.cost, self.amax)
    }

    /// The points of a grid or points file (`None` for matrix sources).
    pub fn points(&self) -> Result<Option<(String, Points)>> {
        if let Some(p) = &self.points {
            let pts = points_csv::read(p)?;
            return Ok(Some((format!("points {}", p.display()), pts)));
        }
        if self.tsplib.is_some() || self.matrix.is_some() {
            return Ok(None);
        }
        let ranges = (!self.range.is_empty()).then_some(self.range.as_slice());
        let pts = Points::grid(self.dim, self.n, self.grid, self.seed, ranges)?;
        let kind = match self.grid {
            GridKind::Rect => "rect".to_string(),
            GridKind::Random => format!("random seed {}", self.seed),
        };
        Ok(Some((format!("{}D N={} {kind}", self.dim, self.n), pts)))
    }

    /// Resolves the instance and builds (or loads) its matrix.
    pub fn resolve(&self) -> Result<Instance> {
        if let Some(t) = &self.tsplib {
            let tl = tsplib::read(t)?;
            let id = tl.matrix.meta.instance_id.clone();
            return Ok(Instance { name: tl.name, id, points: None, matrix: tl.matrix, default_objective: Objective::Tour, spec: None });
        }
        if let Some(f) = &self.matrix {
            let m = file::load(f)?;
            let id = m.meta.instance_id.clone();
            let spec = match (m.meta.model, m.meta.cost) {
                (Some(model), Some(cost)) => Some(CostSpec { model, cost, amax: m.meta.amax }),
                _ => None,
            };
            return Ok(Instance {
                name: format!("matrix {}", f.display()),
                id,
                points: None,
                matrix: m,
                default_objective: Objective::Path,
                spec,
            });
        }
        let spec = self.spec()?;
        let (name, pts) = self.points()?.ok_or_else(|| Error::invalid("instance", "no instance given"))?;
        let matrix = build::build(&pts, &spec, self.limit())?;
        Ok(Instance {
            name: format!("{name} {}", spec.label()),
            id: pts.id(),
            points: Some(pts),
            matrix,
            default_objective: Objective::Path,
            spec: Some(spec),
        })
    }
}
