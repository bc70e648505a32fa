//! End-to-end tests of the kiln command line: the contracts other tools rely
//! on, and clear errors (exit code 2, no panic) on bad input.
#![allow(clippy::needless_range_loop)]

use std::path::PathBuf;
use std::process::Command;

fn kiln() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kiln"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kiln-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn analytic_writes_exact_slice_averages() {
    let out = tmp("analytic").join("exact.csv");
    let st = kiln()
        .args([
            "analytic",
            "--d-cm2-s",
            "0.022",
            "--length-cm",
            "7",
            "--slices",
            "22",
            "--times",
            "1,10,50",
            "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    let p = kiln_pde::file::Profiles::read(&out).unwrap();
    assert_eq!(p.times_s, vec![1.0, 10.0, 50.0]);
    assert_eq!(p.z_cm.len(), 22);
    // symmetric about the interface: C(z) + C(-z) = 1, and the amount is L/2
    for row in &p.c {
        for k in 0..22 {
            assert!((row[k] + row[21 - k] - 1.0).abs() < 1e-13);
        }
        assert!((row.iter().sum::<f64>() * 7.0 / 22.0 - 3.5).abs() < 1e-12);
    }
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("t_s,z_cm,c\n"));
}

#[test]
fn pde_solve_matches_the_exact_solution() {
    let dir = tmp("solve");
    let paper = concat!(env!("CARGO_MANIFEST_DIR"), "/models/paper.toml");
    // the example model (TR-BDF2), and the same with the multistep schemes
    let text = std::fs::read_to_string(paper).unwrap();
    assert!(text.contains("scheme = \"tr-bdf2\""));
    let mut models = vec![std::path::PathBuf::from(paper)];
    for scheme in ["bdf", "ndf"] {
        let m = dir.join(format!("paper_{scheme}.toml"));
        let t = text.replace("scheme = \"tr-bdf2\"", &format!("scheme = \"{scheme}\""));
        std::fs::write(&m, t).unwrap();
        models.push(m);
    }
    for model in &models {
        let out = dir.join("p.csv");
        let st = kiln()
            .args(["pde", "solve"])
            .arg(model)
            .args(["--slices", "14", "--out"])
            .arg(&out)
            .status()
            .unwrap();
        assert!(st.success(), "{}", model.display());
        let p = kiln_pde::file::Profiles::read(&out).unwrap();
        assert_eq!(p.z_cm.len(), 14);
        let ex = kiln_pde::exact::StepSolution::paper(0.07, 2.2e-6).unwrap();
        for (k, &t) in p.times_s.iter().enumerate() {
            let e = ex.slice_averages(14, t, 1e-14).unwrap();
            for i in 0..14 {
                assert!(
                    (p.c[k][i] - e[i]).abs() < 2e-3,
                    "{}: t {t} slice {i}: {} vs {}",
                    model.display(),
                    p.c[k][i],
                    e[i]
                );
            }
        }
    }
    let st = kiln()
        .args([
            "pde",
            "solve",
            concat!(env!("CARGO_MANIFEST_DIR"), "/models/exchange.toml"),
            "--out",
        ])
        .arg(dir.join("x.csv"))
        .status()
        .unwrap();
    assert!(st.success());
}

