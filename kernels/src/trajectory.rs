//! Cubic point-to-point trajectories in phase space.
//!
//! A point of an m = 2k dimensional phase space is stored as `[x_1..x_k, v_1..v_k]`.
//! Between two points every axis follows a cubic with one shared duration `T`; acceleration
//! is linear in time, so the limit `|a| <= a_max` only has to hold at both ends.
//! With `u = 1/T` each end acceleration is a quadratic through the origin,
//! `q(u) = c u^2 + d u`, and the feasible set of `u` for one quadratic is `[0, lo] U [hi, top]`
//! (a gap appears when the parabola dips below `-a_max` before rising to `+a_max`).
//! The minimum time is `1 / u*` where `u*` is the largest `u` feasible for every quadratic.

/// End-acceleration quadratic `c u^2 + d u` normalised so that `c >= 0`,
/// reduced to its feasible set `[0, lo] U [hi, top]` (no gap when `lo == hi`).
#[derive(Clone, Copy, Debug)]
struct Window {
    lo: f64,
    hi: f64,
    top: f64,
}

#[inline(always)]
fn window(c: f64, d: f64, amax: f64) -> Window {
    debug_assert!(c >= 0.0);
    if c == 0.0 {
        let top = if d == 0.0 { f64::INFINITY } else { amax / d.abs() };
        return Window { lo: top, hi: top, top };
    }
    // Positive root of c u^2 + d u = amax, in the cancellation-free form.
    let top = 2.0 * amax / (d + (d * d + 4.0 * c * amax).sqrt());
    let disc = d * d - 4.0 * c * amax;
    if d < 0.0 && disc > 0.0 {
        // The parabola goes below -amax between the roots of c u^2 + d u + amax = 0.
        let s = disc.sqrt();
        let lo = 2.0 * amax / (-d + s);
        let hi = (-d + s) / (2.0 * c);
        Window { lo, hi, top }
    } else {
        Window { lo: top, hi: top, top }
    }
}

/// Largest `u` in the intersection of the windows.
#[inline(always)]
fn largest_feasible(ws: &[Window]) -> f64 {
    largest_feasible_origin(ws).0
}

/// Largest `u` in the intersection of the windows: start at the smallest top and drop to the
/// lower edge of any gap it falls into, until no gap contains it. Also says where the value
/// comes from: `2 w + 0` for window `w`'s top, `2 w + 1` for its gap's lower edge
/// (`usize::MAX` when no window bounds it).
#[inline(always)]
fn largest_feasible_origin(ws: &[Window]) -> (f64, usize) {
    let (mut u, mut at) = (f64::INFINITY, usize::MAX);
    for (i, w) in ws.iter().enumerate() {
        if w.top < u {
            (u, at) = (w.top, 2 * i);
        }
    }
    loop {
        let mut moved = false;
        for (i, w) in ws.iter().enumerate() {
            if u > w.lo && u < w.hi {
                (u, at) = (w.lo, 2 * i + 1);
                moved = true;
            }
        }
        if !moved {
            return (u, at);
        }
    }
}

/// Maximum number of position axes handled on the stack (m = 2k <= 32).
pub const MAX_AXES: usize = 16;

/// Exact minimum duration `T*` from `p` to `q` (each `[x_1..x_k, v_1..v_k]`) under
/// `|a| <= amax` on every axis. Returns `0.0` only when no motion is needed (same point at rest).
#[inline]
pub fn exact_min_time(p: &[f64], q: &[f64], k: usize, amax: f64) -> f64 {
    debug_assert!(k <= MAX_AXES);
    const NONE: Window = Window { lo: 0.0, hi: 0.0, top: 0.0 };
    // Up to 3 axes (the 2D and 6D spaces) on a small array: zeroing the full one for every arc
    // showed as a memset in profiles (2-3% of a 4,096-point random-grid build; criterion sees
    // no change beyond its noise).
    let u = if k <= 3 {
        let mut ws = [NONE; 6];
        fill_windows(p, q, k, amax, &mut ws);
        largest_feasible(&ws[..2 * k])
    } else {
        let mut ws = [NONE; 2 * MAX_AXES];
        fill_windows(p, q, k, amax, &mut ws);
        largest_feasible(&ws[..2 * k])
    };
    if u.is_infinite() {
        0.0
    } else {
        1.0 / u
    }
}

