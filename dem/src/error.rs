//! The error type of kiln-dem.

/// Everything that can go wrong in kiln-dem. Scene errors name the key (as
/// written in the scene file, with its unit suffix), the value and the
/// allowed range, so that a CLI can print them as they are.
#[derive(Debug, thiserror::Error)]
pub enum DemError {
    /// A scene value is outside its allowed range.
    #[error("scene key `{key}` = {value}: allowed {allowed}")]
    InvalidScene {
        /// The key, e.g. `drum.radius_mm`.
        key: String,
        /// The offending value, printed.
        value: String,
        /// The allowed range, in words.
        allowed: String,
    },
    /// A scene or checkpoint file could not be parsed.
    #[error("{path}: {message}")]
    Parse {
        /// File that failed.
        path: String,
        /// What was wrong with it.
        message: String,
    },
    /// An input file (a scene, a settled bed, a checkpoint) could not be
    /// read: the user's input, exit code 2 in the command line.
    #[error("{path}: {error}")]
    Read {
        /// File that failed.
        path: String,
        /// The underlying error.
        error: std::io::Error,
    },
    /// A file could not be written (or a folder created).
    #[error("{path}: {error}")]
    Io {
        /// File that failed.
        path: String,
        /// The underlying error, in the message (and so not also a
        /// `source()`, which `{:#}` would print a second time).
        error: std::io::Error,
    },
    /// Another process owns the output folder (see [`crate::lock`]).
    #[error("{dir} is being written by another kiln process ({}); wait for it to end, use another --out, or remove {dir}/.kiln.lock if no kiln process writes there", describe_owner(.owner))]
    Locked {
        /// The folder.
        dir: String,
        /// The owner as its lock file names it: `pid start host`.
        owner: String,
    },
    /// The run became unphysical (NaN, a particle outside the drum); the
    /// last good checkpoint, if any, is kept.
    #[error("run stopped at t = {t_s} s (step {step}): {reason}{}", checkpoint_note(.checkpoint))]
    Unstable {
        /// Simulated time of the failure, in seconds (negative while settling).
        t_s: f64,
        /// Step number.
        step: u64,
        /// What happened.
        reason: String,
        /// The last good checkpoint.
        checkpoint: Option<String>,
    },
}

fn describe_owner(owner: &str) -> String {
    let f: Vec<&str> = owner.split_whitespace().collect();
    match (f.first(), f.get(2)) {
        (Some(pid), Some(host)) => format!("PID {pid} on {host}"),
        _ => format!("lock `{owner}`"),
    }
}

fn checkpoint_note(c: &Option<String>) -> String {
    match c {
        Some(p) => format!("; the last good checkpoint is {p} (resume with --resume)"),
        None => "; no checkpoint was written before it".into(),
    }
}

/// Result alias.
pub type Result<T> = std::result::Result<T, DemError>;

/// Shorthand for an [`DemError::InvalidScene`].
pub(crate) fn invalid(key: &str, value: impl std::fmt::Display, allowed: &str) -> DemError {
    DemError::InvalidScene {
        key: key.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

/// Shorthand for a [`DemError::Read`].
pub(crate) fn read_err(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> DemError + '_ {
    move |error| DemError::Read {
        path: path.display().to_string(),
        error,
    }
}

/// Shorthand for an [`DemError::Io`].
pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> DemError + '_ {
    move |error| DemError::Io {
        path: path.display().to_string(),
        error,
    }
}
