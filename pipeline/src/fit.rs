//! `kiln fit` as a library call: a constant D fitted to concentration
//! profiles by one of four methods (the paper's norm method, Eq.
//! (short_t); the exact series; the infinite-cylinder erf; kiln-pde's
//! finite volumes with D(C), a drift and t0), each with Jacobian standard
//! errors and, on request, a moving-block bootstrap over time; beside it,
//! unasked, the interface's growth and the window dependence of D
//! (kiln-fits' `growth`).
//!
//! [`fit`] returns a [`FitReport`]: a typed, serialisable record (the JSON
//! of `kiln fit --json`) and the lines of its text report.

use std::collections::BTreeMap;

use kiln_fits::data::SliceData;
use kiln_fits::norm::{self, NormOptions, Sampling};
use kiln_fits::uncertainty::{
    block_bootstrap_params, block_length, error_inflation, lag1_autocorrelation, Bootstrap,
    BOOTSTRAP_SEED,
};
use kiln_fits::{erf, fv, series};
use kiln_pde::file::Profiles;
use serde::Serialize;

use crate::error::Result;

/// The fitting methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FitMethod {
    /// The paper's norm method: ||A||^2 against sqrt(t), Eq. (short_t).
    Norm,
    /// Least squares of the exact series solution (constant D).
    Series,
    /// Least squares of the infinite-cylinder erf solution (early times).
    Erf,
    /// kiln-pde's finite volumes: D(C), drift, t0.
    Fv,
}

impl FitMethod {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FitMethod::Norm => "norm",
            FitMethod::Series => "series",
            FitMethod::Erf => "erf",
            FitMethod::Fv => "fv",
        }
    }
}

/// What to fit, and how.
#[derive(Debug, Clone)]
pub struct FitRequest {
    /// The method.
    pub method: FitMethod,
    /// Cylinder length, cm (None: inferred from the slice centres).
    pub length_cm: Option<f64>,
    /// For the norm method the window of its line; for the others the
    /// profiles fitted, s.
    pub window_s: Option<(f64, f64)>,
    /// How the data sample C.
    pub sampling: Sampling,
    /// Resamples of a block bootstrap over time (0: none).
    pub bootstrap: usize,
    /// Profiles per bootstrap block (None: from the residuals).
    pub block: Option<usize>,
    /// fv: the form of D(C).
    pub diffusion: fv::DiffusionForm,
    /// fv: the drift.
    pub drift: fv::DriftForm,
    /// fv: a Gaussian drift profile of this width at the interface, cm.
    pub drift_width_cm: Option<f64>,
    /// fv: fit t0 too.
    pub t0: bool,
    /// fv: cells of the kiln-pde grid.
    pub cells: Option<usize>,
    /// fv: parameters held at given values, not fitted.
    pub hold: fv::Held,
    /// erf: the last time fitted, s.
    pub t_cut_s: Option<f64>,
    /// The drum's speed, rpm, to give the diagnostics' windows in revolutions.
    pub omega_rpm: Option<f64>,
}

impl FitRequest {
    /// Checks the request: settings that only one method reads are refused
    /// with the others, so that none is ignored without a word (issue 21,
    /// item 6); ranges are named.
    pub fn check(&self) -> Result<()> {
        let method = self.method.name();
        let mut only_fv = vec![];
        if self.diffusion != fv::DiffusionForm::Constant {
            only_fv.push("--diffusion");
        }
        if self.drift != fv::DriftForm::None {
            only_fv.push("--drift");
        }
        if self.drift_width_cm.is_some() {
            only_fv.push("--drift-width-cm");
        }
        if self.t0 {
            only_fv.push("--t0");
        }
        if self.cells.is_some() {
            only_fv.push("--cells");
        }
        if !self.hold.is_empty() {
            only_fv.push("--hold");
        }
        if self.method != FitMethod::Fv && !only_fv.is_empty() {
            return Err(crate::input(format!(
                "{} appl{} to --method fv only, not to --method {method}",
                only_fv.join(", "),
                if only_fv.len() == 1 { "ies" } else { "y" }
            )));
        }
        if self.method != FitMethod::Erf && self.t_cut_s.is_some() {
            return Err(crate::input(format!(
                "--t-cut-s applies to --method erf only, not to --method {method} (use --window-s)"
            )));
        }
        if self.block.is_some() && self.bootstrap == 0 {
            return Err(crate::input(
                "--block sets the bootstrap's block length: give --bootstrap N too".into(),
            ));
        }
        if let Some((a, b)) = self.window_s {
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(crate::input(format!(
                    "invalid `--window-s` = {a},{b}: allowed t_min < t_max"
                )));
            }
        }
        if let Some(w) = self.omega_rpm {
            if !(w.is_finite() && w > 0.0) {
                return Err(crate::input(format!(
                    "invalid `--omega-rpm` = {w}: allowed a speed > 0 rpm"
                )));
            }
        }
        Ok(())
    }
}

