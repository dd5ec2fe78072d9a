//! Issue 16: the joint-space detour (`robot.arm.detour = "plan"`, paper-notes §2.16f) on a
//! generated arm world where the paper's arm is held by a link. The world is the file
//! `forcenav world random --mix arm --seed 1 --index 11` wrote (world 11 of
//! `examples/sweeps/random-arm-worlds.toml`), kept under `tests/undesigned/` so that a later
//! change of the generator does not change it; it is run as the 100-world sweeps of the
//! issue's notes run it: `controller.preset = "default"`, tip sensing, the limits on.

use forcenav_control::arm_control::DetourEventKind;
use forcenav_sim::scenario::{apply_overrides, Spec};
use forcenav_sim::{run, Model, Outcome, Termination};

const EXTRA_11: &str = include_str!("../undesigned/arm-world-0011-extra.toml");

const SETS: [&str; 3] = [
    "controller.preset=\"default\"",
    "robot.arm.sensing=\"tip\"",
    "robot.arm.limits=true",
];

fn spec(detour: &str, more: &[&str]) -> Result<Spec, String> {
    let mut set: Vec<String> = SETS.iter().map(|s| s.to_string()).collect();
    set.push(format!("robot.arm.detour=\"{detour}\""));
    set.extend(more.iter().map(|s| s.to_string()));
    apply_overrides(EXTRA_11, &set).map_err(|e| e.to_string())
}

fn model(detour: &str) -> Model {
    spec(detour, &[]).unwrap().compile().unwrap()
}

fn detours(out: &Outcome) -> u32 {
    let arm = out.state.controller.arm().expect("an arm run");
    arm.controller.robot().detour().map_or(0, |d| d.detours())
}

#[test]
fn a_link_held_arm_that_stalls_without_detours_converges_with_them() {
    // What went wrong: with the paper's redundancy resolution alone, links 2 and 3 come to
    // rest on an extra obstacle (world.obstacles[3]) the tip never touched, 9 cm short of the
    // goal; −∇φ of the tip cannot free them, and after 10 s without progress the run ends
    // `stalled` (before the detour existed, every run of this world did).
    let off = run(&model("off"), &mut ());
    assert_eq!(off.termination, Termination::Stalled, "{}", off.detail);
    assert_eq!(detours(&off), 0);
    // With detours the arm searches the joint grid round what it touched, leaves the contact,
    // follows the path and converges — within the limits (no `unsafe` end).
    let on = run(&model("plan"), &mut ());
    assert_eq!(on.termination, Termination::Converged, "{}", on.detail);
    assert!(detours(&on) >= 1, "converged without a detour");
    let arm = on.state.controller.arm().unwrap();
    assert!(arm.safety.broken.is_empty(), "{:?}", arm.safety.broken);
}

#[test]
fn a_detour_clearance_below_half_the_grid_step_is_refused_naming_the_key() {
    // Half a step of clearance is what keeps the motion between two free grid cells off the
    // touched points (module doc of forcenav_control::arm_control::detour).
    let e = spec(
        "plan",
        &[
            "robot.arm.detour_step=0.02",
            "robot.arm.detour_clearance=0.009",
        ],
    )
    .unwrap()
    .compile()
    .unwrap_err()
    .to_string();
    assert!(e.contains("robot.arm.detour_clearance"), "{e}");
    assert!(e.contains("half of detour_step"), "{e}");
    // Off, the keys are not checked against each other.
    assert!(spec(
        "off",
        &[
            "robot.arm.detour_step=0.02",
            "robot.arm.detour_clearance=0.009"
        ]
    )
    .unwrap()
    .compile()
    .is_ok());
}

/// World 79 of the same sweep (`--index 79`): the goal lies behind two capsules that meet
/// near the base, so no configuration with the tip at the goal is joined to the start (the
/// generator's joint-space flood fill says so).
const ENCLOSED_79: &str = include_str!("../undesigned/arm-world-0079-enclosed.toml");

/// World 0 (`--index 0`): a Π whose opening faces away from the arm; the tip slides along
/// its outside wall with link 3 lying on the touched points.
const LINK_FIRST_0: &str = include_str!("../undesigned/arm-world-0000-link-first.toml");

fn run_default(world: &str) -> Outcome {
    let spec = apply_overrides(world, &["controller.preset=\"default\"".to_string()]).unwrap();
    run(&spec.compile().unwrap(), &mut ())
}

#[test]
fn an_enclosed_goal_ends_unreachable_by_the_detours_verdict() {
    // Under the defaults (tip + torque sensing, the limits on) the arm feels the walls near
    // the base, and the detour's search — over what the tip touched and the map, not the
    // observer's link contacts — finds no path: the run ends `unreachable` naming the search,
    // not `stalled` or at the horizon.
    let out = run_default(ENCLOSED_79);
    assert_eq!(out.termination, Termination::Unreachable, "{}", out.detail);
    assert!(
        out.detail.contains("joint-space detour") && out.detail.contains("found no path"),
        "{}",
        out.detail
    );
    let arm = out.state.controller.arm().unwrap();
    let d = arm.controller.robot().detour().unwrap();
    let v = d.verdict().expect("the detour's verdict");
    assert!(v.expanded > 10_000, "{v:?}: the whole free component");
    // summary.json's `detours` log ends with the search that found no path.
    let last = d.events().last().expect("the detours' log");
    assert_eq!(last.kind, DetourEventKind::NoPath);
    assert!(arm.safety.broken.is_empty(), "{:?}", arm.safety.broken);
}

#[test]
fn a_retreat_from_the_outside_of_a_pi_is_not_dropped_for_the_contact_force() {
    // What went wrong: the tip pressed on the Π's outside wall with link 3 lying along it;
    // the retreats of 11 of its 24 detours were dropped 1 ms after they began by the fixed
    // 2 N force abort (the contact law holds ~3 N), the searches of the others failed, and
    // the run ended `stalled`. Now the abort counts only a rise above the retreat's starting
    // force, and link points are walls only while a path exists with them: the arm reaches
    // the opening and converges.
    let out = run_default(LINK_FIRST_0);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    let arm = out.state.controller.arm().unwrap();
    assert!(arm.safety.broken.is_empty(), "{:?}", arm.safety.broken);
    assert!(detours(&out) >= 1);
}

/// World 259 (`--index 259`): an enclosed goal beyond a wall near the base.
const ENCLOSED_259: &str = include_str!("../undesigned/arm-world-0259-enclosed.toml");

#[test]
fn a_link_pressed_into_a_wall_near_the_base_ends_unreachable_not_unsafe() {
    // What went wrong: in free mode the law pulled the tip toward the goal behind the wall
    // while link 2 pressed on the wall; φ kept falling, so no detour started, and at 14.8 s
    // the link was 5 mm inside the wall: `unsafe`. Now 1 s of the observer's link-contact
    // reports starts a search, a path pressing a link past 10 N is dropped, and the run ends
    // `unreachable` by the detour's verdict, within the limits.
    let out = run_default(ENCLOSED_259);
    assert_eq!(out.termination, Termination::Unreachable, "{}", out.detail);
    let arm = out.state.controller.arm().unwrap();
    assert!(arm.safety.broken.is_empty(), "{:?}", arm.safety.broken);
    assert!(
        arm.safety.max_link_penetration < 0.005,
        "{}",
        arm.safety.max_link_penetration
    );
}
