//! The animation page of real runs (a point mass and the 3-link arm): self-contained, the
//! trajectory decimated with its switch rows kept, and — when a Chromium is on PATH (or
//! FORCENAV_REQUIRE_BROWSER is set) — played in a headless browser by
//! `.ci/browser-test.sh`, which checks the console, the DOM and a screenshot.
//!
//! `FORCENAV_REPORT_OUT=dir` keeps the pages and the screenshots for inspection.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use forcenav_report::animate::MAX_FRAMES;
use forcenav_report::{animate_run, load_run, Mode, RunData};
use forcenav_sim::output::run_to_dir;
use forcenav_sim::scenario::{apply_overrides, builtin};

/// A fresh scratch directory under the temp dir (or `FORCENAV_REPORT_OUT` when set).
fn scratch(name: &str) -> PathBuf {
    let base = match std::env::var_os("FORCENAV_REPORT_OUT") {
        Some(d) => PathBuf::from(d),
        None => std::env::temp_dir().join(format!("forcenav-animate-{}", std::process::id())),
    };
    let dir = base.join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs a built-in scenario with overrides into `dir/run` and reads it back.
fn simulate(name: &str, set: &[&str], dir: &Path) -> (PathBuf, RunData) {
    let src = builtin(name).unwrap();
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let model = apply_overrides(src, &set).unwrap().compile().unwrap();
    let run_dir = dir.join("run");
    run_to_dir(&model, &run_dir, 1, true).unwrap();
    let run = load_run(&run_dir).unwrap();
    (run_dir, run)
}

/// The page's JSON blob.
pub(crate) fn page_data(html: &str) -> serde_json::Value {
    let open = r#"<script type="application/json" id="forcenav-data">"#;
    let start = html.find(open).expect("the JSON blob") + open.len();
    let len = html[start..].find("</script>").expect("closed");
    serde_json::from_str(&html[start..start + len]).expect("the blob is JSON")
}

/// Nothing in the page is fetched: no network URL anywhere, every src/href a data: URL.
pub(crate) fn assert_self_contained(html: &str) {
    for bad in [
        "http://",
        "https://",
        "<script src",
        "rel=\"stylesheet\"",
        "@import",
        "url(",
        "//cdn",
    ] {
        assert!(!html.contains(bad), "the page contains {bad:?}");
    }
    for attr in ["src=\"", "href=\""] {
        for (k, _) in html.match_indices(attr) {
            let value = &html[k + attr.len()..];
            assert!(
                value.starts_with("data:") || value.starts_with('#'),
                "{attr}{}…",
                &value[..value.len().min(40)]
            );
        }
    }
}

/// The checks every page must pass; returns its JSON blob.
fn check_page(run: &RunData, html_path: &Path) -> serde_json::Value {
    let html = std::fs::read_to_string(html_path).unwrap();
    let size = html.len();
    println!("{}: {:.0} kB", html_path.display(), size as f64 / 1e3);
    assert!(size < 5_000_000, "{size} bytes");
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains(&format!("<title>{}</title>", run.spec.name)));
    assert!(html.contains("<canvas id=\"view\""));
    for id in ["play", "slider", "speed", "readout", "errors"] {
        assert!(html.contains(&format!("id=\"{id}\"")), "no #{id}");
    }
    for speed in ["0.5", "1", "2", "5", "10", "50"] {
        assert!(
            html.contains(&format!("<option value=\"{speed}\"")),
            "{speed}×"
        );
    }
    assert!(html.contains("window.forcenavAnimate"));
    assert!(html.contains("console.log(\"forcenav-animate ready\")"));
    assert_eq!(
        html.matches("console.log(").count(),
        1,
        "one console.log in all"
    );
    assert_self_contained(&html);

    let data = page_data(&html);
    assert_eq!(data["name"], run.spec.name.as_str());
    assert_eq!(data["rows"], run.rows.len());
    let t: Vec<f64> = data["frames"]["t"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let n = t.len();
    assert_eq!(data["frame_count"], n);
    assert!(n <= MAX_FRAMES, "{n} frames");
    assert!(n <= run.rows.len(), "never more frames than rows");
    assert!(t.windows(2).all(|w| w[0] < w[1]), "frames in time order");
    for key in ["x", "y", "fx", "fy", "phi", "mode"] {
        assert_eq!(data["frames"][key].as_array().unwrap().len(), n, "{key}");
    }
    assert_eq!(t[0], run.rows[0].t);
    assert!((t[n - 1] - run.rows.last().unwrap().t).abs() < 1e-9);
    // Every switch row, and the row before it, is a frame in the right mode.
    let mode = data["frames"]["mode"].as_array().unwrap();
    let frame_at = |tr: f64| {
        let k = t.partition_point(|&x| x < tr - 1e-9);
        (k < n && (t[k] - tr).abs() < 1e-9).then_some(k)
    };
    let mut switches = 0;
    for i in 1..run.rows.len() {
        if run.rows[i].mode != run.rows[i - 1].mode {
            switches += 1;
            for r in [&run.rows[i - 1], &run.rows[i]] {
                let k = frame_at(r.t).unwrap_or_else(|| panic!("switch row t = {} dropped", r.t));
                assert_eq!(
                    mode[k],
                    u8::from(r.mode == Mode::Contact),
                    "mode at t = {}",
                    r.t
                );
            }
        }
    }
    assert!(switches > 0, "the run should touch an obstacle");
    assert_eq!(
        data["obstacles"].as_array().unwrap().len(),
        run.spec.world.obstacles.len()
    );
    let v = &data["view"];
    let (x0, x1) = (v["x0"].as_f64().unwrap(), v["x1"].as_f64().unwrap());
    let (y0, y1) = (v["y0"].as_f64().unwrap(), v["y1"].as_f64().unwrap());
    for p in [&run.spec.start, &run.spec.goal] {
        assert!(
            p[0] > x0 && p[0] < x1 && p[1] > y0 && p[1] < y1,
            "{p:?} in view"
        );
    }
    data
}

/// A Chromium on PATH, as the script looks for it.
fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| {
            [
                "chromium",
                "chromium-browser",
                "google-chrome",
                "google-chrome-stable",
            ]
            .map(|c| d.join(c))
        })
        .find(|p| p.is_file())
}

