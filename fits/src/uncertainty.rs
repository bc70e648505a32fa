//! Uncertainty beyond the Jacobian: a moving-block bootstrap over time
//! (profiles close in time share their errors in a DEM run), and the small
//! deterministic random generator it uses.
//!
//! The Jacobian's standard errors, `sqrt(diag(s^2 (J^T J)^-1))`, assume
//! independent residuals. Profiles of one DEM run are not independent in
//! time: a fluctuation of the interface persists for many profiles. The
//! moving-block bootstrap (Kunsch 1989) resamples blocks of consecutive
//! profiles, so that the correlation inside a block is kept, refits each
//! resample and takes the spread of the estimates as the standard error.

use rayon::prelude::*;

use crate::data::SliceData;
use crate::error::{FitError, Result};

/// The seed of every bootstrap kiln runs, so that its results are
/// reproducible.
pub const BOOTSTRAP_SEED: u64 = 20240611;

/// SplitMix64: a small, fast, reproducible generator (no dependency).
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// The lag-1 autocorrelation in time of residuals (`residuals[k][j]`:
/// profile k in time order, slice j), pooled over the slices; profiles whose
/// residuals are all zero (the initial state) are left out.
pub fn lag1_autocorrelation(residuals: &[Vec<f64>]) -> f64 {
    let rows: Vec<&Vec<f64>> = residuals
        .iter()
        .filter(|r| r.iter().any(|v| *v != 0.0))
        .collect();
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..rows.len() {
        den += rows[k].iter().map(|v| v * v).sum::<f64>();
        if k + 1 < rows.len() {
            num += rows[k]
                .iter()
                .zip(rows[k + 1])
                .map(|(a, b)| a * b)
                .sum::<f64>();
        }
    }
    if den > 0.0 {
        (num / den).clamp(-0.99, 0.99)
    } else {
        0.0
    }
}

/// How much independent-profile (Jacobian) standard errors understate a
/// parameter's error when the residuals follow an AR(1) process in time
/// with lag-1 autocorrelation `phi`: `sqrt((1 + phi) / (1 - phi))`, the
/// square root of the variance inflation of a mean over correlated
/// profiles (the effective number of profiles is `m (1 - phi) / (1 + phi)`);
/// 1 for `phi <= 0`. A guide to the size of the effect, not a correction:
/// the block bootstrap measures it.
pub fn error_inflation(phi: f64) -> f64 {
    let phi = phi.clamp(0.0, 0.99);
    ((1.0 + phi) / (1.0 - phi)).sqrt()
}

/// A block length from the residuals of a fit: for residuals that follow
/// an AR(1) process with lag-1 autocorrelation `phi`, the moving-block
/// bootstrap's variance error is smallest at
/// `b = (3/2)^(1/3) m^(1/3) (2 phi / (1 - phi^2))^(2/3)`
/// (Buhlmann and Kunsch 1999; Politis and White 2004) for `m` profiles;
/// clamped to `[1, m/3]` so that a resample has at least three blocks.
pub fn block_length(residuals: &[Vec<f64>]) -> usize {
    let m = residuals
        .iter()
        .filter(|r| r.iter().any(|v| *v != 0.0))
        .count();
    let phi = lag1_autocorrelation(residuals).max(0.0);
    let b = 1.5f64.cbrt() * (m as f64).cbrt() * (2.0 * phi / (1.0 - phi * phi)).powf(2.0 / 3.0);
    (b.round() as usize).clamp(1, (m / 3).max(1))
}

/// What a block bootstrap gives for each parameter.
#[derive(Debug, Clone)]
pub struct Bootstrap {
    /// Mean of the estimates.
    pub mean: Vec<f64>,
    /// Their standard deviation: the bootstrap standard error.
    pub stderr: Vec<f64>,
    /// The 2.5 % percentile of the estimates.
    pub lo95: Vec<f64>,
    /// The 97.5 % percentile of the estimates.
    pub hi95: Vec<f64>,
    /// Resamples drawn.
    pub resamples: usize,
    /// Resamples whose fit converged (the statistics are over these).
    pub converged: usize,
    /// Profiles per block.
    pub block: usize,
}

/// The resample `r` of a moving-block bootstrap: indices of the profiles,
/// in time order. Each resample has its own generator seeded from `seed`
/// and `r`, so the result does not depend on the order or the threads the
/// resamples run on.
fn resample_indices(data: &SliceData, block: usize, seed: u64, r: usize) -> Vec<usize> {
    let first = usize::from(data.times_s.first() == Some(&0.0));
    let m = data.times_s.len() - first;
    let mut rng = SplitMix64(seed ^ (r as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93));
    rng.next_u64();
    let starts = m - block + 1;
    let mut pick: Vec<usize> = Vec::with_capacity(m + block + first);
    if first == 1 {
        pick.push(0);
    }
    while pick.len() < m + first {
        let s = first + (rng.uniform() * starts as f64) as usize;
        pick.extend(s..s + block);
    }
    pick.truncate(m + first);
    // time order: profiles read back in time order are easier to inspect
    pick.sort_unstable();
    pick
}

