//! Every rule on a description's values and model — mass, inertia, cables
//! and points, limits, horizons, weights, home, the wrench matrix, the
//! optional sections, the plant overlay — with the exact message it prints.
//!
//! Each case edits a valid description (robots/planar4.yaml or
//! robots/hrpcable.yaml) and lists every line `cdpr check` must report.

mod common;

use common::*;

#[test]
fn mass_must_be_positive() {
    expect(planar(&[("mass: 5.0", "mass: 0")]), &[
            "robot.yaml:8:9: error: `platform.mass` is 0; expected the platform mass in kg, a number > 0",
        ]);
    expect(planar(&[("mass: 5.0", "mass: -2.5")]), &[
            "robot.yaml:8:9: error: `platform.mass` is -2.5; expected the platform mass in kg, a number > 0",
        ]);
}

#[test]
fn inertia_must_be_symmetric_positive_definite() {
    expect(
        spatial(&[(
            "inertia: [2.2, 2.2, 2.2]",
            "inertia: [[2.2, 0.1, 0], [0.2, 2.2, 0], [0, 0, 2.2]]",
        )]),
        &[
            "robot.yaml:11:12: error: `platform.inertia` is not symmetric: [0][1] = 0.1 but [1][0] = 0.2; expected the inertia about the centre of mass in kg m²: [ixx, iyy, izz] or a symmetric positive definite 3x3 [[..], [..], [..]] (planar motion: also izz alone)",
        ],
    );
    expect(
        spatial(&[("inertia: [2.2, 2.2, 2.2]", "inertia: [2.2, -1.0, 2.2]")]),
        &[
            "robot.yaml:11:12: error: `platform.inertia` is not positive definite: smallest eigenvalue -1.000000e0; expected the inertia about the centre of mass in kg m²: [ixx, iyy, izz] or a symmetric positive definite 3x3 [[..], [..], [..]] (planar motion: also izz alone)",
        ],
    );
    expect(
        spatial(&[(
            "inertia: [2.2, 2.2, 2.2]",
            "inertia: [[1, 2, 0], [2, 1, 0], [0, 0, 1]]",
        )]),
        &[
            "robot.yaml:11:12: error: `platform.inertia` is not positive definite: smallest eigenvalue -1.000000e0; expected the inertia about the centre of mass in kg m²: [ixx, iyy, izz] or a symmetric positive definite 3x3 [[..], [..], [..]] (planar motion: also izz alone)",
        ],
    );
    expect(
        spatial(&[("inertia: [2.2, 2.2, 2.2]", "inertia: 2.2")]),
        &[
            "robot.yaml:11:12: error: `platform.inertia` is a single number, a spatial robot needs three axes; expected the inertia about the centre of mass in kg m²: [ixx, iyy, izz] or a symmetric positive definite 3x3 [[..], [..], [..]] (planar motion: also izz alone)",
        ],
    );
    expect(
        spatial(&[("inertia: [2.2, 2.2, 2.2]", "inertia: [2.2, 2.2]")]),
        &[
            "robot.yaml:11:12: error: `platform.inertia` has 2 values; expected the inertia about the centre of mass in kg m²: [ixx, iyy, izz] or a symmetric positive definite 3x3 [[..], [..], [..]] (planar motion: also izz alone)",
        ],
    );
    expect(planar(&[("inertia: 0.075", "inertia: -0.075")]), &[
            "robot.yaml:10:12: error: `platform.inertia` is not positive definite: smallest eigenvalue -7.500000e-2; expected the inertia about the centre of mass in kg m²: [ixx, iyy, izz] or a symmetric positive definite 3x3 [[..], [..], [..]] (planar motion: also izz alone)",
        ]);
}

#[test]
fn too_few_and_too_many_cables() {
    expect(
        planar(&[("  - { frame: [-2.0, 1.5], platform: [-0.15, -0.15] }\n", "")]),
        &[
            "robot.yaml:12:3: error: `cables` has 3 cables, a planar robot needs at least n + 1 = 4; expected redundant actuation: more cables than degrees of freedom, so that every cable can stay taut",
        ],
    );
    let many: String = (0..33)
        .map(|i| {
            format!(
                "  - {{ frame: [{}, 3.0, 3.0], platform: [{}, 0.1, 0.1] }}\n",
                i as f64 * 0.1,
                i as f64 * 0.01
            )
        })
        .collect();
    let text = spatial(&[]);
    let start = text.find("cables:\n").unwrap() + "cables:\n".len();
    let end = text.find("tension:").unwrap();
    expect(
        format!("{}{}{}", &text[..start], many, &text[end..]),
        &["robot.yaml:13:3: error: `cables` has 33 cables; expected at most 32 cables"],
    );
}

