//! The page's data: everything the player needs as one JSON value — the frames (decimated
//! rows, rounded to the digits that show), the world (obstacle outlines, workspace, view),
//! the contact events, the arm (link lengths and where they came from) and the force scale.
//!
//! What it is not: the markup or the script (`template`, `assets/`); the arm's geometry is
//! `crate::arm_geometry`.

use serde_json::{json, Value};

use super::{frame_indices, MAX_FRAMES};
use crate::arm_geometry::{fit_links, forward, scenario_links, tip_error, LinkSource};
use crate::geometry::{polygonize, shape_of};
use crate::{ReportError, RunData, TrajRow};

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
fn column(idx: &[usize], rows: &[TrajRow], sig: usize, f: impl Fn(&TrajRow) -> f64) -> Value {
    Value::Array(
        idx.iter()
            .map(|&i| {
                let v = round_sig(f(&rows[i]), sig);
                serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
            })
            .collect(),
    )
}

/// Number of joint-angle columns `q1..qn` (consecutive from 1) of the run.
fn joint_count(run: &RunData) -> usize {
    (1..)
        .take_while(|j| run.extra_columns.iter().any(|c| c == &format!("q{j}")))
        .count()
}

/// The arm of an arm run: its link lengths and where they came from.
fn arm_links(run: &RunData, qs: &[Vec<f64>], rows: &[TrajRow], n: usize) -> (Vec<f64>, String) {
    let mut candidates: Vec<(Vec<f64>, String)> = Vec::new();
    let mut have_urdf = false;
    for (l, source) in scenario_links(run) {
        match source {
            LinkSource::Paper3r if l.len() == n => {
                candidates.push((l, "builtin paper-3r".into()));
            }
            // The first path whose URDF has n links.
            LinkSource::Urdf(path) if l.len() == n && !have_urdf => {
                candidates.push((l, format!("URDF {}", path.display())));
                have_urdf = true;
            }
            _ => {}
        }
    }
    if let Some(l) = fit_links(qs, rows, n) {
        candidates.push((l, "fitted to the logged tip positions".into()));
    }
    // The first candidate that reproduces the logged tip, else the one closest to it.
    let mut best: Option<(f64, Vec<f64>, String)> = None;
    for (l, src) in candidates {
        let e = tip_error(&l, qs, rows);
        let reach: f64 = l.iter().sum();
        if e <= 1e-3 * reach {
            return (l, src);
        }
        if best.as_ref().is_none_or(|b| e < b.0) {
            best = Some((e, l, src));
        }
    }
    match best {
        Some((_, l, src)) => (l, src),
        None => {
            // Nothing known: equal links reaching the farthest logged tip.
            let reach = rows
                .iter()
                .map(|r| r.x.hypot(r.y))
                .filter(|d| d.is_finite())
                .fold(0.0, f64::max)
                .max(1e-3);
            (
                vec![reach / n as f64; n],
                "unknown (equal links, a guess)".into(),
            )
        }
    }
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
    let joints = joint_count(run);
    let is_arm = joints > 0;
    let mut arm = Value::Null;
    let mut ext: Vec<(f64, f64)> = vec![start, goal];
    let mut q_cols = Vec::new();
    if is_arm {
        let pos: Vec<usize> = (1..=joints)
            .map(|j| {
                run.extra_columns
                    .iter()
                    .position(|c| c == &format!("q{j}"))
                    .expect("counted above")
            })
            .collect();
        let qs_all: Vec<Vec<f64>> = rows
            .iter()
            .map(|r| pos.iter().map(|&p| r.extra[p]).collect())
            .collect();
        // Fit and check on the frames only (enough rows, and bounded work).
        let sel_q: Vec<Vec<f64>> = idx.iter().map(|&i| qs_all[i].clone()).collect();
        let sel_r: Vec<TrajRow> = idx.iter().map(|&i| rows[i].clone()).collect();
        let (links, source) = arm_links(run, &sel_q, &sel_r, joints);
        let err = tip_error(&links, &sel_q, &sel_r);
        ext.push((0.0, 0.0));
        for q in &sel_q {
            ext.extend(forward(&links, q));
        }
        let link_radius = spec.robot.arm.as_ref().map_or(0.01, |a| a.link_radius);
        arm = json!({
            "links": links,
            "source": source,
            "tip_error": if err.is_finite() { json!(round_sig(err, 3)) } else { Value::Null },
            "link_radius": link_radius,
        });
        for p in &pos {
            q_cols.push(column(&idx, rows, 7, |r| r.extra[*p]));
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
    ext.extend(idx.iter().map(|&i| (rows[i].x, rows[i].y)));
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
        .filter(|r| r.mode.is_contact())
        .map(|r| r.fx.hypot(r.fy))
        .filter(|f| f.is_finite())
        .collect();
    fc.sort_by(f64::total_cmp);
    let f_d = spec.controller.f_d;
    let force_ref = if let Some(&p90) = fc.get(fc.len() * 9 / 10) {
        p90.max(if f_d.is_finite() { f_d } else { 0.0 })
    } else {
        idx.iter()
            .map(|&i| rows[i].fx.hypot(rows[i].fy))
            .filter(|f| f.is_finite())
            .fold(0.0, f64::max)
    };
    let force_ref = if force_ref > 0.0 { force_ref } else { 1.0 };

    let events: Vec<Value> = run
        .events
        .iter()
        .map(|e| {
            json!({
                "hit": [e.x_hit, e.y_hit],
                "exit": e.exit_point().map(|(x, y)| vec![x, y]),
            })
        })
        .collect();

    let mut frames = json!({
        "t": column(&idx, rows, 8, |r| r.t),
        "x": column(&idx, rows, 7, |r| r.x),
        "y": column(&idx, rows, 7, |r| r.y),
        "fx": column(&idx, rows, 5, |r| r.fx),
        "fy": column(&idx, rows, 5, |r| r.fy),
        "phi": column(&idx, rows, 5, |r| r.phi),
        "mode": idx.iter().map(|&i| u8::from(rows[i].mode.is_contact())).collect::<Vec<u8>>(),
    });
    if is_arm {
        frames["q"] = Value::Array(q_cols);
    }
    Ok(json!({
        "format": "forcenav-animate/1",
        "name": spec.name,
        "description": spec.description,
        "termination": run.termination(),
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
