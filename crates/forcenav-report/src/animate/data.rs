//! The page's data: everything the player needs as one JSON value — the frames (decimated
//! rows, rounded to the digits that show), the world (obstacle outlines, workspace, view),
//! the contact events, the arm (link lengths and where they came from) and the force scale.
//!
//! What it is not: the markup or the script (`template`, `assets/`); the arm's geometry (the
//! recorded link lengths, `forcenav-control`'s kinematics) is `crate::arm_geometry`.

use forcenav_sim::world::shapes::Shape;
use serde_json::{json, Value};

use super::{frame_indices, MAX_FRAMES};
use crate::arm_geometry::Arm;
use crate::geometry::{polygonize, shape_of};
use crate::{Mode, ReportError, Row, RowExt, RunData};

/// `v` rounded to `sig` significant digits (so that it prints short), non-finite as is.
pub(super) fn round_sig(v: f64, sig: usize) -> f64 {
    if !v.is_finite() || v == 0.0 {
        return v;
    }
    format!("{:.*e}", sig.saturating_sub(1), v)
        .parse()
        .unwrap_or(v)
}

/// One frame column: `f` of the rows `idx`, rounded to `sig` digits, non-finite as null.
pub(super) fn column<const D: usize>(
    idx: &[usize],
    rows: &[Row<D>],
    sig: usize,
    f: impl Fn(&Row<D>) -> f64,
) -> Value {
    Value::Array(
        idx.iter()
            .map(|&i| {
                let v = round_sig(f(&rows[i]), sig);
                serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
            })
            .collect(),
    )
}

/// Smallest and largest finite values.
fn finite_range(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    v.filter(|x| x.is_finite()).fold(None, |acc, x| match acc {
        None => Some((x, x)),
        Some((lo, hi)) => Some((lo.min(x), hi.max(x))),
    })
}

/// Share of the view's span padded on each side.
const VIEW_PAD: f64 = 0.06;
/// The workspace radius is widened by this factor to clip the view.
const VIEW_WORKSPACE_MARGIN: f64 = 1.05;
/// The view's span when the data has no finite extent on an axis.
const VIEW_FALLBACK: (f64, f64) = (-1.0, 1.0);
/// The smallest span of the view.
const MIN_VIEW_SPAN: f64 = 1e-6;
/// Obstacle outlines are traced at the view's span over this.
const OUTLINE_DIVISIONS: f64 = 1200.0;
/// The link radius drawn when the run's spec gives none.
const DEFAULT_LINK_RADIUS: f64 = 0.01;
/// Significant digits of positions and joint angles in the page.
pub(super) const POSITION_DIGITS: usize = 7;
/// Significant digits of the time column.
pub(super) const TIME_DIGITS: usize = 8;
/// Significant digits of forces and φ.
pub(super) const FORCE_DIGITS: usize = 5;
/// Significant digits of the force scale.
pub(super) const FORCE_REF_DIGITS: usize = 4;
/// Significant digits of the arm's tip error.
const TIP_ERROR_DIGITS: usize = 3;

/// Everything the page's script needs, as JSON.
pub(super) fn page_data(run: &RunData) -> Result<Value, ReportError> {
    let rows = &run.rows;
    if rows.is_empty() {
        return Err(ReportError::Empty(format!(
            "{}: trajectory.csv has no rows",
            run.dir.display()
        )));
    }
    let idx = frame_indices(rows, MAX_FRAMES);
    let spec = &run.spec;
    let start = (spec.start[0], spec.start[1]);
    let goal = (spec.goal[0], spec.goal[1]);
    let radius = spec.world.workspace.radius;

    let mut ext: Vec<(f64, f64)> = vec![start, goal];
    let (arm, q_cols) = arm_data(run, &idx, &mut ext)?;
    let shapes: Vec<_> = spec.world.obstacles.iter().map(shape_of).collect();
    let (view, span) = view(&shapes, rows, &idx, ext, radius);
    let obstacles = obstacle_outlines(&shapes, span / OUTLINE_DIVISIONS);
    let f_d = spec.controller.f_d;
    let force_ref = force_scale(rows, &idx, f_d);

    let events: Vec<Value> = run
        .events
        .iter()
        .map(|e| {
            json!({
                "hit": [e.x_hit.x, e.x_hit.y],
                "exit": e.x_exit.map(|p| vec![p.x, p.y]),
            })
        })
        .collect();

    let mut frames = json!({
        "t": column(&idx, rows, TIME_DIGITS, |r| r.t),
        "x": column(&idx, rows, POSITION_DIGITS, |r| r.x.x),
        "y": column(&idx, rows, POSITION_DIGITS, |r| r.x.y),
        "fx": column(&idx, rows, FORCE_DIGITS, |r| r.f.x),
        "fy": column(&idx, rows, FORCE_DIGITS, |r| r.f.y),
        "phi": column(&idx, rows, FORCE_DIGITS, |r| r.phi),
        "mode": idx.iter().map(|&i| u8::from(rows[i].mode == Mode::Contact)).collect::<Vec<u8>>(),
    });
    if let Some(q) = q_cols {
        frames["q"] = Value::Array(q);
    }
    Ok(json!({
        "format": "forcenav-animate/1",
        "name": spec.name,
        "description": spec.description,
        "termination": run.termination().as_str(),
        "start": [start.0, start.1],
        "goal": [goal.0, goal.1],
        "workspace_radius": radius,
        "f_d": f_d,
        "force_ref": round_sig(force_ref, FORCE_REF_DIGITS),
        "view": view,
        "obstacles": obstacles,
        "events": events,
        "arm": arm,
        "rows": rows.len(),
        "frame_count": idx.len(),
        "frames": frames,
    }))
}

