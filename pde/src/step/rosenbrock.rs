//! A Rosenbrock (linearly implicit Runge-Kutta) method of the RODAS type
//! in the transformed form of Hairer & Wanner (Solving ODEs II, Sec. IV.7,
//! their code RODAS): with `J = df/dc` at the step's start `u_n`, six stages
//!
//! ```text
//! U_i = u_n + sum_{j<i} a_ij k_j,
//! (I - gamma h J) k_i = gamma h [ f(U_i) + sum_{j<i} (c_ij / h) k_j ],
//! ```
//!
//! where `U_6 = U_5 + k_5` and `u_{n+1} = U_6 + k_6` (stiffly accurate:
//! the last two stages are Newton-like corrections), and the embedded
//! solution is `U_6`, so that the error estimate is `k_6`.
//!
//! No Newton iteration: each stage is one evaluation of `f` and one solve
//! with the same factorised matrix `I - gamma h J`, and the Jacobian is
//! evaluated once per accepted step (at the new state, with `f` there, which
//! the next step needs anyway). The order holds for the exact Jacobian,
//! which [`Operator::eval_jac`](crate::flux::Operator::eval_jac) gives.
//!
//! Every stage keeps the amount `sum C`: the columns of `J` sum to zero (the
//! fluxes telescope), so `sum k_i = gamma h sum_j (c_ij / h) sum k_j = 0`
//! by induction; the amount restoration of every stage removes the rounding.
#![allow(clippy::needless_range_loop)] // index loops over several arrays read clearer in numerical kernels

use super::kernels::{conserve, wrms};
use super::system::{Attempt, System};
use crate::thomas::Tridiagonal;

/// The coefficients of a RODAS-type method (see the module's equations).
#[derive(Debug)]
pub(crate) struct Tableau {
    /// The diagonal `gamma` of the method.
    pub gamma: f64,
    /// `a_ij`, `j < i`: the stage values.
    pub a: [[f64; 6]; 6],
    /// `c_ij`, `j < i`: the coupling of earlier stages on the right-hand side.
    pub c: [[f64; 6]; 6],
}

/// RODASP (Steinebach 1995, "Order-reduction of ROW-methods for DAEs and
/// method of lines applications", TH Darmstadt preprint 1741; Rodas4P in
/// OrdinaryDiffEq): `gamma = 1/4`, order 4, L-stable, stiffly accurate, an
/// embedded third-order solution; its coefficients were chosen to lessen
/// the order reduction of RODAS on the method of lines of parabolic
/// problems.
pub(crate) const RODAS4P: Tableau = Tableau {
    gamma: 0.25,
    a: [
        [0.0; 6],
        [3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.831036793486759, 0.4955183967433795, 0.0, 0.0, 0.0, 0.0],
        [
            2.304376582692669,
            -0.05249275245743001,
            -1.176798761832782,
            0.0,
            0.0,
            0.0,
        ],
        [
            -7.170454962423024,
            -4.741636671481785,
            -16.31002631330971,
            -1.062004044111401,
            0.0,
            0.0,
        ],
        [
            -7.170454962423024,
            -4.741636671481785,
            -16.31002631330971,
            -1.062004044111401,
            1.0,
            0.0,
        ],
    ],
    c: [
        [0.0; 6],
        [-12.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [-8.791795173947035, -2.207865586973518, 0.0, 0.0, 0.0, 0.0],
        [
            10.81793056857153,
            6.780270611428266,
            19.5348594464241,
            0.0,
            0.0,
            0.0,
        ],
        [
            34.19095006749676,
            15.49671153725963,
            54.7476087596413,
            14.16005392148534,
            0.0,
            0.0,
        ],
        [
            34.62605830930532,
            15.30084976114473,
            56.99955578662667,
            18.40807009793095,
            -5.714285714285717,
            0.0,
        ],
    ],
};

/// The workspace of a Rosenbrock integration: the Jacobian at the step's
/// start, the one at the end of the last solved step (the next step's start
/// once it is accepted), their factorisation and the stage increments.
#[derive(Debug)]
pub(crate) struct Work {
    jl: Vec<f64>,
    jd: Vec<f64>,
    ju: Vec<f64>,
    nl: Vec<f64>,
    nd: Vec<f64>,
    nu: Vec<f64>,
    tri: Tridiagonal,
    /// `gamma h` of the factorisation (NaN: none).
    shift: f64,
    /// The accepted-step count at which `J` was taken (`usize::MAX`: none).
    at: usize,
    /// The accepted-step count the pending Jacobian belongs to.
    next_at: usize,
    /// The stage increments `k_i`.
    k: Vec<Vec<f64>>,
}

impl Work {
    /// Workspace for `n` cells.
    pub(crate) fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Work {
            jl: v(),
            jd: v(),
            ju: v(),
            nl: v(),
            nd: v(),
            nu: v(),
            tri: Tridiagonal::new(n),
            shift: f64::NAN,
            at: usize::MAX,
            next_at: usize::MAX,
            k: (0..6).map(|_| v()).collect(),
        }
    }

    /// Forgets the pending Jacobian (another scheme took the step).
    pub(crate) fn forget_pending(&mut self) {
        self.next_at = usize::MAX;
    }

    /// Forgets everything (a new integration).
    pub(crate) fn reset(&mut self) {
        self.at = usize::MAX;
        self.next_at = usize::MAX;
        self.shift = f64::NAN;
    }
}

