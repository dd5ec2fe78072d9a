//! End to end: a real fig05 run directory from the simulator, read back and plotted.

use std::path::{Path, PathBuf};

use forcenav_report::{
    fig_overlay_xy, fig_xy_series, fig_xy_series_scaled, load_run, plot_run, Mode, RunData,
    Termination,
};
use forcenav_sim::output::run_to_dir;
use forcenav_sim::scenario::{apply_overrides, builtin};

/// A fresh scratch directory under the target dir (or `FORCENAV_REPORT_OUT` when set, to
/// keep the figures for inspection).
fn scratch(name: &str) -> PathBuf {
    let base = match std::env::var_os("FORCENAV_REPORT_OUT") {
        Some(d) => PathBuf::from(d),
        None => std::env::temp_dir().join(format!("forcenav-report-{}", std::process::id())),
    };
    let dir = base.join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn simulate(name: &str, set: &[&str], dir: &Path) -> RunData {
    let src = builtin(name).unwrap();
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let model = apply_overrides(src, &set).unwrap().compile().unwrap();
    let run_dir = dir.join("run");
    run_to_dir(&model, &run_dir, 1, true).unwrap();
    load_run(&run_dir).unwrap()
}

/// Decodes a PNG and returns (width, height, non-white pixels, distinct colours).
fn png_stats(path: &Path) -> (u32, u32, usize, usize) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    let (w, h) = img.dimensions();
    let mut colours = std::collections::HashSet::new();
    let mut ink = 0;
    for p in img.pixels() {
        if p.0 != [255, 255, 255] {
            ink += 1;
        }
        if colours.len() < 1000 {
            colours.insert(p.0);
        }
    }
    (w, h, ink, colours.len())
}

fn assert_png(path: &Path) {
    let (w, h, ink, colours) = png_stats(path);
    let want = if path.file_name().is_some_and(|n| n == "path3d.png") {
        forcenav_report::SPACE_FIGURE_SIZE
    } else {
        forcenav_report::FIGURE_SIZE
    };
    assert_eq!((w, h), want, "{}", path.display());
    let frac = ink as f64 / (w * h) as f64;
    assert!(
        frac > 0.02 && frac < 0.9,
        "{}: {:.1} % non-white pixels",
        path.display(),
        100.0 * frac
    );
    assert!(colours > 20, "{}: {colours} colours", path.display());
}

fn svg_text(path: &Path) -> String {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.starts_with("<svg"), "{}", path.display());
    assert!(s.trim_end().ends_with("</svg>"), "{}", path.display());
    s
}

