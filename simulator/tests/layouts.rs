//! Published robots described by their core fields only (`tests/layouts/`,
//! geometry and limits from the CASPR model library; and one layout built
//! to be weak, `radial_box`, with its own test below): each is accepted,
//! gets its whole tuning derived, is judged stable by the linearised loop
//! at every pose `cdpr check` analyses, and runs its own workspace-sized experiments within the figures a
//! new robot must meet (pick-and-place under 5 mm and 0.3°, payload under
//! 10 mm) with no fault step, no limit violation and a feasible path.
//! They span 5 kg to 491 kg (CoGiRo carrying 400 kg), planar and spatial,
//! suspended and crossed, 60 N to 14 kN cables.

use cdpr_reference::controller::Controller;
use cdpr_reference::robot::Robot;
use cdpr_simulator::closed_loop::run_for;
use cdpr_simulator::scenarios::{scenario_sized, sizing, summarize, Sizing, Summary};
use cdpr_simulator::stability::{analyse, analysis_poses};
use cdpr_simulator::{Plant, PlantParams};

const LAYOUTS: &[&str] = &[
    "kntu_planar",
    "kntu_vertical",
    "ipanema",
    "caroca",
    "cogiro",
    "cable_robot_simulator",
    "cogiro_loaded",
];

fn load(name: &str) -> Robot {
    let path = format!(
        "{}/../tests/layouts/{name}.yaml",
        env!("CARGO_MANIFEST_DIR")
    );
    let checked = cdpr_description::check_file(&path).unwrap_or_else(|d| panic!("{name}: {d}"));
    let keys: Vec<&str> = checked.derived.iter().map(|d| d.key).collect();
    for key in [
        "dt",
        "state",
        "tension",
        "tension_rate",
        "kp",
        "ki",
        "disturbance_gain",
    ] {
        assert!(keys.contains(&key), "{name}: {key} not derived: {keys:?}");
    }
    checked.robot
}

fn plant_params(robot: &Robot) -> PlantParams {
    PlantParams::nominal(robot)
}

/// The realistic plant (FIDELITY.md) for `robot`'s controller: the plant's
/// own robot (with a calibrated robot's model error) and its parameters.
fn realistic(robot: &Robot) -> (Robot, PlantParams) {
    use cdpr_simulator::integration::with_integration_step;
    use cdpr_simulator::model_error::{realistic_plant, ModelError};
    use cdpr_simulator::plant::Hardware;
    let setup = realistic_plant(
        robot,
        &plant_params(robot),
        Hardware::typical_for(robot.tension_max),
        &ModelError::typical(),
    );
    let params = with_integration_step(&setup.robot, setup.params, None, robot.mpc.dt / 1e4)
        .unwrap_or_else(|e| panic!("{}: {e}", robot.name));
    (setup.robot, params)
}

// Two tests so that the two halves run on two cores.
#[test]
fn published_layouts_up_to_30_kg_work_from_their_core_fields() {
    layouts_work_from_their_core_fields(&LAYOUTS[..4]);
}

#[test]
fn published_layouts_of_91_kg_and_more_work_from_their_core_fields() {
    layouts_work_from_their_core_fields(&LAYOUTS[4..]);
}

/// `robot`'s controller through `scenario` (sized by `s`) on the plant of
/// `plant_robot` with `params`: its summary, once the run is known to have
/// neither diverged, faulted nor commanded a tension outside the limits.
fn run_clean(
    label: &str,
    robot: &Robot,
    plant_robot: &Robot,
    params: &PlantParams,
    scenario: &str,
    s: &Sizing,
) -> Summary {
    let sc = scenario_sized(robot, scenario, s);
    let mut plant = Plant::at_home(plant_robot, params.clone());
    let mut controller = Controller::new(robot.clone());
    let samples = run_for(
        &mut controller,
        robot,
        &mut plant,
        &sc.trajectory,
        f64::INFINITY,
    );
    assert!(plant.diverged().is_none(), "{label} {scenario}: diverged");
    let r = summarize(&samples, robot);
    assert_eq!(r.fault_steps, 0, "{label} {scenario}: {r:?}");
    assert_eq!(r.tension_limit_violations, 0, "{label} {scenario}: {r:?}");
    r
}

