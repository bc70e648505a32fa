//! The candidates the held-out data cannot tell from the one that predicts.
//!
//! A model is chosen by how well each candidate, fitted on the first part of
//! the data, predicts the rest (model.json's `heldout_rms`, a rolling-origin
//! score). Where another candidate with determined parameters predicted it
//! about as well, a score at most (1 + [`RIVAL_TOLERANCE`]) times the
//! chosen one's, the data do not decide between their forms, and their
//! predictions past the data may still part: on the paper's scene (seed 4)
//! the building counter-flux scores 0.0224 and the steady advective drift
//! 0.0238 on 0-20 s, and they give a mixing index of 0.22 and 0.29 at 50 s.
//! The bootstrap interval of the chosen candidate covers its parameters,
//! not this choice; the range over the chosen candidate and its rivals is
//! reported beside it.

use serde::Serialize;

use crate::error::Result;
use crate::model::{CandidateName, ReducedModel};
use crate::predict::{first_crossing, mixing_index, Prediction};

/// How much larger a rival's held-out score may be than the chosen one's, as
/// a fraction: differences of a few percent lie within the scatter of an
/// RMS over a few tens of noisy profiles.
pub const RIVAL_TOLERANCE: f64 = 0.25;

/// One rival, run to the prediction's times.
#[derive(Debug, Clone, Serialize)]
pub struct Rival {
    /// Which candidate.
    pub candidate: CandidateName,
    /// Its held-out score (model.json's `heldout_rms`).
    pub heldout_rms: f64,
    /// Its mixing index at the prediction's last time.
    pub mixing_index_end: f64,
    /// Its time to the prediction's mixing level (None: after `until`).
    pub t_mixed_s: Option<f64>,
}

/// The rivals of the predicting candidate.
#[derive(Debug, Clone, Serialize)]
pub struct Rivals {
    /// [`RIVAL_TOLERANCE`].
    pub tolerance: f64,
    /// The predicting candidate's held-out score.
    pub chosen_heldout_rms: f64,
    /// The rivals.
    pub rivals: Vec<Rival>,
    /// The mixing index at the last time over the predicting candidate and
    /// its rivals: (lowest, highest).
    pub mixing_index_end: (f64, f64),
}

/// The rivals of `m`'s predicting candidate for the prediction `pr`, None
/// where it has no held-out score or no candidate comes within the tolerance.
pub fn rivals(m: &ReducedModel, pr: &Prediction, until_s: f64) -> Result<Option<Rivals>> {
    let Some(best) = m.heldout_score(m.selected) else {
        return Ok(None);
    };
    let mut out = vec![];
    for c in m
        .candidates
        .iter()
        .filter(|c| c.name != m.selected && m.may_predict(c))
    {
        let Some(r) = c
            .heldout_rms
            .filter(|&r| r <= (1.0 + RIVAL_TOLERANCE) * best)
        else {
            continue;
        };
        let mut other = m.clone();
        other.selected = c.name;
        let profiles = other.predict_many(&pr.times_s)?;
        let mixing: Vec<f64> = profiles.iter().map(|c| mixing_index(c, m.fill())).collect();
        out.push(Rival {
            candidate: c.name,
            heldout_rms: r,
            mixing_index_end: mixing.last().copied().unwrap_or(f64::NAN),
            t_mixed_s: first_crossing(&other, pr.level, &pr.times_s, &mixing, until_s)?,
        });
    }
    if out.is_empty() {
        return Ok(None);
    }
    let end = pr.mixing.last().copied().unwrap_or(f64::NAN);
    let range = out.iter().fold((end, end), |(lo, hi), r| {
        (lo.min(r.mixing_index_end), hi.max(r.mixing_index_end))
    });
    Ok(Some(Rivals {
        tolerance: RIVAL_TOLERANCE,
        chosen_heldout_rms: best,
        rivals: out,
        mixing_index_end: range,
    }))
}

impl Rivals {
    /// In words, beside the prediction `pr` of the candidate `chosen`.
    pub fn words(&self, chosen: CandidateName, pr: &Prediction) -> String {
        let t_end = pr.times_s.last().copied().unwrap_or(0.0);
        let list: Vec<String> = self
            .rivals
            .iter()
            .map(|r| {
                format!(
                    "{} {:.4} (mixing index {:.3})",
                    r.candidate, r.heldout_rms, r.mixing_index_end
                )
            })
            .collect();
        let boot = pr
            .interval
            .as_ref()
            .map(|i| {
                format!(
                    "; the bootstrap interval of {chosen} alone is {:.3} to {:.3}",
                    i.mixing_end.0, i.mixing_end.1
                )
            })
            .unwrap_or_default();
        format!(
            "the held-out data hardly tell {chosen} (held-out score {:.4}, mixing index {:.3}) from {} (within {:.0} %): at {t_end} s the mixing index lies between {:.3} and {:.3} over them{boot}; the choice of form is uncertain by that much",
            self.chosen_heldout_rms,
            pr.mixing.last().copied().unwrap_or(f64::NAN),
            list.join(", "),
            100.0 * self.tolerance,
            self.mixing_index_end.0,
            self.mixing_index_end.1,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seed 4's model fitted on 0-20 s (the campaign's results).
    fn seed4() -> ReducedModel {
        ReducedModel::read(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../results/paper_trends/seeds_50s/seed4/heldout/fit/model.json"
        )))
        .unwrap()
    }

    #[test]
    fn a_candidate_that_predicted_the_held_out_data_as_well_is_run_beside() {
        let m = seed4();
        assert_eq!(m.selected, CandidateName::ConstantBuildingExchange);
        let pr = crate::predict::predict_at(&m, vec![0.0, 20.0, 50.0], 50.0, 0.95).unwrap();
        let r = rivals(&m, &pr, 50.0).unwrap().expect("a rival");
        // the steady advective drift (0.0238 against 0.0224); not constant
        // D (0.0343) nor the undetermined two-compartment model
        let names: Vec<CandidateName> = r.rivals.iter().map(|r| r.candidate).collect();
        assert_eq!(names, [CandidateName::ConstantAdvective]);
        let a = &r.rivals[0];
        assert!(a.mixing_index_end > pr.mixing[2] + 0.05, "{a:?}");
        assert_eq!(r.mixing_index_end, (pr.mixing[2], a.mixing_index_end));
        let w = r.words(m.selected, &pr);
        assert!(
            w.contains("constant+advective 0.0238") && w.contains("uncertain"),
            "{w}"
        );
    }

    #[test]
    fn without_a_close_rival_nothing_is_reported() {
        let mut m = seed4();
        for c in m.candidates.iter_mut() {
            if c.name != m.selected {
                c.heldout_rms = c.heldout_rms.map(|r| r * 2.0);
            }
        }
        let pr = crate::predict::predict_at(&m, vec![0.0, 50.0], 50.0, 0.95).unwrap();
        assert!(rivals(&m, &pr, 50.0).unwrap().is_none());
        // a model without a held-out score (chosen by AIC) has no rivals either
        for c in m.candidates.iter_mut() {
            c.heldout_rms = None;
        }
        assert!(rivals(&m, &pr, 50.0).unwrap().is_none());
    }
}
