//! `kiln fit`: fit a reduced model to concentration profiles: the
//! norm method, the exact series, the erf solution or kiln-pde's finite
//! volumes, each with Jacobian standard errors and, with `--bootstrap N`, a
//! moving-block bootstrap over time.

use std::path::PathBuf;

use kiln_fits::data::SliceData;
use kiln_fits::norm::{self, NormOptions};
use kiln_fits::uncertainty::{block_bootstrap_params, block_length, Bootstrap, BOOTSTRAP_SEED};
use kiln_fits::{erf, fv, series};
use kiln_pde::file::Profiles;

use crate::error::{input, CmdError, CmdResult};

/// Flags of `kiln fit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profiles: tidy CSV t_s,z_cm,c at slice centres.
    pub profiles: PathBuf,
    /// The method.
    #[arg(long, value_enum, default_value_t = Method::Norm)]
    pub method: Method,
    /// Cylinder length in cm (default: inferred from the slice centres).
    #[arg(long, allow_negative_numbers = true)]
    pub length_cm: Option<f64>,
    /// Fit window t_min,t_max in s: for the norm method the window of its
    /// line (default: automatic, before the end caps are felt), for the
    /// others (and --out) the profiles fitted (default: all).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub window_s: Option<Vec<f64>>,
    /// How the data sample C: slice-averages (a DEM slice) or point-values
    /// (at the slice centres); used to remove the method's bias.
    #[arg(long, value_enum, default_value_t = SamplingArg::SliceAverages)]
    pub sampling: SamplingArg,
    /// Also a moving-block bootstrap over time with this many resamples (any method;
    /// every fitted parameter gets a bootstrap standard error and 95 % percentile interval).
    #[arg(long, default_value_t = 0)]
    pub bootstrap: usize,
    /// Profiles per bootstrap block (default: from the lag-1 autocorrelation in time of the fit's residuals).
    #[arg(long)]
    pub block: Option<usize>,
    /// fv method: the form of D(C), constant | linear | exponential | power | table2..table5 (nodes).
    #[arg(long, default_value = "constant", value_parser = parse_diffusion)]
    pub diffusion: fv::DiffusionForm,
    /// fv method: the drift, none | exchange | advective.
    #[arg(long, default_value = "none", value_parser = parse_drift)]
    pub drift: fv::DriftForm,
    /// fv method: a Gaussian drift profile of this width (cm) at the interface (default: uniform).
    #[arg(long)]
    pub drift_width_cm: Option<f64>,
    /// fv method: fit a time offset t0 too.
    #[arg(long)]
    pub t0: bool,
    /// fv method: cells of the kiln-pde grid (default 40 per slice, at least 200).
    #[arg(long)]
    pub cells: Option<usize>,
    /// erf method: the last time to fit in s (default: automatic, before the end caps are felt).
    #[arg(long)]
    pub t_cut_s: Option<f64>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The drum's speed in rpm, to give the diagnostics' windows in revolutions too.
    #[arg(long)]
    pub omega_rpm: Option<f64>,
    /// Also fit the reduced model as `kiln run` does (constant D with t0,
    /// its candidates D(C) and drift, a block bootstrap) and write
    /// OUT/model.json for `kiln predict`, with figures and index.html.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The fitting methods of `kiln fit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// The paper's norm method: ||A||^2 against sqrt(t), Eq. (short_t).
    Norm,
    /// Least squares of the exact series solution (constant D).
    Series,
    /// Least squares of the infinite-cylinder erf solution (early times).
    Erf,
    /// kiln-pde's finite volumes: D(C), drift, t0.
    Fv,
}

/// How the data sample C.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SamplingArg {
    /// Averages over slices (a DEM slice).
    SliceAverages,
    /// Values at the slice centres.
    PointValues,
}

fn parse_diffusion(s: &str) -> Result<fv::DiffusionForm, String> {
    fv::DiffusionForm::parse(s).ok_or_else(|| format!("allowed {}", fv::DiffusionForm::NAMES))
}

