//! The run record read back: trajectory.csv and events.csv parse into the rows and episodes
//! that were written, bit for bit.
use crate::common;

use common::*;
use forcenav_sim::output::{events_csv, format_row, TRAJECTORY_EXTRA, TRAJECTORY_HEADER};
use forcenav_sim::record::csv::{read_events, read_trajectory};

fn roundtrip(name: &str, set: &[&str]) {
    let m = model(name, set);
    let (out, rows) = run_rows(&m);
    let k = m.supervisor.stiffness;
    let joints = m.arm.as_ref().map_or(0, |a| a.q0.len());
    let mut text = format!("{TRAJECTORY_HEADER},{TRAJECTORY_EXTRA}");
    for p in ["q", "qd", "tau"] {
        for j in 1..=joints {
            text.push_str(&format!(",{p}{j}"));
        }
    }
    text.push('\n');
    let mut line = String::new();
    for r in &rows {
        format_row(&mut line, r, k);
        text.push_str(&line);
        text.push('\n');
    }
    let back = read_trajectory(&text).unwrap();
    assert_eq!(back.rows.len(), rows.len(), "{name}");
    assert_eq!(back.joints, joints, "{name}");
    // Written again, the rows read back give the same bytes (so every number is the same f64,
    // NaN guards included), and the derived `switched` is the logged one.
    for (a, b) in rows.iter().zip(&back.rows) {
        let (mut la, mut lb) = (String::new(), String::new());
        format_row(&mut la, a, k);
        format_row(&mut lb, b, k);
        assert_eq!(la, lb, "{name} t = {}", a.t);
        assert_eq!(a.switched, b.switched, "{name} t = {}", a.t);
        assert_eq!(a.mode, b.mode);
    }
    let ev = events_csv(&out.state.log.events);
    let back = read_events(&ev).unwrap();
    assert_eq!(back, out.state.log.events, "{name}");
    assert!(!back.is_empty());
}

#[test]
fn trajectory_and_events_read_back_bit_for_bit() {
    roundtrip("fig05-disk-pi", &["sim.horizon=30"]);
    roundtrip("fig12-arm-disk-pi", &["sim.horizon=10"]);
}

#[test]
fn a_bad_cell_names_its_line_and_column() {
    let text = format!("{TRAJECTORY_HEADER}\n0,free,0,0,0,0,0,0,0,0,0,1,0,0,1\n0.001,free,x,0,0,0,0,0,0,0,0,1,0,0,1\n");
    let e = read_trajectory(&text).unwrap_err();
    assert_eq!(e.line, Some(3), "{e}");
    assert!(e.message.contains("column `x`"), "{e}");
    let e = read_trajectory("t,mode\n0,free\n").unwrap_err();
    assert!(e.message.contains("missing column(s) x, y"), "{e}");
}

#[test]
fn summary_and_stability_json_read_back_into_the_record() {
    use forcenav_sim::record::json::from_json;
    use forcenav_sim::record::{StabilityReport, Summary};
    // fig08's noise run has exits with a 0/0 speed ratio: NaN, written as null.
    for (name, set) in [
        ("fig05-disk-pi", "sim.horizon=30"),
        ("fig08-noise-1mN", "sim.horizon=5"),
        ("fig12-arm-disk-pi", "sim.horizon=5"),
    ] {
        let m = model(name, &[set]);
        let dir = std::env::temp_dir().join(format!("forcenav-json-{name}-{}", std::process::id()));
        let (_, summary) = forcenav_sim::output::run_to_dir(&m, &dir, 1000, true).unwrap();
        let s: Summary = from_json(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
            .unwrap_or_else(|e| panic!("{name}: summary.json: {e}"));
        let st: StabilityReport =
            from_json(&std::fs::read_to_string(dir.join("stability.json")).unwrap())
                .unwrap_or_else(|e| panic!("{name}: stability.json: {e}"));
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(s.termination, summary.termination, "{name}");
        assert_eq!(s.episodes, summary.episodes);
        assert_eq!(s.link_lengths, summary.link_lengths);
        assert_eq!(s.stability, st.verdict);
        assert_eq!(
            s.options, m.spec,
            "{name}: summary.json's options read back typed"
        );
    }
}

/// summary.json's `options` is the resolved scenario, written through a JSON value (keys
/// sorted) and read back as a typed `Spec`: for every built-in, what is read is what was
/// written.
#[test]
fn every_builtin_spec_reads_back_from_summary_options() {
    use forcenav_sim::record::json::from_json;
    use forcenav_sim::scenario::BUILTIN;
    for (name, _) in BUILTIN {
        let m = model(name, &[]);
        let text = serde_json::to_string(&serde_json::to_value(&m.spec).unwrap()).unwrap();
        let back: forcenav_sim::Spec =
            from_json(&text).unwrap_or_else(|e| panic!("{name}: options: {e}"));
        assert_eq!(back, m.spec, "{name}");
    }
}
