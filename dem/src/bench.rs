//! The drum benchmark of issue 4, identical to `shared/peers/lammps/in.drum_lammps`:
//! 3,872 spheres on a simple cubic lattice (spacing 3.1 mm) inside r < 28.3
//! mm, y < 8 mm, 1.8 mm < z < 68.2 mm, half 3 mm and half 2 mm (random,
//! seeded), 1300 kg/m^3, in a closed drum R = 30 mm, L = 70 mm rotating at
//! 15 rpm from t = 0; k_n = 8000 N/m, mu = 0.4 between particles and at the
//! walls, wall k_t = 2/7 k_n, dt = 4e-6 s. The damping follows LAMMPS's
//! convention so that both codes compute the same model: gamma_n = 14911
//! 1/s times the pair's effective mass between particles (restitution 0.58
//! exact for the 2-3 mm pair), 3631 1/s times the mass at the wall (0.76
//! exact for the 3 mm particle), gamma_t = gamma_n / 2 for both.
//!
//! [`measure`] is `kiln bench dem` (particle-steps per second, the best of
//! three runs after settling); [`probe`] is `kiln bench dem --probe`, each
//! stage of the step timed alone (for profilers).

use std::time::{Duration, Instant};

use serde::Serialize;

use crate::error::Result;
use crate::rng::SplitMix64;
use crate::scene::Scene;
use crate::state::Particles;

/// The benchmark's scene (the pair table overridden to LAMMPS's damping
/// convention) and its particles on the lattice.
pub fn drum_case() -> (Scene, Particles) {
    let toml = r#"
[drum]
radius_mm = 30.0
length_mm = 70.0
omega_rpm = 15.0
[[species]]
name = "small"
diameter_mm = 2.0
density_kg_m3 = 1300.0
mu = 0.4
count = 1936
[[species]]
name = "large"
diameter_mm = 3.0
density_kg_m3 = 1300.0
mu = 0.4
count = 1936
[fill]
arrangement = "mixed"
settle_s = 0.0
[contact]
y_n_m = 8000.0
restitution_pp = 0.58
restitution_pw = 0.76
gamma_s_ratio = 0.5
wall_gamma_s_ratio = 0.5
mu_wall = 0.4
[time]
dt_s = 4e-6
duration_s = 1.0
[output]
profiles_every_s = 1.0
"#;
    let mut scene = Scene::from_toml(toml, "<drum benchmark>").expect("valid benchmark scene");
    for p in scene.pairs.pp.iter_mut() {
        p.gamma_n = 14911.0 * p.m_eff;
        p.gamma_s = 0.5 * p.gamma_n;
    }
    for p in scene.pairs.wall.iter_mut() {
        p.gamma_n = 3631.0 * p.m_eff;
        p.gamma_s = 0.5 * p.gamma_n;
    }
    let mut sites = vec![];
    let a = 3.1e-3;
    for iz in 0..30 {
        for iy in -10..10 {
            for ix in -10..10 {
                let x = [a * ix as f64, a * iy as f64, a * iz as f64];
                let rho2 = x[0] * x[0] + x[1] * x[1];
                // LAMMPS's regions include their boundaries.
                let e = 1e-12;
                if rho2 <= 0.0283f64.powi(2) + e
                    && x[1] <= 0.008 + e
                    && x[2] >= 0.0018 - e
                    && x[2] <= 0.0682 + e
                {
                    sites.push(x);
                }
            }
        }
    }
    // Half of the sites, at random, get the 2 mm particles.
    let n = sites.len();
    let mut small = vec![false; n];
    let mut rng = SplitMix64::new(4711);
    let mut idx: Vec<usize> = (0..n).collect();
    for k in (1..n).rev() {
        let j = (rng.next_u64() % (k as u64 + 1)) as usize;
        idx.swap(k, j);
    }
    for &i in &idx[..n / 2] {
        small[i] = true;
    }
    let mut p = Particles::default();
    for (i, x) in sites.iter().enumerate() {
        let s = if small[i] { 0 } else { 1 };
        let sp = &scene.species[s];
        p.push(*x, sp.radius_m, sp.mass_kg, s as u8);
    }
    (scene, p)
}

