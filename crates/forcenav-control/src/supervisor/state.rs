//! The state of the supervisor, grouped by the stage of [`Supervisor::step`] that owns it,
//! with the updates that touch nothing else.
//!
//! What it is for: the contact detector's memory ([`Detector`]), what the force sensor has
//! said about the surface ([`SurfaceMemory`]), the contact law's reference between samples
//! ([`Reference`]), the force integral ([`ForceIntegral`]), the hit memory across episodes
//! ([`CycleMemory<D>`]) and the stall watch with its back-out ([`StallMemory`]). The contact
//! episode itself is the public [`Episode<D>`].
//!
//! What it is not: the stages that read several of these at once, and their order, are in
//! `step`; the memories' own rings and estimators are in [`super::cycles`] and
//! [`super::curvature`].
//!
//! [`Supervisor::step`]: super::Supervisor::step
//!
//! The updates are `#[inline(always)]`, as the stages of `step` that call them.

use super::{
    Breadcrumbs, CornerMemory, Cycle, Episode, HitMemory, NormalRate, ReArm, SupervisorConfig,
    BREADCRUMB_SPACING, RETRACE_GAIN, TIME_SLACK,
};
use crate::math::{slide_tangent, to_space, turn_about, Vec3, VecN};

/// Factor on max(‖f(t_e)‖, f_d) above which a rising force re-arms [`ReArm::AfterRelease`]
/// while still pressed: a new, harder contact rather than the residual press of the exit.
const REARM_FORCE_FACTOR: f64 = 2.0;

/// A breadcrumb counts as reached within this fraction of [`BREADCRUMB_SPACING`].
const CRUMB_REACHED: f64 = 0.5;

/// The back-out after a stall ends this many `cycle_tol` from the stall point.
const BACK_OUT_TOLS: f64 = 2.0;

/// The contact detector G_nc (33a) and its re-arm policy; written by the free-mode stage
/// (`free_mode`) and by the exit's reset map (`end_episode`).
#[derive(Clone, Copy, Debug)]
pub(super) struct Detector {
    /// Whether G_nc may fire.
    pub(super) armed: bool,
    /// Consecutive armed samples with ‖f‖ > f_on.
    above: u32,
    /// Time of the last exit (s).
    pub(super) t_free: f64,
    /// ‖f‖ at the last exit (N).
    pub(super) f_exit: f64,
}

impl Default for Detector {
    /// Armed, nothing counted (Init of Sec. 5.4).
    #[inline(always)]
    fn default() -> Self {
        Detector {
            armed: true,
            above: 0,
            t_free: 0.0,
            f_exit: 0.0,
        }
    }
}

impl Detector {
    /// One free-mode sample of G_nc: re-arms by the policy, counts the samples above f_on, and
    /// returns true when `detect_samples` consecutive armed ones have been seen (the count
    /// restarts).
    #[inline(always)]
    pub(super) fn detects(
        &mut self,
        cfg: &SupervisorConfig,
        t: f64,
        fnorm: f64,
        sensing: bool,
    ) -> bool {
        if !self.armed {
            self.armed = match cfg.re_arm {
                ReArm::Immediate => true,
                // Re-arm on release — or when the force *rises* above twice the larger of its
                // value at the exit and f_d: that is a new contact, not the residual press of
                // a grazing exit (an exit decided on a noise-dominated η must not let the free
                // law plow on undetected).
                ReArm::AfterRelease => {
                    !sensing || fnorm > REARM_FORCE_FACTOR * self.f_exit.max(cfg.f_d) + cfg.f_on
                }
                ReArm::Dwell(d) => t - self.t_free >= d - TIME_SLACK,
            };
        }
        self.above = if self.armed && sensing {
            self.above.saturating_add(1)
        } else {
            0
        };
        if self.above >= cfg.detect_samples.max(1) {
            self.above = 0;
            true
        } else {
            false
        }
    }
}

