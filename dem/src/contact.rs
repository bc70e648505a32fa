//! The contact laws of Section "Numerical Model": Eq. (fn) in the normal
//! direction, Eq. (fric1) between particles, Eq. (fric2) at the walls, and a
//! rolling resistance, each for one contact.
//!
//! Conventions: `n` is the unit normal from particle i towards its partner
//! (the other particle, or the wall); the overlap is delta = R_i + R_j -
//! |r_ij| (R_i - distance to the wall for a wall); `v_rel` is the velocity of
//! i's contact point minus its partner's, so v_n = v_rel . n > 0 while the
//! contact closes.

use crate::species::PairParams;

/// a . b
#[inline(always)]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a x b
#[inline(always)]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The force and torques of one particle-particle contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairForce {
    /// Force on i (the force on j is its negative), N.
    pub f: [f64; 3],
    /// Torque on i, N m.
    pub ti: [f64; 3],
    /// Torque on j, N m.
    pub tj: [f64; 3],
    /// Power dissipated by the damping, friction and rolling resistance, W.
    pub dissipation_w: f64,
}

/// Eq. (fn) and Eq. (fric1) for the pair (i, j), with rolling resistance;
/// `None` when the spheres do not touch. See [`touching_lanes`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn pair<const E: bool>(
    xi: [f64; 3],
    xj: [f64; 3],
    vi: [f64; 3],
    vj: [f64; 3],
    wi: [f64; 3],
    wj: [f64; 3],
    ri: f64,
    rj: f64,
    inv_ii: f64,
    inv_ij: f64,
    p: &PairParams,
    dt: f64,
) -> Option<PairForce> {
    let d = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
    let rs = ri + rj;
    if dot(d, d) >= rs * rs {
        return None;
    }
    // One contact in every lane of the kernel the force stage uses.
    let c = Lanes {
        d: d.map(|x| [x; LANES]),
        dv: [0, 1, 2].map(|k| [vi[k] - vj[k]; LANES]),
        wi: wi.map(|x| [x; LANES]),
        wj: wj.map(|x| [x; LANES]),
        ri: [ri; LANES],
        rj: [rj; LANES],
        inv_i_sum: [inv_ii + inv_ij; LANES],
        k_n: [p.k_n; LANES],
        gamma_n: [p.gamma_n; LANES],
        gamma_s: [p.gamma_s; LANES],
        mu: [p.mu; LANES],
        mu_roll: [p.mu_roll; LANES],
    };
    let o = touching_lanes::<E>(&c, dt);
    Some(PairForce {
        f: [o.f[0][0], o.f[1][0], o.f[2][0]],
        ti: [o.ti[0][0], o.ti[1][0], o.ti[2][0]],
        tj: [o.tj[0][0], o.tj[1][0], o.tj[2][0]],
        dissipation_w: o.dissipation_w[0],
    })
}

/// Contacts computed together, one per SIMD lane.
pub const LANES: usize = 4;

/// The inputs of [`LANES`] particle-particle contacts, one per lane
/// (structure of arrays, so that the kernel vectorises).
#[derive(Debug, Clone, Copy, Default)]
pub struct Lanes {
    /// x_j - x_i.
    pub d: [[f64; LANES]; 3],
    /// v_i - v_j.
    pub dv: [[f64; LANES]; 3],
    /// w_i.
    pub wi: [[f64; LANES]; 3],
    /// w_j.
    pub wj: [[f64; LANES]; 3],
    /// R_i.
    pub ri: [f64; LANES],
    /// R_j.
    pub rj: [f64; LANES],
    /// 1 / I_i + 1 / I_j.
    pub inv_i_sum: [f64; LANES],
    /// Y~.
    pub k_n: [f64; LANES],
    /// gamma_n.
    pub gamma_n: [f64; LANES],
    /// gamma_s.
    pub gamma_s: [f64; LANES],
    /// mu.
    pub mu: [f64; LANES],
    /// mu_r.
    pub mu_roll: [f64; LANES],
}

