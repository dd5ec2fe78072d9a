//! Sampled-data stability of the closed loops: the laws (6) and (10) run at the control
//! period T with the command held between samples (zero-order hold) against a continuous
//! plant. The paper analyses the loops in continuous time; a slow controller can break them
//! although (23) holds: fig05 at `sim.control_rate = 10` slides with K_D T = 3, so each period
//! multiplies the sliding-velocity error by 1 − K_D T = −2, and the robot leaves the workspace
//! 1.3 s after the hit.
//!
//! Each loop is linearised along one axis and discretised exactly over one period; it is
//! stable when the spectral radius ρ of its transition matrix is below 1:
//!
//! - **free** (6): ẍ = u_k, u_k = −K_D ẋ_k − h x_k, h the largest eigenvalue of ∇²φ at the
//!   goal (2c for the quadratic field c‖x − x_D‖²): x⁺ = x + Tẋ + T²u/2, ẋ⁺ = ẋ + Tu;
//! - **sliding** (10) along τ: ẋ_τ⁺ − v_d = (1 − K_D T)(ẋ_τ − v_d), ρ = |1 − K_D T| — also the
//!   normal loop's velocity part whenever the force is lost;
//! - **normal** (10) along η with the spring cancelled at the samples by (3):
//!   m p̈ = m u_k + K p_k − K p (p the penetration, K the stiffness the gains were designed
//!   for, m the lower inertia bound, the worst case), u_k = −K_D ṗ_k − K_F K p_k + K_I z_k,
//!   z⁺ = z − T K p_k (the supervisor integrates after using z); over one period the plant is
//!   the harmonic oscillator of ω = √(K/m).
//!
//! Left out: contact damping (it helps), the curvature feed-forward and contact recovery, and
//! the unilateral constraint (the normal loop is analysed as if the surface held the robot).
//!
//! What it is not: a proof for the nonlinear hybrid loop; a design check of gains and rate.

use nalgebra::{Matrix2, Matrix3};

/// Spectral radius ρ of the free loop (6) sampled at `period` T with the command held, for
/// gain `k_d` (1/s) and field curvature `h` (1/s², the largest eigenvalue of ∇²φ at the goal).
///
/// ```
/// use forcenav_control::supervisor::sampled::free_loop_radius;
/// assert!(free_loop_radius(1e-3, 10.0, 2.0) < 1.0);
/// assert!(free_loop_radius(0.5, 10.0, 2.0) > 1.0); // K_D T > 2: the velocity loop flips
/// ```
pub fn free_loop_radius(period: f64, k_d: f64, h: f64) -> f64 {
    let t = period;
    let a = Matrix2::new(
        1.0 - h * t * t / 2.0,
        t - k_d * t * t / 2.0,
        -h * t,
        1.0 - k_d * t,
    );
    a.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

/// Spectral radius ρ = |1 − K_D T| of the sliding-velocity loop of (10) sampled at `period` T.
///
/// ```
/// use forcenav_control::supervisor::sampled::sliding_loop_radius;
/// assert_eq!(sliding_loop_radius(0.1, 30.0), 2.0); // fig05's K_D at 10 Hz
/// ```
pub fn sliding_loop_radius(period: f64, k_d: f64) -> f64 {
    (1.0 - k_d * period).abs()
}

/// Spectral radius ρ of the normal force loop of (10) sampled at `period` T with the command
/// held: gains K_D (1/s), K_F, K_I, stiffness `k` (N/m) and mass `m` (kg).
///
/// ```
/// use forcenav_control::supervisor::sampled::normal_loop_radius;
/// assert!(normal_loop_radius(1e-3, 30.0, 0.05, 0.04, 1e4, 1.0) < 1.0);
/// ```
pub fn normal_loop_radius(period: f64, k_d: f64, k_f: f64, k_i: f64, k: f64, m: f64) -> f64 {
    let t = period;
    let w = (k / m).sqrt();
    let (c, s) = ((w * t).cos(), (w * t).sin());
    // Held input w_k = u_k + ω² p_k, u_k = −K_D ṗ − K_F K p + K_I z (unit mass after (3)).
    let (g1, g2) = ((1.0 - c) / (w * w), s / w);
    let (wp, wv, wz) = (-k_f * k + w * w, -k_d, k_i);
    let a = Matrix3::new(
        c + g1 * wp,
        s / w + g1 * wv,
        g1 * wz,
        -w * s + g2 * wp,
        c + g2 * wv,
        g2 * wz,
        -t * k,
        0.0,
        1.0,
    );
    a.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

/// Which sampled loop a [`SampledLoop`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LoopKind {
    /// The free law (6).
    Free,
    /// The sliding velocity of the contact law (10).
    Sliding,
    /// The normal force loop of the contact law (10).
    Normal,
}

/// One sampled loop, evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledLoop {
    /// Which loop.
    pub kind: LoopKind,
    /// Control period T (s).
    pub period: f64,
    /// Spectral radius ρ of its transition over one period.
    pub radius: f64,
}

