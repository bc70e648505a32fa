//! The reduced 1-D model: the extended Eq. (Axial:eq_diff) of the paper,
//!
//! ```text
//! dC/dt = d/dz [ D(C) dC/dz - J(z, C) ]   on -L/2 <= z <= L/2,
//! ```
//!
//! with zero total flux at both end caps. `C` is the volume fraction of the
//! small particles. All quantities are SI (m, s, m^2/s, m/s).

use std::sync::Arc;

use crate::error::{PdeError, Result};
use crate::grid::Grid;

/// The units in which validation errors name fields and print values: the
/// model is SI inside, but a user who wrote `d_cm2_s` must read `d_cm2_s`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Units {
    /// m, m^2/s, m/s.
    #[default]
    Si,
    /// cm, cm^2/s, cm/s (the model file and the CLI).
    Cgs,
}

/// What a parameter measures, for [`Units`].
#[derive(Debug, Clone, Copy)]
pub(crate) enum Dim {
    /// A length.
    Length,
    /// A diffusivity.
    Diffusivity,
    /// A velocity.
    Velocity,
    /// Dimensionless.
    One,
}

impl Units {
    pub(crate) fn name_scale(self, base: &str, dim: Dim) -> (String, f64) {
        let (suffix, scale) = match (self, dim) {
            (_, Dim::One) => ("", 1.0),
            (Units::Si, Dim::Length) => ("_m", 1.0),
            (Units::Si, Dim::Diffusivity) => ("_m2_s", 1.0),
            (Units::Si, Dim::Velocity) => ("_m_s", 1.0),
            (Units::Cgs, Dim::Length) => ("_cm", 100.0),
            (Units::Cgs, Dim::Diffusivity) => ("_cm2_s", 1e4),
            (Units::Cgs, Dim::Velocity) => ("_cm_s", 100.0),
        };
        (format!("{base}{suffix}"), scale)
    }

    /// Checks `lo <= x <= hi` (SI values), naming the field in these units.
    pub(crate) fn check(
        self,
        base: &str,
        dim: Dim,
        x: f64,
        lo: f64,
        hi: f64,
        allowed: &str,
    ) -> Result<()> {
        if !x.is_finite() || x < lo || x > hi {
            let (name, scale) = self.name_scale(base, dim);
            return Err(PdeError::invalid(&name, x * scale, allowed));
        }
        Ok(())
    }
}

/// A concentration-dependent axial diffusion coefficient D(C) in m^2/s.
///
/// Implement this for any closure the parametric forms of [`Diffusion`] do
/// not cover and wrap it in [`Diffusion::Custom`]. `d` must be finite and
/// `>= 0` on `0 <= C <= 1`; the solver only evaluates it there.
pub trait DiffusionModel: Send + Sync + std::fmt::Debug {
    /// D(C) in m^2/s.
    fn d(&self, c: f64) -> f64;
    /// dD/dC in m^2/s. The default is a central difference; override it when
    /// the derivative is known, Newton then converges quadratically.
    fn d_prime(&self, c: f64) -> f64 {
        let e = 1e-7;
        let lo = (c - e).max(0.0);
        let hi = (c + e).min(1.0);
        (self.d(hi) - self.d(lo)) / (hi - lo)
    }
    /// True when D does not depend on C (the problem is then linear).
    fn is_constant(&self) -> bool {
        false
    }
}

