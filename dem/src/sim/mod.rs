//! The simulation: particles, neighbour list, walls and the documented
//! [`Simulation::step`] that calls the stages in order, each with a timer.

mod team;

use std::time::{Duration, Instant};

use crate::error::{DemError, Result};
use crate::forces::{self, ForceWorkspace};
use crate::integrate;
use crate::neighbor::NeighborList;
use crate::scene::Scene;
use crate::state::Particles;
use crate::walls::Walls;

/// Wall-clock time spent in each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimers {
    /// Velocity Verlet (both halves), with the adds of the pair reactions
    /// that cross blocks (fused into the same pass over each block).
    pub integrate: Duration,
    /// Displacement check, spatial sort and Verlet list.
    pub neighbor: Duration,
    /// Pair and wall forces.
    pub forces: Duration,
    /// Measurements and output.
    pub measure: Duration,
}

/// Cumulative energy flows, integrated over the steps (when tracked).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyBook {
    /// Energy dissipated in contacts since insertion, J.
    pub dissipated_j: f64,
    /// Work done by the moving walls on the particles, J.
    pub wall_work_j: f64,
}

/// Options that do not change the physics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Verlet skin, m (default: 0.2 of the largest diameter).
    pub skin_m: Option<f64>,
    /// Run the force and integration stages on the current rayon pool.
    pub parallel: bool,
    /// Integrate the dissipated energy and the wall work every step.
    pub track_energy: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            skin_m: None,
            parallel: true,
            track_energy: false,
        }
    }
}

/// A DEM run in progress.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The scene.
    pub scene: Scene,
    /// The particles.
    pub p: Particles,
    /// The neighbour list.
    pub nl: NeighborList,
    /// The drum (its `omega_rad_s` is 0 while settling).
    pub walls: Walls,
    /// Gravity vector, m/s^2.
    pub gravity: [f64; 3],
    /// Time step, s.
    pub dt: f64,
    /// Steps since insertion.
    pub step: u64,
    /// Settling steps before the drum starts.
    pub settle_steps: u64,
    /// Energy flows.
    pub energy: EnergyBook,
    /// Stage timers.
    pub timers: StageTimers,
    /// Options.
    pub options: SimOptions,
    pub(crate) ws: ForceWorkspace,
}

impl Simulation {
    /// A simulation of `p` in the scene's drum, at step `step`; computes the
    /// forces of the initial state.
    pub fn from_particles(scene: Scene, p: Particles, step: u64, options: SimOptions) -> Self {
        let mut s = Self::with_state(scene, p, step, options);
        s.nl.rebuild(&mut s.p);
        s.update_omega();
        s.compute_forces();
        s
    }

    /// Like [`Simulation::from_particles`] but keeps the forces stored in `p`
    /// (a resumed checkpoint: recomputing them could change their last bits).
    pub fn with_state(scene: Scene, p: Particles, step: u64, options: SimOptions) -> Self {
        let r_max = p.radius.iter().copied().fold(0.0, f64::max).max(1e-6);
        let skin = options.skin_m.unwrap_or(0.4 * r_max);
        let pad = 2.0 * r_max;
        let (r, l) = (scene.radius_m, scene.length_m);
        // A box fixed by the scene (not by the particles), so that a resumed
        // run builds the same cells. Particles outside it are clamped into
        // the edge cells, which keeps the search correct.
        let (lo, hi) = ([-r - pad, -r - pad, -pad], [r + pad, r + pad, l + pad]);
        let settle_steps = (scene.file.fill.settle_s / scene.dt_s).round() as u64;
        Simulation {
            nl: NeighborList::new(lo, hi, r_max, skin),
            walls: Walls {
                radius_m: r,
                length_m: l,
                omega_rad_s: 0.0,
                enabled: true,
            },
            gravity: [0.0, -scene.gravity_m_s2, 0.0],
            dt: scene.dt_s,
            step,
            settle_steps,
            energy: EnergyBook::default(),
            timers: StageTimers::default(),
            options,
            ws: ForceWorkspace::default(),
            p,
            scene,
        }
    }

    /// Inserts the scene's particles (see [`crate::fill`]) at step 0.
    pub fn new(scene: Scene, options: SimOptions) -> Result<Self> {
        let p = crate::fill::insert(&scene)?;
        Ok(Self::from_particles(scene, p, 0, options))
    }

    /// Time since the drum started, s (negative while settling).
    pub fn t_s(&self) -> f64 {
        (self.step as f64 - self.settle_steps as f64) * self.dt
    }

    /// Steps since the drum started (None while settling).
    pub fn drum_steps(&self) -> Option<u64> {
        self.step.checked_sub(self.settle_steps)
    }

    pub(crate) fn update_omega(&mut self) {
        self.walls.omega_rad_s = if self.step >= self.settle_steps {
            self.scene.omega_rad_s
        } else {
            0.0
        };
    }

    fn compute_forces(&mut self) {
        self.ws.rows.pack(&self.p);
        self.compute_forces_then(None);
    }

