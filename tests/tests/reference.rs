//! The reference implementation against its own equations, for every bundled robot.

use cdpr_reference::controller::{Controller, Measurements, StepStatus};
use cdpr_reference::discrete::discrete_model;
use cdpr_reference::distribution::holding_tensions;
use cdpr_reference::dynamics::platform_dynamics;
use cdpr_reference::forward_kinematics::{forward_kinematics, ForwardKinematicsError};
use cdpr_reference::kinematics::{cable_lengths, length_jacobian, pose_rate_map, wrench_matrix};
use cdpr_reference::prediction::{condensed_prediction, hold_reference, mpc_qp};
use cdpr_reference::qp::clarabel::ClarabelSolver;
use cdpr_reference::qp::{active_set, Bound, BoxQp, BoxQpSolver, QpStatus};
use cdpr_reference::robot::Robot;
use cdpr_tests::*;
use nalgebra::DVector;

/// l̇ = −Wᵀ ẋ: central differences of l along x(t) = x + t·T(ψ)·ẋ.
#[test]
fn wrench_matrix_matches_finite_differences_of_lengths() {
    for (name, robot) in bundled_robots() {
        let mut rng = rng(1);
        for _ in 0..500 {
            let pose = random_pose(&robot, &mut rng, 1.0);
            let twist = random_twist(&robot, &mut rng, 1.0);
            let rates = pose_rate_map(&robot, &pose).try_inverse().unwrap() * &twist;
            let h = 1e-6;
            let dl = (cable_lengths(&robot, &(&pose + &rates * h))
                - cable_lengths(&robot, &(&pose - &rates * h)))
                / (2.0 * h);
            let predicted = -(wrench_matrix(&robot, &pose).transpose() * &twist);
            let err = (&dl - &predicted).amax();
            assert!(err < 1e-7, "{name}: |l̇ + Wᵀẋ| = {err:e} at {pose}");
        }
    }
}

/// The mass matrix is symmetric positive definite and the gravity wrench is m g⃗ with its moment.
#[test]
fn dynamics_terms_have_their_structure() {
    for (name, robot) in bundled_robots() {
        let mut rng = rng(2);
        for _ in 0..100 {
            let pose = random_pose(&robot, &mut rng, 1.0);
            let twist = random_twist(&robot, &mut rng, 1.0);
            let d = platform_dynamics(&robot, &pose, &twist);
            let m = &d.mass_matrix;
            assert!(
                (m - m.transpose()).amax() < 1e-12,
                "{name}: M not symmetric"
            );
            assert!(
                m.clone().cholesky().is_some(),
                "{name}: M not positive definite"
            );
            assert!((d.gravity[0] - robot.mass * robot.gravity[0]).abs() < 1e-12);
            assert!((d.gravity[1] - robot.mass * robot.gravity[1]).abs() < 1e-12);
            // C ẋ does no work on the platform at the centre of mass: ẋᵀ C ẋ = 0 for c = 0.
            if robot.center_of_mass.norm() == 0.0 {
                assert!(twist.dot(&d.coriolis).abs() < 1e-9 * (1.0 + d.coriolis.norm()));
            }
        }
    }
}

/// Y = D y + E U + F equals the recursion of eq. (3) with τ held after h_c,
/// and with each move held for b periods (move blocking, b = 2 and 5 with
/// h_p = 6b).
#[test]
fn condensed_prediction_equals_explicit_rollout() {
    for (name, robot) in bundled_robots() {
        for (blocking, cases) in [(robot.mpc.move_blocking, 200), (2, 50), (5, 50)] {
            condensed_prediction_rollout(&name, &robot, blocking, cases);
        }
    }
}

