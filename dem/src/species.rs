//! Pair tables: the contact parameters of every pair of species and of each
//! species against the walls, from the scene's contact law.
//!
//! Eq. (fn) is a linear spring-dashpot, F_n = -Y~ delta - gamma_n v_n. For a
//! pair of effective mass m = m_a m_b / (m_a + m_b) (m = m_a against a wall,
//! which has infinite mass) the overlap obeys m delta'' + gamma_n delta' +
//! Y~ delta = 0, so a collision lasts
//!
//!   t_c = pi / sqrt(omega_0^2 - beta^2),  omega_0^2 = Y~ / m,  beta = gamma_n / (2 m),
//!
//! and rebounds with the restitution e = exp(-beta t_c). Each pair gets the
//! gamma_n that gives it the stated e:
//!
//!   gamma_n = 2 sqrt(Y~ m) (-ln e) / sqrt(pi^2 + ln^2 e).

use crate::scene::contact::ContactSpec;

/// One species in SI units, with its particle count fixed (from a
/// [`SpeciesSpec`](crate::scene::SpeciesSpec) of the scene file).
#[derive(Debug, Clone, PartialEq)]
pub struct Species {
    /// Name.
    pub name: String,
    /// Radius, m.
    pub radius_m: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Mass of one particle, kg.
    pub mass_kg: f64,
    /// Friction coefficient with its own kind.
    pub mu: f64,
    /// Number of particles.
    pub count: usize,
}

/// Contact parameters of one pair (particle-particle or particle-wall).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairParams {
    /// Normal stiffness Y~, N/m.
    pub k_n: f64,
    /// Normal damping gamma_n, kg/s.
    pub gamma_n: f64,
    /// Tangential damping gamma_s of Eq. (fric1), kg/s (between particles),
    /// or of the wall's tangential spring.
    pub gamma_s: f64,
    /// Tangential spring k_s of Eq. (fric2), N/m (walls only; 0 between particles).
    pub k_s: f64,
    /// Coulomb friction coefficient.
    pub mu: f64,
    /// Rolling resistance coefficient.
    pub mu_roll: f64,
    /// Effective mass, kg.
    pub m_eff: f64,
    /// Restitution it was built for.
    pub restitution: f64,
    /// Analytic contact time, s.
    pub contact_time_s: f64,
}

/// gamma_n giving restitution `e` to a linear spring of stiffness `k` and
/// effective mass `m` (see the module documentation).
pub fn gamma_for_restitution(k: f64, m: f64, e: f64) -> f64 {
    let l = -e.ln();
    2.0 * (k * m).sqrt() * l / (std::f64::consts::PI.powi(2) + l * l).sqrt()
}

/// Analytic contact time of the damped linear spring.
pub fn contact_time(k: f64, m: f64, gamma: f64) -> f64 {
    let w0 = k / m;
    let beta = gamma / (2.0 * m);
    std::f64::consts::PI / (w0 - beta * beta).sqrt()
}

/// Restitution of the damped linear spring, exp(-beta t_c).
pub fn restitution(k: f64, m: f64, gamma: f64) -> f64 {
    (-(gamma / (2.0 * m)) * contact_time(k, m, gamma)).exp()
}

/// All pairs: `pp[a * n + b]` between species a and b, `wall[a]` for
/// species a against the mantle and the end caps.
#[derive(Debug, Clone, PartialEq)]
pub struct PairTable {
    /// Number of species.
    pub n: usize,
    /// Particle-particle pairs, row-major.
    pub pp: Vec<PairParams>,
    /// Particle-wall pairs.
    pub wall: Vec<PairParams>,
}

impl PairTable {
    /// Builds the table: mixed friction sqrt(mu_a mu_b) (Section "Dynamic
    /// Angle of Repose"), gamma_n from each pair's own effective mass.
    pub fn new(species: &[Species], c: &ContactSpec) -> PairTable {
        let n = species.len();
        let k = c.y_n_m;
        let mut pp = Vec::with_capacity(n * n);
        for a in species {
            for b in species {
                let m = a.mass_kg * b.mass_kg / (a.mass_kg + b.mass_kg);
                let g = gamma_for_restitution(k, m, c.restitution_pp);
                pp.push(PairParams {
                    k_n: k,
                    gamma_n: g,
                    gamma_s: c.gamma_s_ratio * g,
                    k_s: 0.0,
                    mu: (a.mu * b.mu).sqrt(),
                    mu_roll: c.rolling_friction,
                    m_eff: m,
                    restitution: c.restitution_pp,
                    contact_time_s: contact_time(k, m, g),
                });
            }
        }
        let wall = species
            .iter()
            .map(|a| {
                let m = a.mass_kg;
                let g = gamma_for_restitution(k, m, c.restitution_pw);
                PairParams {
                    k_n: k,
                    gamma_n: g,
                    gamma_s: c.wall_gamma_s_ratio * g,
                    k_s: c.k_s_ratio * k,
                    mu: c.mu_wall,
                    mu_roll: c.rolling_friction,
                    m_eff: m,
                    restitution: c.restitution_pw,
                    contact_time_s: contact_time(k, m, g),
                }
            })
            .collect();
        PairTable { n, pp, wall }
    }

    /// The pair of species a and b.
    pub fn pair(&self, a: usize, b: usize) -> &PairParams {
        &self.pp[a * self.n + b]
    }

    /// The shortest contact time of any pair, s (it sets the time step).
    pub fn shortest_contact_time_s(&self) -> f64 {
        self.pp
            .iter()
            .chain(self.wall.iter())
            .map(|p| p.contact_time_s)
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_gives_the_restitution_it_was_built_for() {
        for &e in &[0.1, 0.58, 0.76, 0.99] {
            let g = gamma_for_restitution(8e3, 3e-6, e);
            assert!((restitution(8e3, 3e-6, g) - e).abs() < 1e-12);
        }
    }

    #[test]
    fn undamped_contact_time_is_half_a_period() {
        let t = contact_time(8e3, 1e-5, 0.0);
        assert!((t - std::f64::consts::PI * (1e-5f64 / 8e3).sqrt()).abs() < 1e-18);
    }
}
