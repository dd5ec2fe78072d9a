//! The obstacle terms of β (eq. 5): one kernel for their value, gradient and Hessian.
//!
//! What it is for: every factor of β — the paper's point term β_co, its disk generalisation
//! and the corrected boundary term β_c0 (paper-notes, misprint 1) — has the same form
//! f(b) = 1 − λ s/(s + 1), s = (b − d²)⁴ where b < d² (else 1), λ = (1 + d⁸)/d⁸, in a
//! "squared clearance" b whose gradient and Hessian are simple. This module computes b for
//! each kind of obstacle ([`KnownObstacle`], [`Boundary`]) and f, f′, f″ once (the kernel),
//! and multiplies factors together by the product rule ([`BetaProduct`],
//! [`BetaProductHessian`]). The navigation field ([`crate::field::Field`]) and the arm's
//! null-space term ([`crate::arm_control`]) both build β from these pieces.
//!
//! What it is not: it does not combine β with γ into φ (that is [`crate::field`]), and it
//! knows nothing of the true world: the obstacles are the robot's prior map. Nothing here
//! allocates.

use crate::math::{Mat2, Vec2};

/// One known obstacle term of β (eq. 5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KnownObstacle {
    /// The paper's β_co: a point x_o felt within distance `d`.
    Point {
        /// Obstacle point x_o (m).
        center: Vec2,
        /// Influence distance d (m), > 0.
        d: f64,
    },
    /// A known disk: the paper's formula with ‖x − x_o‖² − r² in place of ‖x − x_o‖²
    /// (paper-notes, decided choices). β = 0 on the circle, < 0 inside.
    Disk {
        /// Centre (m).
        center: Vec2,
        /// Radius r (m), > 0.
        radius: f64,
        /// Influence parameter d (m), > 0: felt within √(r² + d²) of the centre.
        d: f64,
    },
}

/// The workspace boundary as obstacle 0: the disk ‖x‖ ≤ R centred at the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary {
    /// Workspace radius R (m).
    pub radius: f64,
    /// Influence parameter d (m): the term is active where R² − ‖x‖² < d².
    pub d: f64,
}

/// The squared clearance b of one factor at a point, with its gradient ∇b and the scale h
/// of its Hessian ∇²b = h·I (h = 2 for the obstacle terms, −2 for the boundary), and the
/// factor's influence parameter d.
#[derive(Clone, Copy, Debug)]
struct Clearance {
    b: f64,
    db: Vec2,
    hb: f64,
    d: f64,
}

/// f(b) = 1 − λ s/(s + 1) with its first two derivatives in b (f″ only when `HESSIAN`,
/// else 0), or None where b ≥ d² (f = 1, f′ = f″ = 0). The one kernel of every term.
#[inline]
fn kernel<const HESSIAN: bool>(b: f64, d: f64) -> Option<(f64, f64, f64)> {
    let d2 = d * d;
    if b >= d2 {
        return None;
    }
    let d8 = d2 * d2 * d2 * d2;
    let lambda = (1.0 + d8) / d8;
    let e = b - d2;
    let e2 = e * e;
    let s = e2 * e2;
    let ds = 4.0 * e2 * e;
    let sp1 = s + 1.0;
    let f = 1.0 - lambda * s / sp1;
    // f' = −λ s'/(s+1)², f'' = −λ (s''/(s+1)² − 2 s'²/(s+1)³), s'' = 12 e².
    let f1 = -lambda * ds / (sp1 * sp1);
    let f2 = if HESSIAN {
        let dds = 12.0 * e2;
        -lambda * (dds / (sp1 * sp1) - 2.0 * ds * ds / (sp1 * sp1 * sp1))
    } else {
        0.0
    };
    Some((f, f1, f2))
}

impl Clearance {
    /// The factor and its gradient.
    #[inline]
    fn term(self) -> (f64, Vec2) {
        match kernel::<false>(self.b, self.d) {
            None => (1.0, Vec2::zeros()),
            Some((f, f1, _)) => (f, self.db * f1),
        }
    }

    /// The factor, its gradient and its Hessian f″ ∇b∇bᵀ + f′ ∇²b.
    #[inline]
    fn term_hessian(self) -> (f64, Vec2, Mat2) {
        match kernel::<true>(self.b, self.d) {
            None => (1.0, Vec2::zeros(), Mat2::zeros()),
            Some((f, f1, f2)) => {
                let hb = Mat2::identity() * self.hb;
                (
                    f,
                    self.db * f1,
                    self.db * self.db.transpose() * f2 + hb * f1,
                )
            }
        }
    }
}

