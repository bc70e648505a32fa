//! The diagonally implicit Runge-Kutta family: backward Euler, its
//! Rannacher start (two half steps), Crank-Nicolson, TR-BDF2, SDIRK4 and
//! ESDIRK4. Each implicit stage solves
//!
//! ```text
//! Y_i - s f(Y_i) = u_n + h sum_{j<i} a_ij K_j,   s = h a_ii,
//! ```
//!
//! with one shared shift `s` per step (one factorisation for a linear
//! problem); the error estimate `e = h sum_j (b_j - b^_j) K_j` of the
//! embedded solution is filtered by `(I - s J)^{-1}` (Shampine) when
//! [`SolverOptions::error_filter`](super::SolverOptions::error_filter) is set
//! and measured in the weighted RMS norm.
#![allow(clippy::needless_range_loop)] // index loops over several arrays read clearer in numerical kernels

use super::kernels::conserve;
use super::system::{Attempt, Stage, System};

/// The stage slopes `K_j` of SDIRK4 and ESDIRK4 (empty for the other
/// members of the family, which keep their stages in the system's scratch).
#[derive(Debug)]
pub(crate) struct Work {
    kst: Vec<Vec<f64>>,
}

impl Work {
    /// Workspace for `n` cells; `stages` slopes (5 for SDIRK4 and ESDIRK4, else 0).
    pub(crate) fn new(n: usize, stages: usize) -> Self {
        Work {
            kst: (0..stages).map(|_| vec![0.0; n]).collect(),
        }
    }
}

/// `gamma = 2 - sqrt(2)` of TR-BDF2: the trapezoidal stage reaches `t + gamma h`.
const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;

/// SDIRK4 of Hairer & Wanner (Solving ODEs II, Table IV.6.5): five stages,
/// gamma = 1/4, order 4, L-stable and stiffly accurate, with an embedded
/// third-order solution for the error estimate.
const SDIRK4_A: [[f64; 5]; 5] = [
    [0.25, 0.0, 0.0, 0.0, 0.0],
    [0.5, 0.25, 0.0, 0.0, 0.0],
    [17.0 / 50.0, -1.0 / 25.0, 0.25, 0.0, 0.0],
    [371.0 / 1360.0, -137.0 / 2720.0, 15.0 / 544.0, 0.25, 0.0],
    [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0, 0.25],
];
/// The embedded third-order weights.
const SDIRK4_BHAT: [f64; 5] = [59.0 / 48.0, -17.0 / 96.0, 225.0 / 32.0, -85.0 / 12.0, 0.0];

/// ESDIRK4(3)6L[2]SA (Kennedy & Carpenter 2003, the implicit part of
/// ARK4(3)6L[2]SA): row `st` holds `a_{st+1, j}`, `j <= st`, of implicit
/// stage `st + 1` (`j = 0` is the explicit first stage, whose slope is
/// `f(u_n)`); the diagonal, 1/4, is left out, and the last row is the
/// solution's weights `b` but the last (stiffly accurate: `b_5 = 1/4`).
const ESDIRK4_A: [[f64; 5]; 5] = [
    [0.25, 0.0, 0.0, 0.0, 0.0],
    [8611.0 / 62500.0, -1743.0 / 31250.0, 0.0, 0.0, 0.0],
    [
        5012029.0 / 34652500.0,
        -654441.0 / 2922500.0,
        174375.0 / 388108.0,
        0.0,
        0.0,
    ],
    [
        15267082809.0 / 155376265600.0,
        -71443401.0 / 120774400.0,
        730878875.0 / 902184768.0,
        2285395.0 / 8070912.0,
        0.0,
    ],
    [
        82889.0 / 524892.0,
        0.0,
        15625.0 / 83664.0,
        69875.0 / 102672.0,
        -2260.0 / 8211.0,
    ],
];
/// The embedded third-order weights `b^` of ESDIRK4(3)6L[2]SA (the last
/// is that of the final stage; b_6 = 1/4).
const ESDIRK4_BHAT: [f64; 6] = [
    4586570599.0 / 29645900160.0,
    0.0,
    178811875.0 / 945068544.0,
    814220225.0 / 1159782912.0,
    -3700637.0 / 11593932.0,
    61727.0 / 225920.0,
];

