//! report.md: the sections as markdown — a heading each, the prose as paragraphs, the
//! tables, and each figure whose PNG exists as an image with its caption in italics.
//!
//! What it is not: the HTML page (`html` converts this markdown).

use std::fmt::Write as _;
use std::path::Path;

use super::Section;

/// The report's title and introduction.
const HEAD: &str = "# forcenav — Section 6 report\n\nRe-creation of the simulation study of Palejiya & Tanner, *Hybrid Velocity/Force Control for Robot Navigation in Compliant Unknown Environments*, from the built-in scenarios. Every number and sentence below is generated from the runs. `index.html` holds the same report with the figures inline; `animations/fig05-disk-pi.html` and `animations/fig12-arm-disk-pi.html` play those runs, and `animations/<name>.html` each run in space (\"In three dimensions\", at the end) in an interactive 3-D view.\n";

/// The markdown of the report in `dir` (figures are looked up under `dir/figures`).
pub(super) fn report(dir: &Path, sections: &[Section]) -> String {
    let mut s = String::from(HEAD);
    for sec in sections {
        let _ = write!(s, "\n## {}\n\n", sec.title);
        for t in &sec.text {
            let _ = write!(s, "{t}\n\n");
        }
        for t in &sec.tables {
            s.push_str(&t.md());
            s.push('\n');
        }
        for (base, cap) in &sec.figures {
            if dir.join("figures").join(format!("{base}.png")).exists() {
                let _ = write!(s, "![{cap}](figures/{base}.png)\n\n*{cap}*\n\n");
            }
        }
    }
    s
}
