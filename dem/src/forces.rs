//! The force stage: every pair of the Verlet list (Eq. fn, Eq. fric1,
//! rolling) and every wall contact (Eq. fn, Eq. fric2), block by block.
//!
//! A block owns the forces of its own slots. The reaction of a touching pair
//! whose j lies in a later block goes to the block's cross list, and the
//! lists are added after all blocks are done, in block and pair order. Every floating-point sum thus
//! runs in one fixed order whatever the number of threads, and the
//! trajectory is the same bit for bit on 1 or n threads.

use rayon::prelude::*;

use crate::contact::{touching_lanes, LaneForces, Lanes, LANES};
use crate::neighbor::{NeighborList, BLOCK};
use crate::species::PairTable;
use crate::state::Particles;
use crate::walls::Walls;

/// Buffers of the force stage, allocated once and reused.
#[derive(Debug, Clone, Default)]
pub struct ForceWorkspace {
    blocks: Vec<BlockScratch>,
    block_power: Vec<[f64; 3]>,
}

/// Per-block scratch, kept between steps so that no step allocates or clears it.
#[derive(Debug, Clone, Default)]
struct BlockScratch {
    /// Reactions on particles of later blocks, in pair order.
    cross: Vec<(u32, [f64; 6])>,
    /// (i << 32) | j of each touching pair of a chunk.
    touching: Vec<u64>,
    /// The forces of a chunk's touching pairs, LANES at a time.
    out: Vec<LaneForces>,
}

/// `s[i]` without a bounds check (the pair loop's gathers).
///
/// # Safety
/// `i < s.len()`.
#[inline(always)]
unsafe fn at<T: Copy>(s: &[T], i: usize) -> T {
    debug_assert!(i < s.len());
    // SAFETY: the caller guarantees i < s.len().
    unsafe { *s.get_unchecked(i) }
}