fn parse_drift(s: &str) -> Result<fv::DriftForm, String> {
    fv::DriftForm::parse(s).ok_or_else(|| format!("allowed {}", fv::DriftForm::NAMES))
}

/// A bootstrap of the fit `fit` (parameters `names`, D first, in cm^2/s),
/// its block length given or from `residuals`.
fn bootstrap(
    a: &Args,
    data: &SliceData,
    names: &[&str],
    residuals: &[Vec<f64>],
    fit: impl Fn(&SliceData) -> kiln_fits::Result<Vec<f64>> + Sync,
) -> Result<Option<Bootstrap>, CmdError> {
    if a.bootstrap == 0 {
        return Ok(None);
    }
    let block = a.block.unwrap_or_else(|| block_length(residuals));
    block_bootstrap_params(data, names, block, a.bootstrap, BOOTSTRAP_SEED, fit)
        .map(Some)
        .map_err(CmdError::from)
}

/// JSON fields of a bootstrap: `<name>_bootstrap_stderr` for every parameter,
/// and for D (the first) `d_bootstrap_stderr_cm2_s` and `d_bootstrap_ci95_cm2_s`.
fn bootstrap_json(b: &Option<Bootstrap>, names: &[&str]) -> Vec<String> {
    let Some(b) = b else {
        return vec!["\"d_bootstrap_stderr_cm2_s\":null".into()];
    };
    let mut out = vec![
        format!("\"d_bootstrap_stderr_cm2_s\":{:e}", b.stderr[0]),
        format!(
            "\"d_bootstrap_ci95_cm2_s\":[{:e},{:e}]",
            b.lo95[0], b.hi95[0]
        ),
        format!(
            "\"bootstrap_resamples\":{},\"bootstrap_converged\":{},\"bootstrap_block\":{}",
            b.resamples, b.converged, b.block
        ),
    ];
    for (i, n) in names.iter().enumerate().skip(1) {
        out.push(format!("\"{n}_bootstrap_stderr\":{:e}", b.stderr[i]));
    }
    out
}

/// Readable lines of a bootstrap.
fn bootstrap_text(b: &Option<Bootstrap>, names: &[&str]) {
    let Some(b) = b else { return };
    println!(
        "  block bootstrap over time ({} of {} resamples converged, blocks of {} profiles):",
        b.converged, b.resamples, b.block
    );
    for (i, n) in names.iter().enumerate() {
        println!(
            "    {n:<10} s.e. {}, 95 % interval [{}, {}]",
            sig(b.stderr[i]),
            sig(b.lo95[i]),
            sig(b.hi95[i])
        );
    }
}

