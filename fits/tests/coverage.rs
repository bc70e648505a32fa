//! Issue 5's coverage test: on synthetic data with known D and white noise
//! (the paper's 14 slices, t = 0 to 20 s every 0.5 s, sigma = 0.02), the 95 %
//! intervals D +- 1.96 s.e. of the series fit must cover the true D in 93 to
//! 97 % of the data sets. 1000 sets (the issue asks for at least 200; with
//! 1000 the binomial spread of the coverage is 0.7 %, so a correct method
//! passes with a margin of about three spreads).

use kiln_fits::data::SliceData;
use kiln_fits::norm::Sampling;
use kiln_fits::series;
use kiln_fits::uncertainty::{block_bootstrap, block_bootstrap_params, block_length, SplitMix64};
use kiln_pde::exact::StepSolution;

fn truth() -> (Vec<f64>, Vec<Vec<f64>>) {
    let ex = StepSolution::paper(0.07, 2.2e-6).unwrap();
    let times: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
    let c = times
        .iter()
        .map(|&t| ex.slice_averages(14, t, 1e-14).unwrap())
        .collect();
    (times, c)
}

fn noisy(times: &[f64], c: &[Vec<f64>], rng: &mut SplitMix64) -> SliceData {
    let c = c
        .iter()
        .map(|row| row.iter().map(|v| v + 0.02 * rng.normal()).collect())
        .collect();
    SliceData {
        length_m: 0.07,
        interface_m: 0.0,
        times_s: times.to_vec(),
        c,
    }
}

#[test]
fn jacobian_intervals_cover_the_true_d() {
    let (times, c) = truth();
    let mut rng = SplitMix64(20240611);
    let (mut covered, n) = (0, 1000);
    let mut ds = vec![];
    for _ in 0..n {
        let data = noisy(&times, &c, &mut rng);
        let f = series::fit(&data, Sampling::SliceAverages, 2e-6).unwrap();
        if (f.d_m2_s - 2.2e-6).abs() <= 1.96 * f.d_stderr_m2_s {
            covered += 1;
        }
        ds.push(f.d_m2_s);
    }
    let cov = covered as f64 / n as f64;
    assert!((0.93..=0.97).contains(&cov), "coverage {cov}");
    // and the estimator is unbiased to well within its spread
    let mean = ds.iter().sum::<f64>() / n as f64;
    assert!((mean / 2.2e-6 - 1.0).abs() < 2e-3, "mean {mean}");
}

#[test]
fn block_bootstrap_agrees_with_the_jacobian_on_white_noise() {
    // averaged over data sets: one bootstrap standard deviation is itself noisy
    let (times, c) = truth();
    let mut rng = SplitMix64(7);
    let mut ratios = vec![];
    for k in 0..10 {
        let data = noisy(&times, &c, &mut rng);
        let f = series::fit(&data, Sampling::SliceAverages, 2e-6).unwrap();
        let (mean, sd) = block_bootstrap(&data, 2, 100, 11 + k, |d| {
            series::fit(d, Sampling::SliceAverages, f.d_m2_s).map(|g| g.d_m2_s)
        })
        .unwrap();
        assert!(
            (mean / f.d_m2_s - 1.0).abs() < 0.03,
            "{mean} vs {}",
            f.d_m2_s
        );
        ratios.push(sd / f.d_stderr_m2_s);
    }
    let r = ratios.iter().sum::<f64>() / ratios.len() as f64;
    // white noise: both estimate the same spread; the block bootstrap runs
    // somewhat low with few blocks (40 profiles in blocks of 2)
    assert!(
        (0.7..1.2).contains(&r),
        "mean bootstrap/jacobian ratio {r} ({ratios:?})"
    );
}

/// Noise correlated in time, as in a DEM run: in each slice an AR(1)
/// sequence over the profiles, `e_k = phi e_{k-1} + sqrt(1 - phi^2) sigma w_k`.
fn correlated(times: &[f64], c: &[Vec<f64>], phi: f64, rng: &mut SplitMix64) -> SliceData {
    let slices = c[0].len();
    let mut e: Vec<f64> = (0..slices).map(|_| 0.02 * rng.normal()).collect();
    let c = c
        .iter()
        .map(|row| {
            for v in e.iter_mut() {
                *v = phi * *v + (1.0 - phi * phi).sqrt() * 0.02 * rng.normal();
            }
            row.iter().zip(&e).map(|(v, n)| v + n).collect()
        })
        .collect();
    SliceData {
        length_m: 0.07,
        interface_m: 0.0,
        times_s: times.to_vec(),
        c,
    }
}

#[test]
fn block_bootstrap_sees_errors_correlated_in_time_that_the_jacobian_misses() {
    // issue 5: profiles in time are correlated, so the Jacobian's standard
    // error (independent residuals) is too small; the block bootstrap keeps
    // the correlation inside its blocks and comes much closer to the true
    // scatter of D between data sets
    let (times, c) = truth();
    let mut rng = SplitMix64(99);
    let (mut d, mut jac, mut boot, mut blocks) = (vec![], vec![], vec![], vec![]);
    for k in 0..40 {
        let data = correlated(&times, &c, 0.6, &mut rng);
        let f = series::fit(&data, Sampling::SliceAverages, 2e-6).unwrap();
        // the block length from the fit's own residuals
        let r = series::residuals(&data, Sampling::SliceAverages, f.d_m2_s).unwrap();
        let blk = block_length(&r);
        blocks.push(blk);
        let b = block_bootstrap_params(&data, &["d"], blk, 100, 300 + k, |s| {
            series::fit(s, Sampling::SliceAverages, f.d_m2_s).map(|g| vec![g.d_m2_s])
        })
        .unwrap();
        d.push(f.d_m2_s);
        jac.push(f.d_stderr_m2_s);
        boot.push(b.stderr[0]);
    }
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let truth_sd = (d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let jac_r = jac.iter().sum::<f64>() / n / truth_sd;
    let boot_r = boot.iter().sum::<f64>() / n / truth_sd;
    eprintln!("true sd {truth_sd:e}: jacobian/true {jac_r:.3}, bootstrap/true {boot_r:.3}, blocks {blocks:?}");
    // with 40 data sets the true spread itself is known to about 11 %
    assert!(jac_r < 0.7, "the Jacobian should understate: {jac_r}");
    assert!(
        (0.72..1.3).contains(&boot_r) && boot_r > jac_r + 0.12,
        "bootstrap/true {boot_r}, jacobian/true {jac_r}"
    );
}
