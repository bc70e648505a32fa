//! A run folder's post-processing, stage by stage (rapier's
//! `PhysicsPipeline::step` is the shape): each stage is named, timed and
//! reads only files of the folder, so that a run from kiln's DEM and a
//! folder written by hand go the same way.
//!
//! 1. [`Stage::Fit`]: the reduced model (model.json; kept when it exists
//!    and `refit` is off), with its candidates and a block bootstrap.
//! 2. [`Stage::RunFigures`]: C(z, t), the profiles with the model, the norm
//!    of Eq. (sigma), the interface's growth exponent and local D, the
//!    angle of repose, the energy, the cross-sections.
//! 3. [`Stage::Micro`]: D_m and v per slice of origin (micro.csv, from
//!    tracks.dump or a kept micro.csv).
//! 4. [`Stage::Predict`]: the long-time prediction (prediction.csv,
//!    predict.json) and the mixing index.
//! 5. [`Stage::Savings`]: the model fitted on the DEM up to t1 against the
//!    DEM after t1 (savings.csv).
//! 6. [`Stage::Index`]: the page of figures, index.html.

use std::path::Path;
use std::time::Instant;

use kiln_pde::file::Profiles;

use crate::error::Result;
use crate::figures::{self, run::Source, write_svg};
use crate::micro;
use crate::model::{FitOptions, ReducedModel};
use crate::predict::{predict, prediction_profiles, Prediction};
use crate::run_dir::{RunDir, RunRecord};
use crate::savings::SavingRow;

/// Resamples of the block bootstrap of the reduced model's D and t0.
pub const BOOTSTRAP_RESAMPLES: usize = 64;

/// A stage of [`process`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Fitting the reduced model.
    Fit,
    /// The figures of the DEM's own data.
    RunFigures,
    /// D_m and the drift per slice.
    Micro,
    /// The long-time prediction.
    Predict,
    /// The error against the DEM time saved.
    Savings,
    /// index.html.
    Index,
}

/// What [`process`] does.
#[derive(Debug, Clone, Copy)]
pub struct ProcessOptions {
    /// Predict up to this time, s.
    pub until_s: f64,
    /// Fit again even when model.json exists.
    pub refit: bool,
    /// Also measure the error against the DEM time saved (about as long
    /// again as the fit).
    pub savings: bool,
}

/// What [`process`] made.
#[derive(Debug, Clone)]
pub struct Processed {
    /// The figures written (file, caption), in the order of index.html.
    pub figures: Vec<(String, String)>,
    /// The reduced model.
    pub model: ReducedModel,
    /// Its prediction.
    pub prediction: Prediction,
    /// The savings rows (empty without `savings`).
    pub savings: Vec<SavingRow>,
    /// Wall time of each stage, s.
    pub stage_wall_s: Vec<(Stage, f64)>,
}

/// The clock of the stages.
struct Stages {
    last: Instant,
    walls: Vec<(Stage, f64)>,
}

impl Stages {
    fn done(&mut self, s: Stage) {
        let now = Instant::now();
        self.walls.push((s, (now - self.last).as_secs_f64()));
        self.last = now;
    }
}