/// The outputs of [`touching_lanes`].
#[derive(Debug, Clone, Copy, Default)]
pub struct LaneForces {
    /// Force on i.
    pub f: [[f64; LANES]; 3],
    /// Torque on i.
    pub ti: [[f64; LANES]; 3],
    /// Torque on j.
    pub tj: [[f64; LANES]; 3],
    /// Dissipated power (energy output only).
    pub dissipation_w: [f64; LANES],
}

/// Eq. (fn) and Eq. (fric1) for two spheres that touch (|d| < R_i + R_j,
/// d = x_j - x_i), with rolling resistance:
///
/// - Eq. (fn): F_n = -Y~ (R_i + R_j - r_ij . n) - gamma_n v_rel . n, along n;
/// - Eq. (fric1): F_s = -min(gamma_s |v_s|, mu |F_n|) along the sliding
///   direction s = v_s / |v_s|, with v_s = v_rel - (v_rel . n) n;
/// - rolling: a torque -min(mu_r R_eff |F_n|, c |w_r|) w_r / |w_r| on i (and
///   its negative on j) against w_r = w_i - w_j, R_eff = R_i R_j / (R_i +
///   R_j); the viscous branch c = I_eff / (2 dt) keeps the torque from
///   reversing the relative spin within one step.
///
/// For [`LANES`] contacts at once in packed SIMD (`wide`'s f64x4), branch
/// free (the caps are selects; rolling resistance is always evaluated, and
/// with mu_r = 0 it is exactly zero), so that consecutive contacts do not
/// wait on each other's square roots and divisions. `E` turns on the
/// dissipated power (energy output only).
#[inline(always)]
pub fn touching_lanes<const E: bool>(c: &Lanes, dt: f64) -> LaneForces {
    let v = V::new;
    let v3 = |a: &[[f64; LANES]; 3]| [v(a[0]), v(a[1]), v(a[2])];
    let o = touching_v::<E, { roll::LANES }>(
        &LanesV {
            d: v3(&c.d),
            dv: v3(&c.dv),
            wi: v3(&c.wi),
            wj: v3(&c.wj),
            ri: v(c.ri),
            rj: v(c.rj),
            inv_i_sum: v(c.inv_i_sum),
            mu_reff: V::splat(0.0),
            c_roll: V::splat(0.0),
            k_n: v(c.k_n),
            gamma_n: v(c.gamma_n),
            gamma_s: v(c.gamma_s),
            mu: v(c.mu),
            mu_roll: v(c.mu_roll),
        },
        dt,
    );
    let a3 = |x: [V; 3]| x.map(|x| x.to_array());
    LaneForces {
        f: a3(o.f),
        ti: a3(o.ti),
        tj: a3(o.tj),
        dissipation_w: o.dissipation_w.to_array(),
    }
}

type V = wide::f64x4;

/// [`Lanes`] in SIMD registers.
#[derive(Clone, Copy)]
pub(crate) struct LanesV {
    pub d: [V; 3],
    pub dv: [V; 3],
    pub wi: [V; 3],
    pub wj: [V; 3],
    pub ri: V,
    pub rj: V,
    pub inv_i_sum: V,
    /// mu_r R_eff and I_eff / (2 dt) (read with [`roll::TYPES`] only).
    pub mu_reff: V,
    pub c_roll: V,
    pub k_n: V,
    pub gamma_n: V,
    pub gamma_s: V,
    pub mu: V,
    pub mu_roll: V,
}

/// [`LaneForces`] in SIMD registers.
#[derive(Clone, Copy)]
pub(crate) struct LaneForcesV {
    pub f: [V; 3],
    pub ti: [V; 3],
    pub tj: [V; 3],
    pub dissipation_w: V,
}

/// How [`touching_v`] treats rolling resistance.
pub(crate) mod roll {
    /// Every lane has mu_r = 0: left out.
    pub const NONE: u8 = 0;
    /// R_eff and I_eff / (2 dt) from the lanes' radii and inertias.
    pub const LANES: u8 = 1;
    /// R_eff and I_eff / (2 dt) given in [`super::LanesV`] (the same
    /// arithmetic, done once per pair of species).
    pub const TYPES: u8 = 2;
}

