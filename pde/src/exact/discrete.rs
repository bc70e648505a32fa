//! The exact solution of the *semi-discrete* constant-D system (the
//! finite-volume scheme integrated exactly in time), used to measure the
//! time error of a scheme separately from the space error.
//!
//! With zero-flux end caps the 3-point FV Laplacian has the DCT-II
//! eigenvectors `v_k(i) = cos(k pi (i + 1/2) / N)` and eigenvalues
//! `-(4 D / h^2) sin^2(k pi / (2N))`, so
//! `C(t) = sum_k exp(lambda_k t) <v_k, C(0)> / <v_k, v_k> v_k` (O(N^2)).

use std::f64::consts::PI;

/// `C(t)` of `dC/dt = A C` for the FV Laplacian on `n = c0.len()` cells of width `h_m`.
pub fn semi_discrete(c0: &[f64], h_m: f64, d_m2_s: f64, t: f64) -> Vec<f64> {
    let n = c0.len();
    let nf = n as f64;
    let mut out = vec![0.0; n];
    for k in 0..n {
        let kf = k as f64;
        let lam = -4.0 * d_m2_s / (h_m * h_m) * (kf * PI / (2.0 * nf)).sin().powi(2);
        let decay = (lam * t).exp();
        if k > 0 && decay < 1e-300 {
            continue;
        }
        let mut proj = 0.0;
        for (i, &c) in c0.iter().enumerate() {
            proj += c * (kf * PI * (i as f64 + 0.5) / nf).cos();
        }
        let norm = if k == 0 { nf } else { 0.5 * nf };
        let a = decay * proj / norm;
        for (i, o) in out.iter_mut().enumerate() {
            *o += a * (kf * PI * (i as f64 + 0.5) / nf).cos();
        }
    }
    out
}