#[test]
fn coincident_points() {
    expect(
        planar(&[
            (
                "frame: [2.0, -1.5], platform: [0.15, 0.15]",
                "frame: [-2.0, -1.5], platform: [0.15, 0.15]",
            ),
            (
                "frame: [-2.0, 1.5], platform: [-0.15, -0.15]",
                "frame: [-2.0, 1.5], platform: [0.15, -0.15]",
            ),
        ]),
        &[
            "robot.yaml:13:14: error: `cables[1].frame` coincides with `cables[0].frame`; expected distinct drawing points (at least 1e-6 m apart)",
            "robot.yaml:15:37: error: `cables[3].platform` coincides with `cables[2].platform`; expected distinct attachment points (at least 1e-6 m apart)",
        ],
    );
}

#[test]
fn points_of_the_wrong_dimension() {
    expect(
        planar(&[
            (
                "frame: [2.0, -1.5], platform",
                "frame: [2.0, -1.5, 0.0], platform",
            ),
            ("gravity: [0, -9.81]", "gravity: [0, -9.81, 0]"),
            ("home: [0, 0, 0]", "home: [0, 0]"),
            ("center_of_mass: [0, 0]", "center_of_mass: [0]"),
        ]),
        &[
            "robot.yaml:6:10: error: `gravity` has 3 values, a planar robot needs 2; expected [gx, gy, gz] in m/s² ([gx, gy] for planar motion)",
            "robot.yaml:9:19: error: `platform.center_of_mass` has 1 value, a planar robot needs 2; expected [x, y, z] in m, platform frame ([x, y] for planar motion)",
            "robot.yaml:13:14: error: `cables[1].frame` has 3 values, a planar robot needs 2; expected the drawing point A_i: [x, y, z] in m, base frame ([x, y] for planar motion)",
            "robot.yaml:17:7: error: `home` has 2 values, a planar robot needs 3; expected the home pose: [x, y, z, roll, pitch, yaw] in m and rad ([x, y, angle] for planar motion)",
        ],
    );
}

#[test]
fn tension_limits() {
    expect(planar(&[("min: 10.0", "min: -1.0")]), &[
            "robot.yaml:16:17: error: `tension.min` is -1; expected the minimum cable tension in N, a number >= 0 and below tension.max",
        ]);
    expect(planar(&[("max: 200.0", "max: 10.0")]), &[
            "robot.yaml:16:28: error: `tension.max` (10) is not above `tension.min` (10); expected the maximum cable tension in N, a number above tension.min",
        ]);
}

#[test]
fn sampling_time_and_horizons() {
    expect(planar(&[("dt: 0.01", "dt: 0")]), &[
            "robot.yaml:19:7: error: `mpc.dt` is 0; expected the MPC sampling time in s, a number > 0 (default 0.01)",
        ]);
    expect(planar(&[("control_horizon: 3", "control_horizon: 8")]), &[
            "robot.yaml:21:20: error: `mpc.control_horizon` (8) exceeds `mpc.prediction_horizon` (6); expected h_c, a whole number from 1 to h_p (default 3, or h_p if smaller)",
        ]);
    expect(
        planar(&[
            ("prediction_horizon: 6", "prediction_horizon: 0"),
            ("control_horizon: 3", "control_horizon: 0"),
        ]),
        &[
            "robot.yaml:20:23: error: `mpc.prediction_horizon` is 0; expected h_p, a whole number from 1 to 100 (default 6 · move_blocking, or more to fit h_c's moves)",
            "robot.yaml:21:20: error: `mpc.control_horizon` is 0; expected h_c, a whole number from 1 to h_p (default 3, or h_p if smaller)",
        ],
    );
    expect(
        planar(&[("prediction_horizon: 6", "prediction_horizon: 101")]),
        &[
            "robot.yaml:20:23: error: `mpc.prediction_horizon` is 101; expected h_p, a whole number from 1 to 100 (default 6 · move_blocking, or more to fit h_c's moves)",
        ],
    );
    expect(
        planar(&[("control_horizon: 3", "control_horizon: 2.5")]),
        &[
            "robot.yaml:21:20: error: `mpc.control_horizon` is `2.5`, not a whole number; expected h_c, a whole number from 1 to h_p (default 3, or h_p if smaller)",
        ],
    );
    let blocking = "b, the periods each of the first h_c − 1 control moves is held for (the last to the end of the horizon), a whole number from 1 to 16 with b <= h_p and (h_c − 1) · b < h_p (default: the moves 0.01 s long, round(0.01 s / dt) below 10 ms, else 1; 1 when prediction_horizon is given)";
    expect(
        planar(&[(
            "control_horizon: 3",
            "control_horizon: 3\n  move_blocking: 0",
        )]),
        &[&format!(
            "robot.yaml:22:18: error: `mpc.move_blocking` is 0; expected {blocking}"
        )],
    );
    expect(
        planar(&[(
            "control_horizon: 3",
            "control_horizon: 3\n  move_blocking: 17",
        )]),
        &[&format!(
            "robot.yaml:22:18: error: `mpc.move_blocking` is 17; expected {blocking}"
        )],
    );
    // h_c = 3 moves of 3 periods: the first two end at period 6, the horizon's end.
    expect(
        planar(&[("control_horizon: 3", "control_horizon: 3\n  move_blocking: 3")]),
        &[&format!("robot.yaml:22:18: error: `mpc.move_blocking` (3) holds the first h_c − 1 = 2 moves for 6 periods, not fewer than the 6 of the prediction horizon: the last move would never act; expected {blocking}")],
    );
}

