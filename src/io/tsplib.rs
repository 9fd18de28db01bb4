//! TSPLIB `EXPLICIT` / `FULL_MATRIX` files (ATSP, and TSP given as a full matrix).
//!
//! Weights are read as one token stream of n*n numbers (rows wrap arbitrarily); the diagonal
//! holds placeholders meaning "no self-loop" and is ignored. Written files use integers when
//! every cost is integral (or when a `scale` is given), else shortest round-trip decimals.
//!
//! ```
//! let text = "NAME: t\nTYPE: ATSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\n\
//!             EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n9999 3\n4 9999\nEOF\n";
//! let t = phasetsp::io::tsplib::parse(text, "t.atsp".as_ref()).unwrap();
//! assert_eq!(t.matrix.get(0, 1), 3.0);
//! ```

use crate::error::{write_atomic, Error, Result};
use crate::matrix::{CostMatrix, MatrixMeta};
use crate::space::grid::matrix_id;
use std::path::Path;

/// A parsed TSPLIB instance.
#[derive(Debug)]
pub struct Tsplib {
    /// The NAME field (or the file stem).
    pub name: String,
    /// The costs.
    pub matrix: CostMatrix,
}

/// Largest DIMENSION accepted (a 32 GiB matrix).
pub const MAX_DIMENSION: usize = 65_536;

/// Reads a TSPLIB file.
pub fn read(path: &Path) -> Result<Tsplib> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, path)
}

/// Parses TSPLIB text; `path` is only used in messages.
pub fn parse(text: &str, path: &Path) -> Result<Tsplib> {
    let err = |line: usize, msg: String| Error::Parse { path: path.to_path_buf(), line, msg };
    let mut name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let mut dim: Option<usize> = None;
    let (mut ewt, mut ewf) = (false, false);
    let mut lines = text.lines().enumerate();
    let mut section_line = None;
    for (ln, raw) in lines.by_ref() {
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        let (key, value) = match line.split_once(':') {
            Some((k, v)) => (k.trim().to_ascii_uppercase(), v.trim().to_string()),
            None => (line.to_ascii_uppercase(), String::new()),
        };
        match key.as_str() {
            "NAME" => name = value,
            "TYPE" => {
                let t = value.to_ascii_uppercase();
                if t != "ATSP" && t != "TSP" {
                    return Err(err(ln + 1, format!("TYPE {value} is not supported (ATSP or TSP)")));
                }
            }
            "DIMENSION" => {
                let d: usize = value.parse().map_err(|_| err(ln + 1, format!("DIMENSION {value:?} is not a positive integer")))?;
                if d == 0 || d > MAX_DIMENSION {
                    return Err(err(ln + 1, format!("DIMENSION {d} must be in 1..={MAX_DIMENSION}")));
                }
                if dim.replace(d).is_some() {
                    return Err(err(ln + 1, "DIMENSION given twice".into()));
                }
            }
            // The one value of each that is read here, refused at its line (coordinates,
            // EUC_2D and the like, would otherwise fail later at an unknown NODE_COORD_SECTION).
            "EDGE_WEIGHT_TYPE" | "EDGE_WEIGHT_FORMAT" => {
                let (want, seen) = if key == "EDGE_WEIGHT_TYPE" { ("EXPLICIT", &mut ewt) } else { ("FULL_MATRIX", &mut ewf) };
                if !value.eq_ignore_ascii_case(want) {
                    return Err(err(ln + 1, format!("{key} {value:?} is not supported ({want} only)")));
                }
                *seen = true;
            }
            "EDGE_WEIGHT_SECTION" => {
                section_line = Some(ln + 1);
                break;
            }
            "EOF" => break,
            "COMMENT" | "CAPACITY" | "DISPLAY_DATA_TYPE" | "NODE_COORD_TYPE" => {}
            _ if key.starts_with(|c: char| c.is_ascii_digit() || c == '-') => {
                return Err(err(ln + 1, "weights found before EDGE_WEIGHT_SECTION (missing section header?)".into()))
            }
            _ => return Err(err(ln + 1, format!("unknown keyword {key:?}"))),
        }
    }
    let n = dim.ok_or_else(|| err(0, "missing DIMENSION".into()))?;
    for (key, seen, want) in [("EDGE_WEIGHT_TYPE", ewt, "EXPLICIT"), ("EDGE_WEIGHT_FORMAT", ewf, "FULL_MATRIX")] {
        if !seen {
            return Err(err(0, format!("missing {key} ({want} expected)")));
        }
    }
    let start = section_line.ok_or_else(|| err(0, "missing EDGE_WEIGHT_SECTION".into()))?;
    let want = n * n;
    let mut data = Vec::with_capacity(want);
    let mut ended = false;
    'outer: for (ln, raw) in lines {
        for tok in raw.split_whitespace() {
            if tok.eq_ignore_ascii_case("EOF") {
                ended = true;
                break 'outer;
            }
            if data.len() == want {
                return Err(err(ln + 1, format!("more than DIMENSION^2 = {want} weights (found {tok:?})")));
            }
            let v: f64 = tok.parse().map_err(|_| err(ln + 1, format!("weight {tok:?} is not a number")))?;
            if !v.is_finite() {
                return Err(err(ln + 1, format!("weight {tok:?} is not finite")));
            }
            data.push(v);
        }
    }
    if data.len() < want {
        return Err(err(
            start,
            format!(
                "EDGE_WEIGHT_SECTION has {} weights, DIMENSION {n} needs {want}{}",
                data.len(),
                if ended { "" } else { " (file truncated?)" }
            ),
        ));
    }
    let id = {
        let mut d = data.clone();
        for i in 0..n {
            d[i * n + i] = 0.0;
        }
        matrix_id(&d)
    };
    let matrix = CostMatrix::from_vec(n, data, MatrixMeta::external(&id))?;
    Ok(Tsplib { name, matrix })
}

