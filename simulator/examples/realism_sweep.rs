//! Each hardware effect alone (on top of what the description declares),
//! then all together with model error, on a robot's experiments (reference
//! MPC and baseline): which effect costs what. Names on the command line
//! after the robot pick cases.
//!
//! `cargo run --release -p cdpr-simulator --example realism_sweep -- robots/hrpcable.yaml`

use cdpr_reference::controller::Controller;
use cdpr_simulator::baseline::Baseline;
use cdpr_simulator::closed_loop::{run, LoopController};
use cdpr_simulator::model_error::{realistic_plant, ModelError};
use cdpr_simulator::plant::Hardware;
use cdpr_simulator::scenarios::{scenario_sized, sizing, summarize};
use cdpr_simulator::{integration, Plant, PlantParams};

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or("robots/hrpcable.yaml".into());
    let robot = cdpr_description::check_file(&path).unwrap().robot;
    let sized = sizing(&robot);
    let which: Vec<String> = std::env::args().skip(2).collect();
    for (label, hardware, error) in cases(&robot) {
        if which.is_empty() || which.iter().any(|w| w == label) {
            run_case(&robot, &sized, label, hardware, &error);
        }
    }
}

/// Each effect alone, the model errors alone, then everything.
fn cases(robot: &cdpr_reference::robot::Robot) -> Vec<(&'static str, Hardware, ModelError)> {
    let typical = Hardware::typical();
    // Every case starts from the plant the description declares (its delay
    // and load-pin filter, which the controller compensates).
    let declared = Hardware::declared(&robot.drives, robot.mpc.dt);
    let only = |f: &dyn Fn(&mut Hardware)| {
        let mut h = declared.clone();
        f(&mut h);
        h
    };
    let typical_error = ModelError::typical();
    let cases: Vec<(&'static str, Hardware, ModelError)> = vec![
        ("exact", declared.clone(), ModelError::NONE),
        (
            "no delay",
            only(&|h| {
                h.delay_periods = 0;
                h.delay_extra = 0.0
            }),
            ModelError::NONE,
        ),
        (
            "delay",
            only(&|h| {
                h.delay_periods = typical.delay_periods;
                h.delay_extra = typical.delay_extra
            }),
            ModelError::NONE,
        ),
        (
            "drives",
            only(&|h| h.drive = typical.drive),
            ModelError::NONE,
        ),
        (
            "creep",
            only(&|h| h.relaxation = typical.relaxation),
            ModelError::NONE,
        ),
        (
            "fast creep",
            only(&|h| h.relaxation[0] = typical.relaxation[0]),
            ModelError::NONE,
        ),
        (
            "slow creep",
            only(&|h| h.relaxation[1] = typical.relaxation[1]),
            ModelError::NONE,
        ),
        (
            "pulleys",
            only(&|h| h.pulley_radius = typical.pulley_radius),
            ModelError::NONE,
        ),
        (
            "pin bias",
            only(&|h| h.load_pin_bias = typical.load_pin_bias),
            ModelError::NONE,
        ),
        (
            "pin filter",
            only(&|h| h.load_pin_filter = typical.load_pin_filter),
            ModelError::NONE,
        ),
        ("model error", declared.clone(), typical_error.clone()),
        (
            "EA error",
            declared.clone(),
            ModelError {
                cable_stiffness: typical_error.cable_stiffness,
                ..ModelError::NONE
            },
        ),
        (
            "geometry error",
            declared.clone(),
            ModelError {
                mass: 0.0,
                inertia: 0.0,
                cable_stiffness: 0.0,
                ..typical_error.clone()
            },
        ),
        (
            "drum error",
            declared.clone(),
            ModelError {
                drum_radius: typical_error.drum_radius,
                seed: typical_error.seed,
                ..ModelError::NONE
            },
        ),
        (
            "homing error",
            declared.clone(),
            ModelError {
                home: typical_error.home,
                seed: typical_error.seed,
                ..ModelError::NONE
            },
        ),
        (
            "anchor error",
            declared.clone(),
            ModelError {
                frame_points: typical_error.frame_points,
                platform_points: typical_error.platform_points,
                center_of_mass: typical_error.center_of_mass,
                seed: typical_error.seed,
                ..ModelError::NONE
            },
        ),
        (
            "mass error",
            declared.clone(),
            ModelError {
                mass: typical_error.mass,
                inertia: typical_error.inertia,
                ..ModelError::NONE
            },
        ),
        ("all", typical.clone(), typical_error.clone()),
    ];
    cases
}

/// One case's experiments with the reference MPC and the baseline, a line each.
fn run_case(
    robot: &cdpr_reference::robot::Robot,
    sized: &cdpr_simulator::scenarios::Sizing,
    label: &str,
    hardware: Hardware,
    error: &ModelError,
) {
    let setup = realistic_plant(robot, &PlantParams::nominal(robot), hardware, error);
    let params = integration::with_integration_step(
        &setup.robot,
        setup.params.clone(),
        None,
        robot.mpc.dt / 1e4,
    )
    .unwrap();
    for name in ["pick-and-place", "payload", "pick-and-place-reduced"] {
        let sc = scenario_sized(robot, name, sized);
        let limits = match sc.tension_max {
            Some(m) => robot.with_tension_limits(robot.tension_min, m),
            None => robot.clone(),
        };
        for ctl in ["mpc", "baseline"] {
            let mut c: Box<dyn LoopController> = if ctl == "mpc" {
                Box::new(Controller::new(limits.clone()))
            } else {
                Box::new(Baseline::new(limits.clone()))
            };
            let mut plant = Plant::at_home(&setup.robot, params.clone());
            let samples = run(c.as_mut(), &limits, &mut plant, &sc.trajectory);
            let s = summarize(&samples, &limits);
            println!("{label:<12} {name:<24} {ctl:<9} TE {:8.2} mm  OE {:7.3}°  viol {:4} faults {:4} qpmax {:3} plant τ [{:6.1},{:6.1}] div {:?}",
                s.max_translation_error_m * 1e3, s.max_orientation_error_deg, s.tension_limit_violations, s.fault_steps, s.qp_iterations_max, s.plant_tension_min_n, s.plant_tension_max_n, plant.diverged().map(|d| d.0));
        }
    }
}