/// Post-processes the run folder `dir` (run.json and profiles.csv at
/// least), stage by stage as the module says.
pub fn process(dir: &RunDir, opts: &ProcessOptions) -> Result<Processed> {
    let (until, refit, savings) = (opts.until_s, opts.refit, opts.savings);
    let mut stages = Stages {
        last: Instant::now(),
        walls: vec![],
    };
    let _lock = kiln_dem::OutputLock::acquire(dir.path())?;
    let run = RunRecord::read(dir).map_err(|e| match e {
        kiln_dem::DemError::Read { .. } => fail!(
            "{}: not a kiln run folder (no run.json)",
            dir.path().display()
        ),
        e => fail!("{e}"),
    })?;
    let length_cm = run.length_cm;
    let p = Profiles::read(&dir.profiles()).map_err(|e| fail!("{e}"))?;
    let model_path = dir.model();
    let m = if model_path.exists() && !refit {
        ReducedModel::read(&model_path)?
    } else {
        let m = fit_full(&p, length_cm, kiln_fits::fv::Held::NONE, None)?;
        m.write(&model_path)?;
        m
    };
    stages.done(Stage::Fit);
    let mut figs: Vec<(String, String)> = vec![];
    let mut put = |name: &str, caption: String, svg: Result<String>| -> Result<()> {
        write_svg(&dir.join(name), &svg?)?;
        figs.push((name.to_string(), caption));
        Ok(())
    };
    let papers_run = crate::paper::papers_run(&run.scene);
    for (name, caption, svg) in data_figures(&p, &m, length_cm, papers_run, Source::Dem) {
        put(name, caption, svg)?;
    }
    if dir.angles_mean().exists() {
        let r: Vec<(f64, f64, f64, f64)> =
            crate::csv::rows(&dir.angles_mean(), &["z_cm", "angle_deg", "std_deg", "c"])?
                .iter()
                .map(|r| {
                    (
                        crate::csv::num(&r[0]),
                        crate::csv::num(&r[1]),
                        crate::csv::num(&r[2]),
                        crate::csv::num(&r[3]),
                    )
                })
                .filter(|r| r.1.is_finite())
                .collect();
        if !r.is_empty() {
            put(
                "angles.svg",
                "Dynamic angle of repose per slice by the centre-of-mass method, averaged over the scene's window (Fig. conc_z).".into(),
                figures::run::angles_svg(&r, length_cm),
            )?;
        }
    }
    if dir.energy().exists() {
        let r: Vec<(f64, f64, f64)> =
            crate::csv::rows(&dir.energy(), &["t_s", "kinetic_j", "rotational_j"])?
                .iter()
                .map(|r| {
                    (
                        crate::csv::num(&r[0]),
                        crate::csv::num(&r[1]),
                        crate::csv::num(&r[2]),
                    )
                })
                .collect();
        if !r.is_empty() {
            put(
                "energy.svg",
                "Kinetic energy of the bed (translational and rotational).".into(),
                figures::run::energy_svg(&r),
            )?;
        }
    }
    let names: Vec<String> = run.species.iter().map(|s| s.name.clone()).collect();
    let radius_mm = run.radius_cm * 10.0;
    for k in 0..100 {
        let f = dir.section(k);
        if !f.exists() {
            break;
        }
        let r = crate::csv::rows(&f, &["t_s", "x_mm", "y_mm", "radius_mm", "species"])?;
        let t = r
            .first()
            .map(|r| crate::csv::num(&r[0]))
            .unwrap_or(f64::NAN);
        let pts: Vec<(f64, f64, f64, usize)> = r
            .iter()
            .map(|r| {
                (
                    crate::csv::num(&r[1]),
                    crate::csv::num(&r[2]),
                    crate::csv::num(&r[3]),
                    names.iter().position(|n| *n == r[4]).unwrap_or(0),
                )
            })
            .collect();
        put(
            &format!("section_{k:03}.svg"),
            format!("Cross-section of the drum at the interface, t = {t} s, coloured by species (Fig. axial_08)."),
            figures::run::section_svg(&pts, &names, radius_mm, t),
        )?;
    }
    stages.done(Stage::RunFigures);
    // D_m and v per slice of origin: from the trajectories, or, in a run
    // folder kept without its tracks.dump, from the micro.csv they gave
    let tables = if dir.tracks().exists() {
        match micro::from_tracks(dir, &run)? {
            Some((csv, t)) => {
                kiln_pde::file::write_atomic(&dir.micro(), csv.as_bytes())
                    .map_err(|e| fail!("{e}"))?;
                Some(t)
            }
            None => None,
        }
    } else if dir.micro().exists() {
        Some(micro::from_csv(&dir.micro())?)
    } else {
        None
    };
    if let Some(t) = tables {
        let ([dm, v], ddm) = micro::figures(&t, length_cm, crate::paper::papers_drum(&run.scene))?;
        let (how_dm, how_v) = (t.dm_words(), t.v_words());
        put(
            "micro_dm.svg",
            format!(
                "Microscopic D_m per slice of origin, from the trajectories {how_dm}, per species (Fig. micro_1); Delta D_m = max D_m(large) - max D_m(small) = {ddm:.4} cm^2/s (Fig. delta_d)."
            ),
            Ok(dm),
        )?;
        put(
            "micro_drift.svg",
            format!("Drift velocity v per slice of origin ({how_v}), per species (Fig. micro_3)."),
            Ok(v),
        )?;
    }
    stages.done(Stage::Micro);
    let pr = write_prediction(dir.path(), &m, until)?;
    put(
        "mixing.svg",
        format!(
            "Mixing index predicted by the reduced model to {until} s, with the DEM's; time to {}: {}{}.{}{}{}{}",
            pr.level,
            crate::predict::mixed_words(&pr, until),
            match (&pr.interval, &pr.spread) {
                (Some(_), _) => "; dashed: the 95 % interval over the model refitted to the bootstrap's resamples",
                (None, Some(_)) => "; dashed: D at the ends of its 95 % interval",
                (None, None) => "",
            },
            mixing_against_dem(&p, &m),
            m.extrapolation_warning(until).map(|w| format!(" Warning: {w}.")).unwrap_or_default(),
            pr.rivals.as_ref().map(|r| format!(" Warning: {}.", r.words(m.selected, &pr))).unwrap_or_default(),
            crate::predict::interval_warning(&pr).map(|w| format!(" Warning: {w}.")).unwrap_or_default()
        ),
        figures::run::mixing_svg(&pr, &p),
    )?;
    let pred_caption = format!("C(z, t) predicted by the reduced model to {until} s.");
    stages.done(Stage::Predict);
    let wall_per_sim = run.wall_s / run.simulated_s().max(1e-9);
    let sv = if savings {
        crate::savings(&p, length_cm, wall_per_sim)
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
        kiln_pde::file::write_atomic(&dir.savings(), csv.as_bytes()).map_err(|e| fail!("{e}"))?;
    }
    if !sv.is_empty() {
        put(
            "savings.svg",
            "The reduced model fitted on the DEM up to t1 and run to the end of the DEM: its error against the DEM wall time it replaced (savings.csv).".into(),
            figures::run::savings_svg(&sv),
        )?;
    }
    stages.done(Stage::Savings);
    figs.push(("prediction_conc_t.svg".into(), pred_caption));
    let [model_line, candidates_line] = m.summary();
    let mut summary = vec![
        format!(
            "{} particles, {} s of rotation, {:.0} s of wall time{} ({:.2e} particle-steps/s{})",
            run.particles,
            // as JSON writes it (4.0, not 4), as this page always has
            serde_json::Value::from(run.duration_s),
            run.wall_s,
            segments_note(&run),
            run.particle_steps_per_s,
            if run.segments > 1 { " in the last" } else { "" }
        ),
        model_line,
        candidates_line,
        format!(
            "time to a mixing index of {}: {}",
            pr.level,
            crate::predict::mixed_words(&pr, until)
        ),
    ];
    for r in &sv {
        summary.push(format!(
            "fit on DEM to t1 = {:.2} s, predict to {:.2} s: RMS error {:.3}, largest {:.3}, saving {:.0} s of DEM",
            r.t1_s, r.t2_s, r.rms_error, r.max_error, r.dem_wall_saved_s
        ));
    }
    crate::report::index_html_with_estimates(
        dir.path(),
        "kiln run",
        &m.estimates(papers_run),
        &summary,
        &figs,
    )?;
    stages.done(Stage::Index);
    Ok(Processed {
        figures: figs,
        model: m,
        prediction: pr,
        savings: sv,
        stage_wall_s: stages.walls,
    })
}

