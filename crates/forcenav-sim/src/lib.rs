//! forcenav-sim — the world and the plant.
//!
//! Everything the controller must not see lives here: the true obstacle geometry
//! ([`shapes`]), compliant unilateral contact ([`contact`]), the force sensor ([`sensor`]),
//! the sampled-data loop with RK4 plant substeps ([`sim`]), scenario files ([`scenario`]),
//! the multiple-Lyapunov monitor ([`monitor`]) and run outputs ([`output`]). The controller itself comes from `forcenav-control`.
#![warn(missing_docs)]

pub mod arm_plant;
pub mod check;
pub mod contact;
pub mod fieldmap;
pub mod monitor;
pub mod output;
pub mod scenario;
pub mod sensor;
pub mod shapes;
pub mod sim;
pub mod urdf;

pub use scenario::{Model, Spec};
pub use sim::{run, step, Outcome, State, Termination};