/// D at C = 1/2 of an FV fit with its standard error: the single D, or for
/// the forms with several parameters D(1/2) by the delta method.
fn fv_d_half(f: &fv::FvFit) -> (f64, f64) {
    if f.names[0] == "d_cm2_s" {
        (f.values[0], f.stderr[0])
    } else if f.names[0] == "d_node0_cm2_s" {
        // D at C = 1/2 of the table: interpolate between the nodes around it
        let k = f.names.iter().filter(|n| n.starts_with("d_node")).count();
        let x = 0.5 * (k - 1) as f64;
        let (j, w) = (
            (x.floor() as usize).min(k - 2),
            x - x.floor().min((k - 2) as f64),
        );
        let v = (1.0 - w) * f.values[j] + w * f.values[j + 1];
        let c = f.correlation[j][j + 1] * f.stderr[j] * f.stderr[j + 1];
        let var = (1.0 - w).powi(2) * f.stderr[j].powi(2)
            + w * w * f.stderr[j + 1].powi(2)
            + 2.0 * w * (1.0 - w) * c;
        (v, var.max(0.0).sqrt())
    } else if f.names.get(2) == Some(&"n") {
        // D(1/2) = d0 + d1 2^-n: delta method
        let (d1, n) = (f.values[1], f.values[2]);
        let h = 0.5f64.powf(n);
        let g = [1.0, h, d1 * h * 0.5f64.ln()];
        let mut var = 0.0;
        for a in 0..3 {
            for b in 0..3 {
                var += g[a] * g[b] * f.correlation[a][b] * f.stderr[a] * f.stderr[b];
            }
        }
        (f.values[0] + d1 * h, var.max(0.0).sqrt())
    } else if f.names[1] == "beta" {
        // D(1/2) = d0 exp(beta/2): delta method
        let (d0, b) = (f.values[0], f.values[1]);
        let v = d0 * (0.5 * b).exp();
        let (g0, g1) = (v / d0, 0.5 * v);
        let c01 = f.correlation[0][1] * f.stderr[0] * f.stderr[1];
        (
            v,
            (g0 * g0 * f.stderr[0].powi(2) + g1 * g1 * f.stderr[1].powi(2) + 2.0 * g0 * g1 * c01)
                .max(0.0)
                .sqrt(),
        )
    } else {
        let c01 = f.correlation[0][1] * f.stderr[0] * f.stderr[1];
        (
            0.5 * (f.values[0] + f.values[1]),
            0.5 * (f.stderr[0].powi(2) + f.stderr[1].powi(2) + 2.0 * c01)
                .max(0.0)
                .sqrt(),
        )
    }
}

