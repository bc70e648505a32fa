//! kiln-fits: macroscopic and microscopic diffusion coefficients, drift and
//! parameter trends, with uncertainties.
//!
//! The paper's norm method ([`norm`]), least squares of the exact series
//! ([`series`]) and of the erf solution ([`erf`]), finite-volume model fits
//! through kiln-pde ([`fv`]: D(C), drift, t0), a moving-block bootstrap over
//! time ([`uncertainty`]), the interface's growth exponent, local D and the
//! window dependence of a constant D ([`growth`]), LAMMPS/LIGGGHTS dumps
//! ([`dump`]), the microscopic D_m and drift per slice ([`micro`]) and trend
//! fits across runs ([`trends`]).
#![warn(missing_docs)]

pub mod data;
pub mod dump;
pub mod erf;
pub mod error;
pub mod fv;
pub mod gauss_newton;
pub mod growth;
pub mod linreg;
pub mod lm;
pub mod micro;
pub mod norm;
pub mod series;
pub mod trends;
pub mod uncertainty;

pub use error::{FitError, Result};
pub use kiln_pde as pde;
