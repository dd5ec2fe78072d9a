//! Keeping contact at convex features: the slide speed that adapts to the surface the robot
//! feels, and the re-acquisition of a surface at the point where it was lost.
//!
//! What it is for: the paper's v_d is "a constant reference speed" (10), a fraction of the
//! impact speed. Round a convex feature of radius ρ at v_d the contact needs a normal
//! acceleration v_d²/ρ toward the surface; the force loop of (10) supplies K_F f_d (plus the
//! slowly growing integral) and the curvature feed-forward (§2.11e) at most its clamp, so a
//! fast slide over a small radius flies off tangentially. [`SlideSpeed::Adaptive`] modulates
//! the reference: v_d(t) = min(σ_f(t) v̄_d, √(a_max ρ̂(t))), with σ_f = min(1, ‖f‖/f_d) (slow
//! down while the force falls below f_d) and ρ̂ = |ẋ·τ|/|ω| the radius of curvature that the
//! rotation rate ω of the *sensed* normal implies (the estimator of
//! [`super::curvature::NormalRate`]). [`Reacquire::LastContact`] replaces the re-approach
//! along the held η of the robust recovery by a return to the last point where the force was
//! sensed (moved `depth` further along η), so that a surface lost at a convex edge is found
//! again where it was lost rather than along a straight tangent.
//!
//! What it is not: it reads no geometry (only the force reading, the robot's own position and
//! velocity and what it remembers of them), decides no mode and does not change the
//! episode's nominal v̄_d (the v_d of V_c and of the speed test: docs/paper-notes.md §2.11f).

use crate::math::VecN;

use super::curvature::{
    NormalRate, MIN_FIT_SAMPLES, MIN_NORMAL_COHERENCE, NORMAL_RATE_CAPACITY,
    SOFT_THRESHOLD_STD_ERRS,
};

/// Fraction of the adaptive slide speed's window that must hold samples before its radius
/// estimate is used.
const SLIDE_MIN_FILL: f64 = 0.25;

/// How the slide speed of the contact law (10) is chosen along an episode (docs/paper-notes.md
/// §2.11f).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SlideSpeed {
    /// The paper's reading: v_d constant for the episode, v̄_d = max(ratio‖ẋ(t_h)‖, v_min).
    Constant,
    /// v_d(t) = max(v_min, min(σ_f v̄_d, √(a_max ρ̂))) while the force is sensed, 0 while it is
    /// not; v̄_d (floored at `min_nominal`) at the hit sample; its growth is limited to `max_accel`. σ_f = min(1, ‖f‖/f_d); ρ̂ = |ẋ·τ|/|ω| from the sensed
    /// normal's rotation rate ω (soft-thresholded at two standard errors and used only when
    /// the window is coherent, as the curvature feed-forward does). The force integral of (10)
    /// then integrates max(Δf, −f_d), so that an impact's spike does not wind it down.
    Adaptive {
        /// a_max: the normal acceleration the slide may demand, v_d²/ρ̂ ≤ a_max (m/s²).
        max_normal_accel: f64,
        /// Regression window of ω (s), used when the curvature feed-forward is off (it shares
        /// the feed-forward's window otherwise).
        window: f64,
        /// Largest rate at which v_d(t) may grow (m/s²); it falls without limit.
        max_accel: f64,
        /// Floor of the episode's nominal slide speed: v̄_d = max(ratio‖ẋ(t_h)‖, v_min,
        /// `min_nominal`) (m/s), and the simplified speed test's reference
        /// max(‖ẋ(t_h)‖, v_min/ratio, `min_nominal`/ratio) with it. A slow hit (a re-touch just
        /// after an exit, an approach that ends near the goal) would otherwise fix a slide of a
        /// few mm/s for the whole episode (docs/paper-notes.md §2.11f: 254 s round a room at
        /// 9 mm/s); the adaptive law still slows wherever the surface or the force asks.
        min_nominal: f64,
    },
}

/// What the contact law does while the force is lost in contact mode (docs/paper-notes.md
/// §2.11f).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reacquire {
    /// The robust recovery's re-approach along the held η at `approach_speed` (§2.11), or
    /// nothing with the literal law.
    None,
    /// Go back to the last position at which the force was sensed, moved `depth` along the
    /// held η (into the surface): velocity reference g·(p − x), its norm capped at
    /// max(v̄_d, `approach_speed`).
    LastContact {
        /// Gain g of the return (1/s).
        gain: f64,
        /// How far beyond the remembered point, along η, the target lies (m).
        depth: f64,
    },
}

