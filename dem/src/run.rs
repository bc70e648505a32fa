//! A whole run: insertion (or a settled bed), settling, rotation with the
//! measurements, checkpoints, stability checks, and run.json.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::checkpoint::Checkpoint;
use crate::error::{io, DemError, Result};
use crate::measure::Recorder;
use crate::record::file;
use crate::scene::Scene;
use crate::sim::{SimOptions, Simulation};

/// Options of a run that do not change its physics.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Worker threads (0: one per core). The result does not depend on it.
    pub threads: usize,
    /// Continue from `DIR/checkpoint.ckpt`.
    pub resume: bool,
    /// Start from this settled bed (a `settled.ckpt` of an earlier run with
    /// the same particles) instead of inserting and settling.
    pub settled: Option<PathBuf>,
    /// Verlet skin, m.
    pub skin_m: Option<f64>,
    /// Stop after this many steps of this process without finishing, as if
    /// killed (tests of `resume`).
    pub stop_after_steps: Option<u64>,
}

/// What a progress callback sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Simulated time since the drum started, s (negative while settling).
    pub t_s: f64,
    /// Settling time, s.
    pub settle_s: f64,
    /// Duration of the rotation, s.
    pub duration_s: f64,
    /// Particle-steps per second so far.
    pub particle_steps_per_s: f64,
    /// Estimated wall time left, s.
    pub eta_s: f64,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Particles.
    pub particles: usize,
    /// Steps run by this process.
    pub steps: u64,
    /// Wall time of this process, s.
    pub wall_s: f64,
    /// Wall time of all the run's steps, s: this process's plus what the
    /// processes before a resume spent up to the checkpoint it resumed from.
    pub total_wall_s: f64,
    /// Processes that ran the run's steps (1 for a run never resumed).
    pub segments: u32,
    /// Particle-steps per second of this process.
    pub particle_steps_per_s: f64,
    /// True when the run reached its end (false after `stop_after_steps`).
    pub finished: bool,
    /// Files written (relative to the run folder).
    pub files: Vec<String>,
}

