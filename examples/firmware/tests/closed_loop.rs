//! The firmware's own generated controller in closed loop on the simulated
//! plant (`cdpr-simulator`), through the firmware's whole `DriveLoop`: how a
//! firmware crate tests its robot without this repository's tools.

// The module again, local to this test crate, so that it may implement the
// simulator's `LoopController` (the orphan rule).
mod robot {
    include!(concat!(env!("OUT_DIR"), "/robot.rs"));
}
cdpr_simulator::impl_loop_controller!(robot);

fn description() -> cdpr_reference::robot::Robot {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/robot.yaml");
    cdpr_codegen::check_file(path)
        .unwrap_or_else(|e| panic!("{e}"))
        .robot
}

#[test]
fn pick_and_place_is_tracked_within_the_limits() {
    let robot = description();
    let mut drive_loop = robot::DriveLoop::new();
    let run = cdpr_simulator::run_scenario(&robot, &mut drive_loop, "pick-and-place").unwrap();
    let s = &run.summary;
    assert_eq!(s.fault_steps, 0, "{s:?}");
    assert_eq!(s.tension_limit_violations, 0, "{s:?}");
    assert!(s.max_translation_error_m < 0.005, "{s:?}");
}

/// The paper's reduced-limit experiment, the limits lowered at run time.
#[test]
fn lowered_limits_are_kept_and_a_limit_too_low_is_refused() {
    let robot = description();
    let mut drive_loop = robot::DriveLoop::new();
    let run = cdpr_simulator::run_scenario(&robot, &mut drive_loop, "pick-and-place-reduced").unwrap();
    let limit = run.scenario.tension_max.unwrap();
    assert!(limit < robot::TENSION_MAX);
    assert_eq!(drive_loop.controller().tension_limits(), (robot::TENSION_MIN, limit));
    assert!(run.summary.commanded_tension_max_n <= limit);
    assert_eq!(run.summary.tension_limit_violations, 0);
    assert_eq!(
        robot::DriveLoop::new().set_tension_limits(robot::TENSION_MIN, robot::TENSION_MIN + 1.0),
        Err(robot::TensionLimitsError::CannotHold)
    );
}
