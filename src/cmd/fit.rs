//! `kiln fit`: the flags of kiln-pipeline's [`kiln_pipeline::fit`] (the
//! norm method, the exact series, the erf solution or kiln-pde's finite
//! volumes, with errors and diagnostics), its text or JSON, and with
//! `--out` the reduced model as `kiln run` fits it.

use std::path::PathBuf;

use kiln_fits::fv;
use kiln_fits::norm::Sampling;
use kiln_pde::file::Profiles;
use kiln_pipeline::fit::{FitMethod, FitRequest};

use crate::error::{input, CmdResult};

/// Flags of `kiln fit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profiles: tidy CSV t_s,z_cm,c at slice centres.
    pub profiles: PathBuf,
    /// The method (default: the paper's norm method, or the exact series
    /// where the data's step lies off the middle, which the norm does not
    /// take).
    #[arg(long, value_enum)]
    pub method: Option<Method>,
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
    /// fv method: the form of D(C).
    #[arg(long, value_enum, default_value_t = DiffusionArg::Constant)]
    pub diffusion: DiffusionArg,
    /// fv method: the drift.
    #[arg(long, value_enum, default_value_t = DriftArg::None)]
    pub drift: DriftArg,
    /// fv method: a Gaussian drift profile of this width (cm) at the interface (default: uniform).
    #[arg(long)]
    pub drift_width_cm: Option<f64>,
    /// fv method: fit a time offset t0 too.
    #[arg(long)]
    pub t0: bool,
    /// fv method: cells of the kiln-pde grid (default 40 per slice, at least 200).
    #[arg(long)]
    pub cells: Option<usize>,
    /// fv method and --out: hold parameters at these values, not fitted
    /// (NAME=VALUE in file units, comma-separated, e.g.
    /// tau_s=21,u_inf_cm_s=-0.066: a reference run's counter-flux), or a
    /// drift in proportion to the fitted D (u_inf_per_d_per_cm=-1.9: u_inf
    /// = -1.9 per cm times D); with --out, in every candidate that has them.
    #[arg(long, value_delimiter = ',', value_parser = parse_hold, allow_negative_numbers = true)]
    pub hold: Vec<(String, f64)>,
    /// With --out: hold the means of reference runs' values, a CSV with a
    /// header of parameter names (tau_s,u_inf_cm_s or
    /// tau_s,u_inf_per_d_per_cm) and a row per run; the
    /// bootstrap holds each row in turn, and the prediction's interval is
    /// for a new run of the same scene (the rows' scatter, Student t).
    #[arg(long)]
    pub hold_from: Option<PathBuf>,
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

/// One `NAME=VALUE` of `--hold`.
fn parse_hold(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}`: allowed NAME=VALUE, e.g. tau_s=21"))?;
    let v: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("`{s}`: the value `{value}` is not a number"))?;
    Ok((name.trim().to_string(), v))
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

/// The forms of D(C) of `kiln fit --method fv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DiffusionArg {
    /// One D.
    Constant,
    /// D0 + (D1 - D0) C.
    Linear,
    /// D0 exp(beta C).
    Exponential,
    /// D0 + D1 C^n.
    Power,
    /// Piecewise linear through 2 equally spaced nodes in C.
    Table2,
    /// Through 3 nodes.
    Table3,
    /// Through 4 nodes.
    Table4,
    /// Through 5 nodes.
    Table5,
}

impl From<DiffusionArg> for fv::DiffusionForm {
    fn from(d: DiffusionArg) -> Self {
        use fv::DiffusionForm as F;
        match d {
            DiffusionArg::Constant => F::Constant,
            DiffusionArg::Linear => F::Linear,
            DiffusionArg::Exponential => F::Exponential,
            DiffusionArg::Power => F::Power,
            DiffusionArg::Table2 => F::Table(2),
            DiffusionArg::Table3 => F::Table(3),
            DiffusionArg::Table4 => F::Table(4),
            DiffusionArg::Table5 => F::Table(5),
        }
    }
}

