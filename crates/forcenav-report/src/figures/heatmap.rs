//! Heat maps of a two-key sweep grid (`forcenav sweep`'s summary.json): the share of
//! contact-mode time spent without true contact (the literal law (10) losing the surface)
//! and the termination of each grid point — cells on the keys' values (midpoint cell edges
//! for numeric keys, geometric ones on a log axis when the values span a factor of 10 or
//! more, equally spaced cells for other keys), a banded colour key, and optional
//! overlay lines (the boundary K_F = K_I + K_D/K of (23), say).
//!
//! What it is not: it runs nothing; it reads only a sweep's summary.json ([`load_sweep_summary`]).

use std::path::{Path, PathBuf};

use forcenav_lab::sweep::{Plan, SweepSummary};
use plotters::style::{RGBColor, BLACK, WHITE};

use super::legend::ColorKey;
use super::panel::{render_fig, LegendAt, Line, Panel};
use super::style::{fmt_g, mix_rgb, BLUE, GREEN, GREY, ORANGE, PURPLE, RED};
use crate::ReportError;

/// Width of the key column right of the map (px).
const KEY_WIDTH: u32 = 210;

/// Bands of the spurious-share key.
const SHARE_BANDS: usize = 5;

/// Colour of cells without contact.
const NO_CONTACT: RGBColor = RGBColor(225, 225, 225);

/// Colour of each termination (unknown ones grey).
fn termination_colour(t: &str) -> RGBColor {
    match t {
        "converged" => GREEN,
        "horizon" => ORANGE,
        "zeno" => PURPLE,
        "unreachable" => BLUE,
        "diverged" => RED,
        _ => GREY,
    }
}

/// One axis of the grid: each value's position and its cell's edges, and whether the
/// positions are the values themselves.
struct GridAxis {
    pos: Vec<f64>,
    edges: Vec<(f64, f64)>,
    numeric: bool,
    /// Positive values spanning a factor of 10 or more: a log axis, geometric cell edges.
    log: bool,
}

impl GridAxis {
    fn of(values: &[String]) -> GridAxis {
        let nums: Option<Vec<f64>> = values.iter().map(|v| v.parse::<f64>().ok()).collect();
        let sorted = nums
            .as_ref()
            .is_some_and(|n| n.windows(2).all(|w| w[0] < w[1]) && n.iter().all(|x| x.is_finite()));
        let (pos, numeric) = match nums {
            Some(n) if sorted => (n, true),
            _ => ((0..values.len()).map(|k| k as f64).collect(), false),
        };
        let n = pos.len();
        let log = numeric && pos[0] > 0.0 && pos[n - 1] >= 10.0 * pos[0];
        // Midpoints in axis units (log10 on a log axis).
        let pos_ax: Vec<f64> = pos
            .iter()
            .map(|&p| if log { p.log10() } else { p })
            .collect();
        let from_ax = |v: f64| if log { 10f64.powf(v) } else { v };
        let pos_data = pos;
        let pos = pos_ax;
        let edges = (0..n)
            .map(|k| {
                let lo = if k > 0 {
                    0.5 * (pos[k - 1] + pos[k])
                } else if n > 1 {
                    pos[0] - 0.5 * (pos[1] - pos[0])
                } else {
                    pos[0] - 0.5
                };
                let hi = if k + 1 < n {
                    0.5 * (pos[k] + pos[k + 1])
                } else if n > 1 {
                    pos[n - 1] + 0.5 * (pos[n - 1] - pos[n - 2])
                } else {
                    pos[0] + 0.5
                };
                (from_ax(lo), from_ax(hi))
            })
            .collect();
        GridAxis {
            pos: pos_data,
            edges,
            numeric,
            log,
        }
    }

    fn range(&self) -> (f64, f64) {
        (self.edges[0].0, self.edges[self.edges.len() - 1].1)
    }
}

