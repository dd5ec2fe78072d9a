//! The planar n-link revolute manipulator: kinematics and rigid-body dynamics.
//!
//! What it is for: the controller's *model* of the arm of Sec. 3.4 / 6.2 — the Jacobian J of
//! the tip and of the control points, J̇θ̇, and M(θ), C(θ, θ̇)θ̇, G(θ) of the computed-torque
//! law (16) — and, built from the true parameters, the simulator's plant
//! (M θ̈ + C θ̇ + G = 𝒯 + Σ Jᵀ f). The controller may hold a wrong model
//! ([`ArmModel::scaled`], Table 3) while the plant holds the nominal one.
//!
//! The chain: n ∈ 1..=[`MAX_LINKS`] rigid links in a plane, joined by revolute joints about z,
//! base joint at the origin. Joint angles are *relative*: θ₁ is measured from +x and θᵢ from
//! link i−1, so link i points along φᵢ = θ₁ + … + θᵢ. Gravity is an in-plane vector
//! (zero for the paper's horizontal arm). Links are indexed from 0 in the API (link 0 is the
//! paper's link 1).
//!
//! The design follows Pinocchio: an immutable [`ArmModel`] (parameters) and an [`ArmData`]
//! (preallocated workspaces and results, built once by [`ArmData::new`]), and free algorithms
//! [`crba`] (M by the composite-rigid-body algorithm, O(n²)), [`rnea`] (inverse dynamics by
//! recursive Newton–Euler, O(n)), [`nonlinear_effects`], [`coriolis_centrifugal`],
//! [`gravity`], [`forward_dynamics`] (M q̈ = τ − C q̇ − G by an in-place Cholesky
//! factorisation), [`point_jacobian`], [`tip_jacobian`] and [`jdot_qd`]. None of them
//! allocates. Joint vectors are passed as slices (`&[f64]` of length n; a `DVector` gives one
//! with `as_slice()`).
//!
//! What it is not: a general multibody library. There are no prismatic joints, no branching,
//! no joint limits, friction or motor models, no collision geometry and no contact: the
//! simulator computes contact forces and applies them as generalised forces Jᵀf.

use std::fmt;

use nalgebra::{DMatrix, DVector};

use crate::math::{cross, rot90, Vec2};

/// The largest number of links an [`ArmModel`] may have.
pub const MAX_LINKS: usize = 20;

/// The parameters of one link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkParams {
    /// Length (m): the distance from this link's joint to the next joint (or the tip).
    pub length: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Distance of the centre of mass from the link's joint, along the link (m).
    pub com: f64,
    /// Moment of inertia about the centre of mass, about z (kg m²).
    pub inertia: f64,
}

impl LinkParams {
    /// A uniform thin rod: centre of mass at mid-link, inertia m l²/12.
    ///
    /// ```
    /// let r = forcenav_control::arm::LinkParams::uniform_rod(0.3, 2.0);
    /// assert_eq!(r.com, 0.15);
    /// assert!((r.inertia - 0.015).abs() < 1e-15);
    /// ```
    pub fn uniform_rod(length: f64, mass: f64) -> Self {
        LinkParams {
            length,
            mass,
            com: 0.5 * length,
            inertia: mass * length * length / 12.0,
        }
    }

    /// Moment of inertia about the link's own joint, I + m c² (kg m²).
    pub fn inertia_about_joint(&self) -> f64 {
        self.inertia + self.mass * self.com * self.com
    }
}

/// Why an [`ArmModel`] could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum ArmError {
    /// The number of links is not in 1..=[`MAX_LINKS`].
    LinkCount(usize),
    /// A link parameter is out of range.
    Link {
        /// The link's index (0-based).
        link: usize,
        /// Which parameter (`"length"`, `"mass"`, `"com"`, `"inertia"`).
        param: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
    /// The gravity vector is not finite.
    Gravity(Vec2),
    /// A scale factor of [`ArmModel::scaled`] is not positive and finite.
    Scale {
        /// `"length_factor"` or `"mass_factor"`.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

impl fmt::Display for ArmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ArmError::LinkCount(n) => {
                write!(f, "an arm has 1 to {MAX_LINKS} links, not {n}")
            }
            ArmError::Link {
                link,
                param,
                value,
                requirement,
            } => write!(
                f,
                "link {link} (0-based): {param} = {value}, but it must be {requirement}"
            ),
            ArmError::Gravity(g) => {
                write!(f, "gravity ({}, {}) is not finite", g.x, g.y)
            }
            ArmError::Scale { what, value } => {
                write!(f, "{what} = {value}, but it must be positive and finite")
            }
        }
    }
}

impl std::error::Error for ArmError {}

/// The parameters of a planar revolute chain (immutable; the workspaces are in [`ArmData`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmModel {
    links: Vec<LinkParams>,
    gravity: Vec2,
}

