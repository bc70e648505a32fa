//! `kiln run` (DEM, fit, prediction, figures), `kiln predict` (long-time
//! mixing from a model.json) and `kiln figures` (redraw a run folder).

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use kiln_pde::file::Profiles;

use crate::dem_cmd::{dem_err, progress_bar, scene_of};
use crate::figures::{run as fig, write_svg};
use crate::pipeline::{self, ReducedModel};
use crate::{failed, input, CmdResult};

/// Flags of `kiln run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The scene (TOML); see scenes/paper.toml.
    pub scene: Option<PathBuf>,
    /// Run the embedded demo scene instead of a file.
    #[arg(long, conflicts_with = "scene")]
    pub demo: bool,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Predict the mixing up to this time (s).
    #[arg(long, default_value_t = 600.0)]
    pub until: f64,
    /// Worker threads of the DEM (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Override the scene's time.duration_s.
    #[arg(long, allow_negative_numbers = true)]
    pub duration_s: Option<f64>,
    /// Continue a killed DEM run from OUT/checkpoint.ckpt.
    #[arg(long)]
    pub resume: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Flags of `kiln predict`.
#[derive(Debug, clap::Args)]
pub struct PredictArgs {
    /// The fitted model (model.json of a run), or with --at a collected sweep folder.
    pub model: PathBuf,
    /// Interpolate the model of a collected sweep (MODEL is its folder) at
    /// this value of its parameter (linear in D and t0 between fitted points).
    #[arg(long, allow_negative_numbers = true)]
    pub at: Option<f64>,
    /// Predict up to this time (s).
    #[arg(long, default_value_t = 600.0, allow_negative_numbers = true)]
    pub until: f64,
    /// The candidate of model.json that predicts (default: its `selected`,
    /// the diffusion-only candidate with the lowest AIC): constant | linear |
    /// constant+exchange | constant+advective.
    #[arg(long)]
    pub candidate: Option<String>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// The named columns of a CSV file with a header, as strings.
pub(crate) fn rows(path: &Path, cols: &[&str]) -> Result<Vec<Vec<String>>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let idx: Vec<usize> = cols
        .iter()
        .map(|c| {
            head.iter()
                .position(|h| h == c)
                .ok_or_else(|| anyhow!("{}: no column `{c}`", path.display()))
        })
        .collect::<Result<_>>()?;
    Ok(lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            idx.iter()
                .map(|&i| f.get(i).unwrap_or(&"").to_string())
                .collect()
        })
        .collect())
}

/// Resamples of the block bootstrap of the reduced model's D and t0.
const BOOTSTRAP_RESAMPLES: usize = 64;

/// A CSV field as a number (NaN when it is none).
pub(crate) fn num(s: &str) -> f64 {
    s.trim().parse().unwrap_or(f64::NAN)
}

/// Writes the prediction files: prediction.csv, predict.json, and their figures.
fn write_prediction(dir: &Path, m: &ReducedModel, until: f64) -> Result<pipeline::Prediction> {
    let pr = pipeline::predict(m, until, 61)?;
    pipeline::prediction_profiles(&pr)
        .write(&dir.join("prediction.csv"))
        .map_err(|e| anyhow!("{e}"))?;
    let interfaces: Vec<serde_json::Value> = pr
        .times_s
        .iter()
        .zip(&pr.c)
        .zip(&pr.mixing)
        .map(|((&t, c), &mi)| {
            let (z, w) = pipeline::interface(&pr.z_cm, c);
            serde_json::json!({"t_s": t, "interface_z_cm": z, "interface_width_cm": w, "mixing_index": mi})
        })
        .collect();
    let j = serde_json::json!({
        "model": m,
        "until_s": until,
        "t_mixing_index_0_95_s": pr.t95_s,
        "times": interfaces,
    });
    kiln_pde::file::write_atomic(
        &dir.join("predict.json"),
        serde_json::to_string_pretty(&j).expect("json").as_bytes(),
    )
    .map_err(|e| anyhow!("{e}"))?;
    write_svg(
        &dir.join("prediction_conc_t.svg"),
        &fig::conc_t_svg(&pipeline::prediction_profiles(&pr), m.length_cm)?.replace(
            "C(z, t) of the DEM (Fig. conc_t)",
            "C(z, t) predicted by the reduced model",
        ),
    )?;
    Ok(pr)
}

