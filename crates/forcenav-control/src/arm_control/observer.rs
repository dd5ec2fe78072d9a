//! Link contact sensed from the joint torques: a generalized-momentum observer.
//!
//! What it is for: the paper's arm senses force only at the tip (Sec. 2), so a link pressing
//! on an obstacle the tip never touched is invisible to it: the link can whip the tip into
//! an obstacle or hold the arm in a silent deadlock. A real arm also knows the torques it commands and its encoders; with its own
//! model (M̂, Ĝ — possibly wrong, Table 3) it can estimate the external joint torque by the
//! generalized-momentum observer of De Luca, Albu-Schäffer, Haddadin and Hirzinger (IROS 2006):
//!
//! r(t) = K_O (p(t) − p(0) − ∫₀ᵗ (𝒯 + Cᵀ(θ, θ̇)θ̇ − G(θ) + r) dt),  p = M(θ)θ̇,
//!
//! whose dynamics are ṙ = K_O(τ_ext − r): r is τ_ext = Σ J_cᵀ F_c low-passed with bandwidth
//! K_O. Cᵀθ̇ is obtained without the Coriolis matrix: for the Christoffel C,
//! (Cᵀθ̇)ᵢ = ½ θ̇ᵀ (∂M/∂θᵢ) θ̇ = ∂T/∂θᵢ (T the kinetic energy at fixed θ̇; the identity follows
//! from Ṁ = C + Cᵀ), and for a planar chain ∂T/∂θᵢ = Pᵢ × v(oᵢ), Pᵢ the linear momentum of
//! links i…n−1 and v(oᵢ) the velocity of joint i ([`kinetic_gradient`], O(n)).
//!
//! [`MomentumObserver`] runs the observer in discrete time at the control rate (torque held
//! over each period, as the plant sees it; the smooth terms by the trapezoid rule), removes
//! what the tip sensor explains — the tip's τ_tip = −Jᵀf (f the measured force the tip exerts)
//! passed through the same first-order lag as r, so that a fast tip impact does not leave a
//! transient — and detects a *link* contact when the remainder e = r − τ̃_tip exceeds a
//! threshold on some joint for a number of consecutive samples. The threshold is a base
//! value, plus ρ|f| (the tip's force may act anywhere on its end cap of radius ρ), plus κ|D|, D = ṗ̂ − n̂ through the same lag: the controller's model is wrong by an
//! unknown factor, and r with it in proportion to the torque the model believes moves the
//! arm ([`ObserverConfig::model_error`]). It then locates the contact
//! on the chain ([`LinkContact`]): for a point contact on link ℓ, eⱼ = (p − oⱼ) × F for
//! j ≤ ℓ and eⱼ = 0 beyond, so ℓ is the most distal joint with |eⱼ| above the threshold;
//! with the force normal to the link (a frictionless capsule), F = F_n e_ℓ^⊥ and
//! eⱼ − e_ℓ = F_n (o_ℓ − oⱼ)·e_ℓ for j < ℓ, a least-squares F_n, and s = e_ℓ / F_n the
//! distance along the link. On the base link (ℓ = 0) only e₀ = s F_n is known: s is not
//! observable from the torques and the estimate is placed at mid-link
//! ([`LinkContact::located`] = false). The obstacle point handed to the touched-point memory
//! is the contact point moved by the link's radius against F (the obstacle's surface).
//!
//! The echo of a contact that ended: once its force is gone r decays as ṙ = −K_O r, all
//! joints together, and the joint of the contact's link falls below the threshold before the
//! joints before it (their lever arms are longer). The rule above would then report a contact
//! on a link before it, at a point where nothing is, and those phantom points can later drive
//! the null space past the rate limit (`unsafe`; the fig17-arm-error-50 case is in
//! docs/paper-notes.md §2.16d, "The echo of an ended contact").
//! When a reported contact is no longer seen on its link, the residual it leaves is kept as
//! an echo decaying by (1 − K_O T) per sample and subtracted before detection
//! ([`MomentumObserver::echoes`] counts these samples); a contact that persists reappears as
//! e − echo grows, after `persistence` samples.
//!
//! Allocation-free per step: the workspaces are allocated by [`MomentumObserver::new`].
//!
//! What it is not: not a force sensor (r is a low-passed estimate, wrong by the model error
//! times the acceleration), not a collision reaction (the estimate only feeds the null space
//! through the touched points), and not a multi-contact isolator: two simultaneous link
//! contacts are seen as one on the more distal link.

