//! The generated drive glue of every robot: unit conversions, calibration,
//! the cycle, and the fault reaction (hold, then stop, then reset).

/// A drive that reports a platform at `pose` in the drive's own units: raw =
/// mount_offset + DIRECTION · q / RADIANS_PER_UNIT, q the motor angles of the pose.
macro_rules! fake_drive {
    ($g:ident) => {
        struct FakeDrive {
            pose: [f64; $g::DOF],
            mount_offset: [f64; $g::CABLES],
            motor_velocities: [f64; $g::CABLES],
            tensions: [f64; $g::CABLES],
            position_glitch: [f64; $g::CABLES],
            written: Option<[f64; $g::CABLES]>,
            /// Live load pins never repeat a reading bit for bit: flip the last
            /// bit of every other read (unless a test freezes them).
            frozen: bool,
            reads: u64,
            /// Reads fail with this code: 0 positions, 1 velocities, 2 tensions.
            failing: Option<u32>,
            failing_read: u8,
        }

        impl FakeDrive {
            fn motor_angles(&self) -> [f64; $g::CABLES] {
                $g::Controller::motor_positions_at(&self.pose)
            }
        }

        impl $g::DriveInterface for FakeDrive {
            fn motor_positions(&mut self) -> Result<[f64; $g::CABLES], $g::ReadError> {
                if let Some(code) = self.failing.filter(|_| self.failing_read == 0) {
                    return Err($g::ReadError { code });
                }
                let q = self.motor_angles();
                Ok(core::array::from_fn(|i| {
                    self.mount_offset[i]
                        + $g::DIRECTION[i] * q[i] / $g::RADIANS_PER_UNIT
                        + self.position_glitch[i]
                }))
            }
            fn motor_velocities(&mut self) -> Result<[f64; $g::CABLES], $g::ReadError> {
                if let Some(code) = self.failing.filter(|_| self.failing_read == 1) {
                    return Err($g::ReadError { code });
                }
                Ok(core::array::from_fn(|i| {
                    $g::DIRECTION[i] * self.motor_velocities[i] / $g::RADIANS_PER_UNIT
                }))
            }
            fn tensions(&mut self) -> Result<[f64; $g::CABLES], $g::ReadError> {
                if let Some(code) = self.failing.filter(|_| self.failing_read == 2) {
                    return Err($g::ReadError { code });
                }
                self.reads += 1;
                Ok(if self.frozen || self.reads % 2 == 0 {
                    self.tensions
                } else {
                    self.tensions.map(|t| f64::from_bits(t.to_bits() ^ 1))
                })
            }
            fn command_motor_velocities(&mut self, commands: &[f64; $g::CABLES]) {
                self.written = Some(*commands);
            }
        }
    };
}