/// Runs `kiln fit`.
pub fn run(a: &Args) -> CmdResult {
    let window_s = match &a.window_s {
        None => None,
        Some(v) if v.len() == 2 => Some((v[0], v[1])),
        Some(v) => {
            return Err(input(format!(
                "invalid `--window-s` = {v:?}: allowed two times t_min,t_max"
            )))
        }
    };
    let sampling = match a.sampling {
        SamplingArg::SliceAverages => norm::Sampling::SliceAverages,
        SamplingArg::PointValues => norm::Sampling::PointValues,
    };
    check_flags(a)?;
    let mut p = Profiles::read(&a.profiles)?;
    if let (Some((t0, t1)), false) = (window_s, a.method == Method::Norm) {
        // the other methods fit the profiles in the window (the step at
        // t = 0 stays their initial state)
        if !(t0.is_finite() && t1.is_finite() && t0 < t1) {
            return Err(input(format!(
                "invalid `--window-s` = {t0},{t1}: allowed t_min < t_max"
            )));
        }
        let keep: Vec<usize> = (0..p.times_s.len())
            .filter(|&k| p.times_s[k] >= t0 - 1e-9 && p.times_s[k] <= t1 + 1e-9)
            .collect();
        if keep.len() < 2 {
            return Err(input(format!(
                "invalid `--window-s` = {t0},{t1}: it holds {} of the data's times (from {} to {} s); allowed a window with at least two",
                keep.len(),
                p.times_s.first().copied().unwrap_or(f64::NAN),
                p.times_s.last().copied().unwrap_or(f64::NAN)
            )));
        }
        p.times_s = keep.iter().map(|&k| p.times_s[k]).collect();
        p.c = keep.iter().map(|&k| p.c[k].clone()).collect();
    }
    let data = SliceData::from_profiles(&p, a.length_cm)?;
    if let Some(w) = a.omega_rpm {
        if !(w.is_finite() && w > 0.0) {
            return Err(input(format!(
                "invalid `--omega-rpm` = {w}: allowed a speed > 0 rpm"
            )));
        }
    }
    let summary = DataSummary::of(&p, &data, a.length_cm.is_none());
    if !a.json {
        summary.print();
    }
    let diag = Diag::of(&data, sampling, a, summary);
    if let Some(out) = &a.out {
        let f = kiln_pipeline::process::fit_profiles(&p, data.length_m * 1e2, out)?;
        eprintln!(
            "kiln fit: the reduced model ({}) in {}; predict with: kiln predict {} --until 600 --out DIR",
            f.model.describe(),
            out.join("model.json").display(),
            out.join("model.json").display()
        );
    }
    if a.method == Method::Fv {
        let (diffusion, drift) = (a.diffusion, a.drift);
        let slices = data.c[0].len();
        let cells = a.cells.unwrap_or((40 * slices).max(200));
        let d0 = norm::fit(&data, &NormOptions::default())
            .map(|f| f.d_m2_s * 1e4)
            .ok()
            .filter(|d| d.is_finite() && *d > 0.0)
            .unwrap_or(0.02)
            .clamp(3e-3, 0.3);
        let spec = fv::FvSpec {
            diffusion,
            drift,
            fit_t0: a.t0,
            cells,
            sampling,
            drift_width_cm: a.drift_width_cm,
        };
        let f = fv::fit(&data, spec, d0)?;
        // d_cm2_s: the single D, or D at C = 1/2 for the forms with several parameters
        let (d, d_se) = fv_d_half(&f);
        let mut bnames: Vec<&str> = vec!["d_cm2_s"];
        bnames.extend(f.names.iter().copied().filter(|n| *n != "d_cm2_s"));
        let start = d;
        let t0_start = if a.t0 {
            f.values[f.values.len() - 1]
        } else {
            0.0
        };
        let boot = bootstrap(a, &data, &bnames, &f.residuals, |s| {
            let g = fv::fit_near(s, spec, start, t0_start)?;
            let mut v = vec![fv_d_half(&g).0];
            v.extend(
                g.names
                    .iter()
                    .zip(&g.values)
                    .filter(|(n, _)| **n != "d_cm2_s")
                    .map(|(_, x)| *x),
            );
            Ok(v)
        })?;
        if a.json {
            let mut fields = vec![
                "\"method\":\"fv\"".to_string(),
                format!("\"diffusion\":\"{}\"", a.diffusion.name()),
                format!("\"drift\":\"{}\"", a.drift.name()),
                format!("\"d_cm2_s\":{d:e}"),
                format!("\"d_stderr_cm2_s\":{d_se:e}"),
            ];
            for (i, name) in f.names.iter().enumerate() {
                if *name != "d_cm2_s" {
                    fields.push(format!("\"{name}\":{:e}", f.values[i]));
                    fields.push(format!("\"{name}_stderr\":{:e}", f.stderr[i]));
                }
            }
            for i in 0..f.names.len() {
                for j in i + 1..f.names.len() {
                    fields.push(format!(
                        "\"corr_{}_{}\":{:.6}",
                        f.names[i], f.names[j], f.correlation[i][j]
                    ));
                }
            }
            fields.push(format!("\"rss\":{:e},\"points\":{},\"aic\":{:.6},\"bic\":{:.6},\"iterations\":{},\"cells\":{cells}", f.rss, f.points, f.aic, f.bic, f.iterations));
            let w: Vec<String> = f
                .warnings
                .iter()
                .map(|w| format!("\"{}\"", w.replace('"', "'")))
                .collect();
            fields.push(format!("\"warnings\":[{}]", w.join(",")));
            fields.extend(diag.with(bootstrap_json(&boot, &bnames)));
            println!("{{{}}}", fields.join(","));
        } else {
            println!(
                "finite-volume fit (kiln-pde, {cells} cells; {} points, {} LM iterations):",
                f.points, f.iterations
            );
            for (i, name) in f.names.iter().enumerate() {
                println!(
                    "  {name:<10} = {} +- {}",
                    sig(f.values[i]),
                    sig(f.stderr[i])
                );
            }
            println!("  AIC {:.2}, BIC {:.2}, RSS {:.4e}", f.aic, f.bic, f.rss);
            bootstrap_text(&boot, &bnames);
            for w in &f.warnings {
                println!("  warning: {w}");
            }
        }
        diag.print(a);
        return Ok(());
    }
    if a.method == Method::Erf {
        let d0 = norm::fit(&data, &NormOptions::default())
            .map(|f| f.d_m2_s)
            .unwrap_or(2e-6);
        let f = erf::fit(&data, sampling, d0, a.t_cut_s, 1e-3)?;
        // residuals of the profiles fitted (before the end caps are felt the
        // exact finite-cylinder solution is the erf one)
        let early: Vec<Vec<f64>> = series::residuals(&data, sampling, f.d_m2_s)?
            .into_iter()
            .zip(&data.times_s)
            .filter(|(_, &t)| t <= f.t_cut_s)
            .map(|(r, _)| r)
            .collect();
        let names = ["d_cm2_s"];
        let boot = bootstrap(a, &data, &names, &early, |s| {
            erf::fit(s, sampling, f.d_m2_s, a.t_cut_s, 1e-3).map(|g| vec![g.d_m2_s * 1e4])
        })?;
        if a.json {
            println!(
                "{{\"method\":\"erf\",\"d_cm2_s\":{:e},\"d_stderr_cm2_s\":{:e},\"sigma\":{:e},\"points\":{},\"t_cut_s\":{},\"length_cm\":{},{}}}",
                f.d_m2_s * 1e4,
                f.d_stderr_m2_s * 1e4,
                f.sigma,
                f.points,
                f.t_cut_s,
                data.length_m * 100.0,
                diag.with(bootstrap_json(&boot, &names)).join(",")
            );
        } else {
            println!(
                "erf method (infinite cylinder, {} points, 0 < t <= {} s{}):",
                f.points,
                f.t_cut_s,
                if a.t_cut_s.is_none() {
                    ", cut-off before the end caps are felt"
                } else {
                    ""
                }
            );
            println!(
                "  D     = {} +- {} cm^2/s",
                sig(f.d_m2_s * 1e4),
                sig(f.d_stderr_m2_s * 1e4)
            );
            println!("  sigma = {:.4e} (residual standard deviation)", f.sigma);
            bootstrap_text(&boot, &names);
        }
        diag.print(a);
        return Ok(());
    }
    if a.method == Method::Series {
        // first guess from the norm method (or a typical value)
        let d0 = norm::fit(&data, &NormOptions::default())
            .map(|f| f.d_m2_s)
            .unwrap_or(2e-6);
        let t0 = std::time::Instant::now();
        let f = series::fit(&data, sampling, d0)?;
        let wall = t0.elapsed().as_secs_f64();
        let names = ["d_cm2_s"];
        let r = series::residuals(&data, sampling, f.d_m2_s)?;
        let boot = bootstrap(a, &data, &names, &r, |s| {
            series::fit(s, sampling, f.d_m2_s).map(|g| vec![g.d_m2_s * 1e4])
        })?;
        if a.json {
            println!(
                "{{\"method\":\"series\",\"d_cm2_s\":{:e},\"d_stderr_cm2_s\":{:e},\"sigma\":{:e},\"points\":{},\"iterations\":{},\"wall_s\":{:e},\"length_cm\":{},{}}}",
                f.d_m2_s * 1e4,
                f.d_stderr_m2_s * 1e4,
                f.sigma,
                f.points,
                f.iterations,
                wall,
                data.length_m * 100.0,
                diag.with(bootstrap_json(&boot, &names)).join(",")
            );
        } else {
            println!("series method ({} points, exact step solution, {} Gauss-Newton iterations, {:.2} ms):", f.points, f.iterations, wall * 1e3);
            println!(
                "  D     = {} +- {} cm^2/s",
                sig(f.d_m2_s * 1e4),
                sig(f.d_stderr_m2_s * 1e4)
            );
            println!("  sigma = {:.4e} (residual standard deviation)", f.sigma);
            bootstrap_text(&boot, &names);
        }
        diag.print(a);
        return Ok(());
    }
    let f = norm::fit(
        &data,
        &NormOptions {
            window_s,
            ..Default::default()
        },
    )?;
    let l = &f.line;
    let (dc, dc_se) = norm::calibrated(&data, &f, sampling)?;
    // residuals of the line in time (one value per profile of the window)
    let r: Vec<Vec<f64>> = norm::squared_norm_ratios(&data)
        .into_iter()
        .filter(|&(t, _)| t >= f.window_s.0 && t <= f.window_s.1)
        .map(|(t, y)| vec![y - l.intercept - l.slope * t.sqrt()])
        .collect();
    let names = ["d_cm2_s", "d_calibrated_cm2_s"];
    let opts = NormOptions {
        window_s,
        ..Default::default()
    };
    let boot = bootstrap(a, &data, &names, &r, |s| {
        let g = norm::fit(s, &opts)?;
        let (c, _) = norm::calibrated(s, &g, sampling)?;
        Ok(vec![g.d_m2_s * 1e4, c * 1e4])
    })?;
    if a.json {
        println!(
            "{{\"method\":\"norm\",\"d_cm2_s\":{:e},\"d_stderr_cm2_s\":{:e},\"d_as_stated_cm2_s\":{:e},\"d_calibrated_cm2_s\":{:e},\"d_calibrated_stderr_cm2_s\":{:e},\"slope_per_sqrt_s\":{:e},\"slope_per_sqrt_s_stderr\":{:e},\"intercept\":{:e},\"intercept_stderr\":{:e},\"correlation_intercept_slope\":{:e},\"t_min_s\":{},\"t_max_s\":{},\"points\":{},\"automatic_window\":{},\"length_cm\":{},\"relation\":\"{}\",{}}}",
            f.d_m2_s * 1e4,
            f.d_stderr_m2_s * 1e4,
            f.d_as_stated_m2_s * 1e4,
            dc * 1e4,
            dc_se * 1e4,
            l.slope,
            l.slope_stderr,
            l.intercept,
            l.intercept_stderr,
            l.correlation,
            f.window_s.0,
            f.window_s.1,
            l.n,
            f.automatic_window,
            data.length_m * 100.0,
            f.relation,
            diag.with(bootstrap_json(&boot, &names)).join(",")
        );
    } else {
        println!(
            "norm method ({} profiles, t = {} to {} s{}):",
            l.n,
            f.window_s.0,
            f.window_s.1,
            if f.automatic_window {
                ", automatic window"
            } else {
                ""
            }
        );
        println!("  relation: {}", f.relation);
        println!(
            "  D           = {} +- {} cm^2/s",
            sig(f.d_m2_s * 1e4),
            sig(f.d_stderr_m2_s * 1e4)
        );
        println!(
            "  slope       = {:.5e} +- {:.2e} per sqrt(s)",
            l.slope, l.slope_stderr
        );
        println!(
            "  intercept   = {:.5} +- {:.5} (correlation with the slope {:.2})",
            l.intercept, l.intercept_stderr, l.correlation
        );
        println!("  calibrated  = {} +- {} cm^2/s (the method's bias for these slices, times and sampling removed; step at z = 0)", sig(dc * 1e4), sig(dc_se * 1e4));
        println!(
            "  the paper's text relation (Eq. short_t applied to ||A||) would give D = {} cm^2/s",
            sig(f.d_as_stated_m2_s * 1e4)
        );
        bootstrap_text(&boot, &names);
    }
    diag.print(a);
    Ok(())
}