/// What the data are, as kiln read them: echoed before any result so that
/// a unit or a layout read wrongly is seen (issue 21, item 6).
#[derive(Debug, Clone, Serialize)]
pub struct DataSummary {
    /// Slices.
    pub slices: usize,
    /// Distance between slice centres, cm.
    pub spacing_cm: f64,
    /// Cylinder length, cm.
    pub length_cm: f64,
    /// Whether the length was inferred from the centres.
    pub length_inferred: bool,
    /// Profiles.
    pub times: usize,
    /// First time, s.
    pub t_min_s: f64,
    /// Last time, s.
    pub t_max_s: f64,
    /// Smallest c.
    pub c_min: f64,
    /// Largest c.
    pub c_max: f64,
    /// Where the initial step lies, cm (z = 0 the middle), from the first
    /// profile's mass.
    pub interface_cm: f64,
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
            // the slices tile L (SliceData checked the centres)
            spacing_cm: data.length_m * 1e2 / n as f64,
            length_cm: data.length_m * 1e2,
            length_inferred,
            times: p.times_s.len(),
            t_min_s: p.times_s[0],
            t_max_s: p.times_s[p.times_s.len() - 1],
            c_min: lo,
            c_max: hi,
            interface_cm: data.interface_m * 1e2,
        }
    }

    fn text(&self) -> Vec<String> {
        let mut out = vec![format!(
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
            self.t_min_s,
            self.t_max_s,
            sig(self.c_min),
            sig(self.c_max)
        )];
        if self.interface_cm != 0.0 {
            out.push(format!(
                "  the species that c counts fills {:.1} % of the drum: its step starts at z_cm = {:.3} (from the first profile's mass), not at the middle",
                100.0 * kiln_fits::data::fill_fraction(self.length_cm, self.interface_cm),
                self.interface_cm
            ));
        }
        if !(1.0..=1e4).contains(&self.length_cm) {
            out.push(format!(
                "  warning: a cylinder {} cm long: is z in cm? (a column z_mm or z_m is converted)",
                sig(self.length_cm)
            ));
        }
        out
    }
}

/// The norm method's result (Eq. short_t, bias-calibrated).
#[derive(Debug, Clone, Serialize)]
pub struct NormResult {
    /// D from the slope, cm^2/s.
    pub d_cm2_s: f64,
    /// Its standard error.
    pub d_stderr_cm2_s: f64,
    /// D by the paper's text relation applied to ||A||.
    pub d_as_stated_cm2_s: f64,
    /// D with the method's bias for these slices, times and sampling removed.
    pub d_calibrated_cm2_s: f64,
    /// Its standard error.
    pub d_calibrated_stderr_cm2_s: f64,
    /// Slope of ||A||^2 against sqrt(t).
    pub slope_per_sqrt_s: f64,
    /// Its standard error.
    pub slope_per_sqrt_s_stderr: f64,
    /// Intercept.
    pub intercept: f64,
    /// Its standard error.
    pub intercept_stderr: f64,
    /// Correlation of intercept and slope.
    pub correlation_intercept_slope: f64,
    /// The line's window, s.
    pub t_min_s: f64,
    /// The line's window, s.
    pub t_max_s: f64,
    /// Profiles on the line.
    pub points: usize,
    /// Whether the window was chosen automatically.
    pub automatic_window: bool,
    /// Cylinder length, cm.
    pub length_cm: f64,
    /// The relation used, in words.
    pub relation: String,
}

/// A least-squares fit of an exact solution (series or erf).
#[derive(Debug, Clone, Serialize)]
pub struct ExactResult {
    /// D, cm^2/s.
    pub d_cm2_s: f64,
    /// Its Jacobian standard error.
    pub d_stderr_cm2_s: f64,
    /// Residual standard deviation.
    pub sigma: f64,
    /// Points fitted.
    pub points: usize,
    /// Gauss-Newton iterations (series).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterations: Option<usize>,
    /// Wall time of the fit, s (series).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_s: Option<f64>,
    /// The last time fitted, s (erf).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t_cut_s: Option<f64>,
    /// Cylinder length, cm.
    pub length_cm: f64,
}

