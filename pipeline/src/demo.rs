//! The main job (`kiln demo`) on the embedded defaults: the paper's
//! constant-D problem (exact solutions, kiln-pde, the norm of Eq. (sigma),
//! the paper's digitized data and its trends refitted), kiln-pde's
//! convergence report, the embedded DEM demo scene through the whole
//! pipeline, and small sweeps of one drum through the sweep machinery.

use std::fmt::Write as _;
use std::path::Path;

use kiln_pde::exact::{norm, StepSolution};
use kiln_pde::file::{write_atomic, Profiles};
use kiln_pde::grid::slice_centres;
use kiln_pde::{Model, Solver, SolverOptions};

use crate::error::Result;
use crate::figures::{profile, sigma, write_svg};
use crate::paper;
use crate::process::{process, ProcessOptions};
use crate::run_dir::RunDir;
use crate::sweep::{self, Parameter, Shard, SweepFile};
use kiln_fits::norm::{self as norm_fit, NormOptions, Quantity};
use kiln_fits::trends;

/// The paper's own trend data refitted, each beside what the paper states.
fn paper_trends(report: &mut String) {
    let xy = |csv: &str| -> (Vec<f64>, Vec<f64>) { paper::columns(csv, 0, 1).into_iter().unzip() };
    let _ = writeln!(
        report,
        "\n## The paper's own trend data, refitted by kiln-fits\n"
    );
    let _ = writeln!(report, "| figure | kiln | the paper |\n|---|---|---|");
    let (x, y) = xy(paper::FIG_DEP_OMEGA);
    if let (Ok(o), Ok(q)) = (trends::through_origin(&x, &y), trends::quadratic(&x, &y)) {
        let _ = writeln!(
            report,
            "| Fig. diff_omega, D = b Omega (Hogg) | b = {:.3e} +- {:.1e} cm^2/s per rpm | {:.3e} (drawn line) |",
            o.values[0], o.stderr[0], paper::FIG_DEP_OMEGA_SLOPE
        );
        let low = paper::fig_dep_omega_linear_range();
        if let Ok(l) = trends::through_origin(&low.0, &low.1) {
            let _ = writeln!(
                report,
                "| Fig. diff_omega, D = b Omega for Omega <= 15 rpm (where the paper says Hogg's scaling holds) | b = {:.3e} +- {:.1e} cm^2/s per rpm | {:.3e} |",
                l.values[0], l.stderr[0], paper::FIG_DEP_OMEGA_SLOPE
            );
        }
        let _ = writeln!(
            report,
            "| Fig. diff_omega, linear through 0 against quadratic | AIC {:.1} vs {:.1}, BIC {:.1} vs {:.1}: {} preferred | a quadratic is drawn, 'more than linear' |",
            o.aic, q.aic, o.bic, q.bic, if q.bic < o.bic { "quadratic" } else { "linear" }
        );
    }
    let (x, y) = xy(paper::FIG_DEP_RHO_INSET);
    if let Ok(c) = trends::abs_power(&x, &y) {
        let fit_pts = paper::columns(paper::FIG_DEP_RHO_INSET_FIT, 0, 1);
        let rms = (fit_pts
            .iter()
            .map(|&(r, d)| {
                (c.values[0] + c.values[1] * (r - 1.0f64).abs().powf(c.values[2]) - d).powi(2)
            })
            .sum::<f64>()
            / fit_pts.len().max(1) as f64)
            .sqrt();
        let _ = writeln!(
            report,
            "| Fig. dep_rho inset, D = d0 + a abs(rho/rho_l - 1)^b | d0 = {:.4} +- {:.4}, a = {:.3} +- {:.3}, b = {:.2} +- {:.2} cm^2/s; RMS distance to the paper's curve {:.1e} | a 'non-linear fit', form not stated |",
            c.values[0], c.stderr[0], c.values[1], c.stderr[1], c.values[2], c.stderr[2], rms
        );
    }
    let (x, y) = xy(paper::FIG_DELTA_DM);
    if let Ok(l) = trends::line(&x, &y) {
        let (pa, pb) = paper::FIG_DELTA_DM_LINE;
        let _ = writeln!(
            report,
            "| Fig. delta_d, Delta D_m = a + b rho/rho_l | a = {:.4} +- {:.4}, b = {:.4} +- {:.4} cm^2/s | a = {pa:.4}, b = {pb:.4} (drawn line) |",
            l.values[0], l.stderr[0], l.values[1], l.stderr[1]
        );
    }
}

