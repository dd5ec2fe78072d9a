//! Run time of one mobile-controller step (`MobileController::step_xy`: the supervisor's
//! guards, the free law (6) or the contact law (10) with the curvature feed-forward, and the
//! point-mass model (3)), with fig05-disk-pi's controller configuration (its `[controller]`
//! table as `forcenav show fig05-disk-pi` resolves it under the `paper-robust` preset).
//!
//! - `mobile_step/free`: free motion toward the goal, no force sensed.
//! - `mobile_step/contact_curved`: sliding round a disk of fig05's radius (0.035 m) at
//!   0.022 m/s, pressing with f_d, the sensed normal turning at 0.63 rad/s: every sample runs
//!   the normal-rate fit of the curvature feed-forward over its 0.1 s window (100 samples).
//!   The goal is at the disk's centre, so that −∇φᵀη > 0 and G_c never lets the robot leave.
//!
//! The samples are precomputed (one revolution, 10⁴ samples, replayed with time going on), so
//! the bench times the controller only.
use std::f64::consts::TAU;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use forcenav_control::field::Field;
use forcenav_control::math::{vec2, Vec2};
use forcenav_control::robot::PointMass;
use forcenav_control::supervisor::{
    ContactRecovery, CurvatureCompensation, CycleBreak, Mode, ReArm, Reacquire, SlidePlane,
    SlideSpeed, SpeedTest, SupervisorConfig,
};
use forcenav_control::{Controller, MobileController};

/// fig05-disk-pi's `[controller]` and `[sensor]` as the scenario compiler resolves them.
fn fig05_config() -> SupervisorConfig {
    SupervisorConfig {
        period: 1e-3,
        k_d_free: 10.0,
        k_d_contact: 30.0,
        k_f: 0.05,
        k_i: 0.04,
        f_d: 0.1,
        v_d_ratio: 0.5,
        v_min: 1e-3,
        f_on: 0.0,
        detect_samples: 1,
        speed_test: SpeedTest::Simplified,
        re_arm: ReArm::AfterRelease,
        contact_recovery: ContactRecovery::Robust {
            approach_speed: 5e-3,
            lost_timeout: 2.0,
            integral_limit: 1.0,
            windup_floor: 0.5,
        },
        curvature: CurvatureCompensation::Measured {
            window: 0.1,
            max_accel: 0.1,
        },
        // The paper-robust preset's: constant v_d, re-approach along the held η, no memory
        // of hit points.
        slide_speed: SlideSpeed::Constant,
        reacquire: Reacquire::None,
        cycles: CycleBreak::None,
        tie_tol: 1e-9,
        default_slide_sign: 1.0,
        slide_plane: SlidePlane::default(),
        stiffness: 1e4,
        inertia_bounds: (1.0, 1.0),
    }
}

/// One control sample: position, velocity, measured force.
type Sample = (Vec2, Vec2, Vec2);

/// Steps `ctl` through `samples` (cyclically, time going on) one sample per iteration.
fn replay(
    c: &mut Criterion,
    name: &str,
    mut ctl: MobileController<Field>,
    samples: &[Sample],
    mode: Mode,
) {
    let period = 1e-3;
    let mut k = 0usize;
    // Warm up past the hit and a full curvature window.
    for _ in 0..1000 {
        let (x, v, f) = samples[k % samples.len()];
        ctl.step_xy(k as f64 * period, x, v, f);
        k += 1;
    }
    assert_eq!(ctl.info().unwrap().mode, mode, "{name}");
    c.bench_function(name, |b| {
        b.iter(|| {
            let (x, v, f) = samples[k % samples.len()];
            let u = ctl.step_xy(k as f64 * period, black_box(x), black_box(v), black_box(f));
            k += 1;
            u
        })
    });
    assert_eq!(ctl.info().unwrap().mode, mode, "{name}: left {mode:?}");
    if mode == Mode::Contact {
        // The feed-forward ran: a_c = v²/R ≈ 0.014 m/s² toward the centre.
        let a = ctl.info().unwrap().curvature_accel;
        assert!(a > 0.005, "curvature feed-forward {a}");
    }
}

fn bench(c: &mut Criterion) {
    let n = 10_000;
    // Free: a slow approach along a line toward fig05's goal, no force.
    let goal = vec2(0.37, 0.6);
    let free: Vec<Sample> = (0..n)
        .map(|k| {
            let s = k as f64 / n as f64;
            let x = vec2(0.6, 0.25) + s * (goal - vec2(0.6, 0.25)) * 0.5;
            (x, vec2(-0.01, 0.015), Vec2::zeros())
        })
        .collect();
    let ctl = Controller::new(
        PointMass { mass: 1.0 },
        Field::quadratic(goal, 1.0),
        fig05_config(),
    );
    replay(c, "mobile_step/free", ctl, &free, Mode::Free);

    // Contact round a disk: one revolution in n samples of 1 ms.
    let (centre, radius) = (vec2(0.535, 0.36), 0.035);
    let omega = TAU / (n as f64 * 1e-3);
    let contact: Vec<Sample> = (0..n)
        .map(|k| {
            let th = omega * k as f64 * 1e-3;
            let out = vec2(th.cos(), th.sin());
            let x = centre + radius * out;
            let v = omega * radius * vec2(-th.sin(), th.cos());
            // The force the robot exerts on the obstacle: f_d into it.
            (x, v, -0.1 * out)
        })
        .collect();
    let ctl = Controller::new(
        PointMass { mass: 1.0 },
        Field::quadratic(centre, 1.0),
        fig05_config(),
    );
    replay(
        c,
        "mobile_step/contact_curved",
        ctl,
        &contact,
        Mode::Contact,
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
