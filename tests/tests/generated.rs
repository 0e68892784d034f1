//! The generated controllers against the reference: golden files, and the
//! same step on random inputs for every robot in `robots/`.

use cdpr_codegen::regen::{generated_files, out_of_date, stale_files, write_if_changed};
use cdpr_reference::controller::{Controller, Measurements, StepStatus};
use cdpr_reference::kinematics::{pose_rate_map, wrench_matrix};
use cdpr_reference::qp::Bound;
use cdpr_reference::robot::Robot;
use cdpr_reference::tension_limits::TensionLimitsError;
use cdpr_tests::adapter::{GeneratedController, GeneratedOutput};
use cdpr_tests::*;
use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::Rng;

/// Every byte of `generated/` is what the generator makes of `robots/` today.
#[test]
fn golden_files_are_up_to_date() {
    let root = root();
    let files = generated_files(&root).unwrap_or_else(|e| panic!("{e}"));
    if std::env::var_os("CDPR_BLESS").is_some_and(|v| v == "1") {
        for path in stale_files(&root, &files) {
            std::fs::remove_file(root.join(&path)).expect("remove stale file");
        }
        write_if_changed(&root, &files).expect("write generated/");
        return;
    }
    let problems: Vec<String> = out_of_date(&root, &files)
        .into_iter()
        .map(|s| format!("{} {}", s.path, s.problem))
        .collect();
    assert!(
        problems.is_empty(),
        "generated/ is out of date:\n  {}\nrun `cargo run --bin cdpr -- regen` or `CDPR_BLESS=1 cargo test -p cdpr-tests --test generated golden`, then rebuild",
        problems.join("\n  ")
    );
}

/// Generating twice gives the same bytes (no hash-map order, no timestamps).
#[test]
fn generation_is_deterministic() {
    let root = root();
    let first = generated_files(&root).unwrap();
    let second = generated_files(&root).unwrap();
    assert_eq!(first, second);
    for file in &first {
        assert!(
            file.contents.starts_with("// @generated"),
            "{} does not start with an @generated line",
            file.path
        );
    }
}

/// How one random case was built (for the failure message and the tallies).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Case {
    /// Exact lengths, warm FK start near the pose.
    Nominal,
    /// Lengths off by up to 0.1 mm: FK converges to a least-squares pose.
    NoisyLengths,
    /// FK from home.
    ColdStart,
    /// Lengths off by 10 cm on one cable: FK must refuse them.
    InconsistentLengths,
    /// A NaN or infinity somewhere in the inputs.
    NonFinite,
}

struct Inputs {
    case: Case,
    measurements: Measurements,
    reference: DVector<f64>,
    previous: Option<DVector<f64>>,
    active_set: Option<Vec<Bound>>,
    last_pose: Option<DVector<f64>>,
}

fn random_inputs(robot: &Robot, controller: &Controller, k: usize, rng: &mut StdRng) -> Inputs {
    let (n, m, hp) = (
        robot.dof(),
        robot.cable_count(),
        robot.mpc.prediction_horizon,
    );
    let case = match k % 20 {
        0..=13 => Case::Nominal,
        14 | 15 => Case::NoisyLengths,
        16 | 17 => Case::ColdStart,
        18 => Case::InconsistentLengths,
        _ => Case::NonFinite,
    };
    let spread = if case == Case::ColdStart { 0.3 } else { 1.0 };
    let pose = random_pose(robot, rng, spread);
    let twist = random_twist(robot, rng, 0.5);
    let mut positions = controller.motor_positions_at(&pose);
    let per_radian = robot.drives.length_per_motor_radian();
    match case {
        Case::NoisyLengths => {
            for q in positions.iter_mut() {
                *q += 1e-4 * sym(rng) / per_radian;
            }
        }
        Case::InconsistentLengths => {
            let i = rng.random_range(0..m);
            positions[i] += 0.1 / per_radian;
        }
        _ => {}
    }
    let rates = -(wrench_matrix(robot, &pose).transpose() * &twist);
    let velocities = rates / per_radian;
    let mut tensions = random_tensions(robot, rng);
    if rng.random_bool(0.1) {
        // Load pins outside the limits (a slack cable, an overload): z is clamped.
        let i = rng.random_range(0..m);
        tensions[i] = if rng.random_bool(0.5) {
            0.0
        } else {
            robot.tension_max * 1.5
        };
    }
    let reach = [0.002, 0.05, 0.5][k % 3];
    let goal = &pose + random_twist(robot, rng, reach);
    let mut reference = DVector::zeros(2 * n * hp);
    for j in 0..hp {
        let wobble = random_twist(robot, rng, reach * 0.1);
        reference
            .rows_mut(2 * n * j, n)
            .copy_from(&(&goal + wobble));
        reference
            .rows_mut(2 * n * j + n, n)
            .copy_from(&random_twist(robot, rng, reach));
    }
    let mut measurements = Measurements {
        motor_positions: positions,
        motor_velocities: velocities,
        tensions,
    };
    if case == Case::NonFinite {
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][rng.random_range(0..3)];
        match rng.random_range(0..4) {
            0 => measurements.motor_positions[rng.random_range(0..m)] = bad,
            1 => measurements.motor_velocities[rng.random_range(0..m)] = bad,
            2 => measurements.tensions[rng.random_range(0..m)] = bad,
            _ => reference[rng.random_range(0..2 * n * hp)] = bad,
        }
    }
    let previous = rng.random_bool(0.7).then(|| random_tensions(robot, rng));
    let active_set = rng
        .random_bool(0.6)
        .then(|| random_bounds(robot.qp_size(), rng));
    let last_pose = (case != Case::ColdStart).then(|| &pose + random_twist(robot, rng, 0.01));
    Inputs {
        case,
        measurements,
        reference,
        previous,
        active_set,
        last_pose,
    }
}

