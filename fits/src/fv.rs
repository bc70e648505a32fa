//! Finite-volume model fits through kiln-pde: D(C) in a parametric form, a
//! drift amplitude and a time offset t0 (the flow starts about one eighth of
//! a revolution after the drum does), fitted to slice profiles by
//! Levenberg-Marquardt with a forward-difference Jacobian (each evaluation
//! is one kiln-pde solve). Standard errors and correlations from
//! `s^2 (J^T J)^{-1}`, AIC and BIC for model choice, and warnings for
//! parameters the data do not separate.
//!
//! SI in and out: D in m^2/s, the drift in m/s, widths in m, times in s
//! ([`FvParameter`] names each parameter with its unit, and gives the factor
//! to the cm units of kiln's files). Inside, Levenberg-Marquardt works on the
//! logarithms of the diffusivities in cm^2/s and on the drift in cm/s, which
//! keeps its coordinates of order one; the warnings quote values in those
//! file units, as the user reads them.
#![allow(clippy::needless_range_loop)] // small dense matrices read clearer with indices

use kiln_pde::grid::slice_average;
use kiln_pde::two_compartment::{CoreModel, CoreSolver};
use kiln_pde::{Diffusion, Drift, DriftProfile, Initial, Model, Scheme, Solver, SolverOptions};

use crate::data::SliceData;
use crate::error::{FitError, Result};
use crate::lm;
use crate::norm::Sampling;

pub mod held;
pub use held::{Held, Hold};

/// The parametric form of D(C).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiffusionForm {
    /// One D.
    Constant,
    /// `D0 + (D1 - D0) C`.
    Linear,
    /// `D0 exp(beta C)`.
    Exponential,
    /// `D0 + D1 C^n` (kiln-pde's power law; D0 = 0 would vanish in the pure
    /// large-particle region), n > 0.
    Power,
    /// Piecewise linear through 2 to 5 equally spaced nodes in C (each
    /// node's D a parameter): D(C) as the data show it.
    Table(usize),
}

impl DiffusionForm {
    /// The allowed names, for error messages.
    pub const NAMES: &'static str = "constant | linear | exponential | power | table2 .. table5";

    /// The form named `constant`, `linear`, `exponential`, `power` or `tableK` (2 <= K <= 5).
    pub fn parse(name: &str) -> Option<DiffusionForm> {
        Some(match name {
            "constant" => DiffusionForm::Constant,
            "linear" => DiffusionForm::Linear,
            "exponential" => DiffusionForm::Exponential,
            "power" => DiffusionForm::Power,
            o => match o.strip_prefix("table")?.parse::<usize>().ok()? {
                k @ 2..=5 => DiffusionForm::Table(k),
                _ => return None,
            },
        })
    }

    /// Its name, as [`DiffusionForm::parse`] reads it.
    pub fn name(&self) -> String {
        match self {
            DiffusionForm::Constant => "constant".into(),
            DiffusionForm::Linear => "linear".into(),
            DiffusionForm::Exponential => "exponential".into(),
            DiffusionForm::Power => "power".into(),
            DiffusionForm::Table(k) => format!("table{k}"),
        }
    }
}

const NODE_NAMES: [&str; 5] = [
    "d_node0_cm2_s",
    "d_node1_cm2_s",
    "d_node2_cm2_s",
    "d_node3_cm2_s",
    "d_node4_cm2_s",
];
const NODE_NAMES_SI: [&str; 5] = [
    "d_node0_m2_s",
    "d_node1_m2_s",
    "d_node2_m2_s",
    "d_node3_m2_s",
    "d_node4_m2_s",
];

/// The drift term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriftForm {
    /// None.
    None,
    /// `J = u C (1 - C)`, uniform u.
    Exchange,
    /// `J = v C`, uniform v.
    Advective,
    /// `J = u_inf (1 - exp(-t/tau)) C (1 - C)`: the exchange drift whose
    /// amplitude builds up over the relaxation time tau, Eq.
    /// (building_exchange) of kiln-pde (the segregating counter-flux of a
    /// forming radial core).
    BuildingExchange,
    /// No drift, but a core beside the flowing layer that traps small
    /// grains and exchanges with it at the rate k with the preference beta,
    /// holding the fraction phi of the grains: kiln-pde's Eq.
    /// (two_compartment). Constant D only.
    TwoCompartment,
}

impl DriftForm {
    /// The allowed names, for error messages.
    pub const NAMES: &'static str =
        "none | exchange | advective | building-exchange | two-compartment";

    /// The form named `none`, `exchange` or `advective`.
    pub fn parse(name: &str) -> Option<DriftForm> {
        match name {
            "none" => Some(DriftForm::None),
            "exchange" => Some(DriftForm::Exchange),
            "advective" => Some(DriftForm::Advective),
            "building-exchange" => Some(DriftForm::BuildingExchange),
            "two-compartment" => Some(DriftForm::TwoCompartment),
            _ => None,
        }
    }

    /// Its name, as [`DriftForm::parse`] reads it.
    pub fn name(&self) -> &'static str {
        match self {
            DriftForm::None => "none",
            DriftForm::Exchange => "exchange",
            DriftForm::Advective => "advective",
            DriftForm::BuildingExchange => "building-exchange",
            DriftForm::TwoCompartment => "two-compartment",
        }
    }
}

/// A parameter of a finite-volume fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FvParameter {
    /// The constant D (m^2/s).
    D,
    /// D0 of the linear, exponential and power forms (m^2/s).
    D0,
    /// D1 of the linear and power forms (m^2/s).
    D1,
    /// D at node `k` of the piecewise-linear table (m^2/s).
    Node(usize),
    /// `beta` of the exponential form.
    Beta,
    /// The exponent `n` of the power form.
    Exponent,
    /// The drift amplitude `u` (exchange) or `v` (advective), m/s.
    Drift,
    /// The long-time amplitude `u_inf` of the building exchange drift, m/s.
    DriftInf,
    /// Its relaxation time tau (s).
    Tau,
    /// The exchange rate k between the core and the flowing layer (1/s).
    CoreRate,
    /// The core's preference beta for small grains.
    CoreBias,
    /// The core's fraction phi of the grains.
    CoreFraction,
    /// The time offset t0 (s).
    T0,
}

impl FvParameter {
    /// Every parameter's name in file units, for error messages.
    pub const NAMES_CM: &'static str = "d_cm2_s | d0_cm2_s | d1_cm2_s | d_node0_cm2_s .. d_node4_cm2_s | beta | n | u_cm_s | u_inf_cm_s | tau_s | k_per_s | beta_core | phi_core | t0_s";

    /// Every parameter, each node of the piecewise-linear table once.
    pub const ALL: [FvParameter; 17] = {
        use FvParameter::*;
        [
            D,
            D0,
            D1,
            Node(0),
            Node(1),
            Node(2),
            Node(3),
            Node(4),
            Beta,
            Exponent,
            Drift,
            DriftInf,
            Tau,
            CoreRate,
            CoreBias,
            CoreFraction,
            T0,
        ]
    };

    /// The parameter named `name` in file units ([`FvParameter::name_cm`]).
    pub fn from_name_cm(name: &str) -> Option<FvParameter> {
        FvParameter::ALL.into_iter().find(|q| q.name_cm() == name)
    }

