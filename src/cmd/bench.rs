//! `kiln bench pde` and `kiln bench dem`: the flags, a call of kiln-pde's
//! or kiln-dem's `bench` module, and the printing. `--probe` times one case
//! or the stages of one step instead (for profilers).

use std::path::PathBuf;

use kiln_dem::bench::{self as dem_bench, ProbeStage};
use kiln_pde::bench::{self as pde_bench, Graded, NonlinearCaseName};
use kiln_pde::Scheme;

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
    /// Instead of the benchmark: one nonlinear case on N = 400 to t = 50 s,
    /// solved once with its counters and then `--reps` times.
    #[arg(long)]
    pub probe: bool,
    /// The probe's case.
    #[arg(long, value_enum, default_value_t = CaseArg::Driftsat, requires = "probe")]
    pub case: CaseArg,
    /// The probe's scheme.
    #[arg(long, value_enum, default_value_t = SchemeArg::Bdf, requires = "probe")]
    pub scheme: SchemeArg,
    /// The probe's rtol = atol (with graded steps: the Newton stop only).
    #[arg(long, default_value_t = 1e-6, requires = "probe")]
    pub tol: f64,
    /// The probe's BDF damped start, s (0: none; adaptive steps only).
    #[arg(long, default_value_t = 0.05, requires = "probe")]
    pub damped_start_s: f64,
    /// Graded fixed steps: the first step, s (instead of adaptive steps).
    #[arg(long, requires = "probe")]
    pub dt0_s: Option<f64>,
    /// Graded steps: each step over the last.
    #[arg(long, default_value_t = 1.3, requires = "dt0_s")]
    pub growth: f64,
    /// Graded steps: the largest step, s.
    #[arg(long, default_value_t = 1.0, requires = "dt0_s")]
    pub dt_max_s: f64,
    /// Graded steps: damped start steps.
    #[arg(long, default_value_t = 1, requires = "dt0_s")]
    pub damped_steps: usize,
    /// The probe's deviation at t = 50 s from the tight reference.
    #[arg(long, requires = "probe")]
    pub deviation: bool,
    /// The probe's accepted steps up to each output time.
    #[arg(long, requires = "probe")]
    pub steps_upto: bool,
    /// The probe's timed repeats (0: none).
    #[arg(long, default_value_t = 200, requires = "probe")]
    pub reps: usize,
}

/// The nonlinear cases of the SciPy baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CaseArg {
    /// D = 0.022 cm^2/s, J = v0 sin(pi z / L) C (1 - C), Pe = 1000.
    Driftsat,
    /// D = 0.022 (1 + 100 C) cm^2/s.
    A100,
    /// Both.
    A100sat,
}

/// The time integrators of kiln-pde.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SchemeArg {
    /// Backward Euler.
    BackwardEuler,
    /// Crank-Nicolson with a Rannacher start.
    CrankNicolson,
    /// TR-BDF2.
    TrBdf2,
    /// SDIRK4.
    Sdirk4,
    /// ESDIRK4.
    Esdirk4,
    /// Variable-order BDF.
    Bdf,
    /// The NDFs of ode15s.
    Ndf,
    /// RODASP.
    Rodas4p,
}

impl From<SchemeArg> for Scheme {
    fn from(s: SchemeArg) -> Self {
        match s {
            SchemeArg::BackwardEuler => Scheme::BackwardEuler,
            SchemeArg::CrankNicolson => Scheme::CrankNicolson,
            SchemeArg::TrBdf2 => Scheme::TrBdf2,
            SchemeArg::Sdirk4 => Scheme::Sdirk4,
            SchemeArg::Esdirk4 => Scheme::Esdirk4,
            SchemeArg::Bdf => Scheme::Bdf,
            SchemeArg::Ndf => Scheme::Ndf,
            SchemeArg::Rodas4p => Scheme::Rodas4p,
        }
    }
}

