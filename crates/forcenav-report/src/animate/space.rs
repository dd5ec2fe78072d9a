//! The 3-D viewer's data: everything `assets/viewer3d.js` needs as one JSON value — the
//! frames (decimated rows, x, y, z, the force's three components, φ, the mode), the
//! obstacles twice (their convex solids, for the script's occlusion test, and each solid's
//! surface as quads with outward normals, for drawing), the scene's bounds, the camera the
//! page starts from (that of the figure's perspective), the contact events and the force
//! scale.
//!
//! What it is not: the markup or the script; the geometry is [`crate::space`]'s.

use forcenav_control::math::Vec3;
use serde_json::{json, Value};

use super::data::{
    column, force_scale_of, round_sig, FORCE_DIGITS, FORCE_REF_DIGITS, POSITION_DIGITS, TIME_DIGITS,
};
use super::{frame_indices, MAX_FRAMES};
use crate::space::camera::choose_azimuth;
use crate::space::{arc_cells, bounds, obstacles, Solid};
use crate::{Mode, ReportError, RowExt, RunData, PERSPECTIVE_ELEVATION};

/// A point as a JSON array, rounded to the digits that show.
fn xyz(p: Vec3) -> Value {
    json!([
        round_sig(p.x, POSITION_DIGITS),
        round_sig(p.y, POSITION_DIGITS),
        round_sig(p.z, POSITION_DIGITS)
    ])
}

/// A scenario's start or goal as a point (missing components 0).
fn point(v: &[f64]) -> Vec3 {
    let c = |k: usize| v.get(k).copied().unwrap_or(0.0);
    Vec3::new(c(0), c(1), c(2))
}

/// A solid for the script: centre, rotation (row-major), half extents, radius, obstacle.
fn solid_json(s: &Solid) -> Value {
    let r = &s.rotation;
    json!({
        "obstacle": s.obstacle,
        "center": xyz(s.center),
        "rotation": (0..3).flat_map(|i| (0..3).map(move |j| r[(i, j)])).collect::<Vec<f64>>(),
        "half": xyz(s.half),
        "radius": s.radius,
    })
}

/// A solid's surface for the script: per quad its four corners then its normal, 15 numbers,
/// flattened.
fn mesh_json(s: &Solid, span: f64) -> Value {
    let mut flat = Vec::new();
    for q in s.mesh(arc_cells(s.radius, span)) {
        for p in q.corners.iter().chain(std::iter::once(&q.normal)) {
            flat.extend(p.iter().map(|&c| round_sig(c, POSITION_DIGITS)));
        }
    }
    json!(flat)
}

/// Everything the 3-D viewer's script needs, as JSON.
pub(super) fn page_data3(run: &RunData<3>) -> Result<Value, ReportError> {
    let rows = &run.rows;
    if rows.is_empty() {
        return Err(ReportError::Empty(format!(
            "{}: trajectory.csv has no rows",
            run.dir.display()
        )));
    }
    let idx = frame_indices(rows, MAX_FRAMES);
    let spec = &run.spec;
    let shapes = obstacles(spec).map_err(|message| ReportError::Parse {
        path: run.dir.join("summary.json"),
        line: None,
        message,
    })?;
    let solids = Solid::of(&shapes);
    let (start, goal) = (point(&spec.start), point(&spec.goal));
    let path: Vec<Vec3> = idx.iter().map(|&i| rows[i].x).collect();
    let (lo, hi) = bounds(&shapes, path.iter().copied().chain([start, goal]));
    let span = (hi - lo).norm().max(1e-6);
    let elevation = PERSPECTIVE_ELEVATION.to_radians();
    let azimuth = choose_azimuth(&shapes, (lo, hi), elevation, &path, &[start, goal]);
    let force_ref = force_scale_of(
        idx.iter()
            .map(|&i| (rows[i].mode == Mode::Contact, rows[i].force_norm())),
        spec.controller.f_d,
    );
    let events: Vec<Value> = run
        .events
        .iter()
        .map(|e| json!({"hit": xyz(e.x_hit), "exit": e.x_exit.map(xyz)}))
        .collect();
    let col = |sig, f: &dyn Fn(&crate::Row<3>) -> f64| column(&idx, rows, sig, f);
    let frames = json!({
        "t": col(TIME_DIGITS, &|r| r.t),
        "x": col(POSITION_DIGITS, &|r| r.x.x),
        "y": col(POSITION_DIGITS, &|r| r.x.y),
        "z": col(POSITION_DIGITS, &|r| r.x.z),
        "fx": col(FORCE_DIGITS, &|r| r.f.x),
        "fy": col(FORCE_DIGITS, &|r| r.f.y),
        "fz": col(FORCE_DIGITS, &|r| r.f.z),
        "phi": col(FORCE_DIGITS, &|r| r.phi),
        "mode": idx.iter().map(|&i| u8::from(rows[i].mode == Mode::Contact)).collect::<Vec<u8>>(),
    });
    Ok(json!({
        "format": "forcenav-view3d/1",
        "name": spec.name,
        "description": spec.description,
        "termination": run.termination().as_str(),
        "start": xyz(start),
        "goal": xyz(goal),
        "f_d": spec.controller.f_d,
        "force_ref": round_sig(force_ref, FORCE_REF_DIGITS),
        "bounds": {"lo": xyz(lo), "hi": xyz(hi)},
        "camera": {
            "azimuth": azimuth.to_degrees(),
            "elevation": PERSPECTIVE_ELEVATION,
            "distance_factor": crate::space::camera::DISTANCE_FACTOR,
        },
        "solids": solids.iter().map(solid_json).collect::<Vec<_>>(),
        "mesh": solids.iter().map(|s| mesh_json(s, span)).collect::<Vec<_>>(),
        "events": events,
        "rows": rows.len(),
        "frame_count": idx.len(),
        "frames": frames,
    }))
}