/// Fits (unless model.json exists, or always with `refit`), predicts and
/// draws every figure of a run folder; writes index.html. With `savings`,
/// also the error of the reduced model fitted on the DEM up to several t1
/// against the DEM wall time it saves (savings.csv, about as long again as
/// the fit itself). Returns the figure files.
pub fn figures_for_run(
    dir: &Path,
    until: f64,
    refit: bool,
    savings: bool,
) -> Result<Vec<(String, String)>> {
    let run: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("run.json"))
            .with_context(|| format!("{}: not a kiln run folder (no run.json)", dir.display()))?,
    )?;
    let length_cm = run["length_cm"]
        .as_f64()
        .ok_or_else(|| anyhow!("run.json lacks length_cm"))?;
    let p = Profiles::read(&dir.join("profiles.csv")).map_err(|e| anyhow!("{e}"))?;
    let model_path = dir.join("model.json");
    let m = if model_path.exists() && !refit {
        ReducedModel::read(&model_path)?
    } else {
        let m = ReducedModel::fit(
            &p,
            length_cm,
            None,
            pipeline::FitOptions {
                bootstrap: BOOTSTRAP_RESAMPLES,
                drift_candidates: true,
            },
        )?;
        m.write(&model_path)?;
        m
    };
    let mut figs: Vec<(String, String)> = vec![];
    let mut put = |name: &str, caption: String, svg: Result<String>| -> Result<()> {
        write_svg(&dir.join(name), &svg?)?;
        figs.push((name.to_string(), caption));
        Ok(())
    };
    put(
        "conc_t.svg",
        "C(z, t) of the DEM, small particles dark (Fig. conc_t).".into(),
        fig::conc_t_svg(&p, length_cm),
    )?;
    put(
        "profile.svg",
        format!(
            "DEM slice concentrations and the fitted reduced model ({}) at four times; shaded, the area between the last DEM profile and 1/2 on the small particles' side, whose square integral is ||A||^2 (Fig. profile).",
            m.describe()
        ),
        fig::profiles_svg(&p, &m),
    )?;
    put(
        "sigma.svg",
        format!(
            "||A||^2 of the DEM against sqrt(t), and of the model (Fig. sigma). The paper's norm method gives D = {}.",
            m.d_norm_cm2_s
                .map(|e| format!("{:.4} +- {:.4} cm^2/s", e.value, e.stderr))
                .unwrap_or_else(|| "nothing (no linear window)".into())
        ),
        fig::sigma_svg(&p, &m),
    )?;
    if dir.join("angles_mean.csv").exists() {
        let r: Vec<(f64, f64, f64, f64)> = rows(
            &dir.join("angles_mean.csv"),
            &["z_cm", "angle_deg", "std_deg", "c"],
        )?
        .iter()
        .map(|r| (num(&r[0]), num(&r[1]), num(&r[2]), num(&r[3])))
        .filter(|r| r.1.is_finite())
        .collect();
        if !r.is_empty() {
            put(
                "angles.svg",
                "Dynamic angle of repose per slice by the centre-of-mass method, averaged over the scene's window (Fig. conc_z).".into(),
                fig::angles_svg(&r, length_cm),
            )?;
        }
    }
    if dir.join("energy.csv").exists() {
        let r: Vec<(f64, f64, f64)> = rows(
            &dir.join("energy.csv"),
            &["t_s", "kinetic_j", "rotational_j"],
        )?
        .iter()
        .map(|r| (num(&r[0]), num(&r[1]), num(&r[2])))
        .collect();
        if !r.is_empty() {
            put(
                "energy.svg",
                "Kinetic energy of the bed (translational and rotational).".into(),
                fig::energy_svg(&r),
            )?;
        }
    }
    let names: Vec<String> = run["species"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|s| s["name"].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    let radius_mm = run["radius_cm"].as_f64().unwrap_or(3.5) * 10.0;
    for k in 0..100 {
        let f = dir.join(format!("section_{k:03}.csv"));
        if !f.exists() {
            break;
        }
        let r = rows(&f, &["t_s", "x_mm", "y_mm", "radius_mm", "species"])?;
        let t = r.first().map(|r| num(&r[0])).unwrap_or(f64::NAN);
        let pts: Vec<(f64, f64, f64, usize)> = r
            .iter()
            .map(|r| {
                (
                    num(&r[1]),
                    num(&r[2]),
                    num(&r[3]),
                    names.iter().position(|n| *n == r[4]).unwrap_or(0),
                )
            })
            .collect();
        put(
            &format!("section_{k:03}.svg"),
            format!("Cross-section of the drum at the interface, t = {t} s, coloured by species (Fig. axial_08)."),
            fig::section_svg(&pts, &names, radius_mm, t),
        )?;
    }
    // D_m and v per slice of origin: from the trajectories, or, in a run
    // folder kept without its tracks.dump, from the micro.csv they gave
    let tables = if dir.join("tracks.dump").exists() {
        match micro_from_tracks(dir, &run, length_cm)? {
            Some((csv, t)) => {
                kiln_pde::file::write_atomic(&dir.join("micro.csv"), csv.as_bytes())
                    .map_err(|e| anyhow!("{e}"))?;
                Some(t)
            }
            None => None,
        }
    } else if dir.join("micro.csv").exists() {
        Some(micro_from_csv(&dir.join("micro.csv"))?)
    } else {
        None
    };
    if let Some(t) = tables {
        let ([dm, v], ddm) = micro_figures(&t, length_cm)?;
        put(
            "micro_dm.svg",
            format!(
                "Microscopic D_m per slice of origin, from the trajectories, per species (Fig. micro_1); Delta D_m = max D_m(large) - max D_m(small) = {ddm:.4} cm^2/s (Fig. delta_d)."
            ),
            Ok(dm),
        )?;
        put(
            "micro_drift.svg",
            "Drift velocity v per slice of origin, per species (Fig. micro_3).".into(),
            Ok(v),
        )?;
    }
    let pr = write_prediction(dir, &m, until)?;
    put(
        "mixing.svg",
        format!(
            "Mixing index predicted by the reduced model to {until} s, with the DEM's; it reaches 0.95 {}.",
            pr.t95_s.map(|t| format!("at t = {t:.0} s")).unwrap_or_else(|| format!("after {until} s"))
        ),
        fig::mixing_svg(&pr, &p),
    )?;
    let pred_caption = format!("C(z, t) predicted by the reduced model to {until} s.");
    let sim_s = run["duration_s"].as_f64().unwrap_or(0.0)
        + run["settle_steps"].as_f64().unwrap_or(0.0) * run["dt_s"].as_f64().unwrap_or(0.0);
    let wall_per_sim = run["wall_s"].as_f64().unwrap_or(0.0) / sim_s.max(1e-9);
    let sv = if savings {
        pipeline::savings(&p, length_cm, wall_per_sim)
    } else {
        vec![]
    };
    let mut csv =
        String::from("t1_s,t2_s,d_cm2_s,rms_error,max_error,dem_wall_saved_s,model_wall_s,model\n");
    for r in &sv {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            r.t1_s,
            r.t2_s,
            r.d_cm2_s,
            r.rms_error,
            r.max_error,
            r.dem_wall_saved_s,
            r.model_wall_s,
            r.model
        ));
    }
    if savings {
        kiln_pde::file::write_atomic(&dir.join("savings.csv"), csv.as_bytes())
            .map_err(|e| anyhow!("{e}"))?;
    }
    if !sv.is_empty() {
        put(
            "savings.svg",
            "The reduced model fitted on the DEM up to t1 and run to the end of the DEM: its error against the DEM wall time it replaced (savings.csv).".into(),
            fig::savings_svg(&sv),
        )?;
    }
    figs.push(("prediction_conc_t.svg".into(), pred_caption));
    let mut summary = vec![
        format!(
            "{} particles, {} s of rotation, {:.0} s of wall time{} ({:.2e} particle-steps/s{})",
            run["particles"],
            run["duration_s"],
            run["wall_s"].as_f64().unwrap_or(0.0),
            segments_note(&run),
            run["particle_steps_per_s"].as_f64().unwrap_or(0.0),
            if run["segments"].as_u64().unwrap_or(1) > 1 {
                " in the last"
            } else {
                ""
            }
        ),
        format!(
            "reduced model (model.json): D = {:.4} +- {:.4} cm^2/s{}, t0 = {:.2} +- {:.2} s ({})",
            m.d_cm2_s.value,
            m.d_cm2_s.stderr,
            m.d_cm2_s
                .bootstrap_stderr
                .map(|b| format!(" (block bootstrap over time: +- {b:.4})"))
                .unwrap_or_default(),
            m.t0_s.value,
            m.t0_s.stderr,
            m.method
        ),
        format!(
            "candidates by AIC: {}; the prediction uses {} ({})",
            m.candidates
                .iter()
                .map(|c| {
                    let u = c
                        .get("u_cm_s")
                        .map(|p| format!(", u = {:.4} +- {:.4} cm/s", p.value, p.stderr))
                        .unwrap_or_default();
                    format!("{} dAIC {:.1}{u}", c.name, c.delta_aic)
                })
                .collect::<Vec<_>>()
                .join("; "),
            m.selected,
            m.describe()
        ),
        format!(
            "time to a mixing index of 0.95: {}",
            pr.t95_s
                .map(|t| format!("{t:.0} s"))
                .unwrap_or_else(|| format!("beyond {until} s"))
        ),
    ];
    for r in &sv {
        summary.push(format!(
            "fit on DEM to t1 = {:.2} s, predict to {:.2} s: RMS error {:.3}, largest {:.3}, saving {:.0} s of DEM",
            r.t1_s, r.t2_s, r.rms_error, r.max_error, r.dem_wall_saved_s
        ));
    }
    crate::report::index_html(dir, "kiln run", &summary, &figs)?;
    Ok(figs)
}

