//! Exact solutions of the constant-D problem with a step initial state.
//!
//! `C(z, 0) = 1` for `z < z0`, 0 for `z > z0`, zero flux at `z = +-L/2`
//! (the paper takes `z0 = 0`). Three representations, each with a rigorous
//! truncation bound, and slice averages of each:
//!
//! - [`series`]: the Fourier (cosine) series, Eq. (Axial:eq_profile) of the
//!   paper for `z0 = 0`; few terms at large `t`.
//! - [`images`]: the method of images, exact on the finite domain; few terms
//!   at small `t`.
//! - [`erf`]: the infinite-cylinder erf solution (exact only while the end
//!   caps are not felt).
//! - [`norm`]: `||A(t)||^2` of Eq. (sigma), its closed forms, and the
//!   short-time form of Eq. (short_t), which holds for the squared norm.
//!
//! [`StepSolution`] picks the cheaper of series and images for every `t`.

pub mod discrete;
pub mod erf;
pub mod images;
pub mod norm;
pub mod series;

use crate::error::{check_range, PdeError, Result};

/// The exact solution of the step problem with constant `D` (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSolution {
    /// Cylinder length L in m.
    pub length_m: f64,
    /// Diffusion coefficient D in m^2/s.
    pub d_m2_s: f64,
    /// Interface position z0 in m, `-L/2 <= z0 <= L/2`.
    pub interface_m: f64,
}

/// Which representation [`StepSolution`] used, and how many terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Representation {
    /// `t = 0`: the step itself.
    Initial,
    /// The Fourier series with this many terms.
    Series(usize),
    /// The image sum over `m = -M..=M`: this `M`.
    Images(usize),
}

impl Representation {
    /// Number of terms evaluated (images: erf pairs).
    pub fn terms(self) -> usize {
        match self {
            Representation::Initial => 0,
            Representation::Series(k) => k,
            Representation::Images(m) => 2 * m + 1,
        }
    }
}

impl StepSolution {
    /// Builds and checks the problem (`L > 0`, `D > 0`, `z0` inside).
    pub fn new(length_m: f64, d_m2_s: f64, interface_m: f64) -> Result<Self> {
        check_range(
            "length_cm",
            length_m,
            f64::MIN_POSITIVE,
            f64::MAX,
            "finite and > 0",
        )?;
        check_range(
            "d_cm2_s",
            d_m2_s,
            f64::MIN_POSITIVE,
            f64::MAX,
            "finite and > 0",
        )?;
        check_range(
            "interface_cm",
            interface_m,
            -0.5 * length_m,
            0.5 * length_m,
            "-L/2 <= z0 <= L/2",
        )?;
        Ok(StepSolution {
            length_m,
            d_m2_s,
            interface_m,
        })
    }

    /// The paper's problem: interface at the middle.
    pub fn paper(length_m: f64, d_m2_s: f64) -> Result<Self> {
        Self::new(length_m, d_m2_s, 0.0)
    }

    /// The cheaper representation reaching absolute accuracy `tol` at `t`
    /// (for slice averages over width `width_m`; 0 for point values).
    pub fn choose(&self, t: f64, tol: f64, width_m: f64) -> Representation {
        if t <= 0.0 {
            return Representation::Initial;
        }
        let k = series::terms_for(self, t, tol, width_m);
        let m = images::terms_for(self, t, tol);
        // An image costs two erf evaluations, a series term one cosine and
        // one exponential: compare evaluations.
        if k <= 2 * (2 * m + 1) {
            Representation::Series(k)
        } else {
            Representation::Images(m)
        }
    }

    /// `C(z, t)` to absolute accuracy `tol` (down to about 1e-15).
    pub fn point(&self, z: f64, t: f64, tol: f64) -> f64 {
        match self.choose(t, tol, 0.0) {
            Representation::Initial => initial_point(self, z),
            Representation::Series(k) => series::point(self, z, t, k),
            Representation::Images(m) => images::point(self, z, t, m),
        }
    }

