//! How the interface grows, measured without assuming a model of it, and
//! how far a constant D depends on the fit window.
//!
//! **Width.** The mass of small particles that has crossed the initial
//! interface at `z_s` (z = 0 for the paper's half fill), `M(t) =
//! int_{z_s}^{L/2} C dz` (small particles start on the left; slice
//! averages give the integral exactly, and the exact solution is sampled
//! as the data are, slice averages or centre values), is mapped to the
//! time-like variable `tau = D t` of the finite-cylinder step solution with
//! the same crossed mass, `M_exact(tau) = M(t)`, and `sigma^2 = 2 tau`. For
//! normal diffusion with constant D, `tau = D t` exactly at every time, end
//! caps included; on an infinite cylinder `M = sigma / sqrt(2 pi)`, the
//! relation the issue's `sigma^2 = 2 pi M^2` uses. For a step and any D(C)
//! the profile is a function of `z / sqrt(t)` (Boltzmann), so `sigma^2 ~ t`
//! as well until the end caps are felt.
//!
//! **Growth exponent.** On a window `[t_a, t_b]`, `alpha` is the slope of
//! `ln sigma^2` against `ln (t - t0)` (1 for normal diffusion, below 1 when
//! mixing slows down, 0 when it arrests), and the local
//! `D = (1/2) d sigma^2 / dt` is the slope of `tau` against `t`, both by
//! least squares with a moving-block bootstrap over time for their errors.
//! t0, the flow's start (a drum's bed needs part of a revolution to flow),
//! is where the first window's line `tau = D (t - t0)` crosses zero, taken
//! only where it is positive by more than twice its standard error (the
//! line's intercept and slope by the delta method): an extrapolation that
//! noise alone moves off zero would bias every alpha and constant D after
//! it. The errors are the bootstrap's, never below the line's own (a
//! bootstrap of a few profiles understates them).
//!
//! **Window stability.** A constant D (the exact series, [`crate::series`])
//! fitted on `[0, T_k]` for growing `T_k`, with bootstrap errors; it
//! depends on the window when two windows' D differ by more than twice
//! their combined standard error.

use kiln_pde::exact::StepSolution;

use crate::data::SliceData;
use crate::error::{FitError, Result};
use crate::linreg;
use crate::norm::Sampling;
use crate::uncertainty::block_bootstrap_params;

/// The crossed mass `M(t) = int_{z_s}^{L/2} C dz` per profile, m, about
/// the initial step `z_s = data.interface_m`: each slice's value times
/// its length right of z_s (exact for slice averages when z_s is a face).
pub fn crossed_mass(data: &SliceData) -> Vec<f64> {
    data.c
        .iter()
        .map(|row| mass_right_of(row, data.length_m, data.interface_m))
        .collect()
}

/// `sum_k c_k |[a_k, b_k] right of z_s|` over the slices `[a_k, b_k]` of
/// a drum of length `length_m`.
fn mass_right_of(row: &[f64], length_m: f64, zs: f64) -> f64 {
    let h = length_m / row.len().max(1) as f64;
    row.iter()
        .enumerate()
        .map(|(k, &c)| {
            let (a, b) = (
                -0.5 * length_m + k as f64 * h,
                -0.5 * length_m + (k + 1) as f64 * h,
            );
            c * (b.max(zs) - a.max(zs))
        })
        .sum()
}

/// The crossed mass of the exact step solution `s` (D = 1) at `tau = D t`,
/// sampled as the data are (`slices` slice averages or centre values) and
/// summed as [`crossed_mass`] sums them: the same sum of normal diffusion
/// gives `tau = D t` whatever the sampling (point values at slice centres
/// miss a front narrower than a slice, and a slice straddling z_s is not
/// split by its average).
fn exact_mass(s: &StepSolution, slices: usize, sampling: Sampling, tau: f64) -> Result<f64> {
    let row = match sampling {
        Sampling::SliceAverages => s.slice_averages(slices, tau, 1e-13)?,
        Sampling::PointValues => kiln_pde::grid::slice_centres(s.length_m, slices)
            .iter()
            .map(|&z| s.point(z, tau, 1e-13))
            .collect(),
    };
    Ok(mass_right_of(&row, s.length_m, s.interface_m))
}

