//! Reliability of the `forcenav` binary: an interrupted run leaves nothing half-written
//! (SIGKILL, SIGINT), existing output directories are replaced or refused, `validate`'s exit
//! codes, a diverging run is reported as `diverged` (not NaN rows), usage exit codes.
use crate::common::{self, bin, forcenav, stderr};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    common::tmp("reliability", name)
}

/// The `.NAME.tmp-*` directories in `dir`.
fn temp_dirs(dir: &Path, name: &str) -> Vec<PathBuf> {
    let prefix = format!(".{name}.tmp-");
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(&prefix))
        })
        .collect()
}

/// Starts a long trap-pi run writing into `dir/out` (300 s simulated, not stopping at
/// convergence) and waits until its temporary directory appears.
fn start_long_run(dir: &Path) -> Child {
    let mut child = bin()
        .args([
            "run",
            "trap-pi",
            "--out",
            "out",
            "--set",
            "sim.stop_at_convergence=false",
            "--set",
            "sim.horizon=300",
        ])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let t0 = Instant::now();
    while temp_dirs(dir, "out").is_empty() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before its temporary directory was seen");
        }
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "no .out.tmp-* directory within 10 s"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child
}

const RUN_FILES: [&str; 5] = [
    "trajectory.csv",
    "events.csv",
    "summary.json",
    "stability.json",
    ".forcenav-run",
];

#[test]
fn sigkill_midway_leaves_no_output_and_the_rerun_completes() {
    let d = tmp("sigkill");
    let mut child = start_long_run(&d);
    child.kill().unwrap(); // SIGKILL: no handler runs
    let status = child.wait().unwrap();
    assert!(!status.success());
    assert!(
        !d.join("out").exists(),
        "a killed run left a (partial) output directory"
    );
    // The killed process could not clean up: its temporary directory stays behind.
    let stale = temp_dirs(&d, "out");
    assert_eq!(
        stale.len(),
        1,
        "expected the killed run's temporary directory"
    );
    // Rerun to completion (short horizon): the stale directory does not get in the way.
    let o = forcenav(
        &["run", "trap-pi", "--out", "out", "--set", "sim.horizon=2"],
        &d,
    );
    assert_eq!(o.status.code(), Some(1), "horizon ⇒ exit 1: {}", stderr(&o));
    for f in RUN_FILES {
        assert!(d.join("out").join(f).is_file(), "out/{f} missing");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["termination"], "horizon");
    // Only the killed process's directory may remain; the rerun's own is gone.
    let left = temp_dirs(&d, "out");
    assert!(
        left.iter().all(|p| stale.contains(p)),
        "the rerun left its temporary directory: {left:?}"
    );
}

#[test]
fn sigint_removes_the_temporary_directory_and_exits_130() {
    let d = tmp("sigint");
    let child = start_long_run(&d);
    let pid = child.id().to_string();
    let k = Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .expect("kill runs");
    assert!(k.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "Ctrl-C must exit 130: {}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("interrupted"), "stderr: {}", stderr(&o));
    assert!(!d.join("out").exists(), "an interrupted run left out/");
    assert_eq!(
        temp_dirs(&d, "out"),
        Vec::<PathBuf>::new(),
        "Ctrl-C left a temporary directory"
    );
}

#[test]
fn forcenav_directories_are_replaced_others_refused_unless_forced() {
    let d = tmp("replace");
    let run = |out: &str, force: bool| {
        let mut args = vec!["run", "fig11-normal-hit", "--out", out, "--every", "100"];
        if force {
            args.push("--force");
        }
        forcenav(&args, &d)
    };
    // A directory forcenav wrote (it holds .forcenav-run) is replaced on rerun.
    let o = run("r", false);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(d.join("r/.forcenav-run").is_file());
    std::fs::write(d.join("r/stale.txt"), "from before").unwrap();
    let o = run("r", false);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        !d.join("r/stale.txt").exists(),
        "the old directory was not replaced"
    );
    for f in RUN_FILES {
        assert!(d.join("r").join(f).is_file(), "r/{f} missing");
    }
    // Any other directory is refused with exit 2 and left untouched.
    std::fs::create_dir_all(d.join("mine")).unwrap();
    std::fs::write(d.join("mine/keep.txt"), "precious").unwrap();
    let o = run("mine", false);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "stderr: {}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(d.join("mine/keep.txt")).unwrap(),
        "precious"
    );
    assert!(!d.join("mine/trajectory.csv").exists());
    assert!(temp_dirs(&d, "mine").is_empty());
    // An existing plain file is not a forcenav directory either.
    std::fs::write(d.join("afile"), "x").unwrap();
    let o = run("afile", false);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(d.join("afile")).unwrap(), "x");
    // --force replaces it.
    let o = run("mine", true);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(d.join("mine/trajectory.csv").is_file());
    assert!(d.join("mine/.forcenav-run").is_file());
    assert!(!d.join("mine/keep.txt").exists());
}

