//! Stiff and extreme cases of issue 2: each must finish with no NaN, C in
//! [0, 1] (where the exact solution stays there) to 1e-12, and the amount
//! sum(C h) conserved to round-off.
#![allow(clippy::needless_range_loop)]

use kiln_pde::exact::StepSolution;
use kiln_pde::*;

const L: f64 = 0.07;
const D: f64 = 2.2e-6;

fn check(model: &Model, cells: usize, times: &[f64], opts: SolverOptions) -> Solution {
    let mut s = Solver::new(model, cells, opts).unwrap();
    let g = s.grid();
    let m0 = g.amount(s.initial());
    let sol = s
        .solve(times)
        .unwrap_or_else(|e| panic!("{model:?} N={cells}: {e}"));
    for (k, p) in sol.profiles.iter().enumerate() {
        assert!(p.iter().all(|c| c.is_finite()), "NaN at t = {}", times[k]);
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(
            lo >= -1e-12,
            "C = {lo} < 0 at t = {} ({:?})",
            times[k],
            model.drift
        );
        if model.bounded_above() {
            let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert!(hi <= 1.0 + 1e-12, "C = {hi} > 1 at t = {}", times[k]);
        }
        let m = g.amount(p);
        assert!(
            (m - m0).abs() <= 1e-12 * m0.abs().max(1e-300),
            "amount {m} vs {m0} at t = {}",
            times[k]
        );
    }
    sol
}

/// The one-step schemes (they also run on fixed steps).
/// Every scheme, the variable-order BDF and NDF included (adaptive steps only).
fn all_schemes() -> Vec<SolverOptions> {
    let mut v = fixed_schemes().to_vec();
    for scheme in [Scheme::Bdf, Scheme::Ndf] {
        v.push(SolverOptions { scheme, ..v[0] });
    }
    v
}

fn fixed_schemes() -> [SolverOptions; 6] {
    [
        Scheme::BackwardEuler,
        Scheme::CrankNicolson,
        Scheme::TrBdf2,
        Scheme::Sdirk4,
        Scheme::Esdirk4,
        Scheme::Rodas4p,
    ]
    .map(|scheme| SolverOptions {
        scheme,
        rtol: 1e-5,
        atol: 1e-7,
        ..Default::default()
    })
}

#[test]
fn d_contrast_1e4_and_1e6() {
    for a in [1e4, 1e6] {
        let m = Model {
            diffusion: Diffusion::Linear {
                d0: D,
                d1: D * (1.0 + a),
            },
            ..Model::paper(L, D)
        };
        for face in [FaceAverage::Arithmetic, FaceAverage::Harmonic] {
            let m = Model { face, ..m.clone() };
            for opts in all_schemes() {
                check(&m, 200, &[0.1, 1.0, 10.0, 50.0], opts);
            }
        }
    }
}

#[test]
fn d_vanishing_in_a_pure_region() {
    // D = d1 C^2: zero in the large-particle region, a degenerate equation
    // whose front moves at finite speed.
    let m = Model {
        diffusion: Diffusion::Power {
            d0: 0.0,
            d1: 10.0 * D,
            exponent: 2.0,
        },
        ..Model::paper(L, D)
    };
    for face in [FaceAverage::Arithmetic, FaceAverage::Harmonic] {
        let sol = check(
            &Model { face, ..m.clone() },
            300,
            &[1.0, 10.0, 100.0],
            SolverOptions::default(),
        );
        // finite speed of propagation: the far right stays untouched at t = 1 s
        assert!(sol.profiles[0].last().unwrap().abs() < 1e-20);
    }
}

