//! The obstacle shapes of the simulated world: [`forcenav_control::geometry`]'s shapes and
//! point queries, re-exported where the world's code reads them.
//!
//! These shapes are the simulator's *true* world geometry: the contact model asks them how far
//! the robot is from each obstacle, in which direction the surface normal points and where the
//! closest surface point lies, and turns that into a contact force. The controller never sees
//! the world's instances — on the robot side an obstacle is only known through the force
//! sensor, or as the controller's own copy in its known map. The types live in the controller
//! crate so that the world and the known map share one geometry (this crate depends on that
//! one, never the other way round).
//!
//! What it is not: a collision-detection library. There are no shape–shape tests and no ray
//! casts; only point queries ([`PointQuery`]) plus a conservative bounding box
//! ([`Shape::aabb`]) for culling (the broad phase over those boxes is [`super::broad`]).
//!
//! ```
//! use forcenav_control::math::vec2;
//! use forcenav_sim::world::shapes::{PointQuery, Shape};
//!
//! // A 1 m wall along the x axis, 5 cm thick on each side, ends rounded.
//! let wall = Shape::Capsule { a: vec2(0.0, 0.0), b: vec2(1.0, 0.0), radius: 0.05 };
//! let pr = wall.project(vec2(0.5, 0.25));
//! assert!((pr.signed_distance - 0.20).abs() < 1e-12);
//! assert_eq!(pr.normal, vec2(0.0, 1.0));
//! ```

pub use forcenav_control::geometry::{
    smooth_min, PointQuery, Projection, Projection3, Shape, Shape3,
};
