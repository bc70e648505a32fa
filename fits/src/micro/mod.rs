//! The microscopic diffusion coefficient and drift of the paper, per slice
//! of origin: `<z^2> - <z>^2 = 2 D_m t + const` and `<z(t)> - <z(0)> = v t`,
//! from particle trajectories, for all particles and per species.
//!
//! The straight line holds while a group does not feel the end caps; by
//! default ([`MicroMethod::Confined`]) the variance and mean are those of
//! free diffusion between reflecting caps, Eq. (micro_confined) in
//! [`confined`], which reduces to the line far from them.

pub mod confined;

use crate::dump::{Layout, Snapshot};
use crate::error::{FitError, Result};
use crate::linreg;

/// Which particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Species {
    /// All.
    All,
    /// The small species (`Layout::small_type`).
    Small,
    /// The others.
    Large,
}

/// How D_m and v are read off a group's variance and mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MicroMethod {
    /// Free diffusion between reflecting end caps, started from the
    /// particles' own positions, Eq. (micro_confined): D_m fitted to the
    /// variance (with the paper's offset), v the slope of the mean less the
    /// mean the caps alone produce.
    #[default]
    Confined,
    /// The paper's straight lines, `<z^2> - <z>^2 = 2 D_m t + c` and
    /// `<z(t)> - <z(0)> = v t`: too small a D_m, and a spurious v pointing
    /// away from the cap, where the group reaches a cap within the fitted
    /// times.
    Line,
}

impl MicroMethod {
    /// The name in micro.csv's `method` column and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            MicroMethod::Confined => "confined",
            MicroMethod::Line => "line",
        }
    }

    /// The method of a [`MicroMethod::name`], None for another string.
    pub fn from_name(s: &str) -> Option<Self> {
        [MicroMethod::Confined, MicroMethod::Line]
            .into_iter()
            .find(|m| m.name() == s)
    }
}

/// D_m and v in one slice of origin (dump units: length^2 per time unit).
#[derive(Debug, Clone, Copy)]
pub struct SliceMicro {
    /// Slice centre.
    pub z_centre: f64,
    /// Particles that started there.
    pub particles: usize,
    /// D_m.
    pub dm: f64,
    /// Its standard error.
    pub dm_stderr: f64,
    /// Drift v.
    pub v: f64,
    /// Its standard error.
    pub v_stderr: f64,
}

