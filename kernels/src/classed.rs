//! Costs that take few distinct values, stored as one byte per arc.
//!
//! A rectangular-grid time matrix takes a dozen distinct values (6D N=3: 12). Stored as an
//! index into a table of those values it returns the very same `f64`s, bit for bit, from an
//! eighth of the memory: 533 KB for 730 nodes, which stays in a core's L2 cache where the
//! 4.3 MB of `f64`s does not, and local search reads it at random.
//!
//! ```
//! use phasetsp_kernels::classed::Classed;
//! use phasetsp_kernels::path_cost::{ArcCost, Dense};
//! let m = [0.0, 1.5, 2.0, 1.5, 0.0, 1.5, 2.0, 1.5, 0.0];
//! let d = Dense { c: &m, n: 3 };
//! let k = Classed::new(&d).unwrap();
//! assert_eq!(k.values().len(), 3);
//! assert_eq!(k.c(0, 2).to_bits(), d.c(0, 2).to_bits());
//! ```

use crate::path_cost::ArcCost;

/// Most distinct values a [`Classed`] matrix holds (one byte per index).
pub const MAX_VALUES: usize = 256;

/// A dense matrix as byte indices into a table of its distinct values.
#[derive(Clone, Debug)]
pub struct Classed {
    idx: Vec<u8>,
    /// The distinct values, padded to `MAX_VALUES`: indexed by a byte, a lookup needs no bounds
    /// check: ILS on 6D N=3 time makes the same kicks in 5% fewer instructions (cachegrind,
    /// 20,000 kicks) and 3.6% less time (6 runs of 60,000 kicks, one thread, interleaved).
    table: Box<[f64; MAX_VALUES]>,
    count: usize,
    n: usize,
}

impl Classed {
    /// The same costs as `c` (dummy node included, if it has one); `None` when they take more
    /// than [`MAX_VALUES`] distinct values (compared bit for bit, so `0.0` and `-0.0` differ).
    /// One pass on one thread; [`Classed::classify_rows`], [`Classed::join`] and
    /// [`Classed::remap`] split the same work into blocks of rows for a caller's threads.
    pub fn new<C: ArcCost>(c: &C) -> Option<Classed> {
        let n = c.len();
        let mut idx = vec![0; n * n];
        let values = Self::classify_rows(c, 0, &mut idx)?;
        Some(Self::from_parts(idx, values, n))
    }

    /// Classifies the whole rows of `c` that `out` holds, from row `first` on, as indices into
    /// a table of their own distinct values, in order of first appearance (the table is
    /// returned); `None` past [`MAX_VALUES`] values.
    pub fn classify_rows<C: ArcCost>(c: &C, first: usize, out: &mut [u8]) -> Option<Vec<f64>> {
        let n = c.len();
        let mut values: Vec<f64> = Vec::new();
        let mut row = vec![0.0; n];
        // Value bits -> index + 1 (0: empty), open addressing at most a quarter full: a 4,097
        // node matrix (16.8 M entries) takes tens of milliseconds, not a linear search each.
        let mut slots = vec![(0u64, 0u16); 4 * MAX_VALUES];
        let mask = slots.len() - 1;
        // Runs of equal entries are common: the last value is checked first.
        let (mut last_bits, mut last) = (f64::NAN.to_bits(), None::<u8>);
        for (r, dst) in out.chunks_exact_mut(n.max(1)).enumerate() {
            c.row(first + r, &mut row);
            for (&v, o) in row.iter().zip(dst) {
                let b = v.to_bits();
                if let Some(k) = last.filter(|_| b == last_bits) {
                    *o = k;
                    continue;
                }
                let mut h = (b.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40) as usize & mask;
                let k = loop {
                    match slots[h] {
                        (key, k) if k > 0 && key == b => break (k - 1) as u8,
                        (_, 0) => {
                            if values.len() == MAX_VALUES {
                                return None;
                            }
                            values.push(v);
                            slots[h] = (b, values.len() as u16);
                            break (values.len() - 1) as u8;
                        }
                        _ => h = (h + 1) & mask,
                    }
                };
                (last_bits, last) = (b, Some(k));
                *o = k;
            }
        }
        Some(values)
    }

    /// Joins the tables of consecutive blocks of rows (in row order) into one, in order of
    /// first appearance, the table one pass would make; with, per block, the map from its
    /// indices to the joined table's. `None` past [`MAX_VALUES`] values.
    pub fn join(tables: &[Vec<f64>]) -> Option<(Vec<f64>, Vec<[u8; MAX_VALUES]>)> {
        let mut values: Vec<f64> = Vec::new();
        let mut maps = Vec::with_capacity(tables.len());
        for t in tables {
            let mut map = [0u8; MAX_VALUES];
            for (k, &v) in t.iter().enumerate() {
                let at = match values.iter().position(|x| x.to_bits() == v.to_bits()) {
                    Some(at) => at,
                    None if values.len() == MAX_VALUES => return None,
                    None => {
                        values.push(v);
                        values.len() - 1
                    }
                };
                map[k] = at as u8;
            }
            maps.push(map);
        }
        Some((values, maps))
    }