/// Tallies of what the random cases exercised, so that a regression in the
/// generator of inputs (everything Ok, or everything a fault) shows.
#[derive(Default, Debug)]
struct Coverage {
    cases: usize,
    by_status: std::collections::BTreeMap<String, usize>,
    saturated: usize,
    iteration_mismatch: usize,
    worst_tension: f64,
    worst_pose: f64,
    worst_command: f64,
    max_iterations: usize,
    /// Cases whose forward kinematics took 10 or more iterations (the
    /// bundled robots' take 2-6 warm-started; a secant step's case).
    long_fk: usize,
    /// Cases where the two took different numbers of FK iterations.
    fk_iteration_mismatch: usize,
}

/// Which case and which step of it is compared.
struct At {
    k: usize,
    step: usize,
    case: Case,
}

fn compare(
    name: &str,
    robot: &Robot,
    at: At,
    ours: &GeneratedOutput,
    theirs: &cdpr_reference::controller::StepOutput,
    coverage: &mut Coverage,
) {
    let context = || format!("{name}: case {} ({:?}), step {}", at.k, at.case, at.step);
    assert_eq!(
        ours.status,
        theirs.diagnostics.status,
        "{}: status differs",
        context()
    );
    assert_eq!(
        ours.qp_status,
        theirs.diagnostics.qp_status,
        "{}: QP status differs",
        context()
    );
    let tension = (&ours.tension_setpoints - &theirs.tension_setpoints).amax();
    let pose = (&ours.pose - &theirs.pose).amax();
    let twist = (&ours.twist - &theirs.twist).amax();
    assert!(pose <= 1e-9, "{}: pose differs by {pose:e}", context());
    assert!(twist <= 1e-8, "{}: twist differs by {twist:e}", context());
    assert!(
        tension <= 1e-6,
        "{}: τ_d differs by {tension:e} N (pose by {pose:e}, twist by {twist:e}, fk iterations {} vs {}, qp iterations {} vs {})\n generated {}\n reference {}",
        context(),
        ours.fk_iterations,
        theirs.diagnostics.fk_iterations,
        ours.qp_iterations,
        theirs.diagnostics.qp_iterations,
        ours.tension_setpoints.transpose(),
        theirs.tension_setpoints.transpose()
    );
    for t in ours.tension_setpoints.iter() {
        assert!(
            (robot.tension_min..=robot.tension_max).contains(t),
            "{}: τ_d = {t} outside the limits",
            context()
        );
    }
    // q̇_d = (G/r)·(−Wᵀ ẋ_MPC + loop terms): equal up to the τ_d tolerance times the loop gains.
    let scale = 1.0 + theirs.motor_velocity_commands.amax();
    let command = (&ours.motor_velocity_commands - &theirs.motor_velocity_commands).amax() / scale;
    assert!(
        command <= 1e-6,
        "{}: q̇_d differs by {command:e} (relative)",
        context()
    );
    let mpc_twist = (&ours.mpc_twist - &theirs.mpc_twist).amax();
    assert!(
        mpc_twist <= 1e-8,
        "{}: ẋ_MPC differs by {mpc_twist:e}",
        context()
    );
    assert!(
        ours.motor_velocity_commands
            .iter()
            .chain(ours.mpc_twist.iter())
            .all(|v| v.is_finite()),
        "{}: non-finite output",
        context()
    );
    if ours.qp_iterations != theirs.diagnostics.qp_iterations
        || ours.active_set != theirs.diagnostics.active_set
    {
        coverage.iteration_mismatch += 1;
    }
    coverage.cases += 1;
    *coverage
        .by_status
        .entry(format!("{:?}", ours.status))
        .or_default() += 1;
    if ours
        .active_set
        .iter()
        .filter(|b| **b != Bound::Free)
        .count()
        >= robot.cable_count()
    {
        coverage.saturated += 1;
    }
    coverage.worst_tension = coverage.worst_tension.max(tension);
    coverage.worst_pose = coverage.worst_pose.max(pose);
    coverage.worst_command = coverage.worst_command.max(command);
    coverage.max_iterations = coverage.max_iterations.max(ours.qp_iterations);
    coverage.long_fk += usize::from(theirs.diagnostics.fk_iterations >= 10);
    coverage.fk_iteration_mismatch +=
        usize::from(ours.fk_iterations != theirs.diagnostics.fk_iterations);
}

