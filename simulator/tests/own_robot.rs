//! A robot described by its core fields only (name, motion, gravity,
//! platform, cables, tension, home) gets a derived tuning that is judged
//! stable, holds home, and runs its own workspace-sized experiments without
//! a fault or a violation; and the stability analysis predicts the
//! simulator: a tuning it calls unstable does not hold home.

use cdpr_reference::controller::Controller;
use cdpr_reference::robot::Robot;
use cdpr_simulator::closed_loop::{hold_error, run_for};
use cdpr_simulator::scenarios::{scenario, summarize};
use cdpr_simulator::stability::margin_at;
use cdpr_simulator::{Plant, PlantParams};

/// HRPCable with its core fields only (the geometry of robots/hrpcable.yaml).
const HRPCABLE_CORE: &str = "
name: hrpcable_core
motion: spatial
gravity: [0, 0, -9.81]
platform: { mass: 23.0305, inertia: [2.2, 2.2, 2.2] }
cables:
  - { frame: [-4.1948, -1.7756, 3.0136], platform: [-0.2492, 0.2021, 0.1291] }
  - { frame: [-3.8532, -1.3288, 0.2429], platform: [-0.2483, 0.2021, -0.2112] }
  - { frame: [-3.7834, 1.3632, 0.2441], platform: [-0.2488, -0.2021, -0.2876] }
  - { frame: [-4.0968, 1.8087, 3.0151], platform: [-0.1909, -0.2743, 0.2230] }
  - { frame: [4.1016, 1.7823, 3.0206], platform: [0.2483, -0.2021, 0.2112] }
  - { frame: [3.7872, 1.3318, 0.2484], platform: [0.1887, -0.2749, -0.2987] }
  - { frame: [3.7722, -1.3400, 0.2488], platform: [0.2503, 0.2019, -0.2090] }
  - { frame: [4.0825, -1.7894, 3.0190], platform: [0.2482, 0.2021, 0.1291] }
tension: { min: 100.0, max: 400.0 }
home: [0, 0, 1.2, 0, 0, 0]
";

/// A vertical planar robot, 5 kg on four crossed cables, core fields only.
const PLANAR_CORE: &str = "
name: planar_core
motion: planar
gravity: [0, -9.81]
platform: { mass: 5.0, inertia: 0.075 }
cables:
  - { frame: [-2.0, -1.5], platform: [-0.15, 0.15] }
  - { frame: [2.0, -1.5], platform: [0.15, 0.15] }
  - { frame: [2.0, 1.5], platform: [0.15, -0.15] }
  - { frame: [-2.0, 1.5], platform: [-0.15, -0.15] }
tension: { min: 10.0, max: 200.0 }
home: [0, 0, 0]
";

fn robot(yaml: &str) -> Robot {
    let checked = cdpr_description::check_source("core.yaml", yaml.as_bytes()).unwrap();
    // Every tuning field was derived, and says so.
    let keys: Vec<&str> = checked.derived.iter().map(|d| d.key).collect();
    for key in ["dt", "state", "tension_rate", "kp", "ki", "cable_stiffness"] {
        assert!(keys.contains(&key), "{key} not derived: {keys:?}");
    }
    checked.robot
}

fn plant_params(robot: &Robot) -> PlantParams {
    PlantParams::nominal(robot)
}

#[test]
fn core_fields_give_a_stable_loop_that_holds_home() {
    for yaml in [HRPCABLE_CORE, PLANAR_CORE] {
        let r = robot(yaml);
        let m = margin_at(&r, &r, &plant_params(&r), &r.home).unwrap();
        assert!(m.stable() && m.well_damped(), "{}: {m:?}", r.name);
        let e = hold_error(&r, 3.0);
        assert!(e < 1e-3, "{}: drifts {e} m holding home", r.name);
    }
}

/// A tension loop ten times a deadbeat step of the stiffest cable (80 times
/// the derived eighth): the analysis calls it unstable, and the simulated
/// robot cannot hold home.
#[test]
fn an_unstable_tuning_is_called_unstable_and_does_not_hold() {
    let mut r = robot(PLANAR_CORE);
    r.tension_loop.kp *= 80.0;
    let m = margin_at(&r, &r, &plant_params(&r), &r.home).unwrap();
    assert!(!m.stable(), "{m:?}");
    let e = hold_error(&r, 3.0);
    assert!(e > 1e-2, "holds home to {e} m although called unstable");
}

#[test]
fn core_fields_run_their_own_experiments() {
    for (yaml, track_mm, track_deg, payload_mm) in [
        // Within twice the paper's hardware figures (4.5 mm, 0.3°; payload 6 mm).
        (HRPCABLE_CORE, 9.0, 0.6, 12.0),
        (PLANAR_CORE, 5.0, 0.3, 10.0),
    ] {
        let r = robot(yaml);
        for (name, limit_mm, limit_deg) in [
            ("pick-and-place", track_mm, track_deg),
            ("payload", payload_mm, f64::INFINITY),
        ] {
            let sc = scenario(&r, name).unwrap();
            let mut plant = Plant::at_home(&r, plant_params(&r));
            let mut controller = Controller::new(r.clone());
            let samples = run_for(
                &mut controller,
                &r,
                &mut plant,
                &sc.trajectory,
                f64::INFINITY,
            );
            let s = summarize(&samples, &r);
            assert_eq!(s.fault_steps, 0, "{} {name}: {s:?}", r.name);
            assert_eq!(s.tension_limit_violations, 0, "{} {name}: {s:?}", r.name);
            assert!(
                s.path_margin_min_n > 0.0,
                "{} {name}: path leaves the workspace: {s:?}",
                r.name
            );
            assert!(
                s.max_translation_error_m * 1e3 < limit_mm,
                "{} {name}: {s:?}",
                r.name
            );
            assert!(
                s.max_orientation_error_deg < limit_deg,
                "{} {name}: {s:?}",
                r.name
            );
        }
    }
}
