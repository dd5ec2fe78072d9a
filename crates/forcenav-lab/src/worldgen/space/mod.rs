//! Random worlds in space (`--mix 3d`): the families of [`families`], placed at random, kept
//! when start and goal are clear of every obstacle and the voxel flood fill ([`reach`]) gives
//! one answer whatever the grid, and when the family allows that answer (an enclosed goal is
//! never reachable, a room's door and a slit always let it through).
//!
//! The base scenario is fig05-3d (built in): its controller, sensor and simulator settings,
//! with a horizon of [`HORIZON`] (a room's door can take minutes to find) — so that every run
//! ends by a named cause, not by running out of time.
//!
//! What it is not: the planar generator ([`super::generate`]), whose families and grid these
//! mirror.

pub mod families;
pub mod reach;

use forcenav_sim::scenario::Spec;
use forcenav_sim::world::shapes::Shape3;

use super::{draw, GeneratedWorld, Mix, WorldGenError, GENERATOR_VERSION, MAX_ATTEMPTS};

/// Version of the 3-D generator: a seed names the same world as long as this stays.
pub const SPACE_GENERATOR_VERSION: u32 = 1;

/// Least distance of start and goal from every obstacle (m), as the planar generator's.
pub const CLEARANCE: f64 = 0.02;

/// Clearance of the flood fill (m): the point robot passes where the signed distance is ≥ it.
pub const REACH_CLEARANCE: f64 = 1e-3;

/// Horizon of a random 3-D world's run (s).
pub const HORIZON: f64 = 1500.0;

/// Start and goal stay within this distance of the origin (m).
pub const POINT_LIMIT: f64 = 0.85;

/// The base of every 3-D world: fig05-3d.
pub fn base() -> Spec {
    let src = forcenav_sim::scenario::builtin("fig05-3d").expect("fig05-3d is built in");
    Spec::from_toml(src).expect("fig05-3d parses")
}

/// World `seed` of the `3d` mix on `base` (a 3-D scenario: [`base`] for the built-in one).
pub fn generate(base: &Spec, seed: u64) -> Result<GeneratedWorld, WorldGenError> {
    if base.start.len() != 3 {
        return Err(WorldGenError::Unsupported {
            name: base.name.clone(),
            reason: "--mix 3d draws worlds in space: the base scenario needs start and goal \
                     with three components (fig05-3d, the default)"
                .into(),
        });
    }
    let mut d = draw::Draw::new(seed);
    let family = Mix::Space.draw(&mut d);
    for attempt in 1..=MAX_ATTEMPTS {
        let Some(c) = families::candidate3(family, &mut d) else {
            continue;
        };
        if c.start.norm() > POINT_LIMIT || c.goal.norm() > POINT_LIMIT {
            continue;
        }
        let mut spec = base.clone();
        spec.name = format!("random-{}-{seed}", family.name());
        spec.start = vec![draw::q(c.start.x), draw::q(c.start.y), draw::q(c.start.z)];
        spec.goal = vec![draw::q(c.goal.x), draw::q(c.goal.y), draw::q(c.goal.z)];
        spec.world.obstacles = c.obstacles;
        spec.sim.horizon = spec.sim.horizon.max(HORIZON);
        let Ok(model) = spec.compile() else {
            continue;
        };
        let space = model
            .space
            .as_ref()
            .expect("a 3-D spec compiles to a model in space");
        let obstacles: &[Shape3] = &space.world.obstacles;
        let clear = |p| obstacles.iter().all(|o| o.signed_distance(p) >= CLEARANCE);
        if !clear(space.start) || !clear(space.goal) {
            continue;
        }
        let Some(reachable) = reach::connected(obstacles, space.start, space.goal, REACH_CLEARANCE)
        else {
            continue;
        };
        if !family.allows(reachable) {
            continue;
        }
        spec.description = format!(
            "random world (worldgen v{GENERATOR_VERSION}, 3-D v{SPACE_GENERATOR_VERSION}, mix 3d, seed {seed}): {}; goal {}",
            family.name(),
            if reachable { "reachable" } else { "not reachable" }
        );
        return Ok(GeneratedWorld {
            spec,
            family,
            reachable,
            narrowest_passage: None,
            seed,
            attempts: attempt,
            gap: c.gap,
        });
    }
    Err(WorldGenError::Exhausted {
        seed,
        family,
        attempts: MAX_ATTEMPTS,
    })
}