/// `tau = D t` of the finite-cylinder step solution from `interface_m`
/// whose crossed mass, sampled on `slices` slices as `sampling` says, is
/// `m` (None when `m` is outside `(M_step, M_mixed)`, the unmixed and the
/// mixed ends, within 1e-9 L: `M_step` 0 for a step on a face, `M_mixed`
/// `(L/2 - z_s) (z_s + L/2) / L` then, L/4 for the half fill).
pub fn equivalent_tau(
    length_m: f64,
    interface_m: f64,
    slices: usize,
    sampling: Sampling,
    m: f64,
) -> Result<Option<f64>> {
    let s = StepSolution::new(length_m, 1.0, interface_m)?;
    let fill = crate::data::fill_fraction(length_m, interface_m);
    let (unmixed, mixed) = (
        exact_mass(&s, slices, sampling, 0.0)?,
        mass_right_of(&vec![fill; slices.max(1)], length_m, interface_m),
    );
    if !(m > unmixed + 1e-9 * length_m && m < mixed - 1e-9 * length_m) {
        return Ok(None);
    }
    // M(tau) increases from the step's to the mixed state's: bisection in
    // ln tau
    let (mut lo, mut hi) = (
        (1e-16 * length_m * length_m).ln(),
        (1e3 * length_m * length_m).ln(),
    );
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if exact_mass(&s, slices, sampling, mid.exp())? < m {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 {
            break;
        }
    }
    Ok(Some((0.5 * (lo + hi)).exp()))
}

/// The interface's width per profile.
#[derive(Debug, Clone)]
pub struct Width {
    /// Times, s (those with a defined width: crossed mass inside `(0, L/4)`).
    pub times_s: Vec<f64>,
    /// `sigma^2 = 2 tau`, m^2.
    pub sigma2_m2: Vec<f64>,
}

/// The width of every profile with `t > 0` whose crossed mass defines one,
/// the data sampled as `sampling` says.
pub fn width(data: &SliceData, sampling: Sampling) -> Result<Width> {
    let m = crossed_mass(data);
    let slices = data.c.first().map_or(0, Vec::len);
    let (mut times_s, mut sigma2_m2) = (vec![], vec![]);
    for (&t, &mk) in data.times_s.iter().zip(&m) {
        if t > 0.0 {
            if let Some(tau) =
                equivalent_tau(data.length_m, data.interface_m, slices, sampling, mk)?
            {
                times_s.push(t);
                sigma2_m2.push(2.0 * tau);
            }
        }
    }
    Ok(Width { times_s, sigma2_m2 })
}

/// Growth of the interface on one window.
#[derive(Debug, Clone)]
pub struct WindowGrowth {
    /// The window, s.
    pub window_s: (f64, f64),
    /// The flow's start, from the first window's width growing as
    /// D (t - t0); alpha is the exponent in t - t0. Zero where the line's
    /// crossing is not positive by twice its standard error.
    pub t0_s: f64,
    /// The crossing's standard error, s (delta method on the first
    /// window's line; 0 without one).
    pub t0_stderr_s: f64,
    /// Profiles in it.
    pub profiles: usize,
    /// The exponent of `sigma^2 ~ t^alpha`.
    pub alpha: f64,
    /// Its standard error (the bootstrap's where it ran, but not below the
    /// line's).
    pub alpha_stderr: f64,
    /// The local D = (1/2) d sigma^2 / dt, m^2/s.
    pub d_local_m2_s: f64,
    /// Its standard error, m^2/s.
    pub d_local_stderr_m2_s: f64,
}

/// Block-bootstrap resamples of the diagnostics that `kiln fit` reports
/// unasked and that the choice of a reduced model reads.
pub const DIAGNOSTIC_RESAMPLES: usize = 32;