/// What [`measure`] measured: the drum benchmark's particle-steps per second.
#[derive(Debug, Clone, Serialize)]
pub struct DemBench {
    /// Particles times steps over the best wall time of the measured runs.
    pub particle_steps_per_s: f64,
    /// Threads of the pool.
    pub threads: usize,
    /// Particles.
    pub particles: usize,
    /// Steps of each measured run.
    pub steps: u64,
    /// Settling steps before them.
    pub settle_steps: u64,
    /// Best wall time of the three measured runs, s.
    pub best_wall_s: f64,
    /// Wall time of the settling, s.
    pub settle_wall_s: f64,
    /// Kinetic energy after settling, J.
    pub kinetic_energy_j: f64,
    /// Rotational energy after settling, J.
    pub rotational_energy_j: f64,
    /// Contacts per particle after settling.
    pub contacts_per_particle: f64,
    /// Pairs of the neighbour list per particle.
    pub pairs_per_particle: f64,
    /// Shares of the measured runs' time per stage.
    pub stage_share: StageShare,
}

/// Shares of the stages in a run's time.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct StageShare {
    /// Forces.
    pub forces: f64,
    /// Neighbour list.
    pub neighbor: f64,
    /// Integration.
    pub integrate: f64,
}

/// The drum benchmark on `pool`: [`drum_case`] turned `settle_steps`, then
/// three runs of `steps` steps, the best of which counts.
pub fn measure(pool: &rayon::ThreadPool, settle_steps: u64, steps: u64) -> Result<DemBench> {
    use crate::measure::energy::energies;
    let threads = pool.current_num_threads();
    let (scene, p) = drum_case();
    let n = p.len();
    let opts = crate::SimOptions {
        parallel: threads > 1,
        ..Default::default()
    };
    let mut sim = pool.install(|| crate::Simulation::from_particles(scene, p, 0, opts));
    let t0 = Instant::now();
    pool.install(|| sim.advance(settle_steps));
    let settle_wall_s = t0.elapsed().as_secs_f64();
    sim.check()?;
    let e = energies(
        &sim.p,
        &sim.nl,
        &sim.scene.pairs,
        &sim.walls,
        sim.scene.gravity_m_s2,
    );
    let mut best = f64::INFINITY;
    let timers0 = sim.timers;
    for _ in 0..3 {
        let t = Instant::now();
        pool.install(|| sim.advance(steps));
        best = best.min(t.elapsed().as_secs_f64());
    }
    let tm = sim.timers;
    let share = |x: Duration, y: Duration| (x - y).as_secs_f64();
    let (fi, fn_, ff) = (
        share(tm.integrate, timers0.integrate),
        share(tm.neighbor, timers0.neighbor),
        share(tm.forces, timers0.forces),
    );
    let tot = fi + fn_ + ff;
    Ok(DemBench {
        particle_steps_per_s: n as f64 * steps as f64 / best,
        threads,
        particles: n,
        steps,
        settle_steps,
        best_wall_s: best,
        settle_wall_s,
        kinetic_energy_j: e.kinetic_j,
        rotational_energy_j: e.rotational_j,
        contacts_per_particle: 2.0 * e.contacts as f64 / n as f64,
        pairs_per_particle: sim.nl.pairs() as f64 / n as f64,
        stage_share: StageShare {
            forces: ff / tot,
            neighbor: fn_ / tot,
            integrate: fi / tot,
        },
    })
}

/// What a [`probe`] times.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProbeStage {
    /// Every stage alone, then a full advance.
    #[default]
    All,
    /// The neighbour list's rebuild only (sort and list).
    Rebuild,
    /// One advance of `reps` steps only, as a run does (under callgrind,
    /// `--toggle-collect='*Simulation::advance*'` then counts the time loop).
    Advance,
}

/// Settings of [`probe`].
#[derive(Debug, Clone, Default)]
pub struct ProbeOptions {
    /// A scene file instead of the benchmark (its bed from `state`).
    pub scene: Option<std::path::PathBuf>,
    /// Overrides the scene's rolling resistance coefficient.
    pub rolling_friction: Option<f64>,
    /// Keeps only the particles below this z, m (a smaller working set).
    pub z_max_m: Option<f64>,
    /// The Verlet skin, m (default: the simulation's).
    pub skin_m: Option<f64>,
    /// Tracks the energy book, as `kiln dem` does.
    pub energy: bool,
    /// A checkpoint of the settled state: written on the first probe, read
    /// on later ones (so that a profiler sees only the measured loops).
    pub state: Option<std::path::PathBuf>,
    /// Steps before the measurements when no state is read (the benchmark's
    /// 50,000 give a denser bed than the 20,000 usual here).
    pub settle_steps: u64,
    /// Repeats of each timed stage.
    pub reps: usize,
    /// What to time.
    pub stage: ProbeStage,
    /// Also advance on a pool of this many threads.
    pub threads: Option<usize>,
}

