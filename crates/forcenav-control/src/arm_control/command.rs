//! The stages of [`ArmRobot`]'s control sample ([`Robot::command`](crate::robot::Robot)),
//! in the order they run: the tip's Jacobian and velocity, ẋ_d of (12), the sensed contacts,
//! J† and the null-space projector of (13), h of (14), a detour, θ̇_d of (13) and its limits,
//! θ̈_d of (15), the torques of (16), and what the sample reports.
//!
//! What it is not: the robot's construction and accessors (the parent module), the touched
//! points' storage ([`super::touch_memory`]), the observer ([`super::observer`]) or the
//! detour's logic ([`super::detour`]); this only sequences them.

use super::detour::{DetourCommand, DetourContext, DetourPhase};
use super::{
    null_space, observer, AntiWindup, ArmRobot, ArmStepInfo, NullSpaceGradient, Torques,
    TouchMemory,
};
use crate::arm::{damped_pinv, rnea, ArmModel, MAX_LINKS};
use crate::math::Vec2;
use crate::supervisor::{Mode, StepInfo};
use nalgebra::{DMatrix, DVector};

/// What the observer reported at a sample (`Sensing::TipTorque`).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct LinkReport {
    /// The reported link-contact force's magnitude (N; 0 for none, else at least the smallest
    /// positive f64, so that a report is never mistaken for none).
    pub force: f64,
    /// The report stored a new obstacle point.
    pub new_contact: bool,
}

/// The null-space term of a sample: β, the gain applied to K_o and ‖h‖.
#[derive(Clone, Copy, Debug)]
pub(super) struct NullSpaceSample {
    pub beta: f64,
    pub gain: f64,
    pub h_norm: f64,
}

impl ArmRobot {
    /// The tip Jacobian J (into `self.jac`) and the measured tip velocity J θ̇.
    pub(super) fn tip_velocity(&mut self, q: &[f64], qd: &[f64]) -> Vec2 {
        self.kin.tip_jacobian_into(q, &mut self.jac);
        let mut v = Vec2::zeros();
        for (k, w) in qd.iter().enumerate() {
            v.x += self.jac[(0, k)] * w;
            v.y += self.jac[(1, k)] * w;
        }
        v
    }

    /// (12): ẋ_d restarts from the measured ẋ `v` at the first sample and at every switch
    /// (bumpless transfer); the value at t_k is used at t_k, then integrated forward:
    /// ẋ_d(t_{k+1}) = ẋ_d(t_k) + u_s(t_k)·T, kept within `xd_error_limit` of ẋ. Returns
    /// (ẋ_d(t_k), ẍ_d = u_s).
    pub(super) fn reference_velocity(&mut self, v: Vec2, info: &StepInfo) -> (Vec2, Vec2) {
        let cfg = &self.cfg;
        if !self.started || info.transition.is_some() {
            self.xd_dot = v;
            self.started = true;
        }
        let xd = self.xd_dot;
        let xdd = info.u_s;
        self.xd_dot += xdd * cfg.period;
        let e = self.xd_dot - v;
        let en = e.norm();
        let bounded = match cfg.anti_windup {
            AntiWindup::Symmetric => true,
            AntiWindup::LeadOnly => self.xd_dot.norm() > v.norm(),
        };
        if bounded && en > cfg.xd_error_limit {
            self.xd_dot = v + e * (cfg.xd_error_limit / en);
        }
        (xd, xdd)
    }

    /// The sensed contacts: the tip becomes a touched point while a force above f_on is sensed
    /// in contact mode; link contacts estimated from the joint torques (`Sensing::TipTorque`)
    /// go to the detour's memory (with a detour) or the touched points, and to the link guard.
    pub(super) fn sense_contacts(
        &mut self,
        t: f64,
        (q, qd): (&[f64], &[f64]),
        f: Vec2,
        fnorm: f64,
        info: &StepInfo,
    ) -> LinkReport {
        if info.mode == Mode::Contact && fnorm > self.cfg.f_on && fnorm > 0.0 {
            let tip = self.kin.tip_position(q);
            self.touch.insert(tip);
        }
        let mut report = LinkReport::default();
        if let Some(c) = self.observer.as_mut().and_then(|o| o.update(q, qd, f)) {
            report.force = c.force.norm().max(f64::MIN_POSITIVE);
            report.new_contact = if self.detour.is_some() {
                store_link_contact(&self.kin, q, &c, &mut self.link_touch)
            } else {
                self.touch.insert(c.obstacle_point)
            };
            self.link_guard.report(&c, t);
        }
        report
    }

