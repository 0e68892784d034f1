//! The control loop around the plant: every control period the controller
//! sees the plant's sensors and the reference over its horizon, and the
//! plant receives its motor velocity commands.
//!
//! **Rates.** The MPC step and its tension loop run once per `mpc.dt`
//! (100 Hz on HRPCable); the plant integrates at its own step (5 kHz by
//! default) and its winches follow each command through their lag, which
//! stands for the drives' own, faster velocity loops.
//!
//! **Start-up.** Before the first step the encoders are calibrated as the
//! firmware's `DriveLoop::calibrate_at_home` does: with the platform resting
//! at home, the motor angles that give home's cable lengths under the
//! *measured* tensions become zero. The plant rests under its pretension
//! ([`crate::plant::Pretension`], by default not the controller's
//! optimum), so the first steps show the MPC moving the tensions to its own
//! distribution, smoothly because of the J_D term (k_Δu).

use crate::plant::{Plant, PlantParams, SensorReadings};
use crate::trajectory::Trajectory;
use cdpr_reference::controller::{Controller, Measurements, StepStatus};
use cdpr_reference::kinematics::spatial_pose;
use cdpr_reference::length_model::LengthModel;
use cdpr_reference::robot::{Motion, Robot};
use cdpr_reference::rotation::angle_rate_map;
use nalgebra::DVector;

/// Most control periods one run takes (2,000 s at 10 ms). A run keeps
/// about 1 KiB per period, so this bounds its memory near 200 MiB; a longer
/// run is cut here ([`steps_of`]), and `cdpr simulate` refuses one up front.
pub const MAX_STEPS: usize = 200_000;

/// The control periods of a run of `duration` s at `dt`: `duration / dt`
/// rounded, 0 for a non-finite or negative ratio, at most [`MAX_STEPS`].
pub fn steps_of(duration: f64, dt: f64) -> usize {
    let steps = (duration / dt).round();
    if steps.is_finite() && steps > 0.0 {
        steps.min(MAX_STEPS as f64) as usize
    } else {
        0
    }
}

/// What one control step gave back.
#[derive(Clone, Debug, PartialEq)]
pub struct StepRecord {
    /// τ_d, N.
    pub tension_setpoints: DVector<f64>,
    /// q̇_d, rad/s.
    pub motor_velocity_commands: DVector<f64>,
    /// The controller's forward-kinematics pose.
    pub estimated_pose: DVector<f64>,
    /// Status.
    pub status: StepStatus,
    /// QP iterations.
    pub qp_iterations: usize,
    /// The baseline's demanded wrench was infeasible and its tensions were clipped.
    pub clipped: bool,
    /// The drive glue rejected a reading this cycle (the controller was not stepped).
    pub sensor_fault: Option<String>,
    /// The drive glue has stopped the motors (a fault outlasted its hold time).
    pub stopped: bool,
    /// Wall time of the call, ns (set by the loop).
    pub step_time_ns: u64,
}

/// A controller the loop can drive: the reference, the generated code, a baseline.
pub trait LoopController {
    /// One control period.
    fn step(&mut self, sensors: &SensorReadings, reference: &DVector<f64>) -> StepRecord;

    /// Lower the tension limits at run time (the controllers' own
    /// `set_tension_limits`); Err says why not, in words.
    fn set_tension_limits(&mut self, lower: f64, upper: f64) -> Result<(), String> {
        let _ = (lower, upper);
        Err("this controller's tension limits cannot be changed at run time".into())
    }
}

impl LoopController for Controller {
    fn set_tension_limits(&mut self, lower: f64, upper: f64) -> Result<(), String> {
        Controller::set_tension_limits(self, lower, upper).map_err(|e| e.to_string())
    }

    fn step(&mut self, sensors: &SensorReadings, reference: &DVector<f64>) -> StepRecord {
        let out = Controller::step(
            self,
            &Measurements {
                motor_positions: sensors.motor_positions.clone(),
                motor_velocities: sensors.motor_velocities.clone(),
                tensions: sensors.tensions.clone(),
            },
            reference,
        );
        StepRecord {
            tension_setpoints: out.tension_setpoints,
            motor_velocity_commands: out.motor_velocity_commands,
            estimated_pose: out.pose,
            status: out.diagnostics.status,
            qp_iterations: out.diagnostics.qp_iterations,
            clipped: false,
            sensor_fault: None,
            stopped: false,
            step_time_ns: 0,
        }
    }
}

/// ω = S(ψ) ψ̇ for spatial robots (the twist's angular part); planar rates are already ω_z.
pub fn twist_of_rates(motion: Motion, pose: &DVector<f64>, rates: &DVector<f64>) -> DVector<f64> {
    match motion {
        Motion::Planar => rates.clone(),
        Motion::Spatial => {
            let (_, angles) = spatial_pose(motion, pose);
            let omega = angle_rate_map(&angles) * rates.fixed_rows::<3>(3);
            let mut twist = rates.clone();
            twist.fixed_rows_mut::<3>(3).copy_from(&omega);
            twist
        }
    }
}

