//! Variable-order, quasi-constant-step BDF (orders 1 to 5) in backward
//! differences, after Shampine & Reichelt, "The MATLAB ODE Suite" (ode15s,
//! here without the NDF modification).
//!
//! With `nabla^j y_n` the backward differences and `G_k = sum_{m=1}^k 1/m`,
//! the order-k BDF `sum_{m=1}^k (1/m) nabla^m y_{n+1} = h f(y_{n+1})` becomes,
//! with the predictor `y0 = y_n + sum_{j=1}^k nabla^j y_n`,
//! `psi = sum_{j=1}^k G_j nabla^j y_n / G_k` and the correction `d = y - y0`:
//!
//! ```text
//! y - (h / G_k) f(y) = y0 - psi,
//! ```
//!
//! one Newton solve per step with the matrix `I - (h/G_k) J`, which changes
//! only when h or k do. The local error is `||d|| / (k + 1)`; after each
//! accepted step the orders k - 1 and k + 1 are estimated from the
//! differences and the order with the longest next step is taken. A step
//! change rescales the differences by `R(rho) U` (`R_ij = prod_{m=1}^i
//! (m - 1 - j rho)/m`, `U = R(1)`). A step that would pass a requested output
//! time is shortened to land on it (so outputs are solver states and keep
//! the bounds), and the step the controller had chosen is resumed after it.
//!
//! The NDF, [`Scheme::Ndf`]: the numerical differentiation
//! formulas (Shampine & Reichelt's NDFs, ode15s's default). With
//! `alpha_k = (1 - kappa_k) G_k`, the corrector becomes
//! `y - (h / alpha_k) f(y) = y0 - sum_{j=1}^k G_j nabla^j y_n / alpha_k` and
//! the error constant of order k `kappa_k G_k + 1/(k + 1)`; kappa = 0 is the
//! BDF.
#![allow(clippy::needless_range_loop)] // index loops over several arrays read clearer in numerical kernels

use super::kernels::{min_max, underflows};
use super::limits::too_many_steps;
use super::options::Scheme;
use super::system::{Stage, System};
use crate::error::{PdeError, Result};

const MAXK: usize = 5;
/// `G_k = sum_{m=1}^k 1/m`.
const G: [f64; MAXK + 2] = [
    0.0,
    1.0,
    1.5,
    11.0 / 6.0,
    25.0 / 12.0,
    137.0 / 60.0,
    49.0 / 20.0,
];

/// The NDFs' `kappa_k` (Shampine & Reichelt, Table 1), k = 0..6 (0 at k = 0
/// and at the orders above 5).
const KAPPA_NDF: [f64; MAXK + 2] = [0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0, 0.0];

/// `R(rho)` of order `k` (row-major k x k).
fn r_matrix(k: usize, rho: f64, out: &mut [[f64; MAXK]; MAXK]) {
    for j in 0..k {
        let mut p = 1.0;
        for i in 0..k {
            let m = (i + 1) as f64;
            p *= (m - 1.0 - (j + 1) as f64 * rho) / m;
            out[i][j] = p;
        }
    }
}

/// Rescales the differences `dif[0..k]` (nabla^1 .. nabla^k) from step h to `rho h`.
fn rescale(dif: &mut [Vec<f64>], k: usize, rho: f64, scratch: &mut [Vec<f64>]) {
    let mut r = [[0.0; MAXK]; MAXK];
    let mut u = [[0.0; MAXK]; MAXK];
    r_matrix(k, rho, &mut r);
    r_matrix(k, 1.0, &mut u);
    let mut ru = [[0.0; MAXK]; MAXK];
    for i in 0..k {
        for j in 0..k {
            ru[i][j] = (0..k).map(|m| r[i][m] * u[m][j]).sum();
        }
    }
    for j in 0..k {
        let out = &mut scratch[j];
        out.fill(0.0);
        for i in 0..k {
            let a = ru[i][j];
            if a != 0.0 {
                for (o, &d) in out.iter_mut().zip(&dif[i]) {
                    *o += a * d;
                }
            }
        }
    }
    for j in 0..k {
        std::mem::swap(&mut dif[j], &mut scratch[j]);
    }
}

/// `sqrt(mean((e w)^2))`.
fn weighted_rms(e: &[f64], w: &[f64]) -> f64 {
    // eight independent partial sums (vectorises)
    let mut acc = [0.0f64; 8];
    let (ec, wc) = (e.chunks_exact(8), w.chunks_exact(8));
    let (er, wr) = (ec.remainder(), wc.remainder());
    for (a, b) in ec.zip(wc) {
        for k in 0..8 {
            let r = a[k] * b[k];
            acc[k] += r * r;
        }
    }
    let mut s: f64 = acc.iter().sum();
    for (a, b) in er.iter().zip(wr) {
        s += (a * b) * (a * b);
    }
    (s / e.len() as f64).sqrt()
}