/// Shampine's filter `(I - s J)^{-1} e`, which damps the stiff
/// components of the estimate, then its weighted RMS norm.
fn finish(sys: &mut System) -> Attempt {
    if sys.opts.error_filter {
        sys.newton.filter(&mut sys.err);
    }
    Attempt::Solved(sys.wrms(&sys.err, &sys.u, &sys.u1))
}

/// Backward Euler, `u1 - h f(u1) = u`: first order, monotone; the error
/// estimate `h/2 (f1 - f0)`.
pub(crate) fn backward_euler(sys: &mut System, h: f64, adaptive: bool) -> Attempt {
    let n = sys.u.len();
    if !sys.be(h, true) {
        return Attempt::NewtonFailed;
    }
    sys.op.eval(&sys.u1, &mut sys.f1);
    if !adaptive {
        return Attempt::Solved(0.0);
    }
    for i in 0..n {
        sys.err[i] = 0.5 * h * (sys.f1[i] - sys.f0[i]);
    }
    finish(sys)
}

/// The Rannacher start: two backward-Euler half steps, their estimates summed.
pub(crate) fn rannacher(sys: &mut System, h: f64, adaptive: bool) -> Attempt {
    let n = sys.u.len();
    let hh = 0.5 * h;
    if !sys.be(hh, true) {
        return Attempt::NewtonFailed;
    }
    sys.op.eval(&sys.u1, &mut sys.fg);
    for i in 0..n {
        sys.err[i] = 0.5 * hh * (sys.fg[i] - sys.f0[i]);
    }
    if !sys.be(hh, false) {
        return Attempt::NewtonFailed;
    }
    sys.op.eval(&sys.u1, &mut sys.f1);
    if !adaptive {
        return Attempt::Solved(0.0);
    }
    for i in 0..n {
        sys.err[i] += 0.5 * hh * (sys.f1[i] - sys.fg[i]);
    }
    finish(sys)
}

/// Crank-Nicolson, `u1 - h/2 f(u1) = u + h/2 f0`, with the trapezoidal
/// rule's local error from a divided difference of the slopes (one step back
/// when known).
pub(crate) fn crank_nicolson(
    sys: &mut System,
    h: f64,
    adaptive: bool,
    have_prev: bool,
    h_prev: f64,
) -> Attempt {
    let n = sys.u.len();
    let s = 0.5 * h;
    for i in 0..n {
        sys.rhs[i] = sys.u[i] + s * sys.f0[i];
    }
    sys.u1.copy_from_slice(&sys.u);
    if !sys.stage(s, Stage::U1) {
        return Attempt::NewtonFailed;
    }
    sys.op.eval(&sys.u1, &mut sys.f1);
    if !adaptive {
        return Attempt::Solved(0.0);
    }
    if have_prev {
        // LTE of the trapezoidal rule, -(h^3/12) u''', with u''' = 2 f[t_{n-1}, t_n, t_{n+1}].
        let c = h * h * h / 12.0 * 2.0 / (h + h_prev);
        for i in 0..n {
            let u3 = (sys.f1[i] - sys.f0[i]) / h - (sys.f0[i] - sys.fprev[i]) / h_prev;
            sys.err[i] = c * u3;
        }
    } else {
        for i in 0..n {
            sys.err[i] = 0.5 * h * (sys.f1[i] - sys.f0[i]);
        }
    }
    finish(sys)
}

