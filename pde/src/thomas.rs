//! Tridiagonal solves in O(N): a twisted (two-sided, "burn at both ends")
//! Thomas factorisation, with its workspace allocated once.
//!
//! Plain Thomas elimination is one chain of dependent multiply-adds, so its
//! speed is set by floating-point latency. The twisted form eliminates from
//! the top and from the bottom at once and meets in the middle: two
//! independent chains of half the length, which the processor overlaps.
#![allow(clippy::needless_range_loop)] // index loops over several arrays read clearer in numerical kernels

/// A factorised tridiagonal matrix `M` with rows `lo[i] x[i-1] + di[i] x[i] +
/// up[i] x[i+1]`. Factorisation without pivoting is stable for the
/// diagonally dominant stage matrices `I - a dt J` of a monotone scheme.
#[derive(Debug, Clone)]
pub struct Tridiagonal {
    n: usize,
    /// The meeting row.
    m: usize,
    /// Original sub- and super-diagonal (needed for the right-hand side).
    lo: Vec<f64>,
    up: Vec<f64>,
    /// `1 / pivot_i` (top pivots above m, bottom pivots below m, the twisted pivot at m).
    inv_pivot: Vec<f64>,
    /// Top half: `up[i] / pivot_i`; bottom half: `lo[i] / pivot_i`.
    ratio: Vec<f64>,
    /// Top half: `lo[i] / pivot_i`; bottom half: `up[i] / pivot_i` (the
    /// forward sweeps' coupling, pre-scaled so each step of the dependent
    /// chain is a single multiply-add).
    fwd: Vec<f64>,
}

/// `c - a b`, fused where the processor has FMA (one rounding, and one
/// latency on the dependent chain of a sweep).
#[inline(always)]
fn fms(a: f64, b: f64, c: f64) -> f64 {
    if cfg!(target_feature = "fma") {
        (-a).mul_add(b, c)
    } else {
        c - a * b
    }
}

impl Tridiagonal {
    /// Workspace for `n` unknowns.
    pub fn new(n: usize) -> Self {
        Tridiagonal {
            n,
            m: n / 2,
            lo: vec![0.0; n],
            up: vec![0.0; n],
            inv_pivot: vec![0.0; n],
            ratio: vec![0.0; n],
            fwd: vec![0.0; n],
        }
    }

    /// Factorises `I - s J` for a Jacobian given by its three diagonals.
    /// Returns false when a pivot is zero or not finite.
    pub fn factor_shifted(&mut self, s: f64, jl: &[f64], jd: &[f64], ju: &[f64]) -> bool {
        let (n, m) = (self.n, self.m);
        for i in 0..n {
            self.lo[i] = -s * jl[i];
            self.up[i] = -s * ju[i];
        }
        let ok = |p: f64| p != 0.0 && p.is_finite();
        // top rows 0..m and bottom rows n-1..m+1, interleaved: the two
        // division chains overlap
        let top = m;
        let bottom = n - 1 - m;
        let common = top.min(bottom);
        let mut prev = 0.0;
        let mut next = 0.0;
        for k in 0..common {
            let (i, j) = (k, n - 1 - k);
            let pa = (1.0 - s * jd[i]) - self.lo[i] * prev;
            let pb = (1.0 - s * jd[j]) - self.up[j] * next;
            if !ok(pa) || !ok(pb) {
                return false;
            }
            let (ia, ib) = (1.0 / pa, 1.0 / pb);
            self.inv_pivot[i] = ia;
            self.inv_pivot[j] = ib;
            self.ratio[i] = self.up[i] * ia;
            self.fwd[i] = self.lo[i] * ia;
            self.ratio[j] = self.lo[j] * ib;
            self.fwd[j] = self.up[j] * ib;
            prev = self.ratio[i];
            next = self.ratio[j];
        }
        for i in common..top {
            let piv = (1.0 - s * jd[i]) - self.lo[i] * prev;
            if !ok(piv) {
                return false;
            }
            self.inv_pivot[i] = 1.0 / piv;
            self.ratio[i] = self.up[i] * self.inv_pivot[i];
            self.fwd[i] = self.lo[i] * self.inv_pivot[i];
            prev = self.ratio[i];
        }
        for k in common..bottom {
            let j = n - 1 - k;
            let piv = (1.0 - s * jd[j]) - self.up[j] * next;
            if !ok(piv) {
                return false;
            }
            self.inv_pivot[j] = 1.0 / piv;
            self.ratio[j] = self.lo[j] * self.inv_pivot[j];
            self.fwd[j] = self.up[j] * self.inv_pivot[j];
            next = self.ratio[j];
        }
        let top_ratio = prev;
        let piv = (1.0 - s * jd[m]) - self.lo[m] * top_ratio - self.up[m] * next;
        if !ok(piv) {
            return false;
        }
        self.inv_pivot[m] = 1.0 / piv;
        true
    }

