//! The microscopic diffusion coefficient and drift of the paper, per slice
//! of origin: `<z^2> - <z>^2 = 2 D_m t + const` and `<z(t)> - <z(0)> = v t`,
//! from particle trajectories, for all particles and per species.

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
/// timestep. Particles are matched by id.
pub fn per_slice(
    snaps: &[Snapshot],
    lay: &Layout,
    start: usize,
    dt: f64,
    species: Species,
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
        let lv = linreg::fit(&t, &var);
        let lm = linreg::fit(&t, &mean);
        let (dm, dm_se) = lv
            .map(|l| (0.5 * l.slope, 0.5 * l.slope_stderr))
            .unwrap_or((f64::NAN, f64::NAN));
        let (v, v_se) = lm
            .map(|l| (l.slope, l.slope_stderr))
            .unwrap_or((f64::NAN, f64::NAN));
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

/// The paper's Delta D_m of one run: the largest D_m of the large particles
/// minus the largest of the small ones (NaN slices skipped).
pub fn delta_dm(large: &[SliceMicro], small: &[SliceMicro]) -> f64 {
    let max = |v: &[SliceMicro]| {
        v.iter()
            .map(|s| s.dm)
            .filter(|d| d.is_finite())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    max(large) - max(small)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uncertainty::SplitMix64;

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
        let lay = Layout {
            z_min: 0.0,
            length: 7.0,
            slices: 14,
            small_type: 2,
        };
        let m = per_slice(&snaps, &lay, 0, dt, Species::All).unwrap();
        let inner = &m[2..12];
        let dm = inner.iter().map(|s| s.dm).sum::<f64>() / inner.len() as f64;
        let vm = inner.iter().map(|s| s.v).sum::<f64>() / inner.len() as f64;
        assert!((dm / d - 1.0).abs() < 0.06, "D_m {dm}");
        assert!((vm / v - 1.0).abs() < 0.06, "v {vm}");
        let small = per_slice(&snaps, &lay, 0, dt, Species::Small).unwrap();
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
}