impl SampledLoop {
    /// ρ < 1.
    pub fn holds(&self) -> bool {
        self.radius < 1.0
    }

    /// The condition with its numbers, e.g. "sampled sliding loop (10) at T = 0.1 s:
    /// ρ = |1 − K_D T| = 2 < 1".
    pub fn statement(&self) -> String {
        let what = match self.kind {
            LoopKind::Free => "sampled free loop (6): ρ",
            LoopKind::Sliding => "sampled sliding loop (10): ρ = |1 − K_D T|",
            LoopKind::Normal => "sampled normal force loop (10): ρ",
        };
        format!(
            "{what} = {} < 1 at T = {} s",
            super::config::sig4(self.radius),
            self.period
        )
    }
}

impl super::SupervisorConfig {
    /// The three sampled loops at this configuration's period: free (6) with field curvature
    /// `h` (1/s², the largest eigenvalue of ∇²φ at the goal), sliding and normal (10) with
    /// the stiffness the gains were designed for and the lower inertia bound.
    pub fn sampled_loops(&self, h: f64) -> [SampledLoop; 3] {
        let t = self.period;
        [
            SampledLoop {
                kind: LoopKind::Free,
                period: t,
                radius: free_loop_radius(t, self.k_d_free, h),
            },
            SampledLoop {
                kind: LoopKind::Sliding,
                period: t,
                radius: sliding_loop_radius(t, self.k_d_contact),
            },
            SampledLoop {
                kind: LoopKind::Normal,
                period: t,
                radius: normal_loop_radius(
                    t,
                    self.k_d_contact,
                    self.k_f,
                    self.k_i,
                    self.stiffness,
                    self.inertia_bounds.0,
                ),
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_free_loop_tends_to_the_continuous_one() {
        // s² + K_D s + h with (10, 2): slowest pole −0.20417; ρ → e^{−0.20417 T}.
        let t = 1e-4;
        let r = free_loop_radius(t, 10.0, 2.0);
        let expect = (-0.2041684766872809f64 * t).exp();
        assert!((r - expect).abs() < 1e-7, "{r} vs {expect}");
    }

    #[test]
    fn fig05_gains_are_stable_at_1khz_and_slide_unstably_at_10hz() {
        let (kd, kf, ki, k) = (30.0, 0.05, 0.04, 1e4);
        for rate in [1000.0, 10_000.0] {
            let t = 1.0 / rate;
            assert!(free_loop_radius(t, 10.0, 2.0) < 1.0);
            assert!(sliding_loop_radius(t, kd) < 1.0);
            let r = normal_loop_radius(t, kd, kf, ki, k, 1.0);
            assert!(r < 1.0, "{rate} Hz: ρ = {r}");
        }
        // 10 Hz: the sampled sliding loop multiplies the velocity error by −2 per period.
        assert_eq!(sliding_loop_radius(0.1, kd), 2.0);
        assert!(free_loop_radius(0.1, 10.0, 2.0) < 1.0);
    }

    #[test]
    fn the_normal_loop_tends_to_the_continuous_one() {
        // Spring cancelled by (3): the normal loop is s³ + K_D s² + K_F K s + K_I K; its
        // slowest pole λ gives ρ → e^{Re λ T} as T → 0.
        let (kd, kf, ki, k) = (30.0, 0.05, 0.04, 1e4);
        #[rustfmt::skip]
        let comp = Matrix3::new(
            -kd, -kf * k, -ki * k,
            1.0, 0.0, 0.0,
            0.0, 1.0, 0.0,
        );
        let slowest = comp
            .complex_eigenvalues()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(slowest < 0.0);
        let t = 1e-5;
        let r = normal_loop_radius(t, kd, kf, ki, k, 1.0);
        let expect = (slowest * t).exp();
        assert!((r - expect).abs() < 1e-6, "{r} vs {expect}");
    }
}
