//! What `kiln bench pde` measures, as library functions that return their
//! numbers (the command line prints them):
//!
//! - [`fastest`]: the fastest setting of [`ladder`] that reaches an L2 error
//!   at the cell centres at t = 50 s on the constant-D benchmark (the measure
//!   of SciPy's baseline), on SciPy's grid or on any of a ladder of grids;
//! - [`cell_step_rate`]: cell-steps per second with fixed steps;
//! - [`nonlinear_ladder`]: the SciPy baseline's nonlinear cases to t = 50 s
//!   over adaptive tolerances and graded fixed steps, each with its
//!   deviation from a tight reference;
//! - [`probe`]: one case of that ladder, solved repeatedly, with its counters
//!   (for profilers: under callgrind the counts do not move with the load).
//!
//! Wall times are the best of repeats ([`best_time`]); a comparison with a
//! peer code is a ratio measured in one run (`bench/compare_scipy.sh`).

use std::time::Instant;

use serde::Serialize;

use crate::convergence::{Benchmark, Reference};
use crate::error::Result;
use crate::model::Model;
use crate::step::{Scheme, Solution, Solver, SolverOptions, Stats};

/// Best wall time of `f` over at least 3 repeats and at least `min_s` in
/// total (at most 100,000 repeats).
pub fn best_time(min_s: f64, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    let start = Instant::now();
    let mut n = 0;
    while n < 3 || (start.elapsed().as_secs_f64() < min_s && n < 100_000) {
        let t0 = Instant::now();
        f();
        best = best.min(t0.elapsed().as_secs_f64());
        n += 1;
    }
    best
}

/// One configuration that reached the target.
#[derive(Debug, Clone, Serialize)]
pub struct Found {
    /// Best wall time of one solve to t = 50 s.
    pub wall_s: f64,
    /// Cells.
    pub cells: usize,
    /// The settings, in words.
    pub config: String,
    /// L2 error at the cell centres at t = 50 s.
    #[serde(rename = "l2_t50")]
    pub l2: f64,
    /// Accepted steps.
    pub steps: usize,
}

/// The ladders of solver settings the search runs: adaptive TR-BDF2, BDF
/// and NDF over tolerances, and TR-BDF2 on geometrically graded fixed steps
/// (first step, growth factor, largest step), each with one or two damped
/// start steps.
pub fn ladder() -> Vec<(String, SolverOptions)> {
    let mut v = vec![];
    for scheme in [Scheme::TrBdf2, Scheme::Bdf, Scheme::Ndf] {
        for tol in [1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6, 5e-7, 2e-7, 1e-7] {
            v.push((
                format!("{} adaptive rtol=atol={tol:e}", scheme.name()),
                SolverOptions {
                    scheme,
                    rtol: tol,
                    atol: tol,
                    ..Default::default()
                },
            ));
        }
    }
    for h0 in [0.03, 0.1, 0.2, 0.3] {
        for r in [1.5, 2.0, 3.0, 4.0] {
            for hmax in [0.5, 1.0, 1.5, 1.75, 2.0, 2.5, 3.0] {
                for damped in [1, 2] {
                    v.push((
                        format!("TR-BDF2 graded dt0={h0} s growth={r} dt_max={hmax} s, {damped} damped start steps"),
                        SolverOptions {
                            scheme: Scheme::TrBdf2,
                            dt_fixed_s: Some(h0),
                            dt_growth: r,
                            dt_max_s: Some(hmax),
                            rannacher_steps: damped,
                            ..Default::default()
                        },
                    ));
                }
            }
        }
    }
    v
}

/// The fastest configuration of [`ladder`] on any of `cells` reaching
/// L2 < `target` at t = 50 s; None when none does.
pub fn fastest(
    b: &Benchmark,
    model: &Model,
    cells: &[usize],
    target: f64,
) -> Result<Option<Found>> {
    // Accuracy of every configuration first (one solve each), then wall
    // times of the cheapest-looking ones (fewest cell-steps), then the
    // winner re-timed longer.
    let mut passing: Vec<(usize, usize, String, SolverOptions, f64, usize)> = vec![];
    for &n in cells {
        for (name, opts) in ladder() {
            let run = b.run("bench", opts, n, Reference::CellCentres, 1)?;
            if run.l2[1] < target {
                passing.push((n * run.steps, n, name, opts, run.l2[1], run.steps));
            }
        }
    }
    passing.sort_by_key(|p| p.0);
    let times = b.times_s;
    let mut best: Option<(Found, SolverOptions)> = None;
    for (_, n, name, opts, l2, steps) in passing.into_iter().take(12) {
        let mut s = Solver::new(model, n, opts)?;
        let w = best_time(0.05, || {
            s.run(&times, &mut |_, _| {}).unwrap();
        });
        if best.as_ref().is_none_or(|x| w < x.0.wall_s) {
            best = Some((
                Found {
                    wall_s: w,
                    cells: n,
                    config: name,
                    l2,
                    steps,
                },
                opts,
            ));
        }
    }
    let Some((mut f, opts)) = best else {
        return Ok(None);
    };
    let mut s = Solver::new(model, f.cells, opts)?;
    f.wall_s = best_time(0.5, || {
        s.run(&times, &mut |_, _| {}).unwrap();
    });
    Ok(Some(f))
}

