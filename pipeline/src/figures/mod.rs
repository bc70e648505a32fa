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
#[derive(Debug, Clone, Default)]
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
    /// Vertical error bars, one per point: how far each reaches below and
    /// above it (empty: none; NaN or zero: none at that point).
    pub y_err: Vec<(f64, f64)>,
}

impl Series {
    /// The same series with symmetric error bars of half-width `err`.
    pub fn with_errors(mut self, err: impl IntoIterator<Item = f64>) -> Series {
        self.y_err = err.into_iter().map(|e| (e, e)).collect();
        self
    }

    /// The same series with error bars from `lo` to `hi` at each point.
    pub fn with_interval(mut self, lo_hi: impl IntoIterator<Item = (f64, f64)>) -> Series {
        self.y_err = self
            .points
            .iter()
            .zip(lo_hi)
            .map(|(p, (lo, hi))| (p.1 - lo, hi - p.1))
            .collect();
        self
    }
}

impl Series {
    /// Every y the series reaches, its error bars' ends included.
    pub fn y_extent(&self) -> impl Iterator<Item = f64> + '_ {
        self.points.iter().enumerate().flat_map(|(i, p)| {
            let e = self
                .y_err
                .get(i)
                .copied()
                .filter(|e| bar(*e))
                .unwrap_or((0.0, 0.0));
            [p.1 - e.0, p.1 + e.1]
        })
    }
}

/// Whether an error bar `e` below and above a point is drawn.
fn bar(e: (f64, f64)) -> bool {
    e.0.is_finite() && e.1.is_finite() && (e.0 > 0.0 || e.1 > 0.0)
}

/// SVG units per displayed pixel: figures are drawn on a grid four times
/// finer than they are shown (plotters' SVG backend writes integer
/// coordinates), so that lines and markers lie on quarter pixels and a
/// nearly flat curve is not drawn as a staircase.
pub const SS: i32 = 4;

/// An SVG drawn at `SS` times its size, shown at its size: the root's
/// width and height divided by `SS`, its viewBox kept.
fn shown_at_size(svg: String, w: u32, h: u32) -> String {
    let drawn = format!("width=\"{}\" height=\"{}\"", w * SS as u32, h * SS as u32);
    svg.replacen(&drawn, &format!("width=\"{w}\" height=\"{h}\""), 1)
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
        // (x, bottom, top) of each error bar
        let bars: Vec<(f64, f64, f64)> = s
            .points
            .iter()
            .zip(&s.y_err)
            .filter(|(p, e)| p.0.is_finite() && p.1.is_finite() && bar(**e))
            .map(|(p, e)| (p.0, p.1 - e.0, p.1 + e.1))
            .collect();
        let st = c.stroke_width(SS as u32);
        chart
            .draw_series(
                bars.iter()
                    .map(|&(x, lo, hi)| PathElement::new(vec![(x, lo), (x, hi)], st)),
            )
            .map_err(|e| fail!("{e:?}"))?;
        chart
            .draw_series(bars.iter().flat_map(|&(x, lo, hi)| {
                [lo, hi].map(|v| {
                    EmptyElement::at((x, v)) + PathElement::new(vec![(-4 * SS, 0), (4 * SS, 0)], st)
                })
            }))
            .map_err(|e| fail!("{e:?}"))?;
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
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3 * SS, c.filled())))
                .map_err(err)?;
            if labelled {
                a.label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 10 * SS, y), 3 * SS, c.filled()));
            }
        } else {
            let a = if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(
                        pts.clone(),
                        6 * SS as u32,
                        4 * SS as u32,
                        c.stroke_width(2 * SS as u32),
                    ))
                    .map_err(err)?
            } else {
                chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2 * SS as u32)))
                    .map_err(err)?
            };
            if labelled && s.dashed {
                // the swatch dashed as the line is
                a.label(s.label.clone()).legend(move |(x, y)| {
                    plotters::element::DashedPathElement::new(
                        vec![(x, y), (x + 20 * SS, y)],
                        6 * SS as u32,
                        4 * SS as u32,
                        c.stroke_width(2 * SS as u32),
                    )
                });
            } else if labelled {
                a.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 20 * SS, y)],
                        c.stroke_width(2 * SS as u32),
                    )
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
        let size = (800 * SS as u32, 560 * SS as u32);
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail!("{e:?}"))?;
        draw_chart(&root, axes, series, shade, SS as f64, &[])?;
        root.present().map_err(|e| fail!("{e:?}"))?;
    }
    Ok(shown_at_size(svg, 800, 560))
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
        let root =
            SVGBackend::with_string(&mut svg, (w * SS as u32, 560 * SS as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail!("{e:?}"))?;
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (area, p) in areas.iter().zip(panels) {
            // the inset: upper middle-right of the plotting area, clear of
            // the axes' labels; the panel's legend keeps clear of it
            let (ix, iy, iw, ih) = (430 * SS, 70 * SS, 330 * SS, 210 * SS);
            let base = area.get_base_pixel();
            let obstacles: Vec<PixelBox> = p
                .inset
                .iter()
                .map(|_| (base.0 + ix, base.1 + iy, base.0 + ix + iw, base.1 + iy + ih))
                .collect();
            draw_chart(area, &p.axes, &p.series, None, SS as f64, &obstacles)?;
            if let Some((axes, series)) = &p.inset {
                let inset = area
                    .clone()
                    .shrink((ix as u32, iy as u32), (iw as u32, ih as u32));
                inset.fill(&WHITE).map_err(|e| fail!("{e:?}"))?;
                draw_chart(&inset, axes, series, None, 0.7 * SS as f64, &[])?;
            }
        }
        root.present().map_err(|e| fail!("{e:?}"))?;
    }
    Ok(shown_at_size(svg, 800 * panels.len().max(1) as u32, 560))
}

