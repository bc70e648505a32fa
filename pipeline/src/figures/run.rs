//! The figures of a kiln run: from the DEM's files and the reduced model.

use crate::error::Result;
use kiln_pde::exact::norm;
use kiln_pde::file::Profiles;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{chart_svg, range, Axes, Series, PALETTE};
use crate::model::ReducedModel;
use crate::predict::{mixing_index, Prediction};
use crate::savings::SavingRow;

fn colour_of(c: f64) -> RGBColor {
    // Light yellow (C = 0, large particles) to dark blue (C = 1, small ones).
    let c = c.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * c).round() as u8;
    RGBColor(lerp(255.0, 8.0), lerp(247.0, 48.0), lerp(188.0, 107.0))
}

/// The x axis of a figure along the drum, with where the step started.
fn z_label(interface_cm: f64) -> String {
    if interface_cm == 0.0 {
        "z (cm), interface at 0".into()
    } else {
        format!("z (cm), initial step at {interface_cm:.2}")
    }
}

/// Where the profiles a figure draws came from, to name them in its title
/// and legend: kiln's DEM, or a user's data from any program.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// A kiln run's profiles.csv.
    Dem,
    /// Profiles a user brought (`kiln fit FILE --out DIR`).
    Data,
}

impl Source {
    /// "DEM" or "data", as in "C(z, t) of the DEM".
    pub fn noun(self) -> &'static str {
        match self {
            Source::Dem => "DEM",
            Source::Data => "data",
        }
    }
}

/// Fig. conc_t: C(z, t) as a heat map under `title`, the step having
/// started at `interface_cm`.
pub fn conc_t_svg(p: &Profiles, length_cm: f64, interface_cm: f64, title: &str) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail!("{e:?}"))?;
        let (main, bar) = root.split_horizontally(700);
        let t_max = *p.times_s.last().unwrap_or(&1.0);
        let h = 0.5 * length_cm;
        let mut chart = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(52)
            .y_label_area_size(70)
            .build_cartesian_2d(-h..h, 0.0..t_max.max(1e-9))
            .map_err(|e| fail!("{e:?}"))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(z_label(interface_cm))
            .y_desc("t (s)")
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()
            .map_err(|e| fail!("{e:?}"))?;
        let dz = length_cm / p.z_cm.len() as f64;
        let nt = p.times_s.len();
        for k in 0..nt {
            let t0 = if k == 0 {
                0.0
            } else {
                0.5 * (p.times_s[k - 1] + p.times_s[k])
            };
            let t1 = if k + 1 == nt {
                p.times_s[k]
            } else {
                0.5 * (p.times_s[k] + p.times_s[k + 1])
            };
            chart
                .draw_series(p.z_cm.iter().zip(&p.c[k]).map(|(&z, &c)| {
                    Rectangle::new(
                        [(z - 0.5 * dz, t0), (z + 0.5 * dz, t1)],
                        colour_of(c).filled(),
                    )
                }))
                .map_err(|e| fail!("{e:?}"))?;
        }
        let bar = bar.margin(60, 70, 10, 20);
        let (_, bh) = bar.dim_in_pixel();
        for k in 0..100 {
            let c = 1.0 - k as f64 / 100.0;
            let y0 = (k as f64 / 100.0 * bh as f64) as i32;
            let y1 = ((k + 1) as f64 / 100.0 * bh as f64) as i32 + 1;
            bar.draw(&Rectangle::new([(0, y0), (24, y1)], colour_of(c).filled()))
                .map_err(|e| fail!("{e:?}"))?;
        }
        let st = TextStyle::from(("sans-serif", 15)).pos(Pos::new(HPos::Left, VPos::Center));
        for (c, y) in [(1.0, 0), (0.5, bh as i32 / 2), (0.0, bh as i32)] {
            bar.draw(&Text::new(format!("C = {c}"), (28, y), st.clone()))
                .map_err(|e| fail!("{e:?}"))?;
        }
        root.present().map_err(|e| fail!("{e:?}"))?;
    }
    Ok(svg)
}

