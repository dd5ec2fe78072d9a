//! fig05, fig09, fig11 and trap-pi keep the episode sequences of docs/scenarios.md under
//! both presets — `paper-robust`, as the built-in files select it, and the new default,
//! `controller={ preset = "default" }` (the whole `[controller]` table replaced by the
//! preset's defaults, as `forcenav bench-nav`'s `default` controller and the report's preset
//! page define it).
//!
//! What is expected is read from the document itself: the table under
//! [`TABLE_HEADING`] in docs/scenarios.md, one row per episode, so the document and the test
//! cannot drift apart. For each world and preset the test asserts that the run converges,
//! the obstacles the episodes hit in order (the obstacle nearest each hit point, by the true
//! geometry's signed distance), each episode's slide sign s (τ = s·R(90°)η) and tie-break
//! flag, its exit cause, and every condition of the row's geometric columns: where the hit
//! lies, which way the robot slides (τ at the first contact sample), how far it goes on the
//! way (round which end) and where it leaves.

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

/// docs/scenarios.md, which states the episodes this test checks.
const SCENARIOS_MD: &str = include_str!("../../../../docs/scenarios.md");

/// The heading of docs/scenarios.md over the episode table.
const TABLE_HEADING: &str = "### The episodes, under both presets";

/// Where docs/scenarios.md defines *r*, the walls' capsule radius its conditions use.
const R_DEFINITION: &str = "*r* = ";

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
    fn max_x(&self) -> f64 {
        self.rows
            .iter()
            .map(|r| r.x.x)
            .fold(f64::NEG_INFINITY, f64::max)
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

/// What a condition of the table bounds: a coordinate of the hit or exit point, of τ at the
/// first contact sample, or the least or largest coordinate over the episode.
#[derive(Clone, Copy, Debug)]
enum Quantity {
    HitX,
    HitY,
    TauX,
    TauY,
    MinX,
    MaxX,
    MinY,
    MaxY,
    ExitX,
    ExitY,
}

impl Quantity {
    /// The quantity named `name` in the column `column` of the table.
    fn parse(column: &str, name: &str) -> Option<Quantity> {
        Some(match (column, name) {
            ("hit at", "x") => Quantity::HitX,
            ("hit at", "y") => Quantity::HitY,
            ("slide starts", "τ_x") => Quantity::TauX,
            ("slide starts", "τ_y") => Quantity::TauY,
            ("on the way", "min x") => Quantity::MinX,
            ("on the way", "max x") => Quantity::MaxX,
            ("on the way", "min y") => Quantity::MinY,
            ("on the way", "max y") => Quantity::MaxY,
            ("leaves at", "x") => Quantity::ExitX,
            ("leaves at", "y") => Quantity::ExitY,
            _ => return None,
        })
    }

    fn of(self, e: &Episode) -> f64 {
        match self {
            Quantity::HitX => e.hit().x,
            Quantity::HitY => e.hit().y,
            Quantity::TauX => e.tau0().x,
            Quantity::TauY => e.tau0().y,
            Quantity::MinX => e.min_x(),
            Quantity::MaxX => e.max_x(),
            Quantity::MinY => e.min_y(),
            Quantity::MaxY => e.max_y(),
            Quantity::ExitX => e.exit().x,
            Quantity::ExitY => e.exit().y,
        }
    }
}

/// One bound of a condition: the value and whether it is strict (`<`, `>`).
#[derive(Clone, Copy, Debug)]
struct Bound {
    value: f64,
    strict: bool,
}

/// One condition of the table's geometric columns: `q < b`, `q > a` or `a ≤ q < b`.
#[derive(Clone, Debug)]
struct Condition {
    /// The column and the condition as the document writes it.
    text: String,
    quantity: Quantity,
    lower: Option<Bound>,
    upper: Option<Bound>,
}

impl Condition {
    fn holds(&self, v: f64) -> bool {
        let above = self
            .lower
            .is_none_or(|b| if b.strict { v > b.value } else { v >= b.value });
        let below = self
            .upper
            .is_none_or(|b| if b.strict { v < b.value } else { v <= b.value });
        above && below
    }
}

/// One row of the table: an episode as the document states it.
struct Expected {
    obstacle: usize,
    slide_sign: f64,
    tie_break: bool,
    cause: String,
    conditions: Vec<Condition>,
}

/// The table's columns, in the order the document writes them.
const COLUMNS: [&str; 10] = [
    "world",
    "episode",
    "obstacle",
    "s",
    "tie-break",
    "ends by",
    "hit at",
    "slide starts",
    "on the way",
    "leaves at",
];

/// The columns holding conditions.
const CONDITION_COLUMNS: [&str; 4] = ["hit at", "slide starts", "on the way", "leaves at"];

/// The cells of a markdown table row `| a | b |`.
fn cells(line: &str) -> Vec<&str> {
    let inner = line.trim();
    let inner = inner.strip_prefix('|').unwrap_or(inner);
    let inner = inner.strip_suffix('|').unwrap_or(inner);
    inner.split('|').map(str::trim).collect()
}

/// A value of the document: numbers and *r* joined by `+` and `−` (`0.30 − r/2`), evaluated
/// left to right as the f64 sum the test would write (`0.30 - R / 2.0`).
fn value(text: &str, r: f64) -> Option<f64> {
    let text = text.replace('−', "-");
    let mut tokens = text.split_whitespace();
    let atom = |t: &str| match t {
        "r" => Some(r),
        "r/2" => Some(r / 2.0),
        t => t.parse::<f64>().ok(),
    };
    let mut v = atom(tokens.next()?)?;
    while let Some(op) = tokens.next() {
        let a = atom(tokens.next()?)?;
        v = match op {
            "+" => v + a,
            "-" => v - a,
            _ => return None,
        };
    }
    Some(v)
}

/// The comparison operator `op`: (strict, whether the quantity is below the value).
fn operator(op: &str) -> Option<(bool, bool)> {
    match op {
        "<" => Some((true, true)),
        "≤" | "<=" => Some((false, true)),
        ">" => Some((true, false)),
        "≥" | ">=" => Some((false, false)),
        _ => None,
    }
}

/// The condition `text` of column `column`: `q op v`, or `a op q op b` for a range.
fn condition(column: &str, text: &str, r: f64) -> Option<Condition> {
    let ops: Vec<(usize, &str)> = text
        .split_whitespace()
        .enumerate()
        .filter(|(_, t)| operator(t).is_some())
        .collect();
    let words: Vec<&str> = text.split_whitespace().collect();
    let join = |w: &[&str]| w.join(" ");
    let (quantity, lower, upper) = match ops[..] {
        [(i, op)] => {
            let q = Quantity::parse(column, &join(&words[..i]))?;
            let (strict, below) = operator(op)?;
            let b = Some(Bound {
                value: value(&join(&words[i + 1..]), r)?,
                strict,
            });
            if below {
                (q, None, b)
            } else {
                (q, b, None)
            }
        }
        [(i, op1), (j, op2)] => {
            let ((s1, true), (s2, true)) = (operator(op1)?, operator(op2)?) else {
                return None;
            };
            let q = Quantity::parse(column, &join(&words[i + 1..j]))?;
            let lo = value(&join(&words[..i]), r)?;
            let hi = value(&join(&words[j + 1..]), r)?;
            (
                q,
                Some(Bound {
                    value: lo,
                    strict: s1,
                }),
                Some(Bound {
                    value: hi,
                    strict: s2,
                }),
            )
        }
        _ => return None,
    };
    Some(Condition {
        text: format!("{column}: {text}"),
        quantity,
        lower,
        upper,
    })
}

/// *r*, as docs/scenarios.md defines it (`*r* = 0.01 m`).
fn capsule_radius() -> f64 {
    let at = SCENARIOS_MD
        .find(R_DEFINITION)
        .unwrap_or_else(|| panic!("docs/scenarios.md: no `{R_DEFINITION}` defining r"));
    let rest = &SCENARIOS_MD[at + R_DEFINITION.len()..];
    let number = rest.split_whitespace().next().unwrap_or("");
    number.parse().unwrap_or_else(|_| {
        panic!("docs/scenarios.md: `{R_DEFINITION}{number}`: r is not a number")
    })
}

/// The episodes docs/scenarios.md's table states for `world`, in order. Panics naming the
/// line of a malformed row, and when the table has no row for `world`.
fn expected(world: &str) -> Vec<Expected> {
    let r = capsule_radius();
    let start = SCENARIOS_MD
        .lines()
        .position(|l| l.trim() == TABLE_HEADING)
        .unwrap_or_else(|| panic!("docs/scenarios.md: no heading `{TABLE_HEADING}`"));
    let mut table = SCENARIOS_MD
        .lines()
        .enumerate()
        .skip(start + 1)
        .skip_while(|(_, l)| !l.trim_start().starts_with('|'))
        .take_while(|(_, l)| l.trim_start().starts_with('|'));
    let (header_line, header) = table
        .next()
        .unwrap_or_else(|| panic!("docs/scenarios.md: no table under `{TABLE_HEADING}`"));
    assert_eq!(
        cells(header),
        COLUMNS,
        "docs/scenarios.md line {}: the episode table's columns",
        header_line + 1
    );
    let (rule_line, rule) = table
        .next()
        .unwrap_or_else(|| panic!("docs/scenarios.md: the episode table has no rows"));
    assert!(
        cells(rule)
            .iter()
            .all(|c| !c.is_empty() && c.chars().all(|ch| matches!(ch, '-' | ':'))),
        "docs/scenarios.md line {} (`{rule}`): not the rule under the table's header",
        rule_line + 1
    );
    let mut out = Vec::new();
    for (k, line) in table {
        let row = cells(line);
        let at = format!("docs/scenarios.md line {} (`{line}`)", k + 1);
        assert_eq!(row.len(), COLUMNS.len(), "{at}: {} cells", row.len());
        let cell = |name: &str| row[COLUMNS.iter().position(|c| *c == name).unwrap()];
        if cell("world").trim_matches('`') != world {
            continue;
        }
        let episode: usize = cell("episode")
            .parse()
            .unwrap_or_else(|_| panic!("{at}: episode is not a number"));
        assert_eq!(
            episode,
            out.len() + 1,
            "{at}: episodes are numbered 1, 2, … in order"
        );
        let obstacle = cell("obstacle")
            .split_whitespace()
            .next()
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{at}: obstacle is not `N (name)`"));
        let slide_sign = match cell("s") {
            "+1" => 1.0,
            "−1" | "-1" => -1.0,
            s => panic!("{at}: s is `{s}`, not +1 or −1"),
        };
        let tie_break = match cell("tie-break") {
            "yes" => true,
            "no" => false,
            s => panic!("{at}: tie-break is `{s}`, not yes or no"),
        };
        let mut conditions = Vec::new();
        for column in CONDITION_COLUMNS {
            let text = cell(column);
            if text == "—" {
                continue;
            }
            for c in text.split(", ") {
                conditions.push(condition(column, c, r).unwrap_or_else(|| {
                    panic!("{at}: `{c}` is not a condition of column `{column}`")
                }));
            }
        }
        out.push(Expected {
            obstacle,
            slide_sign,
            tie_break,
            cause: cell("ends by").to_string(),
            conditions,
        });
    }
    assert!(
        !out.is_empty(),
        "docs/scenarios.md's episode table has no row for {world}"
    );
    out
}

/// Runs `world` under both presets and checks its episodes against docs/scenarios.md's
/// table: obstacle order, slide signs, tie-break flags and exit causes exactly, and every
/// condition of each episode's row.
fn check_world(world: &str) {
    let want = expected(world);
    for (preset, set) in PRESETS {
        let what = format!("{world} under {preset}");
        let eps = episodes(world, preset, set);
        let got: Vec<usize> = eps.iter().map(|e| e.obstacle).collect();
        let exp: Vec<usize> = want.iter().map(|e| e.obstacle).collect();
        assert_eq!(got, exp, "{what}: obstacles hit");
        let got: Vec<f64> = eps.iter().map(|e| e.event.slide_sign).collect();
        let exp: Vec<f64> = want.iter().map(|e| e.slide_sign).collect();
        assert_eq!(got, exp, "{what}: slide signs");
        let got: Vec<bool> = eps.iter().map(|e| e.event.tie_break).collect();
        let exp: Vec<bool> = want.iter().map(|e| e.tie_break).collect();
        assert_eq!(got, exp, "{what}: tie-breaks");
        let got: Vec<&str> = eps.iter().map(|e| e.cause()).collect();
        let exp: Vec<&str> = want.iter().map(|e| e.cause.as_str()).collect();
        assert_eq!(got, exp, "{what}: exit causes");
        assert!(
            eps.iter()
                .all(|e| e.event.exit_cause != EpisodeEnd::Open && e.event.t_exit.is_some()),
            "{what}: every episode ended"
        );
        for (k, (e, w)) in eps.iter().zip(&want).enumerate() {
            for c in &w.conditions {
                let v = c.quantity.of(e);
                assert!(
                    c.holds(v),
                    "{what}: episode {}: {} does not hold ({:?} = {v})",
                    k + 1,
                    c.text,
                    c.quantity
                );
            }
        }
    }
}

#[test]
fn fig05_keeps_disk_then_pi_under_both_presets() {
    check_world("fig05-disk-pi");
}

#[test]
fn fig09_keeps_box_then_wall_under_both_presets() {
    check_world("fig09-maze");
}

#[test]
fn fig11_keeps_the_tie_broken_normal_hit_under_both_presets() {
    check_world("fig11-normal-hit");
}

#[test]
fn trap_pi_keeps_disk_then_round_the_pi_under_both_presets() {
    check_world("trap-pi");
}

#[test]
fn the_documents_conditions_read_as_the_test_would_write_them() {
    // The values evaluate left to right in f64, as `0.30 - R / 2.0` does.
    let r = 0.01;
    assert_eq!(value("0.30 − r/2", r), Some(0.30 - r / 2.0));
    assert_eq!(value("0.535 − 0.01", r), Some(0.535 - 0.01));
    assert_eq!(value("−0.9", r), Some(-0.9));
    assert_eq!(value("0.52 + r/2", r), Some(0.52 + r / 2.0));
    assert_eq!(value("0.52 +", r), None);
    // A range is half-open, as `(a..b).contains(&x)`.
    let c = condition("hit at", "0.32 ≤ x < 0.44", r).unwrap();
    assert!(c.holds(0.32) && c.holds(0.43) && !c.holds(0.44) && !c.holds(0.31));
    assert!(!c.holds(f64::NAN));
    let c = condition("slide starts", "τ_y > 0.9", r).unwrap();
    assert!(!c.holds(0.9) && c.holds(0.91));
    // A quantity belongs to its column.
    assert!(condition("hit at", "τ_x < −0.9", r).is_none());
    assert!(condition("on the way", "min x 0.30", r).is_none());
}