/// Cell-steps per second of TR-BDF2 with fixed steps of 0.05 s, `steps`
/// steps on `cells` cells.
pub fn cell_step_rate(model: &Model, cells: usize, steps: usize) -> Result<f64> {
    let opts = SolverOptions {
        scheme: Scheme::TrBdf2,
        dt_fixed_s: Some(0.05),
        ..Default::default()
    };
    let mut s = Solver::new(model, cells, opts)?;
    let t_end = [0.05 * steps as f64];
    let w = best_time(0.3, || {
        s.run(&t_end, &mut |_, _| {}).unwrap();
    });
    Ok((cells * steps) as f64 / w)
}

/// One run of the nonlinear cases' ladder.
#[derive(Debug, Clone, Serialize)]
pub struct NonlinearRun {
    /// The scheme and its step-size settings, in words.
    pub scheme: String,
    /// rtol = atol (for the graded fixed steps: of the Newton stop only).
    pub tol: f64,
    /// Best wall time of one solve to t = 50 s.
    pub wall_s: f64,
    /// Max deviation at t = 50 s from the tight reference.
    pub max_dev_t50: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Smallest C.
    pub c_min: f64,
    /// Largest C.
    pub c_max: f64,
}

impl NonlinearRun {
    fn new(scheme: String, tol: f64, wall_s: f64, max_dev_t50: f64, stats: Stats) -> Self {
        NonlinearRun {
            scheme,
            tol,
            wall_s,
            max_dev_t50,
            steps: stats.steps,
            newton_iterations: stats.newton_iterations,
            c_min: stats.c_min,
            c_max: stats.c_max,
        }
    }
}

/// One nonlinear case of the ladder.
#[derive(Debug, Clone, Serialize)]
pub struct NonlinearCase {
    /// `driftsat`, `a100` or `a100sat`.
    pub case: String,
    /// Cells (SciPy's grid).
    pub cells: usize,
    /// The runs: adaptive ones, then the graded ones on the front of
    /// (Newton iterations, deviation).
    pub runs: Vec<NonlinearRun>,
    /// The reference profile at t = 50 s.
    pub reference_t50: Vec<f64>,
}

/// The output times of the nonlinear cases, s.
pub const NONLINEAR_TIMES_S: [f64; 4] = [0.1, 1.0, 10.0, 50.0];

