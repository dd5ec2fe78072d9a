//! The arm controller's parameters: [`ArmParams`] (the arm's own, `[robot.arm]` of a
//! scenario) and [`ArmControlConfig`] (those together with the values shared with the
//! supervisor and the map).
//!
//! What it is not: the controller ([`super::ArmRobot`]) or the scenario keys
//! (`forcenav-sim`'s `scenario::arm_spec`).

#[cfg(doc)]
use super::ArmRobot;
use super::{DetourConfig, NullSpaceGradient, Sensing};
use crate::field::KnownObstacle;
use crate::supervisor::SupervisorConfig;

/// The manipulator's own parameters of the redundancy resolution (12)–(16): everything the
/// arm needs that neither the supervisor nor the map holds (`[robot.arm]` of a scenario).
/// [`ArmRobot::with_supervisor`] builds the robot from these.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmParams {
    /// K_vj of (16) (1/s): the joint-velocity loop gain, 1/ε of the singular perturbation
    /// (34); it must make the joint dynamics faster than the task dynamics (Sec. 5.5).
    pub k_vj: f64,
    /// K_o of (14) (rad/s per unit of ∂β/∂θ); 0 turns the null-space term off.
    pub k_o: f64,
    /// Spacing of the control points along each link (m), see [`control_points`](super::control_points) (33
    /// points for the paper's 0.4/0.3/0.1 m links at 0.025 m, Sec. 6.2).
    pub control_point_spacing: f64,
    /// Thinning distance of the touched-point memory (m), e.g. 0.005; see [`TouchMemory`](super::TouchMemory).
    pub touch_spacing: f64,
    /// Capacity of the touched-point memory (points), fixed when built, e.g. 4096.
    pub touch_capacity: usize,
    /// Influence distance d of a touched point in β (m), e.g. 0.05: each is the paper's
    /// β_co of a point (5).
    pub touch_d: f64,
    /// Maximum damping λ of the damped pseudoinverse J† (m), e.g. 0.05.
    pub pinv_lambda: f64,
    /// σ_min(J) below which the damping starts (m), e.g. 0.05.
    pub pinv_eps: f64,
    /// Anti-windup of ẋ_d (12) (m/s): ‖ẋ_d − ẋ‖ is clamped to this after each update (see
    /// [`ArmControlConfig::xd_error_limit`]); `f64::INFINITY` gives the literal integrator.
    pub xd_error_limit: f64,
    /// How h of (14) is formed: the literal K_o ∂β/∂θ, K_o ∂ln β/∂θ, or the latter with a
    /// gain bounded at the control rate.
    pub null_space: NullSpaceGradient,
    /// What the arm senses: the tip sensor only (the paper), or also link contacts
    /// estimated from the joint torques ([`observer`](super::observer)), which enter the touched points.
    pub sensing: Sensing,
    /// Largest |θ̇_d,j| the controller commands, per joint (rad/s): when (13) asks for more,
    /// θ̇_d is scaled down as a whole (its direction kept). Empty: no limit.
    pub rate_command_limit: Vec<f64>,
    /// Joint-space detours round what the arm has touched ([`detour`](super::detour)); `None`:
    /// the paper's arm.
    pub detour: Option<DetourConfig>,
    /// Largest tip force the compensation Jᵀf of (16) cancels (N), see
    /// [`ArmControlConfig::force_compensation_limit`]; `f64::INFINITY`: (16) as printed.
    pub force_compensation_limit: f64,
    /// Which side of ‖ẋ_d − ẋ‖ the anti-windup of (12) bounds, see [`AntiWindup`].
    pub anti_windup: AntiWindup,
}

/// The anti-windup of ẋ_d (12): when `xd_error_limit` bounds ‖ẋ_d − ẋ‖.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AntiWindup {
    /// Always (paper-notes §2.16a): ẋ_d stays within `xd_error_limit` of the measured ẋ,
    /// whether it leads it or lags it. A tip that an unsensed link contact (or any
    /// disturbance) drives faster than its reference drags the reference along, and the
    /// joint-velocity loop (16) never brakes it harder than that limit allows.
    #[default]
    Symmetric,
    /// Only while the reference is faster than the tip (‖ẋ_d‖ > ‖ẋ‖): a reference held
    /// back by a blocked arm is still bounded (the windup §2.16a guards against), but a
    /// reference slower than a tip that runs away keeps braking it (‖ẋ_d − ẋ‖ ≤ 2‖ẋ‖
    /// then, bounded by the speed itself; paper-notes §2.16e).
    LeadOnly,
}