/// What [`probe`] measured, in ns per particle (per particle-step for the
/// advances); the stages it did not time are None.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ProbeReport {
    /// Particles probed.
    pub particles: usize,
    /// One rebuild of the neighbour list, us.
    pub rebuild_us: Option<f64>,
    /// One rebuild, ns per particle.
    pub rebuild_ns: Option<f64>,
    /// List pairs per particle.
    pub pairs_per_particle: f64,
    /// The force stage with the walls (with the rows' pack), hot caches.
    pub forces_ns: Option<f64>,
    /// The force stage without the walls.
    pub pairs_only_ns: Option<f64>,
    /// The distance checks of the listed pairs alone.
    pub distance_checks_ns: Option<f64>,
    /// Touching pairs.
    pub contacts: Option<usize>,
    /// Touching pairs whose particles lie in different blocks.
    pub cross_block_contacts: Option<usize>,
    /// One full step.
    pub full_step_ns: Option<f64>,
    /// The kick-drift pass with its pack and unpack (dt = 0).
    pub kick_drift_ns: Option<f64>,
    /// List builds during the advance.
    pub list_builds: Option<u64>,
    /// One advance of `reps` steps, per particle-step.
    pub advance_ns: Option<f64>,
    /// Its stages: forces, integration, neighbour list.
    pub advance_stages_ns: Option<[f64; 3]>,
    /// The advance on `threads` threads, per particle-step, and its stages.
    pub threads_advance_ns: Option<(usize, f64, [f64; 3])>,
}