/// The reduced model on all of `p`, as a run and a user's profiles get it:
/// every candidate, the block bootstrap, the choice by held-out prediction.
fn fit_full(
    p: &Profiles,
    length_cm: f64,
    hold: kiln_fits::fv::Held,
    references: Option<crate::hold::HeldReferences>,
) -> Result<ReducedModel> {
    ReducedModel::fit(
        p,
        length_cm,
        None,
        FitOptions {
            bootstrap: BOOTSTRAP_RESAMPLES,
            drift_candidates: true,
            select_by_prediction: true,
            hold,
            references,
        },
    )
}

/// The figures of the profiles and the model fitted to them: C(z, t)
/// (Fig. conc_t), the profiles with the model (Fig. profile), the norm of
/// Eq. (sigma) (Fig. sigma) and, where it can be measured, the interface's
/// growth, as (file, caption, SVG); on the paper's own run (`papers_run`)
/// beside the paper's data; the profiles named after their `source`.
fn data_figures(
    p: &Profiles,
    m: &ReducedModel,
    length_cm: f64,
    papers_run: bool,
    source: Source,
) -> Vec<(&'static str, String, Result<String>)> {
    let paper = |s: &'static str| if papers_run { s } else { "" };
    let of = source.noun();
    let mut figs = vec![
        (
            "conc_t.svg",
            format!("C(z, t) of the {of}, small particles dark (Fig. conc_t)."),
            figures::run::conc_t_svg(
                p,
                length_cm,
                m.interface_cm,
                &format!("C(z, t) of the {of} (Fig. conc_t)"),
            ),
        ),
        (
            "profile.svg",
            format!(
                "Slice concentrations of the {of} and the fitted reduced model ({}) at four times{}{} (Fig. profile).",
                m.describe_typeset(),
                paper(" and at 10 s beside the paper's profile at 10 s"),
                if m.interface_cm == 0.0 {
                    "; shaded, the area between the last measured profile and 1/2 on the small particles' side, whose square integral is ||A||^2".to_string()
                } else {
                    format!(", from the step at z = {:.2} cm", m.interface_cm)
                }
            ),
            figures::run::profiles_svg(p, m, papers_run, source),
        ),
        (
            "sigma.svg",
            format!(
                "||A(t)|| / ||A(0)|| of the {of} against sqrt(t) in the paper's normalisation (Fig. sigma), the reduced model's ({}), and the norm method's line (Eq. short_t on the squared norm, bias-calibrated) over its window: D = {}{}.",
                m.describe_typeset(),
                m.d_norm_cm2_s
                    .map(|e| format!("{:.4} +- {:.4} cm^2/s", e.value, e.stderr))
                    .unwrap_or_else(|| "none (no linear window)".into()),
                paper("; black, the paper's points and its linear fit, from which its text states D = 0.022 +- 0.002 cm^2/s")
            ),
            figures::run::sigma_svg(p, m, papers_run, source),
        ),
    ];
    if m.interface_cm != 0.0 {
        // the paper's norm is about 1/2 over the left half: a step
        // elsewhere has no Fig. sigma
        figs.retain(|f| f.0 != "sigma.svg");
    }
    figs.extend(growth_figure(p, m, length_cm));
    figs
}

