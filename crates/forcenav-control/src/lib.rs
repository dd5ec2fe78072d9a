//! forcenav-control — what runs on the robot.
//!
//! The hybrid velocity/force navigation scheme of Palejiya & Tanner (*Hybrid Velocity/Force
//! Control for Robot Navigation in Compliant Unknown Environments*): a robot that cannot see
//! follows −∇φ of a navigation function in free space (eq. 4–6), switches on touch to a law
//! that regulates the contact force with PI action while sliding at a reference speed
//! (eq. 7–10), and leaves the surface only when the guards (11)/(33b) hold.
//!
//! This crate is what a real robot's loop links: it depends on nalgebra only, never on the
//! simulator, and it sees only what a robot sees (its own state, the force-sensor reading,
//! its known map). Modules:
//! - [`math`]: the fixed-size types;
//! - [`field`]: navigation functions φ with analytic gradients;
//! - [`laws`]: the free law (6) and the contact law (10);
//! - [`supervisor`]: modes, guards as witness values, reset maps;
//! - [`robot`]: robot models (the point mass) behind one trait;
//! - [`controller`]: the API a control loop calls.
#![warn(missing_docs)]

pub mod arm;
pub mod arm_control;
pub mod controller;
pub mod field;
pub mod laws;
pub mod math;
pub mod robot;
pub mod supervisor;

pub use controller::{Controller, MobileController};
pub use field::{Field, FieldKind, NavigationField};
pub use robot::{PointMass, Robot, TaskState};
pub use supervisor::{Mode, Supervisor, SupervisorConfig};
