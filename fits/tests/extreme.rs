//! Issue 5's extreme data: each fit names the parameter the data cannot
//! determine instead of returning a number without warning.

use kiln_fits::data::SliceData;
use kiln_fits::norm::{self, NormOptions, Sampling};
use kiln_fits::uncertainty::SplitMix64;
use kiln_fits::{erf, fv, series};
use kiln_pde::exact::StepSolution;

fn data(d_cm2_s: f64, times: &[f64], sigma: f64, seed: u64) -> SliceData {
    let ex = StepSolution::paper(0.07, d_cm2_s * 1e-4).unwrap();
    let mut rng = SplitMix64(seed);
    let c = times
        .iter()
        .map(|&t| {
            ex.slice_averages(14, t, 1e-13)
                .unwrap()
                .into_iter()
                .map(|v| v + sigma * rng.normal())
                .collect()
        })
        .collect();
    SliceData {
        length_m: 0.07,
        times_s: times.to_vec(),
        c,
    }
}

fn names_d<T: std::fmt::Debug>(r: kiln_fits::Result<T>, what: &str) {
    match r {
        Err(e) => assert!(e.to_string().contains("d_cm2_s"), "{what}: {e}"),
        Ok(v) => panic!("{what}: a number without warning: {v:?}"),
    }
}

#[test]
fn a_d_so_small_that_the_interface_barely_moves() {
    let times: Vec<f64> = (0..=20).map(|k| k as f64).collect();
    let d = data(1e-7, &times, 0.02, 1);
    names_d(norm::fit(&d, &NormOptions::default()), "norm");
    names_d(series::fit(&d, Sampling::SliceAverages, 1e-6), "series");
    names_d(
        erf::fit(&d, Sampling::SliceAverages, 1e-6, None, 1e-3),
        "erf",
    );
}

#[test]
fn a_d_so_large_that_the_first_profile_is_already_mixed() {
    let times: Vec<f64> = (1..=20).map(|k| k as f64).collect();
    let d = data(200.0, &times, 0.02, 2);
    names_d(norm::fit(&d, &NormOptions::default()), "norm");
    names_d(series::fit(&d, Sampling::SliceAverages, 2e-4), "series");
    names_d(
        erf::fit(&d, Sampling::SliceAverages, 2e-4, None, 1e-3),
        "erf",
    );
}

#[test]
fn correlated_parameters_are_reported() {
    // early profiles depend on D (t - t0) through sqrt(D (t - t0)) only:
    // two close times barely separate D from t0
    let times: Vec<f64> = vec![5.0, 5.5, 6.0];
    let d = data(0.022, &times, 0.02, 3);
    let spec = fv::FvSpec {
        diffusion: fv::DiffusionForm::Constant,
        drift: fv::DriftForm::None,
        fit_t0: true,
        cells: 140,
        sampling: Sampling::SliceAverages,
        drift_width_cm: None,
    };
    let f = fv::fit(&d, spec, 0.02).unwrap();
    assert!(f.correlation[0][1].abs() > 0.8, "{:?}", f.correlation);
    assert!(
        !f.warnings.is_empty(),
        "a strong correlation or an undetermined parameter must be named: {f:?}"
    );
}