/// The slide speed of one contact sample under [`SlideSpeed::Adaptive`]: `v_bar` is the
/// episode's v̄_d, `fnorm` the measured force, `sensing` whether it is above f_on, `rate` the
/// normal-rate estimator (already fed this sample's force), `tau` the slide direction.
/// Returns v_d(t) (m/s); `None` under [`SlideSpeed::Constant`].
#[allow(clippy::too_many_arguments)]
pub fn adaptive_slide_speed<const D: usize>(
    mode: &SlideSpeed,
    rate: &NormalRate,
    t: f64,
    period: f64,
    window: f64,
    (v_bar, v_min, f_d): (f64, f64, f64),
    (fnorm, sensing): (f64, bool),
    v: VecN<D>,
    tau: VecN<D>,
) -> Option<f64> {
    let SlideSpeed::Adaptive {
        max_normal_accel, ..
    } = *mode
    else {
        return None;
    };
    if !sensing {
        return Some(0.0);
    }
    let mut v_d = v_bar * (fnorm / f_d).min(1.0);
    let window = window.min(NORMAL_RATE_CAPACITY as f64 * period);
    let min = ((SLIDE_MIN_FILL * window / period).round() as usize).max(MIN_FIT_SAMPLES);
    if let Some(e) = rate
        .rate(t, window, min)
        .filter(|e| e.coherence >= MIN_NORMAL_COHERENCE)
    {
        let w = (e.omega.abs() - SOFT_THRESHOLD_STD_ERRS * e.std_err).max(0.0);
        if w > 0.0 {
            // ρ̂ = |ẋ·τ|/|ω|; at least v_min of slide speed in the estimate (a robot that has
            // just stopped must not conclude ρ̂ = 0).
            let rho = v.dot(&tau).abs().max(v_min) / w;
            v_d = v_d.min((max_normal_accel * rho).sqrt());
        }
    }
    Some(v_d.max(v_min))
}

/// The re-acquisition velocity reference while the force is lost ([`Reacquire::LastContact`]):
/// g·(p − x) with p = `last` + depth·η, capped at `cap` (m/s). `None` under [`Reacquire::None`]
/// or before any force was sensed in the episode.
pub fn reacquire_velocity<const D: usize>(
    mode: &Reacquire,
    last: Option<VecN<D>>,
    x: VecN<D>,
    eta: VecN<D>,
    cap: f64,
) -> Option<VecN<D>> {
    let Reacquire::LastContact { gain, depth } = *mode else {
        return None;
    };
    let p = last? + depth * eta;
    let v = gain * (p - x);
    let n = v.norm();
    Some(if n > cap && n > 0.0 { v * (cap / n) } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    const ADAPTIVE: SlideSpeed = SlideSpeed::Adaptive {
        max_normal_accel: 0.05,
        window: 0.1,
        max_accel: 0.05,
        min_nominal: 0.02,
    };

    #[test]
    fn the_slide_slows_with_the_force_and_stops_when_it_is_lost() {
        let r = NormalRate::default();
        let tau = vec2(1.0, 0.0);
        let v = vec2(0.05, 0.0);
        let s = |f: f64, sensing: bool| {
            adaptive_slide_speed(
                &ADAPTIVE,
                &r,
                0.0,
                1e-3,
                0.1,
                (0.1, 1e-3, 0.1),
                (f, sensing),
                v,
                tau,
            )
            .unwrap()
        };
        assert_eq!(s(0.2, true), 0.1);
        assert!((s(0.05, true) - 0.05).abs() < 1e-15);
        assert_eq!(s(1e-6, true), 1e-3, "the floor v_min while sensed");
        assert_eq!(s(0.0, false), 0.0);
        let constant = SlideSpeed::Constant;
        assert_eq!(
            adaptive_slide_speed(
                &constant,
                &r,
                0.0,
                1e-3,
                0.1,
                (0.1, 1e-3, 0.1),
                (0.1, true),
                v,
                tau
            ),
            None
        );
    }

    #[test]
    fn on_a_circle_the_slide_is_limited_to_the_root_of_a_max_rho() {
        // Sliding at 0.1 m/s round a circle of radius 0.01 m: ω = 10 rad/s, ρ̂ = 0.01 m,
        // √(a_max ρ̂) = √(0.05 · 0.01) ≈ 0.0224 m/s.
        let (rho, speed) = (0.01, 0.1);
        let mut r = NormalRate::default();
        let mut last = 0.0;
        for k in 0..100 {
            let t = k as f64 * 1e-3;
            let th = speed / rho * t;
            let radial = vec2(th.cos(), th.sin());
            r.push(t, -0.1 * radial);
            let tau = vec2(-th.sin(), th.cos());
            last = adaptive_slide_speed(
                &ADAPTIVE,
                &r,
                t,
                1e-3,
                0.1,
                (0.2, 1e-3, 0.1),
                (0.1, true),
                speed * tau,
                tau,
            )
            .unwrap();
        }
        let want = (0.05f64 * rho).sqrt();
        assert!((last - want).abs() < 1e-6 * want, "{last} vs {want}");
    }

    #[test]
    fn reacquisition_returns_to_the_last_contact_beyond_it_and_is_capped() {
        let m = Reacquire::LastContact {
            gain: 10.0,
            depth: 1e-3,
        };
        let eta = vec2(0.0, -1.0);
        let v = reacquire_velocity(&m, Some(vec2(0.0, 0.0)), vec2(0.002, 0.004), eta, 1.0).unwrap();
        assert!((v - vec2(-0.02, -0.05)).norm() < 1e-15, "{v:?}");
        let v = reacquire_velocity(&m, Some(vec2(0.0, 0.0)), vec2(0.0, 1.0), eta, 0.005).unwrap();
        assert!((v.norm() - 0.005).abs() < 1e-15);
        assert_eq!(
            reacquire_velocity(&m, None, vec2(0.0, 1.0), eta, 0.005),
            None
        );
        assert_eq!(
            reacquire_velocity(
                &Reacquire::None,
                Some(vec2(0.0, 0.0)),
                vec2(0.0, 1.0),
                eta,
                1.0
            ),
            None
        );
    }
}
