//! A user's own data, written by another program, through `kiln fit --out`
//! and `kiln predict`; the diagnostics `kiln fit` reports unasked; the bad
//! inputs of the new options.

use std::path::{Path, PathBuf};
use std::process::Command;

fn kiln() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kiln"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kiln-own-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A field as another program writes it: erf profiles of D = 0.03 cm^2/s
/// at 14 slice centres of a 7 cm drum, every 0.5 s to 20 s, six decimals,
/// rows in slice-major order.
fn foreign_csv(dir: &std::path::Path) -> PathBuf {
    foreign_csv_from(dir, "mine.csv", 0.0, 20.0)
}

/// [`foreign_csv`] with the step at `z_step_cm`, to `t_end_s`.
fn foreign_csv_from(dir: &std::path::Path, name: &str, z_step_cm: f64, t_end_s: f64) -> PathBuf {
    let erfc = |x: f64| {
        // Abramowitz & Stegun 7.1.26 (|error| < 1.5e-7): another program's erf
        let t = 1.0 / (1.0 + 0.3275911 * x.abs());
        let y = t
            * (0.254829592
                + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))))
            * (-x * x).exp();
        if x >= 0.0 {
            y
        } else {
            2.0 - y
        }
    };
    let mut s = String::from("t_s,z_cm,c\n");
    for k in 0..14 {
        let z = -3.25 + 0.5 * k as f64;
        for i in 0..=(2.0 * t_end_s).round() as usize {
            let t = 0.5 * i as f64;
            let c = if t == 0.0 {
                if z < z_step_cm {
                    1.0
                } else {
                    0.0
                }
            } else {
                0.5 * erfc((z - z_step_cm) / (2.0 * (0.03 * t).sqrt()))
            };
            s.push_str(&format!("{t:.6},{z:.6},{c:.6}\n"));
        }
    }
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

