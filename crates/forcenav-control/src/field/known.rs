//! The robot's known map as shapes: every kind of obstacle a world can hold (disk, capsule,
//! rounded box, smooth union), with its signed distance and gradient.
//!
//! What it is for: the potential-field baseline ([`crate::baselines::potential`]) repels from
//! the distance to each *known* shape, so its map must be able to hold whatever the world
//! holds (a benchmark copies the world into `field.known`; the map is then the controller's
//! own data, and the controller still reads no simulator geometry). A known shape is a
//! [`crate::geometry::Shape`], the very type the simulator builds its true world from, so
//! the two cannot disagree on a formula: [`KnownShape::gradient`] is the signed distance and
//! its gradient, a touched point of the map is a disk of radius 0, and a group is a smooth
//! union.
//!
//! What it is not: the obstacle terms β of the navigation function (5) — those are
//! [`super::beta`]'s, for points and disks only — and it is never the true world.
//! Nothing here allocates per query.

/// One shape of the robot's known map: the geometry's [`Shape`](crate::geometry::Shape).
///
/// ```
/// use forcenav_control::field::KnownShape;
/// use forcenav_control::math::vec2;
/// let wall = KnownShape::Capsule { a: vec2(0.0, 0.0), b: vec2(1.0, 0.0), radius: 0.05 };
/// let (d, g) = wall.gradient(vec2(0.5, 0.25));
/// assert!((d - 0.2).abs() < 1e-15 && g == vec2(0.0, 1.0));
/// ```
pub type KnownShape = crate::geometry::Shape;
