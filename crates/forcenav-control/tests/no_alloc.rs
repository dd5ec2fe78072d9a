//! Issue: a controller step allocates nothing once the controller is built.
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use forcenav_control::field::{Boundary, Field, FieldKind, KnownObstacle};
use forcenav_control::math::vec2;
use forcenav_control::robot::{PointMass, TaskState};
use forcenav_control::supervisor::SupervisorConfig;
use forcenav_control::Controller;

mod common;
use common::allocations;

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
    let ((), allocs) = allocations(|| {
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
    });
    assert_eq!(allocs, 0, "controller steps allocated {allocs} times");
}

/// The counter of `common` counts what the measured code allocates on the test's thread, and
/// nothing another thread allocates meanwhile.
#[test]
fn the_counter_counts_this_threads_allocations_and_no_other_threads() {
    let (v, allocs) = allocations(|| vec![1u8; 100]);
    assert_eq!((v.len(), allocs), (100, 1));
    let stop = Arc::new(AtomicBool::new(false));
    let busy = {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            let mut made = 0usize;
            while !stop.load(Ordering::Relaxed) {
                made += std::hint::black_box(vec![0u8; 64]).len();
            }
            made
        })
    };
    // Wait until the other thread has allocated, then count a stretch of no allocation here.
    std::thread::sleep(std::time::Duration::from_millis(20));
    let (sum, allocs) = allocations(|| {
        let mut sum = 0u64;
        for k in 0..2_000_000u64 {
            sum = sum.wrapping_add(std::hint::black_box(k));
        }
        sum
    });
    stop.store(true, Ordering::Relaxed);
    assert!(busy.join().unwrap() > 0);
    assert!(sum > 0);
    assert_eq!(allocs, 0, "counted {allocs} allocations of another thread");
}
