//! SVG figures (plotters), one file per figure, named after the paper's label.

pub mod paper_figs;
pub mod profile;
pub mod run;
pub mod sigma;
pub mod work_precision;

use std::path::Path;

use crate::error::{Context, Result};
use plotters::prelude::*;

/// One data series of a line/point chart.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Colour index into [`PALETTE`].
    pub colour: usize,
    /// Draw markers instead of a line.
    pub markers: bool,
    /// Dashed line.
    pub dashed: bool,
}

/// Colour-blind-safe palette (Okabe-Ito).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// Axis settings.
pub struct Axes {
    /// Title at the top.
    pub title: String,
    /// x label with unit.
    pub x_label: String,
    /// y label with unit.
    pub y_label: String,
    /// x range.
    pub x: (f64, f64),
    /// y range.
    pub y: (f64, f64),
    /// Logarithmic x.
    pub log_x: bool,
    /// Logarithmic y.
    pub log_y: bool,
    /// Where the legend goes.
    pub legend: SeriesLabelPosition,
}

fn draw_series<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    series: &[Series],
) -> Result<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
    DB::ErrorType: 'static,
{
    for s in series {
        let c = PALETTE[s.colour % PALETTE.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let err = |e| fail!("{e:?}");
        // a legend lists only what is drawn (kiln predict's "DEM" had no point)
        let labelled = !s.label.is_empty() && !pts.is_empty();
        if s.markers {
            let a = chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))
                .map_err(err)?;
            if labelled {
                a.label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
            }
        } else {
            let a = if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts.clone(), 6, 4, c.stroke_width(2)))
                    .map_err(err)?
            } else {
                chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                    .map_err(err)?
            };
            if labelled && s.dashed {
                // the swatch dashed as the line is
                a.label(s.label.clone()).legend(move |(x, y)| {
                    plotters::element::DashedPathElement::new(
                        vec![(x, y), (x + 20, y)],
                        6,
                        4,
                        c.stroke_width(2),
                    )
                });
            } else if labelled {
                a.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            }
        }
    }
    Ok(())
}

/// Draws a line/point chart to an SVG string.
pub fn chart_svg(axes: &Axes, series: &[Series], shade: Option<&[(f64, f64)]>) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail!("{e:?}"))?;
        draw_chart(&root, axes, series, shade, 1.0)?;
        root.present().map_err(|e| fail!("{e:?}"))?;
    }
    Ok(svg)
}

/// One panel of [`panels_svg`]: a chart, and optionally an inset chart
/// drawn in its upper right quarter (the paper's Fig. dep_rho(a) inset).
pub struct Panel {
    /// The panel's axes.
    pub axes: Axes,
    /// Its series.
    pub series: Vec<Series>,
    /// An inset: its axes and series.
    pub inset: Option<(Axes, Vec<Series>)>,
}

/// Panels side by side in one SVG (the paper's figures with (a) and (b)).
pub fn panels_svg(panels: &[Panel]) -> Result<String> {
    let mut svg = String::new();
    {
        let w = 800 * panels.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (w, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail!("{e:?}"))?;
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (area, p) in areas.iter().zip(panels) {
            draw_chart(area, &p.axes, &p.series, None, 1.0)?;
            if let Some((axes, series)) = &p.inset {
                // upper middle-right of the plotting area, clear of the axes' labels
                let inset = area.clone().shrink((430, 70), (330, 210));
                inset.fill(&WHITE).map_err(|e| fail!("{e:?}"))?;
                draw_chart(&inset, axes, series, None, 0.7)?;
            }
        }
        root.present().map_err(|e| fail!("{e:?}"))?;
    }
    Ok(svg)
}