/// Fig. sigma for the run, in the paper's normalisation: `||A(t)|| /
/// ||A(0)||` of the DEM against sqrt(t); the norm method's fitted line
/// (Eq. short_t on the squared norm, `ratio^2 = a + b sqrt(t)`) over its
/// window with its D; the reduced model's; and on the paper's own run
/// (`papers_run`) the paper's points and its dotted linear fit; the
/// profiles' markers are named after their `source`.
pub fn sigma_svg(
    p: &Profiles,
    m: &ReducedModel,
    papers_run: bool,
    source: Source,
) -> Result<String> {
    let l_m = m.length_cm * 1e-2;
    let a0 = match p.times_s.iter().position(|&t| t == 0.0) {
        Some(k) => norm::norm_sq_of_profile(l_m, &p.c[k]),
        None => norm::norm_sq_initial(l_m),
    };
    let ratio = |c: &[f64]| (norm::norm_sq_of_profile(l_m, c) / a0).sqrt();
    let dem: Vec<(f64, f64)> = p
        .times_s
        .iter()
        .zip(&p.c)
        .map(|(&t, c)| (t.sqrt(), ratio(c)))
        .collect();
    let t_max = *p.times_s.last().unwrap_or(&1.0);
    let ts: Vec<f64> = (0..=100).map(|k| t_max * k as f64 / 100.0).collect();
    let model: Vec<(f64, f64)> = m
        .predict_many(&ts)
        .map(|cs| {
            ts.iter()
                .zip(cs)
                .map(|(t, c)| (t.sqrt(), ratio(&c)))
                .collect()
        })
        .unwrap_or_default();
    let mut series = vec![Series {
        label: format!("{} (slices)", source.noun()),
        points: dem.clone(),
        colour: 0,
        markers: true,
        ..Series::default()
    }];
    if let (Some(l), Some(d)) = (&m.norm_line, m.d_norm_cm2_s) {
        let (s0, s1) = (l.window_s.0.sqrt(), l.window_s.1.sqrt());
        series.push(Series {
            label: format!(
                "norm method on t = {:.1} to {:.1} s: D = {:.4} +- {:.4} cm^2/s",
                l.window_s.0, l.window_s.1, d.value, d.stderr
            ),
            points: (0..=60)
                .map(|i| s0 + (s1 - s0) * i as f64 / 60.0)
                .map(|x| (x, (l.intercept + l.slope_per_sqrt_s * x).max(0.0).sqrt()))
                .collect(),
            colour: 2,
            markers: false,
            ..Series::default()
        });
    }
    series.push(Series {
        label: format!("reduced model: {}", m.parameters_typeset()),
        points: model,
        colour: 1,
        markers: false,
        ..Series::default()
    });
    if papers_run {
        series.push(Series {
            label: "the paper, Fig. sigma (digitized)".into(),
            points: crate::paper::columns(crate::paper::FIG_SIGMA, 0, 2),
            colour: 6,
            markers: true,
            ..Series::default()
        });
        series.push(Series {
            label: format!(
                "the paper's linear fit (its text: D = {} +- {} cm^2/s)",
                crate::paper::PAPER_D_CM2_S,
                crate::paper::PAPER_D_STDERR_CM2_S
            ),
            points: crate::paper::FIG_SIGMA_LINE.to_vec(),
            colour: 6,
            markers: false,
            dashed: true,
            ..Series::default()
        });
    }
    let x_max = if papers_run {
        t_max.sqrt().max(7.6)
    } else {
        t_max.sqrt()
    };
    let axes = Axes {
        title: "||A(t)|| / ||A(0)|| against sqrt(t) (Fig. sigma)".into(),
        x_label: "sqrt(t) (s^1/2)".into(),
        y_label: "||A(t)|| / ||A(0)||".into(),
        x: (0.0, x_max * 1.02),
        y: (0.0, 1.05),
        log_x: false,
        log_y: false,
        legend: SeriesLabelPosition::LowerLeft,
    };
    chart_svg(&axes, &series, None)
}

