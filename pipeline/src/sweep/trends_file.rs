//! trends.json: a collected sweep's points and the trend fits through them,
//! written by [`super::collect::gather`] and read by `kiln predict --at`
//! ([`super::interpolate`]).
//!
//! JSON has no NaN: a value that was not measured (a NaN in [`TrendRow`])
//! is written as `null` and read back as NaN.

use std::path::Path;

use serde::{Deserialize, Deserializer, Serialize};

use super::collect::TrendRow;
use super::file::Parameter;
use crate::error::Result;
use crate::input;

/// The file's name in a sweep folder.
pub const TRENDS_JSON: &str = "trends.json";

/// trends.json.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrendsFile {
    /// The sweep's parameter.
    pub parameter: Parameter,
    /// The points whose D is determined, in the sweep file's order.
    pub rows: Vec<TrendRow>,
    /// The trend fits through them.
    pub fits: FitsRecord,
    /// The points without a model.json (their index in the sweep file).
    pub missing_points: Vec<usize>,
}

impl TrendsFile {
    /// Reads `dir`'s trends.json.
    pub fn read(dir: &Path) -> Result<TrendsFile> {
        let path = dir.join(TRENDS_JSON);
        let text = std::fs::read_to_string(&path).map_err(|_| {
            input(format!(
                "{}: no {TRENDS_JSON} (run kiln sweep --collect first)",
                dir.display()
            ))
        })?;
        serde_json::from_str(&text)
            .map_err(|e| input(format!("{}: not a kiln {TRENDS_JSON}: {e}", path.display())))
    }
}

/// The trend fits of a sweep, each present where its data allow it.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct FitsRecord {
    /// Two points: the slope between them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub two_point_slope: Option<TwoPointSlope>,
    /// D = a + b x.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line: Option<CurveRecord>,
    /// D = b Omega (Hogg), for the drum speed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub through_origin: Option<CurveRecord>,
    /// D = a + b x + c x^2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quadratic: Option<CurveRecord>,
    /// D = D0 + a |x - 1|^b, for the density ratio.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub abs_power: Option<CurveRecord>,
    /// The scatter of D over seeds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ensemble: Option<EnsembleRecord>,
    /// Delta D_m = a + b x (Fig. delta_d).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_dm_line: Option<CurveRecord>,
    /// |u| = K |rho/rho_l - 1|.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drift_through_origin: Option<CurveRecord>,
    /// |u| = a + b |rho/rho_l - 1|.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drift_line: Option<CurveRecord>,
    /// |u| = K |rho/rho_l - 1| (1 - exp(-h_d / c)) (Eq. pressure).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drift_hydrostatic: Option<CurveRecord>,
}

/// A fitted curve (see `kiln_fits::trends::Curve`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CurveRecord {
    /// Parameter names.
    pub names: Vec<String>,
    /// Values.
    #[serde(deserialize_with = "nan_vec")]
    pub values: Vec<f64>,
    /// Standard errors.
    #[serde(deserialize_with = "nan_vec")]
    pub stderr: Vec<f64>,
    /// AIC.
    #[serde(deserialize_with = "null_as_nan")]
    pub aic: f64,
}

impl From<&kiln_fits::trends::Curve> for CurveRecord {
    fn from(c: &kiln_fits::trends::Curve) -> Self {
        CurveRecord {
            names: c.names.iter().map(|s| s.to_string()).collect(),
            values: c.values.clone(),
            stderr: c.stderr.clone(),
            aic: c.aic,
        }
    }
}

/// The slope between two points, its error propagated from theirs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TwoPointSlope {
    /// dD/dx.
    pub slope: f64,
    /// From the points' Jacobian standard errors.
    pub stderr: f64,
    /// From their block-bootstrap standard errors, where both have one.
    pub bootstrap_stderr: Option<f64>,
}

/// The scatter of D between the seeds of one scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EnsembleRecord {
    /// Seeds.
    pub seeds: usize,
    /// Mean D, cm^2/s.
    pub d_mean_cm2_s: f64,
    /// Their standard deviation.
    pub d_sd_cm2_s: f64,
    /// The mean's standard error.
    pub d_mean_stderr_cm2_s: f64,
    /// The mean of the runs' Jacobian standard errors.
    pub jacobian_stderr_mean_cm2_s: f64,
    /// The mean of their block-bootstrap standard errors, where they have one.
    pub bootstrap_stderr_mean_cm2_s: Option<f64>,
}

/// An `f64` written as `null` when NaN.
pub(crate) fn null_as_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

fn nan_vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?
        .into_iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::collect::tests::row;

    #[test]
    fn a_row_that_was_not_measured_reads_back_as_nan() {
        // JSON has no NaN: serde_json writes null, which a plain f64 field
        // cannot read back
        let file = TrendsFile {
            parameter: Parameter::DensityRatio,
            rows: vec![row(0.5, 0.03, f64::NAN, f64::NAN)],
            fits: FitsRecord {
                two_point_slope: Some(TwoPointSlope {
                    slope: 0.1,
                    stderr: 0.01,
                    bootstrap_stderr: None,
                }),
                ..FitsRecord::default()
            },
            missing_points: vec![1],
        };
        let text = serde_json::to_string(&file).unwrap();
        assert!(text.contains("\"u_exchange_cm_s\":null"), "{text}");
        assert!(!text.contains("\"line\""), "{text}");
        let back: TrendsFile = serde_json::from_str(&text).unwrap();
        let r = &back.rows[0];
        assert!(r.u_exchange_cm_s.is_nan() && r.delta_dm_cm2_s.is_nan());
        assert_eq!(r.d_cm2_s, 0.03);
        assert_eq!(back.missing_points, vec![1]);
        assert_eq!(back.fits.two_point_slope.unwrap().slope, 0.1);
        assert!(back.fits.line.is_none());
    }
}