/// The two end-acceleration windows of every axis into `ws[..2 k]`.
#[inline(always)]
fn fill_windows(p: &[f64], q: &[f64], k: usize, amax: f64, ws: &mut [Window]) {
    for a in 0..k {
        let dx = q[a] - p[a];
        let (vi, vj) = (p[k + a], q[k + a]);
        // a(0) = 6 dx u^2 - 2 (2 vi + vj) u ; a(T) = -6 dx u^2 + 2 (vi + 2 vj) u.
        // Flip signs so that c >= 0: |q| <= amax is symmetric.
        let s = if dx < 0.0 { -1.0 } else { 1.0 };
        let c = 6.0 * dx.abs();
        ws[2 * a] = window(c, -2.0 * s * (2.0 * vi + vj), amax);
        ws[2 * a + 1] = window(c, -2.0 * s * (vi + 2.0 * vj), amax);
    }
}

/// One axis's two end-acceleration windows for a move `(x0, v0) -> (x1, v1)`: what
/// [`exact_min_time`] computes per axis, kept so that grids whose axes take few distinct
/// `(x, v)` states can tabulate them once per pair of states rather than once per arc.
#[derive(Clone, Copy, Debug)]
pub struct AxisWindows([Window; 2]);

impl AxisWindows {
    /// The values of `u = 1/T` at which this axis can set the duration: top and gap's lower
    /// edge of the first window, then of the second.
    pub fn edges(&self) -> [f64; 4] {
        [self.0[0].top, self.0[0].lo, self.0[1].top, self.0[1].lo]
    }
    /// The windows of the axis move `(x0, v0) -> (x1, v1)` under `|a| <= amax`.
    #[inline]
    pub fn new(x0: f64, v0: f64, x1: f64, v1: f64, amax: f64) -> AxisWindows {
        let mut ws = [Window { lo: 0.0, hi: 0.0, top: 0.0 }; 2];
        fill_windows(&[x0, v0], &[x1, v1], 1, amax, &mut ws);
        AxisWindows(ws)
    }
    /// The axis alone's minimum duration and the edge that sets it (0 or 2, as in
    /// [`edges`](Self::edges)) where its feasible `u` is one interval `[0, top]`; `None` where
    /// a gap of either window lies below the smaller top. Axes of this kind set an arc's
    /// duration without the gap search ([`longest_axis`]): on the 6D
    /// rectangular grids 601 of 625 state pairs per axis at N = 5, and all of them at N <= 3.
    #[inline]
    pub fn interval(&self) -> Option<(f64, usize)> {
        let [w0, w1] = self.0;
        // The first of equal tops, as `largest_feasible_origin` takes it.
        let (top, edge) = if w1.top < w0.top { (w1.top, 2) } else { (w0.top, 0) };
        // A gap (lo, hi) at or above the top holds no u <= top.
        let clear = |w: Window| w.lo == w.hi || w.lo >= top;
        // 1 / inf = 0: an axis at rest that stays.
        (clear(w0) && clear(w1)).then_some((1.0 / top, edge))
    }
}

/// Minimum duration from every axis's tabulated windows (`axes.len() <= 3`, the 2D and 6D
/// spaces): bit for bit what [`exact_min_time`] gives for the same moves.
#[inline]
pub fn min_time_of(axes: &[AxisWindows]) -> f64 {
    min_time_origin_of(axes).0
}

