//! The world as every map-like figure (path, arm snapshots, field) draws it: the obstacles
//! filled from their true geometry, their extent, and the start and goal markers.
//!
//! What it is not: no figure is assembled here, and nothing about the robot's motion.

use plotters::style::{RGBColor, BLACK, WHITE};

use super::legend::MarkerKind;
use super::panel::{Markers, Panel};
use super::style::{fmt_g, GREEN, OBSTACLE_EDGE, OBSTACLE_FILL};
use crate::geometry::{polygonize, shape_of, signed_area, Outline};
use forcenav_sim::scenario::ObstacleSpec;
use forcenav_sim::world::shapes::Shape;

/// Obstacles of a scenario as filled polygons (true geometry, chords ≤ `resolution`):
/// outer outlines grey, holes (odd nesting depth) white.
pub(super) fn obstacle_polygons(
    obstacles: &[ObstacleSpec],
    resolution: f64,
) -> Vec<(Outline, RGBColor, Option<RGBColor>)> {
    let mut out = Vec::new();
    for s in obstacles.iter().map(shape_of) {
        let mut outlines = polygonize(&s, resolution);
        outlines.sort_by(|a, b| signed_area(b).abs().total_cmp(&signed_area(a).abs()));
        for (k, o) in outlines.iter().enumerate() {
            let depth = outlines[..k]
                .iter()
                .filter(|other| o.first().is_some_and(|&q| point_in_polygon(q, other)))
                .count();
            let fill = if depth % 2 == 0 { OBSTACLE_FILL } else { WHITE };
            out.push((o.clone(), fill, Some(OBSTACLE_EDGE)));
        }
    }
    out
}

/// A note for the caption of a map of these obstacles when one of them is a smooth union
/// with a positive blend: its joins bulge into fillets on purpose. The outline drawn is the
/// zero level set of the union's smooth-min distance (what the simulator's contact model
/// touches), not a drawing error. `None` for other worlds.
pub(super) fn smooth_union_note(obstacles: &[ObstacleSpec]) -> Option<String> {
    obstacles
        .iter()
        .map(shape_of)
        .any(|s| matches!(s, Shape::SmoothUnion { blend, .. } if blend > 0.0))
        .then(|| {
            "rounded joins: the true surface of a smooth union (smooth-min of its members)"
                .to_string()
        })
}

/// Corners of the finite bounding boxes of the obstacles.
pub(super) fn obstacle_extent(obstacles: &[ObstacleSpec]) -> Vec<(f64, f64)> {
    let mut ext = Vec::new();
    for s in obstacles.iter().map(shape_of) {
        let (lo, hi) = s.aabb();
        if lo.x.is_finite() && hi.x.is_finite() && lo.y.is_finite() && hi.y.is_finite() {
            ext.push((lo.x, lo.y));
            ext.push((hi.x, hi.y));
        }
    }
    ext
}

/// Whether `q` is inside the closed polygon `poly` (even-odd rule).
fn point_in_polygon(q: (f64, f64), poly: &[(f64, f64)]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        if (a.1 > q.1) != (b.1 > q.1) && q.0 < a.0 + (q.1 - a.1) * (b.0 - a.0) / (b.1 - a.1) {
            inside = !inside;
        }
    }
    inside
}

/// The start and goal markers every path-like figure carries, their coordinates in the
/// legend.
pub(super) fn push_start_goal(p: &mut Panel, start: (f64, f64), goal: (f64, f64)) {
    p.markers.push(Markers {
        label: format!("start ({}, {})", fmt_g(start.0), fmt_g(start.1)),
        pts: vec![start],
        color: BLACK,
        kind: MarkerKind::Dot,
        size: 5,
    });
    p.markers.push(Markers {
        label: format!("goal x_D ({}, {})", fmt_g(goal.0), fmt_g(goal.1)),
        pts: vec![goal],
        color: GREEN,
        kind: MarkerKind::Target,
        size: 6,
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_odd_inside() {
        let square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        assert!(point_in_polygon((0.5, 0.5), &square));
        assert!(!point_in_polygon((1.5, 0.5), &square));
    }
}
