//! Sweeps: determinism across threads and shards, resume (torn line, changed file), merge
//! refusals and missing indices, the refusals of the sweep file, array overrides, Wilson
//! intervals in summary.json. Every sweep here is tiny (horizons of a few seconds).

use std::path::{Path, PathBuf};

use forcenav_lab::sweep::{self, Build, ExecOptions, Plan, Shard, SweepError};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("forcenav-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn build() -> Build {
    Build {
        version: "0.0.0-test".into(),
        commit: "test".into(),
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A noisy base (so that seeds differ), 2 × 2 grid, 2 seeds: 8 runs of 1.5 s.
const SMALL: &str = r#"
base = "fig08-noise-1mN"
seeds = 2
seed = 5
[set]
"sim.horizon" = 1.5
[grid]
"controller.k_f" = [0.05, 0.1]
"world.obstacles[0].radius" = [0.03, 0.04]
"#;

fn opts(threads: usize, shard: Option<Shard>) -> ExecOptions {
    ExecOptions {
        threads,
        shard,
        resume: false,
        keep_runs: None,
    }
}

fn run(plan: &Plan, out: &Path, o: &ExecOptions) -> sweep::ExecReport {
    sweep::execute(plan, out, o, &build(), &|_, _| {}).unwrap()
}

/// runs.csv without its last column (wall_s).
fn without_wall(p: &Path) -> Vec<String> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

#[test]
fn runs_csv_is_identical_across_threads_and_shards() {
    let d = tmp("determinism");
    let f = write(&d, "small.toml", SMALL);
    let plan = Plan::load(&f).unwrap();
    assert_eq!(plan.total(), 8);
    let r1 = run(&plan, &d.join("t1"), &opts(1, None));
    assert!(r1.summary_written && r1.ran == 8);
    run(&plan, &d.join("t2"), &opts(2, None));
    let a = without_wall(&d.join("t1/runs.csv"));
    assert_eq!(a.len(), 9);
    assert_eq!(a, without_wall(&d.join("t2/runs.csv")));
    // The columns, the grid values as written, the seeds seed + k.
    assert!(
        a[0].starts_with("index,controller.k_f,world.obstacles[0].radius,seed,world,termination,")
    );
    assert!(a[1].starts_with("0,0.05,0.03,5,,"), "{}", a[1]);
    assert!(a[2].starts_with("1,0.05,0.03,6,,"), "{}", a[2]);
    assert!(a[3].starts_with("2,0.05,0.04,5,,"), "{}", a[3]);
    // Noise seeds differ: the two seeds of a point give different results.
    let results = |l: &str| l.split(',').skip(4).map(String::from).collect::<Vec<_>>();
    assert_ne!(results(&a[1]), results(&a[2]));
    // summary.json is byte-identical.
    let s1 = std::fs::read(d.join("t1/summary.json")).unwrap();
    assert_eq!(s1, std::fs::read(d.join("t2/summary.json")).unwrap());
    // Three shards, merged, give the same runs.csv and summary.json.
    let mut dirs = Vec::new();
    for i in 0..3 {
        let dir = d.join(format!("s{i}"));
        let r = run(
            &plan,
            &dir,
            &opts(2, Some(Shard::parse(&format!("{i}/3")).unwrap())),
        );
        assert!(!r.summary_written, "a shard has no summary");
        assert!(!dir.join("summary.json").exists());
        dirs.push(dir);
    }
    let m = sweep::merge(&d.join("merged"), &dirs).unwrap();
    assert!(m.missing.is_empty() && m.summary_written && m.runs == 8);
    assert_eq!(a, without_wall(&d.join("merged/runs.csv")));
    assert_eq!(s1, std::fs::read(d.join("merged/summary.json")).unwrap());
}

#[test]
fn summary_counts_runs_with_wilson_intervals() {
    let d = tmp("summary");
    let f = write(&d, "small.toml", SMALL);
    let plan = Plan::load(&f).unwrap();
    run(&plan, &d.join("o"), &opts(2, None));
    let s: sweep::SweepSummary =
        serde_json::from_str(&std::fs::read_to_string(d.join("o/summary.json")).unwrap()).unwrap();
    assert_eq!(s.runs, 8);
    assert_eq!(s.points.len(), 4);
    assert!(s.points.iter().all(|p| p.stats.runs == 2));
    // 1.5 s is too short to reach the goal: every run ends at the horizon.
    assert_eq!(s.overall.terminations.get("horizon"), Some(&8));
    assert_eq!(s.overall.converged, 0);
    let [lo, hi] = s.overall.success_wilson95;
    assert_eq!(lo, 0.0);
    let z2 = sweep::stats::Z95 * sweep::stats::Z95;
    assert!((hi - z2 / (8.0 + z2)).abs() < 1e-12, "{hi}");
    assert_eq!(s.points[1].values, vec!["0.05", "0.04"]);
    assert!(s.overall.time_to_goal.is_none());
    assert_eq!(s.overall.peak_force.as_ref().unwrap().n, 8);
}

#[test]
fn resume_drops_a_torn_line_and_runs_the_rest() {
    let d = tmp("resume");
    let f = write(&d, "small.toml", SMALL);
    let plan = Plan::load(&f).unwrap();
    run(&plan, &d.join("full"), &opts(2, None));
    let full = without_wall(&d.join("full/runs.csv"));
    // A journal cut after three rows and in the middle of the fourth, as a kill leaves it.
    let out = d.join("cut");
    run(&plan, &out, &opts(1, None));
    let text = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let cut = format!("{}\n{}", lines[..4].join("\n"), &lines[4][..10]);
    std::fs::write(out.join("runs.csv"), cut).unwrap();
    std::fs::remove_file(out.join("summary.json")).unwrap();
    let mut o = opts(2, None);
    o.resume = true;
    let r = run(&plan, &out, &o);
    assert!(r.dropped_torn_line);
    assert_eq!((r.done_before, r.ran), (3, 5));
    assert!(r.summary_written);
    assert_eq!(full, without_wall(&out.join("runs.csv")));
    // Without --resume an existing sweep directory is refused.
    let e = sweep::execute(&plan, &out, &opts(1, None), &build(), &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("--resume"), "{e}");
}

#[test]
fn resume_refuses_a_changed_sweep_file() {
    let d = tmp("changed");
    let f = write(&d, "small.toml", SMALL);
    let plan = Plan::load(&f).unwrap();
    run(
        &plan,
        &d.join("o"),
        &opts(2, Some(Shard::parse("0/4").unwrap())),
    );
    write(&d, "small.toml", &SMALL.replace("0.1]", "0.2]"));
    let plan2 = Plan::load(&f).unwrap();
    let mut o = opts(2, Some(Shard::parse("0/4").unwrap()));
    o.resume = true;
    let e = sweep::execute(&plan2, &d.join("o"), &o, &build(), &|_, _| {}).unwrap_err();
    assert!(matches!(e, SweepError::Changed { .. }), "{e}");
    assert!(e.to_string().contains("different sweep"), "{e}");
}

#[test]
fn merge_refuses_mixed_sweeps_and_builds_and_reports_missing_runs() {
    let d = tmp("merge");
    let f = write(&d, "small.toml", SMALL);
    let plan = Plan::load(&f).unwrap();
    let s = |i| Some(Shard::parse(&format!("{i}/4")).unwrap());
    run(&plan, &d.join("a0"), &opts(1, s(0)));
    run(&plan, &d.join("a2"), &opts(1, s(2)));
    let m = sweep::merge(&d.join("m"), &[d.join("a0"), d.join("a2")]).unwrap();
    assert_eq!(m.missing, vec![1, 3, 5, 7]);
    assert!(!m.summary_written && !d.join("m/summary.json").exists());
    assert_eq!(sweep::merge::ranges(&[0, 1, 2, 5, 7, 8]), "0-2, 5, 7-8");
    // Another sweep file.
    let g = write(&d, "other.toml", &SMALL.replace("seed = 5", "seed = 6"));
    run(&Plan::load(&g).unwrap(), &d.join("b1"), &opts(1, s(1)));
    let e = sweep::merge(&d.join("m2"), &[d.join("a0"), d.join("b1")]).unwrap_err();
    assert!(e.to_string().contains("different sweeps"), "{e}");
    // Another build.
    let other = Build {
        version: "0.0.0-test".into(),
        commit: "other".into(),
    };
    sweep::execute(&plan, &d.join("c1"), &opts(1, s(1)), &other, &|_, _| {}).unwrap();
    let e = sweep::merge(&d.join("m3"), &[d.join("a0"), d.join("c1")]).unwrap_err();
    assert!(e.to_string().contains("different forcenav builds"), "{e}");
}

fn load_err(name: &str, text: &str) -> String {
    let d = tmp(name);
    let f = write(&d, "s.toml", text);
    Plan::load(&f).unwrap_err().to_string()
}

#[test]
fn world_keys_are_refused_with_worlds() {
    let m = load_err(
        "worlds-keys",
        "base = \"fig05-disk-pi\"\n[grid]\n\"world.stiffness\" = [1e4, 1e5]\n[worlds]\ncount = 2\n",
    );
    assert!(
        m.contains("grid.\"world.stiffness\"") && m.contains("[worlds]"),
        "{m}"
    );
    let m = load_err(
        "worlds-set",
        "base = \"fig05-disk-pi\"\n[set]\n\"world.obstacles[0].radius\" = 0.1\n[worlds]\ncount = 2\n",
    );
    assert!(m.contains("set.\"world.obstacles[0].radius\""), "{m}");
}

#[test]
fn seeds_on_a_noiseless_scenario_are_refused() {
    let m = load_err("noiseless", "base = \"fig05-disk-pi\"\nseeds = 3\n");
    assert!(m.contains("`seeds`") && m.contains("copies"), "{m}");
    // With noise in the grid's every point, seeds are fine.
    let d = tmp("noisy");
    let f = write(
        &d,
        "s.toml",
        "base = \"fig05-disk-pi\"\nseeds = 3\n[grid]\n\"sensor.noise_sigma\" = [0.001, 0.002]\n",
    );
    assert_eq!(Plan::load(&f).unwrap().total(), 6);
    // A point without noise is named.
    let m = load_err(
        "noisy0",
        "base = \"fig05-disk-pi\"\nseeds = 3\n[grid]\n\"sensor.noise_sigma\" = [0.001, 0.0]\n",
    );
    assert!(m.contains("grid point 1 (sensor.noise_sigma = 0)"), "{m}");
}

#[test]
fn grid_keys_reach_array_elements_and_typos_get_suggestions() {
    let d = tmp("arrays");
    let f = write(
        &d,
        "s.toml",
        "base = \"fig05-disk-pi\"\n[grid]\n\"world.obstacles[1].members[0].a\" = [[0.3, 0.55], [0.31, 0.55]]\n\"world.obstacles[0].radius\" = [0.02, 0.05]\n",
    );
    let plan = Plan::load(&f).unwrap();
    assert_eq!(plan.total(), 4);
    use forcenav_sim::scenario::ObstacleSpec;
    match &plan.points[3].model.spec.world.obstacles[0] {
        ObstacleSpec::Disk { radius, .. } => assert_eq!(*radius, 0.05),
        o => panic!("{o:?}"),
    }
    match &plan.points[3].model.spec.world.obstacles[1] {
        ObstacleSpec::Group { members, .. } => match &members[0] {
            ObstacleSpec::Capsule { a, .. } => assert_eq!(*a, [0.31, 0.55]),
            m => panic!("{m:?}"),
        },
        o => panic!("{o:?}"),
    }
    let m = load_err(
        "typo",
        "base = \"fig05-disk-pi\"\n[grid]\n\"world.obstacles[0].radus\" = [0.02]\n",
    );
    assert!(m.contains("did you mean `radius`"), "{m}");
    assert!(m.contains("world.obstacles[0].radus"), "{m}");
    let m = load_err(
        "typo2",
        "base = \"fig05-disk-pi\"\n[set]\n\"controller.k_ff\" = 0.1\n",
    );
    assert!(m.contains("did you mean `k_f`"), "{m}");
    let m = load_err("typo3", "base = \"fig05-disk-pi\"\nseedz = 2\n");
    assert!(
        m.contains("did you mean `seeds`") || m.contains("did you mean `seed`"),
        "{m}"
    );
    // A value the scenario rejects names the grid point.
    let m = load_err(
        "bad-value",
        "base = \"fig05-disk-pi\"\n[grid]\n\"controller.k_f\" = [0.05, -1.0]\n",
    );
    assert!(m.contains("grid point 1 (controller.k_f = -1)"), "{m}");
    let m = load_err(
        "seed-key",
        "base = \"fig05-disk-pi\"\n[grid]\n\"sim.seed\" = [1, 2]\n",
    );
    assert!(m.contains("`seed` and `seeds`"), "{m}");
}

#[test]
fn errors_carry_the_span_of_the_sweep_file_entry() {
    let d = tmp("spans");
    let text = "base = \"fig05-disk-pi\"\n[grid]\n\"controller.k_f\" = [0.05, -1.0]\n";
    let f = write(&d, "s.toml", text);
    match Plan::load(&f).unwrap_err() {
        SweepError::Scenario { span: Some(s), .. } => {
            assert_eq!(&text[s], "\"controller.k_f\"")
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn random_worlds_are_runs_with_their_family_and_reachability() {
    let d = tmp("worlds");
    let f = write(
        &d,
        "w.toml",
        "base = \"fig05-disk-pi\"\n[set]\n\"sim.horizon\" = 1.0\n[grid]\n\"controller.k_f\" = [0.05, 0.1]\n[worlds]\ncount = 3\nseed = 7\n",
    );
    let plan = Plan::load(&f).unwrap();
    assert_eq!(plan.total(), 6);
    // World k is worldgen's world of seed world_seed(7, k), whatever the grid point.
    let base = forcenav_sim::scenario::apply_overrides(
        forcenav_sim::scenario::builtin("fig05-disk-pi").unwrap(),
        &["sim.horizon=1.0".into()],
    )
    .unwrap();
    for k in 0..3u64 {
        let g = forcenav_lab::worldgen::generate(
            &base,
            forcenav_lab::worldgen::world_seed(7, k),
            Default::default(),
        )
        .unwrap();
        for p in 0..2 {
            let m = &plan.points[k as usize * 2 + p].model;
            assert_eq!(m.spec.start, g.spec.start);
            assert_eq!(m.spec.world.obstacles, g.spec.world.obstacles);
        }
        assert_eq!(plan.worlds[k as usize].family, g.family.to_string());
        assert_eq!(plan.worlds[k as usize].reachable, g.reachable);
    }
    run(&plan, &d.join("o"), &opts(2, None));
    let rows = without_wall(&d.join("o/runs.csv"));
    assert!(rows[0].starts_with("index,controller.k_f,seed,world,reachable,family,termination"));
    assert!(rows[3].starts_with(&format!(
        "2,0.05,1,1,{},{},",
        plan.worlds[1].reachable, plan.worlds[1].family
    )));
    let s: sweep::SweepSummary =
        serde_json::from_str(&std::fs::read_to_string(d.join("o/summary.json")).unwrap()).unwrap();
    let reachable = plan.worlds.iter().filter(|w| w.reachable).count() as u64;
    assert_eq!(s.overall.reachable, Some(2 * reachable));
    assert_eq!(s.worlds, Some(3));
}
