//! Validation of the contact model and the integrator against analytic
//! results (issue 3): restitution and contact time of binary and wall
//! collisions, the Coulomb limit on an incline, rolling resistance, energy
//! and momentum conservation.

use kiln_dem::species::contact_time;
use kiln_dem::state::Particles;
use kiln_dem::{Scene, SimOptions, Simulation};

/// A scene with the paper's contact law and two species (2 mm at rho 1066,
/// 3 mm at 1300), drum at rest, no gravity; `extra` is appended to [contact].
fn scene(extra: &str, omega_rpm: f64, gravity: f64, dt_frac: f64) -> Scene {
    let text = format!(
        r#"
[drum]
radius_mm = 30.0
length_mm = 70.0
omega_rpm = {omega_rpm}
gravity_m_s2 = {gravity}
[[species]]
name = "small"
diameter_mm = 2.0
density_kg_m3 = 1066.0
mu = 0.2
count = 1
[[species]]
name = "large"
diameter_mm = 3.0
density_kg_m3 = 1300.0
mu = 0.2
count = 1
[fill]
arrangement = "mixed"
settle_s = 0.0
[contact]
{extra}
[time]
steps_per_contact = {dt_frac}
duration_s = 1.0
"#
    );
    Scene::from_toml(&text, "test").unwrap()
}

fn particle(p: &mut Particles, sc: &Scene, s: usize, x: [f64; 3], v: [f64; 3]) {
    let sp = &sc.species[s];
    p.push(x, sp.radius_m, sp.mass_kg, s as u8);
    let i = p.len() - 1;
    p.vel[i] = v;
}

fn serial() -> SimOptions {
    SimOptions {
        parallel: false,
        ..Default::default()
    }
}

#[test]
fn binary_collisions_have_the_stated_restitution_and_contact_time() {
    for (a, b) in [(0, 0), (0, 1), (1, 1)] {
        let sc = scene("", 0.0, 0.0, 400.0);
        let (ra, rb) = (sc.species[a].radius_m, sc.species[b].radius_m);
        let mut p = Particles::default();
        let v0 = 0.2;
        particle(
            &mut p,
            &sc,
            a,
            [0.0, 0.0, 0.035 - ra - 1e-5],
            [0.0, 0.0, v0],
        );
        particle(
            &mut p,
            &sc,
            b,
            [0.0, 0.0, 0.035 + rb + 1e-5],
            [0.0, 0.0, -v0],
        );
        let pp = *sc.pairs.pair(a, b);
        let mut sim = Simulation::from_particles(sc, p, 0, serial());
        sim.walls.enabled = false;
        let mut in_contact = 0u64;
        for _ in 0..20_000 {
            sim.step();
            let (i, j) = if sim.p.tag[0] == 0 { (0, 1) } else { (1, 0) };
            let d = (sim.p.pos[j][2] - sim.p.pos[i][2]).abs();
            if d < ra + rb {
                in_contact += 1;
            }
        }
        let (i, j) = if sim.p.tag[0] == 0 { (0, 1) } else { (1, 0) };
        let e = (sim.p.vel[j][2] - sim.p.vel[i][2]) / (2.0 * v0);
        assert!(
            (e - 0.58).abs() < 0.01 * 0.58,
            "pair {a}-{b}: restitution {e}"
        );
        let tc = in_contact as f64 * sim.dt;
        assert!(
            (tc - pp.contact_time_s).abs() < 0.01 * pp.contact_time_s,
            "pair {a}-{b}: contact time {tc} vs {}",
            pp.contact_time_s
        );
        // The analytic value follows from the pair's own mass.
        let t = contact_time(pp.k_n, pp.m_eff, pp.gamma_n);
        assert!((t - pp.contact_time_s).abs() < 1e-15);
    }
}

#[test]
fn wall_collisions_have_the_stated_restitution() {
    for s in 0..2 {
        let sc = scene("", 0.0, 0.0, 400.0);
        let r = sc.species[s].radius_m;
        let mut p = Particles::default();
        // Towards the left end cap, and separately towards the mantle.
        particle(&mut p, &sc, s, [0.0, 0.0, r + 1e-5], [0.0, 0.0, -0.2]);
        particle(
            &mut p,
            &sc,
            s,
            [0.03 - r - 1e-5, 0.0, 0.035],
            [0.2, 0.0, 0.0],
        );
        let mut sim = Simulation::from_particles(sc, p, 0, serial());
        for _ in 0..20_000 {
            sim.step();
        }
        for i in 0..2 {
            let v = sim.p.vel[i];
            let e = if sim.p.tag[i] == 0 {
                v[2] / 0.2
            } else {
                -v[0] / 0.2
            };
            assert!((e - 0.76).abs() < 0.01 * 0.76, "species {s}: e = {e}");
        }
    }
}

