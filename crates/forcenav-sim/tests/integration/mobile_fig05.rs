//! Issue: the mobile robot end to end on fig05-disk-pi (paper Fig. 5–7, Table 1).
use crate::common;

use common::*;
use forcenav_sim::Termination;

#[test]
fn fig05_converges_with_the_story_of_scenarios_md() {
    let m = model("fig05-disk-pi", &[]);
    let (out, rows) = run_rows(&m);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    let final_distance = (out.state.x - m.goal).norm();
    assert!(final_distance < 1e-3, "final distance {final_distance}");
    assert!(
        out.state.max_force < 20.0,
        "peak force {}",
        out.state.max_force
    );

    // Exactly two episodes: the disk's, then the Π's.
    let eps = episodes(&rows);
    assert_eq!(eps.len(), 2, "episodes {eps:?}");
    assert_eq!(out.state.log.events.len(), 2);
    let disk = forcenav_control::math::vec2(0.535, 0.36);
    let (h1, _) = eps[0];
    let d1 = (rows[h1].x - disk).norm();
    assert!(
        (d1 - 0.035).abs() < 5e-3,
        "first hit {:?} is not on the disk",
        rows[h1].x
    );
    let (h2, _) = eps[1];
    // Underside of the Π's lower bar (y = 0.55 − 0.01).
    assert!(
        (rows[h2].x.y - 0.54).abs() < 3e-3 && rows[h2].x.x > 0.32 && rows[h2].x.x < 0.44,
        "second hit {:?} is not under the Π's lower bar",
        rows[h2].x
    );

    for (k, &(h, e)) in eps.iter().enumerate() {
        let e = e.expect("every episode ends");
        let (hit, exit) = (&rows[h], &rows[e]);
        // Guard (33b) at the exit row, recomputed from the log.
        assert!(
            exit.phi < hit.phi,
            "episode {k}: φ(x_e) {} ≥ φ(x_h) {}",
            exit.phi,
            hit.phi
        );
        let eta = exit.f / exit.f.norm();
        let g = -exit.grad.dot(&eta);
        assert!(g < 0.0, "episode {k}: −∇φ(x_e)ᵀη = {g}");
        let v_ref = hit
            .v
            .norm()
            .max(m.supervisor.v_min / m.supervisor.v_d_ratio);
        assert!(
            exit.v.norm() < v_ref,
            "episode {k}: exit speed {}",
            exit.v.norm()
        );
        // Force regulation in the second half of episodes longer than 3 s.
        if exit.t - hit.t > 3.0 {
            let med = median_force_error(&rows, h, e, 0.1);
            assert!(med < 0.01, "episode {k}: median |f − f_d| = {med}");
        }
    }
    // No re-entry chatter: at least 50 ms in free mode after each exit.
    for w in eps.windows(2) {
        let exit_t = rows[w[0].1.unwrap()].t;
        let next_hit = rows[w[1].0].t;
        assert!(
            next_hit - exit_t >= 0.05,
            "re-entry after {} s",
            next_hit - exit_t
        );
    }
    // events.csv agrees with the mode column.
    for (ev, &(h, e)) in out.state.log.events.iter().zip(&eps) {
        assert_eq!(ev.t_hit, rows[h].t);
        assert_eq!(ev.t_exit, Some(rows[e.unwrap()].t));
        assert_eq!(ev.exit_cause.as_str(), "guard");
    }
}

#[test]
fn literal_law_ends_with_a_named_cause() {
    // The literal law (contact_recovery = none, curvature = none) with the default gains: the
    // robot loses the disk after the impact and slides off along a straight τ until it leaves
    // the workspace.
    let m = model(
        "fig05-disk-pi",
        &[
            "controller.contact_recovery=\"none\"",
            "controller.curvature=\"none\"",
        ],
    );
    let (out, _) = run_rows(&m);
    assert_eq!(
        out.termination,
        Termination::LeftWorkspace,
        "{}",
        out.detail
    );
    assert!(out.state.time(&m) < 100.0);
}

#[test]
fn literal_law_converges_with_slow_gains() {
    // Gains found by a sweep: a free damping of 40 keeps the impact slow enough (≈ 1 cm/s)
    // for the literal force loop to hold the surface; convergence then takes ≈ 235 s.
    let m = model(
        "fig05-disk-pi",
        &[
            "controller.contact_recovery=none",
            "controller.curvature=none",
            "controller.k_d_free=40",
            "controller.k_d_contact=40",
            "controller.k_f=0.05",
            "controller.k_i=0.004",
            "sim.horizon=400",
        ],
    );
    let (out, rows) = run_rows(&m);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    assert_eq!(episodes(&rows).len(), 2);
}

#[test]
fn immediate_re_arm_chatters_at_the_exit() {
    let m = model("fig05-disk-pi", &["controller.re_arm=immediate"]);
    let (out, rows) = run_rows(&m);
    let eps = episodes(&rows);
    assert!(eps.len() > 4, "only {} episodes", eps.len());
    // Re-entries within one or two samples of an exit.
    let quick = eps
        .windows(2)
        .filter(|w| rows[w[1].0].t - rows[w[0].1.unwrap()].t <= 2.0 * m.period + 1e-12)
        .count();
    assert!(quick >= 3, "{quick} quick re-entries");
    assert_eq!(
        out.state.log.mode_switches as usize,
        rows.iter().filter(|r| r.switched).count()
    );
    assert!(out.state.log.mode_switches > 8);
}
