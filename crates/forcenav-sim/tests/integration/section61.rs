//! Issue: Section 6.1 in full — maze, noise and dead-zone, stiffness, unreachable goals, and
//! the multiple-Lyapunov monitor on real runs.
use crate::common;

use common::*;
use forcenav_sim::analysis::monitor::{analyse, MonitorParams};
use forcenav_sim::{run, Spec, Termination};

#[test]
fn fig09_maze_converges_with_the_episodes_of_its_story() {
    let m = model("fig09-maze", &[]);
    let (out, rows) = run_rows(&m);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    let ev = &out.state.log.events;
    assert_eq!(ev.len(), 2, "{ev:?}");
    // 1: the box's top bar from inside (y = 0.45 − 0.01), leaving on the left wall's outside.
    assert!((ev[0].x_hit.y - 0.44).abs() < 2e-3 && ev[0].x_hit.x > 0.45);
    let e0 = ev[0].x_exit.unwrap();
    assert!(
        (e0.x - 0.44).abs() < 2e-3 && e0.y < 0.45,
        "first exit {e0:?}"
    );
    // 2: the outer wall's underside (y = 0.52 − 0.01), leaving over its top (y = 0.53).
    assert!((ev[1].x_hit.y - 0.51).abs() < 2e-3);
    let e1 = ev[1].x_exit.unwrap();
    assert!((e1.y - 0.53).abs() < 2e-3, "second exit {e1:?}");
    for (k, &(h, e)) in episodes(&rows).iter().enumerate() {
        let (hit, exit) = (&rows[h], &rows[e.unwrap()]);
        assert!(
            exit.phi < hit.phi && -exit.grad.dot(&(exit.f / exit.f.norm())) < 0.0,
            "episode {k}"
        );
        assert!(exit.v.norm() < hit.v.norm());
    }
    let rep = analyse(&out.state.log.switches, &MonitorParams::of(&m));
    assert!(rep.theorem4_holds, "{}", rep.verdict);
}

#[test]
fn fig05_monitor_verdict_holds() {
    let m = model("fig05-disk-pi", &[]);
    let out = run(&m, &mut ());
    let rep = analyse(&out.state.log.switches, &MonitorParams::of(&m));
    assert!(
        rep.theorem4_holds && rep.p_positive_definite,
        "{}",
        rep.verdict
    );
    assert_eq!(rep.v_nc_entries.len(), 3);
    assert_eq!(rep.v_c_entries.len(), 2);
    assert!(rep
        .exits
        .iter()
        .all(|e| e.prop5_conditions && e.v_nc_decreased));
    // The simplified test ran: the strict bound (≈ 0.014) never held at an exit.
    assert!(rep.exits.iter().all(|e| !e.strict_bound_held));
}

fn stats(name: &str) -> (Termination, u64, f64) {
    let m = model(name, &[]);
    let out = run(&m, &mut ());
    (
        out.termination,
        out.state.log.free_space_switches,
        out.state.log.spurious_contact_samples as f64 * m.period,
    )
}

#[test]
fn noise_without_dead_zone_chatters_and_the_dead_zone_removes_most_of_it() {
    let (t1, s1, c1) = stats("fig08-noise-1mN");
    let (t1d, s1d, c1d) = stats("fig08-noise-1mN-deadzone");
    let (t5, s5, c5) = stats("fig08-noise-5mN");
    let (t5d, s5d, c5d) = stats("fig08-noise-5mN-deadzone");
    // Without the dead-zone every noisy free sample reads as a contact.
    assert!(s1 > 10_000 && s5 > 2_000, "{s1} {s5}");
    assert_eq!(t1, Termination::Horizon);
    assert_eq!(t5, Termination::Horizon);
    // With it, the runs converge and the chatter drops.
    assert_eq!(t1d, Termination::Converged);
    assert_eq!(t5d, Termination::Converged);
    assert!(
        s1 as f64 >= 10.0 * s1d as f64,
        "1 mN: {s1} → {s1d} switches"
    );
    // At 5 mN the baseline's false episodes last ~40 samples, so it switches less often but
    // sits in spurious contact almost all the time: the switch count drops ~8×, the spurious
    // contact time ~30×.
    assert!(s5 as f64 >= 5.0 * s5d as f64, "5 mN: {s5} → {s5d} switches");
    assert!(
        c1 >= 5.0 * c1d && c5 >= 10.0 * c5d,
        "spurious time {c1}→{c1d}, {c5}→{c5d}"
    );
}

