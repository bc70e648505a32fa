//! The radial core of small grains in an interface section (a run's
//! `section_NNN.csv`): the small species' volume fraction in the innermost
//! quarter of the section's grain volume, counted about the grains'
//! volume-weighted centroid, less its fraction in the whole section,
//!
//!   q_core = phi_small(innermost 25 % of the volume) - phi_small(section).
//!
//! q_core = 0 where the section is mixed radially and grows as the small
//! grains gather in a core below the flowing layer (the centroid of a
//! rotating bed's cross-section lies near the centre of its solid-body
//! rotation, about which the core forms). The subtraction makes points
//! comparable whose interface has moved off the section.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::input;

/// The share of the section's grain volume counted as its core.
pub const CORE_VOLUME_SHARE: f64 = 0.25;

/// The radial core of one section.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct CoreFraction {
    /// The section's time, s.
    pub t_s: f64,
    /// The same in drum revolutions.
    pub revolutions: f64,
    /// phi_small in the innermost quarter of the volume.
    pub core_small_fraction: f64,
    /// phi_small in the whole section.
    pub section_small_fraction: f64,
    /// q_core = core - section.
    pub q_core: f64,
    /// Grains in the section (in all the sections, for a mean of
    /// realisations).
    pub grains: usize,
}

impl CoreFraction {
    /// The mean over realisations of one point, each measured at the same
    /// revolution: the fractions and q_core averaged, the grains summed;
    /// None where one has no section or they lie at other times.
    pub fn mean(cores: &[Option<CoreFraction>]) -> Option<CoreFraction> {
        let c: Vec<CoreFraction> = cores.iter().copied().collect::<Option<_>>()?;
        let first = *c.first()?;
        if c.iter().any(|k| (k.t_s - first.t_s).abs() > 1e-9) {
            return None;
        }
        let n = c.len() as f64;
        let m = |g: fn(&CoreFraction) -> f64| c.iter().map(g).sum::<f64>() / n;
        Some(CoreFraction {
            core_small_fraction: m(|k| k.core_small_fraction),
            section_small_fraction: m(|k| k.section_small_fraction),
            q_core: m(|k| k.q_core),
            grains: c.iter().map(|k| k.grains).sum(),
            ..first
        })
    }
}

/// q_core of the section in `path` (`t_s,x_mm,y_mm,z_mm,radius_mm,species`),
/// the small species named `small`, the drum turning at `omega_rpm`.
pub fn interface_core(path: &Path, small: &str, omega_rpm: f64) -> Result<CoreFraction> {
    let rows = crate::csv::rows(path, &["t_s", "x_mm", "y_mm", "radius_mm", "species"])?;
    let num = crate::csv::num;
    let grains: Vec<(f64, f64, f64, bool)> = rows
        .iter()
        .map(|r| {
            let rad = num(&r[3]);
            (num(&r[1]), num(&r[2]), rad * rad * rad, r[4] == small)
        })
        .filter(|g| g.0.is_finite() && g.1.is_finite() && g.2.is_finite() && g.2 > 0.0)
        .collect();
    if grains.len() < 8 {
        return Err(input(format!(
            "{}: {} grains with a position and a radius; a section needs at least 8",
            path.display(),
            grains.len()
        )));
    }
    let t_s = num(&rows[0][0]);
    let total: f64 = grains.iter().map(|g| g.2).sum();
    let cx = grains.iter().map(|g| g.0 * g.2).sum::<f64>() / total;
    let cy = grains.iter().map(|g| g.1 * g.2).sum::<f64>() / total;
    let mut by_distance: Vec<(f64, f64, bool)> = grains
        .iter()
        .map(|g| ((g.0 - cx).hypot(g.1 - cy), g.2, g.3))
        .collect();
    by_distance.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut inner, mut inner_small) = (0.0, 0.0);
    for &(_, v, is_small) in &by_distance {
        if inner >= CORE_VOLUME_SHARE * total {
            break;
        }
        inner += v;
        if is_small {
            inner_small += v;
        }
    }
    let section_small = grains.iter().filter(|g| g.3).map(|g| g.2).sum::<f64>() / total;
    let core_small = inner_small / inner;
    Ok(CoreFraction {
        t_s,
        revolutions: t_s * omega_rpm / 60.0,
        core_small_fraction: core_small,
        section_small_fraction: section_small,
        q_core: core_small - section_small,
        grains: grains.len(),
    })
}

