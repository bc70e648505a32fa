//! Arrested mixing on the paper's scene (the issue on arrested mixing):
//! fitted on the first 20 s (5 revolutions) of `figures/paper_run/`, the
//! model kiln chooses by held-out prediction predicts the DEM's 20-50 s,
//! data it was not fitted to, to a slice RMS of 0.02 at every output time
//! and the mixing index at 50 s to 0.015, where constant D misses by up to
//! 0.07. Through the command line, as a user runs it.

use std::path::{Path, PathBuf};
use std::process::Command;

use kiln_pde::file::Profiles;

fn kiln() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kiln"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kiln-arrested-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str], dirs: &[&Path]) {
    let mut c = kiln();
    c.args(args);
    for d in dirs {
        c.arg(d);
    }
    let o = c.output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn mixing_index(c: &[f64]) -> f64 {
    let n = c.len() as f64;
    let m = c.iter().sum::<f64>() / n;
    let sd = (c.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n).sqrt();
    1.0 - sd / 0.5
}

/// (largest slice RMS over the DEM's times in (20, 50] s, |mixing index
/// of the model - the DEM's| at 50 s) of the prediction in `pred`.
fn misses(dem: &Profiles, pred: &Profiles) -> (f64, f64) {
    let mut worst: f64 = 0.0;
    let mut dm = f64::NAN;
    for (t, row) in pred.times_s.iter().zip(&pred.c) {
        let k = dem
            .times_s
            .iter()
            .position(|x| (x - t).abs() < 1e-9)
            .unwrap();
        let rms = (row
            .iter()
            .zip(&dem.c[k])
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            / row.len() as f64)
            .sqrt();
        worst = worst.max(rms);
        if (t - 50.0).abs() < 1e-9 {
            dm = (mixing_index(row) - mixing_index(&dem.c[k])).abs();
        }
    }
    (worst, dm)
}

#[test]
fn fitted_on_five_revolutions_the_chosen_model_predicts_the_next_thirty_seconds() {
    let dir = tmp("paper");
    let csv = Path::new(env!("CARGO_MANIFEST_DIR")).join("figures/paper_run/profiles.csv");
    let dem = Profiles::read(&csv).unwrap();
    let fit = dir.join("fit");
    run(
        &["fit", "--method", "fv", "--t0", "--window-s", "0,20"],
        &[&csv, Path::new("--out"), &fit],
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fit.join("model.json")).unwrap()).unwrap();
    assert_eq!(m["data_t_s"][1].as_f64(), Some(20.0));
    assert_eq!(
        m["selected"].as_str(),
        Some("constant+building-exchange"),
        "{}",
        m["candidates"]
    );
    let later: Vec<String> = (41..=100).map(|k| format!("{}", 0.5 * k as f64)).collect();
    let times = later.join(",");
    let mut worst = vec![];
    for candidate in ["constant+building-exchange", "constant"] {
        let out = dir.join(candidate);
        run(
            &["predict", "--candidate", candidate, "--times-s", &times],
            &[&fit.join("model.json"), Path::new("--out"), &out],
        );
        let pred = Profiles::read(&out.join("prediction.csv")).unwrap();
        assert_eq!(pred.times_s.len(), 60);
        worst.push(misses(&dem, &pred));
    }
    let (rms, dm) = worst[0];
    assert!(rms <= 0.02, "the chosen model misses 20-50 s by RMS {rms}");
    assert!(dm <= 0.015, "and the mixing index at 50 s by {dm}");
    // the test can fail: constant D, fitted on the same 20 s, misses
    let (rms_c, dm_c) = worst[1];
    assert!(rms_c > 0.05 && dm_c > 0.05, "constant D: {rms_c}, {dm_c}");
    // a prediction past the data says that the saturation is extrapolated
    let j: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("constant+building-exchange/predict.json")).unwrap(),
    )
    .unwrap();
    let building = m["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "constant+building-exchange")
        .expect("the candidate is in model.json");
    let tau_s = building["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "tau_s")
        .expect("tau_s is a parameter")["value"]
        .as_f64()
        .unwrap();
    let warned = j["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("not determined"));
    assert_eq!(
        warned,
        tau_s > 20.0,
        "tau = {tau_s} s against 20 s of data: {}",
        j["warnings"]
    );
    let _ = std::fs::remove_dir_all(&dir);
}
