//! Error against run time: the constant-D benchmark of the paper (L = 7 cm,
//! D = 0.022 cm^2/s, step at z = 0) solved over ladders of grids, schemes,
//! tolerances and fixed steps, with errors against the exact cell averages at
//! t = 1 s and t = 50 s; and the exact solutions against their number of terms.
//!
//! Errors are `L2 = sqrt(h sum_i e_i^2)` in cm^0.5 (the continuous L2 norm
//! over the cylinder) and `max = max_i |e_i|`.

use std::time::Instant;

use crate::error::Result;
use crate::exact::{discrete, images, series, StepSolution};
use crate::grid::Grid;
use crate::model::{Diffusion, Drift, DriftProfile, Model};
use crate::step::{Scheme, Solver, SolverOptions};

/// The benchmark: L = 7 cm, D = 0.022 cm^2/s, output at 1 s and 50 s.
#[derive(Debug, Clone, Copy)]
pub struct Benchmark {
    /// L in m.
    pub length_m: f64,
    /// D in m^2/s.
    pub d_m2_s: f64,
    /// The two times at which errors are measured (s).
    pub times_s: [f64; 2],
}

impl Default for Benchmark {
    fn default() -> Self {
        Benchmark {
            length_m: 0.07,
            d_m2_s: 2.2e-6,
            times_s: [1.0, 50.0],
        }
    }
}

impl Benchmark {
    /// The nonlinear cases of the SciPy baseline (the peers'
    /// `bench_stiff.py`) on this benchmark's problem: `driftsat`, the
    /// exchange drift `J = v(z) C (1 - C)` with `v = v0 sin(pi z / L)` at the
    /// Peclet number `v0 L / D = 1000` (a table with its nodes on the faces
    /// of 400 cells), `a100`, `D = D0 (1 + 100 C)`, and `a100sat`, both
    /// at once: a nonlinear D(C) with a drift (the peers' solver takes the
    /// two together; their `bench_stiff.py` has each alone).
    pub fn nonlinear_cases(&self) -> [(&'static str, Model); 3] {
        let (l, d) = (self.length_m, self.d_m2_s);
        let base = Model::paper(l, d);
        let z_m: Vec<f64> = (0..=400).map(|k| -0.5 * l + l * k as f64 / 400.0).collect();
        let value = z_m
            .iter()
            .map(|z| (std::f64::consts::PI * z / l).sin())
            .collect();
        let driftsat = Model {
            drift: Drift::Exchange {
                u_m_s: 1000.0 * d / l,
                profile: DriftProfile::Table { z_m, value },
            },
            ..base.clone()
        };
        let a100 = Model {
            diffusion: Diffusion::Linear {
                d0: d,
                d1: 101.0 * d,
            },
            ..base
        };
        let a100sat = Model {
            diffusion: a100.diffusion.clone(),
            ..driftsat.clone()
        };
        [("driftsat", driftsat), ("a100", a100), ("a100sat", a100sat)]
    }

    /// The reference the nonlinear cases' deviations are measured from:
    /// `model` on `cells` cells by SDIRK4 at rtol = atol = 1e-11.
    pub fn nonlinear_reference(
        model: &Model,
        cells: usize,
        times_s: &[f64],
    ) -> Result<crate::step::Solution> {
        let tight = SolverOptions {
            scheme: Scheme::Sdirk4,
            rtol: 1e-11,
            atol: 1e-11,
            ..Default::default()
        };
        Solver::new(model, cells, tight)?.solve(times_s)
    }

    /// The deviation the nonlinear cases report: max |C - C_ref| over the
    /// cells at the last output time of `sol` against `reference` (from
    /// [`Benchmark::nonlinear_reference`] at the same times and cells).
    pub fn deviation_at_end(sol: &crate::step::Solution, reference: &crate::step::Solution) -> f64 {
        let (Some(a), Some(b)) = (sol.profiles.last(), reference.profiles.last()) else {
            return 0.0;
        };
        a.iter()
            .zip(b)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }
}

/// What reference an error is measured against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reference {
    /// The exact cell averages of the PDE solution (space and time error).
    CellAverages,
    /// The exact solution at the cell centres (as SciPy's baseline measures).
    CellCentres,
    /// The semi-discrete solution integrated exactly in time (time error only).
    SemiDiscrete,
}

