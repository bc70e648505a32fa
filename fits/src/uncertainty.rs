//! Uncertainty beyond the Jacobian: a moving-block bootstrap over time
//! (profiles close in time share their errors in a DEM run), and the small
//! deterministic random generator it uses.

use crate::data::SliceData;
use crate::error::{FitError, Result};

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

/// Moving-block bootstrap over time: `resamples` data sets made of blocks
/// of `block` consecutive profiles drawn with replacement (the profile at
/// t = 0, if any, is always kept), each fitted by `fit`; returns the mean
/// and the standard deviation of the estimates.
pub fn block_bootstrap(
    data: &SliceData,
    block: usize,
    resamples: usize,
    seed: u64,
    mut fit: impl FnMut(&SliceData) -> Result<f64>,
) -> Result<(f64, f64)> {
    let first = usize::from(data.times_s.first() == Some(&0.0));
    let idx: Vec<usize> = (first..data.times_s.len()).collect();
    let m = idx.len();
    if block == 0 || block > m || resamples < 2 {
        return Err(FitError::Data(format!("bootstrap: block = {block} of {m} profiles, {resamples} resamples: allowed 1 <= block <= profiles, resamples >= 2")));
    }
    let mut rng = SplitMix64(seed);
    let starts = m - block + 1;
    let mut est = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        let mut pick: Vec<usize> = Vec::with_capacity(m + block);
        if first == 1 {
            pick.push(0);
        }
        while pick.len() < m + first {
            let s = (rng.uniform() * starts as f64) as usize;
            pick.extend(idx[s..s + block].iter().copied());
        }
        pick.truncate(m + first);
        // keep times non-decreasing (the solvers and exact solutions need no order,
        // but profiles read back in time order are easier to inspect)
        pick.sort_unstable();
        let sample = SliceData {
            length_m: data.length_m,
            times_s: pick.iter().map(|&k| data.times_s[k]).collect(),
            c: pick.iter().map(|&k| data.c[k].clone()).collect(),
        };
        if let Ok(v) = fit(&sample) {
            est.push(v);
        }
    }
    if est.len() < resamples / 2 {
        return Err(FitError::NotIdentifiable {
            parameter: "d_cm2_s".into(),
            why: format!("only {} of {resamples} bootstrap fits converged", est.len()),
        });
    }
    let n = est.len() as f64;
    let mean = est.iter().sum::<f64>() / n;
    let var = est.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
    Ok((mean, var.sqrt()))
}
