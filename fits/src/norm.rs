//! The norm method of the paper: `||A(t)||^2 = int_{-L/2}^{0} (C - 1/2)^2 dz`
//! (Eq. sigma) against `sqrt(t)`, and D from the slope.
//!
//! The short-time form, Eq. (short_t), holds for the **squared** norm:
//! `||A||^2 / ||A(0)||^2 = 1 - (4/L) sqrt(2 D t / pi)`, so a line
//! `ratio^2 = a - b sqrt(t)` gives `D = pi b^2 L^2 / 32`. The paper's text
//! applies this to `||A||` itself, which gives a D about four times too
//! small; [`NormFit::d_as_stated_m2_s`] reports that value beside the
//! correct one so the two can be compared.
//!
//! The fit window starts at the first profile and ends, automatically, at
//! the last time before the end caps are felt: where the exact squared norm
//! of the finite cylinder leaves Eq. (short_t) by more than `cap_tolerance`
//! of `||A(0)||^2`, for the D being fitted (iterated to a fixed point); it is
//! then shortened while the data bend away from a straight line (a parabola
//! in sqrt(t) whose quadratic term carries more than `max_bend` of the fall).

use kiln_pde::exact::norm as exact_norm;

use crate::data::SliceData;
use crate::error::{FitError, Result};
use crate::linreg;

/// What the ratios are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// `||A||^2 / ||A(0)||^2`.
    SquaredNorm,
    /// `||A|| / ||A(0)||` (what the paper's Fig. sigma plots).
    Norm,
}

/// Settings of the norm fit.
#[derive(Debug, Clone, Copy)]
pub struct NormOptions {
    /// A fixed window `(t_min, t_max)` in s instead of the automatic one.
    pub window_s: Option<(f64, f64)>,
    /// Largest departure of the exact squared norm from Eq. (short_t),
    /// relative to `||A(0)||^2`, inside the automatic window.
    pub cap_tolerance: f64,
    /// Largest bend of the data inside the automatic window: the quadratic
    /// term's fall over the window relative to the linear one.
    pub max_bend: f64,
}

impl Default for NormOptions {
    fn default() -> Self {
        NormOptions {
            window_s: None,
            cap_tolerance: 2e-3,
            max_bend: 0.1,
        }
    }
}

/// The result of a norm fit.
#[derive(Debug, Clone)]
pub struct NormFit {
    /// D from the squared norm and Eq. (short_t), m^2/s.
    pub d_m2_s: f64,
    /// Its standard error (from the slope's), m^2/s.
    pub d_stderr_m2_s: f64,
    /// D from the paper's text relation (Eq. short_t applied to `||A||`), m^2/s.
    pub d_as_stated_m2_s: f64,
    /// The fitted line `ratio^2 = intercept + slope sqrt(t)`.
    pub line: linreg::Line,
    /// The window used, s.
    pub window_s: (f64, f64),
    /// Whether the window was chosen automatically.
    pub automatic_window: bool,
    /// The relation used, in words.
    pub relation: &'static str,
}

/// `(t, ||A(t)||^2 / ||A(0)||^2)` of slice data; `||A(0)||^2` is the measured
/// one when the data have a profile at t = 0, `L/8` otherwise.
pub fn squared_norm_ratios(data: &SliceData) -> Vec<(f64, f64)> {
    let l = data.length_m;
    let a0 = match data.times_s.iter().position(|&t| t == 0.0) {
        Some(k) => exact_norm::norm_sq_of_profile(l, &data.c[k]),
        None => exact_norm::norm_sq_initial(l),
    };
    data.times_s
        .iter()
        .zip(&data.c)
        .map(|(&t, c)| (t, exact_norm::norm_sq_of_profile(l, c) / a0))
        .collect()
}

/// The norm fit of slice data. Eq. (sigma) and Eq. (short_t) are the
/// paper's for its step at the middle; a step elsewhere is an error that
/// names the methods that take it.
pub fn fit(data: &SliceData, opts: &NormOptions) -> Result<NormFit> {
    if data.interface_m != 0.0 {
        return Err(FitError::Data(format!(
            "the paper's norm method, ||A||^2 = int_(-L/2)^0 (C - 1/2)^2 dz, holds for a step at the middle; this step lies at z_cm = {:.3}: use --method series or fv",
            data.interface_m * 1e2
        )));
    }
    fit_ratios(
        data.length_m,
        &squared_norm_ratios(data),
        Quantity::SquaredNorm,
        opts,
    )
}

/// How the data sample the concentration field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// Averages over each slice (what a DEM slice or an MRI slab measures).
    SliceAverages,
    /// Values at the slice centres.
    PointValues,
}

