//! The inner cable-tension loop (section III-B).
//!
//! The winches are velocity controlled. In cable-length units, with the
//! tension error e = τ_d − τ (more tension wanted ⇒ reel in ⇒ shorter cable):
//!
//! ```text
//! l̇_ff  = −Wᵀ ẋ_MPC                       (inverse differential kinematics)
//! l̇_cmd = l̇_ff − k_p e − k_i ∫ e dt        (|∫ e dt| ≤ integral_limit: anti-windup)
//! q̇_d   = l̇_cmd · gear_ratio / drum_radius  (clamped to ±max_motor_velocity)
//! ```
//!
//! This is the paper's PI with feed-forward, q̇_d = P e + I ∫ e + q̇_ff, with
//! P = −k_p G/r and I = −k_i G/r.

use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// State of the tension loop: the integral of the tension error per cable.
#[derive(Clone, Debug, PartialEq)]
pub struct TensionLoop {
    /// ∫ (τ_d − τ) dt, N s.
    pub integral: DVector<f64>,
}

impl TensionLoop {
    /// A loop with zero integral for `cables` cables.
    pub fn new(cables: usize) -> Self {
        TensionLoop {
            integral: DVector::zeros(cables),
        }
    }

    /// One update of period `dt`: motor velocity commands, rad/s.
    pub fn update(
        &mut self,
        robot: &Robot,
        tension_setpoints: &DVector<f64>,
        measured_tensions: &DVector<f64>,
        wrench_matrix: &DMatrix<f64>,
        mpc_twist: &DVector<f64>,
        dt: f64,
    ) -> DVector<f64> {
        let gains = &robot.tension_loop;
        let per_radian = robot.drives.length_per_motor_radian();
        let limit = robot.drives.max_motor_velocity;
        let feed_forward = -(wrench_matrix.transpose() * mpc_twist);
        let error = tension_setpoints - measured_tensions;
        DVector::from_fn(robot.cable_count(), |i, _| {
            self.integral[i] = (self.integral[i] + error[i] * dt)
                .clamp(-gains.integral_limit, gains.integral_limit);
            let rate = feed_forward[i] - gains.kp * error[i] - gains.ki * self.integral[i];
            (rate / per_radian).clamp(-limit, limit)
        })
    }
}