/// The horizons a faster sampling derives: moves 10 ms long unless h_p is
/// given (then one move per period), h_p six moves' worth and long enough
/// for h_c's moves, and a derived b small enough to keep h_p within 100.
#[test]
fn move_blocking_is_derived_from_the_sampling_time() {
    let horizons = |text: String| {
        let r = cdpr_description::check_source("robot.yaml", text.as_bytes())
            .unwrap_or_else(|d| panic!("{d}"))
            .robot;
        (
            r.mpc.prediction_horizon,
            r.mpc.control_horizon,
            r.mpc.move_blocking,
        )
    };
    let fast = [("dt: 0.01", "dt: 0.002")];
    // planar4 gives h_p = 6: one move per period.
    assert_eq!(horizons(planar(&fast)), (6, 3, 1));
    let derived_hp = [("dt: 0.01", "dt: 0.002"), ("prediction_horizon: 6", "")];
    assert_eq!(horizons(planar(&derived_hp)), (30, 3, 5));
    assert_eq!(
        horizons(planar(&[
            ("dt: 0.01", "dt: 0.005"),
            ("prediction_horizon: 6", "")
        ])),
        (12, 3, 2)
    );
    // h_c = 8 moves of 5 periods: h_p at least (h_c − 1)·5 + 1 = 36.
    assert_eq!(
        horizons(planar(&[
            ("dt: 0.01", "dt: 0.002"),
            ("prediction_horizon: 6", ""),
            ("control_horizon: 3", "control_horizon: 8"),
        ])),
        (36, 8, 5)
    );
    // 2 kHz: b = 20 would make h_p 120; the derived b stops at 16 (h_p 96), and with h_c = 10 at 11 (h_p 100).
    let khz = [("dt: 0.01", "dt: 0.0005"), ("prediction_horizon: 6", "")];
    assert_eq!(horizons(planar(&khz)), (96, 3, 16));
    assert_eq!(
        horizons(planar(&[
            ("dt: 0.01", "dt: 0.0005"),
            ("prediction_horizon: 6", ""),
            ("control_horizon: 3", "control_horizon: 10"),
        ])),
        (100, 10, 11)
    );
    // A given b that would derive an h_p over 100 is refused, as is a move longer than the horizon.
    let blocking = "b, the periods each of the first h_c − 1 control moves is held for (the last to the end of the horizon), a whole number from 1 to 16 with b <= h_p and (h_c − 1) · b < h_p (default: the moves 0.01 s long, round(0.01 s / dt) below 10 ms, else 1; 1 when prediction_horizon is given)";
    expect(
        planar(&[
            ("prediction_horizon: 6", ""),
            ("control_horizon: 3", "control_horizon: 10\n  move_blocking: 16"),
        ]),
        &[&format!("robot.yaml:22:18: error: `mpc.move_blocking` (16) with h_c = 10 makes a prediction horizon of 145 periods, above 100; expected {blocking}")],
    );
    expect(
        planar(&[("control_horizon: 3", "control_horizon: 1\n  move_blocking: 8")]),
        &[&format!("robot.yaml:22:18: error: `mpc.move_blocking` (8) is longer than the 6 periods of the prediction horizon; expected {blocking}")],
    );
}