/// The finite-volume fit.
#[derive(Debug, Clone, Serialize)]
pub struct FvResult {
    /// The form of D(C).
    pub diffusion: String,
    /// The drift.
    pub drift: String,
    /// D, or D at C = 1/2 for the forms with several parameters, cm^2/s.
    pub d_cm2_s: f64,
    /// Its standard error (the delta method for D(1/2)).
    pub d_stderr_cm2_s: f64,
    /// The other parameters, `NAME` and `NAME_stderr`, and their
    /// correlations `corr_A_B`.
    #[serde(flatten)]
    pub parameters: BTreeMap<String, f64>,
    /// Residual sum of squares.
    pub rss: f64,
    /// Points fitted.
    pub points: usize,
    /// Akaike information criterion.
    pub aic: f64,
    /// Bayesian information criterion.
    pub bic: f64,
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
    /// Cells of the grid.
    pub cells: usize,
    /// The parameters held at their values (`--hold`; their `_stderr` is 0).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub held: Vec<String>,
    /// Warnings of the fit.
    pub warnings: Vec<String>,
}

/// One method's result, tagged by `method` in the JSON.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "method", rename_all = "lowercase")]
pub enum MethodResult {
    /// The norm method.
    Norm(NormResult),
    /// The exact series.
    Series(ExactResult),
    /// The erf solution.
    Erf(ExactResult),
    /// Finite volumes.
    Fv(FvResult),
}

/// A bootstrap's fields: D's standard error and 95 % interval, and every
/// other parameter's standard error as `NAME_bootstrap_stderr`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct BootstrapFields {
    /// D's bootstrap standard error, cm^2/s (null without a bootstrap).
    pub d_bootstrap_stderr_cm2_s: Option<f64>,
    /// D's 95 % percentile interval, cm^2/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub d_bootstrap_ci95_cm2_s: Option<[f64; 2]>,
    /// Resamples drawn.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bootstrap_resamples: Option<usize>,
    /// Resamples whose fit converged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bootstrap_converged: Option<usize>,
    /// Profiles per block.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bootstrap_block: Option<usize>,
    /// `NAME_bootstrap_stderr` of the other parameters.
    #[serde(flatten)]
    pub others: BTreeMap<String, f64>,
}

impl BootstrapFields {
    fn of(b: &Option<Bootstrap>, names: &[&str]) -> BootstrapFields {
        let Some(b) = b else {
            return BootstrapFields::default();
        };
        BootstrapFields {
            d_bootstrap_stderr_cm2_s: Some(b.stderr[0]),
            d_bootstrap_ci95_cm2_s: Some([b.lo95[0], b.hi95[0]]),
            bootstrap_resamples: Some(b.resamples),
            bootstrap_converged: Some(b.converged),
            bootstrap_block: Some(b.block),
            others: names
                .iter()
                .enumerate()
                .skip(1)
                .map(|(i, n)| (format!("{n}_bootstrap_stderr"), b.stderr[i]))
                .collect(),
        }
    }
}

/// alpha and the local D on one window.
#[derive(Debug, Clone, Serialize)]
pub struct GrowthRecord {
    /// Window, s.
    pub t_min_s: f64,
    /// Window, s.
    pub t_max_s: f64,
    /// The flow's start, s (0 where no later start is resolved).
    pub t0_s: f64,
    /// Its standard error, s.
    pub t0_stderr_s: f64,
    /// Profiles in the window.
    pub profiles: usize,
    /// sigma^2 ~ (t - t0)^alpha.
    pub alpha: f64,
    /// Its standard error.
    pub alpha_stderr: f64,
    /// The local D, cm^2/s.
    pub d_local_cm2_s: f64,
    /// Its standard error.
    pub d_local_stderr_cm2_s: f64,
}

/// A constant D on one window `[0, T]`.
#[derive(Debug, Clone, Serialize)]
pub struct WindowRecord {
    /// T, s.
    pub t_max_s: f64,
    /// D, cm^2/s.
    pub d_cm2_s: f64,
    /// Its standard error.
    pub d_stderr_cm2_s: f64,
}

/// The window dependence of a constant D.
#[derive(Debug, Clone, Serialize)]
pub struct StabilityRecord {
    /// D on each window.
    pub windows: Vec<WindowRecord>,
    /// The largest difference between two windows in their combined errors.
    pub worst_z: f64,
    /// Whether D depends on the window beyond its errors.
    pub depends_on_window: bool,
}

