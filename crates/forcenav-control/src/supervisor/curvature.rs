//! Curvature feed-forward of the contact law: the normal acceleration a curved surface needs.
//!
//! What it is for: (17) analyses the contact law (10) along a fixed η, i.e. a flat surface.
//! Sliding over a curved one needs a normal acceleration the literal law can only produce
//! from Δf and ∫Δf; [`CurvatureCompensation::Measured`] estimates the rotation rate of the
//! *sensed* normal ([`NormalRate`]) and feeds the centripetal term forward (not in the paper;
//! docs/paper-notes.md §2.11e). The supervisor ([`crate::supervisor`]) adds it to u_s.
//!
//! What it is not: it never reads the obstacles' geometry (only the force direction the
//! sensor reports), it does not decide modes, and it allocates nothing (a fixed ring buffer);
//! its cost per control sample is O(1) (running sums of the window, [`NormalRate`]).

use crate::math::Vec2;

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

/// Weighted sums of one set of samples about a reference sample (t₀, θ₀) — the sufficient
/// statistics of the weighted line fit: Σw, Σw Δt, Σw Δθ, Σw Δt², Σw Δt Δθ, Σw Δθ² and
/// Σw η, with Δt = t − t₀ and Δθ = θ − θ₀. The reference is the set's first sample, so that
/// the sums stay small (no cancellation against t ≈ 100 s or a large unwrapped angle).
#[derive(Clone, Copy, Debug, Default)]
struct Sums {
    n: usize,
    t0: f64,
    a0: f64,
    w: f64,
    t: f64,
    a: f64,
    tt: f64,
    ta: f64,
    aa: f64,
    r: [f64; 2],
}

impl Sums {
    /// Adds (`sign` = 1) or removes (`sign` = −1) one sample.
    #[inline]
    fn update(&mut self, sign: f64, t: f64, a: f64, w: f64, dir: Vec2) {
        if self.n == 0 {
            *self = Sums {
                t0: t,
                a0: a,
                ..Sums::default()
            };
        }
        let (dt, da) = (t - self.t0, a - self.a0);
        let sw = sign * w;
        self.w += sw;
        self.t += sw * dt;
        self.a += sw * da;
        self.tt += sw * dt * dt;
        self.ta += sw * dt * da;
        self.aa += sw * da * da;
        self.r[0] += sw * dir.x;
        self.r[1] += sw * dir.y;
        if sign > 0.0 {
            self.n += 1;
        } else {
            self.n -= 1;
            if self.n == 0 {
                *self = Sums::default();
            }
        }
    }
}

/// Weighted least-squares estimate of the rotation rate of the sensed normal η over a sliding
/// window ([`CurvatureCompensation::Measured`]). A fixed-capacity ring of (t, unwrapped
/// angle, weight); the weight of a sample is ‖f‖², the inverse of its angle's variance under
/// additive sensor noise (σ/‖f‖ rad), so that near-zero forces hardly count when noise is on.
///
/// O(1) per sample: the fit's weighted sums over the samples held are kept up to date as
/// samples enter ([`NormalRate::push`]) and leave ([`NormalRate::evict`], or the ring's
/// capacity). Sums that only ever grew and shrank would drift by rounding over a long run, so
/// two sets are kept: the live one and a fresh one that collects only the samples pushed since
/// it started; once every older sample has left, the fresh set holds exactly the live samples
/// and replaces the live one, and a new fresh set starts. No set of sums therefore lives
/// longer than about two windows of pushes and evictions, whatever the run's length, and each
/// sums about its own first sample.
#[derive(Clone, Debug)]
pub struct NormalRate {
    t: [f64; NORMAL_RATE_CAPACITY],
    angle: [f64; NORMAL_RATE_CAPACITY],
    weight: [f64; NORMAL_RATE_CAPACITY],
    dir: [Vec2; NORMAL_RATE_CAPACITY],
    head: usize,
    len: usize,
    /// Samples pushed since the last clear: the sequence number of the next one.
    pushed: u64,
    /// Sums over every sample held.
    live: Sums,
    /// Sums over the samples held whose sequence number is ≥ `fresh_start`.
    fresh: Sums,
    fresh_start: u64,
    /// atan2 of the last sample pushed, and the whole turns added to it to unwrap it.
    last_raw: f64,
    turns: f64,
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
            pushed: 0,
            live: Sums::default(),
            fresh: Sums::default(),
            fresh_start: 0,
            last_raw: 0.0,
            turns: 0.0,
        }
    }
}

