//! The force stage: every pair of the Verlet list (Eq. fn, Eq. fric1,
//! rolling) and every wall contact (Eq. fn, Eq. fric2), block by block.
//!
//! A block owns the forces of its own slots. The reaction of a touching pair
//! whose j lies in a later block goes to the block's cross list. Once all
//! blocks are done, a second parallel pass over the blocks adds to each the
//! reactions that the earlier blocks left for it, in block and pair order,
//! and then (optionally) runs the integration stage's half kicks and drift
//! on it, now that its forces are complete. Every floating-point sum thus
//! runs in one fixed order whatever the number of threads, and the
//! trajectory is the same bit for bit on 1 or n threads.

use std::time::{Duration, Instant};

use crate::contact::{touching_lanes, LaneForces, Lanes, LANES};
use crate::neighbor::{NeighborList, BLOCK};
use crate::species::PairTable;
use crate::state::Particles;
use crate::walls::Walls;

/// Buffers of the force stage, allocated once and reused.
#[derive(Debug, Clone, Default)]
pub struct ForceWorkspace {
    pub(crate) blocks: Vec<BlockScratch>,
    pub(crate) block_power: Vec<[f64; 3]>,
    /// Per target block: the (source block, start, end) ranges of the
    /// sources' sorted cross keys that land in it, in source order.
    pub(crate) targets: Vec<Vec<(u32, u32, u32)>>,
    /// Per block: the largest |v|^2 of the fused integration pass.
    pub(crate) block_v2: Vec<f64>,
    /// Per block: its force stage's wall time, ns, smoothed over steps (the
    /// team's load balance; no effect on the results).
    pub(crate) block_ns: Vec<f64>,
}

/// Per-block scratch, kept between steps so that no step allocates or clears it.
#[derive(Debug, Clone, Default)]
pub(crate) struct BlockScratch {
    /// Reactions on particles of later blocks, in pair order.
    cross: Vec<(u32, [f64; 6])>,
    /// `(j << 32) | k` of every cross reaction k, sorted: by particle, and
    /// for one particle in pair order.
    keys: Vec<u64>,
    /// (target block, start, end) ranges of `keys`, one per target block.
    segs: Vec<(u32, u32, u32)>,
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

impl ForceWorkspace {
    /// Scratch for `nb` blocks.
    pub(crate) fn prepare(&mut self, nb: usize) {
        self.blocks.resize_with(nb, || BlockScratch {
            cross: vec![],
            keys: vec![],
            segs: vec![],
            touching: vec![0; CHUNK],
            out: vec![LaneForces::default(); CHUNK / LANES],
        });
        // every block overwrites its power and speed entries each step
        self.block_power.resize(nb, [0.0; 3]);
        self.block_v2.resize(nb, 0.0);
        self.targets.resize_with(nb, Vec::new);
        if self.block_ns.len() != nb {
            self.block_ns.clear();
            self.block_ns.resize(nb, 0.0);
        }
    }

    /// The powers of the last force stage, summed in block order (energy
    /// output only).
    pub(crate) fn powers(&self) -> ForcePowers {
        let mut out = ForcePowers::default();
        for pw in &self.block_power {
            out.pair_dissipation_w += pw[0];
            out.wall_dissipation_w += pw[1];
            out.wall_power_w += pw[2];
        }
        out
    }

    /// The largest speed after the last fused kicks, m/s (0 without a drift).
    pub(crate) fn max_speed_m_s(&self) -> f64 {
        self.block_v2.iter().copied().fold(0.0, f64::max).sqrt()
    }

    /// After every block's [`force_block`]: which ranges of which source
    /// blocks' cross lists land in each block, in source order.
    pub(crate) fn build_targets(&mut self) {
        for t in &mut self.targets {
            t.clear();
        }
        for (src, b) in self.blocks.iter().enumerate() {
            for &(t, a, e) in &b.segs {
                self.targets[t as usize].push((src as u32, a, e));
            }
        }
    }
}

/// Completes block `t` once every block's forces are done: adds the
/// reactions the earlier blocks left for it (in source block and pair
/// order), then runs `then` on it; returns the largest |v|^2 after the
/// kicks (0 without a drift).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn finish_block(
    t: usize,
    blocks: &[BlockScratch],
    targets: &[Vec<(u32, u32, u32)>],
    ft: &mut [[f64; 6]],
    x: &mut [[f64; 3]],
    v: &mut [[f64; 3]],
    w: &mut [[f64; 3]],
    im: &[f64],
    ii: &[f64],
    then: Option<ThenIntegrate>,
    dt: f64,
) -> f64 {
    let lo = t * BLOCK;
    for &(src, a, e) in &targets[t] {
        let b = &blocks[src as usize];
        for &key in &b.keys[a as usize..e as usize] {
            let (j, c) = b.cross[(key & 0xffff_ffff) as usize];
            let f = &mut ft[j as usize - lo];
            for k in 0..6 {
                f[k] += c[k];
            }
        }
    }
    match then {
        Some(th) => {
            crate::integrate::pass_chunk(x, v, w, ft, im, ii, dt, th.gravity, th.kicks, th.drift)
        }
        None => 0.0,
    }
}

