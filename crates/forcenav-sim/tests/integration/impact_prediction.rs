//! Issue 13, item 3: `forcenav check`'s impact prediction against the runs' peaks, and the
//! free-motion speed limit `field.v_max` (the reshaped field φ̃) in closed loop.
use crate::common;

use common::*;
use forcenav_control::Mode;
use forcenav_sim::analysis::impact::impact_report;
use forcenav_sim::Termination;

/// The prediction at the first hit of the free motion, and the run's peak force (summary.json's
/// `max_force`).
fn predicted_and_measured(name: &str, set: &[&str]) -> (f64, f64) {
    let m = model(name, set);
    let r = impact_report(&m);
    let p = r
        .at_hit
        .expect("the free motion of these worlds hits the disk")
        .peak_force;
    let (out, _) = run_rows(&m);
    (p, out.state.max_force)
}

#[test]
fn the_predicted_impact_peak_is_within_20_percent_of_the_measured_one() {
    // The prediction integrates a flat wall at the field's terminal speed; the runs hit the
    // disk of radius 35 mm obliquely after accelerating from rest. Issue 13 asks for 20 %; the
    // measured gaps are 0.6–8 % (the largest at K = 1e6, where the touch's phase within the
    // 1 ms period matters most).
    for name in [
        "fig05-disk-pi",
        "stiffness-1e3",
        "stiffness-1e4",
        "stiffness-1e5",
        "stiffness-1e6",
    ] {
        let (p, meas) = predicted_and_measured(name, &[]);
        let err = (p - meas).abs() / meas;
        assert!(
            err <= 0.2,
            "{name}: predicted {p:.3} N, measured {meas:.3} N ({:.1} %)",
            100.0 * err
        );
    }
}

#[test]
fn with_the_speed_limit_the_prediction_holds_and_the_free_motion_keeps_below_v_max() {
    // The default preset: field.v_max = 0.05 m/s, fig05's gains.
    let m = model("fig05-disk-pi", &["controller.preset=default"]);
    assert_eq!(m.spec.field.v_max, 0.05);
    let r = impact_report(&m);
    let a = r.approach.expect("the path meets the disk");
    let speed = a.velocity.0.hypot(a.velocity.1);
    assert!(
        (speed - 0.05).abs() < 1e-9,
        "approach {speed} m/s, not v_max"
    );
    assert!(r.worst.peak_force < r.limit, "{r:?}");
    let (out, rows) = run_rows(&m);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    let p = r.at_hit.unwrap().peak_force;
    let err = (p - out.state.max_force).abs() / out.state.max_force;
    assert!(
        err <= 0.2,
        "predicted {p:.3} N, measured {:.3} N",
        out.state.max_force
    );
    // The free law (6) on φ̃ approaches its terminal speed ‖∇φ̃‖/K_D ≤ v_max from below (the
    // plant's mass is the model's, so (3) cancels it exactly): 0.1 % covers the sampling.
    let vmax_free = rows
        .iter()
        .filter(|r| r.mode == Mode::Free)
        .map(|r| r.v.norm())
        .fold(0.0f64, f64::max);
    assert!(
        vmax_free <= 0.05 * 1.001,
        "free-motion speed {vmax_free} m/s"
    );
    // Without the limit the same run approaches faster and hits harder.
    let (_, free_meas) = predicted_and_measured("fig05-disk-pi", &[]);
    assert!(out.state.max_force < 0.85 * free_meas);
}
