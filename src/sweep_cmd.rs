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
//! parameter = "omega_rpm"     # mu | omega_rpm | density_ratio | fill_fraction | seed
//! values = [10.0, 15.0, 20.0]
//! duration_s = 4.0            # optional: override the scene's
//! until_s = 600.0             # optional: the prediction's horizon
//! point_savings = true        # optional: each point's savings.csv (the
//!                             # reduced model's error against the DEM time
//!                             # it saves; as long as the fit again)
//! ```
//!
//! `mu` is the first (small) species' friction, `density_ratio` its density
//! over the second species', `seed` the fill's random seed (an ensemble of
//! realisations of one scene: `--collect` reports the scatter of D between
//! them against the standard errors of one run). Points that vary mu, Omega
//! or the density start from one settled bed (`DIR/settled.ckpt`), so that
//! they differ in the parameter only.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::{anyhow, Context, Result};
use kiln_dem::Scene;
use serde::{Deserialize, Serialize};

use crate::dem_cmd::dem_err;
use crate::figures::{axes_around, chart_svg, curve, range, write_svg, Axes, Series};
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
    /// Whether each point also gets its savings.csv and savings.svg.
    #[serde(default = "default_point_savings")]
    pub point_savings: bool,
}

fn default_point_savings() -> bool {
    true
}

fn default_until() -> f64 {
    600.0
}

