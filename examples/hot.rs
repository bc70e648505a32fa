use kiln_pde::*;
fn main() {
    let model = Model::paper(0.07, 2.2e-6);
    let opts = SolverOptions { dt_fixed_s: Some(0.2), dt_growth: 4.0, dt_max_s: Some(1.75), rannacher_steps: 2, ..Default::default() };
    let mut s = Solver::new(&model, 400, opts).unwrap();
    let t0 = std::time::Instant::now();
    let k = 5000;
    for _ in 0..k { s.run(&[1.0, 50.0], &mut |_, _| {}).unwrap(); }
    println!("{:.1} us per solve, {:?}", t0.elapsed().as_secs_f64() / k as f64 * 1e6, s.stats());
}
