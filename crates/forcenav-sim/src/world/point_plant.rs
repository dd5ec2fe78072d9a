//! The point-mass plant: M ẍ = u + F_contact(x, ẋ), integrated over one control period with
//! the command held (zero-order hold) by RK4 substeps.
//!
//! What it is not: the contact force is [`super::contact`]'s; the arm's plant is
//! [`super::arm_plant`].

use forcenav_control::math::Vec2;

use super::contact::World;

#[inline]
fn accel(world: &World, mass: f64, u: Vec2, x: Vec2, v: Vec2) -> (Vec2, f64, f64) {
    let c = world.contact(x, v);
    (
        (u + c.force_on_robot) / mass,
        c.force_on_robot.norm(),
        c.penetration,
    )
}

/// Integrates M ẍ = u + F_contact(x, ẋ) over `dt` with `n` RK4 substeps, u held.
/// Returns the new (x, v) and the peak contact force and penetration at the substep points.
pub fn integrate_plant(
    world: &World,
    mass: f64,
    u: Vec2,
    x0: Vec2,
    v0: Vec2,
    dt: f64,
    n: u32,
) -> (Vec2, Vec2, f64, f64) {
    let h = dt / n as f64;
    let (mut x, mut v) = (x0, v0);
    let (mut fmax, mut pmax) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let (a1, f1, p1) = accel(world, mass, u, x, v);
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
    let c = world.contact(x, v);
    (
        x,
        v,
        fmax.max(c.force_on_robot.norm()),
        pmax.max(c.penetration),
    )
}