impl ArmModel {
    /// Builds a model from its links (base to tip) and the in-plane gravity vector (m/s²,
    /// e.g. (0, −9.81); zero for a horizontal arm).
    ///
    /// Checks 1 ≤ n ≤ [`MAX_LINKS`], lengths and masses positive and finite, the centre of
    /// mass finite, the inertia finite and ≥ 0, and I + m c² > 0 (each link has inertia about
    /// its joint, which makes M positive definite).
    pub fn new(links: Vec<LinkParams>, gravity: Vec2) -> Result<Self, ArmError> {
        if links.is_empty() || links.len() > MAX_LINKS {
            return Err(ArmError::LinkCount(links.len()));
        }
        for (i, l) in links.iter().enumerate() {
            let bad = |param, value, requirement| ArmError::Link {
                link: i,
                param,
                value,
                requirement,
            };
            if !(l.length.is_finite() && l.length > 0.0) {
                return Err(bad("length", l.length, "positive and finite"));
            }
            if !(l.mass.is_finite() && l.mass > 0.0) {
                return Err(bad("mass", l.mass, "positive and finite"));
            }
            if !l.com.is_finite() {
                return Err(bad("com", l.com, "finite"));
            }
            if !(l.inertia.is_finite() && l.inertia >= 0.0) {
                return Err(bad("inertia", l.inertia, "finite and non-negative"));
            }
            if l.inertia_about_joint() <= 0.0 {
                return Err(bad(
                    "inertia",
                    l.inertia,
                    "positive when the centre of mass is at the joint",
                ));
            }
        }
        if !(gravity.x.is_finite() && gravity.y.is_finite()) {
            return Err(ArmError::Gravity(gravity));
        }
        Ok(ArmModel { links, gravity })
    }

    /// The number of links n (= joints = degrees of freedom).
    #[inline]
    pub fn n_links(&self) -> usize {
        self.links.len()
    }

    /// The links, base to tip.
    #[inline]
    pub fn links(&self) -> &[LinkParams] {
        &self.links
    }

    /// The in-plane gravity vector (m/s²).
    #[inline]
    pub fn gravity(&self) -> Vec2 {
        self.gravity
    }

    /// The same arm under another gravity vector.
    pub fn with_gravity(&self, gravity: Vec2) -> Result<Self, ArmError> {
        ArmModel::new(self.links.clone(), gravity)
    }

    /// The sum of the link lengths (m): the reach of the fully stretched arm.
    pub fn reach(&self) -> f64 {
        self.links.iter().map(|l| l.length).sum()
    }

