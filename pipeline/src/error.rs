//! The pipeline's error: bad input, a failure after the input was accepted,
//! or an error of a member crate, kept whole so that the caller can tell
//! them apart (the command line maps them to exit codes in one place).

use std::fmt::Display;

/// An error of kiln-pipeline.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// Bad input: a file, a value or a request that cannot be taken; the
    /// message names the field, the value and the allowed range.
    #[error("{0}")]
    Input(String),
    /// A failure after the input was accepted (a write, a fit that found no
    /// answer), with what was being done.
    #[error("{0}")]
    Failed(String),
    /// An error of kiln-pde.
    #[error(transparent)]
    Pde(#[from] kiln_pde::PdeError),
    /// An error of kiln-fits.
    #[error(transparent)]
    Fit(#[from] kiln_fits::FitError),
    /// An error of kiln-dem.
    #[error(transparent)]
    Dem(#[from] kiln_dem::DemError),
}

impl PipelineError {
    /// A bad-input error with its message.
    pub fn input(msg: impl Into<String>) -> PipelineError {
        PipelineError::Input(msg.into())
    }

    /// A failure with its message.
    pub fn failed(msg: impl Into<String>) -> PipelineError {
        PipelineError::Failed(msg.into())
    }
}

/// Result alias of kiln-pipeline.
pub type Result<T, E = PipelineError> = std::result::Result<T, E>;

/// Adds what was being done to an error, as `what: error`; the result is a
/// [`PipelineError::Failed`] (an input error keeps its kind).
pub trait Context<T> {
    /// With a fixed description.
    fn context<C: Display>(self, what: C) -> Result<T>;
    /// With a description computed only on error.
    fn with_context<C: Display, F: FnOnce() -> C>(self, what: F) -> Result<T>;
}

impl<T, E: Into<Wrapped>> Context<T> for std::result::Result<T, E> {
    fn context<C: Display>(self, what: C) -> Result<T> {
        self.map_err(|e| e.into().prefix(what))
    }
    fn with_context<C: Display, F: FnOnce() -> C>(self, what: F) -> Result<T> {
        self.map_err(|e| e.into().prefix(what()))
    }
}

/// An error on its way into a [`PipelineError`] with a prefix.
#[doc(hidden)]
pub struct Wrapped {
    input: bool,
    message: String,
}

impl Wrapped {
    fn prefix(self, what: impl Display) -> PipelineError {
        let m = format!("{what}: {}", self.message);
        if self.input {
            PipelineError::Input(m)
        } else {
            PipelineError::Failed(m)
        }
    }
}

impl From<PipelineError> for Wrapped {
    fn from(e: PipelineError) -> Wrapped {
        Wrapped {
            input: matches!(e, PipelineError::Input(_)),
            message: e.to_string(),
        }
    }
}

macro_rules! wrapped_from {
    ($($t:ty),*) => {$(
        impl From<$t> for Wrapped {
            fn from(e: $t) -> Wrapped {
                Wrapped { input: false, message: e.to_string() }
            }
        }
    )*};
}
wrapped_from!(
    std::io::Error,
    serde_json::Error,
    toml::de::Error,
    kiln_pde::PdeError,
    kiln_fits::FitError,
    kiln_dem::DemError
);

impl From<std::io::Error> for PipelineError {
    fn from(e: std::io::Error) -> PipelineError {
        PipelineError::Failed(e.to_string())
    }
}

impl From<serde_json::Error> for PipelineError {
    fn from(e: serde_json::Error) -> PipelineError {
        PipelineError::Failed(e.to_string())
    }
}
