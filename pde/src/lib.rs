//! kiln-pde: the 1-D diffusion-drift model of axial mixing in a rotating
//! cylinder, its finite-volume solver and its exact solutions.
//!
//! The model is the paper's Eq. (Axial:eq_diff), extended by a
//! concentration-dependent D(C) and a drift flux J:
//!
//! ```text
//! dC/dt = d/dz [ D(C) dC/dz - J(z, C) ],   -L/2 <= z <= L/2,
//! ```
//!
//! with zero total flux at both end caps. Everything is SI inside (m, s,
//! m^2/s); the model file and the CLI use cm and say so in every name.
//!
//! - [`model`]: D(C) ([`Diffusion`], or any [`DiffusionModel`]), the drift
//!   ([`Drift`]), the initial state ([`Initial`]).
//! - [`flux`]: conservative, monotone face fluxes.
//! - [`step`]: the time integrators, one file per family: backward Euler,
//!   Crank-Nicolson with a Rannacher start, TR-BDF2, SDIRK4, ESDIRK4
//!   ([`step::dirk`]), RODASP ([`step::rosenbrock`]), the variable-order BDF
//!   and NDF of ode15s ([`step::bdf`]); Newton with an O(N) Thomas solve;
//!   adaptive, fixed or graded steps.
//! - [`thomas`]: the twisted tridiagonal solve.
//! - [`two_compartment`]: a flowing layer that mixes axially beside a core
//!   that traps small particles, Eq. (two_compartment), and its solver.
//! - [`exact`]: the Fourier series (Eq. Axial:eq_profile), the method of
//!   images, the erf solution, slice averages, and the norm of Eq. (sigma)
//!   and Eq. (short_t).
//! - [`file`](mod@file): the TOML model file and tidy profile CSV.
//! - [`convergence`]: error-against-run-time ladders.
//! - [`bench`](mod@bench): what `kiln bench pde` measures, and its probe.
#![warn(missing_docs)]

pub mod bench;
pub mod convergence;
pub mod error;
pub mod exact;
pub mod file;
pub mod flux;
pub mod grid;
pub mod model;
pub mod step;
pub mod thomas;
pub mod two_compartment;

pub use error::{PdeError, Result};
pub use grid::Grid;
pub use model::{
    Diffusion, DiffusionModel, Drift, DriftProfile, DriftScheme, FaceAverage, Initial, Model, Units,
};
pub use step::{solve, Scheme, Solution, Solver, SolverOptions, Stats};
