//! Offline analysis of the robot's *known-map* navigation function φ (paper Sec. 3.1, eq. 4–5).
//!
//! What it is for: sampling φ, ∇φ and β on a grid (for plots), locating and classifying the
//! critical points of φ over the free space of the known map, tuning κ "based on the geometry
//! of the (known) workspace" so that no minimum other than the goal remains (the paper's
//! remark under (5)), and a plain gradient-descent helper to check the navigation property
//! from many starts. A robot integrator can tune and check a field with it without the
//! simulator.
//!
//! What it is not: it is not used in the control loop and it is not a planner. It sees only
//! the [`Field`] (the robot's prior map), never the simulator's true world, it allocates
//! freely, and it does no file I/O (writing a [`FieldGrid`] out is the caller's business).
//! Its verdicts are those of a grid scan: critical points closer together than about one grid
//! cell, or within one cell of the free-space boundary, can be missed; refine `n` to be more
//! confident.
//!
//! "Free space of the known map" ([`known_clearance`], [`in_free_space`]): the points of the
//! workspace disk ‖x‖ < R (R the field's boundary radius if it has one, else the given
//! `workspace_radius`) whose clearance exceeds ε, the clearance being the least of
//! ‖x − c‖ − r over known disks, ‖x − c‖ over known points and R − ‖x‖ for the boundary.

use super::{Field, FieldKind, KnownObstacle, NavigationField};
use crate::math::{vec2, Mat2, Vec2};

/// φ, ∇φ and β sampled on a square grid of n × n nodes.
///
/// Node (i, j) sits at (`xs[i]`, `ys[j]`); the per-node vectors are row-major, index
/// `j * n + i` (a row is one y, x increasing along it).
#[derive(Clone, Debug, PartialEq)]
pub struct FieldGrid {
    /// Nodes per axis.
    pub n: usize,
    /// x coordinates of the columns (m), increasing; length n.
    pub xs: Vec<f64>,
    /// y coordinates of the rows (m), increasing; length n.
    pub ys: Vec<f64>,
    /// φ at each node; length n².
    pub phi: Vec<f64>,
    /// ∇φ at each node; length n².
    pub grad: Vec<Vec2>,
    /// β of (5) at each node; length n².
    pub beta: Vec<f64>,
}

/// `n` equally spaced values from `lo` to `hi`, both exactly included (the midpoint for
/// n = 1).
fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![0.5 * (lo + hi)],
        _ => (0..n)
            .map(|i| {
                if i == n - 1 {
                    hi
                } else {
                    lo + (hi - lo) * i as f64 / (n - 1) as f64
                }
            })
            .collect(),
    }
}

/// Samples φ, ∇φ and β of `field` on n × n nodes covering the square of half-width
/// `half_width` around `center` (edges included; n = 1 samples the centre only).
pub fn sample_grid(field: &Field, center: Vec2, half_width: f64, n: usize) -> FieldGrid {
    let xs = linspace(center.x - half_width, center.x + half_width, n);
    let ys = linspace(center.y - half_width, center.y + half_width, n);
    let mut phi = Vec::with_capacity(n * n);
    let mut grad = Vec::with_capacity(n * n);
    let mut beta = Vec::with_capacity(n * n);
    for &y in &ys {
        for &x in &xs {
            let p = vec2(x, y);
            let (f, g) = field.eval(p);
            phi.push(f);
            grad.push(g);
            beta.push(field.beta(p).0);
        }
    }
    FieldGrid {
        n,
        xs,
        ys,
        phi,
        grad,
        beta,
    }
}

/// The workspace radius the analysis uses: the field's boundary radius if it has a
/// boundary term, else `workspace_radius`.
pub fn effective_radius(field: &Field, workspace_radius: f64) -> f64 {
    field.boundary.map_or(workspace_radius, |b| b.radius)
}

/// Clearance of `x` in the known map: the least of ‖x − c‖ − r (known disks), ‖x − c‖
/// (known points) and R − ‖x‖ (the workspace disk, R from [`effective_radius`]).
/// Negative inside a known obstacle or outside the workspace.
pub fn known_clearance(field: &Field, x: Vec2, workspace_radius: f64) -> f64 {
    let mut c = effective_radius(field, workspace_radius) - x.norm();
    for o in &field.obstacles {
        let ci = match *o {
            KnownObstacle::Point { center, .. } => (x - center).norm(),
            KnownObstacle::Disk { center, radius, .. } => (x - center).norm() - radius,
        };
        c = c.min(ci);
    }
    c
}