/// D_m and v per slice of origin, from the snapshot `start` on (the paper
/// starts one eighth of a revolution after the drum), `dt` time units per
/// timestep, by `method`. Particles are matched by id; the caps are at
/// `lay.z_min` and `lay.z_min + lay.length`, which a centre approaches to
/// within its radius.
pub fn per_slice(
    snaps: &[Snapshot],
    lay: &Layout,
    start: usize,
    dt: f64,
    species: Species,
    method: MicroMethod,
) -> Result<Vec<SliceMicro>> {
    if start + 3 > snaps.len() {
        return Err(FitError::Data(format!(
            "{} snapshots from index {start}: at least 3 are needed",
            snaps.len().saturating_sub(start)
        )));
    }
    let s0 = &snaps[start];
    for s in &snaps[start..] {
        if s.ids != s0.ids {
            return Err(FitError::Data(format!(
                "timestep {}: the particles differ from timestep {}'s (ids must match)",
                s.timestep, s0.timestep
            )));
        }
    }
    let keep = |i: usize| match species {
        Species::All => true,
        Species::Small => s0.types[i] == lay.small_type,
        Species::Large => s0.types[i] != lay.small_type,
    };
    let w = lay.length / lay.slices as f64;
    let mut out = vec![];
    for k in 0..lay.slices {
        let idx: Vec<usize> = (0..s0.z.len())
            .filter(|&i| keep(i) && lay.slice_of(s0.z[i]) == k)
            .collect();
        let z_centre = lay.z_min + (k as f64 + 0.5) * w;
        if idx.len() < 2 {
            out.push(SliceMicro {
                z_centre,
                particles: idx.len(),
                dm: f64::NAN,
                dm_stderr: f64::NAN,
                v: f64::NAN,
                v_stderr: f64::NAN,
            });
            continue;
        }
        let n = idx.len() as f64;
        let (mut t, mut var, mut mean) = (vec![], vec![], vec![]);
        let m0 = idx.iter().map(|&i| s0.z[i]).sum::<f64>() / n;
        for s in &snaps[start..] {
            let m = idx.iter().map(|&i| s.z[i]).sum::<f64>() / n;
            let v = idx.iter().map(|&i| (s.z[i] - m).powi(2)).sum::<f64>() / n;
            t.push((s.timestep - s0.timestep) as f64 * dt);
            var.push(v);
            mean.push(m - m0);
        }
        let ((dm, dm_se), (v, v_se)) = match method {
            MicroMethod::Line => {
                let lv = linreg::fit(&t, &var);
                let lm = linreg::fit(&t, &mean);
                (
                    lv.map(|l| (0.5 * l.slope, 0.5 * l.slope_stderr))
                        .unwrap_or((f64::NAN, f64::NAN)),
                    lm.map(|l| (l.slope, l.slope_stderr))
                        .unwrap_or((f64::NAN, f64::NAN)),
                )
            }
            MicroMethod::Confined => {
                let r = idx.iter().map(|&i| s0.radius[i]).sum::<f64>() / n;
                let ell = lay.length - 2.0 * r;
                if !(ell.is_finite() && ell > 0.0) {
                    return Err(FitError::Data(format!(
                        "slice {k}: particles of mean radius {r} leave no room between caps {} apart",
                        lay.length
                    )));
                }
                let g = confined::Group::new(
                    idx.iter().map(|&i| s0.z[i] - lay.z_min - r).collect(),
                    ell,
                );
                match confined::fit_d(&g, &t, &var) {
                    Some((d, d_se)) => {
                        // the mean less what the caps alone do to it
                        let rest: Vec<f64> = t
                            .iter()
                            .zip(&mean)
                            .map(|(&tj, &mj)| mj - (g.moments(d, tj).0 - g.moments(d, 0.0).0))
                            .collect();
                        let lm = linreg::fit(&t, &rest);
                        (
                            (d, d_se),
                            lm.map(|l| (l.slope, l.slope_stderr))
                                .unwrap_or((f64::NAN, f64::NAN)),
                        )
                    }
                    None => ((f64::NAN, f64::NAN), (f64::NAN, f64::NAN)),
                }
            }
        };
        out.push(SliceMicro {
            z_centre,
            particles: idx.len(),
            dm,
            dm_stderr: dm_se,
            v,
            v_stderr: v_se,
        });
    }
    Ok(out)
}

/// The fewest particles of a species in a slice of origin whose D_m enters
/// [`delta_dm`]: a group's variance scatters by about `sqrt(2 / N)` of
/// itself, 20 % at 50 particles, and the slice at the interface holds only
/// a handful of the species that has not yet crossed it.
pub const MIN_PARTICLES_DELTA_DM: usize = 50;