/// TR-BDF2: a trapezoidal stage to `t + gamma h`, then BDF2 through
/// `u`, `U_g` and `u1`, both with the shift `s = gamma h / 2`; fused into
/// two solves in delta form for a linear problem.
pub(crate) fn tr_bdf2(sys: &mut System, h: f64, adaptive: bool) -> Attempt {
    if sys.op.is_linear() {
        return tr_bdf2_linear(sys, h, adaptive);
    }
    let n = sys.u.len();
    let s = 0.5 * GAMMA * h;
    for i in 0..n {
        sys.rhs[i] = sys.u[i] + s * sys.f0[i];
    }
    sys.ug.copy_from_slice(&sys.u);
    if !sys.stage(s, Stage::Ug) {
        return Attempt::NewtonFailed;
    }
    let w1 = 1.0 / (GAMMA * (2.0 - GAMMA));
    let w0 = (1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA));
    for i in 0..n {
        sys.rhs[i] = w1 * sys.ug[i] - w0 * sys.u[i];
        // extrapolated guess for the BDF2 stage
        sys.u1[i] = sys.ug[i] + (sys.ug[i] - sys.u[i]) * ((1.0 - GAMMA) / GAMMA);
    }
    if !sys.stage(s, Stage::U1) {
        return Attempt::NewtonFailed;
    }
    sys.op.eval(&sys.u1, &mut sys.f1);
    if !adaptive {
        return Attempt::Solved(0.0);
    }
    sys.op.eval(&sys.ug, &mut sys.fg);
    // Embedded estimate: LTE = C h^3 u''', u''' from the three stage slopes.
    let c3 = (-3.0 * GAMMA * GAMMA + 4.0 * GAMMA - 2.0) / (12.0 * (2.0 - GAMMA));
    let (a0, ag, a1) = (
        1.0 / GAMMA,
        -1.0 / (GAMMA * (1.0 - GAMMA)),
        1.0 / (1.0 - GAMMA),
    );
    for i in 0..n {
        sys.err[i] = 2.0 * c3 * h * (a0 * sys.f0[i] + ag * sys.fg[i] + a1 * sys.f1[i]);
    }
    finish(sys)
}

/// TR-BDF2 for a linear problem, fused: each stage is one solve in delta
/// form whose right-hand side follows from the previous stage without
/// evaluating `f` at the guess (`s f(U_g) = U_g - U_n - s f_n` exactly for a
/// linear `f`).
fn tr_bdf2_linear(sys: &mut System, h: f64, adaptive: bool) -> Attempt {
    let s = 0.5 * GAMMA * h;
    if !sys
        .newton
        .prepare_linear(&mut sys.op, &sys.u, s, &mut sys.stats)
    {
        return Attempt::NewtonFailed;
    }
    let w1 = 1.0 / (GAMMA * (2.0 - GAMMA));
    let w0 = (1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA));
    // stage 1, guess U_n: residual (U_n + s f_n) + s f_n - U_n = 2 s f_n
    for (r, &f) in sys.rhs.iter_mut().zip(&sys.f0) {
        *r = 2.0 * s * f;
    }
    sys.newton.tri.solve_in_place(&mut sys.rhs);
    for ((g, &u), &d) in sys.ug.iter_mut().zip(&sys.u).zip(&sys.rhs) {
        *g = u + d;
    }
    // (the amount is restored once, on the new state below)
    // stage 2, guess U_g: residual w1 U_g - (w0 + 1) U_n - s f_n
    for (((r, &g), &u), &f) in sys.rhs.iter_mut().zip(&sys.ug).zip(&sys.u).zip(&sys.f0) {
        *r = w1 * g - (w0 + 1.0) * u - s * f;
    }
    sys.newton.tri.solve_in_place(&mut sys.rhs);
    for ((x, &g), &d) in sys.u1.iter_mut().zip(&sys.ug).zip(&sys.rhs) {
        *x = g + d;
    }
    conserve(sys.total, &mut sys.u1, &sys.rhs);
    sys.stats.newton_iterations += 2;
    let inv_s = 1.0 / s;
    // f at the new state, evaluated (not inferred), so that no rounding
    // is carried from step to step.
    sys.op.eval(&sys.u1, &mut sys.f1);
    if !sys.u1.iter().all(|v| v.is_finite()) {
        return Attempt::NewtonFailed;
    }
    if !adaptive {
        return Attempt::Solved(0.0);
    }
    let c3 = (-3.0 * GAMMA * GAMMA + 4.0 * GAMMA - 2.0) / (12.0 * (2.0 - GAMMA));
    let (a0, ag, a1) = (
        1.0 / GAMMA,
        -1.0 / (GAMMA * (1.0 - GAMMA)),
        1.0 / (1.0 - GAMMA),
    );
    for ((((e, &g), &u), &f0), &f1) in sys
        .err
        .iter_mut()
        .zip(&sys.ug)
        .zip(&sys.u)
        .zip(&sys.f0)
        .zip(&sys.f1)
    {
        let fg = (g - u) * inv_s - f0;
        *e = 2.0 * c3 * h * (a0 * f0 + ag * fg + a1 * f1);
    }
    finish(sys)
}