#[test]
fn problem_size_is_bounded() {
    expect(
        spatial(&[
            ("prediction_horizon: 6", "prediction_horizon: 40"),
            ("control_horizon: 3", "control_horizon: 17"),
        ]),
        &[
            "robot.yaml:26:20: error: `mpc.control_horizon` (17) with 8 cables makes a QP of m·h_c = 136 variables; expected m·h_c <= 128: the dense Hessian and the unrolled solver grow with (m·h_c)², beyond that neither the control period nor the compile time stays reasonable",
        ],
    );
}

#[test]
fn weights() {
    expect(
        planar(&[(
            "state: [2e7, 2e7, 2e7, 1e-3, 1e-3, 1e-3]",
            "state: [2e7, 2e7, 2e7, 1e-3, 1e-3]",
        )]),
        &[
            "robot.yaml:23:12: error: `mpc.weights.state` has 5 values, a planar robot needs 6; expected the K_Y diagonal: 2n numbers >= 0 (pose, then velocity; default derived from the robot's authority, see `cdpr check`)",
        ],
    );
    expect(
        planar(&[
            (
                "state: [2e7, 2e7, 2e7, 1e-3, 1e-3, 1e-3]",
                "state: [2e7, -2e7, 2e7, 1e-3, 1e-3, 1e-3]",
            ),
            ("tension: 9e-5", "tension: -1"),
        ]),
        &[
            "robot.yaml:23:12: error: `mpc.weights.state[1]` is -2e7; expected the K_Y diagonal: 2n numbers >= 0 (pose, then velocity; default derived from the robot's authority, see `cdpr check`)",
            "robot.yaml:24:14: error: `mpc.weights.tension` is -1; expected K_U = tension · I, a number >= 0 (default 3e-4 · tension_rate)",
        ],
    );
    expect(
        planar(&[
            ("tension: 9e-5", "tension: 0"),
            ("tension_rate: 0.3", "tension_rate: 0"),
        ]),
        &[
            "robot.yaml:23:5: error: the QP Hessian H_c is not positive definite at home (Cholesky pivot 3 of 12 is -5.662e-14); expected `mpc.weights.tension` > 0 or `mpc.weights.tension_rate` > 0",
        ],
    );
}

#[test]
fn name_and_motion() {
    expect(planar(&[("name: planar4", "name: 4planar")]), &[
            "robot.yaml:4:7: error: `name` is `4planar`; expected an identifier: ASCII letters, digits and _, not starting with a digit, at most 64 characters, not a Rust keyword",
        ]);
    expect(planar(&[("motion: planar", "motion: planr")]), &[
            "robot.yaml:5:9: error: `motion` is `planr` (did you mean `planar`?); expected `spatial` (n = 6) or `planar` (n = 3)",
        ]);
}

#[test]
fn home_pose() {
    expect(
        spatial(&[(
            "home: [0, 0, 1.2, 0, 0, 0]",
            "home: [0, 0, 1.2, 0, 1.5707963, 0]",
        )]),
        &[
            "robot.yaml:22:7: error: `home` has pitch 1.5707963 rad, at or near the Euler-angle singularity (±90°); expected |pitch| <= 1.396 rad (80°) at home",
        ],
    );
    expect(planar(&[("max: 200.0", "max: 20.0")]), &[
            "robot.yaml:17:7: error: `home` is not wrench-feasible: holding the platform against gravity needs tensions at least 13.423 N outside [10, 20] N; expected a home pose that tensions inside the limits can hold",
        ]);
    expect(
        spatial(&[("home: [0, 0, 1.2, 0, 0, 0]", "home: [0, 0, 2.5, 0, 0, 0]")]),
        &[
            "robot.yaml:22:7: error: `home` is not wrench-feasible: holding the platform against gravity needs tensions at least 173.240 N outside [100, 400] N; expected a home pose that tensions inside the limits can hold",
        ],
    );
}

#[test]
fn wrench_matrix_must_have_full_rank() {
    // Every cable points at the platform's centre: nothing holds the rotation.
    expect(
        planar(&[
            ("platform: [-0.15, 0.15]", "platform: [-0.15, -0.1125]"),
            ("platform: [0.15, 0.15]", "platform: [0.15, -0.1125]"),
            ("platform: [0.15, -0.15]", "platform: [0.15, 0.1125]"),
            ("platform: [-0.15, -0.15]", "platform: [-0.15, 0.1125]"),
        ]),
        &[
            "robot.yaml:17:7: error: the wrench matrix W has rank 2 < n = 3 at `home` (smallest singular value 0.000e0); expected cables whose forces and moments span every direction of motion at home",
        ],
    );
}

