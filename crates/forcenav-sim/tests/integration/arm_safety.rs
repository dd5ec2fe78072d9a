//! Issue 16: the arm in worlds nobody designed — actuator limits and the `unsafe` end, the
//! null-space term at the control rate, every end named (`stalled`), and the arm's
//! validation. Worlds are fig12's arm, start pose and gains in perturbed worlds (the family
//! of examples/arm-worlds/perturb_fig12.py).
use crate::common;

use forcenav_control::arm::{paper_3r, paper_3r_start};
use forcenav_control::math::{vec2, Vec2};
use forcenav_sim::record::Termination;
use forcenav_sim::run::{step, RobotSim, State};
use forcenav_sim::scenario::{apply_overrides, builtin, Spec};
use forcenav_sim::{run, Model};

/// fig12's file with its obstacles replaced by `obstacles` (TOML `[[world.obstacles]]`
/// tables) and its goal by `goal`.
fn fig12_with(goal: [f64; 2], obstacles: &str) -> String {
    let src = builtin("fig12-arm-disk-pi").unwrap();
    let (head, rest) = src.split_once("[[world.obstacles]]").unwrap();
    let tail = &rest[rest.find("[field]").unwrap()..];
    let head = head.replace(
        "goal = [0.375, 0.6]",
        &format!("goal = [{}, {}]", goal[0], goal[1]),
    );
    format!("{head}{obstacles}\n{tail}")
}

fn compile(src: &str, set: &[&str]) -> Result<Model, forcenav_sim::scenario::ScenarioError> {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    apply_overrides(src, &set)?.compile()
}

fn spec_error(src: &str, set: &[&str]) -> (String, String) {
    match compile(src, set) {
        Ok(_) => panic!("compiled"),
        Err(e) => match e {
            forcenav_sim::scenario::ScenarioError::Invalid { field, message } => (field, message),
            other => panic!("not a field error: {other}"),
        },
    }
}

/// The issue-16 arm options on top of the file's paper-robust preset.
const NEW_ARM: [&str; 3] = [
    "robot.arm.null_space=\"bounded\"",
    "robot.arm.limits=true",
    "sim.stall_time=10.0",
];

/// w09 of perturb_fig12.py (seed 16): a goal near the base and a disk that link 2 sweeps onto.
const W09: &str = r#"
[[world.obstacles]]
kind = "disk"
center = [0.5238, 0.3231]
radius = 0.0366

[[world.obstacles]]
kind = "disk"
center = [0.3300, 0.2100]
radius = 0.0339
"#;

#[test]
fn a_link_contact_whip_ends_unsafe_instead_of_converged() {
    // What went wrong: link 2 swept onto a disk the tip never touched; the joint-velocity
    // loop (K_vj = 100) pushed it on, joint 3 was whipped to ~10 rad/s, link 2 went 12.7 mm
    // into the disk — and the run still reported `converged` (issue 16, "whip").
    let src = fig12_with([0.1284, 0.0445], W09);
    let m = compile(&src, &[]).unwrap();
    let out = run(&m, &mut ());
    let a = out.state.controller.arm().unwrap();
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    let peak_rate = a.safety.peak_rate[..3].iter().copied().fold(0.0, f64::max);
    assert!(peak_rate > 3.0, "peak joint rate {peak_rate} rad/s");
    assert!(a.safety.max_link_penetration > 5e-3);
    // The safety record says so even with the limits off (paper-robust): the limits broken.
    assert!(!a.limits.enforced);
    assert!(
        a.safety.broken.contains(&"joint_rate"),
        "{:?}",
        a.safety.broken
    );
    assert!(a.safety.broken.contains(&"link_penetration"));

    // With the limits on, the run ends `unsafe` at the first broken limit, never `converged`.
    let m = compile(&src, &NEW_ARM).unwrap();
    let out = run(&m, &mut ());
    assert_eq!(out.termination, Termination::Unsafe, "{}", out.detail);
    assert!(out.detail.contains("rate limit 3 rad/s"), "{}", out.detail);
    let a = out.state.controller.arm().unwrap();
    assert_eq!(a.safety.broken, vec!["joint_rate"]);
    // Ended within the control period that broke it: the rate just above 3 rad/s.
    let peak_rate = a.safety.peak_rate[..3].iter().copied().fold(0.0, f64::max);
    assert!(peak_rate > 3.0 && peak_rate < 3.1, "{peak_rate}");
    assert!(a.safety.max_link_penetration < 5e-3);
}