impl KnownObstacle {
    #[inline]
    fn clearance(&self, x: Vec2) -> Clearance {
        match *self {
            KnownObstacle::Point { center, d } => {
                let r = x - center;
                Clearance {
                    b: r.norm_squared(),
                    db: 2.0 * r,
                    hb: 2.0,
                    d,
                }
            }
            KnownObstacle::Disk { center, radius, d } => {
                let r = x - center;
                Clearance {
                    b: r.norm_squared() - radius * radius,
                    db: 2.0 * r,
                    hb: 2.0,
                    d,
                }
            }
        }
    }

    /// This obstacle's factor of β (5) and its gradient at `x`.
    ///
    /// ```
    /// use forcenav_control::field::KnownObstacle;
    /// use forcenav_control::math::vec2;
    /// let o = KnownObstacle::Point { center: vec2(0.0, 0.0), d: 0.1 };
    /// assert_eq!(o.beta(vec2(0.2, 0.0)), (1.0, vec2(0.0, 0.0))); // beyond d: not felt
    /// assert!(o.beta(vec2(0.0, 0.0)).0.abs() < 1e-12); // zero at the point
    /// ```
    pub fn beta(&self, x: Vec2) -> (f64, Vec2) {
        self.clearance(x).term()
    }

    /// This obstacle's factor of β with its gradient and Hessian at `x`.
    pub fn beta_hessian(&self, x: Vec2) -> (f64, Vec2, Mat2) {
        self.clearance(x).term_hessian()
    }
}

impl Boundary {
    #[inline]
    fn clearance(&self, x: Vec2) -> Clearance {
        Clearance {
            b: self.radius * self.radius - x.norm_squared(),
            db: -2.0 * x,
            hb: -2.0,
            d: self.d,
        }
    }

    /// β_c0 (corrected, paper-notes misprint 1) and its gradient at `x`.
    pub fn beta(&self, x: Vec2) -> (f64, Vec2) {
        self.clearance(x).term()
    }

    /// β_c0 with its gradient and Hessian at `x`.
    pub fn beta_hessian(&self, x: Vec2) -> (f64, Vec2, Mat2) {
        self.clearance(x).term_hessian()
    }
}

/// A running product of factors of β (5) with its gradient, by the product rule
/// ∇(uv) = v∇u + u∇v: start from [`BetaProduct::ONE`] and [`mul`](BetaProduct::mul) every
/// factor in turn.
///
/// ```
/// use forcenav_control::field::{BetaProduct, KnownObstacle};
/// use forcenav_control::math::vec2;
/// let x = vec2(0.05, 0.0);
/// let o = KnownObstacle::Point { center: vec2(0.0, 0.0), d: 0.1 };
/// let mut p = BetaProduct::ONE;
/// p.mul(o.beta(x));
/// p.mul(o.beta(x));
/// assert_eq!(p.value, o.beta(x).0 * o.beta(x).0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BetaProduct {
    /// The product of the factors so far (1 for none).
    pub value: f64,
    /// Its gradient.
    pub grad: Vec2,
}

impl BetaProduct {
    /// The empty product: value 1, gradient 0.
    pub const ONE: BetaProduct = BetaProduct {
        value: 1.0,
        grad: Vec2::new(0.0, 0.0),
    };

    /// Multiplies in one factor `(b, ∇b)`.
    #[inline]
    pub fn mul(&mut self, (b, g): (f64, Vec2)) {
        self.grad = self.grad * b + g * self.value;
        self.value *= b;
    }
}

/// The second-order companion of [`BetaProduct`]: the running product with its gradient and
/// Hessian, ∇²(uv) = v∇²u + ∇u∇vᵀ + ∇v∇uᵀ + u∇²v.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BetaProductHessian {
    /// The product of the factors so far (1 for none).
    pub value: f64,
    /// Its gradient.
    pub grad: Vec2,
    /// Its Hessian.
    pub hess: Mat2,
}

impl BetaProductHessian {
    /// The empty product: value 1, gradient and Hessian 0.
    pub const ONE: BetaProductHessian = BetaProductHessian {
        value: 1.0,
        grad: Vec2::new(0.0, 0.0),
        hess: Mat2::new(0.0, 0.0, 0.0, 0.0),
    };