/// The fits of the resamples of a moving-block bootstrap over time (see
/// [`block_bootstrap_params`]), in the order of the resamples: None where a
/// fit failed or gave a value that is not finite. For what is computed from
/// each resample's parameters afterwards (a prediction's interval). `fit`
/// is given the resample's index too (resample `r` of the same seed is the
/// same data on any number of threads).
pub fn block_bootstrap_samples(
    data: &SliceData,
    block: usize,
    resamples: usize,
    seed: u64,
    fit: impl Fn(usize, &SliceData) -> Result<Vec<f64>> + Sync,
) -> Vec<Option<Vec<f64>>> {
    let first = usize::from(data.times_s.first() == Some(&0.0));
    let m = data.times_s.len().saturating_sub(first);
    if block == 0 || block > m {
        return vec![];
    }
    (0..resamples)
        .into_par_iter()
        .map(|r| {
            let pick = resample_indices(data, block, seed, r);
            let sample = SliceData {
                length_m: data.length_m,
                interface_m: data.interface_m,
                times_s: pick.iter().map(|&k| data.times_s[k]).collect(),
                c: pick.iter().map(|&k| data.c[k].clone()).collect(),
            };
            fit(r, &sample)
                .ok()
                .filter(|v| v.iter().all(|x| x.is_finite()))
        })
        .collect()
}

/// Moving-block bootstrap over time of a fit with several parameters:
/// `resamples` data sets made of blocks of `block` consecutive profiles
/// drawn with replacement (the profile at t = 0, if any, is always kept),
/// each fitted by `fit`, in parallel on rayon's threads (the result is the
/// same on any number of threads). `names` name the parameters in errors.
pub fn block_bootstrap_params(
    data: &SliceData,
    names: &[&str],
    block: usize,
    resamples: usize,
    seed: u64,
    fit: impl Fn(&SliceData) -> Result<Vec<f64>> + Sync,
) -> Result<Bootstrap> {
    let first = usize::from(data.times_s.first() == Some(&0.0));
    let m = data.times_s.len().saturating_sub(first);
    if block == 0 || block > m || resamples < 2 {
        return Err(FitError::Data(format!("bootstrap: invalid block = {block} or resamples = {resamples} for {m} profiles: allowed 1 <= block <= {m}, resamples >= 2")));
    }
    let est: Vec<Vec<f64>> = block_bootstrap_samples(data, block, resamples, seed, |_, s| fit(s))
        .into_iter()
        .flatten()
        .filter(|v| v.len() == names.len())
        .collect();
    if est.len() < resamples.div_ceil(2) || est.len() < 2 {
        return Err(FitError::NotIdentifiable {
            parameter: names.first().copied().unwrap_or("d_cm2_s").into(),
            why: format!(
                "only {} of {resamples} bootstrap fits converged (blocks of {block} profiles)",
                est.len()
            ),
        });
    }
    let n = est.len() as f64;
    let k = names.len();
    let (mut mean, mut stderr, mut lo95, mut hi95) = (vec![], vec![], vec![], vec![]);
    for j in 0..k {
        let mut col: Vec<f64> = est.iter().map(|e| e[j]).collect();
        let mu = col.iter().sum::<f64>() / n;
        let var = col.iter().map(|v| (v - mu) * (v - mu)).sum::<f64>() / (n - 1.0);
        col.sort_by(f64::total_cmp);
        mean.push(mu);
        stderr.push(var.sqrt());
        lo95.push(percentile(&col, 0.025));
        hi95.push(percentile(&col, 0.975));
    }
    Ok(Bootstrap {
        mean,
        stderr,
        lo95,
        hi95,
        resamples,
        converged: est.len(),
        block,
    })
}

/// The `q` quantile of sorted values, linear between order statistics.
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let x = q * (sorted.len() - 1) as f64;
    let (i, w) = (x.floor() as usize, x - x.floor());
    if i + 1 < sorted.len() {
        (1.0 - w) * sorted[i] + w * sorted[i + 1]
    } else {
        sorted[i]
    }
}

