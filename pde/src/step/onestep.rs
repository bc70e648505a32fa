//! The time loop of the one-step schemes (the DIRK family and RODASP):
//! each step lands on the next output time when it would pass it; an
//! attempt is rejected when Newton fails (the step quarters), when the
//! weighted error `err > 1` (the step shrinks by `0.9 err^(-1/(p+1))`, `p`
//! the order of the estimate), or when the new state leaves the bounds
//! (halved, and after three such rejections taken by backward Euler, which
//! is monotone); an accepted step grows the next by at most 5 (1 right
//! after a rejection). The first `rannacher_steps` steps are Rannacher
//! half steps.

use super::dirk;
use super::kernels::underflows;
use super::limits::{check_fixed_steps, too_many_steps};
use super::options::Scheme;
use super::rosenbrock::{self, RODAS4P};
use super::system::{Attempt, System};
use crate::error::{PdeError, Result};

/// The workspace of a one-step scheme.
#[derive(Debug)]
pub(crate) enum Work {
    /// Backward Euler, Crank-Nicolson, TR-BDF2, SDIRK4, ESDIRK4.
    Dirk(dirk::Work),
    /// RODASP.
    Rosenbrock(Box<rosenbrock::Work>),
}

impl Work {
    /// The workspace of `scheme` (one-step) for `n` cells.
    pub(crate) fn new(scheme: Scheme, n: usize) -> Self {
        match scheme {
            Scheme::Rodas4p => Work::Rosenbrock(Box::new(rosenbrock::Work::new(n))),
            Scheme::Sdirk4 | Scheme::Esdirk4 => Work::Dirk(dirk::Work::new(n, 5)),
            _ => Work::Dirk(dirk::Work::new(n, 0)),
        }
    }
}

/// The method one step is taken with.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    Be,
    RannacherBe,
    Cn,
    TrBdf2,
    Sdirk4,
    Esdirk4,
    Rodas4p,
}

