//! The norm of Eq. (sigma): `||A(t)||^2 = int_{-L/2}^{0} (C(z,t) - 1/2)^2 dz`,
//! for the paper's problem (interface at `z = 0`, constant D).
//!
//! - [`norm_sq`]: exact on the finite cylinder, to 1e-15 relative, in a
//!   handful of terms for every t. By Parseval on the series,
//!   `||A||^2 = (L/pi^2) f(q)`, `f(q) = sum_{m odd} e^{-2 m^2 q} / m^2`,
//!   `q = pi^2 D t / L^2`. For small q, Poisson summation gives
//!   `f(q) = pi^2/8 - 2 sqrt(pi q / 8) - 2 sqrt(pi/8) sum_{j>=1} (-1)^j
//!   [2 sqrt(q) e^{-b_j/q} - 2 sqrt(pi b_j) erfc(sqrt(b_j/q))]`, `b_j = pi^2 j^2 / 8`,
//!   whose terms carry `exp(-j^2 L^2 / (8 D t))`.
//! - [`norm_sq_erf`]: the same integral of the infinite-cylinder erf solution
//!   in closed form, `(L/8) erf^2(U) + sqrt(Dt/pi) e^{-U^2} erf(U) -
//!   (1/2) sqrt(2Dt/pi) erf(sqrt(2) U)`, `U = L / (4 sqrt(D t))`. The paper
//!   prints this without the factor 1/4 of `(C - 1/2)^2 = erf^2/4` and with the
//!   signs of the two braced terms flipped (its version grows with t).
//! - [`norm_sq_short_t`]: Eq. (short_t), which holds for the **squared** norm:
//!   `||A(t)||^2 = ||A(0)||^2 (1 - (4/L) sqrt(2 D t / pi))`, `||A(0)||^2 = L/8`.
//!   Applied to `||A||` itself (as the paper's text does) it gives a D four
//!   times too small, since `||A|| ~ ||A(0)|| (1 - (2/L) sqrt(2 D t / pi))`.

use std::f64::consts::PI;

/// `||A(0)||^2 = L/8`.
pub fn norm_sq_initial(length_m: f64) -> f64 {
    length_m / 8.0
}

/// Exact `||A(t)||^2` on the finite cylinder (m), to about 1e-15 relative.
pub fn norm_sq(length_m: f64, d_m2_s: f64, t: f64) -> f64 {
    let l = length_m;
    if t <= 0.0 {
        return l / 8.0;
    }
    let q = PI * PI * d_m2_s * t / (l * l);
    let f = if q < 0.5 {
        // Poisson (small-t) form; terms fall like exp(-j^2 pi^2 / (8 q)).
        let mut acc = PI * PI / 8.0 - 2.0 * (PI * q / 8.0).sqrt();
        let c = 2.0 * (PI / 8.0).sqrt();
        for j in 1..=50 {
            let b = PI * PI * (j * j) as f64 / 8.0;
            let term = 2.0 * q.sqrt() * (-b / q).exp()
                - 2.0 * (PI * b).sqrt() * libm::erfc((b / q).sqrt());
            let sign = if j % 2 == 1 { -1.0 } else { 1.0 };
            acc -= c * sign * term;
            if term.abs() < 1e-18 {
                break;
            }
        }
        acc
    } else {
        // Parseval series; terms fall like exp(-2 m^2 q) with q >= 1.
        let mut acc = 0.0;
        let mut m = 1.0f64;
        loop {
            let term = (-2.0 * m * m * q).exp() / (m * m);
            acc += term;
            if term < 1e-18 * acc {
                break;
            }
            m += 2.0;
        }
        acc
    };
    l / (PI * PI) * f
}

/// `||A(t)||^2` of the infinite-cylinder erf solution, integrated over
/// `[-L/2, 0]` in closed form (the corrected form of the paper's display).
pub fn norm_sq_erf(length_m: f64, d_m2_s: f64, t: f64) -> f64 {
    if t <= 0.0 {
        return length_m / 8.0;
    }
    let dt = d_m2_s * t;
    let u = length_m / (4.0 * dt.sqrt());
    let e = libm::erf(u);
    length_m / 8.0 * e * e + (dt / PI).sqrt() * (-u * u).exp() * e
        - 0.5 * (2.0 * dt / PI).sqrt() * libm::erf(std::f64::consts::SQRT_2 * u)
}

/// Eq. (short_t) for the squared norm: `(L/8) (1 - (4/L) sqrt(2 D t / pi))`.
pub fn norm_sq_short_t(length_m: f64, d_m2_s: f64, t: f64) -> f64 {
    length_m / 8.0 * (1.0 - 4.0 / length_m * (2.0 * d_m2_s * t.max(0.0) / PI).sqrt())
}

