//! The force sensor: the true force the robot exerts on the obstacles, plus noise.
//!
//! It reports f, the force the *robot exerts on the obstacle*, in the world frame (paper-notes
//! sign convention), i.e. the negative of the contact force on the robot, with zero-mean
//! Gaussian noise of standard deviation σ on each component drawn from a seeded ChaCha
//! stream (σ = 0 by default). The dead-zone of Sec. 5.3.2 is not here: it is the controller's
//! detection threshold f_on and does not alter this signal.

use forcenav_control::math::Vec2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// A force/torque sensor model with per-component Gaussian noise.
#[derive(Clone, Debug)]
pub struct ForceSensor {
    sigma: f64,
    rng: ChaCha8Rng,
}

impl ForceSensor {
    /// A sensor with noise σ (N) whose stream is fixed by `seed`.
    pub fn new(sigma: f64, seed: u64) -> Self {
        ForceSensor {
            sigma,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// One reading of the exerted force `f_exerted` (N).
    #[inline]
    pub fn measure(&mut self, f_exerted: Vec2) -> Vec2 {
        if self.sigma == 0.0 {
            return f_exerted;
        }
        let nx: f64 = StandardNormal.sample(&mut self.rng);
        let ny: f64 = StandardNormal.sample(&mut self.rng);
        f_exerted + self.sigma * Vec2::new(nx, ny)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
