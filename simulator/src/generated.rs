//! Generated controllers as loop controllers: [`impl_loop_controller!`] for
//! any generated module (a firmware's own, from outside this repository),
//! and the modules of `robots/` (the `cdpr-generated` crate) chosen by name.
//!
//! A firmware crate runs its own controller on the simulated plant with the
//! simulator as a dev-dependency:
//!
//! ```text
//! // tests/closed_loop.rs of the firmware crate: the module again, local to
//! // the test crate (an integration test is its own crate, and the orphan
//! // rule wants the type or the trait local)
//! mod robot {
//!     include!(concat!(env!("OUT_DIR"), "/my_robot.rs"));
//! }
//! cdpr_simulator::impl_loop_controller!(robot);
//!
//! #[test]
//! fn tracks_pick_and_place() {
//!     let robot = cdpr_description::check_file("robots/my_robot.yaml").unwrap().robot;
//!     let mut controller = robot::DriveLoop::new();   // or robot::Controller::new()
//!     let run = cdpr_simulator::run_scenario(&robot, &mut controller, "pick-and-place").unwrap();
//!     assert!(run.summary.max_translation_error_m < 0.01);
//! }
//! ```

use crate::closed_loop::LoopController;

/// Implements [`LoopController`] for the `Controller` and the `DriveLoop` of
/// a generated module given by its path (`robot`, `cdpr_generated::hrpcable`),
/// so that the simulator can run it in closed loop. The `DriveLoop` is the firmware's whole cycle: it reads the plant's
/// sensors through a `DriveInterface` in the drives' units, calibrates at home
/// on its first cycle (as a firmware does at power-up, resting at home), and
/// applies the sensor checks and the fault hold.
///
/// Expand it in the crate that defines the module (in a firmware's
/// integration test, `include!` the module into the test first): the impls
/// are then of local types.
#[macro_export]
macro_rules! impl_loop_controller {
    ($(::)? $($module:ident)::+) => {
        const _: () = {
            use $($module)::+ as g;
            use $crate::closed_loop::{LoopController, StepRecord};
            use $crate::nalgebra::DVector;
            use $crate::SensorReadings;
            use $crate::StepStatus;

            // Both have every status (a module of another version with more
            // would stop the build here), so that every code comes over.
            const _: () = ::core::assert!(g::StepStatus::ALL.len() == StepStatus::ALL.len());

            /// A module built with `SharedTypes::CdprTypes` returns this crate's
            /// `StepStatus` itself; a self-contained one its own copy of the same
            /// definition (cdpr-types' text, spliced), which comes over by its code.
            fn status(s: g::StepStatus) -> StepStatus {
                StepStatus::from_code(s.code()).unwrap_or(StepStatus::ModelSingular)
            }

            fn stacked(reference: &DVector<f64>) -> [[f64; g::STATE_DIM]; g::PREDICTION_HORIZON] {
                ::core::array::from_fn(|k| {
                    ::core::array::from_fn(|i| {
                        reference.get(k * g::STATE_DIM + i).copied().unwrap_or(f64::NAN)
                    })
                })
            }

            fn cables(v: &DVector<f64>) -> [f64; g::CABLES] {
                ::core::array::from_fn(|i| v.get(i).copied().unwrap_or(f64::NAN))
            }

            impl LoopController for g::Controller {
                fn set_tension_limits(&mut self, lower: f64, upper: f64) -> ::core::result::Result<(), ::std::string::String> {
                    g::Controller::set_tension_limits(self, lower, upper).map_err(|e| ::std::string::ToString::to_string(&e))
                }

                fn step(&mut self, sensors: &SensorReadings, reference: &DVector<f64>) -> StepRecord {
                    let measurements = g::Measurements {
                        motor_positions: cables(&sensors.motor_positions),
                        motor_velocities: cables(&sensors.motor_velocities),
                        tensions: cables(&sensors.tensions),
                    };
                    let out = g::Controller::step(self, &measurements, &stacked(reference));
                    StepRecord {
                        tension_setpoints: DVector::from_column_slice(&out.tension_setpoints),
                        motor_velocity_commands: DVector::from_column_slice(&out.motor_velocity_commands),
                        estimated_pose: DVector::from_column_slice(&out.pose),
                        status: status(out.diagnostics.status),
                        qp_iterations: out.diagnostics.qp_iterations as usize,
                        clipped: false,
                        sensor_fault: None,
                        stopped: false,
                        step_time_ns: 0,
                    }
                }
            }

            /// The plant's readings in the drives' units (radians → drive units, directions applied).
            struct Drives<'s>(&'s SensorReadings, Option<[f64; g::CABLES]>);

            impl g::DriveInterface for Drives<'_> {
                fn motor_positions(&mut self) -> ::core::result::Result<[f64; g::CABLES], g::ReadError> {
                    let q = cables(&self.0.motor_positions);
                    ::core::result::Result::Ok(::core::array::from_fn(|i| g::DIRECTION[i] * q[i] / g::RADIANS_PER_UNIT))
                }
                fn motor_velocities(&mut self) -> ::core::result::Result<[f64; g::CABLES], g::ReadError> {
                    let v = cables(&self.0.motor_velocities);
                    ::core::result::Result::Ok(::core::array::from_fn(|i| g::DIRECTION[i] * v[i] / g::RADIANS_PER_UNIT))
                }
                fn tensions(&mut self) -> ::core::result::Result<[f64; g::CABLES], g::ReadError> {
                    ::core::result::Result::Ok(cables(&self.0.tensions))
                }
                fn command_motor_velocities(&mut self, commands: &[f64; g::CABLES]) {
                    self.1 = Some(*commands);
                }
            }

            impl LoopController for g::DriveLoop {
                fn set_tension_limits(&mut self, lower: f64, upper: f64) -> ::core::result::Result<(), ::std::string::String> {
                    g::DriveLoop::set_tension_limits(self, lower, upper).map_err(|e| ::std::string::ToString::to_string(&e))
                }

                fn step(&mut self, sensors: &SensorReadings, reference: &DVector<f64>) -> StepRecord {
                    let mut drives = Drives(sensors, None);
                    if self.state() == g::DriveState::Uncalibrated {
                        let _ = self.calibrate_at_home(&mut drives);
                    }
                    let report = self.cycle(&mut drives, &stacked(reference));
                    let commands: [f64; g::CABLES] = ::core::array::from_fn(|i| {
                        g::DIRECTION[i] * report.commands[i] * g::RADIANS_PER_UNIT
                    });
                    let controller = self.controller();
                    let (tension_setpoints, step_status, qp_iterations) = match &report.step {
                        Some(out) => (
                            out.tension_setpoints,
                            status(out.diagnostics.status),
                            out.diagnostics.qp_iterations as usize,
                        ),
                        // Not stepped: the set-point in force is the controller's last one.
                        None => (controller.last_setpoints(), StepStatus::NonFiniteInput, 0),
                    };
                    StepRecord {
                        tension_setpoints: DVector::from_column_slice(&tension_setpoints),
                        motor_velocity_commands: DVector::from_column_slice(&commands),
                        estimated_pose: DVector::from_column_slice(&controller.last_pose()),
                        status: step_status,
                        qp_iterations,
                        clipped: false,
                        sensor_fault: report.sensor_fault.map(|f| ::std::format!("{f:?}")),
                        stopped: report.state == g::DriveState::Stopped,
                        step_time_ns: 0,
                    }
                }
            }
        };
    };
}

macro_rules! bundled {
    ($module:ident, $file:literal) => {
        $crate::impl_loop_controller!(cdpr_generated::$module);
    };
}

cdpr_generated::for_each_robot!(bundled);

/// The generated controller of the robot named `name`, if `robots/` had it
/// when `generated/` was last regenerated.
pub fn generated_controller(name: &str) -> Option<Box<dyn LoopController>> {
    macro_rules! pick {
        ($module:ident, $file:literal) => {
            if name == cdpr_generated::$module::NAME {
                return Some(Box::new(cdpr_generated::$module::Controller::new()));
            }
        };
    }
    cdpr_generated::for_each_robot!(pick);
    None
}

/// The generated `DriveLoop` of the robot named `name` (the firmware's whole
/// cycle, see [`impl_loop_controller!`]).
pub fn generated_drive_loop(name: &str) -> Option<Box<dyn LoopController>> {
    macro_rules! pick {
        ($module:ident, $file:literal) => {
            if name == cdpr_generated::$module::NAME {
                return Some(Box::new(cdpr_generated::$module::DriveLoop::new()));
            }
        };
    }
    cdpr_generated::for_each_robot!(pick);
    None
}
