//! `forcenav dynamics`: the arm's dynamics at one state as JSON (M, C q̇, G, τ = ID(q̈),
//! FD(τ = 0), tip, J, J̇q̇), for checking against other libraries.
//!
//! What it is not: the dynamics (`forcenav_control::arm`).

use std::path::PathBuf;
use std::process::ExitCode;

use crate::diag::Failure;

/// Comma-separated finite numbers of `--flag`, `n` of them when given.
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

/// `forcenav dynamics`: the JSON on stdout.
pub(crate) fn dynamics(
    urdf: Option<PathBuf>,
    arm: Option<String>,
    q: &str,
    qd: Option<String>,
    qdd: Option<String>,
    gravity: Option<String>,
) -> Result<ExitCode, Failure> {
    use forcenav_control::arm::{self as a, ArmData};
    let model = match (urdf, arm.as_deref()) {
        (Some(p), None) => forcenav_control::urdf::load_arm(&p).map_err(Failure::usage)?,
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
    crate::say(&serde_json::to_string_pretty(&out).expect("json"));
    Ok(ExitCode::SUCCESS)
}
