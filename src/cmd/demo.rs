//! `kiln demo`: the main job on the embedded defaults (kiln-pipeline's
//! `demo`), its report on stdout and its progress on stderr.

use std::path::Path;

use crate::error::CmdResult;
use crate::progress::progress_bar;

/// Prints what the demo reports.
struct Printer {
    bar: Box<dyn FnMut(&kiln_dem::Progress)>,
}

impl kiln_pipeline::demo::Observer for Printer {
    fn report(&mut self, markdown: &str) {
        print!("{markdown}");
    }
    fn note(&mut self, line: &str) {
        eprintln!("{line}");
    }
    fn dem_progress(&mut self, p: &kiln_dem::Progress) {
        (self.bar)(p)
    }
}

/// `kiln demo`.
pub fn run(out: &Path, quick: bool, dem: bool) -> CmdResult {
    let mut p = Printer {
        bar: progress_bar(false),
    };
    kiln_pipeline::demo::run(out, quick, dem, &mut p)?;
    Ok(())
}
