//! Implicit time stepping of the semi-discrete system `dC/dt = f(C)` (the
//! finite-volume fluxes of [`crate::flux`]): every implicit stage is
//!
//! ```text
//! x - s f(x) = rhs,   s = h a_ii,
//! ```
//!
//! solved by Newton with an O(N) Thomas solve of `(I - s J) delta = rhs + s f(x) - x`
//! (one solve for a linear `f`), and pulled back to the initial amount
//! `sum C`. The local error is measured in the weighted RMS norm with the
//! weights `atol + rtol max(|u_n|, |u_{n+1}|)`; steps are adaptive, fixed
//! or geometrically graded, and land on the requested output times.
//!
//! - [`dirk`]: the diagonally implicit Runge-Kutta family (backward Euler,
//!   Crank-Nicolson with a Rannacher start, TR-BDF2, SDIRK4, ESDIRK4);
//! - [`rosenbrock`]: RODASP, linearly implicit, no Newton iteration;
//! - [`bdf`]: the variable-order BDF and NDF of ode15s, with its own loop;
//! - the one-step loop, Newton, the shared system and its vector kernels,
//!   and the limits a solve checks before it starts, one file each;
//! - [`growth`](growth.rs): the loop of a drift whose amplitude grows in time
//!   (Eq. building_exchange), frozen at its mean over short intervals.
//!
//! Each scheme family owns its workspace; the [`Solver`] allocates it once,
//! so a time loop allocates nothing.

pub mod bdf;
pub mod dirk;
mod growth;
mod kernels;
mod limits;
mod newton;
mod onestep;
mod options;
pub mod rosenbrock;
mod stats;
mod system;

pub use limits::{check_times, MAX_STIFFNESS_PER_S, MAX_TIME_S};
pub use options::{Scheme, SolverOptions};
pub use stats::Stats;

use crate::error::Result;
use crate::grid::Grid;
use crate::model::Model;
use system::System;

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

/// The workspace of the chosen scheme's family.
#[derive(Debug)]
enum Workspace {
    OneStep(onestep::Work),
    Multistep(bdf::Work),
}

/// The integrator for one model on one grid, with all workspace allocated
/// once: a time loop allocates nothing.
#[derive(Debug)]
pub struct Solver {
    sys: System,
    work: Workspace,
    grow: growth::Work,
}

impl Solver {
    /// Builds a solver for `model` on `cells` cells.
    pub fn new(model: &Model, cells: usize, opts: SolverOptions) -> Result<Self> {
        let sys = System::new(model, cells, opts)?;
        let work = if opts.scheme.is_multistep() {
            Workspace::Multistep(bdf::Work::new(cells))
        } else {
            Workspace::OneStep(onestep::Work::new(opts.scheme, cells))
        };
        Ok(Solver {
            sys,
            work,
            grow: growth::Work::new(cells),
        })
    }

    /// The grid.
    pub fn grid(&self) -> Grid {
        *self.sys.op.grid()
    }

    /// The cell averages of the initial state.
    pub fn initial(&self) -> &[f64] {
        &self.sys.initial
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
            stats: self.sys.stats,
        })
    }

    /// Counters of the last run.
    pub fn stats(&self) -> Stats {
        self.sys.stats
    }

    /// Like [`Solver::solve`], but hands each profile to `sink(t, c)` instead
    /// of storing it.
    pub fn run(&mut self, times_s: &[f64], sink: &mut dyn FnMut(f64, &[f64])) -> Result<()> {
        check_times(times_s)?;
        let Solver { sys, work, grow } = self;
        let mut scheme = |sys: &mut System, t: &[f64], sink: &mut dyn FnMut(f64, &[f64])| match work
        {
            Workspace::OneStep(w) => onestep::run(sys, w, t, sink),
            Workspace::Multistep(w) => bdf::run(sys, w, t, sink),
        };
        match sys.op.model().drift.relaxation_time_s() {
            Some(tau) => growth::run(sys, grow, tau, times_s, sink, &mut scheme),
            None => scheme(sys, times_s, sink),
        }
    }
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