    /// The average of `C(., t)` over `[a, b]` to absolute accuracy `tol`.
    pub fn average(&self, a: f64, b: f64, t: f64, tol: f64) -> f64 {
        match self.choose(t, tol, b - a) {
            Representation::Initial => {
                let z0 = self.interface_m;
                ((z0 - a) / (b - a)).clamp(0.0, 1.0)
            }
            Representation::Series(k) => series::average(self, a, b, t, k),
            Representation::Images(m) => images::average(self, a, b, t, m),
        }
    }

    /// `C(z, t)` and `dC/dD` (m^-2 s), to accuracy `tol`, for fits.
    pub fn point_dd(&self, z: f64, t: f64, tol: f64) -> (f64, f64) {
        match self.choose(t, tol, 0.0) {
            Representation::Initial => (initial_point(self, z), 0.0),
            Representation::Series(k) => series::point_dd(self, z, t, k),
            Representation::Images(m) => images::point_dd(self, z, t, m),
        }
    }

    /// The average of `C(., t)` over `[a, b]` and its derivative in D.
    pub fn average_dd(&self, a: f64, b: f64, t: f64, tol: f64) -> (f64, f64) {
        match self.choose(t, tol, b - a) {
            Representation::Initial => (self.average(a, b, 0.0, tol), 0.0),
            Representation::Series(k) => series::average_dd(self, a, b, t, k),
            Representation::Images(m) => images::average_dd(self, a, b, t, m),
        }
    }

    /// Slice averages and their derivatives in D, writing `(value, d/dD)`
    /// per slice into `out` (the representation is chosen once for all slices).
    pub fn slice_averages_dd(&self, t: f64, tol: f64, out: &mut [(f64, f64)]) {
        self.slices_dd(t, tol, true, out);
    }

    /// Values at the slice centres and their derivatives in D (see
    /// [`StepSolution::slice_averages_dd`]).
    pub fn slice_centres_dd(&self, t: f64, tol: f64, out: &mut [(f64, f64)]) {
        self.slices_dd(t, tol, false, out);
    }

    fn slices_dd(&self, t: f64, tol: f64, averaged: bool, out: &mut [(f64, f64)]) {
        let slices = out.len();
        let w = self.length_m / slices as f64;
        let z0 = -0.5 * self.length_m;
        let width = if averaged { w } else { 0.0 };
        let rep = self.choose(t, tol, width);
        if let Representation::Series(n) = rep {
            series::many_dd(self, t, n, slices, width, out);
            return;
        }
        for (k, o) in out.iter_mut().enumerate() {
            let (a, b) = (z0 + k as f64 * w, z0 + (k + 1) as f64 * w);
            let z = 0.5 * (a + b);
            *o = match (rep, averaged) {
                (Representation::Initial, true) => (self.average(a, b, 0.0, tol), 0.0),
                (Representation::Initial, false) => (initial_point(self, z), 0.0),
                (Representation::Images(m), true) => images::average_dd(self, a, b, t, m),
                (Representation::Images(m), false) => images::point_dd(self, z, t, m),
                (Representation::Series(_), _) => unreachable!("handled above"),
            };
        }
    }

    /// Averages over `slices` equal slices of the cylinder (what a DEM slice
    /// measures), to absolute accuracy `tol`.
    pub fn slice_averages(&self, slices: usize, t: f64, tol: f64) -> Result<Vec<f64>> {
        let max = crate::grid::MAX_CELLS;
        if slices == 0 || slices > max {
            return Err(PdeError::invalid(
                "slices",
                slices,
                &format!("an integer 1 <= slices <= {max}"),
            ));
        }
        let w = self.length_m / slices as f64;
        let z0 = -0.5 * self.length_m;
        Ok((0..slices)
            .map(|k| self.average(z0 + k as f64 * w, z0 + (k + 1) as f64 * w, t, tol))
            .collect())
    }
}

fn initial_point(s: &StepSolution, z: f64) -> f64 {
    if z < s.interface_m {
        1.0
    } else if z > s.interface_m {
        0.0
    } else {
        0.5
    }
}

