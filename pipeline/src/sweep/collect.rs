//! Gathering a sweep's points: each point's fitted D, t0, q, angle, drift
//! and Delta D_m (trends.csv), the trend fits through them (trends.json),
//! the ensemble's scatter over seeds, and their figures.

use std::path::Path;

use super::file::{read_sweep, Parameter};
use crate::error::Result;
use crate::input;
use crate::model::CandidateName;
use crate::run_dir::{file, RunDir, RunRecord};
use kiln_fits::trends::Curve;
use serde::{Deserialize, Serialize};

use super::trends_file::{
    null_as_nan, CurveRecord, EnsembleRecord, FitsRecord, TrendsFile, TwoPointSlope, TRENDS_JSON,
};

/// One row of trends.csv and of trends.json's `rows` (a NaN is `null` there).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrendRow {
    /// The parameter's value.
    pub value: f64,
    /// D of the reduced model.
    #[serde(deserialize_with = "null_as_nan")]
    pub d_cm2_s: f64,
    /// Its standard error.
    #[serde(deserialize_with = "null_as_nan")]
    pub d_stderr_cm2_s: f64,
    /// t0.
    #[serde(deserialize_with = "null_as_nan")]
    pub t0_s: f64,
    /// D by the paper's norm method.
    #[serde(deserialize_with = "null_as_nan")]
    pub d_norm_cm2_s: f64,
    /// Radial segregation q at the end of the run (segregation.csv), NaN if not measured.
    #[serde(deserialize_with = "null_as_nan")]
    pub q_final: f64,
    /// Dynamic angle of repose over the central slices (all but the three at
    /// each end, as the paper's 16 of 22), NaN if not measured.
    #[serde(deserialize_with = "null_as_nan")]
    pub angle_central_deg: f64,
    /// D's standard error from the block bootstrap over time (NaN if none ran).
    #[serde(deserialize_with = "null_as_nan")]
    pub d_bootstrap_stderr_cm2_s: f64,
    /// The candidate the point's prediction uses.
    pub selected: CandidateName,
    /// Amplitude of the exchange drift `u C (1 - C)` at the interface (the
    /// `constant+exchange` candidate), NaN if it was not fitted.
    #[serde(deserialize_with = "null_as_nan")]
    pub u_exchange_cm_s: f64,
    /// Its standard error.
    #[serde(deserialize_with = "null_as_nan")]
    pub u_exchange_stderr_cm_s: f64,
    /// D of the same candidate: D with the drift taken out of it (NaN if it
    /// was not fitted, or in a trends.json written before it was kept).
    #[serde(default = "nan", deserialize_with = "null_as_nan")]
    pub d_exchange_cm2_s: f64,
    /// The largest |v| of the microscopic drift over the slices of origin
    /// (all particles, Eq. drift, Fig. micro_3), NaN without trajectories.
    #[serde(deserialize_with = "null_as_nan")]
    pub v_micro_peak_cm_s: f64,
    /// Delta D_m = max D_m(large) - max D_m(small) (Fig. delta_d), NaN without trajectories.
    #[serde(deserialize_with = "null_as_nan")]
    pub delta_dm_cm2_s: f64,
    /// Depth of the bed at the drum's centre line from the fill fraction, cm
    /// (h_d of Eq. pressure), NaN when the scene gives particle counts.
    #[serde(deserialize_with = "null_as_nan")]
    pub h_d_cm: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// D_m(z) and v(z) of all particles of one point (micro.csv), or their
/// mean over the realisations of one point ([`MicroProfile::mean`]).
#[derive(Debug, Clone, Default)]
pub struct MicroProfile {
    /// Slice centres, cm.
    pub z_cm: Vec<f64>,
    /// D_m per slice, cm^2/s.
    pub dm_cm2_s: Vec<f64>,
    /// v per slice, cm/s.
    pub v_cm_s: Vec<f64>,
    /// D_m's standard error per slice from the scatter between
    /// realisations, cm^2/s (empty: one realisation, no error).
    pub dm_err_cm2_s: Vec<f64>,
    /// v's standard error per slice, likewise, cm/s.
    pub v_err_cm_s: Vec<f64>,
}

