//! `forcenav check`: a scenario's gains against (23), the spectra of A (17) and P (21), the
//! strict speed bound, the normal force loop's poles, surface following and the predicted
//! impact peak, as text or JSON.
//!
//! What it is not: the checks themselves (`forcenav_sim::analysis::check`).

use std::process::ExitCode;

use forcenav_sim::analysis::check::CheckReport;
use forcenav_sim::analysis::impact::{ImpactPeak, ImpactReport};
use forcenav_sim::Model;

use crate::diag::Failure;
use crate::load::load_model;

/// An eigenvalue or pole whose imaginary part is at most this is printed as real.
const REAL_TOLERANCE: f64 = 1e-12;
/// Milliseconds per second (the impact's detection delay is printed in ms).
const MS_PER_S: f64 = 1e3;

/// `forcenav check`: exit 0 when every condition holds, 1 otherwise.
pub(crate) fn check(
    name: &str,
    set: &[String],
    speed: f64,
    radius: Option<f64>,
    json: bool,
) -> Result<ExitCode, Failure> {
    if !(speed.is_finite() && speed > 0.0) || radius.is_some_and(|r| !(r.is_finite() && r > 0.0)) {
        return Err(Failure::usage(
            "--speed and --radius must be positive numbers",
        ));
    }
    let (_, _, model) = load_model(name, set)?;
    let r = forcenav_sim::analysis::check::check(&model, speed, radius);
    if json {
        say_fmt!(
            "{}",
            serde_json::to_string_pretty(&r).expect("report serialises")
        );
    } else {
        print_text(&model, &r);
    }
    Ok(if r.ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The mark of a condition's line: `ok` or `FAIL`.
fn mark(b: bool) -> &'static str {
    if b {
        "ok  "
    } else {
        "FAIL"
    }
}

/// Complex numbers (re, im) to 4 decimals, comma-separated, the real ones without `i`.
fn complex_list(v: &[(f64, f64)]) -> String {
    v.iter()
        .map(|(re, im)| {
            if im.abs() > REAL_TOLERANCE {
                format!(
                    "{re:.4} {} {:.4}i",
                    if *im < 0.0 { "-" } else { "+" },
                    im.abs()
                )
            } else {
                format!("{re:.4}")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The text report of `forcenav check` on `model`: one line per condition, the information
/// lines, the warnings and the headline.
fn print_text(model: &Model, r: &CheckReport) {
    say_fmt!("{} (K = {} N/m)", model.spec.name, model.world.stiffness);
    for c in &r.inequalities_23 {
        say_fmt!("  {} {}", mark(c.holds), c.what);
    }
    say_fmt!(
        "  {} eigenvalues of A (17): {}",
        mark(r.a_hurwitz),
        complex_list(&r.eigenvalues_a)
    );
    say_fmt!(
        "  {} P (21) positive definite: eigenvalues {}",
        mark(r.p_positive_definite),
        r.eigenvalues_p
            .iter()
            .map(|l| format!("{l:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for c in &r.sampled_loops {
        say_fmt!("  {} {}", mark(c.holds), c.what);
    }
    say_fmt!(
        "  info strict speed bound (paper-notes 6): ‖ẋ_e‖/‖ẋ_h‖ < {:.4e}",
        r.strict_speed_bound
    );
    say_fmt!(
        "  info normal force loop s³ + K_D s² + K_F K s + K_I K: poles {} (min damping ratio {:.3})",
        complex_list(&r.normal_poles),
        r.normal_min_damping
    );
    say_fmt!(
        "  info surface following at v_d = {:.4} m/s on ρ = {} m: needs v_d²/ρ = {:.3e} m/s², K_F f_d = {:.3e} m/s²; literal re-approach speed K_F f_d/K_D = {:.3e} m/s",
        r.v_d, r.curvature_radius, r.centripetal_need, r.push_available, r.reapproach_speed
    );
    if let Some(im) = &r.impact {
        print_impact(im);
    }
    for w in &r.warnings {
        say_fmt!("  warn {w}");
    }
    say_fmt!("{}", headline(r));
}

/// A predicted impact peak: force (over the touch phases), penetration, detection delay.
fn peak_line(p: &ImpactPeak) -> String {
    format!(
        "peak {:.3} N (over touch phases {:.3}–{:.3} N), penetration {:.3e} m, detected {:.1} ms after the touch",
        p.peak_force,
        p.peak_force_min,
        p.peak_force,
        p.peak_penetration,
        p.detection_delay * MS_PER_S
    )
}

/// The information lines of the impact prediction: at the first hit of the free motion,
/// at the path's worst approach speed, and the free motion's terminal speed bound.
fn print_impact(im: &ImpactReport) {
    let vmax = if im.v_max > 0.0 {
        format!("field.v_max = {} m/s", im.v_max)
    } else {
        "no free-motion speed limit".to_string()
    };
    match (&im.approach, &im.at_hit) {
        (Some(a), Some(p)) => say_fmt!(
            "  info impact at the first hit of the free motion ({:.4}, {:.4}), approach {:.4} m/s, {:.4} m/s into the surface ({vmax}): {}; limit {} N ({})",
            a.hit.0,
            a.hit.1,
            (a.velocity.0.hypot(a.velocity.1)),
            a.normal_speed,
            peak_line(p),
            im.limit,
            im.limit_source
        ),
        _ => say_fmt!(
            "  info impact: the free motion's gradient path meets no obstacle ({vmax})"
        ),
    }
    say_fmt!(
        "  info impact at the worst approach speed of the path, {:.4} m/s at normal incidence: {}",
        im.worst_speed,
        peak_line(&im.worst)
    );
    say_fmt!(
        "  info free-motion terminal speed ‖∇φ̃‖/K_D on the known map (where φ ≤ φ(start)): at most {:.4} m/s",
        im.speed_bound
    );
}

/// The last line of `forcenav check`: what holds or fails, counted, and the warnings named as
/// warnings (they do not fail the check) so the line is true of everything printed above.
fn headline(r: &CheckReport) -> String {
    let failed: Vec<&str> = r
        .inequalities_23
        .iter()
        .chain(&r.sampled_loops)
        .filter(|c| !c.holds)
        .map(|c| c.what.split(':').next().unwrap_or(&c.what))
        .chain((!r.a_hurwitz).then_some("A (17) Hurwitz"))
        .chain((!r.p_positive_definite).then_some("P (21) positive definite"))
        .collect();
    let n = r.warnings.len();
    let warned = match n {
        0 => String::new(),
        1 => "; 1 warning above (it does not fail the check)".to_string(),
        n => format!("; {n} warnings above (they do not fail the check)"),
    };
    if failed.is_empty() {
        format!("every condition holds: (23), A (17) Hurwitz, P (21) positive definite, the sampled loops{warned}")
    } else {
        format!(
            "{} condition(s) FAIL: {}{warned}",
            failed.len(),
            failed.join("; ")
        )
    }
}
