//! The long-time prediction of a reduced model: slice averages at chosen
//! times, the mixing index 1 - std(C)/std(C0), the interface's position and
//! width, and the time the mixing index reaches 0.95.

use crate::error::Result;
use crate::model::ReducedModel;
use kiln_pde::file::Profiles;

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
    check_until("--until", until_s).map_err(crate::input)?;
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

/// The prediction as tidy CSV (`t_s,z_cm,c`).
pub fn prediction_profiles(pr: &Prediction) -> Profiles {
    Profiles {
        times_s: pr.times_s.clone(),
        z_cm: pr.z_cm.clone(),
        c: pr.c.clone(),
    }
}