/// True when `x` lies in the free space of the known map: clearance > `eps`.
///
/// ```
/// use forcenav_control::field::analysis::{in_free_space, known_clearance};
/// use forcenav_control::field::{Field, KnownObstacle};
/// use forcenav_control::math::vec2;
/// let mut f = Field::quadratic(vec2(0.0, 0.5), 1.0);
/// f.obstacles.push(KnownObstacle::Disk { center: vec2(0.0, 0.0), radius: 0.1, d: 0.05 });
/// assert!((known_clearance(&f, vec2(0.3, 0.0), 1.0) - 0.2).abs() < 1e-15);
/// assert!(!in_free_space(&f, vec2(0.05, 0.0), 1.0, 1e-3)); // inside the disk
/// assert!(!in_free_space(&f, vec2(0.0, 0.9995), 1.0, 1e-3)); // within ε of ‖x‖ = R
/// ```
pub fn in_free_space(field: &Field, x: Vec2, workspace_radius: f64, eps: f64) -> bool {
    known_clearance(field, x, workspace_radius) > eps
}

/// The Morse type of a critical point, from the Hessian's eigenvalues.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CriticalKind {
    /// Both eigenvalues positive.
    Minimum,
    /// Eigenvalues of opposite signs.
    Saddle,
    /// Both eigenvalues negative.
    Maximum,
    /// An eigenvalue is zero to within 1e-9 of the larger one's magnitude (or 1e-9 absolute):
    /// the second-order test cannot tell.
    Degenerate,
}

/// A critical point of φ found by [`critical_points`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalPoint {
    /// Position (m).
    pub x: Vec2,
    /// φ there.
    pub phi: f64,
    /// ‖∇φ‖ there (below 1e-10·max(1, |φ|) after refinement).
    pub grad_norm: f64,
    /// Classification.
    pub kind: CriticalKind,
    /// Eigenvalues of the Hessian ∇²φ, smaller first.
    pub hessian_eigenvalues: (f64, f64),
}

/// Eigenvalues (smaller, larger) of the symmetric part of a 2 × 2 matrix.
pub fn sym_eigenvalues(h: Mat2) -> (f64, f64) {
    let a = h[(0, 0)];
    let d = h[(1, 1)];
    let b = 0.5 * (h[(0, 1)] + h[(1, 0)]);
    let m = 0.5 * (a + d);
    let r = (0.5 * (a - d)).hypot(b);
    (m - r, m + r)
}

/// Classifies a critical point by the Hessian's eigenvalues (see [`CriticalKind`]).
pub fn classify(eigenvalues: (f64, f64)) -> CriticalKind {
    let (l1, l2) = eigenvalues;
    let tiny = 1e-9 * l1.abs().max(l2.abs()).max(1.0);
    if l1.abs() <= tiny || l2.abs() <= tiny {
        CriticalKind::Degenerate
    } else if l1 > 0.0 {
        CriticalKind::Minimum
    } else if l2 < 0.0 {
        CriticalKind::Maximum
    } else {
        CriticalKind::Saddle
    }
}

/// The convergence test of the refinement: ‖∇φ‖ < 1e-10·max(1, |φ|).
fn converged(phi: f64, grad: Vec2) -> bool {
    grad.norm() < 1e-10 * phi.abs().max(1.0)
}

fn critical_point(field: &Field, x: Vec2) -> CriticalPoint {
    let (phi, g) = field.eval(x);
    let ev = sym_eigenvalues(field.hessian(x));
    CriticalPoint {
        x,
        phi,
        grad_norm: g.norm(),
        kind: classify(ev),
        hessian_eigenvalues: ev,
    }
}

