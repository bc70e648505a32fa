//! What a reader of a figure must not meet, checked on the SVG itself: a
//! legend box over a data marker, a line or an error bar drawn before it, or
//! one too wide for the figure; a legend entry whose series has no drawn
//! element; an identifier (`d_cm2_s`, `omega_rpm`) in any text.

use std::path::Path;

/// A drawn element: its kind, colour and points, in pixels.
struct Drawn {
    marker: bool,
    colour: String,
    points: Vec<(f64, f64)>,
}

fn num(n: roxmltree::Node, a: &str) -> f64 {
    n.attribute(a)
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

fn points(n: roxmltree::Node) -> Vec<(f64, f64)> {
    n.attribute("points")
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|p| {
            let (x, y) = p.split_once(',')?;
            Some((x.parse().ok()?, y.parse().ok()?))
        })
        .collect()
}

/// A data element: a filled circle, or a polyline of a series (two pixels
/// wide; `unit` SVG units a pixel) or of an error bar (in a series' colour,
/// not the axes' black).
fn drawn(n: roxmltree::Node, unit: f64) -> Option<Drawn> {
    match n.tag_name().name() {
        "circle" => Some(Drawn {
            marker: true,
            colour: n.attribute("fill")?.to_string(),
            points: vec![(num(n, "cx"), num(n, "cy"))],
        }),
        "polyline" => {
            let colour = n.attribute("stroke")?.to_string();
            let wide = num(n, "stroke-width") >= 2.0 * unit;
            if !wide && (colour == "#000000" || colour.starts_with("#EEE")) {
                return None;
            }
            // every few pixels along the line, not only its vertices
            let v = points(n);
            let mut pts = vec![];
            for w in v.windows(2) {
                let steps = ((w[1].0 - w[0].0).abs().max((w[1].1 - w[0].1).abs()) / 2.0)
                    .ceil()
                    .max(1.0);
                for k in 0..=steps as usize {
                    let f = k as f64 / steps;
                    pts.push((
                        w[0].0 + f * (w[1].0 - w[0].0),
                        w[0].1 + f * (w[1].1 - w[0].1),
                    ));
                }
            }
            if v.len() == 1 {
                pts = v;
            }
            Some(Drawn {
                marker: false,
                colour,
                points: pts,
            })
        }
        _ => None,
    }
}

/// Whether `text` holds a program identifier: a word with two underscores
/// (`d_cm2_s`), or one whose second part is a unit or a word of a file's
/// key (`omega_rpm`, `t0_s`, `density_ratio`). Typeset symbols pass
/// (`D_m`, `rho_l`, `q_inf`, `h_d`).
pub fn identifier(text: &str) -> Option<String> {
    const KEY_WORDS: [&str; 12] = [
        "s", "cm", "mm", "m", "rpm", "deg", "ratio", "fraction", "stderr", "cm2", "norm", "final",
    ];
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .find(|w| {
            let parts: Vec<&str> = w.split('_').filter(|p| !p.is_empty()).collect();
            parts.len() >= 3
                || (parts.len() == 2 && parts[0].len() >= 2 && KEY_WORDS.contains(&parts[1]))
        })
        .map(str::to_string)
}

