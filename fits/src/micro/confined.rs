//! D_m of a group of particles between the two end caps, Eq. (micro_confined).
//!
//! The paper's D_m is the slope of the group variance, `<z^2> - <z>^2 =
//! 2 D_m t + c`, which holds while the group does not feel the end caps. A
//! group that starts in the end slice, or any group once `sqrt(2 D t)`
//! reaches the cap, spreads more slowly because the caps reflect it, and a
//! straight line through its variance gives a D_m that is too small (a
//! factor of about 3 in the end slices of the paper's drum over 50 s,
//! where the label-only control has one D everywhere). Here the group's
//! variance is that of free diffusion with reflecting caps, started from
//! the particles' own positions; D_m is its one parameter (with the
//! paper's offset c):
//!
//! ```text
//! p(x, t | x0) = 1/l + (2/l) sum_n cos(k_n x0) cos(k_n x) exp(-D k_n^2 t),   k_n = n pi / l,
//! m1(t) = l/2   + (2/l) sum_n A_n ((-1)^n - 1) / k_n^2 exp(-D k_n^2 t),
//! m2(t) = l^2/3 + 4     sum_n A_n (-1)^n / k_n^2 exp(-D k_n^2 t),      A_n = mean_i cos(k_n x_i(0)),
//! Var(t) = m2 - m1^2,
//! ```
//!
//! with `x` the centre's distance from the left cap less the group's mean
//! radius, on `0 <= x <= l = L - 2 r`. While `sigma = sqrt(2 D t) < l/8`
//! only the nearest image at each cap matters (the next ones are
//! `exp(-l^2 / (2 sigma^2)) < e^-32` down): then the folded normal's
//! moments, per particle within `9 sigma` of a cap, replace the series,
//! which would need many modes. With the caps far away both reduce to
//! `Var(t) = Var(0) + 2 D t`, the paper's line.

/// Terms of the cosine series (enough where it is used, sigma >= l/8:
/// `exp(-D k_32^2 t) < e^-79`).
const MODES: usize = 32;
/// Beyond this many sigma from a cap a particle does not feel it.
const REACH: f64 = 9.0;

/// One group of particles: its start positions on `[0, l]`.
pub(crate) struct Group {
    /// Start positions from the left cap (less the mean radius), sorted.
    x0: Vec<f64>,
    /// The length the centres can move on.
    l: f64,
    mean0: f64,
    var0: f64,
    /// `A_n`, n = 1..=MODES.
    a: [f64; MODES],
}

impl Group {
    /// A group starting at `x0` (any order) on `[0, l]`.
    pub(crate) fn new(mut x0: Vec<f64>, l: f64) -> Self {
        x0.sort_by(f64::total_cmp);
        let n = x0.len() as f64;
        let mean0 = x0.iter().sum::<f64>() / n;
        let var0 = x0.iter().map(|x| (x - mean0).powi(2)).sum::<f64>() / n;
        let mut a = [0.0; MODES];
        for (k, ak) in a.iter_mut().enumerate() {
            let kn = (k + 1) as f64 * std::f64::consts::PI / l;
            *ak = x0.iter().map(|x| (kn * x).cos()).sum::<f64>() / n;
        }
        Group {
            x0,
            l,
            mean0,
            var0,
            a,
        }
    }

    /// The expected group mean and variance at time `t` for diffusivity `d`.
    pub(crate) fn moments(&self, d: f64, t: f64) -> (f64, f64) {
        if t <= 0.0 || d <= 0.0 {
            return (self.mean0, self.var0);
        }
        let sigma = (2.0 * d * t).sqrt();
        if sigma < self.l / 8.0 {
            self.moments_images(sigma)
        } else {
            self.moments_series(d, t)
        }
    }

    /// The cosine series (exact to e^-79 for sigma >= l/8).
    pub(crate) fn moments_series(&self, d: f64, t: f64) -> (f64, f64) {
        let l = self.l;
        let (mut m1, mut m2) = (0.5 * l, l * l / 3.0);
        for (k, ak) in self.a.iter().enumerate() {
            let n = k + 1;
            let kn = n as f64 * std::f64::consts::PI / l;
            let e = (-d * kn * kn * t).exp() * ak / (kn * kn);
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            m1 += 2.0 / l * e * (sign - 1.0);
            m2 += 4.0 * e * sign;
        }
        (m1, m2 - m1 * m1)
    }

