//! End to end (issue 6): a tiny scene through DEM, fit, prediction and
//! figures; every SVG parses and holds its data; the fitted D is finite and
//! positive with a finite error; `kiln predict` and `kiln figures` work from
//! the files alone.

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "common/svg_check.rs"]
mod svg_check;

fn kiln() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kiln"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kiln-pipe-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const TINY: &str = r#"
[drum]
radius_mm = 15.0
length_mm = 30.0
omega_rpm = 30.0
[[species]]
name = "small"
diameter_mm = 3.0
density_kg_m3 = 1066.0
mu = 0.2
volume_share = 0.5
[[species]]
name = "large"
diameter_mm = 4.5
density_kg_m3 = 1300.0
mu = 0.2
volume_share = 0.5
[fill]
fill_fraction = 0.5
arrangement = "segregated"
settle_s = 0.25
[contact]
rolling_friction = 0.01
[time]
duration_s = 1.2
[output]
slices = 6
profiles_every_s = 0.1
energy_every_s = 0.1
angle = { slices = 6, every_s = 0.05, average_from_s = 0.4, average_s = 0.8 }
section = { times_s = [1.2], thickness_mm = 4.5 }
tracks = { every_s = 0.1 }
"#;

fn svg_elements(path: &Path, tag: &str) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{} does not parse: {e}", path.display()));
    doc.descendants().filter(|n| n.has_tag_name(tag)).count()
}

/// Opens `index` in headless Chromium and checks that its `n` figures all
/// loaded (index.html marks its body). Without Chromium the check is skipped,
/// unless KILN_REQUIRE_CHROMIUM is set (CI sets it).
fn renders_in_chromium(index: &Path, n: usize) {
    let browser = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|b| {
            Command::new(b)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        });
    let Some(browser) = browser else {
        assert!(
            std::env::var_os("KILN_REQUIRE_CHROMIUM").is_none(),
            "KILN_REQUIRE_CHROMIUM is set but no chromium is installed"
        );
        eprintln!(
            "headless Chromium check skipped: no chromium on the PATH (apt-get install chromium)"
        );
        return;
    };
    let url = format!("file://{}", index.canonicalize().unwrap().display());
    let o = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--allow-file-access-from-files",
            "--virtual-time-budget=10000",
            "--dump-dom",
        ])
        .arg(&url)
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&o.stdout);
    let want = format!("data-figures=\"ok {n}\"");
    assert!(
        dom.contains(&want),
        "Chromium: {want} not found; body says {:?}",
        dom.find("data-figures")
            .map(|i| &dom[i..(i + 200).min(dom.len())])
    );
}

