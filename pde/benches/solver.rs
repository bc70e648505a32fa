//! kiln-pde benchmarks (divan): cell-steps per second and time to a given
//! accuracy. Run with `cargo bench -p kiln-pde`; `kiln bench pde` searches
//! the solver settings and compares with SciPy (see the README).

use divan::counter::ItemsCount;
use divan::Bencher;
use kiln_pde::exact::StepSolution;
use kiln_pde::*;

fn main() {
    divan::main();
}

const L: f64 = 0.07;
const D: f64 = 2.2e-6;

fn fixed(scheme: Scheme) -> SolverOptions {
    SolverOptions {
        scheme,
        dt_fixed_s: Some(0.05),
        ..Default::default()
    }
}

fn constant_d(b: Bencher, cells: usize, scheme: Scheme) {
    let mut s = Solver::new(&Model::paper(L, D), cells, fixed(scheme)).unwrap();
    b.counter(ItemsCount::new(cells * 200))
        .bench_local(|| s.run(&[10.0], &mut |_, _| {}).unwrap());
}

/// Constant D, TR-BDF2 on fixed steps: 200 steps (items = cell-steps).
#[divan::bench(args = [1_000, 10_000, 100_000], sample_count = 20)]
fn cell_steps_constant_d_trbdf2(b: Bencher, cells: usize) {
    constant_d(b, cells, Scheme::TrBdf2);
}

/// Constant D, SDIRK4 on fixed steps: 200 steps of five stages.
#[divan::bench(args = [1_000, 10_000], sample_count = 20)]
fn cell_steps_constant_d_sdirk4(b: Bencher, cells: usize) {
    constant_d(b, cells, Scheme::Sdirk4);
}

/// D = D0 (1 + 100 C) (Newton), TR-BDF2 on fixed steps: 200 steps.
#[divan::bench(args = [1_000, 10_000], sample_count = 20)]
fn cell_steps_nonlinear_d(b: Bencher, cells: usize) {
    let m = Model {
        diffusion: Diffusion::Linear {
            d0: D,
            d1: 101.0 * D,
        },
        ..Model::paper(L, D)
    };
    let mut s = Solver::new(&m, cells, fixed(Scheme::TrBdf2)).unwrap();
    b.counter(ItemsCount::new(cells * 200))
        .bench_local(|| s.run(&[10.0], &mut |_, _| {}).unwrap());
}

/// Time to L2 < 1e-5 at t = 50 s (cell centres) on N = 400, with the
/// graded schedule `kiln bench pde` finds; the accuracy is checked once.
#[divan::bench]
fn time_to_1e5_constant_d(b: Bencher) {
    let opts = SolverOptions {
        dt_fixed_s: Some(0.2),
        dt_growth: 4.0,
        dt_max_s: Some(1.75),
        rannacher_steps: 2,
        ..Default::default()
    };
    let mut s = Solver::new(&Model::paper(L, D), 400, opts).unwrap();
    let sol = s.solve(&[1.0, 50.0]).unwrap();
    let ex = StepSolution::paper(L, D).unwrap();
    let g = sol.grid;
    let e2: f64 = (0..400)
        .map(|i| (sol.profiles[1][i] - ex.point(g.centre(i), 50.0, 1e-15)).powi(2))
        .sum::<f64>()
        * g.h()
        * 100.0;
    assert!(e2.sqrt() < 1e-5, "L2 = {}", e2.sqrt());
    b.bench_local(|| s.run(&[1.0, 50.0], &mut |_, _| {}).unwrap());
}

/// Exact slice averages, 22 slices, at several times (1e-14).
#[divan::bench(args = [0.1, 10.0, 50.0, 1000.0])]
fn exact_slice_averages(b: Bencher, t: f64) {
    let ex = StepSolution::paper(L, D).unwrap();
    b.bench(|| ex.slice_averages(22, divan::black_box(t), 1e-14).unwrap());
}

/// The nonlinear a100 case (D = D0 (1 + 100 C)) to t = 50 s on N = 400 with
/// the variable-order BDF at rtol = atol = 1e-7 (deviation about 5e-8).
#[divan::bench(sample_count = 20)]
fn a100_to_50_s_bdf(b: Bencher) {
    let m = Model {
        diffusion: Diffusion::Linear {
            d0: D,
            d1: 101.0 * D,
        },
        ..Model::paper(L, D)
    };
    let opts = SolverOptions {
        scheme: Scheme::Bdf,
        rtol: 1e-7,
        atol: 1e-7,
        ..Default::default()
    };
    let mut s = Solver::new(&m, 400, opts).unwrap();
    b.bench_local(|| s.run(&[0.1, 1.0, 10.0, 50.0], &mut |_, _| {}).unwrap());
}

/// The nonlinear D(C) with drift, `a100sat` (D = D0 (1 + 100 C) and the
/// exchange drift of `driftsat`), to t = 50 s on N = 400 with RODASP on the
/// graded schedule `kiln bench pde` picks for SciPy's 1e-6 row (first step
/// 0.01 s, growth 1.3, largest 4 s, one damped start step); its deviation at
/// t = 50 s from a tight SDIRK4 solution is checked once (about 1.4e-7).
#[divan::bench(sample_count = 20)]
fn a100sat_to_50_s_rodas4p_graded(b: Bencher) {
    use kiln_pde::convergence::Benchmark;
    let [_, _, (_, m)] = Benchmark::default().nonlinear_cases();
    let times = [0.1, 1.0, 10.0, 50.0];
    let opts = SolverOptions {
        scheme: Scheme::Rodas4p,
        dt_fixed_s: Some(0.01),
        dt_growth: 1.3,
        dt_max_s: Some(4.0),
        rannacher_steps: 1,
        rtol: 1e-5,
        atol: 1e-5,
        ..Default::default()
    };
    let reference = Benchmark::nonlinear_reference(&m, 400, &times).unwrap();
    let mut s = Solver::new(&m, 400, opts).unwrap();
    let sol = s.solve(&times).unwrap();
    let dev = Benchmark::deviation_at_end(&sol, &reference);
    assert!(dev < 2e-7, "deviation at t = 50 s: {dev:e}");
    b.bench_local(|| s.run(&times, &mut |_, _| {}).unwrap());
}