/// The interface's growth exponent and local D on windows, and the window
/// dependence of a constant D, in the caption (kiln-fits' `growth`); None
/// with too few profiles with a width to measure it.
fn growth_figure(
    p: &Profiles,
    m: &ReducedModel,
    length_cm: f64,
) -> Option<(&'static str, String, Result<String>)> {
    let d = kiln_fits::data::SliceData::from_profiles(p, Some(length_cm)).map(|data| {
        kiln_fits::growth::diagnostics(
            &data,
            kiln_fits::norm::Sampling::SliceAverages,
            BOOTSTRAP_RESAMPLES,
            kiln_fits::uncertainty::BOOTSTRAP_SEED,
        )
    });
    let d = d.ok().filter(|d| !d.growth.is_empty())?;
    Some((
        "growth.svg",
        format!(
            "Growth of the interface: the exponent alpha of sigma^2 ~ (t - t0)^alpha (t0 = {:.2} s; 1 for normal diffusion) and the local D on windows, sigma^2 from the mass crossed into the other half (block bootstrap errors). {}.",
            d.growth[0].t0_s,
            d.stability
                .as_ref()
                .map(|s| {
                    let t = s.describe();
                    t[..1].to_uppercase() + &t[1..]
                })
                .unwrap_or_else(|| "Too few profiles to test the window dependence of D".into())
        ),
        figures::run::growth_svg(&d.growth, m.d_cm2_s.value),
    ))
}

