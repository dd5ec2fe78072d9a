//! Navigation functions φ over the *known* workspace (paper Sec. 3.1, eq. 4–5).
//!
//! This module is what the free-motion law (6) descends and what the exit guard (33b)
//! compares. It knows only the robot's prior map (known obstacles and the workspace
//! boundary), never the simulator's true world. It is not a planner: it evaluates φ, its
//! analytic gradient and Hessian at a point, nothing else, and allocates nothing per query.
//!
//! Three fields share one trait, [`NavigationField`]:
//! - [`FieldKind::Quadratic`]: φ = c‖x − x_D‖², the field of every mobile experiment of
//!   Section 6 ("no prior knowledge about obstacles").
//! - [`FieldKind::KoditschekRimon`]: φ = γ / (γ^κ + β)^{1/κ}, the classical navigation function
//!   the paper cites (ref. 36), with γ = ‖x − x_D‖².
//! - [`FieldKind::PaperEq4`]: φ = γ / exp(β^{1/κ}), eq. (4) as printed. As paper-notes
//!   §1.5 explains, this is a bounded bump field, not a navigation function; it is offered
//!   for the literal reading.
//!
//! The obstacle function β of (5) is a product of terms β_co (a known point felt within a
//! distance d), their disk generalisation (‖x − x_o‖² replaced by ‖x − x_o‖² − r², felt within
//! √(r² + d²) of the centre) and the *corrected* boundary term β_c0 (paper-notes, misprint 1):
//! with b = R² − ‖x‖², s = (b − d²)⁴, β_c0 = 1 − λ s/(s + 1) where b < d², else 1, and
//! λ = (1 + d⁸)/d⁸. It is 0 on ‖x‖ = R with a non-zero gradient and < 0 outside.
//!
//! Submodules:
//! - [`beta`]: the terms of β (one value/gradient/Hessian kernel) and their product — for
//!   β alone, not for φ;
//! - [`known`]: the known map as shapes of every world kind (signed distance and gradient),
//!   read by the potential-field baseline — not by β;
//! - [`reshape`]: the free-motion speed limit φ̃ = h(φ) (h monotone: same minimum, critical
//!   points and sublevel order), applied by [`Field`] when [`Field::reshape`] is set;
//! - [`analysis`]: offline analysis of a field (critical points, κ tuning, grid samples,
//!   descent) — for design and tests, never for the control loop.

pub mod analysis;
pub mod beta;
pub mod known;
pub mod reshape;

pub use beta::{BetaProduct, BetaProductHessian, Boundary, KnownObstacle};
pub use known::KnownShape;
pub use reshape::{Reshape, Reshaped};

use crate::math::{Mat2, Vec2, VecN};

/// A navigation function: a scalar field with an analytic gradient.
///
/// Written over the task space's dimension D (2: the plane, the default; 3: space).
pub trait NavigationField<const D: usize = 2> {
    /// φ(x) and ∇φ(x) together (cheaper than two calls).
    fn eval(&self, x: VecN<D>) -> (f64, VecN<D>);
    /// φ(x).
    fn phi(&self, x: VecN<D>) -> f64 {
        self.eval(x).0
    }
    /// ∇φ(x).
    fn grad(&self, x: VecN<D>) -> VecN<D> {
        self.eval(x).1
    }
}

/// The quadratic field c‖x − x_D‖² in any dimension (no prior knowledge), with the optional
/// free-motion speed limit φ̃ = h(φ) ([`reshape`]): the field of a 3-D point robot, whose known
/// map is empty. In the plane [`Field::quadratic`] is the same formula, with the known map's
/// terms besides.
///
/// ```
/// use forcenav_control::field::{NavigationField, Quadratic};
/// use forcenav_control::math::vec3;
/// let f = Quadratic { goal: vec3(0.0, 0.0, 1.0), scale: 1.0, reshape: None };
/// let (phi, grad) = f.eval(vec3(0.0, 0.0, 0.5));
/// assert_eq!((phi, grad), (0.25, vec3(0.0, 0.0, -1.0)));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Quadratic<const D: usize> {
    /// Destination x_D (m).
    pub goal: VecN<D>,
    /// Scale c multiplying φ (φ in m²).
    pub scale: f64,
    /// The free-motion speed limit φ̃ = h(φ), if set.
    pub reshape: Option<Reshape>,
}

