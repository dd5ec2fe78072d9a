//! The potential-field figure: filled φ bands on a sampled grid, a quiver of −∇φ, the
//! obstacles, start, goal and the critical points, with a colour key beside the map — a
//! [`Panel`] with cells, a direction field, labels and a legend column.
//!
//! What it is not: it computes no field and finds no critical point; the caller samples
//! them (`forcenav_control::field::analysis`), as [`fig_model_field`] does for a compiled scenario.

use std::path::{Path, PathBuf};

use plotters::style::{RGBColor, BLACK, MAGENTA, WHITE};

use super::axis::{finite_range, pad_range};
use super::legend::{ColorKey, MarkerKind};
use super::panel::{render_fig, LegendAt, Line, Markers, Panel};
use super::style::{mix_rgb, viridis, RED};
use super::world::{obstacle_polygons, smooth_union_note};
use crate::render::fmt_tick;
use crate::ReportError;

/// A sampled potential field for [`fig_field`]: φ and ∇φ at the nodes of a rectilinear grid.
#[derive(Clone, Copy, Debug)]
pub struct FieldGridView<'a> {
    /// Node x coordinates (m), increasing.
    pub xs: &'a [f64],
    /// Node y coordinates (m), increasing.
    pub ys: &'a [f64],
    /// φ at the nodes, row-major: node (i, j) at `j * xs.len() + i`.
    pub phi: &'a [f64],
    /// ∇φ at the nodes, same layout.
    pub grad: &'a [(f64, f64)],
}

/// Three significant digits, for band edges.
fn fmt_sig3(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() {
        format!("{v}")
    } else if (1e-3..1e4).contains(&a) {
        let d = (2 - a.log10().floor() as i32).clamp(0, 5) as usize;
        fmt_tick(v, d)
    } else {
        format!("{v:.2e}")
    }
}

/// Number of φ bands of [`fig_field`].
const FIELD_BANDS: usize = 12;

/// Width of the key column right of the map (px).
const KEY_WIDTH: u32 = 200;

/// The ramp at `s` ∈ [0, 1]: viridis, lightened towards white so that black arrows read
/// on it.
fn ramp(s: f64) -> RGBColor {
    mix_rgb(viridis(s), WHITE, 0.3)
}

/// Quantile band edges of the finite values: `bands` bands holding about equal numbers of
/// grid nodes, repeated edges merged.
fn quantile_edges(vals: &[f64], bands: usize) -> Option<Vec<f64>> {
    let mut v: Vec<f64> = vals.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let mut edges: Vec<f64> = (0..=bands)
        .map(|k| v[((k * (n - 1)) as f64 / bands as f64).round() as usize])
        .collect();
    edges.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs().max(b.abs()));
    if edges.len() < 2 {
        let e = edges[0];
        let w = (e.abs() * 0.1).max(1e-9);
        edges = vec![e - w, e + w];
    }
    Some(edges)
}

/// The band of `v` between the `edges` (increasing), `None` for a non-finite value.
fn band(edges: &[f64], v: f64) -> Option<usize> {
    if !v.is_finite() {
        return None;
    }
    let n = edges.len() - 1;
    Some(edges[1..n].partition_point(|&e| e <= v))
}

