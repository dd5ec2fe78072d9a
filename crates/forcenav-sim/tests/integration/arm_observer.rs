//! Issue 16 item 3: link contact sensed from the joint torques (`robot.arm.sensing =
//! "tip+torque"`, the momentum observer of `forcenav_control::arm_control::observer`).
//!
//! The measurements replay a run's rows (encoders θ, θ̇, the commanded torque and the tip
//! sensor's f at each sample — exactly what the controller's own observer is fed) through a
//! shadow observer, and take the truth from the plant's contact search at the same states.
use crate::common;

use common::*;
use forcenav_control::arm_control::observer::LinkContact;
use forcenav_control::arm_control::{MomentumObserver, ObserverConfig};
use forcenav_sim::record::Row;
use forcenav_sim::world::arm_plant::ArmPlant;
use forcenav_sim::{run, Model, Termination};

/// After a true link contact ends, the observer's lag (K_O = 50/s: 20 ms) still holds some of
/// it: samples within this time of a contact are neither clear nor false (s).
const AFTERGLOW: f64 = 0.2;

#[derive(Default)]
struct Replay {
    /// Largest |eⱼ| over clear samples (no link contact within AFTERGLOW) (N·m).
    max_clear: f64,
    /// Largest |eⱼ| over samples in true link contact (N·m).
    max_contact: f64,
    /// Reports (rising edges) with no link contact within AFTERGLOW before them.
    false_reports: usize,
    /// Reports during or just after a true link contact.
    true_reports: usize,
    /// True link-contact intervals (onset times, s), and the onset-to-report delay of each
    /// that was reported (s).
    onsets: Vec<f64>,
    delays: Vec<f64>,
    /// Deepest true link penetration (m).
    deepest: f64,
    /// When max_clear was reached (s), and the tip force then (N).
    t_max_clear: f64,
    f_max_clear: f64,
    /// Every report: (t, the estimate, θ).
    reports: Vec<(f64, LinkContact, Vec<f64>)>,
}

impl std::fmt::Debug for Replay {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "max clear |e| {:.4} at {:.3} s, false {}, true {}, onsets {:?}, delays {:?}, {} reports",
            self.max_clear,
            self.t_max_clear,
            self.false_reports,
            self.true_reports,
            self.onsets,
            self.delays,
            self.reports.len()
        )
    }
}

