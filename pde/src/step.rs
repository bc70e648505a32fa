//! Implicit time stepping of the semi-discrete system `dC/dt = f(C)`:
//! backward Euler, Crank-Nicolson with a Rannacher start, the L-stable
//! second-order TR-BDF2, the L-stable fourth-order SDIRK4 and ESDIRK4 (the
//! variable-order BDF lives in [`crate::bdf`]); Newton on the nonlinear terms
//! with an O(N) Thomas solve per iteration; adaptive, fixed or graded steps;
//! output at the requested times.
#![allow(clippy::needless_range_loop)] // index loops over several arrays read clearer in numerical kernels

use crate::error::{PdeError, Result};
use crate::flux::Operator;
use crate::grid::Grid;
use crate::model::Model;
use crate::rosenbrock::{self, RODAS4P};
use crate::thomas::Tridiagonal;

/// The time integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// Backward Euler: first order, L-stable, monotone for any step
    /// (the stage matrix is an M-matrix), so `0 <= C <= 1` always holds.
    BackwardEuler,
    /// Crank-Nicolson: second order, A-stable but not L-stable. A step
    /// initial state makes plain CN ring; the first `rannacher_steps` steps
    /// are therefore each taken as two backward-Euler half steps (Rannacher).
    CrankNicolson,
    /// TR-BDF2 (Bank et al. 1985; Hosea & Shampine 1996): a trapezoidal stage
    /// to `t + gamma dt`, `gamma = 2 - sqrt(2)`, then BDF2; second order,
    /// L-stable, with an embedded error estimate. Both stages share one
    /// matrix `I - (gamma/2) dt J`. The default.
    #[default]
    TrBdf2,
    /// SDIRK4 (Hairer & Wanner): five stages sharing one matrix
    /// `I - dt/4 J`, fourth order, L-stable, embedded third-order estimate.
    /// Fewer steps than TR-BDF2 at tight tolerances.
    Sdirk4,
    /// ESDIRK4(3)6L\[2\]SA of Kennedy & Carpenter (the implicit table of
    /// their ARK4(3)6L\[2\]SA, 2003; ARKODE's default fourth-order DIRK): an
    /// explicit first stage (the slope at the old state, already known),
    /// then five stages sharing one matrix `I - dt/4 J`; fourth order,
    /// L-stable, stiffly accurate, stage order 2 (SDIRK4's is 1), embedded
    /// third-order estimate.
    Esdirk4,
    /// Variable-order (1 to 5), quasi-constant-step BDF in backward
    /// differences, as in Shampine & Reichelt's ode15s (without the NDF
    /// modification): one Newton solve per step, steps landing on the
    /// requested times. Adaptive steps only.
    Bdf,
    /// The numerical differentiation formulas of Klopfenstein and Shampine
    /// (ode15s's default, and SciPy's `BDF`): the BDF above with the
    /// corrector `(1 - kappa_k) G_k (y - y0) + sum_j G_j nabla^j y_n = h f(y)`,
    /// `kappa = (-0.1850, -1/9, -0.0823, -0.0415, 0)`, which at orders 1 to 3
    /// allow steps about a quarter longer for the same error constant, at
    /// slightly smaller stability angles. Adaptive steps only.
    Ndf,
    /// RODASP (Steinebach 1995; Rodas4P), a Rosenbrock method: six
    /// linearly implicit stages sharing one matrix `I - dt/4 J` with the
    /// Jacobian at the step's start, no Newton iteration; fourth order,
    /// L-stable, stiffly accurate, embedded third-order estimate; its
    /// coefficients were chosen to lessen the order reduction of RODAS on
    /// the method of lines of parabolic problems. Needs the exact Jacobian
    /// (which the operator has). See [`crate::rosenbrock`].
    Rodas4p,
}

impl Scheme {
    /// Order of accuracy in time.
    pub fn order(self) -> u32 {
        match self {
            Scheme::BackwardEuler => 1,
            Scheme::Sdirk4 | Scheme::Esdirk4 | Scheme::Rodas4p => 4,
            Scheme::Bdf | Scheme::Ndf => 5,
            _ => 2,
        }
    }

    /// BDF or NDF: the multistep family (adaptive steps only).
    pub fn is_multistep(self) -> bool {
        matches!(self, Scheme::Bdf | Scheme::Ndf)
    }

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::BackwardEuler => "backward-euler",
            Scheme::CrankNicolson => "crank-nicolson",
            Scheme::TrBdf2 => "tr-bdf2",
            Scheme::Sdirk4 => "sdirk4",
            Scheme::Esdirk4 => "esdirk4",
            Scheme::Bdf => "bdf",
            Scheme::Ndf => "ndf",
            Scheme::Rodas4p => "rodas4p",
        }
    }

    /// Parses [`Scheme::name`] (also `be`, `cn`, `trbdf2`).
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "backward-euler" | "be" => Ok(Scheme::BackwardEuler),
            "crank-nicolson" | "cn" => Ok(Scheme::CrankNicolson),
            "tr-bdf2" | "trbdf2" => Ok(Scheme::TrBdf2),
            "sdirk4" => Ok(Scheme::Sdirk4),
            "esdirk4" => Ok(Scheme::Esdirk4),
            "bdf" => Ok(Scheme::Bdf),
            "ndf" => Ok(Scheme::Ndf),
            "rodas4p" => Ok(Scheme::Rodas4p),
            _ => Err(PdeError::invalid(
                "scheme",
                s,
                "backward-euler | crank-nicolson | tr-bdf2 | sdirk4 | esdirk4 | bdf | ndf | rodas4p",
            )),
        }
    }
}