/// Flags that only one method reads are refused with the others, so that
/// none is ignored without a word (issue 21, item 6).
fn check_flags(a: &Args) -> CmdResult {
    let mut only_fv = vec![];
    if a.diffusion != fv::DiffusionForm::Constant {
        only_fv.push("--diffusion");
    }
    if a.drift != fv::DriftForm::None {
        only_fv.push("--drift");
    }
    if a.drift_width_cm.is_some() {
        only_fv.push("--drift-width-cm");
    }
    if a.t0 {
        only_fv.push("--t0");
    }
    if a.cells.is_some() {
        only_fv.push("--cells");
    }
    let method = clap::ValueEnum::to_possible_value(&a.method).map(|v| v.get_name().to_string());
    let method = method.unwrap_or_default();
    if a.method != Method::Fv && !only_fv.is_empty() {
        return Err(input(format!(
            "{} appl{} to --method fv only, not to --method {method}",
            only_fv.join(", "),
            if only_fv.len() == 1 { "ies" } else { "y" }
        )));
    }
    if a.method != Method::Erf && a.t_cut_s.is_some() {
        return Err(input(format!(
            "--t-cut-s applies to --method erf only, not to --method {method} (use --window-s)"
        )));
    }
    if a.block.is_some() && a.bootstrap == 0 {
        return Err(input(
            "--block sets the bootstrap's block length: give --bootstrap N too".into(),
        ));
    }
    Ok(())
}