fn replay(m: &Model, rows: &[Row], cfg: ObserverConfig) -> Replay {
    let arm = m.arm.as_ref().expect("an arm scenario");
    let mut plant = ArmPlant::new(arm.true_model.clone(), arm.link_radius, arm.sample_spacing);
    let mut obs =
        MomentumObserver::new(arm.kinematics.clone(), arm.dynamics.clone(), cfg, m.period);
    let mut out = Replay::default();
    let mut last_contact = f64::NEG_INFINITY;
    let mut in_contact = false;
    let mut reported = false;
    let mut pending: Option<f64> = None;
    let mut e = [0.0; 20];
    for r in rows {
        let j = r.joints.expect("arm rows hold the joints");
        let n = j.n;
        let c = plant.contact(&m.world, &j.q[..n], &j.qd[..n]);
        let depth = c.link_penetration[..n]
            .iter()
            .fold(0.0f64, |a, &b| a.max(b));
        let now_contact = depth > 0.0;
        out.deepest = out.deepest.max(depth);
        if now_contact && !in_contact {
            out.onsets.push(r.t);
            pending = Some(r.t);
        }
        in_contact = now_contact;
        if now_contact {
            last_contact = r.t;
        }
        let rep = obs.update(&j.q[..n], &j.qd[..n], r.f);
        if let Some(c) = rep {
            out.reports.push((r.t, c, j.q[..n].to_vec()));
        }
        let det = rep.is_some();
        obs.link_residual(&mut e[..n]);
        let emax = e[..n].iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        if now_contact {
            out.max_contact = out.max_contact.max(emax);
        } else if r.t - last_contact > AFTERGLOW && emax > out.max_clear {
            out.max_clear = emax;
            out.t_max_clear = r.t;
            out.f_max_clear = r.f.norm();
        }
        if det && !reported {
            if r.t - last_contact > AFTERGLOW {
                out.false_reports += 1;
            } else {
                out.true_reports += 1;
            }
        }
        // An onset counts as found at the first report at or after it (the observer may
        // already be reporting the contact before, on another link).
        if det {
            if let Some(t0) = pending.take() {
                out.delays.push(r.t - t0);
            }
        }
        reported = det;
        obs.applied(&j.tau[..n]);
    }
    out
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn observer_threshold_and_false_detections_under_the_table_3_model_errors() {
    // What the default detection (K_O = 50/s; 0.05 N·m + κ|D| with κ = 0.75, over 10
    // samples) must clear: the residual of the controller's wrong model along the paper's
    // trajectories (tip sensing, paper-robust: the trajectories of the hash test). Measured
    // max |e| away from link contacts: 0.005 N·m with the exact model, 0.20 / 0.43 / 1.38 N·m
    // with 10 / 20 / 50 % errors, all in the start transient (t ≈ 0.03 s, where the arm
    // accelerates from rest): a fixed threshold would need 1.4 N·m, the dynamic part covers
    // it. Zero false reports on the four runs; with the fixed 0.05 N·m alone (κ = 0):
    // 0 / 2 / 3 / 4.
    let cfg = ObserverConfig::example();
    println!(
        "{:<22} {:>10} {:>12} {:>7} {:>6} {:>8} {:>10}",
        "scenario", "max|e| clr", "max|e| link", "false", "true", "onsets", "deepest"
    );
    for name in [
        "fig12-arm-disk-pi",
        "fig17-arm-error-10",
        "fig17-arm-error-20",
        "fig17-arm-error-50",
    ] {
        let m = model(name, &[]);
        let (out, rows) = run_rows(&m);
        assert_eq!(out.termination, Termination::Converged, "{name}");
        let r = replay(&m, &rows, cfg);
        println!(
            "{name:<22} {:>10.4} {:>12.4} {:>7} {:>6} {:>8} {:>8.2} mm  delays {:?}",
            r.max_clear,
            r.max_contact,
            r.false_reports,
            r.true_reports,
            r.onsets.len(),
            r.deepest * 1e3,
            r.delays
        );
        println!(
            "   max clear at t = {:.3} s, |f| = {:.3} N",
            r.t_max_clear, r.f_max_clear
        );
        assert_eq!(r.false_reports, 0, "{name}: {r:?}");
        // Every true link contact (link 3 grazing the disk before the tip's hit, 0.45–0.63
        // mm deep) is reported, within 0.1 s (measured 12–62 ms).
        assert_eq!(r.delays.len(), r.onsets.len(), "{name}: {r:?}");
        assert!(r.delays.iter().all(|&d| d < 0.1), "{name}: {r:?}");
    }
}

/// fig12's arm with one disk of radius 3 cm above the middle of link 2 (index 1) at the start,
/// 5 mm clear of its capsule: on the way to the goal the elbow turns up into it; the tip's
/// straight path passes 15 cm away.
const LINK2_DISK: &str =
    "world.obstacles=[{kind = \"disk\", center = [0.370, 0.337], radius = 0.03}]";

#[test]
fn observer_finds_a_disk_pressing_link_2_and_locates_it() {
    // Measured from the replay of a tip-only run (the observer does not act): the delay from
    // the first true link contact to the report, and the distance from the estimated contact
    // point (on the axis) to the true one — the point of link 2's axis nearest the disk's
    // centre — while link 2 is the only link in contact.
    let m = model(
        "fig12-arm-disk-pi",
        &[LINK2_DISK, "sim.horizon=5", "robot.arm.sensing=\"tip\""],
    );
    let (out, rows) = run_rows(&m);
    let arm = out.state.controller.arm().unwrap();
    let k = m.world.obstacles.len();
    let first = |link: usize| arm.unsensed[link * k].t_first;
    let (t2, t3) = (first(1), first(2));
    println!("link 2 in contact from {t2:.3} s, link 3 from {t3:.3} s");
    assert!(t2 > 0.1 && t3 > t2 + 0.2, "{t2} {t3}");
    let r = replay(&m, &rows, ObserverConfig::example());
    assert_eq!(r.false_reports, 0, "{r:?}");
    let delay = r.delays[0];
    let kin = &m.arm.as_ref().unwrap().kinematics;
    let centre = forcenav_control::math::vec2(0.370, 0.337);
    let mut worst = 0.0f64;
    let (mut count, mut unlocated) = (0, 0);
    let mut errors = Vec::new();
    for (t, c, q) in &r.reports {
        if *t >= t3 {
            break;
        }
        assert_eq!(c.link, 1, "at {t}: {c:?}");
        if !c.located {
            unlocated += 1;
            continue;
        }
        let (a, b) = (kin.point_on_link(q, 1, 0.0), kin.point_on_link(q, 1, 0.3));
        let u = (b - a) / 0.3;
        let s_true = (centre - a).dot(&u).clamp(0.0, 0.3);
        let truth = a + s_true * u;
        worst = worst.max((c.point - truth).norm());
        errors.push((c.point - truth).norm());
        // The obstacle point lies between the axis and the disk's centre.
        assert!(
            (c.obstacle_point - centre).norm() < (c.point - centre).norm(),
            "{t} {c:?} {s_true}"
        );
        count += 1;
    }
    println!(
        "disk on link 2: reported {:.1} ms after the first contact; {count} reports before \
         link 3 touches ({unlocated} not located), location error median {:.2} mm, worst {:.2} mm",
        delay * 1e3,
        median(&mut errors) * 1e3,
        worst * 1e3
    );
    // 15 ms measured: a lag crossing of a few samples plus the 10 of persistence.
    assert!(delay < 0.03, "{delay}");
    assert!(count > 100);
    // Measured: median 5.6 mm, worst 17.6 mm — in the first 0.15 s under 5 mm; later the
    // tip-only controller presses link 2 ever harder (the force grows by ~1 N per 10 ms to
    // 20 N) and r, a 20 ms lag of τ_ext, trails it. Most reports are not located: link 2
    // turns towards perpendicular to link 1 (|a| < 0.15 l₂), where s is ill-conditioned.
    assert!(median(&mut errors) < 0.01, "{errors:?}");
    assert!(worst < 0.025, "{worst}");
}

#[test]
fn torque_sensing_moves_a_pressed_link_off_the_disk() {
    // The same world, the arm's own sensing: with the tip only, link 2 and then link 3 lie
    // on the disk for the whole run (a silent link deadlock of issue 16); with the observer
    // the estimated contact points enter the touched points and the null space lifts the
    // links off.
    let mut time = Vec::new();
    for sensing in ["tip", "tip+torque"] {
        let s = format!("robot.arm.sensing=\"{sensing}\"");
        let m = model("fig12-arm-disk-pi", &[LINK2_DISK, "sim.horizon=20", &s]);
        let out = run(&m, &mut ());
        let arm = out.state.controller.arm().unwrap();
        let t: f64 = arm.unsensed.iter().map(|u| u.contact_time).sum();
        let deep = arm
            .unsensed
            .iter()
            .fold(0.0f64, |a, u| a.max(u.max_penetration));
        let touched = arm.controller.robot().touched().len();
        println!(
            "{sensing:>10}: {:?}, link contact {t:.2} s, deepest {:.2} mm, {touched} touched points, final distance {:.4} m",
            out.termination,
            deep * 1e3,
            (out.state.x - m.goal).norm()
        );
        time.push(t);
    }
    assert!(time[1] < 0.5 * time[0], "{time:?}");
}

#[test]
fn fig12_with_torque_sensing_under_the_new_defaults_converges_with_guard_ended_episodes() {
    // The new defaults (`controller.preset = "default"`: the options of issue 16) with
    // tip+torque sensing (now the default) on fig12: the observer reports link 3's graze of the disk before
    // the tip's first hit (2 samples), and the run still converges with both episodes ended
    // by the guard (measured 63.5 s).
    //
    // fig17-arm-error-50 with tip+torque used to end `unsafe` here: see
    // observer_echo_of_an_ended_graze_is_not_reported_as_a_contact_on_the_link_before_it.
    let m = model(
        "fig12-arm-disk-pi",
        &[
            "controller.preset=\"default\"",
            "robot.arm.sensing=\"tip+torque\"",
        ],
    );
    let out = run(&m, &mut ());
    let ev = &out.state.log.events;
    let obs = out
        .state
        .controller
        .arm()
        .unwrap()
        .controller
        .robot()
        .observer()
        .expect("tip+torque sensing is selected");
    println!(
        "fig12, new defaults: {:?} at {:?} s, {:?}, {} samples reported",
        out.termination,
        out.state.t_converged,
        ev.iter().map(|e| e.exit_cause.as_str()).collect::<Vec<_>>(),
        obs.detections()
    );
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    assert_eq!(ev.len(), 2);
    assert!(ev.iter().all(|e| e.exit_cause.as_str() == "guard"));
    assert!(obs.detections() > 0);
}

#[test]
fn fig12_and_fig17_under_the_new_defaults_converge_with_two_guard_exits() {
    // Issue 16, "what it must show" 2: under the new defaults (limits, the bounded null
    // space, the stall test, tip+torque sensing with joint-space detours — paper-notes
    // §2.16f) the paper's arm runs still converge, each with two guard-ended episodes.
    for name in [
        "fig12-arm-disk-pi",
        "fig17-arm-error-10",
        "fig17-arm-error-20",
        "fig17-arm-error-50",
    ] {
        let m = model(name, &["controller.preset=\"default\""]);
        let out = run(&m, &mut ());
        let ev = &out.state.log.events;
        assert_eq!(
            out.termination,
            Termination::Converged,
            "{name}: {}",
            out.detail
        );
        assert_eq!(ev.len(), 2, "{name}");
        assert!(
            ev.iter().all(|e| e.exit_cause.as_str() == "guard"),
            "{name}: {:?}",
            ev.iter().map(|e| e.exit_cause.as_str()).collect::<Vec<_>>()
        );
    }
}

#[test]
fn observer_echo_of_an_ended_graze_is_not_reported_as_a_contact_on_the_link_before_it() {
    // What went wrong: fig17-arm-error-50 under the new defaults with tip+torque sensing ended
    // `unsafe` (joint 3 at 3.03 rad/s at 8.97 s). Link 3's graze of the disk at 1.7 s ended;
    // its residual decayed on every joint together, joint 3's fell below the threshold first,
    // and for 40 ms the observer reported a contact on link 2 at (0.22, 0.36), 0.3 m from any
    // obstacle. Those touched points later drove the bounded null space at ‖h‖ = 20–70 rad/s
    // as link 2 swept past them. The observer now subtracts the echo of a contact that is no
    // longer seen on its link. Measured after the fix: the four arm runs converge, every
    // episode ended by the guard (fig12, fig17-10 and -50: 2 episodes; fig17-20: 3).
    for name in [
        "fig12-arm-disk-pi",
        "fig17-arm-error-10",
        "fig17-arm-error-20",
        "fig17-arm-error-50",
    ] {
        let m = model(
            name,
            &[
                "controller.preset=\"default\"",
                "robot.arm.sensing=\"tip+torque\"",
            ],
        );
        let out = run(&m, &mut ());
        let ev = &out.state.log.events;
        let obs = out
            .state
            .controller
            .arm()
            .unwrap()
            .controller
            .robot()
            .observer()
            .expect("tip+torque sensing is selected");
        println!(
            "{name}: {:?} at {:?} s, exits {:?}, {} samples reported, {} echo samples",
            out.termination,
            out.state.t_converged,
            ev.iter().map(|e| e.exit_cause.as_str()).collect::<Vec<_>>(),
            obs.detections(),
            obs.echoes()
        );
        assert_eq!(
            out.termination,
            Termination::Converged,
            "{name}: {}",
            out.detail
        );
        assert!((2..=3).contains(&ev.len()), "{name}: {} episodes", ev.len());
        assert!(
            ev.iter().all(|e| e.exit_cause.as_str() == "guard"),
            "{name}: {:?}",
            ev.iter().map(|e| e.exit_cause.as_str()).collect::<Vec<_>>()
        );
        if name == "fig17-arm-error-50" {
            // The graze's end is where the echo is taken.
            assert!(obs.echoes() > 0);
        }
    }
}