/// What the demo tells its caller as it goes.
pub trait Observer {
    /// The constant-D problem's report (markdown, also written to demo.md).
    fn report(&mut self, markdown: &str);
    /// A line of progress.
    fn note(&mut self, line: &str);
    /// The DEM's progress.
    fn dem_progress(&mut self, p: &kiln_dem::Progress);
}

/// Runs the demo into `out`: `quick` skips the convergence ladders and the
/// sweeps and runs the DEM for 1 s; `dem` false leaves the DEM out.
pub fn run(out: &Path, quick: bool, dem: bool, obs: &mut dyn Observer) -> Result<()> {
    let _lock = kiln_dem::OutputLock::acquire(out)?;
    let t_start = std::time::Instant::now();
    let (l_cm, d_cm2_s) = (7.0, paper::PAPER_D_CM2_S);
    let (l, d) = (l_cm * 1e-2, d_cm2_s * 1e-4);
    let ex = StepSolution::paper(l, d)?;
    let times: Vec<f64> = (0..=25).map(|k| 2.0 * k as f64).collect();

    // Exact slice averages, 22 slices as in the paper.
    let slices = 22;
    let exact = Profiles {
        times_s: times.clone(),
        z_cm: slice_centres(l_cm, slices),
        c: times
            .iter()
            .map(|&t| ex.slice_averages(slices, t, 1e-14))
            .collect::<Result<_, _>>()?,
    };
    exact.write(&out.join("exact_profiles.csv"))?;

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
    )?;
    let sol = solver.solve(&times)?;
    let g = sol.grid;
    let pde = Profiles {
        times_s: times.clone(),
        z_cm: g.centres().iter().map(|z| z * 100.0).collect(),
        c: sol.profiles.clone(),
    };
    pde.write(&out.join("pde_profiles.csv"))?;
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
    let ex_hi = StepSolution::paper(l, d_implied)?;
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
        &profile::svg(l_cm, 10.0, &curves, &paper_profile)?,
    )?;

    // Fig. sigma.
    let paper_sigma = paper::columns(paper::FIG_SIGMA, 0, 2);
    write_svg(
        &out.join("fig_sigma.svg"),
        &sigma::svg(l, &[d, d_implied], 60.0, &paper_sigma)?,
    )?;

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
    paper_trends(&mut report);
    write_atomic(&out.join("demo.md"), report.as_bytes())?;
    obs.report(&report);

    if !quick {
        let r = crate::convergence::convergence(out, false)?;
        obs.note(&format!("kiln pde convergence -> {}", out.display()));
        for l in r.lines() {
            obs.note(&l);
        }
    }

    // The DEM of the embedded demo scene through the whole pipeline
    // (kiln run --demo), into out/run.
    let mut run_figs = vec![];
    if dem {
        let mut f = kiln_dem::Scene::demo().file;
        if quick {
            for w in f.set_duration(1.0) {
                obs.note(&format!("kiln demo --quick: {w}"));
            }
        }
        let sc = kiln_dem::Scene::from_file(f)?;
        let dir = out.join("run");
        let s = kiln_dem::run(sc, &dir, &kiln_dem::RunOptions::default(), &mut |p| {
            obs.dem_progress(p)
        })?;
        obs.note(&format!(
            "kiln demo: DEM of the demo scene, {} particles, {} steps in {:.1} s",
            s.particles, s.steps, s.wall_s
        ));
        run_figs = process(
            &RunDir::new(&dir),
            &ProcessOptions {
                until_s: 600.0,
                refit: true,
                savings: true,
            },
        )?
        .figures;
    }
    // Small sweeps of one drum (scenes/demo_sweep.toml) through kiln sweep
    // and --collect, into out/sweep_rho, out/sweep_mu and out/sweep_omega:
    // the trend figures.
    let mut sweep_figs = vec![];
    if dem && !quick {
        for sw in &DEMO_SWEEPS {
            for (f, c) in demo_sweep(&out.join(sw.folder), sw, obs)? {
                sweep_figs.push((format!("{}/{f}", sw.folder), format!("{}: {c}", sw.caption)));
            }
        }
    }
    let paper_figs = crate::figures::paper_figs::paper_figures(out)?;
    let mut figs: Vec<(String, String)> = vec![
        ("fig_profile.svg".into(), "The paper's t = 10 s profile (digitized) with the exact solutions for D = 0.022 (the text) and 0.05 cm^2/s, and kiln-pde (Fig. profile).".into()),
        ("fig_sigma.svg".into(), "||A||^2 against sqrt(t): the paper's digitized Fig. sigma with the exact squared norm for D = 0.022 and 0.05 cm^2/s.".into()),
    ];
    for (f, c) in [
        (
            "pde_work_precision_t50.svg",
            "kiln-pde: L2 error at t = 50 s against wall time, per scheme (work-precision).",
        ),
        (
            "pde_work_precision_t1.svg",
            "kiln-pde: L2 error at t = 1 s against wall time.",
        ),
        (
            "pde_grid_convergence_t50.svg",
            "kiln-pde: error against cells (order 2).",
        ),
        (
            "pde_time_convergence_t50.svg",
            "kiln-pde: error against time step, per scheme.",
        ),
        (
            "exact_terms.svg",
            "Exact solutions: error against the number of terms (series and images).",
        ),
    ] {
        if out.join(f).exists() {
            figs.push((f.into(), c.into()));
        }
    }
    figs.extend(paper_figs);
    for (f, c) in run_figs {
        figs.push((format!("run/{f}"), format!("DEM demo: {c}")));
    }
    figs.extend(sweep_figs);
    // the sub-pages that this demo (or an earlier kiln figures of the
    // paper's run) wrote, linked (issue 22: they were named, not linked)
    let links: Vec<(String, String)> = [
        ("demo.md", "The paper's constant-D problem: exact solutions, kiln-pde's convergence, the paper's digitized figures"),
        ("paper_run/index.html", "The paper's own scene (12,505 particles, 50 s) through the pipeline, beside the paper"),
        ("run/index.html", "The embedded DEM demo scene through the pipeline: DEM, reduced model, prediction"),
        ("sweep_rho/index.html", "A sweep of a small drum over the density ratio: D, q, Delta D_m and the drift"),
        ("sweep_mu/index.html", "A sweep over mu: D beside the paper's Fig. dep_mu"),
        ("sweep_omega/index.html", "A sweep over Omega: D beside the paper's Fig. diff_omega"),
        // in the repository's figures/: the campaign's verdicts
        ("../docs/against_paper.md", "kiln against the paper: the paper-trend campaign's criteria at the paper's scale, each with the paper's value, kiln's and a verdict (kiln criteria)"),
        ("../results/paper_trends/seeds/index.html", "The campaign's stage 0: realisations of the paper's scene, the scatter of D between them"),
    ]
    .into_iter()
    .filter(|(f, _)| out.join(f).exists())
    .map(|(f, t)| (f.to_string(), t.to_string()))
    .collect();
    // the estimates of the runs this page links: the paper's scene first
    let mut estimates = vec![];
    for (dir, scene, papers) in [
        ("paper_run", "the paper's scene", true),
        ("run", "the demo scene", false),
    ] {
        if let Ok(m) =
            crate::model::ReducedModel::read(&out.join(dir).join(crate::run_dir::file::MODEL))
        {
            for mut r in m.estimates(papers) {
                r[0] = format!("{scene} ({dir}/): {}", r[0]);
                estimates.push(r);
            }
        }
    }
    crate::report::index_html_linked(
        out,
        "kiln demo",
        &estimates,
        &[
            "kiln's demonstration: the paper's problem solved exactly and by kiln-pde, its figures redrawn from their digitized data, and DEM runs through the pipeline (the sweeps are a small drum, a demonstration of the machinery, not the paper's scale).".into(),
        ],
        &links,
        &figs,
    )?;
    obs.note(&format!(
        "kiln demo: wrote {} in {:.1} s",
        out.display(),
        t_start.elapsed().as_secs_f64()
    ));
    Ok(())
}

