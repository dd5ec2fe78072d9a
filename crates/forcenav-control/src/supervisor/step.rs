//! [`Supervisor::step`] as a sequence of named stages.
//!
//! What it is for: one control sample of the automaton, read top to bottom — sense, decide
//! the switch (the hit detector in free mode, the stall watch and the exit guard in contact
//! mode, each with its reset map), then the contact law's reference (slide direction and
//! speed, back-out, re-acquisition), the law, and the force integrator. Each stage is a
//! function (the table in the [module doc of the supervisor](super)).
//!
//! What it is not: the state the stages write, grouped by owner, is in `state`; the guards'
//! witness table ([`super::guards`]), the estimators and memories the stages call
//! ([`super::curvature`], [`super::cycles`], [`super::slide_speed`]) and the laws themselves
//! ([`crate::laws`]) live elsewhere; this file only sequences them. The order of the stages
//! and of every floating-point operation inside them is part of the contract: the same
//! inputs give the same bits.
//!
//! Every stage is `#[inline(always)]`: each runs once per sample, and inlined the staged step
//! runs as fast as the single function did (BENCHMARKS.md, "The supervisor in stages").

use super::state::ForceIntegral;
use super::{
    slide_speed, ContactRecovery, CurvatureCompensation, CycleBreak, Episode, ExitCause,
    GuardTerms, Mode, ReArm, SlidePlane, SlideSpeed, SpeedTest, StepInfo, Supervisor,
    SupervisorConfig, Transition, Visit, TIME_SLACK,
};
use crate::field::NavigationField;
use crate::laws::{contact_law, free_law, ContactTerms};
use crate::math::{
    in_slide_plane, slide_plane_normal, slide_tangent, to_space, Vec3, VecN, Z_AXIS,
};

/// What one sample gives the stages: the inputs, what the robot senses of them, and the guard
/// terms (G_nc's from `sense`, the exit guard's filled by `contact_mode`).
/// |n × η| below which the slide plane of space is re-chosen (about 3°: η has turned to
/// within 3° of the plane's normal, where the plane's section of the surface stops being a
/// usable slide line).
const REPLANE_SINE: f64 = 0.05;

#[derive(Clone, Copy, Debug)]
struct Sample<const D: usize = 2> {
    /// Time (s).
    t: f64,
    /// Task position x.
    x: VecN<D>,
    /// Task velocity ẋ.
    v: VecN<D>,
    /// Measured force f (world frame).
    f: VecN<D>,
    /// φ(x).
    phi: f64,
    /// ∇φ(x).
    grad: VecN<D>,
    /// ‖f‖ (N).
    fnorm: f64,
    /// ‖ẋ‖ (m/s).
    speed: f64,
    /// G_nc's witness holds: ‖f‖ > f_on.
    sensing: bool,
    /// Guard terms, evaluated before the switch.
    guards: GuardTerms,
}

/// What the contact law adds to (10) at one sample, besides its own terms.
struct LawExtras<const D: usize = 2> {
    /// Re-acquisition or back-out velocity reference (m/s), damped by K_D.
    reference: Option<VecN<D>>,
    /// The back-out's velocity reference alone.
    retrace: Option<VecN<D>>,
    /// Curvature feed-forward a_c along η (m/s²), when ready.
    feed_forward: Option<f64>,
}

/// The slide sign that points downhill, −∇φ·R(90°)η, or the default sign on a tie
/// (|−∇φ·R(90°)η| ≤ tie_tol·‖∇φ‖); true when the tie-break decided.
#[inline(always)]
fn downhill_slide_frame<const D: usize>(
    cfg: &SupervisorConfig,
    grad: VecN<D>,
    eta: VecN<D>,
) -> (Vec3, f64, bool) {
    let n = if D == 2 {
        Z_AXIS
    } else {
        slide_plane_normal(cfg.tie_tol, &grad, &eta)
    };
    let t = slide_tangent(&n, &eta);
    let downhill = -grad.dot(&t);
    if downhill.abs() <= cfg.tie_tol * grad.norm() {
        (n, cfg.default_slide_sign, true)
    } else {
        (n, downhill.signum(), false)
    }
}

