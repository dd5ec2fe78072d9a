//! Seeded random worlds for the planar 3-link arm (the `arm` mix):
//! fig12-arm-disk-pi's arm, start pose, gains and settings with the disk and the Π moved,
//! resized and rotated, extra disks and capsules, goals near the edge of reach and near the
//! base, obstacles a link meets before the tip, and an enclosed goal (`families`).
//!
//! [`generate`](super::generate) with [`Mix::Arm`](super::Mix) keeps everything of the base
//! but `name`, `description`, `goal` and `world.obstacles`, draws a family from the mix, then a
//! goal and the obstacles, and checks the draw:
//!
//! - every obstacle's bounding box within [`OBSTACLE_LIMIT`](super::OBSTACLE_LIMIT) of the
//!   origin, and at least [`CLEARANCE`](super::CLEARANCE) (2 cm) from every link of the arm at
//!   the start configuration and from the goal;
//! - the world compiles, the arm validation included (goal within reach, nothing over the
//!   base or a link at the start, some configuration placing the tip at the goal with every
//!   link clear), so every world passes `forcenav validate --strict`;
//! - reachability in joint space ([`reach`]): the over- and under-approximating flood fills
//!   over the 1° joint grid agree ([`reach::JointReach::decided`]); a world they disagree on
//!   is redrawn, and an enclosed-goal world must be unreachable.
//!
//! A draw that fails a check is replaced by the next draw from the same stream (at most
//! [`MAX_ATTEMPTS`]), so the world depends on the seed alone.
//!
//! What it is not: a runner, and not the point-mass generator (`worldgen`'s own families).

pub(crate) mod families;
pub mod reach;

use forcenav_control::math::Vec2;

use super::draw::Draw;
use super::{inside, GeneratedWorld, Mix, WorldGenError, MAX_ATTEMPTS};
use forcenav_sim::scenario::{RobotKind, ScenarioError, Spec};

/// Version of the arm mix: bumped whenever an arm world seed would give a different world.
/// Version 2: the same worlds as version 1 with `sim.horizon` raised to [`ARM_HORIZON`].
pub const ARM_GENERATOR_VERSION: u32 = 2;

/// The horizon of a generated arm world (s), at least: fig12's 100 s is the paper's run
/// (converged at 52 s); a generated world may need joint-space detours round obstacles the
/// arm has to find by touch, at 5 cm/s, and a final approach after each (paper-notes
/// §2.16f, "Horizon", for how many runs 100 s cuts short). The mobile mix's horizon is
/// 300 s as well.
pub const ARM_HORIZON: f64 = 300.0;

/// The arm world of seed `seed`, in the arm scenario `base`'s settings (fig12-arm-disk-pi's,
/// for the command line and the sweeps that name it).
///
/// The base must be a 3-link arm scenario.
pub(crate) fn generate(base: &Spec, seed: u64) -> Result<GeneratedWorld, WorldGenError> {
    let unsupported = |reason: String| WorldGenError::Unsupported {
        name: base.name.clone(),
        reason,
    };
    if base.robot.kind != RobotKind::Arm {
        return Err(unsupported(
            "the arm mix is for the arm (robot.kind = \"arm\"); use mix = \"default\" for the point mass"
                .into(),
        ));
    }
    let model = base.compile().map_err(|source| WorldGenError::Base {
        name: base.name.clone(),
        source,
    })?;
    let arm = model
        .arm
        .as_ref()
        .expect("an arm scenario compiles to an arm");
    let n = arm.true_model.n_links();
    if n != 3 {
        return Err(unsupported(format!(
            "the arm mix is drawn around fig12's 3-link arm; this arm has {n} links"
        )));
    }
    let mut joints = vec![Vec2::zeros(); n + 1];
    arm.true_model.joint_positions_into(&arm.q0, &mut joints);
    let pose = families::Pose {
        joints,
        link_radius: arm.link_radius,
        reach: arm.true_model.reach(),
    };
    let mix = Mix::Arm;
    let mut d = Draw::new(seed);
    let family = mix.draw(&mut d);
    for attempt in 1..=MAX_ATTEMPTS {
        let Some(c) = families::candidate(family, &mut d, &pose) else {
            continue;
        };
        let mut spec = base.clone();
        spec.name = format!("random-{}-{seed}", family.name());
        spec.goal = vec![c.goal.x, c.goal.y];
        spec.world.obstacles = c.obstacles;
        spec.sim.horizon = spec.sim.horizon.max(ARM_HORIZON);
        if !inside(&spec) {
            continue;
        }
        // A draw the arm validation refuses (a goal with no clear configuration, an obstacle
        // over the base or a link) is redrawn; any other error is the generator's.
        let model = match spec.compile() {
            Ok(m) => m,
            Err(ScenarioError::Invalid { field, .. })
                if field == "goal" || field.starts_with("world.obstacles[") =>
            {
                continue;
            }
            Err(source) => {
                return Err(WorldGenError::Compile {
                    seed,
                    family,
                    source,
                })
            }
        };
        let Some(reachable) = joint_reach(&model).decided() else {
            continue;
        };
        if !family.allows(reachable) {
            continue;
        }
        spec.description = describe(family, seed, reachable);
        return Ok(GeneratedWorld {
            spec,
            family,
            reachable,
            narrowest_passage: None,
            seed,
            attempts: attempt,
            gap: None,
        });
    }
    Err(WorldGenError::Exhausted {
        seed,
        family,
        attempts: MAX_ATTEMPTS,
    })
}

/// The one-line description: family, seed, reachability.
fn describe(family: super::Family, seed: u64, reachable: bool) -> String {
    format!(
        "random arm world (worldgen arm v{ARM_GENERATOR_VERSION}, mix arm, seed {seed}): {}; goal {}",
        family.name(),
        if reachable {
            "reachable"
        } else {
            "not reachable"
        }
    )
}

/// The arm world's comment lines after the first: reachability and how it was decided, the
/// clearance of the draw, the attempts.
pub(crate) fn header(world: &GeneratedWorld) -> String {
    format!(
        "# goal reachable: {} (flood fill over a 1-degree grid of the three joints from the start \
         configuration, links as capsules of robot.arm.link_radius; a goal cell's tip within {:.0} mm \
         of the goal; the over- and under-approximating fills agree, so the answer holds for \
         continuous motions too)\n\
         # every obstacle >= {:.1} mm from every link at the start and from the goal; drawn in {} \
         attempt(s)\n\n",
        if world.reachable { "yes" } else { "no" },
        reach::GOAL_TOL * 1e3,
        super::CLEARANCE * 1e3,
        world.attempts
    )
}

/// The joint-space fill ([`reach::joint_reach`]) of a compiled 3-link arm world, with its
/// true arm's link lengths, link radius and start configuration.
///
/// # Panics
/// If `model` is not a 3-link arm world.
pub fn joint_reach(model: &forcenav_sim::Model) -> reach::JointReach {
    let arm = model.arm.as_ref().expect("an arm world");
    let lengths: Vec<f64> = arm.true_model.links().iter().map(|l| l.length).collect();
    reach::joint_reach(
        &model.world.obstacles,
        &lengths,
        arm.link_radius,
        &arm.q0,
        model.goal,
    )
}