/// Legend box sizes as plotters lays them out (its defaults: a 30 px
/// swatch column and a 10 px margin).
const LEGEND_SWATCH: i32 = 30 * SS;
const LEGEND_MARGIN: i32 = 10 * SS;

/// Builds the chart of `axes` (y range `y`) on `$b` as `$chart`, with the
/// log axes' key points of [`log_keys`], and runs `$body` on it.
macro_rules! with_chart {
    ($b:expr, $axes:expr, $y:expr, $chart:ident => $body:block) => {{
        let (x, y) = ($axes.x, $y);
        let err = |e| fail!("{e:?}");
        let (kx, ky) = (log_keys(x), log_keys(y));
        match ($axes.log_x, $axes.log_y) {
            (false, false) => {
                #[allow(unused_mut)]
                let mut $chart = $b.build_cartesian_2d(x.0..x.1, y.0..y.1).map_err(err)?;
                $body
            }
            (true, false) => {
                #[allow(unused_mut)]
                let mut $chart = $b
                    .build_cartesian_2d(
                        (x.0..x.1)
                            .log_scale()
                            .with_key_points(kx.0)
                            .with_light_points(kx.1),
                        y.0..y.1,
                    )
                    .map_err(err)?;
                $body
            }
            (false, true) => {
                #[allow(unused_mut)]
                let mut $chart = $b
                    .build_cartesian_2d(
                        x.0..x.1,
                        (y.0..y.1)
                            .log_scale()
                            .with_key_points(ky.0)
                            .with_light_points(ky.1),
                    )
                    .map_err(err)?;
                $body
            }
            (true, true) => {
                #[allow(unused_mut)]
                let mut $chart = $b
                    .build_cartesian_2d(
                        (x.0..x.1)
                            .log_scale()
                            .with_key_points(kx.0)
                            .with_light_points(kx.1),
                        (y.0..y.1)
                            .log_scale()
                            .with_key_points(ky.0)
                            .with_light_points(ky.1),
                    )
                    .map_err(err)?;
                $body
            }
        }
    }};
}

