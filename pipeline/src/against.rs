//! A prediction judged on data: the slice RMS
//! `sqrt(1/N sum_j (c_model(z_j, t) - c_data(z_j, t))^2)` and the mixing
//! indices of model and data at every time of the data, with the times the
//! model was fitted to told apart from those it was not (`kiln predict
//! --against FILE`). Only the held-out times judge a prediction.

use crate::error::Result;
use crate::model::ReducedModel;
use crate::predict::{mixing_index, Prediction};
use kiln_pde::file::Profiles;
use serde::Serialize;

/// One time of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct AgainstRow {
    /// Time, s.
    pub t_s: f64,
    /// True where the model was fitted to this time (model.json's `data_t_s`).
    pub fitted: bool,
    /// RMS over the slices of model - data.
    pub rms: f64,
    /// The largest |model - data| over the slices.
    pub max_abs: f64,
    /// The model's mixing index.
    pub mixing_model: f64,
    /// The data's mixing index.
    pub mixing_data: f64,
}

/// A prediction against data, per time and summed up over the held-out times.
#[derive(Debug, Clone, Serialize)]
pub struct Against {
    /// Every time of the data.
    pub rows: Vec<AgainstRow>,
    /// The model was fitted to times up to this one, s.
    pub fitted_to_s: f64,
    /// Held-out times (after `fitted_to_s`).
    pub heldout_times: usize,
    /// The largest slice RMS over the held-out times, and its time (s).
    pub worst_heldout_rms: Option<(f64, f64)>,
    /// |mixing index of the model - the data's| at the last held-out time.
    pub mixing_miss_last: Option<f64>,
}

/// Checks that `data` lies on the slices of `m` (same count, same centres
/// to 1e-6 of the length): a field on other slices would be compared slice
/// by slice with the wrong places. `name` labels the error.
pub fn check_slices(m: &ReducedModel, data: &Profiles, name: &str) -> Result<()> {
    let z = kiln_pde::grid::slice_centres(m.length_cm, m.slices);
    let same = data.z_cm.len() == z.len()
        && data
            .z_cm
            .iter()
            .zip(&z)
            .all(|(a, b)| (a - b).abs() <= 1e-6 * m.length_cm);
    if same {
        Ok(())
    } else {
        Err(crate::input(format!(
            "invalid `--against` {name}: {} slices from {:.4} to {:.4} cm, allowed the model's {} slices of a {} cm drum (centres {:.4} to {:.4} cm)",
            data.z_cm.len(),
            data.z_cm.first().copied().unwrap_or(f64::NAN),
            data.z_cm.last().copied().unwrap_or(f64::NAN),
            m.slices,
            m.length_cm,
            z[0],
            z[z.len() - 1]
        )))
    }
}

/// Compares `pr`, made at exactly the times of `data`, with `data`;
/// `fitted_to_s` is the end of the data the model was fitted to.
pub fn against(pr: &Prediction, data: &Profiles, fitted_to_s: f64) -> Result<Against> {
    if pr.times_s != data.times_s || pr.c.len() != data.c.len() {
        return Err(fail!(
            "the prediction is not at the data's times ({} against {})",
            pr.times_s.len(),
            data.times_s.len()
        ));
    }
    let tol = 1e-9 * fitted_to_s.abs().max(1.0);
    let rows: Vec<AgainstRow> = pr
        .times_s
        .iter()
        .zip(pr.c.iter().zip(&data.c))
        .map(|(&t_s, (model, dat))| {
            let (mut sq, mut worst) = (0.0, 0.0f64);
            for (a, b) in model.iter().zip(dat) {
                sq += (a - b) * (a - b);
                worst = worst.max((a - b).abs());
            }
            AgainstRow {
                t_s,
                fitted: t_s <= fitted_to_s + tol,
                rms: (sq / model.len().max(1) as f64).sqrt(),
                max_abs: worst,
                mixing_model: mixing_index(model, pr.fill),
                mixing_data: mixing_index(dat, pr.fill),
            }
        })
        .collect();
    let held: Vec<&AgainstRow> = rows.iter().filter(|r| !r.fitted).collect();
    let worst_heldout_rms = held
        .iter()
        .map(|r| (r.rms, r.t_s))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let mixing_miss_last = held.last().map(|r| (r.mixing_model - r.mixing_data).abs());
    Ok(Against {
        heldout_times: held.len(),
        rows,
        fitted_to_s,
        worst_heldout_rms,
        mixing_miss_last,
    })
}

