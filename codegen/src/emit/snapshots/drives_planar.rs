// Snapshot of what `drives` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// Motor radians per drive unit (the drives report radians).
pub const RADIANS_PER_UNIT: f64 = 1.0;

/// Per cable, +1 where a positive drive reading pays the cable out, −1 where it reels it in.
pub const DIRECTION: [f64; CABLES] = [1.0, 1.0, 1.0, 1.0];

/// Load-pin readings below this are sensor faults, N.
pub const TENSION_SENSOR_MIN: f64 = -20.0;

/// Load-pin readings above this are sensor faults, N.
pub const TENSION_SENSOR_MAX: f64 = 400.0;

/// Consecutive faulty cycles held before the motors stop (fault_hold_time / DT, rounded up).
pub const FAULT_HOLD_CYCLES: u32 = 50;

/// A load pin that repeats its reading bit for bit this many consecutive
/// cycles is stuck (stuck_tension_time / DT, rounded up; 0: never).
pub const STUCK_TENSION_CYCLES: u32 = 25;

/// A read of the drives or load pins that failed (a bus timeout, a bad
/// checksum, a drive in fault): `code` is the firmware's own, passed
/// through to the `SensorFault` so that a log can say which.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadError {
    /// The firmware's error code.
    pub code: u32,
}

/// Which of the three reads of a cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reading {
    /// `DriveInterface::motor_positions`.
    MotorPositions,
    /// `DriveInterface::motor_velocities`.
    MotorVelocities,
    /// `DriveInterface::tensions`.
    Tensions,
}

/// What the firmware implements over its drives and load pins, in the
/// drives' own units (see RADIANS_PER_UNIT and DIRECTION). A read that
/// fails returns `Err`: the cycle then reacts as to any sensor fault
/// (`SensorFault::ReadFailed`: zero velocity, `Holding`, and `Stopped`
/// after FAULT_HOLD_CYCLES), rather than feeding the controller a guess.
pub trait DriveInterface {
    /// Motor positions as the encoders report them.
    fn motor_positions(&mut self) -> Result<[f64; CABLES], ReadError>;

    /// Motor velocities, drive units per second.
    fn motor_velocities(&mut self) -> Result<[f64; CABLES], ReadError>;

    /// Load-pin tensions, N.
    fn tensions(&mut self) -> Result<[f64; CABLES], ReadError>;

    /// Write the motor velocity set-points, drive units per second.
    fn command_motor_velocities(&mut self, commands: &[f64; CABLES]);
}

/// Where the drive loop stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveState {
    /// No calibration yet: the motors are commanded to stand still.
    Uncalibrated,
    /// The MPC is in control.
    Running,
    /// A fault is being held for `cycles` consecutive cycles.
    Holding {
        /// Consecutive faulty cycles so far.
        cycles: u32,
    },
    /// A fault outlasted FAULT_HOLD_CYCLES: zero velocity until `reset`.
    Stopped,
}

/// A drive or load-pin reading the controller was not given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorFault {
    /// A load pin read outside [TENSION_SENSOR_MIN, TENSION_SENSOR_MAX] or not finite.
    Tension {
        /// The cable.
        cable: u32,
    },
    /// An encoder position was not finite, or jumped by more than the motor can move in one period.
    Position {
        /// The cable.
        cable: u32,
    },
    /// A motor velocity was not finite or above twice MAX_MOTOR_VELOCITY.
    Velocity {
        /// The cable.
        cable: u32,
    },
    /// A load pin repeated its reading bit for bit for STUCK_TENSION_CYCLES cycles:
    /// a live load pin is never that quiet, a dead one is.
    TensionStuck {
        /// The cable.
        cable: u32,
    },
    /// A read returned `Err` (the first of the cycle's three that did).
    ReadFailed {
        /// Which read.
        reading: Reading,
        /// Its error.
        error: ReadError,
    },
}

/// Why calibration was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CalibrationError {
    /// An encoder reading was not finite.
    NonFinitePosition {
        /// The cable.
        cable: u32,
    },
    /// The pose given is not a finite pose of this robot.
    InvalidPose,
    /// A load pin read outside [TENSION_SENSOR_MIN, TENSION_SENSOR_MAX] or not finite.
    Tension {
        /// The cable.
        cable: u32,
    },
    /// A read returned `Err`.
    ReadFailed {
        /// Which read.
        reading: Reading,
        /// Its error.
        error: ReadError,
    },
}

/// What one cycle did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleReport {
    /// The state after the cycle.
    pub state: DriveState,
    /// The sensor fault found this cycle, if any (the controller was then not stepped).
    pub sensor_fault: Option<SensorFault>,
    /// The controller's output, when it was stepped.
    pub step: Option<StepOutput>,
    /// The velocity commands written, drive units per second.
    pub commands: [f64; CABLES],
}

