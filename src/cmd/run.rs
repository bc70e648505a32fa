//! `kiln run`: the DEM of a scene, then the run folder's post-processing
//! (the reduced model, its prediction, every figure and index.html).

use std::path::PathBuf;

use kiln_pipeline::process::{process, ProcessOptions};
use kiln_pipeline::run_dir::{file, PipelineRecord, RunDir, RunRecord};

use super::scene_of;
use crate::error::{failed, input, CmdResult};
use crate::progress::progress_bar;

/// Flags of `kiln run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The scene (TOML); see scenes/paper.toml.
    pub scene: Option<PathBuf>,
    /// Run the embedded demo scene instead of a file.
    #[arg(long, conflicts_with = "scene")]
    pub demo: bool,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Predict the mixing up to this time (s).
    #[arg(long, default_value_t = 600.0)]
    pub until: f64,
    /// Worker threads of the DEM (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Override the scene's time.duration_s.
    #[arg(long, allow_negative_numbers = true)]
    pub duration_s: Option<f64>,
    /// Continue a killed DEM run from OUT/checkpoint.ckpt (with another
    /// `--duration-s`: extend or shorten it; only the duration may change).
    #[arg(long)]
    pub resume: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `kiln run`.
pub fn run(a: &RunArgs) -> CmdResult {
    kiln_pipeline::check_until("--until", a.until).map_err(input)?;
    let sc = scene_of(&a.scene, a.demo, a.duration_s)?;
    let scene_arg = a
        .scene
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "--demo".into());
    let opts = kiln_dem::RunOptions {
        threads: a.threads,
        resume: a.resume,
        ..Default::default()
    };
    // one owner from the DEM through the post-processing
    let _lock = kiln_dem::OutputLock::acquire(&a.out)?;
    let mut bar = progress_bar(a.quiet);
    let s = kiln_dem::run(sc, &a.out, &opts, &mut *bar)?;
    let dir = RunDir::new(&a.out);
    let figs = process(
        &dir,
        &ProcessOptions {
            until_s: a.until,
            refit: true,
            savings: true,
        },
    )
    .map_err(failed)?
    .figures;
    // run.json: what the pipeline did and how to repeat it.
    let mut record = RunRecord::read(&dir).map_err(failed)?;
    record.pipeline = Some(PipelineRecord {
        command: format!(
            "kiln run {scene_arg} --out {} --until {}",
            a.out.display(),
            a.until
        ),
        model: file::MODEL.into(),
        until_s: a.until,
        figures: figs.iter().map(|f| f.0.clone()).collect(),
    });
    record.write(&dir).map_err(failed)?;
    println!(
        "kiln run: {} particles, {} steps in {:.1} s{}; {} figures and index.html in {}",
        s.particles,
        s.steps,
        s.wall_s,
        if s.segments > 1 {
            format!(
                " ({:.1} s over the run's {} processes)",
                s.total_wall_s, s.segments
            )
        } else {
            String::new()
        },
        figs.len(),
        a.out.display()
    );
    Ok(())
}