/// Touching pairs per chunk of the force stage.
const CHUNK: usize = 64;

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
    // The list's indices are below the particle count it was built for.
    assert_eq!(nl.built_for(), n, "the neighbour list is stale: rebuild it");
    let nb = NeighborList::blocks(n);
    ws.blocks.resize_with(nb, || BlockScratch {
        cross: vec![],
        touching: vec![0; CHUNK],
        out: vec![LaneForces::default(); CHUNK / LANES],
    });
    ws.block_power.clear();
    ws.block_power.resize(nb, [0.0; 3]);
    let pos = &p.pos;
    let vel = &p.vel;
    let omega = &p.omega;
    let radius = &p.radius;
    let inv_i = &p.inv_inertia;
    let species = &p.species;
    let ns = table.n;
    // Every species has a row of the pair table (the pair loop reads it unchecked).
    assert!(
        table.pp.len() >= ns * ns && species.iter().all(|&s| (s as usize) < ns),
        "a particle's species has no row in the pair table"
    );

    let run_block = |b: usize,
                     ft: &mut [[f64; 6]],
                     xi: &mut [[f64; 9]],
                     on: &mut [u8],
                     scratch: &mut BlockScratch,
                     power: &mut [f64; 3]| {
        let lo = b * BLOCK;
        let hi = lo + ft.len();
        ft.fill([0.0; 6]);
        let mut pair_diss = 0.0;
        // 1. Find the touching pairs of the block, in list order, a chunk at
        //    a time (branch-free compaction).
        // 2. Compute their forces LANES at a time (packed SIMD).
        // 3. Add them to both particles in list order, so that every sum
        //    runs in the order of the list.
        let BlockScratch {
            cross,
            touching: cp,
            out,
        } = scratch;
        cross.clear();
        let mut q = nl.offsets[lo] as usize;
        let q_end = nl.offsets[hi] as usize;
        assert!(q_end <= nl.nbr.len() && q_end <= nl.pair_i.len());
        while q < q_end {
            // One flat loop over the block's pairs (no rows: no exits to mispredict).
            let mut cnt = 0;
            let end = (q + CHUNK).min(q_end);
            for qq in q..end {
                // SAFETY: qq < q_end <= the list's length (asserted above), and
                // every i and j of the list is below its build's particle
                // count, which `compute` asserted equals `n`.
                let (i, j, xi_, xj, ri, rj) = unsafe {
                    let i = at(&nl.pair_i, qq) as usize;
                    let j = at(&nl.nbr, qq) as usize;
                    (i, j, at(pos, i), at(pos, j), at(radius, i), at(radius, j))
                };
                let d = [xj[0] - xi_[0], xj[1] - xi_[1], xj[2] - xi_[2]];
                let rs = ri + rj;
                // SAFETY: cnt <= qq - q < CHUNK = cp.len().
                unsafe { *cp.get_unchecked_mut(cnt) = ((i as u64) << 32) | j as u64 };
                cnt += (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rs * rs) as usize;
            }
            q = end;
            for g in 0..cnt.div_ceil(LANES) {
                // Pad the last group with its first contact.
                let m: [usize; LANES] = std::array::from_fn(|l| {
                    if g * LANES + l < cnt {
                        g * LANES + l
                    } else {
                        g * LANES
                    }
                });
                // SAFETY: m < cnt <= CHUNK = cp.len(); a and b are below n
                // (see phase 1), and every species is below the table's
                // count (checked when the particles were made).
                let a: [usize; LANES] = m.map(|m| unsafe { (at(cp, m) >> 32) as usize });
                let b: [usize; LANES] = m.map(|m| unsafe { (at(cp, m) & 0xffff_ffff) as usize });
                let pp: [&crate::species::PairParams; LANES] = std::array::from_fn(|l| unsafe {
                    let k = at(species, a[l]) as usize * ns + at(species, b[l]) as usize;
                    debug_assert!(k < table.pp.len());
                    table.pp.get_unchecked(k)
                });
                // Built lane by lane in registers (no stores then wide loads).
                macro_rules! lanes {
                    ($l:ident => $e:expr) => {
                        [
                            {
                                let $l = 0;
                                $e
                            },
                            {
                                let $l = 1;
                                $e
                            },
                            {
                                let $l = 2;
                                $e
                            },
                            {
                                let $l = 3;
                                $e
                            },
                        ]
                    };
                }
                macro_rules! vec3 {
                    ($k:ident, $l:ident => $e:expr) => {
                        [{ let $k = 0; lanes!($l => $e) }, { let $k = 1; lanes!($l => $e) }, { let $k = 2; lanes!($l => $e) }]
                    };
                }
                // SAFETY: a and b come from the list (below n, see phase 1).
                let c = unsafe {
                    Lanes {
                        d: vec3!(k, l => at(pos, b[l])[k] - at(pos, a[l])[k]),
                        dv: vec3!(k, l => at(vel, a[l])[k] - at(vel, b[l])[k]),
                        wi: vec3!(k, l => at(omega, a[l])[k]),
                        wj: vec3!(k, l => at(omega, b[l])[k]),
                        ri: lanes!(l => at(radius, a[l])),
                        rj: lanes!(l => at(radius, b[l])),
                        inv_i_sum: lanes!(l => at(inv_i, a[l]) + at(inv_i, b[l])),
                        k_n: lanes!(l => pp[l].k_n),
                        gamma_n: lanes!(l => pp[l].gamma_n),
                        gamma_s: lanes!(l => pp[l].gamma_s),
                        mu: lanes!(l => pp[l].mu),
                        mu_roll: lanes!(l => pp[l].mu_roll),
                    }
                };
                // SAFETY: g < cnt.div_ceil(LANES) <= CHUNK / LANES = out.len().
                unsafe { *out.get_unchecked_mut(g) = touching_lanes::<E>(&c, dt) };
            }
            for m in 0..cnt {
                // SAFETY: m < cnt <= cp.len(), m / LANES < out.len(), and
                // lo <= a < hi (the block's own pairs), a < bj (a half list).
                let (a, bj) = unsafe {
                    let c = at(cp, m);
                    ((c >> 32) as usize, (c & 0xffff_ffff) as usize)
                };
                let o = unsafe { out.get_unchecked(m / LANES) };
                let l = m % LANES;
                debug_assert!(a >= lo && a < hi && bj > a);
                let t = unsafe { ft.get_unchecked_mut(a - lo) };
                for k in 0..3 {
                    t[k] += o.f[k][l];
                    t[3 + k] += o.ti[k][l];
                }
                if E {
                    pair_diss += o.dissipation_w[l];
                }
                let react = [
                    -o.f[0][l], -o.f[1][l], -o.f[2][l], o.tj[0][l], o.tj[1][l], o.tj[2][l],
                ];
                if bj < hi {
                    // SAFETY: lo <= a < bj < hi.
                    let t = unsafe { ft.get_unchecked_mut(bj - lo) };
                    for k in 0..6 {
                        t[k] += react[k];
                    }
                } else {
                    cross.push((bj as u32, react));
                }
            }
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
                &mut on[i - lo],
                &table.wall[species[i] as usize],
                dt,
                &mut ft[i - lo],
            );
            if E {
                wall_diss += w[0];
                wall_power += w[1];
            }
        }
        *power = [pair_diss, wall_diss, wall_power];
    };

    // One job per block: its slice of the forces, histories and scratch
    // (chunks of BLOCK, the same whatever the thread count).
    if parallel && nb > 1 {
        p.ft.par_chunks_mut(BLOCK)
            .zip(p.wall_xi.par_chunks_mut(BLOCK))
            .zip(p.wall_on.par_chunks_mut(BLOCK))
            .zip(ws.blocks.par_iter_mut().zip(ws.block_power.par_iter_mut()))
            .enumerate()
            .for_each(|(b, (((f, x), o), (c, pw)))| run_block(b, f, x, o, c, pw));
    } else {
        p.ft.chunks_mut(BLOCK)
            .zip(p.wall_xi.chunks_mut(BLOCK))
            .zip(p.wall_on.chunks_mut(BLOCK))
            .zip(ws.blocks.iter_mut().zip(ws.block_power.iter_mut()))
            .enumerate()
            .for_each(|(b, (((f, x), o), (c, pw)))| run_block(b, f, x, o, c, pw));
    }
    for b in &ws.blocks {
        for (j, c) in &b.cross {
            let t = &mut p.ft[*j as usize];
            for k in 0..6 {
                t[k] += c[k];
            }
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
