//! An animated replay of a run: one self-contained HTML page — for a run in space the 3-D
//! viewer of [`animate_run3`] (the same controls, readout and test hooks, the world drawn
//! from an orbiting camera; its data are `space`'s, its markup and script
//! `assets/viewer3d.*`).
//!
//! [`animate_run`] writes a single HTML file — inline CSS and JavaScript and a JSON blob of
//! the decimated trajectory, nothing fetched, so it also works opened as `file://` — that
//! plays the run on a `<canvas>`:
//!
//! * the world: the true obstacles filled (outlines from [`polygonize`](crate::polygonize)), the workspace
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
//!
//! The page is assembled from `assets/player.html` (the markup, with `{{KEY}}` slots),
//! `assets/player.css`, `assets/capture.js` (runs first: records script errors, unhandled
//! rejections, failed resources and `console.error`/`console.warn` calls into
//! `<pre id="errors">`) and `assets/player.js` (the player), all embedded in the library.
//!
//! What it is not: no figure (see the `fig_*` functions), and nothing is computed from the
//! run beyond decimation, the view and the force scale; the arm's geometry is
//! `crate::arm_geometry`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::{ReportError, Row, RunData};

mod data;
mod space;
mod template;

use template::{fill, html_escape, CAPTURE_JS, CSS, JS, PAGE, VIEWER_CSS, VIEWER_JS, VIEWER_PAGE};

/// At most this many frames go into the page.
pub const MAX_FRAMES: usize = 20_000;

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
    let data = data::page_data(run)?;
    let slots = page_slots(&run.spec, run.termination(), &data, JS);
    Ok(fill(PAGE, &refs(&slots)))
}

/// Writes the 3-D viewer page of a run in space to `out_html` (its directory is created if
/// needed) and returns the path written: the page of [`animate_run`] (controls, readout,
/// `#autoplay`, the error capture, `window.forcenavAnimate`) with the world drawn from an
/// orbiting camera instead of the plane:
///
/// * the obstacles' surfaces (their convex members tessellated, see
///   [`crate::space::Solid::mesh`]) facing the eye, shaded and painted far to near, over a
///   floor grid at the scene's lowest z with an axis triad;
/// * the whole path faint, the path so far coloured by mode, both pale and dashed where an
///   obstacle hides them from the eye; the hit, exit, start and goal markers; the robot as a
///   dot (translucent when hidden) with the measured force as an arrow, foreshortened;
/// * drag to orbit (azimuth and elevation), wheel or two-finger pinch to zoom (the eye's
///   distance), double-click or the `3-D` button to return to the first view, `top`,
///   `front`, `side` for the orthographic directions of the figure
///   ([`crate::fig_space_path`]); the first view is the figure's perspective camera.
///
/// For tests, `<body>` also carries `data-dim="3"` and `data-view` (azimuth and elevation in
/// degrees, distance in m, after every drawing), and `window.forcenavAnimate` also has
/// `dim: 3`, `view()` (`{azimuth, elevation, distance}`) and `setView(az, el, dist)`; the URL
/// hash takes `view=top|front|side|3d`, `az=` and `el=` besides the player's keys.
///
/// Errors: [`ReportError::Empty`] when the trajectory has no rows, [`ReportError::Parse`]
/// when an obstacle is not a 3-D one, [`ReportError::Io`] when the file cannot be written.
pub fn animate_run3(run: &RunData<3>, out_html: &Path) -> Result<PathBuf, ReportError> {
    let html = animation_html3(run)?;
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

/// The 3-D viewer page of `run` as a string (what [`animate_run3`] writes).
pub fn animation_html3(run: &RunData<3>) -> Result<String, ReportError> {
    let data = space::page_data3(run)?;
    let mut slots = page_slots(&run.spec, run.termination(), &data, VIEWER_JS);
    slots.push(("CSS3", VIEWER_CSS.to_string()));
    Ok(fill(VIEWER_PAGE, &refs(&slots)))
}

/// The values of a page's slots: title, description (with the termination), the JSON
/// blob, the style sheet, the error capture and the script.
fn page_slots(
    spec: &forcenav_sim::Spec,
    termination: crate::Termination,
    data: &serde_json::Value,
    js: &str,
) -> Vec<(&'static str, String)> {
    // `<` only occurs inside JSON strings, where `\u003c` means the same: the blob cannot
    // close its <script> element.
    let json = serde_json::to_string(data)
        .expect("page data serialises")
        .replace('<', "\\u003c");
    let mut desc = spec.description.trim().to_string();
    if !desc.is_empty() {
        desc.push_str(" — ");
    }
    let _ = write!(desc, "termination: {termination}");
    vec![
        ("TITLE", html_escape(&spec.name)),
        ("DESC", html_escape(&desc)),
        ("DATA", json),
        ("CSS", CSS.to_string()),
        ("CAPTURE_JS", CAPTURE_JS.to_string()),
        ("JS", js.to_string()),
    ]
}

/// The slots as [`fill`] takes them.
fn refs<'a>(slots: &'a [(&'static str, String)]) -> Vec<(&'a str, &'a str)> {
    slots.iter().map(|(k, v)| (*k, v.as_str())).collect()
}

/// Indices of the rows that become frames: all of them if there are at most `max`, else
/// every k-th row, the last row and the rows on both sides of each mode switch (at most
/// `max` in all; when the switch rows alone exceed that they are thinned evenly).
pub fn frame_indices<const D: usize>(rows: &[Row<D>], max: usize) -> Vec<usize> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mode;

    fn row(t: f64, mode: Mode) -> Row {
        crate::data::test_row(t, mode)
    }

    #[test]
    fn frames_keep_switches_and_ends() {
        let rows: Vec<Row> = (0..100_001)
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
        let chatter: Vec<Row> = (0..50_000)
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
}
