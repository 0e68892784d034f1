//! The macro expands to the same controller as the golden files of `generated/`.

mod hrpcable {
    cdpr_macros::controller!("../robots/hrpcable.yaml");
}

mod gantry8 {
    cdpr_macros::controller!("../robots/gantry8.yaml");
}

macro_rules! same_controller {
    ($expanded:ident, $golden:ident) => {{
        use cdpr_generated::$golden as golden;
        assert_eq!($expanded::NAME, golden::NAME);
        assert_eq!($expanded::QP_SIZE, golden::QP_SIZE);
        assert_eq!($expanded::HOME_LENGTHS, golden::HOME_LENGTHS);
        assert_eq!($expanded::HOLD_TENSIONS, golden::HOLD_TENSIONS);
        let mut ours = $expanded::Controller::new();
        let mut theirs = golden::Controller::new();
        for k in 0..200 {
            let t = k as f64 * 0.01;
            let mut pose = golden::HOME;
            pose[0] += 0.1 * (0.7 * t).sin();
            pose[2] += 0.05 * (1.1 * t).sin();
            let positions = golden::Controller::motor_positions_at(&pose);
            let mut reference = [[0.0; golden::STATE_DIM]; golden::PREDICTION_HORIZON];
            for row in reference.iter_mut() {
                row[..golden::DOF].copy_from_slice(&pose);
            }
            let a = ours.step(
                &$expanded::Measurements {
                    motor_positions: positions,
                    motor_velocities: [0.0; golden::CABLES],
                    tensions: golden::HOLD_TENSIONS,
                },
                &reference,
            );
            let b = theirs.step(
                &golden::Measurements {
                    motor_positions: positions,
                    motor_velocities: [0.0; golden::CABLES],
                    tensions: golden::HOLD_TENSIONS,
                },
                &reference,
            );
            // The same code on the same inputs: bit for bit.
            assert_eq!(a.tension_setpoints, b.tension_setpoints, "step {k}");
            assert_eq!(
                a.motor_velocity_commands, b.motor_velocity_commands,
                "step {k}"
            );
            assert_eq!(a.pose, b.pose, "step {k}");
            assert_eq!(
                format!("{:?}", a.diagnostics),
                format!("{:?}", b.diagnostics)
            );
        }
    }};
}

#[test]
fn expansion_equals_the_golden_module() {
    same_controller!(hrpcable, hrpcable);
    same_controller!(gantry8, gantry8);
}
