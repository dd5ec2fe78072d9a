//! The manipulator's realisation of the task-space law: redundancy resolution (12)–(16).
//!
//! What it is for: the supervisor ([`crate::supervisor`]) decides the mode and the task-space
//! input u_s of the tip — the free law (6) or the contact law (10) — exactly as for the
//! point mass. [`ArmRobot`] is the [`Robot`] that turns that u_s into joint torques for a
//! planar redundant arm (paper Sec. 3.4, analysed in Sec. 5.5, simulated in Sec. 6.2):
//!
//! 1. ẋ_d of (12): u_s integrated at the control rate into a tip reference *velocity*
//!    (instead of resolving accelerations, which builds up joint velocities), restarted from
//!    the measured tip velocity at every mode switch (bumpless transfer, paper-notes);
//! 2. the touched-point memory ([`TouchMemory`]): every tip position where a force is sensed
//!    in contact mode becomes an obstacle point of β;
//! 3. h = K_o ∂β/∂θ of (14), β of (5) over the control points along the links × (known
//!    obstacles ∪ touched points), leaving out the tip and the control points near it;
//! 4. θ̇_d = J†ẋ_d + (I − J†J)h of (13) with a damped pseudoinverse, and
//!    θ̈_d = J†(ẍ_d − J̇θ̇_d) of (15);
//! 5. the computed-torque law 𝒯 = M(θ̈_d + K_vj(θ̇_d − θ̇)) + Cθ̇ + G + Jᵀf of (16), with the
//!    controller's (possibly wrong, Table 3) dynamics model.
//!
//! Everything is preallocated in [`ArmRobot::new`]; [`Robot::command`] allocates nothing.
//!
//! What it is not: it is not the plant (the simulator integrates the true arm), it does not
//! decide modes or guards (the supervisor does), it does not sense link contacts (the arm has
//! a single force sensor at the tip, Sec. 2: a link may press into an obstacle nobody has
//! touched with the tip yet), and it is not a collision checker: control points only make
//! collisions unlikely (Sec. 2, Fig. 13). Its β is not φ's: the navigation field keeps its
//! own fixed obstacle set (paper-notes), the touched points only steer the null space.
//!
//! Deviations from the printed equations, all from paper-notes: (13) is used as printed,
//! without the second v_d τ of (18)/(34) (item 8); ẋ_d restarts at every switch and (13)–(16)
//! also run in free mode with u_s of (6); the tip and the control points within
//! `touch_d` of it are left out of β (the tip is meant to touch, and one zero factor of the
//! product β would cancel the whole gradient).
//!
//! A property of (5)/(14) as printed, kept here: β is a *product*, so ∂β/∂θ carries the
//! factor β itself. With a dense touched-point memory near the links (tens of points per
//! control point, each factor < 1) β underflows toward 0 and h with it — 1000 points 1 cm
//! apart under the arm give β ≈ 1e-117 and ‖h‖ ≈ 1e-115 for K_o = 0.02 (benches/
//! arm_controller.rs). The null-space term is strongest for a few isolated obstacle points.

use std::fmt;

use nalgebra::{DMatrix, DVector};

use crate::arm::{damped_pinv, rnea, ArmData, ArmModel, MAX_LINKS};
use crate::field::KnownObstacle;
use crate::math::{cross, is_finite, Vec2};
use crate::robot::{Robot, TaskState};
use crate::supervisor::{Mode, StepInfo};

/// How the null-space vector h of (14) is built from β of (5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NullSpaceGradient {
    /// h = K_o ∂β/∂θ (literal). β is a product over control points × obstacles: with many
    /// touched points it is tiny (1e-18 for one contact trace along a link) and so is h.
    Product,
    /// h = K_o Σ_c J_cᵀ ∇β_c / max(β_c, 1e-3) = K_o ∂ln β/∂θ (each factor floored at 1e-3):
    /// the same ascent directions, scaled per control point instead of by the whole product.
    Log,
}

/// Joint encoders of an n-link arm (n ≤ [`MAX_LINKS`]); entries ≥ n are ignored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointState {
    /// Number of joints n.
    pub n: usize,
    /// Relative joint angles θ (rad), see [`crate::arm`].
    pub q: [f64; MAX_LINKS],
    /// Joint rates θ̇ (rad/s).
    pub qd: [f64; MAX_LINKS],
}

impl JointState {
    /// A state from slices of equal length n ≤ [`MAX_LINKS`] (the rest zero).
    ///
    /// # Panics
    /// If the lengths differ or exceed [`MAX_LINKS`].
    ///
    /// ```
    /// use forcenav_control::arm_control::JointState;
    /// let s = JointState::new(&[0.1, 0.2, 0.3], &[0.0; 3]);
    /// assert_eq!(s.q(), &[0.1, 0.2, 0.3]);
    /// ```
    pub fn new(q: &[f64], qd: &[f64]) -> Self {
        assert_eq!(q.len(), qd.len(), "q and qd must have the same length");
        assert!(q.len() <= MAX_LINKS, "at most {MAX_LINKS} joints");
        let mut s = JointState {
            n: q.len(),
            q: [0.0; MAX_LINKS],
            qd: [0.0; MAX_LINKS],
        };
        s.q[..q.len()].copy_from_slice(q);
        s.qd[..q.len()].copy_from_slice(qd);
        s
    }

    /// θ, the first n entries.
    pub fn q(&self) -> &[f64] {
        &self.q[..self.n]
    }

    /// θ̇, the first n entries.
    pub fn qd(&self) -> &[f64] {
        &self.qd[..self.n]
    }
}

/// Joint torques 𝒯 of (16) (N·m); entries ≥ n are zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Torques {
    /// Number of joints n.
    pub n: usize,
    /// The torques, base joint first.
    pub tau: [f64; MAX_LINKS],
}

impl Torques {
    /// The first n torques.
    pub fn as_slice(&self) -> &[f64] {
        &self.tau[..self.n]
    }
}

/// Every parameter of the manipulator's redundancy resolution (12)–(16).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmControlConfig {
    /// Control period T (s): ẋ_d of (12) is integrated at this rate.
    pub period: f64,
    /// K_vj of (16) (1/s): the joint-velocity loop gain, 1/ε of the singular perturbation
    /// (34); it must make the joint dynamics faster than the task dynamics (Sec. 5.5).
    pub k_vj: f64,
    /// K_o of (14) (rad/s per unit of ∂β/∂θ); 0 turns the null-space term off.
    pub k_o: f64,
    /// Spacing of the control points along each link (m): points every `spacing` from each
    /// joint, the link's end included, a point at a joint counted once (33 points for the
    /// paper's 0.4/0.3/0.1 m links at 0.025 m, Sec. 6.2).
    pub control_point_spacing: f64,
    /// Thinning distance of the touched-point memory (m), e.g. 0.005; see [`TouchMemory`].
    pub touch_spacing: f64,
    /// Capacity of the touched-point memory (points), fixed when built, e.g. 4096.
    pub touch_capacity: usize,
    /// Influence distance d of a touched point in β (m), e.g. 0.05: each is the paper's
    /// β_co of a point (5).
    pub touch_d: f64,
    /// Known obstacles of the map (terms β_co of (5)); may be empty.
    pub known: Vec<KnownObstacle>,
    /// Maximum damping λ of the damped pseudoinverse J† (m), e.g. 0.05.
    pub pinv_lambda: f64,
    /// σ_min(J) below which the damping starts (m), e.g. 0.05.
    pub pinv_eps: f64,
    /// Force threshold (N): a tip position is remembered as touched in contact mode when
    /// ‖f‖ > f_on (use the supervisor's f_on of G_nc (33a)).
    pub f_on: f64,
    /// Anti-windup of ẋ_d (12) (m/s): ‖ẋ_d − ẋ‖ is clamped to this after each update, so that
    /// a link held by an obstacle the controller cannot sense does not wind the task-space
    /// velocity reference up without bound (the joint torques would grow with it). Inactive
    /// while the arm tracks its reference. `f64::INFINITY` gives the literal integrator.
    pub xd_error_limit: f64,
    /// How h of (14) is formed: the literal K_o ∂β/∂θ, or K_o ∂ln β/∂θ (same direction per
    /// factor, not crushed when β, a product over many touched points, is tiny).
    pub null_space: NullSpaceGradient,
}

