//! `kiln sweep`: parameter sweeps as independent, resumable points (each a
//! `kiln run` folder), run in parallel on the local cores and split across
//! machines with `--shard i/n`; `kiln sweep --collect DIR` gathers the
//! fitted D of every point and fits the trend (D(mu), D(Omega), D(rho)),
//! drawn beside the paper's digitized data.
//!
//! The sweep file (TOML):
//!
//! ```toml
//! scene = "demo"              # "demo" (embedded) or a scene file, relative to this file
//! parameter = "omega_rpm"     # mu | omega_rpm | density_ratio | fill_fraction
//! values = [10.0, 15.0, 20.0]
//! duration_s = 4.0            # optional: override the scene's
//! until_s = 600.0             # optional: the prediction's horizon
//! ```
//!
//! `mu` is the first (small) species' friction, `density_ratio` its density
//! over the second species'. Points that vary mu, Omega or the density start
//! from one settled bed (`DIR/settled.ckpt`), so that they differ in the
//! parameter only.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::{anyhow, Context, Result};
use kiln_dem::Scene;
use serde::{Deserialize, Serialize};

use crate::dem_cmd::dem_err;
use crate::figures::{chart_svg, range, write_svg, Axes, Series};
use crate::{failed, input, CmdError, CmdResult};

/// Flags of `kiln sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The sweep file (TOML).
    #[arg(required_unless_present = "collect")]
    pub sweep: Option<PathBuf>,
    /// Output folder (one `point_NNN` folder per value).
    #[arg(long, required_unless_present = "collect")]
    pub out: Option<PathBuf>,
    /// Run only the points k with k % n == i (e.g. 0/4 .. 3/4 on four machines).
    #[arg(long)]
    pub shard: Option<String>,
    /// Points run at the same time (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Gather the points of a sweep folder and fit the trend.
    #[arg(long, conflicts_with_all = ["sweep", "shard"])]
    pub collect: Option<PathBuf>,
    /// No per-point messages.
    #[arg(long)]
    pub quiet: bool,
}

/// The sweep file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// "demo" or a scene path.
    pub scene: String,
    /// The swept parameter.
    pub parameter: String,
    /// Its values.
    pub values: Vec<f64>,
    /// Override of the scene's duration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Prediction horizon.
    #[serde(default = "default_until")]
    pub until_s: f64,
}

fn default_until() -> f64 {
    600.0
}

const PARAMETERS: &str = "mu | omega_rpm | density_ratio | fill_fraction";

fn base_scene(sw: &SweepFile, dir: &Path) -> Result<Scene, CmdError> {
    let sc = if sw.scene == "demo" {
        Scene::demo()
    } else {
        let p = dir.join(&sw.scene);
        Scene::read(&p).map_err(dem_err)?
    };
    Ok(sc)
}

/// The scene of one point.
fn point_scene(base: &Scene, sw: &SweepFile, v: f64) -> Result<Scene, CmdError> {
    let mut f = base.file.clone();
    match sw.parameter.as_str() {
        "mu" => f.species[0].mu = v,
        "omega_rpm" => f.drum.omega_rpm = v,
        "density_ratio" => {
            let rho_l = f.species.get(1).map(|s| s.density_kg_m3).ok_or_else(|| {
                input("invalid `parameter` = density_ratio: the scene has one species".into())
            })?;
            f.species[0].density_kg_m3 = v * rho_l
        }
        "fill_fraction" => f.fill.fill_fraction = Some(v),
        o => {
            return Err(input(format!(
                "invalid `parameter` = {o}: allowed {PARAMETERS}"
            )))
        }
    }
    if let Some(d) = sw.duration_s {
        f.time.duration_s = d;
    }
    Scene::from_file(f).map_err(|e| input(format!("sweep value {v} of `{}`: {e}", sw.parameter)))
}

fn read_sweep(path: &Path) -> Result<SweepFile, CmdError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| input(format!("{}: {e}", path.display())))?;
    let sw: SweepFile = toml::from_str(&text)
        .map_err(|e| input(format!("{}: {}", path.display(), e.to_string().trim_end())))?;
    if sw.values.is_empty() {
        return Err(input(
            "invalid `values` = []: allowed at least one value".into(),
        ));
    }
    if !(sw.until_s.is_finite() && sw.until_s > 0.0) {
        return Err(input(format!(
            "invalid `until_s` = {}: allowed a time > 0 s",
            sw.until_s
        )));
    }
    Ok(sw)
}

