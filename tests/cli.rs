//! End-to-end tests of the kiln command line: the contracts other tools rely
//! on, and clear errors (exit code 2, no panic) on bad input.
#![allow(clippy::needless_range_loop)]

use std::path::PathBuf;
use std::process::Command;

#[path = "common/svg_check.rs"]
mod svg_check;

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
    // issue 22: no legend over data, no legend entry without data, no identifier
    svg_check::assert_figures_read_well(&dir);
    let md = std::fs::read_to_string(dir.join("demo.md")).unwrap();
    assert!(md.contains("0.0557"), "{md}");
    // issue 22: the index links its sub-pages, and every link resolves
    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let hrefs: Vec<&str> = index
        .split("href=\"")
        .skip(1)
        .map(|h| h.split('"').next().unwrap())
        .collect();
    assert!(hrefs.contains(&"demo.md"), "{hrefs:?}");
    for h in hrefs {
        assert!(
            dir.join(h).exists(),
            "index.html links {h}, which is not there"
        );
    }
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
fn fit_reports_residuals_correlated_in_time_and_warns_of_its_jacobian_errors() {
    // a DEM run's profiles share their fluctuations over seconds (the
    // label-only control: lag-1 autocorrelation 0.8 at 0.5 s); the Jacobian
    // errors, which assume independent profiles, must not pass silently
    let dir = tmp("corr");
    let exact = dir.join("exact.csv");
    let times: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
    analytic(&exact, 0.03, 14, &times);
    let p = kiln_pde::file::Profiles::read(&exact).unwrap();
    let mut rng = kiln_fits::uncertainty::SplitMix64(7);
    for (phi, name) in [(0.0, "white.csv"), (0.8, "ar1.csv")] {
        let mut q = p.clone();
        let mut e = vec![0.0; 14];
        for (k, row) in q.c.iter_mut().enumerate() {
            for (c, e) in row.iter_mut().zip(&mut e) {
                // AR(1) in time with a stationary standard deviation of 0.01
                let n = 0.01 * rng.normal();
                *e = if k == 1 {
                    n
                } else {
                    phi * *e + (1.0f64 - phi * phi).sqrt() * n
                };
                if k > 0 {
                    *c += *e;
                }
            }
        }
        let path = dir.join(name);
        q.write(&path).unwrap();
        let j = fit_json(&path, &["--method", "series"]);
        let measured = json_num(&j, "lag1_autocorrelation");
        assert!((measured - phi).abs() < 0.12, "{name}: {measured} {j}");
        assert!((json_num(&j, "profile_spacing_s") - 0.5).abs() < 1e-12);
        let o = kiln()
            .arg("fit")
            .arg(&path)
            .args(["--method", "series"])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&o.stdout);
        assert_eq!(
            text.contains("warning: the residuals are correlated in time"),
            phi > 0.0,
            "{name}: {text}"
        );
        // with a bootstrap the error is measured, and the warning goes
        let o = kiln()
            .arg("fit")
            .arg(&path)
            .args(["--method", "series", "--bootstrap", "20"])
            .output()
            .unwrap();
        assert!(!String::from_utf8_lossy(&o.stdout).contains("warning: the residuals"));
    }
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
    // and in the end slices, which the caps reflect over these 20 s: the
    // default (confined) keeps D, the paper's line gives under 60 % of it
    let ends = |text: &str| -> Vec<f64> {
        let all: Vec<f64> = text
            .lines()
            .filter(|r| r.starts_with("all,"))
            .map(|r| r.split(',').nth(3).unwrap().parse().unwrap())
            .collect();
        vec![all[0], all[13]]
    };
    for e in ends(&micro) {
        assert!((e / 0.022 - 1.0).abs() < 0.15, "end slice {e}: {micro}");
    }
    // `kiln dump` of this dump with `--micro-method METHOD`
    let dump_with = |method: &str, out: &str, micro: Option<&std::path::Path>| {
        let mut c = kiln();
        c.arg("dump").arg(&dump).args([
            "--dt-s",
            "1e-5",
            "--z-min",
            "0",
            "--length",
            "0.07",
            "--small-type",
            "2",
            "--micro-method",
            method,
            "--out-profiles",
        ]);
        c.arg(dir.join(out));
        if let Some(m) = micro {
            c.arg("--out-micro").arg(m);
        }
        c.output().unwrap()
    };
    let line = dir.join("m_line.csv");
    let o = dump_with("line", "p_line.csv", Some(&line));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let line_text = std::fs::read_to_string(&line).unwrap();
    for e in ends(&line_text) {
        assert!(e < 0.6 * 0.022, "end slice {e}: {line_text}");
    }
    // a method that does not exist: exit 2, naming the flag and the choices
    let o = dump_with("median", "p_bad.csv", None);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--micro-method") && err.contains("confined"),
        "{err}"
    );
    assert!(!dir.join("p_bad.csv").exists());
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