/// Runs `.ci/browser-test.sh` on the page when it exists and a browser is on PATH (or one
/// is required); otherwise says that the browser part was skipped.
pub(crate) fn browser_check(run_dir: &Path, html: &Path, out: &Path) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.ci/browser-test.sh");
    if !script.exists() {
        println!("browser part skipped: no {}", script.display());
        return;
    }
    let required = std::env::var_os("FORCENAV_REQUIRE_BROWSER").is_some();
    match chromium() {
        Some(b) => println!("browser: {}", b.display()),
        None if required => println!("no chromium, but FORCENAV_REQUIRE_BROWSER is set"),
        None => {
            println!("browser part skipped: no chromium on PATH");
            return;
        }
    }
    let t0 = Instant::now();
    let res = Command::new("bash")
        .arg(&script)
        .arg(run_dir)
        .arg(html)
        .env("FORCENAV_BROWSER_OUT", out)
        .output()
        .expect("bash runs");
    let stdout = String::from_utf8_lossy(&res.stdout);
    let stderr = String::from_utf8_lossy(&res.stderr);
    println!("{stdout}");
    eprintln!("{stderr}");
    assert!(
        res.status.success(),
        "browser test failed ({}):\n{stdout}\n{stderr}",
        res.status
    );
    assert!(
        stdout.contains("browser test passed"),
        "the script did not run the browser:\n{stdout}"
    );
    println!("browser part took {:.1} s", t0.elapsed().as_secs_f64());
}

#[test]
fn point_mass_run_animates() {
    let dir = scratch("fig05");
    let (run_dir, run) = simulate("fig05-disk-pi", &["sim.horizon=30"], &dir);
    assert!(run.rows.len() > MAX_FRAMES, "decimation is exercised");
    let html = animate_run(&run, &dir.join("page/animation.html")).unwrap();
    assert_eq!(html, dir.join("page/animation.html"));
    let data = check_page(&run, &html);
    assert!(data["arm"].is_null());
    assert!(data["frames"].get("q").is_none());
    assert!(data["force_ref"].as_f64().unwrap() >= run.spec.controller.f_d);
    browser_check(&run_dir, &html, &dir.join("browser"));
}

#[test]
fn arm_run_animates() {
    let dir = scratch("fig12");
    let (run_dir, run) = simulate("fig12-arm-disk-pi", &["sim.horizon=12"], &dir);
    assert_eq!(run.joints(), 3);
    let html = animate_run(&run, &dir.join("animation.html")).unwrap();
    let data = check_page(&run, &html);
    let arm = &data["arm"];
    assert_eq!(arm["links"], serde_json::json!([0.4, 0.3, 0.1]));
    assert_eq!(arm["source"], "recorded (summary.json link_lengths)");
    assert!(
        arm["tip_error"].as_f64().unwrap() < 1e-6,
        "the links reproduce the logged tip: {arm}"
    );
    let q = data["frames"]["q"].as_array().unwrap();
    assert_eq!(q.len(), 3);
    // The base is in view.
    let v = &data["view"];
    assert!(v["x0"].as_f64().unwrap() < 0.0 && v["y0"].as_f64().unwrap() < 0.0);
    browser_check(&run_dir, &html, &dir.join("browser"));
}

#[test]
fn empty_run_is_an_error() {
    let dir = scratch("empty");
    let (_, mut run) = simulate("fig11-normal-hit", &["sim.horizon=0.01"], &dir);
    run.rows.clear();
    let e = animate_run(&run, &dir.join("a.html")).unwrap_err();
    assert!(e.to_string().contains("no rows"), "{e}");
}