#[test]
fn cable_of_zero_length_at_home() {
    expect(
        planar(&[(
            "frame: [2.0, -1.5], platform: [0.15, 0.15]",
            "frame: [0.15, 0.15], platform: [0.15, 0.15]",
        )]),
        &[
            "robot.yaml:13:5: error: `cables[1]` has zero length at `home`: its attachment point lies on its drawing point; expected every cable to have a length at home",
        ],
    );
}

#[test]
fn optional_sections() {
    expect(
        planar(&[
            (
                "gear_ratio: 10",
                "gear_ratio: 0\n  max_motor_velocity: -1\ntension_loop: { kp: -1, ki: 0, integral_limit: 1 }\nforward_kinematics: { max_iterations: 0, tolerance: 0, residual_limit: 0.01 }",
            ),
            ("tension_rate: 0.3", "tension_rate: 0.3\n  qp_max_iterations: 0\n  previous_tension: last"),
        ]),
        &[
            "robot.yaml:26:22: error: `mpc.qp_max_iterations` is 0; expected a whole number from 1 to 10000 (default 3·m·h_c + 10)",
            "robot.yaml:27:21: error: `mpc.previous_tension` is `last`; expected `commanded` (default) or `measured`",
            "robot.yaml:30:15: error: `drives.gear_ratio` is 0; expected motor turns per drum turn, a number > 0 (default 10)",
            "robot.yaml:31:23: error: `drives.max_motor_velocity` is -1; expected the largest motor speed in rad/s, a number > 0 (default 400)",
            "robot.yaml:32:21: error: `tension_loop.kp` is -1; expected the proportional gain in (m/s)/N, a number >= 0 (default 0.125 · l_min / (EA · dt), from the stiffest cable at home)",
            "robot.yaml:33:39: error: `forward_kinematics.max_iterations` is 0; expected a whole number from 1 to 1000 (default 30)",
            "robot.yaml:33:53: error: `forward_kinematics.tolerance` is 0; expected the Gauss-Newton tolerance in m and rad (on the last step, or on the error its contraction with the one before estimates), a number > 0 (default 1e-10)",
        ],
    );
}

#[test]
fn drive_interface_fields() {
    expect(
        planar(&[(
            "gear_ratio: 10",
            "gear_ratio: 10\n  counts_per_revolution: -4096\n  direction: [1, -1, 0.5]\n  tension_sensor_range: [0, 150]\n  fault_hold_time: -0.1",
        )]),
        &[
            "robot.yaml:29:26: error: `drives.counts_per_revolution` is -4096; expected encoder counts per motor revolution, a number > 0 (default: none, the drives report radians)",
            "robot.yaml:30:14: error: `drives.direction` has 3 values for 4 cables; expected one entry per cable, 1 where a positive drive reading pays the cable out and -1 where it reels it in (default all 1)",
            "robot.yaml:30:14: error: `drives.direction` has 0.5 at [2]; expected one entry per cable, 1 where a positive drive reading pays the cable out and -1 where it reels it in (default all 1)",
            "robot.yaml:31:25: error: `drives.tension_sensor_range` is [0, 150], which does not contain the tension limits [10, 200]; expected [lo, hi] in N with lo <= tension.min and hi >= tension.max: load-pin readings outside it are faults (default [-tension.max/10, 2·tension.max])",
            "robot.yaml:32:20: error: `drives.fault_hold_time` is -0.1; expected seconds of controlled hold on a persisting fault before the motors stop, a number >= 0 (default 0.5)",
        ],
    );
    expect(
        planar(&[(
            "gear_ratio: 10",
            "gear_ratio: 10\n  direction: [1, -1, 1, 1]\n  tension_sensor_range: [5]",
        )]),
        &["robot.yaml:30:25: error: `drives.tension_sensor_range` has 1 value; expected [lo, hi] in N with lo <= tension.min and hi >= tension.max: load-pin readings outside it are faults (default [-tension.max/10, 2·tension.max])"],
    );
    expect(
        planar(&[(
            "gear_ratio: 10",
            "gear_ratio: 10\n  counts_per_revolution: 4096\n  direction: [1, -1, -1, 1]\n  tension_sensor_range: [-5, 250]\n  fault_hold_time: 0",
        )]),
        &[],
    );
}

