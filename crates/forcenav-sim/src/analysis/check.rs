//! Design checks of a scenario's gains (what `forcenav check` prints).
//!
//! - the inequalities (23) of Prop. 2 for the contact K_D, K_F, K_I and the scenario's K;
//! - the eigenvalues of A in (17) (η = (1, 0); the spectrum does not depend on η's direction);
//! - whether P of (21) is positive definite, and its eigenvalues;
//! - the strict speed-ratio bound of paper-notes item 6;
//! - the poles of the normal-direction closed loop with the spring cancelled by (3):
//!   s³ + K_D s² + K_F K s + K_I K = 0, with a warning when a pair is lightly damped;
//! - whether K_F f_d can hold the robot on a surface of curvature radius ρ at speed v_d
//!   (centripetal need v_d²/ρ against the proportional push K_F f_d available when f → 0), and
//!   the re-approach speed K_F f_d / K_D of the literal law after a loss of contact;
//! - the peak impact force of the sampled closed loop at the approach speed the field gives
//!   ([`super::impact`]), against a stated limit (a warning when it is exceeded).
//!
//! It reads only the scenario; it runs nothing.

use forcenav_control::math::Vec2;
use nalgebra::{Complex, Matrix3, Matrix4};
use serde::Serialize;

use crate::scenario::{Model, ObstacleSpec};

/// One checked condition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Condition {
    /// What is checked, with the numbers.
    pub what: String,
    /// Whether it holds.
    pub holds: bool,
}

/// Everything `forcenav check` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckReport {
    /// The three inequalities of (23).
    pub inequalities_23: Vec<Condition>,
    /// Eigenvalues of A of (17), (re, im).
    pub eigenvalues_a: Vec<(f64, f64)>,
    /// A is Hurwitz (every real part < 0).
    pub a_hurwitz: bool,
    /// Eigenvalues of P of (21).
    pub eigenvalues_p: Vec<f64>,
    /// P positive definite.
    pub p_positive_definite: bool,
    /// √(3λ/K)/(1 + √a).
    pub strict_speed_bound: f64,
    /// Poles of the normal loop, (re, im).
    pub normal_poles: Vec<(f64, f64)>,
    /// Smallest damping ratio among complex pole pairs (1 when all real).
    pub normal_min_damping: f64,
    /// Curvature radius used for the surface-following check (m).
    pub curvature_radius: f64,
    /// Sliding speed used (m/s).
    pub v_d: f64,
    /// v_d²/ρ (m/s²).
    pub centripetal_need: f64,
    /// K_F f_d (m/s²).
    pub push_available: f64,
    /// K_F f_d / K_D (m/s).
    pub reapproach_speed: f64,
    /// The closed loops sampled at the control period with the command held (free, sliding,
    /// normal; `forcenav_control::supervisor::sampled`): each holds when ρ < 1.
    pub sampled_loops: Vec<Condition>,
    /// The impact prediction ([`super::impact`]); `None` for an arm (its task-space inertia
    /// is not the point mass the prediction integrates).
    pub impact: Option<super::impact::ImpactReport>,
    /// Warnings (do not fail the check).
    pub warnings: Vec<String>,
    /// Every condition holds.
    pub ok: bool,
}

/// Smallest radius of curvature among the obstacles' convex features (disk and sphere radii,
/// capsule radii, rounded-box radii and box roundings); `None` without obstacles.
pub fn min_curvature_radius(obstacles: &[ObstacleSpec]) -> Option<f64> {
    fn walk(o: &ObstacleSpec, best: &mut Option<f64>) {
        let r = match o {
            ObstacleSpec::Disk { radius, .. }
            | ObstacleSpec::Sphere { radius, .. }
            | ObstacleSpec::Capsule { radius, .. } => *radius,
            ObstacleSpec::RoundedBox { radius, .. }
            | ObstacleSpec::Box {
                rounding: radius, ..
            } => {
                if *radius > 0.0 {
                    *radius
                } else {
                    return;
                }
            }
            ObstacleSpec::Group { members, .. } => {
                for m in members {
                    walk(m, best);
                }
                return;
            }
        };
        *best = Some(best.map_or(r, |b: f64| b.min(r)));
    }
    let mut best = None;
    for o in obstacles {
        walk(o, &mut best);
    }
    best
}