#[test]
fn predict_t95_does_not_depend_on_until() {
    // issue 21, item 2: t95 was read off the output grid (59 s with
    // --until 100, 78,833 s with 1e9)
    let dir = tmp("t95");
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/figures/paper_run/model.json");
    let t95 = |until: &str| {
        let out = dir.join(until);
        let o = kiln()
            .args([
                "predict",
                model,
                "--candidate",
                "constant",
                "--until",
                until,
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("predict.json")).unwrap())
                .unwrap();
        {
            assert_eq!(j["mixing_level"].as_f64(), Some(0.95));
            j["t_mixed_s"].as_f64().unwrap()
        }
    };
    let t = t95("2000");
    assert!(t > 500.0 && t < 2000.0, "{t}");
    // the spread from D's error: for the constant model t95 - t0 scales as
    // 1/D exactly, so each end is the central time scaled by its factor
    let j: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("2000").join("predict.json")).unwrap(),
    )
    .unwrap();
    let m = &j["model"];
    let (d, se, t0) = (
        m["d_cm2_s"]["value"].as_f64().unwrap(),
        m["d_cm2_s"]["bootstrap_stderr"].as_f64().unwrap(),
        m["t0_s"]["value"].as_f64().unwrap(),
    );
    let spread = &j["t_mixed_spread_s"];
    let (lo, hi) = (spread[0].as_f64().unwrap(), spread[1].as_f64().unwrap());
    let f = 1.96 * se / d;
    assert!(lo < t && t < hi, "{lo} {t} {hi}");
    assert!(
        ((lo - t0) * (1.0 + f) / (t - t0) - 1.0).abs() < 1e-6,
        "{lo} {t} {f}"
    );
    assert!(
        ((hi - t0) * (1.0 - f) / (t - t0) - 1.0).abs() < 1e-6,
        "{hi} {t} {f}"
    );
    for until in ["1e4", "1e6", "1e9", "1e18"] {
        let u = t95(until);
        assert!(
            (u - t).abs() < 1e-6 * t,
            "--until {until}: {u} s against {t} s"
        );
    }
}

#[test]
fn fit_refuses_flags_it_would_ignore_and_echoes_the_data() {
    // issue 21, item 6: fv-only flags with the default method were ignored;
    // z in mm gave D 100 times too large without a word
    let dir = tmp("fitflags");
    let data = dir.join("p.csv");
    let times: Vec<f64> = (0..=20).map(|k| 0.5 * k as f64).collect();
    analytic(&data, 0.03, 14, &times);
    for args in [
        &["--diffusion", "linear"][..],
        &["--t0"],
        &["--drift", "exchange"],
        &["--method", "series", "--t-cut-s", "3"],
        &["--block", "3"],
    ] {
        let e = fit_fails(&data, args, 2);
        assert!(
            e.contains("only") || e.contains("--bootstrap"),
            "{args:?}: {e}"
        );
    }
    // the same data with z in mm under a z_mm header: the same D
    let text = std::fs::read_to_string(&data).unwrap();
    let mut mm = String::from("t_s,z_mm,c\n");
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let z: f64 = f[1].parse().unwrap();
        mm.push_str(&format!("{},{},{}\n", f[0], z * 10.0, f[2]));
    }
    let mm_path = dir.join("mm.csv");
    std::fs::write(&mm_path, mm).unwrap();
    let a = json_num(&fit_json(&data, &["--method", "series"]), "d_cm2_s");
    let b = json_num(&fit_json(&mm_path, &["--method", "series"]), "d_cm2_s");
    assert!((a - b).abs() < 1e-9 * a, "{a} {b}");
    // the text output says what was read
    let o = kiln().arg("fit").arg(&data).output().unwrap();
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("14 slices")
            && s.contains("L = 7.000 cm")
            && s.contains("21 times from 0 to 10 s"),
        "{s}"
    );
}

