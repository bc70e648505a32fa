//! The Fourier series of the step problem.
//!
//! With `x = z + L/2`, `x0 = z0 + L/2` and `q = pi^2 D t / L^2`,
//!
//! ```text
//! C(z, t) = x0/L + sum_{n>=1} (2/(n pi)) sin(n pi x0/L) cos(n pi x/L) exp(-n^2 q).
//! ```
//!
//! For `z0 = 0` only odd `n = 2k - 1` survive and this is the paper's
//! Eq. (Axial:eq_profile), `C = 1/2 - (2/pi) sum_k sin((2k-1) pi z/L)
//! exp(-(2k-1)^2 q) / (2k-1)` ([`paper_eq_profile`]).
//!
//! Tail bound after `K` terms, `|cos| <= 1`, `|sin| <= 1`:
//! `sum_{n>K} (2/(n pi)) e^{-n^2 q} <= 2 e^{-(K+1)^2 q} / ((K+1) pi (1 - e^{-(2K+3) q}))`,
//! since successive terms shrink at least by `e^{-(2K+3) q}`. A slice
//! average over width `w` multiplies each term by at most
//! `min(1, 2L/(n pi w))`.

use super::StepSolution;
use std::f64::consts::PI;

/// Rigorous bound on the truncation error after `k` terms (slice width
/// `width_m`, 0 for point values).
pub fn tail_bound(s: &StepSolution, t: f64, k: usize, width_m: f64) -> f64 {
    let q = PI * PI * s.d_m2_s * t / (s.length_m * s.length_m);
    let n1 = (k + 1) as f64;
    let ratio = (-(2.0 * k as f64 + 3.0) * q).exp();
    if ratio >= 1.0 {
        return f64::INFINITY;
    }
    let mut b = 2.0 * (-n1 * n1 * q).exp() / (n1 * PI * (1.0 - ratio));
    if width_m > 0.0 {
        b *= (2.0 * s.length_m / (n1 * PI * width_m)).min(1.0);
    }
    b
}

/// The number of terms the tail bound needs for accuracy `tol` (capped at 10^7).
pub fn terms_for(s: &StepSolution, t: f64, tol: f64, width_m: f64) -> usize {
    if t <= 0.0 {
        return usize::MAX;
    }
    let q = PI * PI * s.d_m2_s * t / (s.length_m * s.length_m);
    // Start near the answer: e^{-K^2 q} ~ tol.
    let mut k = ((-tol.ln()).max(0.0) / q).sqrt().floor() as usize;
    k = k.saturating_sub(3).min(10_000_000);
    while k > 0 && tail_bound(s, t, k - 1, width_m) <= tol {
        k -= 1;
    }
    while tail_bound(s, t, k, width_m) > tol && k < 10_000_000 {
        k += 1;
    }
    k
}

/// `C(z, t)` from the first `k` terms.
pub fn point(s: &StepSolution, z: f64, t: f64, k: usize) -> f64 {
    let l = s.length_m;
    let x = z + 0.5 * l;
    let x0 = s.interface_m + 0.5 * l;
    let q = PI * PI * s.d_m2_s * t / (l * l);
    let mut c = x0 / l;
    for n in 1..=k {
        let nf = n as f64;
        let a = 2.0 / (nf * PI) * (nf * PI * x0 / l).sin();
        c += a * (nf * PI * x / l).cos() * (-nf * nf * q).exp();
    }
    c
}

/// The average of `C(., t)` over `[a, b]` from the first `k` terms.
pub fn average(s: &StepSolution, a: f64, b: f64, t: f64, k: usize) -> f64 {
    let l = s.length_m;
    let (xa, xb) = (a + 0.5 * l, b + 0.5 * l);
    let x0 = s.interface_m + 0.5 * l;
    let q = PI * PI * s.d_m2_s * t / (l * l);
    let (xm, hw) = (0.5 * (xa + xb), 0.5 * (xb - xa));
    let mut c = x0 / l;
    for n in 1..=k {
        let kn = n as f64 * PI / l;
        let amp = 2.0 / (n as f64 * PI) * (kn * x0).sin() * (-(n as f64).powi(2) * q).exp();
        // mean of cos(kn x) over [xa, xb] = cos(kn xm) sin(kn hw) / (kn hw), no cancellation
        let mean = if hw > 0.0 {
            (kn * xm).cos() * (kn * hw).sin() / (kn * hw)
        } else {
            (kn * xm).cos()
        };
        c += amp * mean;
    }
    c
}

/// `C(z, t)` and `dC/dD` from the first `k` terms.
pub fn point_dd(s: &StepSolution, z: f64, t: f64, k: usize) -> (f64, f64) {
    let l = s.length_m;
    let x = z + 0.5 * l;
    let x0 = s.interface_m + 0.5 * l;
    let q = PI * PI * s.d_m2_s * t / (l * l);
    let dq = PI * PI * t / (l * l); // dq/dD
    let (mut c, mut dc) = (x0 / l, 0.0);
    for n in 1..=k {
        let nf = n as f64;
        let term = 2.0 / (nf * PI)
            * (nf * PI * x0 / l).sin()
            * (nf * PI * x / l).cos()
            * (-nf * nf * q).exp();
        c += term;
        dc -= nf * nf * dq * term;
    }
    (c, dc)
}

