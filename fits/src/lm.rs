//! Small dense least-squares tools shared by the fits: the Gram matrix, a
//! pivoted Gaussian solve, the covariance `s^2 (J^T J)^{-1}`, and
//! Levenberg-Marquardt with a forward-difference Jacobian.
#![allow(clippy::needless_range_loop)] // small dense matrices read clearer with indices

use crate::error::Result;

/// `J^T J` of a Jacobian stored by parameter (one row per parameter).
pub fn gram(jac: &[Vec<f64>]) -> Vec<Vec<f64>> {
    jac.iter()
        .map(|a| {
            jac.iter()
                .map(|b| a.iter().zip(b).map(|(x, z)| x * z).sum())
                .collect()
        })
        .collect()
}

/// Solves `a x = b` by Gaussian elimination with partial pivoting; None when singular.
pub fn solve_dense(a: &[Vec<f64>], b: &[f64]) -> Option<Vec<f64>> {
    let k = b.len();
    let mut m: Vec<Vec<f64>> = a.to_vec();
    let mut r = b.to_vec();
    for c in 0..k {
        let piv = (c..k).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[piv][c].abs() < 1e-300 {
            return None;
        }
        m.swap(c, piv);
        r.swap(c, piv);
        for row in c + 1..k {
            let g = m[row][c] / m[c][c];
            for j in c..k {
                m[row][j] -= g * m[c][j];
            }
            r[row] -= g * r[c];
        }
    }
    let mut x = vec![0.0; k];
    for i in (0..k).rev() {
        let s: f64 = (i + 1..k).map(|j| m[i][j] * x[j]).sum();
        x[i] = (r[i] - s) / m[i][i];
    }
    Some(x)
}

/// `s2 (J^T J)^{-1}` (NaN columns where `J^T J` is singular).
pub fn covariance(jac: &[Vec<f64>], s2: f64) -> Vec<Vec<f64>> {
    let k = jac.len();
    let jtj = gram(jac);
    let mut cov = vec![vec![f64::NAN; k]; k];
    for c in 0..k {
        let mut e = vec![0.0; k];
        e[c] = 1.0;
        if let Some(col) = solve_dense(&jtj, &e) {
            for r in 0..k {
                cov[r][c] = col[r] * s2;
            }
        }
    }
    cov
}

/// The minimum found by [`levenberg_marquardt`].
#[derive(Debug, Clone)]
pub struct Minimum {
    /// Parameters.
    pub p: Vec<f64>,
    /// Residual sum of squares.
    pub rss: f64,
    /// The Jacobian of the model at `p`, one row per parameter.
    pub jac: Vec<Vec<f64>>,
    /// Iterations.
    pub iterations: usize,
    /// Whether the iteration stopped at a minimum (the sum of squares or the
    /// step negligible, or no damped step improving it), not at the
    /// iteration limit.
    pub converged: bool,
}

/// Forward-difference Jacobian of `model` at `p` (predictions `pred`);
/// backward where the forward step leaves the model's range.
fn fd_jacobian<M: FnMut(&[f64], &mut Vec<f64>) -> Result<()>>(
    model: &mut M,
    step: &impl Fn(usize, f64) -> f64,
    p: &[f64],
    pred: &[f64],
    jac: &mut [Vec<f64>],
    trial: &mut Vec<f64>,
) -> Result<()> {
    for i in 0..p.len() {
        let mut h = step(i, p[i]);
        let mut q = p.to_vec();
        q[i] += h;
        if model(&q, trial).is_err() {
            // at the edge of a parameter's range: a backward difference
            h = -h;
            q[i] = p[i] + h;
            model(&q, trial)?;
        }
        for (jv, (a, b)) in jac[i].iter_mut().zip(trial.iter().zip(pred)) {
            *jv = (a - b) / h;
        }
    }
    Ok(())
}

/// Minimises `sum (y - model(p))^2` by Levenberg-Marquardt. `model(p, out)`
/// writes the predictions (an `Err` makes a trial step count as a failure);
/// `step(i, p_i)` is the forward-difference step of parameter i.
pub fn levenberg_marquardt<M: FnMut(&[f64], &mut Vec<f64>) -> Result<()>>(
    p0: Vec<f64>,
    y: &[f64],
    step: impl Fn(usize, f64) -> f64,
    mut model: M,
    max_iterations: usize,
) -> Result<Minimum> {
    let k = p0.len();
    let rss_of = |pred: &[f64]| -> f64 { pred.iter().zip(y).map(|(a, b)| (b - a) * (b - a)).sum() };
    let mut p = p0;
    let mut pred = Vec::with_capacity(y.len());
    let mut trial = Vec::with_capacity(y.len());
    model(&p, &mut pred)?;
    let mut rss = rss_of(&pred);
    let mut jac = vec![vec![0.0; y.len()]; k];
    fd_jacobian(&mut model, &step, &p, &pred, &mut jac, &mut trial)?;
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut done = false;
    while iterations < max_iterations {
        iterations += 1;
        let jtj = gram(&jac);
        let jtr: Vec<f64> = jac
            .iter()
            .map(|j| {
                j.iter()
                    .zip(y.iter().zip(&pred))
                    .map(|(a, (yy, pp))| a * (yy - pp))
                    .sum()
            })
            .collect();
        let (mut improved, mut converged) = (false, false);
        for _ in 0..20 {
            let mut a = jtj.clone();
            for d in 0..k {
                a[d][d] *= 1.0 + lambda;
            }
            let Some(delta) = solve_dense(&a, &jtr) else {
                lambda *= 10.0;
                continue;
            };
            let q: Vec<f64> = p.iter().zip(&delta).map(|(a, b)| a + b).collect();
            if model(&q, &mut trial).is_err() {
                lambda *= 10.0;
                continue;
            }
            let r2 = rss_of(&trial);
            if r2 < rss {
                converged = (rss - r2) < 1e-13 * rss || delta.iter().all(|d| d.abs() < 1e-10);
                p = q;
                std::mem::swap(&mut pred, &mut trial);
                rss = r2;
                lambda = (lambda / 3.0).max(1e-12);
                improved = true;
                break;
            }
            lambda *= 4.0;
        }
        if improved {
            fd_jacobian(&mut model, &step, &p, &pred, &mut jac, &mut trial)?;
        }
        if converged {
            done = true;
            break;
        }
        if !improved {
            // no step improves even at a damping of lambda 4^20: the sum of
            // squares is at its minimum to round-off
            done = true;
            break;
        }
    }
    Ok(Minimum {
        p,
        rss,
        jac,
        iterations,
        converged: done,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock's valley as residuals: (1 - a, 10 (b - a^2)).
    fn rosenbrock(p: &[f64], out: &mut Vec<f64>) -> Result<()> {
        out.clear();
        out.extend([1.0 - p[0], 10.0 * (p[1] - p[0] * p[0])]);
        Ok(())
    }

    #[test]
    fn the_iteration_limit_is_reported_as_not_converged() {
        let y = [0.0, 0.0];
        let step = |_: usize, v: f64| 1e-7 * v.abs().max(1e-3);
        let m = levenberg_marquardt(vec![-1.2, 1.0], &y, step, rosenbrock, 3).unwrap();
        assert!(!m.converged && m.iterations == 3);
        let m = levenberg_marquardt(vec![-1.2, 1.0], &y, step, rosenbrock, 200).unwrap();
        assert!(m.converged, "{} iterations", m.iterations);
        assert!((m.p[0] - 1.0).abs() < 1e-6 && (m.p[1] - 1.0).abs() < 1e-6);
    }
}
