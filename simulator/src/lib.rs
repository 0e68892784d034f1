//! # cdpr-simulator
//!
//! The plant a controller is tried on ([`plant`]): not the controller's
//! model but a rigid body on elastic, unilateral cables, driven by winches
//! with lag and limits, seen through quantised encoders and noisy load pins;
//! and the reference trajectories ([`trajectory`]).

pub mod baseline;
pub mod closed_loop;
pub mod faults;
pub mod generated;
pub mod plant;
pub mod scenarios;
pub mod stability;
pub mod trajectory;
pub mod workspace;

pub use plant::{Plant, PlantParams, SensorReadings};
pub use trajectory::{PayloadEvent, Segment, Trajectory};
