//! The choice of scheme and the integrator's settings, validated before a
//! solve starts.

use crate::error::{PdeError, Result};

/// The time integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// Backward Euler: first order, L-stable, monotone for any step
    /// (the stage matrix is an M-matrix), so `0 <= C <= 1` always holds.
    BackwardEuler,
    /// Crank-Nicolson: second order, A-stable but not L-stable. A step
    /// initial state makes plain CN ring; the first `rannacher_steps` steps
    /// are therefore each taken as two backward-Euler half steps (Rannacher).
    CrankNicolson,
    /// TR-BDF2 (Bank et al. 1985; Hosea & Shampine 1996): a trapezoidal stage
    /// to `t + gamma dt`, `gamma = 2 - sqrt(2)`, then BDF2; second order,
    /// L-stable, with an embedded error estimate. Both stages share one
    /// matrix `I - (gamma/2) dt J`. The default.
    #[default]
    TrBdf2,
    /// SDIRK4 (Hairer & Wanner): five stages sharing one matrix
    /// `I - dt/4 J`, fourth order, L-stable, embedded third-order estimate.
    /// Fewer steps than TR-BDF2 at tight tolerances.
    Sdirk4,
    /// ESDIRK4(3)6L\[2\]SA of Kennedy & Carpenter (the implicit table of
    /// their ARK4(3)6L\[2\]SA, 2003; ARKODE's default fourth-order DIRK): an
    /// explicit first stage (the slope at the old state, already known),
    /// then five stages sharing one matrix `I - dt/4 J`; fourth order,
    /// L-stable, stiffly accurate, stage order 2 (SDIRK4's is 1), embedded
    /// third-order estimate.
    Esdirk4,
    /// Variable-order (1 to 5), quasi-constant-step BDF in backward
    /// differences, as in Shampine & Reichelt's ode15s (without the NDF
    /// modification): one Newton solve per step, steps landing on the
    /// requested times. Adaptive steps only.
    Bdf,
    /// The numerical differentiation formulas of Klopfenstein and Shampine
    /// (ode15s's default, and SciPy's `BDF`): the BDF above with the
    /// corrector `(1 - kappa_k) G_k (y - y0) + sum_j G_j nabla^j y_n = h f(y)`,
    /// `kappa = (-0.1850, -1/9, -0.0823, -0.0415, 0)`, which at orders 1 to 3
    /// allow steps about a quarter longer for the same error constant, at
    /// slightly smaller stability angles. Adaptive steps only.
    Ndf,
    /// RODASP (Steinebach 1995; Rodas4P), a Rosenbrock method: six
    /// linearly implicit stages sharing one matrix `I - dt/4 J` with the
    /// Jacobian at the step's start, no Newton iteration; fourth order,
    /// L-stable, stiffly accurate, embedded third-order estimate; its
    /// coefficients were chosen to lessen the order reduction of RODAS on
    /// the method of lines of parabolic problems. Needs the exact Jacobian
    /// (which the operator has). See [`super::rosenbrock`].
    Rodas4p,
}

impl Scheme {
    /// Order of accuracy in time.
    pub fn order(self) -> u32 {
        match self {
            Scheme::BackwardEuler => 1,
            Scheme::Sdirk4 | Scheme::Esdirk4 | Scheme::Rodas4p => 4,
            Scheme::Bdf | Scheme::Ndf => 5,
            _ => 2,
        }
    }

    /// BDF or NDF: the multistep family (adaptive steps only).
    pub fn is_multistep(self) -> bool {
        matches!(self, Scheme::Bdf | Scheme::Ndf)
    }

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::BackwardEuler => "backward-euler",
            Scheme::CrankNicolson => "crank-nicolson",
            Scheme::TrBdf2 => "tr-bdf2",
            Scheme::Sdirk4 => "sdirk4",
            Scheme::Esdirk4 => "esdirk4",
            Scheme::Bdf => "bdf",
            Scheme::Ndf => "ndf",
            Scheme::Rodas4p => "rodas4p",
        }
    }

    /// Parses [`Scheme::name`] (also `be`, `cn`, `trbdf2`).
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "backward-euler" | "be" => Ok(Scheme::BackwardEuler),
            "crank-nicolson" | "cn" => Ok(Scheme::CrankNicolson),
            "tr-bdf2" | "trbdf2" => Ok(Scheme::TrBdf2),
            "sdirk4" => Ok(Scheme::Sdirk4),
            "esdirk4" => Ok(Scheme::Esdirk4),
            "bdf" => Ok(Scheme::Bdf),
            "ndf" => Ok(Scheme::Ndf),
            "rodas4p" => Ok(Scheme::Rodas4p),
            _ => Err(PdeError::invalid(
                "scheme",
                s,
                "backward-euler | crank-nicolson | tr-bdf2 | sdirk4 | esdirk4 | bdf | ndf | rodas4p",
            )),
        }
    }
}