/// The arm of an arm run (null and no joint columns for the point robot): its links, where
/// they came from, their error against the logged tip on the frames `idx` (bounded work),
/// and the joint-angle columns; the base and the links' joints on every frame join `ext`.
fn arm_data(
    run: &RunData,
    idx: &[usize],
    ext: &mut Vec<(f64, f64)>,
) -> Result<(Value, Option<Vec<Value>>), ReportError> {
    let joints = run.joints();
    if joints == 0 {
        return Ok((Value::Null, None));
    }
    let rows = &run.rows;
    let model = Arm::of_run(run)?;
    let err = model.tip_error(idx.iter().map(|&i| &rows[i]));
    ext.push((0.0, 0.0));
    for &i in idx {
        ext.extend(model.positions(&model.angles(&rows[i])));
    }
    let link_radius = run
        .spec
        .robot
        .arm
        .as_ref()
        .map_or(DEFAULT_LINK_RADIUS, |a| a.link_radius);
    let arm = json!({
        "links": model.lengths(),
        "source": "recorded (summary.json link_lengths)",
        "tip_error": if err.is_finite() { json!(round_sig(err, TIP_ERROR_DIGITS)) } else { Value::Null },
        "link_radius": link_radius,
    });
    let q_cols = (0..joints)
        .map(|j| {
            column(idx, rows, POSITION_DIGITS, |r| {
                r.joints.as_ref().map_or(f64::NAN, |jr| jr.q[j])
            })
        })
        .collect();
    Ok((arm, Some(q_cols)))
}

/// The view and its span: `ext` (start, goal, the arm), the obstacles' bounding boxes and
/// the path on the frames `idx`, clipped to the workspace (radius `radius`) and padded.
fn view(
    shapes: &[Shape],
    rows: &[Row],
    idx: &[usize],
    mut ext: Vec<(f64, f64)>,
    radius: f64,
) -> (Value, f64) {
    for s in shapes {
        let (lo, hi) = s.aabb();
        if lo.x.is_finite() && lo.y.is_finite() && hi.x.is_finite() && hi.y.is_finite() {
            ext.push((lo.x, lo.y));
            ext.push((hi.x, hi.y));
        }
    }
    ext.extend(idx.iter().map(|&i| rows[i].xy()));
    let lim = if radius.is_finite() && radius > 0.0 {
        VIEW_WORKSPACE_MARGIN * radius
    } else {
        f64::INFINITY
    };
    let clip = |v: f64| v.clamp(-lim, lim);
    let (x0, x1) = finite_range(ext.iter().map(|p| clip(p.0))).unwrap_or(VIEW_FALLBACK);
    let (y0, y1) = finite_range(ext.iter().map(|p| clip(p.1))).unwrap_or(VIEW_FALLBACK);
    let span = (x1 - x0).max(y1 - y0).max(MIN_VIEW_SPAN);
    let pad = VIEW_PAD * span;
    let view = json!({"x0": x0 - pad, "x1": x1 + pad, "y0": y0 - pad, "y1": y1 + pad});
    (view, span)
}

/// The obstacles traced at `resolution`: one list of outlines each (holes included, filled
/// even-odd), each outline's points flattened to x, y, x, y, ….
fn obstacle_outlines(shapes: &[Shape], resolution: f64) -> Vec<Value> {
    shapes
        .iter()
        .map(|s| {
            Value::Array(
                polygonize(s, resolution)
                    .into_iter()
                    .map(|o| {
                        let flat: Vec<f64> = o
                            .into_iter()
                            .flat_map(|(x, y)| {
                                [round_sig(x, POSITION_DIGITS), round_sig(y, POSITION_DIGITS)]
                            })
                            .collect();
                        json!(flat)
                    })
                    .collect(),
            )
        })
        .collect()
}

/// The force drawn 60 px long: the typical contact force on the frames `idx` (the 90th
/// percentile in contact mode, at least `f_d`); without contact, the largest force; 1 when
/// there is no force at all.
fn force_scale(rows: &[Row], idx: &[usize], f_d: f64) -> f64 {
    force_scale_of(
        idx.iter().map(|&i| {
            (
                rows[i].mode == Mode::Contact,
                rows[i].f.x.hypot(rows[i].f.y),
            )
        }),
        f_d,
    )
}

/// The force scale of [`force_scale`] from (in contact mode, ‖f‖) of each frame.
pub(super) fn force_scale_of(frames: impl Iterator<Item = (bool, f64)>, f_d: f64) -> f64 {
    let all: Vec<(bool, f64)> = frames.filter(|f| f.1.is_finite()).collect();
    let mut fc: Vec<f64> = all.iter().filter(|f| f.0).map(|f| f.1).collect();
    fc.sort_by(f64::total_cmp);
    let force_ref = if let Some(&p90) = fc.get(fc.len() * 9 / 10) {
        p90.max(if f_d.is_finite() { f_d } else { 0.0 })
    } else {
        all.iter().map(|f| f.1).fold(0.0, f64::max)
    };
    if force_ref > 0.0 {
        force_ref
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding() {
        assert_eq!(round_sig(0.123456789, 4), 0.1235);
        assert_eq!(round_sig(-12345.678, 3), -12300.0);
        assert!(round_sig(f64::NAN, 3).is_nan());
    }
}
