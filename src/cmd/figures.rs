//! `kiln figures DIR`: redraws every figure (and index.html) of a run
//! folder from its files.

use std::path::Path;

use kiln_pipeline::process::{process, ProcessOptions};
use kiln_pipeline::run_dir::RunDir;

use crate::error::{failed, input, CmdResult};

/// `kiln figures DIR`.
pub fn figures(dir: &Path, until: f64) -> CmdResult {
    kiln_pipeline::check_until("--until", until).map_err(input)?;
    let rd = RunDir::new(dir);
    if !rd.run_json().exists() {
        return Err(input(format!(
            "{}: not a kiln run folder (no run.json)",
            dir.display()
        )));
    }
    let figs = process(
        &rd,
        &ProcessOptions {
            until_s: until,
            refit: false,
            savings: true,
        },
    )
    .map_err(failed)?
    .figures;
    println!(
        "kiln figures: {} figures and index.html in {}",
        figs.len(),
        dir.display()
    );
    Ok(())
}
