//! The plants alone, per phase: forcenav's side of issue 12's rows "point-mass plant substep
//! vs MuJoCo" and "3-link arm plant substep vs MuJoCo's 3-link arm"
//! (`benches/peers/mujoco_point.py` and `benches/peers/mujoco_arm.py` time MuJoCo in the same
//! states; `benches/peers/run.sh` runs both and prints the ratios).
//!
//! One iteration is one control period of the plant as a run integrates it: `integrate_plant`
//! (or `ArmPlant::integrate`) over 1 ms with the command held, 10 RK4 substeps of 1e-4 s —
//! MuJoCo's step is 1e-4 s, so a substep is iteration / 10 (run.sh divides). Every iteration
//! starts from the same state, so the phase cannot drift; each phase is asserted before
//! timing, at its start and after one period.
//!
//! Phases (the same states as the MuJoCo peers):
//! - `plant_point/free`: fig05's start (0.6, 0.25) moving at (−0.03, 0.05) m/s, no command, outside
//!   every obstacle's bounding box;
//! - `plant_point/pi_box`: fig05's goal (0.37, 0.6) at rest, inside the Π's bounding box, no contact;
//! - `plant_point/pi_contact`: 0.1 mm into the underside of the Π's bottom bar at (0.38, 0.5401),
//!   sliding at (−0.007, 0) m/s, the command cancelling the contact force;
//! - `plant_arm/free`: fig12's q0 at rest, no torque;
//! - `plant_arm/contact`: the tip 0.1 mm into the disk, link 3 along the line from the base to the
//!   disk's centre (elbow as in q0), at rest, the torques cancelling the contact torques.
//!
//! The arm runs fig12-arm-disk-pi with `robot.arm.link_radius = 0.002`: the 2 mm capsules of
//! examples/mujoco/fig12_arm.xml, as mujoco_fig12.py's reference run does.
use criterion::{criterion_group, criterion_main, Criterion};
use forcenav_control::arm::MAX_LINKS;
use forcenav_control::math::{vec2, vec3, Vec2, Vec3};
use forcenav_sim::scenario::{apply_overrides, builtin};
use forcenav_sim::world::arm_plant::ArmPlant;
use forcenav_sim::world::point_plant::integrate_plant;
use forcenav_sim::Model;
use std::hint::black_box;

fn model(name: &str, set: &[&str]) -> Model {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    apply_overrides(builtin(name).unwrap(), &set)
        .unwrap()
        .compile()
        .unwrap()
}

/// Penetration of the contact phases (m).
const DEPTH: f64 = 1e-4;

/// Joint angles (relative) putting the tip DEPTH into fig05's disk, link 3 along the line
/// from the base to the disk's centre, elbow down as in q0 (the formula of mujoco_arm.py).
fn contact_configuration(links: [f64; 3], link_radius: f64) -> [f64; 3] {
    let (cx, cy, r) = (0.535f64, 0.36f64, 0.035);
    let th = cy.atan2(cx);
    let reach = cx.hypot(cy) - (r + link_radius - DEPTH);
    let (wx, wy) = ((reach - links[2]) * th.cos(), (reach - links[2]) * th.sin());
    let (l1, l2) = (links[0], links[1]);
    let c2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    let q2 = -c2.acos();
    let q1 = wy.atan2(wx) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    [q1, q2, th - q1 - q2]
}

fn point(c: &mut Criterion) {
    let m = model("fig05-disk-pi", &[]);
    let w = &m.world;
    let (lo, hi) = w.aabb(1);
    let in_pi_box = |p: Vec2| p.x >= lo.x && p.y >= lo.y && p.x <= hi.x && p.y <= hi.y;
    let mut g = c.benchmark_group("plant_point");
    for (name, x, v, touching) in [
        ("free", vec2(0.6, 0.25), vec2(-0.03, 0.05), false),
        ("pi_box", vec2(0.37, 0.6), vec2(0.0, 0.0), false),
        ("pi_contact", vec2(0.38, 0.5401), vec2(-0.007, 0.0), true),
    ] {
        let c0 = w.contact(x, v);
        let u = if touching {
            -c0.force_on_robot
        } else {
            Vec2::zeros()
        };
        // The phase holds at the start and after one period.
        let (x1, v1, _, _) = integrate_plant(w, m.mass, u, x, v, m.period, m.substeps);
        for (p, s) in [(x, v), (x1, v1)] {
            let c = w.contact(p, s);
            assert_eq!(c.touching, touching as u32, "{name} at {p:?}");
            assert_eq!(name != "free", in_pi_box(p), "{name} at {p:?}");
        }
        if touching {
            assert!((c0.penetration - DEPTH).abs() < 1e-12, "{}", c0.penetration);
        }
        g.bench_function(name, |b| {
            b.iter(|| {
                integrate_plant(
                    w,
                    m.mass,
                    black_box(u),
                    black_box(x),
                    black_box(v),
                    m.period,
                    m.substeps,
                )
            })
        });
    }
    g.finish();
}