fn condensed_prediction_rollout(name: &str, robot: &Robot, blocking: usize, cases: usize) {
    {
        let mut rng = rng(3);
        let (m, hp, hc) = (
            robot.cable_count(),
            if blocking == robot.mpc.move_blocking {
                robot.mpc.prediction_horizon
            } else {
                6 * blocking
            },
            robot.mpc.control_horizon,
        );
        let s = robot.state_dim();
        for _ in 0..cases {
            let y0 = state(
                &random_pose(robot, &mut rng, 1.0),
                &random_twist(robot, &mut rng, 0.5),
            );
            let model = discrete_model(robot, &y0).unwrap();
            let pred = condensed_prediction(&model, hp, hc, blocking);
            let u = DVector::from_fn(m * hc, |_, _| rng_tension(robot, &mut rng));
            let condensed = pred.predict(&y0, &u);
            let mut y = y0.clone();
            for k in 0..hp {
                let j = (k / blocking).min(hc - 1);
                let tau = u.rows(j * m, m).into_owned();
                y = model.step(&y, &tau);
                let block = condensed.rows(k * s, s);
                let err = (&y - block).amax() / (1.0 + y.amax());
                assert!(
                    err < 1e-12,
                    "{name}, b = {blocking}: step {k} differs by {err:e}"
                );
            }
        }
    }
}

fn rng_tension(robot: &Robot, rng: &mut rand::rngs::StdRng) -> f64 {
    robot.tension_min + (robot.tension_max - robot.tension_min) * 0.5 * (1.0 + sym(rng))
}

/// The semi-implicit Euler scheme documented in `discrete`: the pose moves with the new twist.
#[test]
fn discrete_model_is_semi_implicit_euler() {
    for (name, robot) in bundled_robots() {
        let n = robot.dof();
        let mut rng = rng(4);
        let pose = random_pose(&robot, &mut rng, 0.5);
        let twist = random_twist(&robot, &mut rng, 0.3);
        let y = state(&pose, &twist);
        let tau = random_tensions(&robot, &mut rng);
        let model = discrete_model(&robot, &y).unwrap();
        let next = model.step(&y, &tau);
        let d = platform_dynamics(&robot, &pose, &twist);
        let accel = d.mass_matrix.clone().try_inverse().unwrap()
            * (wrench_matrix(&robot, &pose) * &tau + &d.gravity - &d.coriolis);
        let dt = robot.mpc.dt;
        let new_twist = &twist + &accel * dt;
        let new_pose =
            &pose + pose_rate_map(&robot, &pose).try_inverse().unwrap() * &new_twist * dt;
        assert!((next.rows(n, n) - &new_twist).amax() < 1e-12, "{name}");
        assert!((next.rows(0, n) - &new_pose).amax() < 1e-12, "{name}");
    }
}

/// A random MPC QP: a state across the workspace and a reference up to `reach` away.
fn random_qp(robot: &Robot, rng: &mut rand::rngs::StdRng, reach: f64) -> BoxQp {
    let (n, hp) = (robot.dof(), robot.mpc.prediction_horizon);
    let pose = random_pose(robot, rng, 1.0);
    let twist = random_twist(robot, rng, 0.5);
    let y = state(&pose, &twist);
    let model = discrete_model(robot, &y).unwrap();
    let pred = condensed_prediction(
        &model,
        hp,
        robot.mpc.control_horizon,
        robot.mpc.move_blocking,
    );
    let goal = &pose + random_twist(robot, rng, reach);
    let mut reference = hold_reference(robot, &goal);
    for k in 0..hp {
        let v = random_twist(robot, rng, reach);
        reference.rows_mut(2 * n * k + n, n).copy_from(&v);
    }
    mpc_qp(robot, &pred, &y, &reference, &random_tensions(robot, rng))
}