/// Reads the drives, steps the controller and writes the commands, once per DT.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveLoop {
    controller: Controller,
    offsets: [f64; CABLES],
    last_positions: Option<[f64; CABLES]>,
    state: DriveState,
    last_tensions: [f64; CABLES],
    unchanged_cycles: [u32; CABLES],
}

impl Default for DriveLoop {
    fn default() -> Self {
        Self::new()
    }
}

impl DriveLoop {
    /// An uncalibrated loop around a fresh controller.
    pub const fn new() -> Self {
        DriveLoop {
            controller: Controller::new(),
            offsets: [0.0; CABLES],
            last_positions: None,
            state: DriveState::Uncalibrated,
            last_tensions: [f64::NAN; CABLES],
            unchanged_cycles: [0; CABLES],
        }
    }

    /// The state.
    pub fn state(&self) -> DriveState {
        self.state
    }

    /// The controller inside.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// Record the encoder offsets with the platform resting at HOME (the
    /// cables' stretch from the load pins).
    pub fn calibrate_at_home<D: DriveInterface>(
        &mut self,
        drives: &mut D,
    ) -> Result<(), CalibrationError> {
        self.calibrate_at(drives, &HOME)
    }

    /// Record the encoder offsets with the platform resting at a known `pose`
    /// (also the forward kinematics' first guess).
    pub fn calibrate_at<D: DriveInterface>(
        &mut self,
        drives: &mut D,
        pose: &[f64; DOF],
    ) -> Result<(), CalibrationError> {
        if !all_finite(pose) {
            return Err(CalibrationError::InvalidPose);
        }
        let raw = drives
            .motor_positions()
            .map_err(|error| CalibrationError::ReadFailed {
                reading: Reading::MotorPositions,
                error,
            })?;
        // Under the measured tensions: the cables' stretch at calibration is whatever the pretension is.
        let tensions = drives
            .tensions()
            .map_err(|error| CalibrationError::ReadFailed {
                reading: Reading::Tensions,
                error,
            })?;
        for (i, &t) in tensions.iter().enumerate() {
            if !(TENSION_SENSOR_MIN..=TENSION_SENSOR_MAX).contains(&t) {
                return Err(CalibrationError::Tension {
                    cable: i as u32,
                });
            }
        }
        let expected = Controller::motor_positions_under(pose, &tensions);
        if !all_finite(&expected) {
            return Err(CalibrationError::InvalidPose);
        }
        let mut offsets = [0.0; CABLES];
        for (i, ((o, &r), (&q, &d))) in offsets
            .iter_mut()
            .zip(raw.iter())
            .zip(expected.iter().zip(DIRECTION.iter()))
            .enumerate()
        {
            if !r.is_finite() {
                return Err(CalibrationError::NonFinitePosition {
                    cable: i as u32,
                });
            }
            // q = d (raw − o) k  ⇒  o = raw − d q / k (d = ±1).
            *o = r - d * q / RADIANS_PER_UNIT;
        }
        self.offsets = offsets;
        self.controller.set_last_pose(*pose);
        self.controller.forget_commands_in_flight();
        self.last_positions = None;
        self.state = DriveState::Running;
        Ok(())
    }

    /// Leave `Stopped` (after the cause is cleared) and resume control.
    pub fn reset(&mut self) {
        if self.state == DriveState::Stopped {
            self.state = DriveState::Running;
            self.last_positions = None;
            self.controller.forget_commands_in_flight();
        }
    }

    /// One control period: read, check, step, write. `reference` is Y_d.
    pub fn cycle<D: DriveInterface>(
        &mut self,
        drives: &mut D,
        reference: &[[f64; STATE_DIM]; PREDICTION_HORIZON],
    ) -> CycleReport {
        // All three reads every cycle, whatever the state, so that a drive sees a steady bus.
        let raw_positions = drives.motor_positions();
        let raw_velocities = drives.motor_velocities();
        let tensions = drives.tensions();
        if matches!(self.state, DriveState::Uncalibrated | DriveState::Stopped) {
            return self.write(drives, None, None, [0.0; CABLES]);
        }
        let (raw_positions, raw_velocities, tensions) = match (
            raw_positions,
            raw_velocities,
            tensions,
        ) {
            (Ok(p), Ok(v), Ok(t)) => (p, v, t),
            (Err(error), _, _) => {
                return self.read_failed(drives, Reading::MotorPositions, error);
            }
            (_, Err(error), _) => {
                return self.read_failed(drives, Reading::MotorVelocities, error);
            }
            (_, _, Err(error)) => {
                return self.read_failed(drives, Reading::Tensions, error);
            }
        };
        let mut measurements = Measurements {
            motor_positions: [0.0; CABLES],
            motor_velocities: [0.0; CABLES],
            tensions,
        };
        for (((q, v), (&r, &rv)), (&o, &d)) in measurements
            .motor_positions
            .iter_mut()
            .zip(measurements.motor_velocities.iter_mut())
            .zip(raw_positions.iter().zip(raw_velocities.iter()))
            .zip(self.offsets.iter().zip(DIRECTION.iter()))
        {
            *q = d * (r - o) * RADIANS_PER_UNIT;
            *v = d * rv * RADIANS_PER_UNIT;
        }
        let stuck = self.stuck_tension(&tensions);
        let fault = sensor_fault(&measurements, self.last_positions.as_ref()).or(stuck);
        // A jumped encoder stays compared with its last good reading, so
        // that a lasting jump keeps faulting instead of being accepted.
        if !matches!(fault, Some(SensorFault::Position { .. })) {
            self.last_positions = Some(measurements.motor_positions);
        }
        if let Some(fault) = fault {
            self.fault_cycle();
            // The motors get zero, not the controller's last commands.
            self.controller.forget_commands_in_flight();
            return self.write(drives, Some(fault), None, [0.0; CABLES]);
        }
        let output = self.controller.step(&measurements, reference);
        if output.diagnostics.status.is_fault() {
            self.fault_cycle();
        } else {
            self.state = DriveState::Running;
        }
        let commands = if self.state == DriveState::Stopped {
            self.controller.forget_commands_in_flight();
            [0.0; CABLES]
        } else {
            output.motor_velocity_commands
        };
        self.write(drives, None, Some(output), commands)
    }

