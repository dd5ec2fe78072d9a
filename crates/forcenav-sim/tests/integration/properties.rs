//! Property tests of the simulator over seeded random mobile worlds, and a structured fuzzer
//! of scenario files (mutations of fig05's TOML) with its corpus replay.
//!
//! Worlds: 1–3 disks (radius 0.02–0.06 m) and/or one capsule wall, placed between a random
//! start and goal inside the workspace (‖p‖ < 0.7 m), start and goal at least 0.02 m outside
//! every obstacle; quadratic field, default gains, 60 s horizon. Every world is built as TOML
//! text and goes through `Spec::from_toml` and `compile`, like a scenario file.
//!
//! Runtime (test profile, 2 cores): about 4 s for the whole file.
//! `FORCENAV_FUZZ_CASES=20000 cargo test -p forcenav-sim --test integration properties::toml_mutations`
//! runs the scenario fuzzer longer (fuzz/README.md).

use crate::common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use forcenav_control::supervisor::Mode;
use forcenav_sim::output::format_row;
use forcenav_sim::record::Row;
use forcenav_sim::scenario::builtin;
use forcenav_sim::{run, Model, Outcome, Spec, Termination};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config as RunnerConfig, FileFailurePersistence, TestRng, TestRunner};

/// Where proptest keeps the seeds of past failures (next to this file).
const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/integration/proptest-regressions/properties.txt"
);

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..ProptestConfig::default()
    }
}

const HORIZON: f64 = 60.0;
/// Start and goal stay at least this far outside every obstacle (m).
const CLEARANCE: f64 = 0.02;

/// An obstacle of a generated world.
#[derive(Clone, Debug)]
enum Obs {
    Disk { c: [f64; 2], r: f64 },
    Capsule { a: [f64; 2], b: [f64; 2], r: f64 },
}

