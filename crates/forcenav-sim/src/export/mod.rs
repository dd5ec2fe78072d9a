//! Scenarios written for other simulators: [`mjcf`] writes a scenario's world and point robot
//! (in the plane or in space) as a MuJoCo model (MJCF XML), so that any scenario runs in
//! MuJoCo under forcenav's controller (`examples/mujoco/`) without a hand-written model.
//!
//! It reads a compiled [`Model`](crate::Model) through its public fields only (the resolved
//! spec's obstacles, the true mass, the contact parameters, the plant's substep) and writes
//! text; it writes no file (`forcenav export` does, atomically).
//!
//! What it is not: a simulator or a run; nothing here steps the model.

pub mod mjcf;
