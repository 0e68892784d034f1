//! The generated controllers of `robots/` (the `cdpr-generated` crate) as
//! loop controllers, chosen by robot name.

use crate::closed_loop::{LoopController, StepRecord};
use crate::plant::SensorReadings;
use cdpr_reference::controller::StepStatus;
use nalgebra::DVector;

macro_rules! loop_controller {
    ($module:ident, $file:literal) => {
        impl From<cdpr_generated::$module::StepStatus> for Status {
            fn from(s: cdpr_generated::$module::StepStatus) -> Status {
                use cdpr_generated::$module::StepStatus as G;
                Status(match s {
                    G::Ok => StepStatus::Ok,
                    G::QpIterationLimit => StepStatus::QpIterationLimit,
                    G::QpNumericalFailure => StepStatus::QpNumericalFailure,
                    G::ForwardKinematicsFailed => StepStatus::ForwardKinematicsFailed,
                    G::NonFiniteInput => StepStatus::NonFiniteInput,
                    G::ModelSingular => StepStatus::ModelSingular,
                    G::InputOutOfRange => StepStatus::InputOutOfRange,
                })
            }
        }

        impl LoopController for cdpr_generated::$module::Controller {
            fn step(&mut self, sensors: &SensorReadings, reference: &DVector<f64>) -> StepRecord {
                use cdpr_generated::$module as g;
                let copy = |v: &DVector<f64>| -> [f64; g::CABLES] {
                    std::array::from_fn(|i| v.get(i).copied().unwrap_or(f64::NAN))
                };
                let measurements = g::Measurements {
                    motor_positions: copy(&sensors.motor_positions),
                    motor_velocities: copy(&sensors.motor_velocities),
                    tensions: copy(&sensors.tensions),
                };
                let stacked: [[f64; g::STATE_DIM]; g::PREDICTION_HORIZON] =
                    std::array::from_fn(|k| {
                        std::array::from_fn(|i| {
                            reference
                                .get(k * g::STATE_DIM + i)
                                .copied()
                                .unwrap_or(f64::NAN)
                        })
                    });
                let out = g::Controller::step(self, &measurements, &stacked);
                StepRecord {
                    tension_setpoints: DVector::from_column_slice(&out.tension_setpoints),
                    motor_velocity_commands: DVector::from_column_slice(
                        &out.motor_velocity_commands,
                    ),
                    estimated_pose: DVector::from_column_slice(&out.pose),
                    status: status_of(out.diagnostics.status),
                    qp_iterations: out.diagnostics.qp_iterations as usize,
                    clipped: false,
                    sensor_fault: None,
                    stopped: false,
                    step_time_ns: 0,
                }
            }
        }

        impl LoopController for DriveGlue<cdpr_generated::$module::DriveLoop> {
            fn step(&mut self, sensors: &SensorReadings, reference: &DVector<f64>) -> StepRecord {
                use cdpr_generated::$module as g;
                struct Drives<'s>(&'s SensorReadings, Option<[f64; g::CABLES]>);
                impl g::DriveInterface for Drives<'_> {
                    fn motor_positions(&mut self) -> [f64; g::CABLES] {
                        std::array::from_fn(|i| {
                            g::DIRECTION[i]
                                * self.0.motor_positions.get(i).copied().unwrap_or(f64::NAN)
                                / g::RADIANS_PER_UNIT
                        })
                    }
                    fn motor_velocities(&mut self) -> [f64; g::CABLES] {
                        std::array::from_fn(|i| {
                            g::DIRECTION[i]
                                * self.0.motor_velocities.get(i).copied().unwrap_or(f64::NAN)
                                / g::RADIANS_PER_UNIT
                        })
                    }
                    fn tensions(&mut self) -> [f64; g::CABLES] {
                        std::array::from_fn(|i| self.0.tensions.get(i).copied().unwrap_or(f64::NAN))
                    }
                    fn command_motor_velocities(&mut self, commands: &[f64; g::CABLES]) {
                        self.1 = Some(*commands);
                    }
                }
                let mut drives = Drives(sensors, None);
                if self.0.state() == g::DriveState::Uncalibrated {
                    // As the firmware does at power-up, resting at home.
                    let _ = self.0.calibrate_at_home(&mut drives);
                }
                let stacked: [[f64; g::STATE_DIM]; g::PREDICTION_HORIZON] =
                    std::array::from_fn(|k| {
                        std::array::from_fn(|i| {
                            reference
                                .get(k * g::STATE_DIM + i)
                                .copied()
                                .unwrap_or(f64::NAN)
                        })
                    });
                let report = self.0.cycle(&mut drives, &stacked);
                let commands: [f64; g::CABLES] = std::array::from_fn(|i| {
                    g::DIRECTION[i] * report.commands[i] * g::RADIANS_PER_UNIT
                });
                let controller = self.0.controller();
                let (tension_setpoints, status, qp_iterations) = match &report.step {
                    Some(out) => (
                        out.tension_setpoints,
                        status_of(out.diagnostics.status),
                        out.diagnostics.qp_iterations as usize,
                    ),
                    // Not stepped: the set-point in force is the controller's last one.
                    None => (controller.last_setpoints(), StepStatus::NonFiniteInput, 0),
                };
                StepRecord {
                    tension_setpoints: DVector::from_column_slice(&tension_setpoints),
                    motor_velocity_commands: DVector::from_column_slice(&commands),
                    estimated_pose: DVector::from_column_slice(&controller.last_pose()),
                    status,
                    qp_iterations,
                    clipped: false,
                    sensor_fault: report.sensor_fault.map(|f| format!("{f:?}")),
                    stopped: report.state == g::DriveState::Stopped,
                    step_time_ns: 0,
                }
            }
        }
    };
}

/// A generated module's status in the reference's terms.
struct Status(StepStatus);

fn status_of(s: impl Into<Status>) -> StepStatus {
    s.into().0
}

/// A generated `DriveLoop` (the firmware's whole cycle: sensor checks,
/// calibration at the first cycle, the step, the fault hold) as a loop
/// controller, the plant's readings in the drives' units.
pub struct DriveGlue<T>(pub T);

cdpr_generated::for_each_robot!(loop_controller);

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

/// The generated `DriveLoop` of the robot named `name`.
pub fn generated_drive_loop(name: &str) -> Option<Box<dyn LoopController>> {
    macro_rules! pick {
        ($module:ident, $file:literal) => {
            if name == cdpr_generated::$module::NAME {
                return Some(Box::new(DriveGlue(
                    cdpr_generated::$module::DriveLoop::new(),
                )));
            }
        };
    }
    cdpr_generated::for_each_robot!(pick);
    None
}