/// D_m and v per slice of origin, one table per species (`all`, and for a
/// binary mixture `small` and `large`), with the slice centres in cm.
struct MicroTables {
    names: Vec<String>,
    z_cm: Vec<f64>,
    per: Vec<Vec<kiln_fits::micro::SliceMicro>>,
}

/// D_m and drift per slice of origin from tracks.dump (kiln-fits micro):
/// micro.csv and the tables; None when too few snapshots.
fn micro_from_tracks(
    dir: &Path,
    run: &serde_json::Value,
    length_cm: f64,
) -> Result<Option<(String, MicroTables)>> {
    use kiln_fits::micro::Species;
    let text = std::fs::read_to_string(dir.join("tracks.dump"))?;
    let snaps = kiln_fits::dump::parse(&text, "z").map_err(|e| anyhow!("tracks.dump: {e}"))?;
    if snaps.len() < 3 {
        return Ok(None);
    }
    let slices = run["slices"].as_u64().unwrap_or(14) as usize;
    let dt = run["dt_s"]
        .as_f64()
        .ok_or_else(|| anyhow!("run.json lacks dt_s"))?;
    let lay = kiln_fits::dump::Layout {
        z_min: 0.0,
        length: length_cm * 1e-2,
        slices,
        small_type: 1,
    };
    let binary = run["species"].as_array().is_some_and(|a| a.len() > 1);
    let kinds: Vec<(&str, Species)> = if binary {
        vec![
            ("all", Species::All),
            ("small", Species::Small),
            ("large", Species::Large),
        ]
    } else {
        vec![("all", Species::All)]
    };
    let z_cm: Vec<f64> = (0..slices)
        .map(|k| (k as f64 + 0.5) * length_cm / slices as f64 - 0.5 * length_cm)
        .collect();
    let (csv, per) = crate::dump_cmd::micro_table(&snaps, &lay, 0, dt, &kinds, &z_cm, 100.0)
        .map_err(|e| anyhow!("{e}"))?;
    let names = kinds.iter().map(|k| k.0.to_string()).collect();
    Ok(Some((csv, MicroTables { names, z_cm, per })))
}

