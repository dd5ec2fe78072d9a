//! The one math module of forcenav: fixed-size nalgebra types under short names.
//!
//! Everything in the plane is a [`Vec2`], everything in space a [`Vec3`], and the code that is
//! written once over the dimension uses [`VecN`]`<D>` for D ∈ {2, 3} (metres, metres per
//! second, newtons — SI throughout, right-handed frame, angles in radians). Nothing here
//! allocates.
//!
//! The dimension-generic code needs only two operations that depend on the dimension, both
//! here: the slide tangent of the contact frame ([`slide_tangent`]: R(90°)η in the plane,
//! normalize(n × η) in space) and the angle of a vector in the slide plane
//! ([`in_slide_plane`]). In the plane both are the planar formulas, bit for bit.
//!
//! What it is not: no algorithm of the scheme lives here, only types and the small helpers
//! every module needs (R(90°), the 2-D cross product, a finiteness test, the two above).

pub use nalgebra::{
    DMatrix, DVector, Matrix2, Matrix3, Matrix4, SMatrix, SVector, Vector2, Vector3, Vector4,
};

/// A point or vector in the plane (x, y).
pub type Vec2 = Vector2<f64>;
/// A point or vector in space (x, y, z).
pub type Vec3 = Vector3<f64>;
/// A point or vector of the task space of dimension D (2: the plane, 3: space).
pub type VecN<const D: usize> = SVector<f64, D>;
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

/// True when every component is finite (any dimension).
#[inline]
pub fn all_finite<const D: usize>(v: &VecN<D>) -> bool {
    v.iter().all(|c| c.is_finite())
}

/// The dimensions forcenav's dimension-generic code is written for: 2 and 3. Evaluated at
/// compile time wherever it is referenced, so that another dimension does not compile.
pub struct Dim<const D: usize>;

impl<const D: usize> Dim<D> {
    /// `()` for D ∈ {2, 3}; a compile-time error otherwise.
    pub const CHECK: () = assert!(D == 2 || D == 3, "forcenav supports D = 2 and D = 3");
}

/// The +z axis: the normal of the slide plane in the plane, where the slide plane is the
/// plane itself (so that R(90°)η = ẑ × η).
pub const Z_AXIS: Vec3 = Vec3::new(0.0, 0.0, 1.0);

/// The positive slide tangent of the contact frame (paper Sec. 3.2, and paper-notes §2.20
/// for space): in the plane R(90°)η, so that τ = s·R(90°)η; in space normalize(n × η),
/// with n the normal of the slide plane fixed at the hit (the tangent of the surface's
/// intersection with that plane, counter-clockwise about n). In the plane `n` is not read.
///
/// ```
/// use forcenav_control::math::{slide_tangent, vec2, vec3, Z_AXIS};
/// assert_eq!(slide_tangent(&Z_AXIS, &vec2(1.0, 0.0)), vec2(0.0, 1.0));
/// let t = slide_tangent(&vec3(0.0, 1.0, 0.0), &vec3(0.0, 0.0, 1.0));
/// assert_eq!(t, vec3(1.0, 0.0, 0.0));
/// ```
#[inline(always)]
pub fn slide_tangent<const D: usize>(n: &Vec3, eta: &VecN<D>) -> VecN<D> {
    let () = Dim::<D>::CHECK;
    let mut t = VecN::<D>::zeros();
    if D == 2 {
        t[0] = -eta[1];
        t[1] = eta[0];
    } else {
        let c = n.cross(&Vec3::new(eta[0], eta[1], eta[2]));
        let c = c / c.norm();
        t[0] = c.x;
        t[1] = c.y;
        t[2] = c.z;
    }
    t
}

/// The in-plane coordinates of `v` in the slide plane of normal `n`: in the plane `v` itself
/// (bit for bit); in space (v·e₁, v·e₂) in the right-handed basis (e₁, e₂, n) of
/// [`plane_basis`]. Angles measured from them turn counter-clockwise about n, as
/// [`slide_tangent`] does.
#[inline(always)]
pub fn in_slide_plane<const D: usize>(n: &Vec3, v: &VecN<D>) -> Vec2 {
    let () = Dim::<D>::CHECK;
    if D == 2 {
        Vec2::new(v[0], v[1])
    } else {
        let (e1, e2) = plane_basis(n);
        let v = Vec3::new(v[0], v[1], v[2]);
        Vec2::new(v.dot(&e1), v.dot(&e2))
    }
}