/// Settings of the time integrator.
#[derive(Debug, Clone, Copy)]
pub struct SolverOptions {
    /// The scheme.
    pub scheme: Scheme,
    /// Relative tolerance of the local error (per step, weighted RMS norm).
    pub rtol: f64,
    /// Absolute tolerance of the local error.
    pub atol: f64,
    /// A fixed step in seconds: no error control (steps are still split when
    /// Newton fails or a bound would be broken, and shortened to hit output times).
    pub dt_fixed_s: Option<f64>,
    /// First step in seconds (adaptive mode); estimated when absent.
    pub dt_initial_s: Option<f64>,
    /// Largest step in seconds.
    pub dt_max_s: Option<f64>,
    /// BDF only: cover `[0, damped_start_s]` by two backward-Euler steps
    /// before the BDF starts, the analogue of the Rannacher start of the
    /// one-step schemes. It skips resolving the fast start of a step initial
    /// state: profiles before about `10 damped_start_s` are less accurate.
    pub damped_start_s: Option<f64>,
    /// Fixed steps only: each step is `dt_growth` times the last (up to
    /// `dt_max_s`), a geometrically graded schedule that resolves the fast
    /// start of a step initial state and then takes long steps. 1 = uniform.
    pub dt_growth: f64,
    /// Damped (Rannacher) start of the one-step schemes (CN, TR-BDF2, SDIRK4,
    /// ESDIRK4, RODASP): the first `rannacher_steps` steps are each two backward-Euler
    /// half steps (it caps the observed order at 2, see `convergence`). Plain
    /// CN rings on a step initial state, and TR-BDF2's stability function is
    /// negative (about `-4.8 / |dt lambda|`) for stiff modes, so both would
    /// overshoot `[0, 1]` on the first large steps; the damped start removes
    /// the stiff content first and keeps second order.
    pub rannacher_steps: usize,
    /// Newton converges when `max |delta C| <= newton_tol`, or, for a
    /// nonlinear problem, when the increment's weighted RMS norm (weights
    /// `1 / (atol + rtol |C|)`), times the contraction rate observed with the
    /// current Jacobian (at most 1), is below `newton_kappa`: a small
    /// fraction of the local error the step is allowed anyway (as CVODE does).
    pub newton_tol: f64,
    /// See `newton_tol`; 0 demands `newton_tol` always.
    pub newton_kappa: f64,
    /// Shampine's filter `(I - s J)^{-1} e` on the error estimate: right for
    /// stiff diffusion (the raw estimate of a step initial state is far too
    /// pessimistic), but it also shrinks the estimate of fast advective
    /// errors by about the Courant number; turn it off for drift-dominated runs.
    /// RODASP does not use it: its estimate, the difference from its
    /// L-stable embedded solution, damps the stiff components itself.
    pub error_filter: bool,
    /// Newton iterations before a step is rejected and retried smaller.
    pub max_newton: usize,
    /// Accepted plus rejected steps before giving up.
    pub max_steps: usize,
    /// A drift whose amplitude grows in time ([`crate::Drift::BuildingExchange`])
    /// is frozen at its mean over intervals in which its growth factor
    /// `g = 1 - exp(-t/tau)` changes by at most this fraction of its value
    /// (the first interval ends at the diffusion time of one cell). The
    /// error of the freezing falls with the square of it (the midpoint
    /// rule); 0.02 keeps it near 1e-5 in C on the paper's problem.
    pub growth_step: f64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            scheme: Scheme::TrBdf2,
            rtol: 1e-6,
            atol: 1e-8,
            dt_fixed_s: None,
            dt_initial_s: None,
            dt_max_s: None,
            damped_start_s: None,
            dt_growth: 1.0,
            rannacher_steps: 4,
            newton_tol: 1e-12,
            newton_kappa: 0.1,
            error_filter: true,
            max_newton: 40,
            max_steps: 10_000_000,
            growth_step: 0.02,
        }
    }
}

impl SolverOptions {
    /// Checks the settings; errors name the field.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, x: f64| -> Result<()> {
            if !(x.is_finite() && x > 0.0) {
                return Err(PdeError::invalid(name, x, "finite and > 0"));
            }
            Ok(())
        };
        pos("rtol", self.rtol)?;
        pos("atol", self.atol)?;
        pos("newton_tol", self.newton_tol)?;
        if !(self.newton_kappa.is_finite() && (0.0..=1.0).contains(&self.newton_kappa)) {
            return Err(PdeError::invalid(
                "newton_kappa",
                self.newton_kappa,
                "0 <= newton_kappa <= 1",
            ));
        }
        if let Some(dt) = self.dt_fixed_s {
            pos("dt_s", dt)?;
        }
        if let Some(dt) = self.dt_initial_s {
            pos("dt_initial_s", dt)?;
        }
        if let Some(dt) = self.dt_max_s {
            pos("dt_max_s", dt)?;
        }
        if let Some(dt) = self.damped_start_s {
            pos("damped_start_s", dt)?;
        }
        if !(self.dt_growth.is_finite() && (1.0..=10.0).contains(&self.dt_growth)) {
            return Err(PdeError::invalid(
                "dt_growth",
                self.dt_growth,
                "1 <= dt_growth <= 10",
            ));
        }
        if let (true, Some(dt)) = (self.scheme.is_multistep(), self.dt_fixed_s) {
            return Err(PdeError::invalid(
                "dt_s",
                dt,
                &format!(
                    "absent with scheme = \"{}\" (it controls its own steps)",
                    self.scheme.name()
                ),
            ));
        }
        if !(self.growth_step.is_finite() && self.growth_step > 0.0 && self.growth_step <= 0.5) {
            return Err(PdeError::invalid(
                "growth_step",
                self.growth_step,
                "0 < growth_step <= 0.5",
            ));
        }
        if self.max_newton == 0 {
            return Err(PdeError::invalid("max_newton", 0, "an integer >= 1"));
        }
        Ok(())
    }
}
