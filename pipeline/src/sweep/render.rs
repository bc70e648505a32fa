//! The figures of a collected sweep: D against the parameter with the
//! fitted trends, D_m(z) and v(z) of every point (Figs. micro_1, micro_3),
//! Delta D_m (Fig. delta_d), the drift amplitude and Fig. dep_rho.

use std::path::Path;

use super::collect::{Gathered, MicroProfile, TrendFits, TrendRow};
use super::file::Parameter;
use crate::error::{Context, Result};
use crate::figures::{axes_around, chart_svg, curve, range, write_svg, Axes, Series};

/// The trend figure: D with its standard errors against the parameter, the
/// fitted trends and the paper's digitized points; `label` names kiln's points.
pub(crate) fn trend_svg(
    parameter: Parameter,
    rows: &[TrendRow],
    tf: &TrendFits,
    label: &str,
) -> Result<String> {
    let mut series = vec![Series {
        label: label.into(),
        points: rows.iter().map(|r| (r.value, r.d_cm2_s)).collect(),
        colour: 0,
        markers: true,
        ..Series::default()
    }
    .with_errors(rows.iter().map(|r| r.d_stderr_cm2_s))];
    // The fitted trends, drawn over the swept range.
    let (x0, x1) = rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| {
            (a.0.min(r.value), a.1.max(r.value))
        });
    let mut fits: Vec<Series> = vec![];
    // (an ensemble over seeds has no trend: its fits are None)
    if let Some(l) = &tf.line {
        let v = l.values.clone();
        fits.push(curve("line fit", (x0, x1), 0, false, |u| v[0] + v[1] * u));
    }
    if parameter == Parameter::OmegaRpm {
        if let Some(h) = &tf.through_origin {
            let b = h.values[0];
            fits.push(curve(
                "Hogg: D proportional to Omega",
                (0.0, x1),
                0,
                true,
                |u| b * u,
            ));
        }
        if let Some(q) = &tf.quadratic {
            let v = q.values.clone();
            fits.push(curve("quadratic fit", (x0, x1), 0, false, |u| {
                v[0] + v[1] * u + v[2] * u * u
            }));
        }
    }
    if parameter == Parameter::DensityRatio {
        if let Some(c) = &tf.abs_power {
            let v = c.values.clone();
            fits.push(curve("D0 + a |rho/rho_l - 1|^b", (x0, x1), 0, false, |u| {
                v[0] + v[1] * (u - 1.0).abs().powf(v[2])
            }));
        }
    }
    for (k, mut f) in fits.into_iter().enumerate() {
        f.colour = 2 + k;
        series.push(f);
    }
    let (paper, fig) = match parameter {
        Parameter::Mu => (crate::paper::FIG_DEP_MU, "Fig. dep_mu"),
        Parameter::OmegaRpm => (crate::paper::FIG_DEP_OMEGA, "Fig. diff_omega"),
        Parameter::DensityRatio => (crate::paper::FIG_DEP_RHO, "Fig. dep_rho"),
        Parameter::FillFraction | Parameter::Seed => ("", "no figure in the paper"),
    };
    let x_label = parameter.label();
    let pts = crate::paper::columns(paper, 0, 1);
    if !pts.is_empty() {
        series.push(
            Series {
                label: format!("the paper ({fig}, digitized)"),
                points: pts.clone(),
                colour: 1,
                markers: true,
                ..Series::default()
            }
            .with_interval(crate::paper::columns(paper, 2, 3)),
        );
    }
    let xs = rows.iter().map(|r| r.value).chain(pts.iter().map(|p| p.0));
    let ys: Vec<f64> = series.iter().flat_map(Series::y_extent).collect();
    // a log axis where D spans more than a decade (kiln's 0.03 beside the
    // paper's 1.3 at rho/rho_l = 0.1); otherwise from zero, as the paper's
    let log_y = crate::figures::spans_decades(&ys);
    let y = if log_y {
        range(ys.iter().copied(), true)
    } else {
        let r = range(ys.iter().copied(), false);
        (r.0.min(0.0), r.1)
    };
    let axes = Axes {
        title: format!("D against {} ({fig})", parameter.label()),
        x_label: x_label.into(),
        y_label: "D (cm^2/s)".into(),
        x: range(xs, false),
        y,
        log_x: false,
        log_y,
        legend: plotters::prelude::SeriesLabelPosition::UpperLeft,
    };
    chart_svg(&axes, &series, None).context("trend figure")
}

