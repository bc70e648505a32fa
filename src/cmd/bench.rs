//! `kiln bench pde`: time to a given accuracy on the constant-D benchmark
//! (the measure of SciPy's baseline: L2 error at the cell centres at t = 50 s),
//! cell-steps per second, and a nonlinear case with drift.

use std::time::Instant;

use kiln_pde::convergence::{Benchmark, Reference};
use kiln_pde::{Model, Scheme, Solver, SolverOptions};

use crate::error::CmdResult;

/// Flags of `kiln bench pde`.
#[derive(Debug, clap::Args)]
pub struct PdeArgs {
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The L2 error (cm^1/2) to reach at t = 50 s.
    #[arg(long, default_value_t = 1e-5)]
    pub target_l2: f64,
}

/// Best wall time of `f` over repeats lasting at least `min_s` in total.
pub fn best_time(min_s: f64, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    let start = Instant::now();
    let mut n = 0;
    while n < 3 || (start.elapsed().as_secs_f64() < min_s && n < 100_000) {
        let t0 = Instant::now();
        f();
        best = best.min(t0.elapsed().as_secs_f64());
        n += 1;
    }
    best
}

/// One configuration that reached the target.
#[derive(Debug, Clone)]
pub struct Found {
    /// Best wall time of one solve to t = 50 s.
    pub wall_s: f64,
    /// Cells.
    pub cells: usize,
    /// The settings, in words.
    pub config: String,
    /// L2 error at the cell centres at t = 50 s.
    pub l2: f64,
    /// Accepted steps.
    pub steps: usize,
}

impl Found {
    fn json(&self) -> String {
        format!(
            "{{\"wall_s\":{:e},\"cells\":{},\"config\":\"{}\",\"l2_t50\":{:e},\"steps\":{}}}",
            self.wall_s, self.cells, self.config, self.l2, self.steps
        )
    }
}

/// The ladders of solver settings the search runs: adaptive TR-BDF2, BDF
/// and NDF over tolerances, and TR-BDF2 on geometrically graded fixed steps
/// (first step, growth factor, largest step), each with one damped start step.
pub fn ladder() -> Vec<(String, SolverOptions)> {
    let mut v = vec![];
    for scheme in [Scheme::TrBdf2, Scheme::Bdf, Scheme::Ndf] {
        for tol in [1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6, 5e-7, 2e-7, 1e-7] {
            v.push((
                format!("{} adaptive rtol=atol={tol:e}", scheme.name()),
                SolverOptions {
                    scheme,
                    rtol: tol,
                    atol: tol,
                    ..Default::default()
                },
            ));
        }
    }
    for h0 in [0.03, 0.1, 0.2, 0.3] {
        for r in [1.5, 2.0, 3.0, 4.0] {
            for hmax in [0.5, 1.0, 1.5, 1.75, 2.0, 2.5, 3.0] {
                for damped in [1, 2] {
                    v.push((
                        format!("TR-BDF2 graded dt0={h0} s growth={r} dt_max={hmax} s, {damped} damped start steps"),
                        SolverOptions {
                            scheme: Scheme::TrBdf2,
                            dt_fixed_s: Some(h0),
                            dt_growth: r,
                            dt_max_s: Some(hmax),
                            rannacher_steps: damped,
                            ..Default::default()
                        },
                    ));
                }
            }
        }
    }
    v
}

/// The fastest configuration of [`ladder`] on any of `cells` reaching L2 < target at t = 50 s.
pub fn fastest(
    b: &Benchmark,
    model: &Model,
    cells: &[usize],
    target: f64,
) -> Result<Option<Found>, crate::error::CmdError> {
    // Accuracy of every configuration first (one solve each), then wall
    // times of the cheapest-looking ones (fewest cell-steps), then the
    // winner re-timed longer.
    let mut passing: Vec<(usize, usize, String, SolverOptions, f64, usize)> = vec![];
    for &n in cells {
        for (name, opts) in ladder() {
            let run = b.run("bench", opts, n, Reference::CellCentres, 1)?;
            if run.l2[1] < target {
                passing.push((n * run.steps, n, name, opts, run.l2[1], run.steps));
            }
        }
    }
    passing.sort_by_key(|p| p.0);
    let times = b.times_s;
    let mut best: Option<(Found, SolverOptions)> = None;
    for (_, n, name, opts, l2, steps) in passing.into_iter().take(12) {
        let mut s = Solver::new(model, n, opts)?;
        let w = best_time(0.05, || {
            s.run(&times, &mut |_, _| {}).unwrap();
        });
        if best.as_ref().is_none_or(|x| w < x.0.wall_s) {
            best = Some((
                Found {
                    wall_s: w,
                    cells: n,
                    config: name,
                    l2,
                    steps,
                },
                opts,
            ));
        }
    }
    let Some((mut f, opts)) = best else {
        return Ok(None);
    };
    let mut s = Solver::new(model, f.cells, opts)?;
    f.wall_s = best_time(0.5, || {
        s.run(&times, &mut |_, _| {}).unwrap();
    });
    let best = Some(f);
    Ok(best)
}