#[test]
fn bad_input_exits_2_with_a_message_naming_the_field() {
    let dir = tmp("bad");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["analytic", "--d-cm2-s", "-0.022", "--times", "1"],
            "d_cm2_s",
        ),
        (
            vec![
                "analytic",
                "--d-cm2-s",
                "0.022",
                "--length-cm",
                "0",
                "--times",
                "1",
            ],
            "length_cm",
        ),
        (
            vec!["analytic", "--d-cm2-s", "0.022", "--times", "1,nan"],
            "times_s",
        ),
        (
            vec!["analytic", "--d-cm2-s", "0.022", "--times", "-1"],
            "times_s",
        ),
        (
            vec![
                "analytic",
                "--d-cm2-s",
                "0.022",
                "--slices",
                "0",
                "--times",
                "1",
            ],
            "slices",
        ),
        (
            vec!["analytic", "--d-cm2-s", "inf", "--times", "1"],
            "d_cm2_s",
        ),
    ];
    for (args, field) in cases {
        let o = kiln()
            .args(&args)
            .arg("--out")
            .arg(dir.join("x.csv"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(field), "{args:?}: `{err}` should name {field}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let base =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/models/paper.toml")).unwrap();
    for (from, to, field) in [
        ("d_cm2_s = 0.022", "d_cm2_s = -1.0", "d_cm2_s"),
        ("length_cm = 7.0", "length_cm = -7.0", "length_cm"),
        ("times_s = [1.0, 10.0, 50.0]", "times_s = []", "times_s"),
        ("cells = 200", "cells = 0", "cells"),
        ("kind = \"none\"", "kind = \"sideways\"", "drift.kind"),
        ("d_cm2_s = 0.022", "d_cm2_s = inf", "d_cm2_s"),
    ] {
        let m = dir.join("m.toml");
        std::fs::write(&m, base.replace(from, to)).unwrap();
        let o = kiln()
            .args(["pde", "solve"])
            .arg(&m)
            .arg("--out")
            .arg(dir.join("y.csv"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        assert!(err.contains(field), "`{err}` should name {field}");
    }
    let o = kiln()
        .args([
            "pde",
            "solve",
            "/nonexistent/model.toml",
            "--out",
            "/tmp/x.csv",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    // no measured steps: an error naming the flag (it printed 0
    // particle-steps/s and NaN % stage shares)
    let o = kiln()
        .args(["bench", "dem", "--steps", "0", "--settle-steps", "0"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--steps"), "{err}");
}

#[test]
fn demo_quick_writes_parsable_figures() {
    let dir = tmp("demo");
    let o = kiln()
        .args(["demo", "--quick", "--no-dem", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["fig_sigma.svg", "fig_profile.svg"] {
        let s = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(
            s.starts_with("<svg") && s.trim_end().ends_with("</svg>"),
            "{f}"
        );
        assert!(
            s.matches("<circle").count() > 10,
            "{f} should show the paper's points"
        );
    }
    let md = std::fs::read_to_string(dir.join("demo.md")).unwrap();
    assert!(md.contains("0.0557"), "{md}");
}

#[test]
fn pde_solve_starts_from_a_profile_file() {
    // Round trip: the exact profile at t = 5 s as the initial state, solved
    // for 45 s more, must match the exact profile at t = 50 s.
    let dir = tmp("file");
    let start = dir.join("start.csv");
    let st = kiln()
        .args([
            "analytic",
            "--d-cm2-s",
            "0.022",
            "--slices",
            "280",
            "--times",
            "5",
            "--out",
        ])
        .arg(&start)
        .status()
        .unwrap();
    assert!(st.success());
    let model = dir.join("m.toml");
    std::fs::write(
        &model,
        "length_cm = 7.0\ncells = 280\ntimes_s = [45.0]\nrtol = 1e-8\natol = 1e-10\n[diffusion]\nkind = \"constant\"\nd_cm2_s = 0.022\n[initial]\nkind = \"file\"\npath = \"start.csv\"\nt_s = 5.0\n",
    )
    .unwrap();
    let out = dir.join("p.csv");
    let o = kiln()
        .args(["pde", "solve"])
        .arg(&model)
        .arg("--slices")
        .arg("14")
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = kiln_pde::file::Profiles::read(&out).unwrap();
    let ex = kiln_pde::exact::StepSolution::paper(0.07, 2.2e-6)
        .unwrap()
        .slice_averages(14, 50.0, 1e-14)
        .unwrap();
    for i in 0..14 {
        assert!(
            (p.c[0][i] - ex[i]).abs() < 1e-3,
            "slice {i}: {} vs {}",
            p.c[0][i],
            ex[i]
        );
    }
    // a missing time in the file is an input error naming the key
    std::fs::write(
        &model,
        std::fs::read_to_string(&model)
            .unwrap()
            .replace("t_s = 5.0", "t_s = 7.0"),
    )
    .unwrap();
    let o = kiln()
        .args(["pde", "solve"])
        .arg(&model)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("initial.t_s"));
}

#[test]
fn the_papers_fig_sigma_implies_d_near_0_05() {
    // DEVELOPERS: the paper's Fig. sigma implies D of about 0.044 to 0.056 cm^2/s
    let dir = tmp("paper");
    let o = kiln()
        .args(["demo", "--quick", "--no-dem", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success());
    let md = std::fs::read_to_string(dir.join("demo.md")).unwrap();
    let line = md
        .lines()
        .find(|l| l.contains("read as ||A||^2/||A0||^2"))
        .expect("the fit line");
    let d: f64 = line
        .rsplit('|')
        .nth(1)
        .unwrap()
        .split("+-")
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert!((0.044..=0.056).contains(&d), "{line}");
}

/// Writes the exact slice averages for D at `times` (kiln analytic).
fn analytic(path: &std::path::Path, d_cm2_s: f64, slices: usize, times: &[f64]) {
    let t: Vec<String> = times.iter().map(|x| format!("{x}")).collect();
    let st = kiln()
        .args([
            "analytic",
            "--d-cm2-s",
            &d_cm2_s.to_string(),
            "--slices",
            &slices.to_string(),
            "--times",
            &t.join(","),
            "--out",
        ])
        .arg(path)
        .status()
        .unwrap();
    assert!(st.success());
}

/// Runs `kiln fit PATH ARGS --json` and returns its one JSON object.
fn fit_json(path: &std::path::Path, args: &[&str]) -> String {
    let o = kiln()
        .arg("fit")
        .arg(path)
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).to_string()
}

/// A number of a flat JSON object.
fn json_num(j: &str, key: &str) -> f64 {
    let i = j
        .find(&format!("\"{key}\":"))
        .unwrap_or_else(|| panic!("{key} missing in {j}"))
        + key.len()
        + 3;
    j[i..].split([',', '}']).next().unwrap().parse().unwrap()
}

/// `kiln fit ARGS` on `path` exits with `code`; returns stderr.
fn fit_fails(path: &std::path::Path, args: &[&str], code: i32) -> String {
    let o = kiln().arg("fit").arg(path).args(args).output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(code),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!e.contains("panicked"), "{e}");
    e
}

#[test]
fn fit_norm_recovers_d_and_names_bad_data() {
    let dir = tmp("fit");
    let data = dir.join("p.csv");
    let times: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
    analytic(&data, 0.03, 14, &times);
    let j = fit_json(&data, &["--method", "norm"]);
    assert!(
        (json_num(&j, "d_calibrated_cm2_s") - 0.03).abs() < 1e-6,
        "{j}"
    );
    assert!((json_num(&j, "d_cm2_s") - 0.03).abs() < 0.1 * 0.03, "{j}");
    let se = json_num(&j, "d_stderr_cm2_s");
    assert!(se > 0.0 && se.is_finite());
    assert!(json_num(&j, "d_as_stated_cm2_s") < 0.5 * json_num(&j, "d_cm2_s"));
    // an unknown method and degenerate data: clear errors, exit 2
    fit_fails(&data, &["--method", "lsq"], 2);
    let flat = dir.join("flat.csv");
    std::fs::write(&flat, "t_s,z_cm,c\n0,-1,0.5\n0,1,0.5\n1,-1,0.5\n1,1,0.5\n").unwrap();
    assert!(fit_fails(&flat, &[], 2).contains("constant"));
    let one = dir.join("one.csv");
    std::fs::write(&one, "t_s,z_cm,c\n0,-1,1\n0,1,0\n").unwrap();
    fit_fails(&one, &[], 2);
}

#[test]
fn fit_series_and_erf_recover_d_from_exact_data() {
    let dir = tmp("series");
    let data = dir.join("p.csv");
    let times: Vec<f64> = (0..=20).map(|k| k as f64).collect();
    analytic(&data, 0.04, 22, &times);
    let d = json_num(&fit_json(&data, &["--method", "series"]), "d_cm2_s");
    assert!((d / 0.04 - 1.0).abs() < 1e-6, "{d}");
    // the erf method: exact before the end caps are felt
    let d = json_num(&fit_json(&data, &["--method", "erf"]), "d_cm2_s");
    assert!((d / 0.04 - 1.0).abs() < 1e-3, "{d}");
}

#[test]
fn fit_fv_recovers_d_and_reports_model_choice() {
    let dir = tmp("fv");
    let data = dir.join("p.csv");
    let times: Vec<f64> = (0..=20).map(|k| k as f64).collect();
    analytic(&data, 0.03, 14, &times);
    let j = fit_json(&data, &["--method", "fv"]);
    assert!((json_num(&j, "d_cm2_s") / 0.03 - 1.0).abs() < 1e-3, "{j}");
    let j2 = fit_json(&data, &["--method", "fv", "--t0"]);
    assert!(json_num(&j2, "t0_s").abs() < 0.05, "{j2}");
    assert!(json_num(&j2, "t0_s_stderr").is_finite());
    assert!(j2.contains("\"aic\":") && j2.contains("\"bic\":") && j2.contains("corr_d_cm2_s_t0_s"));
    fit_fails(&data, &["--method", "fv", "--diffusion", "cubic"], 2);
    fit_fails(&data, &["--method", "fv", "--diffusion", "table9"], 2);
    let jt = fit_json(&data, &["--method", "fv", "--diffusion", "table3"]);
    assert!(
        (json_num(&jt, "d_node1_cm2_s") / 0.03 - 1.0).abs() < 1e-2,
        "{jt}"
    );
    let je = fit_json(&data, &["--method", "fv", "--diffusion", "exponential"]);
    assert!(json_num(&je, "beta").abs() < 0.05, "{je}");
    let jp = fit_json(&data, &["--method", "fv", "--diffusion", "power"]);
    assert!(
        (json_num(&jp, "d_cm2_s") / 0.03 - 1.0).abs() < 2e-2,
        "D(1/2) of the power law: {jp}"
    );
    let jg = fit_json(
        &data,
        &[
            "--method",
            "fv",
            "--drift",
            "exchange",
            "--drift-width-cm",
            "1",
        ],
    );
    assert!(json_num(&jg, "u_cm_s").abs() < 1e-3, "{jg}");
}

#[test]
fn a_lammps_dump_becomes_profiles_that_fit() {
    // Walkers with D = 2.2e-6 m^2/s, reflecting end caps at z = 0 and 0.07 m,
    // small (type 2) on the left half at t = 0; equal radii, so the volume
    // fraction obeys the paper's diffusion problem exactly (up to counting noise).
    let (d, l, n, snaps, dt_snap) = (2.2e-6f64, 0.07f64, 30000usize, 41usize, 0.5f64);
    let mut rng = kiln_fits::uncertainty::SplitMix64(42);
    let mut z: Vec<f64> = (0..n).map(|_| rng.uniform() * l).collect();
    let types: Vec<u32> = z.iter().map(|&x| if x < 0.5 * l { 2 } else { 1 }).collect();
    let mut text = String::new();
    for k in 0..snaps {
        text.push_str(&format!("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff ff\n-0.03 0.03\n-0.03 0.03\n0 0.07\nITEM: ATOMS id type radius x y z\n", k * 50_000));
        for i in 0..n {
            text.push_str(&format!("{} {} 0.001 0 0 {}\n", i + 1, types[i], z[i]));
        }
        for zi in z.iter_mut() {
            let mut x = *zi + (2.0 * d * dt_snap).sqrt() * rng.normal();
            while !(0.0..=l).contains(&x) {
                x = if x < 0.0 { -x } else { 2.0 * l - x };
            }
            *zi = x;
        }
    }
    let dir = tmp("dump");
    let dump = dir.join("run.dump");
    std::fs::write(&dump, text).unwrap();
    let (p, m) = (dir.join("p.csv"), dir.join("m.csv"));
    let o = kiln()
        .arg("dump")
        .arg(&dump)
        .args([
            "--dt-s",
            "1e-5",
            "--z-min",
            "0",
            "--length",
            "0.07",
            "--slices",
            "14",
            "--small-type",
            "2",
            "--out-profiles",
        ])
        .arg(&p)
        .arg("--out-micro")
        .arg(&m)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = fit_json(&p, &["--method", "series"]);
    let d_fit = json_num(&j, "d_cm2_s");
    assert!((d_fit / 0.022 - 1.0).abs() < 0.1, "{j}");
    // micro: D_m of all particles in the middle slices near 0.022 cm^2/s
    let micro = std::fs::read_to_string(&m).unwrap();
    let mids: Vec<f64> = micro
        .lines()
        .filter(|r| r.starts_with("all,"))
        .skip(4)
        .take(6)
        .map(|r| r.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    let mean = mids.iter().sum::<f64>() / mids.len() as f64;
    assert!((mean / 0.022 - 1.0).abs() < 0.15, "{micro}");
}

#[test]
fn dem_demo_writes_profiles_and_run_json() {
    let dir = tmp("dem-demo");
    let out = kiln()
        .args(["dem", "--demo", "--duration-s", "0.6", "--quiet", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let p = kiln_pde::file::Profiles::read(&dir.join("profiles.csv")).unwrap();
    assert_eq!(p.z_cm.len(), 14);
    assert_eq!(p.times_s, vec![0.0, 0.25, 0.5]);
    // The segregated start: the small particles left, the large right.
    assert!(p.c[0][0] > 0.9 && p.c[0][13] < 0.1, "{:?}", p.c[0]);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    for key in [
        "particle_steps_per_s",
        "wall_s",
        "particles",
        "scene_hash",
        "dt_s",
    ] {
        assert!(!j[key].is_null(), "run.json lacks {key}");
    }
    assert!(j["particle_steps_per_s"].as_f64().unwrap() > 0.0);
    for f in [
        "energy.csv",
        "angles_mean.csv",
        "tracks.dump",
        "section_000.csv",
        "snapshots.pvd",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let vtp = std::fs::read_dir(dir.join("snapshots")).unwrap().count();
    assert!(vtp >= 1);
    // The trajectories read as a LAMMPS dump.
    let text = std::fs::read_to_string(dir.join("tracks.dump")).unwrap();
    let snaps = kiln_fits::dump::parse(&text, "z").unwrap();
    assert_eq!(
        snaps[0].ids.len(),
        j["particles"].as_u64().unwrap() as usize
    );
}

#[test]
fn dem_bad_scenes_exit_2_naming_the_key() {
    let dir = tmp("dem-bad");
    let demo =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/demo.toml")).unwrap();
    for (old, new, key) in [
        ("radius_mm = 20.0", "radius_mm = 20.0\nradius = 3", "radius"),
        (
            "diameter_mm = 3.0",
            "diameter_mm = -3.0",
            "species[0].diameter_mm",
        ),
        ("radius_mm = 20.0", "radius_mm = 1.0", "drum.radius_mm"),
        (
            "duration_s = 4.0",
            "duration_s = 4.0\ndt_s = 0.01",
            "time.dt_s",
        ),
    ] {
        let scene = dir.join("bad.toml");
        std::fs::write(&scene, demo.replacen(old, new, 1)).unwrap();
        let out = kiln()
            .arg("dem")
            .arg(&scene)
            .arg("--out")
            .arg(dir.join("o"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{key}: {err}");
        assert!(err.contains(key), "{key}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let out = kiln()
        .args(["dem", "--out"])
        .arg(dir.join("o"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = kiln()
        .args(["dem", "--demo", "--duration-s", "-1", "--out"])
        .arg(dir.join("o"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--duration-s"), "{err}");
    let out = kiln()
        .args(["dem", "--demo", "--resume", "--out"])
        .arg(dir.join("nothing-here"))
        .output()
        .unwrap();
    // an input error that says what --resume needs (it was the OS's "No
    // such file or directory", printed twice)
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("no checkpoint to resume from"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // a missing file is named once with the OS's reason once (the Io
    // errors of kiln-pde and kiln-dem had the reason in their message and
    // as their source, and `{:#}` printed it twice)
    for args in [
        vec!["fit", "/nonexistent/profiles.csv"],
        vec!["dem", "/nonexistent/scene.toml", "--out", "/tmp/kiln-no"],
    ] {
        let out = kiln().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_ne!(out.status.code(), Some(0), "{args:?}");
        assert_eq!(
            err.matches("No such file or directory").count(),
            1,
            "{args:?}: {err}"
        );
    }
}

/// A reader that goes away before kiln writes (`kiln ... | head -c 10`)
/// ends kiln quietly, without a panic message (found with
/// `kiln bench dem --json | python3 ...` where python failed at once).
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_kiln_quietly() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let mut child = kiln()
        .args(["dem", "--demo", "--out", "unused", "--print-scene"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        out.status.success() || out.status.signal() == Some(libc::SIGPIPE),
        "{:?}",
        out.status
    );
}
