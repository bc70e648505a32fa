//! Probe: one case of `kiln bench pde`'s nonlinear ladder, solved `KILN_PROBE_REPS`
//! times (default 200) on N = 400 to t = 50 s, with its counters and the
//! mean wall time. Under callgrind (`KILN_PROBE_REPS=20 valgrind
//! --tool=callgrind target/release/examples/nonlinear_probe`) the
//! instruction counts do not move with the machine's load.
//!
//! - `KILN_PROBE_CASE`: `driftsat` (default: D = 0.022 cm^2/s, J = v0 sin(pi
//!   z / L) C (1 - C), Pe = 1000), `a100` (D = 0.022 (1 + 100 C)) or
//!   `a100sat` (both).
//! - `KILN_PROBE_SCHEME`: `bdf` (default) or any other scheme of a model file
//!   (`ndf`, `tr-bdf2`, `sdirk4`, `esdirk4`, `rodas4p`, ...).
//! - `KILN_PROBE_TOL`: rtol = atol (default 1e-6).
//! - `KILN_PROBE_DAMPED_S`: the damped start (default 0.05 s; 0: none).
//! - `KILN_PROBE_DT0` (s): graded fixed steps instead of adaptive ones, the
//!   first step this long, each next `KILN_PROBE_GROWTH` (default 1.3) times
//!   the last up to `KILN_PROBE_DTMAX` (default 1 s), after
//!   `KILN_PROBE_DAMPED_STEPS` (default 1) damped start steps; the
//!   tolerance then sets the Newton stop only.
//! - `KILN_PROBE_DEV=1`: also the deviation from a tight reference.
//! - `KILN_PROBE_STEPS=1`: also the accepted steps up to each output time.
use kiln_pde::convergence::Benchmark;
use kiln_pde::{Scheme, Solver, SolverOptions};
use std::time::Instant;

fn env<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let [driftsat, a100, a100sat] = Benchmark::default().nonlinear_cases();
    let model = match env("KILN_PROBE_CASE", "driftsat".to_string()).as_str() {
        "a100" => a100.1,
        "a100sat" => a100sat.1,
        _ => driftsat.1,
    };
    let scheme = Scheme::parse(&env("KILN_PROBE_SCHEME", "bdf".to_string()))
        .expect("KILN_PROBE_SCHEME: a scheme name");
    let tol = env("KILN_PROBE_TOL", 1e-6);
    let damped = env("KILN_PROBE_DAMPED_S", 0.05);
    let dt0 = env("KILN_PROBE_DT0", 0.0);
    let opts = if dt0 > 0.0 {
        SolverOptions {
            scheme,
            rtol: tol,
            atol: tol,
            dt_fixed_s: Some(dt0),
            dt_growth: env("KILN_PROBE_GROWTH", 1.3),
            dt_max_s: Some(env("KILN_PROBE_DTMAX", 1.0)),
            rannacher_steps: env("KILN_PROBE_DAMPED_STEPS", 1),
            ..Default::default()
        }
    } else {
        SolverOptions {
            scheme,
            rtol: tol,
            atol: tol,
            damped_start_s: (damped > 0.0).then_some(damped),
            ..Default::default()
        }
    };
    let times = [0.1, 1.0, 10.0, 50.0];
    let mut s = Solver::new(&model, 400, opts).expect("a valid model");
    let sol = s.solve(&times).expect("a solution");
    println!("{:?}", sol.stats);
    // KILN_PROBE_STEPS=1: where the steps go, those of the same solve up to
    // each output time (the output times are landed on, so these are the
    // full solve's first steps)
    if env("KILN_PROBE_STEPS", 0u8) == 1 {
        let upto: Vec<String> = (1..times.len())
            .map(|k| {
                let steps = Solver::new(&model, 400, opts)
                    .expect("a valid model")
                    .solve(&times[..k])
                    .expect("a solution")
                    .stats
                    .steps;
                format!("{steps} to t = {} s", times[k - 1])
            })
            .collect();
        println!("accepted steps: {}", upto.join(", "));
    }
    let checksum: f64 = sol.profiles[3]
        .iter()
        .enumerate()
        .map(|(i, c)| c * (i + 1) as f64)
        .sum();
    println!("checksum of the t = 50 s profile: {checksum:.17e}");
    // KILN_PROBE_DEV=1: the max deviation at t = 50 s from SDIRK4 at
    // rtol = atol = 1e-11 on the same grid (the bench's reference)
    if env("KILN_PROBE_DEV", 0u8) == 1 {
        let reference = Benchmark::nonlinear_reference(&model, 400, &times).expect("a solution");
        let dev = Benchmark::deviation_at_end(&sol, &reference);
        println!("max deviation at t = 50 s: {dev:.2e}");
    }
    let reps = env("KILN_PROBE_REPS", 200usize);
    if reps == 0 {
        return;
    }
    let t = Instant::now();
    for _ in 0..reps {
        s.run(&times, &mut |_, _| {}).expect("a solution");
    }
    println!(
        "{:.3} ms per solve",
        t.elapsed().as_secs_f64() / reps as f64 * 1e3
    );
}