fn cplx(v: impl IntoIterator<Item = Complex<f64>>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = v.into_iter().map(|c| (c.re, c.im)).collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    out
}

/// Checks `model` for an impact speed `impact_speed` (m/s; v_d = ratio × it) on a surface of
/// curvature radius `radius` (m; default: the smallest in the world).
pub fn check(model: &Model, impact_speed: f64, radius: Option<f64>) -> CheckReport {
    let c = &model.supervisor;
    let k = model.world.stiffness;
    let (kd, kf, ki) = (c.k_d_contact, c.k_f, c.k_i);
    let ineq: Vec<Condition> = c
        .gain_conditions_for(k)
        .iter()
        .map(|g| Condition {
            what: g.statement(),
            holds: g.holds,
        })
        .collect();
    let eta = Vec2::new(1.0, 0.0);
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0, -eta.x, -eta.y, 0.0,
        kf * k * eta.x, -kd, 0.0, ki * k * eta.x,
        kf * k * eta.y, 0.0, -kd, ki * k * eta.y,
        1.0, 0.0, 0.0, 0.0,
    );
    let eig_a = cplx(a.complex_eigenvalues().iter().copied());
    let a_hurwitz = eig_a.iter().all(|e| e.0 < 0.0);
    let mp = crate::analysis::monitor::MonitorParams::of(model);
    let mut eig_p: Vec<f64> = mp
        .p_matrix(eta)
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .collect();
    eig_p.sort_by(f64::total_cmp);
    let p_pd = eig_p.iter().all(|&l| l > 0.0);
    // Companion matrix of s³ + K_D s² + K_F K s + K_I K.
    #[rustfmt::skip]
    let comp = Matrix3::new(
        -kd, -kf * k, -ki * k,
        1.0, 0.0, 0.0,
        0.0, 1.0, 0.0,
    );
    let poles = cplx(comp.complex_eigenvalues().iter().copied());
    let min_zeta = poles
        .iter()
        .filter(|p| p.1.abs() > 1e-9)
        .map(|p| -p.0 / (p.0 * p.0 + p.1 * p.1).sqrt())
        .fold(1.0f64, f64::min);
    let rho = radius
        .or_else(|| min_curvature_radius(&model.spec.world.obstacles))
        .unwrap_or(f64::INFINITY);
    let v_d = (c.v_d_ratio * impact_speed).max(c.v_min);
    let need = v_d * v_d / rho;
    let push = kf * c.f_d;
    let reapproach = push / kd;
    let mut warnings = Vec::new();
    if min_zeta < 0.5 {
        warnings.push(format!(
            "normal force loop is oscillatory: damping ratio {min_zeta:.3} < 0.5 (poles {poles:?})"
        ));
    }
    if push < need {
        warnings.push(format!(
            "K_F·f_d = {push:.3e} m/s² is below v_d²/ρ = {need:.3e} m/s² (v_d = {v_d} m/s, ρ = {rho} m): the proportional force loop alone cannot hold a surface that curves this tightly; the integral must, and the literal law loses it when the integral has wound up"
        ));
    }
    let impact = model
        .arm
        .is_none()
        .then(|| super::impact::impact_report(model));
    if let Some(im) = &impact {
        let (what, p) = match &im.at_hit {
            Some(p) => ("at the first hit of the free motion", p),
            None => ("at the worst approach speed of the free motion", &im.worst),
        };
        if im.v_max > 0.0 && im.speed_bound > 1.05 * im.v_max {
            warnings.push(format!(
                "the free motion's terminal speed reaches {:.4} m/s on the known map, above field.v_max = {} m/s: the reshaped field bounds ‖∇φ̃‖ by K_D·v_max only where ‖∇φ‖ ≤ 2√(cφ) (paper-notes §2.19)",
                im.speed_bound, im.v_max
            ));
        }
        if p.peak_force > im.limit {
            warnings.push(format!(
                "predicted impact peak {:.3} N {what} (normal speed {:.4} m/s) exceeds the limit {} N ({}); field.v_max = v bounds the approach speed",
                p.peak_force, p.normal_speed, im.limit, im.limit_source
            ));
        }
    }
    let sampled: Vec<Condition> = c
        .sampled_loops(field_curvature(model))
        .iter()
        .map(|l| Condition {
            what: l.statement(),
            holds: l.holds(),
        })
        .collect();
    let ok = ineq.iter().all(|c| c.holds) && a_hurwitz && p_pd && sampled.iter().all(|c| c.holds);
    CheckReport {
        inequalities_23: ineq,
        eigenvalues_a: eig_a,
        a_hurwitz,
        eigenvalues_p: eig_p,
        p_positive_definite: p_pd,
        strict_speed_bound: c.strict_bound(),
        normal_poles: poles,
        normal_min_damping: min_zeta,
        curvature_radius: rho,
        v_d,
        centripetal_need: need,
        push_available: push,
        reapproach_speed: reapproach,
        sampled_loops: sampled,
        impact,
        warnings,
        ok,
    }
}

