//! Filling: non-overlapping insertion of every particle, before settling
//! under gravity with the drum at rest.
//!
//! Segregated and unary beds go on a face-centred cubic lattice (nearest
//! neighbours 1.05 diameters apart, lowest sites first, a small seeded jitter in x and z) in the
//! species' own part of the drum: the first species left of the interface,
//! the second right of it. A mixed bed is placed by random sequential
//! addition over the lower part of the drum, large particles first; so is
//! a species that its part of a small drum cannot hold on the lattice.

use crate::error::{invalid, Result};
use crate::rng::SplitMix64;
use crate::scene::{Arrangement, Scene};
use crate::state::Particles;

/// Places every particle of the scene, at rest and without overlaps.
pub fn insert(scene: &Scene) -> Result<Particles> {
    let mut p = Particles::default();
    let mut rng = SplitMix64::new(scene.file.fill.seed);
    let l = scene.length_m;
    match scene.file.fill.arrangement {
        Arrangement::Unary => lattice_or_random(scene, 0, 0.0, l, &mut rng, &mut p)?,
        Arrangement::Segregated => {
            lattice_or_random(scene, 0, 0.0, scene.interface_m, &mut rng, &mut p)?;
            lattice_or_random(scene, 1, scene.interface_m, l, &mut rng, &mut p)?;
        }
        Arrangement::Mixed => random(scene, &[0, 1], 0.0, l, &mut rng, &mut p)?,
    }
    Ok(p)
}

/// The lattice where it holds the species' particles, else random
/// sequential addition in the same part of the drum (small drums).
fn lattice_or_random(
    scene: &Scene,
    s: usize,
    z0: f64,
    z1: f64,
    rng: &mut SplitMix64,
    p: &mut Particles,
) -> Result<()> {
    match lattice(scene, s, z0, z1, rng, p) {
        Ok(()) => Ok(()),
        Err(_) => random(scene, &[s], z0, z1, rng, p),
    }
}

fn lattice(
    scene: &Scene,
    s: usize,
    z0: f64,
    z1: f64,
    rng: &mut SplitMix64,
    p: &mut Particles,
) -> Result<()> {
    let sp = &scene.species[s];
    if sp.count == 0 {
        return Ok(());
    }
    let d = 2.0 * sp.radius_m;
    let a = 1.05 * d;
    let big_r = scene.radius_m;
    let reach = big_r - 0.5 * a;
    // Face-centred cubic: nearest neighbours at a, cube edge sqrt(2) a.
    let c = std::f64::consts::SQRT_2 * a;
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    // The lowest sites are taken: the lattice is built one height (one y,
    // half a cube apart) at a time from the bottom and stops once it holds
    // the species, so that its size follows the particle count, not the
    // drum's volume (200 particles in a 2 m drum asked for 6.4 GB: issue 21,
    // item 11). The sites and their order are those of the whole lattice
    // sorted by (y, z, x).
    let mut sites: Vec<[f64; 3]> = vec![];
    let nr = (big_r / c).ceil() as i64 + 1;
    let nz = ((z1 - z0) / c).ceil() as i64 + 1;
    for level in -2 * nr..=2 * nr + 1 {
        if sites.len() >= sp.count {
            break;
        }
        let (iy, by) = (level.div_euclid(2), 0.5 * level.rem_euclid(2) as f64);
        let y = c * (iy as f64 + by);
        let from = sites.len();
        for iz in 0..nz {
            for ix in -nr..=nr {
                for b in basis.iter().filter(|b| b[1] == by) {
                    let x = c * (ix as f64 + b[0]);
                    let z = z0 + 0.5 * a + c * (iz as f64 + b[2]);
                    if z <= z1 - 0.5 * a && x * x + y * y <= reach * reach {
                        sites.push([x, y, z]);
                    }
                }
            }
        }
        sites[from..].sort_by(|u, v| {
            (u[2], u[0])
                .partial_cmp(&(v[2], v[0]))
                .expect("finite sites")
        });
    }
    if sites.len() < sp.count {
        return Err(invalid(
            &format!("species[{s}].count"),
            sp.count,
            &format!(
                "at most {} particles of {} mm on the insertion lattice of their part of the drum \
                 (z from {:.1} to {:.1} mm); lower the fill or enlarge the drum",
                sites.len(),
                d * 1e3,
                z0 * 1e3,
                z1 * 1e3
            ),
        ));
    }
    for site in sites.iter().take(sp.count) {
        let j = 0.01 * d;
        let x = [
            site[0] + j * (2.0 * rng.uniform() - 1.0),
            site[1],
            site[2] + j * (2.0 * rng.uniform() - 1.0),
        ];
        p.push(x, sp.radius_m, sp.mass_kg, s as u8);
    }
    Ok(())
}