/// The episode's nominal slide speed v̄_d = max(ratio·‖ẋ_h‖, v_min) and the simplified speed
/// test's reference max(‖ẋ_h‖, v_min/ratio), both raised to the adaptive slide speed's floor.
#[inline(always)]
fn nominal_slide_speed(cfg: &SupervisorConfig, speed: f64) -> (f64, f64) {
    let mut v_d = (cfg.v_d_ratio * speed).max(cfg.v_min);
    let mut speed_ref = speed.max(cfg.v_min / cfg.v_d_ratio);
    if let SlideSpeed::Adaptive { min_nominal, .. } = cfg.slide_speed {
        // The nominal slide speed's floor, and the speed test's reference with it
        // (paper-notes §2.11f): an exit at v̄_d must stay possible.
        v_d = v_d.max(min_nominal);
        speed_ref = speed_ref.max(min_nominal / cfg.v_d_ratio);
    }
    (v_d, speed_ref)
}

impl<const D: usize> Supervisor<D> {
    /// One control sample at time `t`: task position `x`, velocity `v`, measured force `f`
    /// (the force the robot exerts on the obstacle, world frame). Returns what was decided,
    /// including u_s.
    ///
    /// The stages, in order (the [module doc](crate::supervisor) lists them with the state
    /// each writes): sense; the switch — in free mode G_nc (33a), then the reset map nc → c,
    /// in contact mode the stall watch and back-out, G_c (33b), then the reset map c → nc;
    /// then the input u_s of the mode the sample ends in — the reference, law (10) and the
    /// integrator, or the free law (6).
    #[inline(always)]
    pub fn step<F: NavigationField<D> + ?Sized>(
        &mut self,
        t: f64,
        x: VecN<D>,
        v: VecN<D>,
        f: VecN<D>,
        field: &F,
    ) -> StepInfo<D> {
        let mut s = self.sense(t, x, v, f, field);
        // The switch, from the mode the sample starts in.
        let transition = match self.mode {
            Mode::Free => self.free_mode(&s),
            Mode::Contact => self.contact_mode(&mut s),
        };
        // The input, from the mode it ends in: a hit runs the contact law at once. The integral
        // is logged as the law uses it (before this sample's integration); v_d(t) is 0 unless
        // the contact law sets it.
        let integral_used = self.integral.value;
        let hit_now = transition == Some(Transition::Hit);
        let slide_before = self.reference.slide;
        self.reference.slide = 0.0;
        let (u_s, tau, curvature_accel) = match (self.mode, self.episode) {
            (Mode::Contact, Some(ep)) => self.contact_input(&s, &ep, hit_now, slide_before),
            _ => (
                free_law(self.cfg.k_d_free, v, s.grad),
                VecN::<D>::zeros(),
                0.0,
            ),
        };
        let info = StepInfo {
            mode: self.mode,
            transition,
            phi: s.phi,
            grad: s.grad,
            force: s.fnorm,
            eta: self.surface.eta,
            tau,
            integral: if self.mode == Mode::Contact {
                integral_used
            } else {
                0.0
            },
            guards: s.guards,
            u_s,
            curvature_accel,
            armed: self.detector.armed,
        };
        self.last = Some(info);
        info
    }

    /// Sense: φ and ∇φ of the known map, ‖f‖ and G_nc's witness; η follows a sensed force,
    /// the path is recorded for a back-out (not while backing out) and the sensed normal for
    /// the exit guard's corner memory.
    #[inline(always)]
    fn sense<F: NavigationField<D> + ?Sized>(
        &mut self,
        t: f64,
        x: VecN<D>,
        v: VecN<D>,
        f: VecN<D>,
        field: &F,
    ) -> Sample<D> {
        let cfg = &self.cfg;
        let (phi, grad) = field.eval(x);
        let fnorm = f.norm();
        let guards = GuardTerms {
            g_force: fnorm - cfg.f_on,
            g_phi: f64::NAN,
            g_dir: f64::NAN,
            g_speed: f64::NAN,
        };
        // G_nc's witness: a force above f_on is sensed (‖f‖ − f_on > 0 ⇔ ‖f‖ > f_on).
        let sensing = guards.hit_holds();
        if sensing && fnorm > 0.0 {
            self.surface.eta = f / fnorm;
        }
        let speed = v.norm();
        if matches!(cfg.cycles, CycleBreak::FlipOnce { .. }) && self.stall.retrace.is_none() {
            self.stall.crumbs.record(x);
        }
        if cfg.cycles.corner_memory() > 0.0 && sensing && fnorm > 0.0 {
            self.surface.corners.push(t, self.surface.eta);
        }
        Sample {
            t,
            x,
            v,
            f,
            phi,
            grad,
            fnorm,
            speed,
            sensing,
            guards,
        }
    }

