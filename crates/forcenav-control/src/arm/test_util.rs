//! Helpers shared by the arm modules' tests (compiled for tests only): a deterministic
//! generator, random arms and an RK4 step.

use super::dynamics::forward_dynamics;
use super::{ArmData, ArmModel, LinkParams};
use crate::math::Vec2;

/// SplitMix64: a tiny deterministic generator for the tests.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// A random, non-uniform arm of n links (with gravity when `g`).
pub fn random_arm(rng: &mut Rng, n: usize, g: bool) -> ArmModel {
    let links = (0..n)
        .map(|_| {
            let length = rng.uniform(0.05, 0.5);
            let mass = rng.uniform(0.2, 3.0);
            LinkParams {
                length,
                mass,
                com: rng.uniform(0.1, 0.9) * length,
                inertia: mass * length * length * rng.uniform(0.02, 0.15),
            }
        })
        .collect();
    let gravity = if g {
        Vec2::new(rng.uniform(-3.0, 3.0), rng.uniform(-10.0, -5.0))
    } else {
        Vec2::zeros()
    };
    ArmModel::new(links, gravity).unwrap()
}

pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

pub fn add_scaled(a: &[f64], k: f64, b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + k * y).collect()
}

pub type State = (Vec<f64>, Vec<f64>);

/// One RK4 step of q̈ = FD(q, q̇, τ).
pub fn rk4(model: &ArmModel, data: &mut ArmData, s: &State, tau: &[f64], dt: f64) -> State {
    let mut f = |q: &[f64], qd: &[f64]| -> (Vec<f64>, Vec<f64>) {
        let a = forward_dynamics(model, data, q, qd, tau);
        (qd.to_vec(), a.as_slice().to_vec())
    };
    let (q, qd) = s;
    let k1 = f(q, qd);
    let k2 = f(
        &add_scaled(q, dt / 2.0, &k1.0),
        &add_scaled(qd, dt / 2.0, &k1.1),
    );
    let k3 = f(
        &add_scaled(q, dt / 2.0, &k2.0),
        &add_scaled(qd, dt / 2.0, &k2.1),
    );
    let k4 = f(&add_scaled(q, dt, &k3.0), &add_scaled(qd, dt, &k3.1));
    let comb = |x: &[f64], a: &[f64], b: &[f64], c: &[f64], d: &[f64]| -> Vec<f64> {
        (0..x.len())
            .map(|i| x[i] + dt / 6.0 * (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i]))
            .collect()
    };
    (
        comb(q, &k1.0, &k2.0, &k3.0, &k4.0),
        comb(qd, &k1.1, &k2.1, &k3.1, &k4.1),
    )
}
