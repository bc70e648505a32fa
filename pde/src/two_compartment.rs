//! The two-compartment model of a rotating drum, Eq. (two_compartment): a
//! flowing layer that mixes axially and a core that traps small particles
//! and exchanges with it (the picture of normal spreading in the flowing
//! layer and slow transport where the small grains are buried in a
//! segregated core; the core forms by the stopping and percolation of the
//! small grains, arXiv cond-mat/0612056).
//!
//! At each z a fraction `phi` of the grains lies in the core, `1 - phi`
//! circulates through the flowing layer. `a(z, t)` is the small-particle
//! fraction of the circulating grains, `b(z, t)` that of the core, and the
//! measured concentration is `C = (1 - phi) a + phi b`:
//!
//! ```text
//! da/dt = D d^2a/dz^2 - phi / (1 - phi) R,
//! db/dt = R,          R = k [ beta a (1 - b) - (1 - a) b ],
//! ```
//!
//! zero flux of `a` at both end caps. Core and layer swap grains at the rate
//! `k`; a small grain enters the core `beta` times as readily as a large
//! one (`beta > 1`: the core traps small grains). `R` vanishes in pure
//! regions, keeps `0 <= a, b <= 1`, and conserves `int C dz`. Its long-time
//! state is mixed (uniform `a`, `b` with `b / (1 - b) = beta a / (1 - a)`),
//! reached through a spreading slowed by the core's uptake, not an arrest:
//! where `k` is fast the model is one D(C), `D (1 - phi) / (1 - phi + phi
//! db/da)`, and `C` spreads as `sqrt(t)` (Boltzmann), so a slowing
//! exponent needs the exchange's own time `1 / k`.
//!
//! Numerics: the finite volumes of [`crate::flux`] for `a`; TR-BDF2 with
//! its embedded error estimate and adaptive steps (a damped start of
//! backward-Euler half steps), each stage solved by Newton with the core
//! eliminated cell by cell (`db` from its own row), which leaves one
//! tridiagonal solve for `da` per iteration.
#![allow(clippy::needless_range_loop)] // index loops over several arrays read clearer in numerical kernels

use crate::error::{PdeError, Result};
use crate::grid::Grid;
use crate::model::Units;
use crate::step::{Scheme, Solution, SolverOptions, Stats};
use crate::thomas::Tridiagonal;

/// The parameters of Eq. (two_compartment), SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreModel {
    /// Cylinder length L, m.
    pub length_m: f64,
    /// Axial D of the flowing layer, m^2/s.
    pub d_m2_s: f64,
    /// Exchange rate k between core and layer, 1/s.
    pub exchange_per_s: f64,
    /// The core's preference beta for small grains (> 0; 1: none).
    pub bias: f64,
    /// The core's fraction phi of the grains (0 < phi < 1).
    pub core_fraction: f64,
    /// The initial step: small grains (C = 1) left of this position, m.
    pub interface_m: f64,
}

impl CoreModel {
    /// Checks every parameter; errors name the field in the units `u`.
    pub fn validate(&self, u: Units) -> Result<()> {
        let (d_name, d_scale) = match u {
            Units::Si => ("d_m2_s", 1.0),
            Units::Cgs => ("d_cm2_s", 1e4),
        };
        let check = |name: &str, x: f64, scale: f64, ok: bool, allowed: &str| {
            if x.is_finite() && ok {
                Ok(())
            } else {
                Err(PdeError::invalid(name, x * scale, allowed))
            }
        };
        let (l_name, l_scale) = match u {
            Units::Si => ("length_m", 1.0),
            Units::Cgs => ("length_cm", 100.0),
        };
        check(
            l_name,
            self.length_m,
            l_scale,
            self.length_m > 0.0,
            "finite and > 0",
        )?;
        check(
            d_name,
            self.d_m2_s,
            d_scale,
            self.d_m2_s > 0.0,
            "finite and > 0",
        )?;
        check(
            "k_per_s",
            self.exchange_per_s,
            1.0,
            self.exchange_per_s >= 0.0,
            "finite and >= 0",
        )?;
        check("beta", self.bias, 1.0, self.bias > 0.0, "finite and > 0")?;
        check(
            "phi",
            self.core_fraction,
            1.0,
            self.core_fraction > 0.0 && self.core_fraction < 1.0,
            "0 < phi < 1",
        )?;
        check(
            "interface",
            self.interface_m,
            l_scale,
            self.interface_m.abs() <= 0.5 * self.length_m,
            "-L/2 <= z0 <= L/2",
        )
    }

