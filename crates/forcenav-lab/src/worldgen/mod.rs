//! Seeded random worlds: scenario files in the unit-disk workspace drawn from a fixed mix of
//! families (clutter, U-shapes, rooms, narrow gaps, …), each with whether its goal is
//! reachable (`forcenav world random`, and the `[worlds]` block of a sweep).
//!
//! [`generate`] takes a base scenario (its robot, stiffness, workspace, field, controller,
//! sensor and sim settings are kept) and a world seed, draws a [`Family`] from the [`Mix`],
//! then a start, a goal and the obstacles, and checks them on the compiled world:
//!
//! - everything lies inside the workspace: obstacles' bounding boxes within
//!   [`OBSTACLE_LIMIT`] of the origin, start and goal within [`POINT_LIMIT`];
//! - start and goal are at signed distance `≥` [`CLEARANCE`] (2 cm) from every obstacle;
//! - reachability: a flood fill ([`reach`]) on a 0.5 mm grid over the points at signed
//!   distance `≥` [`REACH_CLEARANCE`] (1 mm) from every obstacle and from the workspace
//!   circle. A passage of width `w` between two obstacles is open at that clearance when
//!   `w ≥ 2 mm`; no world is emitted whose narrowest passage is within 1 mm of that, i.e.
//!   of width 1–3 mm: the fill also runs at clearances [`AMBIGUITY_CLEARANCES`] = 0.1 and
//!   1.5 mm, and a world where the three answers differ is ambiguous and redrawn. On the
//!   grid, a strip of free points wider than a cell diagonal (0.71 mm) always holds a
//!   4-connected path, so a passage wider than 1 mm is open at 0.1 mm (strip ≥ 0.8 mm) and
//!   one narrower than 3 mm is shut at 1.5 mm: both cases are caught. (Passages of 3 to
//!   about 3.7 mm may look shut at 1.5 mm on the grid and are redrawn too.)
//!
//! A draw that fails a check is replaced by the next draw from the same stream, so the result
//! depends on the seed alone. Every emitted number is computed from the ChaCha8 stream with
//! `+ − × ÷ √` only and rounded to 0.1 mm ([`draw`]), so the same seed gives the same file on
//! every platform. (The checks query the compiled shapes, whose rounded boxes evaluate
//! `sin_cos` of the emitted angle; a libm difference could change a check's outcome only for a
//! query within ~10⁻¹⁶ m of its threshold.)
//!
//! | module | what |
//! |---|---|
//! | [`mix`] | [`Mix`], [`Family`] and the default mix's weights |
//! | `families` | one generator per family (start, goal, obstacles) |
//! | [`draw`] | the seeded draws and exact plane geometry, rounding |
//! | [`reach`] | the flood fill and the narrowest passage |
//! | [`emit`] | the scenario file with its comment header |
//! | [`arm`] | the `arm` mix: worlds for the 3-link arm, reachability in joint space |
//!
//! What it is not: a runner. Whether the controller reaches a reachable goal is what a run
//! (or a sweep over these worlds) measures.

pub mod arm;
pub mod draw;
pub mod emit;
mod families;
pub mod mix;
pub mod reach;
pub mod space;

use forcenav_control::math::{vec2, Vec2};

pub use emit::{to_toml, to_toml_from};
pub use mix::{Family, Mix};

use forcenav_sim::scenario::{ScenarioError, Spec};
use forcenav_sim::world::shapes::PointQuery;

/// Version of the generator: bumped whenever a seed would give a different world.
pub const GENERATOR_VERSION: u32 = 1;

/// Minimum signed distance of start and goal from every obstacle (m).
pub const CLEARANCE: f64 = 0.02;

/// Start and goal lie within this distance of the origin (m).
pub const POINT_LIMIT: f64 = 0.85;

/// Every obstacle's bounding box lies within this distance of the origin (m).
pub const OBSTACLE_LIMIT: f64 = 0.95;

/// Clearance of the recorded reachability (m): the fill is over points at signed distance
/// `≥ 1 mm` from every obstacle.
pub const REACH_CLEARANCE: f64 = 1e-3;