/// Damped Newton on ∇φ = 0 from `x0`: step −H⁻¹∇φ (or −H∇φ, the descent direction of
/// ½‖∇φ‖², when H is near-singular), at most `max_step` long, halved until the trial point
/// lies in the free space and ‖∇φ‖ decreases. `None` if no such step exists within 40
/// halvings (the iteration would have to leave the free space, or it is stuck) or the test
/// of [`converged`] is not met within 100 iterations.
fn newton(field: &Field, x0: Vec2, workspace_radius: f64, eps: f64, max_step: f64) -> Option<Vec2> {
    let mut x = x0;
    let (mut phi, mut g) = field.eval(x);
    for _ in 0..100 {
        if converged(phi, g) {
            return Some(x);
        }
        let h = field.hessian(x);
        let hn = h.norm();
        let mut dir = match h.try_inverse() {
            Some(hi) if h.determinant().abs() > 1e-14 * hn * hn => -(hi * g),
            _ => -(h * g),
        };
        let len = dir.norm();
        if !len.is_finite() || len == 0.0 {
            return None;
        }
        if len > max_step {
            dir *= max_step / len;
        }
        let g0 = g.norm();
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            let xn = x + dir * alpha;
            if !in_free_space(field, xn, workspace_radius, eps) {
                alpha *= 0.5;
                continue;
            }
            let (pn, gn) = field.eval(xn);
            if gn.norm() < (1.0 - 1e-4 * alpha) * g0 || converged(pn, gn) {
                x = xn;
                phi = pn;
                g = gn;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            return None;
        }
    }
    converged(phi, g).then_some(x)
}

/// A unit eigenvector of the symmetric 2 × 2 matrix `h` for its eigenvalue `l`.
fn sym_eigenvector(h: Mat2, l: f64) -> Vec2 {
    let b = 0.5 * (h[(0, 1)] + h[(1, 0)]);
    let u = vec2(b, l - h[(0, 0)]);
    let v = vec2(l - h[(1, 1)], b);
    let w = if u.norm() >= v.norm() { u } else { v };
    let n = w.norm();
    if n > 0.0 && n.is_finite() {
        w / n
    } else if (h[(0, 0)] - l).abs() <= (h[(1, 1)] - l).abs() {
        vec2(1.0, 0.0)
    } else {
        vec2(0.0, 1.0)
    }
}

/// The critical points of φ over the free space of the known map.
///
/// Scans n × n nodes over the square [−R, R]² (R from [`effective_radius`]). Newton seeds:
/// - the centre of every cell whose four corners lie in the free space (clearance > `eps`)
///   and over whose corners both gradient components change sign (min ≤ 0 ≤ max);
/// - every free node where ‖∇φ‖ is a strict minimum over its eight (free) neighbours, which
///   catches a minimum–saddle pair closer together than a cell (near a saddle-node
///   bifurcation in κ their sign changes can cancel over one cell);
/// - for every point found, points 1, 1/4 and 1/16 of a cell away on either side along the
///   eigenvector of its Hessian eigenvalue of least magnitude, where the partner of such a
///   pair lies.
///
/// Each seed runs a damped Newton iteration with the analytic Hessian ([`Field::hessian`]),
/// steps capped at two cells and halved until the trial point is in the free space and
/// ‖∇φ‖ decreases. A seed is rejected if no such step exists (the iteration would have to
/// leave the free space, or it is stuck) or ‖∇φ‖ < 1e-10·max(1, |φ|) is not reached within
/// 100 iterations; every point returned therefore lies in the free space.
/// Points closer than 1 % of a cell are merged. The goal is added if no point was found
/// there, it lies in the free space and ∇φ vanishes there. Each point is classified by its
/// Hessian's eigenvalues ([`classify`]). The result is sorted by φ (the goal, φ = 0, first).
///
/// Cost: n² field evaluations plus the refinements.
pub fn critical_points(
    field: &Field,
    workspace_radius: f64,
    eps: f64,
    n: usize,
) -> Vec<CriticalPoint> {
    let n = n.max(2);
    let r = effective_radius(field, workspace_radius);
    let axis = linspace(-r, r, n);
    let cell = 2.0 * r / (n - 1) as f64;
    let merge = 1e-2 * cell;
    let mut grads = Vec::with_capacity(n * n);
    let mut free = Vec::with_capacity(n * n);
    for &y in &axis {
        for &x in &axis {
            let p = vec2(x, y);
            let f = in_free_space(field, p, workspace_radius, eps);
            free.push(f);
            grads.push(if f { field.grad(p) } else { Vec2::zeros() });
        }
    }
    let mut seeds = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let idx = [
                j * n + i,
                j * n + i + 1,
                (j + 1) * n + i,
                (j + 1) * n + i + 1,
            ];
            if !idx.iter().all(|&k| free[k]) {
                continue;
            }
            let changes = |c: fn(&Vec2) -> f64| {
                let (lo, hi) = idx
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &k| {
                        let v = c(&grads[k]);
                        (a.0.min(v), a.1.max(v))
                    });
                lo <= 0.0 && hi >= 0.0
            };
            if changes(|g| g.x) && changes(|g| g.y) {
                seeds.push(vec2(axis[i] + 0.5 * cell, axis[j] + 0.5 * cell));
            }
        }
    }
    for j in 1..n - 1 {
        for i in 1..n - 1 {
            let k = j * n + i;
            if !free[k] {
                continue;
            }
            let g = grads[k].norm();
            let local_min = (-1i64..=1).all(|dj| {
                (-1i64..=1).all(|di| {
                    let m = ((j as i64 + dj) as usize) * n + (i as i64 + di) as usize;
                    m == k || (free[m] && grads[m].norm() > g)
                })
            });
            if local_min {
                seeds.push(vec2(axis[i], axis[j]));
            }
        }
    }
    let mut found: Vec<CriticalPoint> = Vec::new();
    let push = |x: Vec2, found: &mut Vec<CriticalPoint>| {
        let new = found.iter().all(|c| (c.x - x).norm() > merge);
        if new {
            found.push(critical_point(field, x));
        }
        new
    };
    for x0 in seeds {
        if let Some(x) = newton(field, x0, workspace_radius, eps, 2.0 * cell) {
            push(x, &mut found);
        }
    }
    let goal = field.goal;
    if in_free_space(field, goal, workspace_radius, eps) {
        let (phi, g) = field.eval(goal);
        if converged(phi, g) {
            push(goal, &mut found);
        }
    }
    // Probe along each point's softest direction (the worklist grows as partners are found).
    let mut next = 0;
    while next < found.len() {
        let c = found[next];
        next += 1;
        let (l1, l2) = c.hessian_eigenvalues;
        let soft = if l1.abs() <= l2.abs() { l1 } else { l2 };
        let v = sym_eigenvector(field.hessian(c.x), soft);
        for delta in [cell, 0.25 * cell, 0.0625 * cell] {
            for sign in [1.0, -1.0] {
                let x0 = c.x + v * (sign * delta);
                if !in_free_space(field, x0, workspace_radius, eps) {
                    continue;
                }
                if let Some(x) = newton(field, x0, workspace_radius, eps, 2.0 * cell) {
                    push(x, &mut found);
                }
            }
        }
    }
    found.sort_by(|a, b| a.phi.total_cmp(&b.phi));
    found
}