fn fig05_source() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper/fig05-disk-pi.toml"),
    )
    .unwrap()
}

#[test]
fn validate_exit_codes_and_gain_warnings() {
    let d = tmp("validate");
    let good = fig05_source();
    std::fs::write(d.join("good.toml"), &good).unwrap();
    let o = forcenav(&["validate", "good.toml"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        !stderr(&o).contains("warning"),
        "fig05 meets (23): {}",
        stderr(&o)
    );
    let o = forcenav(&["validate", "--strict", "good.toml"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    // K_D = 2 breaks (23) (K_D > 3): a warning, exit 0; an error with --strict.
    assert!(good.contains("k_d_contact = 30.0"));
    let weak = good.replace("k_d_contact = 30.0", "k_d_contact = 2.0");
    std::fs::write(d.join("weak.toml"), weak).unwrap();
    let o = forcenav(&["validate", "weak.toml"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("warning") && e.contains("(23)"), "stderr: {e}");
    assert!(e.contains("k_d_contact = 2"), "names the gain: {e}");
    let o = forcenav(&["validate", "--strict", "weak.toml"], &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));

    // A missing file.
    let o = forcenav(&["validate", "no-such-file.toml"], &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no-such-file.toml"),
        "stderr: {}",
        stderr(&o)
    );
}

/// Runs fig05 with `set` overrides into `dir/div`; returns the output and summary.json.
fn run_fig05(dir: &Path, set: &[&str]) -> (Output, serde_json::Value) {
    let mut args = vec!["run", "fig05-disk-pi", "--out", "div"];
    for s in set {
        args.extend(["--set", s]);
    }
    let o = forcenav(&args, dir);
    let s = std::fs::read_to_string(dir.join("div/summary.json"))
        .unwrap_or_else(|e| panic!("no summary.json ({e}): {}", stderr(&o)));
    (o, serde_json::from_str(&s).unwrap())
}

/// A state that becomes non-finite ends the run `diverged`, naming the time and the
/// variable, with the step-size hint, and trajectory.csv holds no NaN positions.
///
/// A mass of 1e-300 kg makes the contact acceleration Kδ/m overflow at the first touch (and
/// the spring period 2π√(m/K) ≈ 6e-152 s far below the step). The brief's example, K = 1e9
/// with one substep, does not diverge: see `coarse_step_for_the_stiffness_is_diverged`.
#[test]
fn a_diverging_run_ends_diverged_with_time_and_variable_and_a_hint() {
    let d = tmp("diverge");
    let (o, s) = run_fig05(&d, &["robot.mass=1e-300", "sim.plant_substeps=1"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(s["termination"], "diverged", "{s}");
    let detail = s["termination_detail"].as_str().unwrap();
    assert!(detail.contains("t = "), "no time in {detail:?}");
    assert!(
        ["x ", "ẋ ", "actuator command", "φ(x)"]
            .iter()
            .any(|v| detail.contains(v)),
        "no variable in {detail:?}"
    );
    // The time named is a number within the run.
    let t: f64 = detail
        .split("t = ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no parsable time in {detail:?}"));
    let sim_time = s["sim_time"].as_f64().unwrap();
    assert!(
        t.is_finite() && t > 0.0 && t <= sim_time + 1e-9,
        "t = {t}, sim_time = {sim_time}"
    );
    // No NaN rows: every logged position is finite.
    let traj = std::fs::read_to_string(d.join("div/trajectory.csv")).unwrap();
    let mut lines = traj.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (ix, iy) = (
        header.iter().position(|c| *c == "x").unwrap(),
        header.iter().position(|c| *c == "y").unwrap(),
    );
    let mut n = 0;
    for l in lines {
        let cols: Vec<&str> = l.split(',').collect();
        for i in [ix, iy] {
            let v: f64 = cols[i].parse().unwrap();
            assert!(v.is_finite(), "non-finite position in row {l}");
        }
        n += 1;
    }
    assert!(n > 0, "no rows");
    let e = stderr(&o);
    assert!(e.contains("hint:"), "stderr: {e}");
    assert!(
        e.contains("2π√(m/K)"),
        "the hint compares h with 2π√(m/K): {e}"
    );
}

/// Regression: with K = 1e9 N/m and one RK4 substep per 1 ms (h·√(K/m) ≈ 32, far outside
/// RK4's stability region) the first touch ejected the robot at ~430 m/s from a 5 cm/s impact
/// and the run ended `left_workspace` with no hint, because only non-finite values counted as
/// divergence. A speed beyond `sim.max_speed` (100 m/s) now ends it `diverged`.
#[test]
fn coarse_step_for_the_stiffness_is_diverged() {
    let d = tmp("coarse");
    let (o, s) = run_fig05(&d, &["world.stiffness=1e9", "sim.plant_substeps=1"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(s["termination"], "diverged", "{}", s["termination_detail"]);
    assert!(
        stderr(&o).contains("2π√(m/K)"),
        "no step-size hint: {}",
        stderr(&o)
    );
}

// What went wrong: the divergence hint computed the plant step from `sim.plant_substeps` of
// the scenario, but a scenario that gives `sim.plant_rate` gets its substeps from the
// compiler (plant_rate / control_rate), which never writes them back: fig05 keeps
// `plant_substeps = 10` while `sim.plant_rate = 1000` runs one substep per 1 ms period, and
// the hint named h = 1e-4 s and told the user to raise plant_substeps (which then
// contradicts plant_rate).
/// Regression: the divergence hint names the compiled plant step (one substep of 1 ms here)
/// and the key that sets it, `sim.plant_rate`.
#[test]
fn divergence_hint_names_the_plant_rate_step() {
    let d = tmp("plant-rate-hint");
    let (o, s) = run_fig05(&d, &["world.stiffness=1e9", "sim.plant_rate=1000"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(s["termination"], "diverged", "{}", s["termination_detail"]);
    let e = stderr(&o);
    assert!(e.contains("hint:"), "no hint: {e}");
    assert!(
        e.contains("h = 1.000e-3 s (plant substeps per control period: 1)"),
        "the hint does not name the compiled step h = 1/(1000 Hz × 1): {e}"
    );
    assert!(e.contains("raise sim.plant_rate"), "{e}");
    assert!(!e.contains("raise sim.plant_substeps"), "{e}");
}

/// Regression: `world.damping = 1e308` diverged at the first touch and the hint blamed the
/// gains ("look at the gains: `forcenav check` tests (23)") although the plant step resolves
/// the spring; the Hunt–Crossley term K c δ δ̇ was the stiff part.
#[test]
fn a_huge_contact_damping_gets_the_damping_hint() {
    let d = tmp("damping");
    let (o, s) = run_fig05(&d, &["world.damping=1e308"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(s["termination"], "diverged", "{}", s["termination_detail"]);
    let e = stderr(&o);
    assert!(e.contains("hint: world.damping"), "{e}");
    assert!(!e.contains("look at the gains"), "{e}");
}

#[test]
fn usage_errors_exit_2() {
    let d = tmp("usage");
    let o = forcenav(
        &["run", "fig11-normal-hit", "--out", "r", "--every", "0"],
        &d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!d.join("r").exists(), "--every 0 wrote output");
    let o = forcenav(&["frobnicate"], &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = forcenav(&[], &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// Every entry of `dir` (hidden ones included), sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Sends `signal` (a `kill` name: TERM, HUP, INT) to `child` and returns its output.
fn signal(child: Child, signal: &str) -> Output {
    let k = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(k.success());
    child.wait_with_output().unwrap()
}

/// `signal` to a long `run`: exit 130, a one-line message, nothing beside the output.
fn signal_ends_a_run_cleanly(name: &str, sig: &str) {
    let d = tmp(name);
    let child = start_long_run(&d);
    let o = signal(child, sig);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "SIG{sig} must exit 130: {err}");
    assert!(
        err.contains("interrupted") && err.contains(&format!("SIG{sig}")),
        "stderr: {err}"
    );
    assert!(err.contains("partial output removed"), "stderr: {err}");
    assert_eq!(
        entries(&d),
        Vec::<String>::new(),
        "SIG{sig} left something beside the output"
    );
}

#[test]
fn sigterm_removes_the_temporary_and_exits_130() {
    signal_ends_a_run_cleanly("sigterm", "TERM");
}

#[test]
fn sighup_removes_the_temporary_and_exits_130() {
    signal_ends_a_run_cleanly("sighup", "HUP");
}

#[test]
fn sigterm_during_paper_removes_the_temporary_and_exits_130() {
    let d = tmp("sigterm-paper");
    let child = bin()
        .args(["paper", "--out", "report"])
        .current_dir(&d)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let t0 = Instant::now();
    while temp_dirs(&d, "report").is_empty() {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "no .report.tmp-* directory within 20 s"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // Let the parallel runs write into report's temporary for a while.
    std::thread::sleep(Duration::from_secs(1));
    let o = signal(child, "TERM");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "SIGTERM must exit 130: {err}");
    assert!(
        err.contains("SIGTERM") && err.contains("partial output removed"),
        "stderr: {err}"
    );
    assert_eq!(
        entries(&d),
        Vec::<String>::new(),
        "SIGTERM left something beside report/"
    );
}

/// Equal-length runs started together into one `--out` (several rounds of three): each
/// exits 0 or 1, never 3, the later ones wait for the writer and say so, and afterwards only
/// the complete output directory remains beside it.
#[test]
fn two_runs_into_one_out_do_not_race() {
    let d = tmp("race");
    let start = || {
        bin()
            .args([
                "run",
                "fig05-disk-pi",
                "--out",
                "same",
                "--set",
                "sim.horizon=20",
            ])
            .current_dir(&d)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary starts")
    };
    let mut waited = 0;
    for round in 0..6 {
        let children: Vec<Child> = (0..3).map(|_| start()).collect();
        for c in children {
            let o = c.wait_with_output().unwrap();
            waited += stderr(&o).contains("waiting for PID ") as usize;
            assert!(
                matches!(o.status.code(), Some(0 | 1)),
                "round {round}: a concurrent run exited {:?}: {}",
                o.status.code(),
                stderr(&o)
            );
        }
        assert_eq!(
            entries(&d),
            ["same"],
            "round {round}: only the output directory may remain beside it"
        );
        for f in RUN_FILES {
            assert!(d.join("same").join(f).is_file(), "same/{f} missing");
        }
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("same/summary.json")).unwrap())
                .unwrap();
        assert_eq!(s["scenario"], "fig05-disk-pi");
    }
    // Started together, the later ones wait for the writer (each run takes ~0.2 s, far
    // longer than the start-up skew), saying so.
    assert!(waited > 0, "no run waited for another one's lock");
}