/// [`min_time_of`] and the edge that sets it: `4 a + e` for axis `a` and its edge `e` in the
/// order of [`AxisWindows::edges`] (`usize::MAX` when the duration is 0), so that a caller
/// can tabulate what depends on the duration per edge.
#[inline]
pub fn min_time_origin_of(axes: &[AxisWindows]) -> (f64, usize) {
    debug_assert!(axes.len() <= 3);
    let mut ws = [Window { lo: 0.0, hi: 0.0, top: 0.0 }; 6];
    for (a, w) in axes.iter().enumerate() {
        ws[2 * a] = w.0[0];
        ws[2 * a + 1] = w.0[1];
    }
    let (u, at) = largest_feasible_origin(&ws[..2 * axes.len()]);
    if u.is_infinite() {
        (0.0, usize::MAX)
    } else {
        // Window 2a + s's top is edge 2s of axis a, its lower edge 2s + 1.
        (1.0 / u, at)
    }
}

/// The first longest of the axes' own durations ([`AxisWindows::interval`], infinite for an
/// axis with a gap below its top) and its axis (`usize::MAX` when every duration is 0). Where
/// every duration is finite, no gap lies below the smallest top, so this is the arc's duration
/// bit for bit (`1 / min u = max 1 / u` under rounding), with no gap search and no division,
/// and the axis's interval edge gives it. An infinite result leaves the arc to the gap search.
#[inline(always)]
pub fn longest_axis(durations: impl IntoIterator<Item = f64>) -> (f64, usize) {
    let (mut t, mut at) = (0.0, usize::MAX);
    for (a, ta) in durations.into_iter().enumerate() {
        if ta > t {
            (t, at) = (ta, a);
        }
    }
    (t, at)
}

/// One row of a duration matrix on a grid whose axes take at most 256 states each: `out[j]`
/// is [`longest_axis`] of `rows[a][ids[j * k + a]]` over the `k = rows.len()` axes (1 to 3),
/// each entry an axis's own duration from the row's state, infinite where that state pair has
/// a gap below its top: the arc's duration, or infinite for the caller to fill by the gap
/// search. The tables hold 256 entries so that a state indexes them without a bounds check.
pub fn interval_row(rows: &[[f64; 256]], ids: &[u8], out: &mut [f64]) {
    match rows.len() {
        1 => durations_row::<1>(rows, ids, out),
        2 => durations_row::<2>(rows, ids, out),
        3 => durations_row::<3>(rows, ids, out),
        k => panic!("interval_row takes 1 to 3 axes, not {k}"),
    }
}

#[inline(always)]
fn durations_row<const K: usize>(rows: &[[f64; 256]], ids: &[u8], out: &mut [f64]) {
    let rows = &rows[..K];
    for (o, s) in out.iter_mut().zip(ids.chunks_exact(K)) {
        *o = longest_axis((0..K).map(|a| rows[a][s[a] as usize])).0;
    }
}

/// One row's per-axis energy tables for [`interval_row_energy`]: `terms[a][s * edges + id]`
/// is axis `a`'s energy from the row's state to state `s` at the duration of edge value `id`,
/// and `edge_ids[a][s]` the id of that pair's interval edge.
pub struct EnergyTables<'a> {
    /// Per axis, by state: the id of the interval's edge among the distinct edge values.
    pub edge_ids: &'a [[u32; 256]],
    /// Per axis, by state and edge id: the axis's energy.
    pub terms: &'a [&'a [f64]],
    /// Number of distinct edge values.
    pub edges: usize,
}

/// [`interval_row`] with each arc's energy beside its duration: `eout[j]` is the sum over the
/// axes, in axis order from 0.0, of their `terms` at the edge id of the first longest axis,
/// and 0 where the duration is 0. Where `tout[j]` is left infinite (an axis with a gap)
/// `eout[j]` is left as it was, for the caller.
pub fn interval_row_energy(rows: &[[f64; 256]], en: &EnergyTables<'_>, ids: &[u8], tout: &mut [f64], eout: &mut [f64]) {
    match rows.len() {
        1 => energy_row::<1>(rows, en, ids, tout, eout),
        2 => energy_row::<2>(rows, en, ids, tout, eout),
        3 => energy_row::<3>(rows, en, ids, tout, eout),
        k => panic!("interval_row_energy takes 1 to 3 axes, not {k}"),
    }
}

