//! The force sensor: the true force the robot exerts on the obstacles, corrupted as a real
//! force/torque sensor corrupts it.
//!
//! It reports f, the force the *robot exerts on the obstacle*, in the world frame (paper-notes
//! sign convention), i.e. the negative of the contact force on the robot. The corruption
//! follows the usual force/torque sensor model (as in gz-sensors), each stage off unless set:
//! 1. a slow random-walk drift b_d (per component, σ_d·√T per sample) plus a constant bias b;
//! 2. zero-mean Gaussian white noise of standard deviation σ per component (Sec. 6.1.2);
//! 3. an optional first-order low-pass filter with cut-off f_c (Hz), discretised exactly
//!    (y ← y + (1 − e^{−2π f_c T})(u − y));
//! 4. saturation of each component at ±f_max;
//! 5. quantization of each component to a multiple of q.
//!
//! All random draws come from one seeded ChaCha8 stream, so a seed fixes the whole run. The
//! dead-zone of Sec. 5.3.2 is not here: it is the controller's detection threshold f_on and
//! does not alter this signal.

use forcenav_control::math::VecN;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Parameters of the sensor model; every stage is off at its default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorParams<const D: usize = 2> {
    /// σ of the white noise per component (N).
    pub noise_sigma: f64,
    /// Constant bias per component (N).
    pub bias: VecN<D>,
    /// Random-walk drift density σ_d (N/√s): the drift moves by σ_d√T per sample.
    pub drift_sigma: f64,
    /// Low-pass cut-off (Hz); 0 = no filter.
    pub lowpass_hz: f64,
    /// Saturation per component (N); 0 = none.
    pub saturation: f64,
    /// Quantization step per component (N); 0 = none.
    pub quantization: f64,
}

impl<const D: usize> Default for SensorParams<D> {
    /// Every stage off: the sensor reports the true force.
    fn default() -> Self {
        SensorParams {
            noise_sigma: 0.0,
            bias: VecN::<D>::zeros(),
            drift_sigma: 0.0,
            lowpass_hz: 0.0,
            saturation: 0.0,
            quantization: 0.0,
        }
    }
}

/// A force/torque sensor model sampled at the control period, over the task space's
/// dimension D (2 or 3 force components).
#[derive(Clone, Debug)]
pub struct ForceSensor<const D: usize = 2> {
    p: SensorParams<D>,
    period: f64,
    drift: VecN<D>,
    filtered: Option<VecN<D>>,
    alpha: f64,
    rng: ChaCha8Rng,
}

impl<const D: usize> ForceSensor<D> {
    /// A sensor with white noise σ (N) only, whose stream is fixed by `seed`.
    pub fn new(sigma: f64, seed: u64) -> Self {
        Self::with_params(
            SensorParams {
                noise_sigma: sigma,
                ..SensorParams::default()
            },
            1e-3,
            seed,
        )
    }

