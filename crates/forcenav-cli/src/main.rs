//! `forcenav`: run touch-based navigation scenarios and write the paper's Section 6 report.
//!
//! Exit codes: 0 success (a run that converged, a written report); 1 completed but not
//! successful (a run whose termination is not `converged`); 2 invalid input or usage;
//! 3 I/O or internal error.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod paper;

use clap::{Parser, Subcommand};
use forcenav_sim::output::{run_to_dir, OutputError, Summary};
use forcenav_sim::scenario::{self, apply_overrides, field_span, gain_warnings, ScenarioError};
use forcenav_sim::{Model, Spec};
use miette::{Diagnostic, NamedSource, SourceSpan};

/// `println!` that ignores a closed stdout (see [`say`]).
macro_rules! say_fmt {
    ($($arg:tt)*) => {
        say(&format!($($arg)*))
    };
}

#[derive(Parser)]
#[command(
    name = "forcenav",
    version,
    about = "Touch-based robot navigation: the hybrid velocity/force control of Palejiya & Tanner",
    after_help = "Exit codes: 0 success, 1 completed but not successful, 2 invalid input or usage, 3 I/O or internal error."
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// List the built-in scenarios.
    List,
    /// Check scenario files without running them (exit 2 on the first invalid one).
    Validate {
        /// Scenario files (or built-in names).
        #[arg(required = true)]
        scenarios: Vec<String>,
        /// Treat warnings (gains that break (23)) as errors.
        #[arg(long)]
        strict: bool,
    },
    /// Print the fully resolved scenario as TOML (every default written out).
    Show {
        /// Built-in name or path to a .toml file.
        scenario: String,
        /// Override a field: --set controller.k_d_contact=40 (TOML value; bare words are strings).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Run one scenario and write trajectory.csv, events.csv and summary.json.
    Run {
        /// Built-in name or path to a .toml file.
        scenario: String,
        /// Output directory (default `runs/<name>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a field: --set controller.k_d_contact=40.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Keep every N-th row of trajectory.csv (switch rows are always kept).
        #[arg(long, default_value_t = 1)]
        every: u64,
        /// Replace an existing output directory even if forcenav did not write it.
        #[arg(long)]
        force: bool,
    },
    /// Check a scenario's gains: (23), the spectra of A (17) and P (21), the strict speed
    /// bound, the normal force loop's poles and surface following.
    Check {
        /// Built-in name or path to a .toml file.
        scenario: String,
        /// Override a field: --set controller.k_f=0.1.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Impact speed to size v_d for the surface-following check (m/s).
        #[arg(long, default_value_t = 0.05)]
        speed: f64,
        /// Curvature radius for the surface-following check (m); default: the world's smallest.
        #[arg(long)]
        radius: Option<f64>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print the arm's dynamics at one state as JSON: M, C q̇, G, τ = ID(q̈), FD(τ = 0), tip,
    /// J, J̇q̇ — for checking against other libraries.
    Dynamics {
        /// A planar revolute chain in URDF.
        #[arg(long, conflicts_with = "arm")]
        urdf: Option<PathBuf>,
        /// A built-in arm (`paper-3r`).
        #[arg(long)]
        arm: Option<String>,
        /// Joint angles, comma-separated (rad).
        #[arg(long, allow_hyphen_values = true)]
        q: String,
        /// Joint rates (rad/s); zeros by default.
        #[arg(long, allow_hyphen_values = true)]
        qd: Option<String>,
        /// Joint accelerations for inverse dynamics (rad/s²); zeros by default.
        #[arg(long, allow_hyphen_values = true)]
        qdd: Option<String>,
        /// In-plane gravity gx,gy (m/s²).
        #[arg(long, allow_hyphen_values = true)]
        gravity: Option<String>,
    },
    /// Map the scenario's navigation function: field.csv (x, y, phi, grad_x, grad_y, beta) on
    /// an N×N grid over the workspace, and its critical points in the known free space.
    Field {
        /// Built-in name or path to a .toml file.
        scenario: String,
        /// Grid points per side.
        #[arg(long, default_value_t = 200)]
        grid: usize,
        /// Output directory (default `runs/<name>-field`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// κ: a number, or `auto` to tune it (doubling, then bisection, verified by a scan).
        #[arg(long)]
        kappa: Option<String>,
        /// Override a field: --set field.kappa=4.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Replace an existing output directory even if forcenav did not write it.
        #[arg(long)]
        force: bool,
    },
    /// Draw the figures that fit one run directory (path, speed, coordinates, force, φ).
    Plot {
        /// A run directory written by `forcenav run`.
        run: PathBuf,
        /// Output directory for the figures (default `<run>/figures`).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write one self-contained HTML page that plays a run (world, robot or arm, force, mode).
    Animate {
        /// A run directory written by `forcenav run`.
        run: PathBuf,
        /// Output file (default `<run>/animation.html`).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run every built-in scenario and write the Section 6 report.
    Paper {
        /// Output directory.
        #[arg(long, default_value = "report")]
        out: PathBuf,
        /// Replace an existing output directory even if forcenav did not write it.
        #[arg(long)]
        force: bool,
    },
}

/// A scenario error rendered with its TOML source and span.
#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("invalid scenario {file}: {message}")]
#[diagnostic(code(forcenav::scenario))]
struct SourceDiag {
    file: String,
    message: String,
    #[source_code]
    src: NamedSource<String>,
    #[label("{label}")]
    span: Option<SourceSpan>,
    label: String,
    #[help]
    help: Option<String>,
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    report: miette::Report,
}

impl Failure {
    fn usage(msg: impl std::fmt::Display) -> Self {
        Failure {
            code: 2,
            report: miette::miette!("{msg}"),
        }
    }
    fn io(e: OutputError) -> Self {
        Failure {
            code: 3,
            report: miette::miette!("{e}"),
        }
    }
}

/// Where a scenario came from.
struct Source {
    file: String,
    text: String,
}

fn load_source(name: &str) -> Result<Source, Failure> {
    if let Some(text) = scenario::builtin(name) {
        return Ok(Source {
            file: format!("<built-in {name}>"),
            text: text.to_string(),
        });
    }
    let p = Path::new(name);
    if p.exists() {
        let text = std::fs::read_to_string(p).map_err(|e| Failure {
            code: 3,
            report: miette::miette!("cannot read {}: {e}", p.display()),
        })?;
        return Ok(Source {
            file: p.display().to_string(),
            text,
        });
    }
    Err(Failure::usage(ScenarioError::Unknown {
        name: name.to_string(),
    }))
}

fn scenario_failure(src: &Source, err: ScenarioError) -> Failure {
    let (message, span, label, help) = match &err {
        ScenarioError::Parse { message, span } => {
            let line = span
                .as_ref()
                .map(|s| line_col(&src.text, s.start))
                .map(|(l, c)| format!(" (line {l}, column {c})"))
                .unwrap_or_default();
            let field = span
                .as_ref()
                .and_then(|s| scenario::key_at(&src.text, s.start))
                .map(|k| format!("field `{k}`: "))
                .unwrap_or_default();
            (
                format!("{field}{}{line}", message.trim()),
                span.clone(),
                "here".to_string(),
                None,
            )
        }
        ScenarioError::Invalid { field, message } => {
            let span = field_span(&src.text, field);
            let line = span
                .as_ref()
                .map(|s| line_col(&src.text, s.start))
                .map(|(l, c)| format!(" (line {l}, column {c})"))
                .unwrap_or_default();
            (
                format!("field `{field}`{line}: {message}"),
                span,
                format!("`{field}`"),
                None,
            )
        }
        ScenarioError::Override { .. } => (
            err.to_string(),
            None,
            String::new(),
            Some(
                "--set takes KEY=VALUE with a dotted key, e.g. --set controller.k_d_contact=40"
                    .into(),
            ),
        ),
        ScenarioError::Unknown { .. } => (err.to_string(), None, String::new(), None),
    };
    Failure {
        code: 2,
        report: miette::Report::new(SourceDiag {
            file: src.file.clone(),
            message,
            src: NamedSource::new(src.file.clone(), src.text.clone()),
            span: span.map(|s| SourceSpan::new(s.start.into(), s.end - s.start)),
            label,
            help,
        }),
    }
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|i| offset - i).unwrap_or(offset + 1);
    (line, col)
}

fn load_model(name: &str, set: &[String]) -> Result<(Source, Spec, Model), Failure> {
    let src = load_source(name)?;
    let spec = apply_overrides(&src.text, set).map_err(|e| scenario_failure(&src, e))?;
    let model = spec.compile().map_err(|e| scenario_failure(&src, e))?;
    Ok((src, spec, model))
}

fn print_summary(s: &Summary, dir: &Path) {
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
    if s.termination == "diverged" {
        if let Some(hint) = divergence_hint(&s.options, s.max_penetration) {
            eprintln!("hint: {hint}");
        }
    }
    for w in &s.gain_warnings {
        eprintln!("warning: {w}");
    }
    say_fmt!("wrote {}", dir.display());
}

/// The usual causes of a divergence: a plant step too coarse for the contact stiffness, or
/// for the Hunt–Crossley damping (`world.damping`, whose term K c δ δ̇ acts like a viscous
/// coefficient K c δ, stiff when c is large), given the run's peak penetration `delta`.
fn divergence_hint(o: &serde_json::Value, delta: f64) -> Option<String> {
    let rate = o["sim"]["control_rate"].as_f64()?;
    let sub = o["sim"]["plant_substeps"].as_f64()?;
    let k = o["world"]["stiffness"].as_f64()?;
    let c = o["world"]["damping"].as_f64().unwrap_or(0.0);
    let m = o["robot"]["mass"].as_f64().unwrap_or(1.0);
    let h = 1.0 / (rate * sub);
    let period = 2.0 * std::f64::consts::PI * (m / k).sqrt();
    // RK4's stability interval on the negative real axis is ≈ 2.78/h; the damping's rate at
    // the deepest penetration seen (or 1 mm if none was logged) is K c δ/m.
    let damping_rate = k * c * delta.max(1e-3) / m;
    Some(if c > 0.0 && h * damping_rate > 2.78 {
        format!(
            "world.damping c = {c:e} s/m makes the contact a stiff damper: K c δ/m = {damping_rate:.3e} 1/s at δ = {:.3e} m needs a plant step h ≲ 2.78 m/(K c δ) = {:.3e} s, and h = {h:.3e} s; lower world.damping (Hunt–Crossley c is typically 0.1–10 s/m) or raise sim.plant_substeps",
            delta.max(1e-3),
            2.78 / damping_rate
        )
    } else if h > period / 20.0 {
        format!(
            "the plant step h = {h:.3e} s is coarse for the contact: the spring period 2π√(m/K) = {period:.3e} s spans only {:.1} steps (RK4 needs ≳ 20); raise sim.plant_substeps",
            period / h
        )
    } else {
        format!(
            "the plant step h = {h:.3e} s resolves the contact period {period:.3e} s ({:.0} steps); look at the gains: `forcenav check` tests (23)",
            period / h
        )
    })
}

fn cmd_run(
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
    let (_, summary) = run_to_dir(&model, &dir, every, force).map_err(|e| match e {
        OutputError::Exists { .. } => Failure::usage(e),
        e => Failure::io(e),
    })?;
    print_summary(&summary, &dir);
    Ok(if summary.termination == "converged" {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn cmd_paper(out: &Path, force: bool) -> Result<ExitCode, Failure> {
    let full = "sim.stop_at_convergence=false".to_string();
    let mut models: Vec<Model> = scenario::BUILTIN
        .iter()
        .map(|(name, _)| load_model(name, std::slice::from_ref(&full)).map(|(_, _, m)| m))
        .collect::<Result<_, _>>()?;
    // Ablations of fig12 for Sec. 6.2: without the null-space term (14), and with the literal
    // contact law (no curvature feed-forward, paper-notes §2.11e).
    for (name, set) in paper::ARM_ABLATIONS {
        let (_, _, mut m) = load_model("fig12-arm-disk-pi", &[full.clone(), set.to_string()])?;
        m.spec.name = name.to_string();
        models.push(m);
    }
    let t0 = std::time::Instant::now();
    let summaries = forcenav_sim::output::write_dir_atomically(out, force, |tmp| {
        paper::write_report(&models, tmp)
    })
    .map_err(|e| match e {
        OutputError::Exists { .. } => Failure::usage(e),
        e => Failure::io(e),
    })?;
    for s in &summaries {
        say_fmt!(
            "{:<26} {:<14} final {:.2e} m, {} episodes, peak {:.3} N",
            s.scenario,
            s.termination,
            s.final_distance,
            s.episodes,
            s.max_force
        );
    }
    say_fmt!(
        "wrote {} and {} in {:.1} s",
        out.join("report.md").display(),
        out.join("index.html").display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}

fn cmd_check(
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
    let r = forcenav_sim::check::check(&model, speed, radius);
    if json {
        say_fmt!(
            "{}",
            serde_json::to_string_pretty(&r).expect("report serialises")
        );
    } else {
        let mark = |b: bool| if b { "ok  " } else { "FAIL" };
        say_fmt!("{} (K = {} N/m)", model.spec.name, model.world.stiffness);
        for c in &r.inequalities_23 {
            say_fmt!("  {} {}", mark(c.holds), c.what);
        }
        let fmt = |v: &[(f64, f64)]| {
            v.iter()
                .map(|(re, im)| {
                    if im.abs() > 1e-12 {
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
        };
        say_fmt!(
            "  {} eigenvalues of A (17): {}",
            mark(r.a_hurwitz),
            fmt(&r.eigenvalues_a)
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
        say_fmt!(
            "  info strict speed bound (paper-notes 6): ‖ẋ_e‖/‖ẋ_h‖ < {:.4e}",
            r.strict_speed_bound
        );
        say_fmt!(
            "  info normal force loop s³ + K_D s² + K_F K s + K_I K: poles {} (min damping ratio {:.3})",
            fmt(&r.normal_poles),
            r.normal_min_damping
        );
        say_fmt!(
            "  info surface following at v_d = {:.4} m/s on ρ = {} m: needs v_d²/ρ = {:.3e} m/s², K_F f_d = {:.3e} m/s²; literal re-approach speed K_F f_d/K_D = {:.3e} m/s",
            r.v_d, r.curvature_radius, r.centripetal_need, r.push_available, r.reapproach_speed
        );
        for w in &r.warnings {
            say_fmt!("  warn {w}");
        }
        say_fmt!(
            "{}",
            if r.ok {
                "all conditions hold"
            } else {
                "a condition fails"
            }
        );
    }
    Ok(if r.ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn cmd_field(
    name: &str,
    grid: usize,
    out: Option<PathBuf>,
    kappa: Option<String>,
    mut set: Vec<String>,
    force: bool,
) -> Result<ExitCode, Failure> {
    use forcenav_sim::fieldmap::{critical_points, sample_grid, write_field_csv, CriticalKind};
    if !(2..=2000).contains(&grid) {
        return Err(Failure::usage("--grid must be between 2 and 2000"));
    }
    if let Some(k) = kappa {
        let v = if k == "auto" {
            "\"auto\"".to_string()
        } else {
            k
        };
        set.push(format!("field.kappa={v}"));
    }
    let (_, _, model) = load_model(name, &set)?;
    let r = model.world.workspace_radius;
    let dir =
        out.unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-field", model.spec.name)));
    let field = &model.field;
    let crit = critical_points(field, r, 1e-3, grid);
    let written = forcenav_sim::output::write_dir_atomically(&dir, force, |tmp| {
        let g = sample_grid(field, forcenav_control::math::vec2(0.0, 0.0), r, grid);
        let p = tmp.join("field.csv");
        write_field_csv(&g, &p).map_err(|source| OutputError::Io { path: p, source })?;
        let list: Vec<serde_json::Value> = crit
            .iter()
            .map(|c| {
                serde_json::json!({
                    "x": c.x.x, "y": c.x.y, "phi": c.phi, "grad_norm": c.grad_norm,
                    "kind": format!("{:?}", c.kind).to_lowercase(),
                    "hessian_eigenvalues": [c.hessian_eigenvalues.0, c.hessian_eigenvalues.1],
                })
            })
            .collect();
        let j = serde_json::json!({
            "scenario": model.spec.name,
            "kind": model.spec.field.kind,
            "kappa": field.kappa,
            "kappa_scans": model.kappa_tuning.as_ref().map(|t| t.scans.clone()),
            "grid": grid,
            "critical_points": list,
        });
        let p = tmp.join("critical_points.json");
        std::fs::write(&p, serde_json::to_string_pretty(&j).expect("json") + "\n")
            .map_err(|source| OutputError::Io { path: p, source })?;
        paper::field_figure(&model, tmp, "field", grid.min(300))?;
        Ok(())
    });
    written.map_err(|e| match e {
        OutputError::Exists { .. } => Failure::usage(e),
        e => Failure::io(e),
    })?;
    say_fmt!(
        "{} ({}, κ = {}): {} critical points in the known free space",
        model.spec.name,
        model.spec.field.kind,
        field.kappa,
        crit.len()
    );
    let mut spurious = 0;
    for c in &crit {
        let goal = (c.x - field.goal).norm() < 1e-6;
        if c.kind == CriticalKind::Minimum && !goal {
            spurious += 1;
        }
        say_fmt!(
            "  {:<10} ({:.5}, {:.5})  φ = {:.6e}{}",
            format!("{:?}", c.kind).to_lowercase(),
            c.x.x,
            c.x.y,
            c.phi,
            if goal { "  (goal)" } else { "" }
        );
    }
    say_fmt!("wrote {}", dir.display());
    Ok(if spurious == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn parse_list(flag: &str, s: &str, n: Option<usize>) -> Result<Vec<f64>, Failure> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| {
            Failure::usage(format!(
                "--{flag} {s}: {e} (expected comma-separated numbers)"
            ))
        })?;
    if v.iter().any(|x| !x.is_finite()) {
        return Err(Failure::usage(format!(
            "--{flag} {s}: every value must be finite"
        )));
    }
    if let Some(n) = n {
        if v.len() != n {
            return Err(Failure::usage(format!(
                "--{flag} has {} values, the arm has {n} joints",
                v.len()
            )));
        }
    }
    Ok(v)
}

fn cmd_dynamics(
    urdf: Option<PathBuf>,
    arm: Option<String>,
    q: &str,
    qd: Option<String>,
    qdd: Option<String>,
    gravity: Option<String>,
) -> Result<ExitCode, Failure> {
    use forcenav_control::arm::{self as a, ArmData};
    let model = match (urdf, arm.as_deref()) {
        (Some(p), None) => forcenav_sim::urdf::load_arm(&p).map_err(Failure::usage)?,
        (None, Some("paper-3r")) => a::paper_3r(),
        (None, Some(other)) => {
            return Err(Failure::usage(format!(
                "unknown arm `{other}` (built-in: paper-3r)"
            )))
        }
        _ => return Err(Failure::usage("give --urdf FILE or --arm paper-3r")),
    };
    let n = model.n_links();
    let g = match gravity {
        Some(s) => parse_list("gravity", &s, Some(2))?,
        None => vec![0.0, 0.0],
    };
    let model = model
        .with_gravity(forcenav_control::math::vec2(g[0], g[1]))
        .map_err(Failure::usage)?;
    let q = parse_list("q", q, Some(n))?;
    let qd = match qd {
        Some(s) => parse_list("qd", &s, Some(n))?,
        None => vec![0.0; n],
    };
    let qdd = match qdd {
        Some(s) => parse_list("qdd", &s, Some(n))?,
        None => vec![0.0; n],
    };
    let mut d = ArmData::new(&model);
    let m = a::crba(&model, &mut d, &q).clone();
    let cqd = a::coriolis_centrifugal(&model, &mut d, &q, &qd).clone();
    let gv = a::gravity(&model, &mut d, &q).clone();
    let tau = a::rnea(&model, &mut d, &q, &qd, &qdd).clone();
    let zero = vec![0.0; n];
    let qdd_free = a::forward_dynamics(&model, &mut d, &q, &qd, &zero).clone();
    let j = a::tip_jacobian(&model, &mut d, &q).clone();
    let tip = model.tip_position(&q);
    let jdq = model.tip_jdot_qd(&q, &qd);
    let rows = |mat: &forcenav_control::math::DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..mat.nrows())
            .map(|r| (0..mat.ncols()).map(|c| mat[(r, c)]).collect())
            .collect()
    };
    let out = serde_json::json!({
        "M": rows(&m),
        "Cqd": cqd.as_slice(),
        "G": gv.as_slice(),
        "tau": tau.as_slice(),
        "qdd_free": qdd_free.as_slice(),
        "tip": [tip.x, tip.y],
        "J": rows(&j),
        "Jdot_qd": [jdq.x, jdq.y],
    });
    say(&serde_json::to_string_pretty(&out).expect("json"));
    Ok(ExitCode::SUCCESS)
}

/// Prints a line to stdout, ignoring a closed pipe (`forcenav … | head` must not panic).
fn say(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout(), "{line}");
}

fn real_main() -> Result<ExitCode, Failure> {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return Ok(ExitCode::from(code));
        }
    };
    match cli.cmd {
        Cmd::List => {
            for (name, text) in scenario::BUILTIN {
                let desc = Spec::from_toml(text)
                    .map(|s| s.description)
                    .unwrap_or_else(|e| format!("(invalid: {e})"));
                say_fmt!("{name:<22} {desc}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Validate { scenarios, strict } => {
            let mut bad = false;
            for name in &scenarios {
                match load_model(name, &[]) {
                    Ok((src, _, model)) => {
                        let w = gain_warnings(&model.supervisor);
                        for x in &w {
                            eprintln!("{}: warning: {x}", src.file);
                        }
                        if strict && !w.is_empty() {
                            eprintln!("{}: invalid (--strict: gains break (23))", src.file);
                            bad = true;
                        } else {
                            say_fmt!("{}: ok", src.file);
                        }
                    }
                    Err(f) => {
                        eprintln!("{:?}", f.report);
                        bad = true;
                    }
                }
            }
            Ok(if bad {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            })
        }
        Cmd::Show { scenario, set } => {
            let (_, spec, model) = load_model(&scenario, &set)?;
            print!("{}", spec.to_toml());
            for w in gain_warnings(&model.supervisor) {
                eprintln!("warning: {w}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Run {
            scenario,
            out,
            set,
            every,
            force,
        } => cmd_run(&scenario, out, &set, every, force),
        Cmd::Paper { out, force } => cmd_paper(&out, force),
        Cmd::Animate { run, out } => {
            let data =
                forcenav_report::load_run(&run).map_err(|e| Failure::usage(e.to_string()))?;
            let out = out.unwrap_or_else(|| run.join("animation.html"));
            let p = forcenav_report::animate_run(&data, &out).map_err(|e| Failure {
                code: 3,
                report: miette::miette!("{e}"),
            })?;
            say_fmt!("wrote {} (open it in a browser)", p.display());
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Plot { run, out } => {
            let data =
                forcenav_report::load_run(&run).map_err(|e| Failure::usage(e.to_string()))?;
            let out = out.unwrap_or_else(|| run.join("figures"));
            std::fs::create_dir_all(&out).map_err(|e| Failure {
                code: 3,
                report: miette::miette!("{}: {e}", out.display()),
            })?;
            let files = forcenav_report::plot_run(&data, &out).map_err(|e| Failure {
                code: 3,
                report: miette::miette!("{e}"),
            })?;
            for f in files {
                say_fmt!("wrote {}", f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Field {
            scenario,
            grid,
            out,
            kappa,
            set,
            force,
        } => cmd_field(&scenario, grid, out, kappa, set, force),
        Cmd::Dynamics {
            urdf,
            arm,
            q,
            qd,
            qdd,
            gravity,
        } => cmd_dynamics(urdf, arm, &q, qd, qdd, gravity),
        Cmd::Check {
            scenario,
            set,
            speed,
            radius,
            json,
        } => cmd_check(&scenario, &set, speed, radius, json),
    }
}

fn main() -> ExitCode {
    // Ctrl-C: remove the temporary output directories so nothing half-written stays behind.
    let _ = ctrlc::set_handler(|| {
        forcenav_sim::output::cleanup_pending();
        eprintln!("interrupted: no output written");
        std::process::exit(130);
    });
    // Long messages stay on one line: they name file, line and field, and scripts grep them.
    let _ = miette::set_hook(Box::new(|_| {
        Box::new(miette::MietteHandlerOpts::new().wrap_lines(false).build())
    }));
    match real_main() {
        Ok(code) => code,
        Err(f) => {
            eprintln!("{:?}", f.report);
            ExitCode::from(f.code)
        }
    }
}