/// The latest section after the start (`section_NNN.csv` with t > 0) in a
/// run folder, as [`interface_core`] measures it; None where there is none.
pub fn latest_core(dir: &Path, small: &str, omega_rpm: f64) -> Option<CoreFraction> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("section_") && n.ends_with(".csv"))
        })
        .collect();
    files.sort();
    files
        .iter()
        .filter_map(|p| interface_core(p, small, omega_rpm).ok())
        .filter(|c| c.t_s > 0.0)
        .max_by(|a, b| a.t_s.total_cmp(&b.t_s))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: a point with two realisations had no core at all, and
    /// the mu criterion on the radial core went back to pending when mu =
    /// 0.4's second seed was kept.
    #[test]
    fn the_core_of_realisations_at_one_time_is_their_mean() {
        let at = |t_s: f64, q: f64| CoreFraction {
            t_s,
            revolutions: t_s / 4.0,
            core_small_fraction: 0.3 + q,
            section_small_fraction: 0.3,
            q_core: q,
            grains: 100,
        };
        let m = CoreFraction::mean(&[Some(at(20.0, 0.05)), Some(at(20.0, 0.03))]).unwrap();
        assert!((m.q_core - 0.04).abs() < 1e-15 && (m.core_small_fraction - 0.34).abs() < 1e-15);
        assert_eq!((m.grains, m.t_s), (200, 20.0));
        assert!(CoreFraction::mean(&[Some(at(20.0, 0.05)), None]).is_none());
        assert!(CoreFraction::mean(&[Some(at(20.0, 0.05)), Some(at(10.0, 0.03))]).is_none());
        assert!(CoreFraction::mean(&[]).is_none());
    }

    fn section(name: &str, grains: &[(f64, f64, &str)]) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("kiln-core-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let mut s = String::from("t_s,x_mm,y_mm,z_mm,radius_mm,species\n");
        for (x, y, sp) in grains {
            s.push_str(&format!("10,{x},{y},35,1,{sp}\n"));
        }
        let p = d.join("section_001.csv");
        std::fs::write(&p, s).unwrap();
        p
    }

    /// Grains on rings about the origin: the inner `inner` rings of 8 all small.
    fn rings(inner: usize, rings: usize) -> Vec<(f64, f64, &'static str)> {
        let mut g = vec![];
        for k in 0..rings {
            for j in 0..8 {
                let a = j as f64 * std::f64::consts::FRAC_PI_4;
                let r = 2.0 * (k + 1) as f64;
                let sp = if k < inner || (j % 2 == 0 && k >= rings / 2) {
                    "small"
                } else {
                    "large"
                };
                g.push((r * a.cos(), r * a.sin(), sp));
            }
        }
        g
    }

    #[test]
    fn a_core_of_small_grains_has_a_positive_q_core() {
        // 8 rings: the innermost 2 (a quarter of the volume) all small
        let c = interface_core(&section("core", &rings(2, 8)), "small", 15.0).unwrap();
        assert!((c.core_small_fraction - 1.0).abs() < 1e-12, "{c:?}");
        assert!(c.q_core > 0.4, "{c:?}");
        assert!((c.revolutions - 2.5).abs() < 1e-12);
        assert_eq!(c.grains, 64);
    }

    #[test]
    fn a_radially_mixed_section_has_q_core_zero() {
        // every ring half small, half large
        let g: Vec<_> = (0..64)
            .map(|i| {
                let (k, j) = (i / 8, i % 8);
                let a = j as f64 * std::f64::consts::FRAC_PI_4;
                let r = 2.0 * (k + 1) as f64;
                (
                    r * a.cos(),
                    r * a.sin(),
                    if j % 2 == 0 { "small" } else { "large" },
                )
            })
            .collect();
        let c = interface_core(&section("mixed", &g), "small", 15.0).unwrap();
        assert!(c.q_core.abs() < 1e-12, "{c:?}");
        assert!((c.section_small_fraction - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_section_with_too_few_grains_is_refused() {
        let e = interface_core(&section("few", &rings(1, 0)), "small", 15.0).unwrap_err();
        assert!(e.to_string().contains("at least 8"), "{e}");
    }
}
