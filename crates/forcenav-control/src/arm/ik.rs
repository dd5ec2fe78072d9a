//! Inverse kinematics of the tip: the damped pseudoinverse of (13)/(15) and a damped
//! least-squares position solver.
//!
//! What it is for: [`damped_pinv`], J† = Jᵀ(JJᵀ + λ²I)⁻¹ with damping only near
//! singularities, which the redundancy resolution (13) and (15) uses at every control step;
//! and [`tip_inverse_kinematics`], joint angles that put the tip at a point (an arm's start
//! configuration).
//!
//! What it is not: no posture optimisation or joint limits; only the tip's position (2
//! task coordinates) is solved for.

use nalgebra::DMatrix;

use super::model::ArmModel;
#[cfg(doc)]
use crate::arm::paper_3r;
use crate::math::Vec2;

/// What [`damped_pinv`] found and used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinvInfo {
    /// The smallest singular value σ_min of J.
    pub sigma_min: f64,
    /// The damping λ² that was applied (0 away from singularities).
    pub lambda_sq: f64,
}

/// The damped pseudoinverse J† = Jᵀ(JJᵀ + λ²I)⁻¹ of a 2×n Jacobian, into `out` (n×2).
///
/// Damping only near singularities (Nakamura; Maciejewski): λ² = 0 when σ_min(J) ≥ `eps`,
/// else λ² = `lambda_max`²(1 − (σ_min/`eps`)²). σ_min² is the smaller eigenvalue of the 2×2
/// JJᵀ, computed as det/λ_max for accuracy near singularities. If JJᵀ + λ²I is singular
/// (J = 0 with `lambda_max` = 0, or a rank-deficient J with `eps` = 0), `out` is zero.
/// Allocates nothing.
///
/// ```
/// use forcenav_control::arm::damped_pinv;
/// use nalgebra::DMatrix;
/// let j = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, 2.0, 0.0]);
/// let mut p = DMatrix::zeros(3, 2);
/// let info = damped_pinv(&j, 0.1, 1e-3, &mut p);
/// assert_eq!(info.lambda_sq, 0.0);
/// assert!((&j * &p - DMatrix::<f64>::identity(2, 2)).norm() < 1e-15);
/// ```
pub fn damped_pinv(
    j: &DMatrix<f64>,
    lambda_max: f64,
    eps: f64,
    out: &mut DMatrix<f64>,
) -> PinvInfo {
    let n = j.ncols();
    assert_eq!(j.nrows(), 2, "damped_pinv takes a 2×n Jacobian");
    assert_eq!(out.shape(), (n, 2), "the pseudoinverse must be n×2");
    let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let (x, y) = (j[(0, k)], j[(1, k)]);
        a += x * x;
        b += x * y;
        d += y * y;
    }
    let mean = 0.5 * (a + d);
    let r = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let ev_max = mean + r;
    let ev_min = if ev_max > 0.0 {
        ((a * d - b * b) / ev_max).max(0.0)
    } else {
        0.0
    };
    let sigma_min = ev_min.sqrt();
    let lambda_sq = if sigma_min >= eps {
        0.0
    } else {
        let ratio = sigma_min / eps;
        lambda_max * lambda_max * (1.0 - ratio * ratio)
    };
    let (a, d) = (a + lambda_sq, d + lambda_sq);
    let det = a * d - b * b;
    if !(det > 0.0 && det.is_finite()) {
        out.fill(0.0);
        return PinvInfo {
            sigma_min,
            lambda_sq,
        };
    }
    // (JJᵀ + λ²I)⁻¹ = [d −b; −b a] / det.
    let (i00, i01, i11) = (d / det, -b / det, a / det);
    for k in 0..n {
        let (x, y) = (j[(0, k)], j[(1, k)]);
        out[(k, 0)] = x * i00 + y * i01;
        out[(k, 1)] = x * i01 + y * i11;
    }
    PinvInfo {
        sigma_min,
        lambda_sq,
    }
}

