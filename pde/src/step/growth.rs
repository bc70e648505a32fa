//! The time loop of a drift whose amplitude grows in time,
//! Eq. (building_exchange): `J = u_inf g(t) s(z) C (1 - C)` with
//! `g(t) = 1 - exp(-t/tau)`.
//!
//! The schemes step autonomous systems `dC/dt = f(C)`, so the amplitude is
//! frozen at its exact mean over intervals `[a, b]`,
//!
//! ```text
//! g_ab = 1 - tau (e^{-a/tau} - e^{-b/tau}) / (b - a),
//! ```
//!
//! and the chosen scheme integrates each interval from the state the last
//! one ended with (the midpoint rule in time for the amplitude: second
//! order in the interval). The intervals are fixed by the model and the
//! grid, not by the output times: the first ends at the diffusion time of
//! one cell, `h^2 / (2 D_max)`, and each later one where `g` has grown by
//! the fraction [`SolverOptions::growth_step`](super::SolverOptions::growth_step)
//! of its value, until `g` is within that fraction of 1, after which the
//! amplitude is frozen at its mean to the end. Every interval is a
//! complete adaptive (or fixed-step) integration with the scheme's error
//! control; the damped start runs in the first interval only.

use super::stats::Stats;
use super::system::System;
use crate::error::Result;
use crate::model::mean_growth;

/// A scheme's time loop: integrates `sys` from `sys.initial` over the
/// given times, handing each state to the sink.
pub(crate) type SchemeLoop<'a> =
    dyn FnMut(&mut System, &[f64], &mut dyn FnMut(f64, &[f64])) -> Result<()> + 'a;

/// Scratch of the interval loop, allocated once per solver.
#[derive(Debug)]
pub(crate) struct Work {
    /// The state at the start of the current interval.
    state: Vec<f64>,
    /// The model's initial state, restored after the run.
    origin: Vec<f64>,
    /// Output times of one interval, relative to its start.
    times: Vec<f64>,
}

impl Work {
    /// Scratch for `n` cells.
    pub(crate) fn new(n: usize) -> Self {
        Work {
            state: vec![0.0; n],
            origin: vec![0.0; n],
            times: Vec::with_capacity(64),
        }
    }
}

/// The end of the interval that starts at `a` (see the module doc).
pub(crate) fn interval_end(a: f64, tau: f64, first: f64, step: f64) -> f64 {
    if a <= 0.0 {
        return first;
    }
    let g = -libm::expm1(-a / tau);
    let target = g / (1.0 - step);
    if target >= 1.0 {
        f64::INFINITY
    } else {
        // g(b) = target
        -tau * libm::log1p(-target)
    }
}

/// Integrates `sys` over `times_s` (checked by the caller) with the drift's
/// amplitude frozen per interval; `scheme` runs the chosen scheme's loop
/// from `sys.initial` over times relative to the interval's start.
pub(crate) fn run(
    sys: &mut System,
    w: &mut Work,
    tau: f64,
    times_s: &[f64],
    sink: &mut dyn FnMut(f64, &[f64]),
    scheme: &mut SchemeLoop,
) -> Result<()> {
    let t_end = *times_s.last().unwrap_or(&0.0);
    let grid = *sys.op.grid();
    let d_max = sys.op.model().diffusion.d_max();
    let u_max = sys.op.model().drift.velocity(0.0).abs().max(1e-300);
    let h = grid.h();
    // the shortest time scale of one cell: diffusion, or the drift's crossing
    let first = if d_max > 0.0 {
        0.5 * h * h / d_max
    } else {
        h / u_max
    }
    .min(tau * sys.opts.growth_step);
    let step = sys.opts.growth_step;
    let saved = sys.opts;
    w.origin.copy_from_slice(&sys.initial);
    w.state.copy_from_slice(&sys.initial);
    let mut total = Stats {
        c_min: f64::INFINITY,
        c_max: f64::NEG_INFINITY,
        ..Stats::default()
    };
    let mut k = 0usize;
    while k < times_s.len() && times_s[k] <= 0.0 {
        sink(times_s[k], &w.state);
        k += 1;
    }
    let mut a = 0.0f64;
    let mut result = Ok(());
    while k < times_s.len() {
        let b = interval_end(a, tau, first, step).min(t_end);
        sys.op.set_growth(mean_growth(a, b, tau));
        sys.newton_reset();
        w.times.clear();
        let first_out = k;
        while k < times_s.len() && times_s[k] <= b {
            w.times.push(times_s[k] - a);
            k += 1;
        }
        let ends_on_output = w.times.last().is_some_and(|&t| t >= b - a);
        if !ends_on_output {
            w.times.push(b - a);
        }
        sys.initial.copy_from_slice(&w.state);
        let mut j = first_out;
        let outputs = k;
        let state = &mut w.state;
        let n_rel = w.times.len();
        let mut seen = 0usize;
        let r = scheme(sys, &w.times, &mut |_, c| {
            if j < outputs {
                sink(times_s[j], c);
                j += 1;
            }
            seen += 1;
            if seen == n_rel {
                state.copy_from_slice(c);
            }
        });
        absorb(&mut total, &sys.stats);
        if let Err(e) = r {
            result = Err(e);
            break;
        }
        // the damped start removes the step's stiff content once
        sys.opts.rannacher_steps = 0;
        sys.opts.damped_start_s = None;
        a = b;
    }
    sys.opts = saved;
    sys.initial.copy_from_slice(&w.origin);
    sys.op.set_growth(1.0);
    sys.stats = total;
    result
}

/// Adds the counters of one interval to the run's.
fn absorb(total: &mut Stats, s: &Stats) {
    total.steps += s.steps;
    total.rejected += s.rejected;
    total.newton_iterations += s.newton_iterations;
    total.factorizations += s.factorizations;
    total.bound_fallbacks += s.bound_fallbacks;
    total.c_min = total.c_min.min(s.c_min);
    total.c_max = total.c_max.max(s.c_max);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The intervals grow g by at most the step's fraction and end where g
    /// is within it of 1.
    #[test]
    fn intervals_bound_the_growth_per_interval() {
        let (tau, first, step) = (20.0, 0.05, 0.02);
        let g = |t: f64| -libm::expm1(-t / tau);
        let mut a = 0.0;
        let mut n = 0;
        loop {
            let b = interval_end(a, tau, first, step);
            n += 1;
            if b.is_infinite() {
                assert!(g(a) >= 1.0 - step - 1e-12, "open-ended at g = {}", g(a));
                break;
            }
            assert!(b > a);
            if a > 0.0 {
                assert!((g(b) - g(a)) <= step * g(b) * (1.0 + 1e-9));
            }
            a = b;
            assert!(n < 10_000);
        }
        assert!(n > 100 && n < 2000, "{n} intervals");
    }
}
