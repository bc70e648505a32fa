//! The embedded demo scene (issue 3): the initial sharp interface broadens,
//! ||A(t)||^2 falls as sqrt(t); and the paper's scene starts and runs.

use kiln_dem::{run, RunOptions, Scene, SimOptions, Simulation};

/// ||A||^2 = integral over the left half of (C - 1/2)^2 dz, from the slices.
fn norm2(c: &[f64], dz_cm: f64) -> f64 {
    c[..c.len() / 2]
        .iter()
        .map(|c| (c - 0.5) * (c - 0.5) * dz_cm)
        .sum()
}

#[test]
fn the_demo_interface_broadens_as_sqrt_t() {
    let mut f = Scene::demo().file;
    f.time.duration_s = 2.0;
    f.output = kiln_dem::scene::OutputSpec {
        profiles_every_s: 0.25,
        ..Default::default()
    };
    let sc = Scene::from_file(f).unwrap();
    let dir = std::env::temp_dir().join(format!("kiln-dem-demo-{}", std::process::id()));
    run(sc, &dir, &RunOptions::default(), &mut |_| {}).unwrap();
    let text = std::fs::read_to_string(dir.join("profiles.csv")).unwrap();
    let mut rows: Vec<(f64, Vec<f64>)> = vec![];
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        match rows.last_mut() {
            Some((t, c)) if *t == v[0] => c.push(v[2]),
            _ => rows.push((v[0], vec![v[2]])),
        }
    }
    let dz = 7.0 / rows[0].1.len() as f64;
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|(t, _)| *t >= 0.25)
        .map(|(t, c)| (t.sqrt(), norm2(c, dz)))
        .collect();
    // Least squares ||A||^2 = a + b sqrt(t).
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    let b = sxy / sxx;
    let r2 = sxy * sxy / (sxx * syy);
    eprintln!(
        "||A||^2 = {:.4} {b:+.4} sqrt(t), r^2 = {r2:.3}: {pts:?}",
        my - b * mx
    );
    assert!(b < -0.03, "||A||^2 falls with sqrt(t): slope {b}");
    assert!(r2 > 0.6, "and roughly linearly in sqrt(t): r^2 = {r2}");
}

#[test]
fn the_paper_scene_starts_and_runs() {
    let sc = Scene::read(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenes/paper.toml"
    )))
    .unwrap();
    let n = sc.particles();
    assert!((12_000..=13_300).contains(&n), "{n} particles");
    let mut sim = Simulation::new(sc, SimOptions::default()).unwrap();
    for _ in 0..200 {
        sim.step();
    }
    sim.check().unwrap();
    assert_eq!(sim.p.len(), n);
}
