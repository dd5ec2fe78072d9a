//! The free-motion speed limit as a reshaped navigation function φ̃ = h(φ) (beyond the paper;
//! paper-notes §2.19).
//!
//! What it is for: the free law (6), u_s = −K_D ẋ − ∇φ, drives the robot at the terminal speed
//! ‖∇φ‖/K_D, and that is the speed at which it meets an obstacle it cannot see. For the
//! quadratic field ‖∇φ‖ = 2c‖x − x_D‖ grows without bound with the distance to the goal, and
//! the impact force with it (fig05's impact, paper-notes §2.19, is over a hundred times f_d).
//! Reshaping φ by a monotone h bounds the gradient, ‖∇φ̃‖ ≤ G = K_D,free·v_max, while keeping
//! everything the hybrid scheme's analysis uses of φ (paper-notes, "Free-motion speed limit"):
//!
//! - h is C¹ and strictly increasing with h(0) = 0, so φ̃ has the minimum, the critical points
//!   (∇φ̃ = h'(φ)∇φ with h' > 0) and the order of the sublevel sets of φ: φ(x_e) < φ(x_h) of
//!   the exit guard (11)/(33b) holds for φ̃ exactly when it holds for φ, and −∇φ̃ᵀη has the
//!   sign of −∇φᵀη;
//! - V_nc = ½‖ẋ‖² + φ̃ is a Lyapunov function of (6) with φ̃ just as with φ (Prop. 1:
//!   V̇_nc = −K_D‖ẋ‖²).
//!
//! The h used here is the identity up to φ₀ and grows as a square root beyond it:
//!
//! h(φ) = φ for φ ≤ φ₀,  h(φ) = 2√(φ₀ φ) − φ₀ for φ > φ₀, so h'(φ) = min(1, √(φ₀/φ)).
//!
//! For the quadratic field φ = c r² (r = ‖x − x_D‖), ‖∇φ‖ = 2√(cφ), and with φ₀ = G²/(4c)
//! this is exactly "quadratic within r₀ = G/(2c) of the goal, linear beyond":
//! φ̃ = c r² for r ≤ r₀, c r₀² + G (r − r₀) beyond, and ‖∇φ̃‖ = min(2cr, G) ≤ G everywhere.
//! For a field whose gradient obeys ‖∇φ‖ ≤ 2ρ√(cφ), the same h gives ‖∇φ̃‖ ≤ ρG: the bound
//! is exact where ρ ≤ 1 — where the field is quadratic-like, away from the known obstacles'
//! influence and the boundary term — and exceeded by the factor ρ elsewhere. [`gradient_ratio`]
//! measures ρ of a [`Field`] on a grid of its known free space where φ ≤ φ(x_start) — where free
//! motion happens: V_nc = ½‖ẋ‖² + φ̃ does not grow in free motion (Prop. 3), and an exit by
//! the guard (33b) needs φ(x_e) < φ(x_h) and a slower robot than at the hit (Prop. 5) — and
//! `forcenav check` reports ρG/K_D,free as the free motion's speed bound on the known map.
//! [`Reshape::for_bound`] can take that ρ (φ₀ = G²/(4cρ²) keeps ‖∇φ̃‖ ≤ G on the grid), but it
//! is not the default: on `known-disk-unknown-pi` (Koditschek–Rimon, κ auto, the boundary
//! term) the known disk's rim gives ρ ≈ 30, the robot then approached at 1.5 mm/s and did not
//! reach the obstacle within the 100 s horizon.
//!
//! What it is not: it changes no gain and no mode logic; it is one scalar function applied to
//! φ, ∇φ and ∇²φ wherever the field is evaluated ([`Field`] carries an optional [`Reshape`],
//! and [`Reshaped`] wraps any other [`NavigationField`]). h is C¹ but not C² at φ₀: the
//! Hessian of φ̃ jumps there (by h'' = −1/(2φ₀) times ∇φ∇φᵀ), which only the offline
//! analysis reads.

use super::{Field, FieldKind, NavigationField};
use crate::math::{vec2, Mat2, Vec2, VecN};