#[inline(always)]
fn energy_row<const K: usize>(rows: &[[f64; 256]], en: &EnergyTables<'_>, ids: &[u8], tout: &mut [f64], eout: &mut [f64]) {
    let (rows, edge_ids, terms) = (&rows[..K], &en.edge_ids[..K], &en.terms[..K]);
    for ((t, e), s) in tout.iter_mut().zip(eout.iter_mut()).zip(ids.chunks_exact(K)) {
        let (tm, b) = longest_axis((0..K).map(|a| rows[a][s[a] as usize]));
        *t = tm;
        if tm == f64::INFINITY {
            continue;
        }
        *e = if b == usize::MAX {
            0.0
        } else {
            let id = edge_ids[b][s[b] as usize] as usize;
            let mut sum = 0.0;
            for a in 0..K {
                sum += terms[a][s[a] as usize * en.edges + id];
            }
            sum
        };
    }
}

/// Exact energy `sum over axes of the integral of a(t)^2 over [0, T]` at duration `t`.
#[inline]
pub fn exact_energy(p: &[f64], q: &[f64], k: usize, t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let mut e = 0.0;
    for a in 0..k {
        e += axis_energy(q[a] - p[a], p[k + a], q[k + a], t);
    }
    e
}

/// One axis's share of [`exact_energy`]: the integral of a(t)^2 over `[0, t]` for the move by
/// `dx` from velocity `vi` to `vj` (`t > 0`).
#[inline(always)]
pub fn axis_energy(dx: f64, vi: f64, vj: f64, t: f64) -> f64 {
    let a2 = (3.0 * dx - (2.0 * vi + vj) * t) / (t * t);
    let a3 = ((vi + vj) * t - 2.0 * dx) / (t * t * t);
    4.0 * a2 * a2 * t + 12.0 * a2 * a3 * t * t + 12.0 * a3 * a3 * t * t * t
}

/// Exact arc: `(T*, energy at T*)`.
#[inline]
pub fn exact_arc(p: &[f64], q: &[f64], k: usize, amax: f64) -> (f64, f64) {
    let t = exact_min_time(p, q, k, amax);
    (t, exact_energy(p, q, k, t))
}

/// Largest end acceleration over all axes at duration `t` (exact cubic coefficients).
pub fn max_end_accel(p: &[f64], q: &[f64], k: usize, t: f64) -> f64 {
    let mut m: f64 = 0.0;
    for a in 0..k {
        let dx = q[a] - p[a];
        let (vi, vj) = (p[k + a], q[k + a]);
        let a0 = 6.0 * dx / (t * t) - 2.0 * (2.0 * vi + vj) / t;
        let a1 = -6.0 * dx / (t * t) + 2.0 * (vi + 2.0 * vj) / t;
        m = m.max(a0.abs()).max(a1.abs());
    }
    m
}

/// The published code's duration schedule: `(dt0, up, back, fine)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperSchedule {
    /// Starting duration.
    pub dt0: f64,
    /// Growth factor of the coarse search.
    pub up: f64,
    /// One step back after the coarse search.
    pub back: f64,
    /// Growth factor of the fine search.
    pub fine: f64,
}

impl PaperSchedule {
    /// 2D experiments: (0.2, 1.1, 0.9, 1.02).
    pub const TWO_D: PaperSchedule = PaperSchedule { dt0: 0.2, up: 1.1, back: 0.9, fine: 1.02 };
    /// 6D experiments: (1.5, 1.10, 0.9, 1.04).
    pub const SIX_D: PaperSchedule = PaperSchedule { dt0: 1.5, up: 1.10, back: 0.9, fine: 1.04 };
}

