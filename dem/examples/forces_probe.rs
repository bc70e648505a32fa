//! Probe: time of the force stage alone on the drum benchmark after 20,000 steps (a looser bed than the benchmark measures),
//! repeated on the same state (hot caches).
use std::time::Instant;
fn main() {
    let (mut scene, mut p) = kiln_dem::bench::drum_case();
    // KILN_PROBE_SCENE: a scene file instead of the benchmark (its bed from
    // KILN_PROBE_STATE, e.g. the settled.ckpt of a `kiln dem` run of it)
    if let Ok(f) = std::env::var("KILN_PROBE_SCENE") {
        scene = kiln_dem::scene::Scene::read(std::path::Path::new(&f)).unwrap();
        // KILN_PROBE_MU_R: override the rolling resistance coefficient
        if let Some(mu_r) = std::env::var("KILN_PROBE_MU_R")
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
        {
            scene.file.contact.rolling_friction = mu_r;
            scene = kiln_dem::scene::Scene::from_file(scene.file.clone()).unwrap();
        }
    }
    // KILN_PROBE_ZMAX: keep only the particles below this z (m), a smaller working set.
    if let Some(zmax) = std::env::var("KILN_PROBE_ZMAX")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
    {
        let mut q = kiln_dem::state::Particles::default();
        for i in 0..p.len() {
            if p.pos[i][2] < zmax {
                q.push(p.pos[i], p.radius[i], p.mass(i), p.species[i]);
            }
        }
        p = q;
    }
    println!("{} particles", p.len());
    // KILN_PROBE_SKIN: the Verlet skin in m (default: the simulation's)
    let opts = kiln_dem::SimOptions {
        parallel: false,
        // KILN_PROBE_ENERGY=1: track the energy book (as `kiln dem` does)
        track_energy: std::env::var("KILN_PROBE_ENERGY").is_ok_and(|v| v == "1"),
        skin_m: std::env::var("KILN_PROBE_SKIN")
            .ok()
            .and_then(|v| v.parse().ok()),
    };
    // KILN_PROBE_STATE: a checkpoint of the settled state, written on the
    // first run and read on later ones (so that callgrind sees only the
    // measured loops: `KILN_PROBE_REPS=100 valgrind --tool=callgrind ...`).
    let state = std::env::var("KILN_PROBE_STATE").ok();
    let mut sim = match state
        .as_deref()
        .and_then(|f| kiln_dem::checkpoint::Checkpoint::read(std::path::Path::new(f)).ok())
    {
        Some(c) => kiln_dem::Simulation::with_state(scene, c.particles, c.step, opts),
        None => {
            let mut sim = kiln_dem::Simulation::from_particles(scene, p, 0, opts);
            // KILN_PROBE_SETTLE: steps before the measurements (default
            // 20,000; the benchmark's 50,000 give its denser bed)
            let settle: u64 = std::env::var("KILN_PROBE_SETTLE")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(20000);
            sim.advance(settle);
            if let Some(f) = &state {
                kiln_dem::checkpoint::Checkpoint {
                    scene_hash: String::new(),
                    step: sim.step,
                    particles: sim.p.clone(),
                    energy: Default::default(),
                    recorder: String::new(),
                }
                .write(std::path::Path::new(f))
                .unwrap();
            }
            sim
        }
    };
    sim.nl.rebuild(&mut sim.p);
    let n = sim.p.len() as f64;
    // KILN_PROBE_REBUILD=1: only time the list's rebuild (sort and list)
    if std::env::var("KILN_PROBE_REBUILD").is_ok_and(|v| v == "1") {
        let reps = 200;
        let t = Instant::now();
        for _ in 0..reps {
            sim.nl.rebuild(&mut sim.p);
        }
        println!(
            "rebuild: {:.1} us ({:.1} ns per particle, {:.2} listed pairs per particle)",
            t.elapsed().as_secs_f64() / reps as f64 * 1e6,
            t.elapsed().as_secs_f64() / reps as f64 / n * 1e9,
            sim.nl.pairs() as f64 / n
        );
        return;
    }
    let mut ws = kiln_dem::forces::ForceWorkspace::default();
    let reps: usize = std::env::var("KILN_PROBE_REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    // KILN_PROBE_ADVANCE_ONLY=1: only one advance(reps), as a run does
    // (under callgrind, `--toggle-collect='*Simulation::advance*'` then
    // counts the time loop alone).
    if std::env::var("KILN_PROBE_ADVANCE_ONLY").is_ok_and(|v| v == "1") {
        let t = Instant::now();
        sim.advance(reps as u64);
        println!(
            "advance: {:.1} ns per particle-step",
            t.elapsed().as_secs_f64() / reps as f64 / n * 1e9
        );
        return;
    }
    // ns per particle of `reps` calls of `f`
    let per_particle = |f: &mut dyn FnMut()| {
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        t.elapsed().as_secs_f64() / reps as f64 / n * 1e9
    };
    let mut w2 = sim.walls;
    w2.enabled = false;
    for (label, walls) in [("forces", sim.walls), ("pairs only", w2)] {
        let ns = per_particle(&mut || {
            kiln_dem::forces::compute::<false>(
                &mut sim.p,
                &sim.nl,
                &sim.scene.pairs,
                &walls,
                sim.dt,
                &mut ws,
            );
        });
        println!("{label} (with the rows' pack), hot: {ns:.1} ns per particle");
    }
    let mut c = (0, 0);
    let ns = per_particle(&mut || {
        let (a, b) = phase1(&sim);
        c = (c.0 + a, c.1 + b);
    });
    println!(
        "distance checks only: {ns:.1} ns per particle ({} contacts, {} of them across blocks)",
        c.0 / reps,
        c.1 / reps
    );
    let ns = per_particle(&mut || sim.step());
    println!("full step: {ns:.1} ns per particle");
    let mut vm = 0.0;
    let ns = per_particle(&mut || {
        vm += kiln_dem::integrate::kick_drift(&mut sim.p, 0.0, [0.0; 3], true);
    });
    println!("kick-drift pass with its pack and unpack of the rows (dt = 0): {ns:.1} ns per particle ({vm:.1e})");
    // as a run advances: fused kicks, the stage timers
    sim.timers = Default::default();
    let builds = sim.nl.builds;
    let t = Instant::now();
    sim.advance(reps as u64);
    println!("{} list builds in {reps} steps", sim.nl.builds - builds);
    let per = |d: std::time::Duration| d.as_secs_f64() / reps as f64 / n * 1e9;
    println!(
        "advance: {:.1} ns per particle-step (forces {:.1}, integrate {:.1}, neighbour {:.1})",
        t.elapsed().as_secs_f64() / reps as f64 / n * 1e9,
        per(sim.timers.forces),
        per(sim.timers.integrate),
        per(sim.timers.neighbor)
    );
    // KILN_PROBE_THREADS: advance() again on a pool of this many threads.
    if let Some(t) = std::env::var("KILN_PROBE_THREADS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
    {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap();
        sim.options.parallel = t > 1;
        sim.timers = Default::default();
        let t0 = Instant::now();
        pool.install(|| sim.advance(reps as u64));
        println!(
            "advance on {t} threads: {:.1} ns per particle-step (forces {:.1}, integrate {:.1}, neighbour {:.1})",
            t0.elapsed().as_secs_f64() / reps as f64 / n * 1e9,
            per(sim.timers.forces),
            per(sim.timers.integrate),
            per(sim.timers.neighbor)
        );
    }
}

/// The touching pairs of the list, and those of them whose particles lie in
/// different blocks (their reactions go through the cross lists).
fn phase1(sim: &kiln_dem::Simulation) -> (usize, usize) {
    let p = &sim.p;
    let nl = &sim.nl;
    let mut cnt = 0;
    let mut cross = 0;
    let block = kiln_dem::neighbor::BLOCK;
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
