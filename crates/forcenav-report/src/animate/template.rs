//! The page templates: the embedded assets (the 2-D player's markup, style sheet and
//! scripts, and the 3-D viewer's) and the two helpers that fill them, `{{KEY}}`
//! substitution and HTML escaping.
//!
//! What it is not: the page's data (see `data`) or its behaviour (`assets/player.js`).

/// The page's markup, with `{{TITLE}}`, `{{DESC}}`, `{{CSS}}`, `{{CAPTURE_JS}}`,
/// `{{DATA}}` and `{{JS}}` slots.
pub(super) const PAGE: &str = include_str!("assets/player.html");

/// The page's style sheet.
pub(super) const CSS: &str = include_str!("assets/player.css");

/// Runs first: records script errors, unhandled rejections, failed resources and
/// console.error/console.warn calls into `<pre id="errors">`.
pub(super) const CAPTURE_JS: &str = include_str!("assets/capture.js");

/// The player: reads the JSON blob, draws the world and plays the frames.
pub(super) const JS: &str = include_str!("assets/player.js");

/// The 3-D viewer's markup, with the slots of [`PAGE`] and `{{CSS3}}`.
pub(super) const VIEWER_PAGE: &str = include_str!("assets/viewer3d.html");

/// What the 3-D viewer's style sheet adds to [`CSS`].
pub(super) const VIEWER_CSS: &str = include_str!("assets/viewer3d.css");

/// The 3-D viewer: reads the JSON blob, draws the scene from an orbiting camera and plays the
/// frames.
pub(super) const VIEWER_JS: &str = include_str!("assets/viewer3d.js");

/// Escapes text for HTML element content and attribute values.
pub(super) fn html_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Replaces each `{{KEY}}` of `template` by its value (values are not scanned again).
pub(super) fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(k) = rest.find("{{") {
        out.push_str(&rest[..k]);
        let after = &rest[k + 2..];
        match after.find("}}").and_then(|e| {
            let key = &after[..e];
            values
                .iter()
                .find(|(name, _)| *name == key)
                .map(|(_, v)| (e, *v))
        }) {
            Some((e, v)) => {
                out.push_str(v);
                rest = &after[e + 2..];
            }
            None => {
                out.push_str("{{");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn template_and_escaping() {
        assert_eq!(
            fill("a{{X}}b{{Y}}{{Z}}", &[("X", "{{Y}}"), ("Y", "2")]),
            "a{{Y}}b2{{Z}}"
        );
        assert_eq!(html_escape("<a & 'b'>"), "&lt;a &amp; &#39;b&#39;&gt;");
    }

    #[test]
    fn every_slot_is_in_the_markup() {
        for key in ["TITLE", "DESC", "CSS", "CAPTURE_JS", "DATA", "JS"] {
            assert!(PAGE.contains(&format!("{{{{{key}}}}}")), "{key}");
            assert!(VIEWER_PAGE.contains(&format!("{{{{{key}}}}}")), "{key}");
        }
        assert!(VIEWER_PAGE.contains("{{CSS3}}"));
    }
}