#[test]
fn every_problem_is_reported_at_once() {
    expect(
        planar(&[
            ("name: planar4", "name: planar-4"),
            ("mass: 5.0", "mass: -5"),
            ("dt: 0.01", "dt: -0.01"),
            ("max: 200.0", "maxx: 200.0"),
        ]),
        &[
            "robot.yaml:4:7: error: `name` is `planar-4`; expected an identifier: ASCII letters, digits and _, not starting with a digit, at most 64 characters, not a Rust keyword",
            "robot.yaml:8:9: error: `platform.mass` is -5; expected the platform mass in kg, a number > 0",
            "robot.yaml:16:10: error: missing field `max` in `tension`; expected the maximum cable tension in N, a number above tension.min",
            "robot.yaml:16:23: error: unknown field `maxx` in `tension` (did you mean `max`?); expected one of min, max",
            "robot.yaml:19:7: error: `mpc.dt` is -0.01; expected the MPC sampling time in s, a number > 0 (default 0.01)",
        ],
    );
}

#[test]
fn estimation_fields_and_the_plant_section() {
    expect(
        planar(&[
            (
                "gear_ratio: 10",
                "gear_ratio: 10\n  cable_damping: 200\nplant: { integration_step: 0.5, load_pin_noise: -1, seed: 1.5, winch_time_constant: 0 }",
            ),
            ("tension_rate: 0.3", "tension_rate: 0.3\n  disturbance_gain: 2"),
        ]),
        &[
            "robot.yaml:26:21: error: `mpc.disturbance_gain` is 2; expected the gain L of the disturbance estimate, a number from 0 (off) to 1 (default 1 − exp(−dt / 0.1 s))",
            "robot.yaml:30:18: error: `drives.cable_damping` is given without `drives.cable_stiffness`; expected the cables' damping c in N s/m, a number > 0 given with drives.cable_stiffness, so that the twist accounts for the cables' stretch rate (default 2e-3 s · cable_stiffness)",
            "robot.yaml:31:28: error: `plant.integration_step` is 0.5, longer than `mpc.dt` (0.01); expected the plant's RK4 step in s, a number > 0, at most mpc.dt and at least mpc.dt / 1e4 (default 2e-4, shorter where the stiffest cable mode needs it; the simulator refuses a step too long for that mode)",
            "robot.yaml:31:49: error: `plant.load_pin_noise` is -1; expected the standard deviation of the plant's load-pin noise in N, a number >= 0 (default 0.5)",
            "robot.yaml:31:59: error: `plant.seed` is `1.5`, not a whole number; expected the seed of the plant's sensor noise, a whole number (default 1)",
        ],
    );
}

#[test]
fn generator_kernels() {
    expect(
        planar(&[("tension_rate: 0.3", "tension_rate: 0.3\ngenerator: { kernels: fast }")]),
        &["robot.yaml:26:23: error: `generator.kernels` is `fast`; expected `auto` (default: unrolled up to 4 QP variables, loops above), `unrolled` or `loops`"],
    );
}

/// A plant description holds only what differs from the controller's; its
/// problems are located in the plant file.
#[test]
fn plant_descriptions_are_laid_over_the_controller_description() {
    let base = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/hrpcable.yaml"
    ))
    .unwrap();
    let plant = cdpr_description::check_plant_source(
        "plant.yaml",
        b"platform:\n  mass: 34.5\ndrives: { cable_stiffness: 1.5e5 }\nplant: { seed: 9 }\n",
        "robots/hrpcable.yaml",
        &base,
    )
    .unwrap();
    assert_eq!(plant.robot.mass, 34.5);
    assert_eq!(
        plant.robot.inertia[(0, 0)],
        2.2,
        "the rest of `platform` stays"
    );
    assert_eq!(plant.robot.drives.cable_stiffness, Some(1.5e5));
    assert_eq!(
        plant.robot.drives.drum_radius, 0.075,
        "the rest of `drives` stays"
    );
    assert_eq!(plant.robot.cable_count(), 8);
    assert_eq!(plant.plant.seed, Some(9));
    let err = cdpr_description::check_plant_source(
        "plant.yaml",
        b"platform:\n  mass: 0\n  colour: red\n",
        "robots/hrpcable.yaml",
        &base,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("plant.yaml:2:9: error: `platform.mass` is 0"),
        "{err}"
    );
    assert!(
        err.contains("plant.yaml:3:3: error: unknown field `colour` in `platform`"),
        "{err}"
    );
}