/// Figures across the points: D_m(z) and v(z) of every point (Figs. micro_1,
/// micro_3), Delta D_m (Fig. delta_d), the drift amplitude, and for the
/// density ratio Fig. dep_rho with its inset and q (a) and (b).
pub(crate) fn across_runs_figures(
    dir: &Path,
    parameter: Parameter,
    rows: &[TrendRow],
    micro: &[(f64, Option<MicroProfile>)],
    tf: &TrendFits,
) -> Result<Vec<(String, String)>> {
    use plotters::prelude::SeriesLabelPosition as Pos;
    let mut figs = vec![];
    let rho = parameter == Parameter::DensityRatio;
    let have: Vec<(f64, &MicroProfile)> = micro
        .iter()
        .filter_map(|(v, m)| m.as_ref().map(|m| (*v, m)))
        .collect();
    if !have.is_empty() {
        let bars = if have.iter().any(|(_, m)| !m.dm_err_cm2_s.is_empty()) {
            "; bars: the standard error of the mean over a point's realisations, where it has several"
        } else {
            ""
        };
        for (file, title, ylabel, paper, get, caption) in [
            (
                "micro_1.svg",
                "D_m per slice of origin (Fig. micro_1(a))",
                "D_m (cm^2/s)",
                crate::paper::FIG_MICRO_DM_A,
                (|m: &MicroProfile| (m.dm_cm2_s.clone(), m.dm_err_cm2_s.clone())) as fn(&MicroProfile) -> (Vec<f64>, Vec<f64>),
                format!("Microscopic D_m of all particles per slice of origin for each {} (lines{bars}){}.", parameter.label(), if rho { ", with the paper's Fig. micro_1(a) (markers)" } else { "" }),
            ),
            (
                "micro_3.svg",
                "Drift velocity per slice of origin (Fig. micro_3(a))",
                "v (cm/s)",
                crate::paper::FIG_MICRO_DRIFT_A,
                (|m: &MicroProfile| (m.v_cm_s.clone(), m.v_err_cm_s.clone())) as fn(&MicroProfile) -> (Vec<f64>, Vec<f64>),
                format!("Microscopic drift velocity v of all particles per slice of origin for each {} (lines{bars}){}.", parameter.label(), if rho { ", with the paper's Fig. micro_3(a) (markers)" } else { "" }),
            ),
        ] {
            let mut series: Vec<Series> = have
                .iter()
                .enumerate()
                .map(|(k, (v, m))| {
                    let (y, err) = get(m);
                    Series {
                        label: format!("kiln, {}", parameter.value_label(*v)),
                        points: m.z_cm.iter().copied().zip(y).collect(),
                        colour: k,
                        markers: false,
                        dashed: false,
                        y_err: vec![],
                    }
                    .with_errors(err)
                })
                .collect();
            if rho {
                // a ratio kiln did not run gets a colour no kiln line has
                let mut spare = have.len();
                for name in ["0.5", "1.0", "2.0", "4.0"] {
                    let p = crate::paper::series_of(paper, name);
                    if !p.is_empty() {
                        // the paper's ratio in the colour of kiln's point at the same ratio
                        let x: f64 = name.parse().unwrap_or(f64::NAN);
                        let colour = have
                            .iter()
                            .position(|(v, _)| (v - x).abs() < 1e-9)
                            .unwrap_or_else(|| {
                                spare += 1;
                                spare - 1
                            });
                        series.push(Series {
                            label: format!("paper, rho/rho_l = {name}"),
                            points: p,
                            colour,
                            markers: true,
                            dashed: false,
                            y_err: vec![],
                        });
                    }
                }
            }
            let axes = axes_around(title, "z of origin (cm)", ylabel, &series, Pos::UpperRight);
            write_svg(&dir.join(file), &chart_svg(&axes, &series, None)?)?;
            figs.push((file.to_string(), caption));
        }
    }
    let dd: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.value, r.delta_dm_cm2_s))
        .filter(|p| p.1.is_finite())
        .collect();
    if !dd.is_empty() {
        let mut series = vec![Series {
            label: "kiln".into(),
            points: dd.clone(),
            colour: 0,
            markers: true,
            dashed: false,
            y_err: vec![],
        }];
        let (x0, x1) = (
            dd.iter().map(|p| p.0).fold(f64::INFINITY, f64::min),
            dd.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max),
        );
        if let Some(l) = &tf.delta_dm_line {
            series.push(Series {
                label: "line fit".into(),
                points: vec![
                    (x0, l.values[0] + l.values[1] * x0),
                    (x1, l.values[0] + l.values[1] * x1),
                ],
                colour: 2,
                markers: false,
                dashed: false,
                y_err: vec![],
            });
        }
        if rho {
            let (a, b) = crate::paper::FIG_DELTA_DM_LINE;
            series.push(Series {
                label: "the paper (Fig. delta_d, digitized)".into(),
                points: crate::paper::columns(crate::paper::FIG_DELTA_DM, 0, 1),
                colour: 1,
                markers: true,
                dashed: false,
                y_err: vec![],
            });
            series.push(Series {
                label: "the paper's line".into(),
                points: vec![(0.0, a), (4.49, a + b * 4.49)],
                colour: 1,
                markers: false,
                dashed: true,
                y_err: vec![],
            });
        }
        let axes = axes_around(
            format!("Delta D_m against {} (Fig. delta_d)", parameter.label()),
            parameter.label(),
            "max D_m(large) - max D_m(small) (cm^2/s)",
            &series,
            Pos::UpperLeft,
        );
        write_svg(&dir.join("delta_d.svg"), &chart_svg(&axes, &series, None)?)?;
        figs.push(("delta_d.svg".into(), format!("Delta D_m = max D_m(large) - max D_m(small) against {}, with a line fit{} (Fig. delta_d).", parameter.label(), if rho { " and the paper's data and line" } else { "" })));
    }
    let drift: Vec<&TrendRow> = rows
        .iter()
        .filter(|r| r.u_exchange_cm_s.is_finite() || r.v_micro_peak_cm_s.is_finite())
        .collect();
    if !drift.is_empty() {
        let mut series = vec![
            Series {
                label: "|u|, exchange drift u C (1 - C) at the interface (FV fit)".into(),
                points: drift
                    .iter()
                    .map(|r| (r.value, r.u_exchange_cm_s.abs()))
                    .collect(),
                colour: 0,
                markers: true,
                dashed: false,
                y_err: drift
                    .iter()
                    .map(|r| (r.u_exchange_stderr_cm_s, r.u_exchange_stderr_cm_s))
                    .collect(),
            },
            Series {
                label: "largest |v| of the microscopic drift (Eq. drift)".into(),
                points: drift
                    .iter()
                    .map(|r| (r.value, r.v_micro_peak_cm_s))
                    .collect(),
                colour: 1,
                markers: true,
                dashed: false,
                y_err: vec![],
            },
        ];
        if rho {
            if let Some(l) = &tf.drift_through_origin {
                let (lo, hi) = range(drift.iter().map(|r| r.value), false);
                let k = l.values[0];
                series.push(curve(
                    "hydrostatic picture: K |rho/rho_l - 1|",
                    (lo, hi),
                    2,
                    true,
                    |x| k * (x - 1.0).abs(),
                ));
            }
        }
        let axes = axes_around(
            format!("Drift amplitude against {}", parameter.label()),
            parameter.label(),
            "drift (cm/s)",
            &series,
            Pos::UpperLeft,
        );
        write_svg(&dir.join("drift.svg"), &chart_svg(&axes, &series, None)?)?;
        figs.push(("drift.svg".into(), format!("The drift amplitude at the interface against {}: the exchange drift of the FV candidate with its standard error and the peak of the microscopic drift{}.", parameter.label(), if rho { "; dashed, the hydrostatic picture |u| = K |rho/rho_l - 1| (Eq. pressure at one depth)" } else { "" })));
    }
    if rho {
        figs.push(dep_rho_figure(
            dir,
            rows,
            tf.abs_power.as_ref(),
            "dep_rho.svg",
        )?);
    }
    Ok(figs)
}