/// The monotone reshaping h of φ: the identity up to `phi0`, a square root beyond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reshape {
    /// φ₀ (units of φ, > 0): where h stops being the identity.
    pub phi0: f64,
}

impl Reshape {
    /// The reshaping that bounds ‖∇φ̃‖ by `grad_bound` G for a field with
    /// ‖∇φ‖ ≤ 2ρ√(cφ) (`scale` c > 0, `ratio` ρ ≥ 1; ρ = 1 is the quadratic field exactly):
    /// φ₀ = G²/(4cρ²).
    ///
    /// ```
    /// use forcenav_control::field::reshape::Reshape;
    /// // K_D,free = 10, v_max = 0.05 m/s, c = 1: G = 0.5, φ₀ = 0.0625 (r₀ = 0.25 m).
    /// let h = Reshape::for_bound(0.5, 1.0, 1.0);
    /// assert!((h.phi0 - 0.0625).abs() < 1e-15);
    /// ```
    pub fn for_bound(grad_bound: f64, scale: f64, ratio: f64) -> Reshape {
        Reshape {
            phi0: grad_bound * grad_bound / (4.0 * scale * ratio * ratio),
        }
    }

    /// h(φ), h'(φ) and h''(φ).
    #[inline]
    pub fn h(&self, phi: f64) -> (f64, f64, f64) {
        let p0 = self.phi0;
        if phi <= p0 {
            (phi, 1.0, 0.0)
        } else {
            let s = (p0 / phi).sqrt();
            // 2√(φ₀φ) − φ₀ = 2φ s − φ₀; h' = s; h'' = −s/(2φ).
            (2.0 * phi * s - p0, s, -0.5 * s / phi)
        }
    }

    /// (φ̃, ∇φ̃) = (h(φ), h'(φ)∇φ).
    #[inline]
    pub fn apply<const D: usize>(&self, phi: f64, grad: VecN<D>) -> (f64, VecN<D>) {
        let (v, d, _) = self.h(phi);
        (v, grad * d)
    }

    /// ∇²φ̃ = h'(φ)∇²φ + h''(φ)∇φ∇φᵀ.
    #[inline]
    pub fn apply_hessian(&self, phi: f64, grad: Vec2, hess: Mat2) -> Mat2 {
        let (_, d, dd) = self.h(phi);
        hess * d + grad * grad.transpose() * dd
    }
}

/// Any navigation field reshaped by h: φ̃ = h(φ), ∇φ̃ = h'(φ)∇φ.
///
/// ```
/// use forcenav_control::field::reshape::{Reshape, Reshaped};
/// use forcenav_control::field::{Field, NavigationField};
/// use forcenav_control::math::vec2;
/// let f = Reshaped { inner: Field::quadratic(vec2(0.0, 0.0), 1.0), reshape: Reshape::for_bound(0.5, 1.0, 1.0) };
/// // 1 m from the goal, beyond r₀ = 0.25 m: the gradient's norm is G = 0.5, not 2.
/// assert!((f.grad(vec2(1.0, 0.0)).norm() - 0.5).abs() < 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Reshaped<F> {
    /// The field φ.
    pub inner: F,
    /// h.
    pub reshape: Reshape,
}

impl<F: NavigationField<D>, const D: usize> NavigationField<D> for Reshaped<F> {
    fn eval(&self, x: VecN<D>) -> (f64, VecN<D>) {
        let (phi, grad) = self.inner.eval(x);
        self.reshape.apply(phi, grad)
    }
}

