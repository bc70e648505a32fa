//! The pipeline after the DEM: the reduced model fitted to a run's
//! profiles (model.json), its long-time prediction, the error of the
//! reduced model against continued DEM, and the figures with index.html.
//!
//! The reduced model starts from the paper's: constant D (Eq. Axial:eq_diff)
//! with the flow starting at t0 (fitted; the paper starts its measurements
//! one eighth of a revolution in), fitted by finite volumes through kiln-pde
//! (`kiln fit --method fv --t0`), with the paper's norm method beside it and
//! a block bootstrap over time. Beside it, candidates with a linear D(C) and
//! with a drift at the interface (exchange `u C (1 - C)` and advective `v C`,
//! Eq. drift) are fitted and compared by AIC. The prediction uses the
//! diffusion-only candidate with the lowest AIC: the paper's drift belongs
//! to the first stage after the start (its Sec. drift: the steady state is
//! symmetric), so a drift fitted there is reported, not run to long times.
//! The constant-D prediction uses kiln-pde's exact slice averages of the step
//! problem (exact at any time); a D(C) model uses kiln-pde's finite volumes.

use std::path::Path;

use anyhow::{anyhow, Context, Result};
use kiln_fits::data::SliceData;
use kiln_fits::norm::{self, NormOptions, Sampling};
use kiln_fits::uncertainty::{block_bootstrap_params, block_length};
use kiln_fits::{fv, FitError};
use kiln_pde::exact::StepSolution;
use kiln_pde::file::{write_atomic, Profiles};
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
    /// Standard error.
    pub stderr: f64,
}

/// One candidate reduced model fitted by finite volumes.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Candidate {
    /// `constant`, `linear`, `constant+exchange`, `constant+advective`.
    pub name: String,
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
}

impl Candidate {
    fn spec(&self) -> Result<fv::FvSpec> {
        Ok(fv::FvSpec {
            diffusion: fv::DiffusionForm::parse(&self.diffusion).ok_or_else(|| {
                anyhow!(
                    "invalid candidate `diffusion` = {}: allowed {}",
                    self.diffusion,
                    fv::DiffusionForm::NAMES
                )
            })?,
            drift: fv::DriftForm::parse(&self.drift).ok_or_else(|| {
                anyhow!(
                    "invalid candidate `drift` = {}: allowed {}",
                    self.drift,
                    fv::DriftForm::NAMES
                )
            })?,
            fit_t0: true,
            cells: self.cells,
            sampling: Sampling::SliceAverages,
            drift_width_cm: self.drift_width_cm,
        })
    }

    /// A parameter by name.
    pub fn get(&self, name: &str) -> Option<&Parameter> {
        self.parameters.iter().find(|p| p.name == name)
    }
}

/// The candidates fitted by [`ReducedModel::fit`]: (name, D(C), drift).
const CANDIDATES: [(&str, fv::DiffusionForm, fv::DriftForm); 4] = [
    ("constant", fv::DiffusionForm::Constant, fv::DriftForm::None),
    ("linear", fv::DiffusionForm::Linear, fv::DriftForm::None),
    (
        "constant+exchange",
        fv::DiffusionForm::Constant,
        fv::DriftForm::Exchange,
    ),
    (
        "constant+advective",
        fv::DiffusionForm::Constant,
        fv::DriftForm::Advective,
    ),
];

fn constant_name() -> String {
    "constant".into()
}

/// model.json: the reduced model and how it was obtained.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReducedModel {
    /// kiln's version.
    pub kiln_version: String,
    /// Cylinder length.
    pub length_cm: f64,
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
    /// The candidate the prediction uses: the diffusion-only one with the
    /// lowest AIC (`constant`: the exact solution with `d_cm2_s`, `t0_s`).
    #[serde(default = "constant_name")]
    pub selected: String,
}

fn fit_err(e: FitError) -> anyhow::Error {
    anyhow!("{e}")
}