impl<const D: usize> NavigationField<D> for Quadratic<D> {
    #[inline]
    fn eval(&self, x: VecN<D>) -> (f64, VecN<D>) {
        let r = x - self.goal;
        let c = self.scale;
        let (phi, grad) = (c * r.norm_squared(), c * (2.0 * r));
        match &self.reshape {
            None => (phi, grad),
            Some(h) => h.apply(phi, grad),
        }
    }
}

/// Which formula combines γ and β into φ.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldKind {
    /// φ = c‖x − x_D‖²; ignores β.
    Quadratic,
    /// φ = c·γ / (γ^κ + β)^{1/κ} (Koditschek–Rimon).
    KoditschekRimon,
    /// φ = c·γ / exp(β^{1/κ}) (eq. 4 as printed; β clamped at 0 inside obstacles).
    PaperEq4,
}

/// A navigation function over the known map: goal, kind, scale, κ and the known obstacles.
///
/// The obstacle set is fixed when the field is built (paper-notes: φ's obstacle set stays
/// fixed during a run, so that φ(x_e) < φ(x_h) of (11) compares like with like).
///
/// ```
/// use forcenav_control::field::{Field, NavigationField};
/// use forcenav_control::math::vec2;
/// let f = Field::quadratic(vec2(0.37, 0.6), 1.0);
/// let (phi, grad) = f.eval(vec2(0.37, 0.5));
/// assert!((phi - 0.01).abs() < 1e-15);
/// assert!((grad.y + 0.2).abs() < 1e-15);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// Destination x_D (m).
    pub goal: Vec2,
    /// Formula.
    pub kind: FieldKind,
    /// Scale c multiplying φ (dimensionless; φ is then in m² for the quadratic field).
    pub scale: f64,
    /// Tuning constant κ of (4) (> 0); unused by the quadratic field.
    pub kappa: f64,
    /// Known obstacles (terms β_co of (5)).
    pub obstacles: Vec<KnownObstacle>,
    /// Workspace boundary β_c0, if the field uses it.
    pub boundary: Option<Boundary>,
    /// The free-motion speed limit φ̃ = h(φ) ([`reshape`]), if set: then φ, ∇φ and ∇²φ are
    /// those of φ̃ everywhere the field is evaluated.
    pub reshape: Option<Reshape>,
}

impl Field {
    /// The quadratic field c‖x − x_D‖² (no prior knowledge).
    pub fn quadratic(goal: Vec2, scale: f64) -> Self {
        Field {
            goal,
            kind: FieldKind::Quadratic,
            scale,
            kappa: 1.0,
            obstacles: Vec::new(),
            boundary: None,
            reshape: None,
        }
    }

    /// β of (5): the product of every known obstacle term and the boundary term, with its
    /// gradient (product rule).
    pub fn beta(&self, x: Vec2) -> (f64, Vec2) {
        let mut p = BetaProduct::ONE;
        for o in &self.obstacles {
            p.mul(o.beta(x));
        }
        if let Some(bd) = &self.boundary {
            p.mul(bd.beta(x));
        }
        (p.value, p.grad)
    }
}

impl NavigationField for Field {
    fn eval(&self, x: Vec2) -> (f64, Vec2) {
        let (phi, grad) = self.eval_raw(x);
        match &self.reshape {
            None => (phi, grad),
            Some(h) => h.apply(phi, grad),
        }
    }
}

