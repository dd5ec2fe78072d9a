//! A run in space end to end: `scenarios/space/fig05-3d.toml` run by the simulator, its
//! directory read back (`load_run3`), its figures drawn (`plot_run3`: the four-panel path,
//! force, coordinates, speed, φ) and its 3-D viewer page written (`animate_run3`) and —
//! when a Chromium is on PATH (or FORCENAV_REQUIRE_BROWSER is set) — played, orbited and
//! zoomed in a headless browser by `.ci/browser-test.sh`.
//!
//! `FORCENAV_REPORT_OUT=dir` keeps the run, the figures and the page for inspection.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use forcenav_report::{load_any_run, load_run, load_run3, plot_run3, AnyRun, RunData};
use forcenav_sim::output::run_summary_to_dir;
use forcenav_sim::scenario::apply_overrides;

/// The example scenario in space.
pub(crate) fn fig05_3d_text() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/space/fig05-3d.toml");
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A fresh scratch directory under the temp dir (or `FORCENAV_REPORT_OUT` when set).
fn scratch(name: &str) -> PathBuf {
    let base = match std::env::var_os("FORCENAV_REPORT_OUT") {
        Some(d) => PathBuf::from(d),
        None => std::env::temp_dir().join(format!("forcenav-space-{}", std::process::id())),
    };
    let dir = base.join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// fig05-3d run once (every 10th row, as the report logs it) into a scratch directory and
/// read back: the directory and the run.
pub(crate) fn fig05_3d() -> &'static (PathBuf, RunData<3>) {
    static RUN: OnceLock<(PathBuf, RunData<3>)> = OnceLock::new();
    RUN.get_or_init(|| {
        let model = apply_overrides(&fig05_3d_text(), &[])
            .unwrap()
            .compile()
            .unwrap();
        assert_eq!(model.dim(), 3);
        let dir = scratch("fig05-3d").join("run");
        run_summary_to_dir(&model, &dir, 10, true).unwrap();
        let run = load_run3(&dir).unwrap();
        (dir, run)
    })
}

/// Decodes a PNG: (width, height, share of non-white pixels, distinct colours up to 1000).
fn png_stats(path: &Path) -> (u32, u32, f64, usize) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    let (w, h) = img.dimensions();
    let mut colours = std::collections::HashSet::new();
    let mut ink = 0usize;
    for p in img.pixels() {
        if p.0 != [255, 255, 255] {
            ink += 1;
        }
        if colours.len() < 1000 {
            colours.insert(p.0);
        }
    }
    (w, h, ink as f64 / (w * h) as f64, colours.len())
}

#[test]
fn fig05_3d_reads_back_in_space() {
    let (dir, run) = fig05_3d();
    assert_eq!(run.spec.name, "fig05-3d");
    assert_eq!(run.termination(), forcenav_report::Termination::Converged);
    assert!(run.rows.len() > 4000, "{}", run.rows.len());
    // The z components are read: the start is 5 cm above the goal's plane.
    assert_eq!(run.rows[0].x.z, 0.05);
    assert!(run.rows.iter().all(|r| r.x.iter().all(|c| c.is_finite())));
    assert!(run.rows.iter().any(|r| r.v.z != 0.0) && run.rows.iter().any(|r| r.f.z != 0.0));
    // ‖f‖ of the record (the `f` column) is the norm of the three components.
    let last_contact = run
        .rows
        .iter()
        .rfind(|r| r.mode == forcenav_report::Mode::Contact)
        .unwrap();
    assert!(last_contact.f.z != 0.0 || last_contact.f.x != 0.0);
    // Two episodes: the sphere, then the Π, both left by the guard.
    assert_eq!(run.events.len(), 2);
    let hit = run.events[0].x_hit;
    let c = forcenav_control::math::vec3(0.535, 0.36, 0.03);
    assert!(((hit - c).norm() - 0.035).abs() < 5e-3, "{hit:?}");
    assert!(run.events.iter().all(|e| e.exit_cause.is_guard()));
    assert!(run
        .events
        .iter()
        .all(|e| e.x_exit.is_some_and(|p| p.z.is_finite())));
    assert_eq!(run.contact_intervals().len(), 2);
    // The planar reader refuses it; either-dimension reading finds it in space.
    let e = load_run(dir).unwrap_err().to_string();
    assert!(e.contains("in space") && e.contains("load_run3"), "{e}");
    assert!(matches!(load_any_run(dir).unwrap(), AnyRun::Space(_)));
}

