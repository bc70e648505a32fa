use kiln_pde::*;
fn main() {
    let (l, d) = (0.07, 2.2e-6);
    let v0 = 1000.0 * d / l;
    let z_m: Vec<f64> = (0..401).map(|k| -0.5 * l + l * k as f64 / 400.0).collect();
    let value: Vec<f64> = z_m.iter().map(|z| (std::f64::consts::PI * z / l).sin()).collect();
    let which = std::env::args().nth(1).unwrap_or_default();
    let m = if which == "a100" { Model { diffusion: Diffusion::Linear { d0: d, d1: 101.0 * d }, ..Model::paper(l, d) } } else { Model { drift: Drift::Exchange { u_m_s: v0, profile: DriftProfile::Table { z_m, value } }, ..Model::paper(l, d) } };
    let times = [0.1, 1.0, 10.0, 50.0];
    let tol: f64 = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(1e-7);
    let reference = Solver::new(&m, 400, SolverOptions { scheme: Scheme::Sdirk4, rtol: 1e-11, atol: 1e-11, ..Default::default() }).unwrap().solve(&times).unwrap();
    let mut s = Solver::new(&m, 400, SolverOptions { scheme: Scheme::Bdf, rtol: tol, atol: tol, ..Default::default() }).unwrap();
    let sol = s.solve(&times).unwrap();
    let dev = sol.profiles[3].iter().zip(&reference.profiles[3]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let t0 = std::time::Instant::now();
    for _ in 0..50 { s.run(&times, &mut |_, _| {}).unwrap(); }
    println!("dev {dev:.2e} {:.2} ms {:?}", t0.elapsed().as_secs_f64() / 50.0 * 1e3, s.stats());
}