    /// The model error of Table 3: every length × `length_factor`, every mass ×
    /// `mass_factor`, the centres of mass × `length_factor` and the inertias ×
    /// `mass_factor · length_factor²`.
    ///
    /// For uniform rods (the paper's) this is the rod recomputed from the scaled length and
    /// mass (c = l′/2, I = m′l′²/12) up to rounding; a non-uniform link keeps its shape.
    /// Gravity is unchanged.
    pub fn scaled(&self, length_factor: f64, mass_factor: f64) -> Result<Self, ArmError> {
        for (what, value) in [
            ("length_factor", length_factor),
            ("mass_factor", mass_factor),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ArmError::Scale { what, value });
            }
        }
        let links = self
            .links
            .iter()
            .map(|l| LinkParams {
                length: l.length * length_factor,
                mass: l.mass * mass_factor,
                com: l.com * length_factor,
                inertia: l.inertia * mass_factor * length_factor * length_factor,
            })
            .collect();
        ArmModel::new(links, self.gravity)
    }

    #[inline]
    fn check(&self, v: &[f64], what: &str) {
        assert_eq!(
            v.len(),
            self.links.len(),
            "{what} has {} entries for an arm of {} links",
            v.len(),
            self.links.len()
        );
    }

    #[inline]
    fn check_link(&self, link: usize) {
        assert!(
            link < self.links.len(),
            "link {link} out of range for an arm of {} links",
            self.links.len()
        );
    }

    /// Joint positions: `out[0]` the base (origin), `out[i]` joint i's position, `out[n]` the
    /// tip. `out` must have n + 1 entries.
    pub fn joint_positions_into(&self, q: &[f64], out: &mut [Vec2]) {
        self.check(q, "q");
        assert_eq!(
            out.len(),
            self.links.len() + 1,
            "out must have n + 1 entries"
        );
        let mut phi = 0.0;
        let mut o = Vec2::zeros();
        out[0] = o;
        for (i, l) in self.links.iter().enumerate() {
            phi += q[i];
            let (s, c) = phi.sin_cos();
            o += l.length * Vec2::new(c, s);
            out[i + 1] = o;
        }
    }

    /// The point at distance `s` (m) from joint `link` along link `link` (0-based). `s` is
    /// usually in [0, lᵢ]; other values extend the link's line.
    pub fn point_on_link(&self, q: &[f64], link: usize, s: f64) -> Vec2 {
        self.check(q, "q");
        self.check_link(link);
        let mut phi = 0.0;
        let mut o = Vec2::zeros();
        for (i, l) in self.links.iter().enumerate().take(link + 1) {
            phi += q[i];
            let (sn, c) = phi.sin_cos();
            let e = Vec2::new(c, sn);
            if i == link {
                return o + s * e;
            }
            o += l.length * e;
        }
        unreachable!("link index checked")
    }

    /// The tip position (the end of the last link).
    pub fn tip_position(&self, q: &[f64]) -> Vec2 {
        let last = self.links.len() - 1;
        self.point_on_link(q, last, self.links[last].length)
    }

    /// The velocity of the point [`point_on_link`](Self::point_on_link)`(q, link, s)`:
    /// J(q) q̇.
    pub fn point_velocity(&self, q: &[f64], qd: &[f64], link: usize, s: f64) -> Vec2 {
        self.check(q, "q");
        self.check(qd, "qd");
        self.check_link(link);
        let (mut phi, mut w) = (0.0, 0.0);
        let mut v = Vec2::zeros();
        for (i, l) in self.links.iter().enumerate().take(link + 1) {
            phi += q[i];
            w += qd[i];
            let (sn, c) = phi.sin_cos();
            let en = Vec2::new(-sn, c);
            let r = if i == link { s } else { l.length };
            v += (w * r) * en;
        }
        v
    }

    /// The 2×n Jacobian of the point at distance `s` along link `link`, into `out` (2×n).
    /// Column j is R(90°)(p − oⱼ) for j ≤ `link` (oⱼ joint j's position) and zero beyond.
    pub fn point_jacobian_into(&self, q: &[f64], link: usize, s: f64, out: &mut DMatrix<f64>) {
        let n = self.links.len();
        assert_eq!(out.shape(), (2, n), "the Jacobian must be 2×n");
        let p = self.point_on_link(q, link, s);
        let mut phi = 0.0;
        let mut o = Vec2::zeros();
        for (j, l) in self.links.iter().enumerate() {
            if j > link {
                out[(0, j)] = 0.0;
                out[(1, j)] = 0.0;
                continue;
            }
            let col = rot90(p - o);
            out[(0, j)] = col.x;
            out[(1, j)] = col.y;
            phi += q[j];
            let (sn, c) = phi.sin_cos();
            o += l.length * Vec2::new(c, sn);
        }
    }

    /// The 2×n tip Jacobian, into `out` (2×n).
    pub fn tip_jacobian_into(&self, q: &[f64], out: &mut DMatrix<f64>) {
        let last = self.links.len() - 1;
        self.point_jacobian_into(q, last, self.links[last].length, out);
    }

    /// J̇(q, q̇) q̇ of the point at distance `s` along link `link`: the point's acceleration
    /// at q̈ = 0, −Σₖ<ᵢ ωₖ² lₖ eₖ − ωᵢ² s eᵢ with ωₖ = θ̇₁ + … + θ̇ₖ and eₖ link k's direction.
    pub fn point_jdot_qd(&self, q: &[f64], qd: &[f64], link: usize, s: f64) -> Vec2 {
        self.check(q, "q");
        self.check(qd, "qd");
        self.check_link(link);
        let (mut phi, mut w) = (0.0, 0.0);
        let mut a = Vec2::zeros();
        for (i, l) in self.links.iter().enumerate().take(link + 1) {
            phi += q[i];
            w += qd[i];
            let (sn, c) = phi.sin_cos();
            let r = if i == link { s } else { l.length };
            a -= (w * w * r) * Vec2::new(c, sn);
        }
        a
    }

    /// J̇(q, q̇) q̇ of the tip.
    pub fn tip_jdot_qd(&self, q: &[f64], qd: &[f64]) -> Vec2 {
        let last = self.links.len() - 1;
        self.point_jdot_qd(q, qd, last, self.links[last].length)
    }

    /// Kinetic energy ½ q̇ᵀ M(q) q̇ (J), computed link by link (Σ ½ m |v_c|² + ½ I ω²).
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        self.check(q, "q");
        self.check(qd, "qd");
        let (mut phi, mut w) = (0.0, 0.0);
        let mut v_o = Vec2::zeros();
        let mut t = 0.0;
        for (i, l) in self.links.iter().enumerate() {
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

    /// Potential energy U(q) = −Σ mᵢ g·cᵢ (J), cᵢ the centres of mass; G = ∂U/∂q.
    pub fn potential_energy(&self, q: &[f64]) -> f64 {
        self.check(q, "q");
        let mut phi = 0.0;
        let mut o = Vec2::zeros();
        let mut u = 0.0;
        for (i, l) in self.links.iter().enumerate() {
            phi += q[i];
            let (sn, c) = phi.sin_cos();
            let e = Vec2::new(c, sn);
            u -= l.mass * self.gravity.dot(&(o + l.com * e));
            o += l.length * e;
        }
        u
    }
}

/// Per-link scratch of the recursive algorithms.
#[derive(Clone, Debug)]
struct Workspace {
    /// Link directions eᵢ = (cos φᵢ, sin φᵢ).
    e: Vec<Vec2>,
    /// Joint positions o₀ … oₙ (oₙ the tip).
    o: Vec<Vec2>,
    /// Angular accelerations of the links.
    wd: Vec<f64>,
    /// Centre-of-mass accelerations (gravity folded in as a base acceleration −g).
    ac: Vec<Vec2>,
}