/// A right-handed orthonormal basis (e₁, e₂) of the plane of unit normal `n` (e₁ × e₂ = n),
/// chosen deterministically: e₁ is the world axis least aligned with n, made orthogonal to it.
///
/// ```
/// use forcenav_control::math::{plane_basis, Z_AXIS, vec3};
/// let (e1, e2) = plane_basis(&Z_AXIS);
/// assert_eq!((e1, e2), (vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0)));
/// ```
#[inline]
pub fn plane_basis(n: &Vec3) -> (Vec3, Vec3) {
    let a = least_aligned_axis(n);
    let e1 = a - n * n.dot(&a);
    let e1 = e1 / e1.norm();
    (e1, n.cross(&e1))
}

/// The world axis least aligned with `v`: z, x or y, first in that order on a tie (so that a
/// horizontal `v` gives z, and z gives x).
#[inline]
pub fn least_aligned_axis(v: &Vec3) -> Vec3 {
    let (ax, ay, az) = (v.x.abs(), v.y.abs(), v.z.abs());
    if az <= ax && az <= ay {
        Vec3::z()
    } else if ax <= ay {
        Vec3::x()
    } else {
        Vec3::y()
    }
}

/// Orients a plane normal canonically: n or −n, whichever has its first non-zero component
/// among (z, y, x) positive. A plane through the z axis's normal is then +ẑ, so that the slide
/// sign of space is the planar one in a planar world.
#[inline]
pub fn canonical_normal(n: Vec3) -> Vec3 {
    let key = if n.z != 0.0 {
        n.z
    } else if n.y != 0.0 {
        n.y
    } else {
        n.x
    };
    if key < 0.0 {
        -n
    } else {
        n
    }
}

/// Embeds a task-space vector in space: (x, y) ↦ (x, y, 0); (x, y, z) unchanged.
#[inline(always)]
pub fn to_space<const D: usize>(v: &VecN<D>) -> Vec3 {
    let () = Dim::<D>::CHECK;
    if D == 2 {
        Vec3::new(v[0], v[1], 0.0)
    } else {
        Vec3::new(v[0], v[1], v[2])
    }
}

/// The task-space vector of a vector in space: its first D components.
#[inline(always)]
pub fn from_space<const D: usize>(v: &Vec3) -> VecN<D> {
    let () = Dim::<D>::CHECK;
    VecN::<D>::from_fn(|i, _| v[i])
}

/// The normal of the slide plane fixed at a hit in space (paper-notes §2.20): the plane
/// spanned by the sensed normal η and the downhill direction −∇φ, n = η × (−∇φ) normalised
/// and oriented by [`canonical_normal`]. Where −∇φ is parallel to η (|η × ∇φ| ≤
/// `tie_tol`·‖∇φ‖, the tie of the planar rule) that plane is not defined, and the plane
/// through η and the world axis least aligned with η is taken instead (z first: a horizontal
/// hit in a planar world gives n = +ẑ, the planar rule).
///
/// ```
/// use forcenav_control::math::{slide_plane_normal, vec3, Z_AXIS};
/// // A hit on a wall facing −x with the goal up and behind: the slide plane is vertical.
/// let n = slide_plane_normal(1e-9, &vec3(0.3, 0.0, -1.0), &vec3(-1.0, 0.0, 0.0));
/// assert_eq!(n, vec3(0.0, 1.0, 0.0));
/// // In the plane z = 0 the slide plane is the plane itself.
/// assert_eq!(slide_plane_normal(1e-9, &vec3(-0.5, -1.0, 0.0), &vec3(-1.0, 0.0, 0.0)), Z_AXIS);
/// ```
#[inline]
pub fn slide_plane_normal<const D: usize>(tie_tol: f64, grad: &VecN<D>, eta: &VecN<D>) -> Vec3 {
    let (g, e) = (to_space(grad), to_space(eta));
    let c = e.cross(&(-g));
    let n = if c.norm() > tie_tol * g.norm() && c.norm() > 0.0 {
        c / c.norm()
    } else {
        let a = least_aligned_axis(&e);
        let m = a - e * e.dot(&a);
        m / m.norm()
    };
    canonical_normal(n)
}

/// Turns the unit vector `n` by `angle` (rad) about the unit axis `axis` (Rodrigues), and
/// re-normalises it: how the slide plane of space is turned about the sensed normal when a
/// loop closes in it (paper-notes §2.20).
#[inline]
pub fn turn_about(n: &Vec3, axis: &Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    let r = n * c + axis.cross(n) * s + axis * (axis.dot(n) * (1.0 - c));
    r / r.norm()
}
