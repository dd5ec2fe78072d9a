//! The `robot` stage of the compiler: `robot.kind`, the true and model masses, and the
//! manipulator of an arm scenario.
//!
//! What it is not: `[robot.arm]` itself is compiled in [`crate::scenario::arm`]; the robot's
//! controller is built by the `controller` stage, once the field and supervisor exist.

use crate::scenario::arm::{compile_arm, ArmSetup};
use crate::scenario::diagnostics::{positive, ScenarioError};
use crate::scenario::spec::{RobotKind, Spec};

/// The compiled `[robot]` table.
#[derive(Clone, Debug)]
pub(super) struct RobotPart {
    /// The manipulator, for `robot.kind = "arm"`.
    pub arm: Option<ArmSetup>,
    /// True mass (kg).
    pub mass: f64,
    /// Mass the controller's model uses (kg): `robot.model_mass`, else the true mass.
    pub model_mass: f64,
}

/// The `[robot]` table of the resolved spec `s`; a relative `robot.arm.urdf` is resolved
/// against `base_dir` when given.
pub(super) fn compile_robot(
    s: &Spec,
    base_dir: Option<&std::path::Path>,
) -> Result<RobotPart, ScenarioError> {
    let arm = match s.robot.kind {
        RobotKind::Arm => Some(compile_arm(s, base_dir)?),
        RobotKind::PointMass => {
            if s.robot.arm.is_some() {
                return Err(ScenarioError::invalid(
                    "robot.arm",
                    "[robot.arm] needs robot.kind = \"arm\"",
                ));
            }
            None
        }
    };
    positive("robot.mass", s.robot.mass)?;
    let model_mass = s.robot.model_mass.unwrap_or(s.robot.mass);
    positive("robot.model_mass", model_mass)?;
    Ok(RobotPart {
        arm,
        mass: s.robot.mass,
        model_mass,
    })
}
