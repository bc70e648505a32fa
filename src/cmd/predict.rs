//! `kiln predict`: long-time mixing from a fitted model (model.json), or
//! with `--at` from a collected sweep's models, without DEM.

use std::path::PathBuf;

use kiln_pde::file::Profiles;
use kiln_pipeline::figures::run::mixing_svg_labelled;
use kiln_pipeline::figures::write_svg;
use kiln_pipeline::model::{CandidateName, ReducedModel};
use kiln_pipeline::process::write_prediction_at;
use kiln_pipeline::sweep::interpolate::interpolate;

use crate::error::{failed, input, CmdResult};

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
    /// Predict at exactly these times (s, increasing), e.g. 25,30,40,50:
    /// prediction.csv holds the slice averages at them (the DEM's slices),
    /// to compare with data the model was not fitted to.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, conflicts_with_all = ["until", "every_s"])]
    pub times_s: Option<Vec<f64>>,
    /// Predict every DT seconds from 0 to --until.
    #[arg(long, allow_negative_numbers = true)]
    pub every_s: Option<f64>,
    /// Judge the prediction on data (a CSV `t_s,z_cm,c` on the model's
    /// slices, e.g. the DEM's later profiles): predicts at exactly its
    /// times and writes against.csv (slice RMS and mixing indices per
    /// time, the times the model was fitted to marked) and the held-out
    /// result in predict.json and the words.
    #[arg(long, conflicts_with_all = ["until", "times_s", "every_s"])]
    pub against: Option<PathBuf>,
    /// The candidate of model.json that predicts (default: its `selected`,
    /// the candidate that best predicted held-out data).
    #[arg(long, value_enum)]
    pub candidate: Option<Candidate>,
    /// The mixing index whose time (with its bootstrap interval) is
    /// reported: 0 segregated, 1 mixed.
    #[arg(long, default_value_t = kiln_pipeline::predict::DEFAULT_LEVEL, allow_negative_numbers = true)]
    pub level: f64,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// `kiln predict`.