/// D from the slope `b` of `||A||^2 / ||A(0)||^2 = 1 - b sqrt(t)` (Eq. short_t):
/// `D = pi b^2 L^2 / 32`. `b` in 1/sqrt(s), L in m, D in m^2/s.
pub fn d_from_squared_norm_slope(length_m: f64, b: f64) -> f64 {
    PI * b * b * length_m * length_m / 32.0
}

/// D from the slope of `||A|| / ||A(0)||` against `sqrt(t)` by the correct
/// relation (`||A|| ~ 1 - (2/L) sqrt(2 D t / pi)`): `D = pi b^2 L^2 / 8`.
pub fn d_from_norm_slope(length_m: f64, b: f64) -> f64 {
    PI * b * b * length_m * length_m / 8.0
}

/// D from the slope of `||A|| / ||A(0)||` by the paper's text, which applies
/// Eq. (short_t) to the norm itself: `D = pi b^2 L^2 / 32`, four times too small.
pub fn d_from_norm_slope_as_stated(length_m: f64, b: f64) -> f64 {
    PI * b * b * length_m * length_m / 32.0
}

/// `||A||^2` of a measured or computed profile: `values` are averages over
/// equal slices (or cells) of `[-L/2, L/2]`, integrated exactly as a
/// piecewise-constant field over `[-L/2, 0]`.
pub fn norm_sq_of_profile(length_m: f64, values: &[f64]) -> f64 {
    let n = values.len();
    let w = length_m / n as f64;
    let mut acc = 0.0;
    for (k, &c) in values.iter().enumerate() {
        let a = -0.5 * length_m + k as f64 * w;
        let b = (a + w).min(0.0);
        if b > a {
            acc += (c - 0.5) * (c - 0.5) * (b - a);
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::{series, StepSolution};

    #[test]
    fn both_forms_agree_at_the_switch_and_match_quadrature() {
        let (l, d) = (0.07, 2.2e-6);
        let s = StepSolution::paper(l, d).unwrap();
        for &t in &[1e-3, 1.0, 10.0, 50.0, 200.0, 224.0, 226.0, 1000.0] {
            // quadrature of the exact solution over [-L/2, 0]
            let n = 20_000;
            let h = 0.5 * l / n as f64;
            let mut acc = 0.0;
            for i in 0..n {
                let z = -0.5 * l + (i as f64 + 0.5) * h;
                let c = s.point(z, t, 1e-15) - 0.5;
                acc += c * c * h;
            }
            let ex = norm_sq(l, d, t);
            assert!((ex - acc).abs() < 2e-9 * ex, "t {t}: {ex} vs {acc}");
        }
        // continuity across q = 1
        let t1 = 0.5 * l * l / (PI * PI * d);
        let a = norm_sq(l, d, t1 * (1.0 - 1e-12));
        let b = norm_sq(l, d, t1 * (1.0 + 1e-12));
        assert!((a - b).abs() < 1e-11 * a);
        let _ = series::point(&s, 0.0, 1.0, 10);
    }

    #[test]
    fn short_t_holds_for_the_squared_norm() {
        let (l, d) = (0.07, 2.2e-6);
        for &t in &[0.1, 1.0, 5.0, 10.0] {
            let exact = norm_sq(l, d, t);
            let short = norm_sq_short_t(l, d, t);
            let erf = norm_sq_erf(l, d, t);
            assert!(
                (exact - short).abs() < 1e-10 * exact,
                "t {t}: {exact} vs {short}"
            );
            // the erf solution ignores the end caps: exact only while they are not felt
            let tol = if t <= 1.0 { 1e-10 } else { 1e-5 };
            assert!(
                (exact - erf).abs() < tol * exact,
                "t {t}: {exact} vs erf {erf}"
            );
            // ... and not for the norm itself: the stated form is visibly off.
            let r = (exact / norm_sq_initial(l)).sqrt();
            let stated = 1.0 - 4.0 / l * (2.0 * d * t / PI).sqrt();
            if t >= 1.0 {
                assert!((r - stated).abs() > 1e-3);
            }
        }
        // slope inversion
        let b = 4.0 / l * (2.0 * d / PI).sqrt();
        assert!((d_from_squared_norm_slope(l, b) - d).abs() < 1e-18);
    }

    #[test]
    fn profile_norm_of_the_step_is_l_over_8() {
        let v: Vec<f64> = (0..22).map(|k| if k < 11 { 1.0 } else { 0.0 }).collect();
        assert!((norm_sq_of_profile(7.0, &v) - 7.0 / 8.0).abs() < 1e-14);
    }
}
