//! The reduced model fitted to a run's profiles (model.json).
//!
//! The reduced model starts from the paper's: constant D (Eq. Axial:eq_diff)
//! with the flow starting at t0 (fitted; the paper starts its measurements
//! one eighth of a revolution in), fitted by finite volumes through kiln-pde
//! (`kiln fit --method fv --t0`), with the paper's norm method beside it and
//! a block bootstrap over time. Beside it, candidates with a linear D(C) and
//! with a drift at the interface (exchange `u C (1 - C)` and advective `v C`,
//! Eq. drift) are fitted and compared by AIC and by how well they predict
//! held-out data: each is fitted again on the first half of the times and
//! predicts the second half. The prediction uses the candidate that
//! predicts the held-out data best (drift candidates included: on the
//! paper's scene a segregating counter-flux builds up while mixing
//! arrests, so a drift fitted early matters late).
//! The constant-D prediction uses kiln-pde's exact slice averages of the step
//! problem (exact at any time); a D(C) model uses kiln-pde's finite volumes.

use std::path::Path;

use crate::error::Result;
use kiln_fits::data::SliceData;
use kiln_fits::norm::{self, NormOptions, Sampling};
use kiln_fits::uncertainty::{block_bootstrap_params, block_length};
use kiln_fits::{fv, FitError};
use kiln_pde::exact::StepSolution;
use kiln_pde::file::{write_atomic, Profiles};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A fitted value with its standard error.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Estimate {
    /// Value.
    pub value: f64,
    /// Standard error (from the Jacobian and the residual variance).
    pub stderr: f64,
    /// Standard error from a moving-block bootstrap over time, where one ran
    /// (profiles in time are correlated, which the Jacobian's error ignores).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bootstrap_stderr: Option<f64>,
}

impl Estimate {
    /// A value with its Jacobian standard error.
    pub fn new(value: f64, stderr: f64) -> Estimate {
        Estimate {
            value,
            stderr,
            bootstrap_stderr: None,
        }
    }
}

/// A fitted parameter of a candidate model.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// Name with its unit (`d_cm2_s`, `d0_cm2_s`, `d1_cm2_s`, `u_cm_s`, `t0_s`).
    pub name: String,
    /// Value.
    pub value: f64,
    /// Standard error (0 where held at a value; a drift held in
    /// proportion to D has |r| times D's).
    pub stderr: f64,
    /// Held, not fitted (`kiln fit --hold`): the fit moved the other
    /// parameters only, and a refit (bootstrap, held-out check) holds it
    /// too; at its value, or at `per_d_per_cm` times D.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub held: bool,
    /// A drift held in proportion to the fitted D (`u_inf_per_d_per_cm`):
    /// its value is this ratio (1/cm) times `d_cm2_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub per_d_per_cm: Option<f64>,
}

impl Parameter {
    /// ` (held)` or ` (held at -1.864 D per cm)`, the words
    /// after a held value in reports.
    pub fn held_words(&self) -> String {
        match (self.held, self.per_d_per_cm) {
            (_, Some(r)) => format!(" (held at {r:.3} D per cm)"),
            (true, None) => " (held)".into(),
            (false, None) => String::new(),
        }
    }
}

/// One candidate reduced model fitted by finite volumes.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Candidate {
    /// Which candidate.
    pub name: CandidateName,
    /// D(C) form (kiln fit's `--diffusion`).
    pub diffusion: String,
    /// Drift form (kiln fit's `--drift`).
    pub drift: String,
    /// Width of the Gaussian drift profile at the interface, cm.
    pub drift_width_cm: Option<f64>,
    /// Cells of the kiln-pde grid.
    pub cells: usize,
    /// Fitted parameters (t0 included).
    pub parameters: Vec<Parameter>,
    /// Akaike information criterion.
    pub aic: f64,
    /// Bayesian information criterion.
    pub bic: f64,
    /// AIC minus the lowest AIC of the candidates.
    pub delta_aic: f64,
    /// Root mean square residual.
    pub rms_residual: f64,
    /// Warnings of the fit.
    pub warnings: Vec<String>,
    /// Its held-out score, where it was measured: the worst slice RMS of
    /// its prediction of the held-out times, the mean over the origins of
    /// [`HELDOUT_ORIGINS`] (files written before the origins: the RMS over
    /// the second half, fitted on the first).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heldout_rms: Option<f64>,
    /// The worst slice RMS at each origin of `selection.origins_s`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub heldout_by_origin: Vec<f64>,
    /// The candidate would not run as fitted (a parameter at the edge of
    /// its range, a singular Jacobian, no convergence: see `warnings` and
    /// kiln-fits' `FvFit::undetermined`): it is not chosen to predict. An
    /// imprecise but interior parameter does not set it.
    #[serde(default)]
    pub undetermined: bool,
    /// The selected candidate's parameters refitted to each resample of a
    /// block bootstrap over time (file units, in the order of
    /// `parameters`; the resamples whose fit converged): a prediction's
    /// interval runs the model with each.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bootstrap_values: Vec<Vec<f64>>,
    /// The reference run (row of `held_references`, from 0) each refit of
    /// `bootstrap_values` held, in their order; empty without reference
    /// runs. A prediction's interval is then for a new run
    /// ([`crate::new_run`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bootstrap_rows: Vec<usize>,
}

impl Candidate {
    fn spec(&self) -> Result<fv::FvSpec> {
        Ok(fv::FvSpec {
            diffusion: fv::DiffusionForm::parse(&self.diffusion).ok_or_else(|| {
                fail!(
                    "invalid candidate `diffusion` = {}: allowed {}",
                    self.diffusion,
                    fv::DiffusionForm::NAMES
                )
            })?,
            drift: fv::DriftForm::parse(&self.drift).ok_or_else(|| {
                fail!(
                    "invalid candidate `drift` = {}: allowed {}",
                    self.drift,
                    fv::DriftForm::NAMES
                )
            })?,
            fit_t0: true,
            cells: self.cells,
            sampling: Sampling::SliceAverages,
            drift_width_m: self.drift_width_cm.map(|w| w * 1e-2),
            held: self.held()?,
        })
    }

    /// The parameters it holds ([`Parameter::held`]), in SI.
    fn held(&self) -> Result<fv::Held> {
        let mut h = fv::Held::NONE;
        for p in self.parameters.iter().filter(|p| p.held) {
            let q = fv::FvParameter::from_name_cm(&p.name).ok_or_else(|| {
                crate::input(format!(
                    "candidate {}: held parameter `{}`: allowed {}",
                    self.name,
                    p.name,
                    fv::FvParameter::NAMES_CM
                ))
            })?;
            h = match p.per_d_per_cm {
                None => h.with(q, p.value * q.si_per_cm()),
                Some(r) => h.with_per_d(q, r * 100.0),
            }
            .map_err(|e| crate::input(format!("candidate {}: {e}", self.name)))?;
        }
        Ok(h)
    }