    /// The nearest image at each cap: `X = |Y|` below 0, `2 l - Y` above l,
    /// `Y ~ N(x0, sigma^2)`.
    pub(crate) fn moments_images(&self, sigma: f64) -> (f64, f64) {
        let l = self.l;
        let n = self.x0.len() as f64;
        let near = REACH * sigma;
        let left = self.x0.partition_point(|&x| x < near);
        let right = self.x0.partition_point(|&x| x <= l - near);
        let (mut c1, mut c2) = (0.0, 0.0);
        let phi = |u: f64| (-0.5 * u * u).exp() / (2.0 * std::f64::consts::PI).sqrt();
        // Phi(-u) = erfc(u / sqrt 2) / 2
        let tail = |u: f64| 0.5 * libm::erfc(u / std::f64::consts::SQRT_2);
        let mut add = |x0: f64| {
            // the left cap: E[X] - E[Y] = -2 E[Y 1{Y<0}] = -2 (x0 Phi(-a) - sigma phi(a)), a = x0/sigma
            let a = x0 / sigma;
            c1 -= 2.0 * (x0 * tail(a) - sigma * phi(a));
            // the right cap: E[X] - E[Y] = 2 l P(Y>l) - 2 E[Y 1{Y>l}], b = (l - x0)/sigma
            let b = (l - x0) / sigma;
            let pb = tail(b);
            let eyb = x0 * pb + sigma * phi(b);
            c1 += 2.0 * l * pb - 2.0 * eyb;
            // E[X^2] - E[Y^2] = 4 l^2 P(Y>l) - 4 l E[Y 1{Y>l}] (the left fold keeps Y^2)
            c2 += 4.0 * l * l * pb - 4.0 * l * eyb;
        };
        for &x in &self.x0[..left] {
            add(x);
        }
        for &x in &self.x0[right.max(left)..] {
            add(x);
        }
        let (c1, c2) = (c1 / n, c2 / n);
        // m2 - m1^2 with m1 = mean0 + c1, m2 = mean(x0^2) + sigma^2 + c2
        let var = self.var0 + sigma * sigma + c2 - 2.0 * self.mean0 * c1 - c1 * c1;
        (self.mean0 + c1, var)
    }
}