    /// The damped pseudoinverse J† of (13) into `self.pinv`, and N = I − J†J into
    /// `self.nproj` (for the bounded form's L̂ and the link guard); σ_min(J).
    pub(super) fn pseudoinverse(&mut self) -> f64 {
        let n = self.n;
        let pinfo = damped_pinv(
            &self.jac,
            self.cfg.pinv_lambda,
            self.cfg.pinv_eps,
            &mut self.pinv,
        );
        for i in 0..n {
            for k in 0..n {
                let pj =
                    self.pinv[(i, 0)] * self.jac[(0, k)] + self.pinv[(i, 1)] * self.jac[(1, k)];
                self.nproj[(i, k)] = f64::from(u8::from(i == k)) - pj;
            }
        }
        pinfo.sigma_min
    }

    /// (14): h = K_o ∂β/∂θ, kept in `self.dbeta` (scaled in place). Bounded form: K_o scaled
    /// so that K_o·s·L̂·T ≤ c (paper-notes §2.16c).
    pub(super) fn null_space_term(&mut self, q: &[f64]) -> NullSpaceSample {
        let beta = self.beta_gradient(q);
        let gain = match self.cfg.null_space {
            NullSpaceGradient::Bounded => {
                null_space::curvature_gain(self.cfg.k_o, self.cfg.period, self.curvature)
            }
            _ => 1.0,
        };
        let k_o = self.cfg.k_o * gain;
        self.dbeta.iter_mut().for_each(|g| *g *= k_o);
        NullSpaceSample {
            beta,
            gain,
            h_norm: self.dbeta.norm(),
        }
    }

    /// A joint-space detour (after a deadlock) replaces (13) while it is followed: its θ̇_d,
    /// or J† ẋ of a retreat (no null-space motion), into `self.qd_des`. Acts on what the
    /// detour asks: ẋ_d restarts; a detour given up because the arm is held lets the torques
    /// locate what holds it, and the detour replans round it. Whether θ̇_d is the detour's.
    pub(super) fn detour_rates(
        &mut self,
        t: f64,
        q: &[f64],
        info: &StepInfo,
        fnorm: f64,
        link: LinkReport,
    ) -> bool {
        let n = self.n;
        let Some(d) = self.detour.as_mut() else {
            return false;
        };
        let context = DetourContext {
            t,
            q,
            tip: self.kin.tip_position(q),
            phi: info.phi,
            contact: info.mode == Mode::Contact,
            eta: info.eta,
            force: fnorm,
            link_force: link.force,
            new_contact: link.new_contact,
            kin: &self.kin,
            touched: &self.touch,
            links: self.link_touch.points(),
            known: &self.cfg.known,
        };
        let step = d.update(&context);
        match step.command {
            DetourCommand::Paper => {}
            DetourCommand::Joints(w) => self.qd_des.as_mut_slice().copy_from_slice(&w[..n]),
            DetourCommand::Tip(tip_v) => {
                for k in 0..n {
                    self.qd_des[k] = self.pinv[(k, 0)] * tip_v.x + self.pinv[(k, 1)] * tip_v.y;
                }
            }
        }
        if step.restart {
            self.started = false;
        }
        if step.held {
            if let Some(c) = self.observer.as_mut().and_then(|o| o.locate_held(q)) {
                store_link_contact(&self.kin, q, &c, &mut self.link_touch);
                d.request_replan();
            }
        }
        step.command != DetourCommand::Paper
    }

    /// θ̇_d of (13) (unless a detour gave it), kept off the observer's last link contact
    /// (without detours, whose search takes the observer's contacts instead) and within the
    /// drives' rate limit, scaled as a whole. Returns the rate limit's scale (1: none).
    pub(super) fn joint_rates(&mut self, t: f64, xd: Vec2, detoured: bool) -> f64 {
        if !detoured {
            resolve(&self.jac, &self.pinv, xd, &self.dbeta, &mut self.qd_des);
        }
        if self.observer.is_some() && self.detour.is_none() {
            self.link_guard
                .enforce(t, &self.joints, &self.nproj, &mut self.qd_des);
        }
        let mut rate_scale = 1.0f64;
        for (w, l) in self.qd_des.iter().zip(&self.cfg.rate_command_limit) {
            if w.abs() > *l {
                rate_scale = rate_scale.min(l / w.abs());
            }
        }
        if rate_scale < 1.0 {
            self.qd_des.iter_mut().for_each(|w| *w *= rate_scale);
        }
        rate_scale
    }

