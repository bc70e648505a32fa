//! Trends across runs: D against a parameter (Omega, rho/rho_l, mu) in the
//! forms the paper uses, with standard errors and AIC/BIC for model choice.
#![allow(clippy::needless_range_loop)] // small dense matrices read clearer with indices

use crate::error::{FitError, Result};
use crate::linreg;
use crate::lm;

/// A fitted curve: parameters, standard errors, residual sum of squares and
/// information criteria.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Parameter names.
    pub names: Vec<&'static str>,
    /// Values.
    pub values: Vec<f64>,
    /// Standard errors.
    pub stderr: Vec<f64>,
    /// Residual sum of squares.
    pub rss: f64,
    /// AIC `n ln(RSS/n) + 2k`.
    pub aic: f64,
    /// BIC `n ln(RSS/n) + k ln n`.
    pub bic: f64,
}

impl Curve {
    /// Whether parameter `k` is determined by the points: its value and
    /// standard error finite, and the value farther from zero than two
    /// standard errors (a fit with as many parameters as points, or one
    /// that ran to a bound, is not).
    pub fn determined(&self, k: usize) -> bool {
        let (v, se) = (self.values[k], self.stderr[k]);
        v.is_finite() && se.is_finite() && v.abs() > 2.0 * se
    }
}

fn criteria(rss: f64, n: usize, k: usize) -> (f64, f64) {
    let nf = n as f64;
    let ll = nf * (rss / nf).max(1e-300).ln();
    (ll + 2.0 * k as f64, ll + k as f64 * nf.ln())
}

/// `y = b x` (Hogg's scaling: D proportional to Omega).
pub fn through_origin(x: &[f64], y: &[f64]) -> Result<Curve> {
    let sxx: f64 = x.iter().map(|v| v * v).sum();
    if x.len() < 2 || sxx <= 0.0 {
        return Err(FitError::Data(
            "through-origin line: fewer than 2 points or all x = 0".into(),
        ));
    }
    let b = x.iter().zip(y).map(|(a, c)| a * c).sum::<f64>() / sxx;
    let rss: f64 = x.iter().zip(y).map(|(a, c)| (c - b * a).powi(2)).sum();
    let se = (rss / (x.len() - 1) as f64 / sxx).sqrt();
    let (aic, bic) = criteria(rss, x.len(), 1);
    Ok(Curve {
        names: vec!["slope"],
        values: vec![b],
        stderr: vec![se],
        rss,
        aic,
        bic,
    })
}

/// `y = a + b x`.
pub fn line(x: &[f64], y: &[f64]) -> Result<Curve> {
    let l = linreg::fit(x, y)
        .ok_or_else(|| FitError::Data("line: fewer than 3 points or no spread in x".into()))?;
    let rss = l.sigma * l.sigma * (l.n as f64 - 2.0);
    let (aic, bic) = criteria(rss, x.len(), 2);
    Ok(Curve {
        names: vec!["intercept", "slope"],
        values: vec![l.intercept, l.slope],
        stderr: vec![l.intercept_stderr, l.slope_stderr],
        rss,
        aic,
        bic,
    })
}

/// `y = a + b x + c x^2`.
pub fn quadratic(x: &[f64], y: &[f64]) -> Result<Curve> {
    let (a, b, c) = linreg::fit_quadratic(x, y)
        .ok_or_else(|| FitError::Data("quadratic: fewer than 4 points".into()))?;
    let p = vec![a, b, c];
    let f = |p: &[f64], u: f64| p[0] + p[1] * u + p[2] * u * u;
    let rss: f64 = x.iter().zip(y).map(|(&u, &v)| (v - f(&p, u)).powi(2)).sum();
    let stderr = stderr_from(&jacobian(&p, x, &f), rss, x.len());
    let (aic, bic) = criteria(rss, x.len(), 3);
    Ok(Curve {
        names: vec!["a", "b", "c"],
        values: p,
        stderr,
        rss,
        aic,
        bic,
    })
}

/// `y = d0 + a |x - 1|^b`: D against the density ratio, least mixing at
/// equal densities (the paper's inset "non-linear fit"), by
/// Levenberg-Marquardt from `(min y, fitted slope, 1)`.
pub fn abs_power(x: &[f64], y: &[f64]) -> Result<Curve> {
    if x.len() < 4 {
        return Err(FitError::Data(
            "d0 + a |x - 1|^b: fewer than 4 points".into(),
        ));
    }
    let f = |p: &[f64], u: f64| p[0] + p[1] * (u - 1.0).abs().powf(p[2]);
    let d0 = y.iter().copied().fold(f64::INFINITY, f64::min);
    curve_fit(vec!["d0", "a", "b"], vec![d0, 0.3, 1.5], x, y, f, |p| {
        p[2] > 0.0
    })
}