fn arm(c: &mut Criterion) {
    let m = model("fig12-arm-disk-pi", &["robot.arm.link_radius=0.002"]);
    let a = m.arm.as_ref().expect("fig12 is an arm scenario");
    let w = &m.world;
    let n = a.true_model.n_links();
    assert_eq!(n, 3);
    let links: Vec<f64> = a.true_model.links().iter().map(|l| l.length).collect();
    let qc = contact_configuration([links[0], links[1], links[2]], a.link_radius);
    let mut plant = ArmPlant::new(a.true_model.clone(), a.link_radius, a.sample_spacing);
    let mut g = c.benchmark_group("plant_arm");
    for (name, q, touching) in [
        ("free", [a.q0[0], a.q0[1], a.q0[2]], false),
        ("contact", qc, true),
    ] {
        let qd = [0.0; 3];
        let c0 = plant.contact(w, &q, &qd);
        let mut tau = [0.0; MAX_LINKS];
        if touching {
            for (t, c) in tau.iter_mut().zip(&c0.tau).take(n) {
                *t = -c;
            }
        }
        let (mut q1, mut qd1) = (q, qd);
        plant.integrate(w, &tau[..n], &mut q1, &mut qd1, m.period, m.substeps);
        for (qq, vv) in [(q, qd), (q1, qd1)] {
            let c = plant.contact(w, &qq, &vv);
            assert_eq!(c.tip_penetration > 0.0, touching, "{name}: {c:?}");
            assert!(
                c.link_penetration.iter().all(|&p| p == 0.0),
                "{name}: {c:?}"
            );
        }
        if touching {
            assert!((c0.tip_penetration - DEPTH).abs() < 1e-9, "{c0:?}");
        }
        g.bench_function(name, |b| {
            b.iter(|| {
                let (mut qq, mut vv) = (black_box(q), black_box(qd));
                plant.integrate(w, &tau[..n], &mut qq, &mut vv, m.period, m.substeps);
                (qq, vv)
            })
        });
    }
    g.finish();
}

/// The same three phases in space, on fig05-3d (a sphere and a Π of three rounded boxes):
/// `free` at fig05-3d's start, `pi_box` at its goal inside the Π's bounding box, and
/// `pi_contact` 0.1 mm into the underside of the Π's bottom plate (its outer face at
/// y = 0.54, as fig05's bar), sliding along −x with the command cancelling the contact force.
fn point_3d(c: &mut Criterion) {
    let m = model("fig05-3d", &[]);
    let space = m.space.as_ref().expect("fig05-3d is 3-D");
    let w = &space.world;
    let (lo, hi) = w.aabb(1);
    let in_pi_box = |p: Vec3| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]);
    let mut g = c.benchmark_group("plant_point_3d");
    for (name, x, v, touching) in [
        ("free", vec3(0.6, 0.25, 0.05), vec3(-0.03, 0.05, 0.0), false),
        ("pi_box", vec3(0.37, 0.6, 0.0), Vec3::zeros(), false),
        (
            "pi_contact",
            vec3(0.38, 0.5401, 0.0),
            vec3(-0.007, 0.0, 0.0),
            true,
        ),
    ] {
        let c0 = w.contact(x, v);
        let u = if touching {
            -c0.force_on_robot
        } else {
            Vec3::zeros()
        };
        let (x1, v1, _, _) = integrate_plant(w, m.mass, u, x, v, m.period, m.substeps);
        for (p, s) in [(x, v), (x1, v1)] {
            let c = w.contact(p, s);
            assert_eq!(c.touching, touching as u32, "{name} at {p:?}");
            assert_eq!(name != "free", in_pi_box(p), "{name} at {p:?}");
        }
        if touching {
            assert!((c0.penetration - DEPTH).abs() < 1e-9, "{}", c0.penetration);
        }
        g.bench_function(name, |b| {
            b.iter(|| {
                integrate_plant(
                    w,
                    m.mass,
                    black_box(u),
                    black_box(x),
                    black_box(v),
                    m.period,
                    m.substeps,
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, point, point_3d, arm);
criterion_main!(benches);