/// Contiguous ranges of blocks, one per thread, with about the same work
/// each, into `out`. The work of a block is its measured time (`block_ns`,
/// once every block has one), else its list pairs plus 4 per particle (its
/// wall check and integration). Which thread runs a block does not change
/// its arithmetic.
pub(crate) fn team_ranges(
    nl: &NeighborList,
    n: usize,
    block_ns: &[f64],
    threads: usize,
    out: &mut Vec<std::ops::Range<usize>>,
) {
    let nb = NeighborList::blocks(n);
    let measured = block_ns.len() == nb && block_ns.iter().all(|&t| t > 0.0);
    let cost = |b: usize| {
        if measured {
            block_ns[b]
        } else {
            let (lo, hi) = (b * BLOCK, ((b + 1) * BLOCK).min(n));
            ((nl.offsets[hi] - nl.offsets[lo]) as usize + 4 * (hi - lo)) as f64
        }
    };
    let total: f64 = (0..nb).map(cost).sum();
    out.clear();
    let (mut start, mut acc) = (0, 0.0);
    for b in 0..nb {
        let c = cost(b);
        let k = out.len();
        // close range k where its share is reached (at the nearer block
        // edge), leaving a block for every later range
        let share = total * (k + 1) as f64 / threads as f64;
        if k + 1 < threads && acc + c >= share && nb - b > threads - k - 1 {
            let end = if share - acc < acc + c - share && b > start {
                b
            } else {
                b + 1
            };
            out.push(start..end);
            start = end;
        }
        acc += c;
    }
    out.push(start..nb);
    while out.len() < threads {
        out.push(nb..nb);
    }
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

/// The integration stage's pass to run on each block as soon as its forces
/// are complete (see [`compute_then`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThenIntegrate {
    /// Half kicks with the new forces: 1 (the step's second half) or 2 (the
    /// next step's first half fused in).
    pub kicks: usize,
    /// Then a drift by dt.
    pub drift: bool,
    /// Gravity, m/s^2.
    pub gravity: [f64; 3],
}

/// What [`compute_then`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForcesDone {
    /// The powers (energy output only).
    pub powers: ForcePowers,
    /// The largest speed after the fused kicks, m/s (0 without a drift).
    pub max_speed_m_s: f64,
    /// Wall time of the second pass (the cross-block adds and the fused
    /// integration).
    pub finish: Duration,
}

/// The read-only inputs of the force stage.
#[derive(Clone, Copy)]
pub(crate) struct ForceInput<'a> {
    pub pos: &'a [[f64; 3]],
    pub vel: &'a [[f64; 3]],
    pub omega: &'a [[f64; 3]],
    pub radius: &'a [f64],
    pub inv_i: &'a [f64],
    pub species: &'a [u8],
    pub nl: &'a NeighborList,
    pub table: &'a PairTable,
    pub walls: &'a Walls,
    pub dt: f64,
}

impl ForceInput<'_> {
    /// The checks that make the unchecked reads of [`force_block`] safe:
    /// the list is fresh, and every species has a row of the pair table.
    pub fn check(&self) {
        let n = self.pos.len();
        assert!(
            self.vel.len() == n
                && self.omega.len() == n
                && self.radius.len() == n
                && self.inv_i.len() == n
                && self.species.len() == n,
            "the particle arrays differ in length"
        );
        // The list's indices are below the particle count it was built for.
        assert_eq!(
            self.nl.built_for(),
            n,
            "the neighbour list is stale: rebuild it"
        );
        let ns = self.table.n;
        assert!(
            self.table.pp.len() >= ns * ns
                // (a max over the bytes: vectorises, unlike an early-exit scan)
                && ((self.species.iter().fold(0u8, |m, &s| m.max(s)) as usize) < ns
                    || self.species.is_empty()),
            "a particle's species has no row in the pair table"
        );
    }
}