// The per-joint recursions index several fixed arrays of the same joint in one loop.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector};

use crate::arm::{crba, gravity, ArmData, ArmModel, MAX_LINKS};
use crate::math::{cross, rot90, Vec2};

/// What the arm senses of its contacts (`robot.arm.sensing`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sensing {
    /// The paper's sensing: the tip force sensor only (Sec. 2).
    Tip,
    /// The tip sensor and link contacts estimated from the joint torques by the
    /// [`MomentumObserver`] with these parameters.
    TipTorque(ObserverConfig),
}

/// Parameters of the [`MomentumObserver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverConfig {
    /// Observer gain K_O (1/s): the bandwidth of r; K_O·T must be below 1 (T the control
    /// period) for the discrete observer to be a non-oscillating first-order lag.
    pub gain: f64,
    /// Base detection threshold on |eⱼ| = |rⱼ − τ̃_tip,j| (N·m), for every joint j.
    pub threshold: f64,
    /// Relative model error κ the detection tolerates (dimensionless): joint j's threshold
    /// is `threshold` + κ |Dⱼ|, D = ṗ̂ − n̂ through the observer's lag — the torque the model
    /// believes moves the arm. A model M̂ ≈ αM makes r wrong by ≈ (1 − 1/α) D, so κ = 0.75
    /// covers α up to 4 (Table 3's 50 % error on lengths and masses scales the inertias by
    /// up to 1.5³ ≈ 3.4). When the arm is held by an obstacle D is small, and the contact is
    /// found at the base threshold.
    pub model_error: f64,
    /// Consecutive samples above the threshold before a link contact is reported.
    pub persistence: u32,
    /// The links' radius ρ (m): the obstacle point lies this far from the link's axis; and
    /// the tip sensor's force may act anywhere on the tip's end cap, so every joint's
    /// threshold also grows by ρ|f| (|f| through the observer's lag).
    pub link_radius: f64,
}

/// K_O = 50/s, 0.05 N·m over 10 samples, κ = 0.75, links of 1 cm radius: the values for the
/// paper's arm (threshold above the residual of a 50 % model error, see
/// `crates/forcenav-sim/tests/integration/arm_observer.rs`), and the defaults of a scenario's
/// `robot.arm.observer_*` keys.
impl Default for ObserverConfig {
    fn default() -> Self {
        ObserverConfig {
            gain: 50.0,
            threshold: 0.05,
            model_error: 0.75,
            persistence: 10,
            link_radius: 0.01,
        }
    }
}

impl ObserverConfig {
    /// The defaults ([`ObserverConfig::default`]).
    pub fn example() -> Self {
        ObserverConfig::default()
    }
}

/// A link contact located by the [`MomentumObserver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkContact {
    /// The link (0-based).
    pub link: usize,
    /// Distance from the link's joint along it (m), in [0, l].
    pub s: f64,
    /// Whether `s` was estimated (false on the base link, where it is not observable from
    /// the torques, when the least squares are ill-conditioned — the link nearly
    /// perpendicular to the chord of the links before it — or when the estimate falls off the
    /// link: `s` is then mid-link, the force's side still right).
    pub located: bool,
    /// The contact point on the link's axis (m), from the controller's kinematics.
    pub point: Vec2,
    /// The estimated force the obstacle exerts on the link (N), normal to it.
    pub force: Vec2,
    /// The estimated obstacle point: `point` moved by the link radius against `force`.
    pub obstacle_point: Vec2,
}

