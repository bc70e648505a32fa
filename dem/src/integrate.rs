//! Velocity Verlet for translation and rotation (second order, symplectic
//! for position-dependent forces; the velocity-dependent forces use the
//! half-step velocities, as LAMMPS's `fix nve/sphere` does):
//!
//!   v(t + dt/2) = v(t) + dt/2 (F(t)/m + g),   w(t + dt/2) = w(t) + dt/2 T(t)/I,
//!   x(t + dt)   = x(t) + dt v(t + dt/2),
//!   (forces at t + dt)
//!   v(t + dt)   = v(t + dt/2) + dt/2 (F(t + dt)/m + g),  likewise w.

use wide::f64x4 as V;

use crate::simd::{down1, keep_lane3, load4};
use crate::state::{Particles, Rows};

/// [`pass_chunk_k`] for run-time `kicks` (0, 1 or 2) and `drift`: each
/// combination compiled on its own, so that the kicks unroll.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn pass_chunk(
    x: &mut [[f64; 4]],
    v: &mut [[f64; 4]],
    w: &mut [[f64; 4]],
    ft: &[[f64; 6]],
    im: &[f64],
    dt: f64,
    g: [f64; 3],
    kicks: usize,
    drift: bool,
) -> f64 {
    match (kicks, drift) {
        (2, true) => pass_chunk_k::<2, true>(x, v, w, ft, im, dt, g),
        (1, true) => pass_chunk_k::<1, true>(x, v, w, ft, im, dt, g),
        (1, false) => pass_chunk_k::<1, false>(x, v, w, ft, im, dt, g),
        (0, true) => pass_chunk_k::<0, true>(x, v, w, ft, im, dt, g),
        (2, false) => pass_chunk_k::<2, false>(x, v, w, ft, im, dt, g),
        (0, false) => pass_chunk_k::<0, false>(x, v, w, ft, im, dt, g),
        (k, _) => panic!("pass_chunk: {k} half kicks (allowed 0, 1 or 2)"),
    }
}

/// One pass over a chunk of [`Rows`]: `KICKS` half kicks of v and w (each
/// `v + (dt/2) F/m + (dt/2) g`, `w + (dt/2) T/I`, in that order of
/// operations, with 1/I the rows' own), then, if `DRIFT`, `x += dt v`;
/// returns the largest |v|^2 after the kicks (0 without a drift). Every
/// particle is loaded and stored once, with the same arithmetic as separate
/// passes would do; each row's fourth entry stays as it is.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pass_chunk_k<const KICKS: usize, const DRIFT: bool>(
    x: &mut [[f64; 4]],
    v: &mut [[f64; 4]],
    w: &mut [[f64; 4]],
    ft: &[[f64; 6]],
    im: &[f64],
    dt: f64,
    g: [f64; 3],
) -> f64 {
    let h = 0.5 * dt;
    let hg = V::new([h * g[0], h * g[1], h * g[2], 0.0]);
    let vdt = V::splat(dt);
    let mut v2max: f64 = 0.0;
    for ((x, (v, w)), (ft, &im)) in x
        .iter_mut()
        .zip(v.iter_mut().zip(w.iter_mut()))
        .zip(ft.iter().zip(im))
    {
        // (the fourth lanes are garbage and never stored)
        let af = V::splat(h * im) * load4(ft, 0);
        let bt = V::splat(h * v[3]) * down1(load4(ft, 2));
        let (v0, w0) = (V::new(*v), V::new(*w));
        let (mut vv, mut ww) = (v0, w0);
        for _ in 0..KICKS {
            vv = vv + af + hg;
            ww += bt;
        }
        *v = keep_lane3(vv, v0);
        *w = keep_lane3(ww, w0);
        if DRIFT {
            let x0 = V::new(*x);
            *x = keep_lane3(x0 + vdt * vv, x0);
            let s = (vv * vv).to_array();
            let s = s[0] + s[1] + s[2];
            // (max without the NaN test: s > v2max is false for a NaN s,
            // as f64::max ignores it)
            if s > v2max {
                v2max = s;
            }
        }
    }
    v2max
}

/// One pass over all of `rows`: `kicks` half kicks (0, 1 or 2: the second
/// half of the previous step and the first of this one fuse into one pass
/// with the same arithmetic), then a drift by dt if `drift`. Returns the
/// largest speed after the kicks (0 without a drift).
pub(crate) fn pass(
    rows: &mut Rows,
    p: &Particles,
    dt: f64,
    g: [f64; 3],
    kicks: usize,
    drift: bool,
) -> f64 {
    let Rows { x, v, w, .. } = rows;
    pass_chunk(x, v, w, &p.ft, &p.inv_mass, dt, g, kicks, drift).sqrt()
}

/// First half: kick by dt/2 (twice when `double`: the second half of the
/// previous step fused in), then drift by dt. Returns the largest speed.
pub fn kick_drift(p: &mut Particles, dt: f64, g: [f64; 3], double: bool) -> f64 {
    let mut rows = Rows::default();
    rows.pack(p);
    let vmax = pass(&mut rows, p, dt, g, if double { 2 } else { 1 }, true);
    rows.unpack(p);
    vmax
}