#[test]
fn active_set_matches_clarabel_and_satisfies_kkt() {
    for (name, robot) in bundled_robots() {
        let mut rng = rng(5);
        let scale = robot.tension_max;
        let mut many_active = 0;
        let mut warm: Option<Vec<Bound>> = None;
        let mut worst_gap: f64 = 0.0;
        let mut worst_kkt: f64 = 0.0;
        let mut max_iterations = 0;
        let count = 1000;
        for k in 0..count {
            // From tracking errors of millimetres to metres: the larger ones
            // saturate heavily whatever the weights (derived ones are softer).
            let reach = [0.002, 0.05, 0.5, 2.0][k % 4];
            let qp = random_qp(&robot, &mut rng, reach);
            // Exactness is what is tested here, not the cap (gantry8 has a tight one).
            let ours = active_set::solve(&qp, warm.as_deref(), 1000);
            assert_eq!(ours.status, QpStatus::Optimal, "{name}: QP {k} not solved");
            let kkt = qp.kkt_residual(&ours.x);
            assert!(kkt < 1e-9, "{name}: QP {k} KKT residual {kkt:e}");
            let theirs = ClarabelSolver
                .solve_box_qp(&qp, None)
                .unwrap_or_else(|e| panic!("{name}: Clarabel failed on QP {k}: {e}"));
            assert_eq!(theirs.status, QpStatus::Optimal, "{name}: QP {k}");
            let gap = (&ours.x - &theirs.x).amax() / scale;
            // An interior-point solution is accurate to its own tolerance:
            // where the two differ beyond 1e-6, ours must be the better one
            // (no higher objective, a KKT residual no larger than Clarabel's).
            let objective =
                |x: &nalgebra::DVector<f64>| 0.5 * x.dot(&(&qp.hessian * x)) + qp.gradient.dot(x);
            let theirs_kkt = qp.kkt_residual(&theirs.x);
            assert!(
                gap < 1e-6
                    || (gap < 1e-4
                        && kkt <= theirs_kkt
                        && objective(&ours.x) <= objective(&theirs.x) + 1e-12 * objective(&theirs.x).abs().max(1.0)),
                "{name}: QP {k} differs from Clarabel by {gap:e} (relative; KKT ours {kkt:e}, Clarabel's {theirs_kkt:e})"
            );
            assert!(ours
                .x
                .iter()
                .zip(qp.lower.iter().zip(qp.upper.iter()))
                .all(|(x, (l, u))| l <= x && x <= u));
            let active = ours
                .active_set
                .iter()
                .filter(|b| **b != Bound::Free)
                .count();
            if active >= robot.cable_count() {
                many_active += 1;
            }
            worst_gap = worst_gap.max(gap);
            worst_kkt = worst_kkt.max(kkt);
            max_iterations = max_iterations.max(ours.iterations);
            warm = Some(ours.active_set);
        }
        eprintln!(
            "{name}: {count} QPs, {many_active} with >= m active bounds, max gap {worst_gap:.2e}, max KKT {worst_kkt:.2e}, max iterations {max_iterations}"
        );
        assert!(
            many_active >= count / 5,
            "{name}: only {many_active} QPs had many active bounds"
        );
    }
}

/// A warm start changes the path, never the answer; a cap returns a feasible point.
#[test]
fn warm_start_and_iteration_cap() {
    let (name, robot) = bundled_robots().remove(0);
    let mut rng = rng(6);
    for _ in 0..200 {
        let qp = random_qp(&robot, &mut rng, 0.5);
        let cold = active_set::solve(&qp, None, 1000);
        let guess: Vec<Bound> = (0..qp.size())
            .map(|i| [Bound::Free, Bound::Lower, Bound::Upper][(i * 7 + 3) % 3])
            .collect();
        let warm = active_set::solve(&qp, Some(&guess), 1000);
        assert_eq!(cold.status, QpStatus::Optimal);
        assert_eq!(warm.status, QpStatus::Optimal);
        assert!(
            (&cold.x - &warm.x).amax() < 1e-9 * robot.tension_max,
            "{name}"
        );
        let capped = active_set::solve(&qp, None, 1);
        if cold.iterations > 1 {
            assert_eq!(capped.status, QpStatus::IterationLimit);
        }
        assert!(capped
            .x
            .iter()
            .all(|&x| x >= robot.tension_min && x <= robot.tension_max));
    }
}

