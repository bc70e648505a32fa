//! The counter-flux that builds up, Eq. (building_exchange): conservation
//! and bounds, the convergence of the frozen-amplitude intervals, its
//! limits (tau -> 0 is the steady exchange drift) and its arrested steady
//! state, the logistic interface of width D / |u_inf|.

use kiln_pde::{Diffusion, Drift, DriftProfile, Model, Scheme, Solver, SolverOptions};

const L: f64 = 0.07;
const D: f64 = 3e-6;
const U: f64 = -6e-4;

fn building(tau_s: f64, profile: DriftProfile) -> Model {
    Model {
        diffusion: Diffusion::Constant { d: D },
        drift: Drift::BuildingExchange {
            u_inf_m_s: U,
            tau_s,
            profile,
        },
        ..Model::paper(L, D)
    }
}

fn solve(m: &Model, cells: usize, times: &[f64], opts: SolverOptions) -> Vec<Vec<f64>> {
    Solver::new(m, cells, opts)
        .unwrap()
        .solve(times)
        .unwrap()
        .profiles
}

fn tight() -> SolverOptions {
    SolverOptions {
        rtol: 1e-9,
        atol: 1e-12,
        ..Default::default()
    }
}

fn max_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn conserves_the_amount_and_stays_in_bounds() {
    let times = [1.0, 5.0, 20.0, 50.0, 200.0];
    for scheme in [Scheme::TrBdf2, Scheme::Bdf, Scheme::BackwardEuler] {
        for profile in [
            DriftProfile::Uniform,
            DriftProfile::Gaussian {
                centre_m: 0.0,
                width_m: 0.01,
            },
        ] {
            let m = building(20.0, profile);
            let opts = SolverOptions {
                scheme,
                ..Default::default()
            };
            let mut s = Solver::new(&m, 140, opts).unwrap();
            let sol = s.solve(&times).unwrap();
            let c0 = s.initial().iter().sum::<f64>();
            for row in &sol.profiles {
                assert!((row.iter().sum::<f64>() - c0).abs() < 1e-12 * c0.max(1.0));
                assert!(row.iter().all(|&c| (-1e-12..=1.0 + 1e-12).contains(&c)));
            }
            assert!(sol.stats.steps > 0 && sol.stats.c_min >= -1e-12);
        }
    }
}

#[test]
fn the_frozen_intervals_converge_at_second_order() {
    let m = building(15.0, DriftProfile::Uniform);
    let times = [5.0, 20.0, 50.0];
    let with = |g: f64| {
        solve(
            &m,
            140,
            &times,
            SolverOptions {
                growth_step: g,
                ..tight()
            },
        )
    };
    let reference = with(0.000625);
    let e1 = max_diff(&with(0.04), &reference);
    let e2 = max_diff(&with(0.01), &reference);
    let default = max_diff(&with(SolverOptions::default().growth_step), &reference);
    // a quarter of the step, a sixteenth of the error (second order), within a factor 2
    assert!(e1 / e2 > 8.0, "errors {e1:e}, {e2:e}: ratio {}", e1 / e2);
    assert!(default < 1e-4, "default growth_step: error {default:e}");
}

#[test]
fn a_short_relaxation_time_is_the_steady_exchange_drift() {
    let fast = building(1e-6, DriftProfile::Uniform);
    let steady = Model {
        drift: Drift::Exchange {
            u_m_s: U,
            profile: DriftProfile::Uniform,
        },
        ..fast.clone()
    };
    let times = [2.0, 10.0, 40.0];
    let a = solve(&fast, 140, &times, tight());
    let b = solve(&steady, 140, &times, tight());
    assert!(max_diff(&a, &b) < 1e-6, "{:e}", max_diff(&a, &b));
    // and a long one is nearly pure diffusion at first
    let slow = building(1e6, DriftProfile::Uniform);
    let pure = Model::paper(L, D);
    let a = solve(&slow, 140, &[2.0], tight());
    let b = solve(&pure, 140, &[2.0], tight());
    assert!(max_diff(&a, &b) < 1e-5, "{:e}", max_diff(&a, &b));
}

/// Mixing arrests: the long-time state is the logistic interface
/// `C = 1 / (1 + exp(-u_inf z / D))` (zero total flux), whatever tau.
#[test]
fn mixing_arrests_at_the_logistic_interface() {
    let cells = 1400;
    let m = building(20.0, DriftProfile::Uniform);
    let late = solve(&m, cells, &[300.0, 600.0], tight());
    let h = L / cells as f64;
    let logistic: Vec<f64> = (0..cells)
        .map(|i| {
            let z = -0.5 * L + (i as f64 + 0.5) * h;
            1.0 / (1.0 + (-U * z / D).exp())
        })
        .collect();
    let err = late[1]
        .iter()
        .zip(&logistic)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // upwinding's first-order error, |u| h / (2 D) = 0.5 % here
    assert!(err < 0.01, "steady state off the logistic by {err}");
    // and it is stationary
    let change = late[0]
        .iter()
        .zip(&late[1])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(change < 1e-4, "still changing by {change:e}");
}
