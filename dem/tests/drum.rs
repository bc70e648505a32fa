//! Whole runs in the rotating drum (issue 3): the angle of repose rises
//! with friction, extreme scenes stay stable, the result does not depend on
//! the thread count, and a killed run resumes bit for bit.

use std::path::PathBuf;

use kiln_dem::{run, RunOptions, Scene, SimOptions, Simulation};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kiln-dem-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A small binary drum: 4.5 mm and 3 mm particles (fewer, with longer
/// contact times) so that each run takes seconds.
#[allow(clippy::too_many_arguments)]
fn drum(
    radius_mm: f64,
    length_mm: f64,
    omega_rpm: f64,
    rho_small: f64,
    mu: f64,
    steps_per_contact: f64,
    duration_s: f64,
    output: &str,
) -> Scene {
    let text = format!(
        r#"
[drum]
radius_mm = {radius_mm}
length_mm = {length_mm}
omega_rpm = {omega_rpm}
[[species]]
name = "small"
diameter_mm = 3.0
density_kg_m3 = {rho_small}
mu = {mu}
volume_share = 0.5
[[species]]
name = "large"
diameter_mm = 4.5
density_kg_m3 = 1300.0
mu = {mu}
volume_share = 0.5
[fill]
fill_fraction = 0.5
arrangement = "segregated"
settle_s = 0.25
[contact]
rolling_friction = 0.01
[time]
steps_per_contact = {steps_per_contact}
duration_s = {duration_s}
[output]
slices = 4
profiles_every_s = 0.1
{output}
"#
    );
    Scene::from_toml(&text, "test").unwrap()
}

fn quiet() -> impl FnMut(&kiln_dem::Progress) {
    |_| {}
}

#[test]
fn the_angle_of_repose_rises_with_friction() {
    let mut angles = vec![];
    for mu in [0.05, 0.4] {
        let text = format!(
            r#"
[drum]
radius_mm = 20.0
length_mm = 15.0
omega_rpm = 15.0
[[species]]
name = "beads"
diameter_mm = 3.0
density_kg_m3 = 1300.0
mu = {mu}
volume_share = 1.0
[fill]
fill_fraction = 0.5
arrangement = "unary"
settle_s = 0.3
[contact]
rolling_friction = 0.01
[time]
duration_s = 1.6
[output]
slices = 1
profiles_every_s = 0.4
angle = {{ slices = 1, every_s = 0.02, average_from_s = 0.8, average_s = 0.8 }}
"#
        );
        let sc = Scene::from_toml(&text, "test").unwrap();
        let dir = tmp(&format!("angle-{mu}"));
        run(sc, &dir, &RunOptions::default(), &mut quiet()).unwrap();
        let mean = std::fs::read_to_string(dir.join("angles_mean.csv")).unwrap();
        let row: Vec<f64> = mean
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        eprintln!("mu = {mu}: angle {:.1} +- {:.1} deg", row[1], row[2]);
        angles.push(row[1]);
    }
    assert!(
        angles[0] > 3.0 && angles[0] < 40.0,
        "mu = 0.05: {}",
        angles[0]
    );
    assert!(
        angles[1] > angles[0] + 8.0,
        "the angle rises with mu: {angles:?}"
    );
}

#[test]
fn extreme_scenes_stay_stable() {
    // (what, omega rpm, rho of the small species, mu, steps per contact)
    let cases = [
        ("rho/rho_l = 0.1", 15.0, 130.0, 0.2, 15.0),
        ("rho/rho_l = 4", 15.0, 5200.0, 0.2, 15.0),
        ("45 rpm", 45.0, 1066.0, 0.2, 15.0),
        ("centrifuging, Fr = 2", 300.0, 1066.0, 0.2, 15.0),
        ("mu = 0.05", 15.0, 1066.0, 0.05, 15.0),
        ("mu = 0.4", 15.0, 1066.0, 0.4, 15.0),
        ("dt = t_c / 10", 15.0, 1066.0, 0.2, 10.0),
    ];
    for (what, rpm, rho, mu, spc) in cases {
        let sc = drum(15.0, 20.0, rpm, rho, mu, spc, 0.3, "");
        let omega = sc.omega_rad_s;
        let mass: f64 = sc.species.iter().map(|s| s.count as f64 * s.mass_kg).sum();
        let dir = tmp(&format!(
            "extreme-{}",
            what.replace([' ', '/', '=', ','], "_")
        ));
        let s = run(sc, &dir, &RunOptions::default(), &mut quiet())
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(s.finished);
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
        let ke = j["kinetic_energy_j"].as_f64().unwrap();
        // Bounded by the drum's rim speed and a fall across the drum.
        let bound = 2.0 * (0.5 * mass * (omega * 0.015).powi(2) + mass * 9.81 * 0.03);
        assert!(
            ke.is_finite() && ke < bound,
            "{what}: kinetic energy {ke} J > {bound} J"
        );
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let state = |threads: usize, parallel: bool| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (scene, p) = kiln_dem::bench::drum_case();
        let opts = SimOptions {
            parallel,
            ..Default::default()
        };
        pool.install(|| {
            let mut sim = Simulation::from_particles(scene, p, 0, opts);
            for _ in 0..600 {
                sim.step();
            }
            assert!(kiln_dem::neighbor::NeighborList::blocks(sim.p.len()) > 2);
            (sim.p.pos, sim.p.vel, sim.p.omega, sim.p.tag)
        })
    };
    let serial = state(1, false);
    for threads in [1, 2, 3] {
        let s = state(threads, true);
        assert!(s == serial, "{threads} threads differ from the serial run");
    }
}

/// The team time loop (one `advance(n)` on several threads, through
/// rebuilds of the list) against the serial loop, energy book included.
#[test]
fn the_team_time_loop_equals_the_serial_one_bit_for_bit() {
    let state = |threads: usize, parallel: bool| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (scene, p) = kiln_dem::bench::drum_case();
        let opts = SimOptions {
            parallel,
            track_energy: true,
            ..Default::default()
        };
        pool.install(|| {
            let mut sim = Simulation::from_particles(scene, p, 0, opts);
            let builds = sim.nl.builds;
            sim.advance(2500);
            assert!(sim.nl.builds > builds, "the list was rebuilt on the way");
            sim.advance(1);
            (
                sim.p.pos,
                sim.p.vel,
                sim.p.omega,
                sim.p.tag,
                sim.energy.dissipated_j,
                sim.energy.wall_work_j,
                sim.step,
            )
        })
    };
    let serial = state(1, false);
    assert!(serial.4 > 0.0, "energy is booked");
    for threads in [2, 3] {
        let s = state(threads, true);
        assert!(s == serial, "{threads} threads differ from the serial run");
    }
}

