//! The task-space inertia Λ = (J M⁻¹ Jᵀ)⁻¹ the computed-torque law (16) believes in: its
//! eigenvalues at one configuration and their bounds over a sample of configurations, for the
//! supervisor's strict speed test.
//!
//! What it is not: it is not used in the control loop (it allocates).

use nalgebra::DMatrix;

use crate::arm::{damped_pinv, ArmData, ArmModel};

/// The eigenvalues (λ_min, λ_max) of the task-space inertia Λ = (J M⁻¹ Jᵀ)⁻¹ (kg) at `q`,
/// with J the tip Jacobian of `kinematics` and M the joint inertia of `dynamics` — the tip
/// inertia the computed-torque law (16) believes in. None where J M⁻¹ Jᵀ is singular.
/// Allocates (not for the control loop).
pub fn task_inertia_eigenvalues(
    kinematics: &ArmModel,
    dynamics: &ArmModel,
    q: &[f64],
) -> Option<(f64, f64)> {
    let n = kinematics.n_links();
    assert_eq!(dynamics.n_links(), n, "models of different arms");
    let mut data = ArmData::new(dynamics);
    let m = crate::arm::crba(dynamics, &mut data, q).clone();
    let mut j = DMatrix::zeros(2, n);
    kinematics.tip_jacobian_into(q, &mut j);
    let chol = m.cholesky()?;
    let minv_jt = chol.solve(&j.transpose());
    let a = &j * minv_jt; // J M⁻¹ Jᵀ, 2×2 symmetric
    let (a00, a01, a11) = (a[(0, 0)], 0.5 * (a[(0, 1)] + a[(1, 0)]), a[(1, 1)]);
    let mean = 0.5 * (a00 + a11);
    let r = (0.25 * (a00 - a11) * (a00 - a11) + a01 * a01).sqrt();
    let ev_max = mean + r;
    let ev_min = (a00 * a11 - a01 * a01) / ev_max;
    if !(ev_min > 0.0 && ev_max.is_finite()) {
        return None;
    }
    Some((1.0 / ev_max, 1.0 / ev_min))
}

/// Bounds of the eigenvalues of Λ over a coarse sample of configurations: θ₁ = 0 (Λ's
/// eigenvalues do not depend on the base angle) and θ₂…θₙ on a Kronecker sequence of 2048
/// points in [−π, π)^(n−1), keeping those with σ_min(J) ≥ `eps` — the region where the
/// damped pseudoinverse is exact, so that (2) holds. (0, ∞) when none qualifies (n = 1).
pub(super) fn sampled_inertia_bounds(
    kinematics: &ArmModel,
    dynamics: &ArmModel,
    eps: f64,
) -> (f64, f64) {
    const SAMPLES: usize = 2048;
    let n = kinematics.n_links();
    let mut q = vec![0.0; n];
    let mut j = DMatrix::zeros(2, n);
    let mut p = DMatrix::zeros(n, 2);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    // Irrational steps: fractional parts of √(prime).
    const PRIMES: [f64; 19] = [
        2.0, 3.0, 5.0, 7.0, 11.0, 13.0, 17.0, 19.0, 23.0, 29.0, 31.0, 37.0, 41.0, 43.0, 47.0, 53.0,
        59.0, 61.0, 67.0,
    ];
    let sample = |k: usize, q: &mut [f64]| {
        for (i, qi) in q.iter_mut().enumerate().skip(1) {
            let a = PRIMES[i - 1].sqrt().fract();
            let u = (0.5 + k as f64 * a).fract();
            *qi = -std::f64::consts::PI + 2.0 * std::f64::consts::PI * u;
        }
    };
    for k in 0..SAMPLES {
        sample(k, &mut q);
        kinematics.tip_jacobian_into(&q, &mut j);
        if damped_pinv(&j, 0.0, 0.0, &mut p).sigma_min < eps {
            continue;
        }
        if let Some((a, b)) = task_inertia_eigenvalues(kinematics, dynamics, &q) {
            lo = lo.min(a);
            hi = hi.max(b);
        }
    }
    if lo.is_finite() {
        (lo, hi)
    } else {
        (0.0, f64::INFINITY)
    }
}
