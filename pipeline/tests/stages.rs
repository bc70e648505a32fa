//! The pipeline's stages called from Rust, without the binary: a run
//! folder written by hand goes through `process`, a user's profiles through
//! `fit_profiles` and the prediction, and run.json through its record.

use std::path::PathBuf;

use kiln_dem::record::{RunDir, RunRecord, StageWall};
use kiln_fits::fv;
use kiln_pde::exact::StepSolution;
use kiln_pde::file::Profiles;
use kiln_pde::grid::slice_centres;
use kiln_pipeline::model::{CandidateName, ReducedModel};
use kiln_pipeline::process::{fit_profiles, process, ProcessOptions, Stage};

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kiln_stages_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Exact slice averages of the step with constant D (cm^2/s) from t0 on,
/// 14 slices of a 7 cm drum, every 0.5 s to 20 s.
fn exact_profiles(d_cm2_s: f64, t0_s: f64) -> Profiles {
    let s = StepSolution::paper(0.07, d_cm2_s * 1e-4).unwrap();
    let times_s: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
    Profiles {
        c: times_s
            .iter()
            .map(|&t| s.slice_averages(14, (t - t0_s).max(0.0), 1e-13).unwrap())
            .collect(),
        z_cm: slice_centres(7.0, 14),
        times_s,
    }
}

/// A run.json for profiles that did not come from kiln's DEM: the demo
/// scene's record with the drum of the profiles.
fn record() -> RunRecord {
    let sc = kiln_dem::Scene::demo();
    RunRecord {
        kiln_version: "test".into(),
        scene_hash: sc.hash(),
        scene: sc.file.clone(),
        scene_toml: sc.to_toml(),
        particles: 0,
        species: vec![],
        dt_s: 1e-5,
        settle_steps: 0,
        steps_total: 0,
        steps: 0,
        duration_s: 20.0,
        length_cm: 7.0,
        radius_cm: 3.5,
        slices: 14,
        interface_z_cm: 0.0,
        froude: 0.0,
        wall_s: 100.0,
        segment_wall_s: 100.0,
        segments: 1,
        particle_steps_per_s: 0.0,
        threads: 1,
        resumed: false,
        settled_from: None,
        stage_wall_s: StageWall {
            integrate: 0.0,
            neighbor: 0.0,
            forces: 0.0,
            measure: 0.0,
        },
        neighbor_builds: 0,
        neighbor_pairs_per_particle: 0.0,
        pairs: vec![],
        shortest_contact_time_s: 0.0,
        paper_contact_time_s: 8.5e-5,
        kinetic_energy_j: 0.0,
        dissipated_j: 0.0,
        wall_work_j: 0.0,
        files: vec!["profiles.csv".into()],
        pipeline: None,
        extra: Default::default(),
    }
}

#[test]
fn a_run_folder_goes_through_every_stage_and_recovers_d() {
    let dir = RunDir::new(temp("process"));
    exact_profiles(0.03, 0.5).write(&dir.profiles()).unwrap();
    record().write(&dir).unwrap();
    let out = process(
        &dir,
        &ProcessOptions {
            until_s: 600.0,
            refit: true,
            savings: true,
        },
    )
    .unwrap();
    // the stages ran in order, each timed
    let stages: Vec<Stage> = out.stage_wall_s.iter().map(|s| s.0).collect();
    assert_eq!(
        stages,
        [
            Stage::Fit,
            Stage::RunFigures,
            Stage::Micro,
            Stage::Predict,
            Stage::Savings,
            Stage::Index
        ]
    );
    let m = &out.model;
    assert!(
        (m.d_cm2_s.value / 0.03 - 1.0).abs() < 0.01,
        "{:?}",
        m.d_cm2_s
    );
    assert!((m.t0_s.value - 0.5).abs() < 0.05, "{:?}", m.t0_s);
    // exact data: the model fitted on the first quarter predicts the rest
    assert_eq!(out.savings.len(), 3);
    assert!(
        out.savings.iter().all(|r| r.rms_error < 1e-3),
        "{:?}",
        out.savings
    );
    // the prediction reaches a mixing index of 0.95 at about 0.3 L^2 / D
    let t95 = out.prediction.t_mixed_s.unwrap();
    assert!(t95 > 0.1 * 49.0 / 0.03 && t95 < 0.6 * 49.0 / 0.03, "{t95}");
    for f in [
        "model.json",
        "prediction.csv",
        "predict.json",
        "savings.csv",
        "index.html",
        "conc_t.svg",
        "mixing.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // model.json is read back as written
    assert_eq!(&ReducedModel::read(&dir.model()).unwrap(), m);
    let _ = std::fs::remove_dir_all(dir.path());
}

#[test]
fn users_profiles_give_a_model_that_predicts() {
    let out = temp("fit");
    let p = exact_profiles(0.022, 0.0);
    let f = fit_profiles(&p, 7.0, &out, fv::Held::NONE, None).unwrap();
    assert!((f.model.d_cm2_s.value / 0.022 - 1.0).abs() < 0.01);
    let names: Vec<CandidateName> = f.model.candidates.iter().map(|c| c.name).collect();
    assert_eq!(names, CandidateName::ALL);
    let m = ReducedModel::read(&out.join("model.json")).unwrap();
    // the prediction at the data's own last time is the data
    let c = m.predict(20.0).unwrap();
    let worst = c
        .iter()
        .zip(p.c.last().unwrap())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 2e-3, "{worst}");
    assert!(out.join("index.html").exists() && out.join("profile.svg").exists());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_run_folder_without_run_json_is_named() {
    let dir = RunDir::new(temp("norun"));
    let e = process(
        &dir,
        &ProcessOptions {
            until_s: 600.0,
            refit: true,
            savings: false,
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("not a kiln run folder (no run.json)"), "{e}");
    let _ = std::fs::remove_dir_all(dir.path());
}

#[test]
fn held_out_prediction_chooses_a_drift_where_the_data_have_one() {
    // a field with an exchange drift u C (1 - C) in a Gaussian at the
    // interface, as the paper's scene shows a segregating counter-flux
    let spec = fv::FvSpec {
        diffusion: fv::DiffusionForm::Constant,
        drift: fv::DriftForm::Exchange,
        fit_t0: true,
        cells: 280,
        sampling: kiln_fits::norm::Sampling::SliceAverages,
        drift_width_m: Some(0.01),
        held: fv::Held::NONE,
    };
    let times_s: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
    // D = 0.03 cm^2/s, u = -0.02 cm/s, t0 = 0.2 s, in SI
    let c = fv::predict(spec, &[3e-6, -2e-4, 0.2], 0.07, 0.0, 14, &times_s).unwrap();
    let p = Profiles {
        times_s,
        z_cm: slice_centres(7.0, 14),
        c,
    };
    let out = temp("heldout");
    let f = fit_profiles(&p, 7.0, &out, fv::Held::NONE, None).unwrap();
    let m = &f.model;
    let sel = m.selection.as_ref().unwrap();
    assert_eq!(sel.criterion, "held-out prediction");
    assert_eq!(sel.origins_s, vec![8.0, 10.0, 12.5, 15.0]);
    assert_eq!((sel.fitted_to_s, sel.predicted_to_s), (None, Some(20.0)));
    let rms = |n: CandidateName| m.heldout_score(n).unwrap();
    assert_eq!(
        m.selected,
        CandidateName::ConstantExchange,
        "{:?}",
        m.candidates
    );
    assert!(rms(CandidateName::ConstantExchange) < 0.2 * rms(CandidateName::Constant));
    let _ = std::fs::remove_dir_all(&out);
}