macro_rules! drive_glue {
    ($module:ident, $file:literal) => {{
        use cdpr_generated::$module as g;
        fake_drive!(g);
        let name = $file;
        let mut drive = FakeDrive {
            pose: g::HOME,
            mount_offset: core::array::from_fn(|i| 1000.0 * i as f64 - 2500.0),
            motor_velocities: [0.0; g::CABLES],
            tensions: g::HOLD_TENSIONS,
            position_glitch: [0.0; g::CABLES],
            written: None,
            frozen: false,
            reads: 0,
            failing: None,
            failing_read: 0,
        };
        let mut hold = [[0.0; g::STATE_DIM]; g::PREDICTION_HORIZON];
        for row in hold.iter_mut() {
            row[..g::DOF].copy_from_slice(&g::HOME);
        }

        // Before calibration nothing moves.
        let mut lp = g::DriveLoop::new();
        let report = lp.cycle(&mut drive, &hold);
        assert_eq!(report.state, g::DriveState::Uncalibrated, "{name}");
        assert_eq!(drive.written, Some([0.0; g::CABLES]), "{name}");
        assert!(report.step.is_none());

        // Calibration refuses a broken encoder, then records the offsets at home.
        drive.position_glitch[0] = f64::NAN;
        assert_eq!(
            lp.calibrate_at_home(&mut drive),
            Err(g::CalibrationError::NonFinitePosition { cable: 0 }),
            "{name}"
        );
        drive.position_glitch[0] = 0.0;
        assert_eq!(
            lp.calibrate_at(&mut drive, &[f64::NAN; g::DOF]),
            Err(g::CalibrationError::InvalidPose)
        );
        // ... and a load pin it cannot read the stretch from.
        drive.tensions[g::CABLES - 1] = f64::NAN;
        assert_eq!(
            lp.calibrate_at_home(&mut drive),
            Err(g::CalibrationError::Tension {
                cable: (g::CABLES - 1) as u32
            }),
            "{name}"
        );
        drive.tensions[g::CABLES - 1] = g::TENSION_SENSOR_MAX * 2.0;
        assert!(lp.calibrate_at_home(&mut drive).is_err(), "{name}");
        drive.tensions = g::HOLD_TENSIONS;
        // Under other tensions than HOLD_TENSIONS the calibration accounts for
        // their stretch: the same raw positions then map to other motor angles.
        let under =
            g::Controller::motor_positions_under(&g::HOME, &g::HOLD_TENSIONS.map(|t| t + 50.0));
        let at = g::Controller::motor_positions_at(&g::HOME);
        assert!(
            g::CABLE_COMPLIANCE == 0.0 || under.iter().zip(at.iter()).all(|(u, a)| u < a),
            "{name}: more tension, more stretch, less cable paid out"
        );
        lp.calibrate_at_home(&mut drive).unwrap();
        assert_eq!(lp.state(), g::DriveState::Running);

        // Away from home, the loop gives exactly what the controller gives on
        // the same platform in controller units, and writes it back converted.
        let mut moved = g::HOME;
        moved[0] += 0.02;
        moved[1] -= 0.015;
        drive.pose = moved;
        drive.motor_velocities = core::array::from_fn(|i| 0.3 - 0.1 * i as f64);
        let mut direct = g::Controller::new();
        let expected = direct.step(
            &g::Measurements {
                motor_positions: g::Controller::motor_positions_at(&moved),
                motor_velocities: drive.motor_velocities,
                tensions: drive.tensions,
            },
            &hold,
        );
        let report = lp.cycle(&mut drive, &hold);
        let step = report.step.expect("stepped");
        assert_eq!(report.state, g::DriveState::Running, "{name}");
        assert_eq!(step.diagnostics.status, g::StepStatus::Ok, "{name}");
        for i in 0..g::DOF {
            assert!(
                (step.pose[i] - moved[i]).abs() < 1e-9,
                "{name}: pose {:?} vs {moved:?}",
                step.pose
            );
        }
        for i in 0..g::CABLES {
            assert!(
                (step.tension_setpoints[i] - expected.tension_setpoints[i]).abs() < 1e-9,
                "{name}"
            );
            let want = g::DIRECTION[i] * expected.motor_velocity_commands[i] / g::RADIANS_PER_UNIT;
            assert!(
                (report.commands[i] - want).abs() <= 1e-9 * (1.0 + want.abs()),
                "{name}: command {i}"
            );
            assert_eq!(drive.written.unwrap()[i], report.commands[i]);
            assert!(step.motor_velocity_commands[i].abs() <= g::MAX_MOTOR_VELOCITY);
        }

        // A load pin out of range: no step, the winches stand still, then a stop.
        let good_tension = drive.tensions[1];
        drive.tensions[1] = g::TENSION_SENSOR_MAX + 1.0;
        for cycle in 1..=g::FAULT_HOLD_CYCLES {
            let report = lp.cycle(&mut drive, &hold);
            assert_eq!(
                report.sensor_fault,
                Some(g::SensorFault::Tension { cable: 1 }),
                "{name}"
            );
            assert_eq!(
                report.state,
                g::DriveState::Holding { cycles: cycle },
                "{name}"
            );
            assert_eq!(report.commands, [0.0; g::CABLES]);
            assert!(report.step.is_none());
        }
        let report = lp.cycle(&mut drive, &hold);
        assert_eq!(report.state, g::DriveState::Stopped, "{name}");
        // Stopped is latched, even once the reading is good again.
        drive.tensions[1] = good_tension;
        let report = lp.cycle(&mut drive, &hold);
        assert_eq!(report.state, g::DriveState::Stopped, "{name}");
        assert_eq!(report.commands, [0.0; g::CABLES]);
        lp.reset();
        let report = lp.cycle(&mut drive, &hold);
        assert_eq!(report.state, g::DriveState::Running, "{name}");
        assert!(report.step.is_some());

        // A short fault is held, and one good cycle resumes control.
        drive.tensions[0] = f64::NAN;
        let report = lp.cycle(&mut drive, &hold);
        assert_eq!(
            report.sensor_fault,
            Some(g::SensorFault::Tension { cable: 0 })
        );
        drive.tensions[0] = good_tension;
        assert_eq!(lp.cycle(&mut drive, &hold).state, g::DriveState::Running);

        // An encoder that jumps keeps faulting until it comes back.
        drive.position_glitch[2] = 10.0 * 2.0 * g::MAX_MOTOR_VELOCITY * g::DT / g::RADIANS_PER_UNIT;
        for _ in 0..3 {
            let report = lp.cycle(&mut drive, &hold);
            assert_eq!(
                report.sensor_fault,
                Some(g::SensorFault::Position { cable: 2 }),
                "{name}"
            );
        }
        drive.position_glitch[2] = 0.0;
        assert_eq!(
            lp.cycle(&mut drive, &hold).state,
            g::DriveState::Running,
            "{name}"
        );

        // A velocity reading beyond what the motor can do.
        drive.motor_velocities[3] = 3.0 * g::MAX_MOTOR_VELOCITY;
        assert_eq!(
            lp.cycle(&mut drive, &hold).sensor_fault,
            Some(g::SensorFault::Velocity { cable: 3 })
        );
        drive.motor_velocities[3] = 0.0;
        assert_eq!(
            lp.cycle(&mut drive, &hold).state,
            g::DriveState::Running,
            "{name}"
        );

        // A load pin that repeats its reading bit for bit is stuck: after
        // STUCK_TENSION_CYCLES cycles the winches stand still.
        if g::STUCK_TENSION_CYCLES > 0 {
            drive.frozen = true;
            let mut first = None;
            for cycle in 0..=g::STUCK_TENSION_CYCLES + 1 {
                let report = lp.cycle(&mut drive, &hold);
                if let Some(g::SensorFault::TensionStuck { cable }) = report.sensor_fault {
                    first.get_or_insert(cycle);
                    assert_eq!(cable, 0, "{name}: the first stuck pin");
                    assert_eq!(report.commands, [0.0; g::CABLES]);
                }
            }
            assert_eq!(first, Some(g::STUCK_TENSION_CYCLES), "{name}");
            drive.frozen = false;
            lp.reset();
            let _ = lp.cycle(&mut drive, &hold);
            assert!(lp.cycle(&mut drive, &hold).sensor_fault.is_none(), "{name}");
        }

        // A read that fails (a bus timeout) is a sensor fault naming the read
        // and the firmware's code: no step, standing still, held, then stopped.
        for (which, reading) in [
            (0, g::Reading::MotorPositions),
            (1, g::Reading::MotorVelocities),
            (2, g::Reading::Tensions),
        ] {
            drive.failing = Some(40 + which as u32);
            drive.failing_read = which;
            for cycle in 1..=g::FAULT_HOLD_CYCLES + 1 {
                let report = lp.cycle(&mut drive, &hold);
                assert_eq!(
                    report.sensor_fault,
                    Some(g::SensorFault::ReadFailed {
                        reading,
                        error: g::ReadError {
                            code: 40 + which as u32
                        }
                    }),
                    "{name}"
                );
                assert!(report.step.is_none() && report.commands == [0.0; g::CABLES]);
                let expected = if cycle > g::FAULT_HOLD_CYCLES {
                    g::DriveState::Stopped
                } else {
                    g::DriveState::Holding { cycles: cycle }
                };
                assert_eq!(report.state, expected, "{name}: cycle {cycle}");
            }
            drive.failing = None;
            lp.reset();
            let _ = lp.cycle(&mut drive, &hold);
            assert_eq!(
                lp.cycle(&mut drive, &hold).state,
                g::DriveState::Running,
                "{name}"
            );
        }
        // Calibration refuses a failed read.
        drive.failing = Some(7);
        drive.failing_read = 2;
        assert_eq!(
            g::DriveLoop::new().calibrate_at_home(&mut drive),
            Err(g::CalibrationError::ReadFailed {
                reading: g::Reading::Tensions,
                error: g::ReadError { code: 7 }
            })
        );
        drive.failing = None;

        // A controller fault (a NaN in the reference) is the controller's own hold.
        let mut bad = hold;
        bad[0][0] = f64::NAN;
        let report = lp.cycle(&mut drive, &bad);
        let step = report.step.expect("stepped");
        assert_eq!(step.diagnostics.status, g::StepStatus::NonFiniteInput);
        assert_eq!(report.state, g::DriveState::Holding { cycles: 1 });
        assert_eq!(lp.cycle(&mut drive, &hold).state, g::DriveState::Running);
    }};
}

#[test]
fn drive_loop_converts_steps_and_reacts_to_faults() {
    cdpr_generated::for_each_robot!(drive_glue);
}