impl Against {
    /// The comparison as CSV: `t_s,fitted,rms,max_abs,mixing_model,mixing_data`.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("t_s,fitted,rms,max_abs,mixing_model,mixing_data\n");
        for r in &self.rows {
            s.push_str(&format!(
                "{},{},{},{},{},{}\n",
                r.t_s, r.fitted, r.rms, r.max_abs, r.mixing_model, r.mixing_data
            ));
        }
        s
    }

    /// The held-out result in words: "held out 20.5 to 50 s (60 times):
    /// slice RMS at worst 0.0188 (t = 20.5 s); mixing index at 50 s 0.1946,
    /// the data's 0.1940".
    pub fn words(&self) -> String {
        let held: Vec<&AgainstRow> = self.rows.iter().filter(|r| !r.fitted).collect();
        let (Some(first), Some(last), Some((rms, t))) =
            (held.first(), held.last(), self.worst_heldout_rms)
        else {
            return format!(
                "no time of the data lies after the {} s the model was fitted to: nothing is held out, so this judges the fit, not a prediction",
                self.fitted_to_s
            );
        };
        format!(
            "held out {} to {} s ({} times, after the {} s fitted): slice RMS at worst {rms:.4} (t = {t} s); mixing index at {} s {:.4}, the data's {:.4}",
            first.t_s,
            last.t_s,
            held.len(),
            self.fitted_to_s,
            last.t_s,
            last.mixing_model,
            last.mixing_data
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pred(times: Vec<f64>, c: Vec<Vec<f64>>) -> Prediction {
        Prediction {
            mixing: c.iter().map(|r| mixing_index(r, 0.5)).collect(),
            fill: 0.5,
            z_cm: vec![-1.5, -0.5, 0.5, 1.5],
            times_s: times,
            c,
            level: crate::predict::DEFAULT_LEVEL,
            t_mixed_s: None,
            spread: None,
            interval: None,
            rivals: None,
        }
    }

    #[test]
    fn only_times_after_the_fit_are_held_out() {
        let data = Profiles {
            times_s: vec![0.0, 10.0, 20.0, 30.0],
            z_cm: vec![-1.5, -0.5, 0.5, 1.5],
            c: vec![
                vec![1.0, 1.0, 0.0, 0.0],
                vec![0.9, 0.7, 0.3, 0.1],
                vec![0.8, 0.6, 0.4, 0.2],
                vec![0.7, 0.6, 0.4, 0.3],
            ],
        };
        let mut c = data.c.clone();
        c[3] = vec![0.6, 0.5, 0.5, 0.4]; // off by 0.1 at every slice
        c[1][0] = 1.0; // off by 0.1 at one slice, inside the fit
        let a = against(&pred(data.times_s.clone(), c), &data, 20.0).unwrap();
        assert_eq!(a.heldout_times, 1);
        assert_eq!(
            a.rows.iter().map(|r| r.fitted).collect::<Vec<_>>(),
            [true, true, true, false]
        );
        let (rms, t) = a.worst_heldout_rms.unwrap();
        assert!((rms - 0.1).abs() < 1e-12 && t == 30.0, "{rms} {t}");
        assert!((a.rows[1].rms - 0.05).abs() < 1e-12);
        let want = (mixing_index(&[0.6, 0.5, 0.5, 0.4], 0.5) - mixing_index(&data.c[3], 0.5)).abs();
        assert_eq!(a.mixing_miss_last, Some(want));
        assert!(a.words().starts_with("held out 30 to 30 s (1 times"));
        assert_eq!(a.to_csv().lines().count(), 5);
        // fitted to the end: nothing held out, and the words say so
        let all = against(&pred(data.times_s.clone(), data.c.clone()), &data, 30.0).unwrap();
        assert!(all.worst_heldout_rms.is_none() && all.words().contains("nothing is held out"));
    }
}