#[test]
fn torques_are_saturated_at_the_actuator_limit() {
    // A 0.5 N·m limit on every joint: below what fig12's disk approach asks for (1.6 N·m).
    let m = compile(
        builtin("fig12-arm-disk-pi").unwrap(),
        &[
            "robot.arm.limits=true",
            "robot.arm.torque_limit=[0.5]",
            "sim.horizon=5.0",
        ],
    )
    .unwrap();
    let mut rows = Vec::new();
    let out = run(&m, &mut rows);
    let a = out.state.controller.arm().unwrap();
    assert!(a.safety.peak_torque[0] > 0.5, "{:?}", a.safety.peak_torque);
    assert!(a.safety.saturated_periods > 0);
    // The logged (applied) torques never exceed it.
    for r in &rows {
        let j = r.joints.unwrap();
        assert!(j.tau[..3].iter().all(|t| t.abs() <= 0.5), "{:?}", j.tau);
    }
}

/// The null vector of the paper arm's tip Jacobian at `q` and the velocity it gives the point
/// `s` along link `link`.
fn null_motion(q: &[f64], link: usize, s: f64) -> (Vec2, Vec2) {
    let model = paper_3r();
    let mut j = nalgebra::DMatrix::zeros(2, 3);
    model.tip_jacobian_into(q, &mut j);
    let (r0, r1) = (j.row(0), j.row(1));
    let n = [
        r0[1] * r1[2] - r0[2] * r1[1],
        r0[2] * r1[0] - r0[0] * r1[2],
        r0[0] * r1[1] - r0[1] * r1[0],
    ];
    let mut jc = nalgebra::DMatrix::zeros(2, 3);
    model.point_jacobian_into(q, link, s, &mut jc);
    let v = vec2(
        jc[(0, 0)] * n[0] + jc[(0, 1)] * n[1] + jc[(0, 2)] * n[2],
        jc[(1, 0)] * n[0] + jc[(1, 1)] * n[1] + jc[(1, 2)] * n[2],
    );
    (model.point_on_link(q, link, s), v)
}

/// Runs `m` with a touched point `d` metres from link 2's control point at s = 0.15 m along
/// its null-space motion, for at most `steps` control periods; (termination, peak joint rate).
fn with_touched_point(m: &Model, d: f64, steps: u64) -> (Option<Termination>, f64) {
    let mut state = State::new(m);
    let (x, v) = null_motion(&paper_3r_start(), 1, 0.15);
    if let RobotSim::Arm(a) = &mut state.controller {
        assert!(a
            .controller
            .robot_mut()
            .touched_mut()
            .insert(x + v.normalize() * d));
    }
    let mut end = None;
    for _ in 0..steps {
        if let Some(t) = step(m, &mut state, &mut ()) {
            end = Some(t);
            break;
        }
    }
    let a = state.controller.arm().unwrap();
    (
        end,
        a.safety.peak_rate[..3].iter().copied().fold(0.0, f64::max),
    )
}

#[test]
fn log_null_space_blows_up_where_a_control_point_meets_a_touched_point() {
    // What went wrong: a link control point came within a few mm of a point the tip had
    // touched; the log-form push ∂ln β/∂θ, whose curvature grows as 2/r², oscillated at the
    // 1 kHz control rate with a period of a few ms and grew until the run diverged
    // (K_o·L·T > 2, paper-notes §2.16c). Here a touched point 4 mm from a link-2 control
    // point at the start kicks the arm to 26 rad/s with the log form.
    let src = fig12_with(
        [0.375, 0.6],
        "[[world.obstacles]]\nkind = \"disk\"\ncenter = [-0.6, -0.6]\nradius = 0.02\n",
    );
    let log = compile(&src, &["robot.arm.null_space=\"log\"", "sim.horizon=5.0"]).unwrap();
    let (_, rate) = with_touched_point(&log, 0.004, 5000);
    println!("log form: peak joint rate {rate:.3} rad/s");
    // Measured: 26 rad/s within 5 s (fig12 itself peaks at 1.0 rad/s).
    assert!(rate > 10.0, "peak joint rate {rate} rad/s");
    // The bounded form's gain (K_o·s·L̂·T ≤ 1) with the drives' rate limit (θ̇_d within
    // 1.5 rad/s): measured 23.5 rad/s with the gain bound alone — the gradient 4 mm from a
    // touched point is large even where the step is stable, so the rate limit is what bounds
    // the motion.
    let bounded = compile(
        &src,
        &[
            "robot.arm.null_space=\"bounded\"",
            "robot.arm.limits=true",
            "sim.horizon=5.0",
        ],
    )
    .unwrap();
    let (end, rate) = with_touched_point(&bounded, 0.004, 5000);
    // The 5 s ran out without an end; the rates stayed those of an ordinary approach.
    println!("bounded form: peak joint rate {rate:.3} rad/s");
    assert_eq!(end, None);
    assert!(rate < 3.0, "peak joint rate {rate} rad/s");
}