#[test]
fn forward_kinematics_recovers_poses_and_rejects_inconsistent_lengths() {
    for (name, robot) in bundled_robots() {
        let mut rng = rng(7);
        let mut worst: f64 = 0.0;
        for k in 0..300 {
            let pose = random_pose(&robot, &mut rng, 1.0);
            let lengths = cable_lengths(&robot, &pose);
            // Cold from home for some, warm from a nearby pose for the others.
            let start = if k % 2 == 0 {
                robot.home.clone()
            } else {
                &pose + random_twist(&robot, &mut rng, 0.01)
            };
            let fk = forward_kinematics(&robot, &lengths, &start)
                .unwrap_or_else(|e| panic!("{name}: {e} for pose {pose}"));
            let err = (&fk.pose - &pose).amax();
            worst = worst.max(err);
            assert!(err < 1e-9, "{name}: recovered pose off by {err:e}");

            // Lengths no pose explains: l(x) plus 0.1 m orthogonal to the range of
            // ∂l/∂x, so that x is stationary for the residual and the residual is 0.1 m.
            let jac = length_jacobian(&robot, &pose);
            let projector =
                &jac * (jac.transpose() * &jac).try_inverse().unwrap() * jac.transpose();
            let raw = DVector::from_fn(robot.cable_count(), |_, _| sym(&mut rng));
            let orthogonal = &raw - &projector * &raw;
            let offset = &orthogonal * (0.1 / orthogonal.amax());
            match forward_kinematics(&robot, &(&lengths + &offset), &pose) {
                Err(ForwardKinematicsError::Inconsistent { residual, .. }) => {
                    assert!(residual > robot.forward_kinematics.residual_limit)
                }
                other => panic!("{name}: inconsistent lengths gave {other:?}"),
            }
        }
        let nan = DVector::from_element(robot.cable_count(), f64::NAN);
        assert_eq!(
            forward_kinematics(&robot, &nan, &robot.home),
            Err(ForwardKinematicsError::NonFiniteInput)
        );
        eprintln!("{name}: worst forward-kinematics error {worst:.2e}");
    }
}

/// Measured lengths carry noise, so the least-squares residual is not zero
/// and Gauss-Newton converges linearly: stopping on the error the last two
/// steps' contraction estimates returns the least-squares pose (the same
/// solve run to 1e-14) to about the tolerance, and from a start a period's
/// motion away it saves the confirming iteration. An estimate, not a bound:
/// the max-norm ratio of two steps misjudges a rate that differs between
/// directions, by up to 2.5× here (gantry8; hrpcable 1.24×, spatial7 0.82×,
/// planar4 0.04×); the test allows 4×.
#[test]
fn forward_kinematics_stops_within_the_tolerance_of_the_least_squares_pose() {
    for (name, robot) in bundled_robots() {
        let mut rng = rng(11);
        let mut tight = robot.clone();
        tight.forward_kinematics.tolerance = 1e-14;
        let (mut iterations, mut tight_iterations) = (0, 0);
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let pose = random_pose(&robot, &mut rng, 1.0);
            let noise = DVector::from_fn(robot.cable_count(), |_, _| 1e-4 * sym(&mut rng));
            let lengths = cable_lengths(&robot, &pose) + noise;
            let start = &pose + random_twist(&robot, &mut rng, 0.002);
            let fk = forward_kinematics(&robot, &lengths, &start)
                .unwrap_or_else(|e| panic!("{name}: {e} for pose {pose}"));
            let exact = forward_kinematics(&tight, &lengths, &start).unwrap();
            let err = (&fk.pose - &exact.pose).amax();
            worst = worst.max(err / robot.forward_kinematics.tolerance);
            assert!(
                err <= 4.0 * robot.forward_kinematics.tolerance,
                "{name}: {err:e} from the least-squares pose"
            );
            iterations += fk.iterations;
            tight_iterations += exact.iterations;
        }
        eprintln!("{name}: {iterations} iterations ({tight_iterations} to 1e-14), worst error {worst:.2} of the tolerance");
        assert!(
            iterations < tight_iterations,
            "{name}: {iterations} vs {tight_iterations}"
        );
    }
    use cdpr_reference::forward_kinematics::{contraction_error, CONTRACTION_LIMIT};
    assert_eq!(contraction_error(1e-8, None), None);
    assert_eq!(contraction_error(1e-8, Some(1e-8)), None);
    assert_eq!(contraction_error(f64::NAN, Some(1e-4)), None);
    assert_eq!(contraction_error(0.0, Some(0.0)), None);
    let e = contraction_error(1e-8, Some(1e-4)).unwrap();
    assert!((e - 1e-12 / (1.0 - 1e-4)).abs() < 1e-24, "{e:e}");
    assert!(contraction_error(CONTRACTION_LIMIT, Some(1.0)).is_some());
}

