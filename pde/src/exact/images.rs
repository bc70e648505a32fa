//! The method of images for the step problem on the finite cylinder.
//!
//! Reflecting the initial state evenly at both end caps makes it periodic
//! with period `2L`: with `x = z + L/2` and `x0 = z0 + L/2`,
//!
//! ```text
//! C(z, t) = sum_{m in Z} (1/2) [ erf((x - 2Lm + x0)/s) - erf((x - 2Lm - x0)/s) ],  s = 2 sqrt(D t),
//! ```
//!
//! exact on the finite domain. Truncated to `|m| <= M`, the omitted images
//! lie at least `2L(|m| - 1)` away, so the error is at most
//! `sum_{j>=M} erfc(j a) <= erfc(M a) / (1 - exp(-(2M+1) a^2))`, `a = L/sqrt(D t)`
//! (using that `erfc(x) e^{x^2}` decreases).

use super::{erf_average, erf_average_ds, StepSolution};

/// Rigorous bound on the truncation error with images `|m| <= m_max`
/// (`m_max >= 1`; with 0 the bound is 1).
pub fn tail_bound(s: &StepSolution, t: f64, m_max: usize) -> f64 {
    if m_max == 0 {
        return 1.0;
    }
    let a = s.length_m / (s.d_m2_s * t).sqrt();
    let m = m_max as f64;
    let r = (-(2.0 * m + 1.0) * a * a).exp();
    libm::erfc(m * a) / (1.0 - r)
}

/// The smallest `M` whose bound reaches `tol`.
pub fn terms_for(s: &StepSolution, t: f64, tol: f64) -> usize {
    let mut m = 1;
    while tail_bound(s, t, m) > tol && m < 100_000 {
        m += 1;
    }
    m
}

/// `C(z, t)` from the images `|m| <= m_max`.
pub fn point(s: &StepSolution, z: f64, t: f64, m_max: usize) -> f64 {
    if t <= 0.0 {
        return super::initial_point(s, z);
    }
    let l = s.length_m;
    let x = z + 0.5 * l;
    let x0 = s.interface_m + 0.5 * l;
    let sc = 2.0 * (s.d_m2_s * t).sqrt();
    let mut c = 0.0;
    let mm = m_max as i64;
    for m in -mm..=mm {
        let c0 = 2.0 * l * m as f64;
        c += 0.5 * (erf_diff((x - c0 + x0) / sc, (x - c0 - x0) / sc));
    }
    c
}

/// `erf(a) - erf(b)` without cancellation in the tails.
fn erf_diff(a: f64, b: f64) -> f64 {
    if a > 0.0 && b > 0.0 {
        libm::erfc(b) - libm::erfc(a)
    } else if a < 0.0 && b < 0.0 {
        libm::erfc(-a) - libm::erfc(-b)
    } else {
        libm::erf(a) - libm::erf(b)
    }
}

/// The average of `C(., t)` over `[a, b]` from the images `|m| <= m_max`.
pub fn average(s: &StepSolution, a: f64, b: f64, t: f64, m_max: usize) -> f64 {
    let l = s.length_m;
    let (xa, xb) = (a + 0.5 * l, b + 0.5 * l);
    let x0 = s.interface_m + 0.5 * l;
    let sc = 2.0 * (s.d_m2_s * t).sqrt();
    let mut c = 0.0;
    let mm = m_max as i64;
    for m in -mm..=mm {
        let c0 = 2.0 * l * m as f64;
        // erf((x - (c0 - x0))/s) - erf((x - (c0 + x0))/s)
        c += 0.5 * (erf_average(xa, xb, c0 - x0, sc) - erf_average(xa, xb, c0 + x0, sc));
    }
    c
}

/// `C(z, t)` and `dC/dD` from the images `|m| <= m_max` (`s = 2 sqrt(D t)`,
/// `d erf(v/s)/dD = -(2/sqrt(pi)) exp(-v^2/s^2) (v/s) / (2 D)`), in one pass;
/// an image whose two arguments lie beyond |u| = 6 on the same side adds
/// nothing (erf is +-1 there to 2e-17).
pub fn point_dd(s: &StepSolution, z: f64, t: f64, m_max: usize) -> (f64, f64) {
    if t <= 0.0 {
        return (point(s, z, t, m_max), 0.0);
    }
    let l = s.length_m;
    let x = z + 0.5 * l;
    let x0 = s.interface_m + 0.5 * l;
    let sc = 2.0 * (s.d_m2_s * t).sqrt();
    let k = -(2.0 / std::f64::consts::PI.sqrt()) / (2.0 * s.d_m2_s);
    let (mut c, mut dc) = (0.0, 0.0);
    let mm = m_max as i64;
    for m in -mm..=mm {
        let c0 = 2.0 * l * m as f64;
        let (ua, ub) = ((x - c0 + x0) / sc, (x - c0 - x0) / sc);
        if (ua > 6.0 && ub > 6.0) || (ua < -6.0 && ub < -6.0) {
            continue;
        }
        c += 0.5 * erf_diff(ua, ub);
        dc += 0.5 * k * (ua * (-ua * ua).exp() - ub * (-ub * ub).exp());
    }
    (c, dc)
}

/// The average over `[a, b]` and its derivative in D from the images.
pub fn average_dd(s: &StepSolution, a: f64, b: f64, t: f64, m_max: usize) -> (f64, f64) {
    let c = average(s, a, b, t, m_max);
    if t <= 0.0 {
        return (c, 0.0);
    }
    let l = s.length_m;
    let (xa, xb) = (a + 0.5 * l, b + 0.5 * l);
    let x0 = s.interface_m + 0.5 * l;
    let sc = 2.0 * (s.d_m2_s * t).sqrt();
    let ds_dd = sc / (2.0 * s.d_m2_s);
    let mut dc = 0.0;
    let mm = m_max as i64;
    for m in -mm..=mm {
        let c0 = 2.0 * l * m as f64;
        dc += 0.5 * (erf_average_ds(xa, xb, c0 - x0, sc) - erf_average_ds(xa, xb, c0 + x0, sc));
    }
    (c, dc * ds_dd)
}
