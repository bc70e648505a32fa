//! kiln: axial mixing in rotating cylinders. The root package holds the CLI,
//! the pipeline and the figures; the physics lives in the member crates
//! `kiln-pde` (1-D model and exact solutions), `kiln-dem` (granular dynamics,
//! issue 3) and `kiln-fits` (fits, issue 5).
#![warn(missing_docs)]

pub mod analytic;
pub mod bench;
pub mod cli;
pub mod dem_cmd;
pub mod demo;
pub mod dump_cmd;
pub mod figures;
pub mod fit_cmd;
pub mod paper;
pub mod pde_cmd;
pub mod pipeline;
pub mod report;
pub mod run_cmd;
pub mod sweep_cmd;

pub use kiln_pde as pde;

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

/// Wraps a kiln-pde error: input errors exit with [`EXIT_INPUT`], failed runs with [`EXIT_FAILED`].
pub fn pde_err(e: kiln_pde::PdeError) -> CmdError {
    let code = match e {
        kiln_pde::PdeError::IntegrationFailed { .. } => EXIT_FAILED,
        _ => EXIT_INPUT,
    };
    CmdError {
        code,
        error: e.into(),
    }
}

/// Wraps any other error as a failed run.
pub fn failed(e: anyhow::Error) -> CmdError {
    CmdError {
        code: EXIT_FAILED,
        error: e,
    }
}

/// An input error with a message.
pub fn input(msg: String) -> CmdError {
    CmdError {
        code: EXIT_INPUT,
        error: anyhow::anyhow!(msg),
    }
}

/// Result of a command.
pub type CmdResult = Result<(), CmdError>;