/// Cubic coefficients `(a2, a3)` in the published code's arithmetic.
#[inline(always)]
fn paper_coeffs(x0: f64, v0: f64, x1: f64, v1: f64, dt: f64) -> (f64, f64) {
    let dx = x1 - x0;
    let dv = v1 - v0;
    let b0 = dt;
    let b1 = dt * dt;
    let b2 = dt * dt * dt;
    let b3 = 2.0 * dt;
    let b4 = 3.0 * dt * dt;
    let a3 = (dv - (b3 / b1) * (dx - v0 * b0)) / (b4 - b2 * b3 / b1);
    let a2 = (dx - v0 * b0 - a3 * b2) / b1;
    (a2, a3)
}

/// The larger end acceleration of one axis's move at `dt`, in the published arithmetic.
#[inline(always)]
fn paper_axis_accel(x0: f64, v0: f64, x1: f64, v1: f64, dt: f64) -> f64 {
    let (a2, a3) = paper_coeffs(x0, v0, x1, v1, dt);
    let acc0 = 2.0 * a2 + 6.0 * a3 * 0.0;
    let acc1 = 2.0 * a2 + 6.0 * a3 * dt;
    0.0f64.max(acc0.abs()).max(acc1.abs())
}

/// Whether some axis exceeds `amax` at `dt`: the published test (the largest end acceleration
/// over all axes against the limit), which is the same as asking each axis on its own.
#[inline(always)]
fn paper_violated(p: &[f64], q: &[f64], k: usize, dt: f64, amax: f64) -> bool {
    (0..k).any(|a| paper_axis_accel(p[a], p[k + a], q[a], q[k + a], dt) > amax)
}

/// The published code's duration: grow by `up` until feasible, step back once, grow by `fine`.
pub fn paper_time(p: &[f64], q: &[f64], k: usize, amax: f64, s: PaperSchedule) -> f64 {
    let mut dt = s.dt0;
    while paper_violated(p, q, k, dt, amax) {
        dt *= s.up;
    }
    dt *= s.back;
    while paper_violated(p, q, k, dt, amax) {
        dt *= s.fine;
    }
    dt
}

/// Steps of the published duration search, as a table: `coarse[i]` is `dt0 * up^i` and
/// `fine[i][j]` is `coarse[i] * back * fine^j` (`j < FINE_STEPS`), each by the same repeated
/// multiplications as [`paper_time`], so the same bits.
pub struct PaperLadder {
    /// The coarse steps, `LADDER` of them.
    pub coarse: Vec<f64>,
    /// The first fine steps after each coarse one.
    pub fine: Vec<[f64; FINE_STEPS]>,
}

/// Coarse steps of [`PaperLadder`] (at 6D's 1.1 they reach 1.5 * 1.1^63, about 600 s; on
/// grids in [-1, 1] at a_max 2 durations stay below 5 s, and a search that goes past the
/// ladder, at a tiny a_max, runs per arc).
pub const LADDER: usize = 64;

impl PaperLadder {
    /// The ladder of a schedule.
    pub fn new(s: PaperSchedule) -> PaperLadder {
        let mut coarse = vec![0.0; LADDER];
        let mut dt = s.dt0;
        for c in &mut coarse {
            *c = dt;
            dt *= s.up;
        }
        let fine = coarse
            .iter()
            .map(|&c| {
                let mut f = [0.0; FINE_STEPS];
                let mut dt = c * s.back;
                for x in &mut f {
                    *x = dt;
                    dt *= s.fine;
                }
                f
            })
            .collect();
        PaperLadder { coarse, fine }
    }
}

/// Fine steps looked at by [`PaperAxisSteps`]: the fine search starts one step (0.9) below a
/// feasible coarse step and grows by 1.02-1.04, so it ends within about 6 steps unless it
/// steps past a narrow window; past these [`paper_time_of`] leaves the arc to the search.
pub const FINE_STEPS: usize = 16;