/// The ticks of a log axis on `r`: every decade, and 2 and 5 times each
/// where the axis spans less than about two decades (so that a narrow
/// axis still has labels); light grid lines at every integer multiple.
pub fn log_keys(r: (f64, f64)) -> (Vec<f64>, Vec<f64>) {
    let (lo, hi) = (r.0.min(r.1), r.0.max(r.1));
    if !(lo > 0.0 && hi.is_finite()) {
        return (vec![], vec![]);
    }
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let inside = |v: &f64| *v >= lo * (1.0 - 1e-12) && *v <= hi * (1.0 + 1e-12);
    let multiples = |ms: &[f64]| -> Vec<f64> {
        (k0..=k1)
            .flat_map(|k| ms.iter().map(move |m| m * 10f64.powi(k)))
            .filter(inside)
            .collect()
    };
    let mut bold = multiples(&[1.0]);
    if (hi / lo).log10() < 2.2 || bold.len() < 2 {
        bold = multiples(&[1.0, 2.0, 5.0]);
    }
    if bold.len() < 3 {
        bold = multiples(&[1.0, 2.0, 3.0, 5.0]);
    }
    if bold.len() < 2 {
        bold = multiples(&[1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    }
    let light = multiples(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    (bold, light)
}

/// A rectangle in pixels, `(x0, y0, x1, y1)`.
type PixelBox = (i32, i32, i32, i32);

/// Where every drawn element of `series` lies on the chart's plotting area,
/// in its pixels: marker centres, points along lines every few pixels, and
/// points along error bars.
fn drawn_pixels<DB, X, Y>(
    chart: &ChartContext<'_, DB, Cartesian2d<X, Y>>,
    series: &[Series],
) -> Vec<(i32, i32)>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let base = chart.plotting_area().get_base_pixel();
    let px = |p: (f64, f64)| {
        let q = chart.backend_coord(&p);
        (q.0 - base.0, q.1 - base.1)
    };
    let mut out = vec![];
    let segment = |a: (i32, i32), b: (i32, i32), out: &mut Vec<(i32, i32)>| {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / (2 * SS)).max(1);
        for k in 0..=n {
            let f = k as f64 / n as f64;
            out.push((
                a.0 + ((b.0 - a.0) as f64 * f).round() as i32,
                a.1 + ((b.1 - a.1) as f64 * f).round() as i32,
            ));
        }
    };
    for s in series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        if s.markers {
            out.extend(pts.iter().map(|&p| px(p)));
        } else {
            for w in pts.windows(2) {
                segment(px(w[0]), px(w[1]), &mut out);
            }
            if pts.len() == 1 {
                out.push(px(pts[0]));
            }
        }
        for (p, e) in s.points.iter().zip(&s.y_err) {
            if p.0.is_finite() && p.1.is_finite() && bar(*e) {
                segment(px((p.0, p.1 - e.0)), px((p.0, p.1 + e.1)), &mut out);
            }
        }
    }
    out
}

/// The legend's size in pixels for the labels of `series` that are drawn.
fn legend_size(series: &[Series], font_px: u32) -> Result<Option<(i32, i32)>> {
    let font: TextStyle = ("sans-serif", font_px).into_font().into();
    let mut text = plotters::element::MultiLineText::<_, &str>::new((0, 0), &font);
    let mut any = false;
    for s in series {
        if !s.label.is_empty() && s.points.iter().any(|p| p.0.is_finite() && p.1.is_finite()) {
            text.push_line(s.label.as_str());
            any = true;
        }
    }
    if !any {
        return Ok(None);
    }
    let (w, h) = text.estimate_dimension().map_err(|e| fail!("{e:?}"))?;
    Ok(Some((
        w + LEGEND_SWATCH + 2 * LEGEND_MARGIN,
        h + 2 * LEGEND_MARGIN,
    )))
}

/// The legend's font and labels for a plotting area `width` pixels wide:
/// `font_px`, or the largest font down to 60 % of it whose legend fits the
/// width; where none does, the longest labels shortened (ending in `…`)
/// until it fits at that smallest font, so that no legend is wider than
/// its plot and hides its swatches.
fn fit_legend(
    series: &[Series],
    width: i32,
    font_px: u32,
) -> Result<(u32, std::borrow::Cow<'_, [Series]>)> {
    let fits = |s: &[Series], f: u32| -> Result<bool> {
        Ok(legend_size(s, f)?.is_none_or(|(w, _)| w <= width))
    };
    let smallest = ((font_px as f64) * 0.6).round().max(1.0) as u32;
    for f in (smallest..=font_px).rev() {
        if fits(series, f)? {
            return Ok((f, std::borrow::Cow::Borrowed(series)));
        }
    }
    let mut short = series.to_vec();
    while !fits(&short, smallest)? {
        let Some(longest) = short
            .iter_mut()
            .filter(|s| s.label.chars().count() > 2)
            .max_by_key(|s| s.label.chars().count())
        else {
            break;
        };
        let keep = longest.label.trim_end_matches('…').chars().count() - 1;
        longest.label = longest.label.chars().take(keep).collect::<String>() + "…";
    }
    Ok((smallest, std::borrow::Cow::Owned(short)))
}

