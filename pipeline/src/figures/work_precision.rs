//! kiln-pde's work-precision and convergence diagrams.

use super::{chart_svg, range, Axes, Series};
use crate::error::Result;
use kiln_pde::convergence::{Run, TermsRow};
use kiln_pde::Scheme;

fn scheme_colour(s: Scheme) -> usize {
    match s {
        Scheme::BackwardEuler => 0,
        Scheme::CrankNicolson => 1,
        Scheme::TrBdf2 => 2,
        Scheme::Sdirk4 => 3,
        Scheme::Bdf => 4,
        Scheme::Ndf => 5,
        Scheme::Esdirk4 => 6,
        Scheme::Rodas4p => 7,
    }
}

/// The points as markers (labelled) joined by an unlabelled line.
fn markers_and_line(label: String, points: Vec<(f64, f64)>, colour: usize) -> [Series; 2] {
    [
        Series {
            label,
            points: points.clone(),
            colour,
            markers: true,
            dashed: false,
            y_err: vec![],
        },
        Series {
            label: String::new(),
            points,
            colour,
            markers: false,
            dashed: false,
            y_err: vec![],
        },
    ]
}

/// L2 (or max) error at time index `k` against wall time, one curve per
/// scheme and grid.
pub fn work_svg(runs: &[Run], k: usize, t_s: f64, max_norm: bool) -> Result<String> {
    let mut series = vec![];
    let mut keys: Vec<(Scheme, usize)> = runs.iter().map(|r| (r.scheme, r.cells)).collect();
    keys.dedup();
    let mut labelled = vec![];
    for &(scheme, cells) in &keys {
        let mut pts: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| r.scheme == scheme && r.cells == cells)
            .map(|r| (r.wall_s, if max_norm { r.max[k] } else { r.l2[k] }))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let cells_of: Vec<usize> = keys.iter().filter(|k| k.0 == scheme).map(|k| k.1).collect();
        let label = if labelled.contains(&scheme) {
            String::new()
        } else {
            labelled.push(scheme);
            format!("{} (lines: N = {:?})", scheme.name(), cells_of)
        };
        series.extend(markers_and_line(label, pts, scheme_colour(scheme)));
    }
    let x = range(runs.iter().map(|r| r.wall_s), true);
    let y = range(
        runs.iter()
            .map(|r| if max_norm { r.max[k] } else { r.l2[k] }),
        true,
    );
    let norm = if max_norm {
        "max error"
    } else {
        "L2 error (cm^1/2)"
    };
    chart_svg(
        &Axes {
            title: format!(
                "Work-precision, constant-D benchmark, t = {t_s} s (points: tolerances)"
            ),
            x_label: "wall time of one solve to t = 50 s (s)".into(),
            y_label: format!("{norm} vs exact cell averages"),
            x,
            y,
            log_x: true,
            log_y: true,
            legend: plotters::prelude::SeriesLabelPosition::UpperRight,
        },
        &series,
        None,
    )
}

/// Error against h (grid ladder) or dt (time ladder), with the observed order in the legend.
pub fn order_svg(
    runs: &[Run],
    k: usize,
    t_s: f64,
    by_dt: bool,
    orders: &[(Scheme, Option<f64>)],
) -> Result<String> {
    let mut series = vec![];
    for &(scheme, order) in orders {
        let pts: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| r.scheme == scheme)
            .map(|r| (if by_dt { r.dt_s } else { 7.0 / r.cells as f64 }, r.l2[k]))
            .collect();
        let o = order
            .map(|o| format!("{o:.2}"))
            .unwrap_or_else(|| "n/a".into());
        series.extend(markers_and_line(
            format!("{} (observed order {o})", scheme.name()),
            pts,
            scheme_colour(scheme),
        ));
    }
    let xs = runs
        .iter()
        .map(|r| if by_dt { r.dt_s } else { 7.0 / r.cells as f64 });
    let (what, xl) = if by_dt {
        ("time (fixed dt, vs the semi-discrete solution)", "dt (s)")
    } else {
        ("space (tight tolerance, vs exact cell averages)", "h (cm)")
    };
    chart_svg(
        &Axes {
            title: format!("Convergence in {what}, t = {t_s} s"),
            x_label: xl.into(),
            y_label: "L2 error (cm^1/2)".into(),
            x: range(xs, true),
            y: range(runs.iter().map(|r| r.l2[k]), true),
            log_x: true,
            log_y: true,
            legend: plotters::prelude::SeriesLabelPosition::LowerRight,
        },
        &series,
        None,
    )
}

/// Exact solutions: error against number of terms, with the tail bounds.
pub fn terms_svg(rows: &[TermsRow]) -> Result<String> {
    let mut series = vec![];
    let mut times: Vec<f64> = rows.iter().map(|r| r.t_s).collect();
    times.dedup();
    for (k, &t) in times.iter().enumerate() {
        for (m, dashed) in [("series", false), ("images", true)] {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.t_s == t && r.method == m)
                .map(|r| (r.terms as f64, r.max_err.max(1e-17)))
                .collect();
            series.push(Series {
                label: format!("{m}{}, t = {t} s", if dashed { " (dashed)" } else { "" }),
                points: pts,
                colour: k,
                markers: false,
                dashed,
                y_err: vec![],
            });
        }
    }
    chart_svg(
        &Axes {
            title: "Exact slice averages (22 slices): error against number of terms".into(),
            x_label: "terms (images: 2M+1 erf pairs)".into(),
            y_label: "max error (floored at 1e-17)".into(),
            x: (0.8, 100.0),
            y: (1e-17, 2.0),
            log_x: true,
            log_y: true,
            legend: plotters::prelude::SeriesLabelPosition::Coordinate(470, 190),
        },
        &series,
        None,
    )
}