/// Runs `scene` into `dir`. `progress` is called about four times a second.
pub fn run(
    scene: Scene,
    dir: &Path,
    opts: &RunOptions,
    progress: &mut dyn FnMut(&Progress),
) -> Result<RunSummary> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let _lock = crate::lock::OutputLock::acquire(dir)?;
    if opts.resume {
        if let Some(s) = finished_before(&scene, dir) {
            return Ok(s);
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| crate::error::invalid("--threads", opts.threads, &e.to_string()))?;
    let threads = pool.current_num_threads();
    let sim_opts = SimOptions {
        skin_m: opts.skin_m,
        parallel: threads > 1,
        track_energy: scene.file.output.energy_every_s.is_some(),
    };
    let ckpt_path = dir.join(file::CHECKPOINT);
    let hash = scene.hash();
    let (mut sim, mut rec) = if opts.resume {
        if !ckpt_path.exists() {
            return Err(DemError::Parse {
                path: ckpt_path.display().to_string(),
                message: "no checkpoint to resume from: `--resume` continues a run \
                          that wrote one into this folder; leave it out to start"
                    .into(),
            });
        }
        let c = Checkpoint::read(&ckpt_path)?;
        check_checkpoint_scene(&scene, &c, dir, &ckpt_path)?;
        let mut sim = Simulation::with_state(scene, c.particles, c.step, sim_opts);
        sim.energy = c.energy;
        let rec = Recorder::resume(&sim, dir, &c.recorder)?;
        (sim, rec)
    } else {
        let sim = match &opts.settled {
            Some(path) => {
                let c = Checkpoint::read(path)?;
                check_settled(&scene, &c, path)?;
                let settle = (scene.file.fill.settle_s / scene.dt_s).round() as u64;
                Simulation::from_particles(scene, c.particles, settle, sim_opts)
            }
            None => pool.install(|| Simulation::new(scene, sim_opts))?,
        };
        let rec = Recorder::new(&sim, dir)?;
        (sim, rec)
    };
    let n = sim.p.len();
    let drum_steps = (sim.scene.duration_s / sim.dt).round() as u64;
    let total = sim.settle_steps + drum_steps;
    let ckpt_every = sim
        .scene
        .file
        .output
        .checkpoint_every_s
        .map(|c| ((c / sim.dt).round() as u64).max(1));
    let mut last_ckpt: Option<String> = ckpt_path.exists().then(|| ckpt_path.display().to_string());
    if !opts.resume && sim.drum_steps() == Some(0) {
        rec.sample(&sim)?;
    }
    let start = Instant::now();
    let mut last_report = start;
    let first_step = sim.step;
    // wall time and processes before this one (zero and none for a new run)
    let wall_before = rec.state.wall_s;
    let segments = rec.state.segments + 1;
    let unstable = |e: DemError, last: &Option<String>| match e {
        DemError::Unstable {
            t_s, step, reason, ..
        } => DemError::Unstable {
            t_s,
            step,
            reason,
            checkpoint: last.clone(),
        },
        e => e,
    };
    while sim.step < total {
        // Advance to the next step where anything happens (a sample, a
        // check, a checkpoint, the end of settling), fused into one call.
        let mut target = (sim.step + 256).min(total);
        target = target.min((sim.step / 200 + 1) * 200);
        if let Some(stop) = opts.stop_after_steps {
            target = target.min(first_step + stop);
        }
        if sim.step < sim.settle_steps {
            target = target.min(sim.settle_steps);
        } else {
            let k = sim.step - sim.settle_steps;
            target = target.min(sim.settle_steps + rec.next_due(k));
            if let Some(ce) = ckpt_every {
                target = target.min(sim.settle_steps + (k / ce + 1) * ce);
            }
        }
        let n_adv = target.max(sim.step + 1) - sim.step;
        pool.install(|| sim.advance(n_adv));
        let tm = Instant::now();
        if sim.step % 200 == 0 || sim.step == total {
            sim.check().map_err(|e| unstable(e, &last_ckpt))?;
        }
        if sim.step == sim.settle_steps && opts.settled.is_none() && !opts.resume {
            sim.check().map_err(|e| unstable(e, &last_ckpt))?;
            Checkpoint {
                scene_hash: hash.clone(),
                step: sim.step,
                particles: sim.p.clone(),
                energy: sim.energy,
                recorder: String::new(),
            }
            .write(&dir.join(file::SETTLED))?;
        }
        rec.sample(&sim)?;
        if let (Some(ce), Some(k)) = (ckpt_every, sim.drum_steps()) {
            if k > 0 && k % ce == 0 && sim.step < total {
                sim.check().map_err(|e| unstable(e, &last_ckpt))?;
                rec.state.wall_s = wall_before + start.elapsed().as_secs_f64();
                rec.state.segments = segments;
                let state = rec.checkpoint_state(sim.scene.duration_s)?;
                Checkpoint {
                    scene_hash: hash.clone(),
                    step: sim.step,
                    particles: sim.p.clone(),
                    energy: sim.energy,
                    recorder: state,
                }
                .write(&ckpt_path)?;
                // Both this run and a resumed one rebuild here.
                sim.nl.force_rebuild = true;
                last_ckpt = Some(ckpt_path.display().to_string());
            }
        }
        sim.timers.measure += tm.elapsed();
        let done = sim.step - first_step;
        if tm.duration_since(last_report).as_secs_f64() > 0.25 || sim.step == total {
            last_report = tm;
            let el = tm.duration_since(start).as_secs_f64().max(1e-9);
            let rate = done as f64 / el;
            progress(&Progress {
                t_s: sim.t_s(),
                settle_s: sim.settle_steps as f64 * sim.dt,
                duration_s: sim.scene.duration_s,
                particle_steps_per_s: rate * n as f64,
                eta_s: (total - sim.step) as f64 / rate.max(1e-9),
            });
        }
        if opts.stop_after_steps == Some(done) {
            let wall = start.elapsed().as_secs_f64();
            return Ok(RunSummary {
                particles: n,
                steps: done,
                wall_s: wall,
                total_wall_s: wall_before + wall,
                segments,
                particle_steps_per_s: done as f64 * n as f64 / wall.max(1e-9),
                finished: false,
                files: vec![],
            });
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let steps = sim.step - first_step;
    let mut files = rec.finish(&sim)?;
    files.push(file::RUN_JSON.into());
    let summary = RunSummary {
        particles: n,
        steps,
        wall_s: wall,
        total_wall_s: wall_before + wall,
        segments,
        particle_steps_per_s: steps as f64 * n as f64 / wall.max(1e-9),
        finished: true,
        files,
    };
    write_run_json(&sim, dir, &summary, threads, opts)?;
    Ok(summary)
}

/// The summary of a run that already finished in `dir` (its run.json is
/// for this scene and every file it lists is there): `--resume` of a run
/// killed after its DEM, during its post-processing, has nothing to redo
/// (issue 21, item 9).
fn finished_before(scene: &Scene, dir: &Path) -> Option<RunSummary> {
    let rd = crate::record::RunDir::new(dir);
    let r = crate::record::RunRecord::read(&rd).ok()?;
    let same = r.scene_hash == scene.hash() && r.duration_s == scene.duration_s;
    if !same || !r.files.iter().all(|f| rd.join(f).exists()) {
        return None;
    }
    Some(RunSummary {
        particles: r.particles,
        steps: 0,
        wall_s: 0.0,
        total_wall_s: r.wall_s,
        segments: r.segments,
        particle_steps_per_s: 0.0,
        finished: true,
        files: r.files,
    })
}

/// A checkpoint continues `scene` when it was written by the same scene, or
/// by the same scene with another `time.duration_s` (the run is extended,
/// as LAMMPS's `read_restart` then `run` does, or cut short), as long as
/// the checkpoint lies within the new duration. The checkpoint's duration
/// comes from its recorder state or, for checkpoints that do not carry it,
/// from the finished run's run.json.
fn check_checkpoint_scene(scene: &Scene, c: &Checkpoint, dir: &Path, path: &Path) -> Result<()> {
    let hash = scene.hash();
    if c.scene_hash == hash {
        return Ok(());
    }
    let recorded = serde_json::from_str::<crate::measure::RecorderState>(&c.recorder)
        .ok()
        .and_then(|s| s.duration_s)
        .or_else(|| {
            crate::record::RunRecord::read(&crate::record::RunDir::new(dir))
                .ok()
                .filter(|r| r.scene_hash == c.scene_hash)
                .map(|r| r.duration_s)
        });
    let same_but_duration = recorded.is_some_and(|d| {
        let mut f = scene.file.clone();
        f.set_duration(d);
        crate::scene::hash_toml(&toml::to_string(&f).expect("a scene serialises")) == c.scene_hash
    });
    if !same_but_duration {
        return Err(DemError::Parse {
            path: path.display().to_string(),
            message: format!(
                "the checkpoint belongs to scene {} but this scene hashes to {hash}{}",
                c.scene_hash,
                match recorded {
                    Some(d) => format!(
                        " (and to another hash with the checkpoint's duration of {d} s): \
                         only time.duration_s may change on --resume"
                    ),
                    None => String::new(),
                }
            ),
        });
    }
    let settle = (scene.file.fill.settle_s / scene.dt_s).round() as u64;
    let t_s = crate::measure::round_ns(c.step.saturating_sub(settle) as f64 * scene.dt_s);
    if t_s > scene.duration_s + 0.5 * scene.dt_s {
        return Err(crate::error::invalid(
            "time.duration_s",
            scene.duration_s,
            &format!(
                "at least {t_s} s, the time of {} that this run continues from",
                path.display()
            ),
        ));
    }
    Ok(())
}

fn check_settled(scene: &Scene, c: &Checkpoint, path: &Path) -> Result<()> {
    let want: Vec<(usize, f64)> = scene
        .species
        .iter()
        .map(|s| (s.count, s.radius_m))
        .collect();
    let mut have = vec![(0usize, 0.0f64); scene.species.len()];
    for i in 0..c.particles.len() {
        let s = c.particles.species[i] as usize;
        if s >= have.len() {
            return Err(DemError::Parse {
                path: path.display().to_string(),
                message: format!("settled bed has species {s}; the scene has {}", have.len()),
            });
        }
        have[s].0 += 1;
        have[s].1 = c.particles.radius[i];
    }
    for (k, (w, h)) in want.iter().zip(&have).enumerate() {
        if w.0 != h.0 || (w.0 > 0 && (w.1 - h.1).abs() > 1e-12) {
            return Err(DemError::Parse {
                path: path.display().to_string(),
                message: format!(
                    "settled bed has {} particles of radius {} m for species {k}; the scene wants {} of {} m",
                    h.0, h.1, w.0, w.1
                ),
            });
        }
    }
    // a bed settled in another drum with the same particles starts inside
    // its walls (3.57 J of elastic energy where a settled bed holds 5e-8 J)
    // and ran without a word (issue 21, item 3); a settled bed's contacts
    // overlap the walls by far less than 5 % of a radius
    let (big_r, len) = (scene.radius_m, scene.length_m);
    let mut worst: Option<(f64, usize)> = None;
    for i in 0..c.particles.len() {
        let [x, y, z] = c.particles.pos[i];
        let r = c.particles.radius[i];
        let pen = ((x * x + y * y).sqrt() + r - big_r)
            .max(r - z)
            .max(z + r - len);
        if pen > 0.05 * r && worst.is_none_or(|(p, _)| pen > p) {
            worst = Some((pen, i));
        }
    }
    if let Some((pen, i)) = worst {
        let [x, y, z] = c.particles.pos[i];
        return Err(DemError::Parse {
            path: path.display().to_string(),
            message: format!(
                "settled bed does not fit this scene's drum (radius {:.2} mm, length {:.2} mm): particle {i} at {:.2} mm from the axis, z = {:.2} mm, lies {:.3} mm inside the wall; it was settled in another drum, so settle this scene's own bed (leave out --settled)",
                big_r * 1e3,
                len * 1e3,
                (x * x + y * y).sqrt() * 1e3,
                z * 1e3,
                pen * 1e3
            ),
        });
    }
    Ok(())
}

fn write_run_json(
    sim: &Simulation,
    dir: &Path,
    s: &RunSummary,
    threads: usize,
    opts: &RunOptions,
) -> Result<()> {
    use crate::record::{PairRecord, RunDir, RunRecord, SpeciesRecord, StageWall};
    let sc = &sim.scene;
    let names: Vec<&str> = sc.species.iter().map(|s| s.name.as_str()).collect();
    let mut pairs = vec![];
    let pair = |name: String, p: &crate::species::PairParams, k_s: Option<f64>| PairRecord {
        pair: name,
        m_eff_kg: p.m_eff,
        gamma_n_kg_s: p.gamma_n,
        gamma_s_kg_s: p.gamma_s,
        k_s_n_m: k_s,
        mu: p.mu,
        restitution: p.restitution,
        contact_time_s: p.contact_time_s,
    };
    for a in 0..sc.species.len() {
        for b in a..sc.species.len() {
            pairs.push(pair(
                format!("{}-{}", names[a], names[b]),
                sc.pairs.pair(a, b),
                None,
            ));
        }
        let p = &sc.pairs.wall[a];
        pairs.push(pair(format!("{}-wall", names[a]), p, Some(p.k_s)));
    }
    let t = &sim.timers;
    RunRecord {
        kiln_version: env!("CARGO_PKG_VERSION").into(),
        scene_hash: sc.hash(),
        scene: sc.file.clone(),
        scene_toml: sc.to_toml(),
        particles: s.particles,
        species: sc
            .species
            .iter()
            .map(|s| SpeciesRecord {
                name: s.name.clone(),
                count: s.count,
                diameter_mm: 2e3 * s.radius_m,
                density_kg_m3: s.density_kg_m3,
                mass_kg: s.mass_kg,
                mu: s.mu,
            })
            .collect(),
        dt_s: sim.dt,
        settle_steps: sim.settle_steps,
        steps_total: sim.step,
        steps: s.steps,
        duration_s: sc.duration_s,
        length_cm: sc.length_m * 100.0,
        radius_cm: sc.radius_m * 100.0,
        slices: sc.file.output.slices,
        interface_z_cm: (sc.interface_m - 0.5 * sc.length_m) * 100.0,
        froude: sc.froude(),
        wall_s: s.total_wall_s,
        segment_wall_s: s.wall_s,
        segments: s.segments,
        particle_steps_per_s: s.particle_steps_per_s,
        threads,
        resumed: opts.resume,
        settled_from: opts.settled.as_ref().map(|p| p.display().to_string()),
        stage_wall_s: StageWall {
            integrate: t.integrate.as_secs_f64(),
            neighbor: t.neighbor.as_secs_f64(),
            forces: t.forces.as_secs_f64(),
            measure: t.measure.as_secs_f64(),
        },
        neighbor_builds: sim.nl.builds,
        neighbor_pairs_per_particle: sim.nl.pairs() as f64 / s.particles.max(1) as f64,
        pairs,
        shortest_contact_time_s: sc.pairs.shortest_contact_time_s(),
        paper_contact_time_s: 8.5e-5,
        kinetic_energy_j: sim.kinetic_energy(),
        dissipated_j: sim.energy.dissipated_j,
        wall_work_j: sim.energy.wall_work_j,
        files: s.files.clone(),
        pipeline: None,
        extra: Default::default(),
    }
    .write(&RunDir::new(dir))
}