    /// The parameter values in SI, in the order kiln-fits takes them
    /// (the file holds them in cm units).
    fn values_si(&self) -> Result<Vec<f64>> {
        let spec = self.spec()?;
        let order = fv::parameters(&spec).map_err(fit_err)?;
        if order.len() != self.parameters.len() {
            return Err(fail!(
                "candidate {}: {} parameters, allowed {} ({})",
                self.name,
                self.parameters.len(),
                order.len(),
                order
                    .iter()
                    .map(|q| q.name_cm())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        Ok(self
            .parameters
            .iter()
            .zip(&order)
            .map(|(p, q)| p.value * q.si_per_cm())
            .collect())
    }

    /// A parameter by name.
    pub fn get(&self, name: &str) -> Option<&Parameter> {
        self.parameters.iter().find(|p| p.name == name)
    }
}

/// The candidate reduced models fitted by [`ReducedModel::fit`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum CandidateName {
    /// Constant D (Eq. Axial:eq_diff).
    #[serde(rename = "constant")]
    Constant,
    /// D(C) = d0 + d1 C.
    #[serde(rename = "linear")]
    Linear,
    /// Constant D with an exchange drift `u C (1 - C)` at the interface (Eq. drift).
    #[serde(rename = "constant+exchange")]
    ConstantExchange,
    /// Constant D with an advective drift `v C` at the interface.
    #[serde(rename = "constant+advective")]
    ConstantAdvective,
    /// Constant D with a counter-flux `u_inf (1 - exp(-t/tau)) C (1 - C)`
    /// that builds up while a radial core forms (Eq. building_exchange).
    #[serde(rename = "constant+building-exchange")]
    ConstantBuildingExchange,
    /// Constant D in a flowing layer beside a core that traps small grains
    /// (Eq. two_compartment).
    #[serde(rename = "two-compartment")]
    TwoCompartment,
}

impl CandidateName {
    /// Every candidate, in the order they are fitted.
    pub const ALL: [CandidateName; 6] = [
        CandidateName::Constant,
        CandidateName::Linear,
        CandidateName::ConstantExchange,
        CandidateName::ConstantAdvective,
        CandidateName::ConstantBuildingExchange,
        CandidateName::TwoCompartment,
    ];

    /// The name in model.json and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            CandidateName::Constant => "constant",
            CandidateName::Linear => "linear",
            CandidateName::ConstantExchange => "constant+exchange",
            CandidateName::ConstantAdvective => "constant+advective",
            CandidateName::ConstantBuildingExchange => "constant+building-exchange",
            CandidateName::TwoCompartment => "two-compartment",
        }
    }

    /// The candidate in words, for figures and pages.
    pub fn words(self) -> &'static str {
        match self {
            CandidateName::Constant => "constant D",
            CandidateName::Linear => "linear D(C) = D0 + D1 C",
            CandidateName::ConstantExchange => "constant D with an exchange drift u C (1 - C)",
            CandidateName::ConstantAdvective => "constant D with an advective drift v",
            CandidateName::ConstantBuildingExchange => {
                "constant D with a counter-flux u_inf (1 - exp(-t/tau)) C (1 - C) that builds up"
            }
            CandidateName::TwoCompartment => {
                "a flowing layer with constant D beside a core that traps small grains"
            }
        }
    }

    /// The candidate of a name, None for another name.
    pub fn parse(s: &str) -> Option<CandidateName> {
        CandidateName::ALL.into_iter().find(|c| c.name() == s)
    }

    /// Whether the form can make a step's interface grow more slowly than
    /// normal diffusion. Constant D and any D(C) cannot: a step's solution
    /// under them is a function of `z / sqrt(t)` (Boltzmann), so `sigma^2 ~
    /// t` (`pde/tests/similarity.rs`); a drift, a building counter-flux and
    /// a trapping core can.
    pub fn can_slow_a_step(self) -> bool {
        self.forms().1 != fv::DriftForm::None
    }

    /// Its D(C) form and drift.
    pub fn forms(self) -> (fv::DiffusionForm, fv::DriftForm) {
        use fv::{DiffusionForm as D, DriftForm as V};
        match self {
            CandidateName::Constant => (D::Constant, V::None),
            CandidateName::Linear => (D::Linear, V::None),
            CandidateName::ConstantExchange => (D::Constant, V::Exchange),
            CandidateName::ConstantAdvective => (D::Constant, V::Advective),
            CandidateName::ConstantBuildingExchange => (D::Constant, V::BuildingExchange),
            CandidateName::TwoCompartment => (D::Constant, V::TwoCompartment),
        }
    }

    /// Its parameters with t0 fitted, in the fit's order.
    pub fn parameters(self) -> Result<Vec<fv::FvParameter>> {
        let (diffusion, drift) = self.forms();
        fv::parameters(&fv::FvSpec {
            diffusion,
            drift,
            fit_t0: true,
            cells: 1,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held: fv::Held::NONE,
        })
        .map_err(fit_err)
    }

    /// Its fit's spec: `base`'s grid, sampling and t0 with the candidate's
    /// forms, and those of `hold` that are among its parameters.
    pub fn spec(
        self,
        base: fv::FvSpec,
        length_cm: f64,
        slices: usize,
        hold: fv::Held,
    ) -> Result<fv::FvSpec> {
        let (diffusion, drift) = self.forms();
        let spec = fv::FvSpec {
            diffusion,
            drift,
            drift_width_m: self.drift_width_cm(length_cm, slices).map(|w| w * 1e-2),
            held: fv::Held::NONE,
            ..base
        };
        Ok(fv::FvSpec {
            held: hold.restricted_to(&fv::parameters(&spec).map_err(fit_err)?),
            ..spec
        })
    }

    /// The width of the Gaussian drift profile at the interface, for a
    /// candidate of `slices` slices on a drum of length `length_cm`: two
    /// slices for the steady drifts (they act at the interface only); none
    /// (uniform) for the building counter-flux, whose `C (1 - C)` keeps it
    /// to the mixed region wherever the interface has spread.
    pub fn drift_width_cm(self, length_cm: f64, slices: usize) -> Option<f64> {
        match self.forms().1 {
            fv::DriftForm::Exchange | fv::DriftForm::Advective => {
                Some(2.0 * length_cm / slices as f64)
            }
            fv::DriftForm::None
            | fv::DriftForm::BuildingExchange
            | fv::DriftForm::TwoCompartment => None,
        }
    }
}

impl std::fmt::Display for CandidateName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The norm method's line `||A(t)||^2 / ||A(0)||^2 = a + b sqrt(t)`
/// (Eq. short_t on the squared norm), fitted on `window_s`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NormLine {
    /// a.
    pub intercept: f64,
    /// b, 1/sqrt(s).
    pub slope_per_sqrt_s: f64,
    /// The times fitted, s.
    pub window_s: (f64, f64),
}

/// A parameter's key in model.json as a symbol and a unit: `d0_cm2_s` is
/// (`D0`, `cm^2/s`), `u_cm_s` (`u`, `cm/s`), `t0_s` (`t0`, `s`).
pub fn typeset_parameter(key: &str) -> (String, &'static str) {
    for (suffix, unit) in [
        ("_cm2_s", "cm^2/s"),
        ("_cm_s", "cm/s"),
        ("_s", "s"),
        ("_cm", "cm"),
    ] {
        if let Some(stem) = key.strip_suffix(suffix) {
            let symbol = match stem.strip_prefix('d') {
                Some(rest) if unit == "cm^2/s" => format!("D{rest}"),
                _ => stem.to_string(),
            };
            return (symbol, unit);
        }
    }
    (key.to_string(), "")
}

fn constant_name() -> CandidateName {
    CandidateName::Constant
}

/// model.json: the reduced model and how it was obtained.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReducedModel {
    /// kiln's version.
    pub kiln_version: String,
    /// Cylinder length.
    pub length_cm: f64,
    /// Where the initial step lies (z = 0 the middle; the species that `c`
    /// counts fills the drum left of it), from the fitted data's first
    /// profile (kiln-fits' `SliceData::interface_m`); files written before
    /// it was: the middle.
    #[serde(default)]
    pub interface_cm: f64,
    /// Slices of the data (predictions are slice averages on the same slices).
    pub slices: usize,
    /// D(C) form (`constant`).
    pub diffusion: String,
    /// D.
    pub d_cm2_s: Estimate,
    /// Time at which the diffusive flow starts.
    pub t0_s: Estimate,
    /// The paper's norm method on the same data (for comparison).
    pub d_norm_cm2_s: Option<Estimate>,
    /// The norm method's fitted line and its window (Fig. sigma draws it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub norm_line: Option<NormLine>,
    /// Method of the model's D.
    pub method: String,
    /// Data fitted: first and last time.
    pub data_t_s: (f64, f64),
    /// Profiles fitted.
    pub data_profiles: usize,
    /// Root mean square residual of the fit.
    pub rms_residual: f64,
    /// Warnings of the fit.
    pub warnings: Vec<String>,
    /// The candidate models fitted beside the constant one, with AIC and BIC.
    #[serde(default)]
    pub candidates: Vec<Candidate>,
    /// The candidate the prediction uses (see `selection`; `constant`: the
    /// exact solution with `d_cm2_s`, `t0_s`).
    #[serde(default = "constant_name")]
    pub selected: CandidateName,
    /// How `selected` was chosen (absent: the diffusion-only candidate with
    /// the lowest AIC, as kiln chose before it measured predictions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selection: Option<Selection>,
    /// The reference runs whose mean values were held (`kiln fit
    /// --hold-from`), and whose rows the bootstrap held in turn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_references: Option<crate::hold::HeldReferences>,
}