    /// Multiplies in one factor `(b, ∇b, ∇²b)`.
    #[inline]
    pub fn mul(&mut self, (b, g, h): (f64, Vec2, Mat2)) {
        self.hess =
            self.hess * b + self.grad * g.transpose() + g * self.grad.transpose() + h * self.value;
        self.grad = self.grad * b + g * self.value;
        self.value *= b;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    /// The two kernels as they were written before they were merged (value + gradient, and
    /// the Hessian variant): the merged one must give the same bits.
    fn old_term(b: f64, db: Vec2, d: f64) -> (f64, Vec2) {
        let d2 = d * d;
        if b >= d2 {
            return (1.0, Vec2::zeros());
        }
        let d8 = d2 * d2 * d2 * d2;
        let lambda = (1.0 + d8) / d8;
        let e = b - d2;
        let e2 = e * e;
        let s = e2 * e2;
        let ds = 4.0 * e2 * e;
        let beta = 1.0 - lambda * s / (s + 1.0);
        let dbeta = -lambda * ds / ((s + 1.0) * (s + 1.0));
        (beta, db * dbeta)
    }

    fn old_term_hessian(b: f64, db: Vec2, hb: Mat2, d: f64) -> (f64, Vec2, Mat2) {
        let d2 = d * d;
        if b >= d2 {
            return (1.0, Vec2::zeros(), Mat2::zeros());
        }
        let d8 = d2 * d2 * d2 * d2;
        let lambda = (1.0 + d8) / d8;
        let e = b - d2;
        let e2 = e * e;
        let s = e2 * e2;
        let ds = 4.0 * e2 * e;
        let dds = 12.0 * e2;
        let sp1 = s + 1.0;
        let beta = 1.0 - lambda * s / sp1;
        let f1 = -lambda * ds / (sp1 * sp1);
        let f2 = -lambda * (dds / (sp1 * sp1) - 2.0 * ds * ds / (sp1 * sp1 * sp1));
        (beta, db * f1, db * db.transpose() * f2 + hb * f1)
    }

    fn bits2(v: Vec2) -> [u64; 2] {
        [v.x.to_bits(), v.y.to_bits()]
    }

    fn bitsm(m: Mat2) -> Vec<u64> {
        m.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn one_kernel_gives_the_bits_of_the_two_it_replaces() {
        let obstacles = [
            KnownObstacle::Point {
                center: vec2(0.2, -0.3),
                d: 0.15,
            },
            KnownObstacle::Disk {
                center: vec2(0.535, 0.36),
                radius: 0.035,
                d: 0.1,
            },
        ];
        let boundary = Boundary {
            radius: 1.0,
            d: 0.3,
        };
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..20_000 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            let v = (seed & 0xFFFF_FFFF) as f64 / 4_294_967_296.0;
            let x = vec2(-1.2 + 2.4 * u, -1.2 + 2.4 * v);
            for o in &obstacles {
                let (b, r, d) = match *o {
                    KnownObstacle::Point { center, d } => {
                        let r = x - center;
                        (r.norm_squared(), r, d)
                    }
                    KnownObstacle::Disk { center, radius, d } => {
                        let r = x - center;
                        (r.norm_squared() - radius * radius, r, d)
                    }
                };
                let (f, g) = o.beta(x);
                let (f0, g0) = old_term(b, 2.0 * r, d);
                assert_eq!((f.to_bits(), bits2(g)), (f0.to_bits(), bits2(g0)));
                let (f, g, h) = o.beta_hessian(x);
                let (f0, g0, h0) = old_term_hessian(b, 2.0 * r, Mat2::identity() * 2.0, d);
                assert_eq!(f.to_bits(), f0.to_bits());
                assert_eq!((bits2(g), bitsm(h)), (bits2(g0), bitsm(h0)));
            }
            let b = boundary.radius * boundary.radius - x.norm_squared();
            let (f, g) = boundary.beta(x);
            let (f0, g0) = old_term(b, -2.0 * x, boundary.d);
            assert_eq!((f.to_bits(), bits2(g)), (f0.to_bits(), bits2(g0)));
            let (f, g, h) = boundary.beta_hessian(x);
            let (f0, g0, h0) = old_term_hessian(b, -2.0 * x, Mat2::identity() * -2.0, boundary.d);
            assert_eq!(f.to_bits(), f0.to_bits());
            assert_eq!((bits2(g), bitsm(h)), (bits2(g0), bitsm(h0)));
        }
    }

    #[test]
    fn products_start_at_one() {
        assert_eq!(BetaProduct::ONE.value, 1.0);
        assert_eq!(BetaProduct::ONE.grad, Vec2::zeros());
        assert_eq!(BetaProductHessian::ONE.hess, Mat2::zeros());
        let mut p = BetaProductHessian::ONE;
        let t = (0.5, vec2(1.0, 2.0), Mat2::identity());
        p.mul(t);
        assert_eq!((p.value, p.grad, p.hess), t);
    }
}
