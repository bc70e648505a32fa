//! The error type of kiln-pde.

/// Everything that can go wrong in kiln-pde. Input errors name the field, the
/// value and the allowed range, so that a CLI can print them as they are.
#[derive(Debug, thiserror::Error)]
pub enum PdeError {
    /// A parameter is outside its allowed range.
    #[error("invalid `{field}` = {value}: allowed {allowed}")]
    InvalidParameter {
        /// The name of the field, as the user wrote it (with its unit suffix).
        field: String,
        /// The offending value, printed.
        value: String,
        /// The allowed range, in words.
        allowed: String,
    },
    /// A model or profile file could not be parsed.
    #[error("{path}: {message}")]
    Parse {
        /// File that failed.
        path: String,
        /// What was wrong with it.
        message: String,
    },
    /// A file could not be written: the input was fine, the output place
    /// was not (exit code 1 in the command line).
    #[error("writing {path}: {error}")]
    Write {
        /// File that failed.
        path: String,
        /// The underlying error.
        error: std::io::Error,
    },
    /// An input file could not be read.
    #[error("{path}: {error}")]
    Io {
        /// File that failed.
        path: String,
        /// The underlying error, in the message (and so not also a
        /// `source()`, which `{:#}` would print a second time).
        error: std::io::Error,
    },
    /// The time integrator could not make progress.
    #[error("time integration failed at t = {t_s} s: {reason}")]
    IntegrationFailed {
        /// Time reached, in seconds.
        t_s: f64,
        /// Why it stopped.
        reason: String,
    },
}

impl PdeError {
    /// Shorthand for [`PdeError::InvalidParameter`].
    pub fn invalid(field: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        PdeError::InvalidParameter {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
}

/// Result alias of kiln-pde.
pub type Result<T> = std::result::Result<T, PdeError>;

/// Checks that `x` is finite and lies in `[lo, hi]` (use infinities for open ends).
pub(crate) fn check_range(field: &str, x: f64, lo: f64, hi: f64, allowed: &str) -> Result<()> {
    if !x.is_finite() || x < lo || x > hi {
        return Err(PdeError::invalid(field, x, allowed));
    }
    Ok(())
}
