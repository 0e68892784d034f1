//! The classical controller the MPC is compared with: computed torque with
//! a Cartesian PID, then a separate tension distribution, then the same
//! tension loop (and the same pose and twist estimates as the MPC).
//!
//! ```text
//! e = x_d − x (angles: ω-space via S(ψ)),   ė = ẋ_d − ẋ
//! ẍ_cmd = ẍ_d + K_d ė + K_p e + K_i ∫e
//! w     = M(x) ẍ_cmd + C(x, ẋ)ẋ − g(x)                  (eq. 1 solved for W τ)
//! τ_d   = argmin Σ τ²  s.t.  W τ = w,  τ_min ≤ τ ≤ τ_max
//! ```
//!
//! When no tension inside the limits produces w, τ_d is the feasible vector
//! whose wrench is nearest to w and the step is counted as *clipped*: the
//! tension limits are then enforced after the fact, which is what the paper's
//! MPC avoids by putting them in its QP. The gains give a critically damped
//! error of natural frequency `bandwidth` (K_p = ω², K_d = 2ω, K_i = ω³/10).

use crate::closed_loop::{LoopController, StepRecord};
use crate::plant::SensorReadings;
use cdpr_reference::controller::StepStatus;
use cdpr_reference::distribution::{nearest_tensions, tension_distribution};
use cdpr_reference::dynamics::platform_dynamics;
use cdpr_reference::estimation::{cable_estimate, CableEstimate};
use cdpr_reference::forward_kinematics::{forward_kinematics, twist_from_length_rates};
use cdpr_reference::kinematics::wrench_matrix;
use cdpr_reference::length_model::LengthModel;
use cdpr_reference::robot::Robot;
use cdpr_reference::tension_loop::TensionLoop;
use nalgebra::DVector;

/// Computed torque + PID + tension distribution.
#[derive(Clone, Debug)]
pub struct Baseline {
    robot: Robot,
    /// The MPC's length model, so that both controllers see the same pose.
    length_model: LengthModel,
    last_pose: DVector<f64>,
    integral: DVector<f64>,
    last_setpoints: Option<DVector<f64>>,
    tension_loop: TensionLoop,
    /// The MPC's stretch-rate filter state, so that both see the same twist.
    elastic_tensions: Option<DVector<f64>>,
    /// The MPC's relaxation state (σ, last tensions), so that both see the same pose.
    relaxation: Option<(DVector<f64>, DVector<f64>)>,
    bandwidth: f64,
    /// Steps whose demanded wrench no tension inside the limits could produce.
    pub clipped_steps: usize,
}

impl Baseline {
    /// A baseline for `robot` at rest at home, with a 2 Hz error bandwidth.
    pub fn new(robot: Robot) -> Self {
        Baseline {
            length_model: LengthModel::new(&robot),
            last_pose: robot.home.clone(),
            integral: DVector::zeros(robot.dof()),
            last_setpoints: None,
            tension_loop: TensionLoop::for_robot(&robot),
            elastic_tensions: None,
            relaxation: None,
            bandwidth: 2.0 * std::f64::consts::PI * 2.0,
            clipped_steps: 0,
            robot,
        }
    }

    fn hold(&self, status: StepStatus) -> StepRecord {
        let m = self.robot.cable_count();
        let midpoint = 0.5 * (self.robot.tension_min + self.robot.tension_max);
        StepRecord {
            tension_setpoints: self
                .last_setpoints
                .clone()
                .unwrap_or_else(|| DVector::from_element(m, midpoint)),
            motor_velocity_commands: DVector::zeros(m),
            estimated_pose: self.last_pose.clone(),
            status,
            qp_iterations: 0,
            clipped: false,
            sensor_fault: None,
            stopped: false,
            step_time_ns: 0,
        }
    }
}

impl LoopController for Baseline {
    fn step(&mut self, sensors: &SensorReadings, reference: &DVector<f64>) -> StepRecord {
        let robot = &self.robot;
        let (n, dt) = (robot.dof(), robot.mpc.dt);
        let finite = sensors
            .motor_positions
            .iter()
            .chain(sensors.motor_velocities.iter())
            .chain(sensors.tensions.iter())
            .chain(reference.iter())
            .all(|v| v.is_finite());
        if !finite {
            return self.hold(StepStatus::NonFiniteInput);
        }
        let CableEstimate {
            lengths,
            rates,
            relaxation,
            elastic,
        } = cable_estimate(
            robot,
            &self.length_model,
            self.relaxation.as_ref(),
            self.elastic_tensions.as_ref(),
            &sensors.motor_positions,
            &sensors.motor_velocities,
            &sensors.tensions,
        );
        self.elastic_tensions = elastic;
        let Ok(fk) = forward_kinematics(robot, &lengths, &self.last_pose) else {
            return self.hold(StepStatus::ForwardKinematicsFailed);
        };
        // Kept once the pose is found, as the MPC keeps it once its step succeeds.
        self.relaxation = relaxation.map(|sigma| (sigma, sensors.tensions.clone()));
        let pose = fk.pose;
        let Some(twist) = twist_from_length_rates(robot, &pose, &rates) else {
            return self.hold(StepStatus::ForwardKinematicsFailed);
        };
        // The reference's first two samples: pose and twist at t + Δt, and the
        // twist at t + 2Δt for the feed-forward acceleration.
        let desired = reference.rows(0, n).into_owned();
        let desired_twist = reference.rows(n, n).into_owned();
        let next_twist = if reference.len() >= 4 * n {
            reference.rows(3 * n, n).into_owned()
        } else {
            desired_twist.clone()
        };
        let desired_accel = (&next_twist - &desired_twist) / dt;
        let mut error = &desired - &pose;
        if n == 6 {
            // Angle errors to angular-velocity space.
            let (_, angles) = cdpr_reference::kinematics::spatial_pose(robot.motion, &pose);
            let s = cdpr_reference::rotation::angle_rate_map(&angles);
            let angular = s * error.fixed_rows::<3>(3);
            error.fixed_rows_mut::<3>(3).copy_from(&angular);
        }
        let w = self.bandwidth;
        self.integral += &error * dt;
        let accel = desired_accel
            + (&desired_twist - &twist) * (2.0 * w)
            + &error * (w * w)
            + &self.integral * (w * w * w / 10.0);
        let dynamics = platform_dynamics(robot, &pose, &twist);
        let wrench = &dynamics.mass_matrix * accel + &dynamics.coriolis - &dynamics.gravity;
        let wm = wrench_matrix(robot, &pose);
        let (setpoints, clipped) =
            match tension_distribution(&wm, &wrench, robot.tension_min, robot.tension_max) {
                Some(tau) => (tau, false),
                None => (
                    nearest_tensions(&wm, &wrench, robot.tension_min, robot.tension_max),
                    true,
                ),
            };
        if clipped {
            self.clipped_steps += 1;
        }
        let commands = self.tension_loop.update(
            robot,
            &setpoints,
            &sensors.tensions,
            &wm,
            &desired_twist,
            dt,
            robot
                .drives
                .cable_stiffness
                .map(|ea| lengths.map(|l| ea / l.max(1e-9)))
                .as_ref(),
        );
        self.last_pose = pose.clone();
        self.last_setpoints = Some(setpoints.clone());
        StepRecord {
            tension_setpoints: setpoints,
            motor_velocity_commands: commands,
            estimated_pose: pose,
            status: StepStatus::Ok,
            qp_iterations: 0,
            clipped,
            sensor_fault: None,
            stopped: false,
            step_time_ns: 0,
        }
    }
}
