//! The firmware's controller: `no_std`, no heap, generated at build time from
//! `robot.yaml` (see build.rs).
//!
//! Y_d, the desired [pose; twist] over the horizon, comes from the generated
//! helpers (`robot::sample_reference`, `robot::reference_from_samples`,
//! `robot::min_jerk_reference`, `robot::hold_reference`), which turn the pose
//! rates a trajectory generator has into the twists the controller predicts.
#![no_std]

/// The generated controller, drive interface, drive loop and Y_d helpers of `robot.yaml`.
pub mod robot {
    include!(concat!(env!("OUT_DIR"), "/robot.rs"));
}