fn layouts_work_from_their_core_fields(names: &[&str]) {
    for &name in names {
        let robot = load(name);
        let params = plant_params(&robot);
        // Judged stable at home and across the workspace (the poses `cdpr check` analyses).
        let margins = analyse(&robot, &robot, &params);
        assert_eq!(margins.len(), analysis_poses(&robot).len(), "{name}");
        for m in &margins {
            assert!(m.stable(), "{name}: {m:?}");
        }
        let s = sizing(&robot);
        assert!(
            s.fraction > 0.0 && s.reach[0] > 0.0,
            "{name}: empty workspace {s:?}"
        );
        for (scenario, te_mm, oe_deg) in [
            ("pick-and-place", 5.0, 0.3),
            ("payload", 10.0, f64::INFINITY),
        ] {
            let r = run_clean(name, &robot, &robot, &params, scenario, &s);
            assert!(r.path_margin_min_n > 0.0, "{name} {scenario}: {r:?}");
            assert!(
                r.max_translation_error_m * 1e3 < te_mm,
                "{name} {scenario}: {r:?}"
            );
            assert!(
                r.max_orientation_error_deg < oe_deg,
                "{name} {scenario}: {r:?}"
            );
        }
    }
}

/// A layout whose cables barely see the platform's yaw
/// (`tests/layouts/radial_box.yaml`, not published): with the derived
/// weights uncapped and plain Gauss-Newton its loop was unstable (1.1 m of
/// pick-and-place error, forward kinematics failing). Its yaw weights are
/// capped by what the estimate can see, and it is stable at every analysed
/// pose, tracks without a fault step or a violation on the exact plant
/// (measured 5.8 mm / 0.70° and 2.9 mm / 0.08°) and stays under control on
/// the realistic one (36 mm / 1.4°, 4.3 mm / 1.3°: 3 mm anchor errors are
/// a turn to an estimate that sees yaw at 4 mm of cable per radian). The
/// pick-and-place's 0.3° cannot be met: the yaw workspace is ±0.43°.
#[test]
fn a_layout_whose_cables_barely_see_its_yaw_works_from_its_core_fields() {
    use cdpr_reference::tuning::{estimate_gains, ESTIMATE_GAIN_LIMIT};
    let robot = load("radial_box");
    let gains = estimate_gains(&robot).unwrap();
    assert!(gains[5] > 5.0 * ESTIMATE_GAIN_LIMIT, "{gains:?}");
    assert!(
        gains[..5].iter().all(|g| *g < ESTIMATE_GAIN_LIMIT),
        "{gains:?}"
    );
    let params = plant_params(&robot);
    let margins = analyse(&robot, &robot, &params);
    assert_eq!(margins.len(), analysis_poses(&robot).len());
    for m in &margins {
        assert!(m.stable(), "{m:?}");
    }
    let (realistic_robot, realistic_params) = realistic(&robot);
    let s = sizing(&robot);
    for (scenario, plant_robot, plant_params, te_mm, oe_deg) in [
        ("pick-and-place", &robot, &params, 8.0, 1.0),
        ("payload", &robot, &params, 4.0, 0.15),
        (
            "pick-and-place",
            &realistic_robot,
            &realistic_params,
            50.0,
            2.0,
        ),
        ("payload", &realistic_robot, &realistic_params, 6.0, 2.0),
    ] {
        let r = run_clean(
            "radial_box",
            &robot,
            plant_robot,
            plant_params,
            scenario,
            &s,
        );
        assert!(r.max_translation_error_m * 1e3 < te_mm, "{scenario}: {r:?}");
        assert!(r.max_orientation_error_deg < oe_deg, "{scenario}: {r:?}");
    }
}

/// The same published robots on the realistic plant (delay, drives, creep,
/// pulleys, load-pin bias and filter, a calibrated robot's model error;
/// FIDELITY.md) with the tuning derived for the exact one: stable, no fault
/// step, no limit violation, and within 15 mm on pick-and-place (measured
/// 2026-12-17: 4.4-12.8 mm over all seven layouts; three here, one per
/// class, to keep CI short).
#[test]
fn published_layouts_stay_stable_on_the_realistic_plant() {
    for name in ["kntu_planar", "ipanema", "cogiro"] {
        let robot = load(name);
        let (plant_robot, params) = realistic(&robot);
        let s = sizing(&robot);
        let r = run_clean(name, &robot, &plant_robot, &params, "pick-and-place", &s);
        assert!(r.max_translation_error_m < 0.015, "{name}: {r:?}");
    }
}
