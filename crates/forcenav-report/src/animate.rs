//! An animated replay of a run: one self-contained HTML page.
//!
//! [`animate_run`] writes a single HTML file — inline CSS and JavaScript and a JSON blob of
//! the decimated trajectory, nothing fetched, so it also works opened as `file://` — that
//! plays the run on a `<canvas>`:
//!
//! * the world: the true obstacles filled (outlines from [`polygonize`]), the workspace
//!   boundary where it is in view (outside shaded), a metric grid, equal axis scaling, the
//!   view fitted to the start, the goal, the obstacles and the path (and, for an arm, its
//!   base and every link position);
//! * the start, the goal, the hit and exit points of the contact episodes, the whole path
//!   faint and the path so far coloured by mode (free blue, contact red);
//! * the robot as a dot in the colour of its mode, or for an arm run (trajectory.csv has
//!   `q1..qn`) the links from the base at the origin, with the link lengths of the true arm
//!   (`robot.arm.builtin = "paper-3r"`: 0.4, 0.3, 0.1 m; a URDF arm: read from the file if it
//!   can be found; otherwise fitted to the logged tip positions by least squares);
//! * the measured force (fx, fy) as an arrow from the robot (the tip), on a fixed scale
//!   given in the legend in N per px (arrows longer than 200 px are clipped and drawn
//!   dashed);
//! * controls: a time slider, play/pause, a speed selector (0.5× to 50×) and a readout of
//!   t, the mode, ‖f‖ and φ.
//!
//! The page is meant to be tested in a headless browser (`.ci/browser-test.sh`):
//!
//! * `#autoplay` in the URL plays it at 50× on load (`#autoplay&speed=10&t=5` also sets the
//!   speed and the start time; `#t=5` only seeks);
//! * it logs nothing but one `console.log("forcenav-animate ready")`; script errors,
//!   unhandled rejections and `console.error`/`console.warn` calls are written into
//!   `<pre id="errors">` (shown in red) and counted in `<html data-errors="n">`;
//! * once drawn, `<body>` carries `data-ready="true"`, `data-frames` (frame count),
//!   `data-t` (the time shown) and `data-playing`, and `window.forcenavAnimate` is
//!   `{ play(), pause(), seek(t), frames, ready: true, t0, t1, time(), playing(), speed(x) }`
//!   where `frames` is the number of frames and `seek` returns the time it went to.
//!
//! Frames: every row when the run has at most [`MAX_FRAMES`], else every k-th row plus
//! every row next to a mode switch (both sides of it), at most [`MAX_FRAMES`] in all (when a
//! run switches more often than that, the switch rows are thinned evenly too). Between
//! frames the position (and the joint angles) is interpolated linearly; the mode, force and
//! φ are those of the last frame at or before the time shown.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use crate::geometry::shape_of;
use crate::{polygonize, ReportError, RunData, TrajRow};

/// At most this many frames go into the page.
pub const MAX_FRAMES: usize = 20_000;

/// Link lengths of the built-in `paper-3r` arm (m).
const PAPER_3R: [f64; 3] = [0.4, 0.3, 0.1];

/// Writes the animation page of `run` to `out_html` (its directory is created if needed)
/// and returns the path written. See the [module documentation](self) for what it shows.
///
/// Errors: [`ReportError::Empty`] when the trajectory has no rows, [`ReportError::Io`] when
/// the file cannot be written.
pub fn animate_run(run: &RunData, out_html: &Path) -> Result<PathBuf, ReportError> {
    let html = animation_html(run)?;
    if let Some(parent) = out_html.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|source| ReportError::Io {
            path: parent.to_path_buf(),
            source,
        })?;
    }
    std::fs::write(out_html, html).map_err(|source| ReportError::Io {
        path: out_html.to_path_buf(),
        source,
    })?;
    Ok(out_html.to_path_buf())
}

/// The animation page of `run` as a string (what [`animate_run`] writes).
pub fn animation_html(run: &RunData) -> Result<String, ReportError> {
    let data = page_data(run)?;
    // `<` only occurs inside JSON strings, where `\u003c` means the same: the blob cannot
    // close its <script> element.
    let json = serde_json::to_string(&data)
        .expect("page data serialises")
        .replace('<', "\\u003c");
    let name = html_escape(&run.spec.name);
    let mut desc = run.spec.description.trim().to_string();
    let term = run.termination();
    if !term.is_empty() {
        if !desc.is_empty() {
            desc.push_str(" — ");
        }
        let _ = write!(desc, "termination: {term}");
    }
    Ok(fill(
        PAGE,
        &[
            ("TITLE", &name),
            ("DESC", &html_escape(&desc)),
            ("DATA", &json),
            ("CSS", CSS),
            ("CAPTURE_JS", CAPTURE_JS),
            ("JS", JS),
        ],
    ))
}