impl Obs {
    /// Signed distance from `p` (exact for both shapes).
    fn sdf(&self, p: [f64; 2]) -> f64 {
        match self {
            Obs::Disk { c, r } => dist(p, *c) - r,
            Obs::Capsule { a, b, r } => {
                let ab = [b[0] - a[0], b[1] - a[1]];
                let ap = [p[0] - a[0], p[1] - a[1]];
                let l2 = ab[0] * ab[0] + ab[1] * ab[1];
                let t = if l2 > 0.0 {
                    ((ap[0] * ab[0] + ap[1] * ab[1]) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                dist(p, [a[0] + t * ab[0], a[1] + t * ab[1]]) - r
            }
        }
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// A generated mobile world.
#[derive(Clone, Debug)]
struct World {
    start: [f64; 2],
    goal: [f64; 2],
    obstacles: Vec<Obs>,
    seed: u64,
    /// `[sensor] noise_sigma = 0.002, dead_zone_k = 3.0` when set.
    noise: bool,
    /// `sim.stop_at_convergence`: when false a converged run goes on to the horizon.
    stop: bool,
}

impl World {
    fn valid(&self) -> bool {
        !self.obstacles.is_empty()
            && self
                .obstacles
                .iter()
                .all(|o| o.sdf(self.start) >= CLEARANCE && o.sdf(self.goal) >= CLEARANCE)
    }

    /// The world as a scenario file.
    fn toml(&self, horizon: f64) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "name = \"prop-world\"");
        let _ = writeln!(s, "start = [{:?}, {:?}]", self.start[0], self.start[1]);
        let _ = writeln!(s, "goal = [{:?}, {:?}]", self.goal[0], self.goal[1]);
        s.push_str("\n[world]\nstiffness = 1e4\nworkspace = { radius = 1.0 }\n");
        for o in &self.obstacles {
            match o {
                Obs::Disk { c, r } => {
                    let _ = writeln!(
                        s,
                        "\n[[world.obstacles]]\nkind = \"disk\"\ncenter = [{:?}, {:?}]\nradius = {r:?}",
                        c[0], c[1]
                    );
                }
                Obs::Capsule { a, b, r } => {
                    let _ = writeln!(
                        s,
                        "\n[[world.obstacles]]\nkind = \"capsule\"\na = [{:?}, {:?}]\nb = [{:?}, {:?}]\nradius = {r:?}",
                        a[0], a[1], b[0], b[1]
                    );
                }
            }
        }
        s.push_str("\n[field]\nkind = \"quadratic\"\n");
        if self.noise {
            s.push_str("\n[sensor]\nnoise_sigma = 0.002\ndead_zone_k = 3.0\n");
        }
        let _ = writeln!(
            s,
            "\n[sim]\nhorizon = {horizon:?}\nseed = {}\nstop_at_convergence = {}",
            self.seed, self.stop
        );
        s
    }

    fn model(&self, horizon: f64) -> Model {
        let src = self.toml(horizon);
        Spec::from_toml(&src)
            .unwrap_or_else(|e| panic!("generated TOML does not parse: {e}\n{src}"))
            .compile()
            .unwrap_or_else(|e| panic!("generated world does not compile: {e}\n{src}"))
    }
}

/// A point of the disk ‖p‖ < 0.7 m.
fn point() -> impl Strategy<Value = [f64; 2]> {
    (0.0f64..0.7, -std::f64::consts::PI..std::f64::consts::PI)
        .prop_map(|(r, a)| [r * a.cos(), r * a.sin()])
}

fn world(noise: bool) -> impl Strategy<Value = World> {
    let disks = prop::collection::vec((0.15f64..0.85, -0.06f64..0.06, 0.02f64..0.06), 0..=3);
    let capsule = prop::option::of((0.3f64..0.7, 0.02f64..0.12, -0.6f64..0.6, 0.005f64..0.02));
    let stop = prop::bool::weighted(0.75);
    (point(), point(), disks, capsule, any::<u64>(), stop)
        .prop_filter("start and goal apart", |(s, g, ..)| dist(*s, *g) > 0.15)
        .prop_map(move |(start, goal, disks, capsule, seed, stop)| {
            let d = [goal[0] - start[0], goal[1] - start[1]];
            let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
            let (ux, uy) = (d[0] / len, d[1] / len);
            // Along the segment at fraction f, offset o to its left.
            let at = |f: f64, o: f64| [start[0] + f * d[0] - o * uy, start[1] + f * d[1] + o * ux];
            let mut obstacles: Vec<Obs> = disks
                .into_iter()
                .map(|(f, o, r)| Obs::Disk { c: at(f, o), r })
                .collect();
            if let Some((f, half, tilt, r)) = capsule {
                // A wall across the segment (perpendicular, tilted by `tilt`).
                let m = at(f, 0.0);
                let (c, s) = (tilt.cos(), tilt.sin());
                let w = [-uy * c - ux * s, ux * c - uy * s];
                obstacles.push(Obs::Capsule {
                    a: [m[0] - half * w[0], m[1] - half * w[1]],
                    b: [m[0] + half * w[0], m[1] + half * w[1]],
                    r,
                });
            }
            World {
                start,
                goal,
                obstacles,
                seed,
                noise,
                stop,
            }
        })
        .prop_filter("start and goal clear of the obstacles", World::valid)
}

fn finite2(v: forcenav_control::math::Vec2) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

/// The first non-finite field of a row that must always be finite, if any.
fn non_finite_field(r: &Row) -> Option<&'static str> {
    let checks: [(&str, bool); 10] = [
        ("t", r.t.is_finite()),
        ("x", finite2(r.x)),
        ("v", finite2(r.v)),
        ("f", finite2(r.f)),
        ("f_true", r.f_true.is_finite()),
        ("penetration", r.penetration.is_finite()),
        ("phi", r.phi.is_finite()),
        ("grad", finite2(r.grad)),
        ("u", finite2(r.u)),
        ("force_integral", r.force_integral.is_finite()),
    ];
    if let Some((name, _)) = checks.iter().find(|(_, ok)| !ok) {
        return Some(name);
    }
    if !r.guards.g_force.is_finite() {
        return Some("g_force");
    }
    // The exit-guard terms are NaN by design in free mode, and η before the first hit; in
    // contact mode they are defined.
    // The hit sample's guards were evaluated in free mode, before the switch.
    if r.mode == Mode::Contact && (!finite2(r.eta) || !finite2(r.tau)) {
        return Some("eta/tau (contact)");
    }
    if r.mode == Mode::Contact && !r.switched {
        let g = &r.guards;
        if !(g.g_phi.is_finite() && g.g_dir.is_finite() && g.g_speed.is_finite()) {
            return Some("g_phi/g_dir/g_speed (contact)");
        }
    }
    None
}

/// A conservative bound on the penetration of a run, from its largest impact speed.
///
/// Contact mode: u = M u_s + f cancels the spring (3), so along η (into the obstacle)
///   δ̈ = −K_D δ̇ + K_F (f_d − K δ) + K_I ∫Δf  (+ K_D v_a while the force is lost),
/// a damped oscillator of ω = √(K_F K), ζ = K_D/(2ω) (≈ 22 rad/s, 0.67 with the default
/// gains) about δ_eq = f_d/K + K_I∫Δf/(K_F K). With y = δ − δ_eq, y₀ = δ₀ − δ_eq and ẏ₀ = v_n
/// at the hit, the response is the sum of the one to y₀ (|y| ≤ |y₀| for ζ > 0) and the one
/// to v_n, whose peak is (v_n/ω)·e^{−ζ·arccos(ζ)/√(1−ζ²)} (≈ 0.47 v_n/ω; e^{−1} v_n/ω for
/// ζ ≥ 1). Hence
///   δ_max ≤ δ_eq + |δ₀ − δ_eq| + (v_hit/ω)·e^{−ζ·arccos ζ/√(1−ζ²)}.
/// δ₀ is the penetration at the detecting sample: one period T of the free law with the true
/// spring acting (detect_samples = 1, f_on = 0 … kσ), δ₀ ≤ v_hit T + f_on/K. After a guard
/// exit the `after_release` re-arm lets the free law press on undetected until
/// ‖f‖ > 2 max(f_exit, f_d) + f_on, so there δ₀ ≤ (2 max(f_exit, f_d) + f_on)/K + v_hit T.
/// The integral only lowers δ_eq during an impact (Δf ≪ 0); while sliding it supplies the
/// centripetal push v_d²/ρ, ≲ 1e-4 m of δ_eq here.
///
/// Safety factor 1.5: the derivation is for the continuous loop, but the controller runs at
/// 1 kHz with a zero-order hold (ωT ≈ 0.022: a few per cent of phase), the speed logged at the
/// hit is already reduced by the undetected sample, η is the measured force's direction (not
/// the exact normal, on a curved surface it turns while the robot slides) and the integral's
/// share above. Measured over 300 random worlds the peak reaches 0.59 of the bound with the
/// factor (0.89 of the bare continuous-time value), so the test has margin yet fails on a loop that is underdamped or unstable (a
/// spring counted twice makes ω² = K_F K − K < 0) or a detection that comes late.
fn penetration_bound(m: &Model, out: &Outcome, rows: &[Row]) -> f64 {
    let c = &m.supervisor;
    let k = m.world.stiffness;
    let omega = (c.k_f * k).sqrt();
    let zeta = c.k_d_contact / (2.0 * omega);
    let peak = if zeta < 1.0 {
        (-zeta * zeta.acos() / (1.0 - zeta * zeta).sqrt()).exp()
    } else {
        (-1.0f64).exp()
    };
    let v_hit = out
        .state
        .log
        .events
        .iter()
        .map(|e| e.speed_hit)
        .fold(0.0f64, f64::max);
    // The largest measured force at a guard exit (re-arm threshold of after_release).
    let f_exit = rows
        .iter()
        .filter(|r| r.switched && r.mode == Mode::Free)
        .map(|r| r.f.norm())
        .fold(0.0f64, f64::max);
    let delta_eq = c.f_d / k;
    let delta_0 = (2.0 * f_exit.max(c.f_d) + c.f_on) / k + v_hit * m.period;
    1.5 * (delta_eq + (delta_0 - delta_eq).abs() + v_hit / omega * peak)
}

/// Every f64 of a row as bits (NaN-safe, −0.0 ≠ +0.0): `Row`'s `==` is not reflexive
/// because free-mode rows carry NaN guard terms and η.
fn row_bits(r: &Row) -> Vec<u64> {
    let g = &r.guards;
    let mut v: Vec<u64> = [
        r.t,
        r.x.x,
        r.x.y,
        r.v.x,
        r.v.y,
        r.f.x,
        r.f.y,
        r.f_true,
        r.penetration,
        r.phi,
        r.grad.x,
        r.grad.y,
        r.force_integral,
        r.eta.x,
        r.eta.y,
        r.tau.x,
        r.tau.y,
        r.u.x,
        r.u.y,
        g.g_force,
        g.g_phi,
        g.g_dir,
        g.g_speed,
    ]
    .iter()
    .map(|x| x.to_bits())
    .collect();
    v.extend([
        (r.mode == Mode::Contact) as u64,
        r.armed as u64,
        r.episode as u64,
        r.switched as u64,
    ]);
    v
}

fn csv_lines(m: &Model, rows: &[Row]) -> Vec<String> {
    let mut line = String::new();
    rows.iter()
        .map(|r| {
            format_row(&mut line, r, m.supervisor.stiffness);
            line.clone()
        })
        .collect()
}

proptest! {
    #![proptest_config(config(24))]

    /// Properties 1–4 on one run per world: a termination within the horizon, finite rows,
    /// convergence means near the goal, penetration within the impact bound.
    #[test]
    fn random_worlds_terminate_finite_converge_and_penetrate_little(w in world(false)) {
        let m = w.model(HORIZON);
        let mut rows: Vec<Row> = Vec::new();
        let out = run(&m, &mut rows);
        let src = w.toml(HORIZON);
        // 1. A termination cause, within the horizon.
        prop_assert!(out.state.time(&m) <= HORIZON, "ran past the horizon: t = {}\n{src}", out.state.time(&m));
        prop_assert!(out.state.termination.is_some());
        prop_assert!(!rows.is_empty());
        prop_assert!(out.termination != Termination::Diverged, "diverged: {}\n{src}", out.detail);
        // 2. No NaN or infinity where there must be none.
        for r in &rows {
            if let Some(what) = non_finite_field(r) {
                prop_assert!(false, "non-finite {what} at t = {}: {r:?}\n{src}", r.t);
            }
        }
        // 3. Converged: within converge_tol at t_converged, within 1e-3 at the end.
        if out.termination == Termination::Converged {
            let tc = out.state.t_converged.expect("converged has a time");
            let r = rows.iter().find(|r| r.t == tc).expect("a row at t_converged");
            let d = (r.x - m.goal).norm();
            prop_assert!(d < m.converge_tol, "at t_converged = {tc}: {d} m from the goal\n{src}");
            prop_assert!(r.mode == Mode::Free);
            let end = (out.state.x - m.goal).norm();
            prop_assert!(end < 1e-3, "converged but {end} m from the goal at the end\n{src}");
        }
        // 4. Penetration below the impact bound.
        let bound = penetration_bound(&m, &out, &rows);
        prop_assert!(
            out.state.max_penetration <= bound,
            "penetration {} m > bound {bound} m (events {:?})\n{src}",
            out.state.max_penetration,
            out.state.log.events
        );
    }
}

proptest! {
    #![proptest_config(config(8))]

    /// Property 5: same seed ⇒ identical rows, sensor noise on.
    #[test]
    fn same_seed_same_rows_with_noise(w in world(true)) {
        let m = w.model(20.0);
        let (o1, r1) = common::run_rows(&m);
        let (o2, r2) = common::run_rows(&Spec::from_toml(&w.toml(20.0)).unwrap().compile().unwrap());
        prop_assert_eq!(o1.termination, o2.termination);
        prop_assert_eq!(r1.len(), r2.len());
        for (a, b) in r1.iter().zip(&r2) {
            prop_assert_eq!(row_bits(a), row_bits(b), "rows differ at t = {}", a.t);
        }
        prop_assert_eq!(o1.state.log.events, o2.state.log.events);
    }
}

/// Property 6: the same models run on one thread and on two threads at once give byte-identical
/// trajectory CSV lines (a `&Model` shared across threads, each run owning its state).
#[test]
fn one_and_two_threads_give_identical_csv() {
    let mut runner = TestRunner::new_with_rng(
        RunnerConfig::default(),
        TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
    );
    let worlds: Vec<World> = (0..6)
        .map(|i| world(i % 2 == 0).new_tree(&mut runner).unwrap().current())
        .collect();
    let models: Vec<Model> = worlds.iter().map(|w| w.model(15.0)).collect();
    let lines = |m: &Model| {
        let (_, rows) = common::run_rows(m);
        csv_lines(m, &rows)
    };
    // `threads` scoped threads, each taking every `threads`-th model, their results put back
    // in the models' order.
    let go = |threads: usize| -> Vec<Vec<String>> {
        let mut out: Vec<Vec<String>> = vec![Vec::new(); models.len()];
        let parts: Vec<Vec<(usize, Vec<String>)>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads)
                .map(|t| {
                    let models = &models;
                    s.spawn(move || {
                        (t..models.len())
                            .step_by(threads)
                            .map(|i| (i, lines(&models[i])))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (i, l) in parts.into_iter().flatten() {
            out[i] = l;
        }
        out
    };
    let one = go(1);
    let two = go(2);
    for (i, (a, b)) in one.iter().zip(&two).enumerate() {
        assert_eq!(a.len(), b.len(), "world {i}: row counts differ");
        if let Some(k) = (0..a.len()).find(|&k| a[k] != b[k]) {
            panic!(
                "world {i}: row {k} differs\n1 thread:  {}\n2 threads: {}\n{}",
                a[k],
                b[k],
                worlds[i].toml(15.0)
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Scenario-file fuzzing: structured-but-wrong TOML (mutations of fig05's file) through
// parse → show → validate → 10 steps (fuzz/harness.rs), and a replay of fuzz/corpus/.

#[path = "../../../../fuzz/harness.rs"]
mod harness;

use toml::Value;

/// One step of a path into a TOML document.
#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Idx(usize),
}

/// Every node's path (`nodes`, root excluded) and every table's path (`tables`, root included).
fn paths(v: &Value, at: &mut Vec<Seg>, nodes: &mut Vec<Vec<Seg>>, tables: &mut Vec<Vec<Seg>>) {
    match v {
        Value::Table(t) => {
            tables.push(at.clone());
            for (k, x) in t {
                at.push(Seg::Key(k.clone()));
                nodes.push(at.clone());
                paths(x, at, nodes, tables);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(Seg::Idx(i));
                nodes.push(at.clone());
                paths(x, at, nodes, tables);
                at.pop();
            }
        }
        _ => {}
    }
}

fn node_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    let Some((first, rest)) = path.split_first() else {
        return Some(v);
    };
    let next = match (v, first) {
        (Value::Table(t), Seg::Key(k)) => t.get_mut(k)?,
        (Value::Array(a), Seg::Idx(i)) => a.get_mut(*i)?,
        _ => return None,
    };
    node_mut(next, rest)
}

/// A structural mutation of a scenario document.
#[derive(Clone, Debug)]
enum Mutation {
    /// Delete a key or array element.
    Delete(prop::sample::Index),
    /// Replace a value by one of another type or an extreme number.
    Replace(prop::sample::Index, Value),
    /// Insert a (usually unknown) key into a table.
    Insert(prop::sample::Index, String, Value),
    /// Replace a number by an extreme one of the same type (float, integer).
    Extreme(prop::sample::Index, f64, i64),
}

impl Mutation {
    fn apply(&self, doc: &mut Value) {
        let (mut nodes, mut tables) = (Vec::new(), Vec::new());
        paths(doc, &mut Vec::new(), &mut nodes, &mut tables);
        match self {
            Mutation::Delete(i) if !nodes.is_empty() => {
                let p = i.get(&nodes).clone();
                let (last, parent) = p.split_last().expect("a node has a path");
                match (node_mut(doc, parent), last) {
                    (Some(Value::Table(t)), Seg::Key(k)) => {
                        t.remove(k);
                    }
                    (Some(Value::Array(a)), Seg::Idx(i)) => {
                        a.remove(*i);
                    }
                    _ => {}
                }
            }
            Mutation::Replace(i, v) if !nodes.is_empty() => {
                let p: &Vec<Seg> = i.get(&nodes);
                if let Some(n) = node_mut(doc, p) {
                    *n = v.clone();
                }
            }
            Mutation::Extreme(i, f, n) => {
                let numbers: Vec<Vec<Seg>> = nodes
                    .into_iter()
                    .filter(|p| {
                        matches!(
                            node_mut(doc, p),
                            Some(Value::Float(_)) | Some(Value::Integer(_))
                        )
                    })
                    .collect();
                if numbers.is_empty() {
                    return;
                }
                let p: &Vec<Seg> = i.get(&numbers);
                match node_mut(doc, p) {
                    Some(Value::Float(x)) => *x = *f,
                    Some(Value::Integer(x)) => *x = *n,
                    _ => {}
                }
            }
            Mutation::Insert(i, k, v) => {
                let p: &Vec<Seg> = i.get(&tables);
                if let Some(Value::Table(t)) = node_mut(doc, p) {
                    t.insert(k.clone(), v.clone());
                }
            }
            _ => {}
        }
    }
}

fn extreme_float() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => prop::sample::select(vec![
            1e308,
            -1e308,
            f64::MAX,
            -0.0,
            0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            5e-324,
            1e-310,
            -1.0,
            1e-300,
            0.5,
            1.0,
            2.0,
            3.0,
            1e12,
            1e9,
        ]),
        1 => any::<f64>(),
    ]
}

fn extreme_int() -> impl Strategy<Value = i64> {
    prop_oneof![
        4 => prop::sample::select(vec![
            i64::MAX,
            i64::MIN,
            0,
            -1,
            1,
            2,
            3,
            20,
            21,
            u32::MAX as i64,
            u32::MAX as i64 + 1,
            1 << 53,
        ]),
        1 => any::<i64>(),
    ]
}

fn weird_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        4 => extreme_float().prop_map(Value::Float),
        2 => extreme_int().prop_map(Value::Integer),
        2 => prop::sample::select(vec![
            "", "disk", "capsule", "group", "rounded_box", "point", "arm", "point_mass",
            "paper-3r", "quadratic", "koditschek_rimon", "paper_eq4", "simplified", "strict",
            "lyapunov", "after_release", "immediate", "dwell", "robust", "none", "Π", "x\u{0}y",
        ])
        .prop_map(|s| Value::String(s.to_string())),
        1 => any::<bool>().prop_map(Value::Boolean),
    ];
    leaf.prop_recursive(2, 8, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::btree_map(
                prop::sample::select(vec![
                    "kind", "center", "radius", "a", "b", "members", "d", "blend"
                ]),
                inner,
                0..4
            )
            .prop_map(|m| Value::Table(m.into_iter().map(|(k, v)| (k.to_string(), v)).collect())),
        ]
    })
}

fn key_name() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "colour",
            "stifness",
            "radius",
            "kind",
            "members",
            "k_d",
            "horizon",
            "seed",
            "obstacles",
            "arm",
            "known",
            "f_on",
            "dead_zone_k",
            "plant_rate",
            "q0",
        ])
        .prop_map(str::to_string),
        "[a-z_]{1,12}",
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        2 => any::<prop::sample::Index>().prop_map(Mutation::Delete),
        4 => (any::<prop::sample::Index>(), weird_value()).prop_map(|(i, v)| Mutation::Replace(i, v)),
        2 => (any::<prop::sample::Index>(), key_name(), weird_value())
            .prop_map(|(i, k, v)| Mutation::Insert(i, k, v)),
        6 => (any::<prop::sample::Index>(), extreme_float(), extreme_int())
            .prop_map(|(i, f, n)| Mutation::Extreme(i, f, n)),
    ]
}