/// SDIRK4 (`explicit_first` false) or ESDIRK4 (true): five implicit
/// stages with the shift `h/4` (ESDIRK4 after an explicit first stage whose
/// slope is `f0`); stiffly accurate, so the last stage is the new state.
pub(crate) fn sdirk4(
    sys: &mut System,
    work: &mut Work,
    h: f64,
    adaptive: bool,
    explicit_first: bool,
) -> Attempt {
    // SDIRK4: five implicit stages Y = rhs + h/4 f(Y). ESDIRK4:
    // an explicit first stage, whose slope is f0, then five.
    let s = 0.25 * h;
    for st in 0..5 {
        // rhs = u + h sum_{j < st} a_{st j} K_j, one axpy per earlier stage
        if explicit_first {
            let a0 = h * ESDIRK4_A[st][0];
            for ((r, &u), &f) in sys.rhs.iter_mut().zip(&sys.u).zip(&sys.f0) {
                *r = u + a0 * f;
            }
            for j in 1..=st {
                let a = h * ESDIRK4_A[st][j];
                if a != 0.0 {
                    for (r, &k) in sys.rhs.iter_mut().zip(&work.kst[j - 1]) {
                        *r += a * k;
                    }
                }
            }
        } else {
            sys.rhs.copy_from_slice(&sys.u);
            for j in 0..st {
                let a = h * SDIRK4_A[st][j];
                for (r, &k) in sys.rhs.iter_mut().zip(&work.kst[j]) {
                    *r += a * k;
                }
            }
        }
        if !dirk_stage(sys, work, s, st) {
            return Attempt::NewtonFailed;
        }
    }
    // stiffly accurate: the last stage is the new state
    sys.u1.copy_from_slice(&sys.ug);
    sys.op.eval(&sys.u1, &mut sys.f1);
    if !adaptive {
        return Attempt::Solved(0.0);
    }
    // error h sum_j (b_j - b^_j) K_j, b = the last row of A
    if explicit_first {
        let e0 = h * (ESDIRK4_A[4][0] - ESDIRK4_BHAT[0]);
        for (e, &f) in sys.err.iter_mut().zip(&sys.f0) {
            *e = e0 * f;
        }
        for j in 1..6 {
            let b = if j < 5 { ESDIRK4_A[4][j] } else { 0.25 };
            let a = h * (b - ESDIRK4_BHAT[j]);
            if a != 0.0 {
                for (e, &k) in sys.err.iter_mut().zip(&work.kst[j - 1]) {
                    *e += a * k;
                }
            }
        }
    } else {
        sys.err.fill(0.0);
        for j in 0..4 {
            let a = h * (SDIRK4_A[4][j] - SDIRK4_BHAT[j]);
            for (e, &k) in sys.err.iter_mut().zip(&work.kst[j]) {
                *e += a * k;
            }
        }
        let a = h * (SDIRK4_A[4][4] - SDIRK4_BHAT[4]);
        for (e, &k) in sys.err.iter_mut().zip(&work.kst[4]) {
            *e += a * k;
        }
    }
    finish(sys)
}

/// One implicit stage of SDIRK4 or ESDIRK4: `Y = rhs + s f(Y)` into
/// `ug` from the guess `rhs + s K_{st-1}` (the last known slope), then
/// its slope `K_st = (Y - rhs) / s` (exact for the converged stage) into
/// `kst[st]`. False when Newton failed.
fn dirk_stage(sys: &mut System, work: &mut Work, s: f64, st: usize) -> bool {
    let prev = if st == 0 { &sys.f0 } else { &work.kst[st - 1] };
    for ((g, &r), &k) in sys.ug.iter_mut().zip(&sys.rhs).zip(prev) {
        *g = r + s * k;
    }
    if !sys.stage(s, Stage::Ug) {
        return false;
    }
    let inv_s = 1.0 / s;
    for ((k, &y), &r) in work.kst[st].iter_mut().zip(&sys.ug).zip(&sys.rhs) {
        *k = (y - r) * inv_s;
    }
    true
}