/// A sphere that cannot turn on the left end cap, with gravity tilted by
/// theta from the cap's normal: it sticks for tan(theta) < mu_w and slides
/// with a = g (sin(theta) - mu_w cos(theta)) above.
#[test]
fn the_coulomb_limit_holds_on_an_incline() {
    let mu_w: f64 = 0.4;
    let crit = mu_w.atan();
    for (theta, slides) in [(crit - 0.05, false), (crit + 0.05, true)] {
        let g = 9.81;
        let sc = scene("mu_wall = 0.4", 0.0, 0.0, 50.0);
        let r = sc.species[1].radius_m;
        let mut p = Particles::default();
        let delta = sc.species[1].mass_kg * g * theta.cos() / sc.pairs.wall[1].k_n;
        particle(&mut p, &sc, 1, [0.0, 0.0, r - delta], [0.0; 3]);
        p.inv_inertia[0] = 0.0;
        let mut sim = Simulation::from_particles(sc, p, 0, serial());
        sim.gravity = [g * theta.sin(), 0.0, -g * theta.cos()];
        let steps = (0.2 / sim.dt) as usize;
        let mut x_half = 0.0;
        for k in 0..steps {
            sim.step();
            if k == steps / 2 {
                x_half = sim.p.pos[0][0];
            }
        }
        let x_end = sim.p.pos[0][0];
        let t_half = 0.1;
        if slides {
            // x = x0 + a t^2 / 2 once sliding: a from the second half.
            let a_meas = 2.0 * (x_end - x_half - sim.p.vel[0][0] * 0.0) / (t_half * t_half);
            let v_end = sim.p.vel[0][0];
            let a_from_v = v_end / 0.2;
            let a = g * (theta.sin() - mu_w * theta.cos());
            assert!(
                (a_from_v - a).abs() < 0.03 * a,
                "sliding: a = {a_from_v} (x gives {a_meas}), expected {a}"
            );
        } else {
            assert!(
                x_end.abs() < 1e-4 && sim.p.vel[0][0].abs() < 1e-3,
                "sticking: x = {x_end} m, v = {} m/s",
                sim.p.vel[0][0]
            );
        }
    }
}

/// A sphere rolling on a flat wall decelerates at (5/7) mu_r g under a
/// rolling torque mu_r R |F_n|.
#[test]
fn rolling_resistance_decelerates_at_the_model_rate() {
    let mu_r = 0.02;
    let g = 9.81;
    let sc = scene(&format!("rolling_friction = {mu_r}"), 0.0, 0.0, 50.0);
    let r = sc.species[1].radius_m;
    let m = sc.species[1].mass_kg;
    let mut p = Particles::default();
    let v0 = 0.1;
    let delta = m * g / sc.pairs.wall[1].k_n;
    particle(&mut p, &sc, 1, [-0.01, 0.0, r - delta], [v0, 0.0, 0.0]);
    // Rolling on the cap (normal -z): v + w x (-r z^) = 0 -> w_y = -v / r.
    p.omega[0] = [0.0, v0 / r, 0.0];
    let mut sim = Simulation::from_particles(sc, p, 0, serial());
    sim.gravity = [0.0, 0.0, -g];
    let t = 0.2;
    let steps = (t / sim.dt) as usize;
    for _ in 0..steps {
        sim.step();
    }
    let a = (v0 - sim.p.vel[0][0]) / (steps as f64 * sim.dt);
    let expect = 5.0 / 7.0 * mu_r * g;
    assert!(
        (a - expect).abs() < 0.03 * expect,
        "deceleration {a} m/s^2, model {expect}"
    );
}