/// Profiles of the DEM or of a user's data (`source`, markers) and the
/// model's (lines) at a few times (Fig. profile). On the paper's own run
/// (`papers_run`) the DEM profile nearest t = 10 s is among them, beside
/// the paper's Fig. profile at 10 s.
pub fn profiles_svg(
    p: &Profiles,
    m: &ReducedModel,
    papers_run: bool,
    source: Source,
) -> Result<String> {
    let nt = p.times_s.len();
    let near_10 = (0..nt).min_by(|&a, &b| {
        (p.times_s[a] - 10.0)
            .abs()
            .total_cmp(&(p.times_s[b] - 10.0).abs())
    });
    let picks: Vec<usize> = [0, nt / 3, 2 * nt / 3, nt - 1]
        .into_iter()
        .chain(near_10.filter(|_| papers_run))
        .filter(|&k| k < nt)
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    let mut series = vec![];
    for (n, &k) in picks.iter().enumerate() {
        let t = p.times_s[k];
        series.push(Series {
            label: format!("t = {t} s"),
            points: p.z_cm.iter().copied().zip(p.c[k].iter().copied()).collect(),
            colour: n,
            markers: true,
            dashed: false,
            y_err: vec![],
        });
        let c = m.predict(t)?;
        series.push(Series {
            label: String::new(),
            points: p.z_cm.iter().copied().zip(c).collect(),
            colour: n,
            markers: false,
            dashed: false,
            y_err: vec![],
        });
    }
    if papers_run {
        series.push(Series {
            label: "the paper, Fig. profile, t = 10 s (digitized)".into(),
            points: crate::paper::columns(crate::paper::FIG_PROFILE_T10, 0, 1),
            colour: 6,
            markers: true,
            ..Series::default()
        });
    }
    let h = 0.5 * m.length_cm;
    let axes = Axes {
        title: format!(
            "Profiles of the {} (markers), the fitted model (lines) (Fig. profile)",
            source.noun()
        ),
        x_label: z_label(m.interface_cm),
        y_label: "C, volume fraction of small particles".into(),
        x: (-h, h),
        y: (-0.02, 1.05),
        log_x: false,
        log_y: false,
        legend: SeriesLabelPosition::UpperRight,
    };
    // ||A|| of the last DEM profile: the area between C and 1/2 over the
    // left half (the norm integrates its square), shaded.
    let last = nt - 1;
    // Slice averages are drawn as steps, one per slice.
    let dz = m.length_cm / m.slices as f64;
    let mut area: Vec<(f64, f64)> = vec![(-h, 0.5)];
    for (&z, &c) in p.z_cm.iter().zip(&p.c[last]).filter(|(z, _)| **z < 0.0) {
        area.push((z - 0.5 * dz, c));
        area.push((z + 0.5 * dz, c));
    }
    area.push((0.0, 0.5));
    // the paper's norm is of its half fill: no area for a step elsewhere
    let area = (m.interface_cm == 0.0).then_some(area);
    chart_svg(&axes, &series, area.as_deref())
}

/// The dynamic angle of repose per slice (Fig. conc_z at one mu), from
/// angles_mean.csv rows (z_cm, angle_deg, std_deg, c).
pub fn angles_svg(rows: &[(f64, f64, f64, f64)], length_cm: f64) -> Result<String> {
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.1)).collect();
    let lo: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.1 - r.2)).collect();
    let hi: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.1 + r.2)).collect();
    let series = vec![
        Series {
            label: "angle, mean over the window".into(),
            points: pts,
            colour: 0,
            markers: true,
            dashed: false,
            y_err: vec![],
        },
        Series {
            label: "mean - std".into(),
            points: lo.clone(),
            colour: 5,
            markers: false,
            dashed: true,
            y_err: vec![],
        },
        Series {
            label: "mean + std".into(),
            points: hi.clone(),
            colour: 5,
            markers: false,
            dashed: true,
            y_err: vec![],
        },
    ];
    let h = 0.5 * length_cm;
    let axes = Axes {
        title: "Dynamic angle of repose per slice (Fig. conc_z)".into(),
        x_label: "z (cm), interface at 0".into(),
        y_label: "angle (degrees)".into(),
        x: (-h, h),
        y: range(lo.iter().chain(&hi).map(|p| p.1), false),
        log_x: false,
        log_y: false,
        legend: SeriesLabelPosition::LowerRight,
    };
    chart_svg(&axes, &series, None)
}

