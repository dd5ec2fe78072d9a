//! Rigid-body dynamics of the chain: M(θ), C(θ, θ̇)θ̇, G(θ), inverse and forward dynamics.
//!
//! What it is for: the terms of the computed-torque law (16) and of the simulator's plant
//! (M θ̈ + C θ̇ + G = 𝒯 + Σ Jᵀ f): [`rnea`] (recursive Newton–Euler, O(n)) and its special
//! cases [`nonlinear_effects`], [`coriolis_centrifugal`] and [`gravity`]; [`crba`] (M by the
//! composite-rigid-body algorithm, O(n²)); [`forward_dynamics`] (an in-place Cholesky solve)
//! and [`forward_dynamics_aba`] (the articulated-body algorithm, O(n), M never formed);
//! and the energies T and U that the tests check them against. All of them walk the chain
//! with the one forward pass of [`crate::arm::kinematics`].
//!
//! What it is not: no contact, friction or motor model (the simulator adds contact forces as
//! Jᵀf), and nothing allocates.

use nalgebra::{DMatrix, DVector};

use super::data::{check_data, ArmData, Workspace};
use super::kinematics::forward_pass;
use super::model::{ArmModel, MAX_LINKS};
use crate::math::{cross, rot90, Vec2};

impl ArmModel {
    /// Kinetic energy ½ q̇ᵀ M(q) q̇ (J), computed link by link (Σ ½ m |v_c|² + ½ I ω²).
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        self.check(q, "q");
        self.check(qd, "qd");
        let mut w = 0.0;
        let mut v_o = Vec2::zeros();
        let mut t = 0.0;
        for f in self.frames(q) {
            let l = f.link;
            w += qd[f.index];
            let en = rot90(f.dir);
            let v_c = v_o + (w * l.com) * en;
            t += 0.5 * (l.mass * v_c.norm_squared() + l.inertia * w * w);
            v_o += (w * l.length) * en;
        }
        t
    }

    /// Potential energy U(q) = −Σ mᵢ g·cᵢ (J), cᵢ the centres of mass; G = ∂U/∂q.
    pub fn potential_energy(&self, q: &[f64]) -> f64 {
        self.check(q, "q");
        let g = self.gravity();
        let mut u = 0.0;
        for f in self.frames(q) {
            let l = f.link;
            u -= l.mass * g.dot(&(f.origin + l.com * f.dir));
        }
        u
    }
}

/// Recursive Newton–Euler in the plane. `qd`/`qdd` = None means zero; `with_gravity` folds
/// gravity in as a base acceleration −g. Writes the joint torques into `out`.
fn rnea_core(
    model: &ArmModel,
    ws: &mut Workspace,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    with_gravity: bool,
    out: &mut DVector<f64>,
) {
    model.check(q, "q");
    if let Some(v) = qd {
        model.check(v, "qd");
    }
    if let Some(v) = qdd {
        model.check(v, "qdd");
    }
    // Forward (on the pass of [`ArmModel::frames`]): link velocities and accelerations.
    let (mut w, mut wd) = (0.0, 0.0);
    let mut a_o = if with_gravity {
        -model.gravity()
    } else {
        Vec2::zeros()
    };
    forward_pass(model, ws, q);
    for (i, l) in model.links().iter().enumerate() {
        if let Some(v) = qd {
            w += v[i];
        }
        if let Some(v) = qdd {
            wd += v[i];
        }
        let e = ws.e[i];
        let en = rot90(e);
        ws.wd[i] = wd;
        ws.ac[i] = a_o + (wd * l.com) * en - (w * w * l.com) * e;
        a_o += (wd * l.length) * en - (w * w * l.length) * e;
    }
    // Backward: the force f and moment τ that link i−1 exerts on link i at joint i.
    let mut f_next = Vec2::zeros();
    let mut n_next = 0.0;
    let links = model.links();
    for i in (0..links.len()).rev() {
        let l = &links[i];
        let e = ws.e[i];
        let f = f_next + l.mass * ws.ac[i];
        let n = n_next
            + l.inertia * ws.wd[i]
            + l.com * cross(e, f)
            + (l.length - l.com) * cross(e, f_next);
        out[i] = n;
        f_next = f;
        n_next = n;
    }
}

