//! forcenav-control — what runs on the robot.
pub mod math;