/// ∂T/∂θ at fixed θ̇ (T the kinetic energy of `model`), which equals C(θ, θ̇)ᵀθ̇ for the
/// Christoffel C: (∂T/∂θ)ᵢ = Pᵢ × v(oᵢ), Pᵢ = Σ_{k ≥ i} m_k v(c_k) (module doc). Writes the
/// n entries into `out[..n]`. O(n), allocates nothing.
pub fn kinetic_gradient(model: &ArmModel, q: &[f64], qd: &[f64], out: &mut [f64]) {
    let n = model.n_links();
    assert_eq!(qd.len(), n, "qd must have one entry per joint");
    let mut v_o = [Vec2::zeros(); MAX_LINKS];
    let mut v_c = [Vec2::zeros(); MAX_LINKS];
    let mut v = Vec2::zeros();
    let mut w = 0.0;
    for f in model.frames(q) {
        let i = f.index;
        w += qd[i];
        let en = rot90(f.dir);
        v_o[i] = v;
        v_c[i] = v + (w * f.link.com) * en;
        v += (w * f.link.length) * en;
    }
    let mut p = Vec2::zeros();
    let links = model.links();
    for i in (0..n).rev() {
        p += links[i].mass * v_c[i];
        out[i] = cross(p, v_o[i]);
    }
}

/// The observer `sensing` asks for (None for [`Sensing::Tip`]), for an arm with these models
/// sampled every `period` seconds (see [`MomentumObserver::new`]).
pub fn build(
    kinematics: &ArmModel,
    dynamics: &ArmModel,
    sensing: Sensing,
    period: f64,
) -> Option<MomentumObserver> {
    match sensing {
        Sensing::Tip => None,
        Sensing::TipTorque(cfg) => Some(MomentumObserver::new(
            kinematics.clone(),
            dynamics.clone(),
            cfg,
            period,
        )),
    }
}

/// The generalized-momentum observer of the module doc, with link-contact detection and
/// location. One [`MomentumObserver::update`] per control sample, then
/// [`MomentumObserver::applied`] with the torque commanded for the coming period.
///
/// ```
/// use forcenav_control::arm::paper_3r;
/// use forcenav_control::arm_control::observer::{MomentumObserver, ObserverConfig};
/// use forcenav_control::math::vec2;
/// let mut o = MomentumObserver::new(paper_3r(), paper_3r(), ObserverConfig::example(), 1e-3);
/// // At rest with no torque: nothing external, nothing detected.
/// for _ in 0..100 {
///     assert!(o.update(&[0.3, 0.2, 0.1], &[0.0; 3], vec2(0.0, 0.0)).is_none());
///     o.applied(&[0.0; 3]);
/// }
/// assert!(o.residual().iter().all(|r| r.abs() < 1e-12));
/// ```
#[derive(Clone, Debug)]
pub struct MomentumObserver {
    kin: ArmModel,
    dynm: ArmModel,
    cfg: ObserverConfig,
    period: f64,
    n: usize,
    data: ArmData,
    jac: DMatrix<f64>,
    started: bool,
    p0: [f64; MAX_LINKS],
    sigma: [f64; MAX_LINKS],
    r: [f64; MAX_LINKS],
    /// τ_tip passed through the observer's lag.
    tip_lag: [f64; MAX_LINKS],
    /// D = ṗ̂ − n̂ passed through the observer's lag (the dynamic threshold's torque).
    dyn_lag: [f64; MAX_LINKS],
    /// p̂ at the previous sample.
    p_prev: [f64; MAX_LINKS],
    /// |f| through the observer's lag, and its previous sample.
    f_lag: f64,
    f_prev: f64,
    /// ∂T/∂θ − G at the previous sample.
    smooth_prev: [f64; MAX_LINKS],
    /// τ_tip = −Jᵀf at the previous sample.
    tip_prev: [f64; MAX_LINKS],
    /// The torque applied since the previous sample.
    tau_prev: [f64; MAX_LINKS],
    above: u32,
    last: Option<LinkContact>,
    detections: u64,
    mv: DVector<f64>,
    /// The echo of contacts that ended: the residual they left, decaying at the observer's
    /// rate (1 − K_O T per sample), subtracted before detection.
    echo: [f64; MAX_LINKS],
    /// e − echo at the previous sample.
    e_prev: [f64; MAX_LINKS],
    /// The link reported at the previous sample, if any.
    reported: Option<usize>,
    /// Candidate detections discarded as the echo of a more distal contact.
    echoes: u64,
}