/// Writes `m` as a TSPLIB ATSP FULL_MATRIX file. With `scale`, costs are multiplied by it and
/// rounded to integers (for integer-only solvers); otherwise integral matrices are written as
/// integers and others as shortest round-trip decimals.
pub fn write(m: &CostMatrix, name: &str, scale: Option<f64>, path: &Path) -> Result<()> {
    if let Some(s) = scale {
        if !(s.is_finite() && s > 0.0) {
            return Err(Error::invalid("scale", format!("{s}: must be finite and > 0")));
        }
    }
    let n = m.n();
    // Integers written from f64 are exact up to 2^53, the diagonal (ten times the largest
    // cost) included.
    const EXACT: f64 = 9_007_199_254_740_992.0;
    let integral = scale.is_some() || m.data().iter().all(|v| v.fract() == 0.0 && v.abs() * 10.0 < EXACT);
    let max = m.data().iter().fold(0.0f64, |a, &b| a.max(b.abs())) * scale.unwrap_or(1.0);
    let diag = if max < 9_999_999.0 { 9_999_999.0 } else { (max * 10.0).ceil() };
    if let Some(s) = scale.filter(|_| diag >= EXACT) {
        return Err(Error::invalid(
            "scale",
            format!("{s}: the largest scaled cost is {max:e} (its diagonal {diag:e}), beyond 2^53, where integers are no longer exact"),
        ));
    }
    write_atomic(path, |w| {
        writeln!(w, "NAME: {name}")?;
        writeln!(w, "TYPE: ATSP")?;
        writeln!(
            w,
            "COMMENT: written by phasetsp; instance {}{}",
            m.meta.instance_id,
            scale.map(|s| format!("; costs scaled by {s} and rounded")).unwrap_or_default()
        )?;
        writeln!(w, "DIMENSION: {n}")?;
        writeln!(w, "EDGE_WEIGHT_TYPE: EXPLICIT")?;
        writeln!(w, "EDGE_WEIGHT_FORMAT: FULL_MATRIX")?;
        writeln!(w, "EDGE_WEIGHT_SECTION")?;
        for i in 0..n {
            let mut line = String::new();
            for j in 0..n {
                if j > 0 {
                    line.push(' ');
                }
                let v = if i == j { diag } else { m.get(i, j) * scale.unwrap_or(1.0) };
                if integral {
                    line.push_str(&format!("{}", v.round() as i64));
                } else {
                    line.push_str(&format!("{v}"));
                }
            }
            writeln!(w, "{line}")?;
        }
        writeln!(w, "EOF")
    })
}
