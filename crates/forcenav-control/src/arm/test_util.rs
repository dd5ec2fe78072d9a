//! Helpers shared by the arm modules' tests (compiled for tests only): a deterministic
//! generator, random arms, an RK4 step, and the link-chain loops as they were written before
//! the one forward pass replaced them, to check that every result keeps its bits.

use nalgebra::{DMatrix, DVector};

use super::dynamics::forward_dynamics;
use super::{ArmData, ArmModel, LinkParams};
use crate::math::{cross, Vec2};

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

/// The bits of a vector, for exact comparisons (NaN-safe).
pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The bits of a point.
pub fn bits2(v: Vec2) -> [u64; 2] {
    [v.x.to_bits(), v.y.to_bits()]
}

/// The link-chain loops of `arm.rs` as they were before the forward pass was shared.
pub mod old {
    use super::*;

    pub fn joint_positions(m: &ArmModel, q: &[f64]) -> Vec<Vec2> {
        let mut out = vec![Vec2::zeros(); m.n_links() + 1];
        let mut phi = 0.0;
        let mut o = Vec2::zeros();
        out[0] = o;
        for (i, l) in m.links().iter().enumerate() {
            phi += q[i];
            let (s, c) = phi.sin_cos();
            o += l.length * Vec2::new(c, s);
            out[i + 1] = o;
        }
        out
    }

    pub fn point_on_link(m: &ArmModel, q: &[f64], link: usize, s: f64) -> Vec2 {
        let mut phi = 0.0;
        let mut o = Vec2::zeros();
        for (i, l) in m.links().iter().enumerate().take(link + 1) {
            phi += q[i];
            let (sn, c) = phi.sin_cos();
            let e = Vec2::new(c, sn);
            if i == link {
                return o + s * e;
            }
            o += l.length * e;
        }
        unreachable!()
    }

    pub fn point_velocity(m: &ArmModel, q: &[f64], qd: &[f64], link: usize, s: f64) -> Vec2 {
        let (mut phi, mut w) = (0.0, 0.0);
        let mut v = Vec2::zeros();
        for (i, l) in m.links().iter().enumerate().take(link + 1) {
            phi += q[i];
            w += qd[i];
            let (sn, c) = phi.sin_cos();
            let en = Vec2::new(-sn, c);
            let r = if i == link { s } else { l.length };
            v += (w * r) * en;
        }
        v
    }

    pub fn point_jacobian(m: &ArmModel, q: &[f64], link: usize, s: f64) -> DMatrix<f64> {
        let mut out = DMatrix::from_element(2, m.n_links(), f64::NAN);
        let p = point_on_link(m, q, link, s);
        let mut phi = 0.0;
        let mut o = Vec2::zeros();
        for (j, l) in m.links().iter().enumerate() {
            if j > link {
                out[(0, j)] = 0.0;
                out[(1, j)] = 0.0;
                continue;
            }
            let col = Vec2::new(-(p - o).y, (p - o).x);
            out[(0, j)] = col.x;
            out[(1, j)] = col.y;
            phi += q[j];
            let (sn, c) = phi.sin_cos();
            o += l.length * Vec2::new(c, sn);
        }
        out
    }

    pub fn point_jdot_qd(m: &ArmModel, q: &[f64], qd: &[f64], link: usize, s: f64) -> Vec2 {
        let (mut phi, mut w) = (0.0, 0.0);
        let mut a = Vec2::zeros();
        for (i, l) in m.links().iter().enumerate().take(link + 1) {
            phi += q[i];
            w += qd[i];
            let (sn, c) = phi.sin_cos();
            let r = if i == link { s } else { l.length };
            a -= (w * w * r) * Vec2::new(c, sn);
        }
        a
    }

    pub fn kinetic_energy(m: &ArmModel, q: &[f64], qd: &[f64]) -> f64 {
        let (mut phi, mut w) = (0.0, 0.0);
        let mut v_o = Vec2::zeros();
        let mut t = 0.0;
        for (i, l) in m.links().iter().enumerate() {
            phi += q[i];
            w += qd[i];
            let (sn, c) = phi.sin_cos();
            let en = Vec2::new(-sn, c);
            let v_c = v_o + (w * l.com) * en;
            t += 0.5 * (l.mass * v_c.norm_squared() + l.inertia * w * w);
            v_o += (w * l.length) * en;
        }
        t
    }

    pub fn potential_energy(m: &ArmModel, q: &[f64]) -> f64 {
        let mut phi = 0.0;
        let mut o = Vec2::zeros();
        let mut u = 0.0;
        for (i, l) in m.links().iter().enumerate() {
            phi += q[i];
            let (sn, c) = phi.sin_cos();
            let e = Vec2::new(c, sn);
            u -= l.mass * m.gravity().dot(&(o + l.com * e));
            o += l.length * e;
        }
        u
    }

    /// RNEA with q̇ / q̈ = None meaning zero.
    pub fn rnea(
        m: &ArmModel,
        q: &[f64],
        qd: Option<&[f64]>,
        qdd: Option<&[f64]>,
        with_gravity: bool,
    ) -> DVector<f64> {
        let n = m.n_links();
        let (mut e_s, mut wd_s, mut ac_s) =
            (vec![Vec2::zeros(); n], vec![0.0; n], vec![Vec2::zeros(); n]);
        let (mut phi, mut w, mut wd) = (0.0, 0.0, 0.0);
        let mut a_o = if with_gravity {
            -m.gravity()
        } else {
            Vec2::zeros()
        };
        for (i, l) in m.links().iter().enumerate() {
            phi += q[i];
            if let Some(v) = qd {
                w += v[i];
            }
            if let Some(v) = qdd {
                wd += v[i];
            }
            let (s, c) = phi.sin_cos();
            let e = Vec2::new(c, s);
            let en = Vec2::new(-s, c);
            e_s[i] = e;
            wd_s[i] = wd;
            ac_s[i] = a_o + (wd * l.com) * en - (w * w * l.com) * e;
            a_o += (wd * l.length) * en - (w * w * l.length) * e;
        }
        let mut out = DVector::zeros(n);
        let mut f_next = Vec2::zeros();
        let mut n_next = 0.0;
        for i in (0..n).rev() {
            let l = &m.links()[i];
            let e = e_s[i];
            let f = f_next + l.mass * ac_s[i];
            let nn = n_next
                + l.inertia * wd_s[i]
                + l.com * cross(e, f)
                + (l.length - l.com) * cross(e, f_next);
            out[i] = nn;
            f_next = f;
            n_next = nn;
        }
        out
    }
}
