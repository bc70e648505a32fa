//! Vector kernels of the stage solves: eight-lane sums and extrema (they
//! vectorise), the restoration of the amount, the weighted RMS norm of the
//! error control, and the smallest step that still moves the time.
#![allow(clippy::needless_range_loop)] // index loops over several arrays read clearer in numerical kernels

/// Sum with eight independent accumulators (vectorises; rounding about
/// `sqrt(N / 8) eps` relative). Conservation does not accumulate this error:
/// every stage is pulled back to the same total.
pub(crate) fn sum8(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = v.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..8 {
            acc[k] += c[k];
        }
    }
    let mut s = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for &x in rest {
        s += x;
    }
    s
}

/// `(sum x, sum |d|)` in one pass, eight lanes each.
fn sum8_pair(x: &[f64], d: &[f64]) -> (f64, f64) {
    let mut a = [0.0f64; 8];
    let mut b = [0.0f64; 8];
    let cx = x.chunks_exact(8);
    let cd = d.chunks_exact(8);
    let (rx, rd) = (cx.remainder(), cd.remainder());
    for (p, q) in cx.zip(cd) {
        for k in 0..8 {
            a[k] += p[k];
            b[k] += q[k].abs();
        }
    }
    let fold = |v: [f64; 8]| ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]));
    let (mut sa, mut sb) = (fold(a), fold(b));
    for (p, q) in rx.iter().zip(rd) {
        sa += p;
        sb += q.abs();
    }
    (sa, sb)
}

/// `x += d`; returns `(max |d|, mean (d w)^2)` from eight independent lanes,
/// NaN when an increment is not finite.
pub(crate) fn add_and_measure(x: &mut [f64], d: &[f64], w: &[f64]) -> (f64, f64) {
    let mut m = [0.0f64; 8];
    let mut s2 = [0.0f64; 8];
    let mut bad = [false; 8];
    let n = x.len().max(1);
    let mut xc = x.chunks_exact_mut(8);
    let mut dc = d.chunks_exact(8);
    let mut wc = w.chunks_exact(8);
    for ((xs, ds), ws) in (&mut xc).zip(&mut dc).zip(&mut wc) {
        for k in 0..8 {
            xs[k] += ds[k];
            let a = ds[k].abs();
            bad[k] |= !a.is_finite();
            m[k] = if a > m[k] { a } else { m[k] };
            let b = a * ws[k];
            s2[k] += b * b;
        }
    }
    let mut any_bad = bad.iter().any(|&b| b);
    let mut dm = m.iter().copied().fold(0.0f64, f64::max);
    let mut ss: f64 = s2.iter().sum();
    for ((xi, &di), &wi) in xc
        .into_remainder()
        .iter_mut()
        .zip(dc.remainder())
        .zip(wc.remainder())
    {
        *xi += di;
        any_bad |= !di.is_finite();
        dm = dm.max(di.abs());
        ss += (di * wi) * (di * wi);
    }
    if any_bad {
        (f64::NAN, f64::NAN)
    } else {
        (dm, ss / n as f64)
    }
}

/// `(min, max)` of `v` with eight independent lanes (NaN compares false and
/// is skipped: finiteness is checked through the sums of [`conserve`]).
pub(crate) fn min_max(v: &[f64]) -> (f64, f64) {
    let mut lo = [f64::INFINITY; 8];
    let mut hi = [f64::NEG_INFINITY; 8];
    let chunks = v.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..8 {
            lo[k] = if c[k] < lo[k] { c[k] } else { lo[k] };
            hi[k] = if c[k] > hi[k] { c[k] } else { hi[k] };
        }
    }
    let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..8 {
        a = a.min(lo[k]);
        b = b.max(hi[k]);
    }
    for &x in rest {
        a = a.min(x);
        b = b.max(x);
    }
    (a, b)
}

/// Restores `sum x = total`, the amount of the initial state, which every
/// stage `x - s f(x) = rhs` keeps exactly in exact arithmetic (the fluxes
/// telescope and the stage weights sum to one), against the rounding of a
/// solve whose matrix has entries of size `s |J|` (up to 1e7 for one huge
/// step) and of the flux sums: the defect, far below the solve's own
/// rounding error, is spread in proportion to the last increment `delta`
/// (cells the step did not touch stay exactly as they were), so the amount
/// never drifts.
pub(crate) fn conserve(total: f64, x: &mut [f64], delta: &[f64]) {
    let (sx, w) = sum8_pair(x, delta);
    let defect = total - sx;
    // nothing to restore below the rounding of the sum itself
    if defect.abs() <= 4.0 * f64::EPSILON * total.abs() {
        return;
    }
    if w > 0.0 && w.is_finite() {
        let k = defect / w;
        for (xi, d) in x.iter_mut().zip(delta) {
            *xi += k * d.abs();
        }
    } else {
        let k = defect / x.len() as f64;
        for xi in x.iter_mut() {
            *xi += k;
        }
    }
}

/// Whether a step of `h` seconds from time `t` is too small to move `t`:
/// h < 1e-15 |t| (a few units in the last place of t, as SciPy's
/// `min_step = 10 |nextafter(t) - t|`), or h below 1e-300 s. Relative to
/// the current time, not to the end of the run: a step of 1e-5 s is fine
/// at t = 0 on the way to t = 1e12 s (found in a review: `kiln predict
/// --until 1e12` failed at t = 0 with "step size 1e-5 s underflows").
pub(crate) fn underflows(h: f64, t: f64) -> bool {
    h < 1e-15 * t.abs() || h < 1e-300
}

/// Weighted RMS norm of `e` with weights `atol + rtol max(|a|, |b|)`.
pub(crate) fn wrms(e: &[f64], a: &[f64], b: &[f64], rt: f64, at: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..e.len() {
        let w = at + rt * a[i].abs().max(b[i].abs());
        let r = e[i] / w;
        s += r * r;
    }
    (s / e.len() as f64).sqrt()
}
