//! The tension loop's runtime file against `cdpr_reference::tension_loop`.

use super::tests::Rng;
use nalgebra::{DMatrix, DVector};

/// The tension loop against the reference's, over periods of random
/// set-points, tensions, W and ẋ_MPC (the integral's anti-windup and the
/// velocity clamp both reached), with no history (U = 0) and with two
/// corrections in flight, with and without a stiffness.
fn tension_loop_matches<const U: usize>(weights: [f64; U], rng: &mut Rng) {
    use super::point::{
        tension_loop, CABLES, DOF, DT, LENGTH_PER_MOTOR_RADIAN, MAX_MOTOR_VELOCITY,
        TENSION_INTEGRAL_LIMIT, TENSION_KI, TENSION_KP,
    };
    use cdpr_reference::robot::TensionLoopParams;
    use cdpr_reference::tension_loop::TensionLoop;
    let mut robot = cdpr_reference::examples::planar_robot();
    robot.cables.truncate(CABLES);
    robot.tension_loop = TensionLoopParams {
        kp: TENSION_KP,
        ki: TENSION_KI,
        integral_limit: TENSION_INTEGRAL_LIMIT,
    };
    (robot.drives.drum_radius, robot.drives.gear_ratio) = (0.05, 5.0);
    robot.drives.max_motor_velocity = MAX_MOTOR_VELOCITY;
    assert_eq!(
        robot.drives.length_per_motor_radian(),
        LENGTH_PER_MOTOR_RADIAN
    );
    let mut theirs = TensionLoop {
        integral: DVector::zeros(CABLES),
        history: vec![DVector::zeros(CABLES); U],
        weights: weights.to_vec(),
    };
    let (mut integral, mut history) = ([0.0; CABLES], [[0.0; CABLES]; U]);
    let (mut clamped, mut saturated) = (false, false);
    for period in 0..300 {
        let mut draw = |scale: f64| scale * (2.0 * rng.next() - 1.0);
        let setpoints: [f64; CABLES] = std::array::from_fn(|_| 100.0 + draw(80.0));
        let measured: [f64; CABLES] = std::array::from_fn(|_| 100.0 + draw(80.0));
        let w: [[f64; CABLES]; DOF] = std::array::from_fn(|_| std::array::from_fn(|_| draw(1.0)));
        let twist: [f64; DOF] = std::array::from_fn(|_| draw(0.3));
        let stiffness: [f64; CABLES] = std::array::from_fn(|_| 2e4 * (1.0 + draw(0.5)));
        let stiffness = (period % 3 != 2).then_some(stiffness);
        let ours = tension_loop(
            &mut integral,
            &mut history,
            &weights,
            &setpoints,
            &measured,
            stiffness.as_ref(),
            &w,
            &twist,
        );
        let expected = theirs.update(
            &robot,
            &DVector::from_column_slice(&setpoints),
            &DVector::from_column_slice(&measured),
            &DMatrix::from_fn(DOF, CABLES, |r, i| w[r][i]),
            &DVector::from_column_slice(&twist),
            DT,
            stiffness.map(|k| DVector::from_column_slice(&k)).as_ref(),
        );
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
        for i in 0..CABLES {
            assert!(
                close(ours[i], expected[i]),
                "U {U} period {period}: {ours:?} vs {expected}"
            );
            assert!(
                close(integral[i], theirs.integral[i]),
                "U {U} period {period}"
            );
            for (c, d) in history.iter().zip(theirs.history.iter()) {
                assert!(close(c[i], d[i]), "U {U} period {period}: history");
            }
            clamped |= integral[i].abs() == TENSION_INTEGRAL_LIMIT;
            saturated |= ours[i].abs() == MAX_MOTOR_VELOCITY;
        }
    }
    assert!(clamped && saturated, "U {U}: the limits were never reached");
}

#[test]
fn the_tension_loop_matches_the_reference() {
    let mut rng = Rng(23);
    tension_loop_matches([], &mut rng);
    tension_loop_matches([0.6, 0.25], &mut rng);
}
