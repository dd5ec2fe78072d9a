//! `forcenav run`: one scenario into a run directory, its summary printed, and a hint at
//! the likely cause when the run diverged.
//!
//! What it is not: the run itself (`forcenav_sim::output::run_to_dir`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use forcenav_sim::analysis::check::sampled_data_warnings;
use forcenav_sim::output::run_summary_to_dir;
use forcenav_sim::record::Summary;
use forcenav_sim::{Model, Termination};

use crate::diag::Failure;
use crate::load::load_model;

/// `forcenav run`: exit 0 when the run converged, 1 when it ended otherwise.
pub(crate) fn run(
    name: &str,
    out: Option<PathBuf>,
    set: &[String],
    every: u64,
    force: bool,
) -> Result<ExitCode, Failure> {
    let (_, _, model) = load_model(name, set)?;
    if every == 0 {
        return Err(Failure::usage("--every must be at least 1"));
    }
    let dir = out.unwrap_or_else(|| PathBuf::from("runs").join(&model.spec.name));
    // Said before the run starts: a loop unstable as sampled will not end well.
    for w in sampled_data_warnings(&model) {
        eprintln!("warning: {w}");
    }
    let summary = run_summary_to_dir(&model, &dir, every, force).map_err(Failure::output)?;
    print_summary(&summary, &model, &dir);
    Ok(if summary.termination == Termination::Converged {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn print_summary(s: &Summary, model: &Model, dir: &Path) {
    say_fmt!(
        "{}: {} — {} | final distance {:.3e} m | {} episodes, {} switches | peak force {:.3} N, penetration {:.3e} m | {} steps in {:.2} s",
        s.scenario,
        s.termination,
        s.termination_detail,
        s.final_distance,
        s.episodes,
        s.mode_switches,
        s.max_force,
        s.max_penetration,
        s.steps,
        s.wall_time_s
    );
    say_fmt!("{}", s.stability);
    if s.termination == Termination::Diverged {
        if let Some(hint) = divergence_hint(model, s.max_penetration) {
            eprintln!("hint: {hint}");
        }
    }
    for w in &s.gain_warnings {
        eprintln!("warning: {w}");
    }
    say_fmt!("wrote {}", dir.display());
}

/// The penetration (m) the damping hint assumes when the run logged a smaller one.
const PENETRATION_FLOOR: f64 = 1e-3;

/// RK4's stability interval on the negative real axis: h·λ ≳ −2.78.
const RK4_REAL_STABILITY: f64 = 2.78;

/// Plant steps per spring period below which RK4 resolves the contact poorly.
const RK4_STEPS_PER_PERIOD: f64 = 20.0;

/// The usual causes of a divergence: a plant step too coarse for the contact stiffness, or
/// for the Hunt–Crossley damping (`world.damping`, whose term K c δ δ̇ acts like a viscous
/// coefficient K c δ, stiff when c is large), given the run's peak penetration `delta`.
///
/// The plant step is the compiled model's h = 1/(control rate × substeps): its substeps are
/// `sim.plant_rate / sim.control_rate` when the scenario gives the plant rate, which is then
/// the key to raise.
fn divergence_hint(model: &Model, delta: f64) -> Option<String> {
    let rate = model.rate;
    let substeps = model.substeps;
    let sub = f64::from(substeps);
    let k = model.world.stiffness;
    let c = model.world.damping;
    let m = model.mass;
    let step_key = if model.spec.sim.plant_rate.is_some() {
        "sim.plant_rate"
    } else {
        "sim.plant_substeps"
    };
    let h = 1.0 / (rate * sub);
    let period = 2.0 * std::f64::consts::PI * (m / k).sqrt();
    // RK4's stability interval on the negative real axis is ≈ 2.78/h; the damping's rate at
    // the deepest penetration seen (or 1 mm if none was logged) is K c δ/m.
    let damping_rate = k * c * delta.max(PENETRATION_FLOOR) / m;
    Some(if c > 0.0 && h * damping_rate > RK4_REAL_STABILITY {
        format!(
            "world.damping c = {c:e} s/m makes the contact a stiff damper: K c δ/m = {damping_rate:.3e} 1/s at δ = {:.3e} m needs a plant step h ≲ 2.78 m/(K c δ) = {:.3e} s, and h = {h:.3e} s (plant substeps per control period: {substeps}); lower world.damping (Hunt–Crossley c is typically 0.1–10 s/m) or raise {step_key}",
            delta.max(PENETRATION_FLOOR),
            RK4_REAL_STABILITY / damping_rate
        )
    } else if h > period / RK4_STEPS_PER_PERIOD {
        format!(
            "the plant step h = {h:.3e} s (plant substeps per control period: {substeps}) is coarse for the contact: the spring period 2π√(m/K) = {period:.3e} s spans only {:.1} steps (RK4 needs ≳ 20); raise {step_key}",
            period / h
        )
    } else {
        format!(
            "the plant step h = {h:.3e} s (plant substeps per control period: {substeps}) resolves the contact period {period:.3e} s ({:.0} steps); look at the gains: `forcenav check` tests (23)",
            period / h
        )
    })
}