/// Where along a [`PaperLadder`] one axis's move keeps to the limit: bit `i` of `coarse` when
/// `coarse[i]` does, bit `j < FINE_STEPS` of `fine[i]` when `fine[i][j]` does (filled only for
/// the coarse steps `i <= hi` it keeps to the limit at; the others are never read).
#[derive(Clone, Debug)]
pub struct PaperAxisSteps {
    coarse: u64,
    fine: [u16; LADDER],
}

impl PaperAxisSteps {
    /// The steps of the move `(x0, v0) -> (x1, v1)`, fine steps after coarse steps up to `hi`.
    pub fn new(x0: f64, v0: f64, x1: f64, v1: f64, amax: f64, ladder: &PaperLadder, hi: usize) -> PaperAxisSteps {
        let ok = |dt: f64| paper_axis_accel(x0, v0, x1, v1, dt) <= amax;
        let mask = |steps: &[f64]| steps.iter().enumerate().fold(0u64, |m, (b, &dt)| if ok(dt) { m | 1 << b } else { m });
        let coarse = mask(&ladder.coarse);
        let mut fine = [0u16; LADDER];
        for (i, f) in fine.iter_mut().enumerate().take(hi.min(LADDER - 1) + 1) {
            if coarse >> i & 1 == 1 {
                *f = mask(&ladder.fine[i]) as u16;
            }
        }
        PaperAxisSteps { coarse, fine }
    }
    /// The first coarse step this move keeps to the limit at (`LADDER` if none).
    pub fn first_coarse(&self) -> usize {
        self.coarse.trailing_zeros() as usize
    }
}

/// [`paper_time`] from the axes' steps: the first coarse step where every axis keeps to the
/// limit, then the first fine step after it where they all do. `None` where the search leaves
/// the table (past `hi` or the ladder's end): then [`paper_time`] must run.
#[inline]
pub fn paper_time_of(axes: &[&PaperAxisSteps], ladder: &PaperLadder, hi: usize) -> Option<f64> {
    paper_step_of(axes, hi).map(|(i, j)| ladder.fine[i][j])
}

/// Where [`paper_time_of`] ends on the ladder: `(i, j)` for the duration `ladder.fine[i][j]`
/// (so that tables per step can be read at it).
#[inline]
pub fn paper_step_of(axes: &[&PaperAxisSteps], hi: usize) -> Option<(usize, usize)> {
    let i = axes.iter().fold(u64::MAX, |m, a| m & a.coarse).trailing_zeros() as usize;
    if i > hi || i >= LADDER {
        return None;
    }
    let j = axes.iter().fold(u16::MAX, |m, a| m & a.fine[i]).trailing_zeros() as usize;
    (j < FINE_STEPS).then_some((i, j))
}

/// The published code's 2D energy: `T * mean a(t)^2` over the 21 samples `t = i T / 20`.
pub fn paper_energy_2d(p: &[f64], q: &[f64], dt: f64) -> f64 {
    let (a2, a3) = paper_coeffs(p[0], p[1], q[0], q[1], dt);
    let mut c = 0.0;
    for i in 0..=20u32 {
        let t = if i == 20 { dt } else { dt * f64::from(i) / 20.0 };
        let a = 2.0 * a2 + 6.0 * a3 * t;
        c += dt * a * a / 21.0;
    }
    c
}

/// The published code's 6D (and general k) energy: per axis only the first three of its 20
/// samples `t = i T / 19` are used, each weighted `T / 3`.
pub fn paper_energy_nd(p: &[f64], q: &[f64], k: usize, dt: f64) -> f64 {
    let mut c = 0.0;
    for a in 0..k {
        for term in paper_axis_energy_terms(p[a], p[k + a], q[a], q[k + a], dt) {
            c += term;
        }
    }
    c
}

