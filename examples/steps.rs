use kiln_pde::convergence::*;
use kiln_pde::*;
fn main() {
    let b = Benchmark::default();
    let mut ok = vec![];
    let n = 400;
    for &h0 in &[0.05, 0.1, 0.2, 0.3, 0.5] {
        for &r in &[1.5, 2.0, 2.5, 3.0, 4.0] {
            for &hmax in &[1.0, 1.25, 1.5, 1.75, 2.0, 2.5] {
                for &rs in &[0usize, 1, 2] {
                    let opts = SolverOptions { dt_fixed_s: Some(h0), dt_growth: r, dt_max_s: Some(hmax), rannacher_steps: rs, ..Default::default() };
                    let run = b.run("x", opts, n, Reference::CellCentres, 1).unwrap();
                    if run.l2[1] < 1e-5 { ok.push((run.steps, h0, r, hmax, rs, run.l2[1])); }
                }
            }
        }
    }
    ok.sort_by(|a, b| a.0.cmp(&b.0));
    for o in ok.iter().take(8) { println!("{o:?}"); }
}
