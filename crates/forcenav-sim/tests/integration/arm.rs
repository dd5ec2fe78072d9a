//! Issue: the redundant manipulator of Sec. 6.2 — fig12 and the Table 3 model errors.
use crate::common;

use common::*;
use forcenav_sim::{run, Termination};

fn arm_run(name: &str, set: &[&str]) -> (forcenav_sim::Outcome, forcenav_sim::Model) {
    let m = model(name, set);
    (run(&m, &mut ()), m)
}

#[test]
fn fig12_tip_converges_with_force_regulated_episodes() {
    let m = model("fig12-arm-disk-pi", &[]);
    let (out, rows) = run_rows(&m);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    assert!((out.state.x - m.goal).norm() < 1e-3);
    let eps = episodes(&rows);
    assert!(eps.len() >= 2, "{} episodes", eps.len());
    for (k, (&(h, e), ev)) in eps.iter().zip(&out.state.log.events).enumerate() {
        let e = e.expect("every episode ends");
        let (hit, exit) = (&rows[h], &rows[e]);
        assert_eq!(ev.exit_cause.as_str(), "guard", "episode {k}");
        assert!(exit.phi < hit.phi, "episode {k}");
        assert!(
            -exit.grad.dot(&(exit.f / exit.f.norm())) < 0.0,
            "episode {k}"
        );
        assert!(exit.v.norm() < hit.v.norm().max(0.002), "episode {k}");
        if exit.t - hit.t > 3.0 {
            // Measured: disk 0.0066 N, Π 0.0001 N (the curvature feed-forward; without it
            // the disk episode's median is 0.033 N: see the test below).
            let med = median_force_error(&rows, h, e, 0.1);
            assert!(med < 0.01, "episode {k}: median |f − f_d| = {med}");
        }
    }
    let arm = out.state.controller.arm().unwrap();
    assert!(arm.max_joint_rate < 5.0, "max |q̇| = {}", arm.max_joint_rate);
    // The only contact the sensor cannot see: link 3 grazing the disk (obstacle 0) before the
    // tip's first hit, when no touched point is known yet (measured 0.23 s, 0.46 mm deep).
    let k = m.world.obstacles.len();
    for (i, u) in arm.unsensed.iter().enumerate() {
        if u.contact_time > 0.0 {
            assert_eq!(
                (i / k, i % k),
                (2, 0),
                "link {} obstacle {}",
                i / k + 1,
                i % k
            );
            assert!(u.t_last < out.state.log.events[0].t_hit, "{u:?}");
            assert!(u.max_penetration < 1e-3, "{u:?}");
        }
    }
    // Joint columns are logged.
    assert!(rows.iter().all(|r| r.joints.is_some_and(|j| j.n == 3)));
}

#[test]
fn literal_contact_law_leaves_the_disk_force_short() {
    // With `controller.curvature = "none"` (the literal law (10)) the tip slides round the
    // disk (radius 0.045 m with the capsule) at 0.016 m/s, which needs a normal acceleration
    // v²/R = 0.0055 m/s² — more than the whole push K_F f_d = 0.005 m/s² — so the force stays
    // far below f_d until ∫Δf has grown at the slow pole −K_I/K_F. Measured median 0.033 N.
    let m = model("fig12-arm-disk-pi", &["controller.curvature=\"none\""]);
    let (out, rows) = run_rows(&m);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    let (h, e) = episodes(&rows)[0];
    let med = median_force_error(&rows, h, e.unwrap(), 0.1);
    assert!(med > 0.02, "disk episode median |f − f_d| = {med}");
}

