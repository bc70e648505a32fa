//! `kiln sweep`: runs a sweep file's points (`--shard i/n` of them on this
//! machine), or with `--collect` gathers them and fits the trends.

use std::path::PathBuf;

use kiln_pipeline::sweep::{self, PointDone, Shard};

use crate::error::CmdResult;
use crate::progress::points_bar;

/// Flags of `kiln sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The sweep file (TOML).
    #[arg(required_unless_present = "collect")]
    pub sweep: Option<PathBuf>,
    /// Output folder (one `point_NNN` folder per value).
    #[arg(long, required_unless_present = "collect")]
    pub out: Option<PathBuf>,
    /// Run only the points k with k % n == i (e.g. 0/4 .. 3/4 on four machines).
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Points run at the same time (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Gather the points of a sweep folder and fit the trend.
    #[arg(long, conflicts_with_all = ["sweep", "shard"])]
    pub collect: Option<PathBuf>,
    /// Only prepare OUT (the sweep's files and the points' shared settled
    /// bed) and run no point: once, before the shards of a job array.
    #[arg(long, conflicts_with_all = ["collect", "shard"])]
    pub prepare: bool,
    /// No per-point messages.
    #[arg(long)]
    pub quiet: bool,
}

fn parse_shard(s: &str) -> Result<Shard, String> {
    s.parse()
}

/// `kiln sweep`.
pub fn run(a: &Args) -> CmdResult {
    if let Some(dir) = &a.collect {
        let c = sweep::collect(dir)?;
        println!(
            "kiln sweep --collect: {} points; wrote trends.csv, trends.json, {}, index.html in {}",
            c.rows.len(),
            c.trend_figure,
            dir.display()
        );
        for s in &c.summary {
            println!("  {s}");
        }
        return Ok(());
    }
    let (path, out) = (a.sweep.as_ref().unwrap(), a.out.as_ref().unwrap());
    if a.prepare {
        sweep::run::prepare(path, out)?;
        println!(
            "kiln sweep: prepared {}; run its points with: kiln sweep {} --out {} --shard i/n",
            out.display(),
            path.display(),
            out.display()
        );
        return Ok(());
    }
    let shard = a.shard.unwrap_or_default();
    let sw = sweep::file::read_sweep(path)?;
    let mine = (0..sw.values.len())
        .filter(|k| k % shard.n == shard.i)
        .count();
    let bar = points_bar(a.quiet, mine);
    let done = |p: &PointDone| {
        if p.error.is_none() && !a.quiet {
            bar.suspend(|| {
                eprintln!(
                    "kiln sweep: point {} ({} = {}) done in {}",
                    p.index,
                    sw.parameter,
                    p.value,
                    p.dir.display()
                )
            });
        }
        bar.inc(1);
    };
    let r = sweep::run(path, out, shard, a.jobs, &done);
    bar.finish_and_clear();
    let r = r?;
    println!(
        "kiln sweep: {} of {} points (shard {}/{}) in {}; gather with: kiln sweep --collect {}",
        r.points,
        r.total,
        shard.i,
        shard.n,
        out.display(),
        out.display()
    );
    Ok(())
}