pub use super::monitor::field_curvature;

/// The sampled-data conditions that fail for `model`, as warnings (`forcenav validate`, and
/// `forcenav run` before it starts): each names the loop and its spectral radius.
pub fn sampled_data_warnings(model: &Model) -> Vec<String> {
    model
        .supervisor
        .sampled_loops(field_curvature(model))
        .iter()
        .filter(|l| !l.holds())
        .map(|l| format!("{} fails", l.statement()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::builtin;
    use crate::Spec;

    #[test]
    fn fig05_at_10_hz_fails_the_sampled_sliding_loop() {
        // At sim.control_rate = 10 each period multiplies fig05's sliding-velocity error by
        // 1 − K_D T = −2 and the run leaves the workspace (paper-notes §2.15), so `check` must
        // not say that every condition holds.
        let m = crate::scenario::apply_overrides(
            builtin("fig05-disk-pi").unwrap(),
            &["sim.control_rate=10".into()],
        )
        .unwrap()
        .compile()
        .unwrap();
        let r = check(&m, 0.066, None);
        assert!(!r.ok);
        assert!(!r.sampled_loops[1].holds, "{:?}", r.sampled_loops);
        assert!(r.sampled_loops[1]
            .what
            .contains("ρ = |1 − K_D T| = 2 < 1 at T = 0.1 s"));
        let w = sampled_data_warnings(&m);
        assert_eq!(w.len(), 1, "{w:?}");
        // At 1 kHz every sampled loop holds and nothing is warned.
        let m = Spec::from_toml(builtin("fig05-disk-pi").unwrap())
            .unwrap()
            .compile()
            .unwrap();
        assert!(sampled_data_warnings(&m).is_empty());
        assert!(check(&m, 0.066, None).sampled_loops.iter().all(|c| c.holds));
    }

    #[test]
    fn fig05_passes_and_its_normal_loop_matches_the_cubic() {
        let m = Spec::from_toml(builtin("fig05-disk-pi").unwrap())
            .unwrap()
            .compile()
            .unwrap();
        let r = check(&m, 0.066, None);
        assert!(r.ok, "{r:?}");
        assert!(r.a_hurwitz && r.p_positive_definite);
        // s³ + 30 s² + 500 s + 400: the slow real root ≈ −0.841.
        let slow = r
            .normal_poles
            .iter()
            .map(|p| p.0)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((slow + 0.841).abs() < 2e-3, "{slow}");
        for p in &r.normal_poles {
            let s = Complex::new(p.0, p.1);
            let v = s * s * s + 30.0 * s * s + 500.0 * s + 400.0;
            assert!(v.norm() < 1e-9, "{p:?} is not a root");
        }
        assert_eq!(r.curvature_radius, 0.01);
    }

    #[test]
    fn gains_that_break_23_fail() {
        let m = Spec::from_toml(builtin("stiffness-1e3").unwrap())
            .unwrap()
            .compile()
            .unwrap();
        let r = check(&m, 0.05, None);
        assert!(!r.ok);
        assert!(!r.inequalities_23[1].holds);
    }
}