/// One pass over the cells: `x = u + sum_{j<I} a_j k_j` into `x_out` (with
/// `CHAIN`, `x = x_out + k_{I-1}` instead, `a` unused: `U_6 = U_5 + k_5`)
/// and `y = sum_{j<I} (c_j scale) k_j` into `y_out`.
#[inline(always)]
fn stage_sums<const I: usize, const CHAIN: bool>(
    u: &[f64],
    ks: &[Vec<f64>],
    a: &[f64],
    c: &[f64],
    scale: f64,
    x_out: &mut [f64],
    y_out: &mut [f64],
) {
    let n = x_out.len();
    let (u, y_out) = (&u[..n], &mut y_out[..n]);
    let a: [f64; I] = std::array::from_fn(|j| a[j]);
    let c: [f64; I] = std::array::from_fn(|j| c[j] * scale);
    let ks: [&[f64]; I] = std::array::from_fn(|j| &ks[j][..n]);
    for i in 0..n {
        let mut x = if CHAIN { x_out[i] + ks[I - 1][i] } else { u[i] };
        let mut y = 0.0;
        for j in 0..I {
            let k = ks[j][i];
            if !CHAIN {
                x += a[j] * k;
            }
            y += c[j] * k;
        }
        x_out[i] = x;
        y_out[i] = y;
    }
}

