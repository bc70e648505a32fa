//! Accuracy and order of the FV schemes against the exact solutions.
#![allow(clippy::needless_range_loop)]

use kiln_pde::convergence::{self, Benchmark, Reference};
use kiln_pde::*;

#[test]
fn second_order_in_space() {
    let b = Benchmark::default();
    let runs = convergence::grid_ladder(&b, &[50, 100, 200, 400]).unwrap();
    for scheme in [Scheme::CrankNicolson, Scheme::TrBdf2] {
        let rs: Vec<_> = runs.iter().filter(|r| r.scheme == scheme).collect();
        let h: Vec<f64> = rs.iter().map(|r| 1.0 / r.cells as f64).collect();
        let e: Vec<f64> = rs.iter().map(|r| r.l2[1]).collect();
        let p = convergence::observed_order(&h, &e, 0.0).unwrap();
        assert!(p > 1.8, "{scheme:?} t = 50 s: order {p}");
    }
    // At t = 1 s the front is 2 sqrt(D t) = 0.3 mm wide: second order shows
    // once h is well below that.
    let runs = convergence::grid_ladder(&b, &[400, 800, 1600]).unwrap();
    let rs: Vec<_> = runs.iter().filter(|r| r.scheme == Scheme::TrBdf2).collect();
    let h: Vec<f64> = rs.iter().map(|r| 1.0 / r.cells as f64).collect();
    let e: Vec<f64> = rs.iter().map(|r| r.l2[0]).collect();
    let p = convergence::observed_order(&h, &e, 0.0).unwrap();
    assert!(p > 1.8, "t = 1 s: order {p}");
}

#[test]
fn time_orders_match_the_schemes() {
    let b = Benchmark::default();
    let runs = convergence::time_ladder(&b, 100, &[1.0, 0.5, 0.25, 0.125]).unwrap();
    for (scheme, want) in [
        (Scheme::BackwardEuler, 1.0),
        (Scheme::CrankNicolson, 2.0),
        (Scheme::TrBdf2, 2.0),
        // SDIRK4 has stage order 1: on the stiff step problem its order
        // drops to 2 (order reduction), see `smooth_data_shows_fourth_order`.
        (Scheme::Sdirk4, 2.0),
        // so does ESDIRK4's, stage order 2 notwithstanding
        (Scheme::Esdirk4, 2.0),
        // and RODASP's (built to lessen the order reduction of RODAS, it
        // does not escape that of the step initial state)
        (Scheme::Rodas4p, 2.0),
    ] {
        let rs: Vec<_> = runs.iter().filter(|r| r.scheme == scheme).collect();
        let dt: Vec<f64> = rs.iter().map(|r| r.dt_s).collect();
        let e: Vec<f64> = rs.iter().map(|r| r.l2[1]).collect();
        let p = convergence::observed_order(&dt, &e, 0.0).unwrap();
        assert!(
            (p - want).abs() < 0.3,
            "{scheme:?}: observed {p}, expected {want}"
        );
    }
}

#[test]
fn tolerance_controls_the_error() {
    let b = Benchmark::default();
    let loose = b
        .run(
            "t",
            SolverOptions {
                rtol: 1e-3,
                atol: 1e-3,
                ..Default::default()
            },
            200,
            Reference::SemiDiscrete,
            1,
        )
        .unwrap();
    let tight = b
        .run(
            "t",
            SolverOptions {
                rtol: 1e-7,
                atol: 1e-7,
                ..Default::default()
            },
            200,
            Reference::SemiDiscrete,
            1,
        )
        .unwrap();
    assert!(
        tight.l2[1] < 0.01 * loose.l2[1],
        "{} vs {}",
        tight.l2[1],
        loose.l2[1]
    );
    assert!(tight.l2[1] < 1e-5);
}

#[test]
fn output_at_requested_times_exactly() {
    let m = Model::paper(0.07, 2.2e-6);
    let times = [0.0, 0.0, 0.37, 1.0, 1.0, 13.1];
    let sol = solve(&m, 64, &times, SolverOptions::default()).unwrap();
    assert_eq!(sol.profiles.len(), times.len());
    assert_eq!(
        sol.profiles[0],
        Solver::new(&m, 64, SolverOptions::default())
            .unwrap()
            .initial()
    );
    assert_eq!(sol.profiles[3], sol.profiles[4]);
}