    /// The name with its SI unit (`d_m2_s`, `d0_m2_s`, `u_m_s`, `t0_s`, ...).
    pub fn name(self) -> &'static str {
        match self {
            FvParameter::D => "d_m2_s",
            FvParameter::D0 => "d0_m2_s",
            FvParameter::D1 => "d1_m2_s",
            FvParameter::Node(k) => NODE_NAMES_SI[k.min(4)],
            FvParameter::Beta => "beta",
            FvParameter::Exponent => "n",
            FvParameter::Drift => "u_m_s",
            FvParameter::DriftInf => "u_inf_m_s",
            FvParameter::Tau => "tau_s",
            FvParameter::CoreRate => "k_per_s",
            FvParameter::CoreBias => "beta_core",
            FvParameter::CoreFraction => "phi_core",
            FvParameter::T0 => "t0_s",
        }
    }

    /// The name in the units of kiln's files and command line (`d_cm2_s`,
    /// `d0_cm2_s`, `u_cm_s`, `t0_s`, ...).
    pub fn name_cm(self) -> &'static str {
        match self {
            FvParameter::D => "d_cm2_s",
            FvParameter::D0 => "d0_cm2_s",
            FvParameter::D1 => "d1_cm2_s",
            FvParameter::Node(k) => NODE_NAMES[k.min(4)],
            FvParameter::Beta => "beta",
            FvParameter::Exponent => "n",
            FvParameter::Drift => "u_cm_s",
            FvParameter::DriftInf => "u_inf_cm_s",
            FvParameter::Tau => "tau_s",
            FvParameter::CoreRate => "k_per_s",
            FvParameter::CoreBias => "beta_core",
            FvParameter::CoreFraction => "phi_core",
            FvParameter::T0 => "t0_s",
        }
    }

    /// The factor from SI to the file units: 1e4 for a diffusivity, 1e2 for
    /// the drift, 1 otherwise.
    pub fn cm_per_si(self) -> f64 {
        match self {
            FvParameter::D | FvParameter::D0 | FvParameter::D1 | FvParameter::Node(_) => 1e4,
            FvParameter::Drift | FvParameter::DriftInf => 1e2,
            FvParameter::Beta
            | FvParameter::Exponent
            | FvParameter::T0
            | FvParameter::Tau
            | FvParameter::CoreRate
            | FvParameter::CoreBias
            | FvParameter::CoreFraction => 1.0,
        }
    }

    /// The factor from the file units to SI (`1 / cm_per_si`, written as
    /// the model builds its SI values).
    pub fn si_per_cm(self) -> f64 {
        match self {
            FvParameter::D | FvParameter::D0 | FvParameter::D1 | FvParameter::Node(_) => 1e-4,
            FvParameter::Drift | FvParameter::DriftInf => 1e-2,
            FvParameter::Beta
            | FvParameter::Exponent
            | FvParameter::T0
            | FvParameter::Tau
            | FvParameter::CoreRate
            | FvParameter::CoreBias
            | FvParameter::CoreFraction => 1.0,
        }
    }
}

/// The first guess of D for an FV fit, the one policy of every caller: the
/// norm method's D (`norm_d_m2_s`, good on diffusive data) kept to the
/// plausible range [`D_START_RANGE_M2_S`], or [`D_START_DEFAULT_M2_S`]
/// where the norm method failed or gave no positive D (data that are not
/// diffusive).
pub fn d_start_m2_s(norm_d_m2_s: Option<f64>) -> f64 {
    let (lo, hi) = D_START_RANGE_M2_S;
    norm_d_m2_s
        .filter(|d| d.is_finite() && *d > 0.0)
        .unwrap_or(D_START_DEFAULT_M2_S)
        .clamp(lo, hi)
}

/// The longest relaxation time of a building exchange drift a fit
/// explores, in spans of the data (beyond it the data see a ramp).
pub const TAU_MAX_SPANS: f64 = 10.0;

/// The two-compartment core's bounds in a fit: it holds at most this
/// fraction of the grains (the layer must flow).
pub const CORE_FRACTION_MAX: f64 = 0.95;

/// The core prefers one species at most this many times over the other
/// (`1 / CORE_BIAS_MAX <= beta_core <= CORE_BIAS_MAX`), and exchanges no
/// faster than this many times a second (`k max(beta_core, 1)`): faster
/// is equilibrium, and only stiffens the solve.
pub const CORE_BIAS_MAX: f64 = 1e3;

/// See [`CORE_BIAS_MAX`], 1/s.
pub const CORE_RATE_MAX_PER_S: f64 = 1e3;

/// Below this a parameter no longer acts over the data: a core of this
/// fraction of the grains, or an exchange of this fraction of the grains
/// over the data's span (`k T`).
pub const NEGLIGIBLE: f64 = 1e-3;

/// Below this multiple of the first diffusivity's value (file units), any
/// other parameter fitted in the logarithm has gone numerically to zero: a
/// floor far below any value that acts over the data.
pub const VANISHED_FRACTION: f64 = 1e-12;

/// Whether parameter `q`, with value `v` in file units, went to the edge
/// of its range: a bound of the fit (within 1 % in the logarithm) or a
/// value at which it no longer acts over data of span `t_last_s`, so that
/// the model would not run as fitted. `d_first` is the first diffusivity.
fn at_edge(q: FvParameter, v: f64, d_first: f64, core_bias: f64, t_last_s: f64) -> bool {
    const MARGIN: f64 = 1e-2;
    let near = |x: f64, bound: f64| (x.ln() - bound.ln()).abs() < MARGIN;
    if !(v.is_finite() && v > 0.0) {
        return true;
    }
    match q {
        FvParameter::CoreFraction => v < NEGLIGIBLE || near(v, CORE_FRACTION_MAX),
        FvParameter::CoreBias => near(v, CORE_BIAS_MAX) || near(v, 1.0 / CORE_BIAS_MAX),
        FvParameter::CoreRate => {
            v * t_last_s < NEGLIGIBLE || near(v * core_bias.max(1.0), CORE_RATE_MAX_PER_S)
        }
        _ => v < VANISHED_FRACTION * d_first.abs().max(1e-300),
    }
}

/// The range a first guess of D is kept to, m^2/s (0.003 to 0.3 cm^2/s).
pub const D_START_RANGE_M2_S: (f64, f64) = (3e-7, 3e-5);

/// The first guess of D without a usable norm-method D, m^2/s (0.02 cm^2/s,
/// the paper's order of magnitude).
pub const D_START_DEFAULT_M2_S: f64 = 2e-6;

/// What to fit.
#[derive(Debug, Clone, Copy)]
pub struct FvSpec {
    /// D(C).
    pub diffusion: DiffusionForm,
    /// Drift.
    pub drift: DriftForm,
    /// Fit a time offset t0 as well.
    pub fit_t0: bool,
    /// Cells of the kiln-pde grid (a multiple of the slices is best).
    pub cells: usize,
    /// How the data sample C (slice averages, or values at slice centres).
    pub sampling: Sampling,
    /// The drift's shape: uniform (None), or a Gaussian bump of this width
    /// (m) at the initial interface, its amplitude fitted.
    pub drift_width_m: Option<f64>,
    /// Parameters held at given values, not fitted ([`Held`]; each must be
    /// one of the spec's parameters).
    pub held: Held,
}

/// The fitted model.
#[derive(Debug, Clone)]
pub struct FvFit {
    /// The parameters, in the order of `values`.
    pub parameters: Vec<FvParameter>,
    /// Values in SI (m^2/s, m/s, s).
    pub values: Vec<f64>,
    /// Standard errors in SI (0 for a held parameter).
    pub stderr: Vec<f64>,
    /// Whether each parameter was held at its value ([`FvSpec::held`]),
    /// not fitted.
    pub held: Vec<bool>,
    /// Correlation matrix.
    pub correlation: Vec<Vec<f64>>,
    /// Residual sum of squares.
    pub rss: f64,
    /// Points.
    pub points: usize,
    /// Akaike information criterion `n ln(RSS/n) + 2k`.
    pub aic: f64,
    /// Bayesian information criterion `n ln(RSS/n) + k ln n`.
    pub bic: f64,
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
    /// Parameters the data do not determine or separate.
    pub warnings: Vec<String>,
    /// Whether the model would not run as fitted: a parameter at the edge
    /// of its range (see [`NEGLIGIBLE`] and [`VANISHED_FRACTION`]), a zero
    /// or non-finite standard error (a singular Jacobian), t0 after the
    /// data, or no convergence.
    /// Strong correlations and standard errors above the value alone do
    /// not count: they are warnings, and a prediction's bootstrap interval
    /// carries them.
    pub undetermined: bool,
    /// Residuals `c - model` at the fitted parameters, per profile and slice
    /// (for the bootstrap's block length).
    pub residuals: Vec<Vec<f64>>,
}