/// The bands as cells: each node's cell (bounded by the midpoints to its neighbours) in the
/// colour of its band, runs of equal colour along a row merged.
fn band_cells(
    g: &FieldGridView,
    edges: &[f64],
    colour: impl Fn(usize) -> RGBColor,
) -> Vec<([(f64, f64); 2], RGBColor)> {
    let (nx, ny) = (g.xs.len(), g.ys.len());
    let mid = |v: &[f64], k: usize| -> (f64, f64) {
        let lo = if k == 0 {
            v[0]
        } else {
            0.5 * (v[k - 1] + v[k])
        };
        let hi = if k + 1 == v.len() {
            v[k]
        } else {
            0.5 * (v[k] + v[k + 1])
        };
        (lo, hi)
    };
    let mut cells = Vec::new();
    for j in 0..ny {
        let (ya, yb) = mid(g.ys, j);
        let mut i = 0;
        while i < nx {
            let b = band(edges, g.phi[j * nx + i]);
            let mut e = i + 1;
            while e < nx && band(edges, g.phi[j * nx + e]) == b {
                e += 1;
            }
            if let Some(b) = b {
                let (xa, _) = mid(g.xs, i);
                let (_, xb) = mid(g.xs, e - 1);
                cells.push(([(xa, ya), (xb, yb)], colour(b)));
            }
            i = e;
        }
    }
    cells
}

/// A quiver of −∇φ, normalised, on a subgrid of about 20 × 20 nodes: each arrow a shaft and
/// a head, the pieces separated by NaN points.
fn quiver(g: &FieldGridView) -> Vec<(f64, f64)> {
    let (nx, ny) = (g.xs.len(), g.ys.len());
    let (si, sj) = (nx.div_ceil(20).max(1), ny.div_ceil(20).max(1));
    let dx = (g.xs[nx - 1] - g.xs[0]) / nx.max(2).saturating_sub(1) as f64 * si as f64;
    let dy = (g.ys[ny - 1] - g.ys[0]) / ny.max(2).saturating_sub(1) as f64 * sj as f64;
    let len = 0.75 * dx.abs().min(dy.abs());
    let gap = (f64::NAN, f64::NAN);
    let mut pts = Vec::new();
    for j in (sj / 2..ny).step_by(sj) {
        for i in (si / 2..nx).step_by(si) {
            let (gx, gy) = g.grad[j * nx + i];
            let n = gx.hypot(gy);
            if !(n.is_finite() && n > 0.0 && len > 0.0) {
                continue;
            }
            let (ux, uy) = (-gx / n, -gy / n);
            let (x, y) = (g.xs[i], g.ys[j]);
            let (ax, ay) = (x - 0.5 * len * ux, y - 0.5 * len * uy);
            let (bx, by) = (x + 0.5 * len * ux, y + 0.5 * len * uy);
            let hl = 0.35 * len;
            let (c, sn) = (0.9f64.cos(), 0.45f64.sin());
            let left = (bx - hl * (ux * c - uy * sn), by - hl * (uy * c + ux * sn));
            let right = (bx - hl * (ux * c + uy * sn), by - hl * (uy * c - ux * sn));
            pts.extend([(ax, ay), (bx, by), gap, left, (bx, by), right, gap]);
        }
    }
    pts
}

