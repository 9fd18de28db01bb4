//! Streaming summary of a stream of costs: count, mean, sd, min, max, and a histogram over a
//! fixed range (values outside are clamped into the end bins). Quantiles come from the
//! histogram (accurate to a bin width) or exactly from kept samples.
//!
//! ```
//! use phasetsp::stats::Distribution;
//! let mut d = Distribution::new(0.0, 10.0, 10);
//! for v in [1.0, 2.0, 3.0] { d.push(v); }
//! let s = d.summary();
//! assert_eq!(s.count, 3);
//! assert!((s.mean - 2.0).abs() < 1e-12);
//! ```

/// Accumulator. Sums are kept relative to `shift` (the range's midpoint) to limit cancellation.
#[derive(Clone, Debug)]
pub struct Distribution {
    count: u64,
    shift: f64,
    sum: f64,
    sumsq: f64,
    min: f64,
    max: f64,
    lo: f64,
    hi: f64,
    scale: f64,
    bins: Vec<u64>,
    /// Two more lanes of counts for [`Distribution::push6`], `[lane * bins + b]`: neighbouring
    /// leaves of an enumeration fall in the same bin, and three lanes break the chain of
    /// dependent increments. Folded into `bins` wherever counts are read.
    spare: Vec<u64>,
}

/// A finished summary (JSON: `count`, `mean`, `sd`, `min`, `max`, `histogram`, `quantiles`).
#[derive(Clone, Debug, serde::Serialize, PartialEq)]
pub struct Summary {
    /// Number of values.
    pub count: u64,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n - 1).
    pub sd: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Histogram over `[lo, hi]`.
    pub histogram: Histogram,
    /// Quantiles at 0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99 (from the histogram).
    pub quantiles: Vec<(f64, f64)>,
}

/// Equal-width bins over `[lo, hi]`.
#[derive(Clone, Debug, serde::Serialize, PartialEq)]
pub struct Histogram {
    /// Left edge of the first bin.
    pub lo: f64,
    /// Right edge of the last bin.
    pub hi: f64,
    /// Counts.
    pub counts: Vec<u64>,
}

