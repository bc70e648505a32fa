//! The force stage: every pair of the Verlet list (Eq. fn, Eq. fric1,
//! rolling) and every wall contact (Eq. fn, Eq. fric2), block by block.
//!
//! A block owns the forces of its own slots. The reaction of a touching pair
//! whose j lies in a later block goes to the block's cross list (grouped by
//! target block). A second pass over the blocks adds to each the reactions
//! that the earlier blocks left for it, in block and pair order, and then
//! (optionally) runs the integration stage's half kicks and drift on it,
//! now that its forces are complete: on one thread once all blocks are
//! done, in the team loop once the blocks whose lists reach into it are
//! (`team.rs`). Every floating-point sum thus
//! runs in one fixed order whatever the number of threads, and the
//! trajectory is the same bit for bit on 1 or n threads.
//!
//! The stage reads the motion from [`Rows`] (a particle's position and
//! radius in one 4-row, and so on), four contacts at a time: the touching
//! pairs are found by packed distance checks and packed to the front, their
//! lanes are loaded by 4 x 4 transposes (`simd.rs`), the contact law
//! runs on `wide::f64x4`, and the forces go back to the particles in list
//! order. Particles that touch only the mantle get the wall law four at a
//! time too (`Walls::mantle_lanes`).

use std::time::{Duration, Instant};

use wide::{f64x4 as V, CmpGt, CmpLt};

use crate::contact::{roll, roll_consts, touching_v, LanesV, LANES};
use crate::neighbor::{NeighborList, BLOCK, PAIR_PAD};
use crate::simd::{add_row, columns, halves, left_pack, neg, store_row};
use crate::species::PairTable;
use crate::state::{Particles, RowView, Rows};
use crate::walls::Walls;

/// Buffers of the force stage, allocated once and reused.
#[derive(Debug, Clone, Default)]
pub struct ForceWorkspace {
    pub(crate) blocks: Vec<BlockScratch>,
    pub(crate) block_power: Vec<[f64; 3]>,
    /// The (source block, start, end) ranges of the sources' grouped cross
    /// keys that land in one block ([`sources_of`]).
    pub(crate) sources: Vec<(u32, u32, u32)>,
    /// Per block: the largest |v|^2 of the fused integration pass.
    pub(crate) block_v2: Vec<f64>,
    /// Per block: its force and finish stages' wall time, ns, smoothed
    /// over steps (the team's load balance; no effect on the results).
    pub(crate) block_ns: Vec<f64>,
    /// Per block: its force stage's wall time in the current step, ns.
    pub(crate) block_f_ns: Vec<f64>,
    /// The motion the time loop works on (see [`Rows`]).
    pub(crate) rows: Rows,
    /// The pair table in rows for the SIMD lanes.
    pub(crate) pair_rows: PairRows,
}

/// The pair table's parameters in rows that the SIMD lanes load in one go.
#[derive(Debug, Clone, Default)]
pub(crate) struct PairRows {
    /// Per pair of species (`a * n + b`): (Y~, gamma_n, gamma_s, mu).
    pub params: Vec<[f64; 4]>,
    /// Per pair of species: mu_r.
    pub mu_roll: Vec<f64>,
    /// Per species against the walls ([`crate::walls::wall_row`]).
    pub wall: Vec<[[f64; 4]; 2]>,
    /// How the pair loop treats rolling resistance ([`crate::contact::roll`]):
    /// left out where no pair of species has it, from [`PairRows::roll`]
    /// where every species has one radius and inertia.
    pub roll_mode: u8,
    /// Per pair of species: (mu_r R_eff, I_eff / (2 dt), 0, 0)
    /// ([`crate::contact::roll_consts`]), with `roll_mode` TYPES.
    pub roll: Vec<[f64; 4]>,
}

/// Per-block scratch, kept between steps so that no step allocates or clears it.
#[derive(Debug, Clone, Default)]
pub(crate) struct BlockScratch {
    /// Reactions on particles of later blocks, in pair order (the first
    /// `ncross`; long enough for one per pair of the block).
    cross: Vec<(u32, [f64; 6])>,
    ncross: usize,
    /// The index k of every cross reaction, grouped by target block, in
    /// pair order within each (the first `ncross`).
    keys: Vec<u32>,
    /// Per target block (from the lowest one): its count of cross
    /// reactions, then its next place in `keys` (the counting sort).
    counts: Vec<u32>,
    /// (target block, start, end) ranges of `keys`, one per target block.
    segs: Vec<(u32, u32, u32)>,
    /// (i << 32) | j of each touching pair of a chunk (and LANES slots
    /// more: the packing writes LANES at a time).
    touching: Vec<u64>,
    /// Per slot of the block: its wall powers (energy output only; the
    /// slots of the step's wall contacts are written before they are read).
    wall_e: Vec<[f64; 2]>,
}