#[test]
fn fig05_3d_figures() {
    let (_, run) = fig05_3d();
    let out = scratch("fig05-3d-figures");
    let files = plot_run3(run, &out).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for base in ["path3d", "speed", "coordinates", "force", "phi"] {
        for ext in ["svg", "png"] {
            assert!(names.contains(&format!("{base}.{ext}")), "{names:?}");
        }
    }
    let (w, h, ink, colours) = png_stats(&out.join("path3d.png"));
    assert_eq!((w, h), forcenav_report::SPACE_FIGURE_SIZE);
    assert!(ink > 0.05 && ink < 0.8, "{:.1} % ink", 100.0 * ink);
    assert!(colours > 50, "{colours} colours");
    let svg = std::fs::read_to_string(out.join("path3d.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    for label in [
        "fig05-3d: path in space (converged at t = 50.36 s, 2 contact episodes)",
        "top view (x–y, from +z)",
        "front view (x–z, from −y)",
        "side view (y–z, from +x)",
        "perspective (azimuth",
        "x (m)",
        "y (m)",
        "z (m)",
        "obstacle (true geometry; a group as its members)",
        "free motion (law 6)",
        "contact, sliding (law 10)",
        "hit points x_h",
        "exit points x_e",
        "start (0.6, 0.25, 0.05)",
        "goal x_D (0.37, 0.6, 0)",
        "+z",
    ] {
        assert!(svg.contains(label), "path3d.svg lacks {label:?}");
    }
    // Obstacles: the sphere and the three boxes in each of three projections (each box
    // twice: outline and the fill over its inner edges), and the perspective's faces.
    let polygons = svg.matches("<polygon").count();
    assert!(polygons > 3 * (1 + 2 * 3) + 100, "{polygons} polygons");
    for (file, labels) in [
        (
            "force.svg",
            &["f (N)", "f_d = 0.1 N", "measured force", "contact mode"][..],
        ),
        (
            "coordinates.svg",
            &["x(t), y(t), z(t)", "goal z_D = 0", "goal x_D = 0.37"][..],
        ),
        ("speed.svg", &["‖ẋ‖₁ = |ẋ| + |ẏ| + |ż|"][..]),
        ("phi.svg", &["φ(x)", "V_nc", "φ(x_h) at a hit"][..]),
    ] {
        let s = std::fs::read_to_string(out.join(file)).unwrap();
        for l in labels {
            assert!(s.contains(l), "{file} lacks {l:?}");
        }
    }
}

#[test]
fn fig05_3d_viewer_page() {
    use crate::animate_browser::{assert_self_contained, browser_check, page_data};
    let (run_dir, run) = fig05_3d();
    let dir = scratch("fig05-3d-viewer");
    let html_path = forcenav_report::animate_run3(run, &dir.join("page/fig05-3d.html")).unwrap();
    let html = std::fs::read_to_string(&html_path).unwrap();
    println!("{}: {:.0} kB", html_path.display(), html.len() as f64 / 1e3);
    assert!(html.len() < 5_000_000, "{} bytes", html.len());
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<title>fig05-3d</title>"));
    assert!(html.contains("data-dim=\"3\""));
    for id in [
        "play",
        "slider",
        "speed",
        "readout",
        "errors",
        "view",
        "view-3d",
        "view-top",
        "view-front",
        "view-side",
    ] {
        assert!(html.contains(&format!("id=\"{id}\"")), "no #{id}");
    }
    for hook in [
        "pointerdown",
        "pointermove",
        "wheel",
        "dblclick",
        "window.forcenavAnimate",
    ] {
        assert!(html.contains(hook), "no {hook}");
    }
    assert_eq!(
        html.matches("console.log(").count(),
        1,
        "one console.log in all"
    );
    assert_self_contained(&html);

    let data = page_data(&html);
    assert_eq!(data["format"], "forcenav-view3d/1");
    assert_eq!(data["name"], "fig05-3d");
    assert_eq!(data["rows"], run.rows.len());
    let n = data["frame_count"].as_u64().unwrap() as usize;
    assert!(n > 1000 && n <= forcenav_report::animate::MAX_FRAMES, "{n}");
    for key in ["t", "x", "y", "z", "fx", "fy", "fz", "phi", "mode"] {
        assert_eq!(data["frames"][key].as_array().unwrap().len(), n, "{key}");
    }
    let z: Vec<f64> = data["frames"]["z"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(z[0], 0.05);
    assert!(z.iter().any(|&v| v < 0.0), "the path goes below z = 0");
    // The sphere and the Π's three boxes, each with a surface of quads (15 numbers each).
    assert_eq!(data["solids"].as_array().unwrap().len(), 4);
    let mesh = data["mesh"].as_array().unwrap();
    assert_eq!(mesh.len(), 4);
    assert!(mesh.iter().all(|m| {
        let k = m.as_array().unwrap().len();
        k >= 6 * 15 && k % 15 == 0
    }));
    assert_eq!(data["events"].as_array().unwrap().len(), 2);
    assert_eq!(data["events"][0]["hit"].as_array().unwrap().len(), 3);
    let el = data["camera"]["elevation"].as_f64().unwrap();
    assert_eq!(el, forcenav_report::PERSPECTIVE_ELEVATION);
    let (lo, hi) = (&data["bounds"]["lo"], &data["bounds"]["hi"]);
    for (k, g) in [0.37, 0.6, 0.0].iter().enumerate() {
        assert!(lo[k].as_f64().unwrap() < *g && *g < hi[k].as_f64().unwrap());
    }
    browser_check(run_dir, &html_path, &dir.join("browser"));
}