/// One axis's three terms of [`paper_energy_nd`], in the order they are added (so that a sum
/// of tabulated terms, from 0.0 in that order, has the same bits).
#[inline]
pub fn paper_axis_energy_terms(x0: f64, v0: f64, x1: f64, v1: f64, dt: f64) -> [f64; 3] {
    let (a2, a3) = paper_coeffs(x0, v0, x1, v1, dt);
    [0u32, 1, 2].map(|i| {
        let t = dt * f64::from(i) / 19.0;
        let acc = 2.0 * a2 + 6.0 * a3 * t;
        dt * acc * acc / 3.0
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_interval_window_takes_the_short_branch() {
        let t = exact_min_time(&[0.0, 1.0], &[0.1, 1.0], 1, 2.0);
        assert!((t - 0.09690).abs() < 5e-5, "{t}");
        assert!(max_end_accel(&[0.0, 1.0], &[0.1, 1.0], 1, t) <= 2.0 + 1e-9);
    }

    /// Tabulated per-axis windows give the very same duration as the direct computation,
    /// on moves with gaps in their windows, at rest and across axes.
    #[test]
    fn tabulated_windows_match_the_direct_time() {
        let vals = [-1.0, -0.3, 0.0, 0.1, 0.7, 1.0];
        let (mut checked, mut intervals) = (0, 0);
        for &x0 in &vals {
            for &v0 in &vals {
                for &x1 in &vals {
                    for &v1 in &vals {
                        let (p, q) = ([x0, 0.2, -0.5, v0, v1, 0.0], [x1, x0, -0.5, v1, 0.3, 0.0]);
                        let axes: Vec<_> = (0..3).map(|a| AxisWindows::new(p[a], p[3 + a], q[a], q[3 + a], 2.0)).collect();
                        for k in 1..=3 {
                            let (pk, qk): (Vec<f64>, Vec<f64>) = (
                                p[..k].iter().chain(&p[3..3 + k]).copied().collect(),
                                q[..k].iter().chain(&q[3..3 + k]).copied().collect(),
                            );
                            let t = exact_min_time(&pk, &qk, k, 2.0);
                            assert_eq!(min_time_of(&axes[..k]).to_bits(), t.to_bits());
                            // The origin names an edge whose u gives the same duration.
                            let (t2, at) = min_time_origin_of(&axes[..k]);
                            assert_eq!(t2.to_bits(), t.to_bits());
                            // Where every axis is one interval, the shortcut gives the same
                            // duration, and an edge that gives it.
                            if let Some(tops) = axes[..k].iter().map(AxisWindows::interval).collect::<Option<Vec<_>>>() {
                                let (t3, b) = longest_axis(tops.iter().map(|&(ta, _)| ta));
                                assert_eq!(t3.to_bits(), t.to_bits());
                                match b {
                                    usize::MAX => assert_eq!(t, 0.0),
                                    b => assert_eq!((1.0 / axes[b].edges()[tops[b].1]).to_bits(), t.to_bits()),
                                }
                                intervals += 1;
                            }
                            if at == usize::MAX {
                                assert_eq!(t, 0.0);
                            } else {
                                assert_eq!((1.0 / axes[at / 4].edges()[at % 4]).to_bits(), t.to_bits());
                            }
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 3 * 6usize.pow(4));
        assert!(intervals > checked / 2 && intervals < checked, "{intervals} of {checked} moves with interval axes");
    }

    /// A row of durations from 256-entry per-axis tables is, arc for arc, the duration of the
    /// gap search where every axis is an interval, and infinite (left to the caller) where
    /// some axis is not; with 1, 2 and 3 axes.
    #[test]
    fn interval_rows_match_the_gap_search() {
        let vals = [-1.0, -0.3, 0.0, 0.1, 0.7, 1.0];
        let states: Vec<(f64, f64)> = vals.iter().flat_map(|&x| vals.iter().map(move |&v| (x, v))).collect();
        let (mut exact, mut left) = (0, 0);
        for (from, k) in [(0, 1), (7, 2), (20, 3), (35, 3)] {
            // Axis a's row starts from state `from + a`; the points take every combination of
            // states, as a grid's do.
            let windows: Vec<Vec<AxisWindows>> = (0..k)
                .map(|a| {
                    let (x0, v0) = states[(from + a) % states.len()];
                    states.iter().map(|&(x1, v1)| AxisWindows::new(x0, v0, x1, v1, 2.0)).collect()
                })
                .collect();
            let mut rows = vec![[f64::INFINITY; 256]; k];
            for (row, w) in rows.iter_mut().zip(&windows) {
                for (r, w) in row.iter_mut().zip(w) {
                    *r = w.interval().map_or(f64::INFINITY, |(t, _)| t);
                }
            }
            let s = states.len();
            let points = s.pow(k as u32);
            let ids: Vec<u8> = (0..points).flat_map(|j| (0..k).map(move |a| (j / s.pow(a as u32) % s) as u8)).collect();
            let mut out = vec![0.0; points];
            interval_row(&rows, &ids, &mut out);
            for (j, &t) in out.iter().enumerate() {
                let axes: Vec<AxisWindows> = (0..k).map(|a| windows[a][ids[j * k + a] as usize]).collect();
                if axes.iter().all(|w| w.interval().is_some()) {
                    assert_eq!(t.to_bits(), min_time_of(&axes).to_bits(), "{k} axes, point {j}");
                    exact += 1;
                } else {
                    assert_eq!(t, f64::INFINITY, "{k} axes, point {j}");
                    left += 1;
                }
            }
        }
        assert!(exact > 1000 && left > 100, "{exact} arcs from the tables, {left} left to the gap search");
    }

    /// The tabulated published search gives the very same duration as the search itself, for
    /// both schedules and 1 to 3 axes; past `hi` it says so rather than guess.
    #[test]
    fn tabulated_paper_steps_match_the_published_search() {
        let vals = [-1.0, -0.3, 0.0, 0.1, 0.7, 1.0];
        let (mut checked, mut left) = (0, 0);
        for s in [PaperSchedule::TWO_D, PaperSchedule::SIX_D] {
            let ladder = PaperLadder::new(s);
            for hi in [2, LADDER - 1] {
                for &x0 in &vals {
                    for &v0 in &vals {
                        for &x1 in &vals {
                            for &v1 in &vals {
                                let (p, q) = ([x0, 0.2, -0.5, v0, v1, 0.0], [x1, x0, -0.5, v1, 0.3, 0.0]);
                                let axes: Vec<_> =
                                    (0..3).map(|a| PaperAxisSteps::new(p[a], p[3 + a], q[a], q[3 + a], 2.0, &ladder, hi)).collect();
                                for k in 1..=3 {
                                    let (pk, qk): (Vec<f64>, Vec<f64>) = (
                                        p[..k].iter().chain(&p[3..3 + k]).copied().collect(),
                                        q[..k].iter().chain(&q[3..3 + k]).copied().collect(),
                                    );
                                    let refs: Vec<&PaperAxisSteps> = axes[..k].iter().collect();
                                    match paper_time_of(&refs, &ladder, hi) {
                                        Some(t) => {
                                            assert_eq!(t.to_bits(), paper_time(&pk, &qk, k, 2.0, s).to_bits());
                                            checked += 1;
                                        }
                                        None => {
                                            assert!(hi < LADDER - 1, "left the full table");
                                            left += 1;
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        assert!(checked > 3 * 6usize.pow(4) && left > 0, "{checked} checked, {left} left to the search");
    }

    #[test]
    fn resting_point_to_itself_costs_nothing() {
        assert_eq!(exact_min_time(&[0.3, 0.0], &[0.3, 0.0], 1, 2.0), 0.0);
        // A moving point must leave and come back: a loop of positive duration.
        assert!(exact_min_time(&[0.3, 0.2], &[0.3, 0.2], 1, 2.0) > 0.0);
    }
}