#[test]
fn results_do_not_depend_on_reuse_of_the_solver() {
    let m = Model {
        diffusion: Diffusion::Linear { d0: 1e-6, d1: 5e-6 },
        ..Model::paper(0.07, 2.2e-6)
    };
    let mut s = Solver::new(&m, 80, SolverOptions::default()).unwrap();
    let a = s.solve(&[1.0, 20.0]).unwrap();
    let b = s.solve(&[1.0, 20.0]).unwrap();
    assert_eq!(a.profiles, b.profiles);
}

#[test]
fn smooth_data_shows_fourth_order() {
    // Start from a smooth profile (the exact solution at t = 20 s, sampled at
    // the cell centres): the semi-discrete system is then not driven by
    // stiff transients and SDIRK4 shows its classical order.
    use kiln_pde::exact::{discrete, StepSolution};
    let (l, d, n) = (0.07, 2.2e-6, 100);
    let g = Grid::new(l, n).unwrap();
    let ex = StepSolution::paper(l, d).unwrap();
    let z: Vec<f64> = g.centres();
    let c0: Vec<f64> = z.iter().map(|&zi| ex.point(zi, 20.0, 1e-15)).collect();
    let m = Model {
        initial: Initial::Profile {
            z_m: z.clone(),
            c: c0,
        },
        ..Model::paper(l, d)
    };
    let start = Solver::new(&m, n, SolverOptions::default())
        .unwrap()
        .initial()
        .to_vec();
    let reference = discrete::semi_discrete(&start, g.h(), d, 50.0);
    for (scheme, want) in [
        (Scheme::TrBdf2, 2.0),
        (Scheme::Sdirk4, 4.0),
        (Scheme::Esdirk4, 4.0),
        (Scheme::Rodas4p, 4.0),
    ] {
        let dts = [10.0, 5.0, 2.5, 1.25];
        let e: Vec<f64> = dts
            .iter()
            .map(|&dt| {
                let o = SolverOptions {
                    scheme,
                    dt_fixed_s: Some(dt),
                    rannacher_steps: 0,
                    ..Default::default()
                };
                let sol = solve(&m, n, &[50.0], o).unwrap();
                sol.profiles[0]
                    .iter()
                    .zip(&reference)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        let p = convergence::observed_order(&dts, &e, 1e-14).unwrap();
        assert!(
            (p - want).abs() < 0.3,
            "{scheme:?}: observed {p} ({e:?}), expected {want}"
        );
    }
}

#[test]
fn a_closure_through_the_library_api() {
    // D(C) = D0 (1 + 3 C^2 (1 - C)): not one of the parametric forms; the
    // default finite-difference dD/dC drives Newton.
    #[derive(Debug)]
    struct Bump(f64);
    impl DiffusionModel for Bump {
        fn d(&self, c: f64) -> f64 {
            self.0 * (1.0 + 3.0 * c * c * (1.0 - c))
        }
    }
    let d0 = 2.2e-6;
    let custom = Model {
        diffusion: Diffusion::Custom(std::sync::Arc::new(Bump(d0))),
        ..Model::paper(0.07, d0)
    };
    // the same closure as a fine table
    let c: Vec<f64> = (0..=400).map(|k| k as f64 / 400.0).collect();
    let d: Vec<f64> = c.iter().map(|&x| Bump(d0).d(x)).collect();
    let table = Model {
        diffusion: Diffusion::Table { c, d },
        ..Model::paper(0.07, d0)
    };
    let opts = SolverOptions {
        rtol: 1e-8,
        atol: 1e-10,
        ..Default::default()
    };
    let a = solve(&custom, 100, &[10.0, 50.0], opts).unwrap();
    let b = solve(&table, 100, &[10.0, 50.0], opts).unwrap();
    let dev = a.profiles[1]
        .iter()
        .zip(&b.profiles[1])
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(dev < 1e-5, "{dev}");
    // and it differs from constant D: the closure is really used
    let c0 = solve(&Model::paper(0.07, d0), 100, &[50.0], opts).unwrap();
    let dc = a.profiles[1]
        .iter()
        .zip(&c0.profiles[0])
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(dc > 1e-2, "{dc}");
}

#[test]
fn bdf_and_ndf_match_the_exact_solution_and_converge_with_tolerance() {
    for scheme in [Scheme::Bdf, Scheme::Ndf] {
        multistep_matches_the_exact_solution(scheme);
    }
}

fn multistep_matches_the_exact_solution(scheme: Scheme) {
    let b = Benchmark::default();
    let mut last = f64::INFINITY;
    for tol in [1e-5, 1e-7, 1e-9] {
        let opts = SolverOptions {
            scheme,
            rtol: tol,
            atol: tol,
            ..Default::default()
        };
        let r = b
            .run(scheme.name(), opts, 200, Reference::SemiDiscrete, 1)
            .unwrap();
        assert!(
            r.l2[1] < 0.3 * last,
            "{scheme:?} tol {tol}: {} (previous {last})",
            r.l2[1]
        );
        last = r.l2[1];
    }
    assert!(last < 1e-7, "{scheme:?}: {last}");
    // output times between steps: the steps land on them
    let m = Model::paper(0.07, 2.2e-6);
    let opts = SolverOptions {
        scheme,
        rtol: 1e-9,
        atol: 1e-9,
        ..Default::default()
    };
    let sol = solve(&m, 100, &[0.0, 3.3, 3.31, 47.0], opts).unwrap();
    let g = sol.grid;
    let c0 = Solver::new(&m, 100, opts).unwrap().initial().to_vec();
    for (k, &t) in [0.0, 3.3, 3.31, 47.0].iter().enumerate() {
        let ex = kiln_pde::exact::discrete::semi_discrete(&c0, g.h(), 2.2e-6, t);
        let e = sol.profiles[k]
            .iter()
            .zip(&ex)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(e < 1e-6, "t {t}: {e}");
    }
}

#[test]
fn bdf_damped_start_keeps_late_accuracy() {
    let b = Benchmark::default();
    let plain = SolverOptions {
        scheme: Scheme::Bdf,
        rtol: 1e-8,
        atol: 1e-8,
        ..Default::default()
    };
    let damped = SolverOptions {
        damped_start_s: Some(0.05),
        ..plain
    };
    let p = b
        .run("bdf", plain, 200, Reference::SemiDiscrete, 1)
        .unwrap();
    let d = b
        .run("bdf", damped, 200, Reference::SemiDiscrete, 1)
        .unwrap();
    assert!(d.l2[1] < 1e-6, "t = 50 s: {}", d.l2[1]);
    assert!(d.steps < p.steps, "{} vs {} steps", d.steps, p.steps);
    // an absurd damped start (Newton fails) falls back to the plain start
    let m = Model {
        diffusion: Diffusion::Linear {
            d0: 2.2e-6,
            d1: 2.2e-2,
        },
        ..Model::paper(0.07, 2.2e-6)
    };
    let o = SolverOptions {
        damped_start_s: Some(1e9),
        max_newton: 2,
        ..plain
    };
    assert!(solve(&m, 50, &[10.0], o).is_ok());
}

#[test]
fn ndf_is_its_own_method_with_a_like_error() {
    // The NDFs (Shampine & Reichelt) change the corrector and the error
    // constants at orders 1 to 4: on the benchmark, at the same tolerances,
    // other step sequences than the BDF's with errors of the same size, and
    // at the loosest, where low orders run, clearly fewer steps (93 against
    // 108 when this test was written).
    let b = Benchmark::default();
    let mut differ = false;
    for tol in [1e-5, 1e-6, 1e-7, 1e-8] {
        let run = |scheme: Scheme| {
            let opts = SolverOptions {
                scheme,
                rtol: tol,
                atol: tol,
                ..Default::default()
            };
            b.run(scheme.name(), opts, 200, Reference::SemiDiscrete, 1)
                .unwrap()
        };
        let (bdf, ndf) = (run(Scheme::Bdf), run(Scheme::Ndf));
        // (`cargo test ... ndf -- --nocapture` prints the counts)
        println!(
            "tol {tol:e}: BDF {} steps, L2 at t = 50 s {:.2e}; NDF {} steps, {:.2e}",
            bdf.steps, bdf.l2[1], ndf.steps, ndf.l2[1]
        );
        differ |= ndf.steps != bdf.steps;
        if tol == 1e-5 {
            assert!(
                (ndf.steps as f64) < 0.95 * bdf.steps as f64,
                "tol {tol}: {} vs {} steps",
                ndf.steps,
                bdf.steps
            );
        }
        for k in 0..2 {
            assert!(
                ndf.l2[k] < 3.0 * bdf.l2[k] && bdf.l2[k] < 3.0 * ndf.l2[k],
                "tol {tol}: L2 {} vs {}",
                ndf.l2[k],
                bdf.l2[k]
            );
        }
    }
    assert!(differ, "the NDF took the BDF's steps at every tolerance");
}
