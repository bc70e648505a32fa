//! The paper's trend figures from its digitized data alone, with kiln-fits'
//! refits of them (Figs. dep_mu, diff_omega, dep_rho, delta_d, micro_1,
//! micro_3): what `kiln demo` shows beside kiln's own runs.

use std::path::Path;

use crate::error::Result;
use plotters::prelude::SeriesLabelPosition as Pos;

use super::{axes_around as axes, chart_svg, curve, range, write_svg, Series};
use crate::paper;
use kiln_fits::trends;

/// The paper's points (markers) and their error bars (columns 2 and 3, where the CSV has them).
fn points_with_bars(csv: &str, label: &str, colour: usize) -> Vec<Series> {
    vec![Series {
        label: label.into(),
        points: paper::columns(csv, 0, 1),
        colour,
        markers: true,
        ..Series::default()
    }
    .with_interval(paper::columns(csv, 2, 3))]
}

/// Writes the paper's trend figures into `out`; returns (file, caption).
pub fn paper_figures(out: &Path) -> Result<Vec<(String, String)>> {
    let mut figs = vec![];
    let xy = |csv: &str| -> (Vec<f64>, Vec<f64>) { paper::columns(csv, 0, 1).into_iter().unzip() };

    // Fig. dep_mu
    let mut s = points_with_bars(paper::FIG_DEP_MU, "the paper (Fig. dep_mu, digitized)", 1);
    let (x, y) = xy(paper::FIG_DEP_MU);
    let span = range(x.iter().copied(), false);
    if let Ok(l) = trends::line(&x, &y) {
        let v = l.values.clone();
        s.push(curve(
            &format!(
                "kiln-fits line: D = {:.4} {} mu (cm^2/s)",
                v[0],
                crate::figures::signed_term(v[1])
            ),
            span,
            2,
            false,
            |u| v[0] + v[1] * u,
        ));
    }
    let mut a = axes(
        "D against mu (Fig. dep_mu)",
        "mu of the small particles",
        "D (cm^2/s)",
        &s,
        Pos::UpperLeft,
    );
    // from zero, as the paper's
    a.y.0 = a.y.0.min(0.0);
    write_svg(&out.join("fig_dep_mu.svg"), &chart_svg(&a, &s, None)?)?;
    figs.push(("fig_dep_mu.svg".into(), "The paper's Fig. dep_mu (digitized, with its error bars): D against the small particles' friction, with kiln-fits' line through it.".into()));

    // Fig. diff_omega
    let mut s = points_with_bars(
        paper::FIG_DEP_OMEGA,
        "the paper (Fig. diff_omega, digitized)",
        1,
    );
    let (x, y) = xy(paper::FIG_DEP_OMEGA);
    let span = (0.0, x.iter().copied().fold(0.0, f64::max));
    s.push(curve(
        &format!(
            "the paper's Hogg line, {:.2e} Omega",
            paper::FIG_DEP_OMEGA_SLOPE
        ),
        span,
        1,
        true,
        |u| paper::FIG_DEP_OMEGA_SLOPE * u,
    ));
    let low = paper::fig_dep_omega_linear_range();
    if let Ok(o) = trends::through_origin(&low.0, &low.1) {
        let b = o.values[0];
        s.push(curve(
            &format!("kiln-fits: b Omega over Omega <= 15 rpm, b = {b:.2e}"),
            span,
            2,
            true,
            |u| b * u,
        ));
    }
    if let Ok(q) = trends::quadratic(&x, &y) {
        let v = q.values.clone();
        s.push(curve(
            "kiln-fits: quadratic (preferred by AIC and BIC)",
            span,
            3,
            false,
            |u| v[0] + v[1] * u + v[2] * u * u,
        ));
    }
    write_svg(
        &out.join("fig_diff_omega.svg"),
        &chart_svg(
            &axes(
                "D against Omega (Fig. diff_omega)",
                "Omega (rpm)",
                "D (cm^2/s)",
                &s,
                Pos::UpperLeft,
            ),
            &s,
            None,
        )?,
    )?;
    figs.push(("fig_diff_omega.svg".into(), "The paper's Fig. diff_omega (digitized): D against the rotation rate, with its Hogg line, kiln-fits' line through the origin below 15 rpm and the quadratic over the whole range.".into()));

    // Fig. dep_rho with its inset and q_inf (the paper's data only)
    figs.push(crate::sweep::render::dep_rho_figure(out, &[], None, "fig_dep_rho.svg").map(|(f, _)| {
        (f, "The paper's Fig. dep_rho (digitized): (a) D against rho/rho_l with the inset near 1 and the paper's non-linear fit (dashed), (b) q_inf.".to_string())
    })?);

    // Fig. delta_d
    let mut s = points_with_bars(
        paper::FIG_DELTA_DM,
        "the paper (Fig. delta_d, digitized)",
        1,
    );
    let (a, b) = paper::FIG_DELTA_DM_LINE;
    s.push(curve("the paper's line", (0.0, 4.49), 1, true, |u| {
        a + b * u
    }));
    let (x, y) = xy(paper::FIG_DELTA_DM);
    if let Ok(l) = trends::line(&x, &y) {
        let v = l.values.clone();
        s.push(curve(
            &format!(
                "kiln-fits line: {:.4} {} rho/rho_l (cm^2/s)",
                v[0],
                crate::figures::signed_term(v[1])
            ),
            (0.0, 4.49),
            2,
            false,
            |u| v[0] + v[1] * u,
        ));
    }
    write_svg(
        &out.join("fig_delta_d.svg"),
        &chart_svg(
            &axes(
                "Delta D_m against rho/rho_l (Fig. delta_d)",
                "rho / rho_l",
                "max D_m(large) - max D_m(small) (cm^2/s)",
                &s,
                Pos::UpperLeft,
            ),
            &s,
            None,
        )?,
    )?;
    figs.push(("fig_delta_d.svg".into(), "The paper's Fig. delta_d (digitized): Delta D_m against rho/rho_l with its line and kiln-fits' refit of it.".into()));

    // Figs. micro_1(a), micro_3(a)
    for (file, csv, title, ylab, caption) in [
        ("fig_micro_1.svg", paper::FIG_MICRO_DM_A, "D_m per slice (Fig. micro_1(a))", "D_m (cm^2/s)", "The paper's Fig. micro_1(a) (digitized): D_m per slice for the unary mixture and four density ratios."),
        ("fig_micro_3.svg", paper::FIG_MICRO_DRIFT_A, "Drift velocity per slice (Fig. micro_3(a))", "v (cm/s)", "The paper's Fig. micro_3(a) (digitized): the drift velocity per slice for the unary mixture and four density ratios."),
    ] {
        let s: Vec<Series> = ["unary", "0.5", "1.0", "2.0", "4.0"]
            .iter()
            .enumerate()
            .flat_map(|(k, name)| {
                let pts = paper::series_of(csv, name);
                let label = if *name == "unary" { "unary".to_string() } else { format!("rho/rho_l = {name}") };
                [
                    Series { label, points: pts.clone(), colour: k, markers: true, dashed: false , y_err: vec![] },
                    Series { label: String::new(), points: pts, colour: k, markers: false, dashed: false , y_err: vec![] },
                ]
            })
            .collect();
        write_svg(&out.join(file), &chart_svg(&axes(title, "z (cm)", ylab, &s, Pos::UpperRight), &s, None)?)?;
        figs.push((file.into(), caption.into()));
    }
    Ok(figs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_figures_parse_and_hold_the_paper_points() {
        let dir = std::env::temp_dir().join(format!("kiln_paper_figs_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let figs = paper_figures(&dir).unwrap();
        assert_eq!(figs.len(), 6);
        let circles = |f: &str| {
            let text = std::fs::read_to_string(dir.join(f)).unwrap();
            let doc = roxmltree::Document::parse(&text).unwrap();
            doc.descendants()
                .filter(|n| n.has_tag_name("circle"))
                .count()
        };
        for (f, csv) in [
            ("fig_dep_mu.svg", paper::FIG_DEP_MU),
            ("fig_diff_omega.svg", paper::FIG_DEP_OMEGA),
            ("fig_delta_d.svg", paper::FIG_DELTA_DM),
        ] {
            assert!(circles(f) >= paper::columns(csv, 0, 1).len(), "{f}");
        }
        // five series of 14 slices
        assert!(circles("fig_micro_1.svg") >= 5 * 14);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