/// A mutated scenario file: structural mutations of a built-in (mostly fig05), then
/// optionally a text splice and a truncation at a random byte offset.
#[derive(Clone, Debug)]
struct Mutant {
    base: &'static str,
    mutations: Vec<Mutation>,
    splice: Option<(prop::sample::Index, &'static str)>,
    truncate: Option<prop::sample::Index>,
}

impl Mutant {
    fn text(&self) -> String {
        let src = builtin(self.base).expect("a built-in");
        let mut text = if self.mutations.is_empty() {
            src.to_string()
        } else {
            let mut doc = Value::Table(toml::from_str(src).expect("built-ins parse"));
            for m in &self.mutations {
                m.apply(&mut doc);
            }
            // NaN/inf and odd nestings all serialise; fall back to the file if one does not.
            toml::to_string(&doc).unwrap_or_else(|_| src.to_string())
        };
        let boundary = |t: &str, mut i: usize| {
            while !t.is_char_boundary(i) {
                i -= 1;
            }
            i
        };
        if let Some((i, s)) = &self.splice {
            let at = boundary(&text, i.index(text.len() + 1));
            text.insert_str(at, s);
        }
        if let Some(i) = &self.truncate {
            let at = boundary(&text, i.index(text.len() + 1));
            text.truncate(at);
        }
        text
    }
}

fn mutant() -> impl Strategy<Value = Mutant> {
    let base = prop::sample::select(vec![
        "fig05-disk-pi",
        "fig05-disk-pi",
        "fig05-disk-pi",
        "fig12-arm-disk-pi",
        "fig09-maze",
    ]);
    let splice = prop::option::weighted(
        0.2,
        (
            any::<prop::sample::Index>(),
            prop::sample::select(vec![
                "\n[sim]\n",
                "=",
                "\"",
                "[[",
                "]]",
                "\n[[world.obstacles]]\nkind = \"disk\"\n",
                "\u{feff}",
                "# Π\n",
                "\n\n",
                " = 1e999\n",
                "\nhorizon = nan\n",
                "\n[controller]\n",
                "\r",
                "'''",
            ]),
        ),
    );
    let truncate = prop::option::weighted(0.25, any::<prop::sample::Index>());
    (
        base,
        prop::collection::vec(mutation(), 0..5),
        splice,
        truncate,
    )
        .prop_map(|(base, mutations, splice, truncate)| Mutant {
            base,
            mutations,
            splice,
            truncate,
        })
}

/// A coarse class of a verdict, for the statistics and for picking corpus inputs.
fn verdict_class(v: &harness::Verdict) -> String {
    use harness::Verdict::*;
    match v {
        NotUtf8 => "not-utf8".into(),
        Parse(m) => format!(
            "parse: {}",
            m.chars()
                .take_while(|c| *c != '`' && *c != '\n' && !c.is_ascii_digit())
                .collect::<String>()
        ),
        Invalid(m) => format!("invalid: {}", m.split('`').nth(1).unwrap_or(m)),
        Skipped(w) => format!("skipped: {w}"),
        Ran(n, t) => format!(
            "ran {}: {t:?}",
            if *n == harness::STEPS { "all" } else { "some" }
        ),
    }
}

/// The scenario fuzzer: no panic anywhere from parse to 10 steps, every error a
/// `ScenarioError` with a message. 500 cases by default (the CI smoke);
/// `FORCENAV_FUZZ_CASES=N` runs more, `FORCENAV_FUZZ_SAVE=dir` writes the first input of
/// each verdict class there (how fuzz/corpus/ was seeded), `FORCENAV_FUZZ_LAST=file` keeps
/// the current input in `file` (for inputs that abort the process).
#[test]
fn toml_mutations_never_panic() {
    use std::cell::RefCell;
    use std::collections::BTreeMap;
    let cases: u32 = std::env::var("FORCENAV_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(500);
    let save: Option<PathBuf> = std::env::var_os("FORCENAV_FUZZ_SAVE").map(PathBuf::from);
    let classes: RefCell<BTreeMap<String, usize>> = RefCell::new(BTreeMap::new());
    let mut runner = TestRunner::new(RunnerConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..RunnerConfig::default()
    });
    let last: Option<PathBuf> = std::env::var_os("FORCENAV_FUZZ_LAST").map(PathBuf::from);
    let result = runner.run(&mutant(), |m| {
        let text = m.text();
        if let Some(p) = &last {
            // Kept before each case: an abort (out of memory) leaves the culprit here.
            let _ = std::fs::write(p, &text);
        }
        let v = harness::check(&text);
        let class = verdict_class(&v);
        let mut c = classes.borrow_mut();
        let n = c.entry(class.clone()).or_insert(0);
        if *n == 0 {
            if let Some(dir) = &save {
                let _ = std::fs::create_dir_all(dir);
                let name: String = class
                    .chars()
                    .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
                    .collect();
                let _ = std::fs::write(dir.join(format!("mut-{name}.toml")), &text);
            }
        }
        *n += 1;
        Ok(())
    });
    let classes = classes.into_inner();
    eprintln!("{} cases, {} verdict classes:", cases, classes.len());
    for (c, n) in &classes {
        eprintln!("{n:>7}  {c}");
    }
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// fuzz/corpus/, or the directory in `FORCENAV_CORPUS_DIR` (e.g. libFuzzer's working corpus).
fn corpus_dir() -> PathBuf {
    std::env::var_os("FORCENAV_CORPUS_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus"))
}

/// Every input in fuzz/corpus/ (found by libFuzzer and by the proptest fuzzer above) goes
/// through the same harness without panicking. With `FORCENAV_CORPUS_REPORT=1` each file's
/// verdict class is printed (how the corpus was curated).
#[test]
fn fuzz_corpus_replays_without_panic() {
    let report = std::env::var_os("FORCENAV_CORPUS_REPORT").is_some();
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus_dir())
        .expect("fuzz/corpus exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "fuzz/corpus is empty");
    let prev = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let failed: Vec<String> = files
        .iter()
        .filter_map(|p| {
            let data = std::fs::read(p).unwrap();
            match std::panic::catch_unwind(|| harness::check_bytes(&data)) {
                Ok(v) => {
                    if report {
                        eprintln!("{}\t{}", verdict_class(&v), p.display());
                    }
                    None
                }
                Err(e) => {
                    let msg = e
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_default();
                    Some(format!("{}: {msg}", p.display()))
                }
            }
        })
        .collect();
    std::panic::set_hook(prev);
    assert!(
        failed.is_empty(),
        "corpus inputs panic:\n{}",
        failed.join("\n")
    );
}

/// Regression for the three bugs the fuzzer found (fuzz/known-bugs/): a 1e-300 m
/// `contact_sample_spacing` made the contact march never finish, a 1e-300 m
/// `control_point_spacing` exhausted memory with control points, and a 5e-324 Hz control rate
/// (a subnormal) panicked when the arm controller was built. All three passed validation.
/// They are now refused by `compile` with the field named.
#[test]
fn regression_fuzz_known_bugs_are_refused_at_validation() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/known-bugs");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("fuzz/known-bugs exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 3);
    for p in files {
        let text = std::fs::read_to_string(&p).unwrap();
        match Spec::from_toml(&text).unwrap().compile() {
            Err(forcenav_sim::scenario::ScenarioError::Invalid { field, message }) => {
                assert!(
                    field.contains("spacing") || field.contains("control_rate"),
                    "{}: refused for `{field}`: {message}",
                    p.display()
                );
            }
            Err(e) => panic!("{}: unexpected error {e}", p.display()),
            Ok(_) => panic!("{}: still accepted", p.display()),
        }
    }
}