/// The team time loop on a settled bed, where many contacts cross from one
/// block to another (so that the finish stage waits for the blocks of the
/// thread before, and its threads after the first go through their blocks
/// from the last back), against the serial loop on 1 to 4 threads.
#[test]
fn the_team_time_loop_on_a_settled_bed_equals_the_serial_one_bit_for_bit() {
    let (scene, p) = kiln_dem::bench::drum_case();
    let serial_opts = SimOptions {
        parallel: false,
        track_energy: true,
        ..Default::default()
    };
    let mut bed = Simulation::from_particles(scene, p, 0, serial_opts);
    bed.advance(12_000);
    // contacts across blocks, and blocks whose list reaches into the next
    let block = kiln_dem::neighbor::BLOCK;
    let mut across = 0;
    for i in 0..bed.p.len() {
        for &j in bed.nl.neighbours(i) {
            let j = j as usize;
            let d: f64 = (0..3)
                .map(|k| (bed.p.pos[j][k] - bed.p.pos[i][k]).powi(2))
                .sum();
            let r = bed.p.radius[i] + bed.p.radius[j];
            across += (d < r * r && i / block != j / block) as usize;
        }
    }
    assert!(across > 100, "{across} contacts across blocks");
    // the state after 400 more steps on `threads` (0: the serial loop)
    let state = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
            .unwrap();
        let mut sim = bed.clone();
        sim.options.parallel = threads > 0;
        pool.install(|| {
            sim.advance(400);
            (
                sim.p.pos,
                sim.p.vel,
                sim.p.omega,
                sim.p.ft,
                sim.p.tag,
                sim.energy.dissipated_j,
                sim.energy.wall_work_j,
            )
        })
    };
    let serial = state(0);
    for threads in [1, 2, 3, 4] {
        assert!(
            state(threads) == serial,
            "{threads} threads differ from the serial run"
        );
    }
}

