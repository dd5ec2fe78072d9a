//! The one math module of forcenav: fixed-size nalgebra types under short names.
//!
//! Everything in the plane is a [`Vec2`] (metres, metres per second, newtons — SI throughout,
//! right-handed frame, angles in radians). Nothing here allocates.
//!
//! What it is not: no algorithm of the scheme lives here, only types and the three planar
//! helpers every module needs (R(90°), the 2-D cross product, a finiteness test).

pub use nalgebra::{
    DMatrix, DVector, Matrix2, Matrix3, Matrix4, SMatrix, SVector, Vector2, Vector3, Vector4,
};

/// A point or vector in the plane (x, y).
pub type Vec2 = Vector2<f64>;
/// A 2×2 matrix (e.g. the robot's task-space inertia M).
pub type Mat2 = Matrix2<f64>;

/// Builds a [`Vec2`] from its two components.
///
/// ```
/// let v = forcenav_control::math::vec2(3.0, 4.0);
/// assert_eq!(v.norm(), 5.0);
/// ```
#[inline]
pub fn vec2(x: f64, y: f64) -> Vec2 {
    Vec2::new(x, y)
}

/// Rotates `v` by +90° (counter-clockwise): R(90°) v = (−v_y, v_x).
///
/// Used to build the tangent τ = s·R(90°)η of the constraint frame, so that [η, τ] ∈ SO(2)
/// for s = +1 (paper, Sec. 3.2).
///
/// ```
/// use forcenav_control::math::{rot90, vec2};
/// assert_eq!(rot90(vec2(1.0, 0.0)), vec2(0.0, 1.0));
/// ```
#[inline]
pub fn rot90(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// 2-D cross product (the z component of a × b).
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// True when both components are finite.
#[inline]
pub fn is_finite(v: Vec2) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

/// A point or vector in space (x, y, z): the 3-D counterpart of [`Vec2`], for the 3-D
/// obstacles of [`crate::geometry::Shape3`] and the 3-D point robot (metres, SI, right-handed
/// frame).
pub type Vec3 = Vector3<f64>;

/// Builds a [`Vec3`] from its three components.
///
/// ```
/// let v = forcenav_control::math::vec3(2.0, 3.0, 6.0);
/// assert_eq!(v.norm(), 7.0);
/// ```
#[inline]
pub fn vec3(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x, y, z)
}
