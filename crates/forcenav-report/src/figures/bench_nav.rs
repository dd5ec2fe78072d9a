//! The figure of `forcenav bench-nav`: per controller, the success rate with its 95 % Wilson
//! interval and the median and max peak force, canonical and generated worlds side by side.
//!
//! Both panels have a categorical x axis: one tick per controller of [`CONTROLLERS`], in its
//! order, labelled with the controller's name (the oracle baseline's with "(oracle)"), the
//! names wrapped onto a second line when they would not fit their column; no numbers. Each
//! legend is a strip over its panel, outside the plot area, so it hides no point.
//!
//! The peak force is on a log axis, and a peak force of exactly 0 (a controller that never
//! touched anything in any world: the potential field, which keeps away from the obstacles it
//! is given) has no place on one. It is drawn in a row of its own under the lowest decade,
//! labelled "0" and cut off from the decades by a broken-axis mark — a zero, not a small
//! force: the decades above the break start where the non-zero forces do.
//!
//! What it is not: the benchmark (`forcenav_lab::bench_nav`) or its table. The arm's
//! benchmark (`forcenav bench-nav --robot arm`) draws no figure.

use std::path::{Path, PathBuf};

use forcenav_lab::bench_nav::{TableRow, CONTROLLERS};

use super::legend::MarkerKind;
use super::panel::{render_fig, LegendAt, Line, Markers, Panel};
use super::scales::category_x;
use super::style::{BLUE, ORANGE};
use crate::ReportError;
use plotters::style::RGBColor;

/// x offset of each world group from its controller's tick.
fn group_offset(group: &str) -> f64 {
    if group == "canonical" {
        -0.15
    } else {
        0.15
    }
}

/// x offset of the median (−) and the max (+) peak force within a group.
const FORCE_OFFSET: f64 = 0.05;

/// The controller of `r` on the categorical axis, offset for its group.
fn x_of(r: &TableRow) -> f64 {
    CONTROLLERS
        .iter()
        .position(|c| c.name == r.controller)
        .map(category_x)
        .unwrap_or(f64::NAN)
        + group_offset(r.group)
}

/// The x axis's names: the controllers of [`CONTROLLERS`] in order, the oracle marked.
pub(super) fn controller_labels() -> Vec<String> {
    CONTROLLERS
        .iter()
        .map(|c| {
            if c.copies_world {
                format!("{} (oracle)", c.name)
            } else {
                c.name.to_string()
            }
        })
        .collect()
}

/// Grey of the legend's shape entries (the shapes are drawn in their group's colour).
const KEY_GREY: RGBColor = RGBColor(90, 90, 90);

/// A legend entry that draws nothing: a marker set whose one point is nowhere (NaN points
/// are neither fitted nor drawn; the strip legend lists every set that has points).
fn key_marker(label: &str, kind: MarkerKind, size: u32) -> Markers {
    Markers {
        label: label.into(),
        pts: vec![(f64::NAN, f64::NAN)],
        color: KEY_GREY,
        kind,
        size,
    }
}

/// A legend entry that draws nothing: a line of one point (a single point draws no segment).
fn key_line(label: String, color: RGBColor, width: u32) -> Line {
    Line::new(label, vec![(f64::NAN, f64::NAN)], color).width(width)
}