/// What [`ReducedModel::fit`] does beside the constant model.
#[derive(Debug, Clone, Copy)]
pub struct FitOptions {
    /// Resamples of a block bootstrap over time of the constant model's D
    /// and t0 (0: none).
    pub bootstrap: usize,
    /// Fit the drift candidates too (they are reported, never predicted with).
    pub drift_candidates: bool,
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
        let d_norm = nf.as_ref().and_then(|f| {
            norm::calibrated(&data, f, Sampling::SliceAverages)
                .ok()
                .map(|(d, se)| Estimate::new(d * 1e4, se * 1e4))
        });
        // the norm method's D as the first guess, kept to a plausible range
        // (the norm method fails on data that are not diffusive)
        let start = d_norm
            .map(|e| e.value)
            .filter(|d| d.is_finite() && *d > 0.0)
            .unwrap_or(0.03)
            .clamp(3e-3, 0.3);
        let spec = fv::FvSpec {
            diffusion: fv::DiffusionForm::Constant,
            drift: fv::DriftForm::None,
            fit_t0: true,
            // 20 cells per slice, at least 100: on the 7 slices of the demo's
            // sweep points D moves by 1e-4 cm^2/s (under 1 % of its standard
            // error) from 140 to 400 cells, and the fit costs a third
            cells: (20 * slices).max(100),
            sampling: Sampling::SliceAverages,
            drift_width_cm: None,
        };
        let f = fv::fit(&data, spec, start).map_err(fit_err)?;
        let get = |name: &str| {
            f.names
                .iter()
                .position(|n| *n == name)
                .map(|i| Estimate::new(f.values[i], f.stderr[i]))
                .ok_or_else(|| anyhow!("the fit has no parameter {name}"))
        };
        let (mut d_est, mut t0_est) = (get("d_cm2_s")?, get("t0_s")?);
        if bootstrap > 0 {
            let block = block_length(&f.residuals);
            if let Ok(b) = block_bootstrap_params(
                &data,
                &["d_cm2_s", "t0_s"],
                block,
                bootstrap,
                20240611,
                |s| fv::fit_near(s, spec, f.values[0], f.values[1]).map(|g| g.values),
            ) {
                d_est.bootstrap_stderr = Some(b.stderr[0]).filter(|v| v.is_finite());
                t0_est.bootstrap_stderr = Some(b.stderr[1]).filter(|v| v.is_finite());
            }
        }
        // the candidates beside the constant one
        let width_cm = 2.0 * length_cm / slices as f64;
        let mut candidates = vec![];
        for (name, diffusion, drift) in CANDIDATES
            .into_iter()
            .filter(|c| opts.drift_candidates || c.2 == fv::DriftForm::None)
        {
            let cspec = fv::FvSpec {
                diffusion,
                drift,
                drift_width_cm: (drift != fv::DriftForm::None).then_some(width_cm),
                ..spec
            };
            let g = if name == "constant" {
                f.clone()
            } else {
                match fv::fit_near(&data, cspec, f.values[0], f.values[1]) {
                    Ok(g) => g,
                    Err(_) => continue,
                }
            };
            candidates.push(Candidate {
                name: name.into(),
                diffusion: diffusion.name(),
                drift: drift.name().into(),
                drift_width_cm: cspec.drift_width_cm,
                cells: cspec.cells,
                parameters: g
                    .names
                    .iter()
                    .zip(g.values.iter().zip(&g.stderr))
                    .map(|(n, (v, e))| Parameter {
                        name: n.to_string(),
                        value: *v,
                        stderr: *e,
                    })
                    .collect(),
                aic: g.aic,
                bic: g.bic,
                delta_aic: 0.0,
                rms_residual: (g.rss / g.points.max(1) as f64).sqrt(),
                warnings: g.warnings.clone(),
            });
        }
        let best = candidates
            .iter()
            .map(|c| c.aic)
            .fold(f64::INFINITY, f64::min);
        for c in &mut candidates {
            c.delta_aic = c.aic - best;
        }
        // the best diffusion-only candidate whose parameters are all
        // determined (the FV fit warns of one at the edge of its range,
        // where the model would not run), else the constant one
        let selected = candidates
            .iter()
            .filter(|c| c.drift == "none" && c.warnings.is_empty())
            .min_by(|a, b| a.aic.total_cmp(&b.aic))
            .map(|c| c.name.clone())
            .unwrap_or_else(constant_name);
        Ok(ReducedModel {
            kiln_version: env!("CARGO_PKG_VERSION").into(),
            length_cm,
            slices,
            diffusion: "constant".into(),
            d_cm2_s: d_est,
            t0_s: t0_est,
            d_norm_cm2_s: d_norm,
            method: "fv (kiln-pde finite volumes, Levenberg-Marquardt, t0 fitted)".into(),
            data_t_s: (
                *sub.times_s.first().unwrap_or(&0.0),
                *sub.times_s.last().unwrap_or(&0.0),
            ),
            data_profiles: sub.times_s.len(),
            rms_residual: (f.rss / f.points.max(1) as f64).sqrt(),
            warnings: f.warnings.clone(),
            candidates,
            selected,
        })
    }

    /// The candidate the prediction uses (None: the constant model).
    pub fn selected_candidate(&self) -> Option<&Candidate> {
        if self.selected == "constant" {
            return None;
        }
        self.candidates.iter().find(|c| c.name == self.selected)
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
                    .map(|p| format!("{} = {:.4}", p.name, p.value))
                    .collect();
                format!("{} D(C): {}", c.name, p.join(", "))
            }
        }
    }

    /// Reads model.json.
    pub fn read(path: &Path) -> Result<ReducedModel> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let m: ReducedModel = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a kiln model.json", path.display()))?;
        if !(m.d_cm2_s.value.is_finite() && m.d_cm2_s.value > 0.0) {
            return Err(anyhow!(
                "{}: invalid `d_cm2_s.value` = {}: allowed a finite number > 0",
                path.display(),
                m.d_cm2_s.value
            ));
        }
        if !(m.length_cm.is_finite() && m.length_cm > 0.0) || m.slices == 0 {
            return Err(anyhow!(
                "{}: invalid `length_cm` = {} or `slices` = {}: allowed a length > 0 and slices >= 1",
                path.display(),
                m.length_cm,
                m.slices
            ));
        }
        if m.selected != "constant" && m.selected_candidate().is_none() {
            return Err(anyhow!(
                "{}: invalid `selected` = {}: allowed constant or the name of one of its candidates",
                path.display(),
                m.selected
            ));
        }
        if let Some(c) = m.selected_candidate() {
            c.spec()
                .with_context(|| format!("{}: candidate {}", path.display(), c.name))?;
        }
        Ok(m)
    }

    /// Writes model.json atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        let s = serde_json::to_string_pretty(self).expect("json");
        write_atomic(path, s.as_bytes()).map_err(|e| anyhow!("{e}"))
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
            let values: Vec<f64> = c.parameters.iter().map(|p| p.value).collect();
            let out = fv::predict(
                c.spec()?,
                &values,
                self.length_cm * 1e-2,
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
        let s = StepSolution::paper(self.length_cm * 1e-2, self.d_cm2_s.value * 1e-4)
            .map_err(|e| anyhow!("{e}"))?;
        times_s
            .iter()
            .map(|&t| {
                s.slice_averages(self.slices, (t - self.t0_s.value).max(0.0), 1e-12)
                    .map_err(|e| anyhow!("{e}"))
            })
            .collect()
    }
}