/// The drift amplitude against the hydrostatic picture of Eq. (pressure):
/// `u = K |rho/rho_l - 1| (1 - exp(-h_d / c))`, from runs at several density
/// ratios and filling depths `h_d` (m); gives the prefactor K and the
/// length c (m). With a single h_d only the product is determined (c is then
/// reported as not identifiable through its standard error).
pub fn hydrostatic(rho_ratio: &[f64], h_d_m: &[f64], u: &[f64]) -> Result<Curve> {
    let n = u.len();
    if n < 3 || rho_ratio.len() != n || h_d_m.len() != n {
        return Err(FitError::Data(format!(
            "hydrostatic fit: {n} runs (need at least 3, with rho_ratio, h_d and u for each)"
        )));
    }
    // x packs (rho, h) per run through its index
    let idx: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let f = |p: &[f64], i: f64| {
        let k = i as usize;
        p[0] * (rho_ratio[k] - 1.0).abs() * (1.0 - (-h_d_m[k] / p[1].abs().max(1e-12)).exp())
    };
    let h_mean = h_d_m.iter().sum::<f64>() / n as f64;
    // K is linear given c: start from its least-squares value
    let g: Vec<f64> = (0..n).map(|k| f(&[1.0, h_mean], k as f64)).collect();
    let k0 = g.iter().zip(u).map(|(a, b)| a * b).sum::<f64>()
        / g.iter().map(|a| a * a).sum::<f64>().max(1e-300);
    let mut c = curve_fit(
        vec!["prefactor", "c_m"],
        vec![k0, h_mean],
        &idx,
        u,
        f,
        |_| true,
    )?;
    c.values[1] = c.values[1].abs();
    Ok(c)
}

/// Least squares of `y = f(p, x)` by Levenberg-Marquardt (`valid` rejects
/// trial parameters), with standard errors and information criteria.
fn curve_fit(
    names: Vec<&'static str>,
    p0: Vec<f64>,
    x: &[f64],
    y: &[f64],
    f: impl Fn(&[f64], f64) -> f64,
    valid: impl Fn(&[f64]) -> bool,
) -> Result<Curve> {
    let start = p0.clone();
    let m = lm::levenberg_marquardt(
        p0,
        y,
        |_, v| 1e-7 * v.abs().max(1e-6),
        |p, out| {
            if !valid(p) {
                return Err(FitError::Data("parameters out of range".into()));
            }
            out.clear();
            out.extend(x.iter().map(|&u| f(p, u)));
            Ok(())
        },
        200,
    )?;
    if !m.converged {
        return Err(FitError::NotIdentifiable {
            parameter: names.join(", "),
            why: format!(
                "Levenberg-Marquardt did not converge in {} iterations from {start:?}",
                m.iterations
            ),
        });
    }
    let stderr = stderr_from(&m.jac, m.rss, x.len());
    let (aic, bic) = criteria(m.rss, x.len(), m.p.len());
    Ok(Curve {
        names,
        values: m.p,
        stderr,
        rss: m.rss,
        aic,
        bic,
    })
}

/// `sqrt(diag(s^2 (J^T J)^-1))`, `s^2 = RSS / (n - k)`.
fn stderr_from(jac: &[Vec<f64>], rss: f64, n: usize) -> Vec<f64> {
    let k = jac.len();
    let cov = lm::covariance(jac, rss / (n as f64 - k as f64).max(1.0));
    (0..k).map(|i| cov[i][i].max(0.0).sqrt()).collect()
}

fn jacobian(p: &[f64], x: &[f64], f: &impl Fn(&[f64], f64) -> f64) -> Vec<Vec<f64>> {
    (0..p.len())
        .map(|i| {
            let h = 1e-7 * p[i].abs().max(1e-6);
            let mut q = p.to_vec();
            q[i] += h;
            x.iter().map(|&u| (f(&q, u) - f(p, u)) / h).collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: the campaign's four density ratios (D lowest at 1, the
    /// same on both sides) ran the exponent to its bound, b = 2e-10 +- 0.93,
    /// and the fit was printed and drawn as if it held.
    #[test]
    fn an_exponent_at_its_bound_is_not_determined() {
        let x = [2.0, 0.5, 1.0, 1.25];
        let y = [0.02913, 0.02939, 0.02723, 0.03113];
        let c = abs_power(&x, &y).unwrap();
        assert!(!c.determined(2), "{:?} +- {:?}", c.values, c.stderr);
    }

    #[test]
    fn recovers_known_curves() {
        let x: Vec<f64> = (0..12).map(|i| 0.3 + 0.25 * i as f64).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|&u| 0.01 + 0.2 * (u - 1.0f64).abs().powf(1.7))
            .collect();
        let c = abs_power(&x, &y).unwrap();
        assert!(c.determined(2), "{:?}", c.stderr);
        assert!(
            (c.values[0] - 0.01).abs() < 1e-6
                && (c.values[1] - 0.2).abs() < 1e-5
                && (c.values[2] - 1.7).abs() < 1e-4,
            "{:?}",
            c.values
        );
        let yq: Vec<f64> = x.iter().map(|&u| 1.0 + 2.0 * u + 0.5 * u * u).collect();
        let q = quadratic(&x, &yq).unwrap();
        assert!((q.values[2] - 0.5).abs() < 1e-9);
        let o = through_origin(&x, &x.iter().map(|u| 3.0 * u).collect::<Vec<_>>()).unwrap();
        assert!((o.values[0] - 3.0).abs() < 1e-12);
        // hydrostatic: runs at three fills and four density ratios
        let (mut r, mut h, mut u) = (vec![], vec![], vec![]);
        for &hd in &[0.01, 0.02, 0.04] {
            for &rr in &[0.5, 0.8, 1.5, 3.0] {
                r.push(rr);
                h.push(hd);
                u.push(0.05 * (rr - 1.0f64).abs() * (1.0 - (-hd / 0.015f64).exp()));
            }
        }
        let hy = hydrostatic(&r, &h, &u).unwrap();
        assert!(
            (hy.values[0] - 0.05).abs() < 1e-6 && (hy.values[1] - 0.015).abs() < 1e-6,
            "{:?}",
            hy.values
        );
    }
}
