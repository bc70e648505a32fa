//! Fig. sigma: the norm of Eq. (sigma) against sqrt(t), with the short-time
//! form of Eq. (short_t), which holds for the squared norm.

use super::{chart_svg, Axes, Series};
use crate::error::Result;
use kiln_pde::exact::norm;

/// Draws exact `||A||^2/||A0||^2` and `||A||/||A0||` for each D (m^2/s),
/// Eq. (short_t), and the paper's digitized points.
pub fn svg(length_m: f64, ds_m2_s: &[f64], t_max_s: f64, paper: &[(f64, f64)]) -> Result<String> {
    let n0 = norm::norm_sq_initial(length_m);
    let mut series = vec![];
    for (k, &d) in ds_m2_s.iter().enumerate() {
        let pts: Vec<(f64, f64)> = (0..=200)
            .map(|i| {
                let st = t_max_s.sqrt() * i as f64 / 200.0;
                (st, norm::norm_sq(length_m, d, st * st) / n0)
            })
            .collect();
        let dcm = d * 1e4;
        series.push(Series {
            label: format!("exact ||A||^2/||A0||^2, D = {dcm:.3} cm^2/s"),
            points: pts.clone(),
            colour: 2 * k,
            markers: false,
            dashed: false,
            y_err: vec![],
        });
        series.push(Series {
            label: format!("exact ||A||/||A0||, D = {dcm:.3} cm^2/s"),
            points: pts.iter().map(|&(x, y)| (x, y.sqrt())).collect(),
            colour: 2 * k,
            markers: false,
            dashed: true,
            y_err: vec![],
        });
        let short: Vec<(f64, f64)> = (0..=50)
            .map(|i| {
                let st = t_max_s.sqrt() * i as f64 / 50.0;
                (st, norm::norm_sq_short_t(length_m, d, st * st) / n0)
            })
            .filter(|p| p.1 > 0.0)
            .collect();
        series.push(Series {
            label: format!("Eq. (short_t) for ||A||^2, D = {dcm:.3} cm^2/s"),
            points: short,
            colour: 2 * k + 1,
            markers: false,
            dashed: true,
            y_err: vec![],
        });
    }
    if !paper.is_empty() {
        series.push(Series {
            label: "paper Fig. sigma (DEM, digitized)".into(),
            points: paper.to_vec(),
            colour: 6,
            markers: true,
            dashed: false,
            y_err: vec![],
        });
    }
    chart_svg(
        &Axes {
            title: "Norm of A(t) against sqrt(t) (Fig. sigma, Eq. short_t)".into(),
            x_label: "sqrt(t) (s^1/2)".into(),
            y_label: "normalised norm".into(),
            x: (0.0, t_max_s.sqrt()),
            y: (0.0, 1.05),
            log_x: false,
            log_y: false,
            legend: plotters::prelude::SeriesLabelPosition::LowerLeft,
        },
        &series,
        None,
    )
}