/// A panic on one thread of the team (here the species check) reaches the
/// caller instead of leaving the others waiting at a barrier.
#[test]
fn a_panic_in_the_team_time_loop_reaches_the_caller() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let (scene, p) = kiln_dem::bench::drum_case();
    let mut sim = Simulation::from_particles(scene, p, 0, SimOptions::default());
    sim.p.species[7] = 200;
    let r =
        pool.install(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| sim.advance(10))));
    assert!(r.is_err(), "the bad species is caught");
}

/// The measurement files of two run folders are the same bytes.
fn assert_same_outputs(a: &std::path::Path, b: &std::path::Path, after: &str) {
    for f in [
        "profiles.csv",
        "energy.csv",
        "tracks.dump",
        "angles.csv",
        "angles_mean.csv",
    ] {
        let x = std::fs::read(a.join(f)).unwrap();
        let y = std::fs::read(b.join(f)).unwrap();
        assert!(x == y, "{f} differs after {after}");
    }
}

#[test]
fn a_killed_run_resumes_bit_for_bit() {
    // (the angle window spans the kill: its sums go through the checkpoint)
    let out = "energy_every_s = 0.05\ncheckpoint_every_s = 0.1\ntracks = { every_s = 0.05, from_revolutions = 0.0 }\n\
               angle = { slices = 4, every_s = 0.01, average_from_s = 0.05, average_s = 0.3 }";
    let sc = drum(15.0, 20.0, 15.0, 1066.0, 0.2, 15.0, 0.35, out);
    let whole = tmp("whole");
    run(sc.clone(), &whole, &RunOptions::default(), &mut quiet()).unwrap();
    let part = tmp("part");
    // Killed between the second and third checkpoints.
    let settle = (sc.file.fill.settle_s / sc.dt_s).round() as u64;
    let kill = settle + (0.25 / sc.dt_s) as u64;
    let stopped = run(
        sc.clone(),
        &part,
        &RunOptions {
            stop_after_steps: Some(kill),
            ..Default::default()
        },
        &mut quiet(),
    )
    .unwrap();
    assert!(!stopped.finished);
    assert!(
        !part.join("profiles.csv").exists(),
        "no final file before the end"
    );
    assert_eq!(
        (stopped.segments, stopped.total_wall_s),
        (1, stopped.wall_s)
    );
    let resumed = run(
        sc,
        &part,
        &RunOptions {
            resume: true,
            ..Default::default()
        },
        &mut quiet(),
    )
    .unwrap();
    assert_same_outputs(&whole, &part, "resuming");
    // Regression (issue 4, the paper scene's run resumed three times): the
    // wall time of a resumed run counts the steps of the processes before
    // it, up to the checkpoint it resumed from (the savings of `kiln run`
    // divide it by the simulated time), not only the last process's.
    assert_eq!(resumed.segments, 2);
    assert!(
        resumed.total_wall_s > resumed.wall_s
            && resumed.total_wall_s <= resumed.wall_s + stopped.wall_s,
        "total {} s, this process {} s, the killed one {} s",
        resumed.total_wall_s,
        resumed.wall_s,
        stopped.wall_s
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(part.join("run.json")).unwrap()).unwrap();
    assert_eq!(j["wall_s"].as_f64(), Some(resumed.total_wall_s));
    assert_eq!(j["segment_wall_s"].as_f64(), Some(resumed.wall_s));
    assert_eq!(j["segments"].as_u64(), Some(2));
}

