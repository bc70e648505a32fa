//! Newton's method for one implicit stage `x - s f(x) = rhs`, in delta
//! form with a tridiagonal Jacobian: one exact solve for a linear `f`, a
//! chord iteration with CVODE's convergence test otherwise.

use super::kernels::{add_and_measure, conserve};
use super::stats::Stats;
use crate::flux::Operator;
use crate::thomas::Tridiagonal;

/// Newton's method for a stage `x - s f(x) = rhs`, with its workspace.
#[derive(Debug)]
pub(crate) struct Newton {
    jl: Vec<f64>,
    jd: Vec<f64>,
    ju: Vec<f64>,
    fx: Vec<f64>,
    delta: Vec<f64>,
    pub(crate) tri: Tridiagonal,
    /// Shift of the current factorisation (linear problems reuse it).
    pub(crate) shift: f64,
    pub(crate) jac_ready: bool,
    /// Weights of the relative convergence test: (atol, rtol, kappa).
    pub(crate) weights: (f64, f64, f64),
    /// `1 / (atol + rtol |x|)` at the start of a solve.
    inv_w: Vec<f64>,
    /// Demand `newton_tol` (no relative test): set after a step broke the
    /// bounds, so that the retry is converged to round-off.
    pub(crate) strict: bool,
    /// Observed contraction rate of the chord iteration (1 after a new Jacobian).
    crate_: f64,
}

impl Newton {
    pub(crate) fn new(n: usize) -> Self {
        Newton {
            jl: vec![0.0; n],
            jd: vec![0.0; n],
            ju: vec![0.0; n],
            fx: vec![0.0; n],
            delta: vec![0.0; n],
            tri: Tridiagonal::new(n),
            shift: f64::NAN,
            jac_ready: false,
            weights: (0.0, 0.0, 0.0),
            inv_w: vec![0.0; n],
            strict: false,
            crate_: 1.0,
        }
    }

    /// Solves `x - s f(x) = rhs`; `x` holds the initial guess. Returns the
    /// number of iterations, or None when Newton failed.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve(
        &mut self,
        op: &mut Operator,
        s: f64,
        rhs: &[f64],
        x: &mut [f64],
        tol: f64,
        max_it: usize,
        st: &mut Stats,
        total: f64,
    ) -> Option<usize> {
        // Delta form: (I - s J) delta = rhs + s f(x) - x, x += delta. For a
        // linear problem one iteration is exact; solving for the increment
        // rather than for x keeps plateaus (C = 0 or 1) exact to round-off
        // even when s |J| is 1e6.
        if op.is_linear() {
            if !self.prepare_linear(op, x, s, st) {
                return None;
            }
            op.eval(x, &mut self.fx);
            for (((d, &r), &f), &xi) in self.delta.iter_mut().zip(rhs).zip(&self.fx).zip(x.iter()) {
                *d = r + s * f - xi;
            }
            st.newton_iterations += 1;
            self.tri.solve_in_place(&mut self.delta);
            for (xi, &d) in x.iter_mut().zip(&self.delta) {
                *xi += d;
            }
            if !x.iter().all(|v| v.is_finite()) {
                return None;
            }
            conserve(total, x, &self.delta);
            return Some(1);
        }
        // Nonlinear: a chord (simplified) Newton iteration. The Jacobian is
        // evaluated and factorised when the shift s changes (a new step size)
        // or when convergence is slow, and reused otherwise (both TR-BDF2
        // stages share s). Converged when the increment, corrected by the
        // observed contraction rate, is below `tol`.
        let (at, rt, kappa) = self.weights;
        let kappa = if self.strict { 0.0 } else { kappa };
        for (w, &xi) in self.inv_w.iter_mut().zip(x.iter()) {
            *w = 1.0 / (at + rt * xi.abs());
        }
        let mut need_jac = s != self.shift || !self.jac_ready;
        let mut fresh = false;
        let mut prev = f64::INFINITY;
        let mut prev_w = f64::INFINITY;
        for it in 1..=max_it {
            if need_jac {
                op.eval_jac(x, &mut self.fx, &mut self.jl, &mut self.jd, &mut self.ju);
                if !self.tri.factor_shifted(s, &self.jl, &self.jd, &self.ju) {
                    self.jac_ready = false;
                    return None;
                }
                st.factorizations += 1;
                self.shift = s;
                self.jac_ready = true;
                need_jac = false;
                fresh = true;
                prev = f64::INFINITY;
                prev_w = f64::INFINITY;
                self.crate_ = 1.0;
                for (((d, &r), &f), &xi) in
                    self.delta.iter_mut().zip(rhs).zip(&self.fx).zip(x.iter())
                {
                    *d = r + s * f - xi;
                }
            } else {
                op.residual(x, rhs, s, &mut self.delta);
            }
            st.newton_iterations += 1;
            self.tri.solve_in_place(&mut self.delta);
            let (dmax, ms) = add_and_measure(x, &self.delta, &self.inv_w);
            if !dmax.is_finite() {
                self.jac_ready = false;
                return None;
            }
            let wrms = ms.sqrt();
            if prev_w.is_finite() {
                // contraction rate of the chord iteration, kept across solves
                // while the Jacobian is unchanged (as CVODE does)
                self.crate_ = (0.3 * self.crate_).max(wrms / prev_w);
            }
            prev_w = wrms;
            let rate = dmax / prev;
            // remaining error estimate: the increment itself on the first
            // iteration, rate/(1 - rate) times it afterwards
            let factor = if prev.is_finite() && rate < 0.9 {
                rate / (1.0 - rate)
            } else if prev.is_finite() {
                f64::INFINITY
            } else {
                1.0
            };
            if dmax <= tol
                || (prev.is_finite() && dmax * factor <= tol)
                || (kappa > 0.0 && wrms * self.crate_.min(1.0) <= kappa)
            {
                conserve(total, x, &self.delta);
                return Some(it);
            }
            if prev.is_finite() && rate > 0.3 {
                if fresh && rate > 0.9 {
                    // diverging even with a fresh Jacobian: give up, the step shrinks
                    self.jac_ready = false;
                    return None;
                }
                // slow with a stale Jacobian: refresh it at the current iterate
                need_jac = !fresh || rate > 0.5;
                if need_jac {
                    fresh = false;
                    continue;
                }
            }
            fresh = false;
            prev = dmax;
        }
        self.jac_ready = false;
        None
    }

    /// Linear problems: makes sure the (constant) Jacobian is known and
    /// `I - s J` is factorised. False when a pivot vanished.
    pub(crate) fn prepare_linear(
        &mut self,
        op: &mut Operator,
        x: &[f64],
        s: f64,
        st: &mut Stats,
    ) -> bool {
        if !self.jac_ready {
            op.eval_jac(x, &mut self.fx, &mut self.jl, &mut self.jd, &mut self.ju);
            self.jac_ready = true;
            self.shift = f64::NAN;
        }
        if s != self.shift {
            if !self.tri.factor_shifted(s, &self.jl, &self.jd, &self.ju) {
                return false;
            }
            st.factorizations += 1;
            self.shift = s;
        }
        true
    }

    /// Applies the error filter `(I - s J)^{-1} e` with the last factorisation.
    pub(crate) fn filter(&self, e: &mut [f64]) {
        self.tri.solve_in_place(e);
    }
}