impl Distribution {
    /// An empty accumulator with `bins` bins over `[lo, hi]`.
    pub fn new(lo: f64, hi: f64, bins: usize) -> Distribution {
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, lo + 0.5) };
        Distribution {
            count: 0,
            shift: 0.5 * (lo + hi),
            sum: 0.0,
            sumsq: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            lo,
            hi,
            scale: bins.max(1) as f64 / (hi - lo),
            bins: vec![0; bins.max(1)],
            spare: Vec::new(),
        }
    }

    /// Adds one value.
    #[inline]
    pub fn push(&mut self, v: f64) {
        self.count += 1;
        let d = v - self.shift;
        self.sum += d;
        self.sumsq += d * d;
        self.min = self.min.min(v);
        self.max = self.max.max(v);
        let nb = self.bins.len();
        if nb == 1 {
            self.bins[0] += 1;
            return;
        }
        // Negative and NaN saturate to bin 0 in the cast; large values clamp to the last bin.
        let b = (((v - self.lo) * self.scale) as usize).min(nb - 1);
        self.bins[b] += 1;
    }

    /// Adds six values at once: the same result as six [`Distribution::push`]es up to the
    /// rounding of the sums, which are reduced as a tree (short dependency chains: the
    /// exhaustive enumeration's inner loop).
    #[inline(always)]
    pub fn push6(&mut self, v: &[f64; 6]) {
        let nb = self.bins.len();
        self.count += 6;
        let d = v.map(|x| x - self.shift);
        self.sum += ((d[0] + d[1]) + (d[2] + d[3])) + (d[4] + d[5]);
        self.sumsq += ((d[0] * d[0] + d[1] * d[1]) + (d[2] * d[2] + d[3] * d[3])) + (d[4] * d[4] + d[5] * d[5]);
        let lo6 = v[0].min(v[1]).min(v[2].min(v[3])).min(v[4].min(v[5]));
        let hi6 = v[0].max(v[1]).max(v[2].max(v[3])).max(v[4].max(v[5]));
        self.min = self.min.min(lo6);
        self.max = self.max.max(hi6);
        if nb == 1 {
            self.bins[0] += 6;
            return;
        }
        let bin = |x: f64| (((x - self.lo) * self.scale) as usize).min(nb - 1);
        if self.spare.is_empty() {
            self.spare = vec![0; 2 * nb];
        }
        for (k, &x) in v.iter().enumerate() {
            let b = bin(x);
            match k % 3 {
                0 => self.bins[b] += 1,
                lane => self.spare[(lane - 1) * nb + b] += 1,
            }
        }
    }

    /// Counts per bin.
    fn counts(&self) -> Vec<u64> {
        let nb = self.bins.len();
        let mut c = self.bins.clone();
        for (k, &x) in self.spare.iter().enumerate() {
            c[k % nb] += x;
        }
        c
    }

    /// Merges another accumulator with the same range and bins.
    pub fn merge(&mut self, o: &Distribution) {
        debug_assert_eq!(self.bins.len(), o.bins.len());
        let delta = o.shift - self.shift;
        // Re-express o's sums around self.shift.
        self.sumsq += o.sumsq + 2.0 * delta * o.sum + delta * delta * o.count as f64;
        self.sum += o.sum + delta * o.count as f64;
        self.count += o.count;
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
        for (a, b) in self.bins.iter_mut().zip(o.counts()) {
            *a += b;
        }
    }

    /// Number of values so far.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The summary.
    pub fn summary(&self) -> Summary {
        let n = self.count as f64;
        let mean_d = if self.count > 0 { self.sum / n } else { 0.0 };
        let var = if self.count > 1 { ((self.sumsq - n * mean_d * mean_d) / (n - 1.0)).max(0.0) } else { 0.0 };
        let qs = [0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99];
        let counts = self.counts();
        let quantiles = qs.iter().map(|&q| (q, self.quantile_in(&counts, q))).collect();
        Summary {
            count: self.count,
            mean: if self.count > 0 { self.shift + mean_d } else { f64::NAN },
            sd: var.sqrt(),
            min: self.min,
            max: self.max,
            histogram: Histogram { lo: self.lo, hi: self.hi, counts },
            quantiles,
        }
    }

    /// Quantile from the histogram (linear within the bin), clamped to [min, max].
    pub fn quantile(&self, q: f64) -> f64 {
        self.quantile_in(&self.counts(), q)
    }

    fn quantile_in(&self, counts: &[u64], q: f64) -> f64 {
        if self.count == 0 {
            return f64::NAN;
        }
        let target = q * self.count as f64;
        let w = (self.hi - self.lo) / counts.len() as f64;
        let mut acc = 0.0;
        for (b, &c) in counts.iter().enumerate() {
            let next = acc + c as f64;
            if next >= target && c > 0 {
                let frac = (target - acc) / c as f64;
                return (self.lo + w * (b as f64 + frac)).clamp(self.min, self.max);
            }
            acc = next;
        }
        self.max
    }
}

/// Summary of a slice, with `bins` bins over its own range.
pub fn summarize(values: &[f64], bins: usize) -> Summary {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if values.is_empty() { (0.0, 1.0) } else { (lo, hi) };
    let mut d = Distribution::new(lo, hi, bins);
    for &v in values {
        d.push(v);
    }
    d.summary()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_at_once_equals_six_one_by_one() {
        for bins in [1, 7, 100] {
            let (mut one, mut six) = (Distribution::new(-2.0, 3.0, bins), Distribution::new(-2.0, 3.0, bins));
            let mut x = 0.37f64;
            for _ in 0..500 {
                let mut v = [0.0; 6];
                for e in &mut v {
                    x = (x * 997.0 + 0.123).fract();
                    *e = -2.5 + 6.0 * x; // some outside the range: clamped
                    one.push(*e);
                }
                six.push6(&v);
            }
            let (a, b) = (one.summary(), six.summary());
            assert_eq!(a.count, b.count);
            assert_eq!((a.min, a.max), (b.min, b.max));
            assert_eq!(a.histogram.counts, b.histogram.counts);
            assert!((a.mean - b.mean).abs() < 1e-12 && (a.sd - b.sd).abs() < 1e-12);
            assert_eq!(a.quantiles, b.quantiles);
            // And merging folds the extra lanes in.
            let mut m = Distribution::new(-2.0, 3.0, bins);
            m.merge(&six);
            assert_eq!(m.summary().histogram.counts, a.histogram.counts);
        }
    }
}