#[test]
fn fig05_run_loads_and_plots() {
    let dir = scratch("fig05");
    let run = simulate("fig05-disk-pi", &["sim.horizon=30"], &dir);

    // What load_run read.
    assert_eq!(run.spec.name, "fig05-disk-pi");
    assert_eq!(run.rows.len(), 30_001, "every row at --every 1");
    assert_eq!(run.joints(), 0);
    assert_eq!(run.termination(), Termination::Horizon);
    assert!(!run.events.is_empty(), "the disk is hit within 30 s");
    assert_eq!(run.events[0].episode, 1);
    let hit = &run.events[0];
    assert!(((hit.x_hit.x - 0.535).hypot(hit.x_hit.y - 0.36) - 0.035).abs() < 5e-3);
    let iv = run.contact_intervals();
    assert_eq!(iv.len(), run.events.len());
    assert!(
        (iv[0].0 - hit.t_hit).abs() < 1.5e-3,
        "{iv:?} vs {}",
        hit.t_hit
    );
    let in_contact = run.rows.iter().filter(|r| r.mode == Mode::Contact).count();
    assert!(in_contact > 100);
    let k = run.model_stiffness();
    assert!(run.rows.iter().all(|r| r.x3(k).is_finite()));
    assert!(run.rows.last().unwrap().episode >= 1);
    let st = run.stability.as_ref().expect("stability.json is read");
    assert_eq!(
        st.theorem4_holds,
        run.summary
            .stability
            .starts_with("Theorem 4 conditions hold")
    );

    // Every figure, as SVG and PNG.
    let out = dir.join("figures");
    let files = plot_run(&run, &out).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for base in ["path", "speed", "coordinates", "force", "phi"] {
        for ext in ["svg", "png"] {
            assert!(names.contains(&format!("{base}.{ext}")), "{names:?}");
        }
    }
    for f in &files {
        assert!(f.exists(), "{}", f.display());
        assert!(f.metadata().unwrap().len() > 2000, "{}", f.display());
        if f.extension().unwrap() == "png" {
            assert_png(f);
        }
    }
    let path = svg_text(&out.join("path.svg"));
    for label in [
        "x (m)",
        "y (m)",
        "fig05-disk-pi: path",
        "obstacle (true geometry)",
        "free motion (law 6)",
        "contact, sliding (law 10)",
        "hit points x_h",
        "start (0.6, 0.25)",
        "goal x_D (0.37, 0.6)",
    ] {
        assert!(path.contains(label), "path.svg lacks {label:?}");
    }
    assert!(path.contains("<polygon"), "obstacles are filled polygons");
    let speed = svg_text(&out.join("speed.svg"));
    for label in ["t (s)", "‖ẋ‖₁ (m/s)", "contact mode"] {
        assert!(speed.contains(label), "speed.svg lacks {label:?}");
    }
    let coords = svg_text(&out.join("coordinates.svg"));
    for label in ["t (s)", "position (m)", "goal x_D = 0.37", "goal y_D = 0.6"] {
        assert!(coords.contains(label), "coordinates.svg lacks {label:?}");
    }
    let force = svg_text(&out.join("force.svg"));
    for label in ["f (N)", "f_d = 0.1 N", "measured force"] {
        assert!(force.contains(label), "force.svg lacks {label:?}");
    }
    let phi = svg_text(&out.join("phi.svg"));
    for label in ["φ(x)", "V_nc", "φ(x_h) at a hit"] {
        assert!(phi.contains(label), "phi.svg lacks {label:?}");
    }

    // Overlay and sweep helpers.
    let other = simulate(
        "fig05-disk-pi",
        &[
            "sim.horizon=30",
            "sensor.noise_sigma=0.001",
            "sensor.dead_zone_k=3",
        ],
        &dir.join("noisy"),
    );
    let files = fig_overlay_xy(
        &[("σ = 0", &run), ("σ = 0.001 N", &other)],
        &out,
        "overlay",
        "fig05: noise-free and noisy force sensing",
    )
    .unwrap();
    assert_eq!(files.len(), 2);
    assert_png(&files[1]);
    let s = svg_text(&files[0]);
    assert!(s.contains("σ = 0.001 N: x") && s.contains("σ = 0: y"));

    let ks: [f64; 5] = [1e3, 3e3, 1e4, 3e4, 1e5];
    let peak: Vec<(f64, f64)> = ks.iter().map(|&k| (k, 5.0 + k.log10())).collect();
    let files = fig_xy_series(
        &out,
        "sweep",
        "peak force against stiffness",
        "K (N/m)",
        "peak force (N)",
        true,
        &[("peak ‖f‖", peak.clone())],
    )
    .unwrap();
    assert_png(&files[1]);
    assert!(svg_text(&files[0]).contains("K (N/m)"));
    let pen: Vec<(f64, f64)> = ks.iter().map(|&k| (k, 12.0 / k)).collect();
    let files = fig_xy_series_scaled(
        &out,
        "sweep_loglog",
        "penetration against stiffness",
        "K (N/m)",
        "penetration (m)",
        (true, true),
        &[("max penetration", pen)],
    )
    .unwrap();
    assert_png(&files[1]);
}

#[test]
fn load_run_errors_name_the_file() {
    let dir = scratch("errors");
    let e = load_run(&dir).unwrap_err();
    assert!(e.to_string().contains("summary.json"), "{e}");
    std::fs::write(dir.join("summary.json"), "{\"options\": {\"name\": 3}}").unwrap();
    let e = load_run(&dir).unwrap_err();
    assert!(e.to_string().contains("not a scenario"), "{e}");
}

/// Every built-in scenario in full, and fig05 with the noise of Fig. 8 (chattering), plotted:
/// for looking at the figures (`FORCENAV_REPORT_OUT=dir cargo test -p forcenav-report --
/// --ignored`).
#[test]
#[ignore = "slow; writes figures for inspection"]
fn builtin_scenarios_in_full() {
    let mut cases: Vec<(String, &str, Vec<&str>)> = forcenav_sim::scenario::BUILTIN
        .iter()
        .map(|(name, _)| (name.to_string(), *name, vec![]))
        .collect();
    cases.push((
        "fig08-noise".into(),
        "fig05-disk-pi",
        vec!["sensor.noise_sigma=0.001", "sim.zeno_rate=0"],
    ));
    for (label, name, set) in cases {
        let dir = scratch(&label);
        let src = builtin(name).unwrap();
        let model = apply_overrides(src, &[]).unwrap().compile().unwrap();
        let files = if model.dim() == 3 {
            // A built-in in space: its own reader and figures.
            forcenav_sim::output::run_summary_to_dir(&model, &dir.join("run"), 1, true).unwrap();
            let run = forcenav_report::load_run3(&dir.join("run")).unwrap();
            forcenav_report::plot_run3(&run, &dir.join("figures")).unwrap()
        } else {
            let run = simulate(name, &set, &dir);
            plot_run(&run, &dir.join("figures")).unwrap()
        };
        for f in files.iter().filter(|f| f.extension().unwrap() == "png") {
            assert_png(f);
        }
    }
}