/// The least-squares D of `var[j] = Var(t[j]; D) + c` (c free, the paper's
/// offset) and its standard error from the residual variance (as for a
/// straight line's slope), or None with fewer than 3 times.
pub(crate) fn fit_d(g: &Group, t: &[f64], var: &[f64]) -> Option<(f64, f64)> {
    let n = t.len();
    let t_max = t.iter().copied().fold(0.0, f64::max);
    let t_min = t
        .iter()
        .copied()
        .filter(|&x| x > 0.0)
        .fold(f64::INFINITY, f64::min);
    if n < 3 || var.len() != n || t_max <= 0.0 || !t_min.is_finite() {
        return None;
    }
    let mut f = vec![0.0; n];
    let ssr = |d: f64, f: &mut [f64]| {
        for (fj, &tj) in f.iter_mut().zip(t) {
            *fj = g.moments(d, tj).1;
        }
        let c = var.iter().zip(f.iter()).map(|(y, m)| y - m).sum::<f64>() / n as f64;
        var.iter()
            .zip(f.iter())
            .map(|(y, m)| (y - m - c).powi(2))
            .sum::<f64>()
    };
    // ln D from "does not move" to "mixed over the whole length by the first time"
    let l2 = g.l * g.l;
    let (lo, hi) = ((1e-12 * l2 / t_max).ln(), (10.0 * l2 / t_min).ln());
    // a coarse scan first: the sum of squares is flat where the group has
    // filled the drum, so bracket before the golden section
    let steps = 48;
    let grid: Vec<f64> = (0..=steps)
        .map(|k| lo + (hi - lo) * k as f64 / steps as f64)
        .collect();
    let s: Vec<f64> = grid.iter().map(|&x| ssr(x.exp(), &mut f)).collect();
    let best = (0..=steps).min_by(|&i, &j| s[i].total_cmp(&s[j]))?;
    let (mut a, mut b) = (grid[best.saturating_sub(1)], grid[(best + 1).min(steps)]);
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (b - r * (b - a), a + r * (b - a));
    let (mut s1, mut s2) = (ssr(x1.exp(), &mut f), ssr(x2.exp(), &mut f));
    for _ in 0..60 {
        if s1 <= s2 {
            b = x2;
            x2 = x1;
            s2 = s1;
            x1 = b - r * (b - a);
            s1 = ssr(x1.exp(), &mut f);
        } else {
            a = x1;
            x1 = x2;
            s1 = s2;
            x2 = a + r * (b - a);
            s2 = ssr(x2.exp(), &mut f);
        }
    }
    let d = (0.5 * (a + b)).exp();
    let s_min = ssr(d, &mut f);
    // dVar/dD by a central difference, centred over the times (c is free)
    let h = 1e-4 * d;
    let grad: Vec<f64> = t
        .iter()
        .map(|&tj| (g.moments(d + h, tj).1 - g.moments(d - h, tj).1) / (2.0 * h))
        .collect();
    let gm = grad.iter().sum::<f64>() / n as f64;
    let sgg: f64 = grad.iter().map(|x| (x - gm).powi(2)).sum();
    let se = if sgg > 0.0 {
        (s_min / (n as f64 - 2.0) / sgg).sqrt()
    } else {
        f64::NAN
    };
    Some((d, se))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spread_group(lo: f64, hi: f64, n: usize, l: f64) -> Group {
        Group::new(
            (0..n)
                .map(|i| lo + (hi - lo) * (i as f64 + 0.5) / n as f64)
                .collect(),
            l,
        )
    }

    #[test]
    fn series_and_images_agree_where_they_meet() {
        // both are exact at sigma = l/8 (to e^-79 and e^-32): the end slice,
        // a middle slice and a group spread over the whole length
        let l = 6.7;
        for (lo, hi) in [(0.0, 0.5), (3.0, 3.5), (0.0, l)] {
            let g = spread_group(lo, hi, 400, l);
            let sigma = l / 8.0;
            let d = 0.02;
            let t = sigma * sigma / (2.0 * d);
            let (m_s, v_s) = g.moments_series(d, t);
            let (m_i, v_i) = g.moments_images(sigma);
            assert!((m_s - m_i).abs() < 1e-10, "{lo}-{hi}: mean {m_s} vs {m_i}");
            assert!((v_s - v_i).abs() < 1e-10, "{lo}-{hi}: var {v_s} vs {v_i}");
        }
    }

    #[test]
    fn far_from_the_caps_the_variance_grows_as_the_papers_line() {
        let g = spread_group(3.0, 3.5, 400, 6.7);
        let (m0, v0) = g.moments(0.02, 0.0);
        let (m, v) = g.moments(0.02, 5.0);
        assert!((m - m0).abs() < 1e-12);
        assert!((v - v0 - 2.0 * 0.02 * 5.0).abs() < 1e-9, "{v} {v0}");
    }

    #[test]
    fn long_times_reach_the_uniform_variance() {
        // filled the drum: Var = l^2/12, mean l/2, from any start
        let l = 6.7;
        let g = spread_group(0.0, 0.5, 200, l);
        let (m, v) = g.moments(0.02, 1e5);
        assert!((m - 0.5 * l).abs() < 1e-9 && (v - l * l / 12.0).abs() < 1e-9);
        // and the variance grows monotonically on the way
        let mut last = 0.0;
        for k in 0..200 {
            let v = g.moments(0.02, 0.25 * k as f64).1;
            assert!(v >= last - 1e-12, "t = {}: {v} < {last}", 0.25 * k as f64);
            last = v;
        }
    }

    #[test]
    fn the_fit_returns_the_diffusivity_of_exact_moments() {
        let g = spread_group(0.0, 0.5, 300, 6.7);
        let t: Vec<f64> = (0..100).map(|k| 0.5 * k as f64).collect();
        let var: Vec<f64> = t.iter().map(|&x| g.moments(0.013, x).1 + 0.004).collect();
        let (d, _) = fit_d(&g, &t, &var).unwrap();
        assert!((d / 0.013 - 1.0).abs() < 1e-6, "{d}");
    }
}
