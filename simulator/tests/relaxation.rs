//! The cables' relaxation in the controller's length model
//! (`drives.relaxation_fraction`, `cdpr_reference::estimation`): on the
//! realistic plant (creep and hysteresis) with cables 25 % stiffer than the
//! description says, the controller that models the fast relaxation keeps
//! its pose estimate on the path; the same controller with a static cable
//! model oscillates (FIDELITY.md: the stretch it adds to the pose from the
//! measured tensions is larger than the platform's motion).

mod common;
use cdpr_reference::controller::Controller;
use cdpr_reference::robot::Robot;
use cdpr_simulator::closed_loop::run_for;
use cdpr_simulator::model_error::{realistic_plant, ModelError};
use cdpr_simulator::plant::Hardware;
use cdpr_simulator::scenarios::{scenario, summarize, Summary};
use cdpr_simulator::{integration, Plant, PlantParams};
use common::hrpcable;

/// The first 8 s of pick-and-place on `robot`'s realistic plant with only
/// the EA error (+25 %) of the model error.
fn run(robot: &Robot, controller_robot: &Robot) -> Summary {
    // The first seed that draws the plant's cables stiffer than described.
    let error = (1..100)
        .map(|seed| ModelError {
            cable_stiffness: 0.25,
            seed,
            ..ModelError::NONE
        })
        .find(|e| e.apply(robot).cable_stiffness_factor > 1.2)
        .unwrap();
    let setup = realistic_plant(
        robot,
        &PlantParams::nominal(robot),
        Hardware::typical(),
        &error,
    );
    let params = integration::with_integration_step(
        &setup.robot,
        setup.params.clone(),
        None,
        robot.mpc.dt / 1e4,
    )
    .unwrap();
    let sc = scenario(robot, "pick-and-place").unwrap();
    let mut plant = Plant::at_home(&setup.robot, params);
    let mut controller = Controller::new(controller_robot.clone());
    let samples = run_for(
        &mut controller,
        controller_robot,
        &mut plant,
        &sc.trajectory,
        8.0,
    );
    assert!(plant.diverged().is_none());
    let s = summarize(&samples, controller_robot);
    assert_eq!(s.tension_limit_violations, 0);
    s
}

#[test]
fn the_relaxation_keeps_the_estimate_when_the_cables_are_stiffer_than_described() {
    let robot = hrpcable();
    assert!(robot.drives.cable_relaxation.is_some());
    let modelled = run(&robot, &robot);
    let mut static_cables = robot.clone();
    static_cables.drives.cable_relaxation = None;
    let unmodelled = run(&robot, &static_cables);
    eprintln!(
        "with the relaxation: estimate {:.2} mm, OE {:.3}°; without: {:.2} mm, {:.3}°",
        modelled.max_estimated_translation_error_m * 1e3,
        modelled.max_orientation_error_deg,
        unmodelled.max_estimated_translation_error_m * 1e3,
        unmodelled.max_orientation_error_deg
    );
    // Measured: 1.14 mm, 0.126° against 12.47 mm, 0.340°.
    assert!(
        modelled.max_estimated_translation_error_m < 0.0025,
        "{:.2} mm",
        modelled.max_estimated_translation_error_m * 1e3
    );
    assert!(modelled.max_orientation_error_deg < 0.2);
    assert!(
        unmodelled.max_estimated_translation_error_m
            > 4.0 * modelled.max_estimated_translation_error_m
    );
}
