//! Face fluxes of the finite-volume discretisation and the semi-discrete
//! right-hand side.
//!
//! Cell `i` evolves by `dC_i/dt = f_i(C) = (F_{i-1/2} - F_{i+1/2}) / h`, with
//! the total flux `F = -D_f dC/dz + J` at interior faces and `F = 0` at both
//! end caps, so `sum_i f_i = 0` exactly: the amount `sum_i C_i h` changes only
//! by round-off. Every face flux is monotone (non-decreasing in the upwind
//! cell, non-increasing in the downwind one), which gives an M-matrix
//! Jacobian and, with an implicit Euler step, `0 <= C <= 1`.

use crate::grid::Grid;
use crate::model::{DiffusionModel, Drift, DriftScheme, FaceAverage, Model};

/// Bernoulli function `B(x) = x / (exp(x) - 1)` of the Scharfetter-Gummel flux.
pub fn bernoulli(x: f64) -> f64 {
    if x.abs() < 1e-8 {
        1.0 - 0.5 * x
    } else if x > 745.0 {
        0.0
    } else if x < -745.0 {
        -x
    } else {
        x / libm::expm1(x)
    }
}

/// `dB/dx`.
pub fn bernoulli_prime(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        -0.5 + x / 6.0
    } else if x > 700.0 {
        0.0
    } else if x < -700.0 {
        -1.0
    } else {
        let em1 = libm::expm1(x);
        (em1 - x * x.exp()) / (em1 * em1)
    }
}

/// A face flux and its derivatives with respect to the left and right cell.
#[derive(Debug, Clone, Copy, Default)]
pub struct FaceFlux {
    /// The flux F (m/s times concentration).
    pub f: f64,
    /// dF/dC_L.
    pub dl: f64,
    /// dF/dC_R.
    pub dr: f64,
}

/// The drift forms of [`Operator::face_flux`].
mod drift_form {
    pub const NONE: u8 = 0;
    pub const UPWIND: u8 = 1;
    pub const SCHARFETTER_GUMMEL: u8 = 2;
    pub const EXCHANGE: u8 = 3;
}

/// The discrete operator `f(C)` on one grid, with its face velocities
/// precomputed and its scratch space allocated once.
#[derive(Debug)]
pub struct Operator {
    grid: Grid,
    model: Model,
    /// Drift velocity at each face (N + 1 values; the end caps carry none):
    /// `v_full` times the growth factor set by [`Operator::set_growth`].
    v_face: Vec<f64>,
    /// The drift velocity at each face at its full amplitude.
    v_full: Vec<f64>,
    /// D(C_i) and dD/dC(C_i), per cell.
    d_cell: Vec<f64>,
    dp_cell: Vec<f64>,
    /// Face fluxes (N + 1), scratch of [`Operator::eval`] and of the Jacobian.
    flux_face: Vec<f64>,
    /// Derivatives of the face fluxes by the left and the right cell (N + 1),
    /// scratch of the Jacobian.
    dl_face: Vec<f64>,
    dr_face: Vec<f64>,
    kind: Kind,
    linear: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Constant D, no drift: the fast path.
    PureConstant(f64),
    General,
}