/// True for a critical point that may be a minimum other than the goal: a
/// [`CriticalKind::Minimum`], or a [`CriticalKind::Degenerate`] point whose smaller
/// eigenvalue is not clearly negative (the second-order test cannot rule a minimum out).
/// "The goal" is any point within `merge` of `field.goal`.
fn is_spurious_minimum(field: &Field, c: &CriticalPoint, merge: f64) -> bool {
    if (c.x - field.goal).norm() <= merge {
        return false;
    }
    match c.kind {
        CriticalKind::Minimum => true,
        CriticalKind::Degenerate => {
            let (l1, l2) = c.hessian_eigenvalues;
            l1 >= -1e-9 * l1.abs().max(l2.abs()).max(1.0)
        }
        _ => false,
    }
}

/// The number of minima other than the goal that [`critical_points`] finds for `field`:
/// points classified [`CriticalKind::Minimum`] farther than 2 % of a grid cell from the
/// goal, plus [`CriticalKind::Degenerate`] points whose smaller eigenvalue is not clearly
/// negative (the second-order test cannot rule a minimum out there). This is the count
/// [`tune_kappa`] drives to zero.
pub fn spurious_minima(field: &Field, workspace_radius: f64, eps: f64, n: usize) -> usize {
    let r = effective_radius(field, workspace_radius);
    let merge = 2e-2 * r / (n.max(2) - 1) as f64;
    critical_points(field, workspace_radius, eps, n)
        .iter()
        .filter(|c| is_spurious_minimum(field, c, merge))
        .count()
}

/// The outcome of [`tune_kappa`].
#[derive(Clone, Debug, PartialEq)]
pub struct KappaTuning {
    /// The returned κ: the field has no minimum but the goal at this κ by a scan of
    /// [`critical_points`] with the tuning's `n` and `eps`.
    pub kappa: f64,
    /// Every scan made, in order: (κ, number of minima other than the goal).
    pub scans: Vec<(f64, usize)>,
}

