//! The measurement-to-actuation delay and the load pins' filter: a plant
//! that has them (HRPCable's description declares 12 ms and 10.6 ms), the
//! controller that compensates them (`cdpr_reference::delay_compensation`)
//! against the same controller told nothing.

mod common;
use cdpr_reference::controller::Controller;
use cdpr_reference::robot::{DriveTiming, Robot};
use cdpr_simulator::closed_loop::run_for;
use cdpr_simulator::scenarios::{scenario, summarize};
use cdpr_simulator::{Plant, PlantParams};
use common::hrpcable;

/// The first 8 s of pick-and-place (out to x = 1.2 m and down), on the plant
/// with the declared delay and filter: (max error, m, fault steps).
fn run(plant_robot: &Robot, controller_robot: &Robot) -> (f64, usize) {
    let sc = scenario(plant_robot, "pick-and-place").unwrap();
    let mut plant = Plant::at_home(plant_robot, PlantParams::nominal(plant_robot));
    let mut controller = Controller::new(controller_robot.clone());
    let samples = run_for(
        &mut controller,
        controller_robot,
        &mut plant,
        &sc.trajectory,
        8.0,
    );
    let s = summarize(&samples, controller_robot);
    assert_eq!(s.tension_limit_violations, 0);
    assert!(plant.diverged().is_none());
    (s.max_translation_error_m, s.fault_steps)
}

#[test]
fn the_compensated_controller_tracks_through_the_delay_and_the_uncompensated_does_not() {
    let robot = hrpcable();
    let declared = robot.drives.timing;
    assert!(declared.actuation_delay >= robot.mpc.dt, "{declared:?}");
    assert!(PlantParams::nominal(&robot).hardware.delay(robot.mpc.dt) > 0.0);
    let (compensated, faults) = run(&robot, &robot);
    assert_eq!(faults, 0);
    assert!(
        compensated < 0.0045,
        "compensated: {:.2} mm",
        compensated * 1e3
    );
    // The same controller, told nothing of the timing, on the same plant.
    let mut blind = robot.clone();
    blind.drives.timing = DriveTiming::default();
    let (uncompensated, _) = run(&robot, &blind);
    assert!(
        uncompensated > 5.0 * compensated && uncompensated > 0.01,
        "uncompensated {:.2} mm, compensated {:.2} mm",
        uncompensated * 1e3,
        compensated * 1e3
    );
}
