//! The fixes `cdpr check` prints for an unstable or lightly damped loop
//! (`stability::remedies`) hold at every pose the analysis holds, not only
//! at the one that failed. The case: the KNTU planar robot from its core
//! fields at a sampling time of 2 ms, where the derived tuning (measured at
//! 10 ms) is unstable, and where velocity weights at 1 % of the derived
//! ones damp the failing pose and leave home unstable: checked at the
//! failing pose alone, that was printed as a fix.

use cdpr_reference::robot::Robot;
use cdpr_reference::tuning::{state_weights, Knobs};
use cdpr_simulator::stability::{analyse, margin_at, remedies, worst};
use cdpr_simulator::PlantParams;

/// kntu_planar from its core fields, sampled every `dt` s.
fn kntu_planar_at(dt: f64) -> Robot {
    let path = format!(
        "{}/../tests/layouts/kntu_planar.yaml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap() + &format!("\nmpc:\n  dt: {dt}\n");
    cdpr_description::check_source(&path, text.as_bytes())
        .unwrap_or_else(|d| panic!("{d}"))
        .robot
}

#[test]
fn a_fix_that_only_damps_the_failing_pose_is_not_offered() {
    let robot = kntu_planar_at(0.002);
    let params = PlantParams::nominal(&robot);
    let margins = analyse(&robot, &robot, &params);
    let failing = worst(&margins).unwrap().clone();
    assert!(!failing.stable(), "{failing:?}");
    assert_ne!(failing.pose, robot.home);

    // The velocity weights at 1 % of the derived ones: sound where the loop
    // failed, unstable at home.
    let mut slower = robot.clone();
    let n = robot.dof();
    let derived = state_weights(&robot, &Knobs::default()).unwrap();
    for (w, d) in slower.mpc.state_weights[n..].iter_mut().zip(&derived[n..]) {
        *w = d * 0.01;
    }
    let there = margin_at(&slower, &slower, &params, &failing.pose).unwrap();
    assert!(there.well_damped(), "{there:?}");
    let home = margin_at(&slower, &slower, &params, &robot.home).unwrap();
    assert!(!home.stable(), "{home:?}");

    let fixes = remedies(&robot, &robot, &params, &failing.pose);
    for fix in &fixes {
        assert!(fix.margin.well_damped(), "{fix:?}");
        assert_eq!(fix.poses, margins.len(), "{fix:?}");
        assert_ne!(
            (fix.field, fix.value.as_str()),
            (
                "mpc.weights.state",
                format!(
                    "[{}]",
                    slower
                        .mpc
                        .state_weights
                        .iter()
                        .map(|x| format!("{x:.4e}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
                .as_str()
            ),
            "the fix that leaves home unstable is offered"
        );
    }
}

/// At 5 ms a fix exists (a heavier tension rate term), and applied it makes
/// the loop sound at every pose.
#[test]
fn a_fix_offered_makes_every_pose_sound() {
    let robot = kntu_planar_at(0.005);
    let params = PlantParams::nominal(&robot);
    let margins = analyse(&robot, &robot, &params);
    let failing = worst(&margins).unwrap().clone();
    assert!(!failing.well_damped(), "{failing:?}");
    let fixes = remedies(&robot, &robot, &params, &failing.pose);
    let fix = fixes
        .iter()
        .find(|f| f.field == "mpc.weights.tension_rate")
        .unwrap_or_else(|| panic!("no tension-rate fix in {fixes:?}"));
    let mut fixed = robot.clone();
    fixed.mpc.tension_rate_weight = fix.value.parse().unwrap();
    let after = analyse(&fixed, &fixed, &params);
    assert_eq!(after.len(), margins.len());
    for m in &after {
        assert!(m.well_damped(), "{m:?}");
    }
}