/// Integrates from the initial state, handing the state at each of
/// `times_s` (checked by the caller) to `sink`.
pub(crate) fn run(
    sys: &mut System,
    work: &mut Work,
    times_s: &[f64],
    sink: &mut dyn FnMut(f64, &[f64]),
) -> Result<()> {
    sys.start();
    if let Work::Rosenbrock(w) = work {
        w.reset();
    }
    let opts = sys.opts;
    let t_end = *times_s.last().unwrap();
    if let Some(h) = opts.dt_fixed_s {
        check_fixed_steps(h, t_end, opts.max_steps)?;
    }
    sys.op.eval(&sys.u, &mut sys.f0);
    let mut t = 0.0f64;
    let mut dt = match (opts.dt_fixed_s, opts.dt_initial_s) {
        (Some(h), _) | (None, Some(h)) => h,
        (None, None) => sys.initial_step(t_end),
    };
    if let Some(m) = opts.dt_max_s {
        dt = dt.min(m);
    }
    let mut have_prev = false;
    let mut h_prev = 0.0;
    let mut force_be = false;
    let mut bound_rejects = 0usize;
    let mut just_rejected = false;
    let mut attempts = 0usize;
    let mut out = 0usize;
    while out < times_s.len() {
        let target = times_s[out];
        if t >= target {
            sink(target, &sys.u);
            out += 1;
            continue;
        }
        attempts += 1;
        if attempts > opts.max_steps {
            return Err(PdeError::IntegrationFailed {
                t_s: t,
                reason: too_many_steps(opts.max_steps, t_end),
            });
        }
        let remaining = target - t;
        let (h, lands) = if dt >= remaining * (1.0 - 1e-12) {
            (remaining, true)
        } else {
            (dt, false)
        };
        if underflows(h, t) && !lands {
            return Err(PdeError::IntegrationFailed {
                t_s: t,
                reason: format!("step size {h:e} s underflows"),
            });
        }
        let mode = if force_be {
            Mode::Be
        } else {
            match opts.scheme {
                Scheme::BackwardEuler => Mode::Be,
                _ if sys.stats.steps < opts.rannacher_steps => Mode::RannacherBe,
                Scheme::CrankNicolson => Mode::Cn,
                Scheme::TrBdf2 => Mode::TrBdf2,
                Scheme::Sdirk4 => Mode::Sdirk4,
                Scheme::Esdirk4 => Mode::Esdirk4,
                Scheme::Rodas4p => Mode::Rodas4p,
                Scheme::Bdf | Scheme::Ndf => unreachable!("BDF and NDF run in bdf::run"),
            }
        };
        let adaptive = opts.dt_fixed_s.is_none();
        let attempt = try_step(sys, work, mode, h, adaptive, have_prev, h_prev);
        // exponent of the controller: the order of the error estimate
        let order = match mode {
            Mode::Be | Mode::RannacherBe => 1.0,
            // the fourth-order schemes embed third-order solutions
            Mode::Sdirk4 | Mode::Esdirk4 | Mode::Rodas4p => 3.0,
            _ => 2.0,
        };
        let err = match attempt {
            Attempt::NewtonFailed => {
                sys.stats.rejected += 1;
                dt = h * 0.25;
                just_rejected = true;
                continue;
            }
            Attempt::Solved(e) => e,
        };
        if adaptive && err > 1.0 {
            sys.stats.rejected += 1;
            dt = h * (0.9 * err.powf(-1.0 / (order + 1.0))).clamp(0.1, 0.9);
            just_rejected = true;
            continue;
        }
        let (lo, hi) = sys
            .u1
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let in_bounds = lo >= sys.lo_bound && hi <= sys.hi_bound;
        if !in_bounds {
            sys.newton.strict = true;
        }
        if !in_bounds && mode != Mode::Be {
            sys.stats.rejected += 1;
            bound_rejects += 1;
            if bound_rejects >= 3 {
                force_be = true;
                sys.stats.bound_fallbacks += 1;
                dt = h;
            } else {
                dt = h * 0.5;
            }
            just_rejected = true;
            continue;
        }
        // accept
        sys.newton.strict = false;
        std::mem::swap(&mut sys.fprev, &mut sys.f0);
        std::mem::swap(&mut sys.f0, &mut sys.f1);
        std::mem::swap(&mut sys.u, &mut sys.u1);
        have_prev = true;
        h_prev = h;
        t = if lands { target } else { t + h };
        sys.stats.steps += 1;
        sys.stats.c_min = sys.stats.c_min.min(lo);
        sys.stats.c_max = sys.stats.c_max.max(hi);
        force_be = false;
        bound_rejects = 0;
        dt = if adaptive {
            let fac_max = if just_rejected { 1.0 } else { 5.0 };
            let fac = if err > 0.0 {
                0.9 * err.powf(-1.0 / (order + 1.0))
            } else {
                fac_max
            };
            let proposal = h * fac.clamp(0.2, fac_max);
            if lands {
                proposal.max(dt.min(proposal * 5.0))
            } else {
                proposal
            }
        } else if opts.dt_growth != 1.0 {
            h * opts.dt_growth
        } else {
            opts.dt_fixed_s.unwrap()
        };
        if let Some(m) = opts.dt_max_s {
            dt = dt.min(m);
        }
        just_rejected = false;
    }
    Ok(())
}

/// One attempt of `mode` with step `h`.
fn try_step(
    sys: &mut System,
    work: &mut Work,
    mode: Mode,
    h: f64,
    adaptive: bool,
    have_prev: bool,
    h_prev: f64,
) -> Attempt {
    let kst = match work {
        Work::Rosenbrock(w) => {
            if mode == Mode::Rodas4p {
                return rosenbrock::step(sys, w, &RODAS4P, h, adaptive);
            }
            // another scheme takes this step: a pending Rosenbrock Jacobian
            // would belong to a state that is not the next one
            w.forget_pending();
            None
        }
        Work::Dirk(k) => Some(k),
    };
    match mode {
        Mode::Be => dirk::backward_euler(sys, h, adaptive),
        Mode::RannacherBe => dirk::rannacher(sys, h, adaptive),
        Mode::Cn => dirk::crank_nicolson(sys, h, adaptive, have_prev, h_prev),
        Mode::TrBdf2 => dirk::tr_bdf2(sys, h, adaptive),
        Mode::Sdirk4 | Mode::Esdirk4 => dirk::sdirk4(
            sys,
            kst.expect("the SDIRK4 workspace"),
            h,
            adaptive,
            mode == Mode::Esdirk4,
        ),
        Mode::Rodas4p => unreachable!("RODASP has the Rosenbrock workspace"),
    }
}