/// The base panel of a heat map over the two keys of `s`, with `overlay` lines on it.
fn grid_panel(
    s: &SweepSummary,
    overlay: &[(String, Vec<(f64, f64)>)],
) -> Result<(Panel, GridAxis, GridAxis), ReportError> {
    if s.keys.len() != 2 || s.values.len() != 2 {
        return Err(ReportError::Empty(format!(
            "a heat map needs a grid of two keys; this sweep has {} ({})",
            s.keys.len(),
            s.keys.join(", ")
        )));
    }
    let (xa, ya) = (GridAxis::of(&s.values[0]), GridAxis::of(&s.values[1]));
    let label = |k: &str, ax: &GridAxis| {
        if ax.numeric {
            k.to_string()
        } else {
            format!("{k} (value number)")
        }
    };
    let mut p = Panel::new(&label(&s.keys[0], &xa), &label(&s.keys[1], &ya));
    p.x_range = Some(xa.range());
    p.y_range = Some(ya.range());
    p.log_x = xa.log;
    p.log_y = ya.log;
    p.under.extend(cell_borders(&xa, &ya));
    for (name, pts) in overlay {
        p.lines.push(
            Line::new(name.clone(), pts.clone(), BLACK)
                .dashed()
                .width(2),
        );
    }
    Ok((p, xa, ya))
}

/// Thin white lines between neighbouring cells (not in the legend), so that the grid's
/// points can be counted where neighbours have one colour.
fn cell_borders(xa: &GridAxis, ya: &GridAxis) -> Vec<Line> {
    let ((x0, x1), (y0, y1)) = (xa.range(), ya.range());
    let inner = |a: &GridAxis| -> Vec<f64> { a.edges.iter().skip(1).map(|e| e.0).collect() };
    let vertical = inner(xa).into_iter().map(|x| vec![(x, y0), (x, y1)]);
    let horizontal = inner(ya).into_iter().map(|y| vec![(x0, y), (x1, y)]);
    vertical
        .chain(horizontal)
        .map(|pts| {
            let mut l = Line::new("", pts, WHITE).width(1);
            l.label = None;
            l
        })
        .collect()
}

/// The cell of grid point `g` (the second key fastest).
fn cell(xa: &GridAxis, ya: &GridAxis, g: usize) -> [(f64, f64); 2] {
    let ny = ya.pos.len();
    let (i, j) = (g / ny, g % ny);
    [
        (xa.edges[i].0, ya.edges[j].0),
        (xa.edges[i].1, ya.edges[j].1),
    ]
}

/// A legend entry of colour `c` (a wide stroke; its one point draws nothing on the map).
fn swatch(label: &str, c: RGBColor, at: (f64, f64)) -> Line {
    Line::new(label, vec![at], c).width(10)
}

/// The two heat maps of the two-key sweep `s`, `title` over each: `out/heatmap-spurious`
/// (per grid point, the pooled share of contact-mode time without true contact, in
/// `SHARE_BANDS` equal bands; grey where no run touched) and `out/heatmap-termination` (the
/// most frequent termination of the point's runs), each as SVG and PNG, with `overlay`
/// lines `(label, points in key units)` on both. [`ReportError::Empty`] unless the grid has
/// exactly two keys.
pub fn fig_sweep_heatmaps(
    s: &SweepSummary,
    out: &Path,
    title: &str,
    overlay: &[(String, Vec<(f64, f64)>)],
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    // Spurious share.
    let (mut p, xa, ya) = grid_panel(s, overlay)?;
    let band_colour = |b: usize| mix_rgb(WHITE, RED, (b as f64 + 0.5) / SHARE_BANDS as f64);
    let mut any_none = None;
    for pt in &s.points {
        let c = cell(&xa, &ya, pt.point);
        let colour = match pt.stats.spurious_contact_share {
            Some(share) => {
                band_colour(((share * SHARE_BANDS as f64) as usize).min(SHARE_BANDS - 1))
            }
            None => {
                any_none = Some(c[0]);
                NO_CONTACT
            }
        };
        p.cells.push((c, colour));
    }
    if let Some(at) = any_none {
        p.lines.push(swatch("no contact", NO_CONTACT, at));
    }
    p.legend = LegendAt::Column {
        width: KEY_WIDTH,
        key: Some(ColorKey {
            title: "spurious share".into(),
            colors: (0..SHARE_BANDS).map(band_colour).collect(),
            edges: (0..=SHARE_BANDS)
                .map(|k| fmt_g(k as f64 / SHARE_BANDS as f64))
                .collect(),
        }),
    };
    files.extend(render_fig(
        out,
        "heatmap-spurious",
        format!("{title}: contact time without contact"),
        vec![(1.0, p)],
    )?);
    // Termination.
    let (mut p, xa, ya) = grid_panel(s, overlay)?;
    let mut seen: Vec<(String, (f64, f64))> = Vec::new();
    for pt in &s.points {
        let c = cell(&xa, &ya, pt.point);
        let Some((t, _)) = pt
            .stats
            .terminations
            .iter()
            .max_by(|a, b| a.1.cmp(b.1).then_with(|| b.0.cmp(a.0)))
        else {
            continue;
        };
        if !seen.iter().any(|(s, _)| s == t) {
            seen.push((t.clone(), c[0]));
        }
        p.cells.push((c, termination_colour(t)));
    }
    seen.sort_by(|a, b| a.0.cmp(&b.0));
    for (t, at) in &seen {
        p.lines.push(swatch(t, termination_colour(t), *at));
    }
    p.legend = LegendAt::Column {
        width: KEY_WIDTH,
        key: None,
    };
    files.extend(render_fig(
        out,
        "heatmap-termination",
        format!("{title}: termination"),
        vec![(1.0, p)],
    )?);
    Ok(files)
}

