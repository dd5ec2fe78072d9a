//! Issue: navigation functions with known obstacles — mixed known/unknown worlds.
use crate::common;

use common::*;
use forcenav_control::math::vec2;
use forcenav_sim::Termination;

#[test]
fn known_disk_is_avoided_without_contact_and_the_unknown_pi_is_touched() {
    let m = model("known-disk-unknown-pi", &[]);
    let (out, rows) = run_rows(&m);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    assert_eq!(out.state.log.events.len(), 1, "{:?}", out.state.log.events);
    // The one episode is the Π's (under its lower bar), and the disk is never touched.
    assert!((out.state.log.events[0].x_hit.y - 0.54).abs() < 3e-3);
    let c = vec2(0.535, 0.36);
    let closest = rows
        .iter()
        .map(|r| (r.x - c).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(
        closest > 0.035,
        "came within {closest} m of the disk's centre"
    );
    // κ = "auto" was resolved and reported.
    assert!(m.kappa_tuning.is_some());
    assert!(m.field.kappa > 0.0);
}

#[test]
fn a_wrong_map_still_converges() {
    let m = model("known-map-wrong", &[]);
    let (out, _) = run_rows(&m);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    // The real disk is larger than the map's: the robot touches it.
    let disk = vec2(0.535, 0.36);
    assert!((out.state.log.events[0].x_hit - disk).norm() < 0.036);
    assert!(out.state.log.events.iter().all(|e| e.exit_cause.is_guard()));
}

#[test]
fn learning_touched_points_changes_the_field_during_the_run() {
    // The experiment of Sec. 3.1: touched points join φ after each episode and κ is re-tuned.
    // Measured on known-map-wrong: 2 episodes without learning, 3 with it (the re-tuned field,
    // κ = 16.5 after the third, slows the final approach: horizon at 3e-4 m).
    let plain = model("known-map-wrong", &[]);
    let learn = model("known-map-wrong", &["field.learn_touched=true"]);
    let a = forcenav_sim::run(&plain, &mut ());
    let b = forcenav_sim::run(&learn, &mut ());
    assert_eq!(a.state.learning.learned_points, 0);
    assert!(b.state.learning.learned_points > 0);
    assert_eq!(
        b.state.learning.learned_kappas.len(),
        b.state
            .log
            .events
            .iter()
            .filter(|e| e.t_exit.is_some())
            .count()
    );
    let field = match &b.state.controller {
        forcenav_sim::run::RobotSim::Point(c) => c.field().obstacles.len(),
        _ => unreachable!(),
    };
    assert_eq!(
        field,
        learn.field.obstacles.len() + b.state.learning.learned_points
    );
    assert!(b.state.log.events.len() >= a.state.log.events.len());
}

#[test]
fn learning_is_refused_for_the_quadratic_field() {
    let src = forcenav_sim::scenario::builtin("fig05-disk-pi").unwrap();
    let e = forcenav_sim::scenario::apply_overrides(src, &["field.learn_touched=true".into()])
        .unwrap()
        .compile()
        .unwrap_err();
    assert!(e.to_string().contains("field.learn_touched"), "{e}");
}