fn parse_shard(s: &Option<String>) -> Result<(usize, usize), CmdError> {
    let Some(s) = s else { return Ok((0, 1)) };
    let bad = || {
        input(format!(
            "invalid `--shard` = {s}: allowed i/n with 0 <= i < n"
        ))
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// `kiln sweep`.
pub fn run(a: &Args) -> CmdResult {
    if let Some(dir) = &a.collect {
        return collect(dir);
    }
    let (path, out) = (a.sweep.as_ref().unwrap(), a.out.as_ref().unwrap());
    let sw = read_sweep(path)?;
    let (shard, shards) = parse_shard(&a.shard)?;
    let base_dir = path.parent().unwrap_or(Path::new("."));
    let base = base_scene(&sw, base_dir)?;
    let scenes: Vec<Scene> = sw
        .values
        .iter()
        .map(|&v| point_scene(&base, &sw, v))
        .collect::<Result<_, _>>()?;
    std::fs::create_dir_all(out).map_err(|e| failed(e.into()))?;
    // The sweep as run (its scene embedded), for --collect and for repeating it.
    let mut record = sw.clone();
    record.scene = "base_scene.toml".into();
    kiln_pde::file::write_atomic(&out.join("base_scene.toml"), base.to_toml().as_bytes())
        .map_err(|e| failed(anyhow!("{e}")))?;
    kiln_pde::file::write_atomic(
        &out.join("sweep.toml"),
        toml::to_string(&record).expect("toml").as_bytes(),
    )
    .map_err(|e| failed(anyhow!("{e}")))?;

    // One settled bed for every point, unless the fill changes the particles
    // (or the scene does not settle).
    let settled = if sw.parameter != "fill_fraction" && base.file.fill.settle_s > 0.0 {
        let p = out.join("settled.ckpt");
        if !p.exists() {
            let mut f = base.file.clone();
            f.time.duration_s = f.output.profiles_every_s;
            f.output = kiln_dem::scene::OutputSpec {
                profiles_every_s: f.output.profiles_every_s,
                ..Default::default()
            };
            let sc = Scene::from_file(f).map_err(dem_err)?;
            let tmp = out.join("settle");
            kiln_dem::run(sc, &tmp, &kiln_dem::RunOptions::default(), &mut |_| {})
                .map_err(dem_err)?;
            std::fs::rename(tmp.join("settled.ckpt"), &p).map_err(|e| failed(e.into()))?;
            let _ = std::fs::remove_dir_all(&tmp);
        }
        Some(p)
    } else {
        None
    };

    let mine: Vec<usize> = (0..scenes.len()).filter(|k| k % shards == shard).collect();
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let jobs = a.jobs.unwrap_or(cores).clamp(1, mine.len().max(1));
    let threads = (cores / jobs).max(1);
    let next = AtomicUsize::new(0);
    let errors = Mutex::new(vec![]);
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let n = next.fetch_add(1, Ordering::SeqCst);
                let Some(&k) = mine.get(n) else { break };
                let dir = out.join(format!("point_{k:03}"));
                if let Err(e) = run_point(&scenes[k], &dir, threads, settled.as_deref(), sw.until_s)
                {
                    errors.lock().unwrap().push(format!(
                        "point {k} ({} = {}): {e:#}",
                        sw.parameter, sw.values[k]
                    ));
                } else if !a.quiet {
                    eprintln!(
                        "kiln sweep: point {k} ({} = {}) done in {}",
                        sw.parameter,
                        sw.values[k],
                        dir.display()
                    );
                }
            });
        }
    });
    let errors = errors.into_inner().unwrap();
    if !errors.is_empty() {
        return Err(failed(anyhow!("{}", errors.join("; "))));
    }
    println!(
        "kiln sweep: {} of {} points (shard {shard}/{shards}) in {}; gather with: kiln sweep --collect {}",
        mine.len(),
        scenes.len(),
        out.display(),
        out.display()
    );
    Ok(())
}

fn run_point(
    sc: &Scene,
    dir: &Path,
    threads: usize,
    settled: Option<&Path>,
    until: f64,
) -> Result<()> {
    if dir.join("model.json").exists() && dir.join("run.json").exists() {
        return Ok(()); // done before
    }
    let resume = dir.join("checkpoint.ckpt").exists();
    let opts = kiln_dem::RunOptions {
        threads,
        resume,
        settled: if resume {
            None
        } else {
            settled.map(Path::to_path_buf)
        },
        ..Default::default()
    };
    kiln_dem::run(sc.clone(), dir, &opts, &mut |_| {}).map_err(|e| anyhow!("{e}"))?;
    crate::run_cmd::figures_for_run(dir, until, true)?;
    Ok(())
}