impl Field {
    /// φ(x) and ∇φ(x) before the speed limit's reshaping [`Field::reshape`] (the formula of
    /// [`Field::kind`] alone).
    pub fn eval_raw(&self, x: Vec2) -> (f64, Vec2) {
        let r = x - self.goal;
        let gamma = r.norm_squared();
        let dgamma = 2.0 * r;
        let c = self.scale;
        match self.kind {
            FieldKind::Quadratic => (c * gamma, c * dgamma),
            FieldKind::KoditschekRimon => {
                let (beta, dbeta) = self.beta(x);
                let k = self.kappa;
                let gk = gamma.powf(k);
                // d/dx γ^κ = κ γ^{κ−1} ∇γ; written as κ γ^κ/γ·∇γ avoids 0^{negative} at the goal.
                let dgk = if gamma > 0.0 {
                    dgamma * (k * gk / gamma)
                } else {
                    Vec2::zeros()
                };
                let base = gk + beta;
                if base <= 0.0 {
                    // Inside an obstacle of the known map: φ is not defined there; saturate.
                    return (c, Vec2::zeros());
                }
                let p = base.powf(-1.0 / k);
                let phi = gamma * p;
                let dp = (dgk + dbeta) * (-(1.0 / k) * p / base);
                (c * phi, c * (dgamma * p + dp * gamma))
            }
            FieldKind::PaperEq4 => {
                let (beta, dbeta) = self.beta(x);
                if beta <= 0.0 {
                    return (c * gamma, c * dgamma);
                }
                let k = self.kappa;
                let bk = beta.powf(1.0 / k);
                let e = (-bk).exp();
                let dbk = dbeta * (bk / (k * beta));
                (c * gamma * e, c * (dgamma * e - dbk * (gamma * e)))
            }
        }
    }
}

impl Field {
    /// β of (5) with its gradient and Hessian (product rule over the factors:
    /// ∇²(uv) = v∇²u + ∇u∇vᵀ + ∇v∇uᵀ + u∇²v). Allocation-free.
    pub fn beta_hessian(&self, x: Vec2) -> (f64, Vec2, Mat2) {
        let mut p = BetaProductHessian::ONE;
        for o in &self.obstacles {
            p.mul(o.beta_hessian(x));
        }
        if let Some(bd) = &self.boundary {
            p.mul(bd.beta_hessian(x));
        }
        (p.value, p.grad, p.hess)
    }

    /// The analytic Hessian ∇²φ(x) of [`NavigationField::eval`]'s φ, for all three kinds
    /// (symmetric; allocation-free). It is consistent with `eval`'s branches: where
    /// Koditschek–Rimon saturates (γ^κ + β ≤ 0, inside a known obstacle) it is 0, and where
    /// eq. (4) clamps β ≤ 0 it is the Hessian 2cI of c·γ.
    ///
    /// At x = x_D exactly, γ^κ has Hessian 2I for κ = 1 and 0 for κ > 1; for κ < 1 it is
    /// unbounded there and the limit of γ's own contribution is used (the γ^κ term's
    /// curvature is dropped), as `eval` drops its gradient there.
    ///
    /// ```
    /// use forcenav_control::field::Field;
    /// use forcenav_control::math::vec2;
    /// let h = Field::quadratic(vec2(0.0, 0.0), 1.5).hessian(vec2(0.3, -0.2));
    /// assert_eq!(h[(0, 0)], 3.0);
    /// assert_eq!(h[(0, 1)], 0.0);
    /// ```
    ///
    /// With [`Field::reshape`] set it is the Hessian of φ̃ = h(φ): h'∇²φ + h''∇φ∇φᵀ.
    pub fn hessian(&self, x: Vec2) -> Mat2 {
        let raw = self.hessian_raw(x);
        match &self.reshape {
            None => raw,
            Some(h) => {
                let (phi, grad) = self.eval_raw(x);
                h.apply_hessian(phi, grad, raw)
            }
        }
    }