/// Checks that every parameter of `hold` is one of the candidates' that
/// [`ReducedModel::fit`] fits (those with a drift where
/// `drift_candidates`), an input error naming it and theirs otherwise;
/// returns those candidates.
pub fn check_hold(hold: fv::Held, drift_candidates: bool) -> Result<Vec<CandidateName>> {
    let fitted: Vec<CandidateName> = CandidateName::ALL
        .into_iter()
        .filter(|c| drift_candidates || c.forms().1 == fv::DriftForm::None)
        .collect();
    let mut known = vec![];
    for c in &fitted {
        known.extend(c.parameters()?);
    }
    if let Some((q, _)) = hold.iter().find(|(q, _)| !known.contains(q)) {
        let mut names: Vec<&str> = known.iter().map(|q| q.name_cm()).collect();
        names.sort_unstable();
        names.dedup();
        return Err(crate::input(format!(
            "held `{}`: allowed a parameter of the candidates ({})",
            q.name_cm(),
            names.join(", ")
        )));
    }
    Ok(fitted)
}

/// [`ReducedModel::may_predict`] under the selection `s`.
fn may_predict(s: &Selection, c: &Candidate) -> bool {
    let slowing = s.growth_at_end.is_some_and(|g| g.slower_than_normal);
    !c.undetermined && (c.name.can_slow_a_step() || !slowing)
}

fn fit_err(e: FitError) -> crate::PipelineError {
    fail!("{e}")
}

/// What [`ReducedModel::fit`] does beside the constant model.
#[derive(Debug, Clone)]
pub struct FitOptions {
    /// Resamples of a block bootstrap over time of the constant model's D
    /// and t0 (0: none).
    pub bootstrap: usize,
    /// Fit the drift candidates too.
    pub drift_candidates: bool,
    /// Choose the candidate that predicts held-out data best (fitted up to
    /// each origin of [`HELDOUT_ORIGINS`], predicting the rest), rather
    /// than by AIC alone.
    pub select_by_prediction: bool,
    /// Parameters held at given values in every candidate that has them
    /// (`kiln fit --hold`), each one of some candidate's.
    pub hold: fv::Held,
    /// Reference runs' values (`kiln fit --hold-from`): their means are
    /// held beside `hold` (no parameter in both), and resample `r` of the
    /// chosen candidate's bootstrap holds row `r mod K`.
    pub references: Option<crate::hold::HeldReferences>,
}

/// How [`ReducedModel::selected`] was chosen.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Selection {
    /// `held-out prediction` or `AIC`.
    pub criterion: String,
    /// Files written before the origins: the candidates were fitted on the
    /// data up to this time, s ...
    pub fitted_to_s: Option<f64>,
    /// ... and predicted the data after it up to this one, s (held-out
    /// prediction only).
    pub predicted_to_s: Option<f64>,
    /// The origins t1 of the held-out check, s: fitted on [0, t1], each
    /// predicted (t1, `predicted_to_s`].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub origins_s: Vec<f64>,
    /// The interface's growth on the last octave of the fitted data,
    /// measured before the choice (absent in files written before it was).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub growth_at_end: Option<GrowthAtEnd>,
}

/// The growth exponent of the interface on the last octave `[T/2, T]` of
/// the fitted data (kiln-fits' `growth::growth_at_end`): where it is
/// slower than normal diffusion, the forms that cannot slow a step are not
/// chosen to predict ([`CandidateName::can_slow_a_step`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GrowthAtEnd {
    /// The window, s.
    pub window_s: (f64, f64),
    /// alpha of `sigma^2 ~ (t - t0)^alpha` on it.
    pub alpha: f64,
    /// Its standard error (block bootstrap, not below the line's).
    pub alpha_stderr: f64,
    /// `alpha < 1 - 3 max(se, 0.02)` (kiln-fits'
    /// `WindowGrowth::slower_than_normal`).
    pub slower_than_normal: bool,
}

impl Selection {
    /// The choice in words: its criterion, the held-out windows and what
    /// the growth at the end of the fitted data left out.
    pub fn words(&self) -> String {
        let growth = self
            .growth_at_end
            .map(|g| {
                let (a, b) = g.window_s;
                if g.slower_than_normal {
                    format!(
                        "; on {a} to {b} s the interface grows more slowly than normal diffusion (alpha = {:.2} +- {:.2}, below 1 by more than 3 standard errors), which no constant D or D(C) does for a step: they are not chosen",
                        g.alpha, g.alpha_stderr
                    )
                } else {
                    format!(
                        "; on {a} to {b} s alpha = {:.2} +- {:.2}, within 3 standard errors of normal diffusion's 1: every form may be chosen",
                        g.alpha, g.alpha_stderr
                    )
                }
            })
            .unwrap_or_default();
        self.criterion_words() + &growth
    }

