//! Energies of the bed: translational and rotational kinetic energy,
//! gravitational potential (relative to the drum axis), the elastic energy
//! stored in the contacts, and the number of particle-particle contacts.

use crate::neighbor::NeighborList;
use crate::species::PairTable;
use crate::state::Particles;
use crate::walls::Walls;

/// One energy sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Energies {
    /// sum 1/2 m v^2, J.
    pub kinetic_j: f64,
    /// sum 1/2 I w^2, J.
    pub rotational_j: f64,
    /// sum m g y, J.
    pub potential_j: f64,
    /// sum 1/2 Y~ delta^2 over contacts (walls included) plus 1/2 k_s xi^2 at the walls, J.
    pub elastic_j: f64,
    /// Particle-particle contacts.
    pub contacts: usize,
}

/// Measures the energies (serially, in slot order).
pub fn energies(
    p: &Particles,
    nl: &NeighborList,
    table: &PairTable,
    walls: &Walls,
    g: f64,
) -> Energies {
    let mut e = Energies::default();
    for i in 0..p.len() {
        let m = 1.0 / p.inv_mass[i];
        let v = p.vel[i];
        let w = p.omega[i];
        e.kinetic_j += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        e.rotational_j += 0.5 / p.inv_inertia[i] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        e.potential_j += m * g * p.pos[i][1];
        for &j in &nl.nbr[nl.offsets[i] as usize..nl.offsets[i + 1] as usize] {
            let j = j as usize;
            let d: f64 = (0..3)
                .map(|k| (p.pos[j][k] - p.pos[i][k]).powi(2))
                .sum::<f64>()
                .sqrt();
            let delta = p.radius[i] + p.radius[j] - d;
            if delta > 0.0 {
                let k = table.pair(p.species[i] as usize, p.species[j] as usize).k_n;
                e.elastic_j += 0.5 * k * delta * delta;
                e.contacts += 1;
            }
        }
        if walls.enabled {
            let x = p.pos[i];
            let r = p.radius[i];
            let wp = &table.wall[p.species[i] as usize];
            let rho = (x[0] * x[0] + x[1] * x[1]).sqrt();
            for delta in [
                r + rho - walls.radius_m,
                r - x[2],
                r - (walls.length_m - x[2]),
            ] {
                if delta > 0.0 {
                    e.elastic_j += 0.5 * wp.k_n * delta * delta;
                }
            }
            let xi = &p.wall_xi[i];
            e.elastic_j += 0.5 * wp.k_s * xi.iter().map(|a| a * a).sum::<f64>();
        }
    }
    e
}