/// The positions a legend may take, the figure's preferred one first, each
/// as plotters lays it out on a plotting area of `dim` pixels.
fn legend_candidates(
    preferred: &SeriesLabelPosition,
    size: (i32, i32),
    dim: (u32, u32),
) -> Vec<PixelBox> {
    use SeriesLabelPosition::*;
    let (w, h) = size;
    let (aw, ah) = (dim.0 as i32, dim.1 as i32);
    let at = |p: &SeriesLabelPosition| -> (i32, i32) {
        let x = match p {
            UpperLeft | MiddleLeft | LowerLeft => 5 * SS,
            UpperMiddle | MiddleMiddle | LowerMiddle => (aw - w) / 2,
            UpperRight | MiddleRight | LowerRight => aw - w - 5 * SS,
            Coordinate(x, _) => *x,
        };
        let y = match p {
            UpperLeft | UpperMiddle | UpperRight => 5 * SS,
            MiddleLeft | MiddleMiddle | MiddleRight => (ah - h) / 2,
            LowerLeft | LowerMiddle | LowerRight => ah - h - 5 * SS,
            Coordinate(_, y) => *y,
        };
        (x, y)
    };
    let mut out: Vec<PixelBox> = vec![];
    for p in std::iter::once(preferred).chain(&[
        UpperRight,
        UpperLeft,
        LowerRight,
        LowerLeft,
        UpperMiddle,
        LowerMiddle,
        MiddleRight,
        MiddleLeft,
        MiddleMiddle,
    ]) {
        let (x, y) = at(p);
        let b = (x, y, x + w, y + h);
        if !out.contains(&b) {
            out.push(b);
        }
    }
    out
}

/// How many of `pixels` a legend at `b` covers (with 4 px of clearance),
/// and whether it leaves the plotting area of `dim` pixels.
fn covered(b: PixelBox, pixels: &[(i32, i32)], obstacles: &[PixelBox], dim: (u32, u32)) -> usize {
    const CLEAR: i32 = 4 * SS;
    let outside = b.0 < 0 || b.1 < 0 || b.2 > dim.0 as i32 || b.3 > dim.1 as i32;
    let hit = pixels
        .iter()
        .filter(|p| {
            p.0 >= b.0 - CLEAR && p.0 <= b.2 + CLEAR && p.1 >= b.1 - CLEAR && p.1 <= b.3 + CLEAR
        })
        .count();
    let blocked = obstacles
        .iter()
        .filter(|o| o.0 < b.2 && o.2 > b.0 && o.1 < b.3 && o.3 > b.1)
        .count();
    hit + 1000 * blocked + if outside { 1_000_000 } else { 0 }
}

/// The y range widened at the top by the fraction `f` of its span (of its
/// decades on a log axis), to make room for a legend above the data.
fn with_headroom(y: (f64, f64), log: bool, f: f64) -> (f64, f64) {
    if log {
        (y.0, y.1 * (y.1 / y.0).powf(f))
    } else {
        (y.0, y.1 + f * (y.1 - y.0))
    }
}

/// Where the legend goes, computed from the data: the first of the
/// candidate positions that covers no drawn element (nor an `obstacle`,
/// in pixels of the area), on the axes as given or, failing that, with
/// room made above the data; if no position is free, the one covering
/// the fewest elements. Returns the y range to draw and the legend's
/// position on the plotting area; its labels are drawn at `font_px`.
fn place_legend(
    dim: (u32, u32),
    axes: &Axes,
    series: &[Series],
    obstacles: &[PixelBox],
    scale: f64,
    font_px: u32,
) -> Result<((f64, f64), Option<SeriesLabelPosition>)> {
    let Some(size) = legend_size(series, font_px)? else {
        return Ok((axes.y, None));
    };
    let mut best: Option<(usize, (f64, f64), PixelBox)> = None;
    for f in [0.0, 0.15, 0.3, 0.5, 0.75] {
        let y = with_headroom(axes.y, axes.log_y, f);
        let mut scratch = String::new();
        let root = SVGBackend::with_string(&mut scratch, dim).into_drawing_area();
        let mut b = builder(&root, axes, scale);
        let found = with_chart!(b, axes, y, chart => {
            let pixels = drawn_pixels(&chart, series);
            let area = chart.plotting_area();
            let base = area.get_base_pixel();
            let adim = area.dim_in_pixel();
            let obst: Vec<PixelBox> = obstacles
                .iter()
                .map(|o| (o.0 - base.0, o.1 - base.1, o.2 - base.0, o.3 - base.1))
                .collect();
            legend_candidates(&axes.legend, size, adim)
                .into_iter()
                .map(|b| (covered(b, &pixels, &obst, adim), b))
                .min_by_key(|(n, _)| *n)
        });
        if let Some((n, b)) = found {
            if best.as_ref().is_none_or(|(m, _, _)| n < *m) {
                best = Some((n, y, b));
            }
            if n == 0 {
                break;
            }
        }
    }
    Ok(match best {
        Some((_, y, b)) => (y, Some(SeriesLabelPosition::Coordinate(b.0, b.1))),
        None => (axes.y, Some(axes.legend.clone())),
    })
}

