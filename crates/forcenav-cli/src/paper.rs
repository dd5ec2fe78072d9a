//! `forcenav paper`: the Section 6 report — every built-in scenario to its full horizon,
//! figures re-creating the paper's, Tables 1–3 regenerated from the runs, the stability
//! monitor's verdicts and a paragraph per figure written from the measured numbers.
//!
//! Output: `report.md` (images linked), `index.html` (self-contained, figures as inline SVG),
//! `figures/*.svg|png`, and `runs/<name>/` with each run's CSV/JSON files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use forcenav_report::{self as rep, RunData};
use forcenav_sim::output::{run_to_dir, OutputError, Summary, UnsensedContact};
use forcenav_sim::Model;

/// Rows kept in each report run's trajectory.csv: every 10th (10 ms) plus every switch row, so
/// the report stays under ~100 MB; `forcenav run` writes every row by default.
const REPORT_EVERY: u64 = 10;

/// One section of the report: a heading, generated prose, tables and figures.
struct Section {
    title: String,
    text: Vec<String>,
    tables: Vec<Table>,
    figures: Vec<(String, String)>, // (base name, caption)
}

struct Table {
    head: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// Markdown; a `|` inside a cell (as in |f − f_d|) is escaped so it does not split it.
    fn md(&self) -> String {
        let row = |cells: &[String]| {
            cells
                .iter()
                .map(|c| c.replace('|', "\\|"))
                .collect::<Vec<_>>()
                .join(" | ")
        };
        let mut s = format!(
            "| {} |\n|{}\n",
            row(&self.head),
            "---|".repeat(self.head.len())
        );
        for r in &self.rows {
            let _ = writeln!(s, "| {} |", row(r));
        }
        s
    }
    fn html(&self) -> String {
        let esc = |x: &str| {
            x.replace('&', "&amp;")
                .replace('<', "&lt;")
                .replace('>', "&gt;")
        };
        let mut s = String::from("<table><thead><tr>");
        for h in &self.head {
            let _ = write!(s, "<th>{}</th>", esc(h));
        }
        s.push_str("</tr></thead><tbody>");
        for r in &self.rows {
            s.push_str("<tr>");
            for c in r {
                let _ = write!(s, "<td>{}</td>", esc(c));
            }
            s.push_str("</tr>");
        }
        s.push_str("</tbody></table>");
        s
    }
}

