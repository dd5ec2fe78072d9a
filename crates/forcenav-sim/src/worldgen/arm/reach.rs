//! Is the goal reachable by the arm? A flood fill over a grid of joint angles.
//!
//! PROVISIONAL: only the link query is here yet.

use forcenav_control::math::Vec2;

use crate::world::shapes::{PointQuery, Shape};

/// Accuracy of [`link_clearance`] (m): it refines until its two bounds are this close.
pub const LINK_TOL: f64 = 1e-4;

/// Most sdf evaluations of one [`link_clearance`] (beyond: the bounds it has).
const MAX_EVALS: usize = 64;

/// Minimum of the shapes' signed distances at `p` (`+∞` for none).
fn sdf(shapes: &[&Shape], p: Vec2) -> f64 {
    shapes
        .iter()
        .map(|s| s.signed_distance(p))
        .fold(f64::INFINITY, f64::min)
}

/// Bounds `(lower, upper)` of the clearance of the capsule of radius `r` round the segment
/// `a`–`b` from `shapes`: `min over the segment of min_o sdf_o − r` (m; negative when it
/// overlaps one).
///
/// Branch and bound on the 1-Lipschitz sdf: between two samples `h` apart with values `d₀`,
/// `d₁` the minimum is at least `(d₀ + d₁ − h)/2`; the interval with the smallest such bound is
/// halved until the bounds are [`LINK_TOL`] apart, `done(lower, upper)` says the caller has
/// what it needs, or [`MAX_EVALS`] samples are spent. `upper` is the smallest sample (a true
/// value), `lower` a true lower bound.
pub(crate) fn link_clearance(
    shapes: &[&Shape],
    a: Vec2,
    b: Vec2,
    r: f64,
    done: &dyn Fn(f64, f64) -> bool,
) -> (f64, f64) {
    if shapes.is_empty() {
        return (f64::INFINITY, f64::INFINITY);
    }
    let l = (b - a).norm();
    let (da, db) = (sdf(shapes, a), sdf(shapes, b));
    let mut upper = da.min(db);
    // Intervals (s0, s1, d0, d1) along the segment, s in [0, 1].
    let mut iv: Vec<(f64, f64, f64, f64)> = vec![(0.0, 1.0, da, db)];
    let lb = |&(s0, s1, d0, d1): &(f64, f64, f64, f64)| 0.5 * (d0 + d1 - (s1 - s0) * l);
    let mut evals = 2;
    loop {
        let (k, lower) = iv
            .iter()
            .enumerate()
            .map(|(k, i)| (k, lb(i).min(i.2).min(i.3)))
            .fold((0, f64::INFINITY), |m, x| if x.1 < m.1 { x } else { m });
        if upper - lower <= LINK_TOL || evals >= MAX_EVALS || done(lower - r, upper - r) {
            return (lower - r, upper - r);
        }
        let (s0, s1, d0, d1) = iv[k];
        let sm = 0.5 * (s0 + s1);
        let dm = sdf(shapes, a + (b - a) * sm);
        evals += 1;
        upper = upper.min(dm);
        iv[k] = (s0, sm, d0, dm);
        iv.push((sm, s1, dm, d1));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use forcenav_control::math::vec2;

    #[test]
    fn link_clearance_brackets_the_exact_capsule_distance() {
        // A disk of radius 0.05 at (0.3, 0.1): the segment (0,0)–(0.6,0) passes 0.05 from
        // its surface; a link of radius 0.01 has clearance 0.04.
        let d = Shape::Disk {
            center: vec2(0.3, 0.1),
            radius: 0.05,
        };
        let (lo, hi) = link_clearance(&[&d], vec2(0.0, 0.0), vec2(0.6, 0.0), 0.01, &|_, _| false);
        assert!(lo <= 0.04 + 1e-12 && hi >= 0.04 - 1e-12, "{lo} {hi}");
        assert!(hi - lo <= LINK_TOL, "{lo} {hi}");
        // Parallel to a wall at constant distance: the bound is still within the cap.
        let w = Shape::Capsule {
            a: vec2(-1.0, 0.03),
            b: vec2(1.0, 0.03),
            radius: 0.01,
        };
        let (lo, hi) = link_clearance(&[&w], vec2(0.0, 0.0), vec2(0.3, 0.0), 0.01, &|_, _| false);
        assert!(
            (hi - 0.01).abs() < 1e-12 && lo <= 0.01 && lo > 0.0,
            "{lo} {hi}"
        );
    }
}
