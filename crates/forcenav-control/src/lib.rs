//! forcenav-control — what runs on the robot.
//!
//! The hybrid velocity/force navigation scheme of Palejiya & Tanner (*Hybrid Velocity/Force
//! Control for Robot Navigation in Compliant Unknown Environments*): a robot that cannot see
//! follows −∇φ of a navigation function in free space (eq. 4–6), switches on touch to a law
//! that regulates the contact force with PI action while sliding at a reference speed
//! (eq. 7–10), and leaves the surface only when the guards (11)/(33b) hold.
//!
//! This crate is what a real robot's loop links: it depends on nalgebra and thiserror only
//! (plus `urdf-rs` with the `urdf` feature), never on the simulator, and it sees only what a
//! robot sees (its own state, the force-sensor reading, its known map). The module tree,
//! one line each — what it is for / what it is not for:
//!
//! - [`math`]: the fixed-size types and planar helpers / no algorithms.
//! - [`field`]: navigation functions φ, ∇φ, ∇²φ over the known map (4)–(5) / not a planner.
//!   - [`field::beta`]: the obstacle terms of β, one value/gradient/Hessian kernel, and their
//!     product / not φ.
//!   - [`field::analysis`]: critical points, κ tuning, grid samples, descent — offline design
//!     checks / never in the control loop, no file I/O.
//! - [`geometry`]: planar shapes as data (disk, capsule, rounded box, smooth union) and their
//!   point queries — the world's obstacles and the known map's / no collision detection, not β.
//! - [`laws`]: the free law (6) and the contact law (10) as pure functions / no state.
//! - [`supervisor`]: the hybrid automaton — modes, reset maps, u_s / no plant, no robot model.
//!   Its step runs as named stages (sense → decide the switch → reference → law → integrate,
//!   in the private `step` module) over state grouped by the stage that owns it (`state`).
//!   - [`supervisor::config`]: parameters ([`supervisor::config::Param`] names each),
//!     defaults, validation, gain conditions (23) / no state, no scenario-file keys.
//!   - [`supervisor::guards`]: the witness table of G_nc (33a) and G_c (33b) / not how the
//!     terms are computed.
//!   - [`supervisor::curvature`]: the curvature feed-forward and its normal-rate estimator /
//!     never the obstacles' geometry.
//! - [`robot`]: the [`Robot`] trait (task state, inertia bounds, u_s → actuators) and the
//!   point mass / not the plant.
//! - [`arm`]: the planar n-link arm model — kinematics and dynamics / not a general multibody
//!   library.
//!   - [`arm::model`]: parameters and validation / no algorithm.
//!   - [`arm::data`]: preallocated workspaces / no computation.
//!   - [`arm::kinematics`]: the one forward pass, positions, J, J̇q̇ / no masses.
//!   - [`arm::dynamics`]: RNEA, CRBA, forward dynamics, energies / no contact.
//!   - [`arm::ik`]: damped pseudoinverse, tip inverse kinematics / no posture optimisation.
//!   - [`arm::paper`]: the paper's 3R arm / no other arm.
//! - [`arm_control`]: the arm as a [`Robot`] — redundancy resolution (12)–(16) / not the
//!   plant, no mode decisions.
//!   - [`arm_control::touch_memory`]: the touched points / not the field's map.
//!   - [`arm_control::null_space`]: control points, β and ∂β/∂θ of (14) / not the projection
//!     (13).
//!   - [`arm_control::observer`]: link contacts located from the joint torques (momentum
//!     observer) / not the tip's sensor.
//!   - [`arm_control::detour`]: joint-space detours round what the arm has touched — the
//!     grid's fixed description, the A* workspace and the monitor/follower state kept apart
//!     (as a model, its data and its state) / never the world's geometry.
//! - [`controller`]: [`Controller`], the API a control loop calls / never sees the world.
//! - [`baselines`]: Bug2 and a Khatib potential field behind the same step interface, for
//!   benchmarks / not the paper's controller.
//! - [`learning`]: the map learned by touch (Sec. 3.1): touched points into the known map,
//!   κ re-tuned — an experiment beside the law / not part of it.
//! - `urdf` (feature `urdf`): planar revolute chains from URDF files / not a general URDF
//!   model.
#![warn(missing_docs)]

pub mod arm;
pub mod arm_control;
pub mod baselines;
pub mod controller;
pub mod field;
pub mod geometry;
pub mod laws;
pub mod learning;
pub mod math;
pub mod robot;
pub mod supervisor;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use controller::{Controller, MobileController};
pub use field::{Field, FieldKind, NavigationField};
pub use robot::{PointMass, Robot, TaskState};
pub use supervisor::{Mode, Supervisor, SupervisorConfig};
