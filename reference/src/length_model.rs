//! Cable lengths from what the drives and load pins report (see
//! [`crate::robot::DriveParams`]):
//!
//! ```text
//! τ_h  = the tension distribution at home (the calibration's tensions)
//! L(0) = l(home) / (1 + τ_h/EA)               paid out at motor angle zero
//! l    = (L(0) + (r/G) q) (1 + τ/EA)          l̇ = (r/G) q̇ (1 + τ/EA)
//! ```
//!
//! (1 + τ/EA = 1 for inextensible cables). One model serves the controller,
//! the baseline, the generator (its literals) and the tests.

use crate::distribution::holding_tensions;
use crate::kinematics::cable_lengths;
use crate::robot::Robot;
use nalgebra::DVector;

/// The calibration of a robot's cable lengths.
#[derive(Clone, Debug, PartialEq)]
pub struct LengthModel {
    /// τ_h: the tension distribution at home (the limits' midpoint should
    /// none exist), N. Also what a controller holds before its first step.
    pub hold_tensions: DVector<f64>,
    /// L(0): cable paid out at motor angle zero, m.
    pub unstretched_home: DVector<f64>,
}

impl LengthModel {
    /// The calibration at `robot.home`.
    pub fn new(robot: &Robot) -> Self {
        let midpoint = 0.5 * (robot.tension_min + robot.tension_max);
        let hold_tensions = holding_tensions(robot, &robot.home)
            .unwrap_or_else(|| DVector::from_element(robot.cable_count(), midpoint));
        let home = cable_lengths(robot, &robot.home);
        let unstretched_home = DVector::from_fn(home.len(), |i, _| {
            home[i] / robot.drives.stretch(hold_tensions[i])
        });
        LengthModel {
            hold_tensions,
            unstretched_home,
        }
    }

    /// L = L(0) + (r/G) q: the cables' unstretched lengths at motor angles q.
    pub fn unstretched(&self, robot: &Robot, motor_positions: &DVector<f64>) -> DVector<f64> {
        &self.unstretched_home + motor_positions * robot.drives.length_per_motor_radian()
    }

    /// Lengths and length rates from the unstretched lengths L (at the
    /// motor angles: [`LengthModel::unstretched`]), motor velocities and the
    /// tensions that stretch the cables (the measured ones, or their
    /// elastic part under a declared relaxation: [`crate::estimation`]).
    pub fn lengths_and_rates(
        robot: &Robot,
        unstretched: &DVector<f64>,
        motor_velocities: &DVector<f64>,
        tensions: &DVector<f64>,
    ) -> (DVector<f64>, DVector<f64>) {
        let per_radian = robot.drives.length_per_motor_radian();
        let stretch = tensions.map(|t| robot.drives.stretch(t));
        let lengths = unstretched.component_mul(&stretch);
        let rates = (motor_velocities * per_radian).component_mul(&stretch);
        (lengths, rates)
    }

    /// Motor angles at which the cables have the lengths of `pose` under τ_h.
    pub fn motor_positions_at(&self, robot: &Robot, pose: &DVector<f64>) -> DVector<f64> {
        self.motor_positions_under(robot, pose, &self.hold_tensions)
    }

    /// Motor angles at which the cables have the lengths of `pose` under
    /// `tensions`: what an encoder calibration at a known pose records from
    /// the measured tensions, whatever the pretension.
    pub fn motor_positions_under(
        &self,
        robot: &Robot,
        pose: &DVector<f64>,
        tensions: &DVector<f64>,
    ) -> DVector<f64> {
        let drives = &robot.drives;
        let lengths = cable_lengths(robot, pose);
        DVector::from_fn(lengths.len(), |i, _| {
            (lengths[i] / drives.stretch(tensions[i]) - self.unstretched_home[i])
                / drives.length_per_motor_radian()
        })
    }
}