impl FvFit {
    /// D at C = 1/2 with its standard error, m^2/s: the single D, or for
    /// the forms with several parameters D(1/2) by the delta method
    /// (`D0 + D1 2^-n`, `D0 exp(beta/2)`, the table interpolated between the
    /// nodes around C = 1/2, `(D0 + D1)/2`).
    pub fn d_half(&self) -> (f64, f64) {
        let f = self;
        if f.parameters[0] == FvParameter::D {
            (f.values[0], f.stderr[0])
        } else if f.parameters[0] == FvParameter::Node(0) {
            // D at C = 1/2 of the table: interpolate between the nodes around it
            let k = f
                .parameters
                .iter()
                .filter(|q| matches!(q, FvParameter::Node(_)))
                .count();
            let x = 0.5 * (k - 1) as f64;
            let (j, w) = (
                (x.floor() as usize).min(k - 2),
                x - x.floor().min((k - 2) as f64),
            );
            let v = (1.0 - w) * f.values[j] + w * f.values[j + 1];
            let c = f.correlation[j][j + 1] * f.stderr[j] * f.stderr[j + 1];
            let var = (1.0 - w).powi(2) * f.stderr[j].powi(2)
                + w * w * f.stderr[j + 1].powi(2)
                + 2.0 * w * (1.0 - w) * c;
            (v, var.max(0.0).sqrt())
        } else if f.parameters.get(2) == Some(&FvParameter::Exponent) {
            // D(1/2) = d0 + d1 2^-n: delta method
            let (d1, n) = (f.values[1], f.values[2]);
            let h = 0.5f64.powf(n);
            let g = [1.0, h, d1 * h * 0.5f64.ln()];
            let mut var = 0.0;
            for a in 0..3 {
                for b in 0..3 {
                    var += g[a] * g[b] * f.correlation[a][b] * f.stderr[a] * f.stderr[b];
                }
            }
            (f.values[0] + d1 * h, var.max(0.0).sqrt())
        } else if f.parameters[1] == FvParameter::Beta {
            // D(1/2) = d0 exp(beta/2): delta method
            let (d0, b) = (f.values[0], f.values[1]);
            let v = d0 * (0.5 * b).exp();
            let (g0, g1) = (v / d0, 0.5 * v);
            let c01 = f.correlation[0][1] * f.stderr[0] * f.stderr[1];
            (
                v,
                (g0 * g0 * f.stderr[0].powi(2)
                    + g1 * g1 * f.stderr[1].powi(2)
                    + 2.0 * g0 * g1 * c01)
                    .max(0.0)
                    .sqrt(),
            )
        } else {
            let c01 = f.correlation[0][1] * f.stderr[0] * f.stderr[1];
            (
                0.5 * (f.values[0] + f.values[1]),
                0.5 * (f.stderr[0].powi(2) + f.stderr[1].powi(2) + 2.0 * c01)
                    .max(0.0)
                    .sqrt(),
            )
        }
    }
}

struct Problem<'a> {
    data: &'a SliceData,
    spec: FvSpec,
    /// whether the internal coordinate is a logarithm
    log: Vec<bool>,
    /// the slice centres, m, where the data are point values (empty otherwise)
    centres: Vec<f64>,
}

impl<'a> Problem<'a> {
    fn new(data: &'a SliceData, spec: FvSpec, log: Vec<bool>) -> Self {
        let centres = match spec.sampling {
            Sampling::PointValues => kiln_pde::grid::slice_centres(data.length_m, data.c[0].len()),
            Sampling::SliceAverages => vec![],
        };
        Problem {
            data,
            spec,
            log,
            centres,
        }
    }

    fn profile(&self) -> DriftProfile {
        match self.spec.drift_width_m {
            None => DriftProfile::Uniform,
            Some(w) => DriftProfile::Gaussian {
                centre_m: 0.0,
                width_m: w,
            },
        }
    }

    fn model(&self, p: &[f64]) -> (Model, f64) {
        let v = |i: usize| if self.log[i] { p[i].exp() } else { p[i] };
        let mut i = 0;
        let diffusion = match self.spec.diffusion {
            DiffusionForm::Constant => {
                i += 1;
                Diffusion::Constant { d: v(0) * 1e-4 }
            }
            DiffusionForm::Linear => {
                i += 2;
                Diffusion::Linear {
                    d0: v(0) * 1e-4,
                    d1: v(1) * 1e-4,
                }
            }
            DiffusionForm::Table(k) => {
                i += k;
                Diffusion::Table {
                    c: (0..k).map(|j| j as f64 / (k - 1) as f64).collect(),
                    d: (0..k).map(|j| v(j) * 1e-4).collect(),
                }
            }
            DiffusionForm::Exponential => {
                i += 2;
                Diffusion::Exponential {
                    d0: v(0) * 1e-4,
                    beta: v(1),
                }
            }
            DiffusionForm::Power => {
                i += 3;
                Diffusion::Power {
                    d0: v(0) * 1e-4,
                    d1: v(1) * 1e-4,
                    exponent: v(2),
                }
            }
        };
        let drift = match self.spec.drift {
            DriftForm::None => Drift::None,
            DriftForm::Exchange => {
                i += 1;
                Drift::Exchange {
                    u_m_s: v(i - 1) * 1e-2,
                    profile: self.profile(),
                }
            }
            DriftForm::Advective => {
                i += 1;
                Drift::Advective {
                    v_m_s: v(i - 1) * 1e-2,
                    profile: self.profile(),
                }
            }
            DriftForm::BuildingExchange => {
                i += 2;
                Drift::BuildingExchange {
                    u_inf_m_s: v(i - 2) * 1e-2,
                    tau_s: v(i - 1),
                    profile: self.profile(),
                }
            }
            DriftForm::TwoCompartment => {
                i += 3;
                Drift::None
            }
        };
        let t0 = if self.spec.fit_t0 { v(i) } else { 0.0 };
        let m = Model {
            diffusion,
            drift,
            initial: Initial::Step {
                interface_m: self.data.interface_m,
            },
            ..Model::paper(self.data.length_m, 1e-6)
        };
        (m, t0)
    }

    /// Predicted slice values, data order (time-major).
    /// Eq. (two_compartment) of the parameters `p` (the spec's drift is
    /// [`DriftForm::TwoCompartment`]).
    fn core_model(&self, p: &[f64], length_m: f64) -> CoreModel {
        let v = |i: usize| if self.log[i] { p[i].exp() } else { p[i] };
        CoreModel {
            length_m,
            d_m2_s: v(0) * 1e-4,
            exchange_per_s: v(1),
            bias: v(2),
            core_fraction: v(3),
            interface_m: self.data.interface_m,
        }
    }

    fn predict(&self, p: &[f64], out: &mut Vec<f64>) -> Result<()> {
        let (m, t0) = self.model(p);
        let slices = self.data.c[0].len();
        let times: Vec<f64> = self
            .data
            .times_s
            .iter()
            .map(|&t| (t - t0).max(0.0))
            .collect();
        let opts = SolverOptions {
            scheme: Scheme::TrBdf2,
            rtol: 1e-7,
            atol: 1e-9,
            ..Default::default()
        };
        let mut solver = match self.spec.drift {
            DriftForm::TwoCompartment => Err(CoreSolver::new(
                self.core_model(p, m.length_m),
                self.spec.cells,
                opts,
            )?),
            _ => Ok(Solver::new(&m, self.spec.cells, opts)?),
        };
        let g = match &solver {
            Ok(s) => s.grid(),
            Err(s) => s.grid(),
        };
        out.clear();
        let mut err = None;
        let sampling = self.spec.sampling;
        let centres = &self.centres;
        let mut sink = |_: f64, c: &[f64]| match sampling {
            Sampling::SliceAverages => match slice_average(&g, c, slices) {
                Ok(v) => out.extend(v),
                Err(e) => err = Some(e),
            },
            Sampling::PointValues => {
                // linear interpolation between cell centres at each slice centre
                let h = g.h();
                for &z in centres {
                    let x = ((z - g.z_min()) / h - 0.5).clamp(0.0, (g.cells - 1) as f64);
                    let i = (x.floor() as usize).min(g.cells.saturating_sub(2));
                    let f = x - i as f64;
                    let v = if g.cells == 1 {
                        c[0]
                    } else {
                        (1.0 - f) * c[i] + f * c[i + 1]
                    };
                    out.push(v);
                }
            }
        };
        match &mut solver {
            Ok(s) => s.run(&times, &mut sink)?,
            Err(s) => s.run(&times, &mut sink)?,
        }
        if let Some(e) = err {
            return Err(e.into());
        }
        Ok(())
    }
}

/// The parameters of a spec, whether each is fitted as a logarithm, and
/// first guesses (internal coordinates) from `d_start_cm2_s`.
type Layout = (Vec<FvParameter>, Vec<bool>, Vec<f64>);

