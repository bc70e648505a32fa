//! What a solve refuses before it starts: a model too stiff for double
//! precision, output times out of order or too late, fixed steps that
//! would use up the step budget.

use crate::error::{PdeError, Result};
use crate::grid::Grid;
use crate::model::Model;

/// The stiffest rate a model may have: `4 D_max / h^2 + |v|_max / h` in
/// 1/s. Beyond it a step's Newton system loses double precision and the
/// adaptive steps stall (a D of 1e20 cm^2/s, or a cylinder 1e-30 cm long,
/// ran for minutes without an answer: issue 21, item 10); kiln's drums are
/// near 1 1/s.
pub const MAX_STIFFNESS_PER_S: f64 = 1e16;

/// The latest output time: 1e18 s (3e10 years). No mixing time comes near
/// it (0.3 L^2 / D is 3e13 s for a 100 m kiln at D = 1e-6 cm^2/s).
pub const MAX_TIME_S: f64 = 1e18;

/// Checks that `model` on `grid` is not too stiff to integrate (see
/// [`MAX_STIFFNESS_PER_S`]); the error names D, the cell size and the
/// inputs that set them.
pub(crate) fn check_stiffness(model: &Model, grid: &Grid) -> Result<()> {
    let h = grid.h();
    let d = model.diffusion.d_max();
    let v = (0..=256)
        .map(|k| {
            model
                .drift
                .velocity(-0.5 * model.length_m + model.length_m * k as f64 / 256.0)
                .abs()
        })
        .fold(0.0, f64::max);
    let rate = 4.0 * d / (h * h) + v / h;
    if rate.is_finite() && rate <= MAX_STIFFNESS_PER_S {
        return Ok(());
    }
    Err(PdeError::invalid(
        "4 D / h^2 + |v| / h",
        format!("{rate:e} 1/s"),
        &format!(
            "at most {MAX_STIFFNESS_PER_S:e} 1/s: D up to {:.3e} cm^2/s on cells of h = {:.3e} cm (length_cm / cells){}; beyond it the steps lose double precision (lower D or the drift, or a longer cylinder or fewer cells)",
            d * 1e4,
            h * 1e2,
            if v > 0.0 { format!(", drift up to {:.3e} cm/s", v * 1e2) } else { String::new() }
        ),
    ))
}

/// Checks that fixed steps of `dt_s` reach `t_end_s` within `max_steps`.
pub(crate) fn check_fixed_steps(dt_s: f64, t_end_s: f64, max_steps: usize) -> Result<()> {
    let n = t_end_s / dt_s;
    if n <= max_steps as f64 {
        return Ok(());
    }
    Err(PdeError::invalid(
        "dt_s",
        dt_s,
        &format!(
            "a step that reaches the last time {t_end_s} s in at most max_steps = {max_steps} steps (dt_s >= {:e} s; it would take {n:.3e})",
            t_end_s / max_steps as f64
        ),
    ))
}

/// The reason of a run that used up its step budget.
pub(crate) fn too_many_steps(max_steps: usize, t_end_s: f64) -> String {
    format!(
        "more than max_steps = {max_steps} steps (accepted and rejected) before the last time {t_end_s} s: the tolerances (rtol, atol), dt_max_s or the model's stiffness ask for more work than a solve is given"
    )
}

/// Checks an output-time list: non-empty, finite, `>= 0`, non-decreasing.
pub fn check_times(times_s: &[f64]) -> Result<()> {
    if times_s.is_empty() {
        return Err(PdeError::invalid(
            "times_s",
            "[]",
            "a non-empty list of times >= 0",
        ));
    }
    for (k, &t) in times_s.iter().enumerate() {
        if !t.is_finite() || !(0.0..=MAX_TIME_S).contains(&t) {
            return Err(PdeError::invalid(
                &format!("times_s[{k}]"),
                t,
                &format!("0 <= t <= {MAX_TIME_S:e} s"),
            ));
        }
        if k > 0 && t < times_s[k - 1] {
            return Err(PdeError::invalid(
                &format!("times_s[{k}]"),
                t,
                "non-decreasing times",
            ));
        }
    }
    Ok(())
}