/// Listed pairs per chunk of the force stage (its touching ones are found,
/// then computed; the last group of four of a chunk is padded, so longer
/// chunks waste fewer lanes: 256 against 64 took the probe's step from 64.6
/// to 63.2 ns per particle).
const CHUNK: usize = 256;

impl ForceWorkspace {
    /// Scratch for `nb` blocks, and the parameter rows of `table` (at time
    /// step `dt`) for the particles in `self.rows`.
    pub(crate) fn prepare(&mut self, nb: usize, table: &PairTable, dt: f64) {
        self.blocks.resize_with(nb, || BlockScratch {
            cross: vec![],
            ncross: 0,
            keys: vec![],
            segs: vec![],
            counts: vec![],
            touching: vec![0; CHUNK + LANES],
            wall_e: vec![[0.0; 2]; BLOCK],
        });
        let r = &mut self.pair_rows;
        r.params.clear();
        r.params
            .extend(table.pp.iter().map(|p| [p.k_n, p.gamma_n, p.gamma_s, p.mu]));
        r.mu_roll.clear();
        r.mu_roll.extend(table.pp.iter().map(|p| p.mu_roll));
        r.roll.clear();
        r.roll_mode = if table.pp.iter().all(|p| p.mu_roll == 0.0) {
            roll::NONE
        } else if let Some(per) = self
            .rows
            .per_species
            .as_ref()
            .filter(|per| per.len() <= table.n)
        {
            // (species without particles get (1, 1): no pair reads them)
            let at = |s: usize| per.get(s).copied().unwrap_or([1.0; 2]);
            for a in 0..table.n {
                for b in 0..table.n {
                    let (pa, pb) = (at(a), at(b));
                    let (reff, c_roll) = roll_consts(
                        V::splat(pa[0]),
                        V::splat(pb[0]),
                        V::splat(pa[1]) + V::splat(pb[1]),
                        dt,
                    );
                    // (the product the lanes would form: the same bits)
                    let mu_reff = table.pp[a * table.n + b].mu_roll * reff.to_array()[0];
                    r.roll.push([mu_reff, c_roll.to_array()[0], 0.0, 0.0]);
                }
            }
            roll::TYPES
        } else {
            roll::LANES
        };
        r.wall.clear();
        r.wall.extend(table.wall.iter().map(crate::walls::wall_row));
        // every block overwrites its power and speed entries each step
        self.block_power.resize(nb, [0.0; 3]);
        self.block_v2.resize(nb, 0.0);
        if self.block_ns.len() != nb {
            self.block_ns.clear();
            self.block_ns.resize(nb, 0.0);
        }
        self.block_f_ns.resize(nb, 0.0);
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
}

/// Into `out`: the (source block, start, end) ranges of the cross keys that
/// land in block `t`, in source order, from the blocks that read `t`
/// (`nl.first_reader[t]` .. t; `block(b)` gives block b's scratch once its
/// forces are done).
pub(crate) fn sources_of<'b>(
    t: usize,
    nl: &NeighborList,
    mut block: impl FnMut(usize) -> &'b BlockScratch,
    out: &mut Vec<(u32, u32, u32)>,
) {
    out.clear();
    for b in nl.first_reader[t] as usize..t {
        for &(to, a, e) in &block(b).segs {
            if to as usize == t {
                out.push((b as u32, a, e));
            }
        }
    }
}