/// w13 of perturb_fig12.py (seed 16): a capsule that link 2 comes to lie on, 0.35 mm deep.
const W13: &str = r#"
[[world.obstacles]]
kind = "disk"
center = [0.5843, 0.3444]
radius = 0.0375

[[world.obstacles]]
kind = "group"
blend = 0.01
members = [
  { kind = "capsule", a = [0.32, 0.55], b = [0.44, 0.55], radius = 0.01 },
  { kind = "capsule", a = [0.32, 0.66], b = [0.44, 0.66], radius = 0.01 },
  { kind = "capsule", a = [0.44, 0.55], b = [0.44, 0.66], radius = 0.01 },
]

[[world.obstacles]]
kind = "disk"
center = [0.2398, 0.4795]
radius = 0.0317

[[world.obstacles]]
kind = "capsule"
a = [0.3566, 0.3774]
b = [0.2880, 0.4253]
radius = 0.01
"#;

#[test]
fn a_silent_link_deadlock_ends_stalled_naming_the_link() {
    // What went wrong: link 2 came to rest on a capsule the tip never touched, the tip
    // 0.15 m short of the goal, and the run sat there for 80 s until the horizon (issue 16,
    // "silent link deadlock").
    let src = fig12_with([0.375, 0.6], W13);
    let m = compile(&src, &["sim.horizon=40.0"]).unwrap();
    assert_eq!(run(&m, &mut ()).termination, Termination::Horizon);
    let m = compile(&src, &["sim.stall_time=10.0", "sim.horizon=40.0"]).unwrap();
    let out = run(&m, &mut ());
    assert_eq!(out.termination, Termination::Stalled, "{}", out.detail);
    assert!(
        out.detail.contains("link 2 lies on world.obstacles[3]"),
        "{}",
        out.detail
    );
    assert!((out.state.x - m.goal).norm() > 0.1);
    // At rest for the stated time before it ends.
    let t_end = out.state.time(&m);
    assert!(t_end > 10.0 && t_end < 40.0, "{t_end}");
}

#[test]
fn a_goal_beyond_reach_is_refused_with_the_reach() {
    let (field, msg) = spec_error(builtin("fig12-arm-disk-pi").unwrap(), &["goal=[0.85, 0.0]"]);
    assert_eq!(field, "goal");
    assert!(msg.contains("beyond its reach 0.8000 m"), "{msg}");
}

#[test]
fn an_obstacle_over_the_base_or_a_link_at_the_start_is_refused() {
    let fig12 = builtin("fig12-arm-disk-pi").unwrap();
    let (field, msg) = spec_error(fig12, &["world.obstacles[0].center=[0.0, 0.0]"]);
    assert_eq!(field, "world.obstacles[0]");
    assert!(msg.contains("covers the arm's base"), "{msg}");
    // A disk 33 mm into link 2 (issue 16: the arm was thrown at 30 rad/s).
    let q = paper_3r_start();
    let arm = paper_3r();
    let p = arm.point_on_link(&q, 1, 0.15);
    let e = (arm.point_on_link(&q, 1, 0.3) - arm.point_on_link(&q, 1, 0.0)).normalize();
    let c = p + forcenav_control::math::rot90(e) * (0.035 + 0.01 - 0.033);
    let c = format!("world.obstacles[0].center=[{}, {}]", c.x, c.y);
    let (field, msg) = spec_error(fig12, &[&c]);
    assert_eq!(field, "world.obstacles[0]");
    assert!(
        msg.contains("overlaps link 2 of the arm at the start by 33.0 mm"),
        "{msg}"
    );
}