/// Indices of the rows that become frames: all of them if there are at most `max`, else
/// every k-th row, the last row and the rows on both sides of each mode switch (at most
/// `max` in all; when the switch rows alone exceed that they are thinned evenly).
pub fn frame_indices(rows: &[TrajRow], max: usize) -> Vec<usize> {
    let n = rows.len();
    let max = max.max(2);
    if n <= max {
        return (0..n).collect();
    }
    let switch: Vec<bool> = (0..n)
        .map(|i| {
            (i > 0 && rows[i].mode != rows[i - 1].mode)
                || (i + 1 < n && rows[i].mode != rows[i + 1].mode)
        })
        .collect();
    let n_switch = switch.iter().filter(|&&s| s).count();
    // The first and last rows are always kept.
    let reserved = n_switch + 2;
    if reserved + 2 > max {
        let sw: Vec<usize> = (0..n).filter(|&i| switch[i]).collect();
        let m = max - 2;
        let mut out = vec![0];
        out.extend((0..m).map(|k| sw[k * sw.len() / m]));
        out.push(n - 1);
        out.sort_unstable();
        out.dedup();
        return out;
    }
    let budget = max - reserved;
    let stride = n.div_ceil(budget).max(1);
    (0..n)
        .filter(|&i| i % stride == 0 || switch[i] || i + 1 == n)
        .collect()
}

/// `v` rounded to `sig` significant digits (so that it prints short), non-finite as is.
fn round_sig(v: f64, sig: usize) -> f64 {
    if !v.is_finite() || v == 0.0 {
        return v;
    }
    format!("{:.*e}", sig.saturating_sub(1), v)
        .parse()
        .unwrap_or(v)
}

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

/// Joint positions (base, joints, tip) of a planar chain with relative joint angles `q`.
fn forward(links: &[f64], q: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(links.len() + 1);
    let (mut phi, mut x, mut y) = (0.0, 0.0, 0.0);
    out.push((x, y));
    for (l, qi) in links.iter().zip(q) {
        phi += qi;
        x += l * phi.cos();
        y += l * phi.sin();
        out.push((x, y));
    }
    out
}

/// RMS distance between the tip of `links` at the logged `q` and the logged (x, y).
fn tip_error(links: &[f64], qs: &[Vec<f64>], rows: &[TrajRow]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (q, r) in qs.iter().zip(rows) {
        let tip = *forward(links, q).last().expect("base is pushed");
        let d2 = (tip.0 - r.x).powi(2) + (tip.1 - r.y).powi(2);
        if d2.is_finite() {
            s += d2;
            n += 1;
        }
    }
    if n == 0 {
        f64::INFINITY
    } else {
        (s / n as f64).sqrt()
    }
}

/// Link lengths fitted to the logged tip positions by least squares (the tip is linear in
/// the lengths given the angles); `None` when the angles do not determine them.
fn fit_links(qs: &[Vec<f64>], rows: &[TrajRow], n: usize) -> Option<Vec<f64>> {
    let mut a = vec![vec![0.0; n + 1]; n];
    for (q, r) in qs.iter().zip(rows) {
        if !(r.x.is_finite() && r.y.is_finite() && q.iter().all(|v| v.is_finite())) {
            continue;
        }
        let mut phi = 0.0;
        let mut c = Vec::with_capacity(n);
        let mut s = Vec::with_capacity(n);
        for qi in q {
            phi += qi;
            c.push(f64::cos(phi));
            s.push(f64::sin(phi));
        }
        for i in 0..n {
            for j in 0..n {
                a[i][j] += c[i] * c[j] + s[i] * s[j];
            }
            a[i][n] += c[i] * r.x + s[i] * r.y;
        }
    }
    // Gaussian elimination with partial pivoting on the normal equations.
    let scale = (0..n).map(|i| a[i][i]).fold(0.0, f64::max);
    if scale <= 0.0 {
        return None;
    }
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))?;
        if a[p][k].abs() < 1e-10 * scale {
            return None;
        }
        a.swap(k, p);
        let pivot = a[k].clone();
        for row in a.iter_mut().skip(k + 1) {
            let m = row[k] / pivot[k];
            for (x, p) in row.iter_mut().zip(&pivot).skip(k) {
                *x -= m * p;
            }
        }
    }
    let mut l = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| a[k][j] * l[j]).sum();
        l[k] = (a[k][n] - s) / a[k][k];
    }
    l.iter().all(|v| v.is_finite() && *v > 0.0).then_some(l)
}