/// A finished run continued to a longer duration (`--resume` with a longer
/// `--duration-s`, as LAMMPS's `read_restart` then `run`) writes what the
/// longer run writes from the start, bit for bit: the 20 s realisations of
/// the paper's scene are carried to 50 s without running 20 s again.
#[test]
fn a_finished_run_extends_to_a_longer_duration_bit_for_bit() {
    let out = "energy_every_s = 0.05\ncheckpoint_every_s = 0.1\ntracks = { every_s = 0.05, from_revolutions = 0.0 }\n\
               angle = { slices = 4, every_s = 0.01, average_from_s = 0.05, average_s = 0.3 }";
    let long = drum(15.0, 20.0, 15.0, 1066.0, 0.2, 15.0, 0.45, out);
    let short = drum(15.0, 20.0, 15.0, 1066.0, 0.2, 15.0, 0.25, out);
    let whole = tmp("ext-whole");
    run(long.clone(), &whole, &RunOptions::default(), &mut quiet()).unwrap();
    let ext = tmp("ext-part");
    run(short.clone(), &ext, &RunOptions::default(), &mut quiet()).unwrap();
    let resume = RunOptions {
        resume: true,
        ..Default::default()
    };
    let extended = run(long, &ext, &resume, &mut quiet()).unwrap();
    assert!(extended.finished && extended.segments == 2);
    assert_same_outputs(&whole, &ext, "extending the run");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ext.join("run.json")).unwrap()).unwrap();
    assert_eq!(j["duration_s"].as_f64(), Some(0.45));

    // cut below the checkpoint it would continue from: a clear error
    let e = run(
        drum(15.0, 20.0, 15.0, 1066.0, 0.2, 15.0, 0.15, out),
        &ext,
        &resume,
        &mut quiet(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("time.duration_s") && e.contains("0.15") && e.contains("at least 0.4"),
        "{e}"
    );
    // anything else changed: still refused
    let e = run(
        drum(15.0, 20.0, 15.0, 1066.0, 0.3, 15.0, 0.45, out),
        &ext,
        &resume,
        &mut quiet(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("only time.duration_s may change"), "{e}");
}

#[test]
fn a_particle_leaving_the_drum_stops_the_run_with_a_clear_error() {
    let sc = drum(15.0, 20.0, 15.0, 1066.0, 0.2, 15.0, 0.1, "");
    let mut sim = Simulation::new(sc, SimOptions::default()).unwrap();
    sim.step();
    assert!(sim.check().is_ok());
    let tag = sim.p.tag[3];
    sim.p.pos[3] = [0.5, 0.0, 0.01];
    let e = sim.check().unwrap_err().to_string();
    assert!(
        e.contains(&format!("particle {tag}")) && e.contains("outside the drum"),
        "{e}"
    );
    sim.p.pos[3] = [0.0, f64::NAN, 0.01];
    assert!(sim.check().unwrap_err().to_string().contains("NaN"));
}

#[test]
fn advance_n_equals_n_steps_bit_for_bit() {
    let run = |fused: bool| {
        let (scene, p) = kiln_dem::bench::drum_case();
        let mut sim = Simulation::from_particles(scene, p, 0, SimOptions::default());
        if fused {
            sim.advance(300);
        } else {
            for _ in 0..300 {
                sim.step();
            }
        }
        (sim.p.pos, sim.p.vel, sim.p.omega)
    };
    assert!(run(true) == run(false));
}

/// Issue 21, item 9: a run killed while it renamed its finished streams
/// (some final, some still `.part`, no run.json) resumes to the
/// uninterrupted run's bytes; a run whose DEM finished (killed during the
/// post-processing) resumes to nothing to redo; no temporary file is left.
#[test]
fn a_run_killed_while_it_renames_its_files_resumes() {
    let out = "energy_every_s = 0.05\ncheckpoint_every_s = 0.1\ntracks = { every_s = 0.05, from_revolutions = 0.0 }";
    let sc = drum(15.0, 20.0, 15.0, 1066.0, 0.2, 15.0, 0.25, out);
    let whole = tmp("renames-whole");
    run(sc.clone(), &whole, &RunOptions::default(), &mut quiet()).unwrap();
    // the streams in the order the recorder renames them (by name)
    let files = ["energy.csv", "profiles.csv", "tracks.dump"];
    let resume = RunOptions {
        resume: true,
        ..Default::default()
    };
    // a kill after each rename: the first k streams final, the others
    // still .part, no run.json yet
    let mut part = PathBuf::new();
    for k in 0..=files.len() {
        part = tmp(&format!("renames-part-{k}"));
        std::fs::create_dir_all(&part).unwrap();
        for e in std::fs::read_dir(&whole).unwrap().flatten() {
            if e.file_type().unwrap().is_file() {
                std::fs::copy(e.path(), part.join(e.file_name())).unwrap();
            }
        }
        std::fs::remove_file(part.join("run.json")).unwrap();
        for f in &files[k..] {
            std::fs::rename(part.join(f), part.join(format!("{f}.part"))).unwrap();
        }
        std::fs::write(part.join("checkpoint.ckpt.999999.tmp"), b"half").unwrap();
        let r = run(sc.clone(), &part, &resume, &mut quiet()).unwrap();
        assert!(r.finished && r.steps > 0);
        for f in files {
            let a = std::fs::read(whole.join(f)).unwrap();
            let b = std::fs::read(part.join(f)).unwrap();
            assert!(
                a == b,
                "{f} differs after resuming a kill after {k} renames"
            );
        }
        let left: Vec<String> = std::fs::read_dir(&part)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().to_string())
            .filter(|n| n.ends_with(".tmp") || n.ends_with(".part") || n == ".kiln.lock")
            .collect();
        assert!(left.is_empty(), "left behind after {k} renames: {left:?}");
    }
    // finished: resuming again has nothing to redo and changes nothing
    let again = run(sc, &part, &resume, &mut quiet()).unwrap();
    assert!(again.finished && again.steps == 0, "{again:?}");
    for f in files {
        assert!(std::fs::read(whole.join(f)).unwrap() == std::fs::read(part.join(f)).unwrap());
    }
}