    /// (15): θ̈_d = J†(ẍ_d − J̇θ̇_d) into `self.qdd_des`, J̇θ̇_d the tip's J̇ evaluated with
    /// velocity θ̇_d. A detour's θ̇_d is piecewise constant between waypoints: θ̈_d = 0.
    pub(super) fn joint_acceleration(&mut self, q: &[f64], xdd: Vec2, detoured: bool) {
        if detoured {
            self.qdd_des.fill(0.0);
            return;
        }
        let jdot = self.kin.tip_jdot_qd(q, self.qd_des.as_slice());
        let r = xdd - jdot;
        for k in 0..self.n {
            self.qdd_des[k] = self.pinv[(k, 0)] * r.x + self.pinv[(k, 1)] * r.y;
        }
    }

    /// (16): 𝒯 = M(θ̈_d + K_vj(θ̇_d − θ̇)) + Cθ̇ + G + Jᵀf_c, the first three by RNEA of the
    /// dynamics model (= M a + C(θ, θ̇)θ̇ + G in one O(n) pass); f_c is f, or f scaled to
    /// `force_compensation_limit` beyond it. Returns the torques and f_c.
    pub(super) fn torques(
        &mut self,
        (q, qd): (&[f64], &[f64]),
        f: Vec2,
        fnorm: f64,
    ) -> (Torques, Vec2) {
        let n = self.n;
        let k_vj = self.cfg.k_vj;
        for (k, w) in qd.iter().enumerate() {
            self.acc[k] = self.qdd_des[k] + k_vj * (self.qd_des[k] - w);
        }
        let tau_v = rnea(&self.dynm, &mut self.data, q, qd, self.acc.as_slice());
        let mut out = Torques {
            n,
            tau: [0.0; MAX_LINKS],
        };
        let f_c = if fnorm > self.cfg.force_compensation_limit {
            f * (self.cfg.force_compensation_limit / fnorm)
        } else {
            f
        };
        for k in 0..n {
            out.tau[k] = tau_v[k] + self.jac[(0, k)] * f_c.x + self.jac[(1, k)] * f_c.y;
        }
        (out, f_c)
    }

    /// u = Λ̂ u_s + f with Λ̂ = (J M̂⁻¹ Jᵀ)⁻¹ (N), J in `self.jac`; M̂ by CRBA of the dynamics
    /// model, M̂⁻¹Jᵀ by an in-place Cholesky solve (no allocation). NaN when M̂ or J M̂⁻¹ Jᵀ
    /// is singular.
    // A Cholesky solve reads best with its indices.
    #[allow(clippy::needless_range_loop)]
    pub(super) fn task_force(&mut self, q: &[f64], u_s: Vec2, f: Vec2) -> Vec2 {
        let n = self.n;
        let m = crate::arm::crba(&self.dynm, &mut self.data, q);
        let nan = Vec2::new(f64::NAN, f64::NAN);
        // M̂ X = Jᵀ by Cholesky, the factor L in a stack array (n ≤ MAX_LINKS, O(n³)).
        let mut l = [[0.0f64; MAX_LINKS]; MAX_LINKS];
        for i in 0..n {
            for j in 0..=i {
                let mut sum = m[(i, j)];
                for k in 0..j {
                    sum -= l[i][k] * l[j][k];
                }
                if i == j {
                    if sum <= 0.0 {
                        return nan;
                    }
                    l[i][i] = sum.sqrt();
                } else {
                    l[i][j] = sum / l[j][j];
                }
            }
        }
        for c in 0..2 {
            // Forward: L y = Jᵀ[:, c]; backward: Lᵀ x = y.
            for i in 0..n {
                let mut sum = self.jac[(c, i)];
                for k in 0..i {
                    sum -= l[i][k] * self.minv_jt[(k, c)];
                }
                self.minv_jt[(i, c)] = sum / l[i][i];
            }
            for i in (0..n).rev() {
                let mut sum = self.minv_jt[(i, c)];
                for k in i + 1..n {
                    sum -= l[k][i] * self.minv_jt[(k, c)];
                }
                self.minv_jt[(i, c)] = sum / l[i][i];
            }
        }
        let (mut a00, mut a01, mut a11) = (0.0, 0.0, 0.0);
        for k in 0..n {
            a00 += self.jac[(0, k)] * self.minv_jt[(k, 0)];
            a01 += self.jac[(0, k)] * self.minv_jt[(k, 1)];
            a11 += self.jac[(1, k)] * self.minv_jt[(k, 1)];
        }
        let det = a00 * a11 - a01 * a01;
        if !(det.is_finite() && det > 0.0) {
            return nan;
        }
        // Λ̂ u_s = A⁻¹ u_s for the 2×2 A = J M̂⁻¹ Jᵀ.
        Vec2::new(
            (a11 * u_s.x - a01 * u_s.y) / det,
            (a00 * u_s.y - a01 * u_s.x) / det,
        ) + f
    }