/// The parametric forms of D(C) (m^2/s).
#[derive(Debug, Clone)]
pub enum Diffusion {
    /// `D(C) = d` (the paper's constant D).
    Constant {
        /// D in m^2/s.
        d: f64,
    },
    /// `D(C) = d0 + (d1 - d0) C`: D in the large-particle region (C = 0) is
    /// `d0`, in the small-particle region (C = 1) `d1`.
    Linear {
        /// D at C = 0, m^2/s.
        d0: f64,
        /// D at C = 1, m^2/s.
        d1: f64,
    },
    /// `D(C) = d0 + d1 C^n`, n > 0 (with d0 = 0 it vanishes in the pure
    /// large-particle region: a degenerate, porous-medium-like equation).
    Power {
        /// Offset, m^2/s.
        d0: f64,
        /// Prefactor, m^2/s.
        d1: f64,
        /// Exponent n > 0.
        exponent: f64,
    },
    /// `D(C) = d0 exp(beta C)`.
    Exponential {
        /// D at C = 0, m^2/s.
        d0: f64,
        /// Rate beta (dimensionless).
        beta: f64,
    },
    /// Piecewise-linear through the nodes `(c[k], d[k])`, `c` strictly
    /// increasing, constant beyond the first and last node (as fitted from data).
    Table {
        /// Concentration nodes, strictly increasing.
        c: Vec<f64>,
        /// D at the nodes, m^2/s.
        d: Vec<f64>,
    },
    /// Any closure through the library API.
    Custom(Arc<dyn DiffusionModel>),
}