/// Settings of the time integrator.
#[derive(Debug, Clone, Copy)]
pub struct SolverOptions {
    /// The scheme.
    pub scheme: Scheme,
    /// Relative tolerance of the local error (per step, weighted RMS norm).
    pub rtol: f64,
    /// Absolute tolerance of the local error.
    pub atol: f64,
    /// A fixed step in seconds: no error control (steps are still split when
    /// Newton fails or a bound would be broken, and shortened to hit output times).
    pub dt_fixed_s: Option<f64>,
    /// First step in seconds (adaptive mode); estimated when absent.
    pub dt_initial_s: Option<f64>,
    /// Largest step in seconds.
    pub dt_max_s: Option<f64>,
    /// BDF only: cover `[0, damped_start_s]` by two backward-Euler steps
    /// before the BDF starts, the analogue of the Rannacher start of the
    /// one-step schemes. It skips resolving the fast start of a step initial
    /// state: profiles before about `10 damped_start_s` are less accurate.
    pub damped_start_s: Option<f64>,
    /// Fixed steps only: each step is `dt_growth` times the last (up to
    /// `dt_max_s`), a geometrically graded schedule that resolves the fast
    /// start of a step initial state and then takes long steps. 1 = uniform.
    pub dt_growth: f64,
    /// Damped (Rannacher) start of the one-step schemes (CN, TR-BDF2, SDIRK4,
    /// ESDIRK4, RODASP): the first `rannacher_steps` steps are each two backward-Euler
    /// half steps (it caps the observed order at 2, see `convergence`). Plain
    /// CN rings on a step initial state, and TR-BDF2's stability function is
    /// negative (about `-4.8 / |dt lambda|`) for stiff modes, so both would
    /// overshoot `[0, 1]` on the first large steps; the damped start removes
    /// the stiff content first and keeps second order.
    pub rannacher_steps: usize,
    /// Newton converges when `max |delta C| <= newton_tol`, or, for a
    /// nonlinear problem, when the increment's weighted RMS norm (weights
    /// `1 / (atol + rtol |C|)`), times the contraction rate observed with the
    /// current Jacobian (at most 1), is below `newton_kappa`: a small
    /// fraction of the local error the step is allowed anyway (as CVODE does).
    pub newton_tol: f64,
    /// See `newton_tol`; 0 demands `newton_tol` always.
    pub newton_kappa: f64,
    /// Shampine's filter `(I - s J)^{-1} e` on the error estimate: right for
    /// stiff diffusion (the raw estimate of a step initial state is far too
    /// pessimistic), but it also shrinks the estimate of fast advective
    /// errors by about the Courant number; turn it off for drift-dominated runs.
    /// RODASP does not use it: its estimate, the difference from its
    /// L-stable embedded solution, damps the stiff components itself.
    pub error_filter: bool,
    /// Newton iterations before a step is rejected and retried smaller.
    pub max_newton: usize,
    /// Accepted plus rejected steps before giving up.
    pub max_steps: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            scheme: Scheme::TrBdf2,
            rtol: 1e-6,
            atol: 1e-8,
            dt_fixed_s: None,
            dt_initial_s: None,
            dt_max_s: None,
            damped_start_s: None,
            dt_growth: 1.0,
            rannacher_steps: 4,
            newton_tol: 1e-12,
            newton_kappa: 0.1,
            error_filter: true,
            max_newton: 40,
            max_steps: 10_000_000,
        }
    }
}