/// How many standard errors (at least [`ALPHA_STDERR_FLOOR`] each) alpha
/// must lie below 1 for a window to be called slower than normal
/// diffusion: a window of a noisy field lies below 1 by twice its error
/// about once in forty, and a field has four windows.
pub const SLOWER_BY_STDERRS: f64 = 3.0;

/// The least standard error of alpha [`WindowGrowth::slower_than_normal`]
/// counts with: a bootstrap of a smooth field can report a tiny one.
pub const ALPHA_STDERR_FLOOR: f64 = 0.02;

impl WindowGrowth {
    /// The interface grows more slowly than normal diffusion on this window:
    /// `alpha < 1 - 3 max(se, 0.02)`. For a step no D(C) does that (its
    /// solution is a function of `z / sqrt(t)`, so `alpha = 1`).
    pub fn slower_than_normal(&self) -> bool {
        self.alpha < 1.0 - SLOWER_BY_STDERRS * self.alpha_stderr.max(ALPHA_STDERR_FLOOR)
    }
}

/// `alpha` and the local D on each window that holds at least three
/// widths, with moving-block bootstrap errors (`resamples` of blocks of
/// `block` profiles; 0 resamples: the lines' own errors).
pub fn growth_on_windows(
    data: &SliceData,
    sampling: Sampling,
    windows_s: &[(f64, f64)],
    block: usize,
    resamples: usize,
    seed: u64,
) -> Result<Vec<WindowGrowth>> {
    let w = width(data, sampling)?;
    // a resample holds profiles of the data: their widths are looked up
    let sigma2_at = |t: f64| -> Option<f64> {
        w.times_s
            .iter()
            .position(|&s| s == t)
            .map(|k| w.sigma2_m2[k])
    };
    let fit_window = |times: &[f64], a: f64, b: f64, t0: f64| -> Result<[f64; 4]> {
        let pts: Vec<(f64, f64)> = times
            .iter()
            .filter(|&&t| t >= a - 1e-9 && t <= b + 1e-9 && t > t0 + 1e-9)
            .filter_map(|&t| sigma2_at(t).map(|s| (t, s)))
            .collect();
        let distinct = {
            let mut t: Vec<f64> = pts.iter().map(|p| p.0).collect();
            t.dedup();
            t.len()
        };
        if distinct < 3 {
            return Err(FitError::NotIdentifiable {
                parameter: "alpha".into(),
                why: format!(
                    "{distinct} profiles with a width in the window {a} to {b} s: at least 3 are needed"
                ),
            });
        }
        let lx: Vec<f64> = pts.iter().map(|p| (p.0 - t0).ln()).collect();
        let ly: Vec<f64> = pts.iter().map(|p| p.1.ln()).collect();
        let none = || FitError::NotIdentifiable {
            parameter: "alpha".into(),
            why: format!("no spread in time in the window {a} to {b} s"),
        };
        let g = linreg::fit(&lx, &ly).ok_or_else(none)?;
        let x: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let y: Vec<f64> = pts.iter().map(|p| 0.5 * p.1).collect();
        let d = linreg::fit(&x, &y).ok_or_else(none)?;
        Ok([g.slope, g.slope_stderr, d.slope, d.slope_stderr])
    };
    // the flow's start t0 from the first window, where the width grows
    // as D (t - t0): alpha is measured in t - t0 (a late start would
    // otherwise read as a fast growth at early times)
    let (t0, t0_se) = windows_s
        .first()
        .and_then(|&(a, b)| {
            let pts: Vec<(f64, f64)> = w
                .times_s
                .iter()
                .zip(&w.sigma2_m2)
                .filter(|(&t, _)| t >= a - 1e-9 && t <= b + 1e-9)
                .map(|(&t, &s)| (t, 0.5 * s))
                .collect();
            let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            linreg::fit(&x, &y)
        })
        .filter(|l| l.slope > 0.0)
        .map(|l| {
            // t0 = -a / b: var = (var_a + t0^2 var_b + 2 t0 cov_ab) / b^2
            let t0 = -l.intercept / l.slope;
            let cov = l.correlation * l.intercept_stderr * l.slope_stderr;
            let var =
                (l.intercept_stderr.powi(2) + t0 * t0 * l.slope_stderr.powi(2) + 2.0 * t0 * cov)
                    / (l.slope * l.slope);
            (t0, var.max(0.0).sqrt())
        })
        .filter(|&(t0, se)| t0 > 2.0 * se && windows_s.first().is_some_and(|w| t0 < w.1))
        .unwrap_or((0.0, 0.0));
    let mut out = vec![];
    for &(a, b) in windows_s {
        // a window without three widths (mixed, or unmixed) is left out
        let Ok(f) = fit_window(&data.times_s, a, b, t0) else {
            continue;
        };
        let profiles = w
            .times_s
            .iter()
            .filter(|&&t| t >= a - 1e-9 && t <= b + 1e-9 && t > t0 + 1e-9)
            .count();
        let (mut alpha_se, mut d_se) = (f[1], f[3]);
        if resamples >= 2 {
            // blocks of at most a third of the window's profiles
            let m = data.times_s.len() - usize::from(data.times_s.first() == Some(&0.0));
            if let Ok(bs) = block_bootstrap_params(
                data,
                &["alpha", "d_local_m2_s"],
                block.clamp(1, (profiles / 3).max(1)).min(m.max(1)),
                resamples,
                seed,
                |s| fit_window(&s.times_s, a, b, t0).map(|g| vec![g[0], g[2]]),
            ) {
                alpha_se = bs.stderr[0].max(f[1]);
                d_se = bs.stderr[1].max(f[3]);
            }
        }
        out.push(WindowGrowth {
            window_s: (a, b),
            t0_s: t0,
            t0_stderr_s: t0_se,
            profiles,
            alpha: f[0],
            alpha_stderr: alpha_se,
            d_local_m2_s: f[2],
            d_local_stderr_m2_s: d_se,
        });
    }
    Ok(out)
}

