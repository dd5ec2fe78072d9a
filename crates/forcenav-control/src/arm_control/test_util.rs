//! Helpers shared by the arm-control modules' tests (compiled for tests only).

use super::{ArmControlConfig, ArmRobot, NullSpaceGradient};
use crate::arm::{paper_3r, paper_3r_start};
use crate::field::KnownObstacle;
use crate::math::{vec2, Vec2};
use crate::supervisor::{GuardTerms, Mode, StepInfo, Transition};

pub fn step_info(mode: Mode, u_s: Vec2, transition: Option<Transition>) -> StepInfo {
    StepInfo {
        mode,
        transition,
        phi: 0.0,
        grad: Vec2::zeros(),
        force: 0.0,
        eta: Vec2::new(f64::NAN, f64::NAN),
        tau: Vec2::zeros(),
        integral: 0.0,
        guards: GuardTerms {
            g_force: 0.0,
            g_phi: f64::NAN,
            g_dir: f64::NAN,
            g_speed: f64::NAN,
        },
        u_s,
        curvature_accel: 0.0,
        armed: true,
    }
}

pub fn paper_robot(cfg: ArmControlConfig) -> ArmRobot {
    ArmRobot::new(paper_3r(), paper_3r(), cfg)
}

/// SplitMix64 for deterministic samples.
pub struct Rng(pub u64);
impl Rng {
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A robot with known points and touched points near the links of the start pose.
pub fn obstacle_robot(k_o: f64) -> ArmRobot {
    let model = paper_3r();
    let q = paper_3r_start();
    let mut cfg = ArmControlConfig::example();
    cfg.k_o = k_o;
    // The literal (14): these tests check ∂β/∂θ itself.
    cfg.null_space = NullSpaceGradient::Product;
    // Known obstacles beside link 1 and link 2.
    let p1 = model.point_on_link(&q, 0, 0.22) + vec2(0.02, -0.01);
    let p2 = model.point_on_link(&q, 1, 0.15) + vec2(-0.015, -0.02);
    cfg.known = vec![
        KnownObstacle::Point {
            center: p1,
            d: 0.06,
        },
        KnownObstacle::Disk {
            center: p2 + vec2(-0.03, -0.03),
            radius: 0.02,
            d: 0.04,
        },
    ];
    let mut r = paper_robot(cfg);
    // Touched points near link 2's middle and near link 1's end.
    let a = model.point_on_link(&q, 1, 0.2) + vec2(0.01, 0.025);
    for k in 0..8 {
        assert!(r.touched_mut().insert(a + vec2(0.006 * k as f64, 0.0)));
    }
    let b = model.point_on_link(&q, 0, 0.35) + vec2(-0.02, 0.01);
    assert!(r.touched_mut().insert(b));
    r
}
