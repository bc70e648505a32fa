//! `kiln bench pde`: time to a given accuracy on the constant-D benchmark
//! (the measure of SciPy's baseline: L2 error at the cell centres at t = 50 s),
//! cell-steps per second, and a nonlinear case with drift.

use std::time::Instant;

use kiln_pde::convergence::{Benchmark, Reference};
use kiln_pde::{Diffusion, Drift, DriftProfile, Model, Scheme, Solver, SolverOptions};

use crate::{pde_err, CmdResult};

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

/// Runs `kiln bench pde`.
pub fn pde(a: &PdeArgs) -> CmdResult {
    let b = Benchmark::default();
    let model = Model::paper(b.length_m, b.d_m2_s);
    // 1. Fastest configuration reaching the target, searched over a ladder.
    let mut best: Option<(f64, usize, f64, f64, usize)> = None;
    for &n in &[300usize, 350, 400, 450, 500, 600] {
        for &tol in &[1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6, 5e-7, 2e-7, 1e-7] {
            let opts = SolverOptions {
                scheme: Scheme::TrBdf2,
                rtol: tol,
                atol: tol,
                ..Default::default()
            };
            let run = b
                .run("bench", opts, n, Reference::CellCentres, 1)
                .map_err(pde_err)?;
            if run.l2[1] < a.target_l2 {
                let mut s = Solver::new(&model, n, opts).map_err(pde_err)?;
                let times = b.times_s;
                let w = best_time(0.2, || {
                    s.run(&times, &mut |_, _| {}).unwrap();
                });
                if best.is_none_or(|x| w < x.0) {
                    best = Some((w, n, tol, run.l2[1], run.steps));
                }
                break;
            }
        }
    }
    let (t_acc, n_acc, tol_acc, err_acc, steps_acc) = best.expect("the ladder reaches the target");

    // 2. Cell-steps per second, fixed steps, linear and nonlinear.
    let cells = 10_000;
    let steps = 200;
    let rate = |m: &Model| -> Result<f64, crate::CmdError> {
        let opts = SolverOptions {
            scheme: Scheme::TrBdf2,
            dt_fixed_s: Some(0.05),
            ..Default::default()
        };
        let mut s = Solver::new(m, cells, opts).map_err(pde_err)?;
        let t_end = [0.05 * steps as f64];
        let w = best_time(0.3, || {
            s.run(&t_end, &mut |_, _| {}).unwrap();
        });
        Ok((cells * steps) as f64 / w)
    };
    let lin_rate = rate(&model)?;
    // The SciPy baseline's "driftsat" case: D = 0.022, J = v(z) C (1 - C),
    // v = v0 sin(pi z / L), Peclet v0 L / D = 1000; and "a100": D = D0 (1 + 100 C).
    let l = b.length_m;
    let v0 = 1000.0 * b.d_m2_s / l;
    let nodes = 401;
    let z_m: Vec<f64> = (0..nodes)
        .map(|k| -0.5 * l + l * k as f64 / (nodes - 1) as f64)
        .collect();
    let value: Vec<f64> = z_m
        .iter()
        .map(|z| (std::f64::consts::PI * z / l).sin())
        .collect();
    let driftsat = Model {
        drift: Drift::Exchange {
            u_m_s: v0,
            profile: DriftProfile::Table { z_m, value },
        },
        ..model.clone()
    };
    let a100 = Model {
        diffusion: Diffusion::Linear {
            d0: b.d_m2_s,
            d1: 101.0 * b.d_m2_s,
        },
        ..model.clone()
    };
    let nl_rate = rate(&a100)?;
    // 3. The nonlinear cases to t = 50 s on N = 400 at rtol = atol = 1e-6 (SciPy LSODA's setting).
    let mut nl = vec![];
    for (name, m) in [("driftsat", &driftsat), ("a100", &a100)] {
        let opts = SolverOptions {
            rtol: 1e-6,
            atol: 1e-6,
            ..Default::default()
        };
        let mut s = Solver::new(m, 400, opts).map_err(pde_err)?;
        let times = [0.1, 1.0, 10.0, 50.0];
        let sol = s.solve(&times).map_err(pde_err)?;
        let reference = Solver::new(
            m,
            400,
            SolverOptions {
                rtol: 1e-11,
                atol: 1e-11,
                ..Default::default()
            },
        )
        .map_err(pde_err)?
        .solve(&times)
        .map_err(pde_err)?;
        let dref = sol.profiles[3]
            .iter()
            .zip(&reference.profiles[3])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let w = best_time(0.3, || {
            s.run(&times, &mut |_, _| {}).unwrap();
        });
        nl.push((name, w, dref, sol.stats));
    }
    if a.json {
        let nl_json: Vec<String> = nl
            .iter()
            .map(|(n, w, d, s)| format!("{{\"case\":\"{n}\",\"cells\":400,\"rtol\":1e-6,\"wall_s\":{w:e},\"max_dev_vs_tight_t50\":{d:e},\"steps\":{},\"c_min\":{:e},\"c_max\":{}}}", s.steps, s.c_min, s.c_max))
            .collect();
        println!(
            "{{\"target_l2_t50\":{},\"time_to_target_s\":{t_acc:e},\"cells\":{n_acc},\"tol\":{tol_acc:e},\"l2_t50\":{err_acc:e},\"steps\":{steps_acc},\"cell_steps_per_s_linear\":{lin_rate:e},\"cell_steps_per_s_nonlinear_a100\":{nl_rate:e},\"nonlinear\":[{}]}}",
            a.target_l2,
            nl_json.join(",")
        );
    } else {
        println!(
            "constant-D benchmark, L2 error at the cell centres at t = 50 s below {:e}:",
            a.target_l2
        );
        println!("  fastest: TR-BDF2, N = {n_acc}, rtol = atol = {tol_acc:e}: {:.1} us ({steps_acc} steps, L2 = {err_acc:.2e})", t_acc * 1e6);
        println!("cell-steps per second (TR-BDF2, fixed dt, N = {cells}): linear {lin_rate:.3e}, nonlinear D(C) {nl_rate:.3e}");
        for (n, w, d, s) in &nl {
            println!("  {n}: N = 400, rtol = atol = 1e-6 to t = 50 s: {:.3} ms, max dev vs tight tolerance {d:.1e}, {} steps, C in [{:.1e}, {}]", w * 1e3, s.steps, s.c_min, s.c_max);
        }
    }
    Ok(())
}
