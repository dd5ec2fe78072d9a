//! The report's tables: the [`Table`] type (written as a markdown table), the tables and
//! cells several sections share (Tables 1–2 of exits, the force-regulation cell), and the
//! number formats of the cells.
//!
//! What it is not: no section's prose, and no HTML (index.html is converted from the
//! markdown by `html`).

use std::fmt::Write as _;

use crate::{EventRow, RunData};

/// A table: a header row and body rows of cells, as plain text.
#[derive(Clone, Debug)]
pub(super) struct Table {
    pub(super) head: Vec<String>,
    pub(super) rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with these column headings.
    pub(super) fn new(head: &[&str]) -> Table {
        Table {
            head: head.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Markdown; a `|` inside a cell (as in |f − f_d|) is escaped so it does not split it.
    pub(super) fn md(&self) -> String {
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
}

/// `x` in scientific notation with 4 decimals.
pub(super) fn e3(x: f64) -> String {
    format!("{x:.4e}")
}

/// `v` with `decimals` decimals, "—" for `None` (a time of convergence, say).
pub(super) fn fixed_or_dash(v: Option<f64>, decimals: usize) -> String {
    v.map(|t| format!("{t:.decimals$}"))
        .unwrap_or_else(|| "—".into())
}

/// Tables 1 and 2: one column per exit.
pub(super) fn exit_table(r: &RunData) -> Table {
    let exits: Vec<&EventRow> = r.events.iter().filter(|e| e.t_exit.is_some()).collect();
    let mut head = vec!["switching criteria".to_string()];
    head.extend(
        exits
            .iter()
            .map(|e| format!("episode {} ({})", e.episode, e.exit_cause)),
    );
    let row = |name: &str, f: &dyn Fn(&EventRow) -> String| {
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

/// Median |f − f_d| over the second half of each contact episode longer than 3 s (the figure
/// forcenav's force-regulation criterion is stated in, see
/// [`crate::RunData::force_regulation`]), as "a, b, …" N; "—" when no episode is that long.
pub(super) fn regulation_cell<const D: usize>(d: &RunData<D>) -> String {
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

/// The regulation cell of run `d`, "—" when there is no such run.
pub(super) fn regulation_or_dash(d: Option<&RunData>) -> String {
    d.map(regulation_cell).unwrap_or_else(|| "—".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_cells_escape_pipes() {
        // "max |q̇|" once split its header cell in two in report.md.
        let mut t = Table::new(&["max |q̇|", "b"]);
        t.rows.push(vec!["1".into(), "2".into()]);
        let md = t.md();
        let mut lines = md.lines();
        assert_eq!(lines.next(), Some("| max \\|q̇\\| | b |"));
        assert_eq!(lines.next(), Some("|---|---|"));
        assert_eq!(lines.next(), Some("| 1 | 2 |"));
    }

    #[test]
    fn number_cells() {
        assert_eq!(fixed_or_dash(Some(1.2345), 2), "1.23");
        assert_eq!(fixed_or_dash(None, 2), "—");
        assert_eq!(e3(12345.0), "1.2345e4");
    }
}