impl NormalRate {
    /// Forget every sample (at a hit: the estimate belongs to one episode).
    pub fn clear(&mut self) {
        self.len = 0;
        self.head = 0;
        self.pushed = 0;
        self.live = Sums::default();
        self.fresh = Sums::default();
        self.fresh_start = 0;
    }

    /// Number of samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no sample is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Ring index of the k-th oldest sample held.
    #[inline]
    fn oldest(&self, k: usize) -> usize {
        (self.head + NORMAL_RATE_CAPACITY - self.len + k) % NORMAL_RATE_CAPACITY
    }

    /// Drops the oldest sample held from the ring and the sums.
    fn drop_oldest(&mut self) {
        let i = self.oldest(0);
        let seq = self.pushed - self.len as u64;
        let (t, a, w, d) = (self.t[i], self.angle[i], self.weight[i], self.dir[i]);
        self.live.update(-1.0, t, a, w, d);
        if seq >= self.fresh_start {
            self.fresh.update(-1.0, t, a, w, d);
        }
        self.len -= 1;
        if self.len == 0 {
            self.live = Sums::default();
            self.fresh = Sums::default();
            self.fresh_start = self.pushed;
        } else if self.pushed - self.len as u64 >= self.fresh_start {
            // Every sample older than the fresh sums has left: they hold the live samples.
            self.live = self.fresh;
            self.fresh = Sums::default();
            self.fresh_start = self.pushed;
        }
    }

    /// Add the measured force `f` (non-zero) sensed at time `t`: its direction's angle,
    /// unwrapped against the previous sample so that a turn through ±π is continuous, with
    /// weight ‖f‖². Times must increase from one push to the next. When the ring is full the
    /// oldest sample leaves.
    pub fn push(&mut self, t: f64, f: Vec2) {
        let raw = f.y.atan2(f.x);
        // Unwrapped as raw + 2π·turns, the turns counted from one raw angle to the next
        // (a step of ±π or more is a turn through ∓π): no rounding accumulates along a run.
        if self.len > 0 {
            let d = raw - self.last_raw;
            if d >= std::f64::consts::PI {
                self.turns -= 1.0;
            } else if d < -std::f64::consts::PI {
                self.turns += 1.0;
            }
        } else {
            self.turns = 0.0;
        }
        self.last_raw = raw;
        let a = raw + std::f64::consts::TAU * self.turns;
        if self.len == NORMAL_RATE_CAPACITY {
            self.drop_oldest();
        }
        let (w, dir) = (f.norm_squared(), f / f.norm());
        self.t[self.head] = t;
        self.angle[self.head] = a;
        self.weight[self.head] = w;
        self.dir[self.head] = dir;
        self.head = (self.head + 1) % NORMAL_RATE_CAPACITY;
        self.len += 1;
        self.live.update(1.0, t, a, w, dir);
        self.fresh.update(1.0, t, a, w, dir);
        self.pushed += 1;
    }

    /// Drops the samples with time ≤ `t_cut` (the oldest ones), so that the next
    /// [`NormalRate::rate`] over a window ending at `t_cut` + window costs O(1). Amortised
    /// O(1) per push: each sample leaves once.
    pub fn evict(&mut self, t_cut: f64) {
        while self.len > 0 && self.t[self.oldest(0)] <= t_cut {
            self.drop_oldest();
        }
    }