/// One run of a ladder.
#[derive(Debug, Clone)]
pub struct Run {
    /// `grid`, `time` or `work`.
    pub ladder: &'static str,
    /// The scheme.
    pub scheme: Scheme,
    /// Cells.
    pub cells: usize,
    /// Tolerance (adaptive) or NaN.
    pub tol: f64,
    /// Fixed step in s, or NaN.
    pub dt_s: f64,
    /// Best-of wall time of one solve to 50 s, seconds.
    pub wall_s: f64,
    /// Accepted steps.
    pub steps: usize,
    /// L2 and max errors at the two times (cm^0.5, dimensionless).
    pub l2: [f64; 2],
    /// Max errors at the two times.
    pub max: [f64; 2],
    /// Reference used.
    pub reference: Reference,
}

impl Benchmark {
    /// The exact solution.
    pub fn exact(&self) -> StepSolution {
        StepSolution::paper(self.length_m, self.d_m2_s).expect("valid benchmark")
    }

    /// The reference values on `cells` cells at both times.
    pub fn reference(&self, cells: usize, reference: Reference) -> Result<[Vec<f64>; 2]> {
        let g = Grid::new(self.length_m, cells)?;
        let ex = self.exact();
        let one = |t: f64| -> Vec<f64> {
            match reference {
                Reference::CellAverages => (0..cells)
                    .map(|i| ex.average(g.face(i), g.face(i + 1), t, 1e-15))
                    .collect(),
                Reference::CellCentres => (0..cells)
                    .map(|i| ex.point(g.centre(i), t, 1e-15))
                    .collect(),
                Reference::SemiDiscrete => {
                    let c0 = Model::paper(self.length_m, self.d_m2_s)
                        .initial
                        .cell_averages(&g);
                    discrete::semi_discrete(&c0, g.h(), self.d_m2_s, t)
                }
            }
        };
        Ok([one(self.times_s[0]), one(self.times_s[1])])
    }

    /// Runs one configuration: best of `repeats` wall times, errors against `reference`.
    pub fn run(
        &self,
        ladder: &'static str,
        opts: SolverOptions,
        cells: usize,
        reference: Reference,
        repeats: usize,
    ) -> Result<Run> {
        let model = Model::paper(self.length_m, self.d_m2_s);
        let refs = self.reference(cells, reference)?;
        let mut solver = Solver::new(&model, cells, opts)?;
        let mut best = f64::INFINITY;
        let mut profiles = vec![];
        for _ in 0..repeats.max(1) {
            let t0 = Instant::now();
            let sol = solver.solve(&self.times_s)?;
            best = best.min(t0.elapsed().as_secs_f64());
            profiles = sol.profiles;
        }
        let h_cm = self.length_m / cells as f64 * 100.0;
        let mut l2 = [0.0; 2];
        let mut max = [0.0; 2];
        for k in 0..2 {
            let (s2, m) = profiles[k]
                .iter()
                .zip(&refs[k])
                .fold((0.0, 0.0f64), |(s, m), (a, b)| {
                    let e = a - b;
                    (s + e * e, m.max(e.abs()))
                });
            l2[k] = (s2 * h_cm).sqrt();
            max[k] = m;
        }
        Ok(Run {
            ladder,
            scheme: opts.scheme,
            cells,
            tol: if opts.dt_fixed_s.is_some() {
                f64::NAN
            } else {
                opts.rtol
            },
            dt_s: opts.dt_fixed_s.unwrap_or(f64::NAN),
            wall_s: best,
            steps: solver.stats().steps,
            l2,
            max,
            reference,
        })
    }
}

/// The schemes.
pub const SCHEMES: [Scheme; 8] = [
    Scheme::BackwardEuler,
    Scheme::CrankNicolson,
    Scheme::TrBdf2,
    Scheme::Sdirk4,
    Scheme::Esdirk4,
    Scheme::Rodas4p,
    Scheme::Bdf,
    Scheme::Ndf,
];

/// Grid ladder at a tight tolerance: the space error and its order.
pub fn grid_ladder(b: &Benchmark, cells: &[usize]) -> Result<Vec<Run>> {
    let mut out = vec![];
    for &scheme in &SCHEMES[1..] {
        for &n in cells {
            let opts = SolverOptions {
                scheme,
                rtol: 1e-10,
                atol: 1e-12,
                ..Default::default()
            };
            out.push(b.run("grid", opts, n, Reference::CellAverages, 1)?);
        }
    }
    Ok(out)
}

