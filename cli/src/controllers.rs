//! Which controller a run uses (`--controller`), chosen once by clap and
//! built here, so no command matches controller names itself.

use cdpr_reference::controller::Controller;
use cdpr_reference::robot::Robot;
use cdpr_simulator::baseline::Baseline;
use cdpr_simulator::closed_loop::LoopController;
use cdpr_simulator::generated::{generated_controller, generated_drive_loop};

/// A controller of `cdpr simulate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ControllerKind {
    /// The generic reference MPC (cdpr-reference).
    Reference,
    /// The paper's baseline: PD control and a separate tension distribution.
    Baseline,
    /// The robot's generated module (generated/), its `Controller`.
    Generated,
}

/// A controller of `cdpr faults`: the campaign exercises the MPC's reactions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FaultController {
    /// The generated module's `DriveLoop`, as it runs on the robot.
    Generated,
    /// The generic reference MPC.
    Reference,
}

impl ControllerKind {
    /// The name printed beside the results (as given on the command line).
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Reference => "reference",
            ControllerKind::Baseline => "baseline",
            ControllerKind::Generated => "generated",
        }
    }

    /// The controller for `robot` with the tension limits of
    /// `controller_robot` (the same robot, perhaps with other limits: the
    /// generated module takes them at run time, as a firmware would).
    pub fn build(
        self,
        robot: &Robot,
        controller_robot: &Robot,
    ) -> Result<Box<dyn LoopController>, String> {
        Ok(match self {
            ControllerKind::Reference => Box::new(Controller::new(controller_robot.clone())),
            ControllerKind::Baseline => Box::new(Baseline::new(controller_robot.clone())),
            ControllerKind::Generated => {
                let mut controller = generated_controller(&robot.name).ok_or_else(|| {
                    format!("error: no generated controller named `{}` in generated/; add the description to robots/ and run `cdpr regen`", robot.name)
                })?;
                if controller_robot != robot {
                    controller
                        .set_tension_limits(controller_robot.tension_min, controller_robot.tension_max)
                        .map_err(|e| {
                            format!(
                                "error: the generated controller refused the tension limits [{}, {}] N: {e}",
                                controller_robot.tension_min, controller_robot.tension_max
                            )
                        })?;
                }
                controller
            }
        })
    }
}

impl FaultController {
    /// The name printed beside the results.
    pub fn name(self) -> &'static str {
        match self {
            FaultController::Generated => "generated",
            FaultController::Reference => "reference",
        }
    }

    /// The controller for `robot`.
    pub fn build(self, robot: &Robot) -> Result<Box<dyn LoopController>, String> {
        match self {
            FaultController::Generated => generated_drive_loop(&robot.name).ok_or_else(|| {
                format!("error: no generated controller named `{}` in generated/; run `cdpr regen` (or give --controller reference)", robot.name)
            }),
            FaultController::Reference => Ok(Box::new(Controller::new(robot.clone()))),
        }
    }
}