/// A cross-section of the drum coloured by species (Fig. axial_08): rows
/// (x_mm, y_mm, radius_mm, species index).
pub fn section_svg(
    rows: &[(f64, f64, f64, usize)],
    names: &[String],
    radius_mm: f64,
    t_s: f64,
) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail!("{e:?}"))?;
        let r = radius_mm * 1.05;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Cross-section at the interface, t = {t_s} s (Fig. axial_08)"),
                ("sans-serif", 20),
            )
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(|e| fail!("{e:?}"))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (mm)")
            .y_desc("y (mm)")
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| fail!("{e:?}"))?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                (0..=200)
                    .map(|k| {
                        let a = k as f64 / 200.0 * std::f64::consts::TAU;
                        (radius_mm * a.cos(), radius_mm * a.sin())
                    })
                    .collect::<Vec<_>>(),
                BLACK.stroke_width(2),
            )))
            .map_err(|e| fail!("{e:?}"))?;
        let (w, _) = chart.plotting_area().dim_in_pixel();
        let px_per_mm = w as f64 / (2.0 * r);
        for (s, name) in names.iter().enumerate() {
            chart
                .draw_series(rows.iter().filter(|p| p.3 == s).map(|p| {
                    Circle::new(
                        (p.0, p.1),
                        (p.2 * px_per_mm).max(1.0) as i32,
                        PALETTE[s].mix(0.8).filled(),
                    )
                }))
                .map_err(|e| fail!("{e:?}"))?
                .label(name.as_str())
                .legend(move |(x, y)| Circle::new((x, y), 5, PALETTE[s].filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| fail!("{e:?}"))?;
        root.present().map_err(|e| fail!("{e:?}"))?;
    }
    Ok(svg)
}

/// Kinetic energy and contacts of the bed against time: rows (t_s, kinetic_j, rotational_j).
pub fn energy_svg(rows: &[(f64, f64, f64)]) -> Result<String> {
    let series = vec![
        Series {
            label: "translational".into(),
            points: rows.iter().map(|r| (r.0, r.1)).collect(),
            colour: 0,
            markers: false,
            dashed: false,
            y_err: vec![],
        },
        Series {
            label: "rotational".into(),
            points: rows.iter().map(|r| (r.0, r.2)).collect(),
            colour: 1,
            markers: false,
            dashed: false,
            y_err: vec![],
        },
    ];
    let axes = Axes {
        title: "Kinetic energy of the bed".into(),
        x_label: "t (s)".into(),
        y_label: "energy (J)".into(),
        x: range(rows.iter().map(|r| r.0), false),
        y: range(rows.iter().flat_map(|r| [r.1, r.2]), true),
        log_x: false,
        log_y: true,
        legend: SeriesLabelPosition::LowerRight,
    };
    chart_svg(&axes, &series, None)
}

/// The mixing index of the prediction against time, with the DEM's.
pub fn mixing_svg(pr: &Prediction, dem: &Profiles) -> Result<String> {
    mixing_svg_labelled(pr, dem, "DEM", None)
}