/// A potential field: filled bands of φ (12 quantile levels of the nodes outside the
/// obstacles on a viridis ramp, each grid node's cell coloured by its band), a quiver of −∇φ (unit arrows on a subgrid of about
/// 20 × 20 nodes), the obstacles filled grey from their true geometry on top, start, goal
/// and the critical points `(x, y, kind)` (`"minimum"`, `"saddle"`, `"maximum"`) marked and
/// labelled, a key with the band edges; equal axis scaling. [`ReportError::Empty`] when the
/// grid is smaller than 2 × 2, its arrays do not match, or φ has no finite value.
/// Writes `out/base.svg` and `out/base.png`.
#[allow(clippy::too_many_arguments)]
pub fn fig_field(
    out: &Path,
    base: &str,
    title: &str,
    grid: &FieldGridView,
    obstacles: &[forcenav_sim::scenario::ObstacleSpec],
    start: (f64, f64),
    goal: (f64, f64),
    critical: &[(f64, f64, &str)],
) -> Result<Vec<PathBuf>, ReportError> {
    let g = grid;
    let (nx, ny) = (g.xs.len(), g.ys.len());
    if nx < 2 || ny < 2 {
        return Err(ReportError::Empty(format!(
            "{base}: the grid has {nx} × {ny} nodes, at least 2 × 2 needed"
        )));
    }
    if g.phi.len() != nx * ny || g.grad.len() != nx * ny {
        return Err(ReportError::Empty(format!(
            "{base}: {} φ values and {} gradients for {nx} × {ny} nodes",
            g.phi.len(),
            g.grad.len()
        )));
    }
    // The band edges from the nodes outside every obstacle: inside one φ is meaningless and
    // can be huge (a Koditschek–Rimon field blows up there), which once labelled the top
    // band "102" over free-space values below 0.2. Nodes inside are drawn in the top or
    // bottom band and covered by the obstacles.
    let shapes: Vec<_> = obstacles.iter().map(crate::geometry::shape_of).collect();
    let free: Vec<f64> = (0..nx * ny)
        .filter(|&k| {
            let (x, y) = (g.xs[k % nx], g.ys[k / nx]);
            shapes.iter().all(|s| crate::geometry::sdf(s, x, y) > 0.0)
        })
        .map(|k| g.phi[k])
        .collect();
    let edges = quantile_edges(&free, FIELD_BANDS)
        .or_else(|| quantile_edges(g.phi, FIELD_BANDS))
        .ok_or_else(|| ReportError::Empty(format!("{base}: φ has no finite value")))?;
    let span = (g.xs[nx - 1] - g.xs[0])
        .abs()
        .max((g.ys[ny - 1] - g.ys[0]).abs())
        .max(1e-6);
    let nb = (edges.len() - 1).max(1);
    let colour = |b: usize| {
        ramp(if nb > 1 {
            b as f64 / (nb - 1) as f64
        } else {
            0.5
        })
    };

    let mut p = Panel::new("x (m)", "y (m)");
    p.equal = true;
    // The view: the grid, start, goal and the critical points (not the obstacles, which
    // may reach far beyond the sampled window).
    let mut ext = vec![start, goal];
    ext.extend(critical.iter().map(|c| (c.0, c.1)));
    ext.push((g.xs[0], g.ys[0]));
    ext.push((g.xs[nx - 1], g.ys[ny - 1]));
    let empty = || ReportError::Empty(format!("{base}: nothing finite to plot"));
    let xr = finite_range(ext.iter().map(|q| q.0)).ok_or_else(empty)?;
    let yr = finite_range(ext.iter().map(|q| q.1)).ok_or_else(empty)?;
    p.x_range = Some(pad_range(xr, 0.02, false, false));
    p.y_range = Some(pad_range(yr, 0.02, false, false));

    p.cells = band_cells(g, &edges, colour);
    p.under.push(
        Line::new("−∇φ (direction)", quiver(g), BLACK)
            .width(1)
            .arrow(),
    );
    p.polygons = obstacle_polygons(obstacles, span / 1200.0);
    p.polygon_label = Some("obstacle".into());
    p.caption = smooth_union_note(obstacles);
    let mut mark = |label: &str, pts, color, kind, size| {
        p.markers.push(Markers {
            label: label.into(),
            pts,
            color,
            kind,
            size,
        })
    };
    mark("start", vec![start], BLACK, MarkerKind::Dot, 5);
    mark("goal", vec![goal], RED, MarkerKind::Target, 6);
    for (kind, shape) in [
        ("minimum", MarkerKind::Dot),
        ("saddle", MarkerKind::Cross),
        ("maximum", MarkerKind::Ring),
    ] {
        let pts = critical
            .iter()
            .filter(|c| c.2 == kind)
            .map(|c| (c.0, c.1))
            .collect();
        mark(&format!("{kind} of φ"), pts, MAGENTA, shape, 5);
    }
    p.labels = vec![(start, "start".into()), (goal, "goal".into())];
    p.labels
        .extend(critical.iter().map(|c| ((c.0, c.1), c.2.to_string())));
    p.legend = LegendAt::Column {
        width: KEY_WIDTH,
        key: Some(ColorKey {
            title: "φ bands (quantiles)".into(),
            colors: (0..nb).map(colour).collect(),
            edges: edges.iter().map(|&e| fmt_sig3(e)).collect(),
        }),
    };
    render_fig(out, base, title.to_string(), vec![(1.0, p)])
}