/// R_eff = R_i R_j / (R_i + R_j) and I_eff / (2 dt), I_eff = 1 / (1/I_i +
/// 1/I_j), as the rolling resistance of [`touching_lanes`] computes them.
#[inline(always)]
pub(crate) fn roll_consts(ri: V, rj: V, inv_i_sum: V, dt: f64) -> (V, V) {
    let reff = ri * rj / (ri + rj);
    let i_eff = V::splat(1.0) / inv_i_sum;
    (reff, V::splat(0.5) * i_eff / V::splat(dt))
}

/// [`touching_lanes`] on registers (the force stage builds its lanes
/// there); `R` is one of [`roll`].
#[inline(always)]
pub(crate) fn touching_v<const E: bool, const R: u8>(c: &LanesV, dt: f64) -> LaneForcesV {
    let dot3 = |a: &[V; 3], b: &[V; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross3 = |a: &[V; 3], b: &[V; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let tiny = V::splat(1e-300);
    let (d, ri, rj) = (c.d, c.ri, c.rj);
    let rs = ri + rj;
    let r = dot3(&d, &d).sqrt();
    let inv_r = V::splat(1.0) / r;
    let n = [d[0] * inv_r, d[1] * inv_r, d[2] * inv_r];
    let delta = rs - r;
    let (wi, wj) = (c.wi, c.wj);
    let w = [
        ri * wi[0] + rj * wj[0],
        ri * wi[1] + rj * wj[1],
        ri * wi[2] + rj * wj[2],
    ];
    let wxn = cross3(&w, &n);
    let (dv, inv_i_sum) = (c.dv, c.inv_i_sum);
    let vr = [dv[0] + wxn[0], dv[1] + wxn[1], dv[2] + wxn[2]];
    let vn = dot3(&vr, &n);
    let [k_n, gamma_n, gamma_s, mu, mu_roll] = [c.k_n, c.gamma_n, c.gamma_s, c.mu, c.mu_roll];
    let fn_mag = k_n * delta + gamma_n * vn;
    let vt = [vr[0] - vn * n[0], vr[1] - vn * n[1], vr[2] - vn * n[2]];
    let vt_mag = dot3(&vt, &vt).sqrt();
    // (fast_min and fast_max: plain vminpd and vmaxpd. They differ from
    // min and max only where an operand is NaN, and then the forces are
    // NaN either way.)
    let ft_mag = (gamma_s * vt_mag).fast_min(mu * fn_mag.abs());
    let s = -ft_mag / vt_mag.fast_max(tiny);
    let ft = [s * vt[0], s * vt[1], s * vt[2]];
    let nxf = cross3(&n, &ft);
    let f = [0, 1, 2].map(|k| -fn_mag * n[k] + ft[k]);
    if R == roll::NONE {
        // mu_r = 0 in every lane: the torque of rolling resistance is zero
        // (adding it would change at most the sign of a zero torque)
        return LaneForcesV {
            f,
            ti: [0, 1, 2].map(|k| ri * nxf[k]),
            tj: [0, 1, 2].map(|k| rj * nxf[k]),
            dissipation_w: if E {
                gamma_n * vn * vn + ft_mag * vt_mag
            } else {
                V::splat(0.0)
            },
        };
    }
    let wr = [wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2]];
    let wr_mag = dot3(&wr, &wr).sqrt();
    // (mu_r R_eff, given or from the lanes: the same product either way)
    let (mu_reff, c_roll) = if R == roll::TYPES {
        (c.mu_reff, c.c_roll)
    } else {
        let (reff, c_roll) = roll_consts(ri, rj, inv_i_sum, dt);
        (mu_roll * reff, c_roll)
    };
    let t_mag = (mu_reff * fn_mag.abs()).fast_min(c_roll * wr_mag);
    let sr = -t_mag / wr_mag.fast_max(tiny);
    LaneForcesV {
        f,
        ti: [0, 1, 2].map(|k| ri * nxf[k] + sr * wr[k]),
        tj: [0, 1, 2].map(|k| rj * nxf[k] - sr * wr[k]),
        dissipation_w: if E {
            gamma_n * vn * vn + ft_mag * vt_mag + t_mag * wr_mag
        } else {
            V::splat(0.0)
        },
    }
}

/// The force and torque of one particle-wall contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WallForce {
    /// Force on the particle, N.
    pub f: [f64; 3],
    /// Torque on the particle, N m.
    pub t: [f64; 3],
    /// Power dissipated, W (energy output only).
    pub dissipation_w: f64,
    /// Power the moving wall delivers to the particle, W (energy output only).
    pub wall_power_w: f64,
}