/// The backward differences of the BDF and their scratch: `MAXK + 2`
/// vectors each, and the error weights.
#[derive(Debug)]
pub(crate) struct Work {
    dif: Vec<Vec<f64>>,
    scratch: Vec<Vec<f64>>,
    inv_w: Vec<f64>,
}

impl Work {
    /// Workspace for `n` cells.
    pub(crate) fn new(n: usize) -> Self {
        Work {
            dif: (0..MAXK + 2).map(|_| vec![0.0; n]).collect(),
            scratch: (0..MAXK + 2).map(|_| vec![0.0; n]).collect(),
            inv_w: vec![0.0; n],
        }
    }
}

/// The BDF time loop (see the module documentation).
pub(crate) fn run(
    sys: &mut System,
    w: &mut Work,
    times_s: &[f64],
    sink: &mut dyn FnMut(f64, &[f64]),
) -> Result<()> {
    let opts = sys.opts;
    // alpha_k (G_k for the BDF)
    let kappa = if opts.scheme == Scheme::Ndf {
        KAPPA_NDF
    } else {
        [0.0; MAXK + 2]
    };
    let alpha: [f64; MAXK + 2] = std::array::from_fn(|k| (1.0 - kappa[k]) * G[k]);
    // the local error of order k from its difference: times the error
    // constant (the BDF's division by k + 1 kept as it is)
    let scaled = |e: f64, k: usize| {
        if kappa[k] == 0.0 {
            e / (k + 1) as f64
        } else {
            e * (kappa[k] * G[k] + 1.0 / (k + 1) as f64)
        }
    };
    sys.start();
    let t_end = *times_s.last().unwrap();
    let mut out = 0usize;
    while out < times_s.len() && times_s[out] <= 0.0 {
        sink(times_s[out], &sys.u);
        out += 1;
    }
    if out == times_s.len() {
        return Ok(());
    }
    // Optional damped start: [0, t_damp] in two backward-Euler steps,
    // which remove the stiff content of a step initial state in one go
    // (what happens there is resolved only coarsely; later times are not
    // affected beyond the tolerance).
    let mut t = 0.0f64;
    if let Some(td) = opts.damped_start_s {
        let td = td.min(times_s[out]);
        let hh = 0.5 * td;
        sys.rhs.copy_from_slice(&sys.u);
        sys.u1.copy_from_slice(&sys.u);
        let ok1 = sys.stage(hh, Stage::U1);
        sys.rhs.copy_from_slice(&sys.u1);
        let ok = ok1 && sys.stage(hh, Stage::U1);
        // Newton may fail on so long a first step: then the BDF simply
        // starts from t = 0 as without a damped start.
        if ok {
            std::mem::swap(&mut sys.u, &mut sys.u1);
            sys.stats.steps += 2;
            sys.track_bounds();
            t = td;
            while out < times_s.len() && times_s[out] <= t {
                sink(times_s[out], &sys.u);
                out += 1;
            }
            if out == times_s.len() {
                return Ok(());
            }
        } else {
            sys.stats.rejected += 1;
            sys.newton_reset();
        }
    }
    sys.op.eval(&sys.u, &mut sys.f0);
    let mut h = opts.dt_initial_s.unwrap_or_else(|| sys.initial_step(t_end));
    if let Some(m) = opts.dt_max_s {
        h = h.min(m);
    }
    // a new integration: the differences start from zero
    for v in w.dif.iter_mut().chain(w.scratch.iter_mut()) {
        v.fill(0.0);
    }
    w.inv_w.fill(0.0);
    let (dif, scratch, inv_w) = (&mut w.dif[..], &mut w.scratch[..], &mut w.inv_w[..]);
    for (d, &f) in dif[0].iter_mut().zip(&sys.f0) {
        *d = h * f;
    }
    let mut k = 1usize;
    let mut nconhk = 0usize; // steps taken with the current h and k
    let mut fails = 0usize;
    let mut attempts = 0usize;
    while out < times_s.len() {
        attempts += 1;
        if attempts > opts.max_steps {
            return Err(PdeError::IntegrationFailed {
                t_s: t,
                reason: too_many_steps(opts.max_steps, t_end),
            });
        }
        if underflows(h, t) {
            return Err(PdeError::IntegrationFailed {
                t_s: t,
                reason: format!("step size {h:e} s underflows"),
            });
        }
        // land exactly on the next output time (outputs are solver states,
        // not interpolants, so they keep the bounds), then resume the step
        let mut resume = None;
        if t + h > times_s[out] * (1.0 + 1e-12) {
            let h_land = times_s[out] - t;
            if h_land > 0.0 {
                rescale(dif, k, h_land / h, scratch);
                resume = Some(h);
                h = h_land;
            }
        }
        // predictor y0 (in ug) and psi (in rhs, turned into y0 - psi)
        sys.ug.copy_from_slice(&sys.u);
        sys.rhs.fill(0.0);
        for j in 0..k {
            let gj = G[j + 1] / alpha[k];
            for ((y, p), &d) in sys.ug.iter_mut().zip(sys.rhs.iter_mut()).zip(&dif[j]) {
                *y += d;
                *p += gj * d;
            }
        }
        for (p, &y) in sys.rhs.iter_mut().zip(&sys.ug) {
            *p = y - *p;
        }
        // corrector: y - (h/alpha_k) f(y) = y0 - psi, from the guess y0
        sys.u1.copy_from_slice(&sys.ug);
        let solved = sys.stage(h / alpha[k], Stage::U1);
        let mut ok = solved;
        let mut err = f64::INFINITY;
        let (mut lo, mut hi) = (0.0, 0.0);
        if solved {
            // d = y - y0 (kept in err buffer); weights 1/(atol + rtol max(|y_n|, |y|))
            let (at, rt) = (opts.atol, opts.rtol);
            for ((((e, &y), &y0), &yn), w) in sys
                .err
                .iter_mut()
                .zip(&sys.u1)
                .zip(&sys.ug)
                .zip(&sys.u)
                .zip(inv_w.iter_mut())
            {
                *e = y - y0;
                *w = 1.0 / (at + rt * y.abs().max(yn.abs()));
            }
            err = scaled(weighted_rms(&sys.err, inv_w), k);
            (lo, hi) = min_max(&sys.u1);
            if lo < sys.lo_bound || hi > sys.hi_bound {
                ok = false;
                err = err.max(2.0);
                sys.newton.strict = true;
            }
        }
        if !ok || err > 1.0 {
            sys.stats.rejected += 1;
            fails += 1;
            let factor = if !solved {
                0.3
            } else {
                (0.833 * err.powf(-1.0 / (k + 1) as f64)).clamp(0.1, 0.9)
            };
            if fails >= 3 && k > 1 {
                k = 1; // back to backward Euler: monotone, robust
            }
            if fails >= 2 && !solved {
                sys.newton_reset();
            }
            rescale(dif, k, factor, scratch);
            h *= factor;
            nconhk = 0;
            continue;
        }
        // accept: update the differences to those of y_{n+1}
        fails = 0;
        let landed = resume.is_some();
        sys.newton.strict = false;
        t += h;
        sys.stats.steps += 1;
        nconhk += 1;
        {
            let (a, b) = dif.split_at_mut(k + 1);
            // dif[k+1] = d - dif[k]; dif[k] = d
            for ((x, &d), y) in b[0].iter_mut().zip(&sys.err).zip(a[k].iter_mut()) {
                *x = d - *y;
                *y = d;
            }
        }
        for j in (0..k).rev() {
            let (a, b) = dif.split_at_mut(j + 1);
            for (x, &y) in a[j].iter_mut().zip(&b[0]) {
                *x += y;
            }
        }
        std::mem::swap(&mut sys.u, &mut sys.u1);
        sys.stats.c_min = sys.stats.c_min.min(lo);
        sys.stats.c_max = sys.stats.c_max.max(hi);
        if landed {
            t = times_s[out];
        }
        // every output time is landed on (or passed by less than 1e-12
        // of itself): the outputs are solver states
        while out < times_s.len() && times_s[out] <= t {
            sink(times_s[out], &sys.u);
            out += 1;
        }
        if out == times_s.len() {
            break;
        }
        if let Some(h_prev) = resume {
            // back to the step the controller had chosen
            rescale(dif, k, h_prev / h, scratch);
            h = h_prev;
            nconhk = 0;
            continue;
        }
        // order and step selection
        if nconhk >= k + 2 {
            let temp = 1.2 * err.powf(1.0 / (k + 1) as f64);
            let mut hopt = if temp > 0.1 { h / temp } else { 10.0 * h };
            let mut knew = k;
            if k > 1 {
                let errkm1 = scaled(weighted_rms(&dif[k - 1], inv_w), k - 1);
                let temp = 1.3 * errkm1.powf(1.0 / k as f64);
                let hkm1 = if temp > 0.1 { h / temp } else { 10.0 * h };
                if hkm1 > hopt {
                    hopt = hkm1.min(h);
                    knew = k - 1;
                }
            }
            if k < MAXK {
                let errkp1 = scaled(weighted_rms(&dif[k + 1], inv_w), k + 1);
                let temp = 1.4 * errkp1.powf(1.0 / (k + 2) as f64);
                let hkp1 = if temp > 0.1 { h / temp } else { 10.0 * h };
                if hkp1 > hopt {
                    hopt = hkp1;
                    knew = k + 1;
                }
            }
            if let Some(m) = opts.dt_max_s {
                hopt = hopt.min(m);
            }
            if knew != k {
                k = knew;
                nconhk = 0;
            }
            if hopt > h {
                rescale(dif, k, hopt / h, scratch);
                h = hopt;
                nconhk = 0;
            }
        }
    }
    Ok(())
}
