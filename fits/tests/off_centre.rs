//! A step off the middle (the species on the left fills 5 of 14 slices, a
//! fill of 36 %, its step at z = -1 cm): the first profile's mass places
//! it, every fit that takes a step anywhere recovers D from the exact
//! solution, normal diffusion reads alpha = 1, and the paper's norm method,
//! which holds for the middle only, says so.

use kiln_fits::data::SliceData;
use kiln_fits::norm::{self, NormOptions, Sampling};
use kiln_fits::{erf, fv, growth, series};
use kiln_pde::exact::StepSolution;
use kiln_pde::file::Profiles;

const D: f64 = 2.2e-6;

fn off_centre() -> SliceData {
    let ex = StepSolution::new(0.07, D, -0.01).unwrap();
    let times_s: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
    let p = Profiles {
        c: times_s
            .iter()
            .map(|&t| ex.slice_averages(14, t, 1e-14).unwrap())
            .collect(),
        z_cm: (0..14).map(|j| -3.25 + 0.5 * j as f64).collect(),
        times_s,
    };
    SliceData::from_profiles(&p, None).unwrap()
}

#[test]
fn the_first_profiles_mass_places_the_step() {
    let d = off_centre();
    assert!((d.interface_m + 0.01).abs() < 1e-15, "{}", d.interface_m);
}

#[test]
fn series_erf_and_finite_volumes_recover_d_of_a_step_off_the_middle() {
    let d = off_centre();
    let s = series::fit(&d, Sampling::SliceAverages, 1e-6).unwrap();
    assert!((s.d_m2_s / D - 1.0).abs() < 1e-9, "series {}", s.d_m2_s);
    // the erf fit stops where the nearer end cap is felt
    let e = erf::fit(&d, Sampling::SliceAverages, 1e-6, None, 1e-3).unwrap();
    assert!((e.d_m2_s / D - 1.0).abs() < 1e-3, "erf {}", e.d_m2_s);
    let spec = fv::FvSpec {
        diffusion: fv::DiffusionForm::Constant,
        drift: fv::DriftForm::None,
        fit_t0: false,
        cells: 280,
        sampling: Sampling::SliceAverages,
        drift_width_m: None,
        held: fv::Held::NONE,
    };
    let f = fv::fit(&d, spec, 1e-6).unwrap();
    assert!((f.values[0] / D - 1.0).abs() < 2e-3, "fv {:?}", f.values);
    // and its prediction from the same step is the data's
    let pr = fv::predict(spec, &f.values, 0.07, d.interface_m, 14, &d.times_s).unwrap();
    let worst = pr
        .iter()
        .flatten()
        .zip(d.c.iter().flatten())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 2e-3, "{worst}");
}

#[test]
fn normal_diffusion_from_a_step_off_the_middle_grows_with_alpha_one() {
    let d = off_centre();
    let w = growth::width(&d, Sampling::SliceAverages).unwrap();
    for (t, s2) in w.times_s.iter().zip(&w.sigma2_m2) {
        assert!((s2 / (2.0 * D * t) - 1.0).abs() < 1e-6, "{t}: {s2}");
    }
    let g = growth::growth_at_end(&d, Sampling::SliceAverages, 0, 1).unwrap();
    assert!(
        (g.alpha - 1.0).abs() < 1e-6 && !g.slower_than_normal(),
        "{g:?}"
    );
}

#[test]
fn the_papers_norm_method_says_it_needs_the_middle() {
    let e = norm::fit(&off_centre(), &NormOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("step at the middle")
            && e.contains("z_cm = -1.000")
            && e.contains("series or fv"),
        "{e}"
    );
}
