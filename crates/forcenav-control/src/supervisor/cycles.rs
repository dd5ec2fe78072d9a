//! Cycle detection across contact episodes: the memory of hit points, and the decision to flip
//! the slide sign or to declare that the robot is cycling.
//!
//! What it is for: a robot that loses contact at a feature (exit `contact_lost`) may be pulled
//! by the free law (6) back to the same hit point, again and again — a periodic orbit that
//! loop closure within one episode cannot see. [`HitMemory`] remembers every hit (position,
//! slide sign, φ). A hit within `tol` of a remembered one with no decrease of φ is a cycle.
//! The first time, the new episode slides the other way (as Bug algorithms try the other
//! side of an obstacle: docs/paper-notes.md §2.11g); when the same point is reached again
//! after that, still with no decrease of φ, both slide directions from it lead back to it and
//! the supervisor reports a [`Cycle`] that the simulator ends the run with (`cycling`). A
//! contact episode that makes no progress — within `tol` of one point for `stall_time` — is
//! the same kind of return, within the episode: the robot backs out along its own recent path
//! ([`Breadcrumbs`]) and slides on away from the stall point, once; a second stall is a
//! [`Cycle`].
//!
//! What it is not: it reads no geometry — only the robot's own position, φ of its own map and
//! the slide signs it chose; it allocates nothing (fixed rings of [`HIT_MEMORY`] hits and
//! [`BREADCRUMBS`] positions; the oldest is overwritten).

use crate::math::VecN;

/// Cycle detection across episodes (docs/paper-notes.md §2.11g).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CycleBreak {
    /// No memory across episodes (the paper's automaton).
    None,
    /// Remember hit points; a return within `tol` (m) with no decrease of φ flips the slide
    /// sign once, a second one is a [`Cycle`].
    FlipOnce {
        /// Distance under which two hit points are the same point (m).
        tol: f64,
        /// A contact episode that stays within `tol` of one point for this long (s) is
        /// stalled (e.g. wedged in a crevice, its slide pointing into the other wall): it is
        /// treated as a return with no decrease of φ — the robot backs out along its own
        /// path ([`Breadcrumbs`]) until 2·`tol` from the stall point and slides on away from
        /// it, once; a second stall in the episode is a [`Cycle`].
        stall_time: f64,
        /// How long a sensed normal is remembered across a concave turn by the exit guard's
        /// direction term ([`CornerMemory::direction_term`]; s; 0 = the literal −∇φᵀη).
        corner_memory: f64,
    },
}

impl CycleBreak {
    /// How long the exit guard remembers a sensed normal across a concave turn (s): the
    /// `corner_memory` of [`CycleBreak::FlipOnce`], 0 (the literal −∇φᵀη) without cycle
    /// detection.
    pub fn corner_memory(&self) -> f64 {
        match *self {
            CycleBreak::FlipOnce { corner_memory, .. } => corner_memory,
            CycleBreak::None => 0.0,
        }
    }
}

/// Entries of the hit memory.
pub const HIT_MEMORY: usize = 64;

/// Relative decrease of φ below which a return counts as "no decrease": φ_new ≥ (1 − ε) φ_old
/// (a periodic orbit repeats φ to rounding; a converging one decreases it by much more).
pub const PHI_DECREASE_TOL: f64 = 1e-4;

/// A cycle the supervisor could not break: the run should end (`cycling`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cycle<const D: usize = 2> {
    /// Time of the hit that closed it (s).
    pub t: f64,
    /// The remembered hit point it returned to.
    pub x_hit: VecN<D>,
    /// φ there when first remembered, and now.
    pub phi: (f64, f64),
    /// Hits remembered so far.
    pub hits: usize,
}

/// What [`HitMemory::visit`] decided for a new hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Visit<const D: usize = 2> {
    /// Not a cycle: slide with the proposed sign.
    Keep,
    /// A cycle: slide with this sign instead (the other one than last time here).
    Flip(f64),
    /// A second cycle at the same point, after the flip.
    Cycling(Cycle<D>),
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Entry<const D: usize = 2> {
    x: VecN<D>,
    phi: f64,
    sign: f64,
    flipped: bool,
}