/// [`mixing_svg`] with the data named `data_label` (a user's own field)
/// and, where given, the end of the data the model was fitted to marked:
/// what lies after it is held out (`kiln predict --against`).
pub fn mixing_svg_labelled(
    pr: &Prediction,
    dem: &Profiles,
    data_label: &str,
    fitted_to_s: Option<f64>,
) -> Result<String> {
    let mut series = vec![
        Series {
            label: "reduced model".into(),
            points: pr
                .times_s
                .iter()
                .copied()
                .zip(pr.mixing.iter().copied())
                .collect(),
            colour: 1,
            markers: false,
            dashed: false,
            y_err: vec![],
        },
        Series {
            label: data_label.into(),
            points: dem
                .times_s
                .iter()
                .zip(&dem.c)
                .map(|(&t, c)| (t, mixing_index(c, pr.fill)))
                .collect(),
            colour: 0,
            markers: true,
            dashed: false,
            y_err: vec![],
        },
    ];
    // the bootstrap's interval supersedes the sensitivity to D alone
    let band = match (&pr.interval, &pr.spread) {
        (Some(iv), _) => Some((
            format!("reduced model, 95 % interval over {}", iv.over_short()),
            [&iv.mixing_lo, &iv.mixing_hi],
        )),
        (None, Some(sp)) => Some((
            "reduced model, D at the ends of its 95 % interval".to_string(),
            [&sp.mixing_low_d, &sp.mixing_high_d],
        )),
        (None, None) => None,
    };
    if let Some((label, curves)) = band {
        for (k, m) in curves.into_iter().enumerate() {
            series.push(Series {
                label: if k == 0 { label.clone() } else { String::new() },
                points: pr.times_s.iter().copied().zip(m.iter().copied()).collect(),
                colour: 1,
                markers: false,
                dashed: true,
                y_err: vec![],
            });
        }
    }
    if let Some(t) = pr.t_mixed_s {
        let bounds = pr
            .interval
            .as_ref()
            .map(|i| i.t_mixed_s)
            .or(pr.spread.as_ref().map(|s| s.t_mixed_s));
        let interval = match bounds {
            Some((Some(a), Some(b))) => format!(" ({a:.0} to {b:.0} s)"),
            Some((Some(a), None)) => format!(" ({a:.0} s to beyond the end)"),
            _ => String::new(),
        };
        series.push(Series {
            label: format!("mixing index {} at t = {t:.0} s{interval}", pr.level),
            points: vec![(t, 0.0), (t, pr.level), (0.0, pr.level)],
            colour: 6,
            markers: false,
            dashed: true,
            y_err: vec![],
        });
    }
    if let Some(t) = fitted_to_s {
        // up to a little above the curves, clear of the legend
        let top = pr
            .mixing
            .iter()
            .copied()
            .chain(dem.c.iter().map(|c| mixing_index(c, pr.fill)))
            .fold(0.0, f64::max);
        series.push(Series {
            label: format!("end of the data fitted ({t} s): held out after it"),
            points: vec![(t, 0.0), (t, (top + 0.1).min(1.0))],
            colour: 2,
            markers: false,
            dashed: true,
            y_err: vec![],
        });
    }
    let axes = Axes {
        title: "Mixing index 1 - std(C)/std(C(0)), predicted".into(),
        x_label: "t (s)".into(),
        y_label: "mixing index".into(),
        x: (0.0, *pr.times_s.last().unwrap_or(&1.0)),
        y: (0.0, 1.02),
        log_x: false,
        log_y: false,
        legend: SeriesLabelPosition::LowerRight,
    };
    chart_svg(&axes, &series, None)
}

/// Error of the reduced model against the DEM run time it replaced.
pub fn savings_svg(rows: &[SavingRow]) -> Result<String> {
    let series = vec![
        Series {
            label: "RMS error of predicted slices (fit on DEM up to t1)".into(),
            points: rows
                .iter()
                .map(|r| (r.dem_wall_saved_s, r.rms_error))
                .collect(),
            colour: 0,
            markers: true,
            dashed: false,
            y_err: vec![],
        },
        Series {
            label: "largest error".into(),
            points: rows
                .iter()
                .map(|r| (r.dem_wall_saved_s, r.max_error))
                .collect(),
            colour: 1,
            markers: true,
            dashed: false,
            y_err: vec![],
        },
    ];
    let axes = Axes {
        title: "Reduced model: error against DEM time saved".into(),
        x_label: "DEM wall time replaced by the prediction (s)".into(),
        y_label: "error in C".into(),
        x: range(rows.iter().map(|r| r.dem_wall_saved_s), false),
        y: range(rows.iter().flat_map(|r| [r.rms_error, r.max_error]), true),
        log_x: false,
        log_y: true,
        legend: SeriesLabelPosition::UpperLeft,
    };
    chart_svg(&axes, &series, None)
}