/// The arm of an arm run: its link lengths and where they came from.
fn arm_links(run: &RunData, qs: &[Vec<f64>], rows: &[TrajRow], n: usize) -> (Vec<f64>, String) {
    let mut candidates: Vec<(Vec<f64>, String)> = Vec::new();
    if let Some(arm) = &run.spec.robot.arm {
        if arm.builtin.as_deref() == Some("paper-3r") && n == PAPER_3R.len() {
            candidates.push((PAPER_3R.to_vec(), "builtin paper-3r".into()));
        }
        if let Some(urdf) = &arm.urdf {
            let p = Path::new(urdf);
            for path in [p.to_path_buf(), run.dir.join(p)] {
                if let Ok(model) = forcenav_sim::urdf::load_arm(&path) {
                    let l: Vec<f64> = model.links().iter().map(|l| l.length).collect();
                    if l.len() == n {
                        candidates.push((l, format!("URDF {}", path.display())));
                        break;
                    }
                }
            }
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
fn page_data(run: &RunData) -> Result<Value, ReportError> {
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

/// Escapes text for HTML element content and attribute values.
fn html_escape(s: &str) -> String {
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
fn fill(template: &str, values: &[(&str, &str)]) -> String {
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

const PAGE: &str = r##"<!DOCTYPE html>
<html lang="en" data-errors="0">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="forcenav-report animate_run">
<link rel="icon" href="data:,">
<title>{{TITLE}}</title>
<style>{{CSS}}</style>
</head>
<body data-ready="false" data-frames="0" data-playing="false">
<pre id="errors" hidden></pre>
<script>{{CAPTURE_JS}}</script>
<header><h1>{{TITLE}}</h1><p class="desc">{{DESC}}</p></header>
<div id="stage"><canvas id="view" role="img" aria-label="animation of the run"></canvas></div>
<div id="controls">
<button id="play" type="button">Play</button>
<input id="slider" type="range" min="0" max="1" step="any" value="0" aria-label="time">
<label for="speed">speed</label>
<select id="speed">
<option value="0.5">0.5×</option>
<option value="1" selected>1×</option>
<option value="2">2×</option>
<option value="5">5×</option>
<option value="10">10×</option>
<option value="50">50×</option>
</select>
<span id="readout"></span>
</div>
<script type="application/json" id="forcenav-data">{{DATA}}</script>
<script>{{JS}}</script>
</body>
</html>
"##;

const CSS: &str = r##"
html, body { margin: 0; height: 100%; background: #fff; color: #222;
  font: 14px/1.35 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", "Liberation Sans", Arial, sans-serif; }
body { display: flex; flex-direction: column; }
header { padding: 6px 14px 2px; }
h1 { font-size: 18px; margin: 0; }
.desc { margin: 2px 0 0; color: #555; font-size: 13px; }
#stage { flex: 1 1 auto; position: relative; min-height: 160px; }
#view { position: absolute; left: 0; top: 0; width: 100%; height: 100%; display: block; }
#controls { display: flex; flex-wrap: wrap; gap: 6px 12px; align-items: center; padding: 6px 14px 8px;
  border-top: 1px solid #ddd; background: #fafafa; }
#play { min-width: 5.5em; font: inherit; padding: 2px 10px; }
#slider { flex: 1 1 280px; min-width: 160px; }
#speed { font: inherit; }
#readout { flex: 1 0 100%; font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 13px;
  white-space: pre; font-variant-numeric: tabular-nums; }
#readout .mode-free { color: rgb(31,119,180); font-weight: bold; }
#readout .mode-contact { color: rgb(214,39,40); font-weight: bold; }
#errors { margin: 0; padding: 4px 14px; color: #a00; background: #fee; white-space: pre-wrap; }
"##;

/// Runs first: records script errors, unhandled rejections, failed resources and
/// console.error/console.warn calls into <pre id="errors">.
const CAPTURE_JS: &str = r##"
(function () {
  "use strict";
  var list = [];
  function report(msg) {
    list.push(String(msg));
    document.documentElement.setAttribute("data-errors", String(list.length));
    var el = document.getElementById("errors");
    if (el) { el.textContent = list.join("\n"); el.hidden = false; }
  }
  window.addEventListener("error", function (e) {
    var t = e.target;
    if (t && t !== window && t.tagName) {
      report("failed to load <" + t.tagName.toLowerCase() + "> " + (t.src || t.href || ""));
    } else {
      report("error: " + (e.message || "unknown") + (e.filename ? " (" + e.filename + ":" + e.lineno + ")" : ""));
    }
  }, true);
  window.addEventListener("unhandledrejection", function (e) {
    var r = e.reason;
    report("unhandled rejection: " + (r && r.stack ? r.stack : r));
  });
  ["error", "warn"].forEach(function (k) {
    var orig = console[k];
    console[k] = function () {
      report("console." + k + ": " + Array.prototype.map.call(arguments, String).join(" "));
      return orig.apply(console, arguments);
    };
  });
})();
"##;

const JS: &str = r##"
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("forcenav-data").textContent);
  function col(a) {
    var o = new Float64Array(a.length);
    for (var i = 0; i < a.length; i++) o[i] = (a[i] === null ? NaN : a[i]);
    return o;
  }
  var fr = D.frames;
  var T = col(fr.t), X = col(fr.x), Y = col(fr.y), FX = col(fr.fx), FY = col(fr.fy), PHI = col(fr.phi);
  var M = Uint8Array.from(fr.mode);
  var N = T.length;
  var ARM = D.arm, Q = ARM ? fr.q.map(col) : null;
  var T0 = T[0], T1 = T[N - 1];
  var C = {
    free: "rgb(31,119,180)", contact: "rgb(214,39,40)", obstacle: "rgb(170,170,170)",
    edge: "rgb(80,80,80)", ghost: "rgb(200,200,200)", force: "rgb(255,127,14)",
    arm: "rgb(64,64,80)", goal: "rgb(44,160,44)", grid: "rgb(236,236,236)",
    axis: "rgb(205,205,205)", outside: "rgb(243,243,243)", text: "rgb(60,60,60)"
  };
  var FONT = '12px system-ui, "DejaVu Sans", "Liberation Sans", Arial, sans-serif';
  var MAX_ARROW = 200; // px
  function niceUp(v) {
    if (!(v > 0) || !isFinite(v)) return 1;
    var e = Math.pow(10, Math.floor(Math.log10(v))), m = v / e;
    var n = m <= 1 + 1e-9 ? 1 : m <= 2 + 1e-9 ? 2 : m <= 5 + 1e-9 ? 5 : 10;
    return n * e;
  }
  function fmtNum(v, p) {
    if (!isFinite(v)) return "—";
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(p - 1);
    return Number(v.toPrecision(p)).toString();
  }
  var N_PER_PX = niceUp(D.force_ref / 60); // N per CSS px of a force arrow

  var stage = document.getElementById("stage");
  var canvas = document.getElementById("view"), ctx = canvas.getContext("2d");
  var bg = document.createElement("canvas"), bctx = bg.getContext("2d");
  var slider = document.getElementById("slider"), playBtn = document.getElementById("play");
  var speedSel = document.getElementById("speed"), readout = document.getElementById("readout");
  slider.min = String(T0); slider.max = String(T1);

  var W = 1, H = 1, DPR = 1, S = 1, OX = 0, OY = 0, PAD = { l: 56, r: 14, t: 10, b: 34 };
  var legendBox = null;
  function sx(x) { return OX + x * S; }
  function sy(y) { return OY - y * S; }

  function layout() {
    var r = stage.getBoundingClientRect();
    DPR = window.devicePixelRatio || 1;
    W = Math.max(60, Math.round(r.width)); H = Math.max(60, Math.round(r.height));
    [canvas, bg].forEach(function (c) { c.width = Math.round(W * DPR); c.height = Math.round(H * DPR); });
    var v = D.view, pw = W - PAD.l - PAD.r, ph = H - PAD.t - PAD.b;
    S = Math.max(1e-9, Math.min(pw / (v.x1 - v.x0), ph / (v.y1 - v.y0)));
    OX = PAD.l + pw / 2 - S * (v.x0 + v.x1) / 2;
    OY = PAD.t + ph / 2 + S * (v.y0 + v.y1) / 2;
    drawStatic();
  }

  function plotClip(c) {
    c.beginPath(); c.rect(PAD.l, PAD.t, W - PAD.l - PAD.r, H - PAD.t - PAD.b); c.clip();
  }

  function legendItems() {
    var items = [
      ["line", C.free, "free motion (law 6)"],
      ["line", C.contact, "contact, sliding (law 10)"],
      ["line", C.ghost, "whole path"]
    ];
    if (D.obstacles.length) items.push(["fill", C.obstacle, "obstacle (true geometry)"]);
    if (D.events.length) items.push(["hit", C.contact, "hit x_h / exit x_e"]);
    items.push(["start", C.text, "start"], ["goal", C.goal, "goal x_D"]);
    if (ARM) items.push(["arm", C.arm, "arm (" + ARM.links.map(function (l) { return fmtNum(l, 3); }).join(", ") + " m)"]);
    items.push(["force", C.force, "force: 50 px = " + fmtNum(50 * N_PER_PX, 3) + " N (" + fmtNum(N_PER_PX, 3) + " N/px; dashed: clipped)"]);
    return items;
  }

  // The plot corner where the legend covers the fewest drawn points.
  function placeLegend(c, items) {
    c.font = FONT;
    var w = 0;
    items.forEach(function (it) { w = Math.max(w, c.measureText(it[2]).width); });
    var bw = w + 44, bh = items.length * 17 + 10, m = 8;
    var L = PAD.l + m, R = W - PAD.r - m - bw, Tp = PAD.t + m, B = H - PAD.b - m - bh;
    var corners = [[L, Tp], [R, Tp], [L, B], [R, B]];
    var pts = [];
    var step = Math.max(1, Math.floor(N / 2000));
    for (var i = 0; i < N; i += step) pts.push([sx(X[i]), sy(Y[i])]);
    D.obstacles.forEach(function (ob) { ob.forEach(function (o) {
      var st = Math.max(2, 2 * Math.floor(o.length / 400));
      for (var k = 0; k + 1 < o.length; k += st) pts.push([sx(o[k]), sy(o[k + 1])]);
    }); });
    pts.push([sx(D.start[0]), sy(D.start[1])], [sx(D.goal[0]), sy(D.goal[1])]);
    var best = 0, bestN = Infinity;
    corners.forEach(function (cn, k) {
      var n = 0;
      pts.forEach(function (p) { if (p[0] >= cn[0] && p[0] <= cn[0] + bw && p[1] >= cn[1] && p[1] <= cn[1] + bh) n++; });
      if (n < bestN) { bestN = n; best = k; }
    });
    return { x: corners[best][0], y: corners[best][1], w: bw, h: bh };
  }

  function drawMarker(c, kind, x, y, color) {
    c.save();
    c.lineWidth = 1.5; c.strokeStyle = color; c.fillStyle = color;
    if (kind === "start") {
      c.fillStyle = "#fff"; c.strokeStyle = C.text; c.lineWidth = 2;
      c.beginPath(); c.rect(x - 5, y - 5, 10, 10); c.fill(); c.stroke();
    } else if (kind === "goal") {
      c.lineWidth = 2;
      c.beginPath(); c.arc(x, y, 7, 0, 2 * Math.PI); c.stroke();
      c.beginPath(); c.moveTo(x - 10, y); c.lineTo(x + 10, y); c.moveTo(x, y - 10); c.lineTo(x, y + 10); c.stroke();
    } else if (kind === "hit") {
      c.beginPath(); c.arc(x, y, 3.5, 0, 2 * Math.PI); c.stroke();
    } else if (kind === "exit") {
      c.strokeStyle = C.free;
      c.beginPath(); c.rect(x - 3, y - 3, 6, 6); c.stroke();
    }
    c.restore();
  }

  function drawArrow(c, x, y, dx, dy, color, dashed) {
    var len = Math.hypot(dx, dy);
    if (!(len >= 1)) return;
    var ux = dx / len, uy = dy / len, h = Math.min(9, 0.45 * len + 3);
    c.save();
    c.strokeStyle = color; c.fillStyle = color; c.lineWidth = 2.5; c.lineCap = "round";
    if (dashed) c.setLineDash([6, 4]);
    c.beginPath(); c.moveTo(x, y); c.lineTo(x + dx - ux * h * 0.8, y + dy - uy * h * 0.8); c.stroke();
    c.setLineDash([]);
    c.beginPath();
    c.moveTo(x + dx, y + dy);
    c.lineTo(x + dx - ux * h - uy * h * 0.5, y + dy - uy * h + ux * h * 0.5);
    c.lineTo(x + dx - ux * h + uy * h * 0.5, y + dy - uy * h - ux * h * 0.5);
    c.closePath(); c.fill();
    c.restore();
  }

  function drawStatic() {
    var c = bctx;
    c.setTransform(DPR, 0, 0, DPR, 0, 0);
    c.fillStyle = "#fff"; c.fillRect(0, 0, W, H);
    c.save();
    plotClip(c);
    var R = D.workspace_radius;
    c.fillStyle = C.outside; c.fillRect(0, 0, W, H);
    c.fillStyle = "#fff";
    c.beginPath(); c.arc(sx(0), sy(0), Math.min(R * S, 1e7), 0, 2 * Math.PI); c.fill();
    // Grid.
    var xa = (PAD.l - OX) / S, xb = (W - PAD.r - OX) / S, ya = (OY - (H - PAD.b)) / S, yb = (OY - PAD.t) / S;
    var step = niceUp(Math.max(xb - xa, yb - ya) / 10);
    var gx = [], gy = [], v;
    for (v = Math.ceil(xa / step) * step; v <= xb; v += step) gx.push(v);
    for (v = Math.ceil(ya / step) * step; v <= yb; v += step) gy.push(v);
    c.lineWidth = 1;
    gx.forEach(function (x) { c.strokeStyle = Math.abs(x) < step / 2 ? C.axis : C.grid; c.beginPath(); c.moveTo(Math.round(sx(x)) + 0.5, PAD.t); c.lineTo(Math.round(sx(x)) + 0.5, H - PAD.b); c.stroke(); });
    gy.forEach(function (y) { c.strokeStyle = Math.abs(y) < step / 2 ? C.axis : C.grid; c.beginPath(); c.moveTo(PAD.l, Math.round(sy(y)) + 0.5); c.lineTo(W - PAD.r, Math.round(sy(y)) + 0.5); c.stroke(); });
    // Workspace boundary.
    c.strokeStyle = "rgb(127,127,127)"; c.setLineDash([6, 4]);
    c.beginPath(); c.arc(sx(0), sy(0), Math.min(R * S, 1e7), 0, 2 * Math.PI); c.stroke();
    c.setLineDash([]);
    // Obstacles (even-odd: holes stay open).
    D.obstacles.forEach(function (ob) {
      c.beginPath();
      ob.forEach(function (o) {
        for (var k = 0; k + 1 < o.length; k += 2) {
          if (k === 0) c.moveTo(sx(o[k]), sy(o[k + 1])); else c.lineTo(sx(o[k]), sy(o[k + 1]));
        }
        c.closePath();
      });
      c.fillStyle = C.obstacle; c.fill("evenodd");
      c.strokeStyle = C.edge; c.lineWidth = 1; c.stroke();
    });
    // The whole path, faint.
    c.strokeStyle = C.ghost; c.lineWidth = 1.2; c.lineJoin = "round";
    c.beginPath();
    var pen = false;
    for (var i = 0; i < N; i++) {
      if (!isFinite(X[i]) || !isFinite(Y[i])) { pen = false; continue; }
      if (pen) c.lineTo(sx(X[i]), sy(Y[i])); else c.moveTo(sx(X[i]), sy(Y[i]));
      pen = true;
    }
    c.stroke();
    // Hits, exits, start and goal.
    D.events.forEach(function (e) {
      drawMarker(c, "hit", sx(e.hit[0]), sy(e.hit[1]), C.contact);
      if (e.exit) drawMarker(c, "exit", sx(e.exit[0]), sy(e.exit[1]), C.free);
    });
    drawMarker(c, "start", sx(D.start[0]), sy(D.start[1]));
    drawMarker(c, "goal", sx(D.goal[0]), sy(D.goal[1]), C.goal);
    c.font = FONT; c.fillStyle = C.text; c.textBaseline = "middle";
    c.fillText("start", sx(D.start[0]) + 9, sy(D.start[1]) + 12);
    c.fillStyle = C.goal;
    c.fillText("goal", sx(D.goal[0]) + 11, sy(D.goal[1]) - 11);
    c.restore();
    // Frame, ticks and labels.
    c.strokeStyle = "rgb(150,150,150)"; c.lineWidth = 1;
    c.strokeRect(PAD.l + 0.5, PAD.t + 0.5, W - PAD.l - PAD.r - 1, H - PAD.t - PAD.b - 1);
    c.font = FONT; c.fillStyle = C.text;
    var dec = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    c.textAlign = "center"; c.textBaseline = "top";
    gx.forEach(function (x) { c.fillText(x.toFixed(dec), sx(x), H - PAD.b + 4); });
    c.fillText("x (m)", PAD.l + (W - PAD.l - PAD.r) / 2, H - PAD.b + 18);
    c.textAlign = "right"; c.textBaseline = "middle";
    gy.forEach(function (y) { c.fillText(y.toFixed(dec), PAD.l - 5, sy(y)); });
    c.save();
    c.translate(13, PAD.t + (H - PAD.t - PAD.b) / 2); c.rotate(-Math.PI / 2);
    c.textAlign = "center"; c.fillText("y (m)", 0, 0);
    c.restore();
    // Legend.
    var items = legendItems();
    var b = legendBox = placeLegend(c, items);
    c.save();
    c.fillStyle = "rgba(255,255,255,0.9)"; c.strokeStyle = "rgb(190,190,190)";
    c.fillRect(b.x, b.y, b.w, b.h); c.strokeRect(b.x + 0.5, b.y + 0.5, b.w - 1, b.h - 1);
    c.font = FONT; c.textAlign = "left"; c.textBaseline = "middle";
    items.forEach(function (it, k) {
      var y = b.y + 13 + 17 * k, x = b.x + 8;
      c.strokeStyle = it[1]; c.fillStyle = it[1]; c.lineWidth = 2.5;
      if (it[0] === "line") { c.beginPath(); c.moveTo(x, y); c.lineTo(x + 24, y); c.stroke(); }
      else if (it[0] === "fill") { c.fillRect(x + 2, y - 6, 20, 12); c.strokeStyle = C.edge; c.lineWidth = 1; c.strokeRect(x + 2.5, y - 5.5, 19, 11); }
      else if (it[0] === "hit") { drawMarker(c, "hit", x + 6, y, C.contact); drawMarker(c, "exit", x + 18, y, C.free); }
      else if (it[0] === "start") drawMarker(c, "start", x + 12, y);
      else if (it[0] === "goal") { c.save(); c.translate(x + 12, y); c.scale(0.6, 0.6); drawMarker(c, "goal", 0, 0, C.goal); c.restore(); }
      else if (it[0] === "arm") { c.lineWidth = 5; c.lineCap = "round"; c.beginPath(); c.moveTo(x + 2, y); c.lineTo(x + 22, y); c.stroke(); }
      else if (it[0] === "force") drawArrow(c, x, y, 24, 0, C.force, false);
      c.fillStyle = C.text;
      c.fillText(it[2], x + 32, y);
    });
    c.restore();
  }

  // Last frame with T[k] <= t.
  function frameAt(t) {
    if (!(t > T0)) return 0;
    var lo = 0, hi = N - 1;
    if (t >= T[hi]) return hi;
    while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (T[mid] <= t) lo = mid; else hi = mid; }
    return lo;
  }

  var cur = T0, playing = false, speed = 1, lastTs = null, dragging = false;

  function draw() {
    var k = frameAt(cur);
    var a = 0;
    if (k + 1 < N && T[k + 1] > T[k]) a = Math.min(1, Math.max(0, (cur - T[k]) / (T[k + 1] - T[k])));
    function lerp(A) { return a > 0 ? A[k] + a * (A[k + 1] - A[k]) : A[k]; }
    var px = lerp(X), py = lerp(Y), mode = M[k];
    var c = ctx;
    c.setTransform(1, 0, 0, 1, 0, 0);
    c.drawImage(bg, 0, 0);
    c.setTransform(DPR, 0, 0, DPR, 0, 0);
    c.save();
    plotClip(c);
    // The path so far, by mode (segment i-1 -> i in the mode of row i-1).
    c.lineWidth = 2.2; c.lineJoin = "round"; c.lineCap = "round";
    var segMode = M[0], have = false;
    c.beginPath();
    for (var i = 0; i <= k; i++) {
      if (i > 0 && M[i - 1] !== segMode) {
        c.strokeStyle = segMode ? C.contact : C.free; c.stroke(); c.beginPath();
        segMode = M[i - 1];
        if (have) c.moveTo(sx(X[i - 1]), sy(Y[i - 1]));
      }
      if (!isFinite(X[i]) || !isFinite(Y[i])) { have = false; continue; }
      if (have) c.lineTo(sx(X[i]), sy(Y[i])); else c.moveTo(sx(X[i]), sy(Y[i]));
      have = true;
    }
    if (M[k] !== segMode) {
      c.strokeStyle = segMode ? C.contact : C.free; c.stroke(); c.beginPath();
      segMode = M[k];
      if (have) c.moveTo(sx(X[k]), sy(Y[k]));
    }
    if (have && isFinite(px) && isFinite(py)) c.lineTo(sx(px), sy(py));
    c.strokeStyle = segMode ? C.contact : C.free; c.stroke();
    // The arm.
    var tipX = px, tipY = py;
    if (ARM) {
      var phi = 0, ox = 0, oy = 0, pts = [[sx(0), sy(0)]];
      for (var j = 0; j < ARM.links.length; j++) {
        phi += lerp(Q[j]);
        ox += ARM.links[j] * Math.cos(phi); oy += ARM.links[j] * Math.sin(phi);
        pts.push([sx(ox), sy(oy)]);
      }
      if (isFinite(ox) && isFinite(oy)) {
        c.strokeStyle = C.arm; c.lineCap = "round";
        c.lineWidth = Math.max(4, 2 * ARM.link_radius * S);
        c.globalAlpha = 0.85;
        c.beginPath(); c.moveTo(pts[0][0], pts[0][1]);
        for (j = 1; j < pts.length; j++) c.lineTo(pts[j][0], pts[j][1]);
        c.stroke();
        c.globalAlpha = 1;
        c.fillStyle = C.arm; c.fillRect(pts[0][0] - 9, pts[0][1] - 9, 18, 18);
        c.fillStyle = "#fff"; c.strokeStyle = C.arm; c.lineWidth = 1.5;
        for (j = 1; j < pts.length - 1; j++) { c.beginPath(); c.arc(pts[j][0], pts[j][1], 3.5, 0, 2 * Math.PI); c.fill(); c.stroke(); }
      }
    }
    // The measured force from the robot (tip).
    var fx = FX[k], fy = FY[k], fn = Math.hypot(fx, fy);
    if (isFinite(fn) && fn > 0 && isFinite(tipX) && isFinite(tipY)) {
      var dx = fx / N_PER_PX, dy = -fy / N_PER_PX, len = Math.hypot(dx, dy), clipped = len > MAX_ARROW;
      if (clipped) { dx *= MAX_ARROW / len; dy *= MAX_ARROW / len; }
      drawArrow(c, sx(tipX), sy(tipY), dx, dy, C.force, clipped);
    }
    // The robot (tip) in the colour of its mode.
    if (isFinite(tipX) && isFinite(tipY)) {
      c.fillStyle = mode ? C.contact : C.free; c.strokeStyle = "#fff"; c.lineWidth = 2;
      c.beginPath(); c.arc(sx(tipX), sy(tipY), ARM ? 6 : 7, 0, 2 * Math.PI); c.fill(); c.stroke();
    }
    c.restore();
    // Readout and slider.
    var m = mode ? "contact" : "free";
    readout.innerHTML = "";
    readout.appendChild(document.createTextNode("t = " + cur.toFixed(3).padStart(9) + " s   mode: "));
    var sp = document.createElement("span"); sp.className = "mode-" + m; sp.textContent = m.padEnd(7);
    readout.appendChild(sp);
    readout.appendChild(document.createTextNode("   \u2016f\u2016 = " + fmtNum(fn, 4) + " N   \u03c6 = " + fmtNum(PHI[k], 4) +
      "   frame " + (k + 1) + "/" + N + (N < D.rows ? " (of " + D.rows + " rows)" : "")));
    if (!dragging) slider.value = String(cur);
    document.body.setAttribute("data-t", String(cur));
  }

  function setPlaying(p) {
    playing = p;
    playBtn.textContent = p ? "Pause" : "Play";
    document.body.setAttribute("data-playing", String(p));
  }
  function tick(ts) {
    if (!playing) { lastTs = null; return; }
    if (lastTs !== null) {
      var dt = Math.min(0.25, Math.max(0, (ts - lastTs) / 1000));
      cur = Math.min(T1, cur + dt * speed);
    }
    lastTs = ts;
    draw();
    if (cur >= T1) { setPlaying(false); lastTs = null; return; }
    window.requestAnimationFrame(tick);
  }
  function play() {
    if (playing) return;
    if (cur >= T1) cur = T0;
    setPlaying(true); lastTs = null;
    window.requestAnimationFrame(tick);
  }
  function pause() { setPlaying(false); lastTs = null; draw(); }
  function seek(t) {
    t = Number(t);
    cur = isFinite(t) ? Math.min(T1, Math.max(T0, t)) : T0;
    draw();
    return cur;
  }
  function setSpeed(x) {
    x = Number(x);
    if (isFinite(x) && x > 0) {
      speed = x;
      var opt = Array.prototype.find.call(speedSel.options, function (o) { return Number(o.value) === x; });
      if (opt) speedSel.value = opt.value;
    }
    return speed;
  }

  playBtn.addEventListener("click", function () { if (playing) pause(); else play(); });
  speedSel.addEventListener("change", function () { setSpeed(speedSel.value); });
  slider.addEventListener("input", function () { dragging = true; seek(slider.value); dragging = false; });
  document.addEventListener("keydown", function (e) {
    if (e.key === " " && e.target === document.body) { e.preventDefault(); if (playing) pause(); else play(); }
  });
  window.addEventListener("resize", function () { layout(); draw(); });

  layout();
  setSpeed(speedSel.value);
  // URL hash: #autoplay (at 50x), speed=<x>, t=<s>.
  var auto = false;
  location.hash.replace(/^#/, "").split("&").forEach(function (kv) {
    var p = kv.split("="), key = decodeURIComponent(p[0] || ""), val = decodeURIComponent(p[1] || "");
    if (key === "autoplay") { auto = true; setSpeed(50); }
    else if (key === "speed") setSpeed(val);
    else if (key === "t") cur = Math.min(T1, Math.max(T0, Number(val) || T0));
  });
  draw();
  window.forcenavAnimate = {
    play: play, pause: pause, seek: seek, frames: N, ready: true,
    t0: T0, t1: T1,
    time: function () { return cur; },
    playing: function () { return playing; },
    speed: setSpeed
  };
  document.body.setAttribute("data-frames", String(N));
  document.body.setAttribute("data-ready", "true");
  console.log("forcenav-animate ready");
  if (auto) play();
})();
"##;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mode;

    fn row(t: f64, mode: Mode) -> TrajRow {
        TrajRow {
            t,
            mode,
            x: t,
            y: 0.0,
            vx: 0.0,
            vy: 0.0,
            fx: 0.0,
            fy: 0.0,
            f: 0.0,
            f_true: 0.0,
            penetration: 0.0,
            phi: 0.0,
            v_nc: 0.0,
            x3: 0.0,
            episode: 0.0,
            extra: vec![],
        }
    }

    #[test]
    fn frames_keep_switches_and_ends() {
        let rows: Vec<TrajRow> = (0..100_001)
            .map(|i| {
                let m = if (i / 777) % 2 == 1 {
                    Mode::Contact
                } else {
                    Mode::Free
                };
                row(i as f64 * 1e-3, m)
            })
            .collect();
        let idx = frame_indices(&rows, MAX_FRAMES);
        assert!(idx.len() <= MAX_FRAMES, "{}", idx.len());
        assert!(idx.len() > MAX_FRAMES / 2, "{}", idx.len());
        assert_eq!(idx[0], 0);
        assert_eq!(*idx.last().unwrap(), rows.len() - 1);
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
        for i in 1..rows.len() {
            if rows[i].mode != rows[i - 1].mode {
                assert!(idx.binary_search(&i).is_ok() && idx.binary_search(&(i - 1)).is_ok());
            }
        }
        // Short runs: every row.
        assert_eq!(frame_indices(&rows[..500], MAX_FRAMES).len(), 500);
        // More switches than frames: thinned, still bounded.
        let chatter: Vec<TrajRow> = (0..50_000)
            .map(|i| {
                row(
                    i as f64,
                    if i % 2 == 0 {
                        Mode::Free
                    } else {
                        Mode::Contact
                    },
                )
            })
            .collect();
        let idx = frame_indices(&chatter, 1000);
        assert!(idx.len() <= 1000 && idx.len() > 900, "{}", idx.len());
        assert_eq!(*idx.last().unwrap(), 49_999);
    }

    #[test]
    fn link_fit_recovers_lengths() {
        let l = [0.4, 0.3, 0.1];
        let mut qs = Vec::new();
        let mut rows = Vec::new();
        for k in 0..200 {
            let s = k as f64 * 0.01;
            let q = vec![0.3 + s, -0.8 + 0.5 * s.sin(), 0.5 - 0.7 * s];
            let tip = *forward(&l, &q).last().unwrap();
            let mut r = row(s, Mode::Free);
            r.x = tip.0;
            r.y = tip.1;
            qs.push(q);
            rows.push(r);
        }
        let fit = fit_links(&qs, &rows, 3).unwrap();
        for (a, b) in fit.iter().zip(l) {
            assert!((a - b).abs() < 1e-9, "{fit:?}");
        }
        assert!(tip_error(&l, &qs, &rows) < 1e-12);
        // Angles that never change do not determine three lengths.
        let still = vec![qs[0].clone(); 50];
        assert!(fit_links(&still, &rows[..50], 3).is_none());
    }

    #[test]
    fn template_and_escaping() {
        assert_eq!(
            fill("a{{X}}b{{Y}}{{Z}}", &[("X", "{{Y}}"), ("Y", "2")]),
            "a{{Y}}b2{{Z}}"
        );
        assert_eq!(html_escape("<a & 'b'>"), "&lt;a &amp; &#39;b&#39;&gt;");
        assert_eq!(round_sig(0.123456789, 4), 0.1235);
        assert_eq!(round_sig(-12345.678, 3), -12300.0);
        assert!(round_sig(f64::NAN, 3).is_nan());
    }
}
