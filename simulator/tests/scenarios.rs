//! Short versions of the paper's three experiments (section IV) in
//! simulation, for the MPC (reference and generated) and the baseline.
//!
//! What is asserted: the MPC never commands a tension outside its limits,
//! never faults, tracks pick-and-place within the paper's 4.5 mm and 0.3°,
//! and where the reduced limit makes the path infeasible it stays close while
//! the baseline, which clips its tensions after the fact, loses the platform.
//! The payload run stays within the paper's 0.14° and within 8 mm (the
//! paper's 6 mm is not met with the 12 ms delay HRPCable declares); the
//! same payload put on at once (payload-step) within 1.5 cm.

mod common;
use cdpr_reference::controller::Controller;
use cdpr_simulator::baseline::Baseline;
use cdpr_simulator::closed_loop::{run_for, LoopController};
use cdpr_simulator::generated::generated_controller;
use cdpr_simulator::scenarios::{scenario, summarize, Summary};
use cdpr_simulator::{Plant, PlantParams};
use common::hrpcable;

fn simulate(name: &str, which: &str, seconds: f64) -> Summary {
    let plant_robot = hrpcable();
    let sc = scenario(&plant_robot, name).unwrap();
    let robot = match sc.tension_max {
        Some(max) => plant_robot.with_tension_limits(plant_robot.tension_min, max),
        None => plant_robot.clone(),
    };
    let mut controller: Box<dyn LoopController> = match which {
        "reference" => Box::new(Controller::new(robot.clone())),
        "baseline" => Box::new(Baseline::new(robot.clone())),
        _ => match sc.tension_max {
            // The generated controller has its limits baked in.
            Some(_) => panic!("no generated controller for modified limits"),
            None => generated_controller(&robot.name).unwrap(),
        },
    };
    // The plant the description declares: its 12 ms actuation delay and
    // 10.6 ms load-pin filter included (FIDELITY.md).
    let mut plant = Plant::at_home(&plant_robot, PlantParams::nominal(&plant_robot));
    let samples = run_for(
        controller.as_mut(),
        &robot,
        &mut plant,
        &sc.trajectory,
        seconds,
    );
    let s = summarize(&samples, &robot);
    eprintln!("{name} / {which} ({seconds} s): {s:?}");
    s
}

#[test]
fn pick_and_place_stays_inside_the_limits() {
    // The first segment: 6 s out to x = 1.8 m and down 0.2 m.
    let mpc = simulate("pick-and-place", "reference", 6.0);
    assert_eq!(mpc.tension_limit_violations, 0);
    assert_eq!(mpc.fault_steps, 0);
    // The paper's experimental figures: 4.5 mm and 0.3°.
    assert!(mpc.max_translation_error_m < 0.0045, "{mpc:?}");
    assert!(mpc.max_orientation_error_deg < 0.3, "{mpc:?}");
    assert!(mpc.commanded_tension_min_n >= 100.0 && mpc.commanded_tension_max_n <= 400.0);
    // The generated controller in the same loop behaves the same.
    let generated = simulate("pick-and-place", "generated", 6.0);
    assert_eq!(generated.tension_limit_violations, 0);
    assert!((generated.max_translation_error_m - mpc.max_translation_error_m).abs() < 1e-4);
    assert_eq!(generated.qp_iterations_max, mpc.qp_iterations_max);
}

#[test]
fn reduced_limits_the_mpc_stays_close_the_baseline_does_not() {
    // The whole run (33 s, a couple of seconds here).
    let mpc = simulate("pick-and-place-reduced", "reference", 40.0);
    let baseline = simulate("pick-and-place-reduced", "baseline", 40.0);
    assert!(
        mpc.path_margin_min_n < 0.0,
        "the path should leave the reduced region"
    );
    assert_eq!(mpc.tension_limit_violations, 0);
    assert_eq!(mpc.fault_steps, 0);
    // The reduced limit is sized from the workspace: 265.8 N on HRPCable (the paper's 260 N).
    let reduced = scenario(&hrpcable(), "pick-and-place-reduced")
        .unwrap()
        .tension_max
        .unwrap();
    assert!((reduced - 265.8).abs() < 1.0, "{reduced}");
    assert!(mpc.commanded_tension_max_n <= reduced + 1e-6);
    assert!(baseline.clipped_steps > 0, "{baseline:?}");
    // The baseline loses the platform (it turns over); the MPC keeps it level.
    assert!(mpc.max_orientation_error_deg < 5.0, "{mpc:?}");
    assert!(
        baseline.max_orientation_error_deg > 10.0 * mpc.max_orientation_error_deg,
        "{baseline:?}"
    );
}

