//! Issue 13, "what it must show" 1: fig05, fig09, fig11 and trap-pi keep the episode
//! sequences of docs/scenarios.md under both presets — `paper-robust`, as the built-in files
//! select it, and the new default, `controller={ preset = "default" }` (the whole
//! `[controller]` table replaced by the preset's defaults, as `forcenav bench-nav`'s
//! `default` controller and the report's preset page define it).
//!
//! For each world and preset the test asserts that the run converges, the obstacles the
//! episodes hit in order (the obstacle nearest each hit point, by the true geometry's signed
//! distance), each episode's slide sign s (τ = s·R(90°)η) and tie-break flag, its exit cause,
//! and the geometric story docs/scenarios.md tells: where each hit lies, which way the robot
//! slides (τ at the first contact sample), round which end it goes and where it leaves. The
//! coordinates are those of docs/scenarios.md; each margin is stated where it is asserted.

use forcenav_control::math::Vec2;
use forcenav_control::Mode;
use forcenav_sim::record::{EpisodeEnd, EventRow, Row};
use forcenav_sim::scenario::{apply_overrides, builtin};
use forcenav_sim::world::shapes::PointQuery;
use forcenav_sim::{run, Model, Termination};

/// The two presets: the built-in file as it is, and the new default.
const PRESETS: [(&str, &[&str]); 2] = [
    ("paper-robust", &[]),
    ("default", &["controller={ preset = \"default\" }"]),
];

/// Compiles built-in `name` with the overrides `set`.
fn model(name: &str, set: &[&str]) -> Model {
    let src = builtin(name).unwrap_or_else(|| panic!("no built-in {name}"));
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    apply_overrides(src, &set).unwrap().compile().unwrap()
}

/// One contact episode as the test reads it.
struct Episode {
    /// Index of the obstacle nearest the hit point.
    obstacle: usize,
    /// The logged record.
    event: EventRow,
    /// The episode's rows: from the first contact row to the first free row after it.
    rows: Vec<Row>,
}

impl Episode {
    fn cause(&self) -> &'static str {
        self.event.exit_cause.as_str()
    }
    fn hit(&self) -> Vec2 {
        self.event.x_hit
    }
    fn exit(&self) -> Vec2 {
        self.event.x_exit.expect("the episode ended")
    }
    /// τ at the first contact sample: the direction the slide starts in.
    fn tau0(&self) -> Vec2 {
        self.rows[0].tau
    }
    fn min_x(&self) -> f64 {
        self.rows
            .iter()
            .map(|r| r.x.x)
            .fold(f64::INFINITY, f64::min)
    }
    fn min_y(&self) -> f64 {
        self.rows
            .iter()
            .map(|r| r.x.y)
            .fold(f64::INFINITY, f64::min)
    }
    fn max_y(&self) -> f64 {
        self.rows
            .iter()
            .map(|r| r.x.y)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Runs `name` under `preset` and returns its episodes; asserts that it converged.
fn episodes(name: &str, preset: &str, set: &[&str]) -> Vec<Episode> {
    let m = model(name, set);
    let mut rows: Vec<Row> = Vec::new();
    let out = run(&m, &mut rows);
    assert_eq!(
        out.termination,
        Termination::Converged,
        "{name} under {preset}: {}",
        out.detail
    );
    // The contact intervals of the rows, in order: they are the logged episodes.
    let mut spans = Vec::new();
    let mut start = None;
    for (i, r) in rows.iter().enumerate() {
        match (r.mode, start) {
            (Mode::Contact, None) => start = Some(i),
            (Mode::Free, Some(h)) => {
                spans.push((h, i));
                start = None;
            }
            _ => {}
        }
    }
    assert!(start.is_none(), "{name} under {preset}: ends in contact");
    let events = &out.state.log.events;
    assert_eq!(
        spans.len(),
        events.len(),
        "{name} under {preset}: contact intervals against logged episodes"
    );
    let eps: Vec<Episode> = events
        .iter()
        .zip(spans)
        .map(|(e, (h, x))| {
            assert_eq!(rows[h].t, e.t_hit, "{name} under {preset}: hit time");
            let obstacle = m
                .world
                .obstacles
                .iter()
                .map(|s| s.signed_distance(e.x_hit))
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(k, _)| k)
                .expect("the world has obstacles");
            Episode {
                obstacle,
                event: e.clone(),
                rows: rows[h..=x].to_vec(),
            }
        })
        .collect();
    println!(
        "{name} under {preset}: converged at {:?} s; {}",
        out.state.t_converged,
        eps.iter()
            .map(|e| format!(
                "obstacle {} s = {} tie {} {} hit ({:.4}, {:.4}) exit ({:.4}, {:.4}) τ0 ({:.3}, {:.3}) x ≥ {:.4} y in [{:.4}, {:.4}]",
                e.obstacle,
                e.event.slide_sign,
                e.event.tie_break,
                e.cause(),
                e.hit().x,
                e.hit().y,
                e.exit().x,
                e.exit().y,
                e.tau0().x,
                e.tau0().y,
                e.min_x(),
                e.min_y(),
                e.max_y()
            ))
            .collect::<Vec<_>>()
            .join("; ")
    );
    eps
}