fn random(
    scene: &Scene,
    which: &[usize],
    z0: f64,
    z1: f64,
    rng: &mut SplitMix64,
    p: &mut Particles,
) -> Result<()> {
    let big_r = scene.radius_m;
    let l = z1 - z0;
    let solid: f64 = which
        .iter()
        .map(|&s| &scene.species[s])
        .map(|s| s.count as f64 * 4.0 / 3.0 * std::f64::consts::PI * s.radius_m.powi(3))
        .sum();
    // Lower part of the drum holding the particles at a solid fraction of 0.25.
    let area_needed = solid / 0.25 / l;
    let full = std::f64::consts::PI * big_r * big_r;
    let y_top = if area_needed >= full {
        big_r
    } else {
        // Circular segment below y_top with the needed area (bisection).
        let seg = |h: f64| {
            let c = (-h / big_r).clamp(-1.0, 1.0).acos();
            big_r * big_r * (c - (c).sin() * (c).cos())
        };
        let (mut lo, mut hi) = (-big_r, big_r);
        for _ in 0..100 {
            let m = 0.5 * (lo + hi);
            if seg(m) < area_needed {
                lo = m
            } else {
                hi = m
            }
        }
        hi
    };
    let r_max = scene.species.iter().map(|s| s.radius_m).fold(0.0, f64::max);
    let h = 2.0 * r_max;
    let dims = [
        ((2.0 * big_r / h).ceil() as usize).max(1),
        ((2.0 * big_r / h).ceil() as usize).max(1),
        ((scene.length_m / h).ceil() as usize).max(1),
    ];
    // Particles already placed (another part of the drum) block sites too.
    let first_new = p.len();
    // sparse: the cells hold the particles only, not the drum's volume
    let mut grid: std::collections::HashMap<usize, Vec<u32>> = Default::default();
    let cell = |x: &[f64; 3]| {
        let c = [
            ((x[0] + big_r) / h) as usize,
            ((x[1] + big_r) / h) as usize,
            (x[2].max(0.0) / h) as usize,
        ];
        [
            c[0].min(dims[0] - 1),
            c[1].min(dims[1] - 1),
            c[2].min(dims[2] - 1),
        ]
    };
    // Large particles first; species order within equal sizes.
    for (i, x) in p.pos.iter().enumerate().take(first_new) {
        let c = cell(x);
        grid.entry((c[2] * dims[1] + c[1]) * dims[0] + c[0])
            .or_default()
            .push(i as u32);
    }
    let mut order: Vec<usize> = which.to_vec();
    order.sort_by(|&a, &b| {
        scene.species[b]
            .radius_m
            .partial_cmp(&scene.species[a].radius_m)
            .expect("finite radii")
    });
    for s in order {
        let sp = &scene.species[s];
        let r = sp.radius_m;
        for _ in 0..sp.count {
            let mut placed = false;
            for _ in 0..100_000 {
                let x = [
                    (2.0 * rng.uniform() - 1.0) * (big_r - r),
                    -big_r + r + rng.uniform() * (y_top + big_r - 2.0 * r).max(0.0),
                    z0 + r + rng.uniform() * (l - 2.0 * r).max(0.0),
                ];
                if x[0] * x[0] + x[1] * x[1] > (big_r - r) * (big_r - r) {
                    continue;
                }
                let c = cell(&x);
                let mut free = true;
                'search: for dz in -1i64..=1 {
                    for dy in -1i64..=1 {
                        for dx in -1i64..=1 {
                            let q = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                            if q.iter().zip(&dims).any(|(&v, &m)| v < 0 || v >= m as i64) {
                                continue;
                            }
                            let k =
                                (q[2] as usize * dims[1] + q[1] as usize) * dims[0] + q[0] as usize;
                            for &o in grid.get(&k).map_or(&[][..], |v| &v[..]) {
                                let o = o as usize;
                                let y = p.pos[o];
                                let dd: f64 = (0..3).map(|m| (y[m] - x[m]).powi(2)).sum();
                                let rr = 1.02 * (r + p.radius[o]);
                                if dd < rr * rr {
                                    free = false;
                                    break 'search;
                                }
                            }
                        }
                    }
                }
                if free {
                    let k = (c[2] * dims[1] + c[1]) * dims[0] + c[0];
                    grid.entry(k).or_default().push(p.len() as u32);
                    p.push(x, r, sp.mass_kg, s as u8);
                    placed = true;
                    break;
                }
            }
            if !placed {
                return Err(invalid(
                    "fill",
                    format!("{} particles", scene.particles()),
                    &format!(
                        "a bed that insertion can place: {} of species {s} fit (z from {:.1} \
                         to {:.1} mm); lower fill.fill_fraction or the counts",
                        p.len() - first_new,
                        z0 * 1e3,
                        z1 * 1e3
                    ),
                ));
            }
        }
    }
    Ok(())
}