/// The forces of block `b` (slots `b * BLOCK ..`): its pairs of the list
/// and its wall contacts into `ft`, the reactions on later blocks into the
/// scratch's cross list (sorted, with its ranges per target block).
#[allow(clippy::too_many_arguments)]
pub(crate) fn force_block<const E: bool>(
    inp: &ForceInput,
    b: usize,
    ft: &mut [[f64; 6]],
    xi: &mut [[f64; 9]],
    on: &mut [u8],
    scratch: &mut BlockScratch,
    power: &mut [f64; 3],
) {
    let ForceInput {
        pos,
        vel,
        omega,
        radius,
        inv_i,
        species,
        nl,
        table,
        walls,
        dt,
    } = *inp;
    let ns = table.n;

    let lo = b * BLOCK;
    let hi = lo + ft.len();
    // Zeroed 32 slots (1.5 kB) at a time: below glibc's threshold for
    // `rep stosb`, which costs 47 instructions per particle under callgrind
    // for the block at once (the hardware runs either about as fast).
    for c in ft.chunks_mut(32) {
        c.fill([0.0; 6]);
    }
    let mut pair_diss = 0.0;
    // 1. Find the touching pairs of the block, in list order, a chunk at
    //    a time (branch-free compaction).
    // 2. Compute their forces LANES at a time (packed SIMD).
    // 3. Add them to both particles in list order, so that every sum
    //    runs in the order of the list.
    let BlockScratch {
        cross,
        keys,
        segs,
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
        // Most particles touch no wall and have no history there: only the
        // position and radius are read for them (Walls::forces would return
        // at once, but the arguments would be loaded first).
        if on[i - lo] == 0 && !walls.touches(pos[i], radius[i]) {
            continue;
        }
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
    // The cross reactions sorted by particle (pair order kept for each
    // particle), and the ranges per target block.
    keys.clear();
    keys.extend(
        cross
            .iter()
            .enumerate()
            .map(|(k, (j, _))| ((*j as u64) << 32) | k as u64),
    );
    keys.sort_unstable();
    segs.clear();
    let target = |key: u64| (key >> 32) as usize / BLOCK;
    let mut a = 0;
    while a < keys.len() {
        let t = target(keys[a]);
        let mut e = a + 1;
        while e < keys.len() && target(keys[e]) == t {
            e += 1;
        }
        segs.push((t as u32, a as u32, e as u32));
        a = e;
    }
}

/// Computes `p.ft` (force and torque on every slot) and advances the wall
/// histories, on the calling thread (the multi-threaded force stage is the
/// team time loop of [`crate::Simulation::advance`]). `E` also returns the
/// powers.
pub fn compute<const E: bool>(
    p: &mut Particles,
    nl: &NeighborList,
    table: &PairTable,
    walls: &Walls,
    dt: f64,
    ws: &mut ForceWorkspace,
) -> ForcePowers {
    compute_then::<E>(p, nl, table, walls, dt, ws, None).powers
}

/// [`compute`], then, block by block in the pass that adds the cross-block
/// reactions, the integration pass `then` (velocity Verlet's half kicks and
/// drift, [`crate::integrate`], with the same arithmetic).
pub fn compute_then<const E: bool>(
    p: &mut Particles,
    nl: &NeighborList,
    table: &PairTable,
    walls: &Walls,
    dt: f64,
    ws: &mut ForceWorkspace,
    then: Option<ThenIntegrate>,
) -> ForcesDone {
    let n = p.len();
    let nb = NeighborList::blocks(n);
    ws.prepare(nb);
    let inp = ForceInput {
        pos: &p.pos,
        vel: &p.vel,
        omega: &p.omega,
        radius: &p.radius,
        inv_i: &p.inv_inertia,
        species: &p.species,
        nl,
        table,
        walls,
        dt,
    };
    inp.check();
    for (b, (((f, x), o), (c, pw))) in
        p.ft.chunks_mut(BLOCK)
            .zip(p.wall_xi.chunks_mut(BLOCK))
            .zip(p.wall_on.chunks_mut(BLOCK))
            .zip(ws.blocks.iter_mut().zip(ws.block_power.iter_mut()))
            .enumerate()
    {
        force_block::<E>(&inp, b, f, x, o, c, pw);
    }
    let t_finish = Instant::now();
    ws.build_targets();
    for (t, (((((f, x), v), w), (im, ii)), v2)) in
        p.ft.chunks_mut(BLOCK)
            .zip(p.pos.chunks_mut(BLOCK))
            .zip(p.vel.chunks_mut(BLOCK))
            .zip(p.omega.chunks_mut(BLOCK))
            .zip(p.inv_mass.chunks(BLOCK).zip(p.inv_inertia.chunks(BLOCK)))
            .zip(ws.block_v2.iter_mut())
            .enumerate()
    {
        *v2 = finish_block(t, &ws.blocks, &ws.targets, f, x, v, w, im, ii, then, dt);
    }
    ForcesDone {
        powers: if E {
            ws.powers()
        } else {
            ForcePowers::default()
        },
        max_speed_m_s: ws.max_speed_m_s(),
        finish: t_finish.elapsed(),
    }
}