/// Draws a line/point chart on a drawing area; `scale` scales the fonts
/// and margins (an inset is drawn smaller).
fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    axes: &Axes,
    series: &[Series],
    shade: Option<&[(f64, f64)]>,
    scale: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let px = |v: f64| (v * scale).round() as u32;
    let mut b = ChartBuilder::on(area);
    b.caption(&axes.title, ("sans-serif", px(22.0)))
        .margin(px(16.0))
        .x_label_area_size(px(52.0))
        .y_label_area_size(px(78.0));
    macro_rules! finish {
        ($chart:expr) => {{
            let mut chart = $chart;
            // a tick at round-off distance from zero is zero
            let snap = |v: f64, r: (f64, f64)| {
                if v.abs() < 1e-9 * (r.1 - r.0).abs() {
                    0.0
                } else {
                    v
                }
            };
            let fx = |v: &f64| tick(snap(*v, axes.x), axes.log_x);
            let fy = |v: &f64| tick(snap(*v, axes.y), axes.log_y);
            chart
                .configure_mesh()
                .x_label_formatter(&fx)
                .y_label_formatter(&fy)
                .light_line_style(RGBColor(238, 238, 238))
                .max_light_lines(4)
                .x_desc(axes.x_label.as_str())
                .y_desc(axes.y_label.as_str())
                .label_style(("sans-serif", px(16.0)))
                .axis_desc_style(("sans-serif", px(18.0)))
                .draw()
                .map_err(|e| fail!("{e:?}"))?;
            if let Some(area) = shade {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        area.to_vec(),
                        PALETTE[5].mix(0.3).filled(),
                    )))
                    .map_err(|e| fail!("{e:?}"))?;
            }
            draw_series(&mut chart, series)?;
            if series.iter().any(|s| !s.label.is_empty()) {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", px(15.0)))
                    .position(axes.legend.clone())
                    .draw()
                    .map_err(|e| fail!("{e:?}"))?;
            }
        }};
    }
    let (x, y) = (axes.x, axes.y);
    match (axes.log_x, axes.log_y) {
        (false, false) => finish!(b
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(|e| fail!("{e:?}"))?),
        (true, false) => finish!(b
            .build_cartesian_2d((x.0..x.1).log_scale(), y.0..y.1)
            .map_err(|e| fail!("{e:?}"))?),
        (false, true) => finish!(b
            .build_cartesian_2d(x.0..x.1, (y.0..y.1).log_scale())
            .map_err(|e| fail!("{e:?}"))?),
        (true, true) => {
            finish!(b
                .build_cartesian_2d((x.0..x.1).log_scale(), (y.0..y.1).log_scale())
                .map_err(|e| fail!("{e:?}"))?)
        }
    }
    Ok(())
}

/// Linear axes whose ranges hold every point of `series`.
pub fn axes_around(
    title: impl Into<String>,
    x_label: impl Into<String>,
    y_label: impl Into<String>,
    series: &[Series],
    legend: SeriesLabelPosition,
) -> Axes {
    Axes {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        x: range(
            series.iter().flat_map(|s| s.points.iter().map(|p| p.0)),
            false,
        ),
        y: range(
            series.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
            false,
        ),
        log_x: false,
        log_y: false,
        legend,
    }
}

/// The line `y = f(x)` over `x`, 81 points.
pub fn curve(
    label: &str,
    x: (f64, f64),
    colour: usize,
    dashed: bool,
    f: impl Fn(f64) -> f64,
) -> Series {
    Series {
        label: label.into(),
        points: (0..=80)
            .map(|i| x.0 + (x.1 - x.0) * i as f64 / 80.0)
            .map(|u| (u, f(u)))
            .collect(),
        colour,
        markers: false,
        dashed,
    }
}

/// A readable tick label: powers of ten as `1e-5` on log axes, otherwise
/// at most four significant digits without trailing zeros.
pub fn tick(v: f64, log: bool) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let e = v.abs().log10();
    if log && (e - e.round()).abs() < 1e-9 {
        let k = e.round() as i32;
        return match k {
            -2..=2 => format!("{}", 10f64.powi(k)),
            _ => format!("1e{k}"),
        };
    }
    if !(1e-3..1e5).contains(&v.abs()) {
        let s = format!("{v:.2e}");
        return s.replace(".00e", "e").replace("0e", "e");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// Writes an SVG atomically.
pub fn write_svg(path: &Path, svg: &str) -> Result<()> {
    kiln_pde::file::write_atomic(path, svg.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

/// The range of a set of values, padded (log: by factors).
pub fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (if log { 1e-3 } else { 0.0 }, 1.0);
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else {
        let pad = 0.05 * (hi - lo).max(1e-12);
        (lo - pad, hi + pad)
    }
}