    /// The switch in free mode: G_nc (with its re-arm policy and debounce), then on a hit the
    /// reset map nc → c.
    #[inline(always)]
    fn free_mode(&mut self, s: &Sample<D>) -> Option<Transition> {
        if self.detector.detects(&self.cfg, s.t, s.fnorm, s.sensing) {
            Some(self.begin_episode(s))
        } else {
            None
        }
    }

    /// Reset map nc → c: (x, x₂) ↦ (x, 0, x₂, 0). Chooses the slide sign (downhill, the
    /// tie-break, or the hit memory's flip), sets the episode's v̄_d and speed reference, and
    /// clears the integral, the normal-rate estimator, the last contact and the stall watch.
    #[inline(always)]
    fn begin_episode(&mut self, s: &Sample<D>) -> Transition {
        let cfg = &self.cfg;
        let (normal, mut sign, mut tie) = downhill_slide_frame(cfg, s.grad, self.surface.eta);
        if let CycleBreak::FlipOnce { tol, .. } = cfg.cycles {
            match self.cycles.hits.visit(s.t, s.x, s.phi, sign, tol) {
                Visit::Keep => {}
                Visit::Flip(flipped) => {
                    sign = flipped;
                    tie = false;
                }
                Visit::Cycling(c) => self.cycles.declare(c),
            }
        }
        let (v_d, speed_ref) = nominal_slide_speed(cfg, s.speed);
        self.episode = Some(Episode {
            t_hit: s.t,
            x_hit: s.x,
            speed_hit: s.speed,
            phi_hit: s.phi,
            slide_sign: sign,
            slide_normal: normal,
            tie_break: tie,
            v_d,
            speed_ref,
            lost_time: 0.0,
        });
        self.integral = ForceIntegral::default();
        self.surface.normal_rate.clear();
        self.reference.last_contact = None;
        self.stall.start(s.x, s.t);
        self.explore.start(s.x, &self.surface.eta, normal);
        self.mode = Mode::Contact;
        Transition::Hit
    }

    /// The switch in contact mode: the time without force, the stall watch and back-out
    /// ([`CycleBreak::FlipOnce`]), the exit guard's terms (33b) into `s.guards`, and on an exit
    /// (the guard, or the robust recovery's timeout) the reset map c → nc.
    #[inline(always)]
    fn contact_mode(&mut self, s: &mut Sample<D>) -> Option<Transition> {
        let ep = self
            .episode
            .as_mut()
            .expect("contact mode always has an episode");
        if s.sensing {
            ep.lost_time = 0.0;
        } else {
            ep.lost_time += self.cfg.period;
        }
        if let CycleBreak::FlipOnce {
            tol, stall_time, ..
        } = self.cfg.cycles
        {
            self.stall
                .watch((s.x, s.t, s.phi), (tol, stall_time), ep, &mut self.cycles);
            self.stall.back_out(s.x, tol, self.surface.eta, ep);
        }
        if D == 3 {
            self.keep_slide_plane(s);
        }
        let ep = *self
            .episode
            .as_ref()
            .expect("contact mode always has an episode");
        self.exit_terms(&ep, s);
        let lost = match self.cfg.contact_recovery {
            ContactRecovery::Robust { lost_timeout, .. } => {
                ep.lost_time >= lost_timeout - TIME_SLACK
            }
            ContactRecovery::None => false,
        };
        let cause = if s.guards.exit_holds() {
            Some(ExitCause::Guard)
        } else if lost {
            Some(ExitCause::ContactLost)
        } else {
            None
        };
        cause.map(|cause| self.end_episode(s, cause))
    }