    fn criterion_words(&self) -> String {
        match (self.fitted_to_s, self.predicted_to_s) {
            (_, Some(b)) if !self.origins_s.is_empty() => format!(
                "{} (fitted to {} s and predicting to {b} s: the worst slice RMS, \
                 averaged over the origins)",
                self.criterion,
                self.origins_s
                    .iter()
                    .map(|t| format!("{t}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            (Some(a), Some(b)) => {
                format!(
                    "{} (fitted to {a} s, predicting {a} to {b} s)",
                    self.criterion
                )
            }
            _ => self.criterion.clone(),
        }
    }
}

impl ReducedModel {
    /// Fits the model to profiles (times >= 0), using only those up to
    /// `t_max_s`, as `opts` says.
    pub fn fit(
        p: &Profiles,
        length_cm: f64,
        t_max_s: Option<f64>,
        opts: FitOptions,
    ) -> Result<ReducedModel> {
        let bootstrap = opts.bootstrap;
        let keep: Vec<usize> = (0..p.times_s.len())
            .filter(|&k| t_max_s.is_none_or(|t| p.times_s[k] <= t + 1e-9))
            .collect();
        let sub = Profiles {
            times_s: keep.iter().map(|&k| p.times_s[k]).collect(),
            z_cm: p.z_cm.clone(),
            c: keep.iter().map(|&k| p.c[k].clone()).collect(),
        };
        let data = SliceData::from_profiles(&sub, Some(length_cm)).map_err(fit_err)?;
        let slices = p.z_cm.len();
        let nf = norm::fit(&data, &NormOptions::default()).ok();
        let calibrated = nf
            .as_ref()
            .and_then(|f| norm::calibrated(&data, f, Sampling::SliceAverages).ok());
        let d_norm = calibrated.map(|(d, se)| Estimate::new(d * 1e4, se * 1e4));
        let norm_line = nf
            .as_ref()
            .filter(|_| calibrated.is_some())
            .map(|f| NormLine {
                intercept: f.line.intercept,
                slope_per_sqrt_s: f.line.slope,
                window_s: f.window_s,
            });
        // the norm method's D as the first guess (kiln-fits' one policy)
        let start = fv::d_start_m2_s(calibrated.map(|(d, _)| d));
        let spec = fv::FvSpec {
            diffusion: fv::DiffusionForm::Constant,
            drift: fv::DriftForm::None,
            fit_t0: true,
            // 20 cells per slice, at least 100: on the 7 slices of the demo's
            // sweep points D moves by 1e-4 cm^2/s (under 1 % of its standard
            // error) from 140 to 400 cells, and the fit costs a third
            cells: (20 * slices).max(100),
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held: fv::Held::NONE,
        };
        // the reference runs' means held beside the holds given
        let mut hold = opts.hold;
        let rows = match &opts.references {
            None => vec![],
            Some(r) => {
                let mean = r.mean()?;
                if let Some((q, _)) = mean.iter().find(|(q, _)| opts.hold.hold(*q).is_some()) {
                    return Err(crate::input(format!(
                        "`{}` is both held and in the reference runs ({}): allowed in one of them",
                        q.name_cm(),
                        r.file
                    )));
                }
                hold = opts
                    .hold
                    .overridden_by(&mean)
                    .map_err(|e| crate::input(e.to_string()))?;
                r.rows_held()?
            }
        };
        let opts = FitOptions { hold, ..opts };
        let fitted_names = check_hold(opts.hold, opts.drift_candidates)?;
        let spec = CandidateName::Constant.spec(spec, length_cm, slices, opts.hold)?;
        let f = fv::fit(&data, spec, start).map_err(fit_err)?;
        // in the file's units
        let get = |q: fv::FvParameter| {
            f.parameters
                .iter()
                .position(|p| *p == q)
                .map(|i| Estimate::new(f.values[i] * q.cm_per_si(), f.stderr[i] * q.cm_per_si()))
                .ok_or_else(|| fail!("the fit has no parameter {}", q.name_cm()))
        };
        let (mut d_est, mut t0_est) = (get(fv::FvParameter::D)?, get(fv::FvParameter::T0)?);
        if bootstrap > 0 {
            let block = block_length(&f.residuals);
            if let Ok(b) = block_bootstrap_params(
                &data,
                &["d_cm2_s", "t0_s"],
                block,
                bootstrap,
                kiln_fits::uncertainty::BOOTSTRAP_SEED,
                |s| {
                    fv::fit_near(s, spec, f.values[0], f.values[1])
                        .map(|g| vec![g.values[0] * 1e4, g.values[1]])
                },
            ) {
                d_est.bootstrap_stderr = Some(b.stderr[0]).filter(|v| v.is_finite());
                t0_est.bootstrap_stderr = Some(b.stderr[1]).filter(|v| v.is_finite());
            }
        }
        // the candidates beside the constant one
        let mut candidates = vec![];
        for name in fitted_names {
            let (diffusion, drift) = name.forms();
            let cspec = name.spec(spec, length_cm, slices, opts.hold)?;
            let g = if name == CandidateName::Constant {
                f.clone()
            } else {
                match fv::fit_near(&data, cspec, f.values[0], f.values[1]) {
                    Ok(g) => g,
                    Err(_) => continue,
                }
            };
            candidates.push(Candidate {
                name,
                diffusion: diffusion.name(),
                drift: drift.name().into(),
                drift_width_cm: name.drift_width_cm(length_cm, slices),
                cells: cspec.cells,
                parameters: g
                    .parameters
                    .iter()
                    .zip(g.values.iter().zip(&g.stderr))
                    .zip(&g.held)
                    .map(|((q, (v, e)), held)| Parameter {
                        name: q.name_cm().to_string(),
                        value: v * q.cm_per_si(),
                        stderr: e * q.cm_per_si(),
                        held: *held,
                        per_d_per_cm: cspec.held.per_d(*q).map(|r| r / 100.0),
                    })
                    .collect(),
                aic: g.aic,
                bic: g.bic,
                delta_aic: 0.0,
                rms_residual: (g.rss / g.points.max(1) as f64).sqrt(),
                warnings: g.warnings.clone(),
                heldout_rms: None,
                heldout_by_origin: vec![],
                undetermined: g.undetermined,
                bootstrap_values: vec![],
                bootstrap_rows: vec![],
            });
        }
        let best = candidates
            .iter()
            .map(|c| c.aic)
            .fold(f64::INFINITY, f64::min);
        for c in &mut candidates {
            c.delta_aic = c.aic - best;
        }
        // the candidate that predicts held-out data best, of those that run
        // as fitted (imprecise or strongly correlated ones still predict,
        // and the bootstrap interval carries their imprecision) and whose
        // form can do what the fitted data's last octave shows; without
        // held-out data, the best diffusion-only one by AIC without warnings;
        // else the constant one
        let mut selection = None;
        if opts.select_by_prediction {
            if let Some(mut h) =
                heldout(&sub, length_cm, &mut candidates, spec, opts.hold, &f.values)
            {
                h.growth_at_end = kiln_fits::growth::growth_at_end(
                    &data,
                    Sampling::SliceAverages,
                    kiln_fits::growth::DIAGNOSTIC_RESAMPLES,
                    kiln_fits::uncertainty::BOOTSTRAP_SEED,
                )
                .map(|w| GrowthAtEnd {
                    window_s: w.window_s,
                    alpha: w.alpha,
                    alpha_stderr: w.alpha_stderr,
                    slower_than_normal: w.slower_than_normal(),
                });
                selection = Some(h);
            }
        }
        let mut warnings = f.warnings.clone();
        let selected = if let Some(h) = &selection {
            let best = |ok: &dyn Fn(&Candidate) -> bool| {
                candidates
                    .iter()
                    .filter(|c| ok(c) && c.heldout_rms.is_some())
                    .min_by(|a, b| a.heldout_rms.unwrap().total_cmp(&b.heldout_rms.unwrap()))
                    .map(|c| c.name)
            };
            best(&|c| may_predict(h, c)).or_else(|| {
                // no form that can slow a step ran as fitted: the best of the
                // rest, said to be what it is
                let other = best(&|c| !c.undetermined);
                if let (Some(name), Some(g)) = (
                    other,
                    h.growth_at_end.filter(|g| g.slower_than_normal),
                ) {
                    warnings.push(format!(
                        "the interface grows more slowly than normal diffusion on {} to {} s (alpha = {:.2} +- {:.2}), which the prediction's {name} cannot do for a step, and no candidate that can ran as fitted: its prediction overstates the mixing",
                        g.window_s.0, g.window_s.1, g.alpha, g.alpha_stderr
                    ));
                }
                other
            })
        } else {
            candidates
                .iter()
                .filter(|c| c.name.forms().1 == fv::DriftForm::None && c.warnings.is_empty())
                .min_by(|a, b| a.aic.total_cmp(&b.aic))
                .map(|c| c.name)
        }
        .unwrap_or(CandidateName::Constant);
        // the selected candidate refitted to the bootstrap's resamples, for
        // the interval of its prediction (the constant model's is its D's),
        // and every candidate that holds a parameter (the one the user means
        // to predict with, `kiln predict --candidate`)
        if bootstrap > 0 {
            for c in candidates.iter_mut().filter(|c| {
                c.name != CandidateName::Constant
                    && (c.name == selected || c.parameters.iter().any(|p| p.held))
            }) {
                if let (Ok(cspec), Ok(values)) = (c.spec(), c.values_si()) {
                    let order = fv::parameters(&cspec).map_err(fit_err)?;
                    let t0 = values.last().copied().unwrap_or(0.0);
                    // each resample holds one reference run's values in turn
                    let specs: Vec<fv::FvSpec> = rows
                        .iter()
                        .map(|row| {
                            let row = row.restricted_to(&order);
                            cspec
                                .held
                                .overridden_by(&row)
                                .map(|held| fv::FvSpec { held, ..cspec })
                        })
                        .collect::<std::result::Result<_, _>>()
                        .map_err(fit_err)?;
                    let samples = kiln_fits::uncertainty::block_bootstrap_samples(
                        &data,
                        block_length(&f.residuals),
                        bootstrap,
                        kiln_fits::uncertainty::BOOTSTRAP_SEED,
                        |r, s| {
                            let sp = if specs.is_empty() {
                                cspec
                            } else {
                                specs[r % specs.len()]
                            };
                            fv::fit_near(s, sp, values[0], t0).map(|g| {
                                g.values
                                    .iter()
                                    .zip(&order)
                                    .map(|(v, q)| v * q.cm_per_si())
                                    .collect()
                            })
                        },
                    );
                    // the converged refits, with the reference row each held
                    let (mut values, mut held_rows) = (vec![], vec![]);
                    for (r, v) in samples.into_iter().enumerate() {
                        if let Some(v) = v {
                            values.push(v);
                            if !specs.is_empty() {
                                held_rows.push(r % specs.len());
                            }
                        }
                    }
                    c.bootstrap_values = values;
                    c.bootstrap_rows = held_rows;
                }
            }
        }
        if selection.is_none() && opts.select_by_prediction {
            selection = Some(Selection {
                criterion: "AIC".into(),
                fitted_to_s: None,
                predicted_to_s: None,
                origins_s: vec![],
                growth_at_end: None,
            });
        }
        Ok(ReducedModel {
            kiln_version: env!("CARGO_PKG_VERSION").into(),
            length_cm,
            interface_cm: data.interface_m * 1e2,
            slices,
            diffusion: "constant".into(),
            d_cm2_s: d_est,
            t0_s: t0_est,
            d_norm_cm2_s: d_norm,
            norm_line,
            method: "fv (kiln-pde finite volumes, Levenberg-Marquardt, t0 fitted)".into(),
            data_t_s: (
                *sub.times_s.first().unwrap_or(&0.0),
                *sub.times_s.last().unwrap_or(&0.0),
            ),
            data_profiles: sub.times_s.len(),
            rms_residual: (f.rss / f.points.max(1) as f64).sqrt(),
            warnings,
            candidates,
            selected,
            selection,
            held_references: opts.references.clone(),
        })
    }

    /// The fraction of the drum the species that `c` counts fills (kiln-fits'
    /// `fill_fraction`: `1/2 + interface_cm / length_cm`).
    pub fn fill(&self) -> f64 {
        kiln_fits::data::fill_fraction(self.length_cm, self.interface_cm)
    }

    /// Whether the candidate may be chosen to predict (or stand as a rival
    /// of the chosen one): it runs as fitted and, where the fitted data's
    /// last octave grows more slowly than normal diffusion, its form can
    /// slow a step. Files without a `selection` allow every determined one.
    pub fn may_predict(&self, c: &Candidate) -> bool {
        match &self.selection {
            Some(s) => may_predict(s, c),
            None => !c.undetermined,
        }
    }

    /// A candidate's held-out score (`heldout_rms`), None where it was not
    /// fitted or not judged.
    pub fn heldout_score(&self, name: CandidateName) -> Option<f64> {
        self.candidates
            .iter()
            .find(|c| c.name == name)
            .and_then(|c| c.heldout_rms)
    }

    /// The candidate the prediction uses (None: the constant model).
    pub fn selected_candidate(&self) -> Option<&Candidate> {
        if self.selected == CandidateName::Constant {
            return None;
        }
        self.candidates.iter().find(|c| c.name == self.selected)
    }

    /// The selected candidate's parameters, typeset for figures' legends
    /// (`D = 0.0318 cm^2/s, u = -0.0366 cm/s, t0 = -0.07 s`); its form in
    /// words is [`CandidateName::words`].
    pub fn parameters_typeset(&self) -> String {
        match self.selected_candidate() {
            None => format!(
                "D = {:.4} cm^2/s, t0 = {:.2} s",
                self.d_cm2_s.value, self.t0_s.value
            ),
            Some(c) => c
                .parameters
                .iter()
                .map(|p| {
                    let (symbol, unit) = typeset_parameter(&p.name);
                    let digits = if unit == "s" { 2 } else { 4 };
                    let space = if unit.is_empty() { "" } else { " " };
                    let held = p.held_words();
                    format!("{symbol} = {:.digits$}{space}{unit}{held}", p.value)
                })
                .collect::<Vec<_>>()
                .join(", "),
        }
    }

    /// The selected candidate in words with its parameters, typeset
    /// (`constant D with an exchange drift u C (1 - C): D = 0.0318 cm^2/s,
    /// ...`), for captions.
    pub fn describe_typeset(&self) -> String {
        format!("{}: {}", self.selected.words(), self.parameters_typeset())
    }

    /// A one-line description of the model the prediction uses.
    pub fn describe(&self) -> String {
        match self.selected_candidate() {
            None => format!(
                "constant D = {:.4} cm^2/s, t0 = {:.2} s",
                self.d_cm2_s.value, self.t0_s.value
            ),
            Some(c) => {
                let p: Vec<String> = c
                    .parameters
                    .iter()
                    .map(|p| {
                        let held = p.held_words();
                        format!("{} = {:.4}{held}", p.name, p.value)
                    })
                    .collect();
                format!("{} D(C): {}", c.name, p.join(", "))
            }
        }
    }

    /// The table a report opens with: (estimate, value, how and on what
    /// window), the one D to report first, then what the paper states (on
    /// the paper's own run, `papers_run`), then the other estimates.
    pub fn estimates(&self, papers_run: bool) -> Vec<[String; 3]> {
        let d = self.d_cm2_s;
        let (se, kind) = match d.bootstrap_stderr {
            Some(b) if b.is_finite() && b > 0.0 => (b, "block bootstrap over time"),
            _ => (d.stderr, "Jacobian"),
        };
        let mut rows = vec![[
            "D to report".to_string(),
            format!(
                "{:.4} cm^2/s, 95 % interval {:.4} to {:.4} ({kind})",
                d.value,
                (d.value - 1.96 * se).max(0.0),
                d.value + 1.96 * se
            ),
            format!(
                "constant D, {}, fitted on {} to {} s (a constant D depends on its window where mixing slows: see kiln fit's diagnostics)",
                self.method, self.data_t_s.0, self.data_t_s.1
            ),
        ]];
        if papers_run {
            rows.push([
                "the paper states".into(),
                format!(
                    "{} +- {} cm^2/s",
                    crate::paper::PAPER_D_CM2_S,
                    crate::paper::PAPER_D_STDERR_CM2_S
                ),
                "the norm method on its Fig. sigma, one run".into(),
            ]);
        }
        if let Some(n) = self.d_norm_cm2_s {
            rows.push([
                "the paper's norm method".into(),
                format!("{:.4} +- {:.4} cm^2/s", n.value, n.stderr),
                match &self.norm_line {
                    Some(l) => format!(
                        "Eq. short_t on ||A||^2, bias-calibrated, fitted on {} to {} s",
                        l.window_s.0, l.window_s.1
                    ),
                    None => "Eq. short_t on ||A||^2, bias-calibrated".into(),
                },
            ]);
        }
        rows.push([
            "the prediction's model".into(),
            self.parameters_typeset(),
            format!(
                "{}, chosen by {}",
                self.selected.words(),
                self.selection
                    .as_ref()
                    .map(|s| s.criterion.as_str())
                    .unwrap_or("AIC")
            ),
        ]);
        rows
    }

    /// Two lines for a report: the constant model with its errors, and the
    /// candidates with their AIC, held-out error and the one that predicts.
    pub fn summary(&self) -> [String; 2] {
        [
            format!(
                "reduced model (model.json): D = {:.4} +- {:.4} cm^2/s{}, t0 = {:.2} +- {:.2} s ({}), fitted on {} to {} s",
                self.d_cm2_s.value,
                self.d_cm2_s.stderr,
                self.d_cm2_s
                    .bootstrap_stderr
                    .map(|b| format!(" (block bootstrap over time: +- {b:.4})"))
                    .unwrap_or_default(),
                self.t0_s.value,
                self.t0_s.stderr,
                self.method,
                self.data_t_s.0,
                self.data_t_s.1
            ),
            format!(
                "candidates: {}; the prediction uses {} ({}), chosen by {}",
                self.candidates
                    .iter()
                    .map(|c| {
                        let u = c
                            .get("u_cm_s")
                            .map(|p| format!(", u = {:.4} +- {:.4} cm/s", p.value, p.stderr))
                            .unwrap_or_default();
                        let h = c
                            .heldout_rms
                            .map(|r| format!(", held-out score {r:.4}"))
                            .unwrap_or_default();
                        let held: Vec<String> = c
                            .parameters
                            .iter()
                            .filter(|p| p.held)
                            .map(|p| match p.per_d_per_cm {
                                None => format!("{} = {:.4}", p.name, p.value),
                                Some(r) => format!("{} = {r:.4} D per cm", p.name),
                            })
                            .collect();
                        let held = match (held.is_empty(), &self.held_references) {
                            (true, _) => String::new(),
                            (false, None) => format!(", held {}", held.join(", ")),
                            (false, Some(r)) => format!(
                                ", held {} (given, or the means of {})",
                                held.join(", "),
                                r.words()
                            ),
                        };
                        format!("{} dAIC {:.1}{h}{u}{held}", c.name, c.delta_aic)
                    })
                    .collect::<Vec<_>>()
                    .join("; "),
                self.selected,
                self.parameters_typeset(),
                self.selection
                    .as_ref()
                    .map(Selection::words)
                    .unwrap_or_else(|| "AIC".into())
            ),
        ]
    }

    /// Reads model.json; every problem is an input error.
    pub fn read(path: &Path) -> Result<ReducedModel> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| crate::input(format!("reading {}: {e}", path.display())))?;
        ReducedModel::from_json(&text, &path.display().to_string())
    }