fn layout(spec: &FvSpec, d_start_cm2_s: f64, tau_start_s: f64) -> Result<Layout> {
    let mut names = vec![];
    let mut log = vec![];
    let mut p = vec![];
    match spec.diffusion {
        DiffusionForm::Constant => {
            names.push(FvParameter::D);
            log.push(true);
            p.push(d_start_cm2_s.ln());
        }
        DiffusionForm::Linear => {
            names.extend([FvParameter::D0, FvParameter::D1]);
            log.extend([true, true]);
            p.extend([d_start_cm2_s.ln(), d_start_cm2_s.ln()]);
        }
        DiffusionForm::Table(k) => {
            if !(2..=5).contains(&k) {
                return Err(FitError::Data(format!(
                    "table with {k} nodes: allowed 2 to 5"
                )));
            }
            names.extend((0..k).map(FvParameter::Node));
            log.extend(std::iter::repeat_n(true, k));
            p.extend(std::iter::repeat_n(d_start_cm2_s.ln(), k));
        }
        DiffusionForm::Exponential => {
            names.extend([FvParameter::D0, FvParameter::Beta]);
            log.extend([true, false]);
            p.extend([d_start_cm2_s.ln(), 0.0]);
        }
        DiffusionForm::Power => {
            names.extend([FvParameter::D0, FvParameter::D1, FvParameter::Exponent]);
            log.extend([true, true, true]);
            p.extend([(0.5 * d_start_cm2_s).ln(), (0.5 * d_start_cm2_s).ln(), 0.0]);
        }
    }
    match spec.drift {
        DriftForm::None => {}
        DriftForm::Exchange | DriftForm::Advective => {
            names.push(FvParameter::Drift);
            log.push(false);
            p.push(0.0);
        }
        DriftForm::BuildingExchange => {
            names.extend([FvParameter::DriftInf, FvParameter::Tau]);
            log.extend([false, true]);
            p.extend([0.0, tau_start_s.ln()]);
        }
        DriftForm::TwoCompartment => {
            if spec.diffusion != DiffusionForm::Constant {
                return Err(FitError::Data(format!(
                    "diffusion = {} with drift = two-compartment: allowed constant (the flowing layer's one D)",
                    spec.diffusion.name()
                )));
            }
            // the core exchanges over the data's span, traps small grains
            // three times as readily as large ones, and holds a third of the bed
            names.extend([
                FvParameter::CoreRate,
                FvParameter::CoreBias,
                FvParameter::CoreFraction,
            ]);
            log.extend([true, true, true]);
            p.extend([(1.0 / tau_start_s).ln(), 3f64.ln(), (1.0 / 3.0f64).ln()]);
        }
    }
    if spec.fit_t0 {
        names.push(FvParameter::T0);
        log.push(false);
        p.push(0.0);
    }
    Ok((names, log, p))
}

/// The parameters `spec` fits, in the order of [`FvFit::values`] and of
/// the values [`predict`] takes.
pub fn parameters(spec: &FvSpec) -> Result<Vec<FvParameter>> {
    Ok(layout(spec, 1.0, 1.0)?.0)
}

/// Predicted slice values (averages or centre values as `spec.sampling`
/// says) of the model `spec` with parameters `values` (SI, in the order of
/// [`FvFit::parameters`]) at the data times `times_s` (the model runs
/// from the step at `interface_m` at t0 when t0 is fitted): kiln-pde's
/// TR-BDF2 with adaptive steps on `spec.cells` cells, the same solve the
/// fit used.
pub fn predict(
    spec: FvSpec,
    values: &[f64],
    length_m: f64,
    interface_m: f64,
    slices: usize,
    times_s: &[f64],
) -> Result<Vec<Vec<f64>>> {
    let (names, log, _) = layout(&spec, 1.0, 1.0)?;
    if values.len() != names.len() || slices == 0 || times_s.is_empty() {
        return Err(FitError::Data(format!(
            "{} parameter values for {} parameters ({}), {slices} slices, {} times: allowed one value per parameter, slices >= 1, times >= 1",
            values.len(),
            names.len(),
            names.iter().map(|p| p.name()).collect::<Vec<_>>().join(", "),
            times_s.len()
        )));
    }
    if let Some(v) = values
        .iter()
        .zip(&log)
        .find(|(v, l)| !v.is_finite() || (**l && **v <= 0.0))
    {
        return Err(FitError::Data(format!(
            "parameter value {}: allowed a finite number (> 0 for the diffusivities and n)",
            v.0
        )));
    }
    let data = SliceData {
        length_m,
        interface_m,
        times_s: times_s.to_vec(),
        c: vec![vec![0.0; slices]; times_s.len()],
    };
    let p: Vec<f64> = values
        .iter()
        .zip(&log)
        .zip(&names)
        .map(|((v, l), q)| {
            let v = v * q.cm_per_si();
            if *l {
                v.ln()
            } else {
                v
            }
        })
        .collect();
    let prob = Problem::new(&data, spec, log);
    let mut out = Vec::with_capacity(slices * times_s.len());
    prob.predict(&p, &mut out)?;
    Ok(out.chunks(slices).map(|r| r.to_vec()).collect())
}

/// Fits the model; `d_start_m2_s` starts D (see [`d_start_m2_s`]).
pub fn fit(data: &SliceData, spec: FvSpec, d_start_m2_s: f64) -> Result<FvFit> {
    let t_last = data.times_s.iter().copied().fold(0.0, f64::max);
    fit_from(
        data,
        spec,
        d_start_m2_s * 1e4,
        &[0.0, 0.25 * t_last, 0.5 * t_last],
    )
}

/// [`fit`] with LM started once, from `t0_start_s` (when t0 is fitted):
/// for refits near a known minimum (bootstrap resamples, candidates).
pub fn fit_near(
    data: &SliceData,
    spec: FvSpec,
    d_start_m2_s: f64,
    t0_start_s: f64,
) -> Result<FvFit> {
    fit_from(data, spec, d_start_m2_s * 1e4, &[t0_start_s])
}

