//! Issue: the `forcenav` command line — list, show, run, exit codes, scenario errors.
use crate::common::{self, forcenav, stderr};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    common::tmp("cli", name)
}

#[test]
fn list_names_every_builtin() {
    let o = forcenav(&["list"], &tmp("list"));
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for n in ["fig05-disk-pi", "fig11-normal-hit", "trap-pi"] {
        assert!(s.contains(n), "{n} missing from `list`");
    }
}

#[test]
fn show_writes_every_default_and_applies_set() {
    let o = forcenav(
        &[
            "show",
            "fig05-disk-pi",
            "--set",
            "controller.k_d_contact=40",
        ],
        &tmp("show"),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    for key in [
        "k_d_contact = 40",
        "zeno_rate = 500",
        "f_on = 0",
        "model_mass = 1",
        "lost_timeout",
        "plant_substeps = 10",
    ] {
        assert!(s.contains(key), "`{key}` not in show output:\n{s}");
    }
}

#[test]
fn run_writes_the_three_files_and_exits_0_on_convergence() {
    let d = tmp("run");
    let o = forcenav(
        &["run", "fig11-normal-hit", "--out", "r", "--every", "10"],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let traj = std::fs::read_to_string(d.join("r/trajectory.csv")).unwrap();
    assert!(traj.starts_with("t,mode,x,y,vx,vy,fx,fy,f,f_true,penetration,phi,grad_x,grad_y,v_nc"));
    let ev = std::fs::read_to_string(d.join("r/events.csv")).unwrap();
    assert!(ev.starts_with("episode,t_hit,x_hit,y_hit,speed_hit,phi_hit,t_exit,x_exit,y_exit,speed_exit,phi_exit,neg_grad_dot_eta_exit,eta_exit_x,eta_exit_y,slide_sign,tie_break,exit_cause"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("r/summary.json")).unwrap()).unwrap();
    for k in [
        "scenario",
        "termination",
        "t_converged",
        "final_distance",
        "episodes",
        "mode_switches",
        "max_penetration",
        "max_force",
        "sim_time",
        "steps",
        "wall_time_s",
        "seed",
        "options",
    ] {
        assert!(s.get(k).is_some(), "summary.json lacks {k}");
    }
    assert_eq!(s["termination"], "converged");
    // --every 10 keeps every 10th row plus the switch rows.
    let n = traj.lines().count() - 1;
    let steps = s["steps"].as_u64().unwrap() as usize + 1;
    assert!(
        n >= steps / 10 && n <= steps / 10 + 6,
        "{n} rows for {steps} samples"
    );
    // A rerun replaces the directory forcenav wrote.
    let o = forcenav(
        &["run", "fig11-normal-hit", "--out", "r", "--every", "100"],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_run_that_does_not_converge_exits_1() {
    let d = tmp("lit");
    let o = forcenav(
        &[
            "run",
            "fig05-disk-pi",
            "--out",
            "r",
            "--every",
            "100",
            "--set",
            "controller.contact_recovery=none",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let s = std::fs::read_to_string(d.join("r/summary.json")).unwrap();
    assert!(s.contains("\"left_workspace\""));
}

/// Writes `body` as a scenario file, runs it, and checks exit 2, the message parts, and that
/// no run directory was written.
fn refused(name: &str, body: &str, expect: &[&str]) {
    let d = tmp(name);
    std::fs::write(d.join("bad.toml"), body).unwrap();
    let o = forcenav(&["run", "bad.toml", "--out", "out"], &d);
    assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
    let e = stderr(&o);
    for x in expect {
        assert!(e.contains(x), "{name}: `{x}` not in\n{e}");
    }
    assert!(
        !d.join("out").exists(),
        "{name}: a run directory was written"
    );
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 1, "{name}: stray files {left:?}");
}

const GOOD: &str = r#"name = "t"
start = [0.6, 0.25]
goal = [0.37, 0.6]
[world]
stiffness = 1e4
[[world.obstacles]]
kind = "disk"
center = [0.535, 0.36]
radius = 0.035
[sim]
horizon = 1.0
"#;

#[test]
fn unknown_key_is_refused_with_file_line_and_field() {
    refused(
        "unknown",
        &GOOD.replace("stiffness = 1e4", "stifness = 1e4"),
        &["bad.toml", "line 5", "stifness"],
    );
}

#[test]
fn wrong_type_is_refused() {
    refused(
        "type",
        &GOOD.replace("horizon = 1.0", "horizon = \"long\""),
        &["bad.toml", "line 11", "horizon"],
    );
}

#[test]
fn negative_stiffness_is_refused() {
    refused(
        "stiff",
        &GOOD.replace("stiffness = 1e4", "stiffness = -1e4"),
        &["bad.toml", "line 5", "world.stiffness", "positive"],
    );
}

#[test]
fn start_inside_an_obstacle_is_refused() {
    refused(
        "inside",
        &GOOD.replace("start = [0.6, 0.25]", "start = [0.535, 0.36]"),
        &["bad.toml", "line 2", "start", "inside"],
    );
}

#[test]
fn non_finite_number_is_refused() {
    refused(
        "nan",
        &GOOD.replace("radius = 0.035", "radius = nan"),
        &["bad.toml", "line 9", "radius", "finite"],
    );
}

#[test]
fn non_positive_horizon_is_refused() {
    refused(
        "horizon",
        &GOOD.replace("horizon = 1.0", "horizon = 0.0"),
        &["bad.toml", "line 11", "sim.horizon"],
    );
}

#[test]
fn syntax_error_is_refused() {
    refused(
        "syntax",
        &GOOD.replace("goal = [0.37, 0.6]", "goal = [0.37, 0.6"),
        &["bad.toml", "line"],
    );
}

#[test]
fn unknown_scenario_and_bad_set_exit_2() {
    let d = tmp("usage");
    let o = forcenav(&["run", "no-such-scenario"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no-such-scenario"));
    let o = forcenav(
        &[
            "run",
            "fig05-disk-pi",
            "--set",
            "controller.k_d_contact=-1",
            "--out",
            "x",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("controller.k_d_contact"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("x").exists());
    let o = forcenav(
        &["run", "fig05-disk-pi", "--set", "nonsense", "--out", "x"],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn unknown_key_suggests_the_right_one() {
    refused(
        "didyoumean",
        &GOOD.replace("stiffness = 1e4", "stifness = 1e4"),
        &["did you mean `stiffness`?"],
    );
}

#[test]
fn missing_required_field_is_refused() {
    refused(
        "missing",
        &GOOD.replace("goal = [0.37, 0.6]\n", ""),
        &["bad.toml", "missing field `goal`"],
    );
}

#[test]
fn goal_outside_the_workspace_is_refused() {
    refused(
        "outside",
        &GOOD.replace("goal = [0.37, 0.6]", "goal = [1.5, 0.0]"),
        &["bad.toml", "line 3", "goal", "outside the workspace"],
    );
}

#[test]
fn a_control_period_that_is_not_a_whole_number_of_plant_steps_is_refused() {
    refused(
        "period",
        &GOOD.replace("horizon = 1.0", "horizon = 1.0\nplant_rate = 2500.0"),
        &[
            "bad.toml",
            "sim.plant_rate",
            "not a whole number of plant steps",
        ],
    );
}

#[test]
fn absurd_sizes_are_refused_before_any_allocation() {
    refused(
        "huge",
        &GOOD.replace("horizon = 1.0", "horizon = 1e12"),
        &["bad.toml", "sim.horizon", "exceeds sim.max_steps"],
    );
    refused(
        "substeps",
        &GOOD.replace(
            "horizon = 1.0",
            "horizon = 1e5\nplant_substeps = 4000000000",
        ),
        &[
            "bad.toml",
            "sim.plant_substeps",
            "beyond any reasonable run",
        ],
    );
}

#[test]
fn a_non_positive_mass_is_refused() {
    refused(
        "mass",
        &GOOD.replace("[world]", "[robot]\nmass = 0.0\n[world]"),
        &["bad.toml", "robot.mass", "positive"],
    );
}

#[test]
fn an_error_in_the_second_obstacle_names_it_and_its_line() {
    let two = GOOD.replace(
        "[sim]",
        "[[world.obstacles]]\nkind = \"disk\"\ncenter = [0.1, 0.1]\nbogus_key = 1\nradius = 0.01\n[sim]",
    );
    refused(
        "obstacle1",
        &two,
        &["bad.toml", "world.obstacles[1]", "bogus_key", "line 13"],
    );
    let member = GOOD.replace(
        "[sim]",
        "[[world.obstacles]]\nkind = \"group\"\nblend = 0.01\nmembers = [\n  { kind = \"disk\", center = [0.1, 0.1], radius = 0.01 },\n  { kind = \"disk\", center = [0.2, 0.1], radius = 0.01 },\n  { kind = \"capsule\", a = [0.1, 0.2], b = [0.2, 0.2], radius = \"x\" },\n]\n[sim]",
    );
    refused(
        "member2",
        &member,
        &[
            "bad.toml",
            "world.obstacles[1].members[2].radius",
            "line 16",
        ],
    );
}

#[test]
fn a_relative_urdf_is_read_next_to_the_scenario_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let d = tmp("urdf-rel");
    let sc = d.join("scenarios");
    std::fs::create_dir_all(&sc).unwrap();
    std::fs::copy(root.join("robots/paper-3r.urdf"), sc.join("paper-3r.urdf")).unwrap();
    let text = std::fs::read_to_string(root.join("scenarios/paper/fig17-arm-error-50.toml"))
        .unwrap()
        .replace("builtin = \"paper-3r\"", "urdf = \"paper-3r.urdf\"");
    assert!(text.contains("urdf = \"paper-3r.urdf\""));
    std::fs::write(sc.join("scenario.toml"), &text).unwrap();
    let elsewhere = d.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    // An absolute scenario path, run from a directory without the URDF.
    let abs = sc.join("scenario.toml");
    let o = forcenav(&["validate", abs.to_str().unwrap()], &elsewhere);
    assert!(o.status.success(), "{}", stderr(&o));
    // A relative scenario path from its parent directory.
    let o = forcenav(&["validate", "scenarios/scenario.toml"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    // An absolute URDF path is used as is.
    let urdf = sc.join("paper-3r.urdf");
    std::fs::write(
        elsewhere.join("abs.toml"),
        text.replace(
            "urdf = \"paper-3r.urdf\"",
            &format!("urdf = {:?}", urdf.to_str().unwrap()),
        ),
    )
    .unwrap();
    let o = forcenav(&["validate", "abs.toml"], &elsewhere);
    assert!(o.status.success(), "{}", stderr(&o));
    // A relative URDF that is not next to the scenario is refused.
    std::fs::write(elsewhere.join("missing.toml"), &text).unwrap();
    let o = forcenav(&["validate", "elsewhere/missing.toml"], &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("robot.arm.urdf"), "{}", stderr(&o));
}

#[test]
fn show_writes_long_floats_in_exponent_form() {
    let o = forcenav(&["show", "fig05-disk-pi"], &tmp("show-floats"));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    for key in [
        "tie_tol = 1e-9\n",
        "max_plant_steps = 1e10\n",
        "control_rate = 1000.0\n",
        "k_d_free = 10.0\n",
    ] {
        assert!(s.contains(key), "`{key}` not in show output:\n{s}");
    }
    assert!(!s.contains("0.000000001"), "{s}");
}

#[test]
fn plot_and_animate_on_a_directory_without_a_run_say_so() {
    // What went wrong: `forcenav plot DIR` on a directory holding no run said
    // "DIR/summary.json: No such file or directory (os error 2)".
    let d = tmp("notarun");
    std::fs::create_dir_all(d.join("empty")).unwrap();
    for cmd in ["plot", "animate"] {
        let o = forcenav(&[cmd, "empty"], &d);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("empty is not a run directory (no summary.json)"),
            "{cmd}: {e}"
        );
        assert!(!e.contains("os error"), "{cmd}: {e}");
        let o = forcenav(&[cmd, "missing"], &d);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {}", stderr(&o));
        assert!(
            stderr(&o)
                .contains("missing is not a run directory (no summary.json): no such directory"),
            "{cmd}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn plot_and_animate_draw_a_run_in_space_in_space() {
    // A run in space is read in its dimension: `plot` draws its four-panel path, `animate`
    // writes the 3-D viewer, not the planar page of its x–y projection.
    let d = tmp("space");
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/space/fig05-3d.toml");
    let o = forcenav(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            "run",
            "--every",
            "20",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = forcenav(&["plot", "run"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let svg = std::fs::read_to_string(d.join("run/figures/path3d.svg")).unwrap();
    assert!(
        svg.contains("front view (x–z, from −y)"),
        "not the figure in space"
    );
    assert!(d.join("run/figures/force.png").is_file());
    let o = forcenav(&["animate", "run"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let html = std::fs::read_to_string(d.join("run/animation.html")).unwrap();
    assert!(html.contains("data-dim=\"3\"") && html.contains("forcenav-view3d/1"));
}

#[test]
fn a_control_rate_too_slow_for_the_gains_fails_check_and_is_warned() {
    // What went wrong: at sim.control_rate = 10 fig05 ended `left_workspace` at 2.6 s while
    // `forcenav check` said "all conditions hold": the loops were only checked in continuous
    // time. The sampled sliding loop has ρ = |1 − K_D T| = 2 there.
    let d = tmp("slowrate");
    let set = ["--set", "sim.control_rate=10"];
    let o = forcenav(&[&["check", "fig05-disk-pi"][..], &set].concat(), &d);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(
        out.contains("FAIL sampled sliding loop (10): ρ = |1 − K_D T| = 2"),
        "{out}"
    );
    assert!(
        out.lines()
            .last()
            .unwrap()
            .starts_with("1 condition(s) FAIL: sampled sliding loop (10)"),
        "{out}"
    );
    let o = forcenav(&["check", "fig05-disk-pi"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Honest headline: fig05 warns that K_F f_d is below v_d²/ρ on the Π's 1 cm ends and that
    // its predicted impact (12.6 N, no speed limit under paper-robust) exceeds the 10 N limit,
    // and the last line says so instead of a bare "all conditions hold".
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let last = out.lines().last().unwrap();
    assert!(out.contains("  warn K_F·f_d"), "{out}");
    assert!(out.contains("  warn predicted impact peak"), "{out}");
    assert!(
        last.starts_with("every condition holds")
            && last.ends_with("2 warnings above (they do not fail the check)"),
        "{last}"
    );
    // validate: a warning, an error with --strict.
    let file = d.join("slow.toml");
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper/fig05-disk-pi.toml"
    ))
    .unwrap()
    .replace("control_rate = 1000.0", "control_rate = 10.0");
    std::fs::write(&file, src).unwrap();
    let o = forcenav(&["validate", "slow.toml"], &d);
    assert_eq!(o.status.code(), Some(0));
    assert!(
        stderr(&o).contains("warning: sampled sliding loop"),
        "{}",
        stderr(&o)
    );
    let o = forcenav(&["validate", "--strict", "slow.toml"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("invalid (--strict: a sampled loop is unstable at the control rate)"),
        "{}",
        stderr(&o)
    );
    // run: the warning comes before the run's own lines.
    let o = forcenav(
        &[&["run", "fig05-disk-pi", "--out", "r"][..], &set].concat(),
        &d,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).starts_with("warning: sampled sliding loop"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn run_stability_headline_is_true_of_what_it_asserts() {
    // What went wrong: `forcenav run --set controller.k_f=0.01` printed "Theorem 4 conditions
    // hold: … P NOT positive definite", and at sim.control_rate = 10 "Theorem 4 conditions
    // hold" for a run that left the workspace: the headline counted only the two Lyapunov
    // sequences. It now counts P (21) and the sampled loops too, and names what fails.
    let d = tmp("headline");
    let verdict = |set: &[&str]| -> String {
        let out = d.join(format!("r{}", set.len()));
        let o = forcenav(
            &[
                &["run", "fig05-disk-pi", "--every", "1000000000", "--out"][..],
                &[out.to_str().unwrap()],
                set,
            ]
            .concat(),
            &d,
        );
        let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
        all.lines()
            .find(|l| l.starts_with("Theorem 4"))
            .unwrap_or_else(|| panic!("no verdict line in {all}"))
            .to_string()
    };
    let v = verdict(&[]);
    assert!(
        v.starts_with("Theorem 4 conditions hold: V_nc decreased at 3/3 free entries, V_c at 2/2 contact entries, P (21) positive definite, the sampled loops stable"),
        "{v}"
    );
    assert!(
        v.contains("(informational: the speed test is simplified)"),
        "{v}"
    );
    let v = verdict(&["--set", "controller.k_f=0.01"]);
    assert!(
        v.starts_with("Theorem 4 conditions do NOT hold: P (21) is not positive definite"),
        "{v}"
    );
    let v = verdict(&["--set", "sim.control_rate=10"]);
    assert!(
        v.starts_with("Theorem 4 conditions do NOT hold: sampled sliding loop (10)"),
        "{v}"
    );
}
