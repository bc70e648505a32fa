//! `kiln dem`: the DEM stage alone, from a scene file (or the embedded demo
//! scene) to a run folder with profiles.csv, run.json and whatever else the
//! scene's `[output]` asks for.

use std::io::IsTerminal;
use std::path::PathBuf;

use kiln_dem::{DemError, RunOptions, Scene};

use crate::{CmdError, CmdResult, EXIT_FAILED, EXIT_INPUT};

/// Flags of `kiln dem`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene (TOML); see scenes/paper.toml.
    pub scene: Option<PathBuf>,
    /// Run the embedded demo scene instead of a file.
    #[arg(long, conflicts_with = "scene")]
    pub demo: bool,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (0: one per core); the result does not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Continue a killed run from OUT/checkpoint.ckpt.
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

/// Maps a kiln-dem error to an exit code: input errors 2, failed runs 1.
pub fn dem_err(e: DemError) -> CmdError {
    let code = match e {
        DemError::Unstable { .. } | DemError::Io { .. } => EXIT_FAILED,
        _ => EXIT_INPUT,
    };
    CmdError {
        code,
        error: e.into(),
    }
}

/// Reads the scene of the flags (a file or the demo), with the duration override.
pub fn scene_of(
    scene: &Option<PathBuf>,
    demo: bool,
    duration_s: Option<f64>,
) -> Result<Scene, CmdError> {
    let mut sc = match (scene, demo) {
        (Some(p), false) => Scene::read(p).map_err(dem_err)?,
        (None, true) => Scene::demo(),
        _ => {
            return Err(crate::input(
                "give a scene file or --demo (e.g. kiln dem scenes/paper.toml --out run)".into(),
            ))
        }
    };
    if let Some(d) = duration_s {
        let mut f = sc.file.clone();
        f.time.duration_s = d;
        sc = Scene::from_file(f).map_err(|e| match e {
            DemError::InvalidScene { value, allowed, .. } => crate::input(format!(
                "invalid `--duration-s` = {value}: allowed {allowed}"
            )),
            e => dem_err(e),
        })?;
    }
    Ok(sc)
}

/// A progress bar on stderr (hidden when quiet or not on a terminal).
pub fn progress_bar(quiet: bool) -> Box<dyn FnMut(&kiln_dem::Progress)> {
    if quiet || !std::io::stderr().is_terminal() {
        return Box::new(|_| {});
    }
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {msg} ETA {eta}").expect("template"),
    );
    Box::new(move |p: &kiln_dem::Progress| {
        let total = p.settle_s + p.duration_s;
        let done = (p.t_s + p.settle_s) / total.max(1e-300);
        bar.set_position((1000.0 * done).clamp(0.0, 1000.0) as u64);
        bar.set_message(format!(
            "t = {:7.3} s of {:.2} s{}  {:.2e} particle-steps/s",
            p.t_s,
            p.duration_s,
            if p.t_s < 0.0 { " (settling)" } else { "" },
            p.particle_steps_per_s
        ));
        if done >= 1.0 {
            bar.finish_and_clear();
        }
    })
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
    let n = sc.particles();
    let mut bar = progress_bar(a.quiet);
    let s = kiln_dem::run(sc, &a.out, &opts, &mut *bar).map_err(dem_err)?;
    println!(
        "kiln dem: {} particles, {} steps in {:.1} s ({:.3e} particle-steps/s); wrote {} in {}",
        n,
        s.steps,
        s.wall_s,
        s.particle_steps_per_s,
        s.files.join(", "),
        a.out.display()
    );
    Ok(())
}