/// The warm start, the previous set-points and the last pose of `inputs`
/// (those it sets) given to both controllers.
fn set_up_alike<G: GeneratedController>(
    reference_controller: &mut Controller,
    generated: &mut G,
    inputs: &Inputs,
) {
    if let Some(previous) = &inputs.previous {
        reference_controller.set_previous_setpoints(previous.clone());
        generated.set_previous_setpoints(previous);
    }
    if let Some(active_set) = &inputs.active_set {
        reference_controller.set_active_set(active_set.clone());
        generated.set_active_set(active_set);
    }
    if let Some(pose) = &inputs.last_pose {
        reference_controller.set_last_pose(pose.clone());
        generated.set_last_pose(pose);
    }
}

/// 10,000 random cases, the first step of each from fresh controllers set up
/// alike, and for one case in four a second step that carries the integral
/// of the tension loop, the warm start and z over; what they exercised.
fn equivalence<G: GeneratedController>(file: &str) -> Coverage {
    let robot = load(file);
    assert_eq!(
        robot.name,
        G::NAME,
        "{file} is not the robot of this module"
    );
    let name = robot.name.clone();
    let mut rng = rng(0x5eed);
    let mut coverage = Coverage::default();
    let probe = Controller::new(robot.clone());
    // Its own generator, so that the other inputs stay those of the seed above.
    let mut limits_rng = cdpr_tests::rng(0x1157);
    // Lowered, and refused as unable to hold (the decision both must agree on).
    let (mut lowered, mut refused) = (0, 0);
    for k in 0..10_000 {
        let mut reference_controller = Controller::new(robot.clone());
        let mut generated = G::new();
        let inputs = random_inputs(&robot, &probe, k, &mut rng);
        set_up_alike(&mut reference_controller, &mut generated, &inputs);
        // One case in five runs with limits lowered at run time (some too low to hold).
        let mut limits = (robot.tension_min, robot.tension_max);
        if k % 5 == 2 {
            let range = robot.tension_max - robot.tension_min;
            let lower = robot.tension_min + 0.3 * range * limits_rng.random::<f64>();
            let upper = robot.tension_max - 0.8 * range * limits_rng.random::<f64>();
            let theirs = reference_controller.set_tension_limits(lower, upper);
            let ours = generated.set_tension_limits(lower, upper);
            assert_eq!(
                ours, theirs,
                "{name} case {k}: set_tension_limits({lower}, {upper})"
            );
            match &ours {
                Ok(()) => {
                    limits = (lower, upper);
                    lowered += 1;
                }
                Err(TensionLimitsError::CannotHold) => refused += 1,
                Err(_) => {}
            }
        }
        let theirs = reference_controller.step(&inputs.measurements, &inputs.reference);
        let ours = generated.step(&inputs.measurements, &inputs.reference);
        assert!(
            ours.tension_setpoints
                .iter()
                .all(|t| (limits.0..=limits.1).contains(t)),
            "{name} case {k}: {} outside {limits:?}",
            ours.tension_setpoints
        );
        compare(
            &name,
            &robot,
            At {
                k,
                step: 1,
                case: inputs.case,
            },
            &ours,
            &theirs,
            &mut coverage,
        );
        if k % 4 == 0 {
            let next = random_inputs(&robot, &probe, k / 4 * 20, &mut rng);
            let theirs = reference_controller.step(&next.measurements, &next.reference);
            let ours = generated.step(&next.measurements, &next.reference);
            compare(
                &name,
                &robot,
                At {
                    k,
                    step: 2,
                    case: next.case,
                },
                &ours,
                &theirs,
                &mut coverage,
            );
        }
    }
    eprintln!("{name}: {coverage:?}, limits lowered {lowered}, refused {refused}");
    assert!(
        lowered >= 200 && refused >= 20,
        "{name}: lowered limits {lowered} times, refused {refused} as CannotHold: both must be exercised"
    );
    let count = |s: &str| coverage.by_status.get(s).copied().unwrap_or(0);
    assert!(
        count("Ok") + count("QpIterationLimit") >= coverage.cases / 2,
        "{name}: too few cases reached the QP"
    );
    assert!(count("NonFiniteInput") > 0 && count("ForwardKinematicsFailed") > 0);
    assert!(
        coverage.saturated >= coverage.cases / 10,
        "{name}: too few cases with many active bounds"
    );
    coverage
}