/// The average over `[a, b]` and its derivative in D from the first `k` terms.
pub fn average_dd(s: &StepSolution, a: f64, b: f64, t: f64, k: usize) -> (f64, f64) {
    let l = s.length_m;
    let (xa, xb) = (a + 0.5 * l, b + 0.5 * l);
    let x0 = s.interface_m + 0.5 * l;
    let q = PI * PI * s.d_m2_s * t / (l * l);
    let dq = PI * PI * t / (l * l);
    let (xm, hw) = (0.5 * (xa + xb), 0.5 * (xb - xa));
    let (mut c, mut dc) = (x0 / l, 0.0);
    for n in 1..=k {
        let nf = n as f64;
        let kn = nf * PI / l;
        let amp = 2.0 / (nf * PI) * (kn * x0).sin() * (-nf * nf * q).exp();
        let mean = if hw > 0.0 {
            (kn * xm).cos() * (kn * hw).sin() / (kn * hw)
        } else {
            (kn * xm).cos()
        };
        c += amp * mean;
        dc -= nf * nf * dq * amp * mean;
    }
    (c, dc)
}

/// Values and D-derivatives at the centres of `slices` equal slices
/// (`width_m = 0`: point values; otherwise averages over that width), with
/// the time factors computed once and `cos(n k x)` by the Chebyshev
/// recurrence: no transcendental function per term and point.
pub fn many_dd(
    s: &StepSolution,
    t: f64,
    k: usize,
    slices: usize,
    width_m: f64,
    out: &mut [(f64, f64)],
) {
    let l = s.length_m;
    let x0 = s.interface_m + 0.5 * l;
    let q = PI * PI * s.d_m2_s * t / (l * l);
    let dq = PI * PI * t / (l * l);
    let hw = 0.5 * width_m;
    // per-term amplitude (with the slice-mean factor) and its D-derivative factor
    let amp: Vec<(f64, f64)> = (1..=k)
        .map(|n| {
            let nf = n as f64;
            let kn = nf * PI / l;
            let mean = if hw > 0.0 {
                (kn * hw).sin() / (kn * hw)
            } else {
                1.0
            };
            let a = 2.0 / (nf * PI) * (kn * x0).sin() * (-nf * nf * q).exp() * mean;
            (a, -nf * nf * dq * a)
        })
        .collect();
    let w = l / slices as f64;
    for (j, o) in out.iter_mut().enumerate().take(slices) {
        let x = (j as f64 + 0.5) * w; // slice centre, measured from -L/2
        let th = PI * x / l;
        let c1 = th.cos();
        let (mut cm1, mut cn) = (1.0, c1); // cos(0), cos(th)
        let (mut c, mut dc) = (x0 / l, 0.0);
        for &(a, da) in &amp {
            c += a * cn;
            dc += da * cn;
            let next = 2.0 * c1 * cn - cm1;
            cm1 = cn;
            cn = next;
        }
        *o = (c, dc);
    }
}

/// The paper's Eq. (Axial:eq_profile) verbatim (interface at `z = 0`), `k` terms.
pub fn paper_eq_profile(length_m: f64, d_m2_s: f64, z: f64, t: f64, k: usize) -> f64 {
    let l = length_m;
    let mut s = 0.0;
    for j in 1..=k {
        let m = (2 * j - 1) as f64;
        s += (-(m * m) * PI * PI * d_m2_s * t / (l * l)).exp() * (m * PI * z / l).sin() / m;
    }
    0.5 - 2.0 / PI * s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn general_series_reduces_to_the_papers_equation() {
        let s = StepSolution::paper(7.0, 0.022).unwrap();
        for &t in &[0.5, 10.0, 50.0] {
            for i in 0..15 {
                let z = -3.5 + 0.5 * i as f64;
                let a = point(&s, z, t, 400);
                let b = paper_eq_profile(7.0, 0.022, z, t, 200);
                assert!((a - b).abs() < 1e-13, "{a} {b}");
            }
        }
    }

    #[test]
    fn tail_bound_is_an_upper_bound() {
        let s = StepSolution::new(7.0, 0.022, 0.7).unwrap();
        for &t in &[0.3, 5.0, 60.0] {
            for &k in &[1usize, 3, 8, 20] {
                let exact = point(&s, 1.1, t, 5000);
                let err = (point(&s, 1.1, t, k) - exact).abs();
                assert!(
                    err <= tail_bound(&s, t, k, 0.0) * (1.0 + 1e-12) + 1e-15,
                    "t {t} k {k}"
                );
                let ea = (average(&s, 0.9, 1.4, t, k) - average(&s, 0.9, 1.4, t, 5000)).abs();
                assert!(ea <= tail_bound(&s, t, k, 0.5) * (1.0 + 1e-12) + 1e-15);
            }
        }
    }
}