/// Joint angles (rad) that put the tip at `target` (m): Levenberg–Marquardt (damped least
/// squares) from `seed`, Δq = Jᵀ(JJᵀ + μ²I)⁻¹ e, with μ raised when a step does not reduce
/// the error and lowered when it does. For a redundant arm the solution is the one the
/// iteration reaches from `seed` (no posture optimisation). Returns the smallest tip error
/// (m) reached when it does not get within `tol` in `max_iter` steps (a target out of reach,
/// or a seed at a singularity).
///
/// ```
/// use forcenav_control::arm::{paper_3r, tip_inverse_kinematics};
/// use forcenav_control::math::vec2;
/// let arm = paper_3r();
/// let q = tip_inverse_kinematics(&arm, vec2(0.3, 0.5), &[0.5, -0.5, 0.5], 1e-12, 200).unwrap();
/// assert!((arm.tip_position(&q) - vec2(0.3, 0.5)).norm() < 1e-12);
/// // Out of reach (0.8 m): the best it can do is ≈ 0.2 m short.
/// let e = tip_inverse_kinematics(&arm, vec2(1.0, 0.0), &[0.5, -0.5, 0.5], 1e-12, 200).unwrap_err();
/// assert!((e - 0.2).abs() < 1e-6);
/// ```
pub fn tip_inverse_kinematics(
    model: &ArmModel,
    target: Vec2,
    seed: &[f64],
    tol: f64,
    max_iter: usize,
) -> Result<Vec<f64>, f64> {
    let n = model.n_links();
    assert_eq!(seed.len(), n, "one seed angle per joint");
    let mut q = seed.to_vec();
    let mut trial = q.clone();
    let mut j = DMatrix::zeros(2, n);
    let mut err = target - model.tip_position(&q);
    let mut mu2 = 1e-4;
    for _ in 0..max_iter {
        if err.norm() <= tol {
            return Ok(q);
        }
        model.tip_jacobian_into(&q, &mut j);
        let (mut a, mut b, mut d) = (mu2, 0.0, mu2);
        for k in 0..n {
            let (x, y) = (j[(0, k)], j[(1, k)]);
            a += x * x;
            b += x * y;
            d += y * y;
        }
        let det = a * d - b * b;
        // w = (JJᵀ + μ²I)⁻¹ e, then Δq = Jᵀ w.
        let w = Vec2::new(d * err.x - b * err.y, a * err.y - b * err.x) / det;
        for k in 0..n {
            trial[k] = q[k] + j[(0, k)] * w.x + j[(1, k)] * w.y;
        }
        let e_trial = target - model.tip_position(&trial);
        if e_trial.norm() < err.norm() {
            q.copy_from_slice(&trial);
            err = e_trial;
            mu2 = (mu2 * 0.1).max(1e-12);
        } else {
            mu2 *= 10.0;
            if mu2 > 1e6 {
                break;
            }
        }
    }
    if err.norm() <= tol {
        Ok(q)
    } else {
        Err(err.norm())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{paper_3r, paper_3r_start, tip_jacobian, ArmData};

    #[test]
    fn damped_pinv_away_from_and_at_singularities() {
        let model = paper_3r();
        let mut data = ArmData::new(&model);
        let mut p = DMatrix::zeros(3, 2);
        // Regular: J J† = I, and it equals the Moore–Penrose pseudoinverse.
        let q = paper_3r_start();
        let j = tip_jacobian(&model, &mut data, &q).clone();
        let info = damped_pinv(&j, 0.05, 1e-3, &mut p);
        assert_eq!(info.lambda_sq, 0.0);
        assert!((&j * &p - DMatrix::<f64>::identity(2, 2)).norm() < 1e-12);
        let svd = j.clone().svd(true, true);
        let mp = svd.clone().pseudo_inverse(1e-12).unwrap();
        assert!((&p - mp).norm() < 1e-10);
        assert!((info.sigma_min - svd.singular_values.min()).abs() < 1e-12);
        // Stretched arm: σ_min = 0, full damping λ_max², finite output.
        let j = tip_jacobian(&model, &mut data, &[0.3, 0.0, 0.0]).clone();
        let info = damped_pinv(&j, 0.05, 1e-2, &mut p);
        assert!(info.sigma_min < 1e-7, "{info:?}");
        assert!((info.lambda_sq - 0.0025).abs() < 1e-12);
        let jjt = &j * j.transpose() + DMatrix::<f64>::identity(2, 2) * info.lambda_sq;
        let want = j.transpose() * jjt.try_inverse().unwrap();
        assert!((&p - want).norm() < 1e-10);
        // Near-singular: the damping follows 1 − (σ/ε)².
        let j = tip_jacobian(&model, &mut data, &[0.3, 0.01, 0.0]).clone();
        let s = j.clone().svd(false, false).singular_values.min();
        let eps = 10.0 * s;
        let info = damped_pinv(&j, 0.05, eps, &mut p);
        assert!(
            (info.sigma_min - s).abs() < 1e-10 * s,
            "{} vs {s}",
            info.sigma_min
        );
        assert!((info.lambda_sq - 0.0025 * (1.0 - 0.01)).abs() < 1e-9);
        // J = 0 without damping: zero.
        let z = DMatrix::zeros(2, 3);
        let info = damped_pinv(&z, 0.0, 1e-3, &mut p);
        assert_eq!(info.sigma_min, 0.0);
        assert_eq!(p, DMatrix::zeros(3, 2));
    }
}
