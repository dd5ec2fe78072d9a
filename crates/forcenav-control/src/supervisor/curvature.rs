//! Curvature feed-forward of the contact law: the normal acceleration a curved surface needs.
//!
//! What it is for: (17) analyses the contact law (10) along a fixed η, i.e. a flat surface.
//! Sliding over a curved one needs a normal acceleration the literal law can only produce
//! from Δf and ∫Δf; [`CurvatureCompensation::Measured`] estimates the rotation rate of the
//! *sensed* normal ([`NormalRate`]) and feeds the centripetal term forward (not in the paper;
//! docs/paper-notes.md §2.11e). The supervisor ([`crate::supervisor`]) adds it to u_s.
//!
//! What it is not: it never reads the obstacles' geometry (only the force direction the
//! sensor reports), it does not decide modes, and it allocates nothing (a fixed ring buffer).

use crate::math::{rot90, Vec2};

/// Feed-forward of the normal acceleration a curved surface needs (not in the paper; see
/// docs/paper-notes.md §2.11e).
///
/// The analysis of (17) is along a fixed η, i.e. a flat surface. Sliding at speed v_t over a
/// surface of radius R needs a normal acceleration v_t²/R toward the centre of curvature that
/// the literal law (10) can only produce from Δf and ∫Δf: on fig12's disk (R = 0.045 m for the
/// capsule tip, v_t = 0.016 m/s) that is 0.0055 m/s², more than the whole push K_F f_d =
/// 0.005 m/s², so the force sits far below f_d until ∫Δf has grown, at the integral's slow
/// pole −K_I/K_F (1.25 s). The compensation estimates the rotation rate ω of the *sensed*
/// normal η — the controller still never reads the geometry — and adds a_c η to u_s with
///
/// a_c = −ẋ · η̇ = −ω ẋ · R(90°)η,
///
/// which is v_t²/R on the outside of a circle, −v_t²/R on the inside of one and 0 on a flat
/// wall, so the PI of (10) is left with the flat-surface problem that (17) analyses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CurvatureCompensation {
    /// The literal law (10): no feed-forward.
    None,
    /// ω is the slope of a least-squares line through the (unwrapped) angle of the sensed
    /// force over the last `window` seconds of this episode, each sample weighted by ‖f‖²
    /// (the direction of a force near the noise floor is mostly noise: [`NormalRate`]),
    /// shrunk toward 0 by twice its standard error (soft threshold), and only when the
    /// window's directions are coherent ([`MIN_NORMAL_COHERENCE`]): a direction that is
    /// noise gives no push. a_c is applied while the force is sensed, once the window holds
    /// at least half its samples, clamped to ±`max_accel`.
    Measured {
        /// Regression window (s). The estimator holds the last [`NORMAL_RATE_CAPACITY`]
        /// samples, so the window in use is min(window, capacity × T).
        window: f64,
        /// Bound on |a_c| (m/s²).
        max_accel: f64,
    },
}

/// Capacity (samples) of the normal-rate estimator's ring buffer, fixed so that the
/// supervisor allocates nothing per step: the regression window is at most this many control
/// periods.
pub const NORMAL_RATE_CAPACITY: usize = 512;

/// Weighted least-squares estimate of the rotation rate of the sensed normal η over a sliding
/// window ([`CurvatureCompensation::Measured`]). A fixed-capacity ring of (t, unwrapped
/// angle, weight); the weight of a sample is ‖f‖², the inverse of its angle's variance under
/// additive sensor noise (σ/‖f‖ rad), so that near-zero forces hardly count when noise is on.
#[derive(Clone, Debug)]
pub struct NormalRate {
    t: [f64; NORMAL_RATE_CAPACITY],
    angle: [f64; NORMAL_RATE_CAPACITY],
    weight: [f64; NORMAL_RATE_CAPACITY],
    dir: [Vec2; NORMAL_RATE_CAPACITY],
    head: usize,
    len: usize,
}

impl Default for NormalRate {
    fn default() -> Self {
        NormalRate {
            t: [0.0; NORMAL_RATE_CAPACITY],
            angle: [0.0; NORMAL_RATE_CAPACITY],
            weight: [0.0; NORMAL_RATE_CAPACITY],
            dir: [Vec2::zeros(); NORMAL_RATE_CAPACITY],
            head: 0,
            len: 0,
        }
    }
}

