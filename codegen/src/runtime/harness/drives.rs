//! The drive loop against a stand-in controller whose step's status the
//! test sets, on two cables: the reads, the unit conversions, the sensor
//! checks and the fault reaction, apart from any robot.

pub const QP_SIZE: usize = 2;
pub const CABLES: usize = 2;
pub const DOF: usize = 1;
pub const STATE_DIM: usize = 2;
pub const PREDICTION_HORIZON: usize = 1;
pub const DT: f64 = 0.01;
pub const HOME: [f64; DOF] = [0.5];
pub const MAX_MOTOR_VELOCITY: f64 = 10.0;
pub const CABLE_COMPLIANCE: f64 = 0.0;
pub const RADIANS_PER_UNIT: f64 = 0.001;
pub const DIRECTION: [f64; CABLES] = [1.0, -1.0];
pub const TENSION_SENSOR_MIN: f64 = 0.0;
pub const TENSION_SENSOR_MAX: f64 = 500.0;
pub const FAULT_HOLD_CYCLES: u32 = 3;
pub const STUCK_TENSION_CYCLES: u32 = 4;

thread_local! {
    /// The status the stand-in's step returns (per test thread).
    static STATUS: core::cell::Cell<StepStatus> = const { core::cell::Cell::new(StepStatus::Ok) };
}

/// Steps with the status the test sets; commands 1 rad/s on every cable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    pub(crate) steps: u32,
    pub(crate) last_pose: [f64; DOF],
    pub(crate) last_measurements: Option<Measurements>,
    pub(crate) forgotten: u32,
}

impl Controller {
    pub const fn new() -> Self {
        Controller {
            steps: 0,
            last_pose: [0.0; DOF],
            last_measurements: None,
            forgotten: 0,
        }
    }

    pub fn step(
        &mut self,
        measurements: &Measurements,
        _reference: &[[f64; STATE_DIM]; PREDICTION_HORIZON],
    ) -> StepOutput {
        self.steps += 1;
        self.last_measurements = Some(*measurements);
        StepOutput {
            tension_setpoints: [50.0; CABLES],
            motor_velocity_commands: [1.0; CABLES],
            mpc_twist: [0.0; DOF],
            pose: self.last_pose,
            twist: [0.0; DOF],
            diagnostics: Diagnostics {
                status: STATUS.with(|s| s.get()),
                qp_status: None,
                qp_iterations: 1,
                qp_gap: 0.0,
                active_set: [Bound::Free; QP_SIZE],
                fk_iterations: 1,
            },
        }
    }

    pub fn set_tension_limits(
        &mut self,
        _lower: f64,
        _upper: f64,
    ) -> Result<(), TensionLimitsError> {
        Ok(())
    }

    pub fn set_last_pose(&mut self, pose: [f64; DOF]) {
        self.last_pose = pose;
    }

    /// Counted, so that the drive loop's tests can see when it is called.
    pub fn forget_commands_in_flight(&mut self) {
        self.forgotten += 1;
    }

    /// Cable i is i + pose metres of motor angle, whatever the tension.
    pub fn motor_positions_under(pose: &[f64; DOF], _tensions: &[f64; CABLES]) -> [f64; CABLES] {
        core::array::from_fn(|i| i as f64 + pose[0])
    }
}

super::runtime! {
    types = "../types.rs",
    arrays = "../arrays.rs",
    drive_loop = "../drive_loop.rs",
}

/// A bus the test drives: raw readings, a failing read, the last commands.
#[cfg(test)]
pub struct Bus {
    pub positions: [f64; CABLES],
    pub velocities: [f64; CABLES],
    pub tensions: [f64; CABLES],
    pub fail_tensions: Option<u32>,
    pub commands: Option<[f64; CABLES]>,
}