/// At rest at home with the holding tensions measured, the controller keeps them (J_D and J_U balance).
#[test]
fn controller_holds_home_and_reports_faults() {
    for (name, robot) in bundled_robots() {
        let m = robot.cable_count();
        let mut controller = Controller::new(robot.clone());
        let hold = holding_tensions(&robot, &robot.home).unwrap();
        let measurements = Measurements {
            motor_positions: controller.motor_positions_at(&robot.home),
            motor_velocities: DVector::zeros(m),
            tensions: hold.clone(),
        };
        let reference = hold_reference(&robot, &robot.home);
        let out = controller.step(&measurements, &reference);
        assert_eq!(out.diagnostics.status, StepStatus::Ok, "{name}");
        assert!((&out.pose - &robot.home).amax() < 1e-9, "{name}");
        // The balance: W τ_d + g ≈ 0 (the MPC's input keeps the platform still).
        let n = robot.dof();
        let g = platform_dynamics(&robot, &robot.home, &DVector::zeros(n)).gravity;
        let residual = (wrench_matrix(&robot, &robot.home) * &out.tension_setpoints + g).amax();
        assert!(
            residual < 0.05 * robot.mass * 9.81,
            "{name}: net wrench {residual}"
        );
        // K_U trades a few newtons of balance for smaller tensions: the platform may start to sag by mm/s.
        assert!(
            out.mpc_twist.amax() < 1e-2,
            "{name}: predicted twist {}",
            out.mpc_twist
        );

        let mut bad = measurements.clone();
        bad.tensions[0] = f64::NAN;
        let faulty = controller.step(&bad, &reference);
        assert_eq!(faulty.diagnostics.status, StepStatus::NonFiniteInput);
        assert!(faulty.motor_velocity_commands.iter().all(|v| *v == 0.0));
        assert_eq!(faulty.tension_setpoints, out.tension_setpoints);

        let mut far = measurements.clone();
        far.motor_positions[0] += 0.5 / robot.drives.length_per_motor_radian();
        let lost = controller.step(&far, &reference);
        assert_eq!(
            lost.diagnostics.status,
            StepStatus::ForwardKinematicsFailed,
            "{name}"
        );
        assert!(lost
            .tension_setpoints
            .iter()
            .all(|&t| t >= robot.tension_min && t <= robot.tension_max));
    }
}