#[test]
fn a_goal_where_the_tip_cannot_be_placed_is_refused() {
    // The tip's capsule end (radius 1 cm) cannot sit 7 mm from the Π.
    let fig12 = builtin("fig12-arm-disk-pi").unwrap();
    let (field, msg) = spec_error(fig12, &["goal=[0.375, 0.533]"]);
    assert_eq!(field, "goal");
    assert!(
        msg.contains("no configuration of the arm places its tip"),
        "{msg}"
    );
    // The enclosed goal: the Π closed into a box, no configuration reaches inside.
    let boxed = r#"
[[world.obstacles]]
kind = "group"
blend = 0.01
members = [
  { kind = "capsule", a = [0.32, 0.55], b = [0.44, 0.55], radius = 0.01 },
  { kind = "capsule", a = [0.32, 0.66], b = [0.44, 0.66], radius = 0.01 },
  { kind = "capsule", a = [0.44, 0.55], b = [0.44, 0.66], radius = 0.01 },
  { kind = "capsule", a = [0.32, 0.55], b = [0.32, 0.66], radius = 0.01 },
]
"#;
    let (field, msg) = spec_error(&fig12_with([0.375, 0.6], boxed), &[]);
    assert_eq!(field, "goal");
    assert!(msg.contains("no configuration"), "{msg}");
    // The open Π is accepted.
    let open = boxed.replace(
        "  { kind = \"capsule\", a = [0.32, 0.55], b = [0.32, 0.66], radius = 0.01 },\n",
        "",
    );
    compile(&fig12_with([0.375, 0.6], &open), &[]).unwrap();
}

#[test]
fn fig12_keeps_two_guard_episodes_under_the_new_arm_options() {
    let m = common::model("fig12-arm-disk-pi", &NEW_ARM);
    let out = run(&m, &mut ());
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    let exits: Vec<_> = out
        .state
        .log
        .events
        .iter()
        .map(|e| e.exit_cause.as_str())
        .collect();
    assert_eq!(exits, ["guard", "guard"]);
    let a = out.state.controller.arm().unwrap();
    assert!(a.safety.broken.is_empty(), "{:?}", a.safety.broken);
    let _ = Spec::from_toml; // the spec type is part of the API these worlds go through
}

/// w28 of perturb_fig12.py (seed 16), a link-first world: fig12's Π, a disk beside link 1
/// and the disk moved.
const W28: &str = r#"
[[world.obstacles]]
kind = "group"
blend = 0.01
members = [
  { kind = "capsule", a = [0.3200, 0.5500], b = [0.4400, 0.5500], radius = 0.01 },
  { kind = "capsule", a = [0.3200, 0.6600], b = [0.4400, 0.6600], radius = 0.01 },
  { kind = "capsule", a = [0.4400, 0.5500], b = [0.4400, 0.6600], radius = 0.01 },
]

[[world.obstacles]]
kind = "disk"
center = [0.0564, 0.3359]
radius = 0.0153

[[world.obstacles]]
kind = "disk"
center = [0.4925, 0.3851]
radius = 0.0473
"#;

#[test]
fn a_link_held_arm_that_chatters_ends_stalled_not_at_the_horizon() {
    // What went wrong: under the new defaults (tip sensing) the arm of w28 came to rest at
    // t ≈ 22 s with link 1 on the disk beside it and links 2–3 on the Π, 0.11 m short of the
    // goal, its tip fixed to 10 µm — but its joints chattered (tip speed 1e-4–3e-3 m/s), and
    // the stall test, which asked every sample to be slower than stall_speed = 1 mm/s, never
    // fired: the run ended at the horizon (100 s). An arm's stall test now asks that the tip
    // stay within stall_speed · stall_time (1 cm) of where it was at the last progress.
    // The deadlock is the stall test's subject: detours off and tip sensing, as the defaults
    // were then (with them, the arm leaves this deadlock: checked at the end).
    let m = compile(
        &fig12_with([0.375, 0.6], W28),
        &[
            "controller.preset=\"default\"",
            "robot.arm.detour=\"off\"",
            "robot.arm.sensing=\"tip\"",
        ],
    )
    .unwrap();
    let out = run(&m, &mut ());
    let t_end = out.state.time(&m);
    println!("w28: {:?} at {t_end} s: {}", out.termination, out.detail);
    assert_eq!(out.termination, Termination::Stalled, "{}", out.detail);
    assert!(
        out.detail.contains("the tip within 0.01 m of where it was"),
        "{}",
        out.detail
    );
    // Named well before the horizon (measured: 33 s), short of the goal.
    assert!(t_end < 60.0, "{t_end}");
    assert!((out.state.x - m.goal).norm() > 0.05);
    // The full defaults (tip + torque sensing, joint-space detours) get out and converge.
    let m = compile(
        &fig12_with([0.375, 0.6], W28),
        &["controller.preset=\"default\""],
    )
    .unwrap();
    let out = run(&m, &mut ());
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
}