impl ArmControlConfig {
    /// Example parameters for the paper's 3R arm at 1 kHz (K_vj = 50/s, K_o = 0.02,
    /// control points every 0.025 m, touched points thinned to 5 mm and felt within 5 cm).
    pub fn example() -> Self {
        ArmControlConfig {
            period: 1e-3,
            k_vj: 50.0,
            k_o: 0.02,
            control_point_spacing: 0.025,
            touch_spacing: 0.005,
            touch_capacity: 4096,
            touch_d: 0.05,
            known: Vec::new(),
            pinv_lambda: 0.05,
            pinv_eps: 0.05,
            f_on: 0.0,
            xd_error_limit: 0.02,
            null_space: NullSpaceGradient::Log,
        }
    }
}

/// What the last [`Robot::command`] of an [`ArmRobot`] computed, for logging.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmStepInfo {
    /// The tip reference velocity ẋ_d of (12) used at this sample (m/s).
    pub xd_dot: Vec2,
    /// θ̇_d of (13) (rad/s), entries ≥ n zero.
    pub qd_des: [f64; MAX_LINKS],
    /// θ̈_d of (15) (rad/s²), entries ≥ n zero.
    pub qdd_des: [f64; MAX_LINKS],
    /// ‖h‖ of (14) (rad/s).
    pub h_norm: f64,
    /// β of (5) over the control points used (1 when no obstacle is felt).
    pub beta: f64,
    /// σ_min of the tip Jacobian J (m); NaN before the first command.
    pub sigma_min: f64,
    /// Number of points in the touched-point memory.
    pub touched: usize,
}

impl ArmStepInfo {
    fn initial() -> Self {
        ArmStepInfo {
            xd_dot: Vec2::zeros(),
            qd_des: [0.0; MAX_LINKS],
            qdd_des: [0.0; MAX_LINKS],
            h_norm: 0.0,
            beta: 1.0,
            sigma_min: f64::NAN,
            touched: 0,
        }
    }
}

const EMPTY: u32 = u32::MAX;

/// The memory of the tip's contact points: a fixed-capacity uniform-grid hash of points in
/// the plane, thinned so that no two are closer than [`spacing`](TouchMemory::spacing).
///
/// - **Storage**: the points in insertion order (at most `capacity`), a chain link per point
///   and a table of bucket heads (a power of two ≥ 2·capacity) indexed by a hash of the grid
///   cell (⌊x/cell⌋, ⌊y/cell⌋). All of it is allocated by [`new`](TouchMemory::new); nothing
///   allocates afterwards (a clone keeps the capacity).
/// - **Query** ([`for_each_within`](TouchMemory::for_each_within)): visits the cells that
///   cover the disk's bounding box and tests each point of their chains — O(1) on average
///   for r ≲ cell; when the box covers more cells than there are points it scans the points
///   instead. Exact: a point is reported iff ‖q − p‖ ≤ r, each once.
/// - **Thinning** ([`insert`](TouchMemory::insert)): a point closer than the spacing to a
///   stored one is not stored.
/// - **When full** (an insert that passes the thinning finds `capacity` points): the spacing
///   is doubled and the memory re-thinned in place — the points are revisited in insertion
///   order and each is kept iff no kept point is closer than the new spacing — repeatedly
///   until there is room; then the new point is stored if it passes the new spacing. Old and
///   new points are treated alike; the memory keeps covering everything touched, coarser.
///
/// ```
/// use forcenav_control::arm_control::TouchMemory;
/// use forcenav_control::math::vec2;
/// let mut m = TouchMemory::new(0.005, 100, 0.05);
/// assert!(m.insert(vec2(0.5, 0.3)));
/// assert!(!m.insert(vec2(0.502, 0.3))); // thinned
/// assert!(m.insert(vec2(0.51, 0.3)));
/// let mut n = 0;
/// m.for_each_within(vec2(0.5, 0.3), 0.02, |_| n += 1);
/// assert_eq!(n, 2);
/// ```
pub struct TouchMemory {
    spacing: f64,
    initial_spacing: f64,
    capacity: usize,
    cell: f64,
    inv_cell: f64,
    mask: usize,
    points: Vec<Vec2>,
    /// Each point's grid cell.
    cells: Vec<(i64, i64)>,
    next: Vec<u32>,
    heads: Vec<u32>,
}

impl Clone for TouchMemory {
    fn clone(&self) -> Self {
        let mut points = Vec::with_capacity(self.capacity);
        points.extend_from_slice(&self.points);
        TouchMemory {
            spacing: self.spacing,
            initial_spacing: self.initial_spacing,
            capacity: self.capacity,
            cell: self.cell,
            inv_cell: self.inv_cell,
            mask: self.mask,
            points,
            cells: self.cells.clone(),
            next: self.next.clone(),
            heads: self.heads.clone(),
        }
    }
}

impl fmt::Debug for TouchMemory {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TouchMemory")
            .field("len", &self.points.len())
            .field("capacity", &self.capacity)
            .field("spacing", &self.spacing)
            .field("cell", &self.cell)
            .finish_non_exhaustive()
    }
}

impl TouchMemory {
    /// An empty memory thinned to `spacing` (m), holding at most `capacity` points, over a
    /// grid of square cells of side `cell` (m; best about the usual query radius).
    ///
    /// # Panics
    /// If `spacing` or `cell` is not positive and finite, or `capacity` ≥ 2³¹.
    pub fn new(spacing: f64, capacity: usize, cell: f64) -> Self {
        assert!(
            spacing.is_finite() && spacing > 0.0,
            "the touched-point spacing must be positive and finite, not {spacing}"
        );
        assert!(
            cell.is_finite() && cell > 0.0,
            "the grid cell must be positive and finite, not {cell}"
        );
        assert!(capacity < (1 << 31), "capacity {capacity} too large");
        let buckets = (2 * capacity).max(8).next_power_of_two();
        TouchMemory {
            spacing,
            initial_spacing: spacing,
            capacity,
            cell,
            inv_cell: 1.0 / cell,
            mask: buckets - 1,
            points: Vec::with_capacity(capacity),
            cells: vec![(0, 0); capacity],
            next: vec![EMPTY; capacity],
            heads: vec![EMPTY; buckets],
        }
    }

    /// Stores `p` unless a stored point is closer than the spacing (or `p` is not finite, or
    /// the capacity is 0). When the memory is full, doubles the spacing and re-thins first
    /// (see the type's doc). Returns whether `p` was stored. Allocates nothing.
    pub fn insert(&mut self, p: Vec2) -> bool {
        if !is_finite(p) || self.capacity == 0 || self.any_closer(p, self.spacing) {
            return false;
        }
        while self.points.len() >= self.capacity {
            self.spacing *= 2.0;
            self.rethin();
            if self.any_closer(p, self.spacing) {
                return false;
            }
        }
        let k = self.points.len();
        self.points.push(p); // within the capacity reserved by `new`: no allocation
        self.link(k);
        true
    }

    /// Number of stored points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when no point is stored.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The current thinning distance (m): the initial one × 2^(number of re-thinnings).
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The fixed capacity.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The grid's cell size (m).
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// Calls `f` once for every stored point q with ‖q − p‖ ≤ r (none if p or r is not
    /// finite-comparable). O(1) on average for r ≲ cell; allocates nothing.
    pub fn for_each_within(&self, p: Vec2, r: f64, mut f: impl FnMut(Vec2)) {
        let r2 = r * r;
        self.visit(p, r, |q| {
            if (q - p).norm_squared() <= r2 {
                f(q);
            }
            true
        });
    }

    /// The stored points, in insertion order (re-thinning keeps the order of the kept ones).
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// Forgets every point and restores the initial spacing (allocates nothing).
    pub fn clear(&mut self) {
        self.points.clear();
        self.heads.fill(EMPTY);
        self.spacing = self.initial_spacing;
    }