impl MicroProfile {
    /// The mean of the realisations `of` slice by slice, with the standard
    /// error of the mean from their scatter, `sd / sqrt(n)` (sample SD, n
    /// the realisations with a finite value at that slice; none for n < 2).
    /// None where there is none or their slices differ.
    pub fn mean(of: &[&MicroProfile]) -> Option<MicroProfile> {
        let first = of.first()?;
        let same = |m: &&MicroProfile| {
            m.z_cm.len() == first.z_cm.len()
                && m.z_cm
                    .iter()
                    .zip(&first.z_cm)
                    .all(|(a, b)| (a - b).abs() < 1e-9)
        };
        if !of.iter().all(same) {
            return None;
        }
        let stat = |get: fn(&MicroProfile) -> &Vec<f64>, k: usize| {
            let v: Vec<f64> = of
                .iter()
                .map(|m| get(m)[k])
                .filter(|x| x.is_finite())
                .collect();
            let n = v.len() as f64;
            if v.is_empty() {
                return (f64::NAN, f64::NAN);
            }
            let mean = v.iter().sum::<f64>() / n;
            let se = if v.len() < 2 {
                f64::NAN
            } else {
                (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt()
            };
            (mean, se)
        };
        let slices = first.z_cm.len();
        let (dm, dm_err): (Vec<f64>, Vec<f64>) =
            (0..slices).map(|k| stat(|m| &m.dm_cm2_s, k)).unzip();
        let (v, v_err): (Vec<f64>, Vec<f64>) = (0..slices).map(|k| stat(|m| &m.v_cm_s, k)).unzip();
        let several = of.len() >= 2;
        Some(MicroProfile {
            z_cm: first.z_cm.clone(),
            dm_cm2_s: dm,
            v_cm_s: v,
            dm_err_cm2_s: if several { dm_err } else { vec![] },
            v_err_cm_s: if several { v_err } else { vec![] },
        })
    }
}

/// Reads a point's micro.csv ([`crate::micro::from_csv`]): the
/// all-particle D_m(z) and v(z), and Delta D_m by
/// [`kiln_fits::micro::delta_dm`] between the tables micro.csv labels
/// `large` and `small` (by diameter, whatever the scene names them). None
/// where the point has no micro.csv (no tracks); a malformed one is an
/// error naming the file and line.
pub(crate) fn read_micro(path: &Path) -> Result<Option<(MicroProfile, f64)>> {
    if !path.exists() {
        return Ok(None);
    }
    let t = crate::micro::from_csv(path)?;
    let of = |name: &str| t.names.iter().position(|n| n == name).map(|k| &t.per[k]);
    let Some(all) = of("all") else {
        return Ok(None);
    };
    let delta = match (of("large"), of("small")) {
        (Some(l), Some(s)) => kiln_fits::micro::delta_dm(l, s) * 1e4,
        _ => f64::NAN,
    };
    Ok(Some((
        MicroProfile {
            z_cm: t.z_cm.clone(),
            dm_cm2_s: all.iter().map(|s| s.dm * 1e4).collect(),
            v_cm_s: all.iter().map(|s| s.v * 1e2).collect(),
            ..Default::default()
        },
        delta,
    )))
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
    crate::csv::rows(path, &["q"])
        .ok()
        .and_then(|r| r.last().map(|r| crate::csv::num(&r[0])))
        .unwrap_or(f64::NAN)
}

fn central_angle(path: &Path) -> f64 {
    let Ok(r) = crate::csv::rows(path, &["angle_deg"]) else {
        return f64::NAN;
    };
    let a: Vec<f64> = r.iter().map(|r| crate::csv::num(&r[0])).collect();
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

/// What [`gather`] gathered: the data of a sweep's figures.
pub struct Gathered {
    /// The sweep's parameter.
    pub parameter: Parameter,
    /// The points whose D is determined, in the sweep file's order.
    pub rows: Vec<TrendRow>,
    /// Each point's value and its D_m(z), v(z) where it has trajectories.
    pub micro: Vec<(f64, Option<MicroProfile>)>,
    /// The trends and the ensemble's scatter, in words (as index.html shows them).
    pub summary: Vec<String>,
    /// The trend fits, fitted once here: the figures draw these.
    pub fits: TrendFits,
}

/// The trend fits through a sweep's points, each where its figure draws it
/// (the summary and trends.json quote them where there are enough points).
#[derive(Debug, Clone, Default)]
pub struct TrendFits {
    /// D = a + b x, for every parameter but the seed.
    pub line: Option<Curve>,
    /// D = b Omega (Hogg), for the drum speed.
    pub through_origin: Option<Curve>,
    /// D = a + b x + c x^2, for every parameter but the seed.
    pub quadratic: Option<Curve>,
    /// D = D0 + a |x - 1|^b (Fig. dep_rho's inset), for the density ratio.
    pub abs_power: Option<Curve>,
    /// Delta D_m = a + b x (Fig. delta_d), through the points that have it.
    pub delta_dm_line: Option<Curve>,
    /// |u| = K |rho/rho_l - 1|, for the density ratio.
    pub drift_through_origin: Option<Curve>,
}

impl TrendFits {
    /// Fits every trend `parameter` has through `rows`.
    pub fn of(parameter: Parameter, rows: &[TrendRow]) -> TrendFits {
        use kiln_fits::trends;
        let x: Vec<f64> = rows.iter().map(|r| r.value).collect();
        let y: Vec<f64> = rows.iter().map(|r| r.d_cm2_s).collect();
        let trend = parameter != Parameter::Seed;
        let omega = parameter == Parameter::OmegaRpm;
        let rho = parameter == Parameter::DensityRatio;
        let (xd, yd): (Vec<f64>, Vec<f64>) = rows
            .iter()
            .map(|r| (r.value, r.delta_dm_cm2_s))
            .filter(|p| p.1.is_finite())
            .unzip();
        let drift: Vec<&TrendRow> = rows
            .iter()
            .filter(|r| r.u_exchange_cm_s.is_finite())
            .collect();
        let xu: Vec<f64> = drift.iter().map(|r| (r.value - 1.0).abs()).collect();
        let u: Vec<f64> = drift.iter().map(|r| r.u_exchange_cm_s.abs()).collect();
        TrendFits {
            line: trend.then(|| trends::line(&x, &y).ok()).flatten(),
            through_origin: omega.then(|| trends::through_origin(&x, &y).ok()).flatten(),
            quadratic: trend.then(|| trends::quadratic(&x, &y).ok()).flatten(),
            // an exponent the points do not determine is neither reported
            // nor drawn as a fit
            abs_power: rho
                .then(|| trends::abs_power(&x, &y).ok())
                .flatten()
                .filter(|c| c.determined(2)),
            delta_dm_line: (!xd.is_empty())
                .then(|| trends::line(&xd, &yd).ok())
                .flatten(),
            drift_through_origin: (rho && !drift.is_empty())
                .then(|| trends::through_origin(&xu, &u).ok())
                .flatten(),
        }
    }
}

/// Gathers a sweep's points from `dir` and fits the trends through them:
/// writes trends.csv (every point) and trends.json (the fits), and returns
/// the data the figures draw ([`super::render::draw`]).
pub fn gather(dir: &Path) -> Result<Gathered> {
    let sw = read_sweep(&dir.join("sweep.toml"))?;
    let mut rows = vec![];
    let mut micro = vec![];
    let mut missing = vec![];
    for (k, &v) in sw.values.iter().enumerate() {
        let pd = dir.join(format!("point_{k:03}"));
        let m = match crate::model::ReducedModel::read(&pd.join(file::MODEL)) {
            Ok(m) => m,
            Err(_) => {
                missing.push(k);
                continue;
            }
        };
        // run.json is optional here (points fitted from a user's profiles
        // have none): without it h_d is NaN
        let scene = RunRecord::read(&RunDir::new(&pd)).ok().map(|r| r.scene);
        let h_d_cm = match scene
            .as_ref()
            .map(|s| (s.drum.radius_mm, s.fill.fill_fraction))
        {
            Some((r, Some(f))) => bed_depth(r * 0.1, f),
            _ => f64::NAN,
        };
        let mp = read_micro(&pd.join(file::MICRO))?;
        let exch = m
            .candidates
            .iter()
            .find(|c| c.name == CandidateName::ConstantExchange)
            .and_then(|c| c.get("u_cm_s"));
        rows.push(TrendRow {
            value: v,
            d_cm2_s: m.d_cm2_s.value,
            d_stderr_cm2_s: m.d_cm2_s.stderr,
            t0_s: m.t0_s.value,
            d_norm_cm2_s: m.d_norm_cm2_s.map(|e| e.value).unwrap_or(f64::NAN),
            q_final: last_q(&pd.join(file::SEGREGATION)),
            angle_central_deg: central_angle(&pd.join(file::ANGLES_MEAN)),
            d_bootstrap_stderr_cm2_s: m.d_cm2_s.bootstrap_stderr.unwrap_or(f64::NAN),
            selected: m.selected,
            u_exchange_cm_s: exch.map(|p| p.value).unwrap_or(f64::NAN),
            u_exchange_stderr_cm_s: exch.map(|p| p.stderr).unwrap_or(f64::NAN),
            d_exchange_cm2_s: m
                .candidates
                .iter()
                .find(|c| c.name == CandidateName::ConstantExchange)
                .and_then(|c| c.get("d_cm2_s"))
                .map(|p| p.value)
                .unwrap_or(f64::NAN),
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
    let mut csv = String::from("value,d_cm2_s,d_stderr_cm2_s,t0_s,d_norm_cm2_s,q_final,angle_central_deg,d_bootstrap_stderr_cm2_s,selected,u_exchange_cm_s,u_exchange_stderr_cm_s,v_micro_peak_cm_s,delta_dm_cm2_s,h_d_cm,d_exchange_cm2_s\n");
    for r in &rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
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
            r.h_d_cm,
            r.d_exchange_cm2_s
        ));
    }
    kiln_pde::file::write_atomic(&dir.join("trends.csv"), csv.as_bytes())
        .map_err(|e| fail!("{e}"))?;
    // the trends use the points whose D the data determine (trends.csv keeps all)
    let (rows, unusable): (Vec<TrendRow>, Vec<TrendRow>) = rows.into_iter().partition(|r| {
        r.d_cm2_s.is_finite()
            && r.d_cm2_s > 0.0
            && r.d_stderr_cm2_s.is_finite()
            && r.d_stderr_cm2_s > 0.0
            && r.d_stderr_cm2_s < r.d_cm2_s
    });
    if rows.is_empty() {
        return Err(fail!(
            "{}: no point's D is determined by its data (see each point's model.json warnings)",
            dir.display()
        ));
    }
    let tf = TrendFits::of(sw.parameter, &rows);
    let mut summary = vec![format!(
        "{} points of {} collected{}",
        rows.len() + unusable.len(),
        sw.values.len(),
        if missing.is_empty() {
            String::new()
        } else {
            format!(
                "; without a model.json yet: {}",
                missing
                    .iter()
                    .map(|k| format!("point_{k:03}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    )];
    if !unusable.is_empty() {
        summary.push(format!(
            "left out of the trends, their D not determined by their data: {} = {:?}",
            sw.parameter.symbol(),
            unusable.iter().map(|r| r.value).collect::<Vec<_>>()
        ));
    }
    let mut fits = FitsRecord::default();
    // a seed is not a physical parameter: an ensemble has no trend to fit
    let trend = sw.parameter != Parameter::Seed;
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
                "two points: dD/d{} = {slope:.4} cm^2/s {}, +- {se:.4} from the points' Jacobian standard errors ({:.1} of them from zero){}",
                sw.parameter.symbol(),
                sw.parameter.per_unit(),
                slope.abs() / se,
                if boot.is_finite() {
                    format!(", +- {boot:.4} from their block-bootstrap errors ({:.1} of them from zero)", slope.abs() / boot)
                } else {
                    String::new()
                }
            ));
            fits.two_point_slope = Some(TwoPointSlope {
                slope,
                stderr: se,
                bootstrap_stderr: boot.is_finite().then_some(boot),
            });
        }
    }
    if trend && rows.len() >= 2 {
        if let Some(l) = &tf.line {
            summary.push(format!(
                "D = {:.4} {} {} cm^2/s (standard errors {:.4}, {:.4})",
                l.values[0],
                crate::figures::signed_term(l.values[1]),
                sw.parameter.symbol(),
                l.stderr[0],
                l.stderr[1]
            ));
            fits.line = Some(CurveRecord::from(l));
        }
        if sw.parameter == Parameter::OmegaRpm {
            if let Some(l) = &tf.through_origin {
                summary.push(format!(
                    "Hogg's line through the origin: D = {:.3e} Omega (paper: {:.3e})",
                    l.values[0],
                    crate::paper::FIG_DEP_OMEGA_SLOPE
                ));
                fits.through_origin = Some(CurveRecord::from(l));
            }
        }
    }
    if trend && rows.len() >= 3 {
        if let Some(q) = &tf.quadratic {
            if sw.parameter == Parameter::OmegaRpm {
                if let Some(h) = &tf.through_origin {
                    // the paper's claim is a super-linear D(Omega): the
                    // quadratic's preference says nothing without the sign
                    // of its curvature
                    let line = tf.line.as_ref().map_or(f64::INFINITY, |l| l.aic);
                    let best = if q.aic < h.aic.min(line) {
                        format!(
                            "the quadratic, curvature {:.2e} +- {:.1e} ({})",
                            q.values[2],
                            q.stderr[2],
                            if q.values[2] > 0.0 {
                                "convex: D grows faster than linearly"
                            } else {
                                "concave: D grows more slowly than linearly"
                            }
                        )
                    } else if line < h.aic {
                        "the line D = a + b Omega".to_string()
                    } else {
                        "Hogg's line through the origin".to_string()
                    };
                    summary.push(format!(
                        "AIC: line through the origin {:.2}, line {:.2}, quadratic {:.2}: the data support {best}",
                        h.aic, line, q.aic
                    ));
                }
            }
            fits.quadratic = Some(CurveRecord::from(q));
        }
        if sw.parameter == Parameter::DensityRatio {
            if let Some(c) = &tf.abs_power {
                let (v, e) = (&c.values, &c.stderr);
                summary.push(format!(
                    "D = D0 + a |rho/rho_l - 1|^b (the paper's inset form) with D0 = {:.4} +- {:.4} cm^2/s, a = {:.4} +- {:.4} cm^2/s, b = {:.2} +- {:.2}",
                    v[0], e[0], v[1], e[1], v[2], e[2]
                ));
                fits.abs_power = Some(CurveRecord::from(c));
            } else {
                summary.push(
                    "D = D0 + a |rho/rho_l - 1|^b (the paper's inset form): not determined by these points (fewer than 4, or b within two standard errors of 0); not drawn".into(),
                );
            }
        }
    }
    across_runs(sw.parameter, &rows, &tf, &mut summary, &mut fits);
    let record = TrendsFile {
        parameter: sw.parameter,
        rows,
        fits,
        missing_points: missing,
    };
    let text = serde_json::to_string_pretty(&record).map_err(|e| fail!("{TRENDS_JSON}: {e}"))?;
    kiln_pde::file::write_atomic(&dir.join(TRENDS_JSON), text.as_bytes())
        .map_err(|e| fail!("{e}"))?;
    let rows = record.rows;
    Ok(Gathered {
        parameter: sw.parameter,
        rows,
        micro,
        summary,
        fits: tf,
    })
}

/// The trends that need more than D: the scatter of an ensemble over seeds,
/// Delta D_m against the parameter (Fig. delta_d), and for the density
/// ratio the drift amplitude against the hydrostatic picture of Eq.
/// (pressure), `|u| = K |rho/rho_l - 1| (1 - exp(-h_d / c))`.
pub(crate) fn across_runs(
    parameter: Parameter,
    rows: &[TrendRow],
    tf: &TrendFits,
    summary: &mut Vec<String>,
    fits: &mut FitsRecord,
) {
    let n = rows.len() as f64;
    if parameter == Parameter::Seed && rows.len() >= 2 {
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
        fits.ensemble = Some(EnsembleRecord {
            seeds: rows.len(),
            d_mean_cm2_s: mean,
            d_sd_cm2_s: sd,
            d_mean_stderr_cm2_s: sd / n.sqrt(),
            jacobian_stderr_mean_cm2_s: jac,
            bootstrap_stderr_mean_cm2_s: (!boot.is_empty()).then_some(boot_mean),
        });
    }
    let dd: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.value, r.delta_dm_cm2_s))
        .filter(|p| p.1.is_finite())
        .collect();
    if dd.len() >= 3 && parameter != Parameter::Seed {
        if let Some(l) = &tf.delta_dm_line {
            summary.push(format!(
                "Delta D_m = {:.4} {} {} cm^2/s (Fig. delta_d; the paper's line for the density ratio: {:.4} {} rho/rho_l)",
                l.values[0],
                crate::figures::signed_term(l.values[1]),
                parameter.symbol(),
                crate::paper::FIG_DELTA_DM_LINE.0,
                crate::figures::signed_term(crate::paper::FIG_DELTA_DM_LINE.1)
            ));
            fits.delta_dm_line = Some(CurveRecord::from(l));
        }
    }
    if parameter != Parameter::DensityRatio {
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
    if let Some(l) = &tf.drift_through_origin {
        summary.push(format!(
            "drift: |u| = {:.4} (+- {:.4}) |rho/rho_l - 1| cm/s (exchange drift at the interface; the hydrostatic picture of Eq. pressure at one depth)",
            l.values[0], l.stderr[0]
        ));
        fits.drift_through_origin = Some(CurveRecord::from(l));
    }
    if pts.len() >= 3 {
        if let Ok(l) = kiln_fits::trends::line(&x, &u) {
            summary.push(format!(
                "drift with an offset: |u| = {:.4} (+- {:.4}) {} (+- {:.4}) |rho/rho_l - 1| cm/s (the offset: a drift at equal densities, from the sizes alone)",
                l.values[0],
                l.stderr[0],
                crate::figures::signed_term(l.values[1]),
                l.stderr[1]
            ));
            fits.drift_line = Some(CurveRecord::from(&l));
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
            fits.drift_hydrostatic = Some(CurveRecord::from(&c));
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn row(value: f64, d: f64, u: f64, ddm: f64) -> TrendRow {
        TrendRow {
            value,
            d_cm2_s: d,
            d_stderr_cm2_s: 0.001,
            t0_s: 0.5,
            d_norm_cm2_s: d,
            q_final: 0.1 * value,
            angle_central_deg: 30.0,
            d_bootstrap_stderr_cm2_s: 0.003,
            selected: CandidateName::Constant,
            u_exchange_cm_s: u,
            u_exchange_stderr_cm_s: 0.001,
            d_exchange_cm2_s: d,
            v_micro_peak_cm_s: 0.5 * u,
            delta_dm_cm2_s: ddm,
            h_d_cm: 2.0,
        }
    }

    /// The bug: Delta D_m was read from the micro.csv rows named after the
    /// scene's species, while micro.csv labels them `small` and `large`: a
    /// scene naming its species otherwise got NaN without a word. The read
    /// also goes through `kiln_fits::micro::delta_dm`, its one rule.
    #[test]
    fn the_micro_mean_over_realisations_has_the_standard_error_of_their_scatter() {
        let z = vec![-0.25, 0.25];
        let a = MicroProfile {
            z_cm: z.clone(),
            dm_cm2_s: vec![0.02, 0.03],
            v_cm_s: vec![0.01, f64::NAN],
            ..Default::default()
        };
        let b = MicroProfile {
            dm_cm2_s: vec![0.04, 0.03],
            v_cm_s: vec![0.03, 0.02],
            ..a.clone()
        };
        let m = MicroProfile::mean(&[&a, &b]).unwrap();
        assert_eq!(m.z_cm, z);
        assert!((m.dm_cm2_s[0] - 0.03).abs() < 1e-15 && (m.dm_err_cm2_s[0] - 0.01).abs() < 1e-15);
        assert_eq!(m.dm_err_cm2_s[1], 0.0);
        // a slice one realisation lacks: the other's value, no error
        assert_eq!(m.v_cm_s[1], 0.02);
        assert!(m.v_err_cm_s[1].is_nan());
        // one realisation: its values, no errors
        let one = MicroProfile::mean(&[&a]).unwrap();
        assert_eq!(one.dm_cm2_s, a.dm_cm2_s);
        assert!(one.dm_err_cm2_s.is_empty() && one.v_err_cm_s.is_empty());
        // slices that differ are not averaged
        let c = MicroProfile {
            z_cm: vec![-0.5, 0.5],
            ..b.clone()
        };
        assert!(MicroProfile::mean(&[&a, &c]).is_none());
        assert!(MicroProfile::mean(&[]).is_none());
    }

    #[test]
    fn delta_dm_is_read_from_the_small_and_large_rows() {
        let dir = std::env::temp_dir().join(format!("kiln-collect-micro-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("micro.csv");
        let mut text = String::from(
            "species,z_cm,particles,dm_cm2_s,dm_stderr_cm2_s,v_cm_s,v_stderr_cm_s,method\n",
        );
        for (sp, rows) in [
            ("all", [(900, 0.020), (900, 0.030)]),
            ("small", [(600, 0.021), (5, 0.090)]),
            ("large", [(300, 0.025), (400, 0.024)]),
        ] {
            for (k, (n, dm)) in rows.iter().enumerate() {
                let z = if k == 0 { -0.25 } else { 0.25 };
                text.push_str(&format!("{sp},{z},{n},{dm},1e-4,1e-3,1e-4,line\n"));
            }
        }
        std::fs::write(&p, text).unwrap();
        let (prof, delta) = read_micro(&p).unwrap().unwrap();
        // 0.025 - 0.021: the small slice of 5 particles does not count
        assert!((delta - 0.004).abs() < 1e-12, "{delta}");
        assert_eq!(prof.z_cm, vec![-0.25, 0.25]);
        assert!((prof.dm_cm2_s[1] - 0.030).abs() < 1e-12);
        assert!((prof.v_cm_s[0] - 1e-3).abs() < 1e-15);
        // no micro.csv: nothing to read; a broken one: an error naming it
        assert!(read_micro(&dir.join("none.csv")).unwrap().is_none());
        std::fs::write(&p, "species,z_cm\nall,0\n").unwrap();
        let e = read_micro(&p).expect_err("an error").to_string();
        assert!(e.contains("micro.csv") && e.contains("header"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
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
        let (mut summary, mut fits) = (vec![], FitsRecord::default());
        let tf = TrendFits::of(Parameter::DensityRatio, &rows);
        across_runs(Parameter::DensityRatio, &rows, &tf, &mut summary, &mut fits);
        let drift = fits.drift_line.as_ref().unwrap();
        assert!((drift.values[0] - 0.01).abs() < 1e-9);
        assert!((drift.values[1] - 0.05).abs() < 1e-9);
        assert!((fits.delta_dm_line.as_ref().unwrap().values[1] - 0.04).abs() < 1e-9);
        // one fill depth: the hydrostatic length c is said to be undetermined
        assert!(fits.drift_hydrostatic.is_none());
        assert!(summary.iter().any(|s| s.contains("several fill fractions")));
        // an ensemble over seeds: the scatter against one run's errors
        let seeds: Vec<TrendRow> = [0.030, 0.034, 0.038, 0.042]
            .iter()
            .enumerate()
            .map(|(k, &d)| row(k as f64, d, f64::NAN, f64::NAN))
            .collect();
        let (mut summary, mut fits) = (vec![], FitsRecord::default());
        let tf = TrendFits::of(Parameter::Seed, &seeds);
        across_runs(Parameter::Seed, &seeds, &tf, &mut summary, &mut fits);
        let e = fits.ensemble.as_ref().unwrap();
        let sd = e.d_sd_cm2_s;
        assert!((sd - 0.005163977794943222).abs() < 1e-12, "{sd}");
        assert!((e.d_mean_cm2_s - 0.036).abs() < 1e-12);
        assert!(summary[0].contains("times one run's Jacobian"));
    }
}