/// What the data are, as kiln read them: echoed before any result so that
/// a unit or a layout read wrongly is seen (issue 21, item 6).
struct DataSummary {
    slices: usize,
    spacing_cm: f64,
    length_cm: f64,
    length_inferred: bool,
    times: usize,
    t_span_s: (f64, f64),
    c_range: (f64, f64),
}

impl DataSummary {
    fn of(p: &Profiles, data: &SliceData, length_inferred: bool) -> DataSummary {
        let n = p.z_cm.len();
        let (lo, hi) =
            p.c.iter()
                .flatten()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &c| {
                    (a.min(c), b.max(c))
                });
        DataSummary {
            slices: n,
            spacing_cm: (p.z_cm[n - 1] - p.z_cm[0]) / (n - 1) as f64,
            length_cm: data.length_m * 1e2,
            length_inferred,
            times: p.times_s.len(),
            t_span_s: (p.times_s[0], p.times_s[p.times_s.len() - 1]),
            c_range: (lo, hi),
        }
    }

    fn print(&self) {
        println!(
            "data: {} slices {} cm apart, L = {} cm ({}), {} times from {} to {} s, c from {} to {}",
            self.slices,
            sig(self.spacing_cm),
            sig(self.length_cm),
            if self.length_inferred {
                "inferred from the slice centres"
            } else {
                "--length-cm"
            },
            self.times,
            self.t_span_s.0,
            self.t_span_s.1,
            sig(self.c_range.0),
            sig(self.c_range.1)
        );
        if !(1.0..=1e4).contains(&self.length_cm) {
            println!(
                "  warning: a cylinder {} cm long: is z in cm? (a column z_mm or z_m is converted)",
                sig(self.length_cm)
            );
        }
    }

    fn json(&self) -> String {
        format!(
            "\"data\":{{\"slices\":{},\"spacing_cm\":{:e},\"length_cm\":{:e},\"length_inferred\":{},\"times\":{},\"t_min_s\":{:e},\"t_max_s\":{:e},\"c_min\":{:e},\"c_max\":{:e}}}",
            self.slices,
            self.spacing_cm,
            self.length_cm,
            self.length_inferred,
            self.times,
            self.t_span_s.0,
            self.t_span_s.1,
            self.c_range.0,
            self.c_range.1
        )
    }
}