    /// Parses and checks model.json text (see [`ReducedModel::read`]);
    /// `name` labels the errors.
    pub fn from_json(text: &str, name: &str) -> Result<ReducedModel> {
        let m: ReducedModel = serde_json::from_str(text)
            .map_err(|e| crate::input(format!("{}: not a kiln model.json: {e}", name)))?;
        if !(m.d_cm2_s.value.is_finite() && m.d_cm2_s.value > 0.0) {
            return Err(crate::input(format!(
                "{}: invalid `d_cm2_s.value` = {}: allowed a finite number > 0",
                name, m.d_cm2_s.value
            )));
        }
        let max = kiln_pde::grid::MAX_CELLS;
        // slices as a run measures them (a million took minutes to predict)
        let max_slices = kiln_dem::scene::MAX_SLICES;
        if !(m.length_cm.is_finite() && m.length_cm > 0.0) || m.slices == 0 || m.slices > max_slices
        {
            return Err(crate::input(format!(
                "{}: invalid `length_cm` = {} or `slices` = {}: allowed a length > 0 and 1 <= slices <= {max_slices}",
                name,
                m.length_cm,
                m.slices
            )));
        }
        // the step at least one slice from either end, as the data's check
        let h = m.length_cm / m.slices as f64;
        if !(m.interface_cm.is_finite() && m.interface_cm.abs() <= 0.5 * m.length_cm - h + 1e-9 * h)
        {
            return Err(crate::input(format!(
                "{}: invalid `interface_cm` = {}: allowed -{l} to {l} (the step at least one slice from either end)",
                name,
                m.interface_cm,
                l = ((0.5 * m.length_cm - h) * 1e9).round() / 1e9
            )));
        }
        if let Some(c) = m.candidates.iter().find(|c| c.cells == 0 || c.cells > max) {
            return Err(crate::input(format!(
                "{}: candidate {}: invalid `cells` = {}: allowed 1 <= cells <= {max}",
                name, c.name, c.cells
            )));
        }
        if m.selected != CandidateName::Constant && m.selected_candidate().is_none() {
            return Err(crate::input(format!(
                "{}: invalid `selected` = {}: allowed constant or the name of one of its candidates",
                name,
                m.selected
            )));
        }
        if let Some(c) = m.selected_candidate() {
            let spec = c
                .spec()
                .map_err(|e| crate::input(format!("{}: candidate {}: {e}", name, c.name)))?;
            // the initial state builds the solver, which checks the
            // parameters and the stiffness (a d1 of 1e30 cm^2/s is the
            // file's problem, not a failed solve)
            let values = c
                .values_si()
                .map_err(|e| crate::input(format!("{}: {e}", name)))?;
            fv::predict(
                spec,
                &values,
                m.length_cm * 1e-2,
                m.interface_cm * 1e-2,
                m.slices,
                &[0.0],
            )
            .map_err(|e| crate::input(format!("{}: candidate {}: {e}", name, c.name)))?;
        }
        Ok(m)
    }