#[test]
fn dead_zone_false_trigger_rate_is_the_rayleigh_tail() {
    // P(‖n‖ > 3σ) for 2-D Gaussian noise = e^{−9/2} ≈ 1.11 %.
    let m = model("fig08-noise-1mN-deadzone", &[]);
    let out = run(&m, &mut ());
    let s = &out.state;
    let rate = s.log.false_triggers as f64 / s.log.armed_free_samples as f64;
    let p = (-4.5f64).exp();
    // ~50 000 armed samples: binomial standard error ≈ 0.05 %; allow 4σ.
    let se = (p * (1.0 - p) / s.log.armed_free_samples as f64).sqrt();
    assert!((rate - p).abs() < 4.0 * se, "rate {rate} vs {p} ± {se}");
}

#[test]
fn stiffer_surfaces_give_larger_force_transients_but_the_same_outcome() {
    let mut last_force = 0.0;
    let mut last_pen = f64::INFINITY;
    for k in [
        "stiffness-1e3",
        "stiffness-1e4",
        "stiffness-1e5",
        "stiffness-1e6",
    ] {
        let m = model(k, &[]);
        let out = run(&m, &mut ());
        assert_eq!(
            out.termination,
            Termination::Converged,
            "{k}: {}",
            out.detail
        );
        assert_eq!(out.state.log.events.len(), 2, "{k}");
        assert!(
            out.state.max_force > last_force,
            "{k}: peak force did not grow"
        );
        assert!(
            out.state.max_penetration < last_pen,
            "{k}: penetration did not shrink"
        );
        last_force = out.state.max_force;
        last_pen = out.state.max_penetration;
    }
}

#[test]
fn a_goal_inside_a_closed_ring_ends_unreachable() {
    // A 12-gon of capsules (one smooth-union obstacle) of radius 0.08 round the goal.
    let (gx, gy, r) = (0.4, 0.55, 0.08);
    let mut members = String::new();
    for i in 0..12 {
        let a0 = i as f64 * std::f64::consts::TAU / 12.0;
        let a1 = (i + 1) as f64 * std::f64::consts::TAU / 12.0;
        members.push_str(&format!(
            "  {{ kind = \"capsule\", a = [{}, {}], b = [{}, {}], radius = 0.01 }},\n",
            gx + r * a0.cos(),
            gy + r * a0.sin(),
            gx + r * a1.cos(),
            gy + r * a1.sin()
        ));
    }
    let src = format!(
        "name = \"ring\"\nstart = [0.6, 0.25]\ngoal = [{gx}, {gy}]\n[world]\n[[world.obstacles]]\nkind = \"group\"\nmembers = [\n{members}]\n[sim]\nhorizon = 300.0\n"
    );
    let m = Spec::from_toml(&src).unwrap().compile().unwrap();
    let out = run(&m, &mut ());
    assert_eq!(out.termination, Termination::Unreachable, "{}", out.detail);
    assert!(out.state.time(&m) < 300.0);
    assert_eq!(out.state.log.events.len(), 1);
}

#[test]
fn sustained_chatter_ends_the_run_as_zeno() {
    // fig08-noise-1mN switches ≈ 300 times a second (the paper's literal detector on noise);
    // with a Zeno cap of 100/s sustained over 1 s the run must stop with that named cause.
    let m = model("fig08-noise-1mN", &["sim.zeno_rate=100.0"]);
    let out = run(&m, &mut ());
    assert_eq!(out.termination, Termination::Zeno, "{}", out.detail);
    assert!(
        out.state.time(&m) < 5.0,
        "stopped only at {}",
        out.state.time(&m)
    );
    assert!(out.detail.contains("Zeno"));
}
