//! Analyses: of a finished run's switch records — the multiple-Lyapunov stability monitor
//! ([`monitor`]) — and of a scenario's gains before any run ([`check`], with its impact
//! prediction [`impact`]).
//!
//! What it is not: part of the controller; these read logged or configured quantities only.

pub mod check;
pub mod impact;
pub mod monitor;