/// Clearances of the ambiguity check (m): a world is redrawn unless the fill agrees at
/// 0.1 mm, 1 mm and 1.5 mm (any passage 1–3 mm wide makes the answers differ).
pub const AMBIGUITY_CLEARANCES: [f64; 2] = [1e-4, 1.5e-3];

/// Draws per world before [`generate`] gives up.
pub const MAX_ATTEMPTS: u32 = 10_000;

/// Resolution of the narrowest-passage bisection, in clearance (m): widths to 0.1 mm.
const BOTTLENECK_TOL: f64 = 5e-5;

/// Why no world could be generated.
#[derive(Debug, thiserror::Error)]
pub enum WorldGenError {
    /// The base scenario does not compile.
    #[error("base scenario {name}: {source}")]
    Base {
        /// The base's name.
        name: String,
        /// The compile error.
        source: ScenarioError,
    },
    /// The base scenario is not one a random world can be put in.
    #[error("base scenario {name}: {reason}")]
    Unsupported {
        /// The base's name.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A generated world did not compile (a bug in the generator).
    #[error("world seed {seed} ({family}): the generated world does not compile: {source}")]
    Compile {
        /// World seed.
        seed: u64,
        /// Family drawn.
        family: Family,
        /// The compile error.
        source: ScenarioError,
    },
    /// Every draw failed a check.
    #[error("world seed {seed} ({family}): no draw of {attempts} passed the checks")]
    Exhausted {
        /// World seed.
        seed: u64,
        /// Family drawn.
        family: Family,
        /// Draws tried.
        attempts: u32,
    },
}

/// One generated world.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedWorld {
    /// The scenario: the base with `name`, `description`, `start`, `goal` and
    /// `world.obstacles` replaced.
    pub spec: Spec,
    /// The family drawn.
    pub family: Family,
    /// Whether the goal is reachable through points at signed distance `≥ 1 mm` from every
    /// obstacle ([`REACH_CLEARANCE`]), on a 0.5 mm grid.
    pub reachable: bool,
    /// Width (m) of the narrowest passage on the widest start–goal route: twice the largest
    /// clearance at which the fill still connects them, to 0.1 mm, capped at `2 ×`
    /// [`CLEARANCE`] = 4 cm (start and goal are only guaranteed that much room); `None` when
    /// the goal is not reachable.
    pub narrowest_passage: Option<f64>,
    /// The world seed.
    pub seed: u64,
    /// Draws it took (the first that passed every check).
    pub attempts: u32,
    /// The width (m) of the designed gap, for the `narrow_gap` family (surface to surface,
    /// computed from the emitted numbers).
    pub gap: Option<f64>,
}

/// The seed of world `index` of a `[worlds]` block whose `seed` is `sweep_seed`.
///
/// SplitMix64's finaliser applied twice (to the sweep seed, then to that plus the index), so
/// neighbouring indices and neighbouring sweep seeds give unrelated world seeds.
pub fn world_seed(sweep_seed: u64, index: u64) -> u64 {
    splitmix64(splitmix64(sweep_seed).wrapping_add(index))
}

/// SplitMix64 (Steele, Lea & Flood 2014): one step of the generator, as a mixing function.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The family world seed `seed` gets in `mix` (the first draw of its stream; what
/// [`generate`] builds is of this family).
pub fn family(seed: u64, mix: Mix) -> Family {
    mix.draw(&mut draw::Draw::new(seed))
}

/// What a family's generator draws: start, goal, obstacles and the designed gap, if any.
pub(crate) struct Candidate {
    pub(crate) start: Vec2,
    pub(crate) goal: Vec2,
    pub(crate) obstacles: Vec<forcenav_sim::scenario::ObstacleSpec>,
    pub(crate) gap: Option<f64>,
}