/// What the force sensor has said about the surface: the constraint-frame normal η held
/// while ‖f‖ = 0, the recent normals the exit guard's direction term remembers, and the
/// normal-rate estimator of the curvature feed-forward and the adaptive slide speed.
#[derive(Clone, Debug)]
pub(super) struct SurfaceMemory<const D: usize = 2> {
    /// η (unit; NaN before the first force).
    pub(super) eta: VecN<D>,
    /// Sensed normals across a concave turn ([`CornerMemory`]).
    pub(super) corners: CornerMemory<D>,
    /// The rotation rate of the sensed normal ([`NormalRate`]).
    pub(super) normal_rate: NormalRate,
}

impl<const D: usize> Default for SurfaceMemory<D> {
    /// No normal sensed yet.
    #[inline(always)]
    fn default() -> Self {
        SurfaceMemory {
            eta: VecN::<D>::repeat(f64::NAN),
            corners: CornerMemory::default(),
            normal_rate: NormalRate::default(),
        }
    }
}

/// The contact law's reference between samples: the slide speed last used and the last
/// position at which the force was sensed (the re-acquisition's target).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Reference<const D: usize = 2> {
    /// v_d(t) of the last sample (m/s); 0 in free mode.
    pub(super) slide: f64,
    /// Where the force was last sensed in this episode.
    pub(super) last_contact: Option<VecN<D>>,
}

/// The force-error integral ∫Δf of (10) (x₃ of (17) times K), N·s; 0 in free mode.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct ForceIntegral {
    /// ∫Δf (N·s).
    pub(super) value: f64,
}

/// The memory of hit points across episodes and the cycle it found ([`CycleBreak::FlipOnce`]).
#[derive(Clone, Debug, Default)]
pub(super) struct CycleMemory<const D: usize = 2> {
    /// Every remembered hit.
    pub(super) hits: HitMemory<D>,
    /// The cycle that ends the run, once found.
    pub(super) cycle: Option<Cycle<D>>,
}

impl<const D: usize> CycleMemory<D> {
    /// Records the cycle `c` unless one is already recorded (the first one ends the run).
    #[inline(always)]
    pub(super) fn declare(&mut self, c: Cycle<D>) {
        if self.cycle.is_none() {
            self.cycle = Some(c);
        }
    }
}

/// A stalled episode backing out along its own path ([`Breadcrumbs`]): the index (0 = newest)
/// of the breadcrumb it is heading for, and the stall point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Retrace<const D: usize = 2> {
    pub(super) k: usize,
    pub(super) anchor: VecN<D>,
}

/// The stall watch of a contact episode and its back-out ([`CycleBreak::FlipOnce`]): the
/// point the episode has stayed near and since when, whether it has stalled once, the
/// robot's recent path, and the back-out in progress.
#[derive(Clone, Debug)]
pub(super) struct StallMemory<const D: usize = 2> {
    /// The point within `cycle_tol` of which the episode has stayed, and since when (s).
    pub(super) anchor: (VecN<D>, f64),
    /// The episode has stalled once (a second stall is a cycle).
    pub(super) flipped: bool,
    /// The robot's recent path (recorded while not backing out).
    pub(super) crumbs: Breadcrumbs<D>,
    /// The back-out in progress, if any.
    pub(super) retrace: Option<Retrace<D>>,
}

impl<const D: usize> Default for StallMemory<D> {
    /// No stall, no path.
    #[inline(always)]
    fn default() -> Self {
        StallMemory {
            anchor: (VecN::<D>::zeros(), 0.0),
            flipped: false,
            crumbs: Breadcrumbs::default(),
            retrace: None,
        }
    }
}

impl<const D: usize> StallMemory<D> {
    /// A new episode: the watch starts at the hit, no stall, no back-out (the path is kept).
    #[inline(always)]
    pub(super) fn start(&mut self, x: VecN<D>, t: f64) {
        self.anchor = (x, t);
        self.flipped = false;
        self.retrace = None;
    }

