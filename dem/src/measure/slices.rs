//! Axial slices: the concentration profile C_k(t) and the dynamic angle of
//! repose per slice; concentric rings: the radial segregation q.

use crate::state::Particles;

fn volume(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

fn slice_of(z: f64, length_m: f64, slices: usize) -> usize {
    ((z / length_m * slices as f64).floor().max(0.0) as usize).min(slices - 1)
}

/// Centre of slice `j` of `slices` equal slices on `[-L/2, L/2]`, m:
/// `z_j = (j + 1/2) L / n - L / 2`.
pub fn centre_m(j: usize, length_m: f64, slices: usize) -> f64 {
    (j as f64 + 0.5) * length_m / slices as f64 - 0.5 * length_m
}

/// C_k: the volume fraction of the tracer species (species 0) among the
/// particles whose centres lie in axial slice k of `slices` equal slices of
/// [0, L]; NaN for an empty slice.
pub fn concentration(p: &Particles, length_m: f64, slices: usize) -> Vec<f64> {
    let mut tracer = vec![0.0; slices];
    let mut all = vec![0.0; slices];
    for i in 0..p.len() {
        let k = slice_of(p.pos[i][2], length_m, slices);
        let v = volume(p.radius[i]);
        all[k] += v;
        if p.species[i] == 0 {
            tracer[k] += v;
        }
    }
    tracer
        .iter()
        .zip(&all)
        .map(|(&t, &a)| if a > 0.0 { t / a } else { f64::NAN })
        .collect()
}

/// Dynamic angle of repose per slice by the centre-of-mass method: the
/// free surface of a bed in a circle is perpendicular to the line from the
/// axis to the bed's centre of mass, so its angle with the horizontal is
/// theta = atan2(sign(omega) x_c, -y_c), in degrees (positive when the bed
/// is carried up the rising wall). NaN for an empty slice.
pub fn angle_deg(p: &Particles, length_m: f64, slices: usize, omega: f64) -> Vec<f64> {
    let mut m = vec![0.0; slices];
    let mut mx = vec![0.0; slices];
    let mut my = vec![0.0; slices];
    for i in 0..p.len() {
        let k = slice_of(p.pos[i][2], length_m, slices);
        let w = 1.0 / p.inv_mass[i];
        m[k] += w;
        mx[k] += w * p.pos[i][0];
        my[k] += w * p.pos[i][1];
    }
    let s = if omega < 0.0 { -1.0 } else { 1.0 };
    (0..slices)
        .map(|k| {
            if m[k] > 0.0 {
                (s * mx[k]).atan2(-my[k]).to_degrees()
            } else {
                f64::NAN
            }
        })
        .collect()
}

/// Radial segregation over `rings` equal-area rings about the drum axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Radial {
    /// Outer radius of each ring, m.
    pub r_outer_m: Vec<f64>,
    /// Tracer volume fraction in each ring (NaN when empty).
    pub c: Vec<f64>,
    /// q: the projection of the measured ring concentrations on those of a
    /// perfectly radially segregated bed (the tracer packed into the
    /// innermost rings), both taken about the mean:
    ///
    ///   q = sum_k V_k (c_k - c) (c*_k - c) / sum_k V_k (c*_k - c)^2,
    ///
    /// 1 for a perfect core of tracer, about 0 when mixed, negative when
    /// the tracer gathers at the periphery.
    pub q: f64,
}

/// Radial segregation of the tracer (species 0).
pub fn radial(p: &Particles, radius_m: f64, rings: usize) -> Radial {
    let mut vol = vec![0.0; rings];
    let mut tr = vec![0.0; rings];
    for i in 0..p.len() {
        let x = p.pos[i];
        let rho2 = (x[0] * x[0] + x[1] * x[1]) / (radius_m * radius_m);
        let k = ((rho2 * rings as f64).floor().max(0.0) as usize).min(rings - 1);
        let v = volume(p.radius[i]);
        vol[k] += v;
        if p.species[i] == 0 {
            tr[k] += v;
        }
    }
    let total: f64 = vol.iter().sum();
    let tracer: f64 = tr.iter().sum();
    let mean = if total > 0.0 {
        tracer / total
    } else {
        f64::NAN
    };
    let mut left = tracer;
    let mut num = 0.0;
    let mut den = 0.0;
    let mut c = vec![f64::NAN; rings];
    for k in 0..rings {
        if vol[k] <= 0.0 {
            continue;
        }
        c[k] = tr[k] / vol[k];
        let take = left.min(vol[k]);
        left -= take;
        let cs = take / vol[k];
        num += vol[k] * (c[k] - mean) * (cs - mean);
        den += vol[k] * (cs - mean) * (cs - mean);
    }
    Radial {
        r_outer_m: (1..=rings)
            .map(|k| radius_m * (k as f64 / rings as f64).sqrt())
            .collect(),
        c,
        q: if den > 0.0 { num / den } else { f64::NAN },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_perfect_core_has_q_one_and_the_inverse_q_negative() {
        let mut core = Particles::default();
        let mut rim = Particles::default();
        for k in 0..200 {
            let rho = 0.001 + 0.028 * (k as f64 / 200.0).sqrt();
            let a = k as f64 * 2.4;
            let x = [rho * a.cos(), rho * a.sin(), 0.01];
            core.push(x, 0.001, 1e-5, (k >= 100) as u8);
            rim.push(x, 0.001, 1e-5, (k < 100) as u8);
        }
        assert!((radial(&core, 0.03, 8).q - 1.0).abs() < 0.05);
        assert!(radial(&rim, 0.03, 8).q < -0.5);
    }

    #[test]
    fn the_angle_of_a_tilted_half_disc_is_its_tilt() {
        // Particles filling the half disc below a line through the axis tilted by 30 degrees.
        let mut p = Particles::default();
        let t = 30f64.to_radians();
        for ix in -40..=40 {
            for iy in -40..=40 {
                let (x, y) = (ix as f64 * 7e-4, iy as f64 * 7e-4);
                if x * x + y * y < 0.028f64.powi(2) && y < x * t.tan() {
                    p.push([x, y, 0.01], 3e-4, 1e-6, 0);
                }
            }
        }
        let a = angle_deg(&p, 0.02, 1, 1.0)[0];
        assert!((a - 30.0).abs() < 0.5, "{a}");
    }
}