/// Every problem of the SVG at `path`, in words.
pub fn problems(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{} does not parse: {e}", path.display()));
    let name = path.display();
    let nodes: Vec<roxmltree::Node> = doc.descendants().filter(|n| n.is_element()).collect();
    // the figure is drawn in its viewBox's units, which may be finer than
    // the pixels it is shown at
    let root = doc.root_element();
    let view: Vec<f64> = root
        .attribute("viewBox")
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|v| v.parse().ok())
        .collect();
    let (w, h) = match view[..] {
        [_, _, w, h] => (w, h),
        _ => (num(root, "width"), num(root, "height")),
    };
    let unit = (w / num(root, "width")).max(1.0);
    let mut out = vec![];
    for n in &nodes {
        if n.has_tag_name("text") {
            let t: String = n.descendants().filter_map(|d| d.text()).collect();
            if let Some(w) = identifier(&t) {
                out.push(format!("{name}: the text {t:?} shows the identifier {w}"));
            }
        }
    }
    for (i, n) in nodes.iter().enumerate() {
        // plotters draws a legend as a translucent white box, its border,
        // its texts and its swatches, after the data of its chart
        if !(n.has_tag_name("rect") && n.attribute("opacity") == Some("0.85")) {
            continue;
        }
        let (x0, y0) = (num(*n, "x"), num(*n, "y"));
        let (x1, y1) = (x0 + num(*n, "width"), y0 + num(*n, "height"));
        if x0 < 0.0 || y0 < 0.0 || x1 > w || y1 > h {
            out.push(format!(
                "{name}: the legend box ({x0}, {y0})-({x1}, {y1}) does not fit the figure ({w} x {h}): its labels are too long"
            ));
        }
        let inside =
            |p: &(f64, f64)| p.0 > x0 + 1.0 && p.0 < x1 - 1.0 && p.1 > y0 + 1.0 && p.1 < y1 - 1.0;
        let before: Vec<Drawn> = nodes[..i].iter().filter_map(|m| drawn(*m, unit)).collect();
        for d in &before {
            if let Some(p) = d.points.iter().find(|p| inside(p)) {
                out.push(format!(
                    "{name}: the legend box ({x0}, {y0})-({x1}, {y1}) covers a {} of colour {} at {p:?}",
                    if d.marker { "marker" } else { "line or error bar" },
                    d.colour
                ));
                break;
            }
        }
        // its swatches: the data elements right after it, inside it
        for m in nodes[i + 1..].iter() {
            let Some(s) = drawn(*m, unit) else { continue };
            if !s
                .points
                .iter()
                .all(|p| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1)
            {
                break;
            }
            if !before
                .iter()
                .any(|d| d.colour == s.colour && d.marker == s.marker)
            {
                out.push(format!(
                    "{name}: the legend lists a {} of colour {} that the chart does not draw",
                    if s.marker { "marker" } else { "line" },
                    s.colour
                ));
            }
        }
    }
    out
}

/// Every SVG in `dir` (not its sub-folders), checked.
pub fn assert_figures_read_well(dir: &Path) {
    let mut all = vec![];
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "svg") {
            n += 1;
            all.extend(problems(&p));
        }
    }
    assert!(n > 0, "no SVG in {}", dir.display());
    assert!(
        all.is_empty(),
        "{} problems:\n{}",
        all.len(),
        all.join("\n")
    );
}

#[test]
fn identifiers_are_told_from_typeset_symbols() {
    for w in [
        "d_cm2_s = 0.03",
        "omega_rpm",
        "t0_s",
        "density_ratio",
        "u_cm_s",
    ] {
        assert!(identifier(w).is_some(), "{w}");
    }
    for w in [
        "D_m (cm^2/s)",
        "rho/rho_l",
        "q_inf",
        "h_d (cm)",
        "Omega (rpm)",
        "D = 0.03 cm^2/s",
    ] {
        assert!(identifier(w).is_none(), "{w}");
    }
}

#[test]
fn a_legend_over_a_marker_and_an_entry_without_data_are_found() {
    let svg = r##"<svg width="200" height="200" viewBox="0 0 200 200" xmlns="http://www.w3.org/2000/svg">
<circle cx="50" cy="50" r="3" fill="#0072B2"/>
<rect x="10" y="10" width="100" height="80" opacity="0.85" fill="#FFFFFF" stroke="none"/>
<rect x="10" y="10" width="100" height="80" fill="none" stroke="#000000"/>
<text x="40" y="30">omega_rpm</text>
<circle cx="20" cy="30" r="3" fill="#0072B2"/>
<polyline fill="none" stroke="#D55E00" stroke-width="2" points="15,60 35,60 "/>
</svg>"##;
    let dir = std::env::temp_dir().join(format!("kiln-svg-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.svg");
    std::fs::write(&path, svg).unwrap();
    let p = problems(&path);
    assert!(p.iter().any(|s| s.contains("covers a marker")), "{p:?}");
    assert!(p.iter().any(|s| s.contains("does not draw")), "{p:?}");
    assert!(
        p.iter().any(|s| s.contains("identifier omega_rpm")),
        "{p:?}"
    );
    assert_eq!(p.len(), 3, "{p:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