/// Completes block `t` once the blocks that read it are done: adds the
/// reactions the earlier blocks left for it (`sources`: each source
/// block's scratch and the range of its keys that land in t, in source
/// block order; within each, pair order), then runs `then` on its rows `x`,
/// `v`, `w`; returns the largest |v|^2 after the kicks (0 without a drift).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn finish_block<'b>(
    t: usize,
    sources: impl IntoIterator<Item = (&'b BlockScratch, u32, u32)>,
    ft: &mut [[f64; 6]],
    x: &mut [[f64; 4]],
    v: &mut [[f64; 4]],
    w: &mut [[f64; 4]],
    im: &[f64],
    then: Option<ThenIntegrate>,
    dt: f64,
) -> f64 {
    let lo = t * BLOCK;
    for (b, a, e) in sources {
        for &key in &b.keys[a as usize..e as usize] {
            let (j, c) = b.cross[key as usize];
            let f = &mut ft[j as usize - lo];
            for k in 0..6 {
                f[k] += c[k];
            }
        }
    }
    match then {
        Some(th) => {
            crate::integrate::pass_chunk(x, v, w, ft, im, dt, th.gravity, th.kicks, th.drift)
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
    /// (x, y, z, R) per slot.
    pub x: RowView<'a>,
    /// (v_x, v_y, v_z, 1/I) per slot.
    pub v: RowView<'a>,
    /// (w_x, w_y, w_z, 0) per slot.
    pub w: RowView<'a>,
    pub species: &'a [u8],
    /// [`ForceWorkspace::pair_rows`].
    pub pair_rows: &'a PairRows,
    pub nl: &'a NeighborList,
    pub table: &'a PairTable,
    pub walls: &'a Walls,
    pub dt: f64,
}

impl<'a> ForceInput<'a> {
    /// The inputs for the particles of `rows` (their species `species`).
    pub fn new(
        rows: &'a Rows,
        species: &'a [u8],
        pair_rows: &'a PairRows,
        nl: &'a NeighborList,
        table: &'a PairTable,
        walls: &'a Walls,
        dt: f64,
    ) -> Self {
        ForceInput {
            x: RowView::new(&rows.x),
            v: RowView::new(&rows.v),
            w: RowView::new(&rows.w),
            species,
            pair_rows,
            nl,
            table,
            walls,
            dt,
        }
    }

    /// The checks that make the unchecked reads of [`force_block`] safe:
    /// the list is fresh (and padded), and every species has a row of the
    /// pair table.
    pub fn check(&self) {
        let n = self.x.len();
        assert!(
            self.v.len() == n && self.w.len() == n && self.species.len() == n,
            "the particle arrays differ in length"
        );
        // The list's indices are below the particle count it was built for.
        assert_eq!(
            self.nl.built_for(),
            n,
            "the neighbour list is stale: rebuild it"
        );
        assert!(
            self.nl.pair.len() == self.nl.nbr.len() + PAIR_PAD,
            "the neighbour list's pairs are not padded"
        );
        let ns = self.table.n;
        assert!(
            self.pair_rows.params.len() >= ns * ns
                && self.pair_rows.mu_roll.len() >= ns * ns
                && self.pair_rows.wall.len() >= ns
                // (a max over the bytes: vectorises, unlike an early-exit scan)
                && ((self.species.iter().fold(0u8, |m, &s| m.max(s)) as usize) < ns
                    || self.species.is_empty()),
            "a particle's species has no row in the pair table"
        );
    }
}

/// [`force_block`] in the rolling mode of `inp.pair_rows`.
#[inline]
pub(crate) fn force_block_with<const E: bool>(
    inp: &ForceInput,
    b: usize,
    ft: &mut [[f64; 6]],
    xi: &mut [[f64; 9]],
    on: &mut [u8],
    scratch: &mut BlockScratch,
    power: &mut [f64; 3],
) {
    match inp.pair_rows.roll_mode {
        roll::NONE => force_block::<E, { roll::NONE }>(inp, b, ft, xi, on, scratch, power),
        roll::TYPES => force_block::<E, { roll::TYPES }>(inp, b, ft, xi, on, scratch, power),
        _ => force_block::<E, { roll::LANES }>(inp, b, ft, xi, on, scratch, power),
    }
}

/// [`row`] on a [`RowView`].
///
/// # Safety
/// Every `i[l] < r.len()`.
#[inline(always)]
unsafe fn rows<'a>(r: RowView<'a>, i: [usize; LANES]) -> [&'a [f64; 4]; LANES] {
    // SAFETY: the caller's.
    i.map(|i| unsafe { r.get_unchecked(i) })
}

/// `[&r[i[0]], .., &r[i[LANES - 1]]]` without bounds checks.
///
/// # Safety
/// Every `i[l] < r.len()`.
#[inline(always)]
unsafe fn row<T>(r: &[T], i: [usize; LANES]) -> [&T; LANES] {
    debug_assert!(i.iter().all(|&i| i < r.len()));
    // SAFETY: the caller's.
    i.map(|i| unsafe { r.get_unchecked(i) })
}

/// The forces of block `b` (slots `b * BLOCK ..`): its pairs of the list
/// and its wall contacts into `ft`, the reactions on later blocks into the
/// scratch's cross list (grouped by target block, with their ranges). `R`:
/// the rolling resistance's mode (`PairRows::roll_mode`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn force_block<const E: bool, const R: u8>(
    inp: &ForceInput,
    b: usize,
    ft: &mut [[f64; 6]],
    xi: &mut [[f64; 9]],
    on: &mut [u8],
    scratch: &mut BlockScratch,
    power: &mut [f64; 3],
) {
    let ForceInput {
        x: x4,
        v: v4,
        w: w4,
        species,
        pair_rows,
        nl,
        table,
        walls,
        dt,
    } = *inp;
    let (params, mu_roll) = (&pair_rows.params[..], &pair_rows.mu_roll[..]);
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
    //    a time, LANES pairs at once (packed distance checks, then the
    //    touching pairs packed to the front).
    // 2. Compute their forces LANES at a time (packed SIMD), the lanes
    //    loaded from the particles' rows by transposes.
    // 3. Add them to both particles in list order, so that every sum
    //    runs in the order of the list.
    let BlockScratch {
        cross,
        ncross,
        keys,
        segs,
        counts,
        touching: cp,
        wall_e,
    } = scratch;
    let q0 = nl.offsets[lo] as usize;
    let q_end = nl.offsets[hi] as usize;
    assert!(q_end + PAIR_PAD <= nl.pair.len() && cp.len() >= CHUNK + LANES);
    // at most one cross reaction per pair
    if cross.len() < q_end - q0 {
        cross.resize(q_end - q0, (0, [0.0; 6]));
    }
    let mut nc = 0;
    // SAFETY (the calls of `row` below): every i and j of the list, its
    // pads (0, 0) included, is below its build's particle count (a pad is
    // read only next to a pair, so that count is not 0), which
    // `ForceInput::check` asserted equals the rows' length; every species
    // is below the table's count (also checked there).
    let mut q = q0;
    while q < q_end {
        let end = (q + CHUNK).min(q_end);
        let mut cnt = 0;
        let mut qq = q;
        while qq < end {
            // SAFETY: qq < q_end and q_end + PAIR_PAD <= pair.len() (asserted).
            let k4: &[u64; LANES] = unsafe { &*(nl.pair.as_ptr().add(qq) as *const [u64; LANES]) };
            let i = k4.map(|k| (k >> 32) as usize);
            let j = k4.map(|k| (k & 0xffff_ffff) as usize);
            let [xi_, yi, zi, ri] = columns(unsafe { rows(x4, i) });
            let [xj, yj, zj, rj] = columns(unsafe { rows(x4, j) });
            let (dx, dy, dz) = (xj - xi_, yj - yi, zj - zi);
            let rs = ri + rj;
            let mut mask = (dx * dx + dy * dy + dz * dz).cmp_lt(rs * rs).move_mask() as u32;
            if end - qq < LANES {
                mask &= (1 << (end - qq)) - 1;
            }
            // SAFETY: cnt <= qq - q < CHUNK, and cp.len() >= CHUNK + LANES.
            unsafe { left_pack(k4, mask, cp, &mut cnt) };
            qq += LANES;
        }
        q = end;
        // Pad the last group with its first contact.
        let groups = cnt.div_ceil(LANES);
        for s in cnt..groups * LANES {
            cp[s] = cp[(groups - 1) * LANES];
        }
        for g in 0..groups {
            // SAFETY: g * LANES + l < groups * LANES <= CHUNK + LANES <= cp.len().
            let k4: [u64; LANES] =
                std::array::from_fn(|l| unsafe { *cp.get_unchecked(g * LANES + l) });
            let a = k4.map(|k| (k >> 32) as usize);
            let bj = k4.map(|k| (k & 0xffff_ffff) as usize);
            let [xa, ya, za, ra] = columns(unsafe { rows(x4, a) });
            let [xb, yb, zb, rb] = columns(unsafe { rows(x4, bj) });
            let [vxa, vya, vza, iia] = columns(unsafe { rows(v4, a) });
            let [vxb, vyb, vzb, iib] = columns(unsafe { rows(v4, bj) });
            let [wxa, wya, wza, _] = columns(unsafe { rows(w4, a) });
            let [wxb, wyb, wzb, _] = columns(unsafe { rows(w4, bj) });
            let t: [usize; LANES] = std::array::from_fn(|l| unsafe {
                *species.get_unchecked(a[l]) as usize * ns + *species.get_unchecked(bj[l]) as usize
            });
            let [k_n, gamma_n, gamma_s, mu] = columns(unsafe { row(params, t) });
            let (mu_reff, c_roll) = if R == roll::TYPES {
                let [mu_reff, c_roll, _, _] = columns(unsafe { row(&pair_rows.roll, t) });
                (mu_reff, c_roll)
            } else {
                (V::splat(0.0), V::splat(0.0))
            };
            // (mu_r per lane in the LANES mode only: TYPES has it in
            // mu_reff, NONE has none)
            let mu_roll = if R == roll::LANES {
                V::new(t.map(|t| unsafe { *mu_roll.get_unchecked(t) }))
            } else {
                V::splat(0.0)
            };
            let o = touching_v::<E, R>(
                &LanesV {
                    d: [xb - xa, yb - ya, zb - za],
                    dv: [vxa - vxb, vya - vyb, vza - vzb],
                    wi: [wxa, wya, wza],
                    wj: [wxb, wyb, wzb],
                    ri: ra,
                    rj: rb,
                    inv_i_sum: iia + iib,
                    mu_reff,
                    c_roll,
                    k_n,
                    gamma_n,
                    gamma_s,
                    mu,
                    mu_roll,
                },
                dt,
            );
            let on_i = halves([o.f[0], o.f[1], o.f[2], o.ti[0], o.ti[1], o.ti[2]]);
            let on_j = halves([
                neg(o.f[0]),
                neg(o.f[1]),
                neg(o.f[2]),
                o.tj[0],
                o.tj[1],
                o.tj[2],
            ]);
            let diss = o.dissipation_w.to_array();
            let valid = (cnt - g * LANES).min(LANES);
            for l in 0..LANES {
                if l >= valid {
                    break;
                }
                let (a, bj) = (a[l], bj[l]);
                debug_assert!(a >= lo && a < hi && bj > a);
                // SAFETY: lo <= a < hi (the block's own pairs), a < bj (a
                // half list); nc < q_end - q0 <= cross.len().
                unsafe {
                    add_row(ft.get_unchecked_mut(a - lo), on_i[l]);
                    if E {
                        pair_diss += diss[l];
                    }
                    if bj < hi {
                        add_row(ft.get_unchecked_mut(bj - lo), on_j[l]);
                    } else {
                        let c = cross.get_unchecked_mut(nc);
                        c.0 = bj as u32;
                        store_row(&mut c.1, on_j[l]);
                        nc += 1;
                    }
                }
            }
        }
    }
    *ncross = nc;
    let mut wall_diss = 0.0;
    let mut wall_power = 0.0;
    // Most particles touch no wall and have no history there: four at a
    // time, only their positions and radii are read, and the rest only for
    // those that do (in slot order).
    // Particles that touch the mantle only go four at a time to the SIMD
    // mantle law; the order of the particles does not matter to their
    // forces (each its own), and with E each particle's powers wait in
    // `wall_e` to be summed in slot order, as the scalar law's are.
    let mut batch = [lo; LANES];
    let mut nbatch = 0;
    let mut walled = 0u128;
    macro_rules! mantle {
        ($valid:expr) => {{
            let e = walls.mantle_lanes::<E>(
                batch,
                $valid,
                x4,
                v4,
                w4,
                species,
                &pair_rows.wall,
                lo,
                xi,
                on,
                ft,
                dt,
            );
            if E {
                for l in 0..$valid {
                    wall_e[batch[l] - lo] = e[l];
                    walled |= 1 << (batch[l] - lo);
                }
            }
        }};
    }
    let mut i = lo;
    while i < hi {
        let mut hit = 0u32;
        let m = (hi - i).min(LANES);
        if m == LANES {
            // SAFETY: i + 3 < hi <= the rows' length.
            let [x, y, z, r] = columns(unsafe { rows(x4, [i, i + 1, i + 2, i + 3]) });
            let reach = V::splat(walls.radius_m) - r;
            let t = (x * x + y * y).cmp_gt(reach * reach)
                | z.cmp_lt(r)
                | z.cmp_gt(V::splat(walls.length_m) - r);
            if walls.enabled {
                hit = t.move_mask() as u32;
            }
        } else {
            for l in 0..m {
                let x = x4[i + l];
                hit |= (walls.touches([x[0], x[1], x[2]], x[3]) as u32) << l;
            }
        }
        if m == LANES {
            // bit l set where byte l of the four history flags is not 0
            let o = u32::from_le_bytes(on[i - lo..i - lo + LANES].try_into().expect("four slots"));
            let nz = (((o & 0x7f7f_7f7f) + 0x7f7f_7f7f) | o) & 0x8080_8080;
            hit |= ((nz >> 7) | (nz >> 14) | (nz >> 21) | (nz >> 28)) & 0xf;
        } else {
            for l in 0..m {
                hit |= ((on[i - lo + l] != 0) as u32) << l;
            }
        }
        while hit != 0 {
            let k = i + hit.trailing_zeros() as usize;
            hit &= hit - 1;
            let x = x4[k];
            if walls.mantle_only([x[0], x[1], x[2]], x[3], on[k - lo]) {
                // four at a time in SIMD lanes (the same bits)
                batch[nbatch] = k;
                nbatch += 1;
                if nbatch == LANES {
                    mantle!(LANES);
                    nbatch = 0;
                }
                continue;
            }
            let (v, w) = (v4[k], w4[k]);
            let w = walls.forces::<E>(
                [x[0], x[1], x[2]],
                [v[0], v[1], v[2]],
                [w[0], w[1], w[2]],
                x[3],
                v[3],
                &mut xi[k - lo],
                &mut on[k - lo],
                &table.wall[species[k] as usize],
                dt,
                &mut ft[k - lo],
            );
            if E {
                wall_e[k - lo] = w;
                walled |= 1 << (k - lo);
            }
        }
        i += m;
    }
    if nbatch > 0 {
        // pad with the first (its lanes are computed, not stored)
        for l in nbatch..LANES {
            batch[l] = batch[0];
        }
        mantle!(nbatch);
    }
    while E && walled != 0 {
        let s = walled.trailing_zeros() as usize;
        walled &= walled - 1;
        wall_diss += wall_e[s][0];
        wall_power += wall_e[s][1];
    }
    *power = [pair_diss, wall_diss, wall_power];
    // The cross reactions grouped by target block, in pair order within
    // each (a counting sort), and the ranges per target block. Each
    // particle's reactions thus stay in pair order, which is all that the
    // bits of its sums depend on.
    segs.clear();
    let cross = &cross[..nc];
    let target = |j: u32| j as usize / BLOCK;
    let (t_lo, t_hi) = cross.iter().fold((usize::MAX, 0), |(a, e), &(j, _)| {
        (a.min(target(j)), e.max(target(j)))
    });
    if nc > 0 {
        counts.clear();
        counts.resize(t_hi - t_lo + 1, 0);
        for &(j, _) in cross {
            counts[target(j) - t_lo] += 1;
        }
        // counts -> the start of each target's range
        let mut at = 0;
        for (t, c) in counts.iter_mut().enumerate() {
            if *c > 0 {
                segs.push(((t_lo + t) as u32, at, at + *c));
            }
            let n = *c;
            *c = at;
            at += n;
        }
        if keys.len() < nc {
            keys.resize(nc, 0);
        }
        for (k, &(j, _)) in cross.iter().enumerate() {
            let c = &mut counts[target(j) - t_lo];
            keys[*c as usize] = k as u32;
            *c += 1;
        }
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
    ws.rows.pack(p);
    let done = stage::<E>(p, nl, table, walls, dt, ws, then);
    if then.is_some() {
        ws.rows.unpack(p);
    }
    done
}

/// [`compute_then`] on the motion in `ws.rows` (the time loop's; `p`'s
/// positions, velocities and angular velocities are neither read nor
/// written).
pub(crate) fn stage<const E: bool>(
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
    ws.prepare(nb, table, dt);
    let ForceWorkspace {
        blocks,
        block_power,
        rows,
        pair_rows,
        ..
    } = ws;
    let inp = ForceInput::new(rows, &p.species, pair_rows, nl, table, walls, dt);
    inp.check();
    assert!(
        p.ft.len() == n && p.wall_xi.len() == n && p.wall_on.len() == n,
        "the particle arrays differ in length"
    );
    for (b, (((f, x), o), (c, pw))) in
        p.ft.chunks_mut(BLOCK)
            .zip(p.wall_xi.chunks_mut(BLOCK))
            .zip(p.wall_on.chunks_mut(BLOCK))
            .zip(blocks.iter_mut().zip(block_power.iter_mut()))
            .enumerate()
    {
        force_block_with::<E>(&inp, b, f, x, o, c, pw);
    }
    let t_finish = Instant::now();
    let Rows { x, v, w, .. } = &mut ws.rows;
    for (t, (((((f, x), v), w), im), v2)) in
        p.ft.chunks_mut(BLOCK)
            .zip(x.chunks_mut(BLOCK))
            .zip(v.chunks_mut(BLOCK))
            .zip(w.chunks_mut(BLOCK))
            .zip(p.inv_mass.chunks(BLOCK))
            .zip(ws.block_v2.iter_mut())
            .enumerate()
    {
        sources_of(t, nl, |b| &ws.blocks[b], &mut ws.sources);
        let sources = ws
            .sources
            .iter()
            .map(|&(s, a, e)| (&ws.blocks[s as usize], a, e));
        *v2 = finish_block(t, sources, f, x, v, w, im, then, dt);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::roll;

    /// The benchmark's lattice in `scene` after 10,000 steps on one thread:
    /// a bed with contacts and spins.
    fn settled(scene: crate::Scene) -> crate::Simulation {
        let p = crate::bench::drum_case().1;
        let mut sim = crate::Simulation::from_particles(
            scene,
            p,
            0,
            crate::SimOptions {
                parallel: false,
                ..Default::default()
            },
        );
        sim.advance(10_000);
        sim
    }

    /// Each block's cross reactions are grouped by target block (in
    /// increasing order), in pair order within each group, and every one
    /// is in exactly one group: each particle's reactions then arrive in
    /// pair order, whatever the grouping.
    #[test]
    fn the_cross_reactions_are_grouped_by_target_block_in_pair_order() {
        let sim = settled(crate::bench::drum_case().0);
        let mut p = sim.p.clone();
        let mut ws = ForceWorkspace::default();
        ws.rows.pack(&p);
        stage::<false>(
            &mut p,
            &sim.nl,
            &sim.scene.pairs,
            &sim.walls,
            sim.dt,
            &mut ws,
            None,
        );
        let mut total = 0;
        for (b, s) in ws.blocks.iter().enumerate() {
            let mut seen = vec![false; s.ncross];
            let mut last_t = b as u32;
            for &(t, a, e) in &s.segs {
                assert!(t > last_t && a < e, "block {b}: segment ({t}, {a}, {e})");
                last_t = t;
                let ks = &s.keys[a as usize..e as usize];
                assert!(
                    ks.windows(2).all(|w| w[0] < w[1]),
                    "pair order in block {b}"
                );
                for &k in ks {
                    assert_eq!(s.cross[k as usize].0 as usize / BLOCK, t as usize);
                    assert!(!std::mem::replace(&mut seen[k as usize], true));
                }
            }
            assert!(seen.iter().all(|&x| x), "block {b}: a reaction in no group");
            total += s.ncross;
        }
        assert!(total > 100, "{total} cross reactions");
    }

    /// The rolling resistance's constants per pair of species (the scenes'
    /// case: one radius and inertia per species) give the bits of the
    /// per-contact arithmetic.
    #[test]
    fn rolling_constants_per_pair_of_species_give_the_same_bits() {
        let mut scene = crate::bench::drum_case().0;
        for pp in scene.pairs.pp.iter_mut() {
            pp.mu_roll = 0.05;
        }
        let sim = settled(scene);
        let mut modes = vec![];
        let mut out = vec![];
        for lanes in [false, true] {
            let mut p = sim.p.clone();
            let mut ws = ForceWorkspace::default();
            ws.rows.pack(&p);
            if lanes {
                ws.rows.per_species = None;
            }
            stage::<true>(
                &mut p,
                &sim.nl,
                &sim.scene.pairs,
                &sim.walls,
                sim.dt,
                &mut ws,
                None,
            );
            modes.push(ws.pair_rows.roll_mode);
            out.push((p.ft, ws.powers()));
        }
        assert_eq!(modes, [roll::TYPES, roll::LANES]);
        let bits = |f: &Vec<[f64; 6]>| f.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&out[0].0), bits(&out[1].0));
        assert_eq!(out[0].1, out[1].1);
        // torques there were (about the axis: the wall drives the spins)
        assert!(out[0].0.iter().filter(|f| f[5] != 0.0).count() > 100);
    }
}