/// Windows of the growth: octaves of the data's last time, from its first
/// positive time (`[t1, T/8], [T/8, T/4], [T/4, T/2], [T/2, T]`), those that
/// hold at least 4 profiles.
pub fn octave_windows(times_s: &[f64]) -> Vec<(f64, f64)> {
    let t_end = times_s.last().copied().unwrap_or(0.0);
    let t1 = times_s.iter().copied().find(|&t| t > 0.0).unwrap_or(0.0);
    let edges = [t1, t_end / 8.0, t_end / 4.0, t_end / 2.0, t_end];
    edges
        .windows(2)
        .map(|e| (e[0].max(t1), e[1]))
        .filter(|&(a, b)| {
            b > a
                && times_s
                    .iter()
                    .filter(|&&t| t >= a - 1e-9 && t <= b + 1e-9)
                    .count()
                    >= 4
        })
        .collect()
}

/// A constant D fitted on one window `[0, T]`.
#[derive(Debug, Clone)]
pub struct WindowD {
    /// The window's end T, s.
    pub t_end_s: f64,
    /// D, m^2/s.
    pub d_m2_s: f64,
    /// Its standard error (the bootstrap's where it ran, not below the Jacobian's), m^2/s.
    pub d_stderr_m2_s: f64,
}

/// The window dependence of a constant D.
#[derive(Debug, Clone)]
pub struct WindowStability {
    /// D on each window `[0, T_k]`.
    pub windows: Vec<WindowD>,
    /// The largest difference between two windows' D in their combined
    /// standard errors.
    pub worst_z: f64,
    /// Whether D depends on the window beyond its errors (`worst_z > 2`).
    pub depends_on_window: bool,
    /// The flow's start the fits assumed, s.
    pub t0_s: f64,
}

