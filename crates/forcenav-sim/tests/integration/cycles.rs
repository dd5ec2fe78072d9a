//! Issue 13, item 2: no silent livelock. Traps whose opening faces away from the goal (a U
//! and a room with a door, start inside) and an enclosed goal, built in code; the new
//! defaults (`controller.preset = "default"`: adaptive slide speed, re-acquisition at the last
//! contact, cycle detection across episodes) against the `paper-robust` preset, which loses
//! the surface at the trap's convex ends and is pulled back to the same hit points until the
//! horizon (the bug the issue reports).

use forcenav_sim::record::EpisodeEnd;
use forcenav_sim::scenario::{apply_overrides, Spec};
use forcenav_sim::{run, Model, Outcome, Termination};

/// A U of 1 cm capsules opening toward −x, the start inside it, the goal behind its base.
const U_TRAP: &str = r#"
name = "u-trap"
start = [0.0, 0.0]
goal = [0.5, 0.02]
[world]
stiffness = 1e4
workspace = { radius = 1.0 }
[[world.obstacles]]
kind = "group"
blend = 0.01
members = [
  { kind = "capsule", a = [0.1, -0.1], b = [0.1, 0.1], radius = 0.01 },
  { kind = "capsule", a = [-0.15, 0.1], b = [0.1, 0.1], radius = 0.01 },
  { kind = "capsule", a = [-0.15, -0.1], b = [0.1, -0.1], radius = 0.01 },
]
[field]
kind = "quadratic"
[sim]
horizon = 300.0
"#;

/// A 0.3 m square room with a 0.1 m door in the wall facing away from the goal.
const ROOM: &str = r#"
name = "room-with-door"
start = [0.0, 0.0]
goal = [0.5, 0.05]
[world]
stiffness = 1e4
workspace = { radius = 1.0 }
[[world.obstacles]]
kind = "group"
blend = 0.01
members = [
  { kind = "capsule", a = [0.15, -0.15], b = [0.15, 0.15], radius = 0.01 },
  { kind = "capsule", a = [-0.15, 0.15], b = [0.15, 0.15], radius = 0.01 },
  { kind = "capsule", a = [0.15, -0.15], b = [-0.15, -0.15], radius = 0.01 },
  { kind = "capsule", a = [-0.15, 0.15], b = [-0.15, 0.05], radius = 0.01 },
  { kind = "capsule", a = [-0.15, -0.15], b = [-0.15, -0.05], radius = 0.01 },
]
[field]
kind = "quadratic"
[sim]
horizon = 300.0
"#;

/// The goal inside a closed square, the start outside.
const ENCLOSED: &str = r#"
name = "enclosed-goal"
start = [-0.4, 0.03]
goal = [0.0, 0.0]
[world]
stiffness = 1e4
workspace = { radius = 1.0 }
[[world.obstacles]]
kind = "group"
blend = 0.01
members = [
  { kind = "capsule", a = [0.1, -0.1], b = [0.1, 0.1], radius = 0.01 },
  { kind = "capsule", a = [-0.1, 0.1], b = [0.1, 0.1], radius = 0.01 },
  { kind = "capsule", a = [0.1, -0.1], b = [-0.1, -0.1], radius = 0.01 },
  { kind = "capsule", a = [-0.1, 0.1], b = [-0.1, -0.1], radius = 0.01 },
]
[field]
kind = "quadratic"
[sim]
horizon = 300.0
"#;

fn model(src: &str, set: &[&str]) -> Model {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let spec: Spec = apply_overrides(src, &set).unwrap();
    spec.compile().unwrap()
}

fn go(src: &str, set: &[&str]) -> Outcome {
    run(&model(src, set), &mut ())
}

fn causes(out: &Outcome) -> Vec<EpisodeEnd> {
    out.state.log.events.iter().map(|e| e.exit_cause).collect()
}

#[test]
fn u_trap_converges_with_the_defaults_in_one_episode() {
    // Measured: one episode, exit by the guard on the base's outside at t ≈ 29 s, converged
    // at 70.4 s (the paper-robust preset: 33 episodes and `horizon`, below).
    let out = go(U_TRAP, &[]);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    assert!(
        causes(&out).iter().all(|c| c.is_guard()),
        "{:?}",
        causes(&out)
    );
}

#[test]
fn u_trap_livelocks_to_the_horizon_under_the_paper_robust_preset() {
    // What went wrong (issue 13): the slide flies off the arm's 1 cm end cap, contact_lost,
    // and the free law pulls the robot back to the same hit points: a periodic orbit that
    // ran to the horizon. This pins that the new defaults are what fixes it.
    let out = go(U_TRAP, &["controller.preset=\"paper-robust\""]);
    assert_eq!(out.termination, Termination::Horizon, "{}", out.detail);
    assert!(out.state.log.events.len() > 20);
}

#[test]
fn room_with_door_converges_with_the_defaults() {
    // Measured: one episode (round the room's inside, out of the door, round the outside),
    // converged at 86.3 s; the paper-robust preset: 17 contact_lost episodes, `horizon`.
    let out = go(ROOM, &[]);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    assert!(
        causes(&out).iter().all(|c| c.is_guard()),
        "{:?}",
        causes(&out)
    );
}

#[test]
fn enclosed_goal_ends_unreachable_with_the_defaults() {
    let out = go(ENCLOSED, &[]);
    assert_eq!(out.termination, Termination::Unreachable, "{}", out.detail);
    // In finite time: one circuit of the square (0.88 m of sliding) at about 86 s.
    let t_end = out.state.log.events[0].t_hit + 120.0;
    assert!(out.state.time(&model(ENCLOSED, &[])) < t_end);
}

#[test]
fn cycle_detection_alone_flips_the_slide_and_breaks_the_u_trap_orbit() {
    // paper-robust still loses contact at the convex ends; the memory of hit points alone
    // sees the orbit return to a hit point with no decrease of φ and slides the other way
    // there: measured 7 episodes, converged at 96.6 s.
    let out = go(
        U_TRAP,
        &[
            "controller.preset=\"paper-robust\"",
            "controller.cycles=\"flip\"",
        ],
    );
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    let ev = &out.state.log.events;
    // The flip: episode 6 started at episode 3's hit point with the opposite sign.
    assert!((ev[5].x_hit - ev[2].x_hit).norm() < 5e-3);
    assert_eq!(ev[5].slide_sign, -ev[2].slide_sign);
}

#[test]
fn a_cycle_that_flipping_does_not_break_ends_cycling_not_horizon() {
    // paper-robust in the room with cycle detection only: both slide directions from the
    // inner wall's hit point come back to it (contact is lost at the door's jambs each way),
    // so the run ends `cycling` — named, and long before the horizon (measured 150.7 s).
    let out = go(
        ROOM,
        &[
            "controller.preset=\"paper-robust\"",
            "controller.cycles=\"flip\"",
        ],
    );
    assert_eq!(out.termination, Termination::Cycling, "{}", out.detail);
    assert!(out.detail.contains("cycling at t ="), "{}", out.detail);
    assert_eq!(
        out.state.log.events.last().unwrap().exit_cause,
        EpisodeEnd::Run(Termination::Cycling)
    );
}
