//! The campaign's trends drawn beside the paper's digitized points, with
//! error bars from the scatter between seeds (D sigma(ln D)): Figs.
//! dep_mu, diff_omega, dep_rho (with q), delta_d, the drift, and the
//! per-slice Figs. micro_1 and micro_3 of the density-ratio trend (each
//! point's D_m(z) and v(z) averaged over its realisations, bars the
//! standard error of that mean).

use std::path::Path;

use super::points::TrendPoint;
use crate::error::Result;
use crate::figures::write_svg;
use crate::sweep::collect::{MicroProfile, TrendFits, TrendRow};
use crate::sweep::file::Parameter;
use crate::sweep::render::{across_runs_figures, trend_svg};

/// kiln's points as the figures name them.
const KILN_LABEL: &str = "kiln's DEM (bars: scatter between seeds)";

/// Draws every trend that has points into `dir`; returns (file, caption).
pub fn draw(
    dir: &Path,
    mu: Option<&[TrendPoint]>,
    omega: Option<&[TrendPoint]>,
    rho: Option<&[TrendPoint]>,
) -> Result<Vec<(String, String)>> {
    let mut figs = vec![];
    let rows = |p: &[TrendPoint]| -> Vec<TrendRow> { p.iter().map(TrendPoint::to_row).collect() };
    for (p, pts, file, fig) in [
        (Parameter::Mu, mu, "dep_mu.svg", "Fig. dep_mu"),
        (
            Parameter::OmegaRpm,
            omega,
            "diff_omega.svg",
            "Fig. diff_omega",
        ),
    ] {
        let Some(pts) = pts.filter(|p| !p.is_empty()) else {
            continue;
        };
        let r = rows(pts);
        let tf = TrendFits::of(p, &r);
        write_svg(&dir.join(file), &trend_svg(p, &r, &tf, KILN_LABEL)?)?;
        figs.push((
            file.to_string(),
            format!(
                "D against {} from kiln's DEM of the paper's scene (FV constant D on 5 revolutions; bars: the scatter between seeds) beside the paper's {fig}.",
                p.label()
            ),
        ));
    }
    if let Some(pts) = rho.filter(|p| !p.is_empty()) {
        let r = rows(pts);
        let tf = TrendFits::of(Parameter::DensityRatio, &r);
        let micro: Vec<(f64, Option<MicroProfile>)> =
            pts.iter().map(|p| (p.value, p.micro.clone())).collect();
        figs.extend(across_runs_figures(
            dir,
            Parameter::DensityRatio,
            &r,
            &micro,
            &tf,
        )?);
    }
    Ok(figs)
}
