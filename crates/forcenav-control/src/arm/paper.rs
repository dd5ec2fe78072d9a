//! The paper's 3-link arm (Sec. 6.2, Table 3 nominal) and its start configuration.
//!
//! What it is for: the one place that holds the parameters of the arm of Figs. 12–17 —
//! links 0.4, 0.3 and 0.1 m, 1 kg each, uniform thin rods, in the horizontal plane (zero
//! gravity), tip starting at (0.6, 0.25) — as [`PAPER_3R_LENGTHS`], [`PAPER_3R_MASSES`],
//! [`PAPER_3R_START_TIP`], [`paper_3r`] and [`paper_3r_start`]. `robots/paper-3r.urdf` (the `urdf`
//! feature's `urdf::PAPER_3R_URDF` when enabled) and the scenario files
//! `scenarios/paper/fig12-arm-disk-pi.toml` and `fig17-arm-error-*.toml`
//! (`builtin = "paper-3r"`) describe the same arm; Table 3's wrong models are
//! [`ArmModel::scaled`] of it.
//!
//! What it is not: no other arm, and no controller gains (those are the scenario's).

use super::model::{ArmModel, LinkParams};
use crate::math::Vec2;

/// Link lengths of the paper's arm (Sec. 6.2), base to tip (m).
pub const PAPER_3R_LENGTHS: [f64; 3] = [0.4, 0.3, 0.1];
/// Link masses of the paper's arm (kg).
pub const PAPER_3R_MASSES: [f64; 3] = [1.0, 1.0, 1.0];
/// The paper's start position of the tip (m).
pub const PAPER_3R_START_TIP: [f64; 2] = [0.6, 0.25];

/// The paper's 3R arm (Sec. 6.2, Table 3 nominal): links 0.4, 0.3, 0.1 m, 1 kg each,
/// uniform rods, horizontal plane (zero gravity).
///
/// ```
/// use forcenav_control::arm::{paper_3r, PAPER_3R_LENGTHS};
/// let arm = paper_3r();
/// assert_eq!(arm.reach(), PAPER_3R_LENGTHS.iter().sum::<f64>());
/// assert_eq!(arm.links()[0].inertia, 1.0 * 0.4 * 0.4 / 12.0);
/// ```
pub fn paper_3r() -> ArmModel {
    let links = PAPER_3R_LENGTHS
        .iter()
        .zip(PAPER_3R_MASSES)
        .map(|(&l, m)| LinkParams::uniform_rod(l, m))
        .collect();
    ArmModel::new(links, Vec2::zeros()).expect("the paper's arm is valid")
}

/// The paper's start configuration (rad): the tip at (0.6, 0.25) with link 3 along +x
/// (θ₁ + θ₂ + θ₃ = 0) and the elbow on the upper side (θ₂ < 0), ≈ (1.00832, −1.30734,
/// 0.29902). Computed by two-link inverse kinematics of the wrist point (0.5, 0.25).
pub fn paper_3r_start() -> [f64; 3] {
    let [l1, l2, l3] = PAPER_3R_LENGTHS;
    let w = Vec2::new(PAPER_3R_START_TIP[0] - l3, PAPER_3R_START_TIP[1]);
    let c2 = ((w.norm_squared() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let t2 = -c2.acos();
    let t1 = w.y.atan2(w.x) - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
    [t1, t2, -t1 - t2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::test_util::max_abs_diff;

    #[test]
    fn paper_arm_and_start() {
        let model = paper_3r();
        assert_eq!(model.n_links(), 3);
        assert_eq!(model.gravity(), Vec2::zeros());
        for (l, len) in model.links().iter().zip(PAPER_3R_LENGTHS) {
            assert_eq!(*l, LinkParams::uniform_rod(len, 1.0));
        }
        let q = paper_3r_start();
        let tip = model.tip_position(&q);
        assert!((tip - Vec2::new(0.6, 0.25)).norm() < 1e-12, "tip {tip}");
        assert!((q[0] + q[1] + q[2]).abs() < 1e-15);
        assert!(q[1] < 0.0);
        let want = [1.00832, -1.30734, 0.29902];
        assert!(max_abs_diff(&q, &want) < 1e-5, "{q:?}");
    }
}
