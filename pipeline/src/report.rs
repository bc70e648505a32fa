//! index.html: every figure of a run folder with its caption.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::Result;

/// Writes `dir/index.html` showing `figures` (file names relative to `dir`,
/// with captions), after a title and a few lines of summary.
pub fn index_html(
    dir: &Path,
    title: &str,
    summary: &[String],
    figures: &[(String, String)],
) -> Result<()> {
    index_html_linked(dir, title, &[], summary, &[], figures)
}

/// [`index_html`] opening with a table of estimates (estimate, value, how):
/// the D to report first (see `ReducedModel::estimates`).
pub fn index_html_with_estimates(
    dir: &Path,
    title: &str,
    estimates: &[[String; 3]],
    summary: &[String],
    figures: &[(String, String)],
) -> Result<()> {
    index_html_linked(dir, title, estimates, summary, &[], figures)
}

/// [`index_html`] with a list of linked pages (`href` relative to `dir`,
/// text) after the summary: the sub-pages of a report.
pub fn index_html_linked(
    dir: &Path,
    title: &str,
    estimates: &[[String; 3]],
    summary: &[String],
    links: &[(String, String)],
    figures: &[(String, String)],
) -> Result<()> {
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n\
         <style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;}}\
         figure{{display:inline-block;width:520px;margin:8px;vertical-align:top;}}\
         table.estimates{{border-collapse:collapse;margin:1em 0;}}\
         table.estimates td,table.estimates th{{border:1px solid #ccc;padding:4px 8px;text-align:left;}}\
         table.estimates tr:nth-child(2){{font-weight:bold;}}\
         figure.wide{{width:1068px;}}figure img{{width:100%;border:1px solid #ccc;}}figcaption{{font-size:0.9em;}}</style>\n\
         </head><body>\n<h1>{t}</h1>\n",
        t = esc(title)
    );
    if !estimates.is_empty() {
        h.push_str(
            "<table class=\"estimates\">\n<tr><th>estimate</th><th>value</th><th>how, on what data</th></tr>\n",
        );
        for [a, b, c] in estimates {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
                esc(a),
                esc(b),
                esc(c)
            );
        }
        h.push_str("</table>\n");
    }
    h.push_str("<ul>\n");
    for s in summary {
        let _ = writeln!(h, "<li>{}</li>", esc(s));
    }
    h.push_str("</ul>\n");
    if !links.is_empty() {
        h.push_str("<h2>Pages</h2>\n<ul>\n");
        for (href, text) in links {
            let _ = writeln!(h, "<li><a href=\"{}\">{}</a></li>", esc(href), esc(text));
        }
        h.push_str("</ul>\n");
    }
    for (file, caption) in figures {
        // a figure of panels side by side takes the page's width
        let wide = svg_width(&dir.join(file)).is_some_and(|w| w > 1000.0);
        let _ = writeln!(
            h,
            "<figure{w}><a href=\"{f}\"><img src=\"{f}\" alt=\"{c}\"></a><figcaption>{c}</figcaption></figure>",
            w = if wide { " class=\"wide\"" } else { "" },
            f = esc(file),
            c = esc(caption)
        );
    }
    // A browser marks on <body> whether every figure loaded (the test reads it).
    h.push_str(
        "<script>window.addEventListener('load', function () {\n\
         var imgs = Array.prototype.slice.call(document.images);\n\
         var bad = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); })\n\
         .map(function (i) { return i.getAttribute('src'); });\n\
         document.body.setAttribute('data-figures', bad.length ? 'broken ' + bad.join(' ') : 'ok ' + imgs.length);\n\
         });</script>\n",
    );
    h.push_str("</body></html>\n");
    kiln_pde::file::write_atomic(&dir.join("index.html"), h.as_bytes()).map_err(|e| fail!("{e}"))
}

/// The width an SVG file is shown at (its root's `width`), None if it
/// cannot be read.
fn svg_width(path: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(path).ok()?;
    let head = &text[..text.find('>')?];
    let w = head.split("width=\"").nth(1)?;
    w[..w.find('"')?].parse().ok()
}