/// Runs `kiln bench pde`.
pub fn pde(a: &PdeArgs) -> CmdResult {
    if a.probe {
        return pde_probe(a);
    }
    let Some(r) = pde_bench::run(a.target_l2)? else {
        return Err(crate::error::failed(anyhow::anyhow!(
            "no configuration of the ladders reached L2 < {:e}",
            a.target_l2
        )));
    };
    if a.json {
        println!("{}", serde_json::to_string(&r).expect("json"));
        return Ok(());
    }
    println!(
        "constant-D benchmark, L2 error at the cell centres at t = 50 s below {:e}:",
        a.target_l2
    );
    for (what, f) in [
        ("on SciPy's grid", &r.same_grid),
        ("on any grid of the ladder", &r.any_grid),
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
    println!(
        "cell-steps per second (TR-BDF2, fixed dt, N = {}): linear {:.3e}, nonlinear D(C) {:.3e}",
        r.rate_cells, r.cell_steps_per_s_linear, r.cell_steps_per_s_nonlinear_a100
    );
    for c in &r.nonlinear {
        println!(
            "  {}, N = {}, to t = 50 s (max deviation at t = 50 s from SDIRK4 at rtol = atol = 1e-11):",
            c.case, c.cells
        );
        for run in &c.runs {
            println!(
                "    {} rtol = atol = {:e}: {:.3} ms, deviation {:.1e}, {} steps, {} Newton iterations, C in [{:.1e}, 1 + {:.1e}]",
                run.scheme,
                run.tol,
                run.wall_s * 1e3,
                run.max_dev_t50,
                run.steps,
                run.newton_iterations,
                run.c_min,
                run.c_max - 1.0
            );
        }
    }
    Ok(())
}

fn pde_probe(a: &PdeArgs) -> CmdResult {
    let o = pde_bench::ProbeOptions {
        case: match a.case {
            CaseArg::Driftsat => NonlinearCaseName::Driftsat,
            CaseArg::A100 => NonlinearCaseName::A100,
            CaseArg::A100sat => NonlinearCaseName::A100sat,
        },
        scheme: a.scheme.into(),
        tol: a.tol,
        damped_start_s: (a.damped_start_s > 0.0).then_some(a.damped_start_s),
        graded: a.dt0_s.map(|dt0_s| Graded {
            dt0_s,
            growth: a.growth,
            dt_max_s: a.dt_max_s,
            damped_steps: a.damped_steps,
        }),
        deviation: a.deviation,
        steps_upto: a.steps_upto,
        reps: a.reps,
    };
    let r = pde_bench::probe(&o)?;
    if a.json {
        println!("{}", serde_json::to_string(&r).expect("json"));
        return Ok(());
    }
    println!("{:?}", r.stats);
    if let Some(v) = &r.steps_upto {
        let s: Vec<String> = v.iter().map(|(t, n)| format!("{n} to t = {t} s")).collect();
        println!("accepted steps: {}", s.join(", "));
    }
    println!("checksum of the t = 50 s profile: {:.17e}", r.checksum_t50);
    if let Some(d) = r.max_dev_t50 {
        println!("max deviation at t = 50 s: {d:.2e}");
    }
    if let Some(w) = r.mean_wall_s {
        println!("{:.3} ms per solve", w * 1e3);
    }
    Ok(())
}

/// Flags of `kiln bench dem`.
#[derive(Debug, clap::Args)]
pub struct DemArgs {
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Settling steps before the measured runs (the drum turns from step 0);
    /// default 50,000 (with --probe: 20,000, a looser bed).
    #[arg(long)]
    pub settle_steps: Option<u64>,
    /// Steps of each of the three measured runs (the best counts), at least 1.
    #[arg(long, default_value_t = 10_000, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: u64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Instead of the benchmark: time each stage of the step on one thread
    /// after settling, repeated on the same state (hot caches).
    #[arg(long)]
    pub probe: bool,
    /// The probe's scene file instead of the benchmark (its bed from --state).
    #[arg(long, requires = "probe")]
    pub scene: Option<PathBuf>,
    /// The probe's rolling resistance coefficient, overriding the scene's.
    #[arg(long, requires = "scene")]
    pub rolling_friction: Option<f64>,
    /// The probe keeps only the particles below this z (m).
    #[arg(long, requires = "probe")]
    pub z_max_m: Option<f64>,
    /// The probe's Verlet skin (m; default: the simulation's).
    #[arg(long, requires = "probe")]
    pub skin_m: Option<f64>,
    /// The probe tracks the energy book, as `kiln dem` does.
    #[arg(long, requires = "probe")]
    pub energy: bool,
    /// The probe's settled state: written on the first probe, read on later
    /// ones (so that callgrind sees only the measured loops).
    #[arg(long, requires = "probe")]
    pub state: Option<PathBuf>,
    /// The probe's repeats of each timed stage.
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u64).range(1..), requires = "probe")]
    pub reps: u64,
    /// The probe times only this stage.
    #[arg(long, value_enum, requires = "probe")]
    pub only: Option<OnlyArg>,
}

/// One stage of `kiln bench dem --probe`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnlyArg {
    /// The neighbour list's rebuild (sort and list).
    Rebuild,
    /// One advance of --reps steps, as a run does.
    Advance,
}