/// The nonlinear case `name` (model `m`) to t = 50 s on N = 400 (SciPy's
/// grid), over a tolerance ladder of every scheme and graded fixed steps,
/// with the deviation from a tight-tolerance reference on the same grid
/// (the accuracy each run buys).
pub fn nonlinear_ladder(name: &str, m: &Model) -> Result<NonlinearCase> {
    let times = NONLINEAR_TIMES_S;
    // the reference: the fourth-order scheme at a tight tolerance
    let reference = Benchmark::nonlinear_reference(m, 400, &times)?;
    let dev50 = |sol: &Solution| Benchmark::deviation_at_end(sol, &reference);
    let mut runs = vec![];
    // (a) adaptive step size over tolerances
    for (scheme, damp, tol) in [
        (Scheme::TrBdf2, None),
        (Scheme::Sdirk4, None),
        (Scheme::Esdirk4, None),
        (Scheme::Rodas4p, None),
        (Scheme::Bdf, None),
        (Scheme::Bdf, Some(0.01)),
        (Scheme::Bdf, Some(0.05)),
        (Scheme::Ndf, None),
        (Scheme::Ndf, Some(0.01)),
        (Scheme::Ndf, Some(0.05)),
    ]
    .into_iter()
    .flat_map(|(s, d)| [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10].map(|t| (s, d, t)))
    {
        let opts = SolverOptions {
            scheme,
            rtol: tol,
            atol: tol,
            damped_start_s: damp,
            ..Default::default()
        };
        let mut s = Solver::new(m, 400, opts)?;
        let sol = s.solve(&times)?;
        let w = best_time(0.2, || {
            s.run(&times, &mut |_, _| {}).unwrap();
        });
        let label = format!(
            "{}{}",
            scheme.name(),
            damp.map(|d| format!(" damped start {d} s"))
                .unwrap_or_default()
        );
        runs.push(NonlinearRun::new(label, tol, w, dev50(&sol), sol.stats));
    }
    // (b) graded fixed steps (no error control: the schedule is a setting
    //     the search picks, as the tolerance is above), each solved once;
    //     only the runs on the front of (Newton iterations, deviation) are
    //     timed
    let mut graded = vec![];
    for scheme in [
        Scheme::TrBdf2,
        Scheme::Sdirk4,
        Scheme::Esdirk4,
        Scheme::Rodas4p,
    ] {
        for h0 in [0.003, 0.01, 0.03, 0.1] {
            for r in [1.3, 1.6, 2.0, 3.0] {
                for hmax in [0.5, 1.0, 2.0, 4.0] {
                    for damped in [1, 2] {
                        for tol in [1e-5, 1e-7, 1e-9] {
                            let opts = SolverOptions {
                                scheme,
                                dt_fixed_s: Some(h0),
                                dt_growth: r,
                                dt_max_s: Some(hmax),
                                rannacher_steps: damped,
                                rtol: tol,
                                atol: tol,
                                ..Default::default()
                            };
                            let sol =
                                Solver::new(m, 400, opts).and_then(|mut s| s.solve(&times))?;
                            let label = format!(
                                "{} graded dt0={h0} s growth={r} dt_max={hmax} s, {damped} damped start steps, Newton",
                                scheme.name()
                            );
                            graded.push((dev50(&sol), label, tol, opts, sol.stats));
                        }
                    }
                }
            }
        }
    }
    graded.sort_by(|a, b| {
        (a.4.newton_iterations.cmp(&b.4.newton_iterations)).then(a.0.total_cmp(&b.0))
    });
    let mut best_dev = f64::INFINITY;
    for (dev, label, tol, opts, stats) in graded {
        if dev >= best_dev {
            continue;
        }
        best_dev = dev;
        let mut s = Solver::new(m, 400, opts)?;
        let w = best_time(0.2, || {
            s.run(&times, &mut |_, _| {}).unwrap();
        });
        runs.push(NonlinearRun::new(label, tol, w, dev, stats));
    }
    Ok(NonlinearCase {
        case: name.to_string(),
        cells: 400,
        runs,
        reference_t50: reference.profiles[3].clone(),
    })
}

/// Everything `kiln bench pde` measures.
#[derive(Debug, Clone, Serialize)]
pub struct PdeBench {
    /// The L2 error to reach at t = 50 s.
    pub target_l2_t50: f64,
    /// The fastest configuration on SciPy's grid (N = 400).
    pub same_grid: Found,
    /// The fastest on any grid of the ladder (N = 200 to 500).
    pub any_grid: Found,
    /// Cells of the cell-step rates.
    pub rate_cells: usize,
    /// Cell-steps per second, constant D.
    pub cell_steps_per_s_linear: f64,
    /// Cell-steps per second, the nonlinear D(C) of the `a100` case.
    pub cell_steps_per_s_nonlinear_a100: f64,
    /// The nonlinear cases.
    pub nonlinear: Vec<NonlinearCase>,
}

/// Runs every measurement of `kiln bench pde`; None when no configuration
/// of the ladders reaches `target_l2`.
pub fn run(target_l2: f64) -> Result<Option<PdeBench>> {
    let b = Benchmark::default();
    let model = Model::paper(b.length_m, b.d_m2_s);
    let same = fastest(&b, &model, &[400], target_l2)?;
    let any = fastest(&b, &model, &[200, 250, 300, 350, 400, 500], target_l2)?;
    let (Some(same_grid), Some(any_grid)) = (same, any) else {
        return Ok(None);
    };
    let (cells, steps) = (10_000, 200);
    let cases = b.nonlinear_cases();
    Ok(Some(PdeBench {
        target_l2_t50: target_l2,
        same_grid,
        any_grid,
        rate_cells: cells,
        cell_steps_per_s_linear: cell_step_rate(&model, cells, steps)?,
        cell_steps_per_s_nonlinear_a100: cell_step_rate(&cases[1].1, cells, steps)?,
        nonlinear: cases
            .iter()
            .map(|(name, m)| nonlinear_ladder(name, m))
            .collect::<Result<_>>()?,
    }))
}

/// The nonlinear cases of the SciPy baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NonlinearCaseName {
    /// D = 0.022 cm^2/s, J = v0 sin(pi z / L) C (1 - C), Pe = 1000.
    #[default]
    Driftsat,
    /// D = 0.022 (1 + 100 C) cm^2/s.
    A100,
    /// Both.
    A100sat,
}

/// Graded fixed steps of a probe.
#[derive(Debug, Clone, Copy)]
pub struct Graded {
    /// First step, s.
    pub dt0_s: f64,
    /// Each step over the last.
    pub growth: f64,
    /// Largest step, s.
    pub dt_max_s: f64,
    /// Damped (Rannacher) start steps.
    pub damped_steps: usize,
}

