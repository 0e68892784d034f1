//! The fixes `cdpr check` prints for an unstable or lightly damped loop
//! (`stability::remedies`) hold at every pose the analysis holds, not only
//! at the one that failed. The case: the KNTU planar robot from its core
//! fields at a sampling time of 2 ms with one control move per period, where the derived tuning (measured at
//! 10 ms) is unstable, and where velocity weights at 1 % of the derived
//! ones leave home unstable and were called well damped at the failing
//! pose: checked there alone, that was printed as a fix. (Their step in
//! fact fails forward kinematics at that pose every period and holds; the
//! analysis now says so instead of linearising the open loop.)

use cdpr_reference::robot::Robot;
use cdpr_reference::tuning::{state_weights, Knobs};
use cdpr_simulator::stability::{analyse, margin_at, remedies, worst, Margin, Remedy};
use cdpr_simulator::PlantParams;

/// kntu_planar from its core fields, sampled every `dt` s with one control
/// move per period (the per-period derivation, unstable at 2 ms).
fn kntu_planar_at(dt: f64) -> Robot {
    let path = format!(
        "{}/../tests/layouts/kntu_planar.yaml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap()
        + &format!("\nmpc:\n  dt: {dt}\n  move_blocking: 1\n");
    cdpr_description::check_source(&path, text.as_bytes())
        .unwrap_or_else(|d| panic!("{d}"))
        .robot
}

/// `robot` with `fix` pasted in, as a user would (the printed value parsed).
fn applied(robot: &Robot, fix: &Remedy) -> Robot {
    let mut r = robot.clone();
    let number = || fix.value.parse::<f64>().unwrap();
    match fix.field {
        "mpc.weights.state" => {
            r.mpc.state_weights = fix
                .value
                .trim_matches(|c| c == '[' || c == ']')
                .split(", ")
                .map(|x| x.parse().unwrap())
                .collect();
        }
        "mpc.weights.tension" => r.mpc.tension_weight = number(),
        "mpc.weights.tension_rate" => r.mpc.tension_rate_weight = number(),
        "mpc.disturbance_gain" => r.mpc.disturbance_gain = number(),
        "tension_loop.kp" => r.tension_loop.kp = number(),
        "tension_loop.ki" => r.tension_loop.ki = number(),
        other => panic!("a fix of {other}"),
    }
    r
}

/// The margins of `robot` at the poses of `before` (the loop as described).
fn sound_where_analysed(robot: &Robot, params: &PlantParams, before: &[Margin]) {
    let after = analyse(robot, robot, params);
    assert_eq!(after.len(), before.len());
    for m in &after {
        assert!(m.well_damped(), "{m:?}");
    }
}

#[test]
fn a_fix_that_only_damps_the_failing_pose_is_not_offered() {
    let robot = kntu_planar_at(0.002);
    let params = PlantParams::nominal(&robot);
    let margins = analyse(&robot, &robot, &params);
    let failing = worst(&margins).unwrap().clone();
    assert!(!failing.stable(), "{failing:?}");
    assert_ne!(failing.pose, robot.home);

    // The velocity weights at 1 % of the derived ones, the fix `cdpr check`
    // once printed: unstable at home, and where the loop failed not damped
    // either: its step fails forward kinematics there, so it holds (the
    // analysis once linearised that open loop and called it well damped).
    let mut slower = robot.clone();
    let n = robot.dof();
    let derived = state_weights(&robot, &Knobs::default()).unwrap();
    for (w, d) in slower.mpc.state_weights[n..].iter_mut().zip(&derived[n..]) {
        *w = d * 0.01;
    }
    let there = margin_at(&slower, &slower, &params, &failing.pose).unwrap();
    assert!(!there.stable(), "{there:?}");
    assert!(
        there
            .dominant
            .contains("the controller's step fails there (ForwardKinematicsFailed"),
        "{there:?}"
    );
    let home = margin_at(&slower, &slower, &params, &robot.home).unwrap();
    assert!(!home.stable(), "{home:?}");

    let verdicts: Vec<_> = margins.iter().map(|m| m.pose.clone()).collect();
    for fix in remedies(&robot, &robot, &params, &failing.pose, &verdicts) {
        assert!(fix.margin.well_damped(), "{fix:?}");
        assert_eq!(fix.poses, margins.len(), "{fix:?}");
        let pasted = applied(&robot, &fix);
        let same = pasted
            .mpc
            .state_weights
            .iter()
            .zip(&slower.mpc.state_weights)
            .all(|(a, b)| (a - b).abs() <= 1e-3 * b.abs());
        assert!(
            !same,
            "the fix that leaves home unstable is offered: {fix:?}"
        );
        sound_where_analysed(&pasted, &params, &margins);
    }
}

/// At 5 ms a fix exists (a heavier tension rate term), and pasted in it
/// makes the loop sound at every pose.
#[test]
fn a_fix_offered_makes_every_pose_sound() {
    let robot = kntu_planar_at(0.005);
    let params = PlantParams::nominal(&robot);
    let margins = analyse(&robot, &robot, &params);
    let failing = worst(&margins).unwrap().clone();
    assert!(!failing.well_damped(), "{failing:?}");
    let verdicts: Vec<_> = margins.iter().map(|m| m.pose.clone()).collect();
    let fixes = remedies(&robot, &robot, &params, &failing.pose, &verdicts);
    assert!(
        fixes.iter().any(|f| f.field == "mpc.weights.tension_rate"),
        "no tension-rate fix in {fixes:?}"
    );
    for fix in &fixes {
        sound_where_analysed(&applied(&robot, fix), &params, &margins);
    }
}
