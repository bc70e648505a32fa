//! kiln-fits: macroscopic and microscopic diffusion coefficients, drift and
//! parameter trends, with uncertainties (issue 5).
//!
//! **State**: the norm method of the paper ([`norm`]), the least-squares
//! fit of the exact series ([`series`]) and of the erf solution ([`erf`]),
//! and the finite-volume model fits through kiln-pde ([`fv`]) are
//! implemented, with a block bootstrap ([`uncertainty`]); the microscopic
//! D_m and the trends are not yet.
#![warn(missing_docs)]

pub mod data;
pub mod dump;
pub mod erf;
pub mod error;
pub mod fv;
pub mod gauss_newton;
pub mod linreg;
pub mod lm;
pub mod micro;
pub mod norm;
pub mod series;
pub mod trends;
pub mod uncertainty;

pub use error::{FitError, Result};
pub use kiln_pde as pde;