/// Fig. dep_rho as in the paper: (a) D against rho/rho_l with the inset
/// near 1 and its fit D0 + a |x - 1|^b, (b) q at the end of each run beside
/// the paper's q_inf.
///
/// `fit` is kiln's D0 + a |x - 1|^b through `rows` ([`TrendFits::abs_power`]).
pub fn dep_rho_figure(
    dir: &Path,
    rows: &[TrendRow],
    fit: Option<&kiln_fits::trends::Curve>,
    file: &str,
) -> Result<(String, String)> {
    use crate::figures::{panels_svg, Panel};
    use plotters::prelude::SeriesLabelPosition as Pos;
    let d_series = |lo: f64, hi: f64, paper: &str, paper_fit: Option<&str>| {
        let inside = |x: f64| x >= lo && x <= hi;
        let kiln: Vec<&TrendRow> = rows.iter().filter(|r| inside(r.value)).collect();
        type Pairs = Vec<(f64, f64)>;
        let (pts, lo_hi): (Pairs, Pairs) = crate::paper::columns(paper, 0, 1)
            .into_iter()
            .zip(crate::paper::columns(paper, 2, 3))
            .filter(|(p, _)| inside(p.0))
            .unzip();
        let mut s = vec![
            Series {
                label: "kiln".into(),
                points: kiln.iter().map(|r| (r.value, r.d_cm2_s)).collect(),
                colour: 0,
                markers: true,
                ..Series::default()
            }
            .with_errors(kiln.iter().map(|r| r.d_stderr_cm2_s)),
            Series {
                label: "the paper (digitized)".into(),
                points: pts,
                colour: 1,
                markers: true,
                ..Series::default()
            }
            .with_interval(lo_hi),
        ];
        if let Some(c) = &fit {
            let v = c.values.clone();
            s.push(curve(
                "kiln: D0 + a |rho/rho_l - 1|^b",
                (lo, hi),
                2,
                false,
                |u| v[0] + v[1] * (u - 1.0).abs().powf(v[2]),
            ));
        }
        if let Some(pf) = paper_fit {
            s.push(Series {
                label: "the paper's fit".into(),
                points: crate::paper::columns(pf, 0, 1)
                    .into_iter()
                    .filter(|p| inside(p.0))
                    .collect(),
                colour: 1,
                markers: false,
                dashed: true,
                y_err: vec![],
            });
        }
        s
    };
    let (lo, hi) = range(
        rows.iter().map(|r| r.value).chain(
            crate::paper::columns(crate::paper::FIG_DEP_RHO, 0, 1)
                .iter()
                .map(|p| p.0),
        ),
        false,
    );
    let main = d_series(lo, hi, crate::paper::FIG_DEP_RHO, None);
    let inset = d_series(
        0.4,
        1.6,
        crate::paper::FIG_DEP_RHO_INSET,
        Some(crate::paper::FIG_DEP_RHO_INSET_FIT),
    );
    let ys = |s: &[Series]| {
        let r = range(s.iter().flat_map(Series::y_extent), false);
        // from zero, as the paper's figure
        (r.0.min(0.0), r.1)
    };
    let q: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.value, r.q_final))
        .filter(|p| p.1.is_finite())
        .collect();
    let q_paper = crate::paper::columns(crate::paper::FIG_DEP_RHO_Q, 0, 1);
    let q_series = vec![
        Series {
            label: "kiln: q at the end of the run".into(),
            points: q.clone(),
            colour: 0,
            markers: true,
            dashed: false,
            y_err: vec![],
        },
        Series {
            label: "the paper: q_inf (digitized)".into(),
            points: q_paper.clone(),
            colour: 1,
            markers: true,
            ..Series::default()
        }
        .with_interval(crate::paper::columns(crate::paper::FIG_DEP_RHO_Q, 2, 3)),
    ];
    let panels = [
        Panel {
            axes: Axes {
                title: "(a) D against rho/rho_l".into(),
                x_label: "rho/rho_l".into(),
                y_label: "D (cm^2/s)".into(),
                x: (lo, hi),
                y: ys(&main),
                log_x: false,
                log_y: false,
                legend: Pos::LowerLeft,
            },
            series: main,
            inset: Some((
                Axes {
                    title: "near rho/rho_l = 1".into(),
                    x_label: "rho/rho_l".into(),
                    y_label: "D (cm^2/s)".into(),
                    x: (0.4, 1.6),
                    y: ys(&inset),
                    log_x: false,
                    log_y: false,
                    legend: Pos::UpperRight,
                },
                inset
                    .into_iter()
                    .map(|s| Series {
                        label: String::new(),
                        ..s
                    })
                    .collect(),
            )),
        },
        Panel {
            axes: Axes {
                title: "(b) radial segregation q".into(),
                x_label: "rho/rho_l".into(),
                y_label: "q".into(),
                x: range(q.iter().chain(&q_paper).map(|p| p.0), false),
                y: range(q_series.iter().flat_map(Series::y_extent), false),
                log_x: false,
                log_y: false,
                legend: Pos::UpperLeft,
            },
            series: q_series,
            inset: None,
        },
    ];
    write_svg(&dir.join(file), &panels_svg(&panels)?)?;
    Ok((
        file.into(),
        format!(
            "Fig. dep_rho: (a) D of the reduced model against rho/rho_l with the paper's data{}, and the inset near rho/rho_l = 1 with the paper's inset and its fit (dashed); (b) the radial segregation q at the end of each run beside the paper's q_inf.",
            match (fit, rows.is_empty()) {
                (Some(_), _) => ", kiln's fit D0 + a |rho/rho_l - 1|^b",
                (None, false) => " (kiln's fit D0 + a |rho/rho_l - 1|^b is not drawn: these points do not determine its exponent)",
                (None, true) => "",
            }
        ),
    ))
}