/// The overlay for [`fig_sweep_heatmaps`] of a K_I × K_F grid: the boundary
/// K_F = K_I + K_D/K of (23) in the keys' units, when the two grid keys are
/// `controller.k_i` and `controller.k_f` (either order; K_D and the model stiffness K of the
/// plan's first point); empty for any other grid.
pub fn gain_boundary(plan: &Plan) -> Vec<(String, Vec<(f64, f64)>)> {
    let nums = |k: usize| -> Option<Vec<f64>> {
        plan.values[k]
            .iter()
            .map(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
            .collect()
    };
    if plan.keys.len() != 2 {
        return Vec::new();
    }
    let Some(a) = nums(0) else {
        return Vec::new();
    };
    let sup = &plan.points[0].model.supervisor;
    let c = sup.k_d_contact / sup.stiffness;
    // Sampled (geometrically) beyond the grid on both sides: straight on linear axes, the
    // curve it is on log axes; the panel clips it to the map.
    let lo = a.iter().copied().fold(f64::INFINITY, f64::min).max(1e-300) / 4.0;
    let hi = a.iter().copied().fold(f64::NEG_INFINITY, f64::max) * 4.0;
    let xs = (0..=200).map(|k| lo * (hi / lo).powf(k as f64 / 200.0));
    let label = format!("(23) K_F = K_I + {c}");
    match (plan.keys[0].as_str(), plan.keys[1].as_str()) {
        ("controller.k_i", "controller.k_f") => vec![(label, xs.map(|x| (x, x + c)).collect())],
        ("controller.k_f", "controller.k_i") => {
            vec![(label, xs.filter(|&x| x > c).map(|x| (x, x - c)).collect())]
        }
        _ => Vec::new(),
    }
}

/// Reads a finished sweep directory's summary.json (written by `forcenav sweep` or
/// `forcenav sweep-merge` once every run is in).
pub fn load_sweep_summary(dir: &Path) -> Result<SweepSummary, ReportError> {
    let p = dir.join("summary.json");
    let text = std::fs::read_to_string(&p).map_err(|source| ReportError::Io {
        path: p.clone(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| ReportError::Parse {
        path: p,
        line: Some(e.line() as u64),
        message: format!("not a sweep summary: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::GridAxis;

    #[test]
    fn numeric_axes_put_edges_at_midpoints() {
        let a = GridAxis::of(&["0.01".into(), "0.02".into(), "0.04".into()]);
        assert!(a.numeric);
        assert_eq!(a.edges[1], (0.015, 0.03));
        assert!((a.edges[0].0 - 0.005).abs() < 1e-15 && (a.edges[2].1 - 0.05).abs() < 1e-15);
        assert!(!a.log);
        let g = GridAxis::of(&["0.001".into(), "0.01".into(), "0.1".into()]);
        assert!(g.log);
        assert!((g.edges[0].1 - 0.001f64.sqrt() * 0.01f64.sqrt()).abs() < 1e-15);
        assert!((g.edges[0].0 - 0.0001f64.sqrt() * 0.001f64.sqrt()).abs() < 1e-15);
        let b = GridAxis::of(&["none".into(), "robust".into()]);
        assert!(!b.numeric && !b.log);
        assert_eq!(b.range(), (-0.5, 1.5));
    }
}
