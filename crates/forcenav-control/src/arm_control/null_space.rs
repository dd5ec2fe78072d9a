//! The null-space term of the redundancy resolution: h = K_o ∂β/∂θ of (14) over control points.
//!
//! What it is for: β of (5) evaluated at the control points along the links ([`control_points`])
//! against the known obstacles and the touched points ([`super::TouchMemory`]), and its
//! gradient in joint space by the product rule through each control point's Jacobian —
//! literally ([`NullSpaceGradient::Product`]), as ∂ln β/∂θ ([`NullSpaceGradient::Log`]), or
//! as ∂ln β/∂θ with a bound on its curvature that the caller turns into a gain bound stable at
//! the control rate ([`NullSpaceGradient::Bounded`], [`curvature_gain`]; paper-notes §2.16c).
//! The factors come from [`crate::field::beta`], the same terms the navigation field uses.
//!
//! What it is not: it does not project h into the null space of J (that is (13), in
//! [`crate::arm_control`]), it does not remember touched points, and it is not a collision
//! checker: control points only make collisions unlikely (Sec. 2, Fig. 13).

use nalgebra::DVector;

use super::touch_memory::TouchMemory;
use crate::arm::ArmModel;
use crate::field::{BetaProduct, BetaProductHessian, KnownObstacle};
use crate::math::{cross, Mat2, Vec2};

/// The floor of β_c in the log forms' 1/β_c.
const LOG_FLOOR: f64 = 1e-3;

/// How the null-space vector h of (14) is built from β of (5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NullSpaceGradient {
    /// h = K_o ∂β/∂θ (literal). β is a product over control points × obstacles: with many
    /// touched points it is tiny (1e-18 for one contact trace along a link) and so is h.
    Product,
    /// h = K_o Σ_c J_cᵀ ∇β_c / max(β_c, 1e-3) = K_o ∂ln β/∂θ (each factor floored at 1e-3):
    /// the same ascent directions, scaled per control point instead of by the whole product.
    /// Near a touched point ln β behaves as ln ‖x − x_o‖², whose curvature 2/‖x − x_o‖² has
    /// no bound: sampled at T the term oscillates and grows once K_o·L·T > 2 (paper-notes
    /// §2.16c, with the divergence seen on the perturbed fig12 worlds).
    Log,
    /// The log form's direction with a gain bounded at the control rate: h = s K_o ∂ln β/∂θ,
    /// s = min(1, c / (K_o L̂ T)), where L̂ bounds the joint-space curvature of ln β at θ
    /// (`NullSpaceTerm::beta_gradient`) and c = [`STABLE_STEP`] < 2, so that the sampled
    /// loop θ̇_d = h(θ) meets the condition K·L·T < 2 derived in paper-notes §2.16c. Far from
    /// touched points s = 1 and it is the log form.
    Bounded,
}

/// c of [`NullSpaceGradient::Bounded`]: the bound on K_o·s·L̂·T, half the stability limit 2 of
/// the sampled loop (paper-notes §2.16c), so that L̂ may underestimate the curvature over one
/// step by a factor of 2.
pub const STABLE_STEP: f64 = 1.0;

/// The gain factor s = min(1, c/(k_o·L̂·T)) of [`NullSpaceGradient::Bounded`] for the curvature
/// bound `curvature` = L̂ (1/rad², as returned by `NullSpaceTerm::beta_gradient`), the gain
/// `k_o` (1/s) and the control period `period` T (s); 1 when L̂ = 0 or k_o = 0.
///
/// ```
/// use forcenav_control::arm_control::null_space::curvature_gain;
/// assert_eq!(curvature_gain(5.0, 1e-3, 10.0), 1.0); // 5 · 10 · 1e-3 = 0.05 ≤ 1
/// assert_eq!(curvature_gain(5.0, 1e-3, 1e4), 0.02); // scaled to K·L·T = 1
/// ```
pub fn curvature_gain(k_o: f64, period: f64, curvature: f64) -> f64 {
    let klt = k_o * curvature * period;
    if klt > STABLE_STEP {
        STABLE_STEP / klt
    } else {
        1.0
    }
}

/// Spectral norm of a symmetric 2×2 matrix (its largest |eigenvalue|).
fn sym_norm(h: &Mat2) -> f64 {
    let (a, b, d) = (h[(0, 0)], 0.5 * (h[(0, 1)] + h[(1, 0)]), h[(1, 1)]);
    let mean = 0.5 * (a + d);
    let r = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    mean.abs() + r
}