fn fit_from(
    data: &SliceData,
    spec: FvSpec,
    d_start_cm2_s: f64,
    t0_starts: &[f64],
) -> Result<FvFit> {
    if spec.cells < data.c[0].len() {
        return Err(FitError::Data(format!(
            "cells = {}: allowed at least the number of slices, {}",
            spec.cells,
            data.c[0].len()
        )));
    }
    let t_last = data.times_s.iter().copied().fold(0.0, f64::max);
    // tau starts at half the data's span: a counter-flux that builds up
    // over the data
    let (names, log, mut p) = layout(&spec, d_start_cm2_s, (0.5 * t_last).max(1e-3))?;
    let listed = || {
        names
            .iter()
            .map(|q| q.name_cm())
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some((q, _)) = spec.held.iter().find(|(q, _)| !names.contains(q)) {
        return Err(FitError::Data(format!(
            "held `{}`: allowed one of this model's parameters ({})",
            q.name_cm(),
            listed()
        )));
    }
    // a drift held in proportion to D: u = r D, with D at `d_index`
    let d_index = names.iter().position(|q| *q == FvParameter::D);
    let ties: Vec<(usize, f64)> = names
        .iter()
        .enumerate()
        .filter_map(|(i, q)| spec.held.per_d(*q).map(|r| (i, r / 100.0)))
        .collect();
    let d_index = match (ties.first(), d_index) {
        (Some(&(i, _)), None) => {
            return Err(FitError::Data(format!(
            "`{}` held in proportion to D: allowed in a model with a constant D (this one has {})",
            held::per_d_name_cm(names[i]),
            listed()
        )))
        }
        (_, d) => d.unwrap_or(0),
    };
    let held: Vec<bool> = names.iter().map(|q| spec.held.hold(*q).is_some()).collect();
    // held at a value (or tied to a held D): no covariance with anything
    let mut fixed: Vec<bool> = names
        .iter()
        .map(|q| spec.held.value(*q).is_some())
        .collect();
    if fixed.get(d_index).copied().unwrap_or(false) {
        for &(i, _) in &ties {
            fixed[i] = true;
        }
    }
    // the tied drifts (cm/s) from D (internal ln cm^2/s)
    let tie = |q: &mut [f64]| {
        for &(i, r_cm) in &ties {
            q[i] = r_cm * q[d_index].exp();
        }
    };
    let tau_index = names.iter().position(|q| *q == FvParameter::Tau);
    // The building drift starts from the steady exchange drift's fit: at
    // u_inf = 0 the sum of squares does not depend on tau, and from there
    // Levenberg-Marquardt can wander off to either end of tau. The steady
    // u is the counter-flux's mean over the data, so u_inf starts at twice
    // it and tau at half the span.
    let mut t0_starts = t0_starts.to_vec();
    if let Some(j) = tau_index.filter(|&j| !(held[j] && held[j - 1])) {
        let steady_spec = FvSpec {
            drift: DriftForm::Exchange,
            ..spec
        };
        let steady = fit_from(
            data,
            FvSpec {
                held: spec.held.restricted_to(&parameters(&steady_spec)?),
                ..steady_spec
            },
            d_start_cm2_s,
            &t0_starts,
        )?;
        for (i, q) in steady.parameters.iter().enumerate() {
            let v = steady.values[i] * q.cm_per_si();
            match q {
                FvParameter::Drift => p[j - 1] = 2.0 * v,
                FvParameter::T0 => t0_starts = vec![v],
                _ if log[i] => p[i] = v.ln(),
                _ => p[i] = v,
            }
        }
    }
    // the held values, in the internal coordinates
    for (i, q) in names.iter().enumerate() {
        if let Some(v) = spec.held.value(*q) {
            let v = v * q.cm_per_si();
            p[i] = if log[i] { v.ln() } else { v };
        }
    }
    tie(&mut p);
    let t0_held = spec.held.value(FvParameter::T0);
    if let Some(t0) = t0_held {
        t0_starts = vec![t0];
    }
    let t0_starts = &t0_starts[..];
    let prob = Problem::new(data, spec, log.clone());
    let y: Vec<f64> = data.c.iter().flatten().copied().collect();
    let n = y.len();
    let k = p.len();
    // Levenberg-Marquardt moves the free parameters only
    let free: Vec<usize> = (0..k).filter(|&i| !held[i]).collect();
    let kf = free.len();
    if kf == 0 {
        return Err(FitError::Data(format!(
            "every parameter held ({}): allowed at least one to fit",
            spec.held.describe()
        )));
    }
    if n <= kf {
        return Err(FitError::Data(format!("{n} points for {kf} parameters")));
    }
    // With t0 fitted, the sum of squares is flat in D wherever t0 lies past
    // the data (nothing has happened yet), so LM is started from several t0
    // (`fit`: 0, a quarter and a half of the data's span), trial steps with
    // t0 in the last tenth of the span are refused, and the best minimum is
    // kept.
    let starts: Vec<f64> = if spec.fit_t0 && !t0_starts.is_empty() {
        t0_starts.to_vec()
    } else {
        vec![0.0]
    };
    let tau_bounded = tau_index.filter(|&j| !held[j]);
    let run = |p0: Vec<f64>, iterations: usize| {
        // the full parameter vector of the free ones, the held at p0's values
        let expand = |qf: &[f64]| {
            let mut q = p0.clone();
            for (a, &i) in free.iter().enumerate() {
                q[i] = qf[a];
            }
            tie(&mut q);
            q
        };
        lm::levenberg_marquardt(
            free.iter().map(|&i| p0[i]).collect(),
            &y,
            |a, v| 1e-5 * v.abs().max(if log[free[a]] { 1.0 } else { 1e-2 }),
            |qf, out| {
                let q = &expand(qf);
                if spec.fit_t0 && q[k - 1] > 0.9 * t_last {
                    return Err(FitError::Data("t0 past the data".into()));
                }
                if q.iter().zip(&log).any(|(v, l)| *l && v.abs() > 40.0) {
                    return Err(FitError::Data("a diffusivity out of range".into()));
                }
                // past ten spans the counter-flux is a ramp over the data
                // (its curvature t^2 / 2 tau is lost in the noise), and a
                // longer tau would only walk LM along a flat valley; the
                // margin leaves room for the Jacobian's forward step
                if tau_bounded
                    .is_some_and(|j| q[j] > (TAU_MAX_SPANS * t_last.max(1e-3)).ln() + 1e-2)
                {
                    return Err(FitError::Data("tau out of range".into()));
                }
                // the core holds at most 95 % of the grains (the layer must
                // flow), prefers one species at most a thousand times over
                // the other, and exchanges no faster than a thousand times a
                // second (faster is equilibrium, and only stiffens the solve)
                if spec.drift == DriftForm::TwoCompartment
                    && (q[3] > CORE_FRACTION_MAX.ln()
                        || q[2].abs() > CORE_BIAS_MAX.ln()
                        || q[1] + q[2].max(0.0) > CORE_RATE_MAX_PER_S.ln())
                {
                    return Err(FitError::Data("a core parameter out of range".into()));
                }
                prob.predict(q, out)
            },
            iterations,
        )
        .map(|mut m| {
            m.p = expand(&m.p);
            m
        })
    };
    // With several starts, each runs a few iterations and the best one runs
    // on to convergence (the valleys separate early; this costs a third of
    // running every start to the end).
    const MAX_ITERATIONS: usize = 60;
    const PROBE_ITERATIONS: usize = 8;
    let probe = if starts.len() > 1 {
        PROBE_ITERATIONS
    } else {
        MAX_ITERATIONS
    };
    let mut best: Option<lm::Minimum> = None;
    let mut last_err = None;
    for &t0 in &starts {
        let mut p0 = p.clone();
        if spec.fit_t0 {
            p0[k - 1] = t0;
        }
        match run(p0, probe) {
            Ok(m) if best.as_ref().is_none_or(|b| m.rss < b.rss) => best = Some(m),
            Ok(_) => {}
            Err(e) => last_err = Some(e),
        }
    }
    let m = match (best, last_err) {
        (Some(m), _) if !m.converged && probe < MAX_ITERATIONS => {
            let done = m.iterations;
            let mut m2 = run(m.p, MAX_ITERATIONS - done)?;
            m2.iterations += done;
            m2
        }
        (Some(m), _) => m,
        (None, Some(e)) => return Err(e),
        (None, None) => unreachable!("at least one start"),
    };
    let not_converged = (!m.converged).then(|| {
        format!(
            "Levenberg-Marquardt did not converge: {} iterations from the best of the starts t0_s = {:?} (D from {d_start_cm2_s} cm^2/s); the values are those of the last iterate",
            m.iterations, starts
        )
    });
    let (p, rss, iterations) = (m.p, m.rss, m.iterations);
    let mut pred = Vec::with_capacity(n);
    prob.predict(&p, &mut pred)?;
    let slices = data.c[0].len();
    let residuals: Vec<Vec<f64>> = y
        .chunks(slices)
        .zip(pred.chunks(slices))
        .map(|(a, b)| a.iter().zip(b).map(|(u, v)| u - v).collect())
        .collect();
    // covariance of the free parameters in internal coordinates, then of
    // all (a held one has none), then in user units
    let cov_free = lm::covariance(&m.jac, rss / (n - kf) as f64);
    let mut cov = vec![vec![0.0; k]; k];
    for (a, &i) in free.iter().enumerate() {
        for (b, &j) in free.iter().enumerate() {
            cov[i][j] = cov_free[a][b];
        }
    }
    // a tied drift u = r exp(ln D) moves with ln D: du = u d(ln D)
    for &(i, _) in &ties {
        let u = p[i];
        for j in 0..k {
            cov[i][j] = u * cov[d_index][j];
            cov[j][i] = cov[i][j];
        }
        cov[i][i] = u * u * cov[d_index][d_index];
    }
    // a held value as given, not through its logarithm
    let values: Vec<f64> = (0..k)
        .map(|i| match spec.held.value(names[i]) {
            Some(v) => v * names[i].cm_per_si(),
            None if log[i] => p[i].exp(),
            None => p[i],
        })
        .collect();
    let stderr: Vec<f64> = (0..k)
        .map(|i| cov[i][i].max(0.0).sqrt() * if log[i] { values[i] } else { 1.0 })
        .collect();
    let correlation: Vec<Vec<f64>> = (0..k)
        .map(|a| {
            (0..k)
                .map(|b| match (fixed[a] || fixed[b], a == b) {
                    (true, true) => 1.0,
                    (true, false) => 0.0,
                    _ => cov[a][b] / (cov[a][a] * cov[b][b]).sqrt(),
                })
                .collect()
        })
        .collect();
    let mut warnings = vec![];
    let mut undetermined = not_converged.is_some();
    // a tau longer than the data: the counter-flux still ramps up at the
    // end of the data, at the rate u_inf/tau the data determine, while
    // u_inf and tau apart are not: the model runs as fitted, but its
    // saturation is an extrapolation
    let ramp = tau_index.filter(|&j| !held[j] && !held[j - 1] && values[j] > t_last);
    if let Some(j) = ramp {
        let u = values[j - 1];
        warnings.push(format!(
            "tau_s = {:.3e} s is longer than the data ({t_last} s): the counter-flux still grows nearly linearly at their end, at u_inf/tau = {:.3e} cm/s^2, and its saturation (u_inf_cm_s = {u:.3e}) is not determined by these data; predictions well past the data extrapolate it",
            values[j],
            u / values[j]
        ));
    }
    let core_bias = names
        .iter()
        .position(|q| *q == FvParameter::CoreBias)
        .map_or(1.0, |j| values[j]);
    for i in 0..k {
        if held[i] || ramp.is_some_and(|j| i == j || i == j - 1) {
            continue;
        }
        let rel = if log[i] {
            stderr[i] / values[i]
        } else {
            f64::NAN
        };
        // Excluded from prediction is what would not run as fitted: a
        // parameter at the edge of its range or one whose standard error
        // is zero or not finite (a singular Jacobian). An interior value
        // with a standard error above it runs as fitted; its imprecision
        // is the bootstrap interval's to carry, and the held-out score
        // judges what it predicts.
        if log[i] && at_edge(names[i], values[i], values[0], core_bias, t_last) {
            undetermined = true;
            warnings.push(format!(
                "{} went to {:.3e}, the edge of its range: the data do not determine it",
                names[i].name_cm(),
                values[i]
            ));
        } else if !stderr[i].is_finite() || stderr[i] == 0.0 {
            undetermined = true;
            warnings.push(format!("{} is not identifiable from these data (standard error {:.3e} for a value of {:.3e})", names[i].name_cm(), stderr[i], values[i]));
        } else if log[i] && rel > 1.0 {
            warnings.push(format!("{} is imprecise (standard error {:.3e} for a value of {:.3e}): a prediction's bootstrap interval carries it", names[i].name_cm(), stderr[i], values[i]));
        }
        for j in i + 1..k {
            if !held[j] && correlation[i][j].abs() > 0.95 {
                warnings.push(format!("{} and {} are strongly correlated (rho = {:.3}): the data barely separate them", names[i].name_cm(), names[j].name_cm(), correlation[i][j]));
            }
        }
    }
    warnings.extend(not_converged);
    if spec.fit_t0 && t0_held.is_none() {
        let t0 = values[k - 1];
        if t0 >= t_last {
            undetermined = true;
            warnings.push(format!(
                "t0_s = {t0:.3} s is at or after the last profile ({t_last} s): the data show no diffusion to fit"
            ));
        }
    }
    let nf = n as f64;
    let ll = nf * (rss / nf).max(1e-300).ln();
    // reported in SI, as the model ran them
    let values = (0..k)
        .map(|i| {
            spec.held
                .value(names[i])
                .unwrap_or(values[i] * names[i].si_per_cm())
        })
        .collect();
    let stderr = (0..k).map(|i| stderr[i] * names[i].si_per_cm()).collect();
    Ok(FvFit {
        parameters: names,
        values,
        stderr,
        correlation,
        held,
        rss,
        points: n,
        aic: ll + 2.0 * kf as f64,
        bic: ll + kf as f64 * nf.ln(),
        iterations,
        warnings,
        undetermined,
        residuals,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_is_found_by_its_file_name_and_listed() {
        for q in FvParameter::ALL {
            assert_eq!(FvParameter::from_name_cm(q.name_cm()), Some(q));
            let listed = match q {
                FvParameter::Node(1..=3) => true,
                _ => FvParameter::NAMES_CM
                    .split(" | ")
                    .any(|n| n.split(" .. ").any(|n| n == q.name_cm())),
            };
            assert!(listed, "{} not in NAMES_CM", q.name_cm());
        }
        assert_eq!(
            FvParameter::from_name_cm("d_m2_s"),
            None,
            "SI names are not file names"
        );
    }

    /// The edges of the two-compartment core on 20 s of data (seed 2's
    /// degenerate core, seed 5's core bias at its bound), against interior
    /// values that are only imprecise.
    #[test]
    fn a_parameter_at_the_edge_of_its_range_is_told_from_an_imprecise_one() {
        use FvParameter::*;
        let t = 20.0;
        assert!(at_edge(CoreFraction, 1.87e-7, 0.026, 9.36, t));
        assert!(at_edge(CoreRate, 1.84e-5, 0.026, 9.36, t));
        assert!(at_edge(CoreBias, 0.001, 0.02, 0.001, t));
        assert!(at_edge(CoreBias, 999.0, 0.02, 999.0, t));
        assert!(at_edge(CoreFraction, 0.95, 0.02, 2.0, t));
        assert!(at_edge(CoreRate, 100.0, 0.02, 9.99, t));
        assert!(at_edge(D1, 1e-15, 0.02, 1.0, t));
        assert!(at_edge(Tau, f64::NAN, 0.02, 1.0, t));
        // interior: seed 5's tau, seed 4's core exchange, a fifth of the bed
        assert!(!at_edge(Tau, 9.52, 0.035, 1.0, t));
        assert!(!at_edge(CoreRate, 0.896, 0.0245, 2.0, t));
        assert!(!at_edge(CoreFraction, 0.2, 0.0245, 2.0, t));
        assert!(!at_edge(CoreBias, 6.0, 0.0245, 6.0, t));
        assert!(!at_edge(D1, 0.02, 0.034, 1.0, t));
    }

    /// The 14 slice averages of each profile of `sol`, plus uniform noise of
    /// standard deviation `sigma` (xorshift from `seed`).
    fn noisy_slices(sol: &kiln_pde::Solution, sigma: f64, seed: u64) -> Vec<Vec<f64>> {
        let mut rng = seed;
        let mut noise = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            ((rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * sigma * 3f64.sqrt()
        };
        sol.profiles
            .iter()
            .map(|p| {
                slice_average(&sol.grid, p, 14)
                    .unwrap()
                    .into_iter()
                    .map(|v| v + noise())
                    .collect()
            })
            .collect()
    }

    /// Synthetic data from kiln-pde's two-compartment model (D = 0.03
    /// cm^2/s, k = 0.3 /s, beta = 6, phi = 0.4, t0 = 0.5 s, 14 slices, 0
    /// to 40 s, noise of 0.003): the fit recovers every parameter within
    /// three standard errors.
    #[test]
    fn recovers_a_two_compartment_model() {
        let truth = CoreModel {
            length_m: 0.07,
            d_m2_s: 3e-6,
            exchange_per_s: 0.3,
            bias: 6.0,
            core_fraction: 0.4,
            interface_m: 0.0,
        };
        let times: Vec<f64> = (0..=40).map(|k| k as f64).collect();
        let shifted: Vec<f64> = times.iter().map(|&t| (t - 0.5f64).max(0.0)).collect();
        let sol = CoreSolver::new(truth, 140, SolverOptions::default())
            .unwrap()
            .solve(&shifted)
            .unwrap();
        let c = noisy_slices(&sol, 0.003, 0x9e37_79b9_7f4a_7c15);
        let data = SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times,
            c,
        };
        let spec = FvSpec {
            diffusion: DiffusionForm::Constant,
            drift: DriftForm::TwoCompartment,
            fit_t0: true,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held: Held::NONE,
        };
        let f = fit(&data, spec, 2e-6).unwrap();
        let names: Vec<_> = f.parameters.iter().map(|q| q.name_cm()).collect();
        assert_eq!(
            names,
            ["d_cm2_s", "k_per_s", "beta_core", "phi_core", "t0_s"]
        );
        for (i, w) in [0.03, 0.3, 6.0, 0.4, 0.5].iter().enumerate() {
            let (v, e) = (
                f.values[i] * f.parameters[i].cm_per_si(),
                f.stderr[i] * f.parameters[i].cm_per_si(),
            );
            assert!(
                (v - w).abs() < 3.0 * e + 1e-3 * w,
                "{}: {v} +- {e} vs {w}",
                names[i]
            );
        }
        assert!(!f.undetermined, "{:?}", f.warnings);
        // a constant D alone fits worse
        let g = fit(
            &data,
            FvSpec {
                drift: DriftForm::None,
                ..spec
            },
            2e-6,
        )
        .unwrap();
        assert!(g.aic > f.aic + 10.0, "{} vs {}", g.aic, f.aic);
    }

    /// Synthetic data from kiln-pde's building exchange drift (D = 0.03
    /// cm^2/s, u_inf = -0.06 cm/s, tau = 12 s, t0 = 0.5 s, 14 slices, 0 to
    /// 40 s, with noise of 0.005): the fit recovers every parameter within
    /// three standard errors, and a tau longer than the data is reported as
    /// a ramp whose saturation the data do not determine.
    #[test]
    fn recovers_a_building_exchange_drift() {
        let data_to = building_exchange_data;
        let spec = FvSpec {
            diffusion: DiffusionForm::Constant,
            drift: DriftForm::BuildingExchange,
            fit_t0: true,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held: Held::NONE,
        };
        let f = fit(&data_to(40.0), spec, 2e-6).unwrap();
        let names: Vec<_> = f.parameters.iter().map(|q| q.name_cm()).collect();
        assert_eq!(names, ["d_cm2_s", "u_inf_cm_s", "tau_s", "t0_s"]);
        for (i, w) in [0.03, -0.06, 12.0, 0.5].iter().enumerate() {
            let (v, e) = (
                f.values[i] * f.parameters[i].cm_per_si(),
                f.stderr[i] * f.parameters[i].cm_per_si(),
            );
            assert!((v - w).abs() < 3.0 * e, "{}: {v} +- {e} vs {w}", names[i]);
            assert!(e < 0.2 * w.abs(), "{}: {v} +- {e}", names[i]);
        }
        assert!(!f.undetermined, "{:?}", f.warnings);
        // on the first 6 s the counter-flux has not saturated
        let g = fit(&data_to(6.0), spec, 2e-6).unwrap();
        if g.values[2] > 6.0 {
            assert!(
                g.warnings.iter().any(|w| w.contains("not determined")),
                "{:?}",
                g.warnings
            );
        }
    }

    /// 41 profiles to `t_end` s of the building counter-flux of
    /// [`recovers_a_building_exchange_drift`] (D = 0.03 cm^2/s, u_inf =
    /// -0.06 cm/s, tau = 12 s, t0 = 0.5 s) with noise of 0.005.
    fn building_exchange_data(t_end: f64) -> SliceData {
        let truth = Model {
            diffusion: Diffusion::Constant { d: 3e-6 },
            drift: Drift::BuildingExchange {
                u_inf_m_s: -6e-4,
                tau_s: 12.0,
                profile: DriftProfile::Uniform,
            },
            ..Model::paper(0.07, 1e-6)
        };
        let times: Vec<f64> = (0..=40).map(|k| k as f64 * t_end / 40.0).collect();
        let shifted: Vec<f64> = times.iter().map(|&t| (t - 0.5f64).max(0.0)).collect();
        let sol = kiln_pde::solve(&truth, 140, &shifted, SolverOptions::default()).unwrap();
        let c = noisy_slices(&sol, 0.005, 0x2545_f491_4f6c_dd1d);
        SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times,
            c,
        }
    }

    /// The counter-flux tied to D at its true ratio (u_inf = -2 D per cm)
    /// and tau held, on the first 20 s: D and t0 are fitted and recovered,
    /// u_inf follows D exactly with |r| times D's standard error and a
    /// perfect correlation, and AIC counts two parameters.
    #[test]
    fn a_counter_flux_held_in_proportion_to_d_follows_the_fitted_d() {
        let data = building_exchange_data(20.0);
        let held = Held::NONE
            .with_per_d(FvParameter::DriftInf, -200.0)
            .unwrap()
            .with(FvParameter::Tau, 12.0)
            .unwrap();
        let spec = FvSpec {
            diffusion: DiffusionForm::Constant,
            drift: DriftForm::BuildingExchange,
            fit_t0: true,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held,
        };
        let f = fit(&data, spec, 2e-6).unwrap();
        assert_eq!(f.held, [false, true, true, false]);
        let (d, ed) = (f.values[0], f.stderr[0]);
        assert!(ed > 0.0 && (d - 3e-6).abs() < 3.0 * ed, "{d} +- {ed}");
        assert!(
            (f.values[1] - -200.0 * d).abs() < 1e-15,
            "{} vs {}",
            f.values[1],
            -200.0 * d
        );
        assert!(
            (f.stderr[1] - 200.0 * ed).abs() < 1e-9 * 200.0 * ed,
            "{}",
            f.stderr[1]
        );
        assert!(
            (f.correlation[0][1] + 1.0).abs() < 1e-9,
            "{}",
            f.correlation[0][1]
        );
        assert_eq!((f.values[2], f.stderr[2]), (12.0, 0.0));
        assert!(
            (f.values[3] - 0.5).abs() < 3.0 * f.stderr[3],
            "{}",
            f.values[3]
        );
        assert!(!f.undetermined, "{:?}", f.warnings);
        let n = f.points as f64;
        let aic2 = n * (f.rss / n).ln() + 2.0 * 2.0;
        assert!((f.aic - aic2).abs() < 1e-9, "{} vs {aic2}", f.aic);
        // a wrong ratio fits worse
        let wrong = fit(
            &data,
            FvSpec {
                held: Held::NONE
                    .with_per_d(FvParameter::DriftInf, -400.0)
                    .unwrap()
                    .with(FvParameter::Tau, 12.0)
                    .unwrap(),
                ..spec
            },
            2e-6,
        )
        .unwrap();
        assert!(wrong.rss > 2.0 * f.rss, "{} vs {}", wrong.rss, f.rss);
        // tied to a held D, the drift is held too
        let both = fit(
            &data,
            FvSpec {
                held: held.with(FvParameter::D, 3e-6).unwrap(),
                ..spec
            },
            2e-6,
        )
        .unwrap();
        assert_eq!((both.values[0], both.stderr[1]), (3e-6, 0.0));
        assert!((both.values[1] + 6e-4).abs() < 1e-15, "{}", both.values[1]);
        assert_eq!(both.correlation[0][1], 0.0);
        // a model without a constant D cannot tie its drift to it
        let e = fit(
            &data,
            FvSpec {
                diffusion: DiffusionForm::Linear,
                ..spec
            },
            2e-6,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("u_inf_per_d_per_cm") && e.contains("constant D"),
            "{e}"
        );
    }

    /// The counter-flux held at its true saturation on the first 20 s
    /// (the use of `kiln fit --hold`: a reference run's arrest borrowed):
    /// D and t0 are fitted alone and recovered, the held values come back
    /// as given with no standard error, and AIC counts two parameters.
    #[test]
    fn holding_the_counter_flux_fits_d_and_t0_alone() {
        let data = building_exchange_data(20.0);
        let held = Held::NONE
            .with(FvParameter::DriftInf, -6e-4)
            .unwrap()
            .with(FvParameter::Tau, 12.0)
            .unwrap();
        let spec = FvSpec {
            diffusion: DiffusionForm::Constant,
            drift: DriftForm::BuildingExchange,
            fit_t0: true,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held,
        };
        let f = fit(&data, spec, 2e-6).unwrap();
        assert_eq!(f.held, [false, true, true, false]);
        assert_eq!(f.values[1], -6e-4);
        assert_eq!(f.values[2], 12.0);
        assert_eq!((f.stderr[1], f.stderr[2]), (0.0, 0.0));
        assert_eq!(f.correlation[1][2], 0.0);
        for (i, w) in [(0, 3e-6), (3, 0.5)] {
            let (v, e) = (f.values[i], f.stderr[i]);
            assert!(e > 0.0 && (v - w).abs() < 3.0 * e, "{i}: {v} +- {e} vs {w}");
        }
        assert!(!f.undetermined, "{:?}", f.warnings);
        let n = f.points as f64;
        let aic2 = n * (f.rss / n).ln() + 2.0 * 2.0;
        assert!((f.aic - aic2).abs() < 1e-9, "{} vs {aic2}", f.aic);
        // a tau held far past the fit's own bound (ten spans) still runs
        let long = fit(
            &data,
            FvSpec {
                held: Held::NONE.with(FvParameter::Tau, 500.0).unwrap(),
                ..spec
            },
            2e-6,
        )
        .unwrap();
        assert_eq!(long.values[2], 500.0);
        assert!(long.stderr[1] > 0.0);
    }

    #[test]
    fn a_held_parameter_the_model_lacks_is_named() {
        let data = building_exchange_data(10.0);
        let spec = FvSpec {
            diffusion: DiffusionForm::Constant,
            drift: DriftForm::None,
            fit_t0: true,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held: Held::NONE.with(FvParameter::Tau, 12.0).unwrap(),
        };
        let e = fit(&data, spec, 2e-6).unwrap_err().to_string();
        assert!(e.contains("`tau_s`") && e.contains("d_cm2_s, t0_s"), "{e}");
        let all = FvSpec {
            fit_t0: false,
            held: Held::NONE.with(FvParameter::D, 3e-6).unwrap(),
            ..spec
        };
        let e = fit(&data, all, 2e-6).unwrap_err().to_string();
        assert!(e.contains("every parameter held"), "{e}");
    }

    #[test]
    fn recovers_a_linear_d_with_exchange_drift_and_offset() {
        // synthetic data from kiln-pde itself: D0 = 0.015, D1 = 0.04 cm^2/s,
        // u = 0.03 cm/s, t0 = 0.7 s, 14 slices, t = 0..20 s
        let times: Vec<f64> = (0..=20).map(|k| k as f64).collect();
        let truth = Model {
            diffusion: Diffusion::Linear {
                d0: 1.5e-6,
                d1: 4e-6,
            },
            drift: Drift::Exchange {
                u_m_s: 3e-4,
                profile: DriftProfile::Uniform,
            },
            ..Model::paper(0.07, 1e-6)
        };
        let shifted: Vec<f64> = times.iter().map(|&t| (t - 0.7f64).max(0.0)).collect();
        let opts = SolverOptions {
            rtol: 1e-9,
            atol: 1e-11,
            ..Default::default()
        };
        let sol = kiln_pde::solve(&truth, 140, &shifted, opts).unwrap();
        let c: Vec<Vec<f64>> = sol
            .profiles
            .iter()
            .map(|p| slice_average(&sol.grid, p, 14).unwrap())
            .collect();
        let data = SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times,
            c,
        };
        let spec = FvSpec {
            diffusion: DiffusionForm::Linear,
            drift: DriftForm::Exchange,
            fit_t0: true,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held: Held::NONE,
        };
        let f = fit(&data, spec, 2e-6).unwrap();
        let want = [0.015, 0.04, 0.03, 0.7];
        for (i, w) in want.iter().enumerate() {
            // compared in cm^2/s and cm/s
            let v = f.values[i] * f.parameters[i].cm_per_si();
            assert!(
                (v - w).abs() < 2e-3 * w.abs().max(0.1),
                "{}: {v} vs {w}",
                f.parameters[i].name_cm(),
            );
        }
        // a constant-D model fits worse: AIC and BIC say so
        let g = fit(
            &data,
            FvSpec {
                diffusion: DiffusionForm::Constant,
                drift: DriftForm::None,
                fit_t0: true,
                cells: 140,
                sampling: Sampling::SliceAverages,
                drift_width_m: None,
                held: Held::NONE,
            },
            2e-6,
        )
        .unwrap();
        assert!(g.aic > f.aic && g.bic > f.bic);
        // `predict` with the fitted values is the fit's own model: data minus residuals
        let pr = predict(spec, &f.values, 0.07, 0.0, 14, &data.times_s).unwrap();
        for ((p, r), c) in pr.iter().zip(&f.residuals).zip(&data.c) {
            for j in 0..14 {
                assert!((p[j] + r[j] - c[j]).abs() < 1e-12);
            }
        }
        assert!(predict(spec, &f.values[..2], 0.07, 0.0, 14, &data.times_s).is_err());
        assert!(predict(spec, &[-1.0, 0.04, 0.03, 0.7], 0.07, 0.0, 14, &data.times_s).is_err());
    }

    #[test]
    fn recovers_a_power_law_d() {
        // D = 0.01 + 0.04 C^2 cm^2/s, 14 slices, t = 0..30 s
        let times: Vec<f64> = (0..=30).map(|k| k as f64).collect();
        let truth = Model {
            diffusion: Diffusion::Power {
                d0: 1e-6,
                d1: 4e-6,
                exponent: 2.0,
            },
            ..Model::paper(0.07, 1e-6)
        };
        let data = synthetic(&truth, &times);
        let spec = FvSpec {
            diffusion: DiffusionForm::Power,
            drift: DriftForm::None,
            fit_t0: false,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held: Held::NONE,
        };
        let f = fit(&data, spec, 2e-6).unwrap();
        for (i, w) in [0.01, 0.04, 2.0].iter().enumerate() {
            let v = f.values[i] * f.parameters[i].cm_per_si();
            assert!(
                (v - w).abs() < 1e-2 * w,
                "{}: {v} vs {w}",
                f.parameters[i].name_cm(),
            );
        }
    }

    fn synthetic(truth: &Model, times: &[f64]) -> SliceData {
        let sol = kiln_pde::solve(
            truth,
            140,
            times,
            SolverOptions {
                rtol: 1e-9,
                atol: 1e-11,
                ..Default::default()
            },
        )
        .unwrap();
        let c: Vec<Vec<f64>> = sol
            .profiles
            .iter()
            .map(|p| slice_average(&sol.grid, p, 14).unwrap())
            .collect();
        SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times.to_vec(),
            c,
        }
    }

    #[test]
    fn form_names_read_back() {
        for f in [
            DiffusionForm::Constant,
            DiffusionForm::Linear,
            DiffusionForm::Exponential,
            DiffusionForm::Power,
            DiffusionForm::Table(3),
        ] {
            assert_eq!(DiffusionForm::parse(&f.name()), Some(f));
        }
        for f in [DriftForm::None, DriftForm::Exchange, DriftForm::Advective] {
            assert_eq!(DriftForm::parse(f.name()), Some(f));
        }
        assert_eq!(DiffusionForm::parse("table6"), None);
        assert_eq!(DiffusionForm::parse("cubic"), None);
        assert_eq!(DriftForm::parse("up"), None);
    }

    #[test]
    fn a_flow_that_starts_late_is_found() {
        // regression (issue 6, kiln demo's density sweep): with the flow
        // starting at t0 = 1 s of a 2 s run, LM started at t0 = 0 alone ran
        // to t0 past the data, where D does not matter, and returned a huge
        // D; the starts at a quarter and a half of the span find the minimum
        let times: Vec<f64> = (0..=20).map(|k| 0.1 * k as f64).collect();
        let shifted: Vec<f64> = times.iter().map(|&t| (t - 1.0f64).max(0.0)).collect();
        let mut data = synthetic(&Model::paper(0.07, 5e-5), &shifted);
        data.times_s = times;
        let spec = FvSpec {
            diffusion: DiffusionForm::Constant,
            drift: DriftForm::None,
            fit_t0: true,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held: Held::NONE,
        };
        let f = fit(&data, spec, 3e-4).unwrap();
        assert!(
            (f.values[0] / 5e-5 - 1.0).abs() < 1e-3 && (f.values[1] - 1.0).abs() < 1e-3,
            "{:?}",
            f.values
        );
    }

    #[test]
    fn a_table_recovers_a_linear_d_and_a_gaussian_drift_its_amplitude() {
        let times: Vec<f64> = (0..=20).map(|k| k as f64).collect();
        let lin = Model {
            diffusion: Diffusion::Linear {
                d0: 1.5e-6,
                d1: 4e-6,
            },
            ..Model::paper(0.07, 1e-6)
        };
        let spec = FvSpec {
            diffusion: DiffusionForm::Table(3),
            drift: DriftForm::None,
            fit_t0: false,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held: Held::NONE,
        };
        let f = fit(&synthetic(&lin, &times), spec, 2e-6).unwrap();
        for (v, w) in f.values.iter().zip([1.5e-6, 2.75e-6, 4e-6]) {
            assert!((v - w).abs() < 1e-3 * w / 0.01, "{:?}", f.values);
        }
        let gauss = Model {
            drift: Drift::Exchange {
                u_m_s: 5e-4,
                profile: DriftProfile::Gaussian {
                    centre_m: 0.0,
                    width_m: 0.01,
                },
            },
            ..Model::paper(0.07, 2.2e-6)
        };
        let spec = FvSpec {
            diffusion: DiffusionForm::Constant,
            drift: DriftForm::Exchange,
            fit_t0: false,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: Some(0.01),
            held: Held::NONE,
        };
        let g = fit(&synthetic(&gauss, &times), spec, 2e-6).unwrap();
        assert!(
            (g.values[0] - 2.2e-6).abs() < 1e-8 && (g.values[1] - 5e-4).abs() < 1e-5,
            "{:?}",
            g.values
        );
    }

    #[test]
    fn the_start_of_d_is_the_norm_methods_kept_to_its_range() {
        assert_eq!(d_start_m2_s(Some(2.5e-6)), 2.5e-6);
        assert_eq!(d_start_m2_s(Some(1e-9)), D_START_RANGE_M2_S.0);
        assert_eq!(d_start_m2_s(Some(1.0)), D_START_RANGE_M2_S.1);
        for bad in [None, Some(-1e-6), Some(0.0), Some(f64::NAN)] {
            assert_eq!(d_start_m2_s(bad), D_START_DEFAULT_M2_S);
        }
    }

    #[test]
    fn parameter_names_and_factors_agree() {
        for p in [
            FvParameter::D,
            FvParameter::D0,
            FvParameter::D1,
            FvParameter::Node(3),
            FvParameter::Beta,
            FvParameter::Exponent,
            FvParameter::Drift,
            FvParameter::T0,
        ] {
            assert!((p.cm_per_si() * p.si_per_cm() - 1.0).abs() < 1e-15);
            let (si, cm) = (p.name(), p.name_cm());
            match p.cm_per_si() {
                1e4 => assert!(si.ends_with("_m2_s") && cm.ends_with("_cm2_s"), "{si} {cm}"),
                1e2 => assert!(si.ends_with("_m_s") && cm.ends_with("_cm_s"), "{si} {cm}"),
                _ => assert_eq!(si, cm),
            }
        }
    }

    #[test]
    fn recovers_an_exponential_d() {
        let times: Vec<f64> = (0..=20).map(|k| k as f64).collect();
        let truth = Model {
            diffusion: Diffusion::Exponential {
                d0: 1.2e-6,
                beta: 1.1,
            },
            ..Model::paper(0.07, 1e-6)
        };
        let sol = kiln_pde::solve(
            &truth,
            140,
            &times,
            SolverOptions {
                rtol: 1e-9,
                atol: 1e-11,
                ..Default::default()
            },
        )
        .unwrap();
        let c: Vec<Vec<f64>> = sol
            .profiles
            .iter()
            .map(|p| slice_average(&sol.grid, p, 14).unwrap())
            .collect();
        let data = SliceData {
            length_m: 0.07,
            interface_m: 0.0,
            times_s: times,
            c,
        };
        let spec = FvSpec {
            diffusion: DiffusionForm::Exponential,
            drift: DriftForm::None,
            fit_t0: false,
            cells: 140,
            sampling: Sampling::SliceAverages,
            drift_width_m: None,
            held: Held::NONE,
        };
        let f = fit(&data, spec, 2e-6).unwrap();
        assert!(
            (f.values[0] - 1.2e-6).abs() < 1e-8 && (f.values[1] - 1.1).abs() < 1e-2,
            "{:?}",
            f.values
        );
    }
}
