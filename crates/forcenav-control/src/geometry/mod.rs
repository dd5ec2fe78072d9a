//! Planar shapes as data, with exact point queries: the one geometry of the obstacles, read by
//! the simulator as the true world and by the controller as its known map; and their 3-D
//! counterparts ([`Shape3`]) for the 3-D point robot.
//!
//! [`Shape`] is a disk, a capsule, a rounded box or a smooth union of shapes; [`PointQuery`]
//! (in the spirit of parry's `PointQuery`) gives the signed distance from a point and its
//! [`Projection`] (normal and closest surface point); [`Shape::gradient`] the signed distance
//! with its unnormalised gradient, and [`Shape::aabb`] a conservative bounding box. Every
//! shape is described by its signed distance function (sdf, metres, `> 0` outside, `< 0`
//! inside), and no query allocates: [`PointQuery::project`] is on the simulator's hot path
//! (about 10⁶ calls per scenario).
//!
//! In space, [`Shape3`] is a sphere, a capsule, a rounded box oriented by URDF roll–pitch–yaw
//! or a smooth union, with the same queries ([`PointQuery`]`<3>`, [`Projection3`],
//! [`Shape3::gradient`], [`Shape3::aabb`]) and the same smooth-min blend; the simulator's 3-D
//! world reads them.
//!
//! Who reads it: `forcenav_sim::world` builds the true world from these shapes (and
//! re-exports them as `forcenav_sim::world::shapes`), turning a point query into a contact
//! force; the potential-field baseline repels from the distance to the shapes of its known
//! map ([`crate::field::known`]). Here they are only data: which shapes are real and which
//! are believed is the caller's business, and the controller still reads no simulator state.
//!
//! What it is not: a collision-detection library (no shape–shape tests, no ray casts, no
//! broad phase — the simulator's is `forcenav_sim::world::broad`), and not the obstacle terms
//! β of the navigation function (5), which are [`crate::field::beta`]'s.

mod kernels;
mod shape;
mod shape3;

pub use kernels::smooth_min;
pub use shape::{PointQuery, Projection, Shape};
pub use shape3::{Projection3, Shape3};

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests3;