impl Diffusion {
    /// Checks the parameters: every D finite and `>= 0` on `[0, 1]`.
    pub fn validate(&self, u: Units) -> Result<()> {
        let big = f64::MAX;
        let pos = "finite and >= 0";
        match self {
            Diffusion::Constant { d } => u.check("d", Dim::Diffusivity, *d, 0.0, big, pos)?,
            Diffusion::Linear { d0, d1 } => {
                u.check("d0", Dim::Diffusivity, *d0, 0.0, big, pos)?;
                u.check("d1", Dim::Diffusivity, *d1, 0.0, big, pos)?;
            }
            Diffusion::Power { d0, d1, exponent } => {
                u.check("d0", Dim::Diffusivity, *d0, 0.0, big, pos)?;
                u.check("d1", Dim::Diffusivity, *d1, 0.0, big, pos)?;
                u.check(
                    "exponent",
                    Dim::One,
                    *exponent,
                    f64::MIN_POSITIVE,
                    64.0,
                    "0 < n <= 64",
                )?;
            }
            Diffusion::Exponential { d0, beta } => {
                u.check("d0", Dim::Diffusivity, *d0, 0.0, big, pos)?;
                u.check(
                    "beta",
                    Dim::One,
                    *beta,
                    -700.0,
                    700.0,
                    "-700 <= beta <= 700",
                )?;
            }
            Diffusion::Table { c, d } => {
                if c.is_empty() || c.len() != d.len() {
                    return Err(PdeError::invalid(
                        "diffusion table",
                        format!("{} c nodes, {} d values", c.len(), d.len()),
                        "equal, non-zero numbers of c and d values",
                    ));
                }
                for (k, (&ck, &dk)) in c.iter().zip(d).enumerate() {
                    u.check(&format!("c[{k}]"), Dim::One, ck, 0.0, 1.0, "0 <= c <= 1")?;
                    let (name, _) = u.name_scale("d", Dim::Diffusivity);
                    u.check(&format!("{name}[{k}]"), Dim::One, dk, 0.0, big, pos)?;
                    if k > 0 && ck <= c[k - 1] {
                        return Err(PdeError::invalid(
                            &format!("c[{k}]"),
                            ck,
                            "strictly increasing concentration nodes",
                        ));
                    }
                }
            }
            Diffusion::Custom(m) => {
                for k in 0..=64 {
                    let c = k as f64 / 64.0;
                    let v = m.d(c);
                    if !v.is_finite() || v < 0.0 {
                        return Err(PdeError::invalid(
                            &format!("D({c})"),
                            v,
                            "finite and >= 0 on 0 <= C <= 1",
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// `d[i] = D(c[i])` and `dp[i] = dD/dC(c[i])` for a whole field (the
    /// values of [`DiffusionModel::d`] and [`DiffusionModel::d_prime`]):
    /// one loop for the constant and linear forms, which vectorise, instead
    /// of two calls per cell.
    pub fn fill_with_prime(&self, c: &[f64], d: &mut [f64], dp: &mut [f64]) {
        match self {
            Diffusion::Constant { d: v } => {
                d.fill(*v);
                dp.fill(0.0);
            }
            Diffusion::Linear { d0, d1 } => {
                let k = d1 - d0;
                for ((o, p), &x) in d.iter_mut().zip(dp.iter_mut()).zip(c) {
                    *o = d0 + k * x.clamp(0.0, 1.0);
                    *p = if (0.0..=1.0).contains(&x) { k } else { 0.0 };
                }
            }
            _ => {
                for ((o, p), &x) in d.iter_mut().zip(dp.iter_mut()).zip(c) {
                    *o = self.d(x);
                    *p = self.d_prime(x);
                }
            }
        }
    }

    /// `out[i] = D(c[i])` for a whole field: one loop per form, so the
    /// common forms vectorise instead of dispatching per cell.
    pub fn fill(&self, c: &[f64], out: &mut [f64]) {
        match self {
            Diffusion::Constant { d } => out.fill(*d),
            Diffusion::Linear { d0, d1 } => {
                let k = d1 - d0;
                for (o, &x) in out.iter_mut().zip(c) {
                    *o = d0 + k * x.clamp(0.0, 1.0);
                }
            }
            Diffusion::Exponential { d0, beta } => {
                for (o, &x) in out.iter_mut().zip(c) {
                    *o = d0 * (beta * x.clamp(0.0, 1.0)).exp();
                }
            }
            _ => {
                for (o, &x) in out.iter_mut().zip(c) {
                    *o = self.d(x);
                }
            }
        }
    }

    /// The largest D on `[0, 1]` (sampled; exact for the monotone forms).
    pub fn d_max(&self) -> f64 {
        (0..=256)
            .map(|k| self.d(k as f64 / 256.0))
            .fold(0.0, f64::max)
    }
}

impl DiffusionModel for Diffusion {
    fn d(&self, c: f64) -> f64 {
        let c = c.clamp(0.0, 1.0);
        match self {
            Diffusion::Constant { d } => *d,
            Diffusion::Linear { d0, d1 } => d0 + (d1 - d0) * c,
            Diffusion::Power { d0, d1, exponent } => d0 + d1 * c.powf(*exponent),
            Diffusion::Exponential { d0, beta } => d0 * (beta * c).exp(),
            Diffusion::Table { c: cn, d } => table_eval(cn, d, c).0,
            Diffusion::Custom(m) => m.d(c),
        }
    }

    fn d_prime(&self, c: f64) -> f64 {
        if !(0.0..=1.0).contains(&c) {
            return 0.0;
        }
        match self {
            Diffusion::Constant { .. } => 0.0,
            Diffusion::Linear { d0, d1 } => d1 - d0,
            Diffusion::Power { d1, exponent, .. } => {
                if c == 0.0 {
                    if *exponent >= 1.0 {
                        if *exponent == 1.0 {
                            *d1
                        } else {
                            0.0
                        }
                    } else {
                        // infinite slope at C = 0: use a one-sided secant
                        d1 * 1e-12f64.powf(*exponent) / 1e-12
                    }
                } else {
                    d1 * exponent * c.powf(exponent - 1.0)
                }
            }
            Diffusion::Exponential { d0, beta } => d0 * beta * (beta * c).exp(),
            Diffusion::Table { c: cn, d } => table_eval(cn, d, c).1,
            Diffusion::Custom(m) => m.d_prime(c),
        }
    }

    fn is_constant(&self) -> bool {
        match self {
            Diffusion::Constant { .. } => true,
            Diffusion::Linear { d0, d1 } => d0 == d1,
            Diffusion::Table { d, .. } => d.iter().all(|&x| x == d[0]),
            Diffusion::Custom(m) => m.is_constant(),
            _ => false,
        }
    }
}

/// Piecewise-linear interpolation and its slope, constant outside the nodes.
fn table_eval(c: &[f64], d: &[f64], x: f64) -> (f64, f64) {
    let n = c.len();
    if n == 1 || x <= c[0] {
        return (d[0], 0.0);
    }
    if x >= c[n - 1] {
        return (d[n - 1], 0.0);
    }
    let k = c.partition_point(|&ck| ck <= x).clamp(1, n - 1);
    let s = (d[k] - d[k - 1]) / (c[k] - c[k - 1]);
    (d[k - 1] + s * (x - c[k - 1]), s)
}

/// The spatial shape of a drift velocity (advective v(z) or exchange u(z)).
#[derive(Debug, Clone)]
pub enum DriftProfile {
    /// The same value everywhere.
    Uniform,
    /// `exp(-(z - centre)^2 / (2 width^2))`: a bump at the interface.
    Gaussian {
        /// Centre in m.
        centre_m: f64,
        /// Standard deviation in m (> 0).
        width_m: f64,
    },
    /// A table per slice: the shape at slice centres `z_m` (strictly
    /// increasing), linear in between, constant beyond.
    Table {
        /// Slice centres in m.
        z_m: Vec<f64>,
        /// Shape values (multiplied by the amplitude).
        value: Vec<f64>,
    },
}

impl DriftProfile {
    /// The shape at `z` (dimensionless; the drift amplitude multiplies it).
    pub fn shape(&self, z: f64) -> f64 {
        match self {
            DriftProfile::Uniform => 1.0,
            DriftProfile::Gaussian { centre_m, width_m } => {
                let x = (z - centre_m) / width_m;
                (-0.5 * x * x).exp()
            }
            DriftProfile::Table { z_m, value } => table_eval(z_m, value, z).0,
        }
    }

    fn validate(&self, u: Units) -> Result<()> {
        match self {
            DriftProfile::Uniform => Ok(()),
            DriftProfile::Gaussian { centre_m, width_m } => {
                u.check(
                    "centre",
                    Dim::Length,
                    *centre_m,
                    -f64::MAX,
                    f64::MAX,
                    "finite",
                )?;
                u.check(
                    "width",
                    Dim::Length,
                    *width_m,
                    f64::MIN_POSITIVE,
                    f64::MAX,
                    "finite and > 0",
                )
            }
            DriftProfile::Table { z_m, value } => {
                check_table(u, "drift table", "value", z_m, value, "slice centres")
            }
        }
    }
}

/// The drift flux J(z, C) of the extended Eq. (Axial:eq_diff).
#[derive(Debug, Clone)]
pub enum Drift {
    /// No drift: pure diffusion.
    None,
    /// Advective drift `J = v(z) C` (the paper's Eq. drift, `v` in m/s).
    /// With a non-uniform `v` or closed end caps, C may exceed 1: that is the
    /// exact solution of this form (material piles up), not an artefact.
    Advective {
        /// Amplitude in m/s.
        v_m_s: f64,
        /// Spatial shape.
        profile: DriftProfile,
    },
    /// Exchange drift `J = u(z) C (1 - C)`, which vanishes in pure regions:
    /// the pressure-driven exchange across the interface (Eq. pressure).
    /// Keeps `0 <= C <= 1`.
    Exchange {
        /// Amplitude in m/s.
        u_m_s: f64,
        /// Spatial shape.
        profile: DriftProfile,
    },
    /// The segregating counter-flux that builds up while a radial core
    /// forms, Eq. (building_exchange):
    ///
    /// ```text
    /// J = u_inf (1 - exp(-t/tau)) s(z) C (1 - C),
    /// ```
    ///
    /// the exchange form whose amplitude relaxes from 0 to `u_inf_m_s` over
    /// `tau_s` (t the model time from the step). Its steady state with a
    /// constant D is the logistic interface `C = 1 / (1 + exp(-u_inf z / D))`
    /// of width `D / |u_inf|` (uniform s): mixing arrests. Keeps `0 <= C <= 1`.
    /// The solver freezes the amplitude at its mean over short intervals
    /// ([`crate::step::SolverOptions::growth_step`]).
    BuildingExchange {
        /// The amplitude reached at long times, m/s.
        u_inf_m_s: f64,
        /// The relaxation time, s (> 0).
        tau_s: f64,
        /// Spatial shape.
        profile: DriftProfile,
    },
}

/// `g(t) = 1 - exp(-t/tau)`, the fraction of its final amplitude a
/// [`Drift::BuildingExchange`] has reached at model time `t`.
pub fn growth(t_s: f64, tau_s: f64) -> f64 {
    -libm::expm1(-t_s.max(0.0) / tau_s)
}

/// The mean of [`growth`] over `[a, b]`: `1 - tau (e^{-a/tau} - e^{-b/tau}) / (b - a)`.
pub fn mean_growth(a_s: f64, b_s: f64, tau_s: f64) -> f64 {
    if b_s <= a_s {
        return growth(a_s, tau_s);
    }
    let ea = (-a_s / tau_s).exp();
    // e^{-a/tau} - e^{-b/tau} = -e^{-a/tau} expm1(-(b - a)/tau), exact for b - a << tau
    1.0 + tau_s * ea * libm::expm1(-(b_s - a_s) / tau_s) / (b_s - a_s)
}

impl Drift {
    /// Velocity at `z` in m/s (0 for [`Drift::None`]).
    pub fn velocity(&self, z: f64) -> f64 {
        match self {
            Drift::None => 0.0,
            Drift::Advective { v_m_s, profile } => v_m_s * profile.shape(z),
            Drift::Exchange { u_m_s, profile } => u_m_s * profile.shape(z),
            Drift::BuildingExchange {
                u_inf_m_s, profile, ..
            } => u_inf_m_s * profile.shape(z),
        }
    }

    /// The relaxation time of a drift whose amplitude grows in time
    /// ([`Drift::BuildingExchange`]); None for the steady forms.
    pub fn relaxation_time_s(&self) -> Option<f64> {
        match self {
            Drift::BuildingExchange { tau_s, .. } => Some(*tau_s),
            _ => None,
        }
    }

    fn validate(&self, u: Units) -> Result<()> {
        match self {
            Drift::None => Ok(()),
            Drift::Advective { v_m_s: v, profile } | Drift::Exchange { u_m_s: v, profile } => {
                u.check("u", Dim::Velocity, *v, -f64::MAX, f64::MAX, "finite")?;
                profile.validate(u)
            }
            Drift::BuildingExchange {
                u_inf_m_s,
                tau_s,
                profile,
            } => {
                u.check(
                    "u_inf",
                    Dim::Velocity,
                    *u_inf_m_s,
                    -f64::MAX,
                    f64::MAX,
                    "finite",
                )?;
                u.check(
                    "tau_s",
                    Dim::One,
                    *tau_s,
                    f64::MIN_POSITIVE,
                    f64::MAX,
                    "finite and > 0",
                )?;
                profile.validate(u)
            }
        }
    }
}

/// The initial state C(z, 0).
#[derive(Debug, Clone)]
pub enum Initial {
    /// The paper's step: C = 1 left of `interface_m`, 0 right of it. The
    /// cells get exact cell averages (the cell that holds the interface gets
    /// the fraction of it that lies to the left).
    Step {
        /// Interface position in m, `-L/2 <= z0 <= L/2`.
        interface_m: f64,
    },
    /// C = c everywhere.
    Uniform {
        /// The concentration, `0 <= c <= 1`.
        c: f64,
    },
    /// A measured profile `(z, c)`: interpolated linearly between the given
    /// points (constant beyond them) and averaged exactly over each cell.
    Profile {
        /// Positions in m, strictly increasing.
        z_m: Vec<f64>,
        /// Concentrations.
        c: Vec<f64>,
    },
}

impl Initial {
    /// Cell averages on `grid`.
    pub fn cell_averages(&self, grid: &Grid) -> Vec<f64> {
        let h = grid.h();
        match self {
            Initial::Step { interface_m } => (0..grid.cells)
                .map(|i| ((interface_m - grid.face(i)) / h).clamp(0.0, 1.0))
                .collect(),
            Initial::Uniform { c } => vec![*c; grid.cells],
            Initial::Profile { z_m, c } => (0..grid.cells)
                .map(|i| piecewise_linear_average(z_m, c, grid.face(i), grid.face(i + 1)))
                .collect(),
        }
    }

    fn validate(&self, length_m: f64, u: Units) -> Result<()> {
        match self {
            Initial::Step { interface_m } => {
                let (_, scale) = u.name_scale("", Dim::Length);
                u.check(
                    "interface",
                    Dim::Length,
                    *interface_m,
                    -0.5 * length_m,
                    0.5 * length_m,
                    &format!(
                        "-L/2 <= z0 <= L/2, here {} to {}",
                        -0.5 * length_m * scale,
                        0.5 * length_m * scale
                    ),
                )
            }
            Initial::Uniform { c } => u.check("c", Dim::One, *c, 0.0, 1.0, "0 <= c <= 1"),
            Initial::Profile { z_m, c } => {
                check_table(u, "initial profile", "c", z_m, c, "positions")
            }
        }
    }
}

/// Checks a table of positions (m) and values: equal, non-zero lengths,
/// everything finite, positions strictly increasing.
fn check_table(u: Units, what: &str, vname: &str, z_m: &[f64], v: &[f64], zs: &str) -> Result<()> {
    if z_m.is_empty() || z_m.len() != v.len() {
        return Err(PdeError::invalid(
            what,
            format!("{} z values, {} {vname} values", z_m.len(), v.len()),
            &format!("equal, non-zero numbers of z and {vname} values"),
        ));
    }
    for k in 0..z_m.len() {
        u.check(
            &format!("z[{k}]"),
            Dim::Length,
            z_m[k],
            -f64::MAX,
            f64::MAX,
            "finite",
        )?;
        u.check(
            &format!("{vname}[{k}]"),
            Dim::One,
            v[k],
            -f64::MAX,
            f64::MAX,
            "finite",
        )?;
        if k > 0 && z_m[k] <= z_m[k - 1] {
            let (name, scale) = u.name_scale("z", Dim::Length);
            return Err(PdeError::invalid(
                &format!("{name}[{k}]"),
                z_m[k] * scale,
                &format!("strictly increasing {zs}"),
            ));
        }
    }
    Ok(())
}

/// Exact average over `[a, b]` of the piecewise-linear interpolant through
/// `(x, y)` (constant beyond the ends).
fn piecewise_linear_average(x: &[f64], y: &[f64], a: f64, b: f64) -> f64 {
    let f = |t: f64| table_eval(x, y, t).0;
    // Break points inside (a, b), then the trapezoid rule per piece is exact.
    let mut pts = vec![a];
    pts.extend(x.iter().copied().filter(|&t| t > a && t < b));
    pts.push(b);
    let mut acc = 0.0;
    for w in pts.windows(2) {
        acc += 0.5 * (f(w[0]) + f(w[1])) * (w[1] - w[0]);
    }
    acc / (b - a)
}

/// How the diffusivity at a face is formed from its two cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FaceAverage {
    /// `(D_L + D_R) / 2`.
    #[default]
    Arithmetic,
    /// `2 D_L D_R / (D_L + D_R)`: the right mean for a diffusivity that
    /// jumps between cells (flux continuity); 0 where either side is 0.
    Harmonic,
}

/// How the drift flux at a face is discretised. Both are monotone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DriftScheme {
    /// First-order upwind (exchange form: upwind C, downwind 1 - C).
    #[default]
    Upwind,
    /// Scharfetter-Gummel exponential fitting of drift and diffusion
    /// together: exact for the steady state of constant v and D, second
    /// order at low Peclet number, upwind at high. Applies to the advective
    /// form; the exchange form falls back to [`DriftScheme::Upwind`].
    ScharfetterGummel,
}

/// The full reduced model: geometry, D(C), drift and initial state.
#[derive(Debug, Clone)]
pub struct Model {
    /// Cylinder length L in m.
    pub length_m: f64,
    /// D(C).
    pub diffusion: Diffusion,
    /// The drift flux J.
    pub drift: Drift,
    /// C(z, 0).
    pub initial: Initial,
    /// Face diffusivity.
    pub face: FaceAverage,
    /// Drift discretisation.
    pub drift_scheme: DriftScheme,
}

impl Model {
    /// The paper's problem: constant D (m^2/s), step at z = 0, no drift.
    pub fn paper(length_m: f64, d_m2_s: f64) -> Self {
        Model {
            length_m,
            diffusion: Diffusion::Constant { d: d_m2_s },
            drift: Drift::None,
            initial: Initial::Step { interface_m: 0.0 },
            face: FaceAverage::Arithmetic,
            drift_scheme: DriftScheme::Upwind,
        }
    }

    /// Checks every parameter; errors name the field in the units `u`.
    pub fn validate(&self, u: Units) -> Result<()> {
        u.check(
            "length",
            Dim::Length,
            self.length_m,
            f64::MIN_POSITIVE,
            f64::MAX,
            "finite and > 0",
        )?;
        self.diffusion.validate(u)?;
        self.drift.validate(u)?;
        self.initial.validate(self.length_m, u)
    }

    /// True when the semi-discrete system is linear (constant D and a drift
    /// that is linear in C): Newton then needs one iteration.
    pub fn is_linear(&self) -> bool {
        self.diffusion.is_constant()
            && !matches!(
                self.drift,
                Drift::Exchange { .. } | Drift::BuildingExchange { .. }
            )
    }

    /// Whether the exact solution stays in `[0, 1]` (all forms but the
    /// advective drift, whose solution may pile up above 1).
    pub fn bounded_above(&self) -> bool {
        !matches!(self.drift, Drift::Advective { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The field forms give the values of `d` and `d_prime`, bit for bit,
    /// out of [0, 1] too.
    #[test]
    fn field_fills_equal_the_pointwise_values() {
        let forms = [
            Diffusion::Constant { d: 0.3 },
            Diffusion::Linear { d0: 1.0, d1: 3.0 },
            Diffusion::Exponential { d0: 0.5, beta: 3.0 },
            Diffusion::Power {
                d0: 0.1,
                d1: 2.0,
                exponent: 2.5,
            },
        ];
        let c = [-0.2, 0.0, 0.1, 0.5, 0.999, 1.0, 1.3];
        for f in &forms {
            let (mut d, mut dp, mut d2) = ([0.0; 7], [0.0; 7], [0.0; 7]);
            f.fill_with_prime(&c, &mut d, &mut dp);
            f.fill(&c, &mut d2);
            for (k, &x) in c.iter().enumerate() {
                assert_eq!(d[k].to_bits(), f.d(x).to_bits(), "{f:?} D({x})");
                assert_eq!(d2[k].to_bits(), f.d(x).to_bits(), "{f:?} D({x}) (fill)");
                assert_eq!(dp[k].to_bits(), f.d_prime(x).to_bits(), "{f:?} D'({x})");
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let forms = [
            Diffusion::Linear { d0: 1.0, d1: 3.0 },
            Diffusion::Power {
                d0: 0.1,
                d1: 2.0,
                exponent: 2.5,
            },
            Diffusion::Exponential { d0: 0.5, beta: 3.0 },
            Diffusion::Table {
                c: vec![0.0, 0.5, 1.0],
                d: vec![1.0, 2.0, 0.5],
            },
        ];
        for f in &forms {
            for &c in &[0.1, 0.3, 0.7, 0.9] {
                let e = 1e-6;
                let fd = (f.d(c + e) - f.d(c - e)) / (2.0 * e);
                assert!(
                    (fd - f.d_prime(c)).abs() < 1e-5 * (1.0 + fd.abs()),
                    "{f:?} at {c}"
                );
            }
        }
    }

    #[test]
    fn step_average_conserves_interface_position() {
        let g = Grid::new(7.0, 7).unwrap();
        let c = Initial::Step { interface_m: 0.25 }.cell_averages(&g);
        assert!((g.amount(&c) - 3.75).abs() < 1e-12);
        let p = Initial::Profile {
            z_m: vec![-3.5, 3.5],
            c: vec![1.0, 0.0],
        }
        .cell_averages(&g);
        assert!((g.amount(&p) - 3.5).abs() < 1e-12);
    }

    #[test]
    fn negative_d_is_rejected_with_field_name() {
        let e = Diffusion::Constant { d: -1e-4 }
            .validate(Units::Cgs)
            .unwrap_err()
            .to_string();
        assert!(e.contains("d_cm2_s") && e.contains("-1"), "{e}");
    }
}
