//! `forcenav export mjcf`: fig05 exported as the hand-written examples/mujoco model has it
//! (one geom per obstacle and Π member, the sizes shrunk by the robot sphere, the timestep,
//! the compliance), `--set` and `--robot-radius` honoured, an existing file kept without
//! `--force`, and an arm scenario or a too-thin obstacle refused with the key named and
//! nothing written; fig05-3d exported in space (three slides, the sphere, the Π's boxes, a
//! turned box's quaternion from `--set`).
use std::path::{Path, PathBuf};

use crate::common::{self, forcenav, stderr};

fn tmp(name: &str) -> PathBuf {
    common::tmp("export", name)
}

/// The values of attribute `key` on every `<tag …>` line of `xml`, in order.
fn attrs<'a>(xml: &'a str, tag: &str, key: &str) -> Vec<&'a str> {
    let open = format!("<{tag} ");
    let pat = format!(" {key}=\"");
    xml.lines()
        .filter(|l| l.trim_start().starts_with(&open))
        .filter_map(|l| {
            let i = l.find(&pat)? + pat.len();
            Some(&l[i..i + l[i..].find('"')?])
        })
        .collect()
}

#[test]
fn fig05_exports_as_the_hand_written_model() {
    let d = tmp("fig05");
    let o = forcenav(
        &["export", "mjcf", "fig05-disk-pi", "--out", "fig05.xml"],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("4 geoms for 2 obstacles"), "{out}");
    let xml = std::fs::read_to_string(d.join("fig05.xml")).unwrap();
    assert!(xml.trim_end().ends_with("</mujoco>"));
    assert_eq!(attrs(&xml, "option", "timestep"), ["0.0001"]);
    assert_eq!(attrs(&xml, "geom", "solref"), ["-10000 -0"]);
    assert_eq!(
        attrs(&xml, "geom", "type"),
        ["cylinder", "capsule", "capsule", "capsule", "sphere"]
    );
    assert_eq!(
        attrs(&xml, "geom", "size"),
        ["0.033 0.05", "0.008", "0.008", "0.008", "0.002"]
    );
    assert_eq!(attrs(&xml, "joint", "type"), ["slide", "slide"]);
    assert_eq!(attrs(&xml, "inertial", "mass"), ["1"]);
    assert_eq!(attrs(&xml, "motor", "joint"), ["x", "y"]);
    // No temporary file is left beside it.
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["fig05.xml"]);

    // --set and --robot-radius reach the file; --force replaces it.
    let o = forcenav(&o_args(), &d);
    assert_eq!(o.status.code(), Some(2), "an existing file is kept");
    assert!(stderr(&o).contains("pass --force"), "{}", stderr(&o));
    let mut args = o_args();
    args.push("--force");
    let o = forcenav(&args, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let xml = std::fs::read_to_string(d.join("fig05.xml")).unwrap();
    assert_eq!(attrs(&xml, "option", "timestep"), ["0.0002"]);
    assert_eq!(attrs(&xml, "geom", "solref"), ["-20000 -0"]);
    assert_eq!(
        attrs(&xml, "geom", "size"),
        ["0.03 0.05", "0.005", "0.005", "0.005", "0.005"]
    );
}

/// scenarios/space/fig05-3d.toml, absolute.
fn fig05_3d() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/space/fig05-3d.toml")
        .to_string_lossy()
        .into_owned()
}

#[test]
fn fig05_3d_exports_in_space() {
    let d = tmp("fig05-3d");
    let scenario = fig05_3d();
    let o = forcenav(&["export", "mjcf", &scenario, "--out", "fig05-3d.xml"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("4 geoms for 2 obstacles") && out.contains("on 3 slide joints"),
        "{out}"
    );
    let xml = std::fs::read_to_string(d.join("fig05-3d.xml")).unwrap();
    assert_eq!(attrs(&xml, "joint", "name"), ["x", "y", "z"]);
    assert_eq!(attrs(&xml, "joint", "axis"), ["1 0 0", "0 1 0", "0 0 1"]);
    assert_eq!(attrs(&xml, "motor", "joint"), ["x", "y", "z"]);
    assert_eq!(
        attrs(&xml, "geom", "type"),
        ["sphere", "box", "box", "box", "sphere"]
    );
    assert_eq!(
        attrs(&xml, "geom", "size"),
        [
            "0.033",
            "0.063 0.008 0.063",
            "0.063 0.008 0.063",
            "0.008 0.063 0.063",
            "0.002"
        ]
    );
    assert_eq!(
        attrs(&xml, "geom", "pos")[..2],
        ["0.535 0.36 0.03", "0.38 0.55 0"]
    );
    assert_eq!(attrs(&xml, "geom", "quat"), ["1 0 0 0"; 3]);
    assert_eq!(attrs(&xml, "key", "qpos"), ["0.6 0.25 0.05"]);
    assert_eq!(attrs(&xml, "site", "pos"), ["0.37 0.6 0"]);

    // A member turned by --set: a quarter turn about z is (cos π/4, 0, 0, sin π/4); a
    // --robot-radius no smaller than the boxes' 5 mm half thickness + 5 mm rounding is refused.
    let o = forcenav(
        &[
            "export",
            "mjcf",
            &scenario,
            "--out",
            "turned.xml",
            "--set",
            "world.obstacles[1].members[2].rpy=[0.0, 0.0, 1.5707963267948966]",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let xml = std::fs::read_to_string(d.join("turned.xml")).unwrap();
    assert_eq!(
        attrs(&xml, "geom", "quat"),
        ["1 0 0 0", "1 0 0 0", "0.707106781187 0 0 0.707106781187"]
    );
    let o = forcenav(
        &[
            "export",
            "mjcf",
            &scenario,
            "--out",
            "thin.xml",
            "--robot-radius",
            "0.01",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("world.obstacles[1].members[0].half_extents"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("thin.xml").exists());
}

/// The second export's arguments.
fn o_args() -> Vec<&'static str> {
    vec![
        "export",
        "mjcf",
        "fig05-disk-pi",
        "--out",
        "fig05.xml",
        "--set",
        "world.stiffness=2e4",
        "--set",
        "sim.plant_substeps=5",
        "--robot-radius",
        "0.005",
    ]
}

#[test]
fn arms_and_too_thin_obstacles_are_refused_and_nothing_is_written() {
    let d = tmp("refused");
    let o = forcenav(
        &["export", "mjcf", "fig12-arm-disk-pi", "--out", "arm.xml"],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("cannot export"), "{e}");
    assert!(e.contains("robot.kind = \"arm\" is not supported"), "{e}");
    // The key is pointed at in the scenario's source.
    assert!(
        e.contains("kind = \"arm\"") && e.contains("not supported by the export"),
        "{e}"
    );
    assert!(!d.join("arm.xml").exists());

    let o = forcenav(
        &[
            "export",
            "mjcf",
            "fig05-disk-pi",
            "--out",
            "thin.xml",
            "--robot-radius",
            "0.02",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("world.obstacles[1].members[0].radius"),
        "{}",
        stderr(&o)
    );
    for r in ["0", "-0.001"] {
        let o = forcenav(
            &[
                "export",
                "mjcf",
                "fig05-disk-pi",
                "--out",
                "thin.xml",
                "--robot-radius",
                r,
            ],
            &d,
        );
        assert_eq!(o.status.code(), Some(2), "--robot-radius {r}");
    }
    assert!(!d.join("thin.xml").exists());
    let o = forcenav(&["export", "mjcf", "no-such", "--out", "x.xml"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
}
