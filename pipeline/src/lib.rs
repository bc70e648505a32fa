//! kiln-pipeline: everything after the DEM. A run folder's profiles are
//! fitted by a reduced model (constant D of Eq. (Axial:eq_diff) with the flow
//! starting at t0, and candidates with a D(C) or a drift, compared by AIC),
//! the model predicts long-time mixing (kiln-pde), its error is measured
//! against continued DEM, and every result is drawn as an SVG figure beside
//! the paper's digitized data.
//!
//! The stages of a run's post-processing are named and timed in
//! [`process::process`]; sweeps of runs over a parameter live in [`sweep`].
//! Nothing here parses a command line or prints: progress reaches the
//! caller through callbacks, errors as [`PipelineError`].
#![warn(missing_docs)]

/// A [`PipelineError::Failed`] with a formatted message.
macro_rules! fail {
    ($($t:tt)*) => { $crate::PipelineError::Failed(format!($($t)*)) };
}

pub mod against;
pub mod campaign;
pub mod convergence;
pub mod csv;
pub mod demo;
pub mod error;
pub mod figures;
pub mod fit;
pub mod hold;
pub mod micro;
pub mod model;
pub mod new_run;
pub mod paper;
pub mod predict;
pub mod process;
pub mod report;
pub mod rivals;
pub mod run_dir;
pub mod savings;
pub mod sweep;

pub use error::{Context, PipelineError, Result};
pub use model::{Candidate, Estimate, FitOptions, Parameter, ReducedModel};
pub use predict::{check_until, interface, mixing_index, predict, Prediction, MAX_UNTIL_S};
pub use run_dir::RunDir;
pub use savings::{savings, SavingRow};

/// A bad-input error with its message.
pub(crate) fn input(msg: String) -> PipelineError {
    PipelineError::Input(msg)
}