/// How a fit's residuals are correlated in time. The Jacobian standard
/// errors treat the profiles as independent; profiles of one DEM run share
/// their fluctuations over seconds, and then those errors are too small by
/// about [`error_inflation`]`(phi) = sqrt((1 + phi) / (1 - phi))` (AR(1)
/// residuals with lag-1 autocorrelation `phi`). `--bootstrap N` measures
/// the error with blocks of consecutive profiles instead.
#[derive(Debug, Clone, Serialize)]
pub struct ResidualCorrelation {
    /// The lag-1 autocorrelation of the residuals in time, pooled over the
    /// slices (profiles whose residuals are all zero left out).
    pub lag1_autocorrelation: f64,
    /// The median spacing of the profiles fitted, s: the lag's length.
    pub profile_spacing_s: f64,
    /// sqrt((1 + phi) / (1 - phi)) (1 for phi <= 0).
    pub jacobian_error_inflation: f64,
}

/// Above this inflation the text report warns that the Jacobian errors are
/// too small (by half again or more).
const INFLATION_WARNING: f64 = 1.5;

impl ResidualCorrelation {
    fn of(residuals: &[Vec<f64>], times_s: &[f64]) -> ResidualCorrelation {
        let phi = lag1_autocorrelation(residuals);
        let mut gaps: Vec<f64> = times_s.windows(2).map(|w| w[1] - w[0]).collect();
        gaps.sort_by(f64::total_cmp);
        ResidualCorrelation {
            lag1_autocorrelation: phi,
            profile_spacing_s: gaps.get(gaps.len() / 2).copied().unwrap_or(f64::NAN),
            jacobian_error_inflation: error_inflation(phi),
        }
    }

    fn text(&self, bootstrapped: bool, lines: &mut Vec<String>) {
        lines.push(format!(
            "  residuals: lag-1 autocorrelation {:.2} in time (profiles {} s apart)",
            self.lag1_autocorrelation,
            (self.profile_spacing_s * 1e3).round() / 1e3
        ));
        if self.jacobian_error_inflation > INFLATION_WARNING && !bootstrapped {
            lines.push(format!(
                "  warning: the residuals are correlated in time: the +- errors above assume independent profiles and understate the error (by sqrt((1 + phi)/(1 - phi)) = {:.1} for AR(1) residuals); --bootstrap N measures it with blocks of consecutive profiles, and only repeated runs measure the scatter between realisations",
                self.jacobian_error_inflation
            ));
        }
    }
}

/// Everything `kiln fit` reports: its JSON, and [`FitReport::text`].
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    /// The method's result.
    #[serde(flatten)]
    pub result: MethodResult,
    /// The bootstrap, where one ran.
    #[serde(flatten)]
    pub bootstrap: BootstrapFields,
    /// How the fit's residuals are correlated in time.
    pub residual_correlation: ResidualCorrelation,
    /// What was read.
    pub data: DataSummary,
    /// alpha and the local D on octave windows.
    pub growth: Vec<GrowthRecord>,
    /// The window dependence of a constant D.
    pub window_stability: Option<StabilityRecord>,
    #[serde(skip)]
    lines: Vec<String>,
    #[serde(skip)]
    fitted: Profiles,
}

impl FitReport {
    /// The text report, a line each.
    pub fn text(&self) -> &[String] {
        &self.lines
    }

    /// The profiles the method fitted: those in the window, see [`windowed`].
    pub fn fitted_profiles(&self) -> &Profiles {
        &self.fitted
    }
}