    /// The forces, then `then` on each block once its forces are complete,
    /// on the motion in the rows (`self.ws.rows`).
    fn compute_forces_then(&mut self, then: Option<forces::ThenIntegrate>) -> forces::ForcesDone {
        if self.options.track_energy {
            self.forces_with::<true>(then)
        } else {
            self.forces_with::<false>(then)
        }
    }

    fn forces_with<const E: bool>(
        &mut self,
        then: Option<forces::ThenIntegrate>,
    ) -> forces::ForcesDone {
        let done = forces::stage::<E>(
            &mut self.p,
            &self.nl,
            &self.scene.pairs,
            &self.walls,
            self.dt,
            &mut self.ws,
            then,
        );
        if E {
            self.book_energy(done.powers);
        }
        done
    }

    /// Adds one step's energy flows at the powers `pw` to the energy book.
    pub(crate) fn book_energy(&mut self, pw: forces::ForcePowers) {
        self.energy.dissipated_j += (pw.pair_dissipation_w + pw.wall_dissipation_w) * self.dt;
        self.energy.wall_work_j += pw.wall_power_w * self.dt;
    }

    /// One time step of velocity Verlet; see [`Simulation::advance`].
    pub fn step(&mut self) {
        self.advance(1);
    }

    /// `n` time steps of velocity Verlet, each in stages:
    ///
    /// 1. `integrate`: half kick with the current forces, then drift;
    /// 2. `neighbor`: if a particle may have moved more than half the skin,
    ///    sort the particles in space and rebuild the Verlet list;
    /// 3. `forces`: Eq. (fn), Eq. (fric1) and rolling resistance for every
    ///    pair, Eq. (fn) and Eq. (fric2) at the walls (which rotate once the
    ///    settling is over);
    /// 4. `integrate`: the second half kick with the new forces.
    ///
    /// Stage 4 and the next step's stage 1 run as one pass with the same
    /// arithmetic (two half kicks, then the drift), and that pass runs on
    /// each block of particles inside the force stage's second parallel
    /// pass, as soon as the block's forces are complete (see
    /// [`forces::compute_then`]). So `advance(n)` equals n calls of `step`
    /// bit for bit, on any number of threads.
    pub fn advance(&mut self, n: u64) {
        if n == 0 {
            return;
        }
        let par = self.options.parallel;
        let t0 = Instant::now();
        // the time loop works on the rows (forces::stage); they go back
        // into `p` at its end
        self.ws.rows.pack(&self.p);
        let mut vmax = integrate::pass(&mut self.ws.rows, &self.p, self.dt, self.gravity, 1, true);
        self.timers.integrate += t0.elapsed();
        let threads = rayon::current_num_threads();
        if par && threads > 1 && NeighborList::blocks(self.p.len()) > 1 {
            if self.options.track_energy {
                team::advance::<true>(self, n, threads, vmax);
            } else {
                team::advance::<false>(self, n, threads, vmax);
            }
            return;
        }
        for s in 0..n {
            let t1 = Instant::now();
            self.nl.moved(vmax * self.dt);
            if self.nl.needs_rebuild(&self.p) {
                // the rebuild sorts the particles: through `p`
                self.ws.rows.unpack(&mut self.p);
                self.nl.rebuild(&mut self.p);
                self.ws.rows.pack(&self.p);
            }
            let t2 = Instant::now();
            self.step += 1;
            self.update_omega();
            let last = s + 1 == n;
            let done = self.compute_forces_then(Some(forces::ThenIntegrate {
                kicks: if last { 1 } else { 2 },
                drift: !last,
                gravity: self.gravity,
            }));
            vmax = done.max_speed_m_s;
            let t3 = Instant::now();
            self.timers.neighbor += t2 - t1;
            self.timers.forces += (t3 - t2).saturating_sub(done.finish);
            self.timers.integrate += done.finish;
        }
        self.ws.rows.unpack(&mut self.p);
    }

    /// An error if a particle is NaN or outside the drum.
    pub fn check(&self) -> Result<()> {
        for i in 0..self.p.len() {
            let x = self.p.pos[i];
            let v = self.p.vel[i];
            if self.walls.escaped(x, self.p.radius[i]) || !(v[0] + v[1] + v[2]).is_finite() {
                return Err(DemError::Unstable {
                    t_s: self.t_s(),
                    step: self.step,
                    reason: format!(
                        "particle {} at ({:.4e}, {:.4e}, {:.4e}) m with velocity ({:.3e}, {:.3e}, {:.3e}) m/s \
                         is NaN or outside the drum",
                        self.p.tag[i], x[0], x[1], x[2], v[0], v[1], v[2]
                    ),
                    checkpoint: None,
                });
            }
        }
        Ok(())
    }

    /// Total kinetic energy (translation + rotation), J.
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.p;
        (0..p.len())
            .map(|i| {
                let v = p.vel[i];
                let w = p.omega[i];
                0.5 / p.inv_mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                    + 0.5 / p.inv_inertia[i] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
            })
            .sum()
    }
}
