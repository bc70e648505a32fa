//! Least squares of the exact step solution (Eq. Axial:eq_profile and its
//! image form, slice-averaged or at slice centres) over all profiles: one
//! parameter, D, by Gauss-Newton in ln D with the analytic derivative.
//!
//! Standard error from the Jacobian and the residual variance,
//! `var(D) = s^2 / sum (dC/dD)^2`, `s^2 = RSS / (n - 1)`. Profiles in time
//! are correlated, so this error is optimistic when the residuals are not
//! white; [`crate::uncertainty::block_bootstrap_params`] with a block length
//! from [`residuals`] ([`crate::uncertainty::block_length`]) measures the
//! spread with the correlation kept.

use kiln_pde::exact::StepSolution;

use crate::data::SliceData;
use crate::error::Result;
use crate::norm::Sampling;

/// The result of a series fit.
#[derive(Debug, Clone)]
pub struct SeriesFit {
    /// D in m^2/s.
    pub d_m2_s: f64,
    /// Its standard error, m^2/s.
    pub d_stderr_m2_s: f64,
    /// Residual standard deviation.
    pub sigma: f64,
    /// Points fitted.
    pub points: usize,
    /// Gauss-Newton iterations.
    pub iterations: usize,
}

/// Fits D; `d_start_m2_s` is the first guess (the norm method's D is a good one).
pub fn fit(data: &SliceData, sampling: Sampling, d_start_m2_s: f64) -> Result<SeriesFit> {
    let slices = data.c[0].len();
    let n_pts = slices * data.times_s.len();
    let mut buf = vec![(0.0, 0.0); slices];
    let eval = |d: f64, buf: &mut [(f64, f64)]| -> Result<(f64, f64, f64)> {
        // (RSS, J^T r, J^T J) with J = dC/d(ln D) = D dC/dD
        let ex = StepSolution::new(data.length_m, d, data.interface_m)?;
        let (mut rss, mut jtr, mut jtj) = (0.0, 0.0, 0.0);
        for (&t, row) in data.times_s.iter().zip(&data.c) {
            match sampling {
                Sampling::SliceAverages => ex.slice_averages_dd(t, 1e-11, buf),
                Sampling::PointValues => ex.slice_centres_dd(t, 1e-11, buf),
            }
            for (&(m, dm), &c) in buf.iter().zip(row) {
                let r = c - m;
                let j = d * dm;
                rss += r * r;
                jtr += j * r;
                jtj += j * j;
            }
        }
        Ok((rss, jtr, jtj))
    };
    let e = crate::gauss_newton::fit("d_cm2_s", n_pts, d_start_m2_s, |d| eval(d, &mut buf))?;
    // Mixed before the data: if even the first profile after t = 0 departs
    // from the uniform state by less than three noise levels at the fitted
    // D, the data only bound D from below.
    if let Some(&t1) = data.times_s.iter().find(|&&t| t > 0.0) {
        let ex = StepSolution::new(data.length_m, e.value, data.interface_m)?;
        let mut first = vec![(0.0, 0.0); slices];
        match sampling {
            Sampling::SliceAverages => ex.slice_averages_dd(t1, 1e-11, &mut first),
            Sampling::PointValues => ex.slice_centres_dd(t1, 1e-11, &mut first),
        }
        let mean = first.iter().map(|p| p.0).sum::<f64>() / slices as f64;
        let signal = first.iter().map(|p| (p.0 - mean).abs()).fold(0.0, f64::max);
        if signal < 3.0 * e.sigma {
            return Err(crate::error::FitError::NotIdentifiable {
                parameter: "d_cm2_s".into(),
                why: format!(
                    "the profiles are mixed from t = {t1} s on (largest departure from uniform {signal:.2e} against noise {:.2e}): D is larger than about {:.3} cm^2/s but not determined",
                    e.sigma,
                    e.value * 1e4
                ),
            });
        }
    }
    Ok(SeriesFit {
        d_m2_s: e.value,
        d_stderr_m2_s: e.stderr,
        sigma: e.sigma,
        points: n_pts,
        iterations: e.iterations,
    })
}

/// Residuals `c - C(z, t; D)` of the exact step solution at `d_m2_s`, per
/// profile (in the data's order) and slice.
pub fn residuals(data: &SliceData, sampling: Sampling, d_m2_s: f64) -> Result<Vec<Vec<f64>>> {
    let ex = StepSolution::new(data.length_m, d_m2_s, data.interface_m)?;
    let mut buf = vec![(0.0, 0.0); data.c[0].len()];
    Ok(data
        .times_s
        .iter()
        .zip(&data.c)
        .map(|(&t, row)| {
            match sampling {
                Sampling::SliceAverages => ex.slice_averages_dd(t, 1e-11, &mut buf),
                Sampling::PointValues => ex.slice_centres_dd(t, 1e-11, &mut buf),
            }
            row.iter().zip(&buf).map(|(c, m)| c - m.0).collect()
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_d_exactly_from_exact_data() {
        let ex = StepSolution::paper(0.07, 2.2e-6).unwrap();
        let times: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
        let data = SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times.clone(),
            c: times
                .iter()
                .map(|&t| ex.slice_averages(14, t, 1e-14).unwrap())
                .collect(),
        };
        let f = fit(&data, Sampling::SliceAverages, 1.0e-6).unwrap();
        assert!((f.d_m2_s / 2.2e-6 - 1.0).abs() < 1e-9, "{}", f.d_m2_s);
    }
}