impl WindowStability {
    /// In words, for a report.
    pub fn describe(&self) -> String {
        let list: Vec<String> = self
            .windows
            .iter()
            .map(|w| {
                format!(
                    "{:.4} +- {:.4} on 0-{} s",
                    w.d_m2_s * 1e4,
                    w.d_stderr_m2_s * 1e4,
                    w.t_end_s
                )
            })
            .collect();
        format!(
            "constant D (exact series{}) on growing windows: {} cm^2/s; {}",
            if self.t0_s > 0.0 {
                format!(", the flow starting at t0 = {:.2} s", self.t0_s)
            } else {
                String::new()
            },
            list.join(", "),
            if self.depends_on_window {
                format!(
                    "D depends on the fit window beyond its error ({:.1} combined standard errors apart): report D with its window; a model with constant D does not describe these data at every time",
                    self.worst_z
                )
            } else {
                format!(
                    "D does not depend on the window beyond its error (at most {:.1} combined standard errors apart)",
                    self.worst_z
                )
            }
        )
    }
}

/// Constant D (the exact series) on the windows `[0, T]` for each `T` of
/// `t_ends_s`, the flow starting at `t0_s` (the profiles after it, on the
/// clock t - t0), with block-bootstrap errors when `resamples >= 2`.
pub fn window_stability(
    data: &SliceData,
    sampling: Sampling,
    t_ends_s: &[f64],
    t0_s: f64,
    block: usize,
    resamples: usize,
    seed: u64,
) -> Result<WindowStability> {
    let mut windows = vec![];
    for &t_end in t_ends_s {
        let keep: Vec<usize> = (0..data.times_s.len())
            .filter(|&k| {
                data.times_s[k] <= t_end + 1e-9
                    && (data.times_s[k] > t0_s + 1e-9 || data.times_s[k] == 0.0)
            })
            .collect();
        let sub = SliceData {
            length_m: data.length_m,
            interface_m: data.interface_m,
            times_s: keep
                .iter()
                .map(|&k| (data.times_s[k] - t0_s).max(0.0))
                .collect(),
            c: keep.iter().map(|&k| data.c[k].clone()).collect(),
        };
        // a window needs four profiles after the start to weigh against another
        if sub.times_s.iter().filter(|&&t| t > 0.0).count() < 4 {
            continue;
        }
        let d0 = windows.last().map_or(2e-6, |w: &WindowD| w.d_m2_s);
        let Ok(f) = crate::series::fit(&sub, sampling, d0) else {
            continue;
        };
        let mut se = f.d_stderr_m2_s;
        let m = sub.times_s.len() - usize::from(sub.times_s.first() == Some(&0.0));
        if resamples >= 2 && m >= 3 {
            if let Ok(b) = block_bootstrap_params(
                &sub,
                &["d_cm2_s"],
                block.clamp(1, (m / 3).max(1)),
                resamples,
                seed,
                |s| crate::series::fit(s, sampling, f.d_m2_s).map(|g| vec![g.d_m2_s]),
            ) {
                // (not below the Jacobian's: a bootstrap of a few
                // profiles understates the error)
                se = b.stderr[0].max(f.d_stderr_m2_s);
            }
        }
        windows.push(WindowD {
            t_end_s: t_end,
            d_m2_s: f.d_m2_s,
            d_stderr_m2_s: se,
        });
    }
    if windows.len() < 2 {
        return Err(FitError::NotIdentifiable {
            parameter: "d_cm2_s".into(),
            why: format!(
                "a constant D could be fitted on {} of the windows ending at {t_ends_s:?} s: at least 2 are needed",
                windows.len()
            ),
        });
    }
    let mut worst_z: f64 = 0.0;
    for (i, a) in windows.iter().enumerate() {
        for b in &windows[i + 1..] {
            // (a floor for exact data, whose errors are round-off)
            let se = a
                .d_stderr_m2_s
                .hypot(b.d_stderr_m2_s)
                .max(1e-9 * a.d_m2_s.abs().max(b.d_m2_s.abs()));
            if se > 0.0 {
                worst_z = worst_z.max((a.d_m2_s - b.d_m2_s).abs() / se);
            }
        }
    }
    Ok(WindowStability {
        windows,
        worst_z,
        depends_on_window: worst_z > 2.0,
        t0_s,
    })
}

