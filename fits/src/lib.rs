//! kiln-fits: macroscopic and microscopic diffusion coefficients, drift and
//! parameter trends, with uncertainties.
//!
//! **Not implemented yet** (tracked in issue 5). This crate only reserves its
//! place in the workspace; it depends on kiln-pde for the models it will fit.
#![warn(missing_docs)]

pub use kiln_pde as pde;

/// Errors of kiln-fits.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// The fits are not implemented yet (issue 5).
    #[error("kiln-fits is not implemented yet (issue 5)")]
    NotImplemented,
}