/// Eq. (fn) and Eq. (fric2) for a particle touching a wall: the wall is a
/// particle of infinite mass and radius moving with velocity `vw` at the
/// contact point and spinning at `ww`. `xi` is the contact's tangential
/// spring history: it is turned into the current tangent plane (keeping its
/// length), advanced by v_s dt, and cut back to the Coulomb limit,
///
///   F_s = -min(|k_s xi + gamma_t v_s|, mu |F_n|) (direction of k_s xi + gamma_t v_s),
///
/// which is Eq. (fric2) for gamma_t = 0 (`contact.wall_gamma_s_ratio`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn wall<const E: bool>(
    n: [f64; 3],
    delta: f64,
    v: [f64; 3],
    w: [f64; 3],
    r: f64,
    inv_i: f64,
    vw: [f64; 3],
    ww: [f64; 3],
    xi: &mut [f64],
    p: &PairParams,
    dt: f64,
) -> WallForce {
    let rn = [r * n[0], r * n[1], r * n[2]];
    let wxr = cross(w, rn);
    let vr = [
        v[0] + wxr[0] - vw[0],
        v[1] + wxr[1] - vw[1],
        v[2] + wxr[2] - vw[2],
    ];
    let vn = dot(vr, n);
    let fn_mag = p.k_n * delta + p.gamma_n * vn;
    let vt = [vr[0] - vn * n[0], vr[1] - vn * n[1], vr[2] - vn * n[2]];
    // Turn the history into the tangent plane, keeping its length.
    let mut h = [xi[0], xi[1], xi[2]];
    let h2 = dot(h, h);
    let mut e_old = 0.0;
    if h2 > 0.0 {
        let hn = dot(h, n);
        let hp = [h[0] - hn * n[0], h[1] - hn * n[1], h[2] - hn * n[2]];
        let hp2 = dot(hp, hp);
        let s = if hp2 > 0.0 { (h2 / hp2).sqrt() } else { 0.0 };
        h = [s * hp[0], s * hp[1], s * hp[2]];
        if E {
            e_old = 0.5 * p.k_s * h2;
        }
    }
    for k in 0..3 {
        h[k] += vt[k] * dt;
    }
    let mut ft = [
        -p.k_s * h[0] - p.gamma_s * vt[0],
        -p.k_s * h[1] - p.gamma_s * vt[1],
        -p.k_s * h[2] - p.gamma_s * vt[2],
    ];
    let ft2 = dot(ft, ft);
    let cap = p.mu * fn_mag.abs();
    if ft2 > cap * cap {
        let s = cap / ft2.sqrt();
        ft = [s * ft[0], s * ft[1], s * ft[2]];
        if p.k_s > 0.0 {
            // Sliding: the spring holds what the Coulomb limit allows.
            let inv = 1.0 / p.k_s;
            h = [
                -(ft[0] + p.gamma_s * vt[0]) * inv,
                -(ft[1] + p.gamma_s * vt[1]) * inv,
                -(ft[2] + p.gamma_s * vt[2]) * inv,
            ];
        }
    }
    if p.k_s > 0.0 {
        xi[..3].copy_from_slice(&h);
    }
    let mut out = WallForce {
        f: [
            -fn_mag * n[0] + ft[0],
            -fn_mag * n[1] + ft[1],
            -fn_mag * n[2] + ft[2],
        ],
        t: cross(rn, ft),
        ..Default::default()
    };
    let mut roll = [0.0; 3];
    if p.mu_roll > 0.0 {
        let wr = [w[0] - ww[0], w[1] - ww[1], w[2] - ww[2]];
        let wr2 = dot(wr, wr);
        if wr2 > 0.0 {
            let wr_mag = wr2.sqrt();
            let t_mag = (p.mu_roll * r * fn_mag.abs()).min(0.5 / (inv_i * dt) * wr_mag);
            let s = -t_mag / wr_mag;
            roll = [s * wr[0], s * wr[1], s * wr[2]];
            for k in 0..3 {
                out.t[k] += roll[k];
            }
        }
    }
    if E {
        let e_new = 0.5 * p.k_s * dot(h, h);
        let wr = [w[0] - ww[0], w[1] - ww[1], w[2] - ww[2]];
        out.dissipation_w =
            p.gamma_n * vn * vn - dot(ft, vt) - (e_new - e_old) / dt - dot(roll, wr);
        out.wall_power_w = dot(out.f, vw) + dot(roll, ww);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::species::{contact_time, gamma_for_restitution};

    fn params(mu: f64) -> PairParams {
        let m = 1e-5;
        let g = gamma_for_restitution(8e3, m, 0.58);
        PairParams {
            k_n: 8e3,
            gamma_n: g,
            gamma_s: 0.5 * g,
            k_s: 0.0,
            mu,
            mu_roll: 0.0,
            m_eff: m,
            restitution: 0.58,
            contact_time_s: contact_time(8e3, m, g),
        }
    }

    /// Without rolling resistance (mu_r = 0) the kernel that leaves it out
    /// gives the same forces and torques as the full one (equal values; at
    /// most the sign of a zero may differ).
    #[test]
    fn the_kernel_without_rolling_equals_the_full_one_at_mu_r_zero() {
        let p = params(0.3);
        let mut rng = crate::rng::SplitMix64::new(5);
        let mut u = |a: f64, b: f64| a + (b - a) * rng.uniform();
        type V = wide::f64x4;
        let mut r = |a: f64, b: f64| V::new([u(a, b), u(a, b), u(a, b), u(a, b)]);
        for _ in 0..200 {
            let ri = r(0.001, 0.0015);
            let rj = r(0.001, 0.0015);
            let dir = [r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)];
            let len = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
            let gap = r(0.95, 0.9999);
            let d = dir.map(|c| c / len * (ri + rj) * gap);
            let c = LanesV {
                d,
                dv: [r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)],
                wi: [r(-50.0, 50.0), r(-50.0, 50.0), r(-50.0, 50.0)],
                wj: [r(-50.0, 50.0), r(-50.0, 50.0), r(-50.0, 50.0)],
                ri,
                rj,
                inv_i_sum: r(1e9, 1e10),
                mu_reff: V::splat(0.0),
                c_roll: V::splat(0.0),
                k_n: V::splat(p.k_n),
                gamma_n: V::splat(p.gamma_n),
                gamma_s: V::splat(p.gamma_s),
                mu: V::splat(p.mu),
                mu_roll: V::splat(0.0),
            };
            let (a, b) = (
                touching_v::<true, { roll::LANES }>(&c, 4e-6),
                touching_v::<true, { roll::NONE }>(&c, 4e-6),
            );
            for k in 0..3 {
                assert_eq!(a.f[k].to_array(), b.f[k].to_array());
                assert_eq!(a.ti[k].to_array(), b.ti[k].to_array());
                assert_eq!(a.tj[k].to_array(), b.tj[k].to_array());
            }
            assert_eq!(a.dissipation_w.to_array(), b.dissipation_w.to_array());
        }
    }

    #[test]
    fn newtons_third_law_and_the_coulomb_cap() {
        let p = params(0.3);
        let f = pair::<true>(
            [0.0; 3],
            [0.0019, 0.0, 0.0],
            [0.0, 30.0, 0.0],
            [0.0; 3],
            [10.0, 0.0, 5.0],
            [0.0, -4.0, 0.0],
            0.001,
            0.001,
            1.0,
            1.0,
            &p,
            1e-6,
        )
        .unwrap();
        let fnorm = f.f[0].abs();
        let ft = (f.f[1].powi(2) + f.f[2].powi(2)).sqrt();
        assert!(ft <= 0.3 * fnorm * (1.0 + 1e-12), "{ft} > mu {fnorm}");
        assert!(
            (ft - 0.3 * fnorm).abs() < 1e-12 * fnorm,
            "fast sliding is at the cap"
        );
        assert!(f.dissipation_w > 0.0);
        assert!(pair::<false>(
            [0.0; 3],
            [0.0021, 0.0, 0.0],
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            0.001,
            0.001,
            1.0,
            1.0,
            &p,
            1e-6
        )
        .is_none());
    }
}