#[test]
fn model_errors_of_table_3_change_little() {
    let (nominal, m) = arm_run("fig12-arm-disk-pi", &[]);
    let t0 = nominal.state.t_converged.unwrap();
    for name in [
        "fig17-arm-error-10",
        "fig17-arm-error-20",
        "fig17-arm-error-50",
    ] {
        let (out, rows) = run_rows(&model(name, &[]));
        assert_eq!(
            out.termination,
            Termination::Converged,
            "{name}: {}",
            out.detail
        );
        // The force is regulated as in the nominal run (measured ≤ 0.0069 N at 50 %).
        for (h, e) in episodes(&rows) {
            let e = e.expect("every episode ends");
            if rows[e].t - rows[h].t > 3.0 {
                let med = median_force_error(&rows, h, e, 0.1);
                assert!(med < 0.01, "{name}: median |f − f_d| = {med}");
            }
        }
        let t = out.state.t_converged.unwrap();
        assert!(
            (t - t0).abs() < 0.05 * t0,
            "{name}: converged at {t} s vs {t0} s"
        );
        assert!((out.state.max_force - nominal.state.max_force).abs() < 0.5);
        assert_eq!(
            out.state.log.events.len(),
            nominal.state.log.events.len(),
            "{name}"
        );
    }
    let _ = m;
}

#[test]
fn without_the_null_space_term_the_arm_does_not_converge_in_time() {
    // k_o = 0: the links are not kept off the touched points and the run ends at the horizon
    // (see the issue note: the null-space term is what lets fig12 converge).
    let (out, m) = arm_run("fig12-arm-disk-pi", &["robot.arm.k_o=0"]);
    assert_ne!(out.termination, Termination::Converged, "{}", out.detail);
    // Why: link 3 lies on the Π (obstacle 1), unsensed, for tens of seconds (measured 23.9 s
    // from t = 30.7 s), which the nominal run never does.
    let k = m.world.obstacles.len();
    let link3_pi = out.state.controller.arm().unwrap().unsensed[2 * k + 1];
    assert!(link3_pi.contact_time > 5.0, "{link3_pi:?}");
}

#[test]
fn a_urdf_arm_without_q0_starts_by_inverse_kinematics() {
    use forcenav_sim::scenario::{builtin, Spec};
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/paper-3r.urdf");
    let src = builtin("fig12-arm-disk-pi")
        .unwrap()
        .replace("builtin = \"paper-3r\"", &format!("urdf = {urdf:?}"));
    let m = Spec::from_toml(&src).unwrap().compile().unwrap();
    let a = m.arm.as_ref().unwrap();
    let tip = a.kinematics.tip_position(&a.q0);
    assert!(
        (tip - m.start).norm() < 1e-10,
        "tip {tip:?} vs start {:?}",
        m.start
    );
    // Out of reach (0.8 m): a clear error naming q0, the start and the reach.
    let far = src.replace("start = [0.6, 0.25]", "start = [0.9, 0.0]");
    let e = Spec::from_toml(&far)
        .unwrap()
        .compile()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("robot.arm.q0") && e.contains("cannot reach start (0.9, 0)"),
        "{e}"
    );
    assert!(e.contains("reach 0.8"), "{e}");
}

#[test]
fn arm_strict_bound_uses_the_arms_inertia_bounds() {
    // What went wrong: for arm scenarios the model's supervisor config kept the point mass's
    // inertia bounds (m, m) = (1, 1) kg, which the stability monitor and `forcenav check` read,
    // while the arm's running supervisor used the task-space inertia bounds its robot samples
    // (`Controller::new` takes them from the robot). stability.json's strict bound, and every
    // "strict bound held" verdict in it, then spoke of another bound than the guard the robot
    // ran with.
    use forcenav_sim::analysis::check::check;
    use forcenav_sim::analysis::monitor::MonitorParams;
    let m = common::model("fig12-arm-disk-pi", &[]);
    let state = forcenav_sim::State::new(&m);
    let running = state.controller.supervisor().config();
    assert_ne!(
        running.inertia_bounds,
        (1.0, 1.0),
        "the arm's Λ is not the unit mass"
    );
    assert_eq!(m.supervisor.inertia_bounds, running.inertia_bounds);
    let mp = MonitorParams::of(&m);
    assert_eq!(mp.inertia_bounds, running.inertia_bounds);
    assert_eq!(mp.strict_bound(), running.strict_bound());
    assert_eq!(
        check(&m, 0.05, None).strict_speed_bound,
        running.strict_bound()
    );
    // And a finished run's stability report states that bound.
    let out = forcenav_sim::run(&m, &mut ());
    let rep = forcenav_sim::analysis::monitor::analyse(&out.state.log.switches, &mp);
    assert_eq!(rep.strict_bound, running.strict_bound());
}
