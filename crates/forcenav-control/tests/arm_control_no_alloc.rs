//! `ArmRobot::command` allocates nothing once the robot is built: in contact mode while the
//! touched-point memory fills to 1000 points (and, with a small capacity, while it re-thins),
//! and in free mode with those points near the links.
use forcenav_control::arm::{paper_3r, paper_3r_start};
use forcenav_control::arm_control::{ArmControlConfig, ArmRobot, JointState};
use forcenav_control::field::KnownObstacle;
use forcenav_control::math::{vec2, Vec2};
use forcenav_control::robot::Robot;
use forcenav_control::supervisor::{GuardTerms, Mode, StepInfo, Transition};

mod common;
use common::allocations;

fn info(mode: Mode, u_s: Vec2, transition: Option<Transition>) -> StepInfo {
    StepInfo {
        mode,
        transition,
        phi: 0.0,
        grad: Vec2::zeros(),
        force: 0.1,
        eta: vec2(0.0, 1.0),
        tau: vec2(1.0, 0.0),
        integral: 0.0,
        guards: GuardTerms {
            g_force: 0.1,
            g_phi: 0.0,
            g_dir: 0.0,
            g_speed: 0.0,
        },
        u_s,
        curvature_accel: 0.0,
        armed: true,
    }
}

/// The k-th pose of a 32 × 32 grid of tip positions 1 cm apart (x 0.30…0.61, y 0.10…0.41,
/// link 3 along +x, elbow up like the start): distinct tips farther apart than the spacing.
fn pose(k: usize) -> [f64; 3] {
    let tip = vec2(
        0.30 + 0.01 * (k % 32) as f64,
        0.10 + 0.01 * ((k / 32) % 32) as f64,
    );
    let (l1, l2, l3) = (0.4, 0.3, 0.1);
    let w = tip - vec2(l3, 0.0);
    let c2 = ((w.norm_squared() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let t2 = -c2.acos();
    let t1 = w.y.atan2(w.x) - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
    [t1, t2, -t1 - t2]
}

fn drive(robot: &mut ArmRobot, calls: usize) -> f64 {
    let mut acc = 0.0;
    let f = vec2(0.05, 0.08);
    for k in 0..calls {
        let q = pose(k);
        let s = JointState::new(&q, &[0.05, -0.1, 0.2]);
        let tr = if k % 97 == 0 {
            Some(Transition::Hit)
        } else {
            None
        };
        let t = robot.command(
            k as f64 * 1e-3,
            &s,
            &info(Mode::Contact, vec2(0.1, -0.2), tr),
            f,
        );
        acc += t.tau[0] + robot.last().beta + robot.task_state(&s).x.x;
    }
    // Free mode at the start pose and around it, the memory full of points.
    for k in 0..500 {
        let mut q = paper_3r_start();
        q[k % 3] += 1e-3 * (k as f64);
        let s = JointState::new(&q, &[0.0; 3]);
        let tr = if k == 0 {
            Some(Transition::Exit(
                forcenav_control::supervisor::ExitCause::Guard,
            ))
        } else {
            None
        };
        let t = robot.command(
            k as f64 * 1e-3,
            &s,
            &info(Mode::Free, vec2(-0.1, 0.1), tr),
            Vec2::zeros(),
        );
        acc += t.tau[1] + robot.last().h_norm;
    }
    robot.reset();
    acc
}

#[test]
fn command_allocates_nothing() {
    let mut cfg = ArmControlConfig::example();
    cfg.known = vec![
        KnownObstacle::Disk {
            center: vec2(0.535, 0.36),
            radius: 0.035,
            d: 0.05,
        },
        KnownObstacle::Point {
            center: vec2(0.3, 0.2),
            d: 0.08,
        },
    ];
    let mut robot = ArmRobot::new(paper_3r(), paper_3r(), cfg.clone());
    let (acc, allocs) = allocations(|| drive(&mut robot, 1000));
    assert!(acc.is_finite());
    assert_eq!(allocs, 0, "{allocs} allocations");

    // The memory really held 1000 points (drive it again without the final reset).
    let mut robot = ArmRobot::new(paper_3r(), paper_3r(), cfg.clone());
    for k in 0..1000 {
        let s = JointState::new(&pose(k), &[0.0; 3]);
        robot.command(
            0.0,
            &s,
            &info(Mode::Contact, Vec2::zeros(), None),
            vec2(0.1, 0.0),
        );
    }
    assert_eq!(robot.touched().len(), 1000);

    // A small memory that fills up and re-thins, repeatedly.
    cfg.touch_capacity = 64;
    let mut robot = ArmRobot::new(paper_3r(), paper_3r(), cfg);
    let ((), allocs) = allocations(|| {
        for k in 0..1000 {
            let s = JointState::new(&pose(k), &[0.0; 3]);
            robot.command(
                0.0,
                &s,
                &info(Mode::Contact, Vec2::zeros(), None),
                vec2(0.1, 0.0),
            );
        }
    });
    assert!(robot.touched().spacing() > 0.005);
    assert!(robot.touched().len() <= 64);
    assert_eq!(allocs, 0, "re-thinning: {allocs} allocations");
}