/// Obstacle order, slide signs, tie-break flags and exit causes.
fn assert_sequence(
    eps: &[Episode],
    what: &str,
    obstacles: &[usize],
    signs: &[f64],
    tie: &[bool],
    causes: &[&str],
) {
    let got: Vec<usize> = eps.iter().map(|e| e.obstacle).collect();
    assert_eq!(got, obstacles, "{what}: obstacles hit");
    let got: Vec<f64> = eps.iter().map(|e| e.event.slide_sign).collect();
    assert_eq!(got, signs, "{what}: slide signs");
    let got: Vec<bool> = eps.iter().map(|e| e.event.tie_break).collect();
    assert_eq!(got, tie, "{what}: tie-breaks");
    let got: Vec<&str> = eps.iter().map(|e| e.cause()).collect();
    assert_eq!(got, causes, "{what}: exit causes");
    assert!(
        eps.iter()
            .all(|e| e.event.exit_cause != EpisodeEnd::Open && e.event.t_exit.is_some()),
        "{what}: every episode ended"
    );
}

/// fig05's and trap-pi's disk, centre x.
const DISK_X: f64 = 0.535;

/// The walls' capsule radius: a robot sliding round a wall's end is on the end cap's surface,
/// this far from the end point; "round the end" is asserted as more than half of it past the
/// end point.
const R: f64 = 0.01;

#[test]
fn fig05_keeps_disk_then_pi_under_both_presets() {
    // Story: hit the disk, slide round it, leave on its left side; hit the underside of the
    // Π's lower bar (y = 0.55 ± 0.01, x from 0.32 to 0.44), slide toward −x round its end cap
    // at (0.32, 0.55), leave into the opening.
    for (preset, set) in PRESETS {
        let what = format!("fig05-disk-pi under {preset}");
        let eps = episodes("fig05-disk-pi", preset, set);
        assert_sequence(
            &eps,
            &what,
            &[0, 1],
            &[1.0, 1.0],
            &[false, false],
            &["guard", "guard"],
        );
        // Left side of the disk: left of its centre (measured 31 mm left of it).
        assert!(eps[0].exit().x < DISK_X - 0.01, "{what}: disk exit");
        // The underside of the lower bar: below the bar's axis, within its span.
        let h = eps[1].hit();
        assert!(h.y < 0.55 && (0.32..0.44).contains(&h.x), "{what}: Π hit");
        // Toward −x from the first sample (τ along the bar's axis).
        assert!(eps[1].tau0().x < -0.9, "{what}: Π slide direction");
        // Round the end cap: past its centre in x, above the bar's axis (in the opening).
        let x = eps[1].exit();
        assert!(x.x < 0.32 && x.y > 0.55, "{what}: Π exit");
    }
}