/// The world of seed `seed` drawn from `mix`, in `base`'s settings.
///
/// Deterministic: the same `base`, `seed` and `mix` give the same world on every platform.
/// For [`Mix::Default`] the base must be a point-mass scenario whose workspace radius is at
/// least 1 m; for [`Mix::Arm`] a 3-link arm scenario ([`arm`]).
pub fn generate(base: &Spec, seed: u64, mix: Mix) -> Result<GeneratedWorld, WorldGenError> {
    if mix == Mix::Arm {
        return arm::generate(base, seed);
    }
    if mix == Mix::Space {
        return space::generate(base, seed);
    }
    if base.robot.kind != forcenav_sim::scenario::RobotKind::PointMass {
        return Err(WorldGenError::Unsupported {
            name: base.name.clone(),
            reason: "random worlds are for the point-mass robot (robot.kind = \"point_mass\")"
                .into(),
        });
    }
    if base.world.workspace.radius < 1.0 {
        return Err(WorldGenError::Unsupported {
            name: base.name.clone(),
            reason: format!(
                "random worlds fill the unit disk: world.workspace.radius must be ≥ 1 m, found {}",
                base.world.workspace.radius
            ),
        });
    }
    base.compile().map_err(|source| WorldGenError::Base {
        name: base.name.clone(),
        source,
    })?;
    let mut d = draw::Draw::new(seed);
    let family = mix.draw(&mut d);
    for attempt in 1..=MAX_ATTEMPTS {
        let Some(c) = families::candidate(family, &mut d) else {
            continue;
        };
        let mut spec = base.clone();
        spec.name = format!("random-{}-{seed}", family.name());
        spec.start = vec![c.start.x, c.start.y];
        spec.goal = vec![c.goal.x, c.goal.y];
        spec.world.obstacles = c.obstacles;
        if !inside(&spec) {
            continue;
        }
        let model = spec.compile().map_err(|source| WorldGenError::Compile {
            seed,
            family,
            source,
        })?;
        let obstacles = &model.world.obstacles;
        let clear = |p: Vec2| obstacles.iter().all(|o| o.signed_distance(p) >= CLEARANCE);
        if !clear(model.start) || !clear(model.goal) {
            continue;
        }
        let mut fs = reach::FreeSpace::new(obstacles, model.world.workspace_radius, CLEARANCE);
        let reachable = fs.connected(model.start, model.goal, REACH_CLEARANCE);
        if AMBIGUITY_CLEARANCES
            .iter()
            .any(|&t| fs.connected(model.start, model.goal, t) != reachable)
        {
            continue;
        }
        if !family.allows(reachable) {
            continue;
        }
        let narrowest_passage = if reachable {
            fs.bottleneck(
                model.start,
                model.goal,
                AMBIGUITY_CLEARANCES[1],
                BOTTLENECK_TOL,
            )
            .map(|t| 2.0 * t)
        } else {
            None
        };
        spec.description = describe(family, seed, mix, reachable, narrowest_passage, c.gap);
        return Ok(GeneratedWorld {
            spec,
            family,
            reachable,
            narrowest_passage,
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

/// Whether start, goal and every obstacle's bounding box lie inside the limits.
fn inside(spec: &Spec) -> bool {
    let n = |p: &[f64]| (p[0] * p[0] + p[1] * p[1]).sqrt();
    if n(&spec.start) > POINT_LIMIT || n(&spec.goal) > POINT_LIMIT {
        return false;
    }
    spec.world.obstacles.iter().all(|o| {
        let (lo, hi) = o.to_shape().aabb();
        [lo, hi, vec2(lo.x, hi.y), vec2(hi.x, lo.y)]
            .iter()
            .all(|c| n(&[c.x, c.y]) <= OBSTACLE_LIMIT)
    })
}

/// The one-line description: family, seed, reachability, narrowest passage.
fn describe(
    family: Family,
    seed: u64,
    mix: Mix,
    reachable: bool,
    narrowest: Option<f64>,
    gap: Option<f64>,
) -> String {
    let mut s = format!(
        "random world (worldgen v{GENERATOR_VERSION}, mix {}, seed {seed}): {}; goal {}",
        mix.name(),
        family.name(),
        if reachable {
            "reachable"
        } else {
            "not reachable"
        }
    );
    if let Some(w) = narrowest {
        s += &format!(
            ", narrowest passage {}",
            emit::passage_text(w, 2.0 * CLEARANCE)
        );
    }
    if let Some(g) = gap {
        s += &format!(", designed gap {:.1} mm", g * 1e3);
    }
    s
}