/// `x` with four significant digits, in plain notation between 1e-4 and
/// 1e6 (a D of 2.2e-6 cm^2/s is not printed as 0.00000).
pub fn sig(x: f64) -> String {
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

/// The profiles a method fits: for the methods other than the norm method,
/// those in the window (the step at t = 0 stays their initial state).
pub fn windowed(p: &Profiles, req: &FitRequest) -> Result<Profiles> {
    match (req.window_s, req.method == FitMethod::Norm) {
        (Some(w), false) => in_window(p, w),
        _ => Ok(p.clone()),
    }
}

/// The profiles of `p` at times in `[t0, t1]` (what `kiln fit --window-s
/// --out` fits the reduced model to, whatever the method); at least two.
pub fn in_window(p: &Profiles, (t0, t1): (f64, f64)) -> Result<Profiles> {
    let mut p = p.clone();
    {
        let keep: Vec<usize> = (0..p.times_s.len())
            .filter(|&k| p.times_s[k] >= t0 - 1e-9 && p.times_s[k] <= t1 + 1e-9)
            .collect();
        if keep.len() < 2 {
            return Err(crate::input(format!(
                "invalid `--window-s` = {t0},{t1}: it holds {} of the data's times (from {} to {} s); allowed a window with at least two",
                keep.len(),
                p.times_s.first().copied().unwrap_or(f64::NAN),
                p.times_s.last().copied().unwrap_or(f64::NAN)
            )));
        }
        p.times_s = keep.iter().map(|&k| p.times_s[k]).collect();
        p.c = keep.iter().map(|&k| p.c[k].clone()).collect();
    }
    Ok(p)
}

/// The method `kiln fit` uses unasked: the paper's norm method, or the
/// exact series where the data's step lies off the middle (the norm is
/// the paper's for its half fill); data that do not read as slices get the
/// norm method, whose fit then names what is wrong with them.
pub fn default_method(p: &Profiles, length_cm: Option<f64>) -> FitMethod {
    match SliceData::from_profiles(p, length_cm) {
        Ok(d) if d.interface_m != 0.0 => FitMethod::Series,
        _ => FitMethod::Norm,
    }
}

/// Fits `p` as `req` asks (see the module's doc).
pub fn fit(p: &Profiles, req: &FitRequest) -> Result<FitReport> {
    req.check()?;
    let p = windowed(p, req)?;
    let data = SliceData::from_profiles(&p, req.length_cm)?;
    let summary = DataSummary::of(&p, &data, req.length_cm.is_none());
    let mut lines = summary.text();
    let (result, boot, names, residuals) = match req.method {
        FitMethod::Fv => fit_fv(&data, req, &mut lines)?,
        FitMethod::Erf => fit_erf(&data, req, &mut lines)?,
        FitMethod::Series => fit_series(&data, req, &mut lines)?,
        FitMethod::Norm => fit_norm(&data, req, &mut lines)?,
    };
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let correlation = ResidualCorrelation::of(&residuals, &data.times_s);
    correlation.text(req.bootstrap > 0, &mut lines);
    bootstrap_text(&boot, &names, &mut lines);
    if let MethodResult::Fv(f) = &result {
        lines.extend(f.warnings.iter().map(|w| format!("  warning: {w}")));
    }
    let resamples = if req.bootstrap > 0 {
        req.bootstrap.min(200)
    } else {
        kiln_fits::growth::DIAGNOSTIC_RESAMPLES
    };
    let d = kiln_fits::growth::diagnostics(&data, req.sampling, resamples, BOOTSTRAP_SEED);
    diagnostics_text(&d, req.omega_rpm, &mut lines);
    Ok(FitReport {
        result,
        bootstrap: BootstrapFields::of(&boot, &names),
        residual_correlation: correlation,
        data: summary,
        growth: d
            .growth
            .iter()
            .map(|w| GrowthRecord {
                t_min_s: w.window_s.0,
                t_max_s: w.window_s.1,
                t0_s: w.t0_s,
                t0_stderr_s: w.t0_stderr_s,
                profiles: w.profiles,
                alpha: w.alpha,
                alpha_stderr: w.alpha_stderr,
                d_local_cm2_s: w.d_local_m2_s * 1e4,
                d_local_stderr_cm2_s: w.d_local_stderr_m2_s * 1e4,
            })
            .collect(),
        window_stability: d.stability.as_ref().map(|s| StabilityRecord {
            windows: s
                .windows
                .iter()
                .map(|w| WindowRecord {
                    t_max_s: w.t_end_s,
                    d_cm2_s: w.d_m2_s * 1e4,
                    d_stderr_cm2_s: w.d_stderr_m2_s * 1e4,
                })
                .collect(),
            worst_z: s.worst_z,
            depends_on_window: s.depends_on_window,
        }),
        lines,
        fitted: p,
    })
}

/// A method's result, its bootstrap, the bootstrap's parameter names and
/// the residuals of the fit (profile in time order, then slice).
type Fitted = (MethodResult, Option<Bootstrap>, Vec<String>, Vec<Vec<f64>>);

/// A bootstrap of the fit `fit` (parameters `names`, D first, in cm^2/s),
/// its block length given or from `residuals`.
fn bootstrap(
    req: &FitRequest,
    data: &SliceData,
    names: &[&str],
    residuals: &[Vec<f64>],
    fit: impl Fn(&SliceData) -> kiln_fits::Result<Vec<f64>> + Sync,
) -> Result<Option<Bootstrap>> {
    if req.bootstrap == 0 {
        return Ok(None);
    }
    let block = req.block.unwrap_or_else(|| block_length(residuals));
    Ok(Some(block_bootstrap_params(
        data,
        names,
        block,
        req.bootstrap,
        BOOTSTRAP_SEED,
        fit,
    )?))
}

fn fit_fv(data: &SliceData, req: &FitRequest, lines: &mut Vec<String>) -> Result<Fitted> {
    let slices = data.c[0].len();
    let cells = req.cells.unwrap_or((40 * slices).max(200));
    let d0 = fv::d_start_m2_s(
        norm::fit(data, &NormOptions::default())
            .ok()
            .map(|f| f.d_m2_s),
    );
    let spec = fv::FvSpec {
        diffusion: req.diffusion,
        drift: req.drift,
        fit_t0: req.t0,
        cells,
        sampling: req.sampling,
        drift_width_m: req.drift_width_cm.map(|w| w * 1e-2),
        held: req.hold,
    };
    let f = fv::fit(data, spec, d0)?;
    // d_cm2_s: the single D, or D at C = 1/2 for the forms with several parameters
    let (d_si, d_se_si) = f.d_half();
    let (d, d_se) = (d_si * 1e4, d_se_si * 1e4);
    // the rest in the file's units
    let names_cm: Vec<&str> = f.parameters.iter().map(|q| q.name_cm()).collect();
    let values_cm: Vec<f64> = (0..f.values.len())
        .map(|i| f.values[i] * f.parameters[i].cm_per_si())
        .collect();
    let stderr_cm: Vec<f64> = (0..f.values.len())
        .map(|i| f.stderr[i] * f.parameters[i].cm_per_si())
        .collect();
    let mut names: Vec<String> = vec!["d_cm2_s".into()];
    names.extend(
        names_cm
            .iter()
            .filter(|n| **n != "d_cm2_s")
            .map(|n| n.to_string()),
    );
    let t0_start = if req.t0 {
        f.values[f.values.len() - 1]
    } else {
        0.0
    };
    let bnames: Vec<&str> = names.iter().map(String::as_str).collect();
    let boot = bootstrap(req, data, &bnames, &f.residuals, |s| {
        let g = fv::fit_near(s, spec, d_si, t0_start)?;
        let mut v = vec![g.d_half().0 * 1e4];
        v.extend(
            g.parameters
                .iter()
                .zip(&g.values)
                .filter(|(q, _)| **q != fv::FvParameter::D)
                .map(|(q, x)| x * q.cm_per_si()),
        );
        Ok(v)
    })?;
    let mut parameters = BTreeMap::new();
    for (i, name) in names_cm.iter().enumerate() {
        if *name != "d_cm2_s" {
            parameters.insert(name.to_string(), values_cm[i]);
            parameters.insert(format!("{name}_stderr"), stderr_cm[i]);
        }
    }
    for i in 0..names_cm.len() {
        for j in i + 1..names_cm.len() {
            parameters.insert(
                format!("corr_{}_{}", names_cm[i], names_cm[j]),
                f.correlation[i][j],
            );
        }
    }
    lines.push(format!(
        "finite-volume fit (kiln-pde, {cells} cells; {} points, {} LM iterations):",
        f.points, f.iterations
    ));
    for (i, name) in names_cm.iter().enumerate() {
        lines.push(if f.held[i] {
            format!("  {name:<10} = {} (held)", sig(values_cm[i]))
        } else {
            format!(
                "  {name:<10} = {} +- {}",
                sig(values_cm[i]),
                sig(stderr_cm[i])
            )
        });
    }
    lines.push(format!(
        "  AIC {:.2}, BIC {:.2}, RSS {:.4e}",
        f.aic, f.bic, f.rss
    ));
    Ok((
        MethodResult::Fv(FvResult {
            diffusion: req.diffusion.name().to_string(),
            drift: req.drift.name().to_string(),
            d_cm2_s: d,
            d_stderr_cm2_s: d_se,
            parameters,
            rss: f.rss,
            points: f.points,
            aic: f.aic,
            bic: f.bic,
            iterations: f.iterations,
            cells,
            held: names_cm
                .iter()
                .zip(&f.held)
                .filter(|(_, h)| **h)
                .map(|(n, _)| n.to_string())
                .collect(),
            warnings: f.warnings.clone(),
        }),
        boot,
        names,
        f.residuals,
    ))
}

fn fit_erf(data: &SliceData, req: &FitRequest, lines: &mut Vec<String>) -> Result<Fitted> {
    let sampling = req.sampling;
    let d0 = norm_guess_m2_s(data);
    let f = erf::fit(data, sampling, d0, req.t_cut_s, 1e-3)?;
    // residuals of the profiles fitted (before the end caps are felt the
    // exact finite-cylinder solution is the erf one)
    let early: Vec<Vec<f64>> = series::residuals(data, sampling, f.d_m2_s)?
        .into_iter()
        .zip(&data.times_s)
        .filter(|(_, &t)| t <= f.t_cut_s)
        .map(|(r, _)| r)
        .collect();
    let boot = bootstrap(req, data, &["d_cm2_s"], &early, |s| {
        erf::fit(s, sampling, f.d_m2_s, req.t_cut_s, 1e-3).map(|g| vec![g.d_m2_s * 1e4])
    })?;
    lines.push(format!(
        "erf method (infinite cylinder, {} points, 0 < t <= {} s{}):",
        f.points,
        f.t_cut_s,
        if req.t_cut_s.is_none() {
            ", cut-off before the end caps are felt"
        } else {
            ""
        }
    ));
    d_sigma_lines(f.d_m2_s, f.d_stderr_m2_s, f.sigma, lines);
    Ok((
        MethodResult::Erf(ExactResult {
            d_cm2_s: f.d_m2_s * 1e4,
            d_stderr_cm2_s: f.d_stderr_m2_s * 1e4,
            sigma: f.sigma,
            points: f.points,
            iterations: None,
            wall_s: None,
            t_cut_s: Some(f.t_cut_s),
            length_cm: data.length_m * 100.0,
        }),
        boot,
        vec!["d_cm2_s".into()],
        early,
    ))
}

fn fit_series(data: &SliceData, req: &FitRequest, lines: &mut Vec<String>) -> Result<Fitted> {
    let sampling = req.sampling;
    let d0 = norm_guess_m2_s(data);
    let t0 = std::time::Instant::now();
    let f = series::fit(data, sampling, d0)?;
    let wall = t0.elapsed().as_secs_f64();
    let r = series::residuals(data, sampling, f.d_m2_s)?;
    let boot = bootstrap(req, data, &["d_cm2_s"], &r, |s| {
        series::fit(s, sampling, f.d_m2_s).map(|g| vec![g.d_m2_s * 1e4])
    })?;
    lines.push(format!(
        "series method ({} points, exact step solution, {} Gauss-Newton iterations, {:.2} ms):",
        f.points,
        f.iterations,
        wall * 1e3
    ));
    d_sigma_lines(f.d_m2_s, f.d_stderr_m2_s, f.sigma, lines);
    Ok((
        MethodResult::Series(ExactResult {
            d_cm2_s: f.d_m2_s * 1e4,
            d_stderr_cm2_s: f.d_stderr_m2_s * 1e4,
            sigma: f.sigma,
            points: f.points,
            iterations: Some(f.iterations),
            wall_s: Some(wall),
            t_cut_s: None,
            length_cm: data.length_m * 100.0,
        }),
        boot,
        vec!["d_cm2_s".into()],
        r,
    ))
}

fn fit_norm(data: &SliceData, req: &FitRequest, lines: &mut Vec<String>) -> Result<Fitted> {
    let sampling = req.sampling;
    let opts = NormOptions {
        window_s: req.window_s,
        ..Default::default()
    };
    let f = norm::fit(data, &opts)?;
    let l = &f.line;
    let (dc, dc_se) = norm::calibrated(data, &f, sampling)?;
    // residuals of the line in time (one value per profile of the window)
    let r: Vec<Vec<f64>> = norm::squared_norm_ratios(data)
        .into_iter()
        .filter(|&(t, _)| t >= f.window_s.0 && t <= f.window_s.1)
        .map(|(t, y)| vec![y - l.intercept - l.slope * t.sqrt()])
        .collect();
    let names = ["d_cm2_s", "d_calibrated_cm2_s"];
    let boot = bootstrap(req, data, &names, &r, |s| {
        let g = norm::fit(s, &opts)?;
        let (c, _) = norm::calibrated(s, &g, sampling)?;
        Ok(vec![g.d_m2_s * 1e4, c * 1e4])
    })?;
    lines.push(format!(
        "norm method ({} profiles, t = {} to {} s{}):",
        l.n,
        f.window_s.0,
        f.window_s.1,
        if f.automatic_window {
            ", automatic window"
        } else {
            ""
        }
    ));
    lines.push(format!("  relation: {}", f.relation));
    lines.push(format!(
        "  D           = {} +- {} cm^2/s",
        sig(f.d_m2_s * 1e4),
        sig(f.d_stderr_m2_s * 1e4)
    ));
    lines.push(format!(
        "  slope       = {:.5e} +- {:.2e} per sqrt(s)",
        l.slope, l.slope_stderr
    ));
    lines.push(format!(
        "  intercept   = {:.5} +- {:.5} (correlation with the slope {:.2})",
        l.intercept, l.intercept_stderr, l.correlation
    ));
    lines.push(format!("  calibrated  = {} +- {} cm^2/s (the method's bias for these slices, times and sampling removed; step at z = 0)", sig(dc * 1e4), sig(dc_se * 1e4)));
    lines.push(format!(
        "  the paper's text relation (Eq. short_t applied to ||A||) would give D = {} cm^2/s",
        sig(f.d_as_stated_m2_s * 1e4)
    ));
    Ok((
        MethodResult::Norm(NormResult {
            d_cm2_s: f.d_m2_s * 1e4,
            d_stderr_cm2_s: f.d_stderr_m2_s * 1e4,
            d_as_stated_cm2_s: f.d_as_stated_m2_s * 1e4,
            d_calibrated_cm2_s: dc * 1e4,
            d_calibrated_stderr_cm2_s: dc_se * 1e4,
            slope_per_sqrt_s: l.slope,
            slope_per_sqrt_s_stderr: l.slope_stderr,
            intercept: l.intercept,
            intercept_stderr: l.intercept_stderr,
            correlation_intercept_slope: l.correlation,
            t_min_s: f.window_s.0,
            t_max_s: f.window_s.1,
            points: l.n,
            automatic_window: f.automatic_window,
            length_cm: data.length_m * 100.0,
            relation: f.relation.to_string(),
        }),
        boot,
        names.iter().map(|n| n.to_string()).collect(),
        r,
    ))
}

/// The first guess of an exact fit: the norm method's D, or a typical
/// value where it fails, m^2/s.
fn norm_guess_m2_s(data: &SliceData) -> f64 {
    norm::fit(data, &NormOptions::default())
        .map(|f| f.d_m2_s)
        .unwrap_or(2e-6)
}

/// The lines of an exact fit's D and residual.
fn d_sigma_lines(d_m2_s: f64, se_m2_s: f64, sigma: f64, lines: &mut Vec<String>) {
    lines.push(format!(
        "  D     = {} +- {} cm^2/s",
        sig(d_m2_s * 1e4),
        sig(se_m2_s * 1e4)
    ));
    lines.push(format!(
        "  sigma = {sigma:.4e} (residual standard deviation)"
    ));
}

/// Readable lines of a bootstrap.
fn bootstrap_text(b: &Option<Bootstrap>, names: &[&str], lines: &mut Vec<String>) {
    let Some(b) = b else { return };
    lines.push(format!(
        "  block bootstrap over time ({} of {} resamples converged, blocks of {} profiles):",
        b.converged, b.resamples, b.block
    ));
    for (i, n) in names.iter().enumerate() {
        lines.push(format!(
            "    {n:<10} s.e. {}, 95 % interval [{}, {}]",
            sig(b.stderr[i]),
            sig(b.lo95[i]),
            sig(b.hi95[i])
        ));
    }
}

/// The diagnostics' lines.
fn diagnostics_text(
    d: &kiln_fits::growth::Diagnostics,
    omega_rpm: Option<f64>,
    lines: &mut Vec<String>,
) {
    let window = |a: f64, b: f64| match omega_rpm {
        Some(w) => format!("{a}-{b} s ({:.2}-{:.2} rev)", a * w / 60.0, b * w / 60.0),
        None => format!("{a}-{b} s"),
    };
    lines.push(format!(
        "diagnostics (block bootstrap, {} resamples, blocks of up to {} profiles, at most a third of a window's){}:",
        d.resamples,
        d.block,
        d.growth
            .first()
            .map(|w| if w.t0_s > 0.0 {
                format!(
                    "; the flow starts at t0 = {:.2} +- {:.2} s, alpha is measured in t - t0",
                    w.t0_s, w.t0_stderr_s
                )
            } else {
                "; no later start of the flow is resolved (t0 = 0)".to_string()
            })
            .unwrap_or_default()
    ));
    if d.growth.is_empty() {
        lines.push("  growth of the interface: too few profiles with a width to measure it".into());
    }
    for w in &d.growth {
        lines.push(format!(
            "  growth sigma^2 ~ t^alpha on {}: alpha = {:.2} +- {:.2}, local D = {:.4} +- {:.4} cm^2/s{}",
            window(w.window_s.0, w.window_s.1),
            w.alpha,
            w.alpha_stderr,
            w.d_local_m2_s * 1e4,
            w.d_local_stderr_m2_s * 1e4,
            if w.slower_than_normal() {
                " (slower than normal diffusion)"
            } else {
                ""
            }
        ));
    }
    lines.push(match &d.stability {
        Some(s) => format!("  {}", s.describe()),
        None => "  window dependence of D: too few profiles to measure it".into(),
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.022345), "0.02235");
        assert_eq!(sig(7.0), "7.000");
        assert_eq!(sig(2.2e-6), "2.200e-6");
        assert_eq!(sig(0.0), "0");
    }
}
