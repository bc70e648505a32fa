//! kiln-pde's convergence report (`kiln pde convergence`): grid and time
//! ladders, work-precision and the exact solutions' terms on the paper's
//! constant-D benchmark, as CSVs and SVGs.

use std::fmt::Write as _;
use std::path::Path;

use kiln_pde::convergence::{self, Benchmark, Run, SCHEMES};
use kiln_pde::file::write_atomic;
use kiln_pde::Scheme;

use crate::error::Result;
use crate::figures::{work_precision, write_svg};

fn runs_csv(runs: &[Run]) -> String {
    let mut s = String::from(
        "ladder,scheme,cells,tol,dt_s,wall_s,steps,l2_t1,max_t1,l2_t50,max_t50,reference\n",
    );
    for r in runs {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:.6e},{},{:.6e},{:.6e},{:.6e},{:.6e},{:?}",
            r.ladder,
            r.scheme.name(),
            r.cells,
            r.tol,
            r.dt_s,
            r.wall_s,
            r.steps,
            r.l2[0],
            r.max[0],
            r.l2[1],
            r.max[1],
            r.reference
        );
    }
    s
}

/// Observed orders of a ladder at time index `k`, per scheme.
pub fn orders(runs: &[Run], k: usize, by_dt: bool, floor: f64) -> Vec<(Scheme, Option<f64>)> {
    SCHEMES
        .iter()
        .filter(|s| runs.iter().any(|r| r.scheme == **s))
        .map(|&s| {
            let rs: Vec<&Run> = runs.iter().filter(|r| r.scheme == s).collect();
            let x: Vec<f64> = rs
                .iter()
                .map(|r| if by_dt { r.dt_s } else { 1.0 / r.cells as f64 })
                .collect();
            let e: Vec<f64> = rs.iter().map(|r| r.l2[k]).collect();
            (s, convergence::observed_order(&x, &e, floor))
        })
        .collect()
}

/// What the convergence report found.
#[derive(Debug, Clone)]
pub struct Report {
    /// Observed space order per scheme at t = 50 s.
    pub grid_orders: Vec<(Scheme, Option<f64>)>,
    /// Observed time order per scheme at t = 50 s.
    pub time_orders: Vec<(Scheme, Option<f64>)>,
}

/// Runs `kiln pde convergence`: CSVs and SVGs in `out`.
pub fn convergence(out: &Path, quick: bool) -> Result<Report> {
    let b = Benchmark::default();
    let cells: Vec<usize> = if quick {
        vec![50, 100, 200]
    } else {
        vec![50, 100, 200, 400, 800, 1600]
    };
    let grid = convergence::grid_ladder(&b, &cells)?;
    let dts: Vec<f64> = if quick {
        vec![1.0, 0.5, 0.25, 0.125]
    } else {
        vec![1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125]
    };
    let time = convergence::time_ladder(&b, 200, &dts)?;
    let wp_cells: Vec<usize> = if quick {
        vec![50, 200]
    } else {
        vec![50, 100, 200, 400, 800]
    };
    let tols: Vec<f64> = if quick {
        vec![1e-3, 1e-5]
    } else {
        vec![1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
    };
    let work = convergence::work_precision(&b, &wp_cells, &tols, if quick { 1 } else { 3 })?;
    let terms = convergence::exact_terms(&b, &[0.1, 1.0, 10.0, 50.0, 200.0]);

    let w = |name: &str, text: String| write_atomic(&out.join(name), text.as_bytes());
    w("grid.csv", runs_csv(&grid))?;
    w("time.csv", runs_csv(&time))?;
    w("work.csv", runs_csv(&work))?;
    let mut ts = String::from("method,t_s,terms,max_err,tail_bound\n");
    for r in &terms {
        let _ = writeln!(
            ts,
            "{},{},{},{:.3e},{:.3e}",
            r.method, r.t_s, r.terms, r.max_err, r.bound
        );
    }
    w("exact_terms.csv", ts)?;

    let grid_orders = orders(&grid, 1, false, 1e-12);
    let time_orders = orders(&time, 1, true, 1e-13);
    let svg = |name: &str, s: Result<String>| -> Result<()> { write_svg(&out.join(name), &s?) };
    svg(
        "pde_grid_convergence_t50.svg",
        work_precision::order_svg(&grid, 1, 50.0, false, &grid_orders),
    )?;
    svg(
        "pde_grid_convergence_t1.svg",
        work_precision::order_svg(&grid, 0, 1.0, false, &orders(&grid, 0, false, 1e-12)),
    )?;
    svg(
        "pde_time_convergence_t50.svg",
        work_precision::order_svg(&time, 1, 50.0, true, &time_orders),
    )?;
    svg(
        "pde_work_precision_t1.svg",
        work_precision::work_svg(&work, 0, 1.0, false),
    )?;
    svg(
        "pde_work_precision_t50.svg",
        work_precision::work_svg(&work, 1, 50.0, false),
    )?;
    svg(
        "pde_work_precision_max_t50.svg",
        work_precision::work_svg(&work, 1, 50.0, true),
    )?;
    svg("exact_terms.svg", work_precision::terms_svg(&terms))?;
    Ok(Report {
        grid_orders,
        time_orders,
    })
}

impl Report {
    /// The observed orders in words, a line each.
    pub fn lines(&self) -> [String; 2] {
        let fmt = |o: &[(Scheme, Option<f64>)]| {
            o.iter()
                .map(|(s, v)| {
                    format!(
                        "{} {}",
                        s.name(),
                        v.map(|x| format!("{x:.2}")).unwrap_or("n/a".into())
                    )
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        [
            format!(
                "  observed order in space (t = 50 s): {}",
                fmt(&self.grid_orders)
            ),
            format!(
                "  observed order in time  (t = 50 s, N = 200): {}",
                fmt(&self.time_orders)
            ),
        ]
    }
}
