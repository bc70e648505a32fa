//! The multi-threaded time loop of [`Simulation::advance`]: one team of the
//! rayon pool's threads runs all the steps, each thread always on the same
//! contiguous range of blocks ([`forces::team_ranges`]), with barriers
//! that spin (then sleep) between the stages instead of a parallel region
//! per stage.
//!
//! With a parallel region per stage the short stages lost much of the
//! second core: the integration pass took about as long on two threads as
//! on one (`kiln bench dem --threads 2` against `--threads 1` shows it).
//!
//! Each step, with thread 0 doing the serial parts:
//!
//! 1. (thread 0) the displacement check and, when due, the rebuild of the
//!    list; the drum's angular velocity; the block ranges;
//! 2. every thread: [`forces::force_block`] on its blocks, each block
//!    marked done when its forces are;
//! 3. every thread: [`forces::finish_block`] on its blocks, each once the
//!    blocks that read it in step 2 are done (the list's `first_reader`): the
//!    reactions from earlier blocks, then the second half kick of this step
//!    and (but for the last step) the first half kick and the drift of the
//!    next. Thread 0 goes through its blocks in order, the others from their
//!    last block back, so that they reach the blocks that wait for the
//!    previous thread's range last; no barrier separates steps 2 and 3, and
//!    the ranges balance the two stages' sum.
//!
//! Which thread runs a block changes nothing in its arithmetic, so the
//! trajectory is the same bit for bit as [`forces::compute_then`]'s on any
//! number of threads (dem/tests/drum.rs compares them).

use std::cell::UnsafeCell;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::{Duration, Instant};

use super::Simulation;
use crate::forces::{self, BlockScratch, ForceInput, ThenIntegrate};
use crate::neighbor::{NeighborList, BLOCK};
use crate::state::RowView;

/// A barrier for the threads of a team. A waiting thread spins first, so
/// that it resumes within a few hundred nanoseconds (the usual wait is a few
/// microseconds of load imbalance), yielding every 64th spin, and after
/// [`SPINS`] spins it sleeps on a condition variable. With more runnable
/// threads than cores (two 2-thread runs on two cores), spinning alone kept
/// the thread waited for off its core: two benchmark runs started together
/// (README, Speed) took 3.7 s each with pure spinning and 1.8 s with this
/// barrier, against rayon's regions' 1.55 s (the same code otherwise).
struct SpinBarrier {
    n: usize,
    count: AtomicUsize,
    generation: AtomicUsize,
    poisoned: AtomicBool,
    sleepers: AtomicUsize,
    lock: Mutex<()>,
    wake: Condvar,
}

/// Spins of a waiting thread before it sleeps (every 64th a yield).
const SPINS: u32 = 1 << 13;

impl SpinBarrier {
    fn new(n: usize) -> Self {
        SpinBarrier {
            n,
            count: AtomicUsize::new(0),
            generation: AtomicUsize::new(0),
            poisoned: AtomicBool::new(false),
            sleepers: AtomicUsize::new(0),
            lock: Mutex::new(()),
            wake: Condvar::new(),
        }
    }

    fn check_poison(&self) {
        if self.poisoned.load(Ordering::SeqCst) {
            panic!("kiln-dem: another thread of the time loop panicked");
        }
    }

    /// Waits until all `n` threads have arrived. Panics if a thread of the
    /// team panicked (it would never arrive).
    fn wait(&self) {
        let g = self.generation.load(Ordering::SeqCst);
        if self.count.fetch_add(1, Ordering::AcqRel) + 1 == self.n {
            self.count.store(0, Ordering::Relaxed);
            // (SeqCst with the sleepers' count: a sleeper either sees the
            // new generation or is seen and woken)
            self.generation.store(g.wrapping_add(1), Ordering::SeqCst);
            if self.sleepers.load(Ordering::SeqCst) > 0 {
                let _l = self.lock.lock().unwrap_or_else(|e| e.into_inner());
                self.wake.notify_all();
            }
            return;
        }
        for i in 0..SPINS {
            if self.generation.load(Ordering::Acquire) != g {
                return;
            }
            self.check_poison();
            // every 64th spin yields: with more runnable threads than
            // cores, the thread waited for gets the core
            if i % 64 == 63 {
                std::thread::yield_now();
            } else {
                std::hint::spin_loop();
            }
        }
        let mut l = self.lock.lock().unwrap_or_else(|e| e.into_inner());
        self.sleepers.fetch_add(1, Ordering::SeqCst);
        while self.generation.load(Ordering::SeqCst) == g {
            if self.poisoned.load(Ordering::SeqCst) {
                self.sleepers.fetch_sub(1, Ordering::SeqCst);
                drop(l);
                panic!("kiln-dem: another thread of the time loop panicked");
            }
            l = self
                .wake
                .wait_timeout(l, Duration::from_millis(10))
                .unwrap_or_else(|e| e.into_inner())
                .0;
        }
        self.sleepers.fetch_sub(1, Ordering::SeqCst);
    }
}