/// Inverse dynamics by recursive Newton–Euler, O(n): τ = M(q) q̈ + C(q, q̇) q̇ + G(q).
pub fn rnea<'a>(
    model: &ArmModel,
    data: &'a mut ArmData,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> &'a DVector<f64> {
    check_data(model, data);
    rnea_core(
        model,
        &mut data.ws,
        q,
        Some(qd),
        Some(qdd),
        true,
        &mut data.tau,
    );
    &data.tau
}

/// C(q, q̇) q̇ + G(q): [`rnea`] with q̈ = 0.
pub fn nonlinear_effects<'a>(
    model: &ArmModel,
    data: &'a mut ArmData,
    q: &[f64],
    qd: &[f64],
) -> &'a DVector<f64> {
    check_data(model, data);
    rnea_core(model, &mut data.ws, q, Some(qd), None, true, &mut data.nle);
    &data.nle
}

/// The Coriolis and centrifugal torques C(q, q̇) q̇ alone: [`rnea`] with q̈ = 0 and g = 0.
pub fn coriolis_centrifugal<'a>(
    model: &ArmModel,
    data: &'a mut ArmData,
    q: &[f64],
    qd: &[f64],
) -> &'a DVector<f64> {
    check_data(model, data);
    rnea_core(model, &mut data.ws, q, Some(qd), None, false, &mut data.cor);
    &data.cor
}

/// The generalised gravity G(q) = ∂U/∂q: [`rnea`] with q̇ = q̈ = 0.
pub fn gravity<'a>(model: &ArmModel, data: &'a mut ArmData, q: &[f64]) -> &'a DVector<f64> {
    check_data(model, data);
    rnea_core(model, &mut data.ws, q, None, None, true, &mut data.g);
    &data.g
}

/// The joint-space inertia matrix M(q) by the composite-rigid-body algorithm, O(n²).
///
/// With the composite of links i…n−1 described about joint i by its inertia Jᵢ and first
/// moment hᵢ = Σₖ≥ᵢ mₖ(cₖ − oᵢ), Mᵢᵢ = Jᵢ and Mⱼᵢ = Mᵢⱼ = Jᵢ + (oᵢ − oⱼ)·hᵢ for j < i.
pub fn crba<'a>(model: &ArmModel, data: &'a mut ArmData, q: &[f64]) -> &'a DMatrix<f64> {
    check_data(model, data);
    model.check(q, "q");
    forward_pass(model, &mut data.ws, q);
    let ws = &data.ws;
    let m = &mut data.m;
    let mut mass = 0.0; // composite mass of links i..
    let mut h = Vec2::zeros(); // its first moment, about the current joint
    let mut jc = 0.0; // its inertia, about the current joint
    let links = model.links();
    for i in (0..links.len()).rev() {
        let l = &links[i];
        let e = ws.e[i];
        // Move the composite of links i+1.. from joint i+1 to joint i (d = o_{i+1} − o_i).
        let d = l.length * e;
        jc += 2.0 * d.dot(&h) + mass * d.norm_squared();
        h += mass * d;
        // Add link i.
        jc += l.inertia_about_joint();
        h += (l.mass * l.com) * e;
        mass += l.mass;
        m[(i, i)] = jc;
        let oi = ws.o[i];
        for j in 0..i {
            let v = jc + (oi - ws.o[j]).dot(&h);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
    &data.m
}

/// In-place Cholesky factorisation of the leading n×n block (lower triangle L, L Lᵀ = A).
/// False when A is not (numerically) positive definite.
fn cholesky_in_place(a: &mut DMatrix<f64>, n: usize) -> bool {
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    true
}

/// Solves L Lᵀ x = b in place (b becomes x), L the lower triangle of `l`.
fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut DVector<f64>, n: usize) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