/// The field figure of a compiled scenario: φ sampled on a `grid` × `grid` window round the
/// start, the goal and the obstacles (1.3 × their half-extent, at most the workspace; nodes
/// outside the workspace, where φ is undefined, left blank), its
/// critical points in the known free space, drawn by [`fig_field`] with the title
/// `<name>: φ (<kind>, κ = …) and −∇φ`. Writes `out/base.svg` and `out/base.png`.
pub fn fig_model_field(
    model: &forcenav_sim::Model,
    out: &Path,
    base: &str,
    grid: usize,
) -> Result<Vec<PathBuf>, ReportError> {
    use forcenav_control::field::analysis::{critical_points, sample_grid};
    let r = model.world.workspace_radius;
    // A window round the start, the goal and the obstacles (the whole disk would hide them).
    let (c, hw) = {
        let mut lo = model.start.inf(&model.goal);
        let mut hi = model.start.sup(&model.goal);
        for o in &model.world.obstacles {
            let (a, b) = o.aabb();
            lo = lo.inf(&a);
            hi = hi.sup(&b);
        }
        let c = (lo + hi) / 2.0;
        let hw = ((hi - lo).max() / 2.0 * 1.3).min(r);
        (c, hw)
    };
    let g = sample_grid(&model.field, c, hw, grid);
    // φ is defined inside the workspace only (the Koditschek–Rimon field blows up at its
    // boundary, which once labelled the top band "102"): nodes outside are left undrawn.
    let n = g.xs.len();
    let phi: Vec<f64> = g
        .phi
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            if g.xs[k % n].hypot(g.ys[k / n]) < r {
                v
            } else {
                f64::NAN
            }
        })
        .collect();
    let grad: Vec<(f64, f64)> = g
        .grad
        .iter()
        .zip(&phi)
        .map(|(v, p)| {
            if p.is_finite() {
                (v.x, v.y)
            } else {
                (f64::NAN, f64::NAN)
            }
        })
        .collect();
    let crit = critical_points(&model.field, r, 1e-3, grid.max(100));
    let labels: Vec<(f64, f64, String)> = crit
        .iter()
        .map(|p| (p.x.x, p.x.y, format!("{:?}", p.kind).to_lowercase()))
        .collect();
    let lr: Vec<(f64, f64, &str)> = labels
        .iter()
        .map(|(x, y, l)| (*x, *y, l.as_str()))
        .collect();
    fig_field(
        out,
        base,
        &format!(
            "{}: φ ({}, κ = {:.3}) and −∇φ",
            model.spec.name, model.spec.field.kind, model.field.kappa
        ),
        &FieldGridView {
            xs: &g.xs,
            ys: &g.ys,
            phi: &phi,
            grad: &grad,
        },
        &model.spec.world.obstacles,
        (model.start.x, model.start.y),
        (model.goal.x, model.goal.y),
        &lr,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_and_edges() {
        let v: Vec<f64> = (0..=100).map(f64::from).collect();
        let e = quantile_edges(&v, 4).unwrap();
        assert_eq!(e, vec![0.0, 25.0, 50.0, 75.0, 100.0]);
        assert_eq!(band(&e, 0.0), Some(0));
        assert_eq!(band(&e, 60.0), Some(2));
        assert_eq!(band(&e, 1e9), Some(3));
        assert_eq!(band(&e, f64::NAN), None);
        assert_eq!(quantile_edges(&[f64::NAN], 4), None);
        assert_eq!(fmt_sig3(0.0123456), "0.0123");
        assert_eq!(fmt_sig3(102.4), "102");
    }
}