/// D with the bias of the method removed: the norm method applied to the
/// exact solution (step at z = 0, the same slices, times and window) returns
/// some `D'(D)`; this solves `D'(D) = D_fit` by fixed-point iteration. The
/// bias comes from the slices (a front narrower than a slice barely changes
/// the slice averages) and from the short-time approximation; it is a few
/// per cent for the paper's 14 slices, larger than the statistical error of
/// a long series. Returns `(D, its standard error)` in m^2/s.
pub fn calibrated(data: &SliceData, f: &NormFit, sampling: Sampling) -> Result<(f64, f64)> {
    let slices = data.c[0].len();
    let centres = kiln_pde::grid::slice_centres(data.length_m, slices);
    let opts = NormOptions {
        window_s: Some(f.window_s),
        ..Default::default()
    };
    let mut d = f.d_m2_s;
    for _ in 0..30 {
        let ex = kiln_pde::exact::StepSolution::paper(data.length_m, d)?;
        let c = match sampling {
            Sampling::SliceAverages => data
                .times_s
                .iter()
                .map(|&t| ex.slice_averages(slices, t, 1e-12))
                .collect::<std::result::Result<Vec<_>, _>>()?,
            Sampling::PointValues => data
                .times_s
                .iter()
                .map(|&t| centres.iter().map(|&z| ex.point(z, t, 1e-12)).collect())
                .collect(),
        };
        let synth = SliceData {
            length_m: data.length_m,
            interface_m: data.interface_m,
            times_s: data.times_s.clone(),
            c,
        };
        let g = fit(&synth, &opts)?;
        let r = f.d_m2_s / g.d_m2_s;
        d *= r;
        if (r - 1.0).abs() < 1e-9 {
            break;
        }
    }
    Ok((d, f.d_stderr_m2_s * d / f.d_m2_s))
}