/// ρ of a [`Field`]: the largest ‖∇φ‖/(2√(cφ)) over an `n` × `n` grid of the disk of radius
/// `workspace_radius` (the field's boundary radius if it has one), at the nodes where every
/// known-obstacle term β is positive (the known free space) and 0 < φ ≤ `phi_cap` (φ at the
/// start: the sublevel set free motion stays in, module doc); at least 1. Exactly 1 for the
/// quadratic field, without a scan. φ is evaluated without the field's own reshaping.
pub fn gradient_ratio(field: &Field, workspace_radius: f64, n: usize, phi_cap: f64) -> f64 {
    if field.kind == FieldKind::Quadratic {
        return 1.0;
    }
    let mut raw = field.clone();
    raw.reshape = None;
    let r = field.boundary.map_or(workspace_radius, |b| b.radius);
    let c = field.scale;
    let n = n.max(2);
    let mut rho = 1.0f64;
    for j in 0..n {
        for i in 0..n {
            let x = vec2(
                -r + 2.0 * r * i as f64 / (n - 1) as f64,
                -r + 2.0 * r * j as f64 / (n - 1) as f64,
            );
            if x.norm() >= r || raw.beta(x).0 <= 0.0 {
                continue;
            }
            let (phi, g) = raw.eval(x);
            if phi > 1e-12 * c && phi <= phi_cap && phi.is_finite() && g.norm().is_finite() {
                rho = rho.max(g.norm() / (2.0 * (c * phi).sqrt()));
            }
        }
    }
    rho
}