/// The tables back from a run's micro.csv (what `micro_from_tracks` wrote),
/// so that a run folder without its (large) tracks.dump keeps its figures.
fn micro_from_csv(path: &Path) -> Result<MicroTables> {
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    let mut lines = text.lines();
    let header = "species,z_cm,particles,dm_cm2_s,dm_stderr_cm2_s,v_cm_s,v_stderr_cm_s";
    if lines.next().map(str::trim) != Some(header) {
        return Err(anyhow!("{}: the header must be {header}", path.display()));
    }
    let mut t = MicroTables {
        names: vec![],
        z_cm: vec![],
        per: vec![],
    };
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let row = n + 2;
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != 7 {
            return Err(anyhow!(
                "{} line {row}: {} fields, the header has 7",
                path.display(),
                f.len()
            ));
        }
        let num = |k: usize| -> Result<f64> {
            f[k].parse::<f64>().map_err(|_| {
                anyhow!(
                    "{} line {row}: invalid `{}` = {}: allowed a number",
                    path.display(),
                    header.split(',').nth(k).unwrap_or("?"),
                    f[k]
                )
            })
        };
        let z = num(1)?;
        let particles = f[2].parse::<usize>().map_err(|_| {
            anyhow!(
                "{} line {row}: invalid `particles` = {}: allowed a count >= 0",
                path.display(),
                f[2]
            )
        })?;
        if t.names.last().map(String::as_str) != Some(f[0]) {
            t.names.push(f[0].to_string());
            t.per.push(vec![]);
        }
        let k = t.names.len() - 1;
        if k == 0 {
            t.z_cm.push(z);
        } else if t.per[k].len() >= t.z_cm.len() || t.z_cm[t.per[k].len()] != z {
            return Err(anyhow!(
                "{} line {row}: species {} has other slices than {}",
                path.display(),
                f[0],
                t.names[0]
            ));
        }
        t.per[k].push(kiln_fits::micro::SliceMicro {
            z_centre: z * 1e-2,
            particles,
            dm: num(3)? * 1e-4,
            dm_stderr: num(4)? * 1e-4,
            v: num(5)? * 1e-2,
            v_stderr: num(6)? * 1e-2,
        });
    }
    if t.per.is_empty() || t.per.iter().any(|p| p.len() != t.z_cm.len()) {
        return Err(anyhow!(
            "{}: every species needs one row per slice",
            path.display()
        ));
    }
    Ok(t)
}

