//! The world the robot lives in, which its controller never reads: obstacle shapes behind one
//! point-query trait ([`shapes`]), the broad phase over their bounding boxes ([`broad`]), compliant unilateral contact ([`contact`]), the force sensor
//! ([`sensor`]) and the two plants — the point mass ([`point_plant`]) and the planar arm
//! ([`arm_plant`]).
//!
//! What it is not: the run loop ([`crate::run`](mod@crate::run)) or the scenario format ([`crate::scenario`]).

pub mod arm_plant;
pub mod broad;
pub mod contact;
pub mod point_plant;
pub mod sensor;
pub mod shapes;
