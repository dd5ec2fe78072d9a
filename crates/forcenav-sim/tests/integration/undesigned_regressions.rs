//! Issue 13: the default controller (`controller.preset = "default"`) on the generated worlds
//! where it failed before session 20's fixes, one test per failure. The worlds are the files
//! `forcenav world random --seed 1 --index I` wrote (worlds 16, 308 and 545 of
//! `examples/sweeps/random-worlds-default.toml`), kept under `tests/undesigned/` so that a
//! later change of the generator does not change them; each is run exactly as the sweep runs
//! it (`--set controller.preset=default`, the file's `sim.horizon = 300`).

use forcenav_sim::record::EpisodeEnd;
use forcenav_sim::scenario::{apply_overrides, Spec};
use forcenav_sim::{run, Model, Outcome, Termination};

const ROOM_308: &str = include_str!("../undesigned/world-0308-room.toml");
const CLUTTER_545: &str = include_str!("../undesigned/world-0545-clutter.toml");
const CLUTTER_16: &str = include_str!("../undesigned/world-0016-clutter.toml");

fn model(src: &str, set: &[&str]) -> Model {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let spec: Spec = apply_overrides(src, &set).unwrap();
    spec.compile().unwrap()
}

fn go(src: &str, set: &[&str]) -> Outcome {
    run(&model(src, set), &mut ())
}

fn default(src: &str) -> Outcome {
    go(src, &["controller.preset=\"default\""])
}

fn causes(out: &Outcome) -> Vec<EpisodeEnd> {
    out.state.log.events.iter().map(|e| e.exit_cause).collect()
}

fn assert_converged_by_guard(out: &Outcome) {
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    assert!(
        causes(out).iter().all(|c| c.is_guard()),
        "{:?}",
        causes(out)
    );
}

#[test]
fn slow_rehit_in_a_room_no_longer_runs_into_the_horizon() {
    // What went wrong: the first episode left by the guard in the room's inner corner (the
    // exit guard held on the second wall while −∇φ pointed into the first), the robot
    // re-touched 60 ms later at 18 mm/s, and the episode's slide speed, half of that, was
    // 9 mm/s for the whole circuit of the room and out of its door: 254 s of sliding, the
    // run was 5.8e-4 m from the goal at the 300 s horizon (`horizon`). Now the nominal slide
    // speed has a floor (slide_nominal_min, 20 mm/s) and the guard remembers the normal felt
    // before a concave turn (cycle_corner_memory): measured one episode, converged at 75.5 s.
    let out = default(ROOM_308);
    assert_converged_by_guard(&out);
    // The inner corner no longer ends the episode: one circuit, one exit, out of the door.
    assert_eq!(out.state.log.events.len(), 1, "{}", out.detail);
    // Half the horizon: the old 9 mm/s circuit alone took 254 s.
    assert!(out.summary_t_converged() < 150.0, "{}", out.detail);
}

#[test]
fn slow_hit_near_the_goal_no_longer_runs_into_the_horizon() {
    // What went wrong: the third hit came at 15 mm/s, 74 mm from the goal, on the far side
    // of a cluster of overlapping boxes and capsules from it; the slide (7.6 mm/s, fixed for
    // the episode) went round the whole cluster and had not got back to the goal's side at
    // 300 s (`horizon`, 0.19 m from the goal). With the floor on the nominal slide speed it
    // goes round at up to 20 mm/s: measured converged at 183.2 s, every exit by the guard.
    let out = default(CLUTTER_545);
    assert_converged_by_guard(&out);
    let ev = &out.state.log.events;
    // The slow hit is still the third, and its episode is still the long one round the
    // cluster: the fix is the speed, not a different route.
    assert_eq!(ev.len(), 3, "{}", out.detail);
    assert!(ev[2].speed_hit < 0.02, "{:?}", ev[2]);
    assert!(out.summary_t_converged() < 250.0, "{}", out.detail);
}

#[test]
fn crevice_between_overlapping_obstacles_no_longer_ends_cycling() {
    // What went wrong: sliding down a capsule into the crevice where a rounded box meets it
    // at a grazing angle, the robot left by the guard each time the sensed normal turned onto
    // the box (−∇φ points away from the box) although −∇φ pointed into the capsule it had
    // just left: the free law pushed it straight back in, and short episodes ratcheted it
    // into the crevice's end, a pocket narrower than the contact's penetration. There it
    // stalled, the stall's flip of the slide sign only made it circle the pocket the other
    // way, and the run ended `cycling` at 51 s. Two changes get it out: the corner memory
    // (the guard's direction term keeps the normal felt before a concave turn for 0.1 s)
    // stops the ratchet after two episodes in, and the stall now backs out along the robot's
    // own path and slides on away from the stall point. Measured: 5 episodes, the fifth
    // stalled 10 s in the crevice, backed out, slid round the capsule's end and left by the
    // guard at 44.0 s; converged at 76.4 s.
    let out = default(CLUTTER_16);
    assert_converged_by_guard(&out);
    // Without the corner memory the ratchet goes on (7 episodes, the last four within 2 mm
    // and 0.3 s of each other) until a hit point repeats with no decrease of φ after its
    // flip: `cycling` again — the back-out alone does not fix this world.
    let out = go(
        CLUTTER_16,
        &[
            "controller.preset=\"default\"",
            "controller.cycle_corner_memory=0.0",
        ],
    );
    assert_eq!(out.termination, Termination::Cycling, "{}", out.detail);
}

#[test]
fn the_paper_robust_preset_keeps_its_guard_and_slide_speed() {
    // The two options act only under the default's `slide_speed = "adaptive"` and
    // `cycles = "flip"`; the paper-robust preset also sets both to their old behaviour, so
    // that asking for those two options on top of it changes nothing else.
    let a = model(ROOM_308, &["controller.preset=\"paper-robust\""]);
    let b = model(
        ROOM_308,
        &[
            "controller.preset=\"paper-robust\"",
            "controller.slide_nominal_min=0.0",
            "controller.cycle_corner_memory=0.0",
        ],
    );
    assert_eq!(a.supervisor, b.supervisor);
}

trait Converged {
    fn summary_t_converged(&self) -> f64;
}

impl Converged for Outcome {
    fn summary_t_converged(&self) -> f64 {
        self.state.t_converged.unwrap_or(f64::INFINITY)
    }
}