/// The drift terms of `kiln fit --method fv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DriftArg {
    /// No drift.
    None,
    /// u C (1 - C), an exchange between the species.
    Exchange,
    /// v C, advection of the small species.
    Advective,
    /// u_inf (1 - exp(-t/tau)) C (1 - C): an exchange that builds up over tau (a forming core).
    #[value(name = "building-exchange")]
    BuildingExchange,
    /// No drift: a core beside the flowing layer traps small grains (rate k, preference beta, fraction phi).
    #[value(name = "two-compartment")]
    TwoCompartment,
}

impl From<DriftArg> for fv::DriftForm {
    fn from(d: DriftArg) -> Self {
        match d {
            DriftArg::None => fv::DriftForm::None,
            DriftArg::Exchange => fv::DriftForm::Exchange,
            DriftArg::Advective => fv::DriftForm::Advective,
            DriftArg::BuildingExchange => fv::DriftForm::BuildingExchange,
            DriftArg::TwoCompartment => fv::DriftForm::TwoCompartment,
        }
    }
}

impl From<Method> for FitMethod {
    fn from(m: Method) -> FitMethod {
        match m {
            Method::Norm => FitMethod::Norm,
            Method::Series => FitMethod::Series,
            Method::Erf => FitMethod::Erf,
            Method::Fv => FitMethod::Fv,
        }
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
    let hold = fv::Held::from_cm(&a.hold)?;
    if !hold.is_empty() && a.method != Some(Method::Fv) && a.out.is_none() {
        return Err(input(
            "--hold applies to --method fv and to the reduced model of --out: give one of them"
                .into(),
        ));
    }
    let references = match &a.hold_from {
        None => None,
        Some(_) if a.out.is_none() => {
            return Err(input(
                "--hold-from applies to the reduced model of --out: give --out DIR".into(),
            ))
        }
        Some(path) => Some(kiln_pipeline::hold::HeldReferences::read(path)?),
    };
    let p = Profiles::read(&a.profiles)?;
    let method = a
        .method
        .map(Into::into)
        .unwrap_or_else(|| kiln_pipeline::fit::default_method(&p, a.length_cm));
    let req = FitRequest {
        method,
        hold: if method == FitMethod::Fv {
            hold
        } else {
            fv::Held::NONE
        },
        length_cm: a.length_cm,
        window_s,
        sampling: match a.sampling {
            SamplingArg::SliceAverages => Sampling::SliceAverages,
            SamplingArg::PointValues => Sampling::PointValues,
        },
        bootstrap: a.bootstrap,
        block: a.block,
        diffusion: a.diffusion.into(),
        drift: a.drift.into(),
        drift_width_cm: a.drift_width_cm,
        t0: a.t0,
        cells: a.cells,
        t_cut_s: a.t_cut_s,
        omega_rpm: a.omega_rpm,
    };
    let report = kiln_pipeline::fit::fit(&p, &req)?;
    if let Some(out) = &a.out {
        // the reduced model is fitted to the window's profiles whatever the
        // method (the norm method's window is that of its line only)
        let windowed;
        let profiles = match req.window_s {
            Some(w) if req.method == kiln_pipeline::fit::FitMethod::Norm => {
                windowed = kiln_pipeline::fit::in_window(&p, w)?;
                &windowed
            }
            _ => report.fitted_profiles(),
        };
        let f = kiln_pipeline::process::fit_profiles(
            profiles,
            report.data.length_cm,
            out,
            hold,
            references,
        )?;
        eprintln!(
            "kiln fit: the reduced model ({}) in {}; predict with: kiln predict {} --until 600 --out DIR",
            f.model.describe(),
            out.join(kiln_pipeline::run_dir::file::MODEL).display(),
            out.join(kiln_pipeline::run_dir::file::MODEL).display()
        );
        eprintln!("kiln fit: {}", f.model.summary()[1]);
        // what the choice itself found (the method's own warnings are in
        // the report below)
        let text = report.text().join("\n");
        for w in f
            .model
            .warnings
            .iter()
            .filter(|w| !text.contains(w.as_str()))
        {
            eprintln!("kiln fit: warning: {w}");
        }
    }
    if a.json {
        let j = serde_json::to_string(&report)
            .map_err(|e| crate::error::failed(anyhow::anyhow!("kiln fit --json: {e}")))?;
        println!("{j}");
    } else {
        for line in report.text() {
            println!("{line}");
        }
    }
    Ok(())
}