/// The plotting area's width on an area `width` pixels wide: what
/// [`builder`]'s margins and y label area leave.
fn plot_width(width: u32, scale: f64) -> i32 {
    let px = |v: f64| (v * scale).round() as i32;
    width as i32 - 2 * px(16.0) - px(78.0)
}

/// The chart's frame: caption, margin and label areas, scaled by `scale`.
fn builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, plotters::coord::Shift>,
    axes: &Axes,
    scale: f64,
) -> ChartBuilder<'a, 'b, DB> {
    let px = |v: f64| (v * scale).round() as u32;
    let mut b = ChartBuilder::on(area);
    b.caption(&axes.title, ("sans-serif", px(22.0)))
        .margin(px(16.0))
        .x_label_area_size(px(52.0))
        .y_label_area_size(px(78.0));
    b
}

/// Draws a line/point chart on a drawing area; `scale` scales the fonts
/// and margins (an inset is drawn smaller). The legend goes where
/// [`place_legend`] finds room; `obstacles` (pixels of the area) are kept
/// free of it.
fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    axes: &Axes,
    series: &[Series],
    shade: Option<&[(f64, f64)]>,
    scale: f64,
    obstacles: &[PixelBox],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let px = |v: f64| (v * scale).round() as u32;
    let dim = area.dim_in_pixel();
    let (font_px, series) = fit_legend(series, plot_width(dim.0, scale) - 10 * SS, px(15.0))?;
    let series = series.as_ref();
    let (y_range, legend) = place_legend(dim, axes, series, obstacles, scale, font_px)?;
    let mut b = builder(area, axes, scale);
    with_chart!(b, axes, y_range, chart => {
        // a tick at round-off distance from zero is zero
        let snap = |v: f64, r: (f64, f64)| {
            if v.abs() < 1e-9 * (r.1 - r.0).abs() {
                0.0
            } else {
                v
            }
        };
        let fx = |v: &f64| tick(snap(*v, axes.x), axes.log_x);
        let fy = |v: &f64| tick(snap(*v, y_range), axes.log_y);
        chart
            .configure_mesh()
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .bold_line_style(BLACK.mix(0.2).stroke_width(SS as u32))
            .light_line_style(RGBColor(238, 238, 238).stroke_width(SS as u32))
            .axis_style(BLACK.stroke_width(SS as u32))
            .set_all_tick_mark_size(5 * SS)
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
        if let Some(position) = legend {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", font_px))
                .legend_area_size(LEGEND_SWATCH as u32)
                .margin(LEGEND_MARGIN as u32)
                .position(position)
                .draw()
                .map_err(|e| fail!("{e:?}"))?;
        }
    });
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
        y: range(series.iter().flat_map(Series::y_extent), false),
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
        y_err: vec![],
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

/// `+ 0.0074` or `- 0.0510`: a term after the first of a sum, four decimals.
pub fn signed_term(v: f64) -> String {
    if v < 0.0 {
        format!("- {:.4}", -v)
    } else {
        format!("+ {v:.4}")
    }
}

/// Whether positive `values` span more than a decade (a log axis shows
/// them; a linear one flattens the small ones).
pub fn spans_decades(values: &[f64]) -> bool {
    let v: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, 0.0f64), |a, &x| (a.0.min(x), a.1.max(x)));
    !v.is_empty() && lo > 0.0 && hi / lo > 10.0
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

#[cfg(test)]
mod tests {
    use super::*;

    fn axes(legend: SeriesLabelPosition) -> Axes {
        Axes {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x: (0.0, 1.0),
            y: (0.0, 1.0),
            log_x: false,
            log_y: false,
            legend,
        }
    }

