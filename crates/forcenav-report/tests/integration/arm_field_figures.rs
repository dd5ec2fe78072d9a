//! Arm snapshots and joint series of a real (short) arm run, and a potential-field figure
//! of a synthetic grid.

use std::path::{Path, PathBuf};

use forcenav_report::{
    fig_arm_snapshots, fig_field, fig_joint_series, load_run, FieldGridView, ReportError,
};
use forcenav_sim::output::run_to_dir;
use forcenav_sim::scenario::{apply_overrides, builtin, ObstacleSpec};

/// A fresh scratch directory under the temp dir (or `FORCENAV_REPORT_OUT` when set, to
/// keep the figures for inspection).
fn scratch(name: &str) -> PathBuf {
    let base = match std::env::var_os("FORCENAV_REPORT_OUT") {
        Some(d) => PathBuf::from(d),
        None => std::env::temp_dir().join(format!("forcenav-report-arm-{}", std::process::id())),
    };
    let dir = base.join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn assert_png(path: &Path) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    let (w, h) = img.dimensions();
    assert_eq!((w, h), (800, 600), "{}", path.display());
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
    let frac = ink as f64 / (w * h) as f64;
    assert!(
        frac > 0.02 && frac < 0.95,
        "{}: {:.1} % non-white pixels",
        path.display(),
        100.0 * frac
    );
    assert!(
        colours.len() > 20,
        "{}: {} colours",
        path.display(),
        colours.len()
    );
}

fn check(files: &[PathBuf], labels: &[&str]) {
    assert_eq!(files.len(), 2, "{files:?}");
    assert!(files[0].extension().unwrap() == "svg" && files[1].extension().unwrap() == "png");
    for f in files {
        assert!(f.is_file(), "{}", f.display());
    }
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    for l in labels {
        assert!(svg.contains(l), "{}: no {l:?}", files[0].display());
    }
    assert_png(&files[1]);
}

#[test]
fn arm_run_snapshots_and_joint_series() {
    let dir = scratch("arm");
    let src = builtin("fig12-arm-disk-pi").unwrap();
    let model = apply_overrides(src, &["sim.horizon=15".into()])
        .unwrap()
        .compile()
        .unwrap();
    let run_dir = dir.join("run");
    run_to_dir(&model, &run_dir, 10, true).unwrap();
    let run = load_run(&run_dir).unwrap();
    assert_eq!(run.joints(), 3);
    for prefix in ["q", "qd", "tau"] {
        for j in 1..=3 {
            let col = run.joint_column(prefix, j).expect("a joint column");
            assert_eq!(col.len(), run.rows.len(), "{prefix}{j}");
        }
        assert!(run.joint_column(prefix, 4).is_none());
    }
    assert_eq!(
        run.summary.link_lengths.as_deref(),
        Some(&forcenav_control::arm::PAPER_3R_LENGTHS[..])
    );

    let files = fig_arm_snapshots(&run, &dir, "arm_snapshots", 6).unwrap();
    check(&files, &["x (m)", "y (m)", "arm at t = 0 s", "tip path"]);

    let files =
        fig_joint_series(&run, &dir, "joint_angles", "q", "joint angles", "θ (rad)").unwrap();
    check(&files, &["t (s)", "θ (rad)", "θ₁", "θ₃"]);
    let files = fig_joint_series(
        &run,
        &dir,
        "joint_rates",
        "qd",
        "joint rates",
        "θ\u{307} (rad/s)",
    )
    .unwrap();
    check(&files, &["t (s)", "dθ/dt (rad/s)", "dθ₁/dt"]);

    // Missing pieces are reported, not drawn.
    assert!(matches!(
        fig_joint_series(&run, &dir, "none", "zz", "none", "-"),
        Err(ReportError::Empty(_))
    ));
    assert!(matches!(
        fig_arm_snapshots(&run, &dir, "none", 0),
        Err(ReportError::Empty(_))
    ));
    let mut not_arm = run.clone();
    for r in &mut not_arm.rows {
        r.joints = None;
    }
    assert!(matches!(
        fig_arm_snapshots(&not_arm, &dir, "none", 4),
        Err(ReportError::Empty(_))
    ));
    // A run directory written before summary.json carried the link lengths: an error, no fit.
    let mut old = run.clone();
    old.summary.link_lengths = None;
    let e = fig_arm_snapshots(&old, &dir, "none", 4).unwrap_err();
    assert!(matches!(e, ReportError::Parse { .. }), "{e}");
    assert!(e.to_string().contains("predates link_lengths"), "{e}");
    let mut wrong = run.clone();
    wrong.summary.link_lengths = Some(vec![0.4, 0.3]);
    let e = fig_arm_snapshots(&wrong, &dir, "none", 4).unwrap_err();
    assert!(e.to_string().contains("2 links"), "{e}");
}

/// φ and ∇φ of `f` on an n × n grid over [0, 1]².
type Field = fn(f64, f64) -> (f64, (f64, f64));

fn grid(n: usize, f: Field) -> (Vec<f64>, Vec<f64>, Vec<(f64, f64)>) {
    let xs: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
    let mut phi = Vec::with_capacity(n * n);
    let mut grad = Vec::with_capacity(n * n);
    for &y in &xs {
        for &x in &xs {
            let (p, g) = f(x, y);
            phi.push(p);
            grad.push(g);
        }
    }
    (xs, phi, grad)
}

#[test]
fn field_of_synthetic_quadratics() {
    let dir = scratch("field");
    let disk = ObstacleSpec::Disk {
        center: [0.3, 0.65],
        radius: 0.08,
    };
    let cases: [(&str, Field, &str); 2] = [
        (
            "field_bowl",
            |x, y| {
                let (dx, dy) = (x - 0.7, y - 0.4);
                (dx * dx + 2.0 * dy * dy, (2.0 * dx, 4.0 * dy))
            },
            "minimum",
        ),
        (
            "field_saddle",
            |x, y| {
                let (dx, dy) = (x - 0.7, y - 0.4);
                (dx * dx - dy * dy, (2.0 * dx, -2.0 * dy))
            },
            "saddle",
        ),
    ];
    for (base, f, kind) in cases {
        let (xs, phi, grad) = grid(161, f);
        let view = FieldGridView {
            xs: &xs,
            ys: &xs,
            phi: &phi,
            grad: &grad,
        };
        let files = fig_field(
            &dir,
            base,
            "synthetic quadratic φ",
            &view,
            std::slice::from_ref(&disk),
            (0.1, 0.1),
            (0.7, 0.4),
            &[(0.7, 0.4, kind)],
        )
        .unwrap();
        check(&files, &["x (m)", "y (m)", kind, "φ bands"]);
    }
    // A grid that does not match its arrays is reported.
    let view = FieldGridView {
        xs: &[0.0, 1.0],
        ys: &[0.0, 1.0],
        phi: &[0.0; 3],
        grad: &[(0.0, 0.0); 4],
    };
    assert!(matches!(
        fig_field(&dir, "bad", "bad", &view, &[], (0.0, 0.0), (1.0, 1.0), &[]),
        Err(ReportError::Empty(_))
    ));
}
