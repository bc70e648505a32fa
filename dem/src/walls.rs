//! The drum: a cylindrical mantle of radius R about the z axis and two flat
//! end caps at z = 0 and z = L, all rotating rigidly at omega about +z. A
//! wall point p moves with omega z^ x p.

use crate::contact::{wall, WallForce};
use crate::species::PairParams;

/// The rotating cylinder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walls {
    /// Inner radius, m.
    pub radius_m: f64,
    /// Inner length, m.
    pub length_m: f64,
    /// Angular velocity about +z, rad/s.
    pub omega_rad_s: f64,
    /// False removes the walls (free particles, for tests).
    pub enabled: bool,
}

impl Walls {
    /// Velocity of the wall point p.
    #[inline(always)]
    pub fn velocity(&self, p: [f64; 3]) -> [f64; 3] {
        [-self.omega_rad_s * p[1], self.omega_rad_s * p[0], 0.0]
    }

    /// Eq. (fn) + Eq. (fric2) for one particle against the mantle and both
    /// caps; `xi` is its history (mantle, left, right) and `on` the bits of
    /// the slots that may be non-zero. A slot it no longer touches is
    /// cleared; a particle that touches nothing and has no history returns
    /// at once, without reading `xi`. Adds the force and torque to `ft` and
    /// returns the dissipated power and the wall's power (energy output).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn forces<const E: bool>(
        &self,
        x: [f64; 3],
        v: [f64; 3],
        w: [f64; 3],
        r: f64,
        inv_i: f64,
        xi: &mut [f64; 9],
        on: &mut u8,
        p: &PairParams,
        dt: f64,
        ft: &mut [f64; 6],
    ) -> [f64; 2] {
        if !self.enabled {
            return [0.0; 2];
        }
        let rho2 = x[0] * x[0] + x[1] * x[1];
        let reach = self.radius_m - r;
        let touch = (rho2 > reach * reach) as u8
            | (((x[2] < r) as u8) << 1)
            | (((x[2] > self.length_m - r) as u8) << 2);
        if touch == 0 && *on == 0 {
            return [0.0; 2];
        }
        let mut out = WallForce::default();
        let stale = *on & !touch;
        for s in 0..3 {
            if stale & (1 << s) != 0 {
                xi[3 * s..3 * s + 3].fill(0.0);
            }
        }
        *on &= touch;
        let ww = [0.0, 0.0, self.omega_rad_s];
        // One loop over the slots (mantle, left cap, right cap), so that
        // the contact law is inlined once.
        for s in 0..3 {
            if touch & (1 << s) == 0 {
                continue;
            }
            let (n, delta) = match s {
                0 => {
                    let rho = rho2.sqrt();
                    ([x[0] / rho, x[1] / rho, 0.0], rho - reach)
                }
                1 => ([0.0, 0.0, -1.0], r - x[2]),
                _ => ([0.0, 0.0, 1.0], r - (self.length_m - x[2])),
            };
            let h: &mut [f64; 3] = (&mut xi[3 * s..3 * s + 3]).try_into().expect("three");
            let p_c = [x[0] + r * n[0], x[1] + r * n[1], x[2] + r * n[2]];
            let f = wall::<E>(n, delta, v, w, r, inv_i, self.velocity(p_c), ww, h, p, dt);
            for k in 0..3 {
                out.f[k] += f.f[k];
                out.t[k] += f.t[k];
            }
            out.dissipation_w += f.dissipation_w;
            out.wall_power_w += f.wall_power_w;
        }
        if p.k_s > 0.0 {
            *on |= touch;
        }
        for k in 0..3 {
            ft[k] += out.f[k];
            ft[3 + k] += out.t[k];
        }
        [out.dissipation_w, out.wall_power_w]
    }

    /// True when a particle of radius r at x touches the mantle or a cap
    /// (the test [`Walls::forces`] starts with; false without walls).
    #[inline(always)]
    pub fn touches(&self, x: [f64; 3], r: f64) -> bool {
        let rho2 = x[0] * x[0] + x[1] * x[1];
        let reach = self.radius_m - r;
        self.enabled & ((rho2 > reach * reach) | (x[2] < r) | (x[2] > self.length_m - r))
    }

    /// True when the centre of a particle of radius r lies where no
    /// particle can be (beyond the walls by more than its radius), or is NaN.
    pub fn escaped(&self, x: [f64; 3], r: f64) -> bool {
        if !(x[0].is_finite() && x[1].is_finite() && x[2].is_finite()) {
            return true;
        }
        if !self.enabled {
            return false;
        }
        let rho2 = x[0] * x[0] + x[1] * x[1];
        let lim = self.radius_m + r;
        rho2 > lim * lim || x[2] < -r || x[2] > self.length_m + r
    }
}