/// The remembered hit points ([`CycleBreak::FlipOnce`]).
#[derive(Clone, Debug)]
pub struct HitMemory<const D: usize = 2> {
    entries: [Entry<D>; HIT_MEMORY],
    len: usize,
    next: usize,
    total: usize,
}

impl<const D: usize> Default for HitMemory<D> {
    fn default() -> Self {
        HitMemory {
            entries: [Entry {
                x: VecN::<D>::zeros(),
                phi: 0.0,
                sign: 0.0,
                flipped: false,
            }; HIT_MEMORY],
            len: 0,
            next: 0,
            total: 0,
        }
    }
}

impl<const D: usize> HitMemory<D> {
    /// Number of hit points held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Hits visited so far (remembered or not).
    pub fn visits(&self) -> usize {
        self.total
    }

    /// True when nothing is remembered.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// A hit at `x` with φ = `phi` at time `t`, whose slide rule proposes `sign`: remembers it
    /// and says whether it closes a cycle (within `tol` of a remembered point with no decrease
    /// of φ).
    ///
    /// ```
    /// use forcenav_control::math::vec2;
    /// use forcenav_control::supervisor::{HitMemory, Visit};
    /// let mut m = HitMemory::default();
    /// assert_eq!(m.visit(0.0, vec2(1.0, 0.0), 2.0, 1.0, 1e-3), Visit::Keep);
    /// // Back at the same point, φ no lower: slide the other way.
    /// assert_eq!(m.visit(9.0, vec2(1.0, 0.0), 2.0, 1.0, 1e-3), Visit::Flip(-1.0));
    /// // And back again: both ways lead here.
    /// assert!(matches!(m.visit(20.0, vec2(1.0, 0.0), 2.0, 1.0, 1e-3), Visit::Cycling(_)));
    /// ```
    pub fn visit(&mut self, t: f64, x: VecN<D>, phi: f64, sign: f64, tol: f64) -> Visit<D> {
        self.total += 1;
        let near = (0..self.len)
            .filter(|&i| (self.entries[i].x - x).norm() <= tol)
            .min_by(|&a, &b| {
                let da = (self.entries[a].x - x).norm();
                let db = (self.entries[b].x - x).norm();
                da.total_cmp(&db)
            });
        let Some(i) = near else {
            self.entries[self.next] = Entry {
                x,
                phi,
                sign,
                flipped: false,
            };
            self.next = (self.next + 1) % HIT_MEMORY;
            self.len = (self.len + 1).min(HIT_MEMORY);
            return Visit::Keep;
        };
        let e = &mut self.entries[i];
        let no_decrease = phi >= e.phi - PHI_DECREASE_TOL * e.phi.abs();
        if !no_decrease {
            // Progress: this is a new visit of a lower level set, not a cycle.
            *e = Entry {
                x,
                phi,
                sign,
                flipped: false,
            };
            return Visit::Keep;
        }
        if e.flipped {
            return Visit::Cycling(Cycle::<D> {
                t,
                x_hit: e.x,
                phi: (e.phi, phi),
                hits: self.total,
            });
        }
        e.flipped = true;
        e.sign = -e.sign;
        Visit::Flip(e.sign)
    }
}

/// Entries of the path memory [`Breadcrumbs`].
pub const BREADCRUMBS: usize = 64;

/// Spacing of the path memory (m): a position is remembered when it is this far from the last
/// one remembered.
pub const BREADCRUMB_SPACING: f64 = 1e-3;

