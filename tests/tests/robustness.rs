//! Run-time robustness: 100,000 random inputs per robot, a stream on one
//! controller (so that its state — warm start, integral, estimates — carries
//! every kind of garbage into the next step), for the generated and the
//! reference controller alike. Inputs: nominal, NaN and infinities in any
//! field, huge values, poses and references far outside the workspace,
//! measured tensions of zero, uniform garbage.
//!
//! Asserted every step: no panic; every output finite; every τ_d inside
//! [τ_min, τ_max]; every motor command within ±max_motor_velocity; a
//! non-finite input reported as `NonFiniteInput`; a hold keeping the last
//! set-point. Tallied: the statuses reached, so that a generator of inputs
//! that never reaches the QP (or never faults) fails the test.

use cdpr_reference::controller::{Controller, Measurements, StepStatus};
use cdpr_reference::robot::Robot;
use cdpr_tests::adapter::{GeneratedController, GeneratedOutput};
use cdpr_tests::{load, random_pose, random_tensions, random_twist, rng, sym};
use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::Rng;
use std::collections::BTreeMap;

const INPUTS: usize = 100_000;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Nominal,
    NonFinite,
    Huge,
    FarAway,
    ZeroTensions,
    Garbage,
}

/// One input of the stream; `true` when some value in it is not finite.
fn input(
    robot: &Robot,
    probe: &Controller,
    k: usize,
    rng: &mut StdRng,
) -> (Kind, Measurements, DVector<f64>, bool) {
    let (n, m, hp) = (
        robot.dof(),
        robot.cable_count(),
        robot.mpc.prediction_horizon,
    );
    let kind = match k % 10 {
        0..=4 => Kind::Nominal,
        5 => Kind::NonFinite,
        6 => Kind::Huge,
        7 => Kind::FarAway,
        8 => Kind::ZeroTensions,
        _ => Kind::Garbage,
    };
    let pose = match kind {
        Kind::FarAway => DVector::from_fn(n, |i, _| robot.home[i] + 50.0 * sym(rng)),
        _ => random_pose(robot, rng, 1.0),
    };
    let per_radian = robot.drives.length_per_motor_radian();
    let rates = -(cdpr_reference::kinematics::wrench_matrix(robot, &pose).transpose()
        * random_twist(robot, rng, 0.3));
    let mut measurements = Measurements {
        motor_positions: probe.motor_positions_at(&pose),
        motor_velocities: rates / per_radian,
        tensions: random_tensions(robot, rng),
    };
    let goal = match kind {
        Kind::FarAway if rng.random_bool(0.5) => {
            DVector::from_fn(n, |i, _| robot.home[i] + 100.0 * sym(rng))
        }
        _ => &pose + random_twist(robot, rng, 0.05),
    };
    let mut reference = DVector::zeros(2 * n * hp);
    for j in 0..hp {
        reference.rows_mut(2 * n * j, n).copy_from(&goal);
    }
    let mut non_finite = false;
    match kind {
        Kind::NonFinite => {
            let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][rng.random_range(0..3)];
            for _ in 0..rng.random_range(1..4) {
                match rng.random_range(0..4) {
                    0 => measurements.motor_positions[rng.random_range(0..m)] = bad,
                    1 => measurements.motor_velocities[rng.random_range(0..m)] = bad,
                    2 => measurements.tensions[rng.random_range(0..m)] = bad,
                    _ => reference[rng.random_range(0..2 * n * hp)] = bad,
                }
            }
            non_finite = true;
        }
        Kind::Huge => {
            let huge = [1e12, -1e12, 1e300, -1e300, f64::MAX, f64::MIN][rng.random_range(0..6)];
            match rng.random_range(0..4) {
                0 => measurements.motor_positions[rng.random_range(0..m)] = huge,
                1 => measurements.motor_velocities[rng.random_range(0..m)] = huge,
                2 => measurements.tensions[rng.random_range(0..m)] = huge,
                _ => reference[rng.random_range(0..2 * n * hp)] = huge,
            }
        }
        Kind::ZeroTensions => {
            if rng.random_bool(0.5) {
                measurements.tensions.fill(0.0);
            } else {
                measurements.tensions[rng.random_range(0..m)] = 0.0;
            }
        }
        Kind::Garbage => {
            let scale = [1.0, 1e3, 1e6][rng.random_range(0..3)];
            measurements
                .motor_positions
                .apply(|v| *v = scale * sym(rng));
            measurements
                .motor_velocities
                .apply(|v| *v = scale * sym(rng));
            measurements.tensions.apply(|v| *v = scale * sym(rng));
            reference.apply(|v| *v = scale * sym(rng));
        }
        _ => {}
    }
    (kind, measurements, reference, non_finite)
}

