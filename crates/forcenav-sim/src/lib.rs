//! forcenav-sim — the world and the plant.
pub mod shapes;