/// Times the stages of the DEM step on the drum benchmark (or a scene of
/// one's own) after settling, on the same state repeatedly (hot caches).
pub fn probe(o: &ProbeOptions) -> Result<ProbeReport> {
    let (mut scene, mut p) = drum_case();
    if let Some(f) = &o.scene {
        scene = Scene::read(f)?;
        if let Some(mu_r) = o.rolling_friction {
            scene.file.contact.rolling_friction = mu_r;
            scene = Scene::from_file(scene.file.clone())?;
        }
    }
    if let Some(zmax) = o.z_max_m {
        let mut q = Particles::default();
        for i in 0..p.len() {
            if p.pos[i][2] < zmax {
                q.push(p.pos[i], p.radius[i], p.mass(i), p.species[i]);
            }
        }
        p = q;
    }
    let opts = crate::SimOptions {
        parallel: false,
        track_energy: o.energy,
        skin_m: o.skin_m,
    };
    let saved = o
        .state
        .as_deref()
        .and_then(|f| crate::checkpoint::Checkpoint::read(f).ok());
    let mut sim = match saved {
        Some(c) => crate::Simulation::with_state(scene, c.particles, c.step, opts),
        None => {
            let mut sim = crate::Simulation::from_particles(scene, p, 0, opts);
            sim.advance(o.settle_steps);
            if let Some(f) = &o.state {
                crate::checkpoint::Checkpoint {
                    scene_hash: String::new(),
                    step: sim.step,
                    particles: sim.p.clone(),
                    energy: Default::default(),
                    recorder: String::new(),
                }
                .write(f)?;
            }
            sim
        }
    };
    sim.nl.rebuild(&mut sim.p);
    let n = sim.p.len() as f64;
    let reps = o.reps.max(1);
    let mut r = ProbeReport {
        particles: sim.p.len(),
        ..Default::default()
    };
    if o.stage == ProbeStage::Rebuild {
        let t = Instant::now();
        for _ in 0..reps {
            sim.nl.rebuild(&mut sim.p);
        }
        let per = t.elapsed().as_secs_f64() / reps as f64;
        r.rebuild_us = Some(per * 1e6);
        r.rebuild_ns = Some(per / n * 1e9);
        r.pairs_per_particle = sim.nl.pairs() as f64 / n;
        return Ok(r);
    }
    r.pairs_per_particle = sim.nl.pairs() as f64 / n;
    if o.stage == ProbeStage::Advance {
        let t = Instant::now();
        sim.advance(reps as u64);
        r.advance_ns = Some(t.elapsed().as_secs_f64() / reps as f64 / n * 1e9);
        return Ok(r);
    }
    let per_particle = |f: &mut dyn FnMut()| {
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        t.elapsed().as_secs_f64() / reps as f64 / n * 1e9
    };
    let mut ws = crate::forces::ForceWorkspace::default();
    let mut w2 = sim.walls;
    w2.enabled = false;
    for (k, walls) in [sim.walls, w2].into_iter().enumerate() {
        let ns = per_particle(&mut || {
            crate::forces::compute::<false>(
                &mut sim.p,
                &sim.nl,
                &sim.scene.pairs,
                &walls,
                sim.dt,
                &mut ws,
            );
        });
        if k == 0 {
            r.forces_ns = Some(ns);
        } else {
            r.pairs_only_ns = Some(ns);
        }
    }
    let mut c = (0, 0);
    r.distance_checks_ns = Some(per_particle(&mut || {
        let (a, b) = touching_pairs(&sim);
        c = (c.0 + a, c.1 + b);
    }));
    r.contacts = Some(c.0 / reps);
    r.cross_block_contacts = Some(c.1 / reps);
    r.full_step_ns = Some(per_particle(&mut || sim.step()));
    let mut vm = 0.0;
    r.kick_drift_ns = Some(per_particle(&mut || {
        vm += crate::integrate::kick_drift(&mut sim.p, 0.0, [0.0; 3], true);
    }));
    std::hint::black_box(vm);
    // as a run advances: fused kicks, the stage timers
    let per = |d: Duration| d.as_secs_f64() / reps as f64 / n * 1e9;
    sim.timers = Default::default();
    let builds = sim.nl.builds;
    let t = Instant::now();
    sim.advance(reps as u64);
    r.list_builds = Some(sim.nl.builds - builds);
    r.advance_ns = Some(t.elapsed().as_secs_f64() / reps as f64 / n * 1e9);
    r.advance_stages_ns = Some([
        per(sim.timers.forces),
        per(sim.timers.integrate),
        per(sim.timers.neighbor),
    ]);
    if let Some(threads) = o.threads {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| crate::error::invalid("threads", threads, &e.to_string()))?;
        sim.options.parallel = threads > 1;
        sim.timers = Default::default();
        let t0 = Instant::now();
        pool.install(|| sim.advance(reps as u64));
        r.threads_advance_ns = Some((
            threads,
            t0.elapsed().as_secs_f64() / reps as f64 / n * 1e9,
            [
                per(sim.timers.forces),
                per(sim.timers.integrate),
                per(sim.timers.neighbor),
            ],
        ));
    }
    Ok(r)
}

/// The touching pairs of the list, and those of them whose particles lie in
/// different blocks (their reactions go through the cross lists).
fn touching_pairs(sim: &crate::Simulation) -> (usize, usize) {
    let p = &sim.p;
    let nl = &sim.nl;
    let mut cnt = 0;
    let mut cross = 0;
    let block = crate::neighbor::BLOCK;
    for i in 0..p.len() {
        let xi = p.pos[i];
        let ri = p.radius[i];
        for &j in nl.neighbours(i) {
            let j = j as usize;
            let xj = p.pos[j];
            let d = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
            let rs = ri + p.radius[j];
            let touch = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rs * rs;
            cnt += touch as usize;
            cross += (touch && i / block != j / block) as usize;
        }
    }
    (cnt, cross)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_benchmark_holds_3872_particles() {
        let (_, p) = super::drum_case();
        assert_eq!(p.len(), 3872);
    }

    #[test]
    fn a_probe_times_every_stage_of_a_small_bed() {
        let o = super::ProbeOptions {
            z_max_m: Some(0.01),
            settle_steps: 50,
            reps: 2,
            ..Default::default()
        };
        let r = super::probe(&o).unwrap();
        assert!(r.particles > 0 && r.particles < 3872);
        for ns in [r.forces_ns, r.pairs_only_ns, r.full_step_ns, r.advance_ns] {
            assert!(ns.is_some_and(|v| v > 0.0), "{r:?}");
        }
        let r = super::probe(&super::ProbeOptions {
            stage: super::ProbeStage::Rebuild,
            ..o
        })
        .unwrap();
        assert!(r.rebuild_us.is_some() && r.forces_ns.is_none());
    }
}