/// The robot's own recent path, one position every [`BREADCRUMB_SPACING`] of travel (a ring
/// of [`BREADCRUMBS`], about 6 cm of path): what a stalled episode backs out along
/// (docs/paper-notes.md §2.11g, "Stalls"). Positions only — the robot's own odometry.
#[derive(Clone, Debug)]
pub struct Breadcrumbs<const D: usize = 2> {
    points: [VecN<D>; BREADCRUMBS],
    len: usize,
    next: usize,
}

impl<const D: usize> Default for Breadcrumbs<D> {
    fn default() -> Self {
        Breadcrumbs {
            points: [VecN::<D>::zeros(); BREADCRUMBS],
            len: 0,
            next: 0,
        }
    }
}

impl<const D: usize> Breadcrumbs<D> {
    /// Remembers `x` when it is at least [`BREADCRUMB_SPACING`] from the newest position held
    /// (or nothing is held).
    pub fn record(&mut self, x: VecN<D>) {
        if let Some(last) = self.back(0) {
            if (x - last).norm() < BREADCRUMB_SPACING {
                return;
            }
        }
        self.points[self.next] = x;
        self.next = (self.next + 1) % BREADCRUMBS;
        self.len = (self.len + 1).min(BREADCRUMBS);
    }

    /// The `k`-th newest position held (0 = the newest), if there is one.
    ///
    /// ```
    /// use forcenav_control::math::vec2;
    /// use forcenav_control::supervisor::Breadcrumbs;
    /// let mut b = Breadcrumbs::default();
    /// b.record(vec2(0.0, 0.0));
    /// b.record(vec2(0.0005, 0.0)); // closer than the spacing: not kept
    /// b.record(vec2(0.002, 0.0));
    /// assert_eq!(b.len(), 2);
    /// assert_eq!(b.back(0), Some(vec2(0.002, 0.0)));
    /// assert_eq!(b.back(1), Some(vec2(0.0, 0.0)));
    /// assert_eq!(b.back(2), None);
    /// ```
    pub fn back(&self, k: usize) -> Option<VecN<D>> {
        (k < self.len).then(|| self.points[(self.next + BREADCRUMBS - 1 - k) % BREADCRUMBS])
    }

    /// Positions held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when nothing is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// Entries of [`CornerMemory`] (at 1 kHz, 128 ms of sensed normals).
pub const CORNER_MEMORY: usize = 128;

/// Smallest turn of the sensed normal toward the slide direction, (η − η_j)·τ, that counts as
/// a concave turn for [`CornerMemory::direction_term`] (about 6°: well above the jitter of a
/// noise-free slide, and of the filtered normal on a flat wall).
pub const CONCAVE_TURN: f64 = 0.1;

/// The normals sensed over the last [`CORNER_MEMORY`] samples, with their times: what keeps
/// the exit guard (33b) from firing at a concave corner while the free law would push the
/// robot straight back into the surface it has just turned off (docs/paper-notes.md §2.11g,
/// "Concave corners"). Only the force sensor's own readings.
#[derive(Clone, Debug)]
pub struct CornerMemory<const D: usize = 2> {
    normals: [(f64, VecN<D>); CORNER_MEMORY],
    len: usize,
    next: usize,
}

impl<const D: usize> Default for CornerMemory<D> {
    fn default() -> Self {
        CornerMemory {
            normals: [(0.0, VecN::<D>::zeros()); CORNER_MEMORY],
            len: 0,
            next: 0,
        }
    }
}

impl<const D: usize> CornerMemory<D> {
    /// Remembers the normal η sensed at time `t`.
    pub fn push(&mut self, t: f64, eta: VecN<D>) {
        self.normals[self.next] = (t, eta);
        self.next = (self.next + 1) % CORNER_MEMORY;
        self.len = (self.len + 1).min(CORNER_MEMORY);
    }

