//! Points as CSV: a header line, then one point per line (`x1..xk,v1..vk`).
//!
//! ```
//! let p = phasetsp::io::points_csv::parse("x1,v1\n0.5,-1\n-0.5,1\n", "p.csv".as_ref()).unwrap();
//! assert_eq!(p.len(), 2);
//! ```

use crate::error::{write_atomic, Error, Result};
use crate::space::Points;
use std::path::Path;

/// Column names for an m-dimensional space.
pub fn header(m: usize) -> String {
    let k = m / 2;
    let pos = (1..=k).map(|a| format!("x{a}"));
    let vel = (1..=k).map(|a| format!("v{a}"));
    pos.chain(vel).collect::<Vec<_>>().join(",")
}

/// Writes points with a header (temp file, then rename).
pub fn write(p: &Points, path: &Path) -> Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "{}", header(p.dim()))?;
        for i in 0..p.len() {
            let row: Vec<String> = p.point(i).iter().map(|c| format!("{c}")).collect();
            writeln!(w, "{}", row.join(","))?;
        }
        Ok(())
    })
}

/// Reads a points file.
pub fn read(path: &Path) -> Result<Points> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, path)
}

/// Parses points CSV text; `path` is only used in messages.
pub fn parse(text: &str, path: &Path) -> Result<Points> {
    let err = |line: usize, msg: String| Error::Parse { path: path.to_path_buf(), line, msg };
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let (_, head) = lines.next().ok_or_else(|| err(1, "empty file (need a header line)".into()))?;
    let m = head.split(',').count();
    if m < 2 || m % 2 != 0 {
        return Err(err(1, format!("header has {m} columns: need an even number >= 2 (positions then velocities)")));
    }
    let mut coords = Vec::new();
    for (ln, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != m {
            return Err(err(ln + 1, format!("{} fields, header has {m}", fields.len())));
        }
        for f in fields {
            let v: f64 = f.parse().map_err(|_| err(ln + 1, format!("{f:?} is not a number")))?;
            if !v.is_finite() {
                return Err(err(ln + 1, format!("{f:?} is not finite")));
            }
            coords.push(v);
        }
    }
    if coords.is_empty() {
        return Err(err(2, "no points".into()));
    }
    Points::new(m, coords)
}