/// Runs `kiln bench dem`: the drum benchmark of issue 4 (the same case as
/// shared/peers/lammps/in.drum_lammps), particle-steps per second.
pub fn dem(a: &DemArgs) -> CmdResult {
    if a.probe {
        return dem_probe(a);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()
        .map_err(|e| crate::error::input(format!("invalid `--threads` = {}: {e}", a.threads)))?;
    let settle = a.settle_steps.unwrap_or(50_000);
    let r = dem_bench::measure(&pool, settle, a.steps)?;
    if a.json {
        println!("{}", serde_json::to_string(&r).expect("json"));
        return Ok(());
    }
    println!("kiln bench dem: the drum benchmark (issue 4; the case of shared/peers/lammps/in.drum_lammps)");
    println!(
        "  {} particles, dt = 4e-6 s, {} settling steps ({:.1} s), then 3 x {} steps",
        r.particles, r.settle_steps, r.settle_wall_s, r.steps
    );
    println!(
        "  after settling: kinetic energy {:.3e} J (rotational {:.3e} J), {:.2} contacts per particle, {:.2} list pairs per particle",
        r.kinetic_energy_j, r.rotational_energy_j, r.contacts_per_particle, r.pairs_per_particle
    );
    println!(
        "  best of 3: {:.3} s -> {:.3e} particle-steps/s on {} thread(s)",
        r.best_wall_s, r.particle_steps_per_s, r.threads
    );
    println!(
        "  stages: forces {:.0}%, neighbour {:.0}%, integration {:.0}%",
        100.0 * r.stage_share.forces,
        100.0 * r.stage_share.neighbor,
        100.0 * r.stage_share.integrate
    );
    Ok(())
}

fn dem_probe(a: &DemArgs) -> CmdResult {
    let o = dem_bench::ProbeOptions {
        scene: a.scene.clone(),
        rolling_friction: a.rolling_friction,
        z_max_m: a.z_max_m,
        skin_m: a.skin_m,
        energy: a.energy,
        state: a.state.clone(),
        settle_steps: a.settle_steps.unwrap_or(20_000),
        reps: a.reps as usize,
        stage: match a.only {
            None => ProbeStage::All,
            Some(OnlyArg::Rebuild) => ProbeStage::Rebuild,
            Some(OnlyArg::Advance) => ProbeStage::Advance,
        },
        threads: (a.threads > 1).then_some(a.threads),
    };
    let r = dem_bench::probe(&o)?;
    if a.json {
        println!("{}", serde_json::to_string(&r).expect("json"));
        return Ok(());
    }
    println!("{} particles", r.particles);
    let f = |x: Option<f64>| x.map(|v| format!("{v:.1}")).unwrap_or_default();
    if let Some(us) = r.rebuild_us {
        println!(
            "rebuild: {us:.1} us ({} ns per particle, {:.2} listed pairs per particle)",
            f(r.rebuild_ns),
            r.pairs_per_particle
        );
        return Ok(());
    }
    if r.forces_ns.is_none() {
        println!("advance: {} ns per particle-step", f(r.advance_ns));
        return Ok(());
    }
    println!(
        "forces (with the rows' pack), hot: {} ns per particle",
        f(r.forces_ns)
    );
    println!(
        "pairs only (with the rows' pack), hot: {} ns per particle",
        f(r.pairs_only_ns)
    );
    println!(
        "distance checks only: {} ns per particle ({} contacts, {} of them across blocks)",
        f(r.distance_checks_ns),
        r.contacts.unwrap_or(0),
        r.cross_block_contacts.unwrap_or(0)
    );
    println!("full step: {} ns per particle", f(r.full_step_ns));
    println!(
        "kick-drift pass with its pack and unpack of the rows (dt = 0): {} ns per particle",
        f(r.kick_drift_ns)
    );
    println!(
        "{} list builds in {} steps",
        r.list_builds.unwrap_or(0),
        a.reps
    );
    if let Some([fo, it, ne]) = r.advance_stages_ns {
        println!(
            "advance: {} ns per particle-step (forces {fo:.1}, integrate {it:.1}, neighbour {ne:.1})",
            f(r.advance_ns)
        );
    }
    if let Some((t, ns, [fo, it, ne])) = r.threads_advance_ns {
        println!(
            "advance on {t} threads: {ns:.1} ns per particle-step (forces {fo:.1}, integrate {it:.1}, neighbour {ne:.1})"
        );
    }
    Ok(())
}