    #[inline]
    fn cell_of(&self, v: f64) -> i64 {
        (v * self.inv_cell).floor() as i64
    }

    #[inline]
    fn bucket(&self, ix: i64, iy: i64) -> usize {
        let mut h = (ix as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (iy as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        h ^= h >> 29;
        h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h ^= h >> 32;
        (h as usize) & self.mask
    }

    fn link(&mut self, k: usize) {
        let p = self.points[k];
        let c = (self.cell_of(p.x), self.cell_of(p.y));
        let b = self.bucket(c.0, c.1);
        self.cells[k] = c;
        self.next[k] = self.heads[b];
        self.heads[b] = k as u32;
    }

    /// True when a stored point is strictly closer than `r` to `p`.
    fn any_closer(&self, p: Vec2, r: f64) -> bool {
        let r2 = r * r;
        let mut found = false;
        self.visit(p, r, |q| {
            found = (q - p).norm_squared() < r2;
            !found
        });
        found
    }

    /// Calls `f` on every candidate within the bounding box of the disk (p, r), each once,
    /// until `f` returns false.
    fn visit(&self, p: Vec2, r: f64, mut f: impl FnMut(Vec2) -> bool) {
        if self.points.is_empty() || !is_finite(p) || r.is_nan() || r < 0.0 {
            return;
        }
        let scan = |f: &mut dyn FnMut(Vec2) -> bool| {
            for &q in &self.points {
                if !f(q) {
                    return;
                }
            }
        };
        if !r.is_finite() {
            scan(&mut f);
            return;
        }
        // Pad the box so that rounding in p ± r can never drop a point on the circle.
        let pad = 1e-9 * (1.0 + p.x.abs().max(p.y.abs()) + r);
        let (x0, x1) = (self.cell_of(p.x - r - pad), self.cell_of(p.x + r + pad));
        let (y0, y1) = (self.cell_of(p.y - r - pad), self.cell_of(p.y + r + pad));
        let nx = (x1.saturating_sub(x0) as u64).saturating_add(1);
        let ny = (y1.saturating_sub(y0) as u64).saturating_add(1);
        if nx.saturating_mul(ny) > self.points.len() as u64 {
            scan(&mut f);
            return;
        }
        for ix in x0..=x1 {
            for iy in y0..=y1 {
                let mut k = self.heads[self.bucket(ix, iy)];
                while k != EMPTY {
                    let i = k as usize;
                    // Other cells may share the bucket: report each point from its own cell.
                    if self.cells[i] == (ix, iy) && !f(self.points[i]) {
                        return;
                    }
                    k = self.next[i];
                }
            }
        }
    }

    /// Re-thins in place at the current spacing, keeping the insertion order.
    fn rethin(&mut self) {
        self.heads.fill(EMPTY);
        let len = self.points.len();
        let mut kept = 0;
        for k in 0..len {
            let p = self.points[k];
            // The grid holds exactly the kept points 0..kept.
            if !self.any_closer(p, self.spacing) {
                self.points[kept] = p;
                self.link(kept);
                kept += 1;
            }
        }
        self.points.truncate(kept);
    }
}

/// The control points of `model` every `spacing` along each link, as (link, s): from each
/// joint s = 0, spacing, 2·spacing, … below the link's length, then its end s = l; a joint
/// is listed once, as the end of the link before it (the base point is the first entry, the
/// tip the last).
///
/// # Panics
/// If `spacing` is not positive and finite.
pub fn control_points(model: &ArmModel, spacing: f64) -> Vec<(usize, f64)> {
    assert!(
        spacing.is_finite() && spacing > 0.0,
        "the control-point spacing must be positive and finite, not {spacing}"
    );
    let mut out = Vec::new();
    for (i, l) in model.links().iter().enumerate() {
        let first = if i == 0 { 0 } else { 1 };
        let mut k = first;
        loop {
            let s = k as f64 * spacing;
            // A point within a hair of the end is the end.
            if s >= l.length - 1e-9 * l.length {
                break;
            }
            out.push((i, s));
            k += 1;
        }
        out.push((i, l.length));
    }
    out
}

/// The eigenvalues (λ_min, λ_max) of the task-space inertia Λ = (J M⁻¹ Jᵀ)⁻¹ (kg) at `q`,
/// with J the tip Jacobian of `kinematics` and M the joint inertia of `dynamics` — the tip
/// inertia the computed-torque law (16) believes in. None where J M⁻¹ Jᵀ is singular.
/// Allocates (not for the control loop).
pub fn task_inertia_eigenvalues(
    kinematics: &ArmModel,
    dynamics: &ArmModel,
    q: &[f64],
) -> Option<(f64, f64)> {
    let n = kinematics.n_links();
    assert_eq!(dynamics.n_links(), n, "models of different arms");
    let mut data = ArmData::new(dynamics);
    let m = crate::arm::crba(dynamics, &mut data, q).clone();
    let mut j = DMatrix::zeros(2, n);
    kinematics.tip_jacobian_into(q, &mut j);
    let chol = m.cholesky()?;
    let minv_jt = chol.solve(&j.transpose());
    let a = &j * minv_jt; // J M⁻¹ Jᵀ, 2×2 symmetric
    let (a00, a01, a11) = (a[(0, 0)], 0.5 * (a[(0, 1)] + a[(1, 0)]), a[(1, 1)]);
    let mean = 0.5 * (a00 + a11);
    let r = (0.25 * (a00 - a11) * (a00 - a11) + a01 * a01).sqrt();
    let ev_max = mean + r;
    let ev_min = (a00 * a11 - a01 * a01) / ev_max;
    if !(ev_min > 0.0 && ev_max.is_finite()) {
        return None;
    }
    Some((1.0 / ev_max, 1.0 / ev_min))
}

/// Bounds of the eigenvalues of Λ over a coarse sample of configurations: θ₁ = 0 (Λ's
/// eigenvalues do not depend on the base angle) and θ₂…θₙ on a Kronecker sequence of 2048
/// points in [−π, π)^(n−1), keeping those with σ_min(J) ≥ `eps` — the region where the
/// damped pseudoinverse is exact, so that (2) holds. (0, ∞) when none qualifies (n = 1).
fn sampled_inertia_bounds(kinematics: &ArmModel, dynamics: &ArmModel, eps: f64) -> (f64, f64) {
    const SAMPLES: usize = 2048;
    let n = kinematics.n_links();
    let mut q = vec![0.0; n];
    let mut j = DMatrix::zeros(2, n);
    let mut p = DMatrix::zeros(n, 2);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    // Irrational steps: fractional parts of √(prime).
    const PRIMES: [f64; 19] = [
        2.0, 3.0, 5.0, 7.0, 11.0, 13.0, 17.0, 19.0, 23.0, 29.0, 31.0, 37.0, 41.0, 43.0, 47.0, 53.0,
        59.0, 61.0, 67.0,
    ];
    let sample = |k: usize, q: &mut [f64]| {
        for (i, qi) in q.iter_mut().enumerate().skip(1) {
            let a = PRIMES[i - 1].sqrt().fract();
            let u = (0.5 + k as f64 * a).fract();
            *qi = -std::f64::consts::PI + 2.0 * std::f64::consts::PI * u;
        }
    };
    for k in 0..SAMPLES {
        sample(k, &mut q);
        kinematics.tip_jacobian_into(&q, &mut j);
        if damped_pinv(&j, 0.0, 0.0, &mut p).sigma_min < eps {
            continue;
        }
        if let Some((a, b)) = task_inertia_eigenvalues(kinematics, dynamics, &q) {
            lo = lo.min(a);
            hi = hi.max(b);
        }
    }
    if lo.is_finite() {
        (lo, hi)
    } else {
        (0.0, f64::INFINITY)
    }
}

/// The redundant manipulator as a [`Robot`]: the realisation (12)–(16) of the supervisor's
/// task-space input u_s for the tip (module doc).
///
/// ```
/// use forcenav_control::arm::{paper_3r, paper_3r_start};
/// use forcenav_control::arm_control::{ArmControlConfig, ArmRobot, JointState};
/// use forcenav_control::controller::Controller;
/// use forcenav_control::field::Field;
/// use forcenav_control::math::vec2;
/// use forcenav_control::supervisor::SupervisorConfig;
///
/// let robot = ArmRobot::new(paper_3r(), paper_3r(), ArmControlConfig::example());
/// assert_eq!(robot.control_points().len(), 33);
/// let field = Field::quadratic(vec2(0.375, 0.6), 1.0);
/// let mut ctl = Controller::new(robot, field, SupervisorConfig::example());
/// let state = JointState::new(&paper_3r_start(), &[0.0; 3]);
/// let tau = ctl.step(0.0, &state, vec2(0.0, 0.0)); // joint torques (N·m)
/// assert_eq!(tau.n, 3);
/// ```
#[derive(Clone, Debug)]
pub struct ArmRobot {
    kin: ArmModel,
    dynm: ArmModel,
    cfg: ArmControlConfig,
    n: usize,
    points: Vec<(usize, f64)>,
    touch: TouchMemory,
    data: ArmData,
    /// Tip Jacobian J (2×n, kinematics model).
    jac: DMatrix<f64>,
    /// Damped pseudoinverse J† (n×2).
    pinv: DMatrix<f64>,
    /// Joint positions o₀ … oₙ (oₙ the tip), kinematics model.
    joints: Vec<Vec2>,
    /// ∂β/∂θ (n).
    dbeta: DVector<f64>,
    /// θ̇_d (n).
    qd_des: DVector<f64>,
    /// θ̈_d (n).
    qdd_des: DVector<f64>,
    /// θ̈_d + K_vj(θ̇_d − θ̇) (n).
    acc: DVector<f64>,
    xd_dot: Vec2,
    started: bool,
    bounds: (f64, f64),
    last: ArmStepInfo,
}

impl ArmRobot {
    /// Builds the controller's side of the arm.
    ///
    /// `kinematics`: the geometry the controller uses for the tip position, J, J̇θ̇ and the
    /// control points (nominal unless a scenario says otherwise); `dynamics`: the
    /// computed-torque model (M, C, G) of (16), possibly with Table 3 errors
    /// ([`ArmModel::scaled`]). Jᵀf uses the kinematics' J.
    ///
    /// Also computes [`Robot::inertia_bounds`] over a coarse sample of configurations (see
    /// [`ArmRobot::set_inertia_bounds`]). Allocates every workspace; nothing allocates later.
    ///
    /// # Panics
    /// If the two models have different numbers of links, or a parameter is out of range
    /// (period, spacings and cell not positive and finite; gains, damping, thresholds and
    /// `touch_d` negative or not finite).
    pub fn new(kinematics: ArmModel, dynamics: ArmModel, cfg: ArmControlConfig) -> Self {
        let n = kinematics.n_links();
        assert_eq!(
            dynamics.n_links(),
            n,
            "the kinematics model has {n} links, the dynamics model {}",
            dynamics.n_links()
        );
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        assert!(pos(cfg.period), "period = {}", cfg.period);
        for (name, v) in [
            ("k_vj", cfg.k_vj),
            ("k_o", cfg.k_o),
            ("touch_d", cfg.touch_d),
            ("pinv_lambda", cfg.pinv_lambda),
            ("pinv_eps", cfg.pinv_eps),
            ("f_on", cfg.f_on),
        ] {
            assert!(nonneg(v), "{name} = {v}, but it must be finite and ≥ 0");
        }
        let points = control_points(&kinematics, cfg.control_point_spacing);
        // Cells of d/2: a query of radius d visits 3×3 to 5×5 cells, about twice the disk's
        // area in candidates.
        let touch = TouchMemory::new(
            cfg.touch_spacing,
            cfg.touch_capacity,
            (0.5 * cfg.touch_d).max(cfg.touch_spacing),
        );
        let bounds = sampled_inertia_bounds(&kinematics, &dynamics, cfg.pinv_eps);
        ArmRobot {
            data: ArmData::new(&dynamics),
            kin: kinematics,
            dynm: dynamics,
            cfg,
            n,
            points,
            touch,
            jac: DMatrix::zeros(2, n),
            pinv: DMatrix::zeros(n, 2),
            joints: vec![Vec2::zeros(); n + 1],
            dbeta: DVector::zeros(n),
            qd_des: DVector::zeros(n),
            qdd_des: DVector::zeros(n),
            acc: DVector::zeros(n),
            xd_dot: Vec2::zeros(),
            started: false,
            bounds,
            last: ArmStepInfo::initial(),
        }
    }

    /// The control points (link, s) of β (5): s metres from joint `link` (0-based) along it.
    /// The tip is the last one.
    pub fn control_points(&self) -> &[(usize, f64)] {
        &self.points
    }

    /// The touched-point memory (tip positions where a force was sensed in contact mode).
    pub fn touched(&self) -> &TouchMemory {
        &self.touch
    }

    /// The touched-point memory, mutable: to seed it from a prior run or a replay.
    pub fn touched_mut(&mut self) -> &mut TouchMemory {
        &mut self.touch
    }

    /// What the last [`Robot::command`] computed.
    pub fn last(&self) -> &ArmStepInfo {
        &self.last
    }

    /// The kinematics model (tip, J, control points).
    pub fn kinematics(&self) -> &ArmModel {
        &self.kin
    }

    /// The computed-torque model (M, C, G of (16)).
    pub fn dynamics(&self) -> &ArmModel {
        &self.dynm
    }

    /// The configuration.
    pub fn config(&self) -> &ArmControlConfig {
        &self.cfg
    }

    /// Overrides the eigenvalue bounds of the task-space inertia Λ that
    /// [`Robot::inertia_bounds`] reports (kg). By default [`ArmRobot::new`] takes them over
    /// a coarse sample of configurations: θ₁ = 0 (the eigenvalues do not depend on the base
    /// angle), θ₂…θₙ on 2048 quasi-random points of [−π, π)^(n−1), keeping those with
    /// σ_min(J) ≥ `pinv_eps` (near singularities Λ is unbounded); (0, ∞) when none
    /// qualifies. Use [`task_inertia_eigenvalues`] for the values at one configuration (e.g.
    /// the start). Only the strict speed test of (30)/(33b) uses them.
    pub fn set_inertia_bounds(&mut self, bounds: (f64, f64)) {
        self.bounds = bounds;
    }

    /// β of (5) at `q` over the control points except the tip and those within `touch_d` of
    /// it, × (known obstacles ∪ touched points within `touch_d`); ∂β/∂θ into `self.dbeta`
    /// by the product rule, ∂β/∂θ = Σ_c (Π_{c′≠c} β_c′) J_cᵀ ∇β_c (no division: a zero
    /// factor is fine).
    fn beta_gradient(&mut self, q: &[f64]) -> f64 {
        let ArmRobot {
            kin,
            cfg,
            points,
            touch,
            joints,
            dbeta,
            ..
        } = self;
        kin.joint_positions_into(q, joints);
        let tip = joints[joints.len() - 1];
        let near = cfg.touch_d * (1.0 + 1e-9);
        let near2 = near * near;
        let d = cfg.touch_d;
        let mut beta = 1.0;
        dbeta.fill(0.0);
        let last = points.len() - 1;
        for &(link, s) in &points[..last] {
            let (o0, o1) = (joints[link], joints[link + 1]);
            let x = o0 + (s / kin.links()[link].length) * (o1 - o0);
            if (x - tip).norm_squared() <= near2 {
                continue;
            }
            // β_c = Π_o β_co(x) and its gradient in x.
            let mut bc = 1.0;
            let mut gc = Vec2::zeros();
            let mut mul = |(b, g): (f64, Vec2)| {
                gc = gc * b + g * bc;
                bc *= b;
            };
            for o in &cfg.known {
                mul(o.beta(x));
            }
            if d > 0.0 {
                touch.for_each_within(x, d, |p| {
                    mul(KnownObstacle::Point { center: p, d }.beta(x));
                });
            }
            if bc == 1.0 && gc == Vec2::zeros() {
                continue;
            }
            if cfg.null_space == NullSpaceGradient::Log {
                // ∂ln β/∂θ = Σ_c J_cᵀ ∇β_c/β_c, each β_c floored at 1e-3.
                let gl = gc / bc.max(1e-3);
                for (j, db) in dbeta.iter_mut().enumerate().take(link + 1) {
                    *db += cross(x - joints[j], gl);
                }
                beta *= bc;
                continue;
            }
            // J_cᵀ∇β_c: column j of J_c is R(90°)(x_c − o_j) for j ≤ link, zero beyond.
            for (j, db) in dbeta.iter_mut().enumerate() {
                let g = if j <= link {
                    cross(x - joints[j], gc)
                } else {
                    0.0
                };
                *db = *db * bc + beta * g;
            }
            beta *= bc;
        }
        beta
    }
}

/// θ̇_d of (13): J†ẋ_d + (I − J†J)h, computed as h + J†(ẋ_d − J h), into `out`.
fn resolve(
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

impl Robot for ArmRobot {
    type State = JointState;
    type Command = Torques;

    /// The tip's position and velocity J(θ)θ̇, from the kinematics model.
    fn task_state(&self, state: &JointState) -> TaskState {
        let n = self.n;
        assert_eq!(state.n, n, "a {}-joint state for a {n}-link arm", state.n);
        let (q, qd) = (state.q(), state.qd());
        let last = n - 1;
        let l = self.kin.links()[last].length;
        TaskState {
            x: self.kin.tip_position(q),
            v: self.kin.point_velocity(q, qd, last, l),
        }
    }

    /// Eigenvalue bounds of the task-space inertia Λ = (J M⁻¹ Jᵀ)⁻¹ of the dynamics model
    /// with the kinematics' J, over the sample described at [`ArmRobot::set_inertia_bounds`]
    /// (or as set there).
    fn inertia_bounds(&self) -> (f64, f64) {
        self.bounds
    }

    /// One control sample: (12) → touched points → (14) → (13), (15) → (16). Allocates
    /// nothing.
    ///
    /// # Panics
    /// If `state.n` is not the arm's number of links.
    fn command(&mut self, _t: f64, state: &JointState, info: &StepInfo, f: Vec2) -> Torques {
        let n = self.n;
        assert_eq!(state.n, n, "a {}-joint state for a {n}-link arm", state.n);
        let (q, qd) = (state.q(), state.qd());
        let cfg = &self.cfg;

        // Tip Jacobian, measured tip velocity.
        self.kin.tip_jacobian_into(q, &mut self.jac);
        let mut v = Vec2::zeros();
        for (k, w) in qd.iter().enumerate() {
            v.x += self.jac[(0, k)] * w;
            v.y += self.jac[(1, k)] * w;
        }

        // (12): ẋ_d restarts from the measured ẋ at the first sample and at every switch
        // (bumpless transfer); the value at t_k is used at t_k, then integrated forward:
        // ẋ_d(t_{k+1}) = ẋ_d(t_k) + u_s(t_k)·T. ẍ_d = u_s.
        if !self.started || info.transition.is_some() {
            self.xd_dot = v;
            self.started = true;
        }
        let xd = self.xd_dot;
        let xdd = info.u_s;
        self.xd_dot += xdd * cfg.period;
        let e = self.xd_dot - v;
        let en = e.norm();
        if en > cfg.xd_error_limit {
            self.xd_dot = v + e * (cfg.xd_error_limit / en);
        }

        // Touched points: the tip, while a force is sensed in contact mode.
        let fnorm = f.norm();
        if info.mode == Mode::Contact && fnorm > cfg.f_on && fnorm > 0.0 {
            let tip = self.kin.tip_position(q);
            self.touch.insert(tip);
        }

        // (14): h = K_o ∂β/∂θ (kept in dbeta, scaled in place).
        let beta = self.beta_gradient(q);
        let k_o = self.cfg.k_o;
        self.dbeta.iter_mut().for_each(|g| *g *= k_o);
        let h_norm = self.dbeta.norm();

        // (13) with the damped pseudoinverse.
        let pinfo = damped_pinv(
            &self.jac,
            self.cfg.pinv_lambda,
            self.cfg.pinv_eps,
            &mut self.pinv,
        );
        resolve(&self.jac, &self.pinv, xd, &self.dbeta, &mut self.qd_des);

        // (15): θ̈_d = J†(ẍ_d − J̇θ̇_d), J̇θ̇_d the tip's J̇ evaluated with velocity θ̇_d.
        let jdot = self.kin.tip_jdot_qd(q, self.qd_des.as_slice());
        let r = xdd - jdot;
        for k in 0..n {
            self.qdd_des[k] = self.pinv[(k, 0)] * r.x + self.pinv[(k, 1)] * r.y;
        }

        // (16): 𝒯 = M(θ̈_d + K_vj(θ̇_d − θ̇)) + Cθ̇ + G + Jᵀf, the first three by RNEA of the
        // dynamics model (= M a + C(θ, θ̇)θ̇ + G in one O(n) pass).
        let k_vj = self.cfg.k_vj;
        for (k, w) in qd.iter().enumerate() {
            self.acc[k] = self.qdd_des[k] + k_vj * (self.qd_des[k] - w);
        }
        let tau_v = rnea(&self.dynm, &mut self.data, q, qd, self.acc.as_slice());
        let mut out = Torques {
            n,
            tau: [0.0; MAX_LINKS],
        };
        for k in 0..n {
            out.tau[k] = tau_v[k] + self.jac[(0, k)] * f.x + self.jac[(1, k)] * f.y;
        }

        let mut last = ArmStepInfo::initial();
        last.xd_dot = xd;
        last.qd_des[..n].copy_from_slice(self.qd_des.as_slice());
        last.qdd_des[..n].copy_from_slice(self.qdd_des.as_slice());
        last.h_norm = h_norm;
        last.beta = beta;
        last.sigma_min = pinfo.sigma_min;
        last.touched = self.touch.len();
        self.last = last;
        out
    }

    /// Clears ẋ_d (the next command restarts it from the measured velocity) and the
    /// touched-point memory (back to its initial spacing).
    fn reset(&mut self) {
        self.xd_dot = Vec2::zeros();
        self.started = false;
        self.touch.clear();
        self.last = ArmStepInfo::initial();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{crba, forward_dynamics, nonlinear_effects, paper_3r, paper_3r_start};
    use crate::controller::Controller;
    use crate::field::Field;
    use crate::math::vec2;
    use crate::supervisor::{GuardTerms, SupervisorConfig, Transition};
    use proptest::prelude::*;

    fn step_info(mode: Mode, u_s: Vec2, transition: Option<Transition>) -> StepInfo {
        StepInfo {
            mode,
            transition,
            phi: 0.0,
            grad: Vec2::zeros(),
            force: 0.0,
            eta: Vec2::new(f64::NAN, f64::NAN),
            tau: Vec2::zeros(),
            integral: 0.0,
            guards: GuardTerms {
                g_force: 0.0,
                g_phi: f64::NAN,
                g_dir: f64::NAN,
                g_speed: f64::NAN,
            },
            u_s,
            curvature_accel: 0.0,
            armed: true,
        }
    }

    fn paper_robot(cfg: ArmControlConfig) -> ArmRobot {
        ArmRobot::new(paper_3r(), paper_3r(), cfg)
    }

    /// SplitMix64 for deterministic samples.
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    #[test]
    fn paper_arm_has_33_control_points_sharing_the_joints() {
        let model = paper_3r();
        let pts = control_points(&model, 0.025);
        assert_eq!(pts.len(), 33);
        let q = paper_3r_start();
        let pos: Vec<Vec2> = pts
            .iter()
            .map(|&(l, s)| model.point_on_link(&q, l, s))
            .collect();
        // Distinct.
        for i in 0..pos.len() {
            for j in 0..i {
                assert!(
                    (pos[i] - pos[j]).norm() > 0.02,
                    "points {i} and {j} coincide"
                );
            }
        }
        // Spacing 0.025 along each link, both ends included.
        for (link, len) in [0.4, 0.3, 0.1].into_iter().enumerate() {
            let mut s: Vec<f64> = pts.iter().filter(|p| p.0 == link).map(|p| p.1).collect();
            if link > 0 {
                s.insert(0, 0.0); // the joint, listed as the end of the link before
            }
            assert!((s[s.len() - 1] - len).abs() < 1e-15);
            for w in s.windows(2) {
                assert!((w[1] - w[0] - 0.025).abs() < 1e-12, "{s:?}");
            }
        }
        // The joints appear once each (as ends of links 0 and 1), the base and tip too.
        let mut joints = vec![Vec2::zeros(); 4];
        model.joint_positions_into(&q, &mut joints);
        for o in &joints {
            let k = pos.iter().filter(|p| (*p - o).norm() < 1e-12).count();
            assert_eq!(k, 1, "joint {o}");
        }
        assert_eq!(pts[0], (0, 0.0));
        assert_eq!(*pts.last().unwrap(), (2, 0.1));
        assert!((*pos.last().unwrap() - model.tip_position(&q)).norm() < 1e-15);
        // A spacing that does not divide the length still ends at the end.
        let pts = control_points(&model, 0.07);
        let l0: Vec<f64> = pts.iter().filter(|p| p.0 == 0).map(|p| p.1).collect();
        assert_eq!(l0.len(), 7);
        assert_eq!(*l0.last().unwrap(), 0.4);
    }

    /// A robot with known points and touched points near the links of the start pose.
    #[test]
    fn log_null_space_is_the_gradient_of_ln_beta() {
        // With one touched point near the arm, ∂ln β/∂θ = ∂β/∂θ / β (one factor, β > 1e-3).
        let mut lit = obstacle_robot(1.0);
        let mut log = obstacle_robot(1.0);
        log.cfg.null_space = NullSpaceGradient::Log;
        let q = paper_3r_start();
        let b = lit.beta_gradient(&q);
        let g_lit = lit.dbeta.clone();
        log.beta_gradient(&q);
        let g_log = log.dbeta.clone();
        assert!(b > 1e-3 && b < 1.0, "β = {b}");
        // Per control point the log form divides by β_c, not by the whole product, so compare
        // directions: both ascend β.
        assert!(g_lit.dot(&g_log) > 0.0);
    }

    fn obstacle_robot(k_o: f64) -> ArmRobot {
        let model = paper_3r();
        let q = paper_3r_start();
        let mut cfg = ArmControlConfig::example();
        cfg.k_o = k_o;
        // The literal (14): these tests check ∂β/∂θ itself.
        cfg.null_space = NullSpaceGradient::Product;
        // Known obstacles beside link 1 and link 2.
        let p1 = model.point_on_link(&q, 0, 0.22) + vec2(0.02, -0.01);
        let p2 = model.point_on_link(&q, 1, 0.15) + vec2(-0.015, -0.02);
        cfg.known = vec![
            KnownObstacle::Point {
                center: p1,
                d: 0.06,
            },
            KnownObstacle::Disk {
                center: p2 + vec2(-0.03, -0.03),
                radius: 0.02,
                d: 0.04,
            },
        ];
        let mut r = paper_robot(cfg);
        // Touched points near link 2's middle and near link 1's end.
        let a = model.point_on_link(&q, 1, 0.2) + vec2(0.01, 0.025);
        for k in 0..8 {
            assert!(r.touched_mut().insert(a + vec2(0.006 * k as f64, 0.0)));
        }
        let b = model.point_on_link(&q, 0, 0.35) + vec2(-0.02, 0.01);
        assert!(r.touched_mut().insert(b));
        r
    }

    #[test]
    fn beta_gradient_matches_central_differences() {
        let mut r = obstacle_robot(1.0);
        let q0 = paper_3r_start();
        let mut rng = Rng(11);
        let mut checked = 0;
        for trial in 0..40 {
            let mut q = q0;
            if trial > 0 {
                for qi in q.iter_mut() {
                    *qi += rng.uniform(-0.08, 0.08);
                }
            }
            let beta = r.beta_gradient(&q);
            let g = r.dbeta.clone();
            if beta == 1.0 {
                continue;
            }
            assert!((0.0..1.0).contains(&beta));
            let h = 1e-6;
            let mut fd = DVector::zeros(3);
            for k in 0..3 {
                let (mut qp, mut qm) = (q, q);
                qp[k] += h;
                qm[k] -= h;
                fd[k] = (r.beta_gradient(&qp) - r.beta_gradient(&qm)) / (2.0 * h);
            }
            let err = (&g - &fd).norm();
            assert!(
                err <= 1e-6 * fd.norm().max(1.0),
                "q = {q:?}: analytic {g} vs central {fd}"
            );
            if g.norm() > 1e-2 {
                checked += 1;
            }
        }
        assert!(
            checked >= 20,
            "only {checked} configurations felt an obstacle"
        );
    }

    #[test]
    fn tip_and_control_points_near_it_are_left_out_of_beta() {
        let model = paper_3r();
        let q = paper_3r_start();
        let mut r = paper_robot(ArmControlConfig::example());
        // Touched points at the tip, just beyond it and beside it: no effect (the control
        // points of link 3 within 5 cm of the tip are left out, the others are too far).
        let tip = model.tip_position(&q);
        let e3 = (tip - model.point_on_link(&q, 2, 0.0)) / 0.1;
        assert!(r.touched_mut().insert(tip));
        assert!(r.touched_mut().insert(tip + 0.02 * e3));
        assert!(r.touched_mut().insert(tip + 0.03 * crate::math::rot90(e3)));
        let beta = r.beta_gradient(&q);
        assert_eq!(beta, 1.0);
        assert_eq!(r.dbeta.norm(), 0.0);
        // One near the wrist joint (link 2's end, 10 cm from the tip) is felt.
        r.touched_mut()
            .insert(model.point_on_link(&q, 1, 0.3) + vec2(0.0, 0.02));
        let beta = r.beta_gradient(&q);
        assert!(beta < 1.0 && r.dbeta.norm() > 0.0);
    }

    #[test]
    fn resolved_rates_track_the_reference_and_the_null_space_is_invisible() {
        let model = paper_3r();
        let mut j = DMatrix::zeros(2, 3);
        let mut p = DMatrix::zeros(3, 2);
        let mut out = DVector::zeros(3);
        let mut rng = Rng(3);
        let mut tested = 0;
        for _ in 0..200 {
            let q = [
                rng.uniform(-3.0, 3.0),
                rng.uniform(-3.0, 3.0),
                rng.uniform(-3.0, 3.0),
            ];
            model.tip_jacobian_into(&q, &mut j);
            let info = damped_pinv(&j, 0.05, 0.05, &mut p);
            if info.sigma_min <= 0.05 {
                continue;
            }
            let h = DVector::from_fn(3, |_, _| rng.uniform(-2.0, 2.0));
            // The null-space part alone: J (I − J†J) h = 0.
            resolve(&j, &p, Vec2::zeros(), &h, &mut out);
            let jn = &j * &out;
            assert!(jn.norm() < 1e-9, "J(I − J†J)h = {jn}");
            // J θ̇_d = ẋ_d.
            let xd = vec2(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
            resolve(&j, &p, xd, &h, &mut out);
            let v = &j * &out;
            assert!((v[0] - xd.x).abs() < 1e-9 && (v[1] - xd.y).abs() < 1e-9);
            // Same as the printed form J†ẋ_d + (I − J†J)h.
            let printed = &p * DVector::from_column_slice(&[xd.x, xd.y])
                + (DMatrix::identity(3, 3) - &p * &j) * &h;
            assert!((printed - &out).norm() < 1e-12);
            tested += 1;
        }
        assert!(tested > 100);

        // Through `command`, with obstacles felt (h ≠ 0).
        let mut r = obstacle_robot(0.05);
        let q = paper_3r_start();
        let s = JointState::new(&q, &[0.1, -0.2, 0.3]);
        let info = step_info(Mode::Free, vec2(0.3, -0.1), None);
        r.command(0.0, &s, &info, Vec2::zeros());
        let last = *r.last();
        assert!(last.h_norm > 1e-3, "h = {}", last.h_norm);
        assert!(last.sigma_min > 0.05);
        model.tip_jacobian_into(&q, &mut j);
        let qd_des = DVector::from_column_slice(&last.qd_des[..3]);
        let v = &j * qd_des;
        assert!((v[0] - last.xd_dot.x).abs() < 1e-9 && (v[1] - last.xd_dot.y).abs() < 1e-9);
    }

    #[test]
    fn bumpless_restart_integration_and_force_feedforward() {
        let model = paper_3r();
        let q = paper_3r_start();
        let qd = [0.2, -0.1, 0.05];
        let s = JointState::new(&q, &qd);
        let v = model.point_velocity(&q, &qd, 2, 0.1);
        let mut r = paper_robot(ArmControlConfig::example());
        let u = vec2(1.0, -2.0);
        // First call: ẋ_d = measured ẋ, then integrated.
        r.command(0.0, &s, &step_info(Mode::Free, u, None), Vec2::zeros());
        assert_eq!(r.last().xd_dot, v);
        r.command(0.001, &s, &step_info(Mode::Free, u, None), Vec2::zeros());
        assert!((r.last().xd_dot - (v + u * 1e-3)).norm() < 1e-15);
        // A switch restarts it from the measurement.
        let f = vec2(0.3, -0.4);
        r.command(
            0.002,
            &s,
            &step_info(Mode::Contact, u, Some(Transition::Hit)),
            f,
        );
        assert_eq!(r.last().xd_dot, v);
        assert_eq!(r.touched().len(), 1);
        // Reset clears both.
        r.reset();
        assert_eq!(r.touched().len(), 0);
        let rest = JointState::new(&q, &[0.0; 3]);
        // At rest, u_s = 0, no obstacles, G = 0: 𝒯 = Jᵀ f exactly.
        let t = r.command(
            0.0,
            &rest,
            &step_info(Mode::Contact, Vec2::zeros(), None),
            f,
        );
        let mut j = DMatrix::zeros(2, 3);
        model.tip_jacobian_into(&q, &mut j);
        let jtf = j.transpose() * DVector::from_column_slice(&[f.x, f.y]);
        for k in 0..3 {
            assert!((t.tau[k] - jtf[k]).abs() < 1e-15, "{t:?} vs {jtf}");
        }
        assert!(t.tau[3..].iter().all(|&x| x == 0.0));
        // No force in contact mode (f_on = 0): nothing remembered beyond the first.
        r.command(
            0.001,
            &rest,
            &step_info(Mode::Contact, Vec2::zeros(), None),
            Vec2::zeros(),
        );
        assert_eq!(r.touched().len(), 1);
    }

    #[test]
    fn torque_is_the_computed_torque_law() {
        // 𝒯 = M(θ̈_d + K_vj(θ̇_d − θ̇)) + C θ̇ + G + Jᵀ f with a gravity model and model error.
        let kin = paper_3r();
        let dynm = paper_3r()
            .with_gravity(vec2(0.0, -9.81))
            .unwrap()
            .scaled(1.2, 1.2)
            .unwrap();
        let mut r = ArmRobot::new(kin.clone(), dynm.clone(), ArmControlConfig::example());
        let q = [0.9, -1.1, 0.4];
        let qd = [0.3, 0.2, -0.4];
        let f = vec2(0.1, 0.05);
        let t = r.command(
            0.0,
            &JointState::new(&q, &qd),
            &step_info(Mode::Contact, vec2(0.2, 0.1), None),
            f,
        );
        let last = *r.last();
        let mut data = ArmData::new(&dynm);
        let m = crba(&dynm, &mut data, &q).clone();
        let nle = nonlinear_effects(&dynm, &mut data, &q, &qd).clone();
        let a = DVector::from_fn(3, |k, _| last.qdd_des[k] + 50.0 * (last.qd_des[k] - qd[k]));
        let mut j = DMatrix::zeros(2, 3);
        kin.tip_jacobian_into(&q, &mut j);
        let want = &m * a + nle + j.transpose() * DVector::from_column_slice(&[f.x, f.y]);
        for k in 0..3 {
            assert!((t.tau[k] - want[k]).abs() < 1e-12, "{t:?} vs {want}");
        }
        // θ̈_d = J†(ẍ_d − J̇θ̇_d) with J̇ along θ̇_d.
        let mut p = DMatrix::zeros(3, 2);
        damped_pinv(&j, 0.05, 0.05, &mut p);
        let jd = kin.tip_jdot_qd(&q, &last.qd_des[..3]);
        let want = &p * DVector::from_column_slice(&[0.2 - jd.x, 0.1 - jd.y]);
        for k in 0..3 {
            assert!((last.qdd_des[k] - want[k]).abs() < 1e-12);
        }
    }

    /// RK4 of the true arm over `dt`, torque held.
    fn rk4(
        model: &ArmModel,
        data: &mut ArmData,
        q: &mut [f64; 3],
        qd: &mut [f64; 3],
        tau: &[f64],
        dt: f64,
    ) {
        let mut f = |q: &[f64; 3], qd: &[f64; 3]| -> [f64; 3] {
            let a = forward_dynamics(model, data, q, qd, tau);
            [a[0], a[1], a[2]]
        };
        let add = |x: &[f64; 3], k: f64, y: &[f64; 3]| {
            [x[0] + k * y[0], x[1] + k * y[1], x[2] + k * y[2]]
        };
        let a1 = f(q, qd);
        let v1 = *qd;
        let (q2, v2) = (add(q, dt / 2.0, &v1), add(qd, dt / 2.0, &a1));
        let a2 = f(&q2, &v2);
        let (q3, v3) = (add(q, dt / 2.0, &v2), add(qd, dt / 2.0, &a2));
        let a3 = f(&q3, &v3);
        let (q4, v4) = (add(q, dt, &v3), add(qd, dt, &a3));
        let a4 = f(&q4, &v4);
        for i in 0..3 {
            q[i] += dt / 6.0 * (v1[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            qd[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }

    struct Run {
        t_conv: f64,
        final_err: f64,
        max_rate: f64,
        /// max ‖θ̇_d − θ̇‖ after the first second.
        max_track: f64,
    }

    /// Free-mode closed loop: supervisor + quadratic field + ArmRobot, plant = paper arm,
    /// control 1 kHz, RK4 10 substeps, 60 s.
    fn closed_loop(dynamics: ArmModel) -> Run {
        let plant = paper_3r();
        let goal = vec2(0.375, 0.6);
        let robot = ArmRobot::new(paper_3r(), dynamics, ArmControlConfig::example());
        let field = Field::quadratic(goal, 1.0);
        let mut ctl = Controller::new(robot, field, SupervisorConfig::example());
        let mut data = ArmData::new(&plant);
        let mut q = paper_3r_start();
        let mut qd = [0.0; 3];
        let (t_end, t_ctl) = (60.0, 1e-3);
        let steps = (t_end / t_ctl) as usize;
        let mut t_conv = 0.0;
        let mut max_rate = 0.0f64;
        let mut max_track = 0.0f64;
        for k in 0..steps {
            let t = k as f64 * t_ctl;
            let s = JointState::new(&q, &qd);
            let err = (plant.tip_position(&q) - goal).norm();
            if err >= 1e-3 {
                t_conv = t + t_ctl;
            }
            let tau = ctl.step(t, &s, Vec2::zeros());
            assert_eq!(ctl.supervisor().mode(), Mode::Free);
            if t >= 1.0 {
                let d = ctl.robot().last().qd_des;
                let e = (0..3).map(|i| (d[i] - qd[i]).powi(2)).sum::<f64>().sqrt();
                max_track = max_track.max(e);
            }
            for _ in 0..10 {
                rk4(
                    &plant,
                    &mut data,
                    &mut q,
                    &mut qd,
                    tau.as_slice(),
                    t_ctl / 10.0,
                );
            }
            max_rate = qd.iter().fold(max_rate, |m, x| m.max(x.abs()));
            assert!(q.iter().chain(&qd).all(|x| x.is_finite()));
        }
        Run {
            t_conv,
            final_err: (plant.tip_position(&q) - goal).norm(),
            max_rate,
            max_track,
        }
    }

    #[test]
    fn closed_loop_converges_with_the_true_and_a_50_percent_wrong_model() {
        let exact = closed_loop(paper_3r());
        let wrong = closed_loop(paper_3r().scaled(1.5, 1.5).unwrap());
        println!(
            "true model: within 1 mm from t = {:.3} s, final error {:.2e} m, max |θ̇| {:.3} rad/s, \
             max ‖θ̇_d − θ̇‖ after 1 s {:.2e} rad/s",
            exact.t_conv, exact.final_err, exact.max_rate, exact.max_track
        );
        println!(
            "50 % error: within 1 mm from t = {:.3} s, final error {:.2e} m, max |θ̇| {:.3} rad/s, \
             max ‖θ̇_d − θ̇‖ after 1 s {:.2e} rad/s (Δt = {:+.3} s)",
            wrong.t_conv,
            wrong.final_err,
            wrong.max_rate,
            wrong.max_track,
            wrong.t_conv - exact.t_conv
        );
        for run in [&exact, &wrong] {
            assert!(run.t_conv < 60.0 && run.final_err < 1e-3);
            assert!(run.max_rate < 3.0, "max |θ̇| = {}", run.max_rate);
        }
    }

    #[test]
    fn inertia_bounds_are_sampled_and_can_be_overridden() {
        let mut r = paper_robot(ArmControlConfig::example());
        let (lo, hi) = r.inertia_bounds();
        let at_start =
            task_inertia_eigenvalues(&paper_3r(), &paper_3r(), &paper_3r_start()).unwrap();
        println!("Λ bounds over the sample: ({lo:.4}, {hi:.4}) kg; at the start {at_start:?}");
        assert!(lo > 0.0 && lo <= hi && hi.is_finite());
        assert!(lo <= at_start.0 + 1e-12 && at_start.1 <= hi + 1e-12);
        // Λ from its definition at the start.
        let model = paper_3r();
        let q = paper_3r_start();
        let mut data = ArmData::new(&model);
        let m = crba(&model, &mut data, &q).clone();
        let mut j = DMatrix::zeros(2, 3);
        model.tip_jacobian_into(&q, &mut j);
        let lam = (&j * m.try_inverse().unwrap() * j.transpose())
            .try_inverse()
            .unwrap();
        let ev = lam.symmetric_eigen().eigenvalues;
        assert!((ev.min() - at_start.0).abs() < 1e-9 && (ev.max() - at_start.1).abs() < 1e-9);
        r.set_inertia_bounds((1.0, 2.0));
        assert_eq!(r.inertia_bounds(), (1.0, 2.0));
    }

    fn brute_within(pts: &[Vec2], p: Vec2, r: f64) -> Vec<(u64, u64)> {
        let mut v: Vec<_> = pts
            .iter()
            .filter(|q| (*q - p).norm_squared() <= r * r)
            .map(|q| (q.x.to_bits(), q.y.to_bits()))
            .collect();
        v.sort_unstable();
        v
    }

    fn queried(m: &TouchMemory, p: Vec2, r: f64) -> Vec<(u64, u64)> {
        let mut v = Vec::new();
        m.for_each_within(p, r, |q| v.push((q.x.to_bits(), q.y.to_bits())));
        v.sort_unstable();
        v
    }

    fn min_pair_distance(pts: &[Vec2]) -> f64 {
        let mut d = f64::INFINITY;
        for i in 0..pts.len() {
            for j in 0..i {
                d = d.min((pts[i] - pts[j]).norm());
            }
        }
        d
    }

    proptest! {
        #[test]
        fn thinning_and_queries_match_brute_force(
            raw in prop::collection::vec((-0.2f64..0.2, -0.2f64..0.2), 1..300),
            spacing in 0.001f64..0.03,
            cell in 0.005f64..0.1,
            queries in prop::collection::vec((-0.25f64..0.25, -0.25f64..0.25, 0.0f64..0.3), 1..20),
        ) {
            let mut m = TouchMemory::new(spacing, 1000, cell);
            for &(x, y) in &raw {
                let p = vec2(x, y);
                let near = m.points().iter().any(|q| (q - p).norm() < spacing);
                prop_assert_eq!(m.insert(p), !near);
            }
            prop_assert_eq!(m.spacing(), spacing);
            prop_assert!(min_pair_distance(m.points()) >= spacing);
            for &(x, y, r) in &queries {
                let p = vec2(x, y);
                prop_assert_eq!(queried(&m, p, r), brute_within(m.points(), p, r));
            }
            // Points on the query circle itself are reported.
            for q in m.points().to_vec() {
                let p = q + vec2(0.01, 0.0);
                prop_assert_eq!(queried(&m, p, 0.01), brute_within(m.points(), p, 0.01));
            }
        }

        #[test]
        fn a_full_memory_doubles_its_spacing_and_keeps_working(
            raw in prop::collection::vec((-0.3f64..0.3, -0.3f64..0.3), 50..400),
            capacity in 1usize..40,
        ) {
            let mut m = TouchMemory::new(0.002, capacity, 0.02);
            for &(x, y) in &raw {
                let p = vec2(x, y);
                let stored = m.insert(p);
                prop_assert!(m.len() <= capacity);
                if stored {
                    prop_assert_eq!(*m.points().last().unwrap(), p);
                }
                prop_assert!(min_pair_distance(m.points()) >= m.spacing());
            }
            let doublings = (m.spacing() / 0.002).log2();
            prop_assert!((doublings - doublings.round()).abs() < 1e-9);
            for &(x, y) in raw.iter().take(10) {
                let p = vec2(x, y);
                prop_assert_eq!(queried(&m, p, 0.05), brute_within(m.points(), p, 0.05));
            }
            m.clear();
            prop_assert!(m.is_empty());
            prop_assert_eq!(m.spacing(), 0.002);
        }
    }

    #[test]
    fn full_memory_rethins_in_place() {
        // 10 points 1 cm apart on a line, capacity 10, spacing 9 mm: the 11th triggers
        // spacing 18 mm, keeping every other point (0, 2, 4, 6, 8 cm), then stores it.
        let mut m = TouchMemory::new(0.009, 10, 0.05);
        let base = m.points().as_ptr();
        for k in 0..10 {
            assert!(m.insert(vec2(0.01 * k as f64 + 1e-4, 0.0)));
        }
        assert_eq!(m.len(), 10);
        assert!(m.insert(vec2(0.5, 0.0)));
        assert_eq!(m.spacing(), 0.018);
        assert_eq!(m.len(), 6);
        let xs: Vec<f64> = m.points().iter().map(|p| p.x).collect();
        let want = [0.0001, 0.0201, 0.0401, 0.0601, 0.0801, 0.5];
        for (a, b) in xs.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{xs:?}");
        }
        // Rejected under the new spacing.
        assert!(!m.insert(vec2(0.515, 0.0)));
        assert!(m.insert(vec2(0.53, 0.0)));
        assert_eq!(m.points().as_ptr(), base, "the buffer was reallocated");
        let clone = m.clone();
        assert_eq!(clone.points(), m.points());
        assert_eq!(clone.capacity(), 10);
        // Zero capacity never stores; non-finite points are refused.
        let mut z = TouchMemory::new(0.01, 0, 0.05);
        assert!(!z.insert(vec2(0.0, 0.0)));
        assert!(!m.insert(vec2(f64::NAN, 0.0)));
        let mut n = 0;
        m.for_each_within(vec2(0.0, 0.0), f64::INFINITY, |_| n += 1);
        assert_eq!(n, m.len());
        m.for_each_within(vec2(0.0, 0.0), f64::NAN, |_| n += 1);
        assert_eq!(n, m.len());
    }
}
