//! `forcenav field`: the scenario's navigation function sampled on a grid (field.csv), its
//! critical points in the known free space (critical_points.json) and the field figure.
//!
//! What it is not: the sampling and the search (`forcenav_control::field::analysis`) or the figure
//! (`forcenav_report::fig_model_field`).

use std::path::PathBuf;
use std::process::ExitCode;

use forcenav_sim::output::OutputError;

use crate::diag::Failure;
use crate::load::load_model;

/// `forcenav field`: exit 0 when the only minimum is the goal, 1 when there is a spurious
/// one.
pub(crate) fn field(
    name: &str,
    grid: usize,
    out: Option<PathBuf>,
    kappa: Option<String>,
    mut set: Vec<String>,
    force: bool,
) -> Result<ExitCode, Failure> {
    use forcenav_control::field::analysis::{critical_points, sample_grid, CriticalKind};
    use forcenav_sim::output::write_field_csv;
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
        forcenav_report::fig_model_field(&model, tmp, "field", grid.min(300)).map_err(|e| {
            OutputError::Io {
                path: PathBuf::from("figures"),
                source: std::io::Error::other(e.to_string()),
            }
        })?;
        Ok(())
    });
    written.map_err(Failure::output)?;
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