    /// The exit guard's direction term with the corner memory: −∇φ(x)ᵀη for the normal `eta`
    /// in use, or, when larger, −∇φ(x)ᵀη_j for a normal η_j sensed within `memory` seconds
    /// before `t` from which the normal has since turned toward the slide direction `tau` by
    /// more than [`CONCAVE_TURN`] ((η − η_j)ᵀτ > [`CONCAVE_TURN`]: the robot has turned a
    /// concave corner, and the surface before it is still there). `neg_grad` is −∇φ(x).
    ///
    /// ```
    /// use forcenav_control::math::vec2;
    /// use forcenav_control::supervisor::CornerMemory;
    /// let mut m = CornerMemory::default();
    /// // Sliding along +x on a floor (η = −y), into a wall ahead (η = +x): a concave corner.
    /// m.push(0.00, vec2(0.0, -1.0));
    /// let (eta, tau) = (vec2(1.0, 0.0), vec2(0.0, 1.0));
    /// // The goal is down and to the left: −∇φ points away from the wall but into the floor.
    /// let neg_grad = vec2(-0.6, -0.8);
    /// assert!(neg_grad.dot(&eta) < 0.0);
    /// assert_eq!(m.direction_term(0.05, 0.1, eta, tau, neg_grad), 0.8);
    /// // Once the floor's normal is older than the memory, the literal term again.
    /// assert_eq!(m.direction_term(0.2, 0.1, eta, tau, neg_grad), -0.6);
    /// ```
    pub fn direction_term(
        &self,
        t: f64,
        memory: f64,
        eta: VecN<D>,
        tau: VecN<D>,
        neg_grad: VecN<D>,
    ) -> f64 {
        let mut g = neg_grad.dot(&eta);
        for &(tj, ej) in &self.normals[..self.len] {
            if t - tj <= memory + super::TIME_SLACK && (eta - ej).dot(&tau) > CONCAVE_TURN {
                g = g.max(neg_grad.dot(&ej));
            }
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    #[test]
    fn a_return_with_lower_phi_is_progress_not_a_cycle() {
        let mut m = HitMemory::default();
        assert_eq!(m.visit(0.0, vec2(0.0, 0.0), 1.0, 1.0, 1e-3), Visit::Keep);
        assert_eq!(m.visit(1.0, vec2(0.0, 5e-4), 0.9, 1.0, 1e-3), Visit::Keep);
        // Far from it: a new point.
        assert_eq!(m.visit(2.0, vec2(1.0, 0.0), 0.95, -1.0, 1e-3), Visit::Keep);
        assert_eq!(m.len(), 2);
        // Back at the first point at its last φ: flip its last sign.
        assert_eq!(
            m.visit(3.0, vec2(0.0, 0.0), 0.9, 1.0, 1e-3),
            Visit::Flip(-1.0)
        );
        // Progress there resets the flip.
        assert_eq!(m.visit(4.0, vec2(0.0, 0.0), 0.5, 1.0, 1e-3), Visit::Keep);
        assert_eq!(
            m.visit(5.0, vec2(0.0, 0.0), 0.5, 1.0, 1e-3),
            Visit::Flip(-1.0)
        );
        let Visit::Cycling(c) = m.visit(6.0, vec2(0.0, 1e-4), 0.5, 1.0, 1e-3) else {
            panic!("a second return after the flip is a cycle");
        };
        assert_eq!((c.x_hit, c.phi, c.hits), (vec2(0.0, 0.0), (0.5, 0.5), 7));
    }

    #[test]
    fn the_memory_is_a_ring() {
        let mut m = HitMemory::default();
        for k in 0..(HIT_MEMORY + 3) {
            let v = m.visit(k as f64, vec2(k as f64, 0.0), 1.0, 1.0, 1e-3);
            assert_eq!(v, Visit::Keep);
        }
        assert_eq!(m.len(), HIT_MEMORY);
        // The first three were overwritten.
        assert_eq!(m.visit(99.0, vec2(0.0, 0.0), 1.0, 1.0, 1e-3), Visit::Keep);
        assert_eq!(
            m.visit(99.0, vec2(10.0, 0.0), 1.0, 1.0, 1e-3),
            Visit::Flip(-1.0)
        );
    }
}
