//! The two-compartment model, Eq. (two_compartment): the amount to 1e-12
//! and the bounds, the limit without exchange (the layer diffuses as the
//! plain model does), the mixed long-time state, convergence with the
//! tolerance, and its bad inputs.

use kiln_pde::two_compartment::{CoreModel, CoreSolver};
use kiln_pde::{Model, Scheme, Solver, SolverOptions, Units};

const L: f64 = 0.07;

fn core(k: f64, beta: f64, phi: f64) -> CoreModel {
    CoreModel {
        length_m: L,
        d_m2_s: 3e-6,
        exchange_per_s: k,
        bias: beta,
        core_fraction: phi,
        interface_m: 0.0,
    }
}

fn opts(rtol: f64) -> SolverOptions {
    SolverOptions {
        rtol,
        atol: 1e-3 * rtol,
        ..Default::default()
    }
}

#[test]
fn conserves_the_amount_and_stays_in_bounds() {
    for (k, beta, phi) in [(0.2, 5.0, 0.3), (5.0, 20.0, 0.6), (0.01, 0.5, 0.1)] {
        let mut s = CoreSolver::new(core(k, beta, phi), 140, opts(1e-6)).unwrap();
        let sol = s.solve(&[0.5, 5.0, 50.0, 500.0]).unwrap();
        for row in &sol.profiles {
            let amount: f64 = row.iter().sum::<f64>() / 140.0;
            assert!((amount - 0.5).abs() < 1e-12, "{k} {beta} {phi}: {amount}");
        }
        let st = s.stats();
        assert!(st.c_min >= -1e-12 && st.c_max <= 1.0 + 1e-12, "{st:?}");
    }
}

#[test]
fn without_exchange_the_layer_diffuses_as_the_plain_model() {
    let phi = 0.4;
    let times = [1.0, 10.0, 40.0];
    let c = CoreSolver::new(core(0.0, 3.0, phi), 140, opts(1e-9))
        .unwrap()
        .solve(&times)
        .unwrap();
    let plain = Solver::new(&Model::paper(L, 3e-6), 140, opts(1e-9))
        .unwrap()
        .solve(&times)
        .unwrap();
    let step: Vec<f64> = (0..140).map(|i| if i < 70 { 1.0 } else { 0.0 }).collect();
    for (a, b) in c.profiles.iter().zip(&plain.profiles) {
        for i in 0..140 {
            let layer = (a[i] - phi * step[i]) / (1.0 - phi);
            assert!((layer - b[i]).abs() < 1e-5, "{i}: {layer} vs {}", b[i]);
        }
    }
}

#[test]
fn mixes_in_the_end_and_converges_with_the_tolerance() {
    // long after L^2/D the bed is mixed: C uniform at its mean
    let late = CoreSolver::new(core(0.5, 10.0, 0.5), 70, opts(1e-6))
        .unwrap()
        .solve(&[2e5])
        .unwrap();
    for &c in &late.profiles[0] {
        assert!((c - 0.5).abs() < 1e-4, "{c}");
    }
    let times = [2.0, 20.0];
    let loose = CoreSolver::new(core(0.3, 8.0, 0.4), 140, opts(1e-5))
        .unwrap()
        .solve(&times)
        .unwrap();
    let tight = CoreSolver::new(core(0.3, 8.0, 0.4), 140, opts(1e-10))
        .unwrap()
        .solve(&times)
        .unwrap();
    let err = loose
        .profiles
        .iter()
        .flatten()
        .zip(tight.profiles.iter().flatten())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-3, "rtol 1e-5 against 1e-10: {err}");
    assert!(err > 0.0);
}

#[test]
fn bad_parameters_are_named() {
    for (m, name) in [
        (core(0.3, 8.0, 1.0), "phi"),
        (core(-1.0, 8.0, 0.5), "k_per_s"),
        (core(0.3, 0.0, 0.5), "beta"),
        (
            CoreModel {
                d_m2_s: -1e-6,
                ..core(0.3, 8.0, 0.5)
            },
            "d_cm2_s",
        ),
    ] {
        let e = m.validate(Units::Cgs).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
    let e = CoreSolver::new(
        core(0.3, 8.0, 0.5),
        140,
        SolverOptions {
            scheme: Scheme::Bdf,
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("scheme"), "{e}");
}