/// One row of trends.csv.
#[derive(Debug, Clone, Serialize)]
pub struct TrendRow {
    /// The parameter's value.
    pub value: f64,
    /// D of the reduced model.
    pub d_cm2_s: f64,
    /// Its standard error.
    pub d_stderr_cm2_s: f64,
    /// t0.
    pub t0_s: f64,
    /// D by the paper's norm method.
    pub d_norm_cm2_s: f64,
    /// Radial segregation q at the end of the run (segregation.csv), NaN if not measured.
    pub q_final: f64,
    /// Dynamic angle of repose over the central slices (all but the three at
    /// each end, as the paper's 16 of 22), NaN if not measured.
    pub angle_central_deg: f64,
}

fn last_q(path: &Path) -> f64 {
    crate::run_cmd::rows(path, &["q"])
        .ok()
        .and_then(|r| r.last().map(|r| crate::run_cmd::num(&r[0])))
        .unwrap_or(f64::NAN)
}

fn central_angle(path: &Path) -> f64 {
    let Ok(r) = crate::run_cmd::rows(path, &["angle_deg"]) else {
        return f64::NAN;
    };
    let a: Vec<f64> = r.iter().map(|r| crate::run_cmd::num(&r[0])).collect();
    let cut = if a.len() > 8 { 3 } else { 0 };
    let mid: Vec<f64> = a[cut..a.len() - cut]
        .iter()
        .copied()
        .filter(|v: &f64| v.is_finite())
        .collect();
    if mid.is_empty() {
        f64::NAN
    } else {
        mid.iter().sum::<f64>() / mid.len() as f64
    }
}

