//! The command line's error: what went wrong and the exit code it maps to,
//! decided here once for every crate's error. The rule: 2 when something
//! the user gave cannot be used (a flag; a scene, model, data or settled
//! file that is missing, unreadable or wrong; an output folder another kiln
//! process owns); 1 when kiln could not finish with input it accepted (a
//! solve or a run failed, an output could not be written).

use kiln_dem::DemError;
use kiln_fits::FitError;
use kiln_pde::PdeError;
use kiln_pipeline::PipelineError;

/// Exit code for bad input (a flag, a model or data file).
pub const EXIT_INPUT: i32 = 2;
/// Exit code for a run that failed after its input was accepted.
pub const EXIT_FAILED: i32 = 1;

/// An error of a command, with the exit code it maps to.
#[derive(Debug)]
pub struct CmdError {
    /// The exit code.
    pub code: i32,
    /// The error.
    pub error: anyhow::Error,
}

/// Result of a command.
pub type CmdResult<T = ()> = Result<T, CmdError>;

/// An input error with a message.
pub fn input(msg: String) -> CmdError {
    CmdError {
        code: EXIT_INPUT,
        error: anyhow::anyhow!(msg),
    }
}

/// Any error as a failed run (exit 1), whatever its kind: for stages that
/// run after the input was accepted.
pub fn failed(e: impl Into<anyhow::Error>) -> CmdError {
    CmdError {
        code: EXIT_FAILED,
        error: e.into(),
    }
}

fn pde_code(e: &PdeError) -> i32 {
    match e {
        PdeError::IntegrationFailed { .. } | PdeError::Write { .. } => EXIT_FAILED,
        _ => EXIT_INPUT,
    }
}

fn dem_code(e: &DemError) -> i32 {
    match e {
        DemError::Unstable { .. } | DemError::Io { .. } => EXIT_FAILED,
        _ => EXIT_INPUT,
    }
}

fn fit_code(e: &FitError) -> i32 {
    match e {
        FitError::Pde(p) => pde_code(p),
        FitError::Data(_) => EXIT_INPUT,
        FitError::NotIdentifiable { .. } => EXIT_FAILED,
    }
}

impl From<PdeError> for CmdError {
    fn from(e: PdeError) -> CmdError {
        CmdError {
            code: pde_code(&e),
            error: e.into(),
        }
    }
}

impl From<DemError> for CmdError {
    fn from(e: DemError) -> CmdError {
        CmdError {
            code: dem_code(&e),
            error: e.into(),
        }
    }
}

impl From<FitError> for CmdError {
    fn from(e: FitError) -> CmdError {
        CmdError {
            code: fit_code(&e),
            error: e.into(),
        }
    }
}

impl From<PipelineError> for CmdError {
    fn from(e: PipelineError) -> CmdError {
        let code = match &e {
            PipelineError::Input(_) => EXIT_INPUT,
            PipelineError::Failed(_) => EXIT_FAILED,
            PipelineError::Pde(p) => pde_code(p),
            PipelineError::Fit(f) => fit_code(f),
            PipelineError::Dem(d) => dem_code(d),
        };
        CmdError {
            code,
            error: e.into(),
        }
    }
}

impl From<std::io::Error> for CmdError {
    fn from(e: std::io::Error) -> CmdError {
        failed(e)
    }
}