    /// Where a prediction to `until_s` extrapolates what the data did not
    /// determine, the warning to state beside it: the building
    /// counter-flux's saturation when its tau is longer than the data
    /// fitted (its u_inf and tau apart then rest on the fit's bound
    /// `TAU_MAX_SPANS`, not on the data), unless both are held.
    pub fn extrapolation_warning(&self, until_s: f64) -> Option<String> {
        let c = self.selected_candidate()?;
        let tau = c.get("tau_s")?.value;
        let u = c.get("u_inf_cm_s")?.value;
        let end = self.data_t_s.1;
        // held (borrowed from reference runs), the saturation is not the
        // fit's to determine
        let held = c.get("tau_s")?.held && c.get("u_inf_cm_s")?.held;
        (tau > end && until_s > end && !held).then(|| {
            format!(
                "the counter-flux of {} still ramps up at the end of the data (tau_s = {tau:.1} s, longer than the {end} s fitted, at u_inf/tau = {:.2e} cm/s^2), so its saturation is not determined: past {end} s this prediction extrapolates the ramp towards u_inf_cm_s = {u:.3}; judge it on data it was not fitted to",
                c.name,
                u / tau
            )
        })
    }

    /// Writes model.json atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        let s = serde_json::to_string_pretty(self).expect("json");
        write_atomic(path, s.as_bytes()).map_err(|e| fail!("{e}"))
    }

    /// Slice averages of the prediction at DEM time `t_s` (model time t - t0).
    pub fn predict(&self, t_s: f64) -> Result<Vec<f64>> {
        Ok(self.predict_many(&[t_s])?.remove(0))
    }

    /// Slice averages of the prediction at DEM times `times_s` (any order):
    /// the exact solution for the constant model, one kiln-pde solve for a
    /// D(C) candidate.
    pub fn predict_many(&self, times_s: &[f64]) -> Result<Vec<Vec<f64>>> {
        if times_s.is_empty() {
            return Ok(vec![]);
        }
        if let Some(c) = self.selected_candidate() {
            let mut order: Vec<usize> = (0..times_s.len()).collect();
            order.sort_by(|&a, &b| times_s[a].total_cmp(&times_s[b]));
            let sorted: Vec<f64> = order.iter().map(|&k| times_s[k].max(0.0)).collect();
            let values = c.values_si()?;
            let out = fv::predict(
                c.spec()?,
                &values,
                self.length_cm * 1e-2,
                self.interface_cm * 1e-2,
                self.slices,
                &sorted,
            )
            .map_err(fit_err)?;
            let mut res = vec![vec![]; times_s.len()];
            for (row, &k) in out.into_iter().zip(&order) {
                res[k] = row;
            }
            return Ok(res);
        }
        let s = StepSolution::new(
            self.length_cm * 1e-2,
            self.d_cm2_s.value * 1e-4,
            self.interface_cm * 1e-2,
        )
        .map_err(|e| fail!("{e}"))?;
        times_s
            .iter()
            .map(|&t| {
                s.slice_averages(self.slices, (t - self.t0_s.value).max(0.0), 1e-12)
                    .map_err(|e| fail!("{e}"))
            })
            .collect()
    }
}