/// Figs. micro_1 (D_m) and micro_3 (v) per slice of origin, and Delta D_m
/// (Fig. delta_d) when the tables have `small` and `large`.
fn micro_figures(t: &MicroTables, length_cm: f64) -> Result<([String; 2], f64)> {
    use kiln_fits::micro;
    let (mut dm_series, mut v_series) = (vec![], vec![]);
    for (n, (name, m)) in t.names.iter().zip(&t.per).enumerate() {
        let pts = |f: &dyn Fn(&micro::SliceMicro) -> f64| -> Vec<(f64, f64)> {
            m.iter()
                .zip(&t.z_cm)
                .filter(|(s, _)| s.particles > 1 && f(s).is_finite())
                .map(|(s, &z)| (z, f(s)))
                .collect()
        };
        dm_series.push(crate::figures::Series {
            label: format!("{name} particles"),
            points: pts(&|s| s.dm * 1e4),
            colour: n,
            markers: true,
            dashed: false,
        });
        v_series.push(crate::figures::Series {
            label: format!("{name} particles"),
            points: pts(&|s| s.v * 1e2),
            colour: n,
            markers: true,
            dashed: false,
        });
    }
    let of = |name: &str| t.names.iter().position(|n| n == name).map(|k| &t.per[k]);
    let ddm = match (of("large"), of("small")) {
        (Some(l), Some(s)) => micro::delta_dm(l, s) * 1e4,
        _ => f64::NAN,
    };
    let h = 0.5 * length_cm;
    let axes = |title: &str, y: &str, s: &[crate::figures::Series]| crate::figures::Axes {
        title: title.into(),
        x_label: "z of the slice of origin (cm), interface at 0".into(),
        y_label: y.into(),
        x: (-h, h),
        y: crate::figures::range(s.iter().flat_map(|s| s.points.iter().map(|p| p.1)), false),
        log_x: false,
        log_y: false,
        legend: plotters::prelude::SeriesLabelPosition::UpperRight,
    };
    let dm = crate::figures::chart_svg(
        &axes(
            "Microscopic D_m per slice (Fig. micro_1)",
            "D_m (cm^2/s)",
            &dm_series,
        ),
        &dm_series,
        None,
    )?;
    let v = crate::figures::chart_svg(
        &axes(
            "Drift velocity per slice (Fig. micro_3)",
            "v (cm/s)",
            &v_series,
        ),
        &v_series,
        None,
    )?;
    Ok(([dm, v], ddm))
}