impl SpinBarrier {
    /// Waits until `flag` reaches `want` (spinning, yielding every 64th
    /// spin: the wait is for another thread's block, a few microseconds at
    /// most). Panics if a thread of the team panicked.
    fn wait_done(&self, flag: &AtomicU64, want: u64) {
        let mut i = 0u32;
        while flag.load(Ordering::Acquire) < want {
            self.check_poison();
            if i % 64 == 63 {
                std::thread::yield_now();
            } else {
                std::hint::spin_loop();
            }
            i = i.wrapping_add(1);
        }
    }
}

/// Marks the barrier poisoned when its thread unwinds, and wakes the
/// sleepers so that they see it.
struct PoisonOnPanic<'a>(&'a SpinBarrier);

impl Drop for PoisonOnPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.poisoned.store(true, Ordering::SeqCst);
            let _l = self.0.lock.lock().unwrap_or_else(|e| e.into_inner());
            self.0.wake.notify_all();
        }
    }
}

/// Where the arrays of the step lie (they move when the list is rebuilt,
/// which sorts the particles), written by thread 0 between barriers.
#[derive(Clone, Copy)]
struct Arrays {
    n: usize,
    nb: usize,
    ft: *mut [f64; 6],
    xi: *mut [f64; 9],
    on: *mut u8,
    x4: *mut [f64; 4],
    v4: *mut [f64; 4],
    w4: *mut [f64; 4],
    inv_m: *const f64,
    species: *const u8,
    pair_rows: *const forces::PairRows,
    blocks: *mut BlockScratch,
    power: *mut [f64; 3],
    v2: *mut f64,
    block_ns: *mut f64,
    block_f_ns: *mut f64,
    nl: *const NeighborList,
    table: *const crate::species::PairTable,
    walls: *const crate::walls::Walls,
    dt: f64,
    then: ThenIntegrate,
    stop: bool,
}

/// What thread 0 publishes for the others.
struct Shared {
    arrays: UnsafeCell<Option<Arrays>>,
    ranges: UnsafeCell<Vec<Range<usize>>>,
    /// Per block: the force stages done in this team's run.
    done: Vec<AtomicU64>,
    /// The largest speed after the last drift (thread 0 only).
    vmax: UnsafeCell<f64>,
}

// SAFETY: the cells are written by thread 0 only while every other thread
// waits at a barrier, and read by all only after the barrier that follows.
unsafe impl Sync for Shared {}

/// The simulation, for thread 0's serial parts.
struct SimPtr(*mut Simulation);
// SAFETY: dereferenced by thread 0 only, while the others wait at a barrier
// holding no reference into it.
unsafe impl Sync for SimPtr {}

impl SimPtr {
    /// The pointer (a method, so that closures capture the Sync wrapper).
    fn get(&self) -> *mut Simulation {
        self.0
    }
}

/// `s[r.start * per .. r.end * per]`, clipped to `len`, as a slice.
///
/// # Safety
/// `base` points to `len` valid elements, and no other live reference
/// overlaps the range for as long as the returned slice lives (mutable) or
/// no mutable one does (shared).
unsafe fn range_mut<'a, T>(base: *mut T, len: usize, r: &Range<usize>, per: usize) -> &'a mut [T] {
    let (a, b) = ((r.start * per).min(len), (r.end * per).min(len));
    // SAFETY: a <= b <= len; exclusivity is the caller's.
    unsafe { std::slice::from_raw_parts_mut(base.add(a), b - a) }
}