macro_rules! equivalence_test {
    ($module:ident, $file:literal) => {
        #[test]
        #[allow(non_snake_case)]
        fn $module() {
            cdpr_tests::generated_adapter!(Adapter, $module);
            let _ = equivalence::<Adapter>($file);
        }
    };
}

/// One test per generated robot, named after it.
mod generated_step_equals_reference_step {
    use super::equivalence;
    cdpr_generated::for_each_robot!(equivalence_test);
}

/// The unrolled QP kernels (what `generator.kernels: auto` gives up to 4
/// variables, or `unrolled` forces), on gantry8 (`cdpr_tests::gantry8_unrolled`,
/// generated by the tests' build.rs): every bundled robot takes loops.
#[test]
fn unrolled_kernels_step_equals_reference_step() {
    // The unrolled form keeps no solver scratch in its Controller: this is that form, not the bundled one.
    assert!(
        std::mem::size_of::<cdpr_tests::gantry8_unrolled::Controller>()
            < std::mem::size_of::<cdpr_generated::gantry8::Controller>()
    );
    cdpr_tests::generated_adapter!(Adapter, cdpr_tests::gantry8_unrolled);
    let _ = equivalence::<Adapter>("robots/gantry8.yaml");
}

/// A held-out layout whose cables barely see the platform's yaw
/// (`cdpr_tests::radial_box`, generated by the tests' build.rs): forward
/// kinematics' secant steps, and a 27-variable QP, agree with the reference.
#[test]
fn weakly_seen_layout_step_equals_reference_step() {
    cdpr_tests::generated_adapter!(Adapter, cdpr_tests::radial_box);
    let coverage = equivalence::<Adapter>("tests/layouts/radial_box.yaml");
    // Forward kinematics' long runs (the secant's cases) were among them.
    assert!(coverage.long_fk >= 20, "{coverage:?}");
}

/// Sampled at 2 ms with the moves blocked over 5 periods (h_p = 30,
/// `cdpr_tests::kntu_planar_2ms`, generated by the tests' build.rs) and a
/// 3-period actuation delay: the blocked prediction's coefficients, from
/// the state ahead, and the feed-forward at the end of the first move agree
/// with the reference's step.
#[test]
fn blocked_moves_step_equals_reference_step() {
    assert_eq!(cdpr_tests::kntu_planar_2ms::PREDICTION_HORIZON, 30);
    assert_eq!(cdpr_tests::kntu_planar_2ms::MOVE_BLOCKING, 5);
    assert_eq!(cdpr_tests::kntu_planar_2ms::PREDICTION_PERIODS, 3);
    cdpr_tests::generated_adapter!(Adapter, cdpr_tests::kntu_planar_2ms);
    let _ = equivalence::<Adapter>("tests/sampling/kntu_planar_2ms.yaml");
}