    fn cloud(x: (f64, f64), y: (f64, f64)) -> Series {
        let points = (0..400)
            .map(|k| {
                let (i, j) = ((k % 20) as f64 / 19.0, (k / 20) as f64 / 19.0);
                (x.0 + (x.1 - x.0) * i, y.0 + (y.1 - y.0) * j)
            })
            .collect();
        Series {
            label: "data".into(),
            points,
            markers: true,
            ..Series::default()
        }
    }

    #[test]
    fn a_legend_leaves_the_corner_its_figure_prefers_when_data_fill_it() {
        // issue 22: legends were drawn at a fixed corner, over the data
        let dim = (800 * SS as u32, 560 * SS as u32);
        let s = [cloud((0.5, 1.0), (0.5, 1.0))];
        let a = axes(SeriesLabelPosition::UpperRight);
        let (y, pos) = place_legend(dim, &a, &s, &[], SS as f64, 15 * SS as u32).unwrap();
        assert_eq!(y, a.y, "a free corner needs no room above the data");
        let SeriesLabelPosition::Coordinate(x, _) = pos.unwrap() else {
            panic!("a computed position")
        };
        assert!(x < (dim.0 / 3) as i32, "not the upper right: x = {x}");
    }

    #[test]
    fn a_legend_is_never_wider_than_its_plot() {
        // an interval's label of 100 characters drew a legend wider than the
        // plot, whose swatches fell outside it (arrest_loo/mixing.svg)
        let width = plot_width(800 * SS as u32, SS as f64) - 10 * SS;
        let label = |n: usize| Series {
            label: "x".repeat(n),
            points: vec![(0.0, 0.0)],
            ..Series::default()
        };
        let font = 15 * SS as u32;
        let short = [label(10), label(20)];
        let (f, s) = fit_legend(&short, width, font).unwrap();
        assert_eq!(f, font, "a legend that fits keeps its font");
        assert!(matches!(s, std::borrow::Cow::Borrowed(_)));
        let long = [label(10), label(100)];
        let (f, s) = fit_legend(&long, width, font).unwrap();
        assert!(f < font, "a wide legend is drawn smaller");
        assert_eq!(
            s[1].label.len(),
            100,
            "and keeps its labels where that is enough"
        );
        let huge = [label(10), label(400)];
        let (f, s) = fit_legend(&huge, width, font).unwrap();
        assert_eq!(f, (font as f64 * 0.6).round() as u32);
        assert!(s[1].label.ends_with('…') && s[1].label.chars().count() < 400);
        assert_eq!(s[0].label, "x".repeat(10), "the short label is kept");
        for s in [&long[..], &huge[..]] {
            let (f, s) = fit_legend(s, width, font).unwrap();
            let (w, _) = legend_size(&s, f).unwrap().unwrap();
            assert!(w <= width, "{w} > {width}");
        }
    }

    #[test]
    fn a_legend_makes_room_above_data_that_fill_the_plot() {
        let dim = (800 * SS as u32, 560 * SS as u32);
        let s = [cloud((0.0, 1.0), (0.0, 1.0))];
        let a = axes(SeriesLabelPosition::UpperRight);
        let (y, _) = place_legend(dim, &a, &s, &[], SS as f64, 15 * SS as u32).unwrap();
        assert!(y.1 > 1.1, "{y:?}");
    }

    #[test]
    fn a_log_axis_under_a_decade_still_has_labels() {
        // issue 22: savings.svg was labelled at 0.1 alone
        let (bold, light) = log_keys((0.02, 0.18));
        for v in [0.02, 0.05, 0.1] {
            assert!(
                bold.iter().any(|b| (b - v).abs() < 1e-12),
                "{v} in {bold:?}"
            );
        }
        assert!(light.len() > bold.len());
        let (bold, _) = log_keys((1e-6, 1e2));
        assert_eq!(bold.len(), 9, "decades only over eight: {bold:?}");
    }

    #[test]
    fn error_bars_widen_the_range_a_series_reaches() {
        let s = Series {
            points: vec![(0.0, 1.0), (1.0, 2.0)],
            ..Series::default()
        }
        .with_interval([(0.5, 1.5), (1.0, 4.0)]);
        let e: Vec<f64> = s.y_extent().collect();
        assert_eq!(e, vec![0.5, 1.5, 1.0, 4.0]);
        assert!(spans_decades(&[0.03, 1.3]) && !spans_decades(&[0.03, 0.2]));
    }
}