/// `G(u) = u erf(u) + exp(-u^2)/sqrt(pi)`, an antiderivative of erf, split as
/// `|u| + H(|u|)` with `H(v) = exp(-v^2)/sqrt(pi) - v erfc(v) >= 0`.
fn g_split(u: f64) -> (f64, f64) {
    let v = u.abs();
    (
        v,
        (-v * v).exp() / std::f64::consts::PI.sqrt() - v * libm::erfc(v),
    )
}

/// The mean of `f` over `[a, b]` by 6-point Gauss-Legendre.
fn gauss_legendre6(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    const X: [f64; 3] = [
        0.238_619_186_083_196_9,
        0.661_209_386_466_264_5,
        0.932_469_514_203_152,
    ];
    const W: [f64; 3] = [
        0.467_913_934_572_691,
        0.360_761_573_048_138_6,
        0.171_324_492_379_170_3,
    ];
    let (m, r) = (0.5 * (a + b), 0.5 * (b - a));
    0.5 * (0..3)
        .map(|k| W[k] * (f(m - r * X[k]) + f(m + r * X[k])))
        .sum::<f64>()
}

/// `d/ds` of [`erf_average`]: `(exp(-ub^2) - exp(-ua^2)) / (sqrt(pi) w)`
/// (since `d/ds [s G((x - c)/s)] = exp(-u^2)/sqrt(pi)`), or the Gauss-Legendre
/// average of `d/ds erf((x - c)/s)` for narrow intervals.
pub(crate) fn erf_average_ds(a: f64, b: f64, c: f64, s: f64) -> f64 {
    let w = b - a;
    let sp = std::f64::consts::PI.sqrt();
    let dpoint = |x: f64| {
        let u = (x - c) / s;
        -2.0 / sp * (-u * u).exp() * u / s
    };
    if w <= 0.0 {
        return dpoint(a);
    }
    if w < 0.5 * s {
        return gauss_legendre6(a, b, dpoint);
    }
    let (ua, ub) = ((a - c) / s, (b - c) / s);
    ((-ub * ub).exp() - (-ua * ua).exp()) / (sp * w)
}

