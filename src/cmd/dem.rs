//! `kiln dem`: the DEM stage alone, from a scene file (or the embedded demo
//! scene) to a run folder with profiles.csv, run.json and whatever else the
//! scene's `[output]` asks for.

use std::path::PathBuf;

use kiln_dem::RunOptions;

use super::scene_of;
use crate::error::CmdResult;
use crate::progress::progress_bar;

/// Flags of `kiln dem`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene (TOML); see scenes/paper.toml.
    pub scene: Option<PathBuf>,
    /// Run the embedded demo scene instead of a file.
    #[arg(long, conflicts_with = "scene")]
    pub demo: bool,
    /// Output folder (not needed with `--print-scene`).
    #[arg(long, required_unless_present = "print_scene")]
    pub out: Option<PathBuf>,
    /// Worker threads (0: one per core); the result does not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Continue a killed run from OUT/checkpoint.ckpt (with another
    /// `--duration-s`: extend or shorten it; only the duration may change).
    #[arg(long)]
    pub resume: bool,
    /// Start from a settled bed (OUT/settled.ckpt of an earlier run with the same particles).
    #[arg(long)]
    pub settled: Option<PathBuf>,
    /// Override the scene's time.duration_s.
    #[arg(long, allow_negative_numbers = true)]
    pub duration_s: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print the scene with every default filled in, and exit.
    #[arg(long)]
    pub print_scene: bool,
}

/// `kiln dem`.
pub fn run(a: &Args) -> CmdResult {
    let sc = scene_of(&a.scene, a.demo, a.duration_s)?;
    if a.print_scene {
        print!("{}", sc.to_toml());
        return Ok(());
    }
    let opts = RunOptions {
        threads: a.threads,
        resume: a.resume,
        settled: a.settled.clone(),
        ..Default::default()
    };
    let Some(out) = a.out.as_deref() else {
        return Err(crate::error::input(
            "--out: an output folder is needed to run the DEM".into(),
        ));
    };
    let n = sc.particles();
    let mut bar = progress_bar(a.quiet);
    let s = kiln_dem::run(sc, out, &opts, &mut *bar)?;
    println!(
        "kiln dem: {} particles, {} steps in {:.1} s ({:.3e} particle-steps/s); wrote {} in {}",
        n,
        s.steps,
        s.wall_s,
        s.particle_steps_per_s,
        s.files.join(", "),
        out.display()
    );
    Ok(())
}