#[test]
fn solves_that_would_not_finish_or_would_abort_are_refused() {
    // issue 21, items 10 and 11: no answer within a minute, or an abort
    // allocating terabytes; each is now an input error naming its cause
    let dir = tmp("budget");
    let base = "length_cm = 7.0\ncells = 200\ntimes_s = [1.0, 10.0, 50.0]\n[diffusion]\nkind = \"constant\"\nd_cm2_s = 0.022\n";
    let cases = [
        (
            base.replace("d_cm2_s = 0.022", "d_cm2_s = 1e20"),
            "4 D / h^2",
        ),
        (
            base.replace("length_cm = 7.0", "length_cm = 1e-30"),
            "4 D / h^2",
        ),
        (
            base.replace("[1.0, 10.0, 50.0]", "[1.0, 1e25]"),
            "times_s[1]",
        ),
        (
            base.replace(
                "cells = 200",
                "cells = 200\nscheme = \"crank-nicolson\"\ndt_s = 1e-12",
            ),
            "dt_s",
        ),
        (base.replace("cells = 200", "cells = 1000000000"), "cells"),
    ];
    for (k, (text, field)) in cases.iter().enumerate() {
        let m = dir.join(format!("m{k}.toml"));
        std::fs::write(&m, text).unwrap();
        let out = dir.join(format!("o{k}.csv"));
        let t = std::time::Instant::now();
        let o = kiln()
            .args(["pde", "solve"])
            .arg(&m)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{field}: {e}");
        assert!(e.contains(field) && !e.contains("panicked"), "{field}: {e}");
        assert!(
            t.elapsed().as_secs_f64() < 10.0,
            "{field}: {:?}",
            t.elapsed()
        );
        assert!(!out.exists(), "{field}: output left behind");
    }
    // model.json with the same caps as the model file
    let model: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/figures/paper_run/model.json"
        ))
        .unwrap(),
    )
    .unwrap();
    let mut big = model.clone();
    big["slices"] = serde_json::json!(1_000_000u64);
    let mut cells = model.clone();
    cells["candidates"][1]["cells"] = serde_json::json!(1_000_000_000u64);
    let mut stiff = model.clone();
    for c in stiff["candidates"].as_array_mut().unwrap() {
        if c["name"] == "linear" {
            for p in c["parameters"].as_array_mut().unwrap() {
                if p["name"] == "d1_cm2_s" {
                    p["value"] = serde_json::json!(1e30);
                }
            }
        }
    }
    stiff["selected"] = serde_json::json!("linear");
    for (name, m, field) in [
        ("slices", big, "slices"),
        ("cells", cells, "cells"),
        ("stiff", stiff, "4 D / h^2"),
    ] {
        let p = dir.join(format!("{name}.json"));
        std::fs::write(&p, m.to_string()).unwrap();
        let o = kiln()
            .arg("predict")
            .arg(&p)
            .arg("--out")
            .arg(dir.join(name))
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {e}");
        assert!(e.contains(field), "{name}: {e}");
    }
}