    /// Solves `M x = b` in place (`x` holds `b` on entry).
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let (n, m) = (self.n, self.m);
        let x = &mut x[..n];
        let (lo, up, ip, r, fw) = (
            &self.lo[..n],
            &self.up[..n],
            &self.inv_pivot[..n],
            &self.ratio[..n],
            &self.fwd[..n],
        );
        // Forward from the top (rows 0..m) and from the bottom (n-1..m+1),
        // interleaved: y_i = b_i / p_i - (l_i / p_i) y_{i-1}.
        let top = m;
        let bottom = n - 1 - m;
        let mut y_prev = 0.0;
        let mut z_next = 0.0;
        let common = top.min(bottom);
        for k in 0..common {
            let i = k;
            let j = n - 1 - k;
            let y = fms(fw[i], y_prev, x[i] * ip[i]);
            let z = fms(fw[j], z_next, x[j] * ip[j]);
            x[i] = y;
            x[j] = z;
            y_prev = y;
            z_next = z;
        }
        for i in common..top {
            let y = fms(fw[i], y_prev, x[i] * ip[i]);
            x[i] = y;
            y_prev = y;
        }
        for k in common..bottom {
            let j = n - 1 - k;
            let z = fms(fw[j], z_next, x[j] * ip[j]);
            x[j] = z;
            z_next = z;
        }
        // The meeting row.
        let ym = if m > 0 { x[m - 1] } else { 0.0 };
        let zm = if m + 1 < n { x[m + 1] } else { 0.0 };
        let xm = (x[m] - lo[m] * ym - up[m] * zm) * ip[m];
        x[m] = xm;
        // Back substitution outwards from the middle, interleaved.
        let mut xa = xm;
        let mut xb = xm;
        for k in 0..common {
            let i = m - 1 - k;
            let j = m + 1 + k;
            xa = fms(r[i], xa, x[i]);
            xb = fms(r[j], xb, x[j]);
            x[i] = xa;
            x[j] = xb;
        }
        for k in common..top {
            let i = m - 1 - k;
            xa = fms(r[i], xa, x[i]);
            x[i] = xa;
        }
        for k in common..bottom {
            let j = m + 1 + k;
            xb = fms(r[j], xb, x[j]);
            x[j] = xb;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_random_systems_of_every_small_size() {
        for n in 1..=9 {
            let jl: Vec<f64> = (0..n)
                .map(|i| if i == 0 { 0.0 } else { 0.3 + 0.1 * i as f64 })
                .collect();
            let ju: Vec<f64> = (0..n)
                .map(|i| {
                    if i == n - 1 {
                        0.0
                    } else {
                        0.2 + 0.05 * i as f64
                    }
                })
                .collect();
            let jd: Vec<f64> = (0..n).map(|i| -(jl[i] + ju[i]) - 0.1).collect();
            let s = 2.5;
            let mut t = Tridiagonal::new(n);
            assert!(t.factor_shifted(s, &jl, &jd, &ju));
            let x_true: Vec<f64> = (0..n).map(|i| (i as f64 + 0.3).sin()).collect();
            let mut b = vec![0.0; n];
            for i in 0..n {
                b[i] = (1.0 - s * jd[i]) * x_true[i];
                if i > 0 {
                    b[i] -= s * jl[i] * x_true[i - 1];
                }
                if i + 1 < n {
                    b[i] -= s * ju[i] * x_true[i + 1];
                }
            }
            t.solve_in_place(&mut b);
            for i in 0..n {
                assert!((b[i] - x_true[i]).abs() < 1e-13, "n {n} i {i}");
            }
        }
    }
}