/// Fixed-step ladder on one grid against the semi-discrete exact solution:
/// the time error and its order.
pub fn time_ladder(b: &Benchmark, cells: usize, dts: &[f64]) -> Result<Vec<Run>> {
    let mut out = vec![];
    // the one-step schemes (BDF and NDF choose their own steps)
    for &scheme in SCHEMES.iter().filter(|s| !s.is_multistep()) {
        for &dt in dts {
            // the fourth-order schemes without the damped start:
            // backward-Euler start steps would cap their observed order at 2.
            let rannacher_steps = if scheme.order() == 4 {
                0
            } else {
                SolverOptions::default().rannacher_steps
            };
            let opts = SolverOptions {
                scheme,
                dt_fixed_s: Some(dt),
                rannacher_steps,
                ..Default::default()
            };
            out.push(b.run("time", opts, cells, Reference::SemiDiscrete, 1)?);
        }
    }
    Ok(out)
}

/// Work-precision: every scheme over grids and tolerances, errors against
/// the exact cell averages, best of `repeats` wall times.
pub fn work_precision(
    b: &Benchmark,
    cells: &[usize],
    tols: &[f64],
    repeats: usize,
) -> Result<Vec<Run>> {
    let mut out = vec![];
    for &scheme in &SCHEMES {
        for &n in cells {
            for &tol in tols {
                if scheme == Scheme::BackwardEuler && tol < 1e-7 {
                    continue; // first order: millions of steps, nothing to learn
                }
                let opts = SolverOptions {
                    scheme,
                    rtol: tol,
                    atol: tol,
                    ..Default::default()
                };
                out.push(b.run("work", opts, n, Reference::CellAverages, repeats)?);
            }
        }
    }
    Ok(out)
}

/// Observed order: least-squares slope of `log err` against `log x` (x = h
/// or dt), over the runs whose error is above `floor`.
pub fn observed_order(x: &[f64], err: &[f64], floor: f64) -> Option<f64> {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(err)
        .filter(|(_, &e)| e > floor && e.is_finite())
        .map(|(&a, &e)| (a.ln(), e.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mx) * (p.1 - my), b + (p.0 - mx).powi(2))
    });
    Some(sxy / sxx)
}

/// Error of the exact representations against their number of terms.
#[derive(Debug, Clone)]
pub struct TermsRow {
    /// `series` or `images`.
    pub method: &'static str,
    /// Time in s.
    pub t_s: f64,
    /// Number of terms (images: erf pairs, `2M + 1`).
    pub terms: usize,
    /// Largest error over 22 slice averages against a converged value.
    pub max_err: f64,
    /// The rigorous tail bound for that number of terms.
    pub bound: f64,
}

/// Series and images, 22 slices, several t, against the converged value.
pub fn exact_terms(b: &Benchmark, times_s: &[f64]) -> Vec<TermsRow> {
    let ex = b.exact();
    let slices = 22;
    let w = b.length_m / slices as f64;
    let z0 = -0.5 * b.length_m;
    let mut out = vec![];
    for &t in times_s {
        let truth: Vec<f64> = (0..slices)
            .map(|k| ex.average(z0 + k as f64 * w, z0 + (k + 1) as f64 * w, t, 1e-16))
            .collect();
        for k in [1usize, 2, 3, 5, 8, 13, 21, 34, 55, 89] {
            let e = (0..slices)
                .map(|j| {
                    (series::average(&ex, z0 + j as f64 * w, z0 + (j + 1) as f64 * w, t, k)
                        - truth[j])
                        .abs()
                })
                .fold(0.0, f64::max);
            out.push(TermsRow {
                method: "series",
                t_s: t,
                terms: k,
                max_err: e,
                bound: series::tail_bound(&ex, t, k, w),
            });
        }
        for m in 1usize..=4 {
            let e = (0..slices)
                .map(|j| {
                    (images::average(&ex, z0 + j as f64 * w, z0 + (j + 1) as f64 * w, t, m)
                        - truth[j])
                        .abs()
                })
                .fold(0.0, f64::max);
            out.push(TermsRow {
                method: "images",
                t_s: t,
                terms: 2 * m + 1,
                max_err: e,
                bound: images::tail_bound(&ex, t, m),
            });
        }
    }
    out
}