    /// Slope dθ/dt (rad/s) of the weighted least-squares line through the samples held with
    /// time in (`now` − `window`, `now`], and its standard error, or None with fewer than
    /// `min_samples` of them. O(1) when [`NormalRate::evict`] has dropped the samples at or
    /// before `now` − `window` (as [`CurvatureCompensation::feed_forward`] does); otherwise
    /// O(number of older samples held). Samples already evicted are not seen.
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
        let cut = now - window;
        let mut s = self.live;
        let mut k = 0;
        while k < self.len && self.t[self.oldest(k)] <= cut {
            let i = self.oldest(k);
            s.update(-1.0, self.t[i], self.angle[i], self.weight[i], self.dir[i]);
            k += 1;
        }
        let n = s.n;
        if n < min_samples.max(MIN_FIT_SAMPLES) || s.w <= 0.0 {
            return None;
        }
        let (tm, am) = (s.t / s.w, s.a / s.w);
        let stt = s.tt - s.t * tm;
        if stt <= 0.0 {
            return None;
        }
        let sta = s.ta - s.t * am;
        let saa = s.aa - s.a * am;
        let omega = sta / stt;
        let residual = (saa - omega * sta).max(0.0);
        Some(RateEstimate {
            omega,
            std_err: (residual / ((n - 2) as f64 * stt)).sqrt(),
            coherence: (s.r[0] * s.r[0] + s.r[1] * s.r[1]).sqrt() / s.w,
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

/// Fewest samples a rate estimate is fitted from: a line fit with a standard error needs
/// n − 2 ≥ 1 degrees of freedom.
pub const MIN_FIT_SAMPLES: usize = 3;

/// The soft threshold on an estimated rate ω, in standard errors: |ω| is shrunk by this many
/// before use, so that a rate the data do not support gives nothing.
pub const SOFT_THRESHOLD_STD_ERRS: f64 = 2.0;

/// Fraction of the feed-forward's window that must hold samples before it acts.
const FEED_FORWARD_MIN_FILL: f64 = 0.5;

/// Fewest samples the feed-forward's window must hold, whatever its length.
const FEED_FORWARD_MIN_SAMPLES: usize = 2;

impl CurvatureCompensation {
    /// One contact-mode sample of the feed-forward: records the sensed force `f` (in the
    /// slide plane's coordinates, [`crate::math::in_slide_plane`]: the force itself in the
    /// plane; norm `fnorm`, sensed when `sensing`, i.e. G_nc's witness holds) in `rate`, and
    /// returns a_c = −ω ẋ·t₊ (`v_along` = ẋ·t₊, with t₊ = [`crate::math::slide_tangent`]:
    /// R(90°)η in the plane; clamped to ±`max_accel`) when the estimate is ready and coherent,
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
        v_along: f64,
    ) -> Option<f64> {
        let CurvatureCompensation::Measured { window, max_accel } = *self else {
            return None;
        };
        let window = window.min(NORMAL_RATE_CAPACITY as f64 * period);
        if sensing && fnorm > 0.0 {
            // Old samples leave before the new one enters: a window that empties restarts
            // its sums about the new sample.
            rate.evict(t - window);
            rate.push(t, f);
        }
        let min = ((FEED_FORWARD_MIN_FILL * window / period).round() as usize)
            .max(FEED_FORWARD_MIN_SAMPLES);
        if !sensing {
            return None;
        }
        rate.evict(t - window);
        let e = rate
            .rate(t, window, min)
            .filter(|e| e.coherence >= MIN_NORMAL_COHERENCE)?;
        // Soft threshold at two standard errors: a rate the data do not support (a
        // noise-dominated direction) gives no push.
        let w = e.omega.signum() * (e.omega.abs() - SOFT_THRESHOLD_STD_ERRS * e.std_err).max(0.0);
        Some((-w * v_along).clamp(-max_accel, max_accel))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{rot90, vec2};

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

    /// The two-pass fit this estimator replaced (centred sums over the samples held with time
    /// in (now − window, now]), kept as the reference of the running sums.
    fn two_pass(r: &NormalRate, now: f64, window: f64) -> Option<RateEstimate> {
        let idx = |k: usize| (r.head + NORMAL_RATE_CAPACITY - 1 - k) % NORMAL_RATE_CAPACITY;
        let (mut n, mut sw, mut st, mut sa) = (0usize, 0.0, 0.0, 0.0);
        let mut resultant = Vec2::zeros();
        for k in 0..r.len {
            let i = idx(k);
            if r.t[i] <= now - window {
                break;
            }
            let w = r.weight[i];
            sw += w;
            resultant += w * r.dir[i];
            st += w * (r.t[i] - now);
            sa += w * r.angle[i];
            n += 1;
        }
        if n < 3 || sw <= 0.0 {
            return None;
        }
        let (tm, am) = (st / sw, sa / sw);
        let (mut stt, mut sta, mut saa) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let i = idx(k);
            let w = r.weight[i];
            let (dt, da) = (r.t[i] - now - tm, r.angle[i] - am);
            stt += w * dt * dt;
            sta += w * dt * da;
            saa += w * da * da;
        }
        let omega = sta / stt;
        let residual = (saa - omega * sta).max(0.0);
        Some(RateEstimate {
            omega,
            std_err: (residual / ((n - 2) as f64 * stt)).sqrt(),
            coherence: resultant.norm() / sw,
        })
    }

    /// A 100 s stream like a slide round a disk (ω ≈ 0.46 rad/s) with ‖f‖ varying, the
    /// direction noisy (`noise` rad) and gaps without force (no push; the window empties):
    /// the running sums agree with the two-pass fit at every sample, as closely at the end as
    /// at the start (no drift).
    fn compare_over_100_s(noise: f64) -> (f64, f64, f64) {
        let mut r = NormalRate::default();
        let (period, window) = (1e-3, 0.1);
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let (mut d_omega, mut d_se, mut d_coh) = (0.0f64, 0.0f64, 0.0f64);
        let mut compared = 0;
        for k in 0..100_000u64 {
            let t = k as f64 * period;
            // 3 s of contact, 0.2 s without (the window empties), repeated; and every 0.7 s
            // 89 ms without (the window keeps about 10 of its samples).
            if k % 3200 >= 3000 || k % 700 >= 611 {
                continue;
            }
            let a = 0.457 * t + 2.9 + noise * uniform();
            let f = 0.1 * (1.0 + 0.5 * (7.0 * t).sin());
            r.evict(t - window);
            r.push(t, vec2(f * a.cos(), f * a.sin()));
            let (e, want) = (r.rate(t, window, 3), two_pass(&r, t, window));
            assert_eq!(e.is_some(), want.is_some(), "t = {t}");
            if let (Some(e), Some(w)) = (e, want) {
                d_omega = d_omega.max((e.omega - w.omega).abs());
                d_se = d_se.max((e.std_err - w.std_err).abs());
                d_coh = d_coh.max((e.coherence - w.coherence).abs());
                compared += 1;
            }
        }
        assert!(compared > 75_000, "{compared}");
        (d_omega, d_se, d_coh)
    }

    #[test]
    fn running_sums_match_the_two_pass_fit_over_100_s_without_drift() {
        // A clean line: ω and the coherence to rounding. The standard error is √ of a
        // residual at rounding level (the two-pass fit's is ~1e-8, sometimes exactly 0), so
        // the two differ by up to ~1e-7 rad/s after a partial gap; the soft threshold (two
        // standard errors) then moves ω ≈ 0.46 rad/s by < 5e-6 of itself.
        let (dw, dse, dc) = compare_over_100_s(0.0);
        eprintln!("clean: dω {dw:e} dse {dse:e} dcoh {dc:e}");
        assert!(
            dw < 1e-11 && dse < 1e-6 && dc < 1e-12,
            "{dw:e} {dse:e} {dc:e}"
        );
        // 0.05 rad of direction noise (fig08's 5 mN on 0.1 N): real residuals, the two
        // computations agree to rounding, as closely after 100 s as after 1 s.
        let (dw, dse, dc) = compare_over_100_s(0.05);
        eprintln!("noisy: dω {dw:e} dse {dse:e} dcoh {dc:e}");
        assert!(
            dw < 1e-10 && dse < 1e-10 && dc < 1e-12,
            "{dw:e} {dse:e} {dc:e}"
        );
    }

    #[test]
    fn a_full_ring_drops_its_oldest_sample_from_the_sums() {
        // Never evicted: the ring's capacity alone bounds what the fit sees.
        let mut r = NormalRate::default();
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            let a = if k < 1000 { 0.0 } else { 2.0 * (t - 1.0) };
            r.push(t, vec2(a.cos(), a.sin()));
        }
        assert_eq!(r.len(), NORMAL_RATE_CAPACITY);
        let e = r.rate(1.999, 10.0, 3).unwrap();
        let w = two_pass(&r, 1.999, 10.0).unwrap();
        assert!((e.omega - 2.0).abs() < 1e-9, "{}", e.omega);
        assert!((e.omega - w.omega).abs() < 1e-9);
        // A window shorter than what is held: the older samples are left out of a copy.
        let e = r.rate(1.999, 0.05, 3).unwrap();
        assert!((e.omega - 2.0).abs() < 1e-9);
        assert_eq!(r.len(), NORMAL_RATE_CAPACITY);
    }

    #[test]
    fn no_feed_forward_when_off_or_not_sensing() {
        let mut r = NormalRate::default();
        let off = CurvatureCompensation::None;
        let f = vec2(0.0, -0.1);
        let eta = vec2(0.0, -1.0);
        assert_eq!(
            off.feed_forward(
                &mut r,
                1e-3,
                0.0,
                f,
                0.1,
                true,
                vec2(0.02, 0.0).dot(&rot90(eta))
            ),
            None
        );
        assert!(r.is_empty());
        let on = CurvatureCompensation::Measured {
            window: 0.1,
            max_accel: 0.1,
        };
        for k in 0..100 {
            let t = k as f64 * 1e-3;
            let a = on.feed_forward(
                &mut r,
                1e-3,
                t,
                f,
                0.1,
                false,
                vec2(0.02, 0.0).dot(&rot90(eta)),
            );
            assert_eq!(a, None);
        }
        assert!(r.is_empty());
    }
}
