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

/// The shape every fit of one D shares: D and its standard error in m^2/s
/// (for an FV fit with D(C), D at C = 1/2, [`fv::FvFit::d_half`]), so that
/// a caller can hold any of them.
pub trait ConstantD {
    /// D, m^2/s.
    fn d_m2_s(&self) -> f64;
    /// Its standard error (the Jacobian's), m^2/s.
    fn d_stderr_m2_s(&self) -> f64;
}

impl ConstantD for norm::NormFit {
    fn d_m2_s(&self) -> f64 {
        self.d_m2_s
    }
    fn d_stderr_m2_s(&self) -> f64 {
        self.d_stderr_m2_s
    }
}

impl ConstantD for series::SeriesFit {
    fn d_m2_s(&self) -> f64 {
        self.d_m2_s
    }
    fn d_stderr_m2_s(&self) -> f64 {
        self.d_stderr_m2_s
    }
}

impl ConstantD for erf::ErfFit {
    fn d_m2_s(&self) -> f64 {
        self.d_m2_s
    }
    fn d_stderr_m2_s(&self) -> f64 {
        self.d_stderr_m2_s
    }
}

impl ConstantD for fv::FvFit {
    fn d_m2_s(&self) -> f64 {
        self.d_half().0
    }
    fn d_stderr_m2_s(&self) -> f64 {
        self.d_half().1
    }
}