#[cfg(test)]
mod tableau_tests {
    use super::*;

    /// The order conditions of a Runge-Kutta method with matrix `a` and
    /// weights `b`, up to order 4 (Butcher's eight trees), as residuals.
    fn order_residuals(a: &[Vec<f64>], b: &[f64]) -> Vec<(u32, f64)> {
        let s = b.len();
        let c: Vec<f64> = a.iter().map(|r| r.iter().sum()).collect();
        let mv = |v: &[f64]| -> Vec<f64> {
            (0..s)
                .map(|i| (0..s).map(|j| a[i][j] * v[j]).sum())
                .collect()
        };
        let dot = |u: &[f64], v: &[f64]| -> f64 { u.iter().zip(v).map(|(x, y)| x * y).sum() };
        let ones = vec![1.0; s];
        let c2: Vec<f64> = c.iter().map(|x| x * x).collect();
        let c3: Vec<f64> = c.iter().map(|x| x * x * x).collect();
        let ac = mv(&c);
        let cac: Vec<f64> = c.iter().zip(&ac).map(|(x, y)| x * y).collect();
        vec![
            (1, dot(b, &ones) - 1.0),
            (2, dot(b, &c) - 0.5),
            (3, dot(b, &c2) - 1.0 / 3.0),
            (3, dot(b, &ac) - 1.0 / 6.0),
            (4, dot(b, &c3) - 0.25),
            (4, dot(b, &cac) - 0.125),
            (4, dot(b, &mv(&c2)) - 1.0 / 12.0),
            (4, dot(b, &mv(&ac)) - 1.0 / 24.0),
        ]
    }

    fn esdirk4_full() -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
        let mut a = vec![vec![0.0; 6]; 6];
        for (st, row) in ESDIRK4_A.iter().enumerate() {
            a[st + 1][..=st].copy_from_slice(&row[..=st]);
            a[st + 1][st + 1] = 0.25;
        }
        let b = a[5].clone();
        (a, b, ESDIRK4_BHAT.to_vec())
    }

    #[test]
    fn esdirk4_has_order_4_stage_order_2_and_a_third_order_embedding() {
        let (a, b, bhat) = esdirk4_full();
        for (p, r) in order_residuals(&a, &b) {
            assert!(r.abs() < 1e-14, "order-{p} condition of b: {r:e}");
        }
        let rs = order_residuals(&a, &bhat);
        for &(p, r) in &rs {
            if p <= 3 {
                assert!(r.abs() < 1e-14, "order-{p} condition of b^: {r:e}");
            }
        }
        // the embedding is of order 3 exactly, else it estimates nothing
        assert!(rs.iter().any(|&(p, r)| p == 4 && r.abs() > 1e-4));
        // stage order 2: A c = c^2 / 2 on every row (the explicit first included)
        let c: Vec<f64> = a.iter().map(|r| r.iter().sum()).collect();
        let want_c = [0.0, 0.5, 83.0 / 250.0, 31.0 / 50.0, 17.0 / 20.0, 1.0];
        for i in 0..6 {
            assert!((c[i] - want_c[i]).abs() < 1e-15, "c[{i}] = {}", c[i]);
            let aci: f64 = (0..6).map(|j| a[i][j] * c[j]).sum();
            assert!((aci - 0.5 * c[i] * c[i]).abs() < 1e-14, "stage {i}");
        }
    }

    #[test]
    fn sdirk4_has_order_4_and_a_third_order_embedding() {
        let a: Vec<Vec<f64>> = SDIRK4_A.iter().map(|r| r.to_vec()).collect();
        for (p, r) in order_residuals(&a, &SDIRK4_A[4]) {
            assert!(r.abs() < 1e-14, "order-{p} condition of b: {r:e}");
        }
        for (p, r) in order_residuals(&a, &SDIRK4_BHAT) {
            if p <= 3 {
                assert!(r.abs() < 1e-14, "order-{p} condition of b^: {r:e}");
            }
        }
    }
}