/// Both diagnostics of a field, as `kiln fit` reports them unasked.
#[derive(Debug, Clone)]
pub struct Diagnostics {
    /// alpha and the local D on octave windows (empty with too few profiles).
    pub growth: Vec<WindowGrowth>,
    /// The window dependence of a constant D (None with too few profiles).
    pub stability: Option<WindowStability>,
    /// Profiles per bootstrap block.
    pub block: usize,
    /// Bootstrap resamples.
    pub resamples: usize,
}

/// [`growth_on_windows`] on the octave windows, with a block bootstrap of
/// `resamples` (the block from the constant-D series fit's residuals), and
/// the block: the growth [`diagnostics`] reports.
pub fn growth(
    data: &SliceData,
    sampling: Sampling,
    resamples: usize,
    seed: u64,
) -> (Vec<WindowGrowth>, usize) {
    let block = crate::series::fit(data, sampling, 2e-6)
        .and_then(|f| crate::series::residuals(data, sampling, f.d_m2_s))
        .map(|r| crate::uncertainty::block_length(&r))
        .unwrap_or(1);
    let g = growth_on_windows(
        data,
        sampling,
        &octave_windows(&data.times_s),
        block,
        resamples,
        seed,
    )
    .unwrap_or_default();
    (g, block)
}

/// The growth on the last octave `[T/2, T]` of the data (T its last time),
/// as [`growth`] measures it; None where that window holds too few widths.
pub fn growth_at_end(
    data: &SliceData,
    sampling: Sampling,
    resamples: usize,
    seed: u64,
) -> Option<WindowGrowth> {
    let t_end = data.times_s.last().copied()?;
    growth(data, sampling, resamples, seed).0.pop().filter(|w| {
        (w.window_s.1 - t_end).abs() < 1e-9 && (w.window_s.0 - 0.5 * t_end).abs() < 1e-9
    })
}

