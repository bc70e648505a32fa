//! The Thomas algorithm: O(N) LU factorisation and solve of a tridiagonal
//! system, with its workspace allocated once.

/// A factorised tridiagonal matrix `M` with rows `lo[i] x[i-1] + di[i] x[i] +
/// up[i] x[i+1]`. Factorisation without pivoting is stable for the
/// diagonally dominant stage matrices `I - a dt J` of a monotone scheme.
#[derive(Debug, Clone)]
pub struct Tridiagonal {
    lo: Vec<f64>,
    /// `1 / pivot_i`.
    inv_pivot: Vec<f64>,
    /// `up[i] / pivot_i`.
    upper: Vec<f64>,
}

impl Tridiagonal {
    /// Workspace for `n` unknowns.
    pub fn new(n: usize) -> Self {
        Tridiagonal {
            lo: vec![0.0; n],
            inv_pivot: vec![0.0; n],
            upper: vec![0.0; n],
        }
    }

    #[allow(clippy::needless_range_loop)]
    /// Factorises `I - s J` for a Jacobian given by its three diagonals.
    /// Returns false when a pivot is zero or not finite.
    pub fn factor_shifted(&mut self, s: f64, jl: &[f64], jd: &[f64], ju: &[f64]) -> bool {
        let n = self.lo.len();
        let mut prev_upper = 0.0;
        for i in 0..n {
            let l = -s * jl[i];
            let d = 1.0 - s * jd[i];
            let u = -s * ju[i];
            let piv = d - l * prev_upper;
            if piv == 0.0 || !piv.is_finite() {
                return false;
            }
            let ip = 1.0 / piv;
            self.lo[i] = l;
            self.inv_pivot[i] = ip;
            self.upper[i] = u * ip;
            prev_upper = self.upper[i];
        }
        true
    }

    #[allow(clippy::needless_range_loop)]
    /// Solves `M x = b` in place (`x` holds `b` on entry).
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let n = x.len();
        let mut prev = 0.0;
        for i in 0..n {
            let y = (x[i] - self.lo[i] * prev) * self.inv_pivot[i];
            x[i] = y;
            prev = y;
        }
        for i in (0..n.saturating_sub(1)).rev() {
            x[i] -= self.upper[i] * x[i + 1];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_random_system() {
        let n = 7;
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
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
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
            assert!((b[i] - x_true[i]).abs() < 1e-13);
        }
    }
}