/// Draws `bench-nav.svg` and `.png` into `out` from the table's rows: on top the success rate
/// (%, dots) with its Wilson interval (vertical bars), below the median (dots) and max
/// (triangles) peak force on a log axis with a row for zeros; controllers by name on both x
/// axes, canonical worlds (orange) left of generated ones (blue) at each. The legends say
/// the colours once (the world groups) and the shapes in grey.
pub fn fig_bench_nav(
    rows: &[TableRow],
    out: &Path,
    title: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    if rows.is_empty() {
        return Err(ReportError::Empty("bench-nav: no table rows".into()));
    }
    let mut rate = Panel::new("", "success rate (%)");
    rate.x_categories = controller_labels();
    rate.y_range = Some((-4.0, 104.0));
    rate.legend = LegendAt::Strip;
    let mut force = Panel::new("", "peak force (N)");
    force.x_categories = controller_labels();
    force.log_y = true;
    force.zero_row = true;
    force.legend = LegendAt::Strip;
    for (group, color) in [("canonical", ORANGE), ("generated", BLUE)] {
        let rs: Vec<&TableRow> = rows.iter().filter(|r| r.group == group).collect();
        if rs.is_empty() {
            continue;
        }
        rate.lines.push(key_line(
            format!("{group} worlds ({} each)", rs[0].runs),
            color,
            10,
        ));
        rate.markers.push(rate_dots(&rs, color));
        for r in &rs {
            let x = x_of(r);
            rate.lines.push(Line {
                label: None,
                ..Line::new(
                    "",
                    vec![(x, 100.0 * r.wilson[0]), (x, 100.0 * r.wilson[1])],
                    color,
                )
                .width(3)
            });
        }
        let forces = |f: fn(&TableRow) -> Option<f64>, dx: f64| -> Vec<(f64, f64)> {
            rs.iter()
                .filter_map(|r| f(r).map(|v| (x_of(r) + dx, v)))
                .collect()
        };
        for (pts, kind, size) in [
            (
                forces(|r| r.median_peak_force, -FORCE_OFFSET),
                MarkerKind::Dot,
                5,
            ),
            (
                forces(|r| r.max_peak_force, FORCE_OFFSET),
                MarkerKind::Triangle,
                6,
            ),
        ] {
            force.markers.push(Markers {
                label: String::new(),
                pts,
                color,
                kind,
                size,
            });
        }
    }
    rate.lines
        .push(key_line("95 % Wilson interval".into(), KEY_GREY, 3));
    rate.markers
        .push(key_marker("success rate", MarkerKind::Dot, 5));
    force
        .markers
        .push(key_marker("median over the worlds", MarkerKind::Dot, 5));
    force
        .markers
        .push(key_marker("max over the worlds", MarkerKind::Triangle, 6));
    render_fig(
        out,
        "bench-nav",
        title.to_string(),
        vec![(0.56, rate), (0.44, force)],
    )
}

