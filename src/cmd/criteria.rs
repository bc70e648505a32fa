//! `kiln criteria`: the paper-trend campaign judged against the paper, a
//! verdict per criterion from the collected trend folders.

use std::path::PathBuf;

use kiln_pipeline::campaign;

use crate::error::CmdResult;

/// Flags of `kiln criteria`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The campaign's folder: seeds/, mu/, omega/, rho/, each collected by
    /// `kiln sweep --collect` (a folder not there yet leaves its criteria pending).
    pub dir: PathBuf,
    /// The page to write (Markdown; PAGE.json and the figures' folder PAGE/
    /// are written beside it). Default: DIR/criteria.md.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `kiln criteria`.
pub fn run(a: &Args) -> CmdResult {
    let mut report = campaign::evaluate(&a.dir)?;
    let page = a.out.clone().unwrap_or_else(|| a.dir.join("criteria.md"));
    campaign::write(&mut report, &page)?;
    let (met, failed, pending) = report.counts();
    println!(
        "kiln criteria: {met} met, {failed} failed, {pending} pending; wrote {} and {}",
        page.display(),
        page.with_extension("json").display()
    );
    for j in &report.judgements {
        println!(
            "  {:<8} {:<6} {}: {}",
            j.verdict.word(),
            j.trend,
            j.statement,
            j.kiln
        );
    }
    Ok(())
}