    /// No progress: within `tol` of one point for `stall_time`. The first stall reverses the
    /// slide and starts the back-out along the path that led here (the reversal is the
    /// fallback when no path is held); the second is a [`Cycle`].
    #[inline(always)]
    pub(super) fn watch(
        &mut self,
        (x, t, phi): (VecN<D>, f64, f64),
        (tol, stall_time): (f64, f64),
        ep: &mut Episode<D>,
        cycles: &mut CycleMemory<D>,
    ) {
        if (x - self.anchor.0).norm() > tol {
            self.anchor = (x, t);
        } else if t - self.anchor.1 >= stall_time - TIME_SLACK {
            if self.flipped {
                cycles.declare(Cycle {
                    t,
                    x_hit: self.anchor.0,
                    phi: (ep.phi_hit, phi),
                    hits: cycles.hits.visits(),
                });
            } else {
                ep.slide_sign = -ep.slide_sign;
                self.flipped = true;
                if !self.crumbs.is_empty() {
                    self.retrace = Some(Retrace {
                        k: 0,
                        anchor: self.anchor.0,
                    });
                }
            }
            self.anchor = (x, t);
        }
    }

    /// Advances the back-out to the next breadcrumb once the robot is at the current one,
    /// and ends it 2·`tol` from the stall point (or at the oldest breadcrumb): the slide
    /// resumes along the surface, away from the stall point.
    #[inline(always)]
    pub(super) fn back_out(&mut self, x: VecN<D>, tol: f64, eta: VecN<D>, ep: &mut Episode<D>) {
        let Some(rt) = self.retrace.as_mut() else {
            return;
        };
        let near = |k: usize| {
            self.crumbs
                .back(k)
                .is_some_and(|p| (x - p).norm() < CRUMB_REACHED * BREADCRUMB_SPACING)
        };
        while near(rt.k) && rt.k + 1 < self.crumbs.len() {
            rt.k += 1;
        }
        let away = x - rt.anchor;
        if away.norm() >= BACK_OUT_TOLS * tol || (rt.k + 1 >= self.crumbs.len() && near(rt.k)) {
            // Out: slide on along the surface, away from where it stalled.
            let along = slide_tangent(&ep.slide_normal, &eta).dot(&away);
            if along != 0.0 && along.is_finite() {
                ep.slide_sign = along.signum();
            }
            self.retrace = None;
        }
    }

    /// The back-out's velocity reference RETRACE_GAIN·(p − x) toward the breadcrumb p it is
    /// heading for, its norm capped at the episode's v̄_d; None when not backing out.
    #[inline(always)]
    pub(super) fn back_out_velocity(&self, x: VecN<D>, ep: &Episode<D>) -> Option<VecN<D>> {
        self.retrace.and_then(|rt| self.crumbs.back(rt.k)).map(|p| {
            let r = RETRACE_GAIN * (p - x);
            let n = r.norm();
            if n > ep.v_d && n > 0.0 {
                r * (ep.v_d / n)
            } else {
                r
            }
        })
    }
}

/// The slide planes explored in space (paper-notes §2.20): where the current plane was set,
/// how far the robot has got from there and slid since, the planes in which a loop has
/// closed and the hit normal they turn about.
#[derive(Clone, Copy, Debug)]
pub(super) struct Exploration<const D: usize = 2> {
    pub(super) origin: VecN<D>,
    pub(super) last: VecN<D>,
    pub(super) reach: f64,
    pub(super) path: f64,
    pub(super) axis: Vec3,
    pub(super) base: Vec3,
    pub(super) closed: u32,
    pub(super) exhausted: bool,
}

impl<const D: usize> Default for Exploration<D> {
    #[inline(always)]
    fn default() -> Self {
        Exploration {
            origin: VecN::<D>::zeros(),
            last: VecN::<D>::zeros(),
            reach: 0.0,
            path: 0.0,
            axis: Vec3::zeros(),
            base: Vec3::zeros(),
            closed: 0,
            exhausted: false,
        }
    }
}