/// The holding status and the documented reaction agree as well, starting
/// from nothing: a fresh controller fed NaN holds HOLD_TENSIONS and stops the motors.
#[test]
fn fresh_controllers_hold_alike() {
    macro_rules! check {
        ($module:ident, $file:literal) => {{
            use cdpr_generated::$module as g;
            let robot = load($file);
            let mut reference = Controller::new(robot.clone());
            let mut generated = g::Controller::new();
            let m = robot.cable_count();
            let nan = Measurements {
                motor_positions: DVector::zeros(m),
                motor_velocities: DVector::zeros(m),
                tensions: DVector::from_element(m, f64::NAN),
            };
            let y = DVector::zeros(robot.state_dim() * robot.mpc.prediction_horizon);
            let theirs = reference.step(&nan, &y);
            let ours = generated.step(
                &g::Measurements {
                    motor_positions: [0.0; g::CABLES],
                    motor_velocities: [0.0; g::CABLES],
                    tensions: [f64::NAN; g::CABLES],
                },
                &[[0.0; g::STATE_DIM]; g::PREDICTION_HORIZON],
            );
            assert_eq!(theirs.diagnostics.status, StepStatus::NonFiniteInput);
            assert_eq!(ours.diagnostics.status, g::StepStatus::NonFiniteInput);
            assert!(ours.motor_velocity_commands.iter().all(|v| *v == 0.0));
            let gap = theirs
                .tension_setpoints
                .iter()
                .zip(ours.tension_setpoints.iter())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(gap < 1e-6, "{}: holding tensions differ by {gap:e}", $file);
        }};
    }
    cdpr_generated::for_each_robot!(check);
}

/// The public Y_d helpers: the twist of a pose rate is S_x ẋ of the reference
/// (`pose_rate_map`) and inverts back; samples land at t+Δt … t+h_pΔt; a
/// minimum-jerk move starts and ends at rest on its poses.
#[test]
fn desired_trajectory_helpers_follow_the_reference() {
    macro_rules! check {
        ($module:ident, $file:literal) => {{
            use cdpr_generated::$module as g;
            let robot = load($file);
            let mut rng = rng(21);
            for _ in 0..200 {
                let pose = random_pose(&robot, &mut rng, 1.0);
                let rate = random_twist(&robot, &mut rng, 1.0);
                let p: [f64; g::DOF] = std::array::from_fn(|i| pose[i]);
                let r: [f64; g::DOF] = std::array::from_fn(|i| rate[i]);
                let expected = pose_rate_map(&robot, &pose) * &rate;
                let twist = g::twist_of_pose_rate(&p, &r);
                let gap = (0..g::DOF)
                    .map(|i| (twist[i] - expected[i]).abs())
                    .fold(0.0, f64::max);
                assert!(gap < 1e-12, "{}: twist off by {gap:e}", $file);
                let back = g::pose_rate_of_twist(&p, &twist).expect("a regular pose");
                let gap = (0..g::DOF)
                    .map(|i| (back[i] - r[i]).abs())
                    .fold(0.0, f64::max);
                assert!(gap < 1e-9, "{}: pose rate off by {gap:e}", $file);
            }
            let mut bad = g::HOME;
            bad[0] = f64::NAN;
            assert_eq!(g::pose_rate_of_twist(&bad, &[0.0; g::DOF]), None);
            let reference = g::sample_reference(1.0, |t| ([t; g::DOF], [0.0; g::DOF]));
            for (k, row) in reference.iter().enumerate() {
                let t = 1.0 + (k + 1) as f64 * g::DT;
                assert!(
                    (row[0] - t).abs() < 1e-12,
                    "{}: sample {k} at {}",
                    $file,
                    row[0]
                );
            }
            let hold = g::hold_reference(&g::HOME);
            assert!(hold
                .iter()
                .all(|row| row[..g::DOF] == g::HOME && row[g::DOF..].iter().all(|v| *v == 0.0)));
            let mut to = g::HOME;
            to[0] += 0.2;
            let start = g::min_jerk_reference(&g::HOME, &to, 2.0, -1.0);
            let end = g::min_jerk_reference(&g::HOME, &to, 2.0, 2.0);
            assert!(start
                .iter()
                .all(|row| row[..g::DOF] == g::HOME && row[g::DOF] == 0.0));
            assert!(end
                .iter()
                .all(|row| row[..g::DOF] == to && row[g::DOF] == 0.0));
            // Half way: half the distance at the peak speed 1.875 d/T.
            let middle = g::min_jerk_reference(&g::HOME, &to, 2.0, 1.0 - g::DT);
            assert!((middle[0][0] - g::HOME[0] - 0.1).abs() < 1e-12, "{}", $file);
            assert!(
                (middle[0][g::DOF] - 1.875 * 0.2 / 2.0).abs() < 1e-12,
                "{}",
                $file
            );
            let step = g::min_jerk_reference(&g::HOME, &to, f64::NAN, 0.0);
            assert!(step.iter().all(|row| row[..g::DOF] == to));
        }};
    }
    cdpr_generated::for_each_robot!(check);
}