/// `kiln run`.
pub fn run(a: &RunArgs) -> CmdResult {
    pipeline::check_until("--until", a.until).map_err(input)?;
    let sc = scene_of(&a.scene, a.demo, a.duration_s)?;
    let scene_arg = a
        .scene
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "--demo".into());
    let opts = kiln_dem::RunOptions {
        threads: a.threads,
        resume: a.resume,
        ..Default::default()
    };
    let mut bar = progress_bar(a.quiet);
    let s = kiln_dem::run(sc, &a.out, &opts, &mut *bar).map_err(dem_err)?;
    let figs = figures_for_run(&a.out, a.until, true, true).map_err(failed)?;
    // run.json: what the pipeline did and how to repeat it.
    let path = a.out.join("run.json");
    let mut j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).map_err(|e| failed(e.into()))?)
            .map_err(|e| failed(e.into()))?;
    j["pipeline"] = serde_json::json!({
        "command": format!("kiln run {scene_arg} --out {} --until {}", a.out.display(), a.until),
        "model": "model.json",
        "until_s": a.until,
        "figures": figs.iter().map(|f| f.0.clone()).collect::<Vec<_>>(),
    });
    kiln_pde::file::write_atomic(
        &path,
        serde_json::to_string_pretty(&j).expect("json").as_bytes(),
    )
    .map_err(|e| failed(anyhow!("{e}")))?;
    println!(
        "kiln run: {} particles, {} steps in {:.1} s{}; {} figures and index.html in {}",
        s.particles,
        s.steps,
        s.wall_s,
        if s.segments > 1 {
            format!(
                " ({:.1} s over the run's {} processes)",
                s.total_wall_s, s.segments
            )
        } else {
            String::new()
        },
        figs.len(),
        a.out.display()
    );
    Ok(())
}

/// ", over N processes (resumed)" for a run.json whose run was resumed.
fn segments_note(run: &serde_json::Value) -> String {
    match run["segments"].as_u64() {
        Some(n) if n > 1 => format!(", over {n} processes (resumed)"),
        _ => String::new(),
    }
}

/// `kiln predict`.
pub fn predict(a: &PredictArgs) -> CmdResult {
    let mut m = match a.at {
        None => ReducedModel::read(&a.model).map_err(|e| input(format!("{e:#}")))?,
        Some(x) => interpolate_sweep(&a.model, x)?,
    };
    if let Some(c) = &a.candidate {
        if c != "constant" && !m.candidates.iter().any(|k| &k.name == c) {
            let mut names: Vec<&str> = m.candidates.iter().map(|k| k.name.as_str()).collect();
            if !names.contains(&"constant") {
                names.insert(0, "constant");
            }
            return Err(input(format!(
                "invalid `--candidate` = {c}: allowed {} (the candidates of {})",
                names.join(" | "),
                a.model.display()
            )));
        }
        m.selected = c.clone();
    }
    pipeline::check_until("--until", a.until).map_err(input)?;
    std::fs::create_dir_all(&a.out).map_err(|e| failed(e.into()))?;
    let pr = write_prediction(&a.out, &m, a.until).map_err(failed)?;
    let dem = Profiles {
        times_s: vec![],
        z_cm: pr.z_cm.clone(),
        c: vec![],
    };
    write_svg(
        &a.out.join("mixing.svg"),
        &fig::mixing_svg(&pr, &dem).map_err(failed)?,
    )
    .map_err(failed)?;
    crate::report::index_html(
        &a.out,
        "kiln predict",
        &[
            format!("model {}: {}", a.model.display(), m.describe()),
            format!(
                "time to a mixing index of 0.95: {}",
                pr.t95_s
                    .map(|t| format!("{t:.0} s"))
                    .unwrap_or_else(|| format!("beyond {} s", a.until))
            ),
        ],
        &[
            (
                "mixing.svg".into(),
                "Mixing index predicted by the reduced model.".into(),
            ),
            (
                "prediction_conc_t.svg".into(),
                "C(z, t) predicted by the reduced model.".into(),
            ),
        ],
    )
    .map_err(failed)?;
    println!(
        "kiln predict: {} to {} s; mixing index 0.95 {}; wrote prediction.csv, predict.json, mixing.svg, prediction_conc_t.svg, index.html in {}",
        m.describe(),
        a.until,
        pr.t95_s.map(|t| format!("at {t:.0} s")).unwrap_or_else(|| "not reached".into()),
        a.out.display()
    );
    Ok(())
}