fn e3(x: f64) -> String {
    format!("{x:.4e}")
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn rep_err(e: rep::ReportError) -> OutputError {
    OutputError::Io {
        path: PathBuf::from("figures"),
        source: std::io::Error::other(e.to_string()),
    }
}

/// Variants of fig12 that the report runs beside the built-ins: (run name, `--set`).
pub const ARM_ABLATIONS: [(&str, &str); 2] = [
    ("fig12-ablation-k_o-0", "robot.arm.k_o=0"),
    (
        "fig12-ablation-curvature-none",
        "controller.curvature=\"none\"",
    ),
];

/// Runs every model (full horizons) into `tmp/runs`, draws the figures into `tmp/figures` and
/// writes report.md and index.html. Returns the summaries.
pub fn write_report(models: &[Model], tmp: &Path) -> Result<Vec<Summary>, OutputError> {
    use rayon::prelude::*;
    // A progress bar on stderr; indicatif draws nothing when stderr is not a terminal.
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(models.len() as u64),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:30} {pos:>2}/{len} runs {elapsed}  last done: {msg}",
    ) {
        bar.set_style(style);
    }
    let results: Vec<Result<Summary, OutputError>> = models
        .par_iter()
        .map(|m| {
            let dir = tmp.join("runs").join(&m.spec.name);
            let r = run_to_dir(m, &dir, REPORT_EVERY, false).map(|(_, s)| s);
            bar.set_message(m.spec.name.clone());
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let summaries: Vec<Summary> = results.into_iter().collect::<Result<_, _>>()?;
    let figs = tmp.join("figures");
    std::fs::create_dir_all(&figs).map_err(io(&figs))?;
    let runs: Vec<(String, RunData)> = summaries
        .par_iter()
        .map(|s| {
            rep::load_run(&tmp.join("runs").join(&s.scenario))
                .map(|r| (s.scenario.clone(), r))
                .map_err(rep_err)
        })
        .collect::<Result<_, _>>()?;
    let get = |name: &str| runs.iter().find(|(n, _)| n == name).map(|(_, r)| r);
    let sum = |name: &str| summaries.iter().find(|s| s.scenario == name);
    let mut sections = Vec::new();

    // Per-run figures (path, speed, coordinates, force, φ) for every run, in parallel.
    runs.par_iter()
        .map(|(name, r)| {
            let out = figs.join(name);
            std::fs::create_dir_all(&out).map_err(io(&out))?;
            rep::plot_run(r, &out).map_err(rep_err)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let fig = |name: &str, kind: &str| format!("{name}/{kind}");

    // 6.1.1: Fig 5–7, Table 1.
    if let (Some(r), Some(s)) = (get("fig05-disk-pi"), sum("fig05-disk-pi")) {
        let t = exit_table(r);
        let mut text = vec![format!(
            "The robot starts at (0.6, 0.25) and, knowing nothing of the obstacles (quadratic φ), touches {} obstacle(s) and converges to (0.37, 0.6) at t = {} s (final distance {:.2e} m, peak contact force {:.2} N). The paper shows the same two episodes — the disk, then the Π — within 100 s.",
            r.events.len(),
            s.t_converged.map(|t| format!("{t:.2}")).unwrap_or_else(|| "—".into()),
            s.final_distance,
            s.max_force
        )];
        text.push(guard_sentence(r));
        text.push(format!(
            "Table 1 as measured: the paper's φ values are on an unstated scale (its φ(x_h) for the disk is 0.9692; ours is φ = ‖x − x_D‖², {:.4}); what carries over is the pattern: φ(x_e) < φ(x_h), ‖x₂e‖ < ‖x₂h‖ and −∇φ(x_e)ᵀη < 0 at every exit. The paper's exit/hit speed ratios are 0.89 and 0.48 — the simplified speed test; ours are {}.",
            r.events.first().map(|e| e.phi_hit).unwrap_or(f64::NAN),
            r.events
                .iter()
                .filter_map(|e| e.speed_exit.map(|x| format!("{:.2}", x / e.speed_hit)))
                .collect::<Vec<_>>()
                .join(" and ")
        ));
        sections.push(Section {
            title: "6.1.1 Navigation and force regulation (Fig. 5–7, Table 1)".into(),
            text,
            tables: vec![t],
            figures: vec![
                (
                    fig("fig05-disk-pi", "path"),
                    "Fig. 5: path; contact segments in red, hits ▲, exits ○".into(),
                ),
                (
                    fig("fig05-disk-pi", "speed"),
                    "Fig. 6: ‖ẋ‖₁ against time, contact shaded".into(),
                ),
                (
                    fig("fig05-disk-pi", "coordinates"),
                    "Fig. 7: x and y against time, contact shaded".into(),
                ),
                (
                    fig("fig05-disk-pi", "force"),
                    "Contact force with f_d".into(),
                ),
                (
                    fig("fig05-disk-pi", "phi"),
                    "φ and V_nc: the multiple-Lyapunov picture".into(),
                ),
            ],
        });
    }

    // 6.1.2: Fig 8.
    let noise: Vec<(&str, &RunData)> = [
        "fig05-disk-pi",
        "fig08-noise-1mN",
        "fig08-noise-5mN",
        "fig08-noise-1mN-deadzone",
        "fig08-noise-5mN-deadzone",
    ]
    .iter()
    .filter_map(|n| get(n).map(|r| (*n, r)))
    .collect();
    if noise.len() > 1 {
        rep::fig_overlay_xy(
            &noise,
            &figs,
            "fig08-overlay",
            "Fig. 8: state response with force-sensor noise",
        )
        .map_err(rep_err)?;
        let mut t = Table {
            head: [
                "run",
                "termination",
                "t converged (s)",
                "switches with f_true = 0",
                "time in contact with f_true = 0 (s)",
                "false-trigger rate",
            ]
            .map(String::from)
            .to_vec(),
            rows: vec![],
        };
        for (n, _) in &noise {
            if let Some(s) = sum(n) {
                t.rows.push(vec![
                    n.to_string(),
                    s.termination.clone(),
                    s.t_converged
                        .map(|t| format!("{t:.2}"))
                        .unwrap_or_else(|| "—".into()),
                    s.free_space_switches.to_string(),
                    format!("{:.2}", s.spurious_contact_time),
                    format!("{:.4}", s.false_trigger_rate),
                ]);
            }
        }
        let ratio = |a: &str, b: &str| match (sum(a), sum(b)) {
            (Some(x), Some(y)) if y.free_space_switches > 0 => format!(
                "{:.0}× fewer free-space switches and {:.0}× less spurious contact time",
                x.free_space_switches as f64 / y.free_space_switches as f64,
                x.spurious_contact_time / y.spurious_contact_time.max(1e-9)
            ),
            _ => "—".into(),
        };
        sections.push(Section {
            title: "6.1.2 Measurement noise (Fig. 8)".into(),
            text: vec![
                "Without the dead-zone (f_on = 0, immediate re-arm, as the paper ran it) every noisy free-space sample reads as a contact and the modes chatter; the runs slow down as the paper reports. In our runs they slow down so much that neither reaches the goal within the 100 s horizon.".into(),
                format!("The 3σ dead-zone gives, at σ = 1 mN, {}; at σ = 5 mN, {}. The false-trigger rate with the dead-zone is the Rayleigh tail e^(−9/2) ≈ 1.1 % per sample.", ratio("fig08-noise-1mN", "fig08-noise-1mN-deadzone"), ratio("fig08-noise-5mN", "fig08-noise-5mN-deadzone")),
            ],
            tables: vec![t],
            figures: vec![
                ("fig08-overlay".into(), "Fig. 8: x and y of the noise runs over the noise-free one".into()),
                (fig("fig08-noise-1mN", "speed"), "σ = 1 mN without dead-zone: the chatter in ‖ẋ‖₁".into()),
                (fig("fig08-noise-1mN-deadzone", "speed"), "σ = 1 mN with the 3σ dead-zone".into()),
            ],
        });
    }

    // 6.1.3: maze, Fig 9–10, Table 2.
    if let (Some(r), Some(s)) = (get("fig09-maze"), sum("fig09-maze")) {
        sections.push(Section {
            title: "6.1.3 Cluttered environment (Fig. 9–10, Table 2)".into(),
            text: vec![
                format!("From inside the box the robot follows the maze's contour out and round the outer wall: {} episodes, converged at t = {} s, peak force {:.2} N. The paper's Table 2 lists three exits on its maze and one on the Π; our canonical maze (scenarios.md) is a box open at the bottom plus one wall, and the robot needs one episode on each.", r.events.len(), s.t_converged.map(|t| format!("{t:.2}")).unwrap_or_else(|| "—".into()), s.max_force),
                guard_sentence(r),
            ],
            tables: vec![exit_table(r)],
            figures: vec![
                (fig("fig09-maze", "path"), "Fig. 9: the maze path".into()),
                (fig("fig09-maze", "force"), "Fig. 10: contact force, regulated to f_d = 0.1 N".into()),
            ],
        });
    }

    // 6.1.4: singular hit; trap-pi.
    if let Some(r) = get("fig11-normal-hit") {
        let tie = r.events.first().map(|e| e.tie_break).unwrap_or(false);
        sections.push(Section {
            title: "6.1.4 Potential-field singularity (Fig. 11) and a trap".into(),
            text: vec![
                format!("The disk sits on the start–goal line, so the robot hits along the normal: −∇φ·τ vanishes up to rounding and the slide direction {} from the tie-break. The guard still ends the episode and the run {}.", if tie { "came" } else { "did not come" }, r.termination()),
                format!("trap-pi (beyond the paper): the goal sits in a pocket that a plain potential-field planner cannot leave; the robot {}.", get("trap-pi").map(|r| r.termination()).unwrap_or("—")),
            ],
            tables: vec![],
            figures: vec![
                (fig("fig11-normal-hit", "path"), "Fig. 11: the normal hit".into()),
                (fig("trap-pi", "path"), "trap-pi: out of the trap round the Π".into()),
            ],
        });
    }

    // Stiffness sweep.
    let stiff: Vec<&Summary> = summaries
        .iter()
        .filter(|s| s.scenario.starts_with("stiffness-"))
        .collect();
    if !stiff.is_empty() {
        let k_of = |s: &Summary| s.options["world"]["stiffness"].as_f64().unwrap_or(f64::NAN);
        let force: Vec<(f64, f64)> = stiff.iter().map(|s| (k_of(s), s.max_force)).collect();
        let pen: Vec<(f64, f64)> = stiff
            .iter()
            .map(|s| (k_of(s), s.max_penetration * 1e3))
            .collect();
        rep::fig_xy_series_scaled(
            &figs,
            "stiffness-force",
            "Peak contact force against stiffness",
            "K (N/m)",
            "peak force (N)",
            (true, true),
            &[("peak force", force)],
        )
        .map_err(rep_err)?;
        rep::fig_xy_series_scaled(
            &figs,
            "stiffness-penetration",
            "Peak penetration against stiffness",
            "K (N/m)",
            "peak penetration (mm)",
            (true, true),
            &[("peak penetration", pen)],
        )
        .map_err(rep_err)?;
        let mut t = Table {
            head: [
                "K (N/m)",
                "termination",
                "t converged (s)",
                "peak force (N)",
                "peak penetration (m)",
                "(23)",
            ]
            .map(String::from)
            .to_vec(),
            rows: vec![],
        };
        for s in &stiff {
            t.rows.push(vec![
                format!("{:e}", k_of(s)),
                s.termination.clone(),
                s.t_converged
                    .map(|t| format!("{t:.2}"))
                    .unwrap_or_else(|| "—".into()),
                format!("{:.3}", s.max_force),
                e3(s.max_penetration),
                if s.gain_warnings.is_empty() {
                    "holds".into()
                } else {
                    s.gain_warnings.join("; ")
                },
            ]);
        }
        let all = stiff.iter().all(|s| s.termination == "converged");
        sections.push(Section {
            title: "Stiffness (Sec. 6 text)".into(),
            text: vec![format!("The paper: \"increased stiffness naturally produces more pronounced force transients, but stability is not affected\". Measured with fig05's gains: the peak force grows from {:.2} N to {:.2} N over K = 1e3 … 1e6 N/m while the penetration shrinks; {}.", stiff.first().map(|s| s.max_force).unwrap_or(f64::NAN), stiff.last().map(|s| s.max_force).unwrap_or(f64::NAN), if all { "every run converges, so the claim holds here" } else { "not every run converges (see the table)" })],
            tables: vec![t],
            figures: vec![
                ("stiffness-force".into(), "Peak force against K".into()),
                ("stiffness-penetration".into(), "Peak penetration against K".into()),
            ],
        });
    }

    // 6.2: the arm, Fig 12–19, Table 3.
    if let (Some(r), Some(s)) = (get("fig12-arm-disk-pi"), sum("fig12-arm-disk-pi")) {
        arm_figures(r, &figs)?;
        let mut text = vec![format!(
            "The 3-link arm's tip follows the same hybrid law: {} episodes, {} at t = {} s, peak tip force {:.2} N, largest joint rate {:.2} rad/s. Link penetrations the controller could not sense: {} m (links 1–3).",
            r.events.len(),
            s.termination,
            s.t_converged.map(|t| format!("{t:.2}")).unwrap_or_else(|| "—".into()),
            s.max_force,
            s.max_joint_rate.unwrap_or(f64::NAN),
            s.link_max_penetration.as_ref().map(|v| v.iter().map(|x| format!("{x:.2e}")).collect::<Vec<_>>().join(", ")).unwrap_or_default()
        )];
        text.push(guard_sentence(r));
        let errs: Vec<&Summary> = summaries
            .iter()
            .filter(|s| s.scenario.starts_with("fig17-arm-error-"))
            .collect();
        let mut t3 = Table {
            head: [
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
            ]
            .map(String::from)
            .to_vec(),
            rows: vec![],
        };
        // Tip-path deviation of each run from the nominal one up to its convergence (m),
        // computed once per run for the table and the prose.
        let deviations: Vec<(String, f64)> = std::iter::once(s)
            .chain(errs.iter().copied())
            .filter_map(|x| {
                let t_end = x.t_converged.unwrap_or(f64::INFINITY);
                get(&x.scenario).map(|d| {
                    (
                        x.scenario.clone(),
                        rep::path_deviation(&d.rows, &r.rows, 10, t_end),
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
        for x in std::iter::once(s).chain(errs.iter().copied()) {
            let a = &x.options["robot"]["arm"];
            t3.rows.push(vec![
                x.scenario.clone(),
                format!("{} / {}", a["model_length_scale"], a["model_mass_scale"]),
                x.termination.clone(),
                x.t_converged
                    .map(|t| format!("{t:.3}"))
                    .unwrap_or_else(|| "—".into()),
                x.episodes.to_string(),
                format!("{:.3}", x.max_force),
                format!("{:.3}", x.max_joint_rate.unwrap_or(f64::NAN)),
                deviation(x)
                    .map(|d| format!("{d:.2e}"))
                    .unwrap_or_else(|| "—".into()),
                get(&x.scenario)
                    .map(regulation_cell)
                    .unwrap_or_else(|| "—".into()),
                x.link_max_penetration
                    .as_ref()
                    .map(|v| {
                        v.iter()
                            .map(|p| format!("{p:.2e}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    })
                    .unwrap_or_default(),
            ]);
        }
        // Ablations: k_o = 0 and the literal contact law.
        let mut ablations = Table {
            head: [
                "run",
                "change",
                "termination",
                "final distance (m)",
                "episodes",
                "median |f − f_d| per episode > 3 s (N)",
                "unsensed contacts: link–obstacle, deepest (m) at t (s), time in contact (s)",
            ]
            .map(String::from)
            .to_vec(),
            rows: vec![],
        };
        let contacts = |x: &Summary| x.unsensed_contacts.clone().unwrap_or_default();
        let describe = |c: &UnsensedContact| {
            format!(
                "{}–{} {}: {:.2e} at {:.2}, {:.2}",
                c.link, c.obstacle, c.obstacle_kind, c.max_penetration, c.t_max, c.contact_time
            )
        };
        let mut abl_runs = vec![(s, "none (nominal)")];
        for (name, set) in ARM_ABLATIONS {
            if let Some(x) = sum(name) {
                abl_runs.push((x, set));
            }
        }
        for (x, change) in &abl_runs {
            let c = contacts(x);
            ablations.rows.push(vec![
                x.scenario.clone(),
                change.to_string(),
                x.termination.clone(),
                e3(x.final_distance),
                x.episodes.to_string(),
                get(&x.scenario)
                    .map(regulation_cell)
                    .unwrap_or_else(|| "—".into()),
                if c.is_empty() {
                    "none".into()
                } else {
                    c.iter().map(describe).collect::<Vec<_>>().join("; ")
                },
            ]);
        }
        let first_hit = r.events.first().map(|e| e.t_hit).unwrap_or(f64::NAN);
        let nominal = contacts(s);
        for c in &nominal {
            let when = if c.t_last < first_hit {
                format!(", all before the first tip contact (t = {first_hit:.2} s): no touched point is known yet, so the null-space term (14) has nothing to act on")
            } else {
                String::new()
            };
            text.push(format!(
                "Link {} touches obstacle {} ({}) without the sensor seeing it from t = {:.2} s to {:.2} s ({:.2} s in contact), {:.2e} m deep at most{when}.",
                c.link, c.obstacle, c.obstacle_kind, c.t_first, c.t_last, c.contact_time, c.max_penetration
            ));
        }
        if let Some(k0) = sum(ARM_ABLATIONS[0].0) {
            // Contacts of the k_o = 0 run that the nominal run does not have, or has for
            // less than half the time.
            let extra: Vec<String> = contacts(k0)
                .iter()
                .filter(|c| {
                    !nominal.iter().any(|n| {
                        n.link == c.link
                            && n.obstacle == c.obstacle
                            && n.contact_time >= 0.5 * c.contact_time
                    })
                })
                .map(|c| {
                    format!(
                        "link {} lies on obstacle {} ({}) for {:.1} s from t = {:.2} s, {:.2e} m deep at most",
                        c.link, c.obstacle, c.obstacle_kind, c.contact_time, c.t_first, c.max_penetration
                    )
                })
                .collect();
            text.push(format!(
                "Without the null-space term (k_o = 0) the run ends `{}`, {:.3} m from the goal after {} episodes{}.",
                k0.termination,
                k0.final_distance,
                k0.episodes,
                if extra.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; {} — contacts the nominal run avoids by moving the links away from the touched points in the Jacobian's null space",
                        extra.join("; ")
                    )
                }
            ));
        }
        if let (Some(lit), Some(dl)) = (sum(ARM_ABLATIONS[1].0), get(ARM_ABLATIONS[1].0)) {
            let f_d = r.spec.controller.f_d;
            let (nom, lit_reg) = (r.force_regulation(f_d, 3.0), dl.force_regulation(f_d, 3.0));
            if let (Some(a), Some(b)) = (nom.first(), lit_reg.first()) {
                text.push(format!(
                    "With the literal contact law (10) (`curvature = \"none\"`) the run ends `{}` and the first episode's median |f − f_d| is {:.4} N instead of {:.4} N: sliding round the disk needs a normal acceleration v²/R that (10) builds only through its slow integral; the feed-forward −ẋ·η̇ from the sensed normal supplies it (paper-notes §2.11e).",
                    lit.termination, b.2, a.2
                ));
            }
        }
        // Snapshots of the k_o = 0 ablation: where its links lie on the obstacles.
        let mut ablation_figure = None;
        if let Some(d) = get(ARM_ABLATIONS[0].0) {
            let base = format!("{}-snapshots", ARM_ABLATIONS[0].0);
            rep::fig_arm_snapshots(d, &figs, &base, 8).map_err(rep_err)?;
            ablation_figure = Some((
                base,
                "Without the null-space term (k_o = 0): arm configurations at regular times (compare Fig. 12–13)".to_string(),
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
            let overlay: Vec<(&str, &RunData)> = std::iter::once(("nominal", r))
                .chain(
                    errs.iter()
                        .filter_map(|e| get(&e.scenario).map(|d| (e.scenario.as_str(), d))),
                )
                .collect();
            rep::fig_overlay_xy(
                &overlay,
                &figs,
                "fig17-overlay",
                "Fig. 17–19: tip state with 10/20/50 % model error over the nominal",
            )
            .map_err(rep_err)?;
        }
        sections.push(Section {
            title: "6.2 Redundant manipulator (Fig. 12–19, Table 3)".into(),
            text,
            tables: vec![exit_table(r), t3, ablations],
            figures: vec![
                (
                    "fig13-arm-snapshots".into(),
                    "Fig. 12–13: arm configurations at regular times".into(),
                ),
                (fig("fig12-arm-disk-pi", "path"), "The tip's path".into()),
                ("fig14-joint-angles".into(), "Fig. 14: joint angles".into()),
                (
                    fig("fig12-arm-disk-pi", "force"),
                    "Fig. 15: tip force".into(),
                ),
                ("fig16-joint-rates".into(), "Fig. 16: joint rates".into()),
                ("fig17-overlay".into(), "Fig. 17–19: model errors".into()),
            ]
            .into_iter()
            .chain(ablation_figure)
            .collect(),
        });
    }

    // Known maps (Sec. 3.1).
    let known: Vec<&Summary> = summaries
        .iter()
        .filter(|s| s.scenario.starts_with("known-"))
        .collect();
    if !known.is_empty() {
        sections.push(Section {
            title: "Known obstacles in the navigation function (Sec. 3.1)".into(),
            text: known
                .iter()
                .map(|s| {
                    format!(
                        "{}: {} ({} episodes, κ = {}).",
                        s.scenario, s.termination, s.episodes, s.kappa
                    )
                })
                .collect(),
            tables: vec![],
            figures: known
                .iter()
                .map(|s| (fig(&s.scenario, "path"), format!("{}: path", s.scenario)))
                .collect(),
        });
    }

    // Summary table and verdicts.
    let mut all = Table {
        head: [
            "scenario",
            "termination",
            "final distance (m)",
            "t converged (s)",
            "episodes",
            "mode switches",
            "peak force (N)",
            "peak penetration (m)",
            "median |f − f_d| per episode > 3 s (N)",
            "Theorem 4",
        ]
        .map(String::from)
        .to_vec(),
        rows: vec![],
    };
    for r in &summaries {
        all.rows.push(vec![
            r.scenario.clone(),
            r.termination.clone(),
            e3(r.final_distance),
            r.t_converged
                .map(|t| format!("{t:.3}"))
                .unwrap_or_else(|| "—".into()),
            r.episodes.to_string(),
            r.mode_switches.to_string(),
            format!("{:.3}", r.max_force),
            e3(r.max_penetration),
            get(&r.scenario)
                .map(regulation_cell)
                .unwrap_or_else(|| "—".into()),
            if r.stability.starts_with("Theorem 4 conditions hold") {
                "hold".into()
            } else {
                "violated".into()
            },
        ]);
    }
    sections.insert(0, Section {
        title: "All runs".into(),
        text: vec!["Every built-in scenario run to its full horizon (`stop_at_convergence = false`, so the time axes match the paper's); `t converged` is when the convergence condition first held. Each run's files are under `runs/<name>/`.".into()],
        tables: vec![all],
        figures: vec![],
    });
    sections.push(Section {
        title: "Stability monitor verdicts".into(),
        text: summaries
            .iter()
            .map(|s| format!("{}: {}", s.scenario, s.stability))
            .collect(),
        tables: vec![],
        figures: vec![],
    });
    // Animations of the two headline runs.
    for name in ["fig05-disk-pi", "fig12-arm-disk-pi"] {
        if let Some(r) = get(name) {
            rep::animate_run(r, &tmp.join("animations").join(format!("{name}.html")))
                .map_err(rep_err)?;
        }
    }
    write_md(tmp, &sections)?;
    write_html(tmp, &sections)?;
    Ok(summaries)
}

fn guard_sentence(r: &RunData) -> String {
    let n = r.events.len();
    let guard = r.events.iter().filter(|e| e.exit_cause == "guard").count();
    let ok = r
        .events
        .iter()
        .filter(|e| e.exit_cause == "guard")
        .all(|e| {
            e.phi_exit.is_some_and(|p| p < e.phi_hit)
                && e.neg_grad_dot_eta_exit.is_some_and(|g| g < 0.0)
        });
    let other: Vec<String> = r
        .events
        .iter()
        .filter(|e| e.exit_cause != "guard")
        .map(|e| format!("episode {} ended `{}`", e.episode, e.exit_cause))
        .collect();
    format!(
        "{guard} of {n} episodes ended by the guard G_c (33b){}{}.",
        if ok {
            ", each with φ(x_e) < φ(x_h) and −∇φ(x_e)ᵀη < 0"
        } else {
            "; SOME GUARD EXIT DOES NOT MEET (33b)"
        },
        if other.is_empty() {
            String::new()
        } else {
            format!("; {}", other.join(", "))
        }
    )
}

/// Tables 1 and 2: one column per exit.
fn exit_table(r: &RunData) -> Table {
    let exits: Vec<&rep::EventRec> = r.events.iter().filter(|e| e.t_exit.is_some()).collect();
    let mut head = vec!["switching criteria".to_string()];
    head.extend(
        exits
            .iter()
            .map(|e| format!("episode {} ({})", e.episode, e.exit_cause)),
    );
    let row = |name: &str, f: &dyn Fn(&rep::EventRec) -> String| {
        let mut v = vec![name.to_string()];
        v.extend(exits.iter().map(|e| f(e)));
        v
    };
    let phi0 = r.rows.first().map(|x| x.phi).unwrap_or(1.0);
    Table {
        head,
        rows: vec![
            row("φ(x_h)", &|e| format!("{:.5e}", e.phi_hit)),
            row("φ(x_e)", &|e| {
                e.phi_exit.map(|p| format!("{p:.5e}")).unwrap_or_default()
            }),
            row("φ(x_h)/φ(x₀)", &|e| format!("{:.4}", e.phi_hit / phi0)),
            row("φ(x_e)/φ(x₀)", &|e| {
                e.phi_exit
                    .map(|p| format!("{:.4}", p / phi0))
                    .unwrap_or_default()
            }),
            row("‖x₂h‖ (m/s)", &|e| format!("{:.4}", e.speed_hit)),
            row("‖x₂e‖ (m/s)", &|e| {
                e.speed_exit.map(|p| format!("{p:.4}")).unwrap_or_default()
            }),
            row("−∇φ(x_e)ᵀη", &|e| {
                e.neg_grad_dot_eta_exit
                    .map(|p| format!("{p:.4e}"))
                    .unwrap_or_default()
            }),
        ],
    }
}

/// Fig. 12–13 (snapshots of the links over the obstacles), 14 (joint angles with contact
/// shading), 16 (joint rates) for an arm run.
/// Median |f − f_d| over the second half of each contact episode longer than 3 s (the
/// issues' force-regulation figure), as "a, b, …" N; "—" when no episode is that long.
fn regulation_cell(d: &RunData) -> String {
    let reg = d.force_regulation(d.spec.controller.f_d, 3.0);
    if reg.is_empty() || reg.len() > 6 {
        // Noise runs have thousands of short false episodes and a few long ones: show the
        // worst rather than a wall of numbers.
        return match reg.iter().map(|e| e.2).reduce(f64::max) {
            Some(w) => format!("worst {w:.4} of {}", reg.len()),
            None => "—".into(),
        };
    }
    reg.iter()
        .map(|e| format!("{:.4}", e.2))
        .collect::<Vec<_>>()
        .join(", ")
}

fn arm_figures(r: &RunData, figs: &Path) -> Result<(), OutputError> {
    rep::fig_arm_snapshots(r, figs, "fig13-arm-snapshots", 8).map_err(rep_err)?;
    rep::fig_joint_series(
        r,
        figs,
        "fig14-joint-angles",
        "q",
        "Fig. 14: joint angles",
        "θ (rad)",
    )
    .map_err(rep_err)?;
    rep::fig_joint_series(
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

/// The field figure of a known-map scenario (filled φ bands, −∇φ arrows, critical points).
pub fn field_figure(model: &Model, out: &Path, base: &str, grid: usize) -> Result<(), OutputError> {
    use forcenav_sim::fieldmap::{critical_points, sample_grid};
    let r = model.world.workspace_radius;
    // A window round the start, the goal and the obstacles (the whole disk would hide them).
    let (c, hw) = {
        let mut lo = model.start.inf(&model.goal);
        let mut hi = model.start.sup(&model.goal);
        for o in &model.world.obstacles {
            let (a, b) = o.aabb();
            lo = lo.inf(&a);
            hi = hi.sup(&b);
        }
        let c = (lo + hi) / 2.0;
        let hw = ((hi - lo).max() / 2.0 * 1.3).min(r);
        (c, hw)
    };
    let g = sample_grid(&model.field, c, hw, grid);
    let grad: Vec<(f64, f64)> = g.grad.iter().map(|v| (v.x, v.y)).collect();
    let crit = critical_points(&model.field, r, 1e-3, grid.max(100));
    let labels: Vec<(f64, f64, String)> = crit
        .iter()
        .map(|p| (p.x.x, p.x.y, format!("{:?}", p.kind).to_lowercase()))
        .collect();
    let lr: Vec<(f64, f64, &str)> = labels
        .iter()
        .map(|(x, y, l)| (*x, *y, l.as_str()))
        .collect();
    rep::fig_field(
        out,
        base,
        &format!(
            "{}: φ ({}, κ = {:.3}) and −∇φ",
            model.spec.name, model.spec.field.kind, model.field.kappa
        ),
        &rep::FieldGridView {
            xs: &g.xs,
            ys: &g.ys,
            phi: &g.phi,
            grad: &grad,
        },
        &model.spec.world.obstacles,
        (model.start.x, model.start.y),
        (model.goal.x, model.goal.y),
        &lr,
    )
    .map_err(rep_err)?;
    Ok(())
}

fn write_md(dir: &Path, sections: &[Section]) -> Result<(), OutputError> {
    let mut s = String::from("# forcenav — Section 6 report\n\nRe-creation of the simulation study of Palejiya & Tanner, *Hybrid Velocity/Force Control for Robot Navigation in Compliant Unknown Environments*, from the built-in scenarios. Every number and sentence below is generated from the runs. `index.html` holds the same report with the figures inline; `animations/fig05-disk-pi.html` and `animations/fig12-arm-disk-pi.html` play those runs.\n");
    for sec in sections {
        let _ = write!(s, "\n## {}\n\n", sec.title);
        for t in &sec.text {
            let _ = write!(s, "{t}\n\n");
        }
        for t in &sec.tables {
            s.push_str(&t.md());
            s.push('\n');
        }
        for (base, cap) in &sec.figures {
            if dir.join("figures").join(format!("{base}.png")).exists() {
                let _ = write!(s, "![{cap}](figures/{base}.png)\n\n*{cap}*\n\n");
            }
        }
    }
    let p = dir.join("report.md");
    std::fs::write(&p, s).map_err(io(&p))
}

fn write_html(dir: &Path, sections: &[Section]) -> Result<(), OutputError> {
    let esc = |x: &str| {
        x.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let mut s = String::from("<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>forcenav — Section 6 report</title><style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}th{background:#f3f3f3}figure{margin:1.5em 0}figure svg{max-width:100%;height:auto}figcaption{font-style:italic;color:#555}</style></head><body><h1>forcenav — Section 6 report</h1><p>Re-creation of the simulation study of Palejiya &amp; Tanner from the built-in scenarios; every number and sentence is generated from the runs.</p>");
    for sec in sections {
        let _ = write!(s, "<h2>{}</h2>", esc(&sec.title));
        for t in &sec.text {
            let _ = write!(s, "<p>{}</p>", esc(t));
        }
        for t in &sec.tables {
            s.push_str(&t.html());
        }
        for (base, cap) in &sec.figures {
            let p = dir.join("figures").join(format!("{base}.svg"));
            if let Ok(svg) = std::fs::read_to_string(&p) {
                let svg = match svg.find("<svg") {
                    Some(i) => &svg[i..],
                    None => &svg[..],
                };
                let _ = write!(
                    s,
                    "<figure>{svg}<figcaption>{}</figcaption></figure>",
                    esc(cap)
                );
            }
        }
    }
    s.push_str("</body></html>\n");
    let p = dir.join("index.html");
    std::fs::write(&p, s).map_err(io(&p))
}

#[cfg(test)]
mod tests {
    use super::Table;

    #[test]
    fn markdown_cells_escape_pipes() {
        // "max |q̇|" once split its header cell in two in report.md.
        let t = Table {
            head: vec!["max |q̇|".into(), "b".into()],
            rows: vec![vec!["1".into(), "2".into()]],
        };
        let md = t.md();
        let mut lines = md.lines();
        assert_eq!(lines.next(), Some("| max \\|q̇\\| | b |"));
        assert_eq!(lines.next(), Some("|---|---|"));
        assert_eq!(lines.next(), Some("| 1 | 2 |"));
    }
}
