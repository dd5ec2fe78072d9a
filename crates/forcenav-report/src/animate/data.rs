//! The page's data: everything the player needs as one JSON value — the frames (decimated
//! rows, rounded to the digits that show), the world (obstacle outlines, workspace, view),
//! the contact events, the arm (link lengths and where they came from) and the force scale.
//!
//! What it is not: the markup or the script (`template`, `assets/`); the arm's geometry (the
//! recorded link lengths, `forcenav-control`'s kinematics) is `crate::arm_geometry`.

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
fn column(idx: &[usize], rows: &[Row], sig: usize, f: impl Fn(&Row) -> f64) -> Value {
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

    // The arm, if any.
    let joints = run.joints();
    let is_arm = joints > 0;
    let mut arm = Value::Null;
    let mut ext: Vec<(f64, f64)> = vec![start, goal];
    let mut q_cols = Vec::new();
    if is_arm {
        let model = Arm::of_run(run)?;
        // Check the links against the logged tip on the frames only (bounded work).
        let err = model.tip_error(idx.iter().map(|&i| &rows[i]));
        ext.push((0.0, 0.0));
        for &i in &idx {
            ext.extend(model.positions(&model.angles(&rows[i])));
        }
        let link_radius = spec.robot.arm.as_ref().map_or(0.01, |a| a.link_radius);
        arm = json!({
            "links": model.lengths(),
            "source": "recorded (summary.json link_lengths)",
            "tip_error": if err.is_finite() { json!(round_sig(err, 3)) } else { Value::Null },
            "link_radius": link_radius,
        });
        for j in 0..joints {
            q_cols.push(column(&idx, rows, 7, |r| {
                r.joints.as_ref().map_or(f64::NAN, |jr| jr.q[j])
            }));
        }
    }

    // The view: start, goal, obstacles, path (and the arm), within the workspace.
    let shapes: Vec<_> = spec.world.obstacles.iter().map(shape_of).collect();
    for s in &shapes {
        let (lo, hi) = s.aabb();
        if lo.x.is_finite() && lo.y.is_finite() && hi.x.is_finite() && hi.y.is_finite() {
            ext.push((lo.x, lo.y));
            ext.push((hi.x, hi.y));
        }
    }
    ext.extend(idx.iter().map(|&i| rows[i].xy()));
    let lim = if radius.is_finite() && radius > 0.0 {
        1.05 * radius
    } else {
        f64::INFINITY
    };
    let clip = |v: f64| v.clamp(-lim, lim);
    let (x0, x1) = finite_range(ext.iter().map(|p| clip(p.0))).unwrap_or((-1.0, 1.0));
    let (y0, y1) = finite_range(ext.iter().map(|p| clip(p.1))).unwrap_or((-1.0, 1.0));
    let span = (x1 - x0).max(y1 - y0).max(1e-6);
    let pad = 0.06 * span;
    let view = json!({"x0": x0 - pad, "x1": x1 + pad, "y0": y0 - pad, "y1": y1 + pad});

    // Obstacles: one list of outlines each (holes included, filled even-odd), flattened.
    let resolution = span / 1200.0;
    let obstacles: Vec<Value> = shapes
        .iter()
        .map(|s| {
            Value::Array(
                polygonize(s, resolution)
                    .into_iter()
                    .map(|o| {
                        let flat: Vec<f64> = o
                            .into_iter()
                            .flat_map(|(x, y)| [round_sig(x, 7), round_sig(y, 7)])
                            .collect();
                        json!(flat)
                    })
                    .collect(),
            )
        })
        .collect();

    // Force scale: the typical contact force (the 90th percentile in contact mode, at least
    // f_d) is drawn 60 px long; without contact, the largest force.
    let mut fc: Vec<f64> = idx
        .iter()
        .map(|&i| &rows[i])
        .filter(|r| r.mode == Mode::Contact)
        .map(|r| r.f.x.hypot(r.f.y))
        .filter(|f| f.is_finite())
        .collect();
    fc.sort_by(f64::total_cmp);
    let f_d = spec.controller.f_d;
    let force_ref = if let Some(&p90) = fc.get(fc.len() * 9 / 10) {
        p90.max(if f_d.is_finite() { f_d } else { 0.0 })
    } else {
        idx.iter()
            .map(|&i| rows[i].f.x.hypot(rows[i].f.y))
            .filter(|f| f.is_finite())
            .fold(0.0, f64::max)
    };
    let force_ref = if force_ref > 0.0 { force_ref } else { 1.0 };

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
        "t": column(&idx, rows, 8, |r| r.t),
        "x": column(&idx, rows, 7, |r| r.x.x),
        "y": column(&idx, rows, 7, |r| r.x.y),
        "fx": column(&idx, rows, 5, |r| r.f.x),
        "fy": column(&idx, rows, 5, |r| r.f.y),
        "phi": column(&idx, rows, 5, |r| r.phi),
        "mode": idx.iter().map(|&i| u8::from(rows[i].mode == Mode::Contact)).collect::<Vec<u8>>(),
    });
    if is_arm {
        frames["q"] = Value::Array(q_cols);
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
        "force_ref": round_sig(force_ref, 4),
        "view": view,
        "obstacles": obstacles,
        "events": events,
        "arm": arm,
        "rows": rows.len(),
        "frame_count": idx.len(),
        "frames": frames,
    }))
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