/// Settings of [`probe`].
#[derive(Debug, Clone, Copy)]
pub struct ProbeOptions {
    /// The case.
    pub case: NonlinearCaseName,
    /// The scheme.
    pub scheme: Scheme,
    /// rtol = atol (with graded steps: the Newton stop only).
    pub tol: f64,
    /// The BDF's damped start, s (adaptive steps only).
    pub damped_start_s: Option<f64>,
    /// Graded fixed steps instead of adaptive ones.
    pub graded: Option<Graded>,
    /// Also the deviation at t = 50 s from the tight reference.
    pub deviation: bool,
    /// Also the accepted steps up to each output time.
    pub steps_upto: bool,
    /// Timed repeats of the solve (0: none).
    pub reps: usize,
}

/// What [`probe`] measured.
#[derive(Debug, Clone, Serialize)]
pub struct ProbeReport {
    /// The counters of one solve.
    #[serde(skip)]
    pub stats: Stats,
    /// `sum_i (i + 1) C_i` of the t = 50 s profile: a solve's fingerprint.
    pub checksum_t50: f64,
    /// Accepted steps up to each output time but the last.
    pub steps_upto: Option<Vec<(f64, usize)>>,
    /// Max deviation at t = 50 s from the reference.
    pub max_dev_t50: Option<f64>,
    /// Mean wall time of one solve over the repeats, s.
    pub mean_wall_s: Option<f64>,
}

/// One case of [`nonlinear_ladder`] on N = 400 to t = 50 s with the
/// settings `o`, solved once and then `o.reps` times.
pub fn probe(o: &ProbeOptions) -> Result<ProbeReport> {
    let [driftsat, a100, a100sat] = Benchmark::default().nonlinear_cases();
    let model = match o.case {
        NonlinearCaseName::Driftsat => driftsat.1,
        NonlinearCaseName::A100 => a100.1,
        NonlinearCaseName::A100sat => a100sat.1,
    };
    let opts = match o.graded {
        Some(g) => SolverOptions {
            scheme: o.scheme,
            rtol: o.tol,
            atol: o.tol,
            dt_fixed_s: Some(g.dt0_s),
            dt_growth: g.growth,
            dt_max_s: Some(g.dt_max_s),
            rannacher_steps: g.damped_steps,
            ..Default::default()
        },
        None => SolverOptions {
            scheme: o.scheme,
            rtol: o.tol,
            atol: o.tol,
            damped_start_s: o.damped_start_s,
            ..Default::default()
        },
    };
    let times = NONLINEAR_TIMES_S;
    let mut s = Solver::new(&model, 400, opts)?;
    let sol = s.solve(&times)?;
    // where the steps go: those of the same solve up to each output time
    // (the output times are landed on, so these are the full solve's first steps)
    let steps_upto = if o.steps_upto {
        let mut v = vec![];
        for k in 1..times.len() {
            let steps = Solver::new(&model, 400, opts)?
                .solve(&times[..k])?
                .stats
                .steps;
            v.push((times[k - 1], steps));
        }
        Some(v)
    } else {
        None
    };
    let checksum_t50 = sol.profiles[3]
        .iter()
        .enumerate()
        .map(|(i, c)| c * (i + 1) as f64)
        .sum();
    let max_dev_t50 = if o.deviation {
        let reference = Benchmark::nonlinear_reference(&model, 400, &times)?;
        Some(Benchmark::deviation_at_end(&sol, &reference))
    } else {
        None
    };
    let mean_wall_s = if o.reps > 0 {
        let t = Instant::now();
        for _ in 0..o.reps {
            s.run(&times, &mut |_, _| {})?;
        }
        Some(t.elapsed().as_secs_f64() / o.reps as f64)
    } else {
        None
    };
    Ok(ProbeReport {
        stats: sol.stats,
        checksum_t50,
        steps_upto,
        max_dev_t50,
        mean_wall_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_probe_reports_its_counters_and_a_fingerprint() {
        let o = ProbeOptions {
            case: NonlinearCaseName::A100,
            scheme: Scheme::TrBdf2,
            tol: 1e-5,
            damped_start_s: None,
            graded: None,
            deviation: false,
            steps_upto: true,
            reps: 0,
        };
        let r = probe(&o).unwrap();
        assert!(r.stats.steps > 0 && r.checksum_t50.is_finite());
        let upto = r.steps_upto.unwrap();
        assert_eq!(upto.len(), 3);
        assert!(upto.windows(2).all(|w| w[0].1 <= w[1].1));
        assert!(upto[2].1 <= r.stats.steps);
        assert!(r.mean_wall_s.is_none() && r.max_dev_t50.is_none());
    }
}