/// `x` with four significant digits, in plain notation between 1e-4 and
/// 1e6 (a D of 2.2e-6 cm^2/s is not printed as 0.00000).
fn sig(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".into()
    } else if (1e-4..1e6).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// What `kiln fit` reports beside every method, unasked: the interface's
/// growth exponent and local D on windows, and whether a constant D
/// depends on the fit window (kiln-fits' `growth`).
struct Diag {
    d: kiln_fits::growth::Diagnostics,
    omega_rpm: Option<f64>,
    data: DataSummary,
}

impl Diag {
    /// Resamples of the diagnostics' bootstrap (the method's own
    /// `--bootstrap` when given, at most 200).
    fn of(data: &SliceData, sampling: norm::Sampling, a: &Args, summary: DataSummary) -> Diag {
        let resamples = if a.bootstrap > 0 {
            a.bootstrap.min(200)
        } else {
            32
        };
        Diag {
            d: kiln_fits::growth::diagnostics(data, sampling, resamples, BOOTSTRAP_SEED),
            omega_rpm: a.omega_rpm,
            data: summary,
        }
    }

    /// A window in s, and in revolutions when the speed is known.
    fn window(&self, a: f64, b: f64) -> String {
        match self.omega_rpm {
            Some(w) => format!("{a}-{b} s ({:.2}-{:.2} rev)", a * w / 60.0, b * w / 60.0),
            None => format!("{a}-{b} s"),
        }
    }

