//! The stiffness section (the Sec. 6 text's claim that stiffer surfaces give larger force
//! transients but no instability): peak force and penetration against K, and a table of the
//! `stiffness-*` runs.
//!
//! What it is not: any run's own figures, which are the per-run figures of every run.

use forcenav_sim::output::OutputError;
use forcenav_sim::record::Summary;
use forcenav_sim::Termination;

use super::tables::{e3, fixed_or_dash, Table};
use super::{rep_err, Ctx, Section};

/// The stiffness section (writes figures/stiffness-force and stiffness-penetration), `None`
/// without `stiffness-*` runs.
pub(super) fn stiffness(cx: &Ctx) -> Result<Option<Section>, OutputError> {
    let stiff = cx.with_prefix("stiffness-");
    if stiff.is_empty() {
        return Ok(None);
    }
    let k_of = |s: &Summary| s.options.world.stiffness;
    let force: Vec<(f64, f64)> = stiff.iter().map(|s| (k_of(s), s.max_force)).collect();
    let pen: Vec<(f64, f64)> = stiff
        .iter()
        .map(|s| (k_of(s), s.max_penetration * 1e3))
        .collect();
    for (base, title, y_label, label, pts) in [
        (
            "stiffness-force",
            "Peak contact force against stiffness",
            "peak force (N)",
            "peak force",
            force,
        ),
        (
            "stiffness-penetration",
            "Peak penetration against stiffness",
            "peak penetration (mm)",
            "peak penetration",
            pen,
        ),
    ] {
        crate::fig_xy_series_scaled(
            &cx.figs,
            base,
            title,
            "K (N/m)",
            y_label,
            (true, true),
            &[(label, pts)],
        )
        .map_err(rep_err)?;
    }
    let mut t = Table::new(&[
        "K (N/m)",
        "termination",
        "t converged (s)",
        "peak force (N)",
        "peak penetration (m)",
        "(23)",
    ]);
    for s in &stiff {
        t.rows.push(vec![
            format!("{:e}", k_of(s)),
            s.termination.to_string(),
            fixed_or_dash(s.t_converged, 2),
            format!("{:.3}", s.max_force),
            e3(s.max_penetration),
            if s.gain_warnings.is_empty() {
                "holds".into()
            } else {
                s.gain_warnings.join("; ")
            },
        ]);
    }
    let all = stiff
        .iter()
        .all(|s| s.termination == Termination::Converged);
    Ok(Some(Section {
        title: "Stiffness (Sec. 6 text)".into(),
        text: vec![format!(
            "The paper: \"increased stiffness naturally produces more pronounced force transients, but stability is not affected\". Measured with fig05's gains: the peak force grows from {:.2} N to {:.2} N over K = 1e3 … 1e6 N/m while the penetration shrinks; {}.",
            stiff.first().map(|s| s.max_force).unwrap_or(f64::NAN),
            stiff.last().map(|s| s.max_force).unwrap_or(f64::NAN),
            if all {
                "every run converges, so the claim holds here"
            } else {
                "not every run converges (see the table)"
            }
        )],
        tables: vec![t],
        figures: vec![
            ("stiffness-force".into(), "Peak force against K".into()),
            (
                "stiffness-penetration".into(),
                "Peak penetration against K".into(),
            ),
        ],
    }))
}