/// One run of the nonlinear cases' ladder.
struct NlRun {
    /// The scheme and its step-size settings, in words.
    label: String,
    /// rtol = atol (for the graded fixed steps: of the Newton stop only).
    tol: f64,
    /// Best wall time of one solve to t = 50 s.
    wall_s: f64,
    /// Max deviation at t = 50 s from the tight reference.
    dev: f64,
    stats: kiln_pde::Stats,
}

/// Runs `kiln bench pde`.
pub fn pde(a: &PdeArgs) -> CmdResult {
    let b = Benchmark::default();
    let model = Model::paper(b.length_m, b.d_m2_s);
    // 1. Fastest configuration reaching the target, searched over ladders of
    //    adaptive tolerances and graded fixed-step schedules: on SciPy's grid
    //    (N = 400) and over a ladder of grids.
    let same = fastest(&b, &model, &[400], a.target_l2)?;
    let any = fastest(&b, &model, &[200, 250, 300, 350, 400, 500], a.target_l2)?;
    let (Some(same), Some(any)) = (same, any) else {
        return Err(crate::error::failed(anyhow::anyhow!(
            "no configuration of the ladders reached L2 < {:e}",
            a.target_l2
        )));
    };

    // 2. Cell-steps per second, fixed steps, linear and nonlinear.
    let cells = 10_000;
    let steps = 200;
    let rate = |m: &Model| -> Result<f64, crate::error::CmdError> {
        let opts = SolverOptions {
            scheme: Scheme::TrBdf2,
            dt_fixed_s: Some(0.05),
            ..Default::default()
        };
        let mut s = Solver::new(m, cells, opts)?;
        let t_end = [0.05 * steps as f64];
        let w = best_time(0.3, || {
            s.run(&t_end, &mut |_, _| {}).unwrap();
        });
        Ok((cells * steps) as f64 / w)
    };
    let lin_rate = rate(&model)?;
    // The SciPy baseline's nonlinear cases, "driftsat", "a100" and "a100sat".
    let cases = b.nonlinear_cases();
    let a100 = &cases[1].1;
    let nl_rate = rate(a100)?;
    // 3. The nonlinear cases to t = 50 s on N = 400 (SciPy's grid), over a
    //    tolerance ladder, with the deviation from a tight-tolerance
    //    reference on the same grid (the accuracy each run buys).
    let times = [0.1, 1.0, 10.0, 50.0];
    let mut nl = vec![];
    for (name, m) in &cases {
        // the reference: the fourth-order scheme at a tight tolerance
        let reference = Benchmark::nonlinear_reference(m, 400, &times)?;
        let dev50 = |sol: &kiln_pde::Solution| Benchmark::deviation_at_end(sol, &reference);
        let mut ladder = vec![];
        // (a) adaptive step size over tolerances
        for (scheme, damp, tol) in [
            (Scheme::TrBdf2, None),
            (Scheme::Sdirk4, None),
            (Scheme::Esdirk4, None),
            (Scheme::Rodas4p, None),
            (Scheme::Bdf, None),
            (Scheme::Bdf, Some(0.01)),
            (Scheme::Bdf, Some(0.05)),
            (Scheme::Ndf, None),
            (Scheme::Ndf, Some(0.01)),
            (Scheme::Ndf, Some(0.05)),
        ]
        .into_iter()
        .flat_map(|(s, d)| [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10].map(|t| (s, d, t)))
        {
            let opts = SolverOptions {
                scheme,
                rtol: tol,
                atol: tol,
                damped_start_s: damp,
                ..Default::default()
            };
            let mut s = Solver::new(m, 400, opts)?;
            let sol = s.solve(&times)?;
            let w = best_time(0.2, || {
                s.run(&times, &mut |_, _| {}).unwrap();
            });
            let label = format!(
                "{}{}",
                scheme.name(),
                damp.map(|d| format!(" damped start {d} s"))
                    .unwrap_or_default()
            );
            ladder.push(NlRun {
                label,
                tol,
                wall_s: w,
                dev: dev50(&sol),
                stats: sol.stats,
            });
        }
        // (b) graded fixed steps (no error control: the schedule is a
        //     setting the search picks, as the tolerance is above), each
        //     solved once; only the runs on the front of (Newton
        //     iterations, deviation) are timed
        let mut graded = vec![];
        for scheme in [
            Scheme::TrBdf2,
            Scheme::Sdirk4,
            Scheme::Esdirk4,
            Scheme::Rodas4p,
        ] {
            for h0 in [0.003, 0.01, 0.03, 0.1] {
                for r in [1.3, 1.6, 2.0, 3.0] {
                    for hmax in [0.5, 1.0, 2.0, 4.0] {
                        for damped in [1, 2] {
                            for tol in [1e-5, 1e-7, 1e-9] {
                                let opts = SolverOptions {
                                    scheme,
                                    dt_fixed_s: Some(h0),
                                    dt_growth: r,
                                    dt_max_s: Some(hmax),
                                    rannacher_steps: damped,
                                    rtol: tol,
                                    atol: tol,
                                    ..Default::default()
                                };
                                let sol =
                                    Solver::new(m, 400, opts).and_then(|mut s| s.solve(&times))?;
                                let label = format!(
                                    "{} graded dt0={h0} s growth={r} dt_max={hmax} s, {damped} damped start steps, Newton",
                                    scheme.name()
                                );
                                graded.push((dev50(&sol), label, tol, opts, sol.stats));
                            }
                        }
                    }
                }
            }
        }
        graded.sort_by(|a, b| {
            (a.4.newton_iterations.cmp(&b.4.newton_iterations)).then(a.0.total_cmp(&b.0))
        });
        let mut best_dev = f64::INFINITY;
        for (dev, label, tol, opts, stats) in graded {
            if dev >= best_dev {
                continue;
            }
            best_dev = dev;
            let mut s = Solver::new(m, 400, opts)?;
            let w = best_time(0.2, || {
                s.run(&times, &mut |_, _| {}).unwrap();
            });
            ladder.push(NlRun {
                label,
                tol,
                wall_s: w,
                dev,
                stats,
            });
        }
        nl.push((name, ladder, reference.profiles[3].clone()));
    }
    if a.json {
        let nl_json: Vec<String> = nl
            .iter()
            .map(|(n, ladder, r50)| {
                let runs: Vec<String> = ladder
                    .iter()
                    .map(|r| format!("{{\"scheme\":\"{}\",\"tol\":{:e},\"wall_s\":{:e},\"max_dev_t50\":{:e},\"steps\":{},\"newton_iterations\":{},\"c_min\":{:e},\"c_max\":{:e}}}", r.label, r.tol, r.wall_s, r.dev, r.stats.steps, r.stats.newton_iterations, r.stats.c_min, r.stats.c_max))
                    .collect();
                let r: Vec<String> = r50.iter().map(|x| format!("{x:e}")).collect();
                format!("{{\"case\":\"{n}\",\"cells\":400,\"runs\":[{}],\"reference_t50\":[{}]}}", runs.join(","), r.join(","))
            })
            .collect();
        println!(
            "{{\"target_l2_t50\":{},\"same_grid\":{},\"any_grid\":{},\"cell_steps_per_s_linear\":{lin_rate:e},\"cell_steps_per_s_nonlinear_a100\":{nl_rate:e},\"nonlinear\":[{}]}}",
            a.target_l2,
            same.json(),
            any.json(),
            nl_json.join(",")
        );
    } else {
        println!(
            "constant-D benchmark, L2 error at the cell centres at t = 50 s below {:e}:",
            a.target_l2
        );
        for (what, f) in [
            ("on SciPy's grid", &same),
            ("on any grid of the ladder", &any),
        ] {
            println!(
                "  fastest {what}: N = {}, {}: {:.1} us ({} steps, L2 = {:.2e})",
                f.cells,
                f.config,
                f.wall_s * 1e6,
                f.steps,
                f.l2
            );
        }
        println!("cell-steps per second (TR-BDF2, fixed dt, N = {cells}): linear {lin_rate:.3e}, nonlinear D(C) {nl_rate:.3e}");
        for (n, ladder, _) in &nl {
            println!(
                "  {n}, N = 400, to t = 50 s (max deviation at t = 50 s from SDIRK4 at rtol = atol = 1e-11):"
            );
            for r in ladder {
                println!(
                    "    {} rtol = atol = {:e}: {:.3} ms, deviation {:.1e}, {} steps, {} Newton iterations, C in [{:.1e}, 1 + {:.1e}]",
                    r.label,
                    r.tol,
                    r.wall_s * 1e3,
                    r.dev,
                    r.stats.steps,
                    r.stats.newton_iterations,
                    r.stats.c_min,
                    r.stats.c_max - 1.0
                );
            }
        }
    }
    Ok(())
}

