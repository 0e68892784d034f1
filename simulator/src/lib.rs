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
pub mod integration;
pub mod model_error;
pub mod plant;
pub mod scenarios;
pub mod stability;
/// Reference trajectories (the types and their files are the front end's, `cdpr_description::trajectory`).
pub use cdpr_description::trajectory;
pub mod workspace;

/// The step statuses, as the loop records them (what `impl_loop_controller!` maps to).
pub use cdpr_reference::controller::StepStatus;
/// nalgebra, as the simulator's types use it (for `impl_loop_controller!`).
pub use nalgebra;
pub use plant::{Plant, PlantParams, SensorReadings};
pub use scenarios::{run_scenario, ScenarioRun};
pub use trajectory::{PayloadEvent, Segment, Trajectory};
