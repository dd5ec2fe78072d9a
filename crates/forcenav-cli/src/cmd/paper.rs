//! `forcenav paper`: every planar built-in scenario to its full horizon, the fig12 ablations,
//! the scenarios in space of [`SPACE_SCENARIOS`], and the gain-map sweep
//! (`examples/sweeps/gain-map.toml`, stamped with this build), written atomically as the
//! Section 6 report (the runs in space in its section "In three dimensions").
//!
//! What it is not: the report (`forcenav_report::paper::write_report` runs the models,
//! draws the figures and writes the prose).

use std::path::Path;
use std::process::ExitCode;

use forcenav_report::paper::{write_report, ARM_ABLATIONS};
use forcenav_sim::scenario;
use forcenav_sim::scenario::source::Source;
use forcenav_sim::Model;

use crate::diag::{scenario_failure, Failure};
use crate::load::load_model;

/// Scenarios in space (`scenarios/space/`) that the report runs beside the planar built-ins:
/// (name, TOML source), embedded in the binary (fig05-3d, also a built-in of
/// `scenario::BUILTIN_3D`, which the report's planar loop does not run).
pub(crate) const SPACE_SCENARIOS: &[(&str, &str)] = &[(
    "fig05-3d",
    include_str!("../../../../scenarios/space/fig05-3d.toml"),
)];

/// The models of [`SPACE_SCENARIOS`], with the overrides `set`.
fn space_models(set: &[String]) -> Result<Vec<Model>, Failure> {
    SPACE_SCENARIOS
        .iter()
        .map(|(name, text)| {
            let src = Source {
                file: format!("<embedded scenarios/space/{name}.toml>"),
                text: text.to_string(),
                dir: None,
            };
            src.load(set)
                .map(|(_, m)| m)
                .map_err(|e| scenario_failure(&src, e))
        })
        .collect()
}

/// `forcenav paper`: the report in `out` (replaced when forcenav wrote it, or with `force`).
pub(crate) fn paper(out: &Path, force: bool) -> Result<ExitCode, Failure> {
    let full = "sim.stop_at_convergence=false".to_string();
    let mut models: Vec<Model> = scenario::BUILTIN
        .iter()
        .map(|(name, _)| load_model(name, std::slice::from_ref(&full)).map(|(_, _, m)| m))
        .collect::<Result<_, _>>()?;
    // Ablations of fig12 for Sec. 6.2: without the null-space term (14), and with the literal
    // contact law (no curvature feed-forward, paper-notes §2.11e).
    for (name, set) in ARM_ABLATIONS {
        let (_, _, mut m) = load_model("fig12-arm-disk-pi", &[full.clone(), set.to_string()])?;
        m.spec.name = name.to_string();
        models.push(m);
    }
    models.extend(space_models(std::slice::from_ref(&full))?);
    let t0 = std::time::Instant::now();
    let build = crate::cmd::sweep::build();
    let written = forcenav_sim::output::write_dir_atomically(out, force, |tmp| {
        write_report(&models, &build, tmp)
    })
    .map_err(Failure::output)?;
    for s in &written.summaries {
        say_fmt!(
            "{:<26} {:<14} final {:.2e} m, {}, peak {:.3} N",
            s.scenario,
            s.termination.as_str(),
            s.final_distance,
            forcenav_report::paper::counted(s.episodes, "episode"),
            s.max_force
        );
    }
    say_fmt!(
        "gain map: {} in {:.1} s ({})",
        forcenav_report::paper::counted(written.gain_map_runs as usize, "run"),
        written.gain_map_wall_s,
        out.join("sweeps/gain-map").display()
    );
    say_fmt!(
        "bench-nav: {} in {:.1} s ({})",
        forcenav_report::paper::counted(written.bench_nav_runs as usize, "run"),
        written.bench_nav_wall_s,
        out.join("bench-nav").display()
    );
    say_fmt!(
        "presets: {} under the default in {:.1} s ({})",
        forcenav_report::paper::counted(written.presets_runs as usize, "run"),
        written.presets_wall_s,
        out.join("presets/default").display()
    );
    say_fmt!(
        "wrote {} and {} in {:.1} s",
        out.join("report.md").display(),
        out.join("index.html").display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}
