//! The figure of `forcenav bench-nav`: per controller, the success rate with its 95 % Wilson
//! interval and the median and max peak force, canonical and generated worlds side by side.
//!
//! What it is not: the benchmark (`forcenav_lab::bench_nav`) or its table.

use std::path::{Path, PathBuf};

use forcenav_lab::bench_nav::{TableRow, CONTROLLERS};

use super::legend::MarkerKind;
use super::panel::{render_fig, Line, Markers, Panel};
use super::style::{BLUE, ORANGE};
use crate::ReportError;

/// x offset of each world group beside the controller's index.
fn offset(group: &str) -> f64 {
    if group == "canonical" {
        -0.12
    } else {
        0.12
    }
}

fn x_of(r: &TableRow) -> f64 {
    CONTROLLERS
        .iter()
        .position(|c| c.name == r.controller)
        .map(|i| i as f64 + 1.0)
        .unwrap_or(f64::NAN)
        + offset(r.group)
}

/// Draws `bench-nav.svg` and `.png` into `out` from the table's rows: the success rate (%)
/// with Wilson intervals (vertical bars), and the median (dot) and max (triangle) peak
/// force on a log axis; controllers are numbered in the order of [`CONTROLLERS`], named on
/// the chart.
pub fn fig_bench_nav(
    rows: &[TableRow],
    out: &Path,
    title: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    if rows.is_empty() {
        return Err(ReportError::Empty("bench-nav: no table rows".into()));
    }
    let n = CONTROLLERS.len() as f64;
    let mut rate = Panel::new("controller", "success rate (%)");
    rate.x_range = Some((0.4, n + 0.6));
    rate.y_range = Some((0.0, 112.0));
    let mut force = Panel::new("controller", "peak force (N)");
    force.x_range = Some((0.4, n + 0.6));
    force.log_y = true;
    for (group, color) in [("canonical", ORANGE), ("generated", BLUE)] {
        let rs: Vec<&TableRow> = rows.iter().filter(|r| r.group == group).collect();
        if rs.is_empty() {
            continue;
        }
        let mut first = true;
        for r in &rs {
            let x = x_of(r);
            rate.lines.push(Line {
                label: first.then(|| format!("{group} worlds: 95 % interval")),
                ..Line::new(
                    "",
                    vec![(x, 100.0 * r.wilson[0]), (x, 100.0 * r.wilson[1])],
                    color,
                )
                .width(3)
            });
            first = false;
        }
        rate.markers.push(Markers {
            label: format!("{group} worlds ({} each)", rs[0].runs),
            pts: rs.iter().map(|r| (x_of(r), 100.0 * r.rate())).collect(),
            color,
            kind: MarkerKind::Dot,
            size: 5,
        });
        force.markers.push(Markers {
            label: format!("{group}: median"),
            pts: rs
                .iter()
                .filter_map(|r| r.median_peak_force.map(|f| (x_of(r), f.max(1e-3))))
                .collect(),
            color,
            kind: MarkerKind::Dot,
            size: 5,
        });
        force.markers.push(Markers {
            label: format!("{group}: max"),
            pts: rs
                .iter()
                .filter_map(|r| r.max_peak_force.map(|f| (x_of(r), f.max(1e-3))))
                .collect(),
            color,
            kind: MarkerKind::Triangle,
            size: 6,
        });
    }
    for (i, c) in CONTROLLERS.iter().enumerate() {
        let name = if c.copies_world {
            format!("{} (oracle)", c.name)
        } else {
            c.name.to_string()
        };
        rate.labels
            .push(((i as f64 + 0.75, 106.0), format!("{}: {name}", i + 1)));
    }
    render_fig(
        out,
        "bench-nav",
        title.to_string(),
        vec![(0.6, rate), (0.4, force)],
    )
}