impl Operator {
    /// Builds the operator of `model` on `grid`.
    pub fn new(model: &Model, grid: Grid) -> Self {
        let n = grid.cells;
        let v_face: Vec<f64> = (0..=n)
            .map(|j| {
                if j == 0 || j == n {
                    0.0
                } else {
                    model.drift.velocity(grid.face(j))
                }
            })
            .collect();
        let kind = match (&model.drift, model.diffusion.is_constant()) {
            (Drift::None, true) => Kind::PureConstant(model.diffusion.d(0.5)),
            _ => Kind::General,
        };
        Operator {
            grid,
            model: model.clone(),
            v_full: v_face.clone(),
            v_face,
            d_cell: vec![0.0; n],
            dp_cell: vec![0.0; n],
            flux_face: vec![0.0; n + 1],
            dl_face: vec![0.0; n + 1],
            dr_face: vec![0.0; n + 1],
            kind,
            linear: model.is_linear(),
        }
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Scales the drift to `g` times its full amplitude (the factor
    /// `1 - exp(-t/tau)` of [`Drift::BuildingExchange`], frozen over an
    /// interval); 1 restores it.
    pub fn set_growth(&mut self, g: f64) {
        for (v, &w) in self.v_face.iter_mut().zip(&self.v_full) {
            *v = g * w;
        }
    }

    /// True when `f` is linear in C (its Jacobian is then constant).
    pub fn is_linear(&self) -> bool {
        self.linear
    }

    /// The flux through a face and its derivatives, from the cells on its
    /// left and right (C, D(C) and dD/dC of each) and the drift velocity
    /// `v` there, for the face average `HARMONIC` and the drift form `K` (a
    /// [`drift_form`] constant; the form is chosen once per Jacobian, not
    /// once per face).
    #[inline(always)]
    fn face_flux<const HARMONIC: bool, const K: u8>(
        [cl, cr]: [f64; 2],
        [dl_, dr_]: [f64; 2],
        [pl, pr]: [f64; 2],
        v: f64,
        h: f64,
    ) -> FaceFlux {
        let (df, ddl, ddr) = match HARMONIC {
            false => (0.5 * (dl_ + dr_), 0.5 * pl, 0.5 * pr),
            true => {
                let s = dl_ + dr_;
                if s <= 0.0 {
                    (0.0, 0.0, 0.0)
                } else {
                    let s2 = s * s;
                    (
                        2.0 * dl_ * dr_ / s,
                        2.0 * dr_ * dr_ / s2 * pl,
                        2.0 * dl_ * dl_ / s2 * pr,
                    )
                }
            }
        };
        let g = (cr - cl) / h;
        match K {
            drift_form::SCHARFETTER_GUMMEL if df > 1e-300 => {
                let p = v * h / df;
                let (bm, bp) = (bernoulli(-p), bernoulli(p));
                let f = df / h * (bm * cl - bp * cr);
                let dfd =
                    ((bm + p * bernoulli_prime(-p)) * cl - (bp - p * bernoulli_prime(p)) * cr) / h;
                FaceFlux {
                    f,
                    dl: df / h * bm + dfd * ddl,
                    dr: -df / h * bp + dfd * ddr,
                }
            }
            drift_form::SCHARFETTER_GUMMEL | drift_form::UPWIND => {
                let (vp, vm) = (v.max(0.0), v.min(0.0));
                FaceFlux {
                    f: -df * g + vp * cl + vm * cr,
                    dl: -ddl * g + df / h + vp,
                    dr: -ddr * g - df / h + vm,
                }
            }
            drift_form::EXCHANGE => {
                let (up, um) = (v.max(0.0), v.min(0.0));
                FaceFlux {
                    f: -df * g + up * cl * (1.0 - cr) + um * cr * (1.0 - cl),
                    dl: -ddl * g + df / h + up * (1.0 - cr) - um * cr,
                    dr: -ddr * g - df / h - up * cl + um * (1.0 - cl),
                }
            }
            _ => FaceFlux {
                f: -df * g,
                dl: -ddl * g + df / h,
                dr: -ddr * g - df / h,
            },
        }
    }

    /// The [`drift_form`] of the model.
    fn drift_form(&self) -> u8 {
        match (&self.model.drift, self.model.drift_scheme) {
            (Drift::None, _) => drift_form::NONE,
            (Drift::Advective { .. }, DriftScheme::ScharfetterGummel) => {
                drift_form::SCHARFETTER_GUMMEL
            }
            (Drift::Advective { .. }, _) => drift_form::UPWIND,
            (Drift::Exchange { .. } | Drift::BuildingExchange { .. }, _) => drift_form::EXCHANGE,
        }
    }

    fn eval_d(&mut self, c: &[f64]) {
        self.model
            .diffusion
            .fill_with_prime(c, &mut self.d_cell, &mut self.dp_cell);
    }

    /// `out = f(c)`.
    pub fn eval(&mut self, c: &[f64], out: &mut [f64]) {
        if self.kind == Kind::General {
            self.face_fluxes(c);
            let inv_h = 1.0 / self.grid.h();
            for (o, w) in out.iter_mut().zip(self.flux_face.windows(2)) {
                *o = (w[0] - w[1]) * inv_h;
            }
            return;
        }
        let n = self.grid.cells;
        if let Kind::PureConstant(d) = self.kind {
            let k = d / (self.grid.h() * self.grid.h());
            if n == 1 {
                out[0] = 0.0;
                return;
            }
            out[0] = k * (c[1] - c[0]);
            for i in 1..n - 1 {
                out[i] = k * ((c[i - 1] - c[i]) + (c[i + 1] - c[i]));
            }
            out[n - 1] = k * (c[n - 2] - c[n - 1]);
        }
    }

    /// The Newton residual `out = rhs + s f(x) - x`, fused with the
    /// evaluation of `f` (one pass less than [`Operator::eval`] and a loop).
    pub fn residual(&mut self, x: &[f64], rhs: &[f64], s: f64, out: &mut [f64]) {
        if self.kind == Kind::General {
            self.face_fluxes(x);
            let k = s / self.grid.h();
            for (((o, w), &r), &xi) in out
                .iter_mut()
                .zip(self.flux_face.windows(2))
                .zip(rhs)
                .zip(x)
            {
                *o = r + k * (w[0] - w[1]) - xi;
            }
        } else {
            self.eval(x, out);
            for ((o, &r), &xi) in out.iter_mut().zip(rhs).zip(x) {
                *o = r + s * *o - xi;
            }
        }
    }

    /// Face fluxes of the general model into `flux_face` (N + 1 values, zero
    /// at the end caps).
    fn face_fluxes(&mut self, c: &[f64]) {
        let n = self.grid.cells;
        // D per cell (no derivatives: they are only needed for the Jacobian)
        self.model.diffusion.fill(c, &mut self.d_cell);
        let h = self.grid.h();
        let inv_h = 1.0 / h;
        // face fluxes into a buffer (faces 0 and n are the end caps: zero)
        let flux = &mut self.flux_face;
        flux[0] = 0.0;
        flux[n] = 0.0;
        let (d, v) = (&self.d_cell, &self.v_face);
        let harmonic = self.model.face == FaceAverage::Harmonic;
        let dface = |a: f64, b: f64| -> f64 {
            if harmonic {
                let s = a + b;
                if s > 0.0 {
                    2.0 * a * b / s
                } else {
                    0.0
                }
            } else {
                0.5 * (a + b)
            }
        };
        match (&self.model.drift, self.model.drift_scheme) {
            (Drift::None, _) => {
                for j in 1..n {
                    flux[j] = -dface(d[j - 1], d[j]) * (c[j] - c[j - 1]) * inv_h;
                }
            }
            (Drift::Advective { .. }, DriftScheme::ScharfetterGummel) => {
                for j in 1..n {
                    let df = dface(d[j - 1], d[j]);
                    let (cl, cr) = (c[j - 1], c[j]);
                    flux[j] = if df > 1e-300 {
                        let p = v[j] * h / df;
                        df * inv_h * (bernoulli(-p) * cl - bernoulli(p) * cr)
                    } else {
                        v[j].max(0.0) * cl + v[j].min(0.0) * cr
                    };
                }
            }
            (Drift::Advective { .. }, _) => {
                for j in 1..n {
                    let (cl, cr) = (c[j - 1], c[j]);
                    flux[j] = -dface(d[j - 1], d[j]) * (cr - cl) * inv_h
                        + v[j].max(0.0) * cl
                        + v[j].min(0.0) * cr;
                }
            }
            (Drift::Exchange { .. } | Drift::BuildingExchange { .. }, _) => {
                for j in 1..n {
                    let (cl, cr) = (c[j - 1], c[j]);
                    flux[j] = -dface(d[j - 1], d[j]) * (cr - cl) * inv_h
                        + v[j].max(0.0) * cl * (1.0 - cr)
                        + v[j].min(0.0) * cr * (1.0 - cl);
                }
            }
        }
    }

    /// `out = f(c)` and the tridiagonal Jacobian `df/dc`: `lo[i] = df_i/dc_{i-1}`,
    /// `di[i] = df_i/dc_i`, `up[i] = df_i/dc_{i+1}`.
    pub fn eval_jac(
        &mut self,
        c: &[f64],
        out: &mut [f64],
        lo: &mut [f64],
        di: &mut [f64],
        up: &mut [f64],
    ) {
        self.eval_d(c);
        let harmonic = self.model.face == FaceAverage::Harmonic;
        macro_rules! with {
            ($($h:literal, $k:expr);*) => {
                match (harmonic, self.drift_form()) {
                    $(($h, k) if k == $k => self.jacobian::<$h, { $k }>(c, out, lo, di, up),)*
                    _ => unreachable!("every drift form is listed"),
                }
            };
        }
        with!(false, drift_form::NONE; false, drift_form::UPWIND;
              false, drift_form::SCHARFETTER_GUMMEL; false, drift_form::EXCHANGE;
              true, drift_form::NONE; true, drift_form::UPWIND;
              true, drift_form::SCHARFETTER_GUMMEL; true, drift_form::EXCHANGE);
    }

    /// [`Operator::eval_jac`] after D and dD/dC are known, for one face
    /// average and drift form.
    ///
    /// Two passes over flat arrays (which vectorise): the faces' fluxes and
    /// derivatives (zero at the end caps), then each cell's row from its two
    /// faces.
    fn jacobian<const HARMONIC: bool, const K: u8>(
        &mut self,
        c: &[f64],
        out: &mut [f64],
        lo: &mut [f64],
        di: &mut [f64],
        up: &mut [f64],
    ) {
        let n = self.grid.cells;
        let h = self.grid.h();
        let inv_h = 1.0 / h;
        let (ff, fl, fr) = (
            &mut self.flux_face[..=n],
            &mut self.dl_face[..=n],
            &mut self.dr_face[..=n],
        );
        for a in [&mut *ff, &mut *fl, &mut *fr] {
            a[0] = 0.0;
            a[n] = 0.0;
        }
        let (d, dp, v) = (&self.d_cell[..n], &self.dp_cell[..n], &self.v_face[1..n]);
        for ((((((f, dl), dr), cw), dw), pw), &v) in ff[1..n]
            .iter_mut()
            .zip(&mut fl[1..n])
            .zip(&mut fr[1..n])
            .zip(c[..n].windows(2))
            .zip(d.windows(2))
            .zip(dp.windows(2))
            .zip(v)
        {
            let x = Self::face_flux::<HARMONIC, K>(
                [cw[0], cw[1]],
                [dw[0], dw[1]],
                [pw[0], pw[1]],
                v,
                h,
            );
            (*f, *dl, *dr) = (x.f, x.dl, x.dr);
        }
        for ((((((o, l), m), u), fw), lw), rw) in out[..n]
            .iter_mut()
            .zip(&mut lo[..n])
            .zip(&mut di[..n])
            .zip(&mut up[..n])
            .zip(ff.windows(2))
            .zip(fl.windows(2))
            .zip(fr.windows(2))
        {
            *o = (fw[0] - fw[1]) * inv_h;
            *l = lw[0] * inv_h;
            *m = (rw[0] - lw[1]) * inv_h;
            *u = -rw[1] * inv_h;
        }
        lo[0] = 0.0;
        up[n - 1] = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Diffusion, DriftProfile, Initial};

    fn check_jacobian(model: &Model, n: usize) {
        let grid = Grid::new(model.length_m, n).unwrap();
        let mut op = Operator::new(model, grid);
        let c: Vec<f64> = (0..n)
            .map(|i| 0.05 + 0.9 * ((i * 7 % 9) as f64) / 8.0)
            .collect();
        let mut f = vec![0.0; n];
        let (mut lo, mut di, mut up) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        op.eval_jac(&c, &mut f, &mut lo, &mut di, &mut up);
        let mut f2 = vec![0.0; n];
        op.eval(&c, &mut f2);
        for i in 0..n {
            assert!((f[i] - f2[i]).abs() < 1e-12 * (1.0 + f[i].abs()));
        }
        assert!(f.iter().sum::<f64>().abs() < 1e-12, "fluxes must telescope");
        for j in 0..n {
            let e = 1e-6;
            let mut cp = c.clone();
            cp[j] += e;
            let mut fp = vec![0.0; n];
            op.eval(&cp, &mut fp);
            cp[j] -= 2.0 * e;
            let mut fm = vec![0.0; n];
            op.eval(&cp, &mut fm);
            for i in 0..n {
                let fd = (fp[i] - fm[i]) / (2.0 * e);
                let an = if j + 1 == i {
                    lo[i]
                } else if j == i {
                    di[i]
                } else if j == i + 1 {
                    up[i]
                } else {
                    0.0
                };
                assert!(
                    (fd - an).abs() < 1e-5 * (1.0 + an.abs()),
                    "J[{i}][{j}] = {an}, fd {fd} for {model:?}"
                );
            }
        }
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let base = Model::paper(1.0, 0.3);
        let gauss = DriftProfile::Gaussian {
            centre_m: 0.1,
            width_m: 0.2,
        };
        let mut cases = vec![];
        for face in [FaceAverage::Arithmetic, FaceAverage::Harmonic] {
            for scheme in [DriftScheme::Upwind, DriftScheme::ScharfetterGummel] {
                for drift in [
                    Drift::None,
                    Drift::Advective {
                        v_m_s: 2.0,
                        profile: gauss.clone(),
                    },
                    Drift::Advective {
                        v_m_s: -0.5,
                        profile: DriftProfile::Uniform,
                    },
                    Drift::Exchange {
                        u_m_s: 1.5,
                        profile: gauss.clone(),
                    },
                    Drift::Exchange {
                        u_m_s: -1.5,
                        profile: DriftProfile::Uniform,
                    },
                ] {
                    cases.push(Model {
                        diffusion: Diffusion::Exponential {
                            d0: 0.05,
                            beta: 2.0,
                        },
                        drift,
                        face,
                        drift_scheme: scheme,
                        initial: Initial::Uniform { c: 0.5 },
                        ..base.clone()
                    });
                }
            }
        }
        // 9 cells, and the smallest grids (the end caps' rows meet)
        for m in &cases {
            for n in [1, 2, 3, 9] {
                check_jacobian(m, n);
            }
        }
    }

    #[test]
    fn scharfetter_gummel_limits() {
        assert!((bernoulli(0.0) - 1.0).abs() < 1e-15);
        assert!((bernoulli(1e-3) - 1e-3 / (1e-3f64).exp_m1()).abs() < 1e-14);
        assert!((bernoulli(-800.0) - 800.0).abs() < 1e-9);
        assert_eq!(bernoulli(800.0), 0.0);
    }
}