/// Why [`tune_kappa`] failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TuneError {
    /// The goal is not in the free space of the known map (clearance ≤ ε), so no κ can help.
    #[error("the goal {goal:?} is not in the free space of the known map")]
    GoalNotFree {
        /// The field's goal.
        goal: Vec2,
    },
    /// The tolerance is not a positive finite number.
    #[error("tolerance must be positive and finite, got {0}")]
    BadTolerance(f64),
    /// Even κ = 1024 leaves minima other than the goal.
    #[error("spurious minima remain up to kappa = {kappa}")]
    NotFound {
        /// The largest κ scanned.
        kappa: f64,
        /// Every scan made.
        scans: Vec<(f64, usize)>,
    },
}

/// The largest κ [`tune_kappa`] tries.
pub const KAPPA_CAP: f64 = 1024.0;

/// Tunes κ so that φ has no minimum other than the goal over the free space of the known
/// map (by scans of [`critical_points`] with `eps` and `n`, counted by [`spurious_minima`]).
///
/// From κ₀ = max(1, `field.kappa`), κ is doubled until a scan finds no spurious minimum
/// (κ₀ itself is returned if it passes). The last doubling is clamped to
/// [`KAPPA_CAP`] = 1024; if that fails too the tuning fails with [`TuneError::NotFound`]
/// (so does a failing κ₀ > 1024). It then bisects between the last failing and the first
/// passing κ until their gap is at most `tol` × the passing one. The midpoint of that final
/// bracket is verified by one more scan and returned if it passes; otherwise (the property
/// need not be monotone in κ) the smallest κ that any scan verified is returned.
///
/// Works for [`FieldKind::KoditschekRimon`] and [`FieldKind::PaperEq4`]; the quadratic
/// field has no obstacle term and is returned unchanged with no scans.
pub fn tune_kappa(
    field: &Field,
    workspace_radius: f64,
    eps: f64,
    n: usize,
    tol: f64,
) -> Result<KappaTuning, TuneError> {
    if field.kind == FieldKind::Quadratic {
        return Ok(KappaTuning {
            kappa: field.kappa,
            scans: Vec::new(),
        });
    }
    if !(tol > 0.0 && tol.is_finite()) {
        return Err(TuneError::BadTolerance(tol));
    }
    if !in_free_space(field, field.goal, workspace_radius, eps) {
        return Err(TuneError::GoalNotFree { goal: field.goal });
    }
    let mut f = field.clone();
    search_kappa(field.kappa.max(1.0), tol, |k| {
        f.kappa = k;
        spurious_minima(&f, workspace_radius, eps, n)
    })
}