/// Where the held-out check cuts the data, as fractions of its last time
/// T: each candidate is fitted on [0, f T] and predicts (f T, T]. The
/// longest horizon, T / (0.4 T) = 2.5, is the ratio of 50 s to the
/// campaign's 20 s window; one origin alone lets a few percent of noise
/// decide between forms that part only later (seed 4 of the paper's scene).
pub const HELDOUT_ORIGINS: [f64; 4] = [0.4, 0.5, 0.625, 0.75];

/// Rolling-origin held-out prediction (Tashman, Int. J. Forecasting 16,
/// 437, 2000): for each origin t1 = f T of [`HELDOUT_ORIGINS`], every
/// candidate is fitted on the times <= t1 and predicts the later ones; its
/// error there is the worst slice RMS over those times,
///
///   e(t1) = max_{t_k > t1} sqrt( mean_j (C_model(z_j, t_k) - C_j(t_k))^2 ),
///
/// the measure a long-time prediction is judged by, and its score in
/// `heldout_rms` is the mean of e over the origins (`heldout_by_origin`
/// keeps each). An origin needs 4 fitted and 2 held-out times; a candidate
/// whose fit fails at an origin another one passed gets no score. None
/// when no origin has enough times.
fn heldout(
    p: &Profiles,
    length_cm: f64,
    candidates: &mut [Candidate],
    spec: fv::FvSpec,
    hold: fv::Held,
    start: &[f64],
) -> Option<Selection> {
    let t_end = *p.times_s.last()?;
    let cuts: Vec<Cut> = HELDOUT_ORIGINS
        .iter()
        .filter_map(|f| Cut::new(p, f * t_end, length_cm))
        .collect();
    if cuts.is_empty() {
        return None;
    }
    // every (origin, candidate) fit on rayon's threads; the order of the
    // results, and so the scores, do not depend on their number
    let names: Vec<CandidateName> = candidates.iter().map(|c| c.name).collect();
    let n = names.len();
    let flat: Vec<Option<f64>> = (0..cuts.len() * n)
        .into_par_iter()
        .map(|k| cuts[k / n].worst_rms(names[k % n], length_cm, spec, hold, start))
        .collect();
    let mut any = false;
    for (j, c) in candidates.iter_mut().enumerate() {
        let each: Option<Vec<f64>> = (0..cuts.len()).map(|i| flat[i * n + j]).collect();
        c.heldout_rms = each
            .as_ref()
            .map(|e| e.iter().sum::<f64>() / e.len() as f64);
        c.heldout_by_origin = each.unwrap_or_default();
        any |= c.heldout_rms.is_some();
    }
    any.then_some(Selection {
        criterion: "held-out prediction".into(),
        fitted_to_s: None,
        predicted_to_s: Some(t_end),
        origins_s: cuts.iter().map(|c| c.t1_s).collect(),
        growth_at_end: None,
    })
}

/// One origin of [`heldout`]: the data fitted, [0, t1], and the profiles
/// held out after it.
struct Cut {
    t1_s: f64,
    fitted: SliceData,
    later_s: Vec<f64>,
    later_c: Vec<Vec<f64>>,
}

impl Cut {
    /// The cut of `p` at `t1_s`; None without 4 fitted and 2 held-out times.
    fn new(p: &Profiles, t1_s: f64, length_cm: f64) -> Option<Cut> {
        let (early, late): (Vec<usize>, Vec<usize>) =
            (0..p.times_s.len()).partition(|&k| p.times_s[k] <= t1_s + 1e-9);
        if early.len() < 4 || late.len() < 2 {
            return None;
        }
        let sub = Profiles {
            times_s: early.iter().map(|&k| p.times_s[k]).collect(),
            z_cm: p.z_cm.clone(),
            c: early.iter().map(|&k| p.c[k].clone()).collect(),
        };
        Some(Cut {
            t1_s,
            fitted: SliceData::from_profiles(&sub, Some(length_cm)).ok()?,
            later_s: late.iter().map(|&k| p.times_s[k]).collect(),
            later_c: late.iter().map(|&k| p.c[k].clone()).collect(),
        })
    }