/// Steps `n >= 1` times on a team of `threads >= 2` (the current rayon
/// pool), starting from the state after the first half kick and drift,
/// in `sim.ws.rows` (`vmax`: the largest speed after it), which go back
/// into the particles at the end. Returns nothing; the state, the
/// step counter, the energy book and the timers are updated as by the
/// serial loop.
pub(crate) fn advance<const E: bool>(sim: &mut Simulation, n: u64, threads: usize, vmax: f64) {
    let barrier = SpinBarrier::new(threads);
    let shared = Shared {
        arrays: UnsafeCell::new(None),
        ranges: UnsafeCell::new(Vec::with_capacity(threads)),
        done: (0..NeighborList::blocks(sim.p.len()))
            .map(|_| AtomicU64::new(0))
            .collect(),
        vmax: UnsafeCell::new(vmax),
    };
    let simp = SimPtr(sim);
    rayon::broadcast(|ctx| {
        let k = ctx.index();
        let _poison = PoisonOnPanic(&barrier);
        let (mut t_neighbor, mut t_forces, mut t_finish) =
            (Duration::ZERO, Duration::ZERO, Duration::ZERO);
        let mut s = 0u64;
        // the sources of one block of the finish stage
        let mut sources: Vec<(u32, u32, u32)> = Vec::new();
        loop {
            if k == 0 {
                // SAFETY: thread 0 only, while the others wait at the
                // barrier below (or have not reached it yet) holding no
                // reference into the simulation or the cells.
                t_neighbor += unsafe { prepare(&mut *simp.get(), &shared, s, n, threads) };
            }
            barrier.wait();
            // SAFETY: written by thread 0 before the barrier; read-only now.
            let (a, range) = unsafe {
                (
                    (*shared.arrays.get()).expect("prepared"),
                    (&*shared.ranges.get())[k].clone(),
                )
            };
            if a.stop {
                break;
            }
            let t0 = Instant::now();
            {
                // SAFETY: during this stage the species, the parameter
                // rows and the list, table and walls are read only; ft, xi,
                // on, the block scratch and powers are written only in each
                // thread's own block range. The rows are read through
                // views (no reference to all of them): a later thread may
                // already finish its blocks, and so write their rows, but
                // only those of blocks that no block still in this stage
                // reads (it waits for the blocks that read them).
                let inp = unsafe {
                    ForceInput {
                        x: RowView::from_raw(a.x4, a.n),
                        v: RowView::from_raw(a.v4, a.n),
                        w: RowView::from_raw(a.w4, a.n),
                        species: std::slice::from_raw_parts(a.species, a.n),
                        pair_rows: &*a.pair_rows,
                        nl: &*a.nl,
                        table: &*a.table,
                        walls: &*a.walls,
                        dt: a.dt,
                    }
                };
                let (ft, xi, on, pw, ns) = unsafe {
                    (
                        range_mut(a.ft, a.n, &range, BLOCK),
                        range_mut(a.xi, a.n, &range, BLOCK),
                        range_mut(a.on, a.n, &range, BLOCK),
                        range_mut(a.power, a.nb, &range, 1),
                        range_mut(a.block_f_ns, a.nb, &range, 1),
                    )
                };
                let mut clock = Instant::now();
                for (i, ((((f, x), o), p), ns)) in ft
                    .chunks_mut(BLOCK)
                    .zip(xi.chunks_mut(BLOCK))
                    .zip(on.chunks_mut(BLOCK))
                    .zip(pw.iter_mut())
                    .zip(ns.iter_mut())
                    .enumerate()
                {
                    // SAFETY: a block of this thread's range, referenced
                    // only until it is marked done below (the finish stage
                    // reads it after that).
                    let c = unsafe { &mut *a.blocks.add(range.start + i) };
                    forces::force_block_with::<E>(&inp, range.start + i, f, x, o, c, p);
                    // its forces are complete (Release: what it wrote is
                    // seen by the thread that sees the count)
                    shared.done[range.start + i].store(s + 1, Ordering::Release);
                    // the block's time (load balance only)
                    let now = Instant::now();
                    *ns = (now - clock).as_nanos() as f64;
                    clock = now;
                }
            }
            let t1 = Instant::now();
            {
                // SAFETY: read only: the inverse masses and the list.
                let (inv_m, nl) = unsafe { (std::slice::from_raw_parts(a.inv_m, a.n), &*a.nl) };
                let nb_own = range.len();
                for q in 0..nb_own {
                    let i = if k == 0 { q } else { nb_own - 1 - q };
                    let t = range.start + i;
                    // the sources of block t, in block order, each once done
                    forces::sources_of(
                        t,
                        nl,
                        |b| {
                            barrier.wait_done(&shared.done[b], s + 1);
                            // SAFETY: block b is done: its scratch is not
                            // written again before the barrier below.
                            unsafe { &*a.blocks.add(b) }
                        },
                        &mut sources,
                    );
                    // (timed from here: the wait above is not the block's
                    // work, and counting it would shift the ranges the
                    // wrong way)
                    let clock = Instant::now();
                    let (lo, hi) = (t * BLOCK, ((t + 1) * BLOCK).min(a.n));
                    // SAFETY: block t is this thread's: its forces, rows,
                    // speed and times are written by this thread only, and
                    // its rows only now that the blocks that read them in
                    // the force stage are done; the sources are done.
                    let (ft, x, v, w) = unsafe {
                        (
                            std::slice::from_raw_parts_mut(a.ft.add(lo), hi - lo),
                            std::slice::from_raw_parts_mut(a.x4.add(lo), hi - lo),
                            std::slice::from_raw_parts_mut(a.v4.add(lo), hi - lo),
                            std::slice::from_raw_parts_mut(a.w4.add(lo), hi - lo),
                        )
                    };
                    // SAFETY: the sources are done (above).
                    let src = sources
                        .iter()
                        .map(|&(b, e0, e1)| (unsafe { &*a.blocks.add(b as usize) }, e0, e1));
                    let v2 = forces::finish_block(
                        t,
                        src,
                        ft,
                        x,
                        v,
                        w,
                        &inv_m[lo..hi],
                        Some(a.then),
                        a.dt,
                    );
                    // the block's two stages, smoothed (load balance only)
                    // SAFETY: block t's entries, this thread's.
                    unsafe {
                        *a.v2.add(t) = v2;
                        let tt = *a.block_f_ns.add(t) + clock.elapsed().as_nanos() as f64;
                        let ns = &mut *a.block_ns.add(t);
                        *ns = if *ns > 0.0 {
                            0.9 * *ns + 0.1 * tt
                        } else {
                            tt.max(1.0)
                        };
                    }
                }
            }
            barrier.wait();
            if k == 0 {
                t_forces += t1 - t0;
                t_finish += t1.elapsed();
            }
            s += 1;
        }
        if k == 0 {
            // SAFETY: thread 0 only; the others have left the loop and hold
            // no reference into the simulation.
            let sim = unsafe { &mut *simp.get() };
            sim.timers.neighbor += t_neighbor;
            sim.timers.forces += t_forces;
            sim.timers.integrate += t_finish;
        }
    });
}