/// `kiln fit CSV FLAGS --out OUT`, which must succeed: its report.
fn fit_out(csv: &std::path::Path, flags: &[&str], out: &std::path::Path) -> String {
    let o = kiln()
        .arg("fit")
        .arg(csv)
        .args(flags)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn a_foreign_csv_goes_through_fit_out_and_predict() {
    let dir = tmp("foreign");
    let csv = foreign_csv(&dir);
    let fit = dir.join("fit");
    let text = fit_out(&csv, &["--method", "series"], &fit);
    // the diagnostics come unasked: normal growth, no window dependence
    assert!(text.contains("growth sigma^2 ~ t^alpha"), "{text}");
    assert!(text.contains("does not depend on the window"), "{text}");
    for f in [
        "model.json",
        "index.html",
        "conc_t.svg",
        "profile.svg",
        "sigma.svg",
    ] {
        assert!(fit.join(f).exists(), "{f}");
    }
    // regression: a user's profiles were titled "DEM" in the figures
    for f in ["index.html", "conc_t.svg", "profile.svg", "sigma.svg"] {
        let s = std::fs::read_to_string(fit.join(f)).unwrap();
        assert!(!s.contains("DEM"), "{f} names the user's data DEM");
        assert!(s.contains("data"), "{f} does not name the data");
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fit.join("model.json")).unwrap()).unwrap();
    let d = m["d_cm2_s"]["value"].as_f64().unwrap();
    // the erf profiles on a 7 cm drum: the end caps are barely felt by 20 s
    assert!((d / 0.03 - 1.0).abs() < 0.05, "{d}");
    assert_eq!(m["candidates"].as_array().unwrap().len(), 6);
    let pred = dir.join("pred");
    let o = kiln()
        .arg("predict")
        .arg(fit.join("model.json"))
        .args(["--until", "600", "--out"])
        .arg(&pred)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = std::fs::read_to_string(pred.join("prediction.csv")).unwrap();
    assert!(p.starts_with("t_s,z_cm,c\n") && p.lines().count() > 14 * 61);
    // at exactly the data's times: the slice averages there, close to the
    // data the model was fitted to
    let at = dir.join("pred_at");
    let o = kiln()
        .arg("predict")
        .arg(fit.join("model.json"))
        .args(["--times-s", "5,10,20", "--out"])
        .arg(&at)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let data = kiln_pde::file::Profiles::read(&csv).unwrap();
    let pred = kiln_pde::file::Profiles::read(&at.join("prediction.csv")).unwrap();
    assert_eq!(pred.times_s, [5.0, 10.0, 20.0]);
    assert_eq!(pred.z_cm.len(), 14);
    for (t, row) in pred.times_s.iter().zip(&pred.c) {
        let k = data.times_s.iter().position(|x| x == t).unwrap();
        let rms = (row
            .iter()
            .zip(&data.c[k])
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            / 14.0)
            .sqrt();
        assert!(rms < 0.005, "t = {t} s: RMS {rms}");
    }
    // every 2.5 s to 10 s: 0, 2.5, 5, 7.5, 10
    let every = dir.join("pred_every");
    let o = kiln()
        .arg("predict")
        .arg(fit.join("model.json"))
        .args(["--every-s", "2.5", "--until", "10", "--out"])
        .arg(&every)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let pred = kiln_pde::file::Profiles::read(&every.join("prediction.csv")).unwrap();
    assert_eq!(pred.times_s, [0.0, 2.5, 5.0, 7.5, 10.0]);
    // and with another candidate
    let o = kiln()
        .arg("predict")
        .arg(fit.join("model.json"))
        .args(["--candidate", "linear", "--until", "100", "--out"])
        .arg(dir.join("pred_linear"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // --level: the time to another mixing index, earlier for a lower one
    let t_mixed = |level: &str| {
        let out = dir.join(format!("pred_level_{level}"));
        let o = kiln()
            .arg("predict")
            .arg(fit.join("model.json"))
            .args(["--until", "1e4", "--level", level, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stdout = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(
            stdout.contains(&format!("mixing index {level}:")),
            "{stdout}"
        );
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("predict.json")).unwrap())
                .unwrap();
        assert_eq!(j["mixing_level"].as_f64(), level.parse().ok());
        j["t_mixed_s"].as_f64().unwrap()
    };
    let (t50, t95) = (t_mixed("0.5"), t_mixed("0.95"));
    assert!(t50 < 0.5 * t95, "{t50} s against {t95} s");
    // --against the data it was fitted to: every time is marked fitted and
    // the words say that nothing is held out
    let judged = dir.join("pred_against");
    let o = kiln()
        .arg("predict")
        .arg(fit.join("model.json"))
        .arg("--against")
        .arg(&csv)
        .arg("--out")
        .arg(&judged)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("nothing is held out"));
    let table = std::fs::read_to_string(judged.join("against.csv")).unwrap();
    assert_eq!(table.lines().count(), 42);
    assert!(table
        .lines()
        .skip(1)
        .all(|l| l.split(',').nth(1) == Some("true")));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `kiln predict MODEL ARGS --out OUT` exits with 2, names `needle` and
/// leaves no OUT behind.
fn predict_refuses(model: &Path, args: &[String], needle: &str, out: &Path) {
    let o = kiln()
        .arg("predict")
        .arg(model)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(!out.exists(), "{args:?} left {}", out.display());
}

#[test]
fn the_new_options_refuse_bad_values_with_exit_2() {
    let dir = tmp("bad");
    let csv = foreign_csv(&dir);
    for (args, needle) in [
        (
            vec!["--method", "series", "--window-s", "5,1"],
            "--window-s",
        ),
        (
            vec!["--method", "series", "--window-s", "100,200"],
            "--window-s",
        ),
        (vec!["--omega-rpm", "0"], "--omega-rpm"),
        (vec!["--omega-rpm", "nan"], "--omega-rpm"),
        (vec!["--method", "lsq"], "--method"),
        (
            vec!["--method", "fv", "--diffusion", "cubic"],
            "--diffusion",
        ),
        (vec!["--sampling", "points"], "--sampling"),
    ] {
        let o = kiln().arg("fit").arg(&csv).args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    // --candidate names its choices
    let o = kiln()
        .args(["predict", "nothing.json", "--candidate", "cubic", "--out"])
        .arg(dir.join("p"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("constant+exchange"));
    // the prediction's times: named, exit 2, nothing written
    for (args, needle) in [
        (vec!["--times-s", "5,3"], "--times-s"),
        (vec!["--times-s", "5,nan"], "--times-s"),
        (vec!["--times-s", "-1,3"], "--times-s"),
        (vec!["--times-s", "0"], "--times-s"),
        (vec!["--every-s", "0"], "--every-s"),
        (vec!["--every-s", "1e-9", "--until", "10"], "--every-s"),
        (vec!["--times-s", "5", "--until", "7"], "--until"),
        (vec!["--level", "1"], "--level"),
        (vec!["--level", "0"], "--level"),
        (vec!["--level", "-0.5"], "--level"),
        (vec!["--level", "95"], "--level"),
        (vec!["--level", "nan"], "--level"),
    ] {
        let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
        predict_refuses(&csv, &args, needle, &dir.join("times"));
    }
    // --against: the data must lie on the model's slices, the file must be
    // there, and it sets the times itself
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/figures/paper_run/model.json");
    let seven = dir.join("seven.csv");
    let mut text = String::from("t_s,z_cm,c\n");
    for k in 0..7 {
        text.push_str(&format!(
            "0,{},{}\n5,{},0.5\n",
            -3.0 + k as f64,
            (k < 3) as u8,
            -3.0 + k as f64
        ));
    }
    std::fs::write(&seven, text).unwrap();
    for (args, needle) in [
        (
            vec!["--against".into(), seven.display().to_string()],
            "7 slices",
        ),
        (
            vec!["--against".into(), "no/such.csv".into()],
            "no/such.csv",
        ),
        (
            vec![
                "--against".into(),
                csv.display().to_string(),
                "--until".into(),
                "9".into(),
            ],
            "--until",
        ),
    ] {
        predict_refuses(Path::new(model), &args, needle, &dir.join("against"));
    }
    // a sweep's --prepare takes no shard
    let o = kiln()
        .args([
            "sweep",
            "x.toml",
            "--out",
            "o",
            "--prepare",
            "--shard",
            "0/2",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `kiln predict FIT/model.json --candidate constant+building-exchange` at
/// 10, 20 and 40 s into DIR/pred, which must succeed: its folder.
fn predict_building(fit: &Path, dir: &Path) -> PathBuf {
    let pred = dir.join("pred");
    let o = kiln()
        .arg("predict")
        .arg(fit.join("model.json"))
        .args([
            "--candidate",
            "constant+building-exchange",
            "--times-s",
            "10,20,40",
            "--out",
        ])
        .arg(&pred)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    pred
}

/// The building counter-flux candidate of FIT/model.json.
fn building_candidate(fit: &Path) -> serde_json::Value {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fit.join("model.json")).unwrap()).unwrap();
    m["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "constant+building-exchange")
        .unwrap()
        .clone()
}

/// `--hold`: a reference run's counter-flux borrowed for a user's own
/// data: `kiln fit --out` holds it in the candidate that has it, the file
/// says so, and `kiln predict --candidate` runs it with the held values.
#[test]
fn a_held_counter_flux_goes_through_fit_out_and_predict() {
    let dir = tmp("hold");
    let csv = foreign_csv(&dir);
    let fit = dir.join("fit");
    fit_out(
        &csv,
        &["--method", "series", "--hold", "tau_s=5,u_inf_cm_s=-0.01"],
        &fit,
    );
    let b = building_candidate(&fit);
    let p = |name: &str| {
        b["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .find(|q| q["name"] == name)
            .unwrap()
            .clone()
    };
    assert_eq!(p("tau_s")["value"], 5.0);
    assert_eq!(p("tau_s")["held"], true);
    assert_eq!(p("u_inf_cm_s")["value"], -0.01);
    assert_eq!(p("u_inf_cm_s")["held"], true);
    assert!(p("d_cm2_s").get("held").is_none());
    assert!(p("d_cm2_s")["stderr"].as_f64().unwrap() > 0.0);
    let pred = predict_building(&fit, &dir);
    // the pages say what was held
    let page = std::fs::read_to_string(pred.join("index.html")).unwrap();
    assert!(page.contains("(held)"), "{page}");
    let page = std::fs::read_to_string(fit.join("index.html")).unwrap();
    assert!(
        page.contains("held u_inf_cm_s = -0.0100, tau_s = 5.0000"),
        "{page}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--hold-from`: reference runs' values, their means held and each row
/// held in turn by the bootstrap, so that `kiln predict --candidate`'s
/// interval carries their scatter.
#[test]
fn reference_runs_held_in_turn_give_the_interval() {
    let dir = tmp("holdfrom");
    let csv = foreign_csv(&dir);
    let refs = dir.join("refs.csv");
    std::fs::write(&refs, "tau_s,u_inf_cm_s\n4,-0.008\n5,-0.010\n6,-0.012\n").unwrap();
    let fit = dir.join("fit");
    fit_out(
        &csv,
        &["--method", "series", "--hold-from", refs.to_str().unwrap()],
        &fit,
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fit.join("model.json")).unwrap()).unwrap();
    assert_eq!(m["held_references"]["rows"].as_array().unwrap().len(), 3);
    let b = &building_candidate(&fit);
    let names: Vec<&str> = b["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| q["name"].as_str().unwrap())
        .collect();
    let tau = names.iter().position(|n| *n == "tau_s").unwrap();
    assert_eq!(b["parameters"][tau]["value"], 5.0);
    assert_eq!(b["parameters"][tau]["held"], true);
    // the bootstrap held each reference run's tau in turn
    let mut taus: Vec<f64> = b["bootstrap_values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v[tau].as_f64().unwrap())
        .collect();
    assert!(taus.len() >= 8, "{taus:?}");
    taus.sort_by(f64::total_cmp);
    taus.dedup();
    assert_eq!(taus, [4.0, 5.0, 6.0]);
    // and model.json says which, for the interval for a new run
    let rows = b["bootstrap_rows"].as_array().unwrap();
    assert_eq!(rows.len(), b["bootstrap_values"].as_array().unwrap().len());
    for (v, r) in b["bootstrap_values"].as_array().unwrap().iter().zip(rows) {
        let r = r.as_u64().unwrap() as usize;
        assert_eq!(v[tau].as_f64().unwrap(), [4.0, 5.0, 6.0][r]);
    }
    let pred = predict_building(&fit, &dir);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(pred.join("predict.json")).unwrap()).unwrap();
    assert!(!j["bootstrap_interval"].is_null(), "{j}");
    let page = std::fs::read_to_string(pred.join("index.html")).unwrap();
    assert!(
        page.contains("each holding one of 3 reference runs' values, for a new run"),
        "{page}"
    );
    // refused: without --out, a missing file, a parameter both held and
    // in the file; nothing left behind
    let out = dir.join("refused");
    for (args, needle) in [
        (
            vec!["--hold-from".to_string(), refs.display().to_string()],
            "--hold-from applies",
        ),
        (
            vec![
                "--hold-from".into(),
                "no/such.csv".into(),
                "--out".into(),
                out.display().to_string(),
            ],
            "no/such.csv",
        ),
        (
            vec![
                "--hold-from".into(),
                refs.display().to_string(),
                "--hold".into(),
                "tau_s=5".into(),
                "--out".into(),
                out.display().to_string(),
            ],
            "`tau_s` is both held and in the reference runs",
        ),
    ] {
        let o = kiln().arg("fit").arg(&csv).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
        assert!(!out.exists(), "{args:?} left {out:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--hold-from` with the counter-flux in proportion to D (the reference
/// runs' u_inf/D, an inverse Péclet length): u_inf follows the fitted D,
/// model.json keeps the ratio, the bootstrap holds each run's ratio in
/// turn, and the prediction runs.
#[test]
fn a_counter_flux_held_in_proportion_to_d_goes_through_fit_out_and_predict() {
    let dir = tmp("holdperd");
    let csv = foreign_csv(&dir);
    let refs = dir.join("refs.csv");
    std::fs::write(&refs, "tau_s,u_inf_per_d_per_cm\n4,-0.3\n5,-0.4\n6,-0.5\n").unwrap();
    let fit = dir.join("fit");
    fit_out(
        &csv,
        &["--method", "series", "--hold-from", refs.to_str().unwrap()],
        &fit,
    );
    let b = building_candidate(&fit);
    let params = b["parameters"].as_array().unwrap();
    let at = |name: &str| params.iter().position(|q| q["name"] == name).unwrap();
    let (d, u) = (&params[at("d_cm2_s")], &params[at("u_inf_cm_s")]);
    assert_eq!(u["held"], true);
    let r = u["per_d_per_cm"].as_f64().unwrap();
    assert!((r + 0.4).abs() < 1e-12, "the mean ratio: {r}");
    let (dv, uv) = (d["value"].as_f64().unwrap(), u["value"].as_f64().unwrap());
    assert!((uv - r * dv).abs() < 1e-12, "u_inf {uv} = {r} x D {dv}");
    assert!(u["stderr"].as_f64().unwrap() > 0.0, "{u}");
    // each bootstrap refit holds one run's ratio
    let mut ratios: Vec<f64> = b["bootstrap_values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v[at("u_inf_cm_s")].as_f64().unwrap() / v[at("d_cm2_s")].as_f64().unwrap())
        .map(|x| (x * 1e6).round() / 1e6)
        .collect();
    assert!(ratios.len() >= 8, "{ratios:?}");
    ratios.sort_by(f64::total_cmp);
    ratios.dedup();
    assert_eq!(ratios, [-0.5, -0.4, -0.3]);
    let pred = predict_building(&fit, &dir);
    let page = std::fs::read_to_string(pred.join("index.html")).unwrap();
    assert!(page.contains("(held at -0.400 D per cm)"), "{page}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad `--hold` values: named with what is allowed, exit 2, no output.
#[test]
fn hold_refuses_bad_values_with_exit_2() {
    let dir = tmp("badhold");
    let csv = foreign_csv(&dir);
    let fv = ["--method", "fv", "--t0"];
    let building = ["--method", "fv", "--t0", "--drift", "building-exchange"];
    for (base, hold, needle) in [
        (&fv[..], "tau=21", "allowed d_cm2_s"),
        (&fv[..], "tau_s", "NAME=VALUE"),
        (&fv[..], "tau_s=abc", "not a number"),
        (
            &building[..],
            "tau_s=-1",
            "`tau_s` = -1: allowed a finite number > 0",
        ),
        (&building[..], "tau_s=1,tau_s=2", "held twice"),
        (&building[..], "tau_per_d_per_cm=2", "u_inf_per_d_per_cm"),
        (
            &fv[..],
            "u_per_d_per_cm=-2",
            "allowed one of this model's parameters (d_cm2_s, t0_s)",
        ),
        (
            &[
                "--method",
                "fv",
                "--t0",
                "--diffusion",
                "linear",
                "--drift",
                "exchange",
            ][..],
            "u_per_d_per_cm=-2",
            "allowed in a model with a constant D",
        ),
        (
            &fv[..],
            "tau_s=21",
            "allowed one of this model's parameters (d_cm2_s, t0_s)",
        ),
        (
            &["--method", "series"][..],
            "tau_s=21",
            "--hold applies to --method fv",
        ),
    ] {
        let o = kiln()
            .arg("fit")
            .arg(&csv)
            .args(base)
            .args(["--hold", hold])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{hold}: {err}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{hold}: {err}"
        );
    }
    // with --out: a parameter no candidate has, and nothing written
    let out = dir.join("fit");
    let o = kiln()
        .arg("fit")
        .arg(&csv)
        .args(["--method", "series", "--hold", "beta=1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("held `beta`: allowed a parameter of the candidates"),
        "{err}"
    );
    assert!(!out.exists(), "{out:?} left behind");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_series_window_fits_only_its_profiles() {
    let dir = tmp("window");
    let csv = foreign_csv(&dir);
    let d = |w: &str| {
        let o = kiln()
            .arg("fit")
            .arg(&csv)
            // the field holds point values at the slice centres
            .args([
                "--method",
                "series",
                "--sampling",
                "point-values",
                "--json",
                "--window-s",
                w,
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(
            j["growth"].is_array() && j["window_stability"].is_object(),
            "{j}"
        );
        (
            j["d_cm2_s"].as_f64().unwrap(),
            j["points"].as_u64().unwrap(),
        )
    };
    let (d_all, n_all) = d("0,20");
    let (d_early, n_early) = d("0,5");
    assert_eq!(n_all, 14 * 41);
    assert_eq!(n_early, 14 * 11);
    assert!((d_all / 0.03 - 1.0).abs() < 0.01, "{d_all}");
    assert!((d_early / 0.03 - 1.0).abs() < 0.01, "{d_early}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Regression (`kiln fit --window-s 0,10 --out DIR` with the default norm
/// method fitted the reduced model to every profile): the reduced model of
/// `--out` is fitted to the window's profiles whatever the method.
#[test]
fn out_fits_the_window_with_every_method() {
    let dir = tmp("out_window");
    let csv = foreign_csv(&dir);
    for method in ["norm", "series"] {
        let out = dir.join(method);
        let o = kiln()
            .arg("fit")
            .arg(&csv)
            .args(["--method", method, "--window-s", "0,10", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap())
                .unwrap();
        assert_eq!(m["data_t_s"][1].as_f64(), Some(10.0), "{method}");
        assert_eq!(m["data_profiles"].as_u64(), Some(21), "{method}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Regression: a field with the species on the right (z mirrored) was
/// fitted to kiln's step with the species on the left without a word
/// (`kiln fit` gave D = inf). Now: exit 2, the cause and the fix named,
/// nothing written. (A step off the middle is placed by the first
/// profile's mass: `a_step_off_the_middle_goes_through_fit_predict_and_against`.)
#[test]
fn a_mirrored_step_is_refused_and_named() {
    let dir = tmp("layout");
    let mine = std::fs::read_to_string(foreign_csv(&dir)).unwrap();
    let rewrite = |name: &str, f: &dyn Fn(f64, f64, f64) -> (f64, f64)| {
        let mut s = String::from("t_s,z_cm,c\n");
        for line in mine.lines().skip(1) {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            let (z, c) = f(v[0], v[1], v[2]);
            s.push_str(&format!("{},{z:.6},{c:.6}\n", v[0]));
        }
        let p = dir.join(name);
        std::fs::write(&p, s).unwrap();
        p
    };
    let mirrored = rewrite("mirrored.csv", &|_, z, c| (-z, c));
    let other = rewrite("other_species.csv", &|_, z, c| (z, 1.0 - c));
    for (p, needle) in [(&mirrored, "on the right"), (&other, "on the right")] {
        let out = dir.join("fit");
        let o = kiln()
            .arg("fit")
            .arg(p)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{p:?}: {e}");
        assert!(e.contains(needle) && !e.contains("panicked"), "{p:?}: {e}");
        assert!(!out.exists(), "{p:?}: {out:?} left behind");
    }
}

/// Regression: data whose step lies off the middle (the species fills 5 of
/// 14 slices, 36 % of the drum, as another program wrote it) were refused,
/// and before that fitted to a step at the middle (D = 0.0089 with t0 = -17
/// s for a field of 0.03). The first profile's mass places the step; the
/// default method is then the series (the paper's norm needs the middle),
/// and fit --out, predict and --against take the step from model.json.
#[test]
fn a_step_off_the_middle_goes_through_fit_predict_and_against() {
    let dir = tmp("off_centre");
    // to 10 s: the step 2.5 cm from the nearer end cap, barely felt
    let csv = foreign_csv_from(&dir, "off_centre.csv", -1.0, 10.0);
    let fit = dir.join("fit");
    let text = fit_out(&csv, &["--sampling", "point-values"], &fit);
    assert!(
        text.contains("fills 35.7 % of the drum") && text.contains("z_cm = -1.000"),
        "{text}"
    );
    assert!(text.contains("series method"), "{text}");
    assert!(!fit.join("sigma.svg").exists());
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fit.join("model.json")).unwrap()).unwrap();
    assert!(
        (m["interface_cm"].as_f64().unwrap() + 1.0).abs() < 1e-12,
        "{}",
        m["interface_cm"]
    );
    // model.json's constant D is the FV fit's of slice averages to point values:
    // a few per cent
    let d = m["d_cm2_s"]["value"].as_f64().unwrap();
    assert!((d / 0.03 - 1.0).abs() < 0.05, "{d}");
    let judged = dir.join("judged");
    let o = kiln()
        .arg("predict")
        .arg(fit.join("model.json"))
        .args(["--candidate", "constant", "--against"])
        .arg(&csv)
        .arg("--out")
        .arg(&judged)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(judged.join("predict.json")).unwrap())
            .unwrap();
    // the prediction from the step at -1 cm follows the data; from the
    // middle it would miss by the width of two slices
    let rows = kiln_pde::file::Profiles::read(&judged.join("prediction.csv")).unwrap();
    let data = kiln_pde::file::Profiles::read(&csv).unwrap();
    let k = rows.times_s.iter().position(|&t| t == 10.0).unwrap();
    let rms = (rows.c[k]
        .iter()
        .zip(&data.c[20])
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        / 14.0)
        .sqrt();
    assert!(rms < 0.02, "RMS at 10 s {rms}: {}", j["against"]);
    // mixing: 1 - std(C)/std(C(0)) about the fill's own std, sqrt(f (1 - f))
    let first = &rows.c[0];
    let mean = first.iter().sum::<f64>() / 14.0;
    assert!((mean - 5.0 / 14.0).abs() < 1e-9, "{mean}");
    let mix0 = j["times"][0]["mixing_index"].as_f64().unwrap();
    assert!(mix0.abs() < 1e-9, "mixing index at t = 0: {mix0}");
    let _ = std::fs::remove_dir_all(&dir);
}
