//! The drum benchmark of issue 4, identical to `shared/peers/lammps/in.drum_lammps`:
//! 3,872 spheres on a simple cubic lattice (spacing 3.1 mm) inside r < 28.3
//! mm, y < 8 mm, 1.8 mm < z < 68.2 mm, half 3 mm and half 2 mm (random,
//! seeded), 1300 kg/m^3, in a closed drum R = 30 mm, L = 70 mm rotating at
//! 15 rpm from t = 0; k_n = 8000 N/m, mu = 0.4 between particles and at the
//! walls, wall k_t = 2/7 k_n, dt = 4e-6 s. The damping follows LAMMPS's
//! convention so that both codes compute the same model: gamma_n = 14911
//! 1/s times the pair's effective mass between particles (restitution 0.58
//! exact for the 2-3 mm pair), 3631 1/s times the mass at the wall (0.76
//! exact for the 3 mm particle), gamma_t = gamma_n / 2 for both.

use crate::rng::SplitMix64;
use crate::scene::Scene;
use crate::state::Particles;

/// The benchmark's scene (the pair table overridden to LAMMPS's damping
/// convention) and its particles on the lattice.
pub fn drum_case() -> (Scene, Particles) {
    let toml = r#"
[drum]
radius_mm = 30.0
length_mm = 70.0
omega_rpm = 15.0
[[species]]
name = "small"
diameter_mm = 2.0
density_kg_m3 = 1300.0
mu = 0.4
count = 1936
[[species]]
name = "large"
diameter_mm = 3.0
density_kg_m3 = 1300.0
mu = 0.4
count = 1936
[fill]
arrangement = "mixed"
settle_s = 0.0
[contact]
y_n_m = 8000.0
restitution_pp = 0.58
restitution_pw = 0.76
gamma_s_ratio = 0.5
wall_gamma_s_ratio = 0.5
mu_wall = 0.4
[time]
dt_s = 4e-6
duration_s = 1.0
[output]
profiles_every_s = 1.0
"#;
    let mut scene = Scene::from_toml(toml, "<drum benchmark>").expect("valid benchmark scene");
    for p in scene.pairs.pp.iter_mut() {
        p.gamma_n = 14911.0 * p.m_eff;
        p.gamma_s = 0.5 * p.gamma_n;
    }
    for p in scene.pairs.wall.iter_mut() {
        p.gamma_n = 3631.0 * p.m_eff;
        p.gamma_s = 0.5 * p.gamma_n;
    }
    let mut sites = vec![];
    let a = 3.1e-3;
    for iz in 0..30 {
        for iy in -10..10 {
            for ix in -10..10 {
                let x = [a * ix as f64, a * iy as f64, a * iz as f64];
                let rho2 = x[0] * x[0] + x[1] * x[1];
                // LAMMPS's regions include their boundaries.
                let e = 1e-12;
                if rho2 <= 0.0283f64.powi(2) + e
                    && x[1] <= 0.008 + e
                    && x[2] >= 0.0018 - e
                    && x[2] <= 0.0682 + e
                {
                    sites.push(x);
                }
            }
        }
    }
    // Half of the sites, at random, get the 2 mm particles.
    let n = sites.len();
    let mut small = vec![false; n];
    let mut rng = SplitMix64::new(4711);
    let mut idx: Vec<usize> = (0..n).collect();
    for k in (1..n).rev() {
        let j = (rng.next_u64() % (k as u64 + 1)) as usize;
        idx.swap(k, j);
    }
    for &i in &idx[..n / 2] {
        small[i] = true;
    }
    let mut p = Particles::default();
    for (i, x) in sites.iter().enumerate() {
        let s = if small[i] { 0 } else { 1 };
        let sp = &scene.species[s];
        p.push(*x, sp.radius_m, sp.mass_kg, s as u8);
    }
    (scene, p)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_benchmark_holds_3872_particles() {
        let (_, p) = super::drum_case();
        assert_eq!(p.len(), 3872);
    }
}
