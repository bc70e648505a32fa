//! Fig. profile: a concentration profile at t = 10 s with `||A||` shaded
//! (Eq. sigma integrates the shaded area between C and 1/2 over z < 0).

use super::{chart_svg, Axes, Series};
use crate::error::Result;

/// Draws the profile figure. `profiles` are (label, z_cm, c) curves; the
/// first one is shaded against 1/2 on `z < 0`.
pub fn svg(
    length_cm: f64,
    t_s: f64,
    profiles: &[(String, Vec<f64>, Vec<f64>)],
    paper: &[(f64, f64)],
) -> Result<String> {
    let h = 0.5 * length_cm;
    let mut series = vec![
        Series {
            label: "initial step".into(),
            points: vec![(-h, 1.0), (0.0, 1.0), (0.0, 0.0), (h, 0.0)],
            colour: 6,
            markers: false,
            dashed: false,
            y_err: vec![],
        },
        Series {
            label: "steady state C = 1/2".into(),
            points: vec![(-h, 0.5), (h, 0.5)],
            colour: 6,
            markers: false,
            dashed: true,
            y_err: vec![],
        },
    ];
    for (k, (label, z, c)) in profiles.iter().enumerate() {
        series.push(Series {
            label: label.clone(),
            points: z.iter().copied().zip(c.iter().copied()).collect(),
            colour: k,
            markers: false,
            dashed: false,
            y_err: vec![],
        });
    }
    if !paper.is_empty() {
        series.push(Series {
            label: "paper Fig. profile (DEM, digitized)".into(),
            points: paper.to_vec(),
            colour: 6,
            markers: true,
            dashed: false,
            y_err: vec![],
        });
    }
    let mut shade = vec![];
    if let Some((_, z, c)) = profiles.first() {
        shade.push((-h, 0.5));
        for (&zi, &ci) in z.iter().zip(c) {
            if zi <= 0.0 {
                shade.push((zi, ci));
            }
        }
        shade.push((0.0, 0.5));
    }
    chart_svg(
        &Axes {
            title: format!("Concentration profile at t = {t_s} s, ||A|| shaded (Fig. profile)"),
            x_label: "z (cm)".into(),
            y_label: "C, volume fraction of small particles".into(),
            x: (-h, h),
            y: (-0.05, 1.1),
            log_x: false,
            log_y: false,
            legend: plotters::prelude::SeriesLabelPosition::UpperRight,
        },
        &series,
        Some(&shade),
    )
}