impl ArmParams {
    /// Example parameters for the paper's 3R arm (K_vj = 50/s, K_o = 0.02, control points
    /// every 0.025 m, touched points thinned to 5 mm and felt within 5 cm), those of
    /// [`ArmControlConfig::example`].
    pub fn example() -> Self {
        ArmControlConfig::example().params()
    }
}

/// Every parameter of the manipulator's redundancy resolution (12)–(16) in one flat struct:
/// the [`ArmParams`] together with the three values the arm shares with the supervisor
/// (`period`, `f_on`) and the map (`known`), which must agree with them. Build it with
/// [`ArmControlConfig::new`] (or the robot with [`ArmRobot::with_supervisor`]) to take those
/// from their owners rather than copying them.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmControlConfig {
    /// Control period T (s): ẋ_d of (12) is integrated at this rate; the supervisor's
    /// [`SupervisorConfig::period`].
    pub period: f64,
    /// K_vj of (16) (1/s): the joint-velocity loop gain, 1/ε of the singular perturbation
    /// (34); it must make the joint dynamics faster than the task dynamics (Sec. 5.5).
    pub k_vj: f64,
    /// K_o of (14) (rad/s per unit of ∂β/∂θ); 0 turns the null-space term off.
    pub k_o: f64,
    /// Spacing of the control points along each link (m): points every `spacing` from each
    /// joint, the link's end included, a point at a joint counted once (33 points for the
    /// paper's 0.4/0.3/0.1 m links at 0.025 m, Sec. 6.2).
    pub control_point_spacing: f64,
    /// Thinning distance of the touched-point memory (m), e.g. 0.005; see [`TouchMemory`](super::TouchMemory).
    pub touch_spacing: f64,
    /// Capacity of the touched-point memory (points), fixed when built, e.g. 4096.
    pub touch_capacity: usize,
    /// Influence distance d of a touched point in β (m), e.g. 0.05: each is the paper's
    /// β_co of a point (5).
    pub touch_d: f64,
    /// Known obstacles of the map (terms β_co of (5)); may be empty. The navigation field's
    /// [`Field::obstacles`](crate::field::Field::obstacles) when it has any.
    pub known: Vec<KnownObstacle>,
    /// Maximum damping λ of the damped pseudoinverse J† (m), e.g. 0.05.
    pub pinv_lambda: f64,
    /// σ_min(J) below which the damping starts (m), e.g. 0.05.
    pub pinv_eps: f64,
    /// Force threshold (N): a tip position is remembered as touched in contact mode when
    /// ‖f‖ > f_on; the supervisor's [`SupervisorConfig::f_on`] of G_nc (33a).
    pub f_on: f64,
    /// Anti-windup of ẋ_d (12) (m/s): ‖ẋ_d − ẋ‖ is clamped to this after each update, so that
    /// a link held by an obstacle the controller cannot sense does not wind the task-space
    /// velocity reference up without bound (the joint torques would grow with it). Inactive
    /// while the arm tracks its reference. `f64::INFINITY` gives the literal integrator.
    pub xd_error_limit: f64,
    /// How h of (14) is formed: the literal K_o ∂β/∂θ, or K_o ∂ln β/∂θ (same direction per
    /// factor, not crushed when β, a product over many touched points, is tiny), or the
    /// latter with a gain bounded at the control rate ([`NullSpaceGradient::Bounded`]).
    pub null_space: NullSpaceGradient,
    /// What the arm senses: the tip sensor only (the paper), or also link contacts
    /// estimated from the joint torques ([`observer`](super::observer)), which enter the touched points.
    pub sensing: Sensing,
    /// Largest |θ̇_d,j| the controller commands, per joint (rad/s): when (13) asks for more,
    /// θ̇_d is scaled down as a whole (its direction kept), so the joint-velocity loop (16)
    /// never chases a rate the drives cannot give. Empty: no limit; otherwise one entry per
    /// joint.
    pub rate_command_limit: Vec<f64>,
    /// Joint-space detours round what the arm has touched ([`detour`](super::detour)); `None`:
    /// the paper's arm.
    pub detour: Option<DetourConfig>,
    /// Largest tip force the compensation Jᵀf of (16) cancels (N): a sensed f beyond it
    /// enters (16) scaled to this norm, and the rest of the contact force brakes the arm as
    /// the obstacle pushes it. `f64::INFINITY`: (16) as printed. Why (paper-notes §2.16e):
    /// the sensor does not tell where on its zone a force acts, and Jᵀf applies it at the
    /// tip's end; a force acting up to a link radius behind it leaves a couple on the last
    /// link that turns the tip into the surface, a couple that grows with the force it
    /// raises. And a fully cancelled contact cannot brake an impact: only the contact law
    /// does, through ẋ_d.
    pub force_compensation_limit: f64,
    /// Which side of ‖ẋ_d − ẋ‖ the anti-windup bounds ([`AntiWindup`]).
    pub anti_windup: AntiWindup,
}