    /// The exit guard's terms (33b): φ decreased since the hit, −∇φ points out of the
    /// obstacle (with the corner memory's remembered normals), and the speed test.
    /// The slide plane in space (paper-notes §2.20): under [`SlidePlane::Follow`] re-chosen
    /// from this sample's η and −∇φ; under [`SlidePlane::Hit`] kept, re-chosen only where η
    /// has turned parallel to its normal (n × η vanishes), and turned about the hit normal by
    /// the van der Corput sequence of angles when a loop closes in it (`Exploration::plane`) —
    /// after `planes` loops, the exploration is exhausted.
    #[inline(always)]
    fn keep_slide_plane(&mut self, s: &Sample<D>) {
        let cfg = &self.cfg;
        let eta = self.surface.eta;
        let ep = self
            .episode
            .as_mut()
            .expect("contact mode always has an episode");
        let replane = |ep: &mut Episode<D>| {
            let (n, sign, tie) = downhill_slide_frame(cfg, s.grad, eta);
            ep.slide_normal = n;
            ep.slide_sign = sign;
            ep.tie_break = tie;
        };
        match cfg.slide_plane {
            SlidePlane::Follow => replane(ep),
            SlidePlane::Hit { planes, loop_tol } => {
                if ep.slide_normal.cross(&to_space(&eta)).norm() < REPLANE_SINE {
                    replane(ep);
                    self.surface.normal_rate.clear();
                }
                if loop_tol > 0.0 && self.explore.loop_closed(s.x, loop_tol) {
                    if self.explore.closed >= planes.max(1) {
                        self.explore.exhausted = true;
                    } else {
                        ep.slide_normal = self.explore.plane(self.explore.closed);
                        self.surface.normal_rate.clear();
                    }
                }
            }
        }
    }

    #[inline(always)]
    fn exit_terms(&self, ep: &Episode<D>, s: &mut Sample<D>) {
        let eta = self.surface.eta;
        let corner_memory = self.cfg.cycles.corner_memory();
        s.guards.g_phi = s.phi - ep.phi_hit;
        s.guards.g_dir = if corner_memory > 0.0 {
            let tau = ep.slide_sign * slide_tangent(&ep.slide_normal, &eta);
            self.surface
                .corners
                .direction_term(s.t, corner_memory, eta, tau, -s.grad)
        } else {
            -s.grad.dot(&eta)
        };
        s.guards.g_speed = self.speed_margin(ep, s.speed, s.phi);
    }

    /// The speed test's margin of (33b) (negative when it holds) under the configured test.
    #[inline(always)]
    fn speed_margin(&self, ep: &Episode<D>, speed: f64, phi: f64) -> f64 {
        match self.cfg.speed_test {
            SpeedTest::Simplified => speed - ep.speed_ref,
            SpeedTest::Strict => speed - self.cfg.strict_bound() * ep.speed_hit,
            SpeedTest::Lyapunov => {
                (0.5 * speed * speed + phi) - (0.5 * ep.speed_hit * ep.speed_hit + ep.phi_hit)
            }
        }
    }

    /// Reset map c → nc: x₁ = x₃ = 0. Ends the episode and the back-out, remembers the exit
    /// for the re-arm policy, and re-arms at once under [`ReArm::Immediate`] or after a
    /// `contact_lost` exit.
    #[inline(always)]
    fn end_episode(&mut self, s: &Sample<D>, cause: ExitCause) -> Transition {
        self.mode = Mode::Free;
        self.episode = None;
        self.integral = ForceIntegral::default();
        self.detector.t_free = s.t;
        self.detector.f_exit = s.fnorm;
        self.stall.retrace = None;
        // A contact_lost exit happens because no force was sensed for lost_timeout: the
        // release has been seen, so the detector re-arms at once (otherwise a re-touch at the
        // exit sample would never be detected).
        self.detector.armed =
            matches!(self.cfg.re_arm, ReArm::Immediate) || cause == ExitCause::ContactLost;
        Transition::Exit(cause)
    }

