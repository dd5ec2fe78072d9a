//! index.html: report.md converted by pulldown-cmark (tables on), each figure paragraph
//! (an image of `figures/<base>.png` whose SVG exists, then its caption in italics)
//! replaced by a `<figure>` with the SVG inline, so that the page is self-contained; a
//! paragraph of several such images (the presets page's path figures) becomes a row of them.
//!
//! What it is not: it writes no markdown (see `markdown`) and reads no run.

use std::path::Path;

use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd};

/// The page's head and style.
const HEAD: &str = "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>forcenav — Section 6 report</title><style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}th{background:#f3f3f3}figure{margin:1.5em 0}figure svg{max-width:100%;height:auto}figcaption{font-style:italic;color:#555}.figrow{display:flex;gap:1em;align-items:flex-start}.figrow figure{flex:1 1 0;min-width:0;margin:0}code{font-size:95%;background:#f5f5f5;padding:0 2px}</style></head><body>\n";

/// The HTML page of the markdown `md`, figures read from `dir/figures/<base>.svg`.
pub(super) fn page(md: &str, dir: &Path) -> String {
    let events: Vec<Event> = Parser::new_ext(md, Options::ENABLE_TABLES).collect();
    let mut out: Vec<Event> = Vec::with_capacity(events.len());
    let mut i = 0;
    while i < events.len() {
        match figure_row(&events[i..], dir).or_else(|| figure(&events[i..], dir)) {
            Some((html, used)) => {
                out.push(Event::Html(html.into()));
                i += used;
            }
            None => {
                out.push(events[i].clone());
                i += 1;
            }
        }
    }
    let mut s = String::from(HEAD);
    pulldown_cmark::html::push_html(&mut s, out.into_iter());
    s.push_str("</body></html>\n");
    s
}

/// The text of the inline events `ev` up to the end tag `end`, and how many events that
/// took (the end tag included); `None` if something other than text comes first.
fn text_until(ev: &[Event], end: TagEnd) -> Option<(String, usize)> {
    let mut text = String::new();
    for (k, e) in ev.iter().enumerate() {
        match e {
            Event::Text(t) | Event::Code(t) => text.push_str(t),
            Event::End(t) if *t == end => return Some((text, k + 1)),
            _ => return None,
        }
    }
    None
}

/// A figure at the start of `ev`: a paragraph holding only an image of
/// `figures/<base>.png` whose `dir/figures/<base>.svg` can be read, and the caption
/// paragraph after it (its text in italics, equal to the image's alt text) if there is one.
/// Returns the `<figure>` and the number of events it replaces.
fn figure(ev: &[Event], dir: &Path) -> Option<(String, usize)> {
    let (Event::Start(Tag::Paragraph), Event::Start(Tag::Image { dest_url, .. })) =
        (ev.first()?, ev.get(1)?)
    else {
        return None;
    };
    let base = dest_url.strip_prefix("figures/")?.strip_suffix(".png")?;
    let (alt, n) = text_until(&ev[2..], TagEnd::Image)?;
    let mut used = 2 + n;
    if !matches!(ev.get(used), Some(Event::End(TagEnd::Paragraph))) {
        return None;
    }
    used += 1;
    let svg = std::fs::read_to_string(dir.join("figures").join(format!("{base}.svg"))).ok()?;
    let svg = svg.find("<svg").map_or(&svg[..], |i| &svg[i..]);
    // The caption paragraph that follows, when it repeats the alt text.
    if let (Some(Event::Start(Tag::Paragraph)), Some(Event::Start(Tag::Emphasis))) =
        (ev.get(used), ev.get(used + 1))
    {
        if let Some((cap, m)) = text_until(&ev[used + 2..], TagEnd::Emphasis) {
            if cap == alt && matches!(ev.get(used + 2 + m), Some(Event::End(TagEnd::Paragraph))) {
                used += 2 + m + 1;
            }
        }
    }
    Some((
        format!(
            "<figure>{svg}<figcaption>{}</figcaption></figure>\n",
            escape(&alt)
        ),
        used,
    ))
}

/// The SVG of `figures/<base>.svg` under `dir` for an image `figures/<base>.png`, from its
/// `<svg` tag on; `None` when the image is not such a figure or the SVG cannot be read.
fn inline_svg(dest_url: &str, dir: &Path) -> Option<String> {
    let base = dest_url.strip_prefix("figures/")?.strip_suffix(".png")?;
    let svg = std::fs::read_to_string(dir.join("figures").join(format!("{base}.svg"))).ok()?;
    Some(
        svg.find("<svg")
            .map_or(svg.clone(), |i| svg[i..].to_string()),
    )
}