/// The interface's growth on windows (kiln-fits' `growth`): (a) the
/// exponent alpha of sigma^2 ~ (t - t0)^alpha with its standard error, 1
/// for normal diffusion (dashed); (b) the local D = (1/2) d sigma^2 / dt
/// with its standard error, and the constant D of the reduced model
/// (dashed). Each point at its window's middle, the window as a horizontal
/// bar.
pub fn growth_svg(g: &[kiln_fits::growth::WindowGrowth], d_model_cm2_s: f64) -> Result<String> {
    use super::{panels_svg, Panel};
    let bars = |f: &dyn Fn(&kiln_fits::growth::WindowGrowth) -> (f64, f64)| -> Vec<Series> {
        let mut s = vec![];
        for w in g {
            let (v, se) = f(w);
            let mid = 0.5 * (w.window_s.0 + w.window_s.1);
            s.push(Series {
                label: String::new(),
                points: vec![(mid, v - se), (mid, v + se)],
                colour: 0,
                markers: false,
                dashed: false,
                y_err: vec![],
            });
            s.push(Series {
                label: String::new(),
                points: vec![(w.window_s.0, v), (w.window_s.1, v)],
                colour: 0,
                markers: false,
                dashed: false,
                y_err: vec![],
            });
        }
        s
    };
    let t_end = g.iter().map(|w| w.window_s.1).fold(0.0, f64::max);
    let mid = |w: &kiln_fits::growth::WindowGrowth| 0.5 * (w.window_s.0 + w.window_s.1);
    let mut a = vec![
        Series {
            label: "alpha on the window (bars: window, standard error)".into(),
            points: g.iter().map(|w| (mid(w), w.alpha)).collect(),
            colour: 0,
            markers: true,
            dashed: false,
            y_err: vec![],
        },
        Series {
            label: "normal diffusion, alpha = 1".into(),
            points: vec![(0.0, 1.0), (t_end, 1.0)],
            colour: 1,
            markers: false,
            dashed: true,
            y_err: vec![],
        },
    ];
    a.extend(bars(&|w| (w.alpha, w.alpha_stderr)));
    let mut d = vec![
        Series {
            label: "local D on the window".into(),
            points: g.iter().map(|w| (mid(w), w.d_local_m2_s * 1e4)).collect(),
            colour: 0,
            markers: true,
            dashed: false,
            y_err: vec![],
        },
        Series {
            label: "the reduced model's constant D".into(),
            points: vec![(0.0, d_model_cm2_s), (t_end, d_model_cm2_s)],
            colour: 1,
            markers: false,
            dashed: true,
            y_err: vec![],
        },
    ];
    d.extend(bars(&|w| {
        (w.d_local_m2_s * 1e4, w.d_local_stderr_m2_s * 1e4)
    }));
    let y = |s: &[Series], zero: bool| {
        let (lo, hi) = range(s.iter().flat_map(|s| s.points.iter().map(|p| p.1)), false);
        (if zero { lo.min(0.0) } else { lo }, hi)
    };
    let panels = [
        Panel {
            axes: Axes {
                title: "(a) growth exponent of sigma^2 ~ (t - t0)^alpha".into(),
                x_label: "t (s)".into(),
                y_label: "alpha".into(),
                x: (0.0, t_end),
                y: y(&a, true),
                log_x: false,
                log_y: false,
                legend: SeriesLabelPosition::LowerLeft,
            },
            series: a,
            inset: None,
        },
        Panel {
            axes: Axes {
                title: "(b) local D = (1/2) d sigma^2 / dt".into(),
                x_label: "t (s)".into(),
                y_label: "D (cm^2/s)".into(),
                x: (0.0, t_end),
                y: y(&d, true),
                log_x: false,
                log_y: false,
                legend: SeriesLabelPosition::LowerLeft,
            },
            series: d,
            inset: None,
        },
    ];
    panels_svg(&panels)
}
