//! The measurement-noise section (Sec. 6.1.2, Fig. 8): the noise runs' coordinates over the
//! noise-free fig05, their free-space switches and spurious contact time with and without
//! the 3σ dead-zone.
//!
//! What it is not: the noise-free run's own section (`mobile`).

use forcenav_sim::output::OutputError;

use super::tables::{fixed_or_dash, Table};
use super::{fig, rep_err, Ctx, Section};
use crate::RunData;

/// The runs of Fig. 8, the noise-free one first.
const RUNS: [&str; 5] = [
    "fig05-disk-pi",
    "fig08-noise-1mN",
    "fig08-noise-5mN",
    "fig08-noise-1mN-deadzone",
    "fig08-noise-5mN-deadzone",
];

/// Sec. 6.1.2 (writes figures/fig08-noise), `None` with fewer than two of its runs.
pub(super) fn noise(cx: &Ctx) -> Result<Option<Section>, OutputError> {
    let noise: Vec<(&str, &RunData)> = RUNS
        .iter()
        .filter_map(|n| cx.get(n).map(|r| (*n, r)))
        .collect();
    if noise.len() <= 1 {
        return Ok(None);
    }
    let noisy: Vec<(&str, &RunData)> = noise[1..].to_vec();
    crate::fig_small_multiples_xy(
        ("noise-free", noise[0].1),
        &noisy,
        &cx.figs,
        "fig08-noise",
        "Fig. 8: state response with force-sensor noise",
    )
    .map_err(rep_err)?;
    let mut t = Table::new(&[
        "run",
        "termination",
        "t converged (s)",
        "switches with f_true = 0",
        "time in contact with f_true = 0 (s)",
        "false-trigger rate",
    ]);
    for (n, _) in &noise {
        if let Some(s) = cx.sum(n) {
            t.rows.push(vec![
                n.to_string(),
                s.termination.to_string(),
                fixed_or_dash(s.t_converged, 2),
                s.free_space_switches.to_string(),
                format!("{:.2}", s.spurious_contact_time),
                format!("{:.4}", s.false_trigger_rate),
            ]);
        }
    }
    let ratio = |a: &str, b: &str| match (cx.sum(a), cx.sum(b)) {
        (Some(x), Some(y)) if y.free_space_switches > 0 => format!(
            "{:.0}× fewer free-space switches and {:.0}× less spurious contact time",
            x.free_space_switches as f64 / y.free_space_switches as f64,
            x.spurious_contact_time / y.spurious_contact_time.max(1e-9)
        ),
        _ => "—".into(),
    };
    Ok(Some(Section {
        title: "6.1.2 Measurement noise (Fig. 8)".into(),
        text: vec![
            "Without the dead-zone (f_on = 0, immediate re-arm, as the paper ran it) every noisy free-space sample reads as a contact and the modes chatter; the runs slow down as the paper reports. In our runs they slow down so much that neither reaches the goal within the 100 s horizon.".into(),
            format!(
                "The 3σ dead-zone gives, at σ = 1 mN, {}; at σ = 5 mN, {}. The false-trigger rate with the dead-zone is the Rayleigh tail e^(−9/2) ≈ 1.1 % per sample.",
                ratio("fig08-noise-1mN", "fig08-noise-1mN-deadzone"),
                ratio("fig08-noise-5mN", "fig08-noise-5mN-deadzone")
            ),
        ],
        tables: vec![t],
        figures: vec![
            (
                "fig08-noise".into(),
                format!(
                    "Fig. 8: x and y of each noise run (one panel each) over the noise-free {} in grey; contact shaded by its share of time",
                    noise[0].0
                ),
            ),
            (
                fig("fig08-noise-1mN", "speed"),
                "σ = 1 mN without dead-zone: the chatter in ‖ẋ‖₁".into(),
            ),
            (
                fig("fig08-noise-1mN-deadzone", "speed"),
                "σ = 1 mN with the 3σ dead-zone".into(),
            ),
        ],
    }))
}