impl NormalRate {
    /// Forget every sample (at a hit: the estimate belongs to one episode).
    pub fn clear(&mut self) {
        self.len = 0;
        self.head = 0;
    }

    /// Number of samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no sample is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Add the measured force `f` (non-zero) sensed at time `t`: its direction's angle,
    /// unwrapped against the previous sample so that a turn through ±π is continuous, with
    /// weight ‖f‖².
    pub fn push(&mut self, t: f64, f: Vec2) {
        let raw = f.y.atan2(f.x);
        let a = if self.len == 0 {
            raw
        } else {
            let last = (self.head + NORMAL_RATE_CAPACITY - 1) % NORMAL_RATE_CAPACITY;
            let prev = self.angle[last];
            let d = raw - prev;
            prev + (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI
        };
        self.t[self.head] = t;
        self.angle[self.head] = a;
        self.weight[self.head] = f.norm_squared();
        self.dir[self.head] = f / f.norm();
        self.head = (self.head + 1) % NORMAL_RATE_CAPACITY;
        self.len = (self.len + 1).min(NORMAL_RATE_CAPACITY);
    }

    /// Slope dθ/dt (rad/s) of the weighted least-squares line through the samples with time
    /// in (`now` − `window`, `now`], and its standard error, or None with fewer than
    /// `min_samples` of them.
    ///
    /// The standard error is √(Σw r² / ((n − 2) Σw (t − t̄)²)) with r the residuals: the
    /// weights ‖f‖² are inverse variances up to one common factor, which the residuals
    /// estimate. A clean line has a standard error at rounding level; a direction that is
    /// noise has one as large as the slope.
    ///
    /// ```
    /// use forcenav_control::math::vec2;
    /// use forcenav_control::supervisor::NormalRate;
    /// let mut r = NormalRate::default();
    /// for k in 0..100 {
    ///     let t = k as f64 * 1e-3;
    ///     let a = 0.7 * t + 3.1; // crosses +π: unwrapped
    ///     let f = 0.1 + 0.05 * (k % 3) as f64; // weights differ: a line is still a line
    ///     r.push(t, vec2(f * a.cos(), f * a.sin()));
    /// }
    /// let e = r.rate(0.099, 0.05, 10).unwrap();
    /// assert!((e.omega - 0.7).abs() < 1e-9 && e.std_err < 1e-9);
    /// ```
    pub fn rate(&self, now: f64, window: f64, min_samples: usize) -> Option<RateEstimate> {
        let idx = |k: usize| (self.head + NORMAL_RATE_CAPACITY - 1 - k) % NORMAL_RATE_CAPACITY;
        let (mut n, mut sw, mut st, mut sa) = (0usize, 0.0, 0.0, 0.0);
        let mut resultant = Vec2::zeros();
        for k in 0..self.len {
            let i = idx(k);
            if self.t[i] <= now - window {
                break;
            }
            let w = self.weight[i];
            sw += w;
            resultant += w * self.dir[i];
            st += w * (self.t[i] - now);
            sa += w * self.angle[i];
            n += 1;
        }
        if n < min_samples.max(3) || sw <= 0.0 {
            return None;
        }
        let (tm, am) = (st / sw, sa / sw);
        let (mut stt, mut sta, mut saa) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let i = idx(k);
            let w = self.weight[i];
            let (dt, da) = (self.t[i] - now - tm, self.angle[i] - am);
            stt += w * dt * dt;
            sta += w * dt * da;
            saa += w * da * da;
        }
        if stt <= 0.0 {
            return None;
        }
        let omega = sta / stt;
        let residual = (saa - omega * sta).max(0.0);
        Some(RateEstimate {
            omega,
            std_err: (residual / ((n - 2) as f64 * stt)).sqrt(),
            coherence: resultant.norm() / sw,
        })
    }
}