/// The norm fit of given ratios (of the norm or of its square).
pub fn fit_ratios(
    length_m: f64,
    points: &[(f64, f64)],
    quantity: Quantity,
    opts: &NormOptions,
) -> Result<NormFit> {
    if !(length_m.is_finite() && length_m > 0.0) {
        return Err(FitError::Data(format!(
            "length = {length_m} m: allowed a finite length > 0"
        )));
    }
    for &(t, r) in points {
        if !(t.is_finite() && t >= 0.0 && r.is_finite()) {
            return Err(FitError::Data(format!(
                "point (t_s = {t}, ratio = {r}): times must be finite and >= 0, ratios finite"
            )));
        }
    }
    // squared ratios and plain ratios
    let sq: Vec<(f64, f64)> = points
        .iter()
        .map(|&(t, r)| (t, if quantity == Quantity::Norm { r * r } else { r }))
        .collect();
    let pl: Vec<(f64, f64)> = points
        .iter()
        .map(|&(t, r)| {
            (
                t,
                if quantity == Quantity::Norm {
                    r
                } else {
                    r.max(0.0).sqrt()
                },
            )
        })
        .collect();
    let line_in = |pts: &[(f64, f64)], lo: f64, hi: f64| -> Option<linreg::Line> {
        let (x, y): (Vec<f64>, Vec<f64>) = pts
            .iter()
            .filter(|p| p.0 >= lo && p.0 <= hi)
            .map(|p| (p.0.sqrt(), p.1))
            .unzip();
        linreg::fit(&x, &y)
    };
    let t_max_data = sq.iter().map(|p| p.0).fold(0.0, f64::max);
    let d_of = |b: f64| std::f64::consts::PI * b * b * length_m * length_m / 32.0;
    let (lo, mut hi, automatic) = match opts.window_s {
        Some((a, b)) => {
            if !(a.is_finite() && b.is_finite() && a >= 0.0 && b > a) {
                return Err(FitError::Data(format!(
                    "window ({a}, {b}) s: allowed 0 <= t_min < t_max"
                )));
            }
            (a, b, false)
        }
        None => (0.0, t_max_data, true),
    };
    let mut line = line_in(&sq, lo, hi).ok_or_else(|| FitError::NotIdentifiable {
        parameter: "d_cm2_s".into(),
        why: format!("fewer than 3 profiles with distinct times in the window {lo} to {hi} s"),
    })?;
    if automatic {
        for _ in 0..20 {
            if line.slope >= 0.0 {
                break;
            }
            let d = d_of(-line.slope);
            // last data time before the caps are felt at this D
            let a0 = exact_norm::norm_sq_initial(length_m);
            let new_hi = sq
                .iter()
                .map(|p| p.0)
                .filter(|&t| {
                    (exact_norm::norm_sq(length_m, d, t)
                        - exact_norm::norm_sq_short_t(length_m, d, t))
                    .abs()
                        <= opts.cap_tolerance * a0
                })
                .fold(0.0, f64::max);
            if new_hi == hi {
                break;
            }
            hi = new_hi;
            match line_in(&sq, lo, hi) {
                Some(l) => line = l,
                None => {
                    return Err(FitError::NotIdentifiable {
                        parameter: "d_cm2_s".into(),
                        why: format!("the end caps are felt from the first profiles on (fewer than 3 before t = {hi} s): the interface mixed too fast for these sampling times"),
                    })
                }
            }
        }
    }
    if automatic {
        // linearity: shorten the window while the data bend away from a
        // straight line in sqrt(t) (a plateau, a transient): the bend is the
        // quadratic term's share of the fall over the window
        let mut ends: Vec<f64> = sq
            .iter()
            .map(|p| p.0)
            .filter(|&t| t >= lo && t <= hi)
            .collect();
        ends.sort_by(|a, b| b.total_cmp(a));
        ends.dedup();
        for &t_end in &ends {
            let (x, y): (Vec<f64>, Vec<f64>) = sq
                .iter()
                .filter(|p| p.0 >= lo && p.0 <= t_end)
                .map(|p| (p.0.sqrt(), p.1))
                .unzip();
            if x.len() < 5 {
                break;
            }
            let (Some(lin), Some((qa, qb, qc))) =
                (linreg::fit(&x, &y), linreg::fit_quadratic(&x, &y))
            else {
                break;
            };
            let bend = qc.abs() * t_end.sqrt() / lin.slope.abs().max(1e-300);
            // ... and only a bend the noise cannot explain (F test of the
            // quadratic term, F > 10)
            let rss_l: f64 = x
                .iter()
                .zip(&y)
                .map(|(a, b)| (b - lin.intercept - lin.slope * a).powi(2))
                .sum();
            let rss_q: f64 = x
                .iter()
                .zip(&y)
                .map(|(a, b)| (b - qa - qb * a - qc * a * a).powi(2))
                .sum();
            let f_stat = (rss_l - rss_q) / (rss_q / (x.len() as f64 - 3.0)).max(1e-300);
            if bend <= opts.max_bend || f_stat <= 10.0 {
                hi = t_end;
                line = lin;
                break;
            }
        }
    }
    // the short-time form starts at ratio 1: far below it, the profiles
    // were mixed before the data begin
    if line.intercept < 0.5 {
        let first = sq
            .iter()
            .filter(|p| p.0 >= lo)
            .map(|p| p.1)
            .next()
            .unwrap_or(f64::NAN);
        return Err(FitError::NotIdentifiable {
            parameter: "d_cm2_s".into(),
            why: format!(
                "the profiles are already mixed (||A||^2/||A0||^2 = {first:.3e} at the first time, line intercept {:.3e}): D is larger than these sampling times resolve",
                line.intercept
            ),
        });
    }
    if line.slope >= 0.0 || !line.slope.is_finite() {
        return Err(FitError::NotIdentifiable {
            parameter: "d_cm2_s".into(),
            why: format!(
                "the squared norm does not fall with sqrt(t) in {lo} to {hi} s (slope {:.3e})",
                line.slope
            ),
        });
    }
    if line.slope_stderr >= -line.slope {
        return Err(FitError::NotIdentifiable {
            parameter: "d_cm2_s".into(),
            why: format!("the slope {:.3e} is smaller than its standard error {:.3e}: the interface barely moved", line.slope, line.slope_stderr),
        });
    }
    let b = -line.slope;
    let d = d_of(b);
    let stated = line_in(&pl, lo, hi)
        .map(|l| d_of(-l.slope))
        .unwrap_or(f64::NAN);
    Ok(NormFit {
        d_m2_s: d,
        d_stderr_m2_s: 2.0 * d * line.slope_stderr / b,
        d_as_stated_m2_s: stated,
        line,
        window_s: (lo, hi),
        automatic_window: automatic,
        relation: "squared norm, Eq. (short_t): ||A||^2/||A0||^2 = 1 - (4/L) sqrt(2 D t / pi)",
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use kiln_pde::exact::StepSolution;

    fn synthetic(d_cm2_s: f64, slices: usize, times: &[f64]) -> SliceData {
        let ex = StepSolution::paper(0.07, d_cm2_s * 1e-4).unwrap();
        SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times.to_vec(),
            c: times
                .iter()
                .map(|&t| ex.slice_averages(slices, t, 1e-14).unwrap())
                .collect(),
        }
    }

    #[test]
    fn recovers_d_from_exact_slice_averages() {
        let times: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
        let f = fit(&synthetic(0.022, 14, &times), &NormOptions::default()).unwrap();
        let d = f.d_m2_s * 1e4;
        assert!((d - 0.022).abs() < 0.05 * 0.022, "D = {d}");
        // the paper's relation on the norm itself: about four times too small
        let s = f.d_as_stated_m2_s * 1e4;
        assert!(s < 0.4 * d && s > 0.15 * d, "stated {s} vs {d}");
        // the calibrated D removes the bias of 14 slices
        let data = synthetic(0.022, 14, &times);
        let (dc, _) = calibrated(&data, &f, Sampling::SliceAverages).unwrap();
        assert!((dc * 1e4 - 0.022).abs() < 1e-6, "calibrated {}", dc * 1e4);
    }

    #[test]
    fn too_fast_and_too_slow_are_named() {
        // D so large that the caps are felt from the first profile on
        let times: Vec<f64> = (0..=10).map(|k| 5.0 + k as f64).collect();
        let e = fit(&synthetic(5.0, 22, &times), &NormOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("d_cm2_s"), "{e}");
        // the interface does not move: flat, noisy ratios
        let pts: Vec<(f64, f64)> = (0..20)
            .map(|k| (k as f64, 1.0 + if k % 2 == 0 { 1e-3 } else { -1e-3 }))
            .collect();
        let e = fit_ratios(0.07, &pts, Quantity::SquaredNorm, &NormOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("d_cm2_s"), "{e}");
    }
}
