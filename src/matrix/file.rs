//! The binary matrix format, memory-mapped on load so that large matrices are never copied.
//!
//! Layout (little-endian): a 64-byte header, then `n * n` f64 row-major.
//!
//! | bytes | field |
//! |---|---|
//! | 0..8 | magic `PHTSPMAT` |
//! | 8..12 | version (1) |
//! | 12..16 | element size in bytes (8 = f64) |
//! | 16..24 | n |
//! | 24 | cost model (0 exact, 1 paper, 255 none) |
//! | 25 | cost (0 time, 1 energy, 255 none) |
//! | 32..40 | a_max (f64) |
//! | 40..48 | instance id (8 ASCII hex digits) |

use super::{CostMatrix, MatrixMeta};
use crate::cost::{CostKind, Model};
use crate::error::{write_atomic, Error, Result};
use std::path::Path;

const MAGIC: &[u8; 8] = b"PHTSPMAT";
const VERSION: u32 = 1;
const HEADER: usize = 64;

/// Writes `m` to `path` (through a temporary file, renamed into place).
pub fn save(m: &CostMatrix, path: &Path) -> Result<()> {
    let mut h = [0u8; HEADER];
    h[0..8].copy_from_slice(MAGIC);
    h[8..12].copy_from_slice(&VERSION.to_le_bytes());
    h[12..16].copy_from_slice(&8u32.to_le_bytes());
    h[16..24].copy_from_slice(&(m.n() as u64).to_le_bytes());
    h[24] = match m.meta.model {
        Some(Model::Exact) => 0,
        Some(Model::Paper) => 1,
        None => 255,
    };
    h[25] = match m.meta.cost {
        Some(CostKind::Time) => 0,
        Some(CostKind::Energy) => 1,
        None => 255,
    };
    h[32..40].copy_from_slice(&m.meta.amax.to_le_bytes());
    let id = m.meta.instance_id.as_bytes();
    let l = id.len().min(8);
    h[40..40 + l].copy_from_slice(&id[..l]);
    write_atomic(path, |w| {
        w.write_all(&h)?;
        for row in m.data().chunks(1 << 16) {
            w.write_all(bytemuck::cast_slice(row))?;
        }
        Ok(())
    })
}

/// Memory-maps a matrix file, checking its header, size and entries.
pub fn load(path: &Path) -> Result<CostMatrix> {
    let bad = |msg: String| Error::Parse { path: path.to_path_buf(), line: 0, msg };
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    // SAFETY (of the mapping, not of Rust memory): the file must not be truncated while in use;
    // that is the documented contract of memmap2 and of this format's users.
    let map = unsafe { memmap2::Mmap::map(&f) }.map_err(|e| Error::io(path, e))?;
    if map.len() < HEADER || &map[0..8] != MAGIC {
        return Err(bad("not a phasetsp matrix file (bad magic)".into()));
    }
    let u32_at = |o: usize| u32::from_le_bytes(map[o..o + 4].try_into().unwrap());
    if u32_at(8) != VERSION {
        return Err(bad(format!("unsupported version {}", u32_at(8))));
    }
    if u32_at(12) != 8 {
        return Err(bad(format!("unsupported element size {} (only f64)", u32_at(12))));
    }
    let n = u64::from_le_bytes(map[16..24].try_into().unwrap()) as usize;
    let want = CostMatrix::bytes_for(n).map(|b| b + HEADER as u128);
    if want != Some(map.len() as u128) {
        let need = want.map_or("more than any file can hold".to_string(), |b| format!("{b} bytes"));
        return Err(bad(format!("file is {} bytes, but n = {n} needs {need}", map.len())));
    }
    let model = match map[24] {
        0 => Some(Model::Exact),
        1 => Some(Model::Paper),
        _ => None,
    };
    let cost = match map[25] {
        0 => Some(CostKind::Time),
        1 => Some(CostKind::Energy),
        _ => None,
    };
    let amax = f64::from_le_bytes(map[32..40].try_into().unwrap());
    let id: String = map[40..48].iter().take_while(|&&b| b != 0).map(|&b| b as char).collect();
    let meta = MatrixMeta { model, cost, amax, instance_id: id };
    CostMatrix::from_map(n, map, HEADER, meta)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A saved matrix loads back bit for bit; every damaged copy is refused with a message
    /// naming what is wrong (never a panic, never a matrix of garbage).
    #[test]
    fn damaged_files_are_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let n = 3;
        let data: Vec<f64> = (0..n * n).map(|k| if k % (n + 1) == 0 { 0.0 } else { 1.0 + k as f64 / 8.0 }).collect();
        let m = CostMatrix::from_vec(n, data.clone(), MatrixMeta::external("abcd1234")).unwrap();
        let good = dir.path().join("m.bin");
        save(&m, &good).unwrap();
        let back = load(&good).unwrap();
        assert_eq!(back.data(), &data[..]);
        assert_eq!(back.meta.instance_id, "abcd1234");
        let bytes = std::fs::read(&good).unwrap();
        let nan_at = HEADER + 8;
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (bytes[..bytes.len() - 5].to_vec(), "file is 131 bytes, but n = 3 needs 136 bytes"),
            ([&bytes[..], &[0u8; 8]].concat(), "file is 144 bytes"),
            (bytes[..20].to_vec(), "bad magic"),
            ([b"PHTSPMAX", &bytes[8..]].concat(), "bad magic"),
            ([&bytes[..8], &2u32.to_le_bytes(), &bytes[12..]].concat(), "unsupported version 2"),
            ([&bytes[..12], &4u32.to_le_bytes(), &bytes[16..]].concat(), "unsupported element size 4"),
            ([&bytes[..16], &u64::MAX.to_le_bytes(), &bytes[24..]].concat(), "more than any file can hold"),
            ([&bytes[..nan_at], &f64::NAN.to_le_bytes(), &bytes[nan_at + 8..]].concat(), "entry (0, 1) is NaN"),
        ];
        for (k, (b, want)) in cases.iter().enumerate() {
            let p = dir.path().join(format!("bad{k}.bin"));
            std::fs::write(&p, b).unwrap();
            let e = load(&p).err().unwrap_or_else(|| panic!("case {k} loaded")).to_string();
            assert!(e.contains(want), "case {k}: {e:?} should mention {want:?}");
        }
    }
}