impl ArmControlConfig {
    /// Example parameters for the paper's 3R arm at 1 kHz (K_vj = 50/s, K_o = 0.02,
    /// control points every 0.025 m, touched points thinned to 5 mm and felt within 5 cm).
    pub fn example() -> Self {
        ArmControlConfig {
            period: 1e-3,
            k_vj: 50.0,
            k_o: 0.02,
            control_point_spacing: 0.025,
            touch_spacing: 0.005,
            touch_capacity: 4096,
            touch_d: 0.05,
            known: Vec::new(),
            pinv_lambda: 0.05,
            pinv_eps: 0.05,
            f_on: 0.0,
            xd_error_limit: 0.02,
            null_space: NullSpaceGradient::Log,
            sensing: Sensing::Tip,
            rate_command_limit: Vec::new(),
            detour: None,
            force_compensation_limit: f64::INFINITY,
            anti_windup: AntiWindup::Symmetric,
        }
    }

    /// The configuration of an arm with parameters `params` driven by `supervisor` over a
    /// map with the known obstacles `known`: T and f_on are the supervisor's.
    ///
    /// ```
    /// use forcenav_control::arm_control::{ArmControlConfig, ArmParams};
    /// use forcenav_control::supervisor::SupervisorConfig;
    /// let sup = SupervisorConfig { period: 2e-3, f_on: 0.01, ..SupervisorConfig::default() };
    /// let c = ArmControlConfig::new(ArmParams::example(), &sup, &[]);
    /// assert_eq!((c.period, c.f_on), (2e-3, 0.01));
    /// assert_eq!(c.params(), ArmParams::example());
    /// ```
    pub fn new(params: ArmParams, supervisor: &SupervisorConfig, known: &[KnownObstacle]) -> Self {
        let ArmParams {
            k_vj,
            k_o,
            control_point_spacing,
            touch_spacing,
            touch_capacity,
            touch_d,
            pinv_lambda,
            pinv_eps,
            xd_error_limit,
            null_space,
            sensing,
            rate_command_limit,
            detour,
            force_compensation_limit,
            anti_windup,
        } = params;
        ArmControlConfig {
            period: supervisor.period,
            k_vj,
            k_o,
            control_point_spacing,
            touch_spacing,
            touch_capacity,
            touch_d,
            known: known.to_vec(),
            pinv_lambda,
            pinv_eps,
            f_on: supervisor.f_on,
            xd_error_limit,
            null_space,
            sensing,
            rate_command_limit,
            detour,
            force_compensation_limit,
            anti_windup,
        }
    }

    /// The arm's own parameters (everything but `period`, `f_on` and `known`).
    pub fn params(&self) -> ArmParams {
        ArmParams {
            k_vj: self.k_vj,
            k_o: self.k_o,
            control_point_spacing: self.control_point_spacing,
            touch_spacing: self.touch_spacing,
            touch_capacity: self.touch_capacity,
            touch_d: self.touch_d,
            pinv_lambda: self.pinv_lambda,
            pinv_eps: self.pinv_eps,
            xd_error_limit: self.xd_error_limit,
            null_space: self.null_space,
            sensing: self.sensing,
            rate_command_limit: self.rate_command_limit.clone(),
            detour: self.detour,
            force_compensation_limit: self.force_compensation_limit,
            anti_windup: self.anti_windup,
        }
    }
}