/// What [`NormalRate::rate`] estimates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateEstimate {
    /// Rotation rate of the sensed normal (rad/s).
    pub omega: f64,
    /// Its standard error (rad/s).
    pub std_err: f64,
    /// Weighted mean resultant length of the unit directions, |Σ w η| / Σ w, in [0, 1]:
    /// ≈ 1 for a normal that turns a little over the window, ≈ 1/√n for directions that are
    /// noise (whose unwrapped angle is a random walk, which a line may fit "significantly").
    pub coherence: f64,
}

/// Least coherence ([`RateEstimate::coherence`]) of the window for the curvature
/// feed-forward to act: 0.9 is a spread of about ±25° — a true normal over 0.1 s of sliding
/// turns by a few degrees, noise directions scatter over the circle.
pub const MIN_NORMAL_COHERENCE: f64 = 0.9;

impl CurvatureCompensation {
    /// One contact-mode sample of the feed-forward: records the sensed force `f` (norm
    /// `fnorm`, sensed when `sensing`, i.e. G_nc's witness holds) in `rate`, and returns
    /// a_c = −ω ẋ · R(90°)η (clamped to ±`max_accel`) when the estimate is ready and coherent,
    /// None otherwise (always None for [`CurvatureCompensation::None`]). ω is shrunk toward 0
    /// by two standard errors (soft threshold); the window in use is min(`window`,
    /// [`NORMAL_RATE_CAPACITY`] × `period`) and at least half of it must hold samples.
    #[allow(clippy::too_many_arguments)]
    pub fn feed_forward(
        &self,
        rate: &mut NormalRate,
        period: f64,
        t: f64,
        f: Vec2,
        fnorm: f64,
        sensing: bool,
        v: Vec2,
        eta: Vec2,
    ) -> Option<f64> {
        let CurvatureCompensation::Measured { window, max_accel } = *self else {
            return None;
        };
        if sensing && fnorm > 0.0 {
            rate.push(t, f);
        }
        let window = window.min(NORMAL_RATE_CAPACITY as f64 * period);
        let min = ((0.5 * window / period).round() as usize).max(2);
        if !sensing {
            return None;
        }
        let e = rate
            .rate(t, window, min)
            .filter(|e| e.coherence >= MIN_NORMAL_COHERENCE)?;
        // Soft threshold at two standard errors: a rate the data do not support (a
        // noise-dominated direction) gives no push.
        let w = e.omega.signum() * (e.omega.abs() - 2.0 * e.std_err).max(0.0);
        Some((-w * v.dot(&rot90(eta))).clamp(-max_accel, max_accel))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    #[test]
    fn normal_rate_weights_small_forces_less_and_forgets_old_samples() {
        let mut r = NormalRate::default();
        // 50 samples turning at 1 rad/s with 1 N, then 50 with a wild direction at 1 mN.
        for k in 0..100 {
            let t = k as f64 * 1e-3;
            let (a, f) = if k < 50 {
                (t, 1.0)
            } else {
                (if k % 2 == 0 { 1.0 } else { -1.0 }, 1e-3)
            };
            r.push(t, vec2(f * f64::cos(a), f * f64::sin(a)));
        }
        let w = r.rate(0.099, 0.1, 10).unwrap().omega;
        assert!((w - 1.0).abs() < 0.05, "ω = {w}");
        // A window that holds only the last 20 samples sees too few of them.
        assert_eq!(r.rate(0.099, 0.02, 21), None);
        assert_eq!(r.len(), 100);
        r.clear();
        assert!(r.is_empty());
    }

    #[test]
    fn no_feed_forward_when_off_or_not_sensing() {
        let mut r = NormalRate::default();
        let off = CurvatureCompensation::None;
        let f = vec2(0.0, -0.1);
        let eta = vec2(0.0, -1.0);
        assert_eq!(
            off.feed_forward(&mut r, 1e-3, 0.0, f, 0.1, true, vec2(0.02, 0.0), eta),
            None
        );
        assert!(r.is_empty());
        let on = CurvatureCompensation::Measured {
            window: 0.1,
            max_accel: 0.1,
        };
        for k in 0..100 {
            let t = k as f64 * 1e-3;
            let a = on.feed_forward(&mut r, 1e-3, t, f, 0.1, false, vec2(0.02, 0.0), eta);
            assert_eq!(a, None);
        }
        assert!(r.is_empty());
    }
}