fn collect(dir: &Path) -> CmdResult {
    let sw = read_sweep(&dir.join("sweep.toml"))?;
    let mut rows = vec![];
    let mut missing = vec![];
    for (k, &v) in sw.values.iter().enumerate() {
        let p = dir.join(format!("point_{k:03}/model.json"));
        match crate::pipeline::ReducedModel::read(&p) {
            Ok(m) => rows.push(TrendRow {
                value: v,
                d_cm2_s: m.d_cm2_s.value,
                d_stderr_cm2_s: m.d_cm2_s.stderr,
                t0_s: m.t0_s.value,
                d_norm_cm2_s: m.d_norm_cm2_s.map(|e| e.value).unwrap_or(f64::NAN),
                q_final: last_q(&dir.join(format!("point_{k:03}/segregation.csv"))),
                angle_central_deg: central_angle(
                    &dir.join(format!("point_{k:03}/angles_mean.csv")),
                ),
            }),
            Err(_) => missing.push(k),
        }
    }
    if rows.is_empty() {
        return Err(input(format!(
            "{}: no point has a model.json yet",
            dir.display()
        )));
    }
    let mut csv =
        String::from("value,d_cm2_s,d_stderr_cm2_s,t0_s,d_norm_cm2_s,q_final,angle_central_deg\n");
    for r in &rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.value,
            r.d_cm2_s,
            r.d_stderr_cm2_s,
            r.t0_s,
            r.d_norm_cm2_s,
            r.q_final,
            r.angle_central_deg
        ));
    }
    kiln_pde::file::write_atomic(&dir.join("trends.csv"), csv.as_bytes())
        .map_err(|e| failed(anyhow!("{e}")))?;
    let svg = trend_svg(&sw.parameter, &rows).map_err(failed)?;
    let name = format!("dep_{}.svg", sw.parameter);
    write_svg(&dir.join(&name), &svg).map_err(failed)?;
    let x: Vec<f64> = rows.iter().map(|r| r.value).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.d_cm2_s).collect();
    let mut summary = vec![format!(
        "{} points of {} collected; missing: {:?}",
        rows.len(),
        sw.values.len(),
        missing
    )];
    let mut fits = serde_json::Map::new();
    if rows.len() >= 2 {
        if let Ok(l) = kiln_fits::trends::line(&x, &y) {
            summary.push(format!(
                "D = {:.4} + {:.4} x (stderr {:.4}, {:.4})",
                l.values[0], l.values[1], l.stderr[0], l.stderr[1]
            ));
            fits.insert("line".into(), serde_json::json!({"names": l.names, "values": l.values, "stderr": l.stderr, "aic": l.aic}));
        }
        if sw.parameter == "omega_rpm" {
            if let Ok(l) = kiln_fits::trends::through_origin(&x, &y) {
                summary.push(format!(
                    "Hogg's line through the origin: D = {:.3e} Omega (paper: {:.3e})",
                    l.values[0],
                    crate::paper::FIG_DEP_OMEGA_SLOPE
                ));
                fits.insert("through_origin".into(), serde_json::json!({"names": l.names, "values": l.values, "stderr": l.stderr, "aic": l.aic}));
            }
        }
    }
    if rows.len() >= 3 {
        if let Ok(q) = kiln_fits::trends::quadratic(&x, &y) {
            if sw.parameter == "omega_rpm" {
                if let Ok(h) = kiln_fits::trends::through_origin(&x, &y) {
                    let best = if h.aic <= q.aic {
                        "Hogg's line through the origin"
                    } else {
                        "the quadratic"
                    };
                    summary.push(format!(
                        "AIC: line through the origin {:.2}, quadratic {:.2}: the data support {best}",
                        h.aic, q.aic
                    ));
                }
            }
            fits.insert("quadratic".into(), serde_json::json!({"names": q.names, "values": q.values, "stderr": q.stderr, "aic": q.aic}));
        }
        if sw.parameter == "density_ratio" {
            if let Ok(c) = kiln_fits::trends::abs_power(&x, &y) {
                summary.push(format!(
                    "D = {} (the paper's inset form D0 + a |rho/rho_l - 1|^b)",
                    c.names
                        .iter()
                        .zip(&c.values)
                        .map(|(n, v)| format!("{n} {v:.4}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
                fits.insert("abs_power".into(), serde_json::json!({"names": c.names, "values": c.values, "stderr": c.stderr, "aic": c.aic}));
            }
        }
    }
    kiln_pde::file::write_atomic(
        &dir.join("trends.json"),
        serde_json::to_string_pretty(&serde_json::json!({"parameter": sw.parameter, "rows": rows, "fits": fits, "missing_points": missing}))
            .expect("json")
            .as_bytes(),
    )
    .map_err(|e| failed(anyhow!("{e}")))?;
    let mut figs = vec![(name.clone(), format!("D of the reduced model against {} (points with standard errors), with the paper's digitized data where it has them.", sw.parameter))];
    let q_of: fn(&TrendRow) -> f64 = |r| r.q_final;
    let angle_of: fn(&TrendRow) -> f64 = |r| r.angle_central_deg;
    for (what, get, paper, file, caption) in [
        (
            "q at the end of the run",
            q_of,
            if sw.parameter == "density_ratio" { crate::paper::FIG_DEP_RHO_Q } else { "" },
            format!("dep_{}_q.svg", sw.parameter),
            format!("Radial segregation q at the end of each run against {} (for the density ratio beside the paper's q_inf, Fig. dep_rho(b)).", sw.parameter),
        ),
        (
            "dynamic angle of repose, central slices (degrees)",
            angle_of,
            "",
            format!("dep_{}_angle.svg", sw.parameter),
            format!("Dynamic angle of repose over the central slices against {} (Figs. conc_z, conc_c).", sw.parameter),
        ),
    ] {
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.value, get(r))).filter(|p| p.1.is_finite()).collect();
        if pts.is_empty() {
            continue;
        }
        let paper_pts = crate::paper::columns(paper, 0, 1);
        let mut series = vec![Series { label: "kiln".into(), points: pts.clone(), colour: 0, markers: true, dashed: false }];
        if !paper_pts.is_empty() {
            series.push(Series { label: "the paper (digitized)".into(), points: paper_pts.clone(), colour: 1, markers: true, dashed: false });
        }
        let axes = Axes {
            title: format!("{what} against {}", sw.parameter),
            x_label: sw.parameter.clone(),
            y_label: what.into(),
            x: range(pts.iter().chain(&paper_pts).map(|p| p.0), false),
            y: range(pts.iter().chain(&paper_pts).map(|p| p.1), false),
            log_x: false,
            log_y: false,
            legend: plotters::prelude::SeriesLabelPosition::UpperLeft,
        };
        write_svg(&dir.join(&file), &chart_svg(&axes, &series, None).map_err(failed)?).map_err(failed)?;
        figs.push((file, caption));
    }
    crate::report::index_html(
        dir,
        &format!("kiln sweep over {}", sw.parameter),
        &summary,
        &figs,
    )
    .map_err(failed)?;
    println!(
        "kiln sweep --collect: {} points; wrote trends.csv, trends.json, {name}, index.html in {}",
        rows.len(),
        dir.display()
    );
    for s in &summary {
        println!("  {s}");
    }
    Ok(())
}

fn trend_svg(parameter: &str, rows: &[TrendRow]) -> Result<String> {
    let mut series = vec![Series {
        label: "kiln (reduced model fitted to the DEM)".into(),
        points: rows.iter().map(|r| (r.value, r.d_cm2_s)).collect(),
        colour: 0,
        markers: true,
        dashed: false,
    }];
    for r in rows {
        series.push(Series {
            label: String::new(),
            points: vec![
                (r.value, r.d_cm2_s - r.d_stderr_cm2_s),
                (r.value, r.d_cm2_s + r.d_stderr_cm2_s),
            ],
            colour: 0,
            markers: false,
            dashed: false,
        });
    }
    // The fitted trends, drawn over the swept range.
    let x: Vec<f64> = rows.iter().map(|r| r.value).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.d_cm2_s).collect();
    let (x0, x1) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
        (a.0.min(v), a.1.max(v))
    });
    let curve = |f: &dyn Fn(f64) -> f64, from: f64| -> Vec<(f64, f64)> {
        (0..=60)
            .map(|k| from + (x1 - from) * k as f64 / 60.0)
            .map(|u| (u, f(u)))
            .collect()
    };
    // (label, points, dashed)
    type Fitted = (String, Vec<(f64, f64)>, bool);
    let mut fits: Vec<Fitted> = vec![];
    if let Ok(l) = kiln_fits::trends::line(&x, &y) {
        let v = l.values.clone();
        fits.push(("line fit".into(), curve(&|u| v[0] + v[1] * u, x0), false));
    }
    if parameter == "omega_rpm" {
        if let Ok(h) = kiln_fits::trends::through_origin(&x, &y) {
            let b = h.values[0];
            fits.push((
                "Hogg: D proportional to Omega".into(),
                curve(&|u| b * u, 0.0),
                true,
            ));
        }
        if let Ok(q) = kiln_fits::trends::quadratic(&x, &y) {
            let v = q.values.clone();
            fits.push((
                "quadratic fit".into(),
                curve(&|u| v[0] + v[1] * u + v[2] * u * u, x0),
                false,
            ));
        }
    }
    if parameter == "density_ratio" {
        if let Ok(c) = kiln_fits::trends::abs_power(&x, &y) {
            let v = c.values.clone();
            fits.push((
                "D0 + a |x - 1|^b".into(),
                curve(&|u| v[0] + v[1] * (u - 1.0).abs().powf(v[2]), x0),
                false,
            ));
        }
    }
    for (k, (label, points, dashed)) in fits.into_iter().enumerate() {
        series.push(Series {
            label,
            points,
            colour: 2 + k,
            markers: false,
            dashed,
        });
    }
    let (paper, x_label, fig) = match parameter {
        "mu" => (
            crate::paper::FIG_DEP_MU,
            "mu of the small particles",
            "Fig. dep_mu",
        ),
        "omega_rpm" => (
            crate::paper::FIG_DEP_OMEGA,
            "Omega (rpm)",
            "Fig. diff_omega",
        ),
        "density_ratio" => (crate::paper::FIG_DEP_RHO, "rho / rho_l", "Fig. dep_rho"),
        _ => ("", "fill fraction", "no figure in the paper"),
    };
    let pts = crate::paper::columns(paper, 0, 1);
    if !pts.is_empty() {
        series.push(Series {
            label: format!("the paper ({fig}, digitized)"),
            points: pts.clone(),
            colour: 1,
            markers: true,
            dashed: false,
        });
    }
    let xs = rows.iter().map(|r| r.value).chain(pts.iter().map(|p| p.0));
    let ys = rows
        .iter()
        .flat_map(|r| [r.d_cm2_s - r.d_stderr_cm2_s, r.d_cm2_s + r.d_stderr_cm2_s])
        .chain(pts.iter().map(|p| p.1));
    let axes = Axes {
        title: format!("D against {parameter} ({fig})"),
        x_label: x_label.into(),
        y_label: "D (cm^2/s)".into(),
        x: range(xs, false),
        y: range(ys, false),
        log_x: false,
        log_y: false,
        legend: plotters::prelude::SeriesLabelPosition::UpperLeft,
    };
    chart_svg(&axes, &series, None).context("trend figure")
}