/// Average of `erf((x - c) / s)` over `x` in `[a, b]`, accurate to round-off
/// for any ratio of `b - a` to `s`.
pub(crate) fn erf_average(a: f64, b: f64, c: f64, s: f64) -> f64 {
    let w = b - a;
    if w <= 0.0 {
        return libm::erf((a - c) / s);
    }
    if w < 0.5 * s {
        // erf is entire with derivatives O(1/s^k), so the 6-point rule is
        // exact far below round-off for w < s/2
        return gauss_legendre6(a, b, |x| libm::erf((x - c) / s));
    }
    let (pa, ha) = g_split((a - c) / s);
    let (pb, hb) = g_split((b - c) / s);
    // sign-aware |u| difference: G is even, so G(b) - G(a) = (|ub| - |ua|) + (H(|ub|) - H(|ua|))
    s * ((pb - pa) + (hb - ha)) / w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_images_agree_everywhere() {
        for &z0 in &[0.0, 0.013, -0.03] {
            let s = StepSolution::new(0.07, 2.2e-6, z0).unwrap();
            for &t in &[1e-3, 0.1, 1.0, 10.0, 50.0, 300.0, 3000.0] {
                let k = series::terms_for(&s, t, 1e-15, 0.0).max(1);
                let m = images::terms_for(&s, t, 1e-15).max(1);
                for i in 0..=40 {
                    let z = -0.035 + 0.07 * i as f64 / 40.0;
                    let a = series::point(&s, z, t, k.min(200_000));
                    let b = images::point(&s, z, t, m);
                    if k < 200_000 {
                        assert!((a - b).abs() < 5e-14, "z0 {z0} t {t} z {z}: {a} vs {b}");
                    }
                    let p = s.point(z, t, 1e-14);
                    assert!((p - b).abs() < 5e-14);
                }
            }
        }
    }

    #[test]
    fn a_handful_of_terms_for_every_t() {
        let s = StepSolution::paper(0.07, 2.2e-6).unwrap();
        for e in -12..=8 {
            let t = 10f64.powi(e);
            let r = s.choose(t, 1e-14, 0.0);
            assert!(r.terms() <= 9, "t = {t}: {r:?}");
        }
    }

    #[test]
    fn averages_match_quadrature_of_points() {
        let s = StepSolution::new(0.07, 2.2e-6, 0.004).unwrap();
        for &t in &[0.01, 1.0, 50.0, 2000.0] {
            for &(a, b) in &[
                (-0.035, -0.03),
                (-0.002, 0.006),
                (0.0039, 0.0041),
                (0.03, 0.035),
            ] {
                let n = 4000;
                let h = (b - a) / n as f64;
                // composite Simpson
                let mut acc = s.point(a, t, 1e-15) + s.point(b, t, 1e-15);
                for i in 1..n {
                    acc += if i % 2 == 1 { 4.0 } else { 2.0 } * s.point(a + i as f64 * h, t, 1e-15);
                }
                let q = acc * h / 3.0 / (b - a);
                let avg = s.average(a, b, t, 1e-15);
                assert!((avg - q).abs() < 1e-10, "t {t} [{a},{b}]: {avg} vs {q}");
            }
        }
    }

    #[test]
    fn derivatives_in_d_match_finite_differences() {
        let d = 2.2e-6;
        let (s0, sp, sm) = (
            StepSolution::new(0.07, d, 0.004).unwrap(),
            StepSolution::new(0.07, d * (1.0 + 1e-6), 0.004).unwrap(),
            StepSolution::new(0.07, d * (1.0 - 1e-6), 0.004).unwrap(),
        );
        for &t in &[0.01, 0.7, 20.0, 300.0] {
            for &(a, b) in &[(-0.03, -0.025), (0.0, 0.005), (0.0039, 0.0041)] {
                let (_, dd) = s0.average_dd(a, b, t, 1e-15);
                let fd = (sp.average(a, b, t, 1e-15) - sm.average(a, b, t, 1e-15)) / (2e-6 * d);
                assert!(
                    (dd - fd).abs() <= 1e-5 * fd.abs() + 1e-3,
                    "t {t} [{a},{b}]: {dd} vs {fd}"
                );
                let (_, pd) = s0.point_dd(a, t, 1e-15);
                let fp = (sp.point(a, t, 1e-15) - sm.point(a, t, 1e-15)) / (2e-6 * d);
                assert!(
                    (pd - fp).abs() <= 1e-5 * fp.abs() + 1e-3,
                    "t {t} z {a}: {pd} vs {fp}"
                );
            }
        }
    }

    #[test]
    fn the_fast_series_path_matches_the_plain_one() {
        let s = StepSolution::new(0.07, 2.2e-6, 0.0).unwrap();
        for &t in &[5.0, 50.0, 500.0] {
            for width in [0.0, 0.07 / 22.0] {
                let mut fast = vec![(0.0, 0.0); 22];
                if width > 0.0 {
                    s.slice_averages_dd(t, 1e-13, &mut fast);
                } else {
                    s.slice_centres_dd(t, 1e-13, &mut fast);
                }
                for (j, &(c, dc)) in fast.iter().enumerate() {
                    let z = -0.035 + (j as f64 + 0.5) * 0.07 / 22.0;
                    let (c0, d0) = if width > 0.0 {
                        s.average_dd(z - 0.5 * width, z + 0.5 * width, t, 1e-13)
                    } else {
                        s.point_dd(z, t, 1e-13)
                    };
                    assert!(
                        (c - c0).abs() < 1e-12 && (dc - d0).abs() < 1e-6 * (1.0 + d0.abs()),
                        "t {t} j {j}"
                    );
                }
            }
        }
    }

    #[test]
    fn slice_averages_conserve_the_amount() {
        let s = StepSolution::new(0.07, 2.2e-6, 0.01).unwrap();
        for &t in &[0.0, 0.5, 10.0, 50.0, 1e5] {
            let v = s.slice_averages(22, t, 1e-15).unwrap();
            let amount: f64 = v.iter().sum::<f64>() * 0.07 / 22.0;
            assert!((amount - 0.045).abs() < 1e-14, "t {t}: {amount}");
        }
    }
}