/// Issue 21, item 3: a bed settled in another drum with the same particle
/// counts started inside the walls and ran without a word.
#[test]
fn a_bed_settled_in_another_drum_is_refused() {
    let species = |r: f64, l: f64| {
        format!(
            "[drum]\nradius_mm = {r}\nlength_mm = {l}\nomega_rpm = 15.0\n\
             [[species]]\nname = \"small\"\ndiameter_mm = 3.0\ndensity_kg_m3 = 1300.0\nmu = 0.2\ncount = 100\n\
             [[species]]\nname = \"large\"\ndiameter_mm = 4.0\ndensity_kg_m3 = 1300.0\nmu = 0.2\ncount = 50\n\
             [fill]\narrangement = \"segregated\"\nsettle_s = 0.2\n[time]\nsteps_per_contact = 15.0\nduration_s = 0.05\n\
             [output]\nslices = 2\nprofiles_every_s = 0.05\n"
        )
    };
    let scene = |r, l| Scene::from_toml(&species(r, l), "test").unwrap();
    let first = tmp("settled-15");
    run(
        scene(15.0, 20.0),
        &first,
        &RunOptions::default(),
        &mut quiet(),
    )
    .unwrap();
    let settled = first.join("settled.ckpt");
    // the same drum: accepted
    let same = tmp("settled-same");
    let opts = RunOptions {
        settled: Some(settled.clone()),
        ..Default::default()
    };
    run(scene(15.0, 20.0), &same, &opts, &mut quiet()).unwrap();
    for (r, l) in [(12.0, 20.0), (15.0, 14.0)] {
        let other = tmp(&format!("settled-{r}-{l}"));
        let e = run(scene(r, l), &other, &opts, &mut quiet())
            .unwrap_err()
            .to_string();
        assert!(e.contains("does not fit this scene's drum"), "{r} {l}: {e}");
    }
}
