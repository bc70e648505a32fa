//! The force stage: every pair of the Verlet list (Eq. fn, Eq. fric1,
//! rolling) and every wall contact (Eq. fn, Eq. fric2), block by block.
//!
//! A block owns the forces of its own slots. The reaction of a pair whose j
//! lies in a later block is written to that pair's cross slot and added
//! after all blocks are done, in slot order. Every floating-point sum thus
//! runs in one fixed order whatever the number of threads, and the
//! trajectory is the same bit for bit on 1 or n threads.

use rayon::prelude::*;

use crate::contact::touching;
use crate::neighbor::{NeighborList, BLOCK};
use crate::species::PairTable;
use crate::state::Particles;
use crate::walls::Walls;

/// Buffers of the force stage, allocated once and reused.
#[derive(Debug, Clone, Default)]
pub struct ForceWorkspace {
    cross: Vec<[f64; 6]>,
    block_power: Vec<[f64; 3]>,
}

/// What one evaluation of the forces measured (energy output only).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForcePowers {
    /// Power dissipated in particle-particle contacts, W.
    pub pair_dissipation_w: f64,
    /// Power dissipated in wall contacts, W.
    pub wall_dissipation_w: f64,
    /// Power the walls deliver to the particles, W.
    pub wall_power_w: f64,
}

/// Computes `p.ft` (force and torque on every slot) and advances the wall
/// histories. `E` also returns the powers; `parallel` runs the blocks on the
/// current rayon pool.
pub fn compute<const E: bool>(
    p: &mut Particles,
    nl: &NeighborList,
    table: &PairTable,
    walls: &Walls,
    dt: f64,
    parallel: bool,
    ws: &mut ForceWorkspace,
) -> ForcePowers {
    let n = p.len();
    let nb = NeighborList::blocks(n);
    ws.cross.clear();
    ws.cross.resize(nl.cross_target.len(), [0.0; 6]);
    ws.block_power.clear();
    ws.block_power.resize(nb, [0.0; 3]);
    let pos = &p.pos;
    let vel = &p.vel;
    let omega = &p.omega;
    let radius = &p.radius;
    let inv_i = &p.inv_inertia;
    let species = &p.species;
    let ns = table.n;

    let run_block = |b: usize,
                     ft: &mut [[f64; 6]],
                     xi: &mut [[f64; 9]],
                     cross: &mut [[f64; 6]],
                     power: &mut [f64; 3]| {
        let lo = b * BLOCK;
        let hi = lo + ft.len();
        ft.fill([0.0; 6]);
        let cross_base = nl.cross_offsets[b] as usize;
        let mut pair_diss = 0.0;
        // Phase 1 compacts the touching pairs of a row without branches;
        // phase 2 computes their forces, iterations independent of each other.
        let mut touch = [0u32; 64];
        for i in lo..hi {
            let (xi_, vi, wi, ri, ii) = (pos[i], vel[i], omega[i], radius[i], inv_i[i]);
            let si = species[i] as usize * ns;
            let mut acc = ft[i - lo];
            let (r0, r1) = (nl.offsets[i] as usize, nl.offsets[i + 1] as usize);
            let mut start = r0;
            while start < r1 {
                let end = (start + touch.len()).min(r1);
                let mut cnt = 0;
                for q in start..end {
                    let j = nl.nbr[q] as usize;
                    let xj = pos[j];
                    let d = [xj[0] - xi_[0], xj[1] - xi_[1], xj[2] - xi_[2]];
                    let rs = ri + radius[j];
                    touch[cnt] = q as u32;
                    cnt += (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rs * rs) as usize;
                }
                for &q in &touch[..cnt] {
                    let q = q as usize;
                    let j = nl.nbr[q] as usize;
                    let xj = pos[j];
                    let c = touching::<E>(
                        [xj[0] - xi_[0], xj[1] - xi_[1], xj[2] - xi_[2]],
                        vi,
                        vel[j],
                        wi,
                        omega[j],
                        ri,
                        radius[j],
                        ii,
                        inv_i[j],
                        &table.pp[si + species[j] as usize],
                        dt,
                    );
                    for k in 0..3 {
                        acc[k] += c.f[k];
                        acc[3 + k] += c.ti[k];
                    }
                    if E {
                        pair_diss += c.dissipation_w;
                    }
                    let react = [-c.f[0], -c.f[1], -c.f[2], c.tj[0], c.tj[1], c.tj[2]];
                    let s = nl.slot[q];
                    if s == u32::MAX {
                        let t = &mut ft[j - lo];
                        for k in 0..6 {
                            t[k] += react[k];
                        }
                    } else {
                        cross[s as usize - cross_base] = react;
                    }
                }
                start = end;
            }
            ft[i - lo] = acc;
        }
        let mut wall_diss = 0.0;
        let mut wall_power = 0.0;
        for i in lo..hi {
            let w = walls.forces::<E>(
                pos[i],
                vel[i],
                omega[i],
                radius[i],
                inv_i[i],
                &mut xi[i - lo],
                &table.wall[species[i] as usize],
                dt,
            );
            let t = &mut ft[i - lo];
            for k in 0..3 {
                t[k] += w.f[k];
                t[3 + k] += w.t[k];
            }
            if E {
                wall_diss += w.dissipation_w;
                wall_power += w.wall_power_w;
            }
        }
        *power = [pair_diss, wall_diss, wall_power];
    };

    // Split the cross buffer by block (fixed ranges from the list).
    let mut jobs = Vec::with_capacity(nb);
    {
        let mut rest: &mut [[f64; 6]] = &mut ws.cross;
        let mut ft_rest: &mut [[f64; 6]] = &mut p.ft;
        let mut xi_rest: &mut [[f64; 9]] = &mut p.wall_xi;
        let mut pw_rest: &mut [[f64; 3]] = &mut ws.block_power;
        for b in 0..nb {
            let len = (nl.cross_offsets[b + 1] - nl.cross_offsets[b]) as usize;
            let (c, r) = std::mem::take(&mut rest).split_at_mut(len);
            rest = r;
            let m = BLOCK.min(ft_rest.len());
            let (f, fr) = std::mem::take(&mut ft_rest).split_at_mut(m);
            ft_rest = fr;
            let (x, xr) = std::mem::take(&mut xi_rest).split_at_mut(m);
            xi_rest = xr;
            let (pw, pr) = std::mem::take(&mut pw_rest).split_at_mut(1);
            pw_rest = pr;
            jobs.push((b, f, x, c, &mut pw[0]));
        }
    }
    if parallel && nb > 1 {
        jobs.into_par_iter()
            .for_each(|(b, f, x, c, pw)| run_block(b, f, x, c, pw));
    } else {
        for (b, f, x, c, pw) in jobs {
            run_block(b, f, x, c, pw);
        }
    }
    for (s, &j) in nl.cross_target.iter().enumerate() {
        let t = &mut p.ft[j as usize];
        let c = ws.cross[s];
        for k in 0..6 {
            t[k] += c[k];
        }
    }
    let mut out = ForcePowers::default();
    if E {
        for pw in &ws.block_power {
            out.pair_dissipation_w += pw[0];
            out.wall_dissipation_w += pw[1];
            out.wall_power_w += pw[2];
        }
    }
    out
}