/// The scene of the demo's sweep.
const DEMO_SWEEP_SCENE: &str = include_str!("../../scenes/demo_sweep.toml");

/// One of the demo's sweeps of scenes/demo_sweep.toml.
struct DemoSweep {
    /// Output folder under the demo's.
    folder: &'static str,
    /// The swept parameter.
    parameter: Parameter,
    /// Its values.
    values: &'static [f64],
    /// Caption prefix of its figures.
    caption: &'static str,
}

/// The demo's sweeps: the paper's density ratios of Fig. micro_1(a), and two
/// points each of mu and Omega within the paper's ranges (Figs. dep_mu and
/// diff_omega), so that the three take about 65 s on two cores. Each
/// point's savings rows are left out (the demo's DEM run has them).
const DEMO_SWEEPS: [DemoSweep; 3] = [
    DemoSweep {
        folder: "sweep_rho",
        parameter: Parameter::DensityRatio,
        values: &[0.5, 1.0, 2.0, 4.0],
        caption: "Density-ratio sweep of a small drum (scenes/demo_sweep.toml, not the paper's size)",
    },
    DemoSweep {
        folder: "sweep_mu",
        parameter: Parameter::Mu,
        values: &[0.1, 0.4],
        caption: "Sweep over the small particles' friction mu, two points, small drum (scenes/demo_sweep.toml, not the paper's size)",
    },
    DemoSweep {
        folder: "sweep_omega",
        parameter: Parameter::OmegaRpm,
        values: &[30.0, 45.0],
        caption: "Sweep over the rotation speed, two points, small drum (scenes/demo_sweep.toml, not the paper's size)",
    },
];