/// `r` widened about its middle to span at least `span`.
fn at_least(r: (f64, f64), span: f64) -> (f64, f64) {
    let mid = 0.5 * (r.0 + r.1);
    let half = 0.5 * (r.1 - r.0).max(span);
    (mid - half, mid + half)
}

/// Draws a gathered sweep's figures into `dir`: D against the parameter
/// (`dep_PARAMETER.svg`, returned first), q and the angle of repose
/// against it, and the figures across runs; returns (file, caption) of each.
pub fn draw(dir: &Path, g: &Gathered) -> Result<Vec<(String, String)>> {
    let svg = trend_svg(
        g.parameter,
        &g.rows,
        &g.fits,
        "kiln (reduced model fitted to the DEM)",
    )?;
    let name = format!("dep_{}.svg", g.parameter);
    write_svg(&dir.join(&name), &svg)?;
    let mut figs = vec![(name.clone(), format!("D of the reduced model against {} (points with standard errors), with the paper's digitized data where it has them.", g.parameter.label()))];
    let q_of: fn(&TrendRow) -> f64 = |r| r.q_final;
    let angle_of: fn(&TrendRow) -> f64 = |r| r.angle_central_deg;
    // (what, value, the paper's, file, caption, the least span of the y
    // axis: a few points' noise must not fill the axis and look like a trend)
    for (what, get, paper, file, caption, least_span) in [
        (
            "q at the end of the run",
            q_of,
            if g.parameter == Parameter::DensityRatio { crate::paper::FIG_DEP_RHO_Q } else { "" },
            format!("dep_{}_q.svg", g.parameter),
            format!("Radial segregation q at the end of each run against {} (for the density ratio beside the paper's q_inf, Fig. dep_rho(b)).", g.parameter.label()),
            0.2,
        ),
        (
            "dynamic angle of repose, central slices (degrees)",
            angle_of,
            "",
            format!("dep_{}_angle.svg", g.parameter),
            format!("Dynamic angle of repose over the central slices against {} (Figs. conc_z, conc_c).", g.parameter.label()),
            10.0,
        ),
    ] {
        let pts: Vec<(f64, f64)> = g.rows.iter().map(|r| (r.value, get(r))).filter(|p| p.1.is_finite()).collect();
        if pts.is_empty() {
            continue;
        }
        let paper_pts = crate::paper::columns(paper, 0, 1);
        let mut series = vec![Series { label: "kiln".into(), points: pts.clone(), colour: 0, markers: true, dashed: false , y_err: vec![] }];
        if !paper_pts.is_empty() {
            series.push(Series { label: "the paper (digitized)".into(), points: paper_pts.clone(), colour: 1, markers: true, dashed: false , y_err: vec![] });
        }
        let axes = Axes {
            title: format!("{what} against {}", g.parameter.label()),
            x_label: g.parameter.label().into(),
            y_label: what.into(),
            x: range(pts.iter().chain(&paper_pts).map(|p| p.0), false),
            y: at_least(range(pts.iter().chain(&paper_pts).map(|p| p.1), false), least_span),
            log_x: false,
            log_y: false,
            legend: plotters::prelude::SeriesLabelPosition::UpperLeft,
        };
        write_svg(&dir.join(&file), &chart_svg(&axes, &series, None)?)?;
        figs.push((file, caption));
    }
    figs.extend(across_runs_figures(
        dir,
        g.parameter,
        &g.rows,
        &g.micro,
        &g.fits,
    )?);
    Ok(figs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::collect::{tests::row, MicroProfile, TrendRow};

    #[test]
    fn figures_across_runs_parse_and_hold_their_points() {
        let dir = std::env::temp_dir().join(format!("kiln_sweep_figs_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let xs = [0.5, 1.0, 2.0, 4.0];
        let rows: Vec<TrendRow> = xs
            .iter()
            .map(|&x| row(x, 0.01 + 0.03 * (x - 1.0f64).abs(), 0.02 * x, 0.01 * x))
            .collect();
        let micro: Vec<(f64, Option<MicroProfile>)> = xs
            .iter()
            .map(|&x| {
                let z: Vec<f64> = (0..14).map(|k| -3.25 + 0.5 * k as f64).collect();
                (
                    x,
                    Some(MicroProfile {
                        dm_cm2_s: z.iter().map(|z| 0.02 + 0.001 * z * z * x).collect(),
                        v_cm_s: z.iter().map(|z| 0.01 * z * x).collect(),
                        z_cm: z,
                        ..Default::default()
                    }),
                )
            })
            .collect();
        let tf = TrendFits::of(Parameter::DensityRatio, &rows);
        let figs = across_runs_figures(&dir, Parameter::DensityRatio, &rows, &micro, &tf).unwrap();
        let names: Vec<&str> = figs.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(
            names,
            [
                "micro_1.svg",
                "micro_3.svg",
                "delta_d.svg",
                "drift.svg",
                "dep_rho.svg"
            ]
        );
        let circles = |f: &str| {
            let text = std::fs::read_to_string(dir.join(f)).unwrap();
            let doc = roxmltree::Document::parse(&text).unwrap();
            doc.descendants()
                .filter(|n| n.has_tag_name("circle"))
                .count()
        };
        // the paper's four density ratios of Fig. micro_1(a), 14 slices each
        assert!(circles("micro_1.svg") >= 4 * 14);
        assert!(circles("delta_d.svg") >= xs.len() + 5);
        assert!(circles("drift.svg") >= 2 * xs.len());
        // dep_rho: kiln's points and the paper's in (a), its inset and (b)
        assert!(circles("dep_rho.svg") >= xs.len() + 10 + 3 + xs.len() + 5);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_papers_ratio_kiln_did_not_run_gets_a_colour_of_its_own_in_micro_1() {
        // regression: with kiln's five ratios of the campaign the paper's
        // 4.0 wrapped round the palette onto the colour of kiln's and the
        // paper's 0.5
        let dir = std::env::temp_dir().join(format!("kiln_micro_colours_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let xs = [0.5, 0.82, 1.0, 1.25, 2.0];
        let rows: Vec<TrendRow> = xs.iter().map(|&x| row(x, 0.03, 0.0, 0.001)).collect();
        let z: Vec<f64> = (0..14).map(|k| -3.25 + 0.5 * k as f64).collect();
        let micro: Vec<(f64, Option<MicroProfile>)> = xs
            .iter()
            .map(|&x| {
                let m = MicroProfile {
                    dm_cm2_s: vec![0.02; 14],
                    v_cm_s: vec![0.0; 14],
                    z_cm: z.clone(),
                    ..Default::default()
                };
                (x, Some(m))
            })
            .collect();
        let tf = TrendFits::of(Parameter::DensityRatio, &rows);
        across_runs_figures(&dir, Parameter::DensityRatio, &rows, &micro, &tf).unwrap();
        let text = std::fs::read_to_string(dir.join("micro_1.svg")).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let mut fills: Vec<&str> = doc
            .descendants()
            .filter(|n| n.has_tag_name("circle"))
            .filter_map(|n| n.attribute("fill"))
            .collect();
        fills.sort();
        fills.dedup();
        // the paper's 0.5, 1.0 and 2.0 in kiln's colours, its 4.0 in a fifth
        assert_eq!(fills.len(), 4, "{fills:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