/// The largest ‖∇φ‖ of `field` as it is (its reshaping included) over the grid of
/// [`gradient_ratio`] (known free space, φ before reshaping ≤ `phi_cap`): divided by
/// K_D,free, the free motion's largest terminal speed on the known map.
pub fn max_gradient(field: &Field, workspace_radius: f64, n: usize, phi_cap: f64) -> f64 {
    let r = field.boundary.map_or(workspace_radius, |b| b.radius);
    let n = n.max(2);
    let mut best = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            let x = vec2(
                -r + 2.0 * r * i as f64 / (n - 1) as f64,
                -r + 2.0 * r * j as f64 / (n - 1) as f64,
            );
            if x.norm() >= r || field.beta(x).0 <= 0.0 || field.eval_raw(x).0 > phi_cap {
                continue;
            }
            let g = field.grad(x).norm();
            if g.is_finite() {
                best = best.max(g);
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::{Boundary, KnownObstacle};
    use proptest::prelude::*;

    #[test]
    fn quadratic_is_unchanged_within_r0_and_linear_beyond() {
        // K_D,free = 10, v_max = 0.05: G = 0.5; c = 2: r₀ = G/(2c) = 0.125 m.
        let goal = vec2(0.3, -0.1);
        let mut f = Field::quadratic(goal, 2.0);
        let raw = f.clone();
        f.reshape = Some(Reshape::for_bound(0.5, 2.0, 1.0));
        let u = vec2(0.6, 0.8);
        for r in [0.0, 0.05, 0.1, 0.1249] {
            let x = goal + u * r;
            assert_eq!(f.eval(x), raw.eval(x), "r = {r}");
        }
        let r0 = 0.125;
        for r in [0.2, 0.5, 1.0, 3.0] {
            let x = goal + u * r;
            let (phi, g) = f.eval(x);
            let want = 2.0 * r0 * r0 + 0.5 * (r - r0);
            assert!((phi - want).abs() < 1e-12, "r = {r}: {phi} vs {want}");
            assert!(
                (g.norm() - 0.5).abs() < 1e-12,
                "r = {r}: ‖∇φ̃‖ = {}",
                g.norm()
            );
            assert!((g.normalize() - u).norm() < 1e-12);
        }
    }

    #[test]
    fn the_measured_ratio_bounds_the_gradient_for_koditschek_rimon() {
        let f = Field {
            goal: vec2(0.37, 0.6),
            kind: FieldKind::KoditschekRimon,
            scale: 1.0,
            kappa: 3.0,
            obstacles: vec![KnownObstacle::Disk {
                center: vec2(0.535, 0.36),
                radius: 0.035,
                d: 0.1,
            }],
            boundary: Some(Boundary {
                radius: 1.0,
                d: 0.3,
            }),
            reshape: None,
        };
        let start = vec2(0.6, 0.25);
        let cap = f.eval_raw(start).0;
        let rho = gradient_ratio(&f, 1.0, 201, cap);
        assert!(rho > 1.0, "the known disk's rim makes ρ > 1: {rho}");
        let g = 0.5;
        let mut limited = f.clone();
        limited.reshape = Some(Reshape::for_bound(g, 1.0, rho));
        let mut plain = f.clone();
        plain.reshape = Some(Reshape::for_bound(g, 1.0, 1.0));
        // On a finer grid than the scan's, where φ ≤ φ(start): φ₀ from ρ keeps ‖∇φ̃‖ ≤ G, and
        // φ₀ from ρ = 1 keeps ‖∇φ̃‖ ≤ ρG (both to within 2 %).
        let mut worst_plain = 0.0f64;
        let mut worst = 0.0f64;
        for j in 0..301 {
            for i in 0..301 {
                let x = vec2(-1.0 + i as f64 / 150.0, -1.0 + j as f64 / 150.0);
                if x.norm() >= 1.0 || f.beta(x).0 <= 0.0 || f.eval_raw(x).0 > cap {
                    continue;
                }
                worst = worst.max(limited.grad(x).norm());
                worst_plain = worst_plain.max(plain.grad(x).norm());
            }
        }
        assert!(worst <= 1.02 * g, "max ‖∇φ̃‖ = {worst} > G = {g}");
        assert!(
            worst_plain <= 1.02 * rho * g && worst_plain > g,
            "max ‖∇φ̃‖ = {worst_plain} with ρ = 1 against ρG = {}",
            rho * g
        );
    }

    fn numeric_grad(f: &Field, x: Vec2) -> Vec2 {
        let h = 1e-7;
        vec2(
            (f.phi(x + vec2(h, 0.0)) - f.phi(x - vec2(h, 0.0))) / (2.0 * h),
            (f.phi(x + vec2(0.0, h)) - f.phi(x - vec2(0.0, h))) / (2.0 * h),
        )
    }

    proptest! {
        #[test]
        fn reshaped_gradient_and_hessian_match_differences(x in -0.9f64..0.9, y in -0.9f64..0.9,
                                                            g in 0.05f64..2.0) {
            let mut f = Field::quadratic(vec2(0.1, 0.2), 1.5);
            f.reshape = Some(Reshape::for_bound(g, 1.5, 1.0));
            let p = vec2(x, y);
            let phi0 = f.reshape.unwrap().phi0;
            // Away from the kink of h'' at φ₀ (the Hessian jumps there).
            prop_assume!((f.eval_raw(p).0 - phi0).abs() > 1e-4);
            let (_, grad) = f.eval(p);
            let n = numeric_grad(&f, p);
            prop_assert!((grad - n).norm() <= 1e-6 * n.norm().max(1.0), "{grad:?} vs {n:?}");
            prop_assert!(grad.norm() <= g * (1.0 + 1e-12));
            let h = 1e-6;
            let cx = (f.grad(p + vec2(h, 0.0)) - f.grad(p - vec2(h, 0.0))) / (2.0 * h);
            let cy = (f.grad(p + vec2(0.0, h)) - f.grad(p - vec2(0.0, h))) / (2.0 * h);
            let num = Mat2::from_columns(&[cx, cy]);
            let an = f.hessian(p);
            prop_assert!((an - num).norm() <= 1e-5 * num.norm().max(1.0), "{an:?} vs {num:?}");
        }

        #[test]
        fn h_is_increasing_and_c1(a in 0.0f64..3.0, b in 0.0f64..3.0, p0 in 1e-3f64..1.0) {
            let r = Reshape { phi0: p0 };
            let (ha, da, _) = r.h(a);
            let (hb, _, _) = r.h(b);
            if a < b { prop_assert!(ha < hb); }
            prop_assert!(da > 0.0 && da <= 1.0);
            // C¹ at φ₀: both sides give h' = 1 and h = φ₀.
            let (hl, dl, _) = r.h(p0);
            let (hr, dr, _) = r.h(p0 * (1.0 + 1e-12));
            prop_assert!((hl - hr).abs() < 1e-9 && (dl - dr).abs() < 1e-9);
        }
    }
}