#[test]
fn fig09_keeps_box_then_wall_under_both_presets() {
    // Story: hit the box's top (y = 0.45) from inside, slide toward −x, down the inside of
    // the left wall (x = 0.45), round its lower end (y = 0.30), up its outside, leave; hit the
    // underside of the outer wall (y = 0.52, x from 0.30 to 0.58), slide round its left end,
    // leave over its top.
    for (preset, set) in PRESETS {
        let what = format!("fig09-maze under {preset}");
        let eps = episodes("fig09-maze", preset, set);
        assert_sequence(
            &eps,
            &what,
            &[0, 1],
            &[1.0, 1.0],
            &[false, false],
            &["guard", "guard"],
        );
        let h = eps[0].hit();
        assert!(h.y < 0.45 && (0.45..0.65).contains(&h.x), "{what}: box hit");
        assert!(eps[0].tau0().x < -0.9, "{what}: box slide direction");
        // Round the left wall's lower end: more than half the cap's radius below the end
        // point (the robot slides on the cap's surface, 0.01 below it), then up the wall's
        // outside (left of its axis x = 0.45, above its lower end) to the exit.
        assert!(
            eps[0].min_y() < 0.30 - R / 2.0,
            "{what}: round the lower end"
        );
        let x = eps[0].exit();
        assert!(
            x.x < 0.45 - R / 2.0 && x.y > 0.30,
            "{what}: leaves the left wall's outside"
        );
        let h = eps[1].hit();
        assert!(
            h.y < 0.52 && (0.30..0.58).contains(&h.x),
            "{what}: wall hit"
        );
        assert!(eps[1].tau0().x < -0.9, "{what}: wall slide direction");
        assert!(
            eps[1].min_x() < 0.30 - R / 2.0,
            "{what}: round the left end"
        );
        assert!(
            eps[1].exit().y > 0.52 + R / 2.0,
            "{what}: leaves over its top"
        );
    }
}

#[test]
fn fig11_keeps_the_tie_broken_normal_hit_under_both_presets() {
    // Story: one episode on the disk, hit along the normal; the slide direction comes from
    // the tie-break (default_slide_sign = +1); the guard ends the episode.
    for (preset, set) in PRESETS {
        let what = format!("fig11-normal-hit under {preset}");
        let eps = episodes("fig11-normal-hit", preset, set);
        assert_sequence(&eps, &what, &[0], &[1.0], &[true], &["guard"]);
    }
}

#[test]
fn trap_pi_keeps_disk_then_round_the_pi_under_both_presets() {
    // Story: the disk episode as in fig05; then hit the right leg's outer face (x = 0.42,
    // y from 0.45 to 0.68), slide up, over the top bar (y = 0.68), down the outside of the
    // left leg (x = 0.30), round its lower end (y = 0.55), leave into the pocket.
    for (preset, set) in PRESETS {
        let what = format!("trap-pi under {preset}");
        let eps = episodes("trap-pi", preset, set);
        assert_sequence(
            &eps,
            &what,
            &[0, 1],
            &[1.0, -1.0],
            &[false, false],
            &["guard", "guard"],
        );
        assert!(eps[0].exit().x < DISK_X - 0.01, "{what}: disk exit");
        let h = eps[1].hit();
        assert!(h.x > 0.42 && (0.45..0.68).contains(&h.y), "{what}: leg hit");
        assert!(eps[1].tau0().y > 0.9, "{what}: slides up");
        assert!(eps[1].max_y() > 0.68 + R / 2.0, "{what}: over the top bar");
        assert!(
            eps[1].min_x() < 0.30 - R / 2.0,
            "{what}: down the left leg's outside"
        );
        assert!(
            eps[1].exit().y < 0.55,
            "{what}: round the left leg's lower end"
        );
    }
}