/// Workspaces and results of the algorithms for one [`ArmModel`] (built once, reused:
/// the algorithms then allocate nothing).
///
/// Each algorithm writes its own result field and returns a reference to it; the accessors
/// give the last result again.
#[derive(Clone, Debug)]
pub struct ArmData {
    n: usize,
    ws: Workspace,
    m: DMatrix<f64>,
    chol: DMatrix<f64>,
    tau: DVector<f64>,
    nle: DVector<f64>,
    cor: DVector<f64>,
    g: DVector<f64>,
    qdd: DVector<f64>,
    j: DMatrix<f64>,
}

impl ArmData {
    /// Allocates the workspaces for `model` (all results zero).
    pub fn new(model: &ArmModel) -> Self {
        let n = model.n_links();
        ArmData {
            n,
            ws: Workspace {
                e: vec![Vec2::zeros(); n],
                o: vec![Vec2::zeros(); n + 1],
                wd: vec![0.0; n],
                ac: vec![Vec2::zeros(); n],
            },
            m: DMatrix::zeros(n, n),
            chol: DMatrix::zeros(n, n),
            tau: DVector::zeros(n),
            nle: DVector::zeros(n),
            cor: DVector::zeros(n),
            g: DVector::zeros(n),
            qdd: DVector::zeros(n),
            j: DMatrix::zeros(2, n),
        }
    }

    /// The number of links these workspaces are for.
    pub fn n_links(&self) -> usize {
        self.n
    }
    /// M(q) from the last [`crba`] (or [`forward_dynamics`]).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.m
    }
    /// τ from the last [`rnea`].
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }
    /// C(q, q̇) q̇ + G(q) from the last [`nonlinear_effects`] (or [`forward_dynamics`]).
    pub fn nonlinear_effects(&self) -> &DVector<f64> {
        &self.nle
    }
    /// C(q, q̇) q̇ from the last [`coriolis_centrifugal`].
    pub fn coriolis_centrifugal(&self) -> &DVector<f64> {
        &self.cor
    }
    /// G(q) from the last [`gravity`].
    pub fn generalized_gravity(&self) -> &DVector<f64> {
        &self.g
    }
    /// q̈ from the last [`forward_dynamics`].
    pub fn qdd(&self) -> &DVector<f64> {
        &self.qdd
    }
    /// The 2×n Jacobian from the last [`point_jacobian`] or [`tip_jacobian`].
    pub fn jacobian(&self) -> &DMatrix<f64> {
        &self.j
    }
    /// Joint positions o₀ (base) … oₙ (tip) from the last [`joint_positions`], [`crba`] or
    /// [`forward_dynamics`].
    pub fn joint_positions(&self) -> &[Vec2] {
        &self.ws.o
    }
}

#[inline]
fn check_data(model: &ArmModel, data: &ArmData) {
    assert_eq!(
        data.n,
        model.n_links(),
        "ArmData was built for {} links, the model has {}",
        data.n,
        model.n_links()
    );
}

/// Link directions and joint positions into the workspace.
fn kinematics(model: &ArmModel, ws: &mut Workspace, q: &[f64]) {
    let mut phi = 0.0;
    let mut o = Vec2::zeros();
    ws.o[0] = o;
    for (i, l) in model.links.iter().enumerate() {
        phi += q[i];
        let (s, c) = phi.sin_cos();
        let e = Vec2::new(c, s);
        ws.e[i] = e;
        o += l.length * e;
        ws.o[i + 1] = o;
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
    // Forward: link velocities and accelerations.
    let (mut phi, mut w, mut wd) = (0.0, 0.0, 0.0);
    let mut a_o = if with_gravity {
        -model.gravity
    } else {
        Vec2::zeros()
    };
    for (i, l) in model.links.iter().enumerate() {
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
        ws.e[i] = e;
        ws.wd[i] = wd;
        ws.ac[i] = a_o + (wd * l.com) * en - (w * w * l.com) * e;
        a_o += (wd * l.length) * en - (w * w * l.length) * e;
    }
    // Backward: the force f and moment τ that link i−1 exerts on link i at joint i.
    let mut f_next = Vec2::zeros();
    let mut n_next = 0.0;
    for i in (0..model.links.len()).rev() {
        let l = &model.links[i];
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

/// The joint positions o₀ (base) … oₙ (tip), n + 1 points.
pub fn joint_positions<'a>(model: &ArmModel, data: &'a mut ArmData, q: &[f64]) -> &'a [Vec2] {
    check_data(model, data);
    model.check(q, "q");
    kinematics(model, &mut data.ws, q);
    &data.ws.o
}

/// The joint-space inertia matrix M(q) by the composite-rigid-body algorithm, O(n²).
///
/// With the composite of links i…n−1 described about joint i by its inertia Jᵢ and first
/// moment hᵢ = Σₖ≥ᵢ mₖ(cₖ − oᵢ), Mᵢᵢ = Jᵢ and Mⱼᵢ = Mᵢⱼ = Jᵢ + (oᵢ − oⱼ)·hᵢ for j < i.
pub fn crba<'a>(model: &ArmModel, data: &'a mut ArmData, q: &[f64]) -> &'a DMatrix<f64> {
    check_data(model, data);
    model.check(q, "q");
    kinematics(model, &mut data.ws, q);
    let ws = &data.ws;
    let m = &mut data.m;
    let mut mass = 0.0; // composite mass of links i..
    let mut h = Vec2::zeros(); // its first moment, about the current joint
    let mut jc = 0.0; // its inertia, about the current joint
    for i in (0..model.links.len()).rev() {
        let l = &model.links[i];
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

/// The 2×n Jacobian of the point at distance `s` along link `link` (0-based), in
/// [`ArmData::jacobian`]. See [`ArmModel::point_jacobian_into`].
pub fn point_jacobian<'a>(
    model: &ArmModel,
    data: &'a mut ArmData,
    q: &[f64],
    link: usize,
    s: f64,
) -> &'a DMatrix<f64> {
    check_data(model, data);
    model.point_jacobian_into(q, link, s, &mut data.j);
    &data.j
}