pub fn predict(a: &PredictArgs) -> CmdResult {
    // the flags first: a bad one is named before any file is read
    kiln_pipeline::check_until("--until", a.until).map_err(input)?;
    kiln_pipeline::predict::check_level("--level", a.level).map_err(input)?;
    let (times, until) = match (&a.times_s, a.every_s) {
        (Some(t), _) => {
            kiln_pipeline::predict::check_times("--times-s", t).map_err(input)?;
            (Some(t.clone()), t[t.len() - 1])
        }
        (None, Some(dt)) => (
            Some(kiln_pipeline::predict::every(dt, a.until).map_err(input)?),
            a.until,
        ),
        (None, None) => (None, a.until),
    };
    let data = match &a.against {
        Some(f) => {
            let d = Profiles::read(f)?;
            kiln_pipeline::predict::check_times("--against (its times)", &d.times_s)
                .map_err(input)?;
            Some(d)
        }
        None => None,
    };
    let (times, until) = match &data {
        Some(d) => (Some(d.times_s.clone()), d.times_s[d.times_s.len() - 1]),
        None => (times, until),
    };
    let mut m = match a.at {
        None => ReducedModel::read(&a.model)?,
        Some(x) => interpolate(&a.model, x)?,
    };
    if let Some(c) = a.candidate.map(CandidateName::from) {
        if c != CandidateName::Constant && !m.candidates.iter().any(|k| k.name == c) {
            let mut names: Vec<&str> = m.candidates.iter().map(|k| k.name.name()).collect();
            if !names.contains(&"constant") {
                names.insert(0, "constant");
            }
            return Err(input(format!(
                "invalid `--candidate` = {c}: allowed {} (the candidates of {})",
                names.join(" | "),
                a.model.display()
            )));
        }
        m.selected = c;
    }
    if let (Some(d), Some(f)) = (&data, &a.against) {
        kiln_pipeline::against::check_slices(&m, d, &f.display().to_string())?;
    }
    let _lock = kiln_dem::OutputLock::acquire(&a.out)?;
    let (pr, judged) =
        write_prediction_at(&a.out, &m, until, times, a.level, data.as_ref()).map_err(failed)?;
    let (dem, label) = match (&data, &a.against) {
        (Some(d), Some(f)) => (
            d.clone(),
            format!(
                "data ({})",
                f.file_name().unwrap_or(f.as_os_str()).to_string_lossy()
            ),
        ),
        _ => (
            Profiles {
                times_s: vec![],
                z_cm: pr.z_cm.clone(),
                c: vec![],
            },
            "data".into(),
        ),
    };
    write_svg(
        &a.out.join("mixing.svg"),
        &mixing_svg_labelled(&pr, &dem, &label, judged.as_ref().map(|j| j.fitted_to_s))
            .map_err(failed)?,
    )
    .map_err(failed)?;
    kiln_pipeline::report::index_html(
        &a.out,
        "kiln predict",
        &[
            format!("model {}: {}", a.model.display(), m.describe()),
            format!(
                "time to a mixing index of {}: {}",
                pr.level,
                kiln_pipeline::predict::mixed_words(&pr, until)
            ),
        ]
        .into_iter()
        .chain(judged.as_ref().map(|j| {
            format!(
                "against {}: {} (against.csv)",
                a.against.as_ref().unwrap().display(),
                j.words()
            )
        }))
        .chain(
            m.extrapolation_warning(until)
                .into_iter()
                .chain(kiln_pipeline::predict::interval_warning(&pr))
                .map(|w| format!("warning: {w}")),
        )
        .collect::<Vec<_>>(),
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
    if let Some(w) = m.extrapolation_warning(until) {
        eprintln!("kiln predict: warning: {w}");
    }
    if let Some(r) = &pr.rivals {
        eprintln!("kiln predict: warning: {}", r.words(m.selected, &pr));
    }
    if let Some(w) = kiln_pipeline::predict::interval_warning(&pr) {
        eprintln!("kiln predict: warning: {w}");
    }
    if let Some(j) = &judged {
        println!(
            "kiln predict: against {}: {}; per time in against.csv",
            a.against.as_ref().unwrap().display(),
            j.words()
        );
    }
    println!(
        "kiln predict: {} to {} s; mixing index {}: {}; wrote prediction.csv, predict.json, mixing.svg, prediction_conc_t.svg, index.html in {}",
        m.describe(),
        until,
        pr.level,
        kiln_pipeline::predict::mixed_words(&pr, until),
        a.out.display()
    );
    Ok(())
}

/// The candidates of model.json (`kiln predict --candidate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Candidate {
    /// Constant D.
    #[value(name = "constant")]
    Constant,
    /// D(C) = d0 + d1 C.
    #[value(name = "linear")]
    Linear,
    /// Constant D with an exchange drift u C (1 - C).
    #[value(name = "constant+exchange")]
    ConstantExchange,
    /// Constant D with an advective drift v C.
    #[value(name = "constant+advective")]
    ConstantAdvective,
    /// Constant D with a counter-flux u_inf (1 - exp(-t/tau)) C (1 - C) that builds up.
    #[value(name = "constant+building-exchange")]
    ConstantBuildingExchange,
    /// A flowing layer with constant D beside a core that traps small grains.
    #[value(name = "two-compartment")]
    TwoCompartment,
}

impl From<Candidate> for kiln_pipeline::model::CandidateName {
    fn from(c: Candidate) -> Self {
        use kiln_pipeline::model::CandidateName as N;
        match c {
            Candidate::Constant => N::Constant,
            Candidate::Linear => N::Linear,
            Candidate::ConstantExchange => N::ConstantExchange,
            Candidate::ConstantAdvective => N::ConstantAdvective,
            Candidate::ConstantBuildingExchange => N::ConstantBuildingExchange,
            Candidate::TwoCompartment => N::TwoCompartment,
        }
    }
}