    /// Rewrites a block's indices through its map from [`Classed::join`].
    pub fn remap(out: &mut [u8], map: &[u8; MAX_VALUES]) {
        if map.iter().enumerate().all(|(k, &m)| m as usize == k) {
            return;
        }
        out.iter_mut().for_each(|o| *o = map[*o as usize]);
    }

    /// The matrix of `n x n` indices `idx` into `values` (at most [`MAX_VALUES`]).
    pub fn from_parts(idx: Vec<u8>, values: Vec<f64>, n: usize) -> Classed {
        assert!(values.len() <= MAX_VALUES && idx.len() == n * n, "{} values, {} indices for n = {n}", values.len(), idx.len());
        let mut table = Box::new([0.0; MAX_VALUES]);
        table[..values.len()].copy_from_slice(&values);
        Classed { idx, table, count: values.len(), n }
    }

    /// The distinct values, in order of first appearance.
    pub fn values(&self) -> &[f64] {
        &self.table[..self.count]
    }

    /// Rows `first..` of the transpose into `out` (whole rows of `n` indices): `out[r * n + c]`
    /// is the index of `c -> first + r`. Tiles of 128 x 128 keep their source lines in L1 (16 KB),
    /// and within them blocks of 8 x 8 move as eight `u64`s each way ([`transpose8`]): 2.8x
    /// the speed of a byte at a time (criterion `transpose`; tiles of 64: 2.5x). A caller's
    /// threads take blocks of rows ([`Classed::transposed_parts`] joins them).
    pub fn transpose_rows(&self, first: usize, out: &mut [u8]) {
        const TILE: usize = 128;
        let n = self.n;
        let rows = out.len() / n.max(1);
        let src = |c: usize, r: usize| self.idx[c * n + first + r];
        for r0 in (0..rows).step_by(TILE) {
            let r1 = (r0 + TILE).min(rows);
            for c0 in (0..n).step_by(TILE) {
                let c1 = (c0 + TILE).min(n);
                let mut r = r0;
                while r + 8 <= r1 {
                    let mut c = c0;
                    while c + 8 <= c1 {
                        // Eight source rows c.., eight bytes each from column first + r.
                        let mut block = [0u64; 8];
                        for (k, b) in block.iter_mut().enumerate() {
                            let at = (c + k) * n + first + r;
                            *b = u64::from_le_bytes(self.idx[at..at + 8].try_into().expect("8 bytes"));
                        }
                        for (k, b) in transpose8(block).into_iter().enumerate() {
                            let at = (r + k) * n + c;
                            out[at..at + 8].copy_from_slice(&b.to_le_bytes());
                        }
                        c += 8;
                    }
                    for rr in r..r + 8 {
                        for cc in c..c1 {
                            out[rr * n + cc] = src(cc, rr);
                        }
                    }
                    r += 8;
                }
                for rr in r..r1 {
                    for cc in c0..c1 {
                        out[rr * n + cc] = src(cc, rr);
                    }
                }
            }
        }
    }

    /// The transpose from its rows as [`Classed::transpose_rows`] filled them (`idx`, all
    /// `n x n` of them): the same table of values.
    pub fn transposed_parts(&self, idx: Vec<u8>) -> Classed {
        assert_eq!(idx.len(), self.n * self.n, "a transpose of n = {}", self.n);
        Classed { idx, table: self.table.clone(), count: self.count, n: self.n }
    }
}

/// The transpose of an 8 x 8 byte matrix held as eight little-endian rows: byte `j` of row `k`
/// of the result is byte `k` of row `j`. Three rounds swap 4 x 4, 2 x 2 and 1 x 1 blocks
/// across the diagonal with masks.
pub fn transpose8(rows: [u64; 8]) -> [u64; 8] {
    // Pack as a 64-byte matrix in one u64 per row; swap blocks of half, quarter, eighth width.
    let mut m = rows;
    // 4 x 4 blocks: the upper-right block of rows 0..4 (bytes 4..8) with the lower-left of
    // rows 4..8 (bytes 0..4).
    for i in 0..4 {
        let (a, b) = (m[i], m[i + 4]);
        let t = ((a >> 32) ^ b) & 0x0000_0000_FFFF_FFFF;
        m[i] = a ^ (t << 32);
        m[i + 4] = b ^ t;
    }
    for base in [0, 4] {
        for i in base..base + 2 {
            let (a, b) = (m[i], m[i + 2]);
            let t = ((a >> 16) ^ b) & 0x0000_FFFF_0000_FFFF;
            m[i] = a ^ (t << 16);
            m[i + 2] = b ^ t;
        }
    }
    for i in (0..8).step_by(2) {
        let (a, b) = (m[i], m[i + 1]);
        let t = ((a >> 8) ^ b) & 0x00FF_00FF_00FF_00FF;
        m[i] = a ^ (t << 8);
        m[i + 1] = b ^ t;
    }
    m
}