/// Random gas in the drum at rest: no damping, no friction.
fn gas(n: usize, seed: u64, frictionless: bool) -> Simulation {
    let extra = if frictionless {
        "restitution_pp = 1.0\nrestitution_pw = 1.0\ngamma_s_ratio = 0.0\nmu_wall = 0.0\nk_s_ratio = 0.0"
    } else {
        "rolling_friction = 0.01"
    };
    let sc = scene(extra, 0.0, 9.81, 100.0);
    let sc = if frictionless {
        let mut f = sc.file.clone();
        for s in f.species.iter_mut() {
            s.mu = 0.0;
        }
        Scene::from_file(f).unwrap()
    } else {
        sc
    };
    let mut rng = kiln_dem::rng::SplitMix64::new(seed);
    let mut p = Particles::default();
    let mut k = 0;
    'outer: for iz in 0..20 {
        for iy in -6..6 {
            for ix in -6..6 {
                let x = [
                    ix as f64 * 3.5e-3,
                    iy as f64 * 3.5e-3,
                    5e-3 + iz as f64 * 3.5e-3,
                ];
                if x[0] * x[0] + x[1] * x[1] > 0.026f64.powi(2) {
                    continue;
                }
                let v = [0, 1, 2].map(|_| 0.3 * (rng.uniform() - 0.5));
                particle(&mut p, &sc, k % 2, x, v);
                let last = p.len() - 1;
                p.omega[last] = [0, 1, 2].map(|_| 50.0 * (rng.uniform() - 0.5));
                k += 1;
                if k == n {
                    break 'outer;
                }
            }
        }
    }
    Simulation::from_particles(sc, p, 0, serial())
}

fn total_energy(sim: &Simulation) -> f64 {
    let e = kiln_dem::measure::energy::energies(
        &sim.p,
        &sim.nl,
        &sim.scene.pairs,
        &sim.walls,
        sim.scene.gravity_m_s2,
    );
    e.kinetic_j + e.rotational_j + e.potential_j + e.elastic_j
}

/// Velocity Verlet is symplectic: with damping and friction off the
/// energy error stays bounded (it oscillates with the contacts) and does not
/// drift. The drift is measured between the mean energies of the first and
/// the last 10,000 steps, at dt = t_c / 100 (it is 1.8e-5 at t_c / 50 and
/// 2.4e-8 at t_c / 200: the kink of the force at first touch is what the
/// integrator resolves).
#[test]
fn energy_is_conserved_without_damping_and_friction() {
    let mut sim = gas(300, 3, true);
    // Potential energy relative to the drum's bottom, so the total is
    // dominated by neither sign.
    let lift = 9.81 * 0.03 * (0..sim.p.len()).map(|i| sim.p.mass(i)).sum::<f64>();
    let e0 = total_energy(&sim) + lift;
    let mut samples = vec![];
    let mut contacts = 0;
    for k in 0..100_000 {
        sim.step();
        if k % 100 == 99 {
            samples.push(total_energy(&sim) + lift);
            contacts += kiln_dem::measure::energy::energies(
                &sim.p,
                &sim.nl,
                &sim.scene.pairs,
                &sim.walls,
                9.81,
            )
            .contacts;
        }
    }
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let drift = (mean(&samples[900..]) - mean(&samples[..100])).abs() / e0;
    let worst = samples
        .iter()
        .map(|e| ((e - e0) / e0).abs())
        .fold(0.0, f64::max);
    eprintln!("energy: drift {drift:e}, largest excursion {worst:e}, {contacts} contacts sampled");
    assert!(
        contacts > 500,
        "the gas collides ({contacts} contacts sampled)"
    );
    assert!(
        drift < 1e-6,
        "relative energy drift {drift:e} over 1e5 steps"
    );
    assert!(worst < 1e-4, "relative energy excursion {worst:e}");
}

#[test]
fn momentum_is_conserved_without_walls_and_gravity() {
    let mut sim = gas(400, 5, false);
    sim.walls.enabled = false;
    sim.gravity = [0.0; 3];
    let momentum = |s: &Simulation| {
        let mut m = [0.0; 3];
        let mut scale = 0.0;
        for i in 0..s.p.len() {
            for (mk, v) in m.iter_mut().zip(s.p.vel[i]) {
                *mk += s.p.mass(i) * v;
                scale += s.p.mass(i) * v.abs();
            }
        }
        (m, scale)
    };
    // Particles converge on the centre, so that they collide.
    for i in 0..sim.p.len() {
        let x = sim.p.pos[i];
        for (k, xk) in x.iter().enumerate() {
            let c = if k == 2 { 0.03 } else { 0.0 };
            sim.p.vel[i][k] += -2.0 * (xk - c);
        }
    }
    let (m0, scale) = momentum(&sim);
    let ke0 = sim.kinetic_energy();
    for _ in 0..20_000 {
        sim.step();
    }
    let (m1, _) = momentum(&sim);
    for k in 0..3 {
        assert!(
            (m1[k] - m0[k]).abs() < 1e-13 * scale,
            "momentum {k}: {} -> {}",
            m0[k],
            m1[k]
        );
    }
    assert!(sim.kinetic_energy() < 0.9 * ke0, "the collisions dissipate");
}