impl MomentumObserver {
    /// An observer for an arm whose controller uses `kinematics` (J, joint positions) and
    /// `dynamics` (M̂, Ĝ), sampled every `period` seconds.
    ///
    /// # Panics
    /// If the models have different numbers of links, `period` or the gain is not positive
    /// and finite, K_O·T ≥ 1, or the threshold or link radius is negative or not finite.
    pub fn new(kinematics: ArmModel, dynamics: ArmModel, cfg: ObserverConfig, period: f64) -> Self {
        let n = kinematics.n_links();
        assert_eq!(dynamics.n_links(), n, "models of different arms");
        assert!(period.is_finite() && period > 0.0, "period = {period}");
        assert!(
            cfg.gain.is_finite() && cfg.gain > 0.0 && cfg.gain * period < 1.0,
            "observer gain {} with period {period}: K_O must be positive with K_O·T < 1",
            cfg.gain
        );
        for (name, v) in [
            ("threshold", cfg.threshold),
            ("model_error", cfg.model_error),
            ("link_radius", cfg.link_radius),
        ] {
            assert!(v.is_finite() && v >= 0.0, "observer {name} = {v}");
        }
        MomentumObserver {
            data: ArmData::new(&dynamics),
            jac: DMatrix::zeros(2, n),
            kin: kinematics,
            dynm: dynamics,
            cfg,
            period,
            n,
            started: false,
            p0: [0.0; MAX_LINKS],
            sigma: [0.0; MAX_LINKS],
            r: [0.0; MAX_LINKS],
            tip_lag: [0.0; MAX_LINKS],
            dyn_lag: [0.0; MAX_LINKS],
            p_prev: [0.0; MAX_LINKS],
            f_lag: 0.0,
            f_prev: 0.0,
            smooth_prev: [0.0; MAX_LINKS],
            tip_prev: [0.0; MAX_LINKS],
            tau_prev: [0.0; MAX_LINKS],
            above: 0,
            last: None,
            detections: 0,
            mv: DVector::zeros(n),
            echo: [0.0; MAX_LINKS],
            e_prev: [0.0; MAX_LINKS],
            reported: None,
            echoes: 0,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &ObserverConfig {
        &self.cfg
    }

    /// The observer's estimate r of the external joint torque (N·m), one per joint.
    pub fn residual(&self) -> &[f64] {
        &self.r[..self.n]
    }

    /// e = r − τ̃_tip: what the tip sensor does not explain (N·m), one per joint.
    pub fn link_residual(&self, out: &mut [f64]) {
        for j in 0..self.n {
            out[j] = self.r[j] - self.tip_lag[j];
        }
    }

    /// The link contact of the last update, if one was reported.
    pub fn last_contact(&self) -> Option<&LinkContact> {
        self.last.as_ref()
    }

    /// The number of samples at which a link contact was reported since the start.
    pub fn detections(&self) -> u64 {
        self.detections
    }

    /// The number of samples at which a reported contact ended or moved to a more proximal
    /// link and the residual left was taken as its echo (module doc) rather than as a new
    /// contact.
    pub fn echoes(&self) -> u64 {
        self.echoes
    }

    /// Records the torque 𝒯 (N·m) commanded for the period that starts now (held until the
    /// next [`MomentumObserver::update`]).
    pub fn applied(&mut self, tau: &[f64]) {
        self.tau_prev[..self.n].copy_from_slice(&tau[..self.n]);
    }

    /// Forgets everything: the next update restarts the observer (r = 0, p(0) the momentum
    /// then).
    pub fn reset(&mut self) {
        self.started = false;
        self.above = 0;
        self.last = None;
        self.detections = 0;
        self.echo = [0.0; MAX_LINKS];
        self.e_prev = [0.0; MAX_LINKS];
        self.reported = None;
        self.echoes = 0;
        self.r = [0.0; MAX_LINKS];
        self.tip_lag = [0.0; MAX_LINKS];
        self.dyn_lag = [0.0; MAX_LINKS];
        self.f_lag = 0.0;
        self.tau_prev = [0.0; MAX_LINKS];
    }

    /// One sample: the encoders θ, θ̇ and the tip sensor's f (the force the tip exerts on the
    /// obstacle, N) at t_k; the torque applied over [t_{k−1}, t_k) is the last
    /// [`MomentumObserver::applied`]. Returns the link contact when one is detected at this
    /// sample (|eⱼ| above the threshold for `persistence` consecutive samples). Allocates
    /// nothing.
    pub fn update(&mut self, q: &[f64], qd: &[f64], f: Vec2) -> Option<LinkContact> {
        let n = self.n;
        // p = M̂ θ̇.
        crba(&self.dynm, &mut self.data, q);
        for i in 0..n {
            self.mv[i] = qd[i];
        }
        let mut p = [0.0; MAX_LINKS];
        {
            let m = self.data.mass_matrix();
            for i in 0..n {
                p[i] = (0..n).map(|j| m[(i, j)] * self.mv[j]).sum();
            }
        }
        // ∂T̂/∂θ − Ĝ.
        let mut smooth = [0.0; MAX_LINKS];
        kinetic_gradient(&self.dynm, q, qd, &mut smooth[..n]);
        let g = gravity(&self.dynm, &mut self.data, q);
        for i in 0..n {
            smooth[i] -= g[i];
        }
        // τ_tip = −Jᵀf (f is what the tip exerts; the obstacle pushes back with −f).
        self.kin.tip_jacobian_into(q, &mut self.jac);
        let mut tip = [0.0; MAX_LINKS];
        for i in 0..n {
            tip[i] = -(self.jac[(0, i)] * f.x + self.jac[(1, i)] * f.y);
        }
        let (k_o, t) = (self.cfg.gain, self.period);
        if !self.started {
            self.started = true;
            self.p0[..n].copy_from_slice(&p[..n]);
            self.sigma = [0.0; MAX_LINKS];
            self.r = [0.0; MAX_LINKS];
            self.tip_lag = [0.0; MAX_LINKS];
            self.dyn_lag = [0.0; MAX_LINKS];
            self.f_lag = 0.0;
        } else {
            self.f_lag = (1.0 - k_o * t) * self.f_lag + k_o * t * 0.5 * (self.f_prev + f.norm());
            for i in 0..n {
                self.sigma[i] +=
                    t * (self.tau_prev[i] + 0.5 * (self.smooth_prev[i] + smooth[i]) + self.r[i]);
                self.r[i] = k_o * (p[i] - self.p0[i] - self.sigma[i]);
                self.tip_lag[i] =
                    (1.0 - k_o * t) * self.tip_lag[i] + k_o * t * 0.5 * (self.tip_prev[i] + tip[i]);
                let moved = p[i] - self.p_prev[i] - t * 0.5 * (self.smooth_prev[i] + smooth[i]);
                self.dyn_lag[i] = (1.0 - k_o * t) * self.dyn_lag[i] + k_o * moved;
            }
        }
        self.p_prev = p;
        self.f_prev = f.norm();
        self.smooth_prev = smooth;
        self.tip_prev = tip;

        // e = r − τ̃_tip − echo: the echo of a contact that ended decays as r does once its
        // force is gone (ṙ = −K_O r).
        let decay = 1.0 - k_o * t;
        let mut e = [0.0; MAX_LINKS];
        for i in 0..n {
            self.echo[i] *= decay;
            e[i] = self.r[i] - self.tip_lag[i] - self.echo[i];
        }
        let (kappa, rho) = (self.cfg.model_error, self.cfg.link_radius);
        let th = self.cfg.threshold + rho * self.f_lag;
        let above =
            |e: &[f64; MAX_LINKS], j: usize| e[j].abs() > th + kappa * self.dyn_lag[j].abs();
        let mut distal = (0..n).rev().find(|&j| above(&e, j));
        // A contact reported at the previous sample that is no longer seen on its link (gone,
        // or only the joints before it still above the threshold): what remains of e is its
        // echo — the joints' residuals decaying together at the observer's rate, which the
        // "most distal joint above threshold" rule would otherwise report as a contact on a
        // link before it, at a point where nothing is.
        if let Some(lp) = self.reported {
            if distal.is_none_or(|l| l < lp) {
                for i in 0..n {
                    self.echo[i] += self.e_prev[i] * decay;
                    e[i] = self.r[i] - self.tip_lag[i] - self.echo[i];
                }
                self.echoes += 1;
                self.above = 0;
                distal = (0..n).rev().find(|&j| above(&e, j));
            }
        }
        self.e_prev = e;
        self.last = None;
        self.reported = None;
        let Some(link) = distal else {
            self.above = 0;
            return None;
        };
        self.above = self.above.saturating_add(1);
        if self.above < self.cfg.persistence.max(1) {
            return None;
        }
        let c = self.locate(q, &e, link);
        self.detections += 1;
        self.reported = Some(link);
        self.last = Some(c);
        Some(c)
    }

    /// The contact that explains the last residual e (tip explained, echoes removed) on the
    /// most distal link whose joint exceeds the base threshold alone — without the model-error
    /// allowance κ|D| of [`MomentumObserver::update`]. For a controller that knows its arm is
    /// held (commanded to move, not moving), where D, the torque the model believes moves the
    /// arm, is near zero but a torque below the usual threshold still pushes on a contact.
    /// None when no joint exceeds it.
    pub fn locate_held(&mut self, q: &[f64]) -> Option<LinkContact> {
        let e = self.e_prev;
        let th = self.cfg.threshold + self.cfg.link_radius * self.f_lag;
        let link = (0..self.n).rev().find(|&j| e[j].abs() > th)?;
        let c = self.locate(q, &e, link);
        self.last = Some(c);
        Some(c)
    }

    /// The contact on `link` that explains `e` best with a force normal to the link.
    fn locate(&mut self, q: &[f64], e: &[f64; MAX_LINKS], link: usize) -> LinkContact {
        let mut o = [Vec2::zeros(); MAX_LINKS + 1];
        self.kin.joint_positions_into(q, &mut o[..self.n + 1]);
        let len = self.kin.links()[link].length;
        let dir = (o[link + 1] - o[link]) / len;
        // eⱼ − e_ℓ = F_n aⱼ, aⱼ = (o_ℓ − oⱼ)·e_ℓ, j < ℓ.
        let (mut num, mut den) = (0.0, 0.0);
        for j in 0..link {
            let a = (o[link] - o[j]).dot(&dir);
            num += a * (e[j] - e[link]);
            den += a * a;
        }
        let el = e[link];
        let mut located = false;
        let mut s = 0.5 * len;
        let mut f_n = 0.0;
        // Conditioning: |a| ≥ 0.15 l_ℓ (for two links, the link within ~80° of the chord
        // of the links before it); and the estimate must lie on the link (10 % slack).
        if den.sqrt() >= 0.15 * len {
            f_n = num / den;
            let s_raw = el / f_n;
            if f_n != 0.0 && (-0.1 * len..=1.1 * len).contains(&s_raw) {
                s = s_raw.clamp(0.0, len);
                located = true;
            }
        }
        if !located {
            // e_ℓ = s F_n with s unknown: F_n from mid-link.
            f_n = el / s;
        }
        let normal = rot90(dir);
        let force = f_n * normal;
        let point = o[link] + s * dir;
        let side = if f_n >= 0.0 { 1.0 } else { -1.0 };
        LinkContact {
            link,
            s,
            located,
            point,
            force,
            obstacle_point: point - (side * self.cfg.link_radius) * normal,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{forward_dynamics, paper_3r};

    #[test]
    fn kinetic_gradient_is_the_derivative_of_the_kinetic_energy_and_c_transpose_qd() {
        let model = paper_3r().scaled(1.3, 0.7).unwrap();
        let mut data = ArmData::new(&model);
        let mut seed = 7u64;
        let mut u = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 2.0
        };
        for _ in 0..50 {
            let q = [u(), u(), u()];
            let qd = [u(), u(), u()];
            let mut g = [0.0; 3];
            kinetic_gradient(&model, &q, &qd, &mut g);
            for i in 0..3 {
                let h = 1e-6;
                let (mut a, mut b) = (q, q);
                a[i] += h;
                b[i] -= h;
                let fd =
                    (model.kinetic_energy(&a, &qd) - model.kinetic_energy(&b, &qd)) / (2.0 * h);
                assert!((fd - g[i]).abs() < 1e-7, "∂T/∂θ{i}: {} vs {fd}", g[i]);
            }
            // Cᵀθ̇ = Ṁθ̇ − Cθ̇ with Ṁ by central differences along θ̇.
            let h = 1e-6;
            let qp: Vec<f64> = (0..3).map(|i| q[i] + h * qd[i]).collect();
            let qm: Vec<f64> = (0..3).map(|i| q[i] - h * qd[i]).collect();
            let mp = crba(&model, &mut data, &qp).clone();
            let mm = crba(&model, &mut data, &qm).clone();
            let v = DVector::from_column_slice(&qd);
            let mdot_qd = (mp - mm) * &v / (2.0 * h);
            let cqd = crate::arm::coriolis_centrifugal(&model, &mut data, &q, &qd).clone();
            for i in 0..3 {
                let want = mdot_qd[i] - cqd[i];
                assert!((want - g[i]).abs() < 1e-6, "Cᵀθ̇ {i}: {} vs {want}", g[i]);
            }
        }
    }

    /// RK4 over `dt` of the arm with torque `tau` and an external force of `f_n` (N) along
    /// the normal e^⊥ of `link` at `s`, applied as (p − oⱼ) × F.
    #[allow(clippy::too_many_arguments)]
    fn step(
        model: &ArmModel,
        data: &mut ArmData,
        q: &mut [f64; 3],
        qd: &mut [f64; 3],
        tau: &[f64; 3],
        ext: Option<(usize, f64, f64)>,
        dt: f64,
    ) {
        let mut acc = |q: &[f64; 3], qd: &[f64; 3]| -> [f64; 3] {
            let mut t = *tau;
            if let Some((link, s, f_n)) = ext {
                let mut o = [Vec2::zeros(); 4];
                model.joint_positions_into(q, &mut o);
                let dir = (o[link + 1] - o[link]).normalize();
                let p = o[link] + s * dir;
                let f = f_n * rot90(dir);
                for j in 0..=link {
                    t[j] += cross(p - o[j], f);
                }
            }
            let a = forward_dynamics(model, data, q, qd, &t);
            [a[0], a[1], a[2]]
        };
        let add = |x: &[f64; 3], k: f64, y: &[f64; 3]| {
            [x[0] + k * y[0], x[1] + k * y[1], x[2] + k * y[2]]
        };
        let a1 = acc(q, qd);
        let v1 = *qd;
        let (q2, v2) = (add(q, dt / 2.0, &v1), add(qd, dt / 2.0, &a1));
        let a2 = acc(&q2, &v2);
        let (q3, v3) = (add(q, dt / 2.0, &v2), add(qd, dt / 2.0, &a2));
        let a3 = acc(&q3, &v3);
        let (q4, v4) = (add(q, dt, &v3), add(qd, dt, &a3));
        let a4 = acc(&q4, &v4);
        for i in 0..3 {
            q[i] += dt / 6.0 * (v1[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            qd[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }

    /// The example configuration with κ = 0: the exact model needs no tolerance (with κ =
    /// 0.75 the swinging arm's dynamic torque on joint 1 raises its threshold above e₁ at
    /// times, and the contact is then reported on link 0).
    fn exact_cfg() -> ObserverConfig {
        ObserverConfig {
            model_error: 0.0,
            ..ObserverConfig::example()
        }
    }

    struct Swing {
        obs: MomentumObserver,
        /// max |e| before the force (N·m).
        max_free: f64,
        /// Time from the force's onset to the first report (s); NaN if none.
        delay: f64,
        /// Largest |s − ŝ| over the reports on the right link (m).
        max_s_err: f64,
    }

    /// The arm swinging under sinusoidal torques for 2 s (1 kHz, 10 RK4 substeps), with the
    /// observer on `dynamics` and a normal force on (link, s) from `t_on` on.
    fn swing(dynamics: ArmModel, ext: Option<(usize, f64, f64)>, t_on: f64) -> Swing {
        let model = paper_3r();
        let mut data = ArmData::new(&model);
        let mut obs = MomentumObserver::new(model.clone(), dynamics, exact_cfg(), 1e-3);
        let (mut q, mut qd) = ([0.4, 0.6, -0.5], [0.0; 3]);
        let mut out = Swing {
            obs: obs.clone(),
            max_free: 0.0,
            delay: f64::NAN,
            max_s_err: 0.0,
        };
        let mut e = [0.0; 3];
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            let det = obs.update(&q, &qd, Vec2::zeros());
            obs.link_residual(&mut e);
            if t < t_on {
                out.max_free = e.iter().fold(out.max_free, |m, x| m.max(x.abs()));
            } else if let (Some(c), Some((link, s, _))) = (det, ext) {
                if out.delay.is_nan() {
                    out.delay = t - t_on;
                }
                assert_eq!(c.link, link, "{c:?}");
                out.max_s_err = out.max_s_err.max((c.s - s).abs());
            }
            let tau = [
                0.3 * (3.0 * t).sin(),
                0.2 * (5.0 * t).cos() - 0.2 * qd[1],
                0.05 * (7.0 * t).sin() - 0.05 * qd[2],
            ];
            obs.applied(&tau);
            let f = if t >= t_on { ext } else { None };
            for _ in 0..10 {
                step(&model, &mut data, &mut q, &mut qd, &tau, f, 1e-4);
            }
        }
        out.obs = obs;
        out
    }

    #[test]
    fn exact_model_free_motion_leaves_no_residual_and_a_link_force_is_found_and_located() {
        // Free motion with the exact model: the residual is the discretisation error only
        // (torque held, smooth terms by the trapezoid rule: O(T²) per step).
        let free = swing(paper_3r(), None, f64::INFINITY);
        println!(
            "free motion, exact model: max |e| = {:.3e} N·m",
            free.max_free
        );
        assert!(free.max_free < 1e-3, "{}", free.max_free);
        assert_eq!(free.obs.detections(), 0);

        // 2 N normal to link 2 (index 1) at s = 0.2 m from t = 0.5 s: e₁ = 0.4 N·m and e₀
        // larger, so the lag of K_O = 50/s (5 % per sample) crosses 0.05 N·m within 3
        // samples, and 10 samples of persistence follow: 10–13 ms.
        let on = swing(paper_3r(), Some((1, 0.2, -2.0)), 0.5);
        let c = *on.obs.last_contact().expect("still in contact at the end");
        println!(
            "2 N on link 2 at 0.2 m: delay {:.1} ms, max |s − ŝ| {:.2e} m, last {c:?}",
            on.delay * 1e3,
            on.max_s_err
        );
        assert!(on.delay > 0.009 && on.delay < 0.016, "delay {}", on.delay);
        assert!(c.located && c.link == 1);
        // e₀ and e₁ rise through the same lag, so their ratio — hence ŝ — is right from the
        // first report, up to the lag of a τ_ext that changes as the arm swings (θ̇ ≈ 1
        // rad/s, K_O = 50/s), a few mm: bounded by 5 mm, half a link radius.
        assert!(on.max_s_err < 5e-3, "{}", on.max_s_err);
        assert!((c.force.norm() - 2.0).abs() < 0.02, "{:?}", c.force);
        // The obstacle lies against the force: the force on the link is −2 N along e^⊥, so
        // the obstacle point is 1 cm on the +e^⊥ side of the axis.
        assert!(((c.obstacle_point - c.point).norm() - 0.01).abs() < 1e-12);
        assert!((c.obstacle_point - c.point).dot(&c.force) < 0.0);

        // On the base link s is not observable: reported mid-link, not located.
        let base = swing(paper_3r(), Some((0, 0.3, 2.0)), 0.5);
        let c = *base.obs.last_contact().unwrap();
        assert_eq!((c.link, c.located, c.s), (0, false, 0.2));
    }
}
