//! The redundant manipulator's section (Sec. 6.2, Fig. 12–19, Table 3): the arm's figures,
//! the model-error runs (`fig17-arm-error-*`) against the nominal fig12, the ablations of
//! [`super::ARM_ABLATIONS`] (no null-space term, the literal contact law) and the link
//! contacts the tip sensor cannot see.
//!
//! What it is not: the tip's per-run figures (drawn for every run by `write_report`).

use std::path::Path;

use forcenav_sim::output::OutputError;
use forcenav_sim::record::{Summary, UnsensedContact};

use super::tables::{e3, exit_table, fixed_or_dash, regulation_or_dash, Table};
use super::{counted, fig, guard_sentence, rep_err, Ctx, Section, ARM_ABLATIONS};
use crate::RunData;

/// The nominal arm run.
const NOMINAL: &str = "fig12-arm-disk-pi";

/// Sec. 6.2 (writes the arm figures, the k_o = 0 snapshots and fig17-deviation), `None`
/// without the nominal run.
pub(super) fn arm(cx: &Ctx) -> Result<Option<Section>, OutputError> {
    let (Some(r), Some(s)) = (cx.get(NOMINAL), cx.sum(NOMINAL)) else {
        return Ok(None);
    };
    arm_figures(r, &cx.figs)?;
    let mut text = vec![format!(
        "The 3-link arm's tip follows the same hybrid law: {}, {} at t = {} s, peak tip force {:.3} N, largest joint rate {:.2} rad/s. Link penetrations the controller could not sense: {} m (links 1–3).",
        counted(r.events.len(), "episode"),
        s.termination,
        fixed_or_dash(s.t_converged, 2),
        s.max_force,
        s.max_joint_rate.unwrap_or(f64::NAN),
        link_penetrations(s)
    )];
    text.push(guard_sentence(r));
    let errs = cx.with_prefix("fig17-arm-error-");
    // Tip-path deviation of each run from the nominal one up to its convergence (m),
    // computed once per run for the table and the prose.
    let deviations: Vec<(String, f64)> = std::iter::once(s)
        .chain(errs.iter().copied())
        .filter_map(|x| {
            let t_end = x.t_converged.unwrap_or(f64::INFINITY);
            cx.get(&x.scenario).map(|d| {
                (
                    x.scenario.clone(),
                    crate::path_deviation(&d.rows, &r.rows, crate::DEVIATION_EVERY, t_end),
                )
            })
        })
        .collect();
    let deviation = |x: &Summary| {
        deviations
            .iter()
            .find(|(n, _)| *n == x.scenario)
            .map(|(_, d)| *d)
    };
    let t3 = table3(cx, s, &errs, &deviation);
    let ablations = ablation_table(cx, s);
    text.extend(unsensed_sentences(r, s));
    text.extend(k_o_sentence(cx, s));
    text.extend(literal_law_sentence(cx, r));
    // Snapshots of the k_o = 0 ablation: where its links lie on the obstacles.
    let mut ablation_figure = None;
    if let Some(d) = cx.get(ARM_ABLATIONS[0].0) {
        let base = format!("{}-snapshots", ARM_ABLATIONS[0].0);
        crate::fig_arm_snapshots(d, &cx.figs, &base, 8).map_err(rep_err)?;
        ablation_figure = Some((
            base,
            "Without the null-space term (k_o = 0): arm configurations at regular times over the run, which does not converge (compare Fig. 12–13)".to_string(),
        ));
    }
    if !errs.is_empty() {
        let spread = errs
            .iter()
            .filter_map(|e| e.t_converged)
            .map(|t| (t - s.t_converged.unwrap_or(t)).abs())
            .fold(0.0, f64::max);
        let dev = errs.iter().filter_map(|e| deviation(e)).fold(0.0, f64::max);
        let dforce = errs
            .iter()
            .map(|e| (e.max_force - s.max_force).abs())
            .fold(0.0, f64::max);
        text.push(format!("Table 3 (model errors of 10, 20, 50 % in the computed-torque model's lengths and masses): convergence times differ from the nominal run by at most {spread:.2} s, the tip paths stay within {:.1} mm of the nominal one and the peak tip force differs by at most {dforce:.3} N — the near immunity the paper reports.", dev * 1e3));
        let labels: Vec<String> = errs
            .iter()
            .map(|e| {
                format!(
                    "{} % error",
                    e.scenario.trim_start_matches("fig17-arm-error-")
                )
            })
            .collect();
        let compared: Vec<(&str, &RunData)> = errs
            .iter()
            .zip(&labels)
            .filter_map(|(e, l)| cx.get(&e.scenario).map(|d| (l.as_str(), d)))
            .collect();
        crate::fig_path_deviation(
            ("nominal", r),
            &compared,
            &cx.figs,
            "fig17-deviation",
            "Fig. 17–19: tip path with 10/20/50 % model error against the nominal",
        )
        .map_err(rep_err)?;
    }
    let figures = [
        (
            "fig13-arm-snapshots".into(),
            "Fig. 12–13: arm configurations at regular times up to convergence, dark to light with time".into(),
        ),
        (fig(NOMINAL, "path"), "The tip's path".into()),
        ("fig14-joint-angles".into(), "Fig. 14: joint angles".into()),
        (fig(NOMINAL, "force"), "Fig. 15: tip force".into()),
        ("fig16-joint-rates".into(), "Fig. 16: joint rates".into()),
        (
            "fig17-deviation".into(),
            "Fig. 17–19: model errors — the nominal tip coordinates, and each run's distance from the nominal tip path (the four paths overlaid would be indistinguishable)".into(),
        ),
    ];
    Ok(Some(Section {
        title: "6.2 Redundant manipulator (Fig. 12–19, Table 3)".into(),
        text,
        tables: vec![exit_table(r), t3, ablations],
        figures: figures.into_iter().chain(ablation_figure).collect(),
    }))
}

