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
        interface_m: 0.0,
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
        drift_width_m: None,
        held: fv::Held::NONE,
    };
    let f = fv::fit(&d, spec, 2e-6).unwrap();
    assert!(f.correlation[0][1].abs() > 0.8, "{:?}", f.correlation);
    assert!(
        !f.warnings.is_empty(),
        "a strong correlation or an undetermined parameter must be named: {f:?}"
    );
}

#[test]
fn a_late_start_in_dem_data_is_found_from_any_first_guess() {
    // regression (issue 6): kiln demo's density sweep, rho/rho_l = 2 (7
    // slices of a 3.5 cm drum, one revolution): the bed starts to flow
    // about 0.9 s in. Started from the norm method's D (500 cm^2/s on these
    // data), LM ran to t0 = 1 s, where the sum of squares hardly depends on
    // D, and returned D = 507 +- 3e5. Trial steps into that flat region
    // (t0 in the last tenth of the data, |ln D| > 40) are now refused and LM
    // starts from several t0: D = 0.05 with t0 = 0.4 s from any first guess.
    let p = kiln_pde::file::Profiles::read(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/late_start_profiles.csv"
    )))
    .unwrap();
    let data = SliceData::from_profiles(&p, Some(3.5)).unwrap();
    let spec = fv::FvSpec {
        diffusion: fv::DiffusionForm::Constant,
        drift: fv::DriftForm::None,
        fit_t0: true,
        cells: 140,
        sampling: Sampling::SliceAverages,
        drift_width_m: None,
        held: fv::Held::NONE,
    };
    for start in [3e-7, 3e-6, 3e-5, 5e-2] {
        let f = fv::fit(&data, spec, start).unwrap();
        assert!(
            (f.values[0] - 5.14e-6).abs() < 2e-7 && (f.values[1] - 0.40).abs() < 0.02,
            "start {start}: {:?}",
            f.values
        );
        assert!(f.warnings.is_empty(), "{:?}", f.warnings);
    }
}

#[test]
fn a_drift_dominated_field_names_d() {
    // issue 5: the interface moves by an exchange drift u C (1 - C) at the
    // interface (u = 0.05 cm/s) while D is 1e-4 cm^2/s: a fit of D with the
    // drift says that the data do not determine D, instead of a bare number
    use kiln_pde::{Diffusion, Drift, DriftProfile, Model, SolverOptions};
    let truth = Model {
        diffusion: Diffusion::Constant { d: 1e-8 },
        drift: Drift::Exchange {
            u_m_s: 5e-4,
            profile: DriftProfile::Gaussian {
                centre_m: 0.0,
                width_m: 0.01,
            },
        },
        ..Model::paper(0.07, 1e-6)
    };
    let times: Vec<f64> = (0..=20).map(|k| k as f64).collect();
    let opts = SolverOptions {
        rtol: 1e-9,
        atol: 1e-11,
        ..Default::default()
    };
    let sol = kiln_pde::solve(&truth, 280, &times, opts).unwrap();
    let mut rng = SplitMix64(5);
    let c = sol
        .profiles
        .iter()
        .map(|p| {
            kiln_pde::grid::slice_average(&sol.grid, p, 14)
                .unwrap()
                .into_iter()
                .map(|v| v + 0.02 * rng.normal())
                .collect()
        })
        .collect();
    let data = SliceData {
        length_m: 0.07,
        interface_m: 0.0,
        times_s: times,
        c,
    };
    let spec = fv::FvSpec {
        diffusion: fv::DiffusionForm::Constant,
        drift: fv::DriftForm::Exchange,
        fit_t0: false,
        cells: 280,
        sampling: Sampling::SliceAverages,
        drift_width_m: Some(0.01),
        held: fv::Held::NONE,
    };
    let f = fv::fit(&data, spec, 2e-6).unwrap();
    let u = f.values[1];
    assert!((u / 5e-4 - 1.0).abs() < 0.1, "u = {u} m/s");
    assert!(
        f.warnings.iter().any(|w| w.starts_with("d_cm2_s")),
        "D = {} +- {}: {:?}",
        f.values[0],
        f.stderr[0],
        f.warnings
    );
}

#[test]
fn every_fit_of_one_d_shares_one_shape() {
    // issue 20: the methods' results are held through one trait, in SI
    use kiln_fits::ConstantD;
    let times: Vec<f64> = (0..=20).map(|k| k as f64).collect();
    let d = data(0.03, &times, 0.005, 7);
    let s = Sampling::SliceAverages;
    let spec = fv::FvSpec {
        diffusion: fv::DiffusionForm::Linear,
        drift: fv::DriftForm::None,
        fit_t0: false,
        cells: 140,
        sampling: s,
        drift_width_m: None,
        held: fv::Held::NONE,
    };
    let fits: Vec<(&str, Box<dyn ConstantD>)> = vec![
        (
            "norm",
            Box::new(norm::fit(&d, &NormOptions::default()).unwrap()),
        ),
        ("series", Box::new(series::fit(&d, s, 2e-6).unwrap())),
        ("erf", Box::new(erf::fit(&d, s, 2e-6, None, 1e-3).unwrap())),
        ("fv linear", Box::new(fv::fit(&d, spec, 2e-6).unwrap())),
    ];
    for (what, f) in &fits {
        // the norm method is biased on 14 slices (docs/fits.md): 15 %
        let tol = if *what == "norm" { 0.15 } else { 0.03 };
        assert!(
            (f.d_m2_s() / 3e-6 - 1.0).abs() < tol,
            "{what}: {} m^2/s",
            f.d_m2_s()
        );
        assert!(
            f.d_stderr_m2_s() > 0.0 && f.d_stderr_m2_s() < 0.1 * f.d_m2_s(),
            "{what}"
        );
    }
}