    /// A sensor with the full model, sampled every `period` seconds.
    pub fn with_params(p: SensorParams<D>, period: f64, seed: u64) -> Self {
        let alpha = if p.lowpass_hz > 0.0 {
            1.0 - (-2.0 * std::f64::consts::PI * p.lowpass_hz * period).exp()
        } else {
            1.0
        };
        ForceSensor {
            p,
            period,
            drift: VecN::<D>::zeros(),
            filtered: None,
            alpha,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    fn normal2(&mut self) -> VecN<D> {
        // One draw per component, x first: in the plane the draws of the planar sensor.
        let mut n = VecN::<D>::zeros();
        for c in n.iter_mut() {
            *c = StandardNormal.sample(&mut self.rng);
        }
        n
    }

    /// One reading of the exerted force `f_exerted` (N).
    #[inline]
    pub fn measure(&mut self, f_exerted: VecN<D>) -> VecN<D> {
        let p = self.p;
        let mut f = f_exerted + p.bias;
        if p.drift_sigma > 0.0 {
            let step = p.drift_sigma * self.period.sqrt();
            let dn = self.normal2();
            self.drift += step * dn;
            f += self.drift;
        }
        if p.noise_sigma > 0.0 {
            f += p.noise_sigma * self.normal2();
        }
        if p.lowpass_hz > 0.0 {
            let y = self.filtered.get_or_insert(f);
            *y += self.alpha * (f - *y);
            f = *y;
        }
        if p.saturation > 0.0 {
            f = f.map(|c| c.clamp(-p.saturation, p.saturation));
        }
        if p.quantization > 0.0 {
            f = f.map(|c| (c / p.quantization).round() * p.quantization);
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use forcenav_control::math::Vec2;

    #[test]
    fn noise_has_the_configured_sigma_and_is_seeded() {
        let mut a = ForceSensor::new(0.005, 7);
        let mut b = ForceSensor::new(0.005, 7);
        let n = 20000;
        let mut s2 = 0.0;
        for _ in 0..n {
            let fa = a.measure(Vec2::zeros());
            assert_eq!(fa, b.measure(Vec2::zeros()));
            s2 += fa.x * fa.x + fa.y * fa.y;
        }
        let sigma = (s2 / (2.0 * n as f64)).sqrt();
        // 40000 samples: relative standard error of σ ≈ 1/√(2·40000) ≈ 0.35 %.
        assert!((sigma - 0.005).abs() < 0.005 * 0.02, "σ = {sigma}");
    }

    #[test]
    fn bias_saturation_and_quantization() {
        let p = SensorParams {
            bias: Vec2::new(0.01, -0.02),
            saturation: 1.0,
            quantization: 0.05,
            ..Default::default()
        };
        let mut s = ForceSensor::with_params(p, 1e-3, 1);
        assert_eq!(s.measure(Vec2::new(0.0, 0.0)), Vec2::new(0.0, -0.0));
        assert_eq!(s.measure(Vec2::new(5.0, -0.2)), Vec2::new(1.0, -0.2));
        let r = s.measure(Vec2::new(0.33, 0.0));
        assert!((r.x - 0.35).abs() < 1e-12 && r.y == 0.0);
    }

    #[test]
    fn lowpass_reaches_63_percent_after_one_time_constant() {
        let fc = 10.0;
        let p = SensorParams {
            lowpass_hz: fc,
            ..Default::default()
        };
        let mut s = ForceSensor::with_params(p, 1e-3, 1);
        s.measure(Vec2::zeros());
        let tau = 1.0 / (2.0 * std::f64::consts::PI * fc);
        let n = (tau / 1e-3).round() as usize;
        let mut y = Vec2::zeros();
        for _ in 0..n {
            y = s.measure(Vec2::new(1.0, 0.0));
        }
        // n samples of T against τ ≈ 15.9 ms: 1 − e^{−nT/τ}.
        let expect = 1.0 - (-(n as f64) * 1e-3 / tau).exp();
        assert!((y.x - expect).abs() < 1e-9, "{} vs {expect}", y.x);
    }

    #[test]
    fn drift_is_a_random_walk_with_the_configured_density() {
        // Var(drift after t) = σ_d² t per component; average over many seeds.
        let (sd, t, runs) = (0.01, 1.0, 400);
        let mut s2 = 0.0;
        for seed in 0..runs {
            let p = SensorParams {
                drift_sigma: sd,
                ..Default::default()
            };
            let mut s = ForceSensor::with_params(p, 1e-3, seed);
            let mut f = Vec2::zeros();
            for _ in 0..1000 {
                f = s.measure(Vec2::zeros());
            }
            s2 += f.norm_squared();
        }
        let var = s2 / (2.0 * runs as f64);
        // 800 samples of a χ²: relative standard error ≈ √(2/800) = 5 %; allow 20 %.
        assert!((var / (sd * sd * t) - 1.0).abs() < 0.2, "variance {var}");
    }
}
