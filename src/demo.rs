//! `kiln demo`: the main job on the embedded default. Until kiln-dem exists
//! (issue 3) the default is the paper's constant-D problem: exact solutions,
//! the PDE solver, the norm of Eq. (sigma) and the paper's digitized data,
//! plus kiln-pde's convergence report.

use std::fmt::Write as _;
use std::path::Path;

use kiln_pde::exact::{norm, StepSolution};
use kiln_pde::file::{write_atomic, Profiles};
use kiln_pde::grid::slice_centres;
use kiln_pde::{Model, Solver, SolverOptions};

use crate::figures::{profile, sigma, write_svg};
use crate::paper;
use crate::{failed, pde_err, CmdResult};
use kiln_fits::norm::{self as norm_fit, NormOptions, Quantity};

/// Runs the demo into `out`.
pub fn run(out: &Path, quick: bool) -> CmdResult {
    let t_start = std::time::Instant::now();
    let (l_cm, d_cm2_s) = (7.0, paper::PAPER_D_CM2_S);
    let (l, d) = (l_cm * 1e-2, d_cm2_s * 1e-4);
    let ex = StepSolution::paper(l, d).map_err(pde_err)?;
    let times: Vec<f64> = (0..=25).map(|k| 2.0 * k as f64).collect();

    // Exact slice averages, 22 slices as in the paper.
    let slices = 22;
    let exact = Profiles {
        times_s: times.clone(),
        z_cm: slice_centres(l_cm, slices),
        c: times
            .iter()
            .map(|&t| ex.slice_averages(slices, t, 1e-14))
            .collect::<Result<_, _>>()
            .map_err(pde_err)?,
    };
    exact
        .write(&out.join("exact_profiles.csv"))
        .map_err(pde_err)?;

    // The PDE solver on the same problem.
    let cells = 220;
    let mut solver = Solver::new(
        &Model::paper(l, d),
        cells,
        SolverOptions {
            rtol: 1e-8,
            atol: 1e-10,
            ..Default::default()
        },
    )
    .map_err(pde_err)?;
    let sol = solver.solve(&times).map_err(pde_err)?;
    let g = sol.grid;
    let pde = Profiles {
        times_s: times.clone(),
        z_cm: g.centres().iter().map(|z| z * 100.0).collect(),
        c: sol.profiles.clone(),
    };
    pde.write(&out.join("pde_profiles.csv")).map_err(pde_err)?;
    let mut max_dev = 0.0f64;
    for (k, &t) in times.iter().enumerate() {
        for i in 0..cells {
            max_dev = max_dev
                .max((sol.profiles[k][i] - ex.average(g.face(i), g.face(i + 1), t, 1e-14)).abs());
        }
    }

    // Fig. profile at t = 10 s.
    let k10 = times.iter().position(|&t| t == 10.0).unwrap();
    let d_implied = 0.05e-4;
    let ex_hi = StepSolution::paper(l, d_implied).map_err(pde_err)?;
    let fine: Vec<f64> = (0..=280)
        .map(|i| -0.5 * l_cm + l_cm * i as f64 / 280.0)
        .collect();
    let curves = vec![
        (
            format!("kiln-pde FV, {cells} cells, D = {d_cm2_s} cm^2/s"),
            pde.z_cm.clone(),
            pde.c[k10].clone(),
        ),
        (
            "exact, D = 0.022 cm^2/s (paper's text)".to_string(),
            fine.clone(),
            fine.iter()
                .map(|&z| ex.point(z * 1e-2, 10.0, 1e-14))
                .collect(),
        ),
        (
            "exact, D = 0.050 cm^2/s".to_string(),
            fine.clone(),
            fine.iter()
                .map(|&z| ex_hi.point(z * 1e-2, 10.0, 1e-14))
                .collect(),
        ),
    ];
    let paper_profile = paper::columns(paper::FIG_PROFILE_T10, 0, 1);
    write_svg(
        &out.join("fig_profile.svg"),
        &profile::svg(l_cm, 10.0, &curves, &paper_profile).map_err(failed)?,
    )
    .map_err(failed)?;

    // Fig. sigma.
    let paper_sigma = paper::columns(paper::FIG_SIGMA, 0, 2);
    write_svg(
        &out.join("fig_sigma.svg"),
        &sigma::svg(l, &[d, d_implied], 60.0, &paper_sigma).map_err(failed)?,
    )
    .map_err(failed)?;

    // What the paper's own Fig. sigma line implies, by each relation.
    let b = paper::FIG_SIGMA_SLOPE;
    let d_sq = norm::d_from_squared_norm_slope(l, b) * 1e4;
    let d_norm = norm::d_from_norm_slope(l, b) * 1e4;
    let mut report = String::new();
    let _ = writeln!(
        report,
        "# kiln demo: the paper's constant-D problem (L = 7 cm)\n"
    );
    let _ = writeln!(report, "kiln-pde ({cells} cells, TR-BDF2, rtol 1e-8) against the exact cell averages, t = 0..50 s: max |error| = {max_dev:.2e}\n");
    let _ = writeln!(
        report,
        "The paper's Fig. sigma dotted line has slope b = {b:.4} per sqrt(s). D from it:\n"
    );
    let _ = writeln!(report, "| relation | D (cm^2/s) |\n|---|---|");
    let _ = writeln!(report, "| plotted quantity is ||A||^2/||A0||^2, Eq. (short_t) (correct for the squared norm) | {d_sq:.4} |");
    let _ = writeln!(report, "| plotted quantity is ||A||/||A0||, correct relation ||A|| ~ 1 - (2/L) sqrt(2Dt/pi) | {d_norm:.4} |");
    let _ = writeln!(
        report,
        "| the paper's text | {:.3} +- 0.002 |",
        paper::PAPER_D_CM2_S
    );
    // kiln's own norm fit of the digitized points (t, ratio), automatic window
    let pts: Vec<(f64, f64)> = paper::columns(paper::FIG_SIGMA, 1, 2);
    for (what, q) in [
        ("||A||/||A0|| (as labelled)", Quantity::Norm),
        ("||A||^2/||A0||^2", Quantity::SquaredNorm),
    ] {
        match norm_fit::fit_ratios(l, &pts, q, &NormOptions::default()) {
            Ok(f) => {
                let _ = writeln!(
                    report,
                    "| kiln's norm fit of the digitized points read as {what}: window {:.1} to {:.1} s, {} points | {:.4} +- {:.4} |",
                    f.window_s.0,
                    f.window_s.1,
                    f.line.n,
                    f.d_m2_s * 1e4,
                    f.d_stderr_m2_s * 1e4
                );
            }
            Err(e) => {
                let _ = writeln!(
                    report,
                    "| kiln's norm fit of the digitized points read as {what} | {e} |"
                );
            }
        }
    }
    let _ = writeln!(report, "\nThe text's D = 0.022 does not follow from its own figure by either relation; kiln draws both D = 0.022 and D = 0.05 beside the paper's points.");
    write_atomic(&out.join("demo.md"), report.as_bytes()).map_err(pde_err)?;
    print!("{report}");

    if !quick {
        let r = crate::pde_cmd::convergence(out, false)?;
        let _ = r;
    }
    eprintln!(
        "kiln demo: wrote {} in {:.1} s",
        out.display(),
        t_start.elapsed().as_secs_f64()
    );
    Ok(())
}