/// One Rosenbrock step of size `h` from `u` into `u1` (with `f1 = f(u1)`
/// when the step can be accepted), by the method `tab`.
pub(crate) fn step(
    sys: &mut System,
    w: &mut Work,
    tab: &Tableau,
    h: f64,
    adaptive: bool,
) -> Attempt {
    let steps = sys.stats.steps;
    let linear = sys.op.is_linear();
    // the Jacobian at u: the pending one of the last step if it was
    // accepted, the one already held after a rejection, else evaluated
    if w.at != steps {
        if w.next_at == steps {
            std::mem::swap(&mut w.jl, &mut w.nl);
            std::mem::swap(&mut w.jd, &mut w.nd);
            std::mem::swap(&mut w.ju, &mut w.nu);
            w.shift = f64::NAN;
        } else if !(linear && w.at != usize::MAX) {
            // (f at u is known: f0; this evaluation's own f is scratch)
            sys.op
                .eval_jac(&sys.u, &mut sys.fg, &mut w.jl, &mut w.jd, &mut w.ju);
            w.shift = f64::NAN;
        }
        w.at = steps;
    }
    let s = tab.gamma * h;
    if w.shift != s {
        if !w.tri.factor_shifted(s, &w.jl, &w.jd, &w.ju) {
            w.shift = f64::NAN;
            return Attempt::NewtonFailed;
        }
        w.shift = s;
        sys.stats.factorizations += 1;
    }
    let inv_h = 1.0 / h;
    let n = sys.u.len();
    for i in 0..6 {
        let (done, rest) = w.k.split_at_mut(i);
        let ki = &mut rest[0][..n];
        if i == 0 {
            for (k, &f) in ki.iter_mut().zip(&sys.f0) {
                *k = s * f;
            }
        } else {
            // U_i into ug and sum_j (c_ij / h) k_j into k_i, in one pass
            let (a, c) = (&tab.a[i][..i], &tab.c[i][..i]);
            let (u, ug) = (&sys.u[..], &mut sys.ug[..]);
            match i {
                1 => stage_sums::<1, false>(u, done, a, c, inv_h, ug, ki),
                2 => stage_sums::<2, false>(u, done, a, c, inv_h, ug, ki),
                3 => stage_sums::<3, false>(u, done, a, c, inv_h, ug, ki),
                4 => stage_sums::<4, false>(u, done, a, c, inv_h, ug, ki),
                // U_6 = U_5 + k_5, with U_5 still in ug
                _ => stage_sums::<5, true>(u, done, a, c, inv_h, ug, ki),
            }
            sys.op.eval(&sys.ug, &mut sys.fg);
            for (k, &f) in ki.iter_mut().zip(&sys.fg) {
                *k = s * (f + *k);
            }
        }
        w.tri.solve_in_place(ki);
        sys.stats.newton_iterations += 1;
    }
    // u_{n+1} = U_6 + k_6, U_6 still in ug
    for ((x, &g), &k) in sys.u1.iter_mut().zip(&sys.ug).zip(&w.k[5]) {
        *x = g + k;
    }
    if !sys.u1.iter().all(|v| v.is_finite()) {
        return Attempt::NewtonFailed;
    }
    conserve(sys.total, &mut sys.u1, &w.k[5]);
    let err = if adaptive {
        // the embedded solution is U_6: the error is k_6
        let e = wrms(&w.k[5], &sys.u, &sys.u1, sys.opts.rtol, sys.opts.atol);
        if e > 1.0 {
            // rejected: neither f(u1) nor J(u1) is needed
            return Attempt::Solved(e);
        }
        e
    } else {
        0.0
    };
    if linear {
        sys.op.eval(&sys.u1, &mut sys.f1);
    } else {
        // f and J at u1 together: the next step starts there if this one
        // is accepted
        sys.op
            .eval_jac(&sys.u1, &mut sys.f1, &mut w.nl, &mut w.nd, &mut w.nu);
        w.next_at = steps + 1;
    }
    Attempt::Solved(err)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One step of `tab` on a dense 2 x 2 autonomous system, `f` and its
    /// exact Jacobian given, by the formulas of the module's documentation
    /// written out in full (`u_{n+1} = u_n + sum_j m_j k_j`, the embedded
    /// solution `u_n + sum_j (m_j - e_j) k_j`, with `m` the last row of `a`
    /// plus 1 at stage 6 and `e` = 1 at stage 6); returns both.
    fn step2(
        tab: &Tableau,
        f: &dyn Fn([f64; 2]) -> [f64; 2],
        jac: &dyn Fn([f64; 2]) -> [[f64; 2]; 2],
        y: [f64; 2],
        h: f64,
    ) -> ([f64; 2], [f64; 2]) {
        let j = jac(y);
        let s = tab.gamma * h;
        // M = I - s J, solved by Cramer's rule
        let m = [
            [1.0 - s * j[0][0], -s * j[0][1]],
            [-s * j[1][0], 1.0 - s * j[1][1]],
        ];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let solve = |r: [f64; 2]| {
            [
                (r[0] * m[1][1] - m[0][1] * r[1]) / det,
                (m[0][0] * r[1] - m[1][0] * r[0]) / det,
            ]
        };
        let mut k = [[0.0; 2]; 6];
        for i in 0..6 {
            let mut u = y;
            let mut r = [0.0; 2];
            for jj in 0..i {
                for d in 0..2 {
                    u[d] += tab.a[i][jj] * k[jj][d];
                    r[d] += tab.c[i][jj] / h * k[jj][d];
                }
            }
            let fu = f(u);
            k[i] = solve([s * (fu[0] + r[0]), s * (fu[1] + r[1])]);
        }
        let mut weights = tab.a[5];
        weights[5] = 1.0;
        let mut y1 = y;
        let mut yhat = y;
        for jj in 0..6 {
            for d in 0..2 {
                y1[d] += weights[jj] * k[jj][d];
                let e = if jj == 5 { 1.0 } else { 0.0 };
                yhat[d] += (weights[jj] - e) * k[jj][d];
            }
        }
        (y1, yhat)
    }

    /// The observed orders of the solution and of the embedded solution on
    /// a nonlinear 2 x 2 problem, from the local errors of one step of h and
    /// of h/2 against 4096 small steps of the method.
    fn local_orders(tab: &Tableau) -> (f64, f64) {
        let f = |y: [f64; 2]| [y[1] - 0.5 * y[0] * y[0], -3.0 * y[0] - 2.0 * y[1] * y[0]];
        let jac = |y: [f64; 2]| [[-y[0], 1.0], [-3.0 - 2.0 * y[1], -2.0 * y[0]]];
        let y0 = [0.7, -0.4];
        let exact = |h: f64| {
            let n = 4096;
            let mut y = y0;
            for _ in 0..n {
                y = step2(tab, &f, &jac, y, h / n as f64).0;
            }
            y
        };
        let err = |h: f64| {
            let (y1, yh) = step2(tab, &f, &jac, y0, h);
            let ex = exact(h);
            let n = |a: [f64; 2]| ((a[0] - ex[0]).powi(2) + (a[1] - ex[1]).powi(2)).sqrt();
            (n(y1), n(yh))
        };
        let (e1, eh1) = err(0.1);
        let (e2, eh2) = err(0.05);
        // local error ~ h^(p + 1)
        ((e1 / e2).log2() - 1.0, (eh1 / eh2).log2() - 1.0)
    }

    #[test]
    fn rodas4p_has_order_4_and_a_third_order_embedding() {
        let (p, q) = local_orders(&RODAS4P);
        assert!((p - 4.0).abs() < 0.35, "order {p}");
        assert!((q - 3.0).abs() < 0.35, "embedded order {q}");
        // the structure the solver relies on: U_6 = U_5 + k_5
        for j in 0..5 {
            let want = if j == 4 { 1.0 } else { 0.0 };
            assert_eq!(RODAS4P.a[5][j] - RODAS4P.a[4][j], want, "a[5][{j}]");
        }
    }

    /// One step of y' = lambda y with a huge |lambda h| damps to zero, the
    /// embedded solution too (both L-stable).
    #[test]
    fn rodas4p_is_l_stable() {
        for lh in [-1e6f64, -1e9] {
            let f = |y: [f64; 2]| [lh * y[0], lh * y[1]];
            let jac = |_: [f64; 2]| [[lh, 0.0], [0.0, lh]];
            let (y1, yh) = step2(&RODAS4P, &f, &jac, [1.0, 0.5], 1.0);
            assert!(y1[0].abs() < 1e-5 && y1[1].abs() < 1e-5, "{y1:?}");
            assert!(yh[0].abs() < 1e-5 && yh[1].abs() < 1e-5, "embedded {yh:?}");
        }
    }
}