/// The 2×n tip Jacobian, in [`ArmData::jacobian`].
pub fn tip_jacobian<'a>(model: &ArmModel, data: &'a mut ArmData, q: &[f64]) -> &'a DMatrix<f64> {
    check_data(model, data);
    model.tip_jacobian_into(q, &mut data.j);
    &data.j
}

/// J̇(q, q̇) q̇ of the point at distance `s` along link `link`; see
/// [`ArmModel::point_jdot_qd`] (and [`ArmModel::tip_jdot_qd`] for the tip).
pub fn jdot_qd(model: &ArmModel, q: &[f64], qd: &[f64], link: usize, s: f64) -> Vec2 {
    model.point_jdot_qd(q, qd, link, s)
}

/// What [`damped_pinv`] found and used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinvInfo {
    /// The smallest singular value σ_min of J.
    pub sigma_min: f64,
    /// The damping λ² that was applied (0 away from singularities).
    pub lambda_sq: f64,
}

/// The damped pseudoinverse J† = Jᵀ(JJᵀ + λ²I)⁻¹ of a 2×n Jacobian, into `out` (n×2).
///
/// Damping only near singularities (Nakamura; Maciejewski): λ² = 0 when σ_min(J) ≥ `eps`,
/// else λ² = `lambda_max`²(1 − (σ_min/`eps`)²). σ_min² is the smaller eigenvalue of the 2×2
/// JJᵀ, computed as det/λ_max for accuracy near singularities. If JJᵀ + λ²I is singular
/// (J = 0 with `lambda_max` = 0, or a rank-deficient J with `eps` = 0), `out` is zero.
/// Allocates nothing.
///
/// ```
/// use forcenav_control::arm::damped_pinv;
/// use nalgebra::DMatrix;
/// let j = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, 2.0, 0.0]);
/// let mut p = DMatrix::zeros(3, 2);
/// let info = damped_pinv(&j, 0.1, 1e-3, &mut p);
/// assert_eq!(info.lambda_sq, 0.0);
/// assert!((&j * &p - DMatrix::<f64>::identity(2, 2)).norm() < 1e-15);
/// ```
pub fn damped_pinv(
    j: &DMatrix<f64>,
    lambda_max: f64,
    eps: f64,
    out: &mut DMatrix<f64>,
) -> PinvInfo {
    let n = j.ncols();
    assert_eq!(j.nrows(), 2, "damped_pinv takes a 2×n Jacobian");
    assert_eq!(out.shape(), (n, 2), "the pseudoinverse must be n×2");
    let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let (x, y) = (j[(0, k)], j[(1, k)]);
        a += x * x;
        b += x * y;
        d += y * y;
    }
    let mean = 0.5 * (a + d);
    let r = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let ev_max = mean + r;
    let ev_min = if ev_max > 0.0 {
        ((a * d - b * b) / ev_max).max(0.0)
    } else {
        0.0
    };
    let sigma_min = ev_min.sqrt();
    let lambda_sq = if sigma_min >= eps {
        0.0
    } else {
        let ratio = sigma_min / eps;
        lambda_max * lambda_max * (1.0 - ratio * ratio)
    };
    let (a, d) = (a + lambda_sq, d + lambda_sq);
    let det = a * d - b * b;
    if !(det > 0.0 && det.is_finite()) {
        out.fill(0.0);
        return PinvInfo {
            sigma_min,
            lambda_sq,
        };
    }
    // (JJᵀ + λ²I)⁻¹ = [d −b; −b a] / det.
    let (i00, i01, i11) = (d / det, -b / det, a / det);
    for k in 0..n {
        let (x, y) = (j[(0, k)], j[(1, k)]);
        out[(k, 0)] = x * i00 + y * i01;
        out[(k, 1)] = x * i01 + y * i11;
    }
    PinvInfo {
        sigma_min,
        lambda_sq,
    }
}

