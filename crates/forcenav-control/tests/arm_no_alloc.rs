//! The arm's hot algorithms allocate nothing once the `ArmData` is built.
use forcenav_control::arm::{
    coriolis_centrifugal, crba, damped_pinv, forward_dynamics, gravity, jdot_qd, joint_positions,
    nonlinear_effects, paper_3r, paper_3r_start, point_jacobian, rnea, tip_jacobian, ArmData,
    ArmModel, LinkParams,
};
use forcenav_control::math::{vec2, Vec2};
use nalgebra::DMatrix;

mod common;
use common::allocations;

fn exercise(model: &ArmModel, q0: &[f64]) -> usize {
    let n = model.n_links();
    let mut data = ArmData::new(model);
    let mut q = q0.to_vec();
    let mut qd = vec![0.3; n];
    let tau = vec![0.1; n];
    let mut pinv = DMatrix::zeros(n, 2);
    let mut jac = DMatrix::zeros(2, n);
    let mut pts = vec![Vec2::zeros(); n + 1];
    let (acc, allocs) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..200 {
            let dt = 1e-3;
            acc += crba(model, &mut data, &q)[(0, 0)];
            acc += rnea(model, &mut data, &q, &qd, &tau)[0];
            acc += nonlinear_effects(model, &mut data, &q, &qd)[0];
            acc += coriolis_centrifugal(model, &mut data, &q, &qd)[0];
            acc += gravity(model, &mut data, &q)[0];
            acc += joint_positions(model, &mut data, &q)[n].x;
            let link = k % n;
            let s = model.links()[link].length * 0.5;
            acc += point_jacobian(model, &mut data, &q, link, s)[(0, 0)];
            acc += jdot_qd(model, &q, &qd, link, s).x;
            acc += model.point_velocity(&q, &qd, link, s).y;
            acc += model.point_on_link(&q, link, s).x;
            model.joint_positions_into(&q, &mut pts);
            model.point_jacobian_into(&q, link, s, &mut jac);
            acc += model.tip_jdot_qd(&q, &qd).y + model.tip_position(&q).x;
            acc += model.kinetic_energy(&q, &qd) + model.potential_energy(&q);
            let j = tip_jacobian(model, &mut data, &q);
            acc += damped_pinv(j, 0.05, 1e-2, &mut pinv).sigma_min;
            let qdd = forward_dynamics(model, &mut data, &q, &qd, &tau);
            for i in 0..n {
                qd[i] += dt * qdd[i];
                q[i] += dt * qd[i];
            }
        }
        acc
    });
    assert!(acc.is_finite());
    allocs
}

#[test]
fn arm_algorithms_allocate_nothing() {
    let paper = paper_3r();
    let allocs = exercise(&paper, &paper_3r_start());
    assert_eq!(allocs, 0, "n = 3: {allocs} allocations");

    let links = (0..20)
        .map(|i| LinkParams::uniform_rod(0.05 + 0.01 * i as f64, 1.0))
        .collect();
    let long = ArmModel::new(links, vec2(0.0, -9.81)).unwrap();
    let q: Vec<f64> = (0..20).map(|i| 0.1 * i as f64).collect();
    let allocs = exercise(&long, &q);
    assert_eq!(allocs, 0, "n = 20: {allocs} allocations");
}
