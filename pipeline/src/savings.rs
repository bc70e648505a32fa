//! The reduced model's error against the DEM time it saves: fitted on the
//! DEM up to t1, predicted to the run's end t2, compared with the DEM there.

use crate::model::{CandidateName, FitOptions, ReducedModel};
use kiln_pde::file::Profiles;
use serde::Serialize;

/// One row of the method's error against the DEM time it saves.
#[derive(Debug, Clone, Serialize)]
pub struct SavingRow {
    /// The model was fitted on DEM data up to this time, s.
    pub t1_s: f64,
    /// It predicted to this time, s (the end of the DEM run).
    pub t2_s: f64,
    /// The candidate that predicted.
    pub model: CandidateName,
    /// D of the candidate that predicted: its `d_cm2_s`, for the linear
    /// D(C) = D0 + D1 C its value at C = 1/2.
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
        // the choice the run's own model makes (every candidate, chosen by
        // its prediction of held-out data within [0, t1]), without the
        // bootstrap, which the prediction does not use
        let opts = FitOptions {
            bootstrap: 0,
            drift_candidates: true,
            select_by_prediction: true,
            hold: kiln_fits::fv::Held::NONE,
            references: None,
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
            model: m.selected,
            d_cm2_s: predicting_d_cm2_s(&m),
            rms_error: (sq / n.max(1) as f64).sqrt(),
            max_error: worst,
            dem_wall_saved_s: (t2 - t1) * dem_wall_per_sim_s,
            model_wall_s: start.elapsed().as_secs_f64(),
        });
    }
    rows
}

/// D of the candidate `m` predicts with (see [`SavingRow::d_cm2_s`]).
fn predicting_d_cm2_s(m: &ReducedModel) -> f64 {
    let Some(c) = m.selected_candidate() else {
        return m.d_cm2_s.value;
    };
    match (c.get("d_cm2_s"), c.get("d0_cm2_s"), c.get("d1_cm2_s")) {
        (Some(d), _, _) => d.value,
        (None, Some(d0), Some(d1)) => d0.value + 0.5 * d1.value,
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression (review of the held-out choice): savings.csv gave the
    /// constant model's D on rows where another candidate predicted. The
    /// paper run's model predicts with the building counter-flux, whose D
    /// (0.033 cm^2/s) is twice the constant one's (0.015).
    #[test]
    fn a_row_gives_the_d_of_the_candidate_that_predicted() {
        let text = include_str!("../../figures/paper_run/model.json");
        let m = ReducedModel::from_json(text, "model.json").unwrap();
        assert_eq!(m.selected, CandidateName::ConstantBuildingExchange);
        let c = m.selected_candidate().unwrap();
        let d = predicting_d_cm2_s(&m);
        assert_eq!(d, c.get("d_cm2_s").unwrap().value);
        assert!(
            (d - m.d_cm2_s.value).abs() > 0.01,
            "{d} against {}",
            m.d_cm2_s.value
        );
        let mut lin = m.clone();
        lin.selected = CandidateName::Linear;
        let c = lin.selected_candidate().unwrap();
        let want = c.get("d0_cm2_s").unwrap().value + 0.5 * c.get("d1_cm2_s").unwrap().value;
        assert_eq!(predicting_d_cm2_s(&lin), want);
    }
}
