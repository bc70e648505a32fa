//! The erf solution of the infinite cylinder, `C = (1/2) erfc(z / (2 sqrt(D t)))`,
//! fitted by least squares over the early profiles (slice-averaged or at
//! slice centres). The cut-off is found automatically: the last time at
//! which the erf solution still holds at the end caps (its value there
//! departs from the initial one by less than `cap_tolerance`), iterated with
//! the fitted D.

use kiln_pde::exact::{erf as erf_solution, StepSolution};

use crate::data::SliceData;
use crate::error::{FitError, Result};
use crate::gauss_newton;
use crate::norm::Sampling;

/// The result of an erf fit.
#[derive(Debug, Clone)]
pub struct ErfFit {
    /// D in m^2/s.
    pub d_m2_s: f64,
    /// Its standard error, m^2/s.
    pub d_stderr_m2_s: f64,
    /// Residual standard deviation.
    pub sigma: f64,
    /// Points fitted.
    pub points: usize,
    /// The last time used, s.
    pub t_cut_s: f64,
}

/// Fits D over `0 < t <= t_cut`, the cut-off automatic unless `t_cut_s` is given.
pub fn fit(
    data: &SliceData,
    sampling: Sampling,
    d_start_m2_s: f64,
    t_cut_s: Option<f64>,
    cap_tolerance: f64,
) -> Result<ErfFit> {
    let slices = data.c[0].len();
    let l = data.length_m;
    let w = l / slices as f64;
    let z0 = -0.5 * l;
    let run = |d_start: f64, t_cut: f64| -> Result<(gauss_newton::Estimate, usize)> {
        let sel: Vec<usize> = (0..data.times_s.len())
            .filter(|&k| data.times_s[k] > 0.0 && data.times_s[k] <= t_cut)
            .collect();
        if sel.len() < 2 {
            return Err(FitError::NotIdentifiable {
                parameter: "d_cm2_s".into(),
                why: format!(
                    "fewer than 2 profiles with 0 < t <= {t_cut} s, before the end caps are felt"
                ),
            });
        }
        let n = sel.len() * slices;
        let est = gauss_newton::fit("d_cm2_s", n, d_start, |d| {
            let ex = StepSolution::new(l, d, data.interface_m)?;
            let (mut rss, mut jtr, mut jtj) = (0.0, 0.0, 0.0);
            for &k in &sel {
                let t = data.times_s[k];
                for (j, &c) in data.c[k].iter().enumerate() {
                    let (a, b) = (z0 + j as f64 * w, z0 + (j + 1) as f64 * w);
                    let (m, dm) = match sampling {
                        Sampling::SliceAverages => erf_solution::average_dd(&ex, a, b, t),
                        Sampling::PointValues => erf_solution::point_dd(&ex, 0.5 * (a + b), t),
                    };
                    let (r, jj) = (c - m, d * dm);
                    rss += r * r;
                    jtr += jj * r;
                    jtj += jj * jj;
                }
            }
            Ok((rss, jtr, jtj))
        })?;
        Ok((est, n))
    };
    let t_max = data.times_s.iter().copied().fold(0.0, f64::max);
    let (mut t_cut, automatic) = match t_cut_s {
        Some(t) if t.is_finite() && t > 0.0 => (t, false),
        Some(t) => {
            return Err(FitError::Data(format!(
                "t_cut = {t} s: allowed finite and > 0"
            )))
        }
        None => (t_max, true),
    };
    let (mut est, mut n) = run(d_start_m2_s, t_cut)?;
    if automatic {
        for _ in 0..20 {
            let ex = StepSolution::new(l, est.value, data.interface_m)?;
            let new_cut = data
                .times_s
                .iter()
                .copied()
                .filter(|&t| erf_solution::end_cap_deviation(&ex, t) <= cap_tolerance)
                .fold(0.0, f64::max);
            if new_cut == t_cut {
                break;
            }
            t_cut = new_cut;
            (est, n) = run(est.value, t_cut)?;
        }
    }
    Ok(ErfFit {
        d_m2_s: est.value,
        d_stderr_m2_s: est.stderr,
        sigma: est.sigma,
        points: n,
        t_cut_s: t_cut,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_d_from_exact_early_profiles() {
        let ex = StepSolution::paper(0.07, 2.2e-6).unwrap();
        let times: Vec<f64> = (0..=100).map(|k| 0.5 * k as f64).collect();
        let data = SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times.clone(),
            c: times
                .iter()
                .map(|&t| ex.slice_averages(14, t, 1e-14).unwrap())
                .collect(),
        };
        let f = fit(&data, Sampling::SliceAverages, 1e-6, None, 1e-4).unwrap();
        // before the caps are felt the erf solution is exact up to ~cap_tolerance
        assert!(
            (f.d_m2_s / 2.2e-6 - 1.0).abs() < 1e-3,
            "{} with cut {}",
            f.d_m2_s,
            f.t_cut_s
        );
        assert!(f.t_cut_s < 50.0, "cut {}", f.t_cut_s);
    }
}