    /// `R(a, b)` and its derivatives by a and b.
    #[inline(always)]
    fn exchange(&self, a: f64, b: f64) -> (f64, f64, f64) {
        let (k, beta) = (self.exchange_per_s, self.bias);
        (
            k * (beta * a * (1.0 - b) - (1.0 - a) * b),
            k * (beta * (1.0 - b) + b),
            -k * (beta * a + (1.0 - a)),
        )
    }
}

/// `gamma = 2 - sqrt(2)` of TR-BDF2.
const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;

/// The integrator of Eq. (two_compartment) on one grid, its workspace
/// allocated once. The state is `[a_0 .. a_{N-1}, b_0 .. b_{N-1}]`.
#[derive(Debug)]
pub struct CoreSolver {
    model: CoreModel,
    grid: Grid,
    opts: SolverOptions,
    u: Vec<f64>,
    u1: Vec<f64>,
    ug: Vec<f64>,
    f0: Vec<f64>,
    f1: Vec<f64>,
    fg: Vec<f64>,
    rhs: Vec<f64>,
    res: Vec<f64>,
    jl: Vec<f64>,
    jd: Vec<f64>,
    ju: Vec<f64>,
    /// `s R_a` and `1 - s R_b` per cell, from the Jacobian pass of Newton.
    core_sra: Vec<f64>,
    core_den: Vec<f64>,
    tri: Tridiagonal,
    out: Vec<f64>,
    stats: Stats,
}