    /// The contact-mode input u_s: the slide direction τ = s·R(90°)η, the surface's normal
    /// rate ([`feel_surface`](Self::feel_surface)), the back-out, the slide speed
    /// ([`slide_speed_now`](Self::slide_speed_now)), the re-acquisition
    /// ([`reacquire`](Self::reacquire)), law (10) with its additions
    /// ([`law`](Self::law)), then the integrator ([`integrate`](Self::integrate)). Returns
    /// (u_s, τ, a_c).
    #[inline(always)]
    fn contact_input(
        &mut self,
        s: &Sample<D>,
        ep: &Episode<D>,
        hit_now: bool,
        slide_before: f64,
    ) -> (VecN<D>, VecN<D>, f64) {
        let tau = ep.slide_sign * slide_tangent(&ep.slide_normal, &self.surface.eta);
        // The curvature feed-forward first: it feeds this sample's force to the normal-rate
        // estimator that the adaptive slide speed reads.
        let (feed_forward, window) = self.feel_surface(s, ep);
        let retrace = self.stall.back_out_velocity(s.x, ep);
        let v_d = self.slide_speed_now(s, ep, tau, window, (retrace, hit_now, slide_before));
        self.reference.slide = v_d;
        let reference = self.reacquire(s, ep, retrace);
        let delta_f = self.cfg.f_d - s.fnorm;
        let extras = LawExtras {
            reference,
            retrace,
            feed_forward,
        };
        let (u, curvature_accel) = self.law(s, v_d, tau, delta_f, &extras);
        self.integrate(s, delta_f);
        (u, tau, curvature_accel)
    }

    /// The curvature feed-forward a_c (which feeds this sample's force to the normal-rate
    /// estimator), and the estimator's window: the feed-forward's, or the adaptive slide
    /// speed's (the estimator then fed here), or 0 when neither reads it.
    #[inline(always)]
    fn feel_surface(&mut self, s: &Sample<D>, ep: &Episode<D>) -> (Option<f64>, f64) {
        let cfg = &self.cfg;
        let n = &ep.slide_normal;
        let f_plane = in_slide_plane(n, &s.f);
        let ff = cfg.curvature.feed_forward(
            &mut self.surface.normal_rate,
            cfg.period,
            s.t,
            f_plane,
            s.fnorm,
            s.sensing,
            s.v.dot(&slide_tangent(n, &self.surface.eta)),
        );
        let window = match (cfg.curvature, cfg.slide_speed) {
            (CurvatureCompensation::Measured { window, .. }, _) => window,
            (CurvatureCompensation::None, SlideSpeed::Adaptive { window, .. }) => {
                // As the feed-forward does: drop the samples that left the window before
                // pushing, so that `rate` walks no stale samples.
                self.surface.normal_rate.evict(s.t - window);
                if s.sensing && s.fnorm > 0.0 {
                    self.surface.normal_rate.push(s.t, f_plane);
                }
                window
            }
            (CurvatureCompensation::None, SlideSpeed::Constant) => 0.0,
        };
        (ff, window)
    }

    /// v_d(t): 0 while backing out; the episode's v̄_d at the hit sample (V_c's entry value,
    /// paper-notes §2.11f) and under [`SlideSpeed::Constant`]; the adaptive slide speed
    /// otherwise, its increase slew-limited from the last sample's.
    #[inline(always)]
    fn slide_speed_now(
        &self,
        s: &Sample<D>,
        ep: &Episode<D>,
        tau: VecN<D>,
        window: f64,
        (retrace, hit_now, slide_before): (Option<VecN<D>>, bool, f64),
    ) -> f64 {
        let cfg = &self.cfg;
        match cfg.slide_speed {
            _ if retrace.is_some() => Some(0.0),
            _ if hit_now => None,
            SlideSpeed::Constant => None,
            SlideSpeed::Adaptive { max_accel, .. } => slide_speed::adaptive_slide_speed(
                &cfg.slide_speed,
                &self.surface.normal_rate,
                s.t,
                cfg.period,
                window,
                (ep.v_d, cfg.v_min, cfg.f_d),
                (s.fnorm, s.sensing),
                s.v,
                tau,
            )
            // Speeding up is slew-limited (slowing down is not): a speed that follows the
            // force at once makes a limit cycle with the normal loop.
            .map(|target| target.min(slide_before + max_accel * cfg.period)),
        }
        .unwrap_or(ep.v_d)
    }

