//! The library's error type: every failure names what was wrong.

use std::path::PathBuf;

/// Everything that can go wrong in the library. The binary prints these and exits non-zero.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter value is out of range; names the parameter.
    #[error("invalid {param}: {msg}")]
    Invalid {
        /// The parameter's name as the user spells it.
        param: &'static str,
        /// What is wrong with it.
        msg: String,
    },
    /// A file could not be parsed.
    #[error("{}: {}{msg}", .path.display(), at_line(*.line))]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number (0 when not known or not one line's fault: then not printed).
        line: usize,
        /// What is wrong.
        msg: String,
    },
    /// Too much memory would be needed; nothing was allocated.
    #[error("{what} needs {need} but only {avail} is allowed or available")]
    Memory {
        /// What was about to be allocated.
        what: String,
        /// Human-readable size needed.
        need: String,
        /// Human-readable size available.
        avail: String,
    },
    /// A path or tour is not a permutation of the instance's points.
    #[error("invalid path: {0}")]
    Path(String),
    /// An input/output error on a named file. The OS error is part of the message, not a
    /// `source`: the binary prints the whole chain, which would repeat it.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        cause: std::io::Error,
    },
    /// A search was asked to do more than it safely can.
    #[error("{0}")]
    Refused(String),
}

/// Result alias for the library.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(param: &'static str, msg: impl Into<String>) -> Self {
        Error::Invalid { param, msg: msg.into() }
    }
    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), cause: source }
    }
}

/// Formats a byte count as KiB/MiB/GiB.
pub fn human_bytes(b: u128) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB"];
    let mut v = b as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    format!("{v:.1} {}", units[u])
}

/// Bytes of memory the system reports available (MemAvailable), if known.
pub fn available_memory() -> Option<u128> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = s.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u128 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Refuses `need` bytes for `what` when above `limit` (or available memory when `None`).
pub fn check_memory(what: &str, need: u128, limit: Option<u128>) -> Result<()> {
    let avail = limit.or_else(available_memory);
    if let Some(a) = avail {
        if need > a {
            return Err(Error::Memory { what: what.to_string(), need: human_bytes(need), avail: human_bytes(a) });
        }
    }
    Ok(())
}

/// Writes a file through a temporary file in the same folder and renames it into place, so
/// that no half-written output is ever left behind.
pub fn write_atomic(path: &std::path::Path, f: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>) -> Result<()> {
    use std::io::Write;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(&dir).map_err(|e| Error::io(&dir, e))?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        f(&mut w).map_err(|e| Error::io(path, e))?;
        w.flush().map_err(|e| Error::io(path, e))?;
    }
    // Temporary files are private (0600); the output gets ordinary permissions.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(0o644));
    }
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// `line N: ` for a known line, nothing for 0.
fn at_line(line: usize) -> String {
    if line == 0 {
        String::new()
    } else {
        format!("line {line}: ")
    }
}