/// Thread 0's serial part before step `s` (0-based; `s == n`: after the
/// last): books the energy of the step before and takes its largest speed,
/// then checks the displacements, rebuilds the list when due, sets the
/// drum's angular velocity and publishes the arrays and block ranges.
/// Returns its wall time.
///
/// # Safety
/// Only while no other thread holds a reference into `sim` or reads the
/// cells of `shared`.
unsafe fn prepare(
    sim: &mut Simulation,
    shared: &Shared,
    s: u64,
    n: u64,
    threads: usize,
) -> Duration {
    let t = Instant::now();
    // SAFETY: the caller's.
    let (arrays, ranges, vmax) = unsafe {
        (
            &mut *shared.arrays.get(),
            &mut *shared.ranges.get(),
            &mut *shared.vmax.get(),
        )
    };
    if s > 0 {
        if sim.options.track_energy {
            let pw = sim.ws.powers();
            sim.book_energy(pw);
        }
        *vmax = sim.ws.max_speed_m_s();
    }
    if s == n {
        // the motion back from the rows
        sim.ws.rows.unpack(&mut sim.p);
        *arrays = arrays.map(|a| Arrays { stop: true, ..a });
        return t.elapsed();
    }
    sim.nl.moved(*vmax * sim.dt);
    if sim.nl.needs_rebuild(&sim.p) {
        // the rebuild sorts the particles: through `p`
        sim.ws.rows.unpack(&mut sim.p);
        sim.nl.rebuild(&mut sim.p);
        sim.ws.rows.pack(&sim.p);
    }
    sim.step += 1;
    sim.update_omega();
    let np = sim.p.len();
    let nb = NeighborList::blocks(np);
    sim.ws.prepare(nb, &sim.scene.pairs, sim.dt);
    let p = &mut sim.p;
    ForceInput::new(
        &sim.ws.rows,
        &p.species,
        &sim.ws.pair_rows,
        &sim.nl,
        &sim.scene.pairs,
        &sim.walls,
        sim.dt,
    )
    .check();
    assert!(
        p.ft.len() == np
            && p.wall_xi.len() == np
            && p.wall_on.len() == np
            && p.inv_mass.len() == np,
        "the particle arrays differ in length"
    );
    forces::team_ranges(&sim.nl, np, &sim.ws.block_ns, threads, ranges);
    let last = s + 1 == n;
    *arrays = Some(Arrays {
        n: np,
        nb,
        ft: p.ft.as_mut_ptr(),
        xi: p.wall_xi.as_mut_ptr(),
        on: p.wall_on.as_mut_ptr(),
        x4: sim.ws.rows.x.as_mut_ptr(),
        v4: sim.ws.rows.v.as_mut_ptr(),
        w4: sim.ws.rows.w.as_mut_ptr(),
        inv_m: p.inv_mass.as_ptr(),
        species: p.species.as_ptr(),
        pair_rows: &sim.ws.pair_rows,
        blocks: sim.ws.blocks.as_mut_ptr(),
        power: sim.ws.block_power.as_mut_ptr(),
        v2: sim.ws.block_v2.as_mut_ptr(),
        block_ns: sim.ws.block_ns.as_mut_ptr(),
        block_f_ns: sim.ws.block_f_ns.as_mut_ptr(),
        nl: &sim.nl,
        table: &sim.scene.pairs,
        walls: &sim.walls,
        dt: sim.dt,
        then: ThenIntegrate {
            kicks: if last { 1 } else { 2 },
            drift: !last,
            gravity: sim.gravity,
        },
        stop: false,
    });
    t.elapsed()
}