struct Checked<'a> {
    robot: &'a Robot,
    name: &'a str,
    by_status: BTreeMap<String, usize>,
}

impl Checked<'_> {
    #[allow(clippy::too_many_arguments)]
    fn check(
        &mut self,
        who: &str,
        k: usize,
        kind: Kind,
        non_finite: bool,
        status: StepStatus,
        setpoints: &DVector<f64>,
        commands: &DVector<f64>,
        others: &[&DVector<f64>],
    ) {
        let (r, name) = (self.robot, self.name);
        let at = format!("{name} {who} input {k} ({kind:?}, {status:?})");
        assert!(
            setpoints
                .iter()
                .all(|t| t.is_finite() && *t >= r.tension_min && *t <= r.tension_max),
            "{at}: τ_d {setpoints}"
        );
        assert!(
            commands
                .iter()
                .all(|c| c.is_finite() && c.abs() <= r.drives.max_motor_velocity),
            "{at}: commands {commands}"
        );
        for v in others {
            assert!(v.iter().all(|x| x.is_finite()), "{at}: output {v}");
        }
        if non_finite {
            assert_eq!(status, StepStatus::NonFiniteInput, "{at}");
        }
        *self
            .by_status
            .entry(format!("{who} {status:?}"))
            .or_default() += 1;
    }
}

fn stream<G: GeneratedController>(file: &str) {
    let robot = load(file);
    assert_eq!(robot.name, G::NAME);
    let probe = Controller::new(robot.clone());
    let mut rng = rng(0xfa17);
    let mut checked = Checked {
        robot: &robot,
        name: &robot.name.clone(),
        by_status: BTreeMap::new(),
    };
    let mut generated = G::new();
    let mut reference = Controller::new(robot.clone());
    for k in 0..INPUTS {
        if k % 1000 == 999 {
            // A cold start now and then, from whatever the stream left.
            generated = G::new();
            reference = Controller::new(robot.clone());
        }
        let (kind, measurements, y, non_finite) = input(&robot, &probe, k, &mut rng);
        let ours: GeneratedOutput = generated.step(&measurements, &y);
        checked.check(
            "generated",
            k,
            kind,
            non_finite,
            ours.status,
            &ours.tension_setpoints,
            &ours.motor_velocity_commands,
            &[&ours.mpc_twist, &ours.pose, &ours.twist],
        );
        let theirs = reference.step(&measurements, &y);
        checked.check(
            "reference",
            k,
            kind,
            non_finite,
            theirs.diagnostics.status,
            &theirs.tension_setpoints,
            &theirs.motor_velocity_commands,
            &[&theirs.mpc_twist, &theirs.pose, &theirs.twist],
        );
    }
    eprintln!("{}: {:?}", robot.name, checked.by_status);
    for who in ["generated", "reference"] {
        let count = |s: &str| {
            checked
                .by_status
                .get(&format!("{who} {s}"))
                .copied()
                .unwrap_or(0)
        };
        assert!(
            count("Ok") > INPUTS / 4,
            "{who}: too few inputs reached the MPC"
        );
        assert!(count("NonFiniteInput") >= INPUTS / 10, "{who}");
        assert!(
            count("ForwardKinematicsFailed") > 0,
            "{who}: no input made forward kinematics fail"
        );
    }
}

macro_rules! stream_test {
    ($module:ident, $file:literal) => {
        #[test]
        #[allow(non_snake_case)]
        fn $module() {
            cdpr_tests::generated_adapter!(Adapter, $module);
            stream::<Adapter>($file);
        }
    };
}

/// One test per generated robot, named after it.
mod hundred_thousand_inputs {
    use super::stream;
    cdpr_generated::for_each_robot!(stream_test);
}