    /// The velocity reference while the force is lost: the back-out's when backing out, else
    /// the re-acquisition of the last contact (capped at max(v̄_d, approach speed) under the
    /// robust recovery); None while the force is sensed (which updates the last contact).
    #[inline(always)]
    fn reacquire(
        &mut self,
        s: &Sample<D>,
        ep: &Episode<D>,
        retrace: Option<VecN<D>>,
    ) -> Option<VecN<D>> {
        if s.sensing {
            self.reference.last_contact = Some(s.x);
        }
        if s.sensing {
            None
        } else if retrace.is_some() {
            retrace
        } else {
            let cfg = &self.cfg;
            let cap = match cfg.contact_recovery {
                ContactRecovery::Robust { approach_speed, .. } => ep.v_d.max(approach_speed),
                ContactRecovery::None => ep.v_d,
            };
            slide_speed::reacquire_velocity(
                &cfg.reacquire,
                self.reference.last_contact,
                s.x,
                self.surface.eta,
                cap,
            )
        }
    }

    /// Law (10) with slide speed `v_d`, tangent `tau` and force error `delta_f` = f_d − ‖f‖,
    /// plus the robust recovery's re-approach, K_D times the velocity reference of the
    /// re-acquisition or back-out, and the curvature feed-forward a_c η. Returns (u_s, a_c).
    #[inline(always)]
    fn law(
        &self,
        s: &Sample<D>,
        v_d: f64,
        tau: VecN<D>,
        delta_f: f64,
        extras: &LawExtras<D>,
    ) -> (VecN<D>, f64) {
        let cfg = &self.cfg;
        let approach = match cfg.contact_recovery {
            ContactRecovery::Robust { approach_speed, .. } => {
                if s.sensing || extras.reference.is_some() {
                    0.0
                } else {
                    approach_speed
                }
            }
            ContactRecovery::None => 0.0,
        };
        let terms = ContactTerms {
            k_d: cfg.k_d_contact,
            k_f: cfg.k_f,
            k_i: cfg.k_i,
            v_d,
            eta: self.surface.eta,
            tau,
            delta_f,
            integral: self.integral.value,
            approach,
        };
        let mut u = contact_law(s.v, &terms);
        if let Some(r) = extras.reference.or(extras.retrace) {
            u += cfg.k_d_contact * r;
        }
        let mut curvature_accel = 0.0;
        if let Some(a) = extras.feed_forward {
            curvature_accel = a;
            u += curvature_accel * self.surface.eta;
        }
        (u, curvature_accel)
    }

    /// x₃ integrated at the control rate (forward Euler), after its use by the law: not while
    /// the robust recovery has lost the force; Δf ≥ −f_d only under the adaptive slide speed;
    /// then the robust recovery's anti-windup clamp −w K_F f_d ≤ K_I ∫Δf ≤ limit.
    #[inline(always)]
    fn integrate(&mut self, s: &Sample<D>, delta_f: f64) {
        let cfg = &self.cfg;
        let robust = match cfg.contact_recovery {
            ContactRecovery::Robust {
                integral_limit,
                windup_floor,
                ..
            } => Some((integral_limit, windup_floor)),
            ContactRecovery::None => None,
        };
        let integral = &mut self.integral.value;
        let robust_lost = robust.is_some() && !s.sensing;
        if !robust_lost {
            if let SlideSpeed::Adaptive { .. } = cfg.slide_speed {
                // The impact's force spike (tens of N against f_d = 0.1 N) would wind ∫Δf
                // down to its floor in a few samples, and the slide would then start with the
                // force well below f_d: integrate Δf ≥ −f_d only.
                *integral += delta_f.max(-cfg.f_d) * cfg.period;
            } else {
                *integral += delta_f * cfg.period;
            }
        }
        if let Some((lim, windup_floor)) = robust {
            if cfg.k_i > 0.0 {
                let lo = -windup_floor * cfg.k_f * cfg.f_d / cfg.k_i;
                let hi = lim / cfg.k_i;
                *integral = integral.clamp(lo, hi);
            }
        }
    }
}