impl SolverOptions {
    /// Checks the settings; errors name the field.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, x: f64| -> Result<()> {
            if !(x.is_finite() && x > 0.0) {
                return Err(PdeError::invalid(name, x, "finite and > 0"));
            }
            Ok(())
        };
        pos("rtol", self.rtol)?;
        pos("atol", self.atol)?;
        pos("newton_tol", self.newton_tol)?;
        if !(self.newton_kappa.is_finite() && (0.0..=1.0).contains(&self.newton_kappa)) {
            return Err(PdeError::invalid(
                "newton_kappa",
                self.newton_kappa,
                "0 <= newton_kappa <= 1",
            ));
        }
        if let Some(dt) = self.dt_fixed_s {
            pos("dt_s", dt)?;
        }
        if let Some(dt) = self.dt_initial_s {
            pos("dt_initial_s", dt)?;
        }
        if let Some(dt) = self.dt_max_s {
            pos("dt_max_s", dt)?;
        }
        if let Some(dt) = self.damped_start_s {
            pos("damped_start_s", dt)?;
        }
        if !(self.dt_growth.is_finite() && (1.0..=10.0).contains(&self.dt_growth)) {
            return Err(PdeError::invalid(
                "dt_growth",
                self.dt_growth,
                "1 <= dt_growth <= 10",
            ));
        }
        if let (true, Some(dt)) = (self.scheme.is_multistep(), self.dt_fixed_s) {
            return Err(PdeError::invalid(
                "dt_s",
                dt,
                &format!(
                    "absent with scheme = \"{}\" (it controls its own steps)",
                    self.scheme.name()
                ),
            ));
        }
        if self.max_newton == 0 {
            return Err(PdeError::invalid("max_newton", 0, "an integer >= 1"));
        }
        Ok(())
    }
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error too large, Newton failed, or a bound broken).
    pub rejected: usize,
    /// Newton iterations (one per stage for a linear problem; for RODASP,
    /// which iterates nothing, its stages, each one solve like an iteration).
    pub newton_iterations: usize,
    /// Tridiagonal factorisations.
    pub factorizations: usize,
    /// Steps redone with backward Euler because the second-order step left
    /// the bounds `0 <= C <= 1`.
    pub bound_fallbacks: usize,
    /// Smallest C over all accepted steps.
    pub c_min: f64,
    /// Largest C over all accepted steps.
    pub c_max: f64,
}

/// Profiles at the requested times.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The grid.
    pub grid: Grid,
    /// Output times in seconds.
    pub times_s: Vec<f64>,
    /// Cell averages, one vector per output time.
    pub profiles: Vec<Vec<f64>>,
    /// Counters.
    pub stats: Stats,
}

/// Newton's method for a stage `x - s f(x) = rhs`, with its workspace.
#[derive(Debug)]
pub(crate) struct Newton {
    jl: Vec<f64>,
    jd: Vec<f64>,
    ju: Vec<f64>,
    fx: Vec<f64>,
    delta: Vec<f64>,
    tri: Tridiagonal,
    /// Shift of the current factorisation (linear problems reuse it).
    shift: f64,
    jac_ready: bool,
    /// Weights of the relative convergence test: (atol, rtol, kappa).
    weights: (f64, f64, f64),
    /// `1 / (atol + rtol |x|)` at the start of a solve.
    inv_w: Vec<f64>,
    /// Demand `newton_tol` (no relative test): set after a step broke the
    /// bounds, so that the retry is converged to round-off.
    pub(crate) strict: bool,
    /// Observed contraction rate of the chord iteration (1 after a new Jacobian).
    crate_: f64,
}