impl CoreSolver {
    /// A solver for `model` on `cells` cells. It runs TR-BDF2 with
    /// adaptive steps (`opts.scheme` must be TR-BDF2 and `opts.dt_fixed_s`
    /// absent), to `opts.rtol` and `opts.atol`.
    pub fn new(model: CoreModel, cells: usize, opts: SolverOptions) -> Result<Self> {
        model.validate(Units::Si)?;
        opts.validate()?;
        if opts.scheme != Scheme::TrBdf2 {
            return Err(PdeError::invalid(
                "scheme",
                opts.scheme.name(),
                "tr-bdf2 (the two-compartment model's one scheme)",
            ));
        }
        if let Some(dt) = opts.dt_fixed_s {
            return Err(PdeError::invalid(
                "dt_s",
                dt,
                "absent for the two-compartment model (adaptive steps only)",
            ));
        }
        let grid = Grid::new(model.length_m, cells)?;
        let n = cells;
        let v = |m: usize| vec![0.0; m];
        Ok(CoreSolver {
            model,
            grid,
            opts,
            u: v(2 * n),
            u1: v(2 * n),
            ug: v(2 * n),
            f0: v(2 * n),
            f1: v(2 * n),
            fg: v(2 * n),
            rhs: v(2 * n),
            res: v(2 * n),
            jl: v(n),
            jd: v(n),
            ju: v(n),
            core_sra: v(n),
            core_den: v(n),
            tri: Tridiagonal::new(n),
            out: v(n),
            stats: Stats::default(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> Grid {
        self.grid
    }

    /// Counters of the last run.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// `f(x)` into `out`.
    fn eval(&self, x: &[f64], out: &mut [f64]) {
        let n = self.grid.cells;
        let k = self.model.d_m2_s / (self.grid.h() * self.grid.h());
        let rho = self.model.core_fraction / (1.0 - self.model.core_fraction);
        let (a, b) = x.split_at(n);
        for i in 0..n {
            let left = if i > 0 { a[i - 1] - a[i] } else { 0.0 };
            let right = if i + 1 < n { a[i + 1] - a[i] } else { 0.0 };
            let (r, _, _) = self.model.exchange(a[i], b[i]);
            out[i] = k * (left + right) - rho * r;
            out[n + i] = r;
        }
    }

    /// Solves the stage `x - s f(x) = rhs` by Newton, `x` holding the guess.
    fn stage(&mut self, s: f64, into_u1: bool) -> bool {
        let n = self.grid.cells;
        let kd = self.model.d_m2_s / (self.grid.h() * self.grid.h());
        let rho = self.model.core_fraction / (1.0 - self.model.core_fraction);
        for _ in 0..self.opts.max_newton {
            let x = if into_u1 { &self.u1 } else { &self.ug };
            let mut f = std::mem::take(&mut self.res);
            // one pass: the residual, the Jacobian and the core elimination,
            // R and its derivatives evaluated once per cell
            for i in 0..n {
                let (a, b) = (x[i], x[n + i]);
                let left = if i > 0 { x[i - 1] - a } else { 0.0 };
                let right = if i + 1 < n { x[i + 1] - a } else { 0.0 };
                let (r, ra, rb) = self.model.exchange(a, b);
                f[i] = self.rhs[i] + s * (kd * (left + right) - rho * r) - a;
                f[n + i] = self.rhs[n + i] + s * r - b;
                // the core row: (1 - s R_b) db - s R_a da = r_b, so db = (r_b + s R_a da) / (1 - s R_b)
                let den = 1.0 - s * rb;
                let q = 1.0 / den;
                self.core_sra[i] = s * ra;
                self.core_den[i] = den;
                self.jl[i] = if i > 0 { kd } else { 0.0 };
                self.ju[i] = if i + 1 < n { kd } else { 0.0 };
                let ends = (i > 0) as u8 as f64 + (i + 1 < n) as u8 as f64;
                self.jd[i] = -ends * kd - rho * ra * q;
                // the layer's right-hand side with the core row substituted
                f[i] -= s * rho * rb * q * f[n + i];
            }
            if !self.tri.factor_shifted(s, &self.jl, &self.jd, &self.ju) {
                self.res = f;
                return false;
            }
            self.tri.solve_in_place(&mut f[..n]);
            self.stats.newton_iterations += 1;
            self.stats.factorizations += 1;
            let x = if into_u1 { &mut self.u1 } else { &mut self.ug };
            let mut big: f64 = 0.0;
            for i in 0..n {
                let db = (f[n + i] + self.core_sra[i] * f[i]) / self.core_den[i];
                x[i] += f[i];
                x[n + i] += db;
                big = big.max(f[i].abs()).max(db.abs());
            }
            self.res = f;
            if !big.is_finite() {
                return false;
            }
            if big <= 1e-11 {
                return true;
            }
        }
        false
    }

    /// One step of size h from `u` into `u1`, with the weighted error (0
    /// for a backward-Euler step of the damped start, whose estimate is
    /// `h/2 (f1 - f0)`); None when Newton fails.
    fn step(&mut self, h: f64, damped: bool) -> Option<f64> {
        let m = self.u.len();
        if damped {
            // two backward-Euler half steps
            let hh = 0.5 * h;
            self.rhs.copy_from_slice(&self.u);
            self.u1.copy_from_slice(&self.u);
            if !self.stage(hh, true) {
                return None;
            }
            self.rhs.copy_from_slice(&self.u1);
            if !self.stage(hh, true) {
                return None;
            }
            let mut f1 = std::mem::take(&mut self.f1);
            self.eval(&self.u1, &mut f1);
            self.f1 = f1;
            let mut e = 0.0;
            for i in 0..m {
                let d = 0.5 * h * (self.f1[i] - self.f0[i]);
                e += self.weighted(d, i);
            }
            return Some((e / m as f64).sqrt());
        }
        let s = 0.5 * GAMMA * h;
        for i in 0..m {
            self.rhs[i] = self.u[i] + s * self.f0[i];
        }
        self.ug.copy_from_slice(&self.u);
        if !self.stage(s, false) {
            return None;
        }
        let w1 = 1.0 / (GAMMA * (2.0 - GAMMA));
        let w0 = (1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA));
        for i in 0..m {
            self.rhs[i] = w1 * self.ug[i] - w0 * self.u[i];
            self.u1[i] = self.ug[i] + (self.ug[i] - self.u[i]) * ((1.0 - GAMMA) / GAMMA);
        }
        if !self.stage(s, true) {
            return None;
        }
        let (mut f1, mut fg) = (std::mem::take(&mut self.f1), std::mem::take(&mut self.fg));
        self.eval(&self.u1, &mut f1);
        self.eval(&self.ug, &mut fg);
        self.f1 = f1;
        self.fg = fg;
        // the embedded estimate of dirk::tr_bdf2: C h^3 u''' from the stage slopes
        let c3 = (-3.0 * GAMMA * GAMMA + 4.0 * GAMMA - 2.0) / (12.0 * (2.0 - GAMMA));
        let (a0, ag, a1) = (
            1.0 / GAMMA,
            -1.0 / (GAMMA * (1.0 - GAMMA)),
            1.0 / (1.0 - GAMMA),
        );
        let mut e = 0.0;
        for i in 0..m {
            let d = 2.0 * c3 * h * (a0 * self.f0[i] + ag * self.fg[i] + a1 * self.f1[i]);
            e += self.weighted(d, i);
        }
        Some((e / m as f64).sqrt())
    }

    /// `(d / (atol + rtol max(|u_i|, |u1_i|)))^2`.
    fn weighted(&self, d: f64, i: usize) -> f64 {
        let w = self.opts.atol + self.opts.rtol * self.u[i].abs().max(self.u1[i].abs());
        (d / w) * (d / w)
    }

    /// The measured C of state `x` into `self.out`.
    fn measured(&mut self, x_is_u: bool) {
        let n = self.grid.cells;
        let phi = self.model.core_fraction;
        let x = if x_is_u { &self.u } else { &self.u1 };
        for i in 0..n {
            self.out[i] = (1.0 - phi) * x[i] + phi * x[n + i];
        }
    }

    /// Integrates from the step and hands `C = (1 - phi) a + phi b` at each
    /// of `times_s` (non-decreasing, >= 0) to `sink`.
    pub fn run(&mut self, times_s: &[f64], sink: &mut dyn FnMut(f64, &[f64])) -> Result<()> {
        crate::step::check_times(times_s)?;
        let n = self.grid.cells;
        let h_cell = self.grid.h();
        for i in 0..n {
            let c = ((self.model.interface_m - self.grid.face(i)) / h_cell).clamp(0.0, 1.0);
            self.u[i] = c;
            self.u[n + i] = c;
        }
        self.stats = Stats {
            c_min: f64::INFINITY,
            c_max: f64::NEG_INFINITY,
            ..Stats::default()
        };
        let mut f0 = std::mem::take(&mut self.f0);
        self.eval(&self.u, &mut f0);
        self.f0 = f0;
        let t_end = *times_s.last().unwrap_or(&0.0);
        let mut t = 0.0f64;
        let mut dt = self
            .opts
            .dt_initial_s
            .unwrap_or(1e-3 * h_cell * h_cell / self.model.d_m2_s)
            .min(t_end.max(f64::MIN_POSITIVE));
        if let Some(m) = self.opts.dt_max_s {
            dt = dt.min(m);
        }
        let mut out = 0usize;
        let mut attempts = 0usize;
        let (lo, hi) = (-1e-12, 1.0 + 1e-12);
        while out < times_s.len() {
            let target = times_s[out];
            if t >= target {
                self.measured(true);
                sink(target, &self.out);
                out += 1;
                continue;
            }
            attempts += 1;
            if attempts > self.opts.max_steps {
                return Err(PdeError::IntegrationFailed {
                    t_s: t,
                    reason: format!("more than {} steps", self.opts.max_steps),
                });
            }
            let remaining = target - t;
            let (h, lands) = if dt >= remaining * (1.0 - 1e-12) {
                (remaining, true)
            } else {
                (dt, false)
            };
            if h <= 1e-14 * t.max(1e-300) && !lands {
                return Err(PdeError::IntegrationFailed {
                    t_s: t,
                    reason: format!("step size {h:e} s underflows"),
                });
            }
            let damped = self.stats.steps < self.opts.rannacher_steps;
            let Some(err) = self.step(h, damped) else {
                self.stats.rejected += 1;
                dt = 0.25 * h;
                continue;
            };
            let in_bounds = self.u1.iter().all(|&v| (lo..=hi).contains(&v));
            if err > 1.0 || !in_bounds {
                self.stats.rejected += 1;
                dt = if in_bounds {
                    h * (0.9 * err.powf(-1.0 / 3.0)).clamp(0.1, 0.9)
                } else {
                    0.5 * h
                };
                continue;
            }
            // accepted
            t = if lands { target } else { t + h };
            std::mem::swap(&mut self.u, &mut self.u1);
            std::mem::swap(&mut self.f0, &mut self.f1);
            self.stats.steps += 1;
            for &v in &self.u {
                self.stats.c_min = self.stats.c_min.min(v);
                self.stats.c_max = self.stats.c_max.max(v);
            }
            let grow = if err > 0.0 {
                (0.9 * err.powf(-1.0 / 3.0)).min(5.0)
            } else {
                5.0
            };
            dt = h * grow.max(0.2);
            if let Some(m) = self.opts.dt_max_s {
                dt = dt.min(m);
            }
        }
        Ok(())
    }

    /// The measured C at `times_s`.
    pub fn solve(&mut self, times_s: &[f64]) -> Result<Solution> {
        let mut profiles = Vec::with_capacity(times_s.len());
        self.run(times_s, &mut |_, c| profiles.push(c.to_vec()))?;
        Ok(Solution {
            grid: self.grid,
            times_s: times_s.to_vec(),
            profiles,
            stats: self.stats,
        })
    }
}