const PARAMETERS: &str = "mu | omega_rpm | density_ratio | fill_fraction | seed";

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
        "seed" => {
            if !(v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 9.0e15) {
                return Err(input(format!(
                    "invalid sweep value `seed` = {v}: allowed a whole number >= 0"
                )));
            }
            f.fill.seed = v as u64
        }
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
    crate::pipeline::check_until("until_s", sw.until_s).map_err(input)?;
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
        return collect(dir).map(|_| ());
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
    let settled = if !matches!(sw.parameter.as_str(), "fill_fraction" | "seed")
        && base.file.fill.settle_s > 0.0
    {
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
    // Points done of this shard, with an ETA (hidden with --quiet or off a terminal).
    use std::io::IsTerminal as _;
    let bar = if a.quiet || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(mine.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} points  ETA {eta}")
                .expect("template"),
        );
        b
    };
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let n = next.fetch_add(1, Ordering::SeqCst);
                let Some(&k) = mine.get(n) else { break };
                let dir = out.join(format!("point_{k:03}"));
                if let Err(e) = run_point(&scenes[k], &dir, threads, settled.as_deref(), &sw) {
                    errors.lock().unwrap().push(format!(
                        "point {k} ({} = {}): {e:#}",
                        sw.parameter, sw.values[k]
                    ));
                } else if !a.quiet {
                    bar.suspend(|| {
                        eprintln!(
                            "kiln sweep: point {k} ({} = {}) done in {}",
                            sw.parameter,
                            sw.values[k],
                            dir.display()
                        )
                    });
                }
                bar.inc(1);
            });
        }
    });
    bar.finish_and_clear();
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
    sw: &SweepFile,
) -> Result<()> {
    // done before: index.html is the last file a finished point writes
    if ["model.json", "run.json", "index.html"]
        .iter()
        .all(|f| dir.join(f).exists())
    {
        return Ok(());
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
    crate::run_cmd::figures_for_run(dir, sw.until_s, true, sw.point_savings)?;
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
    /// D's standard error from the block bootstrap over time (NaN if none ran).
    pub d_bootstrap_stderr_cm2_s: f64,
    /// The candidate the point's prediction uses.
    pub selected: String,
    /// Amplitude of the exchange drift `u C (1 - C)` at the interface (the
    /// `constant+exchange` candidate), NaN if it was not fitted.
    pub u_exchange_cm_s: f64,
    /// Its standard error.
    pub u_exchange_stderr_cm_s: f64,
    /// The largest |v| of the microscopic drift over the slices of origin
    /// (all particles, Eq. drift, Fig. micro_3), NaN without trajectories.
    pub v_micro_peak_cm_s: f64,
    /// Delta D_m = max D_m(large) - max D_m(small) (Fig. delta_d), NaN without trajectories.
    pub delta_dm_cm2_s: f64,
    /// Depth of the bed at the drum's centre line from the fill fraction, cm
    /// (h_d of Eq. pressure), NaN when the scene gives particle counts.
    pub h_d_cm: f64,
}

/// D_m(z) and v(z) of all particles of one point (micro.csv).
struct MicroProfile {
    z_cm: Vec<f64>,
    dm_cm2_s: Vec<f64>,
    v_cm_s: Vec<f64>,
}

/// Reads a point's micro.csv: the all-particle D_m(z) and v(z), and
/// Delta D_m between the second (large) and the first (small) species.
fn read_micro(path: &Path, small: &str, large: &str) -> Option<(MicroProfile, f64)> {
    let r = crate::run_cmd::rows(path, &["species", "z_cm", "dm_cm2_s", "v_cm_s"]).ok()?;
    let num = crate::run_cmd::num;
    let of = |sp: &str| -> Vec<&Vec<String>> { r.iter().filter(|r| r[0] == sp).collect() };
    let all = of("all");
    if all.is_empty() {
        return None;
    }
    let max_dm = |sp: &str| {
        of(sp)
            .iter()
            .map(|r| num(&r[2]))
            .filter(|v| v.is_finite())
            .fold(f64::NAN, f64::max)
    };
    Some((
        MicroProfile {
            z_cm: all.iter().map(|r| num(&r[1])).collect(),
            dm_cm2_s: all.iter().map(|r| num(&r[2])).collect(),
            v_cm_s: all.iter().map(|r| num(&r[3])).collect(),
        },
        max_dm(large) - max_dm(small),
    ))
}

/// Depth of a bed filling `fill` of the drum's cross-section at its centre
/// line: the circular segment of area `fill pi R^2` has the angle theta with
/// `theta - sin theta = 2 pi fill` and the depth `R (1 - cos(theta / 2))`.
fn bed_depth(radius: f64, fill: f64) -> f64 {
    let target = 2.0 * std::f64::consts::PI * fill;
    let (mut lo, mut hi) = (0.0, 2.0 * std::f64::consts::PI);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if mid - mid.sin() < target {
            lo = mid
        } else {
            hi = mid
        }
    }
    radius * (1.0 - (0.5 * lo).cos())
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

/// `kiln sweep --collect DIR`: gathers the points, fits the trends, draws
/// the figures and index.html; returns the figures with their captions.
pub fn collect(dir: &Path) -> Result<Vec<(String, String)>, CmdError> {
    let sw = read_sweep(&dir.join("sweep.toml"))?;
    let mut rows = vec![];
    let mut micro = vec![];
    let mut missing = vec![];
    for (k, &v) in sw.values.iter().enumerate() {
        let pd = dir.join(format!("point_{k:03}"));
        let m = match crate::pipeline::ReducedModel::read(&pd.join("model.json")) {
            Ok(m) => m,
            Err(_) => {
                missing.push(k);
                continue;
            }
        };
        let run: serde_json::Value = std::fs::read_to_string(pd.join("run.json"))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or_default();
        let sc = &run["scene"];
        let name = |i: usize| sc["species"][i]["name"].as_str().unwrap_or("").to_string();
        let h_d_cm = match (
            sc["drum"]["radius_mm"].as_f64(),
            sc["fill"]["fill_fraction"].as_f64(),
        ) {
            (Some(r), Some(f)) => bed_depth(r * 0.1, f),
            _ => f64::NAN,
        };
        let mp = read_micro(&pd.join("micro.csv"), &name(0), &name(1));
        let exch = m
            .candidates
            .iter()
            .find(|c| c.name == "constant+exchange")
            .and_then(|c| c.get("u_cm_s"));
        rows.push(TrendRow {
            value: v,
            d_cm2_s: m.d_cm2_s.value,
            d_stderr_cm2_s: m.d_cm2_s.stderr,
            t0_s: m.t0_s.value,
            d_norm_cm2_s: m.d_norm_cm2_s.map(|e| e.value).unwrap_or(f64::NAN),
            q_final: last_q(&pd.join("segregation.csv")),
            angle_central_deg: central_angle(&pd.join("angles_mean.csv")),
            d_bootstrap_stderr_cm2_s: m.d_cm2_s.bootstrap_stderr.unwrap_or(f64::NAN),
            selected: m.selected.clone(),
            u_exchange_cm_s: exch.map(|p| p.value).unwrap_or(f64::NAN),
            u_exchange_stderr_cm_s: exch.map(|p| p.stderr).unwrap_or(f64::NAN),
            v_micro_peak_cm_s: mp
                .as_ref()
                .map(|(p, _)| p.v_cm_s.iter().map(|v| v.abs()).fold(f64::NAN, f64::max))
                .unwrap_or(f64::NAN),
            delta_dm_cm2_s: mp.as_ref().map(|(_, d)| *d).unwrap_or(f64::NAN),
            h_d_cm,
        });
        micro.push((v, mp.map(|(p, _)| p)));
    }
    if rows.is_empty() {
        return Err(input(format!(
            "{}: no point has a model.json yet",
            dir.display()
        )));
    }
    let mut csv = String::from("value,d_cm2_s,d_stderr_cm2_s,t0_s,d_norm_cm2_s,q_final,angle_central_deg,d_bootstrap_stderr_cm2_s,selected,u_exchange_cm_s,u_exchange_stderr_cm_s,v_micro_peak_cm_s,delta_dm_cm2_s,h_d_cm\n");
    for r in &rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.value,
            r.d_cm2_s,
            r.d_stderr_cm2_s,
            r.t0_s,
            r.d_norm_cm2_s,
            r.q_final,
            r.angle_central_deg,
            r.d_bootstrap_stderr_cm2_s,
            r.selected,
            r.u_exchange_cm_s,
            r.u_exchange_stderr_cm_s,
            r.v_micro_peak_cm_s,
            r.delta_dm_cm2_s,
            r.h_d_cm
        ));
    }
    kiln_pde::file::write_atomic(&dir.join("trends.csv"), csv.as_bytes())
        .map_err(|e| failed(anyhow!("{e}")))?;
    // the trends use the points whose D the data determine (trends.csv keeps all)
    let (rows, unusable): (Vec<TrendRow>, Vec<TrendRow>) = rows.into_iter().partition(|r| {
        r.d_cm2_s.is_finite()
            && r.d_cm2_s > 0.0
            && r.d_stderr_cm2_s.is_finite()
            && r.d_stderr_cm2_s > 0.0
            && r.d_stderr_cm2_s < r.d_cm2_s
    });
    if rows.is_empty() {
        return Err(failed(anyhow!(
            "{}: no point's D is determined by its data (see each point's model.json warnings)",
            dir.display()
        )));
    }
    let svg = trend_svg(&sw.parameter, &rows).map_err(failed)?;
    let name = format!("dep_{}.svg", sw.parameter);
    write_svg(&dir.join(&name), &svg).map_err(failed)?;
    let x: Vec<f64> = rows.iter().map(|r| r.value).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.d_cm2_s).collect();
    let mut summary = vec![format!(
        "{} points of {} collected; missing: {:?}",
        rows.len() + unusable.len(),
        sw.values.len(),
        missing
    )];
    if !unusable.is_empty() {
        summary.push(format!(
            "left out of the trends, their D not determined by their data: {} = {:?}",
            sw.parameter,
            unusable.iter().map(|r| r.value).collect::<Vec<_>>()
        ));
    }
    let mut fits = serde_json::Map::new();
    // a seed is not a physical parameter: an ensemble has no trend to fit
    let trend = sw.parameter != "seed";
    if trend && rows.len() == 2 {
        // a line through two points has no residual to estimate its error
        // from: the slope's error is propagated from the points' own
        let (a, b) = (&rows[0], &rows[1]);
        let dx = b.value - a.value;
        if dx != 0.0 {
            let slope = (b.d_cm2_s - a.d_cm2_s) / dx;
            let se = a.d_stderr_cm2_s.hypot(b.d_stderr_cm2_s) / dx.abs();
            // and from their block-bootstrap errors, which see the
            // correlation in time that the Jacobian's do not
            let boot = a.d_bootstrap_stderr_cm2_s.hypot(b.d_bootstrap_stderr_cm2_s) / dx.abs();
            summary.push(format!(
                "two points: dD/d{} = {slope:.4} cm^2/s per unit of {}, +- {se:.4} from the points' Jacobian standard errors ({:.1} of them from zero){}",
                sw.parameter,
                sw.parameter,
                slope.abs() / se,
                if boot.is_finite() {
                    format!(", +- {boot:.4} from their block-bootstrap errors ({:.1} of them from zero)", slope.abs() / boot)
                } else {
                    String::new()
                }
            ));
            fits.insert("two_point_slope".into(), serde_json::json!({"slope": slope, "stderr": se, "bootstrap_stderr": boot.is_finite().then_some(boot)}));
        }
    }
    if trend && rows.len() >= 2 {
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
    if trend && rows.len() >= 3 {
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
    across_runs(&sw.parameter, &rows, &mut summary, &mut fits);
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
    figs.extend(across_runs_figures(dir, &sw.parameter, &rows, &micro).map_err(failed)?);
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
    Ok(figs)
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
    let mut fits: Vec<Series> = vec![];
    if parameter == "seed" {
        // an ensemble: no trend
    } else if let Ok(l) = kiln_fits::trends::line(&x, &y) {
        let v = l.values.clone();
        fits.push(curve("line fit", (x0, x1), 0, false, |u| v[0] + v[1] * u));
    }
    if parameter == "omega_rpm" {
        if let Ok(h) = kiln_fits::trends::through_origin(&x, &y) {
            let b = h.values[0];
            fits.push(curve(
                "Hogg: D proportional to Omega",
                (0.0, x1),
                0,
                true,
                |u| b * u,
            ));
        }
        if let Ok(q) = kiln_fits::trends::quadratic(&x, &y) {
            let v = q.values.clone();
            fits.push(curve("quadratic fit", (x0, x1), 0, false, |u| {
                v[0] + v[1] * u + v[2] * u * u
            }));
        }
    }
    if parameter == "density_ratio" {
        if let Ok(c) = kiln_fits::trends::abs_power(&x, &y) {
            let v = c.values.clone();
            fits.push(curve("D0 + a |x - 1|^b", (x0, x1), 0, false, |u| {
                v[0] + v[1] * (u - 1.0).abs().powf(v[2])
            }));
        }
    }
    for (k, mut f) in fits.into_iter().enumerate() {
        f.colour = 2 + k;
        series.push(f);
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

/// A fitted curve as JSON.
fn curve_json(c: &kiln_fits::trends::Curve) -> serde_json::Value {
    serde_json::json!({"names": c.names, "values": c.values, "stderr": c.stderr, "aic": c.aic})
}

/// The trends that need more than D: the scatter of an ensemble over seeds,
/// Delta D_m against the parameter (Fig. delta_d), and for the density
/// ratio the drift amplitude against the hydrostatic picture of Eq.
/// (pressure), `|u| = K |rho/rho_l - 1| (1 - exp(-h_d / c))`.
fn across_runs(
    parameter: &str,
    rows: &[TrendRow],
    summary: &mut Vec<String>,
    fits: &mut serde_json::Map<String, serde_json::Value>,
) {
    let n = rows.len() as f64;
    if parameter == "seed" && rows.len() >= 2 {
        let mean = rows.iter().map(|r| r.d_cm2_s).sum::<f64>() / n;
        let sd = (rows.iter().map(|r| (r.d_cm2_s - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let jac = rows.iter().map(|r| r.d_stderr_cm2_s).sum::<f64>() / n;
        let boot: Vec<f64> = rows
            .iter()
            .map(|r| r.d_bootstrap_stderr_cm2_s)
            .filter(|v| v.is_finite())
            .collect();
        let boot_mean = boot.iter().sum::<f64>() / boot.len().max(1) as f64;
        summary.push(format!(
            "ensemble of {} seeds: D = {mean:.4} +- {:.4} cm^2/s (mean +- its standard error); the scatter between seeds, {sd:.4}, is {:.1} times one run's Jacobian standard error ({jac:.4}){}",
            rows.len(),
            sd / n.sqrt(),
            sd / jac,
            if boot.is_empty() { String::new() } else { format!(" and {:.1} times its block-bootstrap standard error ({boot_mean:.4})", sd / boot_mean) }
        ));
        fits.insert(
            "ensemble".into(),
            serde_json::json!({"seeds": rows.len(), "d_mean_cm2_s": mean, "d_sd_cm2_s": sd, "d_mean_stderr_cm2_s": sd / n.sqrt(), "jacobian_stderr_mean_cm2_s": jac, "bootstrap_stderr_mean_cm2_s": if boot.is_empty() { None } else { Some(boot_mean) }}),
        );
    }
    let dd: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.value, r.delta_dm_cm2_s))
        .filter(|p| p.1.is_finite())
        .collect();
    if dd.len() >= 3 && parameter != "seed" {
        let (x, y): (Vec<f64>, Vec<f64>) = dd.iter().copied().unzip();
        if let Ok(l) = kiln_fits::trends::line(&x, &y) {
            summary.push(format!(
                "Delta D_m = {:.4} + {:.4} x cm^2/s (Fig. delta_d; the paper's line for the density ratio: {:.4} + {:.4} x)",
                l.values[0],
                l.values[1],
                crate::paper::FIG_DELTA_DM_LINE.0,
                crate::paper::FIG_DELTA_DM_LINE.1
            ));
            fits.insert("delta_dm_line".into(), curve_json(&l));
        }
    }
    if parameter != "density_ratio" {
        return;
    }
    let pts: Vec<&TrendRow> = rows
        .iter()
        .filter(|r| r.u_exchange_cm_s.is_finite())
        .collect();
    if pts.len() < 2 {
        return;
    }
    let x: Vec<f64> = pts.iter().map(|r| (r.value - 1.0).abs()).collect();
    let u: Vec<f64> = pts.iter().map(|r| r.u_exchange_cm_s.abs()).collect();
    if let Ok(l) = kiln_fits::trends::through_origin(&x, &u) {
        summary.push(format!(
            "drift: |u| = {:.4} (+- {:.4}) |rho/rho_l - 1| cm/s (exchange drift at the interface; the hydrostatic picture of Eq. pressure at one depth)",
            l.values[0], l.stderr[0]
        ));
        fits.insert("drift_through_origin".into(), curve_json(&l));
    }
    if pts.len() >= 3 {
        if let Ok(l) = kiln_fits::trends::line(&x, &u) {
            summary.push(format!(
                "drift with an offset: |u| = {:.4} (+- {:.4}) + {:.4} (+- {:.4}) |rho/rho_l - 1| cm/s (the offset: a drift at equal densities, from the sizes alone)",
                l.values[0], l.stderr[0], l.values[1], l.stderr[1]
            ));
            fits.insert("drift_line".into(), curve_json(&l));
        }
    }
    let h: Vec<f64> = pts.iter().map(|r| r.h_d_cm * 1e-2).collect();
    let distinct = h.iter().any(|v| (v - h[0]).abs() > 1e-9);
    if h.iter().all(|v| v.is_finite()) && !distinct {
        summary.push(format!(
            "hydrostatic picture: every run has the bed depth h_d = {:.2} cm, so the slope above is K (1 - exp(-h_d/c)); c needs runs at several fill fractions",
            h[0] * 100.0
        ));
    }
    if pts.len() >= 3 && h.iter().all(|v| v.is_finite()) && distinct {
        if let Ok(c) =
            kiln_fits::trends::hydrostatic(&pts.iter().map(|r| r.value).collect::<Vec<_>>(), &h, &u)
        {
            summary.push(format!(
                "hydrostatic picture: |u| = K |rho/rho_l - 1| (1 - exp(-h_d/c)) with K = {:.4} +- {:.4} cm/s, c = {:.2} +- {:.2} cm",
                c.values[0],
                c.stderr[0],
                c.values[1] * 100.0,
                c.stderr[1] * 100.0
            ));
            fits.insert("drift_hydrostatic".into(), curve_json(&c));
        }
    }
}

/// Figures across the points: D_m(z) and v(z) of every point (Figs. micro_1,
/// micro_3), Delta D_m (Fig. delta_d), the drift amplitude, and for the
/// density ratio Fig. dep_rho with its inset and q (a) and (b).
fn across_runs_figures(
    dir: &Path,
    parameter: &str,
    rows: &[TrendRow],
    micro: &[(f64, Option<MicroProfile>)],
) -> Result<Vec<(String, String)>> {
    use plotters::prelude::SeriesLabelPosition as Pos;
    let mut figs = vec![];
    let rho = parameter == "density_ratio";
    let have: Vec<(f64, &MicroProfile)> = micro
        .iter()
        .filter_map(|(v, m)| m.as_ref().map(|m| (*v, m)))
        .collect();
    if !have.is_empty() {
        for (file, title, ylabel, paper, get, caption) in [
            (
                "micro_1.svg",
                "D_m per slice of origin (Fig. micro_1(a))",
                "D_m (cm^2/s)",
                crate::paper::FIG_MICRO_DM_A,
                (|m: &MicroProfile| m.dm_cm2_s.clone()) as fn(&MicroProfile) -> Vec<f64>,
                format!("Microscopic D_m of all particles per slice of origin for each {parameter} (lines){}.", if rho { ", with the paper's Fig. micro_1(a) (markers)" } else { "" }),
            ),
            (
                "micro_3.svg",
                "Drift velocity per slice of origin (Fig. micro_3(a))",
                "v (cm/s)",
                crate::paper::FIG_MICRO_DRIFT_A,
                (|m: &MicroProfile| m.v_cm_s.clone()) as fn(&MicroProfile) -> Vec<f64>,
                format!("Microscopic drift velocity v of all particles per slice of origin for each {parameter} (lines){}.", if rho { ", with the paper's Fig. micro_3(a) (markers)" } else { "" }),
            ),
        ] {
            let mut series: Vec<Series> = have
                .iter()
                .enumerate()
                .map(|(k, (v, m))| Series {
                    label: format!("kiln, {parameter} = {v}"),
                    points: m.z_cm.iter().copied().zip(get(m)).collect(),
                    colour: k,
                    markers: false,
                    dashed: false,
                })
                .collect();
            if rho {
                for (k, name) in ["0.5", "1.0", "2.0", "4.0"].iter().enumerate() {
                    let p = crate::paper::series_of(paper, name);
                    if !p.is_empty() {
                        // the paper's ratio in the colour of kiln's point at the same ratio
                        let x: f64 = name.parse().unwrap_or(f64::NAN);
                        let colour = have
                            .iter()
                            .position(|(v, _)| (v - x).abs() < 1e-9)
                            .unwrap_or(have.len() + k);
                        series.push(Series {
                            label: format!("paper, rho/rho_l = {name}"),
                            points: p,
                            colour,
                            markers: true,
                            dashed: false,
                        });
                    }
                }
            }
            let axes = axes_around(title, "z of origin (cm)", ylabel, &series, Pos::UpperRight);
            write_svg(&dir.join(file), &chart_svg(&axes, &series, None)?)?;
            figs.push((file.to_string(), caption));
        }
    }
    let dd: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.value, r.delta_dm_cm2_s))
        .filter(|p| p.1.is_finite())
        .collect();
    if !dd.is_empty() {
        let mut series = vec![Series {
            label: "kiln".into(),
            points: dd.clone(),
            colour: 0,
            markers: true,
            dashed: false,
        }];
        let (x, y): (Vec<f64>, Vec<f64>) = dd.iter().copied().unzip();
        let (x0, x1) = (
            x.iter().copied().fold(f64::INFINITY, f64::min),
            x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        if let Ok(l) = kiln_fits::trends::line(&x, &y) {
            series.push(Series {
                label: "line fit".into(),
                points: vec![
                    (x0, l.values[0] + l.values[1] * x0),
                    (x1, l.values[0] + l.values[1] * x1),
                ],
                colour: 2,
                markers: false,
                dashed: false,
            });
        }
        if rho {
            let (a, b) = crate::paper::FIG_DELTA_DM_LINE;
            series.push(Series {
                label: "the paper (Fig. delta_d, digitized)".into(),
                points: crate::paper::columns(crate::paper::FIG_DELTA_DM, 0, 1),
                colour: 1,
                markers: true,
                dashed: false,
            });
            series.push(Series {
                label: "the paper's line".into(),
                points: vec![(0.0, a), (4.49, a + b * 4.49)],
                colour: 1,
                markers: false,
                dashed: true,
            });
        }
        let axes = axes_around(
            format!("Delta D_m against {parameter} (Fig. delta_d)"),
            parameter,
            "max D_m(large) - max D_m(small) (cm^2/s)",
            &series,
            Pos::UpperLeft,
        );
        write_svg(&dir.join("delta_d.svg"), &chart_svg(&axes, &series, None)?)?;
        figs.push(("delta_d.svg".into(), format!("Delta D_m = max D_m(large) - max D_m(small) against {parameter}, with a line fit{} (Fig. delta_d).", if rho { " and the paper's data and line" } else { "" })));
    }
    let drift: Vec<&TrendRow> = rows
        .iter()
        .filter(|r| r.u_exchange_cm_s.is_finite() || r.v_micro_peak_cm_s.is_finite())
        .collect();
    if !drift.is_empty() {
        let mut series = vec![
            Series {
                label: "|u|, exchange drift u C (1 - C) at the interface (FV fit)".into(),
                points: drift
                    .iter()
                    .map(|r| (r.value, r.u_exchange_cm_s.abs()))
                    .collect(),
                colour: 0,
                markers: true,
                dashed: false,
            },
            Series {
                label: "largest |v| of the microscopic drift (Eq. drift)".into(),
                points: drift
                    .iter()
                    .map(|r| (r.value, r.v_micro_peak_cm_s))
                    .collect(),
                colour: 1,
                markers: true,
                dashed: false,
            },
        ];
        for r in &drift {
            series.push(Series {
                label: String::new(),
                points: vec![
                    (r.value, r.u_exchange_cm_s.abs() - r.u_exchange_stderr_cm_s),
                    (r.value, r.u_exchange_cm_s.abs() + r.u_exchange_stderr_cm_s),
                ],
                colour: 0,
                markers: false,
                dashed: false,
            });
        }
        if rho {
            let x: Vec<f64> = drift.iter().map(|r| (r.value - 1.0).abs()).collect();
            let u: Vec<f64> = drift.iter().map(|r| r.u_exchange_cm_s.abs()).collect();
            if let Ok(l) = kiln_fits::trends::through_origin(&x, &u) {
                let (lo, hi) = range(drift.iter().map(|r| r.value), false);
                let k = l.values[0];
                series.push(curve(
                    "hydrostatic picture: K |rho/rho_l - 1|",
                    (lo, hi),
                    2,
                    true,
                    |x| k * (x - 1.0).abs(),
                ));
            }
        }
        let axes = axes_around(
            format!("Drift amplitude against {parameter}"),
            parameter,
            "drift (cm/s)",
            &series,
            Pos::UpperLeft,
        );
        write_svg(&dir.join("drift.svg"), &chart_svg(&axes, &series, None)?)?;
        figs.push(("drift.svg".into(), format!("The drift amplitude at the interface against {parameter}: the exchange drift of the FV candidate with its standard error and the peak of the microscopic drift{}.", if rho { "; dashed, the hydrostatic picture |u| = K |rho/rho_l - 1| (Eq. pressure at one depth)" } else { "" })));
    }
    if rho {
        figs.push(dep_rho_figure(dir, rows, "dep_rho.svg")?);
    }
    Ok(figs)
}

/// Fig. dep_rho as in the paper: (a) D against rho/rho_l with the inset
/// near 1 and its fit D0 + a |x - 1|^b, (b) q at the end of each run beside
/// the paper's q_inf.
pub(crate) fn dep_rho_figure(
    dir: &Path,
    rows: &[TrendRow],
    file: &str,
) -> Result<(String, String)> {
    use crate::figures::{panels_svg, Panel};
    use plotters::prelude::SeriesLabelPosition as Pos;
    let kiln_d: Vec<(f64, f64)> = rows.iter().map(|r| (r.value, r.d_cm2_s)).collect();
    let x: Vec<f64> = rows.iter().map(|r| r.value).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.d_cm2_s).collect();
    let fit = kiln_fits::trends::abs_power(&x, &y).ok();
    let d_series = |lo: f64, hi: f64, paper: &str, paper_fit: Option<&str>| {
        let inside = |p: &(f64, f64)| p.0 >= lo && p.0 <= hi;
        let mut s = vec![
            Series {
                label: "kiln".into(),
                points: kiln_d.iter().copied().filter(inside).collect(),
                colour: 0,
                markers: true,
                dashed: false,
            },
            Series {
                label: "the paper (digitized)".into(),
                points: crate::paper::columns(paper, 0, 1)
                    .into_iter()
                    .filter(inside)
                    .collect(),
                colour: 1,
                markers: true,
                dashed: false,
            },
        ];
        if let Some(c) = &fit {
            let v = c.values.clone();
            s.push(curve("kiln: D0 + a |x - 1|^b", (lo, hi), 2, false, |u| {
                v[0] + v[1] * (u - 1.0).abs().powf(v[2])
            }));
        }
        if let Some(pf) = paper_fit {
            s.push(Series {
                label: "the paper's fit".into(),
                points: crate::paper::columns(pf, 0, 1)
                    .into_iter()
                    .filter(inside)
                    .collect(),
                colour: 1,
                markers: false,
                dashed: true,
            });
        }
        s
    };
    let (lo, hi) = range(
        x.iter().copied().chain(
            crate::paper::columns(crate::paper::FIG_DEP_RHO, 0, 1)
                .iter()
                .map(|p| p.0),
        ),
        false,
    );
    let main = d_series(lo, hi, crate::paper::FIG_DEP_RHO, None);
    let inset = d_series(
        0.4,
        1.6,
        crate::paper::FIG_DEP_RHO_INSET,
        Some(crate::paper::FIG_DEP_RHO_INSET_FIT),
    );
    let ys = |s: &[Series]| range(s.iter().flat_map(|s| s.points.iter().map(|p| p.1)), false);
    let q: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.value, r.q_final))
        .filter(|p| p.1.is_finite())
        .collect();
    let q_paper = crate::paper::columns(crate::paper::FIG_DEP_RHO_Q, 0, 1);
    let q_series = vec![
        Series {
            label: "kiln: q at the end of the run".into(),
            points: q.clone(),
            colour: 0,
            markers: true,
            dashed: false,
        },
        Series {
            label: "the paper: q_inf (digitized)".into(),
            points: q_paper.clone(),
            colour: 1,
            markers: true,
            dashed: false,
        },
    ];
    let panels = [
        Panel {
            axes: Axes {
                title: "(a) D against rho/rho_l".into(),
                x_label: "rho / rho_l".into(),
                y_label: "D (cm^2/s)".into(),
                x: (lo, hi),
                y: ys(&main),
                log_x: false,
                log_y: false,
                legend: Pos::LowerLeft,
            },
            series: main,
            inset: Some((
                Axes {
                    title: "near rho/rho_l = 1".into(),
                    x_label: "rho / rho_l".into(),
                    y_label: "D".into(),
                    x: (0.4, 1.6),
                    y: ys(&inset),
                    log_x: false,
                    log_y: false,
                    legend: Pos::UpperRight,
                },
                inset
                    .into_iter()
                    .map(|s| Series {
                        label: String::new(),
                        ..s
                    })
                    .collect(),
            )),
        },
        Panel {
            axes: Axes {
                title: "(b) radial segregation q".into(),
                x_label: "rho / rho_l".into(),
                y_label: "q".into(),
                x: range(q.iter().chain(&q_paper).map(|p| p.0), false),
                y: range(q.iter().chain(&q_paper).map(|p| p.1), false),
                log_x: false,
                log_y: false,
                legend: Pos::UpperLeft,
            },
            series: q_series,
            inset: None,
        },
    ];
    write_svg(&dir.join(file), &panels_svg(&panels)?)?;
    Ok((file.into(), "Fig. dep_rho: (a) D of the reduced model against rho/rho_l with the paper's data, the fit D0 + a |x - 1|^b, and the inset near rho/rho_l = 1 with the paper's inset and its fit (dashed); (b) the radial segregation q at the end of each run beside the paper's q_inf.".into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(value: f64, d: f64, u: f64, ddm: f64) -> TrendRow {
        TrendRow {
            value,
            d_cm2_s: d,
            d_stderr_cm2_s: 0.001,
            t0_s: 0.5,
            d_norm_cm2_s: d,
            q_final: 0.1 * value,
            angle_central_deg: 30.0,
            d_bootstrap_stderr_cm2_s: 0.003,
            selected: "constant".into(),
            u_exchange_cm_s: u,
            u_exchange_stderr_cm_s: 0.001,
            v_micro_peak_cm_s: 0.5 * u,
            delta_dm_cm2_s: ddm,
            h_d_cm: 2.0,
        }
    }

    #[test]
    fn bed_depth_of_a_circular_segment() {
        assert!((bed_depth(2.0, 0.5) - 2.0).abs() < 1e-12);
        // the area of the segment of depth h, back to the fill fraction
        for f in [0.1, 0.3, 0.7] {
            let (r, h) = (1.5, bed_depth(1.5, f));
            let area = r * r * ((r - h) / r).acos() - (r - h) * (2.0 * r * h - h * h).sqrt();
            assert!((area / (std::f64::consts::PI * r * r) - f).abs() < 1e-12);
        }
    }

    #[test]
    fn trends_across_runs_recover_the_drift_and_the_ensemble_scatter() {
        // issue 5: the drift amplitude against the hydrostatic picture
        let xs = [0.25, 0.5, 0.8, 1.0, 1.5, 2.0, 4.0];
        let rows: Vec<TrendRow> = xs
            .iter()
            .map(|&x| {
                row(
                    x,
                    0.01 + 0.02 * (x - 1.0f64).abs().powf(1.5),
                    0.01 + 0.05 * (x - 1.0f64).abs(),
                    -0.03 + 0.04 * x,
                )
            })
            .collect();
        let (mut summary, mut fits) = (vec![], serde_json::Map::new());
        across_runs("density_ratio", &rows, &mut summary, &mut fits);
        let v = |k: &str, i: usize| fits[k]["values"][i].as_f64().unwrap();
        assert!((v("drift_line", 0) - 0.01).abs() < 1e-9);
        assert!((v("drift_line", 1) - 0.05).abs() < 1e-9);
        assert!((v("delta_dm_line", 1) - 0.04).abs() < 1e-9);
        // one fill depth: the hydrostatic length c is said to be undetermined
        assert!(!fits.contains_key("drift_hydrostatic"));
        assert!(summary.iter().any(|s| s.contains("several fill fractions")));
        // an ensemble over seeds: the scatter against one run's errors
        let seeds: Vec<TrendRow> = [0.030, 0.034, 0.038, 0.042]
            .iter()
            .enumerate()
            .map(|(k, &d)| row(k as f64, d, f64::NAN, f64::NAN))
            .collect();
        let (mut summary, mut fits) = (vec![], serde_json::Map::new());
        across_runs("seed", &seeds, &mut summary, &mut fits);
        let e = &fits["ensemble"];
        let sd = e["d_sd_cm2_s"].as_f64().unwrap();
        assert!((sd - 0.005163977794943222).abs() < 1e-12, "{sd}");
        assert!((e["d_mean_cm2_s"].as_f64().unwrap() - 0.036).abs() < 1e-12);
        assert!(summary[0].contains("times one run's Jacobian"));
    }

    #[test]
    fn figures_across_runs_parse_and_hold_their_points() {
        let dir = std::env::temp_dir().join(format!("kiln_sweep_figs_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let xs = [0.5, 1.0, 2.0, 4.0];
        let rows: Vec<TrendRow> = xs
            .iter()
            .map(|&x| row(x, 0.01 + 0.03 * (x - 1.0f64).abs(), 0.02 * x, 0.01 * x))
            .collect();
        let micro: Vec<(f64, Option<MicroProfile>)> = xs
            .iter()
            .map(|&x| {
                let z: Vec<f64> = (0..14).map(|k| -3.25 + 0.5 * k as f64).collect();
                (
                    x,
                    Some(MicroProfile {
                        dm_cm2_s: z.iter().map(|z| 0.02 + 0.001 * z * z * x).collect(),
                        v_cm_s: z.iter().map(|z| 0.01 * z * x).collect(),
                        z_cm: z,
                    }),
                )
            })
            .collect();
        let figs = across_runs_figures(&dir, "density_ratio", &rows, &micro).unwrap();
        let names: Vec<&str> = figs.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(
            names,
            [
                "micro_1.svg",
                "micro_3.svg",
                "delta_d.svg",
                "drift.svg",
                "dep_rho.svg"
            ]
        );
        let circles = |f: &str| {
            let text = std::fs::read_to_string(dir.join(f)).unwrap();
            let doc = roxmltree::Document::parse(&text).unwrap();
            doc.descendants()
                .filter(|n| n.has_tag_name("circle"))
                .count()
        };
        // the paper's four density ratios of Fig. micro_1(a), 14 slices each
        assert!(circles("micro_1.svg") >= 4 * 14);
        assert!(circles("delta_d.svg") >= xs.len() + 5);
        assert!(circles("drift.svg") >= 2 * xs.len());
        // dep_rho: kiln's points and the paper's in (a), its inset and (b)
        assert!(circles("dep_rho.svg") >= xs.len() + 10 + 3 + xs.len() + 5);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