/// The search of [`tune_kappa`] over a scan `spurious(κ)` (number of spurious minima).
fn search_kappa(
    k0: f64,
    tol: f64,
    mut spurious: impl FnMut(f64) -> usize,
) -> Result<KappaTuning, TuneError> {
    let mut scans = Vec::new();
    let mut scan = |k: f64, scans: &mut Vec<(f64, usize)>| {
        let s = spurious(k);
        scans.push((k, s));
        s == 0
    };
    let mut k = k0;
    let mut last_fail = None;
    while !scan(k, &mut scans) {
        last_fail = Some(k);
        if k >= KAPPA_CAP {
            return Err(TuneError::NotFound { kappa: k, scans });
        }
        k = (2.0 * k).min(KAPPA_CAP);
    }
    let Some(mut lo) = last_fail else {
        return Ok(KappaTuning { kappa: k, scans });
    };
    let mut hi = k;
    while hi - lo > tol * hi {
        let mid = 0.5 * (lo + hi);
        if scan(mid, &mut scans) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let candidate = 0.5 * (lo + hi);
    let kappa = if scan(candidate, &mut scans) {
        candidate
    } else {
        scans
            .iter()
            .filter(|s| s.1 == 0)
            .map(|s| s.0)
            .fold(f64::INFINITY, f64::min)
    };
    Ok(KappaTuning { kappa, scans })
}

/// Gradient descent on φ from `start`: normalised steps −∇φ/‖∇φ‖ of length up to `step`
/// (the length doubles after a success, up to `step`, and is halved until φ decreases),
/// for at most `max_iter` steps. Returns the final point and whether it came within `tol`
/// of the goal. It stops early at the goal, or when no step of length ≥ 1e-14 decreases φ
/// (a critical point or a numerical floor).
pub fn descend(field: &Field, start: Vec2, step: f64, max_iter: usize, tol: f64) -> (Vec2, bool) {
    let mut x = start;
    let (mut phi, mut g) = field.eval(x);
    let mut alpha = step;
    for _ in 0..max_iter {
        if (x - field.goal).norm() < tol {
            return (x, true);
        }
        let gn = g.norm();
        if gn == 0.0 || !gn.is_finite() {
            break;
        }
        let dir = -g / gn;
        let mut moved = false;
        while alpha >= 1e-14 {
            let xn = x + dir * alpha;
            let (pn, gnext) = field.eval(xn);
            if pn < phi {
                x = xn;
                phi = pn;
                g = gnext;
                moved = true;
                break;
            }
            alpha *= 0.5;
        }
        if !moved {
            break;
        }
        alpha = (2.0 * alpha).min(step);
    }
    let reached = (x - field.goal).norm() < tol;
    (x, reached)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::Boundary;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// R = 1 with the boundary term; two disks of radius 0.15 with a 0.05 gap between them
    /// on the x axis; the goal above them, the region "in front" below.
    fn two_disks(kappa: f64) -> Field {
        Field {
            goal: vec2(0.0, 0.6),
            kind: FieldKind::KoditschekRimon,
            scale: 1.0,
            kappa,
            obstacles: vec![
                KnownObstacle::Disk {
                    center: vec2(-0.175, 0.0),
                    radius: 0.15,
                    d: 0.2,
                },
                KnownObstacle::Disk {
                    center: vec2(0.175, 0.0),
                    radius: 0.15,
                    d: 0.2,
                },
            ],
            boundary: Some(Boundary {
                radius: 1.0,
                d: 0.3,
            }),
            reshape: None,
        }
    }

    const R: f64 = 1.0;
    const EPS: f64 = 1e-3;
    const N: usize = 200;

    fn minima_besides_goal(f: &Field, cps: &[CriticalPoint]) -> Vec<CriticalPoint> {
        cps.iter()
            .filter(|c| c.kind == CriticalKind::Minimum && (c.x - f.goal).norm() > 1e-6)
            .copied()
            .collect()
    }

    fn goal_is_a_minimum(f: &Field, cps: &[CriticalPoint]) {
        let g: Vec<_> = cps
            .iter()
            .filter(|c| (c.x - f.goal).norm() < 1e-6)
            .collect();
        assert_eq!(g.len(), 1, "goal not found once: {cps:?}");
        assert_eq!(g[0].kind, CriticalKind::Minimum);
        assert!(g[0].phi.abs() < 1e-12);
    }

    #[test]
    fn small_kappa_leaves_a_spurious_minimum_behind_the_gap() {
        let f = two_disks(1.0);
        let cps = critical_points(&f, R, EPS, N);
        goal_is_a_minimum(&f, &cps);
        let spurious = minima_besides_goal(&f, &cps);
        assert_eq!(spurious.len(), 1, "{cps:?}");
        let m = spurious[0].x;
        // On the symmetry axis, in front of the gap (the side away from the goal).
        assert!(m.x.abs() < 1e-9 && (m.y + 0.1304).abs() < 1e-3, "{m:?}");
        assert_eq!(spurious_minima(&f, R, EPS, N), 1);
        // Morse count for 2 obstacles: minima − saddles = 1 − 2, so 3 saddles.
        let saddles = cps
            .iter()
            .filter(|c| c.kind == CriticalKind::Saddle)
            .count();
        assert_eq!(saddles, 3, "{cps:?}");
        for c in &cps {
            assert!(c.grad_norm < 1e-10 * c.phi.abs().max(1.0));
            assert!(in_free_space(&f, c.x, R, EPS));
        }
    }

    #[test]
    fn tuned_kappa_removes_it_and_descent_reaches_the_goal_from_everywhere() {
        let f = two_disks(1.0);
        let t = tune_kappa(&f, R, EPS, N, 1e-3).unwrap();
        println!("tuned kappa {} scans {:?}", t.kappa, t.scans);
        assert_eq!(t.scans[0], (1.0, 1));
        assert_eq!(t.scans[1], (2.0, 1));
        assert_eq!(t.scans[2], (4.0, 0));
        assert!(t.kappa > 2.0 && t.kappa <= 4.0);
        // The minimum and the gap saddle annihilate between 3.72835 and 3.7284 (the scan
        // resolves the pair down to 0.3 mm apart).
        assert!((t.kappa - 3.7284).abs() < 4e-3, "{}", t.kappa);
        let last = *t.scans.last().unwrap();
        assert!(t.scans.iter().any(|s| s.0 == t.kappa && s.1 == 0));
        assert!(last.1 == 0 || t.scans.iter().all(|s| s.1 > 0 || s.0 >= t.kappa));

        let tuned = two_disks(t.kappa);
        let cps = critical_points(&tuned, R, EPS, N);
        goal_is_a_minimum(&tuned, &cps);
        assert!(minima_besides_goal(&tuned, &cps).is_empty(), "{cps:?}");
        assert!(cps.iter().all(|c| c.kind != CriticalKind::Degenerate));
        assert!(cps.iter().all(|c| c.kind != CriticalKind::Maximum));
        let saddles: Vec<_> = cps
            .iter()
            .filter(|c| c.kind == CriticalKind::Saddle)
            .collect();
        assert_eq!(saddles.len(), tuned.obstacles.len(), "{cps:?}");
        assert_eq!(cps.len(), 3);
        // One behind each disk (relative to the goal), inside its influence region.
        for o in &tuned.obstacles {
            let KnownObstacle::Disk { center, radius, d } = *o else {
                unreachable!()
            };
            let near: Vec<_> = saddles
                .iter()
                .filter(|c| (c.x - center).norm() < (radius * radius + d * d).sqrt())
                .collect();
            assert_eq!(near.len(), 1, "{saddles:?}");
            assert!(near[0].x.y < center.y);
            assert!(near[0].hessian_eigenvalues.0 < 0.0 && near[0].hessian_eigenvalues.1 > 0.0);
        }

        let mut rng = ChaCha8Rng::seed_from_u64(20240611);
        let mut starts = 0;
        let mut worst = 0.0f64;
        while starts < 200 {
            let p = vec2(rng.random_range(-R..R), rng.random_range(-R..R));
            if !in_free_space(&tuned, p, R, EPS) {
                continue;
            }
            starts += 1;
            let (end, ok) = descend(&tuned, p, 0.01, 20_000, 1e-3);
            assert!(ok, "descent from {p:?} ended at {end:?}");
            worst = worst.max((end - tuned.goal).norm());
        }
        assert!(worst < 1e-3);

        // The untuned field traps descents started in front of the gap.
        let (end, ok) = descend(&f, vec2(0.05, -0.5), 0.01, 20_000, 1e-3);
        assert!(!ok && (end - vec2(0.0, -0.1304)).norm() < 0.01, "{end:?}");
    }

    #[test]
    fn paper_eq4_tunes_too() {
        let mut f = two_disks(1.0);
        f.kind = FieldKind::PaperEq4;
        let t = tune_kappa(&f, R, EPS, 101, 1e-2).unwrap();
        assert_eq!(t.scans[..3], [(1.0, 1), (2.0, 1), (4.0, 0)]);
        let mut tuned = f.clone();
        tuned.kappa = t.kappa;
        assert_eq!(spurious_minima(&tuned, R, EPS, 101), 0);
    }

    #[test]
    fn quadratic_and_passing_fields_are_returned_unchanged() {
        let q = Field::quadratic(vec2(0.1, 0.2), 1.0);
        let t = tune_kappa(&q, R, EPS, 50, 1e-3).unwrap();
        assert_eq!(t.kappa, 1.0);
        assert!(t.scans.is_empty());
        let cps = critical_points(&q, R, EPS, 50);
        assert_eq!(cps.len(), 1);
        assert_eq!(cps[0].kind, CriticalKind::Minimum);
        let f = two_disks(6.0);
        let t = tune_kappa(&f, R, EPS, 101, 1e-3).unwrap();
        assert_eq!(
            t,
            KappaTuning {
                kappa: 6.0,
                scans: vec![(6.0, 0)]
            }
        );
    }

    #[test]
    fn tuning_errors() {
        let mut f = two_disks(1.0);
        assert_eq!(
            tune_kappa(&f, R, EPS, 50, 0.0),
            Err(TuneError::BadTolerance(0.0))
        );
        f.goal = vec2(0.175, 0.0);
        assert!(matches!(
            tune_kappa(&f, R, EPS, 50, 1e-3),
            Err(TuneError::GoalNotFree { .. })
        ));
        match search_kappa(1.0, 1e-3, |_| 1) {
            Err(TuneError::NotFound { kappa, scans }) => {
                assert_eq!(kappa, 1024.0);
                assert_eq!(scans.len(), 11);
            }
            other => panic!("{other:?}"),
        }
        match search_kappa(600.0, 1e-3, |_| 2) {
            Err(TuneError::NotFound { kappa, scans }) => {
                assert_eq!(kappa, 1024.0);
                assert_eq!(scans, vec![(600.0, 2), (1024.0, 2)]);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn search_verifies_the_bisected_kappa() {
        // Monotone with a threshold exactly at a bisection point: the final midpoint fails
        // and the smallest verified κ (3) is returned.
        let t = search_kappa(1.0, 1e-3, |k| usize::from(k < 3.0)).unwrap();
        assert_eq!(t.kappa, 3.0);
        assert_eq!(t.scans.last().unwrap().1, 1);
        // Threshold elsewhere: the returned κ passed a scan and is within tol of it.
        let t = search_kappa(1.0, 1e-3, |k| usize::from(k < 2.9)).unwrap();
        assert!(t.kappa >= 2.9 && t.kappa < 2.9 * (1.0 + 2e-3));
        assert!(t.scans.contains(&(t.kappa, 0)));
        // Not monotone: passes on [4, 5) and from 7 on; doubling hits 4 first.
        let odd = |k: f64| usize::from(!((4.0..5.0).contains(&k) || k >= 7.0));
        let t = search_kappa(1.0, 1e-3, odd).unwrap();
        assert!(t.kappa >= 2.0 && t.kappa <= 4.0 && odd(t.kappa) == 0);
        // A passing κ₀ is returned at once.
        let t = search_kappa(8.0, 1e-3, |_| 0).unwrap();
        assert_eq!(t.scans, vec![(8.0, 0)]);
    }

    #[test]
    fn grid_is_row_major() {
        let f = two_disks(4.0);
        let n = 7;
        let g = sample_grid(&f, vec2(0.1, -0.2), 0.5, n);
        assert_eq!((g.xs.len(), g.ys.len()), (n, n));
        assert_eq!(
            (g.phi.len(), g.grad.len(), g.beta.len()),
            (n * n, n * n, n * n)
        );
        assert_eq!((g.xs[0], g.xs[n - 1]), (0.1 - 0.5, 0.1 + 0.5));
        assert_eq!((g.ys[0], g.ys[n - 1]), (-0.2 - 0.5, -0.2 + 0.5));
        let (i, j) = (2, 5);
        let p = vec2(g.xs[i], g.ys[j]);
        assert_eq!(g.phi[j * n + i], f.phi(p));
        assert_eq!(g.grad[j * n + i], f.grad(p));
        assert_eq!(g.beta[j * n + i], f.beta(p).0);
    }

    #[test]
    #[ignore = "timing only: cargo test -p forcenav-control --lib field::analysis -- --ignored --nocapture"]
    fn timing_of_one_scan() {
        let f = two_disks(1.0);
        let t = std::time::Instant::now();
        let cps = critical_points(&f, R, EPS, 200);
        println!(
            "critical_points n=200: {:?} ({} points)",
            t.elapsed(),
            cps.len()
        );
    }

    #[test]
    fn eigen_helpers() {
        let h = Mat2::new(2.0, 1.0, 1.0, 2.0);
        assert_eq!(sym_eigenvalues(h), (1.0, 3.0));
        let v = sym_eigenvector(h, 1.0);
        assert!((h * v - v).norm() < 1e-12 && (v.norm() - 1.0).abs() < 1e-12);
        assert_eq!(classify((1.0, 3.0)), CriticalKind::Minimum);
        assert_eq!(classify((-1.0, 3.0)), CriticalKind::Saddle);
        assert_eq!(classify((-1.0, -3.0)), CriticalKind::Maximum);
        assert_eq!(classify((1e-12, 3.0)), CriticalKind::Degenerate);
        let d = Mat2::new(5.0, 0.0, 0.0, -1.0);
        assert_eq!(sym_eigenvector(d, -1.0).abs(), vec2(0.0, 1.0));
    }
}