#[test]
fn peclet_up_to_1e4_both_drift_forms() {
    for pe in [1e2, 1e3, 1e4] {
        let u = pe * D / L;
        for scheme in [DriftScheme::Upwind, DriftScheme::ScharfetterGummel] {
            for profile in [
                DriftProfile::Uniform,
                DriftProfile::Gaussian {
                    centre_m: 0.0,
                    width_m: 0.005,
                },
            ] {
                for drift in [
                    Drift::Advective {
                        v_m_s: u,
                        profile: profile.clone(),
                    },
                    Drift::Exchange {
                        u_m_s: u,
                        profile: profile.clone(),
                    },
                    Drift::Advective {
                        v_m_s: -u,
                        profile: profile.clone(),
                    },
                ] {
                    let m = Model {
                        drift,
                        drift_scheme: scheme,
                        ..Model::paper(L, D)
                    };
                    for scheme in [Scheme::TrBdf2, Scheme::Bdf, Scheme::Ndf] {
                        check(
                            &m,
                            200,
                            &[0.1, 1.0, 10.0, 50.0],
                            SolverOptions {
                                scheme,
                                ..Default::default()
                            },
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn one_huge_step_reaches_the_steady_state() {
    // A single fixed step of 1e6 s: an L-stable scheme leaves at most a
    // fraction of order 1/(dt lambda_1) of the slowest mode, lambda_1 = D pi^2 / L^2.
    let lambda1 = D * std::f64::consts::PI.powi(2) / (L * L);
    for opts in all_schemes() {
        if opts.scheme.is_multistep() {
            // adaptive only: its first step is BDF1, the rest as below
            let sol = check(&Model::paper(L, D), 100, &[1e6], opts);
            assert!(sol.profiles[0].iter().all(|c| (c - 0.5).abs() < 1e-6));
            continue;
        }
        let o = SolverOptions {
            dt_fixed_s: Some(1e6),
            ..opts
        };
        let sol = check(&Model::paper(L, D), 100, &[1e6], o);
        for c in &sol.profiles[0] {
            assert!(
                (c - 0.5).abs() < 5.0 / (1e6 * lambda1),
                "{:?}: {c}",
                opts.scheme
            );
        }
        // adaptive steps to the same time: the steady state to tolerance
        let sol = check(&Model::paper(L, D), 100, &[1e6], opts);
        for c in &sol.profiles[0] {
            assert!((c - 0.5).abs() < 1e-6, "{:?}: {c}", opts.scheme);
        }
        assert!(
            sol.stats.steps < 5000,
            "{:?} took {} steps",
            opts.scheme,
            sol.stats.steps
        );
    }
    // uniform advective drift: the balance D C' = v C, C ~ exp(v z / D)
    let v = 10.0 * D / L;
    let m = Model {
        drift: Drift::Advective {
            v_m_s: v,
            profile: DriftProfile::Uniform,
        },
        drift_scheme: DriftScheme::ScharfetterGummel,
        ..Model::paper(L, D)
    };
    let sol = check(
        &m,
        100,
        &[1e6],
        SolverOptions {
            rtol: 1e-9,
            atol: 1e-12,
            ..Default::default()
        },
    );
    let g = Grid::new(L, 100).unwrap();
    let p = &sol.profiles[0];
    // Scharfetter-Gummel is exact for this steady state: the discrete ratio
    // of neighbours is exp(v h / D).
    for i in 1..100 {
        let r = p[i] / p[i - 1];
        assert!((r - (v * g.h() / D).exp()).abs() < 1e-6, "{r}");
    }
    // exchange drift: the steady state balances D C' = u C (1 - C): a logistic front
    let m = Model {
        drift: Drift::Exchange {
            u_m_s: v,
            profile: DriftProfile::Uniform,
        },
        ..Model::paper(L, D)
    };
    let sol = check(
        &m,
        100,
        &[1e6],
        SolverOptions {
            dt_fixed_s: Some(1e6),
            ..Default::default()
        },
    );
    let p = &sol.profiles[0];
    assert!(
        p.windows(2).all(|w| w[1] >= w[0] - 1e-12),
        "monotone front expected"
    );
}

#[test]
fn three_cells_and_1e5_cells() {
    for opts in all_schemes() {
        check(&Model::paper(L, D), 3, &[0.0, 1.0, 50.0, 1e4], opts);
    }
    let sol = check(
        &Model::paper(L, D),
        100_000,
        &[1.0, 10.0],
        SolverOptions {
            rtol: 1e-4,
            atol: 1e-6,
            ..Default::default()
        },
    );
    let ex = StepSolution::paper(L, D).unwrap();
    let g = sol.grid;
    let i = 50_000 + 300; // z = 2.1 mm
    let a = ex.average(g.face(i), g.face(i + 1), 10.0, 1e-15);
    assert!((sol.profiles[1][i] - a).abs() < 1e-4);
}

#[test]
fn steps_far_above_and_below_the_diffusive_time() {
    let tau = L * L / D; // 2227 s
    for opts in fixed_schemes() {
        for dt in [1e-6 * tau, 1e-3 * tau, 10.0 * tau, 1e3 * tau] {
            let t_end = (dt * 50.0).min(1e5);
            let o = SolverOptions {
                dt_fixed_s: Some(dt),
                ..opts
            };
            let sol = check(&Model::paper(L, D), 50, &[t_end.min(dt * 50.0)], o);
            assert!(sol.stats.steps >= 1);
        }
    }
}

/// Regression (found in a review, not an issue): the step-size floor was
/// 1e-15 times the next output time, so that a run with outputs at 1 s and
/// at 1e12 s (`kiln predict --until 1e12`) failed at once from t = 0 with
/// "step size 1e-5 s underflows". The floor is now relative to the current
/// time: every adaptive scheme starts with small steps and reaches the mixed
/// state, and the early output still matches the exact solution.
#[test]
fn a_far_end_time_does_not_starve_the_first_steps() {
    let times = [1.0, 1e8, 1e12];
    let ex = StepSolution::paper(L, D).unwrap();
    for opts in all_schemes() {
        let sol = check(&Model::paper(L, D), 400, &times, opts);
        let g = sol.grid;
        let i = 185; // z = -2.5 mm, where C(1 s) is about 0.89
        let a = ex.average(g.face(i), g.face(i + 1), 1.0, 1e-15);
        assert!(
            (sol.profiles[0][i] - a).abs() < 1e-3,
            "{:?}: C = {} against {a} at t = 1 s",
            opts.scheme,
            sol.profiles[0][i]
        );
        for p in &sol.profiles[1..] {
            let dev = p.iter().map(|c| (c - 0.5).abs()).fold(0.0, f64::max);
            assert!(dev < 1e-6, "{:?}: max |C - 1/2| = {dev:e}", opts.scheme);
        }
    }
}

#[test]
fn nonlinear_with_drift_and_table_forms() {
    let m = Model {
        diffusion: Diffusion::Table {
            c: vec![0.0, 0.3, 0.7, 1.0],
            d: vec![D, 5.0 * D, 0.5 * D, 2.0 * D],
        },
        drift: Drift::Exchange {
            u_m_s: 1e3 * D / L,
            profile: DriftProfile::Table {
                z_m: vec![-0.03, 0.0, 0.03],
                value: vec![0.0, 1.0, 0.2],
            },
        },
        face: FaceAverage::Harmonic,
        ..Model::paper(L, D)
    };
    for opts in all_schemes() {
        check(&m, 150, &[0.5, 5.0, 50.0, 500.0], opts);
    }
    let m = Model {
        diffusion: Diffusion::Exponential { d0: D, beta: 9.0 },
        ..m
    };
    check(&m, 150, &[0.5, 5.0, 50.0], SolverOptions::default());
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let bad = [
        Model {
            diffusion: Diffusion::Constant { d: -1.0 },
            ..Model::paper(L, D)
        },
        Model {
            diffusion: Diffusion::Constant { d: f64::NAN },
            ..Model::paper(L, D)
        },
        Model {
            length_m: 0.0,
            ..Model::paper(L, D)
        },
        Model {
            length_m: -1.0,
            ..Model::paper(L, D)
        },
        Model {
            initial: Initial::Step { interface_m: 1.0 },
            ..Model::paper(L, D)
        },
        Model {
            drift: Drift::Exchange {
                u_m_s: f64::INFINITY,
                profile: DriftProfile::Uniform,
            },
            ..Model::paper(L, D)
        },
    ];
    for m in &bad {
        assert!(
            Solver::new(m, 10, SolverOptions::default()).is_err(),
            "{m:?}"
        );
    }
    let mut s = Solver::new(&Model::paper(L, D), 10, SolverOptions::default()).unwrap();
    assert!(s.solve(&[]).is_err());
    assert!(s.solve(&[f64::NAN]).is_err());
    assert!(s.solve(&[2.0, 1.0]).is_err());
    assert!(Solver::new(&Model::paper(L, D), 0, SolverOptions::default()).is_err());
    assert!(Solver::new(
        &Model::paper(L, D),
        10,
        SolverOptions {
            rtol: -1.0,
            ..Default::default()
        }
    )
    .is_err());
}