/// The paper's Delta D_m of one run: the largest D_m of the large particles
/// minus the largest of the small ones, over the slices where the species
/// has at least [`MIN_PARTICLES_DELTA_DM`] particles (NaN slices skipped);
/// NaN where a species has no such slice.
pub fn delta_dm(large: &[SliceMicro], small: &[SliceMicro]) -> f64 {
    // NaN.max(x) is x: the fold is NaN only when no slice counts
    let max = |v: &[SliceMicro]| {
        v.iter()
            .filter(|s| s.particles >= MIN_PARTICLES_DELTA_DM)
            .map(|s| s.dm)
            .filter(|d| d.is_finite())
            .fold(f64::NAN, f64::max)
    };
    max(large) - max(small)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uncertainty::SplitMix64;

    /// The walkers' drum: caps at 0 and 7, 14 slices, type 2 small.
    const DRUM: Layout = Layout {
        z_min: 0.0,
        length: 7.0,
        slices: 14,
        small_type: 2,
    };

    /// A synthetic dump: particles random-walking along z with known D and v.
    fn walk(n: usize, steps: usize, d: f64, v: f64, dt: f64) -> String {
        let mut rng = SplitMix64(3);
        let mut z: Vec<f64> = (0..n)
            .map(|i| 0.5 + 6.0 * (i as f64 + 0.5) / n as f64)
            .collect();
        let mut s = String::new();
        for step in 0..steps {
            s.push_str(&format!("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS pp pp pp\n-3 3\n-3 3\n0 7\nITEM: ATOMS id type radius x y z\n", step * 100));
            for (i, zi) in z.iter().enumerate() {
                let ty = if i % 2 == 0 { 1 } else { 2 };
                let r = if ty == 2 { 0.1 } else { 0.15 };
                s.push_str(&format!("{} {ty} {r} 0 0 {zi}\n", i + 1));
            }
            for zi in z.iter_mut() {
                *zi += v * 100.0 * dt + (2.0 * d * 100.0 * dt).sqrt() * rng.normal();
            }
        }
        s
    }

    #[test]
    fn recovers_d_m_and_drift_of_a_random_walk() {
        // The mean of N walkers itself random-walks (sqrt(2 D t / N)), and so
        // does their variance: per slice the estimates scatter by several of
        // the regression's (independent-residual) errors; averaged over ten
        // slices they must match the walk's D and v.
        let (d, v, dt) = (0.02, 0.05, 1e-3);
        let text = walk(20000, 40, d, v, dt);
        let snaps = crate::dump::parse(&text, "z").unwrap();
        let lay = DRUM;
        let m = per_slice(&snaps, &lay, 0, dt, Species::All, MicroMethod::Line).unwrap();
        let inner = &m[2..12];
        let dm = inner.iter().map(|s| s.dm).sum::<f64>() / inner.len() as f64;
        let vm = inner.iter().map(|s| s.v).sum::<f64>() / inner.len() as f64;
        assert!((dm / d - 1.0).abs() < 0.06, "D_m {dm}");
        assert!((vm / v - 1.0).abs() < 0.06, "v {vm}");
        let small = per_slice(&snaps, &lay, 0, dt, Species::Small, MicroMethod::Line).unwrap();
        assert!(small[5].particles > 0 && small[5].particles < m[5].particles);
        // profiles: small particles everywhere half by number, (0.1/0.15)^3 of the volume
        let inside = Layout {
            z_min: 0.5,
            length: 6.0,
            slices: 12,
            small_type: 2,
        };
        let p = crate::dump::profiles(&snaps[..1], &inside).unwrap();
        // an empty slice is named
        assert!(crate::dump::profiles(&snaps[..1], &lay)
            .unwrap_err()
            .to_string()
            .contains("slice 0"));
        let want = 0.1f64.powi(3) / (0.1f64.powi(3) + 0.15f64.powi(3));
        assert!((p[0][5] - want).abs() < 0.01, "{} vs {want}", p[0][5]);
        assert!(crate::dump::parse("ITEM: TIMESTEP\nx\n", "z").is_err());
    }

    /// Walkers that start evenly over `[0, 7]` and diffuse with `d` between
    /// caps at 0 and 7, which their centres approach to within their radius
    /// `r`: reflected Brownian motion, exactly the fold of a free step.
    fn walk_between_caps(n: usize, snaps: usize, d: f64, dt_snap: f64, r: f64) -> String {
        let mut rng = SplitMix64(11);
        let l = 7.0 - 2.0 * r;
        let mut x: Vec<f64> = (0..n).map(|i| l * (i as f64 + 0.5) / n as f64).collect();
        let mut s = String::new();
        for step in 0..snaps {
            s.push_str(&format!("ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS pp pp pp\n-3 3\n-3 3\n0 7\nITEM: ATOMS id type radius x y z\n"));
            for (i, xi) in x.iter().enumerate() {
                s.push_str(&format!("{} 1 {r} 0 0 {}\n", i + 1, xi + r));
            }
            for xi in x.iter_mut() {
                let y = (*xi + (2.0 * d * dt_snap).sqrt() * rng.normal()).rem_euclid(2.0 * l);
                *xi = if y > l { 2.0 * l - y } else { y };
            }
        }
        s
    }

    /// The bug: in the label-only control (one species, one D) the paper's
    /// straight line gave a D_m falling by a factor of 3 from the middle to
    /// the end slices over 50 s, and a drift away from each cap, which read
    /// as end-cap physics; both were the caps' reflection of the groups.
    #[test]
    fn end_slices_d_m_is_not_biased_low_by_the_caps() {
        let (d, dt) = (0.02, 0.5);
        let text = walk_between_caps(14000, 101, d, dt, 0.15);
        let snaps = crate::dump::parse(&text, "z").unwrap();
        let lay = DRUM;
        let line = per_slice(&snaps, &lay, 0, dt, Species::All, MicroMethod::Line).unwrap();
        let conf = per_slice(&snaps, &lay, 0, dt, Species::All, MicroMethod::Confined).unwrap();
        // the line's bias, as in the control
        assert!(
            line[0].dm < 0.5 * d && line[13].dm < 0.5 * d,
            "{:?}",
            line[0]
        );
        assert!(line[0].v > 0.008 && line[13].v < -0.008);
        // one origin per slice: a group's variance scatters by several
        // per cent of itself (sqrt(2 / N) per time, correlated in time)
        for k in [0, 1, 12, 13] {
            assert!(
                (conf[k].dm / d - 1.0).abs() < 0.1,
                "slice {k}: D_m {}",
                conf[k].dm
            );
        }
        for (k, s) in conf.iter().enumerate() {
            assert!((s.dm / d - 1.0).abs() < 0.2, "slice {k}: D_m {}", s.dm);
            assert!(s.v.abs() < 0.004, "slice {k}: v {}", s.v);
        }
        let mean = conf.iter().map(|s| s.dm).sum::<f64>() / 14.0;
        assert!((mean / d - 1.0).abs() < 0.04, "mean D_m {mean}");
    }

    #[test]
    fn far_from_the_caps_both_methods_agree() {
        // the free walk of the first test (sigma = 0.39 at its end): the
        // groups that start 1.5 or more from a cap (3.5 sigma) do not feel
        // it, and there the confined fit is the paper's line
        let text = walk(20000, 40, 0.02, 0.05, 1e-3);
        let snaps = crate::dump::parse(&text, "z").unwrap();
        let lay = DRUM;
        let line = per_slice(&snaps, &lay, 0, 1e-3, Species::All, MicroMethod::Line).unwrap();
        let conf = per_slice(&snaps, &lay, 0, 1e-3, Species::All, MicroMethod::Confined).unwrap();
        for (a, b) in line.iter().zip(&conf).skip(3).take(8) {
            assert!((a.dm / b.dm - 1.0).abs() < 1e-3, "{} vs {}", a.dm, b.dm);
            assert!(
                (a.v - b.v).abs() < 1e-3 * a.v.abs().max(1e-3),
                "{} vs {}",
                a.v,
                b.v
            );
        }
    }

    /// The bug: a slice holding 3 to 5 particles of a species (the
    /// interface's, where that species has barely crossed) gave the largest
    /// D_m, and Delta D_m at rho/rho_l = 0.5 came out -0.0105 cm^2/s from
    /// 5 small particles, where every well-filled slice gives +0.0022.
    #[test]
    fn delta_dm_ignores_slices_with_a_handful_of_particles() {
        let s = |particles: usize, dm: f64| SliceMicro {
            z_centre: 0.0,
            particles,
            dm,
            dm_stderr: 0.0,
            v: 0.0,
            v_stderr: 0.0,
        };
        let small = [s(1392, 0.0221), s(5, 0.0348), s(0, f64::NAN)];
        let large = [s(2, 0.05), s(445, 0.0242)];
        assert!((delta_dm(&large, &small) - 0.0021).abs() < 1e-12);
    }

    /// The bug: with no slice of 50 particles of a species the maximum was
    /// -inf, and Delta D_m came out -inf (or NaN) as if it were a number.
    #[test]
    fn delta_dm_is_nan_without_a_well_filled_slice() {
        let s = |particles: usize| SliceMicro {
            z_centre: 0.0,
            particles,
            dm: 0.02,
            dm_stderr: 0.0,
            v: 0.0,
            v_stderr: 0.0,
        };
        assert!(delta_dm(&[s(3)], &[s(900)]).is_nan());
        assert!(delta_dm(&[s(900)], &[]).is_nan());
        assert_eq!(delta_dm(&[s(900)], &[s(900)]), 0.0);
    }
}