#[test]
fn a_tiny_scene_goes_through_dem_fit_prediction_and_figures() {
    let dir = tmp("run");
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, TINY).unwrap();
    let out = dir.join("out");
    let o = kiln()
        .arg("run")
        .arg(&scene)
        .args(["--quiet", "--until", "300", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // The fitted model.
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap()).unwrap();
    let d = m["d_cm2_s"]["value"].as_f64().unwrap();
    let se = m["d_cm2_s"]["stderr"].as_f64().unwrap();
    assert!(
        d.is_finite() && d > 0.0 && se.is_finite() && se > 0.0,
        "D = {d} +- {se}"
    );
    // the block bootstrap over time, and the candidates compared by AIC
    let bse = m["d_cm2_s"]["bootstrap_stderr"].as_f64().unwrap();
    assert!(bse.is_finite() && bse > 0.0, "bootstrap s.e. {bse}");
    let cands = m["candidates"].as_array().unwrap();
    let names: Vec<&str> = cands.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert!(
        names.contains(&"constant") && names.len() >= 2,
        "candidates {names:?}"
    );
    let best = cands
        .iter()
        .map(|c| c["delta_aic"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best, 0.0);
    let selected = m["selected"].as_str().unwrap();
    assert!(
        names.contains(&selected),
        "selected {selected} of {names:?}"
    );

    // Every SVG parses and holds its data.
    let p = kiln_pde::file::Profiles::read(&out.join("profiles.csv")).unwrap();
    assert_eq!(p.z_cm.len(), 6);
    let rects = svg_elements(&out.join("conc_t.svg"), "rect");
    assert!(rects >= 6 * p.times_s.len(), "{rects} cells in conc_t.svg");
    let circles = svg_elements(&out.join("profile.svg"), "circle");
    assert!(circles >= 6 * 2, "{circles} markers in profile.svg");
    let sec = std::fs::read_to_string(out.join("section_000.csv")).unwrap();
    let n_sec = sec.lines().count() - 1;
    assert!(svg_elements(&out.join("section_000.svg"), "circle") >= n_sec);
    for f in std::fs::read_dir(&out).unwrap() {
        let f = f.unwrap().path();
        if f.extension().is_some_and(|e| e == "svg") {
            assert!(svg_elements(&f, "svg") >= 1);
        }
    }
    // index.html shows every figure it names, and they exist.
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for name in [
        "conc_t.svg",
        "profile.svg",
        "sigma.svg",
        "angles.svg",
        "energy.svg",
        "section_000.svg",
        "mixing.svg",
        "prediction_conc_t.svg",
        "savings.svg",
    ] {
        assert!(
            html.contains(&format!("src=\"{name}\"")),
            "index.html lacks {name}"
        );
        assert!(out.join(name).exists(), "{name} missing");
    }
    // issue 22: the page opens with a table whose first row is the one D
    // to report, its interval and window
    let table = html
        .split("<table class=\"estimates\">")
        .nth(1)
        .unwrap_or_default();
    let first = table.split("<tr>").nth(2).unwrap_or_default();
    assert!(
        html.find("<table").unwrap_or(usize::MAX) < html.find("<ul>").unwrap_or(0)
            && first.starts_with("<td>D to report</td>")
            && first.contains("95 % interval")
            && first.contains("fitted on"),
        "{first}"
    );
    renders_in_chromium(&out.join("index.html"), html.matches("<img ").count());
    // issue 22: no legend over data, no legend entry without data, no identifier
    svg_check::assert_figures_read_well(&out);
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert!(run["pipeline"]["command"]
        .as_str()
        .unwrap()
        .starts_with("kiln run"));

    // kiln predict from model.json alone.
    let pdir = dir.join("predict");
    let o = kiln()
        .arg("predict")
        .arg(out.join("model.json"))
        .args(["--until", "100", "--out"])
        .arg(&pdir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let pr = kiln_pde::file::Profiles::read(&pdir.join("prediction.csv")).unwrap();
    assert_eq!(*pr.times_s.last().unwrap(), 100.0);
    // The prediction mixes: the last profile is flatter than the first.
    let spread = |c: &[f64]| {
        c.iter().cloned().fold(f64::MIN, f64::max) - c.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(spread(pr.c.last().unwrap()) < spread(&pr.c[0]));
    // another candidate on request; an unknown one is an input error naming the flag
    for (cand, code) in [("constant", Some(0)), ("nonsense", Some(2))] {
        let o = kiln()
            .arg("predict")
            .arg(out.join("model.json"))
            .args(["--candidate", cand, "--until", "50", "--out"])
            .arg(dir.join("predict_c"))
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            code,
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        if code == Some(2) {
            assert!(String::from_utf8_lossy(&o.stderr).contains("--candidate"));
        }
    }

    // kiln figures redraws from the files.
    std::fs::remove_file(out.join("sigma.svg")).unwrap();
    let o = kiln().arg("figures").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("sigma.svg").exists());
    // A run folder kept without its (large) tracks.dump, as
    // figures/paper_run/, keeps Figs. micro_1 and micro_3: drawn from the
    // micro.csv that the trajectories gave, the same SVGs. A damaged
    // micro.csv is an error naming the line and the field.
    let micro = ["micro_dm.svg", "micro_drift.svg", "index.html"]
        .map(|f| std::fs::read(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}")));
    std::fs::remove_file(out.join("tracks.dump")).unwrap();
    std::fs::remove_file(out.join("micro_dm.svg")).unwrap();
    std::fs::remove_file(out.join("micro_drift.svg")).unwrap();
    let o = kiln().arg("figures").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (f, before) in ["micro_dm.svg", "micro_drift.svg", "index.html"]
        .iter()
        .zip(&micro)
    {
        assert!(
            std::fs::read(out.join(f)).unwrap() == *before,
            "{f} differs without tracks.dump"
        );
    }
    let csv = std::fs::read_to_string(out.join("micro.csv")).unwrap();
    std::fs::write(out.join("micro.csv"), csv.replacen("all,", "all,oops", 1)).unwrap();
    let o = kiln().arg("figures").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && !err.contains("panicked"), "{err}");
    assert!(err.contains("line 2") && err.contains("z_cm"), "{err}");
    std::fs::write(out.join("micro.csv"), csv).unwrap();

    // Bad input: exit 2 with the field named.
    std::fs::write(dir.join("bad.json"), "{\"length_cm\": 7}").unwrap();
    let o = kiln()
        .arg("predict")
        .arg(dir.join("bad.json"))
        .args(["--out"])
        .arg(dir.join("x"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    // `kiln predict` of the run's model to `until` into `into`
    let predict_to = |until: &str, into: &str| {
        kiln()
            .arg("predict")
            .arg(out.join("model.json"))
            .args(["--until", until, "--out"])
            .arg(dir.join(into))
            .output()
            .unwrap()
    };
    // Far end times: 1e12 s runs (it failed at t = 0 with "step size
    // underflows" before the step floor was made relative to the current
    // time, found in a review); below 0 and beyond 1e18 s it is an input
    // error naming the flag and the range (1e25 used to run 50 million
    // steps for four minutes, then fail).
    for until in ["-5", "1e25"] {
        let o = predict_to(until, "x");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("--until") && err.contains("1e18"), "{err}");
    }
    let o = predict_to("1e12", "far");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let far = kiln_pde::file::Profiles::read(&dir.join("far").join("prediction.csv")).unwrap();
    assert!(spread(far.c.last().unwrap()) < 1e-6);
    let o = kiln()
        .arg("figures")
        .arg(dir.join("nothing"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_sweep_runs_in_shards_resumes_and_collects_a_trend() {
    let dir = tmp("sweep");
    std::fs::write(
        dir.join("tiny.toml"),
        TINY.replace("duration_s = 1.2", "duration_s = 0.8")
            .replace("times_s = [1.2]", "times_s = [0.8]"),
    )
    .unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        "scene = \"tiny.toml\"\nparameter = \"omega_rpm\"\nvalues = [20.0, 40.0]\nuntil_s = 200.0\npoint_savings = false\n",
    )
    .unwrap();
    let out = dir.join("out");
    // --prepare: the shared settled bed and the sweep's files, no point
    let o = kiln()
        .arg("sweep")
        .arg(dir.join("sweep.toml"))
        .args(["--prepare", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("settled.ckpt").exists() && out.join("sweep.toml").exists());
    assert!(!out.join("point_000").exists());
    let settled = std::fs::read(out.join("settled.ckpt")).unwrap();
    for shard in ["0/2", "1/2"] {
        let o = kiln()
            .arg("sweep")
            .arg(dir.join("sweep.toml"))
            .args(["--quiet", "--jobs", "1", "--shard", shard, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(
        std::fs::read(out.join("settled.ckpt")).unwrap(),
        settled,
        "one settled bed for all points, the prepared one"
    );
    // point_savings = false: the points have their model but no savings rows.
    for k in 0..2 {
        let p = out.join(format!("point_{k:03}"));
        assert!(p.join("model.json").exists() && p.join("mixing.svg").exists());
        assert!(!p.join("savings.csv").exists() && !p.join("savings.svg").exists());
    }
    // Done points are not run again: none of their files is written anew
    // (their modification times stay; a timing bound would depend on the
    // machine's load).
    let stamps = || {
        (0..2)
            .flat_map(|k| {
                let p = out.join(format!("point_{k:03}"));
                ["run.json", "profiles.csv", "model.json"]
                    .map(|f| std::fs::metadata(p.join(f)).unwrap().modified().unwrap())
            })
            .collect::<Vec<_>>()
    };
    let before = stamps();
    let o = kiln()
        .arg("sweep")
        .arg(dir.join("sweep.toml"))
        .args(["--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(stamps(), before, "a finished sweep reruns nothing");
    // Regression (issue 21, item 9): a point killed during its fit (its DEM
    // finished) completes on resubmission, with the same DEM bytes.
    let p1 = out.join("point_001");
    let profiles = std::fs::read(p1.join("profiles.csv")).unwrap();
    for f in ["model.json", "index.html"] {
        std::fs::remove_file(p1.join(f)).unwrap();
    }
    let o = kiln()
        .arg("sweep")
        .arg(dir.join("sweep.toml"))
        .args(["--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(p1.join("model.json").exists() && p1.join("index.html").exists());
    assert_eq!(std::fs::read(p1.join("profiles.csv")).unwrap(), profiles);
    let o = kiln()
        .args(["sweep", "--collect"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    svg_check::assert_figures_read_well(&out);
    let trends = std::fs::read_to_string(out.join("trends.csv")).unwrap();
    assert_eq!(trends.lines().count(), 3, "{trends}");
    for line in trends.lines().skip(1) {
        let d: f64 = line.split(',').nth(1).unwrap().parse().unwrap();
        assert!(d.is_finite() && d > 0.0, "{line}");
    }
    // The angle of repose of every point is gathered too.
    for line in trends.lines().skip(1) {
        let a: f64 = line.split(',').nth(6).unwrap().parse().unwrap();
        assert!(a.is_finite() && a > 0.0 && a < 80.0, "{line}");
    }
    assert!(svg_elements(&out.join("dep_omega_rpm_angle.svg"), "circle") >= 2);
    // The paper's Fig. diff_omega points are drawn beside kiln's.
    assert!(svg_elements(&out.join("dep_omega_rpm.svg"), "circle") >= 2 + 5);
    // A prediction between the fitted points interpolates D.
    let ds: Vec<f64> = trends
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    // Two points: their slope, with the error propagated from theirs.
    let tj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trends.json")).unwrap()).unwrap();
    let slope = tj["fits"]["two_point_slope"]["slope"].as_f64().unwrap();
    assert!(
        (slope - (ds[1] - ds[0]) / 20.0).abs() < 1e-12,
        "{slope} from {ds:?}"
    );
    let se = tj["fits"]["two_point_slope"]["stderr"].as_f64().unwrap();
    assert!(se.is_finite() && se > 0.0, "{se}");
    let o = kiln()
        .arg("predict")
        .arg(&out)
        .args(["--at", "30", "--until", "100", "--out"])
        .arg(dir.join("between"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let pj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("between/predict.json")).unwrap())
            .unwrap();
    let d = pj["model"]["d_cm2_s"]["value"].as_f64().unwrap();
    assert!(
        (d - 0.5 * (ds[0] + ds[1])).abs() < 1e-12,
        "{d} between {ds:?}"
    );
    let o = kiln()
        .arg("predict")
        .arg(&out)
        .args(["--at", "50", "--out"])
        .arg(dir.join("outside"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--at"));
    // A bad parameter names the key.
    std::fs::write(
        dir.join("bad.toml"),
        "scene = \"tiny.toml\"\nparameter = \"speed\"\nvalues = [1.0]\n",
    )
    .unwrap();
    let o = kiln()
        .arg("sweep")
        .arg(dir.join("bad.toml"))
        .arg("--out")
        .arg(dir.join("bad"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("parameter"));
}

/// Every folder of SVGs under `root`, itself included.
fn svg_folders(root: &Path) -> Vec<PathBuf> {
    let mut out = vec![];
    let mut todo = vec![root.to_path_buf()];
    while let Some(d) = todo.pop() {
        let mut has_svg = false;
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "svg") {
                has_svg = true;
            }
        }
        if has_svg {
            out.push(d);
        }
    }
    out
}

#[test]
fn the_committed_figures_read_well() {
    // issue 22: what a reader opens is what `kiln demo` and `kiln figures`
    // wrote into the repository; the same checks as on fresh outputs
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let folders: Vec<PathBuf> = ["figures", "results"]
        .iter()
        .flat_map(|d| svg_folders(&repo.join(d)))
        .collect();
    assert!(folders.len() >= 8, "{folders:?}");
    for f in folders {
        svg_check::assert_figures_read_well(&f);
    }
}