/// The DEM's mixing index against the model's over the DEM's last half, in
/// words: whether the model mixes as the DEM does where both exist (on the
/// paper's scene the DEM's index levels off while a diffusive model's
/// climbs).
fn mixing_against_dem(p: &Profiles, m: &ReducedModel) -> String {
    use crate::predict::mixing_index;
    let n = p.times_s.len();
    if n < 3 {
        return String::new();
    }
    let (a, b) = (n / 2, n - 1);
    let (ta, tb) = (p.times_s[a], p.times_s[b]);
    let model = |t: f64| m.predict(t).map(|c| mixing_index(&c, m.fill())).ok();
    let (Some(ma), Some(mb)) = (model(ta), model(tb)) else {
        return String::new();
    };
    let (da, db) = (
        mixing_index(&p.c[a], m.fill()),
        mixing_index(&p.c[b], m.fill()),
    );
    format!(
        " From {ta} to {tb} s (the DEM's last half) the DEM's index goes from {da:.3} to {db:.3} (+{:.3}), the model's from {ma:.3} to {mb:.3} (+{:.3}){}.",
        db - da,
        mb - ma,
        if (mb - ma) > 2.0 * (db - da).max(0.005) {
            ": the model mixes faster than the DEM, whose mixing slows, so beyond the DEM's time expect less mixing than predicted"
        } else {
            ""
        }
    )
}

/// What [`fit_profiles`] made.
#[derive(Debug, Clone)]
pub struct FittedProfiles {
    /// The reduced model (written to model.json).
    pub model: ReducedModel,
    /// The figures written (file, caption).
    pub figures: Vec<(String, String)>,
}

/// A user's own profiles (from any program) through the fit stage of
/// [`process`]: the reduced model with its candidates and bootstrap as
/// `kiln run` fits it, written to `out/model.json` (which `kiln predict`
/// reads), the figures of the data with the model, and `out/index.html`;
/// the parameters of `hold`, and the means of the reference runs'
/// `references`, held in every candidate that has them.
pub fn fit_profiles(
    p: &Profiles,
    length_cm: f64,
    out: &Path,
    hold: kiln_fits::fv::Held,
    references: Option<crate::hold::HeldReferences>,
) -> Result<FittedProfiles> {
    crate::model::check_hold(hold, true)?;
    if let Some(r) = &references {
        crate::model::check_hold(r.mean()?, true)?;
    }
    let created = !out.exists();
    let lock = kiln_dem::OutputLock::acquire(out)?;
    let m = match fit_full(p, length_cm, hold, references) {
        Ok(m) => m,
        Err(e) => {
            // nothing left behind: the folder this call made, now empty
            drop(lock);
            if created {
                let _ = std::fs::remove_dir(out);
            }
            return Err(e);
        }
    };
    m.write(&out.join(crate::run_dir::file::MODEL))?;
    let mut figs = vec![];
    for (name, caption, svg) in data_figures(p, &m, length_cm, false, Source::Data) {
        write_svg(&out.join(name), &svg?)?;
        figs.push((name.to_string(), caption));
    }
    let mut summary = vec![format!(
        "{} profiles, t = {} to {} s, {} slices of a {} cm cylinder",
        p.times_s.len(),
        m.data_t_s.0,
        m.data_t_s.1,
        m.slices,
        m.length_cm
    )];
    summary.extend(m.summary());
    crate::report::index_html_with_estimates(
        out,
        "kiln fit",
        &m.estimates(false),
        &summary,
        &figs,
    )?;
    Ok(FittedProfiles {
        model: m,
        figures: figs,
    })
}

/// Writes the prediction files: prediction.csv, predict.json, and their
/// figures, with the time to a mixing index of 0.95.
pub fn write_prediction(dir: &Path, m: &ReducedModel, until: f64) -> Result<Prediction> {
    write_prediction_at(dir, m, until, None, crate::predict::DEFAULT_LEVEL, None).map(|p| p.0)
}