/// On a layout whose cables barely see the platform's yaw
/// (`tests/layouts/radial_box.yaml`), lengths a few tenths of a millimetre
/// inconsistent make plain Gauss-Newton overshoot the least-squares pose in
/// yaw by more each iteration, or creep to it at 0.6 of the last step per
/// iteration (the cap was reached both ways); the secant step lands on it,
/// and fails nowhere plain Gauss-Newton converges.
#[test]
fn forward_kinematics_converges_where_gauss_newton_is_slow() {
    let robot = load("tests/layouts/radial_box.yaml");
    let mut rng = rng(5);
    // Gauss-Newton without the secant (whole steps, the same stopping
    // rule): whether the case needs it.
    let plain = |lengths: &DVector<f64>, start: &DVector<f64>| {
        let mut pose = start.clone();
        for _ in 0..robot.forward_kinematics.max_iterations {
            let r = cable_lengths(&robot, &pose) - lengths;
            let step = cdpr_reference::forward_kinematics::least_squares(
                &length_jacobian(&robot, &pose),
                &(-r),
            )?;
            pose += &step;
            if step.amax() <= robot.forward_kinematics.tolerance {
                return Some(pose);
            }
        }
        None
    };
    let (mut plain_failed, mut failed, mut elsewhere) = (0, 0, 0);
    for trial in 0..200 {
        let pose = random_pose(&robot, &mut rng, 0.5);
        let j = length_jacobian(&robot, &pose);
        // A length error the pose cannot explain (orthogonal to ∂l/∂x's range),
        // 0.1-0.5 mm, and a start a few millimetres and milliradians away.
        let svd = j.clone().svd(true, false);
        let u = svd.u.unwrap();
        let mut inconsistent = DVector::from_fn(robot.cable_count(), |_, _| sym(&mut rng));
        for k in 0..robot.dof() {
            let c = u.column(k).dot(&inconsistent);
            inconsistent -= u.column(k) * c;
        }
        let size = 1e-4 + 4e-4 * (trial as f64 / 200.0);
        let lengths = cable_lengths(&robot, &pose) + &inconsistent * (size / inconsistent.amax());
        let start = &pose + random_twist(&robot, &mut rng, 0.005);
        let plain_converged = plain(&lengths, &start).is_some();
        plain_failed += usize::from(!plain_converged);
        match forward_kinematics(&robot, &lengths, &start) {
            Ok(fk) => {
                // The pose itself is a stationary point of the fit (the error
                // is orthogonal to the Jacobian's range there), a minimum
                // unless the residual's curvature makes it a saddle: the pose
                // found is it, or one that fits better.
                let fit = |x: &DVector<f64>| (cable_lengths(&robot, x) - &lengths).norm();
                let err = (&fk.pose - &pose).amax();
                assert!(
                    err < 1e-6 || fit(&fk.pose) < fit(&pose) - 1e-12,
                    "trial {trial}: {err:e} from the pose {pose}, fitting no better"
                );
                elsewhere += usize::from(err >= 1e-6);
            }
            // Never where plain Gauss-Newton converges.
            Err(e) => {
                assert!(
                    !plain_converged,
                    "trial {trial}: {e}, plain Gauss-Newton converged"
                );
                failed += 1;
            }
        }
    }
    eprintln!("of 200: plain Gauss-Newton failed on {plain_failed}, with the secant {failed}; {elsewhere} found a better fit than the pose");
    // Measured: 24 and 5 of 200. What is left is two directions the cables
    // barely see creeping at different rates (0.95-0.97 of the last step
    // each), which a secant along one does not resolve; a Newton step with
    // the residual's curvature would.
    assert!(
        plain_failed >= 10 && 3 * failed <= plain_failed,
        "plain {plain_failed}, with the secant {failed}"
    );
    use cdpr_reference::forward_kinematics::secant_scale;
    let step = |v: f64| DVector::from_vec(vec![0.0, 0.0, v]);
    let previous = step(1e-7);
    // Reversed and 1.25 times as long: c = 2.25, the step scaled by 1/c.
    assert!((secant_scale(&step(-1.25e-7), 1.25e-7, &previous, 1.0) - 1.0 / 2.25).abs() < 1e-12);
    // Repeating 0.62 of the last: c = 0.38, scaled by 1/c.
    assert!((secant_scale(&step(0.62e-7), 0.62e-7, &previous, 1.0) - 1.0 / 0.38).abs() < 1e-12);
    // A contraction, a step growing the same way, one nearly equal to the
    // last (no evidence of a rate) or a turn aside are taken whole.
    for (s, full) in [
        (-1e-9, 1e-9),
        (2e-7, 2e-7),
        (0.95e-7, 0.95e-7),
        (0.2e-7, 0.2e-7),
    ] {
        assert_eq!(secant_scale(&step(s), full, &previous, 1.0), 1.0, "{s:e}");
    }
    let aside = DVector::from_vec(vec![1e-7, 0.0, 0.0]);
    assert_eq!(secant_scale(&aside, 1e-7, &previous, 1.0), 1.0);
    assert_eq!(secant_scale(&step(-1.25e-7), f64::NAN, &previous, 1.0), 1.0);
    // After a halved step that left a rate of −0.8 (c = 3.6): scaled by 1/c.
    assert!((secant_scale(&step(-0.8e-7), 0.8e-7, &previous, 0.5) - 0.5 / 1.8).abs() < 1e-12);
    // Never more than SECANT_MAX_SCALE, however large the last scale.
    assert_eq!(
        secant_scale(&step(0.8e-7), 0.8e-7, &previous, 5.0),
        cdpr_reference::forward_kinematics::SECANT_MAX_SCALE
    );
}
