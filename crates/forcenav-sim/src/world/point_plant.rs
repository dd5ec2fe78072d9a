//! The point-mass plant: M ẍ = u + F_contact(x, ẋ), integrated over one control period with
//! the command held (zero-order hold) by RK4 substeps.
//!
//! What it is not: the contact force is [`super::contact`]'s; the arm's plant is
//! [`super::arm_plant`].

use forcenav_control::math::VecN;

use super::contact::{ContactSample, World};
use super::shapes::PointQuery;

#[inline]
fn accel_of<const D: usize>(mass: f64, u: VecN<D>, c: &ContactSample<D>) -> (VecN<D>, f64, f64) {
    (
        (u + c.force_on_robot) / mass,
        c.force_on_robot.norm(),
        c.penetration,
    )
}

#[inline]
fn accel<S: PointQuery<D>, const D: usize>(
    world: &World<S, D>,
    mass: f64,
    u: VecN<D>,
    x: VecN<D>,
    v: VecN<D>,
) -> (VecN<D>, f64, f64) {
    accel_of(mass, u, &world.contact(x, v))
}

/// One control period of the point-mass plant ([`integrate_plant_from`]).
#[derive(Clone, Copy, Debug)]
pub struct PlantStep<const D: usize = 2> {
    /// Position at the end of the period (m).
    pub x: VecN<D>,
    /// Velocity at the end of the period (m/s).
    pub v: VecN<D>,
    /// Peak contact force over the substep points, the end included (N).
    pub max_force: f64,
    /// Peak penetration over the substep points, the end included (m).
    pub max_penetration: f64,
    /// The contact at (`x`, `v`): what the next period's sensor reads and its first substep
    /// starts from.
    pub end: ContactSample<D>,
}

/// Integrates M ẍ = u + F_contact(x, ẋ) over `dt` with `n` RK4 substeps, u held.
/// Returns the new (x, v) and the peak contact force and penetration at the substep points.
pub fn integrate_plant<S: PointQuery<D>, const D: usize>(
    world: &World<S, D>,
    mass: f64,
    u: VecN<D>,
    x0: VecN<D>,
    v0: VecN<D>,
    dt: f64,
    n: u32,
) -> (VecN<D>, VecN<D>, f64, f64) {
    let s = integrate_plant_from(world, mass, u, x0, v0, &world.contact(x0, v0), dt, n);
    (s.x, s.v, s.max_force, s.max_penetration)
}

/// [`integrate_plant`] given the contact `c0` at (`x0`, `v0`) (the one the sensor read at
/// the period's start), returning the contact at the end too, so that a run queries the
/// contact once per period boundary instead of three times (end of period, sensor, first
/// substep). The same numbers as [`integrate_plant`], bit for bit, when `c0` is
/// `world.contact(x0, v0)`.
#[allow(clippy::too_many_arguments)]
pub fn integrate_plant_from<S: PointQuery<D>, const D: usize>(
    world: &World<S, D>,
    mass: f64,
    u: VecN<D>,
    x0: VecN<D>,
    v0: VecN<D>,
    c0: &ContactSample<D>,
    dt: f64,
    n: u32,
) -> PlantStep<D> {
    let h = dt / n as f64;
    let (mut x, mut v) = (x0, v0);
    let (mut fmax, mut pmax) = (0.0f64, 0.0f64);
    let mut first = Some(*c0);
    for _ in 0..n {
        let (a1, f1, p1) = match first.take() {
            Some(c) => accel_of(mass, u, &c),
            None => accel(world, mass, u, x, v),
        };
        fmax = fmax.max(f1);
        pmax = pmax.max(p1);
        let (x2, v2) = (x + 0.5 * h * v, v + 0.5 * h * a1);
        let (a2, _, _) = accel(world, mass, u, x2, v2);
        let (x3, v3) = (x + 0.5 * h * v2, v + 0.5 * h * a2);
        let (a3, _, _) = accel(world, mass, u, x3, v3);
        let (x4, v4) = (x + h * v3, v + h * a3);
        let (a4, _, _) = accel(world, mass, u, x4, v4);
        x += h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
        v += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    }
    let end = world.contact(x, v);
    PlantStep {
        x,
        v,
        max_force: fmax.max(end.force_on_robot.norm()),
        max_penetration: pmax.max(end.penetration),
        end,
    }
}