/// Joint angles (rad) that put the tip at `target` (m): Levenberg–Marquardt (damped least
/// squares) from `seed`, Δq = Jᵀ(JJᵀ + μ²I)⁻¹ e, with μ raised when a step does not reduce
/// the error and lowered when it does. For a redundant arm the solution is the one the
/// iteration reaches from `seed` (no posture optimisation). Returns the smallest tip error
/// (m) reached when it does not get within `tol` in `max_iter` steps (a target out of reach,
/// or a seed at a singularity).
///
/// ```
/// use forcenav_control::arm::{paper_3r, tip_inverse_kinematics};
/// use forcenav_control::math::vec2;
/// let arm = paper_3r();
/// let q = tip_inverse_kinematics(&arm, vec2(0.3, 0.5), &[0.5, -0.5, 0.5], 1e-12, 200).unwrap();
/// assert!((arm.tip_position(&q) - vec2(0.3, 0.5)).norm() < 1e-12);
/// // Out of reach (0.8 m): the best it can do is ≈ 0.2 m short.
/// let e = tip_inverse_kinematics(&arm, vec2(1.0, 0.0), &[0.5, -0.5, 0.5], 1e-12, 200).unwrap_err();
/// assert!((e - 0.2).abs() < 1e-6);
/// ```
pub fn tip_inverse_kinematics(
    model: &ArmModel,
    target: Vec2,
    seed: &[f64],
    tol: f64,
    max_iter: usize,
) -> Result<Vec<f64>, f64> {
    let n = model.n_links();
    assert_eq!(seed.len(), n, "one seed angle per joint");
    let mut q = seed.to_vec();
    let mut trial = q.clone();
    let mut j = DMatrix::zeros(2, n);
    let mut err = target - model.tip_position(&q);
    let mut mu2 = 1e-4;
    for _ in 0..max_iter {
        if err.norm() <= tol {
            return Ok(q);
        }
        model.tip_jacobian_into(&q, &mut j);
        let (mut a, mut b, mut d) = (mu2, 0.0, mu2);
        for k in 0..n {
            let (x, y) = (j[(0, k)], j[(1, k)]);
            a += x * x;
            b += x * y;
            d += y * y;
        }
        let det = a * d - b * b;
        // w = (JJᵀ + μ²I)⁻¹ e, then Δq = Jᵀ w.
        let w = Vec2::new(d * err.x - b * err.y, a * err.y - b * err.x) / det;
        for k in 0..n {
            trial[k] = q[k] + j[(0, k)] * w.x + j[(1, k)] * w.y;
        }
        let e_trial = target - model.tip_position(&trial);
        if e_trial.norm() < err.norm() {
            q.copy_from_slice(&trial);
            err = e_trial;
            mu2 = (mu2 * 0.1).max(1e-12);
        } else {
            mu2 *= 10.0;
            if mu2 > 1e6 {
                break;
            }
        }
    }
    if err.norm() <= tol {
        Ok(q)
    } else {
        Err(err.norm())
    }
}

/// Link lengths of the paper's arm (Sec. 6.2), base to tip (m).
pub const PAPER_3R_LENGTHS: [f64; 3] = [0.4, 0.3, 0.1];
/// Link masses of the paper's arm (kg).
pub const PAPER_3R_MASSES: [f64; 3] = [1.0, 1.0, 1.0];
/// The paper's start position of the tip (m).
pub const PAPER_3R_START_TIP: [f64; 2] = [0.6, 0.25];

/// The paper's 3R arm (Sec. 6.2, Table 3 nominal): links 0.4, 0.3, 0.1 m, 1 kg each,
/// uniform rods, horizontal plane (zero gravity).
pub fn paper_3r() -> ArmModel {
    let links = PAPER_3R_LENGTHS
        .iter()
        .zip(PAPER_3R_MASSES)
        .map(|(&l, m)| LinkParams::uniform_rod(l, m))
        .collect();
    ArmModel::new(links, Vec2::zeros()).expect("the paper's arm is valid")
}