/// The success rates (%) of `rs` as dots.
fn rate_dots(rs: &[&TableRow], color: RGBColor) -> Markers {
    Markers {
        label: String::new(),
        pts: rs.iter().map(|r| (x_of(r), 100.0 * r.rate())).collect(),
        color,
        kind: MarkerKind::Dot,
        size: 5,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::text_size;
    use quick_xml::events::Event;

    /// The rows of a bench-nav table.csv (its first twelve columns, which hold no quotes).
    fn rows_of(csv: &str) -> Vec<TableRow> {
        let opt = |s: &str| s.parse::<f64>().ok();
        csv.lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                TableRow {
                    group: if f[0] == "canonical" {
                        "canonical"
                    } else {
                        "generated"
                    },
                    controller: CONTROLLERS
                        .iter()
                        .find(|c| c.name == f[1])
                        .expect("a known controller")
                        .name,
                    sets: String::new(),
                    runs: f[2].parse().unwrap(),
                    reachable: f[3].parse().unwrap(),
                    successes: f[4].parse().unwrap(),
                    wilson: [f[6].parse().unwrap(), f[7].parse().unwrap()],
                    median_time: opt(f[8]),
                    median_path_ratio: opt(f[9]),
                    median_peak_force: opt(f[10]),
                    max_peak_force: opt(f[11]),
                    episodes: 0,
                    contact_lost: 0,
                    terminations: Default::default(),
                }
            })
            .collect()
    }

    /// The 1000-world table of docs/bench-nav/ (the figure in the README).
    fn docs_rows() -> Vec<TableRow> {
        let p = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../docs/bench-nav/table.csv"
        );
        rows_of(&std::fs::read_to_string(p).unwrap())
    }

    /// The figure of `rows` drawn into a fresh directory (under `FORCENAV_REPORT_OUT` when
    /// set, to keep it); its SVG's text.
    fn draw(name: &str, rows: &[TableRow]) -> (PathBuf, String) {
        let base = std::env::var_os("FORCENAV_REPORT_OUT")
            .map(PathBuf::from)
            .unwrap_or_else(|| std::env::temp_dir().join(format!("fnr-{}", std::process::id())));
        let dir = base.join(name);
        let _ = std::fs::remove_dir_all(&dir);
        let title = "bench-nav: 1000 generated worlds (seed 1) and the canonical worlds";
        let files = fig_bench_nav(rows, &dir, title).unwrap();
        let svg = std::fs::read_to_string(&files[0]).unwrap();
        (files[1].clone(), svg)
    }

    /// A `<text>` of the SVG: content, anchor point, anchors, size, rotation.
    #[derive(Debug, Clone)]
    struct SvgText {
        text: String,
        x: f64,
        y: f64,
        anchor: String,
        dy: String,
        size: f64,
        rotate: Option<f64>,
    }

    impl SvgText {
        /// Its box (px: left, top, right, bottom), as the text is laid out (see text.rs).
        fn bbox(&self) -> [f64; 4] {
            let (w, h) = text_size(&self.text, (self.size * 1.24).round() as u32);
            let (u0, u1) = match self.anchor.as_str() {
                "middle" => (-w / 2.0, w / 2.0),
                "end" => (-w, 0.0),
                _ => (0.0, w),
            };
            let (v0, v1) = match self.dy.as_str() {
                "0.76em" => (0.0, h),
                "0.5ex" => (-h / 2.0, h / 2.0),
                _ => (-h, 0.0),
            };
            match self.rotate {
                // rotate(270): a point (u, v) from the anchor goes to (v, −u).
                Some(r) if (r - 270.0).abs() < 1e-9 => {
                    [self.x + v0, self.y - u1, self.x + v1, self.y - u0]
                }
                Some(r) => panic!("rotation {r} not handled"),
                None => [self.x + u0, self.y + v0, self.x + u1, self.y + v1],
            }
        }
    }

    /// What the layout tests read from an SVG: its texts, and its markers' boxes (circles
    /// and filled polygons) with their centres.
    struct Svg {
        texts: Vec<SvgText>,
        markers: Vec<([f64; 4], (f64, f64), &'static str)>,
    }

    fn attr(e: &quick_xml::events::BytesStart, k: &str) -> Option<String> {
        e.attributes()
            .flatten()
            .find(|a| a.key.as_ref() == k.as_bytes())
            .map(|a| String::from_utf8_lossy(&a.value).into_owned())
    }

    fn parse(svg: &str) -> Svg {
        let mut r = quick_xml::Reader::from_str(svg);
        let mut out = Svg {
            texts: Vec::new(),
            markers: Vec::new(),
        };
        let mut open: Option<SvgText> = None;
        let num = |e: &quick_xml::events::BytesStart, k: &str| -> f64 {
            attr(e, k).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN)
        };
        loop {
            match r.read_event().expect("the SVG parses") {
                Event::Start(e) if e.name().as_ref() == b"text" => {
                    let rotate = attr(&e, "transform").map(|t| {
                        t.trim_start_matches("rotate(")
                            .split(',')
                            .next()
                            .unwrap()
                            .trim()
                            .parse()
                            .unwrap()
                    });
                    open = Some(SvgText {
                        text: String::new(),
                        x: num(&e, "x"),
                        y: num(&e, "y"),
                        anchor: attr(&e, "text-anchor").unwrap_or_default(),
                        dy: attr(&e, "dy").unwrap_or_default(),
                        size: num(&e, "font-size"),
                        rotate,
                    });
                }
                Event::Text(t) => {
                    if let Some(o) = open.as_mut() {
                        o.text.push_str(&t.decode().unwrap());
                    }
                }
                Event::GeneralRef(g) => {
                    if let Some(o) = open.as_mut() {
                        let name: &[u8] = &g;
                        let s = match name {
                            b"amp" => "&",
                            b"lt" => "<",
                            b"gt" => ">",
                            b"quot" => "\"",
                            _ => "'",
                        };
                        o.text.push_str(s);
                    }
                }
                Event::End(e) if e.name().as_ref() == b"text" => {
                    // plotters writes the content on lines of its own.
                    out.texts.extend(
                        open.take()
                            .map(|mut t| {
                                t.text = t.text.trim().to_string();
                                t
                            })
                            .filter(|t| !t.text.is_empty()),
                    );
                }
                Event::Empty(e) | Event::Start(e) if e.name().as_ref() == b"circle" => {
                    let (cx, cy, rr) = (num(&e, "cx"), num(&e, "cy"), num(&e, "r"));
                    out.markers
                        .push(([cx - rr, cy - rr, cx + rr, cy + rr], (cx, cy), "circle"));
                }
                Event::Empty(e) | Event::Start(e) if e.name().as_ref() == b"polygon" => {
                    let pts: Vec<f64> = attr(&e, "points")
                        .unwrap_or_default()
                        .split([' ', ','])
                        .filter_map(|v| v.parse().ok())
                        .collect();
                    let xs: Vec<f64> = pts.iter().step_by(2).copied().collect();
                    let ys: Vec<f64> = pts.iter().skip(1).step_by(2).copied().collect();
                    let lo = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    let c = (
                        xs.iter().sum::<f64>() / xs.len() as f64,
                        ys.iter().sum::<f64>() / ys.len() as f64,
                    );
                    out.markers
                        .push(([lo(&xs), lo(&ys), hi(&xs), hi(&ys)], c, "polygon"));
                }
                Event::Eof => break,
                _ => {}
            }
        }
        out
    }

    fn overlap(a: [f64; 4], b: [f64; 4]) -> bool {
        // Boxes that share only an edge, or less than half a pixel, do not overlap.
        let e = 0.5;
        a[0] + e < b[2] && b[0] + e < a[2] && a[1] + e < b[3] && b[1] + e < a[3]
    }

    /// The category labels (centred texts at the tick size) as one panel's names each: the
    /// lines at one x joined in order, the panels apart by their y.
    fn x_axis_names(svg: &Svg) -> Vec<Vec<String>> {
        let tick = crate::figures::style::TICK_PX as f64 / 1.24;
        let mut labels: Vec<&SvgText> = svg
            .texts
            .iter()
            .filter(|t| t.anchor == "middle" && (t.size - tick).abs() < 1e-6)
            .collect();
        labels.sort_by(|a, b| a.y.total_cmp(&b.y));
        let mut panels: Vec<Vec<&SvgText>> = Vec::new();
        for t in labels {
            match panels.last_mut() {
                Some(p) if t.y - p.last().unwrap().y < 60.0 => p.push(t),
                _ => panels.push(vec![t]),
            }
        }
        panels
            .into_iter()
            .map(|mut p| {
                p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
                let mut names: Vec<(f64, String)> = Vec::new();
                for t in p {
                    match names.last_mut() {
                        Some((x, s)) if (*x - t.x).abs() < 1.0 => {
                            s.push(' ');
                            s.push_str(&t.text);
                        }
                        _ => names.push((t.x, t.text.clone())),
                    }
                }
                names.into_iter().map(|(_, s)| s).collect()
            })
            .collect()
    }

    #[test]
    fn x_axis_labels_are_exactly_the_controller_names() {
        let (_, svg) = draw("names", &docs_rows());
        let svg = parse(&svg);
        let want: Vec<String> = CONTROLLERS
            .iter()
            .map(|c| {
                let oracle = if c.copies_world { " (oracle)" } else { "" };
                format!("{}{oracle}", c.name)
            })
            .collect();
        assert_eq!(x_axis_names(&svg), vec![want.clone(), want]);
        // No numbered x ticks (the old axis read 0.5 … 5.5).
        for t in &svg.texts {
            assert!(
                !["0.5", "1.5", "2.5", "5.5"].contains(&t.text.as_str()),
                "{t:?}"
            );
        }
    }

    #[test]
    fn no_text_overlaps_another_or_a_marker_and_the_png_is_drawn() {
        let (png, svg) = draw("overlap", &docs_rows());
        let svg = parse(&svg);
        assert!(svg.texts.len() > 30, "{} texts", svg.texts.len());
        for (i, a) in svg.texts.iter().enumerate() {
            let ba = a.bbox();
            assert!(
                ba[0] >= 0.0 && ba[2] <= 800.0 && ba[1] >= 0.0 && ba[3] <= 600.0,
                "{a:?}"
            );
            for b in &svg.texts[i + 1..] {
                assert!(!overlap(ba, b.bbox()), "{a:?} overlaps {b:?}");
            }
            for (m, c, kind) in &svg.markers {
                assert!(!overlap(ba, *m), "{a:?} covers the {kind} at {c:?}");
            }
        }
        // Every controller's points are drawn: 10 rates and 10 + 10 forces, and the legend's
        // three marker symbols.
        let circles = svg.markers.iter().filter(|m| m.2 == "circle").count();
        let triangles = svg.markers.iter().filter(|m| m.2 == "polygon").count();
        assert_eq!((circles, triangles), (10 + 10 + 2, 10 + 1));
        let img = image::open(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (800, 600));
        let ink = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        assert!(ink > 20_000, "{ink} non-white pixels");
    }

    #[test]
    fn a_zero_peak_force_is_drawn_in_the_zero_row_not_at_a_small_force() {
        let rows = docs_rows();
        assert!(rows
            .iter()
            .any(|r| r.controller == "potential-field" && r.max_peak_force == Some(0.0)));
        let (_, svg) = draw("zero", &rows);
        let svg = parse(&svg);
        // The force panel's "0": the lower of the two y-axis zeros (the rate axis has one).
        let zero = svg
            .texts
            .iter()
            .filter(|t| t.text == "0" && t.anchor == "end")
            .max_by(|a, b| a.y.total_cmp(&b.y))
            .expect("a 0 on the force axis");
        let decades: Vec<&SvgText> = svg
            .texts
            .iter()
            .filter(|t| t.anchor == "end" && t.text.starts_with("10"))
            .collect();
        assert!(!decades.is_empty());
        // The decades are above the zero row, and start near the smallest non-zero force
        // (8.8 N): no label reaches down to 10⁻³.
        for d in &decades {
            assert!(
                d.y < zero.y - 10.0,
                "{d:?} is not above the zero row at {}",
                zero.y
            );
            assert!(!d.text.contains('⁻'), "{d:?}");
        }
        // The oracle's column in the force panel: its markers (median and max of both
        // groups) lie on the "0" row.
        let names = x_axis_names(&svg);
        assert_eq!(names.len(), 2);
        let oracle_x = svg
            .texts
            .iter()
            .filter(|t| t.text == "potential-field")
            .max_by(|a, b| a.y.total_cmp(&b.y))
            .unwrap()
            .x;
        let on_row: Vec<_> = svg
            .markers
            .iter()
            .filter(|(_, c, _)| (c.0 - oracle_x).abs() < 40.0 && c.1 > zero.y - 40.0)
            .collect();
        assert_eq!(on_row.len(), 4, "{on_row:?}");
        for (_, c, kind) in on_row {
            assert!(
                (c.1 - zero.y).abs() < 2.5,
                "{kind} at {c:?}, the 0 row at {}",
                zero.y
            );
        }
    }
}
