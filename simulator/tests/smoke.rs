//! The reference MPC in closed loop on the plant: a short motion of HRPCable.

mod common;
use cdpr_reference::controller::Controller;
use cdpr_simulator::closed_loop::run;
use cdpr_simulator::{Plant, PlantParams, Segment, Trajectory};
use common::hrpcable;
use nalgebra::DVector;

#[test]
fn reference_controller_tracks_a_short_motion() {
    let robot = hrpcable();
    let mut plant = Plant::at_home(&robot, PlantParams::default());
    let mut controller = Controller::new(robot.clone());
    let to = DVector::from_vec(vec![0.5, 0.2, 1.4, 0.05, 0.0, 0.1]);
    let traj = Trajectory {
        start: robot.home.clone(),
        segments: vec![
            Segment {
                to,
                duration: 3.0,
                dwell: 1.0,
            },
            Segment {
                to: robot.home.clone(),
                duration: 3.0,
                dwell: 1.0,
            },
        ],
        payload: vec![],
    };
    let samples = run(&mut controller, &robot, &mut plant, &traj);
    let mut worst = 0.0f64;
    let mut worst_angle = 0.0f64;
    for s in &samples {
        let e = &s.actual - &s.desired;
        worst = worst.max(e.rows(0, 3).norm());
        worst_angle = worst_angle.max(e.rows(3, 3).amax());
        assert!(s
            .step
            .tension_setpoints
            .iter()
            .all(|t| *t >= robot.tension_min - 1e-9 && *t <= robot.tension_max + 1e-9));
    }
    eprintln!(
        "max translation error {:.2} mm, max angle error {:.3} deg",
        worst * 1e3,
        worst_angle.to_degrees()
    );
    for s in samples.iter().step_by(50) {
        eprintln!(
            "t {:.2} err {:.2} mm est {:.2} mm status {:?} it {} tau {:.0?} cmd {:.0?}",
            s.time,
            (&s.actual - &s.desired).rows(0, 3).norm() * 1e3,
            (&s.actual - &s.step.estimated_pose).rows(0, 3).norm() * 1e3,
            s.step.status,
            s.step.qp_iterations,
            s.plant_tensions.as_slice(),
            s.step.tension_setpoints.as_slice()
        );
    }
    // Within the paper's experimental figure (4.5 mm); stretch is in the length model.
    assert!(
        worst < 0.0045,
        "max translation error {:.2} mm",
        worst * 1e3
    );
    assert!(worst_angle.to_degrees() < 0.3);
}
