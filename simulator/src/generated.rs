//! The generated controllers of `robots/` (the `cdpr-generated` crate) as
//! loop controllers, chosen by robot name.

use crate::closed_loop::{LoopController, StepRecord};
use crate::plant::SensorReadings;
use cdpr_reference::controller::StepStatus;
use nalgebra::DVector;

macro_rules! loop_controller {
    ($module:ident, $file:literal) => {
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
                    status: match out.diagnostics.status {
                        g::StepStatus::Ok => StepStatus::Ok,
                        g::StepStatus::QpIterationLimit => StepStatus::QpIterationLimit,
                        g::StepStatus::QpNumericalFailure => StepStatus::QpNumericalFailure,
                        g::StepStatus::ForwardKinematicsFailed => {
                            StepStatus::ForwardKinematicsFailed
                        }
                        g::StepStatus::NonFiniteInput => StepStatus::NonFiniteInput,
                        g::StepStatus::ModelSingular => StepStatus::ModelSingular,
                    },
                    qp_iterations: out.diagnostics.qp_iterations as usize,
                    clipped: false,
                }
            }
        }
    };
}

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
