//! The example firmware's main loop, on a host: the drive interface is
//! implemented over the simulated plant (`cdpr-simulator`), which stands in
//! for the winches, encoders and load pins. On the robot, `SimulatedDrives`
//! is replaced by the real drive bus; nothing else changes.
//!
//! `cargo run --release -- [--seconds S]` runs the pick-and-place trajectory
//! (or its first S seconds) and prints the tracking errors and tensions;
//! it exits 1 when the controller faulted or the errors are out of bounds.

use cdpr_firmware_example::robot;
use cdpr_simulator::{Plant, PlantParams, Segment, Trajectory};
use nalgebra::DVector;
use std::process::ExitCode;

/// The drives and load pins of the simulated robot, in drive units: encoder
/// counts (with an arbitrary mounting offset) and counts per second.
struct SimulatedDrives {
    plant: Plant,
    mount_offset: [f64; robot::CABLES],
}

impl robot::DriveInterface for SimulatedDrives {
    fn motor_positions(&mut self) -> Result<[f64; robot::CABLES], robot::ReadError> {
        let angles = self.plant.sensors().motor_positions;
        Ok(std::array::from_fn(|i| {
            self.mount_offset[i] + robot::DIRECTION[i] * angles[i] / robot::RADIANS_PER_UNIT
        }))
    }
    fn motor_velocities(&mut self) -> Result<[f64; robot::CABLES], robot::ReadError> {
        let rates = self.plant.sensors().motor_velocities;
        Ok(std::array::from_fn(|i| {
            robot::DIRECTION[i] * rates[i] / robot::RADIANS_PER_UNIT
        }))
    }
    fn tensions(&mut self) -> Result<[f64; robot::CABLES], robot::ReadError> {
        // A bus timeout would be `Err(robot::ReadError { code })` here.
        let t = self.plant.sensors().tensions;
        Ok(std::array::from_fn(|i| t[i]))
    }
    fn command_motor_velocities(&mut self, commands: &[f64; robot::CABLES]) {
        let rad_per_s = DVector::from_fn(robot::CABLES, |i, _| {
            robot::DIRECTION[i] * commands[i] * robot::RADIANS_PER_UNIT
        });
        self.plant.command_motor_velocities(&rad_per_s);
    }
}

/// Pick and place over the workspace, with some rotation.
fn pick_and_place(home: &[f64]) -> Trajectory {
    let pose = |v: [f64; 6]| DVector::from_row_slice(&v[..home.len()]);
    let seg = |to: [f64; 6], duration: f64| Segment {
        to: pose(to),
        duration,
        dwell: 0.5,
    };
    Trajectory {
        start: DVector::from_row_slice(home),
        segments: vec![
            seg([1.0, 0.4, 1.0, 0.0, 0.0, 0.1], 3.0),
            seg([1.0, 0.4, 1.4, 0.0, 0.0, 0.1], 2.0),
            seg([-1.0, -0.4, 1.4, 0.0, 0.0, -0.1], 4.0),
            seg([-1.0, -0.4, 1.0, 0.0, 0.0, -0.1], 2.0),
            seg([home[0], home[1], home[2], 0.0, 0.0, 0.0], 3.0),
        ],
        payload: vec![],
    }
}

fn main() -> ExitCode {
    let seconds: Option<f64> = std::env::args()
        .skip_while(|a| a != "--seconds")
        .nth(1)
        .and_then(|s| s.parse().ok());
    // The plant is built from the same description the controller was generated from.
    let description = concat!(env!("CARGO_MANIFEST_DIR"), "/robot.yaml");
    let plant_robot = match cdpr_codegen::check_file(description) {
        Ok(checked) => checked.robot,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let mut drives = SimulatedDrives {
        plant: Plant::at_home(&plant_robot, PlantParams::default()),
        mount_offset: std::array::from_fn(|i| 1000.0 * i as f64),
    };
    println!(
        "{}: {} cables, {} DOF, h_p = {}, h_c = {}, dt = {} s",
        robot::NAME,
        robot::CABLES,
        robot::DOF,
        robot::PREDICTION_HORIZON,
        robot::CONTROL_HORIZON,
        robot::DT
    );
    let mut drive_loop = robot::DriveLoop::new();
    if let Err(e) = drive_loop.calibrate_at_home(&mut drives) {
        eprintln!("calibration failed: {e:?}");
        return ExitCode::FAILURE;
    }
    let trajectory = pick_and_place(&robot::HOME);
    let duration = seconds
        .unwrap_or(trajectory.duration())
        .min(trajectory.duration());
    let steps = (duration / robot::DT).round() as usize;
    let (mut worst_position, mut worst_angle) = (0.0f64, 0.0f64);
    let (mut tension_low, mut tension_high) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut faults = 0;
    for k in 0..steps {
        let t = k as f64 * robot::DT;
        // Poses and pose rates at t + Δt … t + h_p Δt, as the trajectory generator has them.
        let reference = robot::sample_reference(t, |time| {
            let (p, v) = trajectory.sample(time);
            (std::array::from_fn(|i| p[i]), std::array::from_fn(|i| v[i]))
        });
        let report = drive_loop.cycle(&mut drives, &reference);
        if report.state != robot::DriveState::Running {
            faults += 1;
        }
        if let Some(step) = &report.step {
            for &tau in &step.tension_setpoints {
                tension_low = tension_low.min(tau);
                tension_high = tension_high.max(tau);
            }
        }
        drives.plant.advance(robot::DT);
        let error = drives.plant.pose() - trajectory.sample(t + robot::DT).0;
        let translation = if robot::DOF == 6 { 3 } else { 2 };
        worst_position = worst_position.max(error.rows(0, translation).norm());
        worst_angle = worst_angle.max(error.rows(translation, robot::DOF - translation).amax());
    }
    println!(
        "{:.1} s of pick and place: max position error {:.2} mm, max angle error {:.3} deg",
        duration,
        worst_position * 1e3,
        worst_angle.to_degrees()
    );
    println!(
        "commanded tensions in [{tension_low:.1}, {tension_high:.1}] N (limits [{}, {}] N), {faults} faulty cycles",
        robot::TENSION_MIN,
        robot::TENSION_MAX
    );
    let ok = faults == 0
        && worst_position < 0.02
        && tension_low >= robot::TENSION_MIN
        && tension_high <= robot::TENSION_MAX;
    if ok {
        ExitCode::SUCCESS
    } else {
        eprintln!("error: the loop did not stay in control");
        ExitCode::FAILURE
    }
}