/// The one-parameter form of [`block_bootstrap_params`] (D): returns the
/// mean and the standard deviation of the estimates.
pub fn block_bootstrap(
    data: &SliceData,
    block: usize,
    resamples: usize,
    seed: u64,
    fit: impl Fn(&SliceData) -> Result<f64> + Sync,
) -> Result<(f64, f64)> {
    let b = block_bootstrap_params(data, &["d_cm2_s"], block, resamples, seed, |d| {
        fit(d).map(|v| vec![v])
    })?;
    Ok((b.mean[0], b.stderr[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(m: usize) -> SliceData {
        SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: (0..m).map(|k| k as f64).collect(),
            c: (0..m).map(|k| vec![k as f64; 3]).collect(),
        }
    }

    #[test]
    fn resamples_are_blocks_of_consecutive_profiles_and_keep_t0() {
        let d = data(21);
        for r in 0..50 {
            let p = resample_indices(&d, 4, 9, r);
            assert_eq!(p.len(), 21);
            assert_eq!(p[0], 0, "the profile at t = 0 is kept");
            assert!(p[1..].iter().all(|&k| (1..21).contains(&k)));
        }
        // the same resample whatever else was drawn before it
        assert_eq!(
            resample_indices(&d, 4, 9, 17),
            resample_indices(&d, 4, 9, 17)
        );
        assert_ne!(
            resample_indices(&d, 4, 9, 17),
            resample_indices(&d, 4, 9, 18)
        );
    }

    #[test]
    fn the_bootstrap_does_not_depend_on_the_thread_count() {
        let d = data(30);
        let mean_of = |s: &SliceData| {
            let n = s.c.len() as f64;
            Ok(vec![
                s.c.iter().map(|r| r[0]).sum::<f64>() / n,
                s.times_s.iter().sum::<f64>() / n,
            ])
        };
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| block_bootstrap_params(&d, &["a", "b"], 3, 64, 5, mean_of).unwrap())
        };
        let (a, b) = (run(1), run(3));
        assert_eq!(a.stderr, b.stderr);
        assert_eq!(a.lo95, b.lo95);
        assert!(a.stderr[0] > 0.0 && a.lo95[0] < a.mean[0] && a.mean[0] < a.hi95[0]);
    }

    #[test]
    fn the_block_length_follows_the_residuals_correlation() {
        let mut rng = SplitMix64(3);
        let ar = |phi: f64, rng: &mut SplitMix64| {
            let mut e = vec![0.0; 14];
            (0..400)
                .map(|_| {
                    for v in e.iter_mut() {
                        *v = phi * *v + rng.normal();
                    }
                    e.clone()
                })
                .collect::<Vec<_>>()
        };
        let (r0, r6, r8) = (ar(0.0, &mut rng), ar(0.6, &mut rng), ar(0.8, &mut rng));
        assert!(lag1_autocorrelation(&r0).abs() < 0.05);
        assert!((lag1_autocorrelation(&r6) - 0.6).abs() < 0.05);
        assert!((lag1_autocorrelation(&r8) - 0.8).abs() < 0.05);
        assert_eq!(block_length(&r0), 1);
        let (b6, b8) = (block_length(&r6), block_length(&r8));
        assert!(b6 > 5 && b8 > b6, "{b6} {b8}");
    }

    #[test]
    fn bad_settings_are_errors() {
        let d = data(5);
        let f = |_: &SliceData| Ok(vec![1.0]);
        assert!(block_bootstrap_params(&d, &["d"], 0, 10, 1, f).is_err());
        assert!(block_bootstrap_params(&d, &["d"], 5, 10, 1, f).is_err());
        assert!(block_bootstrap_params(&d, &["d"], 2, 1, 1, f).is_err());
        assert_eq!(block_length(&[]), 1);
    }

    #[test]
    fn the_error_inflation_is_the_scatter_of_a_mean_over_ar1_profiles() {
        // 2000 series of 200 AR(1) values, phi = 0.6: the scatter of their
        // means against the independent-sample error of one series
        let (phi, m, sets) = (0.6f64, 200, 2000);
        let mut rng = SplitMix64(11);
        let (mut means, mut naive) = (vec![], 0.0);
        for _ in 0..sets {
            let mut e = rng.normal() / (1.0 - phi * phi).sqrt();
            let x: Vec<f64> = (0..m)
                .map(|_| {
                    e = phi * e + rng.normal();
                    e
                })
                .collect();
            let mean = x.iter().sum::<f64>() / m as f64;
            let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (m - 1) as f64;
            naive += (var / m as f64).sqrt() / sets as f64;
            means.push(mean);
        }
        let mu = means.iter().sum::<f64>() / sets as f64;
        let true_se =
            (means.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / (sets - 1) as f64).sqrt();
        let measured = true_se / naive;
        assert!(
            (measured / error_inflation(phi) - 1.0).abs() < 0.1,
            "{measured}"
        );
        assert_eq!(error_inflation(-0.3), 1.0);
        assert_eq!(error_inflation(0.0), 1.0);
    }
}