    /// e(t1) of [`heldout`] for one candidate, None when its fit or run
    /// fails.
    fn worst_rms(
        &self,
        name: CandidateName,
        length_cm: f64,
        spec: fv::FvSpec,
        hold: fv::Held,
        start: &[f64],
    ) -> Option<f64> {
        let slices = self.later_c.first()?.len();
        let cspec = name.spec(spec, length_cm, slices, hold).ok()?;
        let g = fv::fit_near(&self.fitted, cspec, start[0], start[1]).ok()?;
        let pred = fv::predict(
            cspec,
            &g.values,
            length_cm * 1e-2,
            self.fitted.interface_m,
            slices,
            &self.later_s,
        )
        .ok()?;
        pred.iter()
            .zip(&self.later_c)
            .map(|(row, data)| {
                let sq: f64 = row.iter().zip(data).map(|(a, b)| (a - b) * (a - b)).sum();
                (sq / row.len().max(1) as f64).sqrt()
            })
            .reduce(f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Slice averages of the exact step solution (the paper's half fill)
    /// on 14 slices of a 7 cm drum, every 0.5 s to `t_end_s`.
    fn step_profiles(d_cm2_s: f64, t_end_s: f64) -> Profiles {
        let s = StepSolution::paper(0.07, d_cm2_s * 1e-4).unwrap();
        let n = (t_end_s / 0.5).round() as usize;
        let times_s: Vec<f64> = (0..=n).map(|k| 0.5 * k as f64).collect();
        Profiles {
            c: times_s
                .iter()
                .map(|&t| s.slice_averages(14, t, 1e-12).unwrap())
                .collect(),
            z_cm: (0..14).map(|j| -3.25 + 0.5 * j as f64).collect(),
            times_s,
        }
    }

    #[test]
    fn the_heldout_score_is_the_mean_of_the_worst_rms_over_the_origins() {
        let p = step_profiles(0.03, 10.0);
        let opts = FitOptions {
            bootstrap: 0,
            drift_candidates: false,
            select_by_prediction: true,
            hold: fv::Held::NONE,
            references: None,
        };
        let m = ReducedModel::fit(&p, 7.0, None, opts).unwrap();
        let s = m.selection.as_ref().unwrap();
        assert_eq!(s.criterion, "held-out prediction");
        assert_eq!(s.origins_s, vec![4.0, 5.0, 6.25, 7.5]);
        assert_eq!((s.fitted_to_s, s.predicted_to_s), (None, Some(10.0)));
        assert!(
            s.words().contains("fitted to 4, 5, 6.25, 7.5 s"),
            "{}",
            s.words()
        );
        // normal diffusion's last octave grows as it should: nothing is
        // left out
        let g = s.growth_at_end.unwrap();
        assert_eq!(g.window_s, (5.0, 10.0));
        assert!(
            !g.slower_than_normal && (g.alpha - 1.0).abs() < 1e-3,
            "{g:?}"
        );
        assert!(
            s.words().contains("every form may be chosen"),
            "{}",
            s.words()
        );
        for c in &m.candidates {
            let e = &c.heldout_by_origin;
            assert_eq!(e.len(), 4, "{}", c.name);
            let mean = e.iter().sum::<f64>() / 4.0;
            assert!((c.heldout_rms.unwrap() - mean).abs() < 1e-15, "{}", c.name);
        }
        // the data are constant D's own: it predicts them to the solver's
        // error and is chosen
        let constant = &m.candidates[0];
        assert!(constant.heldout_rms.unwrap() < 1e-3, "{constant:?}");
        assert_eq!(m.selected, CandidateName::Constant);
    }

    /// `kiln fit --hold`: the counter-flux held in the one candidate that
    /// has it, the others untouched; the file says which are held, reads
    /// back, and refits from it hold them again.
    #[test]
    fn held_parameters_are_held_in_the_candidates_that_have_them_and_in_the_file() {
        let p = step_profiles(0.03, 10.0);
        let hold =
            fv::Held::from_cm(&[("tau_s".into(), 7.0), ("u_inf_cm_s".into(), -0.01)]).unwrap();
        let opts = FitOptions {
            bootstrap: 0,
            drift_candidates: true,
            select_by_prediction: false,
            hold,
            references: None,
        };
        let m = ReducedModel::fit(&p, 7.0, None, opts.clone()).unwrap();
        let b = m
            .candidates
            .iter()
            .find(|c| c.name == CandidateName::ConstantBuildingExchange)
            .unwrap();
        let (u, tau) = (b.get("u_inf_cm_s").unwrap(), b.get("tau_s").unwrap());
        assert!(u.held && tau.held && !b.get("d_cm2_s").unwrap().held);
        assert_eq!(
            (u.value, u.stderr, tau.value, tau.stderr),
            (-0.01, 0.0, 7.0, 0.0)
        );
        assert!(b.get("d_cm2_s").unwrap().stderr > 0.0);
        for c in m.candidates.iter().filter(|c| c.name != b.name) {
            assert!(c.parameters.iter().all(|q| !q.held), "{}", c.name);
        }
        let spec = b.spec().unwrap();
        assert_eq!(spec.held, hold);
        // a held tau longer than the data is borrowed, not extrapolated
        let mut long = m.clone();
        long.selected = CandidateName::ConstantBuildingExchange;
        let c = long
            .candidates
            .iter_mut()
            .find(|c| c.name == b.name)
            .unwrap();
        c.parameters
            .iter_mut()
            .find(|q| q.name == "tau_s")
            .unwrap()
            .value = 20.0;
        assert_eq!(long.extrapolation_warning(50.0), None);
        let c = long
            .candidates
            .iter_mut()
            .find(|c| c.name == b.name)
            .unwrap();
        c.parameters.iter_mut().for_each(|q| q.held = false);
        let w = long.extrapolation_warning(50.0).unwrap();
        assert!(w.contains("still ramps up"), "{w}");
        let back: ReducedModel = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        assert_eq!(back, m);
        // a file without `held` reads as nothing held
        let c: Parameter =
            serde_json::from_str(r#"{"name": "d_cm2_s", "value": 0.03, "stderr": 0.001}"#).unwrap();
        assert!(!c.held);
        // a held parameter no candidate has is named with those they have
        let e = ReducedModel::fit(
            &p,
            7.0,
            None,
            FitOptions {
                drift_candidates: false,
                ..opts
            },
        )
        .unwrap_err();
        assert!(matches!(e, crate::PipelineError::Input(_)), "{e}");
        let e = e.to_string();
        assert!(
            e.contains("held `tau_s`") && e.contains("d0_cm2_s, d1_cm2_s, d_cm2_s, t0_s"),
            "{e}"
        );
    }

    #[test]
    fn an_interface_that_slows_leaves_out_the_forms_that_cannot_and_says_so_if_none_is_left() {
        // the exact step solution on the clock tau = t_c (1 - exp(-t / t_c)):
        // alpha near 0.46 on 10-20 s, which no D(C) can give a step
        let s = StepSolution::paper(0.07, 3e-6).unwrap();
        let times_s: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
        let p = Profiles {
            c: times_s
                .iter()
                .map(|&t| {
                    s.slice_averages(14, 10.0 * (1.0 - (-t / 10.0).exp()), 1e-12)
                        .unwrap()
                })
                .collect(),
            z_cm: (0..14).map(|j| -3.25 + 0.5 * j as f64).collect(),
            times_s,
        };
        let opts = FitOptions {
            bootstrap: 0,
            drift_candidates: false,
            select_by_prediction: true,
            hold: fv::Held::NONE,
            references: None,
        };
        let m = ReducedModel::fit(&p, 7.0, None, opts).unwrap();
        let sel = m.selection.as_ref().unwrap();
        let g = sel.growth_at_end.unwrap();
        assert!(g.slower_than_normal, "{g:?}");
        assert!(
            sel.words().contains("they are not chosen"),
            "{}",
            sel.words()
        );
        for c in &m.candidates {
            assert!(!m.may_predict(c), "{}", c.name);
        }
        // only diffusion-only candidates were fitted: one still predicts,
        // with a warning that it cannot slow down
        assert!(!m.selected.can_slow_a_step());
        assert!(
            m.warnings
                .iter()
                .any(|w| w.contains("cannot do for a step")),
            "{:?}",
            m.warnings
        );
    }

    #[test]
    fn an_interface_outside_the_slices_is_an_input_error_and_one_inside_moves_the_prediction() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../figures/paper_run/model.json"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let mut j: serde_json::Value = serde_json::from_str(&text).unwrap();
        // files written before the field read as the middle
        assert!(j.get("interface_cm").is_none() || j["interface_cm"] == 0.0);
        j["interface_cm"] = 3.4.into();
        let e = ReducedModel::from_json(&j.to_string(), "model.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("invalid `interface_cm` = 3.4") && e.contains("allowed -3 to 3"),
            "{e}"
        );
        j["interface_cm"] = (-1.0).into();
        let mut m = ReducedModel::from_json(&j.to_string(), "model.json").unwrap();
        assert!((m.fill() - 5.0 / 14.0).abs() < 1e-12);
        // the constant model spreads from the step at -1 cm, the face
        // between slices 4 and 5: symmetric about it
        m.selected = CandidateName::Constant;
        let c = m.predict(1.0).unwrap();
        assert!(c[4] > 0.5 && c[5] < 0.5, "{c:?}");
        assert!((c[4] + c[5] - 1.0).abs() < 1e-9, "{c:?}");
    }

    #[test]
    fn only_forms_with_a_drift_can_slow_a_step() {
        let slow: Vec<CandidateName> = CandidateName::ALL
            .into_iter()
            .filter(|c| c.can_slow_a_step())
            .collect();
        assert_eq!(
            slow,
            [
                CandidateName::ConstantExchange,
                CandidateName::ConstantAdvective,
                CandidateName::ConstantBuildingExchange,
                CandidateName::TwoCompartment
            ]
        );
    }

    #[test]
    fn an_origin_without_four_fitted_times_is_left_out() {
        // 0, 0.5, ..., 2.5 s: 0.4 T and 0.5 T keep 3 fitted times, 0.625 T
        // and 0.75 T keep 4 and hold out 2
        let p = step_profiles(0.03, 2.5);
        let opts = FitOptions {
            bootstrap: 0,
            drift_candidates: false,
            select_by_prediction: true,
            hold: fv::Held::NONE,
            references: None,
        };
        let m = ReducedModel::fit(&p, 7.0, None, opts).unwrap();
        let s = m.selection.unwrap();
        assert_eq!(s.origins_s, vec![1.5625, 1.875]);
        assert!(m.candidates.iter().all(|c| c.heldout_by_origin.len() == 2));
    }

    #[test]
    fn a_selection_written_before_the_origins_still_reads() {
        let s: Selection = serde_json::from_str(
            r#"{"criterion": "held-out prediction", "fitted_to_s": 10, "predicted_to_s": 20}"#,
        )
        .unwrap();
        assert!(s.origins_s.is_empty());
        assert_eq!(
            s.words(),
            "held-out prediction (fitted to 10 s, predicting 10 to 20 s)"
        );
    }
}