/// Forward dynamics: q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q)), by [`crba`], [`nonlinear_effects`]
/// and a Cholesky solve (M stays in [`ArmData::mass_matrix`]). O(n³) with n ≤ 20.
///
/// If M cannot be factorised (only possible for non-finite q), q̈ is all NaN.
pub fn forward_dynamics<'a>(
    model: &ArmModel,
    data: &'a mut ArmData,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> &'a DVector<f64> {
    model.check(tau, "tau");
    crba(model, data, q);
    nonlinear_effects(model, data, q, qd);
    let n = data.n;
    data.chol.copy_from(&data.m);
    for ((a, t), h) in data.qdd.iter_mut().zip(tau).zip(data.nle.iter()) {
        *a = t - h;
    }
    if cholesky_in_place(&mut data.chol, n) {
        cholesky_solve_in_place(&data.chol, &mut data.qdd, n);
    } else {
        data.qdd.fill(f64::NAN);
    }
    &data.qdd
}

/// A symmetric 3×3 matrix (a planar spatial inertia) as its upper triangle
/// `[a00, a01, a02, a11, a12, a22]`.
type Sym3 = [f64; 6];

/// `a · v` for a symmetric `a`.
#[inline(always)]
fn sym_mul(a: &Sym3, v: [f64; 3]) -> [f64; 3] {
    [
        a[0] * v[0] + a[1] * v[1] + a[2] * v[2],
        a[1] * v[0] + a[3] * v[1] + a[4] * v[2],
        a[2] * v[0] + a[4] * v[1] + a[5] * v[2],
    ]
}

