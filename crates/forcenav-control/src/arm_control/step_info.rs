//! [`ArmStepInfo`]: what one control sample of an [`ArmRobot`] computed, for logging.
//!
//! What it is not: a state of the controller (nothing here is read back by the next sample).

#[cfg(doc)]
use super::ArmRobot;
use super::DetourPhase;
#[cfg(doc)]
use super::NullSpaceGradient;
use crate::arm::MAX_LINKS;
use crate::math::Vec2;
#[cfg(doc)]
use crate::robot::Robot;

/// What the last [`Robot::command`] of an [`ArmRobot`] computed, for logging.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmStepInfo {
    /// The tip reference velocity ẋ_d of (12) used at this sample (m/s).
    pub xd_dot: Vec2,
    /// θ̇_d of (13) (rad/s), entries ≥ n zero.
    pub qd_des: [f64; MAX_LINKS],
    /// θ̈_d of (15) (rad/s²), entries ≥ n zero.
    pub qdd_des: [f64; MAX_LINKS],
    /// ‖h‖ of (14) (rad/s).
    pub h_norm: f64,
    /// β of (5) over the control points used (1 when no obstacle is felt).
    pub beta: f64,
    /// σ_min of the tip Jacobian J (m); NaN before the first command.
    pub sigma_min: f64,
    /// Number of points in the touched-point memory.
    pub touched: usize,
    /// The gain factor s of [`NullSpaceGradient::Bounded`] (1 for the other forms and far
    /// from touched points).
    pub null_space_gain: f64,
    /// The factor θ̇_d of (13) was scaled by to keep within `rate_command_limit` (1: not
    /// limited).
    pub rate_scale: f64,
    /// The task-space force command u = Λ̂ u_s + f (N) that (16) realises at the tip (f the
    /// compensated force, capped at `force_compensation_limit`), Λ̂ =
    /// (J M̂⁻¹ Jᵀ)⁻¹ of the controller's models: the arm's counterpart of the point mass's
    /// u = m u_s + f. NaN where J M̂⁻¹ Jᵀ is singular.
    pub u_task: Vec2,
    /// Whether θ̇_d came from a joint-space detour ([`detour`](super::detour)) instead of (13).
    pub detour: DetourPhase,
}

impl ArmStepInfo {
    pub(super) fn initial() -> Self {
        ArmStepInfo {
            xd_dot: Vec2::zeros(),
            qd_des: [0.0; MAX_LINKS],
            qdd_des: [0.0; MAX_LINKS],
            h_norm: 0.0,
            beta: 1.0,
            sigma_min: f64::NAN,
            touched: 0,
            null_space_gain: 1.0,
            rate_scale: 1.0,
            u_task: Vec2::zeros(),
            detour: DetourPhase::Idle,
        }
    }
}
