//! The infinite-cylinder solution `C = (1/2) [1 - erf((z - z0) / (2 sqrt(D t)))]`
//! (the paper's short-time solution, after Crank). It ignores the end caps,
//! so it is exact only while `C(+-L/2, t)` keeps its initial value.

use super::{erf_average, StepSolution};

/// `C(z, t)` of the infinite cylinder.
pub fn point(s: &StepSolution, z: f64, t: f64) -> f64 {
    if t <= 0.0 {
        return super::initial_point(s, z);
    }
    0.5 * libm::erfc((z - s.interface_m) / (2.0 * (s.d_m2_s * t).sqrt()))
}

/// Its average over `[a, b]`.
pub fn average(s: &StepSolution, a: f64, b: f64, t: f64) -> f64 {
    if t <= 0.0 {
        return ((s.interface_m - a) / (b - a)).clamp(0.0, 1.0);
    }
    0.5 * (1.0 - erf_average(a, b, s.interface_m, 2.0 * (s.d_m2_s * t).sqrt()))
}

/// Its largest deviation from the finite-cylinder solution at the end caps,
/// `(1/2) erfc((L/2 - |z0|) / (2 sqrt(D t)))`: how much the caps are felt.
pub fn end_cap_deviation(s: &StepSolution, t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    0.5 * libm::erfc((0.5 * s.length_m - s.interface_m.abs()) / (2.0 * (s.d_m2_s * t).sqrt()))
}

/// `C(z, t)` and `dC/dD` of the infinite cylinder: with `u = (z - z0)/(2 sqrt(D t))`,
/// `dC/dD = u exp(-u^2) / (2 sqrt(pi) D)`.
pub fn point_dd(s: &StepSolution, z: f64, t: f64) -> (f64, f64) {
    if t <= 0.0 {
        return (point(s, z, t), 0.0);
    }
    let u = (z - s.interface_m) / (2.0 * (s.d_m2_s * t).sqrt());
    (
        0.5 * libm::erfc(u),
        u * (-u * u).exp() / (2.0 * std::f64::consts::PI.sqrt() * s.d_m2_s),
    )
}

/// The average over `[a, b]` and its derivative in D, infinite cylinder.
pub fn average_dd(s: &StepSolution, a: f64, b: f64, t: f64) -> (f64, f64) {
    if t <= 0.0 {
        return (average(s, a, b, t), 0.0);
    }
    let sc = 2.0 * (s.d_m2_s * t).sqrt();
    let ds_dd = sc / (2.0 * s.d_m2_s);
    (
        average(s, a, b, t),
        -0.5 * super::erf_average_ds(a, b, s.interface_m, sc) * ds_dd,
    )
}