/// Runs one of the demo's sweeps into `out` (emptied first: points left by
/// an earlier demo would otherwise count as done) and collects it; returns
/// its figures.
fn demo_sweep(out: &Path, sw: &DemoSweep, obs: &mut dyn Observer) -> Result<Vec<(String, String)>> {
    let file = SweepFile {
        scene: "scene.toml".into(),
        parameter: sw.parameter,
        values: sw.values.to_vec(),
        duration_s: None,
        duration_revolutions: None,
        steps_per_contact: None,
        until_s: 300.0,
        point_savings: false,
        fixed: Default::default(),
    };
    let base = kiln_dem::Scene::from_toml(DEMO_SWEEP_SCENE, "scene.toml")?;
    if out.exists() {
        std::fs::remove_dir_all(out)?;
    }
    let t = std::time::Instant::now();
    sweep::run::run_file(&file, &base, out, Shard::default(), None, &|_| {})?;
    obs.note(&format!(
        "kiln demo: {} sweep {:?} in {:.1} s",
        sw.parameter,
        sw.values,
        t.elapsed().as_secs_f64()
    ));
    let c = sweep::collect(out)?;
    obs.note(&format!(
        "kiln sweep --collect: {} points; wrote trends.csv, trends.json, {}, index.html in {}",
        c.rows.len(),
        c.trend_figure,
        out.display()
    ));
    Ok(c.figures)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_trend_fits_match_its_drawn_lines() {
        let xy =
            |csv: &str| -> (Vec<f64>, Vec<f64>) { paper::columns(csv, 0, 1).into_iter().unzip() };
        let (x, y) = xy(paper::FIG_DELTA_DM);
        let l = trends::line(&x, &y).unwrap();
        let (pa, pb) = paper::FIG_DELTA_DM_LINE;
        assert!(
            (l.values[0] - pa).abs() < 2e-3 && (l.values[1] - pb).abs() < 1e-3,
            "{:?}",
            l.values
        );
        let (x, y) = xy(paper::FIG_DEP_OMEGA);
        let low = paper::fig_dep_omega_linear_range();
        let o = trends::through_origin(&low.0, &low.1).unwrap();
        assert!(
            (o.values[0] / paper::FIG_DEP_OMEGA_SLOPE - 1.0).abs() < 0.05,
            "{}",
            o.values[0]
        );
        // over the whole range D(Omega) is more than linear: the quadratic wins
        let (all_o, q) = (
            trends::through_origin(&x, &y).unwrap(),
            trends::quadratic(&x, &y).unwrap(),
        );
        assert!(q.bic < all_o.bic);
    }
}
