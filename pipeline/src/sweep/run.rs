//! Running a sweep's points: each a run folder `point_NNN` (DEM, then
//! [`crate::process::process`]), several at once on the local cores, a
//! shard of them per machine, resumable (a finished point is skipped, a
//! killed one resumes from its checkpoint).

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use kiln_dem::Scene;

use super::file::{base_scene, point_scene, read_sweep, Shard, SweepFile};
use crate::error::Result;
use crate::process::{process, ProcessOptions};
use crate::run_dir::{file, RunDir};

/// One point finished (or failed), as [`run`] reports it.
#[derive(Debug)]
pub struct PointDone<'a> {
    /// Its index in the sweep file's values.
    pub index: usize,
    /// Its value of the parameter.
    pub value: f64,
    /// Its folder.
    pub dir: &'a Path,
    /// Its error, if it failed.
    pub error: Option<&'a str>,
}

/// What [`run`] did.
#[derive(Debug, Clone, Copy)]
pub struct SweepRun {
    /// Points of this shard.
    pub points: usize,
    /// Points of the sweep.
    pub total: usize,
}

/// Runs the points of shard `shard` of the sweep file `path` into `out`,
/// `jobs` at a time (None: one per core), calling `done` as each ends.
pub fn run(
    path: &Path,
    out: &Path,
    shard: Shard,
    jobs: Option<usize>,
    done: &(dyn Fn(&PointDone) + Sync),
) -> Result<SweepRun> {
    let sw = read_sweep(path)?;
    let base_dir = path.parent().unwrap_or(Path::new("."));
    let base = base_scene(&sw, base_dir)?;
    run_file(&sw, &base, out, shard, jobs, done)
}

/// [`run`] for a sweep file already read, with its base scene.
pub fn run_file(
    sw: &SweepFile,
    base: &Scene,
    out: &Path,
    shard: Shard,
    jobs: Option<usize>,
    done: &(dyn Fn(&PointDone) + Sync),
) -> Result<SweepRun> {
    let (scenes, settled) = prepare_file(sw, base, out)?;
    let mine: Vec<usize> = (0..scenes.len())
        .filter(|k| k % shard.n == shard.i)
        .collect();
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let jobs = jobs.unwrap_or(cores).clamp(1, mine.len().max(1));
    let threads = (cores / jobs).max(1);
    let next = AtomicUsize::new(0);
    let errors = Mutex::new(vec![]);
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let n = next.fetch_add(1, Ordering::SeqCst);
                let Some(&k) = mine.get(n) else { break };
                let dir = out.join(format!("point_{k:03}"));
                let res = run_point(&scenes[k], &dir, threads, settled.as_deref(), sw);
                let msg = res
                    .as_ref()
                    .err()
                    .map(|e| format!("point {k} ({} = {}): {e}", sw.parameter, sw.values[k]));
                done(&PointDone {
                    index: k,
                    value: sw.values[k],
                    dir: &dir,
                    error: msg.as_deref(),
                });
                if let Some(m) = msg {
                    errors.lock().unwrap().push(m);
                }
            });
        }
    });
    let errors = errors.into_inner().unwrap();
    if !errors.is_empty() {
        return Err(fail!("{}", errors.join("; ")));
    }
    Ok(SweepRun {
        points: mine.len(),
        total: scenes.len(),
    })
}

/// Prepares the folder `out` of the sweep file `path` without running a
/// point: base_scene.toml, sweep.toml and the shared settled bed, so that
/// the shards of a job array start from one bed (run it once first).
pub fn prepare(path: &Path, out: &Path) -> Result<()> {
    let sw = read_sweep(path)?;
    let base = base_scene(&sw, path.parent().unwrap_or(Path::new(".")))?;
    prepare_file(&sw, &base, out).map(|_| ())
}

/// [`prepare`] for a sweep file already read: the points' scenes and the
/// settled bed's path (None when the points do not share one).
fn prepare_file(
    sw: &SweepFile,
    base: &Scene,
    out: &Path,
) -> Result<(Vec<Scene>, Option<std::path::PathBuf>)> {
    let scenes: Vec<Scene> = sw
        .values
        .iter()
        .map(|&v| point_scene(base, sw, v))
        .collect::<Result<_>>()?;
    std::fs::create_dir_all(out)?;
    // The sweep as run (its scene embedded), for --collect and for repeating it.
    let mut record = sw.clone();
    record.scene = "base_scene.toml".into();
    kiln_pde::file::write_atomic(&out.join("base_scene.toml"), base.to_toml().as_bytes())
        .map_err(|e| fail!("{e}"))?;
    kiln_pde::file::write_atomic(
        &out.join("sweep.toml"),
        toml::to_string(&record).expect("toml").as_bytes(),
    )
    .map_err(|e| fail!("{e}"))?;

    // One settled bed for every point, unless the fill changes the particles
    // (or the scene does not settle).
    let settled = if sw.parameter.shares_settled_bed() && base.file.fill.settle_s > 0.0 {
        let p = out.join(file::SETTLED);
        if !p.exists() {
            let mut f = base.file.clone();
            f.time.duration_s = f.output.profiles_every_s;
            // only the settled bed is wanted: no output but the profiles
            f.output = kiln_dem::scene::OutputSpec {
                profiles_every_s: f.output.profiles_every_s,
                ..Default::default()
            };
            let sc = Scene::from_file(f)?;
            let tmp = out.join("settle");
            kiln_dem::run(sc, &tmp, &kiln_dem::RunOptions::default(), &mut |_| {})?;
            std::fs::rename(tmp.join(file::SETTLED), &p)?;
            let _ = std::fs::remove_dir_all(&tmp);
        }
        Some(p)
    } else {
        None
    };

    Ok((scenes, settled))
}

/// One point: its DEM (resumed when it has a checkpoint), then its
/// post-processing; nothing when it finished before.
fn run_point(
    sc: &Scene,
    dir: &Path,
    threads: usize,
    settled: Option<&Path>,
    sw: &SweepFile,
) -> Result<()> {
    let rd = RunDir::new(dir);
    // done before: index.html is the last file a finished point writes
    if [rd.model(), rd.run_json(), rd.index_html()]
        .iter()
        .all(|f| f.exists())
    {
        return Ok(());
    }
    let resume = rd.checkpoint().exists();
    let opts = kiln_dem::RunOptions {
        threads,
        resume,
        settled: if resume {
            None
        } else {
            settled.map(Path::to_path_buf)
        },
        ..Default::default()
    };
    kiln_dem::run(sc.clone(), dir, &opts, &mut |_| {}).map_err(|e| fail!("{e}"))?;
    process(
        &rd,
        &ProcessOptions {
            until_s: sw.until_s,
            refit: true,
            savings: sw.point_savings,
        },
    )?;
    Ok(())
}