#[test]
fn one_writer_per_output_folder() {
    // issue 21, item 1: two runs into one --out interleaved their files;
    // a folder owned by a live kiln process is refused with exit 2
    let Some(stat) = std::fs::read_to_string("/proc/self/stat").ok() else {
        return;
    };
    let start = stat[stat.rfind(')').unwrap() + 1..]
        .split_whitespace()
        .nth(19)
        .unwrap()
        .to_string();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    let dir = tmp("locked");
    let owner = format!("{} {start} {}\n", std::process::id(), host.trim());
    std::fs::write(dir.join(".kiln.lock"), &owner).unwrap();
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/figures/paper_run/model.json");
    let o = kiln()
        .args(["predict", model, "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("another kiln process") && e.contains(&format!("PID {}", std::process::id())),
        "{e}"
    );
    assert!(!dir.join("predict.json").exists());
    let o = kiln()
        .args(["dem", "--demo", "--quiet", "--duration-s", "0.1", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // the owner gone (its start time no longer matches): taken over
    std::fs::write(
        dir.join(".kiln.lock"),
        format!("{} 1 {}\n", std::process::id(), host.trim()),
    )
    .unwrap();
    let o = kiln()
        .args(["predict", model, "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("predict.json").exists() && !dir.join(".kiln.lock").exists());
}

#[test]
fn exit_codes_follow_one_rule() {
    // issue 21, item 12: a missing scene or --settled file exited 1 where a
    // missing CSV exited 2; unwritable outputs exited 2 or 1 by command.
    // Input that cannot be used: 2. Output that cannot be written: 1.
    let dir = tmp("codes");
    let code = |args: &[&str]| {
        let o = kiln().args(args).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(!e.contains("panicked"), "{args:?}: {e}");
        o.status.code()
    };
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let missing = dir.join("missing");
    let missing = missing.to_str().unwrap();
    assert_eq!(code(&["dem", missing, "--out", out]), Some(2));
    assert_eq!(
        code(&["dem", "--demo", "--settled", missing, "--out", out]),
        Some(2)
    );
    assert_eq!(code(&["fit", missing]), Some(2));
    assert_eq!(code(&["predict", missing, "--out", out]), Some(2));
    // an output below a plain file cannot be created, even by root
    let file = dir.join("plain");
    std::fs::write(&file, "x").unwrap();
    let bad = file.join("sub");
    let bad = bad.to_str().unwrap();
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/figures/paper_run/model.json");
    let data = dir.join("p.csv");
    analytic(
        &data,
        0.03,
        14,
        &[0.0, 1.0, 2.0, 4.0, 8.0, 12.0, 16.0, 20.0],
    );
    let m = dir.join("m.toml");
    std::fs::write(&m, "length_cm = 7.0\ncells = 50\ntimes_s = [1.0]\n[diffusion]\nkind = \"constant\"\nd_cm2_s = 0.02\n").unwrap();
    assert_eq!(code(&["predict", model, "--out", bad]), Some(1));
    assert_eq!(
        code(&[
            "dem",
            "--demo",
            "--quiet",
            "--duration-s",
            "0.1",
            "--out",
            bad
        ]),
        Some(1)
    );
    assert_eq!(
        code(&[
            "pde",
            "solve",
            m.to_str().unwrap(),
            "--out",
            &format!("{bad}/x.csv")
        ]),
        Some(1)
    );
    assert_eq!(
        code(&["fit", data.to_str().unwrap(), "--out", bad]),
        Some(1)
    );
}

#[test]
fn dump_faults_are_errors_and_leave_no_output() {
    // issue 21, item 4: each of these gave profiles (exit 0) or left a file
    let snap = |ts: u64, rows: &[(&str, &str, f64)]| {
        let mut s = format!("ITEM: TIMESTEP\n{ts}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n0 4\nITEM: ATOMS id type radius x y z\n", rows.len());
        for (id, ty, z) in rows {
            s.push_str(&format!("{id} {ty} 0.1 0 0 {z}\n"));
        }
        s
    };
    let good = [
        ("1", "1", 0.5),
        ("2", "1", 1.5),
        ("3", "2", 2.5),
        ("4", "2", 3.5),
    ];
    let ok = format!("{}{}", snap(0, &good), snap(100, &good));
    let dir = tmp("dumpfaults");
    let run = |name: &str, text: &str, layout: &[&str]| {
        let dump = dir.join(format!("{name}.dump"));
        std::fs::write(&dump, text).unwrap();
        let p = dir.join(format!("{name}.csv"));
        let o = kiln()
            .arg("dump")
            .arg(&dump)
            .args(["--dt-s", "1e-4", "--z-min", "0", "--slices", "2"])
            .args(layout)
            .arg("--out-profiles")
            .arg(&p)
            .output()
            .unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).to_string(),
            p.exists(),
        )
    };
    let std = ["--length", "4", "--small-type", "2"];
    assert_eq!(run("ok", &ok, &std).0, Some(0));
    let outside = [
        ("1", "1", 0.5),
        ("2", "1", 1.5),
        ("3", "2", 2.5),
        ("4", "2", 4.5),
    ];
    let cases: Vec<(&str, String, Vec<&str>, &str)> = vec![
        (
            "outside",
            format!("{}{}", snap(0, &good), snap(100, &outside)),
            std.to_vec(),
            "outside the cylinder",
        ),
        (
            "cut",
            ok[..ok.len() - 2].to_string(),
            std.to_vec(),
            "ends inside a line",
        ),
        (
            "reverse",
            format!("{}{}", snap(100, &good), snap(0, &good)),
            std.to_vec(),
            "increasing time",
        ),
        (
            "twice",
            format!("{}{}", snap(0, &good), snap(0, &good)),
            std.to_vec(),
            "increasing time",
        ),
        (
            "negative id",
            snap(
                0,
                &[
                    ("-1", "1", 0.5),
                    ("2", "1", 1.5),
                    ("3", "2", 2.5),
                    ("4", "2", 3.5),
                ],
            ),
            std.to_vec(),
            "not an integer",
        ),
        (
            "fractional id",
            snap(
                0,
                &[
                    ("1.7", "1", 0.5),
                    ("2", "1", 1.5),
                    ("3", "2", 2.5),
                    ("4", "2", 3.5),
                ],
            ),
            std.to_vec(),
            "not an integer",
        ),
        (
            "no small",
            ok.clone(),
            vec!["--length", "4", "--small-type", "3"],
            "no particle has this type",
        ),
        (
            "short",
            ok.clone(),
            vec!["--length", "3", "--small-type", "2"],
            "outside the cylinder",
        ),
    ];
    for (name, text, extra, want) in cases {
        let (code, e, wrote) = run(name, &text, &extra);
        assert_eq!(code, Some(2), "{name}: {e}");
        assert!(e.contains(want) && !e.contains("panicked"), "{name}: {e}");
        assert!(!wrote, "{name}: profiles left behind");
    }
}

#[test]
fn a_run_killed_during_its_fit_resumes_without_redoing_the_dem() {
    // issue 21, item 9: `kiln run --resume` after its DEM had finished
    // failed with "profiles.csv.part: No such file" on every try
    let dir = tmp("run-resume");
    let args = [
        "run",
        "--demo",
        "--duration-s",
        "0.3",
        "--until",
        "60",
        "--quiet",
        "--out",
    ];
    let o = kiln().args(args).arg(&dir).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let profiles = std::fs::read(dir.join("profiles.csv")).unwrap();
    // the state of a kill during the fit: the DEM's files, no model yet
    for f in ["model.json", "index.html"] {
        std::fs::remove_file(dir.join(f)).unwrap();
    }
    let o = kiln()
        .args(args)
        .arg(&dir)
        .arg("--resume")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("model.json").exists() && dir.join("index.html").exists());
    assert_eq!(std::fs::read(dir.join("profiles.csv")).unwrap(), profiles);
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".tmp") || n.ends_with(".part") || n == ".kiln.lock")
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn bench_probes_are_flags_and_refused_without_probe() {
    // issue 20: the probes were examples steered by environment variables
    let out = kiln()
        .args([
            "bench", "pde", "--probe", "--case", "a100", "--scheme", "tr-bdf2",
        ])
        .args(["--tol", "1e-5", "--steps-upto", "--reps", "0", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(j["checksum_t50"].as_f64().unwrap().is_finite(), "{j}");
    assert_eq!(j["steps_upto"].as_array().unwrap().len(), 3, "{j}");
    for args in [
        &["bench", "pde", "--case", "a100"][..],
        &["bench", "pde", "--reps", "3"],
        &["bench", "dem", "--only", "rebuild"],
        &["bench", "dem", "--z-max-m", "0.01"],
    ] {
        let out = kiln().args(args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("--probe"), "{args:?}: {err}");
    }
}

/// Regression: `kiln dem SCENE --print-scene`, as the README gives it,
/// asked for `--out`.
#[test]
fn print_scene_needs_no_output_folder() {
    let o = kiln()
        .args(["dem", "scenes/paper.toml", "--print-scene"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("[drum]") && s.contains("omega_rpm"), "{s}");
    let o = kiln()
        .args(["dem", "scenes/paper.toml"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}
