//! The 95 % interval of a prediction for a *new* run whose arrest is
//! borrowed from K reference runs of the same scene (`kiln fit
//! --hold-from`).
//!
//! Refit `r` of the bootstrap holds reference row `k(r)` (in turn) and
//! fits the rest to a resample of the new data; its prediction `Y_r` (the
//! mixing index at one time, or the log of the time to a mixing level) is
//! taken as
//!
//! ```text
//! Y_r = mu + b_k(r) + e_r,
//! ```
//!
//! `b_k` the effect of reference k's arrest (scatter between runs) and
//! `e_r` the new data's noise. A new run has an arrest of its own, a new
//! `b`, so that its interval is the classical one for a new draw from a
//! normal sample of K (Hahn & Meeker, *Statistical Intervals*, 1991,
//! sect. 4.7) with the data's noise added:
//!
//! ```text
//! m_k   = mean of Y_r over the refits holding row k,   ybar = mean_k m_k,
//! s_b^2 = sum_k (m_k - ybar)^2 / (K - 1),
//! s_w^2 = sum_r (Y_r - m_k(r))^2 / (R - K),
//! Y_new in ybar -+ t_{K-1; 0.975} sqrt((1 + 1/K) s_b^2 + s_w^2).
//! ```
//!
//! `s_b^2` holds the data's noise over n_k too, so the interval is, if
//! anything, wide by that. The refits' own percentiles span the K rows'
//! range, which holds a new run with probability (K - 1)/(K + 1) only (71 %
//! for six runs): on the paper scene's leave-one-out they held the left-out
//! realisation's mixing index on four and five of seven.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// The interval for a new run from refits `values` that held the
/// reference rows `rows` (index per refit, as long as `values`); None
/// where fewer than two rows have a refit or a value is not finite.
pub fn interval_95(values: &[f64], rows: &[usize]) -> Option<(f64, f64)> {
    if values.len() != rows.len() || values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let k_max = rows.iter().max().copied()? + 1;
    let (mut sum, mut n) = (vec![0.0; k_max], vec![0usize; k_max]);
    for (&v, &k) in values.iter().zip(rows) {
        sum[k] += v;
        n[k] += 1;
    }
    let means: Vec<Option<f64>> = sum
        .iter()
        .zip(&n)
        .map(|(s, &c)| (c > 0).then(|| s / c as f64))
        .collect();
    let m: Vec<f64> = means.iter().flatten().copied().collect();
    let k = m.len();
    if k < 2 {
        return None;
    }
    let ybar = m.iter().sum::<f64>() / k as f64;
    let s_b2 = m.iter().map(|x| (x - ybar).powi(2)).sum::<f64>() / (k - 1) as f64;
    let r = values.len();
    let s_w2 = if r > k {
        values
            .iter()
            .zip(rows)
            .map(|(v, &j)| (v - means[j].unwrap_or(ybar)).powi(2))
            .sum::<f64>()
            / (r - k) as f64
    } else {
        0.0
    };
    let t = StudentsT::new(0.0, 1.0, (k - 1) as f64)
        .ok()?
        .inverse_cdf(0.975);
    let half = t * ((1.0 + 1.0 / k as f64) * s_b2 + s_w2).sqrt();
    Some((ybar - half, ybar + half))
}

#[cfg(test)]
mod tests {
    use super::*;
    use kiln_fits::uncertainty::SplitMix64;

    /// Regression: the interval was the refits' percentiles, over the K
    /// reference rows held in turn: it spans their range and held a new
    /// run (K-1)/(K+1) of the time.
    #[test]
    fn the_interval_holds_a_new_run_95_percent_of_the_time_where_the_percentiles_do_not() {
        let mut rng = SplitMix64(3);
        let (trials, k, refits) = (2000, 6, 64);
        let (sd_between, sd_noise) = (0.006, 0.002);
        let (mut held, mut percentile) = (0, 0);
        for _ in 0..trials {
            // the references' arrests, and the new run's own
            let b: Vec<f64> = (0..k).map(|_| sd_between * rng.normal()).collect();
            let new = 0.2 + sd_between * rng.normal() + sd_noise * rng.normal();
            let rows: Vec<usize> = (0..refits).map(|r| r % k).collect();
            let y: Vec<f64> = rows
                .iter()
                .map(|&j| 0.2 + b[j] + sd_noise * rng.normal())
                .collect();
            let (lo, hi) = interval_95(&y, &rows).unwrap();
            held += usize::from(lo <= new && new <= hi);
            let mut s = y.clone();
            s.sort_by(f64::total_cmp);
            let (plo, phi) = (s[1], s[refits - 2]);
            percentile += usize::from(plo <= new && new <= phi);
        }
        let held = held as f64 / trials as f64;
        let percentile = percentile as f64 / trials as f64;
        assert!(
            (0.93..=0.99).contains(&held),
            "new-run interval holds {held}"
        );
        assert!(percentile < 0.85, "percentiles hold {percentile}");
    }

    #[test]
    fn the_interval_needs_two_rows_and_finite_values() {
        assert_eq!(interval_95(&[0.2, 0.21], &[0, 0]), None);
        assert_eq!(interval_95(&[0.2, f64::NAN], &[0, 1]), None);
        assert_eq!(interval_95(&[0.2], &[0, 1]), None);
        // two rows, one refit each: t_1 = 12.71 times sqrt(1.5) s_b
        let (lo, hi) = interval_95(&[0.19, 0.21], &[0, 1]).unwrap();
        let half = 12.706 * (1.5f64 * 2e-4).sqrt();
        assert!((hi - lo - 2.0 * half).abs() < 1e-3, "{lo} {hi}");
        assert!(((lo + hi) / 2.0 - 0.2).abs() < 1e-12);
    }
}