    /// Count the cycles each load pin repeats its reading; the first stuck one.
    fn stuck_tension(&mut self, tensions: &[f64; CABLES]) -> Option<SensorFault> {
        let mut stuck = None;
        for (i, ((count, last), &t)) in self
            .unchanged_cycles
            .iter_mut()
            .zip(self.last_tensions.iter_mut())
            .zip(tensions.iter())
            .enumerate()
        {
            *count = if t.to_bits() == last.to_bits() {
                count.saturating_add(1)
            } else {
                0
            };
            *last = t;
            if STUCK_TENSION_CYCLES > 0 && *count >= STUCK_TENSION_CYCLES
                && stuck.is_none()
            {
                stuck = Some(SensorFault::TensionStuck {
                    cable: i as u32,
                });
            }
        }
        stuck
    }

    /// A read returned `Err`: the sensor-fault reaction, naming the read.
    fn read_failed<D: DriveInterface>(
        &mut self,
        drives: &mut D,
        reading: Reading,
        error: ReadError,
    ) -> CycleReport {
        self.fault_cycle();
        self.write(
            drives,
            Some(SensorFault::ReadFailed {
                reading,
                error,
            }),
            None,
            [0.0; CABLES],
        )
    }

    fn fault_cycle(&mut self) {
        let cycles = match self.state {
            DriveState::Holding { cycles } => cycles.saturating_add(1),
            _ => 1,
        };
        self.state = if cycles > FAULT_HOLD_CYCLES {
            DriveState::Stopped
        } else {
            DriveState::Holding { cycles }
        };
    }

    /// Convert q̇_d (rad/s, clamped to ±MAX_MOTOR_VELOCITY) to drive units and write it.
    fn write<D: DriveInterface>(
        &mut self,
        drives: &mut D,
        sensor_fault: Option<SensorFault>,
        step: Option<StepOutput>,
        velocities: [f64; CABLES],
    ) -> CycleReport {
        let mut commands = [0.0; CABLES];
        for ((c, &v), &d) in commands
            .iter_mut()
            .zip(velocities.iter())
            .zip(DIRECTION.iter())
        {
            *c = d * clamp(v, -MAX_MOTOR_VELOCITY, MAX_MOTOR_VELOCITY)
                / RADIANS_PER_UNIT;
        }
        drives.command_motor_velocities(&commands);
        CycleReport {
            state: self.state,
            sensor_fault,
            step,
            commands,
        }
    }
}

/// The first reading that is out of range, in controller units.
fn sensor_fault(
    m: &Measurements,
    last_positions: Option<&[f64; CABLES]>,
) -> Option<SensorFault> {
    let max_jump = 2.0 * MAX_MOTOR_VELOCITY * DT;
    for (i, (&t, (&q, &v))) in m
        .tensions
        .iter()
        .zip(m.motor_positions.iter().zip(m.motor_velocities.iter()))
        .enumerate()
    {
        let cable = i as u32;
        if !(t >= TENSION_SENSOR_MIN && t <= TENSION_SENSOR_MAX) {
            return Some(SensorFault::Tension { cable });
        }
        let jumped = last_positions
            .and_then(|last| last.get(i))
            .is_some_and(|&p| !(libm::fabs(q - p) <= max_jump));
        if !q.is_finite() || jumped {
            return Some(SensorFault::Position { cable });
        }
        if !(libm::fabs(v) <= 2.0 * MAX_MOTOR_VELOCITY) {
            return Some(SensorFault::Velocity { cable });
        }
    }
    None
}

impl DriveLoop {
    /// `Controller::set_tension_limits` of the controller inside.
    pub fn set_tension_limits(
        &mut self,
        lower: f64,
        upper: f64,
    ) -> Result<(), TensionLimitsError> {
        self.controller.set_tension_limits(lower, upper)
    }
}
