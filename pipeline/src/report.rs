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
    index_html_linked(dir, title, summary, &[], figures)
}

/// [`index_html`] with a list of linked pages (`href` relative to `dir`,
/// text) after the summary: the sub-pages of a report.
pub fn index_html_linked(
    dir: &Path,
    title: &str,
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
         figure img{{width:100%;border:1px solid #ccc;}}figcaption{{font-size:0.9em;}}</style>\n\
         </head><body>\n<h1>{t}</h1>\n<ul>\n",
        t = esc(title)
    );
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
        let _ = writeln!(
            h,
            "<figure><a href=\"{f}\"><img src=\"{f}\" alt=\"{c}\"></a><figcaption>{c}</figcaption></figure>",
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
