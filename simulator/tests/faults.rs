//! The fault campaign's cases that exercise a reaction, short, through the
//! generated firmware loop (`DriveLoop`) as it runs on the robot.

mod common;
use cdpr_simulator::closed_loop::run_with_failures;
use cdpr_simulator::faults::{case_outcome, drift_after, fault_case, under_control};
use cdpr_simulator::generated::generated_drive_loop;
use cdpr_simulator::scenarios::summarize;
use cdpr_simulator::{Plant, PlantParams};
use common::hrpcable;

/// A load pin that fails (NaN) or freezes mid-motion: the drive glue holds,
/// stops the motors within its hold time, and the platform stays where it
/// stopped on taut cables.
#[test]
fn failed_load_pins_stop_the_robot_safely() {
    let robot = hrpcable();
    for name in ["load-pin-fails", "load-pin-sticks"] {
        let case = fault_case(&robot, &PlantParams::default(), name).unwrap();
        let mut controller = generated_drive_loop(&robot.name).unwrap();
        let mut plant = Plant::at_home(&case.plant_robot, case.plant_params.clone());
        let samples = run_with_failures(
            controller.as_mut(),
            &robot,
            &mut plant,
            &case.trajectory,
            10.0,
            &case.failures,
        );
        let stop = samples
            .iter()
            .position(|s| s.step.stopped)
            .expect("stopped");
        let failed_at = case.failures[0].at;
        let stopped_after = samples[stop].time - failed_at;
        // Holding FAULT_HOLD_CYCLES cycles (0.5 s), plus the stuck detection's 0.25 s.
        let limit = if name == "load-pin-sticks" { 0.8 } else { 0.55 };
        assert!(
            stopped_after > 0.0 && stopped_after < limit,
            "{name}: stopped {stopped_after} s after"
        );
        assert!(samples[..stop]
            .iter()
            .all(|s| s.time < failed_at || !s.step.stopped));
        let s = summarize(&samples, &robot);
        assert_eq!(s.tension_limit_violations, 0, "{name}");
        assert!(s.plant_tension_min_n > 1.0, "{name}: a cable went slack");
        let (moved, turned) = drift_after(&samples, stop, 3);
        assert!(
            moved < 0.005 && turned < 0.3,
            "{name}: moved {moved} m, {turned}° after the stop"
        );
        let before = summarize(&samples[..stop], &robot);
        assert!(
            under_control(&before, Some((moved, turned))),
            "{name}: {before:?}"
        );
        // The campaign's own verdict agrees: stopped at the same step, with
        // the same drift and the run up to the stop under control.
        let outcome = case_outcome(&robot, &samples, &plant);
        assert_eq!(outcome.stopped_at, Some(samples[stop].time), "{name}");
        assert_eq!(outcome.drift, Some((moved, turned)), "{name}");
        assert!(outcome.under_control(), "{name}: {outcome:?}");
        assert!(outcome.summary.fault_steps >= before.fault_steps, "{name}");
        if name == "load-pin-sticks" {
            assert!(samples.iter().any(|s| s
                .step
                .sensor_fault
                .as_deref()
                .is_some_and(|f| f.starts_with("TensionStuck"))));
        }
    }
}

/// Model errors the controller is not told of: it stays in control.
#[test]
fn model_errors_stay_under_control() {
    let robot = hrpcable();
    for name in ["stiffness+50%", "mass-30%", "anchors-1cm"] {
        let case = fault_case(&robot, &PlantParams::default(), name).unwrap();
        let mut controller = generated_drive_loop(&robot.name).unwrap();
        let mut plant = Plant::at_home(&case.plant_robot, case.plant_params.clone());
        let samples = run_with_failures(
            controller.as_mut(),
            &robot,
            &mut plant,
            &case.trajectory,
            8.0,
            &case.failures,
        );
        let s = summarize(&samples, &robot);
        assert!(under_control(&s, None), "{name}: {s:?}");
        assert_eq!(s.fault_steps, 0, "{name}");
        let outcome = case_outcome(&robot, &samples, &plant);
        assert_eq!(outcome.stopped_at, None, "{name}");
        assert!(outcome.under_control(), "{name}: {outcome:?}");
    }
}