/// Mixing index of slice concentrations: 1 - std(C) / std of the fully
/// segregated start (1/2): 0 segregated, 1 mixed.
pub fn mixing_index(c: &[f64]) -> f64 {
    let n = c.len() as f64;
    let mean = c.iter().sum::<f64>() / n;
    let var = c.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    1.0 - var.sqrt() / 0.5
}

/// Interface position (where C crosses 1/2, linear between slice centres)
/// and width (between the crossings of 0.84 and 0.16, which is 2 sigma for
/// an erf profile), in cm; None where C does not cross.
pub fn interface(z_cm: &[f64], c: &[f64]) -> (Option<f64>, Option<f64>) {
    let cross = |level: f64| {
        (0..c.len().saturating_sub(1)).find_map(|k| {
            let (a, b) = (c[k] - level, c[k + 1] - level);
            (a >= 0.0 && b < 0.0).then(|| z_cm[k] + a / (a - b) * (z_cm[k + 1] - z_cm[k]))
        })
    };
    let w = match (cross(0.84), cross(0.16)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    (cross(0.5), w)
}

/// The long-time prediction of a model.
#[derive(Debug, Clone)]
pub struct Prediction {
    /// Times, s (DEM clock).
    pub times_s: Vec<f64>,
    /// Slice centres, cm from the middle.
    pub z_cm: Vec<f64>,
    /// Slice averages per time.
    pub c: Vec<Vec<f64>>,
    /// Mixing index per time.
    pub mixing: Vec<f64>,
    /// Time at which the mixing index reaches 0.95, if before `until`.
    pub t95_s: Option<f64>,
}

/// The longest prediction: 1e18 s (3e10 years). Far beyond it the
/// solver's steps stop growing (at about 4e14 s on average on the demo's
/// model), so that `kiln predict --until 1e25` ran 50 million steps for four
/// minutes before it failed. No mixing time comes near it: the slowest mode
/// of the step decays to a mixing index of 0.95 in about 0.3 L^2 / D, about
/// 700 s for the paper's drum and 3e13 s for a 100 m kiln at D = 1e-6 cm^2/s.
pub const MAX_UNTIL_S: f64 = 1e18;

/// Checks a prediction's end time `until_s` given as `name`: the message
/// names the value and the allowed range.
pub fn check_until(name: &str, until_s: f64) -> std::result::Result<(), String> {
    if until_s.is_finite() && until_s > 0.0 && until_s <= MAX_UNTIL_S {
        Ok(())
    } else {
        Err(format!(
            "invalid `{name}` = {until_s:?}: allowed a time > 0 s and at most {MAX_UNTIL_S:e} s"
        ))
    }
}

/// Predicts from 0 to `until_s` at `points` times, and finds when the
/// mixing index first reaches 0.95 (to 1/200 of the output interval,
/// linear between those times).
pub fn predict(m: &ReducedModel, until_s: f64, points: usize) -> Result<Prediction> {
    check_until("--until", until_s).map_err(|e| anyhow!(e))?;
    let n = points.max(2);
    let times_s: Vec<f64> = (0..n)
        .map(|k| until_s * k as f64 / (n - 1) as f64)
        .collect();
    let h = m.length_cm / m.slices as f64;
    let z_cm = (0..m.slices)
        .map(|k| (k as f64 + 0.5) * h - 0.5 * m.length_cm)
        .collect();
    let c = m.predict_many(&times_s)?;
    let mixing: Vec<f64> = c.iter().map(|c| mixing_index(c)).collect();
    // the first crossing of 0.95: bracketed on the output times, then
    // located on 201 times inside the bracket (one more evaluation of the
    // model, a single kiln-pde solve for a D(C) model) and interpolated
    let first = |t: &[f64], mix: &[f64]| -> Option<f64> {
        let k = mix.iter().position(|&v| v >= 0.95)?;
        Some(if k == 0 {
            t[0]
        } else {
            let w = (0.95 - mix[k - 1]) / (mix[k] - mix[k - 1]);
            t[k - 1] + w * (t[k] - t[k - 1])
        })
    };
    let t95_s = match mixing.iter().position(|&v| v >= 0.95) {
        None => None,
        Some(0) => Some(0.0),
        Some(k) => {
            let (a, b) = (times_s[k - 1], times_s[k]);
            let fine: Vec<f64> = (0..=200).map(|i| a + (b - a) * i as f64 / 200.0).collect();
            let mf: Vec<f64> = m
                .predict_many(&fine)?
                .iter()
                .map(|c| mixing_index(c))
                .collect();
            first(&fine, &mf)
        }
    };
    Ok(Prediction {
        times_s,
        z_cm,
        c,
        mixing,
        t95_s,
    })
}

/// One row of the method's error against the DEM time it saves.
#[derive(Debug, Clone, Serialize)]
pub struct SavingRow {
    /// The model was fitted on DEM data up to this time, s.
    pub t1_s: f64,
    /// It predicted to this time, s (the end of the DEM run).
    pub t2_s: f64,
    /// The candidate that predicted (`constant`, `linear`).
    pub model: String,
    /// Fitted D.
    pub d_cm2_s: f64,
    /// RMS error of the predicted slice concentrations against the DEM's
    /// for t1 < t <= t2.
    pub rms_error: f64,
    /// The largest error over those slices and times.
    pub max_error: f64,
    /// DEM wall time the prediction replaced, s.
    pub dem_wall_saved_s: f64,
    /// Wall time of the fit and the prediction, s.
    pub model_wall_s: f64,
}

/// Fit on DEM up to t1 for several t1, predict to the end, compare.
pub fn savings(p: &Profiles, length_cm: f64, dem_wall_per_sim_s: f64) -> Vec<SavingRow> {
    let t2 = *p.times_s.last().unwrap_or(&0.0);
    let mut rows = vec![];
    for frac in [0.25, 0.5, 0.75] {
        let t1 = t2 * frac;
        let start = std::time::Instant::now();
        // only what the prediction may use: no bootstrap, no drift candidates
        let opts = FitOptions {
            bootstrap: 0,
            drift_candidates: false,
        };
        let Ok(m) = ReducedModel::fit(p, length_cm, Some(t1), opts) else {
            continue;
        };
        let later: Vec<f64> = p
            .times_s
            .iter()
            .copied()
            .filter(|&t| t > t1 + 1e-9)
            .collect();
        let Ok(pred) = m.predict_many(&later) else {
            continue;
        };
        let mut pred = pred.into_iter();
        let mut sq = 0.0;
        let mut n = 0usize;
        let mut worst: f64 = 0.0;
        for (k, &t) in p.times_s.iter().enumerate() {
            if t <= t1 + 1e-9 {
                continue;
            }
            let Some(c) = pred.next() else { break };
            for (a, b) in c.iter().zip(&p.c[k]) {
                sq += (a - b) * (a - b);
                worst = worst.max((a - b).abs());
                n += 1;
            }
        }
        rows.push(SavingRow {
            t1_s: t1,
            t2_s: t2,
            model: m.selected.clone(),
            d_cm2_s: m.d_cm2_s.value,
            rms_error: (sq / n.max(1) as f64).sqrt(),
            max_error: worst,
            dem_wall_saved_s: (t2 - t1) * dem_wall_per_sim_s,
            model_wall_s: start.elapsed().as_secs_f64(),
        });
    }
    rows
}

/// The prediction as tidy CSV (`t_s,z_cm,c`).
pub fn prediction_profiles(pr: &Prediction) -> Profiles {
    Profiles {
        times_s: pr.times_s.clone(),
        z_cm: pr.z_cm.clone(),
        c: pr.c.clone(),
    }
}
