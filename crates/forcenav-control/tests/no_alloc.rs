//! Issue: a controller step allocates nothing once the controller is built.
use std::sync::atomic::Ordering;

use forcenav_control::field::{Boundary, Field, FieldKind, KnownObstacle};
use forcenav_control::math::vec2;
use forcenav_control::robot::{PointMass, TaskState};
use forcenav_control::supervisor::SupervisorConfig;
use forcenav_control::Controller;

mod common;
use common::ALLOCS;

#[test]
fn a_step_allocates_nothing() {
    let field = Field {
        goal: vec2(0.37, 0.6),
        kind: FieldKind::KoditschekRimon,
        scale: 1.0,
        kappa: 2.0,
        obstacles: vec![KnownObstacle::Disk {
            center: vec2(0.535, 0.36),
            radius: 0.035,
            d: 0.1,
        }],
        boundary: Some(Boundary {
            radius: 1.0,
            d: 0.2,
        }),
        // The speed limit's reshaping is on: its step allocates nothing either.
        reshape: Some(forcenav_control::field::Reshape { phi0: 0.01 }),
    };
    let mut ctl = Controller::new(PointMass { mass: 1.0 }, field, SupervisorConfig::example());
    let before = ALLOCS.load(Ordering::Relaxed);
    let mut x = vec2(0.6, 0.25);
    let v = vec2(-0.02, 0.03);
    // Free steps, a hit, contact steps with and without force, an exit attempt.
    for k in 0..2000 {
        let f = if (500..1500).contains(&k) && k % 7 != 0 {
            vec2(-0.1, -0.05)
        } else {
            vec2(0.0, 0.0)
        };
        let u = ctl.step(k as f64 * 1e-3, &TaskState { x, v }, f);
        x += 1e-6 * u;
    }
    let after = ALLOCS.load(Ordering::Relaxed);
    assert_eq!(
        after - before,
        0,
        "controller steps allocated {} times",
        after - before
    );
}
