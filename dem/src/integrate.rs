//! Velocity Verlet for translation and rotation (second order, symplectic
//! for position-dependent forces; the velocity-dependent forces use the
//! half-step velocities, as LAMMPS's `fix nve/sphere` does):
//!
//!   v(t + dt/2) = v(t) + dt/2 (F(t)/m + g),   w(t + dt/2) = w(t) + dt/2 T(t)/I,
//!   x(t + dt)   = x(t) + dt v(t + dt/2),
//!   (forces at t + dt)
//!   v(t + dt)   = v(t + dt/2) + dt/2 (F(t + dt)/m + g),  likewise w.

use rayon::prelude::*;

use crate::state::Particles;

const CHUNK: usize = 256;

/// [`pass_chunk_k`] for run-time `kicks` (0, 1 or 2) and `drift`: each
/// combination compiled on its own, so that the kicks unroll.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn pass_chunk(
    x: &mut [[f64; 3]],
    v: &mut [[f64; 3]],
    w: &mut [[f64; 3]],
    ft: &[[f64; 6]],
    im: &[f64],
    ii: &[f64],
    dt: f64,
    g: [f64; 3],
    kicks: usize,
    drift: bool,
) -> f64 {
    match (kicks, drift) {
        (2, true) => pass_chunk_k::<2, true>(x, v, w, ft, im, ii, dt, g),
        (1, true) => pass_chunk_k::<1, true>(x, v, w, ft, im, ii, dt, g),
        (1, false) => pass_chunk_k::<1, false>(x, v, w, ft, im, ii, dt, g),
        (0, true) => pass_chunk_k::<0, true>(x, v, w, ft, im, ii, dt, g),
        (2, false) => pass_chunk_k::<2, false>(x, v, w, ft, im, ii, dt, g),
        (0, false) => pass_chunk_k::<0, false>(x, v, w, ft, im, ii, dt, g),
        (k, _) => panic!("pass_chunk: {k} half kicks (allowed 0, 1 or 2)"),
    }
}

/// One pass over a chunk: `KICKS` half kicks of v and w (each
/// `v + (dt/2) F/m + (dt/2) g`, `w + (dt/2) T/I`, in that order of
/// operations), then, if `DRIFT`, `x += dt v`; returns the largest |v|^2
/// after the kicks (0 without a drift). Every particle is loaded and stored
/// once, with the same arithmetic as separate passes would do.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pass_chunk_k<const KICKS: usize, const DRIFT: bool>(
    x: &mut [[f64; 3]],
    v: &mut [[f64; 3]],
    w: &mut [[f64; 3]],
    ft: &[[f64; 6]],
    im: &[f64],
    ii: &[f64],
    dt: f64,
    g: [f64; 3],
) -> f64 {
    let h = 0.5 * dt;
    let hg = [h * g[0], h * g[1], h * g[2]];
    let mut v2max: f64 = 0.0;
    for ((x, (v, w)), (ft, (&im, &ii))) in x
        .iter_mut()
        .zip(v.iter_mut().zip(w.iter_mut()))
        .zip(ft.iter().zip(im.iter().zip(ii)))
    {
        let a = h * im;
        let b = h * ii;
        let (mut vv, mut ww) = (*v, *w);
        for _ in 0..KICKS {
            vv = [
                vv[0] + a * ft[0] + hg[0],
                vv[1] + a * ft[1] + hg[1],
                vv[2] + a * ft[2] + hg[2],
            ];
            ww = [ww[0] + b * ft[3], ww[1] + b * ft[4], ww[2] + b * ft[5]];
        }
        *v = vv;
        *w = ww;
        if DRIFT {
            *x = [x[0] + dt * vv[0], x[1] + dt * vv[1], x[2] + dt * vv[2]];
            v2max = v2max.max(vv[0] * vv[0] + vv[1] * vv[1] + vv[2] * vv[2]);
        }
    }
    v2max
}

/// One pass over the particles: `kicks` half kicks (0, 1 or 2: the second
/// half of the previous step and the first of this one fuse into one pass
/// with the same arithmetic), then a drift by dt if `drift`. Returns the
/// largest speed after the kicks (0 without a drift).
fn pass(p: &mut Particles, dt: f64, g: [f64; 3], parallel: bool, kicks: usize, drift: bool) -> f64 {
    let f = |x: &mut [[f64; 3]],
             v: &mut [[f64; 3]],
             w: &mut [[f64; 3]],
             ft: &[[f64; 6]],
             im: &[f64],
             ii: &[f64]| { pass_chunk(x, v, w, ft, im, ii, dt, g, kicks, drift) };
    let v2 = if parallel && p.len() > CHUNK {
        p.pos
            .par_chunks_mut(CHUNK)
            .zip(p.vel.par_chunks_mut(CHUNK))
            .zip(p.omega.par_chunks_mut(CHUNK))
            .zip(
                p.ft.par_chunks(CHUNK)
                    .zip(p.inv_mass.par_chunks(CHUNK))
                    .zip(p.inv_inertia.par_chunks(CHUNK)),
            )
            .map(|(((x, v), w), ((ft, im), ii))| f(x, v, w, ft, im, ii))
            .reduce(|| 0.0, f64::max)
    } else {
        f(
            &mut p.pos,
            &mut p.vel,
            &mut p.omega,
            &p.ft,
            &p.inv_mass,
            &p.inv_inertia,
        )
    };
    v2.sqrt()
}

/// First half: kick by dt/2 (twice when `double`: the second half of the
/// previous step fused in), then drift by dt. Returns the largest speed.
pub fn kick_drift(p: &mut Particles, dt: f64, g: [f64; 3], parallel: bool, double: bool) -> f64 {
    pass(p, dt, g, parallel, if double { 2 } else { 1 }, true)
}
