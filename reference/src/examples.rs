//! A small robot built in code, for examples and doc tests (descriptions are
//! normally read from YAML by `cdpr-description`).

use crate::robot::*;
use nalgebra::{DVector, Matrix3, Vector3};

/// A vertical planar robot: 4 cables from the corners of a 2 m square frame
/// to the corners of a 0.2 m platform of 2 kg, each to the platform corner
/// above or below its own so that the cables also hold the rotation.
pub fn planar_robot() -> Robot {
    let corner = |x: f64, y: f64| Vector3::new(x, y, 0.0);
    let cables = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|&(x, y)| Cable {
            frame: corner(x, y),
            platform: corner(0.1 * x, -0.1 * y),
        })
        .collect();
    Robot {
        name: "planar_example".into(),
        motion: Motion::Planar,
        gravity: Vector3::new(0.0, -9.81, 0.0),
        mass: 2.0,
        center_of_mass: Vector3::zeros(),
        inertia: Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.02)),
        cables,
        tension_min: 5.0,
        tension_max: 100.0,
        home: DVector::zeros(3),
        mpc: MpcParams {
            dt: 0.01,
            prediction_horizon: 6,
            control_horizon: 3,
            move_blocking: 1,
            state_weights: vec![2e7, 2e7, 2e6, 1e-3, 1e-3, 1e-3],
            tension_weight: 3.3e-3,
            tension_rate_weight: 0.3,
            qp_max_iterations: 46,
            disturbance_gain: 0.0,
            previous_tension: PreviousTension::Commanded,
        },
        drives: DriveParams {
            drum_radius: 0.02,
            gear_ratio: 10.0,
            max_motor_velocity: 500.0,
            counts_per_revolution: None,
            direction: vec![1.0; 4],
            tension_sensor_range: [-20.0, 400.0],
            fault_hold_time: 0.5,
            cable_stiffness: None,
            cable_damping: None,
            cable_relaxation: None,
            stuck_tension_time: 0.25,
            timing: Default::default(),
        },
        tension_loop: TensionLoopParams {
            kp: 1e-3,
            ki: 1e-2,
            integral_limit: 50.0,
        },
        forward_kinematics: ForwardKinematicsParams {
            max_iterations: 30,
            tolerance: 1e-10,
            residual_limit: 0.01,
        },
    }
}
