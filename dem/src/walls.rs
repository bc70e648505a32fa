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

/// One species against the walls, for [`Walls::mantle_lanes`]: (Y~,
/// gamma_n, gamma_s, k_s) and (mu, mu_r, 0, 0).
pub(crate) fn wall_row(p: &PairParams) -> [[f64; 4]; 2] {
    [
        [p.k_n, p.gamma_n, p.gamma_s, p.k_s],
        [p.mu, p.mu_roll, 0.0, 0.0],
    ]
}

impl Walls {
    /// True when [`Walls::mantle_lanes`] may take the particle of radius r
    /// at x with history bits `on`: it touches the mantle and neither cap,
    /// and holds no cap history.
    #[inline(always)]
    pub(crate) fn mantle_only(&self, x: [f64; 3], r: f64, on: u8) -> bool {
        let rho2 = x[0] * x[0] + x[1] * x[1];
        let reach = self.radius_m - r;
        // (the caps' touch bits of Walls::forces)
        let caps = (x[2] < r) | (x[2] > self.length_m - r);
        self.enabled & (rho2 > reach * reach) & !caps & (on & 0b110 == 0)
    }

    /// [`Walls::forces`] for up to four particles `k[..valid]` that are
    /// all [`Walls::mantle_only`], one per SIMD lane, with the same
    /// arithmetic operation for operation (the branches of [`wall`] become
    /// selects), so that the results are the same bits; returns each
    /// lane's dissipated and wall power (`E`; zeros without). `x`, `v`, `w` are the rows ([`crate::state::Rows`]) of
    /// all slots; `xi`, `on`, `ft` those of the block starting at slot `lo`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn mantle_lanes<const E: bool>(
        &self,
        k: [usize; 4],
        valid: usize,
        x4: crate::state::RowView,
        v4: crate::state::RowView,
        w4: crate::state::RowView,
        species: &[u8],
        wall_rows: &[[[f64; 4]; 2]],
        lo: usize,
        xi: &mut [[f64; 9]],
        on: &mut [u8],
        ft: &mut [[f64; 6]],
        dt: f64,
    ) -> [[f64; 2]; 4] {
        use crate::simd::{add_row, columns, halves, neg};
        use wide::{f64x4 as V, CmpGt};
        let [x, y, z, r] = columns(k.map(|k| &x4[k]));
        let [vx, vy, vz, inv_i] = columns(k.map(|k| &v4[k]));
        let [wx, wy, wz, _] = columns(k.map(|k| &w4[k]));
        let h4: [[f64; 4]; 4] = k.map(|k| {
            let h = &xi[k - lo];
            [h[0], h[1], h[2], 0.0]
        });
        let [h0, h1, h2, _] = columns([&h4[0], &h4[1], &h4[2], &h4[3]]);
        let sp = k.map(|k| &wall_rows[species[k] as usize]);
        let [k_n, gamma_n, gamma_s, k_s] = columns(sp.map(|p| &p[0]));
        let [mu, mu_roll, _, _] = columns(sp.map(|p| &p[1]));
        let zero = V::splat(0.0);
        let dot = |a: [V; 3], b: [V; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let cross = |a: [V; 3], b: [V; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let sel = |m: V, a: [V; 3], b: [V; 3]| [0, 1, 2].map(|c| m.blend(a[c], b[c]));
        // Walls::forces: the mantle's normal and overlap
        let rho2 = x * x + y * y;
        let reach = V::splat(self.radius_m) - r;
        let rho = rho2.sqrt();
        let n = [x / rho, y / rho, zero];
        let delta = rho - reach;
        let p_c = [x + r * n[0], y + r * n[1], z + r * n[2]];
        let omega = V::splat(self.omega_rad_s);
        let vw = [V::splat(-self.omega_rad_s) * p_c[1], omega * p_c[0], zero];
        let ww = [zero, zero, omega];
        // contact::wall
        let w = [wx, wy, wz];
        let rn = [r * n[0], r * n[1], r * n[2]];
        let wxr = cross(w, rn);
        let vr = [
            vx + wxr[0] - vw[0],
            vy + wxr[1] - vw[1],
            vz + wxr[2] - vw[2],
        ];
        let vn = dot(vr, n);
        let fn_mag = k_n * delta + gamma_n * vn;
        let vt = [0, 1, 2].map(|c| vr[c] - vn * n[c]);
        let mut h = [h0, h1, h2];
        let hh = dot(h, h);
        let hn = dot(h, n);
        let hp = [0, 1, 2].map(|c| h[c] - hn * n[c]);
        let hp2 = dot(hp, hp);
        let s = hp2.cmp_gt(zero).blend((hh / hp2).sqrt(), zero);
        h = sel(hh.cmp_gt(zero), hp.map(|c| s * c), h);
        h = [0, 1, 2].map(|c| h[c] + vt[c] * dt);
        let mut ft_ = [0, 1, 2].map(|c| neg(k_s) * h[c] - gamma_s * vt[c]);
        let ft2 = dot(ft_, ft_);
        let cap = mu * fn_mag.abs();
        let slide = ft2.cmp_gt(cap * cap);
        let s = cap / ft2.sqrt();
        ft_ = sel(slide, ft_.map(|c| s * c), ft_);
        let inv = V::splat(1.0) / k_s;
        let held = [0, 1, 2].map(|c| neg(ft_[c] + gamma_s * vt[c]) * inv);
        let spring = k_s.cmp_gt(zero);
        h = sel(slide & spring, held, h);
        let f = [0, 1, 2].map(|c| neg(fn_mag) * n[c] + ft_[c]);
        let mut t = cross(rn, ft_);
        let wr = [0, 1, 2].map(|c| w[c] - ww[c]);
        let wr2 = dot(wr, wr);
        let wr_mag = wr2.sqrt();
        let t_mag =
            (mu_roll * r * fn_mag.abs()).min(V::splat(0.5) / (inv_i * V::splat(dt)) * wr_mag);
        let sr = neg(t_mag) / wr_mag;
        let roll = wr.map(|c| sr * c);
        let rolls = mu_roll.cmp_gt(zero) & wr2.cmp_gt(zero);
        t = sel(rolls, [0, 1, 2].map(|c| t[c] + roll[c]), t);
        // Walls::forces: the sums from zero, then into ft
        let rows = halves([
            zero + f[0],
            zero + f[1],
            zero + f[2],
            zero + t[0],
            zero + t[1],
            zero + t[2],
        ]);
        let mut e = [[0.0; 2]; 4];
        if E {
            // contact::wall's powers, then Walls::forces' sums from zero
            let e_old = hh.cmp_gt(zero).blend(V::splat(0.5) * k_s * hh, zero);
            let e_new = V::splat(0.5) * k_s * dot(h, h);
            let roll = sel(rolls, roll, [zero; 3]);
            let diss =
                gamma_n * vn * vn - dot(ft_, vt) - (e_new - e_old) / V::splat(dt) - dot(roll, wr);
            let power = dot(f, vw) + dot(roll, ww);
            let (d, p) = ((zero + diss).to_array(), (zero + power).to_array());
            e = [0, 1, 2, 3].map(|l| [d[l], p[l]]);
        }
        let h = h.map(|c| c.to_array());
        let spring = spring.move_mask();
        for l in 0..valid {
            let s = k[l] - lo;
            add_row(&mut ft[s], rows[l]);
            if spring & (1 << l) != 0 {
                xi[s][..3].copy_from_slice(&[h[0][l], h[1][l], h[2][l]]);
                on[s] |= 1;
            }
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use crate::species::{contact_time, gamma_for_restitution};

    fn params(k_s: f64, mu_roll: f64) -> PairParams {
        let (k, m) = (8e3, 1e-5);
        let g = gamma_for_restitution(k, m, 0.76);
        PairParams {
            k_n: k,
            gamma_n: g,
            gamma_s: 0.5 * g,
            k_s,
            mu: 0.4,
            mu_roll,
            m_eff: m,
            restitution: 0.76,
            contact_time_s: contact_time(k, m, g),
        }
    }

    /// The SIMD mantle law gives Walls::forces' bits, powers included:
    /// sticking and sliding, with and without a history, spring and
    /// rolling resistance.
    #[test]
    fn the_mantle_lanes_equal_the_scalar_law_bit_for_bit() {
        let walls = Walls {
            radius_m: 0.03,
            length_m: 0.07,
            omega_rad_s: 1.57,
            enabled: true,
        };
        let table = [
            params(0.0, 0.0),
            params(8e3 * 2.0 / 7.0, 0.0),
            params(8e3 * 2.0 / 7.0, 0.05),
            params(0.0, 0.05),
        ];
        let rows: Vec<[[f64; 4]; 2]> = table.iter().map(wall_row).collect();
        let mut rng = SplitMix64::new(11);
        let mut u = |a: f64, b: f64| a + (b - a) * rng.uniform();
        let n = 64;
        let (mut x4, mut v4, mut w4) = (vec![], vec![], vec![]);
        let (mut xi, mut on, mut ft, mut sp) = (vec![], vec![], vec![], vec![]);
        for i in 0..n {
            let r = u(0.001, 0.0015);
            let phi = u(0.0, std::f64::consts::TAU);
            // deep and slow contacts stick, shallow and fast ones slide
            let deep = i % 2 == 0;
            let rho = 0.03 - r + if deep { u(1e-5, 2e-4) } else { u(1e-9, 1e-7) };
            x4.push([rho * phi.cos(), rho * phi.sin(), u(0.01, 0.06), r]);
            let s = if deep { 1e-3 } else { 1.0 };
            v4.push([u(-s, s), u(-s, s), u(-s, s), 1.0 / (0.4 * 1e-5 * r * r)]);
            w4.push([u(-50.0, 50.0), u(-50.0, 50.0), u(-50.0, 50.0), 0.0]);
            let has = i % 3 != 0;
            let h = if has {
                [u(-1e-5, 1e-5), u(-1e-5, 1e-5), u(-1e-5, 1e-5)]
            } else {
                [0.0; 3]
            };
            xi.push([h[0], h[1], h[2], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
            on.push(has as u8);
            ft.push([
                u(-1.0, 1.0),
                u(-1.0, 1.0),
                u(-1.0, 1.0),
                0.0,
                -0.0,
                u(-1e-3, 1e-3),
            ]);
            sp.push((i % 4) as u8);
        }
        for i in 0..n {
            let x = x4[i];
            assert!(walls.mantle_only([x[0], x[1], x[2]], x[3], on[i]));
        }
        let (mut xi_s, mut on_s, mut ft_s) = (xi.clone(), on.clone(), ft.clone());
        let mut pw_s = vec![[0.0; 2]; n];
        for i in 0..n {
            let (x, v, w) = (x4[i], v4[i], w4[i]);
            pw_s[i] = walls.forces::<true>(
                [x[0], x[1], x[2]],
                [v[0], v[1], v[2]],
                [w[0], w[1], w[2]],
                x[3],
                v[3],
                &mut xi_s[i],
                &mut on_s[i],
                &table[sp[i] as usize],
                4e-6,
                &mut ft_s[i],
            );
        }
        // groups of 4, then one of 3 and one of 1 padded with their first
        let lo = 0;
        let mut k = 0;
        let mut pw = vec![[0.0; 2]; n];
        while k < n {
            let valid = (n - 1 - k).clamp(1, 4);
            let idx: [usize; 4] = std::array::from_fn(|l| if l < valid { k + l } else { k });
            let e = walls.mantle_lanes::<true>(
                idx,
                valid,
                crate::state::RowView::new(&x4),
                crate::state::RowView::new(&v4),
                crate::state::RowView::new(&w4),
                &sp,
                &rows,
                lo,
                &mut xi,
                &mut on,
                &mut ft,
                4e-6,
            );
            pw[k..k + valid].copy_from_slice(&e[..valid]);
            k += valid;
        }
        let bits = |a: &[f64]| a.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for i in 0..n {
            assert_eq!(bits(&ft[i]), bits(&ft_s[i]), "ft of {i}");
            assert_eq!(bits(&xi[i]), bits(&xi_s[i]), "xi of {i}");
            assert_eq!(on[i], on_s[i], "on of {i}");
            assert_eq!(bits(&pw[i]), bits(&pw_s[i]), "powers of {i}");
        }
        // with a history kept and without one (that sliding, sticking and
        // rolling occur here was checked by breaking each select in turn)
        assert!(on_s.contains(&1) && on_s.contains(&0));
    }
}