/// The reduced model between the points of a collected sweep: D and t0
/// linear between the two fitted points around `x` (an error outside them).
fn interpolate_sweep(dir: &Path, x: f64) -> Result<ReducedModel, crate::CmdError> {
    let sw: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("trends.json")).map_err(|_| {
            input(format!(
                "{}: no trends.json (run kiln sweep --collect first)",
                dir.display()
            ))
        })?,
    )
    .map_err(|e| input(format!("{}: {e}", dir.join("trends.json").display())))?;
    let param = sw["parameter"].as_str().unwrap_or("value").to_string();
    let mut pts: Vec<(f64, usize)> = sw["rows"]
        .as_array()
        .map(|r| {
            r.iter()
                .enumerate()
                .filter_map(|(k, r)| r["value"].as_f64().map(|v| (v, k)))
                .collect()
        })
        .unwrap_or_default();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (lo, hi) = match (pts.first(), pts.last()) {
        (Some(a), Some(b)) => (a.0, b.0),
        _ => {
            return Err(input(format!(
                "{}: the sweep has no fitted point",
                dir.display()
            )))
        }
    };
    if !(x >= lo && x <= hi) {
        return Err(input(format!(
            "invalid `--at` = {x}: allowed {param} between the fitted points, {lo} to {hi}"
        )));
    }
    let models: Vec<ReducedModel> = sw["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let v = r["value"].as_f64().unwrap_or(f64::NAN);
            let k = sw_values_index(dir, v)?;
            ReducedModel::read(&dir.join(format!("point_{k:03}/model.json")))
                .map_err(|e| input(format!("{e:#}")))
        })
        .collect::<Result<_, _>>()?;
    let j = pts
        .windows(2)
        .position(|w| x >= w[0].0 && x <= w[1].0)
        .unwrap_or(0);
    let (a, b) = if pts.len() == 1 {
        (pts[0], pts[0])
    } else {
        (pts[j], pts[j + 1])
    };
    let w = if b.0 > a.0 {
        (x - a.0) / (b.0 - a.0)
    } else {
        0.0
    };
    let (ma, mb) = (&models[a.1], &models[b.1]);
    let mut m = ma.clone();
    let lerp = |p: f64, q: f64| (1.0 - w) * p + w * q;
    m.d_cm2_s.value = lerp(ma.d_cm2_s.value, mb.d_cm2_s.value);
    m.d_cm2_s.stderr = lerp(ma.d_cm2_s.stderr, mb.d_cm2_s.stderr);
    m.t0_s.value = lerp(ma.t0_s.value, mb.t0_s.value);
    m.t0_s.stderr = lerp(ma.t0_s.stderr, mb.t0_s.stderr);
    m.d_norm_cm2_s = None;
    // the interpolation is of the constant model's D and t0
    m.selected = "constant".into();
    m.method = format!(
        "interpolated in {param} = {x} between the sweep's points {} and {}",
        a.0, b.0
    );
    Ok(m)
}

fn sw_values_index(dir: &Path, v: f64) -> Result<usize, crate::CmdError> {
    let text = std::fs::read_to_string(dir.join("sweep.toml"))
        .map_err(|e| input(format!("{}: {e}", dir.join("sweep.toml").display())))?;
    let sw: crate::sweep_cmd::SweepFile = toml::from_str(&text)
        .map_err(|e| input(format!("{}: {e}", dir.join("sweep.toml").display())))?;
    sw.values
        .iter()
        .position(|&x| x == v)
        .ok_or_else(|| input(format!("{}: value {v} is not in sweep.toml", dir.display())))
}

/// `kiln figures DIR`.
pub fn figures(dir: &Path, until: f64) -> CmdResult {
    pipeline::check_until("--until", until).map_err(input)?;
    if !dir.join("run.json").exists() {
        return Err(input(format!(
            "{}: not a kiln run folder (no run.json)",
            dir.display()
        )));
    }
    let figs = figures_for_run(dir, until, false, true).map_err(failed)?;
    println!(
        "kiln figures: {} figures and index.html in {}",
        figs.len(),
        dir.display()
    );
    Ok(())
}