/// The control points of `model` every `spacing` along each link, as (link, s): from each
/// joint s = 0, spacing, 2·spacing, … below the link's length, then its end s = l; a joint
/// is listed once, as the end of the link before it (the base point is the first entry, the
/// tip the last).
///
/// # Panics
/// If `spacing` is not positive and finite.
pub fn control_points(model: &ArmModel, spacing: f64) -> Vec<(usize, f64)> {
    assert!(
        spacing.is_finite() && spacing > 0.0,
        "the control-point spacing must be positive and finite, not {spacing}"
    );
    let mut out = Vec::new();
    for (i, l) in model.links().iter().enumerate() {
        let first = if i == 0 { 0 } else { 1 };
        let mut k = first;
        loop {
            let s = k as f64 * spacing;
            // A point within a hair of the end is the end.
            if s >= l.length - 1e-9 * l.length {
                break;
            }
            out.push((i, s));
            k += 1;
        }
        out.push((i, l.length));
    }
    out
}

/// What β and ∂β/∂θ of (14) are evaluated over: the control points along the links of the
/// kinematics model, each felt by the known obstacles and by the touched points within
/// `touch_d`.
pub(super) struct NullSpaceTerm<'a> {
    /// The controller's kinematics model.
    pub kinematics: &'a ArmModel,
    /// The control points (link, s); the last one is the tip.
    pub points: &'a [(usize, f64)],
    /// Known obstacles of the map (terms β_co of (5)).
    pub known: &'a [KnownObstacle],
    /// The touched points.
    pub touched: &'a TouchMemory,
    /// Influence distance d of a touched point (m); also the radius around the tip whose
    /// control points are left out.
    pub touch_d: f64,
    /// The literal or the logarithmic form.
    pub mode: NullSpaceGradient,
    /// N = I − J†J of (13) (n×n): the bounded form's L̂ takes the first-order term along the
    /// directions h can move in, ‖J_c N‖²_F instead of ‖J_c‖²_F.
    pub null_projector: &'a nalgebra::DMatrix<f64>,
}