#[inline(always)]
fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Forward dynamics by the articulated-body algorithm (Featherstone), O(n): the same q̈ as
/// [`forward_dynamics`] (M(q)⁻¹ (τ − C q̇ − G), to rounding: the tests hold them within
/// 1e-12 relative), without forming M. Into [`ArmData::qdd`].
///
/// Planar spatial algebra in the world frame: a motion vector is (ω, v) with v the velocity
/// of the body point at the origin, a force vector (moment about the origin, force); joint
/// i's motion subspace is Sᵢ = (1, oᵢ.y, −oᵢ.x) (rotation about the joint at oᵢ), its
/// velocity product term cᵢ = vᵢ × Sᵢq̇ᵢ, and gravity enters as the base acceleration
/// (0, −g), as in [`rnea`]. Three passes: velocities and bias forces base to tip,
/// articulated inertias tip to base, accelerations base to tip. If an articulated inertia
/// Dᵢ = SᵢᵀIᵢᴬSᵢ is not positive and finite (only for non-finite q), q̈ is all NaN.
pub fn forward_dynamics_aba<'a>(
    model: &ArmModel,
    data: &'a mut ArmData,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> &'a DVector<f64> {
    check_data(model, data);
    model.check(q, "q");
    model.check(qd, "qd");
    model.check(tau, "tau");
    forward_pass(model, &mut data.ws, q);
    let links = model.links();
    let n = links.len();
    let ws = &data.ws;
    let mut s = [[0.0; 3]; MAX_LINKS];
    let mut c = [[0.0; 3]; MAX_LINKS];
    let mut ia: [Sym3; MAX_LINKS] = [[0.0; 6]; MAX_LINKS];
    let mut pa = [[0.0; 3]; MAX_LINKS];
    // Pass 1, base to tip: velocities, velocity-product terms, rigid inertias and bias forces.
    let mut v = [0.0; 3];
    for i in 0..n {
        let l = &links[i];
        let o = ws.o[i];
        let si = [1.0, o.y, -o.x];
        let w = qd[i];
        let sq = [w, o.y * w, -o.x * w];
        v = [v[0] + sq[0], v[1] + sq[1], v[2] + sq[2]];
        // vᵢ × Sᵢq̇ᵢ (motion cross product; its angular part is zero in the plane).
        c[i] = [
            0.0,
            -v[0] * sq[2] + sq[0] * v[2],
            v[0] * sq[1] - sq[0] * v[1],
        ];
        let com = o + l.com * ws.e[i];
        let m = l.mass;
        let rigid = [
            l.inertia + m * com.norm_squared(),
            -m * com.y,
            m * com.x,
            m,
            0.0,
            m,
        ];
        let h = sym_mul(&rigid, v);
        // vᵢ ×* (Iᵢ vᵢ) (force cross product).
        pa[i] = [v[1] * h[2] - v[2] * h[1], -v[0] * h[2], v[0] * h[1]];
        ia[i] = rigid;
        s[i] = si;
    }
    // Pass 2, tip to base: articulated inertias and bias forces.
    let mut u = [[0.0; 3]; MAX_LINKS];
    let mut d = [0.0; MAX_LINKS];
    let mut uu = [0.0; MAX_LINKS];
    for i in (0..n).rev() {
        let ui = sym_mul(&ia[i], s[i]);
        let di = dot3(s[i], ui);
        let ti = tau[i] - dot3(s[i], pa[i]);
        u[i] = ui;
        d[i] = di;
        uu[i] = ti;
        if i == 0 {
            break;
        }
        let inv = 1.0 / di;
        let a = &ia[i];
        let ja: Sym3 = [
            a[0] - ui[0] * ui[0] * inv,
            a[1] - ui[0] * ui[1] * inv,
            a[2] - ui[0] * ui[2] * inv,
            a[3] - ui[1] * ui[1] * inv,
            a[4] - ui[1] * ui[2] * inv,
            a[5] - ui[2] * ui[2] * inv,
        ];
        let jc = sym_mul(&ja, c[i]);
        let k = ti * inv;
        let pi = pa[i];
        let pp = &mut pa[i - 1];
        for r in 0..3 {
            pp[r] += pi[r] + jc[r] + ui[r] * k;
        }
        let parent = &mut ia[i - 1];
        for r in 0..6 {
            parent[r] += ja[r];
        }
    }
    // Pass 3, base to tip: accelerations, gravity as the base's acceleration (0, −g).
    let g = model.gravity();
    let mut a = [0.0, -g.x, -g.y];
    let mut ok = true;
    for i in 0..n {
        ok &= d[i] > 0.0 && d[i].is_finite();
        let ap = [a[0] + c[i][0], a[1] + c[i][1], a[2] + c[i][2]];
        let qdd = (uu[i] - dot3(u[i], ap)) / d[i];
        a = [
            ap[0] + s[i][0] * qdd,
            ap[1] + s[i][1] * qdd,
            ap[2] + s[i][2] * qdd,
        ];
        data.qdd[i] = qdd;
    }
    if !ok {
        data.qdd.fill(f64::NAN);
    }
    &data.qdd
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::paper::{paper_3r, paper_3r_start};
    use crate::arm::test_util::*;

    /// The inverse dynamics' parts against each other and against closed forms, on random
    /// arms with and without gravity, long ones and angles past ±2π included: RNEA is
    /// M(θ)θ̈ + n(θ, θ̇) with M from CRBA; n(θ, θ̇) = C(θ, θ̇)θ̇ + G(θ) with G = RNEA(θ, 0, 0)
    /// and C θ̇ quadratic in θ̇ (C(θ, 2θ̇)2θ̇ = 4 C(θ, θ̇)θ̇); T = ½ θ̇ᵀMθ̇ and
    /// U = −Σ m_i g·c_i over the links' centres of mass; CRBA leaves the joint positions of
    /// the kinematics in the data.
    #[test]
    fn inverse_dynamics_is_mass_matrix_times_acceleration_plus_the_nonlinear_effects() {
        let mut rng = Rng(10);
        for n in [1, 3, 7, 20] {
            for g in [false, true] {
                let model = random_arm(&mut rng, n, g);
                let mut data = ArmData::new(&model);
                let mut pts = vec![Vec2::zeros(); n + 1];
                for _ in 0..30 {
                    let q = rng.vec(n, -7.0, 7.0);
                    let qd = rng.vec(n, -3.0, 3.0);
                    let qdd = rng.vec(n, -5.0, 5.0);
                    let tau = rnea(&model, &mut data, &q, &qd, &qdd).clone();
                    let nle = nonlinear_effects(&model, &mut data, &q, &qd).clone();
                    let c = coriolis_centrifugal(&model, &mut data, &q, &qd).clone();
                    let gr = gravity(&model, &mut data, &q).clone();
                    let zero = vec![0.0; n];
                    let g0 = rnea(&model, &mut data, &q, &zero, &zero).clone();
                    let qd2: Vec<f64> = qd.iter().map(|w| 2.0 * w).collect();
                    let c2 = coriolis_centrifugal(&model, &mut data, &q, &qd2).clone();
                    let m = crba(&model, &mut data, &q).clone();
                    model.joint_positions_into(&q, &mut pts);
                    assert_eq!(data.joint_positions(), &pts[..]);
                    let a = DVector::from_column_slice(&qdd);
                    let scale = 1.0 + tau.norm() + nle.norm() + (&m * &a).norm();
                    let tol = 1e-12 * scale;
                    assert!(
                        (&tau - (&m * &a + &nle)).norm() < tol,
                        "n = {n}: τ ≠ Mθ̈ + n"
                    );
                    assert!((&nle - (&c + &gr)).norm() < tol, "n = {n}: n ≠ Cθ̇ + G");
                    assert!((&gr - &g0).norm() < tol, "n = {n}: G ≠ RNEA(θ, 0, 0)");
                    assert!(
                        (&c2 - &c * 4.0).norm() < 4.0 * tol,
                        "n = {n}: Cθ̇ not quadratic"
                    );
                    if !g {
                        assert!(gr.norm() == 0.0, "n = {n}: gravity without g: {gr}");
                    }
                    let v = DVector::from_column_slice(&qd);
                    let t = model.kinetic_energy(&q, &qd);
                    let t_want = 0.5 * v.dot(&(&m * &v));
                    assert!((t - t_want).abs() <= 1e-12 * t_want.max(1.0), "n = {n}: T");
                    let u_want: f64 = (0..n)
                        .map(|i| {
                            let l = model.links()[i];
                            -l.mass * model.gravity().dot(&model.point_on_link(&q, i, l.com))
                        })
                        .sum();
                    let u = model.potential_energy(&q);
                    assert!(
                        (u - u_want).abs() <= 1e-12 * (1.0 + u_want.abs()),
                        "n = {n}: U"
                    );
                }
            }
        }
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite() {
        let mut rng = Rng(1);
        for n in [1, 2, 3, 7, 20] {
            let model = random_arm(&mut rng, n, false);
            let mut data = ArmData::new(&model);
            for _ in 0..20 {
                let q = rng.vec(n, -3.2, 3.2);
                let m = crba(&model, &mut data, &q).clone();
                assert!((&m - m.transpose()).norm() <= 1e-14 * m.norm(), "n = {n}");
                let eig = m.clone().symmetric_eigen().eigenvalues;
                assert!(eig.min() > 0.0, "n = {n}: eigenvalues {eig}");
                // Against the energy: ½ q̇ᵀ M q̇ = Σ ½ m |v_c|² + ½ I ω².
                let qd = rng.vec(n, -2.0, 2.0);
                let v = DVector::from_column_slice(&qd);
                let t = 0.5 * v.dot(&(&m * &v));
                let t2 = model.kinetic_energy(&q, &qd);
                assert!(
                    (t - t2).abs() <= 1e-12 * t2.max(1.0),
                    "n = {n}: {t} vs {t2}"
                );
            }
        }
    }

    #[test]
    fn crba_matches_rnea_columns() {
        // M e_k = RNEA(q, 0, e_k) − G.
        let mut rng = Rng(2);
        for n in [3, 7, 20] {
            let model = random_arm(&mut rng, n, true);
            let mut data = ArmData::new(&model);
            let q = rng.vec(n, -3.0, 3.0);
            let m = crba(&model, &mut data, &q).clone();
            let g = gravity(&model, &mut data, &q).clone();
            let zero = vec![0.0; n];
            for k in 0..n {
                let mut ek = vec![0.0; n];
                ek[k] = 1.0;
                let col = rnea(&model, &mut data, &q, &zero, &ek) - &g;
                assert!(
                    (col - m.column(k)).norm() < 1e-12 * m.norm(),
                    "n = {n}, k = {k}"
                );
            }
        }
    }

    #[test]
    fn power_balance_skew_symmetry() {
        // q̇ᵀ(τ − G) = q̇ᵀ M q̈ + ½ q̇ᵀ Ṁ q̇ for any q̈, Ṁ by central differences along q̇.
        let mut rng = Rng(3);
        for n in [2, 3, 7, 20] {
            let model = random_arm(&mut rng, n, true);
            let mut data = ArmData::new(&model);
            for _ in 0..10 {
                let q = rng.vec(n, -3.0, 3.0);
                let qd = rng.vec(n, -2.0, 2.0);
                let qdd = rng.vec(n, -5.0, 5.0);
                let tau = rnea(&model, &mut data, &q, &qd, &qdd).clone();
                let g = gravity(&model, &mut data, &q).clone();
                let m = crba(&model, &mut data, &q).clone();
                let h = 1e-6;
                let mp = crba(&model, &mut data, &add_scaled(&q, h, &qd)).clone();
                let mm = crba(&model, &mut data, &add_scaled(&q, -h, &qd)).clone();
                let mdot = (mp - mm) / (2.0 * h);
                let v = DVector::from_column_slice(&qd);
                let a = DVector::from_column_slice(&qdd);
                let lhs = v.dot(&(&tau - &g));
                let rhs = v.dot(&(&m * &a)) + 0.5 * v.dot(&(&mdot * &v));
                assert!(
                    (lhs - rhs).abs() < 1e-7 * lhs.abs().max(1.0),
                    "n = {n}: {lhs} vs {rhs}"
                );
            }
        }
    }

    #[test]
    fn work_energy_balance_along_forced_trajectories() {
        // With a constant τ and gravity, T + U − τᵀ(q − q₀) is a first integral; its drift
        // under RK4 must be small and shrink as dt⁴ (a wrong M, C or G would leave a drift
        // that does not vanish with dt). Also d/dt T = q̇ᵀ(τ − G) by central differences.
        let mut rng = Rng(4);
        for n in [3, 7] {
            let model = random_arm(&mut rng, n, true);
            let mut data = ArmData::new(&model);
            let q0 = rng.vec(n, -2.0, 2.0);
            let qd0 = rng.vec(n, -1.0, 1.0);
            let tau = rng.vec(n, -0.5, 0.5);
            let e = |s: &State| {
                let work: f64 = (0..n).map(|i| tau[i] * (s.0[i] - q0[i])).sum();
                model.kinetic_energy(&s.0, &s.1) + model.potential_energy(&s.0) - work
            };
            let s0: State = (q0.clone(), qd0.clone());
            let e0 = e(&s0);
            let scale = model.kinetic_energy(&q0, &qd0) + model.potential_energy(&q0).abs() + 1.0;
            let mut drift = [0.0; 2];
            for (r, dt) in [4e-4, 2e-4].into_iter().enumerate() {
                let mut s = s0.clone();
                let steps = (0.5 / dt) as usize;
                for k in 0..steps {
                    let prev = s.clone();
                    s = rk4(&model, &mut data, &s, &tau, dt);
                    if r == 1 && k % 500 == 250 {
                        let next = rk4(&model, &mut data, &s, &tau, dt);
                        let tdot = (model.kinetic_energy(&next.0, &next.1)
                            - model.kinetic_energy(&prev.0, &prev.1))
                            / (2.0 * dt);
                        let g = gravity(&model, &mut data, &s.0);
                        let p: f64 = (0..n).map(|i| s.1[i] * (tau[i] - g[i])).sum();
                        assert!(
                            (tdot - p).abs() < 1e-4 * p.abs().max(1.0),
                            "n = {n}: {tdot} vs {p}"
                        );
                    }
                }
                drift[r] = (e(&s) - e0).abs() / scale;
            }
            assert!(drift[1] < 1e-8, "n = {n}: drift {drift:?}");
            assert!(
                drift[1] < 1e-13 || drift[0] / drift[1] > 10.0,
                "n = {n}: drift {drift:?} does not shrink as dt^4"
            );
        }
    }

    #[test]
    fn rnea_inverts_forward_dynamics() {
        let mut rng = Rng(5);
        for n in [3, 20] {
            for g in [false, true] {
                let model = random_arm(&mut rng, n, g);
                let mut data = ArmData::new(&model);
                for _ in 0..20 {
                    let q = rng.vec(n, -3.2, 3.2);
                    let qd = rng.vec(n, -2.0, 2.0);
                    let tau = rng.vec(n, -3.0, 3.0);
                    let qdd = forward_dynamics(&model, &mut data, &q, &qd, &tau).clone();
                    let back = rnea(&model, &mut data, &q, &qd, qdd.as_slice());
                    let err = max_abs_diff(back.as_slice(), &tau);
                    assert!(err < 1e-10, "n = {n}: |Δτ| = {err}");
                }
            }
        }
    }

    #[test]
    fn two_link_closed_form() {
        let mut rng = Rng(6);
        for _ in 0..50 {
            let g0 = 9.81;
            let model = random_arm(&mut rng, 2, false)
                .with_gravity(Vec2::new(0.0, -g0))
                .unwrap();
            let [a, b] = [model.links()[0], model.links()[1]];
            let (m1, m2, l1, c1, c2, i1, i2) =
                (a.mass, b.mass, a.length, a.com, b.com, a.inertia, b.inertia);
            let q = rng.vec(2, -3.2, 3.2);
            let qd = rng.vec(2, -3.0, 3.0);
            let (cq2, sq2) = (q[1].cos(), q[1].sin());
            let m11 = i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cq2);
            let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * cq2);
            let m22 = i2 + m2 * c2 * c2;
            let hh = m2 * l1 * c2 * sq2;
            let cor = [
                -hh * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
                hh * qd[0] * qd[0],
            ];
            let g = [
                (m1 * c1 + m2 * l1) * g0 * q[0].cos() + m2 * c2 * g0 * (q[0] + q[1]).cos(),
                m2 * c2 * g0 * (q[0] + q[1]).cos(),
            ];
            let mut data = ArmData::new(&model);
            let m = crba(&model, &mut data, &q);
            let e = max_abs_diff(m.as_slice(), &[m11, m12, m12, m22]);
            assert!(e < 1e-12, "M: {e}");
            let c = coriolis_centrifugal(&model, &mut data, &q, &qd);
            assert!(
                max_abs_diff(c.as_slice(), &cor) < 1e-12,
                "C q̇: {c} vs {cor:?}"
            );
            let gg = gravity(&model, &mut data, &q);
            assert!(max_abs_diff(gg.as_slice(), &g) < 1e-12, "G: {gg} vs {g:?}");
            let nle = nonlinear_effects(&model, &mut data, &q, &qd);
            let want = [cor[0] + g[0], cor[1] + g[1]];
            assert!(max_abs_diff(nle.as_slice(), &want) < 1e-12);
        }
    }

    #[test]
    fn free_arm_conserves_energy() {
        // Undamped, unforced paper arm, RK4 at 1e-4 s for 10 s.
        let model = paper_3r();
        let mut data = ArmData::new(&model);
        let mut s: State = (paper_3r_start().to_vec(), vec![1.5, -2.0, 3.0]);
        let tau = [0.0; 3];
        let e0 = model.kinetic_energy(&s.0, &s.1);
        for _ in 0..100_000 {
            s = rk4(&model, &mut data, &s, &tau, 1e-4);
        }
        let e1 = model.kinetic_energy(&s.0, &s.1);
        assert!(((e1 - e0) / e0).abs() < 1e-8, "energy {e0} -> {e1}");
    }

    #[test]
    fn gravity_is_the_gradient_of_the_potential() {
        let mut rng = Rng(8);
        for n in [1, 3, 7, 20] {
            let model = random_arm(&mut rng, n, true);
            let mut data = ArmData::new(&model);
            let h = 1e-6;
            for _ in 0..5 {
                let q = rng.vec(n, -3.2, 3.2);
                let g = gravity(&model, &mut data, &q).clone();
                for k in 0..n {
                    let mut qp = q.clone();
                    let mut qm = q.clone();
                    qp[k] += h;
                    qm[k] -= h;
                    let d = (model.potential_energy(&qp) - model.potential_energy(&qm)) / (2.0 * h);
                    assert!(
                        (d - g[k]).abs() < 1e-6 * g.norm().max(1.0),
                        "n = {n}, k = {k}: {d} vs {}",
                        g[k]
                    );
                }
                // No gravity in C q̇, all of it in the nle.
                let qd = rng.vec(n, -1.0, 1.0);
                let c = coriolis_centrifugal(&model, &mut data, &q, &qd).clone();
                let nle = nonlinear_effects(&model, &mut data, &q, &qd);
                assert!((nle - c - g).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn aba_agrees_with_crba_and_cholesky() {
        // The articulated-body algorithm against the reference path (CRBA + RNEA + Cholesky)
        // on random arms and states. Both solve M q̈ = τ − C q̇ − G with rounding errors of
        // order cond(M)·ε: within 1e-12 relative for arms up to 5 links (the simulated arms
        // have 3), and within 64·cond(M)·ε for every arm up to 20 links (random 20-link
        // chains reach cond(M) ~ 1e6).
        let mut rng = Rng(77);
        let mut worst = 0.0f64;
        for n in [1, 2, 3, 4, 5, 8, 20] {
            for g in [false, true] {
                let model = random_arm(&mut rng, n, g);
                let mut data = ArmData::new(&model);
                for _ in 0..200 {
                    let q = rng.vec(n, -3.2, 3.2);
                    let qd = rng.vec(n, -3.0, 3.0);
                    let tau = rng.vec(n, -5.0, 5.0);
                    let want = forward_dynamics(&model, &mut data, &q, &qd, &tau).clone();
                    let eig = data.mass_matrix().clone().symmetric_eigen().eigenvalues;
                    let cond = eig.max() / eig.min();
                    let got = forward_dynamics_aba(&model, &mut data, &q, &qd, &tau).clone();
                    let rel = (&got - &want).norm() / want.norm().max(1e-300);
                    let tol = if n <= 5 {
                        1e-12
                    } else {
                        64.0 * cond * f64::EPSILON
                    };
                    if n <= 5 {
                        worst = worst.max(rel);
                    }
                    assert!(
                        rel <= tol,
                        "n = {n}: {got} vs {want} (rel {rel:e}, cond {cond:e})"
                    );
                }
            }
        }
        let model = paper_3r();
        let mut data = ArmData::new(&model);
        let q = paper_3r_start();
        let want =
            forward_dynamics(&model, &mut data, &q, &[0.3, -0.2, 0.5], &[1.0, 0.5, 0.1]).clone();
        let got = forward_dynamics_aba(&model, &mut data, &q, &[0.3, -0.2, 0.5], &[1.0, 0.5, 0.1]);
        assert!(
            (got - &want).norm() <= 1e-12 * want.norm(),
            "worst {worst:e}"
        );
        // Non-finite q: all NaN, as forward_dynamics.
        let nan = forward_dynamics_aba(
            &model,
            &mut data,
            &[f64::NAN, 0.0, 0.0],
            &[0.0; 3],
            &[0.0; 3],
        );
        assert!(nan.iter().all(|x| x.is_nan()));
    }
}