    /// What the sample computed, for [`ArmRobot::last`].
    pub(super) fn report(
        &self,
        xd: Vec2,
        ns: NullSpaceSample,
        sample: SampleReport,
    ) -> ArmStepInfo {
        let n = self.n;
        let mut last = ArmStepInfo::initial();
        last.xd_dot = xd;
        last.null_space_gain = ns.gain;
        last.rate_scale = sample.rate_scale;
        last.u_task = sample.u_task;
        last.qd_des[..n].copy_from_slice(self.qd_des.as_slice());
        last.qdd_des[..n].copy_from_slice(self.qdd_des.as_slice());
        last.h_norm = ns.h_norm;
        last.beta = ns.beta;
        last.sigma_min = sample.sigma_min;
        last.touched = self.touch.len();
        if sample.detoured {
            last.detour = DetourPhase::Following;
        }
        last
    }
}

/// The rest of what a sample reports ([`ArmRobot::report`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct SampleReport {
    /// σ_min(J).
    pub sigma_min: f64,
    /// Whether θ̇_d was a detour's.
    pub detoured: bool,
    /// The rate limit's scale.
    pub rate_scale: f64,
    /// Λ̂u_s + f_c.
    pub u_task: Vec2,
}

/// θ̇_d of (13): J†ẋ_d + (I − J†J)h, computed as h + J†(ẋ_d − J h), into `out`.
pub(super) fn resolve(
    jac: &DMatrix<f64>,
    pinv: &DMatrix<f64>,
    xd: Vec2,
    h: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    let n = jac.ncols();
    let (mut jh0, mut jh1) = (0.0, 0.0);
    for k in 0..n {
        jh0 += jac[(0, k)] * h[k];
        jh1 += jac[(1, k)] * h[k];
    }
    let (r0, r1) = (xd.x - jh0, xd.y - jh1);
    for k in 0..n {
        out[k] = h[k] + pinv[(k, 0)] * r0 + pinv[(k, 1)] * r1;
    }
}

/// Stores a link contact of the observer for the detour's search (its soft blockers): the
/// located obstacle point; for a contact the torques do not locate along the link (always on
/// the base link), points along the whole link on the force's side, at
/// [`UNLOCATED_CONTACT_FRACTIONS`] of it — a mid-link guess alone can lie far off any surface,
/// and the side is what the search needs to turn the link away. Whether a new point was
/// stored.
pub(super) fn store_link_contact(
    kin: &ArmModel,
    q: &[f64],
    c: &observer::LinkContact,
    memory: &mut TouchMemory,
) -> bool {
    if c.located {
        return memory.insert(c.obstacle_point);
    }
    let mut o = [Vec2::zeros(); MAX_LINKS + 1];
    kin.joint_positions_into(q, &mut o[..=kin.n_links()]);
    let offset = c.obstacle_point - c.point;
    let (a, b) = (o[c.link], o[c.link + 1]);
    let mut new = false;
    for s in UNLOCATED_CONTACT_FRACTIONS {
        new |= memory.insert(a + (b - a) * s + offset);
    }
    new
}

/// Where along the link (fractions of its length from its joint) an unlocated link contact
/// is stored: a quarter, half, three quarters and the end, covering the link.
pub const UNLOCATED_CONTACT_FRACTIONS: [f64; 4] = [0.25, 0.5, 0.75, 1.0];
