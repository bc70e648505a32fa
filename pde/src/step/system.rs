//! The semi-discrete system `dC/dt = f(C)` every scheme steps: the
//! operator `f`, the stage solver (Newton), the state vectors a step reads
//! and writes, the bounds, the amount and the counters. Allocated once per
//! solver; a time loop allocates nothing.

use super::kernels::{min_max, sum8, wrms};
use super::limits::check_stiffness;
use super::newton::Newton;
use super::options::SolverOptions;
use super::stats::Stats;
use crate::error::{PdeError, Result};
use crate::flux::Operator;
use crate::grid::Grid;
use crate::model::Model;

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

/// The system and the state shared by every scheme. A step reads `u` (the
/// state at `t`) and `f0 = f(u)`, and writes `u1` (the state at `t + h`),
/// `f1 = f(u1)` and the error estimate `err`; `ug`, `fg` and `rhs` are
/// stage scratch, `fprev` the slope one step back.
#[derive(Debug)]
pub(crate) struct System {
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
    pub(crate) lo_bound: f64,
    pub(crate) hi_bound: f64,
    /// `sum_i C_i` of the initial state.
    pub(crate) total: f64,
    pub(crate) stats: Stats,
}

impl System {
    /// The system of `model` on `cells` cells, after checking the model,
    /// the settings, the stiffness and the initial state.
    pub(crate) fn new(model: &Model, cells: usize, opts: SolverOptions) -> Result<Self> {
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
        Ok(System {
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

    /// Starts an integration: the counters cleared, `u` the initial state.
    pub(crate) fn start(&mut self) {
        self.stats = Stats {
            c_min: f64::INFINITY,
            c_max: f64::NEG_INFINITY,
            ..Stats::default()
        };
        self.u.copy_from_slice(&self.initial);
        self.track_bounds();
    }

    /// Forgets the Newton Jacobian (after repeated failures).
    pub(crate) fn newton_reset(&mut self) {
        self.newton.jac_ready = false;
        self.newton.shift = f64::NAN;
    }

    /// Widens the counters' range of C by that of `u`.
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

    /// A backward-Euler stage `u1 - h f(u1) = rhs` from the current state:
    /// `u` when `from_u`, else `u1` (after a first half step).
    pub(crate) fn be(&mut self, h: f64, from_u: bool) -> bool {
        if from_u {
            self.rhs.copy_from_slice(&self.u);
            self.u1.copy_from_slice(&self.u);
        } else {
            self.rhs.copy_from_slice(&self.u1);
        }
        self.stage(h, Stage::U1)
    }
}