#[cfg(test)]
impl DriveInterface for Bus {
    fn motor_positions(&mut self) -> Result<[f64; CABLES], ReadError> {
        Ok(self.positions)
    }
    fn motor_velocities(&mut self) -> Result<[f64; CABLES], ReadError> {
        Ok(self.velocities)
    }
    fn tensions(&mut self) -> Result<[f64; CABLES], ReadError> {
        match self.fail_tensions {
            Some(code) => Err(ReadError { code }),
            None => Ok(self.tensions),
        }
    }
    fn command_motor_velocities(&mut self, commands: &[f64; CABLES]) {
        self.commands = Some(*commands);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const REFERENCE: [[f64; STATE_DIM]; PREDICTION_HORIZON] = [[0.5, 0.0]];

    /// Calibrated at HOME with raw positions 100 and 200 counts and
    /// tensions that change every cycle (a live load pin is never constant).
    fn running() -> (DriveLoop, Bus) {
        let mut bus = Bus {
            positions: [100.0, 200.0],
            velocities: [0.0, 0.0],
            tensions: [50.0, 60.0],
            fail_tensions: None,
            commands: None,
        };
        let mut drive_loop = DriveLoop::new();
        assert_eq!(drive_loop.state(), DriveState::Uncalibrated);
        drive_loop.calibrate_at_home(&mut bus).unwrap();
        assert_eq!(drive_loop.state(), DriveState::Running);
        (drive_loop, bus)
    }

    fn live(bus: &mut Bus, k: usize) {
        bus.tensions = [50.0 + 0.01 * k as f64, 60.0 - 0.01 * k as f64];
    }

    #[test]
    fn readings_are_converted_and_commands_written_in_drive_units() {
        let (mut drive_loop, mut bus) = running();
        // Ten counts out on cable 1 (direction +1), ten in on cable 2 (−1).
        bus.positions = [110.0, 190.0];
        bus.velocities = [1000.0, -1000.0];
        let report = drive_loop.cycle(&mut bus, &REFERENCE);
        assert_eq!(report.state, DriveState::Running);
        let m = drive_loop.controller().last_measurements.unwrap();
        // q = d (raw − o) RADIANS_PER_UNIT, o making HOME's angles: i + 0.5.
        for (i, (&q, &v)) in m
            .motor_positions
            .iter()
            .zip(&m.motor_velocities)
            .enumerate()
        {
            assert!((q - (i as f64 + 0.5 + 0.01)).abs() < 1e-12, "{q}");
            assert!((v - 1.0).abs() < 1e-12, "{v}");
        }
        // 1 rad/s back in drive units, direction applied.
        assert_eq!(bus.commands, Some([1000.0, -1000.0]));
    }

    #[test]
    fn a_bad_load_pin_holds_then_stops_until_reset() {
        let (mut drive_loop, mut bus) = running();
        // Calibration forgets the corrections in flight (none has reached the drives).
        let calibrated = drive_loop.controller().forgotten;
        assert!(calibrated >= 1);
        bus.tensions = [f64::NAN, 60.0];
        for cycles in 1..=FAULT_HOLD_CYCLES + 1 {
            let report = drive_loop.cycle(&mut bus, &REFERENCE);
            // The motors got zero, not the controller's commands: forgotten each cycle.
            assert_eq!(drive_loop.controller().forgotten, calibrated + cycles);
            assert_eq!(report.sensor_fault, Some(SensorFault::Tension { cable: 0 }));
            assert!(
                report.step.is_none(),
                "the controller is not stepped on a sensor fault"
            );
            assert_eq!(bus.commands, Some([0.0, 0.0]));
            let expected = if cycles <= FAULT_HOLD_CYCLES {
                DriveState::Holding { cycles }
            } else {
                DriveState::Stopped
            };
            assert_eq!(report.state, expected);
        }
        // Good readings do not restart a stopped loop; reset does.
        live(&mut bus, 1);
        assert_eq!(
            drive_loop.cycle(&mut bus, &REFERENCE).state,
            DriveState::Stopped
        );
        let before = drive_loop.controller().forgotten;
        drive_loop.reset();
        assert_eq!(drive_loop.controller().forgotten, before + 1);
        live(&mut bus, 2);
        assert_eq!(
            drive_loop.cycle(&mut bus, &REFERENCE).state,
            DriveState::Running
        );
    }

    #[test]
    fn a_failed_read_names_the_reading_and_its_code() {
        let (mut drive_loop, mut bus) = running();
        bus.fail_tensions = Some(7);
        let report = drive_loop.cycle(&mut bus, &REFERENCE);
        assert_eq!(
            report.sensor_fault,
            Some(SensorFault::ReadFailed {
                reading: Reading::Tensions,
                error: ReadError { code: 7 }
            })
        );
        assert_eq!(report.state, DriveState::Holding { cycles: 1 });
        assert_eq!(bus.commands, Some([0.0, 0.0]));
    }

    #[test]
    fn a_load_pin_that_repeats_itself_is_stuck() {
        // The same reading bit for bit: the first cycle sets it, the next
        // STUCK_TENSION_CYCLES repeat it, and the last of those is the fault.
        let (mut drive_loop, mut bus) = running();
        for k in 0..STUCK_TENSION_CYCLES {
            assert_eq!(
                drive_loop.cycle(&mut bus, &REFERENCE).sensor_fault,
                None,
                "cycle {k}"
            );
        }
        assert_eq!(
            drive_loop.cycle(&mut bus, &REFERENCE).sensor_fault,
            Some(SensorFault::TensionStuck { cable: 0 })
        );
        let (mut drive_loop, mut bus) = running();
        for k in 0..3 * STUCK_TENSION_CYCLES as usize {
            live(&mut bus, k);
            assert_eq!(drive_loop.cycle(&mut bus, &REFERENCE).sensor_fault, None);
        }
    }

    #[test]
    fn an_encoder_jump_and_a_controller_fault_hold() {
        let (mut drive_loop, mut bus) = running();
        live(&mut bus, 1);
        drive_loop.cycle(&mut bus, &REFERENCE);
        // More than twice what the motor can turn in one period.
        bus.positions[1] += 1.0 + 2.0 * MAX_MOTOR_VELOCITY * DT / RADIANS_PER_UNIT;
        live(&mut bus, 2);
        let report = drive_loop.cycle(&mut bus, &REFERENCE);
        assert_eq!(
            report.sensor_fault,
            Some(SensorFault::Position { cable: 1 })
        );
        // A lasting jump keeps faulting: it is compared with the last good reading.
        live(&mut bus, 3);
        let report = drive_loop.cycle(&mut bus, &REFERENCE);
        assert_eq!(
            report.sensor_fault,
            Some(SensorFault::Position { cable: 1 })
        );
        // A controller that holds: stepped, its commands applied, the loop Holding;
        // back to Running on the first good step.
        let (mut drive_loop, mut bus) = running();
        STATUS.with(|s| s.set(StepStatus::ForwardKinematicsFailed));
        live(&mut bus, 3);
        let report = drive_loop.cycle(&mut bus, &REFERENCE);
        assert!(report.step.is_some());
        assert_eq!(report.state, DriveState::Holding { cycles: 1 });
        assert_eq!(bus.commands, Some([1000.0, -1000.0]));
        STATUS.with(|s| s.set(StepStatus::Ok));
        live(&mut bus, 4);
        assert_eq!(
            drive_loop.cycle(&mut bus, &REFERENCE).state,
            DriveState::Running
        );
    }
}