/// The paper's start configuration (rad): the tip at (0.6, 0.25) with link 3 along +x
/// (θ₁ + θ₂ + θ₃ = 0) and the elbow on the upper side (θ₂ < 0), ≈ (1.00832, −1.30734,
/// 0.29902). Computed by two-link inverse kinematics of the wrist point (0.5, 0.25).
pub fn paper_3r_start() -> [f64; 3] {
    let [l1, l2, l3] = PAPER_3R_LENGTHS;
    let w = Vec2::new(PAPER_3R_START_TIP[0] - l3, PAPER_3R_START_TIP[1]);
    let c2 = ((w.norm_squared() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let t2 = -c2.acos();
    let t1 = w.y.atan2(w.x) - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
    [t1, t2, -t1 - t2]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64: a tiny deterministic generator for the tests.
    struct Rng(u64);
    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        /// Uniform in [lo, hi).
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
        }
        fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
            (0..n).map(|_| self.uniform(lo, hi)).collect()
        }
    }

    /// A random, non-uniform arm of n links (with gravity when `g`).
    fn random_arm(rng: &mut Rng, n: usize, g: bool) -> ArmModel {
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

    fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    fn add_scaled(a: &[f64], k: f64, b: &[f64]) -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x + k * y).collect()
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

    type State = (Vec<f64>, Vec<f64>);

    /// One RK4 step of q̈ = FD(q, q̇, τ).
    fn rk4(model: &ArmModel, data: &mut ArmData, s: &State, tau: &[f64], dt: f64) -> State {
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
    fn jacobians_match_finite_differences() {
        let mut rng = Rng(7);
        for n in [1, 3, 7] {
            let model = random_arm(&mut rng, n, false);
            let mut data = ArmData::new(&model);
            let h = 1e-6;
            for _ in 0..10 {
                let q = rng.vec(n, -3.2, 3.2);
                let qd = rng.vec(n, -2.0, 2.0);
                for link in 0..n {
                    let s = rng.uniform(0.0, model.links()[link].length);
                    let j = point_jacobian(&model, &mut data, &q, link, s).clone();
                    for k in 0..n {
                        let mut qp = q.clone();
                        let mut qm = q.clone();
                        qp[k] += h;
                        qm[k] -= h;
                        let col = (model.point_on_link(&qp, link, s)
                            - model.point_on_link(&qm, link, s))
                            / (2.0 * h);
                        assert!(
                            (col.x - j[(0, k)]).abs() < 1e-8 && (col.y - j[(1, k)]).abs() < 1e-8
                        );
                        if k > link {
                            assert_eq!((j[(0, k)], j[(1, k)]), (0.0, 0.0));
                        }
                    }
                    // The velocity is J q̇.
                    let v = &j * DVector::from_column_slice(&qd);
                    let v2 = model.point_velocity(&q, &qd, link, s);
                    assert!((v[0] - v2.x).abs() < 1e-13 && (v[1] - v2.y).abs() < 1e-13);
                    // J̇ q̇ against (J(q + h q̇) − J(q − h q̇)) q̇ / 2h.
                    let jp =
                        point_jacobian(&model, &mut data, &add_scaled(&q, h, &qd), link, s).clone();
                    let jm = point_jacobian(&model, &mut data, &add_scaled(&q, -h, &qd), link, s)
                        .clone();
                    let fd = (jp - jm) * DVector::from_column_slice(&qd) / (2.0 * h);
                    let a = jdot_qd(&model, &q, &qd, link, s);
                    assert!(
                        (fd[0] - a.x).abs() < 1e-7 && (fd[1] - a.y).abs() < 1e-7,
                        "{fd} vs {a}"
                    );
                }
                // The tip.
                let jt = tip_jacobian(&model, &mut data, &q).clone();
                let last = n - 1;
                let l = model.links()[last].length;
                let jl = point_jacobian(&model, &mut data, &q, last, l);
                assert_eq!(&jt, jl);
                assert_eq!(
                    model.tip_jdot_qd(&q, &qd),
                    model.point_jdot_qd(&q, &qd, last, l)
                );
                let mut pts = vec![Vec2::zeros(); n + 1];
                model.joint_positions_into(&q, &mut pts);
                assert!((pts[n] - model.tip_position(&q)).norm() < 1e-15);
                assert_eq!(joint_positions(&model, &mut data, &q), &pts[..]);
                for (i, p) in pts.iter().enumerate().take(n) {
                    assert!((model.point_on_link(&q, i, 0.0) - p).norm() < 1e-15);
                }
            }
        }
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
    fn paper_arm_and_start() {
        let model = paper_3r();
        assert_eq!(model.n_links(), 3);
        assert_eq!(model.gravity(), Vec2::zeros());
        for (l, len) in model.links().iter().zip([0.4, 0.3, 0.1]) {
            assert_eq!(*l, LinkParams::uniform_rod(len, 1.0));
        }
        let q = paper_3r_start();
        let tip = model.tip_position(&q);
        assert!((tip - Vec2::new(0.6, 0.25)).norm() < 1e-12, "tip {tip}");
        assert!((q[0] + q[1] + q[2]).abs() < 1e-15);
        assert!(q[1] < 0.0);
        let want = [1.00832, -1.30734, 0.29902];
        assert!(max_abs_diff(&q, &want) < 1e-5, "{q:?}");
    }

    #[test]
    fn scaled_model_recomputes_the_rods() {
        let model = paper_3r();
        for f in [1.1, 1.2, 1.5] {
            let s = model.scaled(f, f).unwrap();
            for (a, b) in s.links().iter().zip(model.links()) {
                let rod = LinkParams::uniform_rod(b.length * f, b.mass * f);
                assert!((a.length - rod.length).abs() < 1e-15);
                assert!((a.mass - rod.mass).abs() < 1e-15);
                assert!((a.com - rod.com).abs() < 1e-15);
                assert!((a.inertia - rod.inertia).abs() < 1e-15);
            }
        }
        assert!((model.scaled(1.1, 1.0).unwrap().links()[0].length - 0.44).abs() < 1e-15);
        assert!(matches!(
            model.scaled(0.0, 1.0),
            Err(ArmError::Scale {
                what: "length_factor",
                ..
            })
        ));
        assert!(matches!(
            model.scaled(1.0, f64::NAN),
            Err(ArmError::Scale {
                what: "mass_factor",
                ..
            })
        ));
    }

    #[test]
    fn invalid_models_are_rejected() {
        let rod = LinkParams::uniform_rod(0.3, 1.0);
        assert_eq!(
            ArmModel::new(vec![], Vec2::zeros()),
            Err(ArmError::LinkCount(0))
        );
        assert_eq!(
            ArmModel::new(vec![rod; 21], Vec2::zeros()),
            Err(ArmError::LinkCount(21))
        );
        assert!(ArmModel::new(vec![rod; 20], Vec2::zeros()).is_ok());
        let cases = [
            (LinkParams { length: 0.0, ..rod }, "length"),
            (
                LinkParams {
                    length: f64::INFINITY,
                    ..rod
                },
                "length",
            ),
            (LinkParams { mass: -1.0, ..rod }, "mass"),
            (
                LinkParams {
                    com: f64::NAN,
                    ..rod
                },
                "com",
            ),
            (
                LinkParams {
                    inertia: -0.1,
                    ..rod
                },
                "inertia",
            ),
            (
                LinkParams {
                    com: 0.0,
                    inertia: 0.0,
                    ..rod
                },
                "inertia",
            ),
        ];
        for (bad, what) in cases {
            let err = ArmModel::new(vec![rod, bad], Vec2::zeros()).unwrap_err();
            match &err {
                ArmError::Link { link: 1, param, .. } => assert_eq!(*param, what),
                e => panic!("{e:?}"),
            }
            assert!(err.to_string().contains("link 1"), "{err}");
        }
        assert!(matches!(
            ArmModel::new(vec![rod], Vec2::new(f64::NAN, 0.0)),
            Err(ArmError::Gravity(_))
        ));
        // A point mass at the joint of a link with inertia, or a rod with its com elsewhere, is fine.
        assert!(ArmModel::new(vec![LinkParams { com: 0.0, ..rod }], Vec2::zeros()).is_ok());
        assert!(ArmModel::new(
            vec![LinkParams {
                inertia: 0.0,
                ..rod
            }],
            Vec2::zeros()
        )
        .is_ok());
    }

    #[test]
    fn damped_pinv_away_from_and_at_singularities() {
        let model = paper_3r();
        let mut data = ArmData::new(&model);
        let mut p = DMatrix::zeros(3, 2);
        // Regular: J J† = I, and it equals the Moore–Penrose pseudoinverse.
        let q = paper_3r_start();
        let j = tip_jacobian(&model, &mut data, &q).clone();
        let info = damped_pinv(&j, 0.05, 1e-3, &mut p);
        assert_eq!(info.lambda_sq, 0.0);
        assert!((&j * &p - DMatrix::<f64>::identity(2, 2)).norm() < 1e-12);
        let svd = j.clone().svd(true, true);
        let mp = svd.clone().pseudo_inverse(1e-12).unwrap();
        assert!((&p - mp).norm() < 1e-10);
        assert!((info.sigma_min - svd.singular_values.min()).abs() < 1e-12);
        // Stretched arm: σ_min = 0, full damping λ_max², finite output.
        let j = tip_jacobian(&model, &mut data, &[0.3, 0.0, 0.0]).clone();
        let info = damped_pinv(&j, 0.05, 1e-2, &mut p);
        assert!(info.sigma_min < 1e-7, "{info:?}");
        assert!((info.lambda_sq - 0.0025).abs() < 1e-12);
        let jjt = &j * j.transpose() + DMatrix::<f64>::identity(2, 2) * info.lambda_sq;
        let want = j.transpose() * jjt.try_inverse().unwrap();
        assert!((&p - want).norm() < 1e-10);
        // Near-singular: the damping follows 1 − (σ/ε)².
        let j = tip_jacobian(&model, &mut data, &[0.3, 0.01, 0.0]).clone();
        let s = j.clone().svd(false, false).singular_values.min();
        let eps = 10.0 * s;
        let info = damped_pinv(&j, 0.05, eps, &mut p);
        assert!(
            (info.sigma_min - s).abs() < 1e-10 * s,
            "{} vs {s}",
            info.sigma_min
        );
        assert!((info.lambda_sq - 0.0025 * (1.0 - 0.01)).abs() < 1e-9);
        // J = 0 without damping: zero.
        let z = DMatrix::zeros(2, 3);
        let info = damped_pinv(&z, 0.0, 1e-3, &mut p);
        assert_eq!(info.sigma_min, 0.0);
        assert_eq!(p, DMatrix::zeros(3, 2));
    }

    #[test]
    fn errors_display() {
        let e = ArmError::LinkCount(0);
        assert!(e.to_string().contains("1 to 20"));
        let _: &dyn std::error::Error = &e;
    }
}