impl NullSpaceTerm<'_> {
    /// β of (5) at `q` over the control points except the tip and those within `touch_d` of
    /// it, × (known obstacles ∪ touched points within `touch_d`); ∂β/∂θ into `dbeta` by the
    /// product rule, ∂β/∂θ = Σ_c (Π_{c′≠c} β_c′) J_cᵀ ∇β_c (no division: a zero factor is
    /// fine), or Σ_c J_cᵀ ∇β_c / max(β_c, 1e-3) for [`NullSpaceGradient::Log`] and
    /// [`NullSpaceGradient::Bounded`]. `joints` (n + 1 entries) receives the joint positions.
    /// Returns (β, L̂): L̂ (1/rad²) is computed for [`NullSpaceGradient::Bounded`] only (0
    /// otherwise), a bound on the spectral norm of the Jacobian of the returned gradient,
    /// L̂ = Σ_c (‖J_c N‖²_F κ_c + ‖g_c‖ S_c) (N = `null_projector`), with g_c = ∇β_c / max(β_c, 1e-3), κ_c the spectral
    /// norm of its Jacobian in x (∇²β_c/β_c − g_c g_cᵀ, or ∇²β_c/10⁻³ below the floor) and
    /// S_c = (Σ_{j,k ≤ link} ‖x_c − o_max(j,k)‖²)^½ the bound of ∂J_cᵀ/∂θ (paper-notes
    /// §2.16c). Allocates nothing.
    pub(super) fn beta_gradient(
        &self,
        q: &[f64],
        joints: &mut [Vec2],
        dbeta: &mut DVector<f64>,
    ) -> (f64, f64) {
        let kin = self.kinematics;
        kin.joint_positions_into(q, joints);
        let tip = joints[joints.len() - 1];
        let near = self.touch_d * (1.0 + 1e-9);
        let near2 = near * near;
        let d = self.touch_d;
        let mut beta = 1.0;
        let mut curvature = 0.0;
        dbeta.fill(0.0);
        let last = self.points.len() - 1;
        for &(link, s) in &self.points[..last] {
            let (o0, o1) = (joints[link], joints[link + 1]);
            let x = o0 + (s / kin.links()[link].length) * (o1 - o0);
            if (x - tip).norm_squared() <= near2 {
                continue;
            }
            if self.mode == NullSpaceGradient::Bounded {
                // β_c with its Hessian, g_c = ∇ln β_c (floored) and its curvature κ_c.
                let mut p = BetaProductHessian::ONE;
                for o in self.known {
                    p.mul(o.beta_hessian(x));
                }
                if d > 0.0 {
                    self.touched.for_each_within(x, d, |c| {
                        p.mul(KnownObstacle::Point { center: c, d }.beta_hessian(x));
                    });
                }
                let (bc, gc) = (p.value, p.grad);
                if bc == 1.0 && gc == Vec2::zeros() {
                    continue;
                }
                let (gl, kappa) = if bc >= LOG_FLOOR {
                    let gl = gc / bc;
                    (gl, sym_norm(&(p.hess / bc - gl * gl.transpose())))
                } else {
                    (gc / LOG_FLOOR, sym_norm(&(p.hess / LOG_FLOOR)))
                };
                let mut s2 = 0.0;
                // ‖J_c N‖²_F: column j of J_c is R(90°)(x − o_j) for j ≤ link.
                let np = self.null_projector;
                let mut jf2 = 0.0;
                for k in 0..np.ncols() {
                    let mut col = Vec2::zeros();
                    for (j, o) in joints.iter().enumerate().take(link + 1) {
                        col += crate::math::rot90(x - o) * np[(j, k)];
                    }
                    jf2 += col.norm_squared();
                }
                for (j, db) in dbeta.iter_mut().enumerate().take(link + 1) {
                    let r = x - joints[j];
                    *db += cross(r, gl);
                    let r2 = r.norm_squared();
                    // Σ_{k ≤ link} ‖x − o_max(j,k)‖²: k ≤ j gives r_j, k > j gives r_k.
                    s2 += (j + 1) as f64 * r2;
                    for o in &joints[j + 1..=link] {
                        s2 += (x - o).norm_squared();
                    }
                }
                curvature += jf2 * kappa + gl.norm() * s2.sqrt();
                beta *= bc;
                continue;
            }
            // β_c = Π_o β_co(x) and its gradient in x.
            let mut p = BetaProduct::ONE;
            for o in self.known {
                p.mul(o.beta(x));
            }
            if d > 0.0 {
                self.touched.for_each_within(x, d, |c| {
                    p.mul(KnownObstacle::Point { center: c, d }.beta(x));
                });
            }
            let (bc, gc) = (p.value, p.grad);
            if bc == 1.0 && gc == Vec2::zeros() {
                continue;
            }
            if self.mode == NullSpaceGradient::Log {
                // ∂ln β/∂θ = Σ_c J_cᵀ ∇β_c/β_c, each β_c floored at 1e-3.
                let gl = gc / bc.max(LOG_FLOOR);
                for (j, db) in dbeta.iter_mut().enumerate().take(link + 1) {
                    *db += cross(x - joints[j], gl);
                }
                beta *= bc;
                continue;
            }
            // J_cᵀ∇β_c: column j of J_c is R(90°)(x_c − o_j) for j ≤ link, zero beyond.
            for (j, db) in dbeta.iter_mut().enumerate() {
                let g = if j <= link {
                    cross(x - joints[j], gc)
                } else {
                    0.0
                };
                *db = *db * bc + beta * g;
            }
            beta *= bc;
        }
        (beta, curvature)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{paper_3r, paper_3r_start, PAPER_3R_LENGTHS};
    use crate::arm_control::test_util::*;
    use crate::arm_control::{ArmControlConfig, NullSpaceGradient};
    use crate::math::vec2;

    #[test]
    fn paper_arm_has_33_control_points_sharing_the_joints() {
        let model = paper_3r();
        let pts = control_points(&model, 0.025);
        assert_eq!(pts.len(), 33);
        let q = paper_3r_start();
        let pos: Vec<Vec2> = pts
            .iter()
            .map(|&(l, s)| model.point_on_link(&q, l, s))
            .collect();
        // Distinct.
        for i in 0..pos.len() {
            for j in 0..i {
                assert!(
                    (pos[i] - pos[j]).norm() > 0.02,
                    "points {i} and {j} coincide"
                );
            }
        }
        // Spacing 0.025 along each link, both ends included.
        for (link, len) in PAPER_3R_LENGTHS.into_iter().enumerate() {
            let mut s: Vec<f64> = pts.iter().filter(|p| p.0 == link).map(|p| p.1).collect();
            if link > 0 {
                s.insert(0, 0.0); // the joint, listed as the end of the link before
            }
            assert!((s[s.len() - 1] - len).abs() < 1e-15);
            for w in s.windows(2) {
                assert!((w[1] - w[0] - 0.025).abs() < 1e-12, "{s:?}");
            }
        }
        // The joints appear once each (as ends of links 0 and 1), the base and tip too.
        let mut joints = vec![Vec2::zeros(); 4];
        model.joint_positions_into(&q, &mut joints);
        for o in &joints {
            let k = pos.iter().filter(|p| (*p - o).norm() < 1e-12).count();
            assert_eq!(k, 1, "joint {o}");
        }
        assert_eq!(pts[0], (0, 0.0));
        assert_eq!(*pts.last().unwrap(), (2, 0.1));
        assert!((*pos.last().unwrap() - model.tip_position(&q)).norm() < 1e-15);
        // A spacing that does not divide the length still ends at the end.
        let pts = control_points(&model, 0.07);
        let l0: Vec<f64> = pts.iter().filter(|p| p.0 == 0).map(|p| p.1).collect();
        assert_eq!(l0.len(), 7);
        assert_eq!(*l0.last().unwrap(), 0.4);
    }

    #[test]
    fn log_null_space_is_the_gradient_of_ln_beta() {
        // With one touched point near the arm, ∂ln β/∂θ = ∂β/∂θ / β (one factor, β > 1e-3).
        let mut lit = obstacle_robot(1.0);
        let mut log = obstacle_robot(1.0);
        log.cfg.null_space = NullSpaceGradient::Log;
        let q = paper_3r_start();
        let b = lit.beta_gradient(&q);
        let g_lit = lit.dbeta.clone();
        log.beta_gradient(&q);
        let g_log = log.dbeta.clone();
        assert!(b > 1e-3 && b < 1.0, "β = {b}");
        // Per control point the log form divides by β_c, not by the whole product, so compare
        // directions: both ascend β.
        assert!(g_lit.dot(&g_log) > 0.0);
    }

    #[test]
    fn beta_gradient_matches_central_differences() {
        let mut r = obstacle_robot(1.0);
        let q0 = paper_3r_start();
        let mut rng = Rng(11);
        let mut checked = 0;
        for trial in 0..40 {
            let mut q = q0;
            if trial > 0 {
                for qi in q.iter_mut() {
                    *qi += rng.uniform(-0.08, 0.08);
                }
            }
            let beta = r.beta_gradient(&q);
            let g = r.dbeta.clone();
            if beta == 1.0 {
                continue;
            }
            assert!((0.0..1.0).contains(&beta));
            let h = 1e-6;
            let mut fd = DVector::zeros(3);
            for k in 0..3 {
                let (mut qp, mut qm) = (q, q);
                qp[k] += h;
                qm[k] -= h;
                fd[k] = (r.beta_gradient(&qp) - r.beta_gradient(&qm)) / (2.0 * h);
            }
            let err = (&g - &fd).norm();
            assert!(
                err <= 1e-6 * fd.norm().max(1.0),
                "q = {q:?}: analytic {g} vs central {fd}"
            );
            if g.norm() > 1e-2 {
                checked += 1;
            }
        }
        assert!(
            checked >= 20,
            "only {checked} configurations felt an obstacle"
        );
    }

    #[test]
    fn tip_and_control_points_near_it_are_left_out_of_beta() {
        let model = paper_3r();
        let q = paper_3r_start();
        let mut r = paper_robot(ArmControlConfig::example());
        // Touched points at the tip, just beyond it and beside it: no effect (the control
        // points of link 3 within 5 cm of the tip are left out, the others are too far).
        let tip = model.tip_position(&q);
        let e3 = (tip - model.point_on_link(&q, 2, 0.0)) / 0.1;
        assert!(r.touched_mut().insert(tip));
        assert!(r.touched_mut().insert(tip + 0.02 * e3));
        assert!(r.touched_mut().insert(tip + 0.03 * crate::math::rot90(e3)));
        let beta = r.beta_gradient(&q);
        assert_eq!(beta, 1.0);
        assert_eq!(r.dbeta.norm(), 0.0);
        // One near the wrist joint (link 2's end, 10 cm from the tip) is felt.
        r.touched_mut()
            .insert(model.point_on_link(&q, 1, 0.3) + vec2(0.0, 0.02));
        let beta = r.beta_gradient(&q);
        assert!(beta < 1.0 && r.dbeta.norm() > 0.0);
    }
}
