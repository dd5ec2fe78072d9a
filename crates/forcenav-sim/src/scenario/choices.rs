//! The choice fields of a scenario file as unit enums (serde names as written in the file):
//! `robot.kind`, `robot.arm.null_space`, `robot.arm.anti_windup`, `field.kind` and the
//! `[controller]` options.
//!
//! What it is not: the controller's types; [`super::compile`] maps each choice onto
//! `forcenav_control`'s (with the parameters the option takes).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Declares a unit enum of a scenario file's choice field: serde names in snake_case, a
/// `Default`, and `as_str` giving the name as written.
macro_rules! choice {
    ($(#[$m:meta])* $name:ident { $($(#[$vm:meta])* $v:ident = $s:literal),+ $(,)? } default $d:ident) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
        pub enum $name {
            $($(#[$vm])* #[serde(rename = $s)] $v),+
        }
        impl $name {
            /// The name as written in a scenario file.
            pub fn as_str(self) -> &'static str {
                match self { $($name::$v => $s),+ }
            }
        }
        impl Default for $name {
            fn default() -> Self {
                $name::$d
            }
        }
        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

choice!(
    /// `robot.kind`.
    RobotKind {
        /// The point-mass mobile robot (Sec. 3.2).
        PointMass = "point_mass",
        /// A planar redundant manipulator (Sec. 3.4), configured in `[robot.arm]`.
        Arm = "arm",
    } default PointMass
);

choice!(
    /// `robot.arm.null_space`: the form of the null-space term (14).
    NullSpaceChoice {
        /// K_o ∂ln β/∂θ with its gain bounded so that the loop sampled at T is stable
        /// (K·L·T ≤ 1 < 2, paper-notes §2.16c).
        Bounded = "bounded",
        /// K_o ∂ln β/∂θ: the same direction as (14), scaled by 1/β (paper-notes §2.16a);
        /// unstable at 1 kHz within a few mm of a touched point (§2.16c).
        Log = "log",
        /// The literal K_o ∂β/∂θ of (14).
        Product = "product",
    } default Bounded
);

choice!(
    /// `robot.arm.anti_windup`: when `xd_error_limit` bounds ‖ẋ_d − ẋ‖ (12).
    AntiWindupChoice {
        /// Only while the reference is faster than the tip: a tip that runs ahead of its
        /// reference is braked, not followed (paper-notes §2.16e).
        LeadOnly = "lead_only",
        /// Always (paper-notes §2.16a).
        Symmetric = "symmetric",
    } default LeadOnly
);

choice!(
    /// `field.kind`: the navigation function.
    FieldChoice {
        /// φ = c γ: no prior knowledge of the obstacles.
        Quadratic = "quadratic",
        /// Koditschek–Rimon over the known obstacles: φ = c γ / (γ^κ + β)^{1/κ}, β of (5).
        KoditschekRimon = "koditschek_rimon",
        /// The paper's eq. (4) as printed: φ = c γ / exp(β^{1/κ}).
        PaperEq4 = "paper_eq4",
    } default Quadratic
);

choice!(
    /// `controller.speed_test`: the velocity condition of the exit guard (33b).
    SpeedTestChoice {
        /// ‖ẋ‖ below the hit speed, exact for a point mass (paper-notes §2.10).
        Simplified = "simplified",
        /// The strict bound of (30)–(32).
        Strict = "strict",
        /// V_nc = ½‖ẋ‖² + φ decreases across the switch (Theorem 4).
        Lyapunov = "lyapunov",
    } default Simplified
);

choice!(
    /// `controller.re_arm`: when the contact detector re-arms after an exit.
    ReArmChoice {
        /// After the force has been seen to fall below f_on (paper-notes §2.9).
        AfterRelease = "after_release",
        /// At once (the literal G_nc).
        Immediate = "immediate",
        /// After `controller.dwell_time` in free mode (paper-notes §2.9).
        Dwell = "dwell",
    } default AfterRelease
);

choice!(
    /// `controller.contact_recovery`: what the contact law does when the force is lost.
    RecoveryChoice {
        /// Re-approach along η, bounded integral, exit `contact_lost` after `lost_timeout`
        /// (paper-notes §2.11).
        Robust = "robust",
        /// The literal law (10).
        None = "none",
    } default Robust
);

choice!(
    /// `controller.curvature`: the normal-acceleration feed-forward on curved surfaces.
    CurvatureChoice {
        /// From the sensed normal's rotation rate (paper-notes §2.11e).
        Measured = "measured",
        /// The literal law (10).
        None = "none",
    } default Measured
);

choice!(
    /// `controller.slide_speed`: how the slide speed v_d of (10) follows the surface felt.
    SlideSpeedChoice {
        /// v_d(t) = min(σ_f v̄_d, √(a_max ρ̂)) from the force and the sensed normal's rotation
        /// rate (paper-notes §2.11f).
        Adaptive = "adaptive",
        /// The paper's constant v_d for the episode.
        Constant = "constant",
    } default Adaptive
);

choice!(
    /// `controller.reacquire`: what the contact law does while the force is lost.
    ReacquireChoice {
        /// Return to the last point where the force was sensed (paper-notes §2.11f).
        LastContact = "last_contact",
        /// The robust recovery's re-approach along the held η (§2.11), or nothing.
        None = "none",
    } default LastContact
);

choice!(
    /// `controller.cycles`: cycle detection across contact episodes.
    CycleChoice {
        /// Remember hit points; flip the slide sign once at a return with no decrease of φ,
        /// end the run `cycling` at a second (paper-notes §2.11g).
        Flip = "flip",
        /// No memory across episodes (the paper's automaton).
        None = "none",
    } default Flip
);

choice!(
    /// `controller.kind`: which controller drives the point mass (benchmarks compare them on
    /// the same sensor and physics).
    ControllerKindChoice {
        /// The hybrid velocity/force controller of the paper (every other `[controller]` key).
        Hybrid = "hybrid",
        /// Bug2 (Lumelsky & Stepanov 1987) with the contact law's sliding
        /// (`forcenav_control::baselines::bug2`).
        Bug2 = "bug2",
        /// Khatib's potential field (1986) over `field.known` — an oracle when the known map
        /// is the true world (`forcenav_control::baselines::potential`).
        PotentialField = "potential_field",
    } default Hybrid
);

choice!(
    /// `controller.slide_plane`: how the slide direction is chosen in space (paper-notes §2.20);
    /// not read in the plane.
    SlidePlaneChoice {
        /// The plane spanned by η and −∇φ at the hit, fixed for the episode and turned about
        /// η by π/`slide_planes` when a loop closes in it.
        Hit = "hit",
        /// Re-chosen at every sample: the tangent projection of −∇φ (stops at the minimum of φ
        /// on the surface; kept to be measured beside the default).
        Follow = "follow",
    } default Hit
);