impl ArcCost for Classed {
    const ENTRY_BYTES: usize = 1;
    #[inline(always)]
    fn len(&self) -> usize {
        self.n
    }
    #[inline(always)]
    fn c(&self, i: usize, j: usize) -> f64 {
        self.table[self.idx[i * self.n + j] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path_cost::WithDummy;

    /// Every entry, the dummy's included, comes back bit for bit; one value too many refuses.
    #[test]
    fn same_costs_bit_for_bit_and_refuses_too_many_values() {
        let n = 20;
        let m: Vec<f64> = (0..n * n).map(|k| ((k * 7919) % 97) as f64 * 0.1 + 1e-3).collect();
        let d = WithDummy { c: &m, n };
        let k = Classed::new(&d).unwrap();
        assert_eq!(k.len(), n + 1);
        for i in 0..=n {
            for j in 0..=n {
                assert_eq!(k.c(i, j).to_bits(), d.c(i, j).to_bits(), "{i} {j}");
            }
        }
        // 97 residues and the dummy's zero.
        assert_eq!(k.values().len(), 98);
        let n = 17;
        let many: Vec<f64> = (0..n * n).map(|k| k as f64).collect();
        assert!(Classed::new(&crate::path_cost::Dense { c: &many, n }).is_none(), "{} values", n * n);
        let fits: Vec<f64> = (0..n * n).map(|k| (k % MAX_VALUES) as f64).collect();
        assert_eq!(Classed::new(&crate::path_cost::Dense { c: &fits, n }).unwrap().values().len(), MAX_VALUES);
    }

    /// Blocks of rows classified apart, joined and remapped, give the one-pass matrix exactly,
    /// table order included; too many values across blocks refuse.
    #[test]
    fn blocks_join_to_the_one_pass_matrix() {
        let n = 23;
        let m: Vec<f64> = (0..n * n).map(|k| ((k * 7919) % 61) as f64 * 0.25).collect();
        let d = WithDummy { c: &m, n };
        let one = Classed::new(&d).unwrap();
        let big = n + 1;
        for rows in [1, 5, 7, big] {
            let mut idx = vec![0; big * big];
            let tables: Vec<Vec<f64>> =
                idx.chunks_mut(rows * big).enumerate().map(|(b, out)| Classed::classify_rows(&d, b * rows, out).unwrap()).collect();
            let (values, maps) = Classed::join(&tables).unwrap();
            for (out, map) in idx.chunks_mut(rows * big).zip(&maps) {
                Classed::remap(out, map);
            }
            let k = Classed::from_parts(idx, values, big);
            assert_eq!(k.values(), one.values(), "{rows} rows per block");
            assert_eq!(k.idx, one.idx, "{rows} rows per block");
        }
        // 200 values in each of two blocks, 400 in all.
        let n = 20;
        let many: Vec<f64> = (0..n * n).map(|k| k as f64).collect();
        let d = crate::path_cost::Dense { c: &many, n };
        let mut idx = vec![0; n * n];
        let tables: Vec<Vec<f64>> =
            idx.chunks_mut(10 * n).enumerate().map(|(b, out)| Classed::classify_rows(&d, b * 10, out).unwrap()).collect();
        assert!(Classed::join(&tables).is_none());
    }

    /// `transpose8` is the byte transpose, and `transpose_rows` fills any block of rows with
    /// the transpose, for sizes on and off the 8 x 8 and 64 x 64 grids (a block of 8 bytes
    /// read from the wrong row or column fails here).
    #[test]
    fn blocks_of_rows_are_the_transpose() {
        let rows: [u64; 8] = std::array::from_fn(|k| u64::from_le_bytes(std::array::from_fn(|j| (8 * k + j) as u8)));
        let t = transpose8(rows);
        for (k, row) in t.iter().enumerate() {
            for (j, b) in row.to_le_bytes().into_iter().enumerate() {
                assert_eq!(b as usize, 8 * j + k, "({k}, {j})");
            }
        }
        for n in [1, 7, 8, 9, 16, 63, 64, 65, 130, 137] {
            let idx: Vec<u8> = (0..n * n).map(|k| ((k * 31 + k / n) % 251) as u8).collect();
            let k = Classed::from_parts(idx.clone(), (0..251).map(f64::from).collect(), n);
            for block in [1, 3, 8, 64, n] {
                let mut out = vec![0u8; n * n];
                for (b, part) in out.chunks_mut(block * n).enumerate() {
                    k.transpose_rows(b * block, part);
                }
                for r in 0..n {
                    for c in 0..n {
                        assert_eq!(out[r * n + c], idx[c * n + r], "n = {n}, blocks of {block}: ({r}, {c})");
                    }
                }
            }
        }
    }
}