/// Figures side by side at the start of `ev`: a paragraph holding two or more images of
/// `figures/<base>.png` whose SVGs can be read, separated by spaces only, and the caption
/// paragraph after it (its text in italics) if there is one. Returns a `<figure>` holding a
/// row of `<figure>`s (each captioned by its alt text) and the caption, and the number of
/// events it replaces; `None` for a single image (see [`figure`]) or anything else.
fn figure_row(ev: &[Event], dir: &Path) -> Option<(String, usize)> {
    if !matches!(ev.first()?, Event::Start(Tag::Paragraph)) {
        return None;
    }
    let mut cells = Vec::new();
    let mut used = 1;
    loop {
        match ev.get(used)? {
            Event::Start(Tag::Image { dest_url, .. }) => {
                let svg = inline_svg(dest_url, dir)?;
                let (alt, n) = text_until(&ev[used + 1..], TagEnd::Image)?;
                cells.push(format!(
                    "<figure>{svg}<figcaption>{}</figcaption></figure>",
                    escape(&alt)
                ));
                used += 1 + n;
            }
            Event::Text(t) if t.trim().is_empty() => used += 1,
            Event::SoftBreak => used += 1,
            Event::End(TagEnd::Paragraph) => {
                used += 1;
                break;
            }
            _ => return None,
        }
    }
    if cells.len() < 2 {
        return None;
    }
    let mut caption = String::new();
    if let (Some(Event::Start(Tag::Paragraph)), Some(Event::Start(Tag::Emphasis))) =
        (ev.get(used), ev.get(used + 1))
    {
        if let Some((cap, m)) = text_until(&ev[used + 2..], TagEnd::Emphasis) {
            if matches!(ev.get(used + 2 + m), Some(Event::End(TagEnd::Paragraph))) {
                caption = format!("<figcaption>{}</figcaption>", escape(&cap));
                used += 2 + m + 1;
            }
        }
    }
    Some((
        format!(
            "<figure><div class=\"figrow\">{}</div>{caption}</figure>\n",
            cells.concat()
        ),
        used,
    ))
}

/// Escapes text for HTML element content.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_to_html_with_inline_figures() {
        let dir = std::env::temp_dir().join(format!("forcenav-paper-html-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("figures/run")).unwrap();
        std::fs::write(
            dir.join("figures/run/path.svg"),
            "<?xml version=\"1.0\"?>\n<svg width=\"1\"></svg>\n",
        )
        .unwrap();
        let md = "# T\n\nUnder `runs/<name>/`, φ(x_e) < φ(x_h).\n\n| a \\| b | c |\n|---|---|\n| 1 | 2 |\n\n![Fig. 5: path](figures/run/path.png)\n\n*Fig. 5: path*\n\n![missing](figures/none.png)\n\n*missing*\n\n";
        let html = page(md, &dir);
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(!html.contains('`'), "{html}");
        assert!(html.contains("<code>runs/&lt;name&gt;/</code>"), "{html}");
        assert!(html.contains("φ(x_e) &lt; φ(x_h)"), "{html}");
        assert!(html.contains("<th>a | b</th>"), "{html}");
        assert!(html.contains(
            "<figure><svg width=\"1\"></svg>\n<figcaption>Fig. 5: path</figcaption></figure>"
        ));
        // The caption is not repeated after the figure.
        assert_eq!(html.matches("Fig. 5: path").count(), 1, "{html}");
        // A figure without SVG stays an image of the PNG.
        assert!(html.contains("<img src=\"figures/none.png\" alt=\"missing\""));
        assert!(html.ends_with("</body></html>\n"));
    }

    #[test]
    fn two_images_in_one_paragraph_are_a_row_of_inline_figures() {
        // The presets page sets each world's two path figures side by side in one paragraph.
        let dir = std::env::temp_dir().join(format!("forcenav-paper-row-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("figures/a")).unwrap();
        std::fs::create_dir_all(dir.join("figures/b")).unwrap();
        std::fs::write(dir.join("figures/a/path.svg"), "<svg id=\"a\"></svg>").unwrap();
        std::fs::write(
            dir.join("figures/b/path.svg"),
            "<?xml?><svg id=\"b\"></svg>",
        )
        .unwrap();
        let md = "![left](figures/a/path.png) ![right](figures/b/path.png)\n\n*both & more*\n\n![one](figures/a/path.png)\n\n*one*\n\n![left](figures/a/path.png) ![gone](figures/none.png)\n\n";
        let html = page(md, &dir);
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(
            html.contains("<figure><div class=\"figrow\"><figure><svg id=\"a\"></svg><figcaption>left</figcaption></figure><figure><svg id=\"b\"></svg><figcaption>right</figcaption></figure></div><figcaption>both &amp; more</figcaption></figure>"),
            "{html}"
        );
        // A single image is still the plain figure.
        assert!(html.contains("<figure><svg id=\"a\"></svg><figcaption>one</figcaption></figure>"));
        // A row with an image whose SVG is missing stays images.
        assert!(
            html.contains("<img src=\"figures/none.png\" alt=\"gone\""),
            "{html}"
        );
    }
}