/// Flags of `kiln bench dem`.
#[derive(Debug, clap::Args)]
pub struct DemArgs {
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Settling steps before the measured runs (the drum turns from step 0).
    #[arg(long, default_value_t = 50_000)]
    pub settle_steps: u64,
    /// Steps of each of the three measured runs (the best counts), at least 1.
    #[arg(long, default_value_t = 10_000, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: u64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// `kiln bench dem`: the drum benchmark of issue 4 (the same case as
/// shared/peers/lammps/in.drum_lammps), particle-steps per second.
pub fn dem(a: &DemArgs) -> CmdResult {
    use kiln_dem::measure::energy::energies;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()
        .map_err(|e| crate::error::input(format!("invalid `--threads` = {}: {e}", a.threads)))?;
    let threads = pool.current_num_threads();
    let (scene, p) = kiln_dem::bench::drum_case();
    let n = p.len();
    let opts = kiln_dem::SimOptions {
        parallel: threads > 1,
        ..Default::default()
    };
    let mut sim = pool.install(|| kiln_dem::Simulation::from_particles(scene, p, 0, opts));
    let t0 = Instant::now();
    pool.install(|| sim.advance(a.settle_steps));
    let settle_wall = t0.elapsed().as_secs_f64();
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
        pool.install(|| sim.advance(a.steps));
        best = best.min(t.elapsed().as_secs_f64());
    }
    let rate = n as f64 * a.steps as f64 / best;
    let tm = sim.timers;
    let share = |x: std::time::Duration, y: std::time::Duration| (x - y).as_secs_f64();
    let (fi, fn_, ff) = (
        share(tm.integrate, timers0.integrate),
        share(tm.neighbor, timers0.neighbor),
        share(tm.forces, timers0.forces),
    );
    let tot = fi + fn_ + ff;
    if a.json {
        println!(
            "{{\"particle_steps_per_s\":{rate:e},\"threads\":{threads},\"particles\":{n},\"steps\":{},\"settle_steps\":{},\"best_wall_s\":{best:e},\"settle_wall_s\":{settle_wall:e},\"kinetic_energy_j\":{:e},\"rotational_energy_j\":{:e},\"contacts_per_particle\":{},\"pairs_per_particle\":{},\"stage_share\":{{\"forces\":{:.3},\"neighbor\":{:.3},\"integrate\":{:.3}}}}}",
            a.steps,
            a.settle_steps,
            e.kinetic_j,
            e.rotational_j,
            2.0 * e.contacts as f64 / n as f64,
            sim.nl.pairs() as f64 / n as f64,
            ff / tot,
            fn_ / tot,
            fi / tot
        );
    } else {
        println!("kiln bench dem: the drum benchmark (issue 4; the case of shared/peers/lammps/in.drum_lammps)");
        println!(
            "  {n} particles, dt = 4e-6 s, {} settling steps ({settle_wall:.1} s), then 3 x {} steps",
            a.settle_steps, a.steps
        );
        println!(
            "  after settling: kinetic energy {:.3e} J (rotational {:.3e} J), {:.2} contacts per particle, {:.2} list pairs per particle",
            e.kinetic_j,
            e.rotational_j,
            2.0 * e.contacts as f64 / n as f64,
            sim.nl.pairs() as f64 / n as f64
        );
        println!("  best of 3: {best:.3} s -> {rate:.3e} particle-steps/s on {threads} thread(s)");
        println!(
            "  stages: forces {:.0}%, neighbour {:.0}%, integration {:.0}%",
            100.0 * ff / tot,
            100.0 * fn_ / tot,
            100.0 * fi / tot
        );
    }
    Ok(())
}
