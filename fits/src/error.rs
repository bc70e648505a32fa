//! The error type of kiln-fits.

/// Everything that can go wrong in a fit. Data errors name what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// The data cannot be fitted as given.
    #[error("data: {0}")]
    Data(String),
    /// A parameter is not determined by the data.
    #[error("`{parameter}` is not identifiable from these data: {why}")]
    NotIdentifiable {
        /// The parameter.
        parameter: String,
        /// Why.
        why: String,
    },
    /// An error of kiln-pde (reading files, invalid values).
    #[error(transparent)]
    Pde(#[from] kiln_pde::PdeError),
}

/// Result alias of kiln-fits.
pub type Result<T> = std::result::Result<T, FitError>;