/// One sample of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub time: f64,
    /// Desired pose.
    pub desired: DVector<f64>,
    /// The plant's true pose.
    pub actual: DVector<f64>,
    /// The plant's true tensions, N.
    pub plant_tensions: DVector<f64>,
    /// The measured tensions, N.
    pub measured_tensions: DVector<f64>,
    /// The controller's step.
    pub step: StepRecord,
}

/// Run `controller` on `plant` along `trajectory` (the controller's robot gives dt and h_p).
/// The run stops early when the plant diverges ([`Plant::diverged`] says when and why).
pub fn run(
    controller: &mut dyn LoopController,
    robot: &Robot,
    plant: &mut Plant,
    trajectory: &Trajectory,
) -> Vec<Sample> {
    run_for(controller, robot, plant, trajectory, trajectory.duration())
}

/// A sensor failure injected between the plant and the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorFailure {
    /// From this time on, s.
    pub at: f64,
    /// The cable whose load pin fails.
    pub cable: usize,
    /// How it fails.
    pub kind: FailureKind,
}

/// How a load pin fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailureKind {
    /// It reads NaN.
    NonFinite,
    /// It repeats the reading it had when it failed.
    Stuck,
}

/// [`run`] for the first `duration` s only.
pub fn run_for(
    controller: &mut dyn LoopController,
    robot: &Robot,
    plant: &mut Plant,
    trajectory: &Trajectory,
    duration: f64,
) -> Vec<Sample> {
    run_with_failures(controller, robot, plant, trajectory, duration, &[])
}

/// The reference controller of `robot` holding home for `seconds` on the
/// nominal plant ([`PlantParams::nominal`]): the largest position error, m
/// (∞ if the plant diverged).
pub fn hold_error(robot: &Robot, seconds: f64) -> f64 {
    let mut plant = Plant::at_home(robot, PlantParams::nominal(robot));
    let mut controller = Controller::new(robot.clone());
    let hold = Trajectory {
        start: robot.home.clone(),
        segments: vec![crate::trajectory::Segment {
            to: robot.home.clone(),
            duration: seconds,
            dwell: 0.0,
        }],
        payload: vec![],
    };
    let samples = run_for(&mut controller, robot, &mut plant, &hold, seconds);
    if plant.diverged().is_some() {
        return f64::INFINITY;
    }
    let dims = robot.motion.point_dim();
    samples
        .iter()
        .map(|s| (s.actual.rows(0, dims) - s.desired.rows(0, dims)).norm())
        .fold(0.0, f64::max)
}

/// [`run_for`] with load pins failing as `failures` say.
pub fn run_with_failures(
    controller: &mut dyn LoopController,
    robot: &Robot,
    plant: &mut Plant,
    trajectory: &Trajectory,
    duration: f64,
    failures: &[SensorFailure],
) -> Vec<Sample> {
    let mut stuck_values: Vec<Option<f64>> = vec![None; robot.cable_count()];
    let dt = robot.mpc.dt;
    let hp = robot.mpc.prediction_horizon;
    let steps = steps_of(duration.min(trajectory.duration()), dt);
    let mut events = trajectory.payload.clone();
    events.sort_by(|a, b| a.at.total_cmp(&b.at));
    let mut next_event = 0;
    // Grown as the run goes: a run that diverges early never holds the rest.
    let mut samples = Vec::with_capacity(steps.min(4096));
    let calibration = {
        let sensors = plant.sensors();
        let expected =
            LengthModel::new(robot).motor_positions_under(robot, &robot.home, &sensors.tensions);
        &sensors.motor_positions - expected
    };
    for k in 0..steps {
        if plant.diverged().is_some() {
            break;
        }
        let t = k as f64 * dt;
        while next_event < events.len() && events[next_event].at <= t {
            plant.add_payload_over(events[next_event].mass, events[next_event].ramp);
            next_event += 1;
        }
        let mut sensors = plant.sensors();
        sensors.motor_positions -= &calibration;
        let cables = sensors.tensions.len();
        for f in failures.iter().filter(|f| f.at <= t && f.cable < cables) {
            sensors.tensions[f.cable] = match f.kind {
                FailureKind::NonFinite => f64::NAN,
                FailureKind::Stuck => {
                    *stuck_values[f.cable].get_or_insert(sensors.tensions[f.cable])
                }
            };
        }
        let reference = trajectory.horizon(t, dt, hp, |p, r| twist_of_rates(robot.motion, p, r));
        let started = std::time::Instant::now();
        let mut step = controller.step(&sensors, &reference);
        step.step_time_ns = started.elapsed().as_nanos() as u64;
        plant.command_motor_velocities(&step.motor_velocity_commands);
        samples.push(Sample {
            time: t,
            desired: trajectory.sample(t).0,
            actual: plant.pose(),
            plant_tensions: plant.tensions(),
            measured_tensions: sensors.tensions,
            step,
        });
        plant.advance(dt);
    }
    samples
}