impl Newton {
    fn new(n: usize) -> Self {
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
    fn solve(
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
    fn prepare_linear(&mut self, op: &mut Operator, x: &[f64], s: f64, st: &mut Stats) -> bool {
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
    fn filter(&self, e: &mut [f64]) {
        self.tri.solve_in_place(e);
    }
}

/// Sum with eight independent accumulators (vectorises; rounding about
/// `sqrt(N / 8) eps` relative). Conservation does not accumulate this error:
/// every stage is pulled back to the same total.
fn sum8(v: &[f64]) -> f64 {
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
fn add_and_measure(x: &mut [f64], d: &[f64], w: &[f64]) -> (f64, f64) {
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

/// Which state vector a stage solve writes.
#[derive(Clone, Copy)]
pub(crate) enum Stage {
    U1,
    Ug,
}

/// What one step attempt produced.
pub(crate) enum Attempt {
    /// The step solved; the weighted local-error estimate (0 in fixed mode).
    Solved(f64),
    /// Newton failed.
    NewtonFailed,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    Be,
    RannacherBe,
    Cn,
    TrBdf2,
    Sdirk4,
    Esdirk4,
    Rodas4p,
}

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

/// The integrator for one model on one grid, with all workspace allocated
/// once: a time loop allocates nothing.
#[derive(Debug)]
pub struct Solver {
    pub(crate) op: Operator,
    pub(crate) opts: SolverOptions,
    pub(crate) initial: Vec<f64>,
    pub(crate) newton: Newton,
    pub(crate) u: Vec<f64>,
    pub(crate) u1: Vec<f64>,
    pub(crate) ug: Vec<f64>,
    pub(crate) f0: Vec<f64>,
    pub(crate) f1: Vec<f64>,
    pub(crate) fg: Vec<f64>,
    pub(crate) fprev: Vec<f64>,
    pub(crate) rhs: Vec<f64>,
    pub(crate) err: Vec<f64>,
    /// Stage slopes of SDIRK4 (allocated only for that scheme).
    kst: Vec<Vec<f64>>,
    /// Workspace of the Rosenbrock scheme (allocated only for it).
    pub(crate) ros: Option<rosenbrock::Work>,
    pub(crate) lo_bound: f64,
    pub(crate) hi_bound: f64,
    /// `sum_i C_i` of the initial state.
    pub(crate) total: f64,
    pub(crate) stats: Stats,
}

const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;

impl Solver {
    /// Builds a solver for `model` on `cells` cells.
    pub fn new(model: &Model, cells: usize, opts: SolverOptions) -> Result<Self> {
        model.validate(crate::model::Units::Si)?;
        opts.validate()?;
        let grid = Grid::new(model.length_m, cells)?;
        check_stiffness(model, &grid)?;
        let initial = model.initial.cell_averages(&grid);
        let mut newton = Newton::new(cells);
        newton.weights = (opts.atol, opts.rtol, opts.newton_kappa);
        if let Some(k) = initial.iter().position(|c| !c.is_finite()) {
            return Err(PdeError::invalid(
                &format!("initial c[{k}]"),
                initial[k],
                "finite",
            ));
        }
        let cmin = initial.iter().copied().fold(0.0, f64::min);
        let cmax = initial.iter().copied().fold(1.0, f64::max);
        let n = cells;
        let total = sum8(&initial);
        let v = || vec![0.0; n];
        Ok(Solver {
            op: Operator::new(model, grid),
            opts,
            initial,
            newton,
            u: v(),
            u1: v(),
            ug: v(),
            f0: v(),
            f1: v(),
            fg: v(),
            fprev: v(),
            rhs: v(),
            err: v(),
            kst: if matches!(opts.scheme, Scheme::Sdirk4 | Scheme::Esdirk4) {
                (0..5).map(|_| v()).collect()
            } else {
                vec![]
            },
            ros: (opts.scheme == Scheme::Rodas4p).then(|| rosenbrock::Work::new(n)),
            lo_bound: cmin - 1e-12,
            hi_bound: if model.bounded_above() {
                cmax + 1e-12
            } else {
                f64::INFINITY
            },
            total,
            stats: Stats::default(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> Grid {
        *self.op.grid()
    }

    /// The cell averages of the initial state.
    pub fn initial(&self) -> &[f64] {
        &self.initial
    }

    /// Integrates from the initial state and returns the profiles at `times_s`
    /// (non-decreasing, `>= 0`; `0` gives the initial state).
    pub fn solve(&mut self, times_s: &[f64]) -> Result<Solution> {
        let mut profiles = Vec::with_capacity(times_s.len());
        self.run(times_s, &mut |_, c| profiles.push(c.to_vec()))?;
        Ok(Solution {
            grid: self.grid(),
            times_s: times_s.to_vec(),
            profiles,
            stats: self.stats,
        })
    }

    /// Forgets the Newton Jacobian (after repeated failures).
    pub(crate) fn newton_reset(&mut self) {
        self.newton.jac_ready = false;
        self.newton.shift = f64::NAN;
    }

    /// Counters of the last run.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Like [`Solver::solve`], but hands each profile to `sink(t, c)` instead
    /// of storing it.
    pub fn run(&mut self, times_s: &[f64], sink: &mut dyn FnMut(f64, &[f64])) -> Result<()> {
        check_times(times_s)?;
        if self.opts.scheme.is_multistep() {
            return self.run_bdf(times_s, sink);
        }
        self.stats = Stats {
            c_min: f64::INFINITY,
            c_max: f64::NEG_INFINITY,
            ..Stats::default()
        };
        self.u.copy_from_slice(&self.initial);
        self.track_bounds();
        if let Some(w) = self.ros.as_mut() {
            w.reset();
        }
        let opts = self.opts;
        let t_end = *times_s.last().unwrap();
        if let Some(h) = opts.dt_fixed_s {
            check_fixed_steps(h, t_end, opts.max_steps)?;
        }
        self.op.eval(&self.u, &mut self.f0);
        let mut t = 0.0f64;
        let mut dt = match (opts.dt_fixed_s, opts.dt_initial_s) {
            (Some(h), _) | (None, Some(h)) => h,
            (None, None) => self.initial_step(t_end),
        };
        if let Some(m) = opts.dt_max_s {
            dt = dt.min(m);
        }
        let mut have_prev = false;
        let mut h_prev = 0.0;
        let mut force_be = false;
        let mut bound_rejects = 0usize;
        let mut just_rejected = false;
        let mut attempts = 0usize;
        let mut out = 0usize;
        while out < times_s.len() {
            let target = times_s[out];
            if t >= target {
                sink(target, &self.u);
                out += 1;
                continue;
            }
            attempts += 1;
            if attempts > opts.max_steps {
                return Err(PdeError::IntegrationFailed {
                    t_s: t,
                    reason: too_many_steps(opts.max_steps, t_end),
                });
            }
            let remaining = target - t;
            let (h, lands) = if dt >= remaining * (1.0 - 1e-12) {
                (remaining, true)
            } else {
                (dt, false)
            };
            if underflows(h, t) && !lands {
                return Err(PdeError::IntegrationFailed {
                    t_s: t,
                    reason: format!("step size {h:e} s underflows"),
                });
            }
            let mode = if force_be {
                Mode::Be
            } else {
                match opts.scheme {
                    Scheme::BackwardEuler => Mode::Be,
                    _ if self.stats.steps < opts.rannacher_steps => Mode::RannacherBe,
                    Scheme::CrankNicolson => Mode::Cn,
                    Scheme::TrBdf2 => Mode::TrBdf2,
                    Scheme::Sdirk4 => Mode::Sdirk4,
                    Scheme::Esdirk4 => Mode::Esdirk4,
                    Scheme::Rodas4p => Mode::Rodas4p,
                    Scheme::Bdf | Scheme::Ndf => unreachable!("BDF and NDF run in run_bdf"),
                }
            };
            let adaptive = opts.dt_fixed_s.is_none();
            let attempt = self.try_step(mode, h, adaptive, have_prev, h_prev);
            // exponent of the controller: the order of the error estimate
            let order = match mode {
                Mode::Be | Mode::RannacherBe => 1.0,
                // the fourth-order schemes embed third-order solutions
                Mode::Sdirk4 | Mode::Esdirk4 | Mode::Rodas4p => 3.0,
                _ => 2.0,
            };
            let err = match attempt {
                Attempt::NewtonFailed => {
                    self.stats.rejected += 1;
                    dt = h * 0.25;
                    just_rejected = true;
                    continue;
                }
                Attempt::Solved(e) => e,
            };
            if adaptive && err > 1.0 {
                self.stats.rejected += 1;
                dt = h * (0.9 * err.powf(-1.0 / (order + 1.0))).clamp(0.1, 0.9);
                just_rejected = true;
                continue;
            }
            let (lo, hi) = self
                .u1
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let in_bounds = lo >= self.lo_bound && hi <= self.hi_bound;
            if !in_bounds {
                self.newton.strict = true;
            }
            if !in_bounds && mode != Mode::Be {
                self.stats.rejected += 1;
                bound_rejects += 1;
                if bound_rejects >= 3 {
                    force_be = true;
                    self.stats.bound_fallbacks += 1;
                    dt = h;
                } else {
                    dt = h * 0.5;
                }
                just_rejected = true;
                continue;
            }
            // accept
            self.newton.strict = false;
            std::mem::swap(&mut self.fprev, &mut self.f0);
            std::mem::swap(&mut self.f0, &mut self.f1);
            std::mem::swap(&mut self.u, &mut self.u1);
            have_prev = true;
            h_prev = h;
            t = if lands { target } else { t + h };
            self.stats.steps += 1;
            self.stats.c_min = self.stats.c_min.min(lo);
            self.stats.c_max = self.stats.c_max.max(hi);
            force_be = false;
            bound_rejects = 0;
            dt = if adaptive {
                let fac_max = if just_rejected { 1.0 } else { 5.0 };
                let fac = if err > 0.0 {
                    0.9 * err.powf(-1.0 / (order + 1.0))
                } else {
                    fac_max
                };
                let proposal = h * fac.clamp(0.2, fac_max);
                if lands {
                    proposal.max(dt.min(proposal * 5.0))
                } else {
                    proposal
                }
            } else if opts.dt_growth != 1.0 {
                h * opts.dt_growth
            } else {
                opts.dt_fixed_s.unwrap()
            };
            if let Some(m) = opts.dt_max_s {
                dt = dt.min(m);
            }
            just_rejected = false;
        }
        Ok(())
    }

    pub(crate) fn track_bounds(&mut self) {
        let (lo, hi) = min_max(&self.u);
        self.stats.c_min = self.stats.c_min.min(lo);
        self.stats.c_max = self.stats.c_max.max(hi);
    }

    /// Hairer's starting-step heuristic `0.01 ||u0|| / ||f(u0)||`.
    pub(crate) fn initial_step(&self, t_end: f64) -> f64 {
        let d0 = self.wrms(&self.u, &self.u, &self.u);
        let d1 = self.wrms(&self.f0, &self.u, &self.u);
        let h = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6 * t_end
        } else {
            0.01 * d0 / d1
        };
        h.min(t_end).max(1e-12 * t_end)
    }

    /// Weighted RMS norm of `e` with weights `atol + rtol max(|a|, |b|)`.
    pub(crate) fn wrms(&self, e: &[f64], a: &[f64], b: &[f64]) -> f64 {
        wrms(e, a, b, self.opts.rtol, self.opts.atol)
    }

    fn be(&mut self, h: f64, from_u: bool) -> bool {
        // rhs = current state (u, or u1 after a first half step)
        if from_u {
            self.rhs.copy_from_slice(&self.u);
            self.u1.copy_from_slice(&self.u);
        } else {
            self.rhs.copy_from_slice(&self.u1);
        }
        self.stage(h, Stage::U1)
    }

    /// TR-BDF2 for a linear problem, fused: each stage is one solve in delta
    /// form whose right-hand side follows from the previous stage without
    /// evaluating `f` at the guess (`s f(U_g) = U_g - U_n - s f_n` exactly for a
    /// linear `f`).
    fn trbdf2_linear(&mut self, h: f64, adaptive: bool) -> Attempt {
        let s = 0.5 * GAMMA * h;
        if !self
            .newton
            .prepare_linear(&mut self.op, &self.u, s, &mut self.stats)
        {
            return Attempt::NewtonFailed;
        }
        let w1 = 1.0 / (GAMMA * (2.0 - GAMMA));
        let w0 = (1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA));
        // stage 1, guess U_n: residual (U_n + s f_n) + s f_n - U_n = 2 s f_n
        for (r, &f) in self.rhs.iter_mut().zip(&self.f0) {
            *r = 2.0 * s * f;
        }
        self.newton.tri.solve_in_place(&mut self.rhs);
        for ((g, &u), &d) in self.ug.iter_mut().zip(&self.u).zip(&self.rhs) {
            *g = u + d;
        }
        // (the amount is restored once, on the new state below)
        // stage 2, guess U_g: residual w1 U_g - (w0 + 1) U_n - s f_n
        for (((r, &g), &u), &f) in self.rhs.iter_mut().zip(&self.ug).zip(&self.u).zip(&self.f0) {
            *r = w1 * g - (w0 + 1.0) * u - s * f;
        }
        self.newton.tri.solve_in_place(&mut self.rhs);
        for ((x, &g), &d) in self.u1.iter_mut().zip(&self.ug).zip(&self.rhs) {
            *x = g + d;
        }
        conserve(self.total, &mut self.u1, &self.rhs);
        self.stats.newton_iterations += 2;
        let inv_s = 1.0 / s;
        // f at the new state, evaluated (not inferred), so that no rounding
        // is carried from step to step.
        self.op.eval(&self.u1, &mut self.f1);
        if !self.u1.iter().all(|v| v.is_finite()) {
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
        for ((((e, &g), &u), &f0), &f1) in self
            .err
            .iter_mut()
            .zip(&self.ug)
            .zip(&self.u)
            .zip(&self.f0)
            .zip(&self.f1)
        {
            let fg = (g - u) * inv_s - f0;
            *e = 2.0 * c3 * h * (a0 * f0 + ag * fg + a1 * f1);
        }
        if self.opts.error_filter {
            self.newton.filter(&mut self.err);
        }
        Attempt::Solved(self.wrms(&self.err, &self.u, &self.u1))
    }

    /// Solves the stage `x - s f(x) = rhs` into `u1` or `ug` (holding the guess).
    pub(crate) fn stage(&mut self, s: f64, into: Stage) -> bool {
        let x = match into {
            Stage::U1 => &mut self.u1,
            Stage::Ug => &mut self.ug,
        };
        let (tol, it) = (self.opts.newton_tol, self.opts.max_newton);
        self.newton
            .solve(
                &mut self.op,
                s,
                &self.rhs,
                x,
                tol,
                it,
                &mut self.stats,
                self.total,
            )
            .is_some()
    }

    /// One implicit stage of SDIRK4 or ESDIRK4: `Y = rhs + s f(Y)` into
    /// `ug` from the guess `rhs + s K_{st-1}` (the last known slope), then
    /// its slope `K_st = (Y - rhs) / s` (exact for the converged stage) into
    /// `kst[st]`. False when Newton failed.
    fn dirk_stage(&mut self, s: f64, st: usize) -> bool {
        let prev = if st == 0 { &self.f0 } else { &self.kst[st - 1] };
        for ((g, &r), &k) in self.ug.iter_mut().zip(&self.rhs).zip(prev) {
            *g = r + s * k;
        }
        if !self.stage(s, Stage::Ug) {
            return false;
        }
        let inv_s = 1.0 / s;
        for ((k, &y), &r) in self.kst[st].iter_mut().zip(&self.ug).zip(&self.rhs) {
            *k = (y - r) * inv_s;
        }
        true
    }

    fn try_step(
        &mut self,
        mode: Mode,
        h: f64,
        adaptive: bool,
        have_prev: bool,
        h_prev: f64,
    ) -> Attempt {
        if mode == Mode::Rodas4p {
            return self.try_rosenbrock(&RODAS4P, h, adaptive);
        }
        // another scheme takes this step: a pending Rosenbrock Jacobian
        // would belong to a state that is not the next one
        if let Some(w) = self.ros.as_mut() {
            w.forget_pending();
        }
        if mode == Mode::TrBdf2 && self.op.is_linear() {
            return self.trbdf2_linear(h, adaptive);
        }
        let n = self.u.len();
        match mode {
            Mode::Be => {
                if !self.be(h, true) {
                    return Attempt::NewtonFailed;
                }
                self.op.eval(&self.u1, &mut self.f1);
                if !adaptive {
                    return Attempt::Solved(0.0);
                }
                for i in 0..n {
                    self.err[i] = 0.5 * h * (self.f1[i] - self.f0[i]);
                }
            }
            Mode::RannacherBe => {
                let hh = 0.5 * h;
                if !self.be(hh, true) {
                    return Attempt::NewtonFailed;
                }
                self.op.eval(&self.u1, &mut self.fg);
                for i in 0..n {
                    self.err[i] = 0.5 * hh * (self.fg[i] - self.f0[i]);
                }
                if !self.be(hh, false) {
                    return Attempt::NewtonFailed;
                }
                self.op.eval(&self.u1, &mut self.f1);
                if !adaptive {
                    return Attempt::Solved(0.0);
                }
                for i in 0..n {
                    self.err[i] += 0.5 * hh * (self.f1[i] - self.fg[i]);
                }
            }
            Mode::Cn => {
                let s = 0.5 * h;
                for i in 0..n {
                    self.rhs[i] = self.u[i] + s * self.f0[i];
                }
                self.u1.copy_from_slice(&self.u);
                if !self.stage(s, Stage::U1) {
                    return Attempt::NewtonFailed;
                }
                self.op.eval(&self.u1, &mut self.f1);
                if !adaptive {
                    return Attempt::Solved(0.0);
                }
                if have_prev {
                    // LTE of the trapezoidal rule, -(h^3/12) u''', with u''' = 2 f[t_{n-1}, t_n, t_{n+1}].
                    let c = h * h * h / 12.0 * 2.0 / (h + h_prev);
                    for i in 0..n {
                        let u3 =
                            (self.f1[i] - self.f0[i]) / h - (self.f0[i] - self.fprev[i]) / h_prev;
                        self.err[i] = c * u3;
                    }
                } else {
                    for i in 0..n {
                        self.err[i] = 0.5 * h * (self.f1[i] - self.f0[i]);
                    }
                }
            }
            Mode::Rodas4p => unreachable!("taken above"),
            Mode::Sdirk4 | Mode::Esdirk4 => {
                // SDIRK4: five implicit stages Y = rhs + h/4 f(Y). ESDIRK4:
                // an explicit first stage, whose slope is f0, then five.
                let explicit_first = mode == Mode::Esdirk4;
                let s = 0.25 * h;
                for st in 0..5 {
                    // rhs = u + h sum_{j < st} a_{st j} K_j, one axpy per earlier stage
                    if explicit_first {
                        let a0 = h * ESDIRK4_A[st][0];
                        for ((r, &u), &f) in self.rhs.iter_mut().zip(&self.u).zip(&self.f0) {
                            *r = u + a0 * f;
                        }
                        for j in 1..=st {
                            let a = h * ESDIRK4_A[st][j];
                            if a != 0.0 {
                                for (r, &k) in self.rhs.iter_mut().zip(&self.kst[j - 1]) {
                                    *r += a * k;
                                }
                            }
                        }
                    } else {
                        self.rhs.copy_from_slice(&self.u);
                        for j in 0..st {
                            let a = h * SDIRK4_A[st][j];
                            for (r, &k) in self.rhs.iter_mut().zip(&self.kst[j]) {
                                *r += a * k;
                            }
                        }
                    }
                    if !self.dirk_stage(s, st) {
                        return Attempt::NewtonFailed;
                    }
                }
                // stiffly accurate: the last stage is the new state
                self.u1.copy_from_slice(&self.ug);
                self.op.eval(&self.u1, &mut self.f1);
                if !adaptive {
                    return Attempt::Solved(0.0);
                }
                // error h sum_j (b_j - b^_j) K_j, b = the last row of A
                if explicit_first {
                    let e0 = h * (ESDIRK4_A[4][0] - ESDIRK4_BHAT[0]);
                    for (e, &f) in self.err.iter_mut().zip(&self.f0) {
                        *e = e0 * f;
                    }
                    for j in 1..6 {
                        let b = if j < 5 { ESDIRK4_A[4][j] } else { 0.25 };
                        let a = h * (b - ESDIRK4_BHAT[j]);
                        if a != 0.0 {
                            for (e, &k) in self.err.iter_mut().zip(&self.kst[j - 1]) {
                                *e += a * k;
                            }
                        }
                    }
                } else {
                    self.err.fill(0.0);
                    for j in 0..4 {
                        let a = h * (SDIRK4_A[4][j] - SDIRK4_BHAT[j]);
                        for (e, &k) in self.err.iter_mut().zip(&self.kst[j]) {
                            *e += a * k;
                        }
                    }
                    let a = h * (SDIRK4_A[4][4] - SDIRK4_BHAT[4]);
                    for (e, &k) in self.err.iter_mut().zip(&self.kst[4]) {
                        *e += a * k;
                    }
                }
            }
            Mode::TrBdf2 => {
                let s = 0.5 * GAMMA * h;
                for i in 0..n {
                    self.rhs[i] = self.u[i] + s * self.f0[i];
                }
                self.ug.copy_from_slice(&self.u);
                if !self.stage(s, Stage::Ug) {
                    return Attempt::NewtonFailed;
                }
                let w1 = 1.0 / (GAMMA * (2.0 - GAMMA));
                let w0 = (1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA));
                for i in 0..n {
                    self.rhs[i] = w1 * self.ug[i] - w0 * self.u[i];
                    // extrapolated guess for the BDF2 stage
                    self.u1[i] = self.ug[i] + (self.ug[i] - self.u[i]) * ((1.0 - GAMMA) / GAMMA);
                }
                if !self.stage(s, Stage::U1) {
                    return Attempt::NewtonFailed;
                }
                self.op.eval(&self.u1, &mut self.f1);
                if !adaptive {
                    return Attempt::Solved(0.0);
                }
                self.op.eval(&self.ug, &mut self.fg);
                // Embedded estimate: LTE = C h^3 u''', u''' from the three stage slopes.
                let c3 = (-3.0 * GAMMA * GAMMA + 4.0 * GAMMA - 2.0) / (12.0 * (2.0 - GAMMA));
                let (a0, ag, a1) = (
                    1.0 / GAMMA,
                    -1.0 / (GAMMA * (1.0 - GAMMA)),
                    1.0 / (1.0 - GAMMA),
                );
                for i in 0..n {
                    self.err[i] =
                        2.0 * c3 * h * (a0 * self.f0[i] + ag * self.fg[i] + a1 * self.f1[i]);
                }
            }
        }
        // Shampine's filter: (I - s J)^{-1} e damps the stiff components.
        if self.opts.error_filter {
            self.newton.filter(&mut self.err);
        }
        Attempt::Solved(self.wrms(&self.err, &self.u, &self.u1))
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

/// The stiffest rate a model may have: `4 D_max / h^2 + |v|_max / h` in
/// 1/s. Beyond it a step's Newton system loses double precision and the
/// adaptive steps stall (a D of 1e20 cm^2/s, or a cylinder 1e-30 cm long,
/// ran for minutes without an answer: issue 21, item 10); kiln's drums are
/// near 1 1/s.
pub const MAX_STIFFNESS_PER_S: f64 = 1e16;

/// The latest output time: 1e18 s (3e10 years). No mixing time comes near
/// it (0.3 L^2 / D is 3e13 s for a 100 m kiln at D = 1e-6 cm^2/s).
pub const MAX_TIME_S: f64 = 1e18;

/// Checks that `model` on `grid` is not too stiff to integrate (see
/// [`MAX_STIFFNESS_PER_S`]); the error names D, the cell size and the
/// inputs that set them.
fn check_stiffness(model: &Model, grid: &Grid) -> Result<()> {
    let h = grid.h();
    let d = model.diffusion.d_max();
    let v = (0..=256)
        .map(|k| {
            model
                .drift
                .velocity(-0.5 * model.length_m + model.length_m * k as f64 / 256.0)
                .abs()
        })
        .fold(0.0, f64::max);
    let rate = 4.0 * d / (h * h) + v / h;
    if rate.is_finite() && rate <= MAX_STIFFNESS_PER_S {
        return Ok(());
    }
    Err(PdeError::invalid(
        "4 D / h^2 + |v| / h",
        format!("{rate:e} 1/s"),
        &format!(
            "at most {MAX_STIFFNESS_PER_S:e} 1/s: D up to {:.3e} cm^2/s on cells of h = {:.3e} cm (length_cm / cells){}; beyond it the steps lose double precision (lower D or the drift, or a longer cylinder or fewer cells)",
            d * 1e4,
            h * 1e2,
            if v > 0.0 { format!(", drift up to {:.3e} cm/s", v * 1e2) } else { String::new() }
        ),
    ))
}

/// Checks that fixed steps of `dt_s` reach `t_end_s` within `max_steps`.
fn check_fixed_steps(dt_s: f64, t_end_s: f64, max_steps: usize) -> Result<()> {
    let n = t_end_s / dt_s;
    if n <= max_steps as f64 {
        return Ok(());
    }
    Err(PdeError::invalid(
        "dt_s",
        dt_s,
        &format!(
            "a step that reaches the last time {t_end_s} s in at most max_steps = {max_steps} steps (dt_s >= {:e} s; it would take {n:.3e})",
            t_end_s / max_steps as f64
        ),
    ))
}

/// The reason of a run that used up its step budget.
pub(crate) fn too_many_steps(max_steps: usize, t_end_s: f64) -> String {
    format!(
        "more than max_steps = {max_steps} steps (accepted and rejected) before the last time {t_end_s} s: the tolerances (rtol, atol), dt_max_s or the model's stiffness ask for more work than a solve is given"
    )
}

/// Checks an output-time list: non-empty, finite, `>= 0`, non-decreasing.
pub fn check_times(times_s: &[f64]) -> Result<()> {
    if times_s.is_empty() {
        return Err(PdeError::invalid(
            "times_s",
            "[]",
            "a non-empty list of times >= 0",
        ));
    }
    for (k, &t) in times_s.iter().enumerate() {
        if !t.is_finite() || !(0.0..=MAX_TIME_S).contains(&t) {
            return Err(PdeError::invalid(
                &format!("times_s[{k}]"),
                t,
                &format!("0 <= t <= {MAX_TIME_S:e} s"),
            ));
        }
        if k > 0 && t < times_s[k - 1] {
            return Err(PdeError::invalid(
                &format!("times_s[{k}]"),
                t,
                "non-decreasing times",
            ));
        }
    }
    Ok(())
}

/// Solves `model` on `cells` cells and returns the profiles at `times_s`.
pub fn solve(
    model: &Model,
    cells: usize,
    times_s: &[f64],
    opts: SolverOptions,
) -> Result<Solution> {
    Solver::new(model, cells, opts)?.solve(times_s)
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