impl<const D: usize> Exploration<D> {
    /// A new episode: the first plane, of normal `normal`, is set at the hit point `x`, about
    /// the hit normal `eta`.
    #[inline(always)]
    pub(super) fn start(&mut self, x: VecN<D>, eta: &VecN<D>, normal: Vec3) {
        *self = Exploration {
            origin: x,
            last: x,
            axis: to_space(eta),
            base: normal,
            ..Exploration::default()
        };
    }

    /// The normal of plane `j` (0 the hit's): the hit's plane turned about the hit normal by
    /// π·v(j), v the van der Corput sequence in base 2 (0, ½, ¼, ¾, ⅛, …), so that whatever
    /// the number of planes explored so far, their angles are spread over the half turn as
    /// evenly as that number allows.
    #[inline(always)]
    pub(super) fn plane(&self, j: u32) -> Vec3 {
        let v = f64::from(j.reverse_bits()) / 4_294_967_296.0;
        turn_about(&self.base, &self.axis, std::f64::consts::PI * v)
    }

    /// One contact sample at `x`: true when a loop has just closed in the current plane
    /// (then the next plane starts at `x`).
    #[inline(always)]
    pub(super) fn loop_closed(&mut self, x: VecN<D>, loop_tol: f64) -> bool {
        self.path += (x - self.last).norm();
        self.last = x;
        let d = (x - self.origin).norm();
        self.reach = self.reach.max(d);
        let closed = self.reach > 4.0 * loop_tol && self.path > 10.0 * loop_tol && d < loop_tol;
        if closed {
            self.closed += 1;
            self.origin = x;
            self.reach = 0.0;
            self.path = 0.0;
        }
        closed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_detector_debounces_and_re_arms_on_release_or_a_harder_press() {
        let cfg = SupervisorConfig {
            detect_samples: 2,
            f_on: 0.0,
            f_d: 0.1,
            re_arm: ReArm::AfterRelease,
            ..SupervisorConfig::default()
        };
        let mut d = Detector::default();
        assert!(!d.detects(&cfg, 0.0, 1.0, true), "one sample is not enough");
        assert!(
            d.detects(&cfg, 0.001, 1.0, true),
            "two consecutive ones are"
        );
        assert!(!d.detects(&cfg, 0.002, 1.0, true), "the count restarts");
        assert!(!d.detects(&cfg, 0.003, 0.0, false));
        assert!(!d.detects(&cfg, 0.004, 1.0, true), "a gap restarts it too");
        // An exit at ‖f‖ = 0.5 N: still pressed, the detector re-arms only above
        // 2·max(0.5, f_d) + f_on = 1 N.
        d.armed = false;
        d.f_exit = 0.5;
        assert!(!d.detects(&cfg, 0.005, 0.9, true));
        assert!(!d.armed);
        assert!(!d.detects(&cfg, 0.006, 1.1, true));
        assert!(d.armed, "a harder press is a new contact");
        assert!(d.detects(&cfg, 0.007, 1.1, true));
        // Or once the force is released.
        d.armed = false;
        assert!(!d.detects(&cfg, 0.008, 0.0, false));
        assert!(d.armed);
    }

    #[test]
    fn the_dwell_re_arms_after_its_time_in_free_mode() {
        let cfg = SupervisorConfig {
            re_arm: ReArm::Dwell(0.05),
            ..SupervisorConfig::default()
        };
        let mut d = Detector {
            armed: false,
            t_free: 0.1,
            ..Detector::default()
        };
        assert!(!d.detects(&cfg, 0.149, 1.0, true));
        assert!(!d.armed);
        // 0.15 − 0.1 is 0.04999999999999999 in f64: the slack counts the dwell as elapsed.
        assert!(d.detects(&cfg, 0.15, 1.0, true));
    }
}