    /// ∇²φ(x) before the reshaping (see [`Field::hessian`]).
    pub fn hessian_raw(&self, x: Vec2) -> Mat2 {
        let r = x - self.goal;
        let gamma = r.norm_squared();
        let dgamma = 2.0 * r;
        let hgamma = Mat2::identity() * 2.0;
        let c = self.scale;
        let outer = |a: Vec2, b: Vec2| a * b.transpose();
        match self.kind {
            FieldKind::Quadratic => hgamma * c,
            FieldKind::KoditschekRimon => {
                let (beta, dbeta, hbeta) = self.beta_hessian(x);
                let k = self.kappa;
                let gk = gamma.powf(k);
                let (dgk, hgk) = if gamma > 0.0 {
                    // ∇γ^κ = κγ^{κ−1}∇γ, ∇²γ^κ = κ(κ−1)γ^{κ−2}∇γ∇γᵀ + κγ^{κ−1}∇²γ.
                    let g1 = k * gk / gamma;
                    let g2 = k * (k - 1.0) * gk / (gamma * gamma);
                    (dgamma * g1, outer(dgamma, dgamma) * g2 + hgamma * g1)
                } else if k == 1.0 {
                    (Vec2::zeros(), hgamma)
                } else {
                    (Vec2::zeros(), Mat2::zeros())
                };
                let base = gk + beta;
                if base <= 0.0 {
                    return Mat2::zeros();
                }
                let dbase = dgk + dbeta;
                let hbase = hgk + hbeta;
                // p = base^{−1/κ}: ∇p = −(1/κ)(p/base)∇base,
                // ∇²p = −(1/κ)(p/base)∇²base + (1/κ)(1/κ + 1)(p/base²)∇base∇baseᵀ.
                let p = base.powf(-1.0 / k);
                let ik = 1.0 / k;
                let dp = dbase * (-ik * p / base);
                let hp = hbase * (-ik * p / base)
                    + outer(dbase, dbase) * (ik * (ik + 1.0) * p / (base * base));
                (hgamma * p + outer(dgamma, dp) + outer(dp, dgamma) + hp * gamma) * c
            }
            FieldKind::PaperEq4 => {
                let (beta, dbeta, hbeta) = self.beta_hessian(x);
                if beta <= 0.0 {
                    return hgamma * c;
                }
                let k = self.kappa;
                let ik = 1.0 / k;
                // u = β^{1/κ}: ∇u = (u/(κβ))∇β, ∇²u = (u/(κβ))∇²β + (1/κ)(1/κ − 1)(u/β²)∇β∇βᵀ.
                let u = beta.powf(ik);
                let du = dbeta * (u * ik / beta);
                let hu = hbeta * (u * ik / beta)
                    + outer(dbeta, dbeta) * (ik * (ik - 1.0) * u / (beta * beta));
                // e = exp(−u): ∇e = −e∇u, ∇²e = e(∇u∇uᵀ − ∇²u).
                let e = (-u).exp();
                let de = du * -e;
                let he = (outer(du, du) - hu) * e;
                (hgamma * e + outer(dgamma, de) + outer(de, dgamma) + he * gamma) * c
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;
    use proptest::prelude::*;

    /// Step of the central differences the analytic derivatives are checked against.
    const FD_STEP: f64 = 1e-6;

    /// Central differences of `g` at `x` with step `h`, one per axis.
    fn central<T: std::ops::Sub<Output = T> + std::ops::Div<f64, Output = T>>(
        g: &impl Fn(Vec2) -> T,
        x: Vec2,
        h: f64,
    ) -> [T; 2] {
        let dx = vec2(h, 0.0);
        let dy = vec2(0.0, h);
        [
            (g(x + dx) - g(x - dx)) / (2.0 * h),
            (g(x + dy) - g(x - dy)) / (2.0 * h),
        ]
    }

    /// The gradient of `g` at `x` by central differences of step [`FD_STEP`], and an estimate
    /// of their error: their distance from the differences of step 2h (the truncation error
    /// grows as h², so that distance is about three times the error at h; rounding shows in it
    /// too). Near an obstacle's surface φ's third derivative is large, and a fixed relative
    /// tolerance alone blames the analytic side for the differences' own error.
    fn numeric_grad_with_error(g: impl Fn(Vec2) -> f64, x: Vec2) -> (Vec2, f64) {
        let [a, b] = central(&g, x, FD_STEP);
        let [a2, b2] = central(&g, x, 2.0 * FD_STEP);
        (vec2(a, b), vec2(a - a2, b - b2).norm())
    }

    /// The Hessian of a function with gradient `g` by central differences of the gradient,
    /// and the error estimate of [`numeric_grad_with_error`].
    fn numeric_hessian_with_error(g: impl Fn(Vec2) -> Vec2, x: Vec2) -> (Mat2, f64) {
        let [cx, cy] = central(&g, x, FD_STEP);
        let [cx2, cy2] = central(&g, x, 2.0 * FD_STEP);
        let m = Mat2::from_columns(&[cx, cy]);
        (m, (m - Mat2::from_columns(&[cx2, cy2])).norm())
    }

    // Regression: `analytic_gradients_match_central_differences` failed now and then. Central
    // differences with h = 1e-6 missed the fixed 1e-6 relative tolerance on the
    // Koditschek–Rimon field right at a disk's surface (x = (0.5671, 0.3446), |∇φ| ≈ 220,
    // where the third derivative of φ is large): the numeric side was off by 2.3e-4, not the
    // analytic one (the step-2h differences disagree with the step-h ones by as much). The
    // tolerance now adds the differences' own error estimate; the failing input is kept in
    // proptest-regressions/field/mod.txt and replayed first.
    #[test]
    fn gradient_at_a_disk_surface_within_the_differences_error() {
        let f = world(FieldKind::KoditschekRimon);
        let p = vec2(0.5670683593852035, 0.34463012016281436);
        let (_, g) = f.eval(p);
        let (n, err) = numeric_grad_with_error(|q| f.phi(q), p);
        assert!(err > 1e-5, "the differences are inaccurate here: {err}");
        assert!(
            (g - n).norm() <= 1e-6 * n.norm().max(1.0) + err,
            "{g:?} vs {n:?}"
        );
        // And a wrong gradient is still caught: 1e-3 relative is far above the estimate.
        assert!((g * (1.0 + 1e-3) - n).norm() > 1e-6 * n.norm().max(1.0) + err);
    }

    fn world(kind: FieldKind) -> Field {
        Field {
            goal: vec2(0.37, 0.6),
            kind,
            scale: 1.0,
            kappa: 3.0,
            obstacles: vec![
                KnownObstacle::Disk {
                    center: vec2(0.535, 0.36),
                    radius: 0.035,
                    d: 0.1,
                },
                KnownObstacle::Point {
                    center: vec2(0.2, -0.3),
                    d: 0.15,
                },
            ],
            boundary: Some(Boundary {
                radius: 1.0,
                d: 0.3,
            }),
            reshape: None,
        }
    }

    #[test]
    fn boundary_term_is_zero_on_the_boundary_and_negative_outside() {
        let b = Boundary {
            radius: 1.0,
            d: 0.3,
        };
        for k in 0..16 {
            let a = k as f64 * 0.4;
            let u = vec2(a.cos(), a.sin());
            let (on, g) = b.beta(u);
            assert!(on.abs() < 1e-12, "β_c0 on the boundary = {on}");
            assert!(g.norm() > 1e-3, "gradient vanishes on the boundary");
            assert!(b.beta(u * 1.01).0 < 0.0);
            assert!(b.beta(u * 1.5).0 < 0.0);
            assert_eq!(b.beta(u * 0.5).0, 1.0);
        }
    }

    #[test]
    fn point_term_is_zero_at_the_point_and_one_beyond_d() {
        let o = KnownObstacle::Point {
            center: vec2(0.1, 0.2),
            d: 0.05,
        };
        assert!(o.beta(vec2(0.1, 0.2)).0.abs() < 1e-12);
        assert_eq!(o.beta(vec2(0.1, 0.2 + 0.0501)).0, 1.0);
        assert_eq!(o.beta(vec2(0.5, 0.5)).0, 1.0);
        let mid = o.beta(vec2(0.1, 0.22)).0;
        assert!(mid > 0.0 && mid < 1.0);
    }

    #[test]
    fn disk_term_vanishes_on_the_circle() {
        let o = KnownObstacle::Disk {
            center: vec2(0.0, 0.0),
            radius: 0.2,
            d: 0.1,
        };
        let (b, g) = o.beta(vec2(0.2, 0.0));
        assert!(b.abs() < 1e-12);
        assert!(g.x > 0.0);
        assert!(o.beta(vec2(0.1, 0.0)).0 < 0.0);
    }

    proptest! {
        #[test]
        fn analytic_gradients_match_central_differences(x in -0.9f64..0.9, y in -0.9f64..0.9,
                                                        kind in 0usize..3) {
            let kind = [FieldKind::Quadratic, FieldKind::KoditschekRimon, FieldKind::PaperEq4][kind];
            let f = world(kind);
            let p = vec2(x, y);
            let (beta, _) = f.beta(p);
            prop_assume!(beta > 1e-3);
            prop_assume!(p.norm() < 0.95);
            let (_, g) = f.eval(p);
            let (n, err) = numeric_grad_with_error(|q| f.phi(q), p);
            prop_assert!((g - n).norm() <= 1e-6 * n.norm().max(1.0) + err, "{g:?} vs {n:?}");
            let (_, gb) = f.beta(p);
            let (nb, err) = numeric_grad_with_error(|q| f.beta(q).0, p);
            prop_assert!(
                (gb - nb).norm() <= 1e-6 * nb.norm().max(1.0) + err,
                "β: {gb:?} vs {nb:?}"
            );
        }
    }

    fn numeric_hessian(f: &Field, x: Vec2) -> Mat2 {
        numeric_hessian_with_error(|q| f.grad(q), x).0
    }

    #[test]
    fn hessian_at_the_goal_is_finite_and_positive() {
        for kind in [
            FieldKind::Quadratic,
            FieldKind::KoditschekRimon,
            FieldKind::PaperEq4,
        ] {
            for kappa in [1.0, 2.5] {
                let mut f = world(kind);
                f.kappa = kappa;
                let h = f.hessian(f.goal);
                assert!(h.iter().all(|v| v.is_finite()), "{kind:?} κ={kappa}: {h:?}");
                let n = numeric_hessian(&f, f.goal);
                assert!(
                    (h - n).norm() <= 1e-6 * n.norm().max(1.0),
                    "{kind:?}: {h:?} vs {n:?}"
                );
                assert!(h[(0, 0)] > 0.0 && h.determinant() > 0.0);
            }
        }
    }

    proptest! {
        #[test]
        fn analytic_hessian_matches_central_differences(
            rho in 0.0f64..0.99,
            angle in 0.0f64..std::f64::consts::TAU,
            kind in 0usize..3,
            kappa in 0.5f64..8.0,
        ) {
            let kind = [FieldKind::Quadratic, FieldKind::KoditschekRimon, FieldKind::PaperEq4][kind];
            let mut f = world(kind);
            f.kappa = kappa;
            // Inside the workspace disk (R = 1), away from the goal and the obstacles.
            let p = vec2(rho * angle.cos(), rho * angle.sin());
            let (beta, _) = f.beta(p);
            prop_assume!(beta > 1e-3);
            prop_assume!((p - f.goal).norm() > 1e-3);
            let h = f.hessian(p);
            prop_assert!((h - h.transpose()).norm() <= 1e-12 * h.norm().max(1.0));
            let (n, err) = numeric_hessian_with_error(|q| f.grad(q), p);
            prop_assert!((h - n).norm() <= 1e-6 * n.norm().max(1.0) + err, "{h:?} vs {n:?}");
            let (b2, gb2, hb) = f.beta_hessian(p);
            let (b1, gb1) = f.beta(p);
            prop_assert_eq!(b1, b2);
            prop_assert!((gb1 - gb2).norm() <= 1e-14 * gb1.norm().max(1.0));
            let (nb, err) = numeric_hessian_with_error(|q| f.beta(q).1, p);
            prop_assert!(
                (hb - nb).norm() <= 1e-6 * nb.norm().max(1.0) + err,
                "β: {hb:?} vs {nb:?}"
            );
        }
    }
}