/// Fig. 12–13 (snapshots of the links over the obstacles), 14 (joint angles with contact
/// shading), 16 (joint rates) for an arm run.
fn arm_figures(r: &RunData, figs: &Path) -> Result<(), OutputError> {
    crate::fig_arm_snapshots(r, figs, "fig13-arm-snapshots", 8).map_err(rep_err)?;
    crate::fig_joint_series(
        r,
        figs,
        "fig14-joint-angles",
        "q",
        "Fig. 14: joint angles",
        "θ (rad)",
    )
    .map_err(rep_err)?;
    crate::fig_joint_series(
        r,
        figs,
        "fig16-joint-rates",
        "qd",
        "Fig. 16: joint rates",
        "θ̇ (rad/s)",
    )
    .map_err(rep_err)?;
    Ok(())
}

/// The deepest unsensed penetration of each link, "a, b, c" in m ("" for a point mass).
fn link_penetrations(x: &Summary) -> String {
    x.link_max_penetration
        .as_ref()
        .map(|v| {
            v.iter()
                .map(|p| format!("{p:.2e}"))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default()
}

/// The unsensed link contacts of a run.
fn contacts(x: &Summary) -> Vec<UnsensedContact> {
    x.unsensed_contacts.clone().unwrap_or_default()
}

/// Table 3: the nominal run and the model-error runs.
fn table3(
    cx: &Ctx,
    s: &Summary,
    errs: &[&Summary],
    deviation: &dyn Fn(&Summary) -> Option<f64>,
) -> Table {
    let mut t3 = Table::new(&[
        "run",
        "model lengths × / masses ×",
        "termination",
        "t converged (s)",
        "episodes",
        "peak tip force (N)",
        "max |q̇| (rad/s)",
        "tip-path deviation from nominal (m)",
        "median |f − f_d| per episode > 3 s (N)",
        "unsensed link penetration (m)",
    ]);
    for x in std::iter::once(s).chain(errs.iter().copied()) {
        // `{:?}`: the shortest round-trip digits with a decimal point, as JSON writes them.
        let scales = x.options.robot.arm.as_ref().map_or("—".to_string(), |a| {
            format!("{:?} / {:?}", a.model_length_scale, a.model_mass_scale)
        });
        t3.rows.push(vec![
            x.scenario.clone(),
            scales,
            x.termination.to_string(),
            fixed_or_dash(x.t_converged, 3),
            x.episodes.to_string(),
            format!("{:.3}", x.max_force),
            format!("{:.3}", x.max_joint_rate.unwrap_or(f64::NAN)),
            deviation(x)
                .map(|d| format!("{d:.2e}"))
                .unwrap_or_else(|| "—".into()),
            regulation_or_dash(cx.get(&x.scenario)),
            link_penetrations(x),
        ]);
    }
    t3
}

/// The ablations against the nominal run: k_o = 0 and the literal contact law.
fn ablation_table(cx: &Ctx, s: &Summary) -> Table {
    let mut ablations = Table::new(&[
        "run",
        "change",
        "termination",
        "final distance (m)",
        "episodes",
        "median |f − f_d| per episode > 3 s (N)",
        "unsensed contacts: link–obstacle, deepest (m) at t (s), time in contact (s)",
    ]);
    let describe = |c: &UnsensedContact| {
        format!(
            "{}–{} {}: {:.2e} at {:.2}, {:.2}",
            c.link, c.obstacle, c.obstacle_kind, c.max_penetration, c.t_max, c.contact_time
        )
    };
    let mut abl_runs = vec![(s, "none (nominal)")];
    for (name, set) in ARM_ABLATIONS {
        if let Some(x) = cx.sum(name) {
            abl_runs.push((x, set));
        }
    }
    for (x, change) in &abl_runs {
        let c = contacts(x);
        ablations.rows.push(vec![
            x.scenario.clone(),
            change.to_string(),
            x.termination.to_string(),
            e3(x.final_distance),
            x.episodes.to_string(),
            regulation_or_dash(cx.get(&x.scenario)),
            if c.is_empty() {
                "none".into()
            } else {
                c.iter().map(describe).collect::<Vec<_>>().join("; ")
            },
        ]);
    }
    ablations
}

/// One sentence per unsensed link contact of the nominal run.
fn unsensed_sentences(r: &RunData, s: &Summary) -> Vec<String> {
    let first_hit = r.events.first().map(|e| e.t_hit).unwrap_or(f64::NAN);
    contacts(s)
        .iter()
        .map(|c| {
            let when = if c.t_last < first_hit {
                format!(", all before the first tip contact (t = {first_hit:.2} s): no touched point is known yet, so the null-space term (14) has nothing to act on")
            } else {
                String::new()
            };
            format!(
                "Link {} touches obstacle {} ({}) without the sensor seeing it from t = {:.2} s to {:.2} s ({:.2} s in contact), {:.2e} m deep at most{when}.",
                c.link, c.obstacle, c.obstacle_kind, c.t_first, c.t_last, c.contact_time, c.max_penetration
            )
        })
        .collect()
}

/// How the k_o = 0 ablation ends, and the link contacts it has that the nominal run `s`
/// avoids; `None` without that run.
fn k_o_sentence(cx: &Ctx, s: &Summary) -> Option<String> {
    let k0 = cx.sum(ARM_ABLATIONS[0].0)?;
    let nominal = contacts(s);
    // Contacts of the k_o = 0 run that the nominal run does not have, or has for less than
    // half the time.
    let extra: Vec<String> = contacts(k0)
        .iter()
        .filter(|c| {
            !nominal.iter().any(|n| {
                n.link == c.link && n.obstacle == c.obstacle && n.contact_time >= 0.5 * c.contact_time
            })
        })
        .map(|c| {
            format!(
                "link {} lies on obstacle {} ({}) for {:.1} s from t = {:.2} s, {:.2e} m deep at most",
                c.link, c.obstacle, c.obstacle_kind, c.contact_time, c.t_first, c.max_penetration
            )
        })
        .collect();
    Some(format!(
        "Without the null-space term (k_o = 0) the run ends `{}`, {:.3} m from the goal after {}{}.",
        k0.termination,
        k0.final_distance,
        counted(k0.episodes, "episode"),
        if extra.is_empty() {
            String::new()
        } else {
            format!(
                "; {} — contacts the nominal run avoids by moving the links away from the touched points in the Jacobian's null space",
                extra.join("; ")
            )
        }
    ))
}

/// The first episode's force regulation with the literal contact law against the nominal
/// run `r`; `None` without that run or an episode longer than 3 s in both.
fn literal_law_sentence(cx: &Ctx, r: &RunData) -> Option<String> {
    let (lit, dl) = (cx.sum(ARM_ABLATIONS[1].0)?, cx.get(ARM_ABLATIONS[1].0)?);
    let f_d = r.spec.controller.f_d;
    let (nom, lit_reg) = (r.force_regulation(f_d, 3.0), dl.force_regulation(f_d, 3.0));
    let (a, b) = (nom.first()?, lit_reg.first()?);
    Some(format!(
        "With the literal contact law (10) (`curvature = \"none\"`) the run ends `{}` and the first episode's median |f − f_d| is {:.4} N instead of {:.4} N: sliding round the disk needs a normal acceleration v²/R that (10) builds only through its slow integral; the feed-forward −ẋ·η̇ from the sensed normal supplies it (paper-notes §2.11e).",
        lit.termination, b.2, a.2
    ))
}