    /// The JSON fields `growth` and `window_stability` after `fields`.
    fn with(&self, mut fields: Vec<String>) -> Vec<String> {
        fields.push(self.data.json());
        let g: Vec<String> = self
            .d
            .growth
            .iter()
            .map(|w| {
                format!(
                    "{{\"t_min_s\":{},\"t_max_s\":{},\"t0_s\":{:e},\"profiles\":{},\"alpha\":{:e},\"alpha_stderr\":{:e},\"d_local_cm2_s\":{:e},\"d_local_stderr_cm2_s\":{:e}}}",
                    w.window_s.0,
                    w.window_s.1,
                    w.t0_s,
                    w.profiles,
                    w.alpha,
                    w.alpha_stderr,
                    w.d_local_m2_s * 1e4,
                    w.d_local_stderr_m2_s * 1e4
                )
            })
            .collect();
        fields.push(format!("\"growth\":[{}]", g.join(",")));
        fields.push(match &self.d.stability {
            None => "\"window_stability\":null".into(),
            Some(s) => format!(
                "\"window_stability\":{{\"windows\":[{}],\"worst_z\":{:e},\"depends_on_window\":{}}}",
                s.windows
                    .iter()
                    .map(|w| format!(
                        "{{\"t_max_s\":{},\"d_cm2_s\":{:e},\"d_stderr_cm2_s\":{:e}}}",
                        w.t_end_s,
                        w.d_m2_s * 1e4,
                        w.d_stderr_m2_s * 1e4
                    ))
                    .collect::<Vec<_>>()
                    .join(","),
                s.worst_z,
                s.depends_on_window
            ),
        });
        fields
    }

    /// The text lines (not with --json).
    fn print(&self, a: &Args) {
        if a.json {
            return;
        }
        println!(
            "diagnostics (block bootstrap, {} resamples, blocks of up to {} profiles, at most a third of a window's){}:",
            self.d.resamples,
            self.d.block,
            self.d
                .growth
                .first()
                .map(|w| format!("; the flow starts at t0 = {:.2} s, alpha is measured in t - t0", w.t0_s))
                .unwrap_or_default()
        );
        if self.d.growth.is_empty() {
            println!("  growth of the interface: too few profiles with a width to measure it");
        }
        for w in &self.d.growth {
            println!(
                "  growth sigma^2 ~ t^alpha on {}: alpha = {:.2} +- {:.2}, local D = {:.4} +- {:.4} cm^2/s{}",
                self.window(w.window_s.0, w.window_s.1),
                w.alpha,
                w.alpha_stderr,
                w.d_local_m2_s * 1e4,
                w.d_local_stderr_m2_s * 1e4,
                if w.alpha < 1.0 - 3.0 * w.alpha_stderr.max(0.02) {
                    " (slower than normal diffusion)"
                } else {
                    ""
                }
            );
        }
        match &self.d.stability {
            Some(s) => println!("  {}", s.describe()),
            None => println!("  window dependence of D: too few profiles to measure it"),
        }
    }
}
