//! Self-similar spreading (the issue on arrested mixing): a step keeps
//! sigma^2 ~ t under any D(C), since its solution is a function of
//! z / sqrt(t) (Boltzmann), so no D(C) can make a step's interface arrest;
//! a pulse under D = d1 C^m spreads as the porous-medium equation's
//! Barenblatt solution, sigma^2 ~ t^(2/(m+2)) (anomalous exponents need a
//! pulse, as in Christov & Stone, PNAS 2012).

use kiln_pde::{Diffusion, Initial, Model, Solver, SolverOptions};

const L: f64 = 0.07;
const CELLS: usize = 1400;

fn solve(m: &Model, times: &[f64]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let opts = SolverOptions {
        rtol: 1e-7,
        atol: 1e-10,
        ..Default::default()
    };
    let mut s = Solver::new(m, CELLS, opts).unwrap();
    let sol = s.solve(times).unwrap();
    (sol.grid.centres(), sol.profiles)
}

/// The slope of ln y against ln t.
fn exponent(t: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = t.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

#[test]
fn a_step_spreads_as_sqrt_t_under_any_d_of_c() {
    let h = L / CELLS as f64;
    let times: Vec<f64> = (1..=10).map(|k| 2.0 * k as f64).collect();
    for d in [
        Diffusion::Linear { d0: 0.0, d1: 5e-6 },
        Diffusion::Linear { d0: 5e-6, d1: 5e-7 },
        Diffusion::Power {
            d0: 0.0,
            d1: 5e-6,
            exponent: 2.0,
        },
        Diffusion::Exponential {
            d0: 5e-7,
            beta: 2.0,
        },
    ] {
        let m = Model {
            diffusion: d.clone(),
            ..Model::paper(L, 1e-6)
        };
        let (z, c) = solve(&m, &times);
        // the crossed mass M(t) = int_0 C dz, sigma^2 ~ M^2
        let m2: Vec<f64> = c
            .iter()
            .map(|row| {
                let m: f64 = z
                    .iter()
                    .zip(row)
                    .filter(|(z, _)| **z > 0.0)
                    .map(|(_, c)| c * h)
                    .sum();
                m * m
            })
            .collect();
        let alpha = exponent(&times, &m2);
        assert!((alpha - 1.0).abs() < 5e-3, "{d:?}: alpha = {alpha}");
    }
}

#[test]
fn a_pulse_under_d_proportional_to_c_to_the_m_spreads_as_barenblatt() {
    let h = L / CELLS as f64;
    for (m_exp, times) in [
        (1.0, [25.0, 50.0, 100.0, 200.0]),
        (2.0, [250.0, 500.0, 1000.0, 2000.0]),
    ] {
        let w = 1e-3;
        let m = Model {
            diffusion: Diffusion::Power {
                d0: 0.0,
                d1: 5e-6,
                exponent: m_exp,
            },
            initial: Initial::Profile {
                z_m: vec![-0.5 * L, -w - 1e-6, -w, w, w + 1e-6, 0.5 * L],
                c: vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0],
            },
            ..Model::paper(L, 1e-6)
        };
        let (z, c) = solve(&m, &times);
        let var: Vec<f64> = c
            .iter()
            .map(|row| {
                let mass: f64 = row.iter().map(|c| c * h).sum();
                z.iter().zip(row).map(|(z, c)| z * z * c * h).sum::<f64>() / mass
            })
            .collect();
        // the front has not reached the end caps
        assert!(c.last().unwrap()[0] < 1e-12, "m = {m_exp}");
        let alpha = exponent(&times, &var);
        let want = 2.0 / (m_exp + 2.0);
        eprintln!("m = {m_exp}: alpha = {alpha}, Barenblatt {want}");
        assert!(
            (alpha - want).abs() < 5e-3,
            "m = {m_exp}: alpha = {alpha}, want {want}"
        );
    }
}
