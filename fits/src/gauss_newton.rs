//! Damped Gauss-Newton for one positive parameter, in its logarithm.

use crate::error::{FitError, Result};

/// The estimate, its standard error, the residual standard deviation and
/// the iterations taken.
#[derive(Debug, Clone, Copy)]
pub struct Estimate {
    /// The parameter.
    pub value: f64,
    /// Its standard error (from the Jacobian and the residual variance).
    pub stderr: f64,
    /// Residual standard deviation.
    pub sigma: f64,
    /// Iterations.
    pub iterations: usize,
}

/// Minimises the sum of squares over `p = ln x`; `eval(x)` returns
/// `(RSS, J^T r, J^T J)` with `J = d model / d ln x` and `r = data - model`.
/// `name` labels errors, `n` is the number of residuals.
pub fn fit(
    name: &str,
    n: usize,
    x0: f64,
    mut eval: impl FnMut(f64) -> Result<(f64, f64, f64)>,
) -> Result<Estimate> {
    if !(x0.is_finite() && x0 > 0.0) {
        return Err(FitError::Data(format!(
            "starting {name} = {x0}: allowed finite and > 0"
        )));
    }
    let mut p = x0.ln();
    let (mut rss, mut jtr, mut jtj) = eval(p.exp())?;
    let mut it = 0;
    let mut converged = false;
    while it < 60 {
        it += 1;
        if jtj <= 0.0 || !jtj.is_finite() {
            return Err(FitError::NotIdentifiable {
                parameter: name.into(),
                why: "the model does not depend on it at these data (all profiles at t = 0?)"
                    .into(),
            });
        }
        let mut step = jtr / jtj;
        let mut accepted = false;
        for _ in 0..30 {
            let trial = p + step;
            let (r2, a, b) = eval(trial.exp())?;
            if r2 <= rss {
                p = trial;
                (rss, jtr, jtj) = (r2, a, b);
                accepted = true;
                break;
            }
            step *= 0.5;
        }
        if !accepted || step.abs() < 1e-12 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(FitError::NotIdentifiable {
            parameter: name.into(),
            why: format!(
                "Gauss-Newton did not converge in {it} iterations from {x0:e} (last {:e})",
                p.exp()
            ),
        });
    }
    let x = p.exp();
    let sigma2 = rss / (n as f64 - 1.0).max(1.0);
    let se = x * (sigma2 / jtj).sqrt();
    if !se.is_finite() || se > x {
        return Err(FitError::NotIdentifiable {
            parameter: name.into(),
            why: format!("its standard error {se:.3e} exceeds its value {x:.3e}: the data do not determine it"),
        });
    }
    Ok(Estimate {
        value: x,
        stderr: se,
        sigma: sigma2.sqrt(),
        iterations: it,
    })
}