#[test]
fn payload_is_carried_within_the_papers_figures() {
    // Down, then up lifting 11.5 kg at 6 s (picked up over 0.2 s): 10 s of it.
    let mpc = simulate("payload", "reference", 10.0);
    assert_eq!(mpc.tension_limit_violations, 0);
    assert_eq!(mpc.fault_steps, 0);
    // The paper's experimental figures are 6 mm and 0.14°: the orientation
    // is within them, the translation at 7.2 mm with the declared delay and
    // filter and their compensation (4.6 mm without either; the
    // compensation's prediction from the set-points already given delays the
    // reaction to the unmodelled load, FIDELITY.md).
    assert!(mpc.max_translation_error_m < 0.008, "{mpc:?}");
    assert!(mpc.max_orientation_error_deg < 0.14, "{mpc:?}");
    let baseline = simulate("payload", "baseline", 10.0);
    assert!(
        baseline.max_translation_error_m > 2.0 * mpc.max_translation_error_m,
        "{baseline:?}"
    );
    // All 11.5 kg at once: harder than the paper's test; still no violation
    // and under control (12 mm on this plant, 8 mm without the delay).
    let step = simulate("payload-step", "reference", 10.0);
    assert_eq!(step.tension_limit_violations, 0);
    assert_eq!(step.fault_steps, 0);
    assert!(step.max_translation_error_m < 0.015, "{step:?}");
}

/// The plant starts under centred pretensions (about 250 N), not the MPC's
/// least-tension optimum: the MPC starts from what it measures and moves the
/// tensions down smoothly (J_D), while the platform stays put at home.
#[test]
fn start_up_moves_the_tensions_smoothly_to_the_optimum() {
    let robot = hrpcable();
    let rest = cdpr_simulator::Trajectory {
        start: robot.home.clone(),
        segments: vec![cdpr_simulator::Segment {
            to: robot.home.clone(),
            duration: 4.0,
            dwell: 0.0,
        }],
        payload: vec![],
    };
    let mut plant = Plant::at_home(&robot, PlantParams::default());
    let start = plant.tensions();
    let mut controller = Controller::new(robot.clone());
    let samples = run_for(&mut controller, &robot, &mut plant, &rest, 4.0);

    let first = &samples[0].step.tension_setpoints;
    let last = &samples.last().unwrap().step.tension_setpoints;
    let largest_jump = samples
        .windows(2)
        .map(|w| (&w[1].step.tension_setpoints - &w[0].step.tension_setpoints).amax())
        .fold(0.0, f64::max);
    let optimum = cdpr_reference::distribution::holding_tensions(&robot, &robot.home).unwrap();
    eprintln!(
        "start {start:.1}\nfirst τ_d {first:.1}\nafter 1 s {last:.1}\noptimum {optimum:.1}\nlargest step change {largest_jump:.2} N"
    );
    assert!(
        (first - &start).amax() < 5.0,
        "the first set-point starts from the measured tensions"
    );
    assert!(
        start.sum() - optimum.sum() > 300.0,
        "the pretension is far from the optimum"
    );
    // K_U = 1e-4 against k_Δu = 0.3: about 25 N/s, most of the way in 4 s.
    assert!(
        (last - &optimum).norm() < 0.5 * (&start - &optimum).norm(),
        "moved at least half of the way"
    );
    assert!(largest_jump < 5.0, "smoothly: {largest_jump} N in one step");
    let s = summarize(&samples, &robot);
    assert!(s.max_translation_error_m < 0.001, "{s:?}");
}