/// [`write_prediction`] at exactly the times `times_s` where given (61
/// times from 0 to `until` otherwise), with the time to the mixing index
/// `level`; where `data` is given (at those times), the prediction judged
/// on it ([`crate::against`]) in predict.json and against.csv.
pub fn write_prediction_at(
    dir: &Path,
    m: &ReducedModel,
    until: f64,
    times_s: Option<Vec<f64>>,
    level: f64,
    data: Option<&Profiles>,
) -> Result<(Prediction, Option<crate::against::Against>)> {
    let mut pr = match times_s {
        None => predict(m, until, 61, level)?,
        Some(t) => crate::predict::predict_at(m, t, until, level)?,
    };
    pr.rivals = crate::rivals::rivals(m, &pr, until)?;
    let judged = data
        .map(|d| crate::against::against(&pr, d, m.data_t_s.1))
        .transpose()?;
    write_prediction_files(dir, m, &pr, until, judged.as_ref())?;
    if let Some(j) = &judged {
        kiln_pde::file::write_atomic(&dir.join("against.csv"), j.to_csv().as_bytes())
            .map_err(|e| fail!("{e}"))?;
    }
    Ok((pr, judged))
}

/// Writes prediction.csv, predict.json (with the comparison `against`
/// data where given) and prediction_conc_t.svg of the prediction `pr` of
/// `m` to `until`.
fn write_prediction_files(
    dir: &Path,
    m: &ReducedModel,
    pr: &Prediction,
    until: f64,
    against: Option<&crate::against::Against>,
) -> Result<()> {
    prediction_profiles(pr)
        .write(&dir.join(crate::run_dir::file::PREDICTION))
        .map_err(|e| fail!("{e}"))?;
    let interfaces: Vec<serde_json::Value> = pr
        .times_s
        .iter()
        .zip(&pr.c)
        .zip(&pr.mixing)
        .map(|((&t, c), &mi)| {
            let (z, w) = crate::predict::interface(&pr.z_cm, c);
            serde_json::json!({"t_s": t, "interface_z_cm": z, "interface_width_cm": w, "mixing_index": mi})
        })
        .collect();
    let j = serde_json::json!({
        "model": m,
        "until_s": until,
        "mixing_level": pr.level,
        "t_mixed_s": pr.t_mixed_s,
        "t_mixed_spread_s": pr.spread.as_ref().map(|s| [s.t_mixed_s.0, s.t_mixed_s.1]),
        "spread_basis": pr.spread.as_ref().map(|s| s.basis.clone()),
        "bootstrap_interval": pr.interval.as_ref().map(|i| serde_json::json!({
            "refits": i.resamples,
            "mixing_index_end": [i.mixing_end.0, i.mixing_end.1],
            "t_mixed_s": [i.t_mixed_s.0, i.t_mixed_s.1],
            "refits_reaching_level": i.reached,
        })),
        "rivals": pr.rivals.as_ref().map(|r| serde_json::json!({
            "tolerance": r.tolerance,
            "chosen_heldout_rms": r.chosen_heldout_rms,
            "candidates": r.rivals,
            "mixing_index_end": [r.mixing_index_end.0, r.mixing_index_end.1],
            "words": r.words(m.selected, pr),
        })),
        "warnings": m
            .extrapolation_warning(until)
            .into_iter()
            .chain(pr.rivals.as_ref().map(|r| r.words(m.selected, pr)))
            .chain(crate::predict::interval_warning(pr))
            .collect::<Vec<_>>(),
        "against": against.map(|a| serde_json::json!({
            "fitted_to_s": a.fitted_to_s,
            "heldout_times": a.heldout_times,
            "worst_heldout_rms": a.worst_heldout_rms.map(|w| w.0),
            "worst_heldout_rms_t_s": a.worst_heldout_rms.map(|w| w.1),
            "mixing_miss_last": a.mixing_miss_last,
            "words": a.words(),
        })),
        "times": interfaces,
    });
    kiln_pde::file::write_atomic(
        &dir.join(crate::run_dir::file::PREDICT_JSON),
        serde_json::to_string_pretty(&j).expect("json").as_bytes(),
    )
    .map_err(|e| fail!("{e}"))?;
    write_svg(
        &dir.join("prediction_conc_t.svg"),
        &figures::run::conc_t_svg(
            &prediction_profiles(pr),
            m.length_cm,
            m.interface_cm,
            "C(z, t) predicted by the reduced model",
        )?,
    )?;
    Ok(())
}

/// ", over N processes (resumed)" for a run.json whose run was resumed.
fn segments_note(run: &RunRecord) -> String {
    match run.segments {
        n if n > 1 => format!(", over {n} processes (resumed)"),
        _ => String::new(),
    }
}