/// [`growth`] and [`window_stability`] on
/// `[0, T/4]`, `[0, T/2]` and `[0, T]` with the flow's start t0 that the
/// growth found, with a block bootstrap of `resamples` (the block from the
/// constant-D fit's residuals); what the data do not allow is left out.
pub fn diagnostics(
    data: &SliceData,
    sampling: Sampling,
    resamples: usize,
    seed: u64,
) -> Diagnostics {
    let t_end = data.times_s.last().copied().unwrap_or(0.0);
    let (growth, block) = growth(data, sampling, resamples, seed);
    let t0 = growth.first().map_or(0.0, |w| w.t0_s);
    let stability = window_stability(
        data,
        sampling,
        &[t_end / 4.0, t_end / 2.0, t_end],
        t0,
        block,
        resamples,
        seed,
    )
    .ok();
    Diagnostics {
        growth,
        stability,
        block,
        resamples,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact(d: f64, times: &[f64], slices: usize) -> SliceData {
        let s = StepSolution::paper(0.07, d).unwrap();
        SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times.to_vec(),
            c: times
                .iter()
                .map(|&t| s.slice_averages(slices, t, 1e-13).unwrap())
                .collect(),
        }
    }

    #[test]
    fn normal_diffusion_grows_with_alpha_one_and_its_own_d_at_every_time() {
        let times: Vec<f64> = (0..=100).map(|k| 0.5 * k as f64).collect();
        let data = exact(2.2e-6, &times, 14);
        // tau = D t exactly, end caps included
        let w = width(&data, Sampling::SliceAverages).unwrap();
        for (t, s2) in w.times_s.iter().zip(&w.sigma2_m2) {
            assert!((s2 / (2.0 * 2.2e-6 * t) - 1.0).abs() < 1e-6, "{t}: {s2}");
        }
        let g = growth_on_windows(
            &data,
            Sampling::SliceAverages,
            &octave_windows(&times),
            3,
            0,
            1,
        )
        .unwrap();
        assert_eq!(g.len(), 4);
        for x in &g {
            assert!((x.alpha - 1.0).abs() < 1e-6, "{x:?}");
            assert!((x.d_local_m2_s / 2.2e-6 - 1.0).abs() < 1e-6, "{x:?}");
        }
        let s = window_stability(
            &data,
            Sampling::SliceAverages,
            &[10.0, 20.0, 50.0],
            0.0,
            3,
            0,
            1,
        )
        .unwrap();
        assert!(!s.depends_on_window, "{s:?}");
    }

    #[test]
    fn an_arresting_interface_is_seen_and_said() {
        // D falls in time: tau = D0 t0 ln(1 + t/t0) (sigma^2 ~ t early, ~ ln t late)
        let (d0, t0) = (3e-6, 5.0);
        let s = StepSolution::paper(0.07, 1.0).unwrap();
        let times: Vec<f64> = (0..=100).map(|k| 0.5 * k as f64).collect();
        let mut c: Vec<Vec<f64>> = times
            .iter()
            .map(|&t| {
                s.slice_averages(14, d0 * t0 * (t / t0).ln_1p(), 1e-13)
                    .unwrap()
            })
            .collect();
        // a little noise, reproducible
        let mut x: u64 = 7;
        for row in c.iter_mut().skip(1) {
            for v in row.iter_mut() {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                *v += 2e-3 * ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
            }
        }
        let data = SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times.clone(),
            c,
        };
        let g = growth_on_windows(
            &data,
            Sampling::SliceAverages,
            &octave_windows(&times),
            4,
            64,
            3,
        )
        .unwrap();
        let first = &g[0];
        let last = g.last().unwrap();
        assert!(first.alpha > 0.75 && last.alpha < 0.45, "{g:?}");
        assert!(last.d_local_m2_s < 0.3 * first.d_local_m2_s, "{g:?}");
        assert!(
            g.iter()
                .all(|w| w.alpha_stderr > 0.0 && w.alpha_stderr < 0.2),
            "{g:?}"
        );
        let s = window_stability(
            &data,
            Sampling::SliceAverages,
            &[6.25, 12.5, 25.0, 50.0],
            0.0,
            4,
            64,
            3,
        )
        .unwrap();
        assert!(s.depends_on_window, "{s:?}");
        assert!(s.windows[0].d_m2_s > 1.5 * s.windows[3].d_m2_s, "{s:?}");
        assert!(s.describe().contains("depends on the fit window"));
    }

    #[test]
    fn the_crossed_mass_of_a_centred_slice_counts_its_right_half() {
        let data = SliceData {
            length_m: 0.03,
            interface_m: 0.0,
            times_s: vec![1.0],
            c: vec![vec![1.0, 0.5, 0.0]],
        };
        assert!((crossed_mass(&data)[0] - 0.5 * 0.005).abs() < 1e-15);
        let avg = Sampling::SliceAverages;
        assert_eq!(equivalent_tau(0.07, 0.0, 14, avg, 0.0).unwrap(), None);
        assert_eq!(equivalent_tau(0.07, 0.0, 14, avg, 0.0175).unwrap(), None);
    }

    /// Regression: normal diffusion sampled once a second with noise of
    /// 0.01 per slice was reported as slowing down (alpha 0.72 +- 0.05) and
    /// its constant D as depending on the window, because the flow's start
    /// was read off an extrapolated line (t0 = 1.07 s, noise alone) and a
    /// bootstrap of 11 profiles understated the errors.
    #[test]
    fn noisy_normal_diffusion_sampled_coarsely_is_not_called_arrested() {
        let times: Vec<f64> = (0..=20).map(|k| k as f64).collect();
        let clean = exact(3e-6, &times, 14);
        let (mut flagged, mut slow, mut late_start) = (0, 0, 0);
        let mut x: u64 = 11;
        let realisations = 12;
        for _ in 0..realisations {
            let mut data = clean.clone();
            for row in data.c.iter_mut().skip(1) {
                for v in row.iter_mut() {
                    x = x
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    // uniform, standard deviation 0.01
                    *v += 0.01 * 12f64.sqrt() * ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
                }
            }
            let d = diagnostics(&data, Sampling::SliceAverages, 32, 5);
            assert!(!d.growth.is_empty());
            late_start += usize::from(d.growth[0].t0_s > 0.0);
            slow += d.growth.iter().filter(|w| w.slower_than_normal()).count();
            flagged += usize::from(d.stability.is_some_and(|s| s.depends_on_window));
        }
        // at twice the standard error about one in twenty would start late
        // or depend on the window by chance
        assert!(
            late_start <= 2,
            "{late_start} of {realisations} started late"
        );
        assert!(slow <= 1, "{slow} windows slower than normal");
        assert!(
            flagged <= 2,
            "{flagged} of {realisations} depend on the window"
        );
    }

    #[test]
    fn the_last_octave_of_an_arresting_interface_is_slower_than_normal_and_of_diffusion_is_not() {
        let times: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
        let normal = exact(3e-6, &times, 14);
        let g = growth_at_end(&normal, Sampling::SliceAverages, 32, 5).unwrap();
        assert_eq!(g.window_s, (10.0, 20.0));
        assert!((g.alpha - 1.0).abs() < 1e-6, "{g:?}");
        assert!(!g.slower_than_normal(), "{g:?}");
        // the same solution on the clock tau = t_c (1 - exp(-t / t_c)): the
        // interface stops, alpha near 0.46 on 10-20 s
        let s = StepSolution::paper(0.07, 3e-6).unwrap();
        let arrested = SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times.clone(),
            c: times
                .iter()
                .map(|&t| {
                    s.slice_averages(14, 10.0 * (1.0 - (-t / 10.0).exp()), 1e-13)
                        .unwrap()
                })
                .collect(),
        };
        let g = growth_at_end(&arrested, Sampling::SliceAverages, 32, 5).unwrap();
        assert!((g.alpha - 0.46).abs() < 0.05, "{g:?}");
        assert!(g.slower_than_normal(), "{g:?}");
        // the window must be the last octave: too short data have none
        let short: Vec<f64> = vec![0.0, 1.0, 2.0];
        assert!(growth_at_end(&exact(3e-6, &short, 14), Sampling::SliceAverages, 0, 5).is_none());
    }

    /// Regression: point values at the slice centres (`kiln fit --sampling
    /// point-values`) were mapped as slice averages: on exact erf data of D
    /// = 0.03 cm^2/s every 0.5 s the flow seemed to start at t0 = 0.36 s
    /// and the constant D fitted from t0 to depend on the window (2.4
    /// standard errors), "a model with constant D does not describe these
    /// data". The exact solution is now sampled as the data are.
    #[test]
    fn point_values_of_normal_diffusion_read_as_normal_diffusion() {
        let s = StepSolution::paper(0.07, 3e-6).unwrap();
        let centres = kiln_pde::grid::slice_centres(0.07, 14);
        let times: Vec<f64> = (0..=40).map(|k| 0.5 * k as f64).collect();
        let data = SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times.clone(),
            c: times
                .iter()
                .map(|&t| centres.iter().map(|&z| s.point(z, t, 1e-13)).collect())
                .collect(),
        };
        let w = width(&data, Sampling::PointValues).unwrap();
        for (t, s2) in w.times_s.iter().zip(&w.sigma2_m2) {
            assert!((s2 / (2.0 * 3e-6 * t) - 1.0).abs() < 1e-6, "{t}: {s2}");
        }
        let d = diagnostics(&data, Sampling::PointValues, 32, 5);
        assert_eq!(d.growth[0].t0_s, 0.0, "{:?}", d.growth[0]);
        assert!(
            d.growth.iter().all(|g| (g.alpha - 1.0).abs() < 1e-3),
            "{:?}",
            d.growth
        );
        assert!(!d.stability.unwrap().depends_on_window);
        // read as slice averages the same data start late
        let wrong = diagnostics(&data, Sampling::SliceAverages, 0, 5);
        assert!(wrong.growth[0].t0_s > 0.1, "{:?}", wrong.growth[0]);
    }
}
